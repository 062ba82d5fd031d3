//! The pressure report of a table over load and inflation pressure (`pressure_report.md` and
//! its figures): every tire and rigid-road parameter against pressure at each load, its
//! pressure elasticity and what it says, and the error of interpolating an interior pressure
//! node from its neighbours (what the bilinear table gives between the nodes).
//!
//! The elasticity of a parameter P is the log–log slope over the table's pressures at one load,
//! $$e = \frac{\ln P(p_\text{max}) - \ln P(p_\text{min})}{\ln p_\text{max} - \ln p_\text{min}},$$
//! read as: $e \gtrsim 0.6$ the stiffness of the inflated carcass (a membrane's stiffness is its
//! tension, proportional to p); $0.1 \le e < 0.6$ carcass and rubber together (a membrane in
//! series or parallel with rubber, or a contact that shortens as it stiffens); $|e| < 0.1$ not a
//! pressure effect (masses, the rubber's own stiffness, geometry); $e \le -0.1$ falling with
//! pressure (the contact patch shortens and narrows).

use super::report::FIGURE;
use outfiles::{LinePlot, Series};
use ring_model::ParamSet;
use ring_model::paramfile::{SurfaceTable, display_unit};
use ring_model::params::{ParamSpec, RigidParams, TireParams};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A parameter's values over the grid: `values[pressure][load]`, SI.
struct Row {
    spec: ParamSpec,
    values: Vec<Vec<f64>>,
}

/// The tire's and the first rigid surface's parameters of `set`, over its grid (one pressure
/// row for a set without a pressure dimension).
fn rows(set: &ParamSet) -> Result<Vec<Row>, String> {
    let (nl, np) = (set.loads.len(), set.pressures.len().max(1));
    let grid = |f: &dyn Fn(usize) -> f64| -> Vec<Vec<f64>> {
        (0..np).map(|k| (0..nl).map(|i| f(set.node(i, k))).collect()).collect()
    };
    let mut out = Vec::new();
    for (j, spec) in TireParams::SPECS.iter().enumerate() {
        out.push(Row {
            spec: *spec,
            values: grid(&|n| set.tire[n].to_array()[j]),
        });
    }
    let road = set
        .surfaces
        .iter()
        .find_map(|s| match &s.table {
            SurfaceTable::Rigid(v) => Some(v),
            SurfaceTable::Soil { .. } => None,
        })
        .ok_or_else(|| format!("{}: no rigid surface", set.origin))?;
    for (j, spec) in RigidParams::SPECS.iter().enumerate() {
        out.push(Row {
            spec: *spec,
            values: grid(&|n| road[n].to_array()[j]),
        });
    }
    Ok(out)
}

/// The pressure elasticity at load index `i` (NaN when a value is not positive).
fn elasticity(set: &ParamSet, row: &Row, i: usize) -> f64 {
    let (p0, p1) = (set.pressures[0], set.pressures[set.pressures.len() - 1]);
    let (v0, v1) = (row.values[0][i], row.values[row.values.len() - 1][i]);
    if v0 > 0.0 && v1 > 0.0 {
        (v1 / v0).ln() / (p1 / p0).ln()
    } else {
        f64::NAN
    }
}

/// What an elasticity says (module documentation).
fn reading(e: f64, constant: bool) -> &'static str {
    match e {
        _ if constant => "the same at every pressure (not from the inflated tire's tests)",
        e if e.is_nan() => "—",
        e if e >= 0.6 => "the inflated carcass",
        e if e >= 0.1 => "carcass and rubber",
        e if e > -0.1 => "not a pressure effect",
        _ => "falls with pressure",
    }
}

/// The parameters at interior pressure node `k` as the table interpolates them from its two
/// neighbours alone ([`ParamSet::between_neighbours`]).
fn interpolated_at(set: &ParamSet, k: usize) -> Result<Vec<Row>, String> {
    rows(&set.between_neighbours(k).map_err(|e| e.to_string())?)
}

/// The largest relative difference, over the loads, between a row's values at pressure node `k`
/// and `between`'s (one pressure row).
fn interpolation_error(row: &Row, k: usize, between: &Row) -> f64 {
    row.values[k]
        .iter()
        .zip(&between.values[0])
        .map(|(v, b)| if *v != 0.0 { ((b - v) / v).abs() } else { 0.0 })
        .fold(0.0, f64::max)
}

/// Groups of the figures: stiffnesses of the sidewall, of the contact, and the contact's size.
const FIGURES: [(&str, &str, &[&str]); 3] = [
    (
        "sidewall",
        "sidewall stiffnesses",
        &["kbz", "kbx", "kby", "kbtheta", "kbgamma"],
    ),
    (
        "contact",
        "whole tire and contact",
        &["ktot", "kvr", "kk", "kcx", "kf", "km", "kl"],
    ),
    ("size", "contact size and radii", &["a", "rr", "sigma", "r0"]),
];

/// Writes `pressure_report.md` and its figures into `dir`; returns the files written.
pub fn write(set: &ParamSet, dir: &Path) -> Result<Vec<PathBuf>, String> {
    if set.pressures.len() < 2 {
        return Err(format!("{}: not tabulated over two or more pressures", set.origin));
    }
    std::fs::create_dir_all(dir.join("figures")).map_err(|e| format!("{}: {e}", dir.display()))?;
    let nominal = rows(&set.at_pressure(None))?;
    let rows = rows(set)?;
    let kpa: Vec<String> = set.pressures.iter().map(|p| format!("{:.1}", p / 1e3)).collect();
    let mut md = String::new();
    let _ = writeln!(md, "# {}: parameters against inflation pressure\n", set.name);
    let _ = writeln!(
        md,
        "Tire {}; loads {} kN; pressures {} kPa (nominal {:.1} kPa). {}\n",
        set.tire_name,
        set.loads
            .iter()
            .map(|l| format!("{}", l / 1e3))
            .collect::<Vec<_>>()
            .join(", "),
        kpa.join(", "),
        set.nominal_pressure.unwrap_or(f64::NAN) / 1e3,
        set.description
    );
    for (k, v) in set.provenance.iter().filter(|(k, _)| {
        matches!(
            k.as_str(),
            "tire_file" | "calibration" | "fidelity" | "pressure_tables" | "commit"
        )
    }) {
        let _ = writeln!(md, "- {k}: {v}");
    }
    let _ = writeln!(
        md,
        "\ne = d ln P / d ln p between the lowest and highest pressure: ≥ 0.6 the inflated carcass, 0.1–0.6 carcass and rubber, |e| < 0.1 not a pressure effect, ≤ −0.1 falls with pressure. Values in the units shown.\n"
    );
    let mut written = Vec::new();
    for (i, load) in set.loads.iter().enumerate() {
        let _ = writeln!(md, "## {} kN\n", load / 1e3);
        let _ = writeln!(md, "| parameter | unit | {} kPa | e | reading |", kpa.join(" kPa | "));
        let _ = writeln!(md, "|---|---|{}---|---|", "---:|".repeat(kpa.len()));
        for row in &rows {
            let (unit, f) = display_unit(row.spec.dim);
            let vals: Vec<String> = row.values.iter().map(|v| format!("{:.5}", v[i] / f)).collect();
            let constant = row.values.iter().all(|v| v[i] == row.values[0][i]);
            let e = elasticity(set, row, i);
            let _ = writeln!(
                md,
                "| {} ({}) | {unit} | {} | {} | {} |",
                row.spec.symbol,
                row.spec.key,
                vals.join(" | "),
                if constant { "0".into() } else { format!("{e:+.3}") },
                reading(e, constant)
            );
        }
        for (stem, title, keys) in FIGURES {
            let file = dir.join(format!("figures/pressure_{stem}_{:.0}N.svg", load));
            let heading = format!("{title} at {} kN", load / 1e3);
            figure(set, &rows, &nominal, i, keys, &heading, &file)?;
            let rel = file.strip_prefix(dir).unwrap_or(&file).display().to_string();
            let _ = writeln!(md, "\n![{title}]({rel})");
            written.push(file);
        }
        md.push('\n');
    }
    if set.pressures.len() >= 3 {
        let _ = writeln!(
            md,
            "## Between the nodes\n\nEach interior pressure node computed by the FE against the value interpolated linearly from its two neighbours (the largest relative difference over the loads): what the bilinear table's interpolation misses between its nodes.\n"
        );
        let interior: Vec<usize> = (1..set.pressures.len() - 1).collect();
        let head: Vec<String> = interior.iter().map(|&k| format!("{} kPa", kpa[k])).collect();
        let _ = writeln!(md, "| parameter | {} |", head.join(" | "));
        let _ = writeln!(md, "|---|{}", "---:|".repeat(interior.len()));
        let between = interior
            .iter()
            .map(|&k| interpolated_at(set, k))
            .collect::<Result<Vec<_>, _>>()?;
        for (j, row) in rows
            .iter()
            .enumerate()
            .filter(|(_, r)| r.values.iter().any(|v| v != &r.values[0]))
        {
            let errs: Vec<String> = interior
                .iter()
                .zip(&between)
                .map(|(&k, b)| format!("{:.2} %", 100.0 * interpolation_error(row, k, &b[j])))
                .collect();
            let _ = writeln!(md, "| {} ({}) | {} |", row.spec.symbol, row.spec.key, errs.join(" | "));
        }
    }
    let path = dir.join("pressure_report.md");
    super::write_atomic(&path, &md)?;
    written.push(path);
    Ok(written)
}

/// One figure: each parameter of `keys` at load index `i` divided by its value at the nominal
/// pressure (`nominal`), against the pressure.
fn figure(
    set: &ParamSet,
    rows: &[Row],
    nominal: &[Row],
    i: usize,
    keys: &[&str],
    title: &str,
    file: &Path,
) -> Result<(), String> {
    let series: Vec<Series> = keys
        .iter()
        .filter_map(|k| {
            let j = rows.iter().position(|r| r.spec.key == *k)?;
            let (r, at_nominal) = (&rows[j], nominal[j].values[0][i]);
            Some(Series {
                name: format!("{} ({})", r.spec.symbol, r.spec.key),
                points: set
                    .pressures
                    .iter()
                    .zip(&r.values)
                    .map(|(p, v)| (p / 1e3, v[i] / at_nominal))
                    .filter(|(_, y)| y.is_finite())
                    .collect(),
            })
        })
        .collect();
    LinePlot {
        title,
        x_label: "inflation pressure [kPa]",
        y_label: "value / value at the nominal pressure",
        left: series,
        markers: true,
        ..Default::default()
    }
    .write_svg(file, &FIGURE)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_report_reads_elasticities_and_interpolation_errors() {
        // kbz ∝ p (a membrane), kvr the same at every pressure, a ∝ p^-0.5 at three pressures
        let mut slices = Vec::new();
        for p in [400e3, 600e3, 800e3] {
            let mut s = ParamSet::default_set();
            s.tire[0].kbz *= p / 600e3;
            if let SurfaceTable::Rigid(v) = &mut s.surfaces[0].table {
                v[0].a *= (p / 600e3).powf(-0.5);
            }
            slices.push((p, s));
        }
        let set = ParamSet::stack_pressures("grid", &slices, 600e3).unwrap();
        let dir = std::env::temp_dir().join(format!("pressure_report_{}", std::process::id()));
        let files = write(&set, &dir).unwrap();
        let md = std::fs::read_to_string(dir.join("pressure_report.md")).unwrap();
        assert!(
            md.contains("| kbz (kbz) | kN/m |") && md.contains("| +1.000 | the inflated carcass |"),
            "{md}"
        );
        assert!(md.contains("| -0.500 | falls with pressure |"), "{md}");
        assert!(
            md.contains("| kvr (kvr) | kN/m |") && md.contains("| 0 | the same at every pressure"),
            "{md}"
        );
        // kbz is linear in p: no interpolation error; a is not: (0.5(√1.5 + √0.75) − 1) at 600 kPa
        assert!(md.contains("| kbz (kbz) | 0.00 % |"), "{md}");
        let err_a = (0.5 * ((600.0f64 / 400.0).sqrt() + (600.0f64 / 800.0).sqrt()) - 1.0) * 100.0;
        assert!(md.contains(&format!("| a (a) | {err_a:.2} % |")), "{md}");
        assert_eq!(
            files
                .iter()
                .filter(|f| f.extension().is_some_and(|e| e == "svg"))
                .count(),
            3
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
