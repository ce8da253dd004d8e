//! PumaController's variables: the single source of truth for names, value references,
//! units, start values and dependencies (modelDescription/PumaController.xml is rendered
//! from this).

use fmi2_export::{Dep, EnumType, Group, Variability, groups};

/// `mode`.
pub static MODE: EnumType = EnumType {
    name: "ControlMode",
    items: &[
        ("pid", "independent-joint PID (paper eq. 9)"),
        (
            "pole_placement",
            "state feedback -Kg x from pole placement, plus the integral term Kgi (paper eq. 10, section 5.3)",
        ),
        ("hybrid", "PID plus the state feedback (the paper's hybrid)"),
    ],
};

/// `preset`.
pub static PRESET: EnumType = EnumType {
    name: "GainPreset",
    items: &[
        (
            "paper",
            "the paper's printed gains, exactly as printed (they do not stabilise the arm)",
        ),
        (
            "tuned",
            "gains that converge in all three paper fault cases with the 2.5 kg payload",
        ),
        (
            "custom",
            "the Kp, Ki, Kd, Kgi, derivative, compensation, anti_windup and design.pole_* parameters",
        ),
    ],
};

/// `derivative`.
pub static DERIVATIVE: EnumType = EnumType {
    name: "DerivativeAction",
    items: &[
        ("error", "Kd (qd_des - qd) (paper eq. 9)"),
        (
            "measurement",
            "Kd (-qd): no derivative kick from the reference",
        ),
    ],
};

/// `compensation`.
pub static COMPENSATION: EnumType = EnumType {
    name: "Compensation",
    items: &[
        ("none", "feedback only (the paper)"),
        ("gravity", "+ g(q) at the measured q"),
        (
            "feedforward",
            "+ inverse dynamics tau(q_des, qd_des, qdd_des)",
        ),
    ],
};

/// `design.model`.
pub static DESIGN_MODEL: EnumType = EnumType {
    name: "LinearModel",
    items: &[
        (
            "rne",
            "exact linearization of the RNEA model with design.payload",
        ),
        (
            "appendix1",
            "the paper's Appendix 1 closed-form M0, C0, K0 at the design point",
        ),
        (
            "appendix2",
            "the paper's printed Appendix 2 matrices (the design point is ignored)",
        ),
    ],
};

const PAPER_KP: &[f64] = &[450.0, 1200.0, 200.0, 120.0, 120.0, 120.0];
const TUNED_KI: &[f64] = &[300.0, 1200.0, 500.0, 500.0, 500.0, 500.0];
const TUNED_KD: &[f64] = &[20.0, 200.0, 20.0, 50.0, 50.0, 50.0];
const TUNED_KGI: &[f64] = &[600.0, 800.0, 300.0, 60.0, 60.0, 60.0];
const PAPER_GOAL: &[f64] = &[1.5, 3.0, 4.0, 1.5, 1.5, 1.5];
const DESIGN_Q: &[f64] = &[1.5, 0.0584, -2.142, 1.5, 1.5, 1.5];
const DESIGN_QD: &[f64] = &[2.6, 2.6, 2.6, 2.6, 4.3, 5.5];
const DESIGN_QDD: &[f64] = &[10.4, 10.4, 10.4, 10.4, 17.3, 22.3];
const TUNED_POLE_RE: &[f64] = &[
    -12.0, -12.0, -12.0, -12.0, -14.0, -14.0, -14.0, -14.0, -16.0, -16.0, -16.0, -16.0,
];
const TUNED_POLE_IM: &[f64] = &[
    -4.0, 4.0, -4.0, 4.0, -6.0, 6.0, -6.0, 6.0, -8.0, 8.0, -8.0, 8.0,
];
const TABLE1_TORQUE: &[f64] = &[206.0, 206.0, 206.0, 73.0, 54.0, 28.0];

// Initial-unknown dependencies (ModelStructure/InitialUnknowns): the knowns whose value can
// change an output in initialization mode, for some values of the others (the
// `preset = custom` parameters count although paper and tuned ignore them). The initial
// outputs are the law evaluated once at the start time on the inputs q, qd and the setpoint
// then, and the design of fmi2ExitInitializationMode. No output depends directly on an input
// (ModelStructure/Outputs: dependencies=""): the law samples its inputs at the start of a
// step and publishes at its end.
//
// Symmetries of the arm: its dynamics do not depend on q1 (joint 1 turns everything about
// the vertical gravity axis) nor on q6 (link 6 is symmetric about its axis and carries the
// payload on it). q6 drops out of the computed values exactly and is left out; q1 only
// mathematically: the computed linearization changes at round-off, and so does Kg (the pole
// placement is continuous, but the round-off reaches the last bits of the first command), so
// q1 is listed. The placed Kg = [M0·P − K0, M0·D − C0] (P, D from the poles alone) has row i
// from row i of M0, K0, C0: joint 6's torque has no q̈5, q̈6 term in ∂τ/∂q (M65 = 0 and M66
// constant, by the same symmetry of link 6), so tau[6] does not depend on design.qdd[5…6].

/// The design model (A, B) and so Kg: the source (preset; design.model for custom), the point
/// without design.q[6], and the design payload.
const DESIGN_Q_USED: Dep = Dep::Elements(DESIGN_Q_VAR, &[&[0, 1, 2, 3, 4]]);
/// eig(A) at the design point (pole_open). Not the gains, the mode or the poles.
const OPEN_POLES: &[Dep] = &[
    Dep::All(PRESET_VAR),
    DESIGN_Q_USED,
    Dep::All(DESIGN_QD_VAR),
    Dep::All(DESIGN_QDD_VAR),
    Dep::All(DESIGN_PAYLOAD),
    Dep::All(DESIGN_MODEL_VAR),
];
/// eig(A - B K) at the design point (pole_closed): the model A, B and the reported K = Kg
/// (mode, preset, poles) plus [diag(Kp) diag(Kd)] for PID and hybrid. Not Ki, Kgi (the
/// integral terms are not in K).
const CLOSED_POLES: &[Dep] = &[
    Dep::All(MODE_VAR),
    Dep::All(PRESET_VAR),
    Dep::All(KP),
    Dep::All(KD),
    DESIGN_Q_USED,
    Dep::All(DESIGN_QD_VAR),
    Dep::All(DESIGN_QDD_VAR),
    Dep::All(DESIGN_PAYLOAD),
    Dep::All(DESIGN_MODEL_VAR),
    Dep::All(POLE_RE),
    Dep::All(POLE_IM),
];
/// The first command. The integral is 0 at the first sample, so Ki and Kgi do not act, nor
/// do tau_max and anti_windup (they only decide what later samples integrate). The PID gains
/// of joint k act on tau[k] only; Kg and the model-based compensation couple the joints
/// (every input, every trajectory parameter). The payload sits at the wrist centre, on the
/// axes of joints 4–6: it changes the compensation of joints 1–3 only. sample_period: samples
/// fall at multiples of it from t = 0, so a start time before 0 with sample_period > 0
/// holds the command at 0 until t = 0.
const TAU_INIT: &[Dep] = &[
    Dep::All(Q_IN),
    Dep::All(QD_IN),
    Dep::All(MODE_VAR),
    Dep::All(PRESET_VAR),
    Dep::Each(KP),
    Dep::Each(KD),
    Dep::All(DERIVATIVE_VAR),
    Dep::All(COMPENSATION_VAR),
    Dep::Elements(PAYLOAD, &[&[0], &[0], &[0], &[]]),
    Dep::All(SAMPLE_PERIOD),
    Dep::All(TRAJ_Q_START),
    Dep::All(TRAJ_Q_GOAL),
    Dep::All(TRAJ_T_START),
    Dep::All(TRAJ_DURATION),
    Dep::All(TRAJ_ORDER),
    DESIGN_Q_USED,
    Dep::All(DESIGN_QD_VAR),
    Dep::Elements(
        DESIGN_QDD_VAR,
        &[ALL6, ALL6, ALL6, ALL6, ALL6, &[0, 1, 2, 3]],
    ),
    Dep::All(DESIGN_PAYLOAD),
    Dep::All(DESIGN_MODEL_VAR),
    Dep::All(POLE_RE),
    Dep::All(POLE_IM),
];
/// Every element of a 6-vector.
const ALL6: &[usize] = &[0, 1, 2, 3, 4, 5];
/// Joint k's setpoint: its own start and goal, and the timing shared by all joints.
const SETPOINT_INIT: &[Dep] = &[
    Dep::Each(TRAJ_Q_START),
    Dep::Each(TRAJ_Q_GOAL),
    Dep::All(TRAJ_T_START),
    Dep::All(TRAJ_DURATION),
    Dep::All(TRAJ_ORDER),
];
/// e[k] = q_des[k] - q[k].
const ERROR_INIT: &[Dep] = &[
    Dep::Each(Q_IN),
    Dep::Each(TRAJ_Q_START),
    Dep::Each(TRAJ_Q_GOAL),
    Dep::All(TRAJ_T_START),
    Dep::All(TRAJ_DURATION),
    Dep::All(TRAJ_ORDER),
];
/// eig(A - B K) with A, B linearized at the measured (q, qd) (not q[6]) and the desired
/// acceleration at the start time (every joint's trajectory), on the controller's own model
/// (payload), with the reported K of pole_closed.
const FROZEN_INIT: &[Dep] = &[
    Dep::Elements(Q_IN, &[&[0, 1, 2, 3, 4]]),
    Dep::All(QD_IN),
    Dep::All(PAYLOAD),
    Dep::All(MODE_VAR),
    Dep::All(PRESET_VAR),
    Dep::All(KP),
    Dep::All(KD),
    Dep::All(TRAJ_Q_START),
    Dep::All(TRAJ_Q_GOAL),
    Dep::All(TRAJ_T_START),
    Dep::All(TRAJ_DURATION),
    Dep::All(TRAJ_ORDER),
    DESIGN_Q_USED,
    Dep::All(DESIGN_QD_VAR),
    Dep::All(DESIGN_QDD_VAR),
    Dep::All(DESIGN_PAYLOAD),
    Dep::All(DESIGN_MODEL_VAR),
    Dep::All(POLE_RE),
    Dep::All(POLE_IM),
];

groups! {
    /// Every variable of PumaController, in value-reference order.
    pub VARIABLES;
    Q_IN = Group::real_input("q", 6, &[1.0]).unit("rad")
        .describe("Measured joint angle, sampled at the start of each communication step");
    QD_IN = Group::real_input("qd", 6, &[0.0]).unit("rad/s")
        .describe("Measured joint velocity, sampled at the start of each communication step");
    TAU = Group::real_output("tau", 6, Variability::Discrete).unit("N.m")
        .describe("Commanded torque: the law evaluated on the inputs sampled at the start of the last step (a one-step computational delay; no direct feedthrough)")
        .initial_deps(TAU_INIT);
    Q_DES = Group::real_output("q_des", 6, Variability::Discrete).unit("rad")
        .describe("Desired joint angle at the current time").initial_deps(SETPOINT_INIT).on_demand();
    QD_DES = Group::real_output("qd_des", 6, Variability::Discrete).unit("rad/s")
        .describe("Desired joint velocity at the current time").initial_deps(SETPOINT_INIT).on_demand();
    E = Group::real_output("e", 6, Variability::Discrete).unit("rad")
        .describe("Residual e = q_des - q the law used at its last sample").initial_deps(ERROR_INIT);
    POLE_OPEN_RE = Group::real_output("pole_open_re", 12, Variability::Discrete).unit("1/s")
        .describe("Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)").initial_deps(OPEN_POLES);
    POLE_OPEN_IM = Group::real_output("pole_open_im", 12, Variability::Discrete).unit("1/s")
        .describe("Imaginary parts of the eigenvalues of A at the design point").initial_deps(OPEN_POLES);
    POLE_CLOSED_RE = Group::real_output("pole_closed_re", 12, Variability::Discrete).unit("1/s")
        .describe("Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)").initial_deps(CLOSED_POLES);
    POLE_CLOSED_IM = Group::real_output("pole_closed_im", 12, Variability::Discrete).unit("1/s")
        .describe("Imaginary parts of the eigenvalues of A - B K at the design point").initial_deps(CLOSED_POLES);
    POLE_FROZEN_RE = Group::real_output("pole_frozen_re", 12, Variability::Discrete).unit("1/s")
        .describe("Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)").initial_deps(FROZEN_INIT).on_demand();
    POLE_FROZEN_IM = Group::real_output("pole_frozen_im", 12, Variability::Discrete).unit("1/s")
        .describe("Imaginary parts of the frozen-time closed-loop poles").initial_deps(FROZEN_INIT).on_demand();
    MODE_VAR = Group::enum_parameter("mode", &MODE, &[1]).describe("Control law");
    PRESET_VAR = Group::enum_parameter("preset", &PRESET, &[2])
        .describe("Gain preset; paper and tuned set gains, poles, derivative, compensation and anti-windup, custom reads the parameters below");
    KP = Group::real_parameter("Kp", 6, PAPER_KP).unit("N.m/rad").describe("PID proportional gain (preset = custom)");
    KI = Group::real_parameter("Ki", 6, TUNED_KI).unit("N.m/(rad.s)").describe("PID integral gain (preset = custom)");
    KD = Group::real_parameter("Kd", 6, TUNED_KD).unit("N.m.s/rad").describe("PID derivative gain (preset = custom)");
    KGI = Group::real_parameter("Kgi", 6, TUNED_KGI).unit("N.m/(rad.s)")
        .describe("Integral gain of pole placement, diagonal (preset = custom)");
    DERIVATIVE_VAR = Group::enum_parameter("derivative", &DERIVATIVE, &[1]).describe("Derivative action (preset = custom)");
    COMPENSATION_VAR = Group::enum_parameter("compensation", &COMPENSATION, &[2]).describe("Model-based torque added to the feedback (preset = custom)");
    ANTI_WINDUP = Group::boolean_parameter("anti_windup", true)
        .describe("Conditional integration while |tau| > tau_max in the direction of e (preset = custom)");
    TAU_MAX = Group::real_parameter("tau_max", 6, TABLE1_TORQUE).unit("N.m").describe("Actuator limits used by the anti-windup (Table 1)");
    PAYLOAD = Group::real_parameter("payload", 1, &[2.5]).unit("kg").min(0.0)
        .describe("Payload of the controller's own model (compensation and frozen-time poles)");
    SAMPLE_PERIOD = Group::real_parameter("sample_period", 1, &[0.001]).unit("s").min(0.0)
        .describe("Controller sample period: in co-simulation the law runs at the first communication point of each period (every step when steps are at least this long; 0 = every step), in model exchange at time events every period (> 0); 0.056 = the paper's time step");
    FROZEN_PERIOD = Group::real_parameter("frozen_period", 1, &[0.1]).unit("s").min(0.0)
        .describe("Refresh period of the frozen-time poles; 0 = only at the start");
    TRAJ_Q_START = Group::real_parameter("traj.q_start", 6, &[1.0]).unit("rad").describe("Trajectory start (the paper: 1 rad on every joint)");
    TRAJ_Q_GOAL = Group::real_parameter("traj.q_goal", 6, PAPER_GOAL).unit("rad").describe("Trajectory goal (the paper: 1.5, 3, 4, 1.5, 1.5, 1.5 rad)");
    TRAJ_T_START = Group::real_parameter("traj.t_start", 1, &[0.0]).unit("s").describe("Time the motion starts");
    TRAJ_DURATION = Group::real_parameter("traj.duration", 1, &[5.0]).unit("s").describe("Duration of the motion (> 0)");
    TRAJ_ORDER = Group::integer_parameter("traj.order", &[7]).range(5.0, 7.0).describe("Polynomial degree, 5 or 7 (the paper: 7)");
    DESIGN_Q_VAR = Group::real_parameter("design.q", 6, DESIGN_Q).unit("rad").describe("Linearization point q* (paper section 5.3)");
    DESIGN_QD_VAR = Group::real_parameter("design.qd", 6, DESIGN_QD).unit("rad/s").describe("Linearization point qd*");
    DESIGN_QDD_VAR = Group::real_parameter("design.qdd", 6, DESIGN_QDD).unit("rad/s2").describe("Linearization point qdd*");
    DESIGN_PAYLOAD = Group::real_parameter("design.payload", 1, &[2.5]).unit("kg").min(0.0).describe("Payload of the design model");
    DESIGN_MODEL_VAR = Group::enum_parameter("design.model", &DESIGN_MODEL, &[1]).describe("Linear model the poles are placed on (preset = custom)");
    POLE_RE = Group::real_parameter("design.pole_re", 12, TUNED_POLE_RE).unit("1/s")
        .describe("Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate");
    POLE_IM = Group::real_parameter("design.pole_im", 12, TUNED_POLE_IM).unit("1/s")
        .describe("Imaginary parts of the poles to place (preset = custom)");
    TELEMETRY = Group::string_parameter("telemetry", "")
        .describe("Address of a puma-logger sidecar (host:port); empty: no telemetry");
}
