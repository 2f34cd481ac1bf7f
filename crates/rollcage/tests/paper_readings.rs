//! The paper-literal readings (MODEL.md R1, R2, R5) beside the project's: where they
//! agree and what each changes.

mod common;
use common::*;
use rollcage::{
    Controls, DampingVelocityReading, GroundPlaneReading, ModelReadings, Plane, Terrain, Vec3,
    VehicleParams,
};

#[test]
fn the_three_contact_plane_equals_per_wheel_casts_on_planar_ground() {
    let terrain = Terrain::plane(Plane::slope(0.12, 0.7)).unwrap();
    let run = |ground_plane| {
        let mut params = VehicleParams::sedan();
        params.readings.ground_plane = ground_plane;
        let mut car = settled(params, &terrain, 0.0, 0.0, 0.3, 1.0);
        hold(
            &mut car,
            &terrain,
            Controls {
                throttle: 0.6,
                steer: 0.2,
                ..Controls::default()
            },
            3.0,
        );
        car.state
    };
    let a = run(GroundPlaneReading::PerWheel);
    let b = run(GroundPlaneReading::ThreeContactPlane);
    // R1: on a plane both readings find the same ground; they differ only by rounding
    // in how the normal is computed (cross product vs stored normal).
    assert!(
        (a.position_w - b.position_w).length() < 1e-6,
        "{:?} vs {:?}",
        a.position_w,
        b.position_w
    );
    assert!((a.velocity_w - b.velocity_w).length() < 1e-6);
}

/// Roll rate remaining (rad/s, peak over the last second) after a roll kick.
fn roll_after_kick(damping: DampingVelocityReading) -> f64 {
    let terrain = Terrain::flat();
    let mut params = VehicleParams::sedan();
    params.readings.damping_velocity = damping;
    let mut car = settled(params, &terrain, 0.0, 0.0, 0.0, 2.0);
    car.state.angular_velocity_w = Vec3::new(0.5, 0.0, 0.0);
    hold(&mut car, &terrain, Controls::default(), 3.0);
    let mut peak: f64 = 0.0;
    for _ in 0..(1.0 / DT) as usize {
        car.step(&terrain, DT).unwrap();
        peak = peak.max(car.state.angular_velocity_w.x.abs());
    }
    peak
}

#[test]
fn damping_by_linear_velocity_leaves_roll_undamped() {
    let project = roll_after_kick(DampingVelocityReading::ContactPoint);
    let paper = roll_after_kick(DampingVelocityReading::BodyLinear);
    eprintln!("roll rate 3 s after a 0.5 rad/s kick: contact-point damping {project:.2e}, linear {paper:.2e}");
    // R2: with zeta = 0.35 the roll mode (about 1.5 Hz) decays by e^-(2 pi f zeta t),
    // to well under 1 % in 3 s; the literal reading damps only heave, so roll rings on
    // (only the tyres' lateral forces bleed it slowly).
    assert!(project < 0.005, "project reading: {project}");
    assert!(
        paper > 10.0 * project,
        "paper reading keeps rolling: {paper} vs {project}"
    );
}

#[test]
fn without_the_friction_cap_braking_exceeds_mu_g() {
    let mu = 0.5;
    let terrain = flat_with_friction(mu);
    let (v0, t) = (20.0, 0.5);
    let decel = |readings: ModelReadings| {
        let mut params = VehicleParams::sedan();
        params.readings = readings;
        let mut car = settled(params, &terrain, 0.0, 0.0, 0.0, 2.0);
        car.state.velocity_w = Vec3::new(v0, 0.0, 0.0);
        hold(
            &mut car,
            &terrain,
            Controls {
                brake: 1.0,
                ..Controls::default()
            },
            t,
        );
        let v1 = car.state.forward_speed();
        // Mean of v^2 over a (nearly) uniform deceleration from v0 to v1, for the drag.
        ((v0 - v1) / t, (v0 * v0 + v0 * v1 + v1 * v1) / 3.0)
    };
    let p = VehicleParams::sedan();
    let g = p.gravity_w.length();
    let drag = |v2: f64| p.drag_constant * v2 / p.mass;
    let (capped, v2_capped) = decel(ModelReadings::default());
    let (literal, v2_literal) = decel(ModelReadings::paper());
    // R5 caps each tyre's whole longitudinal force, brake and rolling resistance
    // together, at mu * load: the road gives mu m g; air drag adds at the CoM.
    let capped_ref = mu * g + drag(v2_capped);
    // Section 7's brake, proportional to the weight and the ground friction: mu times
    // the brake capacity, which is 1.5 g of the sedan's mass, past the grip's mu g.
    // Uncapped, the rolling resistance adds to it.
    let literal_ref = mu * p.brake_force / p.mass + p.rolling_resistance * g + drag(v2_literal);
    eprintln!(
        "deceleration on mu = 0.5: capped {:.4} g (ref {:.4} g), literal {:.4} g (ref {:.4} g)",
        capped / g,
        capped_ref / g,
        literal / g,
        literal_ref / g
    );
    // Every tyre saturates at once (the brake's 1.5 g exceeds grip), so the deceleration
    // is mu times the loads' sum, which swings about m g while the body dives: 1 %
    // either way for that (measured +0.2 %). A cap that also let rolling resistance
    // through would give +2.3 %.
    assert!(
        (capped - capped_ref).abs() < 0.01 * capped_ref,
        "capped {:.4} g, reference {:.4} g",
        capped / g,
        capped_ref / g
    );
    // The literal brake has no cap to saturate against: its force is constant from the
    // first step; 1 % for the mean-v^2 drag estimate and the loads' onset transient.
    assert!(
        (literal - literal_ref).abs() < 0.01 * literal_ref,
        "literal {:.4} g, reference {:.4} g",
        literal / g,
        literal_ref / g
    );
}

#[test]
fn the_literal_brake_stops_a_rolling_car_without_reversing_it() {
    // R5's numerical half applies to the paper's brake too: braked from 0.05 m/s on
    // the flat, the car comes to rest. A brake blind to the reversal flipped the
    // wheels' rolling between +0.05 and -0.012 m/s every step, so the car crawled on
    // at about 0.02 m/s for ever.
    let terrain = flat_with_friction(0.9);
    let mut params = VehicleParams::sedan();
    params.readings = ModelReadings::paper();
    let mut car = settled(params, &terrain, 0.0, 0.0, 0.0, 2.0);
    car.state.velocity_w = Vec3::new(0.05, 0.0, 0.0);
    car.set_controls(Controls {
        brake: 1.0,
        ..Controls::default()
    })
    .unwrap();
    car.step_n(&terrain, DT, 240).unwrap();
    let after_1s = car.state.position_w;
    car.step_n(&terrain, DT, 2 * 240).unwrap();
    let moved = (car.state.position_w - after_1s).length();
    eprintln!("literal brake from 0.05 m/s: moved {moved:e} m from 1 s to 3 s");
    // The paper's R2 leaves pitch undamped, so the body may still sway on its springs
    // (millimetres at the centre of mass); a crawl of 0.02 m/s would cover 40 mm.
    assert!(moved < 5e-3, "moved {moved} m after stopping");
}
