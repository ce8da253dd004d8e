//! Queuing a frame allocates nothing on the simulation thread (after the ring is built).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::time::Duration;

use puma_telemetry::{Options, Producer};

struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

fn allocs() -> u64 {
    ALLOCS.with(|c| c.get())
}

#[test]
fn frames_are_sent_without_allocating() {
    // A sidecar slower than the producer and a small ring: the producer waits for buffers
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
    let before = allocs();
    for k in 4..5000 {
        frame(&mut p, k);
    }
    let during = allocs() - before;
    let r = p.finish();
    assert_eq!(during, 0, "{during} allocations while sending 4996 frames");
    assert_eq!(r.delivered, 5000);
    assert_eq!(h.join().unwrap().frames.len(), 5000);
}
