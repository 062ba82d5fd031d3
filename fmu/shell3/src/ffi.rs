//! The C types of the FMI 3.0 API (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`), written out
//! by hand. `fmi3Boolean` is C's `bool`: it is taken as a byte (any non-zero value is true), so
//! that no bit pattern a host passes is undefined behaviour on this side.

use std::ffi::{c_char, c_int, c_void};

/// `fmi3Instance`.
pub type Fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`.
pub type Fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`.
pub type Fmi3FmuState = *mut c_void;
/// `fmi3ValueReference`.
pub type Fmi3ValueReference = u32;
/// `fmi3Float64`.
pub type Fmi3Float64 = f64;
/// `fmi3Float32`.
pub type Fmi3Float32 = f32;
/// `fmi3Int32`.
pub type Fmi3Int32 = i32;
/// `fmi3Boolean` (C `bool`, read as a byte).
pub type Fmi3Boolean = u8;
/// `fmi3Char`.
pub type Fmi3Char = c_char;
/// `fmi3String`.
pub type Fmi3String = *const c_char;
/// `fmi3Byte`.
pub type Fmi3Byte = u8;
/// `fmi3Binary`.
pub type Fmi3Binary = *const u8;
/// `fmi3Clock` (C `bool`, read as a byte).
pub type Fmi3Clock = u8;

/// `fmi3True`.
pub const FMI3_TRUE: Fmi3Boolean = 1;
/// `fmi3False`.
pub const FMI3_FALSE: Fmi3Boolean = 0;

/// `fmi3Version`.
pub const FMI_VERSION: &std::ffi::CStr = c"3.0";

/// `fmi3Status`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Fmi3Status {
    /// All well.
    Ok = 0,
    /// Things are not quite right, but the computation can continue.
    Warning = 1,
    /// The step could not be carried out; the state is unchanged.
    Discard = 2,
    /// The instance cannot continue (only reset, free or restoring a saved state help).
    Error = 3,
    /// All instances are corrupted (never returned: instances share nothing).
    Fatal = 4,
}

/// `fmi3DependencyKind` as an `int`.
pub type Fmi3DependencyKind = c_int;
/// `fmi3IntervalQualifier` as an `int`.
pub type Fmi3IntervalQualifier = c_int;

/// `fmi3LogMessageCallback`.
pub type Fmi3LogMessageCallback = fmi2_shell::log::PlainLogger;
/// `fmi3IntermediateUpdateCallback` (never called: `providesIntermediateUpdate="false"`).
pub type Fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        Fmi3InstanceEnvironment,
        Fmi3Float64,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Float64,
    ),
>;
/// `fmi3ClockUpdateCallback` (scheduled execution, not supported).
pub type Fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(Fmi3InstanceEnvironment)>;
/// `fmi3LockPreemptionCallback` (scheduled execution, not supported).
pub type Fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// `fmi3UnlockPreemptionCallback` (scheduled execution, not supported).
pub type Fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
