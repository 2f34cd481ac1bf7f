//! Ramp jumps: a ballistic flight the controls cannot change, and a clean landing.

mod common;
use common::*;
use rollcage::{scenes, Controls, Vec3, Vehicle, VehicleParams, VehicleState};

const RAMP_LENGTH: f64 = 10.0;
const RAMP_HEIGHT: f64 = 1.5;

/// Runs the sedan at 20 m/s off a 10 m x 1.5 m ramp; `in_air` picks the controls used
/// while airborne. Returns the states of every step, from the run-up onwards.
fn jump(params: VehicleParams, in_air: Controls) -> Vec<VehicleState> {
    let terrain = scenes::ramp_jump(RAMP_LENGTH, RAMP_HEIGHT);
    let mut car = Vehicle::new(params).unwrap();
    car.place_on_ground(&terrain, -30.0, 0.0, 0.0, 0.0);
    car.state.velocity_w = Vec3::new(20.0, 0.0, 0.0);
    let mut states = Vec::new();
    for _ in 0..(6.0 / DT) as usize {
        let c = if car.state.airborne() && car.state.position_w.x > 0.0 {
            in_air
        } else {
            // Hold 20 m/s on the run-up, then coast.
            Controls::throttle(if car.state.forward_speed() < 20.0 {
                0.5
            } else {
                0.0
            })
        };
        car.set_controls(c).unwrap();
        car.step(&terrain, DT).unwrap();
        states.push(car.state);
    }
    states
}

/// Index range of the first airborne phase.
fn flight(states: &[VehicleState]) -> std::ops::Range<usize> {
    let start = states
        .iter()
        .position(|s| s.airborne())
        .expect("the car takes off");
    let len = states[start..]
        .iter()
        .position(|s| !s.airborne())
        .expect("the car lands");
    start..start + len
}

#[test]
fn the_airborne_phase_follows_the_ballistic_parabola() {
    let mut params = VehicleParams::sedan();
    params.drag_constant = 0.0; // pure ballistics
    let g = params.gravity_w.length();
    let states = jump(params, Controls::default());
    let f = flight(&states);
    let airtime = (f.end - f.start) as f64 * DT;
    eprintln!("airborne for {airtime:.3} s");
    assert!(
        airtime > 0.5,
        "a 1.5 m ramp at 20 m/s flies for over half a second: {airtime}"
    );
    let s0 = states[f.start];
    for s in &states[f.clone()] {
        let t = s.time - s0.time;
        let z = s0.position_w.z + s0.velocity_w.z * t - 0.5 * g * t * t;
        let x = s0.position_w.x + s0.velocity_w.x * t;
        // Semi-implicit Euler lags the exact parabola by g dt t / 2 (under 1.5 cm here);
        // horizontally the flight is exact up to rounding.
        assert!(
            (s.position_w.z - z).abs() <= 0.5 * g * DT * t + 1e-9,
            "z {} vs {z} at {t}",
            s.position_w.z
        );
        assert!(
            (s.position_w.x - x).abs() < 1e-9,
            "x {} vs {x}",
            s.position_w.x
        );
    }
}

#[test]
fn controls_do_nothing_in_the_air() {
    let params = VehicleParams::sedan();
    let coasting = jump(params.clone(), Controls::default());
    let flailing = jump(
        params,
        Controls {
            throttle: 1.0,
            brake: 1.0,
            steer: -1.0,
            handbrake: 1.0,
            reverse: true,
        },
    );
    let f = flight(&coasting);
    assert_eq!(
        f,
        flight(&flailing),
        "the flights start and end on the same step"
    );
    for k in f {
        let (a, b) = (&coasting[k], &flailing[k]);
        // Only gravity and drag act in the air: the bodies move bit for bit alike.
        assert_eq!(a.position_w, b.position_w);
        assert_eq!(a.rotation_wb, b.rotation_wb);
        assert_eq!(a.velocity_w, b.velocity_w);
    }
}

#[test]
fn a_jumping_car_lands_without_sinking_into_the_ground_and_drives_on() {
    let params = VehicleParams::sedan();
    let states = jump(params.clone(), Controls::default());
    let f = flight(&states);
    let model = rollcage::VehicleModel::new(params).unwrap();
    let mut deepest: f64 = 0.0;
    for s in &states[f.end..] {
        for p in model.chassis_points_b() {
            let z = (s.position_w + s.rotation_wb.rotate(*p)).z;
            deepest = deepest.min(z);
        }
        // The CoM never drops below the wheel radius above the (flat) landing ground.
        assert!(s.position_w.z > 0.3, "CoM at {} m", s.position_w.z);
    }
    eprintln!("deepest chassis point after landing: {deepest:.4} m");
    // The chassis may touch down on landing (bump stop and body springs), but by no
    // more than 5 cm: no tunnelling.
    assert!(deepest > -0.05, "chassis sank {deepest} m into the ground");
    let last = states.last().unwrap();
    assert!(
        last.forward_speed() > 10.0,
        "drives on at {} m/s",
        last.forward_speed()
    );
    assert!(last.tilt() < 0.1, "upright, tilt {}", last.tilt());
    assert!(
        last.wheels.iter().all(|w| w.in_contact),
        "all four wheels down"
    );
}
