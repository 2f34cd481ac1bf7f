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
fn a_10_m_drop_rebounds_as_high_at_240_hz_as_at_1000_hz_and_not_much_higher_at_60() {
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
        // The chassis box's stops are worked out together in an impact and points the
        // step would carry into the ground arrive at its surface, so the body no longer
        // sinks a step's travel (0.23 m at 14 m/s and 1/60 s) into the springs: measured
        // 0.134, 0.251 and 0.177 m at 1/240 s against 0.133, 0.248 and 0.175 at 1/1000
        // (sedan, SUV, buggy); before, the sedan bounced 0.57 and 0.29 m. 10 %: the
        // suspension's bottoming still varies with the step.
        let at_240 = rebound(params.clone(), 10.0, 1.0 / 240.0);
        assert!(
            (at_240 - fine).abs() < 0.1 * fine,
            "{name}: rebound {at_240:.3} m at 1/240 s, {fine:.3} m at 1/1000 s"
        );
        // At 1/60 s the suspension bottoms out within one step and gives back more: the
        // sedan 0.268 m (0.66 before), the SUV 0.262, the buggy 0.177: 2.0, 1.06 and 1.01
        // times the fine step's, which 2.1 times bounds.
        let at_60 = rebound(params.clone(), 10.0, 1.0 / 60.0);
        assert!(
            at_60 < 2.1 * fine,
            "{name}: rebound {at_60:.3} m at 1/60 s, {fine:.3} m at 1/1000 s"
        );
    }
}
