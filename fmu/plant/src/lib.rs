//! # PumaPlant.fmu — the PUMA 560 arm as an FMI 2.0 FMU (co-simulation and model exchange)
//!
//! The physics is `puma`: rtb's PUMA 560 (RNEA / forward dynamics, armature, payload,
//! optional friction), Table 1 torque saturation, position stops, actuator faults. In
//! co-simulation [`puma::plant::Plant`] integrates by RK4 with the commanded torque held over
//! each communication step; in model exchange the importer integrates the states (q, q̇) of
//! [`puma::hybrid::Hybrid`], whose stops and fault window are events. This crate only maps
//! the FMU variables ([`variables`]) onto them; the FMI plumbing is `fmi2-export`, exported
//! for this model by the crate `puma-plant-fmu` (the FMU's shared library).

pub mod variables;

use fmi2_export::{
    EventInfo, Logger, Model, ModelExchangeInfo, ModelInfo, Reader, Store, Terminal, Writer,
};
use puma::fault::{Fault, FaultKind, FaultMode, FaultSpec};
use puma::hybrid::{Evaluation, Hybrid, Modes, Stop};
use puma::kinematics::end_effector;
use puma::model::Limits;
use puma::plant::{Flags, Plant, PlantSettings, PlantState};
use puma::{Mat12, Mat12x6, Model as Robot, Vec6};

use variables::*;

/// The GUID; change it whenever the variable table changes.
pub const GUID: &str = "{8c4e2a3e-5d1b-4a6f-9c3e-1b2a7d5e6f06}";

/// The PumaPlant model.
#[derive(Debug, Clone, Default)]
pub struct PumaPlant {
    plant: Option<Plant>,
    /// The same arm as a hybrid system: the model-exchange state, and in co-simulation the
    /// point at which the state derivatives and the Jacobians are evaluated.
    hybrid: Option<Hybrid>,
    /// Whether the instance runs model exchange.
    exchange: bool,
    /// The last evaluation of the model-exchange dynamics.
    eval: Evaluation,
    /// Telemetry to the puma-logger sidecar (parameter `telemetry`); shared by clones.
    telemetry: puma_telemetry::Telemetry,
    /// The last co-simulation step changed a stop contact (an event for FMI 3.0's event
    /// mode).
    stop_changed: bool,
}

impl PumaPlant {
    /// The plant built from the parameters (after `prepare`).
    pub fn plant(&self) -> Option<&Plant> {
        self.plant.as_ref()
    }
}

fn vec6(s: &[f64]) -> Vec6 {
    Vec6::from_column_slice(&s[..6])
}

fn fault_spec(vars: &Store) -> FaultSpec {
    let kind = match FAULT_KIND
        .name_of(vars.integer(FAULT_KIND_VAR))
        .unwrap_or("none")
    {
        "constant" => FaultKind::Constant,
        "sine" => FaultKind::Sine,
        "exponential" => FaultKind::Exponential,
        "loss" => FaultKind::Loss,
        "free" => FaultKind::Free,
        _ => FaultKind::None,
    };
    let mode = if vars.integer(FAULT_MODE_VAR) == 2 {
        FaultMode::Replace
    } else {
        FaultMode::Add
    };
    FaultSpec {
        kind,
        joint: vars.integer(FAULT_JOINT) as i64,
        amplitude: vars.real1(FAULT_AMPLITUDE),
        t_on: vars.real1(FAULT_T_ON),
        t_off: vars.real1(FAULT_T_OFF),
        omega: vars.real1(FAULT_OMEGA),
        decay: vars.real1(FAULT_DECAY),
        mode,
    }
}

fn write_flags(vars: &mut Store, f: &Flags) {
    vars.boolean_mut(SATURATED)[..6].copy_from_slice(&f.saturated);
    vars.boolean_mut(AT_POSITION_LIMIT)[..6].copy_from_slice(&f.position_limit);
    vars.boolean_mut(OVER_VELOCITY_LIMIT)[..6].copy_from_slice(&f.velocity_limit);
    vars.boolean_mut(OVER_ACCELERATION_LIMIT)[..6].copy_from_slice(&f.acceleration_limit);
}

/// The outputs a co-simulation step writes ([`write_end_effector`] is computed when read).
fn write_step_outputs(vars: &mut Store, p: &Plant) {
    vars.real_mut(Q)[..6].copy_from_slice(p.q().as_slice());
    vars.real_mut(QD)[..6].copy_from_slice(p.qd().as_slice());
    vars.real_mut(QDD)[..6].copy_from_slice(p.qdd().as_slice());
    vars.real_mut(TAU_APPLIED)[..6].copy_from_slice(p.tau_applied().as_slice());
    vars.real_mut(TAU_FAULT)[..6].copy_from_slice(p.tau_fault().as_slice());
    vars.real_mut(TAU_STOP)[..6].copy_from_slice(p.tau_stop().as_slice());
    vars.boolean_mut(FAULT_ACTIVE)[0] = p.fault_active();
    write_flags(vars, p.flags());
}

/// `ee`: forward kinematics of the plant's q (an output computed when read in
/// co-simulation, [`Model::on_demand`]).
fn write_end_effector(vars: &mut Store, p: &Plant) {
    let ee = end_effector(p.model(), p.q()).translation;
    vars.real_mut(EE)[..3].copy_from_slice(ee.as_slice());
}

/// Every output of the plant.
fn write_outputs(vars: &mut Store, p: &Plant) {
    write_step_outputs(vars, p);
    write_end_effector(vars, p);
}

fn read_vec6(r: &mut Reader) -> Result<Vec6, String> {
    Ok(Vec6::from(r.f64_array::<6>()?))
}

fn read_stops(r: &mut Reader) -> Result<[Stop; 6], String> {
    let mut stops = [Stop::Free; 6];
    for st in &mut stops {
        *st = Stop::from_code(r.u8()?).ok_or("invalid stop mode")?;
    }
    Ok(stops)
}

/// What a joint's new stop mode means, for the event log.
fn stop_change(s: Stop) -> &'static str {
    match s {
        Stop::Free => "leaves its stop",
        Stop::Upper => "is held on its stop at +q_max",
        Stop::Lower => "is held on its stop at -q_max",
    }
}

impl Model for PumaPlant {
    const INFO: ModelInfo = ModelInfo {
        name: "PumaPlant",
        guid: GUID,
        description: "PUMA 560 arm (rtb/Corke-Armstrong parameters, recursive Newton-Euler) with payload, Table 1 actuator limits and injectable actuator faults",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: Some((0.0, 6.0, 1e-3)),
        log_categories: &[],
        model_exchange: Some(ModelExchangeInfo {
            states: 12,
            event_indicators: Hybrid::EVENT_INDICATORS,
        }),
        directional_derivatives: true,
    };
    const TERMINALS: &'static [Terminal] = &[Terminal {
        name: "joints",
        description: "The arm's joints: the measured angles and velocities out, the commanded torques in (PumaController's terminal of the same name)",
        members: &[Q, QD, TAU],
    }];
    const EVENT_INDICATORS: &'static str = "Two per joint j, at 2j-1 and 2j: q_max + 1e-10 - q and q + q_max + 1e-10 (rad) while the joint is free (a sign change is a stop contact); while it is held on a stop, that stop's entry is the magnitude of the torque the stop supplies plus 1e-9 (N.m; a sign change is the release)";

    fn variables() -> &'static [fmi2_export::Group] {
        VARIABLES
    }

    fn new() -> Self {
        PumaPlant::default()
    }

    fn prepare(&mut self, vars: &mut Store, _log: &Logger, start_time: f64) -> Result<(), String> {
        let torque: [f64; 6] = core::array::from_fn(|i| vars.real(TAU_MAX)[i]);
        let limits = Limits {
            torque,
            ..Limits::TABLE1
        };
        let robot = Robot::puma560()
            .with_payload(vars.real1(PAYLOAD))
            .and_then(|m| m.with_limits(limits))
            .map_err(|e| e.to_string())?
            .with_friction(vars.boolean(FRICTION));
        let fault = Fault::new(fault_spec(vars)).map_err(|e| e.to_string())?;
        let settings = PlantSettings {
            max_step: vars.real1(STEP_SIZE),
            stops: vars.boolean(STOPS),
        };
        self.hybrid = Some(
            Hybrid::new(
                robot.clone(),
                fault,
                settings.stops,
                vec6(vars.real(Q0)),
                vec6(vars.real(QD0)),
            )
            .map_err(|e| e.to_string())?,
        );
        let mut plant = Plant::new(
            robot,
            fault,
            settings,
            vec6(vars.real(Q0)),
            vec6(vars.real(QD0)),
        )
        .map_err(|e| e.to_string())?;
        plant.initial_flags();
        // Table 1 velocity flags hold at the start too (|qd0| above the limit), as after
        // every step; the acceleration flags start false with qdd = 0.
        let mut start = plant.state();
        let vmax = plant.model().limits().velocity;
        start.flags.velocity_limit = core::array::from_fn(|i| start.v[i].abs() > vmax[i]);
        plant.set_state(&start);
        write_outputs(vars, &plant);
        vars.boolean_mut(FAULT_ACTIVE)[0] = plant.fault().is_active(start_time);
        self.plant = Some(plant);
        Ok(())
    }

    fn do_step(&mut self, vars: &mut Store, log: &Logger, t: f64, h: f64) -> Result<(), String> {
        self.advance(vars, log, t, h, false).map(|_| ())
    }

    fn do_step_until_event(
        &mut self,
        vars: &mut Store,
        log: &Logger,
        t: f64,
        h: f64,
    ) -> Result<f64, String> {
        self.advance(vars, log, t, h, true)
    }

    /// The fault's parameters other than `fault.t_on` are tunable: they act only from t_on
    /// on, so a run restored from a state saved before t_on (the campaign's shared prefix)
    /// may take its own. In co-simulation only: in model exchange the fault window is a time
    /// event the importer has already been told about.
    fn tune(&mut self, vars: &mut Store, _log: &Logger, _t: f64) -> Result<(), String> {
        if self.exchange {
            return Err(
                "the fault parameters can be tuned in co-simulation only; in model exchange set them before initialization".into(),
            );
        }
        let fault = Fault::new(fault_spec(vars)).map_err(|e| e.to_string())?;
        let plant = self.plant.as_mut().ok_or("the plant is not initialized")?;
        plant.set_fault(fault);
        if let Some(h) = self.hybrid.as_mut() {
            h.set_fault(fault);
        }
        Ok(())
    }

    fn terminate(&mut self, _vars: &mut Store, log: &Logger) {
        self.telemetry.finish(log);
    }

    fn on_demand(&mut self, vars: &mut Store, _log: &Logger, _t: f64) {
        if let Some(p) = &self.plant {
            write_end_effector(vars, p);
        }
    }

    fn next_time_event(&self, t: f64) -> Option<f64> {
        // The fault window's edges (the hybrid arm carries the same fault).
        self.hybrid.as_ref().and_then(|h| h.next_event_time(t))
    }

    fn step_event(&self) -> bool {
        self.stop_changed
    }

    fn save(&self, w: &mut Writer) {
        w.bool(self.plant.is_some());
        if let Some(p) = &self.plant {
            let s = p.state();
            for v in [&s.q, &s.v, &s.qdd, &s.tau_applied, &s.tau_fault] {
                w.f64s(v.as_slice());
            }
            for b in [
                &s.flags.saturated,
                &s.flags.position_limit,
                &s.flags.velocity_limit,
                &s.flags.acceleration_limit,
            ] {
                w.bools(b);
            }
            w.bool(s.fault_active);
            for st in s.stops {
                w.u8(st.code());
            }
            w.f64s(s.tau_stop.as_slice());
            // Model exchange: the hybrid arm (built with the plant in `prepare`).
            w.bool(self.exchange);
            if let Some(h) = &self.hybrid {
                w.bool(true);
                let mut x = [0.0; 12];
                h.states(&mut x);
                w.f64s(&x);
                let m = h.modes();
                for st in m.stops {
                    w.u8(st.code());
                }
                w.bool(m.fault_on);
            } else {
                w.bool(false);
            }
        }
    }

    fn load(&mut self, r: &mut Reader) -> Result<(), String> {
        if !r.bool()? {
            self.plant = None;
            return Ok(());
        }
        let s = PlantState {
            q: read_vec6(r)?,
            v: read_vec6(r)?,
            qdd: read_vec6(r)?,
            tau_applied: read_vec6(r)?,
            tau_fault: read_vec6(r)?,
            flags: Flags {
                saturated: r.bool_array()?,
                position_limit: r.bool_array()?,
                velocity_limit: r.bool_array()?,
                acceleration_limit: r.bool_array()?,
            },
            fault_active: r.bool()?,
            stops: read_stops(r)?,
            tau_stop: read_vec6(r)?,
        };
        self.plant
            .as_mut()
            .ok_or("the state needs an initialized plant")?
            .set_state(&s);
        self.exchange = r.bool()?;
        if r.bool()? {
            let x: [f64; 12] = r.f64_array()?;
            let stops = read_stops(r)?;
            let fault_on = r.bool()?;
            let h = self
                .hybrid
                .as_mut()
                .ok_or("the state needs an initialized plant")?;
            h.set_states(&x).map_err(|e| e.to_string())?;
            h.set_modes(Modes { stops, fault_on });
        }
        Ok(())
    }

    fn evaluate(&mut self, vars: &mut Store, t: f64) -> Result<(), String> {
        let exchange = self.exchange;
        let h = self.sync_hybrid(vars, t)?;
        let e = h.evaluate(t);
        let mut dx = [0.0; 12];
        h.derivatives(&e, &mut dx);
        vars.real_mut(DER_Q)[..6].copy_from_slice(&dx[..6]);
        vars.real_mut(DER_QD)[..6].copy_from_slice(&dx[6..]);
        if exchange {
            write_exchange_outputs(vars, h, &e);
        }
        self.eval = e;
        Ok(())
    }

    fn start_model_exchange(
        &mut self,
        vars: &mut Store,
        log: &Logger,
        _t: f64,
    ) -> Result<(), String> {
        self.exchange = true;
        if !vars.string(TELEMETRY).trim().is_empty() {
            log.warning(
                "telemetry streams in co-simulation only; this model-exchange instance sends nothing",
            );
        }
        Ok(())
    }

    fn states(&self, x: &mut [f64]) {
        if let Some(h) = &self.hybrid {
            h.states(x);
        }
    }

    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        self.hybrid
            .as_mut()
            .ok_or("the plant is not initialized")?
            .set_states(x)
            .map_err(|e| e.to_string())
    }

    fn derivatives(&self, dx: &mut [f64]) {
        if let Some(h) = &self.hybrid {
            h.derivatives(&self.eval, dx);
        }
    }

    fn event_indicators(&self, z: &mut [f64]) {
        if let Some(h) = &self.hybrid {
            h.event_indicators(&self.eval, z);
        }
    }

    fn nominals(&self, n: &mut [f64]) {
        n.fill(1.0); // rad and rad/s of order 1
    }

    fn event_update(
        &mut self,
        vars: &mut Store,
        log: &Logger,
        t: f64,
    ) -> Result<EventInfo, String> {
        let h = self.hybrid.as_mut().ok_or("the plant is not initialized")?;
        h.set_command(&vec6(vars.real(TAU)))
            .map_err(|e| e.to_string())?;
        let before = h.modes();
        let resolution = h.event_update(t);
        let after = h.modes();
        if log.wants("logEvents") {
            if before.fault_on != after.fault_on {
                log.event(&format!(
                    "t = {t:.9} s: {} fault on joint {} {}",
                    h.fault().kind().name(),
                    h.fault().joint_index() + 1,
                    if after.fault_on { "starts" } else { "ends" }
                ));
            }
            for i in 0..6 {
                if before.stops[i] != after.stops[i] {
                    log.event(&format!(
                        "t = {t:.9} s: joint {} {}",
                        i + 1,
                        stop_change(after.stops[i])
                    ));
                }
            }
            if resolution.energy_change != 0.0 {
                log.event(&format!(
                    "t = {t:.9} s: impact, stop impulses {:?} N.m.s, kinetic energy {:+.6e} J",
                    resolution.impulse.as_slice(),
                    resolution.energy_change
                ));
            }
        }
        Ok(EventInfo {
            values_changed: resolution.changed,
            next_event_time: h.next_event_time(t),
            ..EventInfo::default()
        })
    }

    fn directional_derivative(
        &mut self,
        vars: &mut Store,
        t: f64,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), String> {
        let exchange = self.exchange;
        let (a, b) = self.sync_hybrid(vars, t)?.jacobian(t);
        let layout = layout();
        let column = |vr: u32| -> Result<Known, String> {
            match layout.slot(vr) {
                Some(s) if s.group == Q => Ok(Known::State(s.element)),
                Some(s) if s.group == QD => Ok(Known::State(6 + s.element)),
                Some(s) if s.group == TAU => Ok(Known::Input(s.element)),
                _ => Err(format!(
                    "{} is not a known of PumaPlant's derivatives: the knowns are the states q, qd and the input tau",
                    layout.name(vr)
                )),
            }
        };
        for &k in knowns {
            column(k)?;
        }
        for (u, o) in unknowns.iter().zip(out.iter_mut()) {
            let row = match layout.slot(*u) {
                Some(s) if s.group == DER_Q => Row::Derivative(s.element),
                Some(s) if s.group == DER_QD || s.group == QDD && exchange => {
                    Row::Derivative(6 + s.element)
                }
                Some(s) if s.group == Q => Row::State(s.element),
                Some(s) if s.group == QD => Row::State(6 + s.element),
                _ => {
                    return Err(format!(
                        "{} has no directional derivative: the unknowns are der(q), der(qd){} and the states q, qd",
                        layout.name(*u),
                        if exchange { ", qdd" } else { "" }
                    ));
                }
            };
            let mut sum = 0.0;
            for (&k, s) in knowns.iter().zip(seed) {
                sum += s * row.entry(column(k)?, &a, &b);
            }
            *o = sum;
        }
        Ok(())
    }
}

/// A known of the directional derivatives: state k of x = (q, q̇), or command k.
#[derive(Debug, Clone, Copy)]
enum Known {
    State(usize),
    Input(usize),
}

/// An unknown: ẋ_k, or the state x_k itself.
#[derive(Debug, Clone, Copy)]
enum Row {
    Derivative(usize),
    State(usize),
}

impl Row {
    fn entry(self, c: Known, a: &Mat12, b: &Mat12x6) -> f64 {
        match (self, c) {
            (Row::Derivative(i), Known::State(j)) => a[(i, j)],
            (Row::Derivative(i), Known::Input(j)) => b[(i, j)],
            (Row::State(i), Known::State(j)) => (i == j) as u8 as f64,
            (Row::State(_), Known::Input(_)) => 0.0,
        }
    }
}

/// The variables' layout, built once.
fn layout() -> &'static fmi2_export::Layout {
    static LAYOUT: std::sync::OnceLock<fmi2_export::Layout> = std::sync::OnceLock::new();
    LAYOUT.get_or_init(|| fmi2_export::Layout::new(VARIABLES))
}

impl PumaPlant {
    /// The co-simulation step, whole or (`until_event`) ended at the first stop event;
    /// returns the time reached.
    fn advance(
        &mut self,
        vars: &mut Store,
        log: &Logger,
        t: f64,
        h: f64,
        until_event: bool,
    ) -> Result<f64, String> {
        let plant = self.plant.as_mut().ok_or("the plant is not initialized")?;
        // First step: connect (if `telemetry` is set) and send the outputs at t0.
        self.telemetry
            .begin(log, vars, &Self::INFO, VARIABLES, TELEMETRY, t);
        let tau = vec6(vars.real(TAU));
        let was_active = plant.fault_active();
        let was_saturated = plant.flags().saturated;
        let was_held = *plant.stops();
        let reached = if until_event {
            plant
                .step_until_event(t, h, &tau)
                .map_err(|e| e.to_string())?
        } else {
            plant.step(t, h, &tau).map_err(|e| e.to_string())?;
            t + h
        };
        // A contact, an impact or a release in the step: an event for FMI 3.0's event mode.
        self.stop_changed = plant.events().count > 0;
        if plant.events().truncated > 0 {
            log.warning(&format!(
                "step to t = {:.6} s: a substep met more than {} stop events; the rest of it was integrated without locating them",
                reached,
                puma::plant::MAX_EVENTS_PER_SUBSTEP
            ));
        }
        if log.wants("logEvents") && plant.events().count > 0 {
            for (i, (&now, &before)) in plant.stops().iter().zip(was_held.iter()).enumerate() {
                if now != before {
                    log.event(&format!(
                        "t = {:.6} s: joint {} {}",
                        reached,
                        i + 1,
                        stop_change(now)
                    ));
                }
            }
            let e = plant.events();
            log.event(&format!(
                "step to t = {:.6} s: {} stop event(s), kinetic energy {:+.6e} J at the impacts",
                reached, e.count, e.energy_change
            ));
        }
        if plant.fault_active() != was_active && log.wants("logEvents") {
            let (on, off) = plant.fault().window();
            let what = if plant.fault_active() {
                "starts"
            } else {
                "ends"
            };
            log.event(&format!(
                "t = {:.6} s: {} fault on joint {} {what} (window {on} s to {off} s)",
                reached,
                plant.fault().kind().name(),
                plant.fault().joint_index() + 1
            ));
        }
        if log.wants("logEvents") {
            for i in 0..6 {
                if plant.flags().saturated[i] && !was_saturated[i] {
                    log.event(&format!(
                        "t = {:.6} s: joint {} saturates (|tau| = {:.1} > {} N.m)",
                        t,
                        i + 1,
                        tau[i].abs(),
                        plant.model().limits().torque[i]
                    ));
                }
            }
        }
        write_step_outputs(vars, plant);
        if self.telemetry.sending() {
            // The frame carries every output.
            write_end_effector(vars, plant);
        }
        self.telemetry.send(log, vars, reached);
        Ok(reached)
    }

    /// The hybrid arm at the current point with the current command: in model exchange
    /// its own state; in co-simulation the plant's state after the last step, with the
    /// stop modes of its flags and the fault window of its time.
    fn sync_hybrid(&mut self, vars: &Store, t: f64) -> Result<&mut Hybrid, String> {
        let h = self.hybrid.as_mut().ok_or("the plant is not initialized")?;
        if !self.exchange
            && let Some(p) = &self.plant
        {
            let mut x = [0.0; 12];
            x[..6].copy_from_slice(p.q().as_slice());
            x[6..].copy_from_slice(p.qd().as_slice());
            h.set_states(&x).map_err(|e| e.to_string())?;
            h.set_modes(Modes {
                stops: *p.stops(),
                fault_on: p.fault().is_active(t),
            });
        }
        h.set_command(&vec6(vars.real(TAU)))
            .map_err(|e| e.to_string())?;
        Ok(h)
    }
}

/// The outputs of model exchange at the current point.
fn write_exchange_outputs(vars: &mut Store, h: &Hybrid, e: &Evaluation) {
    vars.real_mut(Q)[..6].copy_from_slice(h.q().as_slice());
    vars.real_mut(QD)[..6].copy_from_slice(h.qd().as_slice());
    vars.real_mut(QDD)[..6].copy_from_slice(e.qdd.as_slice());
    vars.real_mut(TAU_APPLIED)[..6].copy_from_slice(e.applied.as_slice());
    let fault = e.applied - e.healthy;
    vars.real_mut(TAU_FAULT)[..6].copy_from_slice(fault.as_slice());
    vars.real_mut(TAU_STOP)[..6].copy_from_slice(e.stop_torque.as_slice());
    let ee = end_effector(h.model(), h.q()).translation;
    vars.real_mut(EE)[..3].copy_from_slice(ee.as_slice());
    let modes = h.modes();
    vars.boolean_mut(FAULT_ACTIVE)[0] = modes.fault_on;
    let lim = h.model().limits();
    let flags = Flags {
        saturated: e.saturated,
        position_limit: core::array::from_fn(|i| {
            modes.stops[i] != Stop::Free || h.q()[i].abs() >= lim.position[i]
        }),
        velocity_limit: core::array::from_fn(|i| h.qd()[i].abs() > lim.velocity[i]),
        acceleration_limit: core::array::from_fn(|i| e.qdd[i].abs() > lim.acceleration[i]),
    };
    write_flags(vars, &flags);
}
