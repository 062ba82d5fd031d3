//! Native cost of one communication step of 1 ms through the C ABI (a Rust host driving the
//! packaged FMU binary): `fmi2SetReal` (18 inputs) + `fmi2DoStep` + `fmi2GetReal` (17 outputs),
//! for the tire FMU and for the pass-through FMU built with the same shell, and the tire's
//! `ring_model::host::Tire::step` called directly.
//!
//! `cargo bench -p ring_fmu --bench native` (uses `$RING_FMU` if set, else packages the tire FMU
//! from the target folder; the pass-through is `$PASSTHROUGH_FMU` or `<target>/fmu/PassThrough.fmu`
//! made by `package_passthrough`).

// The test master, shared by source with the host tests (which use all of it); the benchmark
// drives only its real inputs and outputs and steps, so the rest is unused here.
#[allow(dead_code)]
#[path = "../tests/support/mod.rs"]
mod support;

use ring_fmu::direct::input_column;
use ring_fmu::vr;
use std::time::Instant;
use support::*;

fn time_loop(n: usize, mut f: impl FnMut(usize)) -> f64 {
    // warm up, then the best of 5 runs (least disturbed by the other core's work)
    for i in 0..n / 10 {
        f(i);
    }
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t0 = Instant::now();
        for i in 0..n {
            f(i);
        }
        best = best.min(t0.elapsed().as_secs_f64() / n as f64);
    }
    best
}

fn main() {
    let n = 200_000;
    let h = 1e-3;
    let tire_path = tire_fmu();
    let tire = Fmu::load(&unpack(&tire_path, "bench_tire"), "RigidRingTire");
    if is_temporary(&tire_path) {
        let _ = std::fs::remove_file(&tire_path);
    }
    let inst = tire.instance("bench");
    let rolling = rolling_inputs(0.0, 0);
    init(&inst, 0.0, &rolling);
    let ins = real_input_vrs();
    let outs = real_output_vrs();
    let mut out = vec![0.0; outs.len()];
    let mut t = 0.0;
    // the inputs of a wheel rolling steadily at 10 m/s with 5 % brake slip (advance x with time)
    let mut inp = rolling;
    inp[input_column(vr::POS_Z)] = static_height(18911.0);
    inp[input_column(vr::VEL_Z)] = 0.0;
    let full = time_loop(n, |_| unsafe {
        inp[input_column(vr::POS_X)] = 10.0 * t;
        (tire.set_real)(inst.c, ins.as_ptr(), ins.len(), inp.as_ptr());
        let s = (tire.do_step)(inst.c, t, h, 1);
        assert_eq!(s, 0);
        (tire.get_real)(inst.c, outs.as_ptr(), outs.len(), out.as_mut_ptr());
        t += h;
    });
    let step_only = time_loop(n, |_| unsafe {
        let s = (tire.do_step)(inst.c, t, h, 1);
        assert_eq!(s, 0);
        t += h;
    });
    assert!(out[2] > 1000.0, "the benchmark wheel must be loaded: Fz = {}", out[2]);

    // ring_model directly
    let set = ring_model::paramfile::ParamSet::builtin(ring_model::paramfile::DEFAULT_SET).unwrap();
    let model = ring_model::model::TireModel::new(
        &set.resolve("rigid_road", set.nominal_load()).unwrap(),
        Default::default(),
    )
    .unwrap();
    let mut direct = ring_model::host::Tire::new(model, 5e-4);
    let kin = ring_model::host::WheelKinematics::from_quaternion(
        [0.0, 0.0, inp[input_column(vr::POS_Z)]],
        [
            inp[input_column(vr::VEL_X)],
            inp[input_column(vr::VEL_Y)],
            inp[input_column(vr::VEL_Z)],
        ],
        [
            inp[input_column(vr::ROT_E0)],
            inp[input_column(vr::ROT_E1)],
            inp[input_column(vr::ROT_E2)],
            inp[input_column(vr::ROT_E3)],
        ],
        [
            inp[input_column(vr::OMEGA_X)],
            inp[input_column(vr::OMEGA_Y)],
            inp[input_column(vr::OMEGA_Z)],
        ],
    );
    let ter = ring_model::host::TerrainInput::level(0.0);
    direct.initialize(&kin, &ter).unwrap();
    let direct_step = time_loop(n, |_| {
        std::hint::black_box(direct.step(std::hint::black_box(&kin), &ter, h).unwrap());
    });

    // pass-through
    let pt_path = std::env::var_os("PASSTHROUGH_FMU")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            fmi2_shell::package::target_dir()
                .unwrap()
                .join("fmu")
                .join("PassThrough.fmu")
        });
    assert!(
        pt_path.is_file(),
        "{} not found: package it first (cargo build --release -p passthrough_fmu && target/release/package_passthrough) or set PASSTHROUGH_FMU",
        pt_path.display()
    );
    let pt = Fmu::load(&unpack(&pt_path, "bench_pt"), "PassThrough");
    let pinst = pt.instance("bench_pt");
    assert_eq!(pinst.setup(0.0), 0);
    assert_eq!(pinst.enter_init(), 0);
    assert_eq!(pinst.exit_init(), 0);
    let pin: Vec<u32> = (0..18).collect();
    let pout: Vec<u32> = (18..35).collect();
    let mut t = 0.0;
    let pass = time_loop(n, |_| unsafe {
        (pt.set_real)(pinst.c, pin.as_ptr(), pin.len(), inp.as_ptr());
        let s = (pt.do_step)(pinst.c, t, h, 1);
        assert_eq!(s, 0);
        (pt.get_real)(pinst.c, pout.as_ptr(), pout.len(), out.as_mut_ptr());
        t += h;
    });
    println!("native (Rust host through the C ABI), doStep(1 ms) with internal_step 0.5 ms:");
    println!("  tire FMU   setReal(18) + doStep + getReal(17): {:8.0} ns", full * 1e9);
    println!(
        "  tire FMU   doStep only:                         {:8.0} ns",
        step_only * 1e9
    );
    println!(
        "  ring_model Tire::step(1 ms) called directly:    {:8.0} ns",
        direct_step * 1e9
    );
    println!(
        "  pass-through setReal(18) + doStep + getReal(17): {:7.0} ns",
        pass * 1e9
    );
}
