//! Which suspension frequencies stay stable at which time steps: drops the sedan from
//! 0.5 m onto the hills and drives for 10 s, for each (frequency, dt) pair, and reports
//! whether the run stayed sane (finite, upright, under 60 m/s). Feeds docs/tuning.md.
//!
//! `cargo run --release -p rollcage --example stability_sweep`

use rollcage::{scenes, Controls, Vehicle, VehicleParams};

fn sane(freq: f64, zeta: f64, dt: f64) -> bool {
    let terrain = scenes::hills(129, 256.0, 2.0);
    let mut params = VehicleParams::sedan();
    params.suspension_frequency_hz = freq;
    params.suspension_damping_ratio = zeta;
    let Ok(mut car) = Vehicle::new(params) else {
        return false;
    };
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.5);
    for k in 0..(10.0 / dt) as usize {
        let t = k as f64 * dt;
        let c = Controls {
            throttle: 0.7,
            steer: 0.3 * (0.5 * t).sin(),
            ..Controls::default()
        };
        car.set_controls(c).unwrap();
        car.step(&terrain, dt).unwrap();
        let s = &car.state;
        if !s.is_finite() || s.speed() > 60.0 || s.tilt() > 1.0 {
            return false;
        }
    }
    true
}

fn main() {
    let dts = [1.0 / 30.0, 1.0 / 60.0, 1.0 / 120.0, 1.0 / 240.0];
    print!("| f (Hz) \\ dt |");
    for dt in dts {
        print!(" 1/{:.0} s |", 1.0 / dt);
    }
    println!();
    println!("|---|---|---|---|---|");
    for freq in [1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0] {
        print!("| {freq} |");
        for dt in dts {
            print!(
                " {} |",
                if sane(freq, 0.35, dt) {
                    "stable"
                } else {
                    "**unstable**"
                }
            );
        }
        println!();
    }
}
