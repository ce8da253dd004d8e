//! # fmi2-export — one FMI 2.0 export layer (co-simulation and model exchange) for every model,
//! and the parts the FMI 3.0 layer (`fmi3-export`) shares with it
//!
//! In the manner of the Modelica Reference FMUs, the FMI plumbing lives here once and each
//! FMU crate only declares its variables and its step:
//!
//! - [`groups!`] declares the variable table (names, types, causality, variability, units,
//!   start values, ranges, descriptions, dependencies) — the single source of truth from
//!   which the value store, the checks of every fmi2Set/Get, `modelDescription.xml`
//!   ([`xml::model_description`]) and `documentation/index.html` are derived;
//! - [`Model`] is the trait a model implements: `prepare` (validate parameters, initial
//!   outputs), `do_step`, `terminate`, `save`/`load` of its dynamic state;
//! - [`export_fmu!`] exports the 44 FMI 2.0 functions, unmangled, for one model: the state
//!   machine of the standard (a call in a forbidden state returns fmi2Error and logs the call
//!   and the state), fmi2Reset, logging through the master's callback with categories
//!   honoured by fmi2SetDebugLogging, GUID check in fmi2Instantiate, fmi2Get/SetFMUstate and
//!   (de)serialization, variable communication step sizes, and a `catch_unwind` around every
//!   entry point.
//!
//! Shared with FMI 3.0: the table ([`variables`]), the values ([`store`]), the model trait
//! ([`model`]), the instance's work without its state machine ([`common::Core`]), the
//! snapshots' byte format ([`snapshot`]), the logger ([`logger`]), the guard of every C entry
//! point ([`guard`]) and the pieces of the XML rendering ([`xml`]).
//!
//! FMI 2.0 value references are 1-based scalar indices in declaration order.

pub mod abi;
pub mod common;
pub mod ffi;
pub mod guard;
pub mod instance;
pub mod logger;
pub mod model;
pub mod snapshot;
pub mod states;
pub mod store;
pub mod variables;
pub mod xml;

pub use common::{Core, Interface, MeVector, Reads, Snapshot, Status};
pub use instance::{Instance, State};
pub use logger::{Level, Logger};
pub use model::{EventInfo, Model, ModelExchangeInfo, ModelInfo, Terminal};
pub use snapshot::{Reader, Writer};
pub use store::{Layout, Store};
pub use variables::{
    Causality, Dep, EnumType, Group, GroupId, Initial, Start, VarType, Variability,
};
