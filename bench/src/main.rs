//! Side-by-side benchmark: rollcage's `Batch` against rapier3d's
//! `DynamicRayCastVehicleController` on the same scene, in the same process, interleaved.
//!
//! Scene: `rollcage::scenes::bench_hills()` (256 x 256 samples over 512 m x 512 m,
//! about +-2 m); rapier gets the very same samples as a `HeightField` collider. Cars: the
//! 1500 kg sedan, 4 wheels, spawned by `scenes::bench_fleet_spawn`, driven by
//! `scenes::bench_fleet_controls` (40 % throttle, gently varying steering), controls
//! updated once per 1/60 s frame in both engines. No car-car contact: rollcage has
//! none; rapier's chassis colliders are in a collision group that only meets the ground.
//!
//! A vehicle-step advances one vehicle by dt; a run of F frames at dt = 1/240 is
//! 4 F steps per vehicle. Every run starts from a fresh spawn and simulates at most
//! 60 s (the fleet stays on the grid that long).
//!
//! Usage: `rollcage-bench [--quick] [--only KEY] [--out DIR]` (writes DIR/latest.json
//! and DIR/latest.md; `--only rollcage_contact`, say, runs that engine's configurations
//! and the ones it is compared with), `rollcage-bench --memory ENGINE N` (child
//! process used for RSS).

mod rapier_scene;
mod report;
mod stages;

use std::sync::Arc;
use std::time::Instant;

use rollcage::batch::Batch;
use rollcage::{scenes, Terrain, VehicleModel, VehicleParams};

/// Which engine and set-up a configuration runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    Rollcage,
    /// Rollcage with compact rows: without the wheels' world vectors
    /// (`Batch::set_keep_wheel_vectors(false)`; the same trajectories).
    RollcageCompact,
    /// Rollcage with the contact between the cars' chassis boxes on
    /// (`Batch::set_vehicle_contact(true)`): beyond the scene, to track its
    /// cost. At N = 1024 the cars spawn 11 m apart and meet more and more as their
    /// circles cross; at N = 16384 they spawn 2.8 m apart, closer than a car's length,
    /// and all touch.
    RollcageContact,
    /// Rollcage on the same hills as a triangle mesh (`TriangleMesh::from_heightfield`:
    /// the same triangles, found through the mesh's grid instead of the heightfield's).
    RollcageMesh,
    /// Rapier, chassis as a rigid body with mass properties but no collider.
    RapierNoCollider,
    /// Rapier, chassis with a cuboid collider that collides with the ground only.
    RapierCuboid,
}

impl Engine {
    pub fn is_rollcage(self) -> bool {
        matches!(
            self,
            Engine::Rollcage
                | Engine::RollcageCompact
                | Engine::RollcageContact
                | Engine::RollcageMesh
        )
    }
    pub fn name(self) -> &'static str {
        match self {
            Engine::Rollcage => "rollcage",
            Engine::RollcageCompact => "rollcage (compact rows)",
            Engine::RollcageContact => "rollcage (vehicle contact on)",
            Engine::RollcageMesh => "rollcage (hills as a mesh)",
            Engine::RapierNoCollider => "rapier (no chassis collider)",
            Engine::RapierCuboid => "rapier (cuboid chassis)",
        }
    }
    pub fn key(self) -> &'static str {
        match self {
            Engine::Rollcage => "rollcage",
            Engine::RollcageCompact => "rollcage_compact",
            Engine::RollcageContact => "rollcage_contact",
            Engine::RollcageMesh => "rollcage_mesh",
            Engine::RapierNoCollider => "rapier_nocollider",
            Engine::RapierCuboid => "rapier_cuboid",
        }
    }
}

/// One benchmark configuration.
#[derive(Clone, Copy, Debug)]
pub struct Config {
    pub engine: Engine,
    pub n: usize,
    /// Steps per 1/60 s frame: 1 (dt = 1/60) or 4 (dt = 1/240).
    pub substeps: u32,
    pub threads: usize,
    /// Frames timed per run.
    pub frames: usize,
}

impl Config {
    pub fn dt(&self) -> f64 {
        1.0 / (60.0 * self.substeps as f64)
    }
    pub fn vehicle_steps(&self) -> u64 {
        self.n as u64 * self.frames as u64 * self.substeps as u64
    }
}

/// What one timed run measured.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub seconds: f64,
    pub sane: Sanity,
}

/// End-of-run checks: every number finite, every car over the grid and near the
/// ground (centre of mass between -0.5 m and 3 m above the terrain below it).
#[derive(Clone, Copy, Debug, Default)]
pub struct Sanity {
    pub vehicles: usize,
    pub non_finite: usize,
    pub off_terrain: usize,
    /// Cars whose body up axis is more than 60 degrees from world up (world z component
    /// below 0.5): on their side or roof, which gentle hills and steering never cause.
    pub tipped: usize,
    pub max_speed: f64,
}

/// One car's end state for [`Sanity::check`]: centre of mass (m, world), speed (m/s),
/// and the world z component of the body's up axis (1 upright, -1 on its roof).
pub struct CarEnd {
    pub position: [f64; 3],
    pub speed: f64,
    pub up_z: f64,
}

impl Sanity {
    pub fn check(terrain: &Terrain, cars: impl Iterator<Item = CarEnd>) -> Sanity {
        let mut s = Sanity::default();
        for c in cars {
            s.vehicles += 1;
            let p = c.position;
            if !(p.iter().all(|v| v.is_finite()) && c.speed.is_finite() && c.up_z.is_finite()) {
                s.non_finite += 1;
                continue;
            }
            s.max_speed = s.max_speed.max(c.speed);
            match terrain.height_at(p[0], p[1]) {
                Some(h) if (-0.5..3.0).contains(&(p[2] - h)) => {}
                _ => s.off_terrain += 1,
            }
            if c.up_z < 0.5 {
                s.tipped += 1;
            }
        }
        s
    }
    pub fn ok(&self) -> bool {
        self.non_finite == 0 && self.off_terrain == 0 && self.tipped == 0 && self.vehicles > 0
    }
}

pub fn sedan() -> VehicleParams {
    VehicleParams::sedan()
}

/// Builds a rollcage batch of `n` cars, spawned as the benchmark does.
pub fn rollcage_fleet(terrain: &Arc<Terrain>, n: usize, threads: usize) -> Batch {
    let mut b = Batch::new(terrain.clone());
    b.set_threads(threads).expect("thread pool");
    fill_rollcage_fleet(&mut b, n);
    b
}

/// Adds the sedan model and `n` cars on the spawn grid to `b`.
fn fill_rollcage_fleet(b: &mut Batch, n: usize) {
    b.reserve(n);
    let m = b
        .add_model(VehicleModel::new(sedan()).expect("valid sedan"))
        .expect("model");
    for i in 0..n {
        let (x, y, yaw) = scenes::bench_fleet_spawn(i, n);
        b.add_on_ground(m, x, y, yaw, 0.0).expect("spawn");
    }
}

/// Sets every car's controls for frame `frame`, as both engines do.
fn rollcage_controls(b: &mut Batch, frame: usize, rows: &mut [f64]) {
    let t = frame as f64 / 60.0;
    for (i, r) in rows.chunks_exact_mut(4).enumerate() {
        let c = scenes::bench_fleet_controls(i, t);
        r.copy_from_slice(&[c.throttle, c.brake, c.steer, c.handbrake]);
    }
    b.set_controls_rows(rows).expect("finite controls");
}

const WARMUP_FRAMES: usize = 2;

fn run_rollcage(terrain: &Arc<Terrain>, c: &Config) -> RunResult {
    let mut b = rollcage_fleet(terrain, c.n, c.threads);
    b.set_keep_wheel_vectors(c.engine == Engine::Rollcage);
    b.set_vehicle_contact(c.engine == Engine::RollcageContact);
    let mut rows = vec![0.0; c.n * 4];
    for f in 0..WARMUP_FRAMES {
        rollcage_controls(&mut b, f, &mut rows);
        b.step(c.dt(), c.substeps).expect("step");
    }
    let start = Instant::now();
    for f in WARMUP_FRAMES..WARMUP_FRAMES + c.frames {
        rollcage_controls(&mut b, f, &mut rows);
        b.step(c.dt(), c.substeps).expect("step");
    }
    let seconds = start.elapsed().as_secs_f64();
    let sane = Sanity::check(
        terrain,
        b.states().map(|s| CarEnd {
            position: s.position_w.to_array(),
            speed: s.speed(),
            up_z: s.up_w().z,
        }),
    );
    RunResult { seconds, sane }
}

fn run(terrain: &Arc<Terrain>, mesh: &Arc<Terrain>, c: &Config) -> RunResult {
    match c.engine {
        Engine::Rollcage | Engine::RollcageCompact | Engine::RollcageContact => {
            run_rollcage(terrain, c)
        }
        Engine::RollcageMesh => run_rollcage(mesh, c),
        Engine::RapierNoCollider | Engine::RapierCuboid => rapier_scene::run(terrain, c),
    }
}

/// Peak RSS (VmHWM) and current RSS of this process (bytes), from /proc.
pub fn rss() -> (u64, u64) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse::<u64>().ok())
            .map_or(0, |kb| kb * 1024)
    };
    (field("VmHWM:"), field("VmRSS:"))
}

/// Child process: builds `n` cars of `engine`, steps 10 frames at 1/240, prints
/// `rss_before rss_after peak_after` in bytes.
fn memory_child(engine: &str, n: usize) {
    let terrain = Arc::new(scenes::bench_hills());
    let engine = match engine {
        "rollcage" => Engine::Rollcage,
        "rollcage_compact" => Engine::RollcageCompact,
        "rapier_nocollider" => Engine::RapierNoCollider,
        _ => Engine::RapierCuboid,
    };
    let c = Config {
        engine,
        n,
        substeps: 4,
        threads: 1,
        frames: 10,
    };
    let (_, before) = rss();
    let (peak, after) = match engine {
        Engine::Rollcage
        | Engine::RollcageCompact
        | Engine::RollcageContact
        | Engine::RollcageMesh => {
            let mut b = Batch::new(terrain.clone());
            b.set_keep_wheel_vectors(engine == Engine::Rollcage);
            fill_rollcage_fleet(&mut b, n);
            let mut rows = vec![0.0; n * 4];
            for f in 0..c.frames {
                rollcage_controls(&mut b, f, &mut rows);
                b.step(c.dt(), c.substeps).expect("step");
            }
            let r = rss();
            std::hint::black_box(&b);
            r
        }
        _ => rapier_scene::run_and_measure_rss(&terrain, &c),
    };
    println!("{before} {after} {peak}");
}

/// Seconds for `threads` threads each running the same arithmetic loop (a dependent
/// chain of multiply-adds over 4 accumulators: no memory traffic, no shared data), so
/// `threads * t(1) / t(threads)` is how well this machine itself scales.
fn control_loop_seconds(threads: usize) -> f64 {
    fn kernel(seed: f64) -> f64 {
        let mut a = [seed, seed + 1.0, seed + 2.0, seed + 3.0];
        for _ in 0..20_000_000u32 {
            for x in a.iter_mut() {
                *x = *x * 0.999_999_9 + 1e-7;
            }
        }
        a.iter().sum()
    }
    let t0 = Instant::now();
    let sum: f64 = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|k| s.spawn(move || kernel(std::hint::black_box(k as f64))))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).sum()
    });
    std::hint::black_box(sum);
    t0.elapsed().as_secs_f64()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("--memory") {
        let n = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1024);
        memory_child(args.get(2).map_or("rollcage", String::as_str), n);
        return;
    }
    let quick = args.iter().any(|a| a == "--quick");
    // The argument after `flag`, if any.
    let value_of = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let out_dir = value_of("--out").unwrap_or_else(|| "results".into());
    let only = value_of("--only");
    let all_threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let terrain = Arc::new(scenes::bench_hills());
    let mesh = match terrain.ground() {
        rollcage::Ground::Heightfield(hf) => Arc::new(Terrain::mesh(
            rollcage::TriangleMesh::from_heightfield(hf).expect("the bench hills mesh"),
        )),
        _ => unreachable!("the bench hills are a heightfield"),
    };

    // Vehicle-steps per timed run, per engine (rapier is ~100x slower); frames are
    // capped at 3600 (60 s simulated) so the fleet stays on the grid.
    let (rc_budget, rp_budget, runs) = if quick {
        (200_000u64, 30_000u64, 3usize)
    } else {
        (600_000u64, 60_000u64, 5usize)
    };
    let ns: &[usize] = if quick {
        &[1, 1024]
    } else {
        &[1, 64, 1024, 16384]
    };
    let mut thread_counts = vec![1];
    if all_threads > 1 {
        thread_counts.push(all_threads);
    }
    let mut configs = Vec::new();
    for &substeps in &[1u32, 4] {
        for &n in ns {
            for engine in [
                Engine::Rollcage,
                Engine::RollcageCompact,
                Engine::RollcageContact,
                Engine::RollcageMesh,
                Engine::RapierNoCollider,
                Engine::RapierCuboid,
            ] {
                for &threads in &thread_counts {
                    if threads > 1 && n < 64 {
                        continue; // one car cannot be split across threads
                    }
                    if matches!(engine, Engine::RollcageCompact | Engine::RollcageContact)
                        && n < 1024
                    {
                        continue; // compact rows are for big fleets; contact needs a crowd
                    }
                    if engine == Engine::RollcageMesh && (n != 1024 || threads > 1) {
                        continue; // the mesh's cost per step, measured once per dt
                    }
                    if only
                        .as_ref()
                        .is_some_and(|k| k != engine.key() && engine != Engine::Rollcage)
                    {
                        continue; // `--only`: that engine and the plain rollcage rows
                    }
                    let budget = if engine.is_rollcage() {
                        rc_budget
                    } else {
                        rp_budget
                    };
                    let frames = (budget / (n as u64 * substeps as u64)).clamp(1, 3600) as usize;
                    configs.push(Config {
                        engine,
                        n,
                        substeps,
                        threads,
                        frames,
                    });
                }
            }
        }
    }
    eprintln!(
        "{} configurations x {runs} interleaved runs on {all_threads} threads",
        configs.len()
    );
    let started = Instant::now();
    let mut results: Vec<Vec<RunResult>> = vec![Vec::new(); configs.len()];
    // Machine control, interleaved with the runs: the scaling of a loop that cannot be
    // limited by anything but the cores (next to rollcage's own in the report).
    let mut control_scaling = Vec::new();
    for r in 0..runs {
        if all_threads > 1 {
            let one = control_loop_seconds(1);
            let all = control_loop_seconds(all_threads);
            control_scaling.push(all_threads as f64 * one / all);
            eprintln!(
                "run {r} control loop: {:.2}x on {all_threads} threads",
                control_scaling.last().unwrap()
            );
        }
        for (c, out) in configs.iter().zip(results.iter_mut()) {
            let res = run(&terrain, &mesh, c);
            eprintln!(
                "run {r} {:<30} N={:<5} dt=1/{:<3} threads={} {:>8.3} M steps/s{}",
                c.engine.name(),
                c.n,
                60 * c.substeps,
                c.threads,
                c.vehicle_steps() as f64 / res.seconds / 1e6,
                if res.sane.ok() { "" } else { "  INSANE" }
            );
            out.push(res);
        }
    }
    let stage_report = stages::measure(&terrain, if quick { 20_000 } else { 200_000 });
    let memory = report::measure_memory(if quick { 1024 } else { 16384 });
    report::write(
        &out_dir,
        &configs,
        &results,
        &stage_report,
        &memory,
        &control_scaling,
        started.elapsed().as_secs_f64(),
        quick,
    );
}
