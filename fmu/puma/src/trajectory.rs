//! Point-to-point joint trajectories: 5th- and 7th-degree polynomials with zero velocity and
//! acceleration at both ends (and zero jerk for the 7th), held at the start before
//! `t_start` and at the goal after `t_start + duration`.

use crate::Vec6;
use crate::error::{PumaError, Result, finite};

/// Degree of the blending polynomial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Order {
    /// 10τ³ − 15τ⁴ + 6τ⁵ (rest-to-rest, continuous acceleration).
    Quintic,
    /// 35τ⁴ − 84τ⁵ + 70τ⁶ − 20τ⁷ (also zero jerk at the ends; the paper's choice).
    Septic,
}

impl Order {
    /// From the polynomial degree (5 or 7).
    pub fn from_degree(degree: f64) -> Result<Order> {
        match degree {
            5.0 => Ok(Order::Quintic),
            7.0 => Ok(Order::Septic),
            _ => Err(PumaError::OutOfRange {
                name: "traj.order",
                value: degree,
                expected: "5 or 7",
            }),
        }
    }

    /// Normalised position, velocity and acceleration s(τ), s′(τ), s″(τ) for τ ∈ [0, 1].
    #[inline]
    pub fn blend(self, t: f64) -> (f64, f64, f64) {
        let t2 = t * t;
        let t3 = t2 * t;
        match self {
            Order::Quintic => (
                t3 * (10.0 + t * (-15.0 + 6.0 * t)),
                t2 * (30.0 + t * (-60.0 + 30.0 * t)),
                t * (60.0 + t * (-180.0 + 120.0 * t)),
            ),
            Order::Septic => {
                let t4 = t3 * t;
                (
                    t4 * (35.0 + t * (-84.0 + t * (70.0 - 20.0 * t))),
                    t3 * (140.0 + t * (-420.0 + t * (420.0 - 140.0 * t))),
                    t2 * (420.0 + t * (-1680.0 + t * (2100.0 - 840.0 * t))),
                )
            }
        }
    }
}

/// Desired position, velocity and acceleration at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    /// q_d, rad.
    pub q: Vec6,
    /// q̇_d, rad/s.
    pub qd: Vec6,
    /// q̈_d, rad/s².
    pub qdd: Vec6,
}

/// A validated rest-to-rest joint trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trajectory {
    start: Vec6,
    goal: Vec6,
    t_start: f64,
    duration: f64,
    order: Order,
}

impl Trajectory {
    /// The paper's trajectory: (1,…,1) → (1.5, 3, 4, 1.5, 1.5, 1.5) rad, 7th degree, over
    /// 5 s from t = 0 (the paper's figures span about 5 s; REFERENCE §2).
    pub fn paper() -> Trajectory {
        Trajectory {
            start: Vec6::repeat(1.0),
            goal: Vec6::new(1.5, 3.0, 4.0, 1.5, 1.5, 1.5),
            t_start: 0.0,
            duration: 5.0,
            order: Order::Septic,
        }
    }

    /// Builds a trajectory; rejects non-finite values and a duration ≤ 0.
    pub fn new(
        start: Vec6,
        goal: Vec6,
        t_start: f64,
        duration: f64,
        order: Order,
    ) -> Result<Trajectory> {
        for i in 0..6 {
            finite("traj.q_start", start[i])?;
            finite("traj.q_goal", goal[i])?;
        }
        finite("traj.t_start", t_start)?;
        finite("traj.duration", duration)?;
        if duration <= 0.0 {
            return Err(PumaError::OutOfRange {
                name: "traj.duration",
                value: duration,
                expected: "> 0 s",
            });
        }
        Ok(Trajectory {
            start,
            goal,
            t_start,
            duration,
            order,
        })
    }

    /// Start configuration.
    pub fn start(&self) -> Vec6 {
        self.start
    }
    /// Goal configuration.
    pub fn goal(&self) -> Vec6 {
        self.goal
    }
    /// Time at which the motion starts, s.
    pub fn t_start(&self) -> f64 {
        self.t_start
    }
    /// Duration of the motion, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// Polynomial order.
    pub fn order(&self) -> Order {
        self.order
    }

    /// Desired state at time t.
    #[inline]
    pub fn at(&self, t: f64) -> Setpoint {
        let tau = ((t - self.t_start) / self.duration).clamp(0.0, 1.0);
        let (s, ds, dds) = if t <= self.t_start {
            (0.0, 0.0, 0.0)
        } else if t >= self.t_start + self.duration {
            (1.0, 0.0, 0.0)
        } else {
            self.order.blend(tau)
        };
        let delta = self.goal - self.start;
        Setpoint {
            q: self.start + delta * s,
            qd: delta * (ds / self.duration),
            qdd: delta * (dds / (self.duration * self.duration)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blends_meet_their_boundary_conditions() {
        for order in [Order::Quintic, Order::Septic] {
            assert_eq!(order.blend(0.0), (0.0, 0.0, 0.0));
            let (s, ds, dds) = order.blend(1.0);
            assert!(
                (s - 1.0).abs() < 1e-15 && ds.abs() < 1e-12 && dds.abs() < 1e-12,
                "{order:?}"
            );
            // Symmetric about the midpoint: s(½) = ½, s″(½) = 0.
            let (s, _, dds) = order.blend(0.5);
            assert!((s - 0.5).abs() < 1e-15 && dds.abs() < 1e-12);
        }
        // Peak speeds, by hand: 30/16 for the quintic, 140/64 for the septic.
        assert!((Order::Quintic.blend(0.5).1 - 1.875).abs() < 1e-15);
        assert!((Order::Septic.blend(0.5).1 - 2.1875).abs() < 1e-15);
        // Zero jerk at the ends for the septic (central difference of s″), not the quintic.
        // s‴(0) ≈ s″(h)/h: septic 420h → 0, quintic 60 − 180h → 60.
        let jerk = |o: Order, t: f64| (o.blend(t + 1e-7).2 - o.blend(t).2) / 1e-7;
        assert!(jerk(Order::Septic, 0.0).abs() < 1e-4);
        assert!((jerk(Order::Quintic, 0.0) - 60.0).abs() < 1e-3);
    }

    #[test]
    fn derivatives_are_consistent() {
        let tr = Trajectory::paper();
        let h = 1e-6;
        for t in [0.3, 1.7, 2.5, 4.9] {
            let (a, b, c) = (tr.at(t - h), tr.at(t), tr.at(t + h));
            assert!(((c.q - a.q) / (2.0 * h) - b.qd).amax() < 1e-7);
            assert!(((c.qd - a.qd) / (2.0 * h) - b.qdd).amax() < 1e-6);
        }
        assert_eq!(tr.at(-1.0).q, tr.start());
        assert_eq!(tr.at(7.0).q, tr.goal());
        assert_eq!(tr.at(7.0).qd, Vec6::zeros());
    }

    #[test]
    fn rejects_bad_parameters() {
        let z = Vec6::zeros();
        assert!(matches!(
            Trajectory::new(z, z, 0.0, 0.0, Order::Septic),
            Err(PumaError::OutOfRange {
                name: "traj.duration",
                ..
            })
        ));
        assert!(matches!(
            Trajectory::new(z, z, f64::NAN, 1.0, Order::Septic),
            Err(PumaError::NotFinite {
                name: "traj.t_start",
                ..
            })
        ));
        let mut bad = z;
        bad[3] = f64::INFINITY;
        assert!(matches!(
            Trajectory::new(z, bad, 0.0, 1.0, Order::Septic),
            Err(PumaError::NotFinite {
                name: "traj.q_goal",
                ..
            })
        ));
        assert!(matches!(
            Order::from_degree(6.0),
            Err(PumaError::OutOfRange {
                name: "traj.order",
                ..
            })
        ));
    }
}
