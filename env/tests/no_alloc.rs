//! `step` performs no heap allocation after construction (SPEC §7), counted with a
//! counting global allocator. The count is per thread: the test harness's own threads
//! may allocate at any time (a global count failed once that way).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use throwlab_env::{ArmCommand, EnvConfig, NoisePreset, ThrowEnv};

struct Counting;
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: no count while the thread-local is being torn down.
    let _ = ALLOCATIONS.try_with(|a| a.set(a.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_does_not_allocate_after_construction() {
    for preset in NoisePreset::ALL {
        let mut config = EnvConfig::preset(preset);
        config.max_throws = 1000;
        let mut env = ThrowEnv::new(config).unwrap();
        env.reset(Some(1));
        let before = allocations();
        for k in 0..50 {
            let c = ArmCommand::new(-2400.0 + 10.0 * k as f64, 184.0, -0.1);
            let s = env.step(c).unwrap();
            std::hint::black_box(s);
        }
        // Rejected input must not allocate either.
        let _ = std::hint::black_box(env.step(ArmCommand::new(1.0, 1.0, 1.0)));
        let after = allocations();
        assert_eq!(
            after - before,
            0,
            "{preset}: {} allocations in 50 steps",
            after - before
        );
    }
}
