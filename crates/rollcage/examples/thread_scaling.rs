//! Thread scaling of `Batch::step`: the benchmark fleet on the hills, dt 1/240, controls
//! set every call as `make bench` does. Two batches with the same cars, one on 1 thread
//! and one on 2, are stepped in alternating short blocks of the same frames (so their
//! states stay bit-identical and each pair of blocks does the same work under the same
//! machine conditions); the scaling is the median over 101 pairs of the ratio of the
//! two blocks' times. `cargo run --release -p rollcage --example thread_scaling -- N
//! STEPS_PER_CALL [fixed]` (defaults 1024 and 4); with `fixed` the controls are set once
//! instead of every call, which leaves only `Batch::step` on the calling thread.
//! docs/performance.md quotes it to separate the per-call fork-join cost and the caller's
//! serial work from the step's own scaling.
use rollcage::{batch::Field, scenes, Batch, VehicleModel, VehicleParams};
use std::sync::Arc;
use std::time::Instant;

fn fleet(terrain: &Arc<rollcage::Terrain>, n: usize, threads: usize) -> Batch {
    let mut b = Batch::new(terrain.clone());
    b.set_threads(threads).unwrap();
    let m = b
        .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
        .unwrap();
    for i in 0..n {
        let (x, y, yaw) = scenes::bench_fleet_spawn(i, n);
        b.add_on_ground(m, x, y, yaw, 0.0).unwrap();
    }
    b
}

/// Seconds for `frames` calls of `per_call` steps, from frame `first`; the controls are
/// set before every call unless `fixed`.
fn block(
    b: &mut Batch,
    rows: &mut [f64],
    first: usize,
    frames: usize,
    per_call: u32,
    fixed: bool,
) -> f64 {
    let t0 = Instant::now();
    for f in first..first + frames {
        if !fixed || f == 0 {
            let t = f as f64 / 60.0;
            for (i, r) in rows.chunks_exact_mut(4).enumerate() {
                let c = scenes::bench_fleet_controls(i, t);
                r.copy_from_slice(&[c.throttle, c.brake, c.steer, c.handbrake]);
            }
            b.set_controls_rows(rows).unwrap();
        }
        b.step(1.0 / 240.0, per_call).unwrap();
    }
    t0.elapsed().as_secs_f64()
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let arg = |i: usize, default: usize| {
        std::env::args().nth(i).map_or(default, |s| {
            s.parse().expect("N and STEPS_PER_CALL are integers")
        })
    };
    let (n, per_call) = (arg(1, 1024), arg(2, 4) as u32);
    let fixed = std::env::args().nth(3).is_some_and(|a| a == "fixed");
    let terrain = Arc::new(scenes::bench_hills());
    let (mut one, mut two) = (fleet(&terrain, n, 1), fleet(&terrain, n, 2));
    let frames = (20_000 / (n * per_call as usize)).max(1);
    let steps = (n * frames * per_call as usize) as f64;
    let mut rows = vec![0.0; n * 4];
    let (mut r1, mut r2, mut ratio) = (vec![], vec![], vec![]);
    for pair in 0..101 {
        let t1 = block(&mut one, &mut rows, pair * frames, frames, per_call, fixed);
        let t2 = block(&mut two, &mut rows, pair * frames, frames, per_call, fixed);
        r1.push(steps / t1 / 1e6);
        r2.push(steps / t2 / 1e6);
        ratio.push(t1 / t2);
    }
    // Same work in both: the two batches must have stayed bit-identical.
    let (mut p1, mut p2) = (vec![0.0; n * 3], vec![0.0; n * 3]);
    one.copy_field(Field::Position, &mut p1).unwrap();
    two.copy_field(Field::Position, &mut p2).unwrap();
    assert!(p1.iter().zip(&p2).all(|(a, b)| a.to_bits() == b.to_bits()));
    let (lo, hi) = (
        ratio.iter().copied().fold(f64::INFINITY, f64::min),
        ratio.iter().copied().fold(0.0, f64::max),
    );
    println!(
        "N={n} steps/call={per_call}{}: 1 thread {:.3} M/s, 2 threads {:.3} M/s, scaling {:.2}x [{lo:.2}-{hi:.2}] over 101 block pairs of {frames} calls",
        if fixed { " (controls fixed)" } else { "" },
        median(&mut r1),
        median(&mut r2),
        median(&mut ratio),
    );
}
