//! Regression: `readings.cornering_speed_floor` was not validated. The C ABI fuzz test
//! (crates/rollcage-ffi/tests/bad_inputs.rs, issue 7) set it to -1.7e231; eq. (5)
//! squares it, the square overflowed to infinity, the cornering force became
//! inf * 0 = NaN and one step later the whole state was NaN. Validation now keeps it in
//! [0, 50] m/s and names the field. Reading the validation for its neighbours showed
//! `ackermann` (documented [0, 1]) unchecked as well: NaN made every front wheel's steer
//! angle NaN. It is checked now too. A longer fuzz run then found zero gravity: eq. (5)
//! divides the load by g, so an airborne car's cornering force was 0 / 0 = NaN. Gravity
//! must now have a magnitude in [0.1, 100] m/s^2.

use rollcage::{Controls, Terrain, Vehicle, VehicleParams};

#[test]
fn a_huge_or_negative_or_nan_cornering_speed_floor_is_refused_by_name() {
    for bad in [-1.7e231, -1.0, 1e200, f64::NAN, f64::INFINITY] {
        let mut p = VehicleParams::sedan();
        p.readings.cornering_speed_floor = bad;
        let e = Vehicle::new(p).expect_err("refused");
        assert_eq!(e.field, "readings.cornering_speed_floor", "{bad}: {e}");
    }
}

#[test]
fn the_largest_accepted_floor_keeps_a_car_finite() {
    let mut p = VehicleParams::sedan();
    p.readings.cornering_speed_floor = 50.0;
    let terrain = Terrain::flat();
    let mut car = Vehicle::new(p).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    car.set_controls(Controls {
        throttle: 1.0,
        steer: 1.0,
        ..Controls::default()
    })
    .unwrap();
    car.step_n(&terrain, 1.0 / 60.0, 600).unwrap();
    assert!(car.state.is_finite());
}

#[test]
fn an_ackermann_share_outside_zero_to_one_is_refused_by_name() {
    for bad in [f64::NAN, -0.1, 1.5, f64::INFINITY] {
        let mut p = VehicleParams::sedan();
        p.ackermann = bad;
        let e = Vehicle::new(p).expect_err("refused");
        assert_eq!(e.field, "ackermann", "{bad}: {e}");
    }
}

#[test]
fn zero_gravity_is_refused_and_the_weakest_accepted_gravity_flies_finite() {
    let mut p = VehicleParams::buggy();
    p.gravity_w = rollcage::Vec3::ZERO;
    assert_eq!(Vehicle::new(p.clone()).unwrap_err().field, "gravity_w");
    p.gravity_w = rollcage::Vec3::new(0.0, 0.0, -0.1);
    let terrain = Terrain::flat();
    let mut car = Vehicle::new(p).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.5); // starts in the air
    car.set_controls(Controls::throttle(1.0)).unwrap();
    car.step_n(&terrain, 1.0 / 60.0, 120).unwrap();
    assert!(car.state.is_finite());
}
