//! `fea_offline regenerate --quick` end to end (run by CI): the FE virtual tests on the road
//! and on dense sand at the thesis's load, both identifications, the tables and the report.
//! One regeneration is shared by the assertions (the FE runs once). Each assertion is a
//! physical or numerical fact with its tolerance stated.

mod common;
use common::{check_release, rel};

use fe_tire::soil::SoilModel;
use fe_tire::tire::Fidelity;
use fe_tire::tire::{TireDescription, VirtualTestResult};
use fea_offline::pipeline::regenerate::{self, Method, Options, Outcome, Progress};
use ring_model::fit::FitTest;
use ring_model::model::ModelOptions;
use ring_model::paramfile::ParamSet;
use ring_model::virtual_tests::{self as vt, Context, Kind, Report, ScenarioConfig};
use std::path::PathBuf;
use std::sync::OnceLock;

const LOAD: f64 = 18_911.0;

struct Quiet;
impl Progress for Quiet {
    fn message(&self, _: &str) {}
    fn begin(&self, _: usize) {}
    fn finished(&self, line: &str) {
        eprintln!("{line}");
    }
}

fn tire_file() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tires");
    let cal = dir.join("rhd_315_80r22_5_calibrated.toml");
    if cal.exists() {
        cal
    } else {
        dir.join("rhd_315_80r22_5.toml")
    }
}

fn work_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("fea_regenerate_quick_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn options(dir: &std::path::Path) -> Options {
    Options {
        tire: tire_file(),
        surfaces: vec!["rigid_road".into(), "dense_sand".into()],
        loads: vec![LOAD],
        pressure: None,
        fidelity: Fidelity::Quick,
        method: Method::Fit,
        out: dir.join("tables").join("fe_quick.toml"),
        results: dir.join("results"),
        jobs: 2,
        name: None,
        // the pipeline on the soil model the rest of this suite runs fastest: Drucker–Prager
        // (dense sand's default, Cam-clay, takes ≈ 4× as long in the spindle lateral test on
        // soil, ≈ 15 min of this binary; the committed tables run it, SOIL.md)
        soil_model: Some(SoilModel::DruckerPrager),
        reuse: Vec::new(),
        verbose: false,
        survey: vec!["dense_sand".into()],
        soil_rolling: Vec::new(),
        nonsymmetric: Default::default(),
    }
}

/// The one regeneration of this file.
fn run() -> &'static (Options, Outcome) {
    static R: OnceLock<(Options, Outcome)> = OnceLock::new();
    R.get_or_init(|| {
        let o = options(&work_dir());
        let t0 = std::time::Instant::now();
        let out = regenerate::run(&o, &Quiet).unwrap_or_else(|e| panic!("regenerate --quick: {e}"));
        eprintln!("regenerate --quick: {:.1} s", t0.elapsed().as_secs_f64());
        (o, out)
    })
}

/// A test's result of the shared regeneration.
fn result(test: &str, surface: &str) -> &'static VirtualTestResult {
    let (_, out) = run();
    out.results
        .iter()
        .find(|r| r.test == test && r.surface == surface && (r.load - LOAD).abs() < 1e-6)
        .unwrap_or_else(|| panic!("no {test} on {surface}"))
}

fn find<'r>(reports: &'r [Report], surface: &str, test: &str, name: &str) -> &'r vt::Quantity {
    reports
        .iter()
        .find(|r| r.surface == surface && r.test == test)
        .and_then(|r| r.get(name))
        .unwrap_or_else(|| panic!("no {name} from {test} on {surface}"))
}

#[test]
fn quick_regeneration_tables_round_trip_through_ringsim_identify() {
    let (o, out) = run();
    // the table and its sibling (the other identification) are written and read back as files
    let main = ParamSet::from_file(&o.out).unwrap();
    let sibling = o.out.with_file_name("fe_quick_thesis_method.toml");
    let thesis = ParamSet::from_file(&sibling).unwrap();
    assert_eq!(main.surface_names(), vec!["rigid_road", "dense_sand"]);
    assert!(
        main.provenance
            .iter()
            .any(|(k, v)| k == "identification" && v.starts_with("fit"))
    );
    assert!(
        thesis
            .provenance
            .iter()
            .any(|(k, v)| k == "identification" && v.starts_with("thesis"))
    );
    assert!(main.provenance.iter().any(|(k, _)| k == "commit"));
    // the table names the engine that ran its tests
    let engine = fea_offline::pipeline::provenance::engine().unwrap();
    assert!(
        main.provenance
            .iter()
            .any(|(k, v)| k == "engine_fingerprint" && v == engine)
    );
    assert!(
        main.provenance
            .iter()
            .any(|(k, v)| k.starts_with("test_drop_rigid_road") && v.contains("equations"))
    );
    // the soil is named by its file, the file's content fingerprint and the material the tests used
    let soil_file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("soils/dense_sand.toml");
    let fingerprint = fea_offline::pipeline::provenance::file_fingerprint(&soil_file).unwrap();
    let soil = main
        .provenance
        .iter()
        .find(|(k, _)| k == "soil_dense_sand")
        .map(|(_, v)| v.as_str())
        .unwrap_or("(none)");
    assert!(
        soil.starts_with("fea_offline/soils/dense_sand.toml (content fingerprint ")
            && soil.contains(&fingerprint)
            && soil.contains("drucker_prager")
            && soil.contains("friction angle 29.00 deg"),
        "{soil}"
    );
    // no temporary file is left next to the tables
    for e in std::fs::read_dir(o.out.parent().unwrap()).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().to_string();
        assert!(!n.starts_with('.'), "left over: {n}");
    }
    // `ringsim identify` on the regenerated set: the ring model's virtual tests give back the
    // table's stiffnesses as they do on the corrected set (3 %: the acceptance test's bound)
    for set in [&main, &thesis] {
        let ctx = |s: &str| {
            Context::new(
                set,
                s,
                LOAD,
                ModelOptions::default(),
                ScenarioConfig::default(),
                1e-3,
                ring_model::integrate::DEFAULT_INTERNAL_STEP,
            )
            .unwrap()
        };
        let reports = vt::identify_all(&[ctx("rigid_road"), ctx("dense_sand")]).unwrap();
        for (s, t, n) in [
            ("rigid_road", "drop", "ktot"),
            ("rigid_road", "rotation", "kbtheta"),
            ("rigid_road", "lateral", "kby"),
            ("rigid_road", "tilt", "kbgamma"),
            ("rigid_road", "spindle-lateral", "kl"),
            ("rigid_road", "drum-slip", "kk"),
            ("rigid_road", "steering", "kf"),
            ("dense_sand", "drop", "ktot_soil"),
            ("dense_sand", "spindle-lateral", "kl_tot_soil"),
            ("dense_sand", "traction", "kk_soil"),
            ("dense_sand", "steering", "kf_soil"),
        ] {
            let q = find(&reports, s, t, n);
            assert_eq!(q.kind, Kind::Stiffness);
            let d = q.rel_diff().unwrap();
            assert!(
                d.abs() < 0.03,
                "{}: {n} on {s} from {t}: {} vs {} ({d:+.4})",
                set.name,
                q.value,
                q.set_value.unwrap()
            );
        }
    }
    let _ = out;
}

#[test]
fn quick_regeneration_identifies_physical_values() {
    let (_, out) = run();
    let road = out.set.resolve("rigid_road", LOAD).unwrap();
    let get = |k: &str| vt::set_value(&road, k).unwrap_or_else(|| panic!("no {k}"));
    // ktot = kbz ⊕ kvr and the calibration's target: the Quick mesh is calibrated at Full, the
    // Quick–Full difference of ktot is ≈ 5 % (TIRE.md), 10 % allowed
    let ktot = ring_model::identify::series(get("kbz"), get("kvr"));
    assert!((ktot / 765.85e3 - 1.0).abs() < 0.10, "ktot {ktot}");
    // the spindle sees the sidewall and the contact in series: softer than the rigid-tread kby
    assert!(get("kl") < get("kby"), "kl {} kby {}", get("kl"), get("kby"));
    // on sand the vertical and lateral springs are softer than on the road
    let sand = out.set.resolve("dense_sand", LOAD).unwrap();
    let gs = |k: &str| vt::set_value(&sand, k).unwrap_or_else(|| panic!("no {k}"));
    assert!(gs("ktot_soil") < ktot);
    assert!(gs("kl_tot_soil") < get("kl"));
    // every fitted value is positive; the fitted ring model's free responses decay as the FE
    // tire's (decay ratio within 10 %, the fit's goal, every test the fit used), and its drop and spindle test
    // oscillate at the FE's frequencies (within 5 %: the vertical and lateral splits are fitted).
    // The tread drop and the rim-fixed lateral test are not tests of the fitted model (their
    // frequencies follow the splits): reported, not asserted.
    for f in &out.fits {
        for p in &f.result.parameters {
            assert!(p.fitted > 0.0 && p.fitted.is_finite(), "{} {}", p.key, p.fitted);
        }
        for split in [ring_model::fit::VERTICAL_SPLIT, ring_model::fit::LATERAL_SPLIT] {
            assert!(
                f.result.parameters.iter().any(|p| p.key == split),
                "the split {split} is fitted"
            );
        }
        for m in &f.matches {
            eprintln!(
                "{:?} on {}: FE {:?} thesis {:?} fitted {:?}",
                m.test, m.surface, m.target, m.thesis_method, m.fitted
            );
            if matches!(m.test, FitTest::TreadDrop | FitTest::Lateral) {
                continue;
            }
            let (fe, fit) = (m.target.unwrap(), m.fitted.unwrap());
            let (df, dd) = (
                fit.frequency_hz / fe.frequency_hz - 1.0,
                fit.decay_ratio / fe.decay_ratio - 1.0,
            );
            assert!(
                dd.abs() < 0.10,
                "{:?} on {}: decay {} vs FE {}",
                m.test,
                m.surface,
                fit.decay_ratio,
                fe.decay_ratio
            );
            if matches!(m.test, FitTest::Drop | FitTest::SpindleLateral) && m.surface == "rigid_road" {
                assert!(
                    df.abs() < 0.05,
                    "{:?}: {} Hz vs FE {} Hz",
                    m.test,
                    fit.frequency_hz,
                    fe.frequency_hz
                );
            }
        }
    }
    // the split keeps ktot: kbz ⊕ kvr of the fitted table is the thesis-method table's
    let thesis = out.other.resolve("rigid_road", LOAD).unwrap();
    let kt = |r: &ring_model::paramfile::Resolved| {
        ring_model::identify::series(vt::set_value(r, "kbz").unwrap(), vt::set_value(r, "kvr").unwrap())
    };
    assert!((kt(&road) / kt(&thesis) - 1.0).abs() < 1e-9);
    // the lateral split keeps the spindle test's kl
    assert_eq!(get("kl"), vt::set_value(&thesis, "kl").unwrap());
}

#[test]
fn quick_regeneration_report_has_every_figure() {
    let (o, _) = run();
    let dir = o.results.join("report");
    let files = fea_offline::pipeline::report::write_report(&o.results.join("results.json"), &o.out, &dir).unwrap();
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for needle in [
        "## Parameters on `rigid_road`",
        "## Parameters on `dense_sand`",
        "| `ktot_soil` |",
        "## Model-based fit",
        "load-deflection",
        "Fy(α)",
        "Mz(α)",
        "load-sinkage",
        "## Motion resistance",
    ] {
        assert!(md.contains(needle), "report lacks `{needle}`");
    }
    // every figure the report links exists and is an SVG
    let svgs: Vec<&PathBuf> = files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    assert!(svgs.len() >= 10, "{} figures", svgs.len());
    for p in svgs {
        assert!(
            std::fs::read_to_string(p).unwrap().starts_with("<svg"),
            "{}",
            p.display()
        );
    }
}

#[test]
fn bad_inputs_fail_before_any_fe_and_write_nothing() {
    let dir = work_dir().join("bad");
    let mut o = options(&dir);
    o.surfaces = vec!["rigid_road".into(), "peat_bog".into()];
    let e = regenerate::run(&o, &Quiet).unwrap_err();
    assert!(e.contains("peat_bog"), "{e}");
    let mut o = options(&dir);
    o.loads = vec![-5.0];
    assert!(regenerate::run(&o, &Quiet).unwrap_err().contains("--loads"));
    let mut o = options(&dir);
    o.surfaces = vec!["dense_sand".into()];
    assert!(regenerate::run(&o, &Quiet).unwrap_err().contains("rigid_road"));
    assert!(
        !o.out.exists() && !dir.join("results").exists(),
        "nothing may be written"
    );
}

// ---- the soil tests' physical facts (on the regeneration's results)

/// Load–sinkage on dense sand (Drucker–Prager, Quick): ksoil and ktot,soil positive with
/// ktot,soil below ksoil (in series with the tire), the sinkage rising with the load, the test
/// reaching beyond its load, the load balance within 1 %; the motion-resistance case (1.5 bar,
/// 6 kN) sinks less than the 85 psi tire at 18.9 kN and has a positive compaction resistance
/// with a coefficient well below 1.
#[test]
fn load_sinkage_and_motion_resistance_on_dense_sand() {
    let r = result("load-sinkage", "dense_sand");
    let k = r.value("ksoil").unwrap();
    let kt = r.value("ktot_soil").unwrap();
    assert!(k > 0.0 && kt > 0.0 && kt < k, "ksoil {k}, ktot_soil {kt}");
    let c = &r.curves[0];
    for w in c.x.windows(2) {
        assert!(w[1] >= w[0] - 1e-4, "sinkage not increasing: {:?}", c.x);
    }
    assert!(c.y.last().unwrap() > &LOAD);
    let res = r.info_value("load_balance_residual_N").unwrap();
    assert!(res.abs() < 0.01 * LOAD, "load balance residual {res} N");
    let z_85 = r.info_value("sinkage_at_load_m").unwrap();
    let (_, out) = run();
    let m = out
        .results
        .iter()
        .find(|r| r.test == "motion-resistance" && r.surface == "dense_sand")
        .expect("no motion-resistance on dense_sand");
    let mr = m.value("motion_resistance").unwrap();
    let cf = m.value("motion_resistance_coefficient").unwrap();
    assert!(mr > 0.0 && cf > 0.0 && cf < 1.0, "{mr} {cf}");
    let z0 = m.info_value("sinkage_z0_m").unwrap();
    assert!(z0 > 0.0 && z0 < z_85, "z0 {z0} vs {z_85}");
}

/// The load–sinkage test's loaded state (VTK) has the mesh's nodes and the sand under the tire
/// has yielded: the Drucker–Prager sand's surface under the loaded patch is beyond its elastic
/// range (plastic strain > 1e-4).
#[test]
fn the_loaded_sand_has_yielded_in_its_vtk_state() {
    let r = result("load-sinkage", "dense_sand");
    let file = r
        .vtk
        .iter()
        .find(|p| p.ends_with("load_sinkage_loaded.vtu"))
        .unwrap_or_else(|| panic!("no loaded state in {:?}", r.vtk));
    let vtu = std::fs::read_to_string(file).unwrap();
    assert!(
        vtu.contains(&format!("NumberOfPoints=\"{}\"", r.mesh.nodes)),
        "{} nodes",
        r.mesh.nodes
    );
    let ep = vtu
        .split("Name=\"eq_plastic_strain\"")
        .nth(1)
        .expect("plastic strain field");
    let ep = &ep[ep.find('>').unwrap() + 1..ep.find("</DataArray>").unwrap()];
    let max = ep
        .split_whitespace()
        .map(|v| v.parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    assert!(max > 1e-4, "largest plastic strain {max}");
}

// ---- the road tests' physical facts (on the regeneration's results)

#[test]
fn load_deflection_and_footprint() {
    let r = result("load-deflection", "rigid_road");
    let k = r.value("ktot").unwrap();
    // the curve passes through the test load, and its secant is below the tangent (the tire
    // stiffens with load: growing footprint); the ramp reaches twice the load (0–37.8 kN)
    let d = r.info_value("static_deflection_m").unwrap();
    let c = &r.curves[0];
    let i = c.y.iter().position(|&f| f >= LOAD).unwrap();
    let d_interp = c.x[i - 1] + (LOAD - c.y[i - 1]) / (c.y[i] - c.y[i - 1]) * (c.x[i] - c.x[i - 1]);
    assert!(rel(d_interp, d) < 0.01, "{d_interp} vs {d}");
    assert!(LOAD / d < k, "secant {} ≥ tangent {k}", LOAD / d);
    assert!(*c.y.last().unwrap() >= 2.0 * LOAD);
    // the drum test's flat-road footprint at the same load: the same deflection (1 %), and a
    // half contact length between 6 and 16 cm (the thesis's 11.4 cm)
    let f = result("drum-slip", "rigid_road");
    assert!(rel(f.info_value("road_static_deflection_m").unwrap(), d) < 0.01);
    let a = f.value("a").unwrap();
    assert!(a > 0.06 && a < 0.16, "half contact length {a}");
}

#[test]
fn tread_band_drop_is_damped_by_the_rubber_loss_factor() {
    let r = result("drop", "rigid_road");
    let desc = TireDescription::from_file(&tire_file()).unwrap();
    // the band's bounce is damped by the rubber's loss factor η at the bounce frequency:
    // ξ ≈ η/2 for strain energy in rubber; the penalty contact carries part of the compliance
    // without loss and HHT adds ≈ 0.004 at 16 steps per period: 0.3 η/2 … 1.2 η/2
    let eta = desc.damping.loss_factor;
    let xi = r.info_value("xi_tread").unwrap();
    assert!(xi > 0.3 * eta / 2.0 && xi < 1.2 * eta / 2.0, "ξ {xi}");
    let kvr = r
        .value("kvr")
        .or_else(|| result("tread-only", "rigid_road").value("kvr"))
        .unwrap();
    assert!(kvr > 3e6 && kvr < 5e7, "kvr {kvr}");
    let t = r.targets.iter().find(|t| t.test == FitTest::TreadDrop).unwrap();
    assert!(
        (t.value[0] - t.value.iter().copied().fold(f64::MIN, f64::max)).abs() < 1e-9,
        "the tread starts touching, at rest"
    );
    // the tire drop starts at rest R0 + 20 mm above the road (the ring model's drop)
    let d = r.targets.iter().find(|t| t.test == FitTest::Drop).unwrap();
    assert!((d.value[0] - (0.546 + 0.02)).abs() < 3e-3, "{}", d.value[0]);
    let xi = r.info_value("xi_tot").unwrap();
    assert!(xi > 0.0 && xi < 0.2, "ξtot {xi}");
}

#[test]
fn sidewall_release_tests() {
    let cfg = ScenarioConfig::default().sidewall;
    let r = result("rotation", "rigid_road");
    let k = r.value("kbtheta").unwrap();
    // ω² Iby uses the crown's inertia only; the moving part of the sidewall adds a few per cent
    // of effective inertia, so the dynamic estimate is a little below the static (≤ 10 %)
    let kd = r.info_value("rotation_omega2_inertia").unwrap();
    assert!(kd < k * 1.02 && kd > 0.9 * k, "static {k}, ω² I {kd}");
    check_release(&r.targets[0], FitTest::Rotation, cfg.ramp + cfg.hold);
    for (test, fit, key) in [("lateral", FitTest::Lateral, "kby"), ("tilt", FitTest::Tilt, "kbgamma")] {
        let r = result(test, "rigid_road");
        assert!(r.value(key).unwrap() > 0.0);
        check_release(&r.targets[0], fit, cfg.ramp + cfg.hold);
    }
    let r = result("spindle-lateral", "rigid_road");
    let kl = r.value("kl").unwrap();
    assert!(kl > 1e5 && kl < 2e6, "kl {kl}");
    let cfg = ScenarioConfig::default().spindle;
    check_release(&r.targets[0], FitTest::SpindleLateral, cfg.ramp + cfg.hold);
}

#[test]
fn rolling_tests() {
    let d = result("drum-slip", "rigid_road");
    let kk = d.value("kk").unwrap();
    assert!(kk > 3e4 && kk < 2e6, "kk {kk}");
    // the drum's effective rolling radius lies between the loaded radius and R0
    let rr = d.info_value("drum_effective_rolling_radius_m").unwrap();
    assert!(rr < 0.546 && rr > 0.546 - 0.05, "Rr {rr}");
    let s = result("steering", "rigid_road");
    let kf = s.value("kf").unwrap();
    assert!(kf > 2e4 && kf < 2e6, "kf {kf}");
    // |Fy| grows with the slip angle, below the friction limit μ Fz
    let c = s.curves.iter().find(|c| c.name == "Fy(α)").unwrap();
    let mag: Vec<f64> = c.y.iter().map(|y| (y - c.y[0]).abs()).collect();
    assert!(mag.windows(2).all(|w| w[1] > w[0]), "{:?}", c.y);
    assert!(*mag.last().unwrap() < 0.8 * LOAD * 1.05);
    // steady rolling: the flat road's longer patch (the drum's convex surface shortens it)
    // gives the larger longitudinal slip stiffness
    let kk_road = s.info_value("kk_road_N").unwrap();
    assert!(kk_road > kk, "kk on the road {kk_road} vs on the drum {kk}");
    // the aligning moment opposes the slip angle (kM > 0) with a pneumatic trail behind the
    // contact centre and inside the patch (brush model: a/3 in full adhesion)
    let km = s.value("km").unwrap();
    let trail = km / kf;
    let a = d.value("a").unwrap();
    assert!(trail > 0.0 && trail < a, "trail {trail} m, a {a} m");
}

#[test]
fn modes_of_the_loaded_tire() {
    let r = result("modes", "rigid_road");
    let fl = r.info_value("mode_longitudinal_1_Hz").unwrap();
    let fv = r.info_value("mode_vertical_1_Hz").unwrap();
    assert!(fl > 5.0 && fl < 200.0 && fv > 5.0 && fv < 300.0, "{fl} {fv}");
}

/// A soil given as a file path (a user's new soil) labels its table surface with the soil's own
/// name, and `--reuse` of a run on the same soil file content stands in for all its tests: the
/// table is rebuilt from the shared regeneration's results without any FE, with the same soil
/// parameters (to the digit: the same results through the same identification).
#[test]
fn a_soil_file_path_regenerates_under_its_name_and_reuses_unchanged_results() {
    let (o, out) = run();
    let d = work_dir().join("by_path");
    std::fs::create_dir_all(&d).unwrap();
    let soil_copy = d.join("my_dense_sand.toml");
    std::fs::copy(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("soils/dense_sand.toml"),
        &soil_copy,
    )
    .unwrap();
    let path = soil_copy.display().to_string();
    let o2 = Options {
        surfaces: vec!["rigid_road".into(), path.clone()],
        survey: vec![path],
        soil_rolling: Vec::new(),
        out: d.join("tables").join("fe_by_path.toml"),
        results: d.join("results"),
        reuse: vec![o.results.clone()],
        ..options(&d)
    };
    let t0 = std::time::Instant::now();
    let again = regenerate::run(&o2, &Quiet).unwrap_or_else(|e| panic!("regenerate with a soil path: {e}"));
    assert!(
        again
            .results
            .iter()
            .all(|r| r.notes.iter().any(|n| n.starts_with("reused from"))),
        "a test ran again"
    );
    assert_eq!(again.set.surface_names(), vec!["rigid_road", "dense_sand"]);
    // the same results through the same identification; 1e-12: results.json's round trip
    // leaves a last-digit difference in kl_tot_soil
    let (a, b) = (
        out.set.resolve("dense_sand", LOAD).unwrap(),
        again.set.resolve("dense_sand", LOAD).unwrap(),
    );
    let (ring_model::paramfile::SurfaceParams::Soil(sa, ..), ring_model::paramfile::SurfaceParams::Soil(sb, ..)) =
        (a.surface, b.surface)
    else {
        panic!("dense_sand is not a soil surface")
    };
    for (key, x, y) in [
        ("ksoil", sa.ksoil, sb.ksoil),
        ("ktot_soil", sa.ktot_soil, sb.ktot_soil),
        ("kl_tot_soil", sa.kl_tot_soil, sb.kl_tot_soil),
        ("cl_soil", sa.cl_soil, sb.cl_soil),
        ("kbz", a.tire.kbz, b.tire.kbz),
        ("kvr", a.tire.kvr, b.tire.kvr),
    ] {
        assert!(rel(x, y).abs() < 1e-12, "{key}: {x} against {y}");
    }
    assert!(
        again
            .set
            .provenance
            .iter()
            .any(|(k, v)| k == "soil_dense_sand" && v.contains("my_dense_sand.toml"))
    );
    eprintln!("rebuilt from reused results in {:.1} s", t0.elapsed().as_secs_f64());
}
