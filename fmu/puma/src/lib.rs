//! # puma — the PUMA 560 core of the fault-tolerant control study
//!
//! A pure-Rust library (no FFI, no I/O) on fixed-size nalgebra types:
//!
//! - [`model`]: the immutable robot model (rtb / Corke–Armstrong parameters, armature,
//!   payload, optional friction, Table 1 limits);
//! - [`kinematics`]: link frames and end-effector pose;
//! - [`dynamics`]: RNEA, mass matrix, gravity and bias torques, forward dynamics — plain
//!   functions of `(model, data, q, v, a)` in the style of Pinocchio;
//! - [`derivatives`]: exact ∂τ/∂q, ∂τ/∂q̇, ∂τ/∂q̈ and the state-space pair (A, B);
//! - [`paper`]: the paper's Appendix 1/2 models, design point and printed gains;
//! - [`eigen`], [`place`]: poles and MIMO pole placement (Kautsky–Nichols–Van Dooren);
//! - [`control`], [`trajectory`], [`fault`]: controllers, polynomial trajectories, faults;
//! - [`integrate`], [`plant`], [`closed_loop`]: RK4, the simulated arm, the closed loop;
//! - [`stops`]: the mechanical stops (rigid inelastic contact: impulses, held dynamics,
//!   release, event indicators), one law for co-simulation and model exchange;
//! - [`hybrid`]: the arm as a hybrid system (stops and the fault window as events) for
//!   model exchange, with exact Jacobians;
//! - [`metrics`]: the metrics of a run and the fault-tolerance criterion.
//!
//! ```
//! use puma::{Model, Data, Vec6, dynamics};
//! let model = Model::puma560();              // rtb Puma560 + 2.5 kg payload
//! let mut data = Data::new(&model);
//! let q = Vec6::repeat(1.0);
//! let g = dynamics::gravity_torque(&model, &mut data, &q);
//! assert!(g[1].abs() > 1.0);                 // the shoulder carries the arm
//! ```
#![warn(missing_docs)]
// Joint-indexed numeric loops read best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod closed_loop;
pub mod control;
pub mod derivatives;
pub mod dynamics;
pub mod eigen;
pub mod error;
pub mod fault;
pub mod hybrid;
pub mod integrate;
pub mod kinematics;
pub mod metrics;
pub mod model;
pub mod paper;
pub mod place;
pub mod plant;
pub mod spatial;
pub mod stops;
pub mod trajectory;

/// 3-vector.
pub type Vec3 = nalgebra::Vector3<f64>;
/// Joint-space 6-vector (and spatial 6-vector).
pub type Vec6 = nalgebra::Vector6<f64>;
/// 3×3 matrix.
pub type Mat3 = nalgebra::Matrix3<f64>;
/// 6×6 matrix.
pub type Mat6 = nalgebra::Matrix6<f64>;
/// 12×12 matrix (state matrix A).
pub type Mat12 = nalgebra::SMatrix<f64, 12, 12>;
/// 12×6 matrix (input matrix B).
pub type Mat12x6 = nalgebra::SMatrix<f64, 12, 6>;

pub use dynamics::Data;
pub use error::{PumaError, Result};
pub use model::{Model, NJ};
