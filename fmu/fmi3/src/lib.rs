//! # fmi3-export — one FMI 3.0 export layer (model exchange, co-simulation with event mode
//! and early return) for every model of `fmi2-export`
//!
//! The same variable table, values, model trait, snapshots and logger as the FMI 2.0 layer
//! (`fmi2-export`, whose [`Core`](fmi2_export::Core) does the work both standards share);
//! here only what FMI 3.0 does differently:
//!
//! - [`view`]: one value reference per variable (arrays with `<Dimension>`), FMI 3.0's
//!   types (Enumerations as Int64), `time` at value reference 0 and `event_indicators`;
//! - [`instance`]: the FMI 3.0 state machines (model exchange; co-simulation in step mode or
//!   with event mode, early return at the model's time events); every fmi3Error moves to
//!   Terminated;
//! - [`abi`]: [`export_fmu3!`] exports all 75 functions of `fmi3Functions.h`, each written
//!   once;
//! - [`xml`]: `modelDescription.xml` (FMI 3.0), `terminalsAndIcons.xml`, the documentation;
//! - [`dependencies`]: `<ModelStructure>`'s whole-variable dependencies and the per-element
//!   ones of fmi3GetVariableDependencies, from the table's `Dep` lists.

pub mod abi;
pub mod dependencies;
pub mod ffi;
pub mod instance;
pub mod view;
pub mod xml;

pub use fmi2_export;
pub use instance::{CoSimulationFlags, Instance, State, StepResult};
pub use view::{Ty, Var, View};
