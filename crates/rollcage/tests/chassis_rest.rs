//! A car resting on its body (roof or side) after a rollover: it must come to rest and
//! stay there at every supported step, up to the documented 1/60 s.

use rollcage::{Quat, Terrain, Vec3, Vehicle, VehicleParams};

/// Drops `params` from 1.5 m above its ride height turned by `turn`, lets it settle for
/// 20 s at step `dt`, then returns (largest speed, largest angular speed, drift of the
/// centre of mass, mean depth of the chassis points below the ground) over 40 s more.
fn rest_on_body(params: VehicleParams, turn: Quat, dt: f64) -> (f64, f64, f64, f64) {
    let flat = Terrain::flat();
    let mut car = Vehicle::new(params).unwrap();
    car.place_on_ground(&flat, 0.0, 0.0, 0.0, 0.0);
    car.state.rotation_wb = turn;
    car.state.position_w.z += 1.5;
    car.step_n(&flat, dt, (20.0 / dt) as u32).unwrap();
    let start = car.state.position_w;
    let (mut v_max, mut w_max, mut drift) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..(40.0 / dt) as u32 {
        car.step(&flat, dt).unwrap();
        v_max = v_max.max(car.state.speed());
        w_max = w_max.max(car.state.angular_velocity_w.length());
        drift = drift.max((car.state.position_w - start).length());
    }
    let (mut depth, mut n) = (0.0, 0);
    for p_b in car.model().chassis_points_b() {
        let z = (car.state.position_w + car.state.rotation_wb.rotate(*p_b)).z;
        if z < 0.0 {
            depth -= z;
            n += 1;
        }
    }
    (v_max, w_max, drift, depth / n as f64)
}

#[test]
fn a_car_on_its_roof_or_side_comes_to_rest_without_rocking_or_creeping_at_60_hz() {
    let roof = Quat::from_axis_angle(Vec3::X, core::f64::consts::PI);
    let side = Quat::from_axis_angle(Vec3::X, core::f64::consts::FRAC_PI_2);
    for (name, params) in [
        ("sedan", VehicleParams::sedan()),
        ("suv", VehicleParams::suv()),
        ("buggy", VehicleParams::buggy()),
    ] {
        for (face, turn) in [("roof", roof), ("side", side)] {
            for dt in [1.0 / 60.0, 1.0 / 240.0] {
                let omega = 2.0 * core::f64::consts::PI * params.chassis_contact_frequency_hz;
                let (v, w, drift, depth) = rest_on_body(params.clone(), turn, dt);
                let at = format!("{name} on its {face} at dt 1/{:.0}", 1.0 / dt);
                // At rest nothing moves: 1e-9 m/s and rad/s are rounding noise (a
                // rocking body was measured at 1.8e-2 m/s and 9e-2 rad/s here).
                assert!(
                    v < 1e-9 && w < 1e-9,
                    "{at}: speed {v:.2e} m/s, {w:.2e} rad/s"
                );
                // Static friction holds the body: 1 um in 40 s is rounding, not creep
                // (measured before: 0.14 m and 0.24 rad of yaw a minute on the side).
                assert!(drift < 1e-6, "{at}: crept {drift:.2e} m");
                if face == "roof" {
                    // The roof's 8 points (corners and edge midpoints), each a spring of
                    // m/4 omega^2, carry the weight: mean depth g / (2 omega^2). 0.1 %:
                    // the body rests slightly pitched, which the linear springs average
                    // out exactly, so only rounding is left.
                    let want = params.gravity_w.length() / (2.0 * omega * omega);
                    assert!(
                        (depth - want).abs() < 1e-3 * want,
                        "{at}: mean depth {depth:.6} m, statics {want:.6} m"
                    );
                }
            }
        }
    }
}
