//! The control tick allocates nothing: a counting global allocator around the per-tick core
//! (PTA evaluation, IK of both legs, model ZMP, CoP) and around `Walker::tick` in steady
//! walking, through lift-offs, touchdowns and the planning of the next steps.

#[path = "../benches/common/mod.rs"]
mod common;

use pta_core::Kinematics;
use pta_walker::Walker;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the counter is a const-initialised thread local
// (no allocation on first use).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> u64 {
    let before = ALLOCS.with(Cell::get);
    f();
    ALLOCS.with(Cell::get) - before
}

#[test]
fn the_counter_sees_allocations() {
    let n = allocations_in(|| {
        let v: Vec<u64> = std::hint::black_box(Vec::with_capacity(8));
        drop(std::hint::black_box(v));
    });
    assert_eq!(n, 1);
}

#[test]
fn tick_core_allocates_nothing() {
    let (model, p) = common::setup();
    let (ds, ss) = common::steady_step(&model, &p);
    let mut kin = Kinematics::for_dynamics(&model);
    let forces = [[6.0, 6.0, 8.0], [0.0, 0.0, 0.0]];
    let mut acc = 0.0;
    let n = allocations_in(|| {
        for phase in [&ds, &ss] {
            let ticks = (phase.duration * 1000.0).round() as usize;
            for i in 0..ticks {
                acc += common::tick_core(&model, &mut kin, phase, i as f64 * 0.001, &forces);
            }
        }
    });
    assert!(acc.is_finite());
    assert_eq!(n, 0, "{n} allocations in one step of ticks");
}

#[test]
fn walker_tick_allocates_nothing_in_steady_walking() {
    let (model, mut p) = common::setup();
    p.command.walk_on_start = true;
    let mut odometry = pta_core::LeggedOdometry::new(&model);
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let dt = 0.005;
    let mut t = 0.0;
    // The legged odometry the node runs after each tick, on the walker's output.
    let odometry_tick = |odometry: &mut pta_core::LeggedOdometry, w: &Walker, t: f64| {
        let s = w.status();
        let feet = [s.targets.feet[0].p, s.targets.feet[1].p];
        odometry
            .update(w.model(), t, s.support, &s.joints.q, feet)
            .time
    };
    // Into steady walking: the start and the first step (buffers grow to their size here).
    while t < 8.2 {
        common::feed(&mut w, t);
        w.tick(t);
        odometry_tick(&mut odometry, &w, t);
        t += dt;
    }
    let steps_before = w.tick(t).step;
    t += dt;
    // Three more steps of 3 s: lift-offs, touchdowns, the design search of each next step.
    let mut last = steps_before;
    let n = allocations_in(|| {
        for _ in 0..1800 {
            common::feed(&mut w, t);
            last = w.tick(t).step;
            odometry_tick(&mut odometry, &w, t);
            t += dt;
        }
    });
    assert!(
        last >= steps_before + 2,
        "walked from step {steps_before} to {last}"
    );
    assert_eq!(
        n, 0,
        "{n} allocations in 1800 walking ticks and their odometry updates"
    );
}
