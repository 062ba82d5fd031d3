//! Summaries, JSON, CSV and plots.

use ring_model::paramfile::{ParamSet, display_unit};
use ring_model::params::{Role, Scope, Valid, all_specs};
use ring_model::virtual_tests::{Kind, Quantity, Report};
use std::io::Write;
use std::path::Path;

/// What every output names.
pub struct Meta<'a> {
    pub scenario: &'a str,
    pub set: &'a ParamSet,
    pub load: f64,
    pub dt: f64,
    pub surface: &'a str,
}

fn header(meta: &Meta) {
    println!(
        "ringsim {}: set {} ({}), load {} N, dt {} s",
        meta.scenario, meta.set.name, meta.set.origin, meta.load, meta.dt
    );
}

/// Value in the display unit of its parameter (kN/m …) with that unit, for humans.
fn human(q: &Quantity, v: f64) -> String {
    match ring_model::virtual_tests::find_spec(&q.name) {
        Some(spec) => {
            let (unit, f) = display_unit(spec.dim);
            format!("{:.6} {unit}", v / f)
        }
        None => format!("{v:.6} {}", q.unit),
    }
}

fn diff(q: &Quantity) -> String {
    q.rel_diff().map(|d| format!("{:+.2}%", 100.0 * d)).unwrap_or_else(|| "".into())
}

/// A single test's summary.
pub fn print_report(meta: &Meta, r: &Report) {
    header(meta);
    println!("surface {}", r.surface);
    println!("  {:<28} {:>26} {:>26} {:>9}  how", "quantity", "identified", "set value", "diff");
    for q in &r.quantities {
        let set = q.set_value.map(|s| human(q, s)).unwrap_or_default();
        println!("  {:<28} {:>26} {:>26} {:>9}  {}", format!("{} ({})", q.name, q.symbol), human(q, q.value), set, diff(q), q.note);
    }
    for (k, v) in &r.lists {
        let s: Vec<String> = v.iter().map(|x| format!("{x:.2}")).collect();
        println!("  {k}: [{}]", s.join(", "));
    }
    for n in &r.notes {
        println!("  note: {n}");
    }
}

/// The identify table.
pub fn print_identify(meta: &Meta, reports: &[Report]) {
    header(meta);
    println!(
        "{:<11} {:<16} {:<14} {:>22} {:>22} {:>9}  {:<16} note",
        "surface", "parameter", "symbol", "set value", "identified", "diff", "test"
    );
    let mut biased = Vec::new();
    for r in reports {
        for q in &r.quantities {
            if q.kind == Kind::Info {
                continue;
            }
            let set = q.set_value.map(|s| human(q, s)).unwrap_or_else(|| "-".into());
            let mark = match q.kind {
                Kind::BiasedDamping => {
                    biased.push(format!("{} on {}", q.name, r.surface));
                    " (multi-mode: single-mass formula biased)"
                }
                Kind::Derived => " (derived)",
                _ => "",
            };
            println!(
                "{:<11} {:<16} {:<14} {:>22} {:>22} {:>9}  {:<16}{}",
                r.surface,
                q.name,
                q.symbol,
                set,
                human(q, q.value),
                diff(q),
                r.test,
                mark
            );
        }
    }
    if !biased.is_empty() {
        println!(
            "\nThe drop and spindle tests excite several modes of the ring model; the thesis's single-mass formulas then return\n\
             a different damping than the set holds ({}). See README, \"Identification bias\".",
            biased.join(", ")
        );
    }
}

fn unique_key(map: &serde_json::Map<String, serde_json::Value>, key: &str, test: &str, surface: &str) -> String {
    if !map.contains_key(key) {
        return key.to_string();
    }
    let k2 = format!("{}_{}", test.replace('-', "_"), key);
    if !map.contains_key(&k2) {
        return k2;
    }
    format!("{surface}_{k2}")
}

/// One flat JSON object: identified values under their keys, set values under `set_<key>`.
pub fn print_json(meta: &Meta, reports: &[Report]) {
    use serde_json::{Map, Value, json};
    let mut m = Map::new();
    m.insert("scenario".into(), json!(meta.scenario));
    m.insert("parameter_set".into(), json!(meta.set.name));
    m.insert("surface".into(), json!(meta.surface));
    m.insert("load_N".into(), json!(meta.load));
    m.insert("dt_s".into(), json!(meta.dt));
    let num = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    for r in reports {
        for q in &r.quantities {
            let key = unique_key(&m, &q.key, &r.test, &r.surface);
            m.insert(key.clone(), num(q.value));
            if let Some(s) = q.set_value {
                m.insert(format!("set_{key}"), num(s));
            }
        }
        for (k, v) in &r.lists {
            let key = unique_key(&m, k, &r.test, &r.surface);
            m.insert(key, Value::Array(v.iter().map(|x| num(*x)).collect()));
        }
    }
    println!("{}", Value::Object(m));
}

/// Write `bytes` to `path` through a temporary file in the same directory, then rename.
pub fn write_atomic(path: &Path, write: impl FnOnce(&Path) -> Result<(), String>) -> Result<(), String> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| format!("{}: not a file name", path.display()))?;
    let tmp = dir.join(format!(".{}.tmp{}", name.to_string_lossy(), std::process::id()));
    let result = write(&tmp);
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("{}: cannot write: {e}", path.display())
    })
}

/// The history as CSV: one header row of names with units, then the rows.
pub fn write_csv(path: &Path, r: &Report) -> Result<(), String> {
    let h = &r.history;
    if h.is_empty() {
        return Err(format!("{}: the {} test has no history to write", path.display(), r.test));
    }
    write_atomic(path, |tmp| {
        let err = |e: &dyn std::fmt::Display| format!("{}: cannot write: {e}", path.display());
        let mut w = csv::Writer::from_path(tmp).map_err(|e| err(&e))?;
        w.write_record(&h.names).map_err(|e| err(&e))?;
        let mut row = vec![String::new(); h.names.len()];
        for i in 0..h.len() {
            for (c, cell) in h.columns.iter().zip(row.iter_mut()) {
                *cell = format!("{}", c[i]);
            }
            w.write_record(&row).map_err(|e| err(&e))?;
        }
        w.flush().map_err(|e| err(&e))
    })
}

/// A line plot of the report's main curve, SVG.
pub fn write_plot(path: &Path, r: &Report) -> Result<(), String> {
    use plotters::prelude::*;
    let h = &r.history;
    let x = h.column(&r.plot.x).ok_or_else(|| format!("{}: the {} test has no curve to plot", path.display(), r.test))?;
    let ys: Vec<(&str, &[f64])> = r.plot.ys.iter().filter_map(|n| h.column(n).map(|c| (n.as_str(), c))).collect();
    if x.is_empty() || ys.is_empty() {
        return Err(format!("{}: the {} test has no curve to plot", path.display(), r.test));
    }
    let stride = (x.len() / 4000).max(1);
    let finite = |v: &&f64| v.is_finite();
    let (xmin, xmax) = x.iter().filter(finite).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
    let (ymin, ymax) = ys.iter().flat_map(|(_, c)| c.iter()).filter(finite).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
    let pad = |a: f64, b: f64| if b > a { 0.05 * (b - a) } else { 1.0f64.max(a.abs() * 0.1) };
    let (py, px) = (pad(ymin, ymax), pad(xmin, xmax).min(if xmax > xmin { 0.0 } else { 1.0 }));
    let title = r.plot.title.clone();
    write_atomic(path, |tmp| {
        let root = SVGBackend::new(tmp, (900, 560)).into_drawing_area();
        let e = |e: &dyn std::fmt::Display| format!("{}: cannot draw: {e}", path.display());
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d((xmin - px)..(xmax + px), (ymin - py)..(ymax + py))
            .map_err(|x| e(&x))?;
        chart.configure_mesh().x_desc(r.plot.x.as_str()).y_desc(ys.iter().map(|y| y.0).collect::<Vec<_>>().join(", ")).draw().map_err(|x| e(&x))?;
        let colors = [BLUE, RED, GREEN, MAGENTA, BLACK];
        for (i, (name, col)) in ys.iter().enumerate() {
            let color = colors[i % colors.len()];
            let pts: Vec<(f64, f64)> = x.iter().zip(col.iter()).step_by(stride).filter(|(a, b)| a.is_finite() && b.is_finite()).map(|(a, b)| (*a, *b)).collect();
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(|x| e(&x))?
                .label(*name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(|x| e(&x))?;
        root.present().map_err(|x| e(&x))
    })
}

/// The one parameter table.
pub fn print_params() {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{:<14} {:<12} {:<8} {:<11} {:<9} {:<28} meaning", "key", "symbol", "section", "unit", "role", "valid (SI)");
    for s in all_specs() {
        let section = match s.scope {
            Scope::Tire => "tire",
            Scope::Rigid => "rigid",
            Scope::Soil => "soil",
            Scope::Bekker => "bekker",
        };
        let role = match s.role {
            Role::Model => "model",
            Role::Measured => "measured",
            Role::Derived => "derived",
            Role::Rig => "rig",
        };
        let valid = match s.valid {
            Valid::Positive => "> 0".to_string(),
            Valid::NonNegative => ">= 0".to_string(),
            Valid::Between(a, b) => format!("[{a}, {b}]"),
        };
        let valid = match s.default {
            Some(d) => format!("{valid}, default {d}"),
            None => valid,
        };
        let _ = writeln!(out, "{:<14} {:<12} {:<8} {:<11} {:<9} {:<28} {}", s.key, s.symbol, section, s.unit(), role, valid, s.meaning);
    }
}
