//! One tire-on-soil test on a soil file, for diagnosis: always verbose (the rolls'
//! per-increment diagnosis), with the rig's diagnosis settings from the command line
//! (`fea_offline test NAME --surface SOIL` runs the same tests for users):
//!
//! `cargo run --release -p fe_tire --example soil_case -- [TEST [LOAD_N [TIRE_FILE [SOIL]]]] [options]`
//!
//! TEST: a soil test name (`on_soil::SoilTest`, default `spindle-lateral-soil`); LOAD_N default
//! the thesis's 18 911 N; the calibrated tire and `dense_sand` by default. Progress and the
//! result on stderr; `FEA_LOG=1` adds the Newton log. Options:
//! - `--full`: the Full meshes and tolerances instead of Quick;
//! - `--model NAME`: `j2`, `drucker_prager`, `mohr_coulomb` or `cam_clay` instead of the soil
//!   file's default model;
//! - `--checkpoints DIR`: the rolling tests write their checkpoints there and continue from the
//!   ones a killed run of the same case left (`vtest::checkpoint`);
//! - `--nonsymmetric NAME`: the solver of the non-symmetric tangents (`lu`, `lu-every-solve`,
//!   `gmres`);
//! - the rig's settings (`vtest::RigOptions::from_settings`): `--pf FACTOR` (contact penalty
//!   factor), `--sidewall 0`, `--k0 jaky` (at-rest start), `--roll TRAVEL_M,INCREMENTS`,
//!   `--torques 0,0.1` (fractions of Fz R0), `--fine-depth M` (the rolling rigs' fine zone);
//! - `--check`: assert the test's physical facts (below) and exit with status 1 if one fails.
//!
//! The facts `--check` asserts: spindle lateral on soil (on dense sand with
//! `--model drucker_prager` ≈ 4.5 min at Quick): kl,tot,soil and cl,soil positive, the release
//! oscillates with 0 < ξ < 1 and the plastic soil keeps a residual offset between 0 and the
//! static offset. Traction on soil (≈ 30 min at Quick on the default Cam-clay dense sand): the
//! torque's added traction is the torque over a lever between the loaded radius (above 0.8 R0)
//! and R0 (moment balance about the axle), the driven wheel turns faster than the free one
//! (κ > 0), kk,soil and fr,soil are positive, the towed wheel skids (Rr,soil > R0, SOIL.md) and
//! 0 < a_soil < R0.

use fe_tire::on_soil as soil;
use fe_tire::soil::SoilModel;
use fe_tire::tire::*;
use fe_tire::vtest::{RigOptions, checkpoint::Checkpoints};
use std::collections::HashMap;

/// The rig settings' options (`--NAME VALUE`, `RigOptions::from_settings`).
const RIG_SETTINGS: [&str; 6] = ["pf", "sidewall", "k0", "roll", "torques", "fine-depth"];

fn main() {
    let mut args = std::env::args().skip(1);
    let mut positional: Vec<String> = Vec::new();
    let mut fidelity = Fidelity::Quick;
    let mut model_name: Option<String> = None;
    let mut checkpoints: Option<String> = None;
    let mut nonsymmetric: Option<String> = None;
    let mut settings: HashMap<String, String> = HashMap::new();
    let mut check = false;
    while let Some(a) = args.next() {
        let mut value = |flag: &str| {
            args.next()
                .unwrap_or_else(|| fail(&format!("{flag}: expected a value")))
        };
        match a.as_str() {
            "--full" => fidelity = Fidelity::Full,
            "--check" => check = true,
            "--model" => model_name = Some(value("--model")),
            "--checkpoints" => checkpoints = Some(value("--checkpoints")),
            "--nonsymmetric" => nonsymmetric = Some(value("--nonsymmetric")),
            s if s.strip_prefix("--").is_some_and(|k| RIG_SETTINGS.contains(&k)) => {
                let v = value(s);
                settings.insert(s[2..].to_string(), v);
            }
            s if s.starts_with("--") => fail(&format!("unknown option {s}")),
            s => positional.push(s.to_string()),
        }
    }
    let test = positional.first().map(String::as_str).unwrap_or("spindle-lateral-soil");
    let load: f64 = positional
        .get(1)
        .map(|s| s.parse().unwrap_or_else(|_| fail("LOAD_N: expected a number")))
        .unwrap_or(RATED_LOAD);
    let tire_file = positional.get(2).cloned().unwrap_or_else(|| {
        tires_dir()
            .join("rhd_315_80r22_5_calibrated.toml")
            .display()
            .to_string()
    });
    let soil_name = positional.get(3).cloned().unwrap_or_else(|| "dense_sand".into());
    let desc = TireDescription::from_file(std::path::Path::new(&tire_file)).unwrap_or_else(|e| fail(&e.to_string()));
    let t0 = std::time::Instant::now();
    let tire = FeTire::build(&desc, desc.inflation_pressure, fidelity).unwrap_or_else(|e| fail(&e.to_string()));
    eprintln!("tire built in {:.1} s", t0.elapsed().as_secs_f64());
    let s = soil::load(&soil_name).unwrap_or_else(|e| fail(&e.to_string()));
    let model: SoilModel = match model_name {
        Some(m) => {
            SoilModel::from_name(&m).unwrap_or_else(|| fail("--model: j2, drucker_prager, mohr_coulomb or cam_clay"))
        }
        None => s.default_model,
    };
    let mut o = TestOptions::new(load, fidelity);
    o.verbose = true;
    o.soil_rig = RigOptions::from_settings(|k| settings.get(k).cloned()).unwrap_or_else(|e| fail(&e));
    if let Some(dir) = checkpoints {
        o.checkpoints = Some(Checkpoints {
            write: dir.into(),
            read: Vec::new(),
            tag: "soil_case".into(),
        });
    }
    if let Some(name) = nonsymmetric {
        o.nonsymmetric = Some(fe_engine::NonsymmetricSolve::from_name(&name).unwrap_or_else(|| {
            fail(&format!(
                "--nonsymmetric {name}: one of {}",
                fe_engine::NonsymmetricSolve::ALL.map(|s| s.name()).join(", ")
            ))
        }));
    }
    let t1 = std::time::Instant::now();
    let r = soil::run_test(test, &tire, &s, model, &o);
    let wall = t1.elapsed().as_secs_f64();
    let r = match r {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{test} at {load:.0} N: FAILED after {wall:.1} s: {e}");
            std::process::exit(1);
        }
    };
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
    if check {
        let failed = facts(test, &r, tire.r0);
        for f in &failed {
            eprintln!("check failed: {f}");
        }
        if !failed.is_empty() {
            std::process::exit(1);
        }
        eprintln!("{test}: every checked fact holds");
    }
}

/// The facts of the test that fail (empty: all hold; a test without checked facts: an error).
fn facts(test: &str, r: &VirtualTestResult, r0: f64) -> Vec<String> {
    let v = |k: &str| r.value(k).or_else(|| r.info_value(k)).unwrap_or(f64::NAN);
    let mut checks: Vec<(bool, String)> = Vec::new();
    match test {
        "spindle-lateral-soil" => {
            let (kl, cl) = (v("kl_tot_soil"), v("cl_soil"));
            checks.push((kl > 0.0 && cl > 0.0, format!("kl {kl}, cl {cl} positive")));
            let xi = v("spindle_soil_xi");
            checks.push((xi > 0.0 && xi < 1.0, format!("0 < ξ {xi} < 1")));
            let (y_ss, y_eq) = (
                v("spindle_soil_static_y_m"),
                v("spindle_soil_equilibrium_after_release_m"),
            );
            checks.push((
                y_eq > 0.0 && y_eq < y_ss,
                format!("0 < residual {y_eq} m < static {y_ss} m"),
            ));
        }
        "traction-soil" => {
            let (torque, dfx) = (v("case1_torque_Nm"), v("case1_delta_fx_N"));
            checks.push((
                dfx > torque / r0 && dfx < torque / (0.8 * r0),
                format!("ΔFx {dfx} N for {torque} N m between T/R0 and T/(0.8 R0), R0 {r0} m"),
            ));
            let kappa = v("case1_kappa");
            checks.push((kappa > 0.0, format!("κ {kappa} > 0")));
            let (kk, fr, rr, a) = (v("kk_soil"), v("fr_soil"), v("rr_soil"), v("a_soil"));
            checks.push((kk > 0.0, format!("kk_soil {kk} > 0")));
            checks.push((fr > 0.0, format!("fr_soil {fr} > 0")));
            checks.push((rr > r0, format!("rr_soil {rr} m > R0 {r0} m")));
            checks.push((a > 0.0 && a < r0, format!("0 < a_soil {a} m < R0")));
        }
        _ => checks.push((
            false,
            format!("no facts are checked for {test} (spindle-lateral-soil, traction-soil)"),
        )),
    }
    checks.into_iter().filter(|(ok, _)| !ok).map(|(_, m)| m).collect()
}

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(2)
}
