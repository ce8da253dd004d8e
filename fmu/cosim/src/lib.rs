//! # puma-cosim — a co-simulation master for PumaPlant.fmu and PumaController.fmu
//!
//! Two ways to run the same closed loop, with the same parameters, the same schedule and
//! the same CSV columns:
//!
//! - [`fmu`]: a co-simulation master on the [`fmi`] crate (FMI 2.0 import). It loads both
//!   `.fmu` archives, sets parameters by name, initializes both FMUs, couples the plant's
//!   outputs `q`, `qd` to the controller's inputs and the controller's output `tau` to the
//!   plant's input, and steps both with a fixed communication step;
//! - [`native`]: the same scenario without FMUs: the `puma-plant` and `puma-controller`
//!   crates are linked as Rust libraries, the parameters are applied through their
//!   `fmi2-export` variable tables (so names, ranges and validation are those of the FMUs),
//!   and the built [`puma::plant::Plant`] and [`puma::control::Controller`] run in
//!   [`puma::closed_loop::run`].
//!
//! The schedule (see [`puma::closed_loop`]): at every communication point t_k = k·h,
//! k = 0 … N, the master reads q, q̇ from the plant into the controller, reads τ from the
//! controller into the plant, records one row, then (for k < N) steps both FMUs from t_k
//! by h. The controller's `tau` never depends directly on its inputs (a one-step
//! computational delay), so this Gauss–Seidel order gives the same run as any other.
//!
//! Parameters are given as `NAME=VALUE` ([`Assignment`]) and checked against the model's
//! variable table ([`VariableTable`]): Real, Integer, Boolean, String and Enumeration
//! variables (an enumeration takes the item name or its number), array elements as
//! `Kp[2]=…`, and a whole array as `Kp=1,2,3,4,5,6` (or one value for every element).
//!
//! ```no_run
//! use puma_cosim::{Assignment, Experiment, fmu::Master, output::Recorder};
//! let exp = Experiment::new(6.0, 1e-3)?;
//! let plant = vec![Assignment::parse("fault.kind=constant")?];
//! let controller = vec![Assignment::parse("mode=hybrid")?];
//! let mut master = Master::load("target/fmu/PumaPlant.fmu", "target/fmu/PumaController.fmu")?;
//! let mut rec = Recorder::default();
//! master.run(&exp, &plant, &controller, |row| {
//!     rec.push(row);
//!     Ok(())
//! })?;
//! # Ok::<(), anyhow::Error>(())
//! ```
#![warn(missing_docs)]

pub mod assign;
pub mod batch;
pub mod experiment;
#[cfg(feature = "fmi")]
pub mod fmu;
#[cfg(feature = "fmi")]
pub mod measure;
pub mod messages;
#[cfg(feature = "fmi")]
pub mod native;
pub mod output;
pub mod points;
#[cfg(feature = "fmi")]
pub mod prefix;
pub mod reference;
pub mod table;
pub mod wiring;

pub use assign::{Assignment, Value};
pub use experiment::Experiment;
pub use output::{Column, ColumnKind};
pub use table::{Causality, Kind, Variable, VariableTable};

/// Names of the two instances, also the column prefixes of the CSV and the instance names
/// the FMUs log under.
pub const PLANT: &str = "plant";
/// See [`PLANT`].
pub const CONTROLLER: &str = "controller";

/// The hint every "FMU missing" error carries.
pub const BUILD_HINT: &str = "build the FMUs with `bash fmu/build.sh` from the workspace root (it writes target/fmu/PumaPlant.fmu and target/fmu/PumaController.fmu)";
