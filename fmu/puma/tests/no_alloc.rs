//! The dynamics, the linearization, the plant step and the controller update never touch
//! the heap: a counting global allocator sees zero allocations while they run.

use alloc_count::allocations_in;
use puma::control::{ControlLaw, Controller, Mode, Preset};
use puma::derivatives::linearize;
use puma::dynamics::{forward_dynamics, gravity_torque, mass_matrix, rnea};
use puma::eigen::eigenvalues;
use puma::fault::{Fault, FaultSpec};
use puma::kinematics::link_frames;
use puma::plant::{Plant, PlantSettings};
use puma::trajectory::Trajectory;
use puma::{Data, Model, Vec6};

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

#[test]
fn hot_paths_do_not_allocate() {
    let model = Model::puma560();
    let mut data = Data::new(&model);
    let traj = Trajectory::paper();
    let fault = Fault::new(FaultSpec::paper_case(1, 1.0)).unwrap();
    let mut plant = Plant::new(
        model.clone(),
        fault,
        PlantSettings::default(),
        traj.start(),
        Vec6::zeros(),
    )
    .unwrap();
    let v = Preset::Tuned.values(Mode::Hybrid).unwrap();
    let law = ControlLaw {
        mode: Mode::Hybrid,
        pid: v.pid,
        feedback: Default::default(),
        feedback_ki: v.feedback_ki,
        derivative: v.derivative,
        compensation: puma::control::Compensation::Feedforward,
        tau_max: Vec6::from_row_slice(&model.limits().torque),
        anti_windup: true,
    };
    let mut ctrl = Controller::new(law, traj, model.clone(), 0.0).unwrap();
    let q = Vec6::new(0.1, 0.2, 0.3, 0.4, 0.5, 0.6);
    let n = allocations_in(|| {
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            std::hint::black_box(rnea(&model, &mut data, &q, &q, &q));
            std::hint::black_box(mass_matrix(&model, &mut data, &q));
            std::hint::black_box(gravity_torque(&model, &mut data, &q));
            std::hint::black_box(forward_dynamics(&model, &mut data, &q, &q, &q));
            let lin = linearize(&model, &mut data, &q, &q, &q);
            std::hint::black_box(eigenvalues(&lin.state_space().unwrap().a));
            std::hint::black_box(link_frames(&model, &q));
            let tau = ctrl.update(t, plant.q(), plant.qd()).unwrap();
            plant.step(t, 1e-3, &tau).unwrap();
        }
    });
    assert_eq!(n, 0, "{n} heap allocations in the hot paths");
    // The counter works: a Vec allocates.
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 10]))) > 0);
}
