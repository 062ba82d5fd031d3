//! One FMU instance and the FMI 2.0 co-simulation state machine.
//!
//! Every FMI function first checks the instance's state against its mask (the pattern of
//! modelica/Reference-FMUs): a call in the wrong state is logged and returns `fmi2Error`.
//! Any `fmi2Error` puts the instance into the *error* state, from which only the getters,
//! `fmi2SetFMUstate` (to a state saved before), `fmi2Reset`, `fmi2SetDebugLogging` and
//! `fmi2FreeInstance` lead on (FMI 2.0, section 2.1.3). `fmi2Discard` from `fmi2DoStep` leaves
//! the state unchanged and the instance in *step failed*.

use crate::ffi::Fmi2Status;
use crate::log::Logger;
use crate::model::{Env, Model, StepFailure};
use crate::ser::{Put, Reader};
use crate::vars::{Kind, Values, Var};
use std::ffi::CString;
use std::path::PathBuf;

/// FMI 2.0 co-simulation states (bit flags for the masks).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum State {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated = 1,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode = 2,
    /// Ready for `fmi2DoStep`.
    StepComplete = 4,
    /// `fmi2DoStep` returned `fmi2Discard`.
    StepFailed = 8,
    /// After `fmi2Terminate`.
    Terminated = 16,
    /// After any `fmi2Error`.
    Error = 32,
}

impl State {
    /// Name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Instantiated => "instantiated",
            Self::InitializationMode => "initialization mode",
            Self::StepComplete => "step complete",
            Self::StepFailed => "step failed",
            Self::Terminated => "terminated",
            Self::Error => "error",
        }
    }

    fn from_u8(v: u8) -> Option<Self> {
        [
            Self::Instantiated,
            Self::InitializationMode,
            Self::StepComplete,
            Self::StepFailed,
            Self::Terminated,
            Self::Error,
        ]
        .into_iter()
        .find(|s| *s as u32 == v as u32)
    }
}

/// State masks: in which states each function may be called.
pub mod mask {
    use super::State::*;
    const fn m(states: &[super::State]) -> u32 {
        let mut x = 0;
        let mut i = 0;
        while i < states.len() {
            x |= states[i] as u32;
            i += 1;
        }
        x
    }
    /// Every state.
    pub const ANY: u32 = m(&[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ]);
    /// `fmi2SetupExperiment`.
    pub const SETUP_EXPERIMENT: u32 = m(&[Instantiated]);
    /// `fmi2EnterInitializationMode`.
    pub const ENTER_INITIALIZATION_MODE: u32 = m(&[Instantiated]);
    /// `fmi2ExitInitializationMode`.
    pub const EXIT_INITIALIZATION_MODE: u32 = m(&[InitializationMode]);
    /// `fmi2Terminate`.
    pub const TERMINATE: u32 = m(&[StepComplete, StepFailed]);
    /// `fmi2Reset`.
    pub const RESET: u32 = ANY;
    /// `fmi2GetReal` and the other getters.
    pub const GET: u32 = m(&[InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    /// `fmi2SetReal` and the other setters (which variables: see `Instance::settable`).
    pub const SET: u32 = m(&[Instantiated, InitializationMode, StepComplete]);
    /// `fmi2GetFMUstate` (not in the error state: the state would be corrupt).
    pub const GET_FMU_STATE: u32 = m(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated]);
    /// `fmi2SetFMUstate` (also the way out of the error state).
    pub const SET_FMU_STATE: u32 = ANY;
    /// `fmi2FreeFMUstate`, (de)serialization.
    pub const FMU_STATE_MEMORY: u32 = ANY;
    /// `fmi2DoStep`.
    pub const DO_STEP: u32 = m(&[StepComplete]);
    /// `fmi2GetStatus` and friends.
    pub const STATUS: u32 = m(&[StepComplete, StepFailed, Terminated]);
    /// Functions this FMU does not support (they log and fail in every state).
    pub const UNSUPPORTED: u32 = ANY;
}

/// Magic number at the start of every instance (detects foreign pointers).
pub const INSTANCE_MAGIC: u64 = 0x4649_4d32_5348_454c; // "FIM2SHEL"
/// Magic number at the start of every saved FMU state.
pub const STATE_MAGIC: u64 = 0x4649_4d32_5354_4154; // "FIM2STAT"
const SERIAL_MAGIC: &[u8; 8] = b"FMI2SHST";
const SERIAL_VERSION: u32 = 1;

/// Communication points closer than this (relative to 1 + |t|) are the same point.
pub const TIME_TOLERANCE: f64 = 1e-9;

/// Whether two times are the same communication point.
pub fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= TIME_TOLERANCE * (1.0 + a.abs().max(b.abs()))
}

/// An FMU state saved by `fmi2GetFMUstate` (or made by `fmi2DeSerializeFMUstate`).
#[repr(C)]
#[derive(Debug, Clone)]
pub struct Saved<M: Model> {
    /// [`STATE_MAGIC`].
    pub magic: u64,
    /// Hash of the GUID of the FMU that made it.
    pub guid_hash: u64,
    pub(crate) core: Core<M>,
}

/// Everything of an instance that an FMU state restores.
#[derive(Debug, Clone)]
pub(crate) struct Core<M: Model> {
    pub(crate) state: State,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    /// Values changed since the model last initialized (initialization mode only).
    pub(crate) dirty: bool,
    pub(crate) values: Values,
    pub(crate) model: M,
}

/// One instance.
#[repr(C)]
pub struct Instance<M: Model> {
    /// [`INSTANCE_MAGIC`].
    pub magic: u64,
    /// Hash of this FMU's GUID.
    pub guid_hash: u64,
    pub(crate) log: Logger,
    pub(crate) resources: Option<PathBuf>,
    pub(crate) core: Core<M>,
}

impl<M: Model> crate::handle::Handle for Instance<M> {
    const MAGIC: u64 = INSTANCE_MAGIC;
    fn magic_mut(&mut self) -> &mut u64 {
        &mut self.magic
    }
}

impl<M: Model> crate::handle::Handle for Saved<M> {
    const MAGIC: u64 = STATE_MAGIC;
    fn magic_mut(&mut self) -> &mut u64 {
        &mut self.magic
    }
}

/// 64-bit FNV-1a.
pub fn fnv64(data: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in data {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl<M: Model> Instance<M> {
    /// A new instance (after the checks of `fmi2Instantiate`).
    pub fn new(log: Logger, resources: Option<PathBuf>, guid: &str) -> Self {
        Self {
            magic: INSTANCE_MAGIC,
            guid_hash: fnv64(guid.as_bytes()),
            log,
            resources,
            core: Core {
                state: State::Instantiated,
                time: 0.0,
                start_time: 0.0,
                stop_time: None,
                dirty: true,
                values: Values::start(M::variables()),
                model: M::new(),
            },
        }
    }

    /// Current state.
    pub fn state(&self) -> State {
        self.core.state
    }

    /// Current time.
    pub fn time(&self) -> f64 {
        self.core.time
    }

    /// The values (for tests).
    pub fn values(&self) -> &Values {
        &self.core.values
    }

    /// The logger.
    pub fn logger(&self) -> &Logger {
        &self.log
    }

    /// Log `message` as an error, enter the error state, return `fmi2Error`.
    pub fn fail(&mut self, message: &str) -> Fmi2Status {
        self.log.log(Fmi2Status::Error, message);
        self.core.state = State::Error;
        Fmi2Status::Error
    }

    /// Log and return `fmi2Discard` (no state change).
    pub fn discard(&self, message: &str) -> Fmi2Status {
        self.log.log(Fmi2Status::Discard, message);
        Fmi2Status::Discard
    }

    /// Check the state mask of `function`; on failure log, enter the error state.
    pub fn allowed(&mut self, mask: u32, function: &str) -> bool {
        if self.core.state as u32 & mask != 0 {
            return true;
        }
        let msg = format!(
            "{function}: illegal call sequence: not allowed in state '{}'",
            self.core.state.name()
        );
        self.fail(&msg);
        false
    }

    fn split(&mut self) -> (&mut Core<M>, Env<'_>) {
        (
            &mut self.core,
            Env {
                resources: self.resources.as_deref(),
                log: &self.log,
            },
        )
    }

    // ---- life cycle -------------------------------------------------------------------

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Fmi2Status {
        const F: &str = "fmi2SetupExperiment";
        if !self.allowed(mask::SETUP_EXPERIMENT, F) {
            return Fmi2Status::Error;
        }
        if !start.is_finite() {
            return self.fail(&format!("{F}: startTime = {start} must be finite"));
        }
        if let Some(s) = stop.filter(|s| !(s.is_finite() && *s >= start)) {
            return self.fail(&format!(
                "{F}: stopTime = {s} must be finite and not before startTime = {start}"
            ));
        }
        self.core.start_time = start;
        self.core.time = start;
        self.core.stop_time = stop;
        Fmi2Status::Ok
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Fmi2Status {
        if !self.allowed(mask::ENTER_INITIALIZATION_MODE, "fmi2EnterInitializationMode") {
            return Fmi2Status::Error;
        }
        self.core.state = State::InitializationMode;
        self.core.dirty = true;
        Fmi2Status::Ok
    }

    fn initialize_if_dirty(&mut self, function: &str) -> Fmi2Status {
        if self.core.state != State::InitializationMode || !self.core.dirty {
            return Fmi2Status::Ok;
        }
        let (core, env) = self.split();
        match core.model.initialize(&mut core.values, &env) {
            Ok(()) => {
                self.core.dirty = false;
                Fmi2Status::Ok
            }
            Err(e) => self.fail(&format!("{function}: initialization failed: {e}")),
        }
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Fmi2Status {
        const F: &str = "fmi2ExitInitializationMode";
        if !self.allowed(mask::EXIT_INITIALIZATION_MODE, F) {
            return Fmi2Status::Error;
        }
        let s = self.initialize_if_dirty(F);
        if s != Fmi2Status::Ok {
            return s;
        }
        self.core.state = State::StepComplete;
        self.log
            .log(Fmi2Status::Ok, &format!("{F}: initialized at t = {}", self.core.time));
        Fmi2Status::Ok
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Fmi2Status {
        if !self.allowed(mask::TERMINATE, "fmi2Terminate") {
            return Fmi2Status::Error;
        }
        self.core.state = State::Terminated;
        Fmi2Status::Ok
    }

    /// `fmi2Reset`: back to the state after `fmi2Instantiate` (logging settings are kept).
    pub fn reset(&mut self) -> Fmi2Status {
        if !self.allowed(mask::RESET, "fmi2Reset") {
            return Fmi2Status::Error;
        }
        self.core = Core {
            state: State::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            dirty: true,
            values: Values::start(M::variables()),
            model: M::new(),
        };
        Fmi2Status::Ok
    }

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Fmi2Status {
        if !self.allowed(mask::ANY, "fmi2SetDebugLogging") {
            return Fmi2Status::Error;
        }
        match self.log.set(on, categories) {
            Ok(()) => Fmi2Status::Ok,
            Err(c) => {
                let known: Vec<&str> = crate::log::CATEGORIES.iter().map(|c| c.0).collect();
                self.fail(&format!(
                    "fmi2SetDebugLogging: unknown log category \"{c}\" (declared: {})",
                    known.join(", ")
                ))
            }
        }
    }

    // ---- variables ----------------------------------------------------------------------

    fn var(&self, vr: u32, kind: Kind) -> Result<&'static Var, String> {
        let vars = M::variables();
        let v = vars
            .get(vr as usize)
            .ok_or_else(|| format!("unknown value reference {vr} (this FMU has 0..{})", vars.len() - 1))?;
        if v.kind != kind {
            return Err(format!(
                "value reference {vr} ({}) is a {}, not a {}",
                v.name,
                v.kind.xml(),
                kind.xml()
            ));
        }
        Ok(v)
    }

    /// Whether `v` may be set in the current state (FMI 2.0, table in section 4.2.4).
    fn settable(&self, v: &Var) -> Result<(), String> {
        let st = self.core.state;
        v.settable(matches!(st, State::Instantiated | State::InitializationMode), st.name())
    }

    /// Check a setter's arguments, then apply `write` to each (vr, index) — all or nothing.
    fn set_values(
        &mut self,
        function: &str,
        vrs: &[u32],
        kind: Kind,
        check: impl Fn(&Var, usize) -> Result<(), String>,
        mut write: impl FnMut(&mut Values, usize, usize),
    ) -> Fmi2Status {
        if !self.allowed(mask::SET, function) {
            return Fmi2Status::Error;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let r = self.var(vr, kind).and_then(|v| {
                self.settable(v)?;
                check(v, i)
            });
            if let Err(e) = r {
                return self.fail(&format!("{function}: {e}"));
            }
        }
        for (i, &vr) in vrs.iter().enumerate() {
            write(&mut self.core.values, vr as usize, i);
        }
        if !vrs.is_empty() {
            self.core.dirty = true;
        }
        Fmi2Status::Ok
    }

    fn get_check(&mut self, function: &str, vrs: &[u32], kind: Kind) -> Fmi2Status {
        if !self.allowed(mask::GET, function) {
            return Fmi2Status::Error;
        }
        for &vr in vrs {
            if let Err(e) = self.var(vr, kind) {
                return self.fail(&format!("{function}: {e}"));
            }
        }
        self.initialize_if_dirty(function)
    }

    /// `fmi2SetReal`.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Fmi2Status {
        self.set_values(
            "fmi2SetReal",
            vrs,
            Kind::Real,
            |v, i| v.check_value(values[i]),
            |vals, vr, i| vals.real[vr] = values[i],
        )
    }

    /// `fmi2SetInteger`.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Fmi2Status {
        self.set_values(
            "fmi2SetInteger",
            vrs,
            Kind::Integer,
            |v, i| v.check_value(values[i] as f64),
            |vals, vr, i| vals.int[vr] = values[i],
        )
    }

    /// `fmi2SetBoolean`.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Fmi2Status {
        self.set_values(
            "fmi2SetBoolean",
            vrs,
            Kind::Boolean,
            |_, _| Ok(()),
            |vals, vr, i| vals.boolean[vr] = values[i],
        )
    }

    /// `fmi2SetString` (`None`: a NULL pointer, rejected).
    pub fn set_string(&mut self, vrs: &[u32], values: &[Option<CString>]) -> Fmi2Status {
        self.set_values(
            "fmi2SetString",
            vrs,
            Kind::String,
            |v, i| {
                if values[i].is_some() {
                    Ok(())
                } else {
                    Err(format!("value for {} is a NULL pointer", v.name))
                }
            },
            |vals, vr, i| vals.string[vr] = values[i].clone().unwrap_or_default(),
        )
    }

    /// `fmi2GetReal`.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Fmi2Status {
        let s = self.get_check("fmi2GetReal", vrs, Kind::Real);
        if s == Fmi2Status::Ok {
            for (o, &vr) in out.iter_mut().zip(vrs) {
                *o = self.core.values.real[vr as usize];
            }
        }
        s
    }

    /// `fmi2GetInteger`.
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Fmi2Status {
        let s = self.get_check("fmi2GetInteger", vrs, Kind::Integer);
        if s == Fmi2Status::Ok {
            for (o, &vr) in out.iter_mut().zip(vrs) {
                *o = self.core.values.int[vr as usize];
            }
        }
        s
    }

    /// `fmi2GetBoolean`.
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Fmi2Status {
        let s = self.get_check("fmi2GetBoolean", vrs, Kind::Boolean);
        if s == Fmi2Status::Ok {
            for (o, &vr) in out.iter_mut().zip(vrs) {
                *o = self.core.values.boolean[vr as usize];
            }
        }
        s
    }

    /// `fmi2GetString`: pointers into the instance's strings (valid until the variable is set
    /// again, or the instance is reset or freed).
    pub fn get_string(&mut self, vrs: &[u32], out: &mut [*const std::ffi::c_char]) -> Fmi2Status {
        let s = self.get_check("fmi2GetString", vrs, Kind::String);
        if s == Fmi2Status::Ok {
            for (o, &vr) in out.iter_mut().zip(vrs) {
                *o = self.core.values.string[vr as usize].as_ptr();
            }
        }
        s
    }

    // ---- stepping -------------------------------------------------------------------------

    /// `fmi2DoStep`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Fmi2Status {
        const F: &str = "fmi2DoStep";
        if !self.allowed(mask::DO_STEP, F) {
            return Fmi2Status::Error;
        }
        if !t.is_finite() || !same_time(t, self.core.time) {
            let msg = format!(
                "{F}: currentCommunicationPoint = {t:.17} but the FMU is at t = {:.17} (tolerance {TIME_TOLERANCE} relative to 1 + |t|)",
                self.core.time
            );
            return self.fail(&msg);
        }
        if !(h.is_finite() && h > 0.0) {
            return self.fail(&format!(
                "{F}: communicationStepSize = {h} must be a positive finite number"
            ));
        }
        if let Some(stop) = self
            .core
            .stop_time
            .filter(|stop| t + h > *stop && !same_time(t + h, *stop))
        {
            return self.fail(&format!(
                "{F}: step from t = {t} by {h} passes the stop time {stop} set in fmi2SetupExperiment"
            ));
        }
        let (core, env) = self.split();
        match core.model.step(&mut core.values, t, h, &env) {
            Ok(()) => {
                self.core.time = t + h;
                Fmi2Status::Ok
            }
            Err(StepFailure::Discard(e)) => {
                self.core.state = State::StepFailed;
                self.discard(&format!(
                    "{F}: step from t = {t} by {h} s rejected, state unchanged (last successful time {t}): {e}"
                ))
            }
            Err(StepFailure::Error(e)) => self.fail(&format!("{F}: step from t = {t} by {h} s failed: {e}")),
        }
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`: the end of the last successful step (the
    /// start of a discarded one).
    pub fn last_successful_time(&mut self) -> Result<f64, Fmi2Status> {
        if !self.allowed(mask::STATUS, "fmi2GetRealStatus") {
            return Err(Fmi2Status::Error);
        }
        Ok(self.core.time)
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`: this FMU never asks the master to stop.
    pub fn terminated_status(&mut self) -> Result<bool, Fmi2Status> {
        if !self.allowed(mask::STATUS, "fmi2GetBooleanStatus") {
            return Err(Fmi2Status::Error);
        }
        Ok(false)
    }

    /// A status inquiry this FMU cannot answer (asynchronous steps are not supported).
    pub fn status_not_available(&mut self, function: &str, kind: i32) -> Fmi2Status {
        if !self.allowed(mask::STATUS, function) {
            return Fmi2Status::Error;
        }
        let what = match kind {
            0 => "fmi2DoStepStatus",
            1 => "fmi2PendingStatus",
            2 => "fmi2LastSuccessfulTime",
            3 => "fmi2Terminated",
            _ => "an unknown status kind",
        };
        self.discard(&format!(
            "{function}: {what} is not available through this function (doStep never returns fmi2Pending; use fmi2GetRealStatus for fmi2LastSuccessfulTime and fmi2GetBooleanStatus for fmi2Terminated)"
        ))
    }

    /// A function this FMU does not support: log why, fail.
    pub fn unsupported(&mut self, function: &str, why: &str) -> Fmi2Status {
        self.fail(&format!("{function}: not supported: {why}"))
    }

    // ---- FMU state --------------------------------------------------------------------

    /// `fmi2GetFMUstate`: a copy of the instance's state.
    pub fn get_state(&mut self) -> Option<Saved<M>> {
        if !self.allowed(mask::GET_FMU_STATE, "fmi2GetFMUstate") {
            return None;
        }
        Some(Saved {
            magic: STATE_MAGIC,
            guid_hash: self.guid_hash,
            core: self.core.clone(),
        })
    }

    /// `fmi2SetFMUstate`.
    pub fn set_state(&mut self, s: &Saved<M>) -> Fmi2Status {
        if !self.allowed(mask::SET_FMU_STATE, "fmi2SetFMUstate") {
            return Fmi2Status::Error;
        }
        if s.magic != STATE_MAGIC || s.guid_hash != self.guid_hash {
            return self.fail("fmi2SetFMUstate: the FMU state was not made by this FMU");
        }
        self.core = s.core.clone();
        Fmi2Status::Ok
    }

    /// Bytes of a saved state (`fmi2SerializeFMUstate`).
    pub fn serialize(&self, s: &Saved<M>) -> Vec<u8> {
        let mut out = Vec::with_capacity(1024);
        out.extend_from_slice(SERIAL_MAGIC);
        out.put_u32(SERIAL_VERSION);
        out.put_u64(s.guid_hash);
        let c = &s.core;
        out.put_u8(c.state as u32 as u8);
        out.put_f64(c.time);
        out.put_f64(c.start_time);
        out.put_u8(c.stop_time.is_some() as u8);
        out.put_f64(c.stop_time.unwrap_or(0.0));
        out.put_u8(c.dirty as u8);
        crate::ser::put_values_and_model(&mut out, M::variables(), &c.values, &c.model);
        out
    }

    /// A saved state from bytes (`fmi2DeSerializeFMUstate`).
    pub fn deserialize(&mut self, data: &[u8]) -> Result<Saved<M>, String> {
        let mut r = Reader::new(data);
        let magic = r.bytes_fixed(8)?;
        if magic != SERIAL_MAGIC {
            return Err("not a serialized state of this FMU (bad magic)".into());
        }
        let version = r.u32()?;
        if version != SERIAL_VERSION {
            return Err(format!(
                "serialized state format {version}, this FMU reads {SERIAL_VERSION}"
            ));
        }
        let guid_hash = r.u64()?;
        if guid_hash != self.guid_hash {
            return Err("the serialized state was made by a different FMU (GUID mismatch)".into());
        }
        let state = State::from_u8(r.u8()?).ok_or("invalid FMI state in serialized state")?;
        let time = r.f64()?;
        let start_time = r.f64()?;
        let has_stop = r.u8()? != 0;
        let stop = r.f64()?;
        let dirty = r.u8()? != 0;
        let env = Env {
            resources: self.resources.as_deref(),
            log: &self.log,
        };
        let (values, model) = crate::ser::read_values_and_model(&mut r, M::variables(), &self.core.model, &env)?;
        Ok(Saved {
            magic: STATE_MAGIC,
            guid_hash,
            core: Core {
                state,
                time,
                start_time,
                stop_time: has_stop.then_some(stop),
                dirty,
                values,
                model,
            },
        })
    }
}

impl Reader<'_> {
    /// Exactly `n` raw bytes.
    pub fn bytes_fixed(&mut self, n: usize) -> Result<Vec<u8>, String> {
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(self.u8()?);
        }
        Ok(v)
    }
}
