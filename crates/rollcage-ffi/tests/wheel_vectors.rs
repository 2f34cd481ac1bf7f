//! Compact rows through the C ABI (`rc_world_set_wheel_vectors`): a world that drops
//! the wheels' world vectors steps the same bits as one that keeps them, reads NaN in
//! exactly those vectors (also through a saved vehicle), and gets them back from the
//! next step once they are kept again.

mod common;

use common::{create, ok, serial};
use rollcage_ffi::*;

const DT: f64 = 1.0 / 240.0;
const CARS: u32 = 4;

fn state(w: RcWorld, i: u32) -> RcVehicleState {
    let mut s = RcVehicleState::default();
    // SAFETY: valid out pointer of the right size.
    ok(
        unsafe { rc_vehicle_get_state(w, i, &mut s, size_of::<RcVehicleState>()) },
        "state",
    );
    s
}

fn keeps(w: RcWorld) -> i32 {
    let mut on = 7;
    // SAFETY: valid out pointer.
    ok(
        unsafe { rc_world_wheel_vectors(w, &mut on) },
        "wheel vectors",
    );
    on
}

/// Four cars driving in circles of different radii on the hills.
fn fleet() -> RcWorld {
    let w = create("hills");
    // SAFETY: `w` is a live world; pointers are valid for the sizes given.
    unsafe {
        ok(rc_world_set_vehicle_count(w, CARS), "count");
        for i in 0..CARS {
            let c = RcControls {
                throttle: 0.6,
                steer: 0.2 * i as f64 - 0.3,
                ..RcControls::default()
            };
            ok(
                rc_vehicle_set_controls(w, i, &c, size_of::<RcControls>()),
                "controls",
            );
        }
    }
    w
}

fn step(w: RcWorld, n: u32) {
    ok(rc_world_step(w, DT, n), "step");
}

fn poses(w: RcWorld) -> Vec<u64> {
    let mut out = vec![0.0; CARS as usize * RC_POSE_DOUBLES];
    // SAFETY: the buffer holds `out.len()` doubles.
    ok(
        unsafe { rc_world_write_poses(w, 1.0, out.as_mut_ptr(), out.len()) },
        "poses",
    );
    out.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn a_world_without_wheel_vectors_steps_the_same_bits_and_reads_nan_only_in_them() {
    let _serial = serial();
    let (whole, compact) = (fleet(), fleet());
    assert_eq!(keeps(compact), 1, "kept by default");
    ok(rc_world_set_wheel_vectors(compact, 0), "compact");
    assert_eq!(keeps(compact), 0);
    step(whole, 240);
    step(compact, 240);
    assert_eq!(poses(whole), poses(compact), "drawn poses");
    for i in 0..CARS {
        let (a, b) = (state(whole, i), state(compact, i));
        assert_eq!(a.position.map(f64::to_bits), b.position.map(f64::to_bits));
        assert_eq!(a.velocity.map(f64::to_bits), b.velocity.map(f64::to_bits));
        assert_eq!(a.time.to_bits(), b.time.to_bits());
        for (wa, wb) in a.wheels.iter().zip(&b.wheels) {
            assert_eq!(wa.load.to_bits(), wb.load.to_bits(), "wheel load");
            assert_eq!(wa.spin_angle.to_bits(), wb.spin_angle.to_bits());
            assert!(wa.tyre_force.iter().all(|x| x.is_finite()));
            assert!(wb.contact_point.iter().all(|x| x.is_nan()));
            assert!(wb.contact_normal.iter().all(|x| x.is_nan()));
            assert!(wb.tyre_force.iter().all(|x| x.is_nan()));
        }
    }
    // A compact row's snapshot restores (into the whole world, whose car 0 is already
    // in that state but for the wheel vectors).
    let mut bytes = vec![0u8; RC_VEHICLE_SNAPSHOT_BYTES];
    let mut len = 0usize;
    // SAFETY: the buffer holds `bytes.len()` bytes.
    unsafe {
        ok(
            rc_vehicle_save(compact, 0, bytes.as_mut_ptr(), bytes.len(), &mut len),
            "save",
        );
        ok(rc_vehicle_restore(whole, 0, bytes.as_ptr(), len), "restore");
    }
    assert!(state(whole, 0).wheels[0].tyre_force[0].is_nan());
    // Kept again: one step later the two worlds read the same wheel vectors for every
    // wheel on the ground (all of them, on these gentle hills).
    ok(rc_world_set_wheel_vectors(compact, 1), "keep again");
    step(whole, 1);
    step(compact, 1);
    for i in 0..CARS {
        let (a, b) = (state(whole, i), state(compact, i));
        for (wa, wb) in a.wheels.iter().zip(&b.wheels) {
            assert!(wa.in_contact != 0.0, "a wheel off the ground");
            assert_eq!(
                wa.tyre_force.map(f64::to_bits),
                wb.tyre_force.map(f64::to_bits)
            );
            assert_eq!(
                wa.contact_point.map(f64::to_bits),
                wb.contact_point.map(f64::to_bits)
            );
        }
    }
    for w in [whole, compact] {
        ok(rc_world_destroy(w), "destroy");
    }
}

#[test]
fn a_bad_world_handle_is_refused_by_the_wheel_vector_calls() {
    let _serial = serial();
    let w = fleet();
    ok(rc_world_destroy(w), "destroy");
    assert_eq!(
        rc_world_set_wheel_vectors(w, 0),
        RcStatus::InvalidHandle,
        "set on a destroyed world"
    );
    let mut on = 0;
    // SAFETY: valid out pointer.
    let got = unsafe { rc_world_wheel_vectors(w, &mut on) };
    assert_eq!(got, RcStatus::InvalidHandle, "read on a destroyed world");
    let live = fleet();
    // SAFETY: a null out pointer is what is tested.
    let got = unsafe { rc_world_wheel_vectors(live, std::ptr::null_mut()) };
    assert_eq!(got, RcStatus::NullPointer, "null out");
    ok(rc_world_destroy(live), "destroy");
}
