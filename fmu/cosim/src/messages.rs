//! What the FMUs log. The `fmi` crate hands every message of an FMU's logger callback to
//! the [`log`] crate (target = instance name, module path `logger`); the native mode
//! passes the same C callback to the linked models, so both modes see the same messages.
//!
//! [`install`] sets a process-wide logger that prints warnings to stderr at once and keeps
//! errors per instance until the master attaches them to the error of the call that failed
//! ([`take_errors`]).

use std::sync::Mutex;

use log::{Level, LevelFilter, Log, Metadata, Record};

static ERRORS: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());

struct FmuLog;

static LOGGER: FmuLog = FmuLog;

impl Log for FmuLog {
    fn enabled(&self, _: &Metadata) -> bool {
        true
    }

    fn log(&self, record: &Record) {
        // Only the FMU logger callback (fmi-sys) uses module path "logger".
        if record.module_path() != Some("logger") {
            return;
        }
        let instance = record.target();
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
    let errors = take_errors(instance);
    if errors.is_empty() {
        anyhow::anyhow!("{what} on the {instance} returned {status}")
    } else {
        anyhow::anyhow!(
            "{what} on the {instance} returned {status}: {}",
            errors.join("; ")
        )
    }
}
