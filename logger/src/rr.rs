//! The parts of Rerun's SDK the sidecar uses, under one name (`crate::rr::…` reads as
//! `rerun::…` in Rerun's own examples).
//!
//! The sidecar depends on `re_sdk` and `re_sdk_types` 0.36.3, the two crates the `rerun`
//! facade re-exports for logging, not on `rerun` itself: its mandatory dependencies (the
//! redap/OAuth client with its TLS stack and aws-lc, the dataframe engine) are never used
//! here and were a fifth of the crates to build.

pub use re_sdk::log::TimeColumn;
pub use re_sdk::*;
pub use re_sdk_types::archetypes::*;
pub use re_sdk_types::components::{self, Color, Radius, TextLogLevel};

/// Helpers of the external crates (`re_uri` for the viewer's gRPC address).
pub mod external {
    pub use re_sdk::external::re_uri;
}
