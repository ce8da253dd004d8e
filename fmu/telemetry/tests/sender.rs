//! The sender against a test sidecar: delivery, back-pressure, absence, stalls, breaks.

mod common;

use std::time::Duration;

use common::{hello, sidecar};
use puma_telemetry::{Options, Producer};

fn send(p: &mut Producer, k: usize, n: usize) -> Option<String> {
    p.frame(k as f64 * 1e-3, |w| {
        for c in 0..n {
            w.push((k * 100 + c) as f64);
        }
    })
}

#[test]
fn every_frame_arrives_in_order_and_is_acknowledged() {
    let (addr, h) = sidecar(Duration::ZERO, None);
    let mut p = Producer::start(&addr, &hello(5), Options::default());
    for k in 0..5000 {
        assert_eq!(send(&mut p, k, 5), None);
    }
    let r = p.finish();
    let got = h.join().unwrap();
    assert_eq!(got.error, None);
    assert_eq!(got.hello.unwrap(), hello(5));
    assert_eq!(got.frames.len(), 5000);
    for (k, (t, v)) in got.frames.iter().enumerate() {
        assert_eq!(*t, k as f64 * 1e-3);
        assert_eq!(v[4], (k * 100 + 4) as f64);
    }
    assert_eq!(
        (r.produced, r.delivered, r.not_delivered()),
        (5000, 5000, 0)
    );
    assert_eq!(r.error, None);
    // finish is idempotent.
    assert_eq!(p.finish(), r);
}

#[test]
fn a_slow_sidecar_slows_the_producer_down_but_loses_nothing() {
    let (addr, h) = sidecar(Duration::from_micros(200), None);
    let opts = Options {
        capacity: 4,
        ..Options::default()
    };
    let mut p = Producer::start(&addr, &hello(3), opts);
    let t0 = std::time::Instant::now();
    for k in 0..200 {
        assert_eq!(send(&mut p, k, 3), None);
    }
    let r = p.finish();
    assert!(
        t0.elapsed() >= Duration::from_millis(30),
        "no back-pressure"
    );
    assert_eq!(h.join().unwrap().frames.len(), 200);
    assert_eq!((r.delivered, r.stalled), (200, 0));
}

#[test]
fn an_absent_sidecar_is_reported_once_and_every_frame_is_counted() {
    // A port nobody listens on: bind, read the port, close.
    let addr = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().to_string()
    };
    let mut p = Producer::start(&addr, &hello(2), Options::default());
    let mut warnings = Vec::new();
    for k in 0..300 {
        warnings.extend(send(&mut p, k, 2));
        std::thread::sleep(Duration::from_micros(50));
    }
    let r = p.finish();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].contains("cannot connect"), "{}", warnings[0]);
    assert_eq!((r.produced, r.delivered, r.not_delivered()), (300, 0, 300));
    assert!(r.error.unwrap().contains(&addr));
}

#[test]
fn a_bad_address_is_reported() {
    let mut p = Producer::start("no-port-here", &hello(1), Options::default());
    send(&mut p, 0, 1);
    let r = p.finish();
    assert_eq!(r.not_delivered(), 1);
    assert!(r.error.unwrap().contains("host:port"));
}

#[test]
fn a_stalled_sidecar_costs_one_timeout_then_frames_are_counted() {
    // Accepts but never reads: the socket buffers fill, then the ring.
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    let keep = std::thread::spawn(move || {
        let (s, _) = l.accept().unwrap();
        std::thread::sleep(Duration::from_secs(3));
        drop(s);
    });
    let opts = Options {
        capacity: 8,
        stall_timeout: Duration::from_millis(200),
        ack_timeout: Duration::from_millis(200),
        ..Options::default()
    };
    let mut p = Producer::start(&addr, &hello(500), opts);
    let t0 = std::time::Instant::now();
    let mut warnings = 0;
    for k in 0..3000 {
        warnings += send(&mut p, k, 500).is_some() as usize;
    }
    assert!(t0.elapsed() < Duration::from_secs(2), "{:?}", t0.elapsed());
    let r = p.finish();
    assert_eq!(warnings, 1);
    assert!(r.stalled > 0, "{r:?}");
    assert_eq!(r.delivered, 0);
    assert_eq!(r.not_delivered(), 3000);
    keep.join().unwrap();
}

#[test]
fn a_broken_connection_is_reported_and_the_producer_goes_on() {
    let (addr, h) = sidecar(Duration::ZERO, Some(100));
    let mut p = Producer::start(&addr, &hello(4), Options::default());
    let mut warnings = Vec::new();
    for k in 0..20000 {
        warnings.extend(send(&mut p, k, 4));
        if k % 100 == 0 {
            std::thread::sleep(Duration::from_micros(200));
        }
    }
    let r = p.finish();
    assert_eq!(h.join().unwrap().frames.len(), 100);
    assert!(warnings.len() <= 1, "{warnings:?}");
    assert_eq!(r.produced, 20000);
    assert_eq!(r.delivered, 0, "no ack on a broken connection");
    assert!(r.error.is_some());
}

#[test]
fn the_discard_receiver_counts_and_acknowledges_every_producer() {
    let (addr, receiver) = puma_telemetry::discard::spawn(2).unwrap();
    let mut a = Producer::start(&addr, &hello(4), Options::default());
    let mut b = Producer::start(&addr, &hello(2), Options::default());
    for k in 0..700 {
        assert_eq!(send(&mut a, k, 4), None);
        if k < 300 {
            assert_eq!(send(&mut b, k, 2), None);
        }
    }
    let (ra, rb) = (a.finish(), b.finish());
    let mut got = receiver.join().unwrap().unwrap();
    got.sort();
    assert_eq!(got, vec![300, 700]);
    // The acks reached the producers: everything is confirmed delivered.
    assert_eq!((ra.delivered, ra.not_delivered()), (700, 0), "{ra:?}");
    assert_eq!((rb.delivered, rb.not_delivered()), (300, 0), "{rb:?}");
}
