//! `make tour`: drives the default car (and the SUV for the rollover) over the built-in
//! scenes and prints what happened in each.

use rollcage::{scenes, Controls, Terrain, Vehicle, VehicleParams};

const DT: f64 = 1.0 / 240.0;

struct Summary {
    distance: f64,
    max_speed: f64,
    max_tilt_deg: f64,
    airborne: f64,
    final_speed: f64,
}

/// Drives `car` on `terrain` for `seconds` with `controls(t, car)` deciding each step.
fn drive(
    car: &mut Vehicle,
    terrain: &Terrain,
    seconds: f64,
    mut controls: impl FnMut(f64, &Vehicle) -> Controls,
) -> Summary {
    let start = car.state.position_w;
    let mut s = Summary {
        distance: 0.0,
        max_speed: 0.0,
        max_tilt_deg: 0.0,
        airborne: 0.0,
        final_speed: 0.0,
    };
    let steps = (seconds / DT) as usize;
    let mut prev = start;
    for k in 0..steps {
        let c = controls(k as f64 * DT, car);
        car.set_controls(c).expect("controls are finite");
        car.step(terrain, DT).expect("valid step");
        let st = &car.state;
        s.distance += (st.position_w - prev).length();
        prev = st.position_w;
        s.max_speed = s.max_speed.max(st.speed());
        s.max_tilt_deg = s.max_tilt_deg.max(st.tilt().to_degrees());
        if st.airborne() {
            s.airborne += DT;
        }
    }
    s.final_speed = car.state.speed();
    s
}

fn report(name: &str, what: &str, s: &Summary) {
    println!(
        "{name:<22} {what:<44} {:>8.1} m {:>7.1} km/h {:>6.1} deg {:>6.2} s {:>7.2} m/s",
        s.distance,
        s.max_speed * 3.6,
        s.max_tilt_deg,
        s.airborne,
        s.final_speed
    );
}

fn main() {
    println!(
        "{:<22} {:<44} {:>10} {:>12} {:>10} {:>8} {:>11}",
        "scene", "manoeuvre", "distance", "max speed", "max tilt", "airtime", "end speed"
    );
    let sedan = VehicleParams::sedan();

    // 1. Accelerate from rest for 8 s on flat asphalt, then brake to a stop.
    let flat = Terrain::flat();
    let mut car = Vehicle::new(sedan.clone()).unwrap();
    car.place_on_ground(&flat, 0.0, 0.0, 0.0, 0.0);
    let s = drive(&mut car, &flat, 14.0, |t, _| Controls {
        throttle: if t < 8.0 { 1.0 } else { 0.0 },
        brake: if t >= 8.0 { 1.0 } else { 0.0 },
        ..Controls::default()
    });
    report("flat asphalt", "full throttle 8 s, then full brake", &s);

    // 2. Climb the demo scene's 15 degree slope, stop on it and park with the brake.
    let demo = scenes::demo();
    let mut car = Vehicle::new(sedan.clone()).unwrap();
    car.place_on_ground(&demo, -80.0, 0.0, core::f64::consts::FRAC_PI_2, 0.0);
    let s = drive(&mut car, &demo, 16.0, |t, v| Controls {
        throttle: if t < 6.0 { 0.6 } else { 0.0 },
        brake: if t >= 6.0 || v.state.position_w.y > 40.0 {
            1.0
        } else {
            0.0
        },
        ..Controls::default()
    });
    report(
        "demo: 15 deg slope",
        "climb, then brake and park on the slope",
        &s,
    );

    // 3. The jump ramp: 20 m/s at the ramp's foot.
    let mut car = Vehicle::new(sedan.clone()).unwrap();
    car.place_on_ground(&demo, -40.0, -10.0, 0.0, 0.0);
    let s = drive(&mut car, &demo, 8.0, |_, v| Controls {
        throttle: if v.state.forward_speed() < 20.0 {
            1.0
        } else {
            0.0
        },
        ..Controls::default()
    });
    report("demo: ramp", "run up to 72 km/h, jump, land, drive on", &s);

    // 4. Brake on the ice patch versus asphalt from 8 m/s.
    for (name, x, y) in [
        ("demo: ice patch", -59.0, -40.0),
        ("demo: asphalt", -59.0, 0.0),
    ] {
        let mut car = Vehicle::new(sedan.clone()).unwrap();
        car.place_on_ground(&demo, x, y, 0.0, 0.0);
        car.state.velocity_w = rollcage::Vec3::new(8.0, 0.0, 0.0);
        let s = drive(&mut car, &demo, 12.0, |_, _| Controls {
            brake: 1.0,
            ..Controls::default()
        });
        report(name, "full brake from 29 km/h", &s);
    }

    // 5. A lap of the hills.
    let hills = scenes::bench_hills();
    let mut car = Vehicle::new(sedan.clone()).unwrap();
    car.place_on_ground(&hills, 0.0, 0.0, 0.0, 0.0);
    let s = drive(&mut car, &hills, 30.0, |t, v| Controls {
        throttle: if v.state.forward_speed() < 15.0 {
            0.7
        } else {
            0.0
        },
        steer: 0.25 * (0.2 * t).sin(),
        ..Controls::default()
    });
    report("hills", "15 m/s, weaving for 30 s", &s);

    // 6. The SUV rolls in a sharp turn on high friction; the sedan slides instead.
    let grippy = Terrain::flat()
        .with_surface(rollcage::Surface {
            name: "dry_concrete",
            friction: 1.0,
        })
        .expect("Kf 1 is in range");
    for (name, params) in [
        ("suv rollover", VehicleParams::suv()),
        ("sedan, same turn", sedan),
    ] {
        let mut car = Vehicle::new(params).unwrap();
        car.place_on_ground(&grippy, 0.0, 0.0, 0.0, 0.0);
        car.state.velocity_w = rollcage::Vec3::new(25.0, 0.0, 0.0);
        let s = drive(&mut car, &grippy, 8.0, |t, _| Controls {
            steer: if t > 0.5 { 1.0 } else { 0.0 },
            ..Controls::default()
        });
        report(name, "90 km/h, full steer on mu = 1.0", &s);
    }
}
