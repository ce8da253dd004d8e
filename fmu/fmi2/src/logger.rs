//! Logging through the master's callback (FMI 2.0's or FMI 3.0's), with the categories of
//! modelDescription.xml.

use std::ffi::{CString, c_char, c_uint, c_void};

use crate::ffi::*;

/// FMI 3.0's fmi3LogMessageCallback (not variadic, no instance name).
pub type LogMessageCallback = Option<
    unsafe extern "C" fn(
        env: *mut c_void,
        status: c_uint,
        category: *const c_char,
        message: *const c_char,
    ),
>;

/// The master's callback of either standard.
#[derive(Debug, Clone, Copy)]
enum Callback {
    Fmi2(fmi2CallbackLogger),
    Fmi3(LogMessageCallback),
}

impl Callback {
    fn is_some(self) -> bool {
        match self {
            Callback::Fmi2(c) => c.is_some(),
            Callback::Fmi3(c) => c.is_some(),
        }
    }
}

/// Categories every FMU of this layer has; models add their own after these.
pub const STANDARD_CATEGORIES: &[(&str, &str)] = &[
    (
        "logStatusError",
        "Errors: invalid calls, invalid parameters, failed steps (on by default)",
    ),
    ("logStatusWarning", "Warnings (on by default)"),
    (
        "logFmiCall",
        "Every FMI function call with its arguments (debug logging)",
    ),
    (
        "logEvents",
        "Events of the model: fault onset and end, saturation, limits (debug logging)",
    ),
];

/// Severity of a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Informational (debug logging).
    Info,
    /// A warning.
    Warning,
    /// An error.
    Error,
    /// A fatal error.
    Fatal,
}

/// The master's logger plus the category switches of fmi2SetDebugLogging /
/// fmi3SetDebugLogging.
#[derive(Debug, Clone)]
pub struct Logger {
    callback: Callback,
    env: fmi2ComponentEnvironment,
    instance: CString,
    categories: Vec<(&'static str, bool)>,
    /// Whether any category besides the status ones is on: when none is, the debug
    /// categories the steps ask about ([`Logger::wants`]) are answered without comparing
    /// names.
    debug_on: bool,
}

/// The categories always on: FMI 2.0 reports errors and warnings whatever loggingOn says;
/// FMI 3.0 allows only error conditions when loggingOn is false.
#[inline]
fn is_status(callback: Callback, category: &str) -> bool {
    category == "logStatusError"
        || (category == "logStatusWarning" && matches!(callback, Callback::Fmi2(_)))
}

// The environment pointer is only handed back to the master's callback.
unsafe impl Send for Logger {}

impl Logger {
    /// A logger for an instance; `model_categories` come after the standard ones.
    pub fn new(
        callback: fmi2CallbackLogger,
        env: fmi2ComponentEnvironment,
        instance: &str,
        debug: bool,
        model_categories: &'static [(&'static str, &'static str)],
    ) -> Logger {
        Logger::with(
            Callback::Fmi2(callback),
            env,
            instance,
            debug,
            model_categories,
        )
    }

    /// A logger for an FMI 3.0 instance: errors are always reported, every other category
    /// follows loggingOn and fmi3SetDebugLogging.
    pub fn fmi3(
        callback: LogMessageCallback,
        env: *mut c_void,
        instance: &str,
        debug: bool,
        model_categories: &'static [(&'static str, &'static str)],
    ) -> Logger {
        Logger::with(
            Callback::Fmi3(callback),
            env,
            instance,
            debug,
            model_categories,
        )
    }

    fn with(
        callback: Callback,
        env: *mut c_void,
        instance: &str,
        debug: bool,
        model_categories: &'static [(&'static str, &'static str)],
    ) -> Logger {
        // The status categories are always on; debug categories follow loggingOn.
        let categories = STANDARD_CATEGORIES
            .iter()
            .chain(model_categories)
            .map(|(n, _)| (*n, debug || is_status(callback, n)))
            .collect();
        let mut logger = Logger {
            callback,
            env,
            instance: CString::new(instance.replace('\0', "")).unwrap_or_default(),
            categories,
            debug_on: false,
        };
        logger.update_debug_on();
        logger
    }

    /// A logger that discards everything (for tests).
    pub fn silent() -> Logger {
        Logger::new(None, core::ptr::null_mut(), "silent", false, &[])
    }

    /// The instance name.
    pub fn instance_name(&self) -> &str {
        self.instance.to_str().unwrap_or("")
    }

    /// fmi2SetDebugLogging, fmi3SetDebugLogging: `names` empty switches every debug
    /// category (the status categories stay on unless named); unknown names are an error and
    /// change nothing.
    pub fn configure(&mut self, on: bool, names: &[String]) -> Result<(), String> {
        let callback = self.callback;
        if names.is_empty() {
            for c in &mut self.categories {
                c.1 = on || is_status(callback, c.0);
            }
            self.update_debug_on();
            return Ok(());
        }
        if let Some(bad) = names
            .iter()
            .find(|n| !self.categories.iter().any(|c| c.0 == n.as_str()))
        {
            let known: Vec<_> = self.categories.iter().map(|c| c.0).collect();
            return Err(format!(
                "unknown log category {bad:?}; known: {}",
                known.join(", ")
            ));
        }
        for c in &mut self.categories {
            if names.iter().any(|n| n == c.0) {
                c.1 = on;
            }
        }
        self.update_debug_on();
        Ok(())
    }

    fn update_debug_on(&mut self) {
        let callback = self.callback;
        self.debug_on = self
            .categories
            .iter()
            .any(|c| c.1 && !is_status(callback, c.0));
    }

    #[inline]
    fn enabled(&self, category: &str) -> bool {
        if !self.debug_on && !is_status(self.callback, category) {
            return false;
        }
        self.categories.iter().any(|c| c.0 == category && c.1)
    }

    /// Whether debug messages of a category would be delivered (to skip formatting).
    #[inline]
    pub fn wants(&self, category: &str) -> bool {
        self.callback.is_some() && self.enabled(category)
    }

    /// Sends a message if its category is enabled.
    pub fn log(&self, level: Level, category: &str, message: &str) {
        if !self.callback.is_some() || !self.enabled(category) {
            return;
        }
        let status = match level {
            Level::Info => fmi2OK,
            Level::Warning => fmi2Warning,
            Level::Error => fmi2Error,
            Level::Fatal => fmi2Fatal,
        };
        let cat = CString::new(category).unwrap_or_default();
        let msg = CString::new(message.replace('\0', " ")).unwrap_or_default();
        match self.callback {
            // "%s" keeps a '%' in the message from being read as a format directive.
            Callback::Fmi2(Some(cb)) => unsafe {
                cb(
                    self.env,
                    self.instance.as_ptr(),
                    status,
                    cat.as_ptr(),
                    c"%s".as_ptr(),
                    msg.as_ptr(),
                )
            },
            Callback::Fmi3(Some(cb)) => unsafe { cb(self.env, status, cat.as_ptr(), msg.as_ptr()) },
            _ => {}
        }
    }

    /// An error (category logStatusError).
    pub fn error(&self, message: &str) {
        self.log(Level::Error, "logStatusError", message);
    }
    /// A warning (category logStatusWarning).
    pub fn warning(&self, message: &str) {
        self.log(Level::Warning, "logStatusWarning", message);
    }
    /// A model event (category logEvents, debug).
    pub fn event(&self, message: &str) {
        self.log(Level::Info, "logEvents", message);
    }
}
