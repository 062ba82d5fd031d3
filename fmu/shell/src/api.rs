//! The 34 FMI 2.0 functions (common + co-simulation) as generic Rust functions over raw
//! pointers. [`crate::export_fmi2!`] exports them under their C names for one model.
//!
//! Every function checks its pointers, recovers the instance, runs the work inside
//! `catch_unwind` (a panic becomes a logged `fmi2Error` and the error state, never an unwind
//! across the C boundary) and checks the state mask before doing anything.

use crate::ffi::*;
use crate::handle;
use crate::instance::{Instance, Saved};
use crate::log::Logger;
use crate::model::Model;
use crate::uri::resource_path;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

pub use crate::handle::panic_text;

/// Run `f` on the instance behind `c`; NULL or foreign pointers give `fmi2Error` (nothing can
/// be logged without an instance), panics are caught.
///
/// # Safety
/// `c` must be NULL or a pointer returned by [`instantiate`] for the same `M` and not freed.
pub unsafe fn with_instance<M: Model>(
    c: Fmi2Component,
    function: &str,
    f: impl FnOnce(&mut Instance<M>) -> Fmi2Status,
) -> Fmi2Status {
    unsafe {
        handle::guard(c, Fmi2Status::Error, f, |inst: &mut Instance<M>, text| {
            inst.fail(&format!(
                "{function}: internal error (caught panic: {text}); the instance must be reset"
            ))
        })
    }
}

/// `n` elements at `p` (any `p` when `n` is 0); `None` for NULL.
///
/// # Safety
/// A non-NULL `p` points to `n` elements.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the master passes arrays of `n` elements (FMI calling convention).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// [`slice()`], mutable.
///
/// # Safety
/// A non-NULL `p` points to `n` elements.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: as in `slice`.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// A C string as text (lossy UTF-8); `None` for NULL.
///
/// # Safety
/// A non-NULL `p` is NUL-terminated.
pub unsafe fn cstr(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: the master passes NUL-terminated strings.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

/// `fmi2GetTypesPlatform`.
pub fn get_types_platform() -> *const c_char {
    TYPES_PLATFORM.as_ptr()
}

/// `fmi2GetVersion`.
pub fn get_version() -> *const c_char {
    FMI_VERSION.as_ptr()
}

/// `fmi2Instantiate`: checks the callbacks, the instance name, the interface type and the GUID
/// (NULL on any failure, with the reason logged), resolves the resource URI.
///
/// # Safety
/// Pointers as in the FMI standard.
pub unsafe fn instantiate<M: Model>(
    name: Fmi2String,
    fmu_type: Fmi2Type,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| -> Fmi2Component {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL pointer to the master's callback struct.
        let callbacks = unsafe { *functions };
        if callbacks.logger.is_none() {
            return std::ptr::null_mut();
        }
        let name_s = unsafe { cstr(name) }.unwrap_or_default();
        let iname = CString::new(if name_s.is_empty() {
            "?".to_string()
        } else {
            name_s.clone()
        })
        .unwrap_or_default();
        let log = Logger::new(callbacks, iname, logging_on != 0);
        const F: &str = "fmi2Instantiate";
        if name_s.is_empty() {
            log.log(Fmi2Status::Error, &format!("{F}: missing instance name"));
            return std::ptr::null_mut();
        }
        if fmu_type != FMI2_CO_SIMULATION {
            let t = if fmu_type == FMI2_MODEL_EXCHANGE {
                "fmi2ModelExchange".to_string()
            } else {
                format!("{fmu_type}")
            };
            log.log(
                Fmi2Status::Error,
                &format!("{F}: fmuType {t} requested, but this FMU implements co-simulation only (fmi2CoSimulation)"),
            );
            return std::ptr::null_mut();
        }
        let expected = crate::xml::guid::<M>();
        let given = unsafe { cstr(guid) };
        match given {
            Some(g) if g == expected => {}
            Some(g) => {
                log.log(
                    Fmi2Status::Error,
                    &format!(
                        "{F}: wrong GUID \"{g}\"; this binary is {} with GUID \"{expected}\"",
                        M::info().model_identifier
                    ),
                );
                return std::ptr::null_mut();
            }
            None => {
                log.log(Fmi2Status::Error, &format!("{F}: missing GUID (NULL)"));
                return std::ptr::null_mut();
            }
        }
        let resources = match unsafe { cstr(resource_location) } {
            None => {
                log.log(
                    Fmi2Status::Warning,
                    &format!("{F}: no fmuResourceLocation given; files in resources/ cannot be found"),
                );
                None
            }
            Some(uri) => match resource_path(&uri) {
                Ok(p) => {
                    if !p.is_dir() {
                        log.log(
                            Fmi2Status::Warning,
                            &format!("{F}: fmuResourceLocation \"{uri}\" is not a folder ({})", p.display()),
                        );
                    }
                    log.log(Fmi2Status::Ok, &format!("{F}: resources at {}", p.display()));
                    Some(p)
                }
                Err(e) => {
                    log.log(
                        Fmi2Status::Warning,
                        &format!("{F}: fmuResourceLocation \"{uri}\": {e}; files in resources/ cannot be found"),
                    );
                    None
                }
            },
        };
        let inst = Box::new(Instance::<M>::new(log, resources, &expected));
        Box::into_raw(inst) as Fmi2Component
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` from [`instantiate`] (or NULL); not used afterwards.
pub unsafe fn free_instance<M: Model>(c: Fmi2Component) {
    unsafe { handle::free::<Instance<M>>(c) }
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi2Component,
    on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetDebugLogging", |i| {
            let Some(cats) = slice(categories, n) else {
                return i.fail("fmi2SetDebugLogging: categories is NULL");
            };
            let mut names = Vec::with_capacity(n);
            for p in cats {
                match cstr(*p) {
                    Some(s) => names.push(s),
                    None => return i.fail("fmi2SetDebugLogging: a category is NULL"),
                }
            }
            i.set_debug_logging(on != 0, &names)
        })
    }
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn setup_experiment<M: Model>(
    c: Fmi2Component,
    _tol_defined: Fmi2Boolean,
    _tol: f64,
    start: f64,
    stop_defined: Fmi2Boolean,
    stop: f64,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetupExperiment", |i| {
            i.setup_experiment(start, (stop_defined != 0).then_some(stop))
        })
    }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn enter_initialization_mode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2EnterInitializationMode", |i| i.enter_initialization_mode()) }
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn exit_initialization_mode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2ExitInitializationMode", |i| i.exit_initialization_mode()) }
}

/// `fmi2Terminate`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn terminate<M: Model>(c: Fmi2Component) -> Fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2Terminate", |i| i.terminate()) }
}

/// `fmi2Reset`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn reset<M: Model>(c: Fmi2Component) -> Fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2Reset", |i| i.reset()) }
}

macro_rules! getter {
    ($fn:ident, $method:ident, $name:literal, $cty:ty, $rty:ty, $conv:expr) => {
        /// The FMI getter of this name.
        ///
        /// # Safety
        /// FMI pointers.
        pub unsafe fn $fn<M: Model>(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            n: usize,
            value: *mut $cty,
        ) -> Fmi2Status {
            unsafe {
                with_instance::<M>(c, $name, |i| {
                    let (Some(vrs), Some(out)) = (slice(vr, n), slice_mut(value, n)) else {
                        return i.fail(concat!($name, ": vr or value is NULL"));
                    };
                    let mut tmp: Vec<$rty> = vec![Default::default(); n];
                    let s = i.$method(vrs, &mut tmp);
                    if s == Fmi2Status::Ok {
                        for (o, t) in out.iter_mut().zip(tmp) {
                            *o = $conv(t);
                        }
                    }
                    s
                })
            }
        }
    };
}

/// `fmi2GetReal` (no temporary copy: this is on every step's path).
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_real<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut f64,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetReal", |i| {
            let (Some(vrs), Some(out)) = (slice(vr, n), slice_mut(value, n)) else {
                return i.fail("fmi2GetReal: vr or value is NULL");
            };
            i.get_real(vrs, out)
        })
    }
}

getter!(get_integer, get_integer, "fmi2GetInteger", Fmi2Integer, i32, |t: i32| t);
getter!(
    get_boolean,
    get_boolean,
    "fmi2GetBoolean",
    Fmi2Boolean,
    bool,
    |t: bool| if t { FMI2_TRUE } else { FMI2_FALSE }
);

/// `fmi2GetString`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_string<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut Fmi2String,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetString", |i| {
            let (Some(vrs), Some(out)) = (slice(vr, n), slice_mut(value, n)) else {
                return i.fail("fmi2GetString: vr or value is NULL");
            };
            i.get_string(vrs, out)
        })
    }
}

/// `fmi2SetReal`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn set_real<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const f64,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetReal", |i| {
            let (Some(vrs), Some(vals)) = (slice(vr, n), slice(value, n)) else {
                return i.fail("fmi2SetReal: vr or value is NULL");
            };
            i.set_real(vrs, vals)
        })
    }
}

/// `fmi2SetInteger`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn set_integer<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const Fmi2Integer,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetInteger", |i| {
            let (Some(vrs), Some(vals)) = (slice(vr, n), slice(value, n)) else {
                return i.fail("fmi2SetInteger: vr or value is NULL");
            };
            i.set_integer(vrs, vals)
        })
    }
}

/// `fmi2SetBoolean`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn set_boolean<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetBoolean", |i| {
            let (Some(vrs), Some(vals)) = (slice(vr, n), slice(value, n)) else {
                return i.fail("fmi2SetBoolean: vr or value is NULL");
            };
            let b: Vec<bool> = vals.iter().map(|v| *v != 0).collect();
            i.set_boolean(vrs, &b)
        })
    }
}

/// `fmi2SetString`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn set_string<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const Fmi2String,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetString", |i| {
            let (Some(vrs), Some(vals)) = (slice(vr, n), slice(value, n)) else {
                return i.fail("fmi2SetString: vr or value is NULL");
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

unsafe fn saved_ref<'a, M: Model>(p: Fmi2FmuState) -> Option<&'a mut Saved<M>> {
    unsafe { handle::recover::<Saved<M>>(p) }
}

/// `fmi2GetFMUstate`: reuses `*state` when it is one of ours, else allocates.
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetFMUstate", |i| {
            if state.is_null() {
                return i.fail("fmi2GetFMUstate: FMUstate is NULL");
            }
            let Some(saved) = i.get_state() else {
                return Fmi2Status::Error;
            };
            handle::store(state, saved);
            Fmi2Status::Ok
        })
    }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn set_fmu_state<M: Model>(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetFMUstate", |i| match saved_ref::<M>(state) {
            Some(s) => i.set_state(s),
            None => i.fail("fmi2SetFMUstate: FMUstate is NULL or not an FMU state of this FMU"),
        })
    }
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2FreeFMUstate", |i| match handle::release::<Saved<M>>(state) {
            true => Fmi2Status::Ok,
            false => i.fail("fmi2FreeFMUstate: not an FMU state of this FMU"),
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SerializedFMUstateSize", |i| {
            if size.is_null() {
                return i.fail("fmi2SerializedFMUstateSize: size is NULL");
            }
            match saved_ref::<M>(state) {
                Some(s) => {
                    *size = i.serialize(s).len();
                    Fmi2Status::Ok
                }
                None => i.fail("fmi2SerializedFMUstateSize: FMUstate is NULL or not an FMU state of this FMU"),
            }
        })
    }
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    buf: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SerializeFMUstate", |i| {
            let Some(s) = saved_ref::<M>(state) else {
                return i.fail("fmi2SerializeFMUstate: FMUstate is NULL or not an FMU state of this FMU");
            };
            let bytes = i.serialize(s);
            match handle::copy_serialized(&bytes, buf as *mut u8, size, "fmi2SerializedFMUstateSize") {
                Ok(()) => Fmi2Status::Ok,
                Err(e) => i.fail(&format!("fmi2SerializeFMUstate: {e}")),
            }
        })
    }
}

/// `fmi2DeSerializeFMUstate`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Fmi2Component,
    buf: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2DeSerializeFMUstate", |i| {
            if !i.allowed(crate::instance::mask::FMU_STATE_MEMORY, "fmi2DeSerializeFMUstate") {
                return Fmi2Status::Error;
            }
            let (Some(data), false) = (slice(buf as *const u8, size), state.is_null()) else {
                return i.fail("fmi2DeSerializeFMUstate: serializedState or FMUstate is NULL");
            };
            match i.deserialize(data) {
                Ok(saved) => {
                    handle::store(state, saved);
                    Fmi2Status::Ok
                }
                Err(e) => i.fail(&format!("fmi2DeSerializeFMUstate: {e}")),
            }
        })
    }
}

/// `fmi2GetDirectionalDerivative` (not provided).
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_directional_derivative<M: Model>(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetDirectionalDerivative", |i| {
            i.unsupported(
                "fmi2GetDirectionalDerivative",
                "providesDirectionalDerivative=\"false\"",
            )
        })
    }
}

/// `fmi2SetRealInputDerivatives` (inputs are held constant over a step).
///
/// # Safety
/// FMI pointers.
pub unsafe fn set_real_input_derivatives<M: Model>(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetRealInputDerivatives", |i| {
            i.unsupported(
                "fmi2SetRealInputDerivatives",
                "canInterpolateInputs=\"false\": inputs are held constant over each communication step",
            )
        })
    }
}

/// `fmi2GetRealOutputDerivatives` (not provided).
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_real_output_derivatives<M: Model>(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetRealOutputDerivatives", |i| {
            i.unsupported("fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder=\"0\"")
        })
    }
}

/// `fmi2DoStep`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn do_step<M: Model>(c: Fmi2Component, t: f64, h: f64, _no_prior: Fmi2Boolean) -> Fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2DoStep", |i| i.do_step(t, h)) }
}

/// `fmi2CancelStep` (steps are synchronous).
///
/// # Safety
/// FMI pointers.
pub unsafe fn cancel_step<M: Model>(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2CancelStep", |i| {
            i.unsupported(
                "fmi2CancelStep",
                "canRunAsynchronuously=\"false\": fmi2DoStep never returns fmi2Pending",
            )
        })
    }
}

/// `fmi2GetStatus`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_status<M: Model>(c: Fmi2Component, kind: Fmi2StatusKind, _value: *mut Fmi2Status) -> Fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2GetStatus", |i| i.status_not_available("fmi2GetStatus", kind)) }
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime`.
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_real_status<M: Model>(c: Fmi2Component, kind: Fmi2StatusKind, value: *mut f64) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetRealStatus", |i| {
            if kind != FMI2_LAST_SUCCESSFUL_TIME {
                return i.status_not_available("fmi2GetRealStatus", kind);
            }
            if value.is_null() {
                return i.fail("fmi2GetRealStatus: value is NULL");
            }
            match i.last_successful_time() {
                Ok(t) => {
                    *value = t;
                    Fmi2Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi2GetIntegerStatus` (no integer status kinds exist).
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_integer_status<M: Model>(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    _value: *mut Fmi2Integer,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetIntegerStatus", |i| {
            i.status_not_available("fmi2GetIntegerStatus", kind)
        })
    }
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` (always false).
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_boolean_status<M: Model>(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetBooleanStatus", |i| {
            if kind != FMI2_TERMINATED {
                return i.status_not_available("fmi2GetBooleanStatus", kind);
            }
            if value.is_null() {
                return i.fail("fmi2GetBooleanStatus: value is NULL");
            }
            match i.terminated_status() {
                Ok(b) => {
                    *value = if b { FMI2_TRUE } else { FMI2_FALSE };
                    Fmi2Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi2GetStringStatus` (only `fmi2PendingStatus`, never available).
///
/// # Safety
/// FMI pointers.
pub unsafe fn get_string_status<M: Model>(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    _value: *mut Fmi2String,
) -> Fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetStringStatus", |i| {
            i.status_not_available("fmi2GetStringStatus", kind)
        })
    }
}

/// Export the 34 FMI 2.0 common and co-simulation functions of `$model` from the cdylib that
/// invokes this macro (exactly one model per binary).
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        const _: () = {
            use $crate::api;
            use $crate::ffi::*;
            type M = $model;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> Fmi2String {
                api::get_types_platform()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> Fmi2String {
                api::get_version()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: Fmi2Component,
                on: Fmi2Boolean,
                n: usize,
                cats: *const Fmi2String,
            ) -> Fmi2Status {
                unsafe { api::set_debug_logging::<M>(c, on, n, cats) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: Fmi2String,
                fmu_type: Fmi2Type,
                guid: Fmi2String,
                resources: Fmi2String,
                functions: *const Fmi2CallbackFunctions,
                visible: Fmi2Boolean,
                logging_on: Fmi2Boolean,
            ) -> Fmi2Component {
                unsafe { api::instantiate::<M>(name, fmu_type, guid, resources, functions, visible, logging_on) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
                unsafe { api::free_instance::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: Fmi2Component,
                tol_defined: Fmi2Boolean,
                tol: f64,
                start: f64,
                stop_defined: Fmi2Boolean,
                stop: f64,
            ) -> Fmi2Status {
                unsafe { api::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
                unsafe { api::enter_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
                unsafe { api::exit_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
                unsafe { api::terminate::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
                unsafe { api::reset::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut f64,
            ) -> Fmi2Status {
                unsafe { api::get_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2Integer,
            ) -> Fmi2Status {
                unsafe { api::get_integer::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2Boolean,
            ) -> Fmi2Status {
                unsafe { api::get_boolean::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2String,
            ) -> Fmi2Status {
                unsafe { api::get_string::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const f64,
            ) -> Fmi2Status {
                unsafe { api::set_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2Integer,
            ) -> Fmi2Status {
                unsafe { api::set_integer::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2Boolean,
            ) -> Fmi2Status {
                unsafe { api::set_boolean::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2String,
            ) -> Fmi2Status {
                unsafe { api::set_string::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, s: *mut Fmi2FmuState) -> Fmi2Status {
                unsafe { api::get_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, s: Fmi2FmuState) -> Fmi2Status {
                unsafe { api::set_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, s: *mut Fmi2FmuState) -> Fmi2Status {
                unsafe { api::free_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: Fmi2Component,
                s: Fmi2FmuState,
                size: *mut usize,
            ) -> Fmi2Status {
                unsafe { api::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: Fmi2Component,
                s: Fmi2FmuState,
                buf: *mut Fmi2Byte,
                size: usize,
            ) -> Fmi2Status {
                unsafe { api::serialize_fmu_state::<M>(c, s, buf, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: Fmi2Component,
                buf: *const Fmi2Byte,
                size: usize,
                s: *mut Fmi2FmuState,
            ) -> Fmi2Status {
                unsafe { api::deserialize_fmu_state::<M>(c, buf, size, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: Fmi2Component,
                _vu: *const Fmi2ValueReference,
                _nu: usize,
                _vk: *const Fmi2ValueReference,
                _nk: usize,
                _dk: *const f64,
                _du: *mut f64,
            ) -> Fmi2Status {
                unsafe { api::get_directional_derivative::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: Fmi2Component,
                _vr: *const Fmi2ValueReference,
                _n: usize,
                _order: *const Fmi2Integer,
                _v: *const f64,
            ) -> Fmi2Status {
                unsafe { api::set_real_input_derivatives::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: Fmi2Component,
                _vr: *const Fmi2ValueReference,
                _n: usize,
                _order: *const Fmi2Integer,
                _v: *mut f64,
            ) -> Fmi2Status {
                unsafe { api::get_real_output_derivatives::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(c: Fmi2Component, t: f64, h: f64, no_prior: Fmi2Boolean) -> Fmi2Status {
                unsafe { api::do_step::<M>(c, t, h, no_prior) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
                unsafe { api::cancel_step::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2Status,
            ) -> Fmi2Status {
                unsafe { api::get_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(c: Fmi2Component, k: Fmi2StatusKind, v: *mut f64) -> Fmi2Status {
                unsafe { api::get_real_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2Integer,
            ) -> Fmi2Status {
                unsafe { api::get_integer_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2Boolean,
            ) -> Fmi2Status {
                unsafe { api::get_boolean_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2String,
            ) -> Fmi2Status {
                unsafe { api::get_string_status::<M>(c, k, v) }
            }
        };
    };
}

/// The names of the 34 functions [`export_fmi2!`] exports (for tests).
pub const FUNCTION_NAMES: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];
