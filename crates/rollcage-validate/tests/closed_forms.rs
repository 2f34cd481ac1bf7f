//! The quick validation subset: every closed-form reference of docs/validation.md holds
//! for the project's readings, and the checks are able to fail (the paper's literal
//! readings, which lack the friction limit R5, fail the friction-bound ones).

use rollcage_validate::{closed_form, Variant};

#[test]
fn every_closed_form_reference_holds_for_the_project_readings() {
    let outcome = closed_form::run(Variant::Project);
    assert!(
        outcome.checks.len() >= 25,
        "{} checks",
        outcome.checks.len()
    );
    let failed: Vec<String> = outcome
        .checks
        .iter()
        .filter(|c| !c.pass())
        .map(|c| format!("{}: reference {} got {}", c.id, c.reference, c.value))
        .collect();
    assert!(failed.is_empty(), "failed: {failed:#?}");
}

#[test]
fn the_paper_literal_readings_break_the_friction_bounded_references() {
    let outcome = closed_form::run(Variant::Paper);
    let pass = |id: &str| {
        outcome
            .checks
            .iter()
            .find(|c| c.id == id)
            .unwrap_or_else(|| panic!("no check {id}"))
            .pass()
    };
    // Without R5 the brake force is not capped by grip: the car stops on ice in a
    // fraction of v^2 / (2 mu g), and the skidpad exceeds mu g.
    assert!(!pass("braking.ice.distance"));
    assert!(!pass("skidpad.asphalt.max_ay"));
    // What R5 does not touch still holds: statics, free fall, road load.
    assert!(pass("statics.load.front") && pass("drop.touchdown_time") && pass("coast.time"));
}
