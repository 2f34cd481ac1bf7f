//! Thread scaling of `Batch::step`: the benchmark fleet on the hills, dt 1/240, controls
//! set every call as `make bench` does, 1 thread against 2, medians of 7 interleaved
//! runs of 600 000 vehicle-steps. `cargo run --release -p rollcage --example
//! thread_scaling -- N STEPS_PER_CALL` (defaults 1024 and 4); docs/performance.md quotes
//! it to separate the per-call fork-join cost from the step's own scaling.
use rollcage::{scenes, Batch, VehicleModel, VehicleParams};
use std::sync::Arc;
use std::time::Instant;
fn run(
    terrain: &Arc<rollcage::Terrain>,
    n: usize,
    threads: usize,
    frames: usize,
    per_call: u32,
) -> f64 {
    let mut b = Batch::new(terrain.clone());
    b.set_threads(threads).unwrap();
    let m = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    for i in 0..n {
        let (x, y, yaw) = scenes::bench_fleet_spawn(i, n);
        b.add_on_ground(m, x, y, yaw, 0.0).unwrap();
    }
    let mut rows = vec![0.0; n * 4];
    let t0 = Instant::now();
    for f in 0..frames {
        let t = f as f64 / 60.0;
        for (i, r) in rows.chunks_exact_mut(4).enumerate() {
            let c = scenes::bench_fleet_controls(i, t);
            r.copy_from_slice(&[c.throttle, c.brake, c.steer, c.handbrake]);
        }
        b.set_controls_rows(&rows).unwrap();
        b.step(1.0 / 240.0, per_call).unwrap();
    }
    (n * frames * per_call as usize) as f64 / t0.elapsed().as_secs_f64() / 1e6
}
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1024);
    let terrain = Arc::new(scenes::bench_hills());
    let per_call: u32 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(4);
    let frames = 600_000 / (n * per_call as usize);
    let (mut a, mut b) = (vec![], vec![]);
    for _ in 0..7 {
        a.push(run(&terrain, n, 1, frames, per_call));
        b.push(run(&terrain, n, 2, frames, per_call));
    }
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    println!(
        "N={n} steps/call={per_call}: 1 thread {:.3} M/s, 2 threads {:.3} M/s, scaling {:.2}x",
        a[3],
        b[3],
        b[3] / a[3]
    );
}
