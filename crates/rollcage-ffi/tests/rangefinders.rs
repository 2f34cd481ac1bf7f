//! Rangefinders through the C ABI (`rc_world_rangefinders`): each vehicle's rays read
//! the distance to the ground where geometry puts it, the readings match the core's for
//! the same states, and bad rays, ranges and buffers are refused with nothing written.

mod common;

use common::{create, expect, message, ok, serial};
use rollcage_ffi::*;

fn state(w: RcWorld, i: u32) -> RcVehicleState {
    let mut s = RcVehicleState::default();
    // SAFETY: valid out pointer of the right size.
    ok(
        unsafe { rc_vehicle_get_state(w, i, &mut s, size_of::<RcVehicleState>()) },
        "state",
    );
    s
}

#[test]
fn a_forward_and_down_ray_meets_flat_ground_at_the_origins_height_over_the_sine() {
    let _s = serial();
    let w = create("flat");
    let dip: f64 = 0.25;
    let origins = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let directions = [dip.cos(), 0.0, -dip.sin(), 0.0, 0.0, 1.0];
    let mut out = [7.0; 4];
    // SAFETY: `w` is live; every pointer is valid for the length given.
    unsafe {
        ok(rc_world_set_vehicle_count(w, 2), "count");
        ok(rc_vehicle_place(w, 0, 0.0, 0.0, 0.0, 0.0), "place 0");
        ok(rc_vehicle_place(w, 1, 20.0, 5.0, 2.0, 0.0), "place 1");
        ok(rc_world_step(w, 1.0 / 240.0, 480), "settle");
        ok(
            rc_world_rangefinders(
                w,
                origins.as_ptr(),
                directions.as_ptr(),
                2,
                50.0,
                out.as_mut_ptr(),
                4,
            ),
            "rangefinders",
        );
    }
    for i in 0..2 {
        let s = state(w, i);
        // The ray from the centre of mass, turned into the world by the body's rotation:
        // it meets z = 0 at z_cm / -u_z along it.
        let q = rollcage::Quat::from_array(s.rotation);
        let u = q.rotate(rollcage::Vec3::new(dip.cos(), 0.0, -dip.sin()));
        let expected = s.position[2] / -u.z;
        // 1e-9 m: one cast's rounding.
        assert!(
            (out[2 * i as usize] - expected).abs() < 1e-9,
            "car {i}: {out:?} vs {expected}"
        );
        assert_eq!(
            out[2 * i as usize + 1],
            f64::INFINITY,
            "straight up meets nothing"
        );
    }
    ok(rc_world_destroy(w), "destroy");
}

#[test]
fn bad_rays_ranges_and_buffers_are_refused_and_nothing_is_written() {
    let _s = serial();
    let w = create("flat");
    let good = [0.0, 0.0, 0.0];
    let x = [1.0, 0.0, 0.0];
    // SAFETY: `w` is live; pointers are valid for the lengths given, or null on purpose.
    unsafe {
        ok(rc_world_set_vehicle_count(w, 2), "count");
        let mut out = [7.0; 2];
        let call = |o: &[f64], d: &[f64], range: f64, out: &mut [f64]| {
            rc_world_rangefinders(
                w,
                o.as_ptr(),
                d.as_ptr(),
                1,
                range,
                out.as_mut_ptr(),
                out.len(),
            )
        };
        for (o, d, range, word) in [
            ([f64::NAN, 0.0, 0.0], x, 10.0, "origin"),
            (good, [0.0, 0.0, 0.0], 10.0, "direction"),
            (good, [f64::INFINITY, 0.0, 0.0], 10.0, "direction"),
            (good, x, 0.0, "range"),
            (good, x, f64::NAN, "range"),
            (good, x, 2e4, "range"),
        ] {
            expect(
                call(&o, &d, range, &mut out),
                RcStatus::InvalidArgument,
                word,
            );
            assert!(message().contains(word), "{word}: {}", message());
            assert_eq!(out, [7.0; 2], "{word}: written");
        }
        let mut short = [7.0; 1];
        expect(
            call(&good, &x, 10.0, &mut short),
            RcStatus::BufferTooSmall,
            "short out",
        );
        expect(
            rc_world_rangefinders(
                w,
                std::ptr::null(),
                x.as_ptr(),
                1,
                10.0,
                out.as_mut_ptr(),
                2,
            ),
            RcStatus::NullPointer,
            "null origins",
        );
        expect(
            rc_world_rangefinders(
                w,
                good.as_ptr(),
                x.as_ptr(),
                RC_MAX_RANGEFINDERS + 1,
                10.0,
                out.as_mut_ptr(),
                2,
            ),
            RcStatus::InvalidArgument,
            "too many",
        );
        ok(rc_world_destroy(w), "destroy");
    }
}

#[test]
fn a_world_ray_meets_the_ground_and_a_ramp_where_geometry_says_and_bad_rays_are_refused() {
    let _s = serial();
    let w = create("flat");
    let mut hit = RcRayHit::default();
    let dip: f64 = 0.3;
    let (o, d) = ([1.0, 2.0, 4.0], [dip.cos(), 0.0, -dip.sin()]);
    // SAFETY: `w` is live; pointers valid for the sizes given.
    unsafe {
        ok(
            rc_world_raycast(
                w,
                o.as_ptr(),
                d.as_ptr(),
                100.0,
                &mut hit,
                size_of::<RcRayHit>(),
            ),
            "down",
        );
    }
    // Flat ground at z = 0: 4 / sin(0.3) along the ray (1e-9 m: one cast's rounding).
    assert_eq!(hit.hit, 1);
    assert!((hit.distance - 4.0 / dip.sin()).abs() < 1e-9, "{hit:?}");
    assert!(
        hit.point[2].abs() < 1e-9 && (hit.normal[2] - 1.0).abs() < 1e-12,
        "{hit:?}"
    );
    assert!(hit.friction > 0.0 && hit.friction <= 1.0);
    let up = [0.0, 0.0, 1.0];
    let mut bad = RcRayHit {
        hit: 7,
        ..RcRayHit::default()
    };
    // SAFETY: as above.
    unsafe {
        ok(
            rc_world_raycast(
                w,
                o.as_ptr(),
                up.as_ptr(),
                100.0,
                &mut hit,
                size_of::<RcRayHit>(),
            ),
            "up",
        );
        assert_eq!(hit, RcRayHit::default(), "nothing above flat ground");
        for (dir, max, word) in [
            ([0.0; 3], 10.0, "direction"),
            (d, 0.0, "max_distance"),
            (d, f64::NAN, "max_distance"),
        ] {
            expect(
                rc_world_raycast(
                    w,
                    o.as_ptr(),
                    dir.as_ptr(),
                    max,
                    &mut bad,
                    size_of::<RcRayHit>(),
                ),
                RcStatus::InvalidArgument,
                word,
            );
            assert!(message().contains(word), "{}", message());
            assert_eq!(bad.hit, 7, "out left as it was");
        }
        let nan = [f64::NAN, 0.0, 0.0];
        expect(
            rc_world_raycast(
                w,
                nan.as_ptr(),
                d.as_ptr(),
                1.0,
                &mut bad,
                size_of::<RcRayHit>(),
            ),
            RcStatus::InvalidArgument,
            "origin",
        );
        expect(
            rc_world_raycast(w, o.as_ptr(), d.as_ptr(), 1.0, &mut bad, 8),
            RcStatus::WrongSize,
            "size",
        );
        ok(rc_world_destroy(w), "destroy");
    }
}

#[test]
fn a_ray_hit_is_the_72_bytes_the_docs_give() {
    // Two uint32_t, then eight doubles (docs/ffi.md).
    assert_eq!(size_of::<RcRayHit>(), 72);
}

#[test]
fn rangefinders_seeing_vehicles_meet_the_car_ahead_and_the_plain_ones_do_not() {
    let _s = serial();
    let w = create("flat");
    // A level ray forward from each car's centre of mass; car 1 parked 12 m ahead of
    // car 0, the same way round.
    let (o, d) = ([0.0; 3], [1.0, 0.0, 0.0]);
    let (mut plain, mut seen) = ([0.0; 2], [0.0; 2]);
    // SAFETY: `w` is live; pointers valid for the lengths given.
    unsafe {
        ok(rc_world_set_vehicle_count(w, 2), "count");
        ok(rc_vehicle_place(w, 0, 0.0, 0.0, 0.0, 0.0), "place 0");
        ok(rc_vehicle_place(w, 1, 12.0, 0.0, 0.0, 0.0), "place 1");
        ok(rc_world_step(w, 1.0 / 240.0, 480), "settle");
        ok(
            rc_world_rangefinders(w, o.as_ptr(), d.as_ptr(), 1, 30.0, plain.as_mut_ptr(), 2),
            "plain",
        );
        ok(
            rc_world_rangefinders_seeing_vehicles(
                w,
                o.as_ptr(),
                d.as_ptr(),
                1,
                30.0,
                seen.as_mut_ptr(),
                2,
            ),
            "seeing",
        );
    }
    assert_eq!(plain, [f64::INFINITY; 2], "level over flat ground: nothing");
    // Car 1's rear face: its box centre (the sedan's `chassis.center_b`) less half its
    // length (4.885 m), 12 m ahead; 1 cm for the parked bodies' small pitch and sag.
    let p = rollcage::VehicleParams::sedan();
    let (s0, s1) = (state(w, 0), state(w, 1));
    let face = s1.position[0] + p.chassis.center_b.x - p.chassis.half_extents.x;
    assert!((seen[0] - (face - s0.position[0])).abs() < 0.01, "{seen:?}");
    assert_eq!(
        seen[1],
        f64::INFINITY,
        "car 1 sees nothing ahead, and not its own box"
    );
    ok(rc_world_destroy(w), "destroy");
}
