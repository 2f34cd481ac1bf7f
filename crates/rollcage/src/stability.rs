//! Time-step stability check: the model's springs are explicit, so each has a largest
//! step it tolerates. [`VehicleModel::stability_warnings`] says which parameters are too
//! stiff for a given step, instead of letting a simulation explode.

use crate::model::VehicleModel;
use crate::params::BUMP_STOP_STIFFNESS_RATIO;

/// A spring or damper too stiff for the chosen step.
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityWarning {
    /// Which element: `"suspension"`, `"suspension damping"`, `"bump stop"` or
    /// `"chassis contact"`.
    pub element: &'static str,
    /// The dimensionless product that is too large (omega dt, or c dt / m).
    pub value: f64,
    /// The bound it exceeds.
    pub limit: f64,
    /// The largest step that would satisfy the bound (s).
    pub max_dt: f64,
}

impl core::fmt::Display for StabilityWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "{} too stiff for this step: {:.2} > {:.2}; use dt <= {:.5} s or soften it",
            self.element, self.value, self.limit, self.max_dt
        )
    }
}

/// Semi-implicit Euler keeps an undamped oscillator stable for omega dt < 2; the project
/// asks for margin on the springs that are always active.
const SUSPENSION_LIMIT: f64 = 1.0;
/// Damping rate times dt: explicit damping over-corrects above 1.
const DAMPING_LIMIT: f64 = 1.0;
/// Springs that act only in brief contacts may run closer to the bound.
const CONTACT_LIMIT: f64 = 2.0;

impl VehicleModel {
    /// Checks the model's springs against step `dt` (s); empty when every one is within
    /// its bound. The bounds: suspension `omega dt <= 1` and its damping
    /// `2 zeta omega dt <= 1`; bump stop and chassis contact `omega dt <= 2`.
    pub fn stability_warnings(&self, dt: f64) -> Vec<StabilityWarning> {
        let mut out = Vec::new();
        let masses = self.params().corner_masses();
        let mut check = |element, omega: f64, limit: f64| {
            let value = omega * dt;
            if !(value <= limit) {
                out.push(StabilityWarning {
                    element,
                    value,
                    limit,
                    max_dt: limit / omega,
                });
            }
        };
        let mut worst_omega: f64 = 0.0;
        let mut worst_rate: f64 = 0.0;
        for (i, &m) in masses.iter().enumerate() {
            worst_omega = worst_omega.max(crate::math::sqrt(self.spring[i] / m));
            worst_rate = worst_rate.max(self.damper[i] / m);
        }
        check("suspension", worst_omega, SUSPENSION_LIMIT);
        check("suspension damping", worst_rate, DAMPING_LIMIT);
        check(
            "bump stop",
            worst_omega * crate::math::sqrt(1.0 + BUMP_STOP_STIFFNESS_RATIO),
            CONTACT_LIMIT,
        );
        // Up to 8 points of one face share the weight: twice the 4-point stiffness.
        let omega_c = crate::math::sqrt(8.0 * self.chassis_spring * self.inv_mass);
        check("chassis contact", omega_c, CONTACT_LIMIT);
        out
    }
}

#[cfg(test)]
mod tests {
    use crate::{VehicleModel, VehicleParams};

    #[test]
    fn default_presets_are_stable_at_60_hz() {
        for name in VehicleParams::PRESETS {
            let m = VehicleModel::new(VehicleParams::preset(name).unwrap()).unwrap();
            assert!(m.stability_warnings(1.0 / 60.0).is_empty(), "{name}");
        }
    }

    #[test]
    fn a_stiff_suspension_at_a_long_step_is_flagged_with_the_step_that_would_work() {
        let mut p = VehicleParams::sedan();
        p.suspension_frequency_hz = 8.0;
        let m = VehicleModel::new(p).unwrap();
        let w = m.stability_warnings(1.0 / 30.0);
        let s = w
            .iter()
            .find(|w| w.element == "suspension")
            .expect("flagged");
        // omega = 2 pi 8 = 50.3 rad/s: omega dt = 1.68 > 1, max dt = 1 / 50.3 s.
        assert!((s.value - 2.0 * core::f64::consts::PI * 8.0 / 30.0).abs() < 1e-9);
        assert!((s.max_dt - 1.0 / (2.0 * core::f64::consts::PI * 8.0)).abs() < 1e-9);
        assert!(m
            .stability_warnings(s.max_dt * 0.99)
            .iter()
            .all(|w| w.element != "suspension"));
    }
}
