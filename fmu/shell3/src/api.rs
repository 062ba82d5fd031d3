//! The FMI 3.0 functions of the common and co-simulation interface as generic Rust functions
//! over raw pointers. [`crate::export_fmi3!`] exports them under their C names for one model.
//!
//! Every function checks its pointers, recovers the instance, runs the work inside
//! `catch_unwind` (a panic becomes a logged `fmi3Error` and the error state, never an unwind
//! across the C boundary) and checks the state mask before doing anything.

use crate::ffi::*;
use crate::instance::{Instance, Saved};
use fmi2_shell::api::{cstr, slice, slice_mut};
use fmi2_shell::ffi::Fmi2Status;
use fmi2_shell::handle;
use fmi2_shell::log::{Logger, Sink};
use fmi2_shell::model::Model;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

/// Run `f` on the instance behind `c`; NULL or foreign pointers give `fmi3Error` (nothing can
/// be logged without an instance), panics are caught.
///
/// # Safety
/// `c` must be NULL or a pointer returned by [`instantiate_co_simulation`] for the same `M`
/// and not freed.
pub unsafe fn with_instance<M: Model>(
    c: Fmi3Instance,
    function: &str,
    f: impl FnOnce(&mut Instance<M>) -> Fmi3Status,
) -> Fmi3Status {
    unsafe {
        handle::guard(c, Fmi3Status::Error, f, |inst: &mut Instance<M>, text| {
            inst.fail(&format!(
                "{function}: internal error (caught panic: {text}); the instance must be reset"
            ))
        })
    }
}

/// `fmi3GetVersion`.
pub fn get_version() -> *const c_char {
    FMI_VERSION.as_ptr()
}

fn logger(name: &str, env: Fmi3InstanceEnvironment, log: Fmi3LogMessageCallback, on: bool) -> Logger {
    let iname = CString::new(if name.is_empty() { "?" } else { name }).unwrap_or_default();
    Logger::with_sink(
        Sink::Plain {
            callback: log,
            environment: env,
        },
        iname,
        on,
    )
}

/// `fmi3InstantiateCoSimulation`: checks the instance name, the instantiation token, that no
/// event mode and no intermediate variables are asked for (NULL on any failure, with the
/// reason logged when a logger is given), takes the resource folder.
///
/// # Safety
/// Pointers as in the FMI standard.
#[allow(clippy::too_many_arguments)] // the standard's signature
pub unsafe fn instantiate_co_simulation<M: Model>(
    name: Fmi3String,
    token: Fmi3String,
    resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    event_mode_used: Fmi3Boolean,
    _early_return_allowed: Fmi3Boolean,
    _required_intermediate: *const Fmi3ValueReference,
    n_required_intermediate: usize,
    environment: Fmi3InstanceEnvironment,
    log_message: Fmi3LogMessageCallback,
    _intermediate_update: Fmi3IntermediateUpdateCallback,
) -> Fmi3Instance {
    let r = catch_unwind(AssertUnwindSafe(|| -> Fmi3Instance {
        let name_s = unsafe { cstr(name) }.unwrap_or_default();
        let log = logger(&name_s, environment, log_message, logging_on != 0);
        const F: &str = "fmi3InstantiateCoSimulation";
        let refuse = |msg: &str| {
            log.log(Fmi2Status::Error, &format!("{F}: {msg}"));
            std::ptr::null_mut()
        };
        if name_s.is_empty() {
            return refuse("missing instance name");
        }
        let expected = crate::xml::instantiation_token::<M>();
        match unsafe { cstr(token) } {
            Some(g) if g == expected => {}
            Some(g) => {
                return refuse(&format!(
                    "wrong instantiationToken \"{g}\"; this binary is {} with \"{expected}\"",
                    M::info().model_identifier
                ));
            }
            None => return refuse("missing instantiationToken (NULL)"),
        }
        if event_mode_used != 0 {
            return refuse("eventModeUsed = true, but this FMU has no event mode (hasEventMode=\"false\")");
        }
        if n_required_intermediate != 0 {
            return refuse(&format!(
                "{n_required_intermediate} requiredIntermediateVariables, but this FMU provides no intermediate update (providesIntermediateUpdate=\"false\")"
            ));
        }
        let resources = match unsafe { cstr(resource_path) } {
            None => {
                log.log(
                    Fmi2Status::Warning,
                    &format!("{F}: no resourcePath given; files in resources/ cannot be found"),
                );
                None
            }
            Some(p) => {
                let p = PathBuf::from(p);
                if !p.is_dir() {
                    log.log(
                        Fmi2Status::Warning,
                        &format!("{F}: resourcePath \"{}\" is not a folder", p.display()),
                    );
                }
                log.log(Fmi2Status::Ok, &format!("{F}: resources at {}", p.display()));
                Some(p)
            }
        };
        Box::into_raw(Box::new(Instance::<M>::new(log, resources, &expected))) as Fmi3Instance
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// `fmi3InstantiateModelExchange` and `fmi3InstantiateScheduledExecution`: NULL, with the
/// reason logged.
///
/// # Safety
/// Pointers as in the FMI standard.
pub unsafe fn instantiate_other(
    function: &str,
    name: Fmi3String,
    environment: Fmi3InstanceEnvironment,
    log_message: Fmi3LogMessageCallback,
) -> Fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let name_s = unsafe { cstr(name) }.unwrap_or_default();
        logger(&name_s, environment, log_message, false).log(
            Fmi2Status::Error,
            &format!("{function}: this FMU implements co-simulation only (fmi3InstantiateCoSimulation)"),
        );
    }));
    std::ptr::null_mut()
}

/// `fmi3FreeInstance`.
///
/// # Safety
/// `c` from [`instantiate_co_simulation`] (or NULL); not used afterwards.
pub unsafe fn free_instance<M: Model>(c: Fmi3Instance) {
    unsafe { handle::free::<Instance<M>>(c) }
}

/// `fmi3SetDebugLogging`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi3Instance,
    on: Fmi3Boolean,
    n: usize,
    categories: *const Fmi3String,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3SetDebugLogging", |i| {
            let Some(cats) = slice(categories, n) else {
                return i.fail("fmi3SetDebugLogging: categories is NULL");
            };
            let mut names = Vec::with_capacity(n);
            for p in cats {
                match cstr(*p) {
                    Some(s) => names.push(s),
                    None => return i.fail("fmi3SetDebugLogging: a category is NULL"),
                }
            }
            i.set_debug_logging(on != 0, &names)
        })
    }
}

/// `fmi3EnterInitializationMode`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: Fmi3Instance,
    _tol_defined: Fmi3Boolean,
    _tol: f64,
    start: f64,
    stop_defined: Fmi3Boolean,
    stop: f64,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3EnterInitializationMode", |i| {
            i.enter_initialization_mode(start, (stop_defined != 0).then_some(stop))
        })
    }
}

/// `fmi3ExitInitializationMode`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn exit_initialization_mode<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    unsafe { with_instance::<M>(c, "fmi3ExitInitializationMode", |i| i.exit_initialization_mode()) }
}

/// `fmi3Terminate`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn terminate<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    unsafe { with_instance::<M>(c, "fmi3Terminate", |i| i.terminate()) }
}

/// `fmi3Reset`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn reset<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    unsafe { with_instance::<M>(c, "fmi3Reset", |i| i.reset()) }
}

/// A function this FMU does not support (the reason is logged, the instance enters the error
/// state).
///
/// # Safety
/// FMI pointers.
pub unsafe fn unsupported<M: Model>(c: Fmi3Instance, function: &str, why: &str) -> Fmi3Status {
    unsafe { with_instance::<M>(c, function, |i| i.unsupported(function, why)) }
}

/// A getter or setter of a type this FMU has no variables of.
///
/// # Safety
/// FMI pointers.
pub unsafe fn no_variables_of<M: Model>(
    c: Fmi3Instance,
    function: &str,
    type_name: &str,
    setter: bool,
    vr: *const Fmi3ValueReference,
    nvr: usize,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, function, |i| {
            let Some(vrs) = slice(vr, nvr) else {
                return i.fail(&format!("{function}: valueReferences is NULL"));
            };
            i.no_variables_of(function, type_name, setter, vrs)
        })
    }
}

/// `fmi3GetFloat64`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_float64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *mut f64,
    n: usize,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3GetFloat64", |i| {
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, n)) else {
                return i.fail("fmi3GetFloat64: valueReferences or values is NULL");
            };
            i.get_float64(vrs, out)
        })
    }
}

/// `fmi3GetInt32`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_int32<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *mut i32,
    n: usize,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3GetInt32", |i| {
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, n)) else {
                return i.fail("fmi3GetInt32: valueReferences or values is NULL");
            };
            i.get_int32(vrs, out)
        })
    }
}

/// `fmi3GetBoolean`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_boolean<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *mut Fmi3Boolean,
    n: usize,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3GetBoolean", |i| {
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, n)) else {
                return i.fail("fmi3GetBoolean: valueReferences or values is NULL");
            };
            let mut tmp = vec![false; n];
            let s = i.get_boolean(vrs, &mut tmp);
            if s == Fmi3Status::Ok {
                for (o, b) in out.iter_mut().zip(tmp) {
                    *o = if b { FMI3_TRUE } else { FMI3_FALSE };
                }
            }
            s
        })
    }
}

/// `fmi3GetString`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_string<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *mut Fmi3String,
    n: usize,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3GetString", |i| {
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, n)) else {
                return i.fail("fmi3GetString: valueReferences or values is NULL");
            };
            i.get_string(vrs, out)
        })
    }
}

/// `fmi3SetFloat64`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn set_float64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *const f64,
    n: usize,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3SetFloat64", |i| {
            let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, n)) else {
                return i.fail("fmi3SetFloat64: valueReferences or values is NULL");
            };
            i.set_float64(vrs, vals)
        })
    }
}

/// `fmi3SetInt32`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn set_int32<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *const i32,
    n: usize,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3SetInt32", |i| {
            let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, n)) else {
                return i.fail("fmi3SetInt32: valueReferences or values is NULL");
            };
            i.set_int32(vrs, vals)
        })
    }
}

/// `fmi3SetBoolean`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn set_boolean<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *const Fmi3Boolean,
    n: usize,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3SetBoolean", |i| {
            let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, n)) else {
                return i.fail("fmi3SetBoolean: valueReferences or values is NULL");
            };
            let b: Vec<bool> = vals.iter().map(|v| *v != 0).collect();
            i.set_boolean(vrs, &b)
        })
    }
}

/// `fmi3SetString`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn set_string<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    value: *const Fmi3String,
    n: usize,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3SetString", |i| {
            let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, n)) else {
                return i.fail("fmi3SetString: valueReferences or values is NULL");
            };
            let s: Vec<Option<CString>> = vals
                .iter()
                .map(|p| {
                    if p.is_null() {
                        None
                    } else {
                        Some(CStr::from_ptr(*p).to_owned())
                    }
                })
                .collect();
            i.set_string(vrs, &s)
        })
    }
}

unsafe fn saved_ref<'a, M: Model>(p: Fmi3FmuState) -> Option<&'a mut Saved<M>> {
    unsafe { handle::recover::<Saved<M>>(p) }
}

/// `fmi3GetFMUState`: reuses `*state` when it is one of ours, else allocates.
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3GetFMUState", |i| {
            if state.is_null() {
                return i.fail("fmi3GetFMUState: FMUState is NULL");
            }
            let Some(saved) = i.get_state() else {
                return Fmi3Status::Error;
            };
            handle::store(state, saved);
            Fmi3Status::Ok
        })
    }
}

/// `fmi3SetFMUState`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn set_fmu_state<M: Model>(c: Fmi3Instance, state: Fmi3FmuState) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3SetFMUState", |i| match saved_ref::<M>(state) {
            Some(s) => i.set_state(s),
            None => i.fail("fmi3SetFMUState: FMUState is NULL or not an FMU state of this FMU"),
        })
    }
}

/// `fmi3FreeFMUState`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3FreeFMUState", |i| match handle::release::<Saved<M>>(state) {
            true => Fmi3Status::Ok,
            false => i.fail("fmi3FreeFMUState: not an FMU state of this FMU"),
        })
    }
}

/// `fmi3SerializedFMUStateSize`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    size: *mut usize,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3SerializedFMUStateSize", |i| {
            if size.is_null() {
                return i.fail("fmi3SerializedFMUStateSize: size is NULL");
            }
            match saved_ref::<M>(state) {
                Some(s) => {
                    *size = i.serialize(s).len();
                    Fmi3Status::Ok
                }
                None => i.fail("fmi3SerializedFMUStateSize: FMUState is NULL or not an FMU state of this FMU"),
            }
        })
    }
}

/// `fmi3SerializeFMUState`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    buf: *mut Fmi3Byte,
    size: usize,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3SerializeFMUState", |i| {
            let Some(s) = saved_ref::<M>(state) else {
                return i.fail("fmi3SerializeFMUState: FMUState is NULL or not an FMU state of this FMU");
            };
            let bytes = i.serialize(s);
            match handle::copy_serialized(&bytes, buf, size, "fmi3SerializedFMUStateSize") {
                Ok(()) => Fmi3Status::Ok,
                Err(e) => i.fail(&format!("fmi3SerializeFMUState: {e}")),
            }
        })
    }
}

/// `fmi3DeserializeFMUState`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Fmi3Instance,
    buf: *const Fmi3Byte,
    size: usize,
    state: *mut Fmi3FmuState,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3DeserializeFMUState", |i| {
            if !i.allowed(crate::instance::mask::FMU_STATE_MEMORY, "fmi3DeserializeFMUState") {
                return Fmi3Status::Error;
            }
            let (Some(data), false) = (slice(buf, size), state.is_null()) else {
                return i.fail("fmi3DeserializeFMUState: serializedState or FMUState is NULL");
            };
            match i.deserialize(data) {
                Ok(saved) => {
                    handle::store(state, saved);
                    Fmi3Status::Ok
                }
                Err(e) => i.fail(&format!("fmi3DeserializeFMUState: {e}")),
            }
        })
    }
}

/// `fmi3DoStep`: never asks for event handling or termination, never returns early.
///
/// # Safety
/// FMI pointers.
#[allow(clippy::too_many_arguments)] // the standard's signature
pub unsafe fn do_step<M: Model>(
    c: Fmi3Instance,
    t: f64,
    h: f64,
    _no_set_fmu_state_prior: Fmi3Boolean,
    event_handling_needed: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    early_return: *mut Fmi3Boolean,
    last_successful_time: *mut f64,
) -> Fmi3Status {
    unsafe {
        with_instance::<M>(c, "fmi3DoStep", |i| {
            if event_handling_needed.is_null()
                || terminate_simulation.is_null()
                || early_return.is_null()
                || last_successful_time.is_null()
            {
                return i.fail(
                    "fmi3DoStep: eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is NULL",
                );
            }
            let (s, report) = i.do_step(t, h);
            *event_handling_needed = FMI3_FALSE;
            *terminate_simulation = FMI3_FALSE;
            *early_return = FMI3_FALSE;
            *last_successful_time = report.last_successful_time;
            s
        })
    }
}
