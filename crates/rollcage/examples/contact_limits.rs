//! Measures the contact limits docs/reliability.md quotes: a car resting on another's
//! roof (its largest angular speed and speed over 20 s after 20 s to settle, three
//! presets, 1/60 and 1/240 s), a 10 m drop's rebound at five steps, the rebound off a
//! 1 m wall at 10 m/s, and the bench's crowd (16 384 sedans of `scenes::bench_fleet_spawn`
//! with vehicle contact on, its controls, as many frames as `bench/` runs): how many end
//! more than 3 m above the ground, tipped (up axis under 60 degrees from world up) or
//! off the terrain; and crashes of a sedan into a parked one's back or side at 30-60 m/s,
//! at 1/30 and 1/60 s, from ten phases of the step at which they meet: how many end
//! with the moving car through the other. `cargo run --release -p rollcage --example
//! contact_limits [stack] [drop] [wall] [crowd] [crash]` (all without arguments).
use std::sync::Arc;

use rollcage::batch::Batch;
use rollcage::{scenes, Terrain, Vehicle, VehicleModel, VehicleParams};

/// Car `upper` dropped 0.3 m onto car `lower`'s roof: (largest angular speed (rad/s),
/// largest speed (m/s), how far it moved on the lower car (m)) of the top car over 20 s
/// after 20 s to settle.
fn stack(lower: VehicleParams, upper: VehicleParams, dt: f64) -> (f64, f64, f64) {
    let scenes::Stack {
        batch: mut b,
        lower: a,
        upper: top,
    } = scenes::stack(&lower, &upper);
    b.step(dt, (20.0 / dt) as u32).unwrap();
    let (mut w, mut v) = (0.0f64, 0.0f64);
    let rel = |b: &Batch| b.state(top).unwrap().position_w - b.state(a).unwrap().position_w;
    let r0 = rel(&b);
    for _ in 0..(20.0 / dt) as u32 {
        b.step(dt, 1).unwrap();
        let st = b.state(top).unwrap();
        w = w.max(st.angular_velocity_w.length());
        v = v.max(st.velocity_w.length());
    }
    (w, v, (rel(&b) - r0).length())
}

/// The bench's crowd at 1/(frame_hz substeps) s, controls set every 1/frame_hz s, for
/// 0.63 s: (more than 3 m above ground, tipped, off the terrain or under it).
fn crowd(frame_hz: f64, substeps: u32) -> (usize, usize, usize) {
    let terrain = Arc::new(scenes::bench_hills());
    let n = 16384;
    let mut b = Batch::new(terrain.clone());
    let m = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    for i in 0..n {
        let (x, y, yaw) = scenes::bench_fleet_spawn(i, n);
        b.add_on_ground(m, x, y, yaw, 0.0).unwrap();
    }
    b.set_keep_wheel_vectors(false);
    b.set_vehicle_contact(true);
    // 38 frames at 60 Hz (0.63 s), the same time at other frame rates.
    let frames =
        ((600_000 / (n as u64 * substeps as u64)).clamp(1, 3600) as f64 + 2.0) * frame_hz / 60.0;
    let frames = frames.round() as usize;
    let mut rows = vec![0.0; n * 4];
    for f in 0..frames {
        let t = f as f64 / frame_hz;
        for (i, r) in rows.chunks_exact_mut(4).enumerate() {
            let c = scenes::bench_fleet_controls(i, t);
            r.copy_from_slice(&[c.throttle, c.brake, c.steer, c.handbrake]);
        }
        b.set_controls_rows(&rows).unwrap();
        b.step(1.0 / (frame_hz * substeps as f64), substeps)
            .unwrap();
    }
    let (mut high, mut tipped, mut off) = (0, 0, 0);
    for s in b.states() {
        let p = s.position_w;
        match terrain.height_at(p.x, p.y) {
            Some(h) if (-0.5..3.0).contains(&(p.z - h)) => {}
            Some(h) if p.z - h >= 3.0 => high += 1,
            _ => off += 1,
        }
        if s.up_w().z < 0.5 {
            tipped += 1;
        }
    }
    (high, tipped, off)
}

/// Drops `params` upright from `lift` m above its ride height: the highest the centre of mass
/// rises above the ride height after the first touchdown.
fn drop(params: VehicleParams, lift: f64, dt: f64) -> f64 {
    let flat = Terrain::flat();
    let mut car = Vehicle::new(params).unwrap();
    car.place_on_ground(&flat, 0.0, 0.0, 0.0, 0.0);
    let z_rest = car.state.position_w.z;
    car.place_on_ground(&flat, 0.0, 0.0, 0.0, lift);
    let mut landed = false;
    let mut apex = f64::NEG_INFINITY;
    for _ in 0..(6.0 / dt) as usize {
        car.step(&flat, dt).unwrap();
        let vz = car.state.velocity_w.z;
        if !landed && vz > 0.0 {
            landed = true;
        }
        if landed {
            apex = apex.max(car.state.position_w.z);
            if vz < 0.0 && apex > car.state.position_w.z + 1e-3 {
                break;
            }
        }
    }
    apex - z_rest
}

fn main() {
    let what: Vec<String> = std::env::args().skip(1).collect();
    let all = what.is_empty();
    let has = |k: &str| all || what.iter().any(|w| w == k);
    if has("stack") {
        let presets = [
            ("sedan", VehicleParams::sedan()),
            ("suv", VehicleParams::suv()),
            ("buggy", VehicleParams::buggy()),
        ];
        // The same car on itself, then the heaviest on the lightest and back.
        let pairs = [(0, 0), (1, 1), (2, 2), (2, 1), (1, 2)];
        for (lo, up) in pairs {
            for dt in [1.0 / 30.0, 1.0 / 60.0, 1.0 / 240.0] {
                let (w, v, drift) = stack(presets[lo].1.clone(), presets[up].1.clone(), dt);
                let name = if lo == up {
                    presets[lo].0.to_string()
                } else {
                    format!("{} on {}", presets[up].0, presets[lo].0)
                };
                println!(
                    "stack {name} dt 1/{:.0}: w {w:.2e} rad/s v {v:.2e} m/s drift {drift:.2e} m",
                    1.0 / dt
                );
            }
        }
    }
    if has("drop") {
        for (name, p) in [
            ("sedan", VehicleParams::sedan()),
            ("suv", VehicleParams::suv()),
            ("buggy", VehicleParams::buggy()),
        ] {
            for lift in [2.0, 10.0] {
                let r: Vec<String> = [60.0, 120.0, 240.0, 1000.0, 4000.0]
                    .iter()
                    .map(|hz| format!("1/{hz}: {:.3}", drop(p.clone(), lift, 1.0 / hz)))
                    .collect();
                println!("drop {name} {lift} m: {}", r.join("  "));
            }
        }
    }
    if has("wall") {
        wall();
    }
    if has("crash") {
        crash();
    }
    if has("crowd") {
        for (hz, sub) in [(30.0, 1), (60.0, 1), (60.0, 4)] {
            let (h, t, o) = crowd(hz, sub);
            println!(
                "crowd 1/{}: above 3 m {h}, tipped {t}, off {o}",
                hz as u32 * sub
            );
        }
    }
}

/// 10 m/s into a 1.5 m high, 1 m thick wall: the largest backward speed after, as a
/// fraction of 10 m/s. Then thin walls (5 cm and 20 cm) at 20 and 45 m/s: how far the
/// chassis's front ever got past the near face, and where the car ends.
fn wall() {
    use rollcage::{Primitive, Quat, Surface, Vec3};
    let run = |thickness: f64, v0: f64, dt: f64| {
        let w = Primitive::cuboid(
            Vec3::new(20.0, 0.0, 0.75),
            Vec3::new(0.5 * thickness, 5.0, 0.75),
            Quat::IDENTITY,
            Surface::ASPHALT,
        )
        .unwrap();
        let face = 20.0 - 0.5 * thickness;
        let terrain = Terrain::flat().with_primitive(w);
        let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
        car.place_on_ground(&terrain, 10.0, 0.0, 0.0, 0.0);
        car.state.velocity_w = Vec3::new(v0, 0.0, 0.0);
        let (mut back, mut past) = (0.0f64, f64::MIN);
        for _ in 0..(2.0 / dt) as u32 {
            car.step(&terrain, dt).unwrap();
            back = back.min(car.state.velocity_w.x);
            let s = car.state;
            for p in car.model().chassis_points_b() {
                past = past.max((s.position_w + s.rotation_wb.rotate(*p)).x - face);
            }
        }
        (-back / v0, past, car.state.position_w.x - face)
    };
    for hz in [60.0, 240.0, 1000.0] {
        let (rebound, _, _) = run(1.0, 10.0, 1.0 / hz);
        println!("wall 1/{hz}: rebound {rebound:.3} of the speed");
    }
    for (thickness, v0) in [(0.05, 20.0), (0.05, 45.0), (0.2, 45.0)] {
        for hz in [30.0, 60.0, 240.0] {
            let (_, past, end) = run(thickness, v0, 1.0 / hz);
            println!(
                "wall {thickness} m at {v0} m/s, 1/{hz}: front {past:.3} m past the near face, centre ends {end:.2} m from it"
            );
        }
    }
}

/// A sedan at `v` into a parked one's back or side, from ten starting distances a tenth
/// of the step's travel apart (so the boxes meet at ten depths within a step): how many
/// end with the centres closer than half the touching distance along the path (the car
/// went through, or past the other's middle), and the closest approach over the
/// touching distance.
fn crash() {
    for hz in [30.0, 60.0] {
        let dt = 1.0 / hz;
        for v in [30.0, 45.0, 60.0] {
            for side in [false, true] {
                let (mut through, mut worst) = (0, f64::INFINITY);
                for phase in 0..10 {
                    let scenes::Crash {
                        batch: mut b,
                        moving: a,
                        parked: c,
                        dir,
                        touch,
                    } = scenes::crash(side, v, (phase as f64 + 0.5) / 10.0 * v * dt);
                    let mut closest = f64::INFINITY;
                    for _ in 0..(2.0 / dt) as usize {
                        b.step(dt, 1).unwrap();
                        let (sa, sc) = (b.state(a).unwrap(), b.state(c).unwrap());
                        closest = closest.min((sc.position_w - sa.position_w).dot(dir));
                    }
                    worst = worst.min(closest / touch);
                    through += usize::from(closest < 0.5 * touch);
                }
                let what = if side { "side" } else { "back" };
                println!(
                    "crash 1/{hz} {v} m/s into the {what}: {through}/10 through, closest {worst:.2} of touching"
                );
            }
        }
    }
}
