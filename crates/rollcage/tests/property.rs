//! Property tests with a fixed seed: random parameters, terrains and controls never make
//! the core panic, produce NaN or let a car through the ground. `make fuzz` runs many
//! more cases (set `ROLLCAGE_FUZZ_CASES`).

mod common;
use common::*;
use rollcage::{
    Controls, FrictionMap, Heightfield, Plane, Primitive, Quat, Surface, Terrain, Vec3, Vehicle,
    VehicleModel, VehicleParams,
};

fn cases(default: usize) -> usize {
    std::env::var("ROLLCAGE_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A value that is sometimes nasty: NaN, infinities, negative, zero, huge or tiny.
fn nasty(rng: &mut Rng, typical: f64) -> f64 {
    match (rng.next_f64() * 10.0) as u32 {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => -typical,
        3 => 0.0,
        4 => typical * 1e9,
        5 => typical * 1e-9,
        _ => typical * rng.range(0.2, 3.0),
    }
}

#[test]
fn validation_never_panics_and_whatever_it_accepts_steps_finitely() {
    let mut rng = Rng(0x0ddb_a11c_afef_00d1);
    let terrain = Terrain::flat();
    let mut accepted = 0;
    for _ in 0..cases(400) {
        let mut p = VehicleParams::sedan();
        match (rng.next_f64() * 12.0) as u32 {
            0 => p.mass = nasty(&mut rng, 1500.0),
            1 => p.wheel_radius = nasty(&mut rng, 0.33),
            2 => p.suspension_frequency_hz = nasty(&mut rng, 1.4),
            3 => p.suspension_damping_ratio = nasty(&mut rng, 0.35),
            4 => p.cornering_constant = nasty(&mut rng, 0.4),
            5 => p.wheel_mounts_b[(rng.next_f64() * 4.0) as usize].x = nasty(&mut rng, 1.2),
            6 => p.inertia_b.rows[0][0] = nasty(&mut rng, 500.0),
            7 => p.chassis.half_extents.z = nasty(&mut rng, 0.6),
            8 => p.drive_force = nasty(&mut rng, 6000.0),
            9 => p.gravity_w.z = nasty(&mut rng, -9.8),
            10 => p.suspension_travel = nasty(&mut rng, 0.2),
            _ => p.max_steer_angle = nasty(&mut rng, 0.6),
        }
        let Ok(model) = VehicleModel::new(p) else {
            continue;
        };
        accepted += 1;
        let mut car = Vehicle::from_model(model);
        car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.2);
        car.set_controls(Controls {
            throttle: 1.0,
            steer: 0.5,
            ..Controls::default()
        })
        .unwrap();
        // Accepted parameters may be extreme: step at a rate the stability check allows.
        let dt = car
            .model()
            .stability_warnings(1.0 / 240.0)
            .iter()
            .map(|w| w.max_dt * 0.9)
            .fold(1.0 / 240.0, f64::min)
            .max(1e-5);
        for _ in 0..200 {
            car.step(&terrain, dt).unwrap();
        }
        assert!(
            car.state.is_finite(),
            "accepted parameters gave NaN: {:?}",
            car.params()
        );
    }
    assert!(
        accepted > 50,
        "the generator also produces valid parameters: {accepted}"
    );
}

fn random_terrain(rng: &mut Rng) -> Terrain {
    let mut t = match (rng.next_f64() * 3.0) as u32 {
        0 => Terrain::plane(Plane::slope(rng.range(0.0, 0.5), rng.range(-3.2, 3.2))).unwrap(),
        1 => {
            let n = 41;
            let amp = rng.range(0.0, 1.5);
            let heights = (0..n * n).map(|_| rng.range(-amp, amp)).collect();
            // Centred, at least 40 m across, so every spawn (within 15 m) is over it.
            let cell = rng.range(1.0, 3.0);
            let half = 0.5 * (n - 1) as f64 * cell;
            let hf = Heightfield::new(n, n, cell, [-half, -half], heights).unwrap();
            Terrain::heightfield(hf)
        }
        _ => Terrain::flat(),
    };
    let mut map = FrictionMap::standard([-30.0, -30.0], 2.0, 30, 30).unwrap();
    for _ in 0..5 {
        let (x, y) = (rng.range(-30.0, 30.0), rng.range(-30.0, 30.0));
        map.paint_rect(x, y, x + 8.0, y + 8.0, (rng.next_f64() * 6.0) as u8);
    }
    t = t.with_friction_map(map).unwrap();
    for _ in 0..(rng.next_f64() * 4.0) as usize {
        let p = if rng.next_f64() < 0.5 {
            Ok(ramp_on_ground(
                &t,
                rng.range(-20.0, 20.0),
                rng.range(-20.0, 20.0),
                rng.range(-3.2, 3.2),
                rng.range(2.0, 12.0),
                rng.range(1.0, 6.0),
                rng.range(0.2, 3.0),
                rng.range(0.0, 1.0),
                Surface::ASPHALT,
            ))
        } else {
            // Standing on or sunk into the ground: primitives have no overhangs (their
            // bottom faces never push, see `Primitive`).
            let half = Vec3::new(
                rng.range(0.2, 4.0),
                rng.range(0.2, 4.0),
                rng.range(0.1, 1.5),
            );
            let (x, y) = (rng.range(-20.0, 20.0), rng.range(-20.0, 20.0));
            // The box may be tilted by up to 0.3 rad: sink it by its tilt's reach too.
            let reach = half.x.max(half.y) * 0.3;
            let low = lowest_ground(
                &t,
                x,
                y,
                0.0,
                half.x.max(half.y) + 1.0,
                half.x.max(half.y) + 1.0,
            );
            Primitive::cuboid(
                Vec3::new(x, y, low + half.z - reach - rng.range(0.0, 1.5)),
                half,
                Quat::from_yaw_pitch_roll(rng.range(-3.0, 3.0), rng.range(-0.3, 0.3), 0.0),
                Surface::GRAVEL,
            )
        };
        t.add_primitive(p.unwrap());
    }
    t
}

#[test]
fn random_parameters_terrains_and_controls_never_break_the_simulation() {
    let mut rng = Rng(0xfeed_5eed_0bad_c0de);
    for case in 0..cases(60) {
        let terrain = random_terrain(&mut rng);
        let mut p = VehicleParams::preset(VehicleParams::PRESETS[case % 3]).unwrap();
        p.mass *= rng.range(0.5, 2.0);
        p.suspension_frequency_hz = rng.range(1.0, 3.0);
        p.suspension_damping_ratio = rng.range(0.1, 1.0);
        p.cornering_constant = rng.range(0.1, 1.5);
        p.tyre_grip = rng.range(0.5, 1.5);
        p.drive_force *= rng.range(0.2, 2.0);
        let literal = rng.next_f64() < 0.3;
        if literal {
            p.readings = rollcage::ModelReadings::paper();
        }
        let mut car = Vehicle::new(p).unwrap();
        place_clear(&mut car, &terrain, &mut rng, 15.0, 3.0);
        let dt = [1.0 / 60.0, 1.0 / 120.0, 1.0 / 240.0][case % 3];
        for k in 0..(8.0 / dt) as usize {
            if k % 20 == 0 {
                let c = Controls {
                    throttle: rng.range(-1.0, 2.0),
                    brake: rng.range(-1.0, 2.0),
                    steer: rng.range(-2.0, 2.0),
                    handbrake: if rng.next_f64() < 0.1 { 1.0 } else { 0.0 },
                    reverse: rng.next_f64() < 0.2,
                };
                car.set_controls(c).unwrap();
            }
            car.step(&terrain, dt).unwrap();
            assert!(car.state.is_finite(), "case {case} step {k}: NaN");
            let s = car.state;
            if terrain.sample(s.position_w.x, s.position_w.y).is_none() {
                break; // drove off the heightfield's edge, where there is no ground
            }
            // No tunnelling: the body never ends deep inside the terrain. The paper-literal
            // readings are exempt: without R5's friction cap a wheel scraping a ramp's
            // side can throw the car, which is why R5 exists; they must stay finite.
            if literal {
                continue;
            }
            // No tunnelling: in a crash a corner may sink into an obstacle by the distance
            // it travels in a step or two (no continuous collision detection, and the
            // touching points share the stop), but never through it: no chassis point
            // 0.5 m deep (a third of a body's height). (The body meets the ground at its
            // 20 box points only, so a spike narrower than their spacing can poke between
            // them; docs/reliability.md states the limit.)
            for c in car.model().chassis_points_b() {
                if let Some(pen) = terrain.penetration(s.position_w + s.rotation_wb.rotate(*c)) {
                    assert!(
                        pen.depth < 0.5,
                        "case {case} step {k}: point {:.3} m deep",
                        pen.depth
                    );
                }
            }
        }
    }
}

#[test]
fn nan_controls_and_bad_steps_are_errors_that_leave_the_state_untouched() {
    let terrain = Terrain::flat();
    let mut car = settled(VehicleParams::sedan(), &terrain, 0.0, 0.0, 0.0, 0.5);
    let before = car.state;
    for field in 0..4 {
        let mut c = Controls::default();
        match field {
            0 => c.throttle = f64::NAN,
            1 => c.brake = f64::NAN,
            2 => c.steer = f64::NAN,
            _ => c.handbrake = f64::NAN,
        }
        assert!(car.set_controls(c).is_err());
        assert!(car
            .model()
            .step(&terrain, &mut car.state.clone(), &c, 0.01)
            .is_err());
    }
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY, 1.0] {
        assert!(car.step(&terrain, dt).is_err(), "dt {dt} accepted");
    }
    assert_eq!(car.state, before);
}
