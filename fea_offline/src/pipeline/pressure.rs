//! One table over load and inflation pressure from the tables a regeneration wrote at one
//! pressure each (`regenerate --pressures P`, or a sweep's `plan --pressures`): the same tire
//! file and its one calibration inflated to each pressure, so that every change with pressure
//! comes from the inflated carcass, not from a fit per pressure.
//!
//! The pressure of each table is its provenance's `inflation_pressure` (written whenever a
//! pressure is given); the stacked set's nominal pressure is the tire file's (clamped to the
//! pressures). The stacked provenance keeps what the tables share (the tire file, its
//! calibration, the fidelity, the identification, the engine) and names each table, whose own
//! provenance has every test's.

use ring_model::ParamSet;
use std::path::PathBuf;

/// Provenance entries every stacked table must share: one tire, one calibration, one method.
const SHARED: [&str; 6] = [
    "tire_file",
    "calibration",
    "mass_calibration",
    "fidelity",
    "identification",
    "engine_fingerprint",
];

/// Provenance entries carried over from the first table (the shared ones, and these).
const KEPT: [&str; 3] = ["source", "commit", "not_from_the_fe"];

fn entry<'a>(set: &'a ParamSet, key: &str) -> Option<&'a str> {
    set.provenance.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

/// The inflation pressure a regenerated table was made at, Pa, and the tire file's, Pa: its
/// provenance's `inflation_pressure` entry (`"<p> Pa (the tire file's <p0> Pa: …)"`).
pub fn table_pressure(set: &ParamSet) -> Result<(f64, f64), String> {
    let text = entry(set, "inflation_pressure").ok_or_else(|| {
        format!(
            "{}: no `inflation_pressure` in [set.provenance]: not a table regenerated at a given pressure (regenerate --pressures P)",
            set.origin
        )
    })?;
    let number = |s: &str| s.split_whitespace().next().and_then(|w| w.parse::<f64>().ok());
    let p = number(text);
    let file = text.split("the tire file's ").nth(1).and_then(number);
    match (p, file) {
        (Some(p), Some(f)) if p > 0.0 && f > 0.0 => Ok((p, f)),
        _ => Err(format!(
            "{}: [set.provenance] inflation_pressure = {text:?}: expected \"<Pa> Pa (the tire file's <Pa> Pa …)\"",
            set.origin
        )),
    }
}

/// The tables of `files` (one pressure each, any order) as one set called `name` over load and
/// pressure. Refused: fewer than two tables, a repeated pressure, tables of another tire file,
/// calibration, fidelity, identification or engine, or of other loads or surfaces.
pub fn stack(files: &[PathBuf], name: &str) -> Result<ParamSet, String> {
    if files.len() < 2 {
        return Err(format!(
            "{} table(s): stacking over pressure needs two or more",
            files.len()
        ));
    }
    let mut slices = Vec::with_capacity(files.len());
    for f in files {
        let set = ParamSet::from_file(f).map_err(|e| e.to_string())?;
        let (p, file_p) = table_pressure(&set)?;
        slices.push((p, file_p, f.clone(), set));
    }
    slices.sort_by(|a, b| a.0.total_cmp(&b.0));
    let first = &slices[0].3;
    for (_, _, f, s) in &slices[1..] {
        for key in SHARED {
            if entry(s, key) != entry(first, key) {
                return Err(format!(
                    "{}: [set.provenance] {key} differs from {}'s: not the same tire, calibration and method",
                    f.display(),
                    slices[0].2.display()
                ));
            }
        }
    }
    let pressures: Vec<f64> = slices.iter().map(|s| s.0).collect();
    let nominal = slices[0].1.clamp(pressures[0], pressures[pressures.len() - 1]);
    let pairs: Vec<(f64, ParamSet)> = slices.iter().map(|(p, _, _, s)| (*p, s.clone())).collect();
    let mut out = ParamSet::stack_pressures(name, &pairs, nominal).map_err(|e| e.to_string())?;
    out.description = format!(
        "{}. Tabulated over inflation pressure: one FE table per pressure of the same tire file and calibration (pressure_tables).",
        first.description.trim_end_matches('.')
    );
    out.provenance = first
        .provenance
        .iter()
        .filter(|(k, _)| SHARED.contains(&k.as_str()) || KEPT.contains(&k.as_str()) || k.starts_with("soil_"))
        .cloned()
        .collect();
    let listing: Vec<String> = slices
        .iter()
        .map(|(p, _, f, _)| format!("{} kPa: {}", p / 1e3, f.display()))
        .collect();
    out.provenance.push(("pressure_tables".into(), listing.join("; ")));
    out.provenance.push((
        "nominal_pressure".into(),
        format!("the tire file's {} Pa (clamped to the table)", slices[0].1),
    ));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// The corrected set written as a regenerated table at `p` Pa of a tire file at 586054 Pa,
    /// with kbz growing with pressure.
    fn table_at(dir: &Path, p: f64, calibration: &str) -> PathBuf {
        let mut set = ParamSet::default_set();
        for t in &mut set.tire {
            t.kbz *= p / 586_054.0;
        }
        set.provenance = vec![
            ("tire_file".into(), "tires/t.toml".into()),
            ("calibration".into(), calibration.into()),
            ("fidelity".into(), "quick".into()),
            ("test_drop_rigid_road_18911N".into(), "1 s".into()),
            (
                "inflation_pressure".into(),
                format!(
                    "{p} Pa (the tire file's 586054 Pa: mould and calibration at the file's pressure, the same moduli)"
                ),
            ),
        ];
        let f = dir.join(format!("t_{p}.toml"));
        std::fs::write(&f, set.to_toml_string()).unwrap();
        f
    }

    #[test]
    fn tables_of_one_calibration_stack_and_others_are_refused() {
        let dir = std::env::temp_dir().join(format!("fea_stack_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let files = [
            table_at(&dir, 689_476.0, "λ 0.38"),
            table_at(&dir, 482_633.0, "λ 0.38"),
            table_at(&dir, 586_054.0, "λ 0.38"),
        ];
        let set = stack(&files, "t_pressures").unwrap();
        assert_eq!(set.pressures, vec![482_633.0, 586_054.0, 689_476.0]);
        assert_eq!(set.nominal_pressure, Some(586_054.0));
        let r = set.resolve_at("rigid_road", 18_911.0, Some(689_476.0)).unwrap();
        let base = ParamSet::default_set().tire[0].kbz;
        assert!((r.tire.kbz / base - 689_476.0 / 586_054.0).abs() < 1e-12);
        // the shared provenance is kept, each table named, the tests' own entries left to them
        let keys: Vec<&str> = set.provenance.iter().map(|(k, _)| k.as_str()).collect();
        assert!(
            keys.contains(&"calibration") && keys.contains(&"pressure_tables"),
            "{keys:?}"
        );
        assert!(!keys.contains(&"test_drop_rigid_road_18911N"));
        // the written set reads back
        let back = ParamSet::from_toml_str(&set.to_toml_string(), "stacked").unwrap();
        assert_eq!(back.tire, set.tire);
        // another calibration, one table, a table without a pressure: refused
        let other = table_at(&dir, 758_423.0, "λ 0.50");
        let e = stack(&[files[0].clone(), other], "x").unwrap_err();
        assert!(e.contains("calibration differs"), "{e}");
        assert!(stack(&files[..1], "x").unwrap_err().contains("two or more"));
        let plain = dir.join("plain.toml");
        std::fs::write(&plain, ParamSet::default_set().to_toml_string()).unwrap();
        let e = stack(&[files[0].clone(), plain], "x").unwrap_err();
        assert!(e.contains("no `inflation_pressure`"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
