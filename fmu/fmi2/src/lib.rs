//! # fmi2-export — one FMI 2.0 export layer (co-simulation and model exchange) for every model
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
//! - [`export_fmu!`] exports the 34 FMI 2.0 common and co-simulation functions, unmangled,
//!   for one model: the state machine of the standard (a call in a forbidden state returns
//!   fmi2Error and logs the call and the state), fmi2Reset, logging through the master's
//!   callback with categories honoured by fmi2SetDebugLogging, GUID check in
//!   fmi2Instantiate, fmi2Get/SetFMUstate and (de)serialization, variable communication
//!   step sizes, and a `catch_unwind` around every entry point.
//!
//! Value references are 1-based scalar indices in declaration order.

pub mod abi;
pub mod ffi;
pub mod instance;
pub mod logger;
pub mod model;
pub mod snapshot;
pub mod store;
pub mod variables;
pub mod xml;

pub use instance::{Instance, Interface, MeVector, State, Status};
pub use logger::{Level, Logger};
pub use model::{EventInfo, Model, ModelExchangeInfo, ModelInfo};
pub use snapshot::{Reader, Writer};
pub use store::{Layout, Store};
pub use variables::{
    Causality, Dep, EnumType, Group, GroupId, Initial, Start, VarType, Variability,
};
