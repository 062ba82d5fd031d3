//! The shell with a test model, through the same generic entry points the exported C functions
//! call: panics become logged errors, the state machine holds, the XML matches the table.

use fmi2_shell::api;
use fmi2_shell::ffi::*;
use fmi2_shell::ser::Reader;
use fmi2_shell::{Env, Model, ModelInfo, StepFailure, Values, Var};
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::sync::Mutex;

static VARS: &[Var] = &[
    Var::real_input(
        "u",
        "",
        0.0,
        "input; u > 100 panics inside the model, u < 0 is discarded",
    ),
    Var::real_output("y", "", "running sum of u·h"),
];
static INFO: ModelInfo = ModelInfo {
    model_name: "T",
    model_identifier: "T",
    description: "test",
    author: "",
    version: "1",
    license: "",
    generation_tool: "test",
    units: &[],
    default_experiment: (0.0, 1.0, 0.1),
};

#[derive(Clone, Default)]
struct T {
    sum: f64,
}

impl Model for T {
    fn info() -> &'static ModelInfo {
        &INFO
    }
    fn variables() -> &'static [Var] {
        VARS
    }
    fn new() -> Self {
        Self::default()
    }
    fn initialize(&mut self, v: &mut Values, _: &Env) -> Result<(), String> {
        v.real[1] = self.sum;
        Ok(())
    }
    fn step(&mut self, v: &mut Values, _: f64, h: f64, _: &Env) -> Result<(), StepFailure> {
        let u = v.real[0];
        if u > 100.0 {
            panic!("deliberate test panic, u = {u}");
        }
        if u < 0.0 {
            return Err(StepFailure::Discard(format!("u = {u} < 0")));
        }
        self.sum += u * h;
        v.real[1] = self.sum;
        Ok(())
    }
    fn write_state(&self, out: &mut Vec<u8>) {
        use fmi2_shell::ser::Put;
        out.put_f64(self.sum);
    }
    fn read_state(&mut self, r: &mut Reader, _: &Values, _: &Env) -> Result<(), String> {
        self.sum = r.f64()?;
        Ok(())
    }
}

static LOG: Mutex<Vec<(i32, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn logger(_: *mut c_void, _: *const c_char, status: c_int, _: *const c_char, msg: *const c_char) {
    LOG.lock()
        .unwrap()
        .push((status, unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned()));
}

fn instance() -> Fmi2Component {
    let cb = Box::leak(Box::new(Fmi2CallbackFunctions {
        // SAFETY: see fmu/tests/support: the five fixed arguments are passed the same way.
        logger: Some(unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
                unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...),
            >(logger)
        }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }));
    let guid = CString::new(fmi2_shell::xml::guid::<T>()).unwrap();
    let c = unsafe {
        api::instantiate::<T>(
            c"t".as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            c"file:///tmp".as_ptr(),
            cb,
            0,
            1,
        )
    };
    assert!(!c.is_null());
    c
}

fn set_u(c: Fmi2Component, u: f64) -> Fmi2Status {
    unsafe { api::set_real::<T>(c, [0u32].as_ptr(), 1, [u].as_ptr()) }
}

fn y(c: Fmi2Component) -> f64 {
    let mut v = [f64::NAN];
    assert_eq!(
        unsafe { api::get_real::<T>(c, [1u32].as_ptr(), 1, v.as_mut_ptr()) },
        Fmi2Status::Ok
    );
    v[0]
}

fn logged(text: &str) -> bool {
    LOG.lock().unwrap().iter().any(|(_, m)| m.contains(text))
}

#[test]
fn a_panic_in_the_model_is_a_logged_error_and_reset_recovers() {
    let c = instance();
    unsafe {
        assert_eq!(api::setup_experiment::<T>(c, 0, 0.0, 0.0, 0, 0.0), Fmi2Status::Ok);
        assert_eq!(api::enter_initialization_mode::<T>(c), Fmi2Status::Ok);
        assert_eq!(api::exit_initialization_mode::<T>(c), Fmi2Status::Ok);
        set_u(c, 1.0);
        assert_eq!(api::do_step::<T>(c, 0.0, 0.5, 1), Fmi2Status::Ok);
        assert_eq!(y(c), 0.5);
        set_u(c, 1000.0);
        assert_eq!(api::do_step::<T>(c, 0.5, 0.5, 1), Fmi2Status::Error);
        assert!(logged("caught panic: deliberate test panic"));
        // error state: stepping and setting refused, getters allowed, reset recovers
        assert_eq!(api::do_step::<T>(c, 0.5, 0.5, 1), Fmi2Status::Error);
        assert_eq!(set_u(c, 1.0), Fmi2Status::Error);
        assert_eq!(y(c), 0.5);
        assert_eq!(api::reset::<T>(c), Fmi2Status::Ok);
        assert_eq!(api::enter_initialization_mode::<T>(c), Fmi2Status::Ok);
        assert_eq!(api::exit_initialization_mode::<T>(c), Fmi2Status::Ok);
        set_u(c, 2.0);
        assert_eq!(api::do_step::<T>(c, 0.0, 0.25, 1), Fmi2Status::Ok);
        assert_eq!(y(c), 0.5);
        // discard: state unchanged, last successful time, terminated status false
        set_u(c, -1.0);
        assert_eq!(api::do_step::<T>(c, 0.25, 0.25, 1), Fmi2Status::Discard);
        let mut t = f64::NAN;
        assert_eq!(
            api::get_real_status::<T>(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t),
            Fmi2Status::Ok
        );
        assert_eq!(t, 0.25);
        let mut b = 7;
        assert_eq!(api::get_boolean_status::<T>(c, FMI2_TERMINATED, &mut b), Fmi2Status::Ok);
        assert_eq!(b, FMI2_FALSE);
        assert_eq!(y(c), 0.5);
        assert_eq!(api::terminate::<T>(c), Fmi2Status::Ok);
        assert_eq!(api::do_step::<T>(c, 0.25, 0.25, 1), Fmi2Status::Error);
        api::free_instance::<T>(c);
    }
}

#[test]
fn state_masks_follow_fmi_2() {
    let c = instance();
    unsafe {
        // getters are not allowed before initialization mode; setting an output never
        let mut v = [0.0];
        assert_eq!(
            api::get_real::<T>(c, [1u32].as_ptr(), 1, v.as_mut_ptr()),
            Fmi2Status::Error
        );
        assert!(logged(
            "fmi2GetReal: illegal call sequence: not allowed in state 'instantiated'"
        ));
        assert_eq!(api::reset::<T>(c), Fmi2Status::Ok);
        assert_eq!(api::exit_initialization_mode::<T>(c), Fmi2Status::Error);
        assert_eq!(api::reset::<T>(c), Fmi2Status::Ok);
        assert_eq!(
            api::set_real::<T>(c, [1u32].as_ptr(), 1, [1.0].as_ptr()),
            Fmi2Status::Error
        );
        assert!(logged("y has causality output"));
        assert_eq!(api::reset::<T>(c), Fmi2Status::Ok);
        assert_eq!(api::enter_initialization_mode::<T>(c), Fmi2Status::Ok);
        assert_eq!(
            api::setup_experiment::<T>(c, 0, 0.0, 0.0, 0, 0.0),
            Fmi2Status::Error,
            "setup after enter"
        );
        api::free_instance::<T>(c);
        // NULL and foreign pointers
        assert_eq!(api::do_step::<T>(std::ptr::null_mut(), 0.0, 1.0, 1), Fmi2Status::Error);
        let mut junk = [0u64; 64];
        assert_eq!(
            api::do_step::<T>(junk.as_mut_ptr() as *mut c_void, 0.0, 1.0, 1),
            Fmi2Status::Error
        );
        api::free_instance::<T>(std::ptr::null_mut());
    }
}

#[test]
fn description_comes_from_the_table() {
    let xml = fmi2_shell::xml::model_description::<T>("2020-01-01T00:00:00Z");
    assert!(xml.contains("<ScalarVariable name=\"u\" valueReference=\"0\""));
    assert!(xml.contains("name=\"y\" valueReference=\"1\"") && xml.contains("initial=\"calculated\""));
    assert!(xml.contains("<Outputs>\n      <Unknown index=\"2\"/>"));
    assert!(xml.contains("<InitialUnknowns>\n      <Unknown index=\"2\"/>"));
    assert!(xml.contains(&fmi2_shell::xml::guid::<T>()));
    assert_eq!(fmi2_shell::xml::guid::<T>(), fmi2_shell::xml::guid::<T>());
}
