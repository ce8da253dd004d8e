//! RK4 convergence on the arm and the closed loop against an independent Python run.

mod support;

use puma::closed_loop::run;
use puma::control::{ControlLaw, Controller, Mode, Preset};
use puma::fault::{Fault, FaultSpec};
use puma::integrate::rk4;
use puma::plant::{Plant, PlantSettings};
use puma::trajectory::Trajectory;
use puma::{Data, Model, Vec6, dynamics::forward_dynamics};
use support::read_npy;

/// Integrates the unforced arm (falling under gravity) over 0.5 s with n steps.
fn fall(n: usize) -> (Vec6, Vec6) {
    let model = Model::puma560();
    let mut data = Data::new(&model);
    let mut q = Vec6::repeat(1.0);
    let mut v = Vec6::new(0.3, -0.2, 0.1, 0.5, -0.4, 0.2);
    let zero = Vec6::zeros();
    rk4(
        0.0,
        0.5,
        n,
        &mut q,
        &mut v,
        |_, _, q, v| forward_dynamics(&model, &mut data, q, v, &zero),
        |_, _| {},
    );
    (q, v)
}

#[test]
fn rk4_converges_with_fourth_order() {
    let (q_ref, v_ref) = fall(6400);
    let mut errors = Vec::new();
    for n in [25, 50, 100, 200] {
        let (q, v) = fall(n);
        errors.push(((q - q_ref).amax()).max((v - v_ref).amax()));
    }
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        eprintln!(
            "error {:.3e} -> {:.3e}: observed order {order:.3}",
            w[0], w[1]
        );
        assert!(
            (3.8..4.3).contains(&order),
            "observed order {order} (errors {errors:?})"
        );
    }
}

fn tuned_pid_case1() -> (Plant, Controller) {
    let model = Model::puma560();
    let fault = Fault::new(FaultSpec::paper_case(1, 1.0)).unwrap();
    let traj = Trajectory::paper();
    let plant = Plant::new(
        model.clone(),
        fault,
        PlantSettings::default(),
        traj.start(),
        Vec6::zeros(),
    )
    .unwrap();
    let v = Preset::Tuned.values(Mode::Pid).unwrap();
    let law = ControlLaw {
        mode: Mode::Pid,
        pid: v.pid,
        feedback: Default::default(),
        feedback_ki: v.feedback_ki,
        derivative: v.derivative,
        compensation: v.compensation,
        tau_max: Vec6::from_row_slice(&model.limits().torque),
        anti_windup: v.anti_windup,
    };
    let ctrl = Controller::new(law, traj, model, 0.0).unwrap();
    (plant, ctrl)
}

#[test]
fn closed_loop_matches_independent_python_simulation() {
    let reference = read_npy("closed_loop_reference.npy");
    let (mut plant, mut ctrl) = tuned_pid_case1();
    let h = 1e-3;
    let steps = reference.rows - 1;
    let mut k = 0;
    let mut worst_q = 0.0f64;
    let mut worst_tau = 0.0f64;
    let mut max_e2 = 0.0f64;
    run(&mut plant, &mut ctrl, h, steps, |s| {
        let r = reference.row(k);
        assert!((s.t - r[0]).abs() < 1e-12);
        for i in 0..6 {
            worst_q = worst_q.max((s.q[i] - r[1 + i]).abs());
            worst_tau = worst_tau.max((s.tau_cmd[i] - r[13 + i]).abs());
        }
        max_e2 = max_e2.max(s.e[1].abs());
        k += 1;
    })
    .unwrap();
    eprintln!(
        "closed loop vs Python: max |dq| = {worst_q:.2e} rad, max |dtau| = {worst_tau:.2e} N.m, max |e2| = {max_e2:.4} rad"
    );
    assert_eq!(k, reference.rows);
    assert!(worst_q <= 1e-6, "max |q - q_python| = {worst_q:.3e} rad");
    // The run is the one REFERENCE §2 describes: max |e2| ≈ 0.027 rad under fault 1.
    assert!((0.02..0.035).contains(&max_e2), "max |e2| = {max_e2}");
}
