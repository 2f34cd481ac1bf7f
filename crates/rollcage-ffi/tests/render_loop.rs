//! The C ABI in a game's render loop: `rc_world_advance` with uneven frames,
//! `rc_world_interpolation_alpha` and `rc_world_write_poses`, teleports, failed calls.

mod common;

use std::mem::size_of;

use common::*;
use rollcage_ffi::*;

fn hash(w: RcWorld) -> u64 {
    let mut h = 0;
    // SAFETY: valid out pointer.
    ok(unsafe { rc_world_state_hash(w, &mut h) }, "hash");
    h
}

fn alpha(w: RcWorld) -> f64 {
    let mut a = 0.0;
    // SAFETY: valid out pointer.
    ok(unsafe { rc_world_interpolation_alpha(w, &mut a) }, "alpha");
    a
}

fn state(w: RcWorld, i: u32) -> RcVehicleState {
    let mut st = RcVehicleState::default();
    // SAFETY: valid out pointer of the right size.
    let s = unsafe { rc_vehicle_get_state(w, i, &mut st, size_of::<RcVehicleState>()) };
    ok(s, "state");
    st
}

fn poses(w: RcWorld, a: f64, n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n * RC_POSE_DOUBLES];
    // SAFETY: `out` holds `out.len()` doubles.
    ok(
        unsafe { rc_world_write_poses(w, a, out.as_mut_ptr(), out.len()) },
        "poses",
    );
    out
}

fn drive(w: RcWorld, i: u32) {
    let c = RcControls {
        throttle: 1.0,
        ..RcControls::default()
    };
    // SAFETY: valid struct of the right size.
    ok(
        unsafe { rc_vehicle_set_controls(w, i, &c, size_of::<RcControls>()) },
        "controls",
    );
}

#[test]
fn a_misaligned_steps_pointer_is_refused_before_any_step_and_changes_nothing() {
    let _g = serial();
    let w = create("flat");
    ok(rc_world_set_vehicle_count(w, 2), "count");
    drive(w, 0);
    let mut n = 0;
    // SAFETY: valid out pointer.
    ok(unsafe { rc_world_advance(w, 0.0123, &mut n) }, "advance");
    let (h, a) = (hash(w), alpha(w));
    let mut buf = [0u64; 2];
    let misaligned = (buf.as_mut_ptr() as *mut u8).wrapping_add(1) as *mut u32;
    // SAFETY: the pointer is refused for its alignment before it is written.
    let s = unsafe { rc_world_advance(w, 0.02, misaligned) };
    expect(s, RcStatus::InvalidArgument, "misaligned steps");
    assert!(message().contains("steps"), "{}", message());
    assert_eq!((hash(w), alpha(w)), (h, a), "the world stepped anyway");
    assert_eq!(buf, [0, 0]);
    // A null `steps` is allowed.
    // SAFETY: null is allowed for `steps`.
    ok(
        unsafe { rc_world_advance(w, 0.02, std::ptr::null_mut()) },
        "null steps",
    );
    assert_ne!(hash(w), h);
    ok(rc_world_destroy(w), "destroy");
}

#[test]
fn write_poses_after_uneven_frames_is_the_lerp_from_the_state_before_the_last_step() {
    // Fixed step 1/60 s and frames of 7-40 ms: frames of 0, 1 and 2-3 steps. A second
    // world stepped one step at a time is the reference.
    let _g = serial();
    let (a, b) = (create("flat"), create("flat"));
    for w in [a, b] {
        ok(rc_world_set_vehicle_count(w, 1), "count");
        drive(w, 0);
    }
    let dt = 1.0 / 60.0;
    ok(rc_world_set_fixed_step(a, dt), "fixed step");
    let mut rng = Rng(7, false);
    let (mut acc, mut prev, mut zero) = (0.0, state(b, 0), 0);
    for _ in 0..600 {
        let ft = 0.007 + 0.033 * rng.unit();
        let mut n = 0;
        // SAFETY: valid out pointer.
        ok(unsafe { rc_world_advance(a, ft, &mut n) }, "advance");
        zero += (n == 0) as u32;
        acc += ft;
        while acc >= dt {
            acc -= dt;
            prev = state(b, 0);
            ok(rc_world_step(b, dt, 1), "step");
        }
        let cur = state(b, 0);
        let t = alpha(a);
        let p = poses(a, t, 1);
        for (k, (&got, (&p0, &p1))) in p
            .iter()
            .zip(prev.position.iter().zip(&cur.position))
            .enumerate()
        {
            let want = p0 + (p1 - p0) * t;
            assert!((got - want).abs() < 1e-9, "axis {k}: {got} vs {want}");
        }
    }
    assert!(zero > 20, "{zero} frames without a step");
    assert!(state(a, 0).speed > 30.0);
    for w in [a, b] {
        ok(rc_world_destroy(w), "destroy");
    }
}

#[test]
fn a_car_placed_mid_drive_is_drawn_where_it_was_put_with_its_wheels_on_the_ground() {
    let _g = serial();
    let w = create("flat");
    ok(rc_world_set_vehicle_count(w, 2), "count");
    drive(w, 1);
    for _ in 0..100 {
        // SAFETY: null is allowed for `steps`.
        ok(
            unsafe { rc_world_advance(w, 0.017, std::ptr::null_mut()) },
            "advance",
        );
    }
    assert!(state(w, 1).wheels[0].spin_rate > 10.0);
    ok(rc_vehicle_place(w, 1, 500.0, 500.0, 1.0, 0.0), "place");
    let st = state(w, 1);
    assert_eq!(
        (st.wheels[0].spin_rate, st.airborne_time, st.time),
        (0.0, 0.0, 0.0)
    );
    let mut params = RcParams::default();
    // SAFETY: valid out pointer of the right size.
    ok(
        unsafe { rc_world_get_params(w, &mut params, size_of::<RcParams>()) },
        "params",
    );
    let p = poses(w, 0.0, 2);
    let car = &p[RC_POSE_DOUBLES..];
    assert_eq!(&car[0..3], &st.position[..]);
    for wheel in 0..4 {
        let z = car[7 * (wheel + 1) + 2];
        assert!(
            (z - params.wheel_radius).abs() < 2e-3,
            "wheel {wheel} centre z {z}"
        );
    }
    ok(rc_world_destroy(w), "destroy");
}

#[test]
fn max_steps_per_frame_caps_what_a_hitch_costs_and_keeps_the_clock() {
    let _g = serial();
    let w = create("flat");
    ok(rc_world_set_vehicle_count(w, 1), "count");
    let mut m = 0;
    // SAFETY: valid out pointer.
    ok(unsafe { rc_world_max_steps_per_frame(w, &mut m) }, "read");
    assert_eq!(m, 64);
    let mut n = 0;
    // SAFETY: valid out pointer.
    ok(unsafe { rc_world_advance(w, 0.5, &mut n) }, "hitch");
    assert_eq!(n, 64);
    // SAFETY: valid out pointer.
    ok(unsafe { rc_world_advance(w, 0.01, &mut n) }, "frame");
    let before = alpha(w);
    ok(rc_world_set_max_steps_per_frame(w, 8), "set");
    assert_eq!(alpha(w), before, "the accumulated time is kept");
    // SAFETY: valid out pointer.
    ok(unsafe { rc_world_max_steps_per_frame(w, &mut m) }, "read");
    assert_eq!(m, 8);
    let t = state(w, 0).time;
    // SAFETY: valid out pointer.
    ok(unsafe { rc_world_advance(w, 0.5, &mut n) }, "hitch");
    assert_eq!(n, 8);
    assert!((state(w, 0).time - t - 8.0 / 240.0).abs() < 1e-9);
    for bad in [0, 65536, u32::MAX] {
        expect(
            rc_world_set_max_steps_per_frame(w, bad),
            RcStatus::InvalidArgument,
            "bad",
        );
        assert!(message().contains("steps"), "{}", message());
    }
    // SAFETY: valid out pointer.
    ok(unsafe { rc_world_max_steps_per_frame(w, &mut m) }, "read");
    assert_eq!(m, 8, "a refused call changes nothing");
    ok(rc_world_destroy(w), "destroy");
    expect(
        rc_world_set_max_steps_per_frame(w, 8),
        RcStatus::InvalidHandle,
        "destroyed",
    );
}

#[test]
fn a_car_placed_out_of_a_collision_reports_no_contact_points_until_it_steps() {
    let _g = serial();
    let w = create("flat");
    ok(rc_world_set_vehicle_count(w, 2), "count");
    ok(rc_world_set_vehicle_contact(w, 1), "contact");
    ok(rc_vehicle_place(w, 1, 3.0, 0.0, 0.0, 0.0), "place");
    ok(rc_world_step(w, 1.0 / 240.0, 10), "step");
    let points = |i| {
        let mut p = 0;
        // SAFETY: valid out pointer.
        ok(unsafe { rc_vehicle_contact_points(w, i, &mut p) }, "points");
        p
    };
    assert_eq!(points(1), 4, "the chassis boxes overlap");
    ok(rc_vehicle_place(w, 1, 500.0, 500.0, 0.0, 0.0), "place far");
    assert_eq!(points(1), 0, "it used to say 4 until the next step");
    ok(rc_world_step(w, 1.0 / 240.0, 1), "step");
    assert_eq!(points(1), 0);
    ok(rc_world_destroy(w), "destroy");
}

#[test]
fn write_poses_turns_a_wheel_spinning_over_half_a_turn_per_step_forward_not_back() {
    // At the longest step, 0.05 s, a sedan wheel (radius 0.33 m) turns more than half a
    // turn per step above pi r / dt = 21 m/s. Drawn halfway between two steps, a rear
    // wheel (no steer) must have turned half the step's travel, spin_rate * dt / 2,
    // from its angle before the step; the shorter arc would be half a turn off that.
    use std::f64::consts::{PI, TAU};
    let _g = serial();
    let w = create("flat");
    ok(rc_world_set_vehicle_count(w, 1), "count");
    drive(w, 0);
    let dt = 0.05;
    let mut steps = 0;
    while state(w, 0).wheels[2].spin_rate * dt < 1.2 * PI {
        ok(rc_world_step(w, dt, 1), "step");
        steps += 1;
        assert!(steps < 2000, "never reached 0.6 turns per step");
    }
    let before = state(w, 0).wheels[2];
    ok(rc_world_step(w, dt, 1), "step");
    let after = state(w, 0).wheels[2];
    let travel = after.spin_rate * dt;
    assert!(travel > PI, "{} turns per step", travel / TAU);
    let p = poses(w, 0.5, 1);
    let q = |k: usize| [p[k], p[k + 1], p[k + 2], p[k + 3]];
    let (body, wheel) = (q(3), q(7 * 3 + 3));
    // conj(body) * wheel, [x, y, z, w]: about the axle (body y) alone.
    let [bx, by, bz, bw] = [-body[0], -body[1], -body[2], body[3]];
    let [wx, wy, wz, ww] = wheel;
    let rel = [
        bw * wx + bx * ww + by * wz - bz * wy,
        bw * wy - bx * wz + by * ww + bz * wx,
        bw * wz + bx * wy - by * wx + bz * ww,
        bw * ww - bx * wx - by * wy - bz * wz,
    ];
    // 1e-9: rounding of the quaternion products; the axle stays put to that too.
    assert!(rel[0].abs() < 1e-9 && rel[2].abs() < 1e-9, "{rel:?}");
    let drawn = 2.0 * rel[1].atan2(rel[3]);
    let want = before.spin_angle + travel / 2.0;
    let off = (drawn - want).sin().atan2((drawn - want).cos()).abs();
    assert!(off < 1e-9, "drawn {drawn}, want {want} (mod 2 pi)");
    ok(rc_world_destroy(w), "destroy");
}

/// The world's contact report (`rc_world_vehicle_contact_pairs`).
fn pairs(w: RcWorld) -> Vec<RcVehicleContactPair> {
    let mut n = 0;
    let mut out = [RcVehicleContactPair::default(); 4];
    let size = size_of::<RcVehicleContactPair>();
    // SAFETY: valid out pointers; `out` holds 4 pairs of `size` bytes.
    ok(
        unsafe { rc_world_vehicle_contact_pairs(w, &mut n, out.as_mut_ptr(), size, 4) },
        "pairs",
    );
    out[..n as usize].to_vec()
}

#[test]
fn a_frame_of_several_steps_reports_a_crash_in_any_of_them_with_its_impulse_summed() {
    // Car 0 at full throttle into car 1 parked 8 m ahead, 1/60 s frames of four 1/240 s
    // steps (`rc_world_advance`), beside a world stepped one step at a time: each frame
    // reports the pair if it touched in any of the frame's steps, its impulse the sum
    // of the four steps' reports (the same bits) and its steps how many touched.
    let _g = serial();
    let (a, b) = (create("flat"), create("flat"));
    for w in [a, b] {
        ok(rc_world_set_vehicle_count(w, 2), "count");
        ok(rc_vehicle_place(w, 1, 8.0, 0.0, 0.0, 0.0), "place");
        ok(rc_world_set_vehicle_contact(w, 1), "contact");
        drive(w, 0);
    }
    ok(rc_world_set_fixed_step(a, 1.0 / 240.0), "fixed step");
    let (mut frames_touching, mut partial) = (0, 0);
    for _ in 0..180 {
        let mut n = 0;
        // SAFETY: valid out pointer.
        ok(
            unsafe { rc_world_advance(a, 1.0 / 60.0, &mut n) },
            "advance",
        );
        assert_eq!(n, 4);
        let (mut impulse, mut steps, mut last) = ([0.0; 3], 0, false);
        for _ in 0..n {
            ok(rc_world_step(b, 1.0 / 240.0, 1), "step");
            let step = pairs(b);
            last = !step.is_empty();
            for p in step {
                for (sum, x) in impulse.iter_mut().zip(p.impulse) {
                    *sum += x;
                }
                steps += p.steps;
            }
        }
        assert_eq!(hash(a), hash(b), "the same steps");
        let frame = pairs(a);
        assert_eq!(frame.len(), usize::from(steps > 0), "{frame:?}");
        if let Some(p) = frame.first() {
            assert_eq!((p.a, p.b, p.steps, p.impulse), (0, 1, steps, impulse));
            frames_touching += 1;
            partial += u32::from(!last);
        }
    }
    // Measured: 100 frames touching, one of them (a bounce apart) not in its last step,
    // which a report of the last step alone would have missed. The run is the same bits
    // every time; without such a frame the test would no longer check that case.
    assert!(
        frames_touching > 0 && partial > 0,
        "{frames_touching} frames touching, {partial} of them not in their last step"
    );
    for w in [a, b] {
        ok(rc_world_destroy(w), "destroy");
    }
}
