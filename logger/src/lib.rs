//! # puma-logger — the Rerun sidecar of the PUMA FMUs
//!
//! The FMUs stay small: with their `telemetry` parameter set they stream their outputs to
//! this sidecar (protocol: [`puma_telemetry::protocol`]), which writes one Rerun recording
//! (.rrd) and/or feeds a live viewer:
//!
//! - [`serve`]: the TCP server, one thread per producer, all into one [`record::Recorder`];
//! - [`record`]: hellos and frames into entities on the `sim_time` timeline (scalar columns
//!   per quantity, [`series`]; the 3D arm with the PUMA 560's meshes, [`meshes`]; the poles,
//!   events, parameters), and the default layout ([`layout`], written by [`blueprint`]);
//! - [`import`]: a result CSV into the same recording;
//! - [`inprocess`]: both FMU models driven in-process (benchmarks, tests).
#![warn(missing_docs)]

pub mod blueprint;
pub mod import;
pub mod inprocess;
pub mod layout;
pub mod meshes;
pub mod record;
pub mod rr;
pub mod series;
pub mod serve;

pub use record::{RecordError, RecordOptions, Recorder, Sinks};
