//! An FMU's fmi2DoStep path (the layer's checks plus the model's step) allocates nothing:
//! both models driven in-process through `fmi2_export::Instance` under a counting allocator.

use alloc_count::allocations_in;
use fmi2_export::{Instance, Logger, Model, Status};

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

fn running<M: Model>() -> Instance<M> {
    let mut inst = Instance::<M>::new(Logger::silent());
    assert_eq!(inst.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization(), Status::Ok);
    assert_eq!(inst.exit_initialization(), Status::Ok);
    inst
}

#[test]
fn plant_and_controller_steps_do_not_allocate() {
    let mut plant = running::<puma_plant::PumaPlant>();
    let mut ctrl = running::<puma_controller::PumaController>();
    let tau_vr: Vec<u32> = (1..=6).collect();
    let q_vr: Vec<u32> = (7..=18).collect();
    let ctrl_in: Vec<u32> = (1..=12).collect();
    let ctrl_tau: Vec<u32> = (13..=18).collect();
    let mut state = [0.0; 12];
    let mut tau = [0.0; 6];
    // 300 steps: the controller's frozen-time poles refresh (every 0.1 s) is inside.
    let n = allocations_in(|| {
        for k in 0..300 {
            let t = k as f64 * 1e-3;
            assert_eq!(plant.get_real(&q_vr, &mut state), Status::Ok);
            assert_eq!(ctrl.set_real(&ctrl_in, &state), Status::Ok);
            assert_eq!(ctrl.get_real(&ctrl_tau, &mut tau), Status::Ok);
            assert_eq!(plant.set_real(&tau_vr, &tau), Status::Ok);
            assert_eq!(plant.do_step(t, 1e-3), Status::Ok);
            assert_eq!(ctrl.do_step(t, 1e-3), Status::Ok);
        }
    });
    let p = allocations_in(|| {
        for k in 300..310 {
            plant.do_step(k as f64 * 1e-3, 1e-3);
        }
    });
    let c = allocations_in(|| {
        for k in 300..310 {
            ctrl.do_step(k as f64 * 1e-3, 1e-3);
        }
    });
    let g = allocations_in(|| {
        for _ in 0..10 {
            plant.get_real(&q_vr, &mut state);
            ctrl.set_real(&ctrl_in, &state);
        }
    });
    assert_eq!(
        n, 0,
        "{n} heap allocations in 300 co-simulation steps (plant step {p}, controller step {c}, get/set {g} per 10)"
    );
}
