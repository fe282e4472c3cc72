//! A counting global allocator, to prove that per-cycle functions do not touch the heap.
//!
//! [`CountingAllocator`] forwards to the system allocator and counts, per thread, every
//! `alloc`, `alloc_zeroed` and `realloc` (the test harness runs tests on several threads; a
//! thread-local count sees only the allocations of the test that reads it). It is not installed
//! by this module: a test binary that counts allocations declares it itself,
//!
//! ```ignore
//! #[global_allocator]
//! static ALLOCATOR: support::CountingAllocator = support::CountingAllocator;
//! ```
//!
//! so that the binaries that do not count keep the plain system allocator. The counting
//! functions first check that the allocator is installed and panic otherwise: a forgotten
//! declaration cannot make a test pass with a count of zero.
//!
//! This file depends on `std` only: the facade crate's `tests/no_allocation.rs` includes it
//! with `#[path]`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting the allocations of each thread.
pub struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_allocation() {
    // `try_with`: the thread-local may already be gone while a thread shuts down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

fn allocations_so_far() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: every call is forwarded unchanged to `System`; counting touches no allocator state.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_allocation();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count_allocation();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_allocation();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Panics unless [`CountingAllocator`] is the global allocator of this binary (one probe
/// allocation must be counted).
fn assert_installed() {
    let before = allocations_so_far();
    drop(std::hint::black_box(Box::new(0_u8)));
    assert!(
        allocations_so_far() > before,
        "CountingAllocator is not the #[global_allocator] of this test binary"
    );
}

/// Heap allocations made on this thread while `f` runs once.
pub fn allocations_during(f: impl FnOnce()) -> usize {
    assert_installed();
    let before = allocations_so_far();
    f();
    allocations_so_far() - before
}

/// Heap allocations made on this thread by the second of two calls of `f` (the first one is a
/// warm-up, for lazy initialisation in dependencies).
pub fn allocations_after_warm_up(mut f: impl FnMut()) -> usize {
    f();
    allocations_during(f)
}
