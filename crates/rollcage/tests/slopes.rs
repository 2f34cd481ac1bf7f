//! Slopes: parking with the brake on side and lengthwise slopes, rolling down without.

mod common;
use common::*;
use rollcage::{Controls, Plane, Terrain, VehicleParams};

const SLOPE_DEG: f64 = 15.0;

/// Parks on a plane rising towards `uphill` (rad from the car's heading), with the
/// brake, and returns how far the car moved over 30 s after it settled.
fn parked_drift(uphill: f64, brake: f64) -> f64 {
    let terrain = Terrain::plane(Plane::slope(SLOPE_DEG.to_radians(), uphill));
    let mut car = rollcage::Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    // The spawn is level; let it fall onto the slope and settle with the brake on.
    hold(
        &mut car,
        &terrain,
        Controls {
            brake,
            ..Controls::default()
        },
        5.0,
    );
    let start = car.state.position_w;
    hold(
        &mut car,
        &terrain,
        Controls {
            brake,
            ..Controls::default()
        },
        30.0,
    );
    (car.state.position_w - start).length()
}

#[test]
fn a_braked_car_stays_put_on_a_15_degree_lengthwise_slope() {
    // Nose uphill and nose downhill.
    for uphill in [0.0, std::f64::consts::PI] {
        let moved = parked_drift(uphill, 1.0);
        eprintln!("lengthwise slope, uphill {uphill}: moved {moved:e} m in 30 s");
        // tan 15 deg = 0.27 < mu = 0.9: static friction holds; 1 mm in 30 s is "no creep".
        assert!(moved < 1e-3, "uphill {uphill}: moved {moved:e} m");
    }
}

#[test]
fn a_car_stays_put_on_a_15_degree_side_slope() {
    // Slope friction (eq. (9)) holds it sideways even without the brake.
    for brake in [1.0, 0.0] {
        let moved = parked_drift(std::f64::consts::FRAC_PI_2, brake);
        eprintln!("side slope, brake {brake}: moved {moved:e} m in 30 s");
        assert!(moved < 1e-3, "brake {brake}: moved {moved:e} m");
    }
}

#[test]
fn without_the_brake_a_car_rolls_down_a_lengthwise_slope() {
    let theta = SLOPE_DEG.to_radians();
    let terrain = Terrain::plane(Plane::slope(theta, 0.0));
    let params = VehicleParams::sedan();
    let mut car = rollcage::Vehicle::new(params.clone()).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    hold(
        &mut car,
        &terrain,
        Controls {
            brake: 1.0,
            ..Controls::default()
        },
        3.0,
    );
    let v0 = car.state.velocity_w;
    hold(&mut car, &terrain, Controls::default(), 2.0);
    let dv = car.state.velocity_w - v0;
    let g = params.gravity_w.length();
    // Free rolling: a = g (sin theta - c_rr cos theta) down the slope (drag < 0.3 % at
    // these speeds); 3 % covers drag and the first-step load transfer.
    let expected = g * (theta.sin() - params.rolling_resistance * theta.cos()) * 2.0;
    assert!(car.state.forward_speed() < 0.0, "rolls backwards, downhill");
    assert!(
        (dv.length() - expected).abs() < 0.03 * expected,
        "gained {:.3} m/s, expected {expected:.3}",
        dv.length()
    );
}
