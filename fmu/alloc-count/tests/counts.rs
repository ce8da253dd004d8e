//! The counter sees allocations and reallocations of its own thread, and nothing else.

use std::hint::black_box;

use alloc_count::{Counting, allocations_in};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn counts_allocations_and_reallocations_of_this_thread_only() {
    assert_eq!(
        allocations_in(|| {
            black_box(0u64);
        }),
        0
    );
    assert_eq!(allocations_in(|| drop(black_box(Box::new(7u64)))), 1);
    let mut v: Vec<u64> = Vec::with_capacity(1);
    // A growth beyond the capacity is one reallocation.
    assert_eq!(
        allocations_in(|| v.extend_from_slice(black_box(&[1, 2, 3, 4]))),
        1
    );
    // Another thread's allocations are not this thread's.
    let other = std::thread::spawn(|| allocations_in(|| drop(black_box(vec![0u8; 64]))));
    assert_eq!(other.join().unwrap(), 1);
}
