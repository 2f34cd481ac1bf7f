//! The world on more than one thread: the same bits as on one, and bad counts refused.

mod common;

use common::{create, expect, ok, serial};
use rollcage_ffi::*;

/// Hash of a world of `cars` cars on the demo scene after 2 s at 1/240 s, half of them
/// on autopilot around a loop (resets and varying controls), on `threads` threads.
fn drive(threads: u32, cars: u32) -> (u64, u32) {
    let w = create("demo");
    ok(rc_world_set_threads(w, threads), "set_threads");
    ok(rc_world_set_vehicle_count(w, cars), "count");
    for i in 0..cars {
        let (x, y) = (-40.0 + 6.0 * (i % 12) as f64, -20.0 + 8.0 * (i / 12) as f64);
        ok(rc_vehicle_place(w, i, x, y, 0.3 * i as f64, 0.0), "place");
        let c = RcControls {
            throttle: 0.5,
            brake: 0.0,
            steer: if i % 3 == 0 { 0.4 } else { -0.2 },
            handbrake: 0.0,
            reverse: 0.0,
        };
        // SAFETY: valid pointer to a local.
        ok(
            unsafe { rc_vehicle_set_controls(w, i, &c, std::mem::size_of::<RcControls>()) },
            "controls",
        );
    }
    let path = [-30.0, -30.0, 30.0, -30.0, 30.0, 30.0, -30.0, 30.0];
    // SAFETY: 4 points of (x, y).
    ok(
        unsafe { rc_world_set_autopilot(w, 0, cars / 2, path.as_ptr(), 4, 8.0) },
        "autopilot",
    );
    for _ in 0..60 {
        // 1/30 s frames: 8 steps each, in one call.
        ok(rc_world_step(w, 1.0 / 240.0, 8), "step");
    }
    let (mut h, mut t) = (0u64, 0u32);
    // SAFETY: valid out pointers.
    unsafe {
        ok(rc_world_state_hash(w, &mut h), "hash");
        ok(rc_world_threads(w, &mut t), "threads");
    }
    ok(rc_world_destroy(w), "destroy");
    (h, t)
}

#[test]
fn a_world_on_two_or_three_threads_ends_bit_for_bit_as_on_one() {
    let _g = serial();
    let (one, t1) = drive(1, 40);
    assert_eq!(t1, 1);
    for threads in [2, 3] {
        let (h, t) = drive(threads, 40);
        assert_eq!(t, threads, "threads read back");
        assert_eq!(h, one, "{threads} threads");
    }
    // A different fleet gives a different hash: the comparison can fail.
    assert_ne!(drive(2, 39).0, one);
}

#[test]
fn a_thread_count_past_the_limit_is_refused_and_changes_nothing() {
    let _g = serial();
    let w = create("flat");
    ok(rc_world_set_threads(w, 2), "two threads");
    expect(
        rc_world_set_threads(w, 1_000_000),
        RcStatus::InvalidArgument,
        "a million threads",
    );
    let mut t = 0;
    // SAFETY: valid out pointer.
    ok(unsafe { rc_world_threads(w, &mut t) }, "threads");
    assert_eq!(t, 2, "the refused call kept the two threads");
    expect(
        rc_world_set_threads(RcWorld::MAX, 2),
        RcStatus::InvalidHandle,
        "bad handle",
    );
    ok(rc_world_destroy(w), "destroy");
}
