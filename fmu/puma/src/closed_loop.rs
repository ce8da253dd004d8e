//! The closed loop of plant and controller in one process, with the schedule of the
//! co-simulation FMUs, which every master (fmpy, libcosim, the Rust master) reproduces
//! whatever its call order:
//!
//! - the controller samples (q_k, q̇_k) at the start of its step [t_k, t_k+1] and computes
//!   τ_k = law(t_k, q_k, q̇_k), which becomes its output at t_k+1 (a one-step computational
//!   delay: its output never depends directly on its inputs, so Jacobi and Gauss–Seidel
//!   masters give the same run, and there is no algebraic loop);
//! - the plant holds over [t_k, t_k+1] the command it reads at t_k, i.e. τ_{k−1};
//! - the controller's initial output (used over [t_0, t_1]) is law(t_0, q_0, q̇_0).

use crate::Vec6;
use crate::control::Controller;
use crate::error::Result;
use crate::plant::{Flags, Plant};

/// What one communication point shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time t_k, s.
    pub t: f64,
    /// Measured positions, rad.
    pub q: Vec6,
    /// Measured velocities, rad/s.
    pub qd: Vec6,
    /// Desired positions, rad.
    pub q_des: Vec6,
    /// Desired velocities, rad/s.
    pub qd_des: Vec6,
    /// Residual e = q_d − q, rad.
    pub e: Vec6,
    /// Commanded torque τ_k, N·m.
    pub tau_cmd: Vec6,
    /// Torque applied at t_k by the plant (end of the previous step), N·m.
    pub tau_applied: Vec6,
    /// Fault contribution at t_k, N·m.
    pub tau_fault: Vec6,
    /// Plant flags of the previous step.
    pub flags: Flags,
    /// Whether the fault acted at t_k.
    pub fault_active: bool,
}

/// Runs `steps` communication steps of size h from t = 0, calling `observe` at every
/// communication point t_0 … t_steps (the last one without a new step). `tau_cmd` of a
/// sample is the command the plant holds over the step that starts there.
pub fn run<F: FnMut(&Sample)>(
    plant: &mut Plant,
    controller: &mut Controller,
    h: f64,
    steps: usize,
    mut observe: F,
) -> Result<()> {
    let mut at = Cursor::start(plant, controller)?;
    advance(plant, controller, h, steps, &mut at, steps + 1, |s| {
        observe(s);
        false
    })?;
    Ok(())
}

/// Where a closed loop stands between two communication points: the next point k and the
/// command the controller computed at the last one (which the plant holds next). With a
/// copy of the plant and the controller it resumes the loop exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cursor {
    /// The next communication point.
    pub k: usize,
    held: Vec6,
}

impl Cursor {
    /// The loop at t_0: the controller's initial output law(t_0, q_0, q̇_0).
    pub fn start(plant: &Plant, controller: &mut Controller) -> Result<Cursor> {
        Ok(Cursor {
            k: 0,
            held: controller.update(0.0, plant.q(), plant.qd())?,
        })
    }
}

/// Runs the points `at.k` … `until − 1` of a loop of `steps` steps of size h (observing
/// each, then stepping), leaving the plant at t_until; returns early, after the point,
/// when `observe` returns true (whether it did).
pub fn advance<F: FnMut(&Sample) -> bool>(
    plant: &mut Plant,
    controller: &mut Controller,
    h: f64,
    steps: usize,
    at: &mut Cursor,
    until: usize,
    mut observe: F,
) -> Result<bool> {
    for k in at.k..until.min(steps + 1) {
        let t = k as f64 * h;
        let tau = at.held;
        at.held = controller.update(t, plant.q(), plant.qd())?;
        let sp = controller.setpoint();
        let stop = observe(&Sample {
            t,
            q: *plant.q(),
            qd: *plant.qd(),
            q_des: sp.q,
            qd_des: sp.qd,
            e: *controller.error(),
            tau_cmd: tau,
            tau_applied: *plant.tau_applied(),
            tau_fault: *plant.tau_fault(),
            flags: *plant.flags(),
            fault_active: plant.fault_active(),
        });
        at.k = k + 1;
        if stop {
            return Ok(true);
        }
        if k < steps {
            plant.step(t, h, &tau)?;
        }
    }
    Ok(false)
}
