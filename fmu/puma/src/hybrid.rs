//! The arm as a hybrid system, for model exchange: continuous states x = (q, q̇) that an
//! importer's solver integrates, and discrete modes that change only at events, so that no
//! solver integrates across a switch:
//!
//! - **the fault window** [t_on, t_off) is a mode switched by time events at t_on and t_off
//!   ([`Hybrid::next_event_time`]); inside it the fault's shape (sine, exponential) is a
//!   smooth function of t;
//! - **a joint on its stop** is a mode per joint, with the one stop law of [`crate::stops`]
//!   (impulses at contact, held dynamics, release where the stop would pull, two event
//!   indicators per joint with margins), which co-simulation uses too.
//!
//! Outside events everything is smooth in (t, x, τ) except the saturation of the command,
//! which only changes with the input (a master changes it at events of its own).
//! [`Hybrid::jacobian`] gives the exact ∂ẋ/∂x and ∂ẋ/∂τ from the analytic RNEA derivatives.

use crate::derivatives::linearize;
use crate::dynamics::{Data, solve_spd};
use crate::error::{PumaError, Result, finite};
use crate::fault::{Fault, FaultKind};
use crate::model::{Model, NJ};
pub use crate::stops::Stop;
use crate::stops::{self, Resolution, Stops, held_matrix};
use crate::{Mat12, Mat12x6, Vec6};

/// What the continuous dynamics give at one (t, x, τ).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Evaluation {
    /// q̈ (0 for locked joints), rad/s².
    pub qdd: Vec6,
    /// The saturated command, N·m.
    pub healthy: Vec6,
    /// The torque acting (saturated command with the fault), N·m.
    pub applied: Vec6,
    /// The torque the stops supply (0 for free joints), N·m.
    pub stop_torque: Vec6,
    /// |command| > τ_max.
    pub saturated: [bool; NJ],
}

/// The modes' part of the state: what events change besides (q, q̇).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Modes {
    /// Per joint.
    pub stops: Stops,
    /// Inside the fault window.
    pub fault_on: bool,
}

/// The arm for model exchange.
#[derive(Debug, Clone)]
pub struct Hybrid {
    model: Model,
    data: Data,
    fault: Fault,
    stops_enabled: bool,
    q: Vec6,
    v: Vec6,
    tau: Vec6,
    modes: Modes,
}

/// Relative tolerance of time events.
const TIME_TOLERANCE: f64 = 1e-12;

impl Hybrid {
    /// The arm at (q0, q̇0) with no command; the modes are set by [`Hybrid::event_update`]
    /// at the start time (the importer's first event iteration).
    pub fn new(model: Model, fault: Fault, stops: bool, q0: Vec6, v0: Vec6) -> Result<Hybrid> {
        for i in 0..NJ {
            finite("q0", q0[i])?;
            finite("qd0", v0[i])?;
        }
        let data = Data::new(&model);
        Ok(Hybrid {
            model,
            data,
            fault,
            stops_enabled: stops,
            q: q0,
            v: v0,
            tau: Vec6::zeros(),
            modes: Modes::default(),
        })
    }

    /// The robot model.
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// The fault.
    pub fn fault(&self) -> &Fault {
        &self.fault
    }
    /// Replaces the fault (its parameters tuned while the arm runs): the dynamic state is
    /// kept, the new fault acts from the next evaluation on.
    pub fn set_fault(&mut self, fault: Fault) {
        self.fault = fault;
    }
    /// Positions, rad.
    pub fn q(&self) -> &Vec6 {
        &self.q
    }
    /// Velocities, rad/s.
    pub fn qd(&self) -> &Vec6 {
        &self.v
    }
    /// The modes.
    pub fn modes(&self) -> Modes {
        self.modes
    }
    /// Restores saved modes.
    pub fn set_modes(&mut self, m: Modes) {
        self.modes = m;
    }

    /// x = (q, q̇).
    pub fn states(&self, x: &mut [f64]) {
        x[..NJ].copy_from_slice(self.q.as_slice());
        x[NJ..2 * NJ].copy_from_slice(self.v.as_slice());
    }

    /// Sets x = (q, q̇); non-finite values are refused and change nothing.
    pub fn set_states(&mut self, x: &[f64]) -> Result<()> {
        if x.len() != 2 * NJ {
            return Err(PumaError::OutOfRange {
                name: "number of states",
                value: x.len() as f64,
                expected: "12",
            });
        }
        for v in x {
            finite("state", *v)?;
        }
        self.q = Vec6::from_column_slice(&x[..NJ]);
        self.v = Vec6::from_column_slice(&x[NJ..]);
        Ok(())
    }

    /// Sets the commanded torque τ (saturated in the dynamics).
    pub fn set_command(&mut self, tau: &Vec6) -> Result<()> {
        for i in 0..NJ {
            finite("tau", tau[i])?;
        }
        self.tau = *tau;
        Ok(())
    }

    fn locked(&self) -> [bool; NJ] {
        core::array::from_fn(|i| self.modes.stops[i] != Stop::Free)
    }

    /// The dynamics at time t: q̈ with the locked joints held, and what acts.
    pub fn evaluate(&mut self, t: f64) -> Evaluation {
        let lim = self.model.limits().torque;
        let mut healthy = self.tau;
        let mut saturated = [false; NJ];
        for i in 0..NJ {
            if healthy[i].abs() > lim[i] {
                healthy[i] = healthy[i].clamp(-lim[i], lim[i]);
                saturated[i] = true;
            }
        }
        let applied = self.fault.apply_when(self.modes.fault_on, t, &healthy);
        let (qdd, stop_torque) = stops::dynamics(
            &self.model,
            &mut self.data,
            &self.q,
            &self.v,
            &applied,
            &self.modes.stops,
        );
        Evaluation {
            qdd,
            healthy,
            applied,
            stop_torque,
            saturated,
        }
    }

    /// ẋ = (q̇, q̈), with q̇ = 0 for locked joints.
    pub fn derivatives(&self, e: &Evaluation, dx: &mut [f64]) {
        for i in 0..NJ {
            dx[i] = if self.modes.stops[i] == Stop::Free {
                self.v[i]
            } else {
                0.0
            };
            dx[NJ + i] = e.qdd[i];
        }
    }

    /// Number of event indicators.
    pub const EVENT_INDICATORS: usize = stops::INDICATORS;

    /// The event indicators (2 per joint, see [`crate::stops`]); all 1 without stops.
    pub fn event_indicators(&self, e: &Evaluation, z: &mut [f64]) {
        if !self.stops_enabled {
            z[..Self::EVENT_INDICATORS].fill(1.0);
            return;
        }
        let all = stops::indicators(
            &self.model.limits().position,
            &self.q,
            &e.stop_torque,
            &self.modes.stops,
        );
        z[..Self::EVENT_INDICATORS].copy_from_slice(&all);
    }

    /// The next time event after t (the fault window's start or end), if any.
    pub fn next_event_time(&self, t: f64) -> Option<f64> {
        if self.fault.kind() == FaultKind::None {
            return None;
        }
        let (on, off) = self.fault.window();
        let tol = TIME_TOLERANCE * 1f64.max(t.abs());
        if t < on - tol {
            Some(on)
        } else if t < off - tol {
            Some(off)
        } else {
            None
        }
    }

    /// One event iteration at time t: the fault window's mode from t, then the stop law
    /// ([`stops::resolve`]: put back on their stops, impacts, held or released) with the
    /// torque acting at t. Returns what the stops did (`changed`: (q, q̇) changed).
    pub fn event_update(&mut self, t: f64) -> Resolution {
        let tol = TIME_TOLERANCE * 1f64.max(t.abs());
        let (on, off) = self.fault.window();
        self.modes.fault_on =
            self.fault.kind() != FaultKind::None && t >= on - tol && t < off - tol;
        if !self.stops_enabled {
            return Resolution::default();
        }
        let applied = self.evaluate(t).applied;
        stops::resolve(
            &self.model,
            &mut self.data,
            &mut self.q,
            &mut self.v,
            &applied,
            &mut self.modes.stops,
        )
    }

    /// The exact Jacobians of ẋ at the current (t, x, τ): A = ∂ẋ/∂x (12×12) and
    /// B = ∂ẋ/∂τ (12×6), from the analytic RNEA derivatives at the current q̈; locked joints
    /// have zero rows (their q and q̇ do not move) and take no torque.
    pub fn jacobian(&mut self, t: f64) -> (Mat12, Mat12x6) {
        let e = self.evaluate(t);
        let lin = linearize(&self.model, &mut self.data, &self.q, &self.v, &e.qdd);
        let locked = self.locked();
        let m = held_matrix(&lin.m0, &locked);
        let mut a = Mat12::zeros();
        let mut b = Mat12x6::zeros();
        let gains = self.input_gains(&e);
        for j in 0..NJ {
            // Column j of ∂q̈/∂q, ∂q̈/∂q̇ and ∂q̈/∂τ: M_FF⁻¹ times the free rows.
            let mut dq = -lin.k0.column(j).into_owned();
            let mut dv = -lin.c0.column(j).into_owned();
            let mut dt = Vec6::zeros();
            dt[j] = if locked[j] { 0.0 } else { gains[j] };
            for i in 0..NJ {
                if locked[i] {
                    dq[i] = 0.0;
                    dv[i] = 0.0;
                }
            }
            let (xq, xv, xt) = (solve_spd(&m, &dq), solve_spd(&m, &dv), solve_spd(&m, &dt));
            for i in 0..NJ {
                a[(NJ + i, j)] = xq[i];
                a[(NJ + i, NJ + j)] = xv[i];
                b[(NJ + i, j)] = xt[i];
            }
            if !locked[j] {
                a[(j, NJ + j)] = 1.0;
            }
        }
        (a, b)
    }

    /// ∂applied_j/∂τ_j: 0 where the command saturates, the fault's gain on its joint.
    fn input_gains(&self, e: &Evaluation) -> [f64; NJ] {
        core::array::from_fn(|j| {
            if e.saturated[j] {
                0.0
            } else if self.modes.fault_on && j == self.fault.joint_index() {
                self.fault.input_gain()
            } else {
                1.0
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::forward_dynamics;
    use crate::fault::FaultSpec;

    fn arm(q0: Vec6) -> Hybrid {
        Hybrid::new(Model::puma560(), Fault::none(), true, q0, Vec6::zeros()).unwrap()
    }

    #[test]
    fn without_locks_the_dynamics_are_forward_dynamics() {
        let mut h = arm(Vec6::repeat(0.7));
        h.set_command(&Vec6::new(10.0, -20.0, 5.0, 1.0, -1.0, 0.5))
            .unwrap();
        let e = h.evaluate(0.0);
        let mut data = Data::new(h.model());
        let want = forward_dynamics(h.model(), &mut data, h.q(), h.qd(), &e.applied);
        assert_eq!(e.qdd, want);
        assert_eq!(e.stop_torque, Vec6::zeros());
    }

    #[test]
    fn a_joint_pushed_into_its_stop_locks_there_and_leaves_when_pulled_away() {
        let qmax = Model::puma560().limits().position;
        let mut q0 = Vec6::repeat(0.5);
        q0[2] = qmax[2] + 0.01; // over the upper stop at the start
        let mut h = arm(q0);
        let mut push = Vec6::zeros();
        push[2] = 150.0; // into the stop
        h.set_command(&push).unwrap();
        assert!(h.event_update(0.0).changed);
        assert_eq!(h.modes().stops[2], Stop::Upper);
        assert_eq!(h.q()[2], qmax[2]);
        // A large torque pulling it down: the stop would have to pull, the joint leaves.
        let mut tau = Vec6::zeros();
        tau[2] = -200.0;
        h.set_command(&tau).unwrap();
        let e = h.evaluate(0.0);
        assert!(e.stop_torque[2] > 0.0);
        let mut z = [0.0; 12];
        h.event_indicators(&e, &mut z);
        assert!(z[4] < 0.0); // the indicator of the upper stop crossed
        h.event_update(0.0);
        assert_eq!(h.modes().stops[2], Stop::Free);
        assert!(h.evaluate(0.0).qdd[2] < 0.0);
    }

    #[test]
    fn the_fault_window_is_switched_by_time_events() {
        let fault = Fault::new(FaultSpec::paper_case(1, 1.0)).unwrap();
        let mut h = Hybrid::new(
            Model::puma560(),
            fault,
            false,
            Vec6::repeat(1.0),
            Vec6::zeros(),
        )
        .unwrap();
        assert_eq!(h.next_event_time(0.0), Some(1.5));
        h.event_update(1.5);
        assert!(h.modes().fault_on);
        assert_eq!(h.next_event_time(1.5), Some(2.5));
        assert_eq!(h.evaluate(2.0).applied[1], 40.0);
        h.event_update(2.5);
        assert!(!h.modes().fault_on);
        assert_eq!(h.next_event_time(2.5), None);
    }
}
