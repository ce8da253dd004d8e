//! The same scenario without FMUs: `puma-plant` and `puma-controller` linked as Rust
//! libraries.
//!
//! The parameters go through each model's own `fmi2-export` instance
//! ([`fmi2_export::Instance`]): the same value references, range and enumeration checks,
//! and the same `prepare` (parameter validation, gain design) as in the exported FMU.
//! The instance logs through the same C callback the `fmi` crate gives an FMU, so errors
//! read the same in both modes. After initialization the built [`Plant`] and
//! [`Controller`] are cloned out and run by [`puma::closed_loop::run`].
//!
//! The rows have the columns of the FMU run that [`puma::closed_loop::Sample`] holds, with
//! the FMU outputs' names and meaning. In particular `controller.e` is, as the FMU output,
//! the residual the law used at its last sample: at t_k (k ≥ 1) the e of t_{k−1}.

use anyhow::{Context, Result};
use fmi2_export::{Instance, Logger, Model, Status};
use puma::closed_loop::{self, Cursor, Sample};
use puma::control::Controller;
use puma::plant::Plant;
use puma_controller::PumaController;
use puma_plant::PumaPlant;

use puma::fault::FaultKind;
use puma::metrics::FaultWindow;

use crate::assign::{Assignment, Setting, Value};
use crate::experiment::Experiment;
use crate::measure::{Loop, RunInputs};
use crate::messages;
use crate::output::{Column, ColumnKind};
use crate::points::{Measured, Meter, Point};
use crate::reference::{Reference, Residual};
use crate::table::{Causality, VariableTable};
use crate::{CONTROLLER, PLANT};

/// A value of a [`Sample`] that has an FMU output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Source {
    Q(usize),
    Qd(usize),
    TauApplied(usize),
    TauFault(usize),
    FaultActive,
    Saturated(usize),
    PositionLimit(usize),
    VelocityLimit(usize),
    AccelerationLimit(usize),
    Tau(usize),
    QDes(usize),
    QdDes(usize),
    E(usize),
}

fn plant_source(group: &str, i: usize) -> Option<Source> {
    Some(match group {
        "q" => Source::Q(i),
        "qd" => Source::Qd(i),
        "tau_applied" => Source::TauApplied(i),
        "tau_fault" => Source::TauFault(i),
        "fault_active" => Source::FaultActive,
        "saturated" => Source::Saturated(i),
        "at_position_limit" => Source::PositionLimit(i),
        "over_velocity_limit" => Source::VelocityLimit(i),
        "over_acceleration_limit" => Source::AccelerationLimit(i),
        _ => return None,
    })
}

fn controller_source(group: &str, i: usize) -> Option<Source> {
    Some(match group {
        "tau" => Source::Tau(i),
        "q_des" => Source::QDes(i),
        "qd_des" => Source::QdDes(i),
        "e" => Source::E(i),
        _ => return None,
    })
}

fn check(instance: &str, status: Status, what: impl FnOnce() -> String) -> Result<()> {
    match status {
        Status::Ok | Status::Warning => Ok(()),
        s => Err(messages::failure(instance, &what(), &format!("fmi2{s:?}"))),
    }
}

/// A linked model's instance, logging like an FMU under `name`.
fn instance<M: Model>(name: &str) -> Instance<M> {
    messages::install();
    let log = Logger::new(
        Some(fmi::fmi2::binding::logger::callback_logger_handler),
        core::ptr::null_mut(),
        name,
        false,
        M::INFO.log_categories,
    );
    Instance::new(log)
}

fn apply<M: Model>(inst: &mut Instance<M>, name: &str, settings: &[Setting]) -> Result<()> {
    for s in settings {
        let vr = [s.vr];
        let st = match &s.value {
            Value::Real(x) => inst.set_real(&vr, &[*x]),
            Value::Integer(x) => inst.set_integer(&vr, &[*x]),
            Value::Boolean(x) => inst.set_boolean(&vr, &[*x as i32]),
            Value::String(x) => inst.set_string(&vr, &[Some(std::ffi::CString::new(x.as_str())?)]),
        };
        check(name, st, || format!("setting {} = {}", s.name, s.value))?;
    }
    Ok(())
}

/// The native closed loop: the row layout and the model builder.
#[derive(Debug, Clone)]
pub struct Native {
    columns: Vec<Column>,
    sources: Vec<Source>,
    plant: VariableTable,
    controller: VariableTable,
}

impl Default for Native {
    fn default() -> Self {
        Native::new()
    }
}

impl Native {
    /// The tables of both linked models and the columns a [`Sample`] can fill.
    pub fn new() -> Native {
        let plant = VariableTable::plant();
        let controller = VariableTable::controller();
        let mut columns = vec![Column::time()];
        let mut sources = Vec::new();
        for (table, prefix, pick) in [
            (
                &plant,
                PLANT,
                plant_source as fn(&str, usize) -> Option<Source>,
            ),
            (&controller, CONTROLLER, controller_source),
        ] {
            for v in table.outputs() {
                let (group, i) = match v.array_element() {
                    Some((g, k)) => (g, k - 1),
                    None => (v.name.as_str(), 0),
                };
                if let Some(src) = pick(group, i) {
                    let kind = match v.kind {
                        crate::table::Kind::Boolean => ColumnKind::Boolean,
                        _ => ColumnKind::Real,
                    };
                    columns.push(Column {
                        name: format!("{prefix}.{}", v.name),
                        kind,
                    });
                    sources.push(src);
                }
            }
        }
        Native {
            columns,
            sources,
            plant,
            controller,
        }
    }

    /// The row layout: `time`, then the FMU output columns a [`Sample`] holds, in the
    /// order of the FMU run.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }
    /// The plant's variables.
    pub fn plant_table(&self) -> &VariableTable {
        &self.plant
    }
    /// The controller's variables.
    pub fn controller_table(&self) -> &VariableTable {
        &self.controller
    }

    /// Applies the parameters to fresh instances of both models, initializes them as the
    /// master initializes the FMUs (the controller's q, qd inputs are the plant's initial
    /// outputs) and returns copies of the built plant and controller.
    pub fn build(
        &self,
        exp: &Experiment,
        plant_settings: &[Assignment],
        controller_settings: &[Assignment],
    ) -> Result<(Plant, Controller)> {
        let ps = self
            .plant
            .resolve_all(plant_settings)
            .context("in --set-plant")?;
        let cs = self
            .controller
            .resolve_all(controller_settings)
            .context("in --set-controller")?;
        let mut p = instance::<PumaPlant>(PLANT);
        let mut c = instance::<PumaController>(CONTROLLER);
        apply(&mut p, PLANT, &ps)?;
        apply(&mut c, CONTROLLER, &cs)?;
        let stop = Some(exp.t_end());
        check(PLANT, p.setup_experiment(0.0, stop), || {
            "fmi2SetupExperiment".into()
        })?;
        check(CONTROLLER, c.setup_experiment(0.0, stop), || {
            "fmi2SetupExperiment".into()
        })?;
        check(PLANT, p.enter_initialization(), || {
            "fmi2EnterInitializationMode".into()
        })?;
        check(CONTROLLER, c.enter_initialization(), || {
            "fmi2EnterInitializationMode".into()
        })?;
        let mut from = self.plant.require_array("q", 6, Causality::Output)?;
        from.extend(self.plant.require_array("qd", 6, Causality::Output)?);
        let mut to = self.controller.require_array("q", 6, Causality::Input)?;
        to.extend(self.controller.require_array("qd", 6, Causality::Input)?);
        let mut state = [0.0; 12];
        check(PLANT, p.get_real(&from, &mut state), || {
            "fmi2GetReal(q[1..6], qd[1..6])".into()
        })?;
        check(CONTROLLER, c.set_real(&to, &state), || {
            "fmi2SetReal(q[1..6], qd[1..6])".into()
        })?;
        check(PLANT, p.exit_initialization(), || {
            "fmi2ExitInitializationMode".into()
        })?;
        check(CONTROLLER, c.exit_initialization(), || {
            "fmi2ExitInitializationMode".into()
        })?;
        let plant = p
            .model()
            .plant()
            .context("the plant model has no plant after initialization")?
            .clone();
        let controller = c
            .model()
            .controller()
            .context("the controller model has no controller after initialization")?
            .clone();
        Ok((plant, controller))
    }

    /// Builds both ([`Native::build`]) and runs [`closed_loop::run`] over the experiment,
    /// calling `observe` with one row per communication point (see [`Native::columns`]).
    /// The first error of `observe` stops the recording and is returned.
    pub fn run<F>(
        &self,
        exp: &Experiment,
        plant_settings: &[Assignment],
        controller_settings: &[Assignment],
        mut observe: F,
    ) -> Result<()>
    where
        F: FnMut(&[f64]) -> Result<()>,
    {
        let (mut plant, mut controller) = self.build(exp, plant_settings, controller_settings)?;
        let fault_at_start = plant.fault().is_active(0.0);
        let mut row = Vec::with_capacity(self.columns.len());
        let mut prev_e: Option<puma::Vec6> = None;
        let mut failed: Option<anyhow::Error> = None;
        let mut k = 0usize;
        closed_loop::run(
            &mut plant,
            &mut controller,
            exp.step(),
            exp.steps(),
            |s: &Sample| {
                if failed.is_some() {
                    return;
                }
                let e = prev_e.unwrap_or(s.e);
                row.clear();
                row.push(s.t);
                for src in &self.sources {
                    let b = |x: bool| x as i32 as f64;
                    row.push(match *src {
                        Source::Q(i) => s.q[i],
                        Source::Qd(i) => s.qd[i],
                        Source::TauApplied(i) => s.tau_applied[i],
                        Source::TauFault(i) => s.tau_fault[i],
                        // The FMU reports the fault at the start time from its window.
                        Source::FaultActive if k == 0 => b(fault_at_start),
                        Source::FaultActive => b(s.fault_active),
                        Source::Saturated(i) => b(s.flags.saturated[i]),
                        Source::PositionLimit(i) => b(s.flags.position_limit[i]),
                        Source::VelocityLimit(i) => b(s.flags.velocity_limit[i]),
                        Source::AccelerationLimit(i) => b(s.flags.acceleration_limit[i]),
                        Source::Tau(i) => s.tau_cmd[i],
                        Source::QDes(i) => s.q_des[i],
                        Source::QdDes(i) => s.qd_des[i],
                        Source::E(i) => e[i],
                    });
                }
                prev_e = Some(s.e);
                k += 1;
                if let Err(err) = observe(&row) {
                    failed = Some(err);
                }
            },
        )
        .context("the native closed loop (puma::closed_loop::run) failed")?;
        match failed {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Measured runs on the linked models: the same points [`crate::fmu::Master`] reads from the
/// FMUs (the residual of the plant's q against the bench's reference, one sample late). The
/// bench's reference settings (`traj.*=…`) are given to PumaController too, which carries its
/// own trajectory, and its own `traj.*` settings are the bench's (as
/// [`crate::fmu::Master::reference`]).
impl Loop for Native {
    type Run = NativeRun;

    /// Both models built ([`Native::build`]) with the bench's reference settings.
    fn start(&self, r: &RunInputs) -> Result<NativeRun> {
        let mut all: Vec<Assignment> = r.bench.clone();
        all.extend(
            r.controller
                .iter()
                .filter(|a| a.name.starts_with("traj."))
                .cloned(),
        );
        let reference = Reference::from_settings(&all);
        let mut forwarded = r.bench.clone();
        forwarded.extend_from_slice(&r.controller);
        // The controller's own errors first (they name the call and the variable).
        let (plant, mut controller) = self.build(&r.exp, &r.plant, &forwarded)?;
        let reference = reference?;
        let mut meter = Meter::new(r.criterion);
        meter.start(r.judged.or(fault_window(&plant)));
        let at = Cursor::start(&plant, &mut controller)
            .context("the native closed loop (puma::closed_loop::run) failed")?;
        Ok(NativeRun {
            plant,
            controller,
            at,
            meter,
            residual: Residual::default(),
            reference,
        })
    }

    /// Runs the points `run.at.k` … `until − 1`, measuring each.
    fn advance(
        &self,
        exp: &Experiment,
        run: &mut NativeRun,
        until: usize,
        stop_at_verdict: bool,
    ) -> Result<()> {
        let NativeRun {
            plant,
            controller,
            at,
            meter,
            residual,
            reference,
        } = run;
        closed_loop::advance(
            plant,
            controller,
            exp.step(),
            exp.steps(),
            at,
            until,
            |s: &Sample| {
                meter.push(&Point {
                    t: s.t,
                    e: residual.push(reference, s.t, &s.q),
                    tau: s.tau_cmd,
                    saturated: s.flags.saturated,
                    at_stop: s.flags.position_limit,
                });
                stop_at_verdict && meter.decided().is_some()
            },
        )
        .context("the native closed loop (puma::closed_loop::run) failed")?;
        Ok(())
    }

    fn point(run: &NativeRun) -> (usize, &Meter) {
        (run.at.k, &run.meter)
    }

    fn finish(run: NativeRun, outcome: Result<()>) -> Result<Measured> {
        run.meter.finish(outcome)
    }
}

/// The fault window of a built plant (`None`: no fault).
pub fn fault_window(plant: &Plant) -> Option<FaultWindow> {
    let f = plant.fault();
    (f.kind() != FaultKind::None).then(|| FaultWindow {
        joint: f.joint_index(),
        t_off: f.window().1,
    })
}

/// A native run between two communication points: both models, the loop's cursor, the
/// meter of the points so far, the residual's memory (one sample late) and the bench's
/// reference.
#[derive(Debug, Clone)]
pub struct NativeRun {
    /// The plant.
    pub plant: Plant,
    /// The controller.
    pub controller: Controller,
    /// The next point and the held command.
    pub at: Cursor,
    /// The metrics of the points so far.
    pub meter: Meter,
    residual: Residual,
    reference: Reference,
}
