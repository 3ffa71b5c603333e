//! Heap allocations of one warm solve of eq. 19 (the `inverse_warm` bench's update),
//! counted by a global allocator: exactly the three vectors of the `SqpSolution` the SQP
//! returns (x and the two multiplier vectors; see `throwlab_agents::nlp`'s module docs).
//! Before the buffers were kept between solves it was 234.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use throwlab_agents::inverse::{InverseSettings, InverseSolver, benchmark_instances};

struct Counting;

thread_local! {
    /// Allocations made by this thread (tests run on parallel threads).
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn allocs() -> usize {
    ALLOCS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above with this `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Most allocations one warm solve of the bench's update may make.
const CEILING: usize = 3;

#[test]
fn warm_solve_allocations() {
    let mut solver = InverseSolver::new(InverseSettings::default()).expect("settings");
    let cold = solver.solve_cold([0.10, 0.30]);
    assert!(cold.is_ok(), "{cold:?}");
    // The first warm solve sizes the workspaces; count the second.
    let first = solver.solve_warm([0.103, 0.302], cold.u);
    assert!(first.is_ok(), "{first:?}");
    let before = allocs();
    let sol = solver.solve_warm([0.103, 0.302], cold.u);
    let count = allocs() - before;
    assert!(sol.is_ok(), "{sol:?}");
    eprintln!(
        "warm solve: {count} allocations, {} SQP iterations",
        sol.iterations
    );
    assert!(count <= CEILING, "{count} allocations > {CEILING}");
}

#[test]
fn mixed_updates_allocations() {
    // The `inverse_warm_mixed` bench's updates, one solver for all (as in the bench):
    // report the spread (an update that needs Clarabel or the elastic QP allocates in it).
    let updates: Vec<_> = benchmark_instances(40, 11)
        .into_iter()
        .filter(|i| i.with_actuator_limits)
        .map(|i| (i.goal, i.u_prev))
        .collect();
    let mut solver = InverseSolver::new(InverseSettings::default()).expect("settings");
    for &(goal, u_prev) in &updates {
        solver.solve_warm(goal, u_prev);
    }
    let mut counts: Vec<usize> = updates
        .iter()
        .map(|&(goal, u_prev)| {
            let before = allocs();
            let sol = solver.solve_warm(goal, u_prev);
            assert!(sol.is_ok(), "{sol:?}");
            allocs() - before
        })
        .collect();
    counts.sort_unstable();
    eprintln!(
        "mixed warm solves: allocations min {} median {} max {}",
        counts[0],
        counts[counts.len() / 2],
        counts[counts.len() - 1]
    );
    assert_eq!(counts[counts.len() / 2], CEILING);
}
