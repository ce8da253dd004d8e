//! Actuator faults (paper §3): lock-in constant, sinusoidal and exponential torques on one
//! joint inside a time window, added to the actuator's torque (eq. 7) or replacing it (a
//! stuck actuator); also loss of effectiveness and a free-swinging joint.
//!
//! Time is the absolute simulation time, as printed in the paper: case 3 is
//! ±40·e^(−0.5 t) for 1.5 ≤ t ≤ 2.5 s, i.e. 18.9 N·m at the onset, not 40.

use crate::Vec6;
use crate::error::{PumaError, Result, finite};
use crate::model::NJ;

/// The shape of the fault torque.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultKind {
    /// No fault.
    None,
    /// f(t) = A (paper case 1, "lock-in").
    Constant,
    /// f(t) = A·sin(ω t) (paper case 2).
    Sine,
    /// f(t) = A·e^(−λ t) (paper case 3).
    Exponential,
    /// The actuator delivers (1 − A) of its command, A ∈ [0, 1].
    Loss,
    /// The actuator delivers no torque: the joint swings freely.
    Free,
}

impl FaultKind {
    /// Accepted spellings, for error messages and documentation.
    pub const NAMES: &'static str = "none, constant, sine, exponential, loss, free";

    /// Parses the FMU spelling.
    pub fn parse(s: &str) -> Result<FaultKind> {
        Ok(match s.trim().to_ascii_lowercase().as_str() {
            "none" | "" => FaultKind::None,
            "constant" | "lock-in" | "lockin" => FaultKind::Constant,
            "sine" | "sinusoidal" => FaultKind::Sine,
            "exponential" | "exp" => FaultKind::Exponential,
            "loss" => FaultKind::Loss,
            "free" => FaultKind::Free,
            _ => {
                return Err(PumaError::UnknownOption {
                    name: "fault.kind",
                    value: s.to_string(),
                    expected: Self::NAMES,
                });
            }
        })
    }

    /// The FMU spelling.
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::None => "none",
            FaultKind::Constant => "constant",
            FaultKind::Sine => "sine",
            FaultKind::Exponential => "exponential",
            FaultKind::Loss => "loss",
            FaultKind::Free => "free",
        }
    }
}

/// How an additive-shape fault combines with the actuator torque.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultMode {
    /// τ = sat(τ_cmd) + f(t): a disturbance on top of a working actuator (eq. 7).
    Add,
    /// τ = f(t): the actuator is stuck and exerts only the fault torque.
    Replace,
}

impl FaultMode {
    /// Parses `add` / `replace`.
    pub fn parse(s: &str) -> Result<FaultMode> {
        match s.trim().to_ascii_lowercase().as_str() {
            "add" | "" => Ok(FaultMode::Add),
            "replace" => Ok(FaultMode::Replace),
            _ => Err(PumaError::UnknownOption {
                name: "fault.mode",
                value: s.to_string(),
                expected: "add, replace",
            }),
        }
    }
    /// The FMU spelling.
    pub fn name(self) -> &'static str {
        match self {
            FaultMode::Add => "add",
            FaultMode::Replace => "replace",
        }
    }
}

/// A validated actuator fault description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    kind: FaultKind,
    joint: usize,
    amplitude: f64,
    t_on: f64,
    t_off: f64,
    omega: f64,
    decay: f64,
    mode: FaultMode,
}

/// Raw, unvalidated fault parameters as a user (or an FMU) gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultSpec {
    /// Shape.
    pub kind: FaultKind,
    /// Joint, 1…6.
    pub joint: i64,
    /// Signed amplitude A (N·m; for `loss` the lost fraction in [0, 1]).
    pub amplitude: f64,
    /// Window start, s.
    pub t_on: f64,
    /// Window end, s (inclusive).
    pub t_off: f64,
    /// Angular frequency ω of `sine`, rad/s.
    pub omega: f64,
    /// Decay rate λ of `exponential`, 1/s.
    pub decay: f64,
    /// Add to or replace the actuator torque.
    pub mode: FaultMode,
}

impl FaultSpec {
    /// The paper's fault case 1, 2 or 3 on joint 2 with amplitude ±40 N·m in 1.5…2.5 s.
    pub fn paper_case(case: u8, sign: f64) -> FaultSpec {
        let kind = match case {
            1 => FaultKind::Constant,
            2 => FaultKind::Sine,
            3 => FaultKind::Exponential,
            _ => FaultKind::None,
        };
        FaultSpec {
            kind,
            joint: 2,
            amplitude: 40.0 * sign,
            t_on: 1.5,
            t_off: 2.5,
            omega: 0.3,
            decay: 0.5,
            mode: FaultMode::Add,
        }
    }
}

impl Default for FaultSpec {
    fn default() -> Self {
        FaultSpec {
            kind: FaultKind::None,
            ..FaultSpec::paper_case(1, 1.0)
        }
    }
}

impl Fault {
    /// No fault at all.
    pub fn none() -> Fault {
        Fault::new(FaultSpec::default()).expect("the default fault is valid")
    }

    /// Validates a fault description. Every parameter is checked, even those the kind does
    /// not use, so a typo never hides.
    pub fn new(spec: FaultSpec) -> Result<Fault> {
        if !(1..=NJ as i64).contains(&spec.joint) {
            return Err(PumaError::OutOfRange {
                name: "fault.joint",
                value: spec.joint as f64,
                expected: "an integer in [1, 6]",
            });
        }
        finite("fault.amplitude", spec.amplitude)?;
        finite("fault.t_on", spec.t_on)?;
        finite("fault.t_off", spec.t_off)?;
        finite("fault.omega", spec.omega)?;
        finite("fault.decay", spec.decay)?;
        if spec.t_off < spec.t_on {
            return Err(PumaError::Misordered {
                name: "fault.t_off",
                value: spec.t_off,
                other_name: "fault.t_on",
                other: spec.t_on,
            });
        }
        if spec.kind == FaultKind::Loss && !(0.0..=1.0).contains(&spec.amplitude) {
            return Err(PumaError::OutOfRange {
                name: "fault.amplitude",
                value: spec.amplitude,
                expected: "in [0, 1] (the lost fraction) for kind = loss",
            });
        }
        Ok(Fault {
            kind: spec.kind,
            joint: (spec.joint - 1) as usize,
            amplitude: spec.amplitude,
            t_on: spec.t_on,
            t_off: spec.t_off,
            omega: spec.omega,
            decay: spec.decay,
            mode: spec.mode,
        })
    }

    /// The fault kind.
    pub fn kind(&self) -> FaultKind {
        self.kind
    }
    /// Faulty joint, 0-based.
    pub fn joint_index(&self) -> usize {
        self.joint
    }
    /// Window [t_on, t_off], s.
    pub fn window(&self) -> (f64, f64) {
        (self.t_on, self.t_off)
    }

    /// Whether the fault acts at time t (t_on ≤ t ≤ t_off).
    #[inline]
    pub fn is_active(&self, t: f64) -> bool {
        self.kind != FaultKind::None && t >= self.t_on && t <= self.t_off
    }

    /// The fault torque shape f(t) of the additive kinds (0 outside them).
    #[inline]
    pub fn shape(&self, t: f64) -> f64 {
        match self.kind {
            FaultKind::Constant => self.amplitude,
            FaultKind::Sine => self.amplitude * (self.omega * t).sin(),
            FaultKind::Exponential => self.amplitude * (-self.decay * t).exp(),
            _ => 0.0,
        }
    }

    /// The torque the joints receive at time t from saturated actuator torques `healthy`.
    #[inline]
    pub fn apply(&self, t: f64, healthy: &Vec6) -> Vec6 {
        self.apply_when(self.is_active(t), t, healthy)
    }

    /// As [`Fault::apply`], with whether the fault acts given (model exchange switches the
    /// window by events, not by comparing t with its ends).
    #[inline]
    pub fn apply_when(&self, active: bool, t: f64, healthy: &Vec6) -> Vec6 {
        let mut out = *healthy;
        if !active || self.kind == FaultKind::None {
            return out;
        }
        let j = self.joint;
        out[j] = match (self.kind, self.mode) {
            (FaultKind::Loss, _) => (1.0 - self.amplitude) * healthy[j],
            (FaultKind::Free, _) => 0.0,
            (_, FaultMode::Add) => healthy[j] + self.shape(t),
            (_, FaultMode::Replace) => self.shape(t),
        };
        out
    }
}

impl Fault {
    /// ∂(applied torque)/∂(saturated command) on the faulty joint while the fault acts:
    /// 1 − A for a loss of effectiveness, 0 for a free joint or a replaced torque, 1 else.
    pub fn input_gain(&self) -> f64 {
        match (self.kind, self.mode) {
            (FaultKind::Loss, _) => 1.0 - self.amplitude,
            (FaultKind::Free, _) | (_, FaultMode::Replace) => 0.0,
            _ => 1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(kind: FaultKind) -> FaultSpec {
        FaultSpec {
            kind,
            ..FaultSpec::paper_case(1, 1.0)
        }
    }

    #[test]
    fn paper_cases_have_the_printed_shapes() {
        let healthy = Vec6::repeat(10.0);
        let c1 = Fault::new(FaultSpec::paper_case(1, -1.0)).unwrap();
        assert_eq!(c1.apply(2.0, &healthy)[1], 10.0 - 40.0);
        assert_eq!(c1.apply(1.4999, &healthy), healthy);
        assert_eq!(c1.apply(2.5, &healthy)[1], -30.0); // inclusive window
        assert_eq!(c1.apply(2.5001, &healthy), healthy);
        let c2 = Fault::new(FaultSpec::paper_case(2, 1.0)).unwrap();
        assert_eq!(c2.apply(2.0, &healthy)[1], 10.0 + 40.0 * (0.6f64).sin());
        let c3 = Fault::new(FaultSpec::paper_case(3, 1.0)).unwrap();
        assert_eq!(c3.apply(1.5, &healthy)[1], 10.0 + 40.0 * (-0.75f64).exp());
        // Only the faulty joint changes.
        let out = c3.apply(2.0, &healthy);
        assert!((0..6).filter(|&i| i != 1).all(|i| out[i] == 10.0));
    }

    #[test]
    fn replace_loss_and_free() {
        let healthy = Vec6::repeat(10.0);
        let stuck = Fault::new(FaultSpec {
            mode: FaultMode::Replace,
            joint: 4,
            ..spec(FaultKind::Constant)
        })
        .unwrap();
        assert_eq!(stuck.apply(2.0, &healthy)[3], 40.0);
        let loss = Fault::new(FaultSpec {
            amplitude: 0.25,
            ..spec(FaultKind::Loss)
        })
        .unwrap();
        assert_eq!(loss.apply(2.0, &healthy)[1], 7.5);
        let free = Fault::new(spec(FaultKind::Free)).unwrap();
        assert_eq!(free.apply(2.0, &healthy)[1], 0.0);
        assert_eq!(Fault::none().apply(2.0, &healthy), healthy);
    }

    #[test]
    fn invalid_descriptions_are_rejected_with_the_parameter_name() {
        let err = |s: FaultSpec| Fault::new(s).unwrap_err();
        assert!(matches!(
            err(FaultSpec {
                joint: 7,
                ..spec(FaultKind::Sine)
            }),
            PumaError::OutOfRange {
                name: "fault.joint",
                ..
            }
        ));
        assert!(matches!(
            err(FaultSpec {
                joint: 0,
                ..spec(FaultKind::Sine)
            }),
            PumaError::OutOfRange {
                name: "fault.joint",
                ..
            }
        ));
        assert!(matches!(
            err(FaultSpec {
                t_off: 1.0,
                ..spec(FaultKind::Sine)
            }),
            PumaError::Misordered {
                name: "fault.t_off",
                ..
            }
        ));
        assert!(matches!(
            err(FaultSpec {
                amplitude: f64::NAN,
                ..spec(FaultKind::Sine)
            }),
            PumaError::NotFinite {
                name: "fault.amplitude",
                ..
            }
        ));
        assert!(matches!(
            err(FaultSpec {
                omega: f64::INFINITY,
                ..spec(FaultKind::Sine)
            }),
            PumaError::NotFinite {
                name: "fault.omega",
                ..
            }
        ));
        assert!(matches!(
            err(FaultSpec {
                amplitude: 1.5,
                ..spec(FaultKind::Loss)
            }),
            PumaError::OutOfRange {
                name: "fault.amplitude",
                ..
            }
        ));
        assert!(matches!(
            FaultKind::parse("stuck"),
            Err(PumaError::UnknownOption {
                name: "fault.kind",
                ..
            })
        ));
        assert!(matches!(
            FaultMode::parse("mul"),
            Err(PumaError::UnknownOption {
                name: "fault.mode",
                ..
            })
        ));
    }
}
