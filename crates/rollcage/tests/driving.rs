//! Driving straight: acceleration, coast-down, reverse, and wheel spin.
#![allow(clippy::needless_range_loop)] // four wheels indexed alongside their expectations

mod common;
use common::*;
use rollcage::{Controls, Terrain, Vec3, VehicleParams};

#[test]
fn full_throttle_accelerates_at_propulsion_over_mass() {
    let params = VehicleParams::sedan();
    let terrain = Terrain::flat();
    let mut car = settled(params.clone(), &terrain, 0.0, 0.0, 0.0, 3.0);
    hold(&mut car, &terrain, Controls::throttle(1.0), 1.0);
    let g = params.gravity_w.length();
    let mu = params.tyre_grip * rollcage::Surface::ASPHALT.friction;
    // Eq. (7): F = mu E; minus rolling resistance; drag at <= 4 m/s is < 0.2 % of it.
    let a = (mu * params.drive_force - params.rolling_resistance * params.mass * g) / params.mass;
    let v = car.state.forward_speed();
    eprintln!("after 1 s: {v:.4} m/s, expected {a:.4} m/s");
    // 0.5 %: the drag (under 0.2 %) and the squat's load transfer, which moves load
    // between axles but not the total that rolling resistance sees (measured 0.03 %).
    assert!(
        (v - a).abs() < 0.005 * a,
        "speed {v:.4} after 1 s, expected {a:.4}"
    );
}

#[test]
fn a_coasting_car_slows_by_drag_and_rolling_resistance() {
    let params = VehicleParams::sedan();
    let terrain = Terrain::flat();
    let mut car = settled(params.clone(), &terrain, 0.0, 0.0, 0.0, 2.0);
    let v0 = 30.0;
    car.state.velocity_w = Vec3::new(v0, 0.0, 0.0);
    let t = 5.0;
    hold(&mut car, &terrain, Controls::default(), t);
    let (m, kr) = (params.mass, params.drag_constant);
    let r = params.rolling_resistance * m * params.gravity_w.length();
    // m dv/dt = -R - Kr v^2  =>  v(t) = sqrt(R/Kr) tan(atan(v0 sqrt(Kr/R)) - t sqrt(R Kr)/m).
    let k = (r / kr).sqrt();
    let expected = k * ((v0 / k).atan() - t * (r * kr).sqrt() / m).tan();
    let v = car.state.forward_speed();
    eprintln!("coast-down 30 m/s for 5 s: {v:.4} m/s, closed form {expected:.4} m/s");
    // 0.5 % of the speed lost: the integrator and the load transfer under drag.
    assert!(
        (v - expected).abs() < 0.005 * (v0 - expected) + 1e-3,
        "{v} vs {expected}"
    );
    assert!(v < v0);
}

#[test]
fn reverse_gear_drives_backwards_at_the_same_acceleration() {
    let params = VehicleParams::sedan();
    let terrain = Terrain::flat();
    let mut car = settled(params.clone(), &terrain, 0.0, 0.0, 0.0, 3.0);
    hold(
        &mut car,
        &terrain,
        Controls {
            throttle: 1.0,
            reverse: true,
            ..Controls::default()
        },
        1.0,
    );
    let g = params.gravity_w.length();
    let mu = params.tyre_grip * rollcage::Surface::ASPHALT.friction;
    let a = (mu * params.drive_force - params.rolling_resistance * params.mass * g) / params.mass;
    let v = car.state.forward_speed();
    eprintln!("after 1 s in reverse: {v:.4} m/s, expected {:.4} m/s", -a);
    // Same 0.5 % as forwards.
    assert!(
        (v + a).abs() < 0.005 * a,
        "reverse speed {v:.4}, expected {:.4}",
        -a
    );
}

#[test]
fn wheels_spin_forward_at_speed_over_radius() {
    let params = VehicleParams::sedan();
    let terrain = Terrain::flat();
    let mut car = settled(params.clone(), &terrain, 0.0, 0.0, 0.0, 2.0);
    car.state.velocity_w = Vec3::new(15.0, 0.0, 0.0);
    hold(&mut car, &terrain, Controls::default(), 1.0);
    let v = car.state.forward_speed();
    for (i, w) in car.state.wheels.iter().enumerate() {
        let expected = v / params.wheel_radius;
        // Rolling without slip: omega r = v; 0.5 % covers the pitch rate's contribution.
        assert!(
            (w.spin_rate - expected).abs() < 0.005 * expected,
            "wheel {i}: {} rad/s, v/r = {expected}",
            w.spin_rate
        );
    }
}

#[test]
fn wheels_do_not_spin_while_the_car_slides_sideways() {
    let params = VehicleParams::sedan();
    let terrain = Terrain::flat();
    let mut car = settled(params.clone(), &terrain, 0.0, 0.0, 0.0, 2.0);
    car.state.velocity_w = Vec3::new(0.0, 4.0, 0.0); // pure sideways slide to the left
    let angle0 = car.state.wheels.map(|w| w.spin_angle);
    hold(&mut car, &terrain, Controls::default(), 0.3);
    for i in 0..4 {
        let turned = (car.state.wheels[i].spin_angle - angle0[i]).abs();
        // A sideways slide moves no contact point along its heading; the yaw the slide
        // induces turns the wheels by far less than the 3.6 rad a roll of the same
        // distance would.
        assert!(turned < 0.05, "wheel {i} turned {turned} rad while sliding");
    }
}

#[test]
fn a_locked_rear_wheel_does_not_spin() {
    let terrain = Terrain::flat();
    let mut car = settled(VehicleParams::sedan(), &terrain, 0.0, 0.0, 0.0, 2.0);
    car.state.velocity_w = Vec3::new(15.0, 0.0, 0.0);
    hold(
        &mut car,
        &terrain,
        Controls {
            handbrake: 1.0,
            ..Controls::default()
        },
        0.5,
    );
    assert!(car.state.speed() > 5.0, "still rolling on the front wheels");
    for i in [2, 3] {
        assert_eq!(car.state.wheels[i].spin_rate, 0.0, "rear wheel {i} spins");
    }
    assert!(
        car.state.wheels[0].spin_rate > 10.0,
        "front wheels still roll"
    );
}
