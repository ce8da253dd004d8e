//! The FMU models in-process, with telemetry into an in-process sidecar.

mod common;

use std::sync::atomic::Ordering;

use common::Sidecar;
use puma_logger::inprocess::{closed_loop, paper_params};

#[test]
fn both_models_stream_every_step_and_outputs_do_not_change() {
    let (p, c) = paper_params();
    let off = closed_loop(1.0, 1e-3, &p, &c, None, true).unwrap();
    let sc = Sidecar::start("loop.rrd", false);
    let on = closed_loop(1.0, 1e-3, &p, &c, Some(&sc.addr), true).unwrap();
    let s = sc.join();
    assert_eq!(s.connections, 2);
    assert_eq!(s.failed, 0);
    assert_eq!(s.frames, 2 * 1001);
    // Bit for bit.
    assert_eq!(on, off);
}

#[test]
fn an_absent_sidecar_changes_nothing() {
    let (p, c) = paper_params();
    let off = closed_loop(0.5, 1e-3, &p, &c, None, true).unwrap();
    let port = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().port()
    };
    let absent = closed_loop(0.5, 1e-3, &p, &c, Some(&format!("127.0.0.1:{port}")), true).unwrap();
    assert_eq!(absent, off);
}

#[test]
fn a_producer_that_breaks_off_does_not_disturb_the_others() {
    let sc = Sidecar::start("mixed.rrd", true);
    let addr = sc.addr.clone();
    // A producer that sends half a stream and disappears while the FMUs run.
    let half = {
        let s = common::stream("rogue", 3, 200);
        s[..s.len() / 2].to_vec()
    };
    let rogue = std::thread::spawn(move || {
        use std::io::Write;
        let mut s = std::net::TcpStream::connect(&addr).unwrap();
        s.write_all(&half).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
    });
    let (p, c) = paper_params();
    let off = closed_loop(0.5, 1e-3, &p, &c, None, true).unwrap();
    let on = closed_loop(0.5, 1e-3, &p, &c, Some(&sc.addr), true).unwrap();
    rogue.join().unwrap();
    assert_eq!(on, off);
    std::thread::sleep(std::time::Duration::from_millis(100));
    sc.stop.store(true, Ordering::Release);
    let s = sc.join();
    assert_eq!(s.connections, 3);
    assert_eq!(s.failed, 1);
    assert!(s.frames >= 2 * 501);
}

#[test]
fn a_restored_fmu_state_sends_the_earlier_times_again_on_the_same_connection() {
    use fmi2_export::{Instance, Logger, Status};
    let sc = Sidecar::start("rollback.rrd", false);
    let log = Logger::new(None, core::ptr::null_mut(), "plant", false, &[]);
    let mut plant = Instance::<puma_plant::PumaPlant>::new(log);
    assert_eq!(plant.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(plant.enter_initialization(), Status::Ok);
    let layout = plant.layout();
    let vr = (1..=layout.len() as u32)
        .find(|&vr| layout.name(vr) == "telemetry")
        .expect("the plant has a telemetry parameter");
    let addr = [Some(std::ffi::CString::new(sc.addr.as_str()).unwrap())];
    assert_eq!(plant.set_string(&[vr], &addr), Status::Ok);
    assert_eq!(plant.exit_initialization(), Status::Ok);
    let mut snap = None;
    for k in 0..200 {
        if k == 100 {
            snap = Some(plant.snapshot().unwrap());
        }
        assert_eq!(plant.do_step(k as f64 * 1e-3, 1e-3), Status::Ok);
    }
    assert_eq!(plant.restore(snap.as_ref().unwrap()), Status::Ok);
    for k in 100..200 {
        assert_eq!(plant.do_step(k as f64 * 1e-3, 1e-3), Status::Ok);
    }
    assert_eq!(plant.terminate(), Status::Ok);
    drop(snap);
    let s = sc.join();
    // One connection; t0, 200 steps, then 100 steps again after the rollback.
    assert_eq!((s.connections, s.failed, s.frames), (1, 0, 1 + 200 + 100));
}
