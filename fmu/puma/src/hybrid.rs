//! The arm as a hybrid system, for model exchange: continuous states x = (q, q̇) that an
//! importer's solver integrates, and discrete modes that change only at events, so that no
//! solver integrates across a switch:
//!
//! - **the fault window** [t_on, t_off) is a mode switched by time events at t_on and t_off
//!   ([`Hybrid::next_event_time`]); inside it the fault's shape (sine, exponential) is a
//!   smooth function of t;
//! - **a joint on its stop** is a mode per joint. A free joint reaching ±q_max (Table 1)
//!   stops inelastically (q = ±q_max, q̇ = 0) and stays locked while the torque pushes it
//!   into the stop; it leaves when the torque the stop must supply changes sign. With
//!   joints L locked the free joints F obey M_FF q̈_F = (τ − h)_F with q̈_L = 0, and the stop
//!   supplies s_L = (M q̈ + h − τ)_L: at the upper stop s ≤ 0 holds the joint, at the lower
//!   s ≥ 0. Two event indicators per joint detect both switches: for a free joint
//!   q_max − q and q + q_max, for a locked one −s (upper) or s (lower) in place of the
//!   indicator of its stop.
//!
//! Outside events everything is smooth in (t, x, τ) except the saturation of the command,
//! which only changes with the input (a master changes it at events of its own).
//! [`Hybrid::jacobian`] gives the exact ∂ẋ/∂x and ∂ẋ/∂τ from the analytic RNEA derivatives.

use crate::derivatives::linearize;
use crate::dynamics::{Data, bias_torque, forward_dynamics, mass_matrix, solve_spd};
use crate::error::{PumaError, Result, finite};
use crate::fault::{Fault, FaultKind};
use crate::model::{Model, NJ};
use crate::{Mat6, Mat12, Mat12x6, Vec6};

/// The mode of one joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Stop {
    /// Moving freely.
    #[default]
    Free,
    /// Resting on +q_max.
    Upper,
    /// Resting on −q_max.
    Lower,
}

impl Stop {
    /// As a byte, for saved states.
    pub fn code(self) -> u8 {
        match self {
            Stop::Free => 0,
            Stop::Upper => 1,
            Stop::Lower => 2,
        }
    }
    /// From [`Stop::code`].
    pub fn from_code(c: u8) -> Option<Stop> {
        Some(match c {
            0 => Stop::Free,
            1 => Stop::Upper,
            2 => Stop::Lower,
            _ => return None,
        })
    }
}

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
    pub stops: [Stop; NJ],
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

/// Position tolerance of a stop: a free joint this close to it at an event rests on it.
const STOP_TOLERANCE: f64 = 1e-9;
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
        let locked = self.locked();
        let (qdd, stop_torque) = if locked.iter().any(|&l| l) {
            locked_dynamics(
                &self.model,
                &mut self.data,
                &self.q,
                &self.v,
                &applied,
                &locked,
            )
        } else {
            (
                forward_dynamics(&self.model, &mut self.data, &self.q, &self.v, &applied),
                Vec6::zeros(),
            )
        };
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
    pub const EVENT_INDICATORS: usize = 2 * NJ;

    /// The event indicators (2 per joint, see the module docs); all 1 without stops.
    pub fn event_indicators(&self, e: &Evaluation, z: &mut [f64]) {
        let qmax = self.model.limits().position;
        for i in 0..NJ {
            let (up, lo) = if !self.stops_enabled {
                (1.0, 1.0)
            } else {
                match self.modes.stops[i] {
                    Stop::Free => (qmax[i] - self.q[i], self.q[i] + qmax[i]),
                    Stop::Upper => (-e.stop_torque[i], self.q[i] + qmax[i]),
                    Stop::Lower => (qmax[i] - self.q[i], e.stop_torque[i]),
                }
            };
            z[2 * i] = up;
            z[2 * i + 1] = lo;
        }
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

    /// One event iteration at time t: the fault window's mode from t, the joints that reach
    /// a stop locked (q = ±q_max, q̇ = 0), those the stop would have to pull released, until
    /// nothing changes. Returns whether (q, q̇) changed.
    pub fn event_update(&mut self, t: f64) -> bool {
        let tol = TIME_TOLERANCE * 1f64.max(t.abs());
        let (on, off) = self.fault.window();
        self.modes.fault_on =
            self.fault.kind() != FaultKind::None && t >= on - tol && t < off - tol;
        if !self.stops_enabled {
            return false;
        }
        let qmax = self.model.limits().position;
        let mut changed = false;
        for _ in 0..=2 * NJ {
            let mut switched = false;
            // Free joints at a stop moving into it (or resting there with the dynamics
            // pushing in) stop inelastically.
            let e = self.evaluate(t);
            for i in 0..NJ {
                if self.modes.stops[i] != Stop::Free {
                    continue;
                }
                let into_upper = self.q[i] >= qmax[i] - STOP_TOLERANCE
                    && (self.v[i] > 0.0 || self.v[i] == 0.0 && e.qdd[i] > 0.0);
                let into_lower = self.q[i] <= -qmax[i] + STOP_TOLERANCE
                    && (self.v[i] < 0.0 || self.v[i] == 0.0 && e.qdd[i] < 0.0);
                if into_upper || into_lower || self.q[i].abs() > qmax[i] {
                    let upper = if self.q[i].abs() > qmax[i] {
                        self.q[i] > 0.0
                    } else {
                        into_upper
                    };
                    self.modes.stops[i] = if upper { Stop::Upper } else { Stop::Lower };
                    self.q[i] = if upper { qmax[i] } else { -qmax[i] };
                    self.v[i] = 0.0;
                    changed = true;
                    switched = true;
                }
            }
            // Locked joints whose stop would have to pull leave it.
            let e = self.evaluate(t);
            for i in 0..NJ {
                let s = e.stop_torque[i];
                let release = match self.modes.stops[i] {
                    Stop::Upper => s > 0.0,
                    Stop::Lower => s < 0.0,
                    Stop::Free => false,
                };
                if release {
                    self.modes.stops[i] = Stop::Free;
                    switched = true;
                }
            }
            if !switched {
                break;
            }
        }
        changed
    }

    /// The exact Jacobians of ẋ at the current (t, x, τ): A = ∂ẋ/∂x (12×12) and
    /// B = ∂ẋ/∂τ (12×6), from the analytic RNEA derivatives at the current q̈; locked joints
    /// have zero rows (their q and q̇ do not move) and take no torque.
    pub fn jacobian(&mut self, t: f64) -> (Mat12, Mat12x6) {
        let e = self.evaluate(t);
        let lin = linearize(&self.model, &mut self.data, &self.q, &self.v, &e.qdd);
        let locked = self.locked();
        let m = held(&lin.m0, &locked);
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

/// M with the locked rows and columns replaced by the identity: solving with it gives
/// M_FF⁻¹ on the free rows and 0 on the locked ones (for right-hand sides zero there).
fn held(m: &Mat6, locked: &[bool; NJ]) -> Mat6 {
    let mut out = *m;
    for i in 0..NJ {
        if locked[i] {
            for k in 0..NJ {
                out[(i, k)] = 0.0;
                out[(k, i)] = 0.0;
            }
            out[(i, i)] = 1.0;
        }
    }
    out
}

/// q̈ with the locked joints held (q̈_L = 0) and the torque their stops supply.
pub fn locked_dynamics(
    model: &Model,
    data: &mut Data,
    q: &Vec6,
    v: &Vec6,
    tau: &Vec6,
    locked: &[bool; NJ],
) -> (Vec6, Vec6) {
    let m = mass_matrix(model, data, q);
    let h = bias_torque(model, data, q, v);
    let mut rhs = tau - h;
    for i in 0..NJ {
        if locked[i] {
            rhs[i] = 0.0;
        }
    }
    let qdd = solve_spd(&held(&m, locked), &rhs);
    let full = m * qdd + h - tau;
    let stop = Vec6::from_fn(|i, _| if locked[i] { full[i] } else { 0.0 });
    (qdd, stop)
}

#[cfg(test)]
mod tests {
    use super::*;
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
    fn a_locked_joint_is_held_and_its_stop_torque_balances_the_rest() {
        let model = Model::puma560();
        let mut data = Data::new(&model);
        let q = Vec6::new(0.3, 0.9, -1.2, 0.4, 0.8, -0.2);
        let v = Vec6::new(0.1, 0.2, 0.0, -0.3, 0.1, 0.2);
        let tau = Vec6::new(3.0, 40.0, -5.0, 1.0, 0.5, 0.1);
        let mut locked = [false; NJ];
        locked[1] = true;
        let (qdd, s) = locked_dynamics(&model, &mut data, &q, &v, &tau, &locked);
        assert_eq!(qdd[1], 0.0);
        // The full equation of motion with the stop's torque on joint 2 holds exactly.
        let mut tau_total = tau;
        tau_total[1] += s[1];
        let back = crate::dynamics::rnea(&model, &mut data, &q, &v, &qdd);
        assert!((back - tau_total).amax() < 1e-10, "{back} vs {tau_total}");
        assert!(s.iter().enumerate().all(|(i, &x)| i == 1 || x == 0.0));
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
        assert!(h.event_update(0.0));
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
