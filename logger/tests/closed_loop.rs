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
