//! A game's render loop over `Vehicle`: a fixed-step accumulator fed uneven frame
//! times, drawing between the last two steps, teleports and pauses.

use rollcage::{
    interpolated_pose, scenes, Controls, FixedStepClock, Terrain, Vec3, Vehicle, VehicleParams,
};

/// Frame times of 7-40 ms from a fixed sequence.
fn frame_times(n: usize) -> impl Iterator<Item = f64> {
    let mut x: u64 = 7;
    (0..n).map(move |_| {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        0.007 + 0.033 * ((x >> 11) as f64 / (1u64 << 53) as f64)
    })
}

fn driving(terrain: &Terrain, steer: f64) -> Vehicle {
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(terrain, 0.0, 0.0, 0.0, 0.0);
    car.set_controls(Controls {
        throttle: 1.0,
        steer,
        ..Controls::default()
    })
    .unwrap();
    car
}

#[test]
fn interpolated_pose_after_advance_draws_between_the_last_two_steps_for_uneven_frames() {
    // At 1/60 s some frames take no step and some take two or three: the state before
    // `advance` is then the wrong one to draw from (frozen for a frame, then a jump; at
    // 1/240 s, 1-10 steps a frame, it was up to 1.65 m off at 48 m/s), and the
    // vehicle's own previous state the right one. A second car stepped one step at a
    // time by a clock of its own is the reference.
    let terrain = Terrain::flat();
    let dt = 1.0 / 60.0;
    let (mut car, mut reference) = (driving(&terrain, 0.0), driving(&terrain, 0.0));
    car.set_fixed_step(dt).unwrap();
    let mut clock = FixedStepClock::new(dt, 64).unwrap();
    let (mut previous, mut counts) = (reference.state, [0u32; 4]);
    let mut last_x = f64::NEG_INFINITY;
    for ft in frame_times(1500) {
        let n = car.advance(&terrain, ft);
        counts[(n as usize).min(3)] += 1;
        for _ in 0..clock.advance(ft) {
            previous = reference.state;
            reference.step(&terrain, dt).unwrap();
        }
        assert_eq!(car.state, reference.state);
        let alpha = car.interpolation_alpha();
        let pose = car.interpolated_pose(alpha);
        let want = interpolated_pose(reference.model(), &previous, &reference.state, alpha);
        assert_eq!(pose, want);
        let expected_position =
            previous.position_w + (reference.state.position_w - previous.position_w) * alpha;
        assert!((pose.position_w - expected_position).length() < 1e-12);
        // Driving forward, the drawn car never moves back.
        assert!(
            pose.position_w.x >= last_x,
            "{} < {last_x}",
            pose.position_w.x
        );
        last_x = pose.position_w.x;
    }
    assert!(
        counts[0] > 50 && counts[1] > 50 && counts[2] + counts[3] > 50,
        "{counts:?}"
    );
    assert!(car.state.speed() > 30.0);
}

#[test]
fn previous_state_is_the_state_before_the_last_step_not_before_the_frame() {
    let terrain = Terrain::flat();
    let mut car = driving(&terrain, 0.05);
    car.step_n(&terrain, 1.0 / 240.0, 100).unwrap();
    let mut one_step_short = car.clone();
    car.step_n(&terrain, 1.0 / 240.0, 3).unwrap();
    one_step_short.step_n(&terrain, 1.0 / 240.0, 2).unwrap();
    assert_eq!(car.previous_state(), one_step_short.state);
    assert_eq!(car.interpolated_pose(1.0).position_w, car.state.position_w);
    assert_eq!(
        car.interpolated_pose(0.0).position_w,
        one_step_short.state.position_w
    );
}

#[test]
fn a_teleported_car_is_drawn_where_it_was_put_not_streaked_from_where_it_was() {
    let terrain = scenes::demo();
    let mut car = driving(&terrain, 0.05);
    for _ in 0..200 {
        car.advance(&terrain, 0.0123);
    }
    assert!(car.state.speed() > 3.0);
    // place_on_ground, then a state written by hand: both are drawn where they are at
    // any alpha, also when the next frames take no step.
    car.place_on_ground(&terrain, 30.0, -12.0, 1.0, 0.0);
    let placed = car.state;
    for alpha in [0.0, 0.5, 1.0] {
        assert_eq!(car.interpolated_pose(alpha).position_w, placed.position_w);
        assert_eq!(car.interpolated_pose(alpha).rotation_wb, placed.rotation_wb);
    }
    assert_eq!(car.advance(&terrain, 0.0), 0);
    assert_eq!(car.interpolated_pose(0.0).position_w, placed.position_w);
    car.step(&terrain, 1.0 / 240.0).unwrap();
    assert_eq!(car.previous_state(), placed);
    let mut moved = car.state;
    moved.position_w = Vec3::new(-40.0, 5.0, moved.position_w.z);
    car.state = moved;
    assert_eq!(car.previous_state(), moved);
    assert_eq!(car.interpolated_pose(0.0).position_w, moved.position_w);
}

#[test]
fn a_teleport_mid_drive_leaves_no_wheel_spin_airborne_time_or_clock_behind_in_the_state() {
    // A car placed after driving steps the same bits as a new car placed there with the
    // same controls: nothing of the drive survives in the state.
    let terrain = scenes::demo();
    let mut car = driving(&terrain, 0.05);
    for _ in 0..300 {
        car.advance(&terrain, 0.0123);
    }
    assert!(car.state.wheels[0].spin_rate.abs() > 10.0);
    car.place_on_ground(&terrain, 20.0, -10.0, 1.0, 0.0);
    let mut fresh = driving(&terrain, 0.05);
    fresh.place_on_ground(&terrain, 20.0, -10.0, 1.0, 0.0);
    assert_eq!(car.state, fresh.state);
    car.step_n(&terrain, 1.0 / 240.0, 500).unwrap();
    fresh.step_n(&terrain, 1.0 / 240.0, 500).unwrap();
    assert_eq!(car.state.bit_hash(), fresh.state.bit_hash());
}

#[test]
fn a_placed_car_draws_its_wheels_on_the_ground_before_its_first_step() {
    // They used to be drawn at the rest length, 13 cm into flat ground for the sedan,
    // and jumped up with the first step.
    let terrain = Terrain::flat();
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.4, 0.0);
    let r = car.params().wheel_radius;
    let placed: Vec<f64> = (0..4)
        .map(|i| car.wheel_pose(i).unwrap().center_w.z)
        .collect();
    for (i, z) in placed.iter().enumerate() {
        assert!(
            (z - r).abs() < 2e-3,
            "wheel {i} centre at {z} m, radius {r} m"
        );
        let length = car.state.wheels[i].suspension_length;
        let p = car.params();
        assert!(length >= p.suspension_rest_length - p.suspension_travel);
        assert!(length <= p.suspension_rest_length);
    }
    car.step(&terrain, 1.0 / 240.0).unwrap();
    for (i, z) in placed.iter().enumerate() {
        let after = car.wheel_pose(i).unwrap().center_w.z;
        assert!((after - z).abs() < 2e-3, "wheel {i}: {z} -> {after} m");
    }
    // Lifted 0.5 m, the wheels hang at the rest length under the body.
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.5);
    let rest = car.params().suspension_rest_length;
    assert!(car.state.wheels.iter().all(|w| w.suspension_length == rest));
}

#[test]
fn a_pause_takes_no_step_and_a_half_second_hitch_takes_64_steps_not_a_spiral() {
    let terrain = Terrain::flat();
    let mut car = driving(&terrain, 0.05);
    car.advance(&terrain, 0.01);
    let (state, alpha) = (car.state, car.interpolation_alpha());
    for _ in 0..10 {
        assert_eq!(car.advance(&terrain, 0.0), 0);
    }
    assert_eq!((car.state, car.interpolation_alpha()), (state, alpha));
    assert_eq!(car.interpolated_pose(alpha), {
        let mut c = car.clone();
        c.advance(&terrain, 0.0);
        c.interpolated_pose(alpha)
    });
    let t = car.state.time;
    assert_eq!(car.advance(&terrain, 0.5), 64);
    assert!((car.state.time - t - 64.0 / 240.0).abs() < 1e-9);
    assert!(car.interpolation_alpha() < 1.0);
    // The next ordinary frame takes an ordinary number of steps.
    assert!(car.advance(&terrain, 1.0 / 60.0) <= 5);
}

#[test]
fn the_y_up_conversions_of_docs_conventions_turn_converted_vectors_where_the_original_turns_the_original(
) {
    use rollcage::Quat;
    // docs/conventions.md "Drawing in a Y-up engine": position map, quaternion map.
    let three_pos = |v: Vec3| Vec3::new(v.x, v.z, -v.y);
    let three_rot = |q: Quat| Quat::from_array([q.x, q.z, -q.y, q.w]);
    let unity_pos = |v: Vec3| Vec3::new(-v.y, v.z, v.x);
    let unity_rot = |q: Quat| Quat::from_array([q.y, -q.z, -q.x, q.w]);
    let mut x: u64 = 11;
    let mut r = move || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    };
    for _ in 0..1000 {
        let q = Quat::from_array([r(), r(), r(), r()]).normalize();
        let v = Vec3::new(r(), r(), r()) * 10.0;
        let a = three_rot(q).rotate(three_pos(v)) - three_pos(q.rotate(v));
        let b = unity_rot(q).rotate(unity_pos(v)) - unity_pos(q.rotate(v));
        assert!(a.length() < 1e-12 && b.length() < 1e-12, "{q:?} {v:?}");
    }
    // The worked example: a car at (10, 20, 0.55) facing +y.
    let q = Quat::from_axis_angle(Vec3::Z, std::f64::consts::FRAC_PI_2);
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let near = |a: [f64; 4], b: [f64; 4]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    assert!(near(three_rot(q).to_array(), [0.0, s, 0.0, s]));
    assert!(near(unity_rot(q).to_array(), [0.0, -s, 0.0, s]));
    let p = Vec3::new(10.0, 20.0, 0.55);
    assert_eq!(three_pos(p), Vec3::new(10.0, 0.55, -20.0));
    assert_eq!(unity_pos(p), Vec3::new(-20.0, 0.55, 10.0));
    // Nose: along three's -Z and Unity's -X; forward, left, up as the table says.
    let nose = |f: &dyn Fn(Vec3) -> Vec3, g: Quat| g.rotate(f(Vec3::X));
    assert!((nose(&three_pos, three_rot(q)) - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-12);
    assert!((nose(&unity_pos, unity_rot(q)) - Vec3::new(-1.0, 0.0, 0.0)).length() < 1e-12);
    assert_eq!(
        [three_pos(Vec3::X), three_pos(Vec3::Y), three_pos(Vec3::Z)],
        [Vec3::X, -Vec3::Z, Vec3::Y]
    );
    assert_eq!(
        [unity_pos(Vec3::X), unity_pos(Vec3::Y), unity_pos(Vec3::Z)],
        [Vec3::Z, -Vec3::X, Vec3::Y]
    );
}

#[test]
fn wheel_poses_steer_left_for_positive_steer_spin_forward_and_interpolate_halfway() {
    // Body ISO 8855: the wheel's own x is its rolling direction, y its axle (left), z up.
    let terrain = Terrain::flat();
    let mut car = driving(&terrain, 0.5);
    car.step_n(&terrain, 1.0 / 240.0, 240).unwrap();
    let body = car.state.rotation_wb;
    for i in 0..2 {
        let axle = body.inverse_rotate(car.wheel_pose(i).unwrap().rotation_wb.rotate(Vec3::Y));
        let steer = car.state.wheels[i].steer_angle;
        assert!(steer > 0.05, "wheel {i} steers left: {steer}");
        // The spin is about the axle, so the axle shows the steer alone: turned left,
        // its left end swings back (-x).
        let want = Vec3::new(-steer.sin(), steer.cos(), 0.0);
        assert!((axle - want).length() < 1e-9, "wheel {i}: {axle:?}");
    }
    for i in 2..4 {
        let axle = body.inverse_rotate(car.wheel_pose(i).unwrap().rotation_wb.rotate(Vec3::Y));
        assert!(
            (axle - Vec3::Y).length() < 1e-9,
            "rear wheel {i} does not steer"
        );
    }
    // Rolling forward, the top of a wheel moves forward.
    let top = |c: &Vehicle| {
        let p = c.wheel_pose(2).unwrap();
        c.state
            .rotation_wb
            .inverse_rotate(p.rotation_wb.rotate(Vec3::Z))
    };
    let before = top(&car);
    car.step(&terrain, 1.0 / 240.0).unwrap();
    let after = top(&car);
    assert!(car.state.wheels[2].spin_rate > 10.0);
    assert!(after.x > before.x, "{before:?} -> {after:?}");
    // Halfway between two steps the drawn wheel has turned half the step's spin.
    let (a, b) = (
        car.interpolated_pose(0.0).wheels[2],
        car.interpolated_pose(1.0).wheels[2],
    );
    let mid = car.interpolated_pose(0.5).wheels[2];
    let angle = |p: rollcage::Quat, q: rollcage::Quat| {
        let d = (p.x * q.x + p.y * q.y + p.z * q.z + p.w * q.w)
            .abs()
            .min(1.0);
        2.0 * d.acos()
    };
    let whole = angle(a.rotation_wb, b.rotation_wb);
    let spin = car.state.wheels[2].spin_rate / 240.0;
    assert!(
        (whole - spin).abs() < 0.05 * spin,
        "{whole} rad drawn, {spin} rad spun"
    );
    assert!((angle(a.rotation_wb, mid.rotation_wb) - whole / 2.0).abs() < 1e-3 * whole);
    assert!((mid.center_w - (a.center_w + b.center_w) * 0.5).length() < 1e-12);
}

#[test]
fn max_steps_per_frame_caps_what_a_hitch_costs_and_survives_a_snapshot() {
    let terrain = Terrain::flat();
    let mut car = driving(&terrain, 0.0);
    assert_eq!(car.max_steps_per_frame(), 64);
    car.advance(&terrain, 0.01);
    let alpha = car.interpolation_alpha();
    car.set_max_steps_per_frame(8).unwrap();
    assert_eq!(car.interpolation_alpha(), alpha);
    assert_eq!(car.advance(&terrain, 0.5), 8);
    // A cap of 0 (which would never step) or past 65 535 is refused and changes
    // nothing, as the C ABI refuses it.
    for bad in [0, rollcage::MAX_STEPS_PER_FRAME + 1] {
        assert_eq!(
            car.set_max_steps_per_frame(bad),
            Err(rollcage::ClockError::BadMaxSteps(bad))
        );
        assert_eq!(car.max_steps_per_frame(), 8);
    }
    let restored = Vehicle::from_bytes(&car.to_bytes()).unwrap();
    assert_eq!(restored.max_steps_per_frame(), 8);
}

#[test]
fn step_frame_refuses_a_pause_and_a_long_hitch_and_steps_nothing() {
    let terrain = Terrain::flat();
    let mut car = driving(&terrain, 0.0);
    car.step_frame(&terrain, 1.0 / 60.0, 4).unwrap();
    let before = car.state;
    assert!(car.step_frame(&terrain, 0.0, 4).is_err());
    assert!(car.step_frame(&terrain, 0.5, 4).is_err()); // 0.125 s steps
    assert_eq!(car.state, before);
    car.step_frame(&terrain, 0.2, 4).unwrap(); // 0.05 s steps: the longest allowed
    assert!(car.state.time > before.time);
}

#[test]
fn a_car_teleported_out_of_a_collision_reports_no_vehicle_contact_until_it_steps() {
    use rollcage::{Batch, VehicleModel};
    let mut batch = Batch::new(std::sync::Arc::new(Terrain::flat()));
    let m = batch
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    let a = batch.add_on_ground(m, 0.0, 0.0, 0.0, 0.0).unwrap();
    let b = batch.add_on_ground(m, 3.0, 0.0, 0.0, 0.0).unwrap();
    batch.set_vehicle_contact(true);
    batch.step(1.0 / 240.0, 10).unwrap();
    assert!(
        batch.vehicle_contact_points_of(b).unwrap() > 0,
        "the boxes overlap"
    );
    batch.reset_on_ground(b, 500.0, 500.0, 0.0, 0.0).unwrap();
    assert_eq!(batch.vehicle_contact_points_of(b).unwrap(), 0);
    assert_eq!(batch.state(b).unwrap().chassis_contacts, 0);
    batch.set_state(b, batch.state(a).unwrap()).unwrap(); // on top of a
    assert_eq!(batch.vehicle_contact_points_of(b).unwrap(), 0);
    batch.step(1.0 / 240.0, 1).unwrap();
    assert!(
        batch.vehicle_contact_points_of(b).unwrap() > 0,
        "touching again"
    );
}

/// The spin angle (rad, in (-pi, pi]) of a drawn wheel that does not steer: the rotation
/// about the axle left once the drawn body rotation is taken off.
fn drawn_spin(body: rollcage::Quat, wheel: rollcage::Quat) -> f64 {
    let rel = body.conjugate() * wheel;
    assert!(
        rel.x.abs() < 1e-12 && rel.z.abs() < 1e-12,
        "not about the axle: {rel:?}"
    );
    2.0 * rel.y.atan2(rel.w)
}

/// `a - b` wrapped into [-pi, pi].
fn angle_between(a: f64, b: f64) -> f64 {
    (a - b).sin().atan2((a - b).cos())
}

#[test]
fn a_wheel_turning_more_than_half_a_turn_per_step_is_drawn_along_its_own_travel_not_back() {
    // In the air a wheel keeps its spin rate and the step adds rate * dt to its angle
    // (wrapped into [-pi, pi)). At 0.8 turns per step the shorter arc from the old angle
    // to the new one is 0.2 turns backwards; the wheel must be drawn alpha * rate * dt on
    // from where it was. At 1.7 turns the midpoint is the same rotation either way (0.85
    // and -0.15 turns), but alpha 0.25 and 0.75 are not.
    use std::f64::consts::TAU;
    let terrain = Terrain::flat();
    let dt = 1.0 / 60.0;
    let turns = [0.8, 1.7, -0.8, 2.6];
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.4, 5.0);
    for (w, n) in car.state.wheels.iter_mut().zip(turns) {
        w.spin_rate = n * TAU / dt;
        w.spin_angle = 0.3 * n; // somewhere other than 0
    }
    car.step(&terrain, dt).unwrap();
    let (a, b) = (car.previous_state(), car.state);
    for (i, n) in turns.into_iter().enumerate() {
        assert!(!b.wheels[i].in_contact, "wheel {i} touched down");
        assert_eq!(
            b.wheels[i].spin_rate,
            n * TAU / dt,
            "wheel {i} kept its rate"
        );
        for alpha in [0.25, 0.5, 0.75] {
            let pose = car.interpolated_pose(alpha);
            let got = drawn_spin(pose.rotation_wb, pose.wheels[i].rotation_wb);
            let want = a.wheels[i].spin_angle + b.wheels[i].spin_rate * dt * alpha;
            // Rounding of three quaternion products and of the step's time (1e-15 rad);
            // the shorter arc is a quarter to half a turn off.
            let off = angle_between(got, want).abs();
            assert!(
                off < 1e-9,
                "wheel {i} ({n} turns) at {alpha}: {got} vs {want}"
            );
            let short = a.wheels[i].spin_angle
                + angle_between(b.wheels[i].spin_angle, a.wheels[i].spin_angle) * alpha;
            // They part by round(n) * alpha turns (mod 1).
            if (n.round() * alpha).fract() != 0.0 {
                assert!(
                    angle_between(short, want).abs() > 1.0,
                    "wheel {i}: test discerns"
                );
            }
        }
    }
}

#[test]
fn interpolated_pose_at_alpha_0_and_1_is_the_two_states_poses_bit_for_bit() {
    let terrain = scenes::demo();
    let dt = 1.0 / 60.0;
    let mut car = driving(&terrain, 0.3);
    for _ in 0..200 {
        car.step(&terrain, dt).unwrap();
        let (a, b) = (car.previous_state(), car.state);
        for (alpha, s) in [(0.0, &a), (1.0, &b), (-1.0, &a), (f64::NAN, &b)] {
            let pose = car.interpolated_pose(alpha);
            assert_eq!(pose.position_w, s.position_w);
            assert_eq!(pose.rotation_wb, s.rotation_wb);
            for i in 0..4 {
                let want = rollcage::wheel_pose(car.model(), s, i).unwrap();
                assert_eq!(pose.wheels[i], want, "wheel {i} at alpha {alpha}");
            }
        }
    }
    assert!(car.state.speed() > 10.0);
}
