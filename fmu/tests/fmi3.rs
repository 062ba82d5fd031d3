//! The FMI 3.0 side of `RigidRingTire`: the packaged `RigidRingTire3.fmu` loaded with
//! libloading next to the 2.0 `RigidRingTire.fmu` and driven through the C ABI as importers
//! would. The two standards run the same model on the same variable slots, so the same inputs
//! must give the same outputs to the bit.
//!
//! The FMUs are `$RING_FMU3` and `$RING_FMU` if set (the CI script sets them to the packaged
//! files), else they are packaged here from the cdylib cargo built next to this test.

#[allow(dead_code)] // the 3.0 importer has what the fuzz tests use as well
#[path = "support/master3.rs"]
mod master3;
#[allow(dead_code)] // the 2.0 importer has what the other tests use as well
mod support;

use fmi3_shell::ffi::Fmi3Status;
use master3::*;
use ring_fmu::direct::{self, N_INPUTS};
use ring_fmu::vr;
use std::sync::OnceLock;
use support::*;

fn fmu2() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let path = tire_fmu();
        let dir = unpack(&path, "fmi3_v2");
        if is_temporary(&path) {
            let _ = std::fs::remove_file(&path);
        }
        Fmu::load(&dir, "RigidRingTire")
    })
}

fn fmu3() -> &'static Fmu3 {
    static FMU: OnceLock<Fmu3> = OnceLock::new();
    FMU.get_or_init(|| load_tire_fmu3("fmi3_v3"))
}

fn apply3(inst: &Inst3, inp: &[f64; N_INPUTS]) -> Fmi3Status {
    let (ins, n) = vrs3(vr::REAL_INPUTS);
    let s = inst.set_float64(&ins, &inp[..n]);
    if s != Fmi3Status::Ok {
        return s;
    }
    let surface = inp[direct::input_column(vr::TERRAIN_SURFACE)];
    inst.set_int32(&[vr3(vr::TERRAIN_SURFACE)], &[surface as i32])
}

fn outputs3(inst: &Inst3) -> Vec<f64> {
    let (outs, n) = vrs3(vr::REAL_OUTPUTS);
    let (s, mut o) = inst.get_float64(&outs, n);
    assert_eq!(s, Fmi3Status::Ok, "{:?}", inst.messages());
    let (s, k) = inst.get_int32(&[vr3(vr::SURFACE_ACTIVE)]);
    assert_eq!(s, Fmi3Status::Ok);
    o.push(k[0] as f64);
    o
}

fn outputs2(inst: &Inst) -> Vec<f64> {
    let (s, mut o) = inst.get_real(&real_output_vrs());
    assert_eq!(s, OK);
    let (s, k) = inst.get_integer(&[vr::SURFACE_ACTIVE]);
    assert_eq!(s, OK);
    o.push(k[0] as f64);
    o
}

/// The rolling wheel of the 2.0 host tests, switching to dense sand (surface 1) for the
/// middle third of the run.
fn inputs(t: f64) -> [f64; N_INPUTS] {
    let mut inp = rolling_inputs(t, 1);
    inp[direct::input_column(vr::TERRAIN_SURFACE)] = if (0.3..0.6).contains(&t) { 1.0 } else { 0.0 };
    inp
}

fn init3(inst: &Inst3, inp: &[f64; N_INPUTS]) {
    assert_eq!(inst.enter_init(0.0), Fmi3Status::Ok);
    assert_eq!(apply3(inst, inp), Fmi3Status::Ok);
    assert_eq!(inst.exit_init(), Fmi3Status::Ok, "{:?}", inst.messages());
}

fn run3(inst: &Inst3, i0: usize, h: f64, n: usize) -> Vec<Vec<f64>> {
    (i0..i0 + n)
        .map(|i| {
            let t = i as f64 * h;
            assert_eq!(apply3(inst, &inputs(t)), Fmi3Status::Ok);
            let s = inst.do_step(t, h);
            assert_eq!(s.status, Fmi3Status::Ok, "t = {t}: {:?}", inst.messages());
            assert_eq!((s.event, s.terminate, s.early), (0, 0, 0));
            assert_eq!(s.last_successful_time, t + h);
            outputs3(inst)
        })
        .collect()
}

#[test]
fn exports_every_fmi3_function_and_reports_version() {
    let f = fmu3();
    for name in fmi3_shell::export::FUNCTION_NAMES {
        assert!(f.has_symbol(name), "{name} is not exported");
    }
    let v = unsafe { std::ffi::CStr::from_ptr((f.get_version)()) };
    assert_eq!(v.to_str().unwrap(), "3.0");
    // the 2.0 functions are in the same binary
    for name in fmi2_shell::api::FUNCTION_NAMES {
        assert!(f.has_symbol(name), "{name} is not exported");
    }
}

#[test]
fn fmi2_and_fmi3_outputs_are_bit_identical() {
    let (h, n) = (1e-3, 900);
    let a = fmu2().instance("v2");
    init(&a, 0.0, &inputs(0.0));
    let mut hist2 = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 * h;
        assert_eq!(apply(&a, &inputs(t), &real_input_vrs()), OK);
        assert_eq!(a.do_step(t, h), OK, "{:?}", a.messages());
        hist2.push(outputs2(&a));
    }
    let b = fmu3().instance("v3");
    init3(&b, &inputs(0.0));
    let hist3 = run3(&b, 0, h, n);
    assert_same(&hist2, &hist3, "FMI 2.0 vs FMI 3.0");
    // the run crossed both surfaces and carried load
    assert!(hist3.iter().any(|o| o[o.len() - 1] == 1.0) && hist3.iter().any(|o| o[o.len() - 1] == 0.0));
    assert!(hist3.iter().any(|o| o[2] > 10e3), "force.z");
}

#[test]
fn fmu_state_get_set_and_serialize_reproduce_the_run() {
    let (h, n) = (1e-3, 200);
    let a = fmu3().instance("state");
    init3(&a, &inputs(0.0));
    run3(&a, 0, h, 250);
    let (s, saved) = a.get_state();
    assert_eq!(s, Fmi3Status::Ok);
    let (s, bytes) = a.serialize(saved);
    assert_eq!(s, Fmi3Status::Ok);
    let first = run3(&a, 250, h, n);
    assert_eq!(a.set_state(saved), Fmi3Status::Ok);
    assert_same(&first, &run3(&a, 250, h, n), "after fmi3SetFMUState");
    // into a fresh instance, through the bytes
    let b = fmu3().instance("restored");
    let (s, restored) = b.deserialize(&bytes);
    assert_eq!(s, Fmi3Status::Ok, "{:?}", b.messages());
    assert_eq!(b.set_state(restored), Fmi3Status::Ok);
    assert_same(&first, &run3(&b, 250, h, n), "after fmi3DeserializeFMUState");
    assert_eq!(b.free_state(restored), Fmi3Status::Ok);
    assert_eq!(a.free_state(saved), Fmi3Status::Ok);
    // a 2.0 state's bytes are refused by name
    let (s, _) = b.deserialize(b"FMI2SHST\x01\0\0\0");
    assert_eq!(s, Fmi3Status::Error);
    assert!(b.messages().iter().any(|m| m.text.contains("bad magic")));
}

#[test]
fn a_discarded_step_leaves_the_state_and_the_outputs_unchanged() {
    let h = 1e-3;
    let a = fmu3().instance("discard");
    init3(&a, &inputs(0.0));
    run3(&a, 0, h, 100);
    let t = 100.0 * h;
    let before = outputs3(&a);
    let mut bad = inputs(t);
    bad[2] = f64::NAN; // wheel.pos.z
    assert_eq!(apply3(&a, &bad), Fmi3Status::Ok);
    let s = a.do_step(t, h);
    assert_eq!(s.status, Fmi3Status::Discard, "{:?}", a.messages());
    assert_eq!(s.last_successful_time, t);
    assert_same(&[before], &[outputs3(&a)], "outputs after the discard");
    let msgs = a.messages();
    assert!(
        msgs.iter().any(|m| m.status == 2 && m.text.contains("rejected")),
        "{msgs:?}"
    );
    // still in Step Mode: the good inputs step on exactly as a run that never saw the NaN
    let after = run3(&a, 100, h, 50);
    let b = fmu3().instance("reference");
    init3(&b, &inputs(0.0));
    run3(&b, 0, h, 100);
    assert_same(&after, &run3(&b, 100, h, 50), "after the discard vs never discarded");
}

#[test]
fn misuse_is_refused_with_a_reason() {
    let f = fmu3();
    // instantiation
    let e = f.instance_with("x", "{wrong}", false).err().unwrap();
    assert!(e[0].text.contains("wrong instantiationToken"), "{e:?}");
    let e = f.instance_with("x", &f.token, true).err().unwrap();
    assert!(e[0].text.contains("hasEventMode"), "{e:?}");
    let a = f.instance("misuse");
    let last = |i: &Inst3| i.messages().last().map(|m| m.text.clone()).unwrap_or_default();
    // the state machine
    assert_eq!(a.do_step(0.0, 1e-3).status, Fmi3Status::Error);
    assert!(last(&a).contains("fmi3DoStep: illegal call sequence: not allowed in state 'Instantiated'"));
    // from the error state only the way back
    assert_eq!(a.enter_init(0.0), Fmi3Status::Error);
    assert_eq!(a.reset(), Fmi3Status::Ok);
    init3(&a, &inputs(0.0));
    // unsupported functions say why
    assert_eq!(unsafe { (f.enter_event_mode)(a.c) }, Fmi3Status::Error);
    assert!(last(&a).contains("not supported: hasEventMode"));
    assert_eq!(a.reset(), Fmi3Status::Ok);
    init3(&a, &inputs(0.0));
    // arrays count elements
    let (pos, _) = vrs3(vr::POS_X..=vr::POS_Z);
    assert_eq!(a.set_float64(&pos, &[0.0, 0.0]), Fmi3Status::Error);
    assert!(last(&a).contains("nValues = 2, but the 1 value references have 3 elements"));
    assert_eq!(a.reset(), Fmi3Status::Ok);
    init3(&a, &inputs(0.0));
    // time is read only, unknown and mistyped value references are named
    assert_eq!(a.get_float64(&[0], 1), (Fmi3Status::Ok, vec![0.0]));
    assert_eq!(a.set_float64(&[0], &[1.0]), Fmi3Status::Error);
    assert!(last(&a).contains("time is the independent variable"));
    assert_eq!(a.reset(), Fmi3Status::Ok);
    init3(&a, &inputs(0.0));
    assert_eq!(a.get_float64(&[9999], 1).0, Fmi3Status::Error);
    assert!(last(&a).contains("unknown value reference 9999"));
    assert_eq!(a.reset(), Fmi3Status::Ok);
    init3(&a, &inputs(0.0));
    let mut x = [0f32];
    assert_eq!(
        unsafe { (f.get_float32)(a.c, std::ptr::null(), 0, x.as_mut_ptr(), 0) },
        Fmi3Status::Ok
    );
    assert_eq!(
        unsafe { (f.get_float32)(a.c, &pos[0], 1, x.as_mut_ptr(), 3) },
        Fmi3Status::Error
    );
    assert!(last(&a).contains("is a Float64, not a Float32"));
    // a fixed parameter after initialization
    assert_eq!(a.reset(), Fmi3Status::Ok);
    init3(&a, &inputs(0.0));
    assert_eq!(a.set_string(vr3(vr::SURFACE), "dense_sand"), Fmi3Status::Error);
    assert!(last(&a).contains("fixed parameter"));
    assert_eq!(a.terminate(), Fmi3Status::Error);
    assert_eq!(a.reset(), Fmi3Status::Ok);
    init3(&a, &inputs(0.0));
    assert_eq!(a.terminate(), Fmi3Status::Ok);
}
