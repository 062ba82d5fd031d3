//! Logging through the master's callback only, filtered by `loggingOn` and the declared log
//! categories.

use crate::ffi::{Fmi2CallbackFunctions, Fmi2Status};
use std::ffi::{CString, c_char, c_int, c_void};

/// The log categories declared in `modelDescription.xml` (name, description).
pub const CATEGORIES: [(&str, &str); 5] = [
    (
        "logEvents",
        "Initialization, parameter set loading, surface switches and other events (off unless loggingOn)",
    ),
    ("logStatusWarning", "Messages with status Warning"),
    (
        "logStatusDiscard",
        "Messages with status Discard: a rejected communication step",
    ),
    (
        "logStatusError",
        "Messages with status Error: illegal calls, invalid arguments, parameter errors",
    ),
    ("logAll", "All of the above"),
];

/// Index of a category in [`CATEGORIES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// `logEvents`.
    Events = 0,
    /// `logStatusWarning`.
    Warning = 1,
    /// `logStatusDiscard`.
    Discard = 2,
    /// `logStatusError`.
    Error = 3,
}

impl Category {
    /// The category a status is reported under.
    pub fn of(status: Fmi2Status) -> Self {
        match status {
            Fmi2Status::Ok | Fmi2Status::Pending => Self::Events,
            Fmi2Status::Warning => Self::Warning,
            Fmi2Status::Discard => Self::Discard,
            Fmi2Status::Error | Fmi2Status::Fatal => Self::Error,
        }
    }

    fn name(self) -> &'static std::ffi::CStr {
        match self {
            Self::Events => c"logEvents",
            Self::Warning => c"logStatusWarning",
            Self::Discard => c"logStatusDiscard",
            Self::Error => c"logStatusError",
        }
    }
}

/// A logger taking the message as plain text: `void log(environment, status, category, message)`
/// (FMI 3.0's `fmi3LogMessageCallback`; the status is passed as an `int`, whose values 0..4
/// are the same in both standards).
pub type PlainLogger = Option<unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char)>;

/// Where log messages go.
#[derive(Debug, Clone, Copy)]
pub enum Sink {
    /// FMI 2.0: the master's callbacks; the logger is variadic and reads the message as a
    /// printf format (so '%' is escaped).
    Fmi2(Fmi2CallbackFunctions),
    /// A plain-text logger and its environment pointer (FMI 3.0); the instance name is not
    /// passed, the environment identifies the instance to the importer.
    Plain {
        /// The callback.
        callback: PlainLogger,
        /// The importer's `instanceEnvironment`.
        environment: *mut c_void,
    },
}

/// The master's logger and what it wants to hear.
///
/// Defaults: events are logged when `loggingOn` is true; warnings, discards and errors are
/// always logged (so that a master learns why a call failed) unless `fmi2SetDebugLogging`
/// switches their category off.
#[derive(Debug, Clone)]
pub struct Logger {
    sink: Sink,
    instance_name: CString,
    enabled: [bool; 4],
}

impl Logger {
    /// A logger for an instance of an FMI 2.0 FMU.
    pub fn new(callbacks: Fmi2CallbackFunctions, instance_name: CString, logging_on: bool) -> Self {
        Self::with_sink(Sink::Fmi2(callbacks), instance_name, logging_on)
    }

    /// A logger for an instance, writing to `sink`.
    pub fn with_sink(sink: Sink, instance_name: CString, logging_on: bool) -> Self {
        Self {
            sink,
            instance_name,
            enabled: [logging_on, true, true, true],
        }
    }

    /// The instance name.
    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    /// `fmi2SetDebugLogging`: with no categories, all are set to `on`; otherwise the named ones
    /// (`logAll` names all). Returns the unknown category name, if any.
    pub fn set(&mut self, on: bool, categories: &[String]) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled = [on; 4];
            return Ok(());
        }
        for c in categories {
            match c.as_str() {
                "logEvents" => self.enabled[0] = on,
                "logStatusWarning" => self.enabled[1] = on,
                "logStatusDiscard" => self.enabled[2] = on,
                "logStatusError" => self.enabled[3] = on,
                "logAll" => self.enabled = [on; 4],
                other => return Err(other.to_string()),
            }
        }
        Ok(())
    }

    /// Whether messages of this status would reach the master.
    pub fn enabled(&self, status: Fmi2Status) -> bool {
        self.enabled[Category::of(status) as usize]
    }

    /// Send a message to the master (if its category is on).
    pub fn log(&self, status: Fmi2Status, message: &str) {
        if !self.enabled(status) {
            return;
        }
        let category = Category::of(status).name();
        match self.sink {
            Sink::Fmi2(callbacks) => {
                let Some(logger) = callbacks.logger else { return };
                // The message is a printf format for the master: escape '%' and drop NULs.
                let text = message.replace('\0', " ").replace('%', "%%");
                let Ok(text) = CString::new(text) else { return };
                // SAFETY: the logger is the master's callback with the FMI signature; every
                // string passed is a valid NUL-terminated C string that outlives the call, and
                // the format has no conversion specifications (all '%' are escaped), so no
                // variadic arguments are read.
                unsafe {
                    logger(
                        callbacks.component_environment,
                        self.instance_name.as_ptr(),
                        status as c_int,
                        category.as_ptr(),
                        text.as_ptr(),
                    );
                }
            }
            Sink::Plain { callback, environment } => {
                let Some(logger) = callback else { return };
                let Ok(text) = CString::new(message.replace('\0', " ")) else {
                    return;
                };
                // SAFETY: the importer's callback with the plain signature; the strings are
                // valid NUL-terminated C strings that outlive the call.
                unsafe { logger(environment, status as c_int, category.as_ptr(), text.as_ptr()) };
            }
        }
    }
}
