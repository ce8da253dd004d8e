//! Queuing a frame allocates nothing on the simulation thread (after the ring is built),
//! also when it waits for room.

mod common;

use std::time::Duration;

use alloc_count::allocations;
use puma_telemetry::{Options, Producer};

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

#[test]
fn frames_are_sent_without_allocating() {
    // A sidecar slower than the producer and a small ring: the producer waits for room
    // (back-pressure), for the first time only after the measurement started.
    let (addr, h) = common::sidecar(Duration::from_micros(20), None);
    let opts = Options {
        capacity: 16,
        ..Options::default()
    };
    let mut p = Producer::start(&addr, &common::hello(64), opts);
    let frame = |p: &mut Producer, k: usize| {
        p.frame(k as f64, |w| {
            for c in 0..64 {
                w.push(c as f64);
            }
        })
    };
    for k in 0..4 {
        assert_eq!(frame(&mut p, k), None);
    }
    let before = allocations();
    for k in 4..5000 {
        frame(&mut p, k);
    }
    let during = allocations() - before;
    let r = p.finish();
    assert_eq!(during, 0, "{during} allocations while sending 4996 frames");
    assert_eq!(r.delivered, 5000);
    assert_eq!(h.join().unwrap().frames.len(), 5000);
}
