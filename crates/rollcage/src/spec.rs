//! [`VehicleSpec`]: derive every model coefficient from the numbers on a spec sheet.
//!
//! The closed forms follow from the model itself. With the paper's constant propulsion
//! force F (eq. (7)), rolling resistance R and air drag Kr v^2 (eq. (12)), the net force
//! at speed v is `F' - Kr v^2` with `F' = F - R`, so:
//! - top speed: `v_top^2 = F' / Kr`;
//! - time from rest to v1: `t = m v_top atanh(v1 / v_top) / F'`
//!   (integrate `m dv / (F' - Kr v^2)`).
//!
//! Given the 0-100 km/h time and the top speed, these two equations give F' and Kr
//! exactly; `E = (F' + R) / mu_ref` with `mu_ref` the grip on dry asphalt. The maximum
//! lateral acceleration sets the tyre grip: steady cornering saturates at `mu g`.

use crate::math::{atanh, Vec3};
use crate::params::{DriveLayout, Layout, ParamError, VehicleParams, STANDARD_GRAVITY};
use crate::terrain::Surface;

/// The largest [`VehicleSpec::max_lateral_g`] (g): it sets the tyre grip to
/// `max_lateral_g / Kf` of dry asphalt (0.9), and [`VehicleParams::validate`] allows a
/// grip of at most 3, so 3 x 0.9 = 2.7 g.
pub const MAX_SPEC_LATERAL_G: f64 = 2.7;

/// Numbers a user finds on a spec sheet. Optional entries default as documented.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleSpec {
    /// Kerb mass plus driver (kg).
    pub mass: f64,
    /// Wheelbase (m).
    pub wheelbase: f64,
    /// Track, centre to centre of the tyres (m).
    pub track: f64,
    /// Height of the centre of mass above the ground (m).
    pub com_height: f64,
    /// Time from rest to 100 km/h on dry asphalt (s).
    pub zero_to_100_kmh_s: f64,
    /// Top speed (km/h), > 100.
    pub top_speed_kmh: f64,
    /// Maximum steady lateral acceleration on dry asphalt (in g, e.g. 0.85). Valid:
    /// (0, [`MAX_SPEC_LATERAL_G`] = 2.7]: the tyre grip it sets, `max_lateral_g / 0.9`,
    /// may be at most 3.
    pub max_lateral_g: f64,
    /// Share of the mass on the front axle (default 0.6).
    pub front_weight_fraction: f64,
    /// Driven wheels (default front).
    pub drive: DriveLayout,
}

impl Default for VehicleSpec {
    /// The sedan's spec sheet (Toyota Camry XV70 class, see [`VehicleParams::sedan`]).
    fn default() -> Self {
        VehicleSpec {
            mass: 1500.0,
            wheelbase: 2.825,
            track: 1.58,
            com_height: 0.55,
            zero_to_100_kmh_s: 8.0,
            top_speed_kmh: 210.0,
            max_lateral_g: 0.85,
            front_weight_fraction: 0.6,
            drive: DriveLayout::Front,
        }
    }
}

fn bad(field: &str, reason: &str) -> ParamError {
    ParamError {
        field: format!("spec.{field}"),
        reason: reason.into(),
    }
}

impl VehicleParams {
    /// Derives every coefficient from a spec sheet (see the module doc for the
    /// formulas). The result reaches 100 km/h in `zero_to_100_kmh_s` and tops out at
    /// `top_speed_kmh` on dry asphalt on level ground (within the integrator's error),
    /// and corners at up to `max_lateral_g`.
    pub fn from_spec(spec: &VehicleSpec) -> Result<VehicleParams, ParamError> {
        let s = spec;
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(s.mass) {
            return Err(bad("mass", "must be finite and > 0 kg"));
        }
        if !pos(s.wheelbase) || s.wheelbase > 10.0 {
            return Err(bad("wheelbase", "must be in (0, 10] m"));
        }
        if !pos(s.track) || s.track > 5.0 {
            return Err(bad("track", "must be in (0, 5] m"));
        }
        if !pos(s.com_height) || s.com_height > 5.0 {
            return Err(bad("com_height", "must be in (0, 5] m"));
        }
        if !pos(s.zero_to_100_kmh_s) {
            return Err(bad("zero_to_100_kmh_s", "must be finite and > 0 s"));
        }
        if !(s.top_speed_kmh.is_finite() && s.top_speed_kmh > 100.0) {
            return Err(bad("top_speed_kmh", "must be finite and > 100 km/h"));
        }
        if !(pos(s.max_lateral_g) && s.max_lateral_g <= MAX_SPEC_LATERAL_G) {
            return Err(bad(
                "max_lateral_g",
                "must be in (0, 2.7] g (it sets tyre_grip = max_lateral_g / 0.9, at most 3)",
            ));
        }
        if !(s.front_weight_fraction > 0.0 && s.front_weight_fraction < 1.0) {
            return Err(bad("front_weight_fraction", "must be in (0, 1)"));
        }
        let g = STANDARD_GRAVITY;
        let layout = Layout {
            wheelbase: s.wheelbase,
            track: s.track,
            com_behind_front_axle: (1.0 - s.front_weight_fraction) * s.wheelbase,
            com_height: s.com_height,
            // Typical proportions of a passenger car body around its axles.
            body_size: Vec3::new(1.72 * s.wheelbase, s.track + 0.26, 2.6 * s.com_height),
            ground_clearance: 0.27 * s.com_height,
        };
        let mut p = VehicleParams::sedan();
        let omega = 2.0 * core::f64::consts::PI * p.suspension_frequency_hz;
        let static_length = p.suspension_rest_length - g / (omega * omega);
        p.mass = s.mass;
        p.inertia_b = layout.box_inertia(s.mass, 0.8);
        p.wheel_mounts_b = layout.wheel_mounts_b(p.wheel_radius, static_length);
        p.chassis = layout.chassis();
        p.drive = s.drive;
        p.tyre_grip = s.max_lateral_g / Surface::ASPHALT.friction;
        p.brake_force = 1.5 * s.mass * g * p.tyre_grip;
        p.handbrake_force = 0.8 * s.mass * g * p.tyre_grip;
        p.suspension_stiffness = 0.25 * s.mass * omega * omega;
        p.suspension_damping = 2.0 * p.suspension_damping_ratio * 0.25 * s.mass * omega;

        let v1 = 100.0 / 3.6;
        let v_top = s.top_speed_kmh / 3.6;
        let net = s.mass * v_top * atanh(v1 / v_top) / s.zero_to_100_kmh_s;
        let rolling = p.rolling_resistance * s.mass * g;
        let mu_ref = p.tyre_grip * Surface::ASPHALT.friction;
        p.drive_force = (net + rolling) / mu_ref;
        p.drag_constant = net / (v_top * v_top);
        // Each driven wheel can pass at most mu * load to the road (R5).
        let driven_share = match s.drive {
            DriveLayout::Front => s.front_weight_fraction,
            DriveLayout::Rear => 1.0 - s.front_weight_fraction,
            DriveLayout::All => 1.0,
        };
        if mu_ref * p.drive_force > 0.98 * mu_ref * driven_share * s.mass * g {
            return Err(bad(
                "zero_to_100_kmh_s",
                "is quicker than the driven wheels' grip allows (needs more than mu * load at the driven axle)",
            ));
        }
        p.validate()?;
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_lateral_g_is_valid_up_to_2_7_g_and_refused_above_as_the_spec_field() {
        let spec = |g: f64| VehicleSpec {
            max_lateral_g: g,
            ..VehicleSpec::default()
        };
        for g in [0.85, 2.0, 2.7, MAX_SPEC_LATERAL_G] {
            let p = VehicleParams::from_spec(&spec(g)).unwrap_or_else(|e| panic!("{g} g: {e}"));
            // The documented mapping, tyre_grip = max_lateral_g / Kf(asphalt), so that
            // mu g on asphalt is the stated lateral g (a bound like tyre_grip <= 3 could
            // not fail: from_spec validates its result).
            let mu = p.tyre_grip * Surface::ASPHALT.friction;
            assert!((mu - g).abs() < 1e-12 * g, "{g} g: grip gives {mu} g");
        }
        for g in [2.7000001, 2.8, 3.0, 0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = VehicleParams::from_spec(&spec(g)).unwrap_err();
            assert_eq!(e.field, "spec.max_lateral_g", "{g} g");
            assert!(e.reason.contains("2.7"), "{g} g: {}", e.reason);
        }
    }
}
