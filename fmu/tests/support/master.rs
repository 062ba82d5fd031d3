//! A minimal FMI 2.0 co-simulation master for tests and benchmarks: unpacks a `.fmu`, loads its
//! binary with libloading, resolves all 34 functions, and drives instances with a logger that
//! records every message.

use fmi2_shell::ffi::*;
use libloading::Library;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Where a packaged FMU is: `$<var>` if set, else packaged now by `package` from the cdylib
/// `so_name` next to the test executable into `<target>/fmu-test/<model>-<pid>.fmu`.
pub fn packaged_fmu(var: &str, model: &str, so_name: &str, package: fn(&Path, &Path) -> Result<(), String>) -> PathBuf {
    if let Some(p) = std::env::var_os(var) {
        let p = PathBuf::from(p);
        assert!(p.is_file(), "{var}={} does not exist", p.display());
        return p;
    }
    let so = fmi2_shell::package::find_artifact(so_name).unwrap_or_else(|| {
        panic!("{so_name} not found next to the test executable: build it (cargo build) or set {var}")
    });
    let out = fmi2_shell::package::target_dir()
        .unwrap()
        .join("fmu-test")
        .join(format!("{model}-{}.fmu", std::process::id()));
    package(&out, &so).expect("packaging");
    out
}

/// Whether [`packaged_fmu`] packaged a temporary file (to be removed once unpacked).
pub fn is_temporary_for(var: &str, p: &Path) -> bool {
    std::env::var_os(var).is_none() && p.parent().is_some_and(|d| d.ends_with("fmu-test"))
}

/// Unpack `fmu` into a fresh folder under the system temp dir (folders left by earlier test
/// processes that no longer run are removed).
pub fn unpack(fmu: &Path, tag: &str) -> PathBuf {
    if let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if let Some(rest) = name.strip_prefix("ring_fmu_test_") {
                let pid = rest.split('_').next().unwrap_or("");
                if !pid.is_empty() && pid.chars().all(|c| c.is_ascii_digit()) && !Path::new("/proc").join(pid).exists()
                {
                    let _ = std::fs::remove_dir_all(e.path());
                }
            }
        }
    }
    let dir = std::env::temp_dir().join(format!("ring_fmu_test_{}_{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let f = std::fs::File::open(fmu).unwrap();
    let mut z = zip::ZipArchive::new(f).unwrap();
    z.extract(&dir).unwrap();
    dir
}

type FInstantiate = unsafe extern "C" fn(
    Fmi2String,
    Fmi2Type,
    Fmi2String,
    Fmi2String,
    *const Fmi2CallbackFunctions,
    Fmi2Boolean,
    Fmi2Boolean,
) -> Fmi2Component;
type FComp = unsafe extern "C" fn(Fmi2Component) -> c_int;
type FFree = unsafe extern "C" fn(Fmi2Component);
type FSetup = unsafe extern "C" fn(Fmi2Component, Fmi2Boolean, f64, f64, Fmi2Boolean, f64) -> c_int;
type FGetReal = unsafe extern "C" fn(Fmi2Component, *const u32, usize, *mut f64) -> c_int;
type FSetReal = unsafe extern "C" fn(Fmi2Component, *const u32, usize, *const f64) -> c_int;
type FGetInt = unsafe extern "C" fn(Fmi2Component, *const u32, usize, *mut c_int) -> c_int;
type FSetInt = unsafe extern "C" fn(Fmi2Component, *const u32, usize, *const c_int) -> c_int;
type FSetString = unsafe extern "C" fn(Fmi2Component, *const u32, usize, *const Fmi2String) -> c_int;
type FGetString = unsafe extern "C" fn(Fmi2Component, *const u32, usize, *mut Fmi2String) -> c_int;
type FDoStep = unsafe extern "C" fn(Fmi2Component, f64, f64, Fmi2Boolean) -> c_int;
type FGetState = unsafe extern "C" fn(Fmi2Component, *mut Fmi2FmuState) -> c_int;
type FSetState = unsafe extern "C" fn(Fmi2Component, Fmi2FmuState) -> c_int;
type FStateSize = unsafe extern "C" fn(Fmi2Component, Fmi2FmuState, *mut usize) -> c_int;
type FSerialize = unsafe extern "C" fn(Fmi2Component, Fmi2FmuState, *mut c_char, usize) -> c_int;
type FDeserialize = unsafe extern "C" fn(Fmi2Component, *const c_char, usize, *mut Fmi2FmuState) -> c_int;
type FRealStatus = unsafe extern "C" fn(Fmi2Component, c_int, *mut f64) -> c_int;
type FDirDer = unsafe extern "C" fn(Fmi2Component, *const u32, usize, *const u32, usize, *const f64, *mut f64) -> c_int;
type FVersion = unsafe extern "C" fn() -> *const c_char;
type FDebug = unsafe extern "C" fn(Fmi2Component, Fmi2Boolean, usize, *const Fmi2String) -> c_int;

/// The loaded binary of an unpacked FMU.
pub struct Fmu {
    _lib: Library,
    /// Unpacked folder.
    pub dir: PathBuf,
    /// GUID from its modelDescription.xml.
    pub guid: String,
    pub instantiate: FInstantiate,
    pub free_instance: FFree,
    pub setup_experiment: FSetup,
    pub enter_init: FComp,
    pub exit_init: FComp,
    pub terminate: FComp,
    pub reset: FComp,
    pub get_real: FGetReal,
    pub set_real: FSetReal,
    pub get_integer: FGetInt,
    pub set_integer: FSetInt,
    pub set_string: FSetString,
    pub get_string: FGetString,
    pub do_step: FDoStep,
    pub get_state: FGetState,
    pub set_state: FSetState,
    pub free_state: FGetState,
    pub state_size: FStateSize,
    pub serialize: FSerialize,
    pub deserialize: FDeserialize,
    pub get_real_status: FRealStatus,
    pub directional_derivative: FDirDer,
    pub cancel_step: FComp,
    pub get_version: FVersion,
    pub set_debug_logging: FDebug,
}

impl Fmu {
    /// Load the unpacked FMU in `dir` with binary `<id>.so`.
    pub fn load(dir: &Path, id: &str) -> Self {
        let so = dir
            .join("binaries")
            .join(fmi2_shell::package::platform())
            .join(format!("{id}{}", std::env::consts::DLL_SUFFIX));
        // SAFETY: loading the FMU binary runs no initializers beyond Rust's own.
        let lib = unsafe { Library::new(&so) }.unwrap_or_else(|e| panic!("{}: {e}", so.display()));
        let xml = std::fs::read_to_string(dir.join("modelDescription.xml")).unwrap();
        let g = xml.find("guid=\"").unwrap() + 6;
        let guid = xml[g..g + xml[g..].find('"').unwrap()].to_string();
        macro_rules! sym {
            ($t:ty, $n:literal) => {
                // SAFETY: the symbol has the FMI 2.0 signature `$t`.
                unsafe {
                    *lib.get::<$t>(concat!($n, "\0").as_bytes())
                        .unwrap_or_else(|e| panic!("{}: {e}", $n))
                }
            };
        }
        Self {
            instantiate: sym!(FInstantiate, "fmi2Instantiate"),
            free_instance: sym!(FFree, "fmi2FreeInstance"),
            setup_experiment: sym!(FSetup, "fmi2SetupExperiment"),
            enter_init: sym!(FComp, "fmi2EnterInitializationMode"),
            exit_init: sym!(FComp, "fmi2ExitInitializationMode"),
            terminate: sym!(FComp, "fmi2Terminate"),
            reset: sym!(FComp, "fmi2Reset"),
            get_real: sym!(FGetReal, "fmi2GetReal"),
            set_real: sym!(FSetReal, "fmi2SetReal"),
            get_integer: sym!(FGetInt, "fmi2GetInteger"),
            set_integer: sym!(FSetInt, "fmi2SetInteger"),
            set_string: sym!(FSetString, "fmi2SetString"),
            get_string: sym!(FGetString, "fmi2GetString"),
            do_step: sym!(FDoStep, "fmi2DoStep"),
            get_state: sym!(FGetState, "fmi2GetFMUstate"),
            set_state: sym!(FSetState, "fmi2SetFMUstate"),
            free_state: sym!(FGetState, "fmi2FreeFMUstate"),
            state_size: sym!(FStateSize, "fmi2SerializedFMUstateSize"),
            serialize: sym!(FSerialize, "fmi2SerializeFMUstate"),
            deserialize: sym!(FDeserialize, "fmi2DeSerializeFMUstate"),
            get_real_status: sym!(FRealStatus, "fmi2GetRealStatus"),
            directional_derivative: sym!(FDirDer, "fmi2GetDirectionalDerivative"),
            cancel_step: sym!(FComp, "fmi2CancelStep"),
            get_version: sym!(FVersion, "fmi2GetVersion"),
            set_debug_logging: sym!(FDebug, "fmi2SetDebugLogging"),
            _lib: lib,
            dir: dir.to_path_buf(),
            guid,
        }
    }

    /// Whether the binary exports `name`.
    pub fn has_symbol(&self, name: &str) -> bool {
        let n = CString::new(name).unwrap();
        // SAFETY: only the address is looked up.
        unsafe { self._lib.get::<*const c_void>(n.as_bytes_with_nul()).is_ok() }
    }

    /// `file:///…/resources` with percent-encoding of anything but unreserved characters.
    pub fn resource_uri(&self) -> String {
        let p = self.dir.join("resources");
        let mut s = String::from("file://");
        for b in p.to_str().unwrap().bytes() {
            if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
                s.push(b as char);
            } else {
                s.push_str(&format!("%{b:02X}"));
            }
        }
        s
    }

    /// Instantiate with this FMU's GUID and resource URI.
    pub fn instance(&self, name: &str) -> Inst<'_> {
        self.instance_with(name, &self.guid.clone(), FMI2_CO_SIMULATION, Some(&self.resource_uri()))
            .expect("fmi2Instantiate returned NULL")
    }

    /// Instantiate with explicit arguments; `Err(log)` when the FMU returns NULL.
    pub fn instance_with(
        &self,
        name: &str,
        guid: &str,
        kind: Fmi2Type,
        resources: Option<&str>,
    ) -> Result<Inst<'_>, Vec<Msg>> {
        let sink = Box::new(Sink::default());
        let callbacks = Box::new(Fmi2CallbackFunctions {
            // SAFETY: the FMU calls the logger with exactly the five fixed arguments (its format
            // has no conversions), which a non-variadic function receives the same way on the
            // C ABIs this runs on (the same thing ctypes-based masters do).
            logger: Some(unsafe {
                std::mem::transmute::<
                    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
                    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...),
                >(logger)
            }),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*sink as *const Sink as *mut c_void,
        });
        let n = CString::new(name).unwrap();
        let g = CString::new(guid).unwrap();
        let r = resources.map(|r| CString::new(r).unwrap());
        // SAFETY: FMI call with valid pointers; the callbacks and the sink live in the Inst.
        let c = unsafe {
            (self.instantiate)(
                n.as_ptr(),
                kind,
                g.as_ptr(),
                r.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &*callbacks,
                0,
                0,
            )
        };
        if c.is_null() {
            return Err(sink.take());
        }
        Ok(Inst {
            fmu: self,
            c,
            sink,
            _callbacks: callbacks,
        })
    }
}

/// A logged message: status, instance name, category, text.
#[derive(Debug, Clone)]
pub struct Msg {
    pub status: i32,
    pub instance: String,
    pub category: String,
    pub text: String,
}

/// Collects messages.
#[derive(Default)]
pub struct Sink(Mutex<Vec<Msg>>);

impl Sink {
    /// Take all messages so far.
    pub fn take(&self) -> Vec<Msg> {
        std::mem::take(&mut *self.0.lock().unwrap())
    }
}

unsafe extern "C" fn logger(
    env: *mut c_void,
    name: *const c_char,
    status: c_int,
    cat: *const c_char,
    msg: *const c_char,
) {
    let s = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: env is the &Sink given at instantiation.
    let sink = unsafe { &*(env as *const Sink) };
    sink.0.lock().unwrap().push(Msg {
        status,
        instance: s(name),
        category: s(cat),
        text: s(msg).replace("%%", "%"),
    });
}

/// An instance.
pub struct Inst<'a> {
    pub fmu: &'a Fmu,
    pub c: Fmi2Component,
    pub sink: Box<Sink>,
    _callbacks: Box<Fmi2CallbackFunctions>,
}

// SAFETY: an instance is used by one thread at a time (FMI rule); the FMU has no global state.
unsafe impl Send for Inst<'_> {}

pub const OK: i32 = 0;
pub const DISCARD: i32 = 2;
pub const ERROR: i32 = 3;

impl Inst<'_> {
    pub fn setup(&self, t0: f64) -> i32 {
        unsafe { (self.fmu.setup_experiment)(self.c, 0, 0.0, t0, 0, 0.0) }
    }
    pub fn enter_init(&self) -> i32 {
        unsafe { (self.fmu.enter_init)(self.c) }
    }
    pub fn exit_init(&self) -> i32 {
        unsafe { (self.fmu.exit_init)(self.c) }
    }
    pub fn reset(&self) -> i32 {
        unsafe { (self.fmu.reset)(self.c) }
    }
    pub fn terminate(&self) -> i32 {
        unsafe { (self.fmu.terminate)(self.c) }
    }
    pub fn set_real(&self, vr: &[u32], v: &[f64]) -> i32 {
        assert_eq!(vr.len(), v.len());
        unsafe { (self.fmu.set_real)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn get_real(&self, vr: &[u32]) -> (i32, Vec<f64>) {
        let mut v = vec![f64::NAN; vr.len()];
        let s = unsafe { (self.fmu.get_real)(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        (s, v)
    }
    pub fn set_integer(&self, vr: &[u32], v: &[i32]) -> i32 {
        unsafe { (self.fmu.set_integer)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn get_integer(&self, vr: &[u32]) -> (i32, Vec<i32>) {
        let mut v = vec![0; vr.len()];
        let s = unsafe { (self.fmu.get_integer)(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        (s, v)
    }
    pub fn set_string(&self, vr: u32, v: &str) -> i32 {
        let s = CString::new(v).unwrap();
        let p = [s.as_ptr()];
        unsafe { (self.fmu.set_string)(self.c, &vr, 1, p.as_ptr()) }
    }
    pub fn get_string(&self, vr: u32) -> (i32, String) {
        let mut p: Fmi2String = std::ptr::null();
        let s = unsafe { (self.fmu.get_string)(self.c, &vr, 1, &mut p) };
        (
            s,
            if p.is_null() {
                String::new()
            } else {
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            },
        )
    }
    pub fn do_step(&self, t: f64, h: f64) -> i32 {
        unsafe { (self.fmu.do_step)(self.c, t, h, 1) }
    }
    pub fn get_state(&self) -> (i32, Fmi2FmuState) {
        let mut s: Fmi2FmuState = std::ptr::null_mut();
        let r = unsafe { (self.fmu.get_state)(self.c, &mut s) };
        (r, s)
    }
    pub fn set_state(&self, s: Fmi2FmuState) -> i32 {
        unsafe { (self.fmu.set_state)(self.c, s) }
    }
    pub fn free_state(&self, mut s: Fmi2FmuState) -> i32 {
        unsafe { (self.fmu.free_state)(self.c, &mut s) }
    }
    pub fn serialize(&self, s: Fmi2FmuState) -> (i32, Vec<u8>) {
        let mut n = 0usize;
        let r = unsafe { (self.fmu.state_size)(self.c, s, &mut n) };
        if r != OK {
            return (r, vec![]);
        }
        let mut buf = vec![0u8; n];
        let r = unsafe { (self.fmu.serialize)(self.c, s, buf.as_mut_ptr() as *mut c_char, n) };
        (r, buf)
    }
    pub fn deserialize(&self, b: &[u8]) -> (i32, Fmi2FmuState) {
        let mut s: Fmi2FmuState = std::ptr::null_mut();
        let r = unsafe { (self.fmu.deserialize)(self.c, b.as_ptr() as *const c_char, b.len(), &mut s) };
        (r, s)
    }
    pub fn last_successful_time(&self) -> (i32, f64) {
        let mut t = f64::NAN;
        let r = unsafe { (self.fmu.get_real_status)(self.c, FMI2_LAST_SUCCESSFUL_TIME, &mut t) };
        (r, t)
    }
    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> i32 {
        let c: Vec<CString> = categories.iter().map(|s| CString::new(*s).unwrap()).collect();
        let p: Vec<*const c_char> = c.iter().map(|s| s.as_ptr()).collect();
        unsafe { (self.fmu.set_debug_logging)(self.c, on as c_int, p.len(), p.as_ptr()) }
    }
    /// Messages logged so far (and clear).
    pub fn messages(&self) -> Vec<Msg> {
        self.sink.take()
    }
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        unsafe { (self.fmu.free_instance)(self.c) }
    }
}

/// Assert two histories are identical, bit for bit, reporting the first difference only.
#[track_caller]
pub fn assert_same(a: &[Vec<f64>], b: &[Vec<f64>], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    for (i, (ra, rb)) in a.iter().zip(b).enumerate() {
        for (c, (x, y)) in ra.iter().zip(rb).enumerate() {
            assert!(
                x.to_bits() == y.to_bits(),
                "{what}: first difference at row {i}, column {c}: {x:e} vs {y:e}"
            );
        }
    }
}
