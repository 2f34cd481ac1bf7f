//! Numbers the docs state, checked against what the code does: the crate doc's sedan
//! acceleration, `Controls::throttle`, and the parameter bounds the field docs of
//! `VehicleParams` give for `validate`.

use rollcage::{Controls, Terrain, Vec3, Vehicle, VehicleParams};

#[test]
fn the_sedan_accelerates_from_rest_at_about_3_85_m_s2_as_the_crate_doc_says() {
    let terrain = Terrain::flat();
    let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    let dt = 1.0 / 240.0;
    car.step_n(&terrain, dt, 240).unwrap(); // settle on the springs
    car.set_controls(Controls::throttle(1.0)).unwrap();
    let v0 = car.state.forward_speed();
    car.step_n(&terrain, dt, 240).unwrap();
    let a = car.state.forward_speed() - v0;
    // (0.9 x 0.45 - 0.012) g = 3.854 m/s^2, less a little air drag.
    let p = VehicleParams::sedan();
    let g = p.gravity_w.length();
    let expected = (0.9 * p.tyre_grip * p.drive_force / p.mass) - p.rolling_resistance * g;
    assert!((expected - 3.854).abs() < 0.005, "{expected}");
    eprintln!("measured {a:.3} m/s^2 over the first second");
    assert!((a - 3.85).abs() < 0.05, "measured {a} m/s^2");
}

#[test]
fn controls_throttle_sets_that_throttle_and_nothing_else() {
    assert_eq!(
        Controls::throttle(0.3),
        Controls {
            throttle: 0.3,
            ..Controls::default()
        }
    );
}

/// `validate`'s verdict on the sedan in stiffness mode with `edit` applied.
fn valid(edit: impl Fn(&mut VehicleParams)) -> Result<(), String> {
    let mut p = VehicleParams::sedan();
    p.spring_mode = rollcage::SpringMode::StiffnessAndDamping;
    edit(&mut p);
    p.validate().map_err(|e| e.field)
}

#[test]
fn validate_enforces_the_bounds_the_field_docs_state() {
    // suspension_stiffness: (0, 1e8] N/m; suspension_damping: [0, 1e7] N s/m.
    assert_eq!(valid(|p| p.suspension_stiffness = 1e8), Ok(()));
    assert!(valid(|p| p.suspension_stiffness = 1.001e8).is_err());
    assert!(valid(|p| p.suspension_stiffness = 0.0).is_err());
    assert_eq!(valid(|p| p.suspension_damping = 1e7), Ok(()));
    assert_eq!(valid(|p| p.suspension_damping = 0.0), Ok(()));
    assert!(valid(|p| p.suspension_damping = 1.001e7).is_err());
    // gravity_w: magnitude in [0.1, 100] m/s^2 (0.1 is soft enough for the sag check).
    for (g, ok) in [(0.1, true), (100.0, true), (0.0999, false), (100.1, false)] {
        let r = valid(|p| {
            p.gravity_w = Vec3::new(0.0, 0.0, -g);
            p.suspension_stiffness = 1e8;
        });
        assert_eq!(r.is_ok(), ok, "gravity {g}: {r:?}");
    }
    // inertia_b: radii of gyration sqrt(I / m) in [0.01, 20] m.
    for (r, ok) in [
        (0.0101, true),
        (19.99, true),
        (0.0099, false),
        (20.01, false),
    ] {
        let res = valid(|p| {
            let i = r * r * p.mass;
            p.inertia_b.rows = [[i, 0.0, 0.0], [0.0, i, 0.0], [0.0, 0.0, i]];
        });
        assert_eq!(res.is_ok(), ok, "radius {r}: {res:?}");
        if !ok {
            assert_eq!(res, Err("inertia_b".to_string()));
        }
    }
}
