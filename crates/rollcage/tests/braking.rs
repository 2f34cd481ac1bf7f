//! Straight-line braking: friction-limited, never shorter than physics allows.

mod common;
use common::*;
use rollcage::{Controls, Vec3, Vehicle, VehicleParams};

/// Brakes from `v0` (m/s) on friction `mu` and returns (distance, time) to a stop.
fn stopping(params: VehicleParams, mu: f64, v0: f64) -> (f64, f64) {
    let terrain = flat_with_friction(mu);
    let mut car = settled(params, &terrain, 0.0, 0.0, 0.0, 3.0);
    car.state.velocity_w = Vec3::new(v0, 0.0, 0.0);
    car.set_controls(Controls {
        brake: 1.0,
        ..Controls::default()
    })
    .unwrap();
    let start = car.state.position_w;
    let t0 = car.state.time;
    while car.state.speed() > 1e-3 && car.state.time - t0 < 60.0 {
        car.step(&terrain, DT).unwrap();
    }
    ((car.state.position_w - start).length(), car.state.time - t0)
}

#[test]
fn braking_from_100_kmh_on_friction_0_8_stops_at_v2_over_2_mu_g_and_never_shorter() {
    let mut params = VehicleParams::sedan();
    // Without drag and rolling resistance the only decelerating force is tyre friction,
    // so v^2 / (2 mu g) is a hard lower bound.
    params.drag_constant = 0.0;
    params.rolling_resistance = 0.0;
    let g = params.gravity_w.length();
    let v0 = 100.0 / 3.6;
    let (d, _) = stopping(params, 0.8, v0);
    let ideal = v0 * v0 / (2.0 * 0.8 * g);
    eprintln!("braking distance {d:.3} m, v^2/(2 mu g) = {ideal:.3} m");
    // Never shorter, except by semi-implicit Euler's known deficit of v0 dt / 2 (6 cm
    // here: each step moves with the already-reduced speed) and 0.2 % while the body
    // dives at brake onset (the loads briefly sum to more than m g as it pitches).
    let integrator = v0 * DT / 2.0 + 0.002 * ideal;
    assert!(
        d >= ideal - integrator,
        "stopped in {d:.3} m, physics allows no less than {ideal:.3} m"
    );
    // About: all four tyres saturate (brake force exceeds grip), only the pitch transient
    // at brake onset, while load moves forward, costs distance: 3 %.
    assert!(d <= 1.03 * ideal, "stopped in {d:.3} m, ideal {ideal:.3} m");
}

#[test]
fn braking_with_drag_and_rolling_resistance_matches_the_closed_form() {
    let params = VehicleParams::sedan();
    let (m, kr, crr) = (params.mass, params.drag_constant, params.rolling_resistance);
    let g = params.gravity_w.length();
    let mu = 0.8;
    let v0 = 30.0;
    let (d, _) = stopping(params, mu, v0);
    // Every tyre saturates (brake capacity 1.5 g exceeds grip), and rolling resistance is
    // part of the tyre's longitudinal force, capped with the brake at mu * load (R5; the
    // friction circle in step.rs takes drive + rolling + braking): the road gives mu m g
    // in all, and drag adds Kr v^2 at the CoM.
    // m dv/dt = -mu m g - Kr v^2  =>  d = m / (2 Kr) ln(1 + Kr v0^2 / (mu m g)).
    // (This used (mu + c_rr) m g, 1.3 % shorter, which the 3 % slack hid.)
    let f = mu * m * g;
    let expected = m / (2.0 * kr) * (1.0 + kr * v0 * v0 / f).ln();
    // Rolling resistance adding to a saturated brake would stop the car this much sooner.
    let with_rolling = m / (2.0 * kr) * (1.0 + kr * v0 * v0 / ((mu + crr) * m * g)).ln();
    eprintln!(
        "braking with drag: {d:.3} m, closed form {expected:.3} m ({with_rolling:.3} m if c_rr added)"
    );
    // Same bounds as above: 3 % longer for the pitch transient, shorter only by the
    // integrator's v0 dt / 2 and 0.2 % for the loads' overshoot. The lower bound is what
    // tells the two readings of c_rr apart (1.3 % here).
    let slack = v0 * DT / 2.0 + 0.002 * expected;
    assert!(
        expected - slack > with_rolling,
        "the bound can tell them apart"
    );
    assert!(
        d >= expected - slack && d <= 1.03 * expected,
        "{d:.3} m vs {expected:.3} m"
    );
}

#[test]
fn a_braked_car_stops_without_rebounding_and_stays_stopped() {
    let terrain = flat_with_friction(0.9);
    let mut car = settled(VehicleParams::sedan(), &terrain, 0.0, 0.0, 0.0, 2.0);
    car.state.velocity_w = Vec3::new(10.0, 0.0, 0.0);
    car.set_controls(Controls {
        brake: 1.0,
        ..Controls::default()
    })
    .unwrap();
    let radius = car.params().wheel_radius;
    let mut min_rolling = f64::INFINITY;
    for _ in 0..(5.0 / DT) as usize {
        car.step(&terrain, DT).unwrap();
        for w in &car.state.wheels {
            min_rolling = min_rolling.min(w.spin_rate * radius);
        }
    }
    // Friction never reverses the motion it opposes (R5). The body sways back at up to
    // 0.1 m/s as it pitches out of the dive; its tyres are held one by one (no coupled
    // solve), so their contact points sway by a few mm/s but never roll back at 1 cm/s.
    assert!(
        min_rolling > -1e-2,
        "a tyre rolled backwards at {min_rolling} m/s"
    );
    assert!(
        car.state.speed() < 1e-4,
        "still moving at {} m/s",
        car.state.speed()
    );
}

#[test]
fn an_oversized_brake_cannot_flip_the_car() {
    let mut params = VehicleParams::sedan();
    params.brake_force = 20.0 * params.mass * 9.80665; // 20 g of brake force, the most valid
    let terrain = flat_with_friction(1.0);
    let mut car: Vehicle = settled(params, &terrain, 0.0, 0.0, 0.0, 2.0);
    car.state.velocity_w = Vec3::new(30.0, 0.0, 0.0);
    car.set_controls(Controls {
        brake: 1.0,
        ..Controls::default()
    })
    .unwrap();
    let mut max_pitch: f64 = 0.0;
    for _ in 0..(5.0 / DT) as usize {
        car.step(&terrain, DT).unwrap();
        max_pitch = max_pitch.max(car.state.yaw_pitch_roll().1.abs());
    }
    // Tyre force is capped at mu * load, so deceleration is at most 1 g and the pitch
    // stays a few degrees (the suspension's dive), far from flipping (0.1 rad = 5.7 deg).
    assert!(max_pitch < 0.1, "pitched to {max_pitch} rad");
    assert!(car.state.speed() < 1e-3);
}
