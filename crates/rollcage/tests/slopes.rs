//! Slopes: parking with the brake on side and lengthwise slopes, rolling down without.

mod common;
use common::*;
use rollcage::{Controls, Plane, Terrain, VehicleParams};

const SLOPE_DEG: f64 = 15.0;

/// Parks on a plane rising towards `uphill` (rad from the car's heading), with the
/// brake, and returns how far the car moved over 30 s after it settled.
fn parked_drift(uphill: f64, brake: f64) -> f64 {
    let terrain = Terrain::plane(Plane::slope(SLOPE_DEG.to_radians(), uphill)).unwrap();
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
    let terrain = Terrain::plane(Plane::slope(theta, 0.0)).unwrap();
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
    // Free rolling: a = g (sin theta - c_rr cos theta) down the slope; 1 % covers the
    // drag (under 0.3 % at these speeds) and the body's pitch as the brake lets go
    // (measured 0.07 %; a rolling resistance counted twice would be 4.7 % off).
    let expected = g * (theta.sin() - params.rolling_resistance * theta.cos()) * 2.0;
    eprintln!("gained {:.4} m/s, expected {expected:.4}", dv.length());
    assert!(car.state.forward_speed() < 0.0, "rolls backwards, downhill");
    assert!(
        (dv.length() - expected).abs() < 0.01 * expected,
        "gained {:.3} m/s, expected {expected:.3}",
        dv.length()
    );
}

/// How far a sedan with `params` moved over 30 s on a `deg` degree plane rising
/// straight ahead (nose uphill), under `controls`, stepped at `dt`, after 5 s to settle.
fn drift_nose_uphill(params: VehicleParams, deg: f64, controls: Controls, dt: f64) -> f64 {
    let terrain = Terrain::plane(Plane::slope(deg.to_radians(), 0.0)).unwrap();
    let mut car = rollcage::Vehicle::new(params).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    car.set_controls(controls).unwrap();
    car.step_n(&terrain, dt, (5.0 / dt).round() as u32).unwrap();
    let start = car.state.position_w;
    car.step_n(&terrain, dt, (30.0 / dt).round() as u32)
        .unwrap();
    (car.state.position_w - start).length()
}

#[test]
fn the_handbrake_or_one_axles_brakes_alone_hold_a_car_on_a_15_degree_slope() {
    // Static friction at the two braked wheels holds the whole car: it needs
    // m g sin 15 = 0.26 m g along the slope, and the rear (or front) tyres give up to
    // mu = 0.9 times their load, about 0.4-0.5 m g. The free-rolling wheels hold
    // nothing, so a brake that held only its own wheels' share of the weight let the
    // car creep at a speed proportional to dt (0.5 m in 30 s at 1/240 s).
    let handbrake = Controls {
        handbrake: 1.0,
        ..Controls::default()
    };
    let brake = Controls {
        brake: 1.0,
        ..Controls::default()
    };
    let mut front_only = VehicleParams::sedan();
    front_only.brake_front_share = 1.0;
    let mut rear_only = VehicleParams::sedan();
    rear_only.brake_front_share = 0.0;
    for dt in [1.0 / 240.0, 1.0 / 60.0] {
        for (what, params, controls) in [
            ("handbrake", VehicleParams::sedan(), handbrake),
            ("front brakes", front_only.clone(), brake),
            ("rear brakes", rear_only.clone(), brake),
        ] {
            let moved = drift_nose_uphill(params, SLOPE_DEG, controls, dt);
            eprintln!("{what}, dt {dt}: moved {moved:e} m in 30 s");
            // 1 mm in 30 s is "no creep", as for the four-wheel brake above.
            assert!(moved < 1e-3, "{what} at dt {dt}: moved {moved:e} m");
        }
    }
}

#[test]
fn on_a_35_degree_slope_the_handbrake_slides_where_four_braked_wheels_hold() {
    // tan 35 = 0.70: four braked wheels give up to mu = 0.9 of the whole normal load
    // and hold; the rear wheels alone carry at most about 60 % of it nose uphill, so
    // at most 0.9 * 0.6 = 0.54 < 0.70, and the handbraked car slides down.
    let four = drift_nose_uphill(
        VehicleParams::sedan(),
        35.0,
        Controls {
            brake: 1.0,
            ..Controls::default()
        },
        1.0 / 240.0,
    );
    let rear = drift_nose_uphill(
        VehicleParams::sedan(),
        35.0,
        Controls {
            handbrake: 1.0,
            ..Controls::default()
        },
        1.0 / 240.0,
    );
    eprintln!("35 degrees: four brakes moved {four:e} m, handbrake {rear:e} m in 30 s");
    assert!(four < 1e-3, "four braked wheels moved {four:e} m");
    // Sliding for 30 s at (0.70 - 0.54) g cos 35 or more covers well over 100 m.
    assert!(rear > 100.0, "the handbraked car moved only {rear} m");
}
