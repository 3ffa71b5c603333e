//! Heap allocations of one warm solve of eq. 19 (the `inverse_warm` bench's update),
//! counted by a global allocator. The count is a ceiling against regressions, stated in
//! `throwlab_agents::nlp`'s module docs.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use throwlab_agents::inverse::{InverseSettings, InverseSolver};

struct Counting;

static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above with this `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Most allocations one warm solve of the bench's update may make.
const CEILING: usize = 1000;

#[test]
fn warm_solve_allocations() {
    let mut solver = InverseSolver::new(InverseSettings::default()).expect("settings");
    let cold = solver.solve_cold([0.10, 0.30]);
    assert!(cold.is_ok(), "{cold:?}");
    // The first warm solve sizes the workspaces; count the second.
    let first = solver.solve_warm([0.103, 0.302], cold.u);
    assert!(first.is_ok(), "{first:?}");
    let before = ALLOCS.load(Ordering::Relaxed);
    let sol = solver.solve_warm([0.103, 0.302], cold.u);
    let count = ALLOCS.load(Ordering::Relaxed) - before;
    assert!(sol.is_ok(), "{sol:?}");
    eprintln!(
        "warm solve: {count} allocations, {} SQP iterations",
        sol.iterations
    );
    assert!(count <= CEILING, "{count} allocations > {CEILING}");
}
