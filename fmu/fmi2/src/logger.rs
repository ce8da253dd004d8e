//! Logging through the master's callback, with the categories of modelDescription.xml.

use std::ffi::CString;

use crate::ffi::*;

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

/// The master's logger plus the category switches of fmi2SetDebugLogging.
#[derive(Debug, Clone)]
pub struct Logger {
    callback: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    instance: CString,
    categories: Vec<(&'static str, bool)>,
}

fn is_status(category: &str) -> bool {
    category == "logStatusError" || category == "logStatusWarning"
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
        // Errors and warnings are always reported; debug categories follow loggingOn.
        let categories = STANDARD_CATEGORIES
            .iter()
            .chain(model_categories)
            .map(|(n, _)| (*n, debug || is_status(n)))
            .collect();
        Logger {
            callback,
            env,
            instance: CString::new(instance.replace('\0', "")).unwrap_or_default(),
            categories,
        }
    }

    /// A logger that discards everything (for tests).
    pub fn silent() -> Logger {
        Logger::new(None, core::ptr::null_mut(), "silent", false, &[])
    }

    /// The instance name.
    pub fn instance_name(&self) -> &str {
        self.instance.to_str().unwrap_or("")
    }

    /// fmi2SetDebugLogging: `names` empty switches every debug category (errors and
    /// warnings stay on unless named); unknown names are an error and change nothing.
    pub fn configure(&mut self, on: bool, names: &[String]) -> Result<(), String> {
        if names.is_empty() {
            for c in &mut self.categories {
                c.1 = on || is_status(c.0);
            }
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
        Ok(())
    }

    fn enabled(&self, category: &str) -> bool {
        self.categories.iter().any(|c| c.0 == category && c.1)
    }

    /// Whether debug messages of a category would be delivered (to skip formatting).
    pub fn wants(&self, category: &str) -> bool {
        self.callback.is_some() && self.enabled(category)
    }

    /// Sends a message if its category is enabled.
    pub fn log(&self, level: Level, category: &str, message: &str) {
        let Some(cb) = self.callback else { return };
        if !self.enabled(category) {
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
        // "%s" keeps a '%' in the message from being read as a format directive.
        unsafe {
            cb(
                self.env,
                self.instance.as_ptr(),
                status,
                cat.as_ptr(),
                c"%s".as_ptr(),
                msg.as_ptr(),
            )
        };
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
