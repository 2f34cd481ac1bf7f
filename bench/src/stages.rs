//! Where the time of one rollcage step goes: each stage that costs more than a few
//! dozen flops is re-run in isolation through rollcage's public API on the same states
//! the full step sees, and timed; the rest of the step (forces, integration, wheel spin)
//! is the full step minus those stages. Every stage is timed over the same set of 256
//! car states taken from a fleet after 5 s of driving on the hills, so the terrain
//! queries hit the same cells.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

use rollcage::{Terrain, Vec3, Vehicle, VehicleModel, VehicleState};

#[derive(Clone, Debug)]
pub struct StageReport {
    pub full_step_ns: f64,
    /// (stage name, ns per vehicle-step, analytic flops per vehicle-step)
    pub stages: Vec<(String, f64, u32)>,
}

fn time_per_state(states: &[VehicleState], reps: usize, mut f: impl FnMut(&VehicleState)) -> f64 {
    let start = Instant::now();
    for _ in 0..reps {
        for s in states {
            f(black_box(s));
        }
    }
    start.elapsed().as_secs_f64() * 1e9 / (reps * states.len()) as f64
}

pub fn measure(terrain: &Arc<Terrain>, steps: usize) -> StageReport {
    let dt = 1.0 / 240.0;
    let mut fleet = crate::rollcage_fleet(terrain, 256, 1);
    for f in 0..300 {
        let rows: Vec<f64> = (0..256)
            .flat_map(|i| {
                let c = rollcage::scenes::bench_fleet_controls(i, f as f64 / 60.0);
                [c.throttle, c.brake, c.steer, c.handbrake]
            })
            .collect();
        fleet.set_controls_rows(&rows).unwrap();
        fleet.step(dt, 4).unwrap();
    }
    let states: Vec<VehicleState> = fleet.states().collect::<Vec<_>>();
    let model = VehicleModel::new(crate::sedan()).unwrap();
    let p = model.params().clone();
    let reps = (steps / states.len()).max(1);

    // Full step: the same states stepped once each, from the snapshot every time (so the
    // cost is that of these states, not of states that drift away).
    let mut car = Vehicle::from_model(model.clone());
    car.set_controls(rollcage::scenes::bench_fleet_controls(0, 5.0))
        .unwrap();
    let full = time_per_state(&states, reps, |s| {
        car.state = *s;
        car.step(terrain, dt).unwrap();
        black_box(&car.state);
    });

    // Pose: quaternion to matrix and the world inverse inertia R I^-1 R^T.
    let inv_inertia_b = p.inertia_b.inverse().unwrap();
    let pose = time_per_state(&states, reps, |s| {
        let r = s.rotation_wb.to_mat3();
        black_box(inv_inertia_b.rotated_by(&r));
    });

    // Stage 1: four suspension casts.
    let cast = p.suspension_rest_length + p.wheel_radius;
    let casts = time_per_state(&states, reps, |s| {
        let r = s.rotation_wb.to_mat3();
        let down = -r.mul_vec(Vec3::Z);
        for m in p.wheel_mounts_b {
            let mount = s.position_w + r.mul_vec(m);
            black_box(terrain.raycast(mount, down, cast));
        }
    });

    // Stage 5: the chassis points' terrain queries (the step skips points above
    // terrain.top()).
    let points = *model.chassis_points_b();
    let mut queried = 0u64;
    let chassis = time_per_state(&states, reps, |s| {
        let r = s.rotation_wb.to_mat3();
        for pb in points {
            let pw = s.position_w + r.mul_vec(pb);
            if pw.z > terrain.top() {
                continue;
            }
            queried += 1;
            black_box(terrain.penetration(pw));
        }
    });
    let queried = queried as f64 / (reps * states.len()) as f64;

    // The same with the step's early-out: points above the terrain's bound under the
    // box's footprint are not queried (crates/rollcage/src/chassis_contact.rs).
    let mut queried_fast = 0u64;
    let chassis_fast = time_per_state(&states, reps, |s| {
        let r = s.rotation_wb.to_mat3();
        let pts = points.map(|pb| s.position_w + r.mul_vec(pb));
        let (mut lo, mut hi) = (pts[0], pts[0]);
        for p in &pts[1..] {
            lo = Vec3::new(lo.x.min(p.x), lo.y.min(p.y), lo.z.min(p.z));
            hi = Vec3::new(hi.x.max(p.x), hi.y.max(p.y), hi.z.max(p.z));
        }
        let bound = terrain
            .max_height_in(lo.x, lo.y, hi.x, hi.y)
            .min(terrain.top())
            + 1e-3;
        for pw in pts {
            if pw.z > bound {
                continue;
            }
            queried_fast += 1;
            black_box(terrain.penetration(pw));
        }
    });
    let queried_fast = queried_fast as f64 / (reps * states.len()) as f64;

    let rest = full - pose - casts - chassis_fast;
    // Flops per stage, counted by hand from the code (adds, multiplies, divides and
    // square roots; libm sin/cos/atan2 counted as 20 each); see docs/performance.md.
    StageReport {
        full_step_ns: full,
        stages: vec![
            ("pose: quat to matrix, R I^-1 R^T".into(), pose, 120),
            ("1: four suspension casts (heightfield)".into(), casts, 700),
            (
                format!(
                    "5: chassis contact with the footprint bound, {queried_fast:.1} of 20 \
                     points queried (without the bound: {queried:.1} points, {chassis:.0} ns)"
                ),
                chassis_fast,
                (20.0 * 18.0 + 30.0 + queried_fast * 30.0) as u32,
            ),
            (
                "2-4, 6-7: suspension and tyre forces, gravity, air, integrate, wheel spin".into(),
                rest,
                1600,
            ),
        ],
    }
}
