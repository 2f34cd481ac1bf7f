//! # rollcage-scenario
//!
//! Scenario files for rollcage: parse a TOML scenario ([`spec::Scenario`]), build its
//! terrain and vehicles ([`load_file`], [`Prepared`]), drive them with open-loop
//! schedules or closed-loop manoeuvre drivers ([`driver`]), and record telemetry and a
//! summary ([`run`]). The `rollcage` binary (crate `rollcage-cli`) is a thin face over
//! this crate; the Python bindings can reuse it.
//!
//! Goals, in order: **clear errors** (every bad file gets one message with file, line,
//! column and the expected form, never a panic), **honest manoeuvres** (each driver
//! follows the test procedure it is named after, as far as a closed-form car allows),
//! **no I/O in the core** (all file reading lives here).
//!
//! ```
//! let text = r#"
//! name = "brake"
//! duration = 4.0
//! [terrain.ground.flat]
//! [[vehicles]]
//! preset = "sedan"
//! [vehicles.driver.braking]
//! speed = 10.0
//! at = 0.5
//! "#;
//! let prepared = rollcage_scenario::load_str(text, "brake.toml", None).unwrap();
//! let result = rollcage_scenario::run::run(&prepared, &mut |_, _| {}).unwrap();
//! let s = &result.vehicles[0].summary;
//! // 10 m/s on asphalt (mu 0.9): about v^2 / (2 mu g) = 5.7 m.
//! assert!(s.stopping_distance_m.unwrap() > 4.0 && s.stopping_distance_m.unwrap() < 8.0);
//! ```

#![warn(missing_docs)]
// `!(x > 0.0)` is the NaN-rejecting form of a range check, used on purpose in validation.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::nonminimal_bool)]

mod assemble;
pub mod builtin;
pub mod driver;
pub mod heightmap;
pub mod obj;
pub mod replay;
pub mod run;
pub mod spec;

use std::path::{Path, PathBuf};

pub use assemble::{
    terrain_from_obj, Prepared, PreparedVehicle, MAX_REPLAY_BYTES, MAX_TELEMETRY_BYTES,
};

/// A scenario that cannot be used, with where and why.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// The file as the user named it.
    pub file: String,
    /// 1-based line and column of the offending text, where known.
    pub location: Option<(usize, usize)>,
    /// Dotted path of the field (e.g. `vehicles[0].set.mass`), where known.
    pub field: Option<String>,
    /// What is wrong and what is expected.
    pub message: String,
}

impl std::fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some((l, c)) = self.location {
            write!(f, ":{l}:{c}")?;
        }
        write!(f, ": ")?;
        if let Some(field) = &self.field {
            write!(f, "`{field}`: ")?;
        }
        write!(f, "{} (reference: docs/scenarios.md)", self.message)
    }
}

impl std::error::Error for ScenarioError {}

/// 1-based (line, column) of byte `offset` in `text`.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text.as_bytes()[..offset];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let line_start = before
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |p| p + 1);
    let column = String::from_utf8_lossy(&before[line_start..])
        .chars()
        .count()
        + 1;
    (line, column)
}

/// Parses a scenario's TOML text without building anything. `file` names it in errors.
pub fn parse_str(text: &str, file: &str) -> Result<spec::Scenario, ScenarioError> {
    toml::from_str::<spec::Scenario>(text).map_err(|e| {
        let location = e.span().map(|s| line_col(text, s.start));
        let message = e.message().trim().replace('\n', " ");
        ScenarioError {
            file: file.to_string(),
            location,
            field: None,
            message,
        }
    })
}

/// Parses and builds a scenario from its text. Relative file paths inside it resolve
/// against `base_dir` (the current directory when `None`).
pub fn load_str(
    text: &str,
    file: &str,
    base_dir: Option<&Path>,
) -> Result<Prepared, ScenarioError> {
    let scenario = parse_str(text, file)?;
    let base = base_dir.map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    assemble::prepare(scenario, &base).map_err(|e| e.into_scenario_error(text, file))
}

/// Reads, parses and builds a scenario file. Paths inside resolve against its folder.
pub fn load_file(path: &Path) -> Result<Prepared, ScenarioError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| ScenarioError {
        file: file.clone(),
        location: None,
        field: None,
        message: format!("cannot read the file: {e}"),
    })?;
    let text = String::from_utf8(bytes).map_err(|e| ScenarioError {
        file: file.clone(),
        location: Some(line_col(
            &String::from_utf8_lossy(&e.as_bytes()[..e.utf8_error().valid_up_to()]),
            usize::MAX,
        )),
        field: None,
        message: "the file is not UTF-8 text".into(),
    })?;
    let base = path.parent().unwrap_or(Path::new("."));
    load_str(&text, &file, Some(base))
}

/// The JSON schema of scenario files, made from [`spec::Scenario`]'s types.
pub fn json_schema() -> String {
    let schema = schemars::schema_for!(spec::Scenario);
    serde_json::to_string_pretty(&schema).unwrap_or_default() + "\n"
}
