//! A batch step allocates nothing: the counting allocator below sees every heap
//! allocation in this test binary (all threads), and a step must add none; with
//! vehicle contact, a pile-up beyond the room kept per car allocates unless
//! `Batch::reserve_contact_pairs` made room for it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use rollcage::batch::Batch;
use rollcage::{scenes, VehicleModel, VehicleParams};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn steps_allocate(threads: usize, keep_wheel_vectors: bool, vehicle_contact: bool) -> usize {
    let terrain = Arc::new(scenes::bench_hills());
    let mut b = Batch::new(terrain);
    b.set_threads(threads).unwrap();
    b.set_keep_wheel_vectors(keep_wheel_vectors);
    let m = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    for i in 0..256 {
        let (x, y, yaw) = if vehicle_contact {
            // Packed 5 m by 2.5 m, so neighbours touch and the pair code runs.
            ((i % 16) as f64 * 5.0, (i / 16) as f64 * 2.5, 0.0)
        } else {
            scenes::bench_fleet_spawn(i, 256)
        };
        let id = b.add_on_ground(m, x, y, yaw, 0.0).unwrap();
        b.set_controls(id, scenes::bench_fleet_controls(i, 0.0))
            .unwrap();
    }
    b.set_vehicle_contact(vehicle_contact);
    // Warm-up: the pool's threads start and settle.
    for _ in 0..10 {
        b.step(1.0 / 240.0, 4).unwrap();
    }
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for _ in 0..50 {
        b.step(1.0 / 240.0, 4).unwrap();
    }
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

/// Allocations in the first step of 64 sedans parked 1.5 m apart along x and 1 m along
/// y, all boxes overlapping their neighbours' (about 10 pairs per car, far more than
/// the 2 per car the batch keeps room for), after `reserve_contact_pairs(reserve)`.
fn pile_up_allocates(reserve: usize) -> usize {
    let mut b = Batch::new(Arc::new(scenes::bench_hills()));
    let m = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    for i in 0..64 {
        let (x, y) = ((i % 8) as f64 * 1.5, (i / 8) as f64);
        b.add_on_ground(m, x, y, 0.0, 0.0).unwrap();
    }
    b.reserve_contact_pairs(reserve).unwrap();
    b.set_vehicle_contact(true); // the room asked for before contact is on is kept
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    b.step(1.0 / 240.0, 1).unwrap();
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

// One test function, so no other test of this binary allocates while it counts.
#[test]
fn stepping_a_batch_allocates_nothing_on_one_or_two_threads() {
    // The step itself: not one allocation in 50 batch steps.
    assert_eq!(steps_allocate(1, true, false), 0, "one thread (inline)");
    // Compact rows are expanded on the stack, not the heap.
    assert_eq!(
        steps_allocate(1, false, false),
        0,
        "one thread, compact rows"
    );
    // On two threads: the batch's own workers (src/workers.rs) take chunks from an
    // atomic counter and park on a condvar; neither allocates.
    #[cfg(feature = "parallel")]
    assert_eq!(
        steps_allocate(2, true, false),
        0,
        "two threads (the batch's workers)"
    );
    #[cfg(feature = "parallel")]
    assert_eq!(
        steps_allocate(2, false, false),
        0,
        "two threads, compact rows"
    );
    // Vehicle contact: its sort, sweep and per-row forces use buffers the batch grew
    // when the cars were added.
    assert_eq!(steps_allocate(1, true, true), 0, "vehicle contact");
    #[cfg(feature = "parallel")]
    assert_eq!(
        steps_allocate(2, false, true),
        0,
        "vehicle contact, two threads"
    );
    // A pile-up from the first step outgrows the room kept per car and allocates...
    assert!(pile_up_allocates(0) > 0, "the pile-up has few pairs");
    // ...unless the host reserved room for every pair 64 cars can make.
    assert_eq!(pile_up_allocates(64 * 63 / 2), 0, "reserved pile-up");
}
