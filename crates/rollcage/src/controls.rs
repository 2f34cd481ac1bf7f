//! Driver inputs.

/// What the driver does this step. Construct with [`Controls::default`] (everything
/// released) and set fields, then pass through [`Controls::validated`]: NaN is an
/// error, out-of-range values are clamped to their range.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Controls {
    /// Accelerator, in [0, 1]: fraction of the propulsion force E (eq. (7)).
    pub throttle: f64,
    /// Service brake, in [0, 1]: fraction of `brake_force`.
    pub brake: f64,
    /// Steering, in [-1, 1]: fraction of `max_steer_angle`; positive turns left
    /// (ISO 8855).
    pub steer: f64,
    /// Handbrake, in [0, 1]: fraction of `handbrake_force` on the rear wheels.
    pub handbrake: f64,
    /// Reverse gear: when true the propulsion force pushes backwards. Throttle then
    /// drives the car in reverse; brake still opposes whatever motion there is.
    pub reverse: bool,
}

/// A control value that is not a number.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ControlError {
    /// Which control (`"throttle"`, `"brake"`, `"steer"` or `"handbrake"`).
    pub field: &'static str,
}

impl core::fmt::Display for ControlError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "control `{}` is NaN", self.field)
    }
}

impl std::error::Error for ControlError {}

impl Controls {
    /// Throttle `throttle` (in [0, 1]; [`Controls::validated`] clamps it), straight
    /// ahead, no brake, forward gear.
    pub fn throttle(throttle: f64) -> Controls {
        Controls {
            throttle,
            ..Controls::default()
        }
    }

    /// These controls with every value clamped to its range, or an error naming the
    /// first NaN. Infinite values clamp like any other out-of-range value.
    pub fn validated(self) -> Result<Controls, ControlError> {
        let check = |field: &'static str, v: f64, lo: f64, hi: f64| {
            if v.is_nan() {
                Err(ControlError { field })
            } else {
                Ok(v.clamp(lo, hi))
            }
        };
        Ok(Controls {
            throttle: check("throttle", self.throttle, 0.0, 1.0)?,
            brake: check("brake", self.brake, 0.0, 1.0)?,
            steer: check("steer", self.steer, -1.0, 1.0)?,
            handbrake: check("handbrake", self.handbrake, 0.0, 1.0)?,
            reverse: self.reverse,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_controls_clamp_and_nan_is_an_error() {
        let c = Controls {
            throttle: 2.0,
            brake: -1.0,
            steer: -7.0,
            handbrake: f64::INFINITY,
            reverse: false,
        }
        .validated()
        .unwrap();
        assert_eq!(
            (c.throttle, c.brake, c.steer, c.handbrake),
            (1.0, 0.0, -1.0, 1.0)
        );
        let bad = Controls {
            steer: f64::NAN,
            ..Controls::default()
        };
        assert_eq!(bad.validated().unwrap_err().field, "steer");
    }
}
