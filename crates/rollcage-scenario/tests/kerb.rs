//! `scenarios/kerb.toml`: two sedans held at 3 m/s onto an 8 cm kerb, on rays and on
//! wheel discs. The ray's front wheels take the kerb's height in the one step their axis
//! passes the edge; the discs' rims meet the edge first and climb it.

use rollcage_scenario::run;
use std::path::Path;

#[test]
fn the_kerb_scenarios_disc_wheels_roll_up_the_kerb_the_rays_jump() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/kerb.toml");
    let p = rollcage_scenario::load_file(&path).unwrap();
    assert_eq!(
        p.record_every, 1,
        "the comparison below needs a row every step"
    );
    let result = run::run(&p, &mut |_, _| {}).unwrap();
    let kerb = 0.08; // the box's top (m)
                     // The largest change of a front wheel's compression from one row (step) to the next,
                     // and how far the car got.
    let jump_and_x = |name: &str| {
        let v = result.vehicles.iter().find(|v| v.name == name).unwrap();
        let jump = v
            .samples
            .windows(2)
            .flat_map(|w| {
                (0..2).map(move |i| {
                    (w[1].state.wheels[i].compression - w[0].state.wheels[i].compression).abs()
                })
            })
            .fold(0.0, f64::max);
        (jump, v.samples.last().unwrap().state.position_w.x)
    };
    let (ray, ray_x) = jump_and_x("rays");
    let (disc, disc_x) = jump_and_x("discs");
    // Both front axles (1.4 m ahead of the centre) passed the edge at x = 10 m.
    assert!(ray_x > 8.6 + 1.0 && disc_x > 8.6 + 1.0, "{ray_x} {disc_x}");
    // The ray: the kerb's height in one step, less the spring's own motion in it.
    assert!(ray > 0.9 * kerb, "the ray's wheel jumped {ray} m");
    // The disc's rim meets the edge at e = sqrt(r^2 - (r - h)^2) ahead of its axis and
    // climbs it with the slope e / (r - h) there, its steepest (0.86 for the sedan's
    // r = 0.33 m): 10.7 mm in a step of v dt = 12.5 mm. A quarter more for the spring's
    // and the body's own motion in that step.
    let r = p.vehicles[1].params.wheel_radius;
    let e = (r * r - (r - kerb) * (r - kerb)).sqrt();
    let steepest = e / (r - kerb) * 3.0 * p.scenario.dt;
    assert!(
        disc < 1.25 * steepest,
        "the disc's wheel jumped {disc} m ({steepest} m from the edge's slope)"
    );
    assert!(disc < kerb / 5.0);
}
