//! The simulated arm: dynamics, actuator saturation, faults, mechanical stops and limit
//! flags, advanced by RK4 over one communication step with the commanded torque held.
//!
//! Per step [t, t + h] with command τ_c:
//! 1. healthy torque τ_s = clamp(τ_c, ±τ_max) (Table 1), always;
//! 2. applied torque τ(t′) = fault(t′, τ_s), evaluated at every RK4 stage time t′; the
//!    fault window is a mode of each substep, decided at its midpoint;
//! 3. q̈ from the dynamics with the joints held on their stops held ([`crate::stops`]);
//!    RK4 with `substeps` = ⌈h / max_step⌉ equal steps;
//! 4. the stops as events, with the law model exchange uses: when an event indicator of
//!    [`crate::stops`] changes sign over a substep, its root is found on the RK4 step to
//!    machine precision (the step taken again from the substep's start, with the step size
//!    bracketed by the Illinois method), the stop law acts there (impacts, hold, release),
//!    and the integration starts again from that instant to the end of the substep, as an
//!    event-locating integrator would. A new command at the start of a step or a fault
//!    window edge at a substep boundary may make a held joint's stop pull: the indicators
//!    are checked there too.
//!
//! Velocity and acceleration limits of Table 1 are not enforced by the physics (a real motor
//! has no such wall); they are reported by flags, as is a stop contact and saturation.

use crate::Vec6;
use crate::dynamics::{Data, forward_dynamics};
use crate::error::{PumaError, Result, finite};
use crate::fault::Fault;
use crate::integrate::rk4_step;
use crate::model::{Model, NJ};
use crate::stops::{self, Stop, Stops};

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

/// The stop events of one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepEvents {
    /// Instants at which the stop law acted (contacts, releases).
    pub count: u32,
    /// Sum of the kinetic-energy changes at the impacts, J (never positive).
    pub energy_change: f64,
    /// Substeps that met more events than [`MAX_EVENTS_PER_SUBSTEP`] and finished without
    /// locating the rest (never seen; reported by the FMU as a warning).
    pub truncated: u32,
}

/// Events one substep locates at most.
pub const MAX_EVENTS_PER_SUBSTEP: usize = 4 * stops::INDICATORS;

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
    /// The joints held on their stops.
    pub stops: Stops,
    /// The torque the stops supply at the end of the last step, N·m (0 on free joints).
    pub tau_stop: Vec6,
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
    stops: Stops,
    tau_stop: Vec6,
    events: StepEvents,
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
            stops: [Stop::Free; NJ],
            tau_stop: Vec6::zeros(),
            events: StepEvents::default(),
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
    /// The joints held on their stops.
    pub fn stops(&self) -> &Stops {
        &self.stops
    }
    /// The torque the stops supply at the end of the last step, N·m (0 on free joints).
    pub fn tau_stop(&self) -> &Vec6 {
        &self.tau_stop
    }
    /// The stop events of the last step.
    pub fn events(&self) -> StepEvents {
        self.events
    }
    /// The model.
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
            stops: self.stops,
            tau_stop: self.tau_stop,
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
        self.stops = s.stops;
        self.tau_stop = s.tau_stop;
    }

    /// Flags for the initial state (position stops only; nothing else has happened yet).
    pub fn initial_flags(&mut self) {
        self.flags.position_limit = self.at_stops(&self.q);
    }

    /// Joints held on a stop or at or past one.
    fn at_stops(&self, q: &Vec6) -> [bool; NJ] {
        let qmax = self.model.limits().position;
        core::array::from_fn(|i| self.stops[i] != Stop::Free || q[i].abs() >= qmax[i])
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
        self.advance(t, h, tau, false).map(|_| ())
    }

    /// As [`Plant::step`], but ends at the first stop event after t (a contact, an impact,
    /// a release), once the stop law has acted there: returns the time reached, t + h when
    /// no event came first (an FMI 3.0 importer's early return).
    pub fn step_until_event(&mut self, t: f64, h: f64, tau: &Vec6) -> Result<f64> {
        self.advance(t, h, tau, true)
    }

    fn advance(&mut self, t: f64, h: f64, tau: &Vec6, until_event: bool) -> Result<f64> {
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
        let dt = h / substeps as f64;
        let mut q = self.q;
        let mut v = self.v;
        let mut held = self.stops;
        let mut events = StepEvents::default();
        let model = &self.model;
        let data = &mut self.data;
        let fault = &self.fault;
        let enabled = self.settings.stops;
        let mut previous_mode = None;
        let (mut t_end, mut span) = (t + h, h);
        for k in 0..substeps {
            let tk = t + dt * k as f64;
            // The window is a mode of each substep (decided at its midpoint), its shape a
            // function of the stage time.
            let active = fault.is_active(tk + 0.5 * dt);
            let substep = Substep {
                model,
                fault,
                active,
                healthy: &healthy,
            };
            if enabled && previous_mode != Some(active) {
                // A new command or a window edge: a held joint's stop may now have to pull.
                substep.resolve(data, tk, &mut q, &mut v, &mut held, &mut events);
            }
            previous_mode = Some(active);
            if enabled {
                let first = substep.integrate(
                    data,
                    tk,
                    dt,
                    &mut q,
                    &mut v,
                    &mut held,
                    &mut events,
                    until_event,
                );
                if let Some(te) = first {
                    (t_end, span) = (te, te - t);
                    break;
                }
            } else {
                (q, v) = rk4_step(tk, dt, &q, &v, |ts, qs, vs| substep.free(data, ts, qs, vs));
            }
        }
        if q.iter().chain(v.iter()).any(|x| !x.is_finite()) {
            return Err(PumaError::NotFinite {
                name: "plant state after step",
                value: f64::NAN,
            });
        }
        self.qdd = (v - self.v) / span;
        self.q = q;
        self.v = v;
        self.stops = held;
        self.events = events;
        self.tau_applied = fault.apply(t_end, &healthy);
        self.tau_fault = self.tau_applied - healthy;
        self.fault_active = fault.is_active(t_end);
        self.tau_stop = if stops::any_held(&held) {
            stops::held_dynamics(model, data, &q, &v, &self.tau_applied, &held).1
        } else {
            Vec6::zeros()
        };
        let lim = model.limits();
        self.flags = Flags {
            saturated,
            position_limit: self.at_stops(&q),
            velocity_limit: core::array::from_fn(|i| v[i].abs() > lim.velocity[i]),
            acceleration_limit: core::array::from_fn(|i| self.qdd[i].abs() > lim.acceleration[i]),
        };
        Ok(t_end)
    }
}

/// One substep's dynamics: the command, the fault in its mode for the substep.
struct Substep<'a> {
    model: &'a Model,
    fault: &'a Fault,
    active: bool,
    healthy: &'a Vec6,
}

/// Iterations of the event location (the Illinois method converges superlinearly; this
/// bounds a degenerate case, after which the bracket is still valid).
const LOCATE_ITERATIONS: usize = 200;

impl Substep<'_> {
    /// The torque acting at time ts.
    #[inline]
    fn torque(&self, ts: f64) -> Vec6 {
        self.fault.apply_when(self.active, ts, self.healthy)
    }

    /// q̈ with no joint held.
    #[inline]
    fn free(&self, data: &mut Data, ts: f64, q: &Vec6, v: &Vec6) -> Vec6 {
        forward_dynamics(self.model, data, q, v, &self.torque(ts))
    }

    /// One RK4 step of size dt from (ts, q, v) with the joints `held` held.
    #[inline]
    fn rk4(
        &self,
        data: &mut Data,
        ts: f64,
        dt: f64,
        q: &Vec6,
        v: &Vec6,
        held: &Stops,
    ) -> (Vec6, Vec6) {
        if stops::any_held(held) {
            rk4_step(ts, dt, q, v, |tt, qs, vs| {
                stops::held_dynamics(self.model, data, qs, vs, &self.torque(tt), held).0
            })
        } else {
            rk4_step(ts, dt, q, v, |tt, qs, vs| self.free(data, tt, qs, vs))
        }
    }

    /// The smallest event indicator at (ts, q, v).
    #[inline]
    fn margin(&self, data: &mut Data, ts: f64, q: &Vec6, v: &Vec6, held: &Stops) -> f64 {
        stops::min_indicator(self.model, data, q, v, &self.torque(ts), held)
    }

    /// The stop law at time ts (nothing while every indicator is positive).
    fn resolve(
        &self,
        data: &mut Data,
        ts: f64,
        q: &mut Vec6,
        v: &mut Vec6,
        held: &mut Stops,
        events: &mut StepEvents,
    ) {
        let before = *held;
        let r = stops::resolve(self.model, data, q, v, &self.torque(ts), held);
        if r.changed || *held != before {
            events.count += 1;
            events.energy_change += r.energy_change;
        }
    }

    /// Integrates [ts, ts + dt], stopping at every event inside it: the first sign change of
    /// an indicator is located on the RK4 step, the stop law acts there, and the
    /// integration goes on from that instant, or, with `until_event`, ends there (the time
    /// of that event is returned; `None` when the substep ran to its end).
    #[allow(clippy::too_many_arguments)]
    fn integrate(
        &self,
        data: &mut Data,
        ts: f64,
        dt: f64,
        q: &mut Vec6,
        v: &mut Vec6,
        held: &mut Stops,
        events: &mut StepEvents,
        until_event: bool,
    ) -> Option<f64> {
        let end = ts + dt;
        let mut start = ts;
        let mut span = dt;
        // Every event makes at least one joint switch; a bound keeps a degenerate case from
        // looping.
        for _ in 0..=MAX_EVENTS_PER_SUBSTEP {
            let (qn, vn) = self.rk4(data, start, span, q, v, held);
            let g_end = self.margin(data, start + span, &qn, &vn, held);
            if g_end > 0.0 {
                (*q, *v) = (qn, vn);
                return None;
            }
            let theta = self.locate(data, start, span, q, v, held, g_end);
            (*q, *v) = self.rk4(data, start, theta, q, v, held);
            start += theta;
            self.resolve(data, start, q, v, held, events);
            span = end - start;
            if until_event && span > 0.0 {
                return Some(start);
            }
            if span <= 0.0 {
                return None;
            }
        }
        // Never seen: finish the substep without further events, and say so.
        events.truncated += 1;
        (*q, *v) = self.rk4(data, start, span, q, v, held);
        None
    }

    /// The step size θ ∈ (0, span] at which the smallest indicator first reaches zero on
    /// the RK4 step from (start, q, v), to machine precision (the returned θ is the end of
    /// the final bracket, where the indicator is no longer positive).
    #[allow(clippy::too_many_arguments)]
    fn locate(
        &self,
        data: &mut Data,
        start: f64,
        span: f64,
        q: &Vec6,
        v: &Vec6,
        held: &Stops,
        g_span: f64,
    ) -> f64 {
        let g = |theta: f64, data: &mut Data| {
            let (qs, vs) = self.rk4(data, start, theta, q, v, held);
            self.margin(data, start + theta, &qs, &vs, held)
        };
        let (mut lo, mut g_lo) = (0.0, self.margin(data, start, q, v, held));
        let (mut hi, mut g_hi) = (span, g_span);
        if g_lo <= 0.0 {
            return f64::MIN_POSITIVE.max(span * f64::EPSILON);
        }
        let mut last_side = 0i8;
        for _ in 0..LOCATE_ITERATIONS {
            if hi - lo <= 2.0 * f64::EPSILON * (start.abs() + hi) {
                break;
            }
            // Regula falsi with the Illinois halving of the stale end's value.
            let mut theta = hi - g_hi * (hi - lo) / (g_hi - g_lo);
            if !(theta > lo && theta < hi) {
                theta = 0.5 * (lo + hi);
            }
            let g_theta = g(theta, data);
            if g_theta > 0.0 {
                (lo, g_lo) = (theta, g_theta);
                if last_side == 1 {
                    g_hi *= 0.5;
                }
                last_side = 1;
            } else {
                (hi, g_hi) = (theta, g_theta);
                if last_side == -1 {
                    g_lo *= 0.5;
                }
                last_side = -1;
            }
        }
        hi
    }
}
