//! A handle's generation never wraps: the slot of a destroyed world is reused until its
//! 16-bit generation is spent, then retired, so no later world can bring an old handle
//! back to life. A test binary of its own, so that it alone uses the world table and
//! drives one slot through every generation (65 535 real create / destroy cycles).

use rollcage_ffi::*;

mod common;
use common::*;

#[test]
fn a_destroyed_handle_stays_invalid_after_its_slot_has_used_every_generation() {
    let _serial = serial();
    let first = create("flat");
    ok(rc_world_destroy(first), "destroy the first world");
    let slot = first & 0xffff;
    let stale = |what: &str| {
        let mut n = 0;
        // SAFETY: valid out pointer.
        let s = unsafe { rc_world_vehicle_count(first, &mut n) };
        expect(s, RcStatus::InvalidHandle, what);
    };
    let mut on_the_slot = 0u32;
    for k in 0..70_000u32 {
        let w = create("flat");
        assert_ne!(
            w, first,
            "world {k} got the handle of a destroyed world back"
        );
        if w & 0xffff == slot {
            on_the_slot += 1;
        }
        ok(rc_world_destroy(w), "destroy");
        if k % 4096 == 0 {
            stale("the first handle, while its slot is reused");
        }
    }
    // Generations 2 ..= 65535 after the first world's 1; then the slot is retired.
    assert_eq!(on_the_slot, 65_534);
    stale("the first handle, after its slot was retired");
    expect(
        rc_world_destroy(first),
        RcStatus::InvalidHandle,
        "destroying the first world again",
    );
}
