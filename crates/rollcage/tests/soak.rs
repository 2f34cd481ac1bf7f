//! Soak: long random driving on rough terrain with jumps and rollovers. No NaN, no
//! tunnelling, and while nothing drives the car (no throttle) its total mechanical
//! energy never grows beyond a stated tolerance (passivity). `make soak` runs 1e7
//! vehicle-steps; `make test` runs 2e5 of the same.
#![allow(clippy::needless_range_loop)] // wheels indexed alongside their constants

mod common;
use common::*;
use rollcage::params::{BUMP_STOP_DEPTH, BUMP_STOP_STIFFNESS_RATIO, CHASSIS_SPRING_DEPTH};
use rollcage::{
    wheel_disc_load_share, Controls, GroundPlaneReading, Heightfield, Surface, Terrain, Vehicle,
    VehicleParams, WHEEL_COUNT,
};

fn soak_terrain(rng: &mut Rng) -> Terrain {
    let n = 161;
    let mut heights = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f64 - 80.0, j as f64 - 80.0);
            heights.push(2.5 * (0.09 * x).sin() * (0.06 * y).cos() + rng.range(-0.1, 0.1));
        }
    }
    let mut t = Terrain::heightfield(Heightfield::new(n, n, 1.0, [-80.0, -80.0], heights).unwrap());
    for k in 0..6 {
        let (x, y, heading) = (
            -60.0 + 22.0 * k as f64,
            rng.range(-40.0, 40.0),
            rng.range(-3.0, 3.0),
        );
        let ramp = ramp_on_ground(&t, x, y, heading, 8.0, 5.0, 2.0, 0.3, Surface::ASPHALT);
        t.add_primitive(ramp);
    }
    t
}

/// Kinetic + gravitational + elastic energy of the car (J).
fn energy(car: &Vehicle, terrain: &Terrain) -> f64 {
    let p = car.params();
    let s = &car.state;
    let inertia_w = p.inertia_b.rotated_by(&s.rotation_wb.to_mat3());
    let w = s.angular_velocity_w;
    let mut e = 0.5 * p.mass * s.velocity_w.length_squared() + 0.5 * w.dot(inertia_w.mul_vec(w))
        - p.mass * p.gravity_w.dot(s.position_w);
    let ks = car.model().suspension_constants();
    let up = s.rotation_wb.rotate(rollcage::Vec3::Z);
    // Anti-roll bars: the twist of an axle's bar while both wheels are down; with one
    // hanging (out of reach, or its spring short of the bar's pull, as
    // `rollcage::anti_roll` decides it), the bar and that wheel's spring in series
    // against the other's compression, the hanging wheel's own spring not counted below.
    let mut hanging = [false; WHEEL_COUNT];
    for (axle, k_bar) in [p.anti_roll_stiffness_front, p.anti_roll_stiffness_rear]
        .into_iter()
        .enumerate()
    {
        if k_bar == 0.0 {
            continue;
        }
        let (l, r) = (2 * axle, 2 * axle + 1);
        let d = |i: usize| {
            s.wheels[i]
                .compression
                .min(p.suspension_travel + BUMP_STOP_DEPTH)
        };
        let (on_l, on_r) = (s.wheels[l].in_contact, s.wheels[r].in_contact);
        let hangs = |i: usize, o: usize| ks[i].0 * d(i) < k_bar * (d(o) - d(i));
        let off = match (on_l, on_r) {
            (true, true) if hangs(r, l) => Some(r),
            (true, true) if hangs(l, r) => Some(l),
            (true, false) => Some(r),
            (false, true) => Some(l),
            _ => None,
        };
        match off {
            Some(off) => {
                let on = if off == l { r } else { l };
                let series = k_bar * ks[off].0 / (k_bar + ks[off].0);
                e += 0.5 * series * d(on).powi(2);
                hanging[off] = true;
            }
            None if on_l && on_r => e += 0.5 * k_bar * (d(l) - d(r)).powi(2),
            None => {}
        }
    }
    for i in 0..WHEEL_COUNT {
        if hanging[i] {
            continue;
        }
        let d = s.wheels[i]
            .compression
            .min(p.suspension_travel + BUMP_STOP_DEPTH);
        // A wheel disc's steep rim contact carries that share of its spring.
        let k = if p.readings.ground_plane == GroundPlaneReading::WheelDisc {
            ks[i].0 * wheel_disc_load_share(up.dot(s.wheels[i].contact_normal_w))
        } else {
            ks[i].0
        };
        e += 0.5 * k * d * d;
        let over = (d - p.suspension_travel).max(0.0);
        e += 0.5 * k * BUMP_STOP_STIFFNESS_RATIO * over * over;
    }
    let omega = 2.0 * std::f64::consts::PI * p.chassis_contact_frequency_hz;
    let k_chassis = 0.25 * p.mass * omega * omega;
    for c in car.model().chassis_points_b() {
        if let Some(pen) = terrain.penetration(s.position_w + s.rotation_wb.rotate(*c)) {
            let d = pen.depth.min(CHASSIS_SPRING_DEPTH);
            e += 0.5 * k_chassis * d * d + k_chassis * CHASSIS_SPRING_DEPTH * (pen.depth - d);
        }
    }
    e
}

/// Runs `total` vehicle-steps with the wheels' ground found by `wheels` (R1); returns
/// the largest energy gain seen during a coasting segment, relative to the car's weight
/// times 1 m (a gain of 0.1 is what lifting the car by 10 cm costs).
fn soak(total: u64, seed: u64, wheels: GroundPlaneReading) -> f64 {
    soak_with(total, seed, wheels, [0.0; 2])
}

/// [`soak`] with anti-roll bars on every car, front and rear, `bars` times the stiffness
/// of that axle's corner spring.
fn soak_with(total: u64, seed: u64, wheels: GroundPlaneReading, bars: [f64; 2]) -> f64 {
    let mut rng = Rng(seed);
    let terrain = soak_terrain(&mut rng);
    let presets = [
        VehicleParams::sedan(),
        VehicleParams::suv(),
        VehicleParams::buggy(),
    ];
    let mut steps = 0u64;
    let mut worst_gain: f64 = 0.0;
    let mut run = 0;
    while steps < total {
        let mut params = presets[run % 3].clone();
        params.readings.ground_plane = wheels;
        let springs = params.suspension_constants();
        params.anti_roll_stiffness_front = bars[0] * springs[0].0;
        params.anti_roll_stiffness_rear = bars[1] * springs[2].0;
        let weight = params.mass * params.gravity_w.length();
        let mut car = Vehicle::new(params).unwrap();
        place_clear(&mut car, &terrain, &mut rng, 50.0, 1.0);
        let dt = [1.0 / 60.0, 1.0 / 120.0, 1.0 / 240.0][run % 3];
        run += 1;
        for segment in 0..12 {
            let coast = segment % 2 == 1;
            let c = Controls {
                throttle: if coast { 0.0 } else { rng.range(0.3, 1.0) },
                brake: if coast && rng.next_f64() < 0.5 {
                    rng.range(0.0, 1.0)
                } else {
                    0.0
                },
                steer: rng.range(-1.0, 1.0),
                handbrake: if rng.next_f64() < 0.15 { 1.0 } else { 0.0 },
                reverse: !coast && rng.next_f64() < 0.15,
            };
            car.set_controls(c).unwrap();
            let e0 = energy(&car, &terrain);
            for _ in 0..(2.0 / dt) as usize {
                car.step(&terrain, dt).unwrap();
                steps += 1;
                let s = car.state;
                assert!(s.is_finite(), "run {run}: NaN after {steps} steps");
                for p in car.model().chassis_points_b() {
                    if let Some(pen) = terrain.penetration(s.position_w + s.rotation_wb.rotate(*p))
                    {
                        assert!(
                            pen.depth < 0.5,
                            "run {run}: a chassis point {:.3} m deep",
                            pen.depth
                        );
                    }
                }
                if coast {
                    worst_gain = worst_gain.max((energy(&car, &terrain) - e0) / weight);
                }
                if s.position_w.x.abs() > 78.0 || s.position_w.y.abs() > 78.0 {
                    break;
                }
            }
            if car.state.position_w.x.abs() > 78.0 || car.state.position_w.y.abs() > 78.0 {
                break;
            }
        }
    }
    worst_gain
}

/// The energy a coasting car may gain in the 2e5-step run, in metres of its own height:
/// the explicit contact springs engage between steps and can return slightly more than
/// they stored (of order k (v dt)^2). Measured: 0.0017 m.
const PASSIVITY_TOLERANCE_M: f64 = 0.05;

/// The same over 1e7 steps, which reach rarer states, each at a ramp's edge. Measured
/// (2026-12-17, `make soak` runs all four): 0.248 m on the stated seed, 0.426, 0.279 and
/// 0.375 m on `ROLLCAGE_SOAK_SEED` 1, 2 and 3. What gains (docs/reliability.md, "Soak"):
/// - A ray-cast wheel crossing a ramp's end (seeds 1 and 2): a car creeping back onto
///   the ramp with a wheel hanging over its 1 m high end. Its ray from the mount,
///   tilted with the body, misses the ramp until it meets the top 6 cm below the mount:
///   in one step the spring goes from slack to its bump stop (1.5 kJ stored) and lifts
///   the car, 0.43 m of its height in 8 steps at 1/60 s. A ray has no width, so the
///   ground under it can jump where a tyre would have met the edge side-on; a swept
///   wheel shape (PhysX's suspension sweeps, Jolt's cylinder caster) would not.
/// - A wheel held at its clamp (travel plus bump-stop depth) on a ramp's edge pushes
///   with its clamp force while the body rises (the stated seed): this measure counts
///   the spring up to the clamp only.
/// - A buggy tipped 67 degrees against a ramp's vertical side, a wheel's ray and two
///   chassis points on that face, sliding down it (seed 3).
///
/// Earlier explanations (eq. (1) pushing along the normal while compressing along the
/// axis, eq. (9) while sliding uphill) were not these events. The bound is stated for
/// the four seeds measured, not for every drive.
const LONG_PASSIVITY_TOLERANCE_M: f64 = 0.5;

#[test]
fn random_driving_for_two_hundred_thousand_steps_stays_sane_and_passive() {
    let gain = soak(200_000, 0x50a6_0001_dead_beef, GroundPlaneReading::PerWheel);
    eprintln!("largest coasting energy gain: {gain:.4} m of height");
    assert!(
        gain < PASSIVITY_TOLERANCE_M,
        "energy grew by {gain:.4} m x weight while coasting"
    );
}

#[test]
fn random_driving_on_wheel_discs_for_two_hundred_thousand_steps_stays_sane_and_passive() {
    let gain = soak(
        200_000,
        0x50a6_0001_dead_beef,
        GroundPlaneReading::WheelDisc,
    );
    eprintln!("largest coasting energy gain on wheel discs: {gain:.4} m of height");
    assert!(
        gain < PASSIVITY_TOLERANCE_M,
        "energy grew by {gain:.4} m x weight while coasting"
    );
}

#[test]
fn random_driving_with_anti_roll_bars_for_two_hundred_thousand_steps_stays_sane_and_passive() {
    // Bars as stiff as each car's front corner springs and half its rear ones, so that
    // wheels are lifted by them on the ramps and in rollovers.
    let gain = soak_with(
        200_000,
        0x50a6_0001_dead_beef,
        GroundPlaneReading::PerWheel,
        [1.0, 0.5],
    );
    eprintln!("largest coasting energy gain with anti-roll bars: {gain:.4} m of height");
    assert!(
        gain < PASSIVITY_TOLERANCE_M,
        "energy grew by {gain:.4} m x weight while coasting"
    );
}

#[test]
#[ignore = "ten million steps; run with `make soak`"]
fn random_driving_for_ten_million_steps_stays_sane_and_passive() {
    // `ROLLCAGE_SOAK_SEED` (a u64) runs other drives than the stated seed's.
    let seed = std::env::var("ROLLCAGE_SOAK_SEED").map_or(0x50a6_0002_feed_f00d, |v| {
        v.parse()
            .expect("ROLLCAGE_SOAK_SEED is an unsigned integer")
    });
    // `ROLLCAGE_SOAK_WHEELS=disc` runs it on wheel discs (`GroundPlaneReading::WheelDisc`).
    let wheels = match std::env::var("ROLLCAGE_SOAK_WHEELS").as_deref() {
        Ok("disc") => GroundPlaneReading::WheelDisc,
        Ok("ray") | Err(_) => GroundPlaneReading::PerWheel,
        Ok(other) => panic!("ROLLCAGE_SOAK_WHEELS is 'ray' or 'disc', not {other:?}"),
    };
    // `ROLLCAGE_SOAK_BARS=1` gives every car anti-roll bars, as the 2e5-step test's.
    let bars = match std::env::var("ROLLCAGE_SOAK_BARS").as_deref() {
        Ok("1") => [1.0, 0.5],
        Ok("0") | Err(_) => [0.0; 2],
        Ok(other) => panic!("ROLLCAGE_SOAK_BARS is 0 or 1, not {other:?}"),
    };
    let gain = soak_with(10_000_000, seed, wheels, bars);
    eprintln!("largest coasting energy gain: {gain:.4} m of height");
    assert!(
        gain < LONG_PASSIVITY_TOLERANCE_M,
        "energy grew by {gain:.4} m x weight while coasting"
    );
}
