//! Cornering: turning radius, steering sign, and rollover versus sliding.

mod common;
use common::*;
use rollcage::{Controls, Terrain, Vec3, Vehicle, VehicleParams};

/// Drives in a steady circle at about `speed` (m/s) with steer input `steer`; returns
/// the radius of the rear axle centre's path (m) from its speed over the yaw rate.
fn steady_turn_radius(params: VehicleParams, speed: f64, steer: f64) -> f64 {
    let terrain = Terrain::flat();
    let mut car = settled(params.clone(), &terrain, 0.0, 0.0, 0.0, 2.0);
    car.state.velocity_w = Vec3::new(speed, 0.0, 0.0);
    // A proportional throttle holds the speed against rolling resistance.
    for _ in 0..(20.0 / DT) as usize {
        let throttle = (0.5 * (speed - car.state.forward_speed())).clamp(0.0, 1.0);
        car.set_controls(Controls {
            throttle,
            steer,
            ..Controls::default()
        })
        .unwrap();
        car.step(&terrain, DT).unwrap();
    }
    let m = &params.wheel_mounts_b;
    let rear_b = Vec3::new(0.5 * (m[2].x + m[3].x), 0.0, 0.0);
    let rear_w = car.state.rotation_wb.rotate(rear_b);
    let v_rear = car.state.velocity_w + car.state.angular_velocity_w.cross(rear_w);
    let yaw_rate = car.state.angular_velocity_w.z;
    let horizontal = Vec3::new(v_rear.x, v_rear.y, 0.0).length();
    horizontal / yaw_rate
}

#[test]
fn low_speed_turn_radius_follows_the_steering_geometry() {
    let params = VehicleParams::sedan();
    let wheelbase = params.wheelbase();
    for steer in [0.3, 0.6, 1.0] {
        let delta = steer * params.max_steer_angle;
        let radius = steady_turn_radius(params.clone(), 1.5, steer);
        let expected = wheelbase / delta.tan();
        eprintln!("steer {steer}: radius {radius:.3} m, L / tan(delta) = {expected:.3} m");
        // Issue tolerance 5 %: every tyre runs at the same slip angle (the model's lateral
        // force is proportional to load), 1 / (Ka mu R) scaled by (v / 5 m/s)^2 below the
        // cornering speed floor: at 1.5 m/s under 0.06 rad, so the geometry holds.
        assert!(
            (radius - expected).abs() < 0.05 * expected,
            "steer {steer}: radius {radius:.3} m, expected {expected:.3} m"
        );
    }
}

#[test]
fn positive_steer_turns_left() {
    let terrain = Terrain::flat();
    let mut car = settled(VehicleParams::sedan(), &terrain, 0.0, 0.0, 0.0, 1.0);
    car.state.velocity_w = Vec3::new(10.0, 0.0, 0.0);
    hold(
        &mut car,
        &terrain,
        Controls {
            steer: 0.5,
            throttle: 0.2,
            ..Controls::default()
        },
        2.0,
    );
    // ISO 8855: +steer = left, yaw rate positive about +z, drifting to +y.
    assert!(
        car.state.angular_velocity_w.z > 0.1,
        "yaw rate {}",
        car.state.angular_velocity_w.z
    );
    assert!(
        car.state.position_w.y > 1.0,
        "y = {}",
        car.state.position_w.y
    );
    let mut car = settled(VehicleParams::sedan(), &terrain, 0.0, 0.0, 0.0, 1.0);
    car.state.velocity_w = Vec3::new(10.0, 0.0, 0.0);
    hold(
        &mut car,
        &terrain,
        Controls {
            steer: -0.5,
            throttle: 0.2,
            ..Controls::default()
        },
        2.0,
    );
    assert!(car.state.angular_velocity_w.z < -0.1 && car.state.position_w.y < -1.0);
}

#[test]
fn lateral_acceleration_saturates_at_friction_times_g() {
    // Full steer at 20 m/s on mu = 0.8 asks for far more than the tyres can give.
    let params = VehicleParams::sedan();
    let g = params.gravity_w.length();
    let terrain = flat_with_friction(0.8);
    let mut car = settled(params, &terrain, 0.0, 0.0, 0.0, 1.0);
    car.state.velocity_w = Vec3::new(20.0, 0.0, 0.0);
    let mut max_lat: f64 = 0.0;
    let mut prev = car.state.velocity_w;
    car.set_controls(Controls {
        steer: 1.0,
        ..Controls::default()
    })
    .unwrap();
    for _ in 0..(3.0 / DT) as usize {
        car.step(&terrain, DT).unwrap();
        let accel = (car.state.velocity_w - prev) / DT;
        prev = car.state.velocity_w;
        let lateral = accel.dot(car.state.rotation_wb.rotate(Vec3::Y)).abs();
        max_lat = max_lat.max(lateral);
    }
    eprintln!("max lateral acceleration {:.3} g on mu = 0.8", max_lat / g);
    // R5: tyre forces are capped at mu * load and the loads sum to m g, so the
    // horizontal acceleration cannot exceed mu g (1 % for the loads' dynamic overshoot).
    assert!(max_lat <= 0.8 * g * 1.01, "lateral {:.3} g", max_lat / g);
    // And reaches it: no throttle, so at turn-in (slip still nearly all lateral) the
    // saturated tyres' whole mu * load points sideways; 3 % for the rolling resistance
    // and the body's roll moving load between tyres (a weak cap, say 0.9 mu, fails).
    assert!(
        max_lat > 0.97 * 0.8 * g,
        "the tyres saturate: {:.3} g",
        max_lat / g
    );
}

/// Full steer at 25 m/s on friction `mu`: returns (max tilt, the final car, the fewest
/// wheels touching the ground on any step while the car was still moving).
fn sharp_turn(params: VehicleParams, mu: f64) -> (f64, Vehicle, usize) {
    let terrain = flat_with_friction(mu);
    let mut car = settled(params, &terrain, 0.0, 0.0, 0.0, 1.0);
    car.state.velocity_w = Vec3::new(25.0, 0.0, 0.0);
    car.set_controls(Controls {
        steer: 1.0,
        ..Controls::default()
    })
    .unwrap();
    let mut max_tilt: f64 = 0.0;
    let mut fewest = rollcage::WHEEL_COUNT;
    for _ in 0..(10.0 / DT) as usize {
        car.step(&terrain, DT).unwrap();
        max_tilt = max_tilt.max(car.state.tilt());
        if car.state.speed() > 1.0 {
            fewest = fewest.min(car.state.wheels.iter().filter(|w| w.in_contact).count());
        }
    }
    (max_tilt, car, fewest)
}

#[test]
fn the_suv_rolls_over_in_a_sharp_turn_and_rests_on_its_side_above_the_ground() {
    let (max_tilt, car, _) = sharp_turn(VehicleParams::suv(), 1.0);
    // Static stability factor T / 2H = 1.0 <= mu: the lateral forces at the contact
    // points lift the inner wheels (R8) and the car goes past its tipping angle.
    assert!(max_tilt > 1.2, "max tilt {max_tilt} rad");
    assert!(
        car.state.speed() < 0.05,
        "comes to rest, speed {}",
        car.state.speed()
    );
    let tilt = car.state.tilt();
    assert!(tilt > 1.2, "rests on its side or roof, tilt {tilt} rad");
    // Resting on the chassis box: every box point is at most 3 cm inside the ground
    // (the chassis contact springs carry the weight with a few mm of sag).
    let lowest = car
        .model()
        .chassis_points_b()
        .iter()
        .map(|p| (car.state.position_w + car.state.rotation_wb.rotate(*p)).z)
        .fold(f64::INFINITY, f64::min);
    assert!(lowest > -0.03, "chassis sinks {lowest} m into the ground");
    assert!(car.state.chassis_contacts > 0);
    // Lying on its side is touching the ground, not flying.
    assert!(!car.state.airborne() && car.state.airborne_time == 0.0);
}

#[test]
fn the_sedan_slides_instead_of_rolling_on_friction_0_8() {
    let (max_tilt, _, fewest) = sharp_turn(VehicleParams::sedan(), 0.8);
    eprintln!("sedan on mu 0.8: max tilt {max_tilt:.4} rad, fewest wheels down {fewest}");
    // T / 2H = 1.44 > mu = 0.8: the tyres slide long before the inner wheels lift; the
    // body only leans on its springs (a few degrees).
    assert!(max_tilt < 0.15, "max tilt {max_tilt} rad");
    // No inner wheel leaves the ground on the way (lifting is how a roll starts).
    assert_eq!(fewest, 4, "a wheel lifted: {fewest} of 4 down");
    // That the tyres slide (saturate at mu g) on this ground is what
    // lateral_acceleration_saturates_at_friction_times_g checks.
}
