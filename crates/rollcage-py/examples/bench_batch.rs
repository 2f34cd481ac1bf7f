//! The Rust-side floor of `make bench-python`: the Drive task's physics alone, no Python.
//!
//! 1024 sedans on the Drive terrain (`scenes::hills(129, 256 m, 3 m)`), spawned at
//! pseudo-random places within +-40 m, random constant-per-frame controls set as (N, 4)
//! rows each frame, one frame = 1/60 s as 1 step of 1/60 s (and 4 of 1/240 s). Prints
//! the median env-steps/s (vehicle-frames per second) over 5 runs of 300 frames, for 1
//! thread and for all cores; then what reading state fields back costs per car
//! (`Batch::copy_fields`, one thread, median of 5 runs of 200 reads).

use std::sync::Arc;
use std::time::Instant;

use rollcage::{scenes, Batch, Field, VehicleModel, VehicleParams};

const N: usize = 1024;
const FRAMES: usize = 300;
const RUNS: usize = 5;

/// xorshift64*: a dependency-free deterministic stream in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The Drive task's batch: N sedans spawned on its terrain, nothing stepped.
fn fleet(threads: usize, rng: &mut Rng) -> Batch {
    let terrain = Arc::new(scenes::hills(129, 256.0, 3.0));
    let mut batch = Batch::new(terrain);
    batch.set_threads(threads).expect("threads");
    let m = batch
        .add_model(VehicleModel::new(VehicleParams::sedan()).expect("sedan"))
        .expect("model");
    for _ in 0..N {
        let (x, y, yaw) = (
            80.0 * rng.next() - 40.0,
            80.0 * rng.next() - 40.0,
            std::f64::consts::TAU * rng.next(),
        );
        batch.add_on_ground(m, x, y, yaw, 0.0).expect("spawn");
    }
    batch
}

fn run(threads: usize, substeps: u32) -> f64 {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut batch = fleet(threads, &mut rng);
    let controls: Vec<Vec<f64>> = (0..FRAMES)
        .map(|_| {
            (0..N)
                .flat_map(|_| [rng.next(), 0.2 * rng.next(), 2.0 * rng.next() - 1.0, 0.0])
                .collect()
        })
        .collect();
    let dt = 1.0 / 60.0 / substeps as f64;
    let start = Instant::now();
    for c in &controls {
        batch.set_controls_rows(c).expect("controls");
        batch.step(dt, substeps).expect("step");
    }
    (N * FRAMES) as f64 / start.elapsed().as_secs_f64()
}

/// Nanoseconds per car of reading `fields` of every car (one thread).
fn read_cost(batch: &Batch, fields: &[Field]) -> f64 {
    const READS: usize = 200;
    let w: usize = fields.iter().map(|f| f.width()).sum();
    let mut out = vec![0.0; N * w];
    let start = Instant::now();
    for _ in 0..READS {
        batch.copy_fields(fields, &mut out).expect("read");
        std::hint::black_box(&mut out);
    }
    start.elapsed().as_secs_f64() / (READS * N) as f64 * 1e9
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("rust batch (no Python), N = {N}, {FRAMES} frames of 1/60 s, median of {RUNS} runs:");
    for substeps in [1, 4] {
        for threads in [1, cores] {
            let rates: Vec<f64> = (0..RUNS).map(|_| run(threads, substeps)).collect();
            println!(
                "  substeps {substeps} (dt 1/{}), threads {threads}: {:.3} M env-steps/s  [min {:.3}, max {:.3}]",
                60 * substeps,
                median(rates.clone()) / 1e6,
                rates.iter().copied().fold(f64::INFINITY, f64::min) / 1e6,
                rates.iter().copied().fold(0.0, f64::max) / 1e6,
            );
        }
    }
    let mut batch = fleet(1, &mut Rng(0x9e37_79b9_7f4a_7c15));
    batch.step(1.0 / 240.0, 240).expect("step"); // one second of driving off the spawn
    println!("reading fields back, N = {N}, one thread, ns per car (median of {RUNS} runs):");
    for (name, fields) in [
        ("position_w", &[Field::Position][..]),
        ("velocity_b", &[Field::VelocityBody][..]),
        ("every field", &Field::ALL[..]),
    ] {
        let ns: Vec<f64> = (0..RUNS).map(|_| read_cost(&batch, fields)).collect();
        println!("  {name}: {:.1} ns", median(ns));
    }
}
