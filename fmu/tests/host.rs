//! Rust-side host test: the packaged `RigidRingTire.fmu` loaded with libloading and driven
//! through the C ABI exactly as a master would.
//!
//! The FMU is `$RING_FMU` if set (the CI script sets it to the packaged file), else it is
//! packaged here from the cdylib cargo built next to this test (`cargo test -p ring_fmu`).

mod support;

use ring_fmu::direct::{self, InputRow, Settings};
use ring_fmu::vr;
use std::sync::OnceLock;
use support::*;

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let path = tire_fmu();
        let dir = unpack(&path, "host");
        if is_temporary(&path) {
            let _ = std::fs::remove_file(&path);
        }
        Fmu::load(&dir, "RigidRingTire")
    })
}

/// Largest |a − b| over a history, relative to the largest |b| of that channel (so that
/// zero crossings do not blow the measure up); channels whose reference stays below `floor`
/// in magnitude are compared absolutely against `floor`.
fn max_rel(a: &[Vec<f64>], b: &[Vec<f64>], floor: f64) -> (f64, usize) {
    assert_eq!(a.len(), b.len());
    let nch = b[0].len();
    let mut worst = (0.0f64, 0usize);
    for ch in 0..nch {
        let scale = b.iter().map(|r| r[ch].abs()).fold(0.0, f64::max).max(floor);
        for (ra, rb) in a.iter().zip(b) {
            let e = (ra[ch] - rb[ch]).abs() / scale;
            if e > worst.0 {
                worst = (e, ch);
            }
        }
    }
    worst
}

#[test]
fn exports_all_34_functions_and_reports_version() {
    let f = fmu();
    for name in fmi2_shell::api::FUNCTION_NAMES {
        assert!(f.has_symbol(name), "missing {name}");
    }
    let v = unsafe { std::ffi::CStr::from_ptr((f.get_version)()) };
    assert_eq!(v.to_str().unwrap(), "2.0");
}

#[test]
fn static_load_gives_the_sets_load() {
    let f = fmu();
    let inst = f.instance("static");
    let mut inp = direct::INPUT_DEFAULTS;
    inp[direct::input_column(vr::POS_Z)] = static_height(18911.0);
    let out = init(&inst, 0.0, &inp);
    let fz0 = out[2];
    // hold the wheel still for 0.2 s: the belt stays in its static equilibrium
    let hist = run(&inst, 0, 1e-3, 200, |_| inp);
    let fz = hist.last().unwrap()[2];
    let (_, load) = inst.get_real(&[vr::TIRE_STATIC_LOAD]);
    assert_eq!(load[0], 18911.0);
    for x in [fz0, fz] {
        assert!(
            (x - 18911.0).abs() / 18911.0 < 0.005,
            "Fz = {x} N, expected 18911 N within 0.5 %"
        );
    }
    // the contact carries the belt's weight as well
    let cfz = hist.last().unwrap()[6];
    assert!(
        (cfz - (18911.0 + 72.0 * 9.80665)).abs() < 0.005 * 18911.0,
        "contact Fz {cfz}"
    );
    println!(
        "static: wheel-centre Fz = {fz} N (set 18911 N), rel. error {:.2e}",
        (fz - 18911.0).abs() / 18911.0
    );
}

fn direct_rows(h: f64, n: usize, k: usize) -> Vec<InputRow> {
    (0..=n)
        .map(|i| {
            let t = i as f64 * h;
            InputRow {
                time: t,
                values: rolling_inputs(t, k),
            }
        })
        .collect()
}

#[test]
fn fmu_equals_ring_model_run_directly() {
    let f = fmu();
    let (h, n) = (1e-3, 500);
    let settings = Settings {
        set_file: f.dir.join("resources/param_sets/rhd_315_80r22_5_corrected.toml"),
        surface: "rigid_road".into(),
        static_load: 0.0,
        inflation_pressure: 0.0,
        internal_step: 5e-4,
        mu_scale: 1.0,
    };
    let rows = direct_rows(h, n, 0);
    let reference: Vec<Vec<f64>> = direct::run(&settings, &rows)
        .unwrap()
        .into_iter()
        .map(|o| o.to_vec())
        .collect();
    let inst = f.instance("direct");
    let mut hist = vec![init(&inst, 0.0, &rows[0].values)];
    hist.extend(run(&inst, 0, h, n, |t| rolling_inputs(t, 0)));
    let (e, ch) = max_rel(&hist, &reference, 1e-9);
    println!(
        "FMU vs direct ring_model: max relative difference {e:.3e} (channel {})",
        direct::OUTPUT_COLUMNS[ch]
    );
    assert!(
        e <= 1e-9,
        "FMU differs from ring_model by {e} in {}",
        direct::OUTPUT_COLUMNS[ch]
    );
    // the scenario is not trivial: braking force and a bouncing load
    let fx_min = hist.iter().map(|r| r[0]).fold(f64::INFINITY, f64::min);
    assert!(fx_min < -2000.0, "braking force {fx_min}");
}

#[test]
fn four_instances_match_one_instance_each() {
    let f = fmu();
    let (h, n) = (1e-3, 300);
    // one at a time
    let single: Vec<Vec<Vec<f64>>> = (0..4)
        .map(|k| {
            let inst = f.instance(&format!("single{k}"));
            let mut hist = vec![init(&inst, 0.0, &rolling_inputs(0.0, k))];
            hist.extend(run(&inst, 0, h, n, |t| rolling_inputs(t, k)));
            hist
        })
        .collect();
    // four at once, interleaved step by step in one thread
    let insts: Vec<Inst> = (0..4).map(|k| f.instance(&format!("wheel{k}"))).collect();
    let mut hist: Vec<Vec<Vec<f64>>> = insts
        .iter()
        .enumerate()
        .map(|(k, i)| vec![init(i, 0.0, &rolling_inputs(0.0, k))])
        .collect();
    for s in 0..n {
        for (k, inst) in insts.iter().enumerate() {
            hist[k].extend(run(inst, s, h, 1, |t| rolling_inputs(t, k)));
        }
    }
    for k in 0..4 {
        assert_same(&hist[k], &single[k], "instance run alongside others");
    }
    // four at once on four threads
    let threaded: Vec<Vec<Vec<f64>>> = std::thread::scope(|sc| {
        let hs: Vec<_> = (0..4)
            .map(|k| {
                sc.spawn(move || {
                    let inst = f.instance(&format!("thread{k}"));
                    let mut hist = vec![init(&inst, 0.0, &rolling_inputs(0.0, k))];
                    hist.extend(run(&inst, 0, h, n, |t| rolling_inputs(t, k)));
                    hist
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for k in 0..4 {
        assert_same(&threaded[k], &single[k], "instance on its own thread");
    }
    // the four wheels really are different
    assert_ne!(single[0].last(), single[3].last());
}

#[test]
fn reset_and_fmu_state_reproduce_bit_for_bit() {
    let f = fmu();
    let (h, n) = (1e-3, 200);
    let inst = f.instance("state");
    let first_out = init(&inst, 0.0, &rolling_inputs(0.0, 1));
    let first = run(&inst, 0, h, n, |t| rolling_inputs(t, 1));
    // reset and run again
    assert_eq!(inst.reset(), OK);
    assert_eq!(init(&inst, 0.0, &rolling_inputs(0.0, 1)), first_out);
    let again = run(&inst, 0, h, n, |t| rolling_inputs(t, 1));
    assert_same(&again, &first, "after fmi2Reset");
    // save at step 100, run on, restore, run on again
    assert_eq!(inst.reset(), OK);
    init(&inst, 0.0, &rolling_inputs(0.0, 1));
    let head = run(&inst, 0, h, 100, |t| rolling_inputs(t, 1));
    let (s, state) = inst.get_state();
    assert_eq!(s, OK);
    let tail = run(&inst, 100, h, 100, |t| rolling_inputs(t, 1));
    assert_same(
        &[head.clone(), tail.clone()].concat(),
        &first,
        "run with a state saved in between",
    );
    assert_eq!(inst.set_state(state), OK);
    let tail2 = run(&inst, 100, h, 100, |t| rolling_inputs(t, 1));
    assert_same(&tail2, &tail, "after fmi2SetFMUstate");
    // serialize, restore into the same instance and into a fresh one
    let (s, bytes) = inst.serialize(state);
    assert_eq!(s, OK);
    assert!(bytes.len() > 8 * ring_model::host::Snapshot::LEN);
    let (s, st2) = inst.deserialize(&bytes);
    assert_eq!(s, OK);
    assert_eq!(inst.set_state(st2), OK);
    assert_same(
        &run(&inst, 100, h, 100, |t| rolling_inputs(t, 1)),
        &tail,
        "after deserialization",
    );
    let fresh = f.instance("fresh");
    let (s, st3) = fresh.deserialize(&bytes);
    assert_eq!(s, OK, "{:?}", fresh.messages());
    assert_eq!(fresh.set_state(st3), OK);
    assert_same(
        &run(&fresh, 100, h, 100, |t| rolling_inputs(t, 1)),
        &tail,
        "deserialized into a fresh instance",
    );
    // the serialized bytes of the restored state are the same bytes
    let (_, st4) = fresh.get_state();
    let (_, bytes4) = fresh.serialize(st4);
    let (_, st5) = inst.deserialize(&bytes);
    let (_, bytes5) = inst.serialize(st5);
    assert_eq!(bytes5, bytes);
    assert_ne!(bytes4, bytes, "state after 100 more steps must differ");
    for (i, s) in [(&inst, state), (&inst, st2), (&fresh, st3), (&fresh, st4), (&inst, st5)] {
        assert_eq!(i.free_state(s), OK);
    }
    // corrupted bytes are rejected with a message, not a crash
    let other = f.instance("corrupt");
    let (s, _) = other.deserialize(&bytes[..bytes.len() - 3]);
    assert_eq!(s, ERROR);
    assert!(other.messages().iter().any(|m| m.text.contains("truncated")));
}

/// The string parameters read back as set (or their start values), and `fmi2Terminate` ends
/// a run: no step after it until a reset, after which the instance runs again.
#[test]
fn string_parameters_read_back_and_terminate_ends_the_run() {
    let f = fmu();
    let inst = f.instance("strings");
    assert_eq!(inst.set_string(vr::PARAMETER_SET, "rhd_315_80r22_5_thesis"), OK);
    init(&inst, 0.0, &rolling_inputs(0.0, 0));
    assert_eq!(
        inst.get_string(vr::PARAMETER_SET),
        (OK, "rhd_315_80r22_5_thesis".to_string())
    );
    assert_eq!(inst.get_string(vr::SURFACE), (OK, "rigid_road".to_string()));
    assert_eq!(inst.get_string(vr::PARAMETER_FILE), (OK, String::new()));
    run(&inst, 0, 1e-3, 10, |t| rolling_inputs(t, 0));
    assert_eq!(inst.terminate(), OK);
    assert_eq!(inst.do_step(0.01, 1e-3), ERROR, "no step after fmi2Terminate");
    assert_eq!(inst.reset(), OK);
    init(&inst, 0.0, &rolling_inputs(0.0, 0));
    assert_eq!(run(&inst, 0, 1e-3, 10, |t| rolling_inputs(t, 0)).len(), 10);
}

#[test]
fn communication_step_1ms_vs_01ms_within_1_percent() {
    let f = fmu();
    let t_end: f64 = 0.5;
    let histories: Vec<Vec<Vec<f64>>> = [1e-3, 1e-4]
        .iter()
        .map(|&h: &f64| {
            let inst = f.instance("comm");
            init(&inst, 0.0, &rolling_inputs(0.0, 2));
            let n = (t_end / h).round() as usize;
            let every = (1e-3 / h).round() as usize;
            run(&inst, 0, h, n, |t| rolling_inputs(t, 2))
                .into_iter()
                .skip(every - 1)
                .step_by(every)
                .collect()
        })
        .collect();
    let forces = |hist: &[Vec<f64>]| hist.iter().map(|r| r[..3].to_vec()).collect::<Vec<_>>();
    let (e, ch) = max_rel(&forces(&histories[0]), &forces(&histories[1]), 1.0);
    println!(
        "1 ms vs 0.1 ms communication step: max force difference {:.3} % of the channel's peak (force.{})",
        100.0 * e,
        ["x", "y", "z"][ch]
    );
    assert!(e < 0.01, "force histories differ by {:.3} %", 100.0 * e);
}

/// Every misuse group in turn on one loaded FMU; after all of them a good run is still the same
/// as before: the misuse is rejected with a message and the process goes on.
#[test]
fn misuse_is_rejected_with_a_message_and_the_process_goes_on() {
    let f = fmu();
    let reference = good_run(f);
    instantiation_with_a_wrong_guid_or_type_fails_with_a_reason(f);
    do_step_before_initialization_is_an_error_until_reset(f, &reference);
    bad_step_sizes_and_communication_points_are_errors(f);
    nan_input_is_discarded_and_the_state_rolled_back(f, &reference);
    unknown_terrain_surface_index_is_discarded(f);
    bad_parameter_files_fail_initialization_recoverably(f, &reference);
    unknown_surface_or_set_fails_initialization(f);
    misused_variables_and_functions_are_errors(f);
    assert_same(&good_run(f), &reference, "good run after the misuse");
}

/// 50 steps of 1 ms of the rolling inputs on a fresh instance: the reference the misuse tests
/// compare with.
fn good_run(f: &Fmu) -> Vec<Vec<f64>> {
    let inst = f.instance("good");
    init(&inst, 0.0, &rolling_inputs(0.0, 0));
    run(&inst, 0, 1e-3, 50, |t| rolling_inputs(t, 0))
}

/// A wrong GUID or the model-exchange type: no instance, the reason logged.
fn instantiation_with_a_wrong_guid_or_type_fails_with_a_reason(f: &Fmu) {
    let log = f
        .instance_with(
            "bad",
            "{00000000-0000-0000-0000-000000000000}",
            fmi2_shell::ffi::FMI2_CO_SIMULATION,
            Some(&f.resource_uri()),
        )
        .err()
        .unwrap();
    assert!(
        log.iter().any(|m| m.status == ERROR && m.text.contains("wrong GUID")),
        "{log:?}"
    );
    let log = f
        .instance_with(
            "me",
            &f.guid,
            fmi2_shell::ffi::FMI2_MODEL_EXCHANGE,
            Some(&f.resource_uri()),
        )
        .err()
        .unwrap();
    assert!(log.iter().any(|m| m.text.contains("co-simulation only")), "{log:?}");
}

/// `fmi2DoStep` before initialization: an error; in the error state only reset helps, after it the
/// instance runs normally.
fn do_step_before_initialization_is_an_error_until_reset(f: &Fmu, reference: &[Vec<f64>]) {
    let inst = f.instance("early");
    assert_eq!(inst.do_step(0.0, 1e-3), ERROR);
    let m = inst.messages();
    assert!(
        m.iter().any(|m| m.text.contains("fmi2DoStep")
            && m.text.contains("illegal call sequence")
            && m.category == "logStatusError"
            && m.instance == "early"),
        "{m:?}"
    );
    // in the error state only reset helps; after it the instance runs normally
    assert_eq!(inst.enter_init(), ERROR);
    assert_eq!(inst.reset(), OK);
    init(&inst, 0.0, &rolling_inputs(0.0, 0));
    assert_same(
        &run(&inst, 0, 1e-3, 50, |t| rolling_inputs(t, 0)),
        reference,
        "after reset",
    );
}

/// Zero, negative and NaN step sizes and a wrong communication point: errors that stick.
fn bad_step_sizes_and_communication_points_are_errors(f: &Fmu) {
    for (t, h, what) in [
        (0.05, 0.0, "positive"),
        (0.05, -1e-3, "positive"),
        (0.05, f64::NAN, "positive"),
        (0.07, 1e-3, "currentCommunicationPoint"),
    ] {
        let inst = f.instance("steps");
        init(&inst, 0.0, &rolling_inputs(0.0, 0));
        run(&inst, 0, 1e-3, 50, |t| rolling_inputs(t, 0));
        assert_eq!(inst.do_step(t, h), ERROR, "h = {h}");
        let m = inst.messages();
        assert!(m.iter().any(|m| m.status == ERROR && m.text.contains(what)), "{m:?}");
        assert_eq!(inst.do_step(0.05, 1e-3), ERROR, "error state must stick");
    }
}

/// A NaN input: the step is discarded with the state unchanged and the last successful time
/// reported; a roll-back goes on as if nothing had happened.
fn nan_input_is_discarded_and_the_state_rolled_back(f: &Fmu, reference: &[Vec<f64>]) {
    let inst = f.instance("nan");
    init(&inst, 0.0, &rolling_inputs(0.0, 0));
    let head = run(&inst, 0, 1e-3, 25, |t| rolling_inputs(t, 0));
    let (_, saved) = inst.get_state();
    assert_eq!(inst.set_real(&[vr::VEL_X], &[f64::NAN]), OK);
    assert_eq!(inst.do_step(0.025, 1e-3), DISCARD);
    let m = inst.messages();
    assert!(
        m.iter()
            .any(|m| m.status == DISCARD && m.text.contains("wheel.lin_vel.x") && m.category == "logStatusDiscard"),
        "{m:?}"
    );
    assert_eq!(inst.last_successful_time(), (OK, 0.025));
    assert_eq!(inst.do_step(0.025, 1e-3), ERROR, "no stepping in the step-failed state");
    assert_eq!(inst.set_state(saved), OK);
    let tail = run(&inst, 25, 1e-3, 25, |t| rolling_inputs(t, 0));
    assert_same(&[head, tail].concat(), reference, "after a discard and a roll-back");
    inst.free_state(saved);
}

/// A terrain surface index the set does not have: the step is discarded naming the surfaces.
fn unknown_terrain_surface_index_is_discarded(f: &Fmu) {
    let inst = f.instance("surface");
    init(&inst, 0.0, &rolling_inputs(0.0, 0));
    assert_eq!(inst.set_integer(&[vr::TERRAIN_SURFACE], &[7]), OK);
    assert_eq!(inst.do_step(0.0, 1e-3), DISCARD);
    assert!(
        inst.messages()
            .iter()
            .any(|m| m.text.contains("dense_sand") && m.text.contains("rigid_road"))
    );
}

/// Missing and malformed parameter files: an error at initialization naming the file; reset
/// recovers.
fn bad_parameter_files_fail_initialization_recoverably(f: &Fmu, reference: &[Vec<f64>]) {
    let tmp = std::env::temp_dir().join(format!("ring_fmu_bad_{}.toml", std::process::id()));
    let good_text = std::fs::read_to_string(f.dir.join("resources/param_sets/rhd_315_80r22_5_corrected.toml")).unwrap();
    let cases: Vec<(String, Option<String>, &str)> = vec![
        ("/nonexistent/dir/set.toml".into(), None, "cannot read"),
        (
            tmp.display().to_string(),
            Some("[set\nname = ".into()),
            "not valid TOML",
        ),
        (
            tmp.display().to_string(),
            Some(good_text.replace("kvr = { value = 16910.0", "kvrr = { value = 16910.0")),
            "unknown key `kvrr`",
        ),
        (
            tmp.display().to_string(),
            Some(good_text.replace(
                "kvr = { value = 16910.0, unit = \"kN/m\" }",
                "kvr = { value = -5.0, unit = \"kN/m\" }",
            )),
            "kvr",
        ),
    ];
    for (path, text, expect) in cases {
        if let Some(t) = &text {
            std::fs::write(&tmp, t).unwrap();
        }
        let inst = f.instance("paramfile");
        assert_eq!(inst.set_string(vr::PARAMETER_FILE, &path), OK);
        assert_eq!(inst.setup(0.0), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), ERROR, "{path}: {text:?}");
        let m = inst.messages();
        assert!(
            m.iter()
                .any(|m| m.status == ERROR && m.text.contains(expect) && m.text.contains(&path)),
            "expected `{expect}` in {m:?}"
        );
        // still recoverable
        assert_eq!(inst.reset(), OK);
        init(&inst, 0.0, &rolling_inputs(0.0, 0));
        assert_same(
            &run(&inst, 0, 1e-3, 50, |t| rolling_inputs(t, 0)),
            reference,
            "after reset",
        );
    }
    let _ = std::fs::remove_file(&tmp);
}

/// An unknown surface or set name: an error at initialization listing what there is.
fn unknown_surface_or_set_fails_initialization(f: &Fmu) {
    for (vr_, value, expect) in [
        (vr::SURFACE, "mud", "available: rigid_road, dense_sand"),
        (vr::PARAMETER_SET, "no_such_set", "available: rhd_315_80r22_5_corrected"),
    ] {
        let inst = f.instance("names");
        assert_eq!(inst.set_string(vr_, value), OK);
        inst.setup(0.0);
        inst.enter_init();
        assert_eq!(inst.exit_init(), ERROR);
        assert!(inst.messages().iter().any(|m| m.text.contains(expect)));
    }
}

/// Variables that cannot be set, out-of-range parameters, getters too early, unknown value
/// references, unsupported functions and NULL pointers: errors with a message.
fn misused_variables_and_functions_are_errors(f: &Fmu) {
    let inst = f.instance("vars");
    assert_eq!(inst.set_real(&[vr::FORCE_Z], &[1.0]), ERROR);
    assert!(
        inst.messages()
            .iter()
            .any(|m| m.text.contains("force.z has causality output"))
    );
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.set_real(&[vr::INTERNAL_STEP], &[-1.0]), ERROR);
    assert!(inst.messages().iter().any(|m| m.text.contains("internal_step")));
    assert_eq!(inst.reset(), OK);
    assert_eq!(
        inst.get_real(&[vr::FORCE_Z]).0,
        ERROR,
        "no getters before initialization mode"
    );
    assert_eq!(inst.reset(), OK);
    init(&inst, 0.0, &rolling_inputs(0.0, 0));
    assert_eq!(
        inst.set_real(&[vr::STATIC_LOAD], &[20000.0]),
        ERROR,
        "fixed parameter after initialization"
    );
    assert!(
        inst.messages()
            .iter()
            .any(|m| m.text.contains("static_load is a fixed parameter"))
    );
    assert_eq!(inst.reset(), OK);
    init(&inst, 0.0, &rolling_inputs(0.0, 0));
    assert_eq!(inst.set_real(&[vr::MU_SCALE], &[0.5]), OK, "mu_scale is tunable");
    assert_eq!(inst.get_real(&[9999]).0, ERROR);
    assert!(
        inst.messages()
            .iter()
            .any(|m| m.text.contains("unknown value reference 9999"))
    );
    assert_eq!(inst.reset(), OK);
    init(&inst, 0.0, &rolling_inputs(0.0, 0));
    let st = unsafe {
        (f.directional_derivative)(
            inst.c,
            std::ptr::null(),
            0,
            std::ptr::null(),
            0,
            std::ptr::null(),
            std::ptr::null_mut(),
        )
    };
    assert_eq!(st, ERROR);
    assert!(
        inst.messages()
            .iter()
            .any(|m| m.text.contains("providesDirectionalDerivative"))
    );
    assert_eq!(unsafe { (f.cancel_step)(inst.c) }, ERROR);
    // NULL pointers
    assert_eq!(
        unsafe { (f.get_real)(inst.c, std::ptr::null(), 3, std::ptr::null_mut()) },
        ERROR
    );
    assert_eq!(unsafe { (f.do_step)(std::ptr::null_mut(), 0.0, 1e-3, 1) }, ERROR);
    assert_eq!(unsafe { (f.set_state)(inst.c, std::ptr::null_mut()) }, ERROR);
}

#[test]
fn resources_are_found_through_a_percent_encoded_uri() {
    // unpack into a folder with a space and a non-ASCII letter; add a set of our own there
    let path = tire_fmu();
    let base = std::env::temp_dir().join(format!("ring fmu é {}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let z = zip::ZipArchive::new(std::fs::File::open(&path).unwrap());
    z.unwrap().extract(&base).unwrap();
    if is_temporary(&path) {
        let _ = std::fs::remove_file(&path);
    }
    let text = std::fs::read_to_string(base.join("resources/param_sets/rhd_315_80r22_5_corrected.toml")).unwrap();
    // a softer sidewall: the same wheel position gives less force
    let soft = text
        .replace("name = \"rhd_315_80r22_5_corrected\"", "name = \"soft\"")
        .replace("kbz = { value = 802.1806", "kbz = { value = 600.0");
    std::fs::write(base.join("resources/param_sets/soft.toml"), soft).unwrap();
    // this binary is already loaded (from the other folder): use it with this folder's resources
    let f = fmu();
    let uri = {
        let mut s = String::from("file://");
        for b in base.join("resources").to_str().unwrap().bytes() {
            if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
                s.push(b as char)
            } else {
                s.push_str(&format!("%{b:02X}"))
            }
        }
        s
    };
    assert!(uri.contains("%20") && uri.contains("%C3%A9"));
    let fz = |set: &str, uri: &str| {
        let inst = f
            .instance_with("uri", &f.guid, fmi2_shell::ffi::FMI2_CO_SIMULATION, Some(uri))
            .unwrap();
        assert_eq!(inst.set_string(vr::PARAMETER_SET, set), OK);
        let mut inp = direct::INPUT_DEFAULTS;
        inp[direct::input_column(vr::POS_Z)] = static_height(18911.0);
        init(&inst, 0.0, &inp)[2]
    };
    let stiff = fz("rhd_315_80r22_5_corrected", &uri);
    let soft = fz("soft", &uri);
    assert!((stiff - 18911.0).abs() < 1.0);
    assert!(soft < 0.8 * stiff, "soft {soft} vs {stiff}");
    // file:/ form (one slash)
    let one = uri.replacen("file://", "file:", 1);
    assert_eq!(fz("soft", &one), soft);
    // parameter_file relative to resources/
    let inst = f
        .instance_with("rel", &f.guid, fmi2_shell::ffi::FMI2_CO_SIMULATION, Some(&uri))
        .unwrap();
    assert_eq!(inst.set_string(vr::PARAMETER_FILE, "param_sets/soft.toml"), OK);
    let mut inp = direct::INPUT_DEFAULTS;
    inp[direct::input_column(vr::POS_Z)] = static_height(18911.0);
    assert_eq!(init(&inst, 0.0, &inp)[2], soft);
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn surface_switch_carries_the_state_over() {
    let f = fmu();
    let inst = f.instance("switch");
    let inputs = |t: f64| {
        let mut v = rolling_inputs(0.0, 0);
        v[direct::input_column(vr::POS_X)] = 10.0 * t;
        v[direct::input_column(vr::VEL_Z)] = 0.0;
        v[direct::input_column(vr::OMEGA_Z)] = 0.0;
        v[direct::input_column(vr::ROT_E0)] = 1.0;
        v[direct::input_column(vr::ROT_E3)] = 0.0;
        v[direct::input_column(vr::VEL_X)] = 10.0;
        v[direct::input_column(vr::VEL_Y)] = 0.0;
        v[direct::input_column(vr::OMEGA_X)] = 0.0;
        v[direct::input_column(vr::OMEGA_Y)] = 10.0 / 0.502;
        v[direct::input_column(vr::TERRAIN_SURFACE)] = if t < 0.2 { -1.0 } else { 1.0 }; // rigid road, then dense sand
        v
    };
    init(&inst, 0.0, &inputs(0.0));
    let hist = run(&inst, 0, 1e-3, 400, inputs);
    let (_, active) = inst.get_integer(&[vr::SURFACE_ACTIVE]);
    assert_eq!(active[0], 1, "dense_sand is surface 1 (file order)");
    let before = &hist[198];
    let after = &hist[201];
    let end = &hist[399];
    assert_eq!(before[12], 0.0, "no sinkage on rigid road");
    assert!(end[12] > 0.005, "sinks into the sand: {}", end[12]);
    // no jump in the wheel-centre force at the switch (the belt state carries over): the
    // sidewall force changes only as fast as the belt moves
    assert!(
        (after[2] - before[2]).abs() < 0.1 * before[2],
        "Fz jumped from {} to {}",
        before[2],
        after[2]
    );
    // the soil's motion resistance brakes the towed wheel much more than the road
    println!(
        "switch: Fx road {} N, sand {} N; Fz road {} sand {}; sinkage {}",
        before[0], end[0], before[2], end[2], end[12]
    );
    assert!(end[0] < before[0] - 1000.0, "Fx before {} after {}", before[0], end[0]);
}

#[test]
fn logging_respects_logging_on_and_categories() {
    let f = fmu();
    // loggingOn = false at instantiation: no events, errors still reported
    let inst = f.instance("quiet");
    init(&inst, 0.0, &rolling_inputs(0.0, 0));
    assert!(inst.messages().iter().all(|m| m.category != "logEvents"));
    // events switched on: the parameter set and its surfaces are reported
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.set_debug_logging(true, &["logEvents"]), OK);
    init(&inst, 0.0, &rolling_inputs(0.0, 0));
    let m = inst.messages();
    assert!(
        m.iter()
            .any(|m| m.category == "logEvents" && m.text.contains("surfaces [0 rigid_road, 1 dense_sand]")),
        "{m:?}"
    );
    // errors switched off: an illegal call fails silently
    assert_eq!(inst.set_debug_logging(false, &["logStatusError"]), OK);
    assert_eq!(inst.enter_init(), ERROR);
    assert!(inst.messages().is_empty());
    // unknown categories are an error, named in the message
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.set_debug_logging(true, &["logAll"]), OK);
    assert_eq!(inst.set_debug_logging(true, &["logNonsense"]), ERROR);
    assert!(inst.messages().iter().any(|m| m.text.contains("logNonsense")));
}

/// With `terrain_soil` the tire has a deformable terrain of its own (the surface after the
/// set's, `deformable`): rolling on it sinks and leaves a rut, the rut is part of the FMU state
/// (a rollback reproduces it bit for bit), and the wheel rolls back onto the rigid road.
#[test]
fn single_tire_on_its_own_deformable_terrain() {
    let f = fmu();
    let inst = f.instance("soil");
    assert_eq!(inst.set_string(vr::TERRAIN_SOIL, "dense_sand"), OK);
    assert_eq!(inst.set_string(vr::SURFACE, "deformable"), OK);
    assert_eq!(inst.set_debug_logging(true, &["logEvents"]), OK);
    let inputs = |t: f64| {
        let mut v = direct::INPUT_DEFAULTS;
        v[direct::input_column(vr::POS_X)] = 5.0 * t;
        v[direct::input_column(vr::POS_Z)] = static_height(18911.0) - 0.03;
        v[direct::input_column(vr::VEL_X)] = 5.0;
        v[direct::input_column(vr::OMEGA_Y)] = 5.0 / 0.502;
        v[direct::input_column(vr::TERRAIN_SURFACE)] = if t < 0.4 { -1.0 } else { 0.0 };
        v
    };
    init(&inst, 0.0, &inputs(0.0));
    assert!(
        inst.messages()
            .iter()
            .any(|m| m.text.contains("surfaces [0 rigid_road, 1 dense_sand, 2 deformable]")),
        "the deformable terrain is surface 2"
    );
    let soil = |r: u32| inst.get_real(&[r]).1[0];
    let head = run(&inst, 0, 1e-3, 200, inputs);
    let (sinkage, rut, fz) = (soil(vr::SINKAGE), soil(vr::RUT_DEPTH), soil(vr::FORCE_Z));
    println!(
        "single tire on its own dense sand: sinkage {:.1} mm, rut {:.1} mm, contact length {:.3} m, Fz {fz:.0} N",
        sinkage * 1e3,
        rut * 1e3,
        soil(vr::CONTACT_LENGTH)
    );
    assert!(sinkage > 0.01 && rut > 0.005 && fz > 1000.0, "{sinkage} {rut} {fz}");
    assert!(head.iter().all(|r| r.iter().all(|x| x.is_finite())));
    let (_, saved) = inst.get_state();
    let tail = run(&inst, 200, 1e-3, 100, inputs);
    let (_, st) = inst.get_state();
    let (_, bytes) = inst.serialize(st);
    assert_eq!(inst.set_state(saved), OK);
    assert_same(&run(&inst, 200, 1e-3, 100, inputs), &tail, "after a rollback on soil");
    let (_, st2) = inst.get_state();
    assert_eq!(
        inst.serialize(st2).1,
        bytes,
        "the rut after the rollback is the same to the bit"
    );
    // on to the rigid road at t = 0.4 s: no soil under the wheel any more
    run(&inst, 300, 1e-3, 300, inputs);
    assert_eq!(inst.get_integer(&[vr::SURFACE_ACTIVE]).1[0], 0);
    assert_eq!((soil(vr::SINKAGE), soil(vr::RUT_DEPTH)), (0.0, 0.0));
    for s in [saved, st, st2] {
        assert_eq!(inst.free_state(s), OK);
    }
}

/// A set tabulated over inflation pressure: `inflation_pressure` picks the set's tables at that
/// pressure (the FMU equals ring_model resolved there), 0 the nominal one; a pressure outside the
/// table, or any pressure for a set at one pressure, fails initialization with the reason.
#[test]
fn inflation_pressure_interpolates_the_set_and_is_refused_outside_it() {
    let f = fmu();
    let corrected = f.dir.join("resources/param_sets/rhd_315_80r22_5_corrected.toml");
    let text = std::fs::read_to_string(&corrected).unwrap();
    // the sidewall's vertical stiffness at 500 and 700 kPa (a carcass stiffening with pressure)
    let two_pressures = text
        .replace(
            "loads = { value = [18.911], unit = \"kN\" }",
            "loads = { value = [18.911], unit = \"kN\" }\npressures = { value = [500, 700], unit = \"kPa\" }\nnominal_pressure = { value = 600, unit = \"kPa\" }",
        )
        .replace(
            "kbz = { value = 802.1806, unit = \"kN/m\" }",
            "kbz = { value = [[700.0], [900.0]], unit = \"kN/m\" }",
        );
    assert_ne!(two_pressures, text);
    let tmp = std::env::temp_dir().join(format!("ring_fmu_pressures_{}.toml", std::process::id()));
    std::fs::write(&tmp, &two_pressures).unwrap();
    let (h, n) = (1e-3, 300);
    let rows = direct_rows(h, n, 0);
    let run_at = |pressure: f64| {
        let inst = f.instance("pressure");
        assert_eq!(inst.set_string(vr::PARAMETER_FILE, &tmp.display().to_string()), OK);
        assert_eq!(inst.set_real(&[vr::INFLATION_PRESSURE], &[pressure]), OK);
        let mut hist = vec![init(&inst, 0.0, &rows[0].values)];
        hist.extend(run(&inst, 0, h, n, |t| rolling_inputs(t, 0)));
        let (_, used) = inst.get_real(&[vr::TIRE_PRESSURE]);
        (hist, used[0])
    };
    let direct_at = |pressure: f64| -> Vec<Vec<f64>> {
        let settings = Settings {
            set_file: tmp.clone(),
            surface: "rigid_road".into(),
            static_load: 0.0,
            inflation_pressure: pressure,
            internal_step: ring_model::integrate::DEFAULT_INTERNAL_STEP,
            mu_scale: 1.0,
        };
        direct::run(&settings, &rows)
            .unwrap()
            .into_iter()
            .map(|o| o.to_vec())
            .collect()
    };
    let (at_650, used) = run_at(650e3);
    assert_eq!(used, 650e3);
    let (e, ch) = max_rel(&at_650, &direct_at(650e3), 1e-9);
    assert!(
        e <= 1e-9,
        "FMU at 650 kPa differs from ring_model by {e} in {}",
        direct::OUTPUT_COLUMNS[ch]
    );
    let (nominal, used) = run_at(0.0);
    assert_eq!(used, 600e3);
    let (e, _) = max_rel(&nominal, &direct_at(600e3), 1e-9);
    assert!(
        e <= 1e-9,
        "FMU at the nominal pressure differs from ring_model at 600 kPa by {e}"
    );
    // the stiffer carcass carries more of the bouncing load at the same wheel-centre motion
    let peak = |h: &[Vec<f64>]| h.iter().map(|r| r[2]).fold(f64::NEG_INFINITY, f64::max);
    assert!(
        peak(&at_650) > peak(&nominal),
        "Fz peak {} at 650 kPa, {} at 600",
        peak(&at_650),
        peak(&nominal)
    );
    // refused: outside the table; any pressure for a set at one pressure
    for (file, pressure, expect) in [
        (&tmp, 800e3, "outside the set's table, 500.0–700.0 kPa"),
        (&corrected, 600e3, "tabulated at one pressure"),
    ] {
        let inst = f.instance("pressure_refused");
        assert_eq!(inst.set_string(vr::PARAMETER_FILE, &file.display().to_string()), OK);
        assert_eq!(inst.set_real(&[vr::INFLATION_PRESSURE], &[pressure]), OK);
        assert_eq!(inst.setup(0.0), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), ERROR);
        let m = inst.messages();
        assert!(
            m.iter()
                .any(|m| m.status == ERROR && m.text.contains("inflation_pressure") && m.text.contains(expect)),
            "expected `{expect}` in {m:?}"
        );
    }
    let _ = std::fs::remove_file(&tmp);
}
