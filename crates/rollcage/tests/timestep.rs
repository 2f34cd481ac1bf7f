//! Time-step behaviour: trajectories converge as dt shrinks, and default parameters are
//! stable at 60 Hz.

use rollcage::{scenes, Controls, Vehicle, VehicleParams};

/// Drives the hills for 8 s with a fixed control schedule at step `dt`; returns the
/// final position.
fn drive_hills(dt: f64) -> rollcage::Vec3 {
    let terrain = scenes::hills(65, 128.0, 1.5);
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.3, 0.0);
    let steps = (8.0 / dt).round() as usize;
    for k in 0..steps {
        let t = k as f64 * dt;
        let c = Controls {
            throttle: if t < 5.0 { 0.8 } else { 0.0 },
            brake: if t >= 6.0 { 0.6 } else { 0.0 },
            steer: 0.4 * (0.8 * t).sin(),
            ..Controls::default()
        };
        car.set_controls(c).unwrap();
        car.step(&terrain, dt).unwrap();
    }
    car.state.position_w
}

#[test]
fn trajectories_converge_as_the_time_step_shrinks() {
    let reference = drive_hills(1.0 / 1920.0);
    let mut errors = Vec::new();
    for hz in [60.0, 120.0, 240.0, 480.0] {
        let e = (drive_hills(1.0 / hz) - reference).length();
        eprintln!("{hz} Hz: {e:.4} m from the 1920 Hz run");
        errors.push(e);
    }
    // A first-order integrator: halving dt roughly halves the error. Require each
    // halving to cut it by at least a quarter, and 60 Hz to land within 1 m after 8 s
    // and about 100 m driven.
    for w in errors.windows(2) {
        assert!(
            w[1] < 0.75 * w[0],
            "errors {errors:?} do not shrink with dt"
        );
    }
    assert!(errors[0] < 1.0, "60 Hz is {} m off", errors[0]);
}
