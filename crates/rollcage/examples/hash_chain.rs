//! A hash chain over 108 runs (the 6 scenes of `scenes::NAMES` x 3 presets x 6 sets of
//! controls and readings, 10 s each at 1/240 s, every step's full state hashed): a check
//! that an optimisation changed no bit anywhere, beyond the six goldens. Run it on the old and the new code
//! and `diff` the outputs (docs/performance.md).
use rollcage::state::StateHasher;
use rollcage::{scenes, Controls, ModelReadings, Vehicle, VehicleParams};

fn main() {
    let mut total = StateHasher::default();
    let presets = [
        VehicleParams::sedan(),
        VehicleParams::suv(),
        VehicleParams::buggy(),
    ];
    for name in scenes::NAMES {
        let terrain = scenes::by_name(name).expect("a built-in scene");
        for (pi, preset) in presets.iter().enumerate() {
            for k in 0..6 {
                let mut params = preset.clone();
                if k == 5 {
                    params.readings = ModelReadings::paper();
                }
                let mut car = Vehicle::new(params).expect("a preset is valid");
                let (x, y, yaw) = (3.0 * k as f64 - 5.0, 2.0 * pi as f64, 0.3 * k as f64);
                car.place_on_ground(&terrain, x, y, yaw, 0.0);
                let mut h = StateHasher::default();
                for s in 0..2400 {
                    let t = s as f64 / 240.0;
                    let c = Controls {
                        throttle: if k % 2 == 0 { 1.0 } else { 0.4 },
                        brake: if t > 6.0 && k == 3 { 1.0 } else { 0.0 },
                        steer: rollcage::math::sin(0.7 * t + k as f64)
                            * if k == 4 { 1.0 } else { 0.4 },
                        handbrake: if k == 2 && t > 7.0 { 1.0 } else { 0.0 },
                        ..Default::default()
                    };
                    car.set_controls(c).expect("finite controls");
                    car.step(&terrain, 1.0 / 240.0).expect("a valid step");
                    car.state.hash_into(&mut h);
                }
                println!(
                    "{name} preset {pi} set {k}: {:016x} (chassis contacts at the end: {})",
                    h.finish(),
                    car.state.chassis_contacts
                );
                total.u64(h.finish());
            }
        }
    }
    println!("all: {:016x}", total.finish());
}
