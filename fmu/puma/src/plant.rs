//! The simulated arm: dynamics, actuator saturation, faults, mechanical stops and limit
//! flags, advanced by RK4 over one communication step with the commanded torque held.
//!
//! Per step [t, t + h] with command τ_c:
//! 1. healthy torque τ_s = clamp(τ_c, ±τ_max) (Table 1), always;
//! 2. applied torque τ(t′) = fault(t′, τ_s), evaluated at every RK4 stage time t′;
//! 3. q̈ = M(q)⁻¹(τ − h(q, q̇)); RK4 with `substeps` = ⌈h / max_step⌉ equal steps;
//! 4. after each substep, Table 1 position limits act as inelastic stops: q is clamped and
//!    the velocity into the stop is zeroed.
//!
//! Velocity and acceleration limits of Table 1 are not enforced by the physics (a real motor
//! has no such hard wall); they are reported by flags, as is a stop contact and saturation.

use crate::Vec6;
use crate::dynamics::{Data, forward_dynamics};
use crate::error::{PumaError, Result, finite};
use crate::fault::Fault;
use crate::integrate::rk4;
use crate::model::{Model, NJ};

/// Per-joint flags of the last step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Flags {
    /// |τ_cmd| exceeded τ_max during the step.
    pub saturated: [bool; NJ],
    /// The joint is at a Table 1 position stop at the end of the step.
    pub position_limit: [bool; NJ],
    /// |q̇| exceeds the Table 1 velocity limit at the end of the step.
    pub velocity_limit: [bool; NJ],
    /// |q̈| (mean over the step) exceeds the Table 1 acceleration limit.
    pub acceleration_limit: [bool; NJ],
}

/// Settings of the plant besides the robot model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantSettings {
    /// Longest internal RK4 step, s (the communication step is split into equal substeps
    /// no longer than this).
    pub max_step: f64,
    /// Whether the Table 1 position limits act as mechanical stops.
    pub stops: bool,
}

impl Default for PlantSettings {
    fn default() -> Self {
        PlantSettings {
            max_step: 1e-3,
            stops: true,
        }
    }
}

/// Everything a step changes, for saving and restoring a plant (FMU states).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantState {
    /// Positions, rad.
    pub q: Vec6,
    /// Velocities, rad/s.
    pub v: Vec6,
    /// Mean acceleration of the last step, rad/s².
    pub qdd: Vec6,
    /// Applied torque, N·m.
    pub tau_applied: Vec6,
    /// Fault torque, N·m.
    pub tau_fault: Vec6,
    /// Flags.
    pub flags: Flags,
    /// Fault active at the end of the last step.
    pub fault_active: bool,
}

/// The simulated arm with its state.

#[derive(Debug, Clone)]
pub struct Plant {
    model: Model,
    data: Data,
    fault: Fault,
    settings: PlantSettings,
    q: Vec6,
    v: Vec6,
    qdd: Vec6,
    tau_applied: Vec6,
    tau_fault: Vec6,
    flags: Flags,
    fault_active: bool,
}

impl Plant {
    /// A plant at rest at q0 with velocity v0.
    pub fn new(
        model: Model,
        fault: Fault,
        settings: PlantSettings,
        q0: Vec6,
        v0: Vec6,
    ) -> Result<Plant> {
        finite("step_size", settings.max_step)?;
        if settings.max_step <= 0.0 {
            return Err(PumaError::OutOfRange {
                name: "step_size",
                value: settings.max_step,
                expected: "> 0 s",
            });
        }
        for i in 0..NJ {
            finite("q0", q0[i])?;
            finite("qd0", v0[i])?;
        }
        let data = Data::new(&model);
        Ok(Plant {
            model,
            data,
            fault,
            settings,
            q: q0,
            v: v0,
            qdd: Vec6::zeros(),
            tau_applied: Vec6::zeros(),
            tau_fault: Vec6::zeros(),
            flags: Flags::default(),
            fault_active: false,
        })
    }

    /// Joint positions, rad.
    pub fn q(&self) -> &Vec6 {
        &self.q
    }
    /// Joint velocities, rad/s.
    pub fn qd(&self) -> &Vec6 {
        &self.v
    }
    /// Mean joint acceleration over the last step, (q̇(t+h) − q̇(t))/h, rad/s².
    pub fn qdd(&self) -> &Vec6 {
        &self.qdd
    }
    /// Torque applied at the end of the last step (after saturation and fault), N·m.
    pub fn tau_applied(&self) -> &Vec6 {
        &self.tau_applied
    }
    /// What the fault changed at the end of the last step: applied − saturated, N·m.
    pub fn tau_fault(&self) -> &Vec6 {
        &self.tau_fault
    }
    /// Whether the fault acted at the end of the last step.
    pub fn fault_active(&self) -> bool {
        self.fault_active
    }
    /// Flags of the last step.
    pub fn flags(&self) -> &Flags {
        &self.flags
    }
    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// The fault.
    pub fn fault(&self) -> &Fault {
        &self.fault
    }

    /// The dynamic state.
    pub fn state(&self) -> PlantState {
        PlantState {
            q: self.q,
            v: self.v,
            qdd: self.qdd,
            tau_applied: self.tau_applied,
            tau_fault: self.tau_fault,
            flags: self.flags,
            fault_active: self.fault_active,
        }
    }

    /// Restores a state saved by [`Plant::state`].
    pub fn set_state(&mut self, s: &PlantState) {
        self.q = s.q;
        self.v = s.v;
        self.qdd = s.qdd;
        self.tau_applied = s.tau_applied;
        self.tau_fault = s.tau_fault;
        self.flags = s.flags;
        self.fault_active = s.fault_active;
    }

    /// Flags for the initial state (position stops only; nothing else has happened yet).
    pub fn initial_flags(&mut self) {
        let qmax = self.model.limits().position;
        self.flags.position_limit = core::array::from_fn(|i| self.q[i].abs() >= qmax[i]);
    }

    /// Saturated (healthy) torque and the per-joint saturation flags.
    #[inline]
    fn saturate(&self, tau: &Vec6) -> (Vec6, [bool; NJ]) {
        let lim = &self.model.limits().torque;
        let mut out = *tau;
        let mut sat = [false; NJ];
        for i in 0..NJ {
            if tau[i].abs() > lim[i] {
                out[i] = tau[i].clamp(-lim[i], lim[i]);
                sat[i] = true;
            }
        }
        (out, sat)
    }

    /// Advances from t to t + h with command `tau` held. A non-finite command, a step
    /// h ≤ 0 or a non-finite result leaves the state untouched and returns an error.
    pub fn step(&mut self, t: f64, h: f64, tau: &Vec6) -> Result<()> {
        for i in 0..NJ {
            finite("tau", tau[i])?;
        }
        finite("communication step", h)?;
        if h <= 0.0 {
            return Err(PumaError::OutOfRange {
                name: "communication step",
                value: h,
                expected: "> 0 s",
            });
        }
        let (healthy, saturated) = self.saturate(tau);
        let substeps = (h / self.settings.max_step - 1e-9).ceil().max(1.0) as usize;
        let mut q = self.q;
        let mut v = self.v;
        let model = &self.model;
        let data = &mut self.data;
        let fault = &self.fault;
        let qmax = model.limits().position;
        let stops = self.settings.stops;
        rk4(
            t,
            h,
            substeps,
            &mut q,
            &mut v,
            // The window is a mode of each substep (decided at its midpoint), its shape a
            // function of the stage time.
            |mid, ts, qs, vs| {
                let tau = fault.apply_when(fault.is_active(mid), ts, &healthy);
                forward_dynamics(model, data, qs, vs, &tau)
            },
            |q, v| {
                if stops {
                    apply_stops(q, v, &qmax)
                }
            },
        );
        if q.iter().chain(v.iter()).any(|x| !x.is_finite()) {
            return Err(PumaError::NotFinite {
                name: "plant state after step",
                value: f64::NAN,
            });
        }
        let t_end = t + h;
        self.qdd = (v - self.v) / h;
        self.q = q;
        self.v = v;
        self.tau_applied = fault.apply(t_end, &healthy);
        self.tau_fault = self.tau_applied - healthy;
        self.fault_active = fault.is_active(t_end);
        let lim = model.limits();
        self.flags = Flags {
            saturated,
            position_limit: core::array::from_fn(|i| q[i].abs() >= qmax[i]),
            velocity_limit: core::array::from_fn(|i| v[i].abs() > lim.velocity[i]),
            acceleration_limit: core::array::from_fn(|i| self.qdd[i].abs() > lim.acceleration[i]),
        };
        Ok(())
    }
}

/// Inelastic stops at ±q_max: clamp the position and remove the velocity into the stop.
#[inline]
fn apply_stops(q: &mut Vec6, v: &mut Vec6, qmax: &[f64; NJ]) {
    for i in 0..NJ {
        if q[i] > qmax[i] {
            q[i] = qmax[i];
            if v[i] > 0.0 {
                v[i] = 0.0;
            }
        } else if q[i] < -qmax[i] {
            q[i] = -qmax[i];
            if v[i] < 0.0 {
                v[i] = 0.0;
            }
        }
    }
}
