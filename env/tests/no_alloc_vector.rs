//! `VecThrowEnv::step` and `step_normalized` perform no heap allocation of their own after
//! the first step (issue 28), on the calling thread or on rayon's workers: counted with a
//! global counting allocator. What remains is rayon's: `install` pushes its job on the
//! pool's injector queue (crossbeam), which takes a new block every 63 jobs (measured: 3
//! allocations in 200 steps, against 0 of ours). This binary holds this one test, so that no other test's thread
//! allocates during the count; the pool is built and warmed before it starts.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use throwlab_env::{ArmCommand, EnvConfig, VecThrowEnv};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn vector_steps_do_not_allocate_on_any_thread() {
    let n = 64;
    // Episodes of 3 throws end, so autoreset steps are counted too.
    let config = EnvConfig {
        max_throws: 3,
        ..EnvConfig::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let mut v = VecThrowEnv::new(config, n, true).unwrap();
    v.reset(Some(7));
    let commands: Vec<_> = (0..n)
        .map(|i| ArmCommand::new(-2400.0 + i as f64, 184.0, -0.1))
        .collect();
    let normalized = vec![0.1; n * 3];
    // Warm up: the pool's threads and their first jobs.
    pool.install(|| v.step(&commands).unwrap());
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for k in 0..200usize {
        if k % 2 == 0 {
            pool.install(|| v.step(&commands).unwrap());
        } else {
            pool.install(|| v.step_normalized(&normalized).unwrap());
        }
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    let steps = 200;
    // One injector block per 63 jobs pushed (the warm-up's among them), nothing else.
    let rayon_blocks = (steps + 1) / 63 + 1;
    assert!(
        after - before <= rayon_blocks,
        "{} allocations in {steps} vector steps (rayon's injector accounts for at most \
         {rayon_blocks})",
        after - before
    );
}
