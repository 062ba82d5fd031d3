//! A minimal FMI 3.0 co-simulation importer for tests: loads the binary of an unpacked 3.0 FMU
//! with libloading, resolves the functions it drives, and records every logged message.

use fmi3_shell::ffi::*;
use libloading::Library;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

type FInstantiate = unsafe extern "C" fn(
    Fmi3String,
    Fmi3String,
    Fmi3String,
    Fmi3Boolean,
    Fmi3Boolean,
    Fmi3Boolean,
    Fmi3Boolean,
    *const u32,
    usize,
    Fmi3InstanceEnvironment,
    Fmi3LogMessageCallback,
    Fmi3IntermediateUpdateCallback,
) -> Fmi3Instance;
type FComp = unsafe extern "C" fn(Fmi3Instance) -> Fmi3Status;
type FFree = unsafe extern "C" fn(Fmi3Instance);
type FEnterInit = unsafe extern "C" fn(Fmi3Instance, Fmi3Boolean, f64, f64, Fmi3Boolean, f64) -> Fmi3Status;
type FGet<T> = unsafe extern "C" fn(Fmi3Instance, *const u32, usize, *mut T, usize) -> Fmi3Status;
type FSet<T> = unsafe extern "C" fn(Fmi3Instance, *const u32, usize, *const T, usize) -> Fmi3Status;
type FDoStep = unsafe extern "C" fn(
    Fmi3Instance,
    f64,
    f64,
    Fmi3Boolean,
    *mut Fmi3Boolean,
    *mut Fmi3Boolean,
    *mut Fmi3Boolean,
    *mut f64,
) -> Fmi3Status;
type FGetState = unsafe extern "C" fn(Fmi3Instance, *mut Fmi3FmuState) -> Fmi3Status;
type FSetState = unsafe extern "C" fn(Fmi3Instance, Fmi3FmuState) -> Fmi3Status;
type FStateSize = unsafe extern "C" fn(Fmi3Instance, Fmi3FmuState, *mut usize) -> Fmi3Status;
type FSerialize = unsafe extern "C" fn(Fmi3Instance, Fmi3FmuState, *mut u8, usize) -> Fmi3Status;
type FDeserialize = unsafe extern "C" fn(Fmi3Instance, *const u8, usize, *mut Fmi3FmuState) -> Fmi3Status;
type FVersion = unsafe extern "C" fn() -> *const c_char;

/// The loaded binary of an unpacked FMI 3.0 FMU.
pub struct Fmu3 {
    lib: Library,
    /// Unpacked folder.
    pub dir: PathBuf,
    /// The instantiation token from its modelDescription.xml.
    pub token: String,
    pub instantiate: FInstantiate,
    pub free_instance: FFree,
    pub enter_init: FEnterInit,
    pub exit_init: FComp,
    pub terminate: FComp,
    pub reset: FComp,
    pub get_float64: FGet<f64>,
    pub set_float64: FSet<f64>,
    pub get_int32: FGet<i32>,
    pub set_int32: FSet<i32>,
    pub get_boolean: FGet<u8>,
    pub set_string: FSet<Fmi3String>,
    pub get_string: FGet<Fmi3String>,
    pub get_float32: FGet<f32>,
    pub do_step: FDoStep,
    pub get_state: FGetState,
    pub set_state: FSetState,
    pub free_state: FGetState,
    pub state_size: FStateSize,
    pub serialize: FSerialize,
    pub deserialize: FDeserialize,
    pub get_version: FVersion,
    pub enter_event_mode: FComp,
}

impl Fmu3 {
    /// Load the unpacked FMU in `dir` with binary `<id>.so`.
    pub fn load(dir: &Path, id: &str) -> Self {
        let so = dir
            .join("binaries")
            .join(fmi3_shell::platform_tuple())
            .join(format!("{id}{}", std::env::consts::DLL_SUFFIX));
        // SAFETY: loading the FMU binary runs no initializers beyond Rust's own.
        let lib = unsafe { Library::new(&so) }.unwrap_or_else(|e| panic!("{}: {e}", so.display()));
        let xml = std::fs::read_to_string(dir.join("modelDescription.xml")).unwrap();
        let g = xml.find("instantiationToken=\"").unwrap() + 20;
        let token = xml[g..g + xml[g..].find('"').unwrap()].to_string();
        macro_rules! sym {
            ($t:ty, $n:literal) => {
                // SAFETY: the symbol has the FMI 3.0 signature `$t`.
                unsafe {
                    *lib.get::<$t>(concat!($n, "\0").as_bytes())
                        .unwrap_or_else(|e| panic!("{}: {e}", $n))
                }
            };
        }
        Self {
            instantiate: sym!(FInstantiate, "fmi3InstantiateCoSimulation"),
            free_instance: sym!(FFree, "fmi3FreeInstance"),
            enter_init: sym!(FEnterInit, "fmi3EnterInitializationMode"),
            exit_init: sym!(FComp, "fmi3ExitInitializationMode"),
            terminate: sym!(FComp, "fmi3Terminate"),
            reset: sym!(FComp, "fmi3Reset"),
            get_float64: sym!(FGet<f64>, "fmi3GetFloat64"),
            set_float64: sym!(FSet<f64>, "fmi3SetFloat64"),
            get_int32: sym!(FGet<i32>, "fmi3GetInt32"),
            set_int32: sym!(FSet<i32>, "fmi3SetInt32"),
            get_boolean: sym!(FGet<u8>, "fmi3GetBoolean"),
            set_string: sym!(FSet<Fmi3String>, "fmi3SetString"),
            get_string: sym!(FGet<Fmi3String>, "fmi3GetString"),
            get_float32: sym!(FGet<f32>, "fmi3GetFloat32"),
            do_step: sym!(FDoStep, "fmi3DoStep"),
            get_state: sym!(FGetState, "fmi3GetFMUState"),
            set_state: sym!(FSetState, "fmi3SetFMUState"),
            free_state: sym!(FGetState, "fmi3FreeFMUState"),
            state_size: sym!(FStateSize, "fmi3SerializedFMUStateSize"),
            serialize: sym!(FSerialize, "fmi3SerializeFMUState"),
            deserialize: sym!(FDeserialize, "fmi3DeserializeFMUState"),
            get_version: sym!(FVersion, "fmi3GetVersion"),
            enter_event_mode: sym!(FComp, "fmi3EnterEventMode"),
            lib,
            dir: dir.to_path_buf(),
            token,
        }
    }

    /// Whether the binary exports `name`.
    pub fn has_symbol(&self, name: &str) -> bool {
        let n = CString::new(name).unwrap();
        // SAFETY: only the address is looked up.
        unsafe { self.lib.get::<*const c_void>(n.as_bytes_with_nul()).is_ok() }
    }

    /// The resource folder (a path with a trailing separator, as FMI 3.0 passes it).
    pub fn resource_path(&self) -> String {
        format!("{}/", self.dir.join("resources").display())
    }

    /// Instantiate with this FMU's token and resource path.
    pub fn instance(&self, name: &str) -> Inst3<'_> {
        self.instance_with(name, &self.token.clone(), false)
            .expect("fmi3InstantiateCoSimulation returned NULL")
    }

    /// Instantiate with explicit arguments; `Err(log)` when the FMU returns NULL.
    pub fn instance_with(&self, name: &str, token: &str, event_mode: bool) -> Result<Inst3<'_>, Vec<Msg3>> {
        let sink = Box::new(Sink3::default());
        let n = CString::new(name).unwrap();
        let g = CString::new(token).unwrap();
        let r = CString::new(self.resource_path()).unwrap();
        // SAFETY: FMI call with valid pointers; the sink lives in the Inst3.
        let c = unsafe {
            (self.instantiate)(
                n.as_ptr(),
                g.as_ptr(),
                r.as_ptr(),
                0,
                0,
                event_mode as u8,
                0,
                std::ptr::null(),
                0,
                &*sink as *const Sink3 as *mut c_void,
                Some(logger3),
                None,
            )
        };
        if c.is_null() {
            return Err(sink.take());
        }
        Ok(Inst3 { fmu: self, c, sink })
    }
}

/// A logged message: status, category, text.
#[derive(Debug, Clone)]
pub struct Msg3 {
    pub status: i32,
    pub category: String,
    pub text: String,
}

/// Collects messages.
#[derive(Default)]
pub struct Sink3(Mutex<Vec<Msg3>>);

impl Sink3 {
    /// Take all messages so far.
    pub fn take(&self) -> Vec<Msg3> {
        std::mem::take(&mut *self.0.lock().unwrap())
    }
}

unsafe extern "C" fn logger3(env: *mut c_void, status: c_int, cat: *const c_char, msg: *const c_char) {
    let s = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: env is the &Sink3 given at instantiation.
    let sink = unsafe { &*(env as *const Sink3) };
    sink.0.lock().unwrap().push(Msg3 {
        status,
        category: s(cat),
        text: s(msg),
    });
}

/// An instance.
pub struct Inst3<'a> {
    pub fmu: &'a Fmu3,
    pub c: Fmi3Instance,
    pub sink: Box<Sink3>,
}

// SAFETY: an instance is used by one thread at a time (FMI rule); the FMU has no global state.
unsafe impl Send for Inst3<'_> {}

/// What `fmi3DoStep` returned through its pointers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step3 {
    pub status: Fmi3Status,
    pub event: u8,
    pub terminate: u8,
    pub early: u8,
    pub last_successful_time: f64,
}

impl Inst3<'_> {
    pub fn enter_init(&self, t0: f64) -> Fmi3Status {
        unsafe { (self.fmu.enter_init)(self.c, 0, 0.0, t0, 0, 0.0) }
    }
    pub fn exit_init(&self) -> Fmi3Status {
        unsafe { (self.fmu.exit_init)(self.c) }
    }
    pub fn reset(&self) -> Fmi3Status {
        unsafe { (self.fmu.reset)(self.c) }
    }
    pub fn terminate(&self) -> Fmi3Status {
        unsafe { (self.fmu.terminate)(self.c) }
    }
    pub fn set_float64(&self, vr: &[u32], v: &[f64]) -> Fmi3Status {
        unsafe { (self.fmu.set_float64)(self.c, vr.as_ptr(), vr.len(), v.as_ptr(), v.len()) }
    }
    pub fn get_float64(&self, vr: &[u32], n: usize) -> (Fmi3Status, Vec<f64>) {
        let mut v = vec![f64::NAN; n];
        let s = unsafe { (self.fmu.get_float64)(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr(), n) };
        (s, v)
    }
    pub fn set_int32(&self, vr: &[u32], v: &[i32]) -> Fmi3Status {
        unsafe { (self.fmu.set_int32)(self.c, vr.as_ptr(), vr.len(), v.as_ptr(), v.len()) }
    }
    pub fn get_int32(&self, vr: &[u32]) -> (Fmi3Status, Vec<i32>) {
        let mut v = vec![0; vr.len()];
        let s = unsafe { (self.fmu.get_int32)(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr(), vr.len()) };
        (s, v)
    }
    pub fn set_string(&self, vr: u32, v: &str) -> Fmi3Status {
        let s = CString::new(v).unwrap();
        let p = [s.as_ptr()];
        unsafe { (self.fmu.set_string)(self.c, &vr, 1, p.as_ptr(), 1) }
    }
    pub fn do_step(&self, t: f64, h: f64) -> Step3 {
        let (mut e, mut term, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        let status = unsafe { (self.fmu.do_step)(self.c, t, h, 0, &mut e, &mut term, &mut early, &mut last) };
        Step3 {
            status,
            event: e,
            terminate: term,
            early,
            last_successful_time: last,
        }
    }
    pub fn get_state(&self) -> (Fmi3Status, Fmi3FmuState) {
        let mut s: Fmi3FmuState = std::ptr::null_mut();
        let r = unsafe { (self.fmu.get_state)(self.c, &mut s) };
        (r, s)
    }
    pub fn set_state(&self, s: Fmi3FmuState) -> Fmi3Status {
        unsafe { (self.fmu.set_state)(self.c, s) }
    }
    pub fn free_state(&self, mut s: Fmi3FmuState) -> Fmi3Status {
        unsafe { (self.fmu.free_state)(self.c, &mut s) }
    }
    pub fn serialize(&self, s: Fmi3FmuState) -> (Fmi3Status, Vec<u8>) {
        let mut n = 0usize;
        let r = unsafe { (self.fmu.state_size)(self.c, s, &mut n) };
        if r != Fmi3Status::Ok {
            return (r, vec![]);
        }
        let mut buf = vec![0u8; n];
        let r = unsafe { (self.fmu.serialize)(self.c, s, buf.as_mut_ptr(), n) };
        (r, buf)
    }
    pub fn deserialize(&self, b: &[u8]) -> (Fmi3Status, Fmi3FmuState) {
        let mut s: Fmi3FmuState = std::ptr::null_mut();
        let r = unsafe { (self.fmu.deserialize)(self.c, b.as_ptr(), b.len(), &mut s) };
        (r, s)
    }
    /// Messages logged so far (and clear).
    pub fn messages(&self) -> Vec<Msg3> {
        self.sink.take()
    }
}

impl Drop for Inst3<'_> {
    fn drop(&mut self) {
        unsafe { (self.fmu.free_instance)(self.c) }
    }
}

// ---- the tire FMU's 3.0 view -----------------------------------------------------------

use fmi3_shell::vars::{Kind3, table3, vr3_of_slot};
use ring_fmu::VARIABLES;

/// The packaged tire FMU for FMI 3.0 (`$RING_FMU3`, else packaged now), unpacked under `tag`
/// and loaded.
pub fn load_tire_fmu3(tag: &str) -> Fmu3 {
    use crate::support::{is_temporary_for, packaged_fmu, unpack};
    let path = packaged_fmu(
        "RING_FMU3",
        "RigidRingTire3",
        &ring_fmu::cdylib_name(),
        ring_fmu::package3,
    );
    let dir = unpack(&path, tag);
    if is_temporary_for("RING_FMU3", &path) {
        let _ = std::fs::remove_file(&path);
    }
    Fmu3::load(&dir, "RigidRingTire")
}

/// The 3.0 value references covering the table slots `slots` (each variable wholly inside),
/// and their element count.
pub fn vrs3(slots: std::ops::RangeInclusive<u32>) -> (Vec<u32>, usize) {
    let t = table3(VARIABLES);
    let (lo, hi) = (*slots.start() as usize, *slots.end() as usize);
    let vrs: Vec<u32> = t
        .iter()
        .enumerate()
        .filter(|(_, v)| v.kind != Kind3::Time && v.first >= lo && v.first + v.len - 1 <= hi)
        .map(|(i, _)| i as u32)
        .collect();
    let n = vrs.iter().map(|&i| t[i as usize].len).sum();
    assert_eq!(n, hi - lo + 1, "the slots {lo}..={hi} split a 3.0 array");
    (vrs, n)
}

/// The 3.0 value reference of the variable holding table slot `slot`.
pub fn vr3(slot: u32) -> u32 {
    vr3_of_slot(&table3(VARIABLES), slot as usize).unwrap().0
}
