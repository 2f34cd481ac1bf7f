//! A hard landing: how high the body bounces back must not depend much on the step.
//! Dropped 10 m, the car lands at 14 m/s, the suspension bottoms out and the chassis
//! box hits the ground (R8), so the rebound comes from the suspension and the chassis
//! contact together.

use rollcage::{Terrain, Vehicle, VehicleParams};

/// Drops `params` upright from `lift` m above its ride height onto flat ground at step
/// `dt`: how high (m) the centre of mass rises above the ride height after the first
/// touchdown, at the top of the first bounce.
fn rebound(params: VehicleParams, lift: f64, dt: f64) -> f64 {
    let flat = Terrain::flat();
    let mut car = Vehicle::new(params).unwrap();
    car.place_on_ground(&flat, 0.0, 0.0, 0.0, 0.0);
    let ride = car.state.position_w.z;
    car.place_on_ground(&flat, 0.0, 0.0, 0.0, lift);
    let (mut landed, mut apex) = (false, f64::NEG_INFINITY);
    for _ in 0..(6.0 / dt) as usize {
        car.step(&flat, dt).unwrap();
        let vz = car.state.velocity_w.z;
        // The first step going up ends the impact; the bounce's top is where it comes
        // down again.
        landed |= vz > 0.0;
        if landed {
            apex = apex.max(car.state.position_w.z);
            if vz < 0.0 && apex > car.state.position_w.z + 1e-3 {
                break;
            }
        }
    }
    assert!(landed, "the car never landed");
    apex - ride
}

#[test]
fn a_10_m_drop_rebounds_about_as_high_at_60_and_240_hz_as_at_1000_hz() {
    for (name, params) in [
        ("sedan", VehicleParams::sedan()),
        ("suv", VehicleParams::suv()),
        ("buggy", VehicleParams::buggy()),
    ] {
        let fine = rebound(params.clone(), 10.0, 1.0 / 1000.0);
        // The damped landing gives back a small part of the drop.
        assert!(
            fine > 0.0 && fine < 0.1 * 10.0,
            "{name}: rebound {fine:.3} m at 1/1000 s"
        );
        for hz in [60.0, 240.0] {
            let coarse = rebound(params.clone(), 10.0, 1.0 / hz);
            // Within 2.5 times the fine step's: the contact stops each point's approach
            // within a step, so a point sinks up to v dt (0.23 m at 14 m/s and 1/60 s)
            // before it is stopped, and the suspension's bottoming and the chassis
            // springs push back from that depth: the rebound stays first order in dt
            // (the sedan 0.66, 0.57 and 0.29 m at 1/60, 1/240 and 1/1000 s, 0.17 m at
            // 1/4000). Dampers that resisted only the velocity at the start of the step
            // let the springs throw the body up 1.33 m at 1/60 s, 4.5 times the fine
            // step's.
            assert!(
                coarse < 2.5 * fine,
                "{name}: rebound {coarse:.3} m at 1/{hz} s, {fine:.3} m at 1/1000 s"
            );
        }
    }
}
