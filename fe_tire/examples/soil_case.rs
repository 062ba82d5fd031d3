//! One tire-on-soil test on a soil file (Quick fidelity unless `SOIL_FIDELITY=full`), for
//! diagnosis: always verbose (the rolls' per-increment diagnosis) and with the `SOIL_*` switches
//! below (`fea_offline test NAME --surface SOIL` runs the same tests for users):
//! `cargo run --release -p fe_tire --example soil_case -- <test: a soil test name, on_soil::SoilTest> <load N> [tire.toml] [soil]`
//! Progress on stderr; the result as JSON on stdout. `FEA_LOG=1` adds the Newton log,
//! `SOIL_MODEL=j2` the thesis's J2 soil instead of the file's default model, `SOIL_FIDELITY=full`
//! the Full meshes and tolerances instead of Quick. The rig's diagnosis switches
//! (`vtest::RigOptions::from_env`): `SOIL_PF=<contact penalty factor>`, `SOIL_SIDEWALL=0`,
//! `SOIL_K0=jaky` (at-rest start), `SOIL_ROLL=<travel m>,<increments>`, `SOIL_TORQUES=0,0.1`, `SOIL_FINE_DEPTH=<m>` (the rolling rigs' fine zone depth).
//! `SOIL_CHECKPOINTS=<dir>`: the rolling tests write their checkpoints there and continue from
//! the ones a killed run of the same case left (`vtest::checkpoint`), `SOIL_NONSYMMETRIC=lu-every-solve`
//! (or `gmres`) the solver of the non-symmetric tangents.

use fe_tire::on_soil as soil;
use fe_tire::soil::SoilModel;
use fe_tire::tire::*;
use fe_tire::vtest::{RigOptions, checkpoint::Checkpoints};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let test = a.get(1).map(String::as_str).unwrap_or("spindle-lateral-soil");
    let load: f64 = a.get(2).map(|s| s.parse().expect("load, N")).unwrap_or(RATED_LOAD);
    let tire_file = a.get(3).cloned().unwrap_or_else(|| {
        tires_dir()
            .join("rhd_315_80r22_5_calibrated.toml")
            .display()
            .to_string()
    });
    let soil_name = a.get(4).cloned().unwrap_or_else(|| "dense_sand".into());
    let desc = TireDescription::from_file(std::path::Path::new(&tire_file)).expect("tire file");
    let fidelity = match std::env::var("SOIL_FIDELITY").as_deref() {
        Ok("full") => Fidelity::Full,
        Ok("quick") | Err(_) => Fidelity::Quick,
        Ok(other) => panic!("SOIL_FIDELITY: quick or full, not {other}"),
    };
    let t0 = std::time::Instant::now();
    let tire = FeTire::build(&desc, desc.inflation_pressure, fidelity).expect("tire");
    eprintln!("tire built in {:.1} s", t0.elapsed().as_secs_f64());
    let s = soil::load(&soil_name).expect("soil");
    // `SOIL_MODEL=j2|drucker_prager` overrides the soil file's default model
    let model: SoilModel = std::env::var("SOIL_MODEL")
        .ok()
        .map(|m| SoilModel::from_name(&m).expect("SOIL_MODEL: j2, drucker_prager, mohr_coulomb or cam_clay"))
        .unwrap_or(s.default_model);
    let mut o = TestOptions::new(load, fidelity);
    o.verbose = true;
    o.soil_rig = RigOptions::from_env().unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    if let Ok(dir) = std::env::var("SOIL_CHECKPOINTS") {
        o.checkpoints = Some(Checkpoints {
            write: dir.into(),
            read: Vec::new(),
            tag: "soil_case".into(),
        });
    }
    if let Ok(name) = std::env::var("SOIL_NONSYMMETRIC") {
        o.nonsymmetric = Some(fe_engine::NonsymmetricSolve::from_name(&name).unwrap_or_else(|| {
            eprintln!(
                "error: SOIL_NONSYMMETRIC={name}: one of {}",
                fe_engine::NonsymmetricSolve::ALL.map(|s| s.name()).join(", ")
            );
            std::process::exit(2)
        }));
    }
    let t1 = std::time::Instant::now();
    let r = soil::run_test(test, &tire, &s, model, &o);
    let wall = t1.elapsed().as_secs_f64();
    match r {
        Ok(r) => {
            eprintln!(
                "{test} at {load:.0} N: converged in {wall:.1} s (the test's wall time, with the parts of earlier runs it continued: {:.1} s)",
                r.wall_time_s
            );
            for (k, v) in r.values.iter().chain(r.info.iter()) {
                eprintln!("  {k} = {v:.6e}");
            }
            eprintln!("  solver: {}", r.solver);
            for n in &r.notes {
                eprintln!("  note: {n}");
            }
        }
        Err(e) => {
            eprintln!("{test} at {load:.0} N: FAILED after {wall:.1} s: {e}");
            std::process::exit(1);
        }
    }
}
