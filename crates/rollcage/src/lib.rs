//! # rollcage
//!
//! A light-weight real-time vehicle simulation: a rigid car on arbitrary 3D terrain,
//! moved by a few closed-form forces (damped-spring wheel contact, cornering force,
//! propulsion, braking, slope friction, gravity and air drag), after Lee, Baek, Lee and
//! Ryu, "The simplified simulation model for real-time vehicle motion". It drives,
//! accelerates, brakes, climbs, jumps, lands and rolls over.
//!
//! Goals, in order: **faithful** to the paper's model (each equation is one function
//! naming it; the paper-literal readings stay selectable), **physically sane** (friction
//! limits, no creep, no tunnelling through the ground, stable at 60 Hz), **fast** (no allocation in a step,
//! no globals, one code path for one car and for many), **deterministic** (plain IEEE
//! arithmetic and pure-Rust `libm`, the same bits on every platform).
//!
//! ```
//! use rollcage::{Controls, Terrain, Vehicle, VehicleParams};
//!
//! let terrain = Terrain::flat();
//! let mut car = Vehicle::new(VehicleParams::sedan()).unwrap();
//! car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
//! car.set_controls(Controls { throttle: 1.0, ..Controls::default() }).unwrap();
//! car.step_n(&terrain, 1.0 / 240.0, 240 * 3).unwrap(); // three seconds
//! // Propulsion mu E = 0.9 x 0.45 m g less rolling resistance 0.012 m g: about 3.85 m/s^2.
//! assert!(car.state.forward_speed() > 8.0);
//! ```
//!
//! Frames: world Z-up; body ISO 8855 (x forward, y left, z up) with origin at the centre
//! of mass. SI units throughout. See `docs/model.md` for each equation and the function
//! that implements it, `docs/conventions.md` for units and names.

#![warn(missing_docs)]
// `!(x > 0.0)` is the NaN-rejecting form of a range check, used on purpose in validation.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::nonminimal_bool)]

pub mod anti_roll;
pub mod batch;
mod batch_rows;
pub mod body_forces;
mod chassis_contact;
pub mod controls;
mod integrator;
pub mod math;
pub mod model;
pub mod params;
pub mod rangefinder;
mod rigid_body;
pub mod scenes;
pub mod snapshot;
pub mod spec;
pub mod stability;
pub mod state;
pub mod step;
pub mod suspension;
pub mod terrain;
pub mod tyre;
pub mod vehicle;
mod vehicle_contact;
#[cfg(feature = "parallel")]
mod workers;

pub use batch::{Batch, BatchError, BatchSnapshot, Field, ModelId, VehicleContactPair, VehicleId};
pub use controls::{ControlError, Controls};
pub use integrator::{
    ClockError, FixedStepClock, MAX_ANGULAR_SPEED, MAX_LINEAR_SPEED, MAX_STEPS_PER_FRAME,
};
pub use math::{Quat, Vec3};
pub use model::{VehicleModel, CHASSIS_POINT_COUNT};
pub use params::{
    ChassisBox, DampingVelocityReading, DriveLayout, GroundPlaneReading, ModelReadings, ParamError,
    SpringMode, VehicleParams, WHEEL_COUNT, WHEEL_NAMES,
};
pub use rangefinder::{Rangefinder, RangefinderError};
pub use snapshot::SnapshotError;
pub use spec::{VehicleSpec, MAX_SPEC_LATERAL_G};
pub use stability::StabilityWarning;
pub use state::{VehicleState, WheelState};
pub use step::{StepError, MAX_TIME_STEP, MIN_TIME_STEP};
pub use terrain::{
    wheel_disc_load_share, FrictionMap, Ground, Heightfield, MeshError, Plane, Primitive, Surface,
    Terrain, TriangleMesh, WHEEL_DISC_FULL_NORMAL_COS, WHEEL_DISC_MIN_NORMAL_COS,
};
pub use vehicle::{
    interpolated_pose, spawn_state, spawn_state_below, wheel_pose, Vehicle, VehiclePose,
    VehicleSnapshot, WheelPose, VEHICLE_SNAPSHOT_MAGIC, VEHICLE_SNAPSHOT_VERSION,
};

/// The README's example, compiled and run as a doctest so it cannot drift.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
