//! The run's cycles allocate nothing: a counting global allocator sees the same number of
//! allocations for a run of 10 000 cycles as for one of 1 000 (what a run allocates, it
//! allocates before its first cycle and after its last), for every controller, with the
//! log stream on.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

use xytune_core::scenario::ControllerKind;
use xytune_core::supervised::SupervisedLoop;
use xytune_rig::clock::MockClock;
use xytune_rig::simulated_stage;
use xytune_rig::stage_run::{self, RunOptions};

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

#[allow(unsafe_code)]
// SAFETY: every call is forwarded to the system allocator unchanged; only a counter is added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: the caller's contract is System's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `stage_run::run` over `steps` cycles of the circle with `kind`
/// (the loop, the stage and the log channel made beforehand).
fn allocations(kind: ControllerKind, steps: usize) -> u64 {
    let mut s = xytune_core::presets::reproduction().with_controller(kind);
    s.duration = 10.0;
    let mut lp = SupervisedLoop::with_default_limits(&s).unwrap();
    lp.enable().unwrap();
    let mut stage = simulated_stage(&s).unwrap();
    let (tx, rx) = std::sync::mpsc::sync_channel(steps + 16);
    let mut opts = RunOptions::new(steps);
    opts.log = Some(tx);
    let clock = MockClock::new();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let report = stage_run::run(&mut lp, &mut stage, clock, &opts);
    let n = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert_eq!(report.stop, None);
    assert_eq!(report.cycles as usize, steps);
    assert_eq!(report.log_dropped, 0);
    drop(opts);
    assert!(rx.iter().count() >= steps, "every row streamed");
    n
}

#[test]
fn ten_thousand_cycles_allocate_no_more_than_a_thousand() {
    for kind in ControllerKind::ALL {
        let (short, long) = (allocations(kind, 1000), allocations(kind, 10_000));
        println!(
            "{}: {short} allocations for 1 000 cycles, {long} for 10 000",
            kind.id()
        );
        assert_eq!(long, short, "{}: the cycles allocate", kind.id());
    }
}
