//! The C boundary fuzzed: random call sequences with random arguments through the FMI 2.0 and
//! FMI 3.0 functions of the packaged `RigidRingTire` binary (loaded with libloading, as a host
//! would), against a model of each standard's state machine written here from the standards
//! (FMI 2.0 section 4.2.4, FMI 3.0 section 4.2), not from the shell's masks.
//!
//! Each case is up to 60 calls (most after a regular initialization): initialization with finite or non-finite start times, inputs
//! from a rolling wheel or wild (NaN, ±inf, subnormal, ±1e300, any bit pattern), parameters in
//! and out of range, steps of zero, negative, subnormal, huge, non-finite or mistimed size, NULL
//! pointers and unknown value references, FMU states got, set, freed, serialized, corrupted and
//! restored in any order, reset anywhere, unsupported functions. Asserted after every call:
//! - the process is still there (no abort, no unwind through the C boundary);
//! - the status is one the standard allows (never Fatal or Pending), and the one the model
//!   predicts: `Error` for a call its state does not allow or with a NULL pointer or an unknown
//!   value reference, `OK` for a legal call with sane arguments on a sane instance;
//! - a `Discard` leaves the outputs and the serialized state unchanged;
//! - after an `OK` step every output is finite.
//!
//! Cases per standard: `PROPTEST_CASES`, default 500; the longer run is
//! `PROPTEST_CASES=100000 cargo test --release -p ring_fmu --test fuzz -- --nocapture` (the
//! counts of calls, steps and discards are printed). `FUZZ_TRACE=1` prints every call.

#[allow(dead_code)] // the 3.0 importer has what the other tests use as well
#[path = "support/master3.rs"]
mod master3;
#[allow(dead_code)] // the 2.0 importer has what the other tests use as well
mod support;

use fmi3_shell::ffi::Fmi3Status;
use fmi3_shell::vars::table3;
use master3::*;
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};
use ring_fmu::direct::{self, N_INPUTS};
use ring_fmu::{VARIABLES, vr};
use std::ffi::c_void;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use support::*;

// ---- the importers -------------------------------------------------------------------------

fn fmu2() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let path = tire_fmu();
        let dir = unpack(&path, "fuzz_v2");
        if is_temporary(&path) {
            let _ = std::fs::remove_file(&path);
        }
        Fmu::load(&dir, "RigidRingTire")
    })
}

fn fmu3() -> &'static Fmu3 {
    static FMU: OnceLock<Fmu3> = OnceLock::new();
    FMU.get_or_init(|| load_tire_fmu3("fuzz_v3"))
}

// ---- the calls ----------------------------------------------------------------------------

/// A parameter the fuzz sets (value reference in the table).
const PARAMS: [u32; 3] = [vr::STATIC_LOAD, vr::INTERNAL_STEP, vr::MU_SCALE];

#[derive(Debug, Clone)]
enum Op {
    /// 2.0: fmi2SetupExperiment + fmi2EnterInitializationMode; 3.0: fmi3EnterInitializationMode.
    Start(f64),
    ExitInit,
    Terminate,
    Reset,
    /// Reset, start at 0, the rolling wheel's inputs, exit initialization (the calls one by one).
    Restart,
    /// The rolling wheel's inputs at step k (sane).
    GoodInputs(u16),
    /// Wild Real inputs and surface.
    WildInputs(Vec<f64>, i32),
    /// Set `PARAMS[i]`.
    Param(usize, f64),
    GetOutputs,
    /// A getter with a value reference past the table (by the offset).
    UnknownVr(u32),
    /// A call with a NULL pointer where the standard needs one (which call: the index).
    NullPointer(u8),
    /// A call on a NULL instance (nothing changes).
    NullInstance,
    /// A step of `h` from the FMU's time (`off`: from one second later).
    Step {
        h: f64,
        off: bool,
    },
    GetState,
    SetState(usize),
    FreeState(usize),
    /// Serialize a saved state and deserialize it into a new one.
    RoundTrip(usize),
    /// Serialize, flip or cut bytes, deserialize (and free whatever comes back).
    Corrupt(usize, Vec<(u16, u8)>, u16),
    Unsupported,
}

fn wild_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(5e-324),
        Just(-2.2e-308),
        Just(1e300),
        Just(-1e300),
        Just(0.0),
        Just(-0.0),
        any::<f64>(),
        -10.0..10.0f64,
    ]
}

fn step_size() -> impl Strategy<Value = f64> {
    prop_oneof![
        12 => Just(1e-3),
        4 => 1e-6..1e-2f64,
        1 => Just(0.0),
        1 => Just(-1e-3),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(5e-324),
        1 => Just(1e300),
        1 => Just(1e3),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        1 => prop_oneof![6 => Just(0.0), 1 => wild_f64()].prop_map(Op::Start),
        1 => Just(Op::ExitInit),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        3 => Just(Op::Restart),
        6 => (0u16..2000).prop_map(Op::GoodInputs),
        2 => (proptest::collection::vec(wild_f64(), 18), -3i32..4).prop_map(|(v, s)| Op::WildInputs(v, s)),
        1 => (0usize..3, prop_oneof![Just(5e-4), Just(18e3), Just(1.0), wild_f64()]).prop_map(|(i, x)| Op::Param(i, x)),
        3 => Just(Op::GetOutputs),
        1 => any::<u32>().prop_map(Op::UnknownVr),
        1 => (0u8..6).prop_map(Op::NullPointer),
        1 => Just(Op::NullInstance),
        16 => (step_size(), proptest::bool::weighted(0.03)).prop_map(|(h, off)| Op::Step { h, off }),
        2 => Just(Op::GetState),
        2 => (0usize..4).prop_map(Op::SetState),
        1 => (0usize..4).prop_map(Op::FreeState),
        1 => (0usize..4).prop_map(Op::RoundTrip),
        1 => (0usize..4, proptest::collection::vec((any::<u16>(), any::<u8>()), 0..4), any::<u16>())
            .prop_map(|(i, f, cut)| Op::Corrupt(i, f, cut)),
        1 => Just(Op::Unsupported),
    ]
}

// ---- the model of the standards -----------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    Instantiated,
    Init,
    Step,
    /// FMI 2.0 only: after a discarded step.
    StepFailed,
    Terminated,
    Error,
}

/// What the fuzz knows of an instance.
#[derive(Debug, Clone, Copy)]
struct Shadow {
    st: St,
    time: f64,
    /// The inputs are the start values or a rolling wheel's.
    inputs_sane: bool,
    /// Wild inputs were stepped with: what comes next is unpredictable (but must be legal).
    tainted: bool,
}

impl Shadow {
    fn fresh() -> Self {
        Self {
            st: St::Instantiated,
            time: 0.0,
            inputs_sane: true,
            tainted: false,
        }
    }
    fn sane(&self) -> bool {
        self.inputs_sane && !self.tainted
    }
}

/// The two standards' differences the model needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Std {
    Fmi2,
    Fmi3,
}

/// In which states a call is allowed.
fn allowed(std: Std, op: &str, st: St) -> bool {
    use St::*;
    match op {
        "start" => st == Instantiated,
        "exit" => st == Init,
        "terminate" => match std {
            Std::Fmi2 => matches!(st, Step | StepFailed),
            Std::Fmi3 => st == Step,
        },
        "reset" | "set_state" | "state_memory" => true,
        "set" => matches!(st, Instantiated | Init | Step),
        "get" => matches!(st, Init | Step | StepFailed | Terminated | Error),
        "step" => st == Step,
        "get_state" => st != Error,
        _ => false,
    }
}

const OK_: i32 = 0;
const DISCARD_: i32 = 2;
const ERROR_: i32 = 3;

// ---- one standard's calls -----------------------------------------------------------------

/// One instance of either standard, behind the same calls (statuses as `int`).
trait Target {
    fn std(&self) -> Std;
    fn start(&self, t0: f64) -> i32;
    fn exit_init(&self) -> i32;
    fn terminate(&self) -> i32;
    fn reset(&self) -> i32;
    fn set_inputs(&self, inp: &[f64; N_INPUTS]) -> i32;
    fn set_param(&self, table_vr: u32, x: f64) -> i32;
    /// The Real outputs and `surface.active`.
    fn outputs(&self) -> (i32, Vec<f64>);
    fn unknown_vr(&self, offset: u32) -> i32;
    fn null_pointer(&self, which: u8) -> i32;
    fn null_instance(&self) -> i32;
    fn step(&self, t: f64, h: f64) -> i32;
    fn get_state(&self) -> (i32, *mut c_void);
    fn set_state(&self, s: *mut c_void) -> i32;
    fn free_state(&self, s: *mut c_void) -> i32;
    fn serialize(&self, s: *mut c_void) -> (i32, Vec<u8>);
    fn deserialize(&self, b: &[u8]) -> (i32, *mut c_void);
    fn unsupported(&self) -> i32;
    fn log(&self) -> String;
}

fn split(inp: &[f64; N_INPUTS]) -> (&[f64], i32) {
    (
        &inp[..ring_fmu::wheel::N_REAL_INPUTS],
        inp[direct::input_column(vr::TERRAIN_SURFACE)] as i32,
    )
}

impl Target for Inst<'_> {
    fn std(&self) -> Std {
        Std::Fmi2
    }
    fn start(&self, t0: f64) -> i32 {
        let s = self.setup(t0);
        if s != OK {
            return s;
        }
        self.enter_init()
    }
    fn exit_init(&self) -> i32 {
        Inst::exit_init(self)
    }
    fn terminate(&self) -> i32 {
        Inst::terminate(self)
    }
    fn reset(&self) -> i32 {
        Inst::reset(self)
    }
    fn set_inputs(&self, inp: &[f64; N_INPUTS]) -> i32 {
        let (reals, surface) = split(inp);
        let s = self.set_real(&real_input_vrs(), reals);
        if s != OK {
            return s;
        }
        self.set_integer(&[vr::TERRAIN_SURFACE], &[surface])
    }
    fn set_param(&self, table_vr: u32, x: f64) -> i32 {
        self.set_real(&[table_vr], &[x])
    }
    fn outputs(&self) -> (i32, Vec<f64>) {
        let (s, mut o) = self.get_real(&real_output_vrs());
        if s != OK {
            return (s, o);
        }
        let (s, k) = self.get_integer(&[vr::SURFACE_ACTIVE]);
        o.push(k[0] as f64);
        (s, o)
    }
    fn unknown_vr(&self, offset: u32) -> i32 {
        let vr = (VARIABLES.len() as u32).saturating_add(offset);
        self.get_real(&[vr]).0
    }
    fn null_pointer(&self, which: u8) -> i32 {
        let vrs = [vr::FORCE_X];
        let mut x = [0.0];
        unsafe {
            match which {
                0 => (self.fmu.get_real)(self.c, std::ptr::null(), 1, x.as_mut_ptr()),
                1 => (self.fmu.get_real)(self.c, vrs.as_ptr(), 1, std::ptr::null_mut()),
                2 => (self.fmu.set_real)(self.c, vrs.as_ptr(), 1, std::ptr::null()),
                3 => (self.fmu.get_state)(self.c, std::ptr::null_mut()),
                4 => (self.fmu.set_string)(self.c, [vr::SURFACE].as_ptr(), 1, [std::ptr::null()].as_ptr()),
                _ => (self.fmu.state_size)(self.c, std::ptr::null_mut(), &mut 0),
            }
        }
    }
    fn null_instance(&self) -> i32 {
        unsafe { (self.fmu.do_step)(std::ptr::null_mut(), 0.0, 1e-3, 1) }
    }
    fn step(&self, t: f64, h: f64) -> i32 {
        self.do_step(t, h)
    }
    fn get_state(&self) -> (i32, *mut c_void) {
        Inst::get_state(self)
    }
    fn set_state(&self, s: *mut c_void) -> i32 {
        Inst::set_state(self, s)
    }
    fn free_state(&self, s: *mut c_void) -> i32 {
        Inst::free_state(self, s)
    }
    fn serialize(&self, s: *mut c_void) -> (i32, Vec<u8>) {
        Inst::serialize(self, s)
    }
    fn deserialize(&self, b: &[u8]) -> (i32, *mut c_void) {
        Inst::deserialize(self, b)
    }
    fn unsupported(&self) -> i32 {
        unsafe { (self.fmu.cancel_step)(self.c) }
    }
    fn log(&self) -> String {
        format!("{:?}", self.messages().iter().map(|m| &m.text).collect::<Vec<_>>())
    }
}

impl Target for Inst3<'_> {
    fn std(&self) -> Std {
        Std::Fmi3
    }
    fn start(&self, t0: f64) -> i32 {
        self.enter_init(t0) as i32
    }
    fn exit_init(&self) -> i32 {
        Inst3::exit_init(self) as i32
    }
    fn terminate(&self) -> i32 {
        Inst3::terminate(self) as i32
    }
    fn reset(&self) -> i32 {
        Inst3::reset(self) as i32
    }
    fn set_inputs(&self, inp: &[f64; N_INPUTS]) -> i32 {
        let (reals, surface) = split(inp);
        let s = self.set_float64(&vrs3(vr::REAL_INPUTS).0, reals);
        if s != Fmi3Status::Ok {
            return s as i32;
        }
        self.set_int32(&[vr3(vr::TERRAIN_SURFACE)], &[surface]) as i32
    }
    fn set_param(&self, table_vr: u32, x: f64) -> i32 {
        self.set_float64(&[vr3(table_vr)], &[x]) as i32
    }
    fn outputs(&self) -> (i32, Vec<f64>) {
        let (vrs, n) = vrs3(vr::REAL_OUTPUTS);
        let (s, mut o) = self.get_float64(&vrs, n);
        if s != Fmi3Status::Ok {
            return (s as i32, o);
        }
        let (s, k) = self.get_int32(&[vr3(vr::SURFACE_ACTIVE)]);
        o.push(k[0] as f64);
        (s as i32, o)
    }
    fn unknown_vr(&self, offset: u32) -> i32 {
        let vr = (table3(VARIABLES).len() as u32).saturating_add(offset);
        self.get_float64(&[vr], 1).0 as i32
    }
    fn null_pointer(&self, which: u8) -> i32 {
        let (pos, _) = vrs3(vr::POS_X..=vr::POS_Z);
        let mut x = [0.0; 3];
        let (mut a, mut b, mut c) = (0u8, 0u8, 0u8);
        let s = unsafe {
            match which {
                0 => (self.fmu.get_float64)(self.c, std::ptr::null(), 1, x.as_mut_ptr(), 3),
                1 => (self.fmu.get_float64)(self.c, pos.as_ptr(), 1, std::ptr::null_mut(), 3),
                2 => (self.fmu.set_float64)(self.c, pos.as_ptr(), 1, std::ptr::null(), 3),
                3 => (self.fmu.get_state)(self.c, std::ptr::null_mut()),
                4 => (self.fmu.do_step)(self.c, 0.0, 1e-3, 0, &mut a, &mut b, &mut c, std::ptr::null_mut()),
                _ => (self.fmu.state_size)(self.c, std::ptr::null_mut(), &mut 0),
            }
        };
        s as i32
    }
    fn null_instance(&self) -> i32 {
        let (mut a, mut b, mut c, mut t) = (0u8, 0u8, 0u8, 0.0);
        unsafe { (self.fmu.do_step)(std::ptr::null_mut(), 0.0, 1e-3, 0, &mut a, &mut b, &mut c, &mut t) as i32 }
    }
    fn step(&self, t: f64, h: f64) -> i32 {
        let r = self.do_step(t, h);
        if matches!(r.status, Fmi3Status::Ok | Fmi3Status::Discard) {
            assert_eq!((r.event, r.terminate, r.early), (0, 0, 0));
        }
        r.status as i32
    }
    fn get_state(&self) -> (i32, *mut c_void) {
        let (s, p) = Inst3::get_state(self);
        (s as i32, p)
    }
    fn set_state(&self, s: *mut c_void) -> i32 {
        Inst3::set_state(self, s) as i32
    }
    fn free_state(&self, s: *mut c_void) -> i32 {
        Inst3::free_state(self, s) as i32
    }
    fn serialize(&self, s: *mut c_void) -> (i32, Vec<u8>) {
        let (r, b) = Inst3::serialize(self, s);
        (r as i32, b)
    }
    fn deserialize(&self, b: &[u8]) -> (i32, *mut c_void) {
        let (r, p) = Inst3::deserialize(self, b);
        (r as i32, p)
    }
    fn unsupported(&self) -> i32 {
        unsafe { (self.fmu.enter_event_mode)(self.c) as i32 }
    }
    fn log(&self) -> String {
        format!("{:?}", self.messages().iter().map(|m| &m.text).collect::<Vec<_>>())
    }
}

// ---- the run --------------------------------------------------------------------------------

/// Where the FMI 2.0 serialized state keeps the instance's state (magic, version, GUID hash):
/// a discard changes that byte (into *step failed*) and nothing else.
const FMI2_STATE_BYTE: usize = 8 + 4 + 8;

fn parameter_ok(table_vr: u32, x: f64) -> bool {
    let v = &VARIABLES[table_vr as usize];
    x.is_finite() && v.min.is_none_or(|m| x >= m) && v.max.is_none_or(|m| x <= m)
}

fn run_case(t: &dyn Target, ops: &[Op]) -> Result<(), TestCaseError> {
    let std = t.std();
    let mut sh = Shadow::fresh();
    let mut pool: Vec<(*mut c_void, Shadow)> = Vec::new();
    // the outcome of every call: a legal status, and the predicted one when the model knows it
    let check = |what: &str, s: i32, want: Option<i32>, sh: &Shadow| -> Result<(), TestCaseError> {
        prop_assert!(
            matches!(s, 0..=3),
            "{what}: status {s} is not one this FMU may return (state {:?})",
            sh.st
        );
        if let Some(w) = want {
            prop_assert_eq!(s, w, "{}: in state {:?}: {}", what, sh.st, t.log());
        }
        Ok(())
    };
    let on_error = |s: i32, sh: &mut Shadow| {
        if s == ERROR_ {
            sh.st = St::Error;
        }
    };
    let after = |s: i32, sh: &mut Shadow, ok: St| {
        if s == ERROR_ {
            sh.st = St::Error;
        } else if s == OK_ {
            sh.st = ok;
        }
    };
    for op in ops {
        CALLS.fetch_add(1, Relaxed);
        if std::env::var_os("FUZZ_TRACE").is_some() {
            eprintln!("fuzz call: {op:?} in {:?}", sh.st);
        }
        match op {
            Op::Start(t0) => {
                let legal = allowed(std, "start", sh.st);
                let s = t.start(*t0);
                let want = if legal && t0.is_finite() { OK_ } else { ERROR_ };
                check("start", s, Some(want), &sh)?;
                if s == OK_ {
                    sh.time = *t0;
                }
                after(s, &mut sh, St::Init);
            }
            Op::ExitInit => {
                let legal = allowed(std, "exit", sh.st);
                let s = t.exit_init();
                let want = if !legal {
                    Some(ERROR_)
                } else if sh.sane() {
                    Some(OK_)
                } else {
                    None
                };
                check("exit initialization", s, want, &sh)?;
                prop_assert!(s != DISCARD_);
                after(s, &mut sh, St::Step);
            }
            Op::Terminate => {
                let legal = allowed(std, "terminate", sh.st);
                let s = t.terminate();
                check("terminate", s, Some(if legal { OK_ } else { ERROR_ }), &sh)?;
                after(s, &mut sh, St::Terminated);
            }
            Op::Reset => {
                check("reset", t.reset(), Some(OK_), &sh)?;
                sh = Shadow::fresh();
            }
            Op::Restart => {
                check("reset", t.reset(), Some(OK_), &sh)?;
                sh = Shadow::fresh();
                check("start", t.start(0.0), Some(OK_), &sh)?;
                check("set inputs", t.set_inputs(&rolling_inputs(0.0, 0)), Some(OK_), &sh)?;
                check("exit initialization", t.exit_init(), Some(OK_), &sh)?;
                sh.st = St::Step;
            }
            Op::GoodInputs(k) => {
                let legal = allowed(std, "set", sh.st);
                let s = t.set_inputs(&rolling_inputs(*k as f64 * 1e-3, 0));
                check("set inputs", s, Some(if legal { OK_ } else { ERROR_ }), &sh)?;
                if s == OK_ {
                    sh.inputs_sane = true;
                }
                on_error(s, &mut sh);
            }
            Op::WildInputs(v, surface) => {
                let legal = allowed(std, "set", sh.st);
                let mut inp = [0.0; N_INPUTS];
                inp[..v.len()].copy_from_slice(v);
                inp[direct::input_column(vr::TERRAIN_SURFACE)] = *surface as f64;
                let s = t.set_inputs(&inp);
                // inputs are not range-checked when set: the step decides
                check("set wild inputs", s, Some(if legal { OK_ } else { ERROR_ }), &sh)?;
                if s == OK_ {
                    sh.inputs_sane = false;
                }
                on_error(s, &mut sh);
            }
            Op::Param(i, x) => {
                let p = PARAMS[*i];
                let var = &VARIABLES[p as usize];
                let tunable = var.variability == fmi2_shell::Variability::Tunable;
                let legal = allowed(std, "set", sh.st) && (tunable || matches!(sh.st, St::Instantiated | St::Init));
                let s = t.set_param(p, *x);
                let want = if legal && parameter_ok(p, *x) { OK_ } else { ERROR_ };
                check(var.name, s, Some(want), &sh)?;
                on_error(s, &mut sh);
            }
            Op::GetOutputs => {
                let legal = allowed(std, "get", sh.st);
                let (s, o) = t.outputs();
                let want = if !legal {
                    Some(ERROR_)
                } else if sh.st != St::Init || sh.sane() {
                    Some(OK_)
                } else {
                    None
                };
                check("get outputs", s, want, &sh)?;
                if s == OK_ && matches!(sh.st, St::Step | St::Terminated) && !sh.tainted {
                    prop_assert!(o.iter().all(|x| x.is_finite()), "outputs {o:?}");
                }
                on_error(s, &mut sh);
            }
            Op::UnknownVr(off) => {
                let s = t.unknown_vr(*off);
                check("unknown value reference", s, Some(ERROR_), &sh)?;
                on_error(s, &mut sh);
            }
            Op::NullPointer(w) => {
                let s = t.null_pointer(*w);
                check("NULL pointer", s, Some(ERROR_), &sh)?;
                on_error(s, &mut sh);
            }
            Op::NullInstance => {
                check("NULL instance", t.null_instance(), Some(ERROR_), &sh)?;
            }
            Op::Step { h, off } => {
                let legal = allowed(std, "step", sh.st);
                let start = if *off { sh.time + 1.0 } else { sh.time };
                // the outputs and the state before, to compare with after a discard
                let before = if legal {
                    let (gs, p) = t.get_state();
                    prop_assert_eq!(gs, OK_);
                    let (ss, bytes) = t.serialize(p);
                    prop_assert_eq!(ss, OK_);
                    prop_assert_eq!(t.free_state(p), OK_);
                    let (os, o) = t.outputs();
                    prop_assert_eq!(os, OK_);
                    Some((bytes, o))
                } else {
                    None
                };
                let s = t.step(start, *h);
                let want = if !legal || *off || !(h.is_finite() && *h > 0.0) {
                    Some(ERROR_)
                } else if sh.sane() && (1e-6..=1e-2).contains(h) {
                    Some(OK_)
                } else {
                    None
                };
                check(&format!("step from {start} by {h}"), s, want, &sh)?;
                match s {
                    OK_ => {
                        STEPS_OK.fetch_add(1, Relaxed);
                        sh.time += h;
                        if !sh.inputs_sane {
                            sh.tainted = true;
                        }
                        let (os, o) = t.outputs();
                        prop_assert_eq!(os, OK_);
                        prop_assert!(
                            o.iter().all(|x| x.is_finite()),
                            "outputs after an OK step by {} are not all finite: {:?}",
                            h,
                            o
                        );
                    }
                    DISCARD_ => {
                        DISCARDS.fetch_add(1, Relaxed);
                        sh.st = match std {
                            Std::Fmi2 => St::StepFailed,
                            Std::Fmi3 => St::Step,
                        };
                        let (bytes, o) = before.expect("a discard from a legal step");
                        let (os, o2) = t.outputs();
                        prop_assert_eq!(os, OK_);
                        prop_assert!(
                            o.iter().zip(&o2).all(|(a, b)| a.to_bits() == b.to_bits()),
                            "a discard changed the outputs"
                        );
                        let (gs, p) = t.get_state();
                        prop_assert_eq!(gs, OK_);
                        let (_, mut now) = t.serialize(p);
                        prop_assert_eq!(t.free_state(p), OK_);
                        let mut was = bytes;
                        if std == Std::Fmi2 {
                            was[FMI2_STATE_BYTE] = 0;
                            now[FMI2_STATE_BYTE] = 0;
                        }
                        prop_assert!(was == now, "a discard changed the serialized state");
                    }
                    _ => sh.st = St::Error,
                }
            }
            Op::GetState => {
                let legal = allowed(std, "get_state", sh.st);
                if pool.len() == 4 {
                    let (p, _) = pool.remove(0);
                    prop_assert_eq!(t.free_state(p), OK_);
                }
                let (s, p) = t.get_state();
                check("get FMU state", s, Some(if legal { OK_ } else { ERROR_ }), &sh)?;
                if s == OK_ {
                    pool.push((p, sh));
                }
                on_error(s, &mut sh);
            }
            Op::SetState(i) => {
                let s = match pool.get(*i % pool.len().max(1)) {
                    Some(&(p, saved)) => {
                        let s = t.set_state(p);
                        check("set FMU state", s, Some(OK_), &sh)?;
                        sh = saved;
                        s
                    }
                    None => {
                        let s = t.set_state(std::ptr::null_mut());
                        check("set FMU state NULL", s, Some(ERROR_), &sh)?;
                        s
                    }
                };
                on_error(s, &mut sh);
            }
            Op::FreeState(i) => {
                if !pool.is_empty() {
                    let (p, _) = pool.remove(*i % pool.len());
                    check("free FMU state", t.free_state(p), Some(OK_), &sh)?;
                }
            }
            Op::RoundTrip(i) => {
                if let Some(&(p, saved)) = pool.get(*i % pool.len().max(1)) {
                    let (s, bytes) = t.serialize(p);
                    check("serialize", s, Some(OK_), &sh)?;
                    let (s, q) = t.deserialize(&bytes);
                    check("deserialize", s, Some(OK_), &sh)?;
                    let (s, again) = t.serialize(q);
                    check("serialize again", s, Some(OK_), &sh)?;
                    prop_assert!(again == bytes, "serialize ∘ deserialize is not the identity");
                    if pool.len() == 4 {
                        let (old, _) = pool.remove(0);
                        prop_assert_eq!(t.free_state(old), OK_);
                    }
                    pool.push((q, saved));
                }
            }
            Op::Corrupt(i, flips, cut) => {
                if let Some(&(p, _)) = pool.get(*i % pool.len().max(1)) {
                    let (s, mut bytes) = t.serialize(p);
                    check("serialize", s, Some(OK_), &sh)?;
                    for (at, x) in flips {
                        let n = bytes.len();
                        bytes[*at as usize % n] ^= x | 1;
                    }
                    if (*cut as usize).is_multiple_of(3) {
                        bytes.truncate(*cut as usize % bytes.len());
                    }
                    let (s, q) = t.deserialize(&bytes);
                    check("deserialize corrupted", s, None, &sh)?;
                    prop_assert!(s != DISCARD_);
                    if s == OK_ {
                        prop_assert_eq!(t.free_state(q), OK_);
                    }
                    on_error(s, &mut sh);
                }
            }
            Op::Unsupported => {
                let s = t.unsupported();
                check("unsupported function", s, Some(ERROR_), &sh)?;
                on_error(s, &mut sh);
            }
        }
    }
    for (p, _) in pool {
        prop_assert_eq!(t.free_state(p), OK_);
    }
    eprintln!(
        "fuzz: {} calls so far, {} OK steps, {} discards",
        CALLS.load(Relaxed),
        STEPS_OK.load(Relaxed),
        DISCARDS.load(Relaxed)
    );
    Ok(())
}

/// A case: most start with a regular initialization (so that most calls meet a stepping
/// instance), then up to 40 random calls.
fn case() -> impl Strategy<Value = Vec<Op>> {
    (proptest::bool::weighted(0.8), proptest::collection::vec(op(), 1..60)).prop_map(|(init, ops)| {
        let head = [Op::Start(0.0), Op::GoodInputs(0), Op::ExitInit];
        if init {
            head.into_iter().chain(ops).collect()
        } else {
            ops
        }
    })
}

/// Calls made and steps taken by the fuzz (printed at the end of each test, for the record).
static CALLS: AtomicUsize = AtomicUsize::new(0);
static STEPS_OK: AtomicUsize = AtomicUsize::new(0);
static DISCARDS: AtomicUsize = AtomicUsize::new(0);

/// Cases per test: `PROPTEST_CASES`, else 500.
fn config() -> Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(500);
    Config {
        cases,
        // the cases are fast and independent; a failure is shrunk and printed, not stored
        failure_persistence: Some(Box::new(FileFailurePersistence::Off)),
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn fmi2_random_call_sequences(ops in case()) {
        let inst = fmu2().instance("fuzz");
        run_case(&inst, &ops)?;
    }

    #[test]
    fn fmi3_random_call_sequences(ops in case()) {
        let inst = fmu3().instance("fuzz");
        run_case(&inst, &ops)?;
    }
}
