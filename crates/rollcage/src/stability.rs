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
    /// For `"suspension"`, the motion of the body on its springs that is too fast:
    /// `"heave"`, `"roll"`, `"pitch"` or `"corner"` (one wheel's spring on its share of
    /// the mass); empty for the other elements.
    pub mode: &'static str,
    /// The dimensionless product that is too large (omega dt, or c dt / m).
    pub value: f64,
    /// The bound it exceeds.
    pub limit: f64,
    /// The largest step that would satisfy the bound (s).
    pub max_dt: f64,
}

impl core::fmt::Display for StabilityWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} too stiff for this step", self.element)?;
        if !self.mode.is_empty() {
            write!(f, " (its {} mode)", self.mode)?;
        }
        write!(
            f,
            ": {:.2} > {:.2}; use dt <= {:.5} s or soften it",
            self.value, self.limit, self.max_dt
        )
    }
}

/// The most the project allows `omega dt` of the suspension, whatever its damping.
const SUSPENSION_LIMIT: f64 = 1.0;
/// The share of semi-implicit Euler's bound for a damped oscillator
/// ([`damped_step_bound`]) that a mode of the body on its suspension may use. Measured
/// with the 96 weaving drives of `examples/stability_sweep.rs` (20 s over two hill
/// scenes) at 1/60 s, the suspension frequency raised 0.5 Hz at a time: the sedan's
/// first rollovers came with its roll mode at 0.80 of the bound (damping ratio 0.2), 0.85
/// (0.35), 0.92 (0.6) and 0.91 (1.0), the buggy's at 0.92 (0.4); none at 1/1000 s.
const SUSPENSION_SHARE: f64 = 0.75;
/// Damping rate times dt: explicit damping over-corrects above 1.
const DAMPING_LIMIT: f64 = 1.0;
/// Springs that act only in brief contacts may run closer to the bound.
const CONTACT_LIMIT: f64 = 2.0;

/// The largest `omega dt` for which semi-implicit Euler (velocity first, then position
/// with the new velocity, as `integrator.rs` steps) keeps `x'' = -omega^2 x - c x'`
/// from growing, with damping ratio `zeta = c / (2 omega)`: the step's matrix has
/// determinant `1 - c dt` and trace `2 - c dt - (omega dt)^2`, so it is stable while
/// `(omega dt)^2 + 2 c dt < 4`, i.e. `omega dt < 2 (sqrt(1 + zeta^2) - zeta)`: 2
/// undamped, 1.42 at zeta 0.35, 0.83 at zeta 1.
pub fn damped_step_bound(zeta: f64) -> f64 {
    2.0 * (crate::math::sqrt(1.0 + zeta * zeta) - zeta)
}

impl VehicleModel {
    /// Checks the model's springs against step `dt` (s); empty when every one is within
    /// its bound. The bounds: suspension `omega dt <= min(1, 0.75 b(zeta))` for the
    /// body's heave, roll and pitch on its springs and for each corner, with `b` semi-
    /// implicit Euler's bound for a damped oscillator ([`damped_step_bound`]) and `zeta`
    /// that mode's damping ratio; its damping `2 zeta omega dt <= 1` at each corner;
    /// bump stop and chassis contact `omega dt <= 2`. The roll mode is the fastest on
    /// every preset (1.31 times the corner frequency on the sedan, 1.61 on the buggy),
    /// and a too-fast roll mode is what rolls a weaving car over at a long step.
    pub fn stability_warnings(&self, dt: f64) -> Vec<StabilityWarning> {
        let mut out = Vec::new();
        let p = self.params();
        let masses = p.corner_masses();
        let mut check = |element, mode, omega: f64, limit: f64| {
            let value = omega * dt;
            if !(value <= limit) {
                out.push(StabilityWarning {
                    element,
                    mode,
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
        let (mode, omega, limit) = self.fastest_suspension_mode();
        check("suspension", mode, omega, limit);
        check("suspension damping", "", worst_rate, DAMPING_LIMIT);
        check(
            "bump stop",
            "",
            worst_omega * crate::math::sqrt(1.0 + BUMP_STOP_STIFFNESS_RATIO),
            CONTACT_LIMIT,
        );
        // Up to 8 points of one face share the weight: twice the 4-point stiffness.
        let omega_c = crate::math::sqrt(8.0 * self.chassis_spring * self.inv_mass);
        check("chassis contact", "", omega_c, CONTACT_LIMIT);
        out
    }

    /// The motion of the body on its suspension nearest its step bound: its name, its
    /// angular frequency (rad/s) and its bound on `omega dt`. Heave on the summed
    /// springs and dampers over the mass; roll and pitch on the springs' and dampers'
    /// moments `sum k y^2` and `sum k x^2` about the centre of mass (mount offsets, body
    /// frame) over the inertia's diagonal, couplings between them left out; each corner on
    /// its share of the mass.
    fn fastest_suspension_mode(&self) -> (&'static str, f64, f64) {
        let p = self.params();
        let (mut k, mut c) = ([0.0; 3], [0.0; 3]);
        for (i, m) in p.wheel_mounts_b.iter().enumerate() {
            let lever = [1.0, m.y * m.y, m.x * m.x];
            for j in 0..3 {
                k[j] += self.spring[i] * lever[j];
                c[j] += self.damper[i] * lever[j];
            }
        }
        // An anti-roll bar stiffens roll by its stiffness times the axle's track
        // squared, and a corner moving alone by its stiffness.
        for (axle, &bar) in self.anti_roll.iter().enumerate() {
            let track = p.wheel_mounts_b[2 * axle].y - p.wheel_mounts_b[2 * axle + 1].y;
            k[1] += bar * track * track;
        }
        let inertia = [p.mass, p.inertia_b.rows[0][0], p.inertia_b.rows[1][1]];
        let names = ["heave", "roll", "pitch"];
        let modes = (0..3).map(|j| (names[j], k[j] / inertia[j], c[j] / inertia[j]));
        let masses = p.corner_masses();
        let corners = (0..4).map(|i| {
            (
                "corner",
                (self.spring[i] + self.anti_roll[i / 2]) / masses[i],
                self.damper[i] / masses[i],
            )
        });
        let mut worst = ("heave", 0.0, SUSPENSION_LIMIT);
        for (name, omega2, rate) in modes.chain(corners) {
            let omega = crate::math::sqrt(omega2);
            if !(omega > 0.0) {
                continue;
            }
            let zeta = rate / (2.0 * omega);
            let limit = SUSPENSION_LIMIT.min(SUSPENSION_SHARE * damped_step_bound(zeta));
            if omega / limit > worst.1 / worst.2 {
                worst = (name, omega, limit);
            }
        }
        worst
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

    /// The sedan's roll mode from its parameters, as a reader would work it out: the
    /// springs' roll stiffness `sum Ks y^2` over the roll inertia, and the dampers'
    /// `sum Kd y^2` over it as the damping rate.
    fn sedan_roll(freq: f64, zeta: f64) -> (f64, f64) {
        let mut p = VehicleParams::sedan();
        p.suspension_frequency_hz = freq;
        p.suspension_damping_ratio = zeta;
        let (mut k, mut c) = (0.0, 0.0);
        for (i, (ks, kd)) in p.suspension_constants().into_iter().enumerate() {
            let y = p.wheel_mounts_b[i].y;
            k += ks * y * y;
            c += kd * y * y;
        }
        let ixx = p.inertia_b.rows[0][0];
        ((k / ixx).sqrt(), c / ixx)
    }

    #[test]
    fn semi_implicit_euler_bound_is_where_a_damped_oscillator_stops_decaying() {
        // Step x'' = -w^2 x - 2 zeta w x' the way the integrator does (velocity, then
        // position with the new velocity) just inside and just outside the bound.
        // Undamped, the bound is 2 (neutral inside it, so left out of the decay check).
        assert_eq!(super::damped_step_bound(0.0), 2.0);
        for zeta in [0.2, 0.35, 0.6, 1.0] {
            let b = super::damped_step_bound(zeta);
            let amplitude = |wdt: f64| {
                let (w, dt) = (1.0, wdt);
                let (mut x, mut v): (f64, f64) = (1.0, 0.0);
                for _ in 0..4000 {
                    v += dt * (-w * w * x - 2.0 * zeta * w * v);
                    x += dt * v;
                }
                x.abs().max(v.abs())
            };
            // 1 % either side: the step's largest eigenvalue is then about -1 -+ 1e-2
            // (it crosses -1 at the bound), so 4000 steps shrink or grow it by ~e^40.
            let (inside, outside) = (amplitude(0.99 * b), amplitude(1.01 * b));
            assert!(inside < 1e-3, "zeta {zeta}: {inside} inside");
            assert!(outside > 1e3, "zeta {zeta}: {outside} outside");
        }
    }

    #[test]
    fn the_suspension_warning_fires_on_the_roll_mode_where_weaving_drives_rolled_over() {
        // examples/stability_sweep.rs, sedan at damping ratio 0.35: at 9 Hz and 1/60 s,
        // 11 of 96 weaving drives rolled over (0 of 96 at 1/1000 s): w dt = 0.94 at a
        // corner, under the old corner-only bound of 1, but the roll mode (1.31 times
        // faster) is at 1.23 against 0.75 of semi-implicit Euler's bound at its damping.
        // At 6 Hz and 1/60 s, and at 9 Hz and 1/120 s, none rolled: no suspension warning.
        let model = |f: f64| {
            let mut p = VehicleParams::sedan();
            p.suspension_frequency_hz = f;
            VehicleModel::new(p).unwrap()
        };
        let suspension = |f: f64, dt: f64| {
            model(f)
                .stability_warnings(dt)
                .into_iter()
                .find(|w| w.element == "suspension")
        };
        let w = suspension(9.0, 1.0 / 60.0).expect("9 Hz at 1/60 s warns");
        let (omega, rate) = sedan_roll(9.0, 0.35);
        let zeta = rate / (2.0 * omega);
        let limit = 0.75 * 2.0 * ((1.0 + zeta * zeta).sqrt() - zeta);
        assert_eq!(w.mode, "roll");
        // The same arithmetic in another order: 1e-12.
        assert!((w.value - omega / 60.0).abs() < 1e-12, "{w}");
        assert!((w.limit - limit).abs() < 1e-12, "{w}");
        assert!((w.max_dt - limit / omega).abs() < 1e-12, "{w}");
        assert!(w
            .to_string()
            .contains("suspension too stiff for this step (its roll mode)"));
        assert!(suspension(6.0, 1.0 / 60.0).is_none());
        assert!(suspension(9.0, 1.0 / 120.0).is_none());
        assert!(suspension(9.0, w.max_dt * 0.999).is_none());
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
        // Roll: omega = 1.31 x 2 pi 8 = 65.8 rad/s, omega dt = 2.19 at 1/30 s.
        let (omega, _) = sedan_roll(8.0, 0.35);
        assert!((s.value - omega / 30.0).abs() < 1e-9);
        assert!((s.max_dt - s.limit / omega).abs() < 1e-9);
        assert!(m
            .stability_warnings(s.max_dt * 0.99)
            .iter()
            .all(|w| w.element != "suspension"));
    }
}
