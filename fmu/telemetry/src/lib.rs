//! # puma-telemetry — from the PUMA FMUs to the `puma-logger` sidecar
//!
//! A small, std-only library (no Rerun): the versioned wire format ([`protocol`]), the
//! allocation-free background sender with back-pressure ([`sender`]) and its binding to
//! models of the `fmi2-export` layer ([`fmu`]). The FMUs stay small; the sidecar decodes the
//! same [`protocol`] and writes Rerun recordings; [`discard`] is a receiver that only decodes
//! and acknowledges, for measuring the FMUs' side alone.
#![warn(missing_docs)]

pub mod discard;
pub mod fmu;
pub mod protocol;
mod ring;
pub mod sender;

pub use fmu::Telemetry;
pub use protocol::{Channel, ChannelType, Decoder, Event, Hello, ProtocolError};
pub use sender::{Options, Producer, Report};
