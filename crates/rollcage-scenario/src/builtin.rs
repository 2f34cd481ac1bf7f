//! The built-in scenarios of `scenarios/`, compiled in so `rollcage list` works from
//! anywhere. Files they reference (heightmaps, meshes) are read from [`SCENARIO_DIR`].

use std::path::PathBuf;

/// The repository's `scenarios/` folder, as it was when this crate was built.
pub const SCENARIO_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");

/// (name, TOML text) of every built-in scenario, in the order `rollcage list` shows.
pub const BUILTIN: &[(&str, &str)] = &[
    ("demo", include_str!("../../../scenarios/demo.toml")),
    ("rollover", include_str!("../../../scenarios/rollover.toml")),
    (
        "parking_slope",
        include_str!("../../../scenarios/parking_slope.toml"),
    ),
    (
        "braking_ice_vs_asphalt",
        include_str!("../../../scenarios/braking_ice_vs_asphalt.toml"),
    ),
    (
        "jacksboro_drive",
        include_str!("../../../scenarios/jacksboro_drive.toml"),
    ),
    (
        "step_steer",
        include_str!("../../../scenarios/step_steer.toml"),
    ),
    ("fishhook", include_str!("../../../scenarios/fishhook.toml")),
    (
        "steady_state_circle",
        include_str!("../../../scenarios/steady_state_circle.toml"),
    ),
    (
        "coast_down",
        include_str!("../../../scenarios/coast_down.toml"),
    ),
    (
        "accelerate_brake",
        include_str!("../../../scenarios/accelerate_brake.toml"),
    ),
    (
        "procedural_hills",
        include_str!("../../../scenarios/procedural_hills.toml"),
    ),
    ("bridge", include_str!("../../../scenarios/bridge.toml")),
    ("kerb", include_str!("../../../scenarios/kerb.toml")),
];

/// The path of built-in scenario `name`'s file.
pub fn path(name: &str) -> Option<PathBuf> {
    BUILTIN
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(n, _)| PathBuf::from(SCENARIO_DIR).join(format!("{n}.toml")))
}
