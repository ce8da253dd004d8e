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
            _ => Err(PumaError::OutOfRange { name: "traj.order", value: degree, expected: "5 or 7" }),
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
    pub fn new(start: Vec6, goal: Vec6, t_start: f64, duration: f64, order: Order) -> Result<Trajectory> {
        for i in 0..6 {
            finite("traj.q_start", start[i])?;
            finite("traj.q_goal", goal[i])?;
        }
        finite("traj.t_start", t_start)?;
        finite("traj.duration", duration)?;
        if duration <= 0.0 {
            return Err(PumaError::OutOfRange { name: "traj.duration", value: duration, expected: "> 0 s" });
        }
        Ok(Trajectory { start, goal, t_start, duration, order })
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
