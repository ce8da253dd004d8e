//! # PumaPlant.fmu — the PUMA 560 arm as an FMI 2.0 co-simulation FMU
//!
//! The physics is [`puma::plant::Plant`]: rtb's PUMA 560 (RNEA / forward dynamics, armature,
//! payload, optional friction), Table 1 torque saturation, position stops, actuator faults,
//! RK4 with the commanded torque held over each communication step. This crate only maps
//! the FMU variables ([`variables`]) onto it; the FMI plumbing is `fmi2-export`, exported
//! for this model by the crate `puma-plant-fmu` (the FMU's shared library).

pub mod variables;

use fmi2_export::{Logger, Model, ModelInfo, Reader, Store, Writer};
use puma::fault::{Fault, FaultKind, FaultMode, FaultSpec};
use puma::kinematics::end_effector;
use puma::model::Limits;
use puma::plant::{Flags, Plant, PlantSettings, PlantState};
use puma::{Model as Robot, Vec6};

use variables::*;

/// The GUID; change it whenever the variable table changes.
pub const GUID: &str = "{8c4e2a3e-5d1b-4a6f-9c3e-1b2a7d5e6f03}";

/// The PumaPlant model.
#[derive(Debug, Clone, Default)]
pub struct PumaPlant {
    plant: Option<Plant>,
    /// Telemetry to the puma-logger sidecar (parameter `telemetry`); shared by clones.
    telemetry: puma_telemetry::Telemetry,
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

fn write_outputs(vars: &mut Store, p: &Plant) {
    vars.real_mut(Q)[..6].copy_from_slice(p.q().as_slice());
    vars.real_mut(QD)[..6].copy_from_slice(p.qd().as_slice());
    vars.real_mut(QDD)[..6].copy_from_slice(p.qdd().as_slice());
    vars.real_mut(TAU_APPLIED)[..6].copy_from_slice(p.tau_applied().as_slice());
    vars.real_mut(TAU_FAULT)[..6].copy_from_slice(p.tau_fault().as_slice());
    let ee = end_effector(p.model(), p.q()).translation;
    vars.real_mut(EE)[..3].copy_from_slice(ee.as_slice());
    vars.boolean_mut(FAULT_ACTIVE)[0] = p.fault_active();
    write_flags(vars, p.flags());
}

fn read_vec6(r: &mut Reader) -> Result<Vec6, String> {
    Ok(Vec6::from(r.f64_array::<6>()?))
}

impl Model for PumaPlant {
    const INFO: ModelInfo = ModelInfo {
        name: "PumaPlant",
        guid: GUID,
        description: "PUMA 560 arm (rtb/Corke-Armstrong parameters, recursive Newton-Euler) with payload, Table 1 actuator limits and injectable actuator faults",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: Some((0.0, 6.0, 1e-3)),
        log_categories: &[],
    };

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
        let plant = self.plant.as_mut().ok_or("the plant is not initialized")?;
        // First step: connect (if `telemetry` is set) and send the outputs at t0.
        self.telemetry
            .begin(log, vars, &Self::INFO, VARIABLES, TELEMETRY, t);
        let tau = vec6(vars.real(TAU));
        let was_active = plant.fault_active();
        let was_saturated = plant.flags().saturated;
        plant.step(t, h, &tau).map_err(|e| e.to_string())?;
        if plant.fault_active() != was_active && log.wants("logEvents") {
            let (on, off) = plant.fault().window();
            let what = if plant.fault_active() {
                "starts"
            } else {
                "ends"
            };
            log.event(&format!(
                "t = {:.6} s: {} fault on joint {} {what} (window {on} s to {off} s)",
                t + h,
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
        write_outputs(vars, plant);
        self.telemetry.send(log, vars, t + h);
        Ok(())
    }

    fn terminate(&mut self, _vars: &mut Store, log: &Logger) {
        self.telemetry.finish(log);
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
        };
        self.plant
            .as_mut()
            .ok_or("the state needs an initialized plant")?
            .set_state(&s);
        Ok(())
    }
}
