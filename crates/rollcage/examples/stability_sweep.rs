//! Which suspension frequencies stay stable at which time steps. For each (frequency,
//! damping ratio, dt) the sedan is dropped from 0.5 m onto hills and driven: the
//! original drive (10 s, throttle 0.7, steering 0.3 sin(0.5 t)) and 96 weaving drives of
//! 20 s (steering amplitude 0.3, 0.5, 0.7 or 1 times sin(w t) with w 0.5, 1, 2 or 3
//! rad/s, throttle 0.5, 0.7 or 1, on two hill scenes). A drive fails when the car is
//! not finite, tilts past 1 rad (57 degrees) or passes 60 m/s; a drive that leaves its
//! hills ends there and counts as sane. Each cell also says whether
//! `stability_warnings(dt)` has a suspension warning. Feeds docs/tuning.md.
//!
//! `cargo run --release -p rollcage --example stability_sweep`

use rollcage::{scenes, Controls, Terrain, Vehicle, VehicleParams};

/// One drive: steering amplitude and rate (rad/s), throttle, length (s).
#[derive(Clone, Copy)]
struct Drive {
    amplitude: f64,
    rate: f64,
    throttle: f64,
    seconds: f64,
}

/// Whether the drive stayed sane (finite, upright, under 60 m/s).
fn sane(terrain: &Terrain, half: f64, freq: f64, zeta: f64, dt: f64, d: Drive) -> bool {
    let mut params = VehicleParams::sedan();
    params.suspension_frequency_hz = freq;
    params.suspension_damping_ratio = zeta;
    let Ok(mut car) = Vehicle::new(params) else {
        return false;
    };
    car.place_on_ground(terrain, 0.0, 0.0, 0.0, 0.5);
    for k in 0..(d.seconds / dt).round() as usize {
        let t = k as f64 * dt;
        let c = Controls {
            throttle: d.throttle,
            steer: d.amplitude * (d.rate * t).sin(),
            ..Controls::default()
        };
        car.set_controls(c).unwrap();
        car.step(terrain, dt).unwrap();
        let s = &car.state;
        if !s.is_finite() || s.speed() > 60.0 || s.tilt() > 1.0 {
            return false;
        }
        if s.position_w.x.abs() > half || s.position_w.y.abs() > half {
            return true;
        }
    }
    true
}

/// The table cell for one setting: how many drives failed, and the warning.
fn cell(scenes: &[(Terrain, f64)], freq: f64, zeta: f64, dt: f64) -> String {
    let original = Drive {
        amplitude: 0.3,
        rate: 0.5,
        throttle: 0.7,
        seconds: 10.0,
    };
    let mut drives = vec![(0, original)];
    for amplitude in [0.3, 0.5, 0.7, 1.0] {
        for rate in [0.5, 1.0, 2.0, 3.0] {
            for throttle in [0.5, 0.7, 1.0] {
                for s in 0..scenes.len() {
                    let seconds = 20.0;
                    drives.push((
                        s,
                        Drive {
                            amplitude,
                            rate,
                            throttle,
                            seconds,
                        },
                    ));
                }
            }
        }
    }
    let failed = drives
        .iter()
        .filter(|(s, d)| !sane(&scenes[*s].0, scenes[*s].1, freq, zeta, dt, *d))
        .count();
    let mut params = VehicleParams::sedan();
    params.suspension_frequency_hz = freq;
    params.suspension_damping_ratio = zeta;
    let warns = Vehicle::new(params)
        .map(|c| {
            c.stability_warnings(dt)
                .iter()
                .any(|w| w.element == "suspension")
        })
        .unwrap_or(false);
    let verdict = if failed == 0 {
        "stable".to_string()
    } else {
        format!("**{failed}/{} failed**", drives.len())
    };
    if warns {
        format!("{verdict}, warns")
    } else {
        verdict
    }
}

fn main() {
    // The original drive's hills (256 m square) first, then the bench's (512 m); the
    // half-widths keep a drive 10 m inside its grid.
    let scenes = [
        (scenes::hills(129, 256.0, 2.0), 118.0),
        (scenes::bench_hills(), 246.0),
    ];
    let dts = [
        1.0 / 30.0,
        1.0 / 60.0,
        1.0 / 120.0,
        1.0 / 240.0,
        1.0 / 1000.0,
    ];
    let freqs = [1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 7.0, 8.0, 9.0, 10.0];
    println!("Damping ratio 0.35:\n");
    print!("| f (Hz) \\ dt |");
    for dt in dts {
        print!(" 1/{:.0} s |", 1.0 / dt);
    }
    println!();
    println!("|---|---|---|---|---|---|");
    for freq in freqs {
        print!("| {freq} |");
        for dt in dts {
            print!(" {} |", cell(&scenes, freq, 0.35, dt));
        }
        println!();
    }
    let zetas = [0.2, 0.35, 0.6, 1.0];
    println!("\nAt 1/60 s:\n");
    print!("| f (Hz) \\ damping ratio |");
    for z in zetas {
        print!(" {z} |");
    }
    println!();
    println!("|---|---|---|---|---|");
    for freq in [3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0] {
        print!("| {freq} |");
        for z in zetas {
            print!(" {} |", cell(&scenes, freq, z, 1.0 / 60.0));
        }
        println!();
    }
}
