//! Drops and bounces: free fall, landing and the suspension's natural frequency and
//! damping.

mod common;
use common::*;
use rollcage::{Terrain, Vehicle, VehicleParams};

#[test]
fn a_car_dropped_from_one_metre_touches_down_after_free_fall_time() {
    let params = VehicleParams::sedan();
    let terrain = Terrain::flat();
    let mut car = Vehicle::new(params.clone()).unwrap();
    // Lift so the lowest point of the wheels (at full droop) is 1 m above the ground.
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    let sag = car.state.position_w.z
        - (params.suspension_rest_length + params.wheel_radius - params.wheel_mounts_b[0].z);
    let drop = 1.0;
    car.state.position_w.z += drop - sag;
    let g = params.gravity_w.length();
    let mut t_contact = None;
    let mut peak_after = f64::NEG_INFINITY;
    let lowest_wheel = |c: &Vehicle| {
        c.state.position_w.z + params.wheel_mounts_b[0].z
            - params.suspension_rest_length
            - params.wheel_radius
    };
    let start_height = lowest_wheel(&car);
    for _ in 0..(3.0 / DT) as usize {
        car.step(&terrain, DT).unwrap();
        if t_contact.is_none() && car.state.wheels.iter().any(|w| w.in_contact) {
            t_contact = Some(car.state.time);
        }
        if t_contact.is_some() && car.state.time > t_contact.unwrap() + 0.2 {
            peak_after = peak_after.max(lowest_wheel(&car));
        }
    }
    let t = t_contact.expect("the car lands");
    let expected = (2.0 * start_height / g).sqrt();
    // Contact is detected at step ends (one step, 4.2 ms) and drag is ~0.1 % of weight.
    assert!(
        (t - expected).abs() < DT + 2e-3,
        "contact at {t:.4} s, free fall {expected:.4} s"
    );
    // The damped suspension dissipates energy: the rebound stays below the drop height.
    assert!(
        peak_after < start_height,
        "rebounded to {peak_after:.3} m of {start_height:.3} m"
    );
}

/// Measures the heave oscillation after pushing the resting car down by `push` metres:
/// returns (damped frequency in Hz, damping ratio from the logarithmic decrement).
fn heave_response(params: VehicleParams, push: f64) -> (f64, f64) {
    let terrain = Terrain::flat();
    let mut car = settled(params, &terrain, 0.0, 0.0, 0.0, 10.0);
    let z_eq = car.state.position_w.z;
    car.state.position_w.z -= push;
    let dt = 1.0 / 2000.0; // fine step so peak timing is exact to 0.5 ms
    let mut zs = Vec::new();
    for _ in 0..(4.0 / dt) as usize {
        car.step(&terrain, dt).unwrap();
        zs.push(car.state.position_w.z - z_eq);
    }
    // Extrema of the displacement (alternating minima and maxima).
    let mut extrema = Vec::new();
    for k in 1..zs.len() - 1 {
        let is_max = zs[k] > zs[k - 1] && zs[k] >= zs[k + 1];
        let is_min = zs[k] < zs[k - 1] && zs[k] <= zs[k + 1];
        if (is_max || is_min) && zs[k].abs() > 1e-5 {
            extrema.push((k as f64 * dt, zs[k]));
        }
    }
    assert!(extrema.len() >= 2, "too few extrema: {extrema:?}");
    // Half a damped period between consecutive extrema.
    let period = 2.0 * (extrema[1].0 - extrema[0].0);
    // The push itself is the extremum at t = 0; the first one found is half a period on.
    let delta = (push / extrema[0].1.abs()).ln(); // decrement over half a period
                                                  // Half-period decrement delta = pi zeta / sqrt(1 - zeta^2).
    let zeta = delta / (std::f64::consts::PI.powi(2) + delta * delta).sqrt();
    (1.0 / period, zeta)
}

#[test]
fn bounce_frequency_and_decay_match_the_suspension_tuning() {
    for params in [VehicleParams::sedan(), VehicleParams::buggy()] {
        let f = params.suspension_frequency_hz;
        let zeta = params.suspension_damping_ratio;
        let (f_meas, zeta_meas) = heave_response(params, 0.05);
        eprintln!("bounce: {f_meas:.4} Hz (zeta {zeta_meas:.4}); tuned {f} Hz (zeta {zeta})");
        let f_damped = f * (1.0 - zeta * zeta).sqrt();
        // Heave of a body on four springs tuned per corner mass is a single-degree-of-
        // freedom oscillator with exactly these constants; 3 % (as rollcage-validate)
        // covers the peak timing (0.5 ms of a 0.76-1 s period) and the wheel geometry's
        // nonlinearity over a 5 cm push. Both presets measure within 0.2 %.
        assert!(
            (f_meas - f_damped).abs() < 0.03 * f_damped,
            "frequency {f_meas:.3} Hz, expected {f_damped:.3} Hz"
        );
        assert!(
            (zeta_meas - zeta).abs() < 0.03 * zeta,
            "damping ratio {zeta_meas:.3}, expected {zeta:.3}"
        );
    }
}
