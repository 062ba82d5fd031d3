//! The test master ([`master`]) and the scenario helpers of the tire FMU's tests.

#[path = "master.rs"]
mod master;
pub use master::*;

/// The packaged tire FMU: `$RING_FMU`, else packaged now from the cdylib next to the test
/// executable into `<target>/fmu-test/RigidRingTire-<pid>.fmu`.
pub fn tire_fmu() -> PathBuf {
    packaged_fmu("RING_FMU", "RigidRingTire", &ring_fmu::cdylib_name(), ring_fmu::package)
}

/// Whether `tire_fmu` packaged a temporary file (to be removed once unpacked).
pub fn is_temporary(p: &Path) -> bool {
    is_temporary_for("RING_FMU", p)
}

// ---- scenario helpers for the tire FMU ---------------------------------------------------

use ring_fmu::direct::{self, N_INPUTS};
use ring_fmu::vr;
use std::path::{Path, PathBuf};

/// The Real input value references in [`ring_fmu::direct::INPUT_COLUMNS`] order (without the
/// Integer `terrain.surface`).
pub fn real_input_vrs() -> Vec<u32> {
    vr::REAL_INPUTS.collect()
}

/// The Real output value references in [`ring_fmu::direct::OUTPUT_COLUMNS`] order.
pub fn real_output_vrs() -> Vec<u32> {
    vr::REAL_OUTPUTS.collect()
}

/// Static loaded height of the wheel centre on rigid road for load `w` with the corrected
/// set's stiffnesses: sidewall kbz carries W, the residual spring kvr carries W + m_b g.
pub fn static_height(w: f64) -> f64 {
    let (r0, kbz, kvr, mb) = (0.546, 802.1806e3, 16910.0e3, 72.0);
    r0 - w / kbz - (w + mb * 9.80665) / kvr
}

/// A rolling, braking, bouncing wheel with a slowly varying slip angle: inputs at time `t`,
/// with per-wheel variation `k` (0..4). The wheel centre moves along +x while the heading
/// swings by ±0.02 rad; positions are the integrals of the velocities, so the held inputs are
/// consistent. Input rates are those of a vehicle (slip builds up over 0.1 s, 4–7 Hz bounce).
pub fn rolling_inputs(t: f64, k: usize) -> [f64; N_INPUTS] {
    let kf = k as f64;
    let v = 10.0 + 2.0 * kf; // forward speed
    let w0 = 2.0 * std::f64::consts::PI * (4.0 + kf); // bounce frequency
    let amp = 0.004;
    let z0 = static_height(18911.0) - 0.002 * kf;
    let z = z0 + amp * (w0 * t).sin();
    let vz = amp * w0 * (w0 * t).cos();
    let rr = 0.502;
    let slip = -0.05 * (1.0 - (-t / 0.1).exp()); // braking slip ramp
    let spin = v / rr * (1.0 + slip);
    let psi = 0.02 * (t * 3.0).sin(); // heading: slip angle, the centre moves along x
    let (s, c) = (0.5 * psi).sin_cos();
    let mut inp = direct::INPUT_DEFAULTS;
    for (r, x) in [
        (vr::POS_X, v * t),
        (vr::POS_Z, z),
        (vr::ROT_E0, c),
        (vr::ROT_E3, s),
        (vr::VEL_X, v),
        (vr::VEL_Z, vz),
        (vr::OMEGA_X, -spin * psi.sin()),
        (vr::OMEGA_Y, spin * psi.cos()),
        (vr::OMEGA_Z, 0.06 * (t * 3.0).cos()),
    ] {
        inp[direct::input_column(r)] = x;
    }
    inp
}

/// Set all inputs of `inp` (Reals and `terrain.surface`).
pub fn apply(inst: &Inst, inp: &[f64; N_INPUTS], real_vrs: &[u32]) -> i32 {
    let s = inst.set_real(real_vrs, &inp[..real_vrs.len()]);
    if s != OK {
        return s;
    }
    let surface = inp[direct::input_column(vr::TERRAIN_SURFACE)];
    inst.set_integer(&[vr::TERRAIN_SURFACE], &[surface as i32])
}

/// Initialize at t0 with the inputs at t0: returns the outputs.
pub fn init(inst: &Inst, t0: f64, inp: &[f64; N_INPUTS]) -> Vec<f64> {
    let ins = real_input_vrs();
    assert_eq!(inst.setup(t0), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(apply(inst, inp, &ins), OK);
    assert_eq!(inst.exit_init(), OK, "{:?}", inst.messages());
    let (s, out) = inst.get_real(&real_output_vrs());
    assert_eq!(s, OK);
    out
}

/// Run `n` steps of `h` from an initialized instance at step `i0` (time `i0·h`), inputs from
/// `f(t)`; outputs after every step.
pub fn run(inst: &Inst, i0: usize, h: f64, n: usize, f: impl Fn(f64) -> [f64; N_INPUTS]) -> Vec<Vec<f64>> {
    let ins = real_input_vrs();
    let outs = real_output_vrs();
    let mut hist = Vec::with_capacity(n);
    for i in 0..n {
        let t = (i0 + i) as f64 * h;
        assert_eq!(apply(inst, &f(t), &ins), OK);
        let s = inst.do_step(t, h);
        assert_eq!(s, OK, "step at t = {t}: {:?}", inst.messages());
        let (s, o) = inst.get_real(&outs);
        assert_eq!(s, OK);
        hist.push(o);
    }
    hist
}
