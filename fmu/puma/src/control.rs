//! Controllers as plain functions of the measured state and the desired trajectory: PID,
//! pole placement (state feedback designed offline on a linearized model, with an optional
//! integral term) and the paper's hybrid of both; plus the `paper` and `tuned` presets.
//!
//! With e = q_d − q and ė = q̇_d − q̇ (paper §4.1), and z the integral of e:
//!
//! ```text
//! PID:             u = Kp e + Ki z + Kd ė          (or Kd·(−q̇) with derivative on measurement)
//! pole placement:  u = −Kgθ (q − q_d) − Kgθ̇ (q̇ − q̇_d) + Kgi z = Kg [e; ė] + Kgi z
//! hybrid:          u = PID + Kg [e; ė]             ("input torque from PID plus feedback torque")
//! ```
//! plus, optionally, gravity compensation g(q) or the inverse-dynamics feed-forward
//! τ_ID(q_d, q̇_d, q̈_d) on the controller's own model.
//!
//! Discretisation (shared by the FMU, the Rust closed loop and the Python references): the
//! law is evaluated at update instants t_k, the command is held in between; the integral is
//! the left Riemann sum z_k = z_{k−1} + e_{k−1}(t_k − t_{k−1}), z_0 = 0. Anti-windup
//! (conditional integration): joint i does not integrate e_{k−1} if u_{k−1,i} exceeded
//! τ_max,i with the same sign as e_{k−1,i}.

use nalgebra::SMatrix;

use crate::derivatives::{LinearModel, StateSpace, linearize};
use crate::dynamics::{Data, gravity_torque, rnea};
use crate::eigen::{Pole, eigenvalues};
use crate::error::{PumaError, Result, finite};
use crate::model::{Model, NJ};
use crate::paper;
use crate::place::place_poles_12;
use crate::trajectory::{Setpoint, Trajectory};
use crate::{Mat6, Vec6};

/// 6 × 12 state-feedback gain [Kgθ Kgθ̇].
pub type Gain = SMatrix<f64, 6, 12>;

/// Which control law runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Independent-joint PID.
    Pid,
    /// State feedback from pole placement, plus the integral term.
    PolePlacement,
    /// PID plus the state feedback.
    Hybrid,
}

impl Mode {
    /// Parses `pid`, `pole_placement`, `hybrid`.
    pub fn parse(s: &str) -> Result<Mode> {
        match s.trim().to_ascii_lowercase().as_str() {
            "pid" => Ok(Mode::Pid),
            "pole_placement" | "pole-placement" | "pp" => Ok(Mode::PolePlacement),
            "hybrid" => Ok(Mode::Hybrid),
            _ => Err(PumaError::UnknownOption {
                name: "mode",
                value: s.to_string(),
                expected: "pid, pole_placement, hybrid",
            }),
        }
    }
    /// The FMU spelling.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Pid => "pid",
            Mode::PolePlacement => "pole_placement",
            Mode::Hybrid => "hybrid",
        }
    }
}

/// Where the PID derivative acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivativeOn {
    /// Kd·ė (the paper's eq. 9).
    Error,
    /// Kd·(−q̇): no derivative kick from the reference.
    Measurement,
}

impl DerivativeOn {
    /// Parses `error` / `measurement`.
    pub fn parse(s: &str) -> Result<DerivativeOn> {
        match s.trim().to_ascii_lowercase().as_str() {
            "error" => Ok(DerivativeOn::Error),
            "measurement" => Ok(DerivativeOn::Measurement),
            _ => Err(PumaError::UnknownOption {
                name: "derivative",
                value: s.to_string(),
                expected: "error, measurement",
            }),
        }
    }
    /// The FMU spelling.
    pub fn name(self) -> &'static str {
        match self {
            DerivativeOn::Error => "error",
            DerivativeOn::Measurement => "measurement",
        }
    }
}

/// Model-based torque added to the feedback.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compensation {
    /// Feedback only (the paper).
    None,
    /// + g(q) at the measured q.
    Gravity,
    /// + τ_ID(q_d, q̇_d, q̈_d).
    Feedforward,
}

impl Compensation {
    /// Parses `none`, `gravity`, `feedforward`.
    pub fn parse(s: &str) -> Result<Compensation> {
        match s.trim().to_ascii_lowercase().as_str() {
            "none" => Ok(Compensation::None),
            "gravity" => Ok(Compensation::Gravity),
            "feedforward" | "inverse_dynamics" => Ok(Compensation::Feedforward),
            _ => Err(PumaError::UnknownOption {
                name: "compensation",
                value: s.to_string(),
                expected: "none, gravity, feedforward",
            }),
        }
    }
    /// The FMU spelling.
    pub fn name(self) -> &'static str {
        match self {
            Compensation::None => "none",
            Compensation::Gravity => "gravity",
            Compensation::Feedforward => "feedforward",
        }
    }
}

/// Source of the linear model used by the pole-placement design.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinearSource {
    /// Exact linearization of our RNEA model (with the design payload).
    Rne,
    /// The paper's Appendix 1 closed-form model evaluated at the design point.
    Appendix1,
    /// The paper's printed Appendix 2 matrices (the design point is ignored).
    Appendix2,
}

impl LinearSource {
    /// Parses `rne`, `appendix1`, `appendix2`.
    pub fn parse(s: &str) -> Result<LinearSource> {
        match s.trim().to_ascii_lowercase().as_str() {
            "rne" => Ok(LinearSource::Rne),
            "appendix1" => Ok(LinearSource::Appendix1),
            "appendix2" => Ok(LinearSource::Appendix2),
            _ => Err(PumaError::UnknownOption {
                name: "design.model",
                value: s.to_string(),
                expected: "rne, appendix1, appendix2",
            }),
        }
    }
    /// The FMU spelling.
    pub fn name(self) -> &'static str {
        match self {
            LinearSource::Rne => "rne",
            LinearSource::Appendix1 => "appendix1",
            LinearSource::Appendix2 => "appendix2",
        }
    }
}

/// Gain presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// The paper's printed gains, exactly as printed (they do not stabilise the arm).
    Paper,
    /// Gains that converge in all three fault cases with the 2.5 kg payload.
    Tuned,
    /// Whatever the user sets.
    Custom,
}

impl Preset {
    /// Parses `paper`, `tuned`, `custom`.
    pub fn parse(s: &str) -> Result<Preset> {
        match s.trim().to_ascii_lowercase().as_str() {
            "paper" => Ok(Preset::Paper),
            "tuned" => Ok(Preset::Tuned),
            "custom" => Ok(Preset::Custom),
            _ => Err(PumaError::UnknownOption {
                name: "preset",
                value: s.to_string(),
                expected: "paper, tuned, custom",
            }),
        }
    }
    /// The FMU spelling.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Paper => "paper",
            Preset::Tuned => "tuned",
            Preset::Custom => "custom",
        }
    }
}

/// Diagonal PID gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidGains {
    /// Proportional, N·m/rad.
    pub kp: Vec6,
    /// Integral, N·m/(rad·s).
    pub ki: Vec6,
    /// Derivative, N·m·s/rad.
    pub kd: Vec6,
}

/// What to design the state feedback on, and which poles to place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignSpec {
    /// Linearization point q*.
    pub q: Vec6,
    /// q̇*.
    pub qd: Vec6,
    /// q̈*.
    pub qdd: Vec6,
    /// Payload assumed by the design, kg (used by [`LinearSource::Rne`] only: the paper's
    /// Appendix 1 and 2 models have no payload parameter).
    pub payload: f64,
    /// Linear model source.
    pub source: LinearSource,
    /// The 12 closed-loop poles to place.
    pub poles: [Pole; 12],
}

/// The outcome of a design: the linear model, (A, B), K and the poles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    /// M0, C0, K0.
    pub linear: LinearModel,
    /// (A, B).
    pub state_space: StateSpace,
    /// Kg = [Kgθ Kgθ̇].
    pub gain: Gain,
    /// Eigenvalues of A.
    pub open_poles: [Pole; 12],
    /// Eigenvalues of A − BKg.
    pub closed_poles: [Pole; 12],
    /// κ(X) of the closed-loop eigenvectors the placement chose (unit columns; see
    /// [`crate::place::Placement::condition`]); `None` for a gain that was given, not placed.
    pub condition: Option<f64>,
}

impl DesignSpec {
    /// The §5.3 design point with the given payload, source and poles.
    pub fn paper_point(payload: f64, source: LinearSource, poles: [Pole; 12]) -> DesignSpec {
        DesignSpec {
            q: Vec6::from_row_slice(&paper::DESIGN_Q),
            qd: Vec6::from_row_slice(&paper::DESIGN_QD),
            qdd: Vec6::from_row_slice(&paper::DESIGN_QDD),
            payload,
            source,
            poles,
        }
    }

    /// The linear model at the design point.
    pub fn linear_model(&self, base: &Model) -> Result<LinearModel> {
        for i in 0..NJ {
            finite("design.q", self.q[i])?;
            finite("design.qd", self.qd[i])?;
            finite("design.qdd", self.qdd[i])?;
        }
        Ok(match self.source {
            LinearSource::Rne => {
                let model = base.with_payload(self.payload)?;
                let mut data = Data::new(&model);
                linearize(&model, &mut data, &self.q, &self.qd, &self.qdd)
            }
            LinearSource::Appendix1 => paper::appendix1(&self.q, &self.qd, &self.qdd),
            LinearSource::Appendix2 => paper::appendix2(),
        })
    }

    /// Designs Kg by pole placement.
    pub fn design(&self, base: &Model) -> Result<Design> {
        let linear = self.linear_model(base)?;
        let ss = linear.state_space()?;
        let placement = place_poles_12(&ss.a, &ss.b, &self.poles)?;
        let gain = Gain::from_column_slice(placement.gain.as_slice());
        Ok(Design {
            condition: Some(placement.condition),
            ..Design::evaluate(linear, ss, gain)?
        })
    }
}

impl Design {
    /// Poles of a given gain on a given linear model (used for the printed paper gains).
    pub fn evaluate(linear: LinearModel, state_space: StateSpace, gain: Gain) -> Result<Design> {
        let open = eigenvalues(&state_space.a).ok_or(PumaError::NotFinite {
            name: "A",
            value: f64::NAN,
        })?;
        let closed =
            eigenvalues(&(state_space.a - state_space.b * gain)).ok_or(PumaError::NotFinite {
                name: "A - B Kg",
                value: f64::NAN,
            })?;
        Ok(Design {
            linear,
            state_space,
            gain,
            open_poles: open,
            closed_poles: closed,
            condition: None,
        })
    }
}

/// Expands conjugate pairs (re, im) into 12 poles (re ± j·im).
pub fn poles_from_pairs(pairs: &[(f64, f64); 6]) -> [Pole; 12] {
    core::array::from_fn(|k| {
        let (re, im) = pairs[k / 2];
        Pole::new(re, if k % 2 == 0 { -im } else { im })
    })
}

/// Everything the control law needs besides the trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlLaw {
    /// Which law.
    pub mode: Mode,
    /// PID gains (PID and hybrid).
    pub pid: PidGains,
    /// State-feedback gain Kg (pole placement and hybrid).
    pub feedback: Gain,
    /// Integral gain of pole placement, Kgi (diagonal).
    pub feedback_ki: Vec6,
    /// Derivative on error or measurement.
    pub derivative: DerivativeOn,
    /// Model-based compensation.
    pub compensation: Compensation,
    /// Actuator limits used for anti-windup, N·m.
    pub tau_max: Vec6,
    /// Conditional integration while saturated.
    pub anti_windup: bool,
}

/// A preset's parameters for one mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PresetValues {
    /// PID gains.
    pub pid: PidGains,
    /// Integral gain used with pole placement.
    pub feedback_ki: Vec6,
    /// Poles to place at the §5.3 design point (`None`: the printed K_ge/K_ged are used).
    pub poles: Option<[Pole; 12]>,
    /// Linear-model source for the design.
    pub source: LinearSource,
    /// Compensation.
    pub compensation: Compensation,
    /// Derivative action.
    pub derivative: DerivativeOn,
    /// Anti-windup.
    pub anti_windup: bool,
}

/// Poles of the `tuned` pole-placement preset: three well-damped groups (ζ ≈ 0.8–1) placed
/// for the 2.5 kg design model at the §5.3 point.
pub const TUNED_POLE_PAIRS: [(f64, f64); 6] = [
    (-12.0, 4.0),
    (-12.0, 4.0),
    (-14.0, 6.0),
    (-14.0, 6.0),
    (-16.0, 8.0),
    (-16.0, 8.0),
];

/// Poles of the `tuned` hybrid preset (the PID part adds its own stiffness).
pub const TUNED_HYBRID_POLE_PAIRS: [(f64, f64); 6] = [
    (-6.0, 2.0),
    (-6.0, 2.0),
    (-7.0, 3.0),
    (-7.0, 3.0),
    (-8.0, 4.0),
    (-8.0, 4.0),
];

impl Preset {
    /// The preset's values for a mode (`Custom` has none).
    pub fn values(self, mode: Mode) -> Option<PresetValues> {
        let v = |a: [f64; 6]| Vec6::from_row_slice(&a);
        match self {
            Preset::Custom => None,
            Preset::Paper => Some(PresetValues {
                pid: PidGains {
                    kp: v(paper::PID_KP),
                    ki: v(paper::PID_KI),
                    kd: v(paper::PID_KD),
                },
                feedback_ki: v(paper::K_GEI),
                poles: None,
                source: LinearSource::Appendix2,
                compensation: Compensation::None,
                derivative: DerivativeOn::Error,
                anti_windup: false,
            }),
            Preset::Tuned => {
                let pid = PidGains {
                    kp: v(paper::PID_KP),
                    ki: v([300.0, 1200.0, 500.0, 500.0, 500.0, 500.0]),
                    kd: v(paper::PID_KD).abs(),
                };
                let (pairs, feedback_ki) = match mode {
                    Mode::Hybrid => (TUNED_HYBRID_POLE_PAIRS, Vec6::zeros()),
                    _ => (TUNED_POLE_PAIRS, v([600.0, 800.0, 300.0, 60.0, 60.0, 60.0])),
                };
                Some(PresetValues {
                    pid,
                    feedback_ki,
                    poles: Some(poles_from_pairs(&pairs)),
                    source: LinearSource::Rne,
                    compensation: Compensation::Gravity,
                    derivative: DerivativeOn::Error,
                    anti_windup: true,
                })
            }
        }
    }
}

/// The running controller: trajectory, law, sample-and-hold and integrator state.
#[derive(Debug, Clone)]
pub struct Controller {
    law: ControlLaw,
    trajectory: Trajectory,
    model: Model,
    data: Data,
    sample_period: f64,
    integral: Vec6,
    last: Option<LastUpdate>,
    next_sample: u64,
    tau: Vec6,
    setpoint: Setpoint,
    error: Vec6,
}

/// The controller's memory of its last update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LastUpdate {
    /// Time of the update, s.
    pub t: f64,
    /// Residual then, rad.
    pub e: Vec6,
    /// Joints whose integration was held (anti-windup).
    pub hold: [bool; NJ],
}

/// Everything `update` changes, for saving and restoring a controller (FMU states).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerState {
    /// Integral of e.
    pub integral: Vec6,
    /// The last update, if any.
    pub last: Option<LastUpdate>,
    /// Index of the next sample (sampled controllers).
    pub next_sample: u64,
    /// Held command.
    pub tau: Vec6,
    /// Last setpoint.
    pub setpoint: Setpoint,
    /// Last residual.
    pub error: Vec6,
}

impl Controller {
    /// A controller; `model` is its own model (for compensation), `sample_period` 0 means
    /// "update at every call".
    pub fn new(
        law: ControlLaw,
        trajectory: Trajectory,
        model: Model,
        sample_period: f64,
    ) -> Result<Controller> {
        finite("sample_period", sample_period)?;
        if sample_period < 0.0 {
            return Err(PumaError::OutOfRange {
                name: "sample_period",
                value: sample_period,
                expected: "≥ 0 s (0 = every step)",
            });
        }
        for x in law
            .pid
            .kp
            .iter()
            .chain(law.pid.ki.iter())
            .chain(law.pid.kd.iter())
        {
            finite("PID gain", *x)?;
        }
        for x in law.feedback.iter().chain(law.feedback_ki.iter()) {
            finite("feedback gain", *x)?;
        }
        for x in law.tau_max.iter() {
            finite("tau_max", *x)?;
            if *x <= 0.0 {
                return Err(PumaError::OutOfRange {
                    name: "tau_max",
                    value: *x,
                    expected: "> 0 N.m",
                });
            }
        }
        let data = Data::new(&model);
        let setpoint = trajectory.at(0.0);
        Ok(Controller {
            law,
            trajectory,
            model,
            data,
            sample_period,
            integral: Vec6::zeros(),
            last: None,
            next_sample: 0,
            tau: Vec6::zeros(),
            setpoint,
            error: Vec6::zeros(),
        })
    }

    /// The law.
    pub fn law(&self) -> &ControlLaw {
        &self.law
    }
    /// The trajectory.
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }
    /// The last command, N·m.
    pub fn tau(&self) -> &Vec6 {
        &self.tau
    }
    /// The setpoint at the last call.
    pub fn setpoint(&self) -> &Setpoint {
        &self.setpoint
    }
    /// The residual e = q_d − q at the last call, rad.
    pub fn error(&self) -> &Vec6 {
        &self.error
    }
    /// The integral of e, rad·s.
    pub fn integral(&self) -> &Vec6 {
        &self.integral
    }

    /// The dynamic state.
    pub fn state(&self) -> ControllerState {
        ControllerState {
            integral: self.integral,
            last: self.last,
            next_sample: self.next_sample,
            tau: self.tau,
            setpoint: self.setpoint,
            error: self.error,
        }
    }

    /// Restores a state saved by [`Controller::state`].
    pub fn set_state(&mut self, s: &ControllerState) {
        self.integral = s.integral;
        self.last = s.last;
        self.next_sample = s.next_sample;
        self.tau = s.tau;
        self.setpoint = s.setpoint;
        self.error = s.error;
    }

    fn due(&mut self, t: f64) -> bool {
        if self.sample_period == 0.0 {
            return true;
        }
        let ts = self.sample_period;
        // Integer sample counting avoids drift; the tolerance absorbs round-off in t.
        if t + 1e-9 * ts >= self.next_sample as f64 * ts {
            self.next_sample = ((t + 1e-9 * ts) / ts).floor() as u64 + 1;
            true
        } else {
            false
        }
    }

    /// Reads the measured state at time t and returns the command to hold until the next
    /// call. Non-finite measurements are rejected and change nothing.
    pub fn update(&mut self, t: f64, q: &Vec6, qd: &Vec6) -> Result<Vec6> {
        finite("time", t)?;
        for i in 0..NJ {
            finite("q", q[i])?;
            finite("qd", qd[i])?;
        }
        let sp = self.trajectory.at(t);
        self.setpoint = sp;
        self.error = sp.q - q;
        if !self.due(t) {
            return Ok(self.tau);
        }
        if let Some(last) = self.last {
            let dt = t - last.t;
            for i in 0..NJ {
                if !last.hold[i] {
                    self.integral[i] += last.e[i] * dt;
                }
            }
        }
        let e = self.error;
        let ed = sp.qd - qd;
        let law = &self.law;
        let mut u = Vec6::zeros();
        if matches!(law.mode, Mode::Pid | Mode::Hybrid) {
            let d = match law.derivative {
                DerivativeOn::Error => ed,
                DerivativeOn::Measurement => -qd,
            };
            u += law.pid.kp.component_mul(&e)
                + law.pid.ki.component_mul(&self.integral)
                + law.pid.kd.component_mul(&d);
        }
        if matches!(law.mode, Mode::PolePlacement | Mode::Hybrid) {
            let kq: Mat6 = law.feedback.fixed_view::<6, 6>(0, 0).into_owned();
            let kv: Mat6 = law.feedback.fixed_view::<6, 6>(0, 6).into_owned();
            u += kq * e + kv * ed;
            if law.mode == Mode::PolePlacement {
                u += law.feedback_ki.component_mul(&self.integral);
            }
        }
        match law.compensation {
            Compensation::None => {}
            Compensation::Gravity => u += gravity_torque(&self.model, &mut self.data, q),
            Compensation::Feedforward => {
                u += rnea(&self.model, &mut self.data, &sp.q, &sp.qd, &sp.qdd)
            }
        }
        let hold = core::array::from_fn(|i| {
            law.anti_windup && u[i].abs() > law.tau_max[i] && u[i] * e[i] > 0.0
        });
        self.last = Some(LastUpdate { t, e, hold });
        // Guard the output: a diverged law must never hand NaN to an actuator.
        for i in 0..NJ {
            if u[i].is_nan() {
                u[i] = 0.0;
            } else if u[i].is_infinite() {
                u[i] = f64::MAX.copysign(u[i]);
            }
        }
        self.tau = u;
        Ok(u)
    }
}

/// Frozen-time poles: eigenvalues of A − B·Kg for the model linearized at the current state
/// (q, q̇) and desired acceleration q̈.
pub fn frozen_poles(
    model: &Model,
    data: &mut Data,
    q: &Vec6,
    qd: &Vec6,
    qdd: &Vec6,
    gain: &Gain,
) -> Option<[Pole; 12]> {
    let lin = linearize(model, data, q, qd, qdd);
    let ss = lin.state_space().ok()?;
    eigenvalues(&(ss.a - ss.b * gain))
}
