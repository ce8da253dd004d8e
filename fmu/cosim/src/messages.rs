//! What the FMUs log. The `fmi` crate hands every message of an FMU's logger callback to
//! the [`log`] crate (target = instance name, module path `logger`); the native mode
//! passes the same C callback to the linked models, so both modes see the same messages.
//!
//! The crate's FMI 3.0 callback (module path `fmu`) gives the message's category as its
//! target instead of the instance (it passes no instance environment): those messages are
//! kept under [`FMI3`], the store of every FMI 3.0 instance of the process (a master runs at
//! most one, the controller).
//!
//! [`install`] sets a process-wide logger that prints warnings to stderr at once and keeps
//! errors per instance until the master attaches them to the error of the call that failed
//! ([`take_errors`]).

use std::sync::Mutex;

use log::{Level, LevelFilter, Log, Metadata, Record};

static ERRORS: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());

/// The store of the FMI 3.0 instances' messages ([`take_errors`]`(FMI3)`).
pub const FMI3: &str = "(FMI 3.0)";

struct FmuLog;

static LOGGER: FmuLog = FmuLog;

impl Log for FmuLog {
    fn enabled(&self, _: &Metadata) -> bool {
        true
    }

    fn log(&self, record: &Record) {
        // Only the FMU logger callbacks use module path "logger" (FMI 2.0: target = the
        // instance) and "fmu" (FMI 3.0: target = the category).
        let instance = match record.module_path() {
            Some("logger") => record.target(),
            Some("fmu") => FMI3,
            _ => return,
        };
        match record.level() {
            Level::Error => {
                if let Ok(mut e) = ERRORS.lock() {
                    e.push((instance.to_string(), record.args().to_string()));
                }
            }
            Level::Warn => eprintln!("warning: {instance}: {}", record.args()),
            // Info (debug logging, never switched on here) and Discard messages (Trace).
            _ => eprintln!("{instance}: {}", record.args()),
        }
    }

    fn flush(&self) {}
}

/// Installs the logger (once per process; later calls and an already installed logger of
/// another kind are left alone).
pub fn install() {
    if log::set_logger(&LOGGER).is_ok() {
        log::set_max_level(LevelFilter::Trace);
    }
}

/// The error messages an instance logged since the last call, removed from the store.
pub fn take_errors(instance: &str) -> Vec<String> {
    let Ok(mut all) = ERRORS.lock() else {
        return Vec::new();
    };
    let (mine, rest): (Vec<_>, Vec<_>) = all.drain(..).partition(|(i, _)| i == instance);
    *all = rest;
    mine.into_iter().map(|(_, m)| m).collect()
}

/// Formats a failed call: `what` returned `status`, with the instance's error messages.
pub fn failure(instance: &str, what: &str, status: &str) -> anyhow::Error {
    failure_logged(instance, instance, what, status)
}

/// [`failure`] with the messages kept under `store` (the instance's name, or [`FMI3`]).
pub fn failure_logged(instance: &str, store: &str, what: &str, status: &str) -> anyhow::Error {
    let errors = take_errors(store);
    if errors.is_empty() {
        anyhow::anyhow!("{what} on the {instance} returned {status}")
    } else {
        anyhow::anyhow!(
            "{what} on the {instance} returned {status}: {}",
            errors.join("; ")
        )
    }
}
