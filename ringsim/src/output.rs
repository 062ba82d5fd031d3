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
    q.rel_diff()
        .map(|d| format!("{:+.2}%", 100.0 * d))
        .unwrap_or_else(|| "".into())
}

/// A single test's summary.
pub fn print_report(meta: &Meta, r: &Report) {
    header(meta);
    println!("surface {}", r.surface);
    println!(
        "  {:<28} {:>26} {:>26} {:>9}  how",
        "quantity", "identified", "set value", "diff"
    );
    for q in &r.quantities {
        let set = q.set_value.map(|s| human(q, s)).unwrap_or_default();
        println!(
            "  {:<28} {:>26} {:>26} {:>9}  {}",
            format!("{} ({})", q.name, q.symbol),
            human(q, q.value),
            set,
            diff(q),
            q.note
        );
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

/// The JSON key of a quantity: the plain key where it is free; a second surface's repeat of a
/// key gets the surface as prefix (`dense_sand_xi_tot`), a repeat on the same surface the test
/// (`traction_kk_N`: kk comes first from the drum).
fn unique_key(
    map: &serde_json::Map<String, serde_json::Value>,
    key: &str,
    test: &str,
    surface: &str,
    first_surface: &str,
) -> String {
    if !map.contains_key(key) {
        return key.to_string();
    }
    let test = test.replace('-', "_");
    let candidates = if surface != first_surface {
        [format!("{surface}_{key}"), format!("{surface}_{test}_{key}")]
    } else {
        [format!("{test}_{key}"), format!("{surface}_{test}_{key}")]
    };
    candidates
        .iter()
        .find(|k| !map.contains_key(k.as_str()))
        .cloned()
        .unwrap_or_else(|| candidates[1].clone())
}

/// One flat JSON object: identified values under their keys, set values under `set_<key>`.
pub fn print_json(meta: &Meta, reports: &[Report]) {
    print_json_with(meta, reports, Vec::new());
}

/// [`print_json`] with extra entries appended.
pub fn print_json_with(meta: &Meta, reports: &[Report], extra: Vec<(String, f64)>) {
    use serde_json::{Map, Value, json};
    let mut m = Map::new();
    m.insert("scenario".into(), json!(meta.scenario));
    m.insert("parameter_set".into(), json!(meta.set.name));
    m.insert("surface".into(), json!(meta.surface));
    m.insert("load_N".into(), json!(meta.load));
    m.insert("dt_s".into(), json!(meta.dt));
    let num = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    let first = reports.first().map(|r| r.surface.clone()).unwrap_or_default();
    for r in reports {
        for q in &r.quantities {
            let key = unique_key(&m, &q.key, &r.test, &r.surface, &first);
            m.insert(key.clone(), num(q.value));
            if let Some(s) = q.set_value {
                m.insert(format!("set_{key}"), num(s));
            }
        }
        for (k, v) in &r.lists {
            let key = unique_key(&m, k, &r.test, &r.surface, &first);
            m.insert(key, Value::Array(v.iter().map(|x| num(*x)).collect()));
        }
    }
    for (k, v) in extra {
        m.insert(k, num(v));
    }
    println!("{}", Value::Object(m));
}

/// Write `bytes` to `path` through a temporary file in the same directory, then rename.
pub fn write_atomic(path: &Path, write: impl FnOnce(&Path) -> Result<(), String>) -> Result<(), String> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| format!("{}: not a file name", path.display()))?;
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
        return Err(format!(
            "{}: the {} test has no history to write",
            path.display(),
            r.test
        ));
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

fn range<'a>(cols: impl Iterator<Item = &'a [f64]>) -> (f64, f64) {
    let (lo, hi) = cols
        .flat_map(|c| c.iter())
        .filter(|v| v.is_finite())
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
    if lo > hi {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        1.0f64.max(lo.abs() * 0.1)
    };
    (lo - pad, hi + pad)
}

/// A line plot of the report's main curve, SVG; `ys_right` on a second axis.
pub fn write_plot(path: &Path, r: &Report) -> Result<(), String> {
    use plotters::prelude::*;
    let h = &r.history;
    let none = || format!("{}: the {} test has no curve to plot", path.display(), r.test);
    let x = h.column(&r.plot.x).ok_or_else(none)?;
    let cols = |names: &[String]| -> Vec<(String, Vec<(f64, f64)>)> {
        let stride = (x.len() / 4000).max(1);
        names
            .iter()
            .filter_map(|n| {
                h.column(n).map(|c| {
                    (
                        n.clone(),
                        x.iter()
                            .zip(c)
                            .step_by(stride)
                            .filter(|(a, b)| a.is_finite() && b.is_finite())
                            .map(|(a, b)| (*a, *b))
                            .collect(),
                    )
                })
            })
            .collect()
    };
    let left = cols(&r.plot.ys);
    let right = cols(&r.plot.ys_right);
    if x.is_empty() || left.is_empty() {
        return Err(none());
    }
    let (x0, x1) = range(std::iter::once(x));
    let (x0, x1) = if r.plot.points {
        (x0, x1)
    } else {
        (
            x.iter().copied().fold(f64::MAX, f64::min),
            x.iter().copied().fold(f64::MIN, f64::max).max(x0 + 1e-12),
        )
    };
    let (l0, l1) = range(r.plot.ys.iter().filter_map(|n| h.column(n)));
    let (r0, r1) = range(r.plot.ys_right.iter().filter_map(|n| h.column(n)));
    let title = r.plot.title.clone();
    let points = r.plot.points;
    write_atomic(path, |tmp| {
        let e = |e: &dyn std::fmt::Display| format!("{}: cannot draw: {e}", path.display());
        let root = SVGBackend::new(tmp, (960, 580)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .right_y_label_area_size(if right.is_empty() { 0 } else { 80 })
            .build_cartesian_2d(x0..x1, l0..l1)
            .map_err(|x| e(&x))?
            .set_secondary_coord(x0..x1, r0..r1);
        chart
            .configure_mesh()
            .x_desc(r.plot.x.as_str())
            .y_desc(r.plot.ys.join(", "))
            .draw()
            .map_err(|x| e(&x))?;
        let colors = [BLUE, RED, GREEN, MAGENTA, BLACK];
        for (i, (name, pts)) in left.iter().enumerate() {
            let color = colors[i % colors.len()];
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                .map_err(|x| e(&x))?
                .label(name.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
            if points {
                chart
                    .draw_series(pts.iter().map(|p| Circle::new(*p, 4, color.filled())))
                    .map_err(|x| e(&x))?;
            }
        }
        if !right.is_empty() {
            chart
                .configure_secondary_axes()
                .y_desc(format!("{} (right)", r.plot.ys_right.join(", ")))
                .draw()
                .map_err(|x| e(&x))?;
            for (i, (name, pts)) in right.iter().enumerate() {
                let color = colors[(left.len() + i) % colors.len()];
                chart
                    .draw_secondary_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                    .map_err(|x| e(&x))?
                    .label(format!("{name} (right)"))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
                if points {
                    chart
                        .draw_secondary_series(pts.iter().map(|p| Circle::new(*p, 4, color.filled())))
                        .map_err(|x| e(&x))?;
                }
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|x| e(&x))?;
        root.present().map_err(|x| e(&x))
    })
}

/// The one parameter table.
pub fn print_params() {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(
        out,
        "{:<14} {:<12} {:<8} {:<11} {:<9} {:<28} meaning",
        "key", "symbol", "section", "unit", "role", "valid (SI)"
    );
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
            Valid::Any => "any sign".to_string(),
        };
        let valid = match s.default {
            Some(d) => format!("{valid}, default {d}"),
            None => valid,
        };
        let _ = writeln!(
            out,
            "{:<14} {:<12} {:<8} {:<11} {:<9} {:<28} {}",
            s.key,
            s.symbol,
            section,
            s.unit(),
            role,
            valid,
            s.meaning
        );
    }
}
