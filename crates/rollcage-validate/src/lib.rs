//! # rollcage-validate
//!
//! Runs rollcage on reference manoeuvres and compares the results with references:
//! closed forms of textbook physics ([`closed_form`]) and the trajectories that the
//! Python side (`validation/validate.py`) computes with the CommonRoad vehicle models
//! ([`commonroad`], which only drives rollcage and writes its trajectories).
//!
//! Every check carries its formula, its source and the reason for its tolerance, so the
//! generated `docs/validation.md` can say why each number is what it is. Each check is
//! run with the project's readings and with the paper-literal ones
//! ([`rollcage::ModelReadings::paper`]); only the project's readings must pass.

pub mod closed_form;
pub mod commonroad;

use serde_json::{json, Value};

/// Which reading of the paper a check ran with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// `ModelReadings::default()`: the project's readings.
    Project,
    /// `ModelReadings::paper()`: the paper read literally.
    Paper,
}

impl Variant {
    /// Both variants, project first.
    pub const BOTH: [Variant; 2] = [Variant::Project, Variant::Paper];

    /// Short name used in file names and tables.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Project => "project",
            Variant::Paper => "paper",
        }
    }

    /// The readings of this variant.
    pub fn readings(self) -> rollcage::ModelReadings {
        match self {
            Variant::Project => rollcage::ModelReadings::default(),
            Variant::Paper => rollcage::ModelReadings::paper(),
        }
    }
}

/// How far a measured value may be from its reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tolerance {
    /// `|value - reference| <= f * |reference|`.
    Relative(f64),
    /// `|value - reference| <= a` (in the check's unit).
    Absolute(f64),
    /// `reference - below <= value <= reference + above` (in the check's unit).
    Band {
        /// Allowed shortfall.
        below: f64,
        /// Allowed excess.
        above: f64,
    },
    /// `value > reference` (the reference is a threshold).
    Above,
    /// `value < reference` (the reference is a threshold).
    Below,
}

impl Tolerance {
    /// Whether `value` passes against `reference`.
    pub fn passes(self, reference: f64, value: f64) -> bool {
        if !value.is_finite() {
            return false;
        }
        let e = value - reference;
        match self {
            Tolerance::Relative(f) => e.abs() <= f * reference.abs(),
            Tolerance::Absolute(a) => e.abs() <= a,
            Tolerance::Band { below, above } => e >= -below && e <= above,
            Tolerance::Above => value > reference,
            Tolerance::Below => value < reference,
        }
    }

    /// The tolerance as table text, with the check's unit.
    pub fn describe(self, unit: &str) -> String {
        match self {
            Tolerance::Relative(f) => format!("±{} %", fmt_num(100.0 * f)),
            Tolerance::Absolute(a) => format!("±{} {unit}", fmt_num(a)),
            Tolerance::Band { below, above } => {
                format!("-{} / +{} {unit}", fmt_num(below), fmt_num(above))
            }
            Tolerance::Above => "> reference".into(),
            Tolerance::Below => "< reference".into(),
        }
    }
}

/// A number with about four significant digits, no exponent for everyday magnitudes.
pub fn fmt_num(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if a >= 1000.0 {
        format!("{x:.0}")
    } else if a >= 100.0 {
        format!("{x:.1}")
    } else if a >= 10.0 {
        format!("{x:.2}")
    } else if a >= 0.01 {
        format!("{x:.3}")
    } else {
        format!("{x:.2e}")
    }
}

/// One compared quantity.
#[derive(Clone, Debug)]
pub struct Check {
    /// Stable identifier (`braking.ice.distance`), shared by both variants.
    pub id: String,
    /// Section of the report (`statics`, `braking`, ...).
    pub group: &'static str,
    /// What is compared, in words.
    pub quantity: String,
    /// Unit of `reference` and `value`.
    pub unit: &'static str,
    /// The reference value (or threshold).
    pub reference: f64,
    /// What rollcage produced.
    pub value: f64,
    /// How far `value` may be from `reference`.
    pub tolerance: Tolerance,
    /// Why the tolerance is what it is.
    pub why: &'static str,
}

impl Check {
    /// Whether the check passes.
    pub fn pass(&self) -> bool {
        self.tolerance.passes(self.reference, self.value)
    }

    /// The check as JSON for the report.
    pub fn to_json(&self, variant: Variant) -> Value {
        let err = self.value - self.reference;
        let rel = if self.reference != 0.0 {
            err / self.reference.abs()
        } else {
            f64::NAN
        };
        json!({
            "id": self.id,
            "variant": variant.name(),
            "group": self.group,
            "quantity": self.quantity,
            "unit": self.unit,
            "reference": finite_or_null(self.reference),
            "value": finite_or_null(self.value),
            "error": finite_or_null(err),
            "rel_error": finite_or_null(rel),
            "tolerance": self.tolerance.describe(self.unit),
            "pass": self.pass(),
            "why": self.why,
        })
    }
}

/// `x` as JSON, or null when it is not finite (JSON has no NaN).
pub fn finite_or_null(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

/// A time series for a plot: named columns, one row per sample.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// File stem (`coast_down.project`).
    pub name: String,
    /// Column names.
    pub columns: Vec<&'static str>,
    /// Rows, each as long as `columns`.
    pub rows: Vec<Vec<f64>>,
}

impl Series {
    /// An empty series with these columns.
    pub fn new(name: impl Into<String>, columns: &[&'static str]) -> Series {
        Series {
            name: name.into(),
            columns: columns.to_vec(),
            rows: Vec::new(),
        }
    }

    /// Appends one row.
    pub fn push(&mut self, row: Vec<f64>) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.rows.push(row);
    }

    /// The series as CSV text (header line, then rows).
    pub fn to_csv(&self) -> String {
        let mut out = self.columns.join(",");
        out.push('\n');
        for r in &self.rows {
            let cells: Vec<String> = r.iter().map(|v| format!("{v}")).collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }
}
