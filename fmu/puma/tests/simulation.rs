//! RK4 convergence on the arm and the closed loop against an independent Python run.

mod support;

use puma::closed_loop::run;
use puma::control::{ControlLaw, Controller, DesignSpec, Mode, Preset};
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
    rk4(0.0, 0.5, n, &mut q, &mut v, |_, _, q, v| {
        forward_dynamics(&model, &mut data, q, v, &zero)
    });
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

/// The tuned law of `mode` on paper fault `case`, 6 s at 1 ms, with the stops on or off.
fn tuned_run(mode: Mode, case: u8, stops: bool) -> Vec<(Vec6, Vec6)> {
    let model = Model::puma560();
    let fault = Fault::new(FaultSpec::paper_case(case, 1.0)).unwrap();
    let traj = Trajectory::paper();
    let settings = PlantSettings {
        stops,
        ..PlantSettings::default()
    };
    let mut plant =
        Plant::new(model.clone(), fault, settings, traj.start(), Vec6::zeros()).unwrap();
    let v = Preset::Tuned.values(mode).unwrap();
    let feedback = DesignSpec::paper_point(2.5, v.source, v.poles.unwrap())
        .design(&model)
        .unwrap()
        .gain;
    let law = ControlLaw {
        mode,
        pid: v.pid,
        feedback,
        feedback_ki: v.feedback_ki,
        derivative: v.derivative,
        compensation: v.compensation,
        tau_max: Vec6::from_row_slice(&model.limits().torque),
        anti_windup: v.anti_windup,
    };
    let mut ctrl = Controller::new(law, traj, model, 0.0).unwrap();
    let mut out = Vec::new();
    run(&mut plant, &mut ctrl, 1e-3, 6000, |s| {
        assert!(!s.flags.position_limit.iter().any(|&x| x), "t = {}", s.t);
        out.push((s.q, s.qd));
    })
    .unwrap();
    out
}

#[test]
fn runs_that_never_touch_a_stop_are_the_same_with_and_without_stops() {
    // The stop law acts only at contact: with no contact the step is the stop-free RK4 step,
    // bit for bit (the tuned laws on the paper's three fault cases).
    for mode in [Mode::Pid, Mode::PolePlacement, Mode::Hybrid] {
        for case in [1, 2, 3] {
            let on = tuned_run(mode, case, true);
            let off = tuned_run(mode, case, false);
            assert!(on == off, "{mode:?} case {case}");
        }
    }
}

#[test]
fn a_falling_arm_is_held_exactly_on_its_stop_and_never_gains_energy_at_an_impact() {
    let model = Model::puma560().with_payload(4.0).unwrap();
    let qmax = model.limits().position;
    let mut plant = Plant::new(
        model,
        Fault::none(),
        PlantSettings::default(),
        Vec6::repeat(1.0),
        Vec6::zeros(),
    )
    .unwrap();
    let (mut impacts, mut held_steps) = (0, 0);
    for k in 0..3000 {
        plant.step(k as f64 * 1e-3, 1e-3, &Vec6::zeros()).unwrap();
        let e = plant.events();
        assert!(e.energy_change <= 0.0, "t = {}: {e:?}", k as f64 * 1e-3);
        impacts += (e.energy_change < 0.0) as u32;
        for (j, &limit) in qmax.iter().enumerate() {
            assert!(plant.q()[j].abs() <= limit, "joint {} past its stop", j + 1);
            if plant.stops()[j] != puma::stops::Stop::Free {
                held_steps += 1;
                assert_eq!(plant.q()[j].abs(), limit);
                assert_eq!(plant.qd()[j], 0.0);
                assert!(
                    plant.tau_stop()[j] * plant.q()[j] < 0.0,
                    "the stop pushes back"
                );
            } else {
                assert_eq!(plant.tau_stop()[j], 0.0);
            }
        }
    }
    // Joint 3 lands at 0.814 s (an impact), bounces off, lands again and rests until 2.30 s.
    assert!(impacts >= 2, "{impacts}");
    assert!((1100..1300).contains(&held_steps), "{held_steps}");
}
