//! The one error type of the crate: every variant says what was wrong and with which value.

use nalgebra::Complex;

/// Result alias used throughout the crate.
pub type Result<T> = core::result::Result<T, PumaError>;

/// Everything that can be rejected by the core library.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PumaError {
    /// A scalar parameter is NaN or infinite.
    #[error("{name} must be finite, got {value}")]
    NotFinite {
        /// Parameter name, as the user spells it (`payload`, `fault.amplitude`, …).
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A scalar parameter is outside its admissible range.
    #[error("{name} = {value} is out of range: {expected}")]
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// The admissible range, in words (`≥ 0`, `in [1, 6]`, …).
        expected: &'static str,
    },
    /// Two parameters that must be ordered are not (`fault.t_off < fault.t_on`).
    #[error("{name} = {value} must not be less than {other_name} = {other}")]
    Misordered {
        /// The later parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The earlier parameter.
        other_name: &'static str,
        /// Its value.
        other: f64,
    },
    /// A string-valued option that the crate does not know.
    #[error("{name} = {value:?} is not one of {expected}")]
    UnknownOption {
        /// Option name (`fault.kind`, `mode`, …).
        name: &'static str,
        /// The rejected spelling.
        value: String,
        /// The accepted spellings.
        expected: &'static str,
    },
    /// A pole set given to pole placement has the wrong size.
    #[error("pole placement needs {expected} poles, got {got}")]
    PoleCount {
        /// Number of states.
        expected: usize,
        /// Number of poles given.
        got: usize,
    },
    /// A complex pole whose conjugate is missing (or has another multiplicity).
    #[error("pole set is not self-conjugate: {re}{im:+}j has no matching conjugate")]
    NotSelfConjugate {
        /// Real part of the unmatched pole.
        re: f64,
        /// Imaginary part of the unmatched pole.
        im: f64,
    },
    /// A pole repeated more often than the number of independent inputs allows.
    #[error("pole {re}{im:+}j is repeated {multiplicity} times, more than rank(B) = {rank}")]
    Multiplicity {
        /// Real part of the pole.
        re: f64,
        /// Imaginary part of the pole.
        im: f64,
        /// How often it occurs.
        multiplicity: usize,
        /// The rank of the input matrix.
        rank: usize,
    },
    /// (A, B) has a mode that no input can move.
    #[error(
        "(A, B) is not controllable: the mode {re}{im:+}j of A cannot be moved (PBH margin {margin:.3e})"
    )]
    Uncontrollable {
        /// Real part of the uncontrollable eigenvalue of A.
        re: f64,
        /// Imaginary part of the uncontrollable eigenvalue of A.
        im: f64,
        /// Smallest singular value of [A − λI, B] relative to ‖[A, B]‖.
        margin: f64,
    },
    /// The input matrix B does not have full column rank.
    #[error("B has rank {rank} < {columns} columns; remove the dependent inputs")]
    RankDeficientInput {
        /// Numerical rank.
        rank: usize,
        /// Number of columns.
        columns: usize,
    },
    /// A matrix that must be invertible is (numerically) singular.
    #[error("{what} is singular (reciprocal condition {rcond:.3e})")]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Estimated reciprocal condition number.
        rcond: f64,
    },
    /// Pole placement found no well-conditioned eigenvector basis.
    #[error("pole placement failed: achieved pole {achieved} differs from requested {requested}")]
    PlacementFailed {
        /// The pole the closed loop actually has.
        achieved: Complex<f64>,
        /// The pole that was requested.
        requested: Complex<f64>,
    },
}

/// Rejects NaN and infinities with an error naming the parameter.
pub fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(PumaError::NotFinite { name, value })
    }
}
