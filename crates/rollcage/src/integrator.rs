//! Fixed-step semi-implicit (symplectic) Euler for the rigid body, and an accumulator
//! that turns variable frame times into fixed steps.

use crate::math::{Mat3, Quat, Vec3};
use crate::rigid_body::{BodyFrame, Wrench};
use crate::state::VehicleState;
use crate::step::{check_time_step, StepError};

/// Angular speeds above this are clamped (rad/s): about 1900 rpm, far beyond any
/// tumbling car; it keeps the explicit gyroscopic term bounded at large steps.
pub const MAX_ANGULAR_SPEED: f64 = 200.0;

/// Speeds above this are clamped (m/s), like [`MAX_ANGULAR_SPEED`]: five times a falling
/// car's terminal speed with the default drag (about 200 m/s), so no drive reaches it,
/// and it keeps air drag (v^2) and the contact stops finite. The batch and the faces
/// refuse states faster than either bound (a state set to 1e308 m/s turned to NaN in
/// its first step).
pub const MAX_LINEAR_SPEED: f64 = 1000.0;

/// Advances velocities by the accumulated wrench, then the pose by the new velocities
/// (semi-implicit Euler), and renormalises the quaternion.
pub(crate) fn integrate(
    state: &mut VehicleState,
    body: &BodyFrame,
    inertia_b: &Mat3,
    inv_inertia_b: &Mat3,
    wrench: &Wrench,
    dt: f64,
) {
    let v = (body.velocity + wrench.force * (body.inv_mass * dt)).at_most_length(MAX_LINEAR_SPEED);
    // Angular velocity in the body frame, where the inertia is constant.
    let rot_t = body.rotation.transpose();
    let w0 = rot_t.mul_vec(body.angular_velocity);
    let w1 = w0 + inv_inertia_b.mul_vec(rot_t.mul_vec(wrench.torque)) * dt;
    let w = gyroscopic_implicit(inertia_b, w1, dt).at_most_length(MAX_ANGULAR_SPEED);
    let w = body.rotation.mul_vec(w);
    state.velocity_w = v;
    state.angular_velocity_w = w;
    state.position_w = body.position + v * dt;
    let q = state.rotation_wb;
    let dq = Quat {
        x: w.x,
        y: w.y,
        z: w.z,
        w: 0.0,
    } * q;
    let h = 0.5 * dt;
    state.rotation_wb = Quat {
        x: q.x + dq.x * h,
        y: q.y + dq.y * h,
        z: q.z + dq.z * h,
        w: q.w + dq.w * h,
    }
    .normalize();
}

/// The gyroscopic term of Euler's equation, `I dw/dt = -w x (I w)`, advanced by one
/// step of backward Euler solved with one Newton iteration (body frame). The explicit
/// form gains energy every step and spins a tumbling car up without bound; this one is
/// stable at any step (E. Catto, "Numerical Methods", GDC 2015; Bullet's
/// `computeGyroscopicImpulseImplicit_Body` does the same).
fn gyroscopic_implicit(inertia_b: &Mat3, w: Vec3, dt: f64) -> Vec3 {
    let iw = inertia_b.mul_vec(w);
    // f(w') = I (w' - w) + dt w' x I w' = 0, linearised at w' = w.
    let f = w.cross(iw) * dt;
    let jacobian = inertia_b.add(
        &Mat3::skew(w)
            .mul_mat(inertia_b)
            .add(&Mat3::skew(iw).scale(-1.0))
            .scale(dt),
    );
    match jacobian.inverse() {
        Some(j_inv) => w - j_inv.mul_vec(f),
        None => w,
    }
}

/// Most steps a [`FixedStepClock`] takes for one frame (its `max_steps_per_frame` is 1 to
/// this): 65 535 steps of the largest step are 55 min of simulated time, so a larger cap
/// would only let one frame's call run for minutes. The C ABI's `RC_MAX_STEPS_PER_FRAME`.
pub const MAX_STEPS_PER_FRAME: u32 = 65_535;

/// Turns variable frame times into whole fixed steps, and reports how far the
/// simulation is into the next step so a renderer can interpolate between the last two
/// states (Glenn Fiedler's "fix your timestep").
///
/// The step is always a valid time step ([`crate::step::check_time_step`]): it is set
/// only by [`FixedStepClock::new`] and [`FixedStepClock::resume`], which refuse any
/// other (a zero step made the accumulator NaN and stopped the clock for good). The
/// most steps per frame is always 1 to [`MAX_STEPS_PER_FRAME`] (a cap of 0 stopped the
/// clock for good too).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedStepClock {
    dt: f64,
    /// Most steps taken for one frame; extra time is dropped (slow motion rather than a
    /// spiral of death when the host cannot keep up).
    max_steps_per_frame: u32,
    accumulated: f64,
}

impl Default for FixedStepClock {
    /// Steps of 1/240 s, at most 64 a frame (what a new [`crate::Vehicle`] uses).
    fn default() -> Self {
        FixedStepClock {
            dt: 1.0 / 240.0,
            max_steps_per_frame: 64,
            accumulated: 0.0,
        }
    }
}

impl FixedStepClock {
    /// A clock with step `dt` (s) that takes at most `max_steps_per_frame` per frame,
    /// nothing accumulated. Refused ([`ClockError::BadTimeStep`]) unless `dt` is a
    /// valid time step ([`crate::step::check_time_step`]: finite, in
    /// [[`crate::MIN_TIME_STEP`], [`crate::MAX_TIME_STEP`]]), and
    /// ([`ClockError::BadMaxSteps`]) unless `max_steps_per_frame` is 1 to
    /// [`MAX_STEPS_PER_FRAME`], as [`FixedStepClock::resume`] refuses them.
    pub fn new(dt: f64, max_steps_per_frame: u32) -> Result<FixedStepClock, ClockError> {
        FixedStepClock::resume(dt, max_steps_per_frame, 0.0)
    }

    /// The simulation step (s), a valid time step.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// A clock that continues from `accumulated` seconds of frame time not simulated yet
    /// (what [`FixedStepClock::accumulated`] returned), as a restored snapshot does.
    /// Refused unless `dt` is a valid time step ([`crate::step::check_time_step`]),
    /// `max_steps_per_frame` is 1 to [`MAX_STEPS_PER_FRAME`] and `accumulated` is finite
    /// and in `[0, dt)`, the range [`FixedStepClock::advance`] keeps it in.
    pub fn resume(
        dt: f64,
        max_steps_per_frame: u32,
        accumulated: f64,
    ) -> Result<FixedStepClock, ClockError> {
        check_time_step(dt).map_err(|_| ClockError::BadTimeStep(dt))?;
        check_max_steps(max_steps_per_frame)?;
        if !(accumulated >= 0.0 && accumulated < dt) {
            return Err(ClockError::BadAccumulated { accumulated, dt });
        }
        Ok(FixedStepClock {
            dt,
            max_steps_per_frame,
            accumulated,
        })
    }

    /// The most steps [`FixedStepClock::advance`] takes for one frame (1 to
    /// [`MAX_STEPS_PER_FRAME`]).
    pub fn max_steps_per_frame(&self) -> u32 {
        self.max_steps_per_frame
    }

    /// Sets the most steps [`FixedStepClock::advance`] takes for one frame; refused
    /// ([`ClockError::BadMaxSteps`], the clock unchanged) unless 1 to
    /// [`MAX_STEPS_PER_FRAME`]. The step and the accumulated time are kept.
    pub fn set_max_steps_per_frame(&mut self, steps: u32) -> Result<(), ClockError> {
        check_max_steps(steps)?;
        self.max_steps_per_frame = steps;
        Ok(())
    }

    /// Frame time (s) added by [`FixedStepClock::advance`] but not simulated yet: in
    /// `[0, dt)`. With `dt` and `max_steps_per_frame` it is the whole clock, so
    /// [`FixedStepClock::resume`] rebuilds it exactly.
    pub fn accumulated(&self) -> f64 {
        self.accumulated
    }

    /// Adds a frame of `frame_time` seconds (negative or NaN counts as 0) and returns
    /// how many fixed steps to take now. Time beyond `max_steps_per_frame` steps is
    /// dropped (an infinite frame takes the most steps and leaves nothing behind).
    pub fn advance(&mut self, frame_time: f64) -> u32 {
        let ft = if frame_time > 0.0 { frame_time } else { 0.0 };
        self.accumulated += ft;
        // A step is due once the time held is within rounding of a whole step: taking
        // dt off one step at a time rounds, and a 0.25 s frame at 1/240 s held 1/240 s
        // less 3e-17 after 59 steps, which put its 60th step off to the next frame.
        let due = self.dt * (1.0 - 1e-9);
        let mut n = 0;
        while self.accumulated >= due && n < self.max_steps_per_frame {
            self.accumulated = (self.accumulated - self.dt).max(0.0);
            n += 1;
        }
        if n == self.max_steps_per_frame && self.accumulated >= due {
            // `inf % dt` is NaN, which would stop the clock for good.
            self.accumulated = if self.accumulated.is_finite() {
                self.accumulated % self.dt
            } else {
                0.0
            };
        }
        n
    }

    /// Fraction of a step accumulated but not yet simulated, in [0, 1): draw
    /// `lerp(previous, current, alpha)`.
    pub fn alpha(&self) -> f64 {
        (self.accumulated / self.dt).clamp(0.0, 1.0)
    }
}

fn check_max_steps(steps: u32) -> Result<(), ClockError> {
    if (1..=MAX_STEPS_PER_FRAME).contains(&steps) {
        Ok(())
    } else {
        Err(ClockError::BadMaxSteps(steps))
    }
}

/// Why [`FixedStepClock::new`], [`FixedStepClock::resume`] or
/// [`FixedStepClock::set_max_steps_per_frame`] refused a clock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ClockError {
    /// The step is not finite or outside [[`crate::MIN_TIME_STEP`],
    /// [`crate::MAX_TIME_STEP`]].
    BadTimeStep(f64),
    /// The most steps per frame is 0 or above [`MAX_STEPS_PER_FRAME`].
    BadMaxSteps(u32),
    /// The accumulated time is not finite or not in `[0, dt)`.
    BadAccumulated {
        /// The accumulated time given (s).
        accumulated: f64,
        /// The clock's step (s).
        dt: f64,
    },
}

impl core::fmt::Display for ClockError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ClockError::BadTimeStep(dt) => StepError::BadTimeStep(*dt).fmt(f),
            ClockError::BadMaxSteps(steps) => write!(
                f,
                "most steps per frame {steps} must be 1 to {MAX_STEPS_PER_FRAME}"
            ),
            ClockError::BadAccumulated { accumulated, dt } => write!(
                f,
                "accumulated frame time {accumulated} s must be finite and in [0, dt = {dt} s)"
            ),
        }
    }
}

impl std::error::Error for ClockError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_infinite_frame_takes_the_most_steps_and_leaves_a_working_clock() {
        let mut c = FixedStepClock::new(0.01, 8).unwrap();
        assert_eq!(c.advance(f64::INFINITY), 8);
        assert_eq!(c.accumulated(), 0.0);
        assert_eq!(c.advance(0.025), 2);
        assert!((c.accumulated() - 0.005).abs() < 1e-12);
        assert_eq!(c.advance(f64::NAN), 0);
        assert_eq!(c.advance(-1.0), 0);
    }

    #[test]
    fn a_clock_resumes_only_from_what_advance_can_leave() {
        let mut c = FixedStepClock::new(0.01, 8).unwrap();
        c.advance(0.037);
        let r = FixedStepClock::resume(c.dt(), c.max_steps_per_frame(), c.accumulated()).unwrap();
        assert_eq!(r, c);
        for (dt, acc) in [
            (0.01, -1e-9),
            (0.01, 0.01),
            (0.01, f64::NAN),
            (0.01, f64::INFINITY),
            (0.0, 0.0),
            (f64::NAN, 0.0),
            (1.0, 0.5),
        ] {
            assert!(FixedStepClock::resume(dt, 8, acc).is_err(), "{dt} {acc}");
        }
        assert!(FixedStepClock::resume(0.01, 8, 0.0).is_ok());
    }

    #[test]
    fn a_frame_of_a_whole_number_of_steps_takes_every_one_of_them_at_once() {
        // From an empty clock, k steps' worth of frame time is k steps now, for every k
        // up to the cap and the steps of the presets' and the viewer's clocks. Taking dt
        // off one step at a time without the rounding allowance left 59 steps for a
        // 0.25 s frame at 1/240 s (the viewer's browser check 1b saw it).
        for dt in [1.0 / 240.0, 1.0 / 120.0, 1.0 / 60.0, 0.01, 1.0 / 30.0] {
            for k in 1..=64u32 {
                let mut c = FixedStepClock::new(dt, 64).unwrap();
                assert_eq!(c.advance(f64::from(k) * dt), k, "dt {dt}, {k} steps");
                assert!(c.accumulated() >= 0.0 && c.accumulated() < dt);
            }
        }
        let mut c = FixedStepClock::new(1.0 / 240.0, 64).unwrap();
        assert_eq!(c.advance(0.25), 60);
    }

    #[test]
    fn the_clock_takes_the_same_steps_at_30_and_144_hz() {
        let dt = 1.0 / 240.0;
        let mut a = FixedStepClock::new(dt, 64).unwrap();
        let mut b = FixedStepClock::new(dt, 64).unwrap();
        let (mut na, mut nb) = (0u32, 0u32);
        for _ in 0..30 {
            na += a.advance(1.0 / 30.0);
        }
        for _ in 0..144 {
            nb += b.advance(1.0 / 144.0);
        }
        // One second of frames is 240 steps either way, give or take the step in flight.
        assert!((na as i64 - 240).abs() <= 1 && (nb as i64 - 240).abs() <= 1);
        assert!(a.alpha() >= 0.0 && a.alpha() < 1.0);
    }

    #[test]
    fn new_refuses_a_step_that_check_time_step_refuses_so_no_clock_goes_nan() {
        for dt in [0.0, -0.01, f64::NAN, f64::INFINITY, 1e-9, 1.0] {
            let r = FixedStepClock::new(dt, 8);
            assert!(
                matches!(r, Err(ClockError::BadTimeStep(got)) if got.total_cmp(&dt).is_eq()),
                "dt {dt}: {r:?}"
            );
        }
        let c = FixedStepClock::new(0.01, 8).unwrap();
        assert_eq!(
            (c.dt(), c.max_steps_per_frame(), c.accumulated()),
            (0.01, 8, 0.0)
        );
        let d = FixedStepClock::default();
        assert_eq!(FixedStepClock::new(d.dt(), d.max_steps_per_frame()), Ok(d));
    }

    #[test]
    fn a_cap_of_no_steps_per_frame_or_past_the_bound_is_refused_and_leaves_the_clock() {
        // A cap of 0 would never step again; past the bound one frame could run for
        // minutes.
        for bad in [0, MAX_STEPS_PER_FRAME + 1, u32::MAX] {
            assert_eq!(
                FixedStepClock::new(0.01, bad),
                Err(ClockError::BadMaxSteps(bad))
            );
            assert_eq!(
                FixedStepClock::resume(0.01, bad, 0.0),
                Err(ClockError::BadMaxSteps(bad))
            );
            let mut c = FixedStepClock::new(0.01, 8).unwrap();
            assert_eq!(
                c.set_max_steps_per_frame(bad),
                Err(ClockError::BadMaxSteps(bad))
            );
            assert_eq!(c.max_steps_per_frame(), 8);
        }
        let mut c = FixedStepClock::new(0.01, 1).unwrap();
        assert_eq!(c.set_max_steps_per_frame(MAX_STEPS_PER_FRAME), Ok(()));
        assert_eq!(c.advance(f64::INFINITY), MAX_STEPS_PER_FRAME);
    }
}
