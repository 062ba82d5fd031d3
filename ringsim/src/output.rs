//! Summaries, JSON, CSV and plots.

use outfiles::{Legend, LinePlot, Series, Style, padded_range, write_atomic};
use ring_model::paramfile::{ParamSet, display_unit};
use ring_model::params::{Role, Scope, Valid, all_specs};
use ring_model::virtual_tests::{Kind, Quantity, Report};
use std::io::Write;
use std::path::Path;

/// What every output names.
#[derive(Clone, Copy)]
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

/// One flat JSON object: identified values under their keys, set values under `set_<key>`.
pub fn print_json(meta: &Meta, reports: &[Report]) {
    print_json_with(meta, reports, Vec::new());
}

/// [`print_json`] with extra entries appended.
pub fn print_json_with(meta: &Meta, reports: &[Report], extra: Vec<(String, f64)>) {
    use ring_model::virtual_tests::Flat;
    use serde_json::{Map, Value, json};
    let mut m = Map::new();
    m.insert("scenario".into(), json!(meta.scenario));
    m.insert("parameter_set".into(), json!(meta.set.name));
    m.insert("surface".into(), json!(meta.surface));
    m.insert("load_N".into(), json!(meta.load));
    m.insert("dt_s".into(), json!(meta.dt));
    let num = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    let taken: Vec<&str> = m.keys().map(String::as_str).collect();
    for (k, v) in ring_model::virtual_tests::flat_record(reports, &taken) {
        let v = match v {
            Flat::Number(x) => num(x),
            Flat::List(l) => Value::Array(l.iter().map(|x| num(*x)).collect()),
        };
        m.insert(k, v);
    }
    for (k, v) in extra {
        m.insert(k, num(v));
    }
    println!("{}", Value::Object(m));
}

/// An output file named on the command line goes into an existing directory: a mistyped
/// directory is an error rather than a new folder ([`write_atomic`] would create it).
pub fn check_directory(path: &Path) -> Result<(), String> {
    match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(d) if !d.is_dir() => Err(format!(
            "{}: cannot write: no directory {}",
            path.display(),
            d.display()
        )),
        _ => Ok(()),
    }
}

/// The history as CSV: one header row of names with units, then the rows; written whole or not
/// at all ([`write_atomic`]).
pub fn write_csv(path: &Path, r: &Report) -> Result<(), String> {
    let h = &r.history;
    if h.is_empty() {
        return Err(format!(
            "{}: the {} test has no history to write",
            path.display(),
            r.test
        ));
    }
    let err = |e: &dyn std::fmt::Display| format!("{}: cannot write: {e}", path.display());
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&h.names).map_err(|e| err(&e))?;
    let mut row = vec![String::new(); h.names.len()];
    for i in 0..h.len() {
        for (c, cell) in h.columns.iter().zip(row.iter_mut()) {
            *cell = format!("{}", c[i]);
        }
        w.write_record(&row).map_err(|e| err(&e))?;
    }
    let bytes = w.into_inner().map_err(|e| err(&e))?;
    check_directory(path)?;
    write_atomic(path, bytes)?;
    Ok(())
}

/// The look of ringsim's figures (SVG pixels).
pub const STYLE: Style = Style {
    size: (960, 580),
    title_size: 20,
    margin: 15,
    x_label_area: 45,
    y_label_area: 80,
    palette: &[(0, 0, 255), (255, 0, 0), (0, 255, 0), (255, 0, 255), (0, 0, 0)],
    legend_line: 20,
    legend: Legend::LowerRight,
    legend_opacity: 0.8,
    marker_radius: 4,
};

/// Longest curve drawn: longer histories are thinned to every n-th sample.
const MAX_PLOT_POINTS: usize = 4000;

/// A line plot of the report's main curve, SVG; `ys_right` on a second axis. The ordinate axes
/// span every sample of their columns; the abscissa spans the samples exactly, or with a margin
/// when the curve is drawn as points.
pub fn write_plot(path: &Path, r: &Report) -> Result<(), String> {
    let h = &r.history;
    let none = || format!("{}: the {} test has no curve to plot", path.display(), r.test);
    let x = h.column(&r.plot.x).ok_or_else(none)?;
    let stride = (x.len() / MAX_PLOT_POINTS).max(1);
    let curves = |names: &[String]| -> Vec<Series> {
        names
            .iter()
            .filter_map(|n| {
                h.column(n).map(|c| Series {
                    name: n.clone(),
                    points: x
                        .iter()
                        .zip(c)
                        .step_by(stride)
                        .filter(|(a, b)| a.is_finite() && b.is_finite())
                        .map(|(a, b)| (*a, *b))
                        .collect(),
                })
            })
            .collect()
    };
    let left = curves(&r.plot.ys);
    let right = curves(&r.plot.ys_right);
    if x.is_empty() || left.is_empty() {
        return Err(none());
    }
    let span = |names: &[String]| padded_range(names.iter().filter_map(|n| h.column(n)).flatten().copied());
    let (x0, x1) = padded_range(x.iter().copied());
    let x_range = if r.plot.points {
        (x0, x1)
    } else {
        (
            x.iter().copied().fold(f64::MAX, f64::min),
            x.iter().copied().fold(f64::MIN, f64::max).max(x0 + 1e-12),
        )
    };
    check_directory(path)?;
    let y_label = r.plot.ys.join(", ");
    let y_label_right = format!("{} (right)", r.plot.ys_right.join(", "));
    LinePlot {
        title: &r.plot.title,
        x_label: &r.plot.x,
        y_label: &y_label,
        y_label_right: &y_label_right,
        left,
        right,
        x_range: Some(x_range),
        y_range: Some(span(&r.plot.ys)),
        y_range_right: Some(span(&r.plot.ys_right)),
        markers: r.plot.points,
    }
    .write_svg(path, &STYLE)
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
            Scope::Terrain => "terrain",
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
