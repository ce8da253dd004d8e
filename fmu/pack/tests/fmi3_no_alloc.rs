//! The FMI 3.0 hot paths allocate nothing: fmi3DoStep with the array getters and setters
//! (also with event mode and early return on), and model exchange's derivatives — both
//! models driven in-process through `fmi3_export::Instance` under a counting allocator.

use alloc_count::allocations_in;
use fmi2_export::{Interface, Logger, MeVector, Model, Status};
use fmi3_export::{CoSimulationFlags, Instance};

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

fn running<M: Model>(interface: Interface, flags: CoSimulationFlags) -> Instance<M> {
    let mut inst = Instance::<M>::new(Logger::silent(), interface, flags);
    assert_eq!(inst.enter_initialization(0.0, None), Status::Ok);
    assert_eq!(inst.exit_initialization(), Status::Ok);
    inst
}

#[test]
fn fmi3_steps_and_derivatives_do_not_allocate() {
    for flags in [
        CoSimulationFlags::default(),
        CoSimulationFlags {
            event_mode_used: true,
            early_return_allowed: true,
        },
    ] {
        let mut plant = running::<puma_plant::PumaPlant>(Interface::CoSimulation, flags);
        let mut ctrl = running::<puma_controller::PumaController>(Interface::CoSimulation, flags);
        if flags.event_mode_used {
            assert_eq!(plant.update_discrete_states().map(|_| ()), Ok(()));
            assert_eq!(plant.enter_step_mode(), Status::Ok);
        }
        // FMI 3.0 value references: plant tau 1, q 2, qd 3; controller q 1, qd 2, tau 3.
        let mut state = [0.0; 12];
        let mut tau = [0.0; 6];
        let n = allocations_in(|| {
            for k in 0..300 {
                let t = k as f64 * 1e-3;
                assert_eq!(plant.get_float64(&[2, 3], &mut state), Status::Ok);
                assert_eq!(ctrl.get_float64(&[3], &mut tau), Status::Ok);
                assert_eq!(plant.set_float64(&[1], &tau), Status::Ok);
                assert!(plant.do_step(t, 1e-3).is_ok());
                if !flags.event_mode_used {
                    assert_eq!(ctrl.set_float64(&[1, 2], &state), Status::Ok);
                    assert!(ctrl.do_step(t, 1e-3).is_ok());
                }
            }
        });
        assert_eq!(
            n, 0,
            "{n} heap allocations in 300 FMI 3.0 steps ({flags:?})"
        );
    }
    let mut me =
        running::<puma_plant::PumaPlant>(Interface::ModelExchange, CoSimulationFlags::default());
    assert!(me.update_discrete_states().is_ok());
    assert_eq!(me.enter_continuous_time_mode(), Status::Ok);
    let mut x = [0.0; 12];
    let mut dx = [0.0; 12];
    let mut z = [0.0; 12];
    assert_eq!(me.get_me_vector(MeVector::States, &mut x), Status::Ok);
    let n = allocations_in(|| {
        for k in 1..200 {
            assert_eq!(me.set_time(k as f64 * 1e-4), Status::Ok);
            assert_eq!(me.set_continuous_states(&x), Status::Ok);
            assert_eq!(me.get_me_vector(MeVector::Derivatives, &mut dx), Status::Ok);
            assert_eq!(
                me.get_me_vector(MeVector::EventIndicators, &mut z),
                Status::Ok
            );
            for (xi, di) in x.iter_mut().zip(&dx) {
                *xi += 1e-4 * di;
            }
        }
    });
    assert_eq!(
        n, 0,
        "{n} heap allocations in 200 model-exchange evaluations"
    );
}
