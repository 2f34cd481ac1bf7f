//! `VehicleParams::from_spec`: the derived car does what its spec sheet says.

mod common;
use common::*;
use rollcage::{Controls, Surface, Terrain, Vec3, Vehicle, VehicleParams, VehicleSpec};

fn spec() -> VehicleSpec {
    VehicleSpec {
        mass: 1350.0,
        wheelbase: 2.6,
        track: 1.52,
        com_height: 0.52,
        zero_to_100_kmh_s: 9.5,
        top_speed_kmh: 190.0,
        max_lateral_g: 0.8,
        ..VehicleSpec::default()
    }
}

#[test]
fn a_car_from_a_spec_sheet_reaches_100_kmh_in_the_stated_time() {
    let params = VehicleParams::from_spec(&spec()).unwrap();
    let terrain = Terrain::flat().with_surface(Surface::ASPHALT).unwrap();
    let mut car = settled(params, &terrain, 0.0, 0.0, 0.0, 2.0);
    car.set_controls(Controls::throttle(1.0)).unwrap();
    let t0 = car.state.time;
    while car.state.forward_speed() < 100.0 / 3.6 {
        car.step(&terrain, DT).unwrap();
        assert!(car.state.time - t0 < 30.0, "never reached 100 km/h");
    }
    let t = car.state.time - t0;
    eprintln!("0-100 km/h in {t:.3} s (spec 9.5 s)");
    // from_spec solves m dv/dt = F - Kr v^2 (rolling resistance folded into F) for
    // this time exactly, t = m v_top atanh(v1 / v_top) / F; the model adds only the
    // step's resolution (4 ms) and the squat's load transfer, which moves load between
    // axles but not the total that rolling resistance sees: 0.5 % (measured 0.04 %).
    assert!((t - 9.5).abs() < 0.005 * 9.5, "0-100 in {t:.3} s");
}

#[test]
fn a_car_from_a_spec_sheet_holds_its_top_speed_at_full_throttle() {
    let params = VehicleParams::from_spec(&spec()).unwrap();
    let terrain = Terrain::flat().with_surface(Surface::ASPHALT).unwrap();
    let mut car = settled(params, &terrain, 0.0, 0.0, 0.0, 1.0);
    let v_top = 190.0 / 3.6;
    car.state.velocity_w = Vec3::new(v_top, 0.0, 0.0);
    hold(&mut car, &terrain, Controls::throttle(1.0), 10.0);
    let v = car.state.forward_speed();
    eprintln!("after 10 s at full throttle from top speed: {v:.3} m/s (spec {v_top:.3})");
    // Top speed is where propulsion equals drag plus rolling resistance: it neither
    // gains nor loses more than 0.5 %.
    assert!((v - v_top).abs() < 0.005 * v_top, "{v} vs {v_top}");
}

#[test]
fn a_car_from_a_spec_sheet_grips_up_to_its_stated_lateral_g() {
    let params = VehicleParams::from_spec(&spec()).unwrap();
    let g = params.gravity_w.length();
    let terrain = Terrain::flat().with_surface(Surface::ASPHALT).unwrap();
    let mut car: Vehicle = settled(params, &terrain, 0.0, 0.0, 0.0, 1.0);
    car.state.velocity_w = Vec3::new(25.0, 0.0, 0.0);
    car.set_controls(Controls {
        steer: 1.0,
        ..Controls::default()
    })
    .unwrap();
    // Full steer at 25 m/s saturates every tyre, so the horizontal acceleration (now
    // part lateral, part scrubbing) is the grip limit the spec's lateral g sets. Averaged
    // over 0.25 s windows, so the sustained value is measured rather than a one-step
    // spike of the roll transient.
    let window = (0.25 / DT) as usize;
    let mut lateral = Vec::new();
    let mut prev = car.state.velocity_w;
    for _ in 0..(2.0 / DT) as usize {
        car.step(&terrain, DT).unwrap();
        let a = (car.state.velocity_w - prev) / DT;
        prev = car.state.velocity_w;
        lateral.push(Vec3::new(a.x, a.y, 0.0).length());
    }
    let peak = lateral
        .windows(window)
        .map(|w| w.iter().sum::<f64>() / window as f64)
        .fold(0.0, f64::max);
    eprintln!(
        "peak sustained horizontal acceleration {:.3} g (spec 0.8 g)",
        peak / g
    );
    // Saturated tyres give mu g = 0.8 g; drag adds up to 0.03 g at 25 m/s and the
    // roll transient a little: 3 %.
    assert!((peak / g - 0.8).abs() < 0.024, "peak {:.3} g", peak / g);
}

#[test]
fn an_impossible_spec_sheet_is_refused_with_the_field_named() {
    let quick = VehicleSpec {
        zero_to_100_kmh_s: 1.0,
        ..spec()
    };
    let e = VehicleParams::from_spec(&quick).unwrap_err();
    assert_eq!(e.field, "spec.zero_to_100_kmh_s");
    let slow = VehicleSpec {
        top_speed_kmh: 90.0,
        ..spec()
    };
    assert_eq!(
        VehicleParams::from_spec(&slow).unwrap_err().field,
        "spec.top_speed_kmh"
    );
    let nan = VehicleSpec {
        mass: f64::NAN,
        ..spec()
    };
    assert_eq!(
        VehicleParams::from_spec(&nan).unwrap_err().field,
        "spec.mass"
    );
}
