//! More than one vehicle model in a world: each car steps, is drawn and is saved under
//! its own model, and bad model indices are refused without changing anything.

mod common;

use common::{create, expect, ok, serial};
use rollcage_ffi::*;

const DT: f64 = 1.0 / 240.0;

fn params(w: RcWorld) -> RcParams {
    let mut p = RcParams::default();
    // SAFETY: valid out pointer of the right size.
    ok(
        unsafe { rc_world_get_params(w, &mut p, size_of::<RcParams>()) },
        "get params",
    );
    p
}

fn add_model(w: RcWorld, p: &RcParams) -> u32 {
    let mut m = u32::MAX;
    // SAFETY: valid pointers of the right sizes.
    ok(
        unsafe { rc_world_add_model(w, p, size_of::<RcParams>(), &mut m) },
        "add model",
    );
    m
}

fn state(w: RcWorld, i: u32) -> RcVehicleState {
    let mut s = RcVehicleState::default();
    // SAFETY: valid out pointer of the right size.
    ok(
        unsafe { rc_vehicle_get_state(w, i, &mut s, size_of::<RcVehicleState>()) },
        "state",
    );
    s
}

fn model_of(w: RcWorld, i: u32) -> u32 {
    let mut m = u32::MAX;
    // SAFETY: valid out pointer.
    ok(unsafe { rc_vehicle_model(w, i, &mut m) }, "vehicle model");
    m
}

fn save(w: RcWorld, i: u32) -> Vec<u8> {
    let mut bytes = vec![0u8; RC_VEHICLE_SNAPSHOT_BYTES];
    let mut len = 0usize;
    // SAFETY: the buffer holds `bytes.len()` bytes.
    ok(
        unsafe { rc_vehicle_save(w, i, bytes.as_mut_ptr(), bytes.len(), &mut len) },
        "save",
    );
    bytes.truncate(len);
    bytes
}

#[test]
fn a_car_on_a_heavier_model_rests_on_wheels_that_carry_its_weight() {
    let _g = serial();
    let w = create("flat");
    ok(rc_world_set_vehicle_count(w, 2), "count");
    let light = params(w);
    let heavy = RcParams {
        mass: 1.5 * light.mass,
        ..light
    };
    let m = add_model(w, &heavy);
    assert_eq!(m, 1);
    let mut count = 0;
    // SAFETY: valid out pointer.
    ok(
        unsafe { rc_world_model_count(w, &mut count) },
        "model count",
    );
    assert_eq!(count, 2);
    ok(rc_vehicle_place(w, 0, 0.0, 0.0, 0.0, 0.0), "place 0");
    ok(rc_vehicle_place(w, 1, 0.0, 10.0, 0.0, 0.0), "place 1");
    ok(rc_vehicle_set_model(w, 1, m), "set model");
    assert_eq!((model_of(w, 0), model_of(w, 1)), (0, 1));
    ok(rc_world_step(w, DT, 3 * 240), "settle");
    // At rest on flat ground the four normal loads carry the weight, m g.
    let g = 9.80665;
    for (i, mass) in [(0, light.mass), (1, heavy.mass)] {
        let total: f64 = state(w, i).wheels.iter().map(|wh| wh.load).sum();
        // Settled for 3 s with damping: what is left of the bounce is well under 1 %.
        assert!(
            (total / (mass * g) - 1.0).abs() < 0.01,
            "car {i}: loads {total} N for {mass} kg"
        );
    }
    ok(rc_world_destroy(w), "destroy");
}

#[test]
fn a_saved_car_comes_back_on_the_model_with_its_parameters() {
    let _g = serial();
    let (a, b) = (create("flat"), create("flat"));
    for w in [a, b] {
        ok(rc_world_set_vehicle_count(w, 1), "count");
    }
    let long = RcParams {
        wheel_radius: 1.25 * params(a).wheel_radius,
        ..params(a)
    };
    ok(rc_vehicle_set_model(a, 0, add_model(a, &long)), "set model");
    ok(rc_world_step(a, DT, 60), "step");
    let bytes = save(a, 0);
    // World b lacks the model: refused, nothing changed.
    let before = state(b, 0);
    // SAFETY: the buffer holds `bytes.len()` bytes.
    expect(
        unsafe { rc_vehicle_restore(b, 0, bytes.as_ptr(), bytes.len()) },
        RcStatus::InvalidParams,
        "restore without the model",
    );
    assert_eq!(state(b, 0).position, before.position);
    assert_eq!(model_of(b, 0), 0);
    // With it (at another index), the car is put on it and continues bit for bit.
    let filler = RcParams {
        mass: 2000.0,
        ..params(b)
    };
    add_model(b, &filler);
    let m = add_model(b, &long);
    assert_eq!(m, 2);
    // SAFETY: as above.
    ok(
        unsafe { rc_vehicle_restore(b, 0, bytes.as_ptr(), bytes.len()) },
        "restore",
    );
    assert_eq!(model_of(b, 0), 2);
    ok(rc_world_step(a, DT, 60), "step a");
    ok(rc_world_step(b, DT, 60), "step b");
    let (sa, sb) = (state(a, 0), state(b, 0));
    assert_eq!(sa.position, sb.position);
    assert_eq!(sa.rotation, sb.rotation);
    // Drawn with its own wheels: the wheel centres sit 1.25x the radius above the ground
    // (flat at z = 0), to rounding of the spring's give.
    let mut poses = [0.0; RC_POSE_DOUBLES];
    // SAFETY: the buffer holds one vehicle's poses.
    ok(
        unsafe { rc_world_write_poses(b, 1.0, poses.as_mut_ptr(), poses.len()) },
        "poses",
    );
    let wheel_z = poses[7 + 2];
    // A loaded tyre sits on the ground at its centre height, the radius (no tyre
    // deflection in the model); 1 mm for the contact's rounding.
    assert!(
        (wheel_z - long.wheel_radius).abs() < 1e-3,
        "wheel centre {wheel_z} m, radius {} m",
        long.wheel_radius
    );
    for w in [a, b] {
        ok(rc_world_destroy(w), "destroy");
    }
}

#[test]
fn bad_model_indices_and_parameters_are_refused_and_change_nothing() {
    let _g = serial();
    let w = create("flat");
    ok(rc_world_set_vehicle_count(w, 1), "count");
    expect(
        rc_vehicle_set_model(w, 0, 1),
        RcStatus::IndexOutOfRange,
        "no model 1",
    );
    expect(
        rc_vehicle_set_model(w, 1, 0),
        RcStatus::IndexOutOfRange,
        "no vehicle 1",
    );
    assert_eq!(model_of(w, 0), 0);
    let bad = RcParams {
        mass: -1.0,
        ..params(w)
    };
    let mut m = 7u32;
    // SAFETY: valid pointers; then null ones, which must be refused.
    unsafe {
        expect(
            rc_world_add_model(w, &bad, size_of::<RcParams>(), &mut m),
            RcStatus::InvalidParams,
            "negative mass",
        );
        assert_eq!(m, 7, "nothing written");
        let reserved = RcParams {
            reserved: 1,
            ..params(w)
        };
        expect(
            rc_world_add_model(w, &reserved, size_of::<RcParams>(), &mut m),
            RcStatus::InvalidParams,
            "reserved not 0",
        );
        assert_eq!(m, 7, "nothing written");
        let good = params(w);
        expect(
            rc_world_add_model(w, &good, size_of::<RcParams>(), std::ptr::null_mut()),
            RcStatus::NullPointer,
            "null out",
        );
        expect(
            rc_world_add_model(w, std::ptr::null(), size_of::<RcParams>(), &mut m),
            RcStatus::NullPointer,
            "null params",
        );
        expect(
            rc_world_add_model(w, &good, size_of::<RcParams>() - 8, &mut m),
            RcStatus::WrongSize,
            "short params",
        );
        expect(
            rc_vehicle_model(w, 0, std::ptr::null_mut()),
            RcStatus::NullPointer,
            "null model out",
        );
        let mut count = 0;
        ok(rc_world_model_count(w, &mut count), "count");
        assert_eq!(count, 1, "no refused call added a model");
        // The 256th model is the last one taken.
        for _ in 1..256 {
            ok(
                rc_world_add_model(w, &good, size_of::<RcParams>(), &mut m),
                "add",
            );
        }
        expect(
            rc_world_add_model(w, &good, size_of::<RcParams>(), &mut m),
            RcStatus::InvalidArgument,
            "257th model",
        );
        ok(rc_world_model_count(w, &mut count), "count");
        assert_eq!(count, 256);
    }
    ok(rc_world_destroy(w), "destroy");
}

#[test]
fn cars_of_a_world_with_vehicle_contact_on_collide_and_report_their_contact_points() {
    let _serial = serial();
    let w = create("flat");
    // SAFETY: `w` is a live world; out pointers are valid.
    unsafe {
        ok(rc_world_set_vehicle_count(w, 2), "count");
        let mut on = 7;
        ok(rc_world_vehicle_contact(w, &mut on), "contact");
        assert_eq!(on, 0, "off by default");
        // Car 1 stands 8 m ahead of car 0 (3 m between the boxes), which drives into it at full throttle.
        ok(rc_vehicle_place(w, 1, 8.0, 0.0, 0.0, 0.0), "place");
        let c = RcControls {
            throttle: 1.0,
            ..RcControls::default()
        };
        ok(
            rc_vehicle_set_controls(w, 0, &c, size_of::<RcControls>()),
            "controls",
        );
        ok(rc_world_set_vehicle_contact(w, 1), "contact on");
        ok(rc_world_vehicle_contact(w, &mut on), "contact");
        assert_eq!(on, 1);
        let mut touched = [false; 2];
        let mut fastest: f64 = 0.0;
        for _ in 0..(3.0 / DT) as usize {
            ok(rc_world_step(w, DT, 1), "step");
            let mut points = [0; 2];
            for i in 0..2 {
                ok(
                    rc_vehicle_contact_points(w, i, &mut points[i as usize]),
                    "points",
                );
                touched[i as usize] |= points[i as usize] > 0;
            }
            // The report names the two cars and their points.
            let mut n = u32::MAX;
            let mut pairs = [RcVehicleContactPair::default(); 2];
            let size = size_of::<RcVehicleContactPair>();
            ok(
                rc_world_vehicle_contact_pairs(w, &mut n, pairs.as_mut_ptr(), size, 2),
                "pairs",
            );
            assert_eq!(n, u32::from(points[0] > 0), "pairs with points {points:?}");
            if let Some(p) = pairs[..n as usize].first() {
                assert_eq!((p.a, p.b, p.steps, p.points), (0, 1, 1, points[0]));
                fastest = fastest.max(p.approach_speed);
            }
        }
        assert_eq!(touched, [true, true]);
        // Car 0 hit car 1 after 3 m at full throttle: a few m/s (0.45 g over 3 m is
        // about 5 m/s; at least 2 m/s after rolling resistance and the drive's ramp).
        assert!(fastest > 2.0, "met at {fastest} m/s");
        // Car 1 was pushed, and car 0 is still behind it by about the boxes' length
        // (4.885 m for the sedan; 0.15 m for the contact springs' give).
        let (s0, s1) = (state(w, 0), state(w, 1));
        assert!(s1.position[0] > 8.5, "car 1 at {:?}", s1.position);
        assert!(
            s1.position[0] - s0.position[0] > 4.885 - 0.15,
            "car 0 at {:?}, car 1 at {:?}",
            s0.position,
            s1.position
        );
        let mut points = 0;
        expect(
            rc_vehicle_contact_points(w, 2, &mut points),
            RcStatus::IndexOutOfRange,
            "past the count",
        );
        ok(rc_world_destroy(w), "destroy");
    }
}

#[test]
fn one_model_of_a_mixed_fleet_is_retuned_and_only_its_cars_feel_it() {
    let _g = serial();
    let w = create("flat");
    let sedan = params(w);
    let m = add_model(w, &sedan);
    ok(rc_world_set_vehicle_count(w, 2), "count");
    ok(rc_vehicle_set_model(w, 1, m), "set model");
    ok(rc_vehicle_place(w, 1, 0.0, 10.0, 0.0, 0.0), "place");
    // Model 1 becomes a 2000 kg car (inertia scaled with it); model 0 stays the sedan.
    let mut heavy = sedan;
    let k = 2000.0 / heavy.mass;
    heavy.mass = 2000.0;
    for v in &mut heavy.inertia {
        *v *= k;
    }
    // SAFETY: valid pointers of the right sizes.
    unsafe {
        ok(
            rc_world_set_model_params(w, m, &heavy, size_of::<RcParams>()),
            "set model params",
        );
        let mut back = RcParams::default();
        ok(
            rc_world_get_model_params(w, m, &mut back, size_of::<RcParams>()),
            "get model params",
        );
        assert_eq!(back.mass, 2000.0);
        expect(
            rc_world_get_model_params(w, 7, &mut back, size_of::<RcParams>()),
            RcStatus::IndexOutOfRange,
            "model 7",
        );
        let mut bad = heavy;
        bad.mass = -1.0;
        expect(
            rc_world_set_model_params(w, m, &bad, size_of::<RcParams>()),
            RcStatus::InvalidParams,
            "negative mass",
        );
    }
    ok(rc_world_step(w, DT, 240 * 4), "settle");
    // At rest the four loads carry each car's own weight m g (0.5 % for the settle).
    let g = 9.80665;
    for (i, mass) in [(0, sedan.mass), (1, 2000.0)] {
        let load: f64 = state(w, i).wheels.iter().map(|x| x.load).sum();
        assert!(
            (load - mass * g).abs() < 5e-3 * mass * g,
            "car {i}: {load} N for {mass} kg"
        );
    }
    ok(rc_world_destroy(w), "destroy");
}

#[test]
fn set_paper_readings_sets_the_three_readings_and_the_cornering_speed_floor_and_nothing_else() {
    let mut p = RcParams::default();
    // SAFETY: valid string and struct pointers of the right size.
    unsafe {
        ok(
            rc_params_preset("suv".as_ptr().cast(), 3, &mut p, size_of::<RcParams>()),
            "preset",
        );
        p.cornering_speed_floor = 7.5;
        p.mass = 2345.0;
        let before = p;
        ok(
            rc_params_set_paper_readings(&mut p, size_of::<RcParams>(), 1),
            "paper",
        );
        assert_eq!(p.ground_plane, RC_GROUND_THREE_CONTACT);
        assert_eq!(p.damping_velocity, RC_DAMPING_BODY_LINEAR);
        assert_eq!(p.friction_limit, 0);
        assert_eq!(p.cornering_speed_floor, 0.0);
        let only_readings = |q: &RcParams| RcParams {
            ground_plane: before.ground_plane,
            damping_velocity: before.damping_velocity,
            friction_limit: before.friction_limit,
            cornering_speed_floor: before.cornering_speed_floor,
            ..*q
        };
        assert_eq!(
            only_readings(&p),
            before,
            "a field other than the readings changed"
        );
        p.cornering_speed_floor = 7.5;
        ok(
            rc_params_set_paper_readings(&mut p, size_of::<RcParams>(), 0),
            "project",
        );
        assert_eq!(p.ground_plane, RC_GROUND_PER_WHEEL);
        assert_eq!(p.damping_velocity, RC_DAMPING_CONTACT_POINT);
        assert_eq!(p.friction_limit, 1);
        assert_eq!(p.cornering_speed_floor, 5.0);
        assert_eq!(
            only_readings(&p),
            before,
            "a field other than the readings changed"
        );
    }
}

#[test]
fn the_wheel_disc_reading_is_taken_and_an_unknown_ground_reading_refused() {
    let mut p = RcParams::default();
    // SAFETY: valid string and struct pointers of the right size.
    unsafe {
        ok(
            rc_params_preset("sedan".as_ptr().cast(), 5, &mut p, size_of::<RcParams>()),
            "preset",
        );
        p.ground_plane = RC_GROUND_WHEEL_DISC;
        ok(rc_params_validate(&p, size_of::<RcParams>()), "wheel disc");
        p.ground_plane = RC_GROUND_WHEEL_DISC + 1;
        expect(
            rc_params_validate(&p, size_of::<RcParams>()),
            RcStatus::InvalidParams,
            "unknown ground reading",
        );
    }
}
