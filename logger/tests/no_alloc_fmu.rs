//! With telemetry on, the FMUs' steps allocate nothing after the first one (which connects
//! and sends the hello): the frames travel in preallocated buffers.

mod common;

use std::ffi::CString;

use alloc_count::allocations;
use fmi2_export::{Instance, Logger, Model, Status};

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

fn running<M: Model>(name: &str, telemetry: &str) -> Instance<M> {
    let log = Logger::new(None, core::ptr::null_mut(), name, false, &[]);
    let mut inst = Instance::<M>::new(log);
    assert_eq!(inst.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization(), Status::Ok);
    let l = inst.layout();
    let vr = (0..)
        .map(|vr| (vr, l.name(vr)))
        .take(l.len() + 1)
        .find(|(_, n)| n == "telemetry")
        .expect("a telemetry parameter")
        .0;
    let v = [Some(CString::new(telemetry).unwrap())];
    assert_eq!(inst.set_string(&[vr], &v), Status::Ok);
    assert_eq!(inst.exit_initialization(), Status::Ok);
    inst
}

#[test]
fn steps_with_telemetry_do_not_allocate() {
    let sc = common::Sidecar::start("alloc.rrd", false);
    let mut plant = running::<puma_plant::PumaPlant>("plant", &sc.addr);
    let mut ctrl = running::<puma_controller::PumaController>("controller", &sc.addr);
    let tau_vr: Vec<u32> = (1..=6).collect();
    let q_vr: Vec<u32> = (7..=18).collect();
    let ctrl_in: Vec<u32> = (1..=12).collect();
    let ctrl_tau: Vec<u32> = (13..=18).collect();
    let (mut state, mut tau) = ([0.0; 12], [0.0; 6]);
    let mut step = |k: usize| {
        let t = k as f64 * 1e-3;
        assert_eq!(plant.get_real(&q_vr, &mut state), Status::Ok);
        assert_eq!(ctrl.set_real(&ctrl_in, &state), Status::Ok);
        assert_eq!(ctrl.get_real(&ctrl_tau, &mut tau), Status::Ok);
        assert_eq!(plant.set_real(&tau_vr, &tau), Status::Ok);
        assert_eq!(plant.do_step(t, 1e-3), Status::Ok);
        assert_eq!(ctrl.do_step(t, 1e-3), Status::Ok);
    };
    // The first steps connect, send the hellos and set up the threads' parking.
    for k in 0..200 {
        step(k);
    }
    let before = allocations();
    for k in 200..3000 {
        step(k);
    }
    let n = allocations() - before;
    assert_eq!(n, 0, "{n} allocations in 2800 steps with telemetry");
    assert_eq!(plant.terminate(), Status::Ok);
    assert_eq!(ctrl.terminate(), Status::Ok);
    let s = sc.join();
    assert_eq!((s.connections, s.failed, s.frames), (2, 0, 2 * 3001));
}
