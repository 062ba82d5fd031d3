//! One FMI 3.0 co-simulation instance and its state machine.
//!
//! The FMU declares `hasEventMode="false"`, no clocks, no structural parameters and no
//! intermediate update, so of the 3.0 co-simulation states (FMI 3.0, section 4.2) these are
//! reachable: *Instantiated*, *Initialization Mode*, *Step Mode*, *Terminated* and the error
//! state. `fmi3ExitInitializationMode` enters Step Mode directly. Every function checks its
//! mask first (the pattern of modelica/Reference-FMUs): a call in the wrong state is logged and
//! answered with `fmi3Error`, which puts the instance into the error state; from there only the
//! getters (for diagnosis), `fmi3SetFMUState` (to a state saved before), `fmi3Reset`,
//! `fmi3SetDebugLogging` and `fmi3FreeInstance` lead on. A step the model rejects returns
//! `fmi3Discard` with the state unchanged and the instance still in Step Mode, its
//! `lastSuccessfulTime` the step's start: the importer may change inputs and step again.

use crate::ffi::Fmi3Status;
use crate::vars::{Kind3, Var3, table3};
use fmi2_shell::ffi::Fmi2Status;
use fmi2_shell::instance::{fnv64, same_time};
use fmi2_shell::log::Logger;
use fmi2_shell::model::{Env, Model, StepFailure};
use fmi2_shell::ser::{Put, Reader, put_values_and_model, read_values_and_model};
use fmi2_shell::vars::{Values, Var};
use std::ffi::CString;
use std::path::PathBuf;

/// The reachable FMI 3.0 co-simulation states (bit flags for the masks).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum State {
    /// After `fmi3InstantiateCoSimulation` or `fmi3Reset`.
    Instantiated = 1,
    /// Between `fmi3EnterInitializationMode` and `fmi3ExitInitializationMode`.
    InitializationMode = 2,
    /// Ready for `fmi3DoStep`.
    StepMode = 4,
    /// After `fmi3Terminate`.
    Terminated = 8,
    /// After any `fmi3Error`.
    Error = 16,
}

impl State {
    /// Name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Instantiated => "Instantiated",
            Self::InitializationMode => "Initialization Mode",
            Self::StepMode => "Step Mode",
            Self::Terminated => "Terminated",
            Self::Error => "error",
        }
    }

    fn from_u8(v: u8) -> Option<Self> {
        [
            Self::Instantiated,
            Self::InitializationMode,
            Self::StepMode,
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
    pub const ANY: u32 = m(&[Instantiated, InitializationMode, StepMode, Terminated, Error]);
    /// `fmi3EnterInitializationMode`.
    pub const ENTER_INITIALIZATION_MODE: u32 = m(&[Instantiated]);
    /// `fmi3ExitInitializationMode`.
    pub const EXIT_INITIALIZATION_MODE: u32 = m(&[InitializationMode]);
    /// `fmi3Terminate`.
    pub const TERMINATE: u32 = m(&[StepMode]);
    /// `fmi3Reset`.
    pub const RESET: u32 = ANY;
    /// `fmi3GetFloat64` and the other getters.
    pub const GET: u32 = m(&[InitializationMode, StepMode, Terminated, Error]);
    /// `fmi3SetFloat64` and the other setters (which variables: [`fmi2_shell::Var::settable`]).
    pub const SET: u32 = m(&[Instantiated, InitializationMode, StepMode]);
    /// `fmi3GetFMUState` (not in the error state: the state would be corrupt).
    pub const GET_FMU_STATE: u32 = m(&[Instantiated, InitializationMode, StepMode, Terminated]);
    /// `fmi3SetFMUState` (also the way out of the error state).
    pub const SET_FMU_STATE: u32 = ANY;
    /// `fmi3FreeFMUState`, (de)serialization.
    pub const FMU_STATE_MEMORY: u32 = ANY;
    /// `fmi3DoStep`.
    pub const DO_STEP: u32 = m(&[StepMode]);
    /// `fmi3SetDebugLogging`.
    pub const SET_DEBUG_LOGGING: u32 = ANY;
}

/// Magic number at the start of every instance (detects foreign pointers).
pub const INSTANCE_MAGIC: u64 = 0x4649_4d33_5348_454c; // "FIM3SHEL"
/// Magic number at the start of every saved FMU state.
pub const STATE_MAGIC: u64 = 0x4649_4d33_5354_4154; // "FIM3STAT"
const SERIAL_MAGIC: &[u8; 8] = b"FMI3SHST";
const SERIAL_VERSION: u32 = 1;

/// The status of the 2.0 logger a 3.0 status is logged as (the same numbers, 0..4).
pub fn log_status(s: Fmi3Status) -> Fmi2Status {
    match s {
        Fmi3Status::Ok => Fmi2Status::Ok,
        Fmi3Status::Warning => Fmi2Status::Warning,
        Fmi3Status::Discard => Fmi2Status::Discard,
        Fmi3Status::Error => Fmi2Status::Error,
        Fmi3Status::Fatal => Fmi2Status::Fatal,
    }
}

/// An FMU state saved by `fmi3GetFMUState` (or made by `fmi3DeserializeFMUState`).
#[repr(C)]
#[derive(Debug, Clone)]
pub struct Saved<M: Model> {
    /// [`STATE_MAGIC`].
    pub magic: u64,
    /// Hash of the instantiation token of the FMU that made it.
    pub token_hash: u64,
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

impl<M: Model> Core<M> {
    fn fresh() -> Self {
        Self {
            state: State::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            dirty: true,
            values: Values::start(M::variables()),
            model: M::new(),
        }
    }
}

impl<M: Model> fmi2_shell::handle::Handle for Instance<M> {
    const MAGIC: u64 = INSTANCE_MAGIC;
    fn magic_mut(&mut self) -> &mut u64 {
        &mut self.magic
    }
}

impl<M: Model> fmi2_shell::handle::Handle for Saved<M> {
    const MAGIC: u64 = STATE_MAGIC;
    fn magic_mut(&mut self) -> &mut u64 {
        &mut self.magic
    }
}

/// What `fmi3DoStep` reports besides its status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// The end of the last successful step (the start of a discarded one).
    pub last_successful_time: f64,
}

/// One instance.
#[repr(C)]
pub struct Instance<M: Model> {
    /// [`INSTANCE_MAGIC`].
    pub magic: u64,
    /// Hash of this FMU's instantiation token.
    pub token_hash: u64,
    pub(crate) log: Logger,
    pub(crate) resources: Option<PathBuf>,
    pub(crate) vars3: Vec<Var3>,
    pub(crate) core: Core<M>,
}

impl<M: Model> Instance<M> {
    /// A new instance (after the checks of `fmi3InstantiateCoSimulation`).
    pub fn new(log: Logger, resources: Option<PathBuf>, token: &str) -> Self {
        Self {
            magic: INSTANCE_MAGIC,
            token_hash: fnv64(token.as_bytes()),
            log,
            resources,
            vars3: table3(M::variables()),
            core: Core::fresh(),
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

    /// The variable values (in the model's table).
    pub fn values(&self) -> &Values {
        &self.core.values
    }

    /// The FMI 3.0 variables, by value reference.
    pub fn vars3(&self) -> &[Var3] {
        &self.vars3
    }

    /// Log `message` as an error, enter the error state, return `fmi3Error`.
    pub fn fail(&mut self, message: &str) -> Fmi3Status {
        self.log.log(Fmi2Status::Error, message);
        self.core.state = State::Error;
        Fmi3Status::Error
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

    /// A function this FMU does not support: log why, fail.
    pub fn unsupported(&mut self, function: &str, why: &str) -> Fmi3Status {
        self.fail(&format!("{function}: not supported: {why}"))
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

    /// `fmi3EnterInitializationMode` (the experiment's start and stop time come with it).
    pub fn enter_initialization_mode(&mut self, start: f64, stop: Option<f64>) -> Fmi3Status {
        const F: &str = "fmi3EnterInitializationMode";
        if !self.allowed(mask::ENTER_INITIALIZATION_MODE, F) {
            return Fmi3Status::Error;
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
        self.core.state = State::InitializationMode;
        self.core.dirty = true;
        Fmi3Status::Ok
    }

    fn initialize_if_dirty(&mut self, function: &str) -> Fmi3Status {
        if self.core.state != State::InitializationMode || !self.core.dirty {
            return Fmi3Status::Ok;
        }
        let (core, env) = self.split();
        match core.model.initialize(&mut core.values, &env) {
            Ok(()) => {
                self.core.dirty = false;
                Fmi3Status::Ok
            }
            Err(e) => self.fail(&format!("{function}: initialization failed: {e}")),
        }
    }

    /// `fmi3ExitInitializationMode`: into Step Mode.
    pub fn exit_initialization_mode(&mut self) -> Fmi3Status {
        const F: &str = "fmi3ExitInitializationMode";
        if !self.allowed(mask::EXIT_INITIALIZATION_MODE, F) {
            return Fmi3Status::Error;
        }
        let s = self.initialize_if_dirty(F);
        if s != Fmi3Status::Ok {
            return s;
        }
        self.core.state = State::StepMode;
        self.log
            .log(Fmi2Status::Ok, &format!("{F}: initialized at t = {}", self.core.time));
        Fmi3Status::Ok
    }

    /// `fmi3Terminate`.
    pub fn terminate(&mut self) -> Fmi3Status {
        if !self.allowed(mask::TERMINATE, "fmi3Terminate") {
            return Fmi3Status::Error;
        }
        self.core.state = State::Terminated;
        Fmi3Status::Ok
    }

    /// `fmi3Reset`: back to the state after instantiation (logging settings are kept).
    pub fn reset(&mut self) -> Fmi3Status {
        if !self.allowed(mask::RESET, "fmi3Reset") {
            return Fmi3Status::Error;
        }
        self.core = Core::fresh();
        Fmi3Status::Ok
    }

    /// `fmi3SetDebugLogging`.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Fmi3Status {
        if !self.allowed(mask::SET_DEBUG_LOGGING, "fmi3SetDebugLogging") {
            return Fmi3Status::Error;
        }
        match self.log.set(on, categories) {
            Ok(()) => Fmi3Status::Ok,
            Err(c) => {
                let known: Vec<&str> = fmi2_shell::log::CATEGORIES.iter().map(|c| c.0).collect();
                self.fail(&format!(
                    "fmi3SetDebugLogging: unknown log category \"{c}\" (declared: {})",
                    known.join(", ")
                ))
            }
        }
    }

    // ---- variables ----------------------------------------------------------------------

    /// The variables behind `vrs`, all of type `kind` (`time` counts as a Float64), and their
    /// total number of elements, which must be `n_values`.
    fn lookup(&self, vrs: &[u32], kind: Kind3, n_values: usize) -> Result<Vec<Var3>, String> {
        let mut out = Vec::with_capacity(vrs.len());
        let mut total = 0usize;
        for &vr in vrs {
            let v = self.vars3.get(vr as usize).ok_or_else(|| {
                format!(
                    "unknown value reference {vr} (this FMU has 0..{})",
                    self.vars3.len() - 1
                )
            })?;
            let same = v.kind == kind || (kind == Kind3::Float64 && v.kind == Kind3::Time);
            if !same {
                return Err(format!(
                    "value reference {vr} ({}) is a {}, not a {}",
                    v.name,
                    v.kind.xml(),
                    kind.xml()
                ));
            }
            total += v.len;
            out.push(v.clone());
        }
        if total != n_values {
            return Err(format!(
                "nValues = {n_values}, but the {} value references have {total} elements",
                vrs.len()
            ));
        }
        Ok(out)
    }

    fn get_check(
        &mut self,
        function: &str,
        vrs: &[u32],
        kind: Kind3,
        n_values: usize,
    ) -> Result<Vec<Var3>, Fmi3Status> {
        if !self.allowed(mask::GET, function) {
            return Err(Fmi3Status::Error);
        }
        let vars = match self.lookup(vrs, kind, n_values) {
            Ok(v) => v,
            Err(e) => return Err(self.fail(&format!("{function}: {e}"))),
        };
        match self.initialize_if_dirty(function) {
            Fmi3Status::Ok => Ok(vars),
            s => Err(s),
        }
    }

    /// Check a setter's arguments (state, value references, which variables may be set now,
    /// each element's value with `check(table entry, element index)`), then apply `write(slot,
    /// element index)` to each element — all or nothing.
    fn set_values(
        &mut self,
        function: &str,
        vrs: &[u32],
        kind: Kind3,
        n_values: usize,
        check: impl Fn(&Var, usize) -> Result<(), String>,
        mut write: impl FnMut(&mut Values, usize, usize),
    ) -> Fmi3Status {
        if !self.allowed(mask::SET, function) {
            return Fmi3Status::Error;
        }
        let st = self.core.state;
        let before_step = matches!(st, State::Instantiated | State::InitializationMode);
        let r = self.lookup(vrs, kind, n_values).and_then(|vars| {
            let table = M::variables();
            let mut k = 0;
            for v in &vars {
                if v.kind == Kind3::Time {
                    return Err("time is the independent variable and cannot be set".to_string());
                }
                for e in v.elements(table) {
                    e.settable(before_step, st.name())?;
                    check(e, k)?;
                    k += 1;
                }
            }
            Ok(vars)
        });
        let vars = match r {
            Ok(v) => v,
            Err(e) => return self.fail(&format!("{function}: {e}")),
        };
        let mut k = 0;
        for v in &vars {
            for slot in v.first..v.first + v.len {
                write(&mut self.core.values, slot, k);
                k += 1;
            }
        }
        if !vars.is_empty() {
            self.core.dirty = true;
        }
        Fmi3Status::Ok
    }

    /// `fmi3GetFloat64` (arrays element by element; `time` is the current time).
    pub fn get_float64(&mut self, vrs: &[u32], out: &mut [f64]) -> Fmi3Status {
        let vars = match self.get_check("fmi3GetFloat64", vrs, Kind3::Float64, out.len()) {
            Ok(v) => v,
            Err(s) => return s,
        };
        let mut k = 0;
        for v in &vars {
            if v.kind == Kind3::Time {
                out[k] = self.core.time;
                k += 1;
                continue;
            }
            out[k..k + v.len].copy_from_slice(&self.core.values.real[v.first..v.first + v.len]);
            k += v.len;
        }
        Fmi3Status::Ok
    }

    /// `fmi3GetInt32`.
    pub fn get_int32(&mut self, vrs: &[u32], out: &mut [i32]) -> Fmi3Status {
        match self.get_check("fmi3GetInt32", vrs, Kind3::Int32, out.len()) {
            Ok(vars) => {
                for (o, v) in out.iter_mut().zip(&vars) {
                    *o = self.core.values.int[v.first];
                }
                Fmi3Status::Ok
            }
            Err(s) => s,
        }
    }

    /// `fmi3GetBoolean`.
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Fmi3Status {
        match self.get_check("fmi3GetBoolean", vrs, Kind3::Boolean, out.len()) {
            Ok(vars) => {
                for (o, v) in out.iter_mut().zip(&vars) {
                    *o = self.core.values.boolean[v.first];
                }
                Fmi3Status::Ok
            }
            Err(s) => s,
        }
    }

    /// `fmi3GetString`: pointers into the instance's strings (valid until the variable is set
    /// again, or the instance is reset or freed).
    pub fn get_string(&mut self, vrs: &[u32], out: &mut [*const std::ffi::c_char]) -> Fmi3Status {
        match self.get_check("fmi3GetString", vrs, Kind3::String, out.len()) {
            Ok(vars) => {
                for (o, v) in out.iter_mut().zip(&vars) {
                    *o = self.core.values.string[v.first].as_ptr();
                }
                Fmi3Status::Ok
            }
            Err(s) => s,
        }
    }

    /// `fmi3SetFloat64`.
    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> Fmi3Status {
        self.set_values(
            "fmi3SetFloat64",
            vrs,
            Kind3::Float64,
            values.len(),
            |v, k| v.check_value(values[k]),
            |vals, slot, k| vals.real[slot] = values[k],
        )
    }

    /// `fmi3SetInt32`.
    pub fn set_int32(&mut self, vrs: &[u32], values: &[i32]) -> Fmi3Status {
        self.set_values(
            "fmi3SetInt32",
            vrs,
            Kind3::Int32,
            values.len(),
            |v, k| v.check_value(values[k] as f64),
            |vals, slot, k| vals.int[slot] = values[k],
        )
    }

    /// `fmi3SetBoolean`.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Fmi3Status {
        self.set_values(
            "fmi3SetBoolean",
            vrs,
            Kind3::Boolean,
            values.len(),
            |_, _| Ok(()),
            |vals, slot, k| vals.boolean[slot] = values[k],
        )
    }

    /// `fmi3SetString` (`None`: a NULL pointer, rejected).
    pub fn set_string(&mut self, vrs: &[u32], values: &[Option<CString>]) -> Fmi3Status {
        self.set_values(
            "fmi3SetString",
            vrs,
            Kind3::String,
            values.len(),
            |v, k| {
                if values[k].is_some() {
                    Ok(())
                } else {
                    Err(format!("value for {} is a NULL pointer", v.name))
                }
            },
            |vals, slot, k| vals.string[slot] = values[k].clone().unwrap_or_default(),
        )
    }

    /// A getter or setter of a type this FMU has no variables of (`Float32`, `Int8`, …,
    /// `Binary`, `Clock`): legal in the getters' or setters' states with no value references,
    /// an error naming the variable's real type otherwise.
    pub fn no_variables_of(&mut self, function: &str, type_name: &str, setter: bool, vrs: &[u32]) -> Fmi3Status {
        if !self.allowed(if setter { mask::SET } else { mask::GET }, function) {
            return Fmi3Status::Error;
        }
        let Some(&vr) = vrs.first() else {
            return Fmi3Status::Ok;
        };
        let msg = match self.vars3.get(vr as usize) {
            Some(v) => format!(
                "{function}: value reference {vr} ({}) is a {}, not a {type_name} (this FMU has no {type_name} variables)",
                v.name,
                v.kind.xml()
            ),
            None => format!(
                "{function}: unknown value reference {vr} (this FMU has 0..{}, and no {type_name} variables)",
                self.vars3.len() - 1
            ),
        };
        self.fail(&msg)
    }

    // ---- stepping -------------------------------------------------------------------------

    /// `fmi3DoStep`.
    pub fn do_step(&mut self, t: f64, h: f64) -> (Fmi3Status, StepReport) {
        const F: &str = "fmi3DoStep";
        let report = |time| StepReport {
            last_successful_time: time,
        };
        if !self.allowed(mask::DO_STEP, F) {
            return (Fmi3Status::Error, report(self.core.time));
        }
        if !t.is_finite() || !same_time(t, self.core.time) {
            let msg = format!(
                "{F}: currentCommunicationPoint = {t:.17} but the FMU is at t = {:.17} (tolerance {} relative to 1 + |t|)",
                self.core.time,
                fmi2_shell::instance::TIME_TOLERANCE
            );
            return (self.fail(&msg), report(self.core.time));
        }
        if !(h.is_finite() && h > 0.0) {
            let s = self.fail(&format!(
                "{F}: communicationStepSize = {h} must be a positive finite number"
            ));
            return (s, report(self.core.time));
        }
        if let Some(stop) = self
            .core
            .stop_time
            .filter(|stop| t + h > *stop && !same_time(t + h, *stop))
        {
            let s = self.fail(&format!(
                "{F}: step from t = {t} by {h} passes the stop time {stop} set in fmi3EnterInitializationMode"
            ));
            return (s, report(self.core.time));
        }
        let (core, env) = self.split();
        match core.model.step(&mut core.values, t, h, &env) {
            Ok(()) => {
                self.core.time = t + h;
                (Fmi3Status::Ok, report(self.core.time))
            }
            Err(StepFailure::Discard(e)) => {
                self.log.log(
                    Fmi2Status::Discard,
                    &format!("{F}: step from t = {t} by {h} s rejected, state unchanged (lastSuccessfulTime {t}): {e}"),
                );
                (Fmi3Status::Discard, report(self.core.time))
            }
            Err(StepFailure::Error(e)) => (
                self.fail(&format!("{F}: step from t = {t} by {h} s failed: {e}")),
                report(self.core.time),
            ),
        }
    }

    // ---- FMU state --------------------------------------------------------------------

    /// `fmi3GetFMUState`: a copy of the instance's state.
    pub fn get_state(&mut self) -> Option<Saved<M>> {
        if !self.allowed(mask::GET_FMU_STATE, "fmi3GetFMUState") {
            return None;
        }
        Some(Saved {
            magic: STATE_MAGIC,
            token_hash: self.token_hash,
            core: self.core.clone(),
        })
    }

    /// `fmi3SetFMUState`.
    pub fn set_state(&mut self, s: &Saved<M>) -> Fmi3Status {
        if !self.allowed(mask::SET_FMU_STATE, "fmi3SetFMUState") {
            return Fmi3Status::Error;
        }
        if s.magic != STATE_MAGIC || s.token_hash != self.token_hash {
            return self.fail("fmi3SetFMUState: the FMU state was not made by this FMU");
        }
        self.core = s.core.clone();
        Fmi3Status::Ok
    }

    /// Bytes of a saved state (`fmi3SerializeFMUState`).
    pub fn serialize(&self, s: &Saved<M>) -> Vec<u8> {
        let mut out = Vec::with_capacity(1024);
        out.extend_from_slice(SERIAL_MAGIC);
        out.put_u32(SERIAL_VERSION);
        out.put_u64(s.token_hash);
        let c = &s.core;
        out.put_u8(c.state as u32 as u8);
        out.put_f64(c.time);
        out.put_f64(c.start_time);
        out.put_u8(c.stop_time.is_some() as u8);
        out.put_f64(c.stop_time.unwrap_or(0.0));
        out.put_u8(c.dirty as u8);
        put_values_and_model(&mut out, M::variables(), &c.values, &c.model);
        out
    }

    /// A saved state from bytes (`fmi3DeserializeFMUState`).
    pub fn deserialize(&mut self, data: &[u8]) -> Result<Saved<M>, String> {
        let mut r = Reader::new(data);
        if r.bytes_fixed(8)? != SERIAL_MAGIC {
            return Err("not a serialized FMI 3.0 state of this FMU (bad magic)".into());
        }
        let version = r.u32()?;
        if version != SERIAL_VERSION {
            return Err(format!(
                "serialized state format {version}, this FMU reads {SERIAL_VERSION}"
            ));
        }
        let token_hash = r.u64()?;
        if token_hash != self.token_hash {
            return Err("the serialized state was made by a different FMU (instantiation token mismatch)".into());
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
        let (values, model) = read_values_and_model(&mut r, M::variables(), &self.core.model, &env)?;
        Ok(Saved {
            magic: STATE_MAGIC,
            token_hash,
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
