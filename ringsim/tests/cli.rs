//! The command line: JSON keys are an interface, files have units in their headers, bad input
//! gives one readable line and a non-zero exit.

use std::process::{Command, Output};

fn ringsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ringsim"))
        .args(args)
        .output()
        .expect("ringsim runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = ringsim(args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

fn num(v: &serde_json::Value, k: &str) -> f64 {
    v.get(k)
        .and_then(|x| x.as_f64())
        .unwrap_or_else(|| panic!("no number `{k}` in {v}"))
}

#[test]
fn identify_json_has_the_documented_keys() {
    let v = json(&["identify", "--json"]);
    for k in [
        "ktot_N_per_m",
        "kbtheta_Nm_per_rad",
        "cbtheta_Nms_per_rad",
        "kby_N_per_m",
        "cby_Ns_per_m",
        "kbgamma_Nm_per_rad",
        "cbgamma_Nms_per_rad",
        "kl_N_per_m",
        "cl_Ns_per_m",
        "kk_N",
        "fr",
        "kf_N_per_rad",
        "km_Nm_per_rad",
        "sigma_m",
        "ktot_soil_N_per_m",
        "kl_tot_soil_N_per_m",
        "kk_soil_N",
        "fr_soil",
        "kf_soil_N_per_rad",
        "kl_soil_N_per_m",
    ] {
        let (a, b) = (num(&v, k), num(&v, &format!("set_{k}")));
        if !k.starts_with("c") {
            assert!((a / b - 1.0).abs() < 0.03, "{k}: {a} vs set {b}");
        }
    }
    assert_eq!(v["parameter_set"], "rhd_315_80r22_5_corrected");
}

#[test]
fn single_tests_write_csv_with_units_and_an_svg() {
    let dir = std::env::temp_dir().join(format!("ringsim-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("drop.csv");
    let svg = dir.join("drop.svg");
    let o = ringsim(&["drop", "--out", csv.to_str().unwrap(), "--plot", svg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(header, "time_s,rim_z_m,deflection_m,fz_contact_N,wheel_fz_N");
    // 1 s at 1 ms plus the initial row
    assert_eq!(text.lines().count(), 1 + 1001);
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.starts_with("<svg") && plot.contains("deflection_m"));
    // summary names the identified quantity and the set's value
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("ktot") && s.contains("765.85"), "{s}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cleat_json_has_spectrum_peaks() {
    let v = json(&["cleat", "--json", "--speed", "12"]);
    let peaks = v["peak_frequencies_Hz"].as_array().expect("peaks");
    assert!(!peaks.is_empty());
    assert!(v["mode_frequencies_Hz"].as_array().unwrap().len() >= 3);
    assert!(num(&v, "max_wheel_fz_N") > 18911.0);
}

#[test]
fn traction_on_sand_and_road_json() {
    let road = json(&["traction", "--json"]);
    let sand = json(&["traction", "--surface", "dense_sand", "--json"]);
    assert!((num(&road, "kk_N") / num(&sand, "kk_soil_N") - 4.26).abs() < 0.3);
    assert!(num(&sand, "fr_soil") / num(&road, "fr") > 3.0);
}

fn fails_with_one_line(args: &[&str], needle: &str) {
    let o = ringsim(args);
    assert!(!o.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: expected one line, got:\n{err}");
    assert!(
        lines[0].starts_with("ringsim: error:") && lines[0].contains(needle),
        "{args:?}: {err}"
    );
    assert!(!err.contains("panicked"));
}

#[test]
fn bad_input_is_one_readable_line() {
    fails_with_one_line(&["nonsense"], "nonsense");
    fails_with_one_line(&["drop", "--load", "-5"], "--load");
    fails_with_one_line(&["drop", "--load", "abc"], "abc");
    fails_with_one_line(&["drop", "--params", "missing.toml"], "missing.toml");
    fails_with_one_line(&["drop", "--surface", "mud"], "mud");
    fails_with_one_line(&["drop", "--speed", "10"], "--speed");
    fails_with_one_line(&["drop", "--dt", "0"], "time step");
    let dir = std::env::temp_dir().join(format!("ringsim-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    let text = ring_model::paramfile::BUILTIN[0]
        .2
        .replace("kvr = { value = 16910.0", "kvr = { value = nan");
    std::fs::write(&bad, text).unwrap();
    fails_with_one_line(&["drop", "--params", bad.to_str().unwrap()], "kvr");
    let sc = dir.join("scenario.toml");
    std::fs::write(&sc, "[quarter_car]\nunsprung_mass_kg = -1.0\n").unwrap();
    fails_with_one_line(&["cleat", "--scenario-file", sc.to_str().unwrap()], "unsprung_mass_kg");
    // an output file that cannot be written is an error, and nothing half-written is left
    fails_with_one_line(
        &["drop", "--out", dir.join("no/such/dir/x.csv").to_str().unwrap()],
        "x.csv",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn absurd_lengths_and_speeds_are_refused_or_announced() {
    // a run that would take years is refused at once, with the numbers
    fails_with_one_line(&["steering", "--duration", "1e12"], "steps of 0.0005 s per run");
    fails_with_one_line(&["cleat", "--duration", "1e12"], "more than 1e8");
    fails_with_one_line(&["cleat", "--dt", "1e-300"], "at least 1e-6 s");
    fails_with_one_line(&["cleat", "--internal-step", "1e-12"], "at least 1e-6 s");
    // a speed whose road profile would not fit in memory
    fails_with_one_line(&["cleat", "--speed", "1e12"], "at most 100 m/s");
    // a long but finite run says so before it starts
    let o = ringsim(&["drop", "--duration", "600"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("1.2e6 steps per run; this takes a while"), "{err}");
}

#[test]
fn params_lists_every_parameter_once() {
    let o = ringsim(&["params"]);
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    for k in ["kbtheta", "kvr", "kl_tot_soil", "ksoil", "kphi"] {
        assert_eq!(
            s.lines().filter(|l| l.split_whitespace().next() == Some(k)).count(),
            1,
            "{k}"
        );
    }
}

#[test]
fn identify_fit_returns_the_set_where_the_thesis_method_is_biased() {
    let dir = std::env::temp_dir().join(format!("ringsim-fit-{}", std::process::id()));
    let v = json(&["identify", "--fit", "--json", "--plot-dir", dir.to_str().unwrap()]);
    // the model's own responses: the fit returns the set's dampers …
    assert!((num(&v, "fit_cbz_Ns_per_m") / 491.0965 - 1.0).abs() < 0.02);
    assert!((num(&v, "fit_cl_Ns_per_m") / num(&v, "set_cl_Ns_per_m") - 1.0).abs() < 0.02);
    assert!((num(&v, "fit_cl_soil_Ns_per_m") / num(&v, "set_cl_soil_Ns_per_m") - 1.0).abs() < 0.02);
    // … where the single-mass formulas are far off, and the fitted model matches the responses better
    assert!(num(&v, "thesis_method_cl_Ns_per_m") / num(&v, "fit_cl_Ns_per_m") > 1.3);
    assert!(num(&v, "fit_residual_rigid_road_drop") < 0.01 && num(&v, "thesis_method_residual_rigid_road_drop") > 0.1);
    for t in ["drop", "tread-drop", "rotation", "lateral", "tilt", "spindle-lateral"] {
        assert!(dir.join(format!("fit_rigid_road_{t}.svg")).is_file(), "{t}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn identify_fit_split_fits_kvr_at_the_sets_ktot() {
    let v = json(&["identify", "--fit", "--fit-split", "--json"]);
    // the corrected set's own responses: its cbz is not at cvr's loss factor, so the split fit
    // does not return the set exactly, but its drop is reproduced better than by the thesis method
    let kvr = num(&v, "fit_kvr_N_per_m");
    assert!(kvr.is_finite() && kvr > num(&v, "set_ktot_N_per_m"), "kvr {kvr}");
    assert!(num(&v, "fit_residual_rigid_road_drop") < num(&v, "thesis_method_residual_rigid_road_drop"));
    // the lateral split: the set's cby is at kby's loss factor, so the spindle test gives the
    // set's kby back (kl is never fitted)
    let kby = num(&v, "fit_kby_N_per_m");
    let set_kby = num(&v, "set_kby_N_per_m");
    assert!((kby / set_kby - 1.0).abs() < 0.02, "kby {kby} vs the set's {set_kby}");
    let o = ringsim(&["identify", "--fit", "--fit-split"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("tread-drop") && text.contains("not fitted") && text.contains("crown-rigid"),
        "{text}"
    );
    // the flag needs --fit
    assert!(!ringsim(&["identify", "--fit-split"]).status.success());
}

/// `ringsim identify --fit --fit-split --fit-damper-law hysteretic` on the FE targets committed
/// with the FE tables, from the thesis-method FE table: the lateral split the table holds (fitted
/// by `fea_offline regenerate` through the same `ring_model::fit`), to 1 %; the flag needs
/// `--fit-split`.
#[test]
fn fit_on_the_fe_targets_gives_the_fe_tables_lateral_split() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("param_sets");
    let targets = root.join("rhd_315_80r22_5_fe_results").join("targets").join("18911N");
    let v = json(&[
        "identify",
        "--params",
        "rhd_315_80r22_5_fe_thesis_method",
        "--surface",
        "rigid_road",
        "--load",
        "18911",
        "--fit",
        "--fit-split",
        "--fit-damper-law",
        "hysteretic",
        "--targets",
        targets.to_str().unwrap(),
        "--json",
    ]);
    let fe = ring_model::paramfile::ParamSet::builtin("rhd_315_80r22_5_fe").unwrap();
    let table_kby = fe
        .resolve("rigid_road", 18_911.0)
        .ok()
        .and_then(|r| ring_model::virtual_tests::set_value(&r, "kby"))
        .unwrap();
    let kby = num(&v, "fit_kby_N_per_m");
    assert!(
        (kby / table_kby - 1.0).abs() < 0.01,
        "kby {kby} vs the table's {table_kby}"
    );
    assert!(
        !ringsim(&["identify", "--fit", "--fit-damper-law", "hysteretic"])
            .status
            .success()
    );
}

/// `steer`, the steering scenario's former name, still runs it, on the command line and as the
/// scenario file's section.
#[test]
fn steer_is_an_alias_of_steering() {
    let new = json(&["steering", "--json", "--duration", "0.5"]);
    assert_eq!(new["scenario"], "steering");
    assert_eq!(json(&["steer", "--json", "--duration", "0.5"]), new);
    let dir = std::env::temp_dir().join(format!("ringsim-steer-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sc = dir.join("old.toml");
    std::fs::write(&sc, "[steer]\nsettle_s = 0.5\n").unwrap();
    assert_eq!(
        json(&["steering", "--json", "--scenario-file", sc.to_str().unwrap()]),
        new
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Coarse settings of the runs on a deformable terrain (a fraction of a second each).
const COARSE: [&str; 6] = ["--track-length", "2", "--steady-from", "1", "--cell-size", "0.05"];

fn with_coarse<'a>(args: &[&'a str]) -> Vec<&'a str> {
    args.iter().copied().chain(COARSE).collect()
}

fn list(v: &serde_json::Value, k: &str) -> Vec<f64> {
    v[k].as_array()
        .unwrap_or_else(|| panic!("no list `{k}` in {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}

/// Two passes over dense sand: the second sinks less below the surface it meets and resists
/// less; the rut deepens; the files have their units and the figures their curves.
#[test]
fn multipass_second_pass_sinks_and_resists_less() {
    let dir = std::env::temp_dir().join(format!("ringsim-multipass-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let (csv, plot, map, profile, section) = (
        file("m.csv"),
        file("m.svg"),
        file("rut.svg"),
        file("profile.svg"),
        file("section.svg"),
    );
    let args = with_coarse(&[
        "multipass",
        "--json",
        "--passes",
        "2",
        "--out",
        &csv,
        "--plot",
        &plot,
        "--rut-plot",
        &map,
        "--rut-profile",
        &profile,
        "--rut-section",
        &section,
    ]);
    let v = json(&args);
    assert_eq!(v["scenario"], "multipass");
    assert_eq!(v["surface"], "dense_sand");
    let below = list(&v, "pass_sinkage_below_met_surface_m");
    let total = list(&v, "pass_sinkage_m");
    let resistance = list(&v, "pass_motion_resistance");
    let rut = list(&v, "pass_rut_depth_m");
    assert_eq!(below.len(), 2);
    assert!(below[1] < below[0] && below[0] == total[0], "{below:?} {total:?}");
    assert!(resistance[1] < resistance[0] && resistance[1] > 0.0, "{resistance:?}");
    assert!(rut[0] > 0.0 && rut[1] > rut[0] && rut[0] < total[0], "{rut:?}");
    for k in [
        "pass_compaction_resistance_N",
        "pass_fx_N",
        "pass_fz_N",
        "pass_contact_length_m",
        "pass_contact_area_m2",
        "pass_max_pressure_Pa",
    ] {
        assert_eq!(list(&v, k).len(), 2, "{k}");
    }
    for k in [
        "speed_m_per_s",
        "track_length_m",
        "steady_from_m",
        "cell_size_m",
        "sinkage_ratio_pass2_to_pass1",
        "motion_resistance_ratio_pass2_to_pass1",
        "terrain_memory_bytes_per_m",
    ] {
        assert!(num(&v, k).is_finite(), "{k}");
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("pass,sinkage_m,sinkage_below_met_surface_m,rut_depth_m,motion_resistance,"));
    assert_eq!(text.lines().count(), 3);
    for (f, needle) in [
        (&plot, "motion_resistance"),
        (&map, "surface_height_m"),
        (&profile, "after pass 2"),
        (&section, "after pass 2"),
    ] {
        let svg = std::fs::read_to_string(f).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains(needle), "{f}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Drawbar pull against slip on fresh dense sand: it rises toward, and stays below, the
/// Mohr–Coulomb limit A c + W tan φ without a peak and a fall; the shear the tread carries (the
/// pull with the compaction resistance added back) reaches the patch's Σ (c + p tan φ) A.
#[test]
fn drawbar_rises_toward_the_mohr_coulomb_limit() {
    // the default track (the slip states settle over 1.5 m at the largest slips), coarse cells
    let v = json(&[
        "drawbar",
        "--json",
        "--slips",
        "0,0.1,0.2,0.4,0.8",
        "--cell-size",
        "0.05",
    ]);
    assert_eq!(v["scenario"], "drawbar");
    let pull = list(&v, "drawbar_pull_N");
    let limit = list(&v, "drawbar_mohr_coulomb_limit_N");
    let gross = list(&v, "drawbar_gross_traction_N");
    let cap = list(&v, "drawbar_patch_shear_limit_N");
    assert_eq!(list(&v, "drawbar_slip"), [0.0, 0.1, 0.2, 0.4, 0.8]);
    assert!(
        pull[0] < 0.0,
        "a wheel at its road rolling speed is held back by the rut: {pull:?}"
    );
    assert!(pull[0] < pull[1] && pull[1] < pull[2], "{pull:?}");
    // beyond the cap a plateau: no fall beyond 1 % of the limit
    assert!(
        pull.windows(2).zip(&limit).all(|(w, l)| w[1] > w[0] - 0.01 * l),
        "{pull:?}"
    );
    assert!(pull.iter().zip(&limit).all(|(p, l)| p < l), "{pull:?} {limit:?}");
    assert!(pull[4] > 0.5 * limit[4], "{pull:?} {limit:?}");
    assert!((gross[4] / cap[4] - 1.0).abs() < 0.02, "{gross:?} {cap:?}");
    assert!(list(&v, "drawbar_sinkage_m").iter().all(|z| *z > 0.0));
    assert_eq!(num(&v, "drawbar_rises_with_slip"), 1.0);
    assert_eq!(num(&v, "failed_cases"), 0.0);
}

#[test]
fn bad_soil_input_is_one_readable_line() {
    fails_with_one_line(&["multipass", "--soil", "mud"], "mud");
    fails_with_one_line(&["drawbar", "--terrain-file", "missing.toml"], "missing.toml");
    fails_with_one_line(&["multipass", "--passes", "0"], "--passes");
    fails_with_one_line(&["multipass", "--cell-size", "1"], "--cell-size");
    fails_with_one_line(
        &["multipass", "--track-length", "1", "--steady-from", "2"],
        "--steady-from",
    );
    fails_with_one_line(&["drawbar", "--slips", "0.99"], "--slips");
    fails_with_one_line(&["drop", "--soil", "dense_sand"], "--soil");
    fails_with_one_line(&["drawbar", "--rut-plot", "x.svg"], "--rut-plot");
    // a library missing a soil's kφ names the file, the soil and the key
    let dir = std::env::temp_dir().join(format!("ringsim-bad-soil-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let lib = dir.join("soils.toml");
    let text: String = ring_model::deformable::library::BUILTIN
        .lines()
        .filter(|l| !l.starts_with("kphi"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&lib, text).unwrap();
    fails_with_one_line(&["multipass", "--terrain-file", lib.to_str().unwrap()], "kphi");
    std::fs::remove_dir_all(&dir).ok();
}

/// The shipped tables over inflation pressure: `identify --pressure` gives every stiffness back
/// within 3 % at every (pressure, load) node of each (the drum's and the traction test's kk
/// included), the whole-tire stiffness rises with pressure at every load, and a pressure outside
/// the table or for a set at one pressure is one readable line.
#[test]
fn pressure_tables_round_trip_through_identify_and_refuse_outside_them() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../param_sets/");
    let stiffnesses = [
        "ktot_N_per_m",
        "kbtheta_Nm_per_rad",
        "kby_N_per_m",
        "kbgamma_Nm_per_rad",
        "kl_N_per_m",
        "kk_N",
        "traction_kk_N",
        "kf_N_per_rad",
        "km_Nm_per_rad",
    ];
    for name in ["rhd_315_80r22_5_fe_pressures", "truck_335_65r22_5_fe_pressures"] {
        let file = format!("{root}{name}.toml");
        let set = ring_model::ParamSet::from_file(std::path::Path::new(&file)).unwrap();
        let (p, l) = (&set.pressures, &set.loads);
        let nodes: Vec<(f64, f64)> = p.iter().flat_map(|&pr| l.iter().map(move |&ld| (pr, ld))).collect();
        // two at a time (one identify runs on one core)
        let errors: Vec<String> = std::thread::scope(|scope| {
            let workers: Vec<_> = nodes
                .chunks(nodes.len().div_ceil(2))
                .map(|chunk| {
                    let file = &file;
                    scope.spawn(move || {
                        let mut errors = Vec::new();
                        for &(pressure, load) in chunk {
                            let (ps, ls) = (format!("{pressure}"), format!("{load}"));
                            let v = json(&[
                                "identify",
                                "--params",
                                file,
                                "--surface",
                                "rigid_road",
                                "--pressure",
                                &ps,
                                "--load",
                                &ls,
                                "--json",
                            ]);
                            for k in stiffnesses {
                                let e = num(&v, k) / num(&v, &format!("set_{k}")) - 1.0;
                                if e.abs() >= 0.03 {
                                    errors.push(format!("{name} at {ps} Pa, {ls} N: {k} {:+.2} %", 100.0 * e));
                                }
                            }
                        }
                        errors
                    })
                })
                .collect();
            workers.into_iter().flat_map(|w| w.join().unwrap()).collect()
        });
        assert!(errors.is_empty(), "{}", errors.join("\n"));
        let mut ktot = Vec::new();
        for &load in l {
            ktot.clear();
            for &pressure in p {
                let r = set.resolve_at("rigid_road", load, Some(pressure)).unwrap();
                let ring_model::paramfile::SurfaceParams::Rigid(road) = r.surface else {
                    panic!("rigid")
                };
                ktot.push(road.ktot);
            }
            assert!(
                ktot.windows(2).all(|w| w[1] > w[0]),
                "{name} at {load} N: ktot {ktot:?} over {p:?} Pa"
            );
        }
        let above = format!("{}", p[p.len() - 1] * 1.01);
        fails_with_one_line(
            &["drop", "--params", &file, "--pressure", &above],
            "outside the set's table",
        );
    }
    fails_with_one_line(&["drop", "--pressure", "85psi"], "tabulated at one pressure");
    fails_with_one_line(&["drop", "--pressure", "85 psig"], "unknown unit `psig`");
}
