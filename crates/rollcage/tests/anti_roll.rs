//! Anti-roll bars (beyond the paper): they stiffen the body's roll on its springs by
//! their stiffness times the track squared, and change nothing while both wheels of an
//! axle are compressed alike.

mod common;
use common::*;
use rollcage::{Controls, Plane, Terrain, Vec3, VehicleModel, VehicleParams};

/// The sedan with anti-roll bars of `front` and `rear` stiffness (N/m).
fn sedan_with_bars(front: f64, rear: f64) -> VehicleParams {
    VehicleParams {
        anti_roll_stiffness_front: front,
        anti_roll_stiffness_rear: rear,
        ..VehicleParams::sedan()
    }
}

/// Roll stiffness of the body on its springs and bars (N m/rad): `sum Ks y^2` over the
/// wheels plus each bar's stiffness times its axle's track squared.
fn roll_stiffness(p: &VehicleParams) -> f64 {
    let m = &p.wheel_mounts_b;
    let springs: f64 = p
        .suspension_constants()
        .iter()
        .zip(m)
        .map(|((k, _), mount)| k * mount.y * mount.y)
        .sum();
    let front = m[0].y - m[1].y;
    let rear = m[2].y - m[3].y;
    springs + p.anti_roll_stiffness_front * front * front + p.anti_roll_stiffness_rear * rear * rear
}

/// Parks a car of `p` across a slope of `angle` rising to its left, with the brake on,
/// and returns its roll towards the downhill side (rad, measured from the slope's
/// normal) and its centre of mass's height above the slope (m) once settled.
fn roll_across_a_slope(p: VehicleParams, angle: f64) -> (f64, f64) {
    let plane = Plane::slope(angle, std::f64::consts::FRAC_PI_2);
    let terrain = Terrain::plane(plane).unwrap();
    let mut car = rollcage::Vehicle::new(p).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    let brake = Controls {
        brake: 1.0,
        ..Controls::default()
    };
    hold(&mut car, &terrain, brake, 8.0);
    let s = &car.state;
    assert!(s.angular_velocity_w.length() < 1e-6, "still settling");
    let left_w = s.rotation_wb.rotate(Vec3::Y);
    (
        left_w.dot(plane.normal).asin(),
        plane.signed_distance(s.position_w),
    )
}

#[test]
fn a_car_parked_across_a_slope_rolls_as_its_springs_and_bars_roll_stiffness_predicts() {
    // Static balance about the centre of mass, small angles: the slope's pull W sin(a)
    // at the contact patches, h below the centre of mass, against the roll stiffness K
    // less the weight's own overturning W cos(a) h as the contact points swing out:
    // roll = W sin(a) h / (K - W cos(a) h).
    let angle = 10f64.to_radians();
    let mut rolls = Vec::new();
    for (front, rear) in [(0.0, 0.0), (30_000.0, 10_000.0), (0.0, 40_000.0)] {
        let p = sedan_with_bars(front, rear);
        let weight = p.mass * 9.80665;
        let k = roll_stiffness(&p);
        let (roll, h) = roll_across_a_slope(p, angle);
        let expected = weight * angle.sin() * h / (k - weight * angle.cos() * h);
        eprintln!(
            "bars {front}/{rear} N/m: roll {roll:.5} rad, expected {expected:.5} (h {h:.3} m)"
        );
        // 1 %: the closed form is to first order in the roll angle (about 0.02 rad) and
        // takes the contact patches h below the centre of mass, as the mounts nearly are
        // (3 mm above it); it came out within 0.1 %.
        assert!(
            (roll - expected).abs() < 0.01 * expected,
            "bars {front}/{rear}: roll {roll} rad, expected {expected}"
        );
        rolls.push(roll);
    }
    // Bars of 40 000 N/m in all more than halve the sedan's roll (72 kN m/rad of springs).
    assert!(
        rolls[1] < 0.5 * rolls[0] && rolls[2] < 0.5 * rolls[0],
        "{rolls:?}"
    );
}

#[test]
fn anti_roll_bars_change_nothing_for_a_car_parked_on_level_ground() {
    // Left and right wheels of each axle are compressed alike, so the bars twist by
    // nothing: the same state, bit for bit, after the car settles and sits 5 s.
    let flat = Terrain::flat();
    let plain = settled(VehicleParams::sedan(), &flat, 0.0, 0.0, 0.0, 5.0);
    let barred = settled(
        sedan_with_bars(30_000.0, 10_000.0),
        &flat,
        0.0,
        0.0,
        0.0,
        5.0,
    );
    assert_eq!(plain.state.bit_hash(), barred.state.bit_hash());
}

#[test]
fn a_front_bar_leaves_the_outer_front_wheel_more_of_the_load_moved_across_in_a_turn() {
    // In a steady left turn the load moved to the right (outer) wheels is shared by the
    // axles as their roll stiffness: a front bar gives the front axle more of it.
    let flat = Terrain::flat();
    let transfer = |p: VehicleParams| {
        let mut car = settled(p, &flat, 0.0, 0.0, 0.0, 1.0);
        hold(
            &mut car,
            &flat,
            Controls {
                throttle: 0.2,
                steer: 0.15,
                ..Controls::default()
            },
            6.0,
        );
        let w = &car.state.wheels;
        (w[1].load - w[0].load, w[3].load - w[2].load)
    };
    let (front0, rear0) = transfer(VehicleParams::sedan());
    let (front1, rear1) = transfer(sedan_with_bars(40_000.0, 0.0));
    eprintln!(
        "front/rear transfer: no bars {front0:.0}/{rear0:.0} N, front bar {front1:.0}/{rear1:.0} N"
    );
    let share = |f: f64, r: f64| f / (f + r);
    // Without bars the axles share the transfer as their springs' roll stiffness (60/40,
    // the sedan's weight split); with the bar the front takes (0.6 K0 + 40 000 t^2) /
    // (K0 + 40 000 t^2) of it, 0.83 for K0 = 72 kN m/rad. 0.05: the roll's dynamics and
    // the small yaw of the turn's slip are left out.
    let k0 = roll_stiffness(&VehicleParams::sedan());
    let t2 = 1.58f64 * 1.58;
    let front_share = (0.6 * k0 + 40_000.0 * t2) / (k0 + 40_000.0 * t2);
    assert!(
        (share(front0, rear0) - 0.6).abs() < 0.05,
        "{}",
        share(front0, rear0)
    );
    assert!(
        (share(front1, rear1) - front_share).abs() < 0.05,
        "{} vs {front_share}",
        share(front1, rear1)
    );
}

#[test]
fn a_bar_too_stiff_for_the_step_is_reported_in_the_roll_mode() {
    // The roll mode's frequency on springs and bars: sqrt(K / Ixx). A bar of 2e6 N/m puts
    // it at about 97 rad/s, 1.6 x dt at 1/60 s, past the bound of 1.
    let p = sedan_with_bars(2e6, 0.0);
    let omega = (roll_stiffness(&p) / p.inertia_b.rows[0][0]).sqrt();
    let model = VehicleModel::new(p).unwrap();
    let warnings = model.stability_warnings(1.0 / 60.0);
    let roll = warnings
        .iter()
        .find(|w| w.mode == "roll")
        .expect("a roll warning");
    // The same frequency the test works out (the check's damping-dependent bound aside).
    assert!(
        (roll.value - omega / 60.0).abs() < 1e-9 * omega,
        "{roll:?}, omega {omega}"
    );
    assert!(model
        .stability_warnings(roll.max_dt * 0.99)
        .iter()
        .all(|w| w.mode != "roll"));
    // Without the bar the sedan is inside every bound at 1/60 s.
    assert!(VehicleModel::new(VehicleParams::sedan())
        .unwrap()
        .stability_warnings(1.0 / 60.0)
        .is_empty());
}

#[test]
fn a_bar_stiffness_that_is_negative_or_not_a_number_is_refused_by_name() {
    for bad in [-1.0, f64::NAN, f64::INFINITY, 2e8] {
        let e = sedan_with_bars(0.0, bad).validate().unwrap_err();
        assert_eq!(e.field, "anti_roll_stiffness_rear", "{bad}");
        let e = sedan_with_bars(bad, 0.0).validate().unwrap_err();
        assert_eq!(e.field, "anti_roll_stiffness_front", "{bad}");
    }
}
