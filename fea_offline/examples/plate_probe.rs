//! The plate test outside a regeneration. `PLATE_SURVEY=dense_sand,loose_sand` runs the
//! survey's 15 cm plate (Quick) per soil and writes `results.json` (for `fea_offline report`)
//! into `PLATE_OUT` (default `plate_results`); otherwise one plate with options from the
//! environment: `PLATE_SOIL` (dense_sand), `PLATE_MODEL` (drucker_prager | j2 | cam_clay; default: the file's), `PLATE_B` (0.075),
//! `PLATE_Z` (m), `PLATE_INC`, `PLATE_TOL`, `PLATE_FULL=1` (the Full mesh), printing the curve.
use fe_tire::soil::{self, SoilModel, plate::PlateOptions};
fn env(k: &str, d: &str) -> String {
    std::env::var(k).unwrap_or_else(|_| d.into())
}
fn main() {
    let model = std::env::var("PLATE_MODEL")
        .ok()
        .map(|m| SoilModel::from_name(&m).expect("PLATE_MODEL: j2, drucker_prager, mohr_coulomb or cam_clay"));
    if let Ok(list) = std::env::var("PLATE_SURVEY") {
        let mut results = Vec::new();
        for name in list.split(',') {
            let s = soil::load(name).unwrap();
            let m = model.unwrap_or(s.default_model);
            let r = soil::plate::plate_survey(&s, m, PlateOptions::quick(), "quick").unwrap();
            println!("{name} ({}): {:.1} s; {}", m.name(), r.wall_time_s, r.notes.join(" | "));
            for (k, v) in &r.info {
                println!("  {k} = {v:.5}");
            }
            results.push(fea_offline::pipeline::regenerate::result_json(&r, Vec::new()));
        }
        let out = std::path::PathBuf::from(env("PLATE_OUT", "plate_results"));
        std::fs::create_dir_all(&out).unwrap();
        let doc = serde_json::json!({"fidelity": "quick", "results": results, "fits": []});
        std::fs::write(out.join("results.json"), serde_json::to_string_pretty(&doc).unwrap()).unwrap();
        return;
    }
    let s = soil::load(&env("PLATE_SOIL", "dense_sand")).unwrap();
    let b: f64 = env("PLATE_B", "0.075").parse().unwrap();
    let q = if env("PLATE_FULL", "0") == "1" {
        PlateOptions::full()
    } else {
        PlateOptions::quick()
    };
    let o = PlateOptions {
        radii: vec![b],
        max_sinkage: env("PLATE_Z", "0.05").parse().unwrap(),
        increments: env("PLATE_INC", "9").parse().unwrap(),
        tolerance: env("PLATE_TOL", &q.tolerance.to_string()).parse().unwrap(),
        at_rest: env("SOIL_K0", "none") == "jaky",
        ..q
    };
    let c = soil::plate::plate_curve(&s, model.unwrap_or(s.default_model), b, &o).unwrap();
    println!(
        "{}{}",
        c.stats.summary(),
        c.stopped.map(|s| format!("; {s}")).unwrap_or_default()
    );
    for (z, p) in &c.points {
        println!("{:.5} {:.1}", z, p);
    }
}
