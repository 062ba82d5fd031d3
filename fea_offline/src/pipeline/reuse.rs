//! `regenerate --reuse DIR`: the results of an earlier run (its `results.json` and target
//! histories) stand in for the tests they cover, when that run used the same tire file
//! (content digest), fidelity and soil material. A long regeneration can then be resumed or
//! extended to another surface or load without rerunning what is already done.

use fe_tire::tire::{Curve, MeshStats, VirtualTestResult};
use ring_model::fit::{FitTest, Target};
use serde_json::Value;
use std::path::Path;

/// FNV-1a 64-bit digest of a file's bytes (stable across builds and platforms).
pub fn digest(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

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

/// The revision of a test's method: raised when a test's method changes so that results of the
/// old method are not reused (`load` skips a result whose recorded revision differs; results
/// written before revisions were recorded are revision 0). Revision 1 of the road's drum-slip
/// and steering tests (stop 26): steady-state transport, replacing the extrapolated 30°
/// Lagrangian rolls.
pub fn method_revision(test: &str) -> u64 {
    match test {
        "drum-slip" | "steering" => 1,
        _ => 0,
    }
}

/// The results of the run in `dir` that match `tire_digest` and `fidelity` (else an error:
/// reusing it would mix two tires in one table); its results on a soil only if its soil
/// material is `soil_model` and that soil's file had the same content digest
/// (`soil_digests`: name, digest), so that an edited soil file's tests run again.
pub fn load(
    dir: &Path,
    tire_digest: &str,
    fidelity: &str,
    soil_model: &str,
    soil_digests: &[(String, String)],
) -> Result<Vec<VirtualTestResult>, String> {
    let file = dir.join("results.json");
    let text = std::fs::read_to_string(&file).map_err(|e| format!("--reuse {}: cannot read: {e}", file.display()))?;
    let doc: Value =
        serde_json::from_str(&text).map_err(|e| format!("--reuse {}: not a results file: {e}", file.display()))?;
    for (key, want) in [("tire_digest", tire_digest), ("fidelity", fidelity)] {
        let got = doc[key].as_str().unwrap_or("(none)");
        if got != want {
            return Err(format!(
                "--reuse {}: {key} is `{got}`, this run's is `{want}`: the results are not of the same tire and fidelity",
                file.display()
            ));
        }
    }
    // the soil material matters to the soil tests only
    let same_soil = doc["soil_model"].as_str() == Some(soil_model);
    let mut out = Vec::new();
    for r in doc["results"].as_array().into_iter().flatten() {
        let surface = r["surface"].as_str().unwrap_or("");
        if surface != "rigid_road" {
            let now = soil_digests.iter().find(|(n, _)| n == surface).map(|(_, d)| d.as_str());
            if !same_soil || now.is_none() || doc["soil_digests"][surface].as_str() != now {
                continue;
            }
        }
        let s = |k: &str| r[k].as_str().unwrap_or("").to_string();
        if r["method_revision"].as_u64().unwrap_or(0) != method_revision(&s("test")) {
            continue;
        }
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
        // an earlier reuse's note is replaced by this one
        v.notes = r["notes"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|n| n.as_str())
            .filter(|n| !n.starts_with("reused from"))
            .map(Into::into)
            .collect();
        v.commit = r["commit"].as_str().map(Into::into);
        v.notes
            .push("reused from an earlier run (regenerate --reuse; its commit is the test's)".into());
        for t in r["targets"].as_array().into_iter().flatten() {
            let (Some(name), Some(f)) = (t["test"].as_str(), t["file"].as_str()) else {
                continue;
            };
            let test = FitTest::from_name(name)
                .ok_or_else(|| format!("--reuse {}: unknown target test `{name}`", file.display()))?;
            let surface = t["surface"].as_str().unwrap_or(&v.surface).to_string();
            v.targets
                .push(Target::read_csv(&dir.join(f), test, &surface).map_err(|e| format!("--reuse: {e}"))?);
        }
        out.push(v);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A soil's results are reused only with the same soil file content (and material); the
    /// road's regardless; a different tire is an error.
    #[test]
    fn soil_results_are_reused_only_from_the_same_soil_file() {
        let dir = std::env::temp_dir().join(format!("fea_reuse_test_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let doc = serde_json::json!({"tire_digest": "t1", "fidelity": "quick", "soil_model": "file",
            "soil_digests": {"dense_sand": "d1"},
            "results": [{"test": "masses", "surface": "rigid_road", "load_N": 18911.0},
                        {"test": "load-sinkage", "surface": "dense_sand", "load_N": 18911.0},
                        {"test": "load-sinkage", "surface": "loose_sand", "load_N": 18911.0}]});
        std::fs::write(dir.join("results.json"), doc.to_string()).unwrap();
        let tests = |digests: &[(&str, &str)], model: &str| -> Vec<String> {
            let d: Vec<(String, String)> = digests.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
            load(&dir, "t1", "quick", model, &d)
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
            .push(serde_json::json!({"test": "steering", "surface": "rigid_road", "load_N": 18911.0}));
        old["results"].as_array_mut().unwrap().push(serde_json::json!({"test": "drum-slip", "surface": "rigid_road", "load_N": 18911.0, "method_revision": method_revision("drum-slip")}));
        std::fs::write(dir.join("results.json"), old.to_string()).unwrap();
        assert_eq!(
            tests(&[("dense_sand", "d1")], "file"),
            ["masses/rigid_road", "load-sinkage/dense_sand", "drum-slip/rigid_road"]
        );
        std::fs::write(dir.join("results.json"), doc.to_string()).unwrap();
        // the soil file changed, or the material asked for differs: its tests run again
        assert_eq!(tests(&[("dense_sand", "d2")], "file"), ["masses/rigid_road"]);
        assert_eq!(tests(&[("dense_sand", "d1")], "j2"), ["masses/rigid_road"]);
        // loose_sand has no recorded digest: not reused even when asked for
        assert_eq!(
            tests(&[("dense_sand", "d1"), ("loose_sand", "x")], "file"),
            ["masses/rigid_road", "load-sinkage/dense_sand"]
        );
        let e = load(&dir, "t2", "quick", "file", &[]).unwrap_err();
        assert!(e.contains("tire_digest") && e.contains("t1") && e.contains("t2"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
