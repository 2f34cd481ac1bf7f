//! Measured limits of the model, for docs/reliability.md: the steepest slope a braked
//! car holds, the speed up to which driving over hills keeps every chassis point out of
//! the ground and the wheels on it, and where a heightfield's grid ends. The measuring
//! runs are ignored tests (`cargo test --release -p rollcage --test limits -- --ignored
//! --nocapture` prints the tables); the quick checks below pin the documented figures.

use rollcage::{scenes, Controls, Terrain, Vehicle, VehicleParams};

/// Creep (m) of a sedan parked with full brake on a plane of `deg` degrees, over 10 s
/// after 2 s to settle, at 1/120 s; None when it slid away (more than 1 m).
fn creep_on_slope(params: VehicleParams, deg: f64) -> Option<f64> {
    let terrain = scenes::slope(deg.to_radians()).unwrap();
    let mut car = Vehicle::new(params).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.05);
    car.set_controls(Controls {
        brake: 1.0,
        handbrake: 1.0,
        ..Controls::default()
    })
    .unwrap();
    car.step_n(&terrain, 1.0 / 120.0, 240).unwrap();
    let start = car.state.position_w;
    car.step_n(&terrain, 1.0 / 120.0, 1200).unwrap();
    let d = (car.state.position_w - start).length();
    (d < 1.0 && car.state.tilt() < 1.0).then_some(d)
}

/// Deepest chassis-point penetration (m) and share of steps with all four wheels
/// touching, driving straight at `speed` (m/s) over the benchmark hills for 6 s.
fn hills_at_speed(speed: f64, dt: f64) -> (f64, f64, bool) {
    let terrain = scenes::bench_hills();
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, -200.0, 3.0, 0.0, 0.0);
    car.state.velocity_w = car.state.heading_w() * speed;
    car.set_controls(Controls::throttle(1.0)).unwrap();
    let (mut deepest, mut four, mut n) = (0.0f64, 0usize, 0usize);
    let steps = (6.0 / dt) as usize;
    for _ in 0..steps {
        car.step(&terrain, dt).unwrap();
        let s = car.state;
        if !s.is_finite() {
            return (f64::NAN, 0.0, false);
        }
        if s.position_w.x > 250.0 {
            break;
        }
        for p in car.model().chassis_points_b() {
            if let Some(pen) = terrain.penetration(s.position_w + s.rotation_wb.rotate(*p)) {
                deepest = deepest.max(pen.depth);
            }
        }
        four += s.wheels.iter().all(|w| w.in_contact) as usize;
        n += 1;
    }
    let upright = car.state.tilt() < 0.5;
    (deepest, four as f64 / n.max(1) as f64, upright)
}

#[test]
#[ignore = "measurement: prints the table for docs/reliability.md"]
fn measure_the_steepest_slope_a_braked_car_holds() {
    for (name, p) in [
        ("sedan", VehicleParams::sedan()),
        ("suv", VehicleParams::suv()),
        ("buggy", VehicleParams::buggy()),
    ] {
        let mut row = format!("{name:6}");
        for deg in [15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0] {
            row += &match creep_on_slope(p.clone(), deg) {
                Some(d) => format!(" {deg}deg: {d:.1e} m |"),
                None => format!(" {deg}deg: slides |"),
            };
        }
        println!("{row}");
    }
}

#[test]
#[ignore = "measurement: prints the table for docs/reliability.md"]
fn measure_how_fast_a_car_can_cross_hills() {
    for dt in [1.0 / 60.0, 1.0 / 240.0] {
        for speed in [10.0, 20.0, 30.0, 40.0, 60.0, 80.0, 100.0] {
            let (deep, four, upright) = hills_at_speed(speed, dt);
            println!(
                "dt 1/{:.0} s, {speed:5.0} m/s: deepest chassis point {deep:.3} m, all wheels down {:.0} % of steps, upright at the end: {upright}",
                1.0 / dt,
                100.0 * four
            );
        }
    }
}

#[test]
fn a_braked_sedan_holds_a_30_degree_slope() {
    let d = creep_on_slope(VehicleParams::sedan(), 30.0).expect("holds");
    assert!(d < 1e-3, "crept {d} m in 10 s");
}

#[test]
fn past_the_heightfield_edge_there_is_no_ground_and_the_car_falls() {
    let terrain: Terrain = scenes::hills(32, 60.0, 0.5);
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, 20.0, 0.0, 0.0, 0.0);
    car.state.velocity_w = car.state.heading_w() * 15.0;
    car.step_n(&terrain, 1.0 / 120.0, 240).unwrap();
    assert!(terrain.sample(car.state.position_w.x, 0.0).is_none());
    assert!(
        car.state.position_w.z < -3.0,
        "fell: z {}",
        car.state.position_w.z
    );
}
