//! Statistics, memory measurement (child processes) and the JSON / markdown output.

use std::fmt::Write as _;
use std::process::Command;

use crate::stages::StageReport;
use crate::{Config, Engine, RunResult};

#[derive(Clone, Debug)]
pub struct Memory {
    pub n: usize,
    /// (engine key, RSS after minus RSS before building and stepping the fleet, bytes)
    pub rss_delta: Vec<(String, Option<i64>)>,
    pub rollcage_bytes_per_vehicle: usize,
    /// The same without the wheels' world vectors (`Batch::set_keep_wheel_vectors(false)`).
    pub rollcage_compact_bytes_per_vehicle: usize,
    pub state_bytes: usize,
    pub controls_bytes: usize,
}

pub fn measure_memory(n: usize) -> Memory {
    let exe = std::env::current_exe().expect("own path");
    let rss_delta = [
        "rollcage",
        "rollcage_compact",
        "rapier_nocollider",
        "rapier_cuboid",
    ]
    .iter()
    .map(|engine| {
        let out = Command::new(&exe)
            .args(["--memory", engine, &n.to_string()])
            .output()
            .ok();
        let delta = out.and_then(|o| {
            let s = String::from_utf8_lossy(&o.stdout).to_string();
            let v: Vec<i64> = s
                .split_whitespace()
                .filter_map(|x| x.parse().ok())
                .collect();
            (v.len() == 3).then(|| v[1] - v[0])
        });
        (engine.to_string(), delta)
    })
    .collect();
    Memory {
        n,
        rss_delta,
        rollcage_bytes_per_vehicle: rollcage::Batch::bytes_per_vehicle(true),
        rollcage_compact_bytes_per_vehicle: rollcage::Batch::bytes_per_vehicle(false),
        state_bytes: core::mem::size_of::<rollcage::VehicleState>(),
        controls_bytes: core::mem::size_of::<rollcage::Controls>(),
    }
}

#[derive(Clone, Copy, Debug)]
struct Stats {
    median: f64,
    min: f64,
    max: f64,
}

fn stats(mut v: Vec<f64>) -> Stats {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    let median = if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    };
    Stats {
        median,
        min: v[0],
        max: v[v.len() - 1],
    }
}

fn rate_stats(c: &Config, runs: &[RunResult]) -> Stats {
    stats(
        runs.iter()
            .map(|r| c.vehicle_steps() as f64 / r.seconds)
            .collect(),
    )
}

fn shell(cmd: &str) -> String {
    Command::new("sh")
        .args(["-c", cmd])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default()
}

fn json_str(s: &str) -> String {
    format!(
        "\"{}\"",
        s.replace('\\', "\\\\")
            .replace('"', "\\\"")
            .replace('\n', "\\n")
    )
}

#[allow(clippy::too_many_arguments)] // one report, written from every measurement
pub fn write(
    dir: &str,
    configs: &[Config],
    results: &[Vec<RunResult>],
    stages: &StageReport,
    memory: &Memory,
    control_scaling: &[f64],
    wall_s: f64,
    quick: bool,
) {
    let cpu = shell("lscpu | head -20");
    let rustc = shell("rustc --version");
    let rates: Vec<Stats> = configs
        .iter()
        .zip(results)
        .map(|(c, r)| rate_stats(c, r))
        .collect();
    let find = |engine: Engine, n: usize, substeps: u32, threads: usize| {
        configs.iter().position(|c| {
            c.engine == engine && c.n == n && c.substeps == substeps && c.threads == threads
        })
    };

    // JSON.
    let mut j = String::from("{\n");
    let _ = writeln!(j, "  \"quick\": {quick},\n  \"wall_seconds\": {wall_s:.1},");
    let control = (!control_scaling.is_empty()).then(|| stats(control_scaling.to_vec()));
    if let Some(c) = control {
        let _ = writeln!(
            j,
            "  \"control_loop_scaling\": {{\"median\": {:.3}, \"min\": {:.3}, \"max\": {:.3}}},",
            c.median, c.min, c.max
        );
    }
    let _ = writeln!(
        j,
        "  \"rustc\": {},\n  \"lscpu\": {},",
        json_str(&rustc),
        json_str(&cpu)
    );
    j.push_str("  \"configs\": [\n");
    for (k, (c, r)) in configs.iter().zip(results).enumerate() {
        let s = rates[k];
        let sane = r.iter().all(|x| x.sane.ok());
        let max_speed = r.iter().map(|x| x.sane.max_speed).fold(0.0, f64::max);
        let _ = write!(
            j,
            "    {{\"engine\": \"{}\", \"n\": {}, \"dt\": \"1/{}\", \"threads\": {}, \
             \"frames_per_run\": {}, \"vehicle_steps_per_run\": {}, \"runs\": {}, \
             \"median_steps_per_s\": {:.0}, \"min_steps_per_s\": {:.0}, \
             \"max_steps_per_s\": {:.0}, \"sane\": {}, \"max_speed_m_s\": {:.2}, \
             \"non_finite\": {}, \"off_terrain\": {}, \"tipped\": {}}}",
            c.engine.key(),
            c.n,
            60 * c.substeps,
            c.threads,
            c.frames,
            c.vehicle_steps(),
            r.len(),
            s.median,
            s.min,
            s.max,
            sane,
            max_speed,
            r.iter().map(|x| x.sane.non_finite).sum::<usize>(),
            r.iter().map(|x| x.sane.off_terrain).sum::<usize>(),
            r.iter().map(|x| x.sane.tipped).sum::<usize>(),
        );
        j.push_str(if k + 1 < configs.len() { ",\n" } else { "\n" });
    }
    j.push_str("  ],\n  \"stages\": [\n");
    for (k, (name, ns, flops)) in stages.stages.iter().enumerate() {
        let _ = write!(
            j,
            "    {{\"stage\": {}, \"ns\": {ns:.1}, \"flops\": {flops}}}",
            json_str(name)
        );
        j.push_str(if k + 1 < stages.stages.len() {
            ",\n"
        } else {
            "\n"
        });
    }
    let _ = writeln!(
        j,
        "  ],\n  \"full_step_ns\": {:.1},\n  \"memory\": {{\"n\": {}, \"rollcage_bytes_per_vehicle\": {}, \
         \"rollcage_compact_bytes_per_vehicle\": {}, \"vehicle_state_bytes\": {}, \"controls_bytes\": {}, \"rss_delta_bytes\": {{{}}}}}\n}}",
        stages.full_step_ns,
        memory.n,
        memory.rollcage_bytes_per_vehicle,
        memory.rollcage_compact_bytes_per_vehicle,
        memory.state_bytes,
        memory.controls_bytes,
        memory
            .rss_delta
            .iter()
            .map(|(k, v)| format!("\"{k}\": {}", v.map_or("null".into(), |v| v.to_string())))
            .collect::<Vec<_>>()
            .join(", ")
    );

    // Markdown.
    let mut m = String::new();
    let _ = writeln!(
        m,
        "# Benchmark: rollcage vs rapier3d 0.36 `DynamicRayCastVehicleController`\n"
    );
    let _ = writeln!(
        m,
        "Written by `make bench{}` (`bench/`, {wall_s:.0} s wall). {rustc}. Scene: \
         `scenes::bench_hills()` (256x256 over 512 m, +-2 m), 1500 kg sedans, 40 % throttle, \
         steering `0.3 + 0.05 sin(1.5 t + i)`, controls set every 1/60 s frame. \
         Vehicle-steps/s = vehicles x steps of dt / wall time; median [min-max] over \
         {} interleaved runs, each from a fresh spawn. rapier: f32, `parallel` feature, \
         its pipeline run inside a rayon pool of the stated size; its per-car \
         `update_vehicle` calls are sequential (the API takes the body set mutably).\n",
        if quick { "-quick" } else { "" },
        results.first().map_or(0, |r| r.len())
    );
    let _ = writeln!(
        m,
        "| dt | N | threads | rollcage M steps/s | rapier no-collider M steps/s | rapier cuboid M steps/s | ratio vs no-collider | ratio vs cuboid | steps/run (rc / rapier) | sane |"
    );
    let _ = writeln!(m, "|---|---|---|---|---|---|---|---|---|---|");
    let fmt = |s: Stats| {
        format!(
            "{:.3} [{:.3}-{:.3}]",
            s.median / 1e6,
            s.min / 1e6,
            s.max / 1e6
        )
    };
    let mut ns: Vec<usize> = configs.iter().map(|c| c.n).collect();
    ns.dedup();
    ns.sort();
    ns.dedup();
    let mut threads: Vec<usize> = configs.iter().map(|c| c.threads).collect();
    threads.sort();
    threads.dedup();
    for substeps in [1u32, 4] {
        for &n in &ns {
            for &t in &threads {
                let (Some(a), b, c) = (
                    find(Engine::Rollcage, n, substeps, t),
                    find(Engine::RapierNoCollider, n, substeps, t),
                    find(Engine::RapierCuboid, n, substeps, t),
                ) else {
                    continue;
                };
                let ratio = |x: Option<usize>| {
                    x.map_or("-".into(), |x| {
                        format!("{:.0}x", rates[a].median / rates[x].median)
                    })
                };
                let sane = [Some(a), b, c]
                    .iter()
                    .flatten()
                    .all(|&k| results[k].iter().all(|r| r.sane.ok()));
                let _ = writeln!(
                    m,
                    "| 1/{} | {n} | {t} | {} | {} | {} | {} | {} | {} / {} | {} |",
                    60 * substeps,
                    fmt(rates[a]),
                    b.map_or("-".into(), |b| fmt(rates[b])),
                    c.map_or("-".into(), |c| fmt(rates[c])),
                    ratio(b),
                    ratio(c),
                    configs[a].vehicle_steps(),
                    b.map_or(0, |b| configs[b].vehicle_steps()),
                    if sane { "yes" } else { "**NO**" }
                );
            }
        }
    }
    // Scaling.
    let _ = writeln!(m, "\n## Thread scaling (rollcage, median)\n");
    let _ = writeln!(
        m,
        "| dt | N | 1 thread | {} threads | speed-up |",
        threads.last().unwrap_or(&1)
    );
    let _ = writeln!(m, "|---|---|---|---|---|");
    let tmax = *threads.last().unwrap_or(&1);
    for substeps in [1u32, 4] {
        for &n in &ns {
            if let (Some(a), Some(b)) = (
                find(Engine::Rollcage, n, substeps, 1),
                find(Engine::Rollcage, n, substeps, tmax),
            ) {
                if tmax > 1 {
                    let _ = writeln!(
                        m,
                        "| 1/{} | {n} | {:.3} M | {:.3} M | {:.2}x |",
                        60 * substeps,
                        rates[a].median / 1e6,
                        rates[b].median / 1e6,
                        rates[b].median / rates[a].median
                    );
                }
            }
        }
    }
    if let Some(c) = control {
        let _ = writeln!(
            m,
            "\nMachine control: an arithmetic loop with no memory traffic and nothing shared \
             (`control_loop_seconds` in bench/src/main.rs) runs {:.2}x [{:.2}-{:.2}] as fast \
             on {tmax} threads as on 1, measured between the runs: the most any code can \
             scale here.",
            c.median, c.min, c.max
        );
    }
    // Rows of `other` beside plain rollcage in the same runs, for every dt, N and
    // thread count both have.
    let beside = |m: &mut String, other: Engine| {
        for substeps in [1u32, 4] {
            for &n in &ns {
                for &t in &threads {
                    if let (Some(a), Some(b)) = (
                        find(Engine::Rollcage, n, substeps, t),
                        find(other, n, substeps, t),
                    ) {
                        let _ = writeln!(
                            m,
                            "| 1/{} | {n} | {t} | {} | {} | {:.2}x |",
                            60 * substeps,
                            fmt(rates[a]),
                            fmt(rates[b]),
                            rates[b].median / rates[a].median
                        );
                    }
                }
            }
        }
    };
    // Compact rows.
    let _ = writeln!(
        m,
        "\n## Compact rows (rollcage without the wheels' world vectors, median)\n\n\
         The same fleet and controls with `Batch::set_keep_wheel_vectors(false)`: the same \
         trajectories, 476 B per vehicle instead of 796.\n\n\
         | dt | N | threads | whole states | compact rows | compact / whole |\n|---|---|---|---|---|---|"
    );
    beside(&mut m, Engine::RollcageCompact);
    // Vehicle contact.
    let _ = writeln!(
        m,
        "\n## Vehicle contact (rollcage, median)\n\n\
         The same fleet and controls with `Batch::set_vehicle_contact(true)`, beyond the \
         issue's scene. At N = 1024 the cars spawn 11 m apart: none touch for the first \
         4 s, which is all of a full run at dt = 1/240 (146 frames), then more and more \
         as their circles cross (about 17 % of them per step over a full run at \
         dt = 1/60, 585 frames, and over 40 % by its end). At N = 16384 they spawn 2.8 m \
         apart, closer than a car's length, and all of them touch from the start.\n\n\
         | dt | N | threads | contact off | contact on | on / off |\n|---|---|---|---|---|---|"
    );
    beside(&mut m, Engine::RollcageContact);
    // The same hills as a triangle mesh.
    let _ = writeln!(
        m,
        "\n## The hills as a triangle mesh (rollcage, median)\n\n\
         The same fleet, controls and triangles through `Terrain::mesh` \
         (`TriangleMesh::from_heightfield`), the ground found through the mesh's grid \
         instead of the heightfield's cells.\n\n\
         | dt | N | threads | heightfield | mesh | mesh / heightfield | mesh / rapier (cuboid) |\n|---|---|---|---|---|---|---|"
    );
    for substeps in [1u32, 4] {
        for &n in &ns {
            if let (Some(a), Some(b), Some(r)) = (
                find(Engine::Rollcage, n, substeps, 1),
                find(Engine::RollcageMesh, n, substeps, 1),
                find(Engine::RapierCuboid, n, substeps, 1),
            ) {
                let _ = writeln!(
                    m,
                    "| 1/{} | {n} | 1 | {} | {} | {:.2}x | {:.1}x |",
                    60 * substeps,
                    fmt(rates[a]),
                    fmt(rates[b]),
                    rates[b].median / rates[a].median,
                    rates[b].median / rates[r].median
                );
            }
        }
    }
    // Latency.
    if let Some(a) = find(Engine::Rollcage, 1, 4, 1) {
        let _ = writeln!(
            m,
            "\nOne 1/60 s frame of one car at dt = 1/240 (4 steps): {:.2} us (median rate).",
            4.0e6 / rates[a].median
        );
    }
    if let Some(a) = find(Engine::Rollcage, 1, 1, 1) {
        let _ = writeln!(
            m,
            "One 1/60 s frame of one car at dt = 1/60 (1 step): {:.2} us.",
            1.0e6 / rates[a].median
        );
    }
    // Stages.
    let _ = writeln!(
        m,
        "\n## Where the time goes (one rollcage step, 1 thread, dt = 1/240)\n"
    );
    let _ = writeln!(
        m,
        "Full step: {:.0} ns ({:.2} M steps/s). Stages re-run in isolation on the same 256 \
         states (bench/src/stages.rs); flops counted by hand from the code (libm \
         sin/cos/atan2 as 20 each).\n",
        stages.full_step_ns,
        1e3 / stages.full_step_ns
    );
    let _ = writeln!(m, "| stage | ns | share | flops (est.) | GFLOP/s |");
    let _ = writeln!(m, "|---|---|---|---|---|");
    let mut total_flops = 0;
    for (name, ns, flops) in &stages.stages {
        total_flops += flops;
        let _ = writeln!(
            m,
            "| {name} | {ns:.0} | {:.0} % | {flops} | {:.2} |",
            100.0 * ns / stages.full_step_ns,
            *flops as f64 / ns
        );
    }
    let _ = writeln!(
        m,
        "| **total** | {:.0} | 100 % | {total_flops} | {:.2} |",
        stages.full_step_ns,
        total_flops as f64 / stages.full_step_ns
    );
    // Memory.
    let _ = writeln!(m, "\n## Memory per vehicle (N = {})\n", memory.n);
    let _ = writeln!(
        m,
        "rollcage stores {} B per vehicle in the batch (the {} B VehicleState, Controls {} B, model \
         index and id tables), {} B with compact rows (`rollcage_compact`: \
         `Batch::set_keep_wheel_vectors(false)`, a 416 B row without the wheels' world vectors, \
         same trajectories); the shared model and terrain are not per vehicle. RSS delta = \
         resident set after building and stepping N cars minus before (child process, \
         `/proc/self/status`), divided by N; it includes the benchmark's own 32 B per vehicle \
         of control rows:\n",
        memory.rollcage_bytes_per_vehicle,
        memory.state_bytes,
        memory.controls_bytes,
        memory.rollcage_compact_bytes_per_vehicle
    );
    let _ = writeln!(m, "| engine | RSS delta / vehicle |");
    let _ = writeln!(m, "|---|---|");
    for (k, v) in &memory.rss_delta {
        let _ = writeln!(
            m,
            "| {k} | {} |",
            v.map_or("n/a".into(), |v| format!(
                "{:.0} B",
                v as f64 / memory.n as f64
            ))
        );
    }
    let _ = writeln!(m, "\n## Machine\n\n```\n{cpu}\n```");

    std::fs::create_dir_all(dir).expect("results dir");
    std::fs::write(format!("{dir}/latest.json"), j).expect("write json");
    std::fs::write(format!("{dir}/latest.md"), &m).expect("write md");
    println!("{m}");
}
