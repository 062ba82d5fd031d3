//! [`crate::export_fmi3!`]: the C symbols of the FMI 3.0 common and co-simulation functions for
//! one model, with the signatures of `fmi3FunctionTypes.h`.

/// The names of the functions [`crate::export_fmi3!`] exports (for tests): all of FMI 3.0's —
/// the common functions and those of co-simulation (FMI 3.0 sections 2.3 and 4.2), and those of
/// model exchange and scheduled execution, which fail with their reason logged (an importer may
/// look up every symbol of the standard when it loads the binary).
pub const FUNCTION_NAMES: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3ActivateModelPartition",
];

/// Why the clock functions fail.
pub const NO_CLOCKS: &str = "this FMU has no clocks";
/// Why the model-exchange functions fail.
pub const CO_SIMULATION_ONLY: &str = "this FMU implements co-simulation only";
/// Why the event-mode functions fail.
pub const NO_EVENT_MODE: &str =
    "hasEventMode=\"false\": fmi3ExitInitializationMode enters Step Mode, and there are no events";

/// Export the FMI 3.0 common and co-simulation functions of `$model` from the cdylib that
/// invokes this macro (exactly one model per binary; it may also export FMI 2.0's).
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        const _: () = {
            use std::ffi::c_char;
            use $crate::api;
            use $crate::export::{CO_SIMULATION_ONLY, NO_CLOCKS, NO_EVENT_MODE};
            use $crate::ffi::*;
            type M = $model;

            macro_rules! none_of_type {
                ($get:ident, $set:ident, $ty:ty, $name:literal) => {
                    #[unsafe(no_mangle)]
                    pub unsafe extern "C" fn $get(
                        c: Fmi3Instance,
                        vr: *const Fmi3ValueReference,
                        nvr: usize,
                        _v: *mut $ty,
                        _n: usize,
                    ) -> Fmi3Status {
                        unsafe { api::no_variables_of::<M>(c, stringify!($get), $name, false, vr, nvr) }
                    }
                    #[unsafe(no_mangle)]
                    pub unsafe extern "C" fn $set(
                        c: Fmi3Instance,
                        vr: *const Fmi3ValueReference,
                        nvr: usize,
                        _v: *const $ty,
                        _n: usize,
                    ) -> Fmi3Status {
                        unsafe { api::no_variables_of::<M>(c, stringify!($set), $name, true, vr, nvr) }
                    }
                };
            }
            none_of_type!(fmi3GetFloat32, fmi3SetFloat32, f32, "Float32");
            none_of_type!(fmi3GetInt8, fmi3SetInt8, i8, "Int8");
            none_of_type!(fmi3GetUInt8, fmi3SetUInt8, u8, "UInt8");
            none_of_type!(fmi3GetInt16, fmi3SetInt16, i16, "Int16");
            none_of_type!(fmi3GetUInt16, fmi3SetUInt16, u16, "UInt16");
            none_of_type!(fmi3GetUInt32, fmi3SetUInt32, u32, "UInt32");
            none_of_type!(fmi3GetInt64, fmi3SetInt64, i64, "Int64");
            none_of_type!(fmi3GetUInt64, fmi3SetUInt64, u64, "UInt64");

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                api::get_version()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: Fmi3Instance,
                on: Fmi3Boolean,
                n: usize,
                cats: *const Fmi3String,
            ) -> Fmi3Status {
                unsafe { api::set_debug_logging::<M>(c, on, n, cats) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: Fmi3String,
                _token: Fmi3String,
                _resources: Fmi3String,
                _visible: Fmi3Boolean,
                _logging_on: Fmi3Boolean,
                env: Fmi3InstanceEnvironment,
                log: Fmi3LogMessageCallback,
            ) -> Fmi3Instance {
                unsafe { api::instantiate_other("fmi3InstantiateModelExchange", name, env, log) }
            }
            #[unsafe(no_mangle)]
            #[allow(clippy::too_many_arguments)] // the standard's signature
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: Fmi3String,
                token: Fmi3String,
                resources: Fmi3String,
                visible: Fmi3Boolean,
                logging_on: Fmi3Boolean,
                event_mode_used: Fmi3Boolean,
                early_return_allowed: Fmi3Boolean,
                required: *const Fmi3ValueReference,
                n_required: usize,
                env: Fmi3InstanceEnvironment,
                log: Fmi3LogMessageCallback,
                intermediate: Fmi3IntermediateUpdateCallback,
            ) -> Fmi3Instance {
                unsafe {
                    api::instantiate_co_simulation::<M>(
                        name,
                        token,
                        resources,
                        visible,
                        logging_on,
                        event_mode_used,
                        early_return_allowed,
                        required,
                        n_required,
                        env,
                        log,
                        intermediate,
                    )
                }
            }
            #[unsafe(no_mangle)]
            #[allow(clippy::too_many_arguments)] // the standard's signature
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                name: Fmi3String,
                _token: Fmi3String,
                _resources: Fmi3String,
                _visible: Fmi3Boolean,
                _logging_on: Fmi3Boolean,
                env: Fmi3InstanceEnvironment,
                log: Fmi3LogMessageCallback,
                _clock_update: Fmi3ClockUpdateCallback,
                _lock: Fmi3LockPreemptionCallback,
                _unlock: Fmi3UnlockPreemptionCallback,
            ) -> Fmi3Instance {
                unsafe { api::instantiate_other("fmi3InstantiateScheduledExecution", name, env, log) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeInstance(c: Fmi3Instance) {
                unsafe { api::free_instance::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: Fmi3Instance,
                tol_defined: Fmi3Boolean,
                tol: f64,
                start: f64,
                stop_defined: Fmi3Boolean,
                stop: f64,
            ) -> Fmi3Status {
                unsafe { api::enter_initialization_mode::<M>(c, tol_defined, tol, start, stop_defined, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Fmi3Instance) -> Fmi3Status {
                unsafe { api::exit_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: Fmi3Instance) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3EnterEventMode", NO_EVENT_MODE) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3Terminate(c: Fmi3Instance) -> Fmi3Status {
                unsafe { api::terminate::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3Reset(c: Fmi3Instance) -> Fmi3Status {
                unsafe { api::reset::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFloat64(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                nvr: usize,
                v: *mut f64,
                n: usize,
            ) -> Fmi3Status {
                unsafe { api::get_float64::<M>(c, vr, nvr, v, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt32(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                nvr: usize,
                v: *mut i32,
                n: usize,
            ) -> Fmi3Status {
                unsafe { api::get_int32::<M>(c, vr, nvr, v, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetBoolean(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                nvr: usize,
                v: *mut Fmi3Boolean,
                n: usize,
            ) -> Fmi3Status {
                unsafe { api::get_boolean::<M>(c, vr, nvr, v, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetString(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                nvr: usize,
                v: *mut Fmi3String,
                n: usize,
            ) -> Fmi3Status {
                unsafe { api::get_string::<M>(c, vr, nvr, v, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetBinary(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                nvr: usize,
                _sizes: *mut usize,
                _v: *mut Fmi3Binary,
                _n: usize,
            ) -> Fmi3Status {
                unsafe { api::no_variables_of::<M>(c, "fmi3GetBinary", "Binary", false, vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetClock(
                c: Fmi3Instance,
                _vr: *const Fmi3ValueReference,
                _nvr: usize,
                _v: *mut Fmi3Clock,
            ) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3GetClock", NO_CLOCKS) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFloat64(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                nvr: usize,
                v: *const f64,
                n: usize,
            ) -> Fmi3Status {
                unsafe { api::set_float64::<M>(c, vr, nvr, v, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt32(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                nvr: usize,
                v: *const i32,
                n: usize,
            ) -> Fmi3Status {
                unsafe { api::set_int32::<M>(c, vr, nvr, v, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetBoolean(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                nvr: usize,
                v: *const Fmi3Boolean,
                n: usize,
            ) -> Fmi3Status {
                unsafe { api::set_boolean::<M>(c, vr, nvr, v, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetString(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                nvr: usize,
                v: *const Fmi3String,
                n: usize,
            ) -> Fmi3Status {
                unsafe { api::set_string::<M>(c, vr, nvr, v, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetBinary(
                c: Fmi3Instance,
                vr: *const Fmi3ValueReference,
                nvr: usize,
                _sizes: *const usize,
                _v: *const Fmi3Binary,
                _n: usize,
            ) -> Fmi3Status {
                unsafe { api::no_variables_of::<M>(c, "fmi3SetBinary", "Binary", true, vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetClock(
                c: Fmi3Instance,
                _vr: *const Fmi3ValueReference,
                _nvr: usize,
                _v: *const Fmi3Clock,
            ) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3SetClock", NO_CLOCKS) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                c: Fmi3Instance,
                _vr: Fmi3ValueReference,
                _n: *mut usize,
            ) -> Fmi3Status {
                unsafe {
                    api::unsupported::<M>(
                        c,
                        "fmi3GetNumberOfVariableDependencies",
                        "providesPerElementDependencies=\"false\": the dependencies are those of ModelStructure",
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                c: Fmi3Instance,
                _dependent: Fmi3ValueReference,
                _element_dependent: *mut usize,
                _independents: *mut Fmi3ValueReference,
                _element_independents: *mut usize,
                _kinds: *mut Fmi3DependencyKind,
                _n: usize,
            ) -> Fmi3Status {
                unsafe {
                    api::unsupported::<M>(
                        c,
                        "fmi3GetVariableDependencies",
                        "providesPerElementDependencies=\"false\": the dependencies are those of ModelStructure",
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFMUState(c: Fmi3Instance, s: *mut Fmi3FmuState) -> Fmi3Status {
                unsafe { api::get_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFMUState(c: Fmi3Instance, s: Fmi3FmuState) -> Fmi3Status {
                unsafe { api::set_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: Fmi3Instance, s: *mut Fmi3FmuState) -> Fmi3Status {
                unsafe { api::free_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: Fmi3Instance,
                s: Fmi3FmuState,
                size: *mut usize,
            ) -> Fmi3Status {
                unsafe { api::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: Fmi3Instance,
                s: Fmi3FmuState,
                buf: *mut Fmi3Byte,
                size: usize,
            ) -> Fmi3Status {
                unsafe { api::serialize_fmu_state::<M>(c, s, buf, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: Fmi3Instance,
                buf: *const Fmi3Byte,
                size: usize,
                s: *mut Fmi3FmuState,
            ) -> Fmi3Status {
                unsafe { api::deserialize_fmu_state::<M>(c, buf, size, s) }
            }
            macro_rules! derivative {
                ($f:ident, $why:literal) => {
                    #[unsafe(no_mangle)]
                    #[allow(clippy::too_many_arguments)] // the standard's signature
                    pub unsafe extern "C" fn $f(
                        c: Fmi3Instance,
                        _unknowns: *const Fmi3ValueReference,
                        _n_unknowns: usize,
                        _knowns: *const Fmi3ValueReference,
                        _n_knowns: usize,
                        _seed: *const f64,
                        _n_seed: usize,
                        _sensitivity: *mut f64,
                        _n_sensitivity: usize,
                    ) -> Fmi3Status {
                        unsafe { api::unsupported::<M>(c, stringify!($f), $why) }
                    }
                };
            }
            derivative!(
                fmi3GetDirectionalDerivative,
                "providesDirectionalDerivatives=\"false\""
            );
            derivative!(fmi3GetAdjointDerivative, "providesAdjointDerivatives=\"false\"");
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: Fmi3Instance) -> Fmi3Status {
                unsafe {
                    api::unsupported::<M>(
                        c,
                        "fmi3EnterConfigurationMode",
                        "this FMU has no structural parameters",
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: Fmi3Instance) -> Fmi3Status {
                unsafe {
                    api::unsupported::<M>(
                        c,
                        "fmi3ExitConfigurationMode",
                        "this FMU has no structural parameters",
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(
                c: Fmi3Instance,
                _vr: *const Fmi3ValueReference,
                _nvr: usize,
                _intervals: *mut f64,
                _qualifiers: *mut Fmi3IntervalQualifier,
            ) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3GetIntervalDecimal", NO_CLOCKS) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(
                c: Fmi3Instance,
                _vr: *const Fmi3ValueReference,
                _nvr: usize,
                _counters: *mut u64,
                _resolutions: *mut u64,
                _qualifiers: *mut Fmi3IntervalQualifier,
            ) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3GetIntervalFraction", NO_CLOCKS) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(
                c: Fmi3Instance,
                _vr: *const Fmi3ValueReference,
                _nvr: usize,
                _shifts: *mut f64,
            ) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3GetShiftDecimal", NO_CLOCKS) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetShiftFraction(
                c: Fmi3Instance,
                _vr: *const Fmi3ValueReference,
                _nvr: usize,
                _counters: *mut u64,
                _resolutions: *mut u64,
            ) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3GetShiftFraction", NO_CLOCKS) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(
                c: Fmi3Instance,
                _vr: *const Fmi3ValueReference,
                _nvr: usize,
                _intervals: *const f64,
            ) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3SetIntervalDecimal", NO_CLOCKS) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(
                c: Fmi3Instance,
                _vr: *const Fmi3ValueReference,
                _nvr: usize,
                _counters: *const u64,
                _resolutions: *const u64,
            ) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3SetIntervalFraction", NO_CLOCKS) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(
                c: Fmi3Instance,
                _vr: *const Fmi3ValueReference,
                _nvr: usize,
                _shifts: *const f64,
            ) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3SetShiftDecimal", NO_CLOCKS) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetShiftFraction(
                c: Fmi3Instance,
                _vr: *const Fmi3ValueReference,
                _nvr: usize,
                _counters: *const u64,
                _resolutions: *const u64,
            ) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3SetShiftFraction", NO_CLOCKS) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: Fmi3Instance) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3EvaluateDiscreteStates", NO_EVENT_MODE) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: Fmi3Instance,
                _need_update: *mut Fmi3Boolean,
                _terminate: *mut Fmi3Boolean,
                _nominals_changed: *mut Fmi3Boolean,
                _values_changed: *mut Fmi3Boolean,
                _next_defined: *mut Fmi3Boolean,
                _next_time: *mut f64,
            ) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3UpdateDiscreteStates", NO_EVENT_MODE) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: Fmi3Instance) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3EnterStepMode", NO_EVENT_MODE) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(
                c: Fmi3Instance,
                _vr: *const Fmi3ValueReference,
                _nvr: usize,
                _orders: *const i32,
                _v: *mut f64,
                _n: usize,
            ) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder=\"0\"") }
            }
            #[unsafe(no_mangle)]
            #[allow(clippy::too_many_arguments)] // the standard's signature
            pub unsafe extern "C" fn fmi3DoStep(
                c: Fmi3Instance,
                t: f64,
                h: f64,
                no_prior: Fmi3Boolean,
                event_handling_needed: *mut Fmi3Boolean,
                terminate: *mut Fmi3Boolean,
                early_return: *mut Fmi3Boolean,
                last_successful_time: *mut f64,
            ) -> Fmi3Status {
                unsafe {
                    api::do_step::<M>(
                        c,
                        t,
                        h,
                        no_prior,
                        event_handling_needed,
                        terminate,
                        early_return,
                        last_successful_time,
                    )
                }
            }
            // ---- model exchange and scheduled execution: not this FMU's interfaces
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: Fmi3Instance) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3EnterContinuousTimeMode", CO_SIMULATION_ONLY) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                c: Fmi3Instance,
                _no_prior: Fmi3Boolean,
                _enter_event_mode: *mut Fmi3Boolean,
                _terminate: *mut Fmi3Boolean,
            ) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3CompletedIntegratorStep", CO_SIMULATION_ONLY) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetTime(c: Fmi3Instance, _time: f64) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3SetTime", CO_SIMULATION_ONLY) }
            }
            macro_rules! states_array {
                ($f:ident, $ptr:ty) => {
                    #[unsafe(no_mangle)]
                    pub unsafe extern "C" fn $f(c: Fmi3Instance, _v: $ptr, _n: usize) -> Fmi3Status {
                        unsafe { api::unsupported::<M>(c, stringify!($f), CO_SIMULATION_ONLY) }
                    }
                };
            }
            states_array!(fmi3SetContinuousStates, *const f64);
            states_array!(fmi3GetContinuousStateDerivatives, *mut f64);
            states_array!(fmi3GetEventIndicators, *mut f64);
            states_array!(fmi3GetContinuousStates, *mut f64);
            states_array!(fmi3GetNominalsOfContinuousStates, *mut f64);
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: Fmi3Instance, _n: *mut usize) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3GetNumberOfEventIndicators", CO_SIMULATION_ONLY) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: Fmi3Instance, _n: *mut usize) -> Fmi3Status {
                unsafe { api::unsupported::<M>(c, "fmi3GetNumberOfContinuousStates", CO_SIMULATION_ONLY) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(
                c: Fmi3Instance,
                _clock: Fmi3ValueReference,
                _time: f64,
            ) -> Fmi3Status {
                unsafe {
                    api::unsupported::<M>(
                        c,
                        "fmi3ActivateModelPartition",
                        "this FMU implements co-simulation only (no scheduled execution)",
                    )
                }
            }
        };
    };
}
