//! PumaPlant's variables: the single source of truth for names, value references, units,
//! start values and dependencies (modelDescription/PumaPlant.xml is rendered from this).

use fmi2_export::{Dep, EnumType, Group, Variability, groups};

/// `fault.kind`.
pub static FAULT_KIND: EnumType = EnumType {
    name: "FaultKind",
    items: &[
        ("none", "no fault"),
        ("constant", "lock-in: f(t) = A (paper case 1)"),
        ("sine", "f(t) = A sin(omega t) (paper case 2)"),
        ("exponential", "f(t) = A exp(-decay t) (paper case 3)"),
        (
            "loss",
            "loss of effectiveness: the actuator delivers (1 - A) of its command",
        ),
        ("free", "free-swinging joint: no torque"),
    ],
};

/// `fault.mode`.
pub static FAULT_MODE: EnumType = EnumType {
    name: "FaultMode",
    items: &[
        ("add", "tau = sat(tau_cmd) + f(t) (paper eq. 7)"),
        ("replace", "tau = f(t): a stuck actuator"),
    ],
};

const TABLE1_TORQUE: &[f64] = &[206.0, 206.0, 206.0, 73.0, 54.0, 28.0];

// Initial-unknown dependencies (ModelStructure/InitialUnknowns). Before the first step the
// plant is at (q0, qd0) with qdd, tau_applied, tau_fault and the saturation and
// acceleration flags all zero/false: those outputs depend on no known (dependencies="").
// No output depends directly on the input tau (ModelStructure/Outputs: dependencies=""):
// a new tau acts only through the next fmi2DoStep.

/// The frame-6 origin is the wrist centre: with a4 = a5 = a6 = 0 and d5 = d6 = 0 (rtb's
/// standard DH), joints 4–6 turn about axes through it, and frame 4's origin is frame 3's
/// plus d4 along z3, which Rz(q4) leaves unchanged: `ee` depends on q0[1…3] only. Joint 1
/// turns the arm about the base z axis, so the height ee[3] depends on q0[2], q0[3] only.
const EE_INIT: &[Dep] = &[Dep::Elements(Q0, &[&[0, 1, 2], &[0, 1, 2], &[1, 2]])];

groups! {
    /// Every variable of PumaPlant, in value-reference order.
    pub VARIABLES;
    TAU = Group::real_input("tau", 6, &[0.0]).unit("N.m")
        .describe("Commanded joint torque, held over the communication step");
    Q = Group::real_output("q", 6, Variability::Continuous).unit("rad").reinit()
        .describe("Joint angle (a continuous state in model exchange)").initial_deps(&[Dep::Each(Q0)]);
    QD = Group::real_output("qd", 6, Variability::Continuous).unit("rad/s").reinit()
        .describe("Joint velocity (a continuous state in model exchange)").initial_deps(&[Dep::Each(QD0)]);
    QDD = Group::real_output("qdd", 6, Variability::Continuous).unit("rad/s2")
        .describe("Joint acceleration: in co-simulation the mean over the last communication step (0 at the start), in model exchange der(qd) at the current state");
    TAU_APPLIED = Group::real_output("tau_applied", 6, Variability::Continuous).unit("N.m")
        .describe("Torque acting on the joint at the end of the last step: saturated command plus or replaced by the fault (0 at the start)");
    TAU_FAULT = Group::real_output("tau_fault", 6, Variability::Continuous).unit("N.m")
        .describe("What the fault changes: tau_applied - sat(tau) (0 at the start)");
    EE = Group::real_output("ee", 3, Variability::Continuous).unit("m")
        .describe("End-effector (DH frame 6 origin) position in the base frame").initial_deps(EE_INIT).on_demand();
    FAULT_ACTIVE = Group::boolean_output("fault_active", 1)
        .describe("The fault acts at this time")
        .initial_deps(&[Dep::All(FAULT_KIND_VAR), Dep::All(FAULT_T_ON), Dep::All(FAULT_T_OFF)]);

    SATURATED = Group::boolean_output("saturated", 6)
        .describe("The command exceeded tau_max during the last step (Table 1 torque saturation)");
    AT_POSITION_LIMIT = Group::boolean_output("at_position_limit", 6)
        .describe("The joint rests on its Table 1 position stop").initial_deps(&[Dep::Each(Q0)]);
    OVER_VELOCITY_LIMIT = Group::boolean_output("over_velocity_limit", 6)
        .describe("|qd| exceeds the Table 1 velocity limit (reported, not enforced)").initial_deps(&[Dep::Each(QD0)]);
    OVER_ACCELERATION_LIMIT = Group::boolean_output("over_acceleration_limit", 6)
        .describe("|qdd| exceeds the Table 1 acceleration limit (reported, not enforced)");
    PAYLOAD = Group::real_parameter("payload", 1, &[2.5]).unit("kg").min(0.0)
        .describe("Point mass at the frame-6 origin (the wrist centre), as rtb's payload(); the paper uses 2.5 to 4 kg");
    Q0 = Group::real_parameter("q0", 6, &[1.0]).unit("rad")
        .describe("Initial joint angle (the paper's start: 1 rad on every joint)");
    QD0 = Group::real_parameter("qd0", 6, &[0.0]).unit("rad/s")
        .describe("Initial joint velocity");
    FRICTION = Group::boolean_parameter("friction", false)
        .describe("Include rtb's viscous and Coulomb joint friction (the paper runs without)");
    STOPS = Group::boolean_parameter("stops", true)
        .describe("Table 1 position limits act as rigid inelastic mechanical stops (impulses at contact, held while pushed, released when the stop would pull)");
    TAU_MAX = Group::real_parameter("tau_max", 6, TABLE1_TORQUE).unit("N.m")
        .describe("Actuator torque limit (Table 1); commands are always saturated to +-tau_max");
    FAULT_KIND_VAR = Group::enum_parameter("fault.kind", &FAULT_KIND, &[1]).tunable()
        .describe("Fault shape");
    FAULT_JOINT = Group::integer_parameter("fault.joint", &[2]).range(1.0, 6.0).tunable()
        .describe("Faulty joint, 1 to 6");
    FAULT_AMPLITUDE = Group::real_parameter("fault.amplitude", 1, &[40.0]).unit("N.m").tunable()
        .describe("Signed amplitude A (for kind = loss: the lost fraction, 0 to 1, no unit)");
    FAULT_T_ON = Group::real_parameter("fault.t_on", 1, &[1.5]).unit("s")
        .describe("Start of the fault window (inclusive)");
    FAULT_T_OFF = Group::real_parameter("fault.t_off", 1, &[2.5]).unit("s").tunable()
        .describe("End of the fault window (inclusive); must not be before fault.t_on");
    FAULT_OMEGA = Group::real_parameter("fault.omega", 1, &[0.3]).unit("rad/s").tunable()
        .describe("Angular frequency of kind = sine (absolute time, as in the paper)");
    FAULT_DECAY = Group::real_parameter("fault.decay", 1, &[0.5]).unit("1/s").tunable()
        .describe("Decay rate of kind = exponential (absolute time, as in the paper)");
    FAULT_MODE_VAR = Group::enum_parameter("fault.mode", &FAULT_MODE, &[1]).tunable()
        .describe("Add the fault torque to the actuator's or replace it");
    STEP_SIZE = Group::real_parameter("step_size", 1, &[1e-3]).unit("s")
        .describe("Longest internal RK4 step; a communication step is split into equal substeps no longer than this");
    TELEMETRY = Group::string_parameter("telemetry", "")
        .describe("Address of a puma-logger sidecar (host:port); empty: no telemetry (co-simulation only)");
    DER_Q = Group::real_derivative("q", 6, Q, &[Dep::Each(QD)]).unit("rad/s")
        .describe("der(q): the joint velocity; 0 while the joint rests on its stop (model exchange)");
    DER_QD = Group::real_derivative("qd", 6, QD, DER_QD_DEPS).unit("rad/s2")
        .describe("der(qd): the joint acceleration from forward dynamics at the current state and command (saturation, fault and stops included)");
    TAU_STOP = Group::real_output("tau_stop", 6, Variability::Continuous).unit("N.m")
        .describe("Torque the mechanical stop supplies to a joint held on it, M qdd + h - tau_applied (0 while the joint is free; 0 at the start)");
}

/// q̈ depends on q2 … q5, every q̇ and every command: not on q1 (the base turns about the
/// vertical, along gravity) nor on q6 (link 6 and the payload at the wrist centre are
/// symmetric about its axis), exactly.
const DER_QD_DEPS: &[Dep] = &[
    Dep::Elements(Q, &[&[1, 2, 3, 4]]),
    Dep::All(QD),
    Dep::All(TAU),
];
