//! The telemetry rows: the t = 0 row shows the spawn state with the wheel outputs the
//! first step works out on it, so a car resting on its wheels is on the ground there,
//! in the samples, the CSV and the summary alike, with or without vehicle contact.

use rollcage_scenario::run;

fn resting(vehicle_contact: bool) -> String {
    format!(
        "name = \"rest\"\nduration = 0.5\nrecord_hz = 10\nvehicle_contact = {vehicle_contact}\n\
         [terrain.ground.flat]\n\
         [[vehicles]]\n[vehicles.driver.parked]\n\
         [[vehicles]]\n[vehicles.start]\nx = 10.0\n[vehicles.driver.parked]\n"
    )
}

fn csv(result: &run::RunResult) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    run::write_csv(result, &mut out).unwrap();
    String::from_utf8(out)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn the_t_0_row_of_a_car_resting_on_its_wheels_shows_it_on_the_ground_with_its_static_loads() {
    for contact in [false, true] {
        let p = rollcage_scenario::load_str(&resting(contact), "rest.toml", None).unwrap();
        let result = run::run(&p, &mut |_, _| {}).unwrap();
        // Both cars ran, so the loop below checks something.
        assert_eq!((result.vehicles.len(), p.vehicles.len()), (2, 2));
        for (v, pv) in result.vehicles.iter().zip(&p.vehicles) {
            let first = &v.samples[0];
            assert_eq!(first.t, 0.0);
            assert!(
                !first.state.airborne(),
                "contact {contact}: t = 0 is airborne"
            );
            let weight = pv.params.mass * pv.params.gravity_w.length();
            let load: f64 = first.state.wheels.iter().map(|w| w.load).sum();
            assert!(
                first
                    .state
                    .wheels
                    .iter()
                    .all(|w| w.in_contact && w.load > 0.0),
                "contact {contact}: {:?}",
                first.state.wheels
            );
            // Spawned at the static ride height: the springs carry the weight.
            assert!(
                (load - weight).abs() < 0.02 * weight,
                "contact {contact}: loads {load} N against a weight of {weight} N"
            );
            // The pose is still the spawn state's, before any step.
            assert_eq!(first.state.time, 0.0);
            assert_eq!(v.summary.airborne_s, 0.0);
        }
        let rows = csv(&result);
        let col = |name: &str| rows[0].iter().position(|h| h == name).unwrap();
        let row0 = &rows[1];
        assert_eq!(row0[col("t_s")], "0.00000");
        assert_eq!(row0[col("airborne")], "0", "contact {contact}");
        for w in ["fl", "fr", "rl", "rr"] {
            assert_eq!(row0[col(&format!("{w}_contact"))], "1", "contact {contact}");
            let load: f64 = row0[col(&format!("{w}_load_N"))].parse().unwrap();
            assert!(load > 1000.0, "contact {contact}: {w} load {load}");
        }
        // The row's controls are the first step's: the parked driver's brakes.
        assert_eq!(row0[col("brake")], "1.0000", "contact {contact}");
    }
}

#[test]
fn a_car_spawned_in_the_air_is_airborne_in_the_t_0_row() {
    let text = "name = \"drop\"\nduration = 0.2\n[terrain.ground.flat]\n[[vehicles]]\n\
                [vehicles.start]\nlift = 2.0\n[vehicles.driver.coast_down]\n";
    let p = rollcage_scenario::load_str(text, "drop.toml", None).unwrap();
    let result = run::run(&p, &mut |_, _| {}).unwrap();
    let first = &result.vehicles[0].samples[0];
    assert!(first.state.airborne());
    assert!(first.state.wheels.iter().all(|w| w.load == 0.0));
}
