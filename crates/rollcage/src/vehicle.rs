//! [`Vehicle`]: one car with its model, state and controls, for users who drive a single
//! vehicle. It runs the same step as the batch.

use crate::controls::{ControlError, Controls};
use crate::integrator::{ClockError, FixedStepClock};
use crate::math::{Quat, Vec3};
use crate::model::VehicleModel;
use crate::params::{ParamError, VehicleParams, WHEEL_COUNT};
use crate::snapshot::{self, Reader, SnapshotError, Writer};
use crate::state::VehicleState;
use crate::step::{check_time_step, step_n_keeping_previous, StepError};
use crate::terrain::Terrain;

/// Where a wheel is and how it is turned, for drawing it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelPose {
    /// Wheel centre (m, world).
    pub center_w: Vec3,
    /// Rotation of the wheel into the world: body rotation, then steering about body z,
    /// then spin about the axle (body y).
    pub rotation_wb: Quat,
}

/// Where the body and the four wheels are, for drawing: what
/// [`Vehicle::interpolated_pose`] and [`interpolated_pose`] give.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehiclePose {
    /// Centre of mass (m, world).
    pub position_w: Vec3,
    /// Body to world rotation.
    pub rotation_wb: Quat,
    /// Wheels FL, FR, RL, RR ([`wheel_pose`]).
    pub wheels: [WheelPose; WHEEL_COUNT],
}

/// A single vehicle: model, state and the controls held for the next steps.
#[derive(Clone, Debug)]
pub struct Vehicle {
    model: VehicleModel,
    /// The state, free to read and to set (teleport, reset).
    pub state: VehicleState,
    controls: Controls,
    clock: FixedStepClock,
    /// The state before the last step, for drawing between steps.
    previous: VehicleState,
    /// The state that last step left: when `state` differs, it was set from outside (a
    /// teleport) and there is nothing to interpolate from.
    stepped: VehicleState,
}

impl Vehicle {
    /// A vehicle with `params` (validated here), at rest at the origin.
    pub fn new(params: VehicleParams) -> Result<Vehicle, ParamError> {
        Ok(Vehicle::from_model(VehicleModel::new(params)?))
    }

    /// A vehicle over an existing model.
    pub fn from_model(model: VehicleModel) -> Vehicle {
        Vehicle {
            model,
            state: VehicleState::default(),
            controls: Controls::default(),
            clock: FixedStepClock::default(),
            previous: VehicleState::default(),
            stepped: VehicleState::default(),
        }
    }

    /// `n` unchecked steps of `dt`, remembering the state before the last one.
    fn run(&mut self, terrain: &Terrain, dt: f64, n: u32) {
        if n == 0 {
            return;
        }
        let (m, c) = (&self.model, &self.controls);
        let previous = Some(&mut self.previous);
        step_n_keeping_previous(m, terrain, &mut self.state, c, dt, n, previous);
        self.stepped = self.state;
    }

    /// The model.
    pub fn model(&self) -> &VehicleModel {
        &self.model
    }

    /// The parameters.
    pub fn params(&self) -> &VehicleParams {
        self.model.params()
    }

    /// The controls in force.
    pub fn controls(&self) -> Controls {
        self.controls
    }

    /// Sets the controls for the following steps: clamped to range; NaN is an error and
    /// keeps the previous controls.
    pub fn set_controls(&mut self, controls: Controls) -> Result<(), ControlError> {
        self.controls = controls.validated()?;
        Ok(())
    }

    /// Places the car with its wheels resting on the ground below world (x, y): the
    /// centre of mass goes where the static suspension would hold it on flat ground,
    /// plus `lift` metres. The car faces `yaw` (rad from +x towards +y) and is at rest.
    pub fn place_on_ground(&mut self, terrain: &Terrain, x: f64, y: f64, yaw: f64, lift: f64) {
        self.state = spawn_state(&self.model, terrain, x, y, yaw, lift);
    }

    /// [`Vehicle::place_on_ground`] on the first ground below height `z` (m, world): on
    /// the road under a bridge rather than on its deck, or on one level of a parking
    /// garage's mesh.
    pub fn place_on_ground_below(
        &mut self,
        terrain: &Terrain,
        x: f64,
        y: f64,
        z: f64,
        yaw: f64,
        lift: f64,
    ) {
        self.state = spawn_state_below(&self.model, terrain, x, y, z, yaw, lift);
    }

    /// One fixed step of `dt` seconds.
    pub fn step(&mut self, terrain: &Terrain, dt: f64) -> Result<(), StepError> {
        check_time_step(dt)?;
        self.run(terrain, dt, 1);
        Ok(())
    }

    /// `n` fixed steps of `dt` seconds.
    pub fn step_n(&mut self, terrain: &Terrain, dt: f64, n: u32) -> Result<(), StepError> {
        check_time_step(dt)?;
        self.run(terrain, dt, n);
        Ok(())
    }

    /// One frame of `frame_time` seconds in `substeps` equal steps (a game loop that
    /// runs the physics at a multiple of its frame rate: 1/60 s in 4 substeps is a
    /// 1/240 s step). `frame_time / substeps` must be a valid time step: a pause (0) or
    /// a hitch longer than `substeps` x [`crate::MAX_TIME_STEP`] is refused
    /// ([`StepError::BadTimeStep`]) and steps nothing, and the step length follows the
    /// frame time; for variable frame times use [`Vehicle::advance`].
    pub fn step_frame(
        &mut self,
        terrain: &Terrain,
        frame_time: f64,
        substeps: u32,
    ) -> Result<(), StepError> {
        let n = substeps.max(1);
        self.step_n(terrain, frame_time / n as f64, n)
    }

    /// Sets the fixed step used by [`Vehicle::advance`] (default 1/240 s); the frame time
    /// accumulated but not simulated yet is dropped (the alpha is 0 until the next
    /// frame), so call it between drives rather than every frame.
    pub fn set_fixed_step(&mut self, dt: f64) -> Result<(), StepError> {
        self.clock = FixedStepClock::new(dt, self.clock.max_steps_per_frame())
            .map_err(|_| StepError::BadTimeStep(dt))?;
        Ok(())
    }

    /// Sets the most steps [`Vehicle::advance`] takes for one frame (default 64): a
    /// frame's time past them is dropped, so a long hitch costs at most this many steps
    /// and the simulation slows down instead of spiralling. Refused
    /// ([`ClockError::BadMaxSteps`], nothing changed) unless 1 to
    /// [`crate::MAX_STEPS_PER_FRAME`] (65 535), as the C ABI's
    /// `rc_world_set_max_steps_per_frame` refuses it. The step and the accumulated frame
    /// time are kept.
    pub fn set_max_steps_per_frame(&mut self, steps: u32) -> Result<(), ClockError> {
        self.clock.set_max_steps_per_frame(steps)
    }

    /// The most steps [`Vehicle::advance`] takes for one frame.
    pub fn max_steps_per_frame(&self) -> u32 {
        self.clock.max_steps_per_frame()
    }

    /// Advances by a variable frame time: takes as many fixed steps as have accumulated
    /// (at most [`Vehicle::max_steps_per_frame`], 64 unless set; time past them is
    /// dropped, so a 0.5 s hitch simulates 64 / 240 s rather than spiralling) and returns
    /// how many. A frame time of 0 (a pause),
    /// negative or NaN takes no step. Draw
    /// [`Vehicle::interpolated_pose`]`(`[`Vehicle::interpolation_alpha`]`())`.
    pub fn advance(&mut self, terrain: &Terrain, frame_time: f64) -> u32 {
        let n = self.clock.advance(frame_time);
        self.run(terrain, self.clock.dt(), n);
        n
    }

    /// Fraction of a fixed step accumulated by [`Vehicle::advance`] but not simulated.
    pub fn interpolation_alpha(&self) -> f64 {
        self.clock.alpha()
    }

    /// The state before the last step (of [`Vehicle::step`], [`Vehicle::step_n`],
    /// [`Vehicle::step_frame`] or [`Vehicle::advance`]), the one to draw from; the
    /// current state when there was no step yet or the state was set since (placed,
    /// restored, or written to [`Vehicle::state`]: a teleport is not interpolated).
    /// Not the state before [`Vehicle::advance`]: a frame can take 0, 1 or more steps.
    pub fn previous_state(&self) -> VehicleState {
        if self.state == self.stepped {
            self.previous
        } else {
            self.state
        }
    }

    /// The body and wheel poses `alpha` (0 to 1, clamped; NaN counts as 1) of the way
    /// from [`Vehicle::previous_state`] to the current state: with
    /// [`Vehicle::interpolation_alpha`] after [`Vehicle::advance`], what a renderer at
    /// its own frame rate draws, one fixed step behind the simulation.
    pub fn interpolated_pose(&self, alpha: f64) -> VehiclePose {
        interpolated_pose(&self.model, &self.previous_state(), &self.state, alpha)
    }

    /// Rangefinder readings of this car on `terrain` (`crate::rangefinder`): `out[k]` is
    /// the distance (m) from ray `k`'s origin along its direction (both fixed to the
    /// body) to the first ground or primitive within `range` (m), `f64::INFINITY` where
    /// there is none. The same values as [`crate::Batch::rangefinders`] for this state.
    /// Refused, with nothing written, as there, and where `out.len()` is not `rays.len()`.
    pub fn rangefinders(
        &self,
        terrain: &Terrain,
        rays: &[crate::rangefinder::Rangefinder],
        range: f64,
        out: &mut [f64],
    ) -> Result<(), crate::rangefinder::RangefinderError> {
        let unit = crate::rangefinder::checked_rangefinders(rays, range)?;
        if out.len() != rays.len() {
            return Err(crate::rangefinder::RangefinderError::WrongLength {
                expected: rays.len(),
                got: out.len(),
            });
        }
        crate::rangefinder::read_rangefinders(terrain, &self.state, unit, range, out, None);
        Ok(())
    }

    /// Pose of wheel `i` (0 to 3: FL, FR, RL, RR) for drawing; `None` for any other
    /// index.
    pub fn wheel_pose(&self, i: usize) -> Option<WheelPose> {
        wheel_pose(&self.model, &self.state, i)
    }

    /// Everything the vehicle holds: model, state, held controls and the fixed-step
    /// clock (with its accumulated frame time). [`Vehicle::restore`] continues bit for
    /// bit from it.
    pub fn snapshot(&self) -> VehicleSnapshot {
        VehicleSnapshot {
            model: self.model.clone(),
            state: self.state,
            controls: self.controls,
            clock: self.clock,
        }
    }

    /// Returns the vehicle to `snapshot`: model, state, controls and clock.
    pub fn restore(&mut self, snapshot: &VehicleSnapshot) {
        *self = Vehicle::from_snapshot(snapshot);
    }

    /// A vehicle made from `snapshot`.
    pub fn from_snapshot(snapshot: &VehicleSnapshot) -> Vehicle {
        Vehicle {
            model: snapshot.model.clone(),
            state: snapshot.state,
            controls: snapshot.controls,
            clock: snapshot.clock,
            previous: snapshot.state,
            stepped: snapshot.state,
        }
    }

    /// The vehicle as bytes: [`VehicleSnapshot::to_bytes`] of [`Vehicle::snapshot`].
    /// [`Vehicle::from_bytes`] continues bit for bit from them.
    pub fn to_bytes(&self) -> Vec<u8> {
        self.snapshot().to_bytes()
    }

    /// A vehicle read from [`Vehicle::to_bytes`] ([`VehicleSnapshot::from_bytes`]): cut,
    /// changed, foreign (a batch snapshot, a replay), newer or impossible input is an
    /// error, never a panic.
    pub fn from_bytes(bytes: &[u8]) -> Result<Vehicle, SnapshotError> {
        Ok(Vehicle::from_snapshot(&VehicleSnapshot::from_bytes(bytes)?))
    }

    /// [`VehicleModel::stability_warnings`] of this vehicle's model for step `dt` (s).
    pub fn stability_warnings(&self, dt: f64) -> Vec<crate::StabilityWarning> {
        self.model.stability_warnings(dt)
    }
}

/// Magic of [`VehicleSnapshot::to_bytes`]: "RCVEHICL".
pub const VEHICLE_SNAPSHOT_MAGIC: [u8; 8] = *b"RCVEHICL";
/// Version of the byte format of [`VehicleSnapshot`]; bumped on any layout change.
/// Version 2 added the anti-roll bars to the parameters; version 1 files are still
/// read, as cars without bars.
pub const VEHICLE_SNAPSHOT_VERSION: u32 = 2;

/// What [`Vehicle::snapshot`] saves: the model, the state, the held controls and the
/// fixed-step clock (with its accumulated frame time): everything that decides how the
/// vehicle goes on, given the terrain and the calls made on it. In memory, or as bytes
/// with [`VehicleSnapshot::to_bytes`] (the batch snapshot's framing and encoders). The
/// terrain is not part of it: a [`Vehicle`] does not hold one.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleSnapshot {
    /// The model (validated parameters).
    pub model: VehicleModel,
    /// The state.
    pub state: VehicleState,
    /// The held controls.
    pub controls: Controls,
    /// The fixed-step clock of [`Vehicle::advance`], with its accumulator.
    pub clock: FixedStepClock,
}

impl VehicleSnapshot {
    /// The versioned little-endian encoding (layout in `docs/reliability.md`): a frame
    /// ([`snapshot::frame`]: magic `RCVEHICL`, version, length, FNV-1a checksum) around
    /// the parameters, the controls, the state and the clock (step, most steps per
    /// frame, accumulated time), each `f64` as its IEEE-754 bits.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::new();
        snapshot::write_params(&mut w, self.model.params());
        snapshot::write_controls(&mut w, &self.controls);
        snapshot::write_state(&mut w, &self.state);
        w.f64(self.clock.dt());
        w.u32(self.clock.max_steps_per_frame());
        w.f64(self.clock.accumulated());
        snapshot::frame(
            &VEHICLE_SNAPSHOT_MAGIC,
            VEHICLE_SNAPSHOT_VERSION,
            &w.into_bytes(),
        )
    }

    /// Reads [`VehicleSnapshot::to_bytes`]. Never panics. Checked in order: magic (a
    /// batch snapshot or a replay is [`SnapshotError::WrongKind`]), version, length,
    /// checksum, then the content: the parameters must pass
    /// [`VehicleParams::validate`], the controls must be in range, the state finite, the
    /// clock's step valid, its most steps per frame 1 to [`crate::MAX_STEPS_PER_FRAME`]
    /// and its accumulated time finite and in `[0, dt)`.
    pub fn from_bytes(bytes: &[u8]) -> Result<VehicleSnapshot, SnapshotError> {
        let (version, body) = snapshot::unframe_versions(
            bytes,
            &VEHICLE_SNAPSHOT_MAGIC,
            1..=VEHICLE_SNAPSHOT_VERSION,
            VEHICLE_SNAPSHOT_NAME,
        )?;
        let layout = if version == 1 {
            snapshot::ParamsLayout::BeforeAntiRoll
        } else {
            snapshot::ParamsLayout::WithAntiRoll
        };
        let bad = |m: String| SnapshotError::Invalid(m);
        let mut r = Reader::new(body);
        let params = snapshot::read_params_in(&mut r, layout)?;
        let model = VehicleModel::new(params).map_err(|e| bad(e.to_string()))?;
        let controls = snapshot::read_controls(&mut r)?;
        let state = snapshot::read_state(&mut r)?;
        let dt = r.f64()?;
        let max_steps_per_frame = r.u32()?;
        let accumulated = r.f64()?;
        r.finish()?;
        let clock = FixedStepClock::resume(dt, max_steps_per_frame, accumulated)
            .map_err(|e| bad(format!("fixed-step clock: {e}")))?;
        Ok(VehicleSnapshot {
            model,
            state,
            controls,
            clock,
        })
    }
}

/// What a vehicle snapshot is called in errors.
pub(crate) const VEHICLE_SNAPSHOT_NAME: &str = "rollcage vehicle snapshot";

/// Pose of wheel `i` (0 to [`crate::WHEEL_COUNT`] - 1: FL, FR, RL, RR) of a vehicle in
/// `state`, for drawing; `None` for any other index (it used to give wheel 3's pose).
pub fn wheel_pose(model: &VehicleModel, state: &VehicleState, i: usize) -> Option<WheelPose> {
    (i < WHEEL_COUNT).then(|| wheel_pose_of(model, state, i))
}

/// [`wheel_pose`] of a wheel index below [`WHEEL_COUNT`].
fn wheel_pose_of(model: &VehicleModel, state: &VehicleState, i: usize) -> WheelPose {
    let w = &state.wheels[i];
    WheelPose {
        center_w: wheel_center_w(model, state, i),
        rotation_wb: wheel_rotation(state.rotation_wb, w.steer_angle, w.spin_angle),
    }
}

/// A wheel's rotation (wheel to world): the body's `rotation_wb`, then the steer (rad,
/// about body z), then the spin (rad, about the axle, body y).
fn wheel_rotation(rotation_wb: Quat, steer: f64, spin: f64) -> Quat {
    rotation_wb * Quat::from_axis_angle(Vec3::Z, steer) * Quat::from_axis_angle(Vec3::Y, spin)
}

/// Centre of wheel `i` (below [`WHEEL_COUNT`]) in `state` (m, world): below its mount by
/// the suspension length (the rest length where the state has none yet).
fn wheel_center_w(model: &VehicleModel, state: &VehicleState, i: usize) -> Vec3 {
    let p = model.params();
    let length = match state.wheels[i].suspension_length {
        l if l > 0.0 => l,
        _ => p.suspension_rest_length,
    };
    let center_b = p.wheel_mounts_b[i] - Vec3::Z * length;
    state.position_w + state.rotation_wb.rotate(center_b)
}

/// The poses `alpha` (0 to 1, clamped; NaN counts as 1) of the way from state `a` to
/// state `b`, the state one step after it. At `alpha` 0 and 1 they are the poses of `a`
/// and `b` (bit for bit, [`wheel_pose`]'s). Between, positions and steering angles are
/// lerped, the body rotation is [`Quat::nlerp`]ed, and each wheel is drawn as the
/// interpolated body rotation, then its steer, then its spin angle carried along the way
/// the step turned it: the step adds `spin_rate * dt` of `b` to the angle (then wraps it
/// into [-pi, pi)), so a wheel that turned 0.8 turns in the step is drawn 0.4 turns on at
/// `alpha` 0.5, not 0.1 turns back along the shorter arc. The step's `dt` is
/// `b.time - a.time`; the whole turns are taken from it and the fraction from the two
/// angles, so the drawn angle meets both states' angles. A pair that is not one step
/// apart (the same state twice after a teleport, or times that do not advance) turns
/// along the shorter arc.
pub fn interpolated_pose(
    model: &VehicleModel,
    a: &VehicleState,
    b: &VehicleState,
    alpha: f64,
) -> VehiclePose {
    let t = if alpha.is_nan() {
        1.0
    } else {
        alpha.clamp(0.0, 1.0)
    };
    if t == 0.0 || t == 1.0 {
        let s = if t == 0.0 { a } else { b };
        return VehiclePose {
            position_w: s.position_w,
            rotation_wb: s.rotation_wb,
            wheels: [0, 1, 2, 3].map(|i| wheel_pose_of(model, s, i)),
        };
    }
    let lerp = |p: Vec3, q: Vec3| p + (q - p) * t;
    let body = a.rotation_wb.nlerp(b.rotation_wb, t);
    let dt = b.time - a.time;
    let wheel = |i: usize| {
        let (wa, wb) = (&a.wheels[i], &b.wheels[i]);
        let steer = wa.steer_angle + (wb.steer_angle - wa.steer_angle) * t;
        let spin = wa.spin_angle + spin_travel(wa.spin_angle, wb.spin_angle, wb.spin_rate, dt) * t;
        let (ca, cb) = (wheel_center_w(model, a, i), wheel_center_w(model, b, i));
        WheelPose {
            center_w: lerp(ca, cb),
            rotation_wb: wheel_rotation(body, steer, spin),
        }
    };
    VehiclePose {
        position_w: lerp(a.position_w, b.position_w),
        rotation_wb: body,
        wheels: [wheel(0), wheel(1), wheel(2), wheel(3)],
    }
}

/// How far (rad) a wheel turned in a step of `dt` from spin angle `from` to `to`, at the
/// spin rate `rate` (rad/s) the step ended with: the step set `to` to
/// `wrap(from + rate * dt)`, so the travel is `to - from` plus the whole turns nearest to
/// `rate * dt`. The shorter arc, `to - from` wrapped into [-pi, pi), where `dt` is not a
/// positive finite step (two copies of one state) or `rate * dt` is not finite.
fn spin_travel(from: f64, to: f64, rate: f64, dt: f64) -> f64 {
    use core::f64::consts::TAU;
    let short = crate::step::wrap_angle(to - from);
    let travel = rate * dt;
    if !(dt > 0.0) || !travel.is_finite() {
        return short;
    }
    short + TAU * ((travel - short) / TAU).round()
}

/// A state at rest with the wheels on the ground below (x, y), facing `yaw` (rad from
/// +x towards +y), raised by `lift` (m) along the ground normal. The body is tilted to
/// the ground's normal under the centre of mass and placed at its static ride height, so
/// it starts near equilibrium even on a slope.
pub fn spawn_state(
    model: &VehicleModel,
    terrain: &Terrain,
    x: f64,
    y: f64,
    yaw: f64,
    lift: f64,
) -> VehicleState {
    spawn_on(model, terrain.sample(x, y), x, y, yaw, lift)
}

/// [`spawn_state`] on the first ground below world (x, y, z)
/// ([`Terrain::sample_below`]): under a bridge, or on a lower deck of a mesh.
pub fn spawn_state_below(
    model: &VehicleModel,
    terrain: &Terrain,
    x: f64,
    y: f64,
    z: f64,
    yaw: f64,
    lift: f64,
) -> VehicleState {
    spawn_on(model, terrain.sample_below(x, y, z), x, y, yaw, lift)
}

/// The state of [`spawn_state`] on `ground` (flat at z = 0 where there is none).
fn spawn_on(
    model: &VehicleModel,
    ground: Option<crate::terrain::TerrainSample>,
    x: f64,
    y: f64,
    yaw: f64,
    lift: f64,
) -> VehicleState {
    let p = model.params();
    let (ground, normal) = ground.map_or((0.0, Vec3::Z), |s| (s.height, s.normal));
    // Static compression on flat ground: load / Ks at the front-left corner.
    let masses = p.corner_masses();
    let (ks, _) = model.suspension_constants()[0];
    let g = p.gravity_w.length();
    let sag = masses[0] * g / ks;
    let mount_z = p.wheel_mounts_b[0].z;
    let com_height = p.suspension_rest_length - sag + p.wheel_radius - mount_z;
    let heading = Quat::from_axis_angle(Vec3::Z, yaw);
    let rotation = shortest_arc(Vec3::Z, normal) * heading;
    let position = Vec3::new(x, y, ground) + normal * (com_height + lift);
    let mut state = VehicleState::at_rest(position, rotation);
    // Where the wheels stand before the first step, so that they are drawn on the
    // ground (with `lift`, hanging below it) and not at the rest length, inside it; the
    // step writes this field and never reads it.
    let rest = p.suspension_rest_length;
    let length = (rest - sag + lift).clamp(rest - p.suspension_travel, rest);
    for w in &mut state.wheels {
        w.suspension_length = length;
    }
    state
}

/// The smallest rotation taking unit vector `from` to unit vector `to`.
fn shortest_arc(from: Vec3, to: Vec3) -> Quat {
    let axis = from.cross(to);
    let c = from.dot(to);
    if axis.length_squared() < 1e-24 {
        return Quat::IDENTITY;
    }
    Quat::from_axis_angle(axis, crate::math::atan2(axis.length(), c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wheel_pose_of_an_index_past_the_last_wheel_is_none_not_wheel_3() {
        let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
        car.place_on_ground(&Terrain::flat(), 0.0, 0.0, 0.3, 0.0);
        let poses: Vec<WheelPose> = (0..4).map(|i| car.wheel_pose(i).unwrap()).collect();
        // Four different wheels, each below its own mount.
        for i in 0..4 {
            for j in 0..i {
                assert!((poses[i].center_w - poses[j].center_w).length() > 1.0);
            }
        }
        for i in [4, 5, usize::MAX] {
            assert_eq!(car.wheel_pose(i), None, "wheel {i}");
            assert_eq!(wheel_pose(car.model(), &car.state, i), None, "wheel {i}");
        }
        assert_eq!(wheel_pose(car.model(), &car.state, 3), Some(poses[3]));
    }
}
