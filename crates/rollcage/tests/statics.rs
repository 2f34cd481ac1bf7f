//! A car standing still: static loads, suspension sag, and no creep.
#![allow(clippy::needless_range_loop)] // four wheels indexed alongside their expectations

mod common;
use common::*;
use rollcage::{Controls, Terrain, VehicleParams, WHEEL_COUNT};

#[test]
fn wheel_loads_at_rest_match_the_static_lever_rule() {
    for params in [
        VehicleParams::sedan(),
        VehicleParams::suv(),
        VehicleParams::buggy(),
    ] {
        let terrain = Terrain::flat();
        let car = settled(params.clone(), &terrain, 0.0, 0.0, 0.0, 8.0);
        let g = params.gravity_w.length();
        let expected = params.corner_masses().map(|m| m * g);
        for i in 0..WHEEL_COUNT {
            let load = car.state.wheels[i].load;
            // Static equilibrium is exact once the heave and pitch transients have decayed
            // (8 s at zeta >= 0.35 and f >= 1.1 Hz leaves under e^-19 of the start):
            // 0.5 % covers the damper's residual velocity, as in rollcage-validate.
            assert!(
                (load - expected[i]).abs() < 0.005 * expected[i],
                "wheel {i}: load {load:.1} N, statics {:.1} N",
                expected[i]
            );
        }
        let total: f64 = car.state.wheels.iter().map(|w| w.load).sum();
        // Vertical equilibrium: the four loads carry the weight (0.1 % after 8 s).
        assert!((total - params.mass * g).abs() < 1e-3 * params.mass * g);
    }
}

#[test]
fn suspension_sag_at_rest_is_load_over_stiffness() {
    let params = VehicleParams::sedan();
    let terrain = Terrain::flat();
    let car = settled(params.clone(), &terrain, 0.0, 0.0, 0.0, 8.0);
    let ks = car.model().suspension_constants();
    let g = params.gravity_w.length();
    let masses = params.corner_masses();
    for i in 0..WHEEL_COUNT {
        let w = car.state.wheels[i];
        // The static lever rule's load, not the measured one: the measured load is
        // Ks d - Kd v by construction, so load / Ks would only check the spring formula.
        let sag = masses[i] * g / ks[i].0;
        // The spring has no preload and the sag stays below the bump stop, so
        // d = m_i g / Ks exactly at equilibrium; 0.5 % as for the loads above.
        assert!(
            (w.compression - sag).abs() < 0.005 * sag,
            "wheel {i}: compression {:.4} m, load/Ks {sag:.4} m",
            w.compression
        );
    }
}

#[test]
fn a_parked_car_creeps_less_than_a_millimetre_in_a_minute() {
    let terrain = Terrain::flat();
    let mut car = settled(VehicleParams::sedan(), &terrain, 3.0, -2.0, 0.7, 5.0);
    let start = car.state.position_w;
    hold(&mut car, &terrain, Controls::default(), 60.0);
    let moved = (car.state.position_w - start).length();
    // Issue target: < 1 mm over 60 s.
    assert!(moved < 1e-3, "moved {moved:e} m");
}

#[test]
fn a_car_placed_on_the_ground_starts_at_its_ride_height() {
    let terrain = Terrain::flat();
    let mut car = rollcage::Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    let z0 = car.state.position_w.z;
    car.step_n(&terrain, DT, 240 * 4).unwrap();
    // The spawn height accounts for the static sag: it settles within 1 cm of it
    // (the front/rear stiffness split tilts the body by a few millimetres at most).
    assert!((car.state.position_w.z - z0).abs() < 0.01);
    // And the sedan's preset CoM height is 0.55 m above the ground (1 cm as above).
    assert!((z0 - 0.55).abs() < 0.01, "spawned at {z0}");
}
