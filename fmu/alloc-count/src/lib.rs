//! # alloc-count — how many heap allocations a piece of code makes
//!
//! The no-allocation tests of the hot paths (dynamics, plant and controller steps, FMU
//! doStep, telemetry frames) install [`Counting`] as the test binary's global allocator and
//! count the allocations of the calling thread around the code under test:
//!
//! ```text
//! #[global_allocator]
//! static GLOBAL: alloc_count::Counting = alloc_count::Counting;
//!
//! assert_eq!(alloc_count::allocations_in(|| hot_path()), 0);
//! ```
//!
//! The count is per thread, so other test threads running at the same time do not disturb it.
#![warn(missing_docs)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// The system allocator, counting every allocation and reallocation of each thread.
pub struct Counting;

// SAFETY: every call is forwarded unchanged to the system allocator; only a thread-local
// counter (a const-initialised Cell, which never allocates) is touched besides.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations the calling thread has made so far (with [`Counting`] installed).
pub fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

/// Allocations the calling thread makes while running `f`.
pub fn allocations_in(f: impl FnOnce()) -> usize {
    let before = allocations();
    f();
    allocations() - before
}
