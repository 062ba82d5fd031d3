//! `regenerate --reuse DIR`: the results of an earlier run (its `results.json` and target
//! histories) stand in for the tests they cover, when that run used the same tire file
//! (content fingerprint), fidelity and soil material. A long regeneration can then be resumed or
//! extended to another surface or load without rerunning what is already done.

use fe_tire::tire::{Curve, MeshStats, VirtualTestResult};
use ring_model::fit::{FitTest, Target};
use serde_json::Value;
use std::path::Path;

fn pairs(v: &Value) -> Vec<(String, f64)> {
    v.as_object()
        .into_iter()
        .flatten()
        .map(|(k, x)| (k.clone(), x.as_f64().unwrap_or(f64::NAN)))
        .collect()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .into_iter()
        .flatten()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}

/// The revision of the method of the test named `test` (`TestSpec::method_revision`; 0 for a
/// name no test has): `load` skips a result whose recorded revision differs.
pub fn method_revision(test: &str) -> u64 {
    fe_tire::on_soil::spec_by_name(test).map_or(0, |s| s.method_revision)
}

/// The inflation pressure of a run: given (`regenerate --pressures`), or the tire file's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inflation {
    /// The pressure given, Pa.
    pub given: Option<f64>,
    /// The tire file's, Pa.
    pub tire_file: f64,
}

impl Inflation {
    /// The pressure the run's tire is inflated to, Pa.
    pub fn run(self) -> f64 {
        self.given.unwrap_or(self.tire_file)
    }
}

/// The results of the run in `dir` that match `tire_fingerprint` and `fidelity` (else an
/// error: reusing it would mix two tires in one table), none if it was run at another inflation
/// pressure than `pressure`'s — a sweep over
/// pressures may name every pressure's results, each table takes its own; its results on a soil only if its soil
/// material is `soil_model` and that soil's file had the same content fingerprint
/// (`soil_fingerprints`: name, fingerprint); a result only if it was made by this `engine`
/// (`fe_engine::fingerprint`) with the current method revision of its test, so that an edited soil file's tests run again.
pub fn load(
    dir: &Path,
    engine: &str,
    tire_fingerprint: &str,
    fidelity: &str,
    pressure: Inflation,
    soil_model: &str,
    soil_fingerprints: &[(String, String)],
) -> Result<Vec<VirtualTestResult>, String> {
    let file = dir.join("results.json");
    let text = std::fs::read_to_string(&file).map_err(|e| format!("--reuse {}: cannot read: {e}", file.display()))?;
    let doc: Value =
        serde_json::from_str(&text).map_err(|e| format!("--reuse {}: not a results file: {e}", file.display()))?;
    for (key, want) in [("tire_fingerprint", tire_fingerprint), ("fidelity", fidelity)] {
        let got = doc[key].as_str().unwrap_or("(none)");
        if got != want {
            return Err(format!(
                "--reuse {}: {key} is `{got}`, this run's is `{want}`: the results are not of the same tire and fidelity",
                file.display()
            ));
        }
    }
    if doc["pressure_Pa"].as_f64().unwrap_or(pressure.tire_file) != pressure.run() {
        return Ok(Vec::new());
    }
    // the soil material matters to the soil tests only
    let same_soil = doc["soil_model"].as_str() == Some(soil_model);
    let mut out = Vec::new();
    for r in doc["results"].as_array().into_iter().flatten() {
        let surface = r["surface"].as_str().unwrap_or("");
        if surface != "rigid_road" {
            let now = soil_fingerprints
                .iter()
                .find(|(n, _)| n == surface)
                .map(|(_, d)| d.as_str());
            if !same_soil || now.is_none() || doc["soil_fingerprints"][surface].as_str() != now {
                continue;
            }
        }
        // a result of another test method or of another engine (changed element, material,
        // contact or solver code, or none recorded) runs again
        if r["method_revision"].as_u64().unwrap_or(0) != method_revision(r["test"].as_str().unwrap_or(""))
            || r["engine_fingerprint"].as_str() != Some(engine)
        {
            continue;
        }
        let mut v = from_json(r, dir).map_err(|e| format!("--reuse {}: {e}", file.display()))?;
        // an earlier reuse's note is replaced by this one
        v.notes.retain(|n| !n.starts_with("reused from"));
        v.engine_fingerprint = Some(engine.to_string());
        v.notes
            .push("reused from an earlier run (regenerate --reuse; its commit is the test's)".into());
        out.push(v);
    }
    Ok(out)
}

/// One test's result from its entry of a results file ([`super::regenerate::result_json`]'s
/// form), its target histories read from the files it names relative to `dir`: the values as
/// they were written (JSON and the targets' CSV keep every f64 exactly).
pub fn from_json(r: &Value, dir: &Path) -> Result<VirtualTestResult, String> {
    let s = |k: &str| r[k].as_str().unwrap_or("").to_string();
    let mut v = VirtualTestResult::new(&s("test"), &s("surface"), r["load_N"].as_f64().unwrap_or(f64::NAN));
    v.values = pairs(&r["values"]);
    v.thesis_method = pairs(&r["thesis_method"]);
    v.info = pairs(&r["info"]);
    v.curves = r["curves"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|c| {
            Curve::new(
                c["name"].as_str().unwrap_or(""),
                c["x_label"].as_str().unwrap_or(""),
                c["y_label"].as_str().unwrap_or(""),
                floats(&c["x"]),
                floats(&c["y"]),
            )
        })
        .collect();
    v.vtk = r["vtk"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|p| p.as_str().map(Into::into))
        .collect();
    let m = &r["mesh"];
    v.mesh = MeshStats {
        fidelity: m["fidelity"].as_str().unwrap_or("").into(),
        nodes: m["nodes"].as_u64().unwrap_or(0) as usize,
        elements: m["elements"].as_u64().unwrap_or(0) as usize,
        equations: m["equations"].as_u64().unwrap_or(0) as usize,
        ..MeshStats::default()
    };
    v.solver = s("solver");
    v.wall_time_s = r["wall_time_s"].as_f64().unwrap_or(f64::NAN);
    v.notes = r["notes"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|n| n.as_str())
        .map(Into::into)
        .collect();
    v.commit = r["commit"].as_str().map(Into::into);
    v.engine_fingerprint = r["engine_fingerprint"].as_str().map(Into::into);
    for t in r["targets"].as_array().into_iter().flatten() {
        let (Some(name), Some(f)) = (t["test"].as_str(), t["file"].as_str()) else {
            continue;
        };
        let test = FitTest::from_name(name).ok_or_else(|| format!("unknown target test `{name}`"))?;
        let surface = t["surface"].as_str().unwrap_or(&v.surface).to_string();
        v.targets
            .push(Target::read_csv(&dir.join(f), test, &surface).map_err(|e| e.to_string())?);
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    const AT_FILE: Inflation = Inflation {
        given: None,
        tire_file: 586e3,
    };

    /// A soil's results are reused only with the same soil file content (and material); the
    /// road's regardless; only results of the same engine; a different tire is an error.
    #[test]
    fn soil_results_are_reused_only_from_the_same_soil_file() {
        let dir = std::env::temp_dir().join(format!("fea_reuse_test_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let doc = serde_json::json!({"tire_fingerprint": "t1", "fidelity": "quick", "soil_model": "file",
            "soil_fingerprints": {"dense_sand": "d1"},
            "results": [{"test": "masses", "surface": "rigid_road", "load_N": 18911.0, "engine_fingerprint": "e1"},
                        {"test": "load-sinkage", "surface": "dense_sand", "load_N": 18911.0, "engine_fingerprint": "e1"},
                        {"test": "load-sinkage", "surface": "loose_sand", "load_N": 18911.0, "engine_fingerprint": "e1"},
                        // another engine's result, and one that records none: never reused
                        {"test": "tilt", "surface": "rigid_road", "load_N": 18911.0, "engine_fingerprint": "e0"},
                        {"test": "lateral", "surface": "rigid_road", "load_N": 18911.0}]});
        std::fs::write(dir.join("results.json"), doc.to_string()).unwrap();
        let tests = |fingerprints: &[(&str, &str)], model: &str| -> Vec<String> {
            let d: Vec<(String, String)> = fingerprints
                .iter()
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .collect();
            load(&dir, "e1", "t1", "quick", AT_FILE, model, &d)
                .unwrap()
                .iter()
                .map(|r| format!("{}/{}", r.test, r.surface))
                .collect()
        };
        assert_eq!(
            tests(&[("dense_sand", "d1")], "file"),
            ["masses/rigid_road", "load-sinkage/dense_sand"]
        );
        // a test whose method has changed since is run again (the steering test without a revision)
        let mut old = doc.clone();
        old["results"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!({"test": "steering", "surface": "rigid_road", "load_N": 18911.0, "engine_fingerprint": "e1"}));
        old["results"].as_array_mut().unwrap().push(serde_json::json!({"test": "drum-slip", "surface": "rigid_road", "load_N": 18911.0, "method_revision": method_revision("drum-slip"), "engine_fingerprint": "e1"}));
        std::fs::write(dir.join("results.json"), old.to_string()).unwrap();
        assert_eq!(
            tests(&[("dense_sand", "d1")], "file"),
            ["masses/rigid_road", "load-sinkage/dense_sand", "drum-slip/rigid_road"]
        );
        std::fs::write(dir.join("results.json"), doc.to_string()).unwrap();
        // the soil file changed, or the material asked for differs: its tests run again
        assert_eq!(tests(&[("dense_sand", "d2")], "file"), ["masses/rigid_road"]);
        assert_eq!(tests(&[("dense_sand", "d1")], "j2"), ["masses/rigid_road"]);
        // loose_sand has no recorded fingerprint: not reused even when asked for
        assert_eq!(
            tests(&[("dense_sand", "d1"), ("loose_sand", "x")], "file"),
            ["masses/rigid_road", "load-sinkage/dense_sand"]
        );
        // the reused results carry this engine's fingerprint into the new results file
        let masses = load(&dir, "e1", "t1", "quick", AT_FILE, "file", &[]).unwrap();
        assert_eq!(masses[0].engine_fingerprint.as_deref(), Some("e1"));
        assert!(
            load(&dir, "e9", "t1", "quick", AT_FILE, "file", &[])
                .unwrap()
                .is_empty(),
            "another engine reuses nothing"
        );
        let e = load(&dir, "e1", "t2", "quick", AT_FILE, "file", &[]).unwrap_err();
        assert!(
            e.contains("tire_fingerprint") && e.contains("t1") && e.contains("t2"),
            "{e}"
        );
        // results at the tire file's pressure do not stand for another pressure's, and do for
        // the file's pressure given as a number
        let at = |given: f64| {
            let p = Inflation {
                given: Some(given),
                tire_file: 586e3,
            };
            load(&dir, "e1", "t1", "quick", p, "file", &[]).unwrap().len()
        };
        assert_eq!((at(550e3), at(586e3)), (0, 1));
        std::fs::remove_dir_all(&dir).ok();
    }
}
