//! # PumaController.fmu — trajectory and control of the PUMA 560 as an FMI 2.0 FMU
//!
//! The law is [`puma::control::Controller`] (PID, pole placement + integral, hybrid, with the
//! `paper`, `tuned` and `custom` presets); the gains are designed in
//! fmi2ExitInitializationMode by pole placement on the linearized model
//! ([`puma::control::DesignSpec`]). This crate only maps the variables ([`variables`]) onto
//! it; the FMI plumbing is `fmi2-export`, exported for this model by the crate
//! `puma-controller-fmu` (the FMU's shared library).
//!
//! Timing: at each fmi2DoStep(t, h) the controller samples its inputs q(t), qd(t), evaluates
//! the law and publishes the command as its output at t + h (a one-step computational delay,
//! so the output never depends directly on the inputs and every master order gives the same
//! run). Its initial output, computed in initialization mode, is the law at the start time.
//!
//! In model exchange the controller is sampled: time events every `sample_period` from the
//! start time. At the event at t_k (fmi2NewDiscreteStates) it publishes the command it
//! computed at t_{k−1} (with the residual it used) and samples q(t_k), q̇(t_k) for the next
//! one: the same one-sample delay as a co-simulation step of `sample_period`. It has no
//! continuous states; q_des, qd_des are set at each event. FMI 3.0 co-simulation with event
//! mode samples the same way: the events are the samples (a step that reaches one raises
//! eventHandlingNeeded; with early return allowed a step ends there), and fmi3DoStep only
//! advances the time (with `sample_period` = 0, every step samples, as without event mode).

pub mod variables;

use fmi2_export::{
    EnumType, EventInfo, Level, Logger, Model, ModelExchangeInfo, ModelInfo, Reader, Store,
    Terminal, Writer,
};
use puma::control::{
    Compensation, ControlLaw, Controller, ControllerState, DerivativeOn, Design, DesignSpec, Gain,
    LastUpdate, LinearSource, Mode, PidGains, Preset, frozen_poles,
};
use puma::eigen::Pole;
use puma::paper::paper_feedback_gain;
use puma::place::closed_loop_condition;
use puma::trajectory::{Order, Setpoint, Trajectory};
use puma::{Data, Mat6, Model as Robot, Vec6};

use variables::*;

/// The GUID; change it whenever the variable table changes.
pub const GUID: &str = "{3f9b7c2d-8e4a-4b1c-a5d6-2e7f9c1b3a07}";

/// The PumaController model.
#[derive(Debug, Clone, Default)]
pub struct PumaController {
    running: Option<Running>,
    /// Model exchange and FMI 3.0 co-simulation with event mode: the sampling schedule and
    /// the command waiting for the next event.
    sampled: Option<Sampled>,
    /// Telemetry to the puma-logger sidecar (parameter `telemetry`); shared by clones.
    telemetry: puma_telemetry::Telemetry,
}

/// The controller of model exchange between its time events.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sampled {
    /// Start time and sample period.
    t0: f64,
    period: f64,
    /// Index of the next sample event (at t0 + k·period).
    next: u64,
    /// The command computed at the last sample, published at the next one, with the
    /// residual it used.
    pending: Option<(Vec6, Vec6)>,
}

impl Sampled {
    fn time(&self, k: u64) -> f64 {
        self.t0 + k as f64 * self.period
    }
}

#[derive(Debug, Clone)]
struct Running {
    controller: Controller,
    model: Robot,
    data: Data,
    /// State feedback used for the reported closed-loop poles.
    report_gain: Gain,
    frozen_period: f64,
    next_frozen: f64,
    /// The sample (t, q, q̇) whose frozen-time poles are due but not computed yet: they are
    /// outputs computed when read ([`Model::on_demand`]), an eigenproblem few masters read.
    frozen_due: Option<(f64, Vec6, Vec6)>,
}

fn vec6(s: &[f64]) -> Vec6 {
    Vec6::from_column_slice(&s[..6])
}

fn item(e: &EnumType, vars: &Store, g: fmi2_export::GroupId) -> &'static str {
    e.name_of(vars.integer(g)).unwrap_or("")
}

fn err(e: puma::PumaError) -> String {
    e.to_string()
}

fn write_poles(
    vars: &mut Store,
    re: fmi2_export::GroupId,
    im: fmi2_export::GroupId,
    poles: &[Pole; 12],
) {
    for (k, p) in poles.iter().enumerate() {
        vars.real_mut(re)[k] = p.re;
        vars.real_mut(im)[k] = p.im;
    }
}

fn write_setpoint(vars: &mut Store, sp: &Setpoint) {
    vars.real_mut(Q_DES)[..6].copy_from_slice(sp.q.as_slice());
    vars.real_mut(QD_DES)[..6].copy_from_slice(sp.qd.as_slice());
}

/// Log category of the design report.
const LOG_DESIGN: &str = "logDesign";

/// What the controller tells about its state feedback at initialisation.
struct DesignReport {
    /// Where Kg came from.
    what: String,
    /// κ(X) of the closed-loop eigenvectors at the design point.
    kappa: f64,
    gain: Gain,
}

impl DesignReport {
    fn log(&self, log: &Logger) {
        log.log(
            Level::Info,
            LOG_DESIGN,
            &format!(
                "{}: κ(X) = {:.4} (condition number of the closed-loop eigenvectors, unit columns)",
                self.what, self.kappa
            ),
        );
        // Row i is joint i's torque per rad (columns 1–6) and per rad/s (7–12); `{:e}` is
        // the shortest text that reads back to the same double.
        let rows: Vec<String> = (0..6)
            .map(|i| {
                let row: Vec<String> = (0..12)
                    .map(|j| format!("{:e}", self.gain[(i, j)]))
                    .collect();
                format!("[{}]", row.join(", "))
            })
            .collect();
        log.log(
            Level::Info,
            LOG_DESIGN,
            &format!("Kg = [{}]", rows.join(", ")),
        );
    }
}

fn pole_list(poles: &[Pole; 12]) -> String {
    let items: Vec<String> = poles
        .iter()
        .map(|p| format!("{}{:+}j", p.re, p.im))
        .collect();
    items.join(", ")
}

/// The PID gains as a state feedback [diag(Kp) diag(Kd)] (for the reported poles).
fn pid_as_state_feedback(pid: &PidGains) -> Gain {
    let mut k = Gain::zeros();
    k.fixed_view_mut::<6, 6>(0, 0)
        .copy_from(&Mat6::from_diagonal(&pid.kp));
    k.fixed_view_mut::<6, 6>(0, 6)
        .copy_from(&Mat6::from_diagonal(&pid.kd));
    k
}

impl PumaController {
    /// The controller built from the parameters (after `prepare`), in the state it has
    /// after computing its initial output.
    pub fn controller(&self) -> Option<&Controller> {
        self.running.as_ref().map(|r| &r.controller)
    }

    fn build(vars: &Store) -> Result<(Running, Design, Option<DesignReport>), String> {
        let mode = Mode::parse(item(&MODE, vars, MODE_VAR)).map_err(err)?;
        let preset = Preset::parse(item(&PRESET, vars, PRESET_VAR)).map_err(err)?;
        let model = Robot::puma560()
            .with_payload(vars.real1(PAYLOAD))
            .map_err(err)?;
        let order = Order::from_degree(vars.integer(TRAJ_ORDER) as f64).map_err(err)?;
        let trajectory = Trajectory::new(
            vec6(vars.real(TRAJ_Q_START)),
            vec6(vars.real(TRAJ_Q_GOAL)),
            vars.real1(TRAJ_T_START),
            vars.real1(TRAJ_DURATION),
            order,
        )
        .map_err(err)?;
        let poles: [Pole; 12] =
            core::array::from_fn(|k| Pole::new(vars.real(POLE_RE)[k], vars.real(POLE_IM)[k]));
        let (pid, feedback_ki, derivative, compensation, anti_windup, source, poles, printed) =
            match preset.values(mode) {
                Some(v) => (
                    v.pid,
                    v.feedback_ki,
                    v.derivative,
                    v.compensation,
                    v.anti_windup,
                    v.source,
                    v.poles,
                    v.poles.is_none(),
                ),
                None => (
                    PidGains {
                        kp: vec6(vars.real(KP)),
                        ki: vec6(vars.real(KI)),
                        kd: vec6(vars.real(KD)),
                    },
                    vec6(vars.real(KGI)),
                    DerivativeOn::parse(item(&DERIVATIVE, vars, DERIVATIVE_VAR)).map_err(err)?,
                    Compensation::parse(item(&COMPENSATION, vars, COMPENSATION_VAR))
                        .map_err(err)?,
                    vars.boolean(ANTI_WINDUP),
                    LinearSource::parse(item(&DESIGN_MODEL, vars, DESIGN_MODEL_VAR))
                        .map_err(err)?,
                    Some(poles),
                    false,
                ),
            };
        let spec = DesignSpec {
            q: vec6(vars.real(DESIGN_Q_VAR)),
            qd: vec6(vars.real(DESIGN_QD_VAR)),
            qdd: vec6(vars.real(DESIGN_QDD_VAR)),
            payload: vars.real1(DESIGN_PAYLOAD),
            source,
            poles: poles.unwrap_or([Pole::new(-1.0, 0.0); 12]),
        };
        let linear = spec.linear_model(&Robot::puma560()).map_err(err)?;
        let ss = linear.state_space().map_err(err)?;
        let uses_feedback = matches!(mode, Mode::PolePlacement | Mode::Hybrid);
        let (feedback, report) = if !uses_feedback {
            (Gain::zeros(), None)
        } else if printed {
            let k = paper_feedback_gain();
            let kappa = closed_loop_condition(&ss.a, &ss.b, &k).unwrap_or(f64::NAN);
            let what = format!(
                "Kg = the paper's printed K_ge, K_ged on the {} model",
                source.name()
            );
            (
                k,
                Some(DesignReport {
                    what,
                    kappa,
                    gain: k,
                }),
            )
        } else {
            let d = spec
                .design(&Robot::puma560())
                .map_err(|e| format!("design.pole_re/design.pole_im: {e}"))?;
            let payload = match source {
                LinearSource::Rne => format!(", design.payload {} kg", spec.payload),
                _ => String::new(),
            };
            let what = format!(
                "Kg placed on the {} model at the design point{payload}, poles {}",
                source.name(),
                pole_list(&spec.poles)
            );
            let kappa = d.condition.unwrap_or(f64::NAN);
            (
                d.gain,
                Some(DesignReport {
                    what,
                    kappa,
                    gain: d.gain,
                }),
            )
        };
        let report_gain = match mode {
            Mode::PolePlacement => feedback,
            _ => feedback + pid_as_state_feedback(&pid),
        };
        let design = Design::evaluate(linear, ss, report_gain).map_err(err)?;
        let law = ControlLaw {
            mode,
            pid,
            feedback,
            feedback_ki,
            derivative,
            compensation,
            tau_max: vec6(vars.real(TAU_MAX)),
            anti_windup,
        };
        let controller = Controller::new(law, trajectory, model.clone(), vars.real1(SAMPLE_PERIOD))
            .map_err(err)?;
        let data = Data::new(&model);
        Ok((
            Running {
                controller,
                model,
                data,
                report_gain,
                frozen_period: vars.real1(FROZEN_PERIOD),
                next_frozen: 0.0,
                frozen_due: None,
            },
            design,
            report,
        ))
    }
}

impl Running {
    fn refresh_frozen(&mut self, vars: &mut Store, log: &Logger, t: f64, q: &Vec6, qd: &Vec6) {
        let qdd = self.controller.trajectory().at(t).qdd;
        match frozen_poles(&self.model, &mut self.data, q, qd, &qdd, &self.report_gain) {
            Some(p) => write_poles(vars, POLE_FROZEN_RE, POLE_FROZEN_IM, &p),
            None => log.warning(&format!(
                "t = {t}: frozen-time poles not computable at this state; keeping the last ones"
            )),
        }
    }

    /// The frozen-time poles of the sample they are due at, if any.
    fn refresh_due(&mut self, vars: &mut Store, log: &Logger) {
        if let Some((t, q, qd)) = self.frozen_due.take() {
            self.refresh_frozen(vars, log, t, &q, &qd);
        }
    }

    /// The outputs a co-simulation step writes: the command and the residual it used.
    fn write_outputs(&self, vars: &mut Store, tau: &Vec6) {
        vars.real_mut(TAU)[..6].copy_from_slice(tau.as_slice());
        vars.real_mut(E)[..6].copy_from_slice(self.controller.error().as_slice());
    }

    /// The outputs co-simulation computes when read ([`Model::on_demand`]) at the
    /// communication point `t`: the setpoint there and the frozen-time poles due.
    fn write_on_demand(&mut self, vars: &mut Store, log: &Logger, t: f64) {
        write_setpoint(vars, &self.controller.trajectory().at(t));
        self.refresh_due(vars, log);
    }
}

fn write_vec6(w: &mut Writer, v: &Vec6) {
    w.f64s(v.as_slice());
}

fn read_vec6(r: &mut Reader) -> Result<Vec6, String> {
    Ok(Vec6::from(r.f64_array::<6>()?))
}

impl Model for PumaController {
    const INFO: ModelInfo = ModelInfo {
        name: "PumaController",
        guid: GUID,
        description: "Trajectory (5th/7th-degree polynomial), PID, pole placement with integral term and the hybrid of both for the PUMA 560; reports open-, closed-loop and frozen-time poles",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: Some((0.0, 6.0, 1e-3)),
        log_categories: &[(
            LOG_DESIGN,
            "The state feedback designed at initialisation: the poles, κ(X) of the closed-loop eigenvectors and Kg (debug logging)",
        )],
        model_exchange: Some(ModelExchangeInfo {
            states: 0,
            event_indicators: 0,
        }),
        directional_derivatives: false,
    };
    const TERMINALS: &'static [Terminal] = &[Terminal {
        name: "joints",
        description: "The arm's joints: the measured angles and velocities in, the commanded torques out (PumaPlant's terminal of the same name)",
        members: &[Q_IN, QD_IN, TAU],
    }];

    fn variables() -> &'static [fmi2_export::Group] {
        VARIABLES
    }

    fn new() -> Self {
        PumaController::default()
    }

    fn prepare(&mut self, vars: &mut Store, log: &Logger, start_time: f64) -> Result<(), String> {
        let (mut run, design, report) = Self::build(vars)?;
        if let Some(r) = report
            && log.wants(LOG_DESIGN)
        {
            r.log(log);
        }
        let q = vec6(vars.real(Q_IN));
        let qd = vec6(vars.real(QD_IN));
        let tau = run.controller.update(start_time, &q, &qd).map_err(err)?;
        run.write_outputs(vars, &tau);
        write_setpoint(vars, &run.controller.trajectory().at(start_time));
        write_poles(vars, POLE_OPEN_RE, POLE_OPEN_IM, &design.open_poles);
        write_poles(vars, POLE_CLOSED_RE, POLE_CLOSED_IM, &design.closed_poles);
        run.refresh_frozen(vars, log, start_time, &q, &qd);
        run.next_frozen = start_time + run.frozen_period;
        if design.closed_poles.iter().any(|p| p.re > 0.0) {
            log.warning(&format!(
                "the closed loop is unstable at the design point: largest real part {:.4} (preset {}, mode {})",
                design.closed_poles.iter().map(|p| p.re).fold(f64::MIN, f64::max),
                item(&PRESET, vars, PRESET_VAR),
                item(&MODE, vars, MODE_VAR)
            ));
        }
        self.running = Some(run);
        Ok(())
    }

    fn do_step(&mut self, vars: &mut Store, log: &Logger, t: f64, h: f64) -> Result<(), String> {
        let run = self
            .running
            .as_mut()
            .ok_or("the controller is not initialized")?;
        // First step: connect (if `telemetry` is set) and send the outputs at t0.
        self.telemetry
            .begin(log, vars, &Self::INFO, VARIABLES, TELEMETRY, t);
        // Sampled at the start of each step, unless the samples are events (FMI 3.0 event
        // mode): then the step only advances the time.
        if self.sampled.is_none() {
            let q = vec6(vars.real(Q_IN));
            let qd = vec6(vars.real(QD_IN));
            let tau = run.controller.update(t, &q, &qd).map_err(err)?;
            run.write_outputs(vars, &tau);
            if run.frozen_period > 0.0 && t + h >= run.next_frozen - 1e-9 * run.frozen_period {
                run.frozen_due = Some((t, q, qd));
                while run.next_frozen <= t + h + 1e-9 * run.frozen_period {
                    run.next_frozen += run.frozen_period;
                }
            }
            if self.telemetry.sending() {
                // The frame carries every output.
                run.write_on_demand(vars, log, t + h);
            }
        }
        self.telemetry.send(log, vars, t + h);
        Ok(())
    }

    fn terminate(&mut self, _vars: &mut Store, log: &Logger) {
        self.telemetry.finish(log);
    }

    /// The setpoint and the frozen-time poles of a step; in FMI 3.0's event mode the samples
    /// (events) write them.
    fn on_demand(&mut self, vars: &mut Store, log: &Logger, t: f64) {
        if self.sampled.is_none()
            && let Some(run) = self.running.as_mut()
        {
            run.write_on_demand(vars, log, t);
        }
    }

    fn save(&self, w: &mut Writer) {
        w.bool(self.running.is_some());
        if let Some(run) = &self.running {
            let s = run.controller.state();
            write_vec6(w, &s.integral);
            w.bool(s.last.is_some());
            if let Some(l) = s.last {
                w.f64(l.t);
                write_vec6(w, &l.e);
                w.bools(&l.hold);
            }
            w.u64(s.next_sample);
            write_vec6(w, &s.tau);
            write_vec6(w, &s.setpoint.q);
            write_vec6(w, &s.setpoint.qd);
            write_vec6(w, &s.setpoint.qdd);
            write_vec6(w, &s.error);
            w.f64(run.next_frozen);
            w.bool(run.frozen_due.is_some());
            if let Some((t, q, qd)) = &run.frozen_due {
                w.f64(*t);
                write_vec6(w, q);
                write_vec6(w, qd);
            }
            // Model exchange: the sampling schedule.
            w.bool(self.sampled.is_some());
            if let Some(sm) = &self.sampled {
                w.f64(sm.t0);
                w.f64(sm.period);
                w.u64(sm.next);
                w.bool(sm.pending.is_some());
                if let Some((tau, e)) = &sm.pending {
                    write_vec6(w, tau);
                    write_vec6(w, e);
                }
            }
        }
    }

    fn load(&mut self, r: &mut Reader) -> Result<(), String> {
        if !r.bool()? {
            self.running = None;
            return Ok(());
        }
        let integral = read_vec6(r)?;
        let last = if r.bool()? {
            let t = r.f64()?;
            let e = read_vec6(r)?;
            Some(LastUpdate {
                t,
                e,
                hold: r.bool_array()?,
            })
        } else {
            None
        };
        let next_sample = r.u64()?;
        let tau = read_vec6(r)?;
        let setpoint = Setpoint {
            q: read_vec6(r)?,
            qd: read_vec6(r)?,
            qdd: read_vec6(r)?,
        };
        let error = read_vec6(r)?;
        let next_frozen = r.f64()?;
        let frozen_due = if r.bool()? {
            Some((r.f64()?, read_vec6(r)?, read_vec6(r)?))
        } else {
            None
        };
        let run = self
            .running
            .as_mut()
            .ok_or("the state needs an initialized controller")?;
        run.controller.set_state(&ControllerState {
            integral,
            last,
            next_sample,
            tau,
            setpoint,
            error,
        });
        run.next_frozen = next_frozen;
        run.frozen_due = frozen_due;
        self.sampled = if r.bool()? {
            let (t0, period, next) = (r.f64()?, r.f64()?, r.u64()?);
            let pending = if r.bool()? {
                Some((read_vec6(r)?, read_vec6(r)?))
            } else {
                None
            };
            Some(Sampled {
                t0,
                period,
                next,
                pending,
            })
        } else {
            None
        };
        Ok(())
    }

    fn start_model_exchange(
        &mut self,
        vars: &mut Store,
        log: &Logger,
        t: f64,
    ) -> Result<(), String> {
        let period = vars.real1(SAMPLE_PERIOD);
        if period <= 0.0 {
            return Err(format!(
                "sample_period = {period} s: in model exchange the controller is sampled by time events and needs a period > 0 (the default is 0.001 s; 0 = every communication step exists in co-simulation only)"
            ));
        }
        if !vars.string(TELEMETRY).trim().is_empty() {
            log.warning(
                "telemetry streams in co-simulation only; this model-exchange instance sends nothing",
            );
        }
        self.sampled = Some(Sampled {
            t0: t,
            period,
            next: 0,
            pending: None,
        });
        Ok(())
    }

    fn start_co_simulation_events(
        &mut self,
        vars: &mut Store,
        _log: &Logger,
        t: f64,
    ) -> Result<bool, String> {
        let period = vars.real1(SAMPLE_PERIOD);
        if period <= 0.0 {
            // Every communication step: sampled by fmi3DoStep, no events.
            return Ok(false);
        }
        self.sampled = Some(Sampled {
            t0: t,
            period,
            next: 0,
            pending: None,
        });
        Ok(true)
    }

    fn next_time_event(&self, _t: f64) -> Option<f64> {
        // The next sample (due now if the importer has not handled it yet).
        self.sampled.as_ref().map(|sm| sm.time(sm.next))
    }

    fn event_update(
        &mut self,
        vars: &mut Store,
        log: &Logger,
        t: f64,
    ) -> Result<EventInfo, String> {
        let sm = self
            .sampled
            .as_mut()
            .ok_or("the controller is not in model exchange")?;
        let run = self
            .running
            .as_mut()
            .ok_or("the controller is not initialized")?;
        let due = sm.time(sm.next);
        if t + 1e-9 * sm.period >= due {
            // Publish what the last sample computed, then sample now for the next event.
            if let Some((tau, e)) = sm.pending {
                vars.real_mut(TAU)[..6].copy_from_slice(tau.as_slice());
                vars.real_mut(E)[..6].copy_from_slice(e.as_slice());
            }
            let q = vec6(vars.real(Q_IN));
            let qd = vec6(vars.real(QD_IN));
            let tau = run.controller.update(t, &q, &qd).map_err(err)?;
            sm.pending = Some((tau, *run.controller.error()));
            write_setpoint(vars, &run.controller.trajectory().at(t));
            if run.frozen_period > 0.0 && t >= run.next_frozen - 1e-9 * run.frozen_period {
                run.refresh_frozen(vars, log, t, &q, &qd);
                while run.next_frozen <= t + 1e-9 * run.frozen_period {
                    run.next_frozen += run.frozen_period;
                }
            }
            while sm.time(sm.next) <= t + 1e-9 * sm.period {
                sm.next += 1;
            }
        }
        Ok(EventInfo {
            next_event_time: Some(sm.time(sm.next)),
            ..EventInfo::default()
        })
    }
}
