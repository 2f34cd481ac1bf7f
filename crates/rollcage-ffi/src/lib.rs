//! # rollcage-ffi
//!
//! A C ABI over the rollcage core, shared by C/C++ hosts (cdylib/staticlib +
//! `include/rollcage.h`) and by the browser (the same exports built for
//! `wasm32-unknown-unknown`, read from JS through typed-array views of wasm memory).
//! `docs/ffi.md` is the reference; the header is generated from this file by cbindgen.
//!
//! Rules every export follows:
//! - It returns an [`RcStatus`]; on failure [`rc_last_error_message`] says why.
//! - Handles ([`RcWorld`]) are numbers checked against a table with a generation, so a
//!   destroyed or made-up handle is an error, never a dangling pointer.
//! - Every pointer is checked for null and alignment, every struct pointer comes with
//!   the `size` the caller believes it has (`sizeof`), every buffer with its length;
//!   a mismatch is an error. What the ABI cannot check is that a non-null pointer
//!   really points at `size` (or `len`) writable bytes: that is the caller's promise.
//! - No panic crosses the boundary: each export runs under `catch_unwind` (on
//!   wasm32-unknown-unknown panics abort, so the checks above are what keeps it safe).
//!
//! Pointers: every `*const`/`*mut` argument must be null or valid for the size stated;
//! that is the whole safety contract of the `unsafe` exports below.

#![allow(clippy::missing_safety_doc)]

mod autopilot;
mod registry;
mod world;

use std::cell::RefCell;
use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use rollcage::math::Mat3;
use rollcage::terrain::{FrictionMap, Heightfield, Primitive, Surface, Terrain, TriangleMesh};
use rollcage::{
    scenes, ChassisBox, Controls, DampingVelocityReading, DriveLayout, GroundPlaneReading,
    ModelReadings, Quat, Rangefinder, SpringMode, Vec3, VehicleParams, VehicleSnapshot,
    VehicleState,
};

use world::World;

/// Version of this ABI; bumped on any change to a struct layout or a signature.
pub const RC_ABI_VERSION: u32 = 2;
/// Doubles per vehicle written by [`rc_world_write_poses`]: body position (3) and
/// rotation quaternion `[x, y, z, w]` (4), then the same 7 for each wheel FL, FR, RL, RR.
pub const RC_POSE_DOUBLES: usize = 35;
/// Most vehicles one world holds.
pub const RC_MAX_VEHICLES: u32 = 100_000;
/// Most steps [`rc_world_set_max_steps_per_frame`] accepts for one frame (the core's
/// `MAX_STEPS_PER_FRAME`).
pub const RC_MAX_STEPS_PER_FRAME: u32 = 65535;
const _: () = assert!(RC_MAX_STEPS_PER_FRAME == rollcage::MAX_STEPS_PER_FRAME);
/// Most overlapping pairs `rc_world_reserve_contact_pairs` reserves room for: 8 per
/// vehicle of a full world, about 90 MB (the core's `MAX_CONTACT_PAIRS`).
pub const RC_MAX_CONTACT_PAIRS: u32 = 8 * RC_MAX_VEHICLES;
const _: () = assert!(RC_MAX_CONTACT_PAIRS as usize == rollcage::batch::MAX_CONTACT_PAIRS);
/// Bytes of a vehicle snapshot ([`rc_vehicle_save`]) in the format this library writes
/// (`rollcage::VEHICLE_SNAPSHOT_VERSION` 2): the same for every vehicle.
pub const RC_VEHICLE_SNAPSHOT_BYTES: usize = 1222;

/// `RcParams::spring_mode`: springs from frequency (Hz) and damping ratio.
pub const RC_SPRING_FREQUENCY: u32 = 0;
/// `RcParams::spring_mode`: springs from stiffness (N/m) and damping (N s/m).
pub const RC_SPRING_STIFFNESS: u32 = 1;
/// `RcParams::drive`: front-wheel drive.
pub const RC_DRIVE_FRONT: u32 = 0;
/// `RcParams::drive`: rear-wheel drive.
pub const RC_DRIVE_REAR: u32 = 1;
/// `RcParams::drive`: all-wheel drive.
pub const RC_DRIVE_ALL: u32 = 2;
/// `RcParams::ground_plane`: each wheel casts onto the exact ground (project reading R1).
pub const RC_GROUND_PER_WHEEL: u32 = 0;
/// `RcParams::ground_plane`: the paper's plane through three wheel contacts.
pub const RC_GROUND_THREE_CONTACT: u32 = 1;
/// `RcParams::ground_plane`: each wheel is a disc of its radius whose rim meets the
/// ground (`GroundPlaneReading::WheelDisc`: rolls over kerbs and ramp ends).
pub const RC_GROUND_WHEEL_DISC: u32 = 2;
/// `RcParams::damping_velocity`: contact-point velocity (project reading R2).
pub const RC_DAMPING_CONTACT_POINT: u32 = 0;
/// `RcParams::damping_velocity`: the body's linear velocity (the paper, literally).
pub const RC_DAMPING_BODY_LINEAR: u32 = 1;

/// `RcTerrainGrid::kind`: no base ground.
pub const RC_GROUND_NONE: u32 = 0;
/// `RcTerrainGrid::kind`: an infinite plane, sampled on a grid for drawing.
pub const RC_GROUND_PLANE: u32 = 1;
/// `RcTerrainGrid::kind`: a heightfield; the grid is its own.
pub const RC_GROUND_HEIGHTFIELD: u32 = 2;
/// `RcTerrainGrid::kind`: a triangle mesh; the grid samples its topmost surface over the
/// mesh's extent (a bridge drawn from it is a hump), and [`rc_world_terrain_mesh`]
/// gives the triangles themselves.
pub const RC_GROUND_MESH: u32 = 3;
/// The solid thickness behind each triangle of a mesh (m) that
/// [`rc_world_create_mesh`] documents as the usual choice.
// A literal, so that cbindgen writes it into the header; the core's value is checked below.
pub const RC_DEFAULT_MESH_THICKNESS: f64 = 1.0;
const _: () = assert!(RC_DEFAULT_MESH_THICKNESS == rollcage::terrain::DEFAULT_MESH_THICKNESS);

/// `RcPrimitive::kind`: a box.
pub const RC_PRIMITIVE_BOX: u32 = 0;
/// `RcPrimitive::kind`: a ramp (wedge).
pub const RC_PRIMITIVE_RAMP: u32 = 1;

/// What a call did.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RcStatus {
    /// Success.
    Ok = 0,
    /// A required pointer was null.
    NullPointer = 1,
    /// The handle is not a live world (never created, or destroyed).
    InvalidHandle = 2,
    /// A struct's `size` argument does not match this library's `sizeof`.
    WrongSize = 3,
    /// An argument is out of range, not finite, misaligned or not UTF-8.
    InvalidArgument = 4,
    /// The vehicle parameters failed validation; the message names the field.
    InvalidParams = 5,
    /// No scene or preset has that name.
    UnknownName = 6,
    /// A buffer is shorter than the data to write or read.
    BufferTooSmall = 7,
    /// A vehicle index is past the world's vehicle count.
    IndexOutOfRange = 8,
    /// All 65535 world slots are in use: worlds alive, and slots retired after 65535
    /// worlds each (a handle's generation never wraps; docs/ffi.md "Handles").
    TooManyWorlds = 9,
    /// A bug inside the library: a panic was caught at the boundary.
    Internal = 10,
    /// Bytes given as a vehicle snapshot are not one: cut, changed, another kind of
    /// file, a newer format, or impossible content; the message says which.
    InvalidSnapshot = 11,
}

/// A world handle: a scene, one vehicle model and its vehicles. 0 is never valid.
pub type RcWorld = u32;

/// Driver inputs. Every field is a double so hosts can write it as a plain array.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RcControls {
    /// Accelerator in [0, 1] (clamped); fraction of the propulsion force E.
    pub throttle: f64,
    /// Service brake in [0, 1] (clamped).
    pub brake: f64,
    /// Steering in [-1, 1] (clamped); positive turns left.
    pub steer: f64,
    /// Handbrake in [0, 1] (clamped).
    pub handbrake: f64,
    /// Reverse gear: 0 = forward, any other value = reverse; NaN is an error like a NaN
    /// in any other field.
    pub reverse: f64,
}

/// Two vehicles whose chassis boxes touched during the last `rc_world_step` or
/// `rc_world_advance` call that stepped ([`rc_world_vehicle_contact_pairs`]): who, how
/// hard, where and how fast they met.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RcVehicleContactPair {
    /// The vehicle (index) `impulse` acts on: the lower index of the two.
    pub a: u32,
    /// The other vehicle (index); it got `-impulse`.
    pub b: u32,
    /// How many of the call's steps they touched in.
    pub steps: u32,
    /// The most contact points of one of those steps (1 to 8): the corners of the
    /// overlap of one box's face with the other's, or 1 where two edges cross.
    pub points: u32,
    /// The impulse `b` gave `a` over those steps: each step's force (normal push and
    /// friction, summed over the points) times dt, summed (N s, world).
    pub impulse: [f64; 3],
    /// Of the step they closed fastest in: the unit contact normal along which `b`
    /// pushes `a` (world).
    pub normal: [f64; 3],
    /// The mean of that step's contact points (m, world), at its start.
    pub point: [f64; 3],
    /// Overlap of the deepest point at the start of that step (m); negative for a pair
    /// apart then that met within the step (a fast crash: the gap it closed).
    pub depth: f64,
    /// How fast the two closed along the normal at the start of that step (m/s, the
    /// fastest point; negative when every point was separating).
    pub approach_speed: f64,
}

/// What a ray met ([`rc_world_raycast`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RcRayHit {
    /// 1 when the ray met ground or a primitive within its range, else 0 (and every
    /// other field 0).
    pub hit: u32,
    /// Unused, keeps the doubles aligned; written 0.
    pub reserved: u32,
    /// Distance along the ray from its origin (m); 0 when the origin is inside a solid.
    pub distance: f64,
    /// The point met (m, world).
    pub point: [f64; 3],
    /// Unit outward normal of the surface there (world).
    pub normal: [f64; 3],
    /// Kf of the surface there.
    pub friction: f64,
}

/// One wheel's state at the end of the last step (all doubles; world frame, SI units).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RcWheelState {
    /// 1 when the wheel touched the ground in the last step, else 0.
    pub in_contact: f64,
    /// Spring compression d (m, >= 0).
    pub compression: f64,
    /// Mount to wheel centre along body -z (m).
    pub suspension_length: f64,
    /// Normal load (N, >= 0).
    pub load: f64,
    /// Contact point (m, world).
    pub contact_point: [f64; 3],
    /// Unit ground normal at the contact (world).
    pub contact_normal: [f64; 3],
    /// Kf of the ground under the wheel.
    pub surface_friction: f64,
    /// Tyre force in the ground plane at the contact (N, world).
    pub tyre_force: [f64; 3],
    /// |tyre force| / (mu * load): the share of the friction limit in use, in [0, 1]
    /// with the friction limit on (`RcParams::friction_limit` = 1); with it off (the
    /// paper's reading R5) the force is not capped and this goes above 1. 0 when airborne.
    pub friction_used: f64,
    /// Slip angle between the wheel's rolling direction and its contact point's velocity
    /// (rad, in [-pi/2, pi/2], positive when the contact point moves to the tyre's left:
    /// negative at the front wheels in a left turn).
    pub slip_angle: f64,
    /// Road-wheel steering angle (rad, positive = left).
    pub steer_angle: f64,
    /// Rotation about the axle (rad, in [-pi, pi), positive rolls the car forward).
    pub spin_angle: f64,
    /// Angular speed about the axle (rad/s, positive rolls the car forward).
    pub spin_rate: f64,
}

/// A vehicle's state (all doubles; world frame Z-up, SI units).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RcVehicleState {
    /// Centre of mass (m, world).
    pub position: [f64; 3],
    /// Body-to-world rotation, unit quaternion `[x, y, z, w]`.
    pub rotation: [f64; 4],
    /// Velocity of the centre of mass (m/s, world).
    pub velocity: [f64; 3],
    /// Angular velocity (rad/s, world).
    pub angular_velocity: [f64; 3],
    /// Yaw (rad, positive turns left, about world z).
    pub yaw: f64,
    /// Pitch (rad, positive nose down).
    pub pitch: f64,
    /// Roll (rad, positive right side down).
    pub roll: f64,
    /// Speed (m/s).
    pub speed: f64,
    /// Forward speed along the body x axis (m/s, negative in reverse).
    pub forward_speed: f64,
    /// Angle between body up and world up (rad).
    pub tilt: f64,
    /// Time since the car last touched the ground (s).
    pub airborne_time: f64,
    /// Simulated time (s).
    pub time: f64,
    /// Chassis points touching the ground (0-20).
    pub chassis_contacts: f64,
    /// Wheels FL, FR, RL, RR.
    pub wheels: [RcWheelState; 4],
}

/// Vehicle parameters: every field of the core's `VehicleParams` (see its docs for
/// units and valid ranges). Doubles first, then the enumerations as `uint32_t`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RcParams {
    /// Mass (kg).
    pub mass: f64,
    /// Inertia tensor, row-major (kg m^2, body frame).
    pub inertia: [f64; 9],
    /// Wheel mounts FL, FR, RL, RR (m, body frame: x forward, y left, z up; left wheels
    /// at y > 0).
    pub wheel_mounts: [[f64; 3]; 4],
    /// Wheel radius (m).
    pub wheel_radius: f64,
    /// Suspension length at full droop (m).
    pub suspension_rest_length: f64,
    /// Suspension travel before the bump stop (m).
    pub suspension_travel: f64,
    /// Suspension natural frequency (Hz).
    pub suspension_frequency_hz: f64,
    /// Suspension damping ratio.
    pub suspension_damping_ratio: f64,
    /// Ks per wheel (N/m), used with `RC_SPRING_STIFFNESS`.
    pub suspension_stiffness: f64,
    /// Kd per wheel (N s/m), used with `RC_SPRING_STIFFNESS`.
    pub suspension_damping: f64,
    /// Road-wheel angle at full steer (rad).
    pub max_steer_angle: f64,
    /// Ka, cornering-force constant (1/m).
    pub cornering_constant: f64,
    /// Tyre grip multiplier on the surface's Kf.
    pub tyre_grip: f64,
    /// E, propulsion force at full throttle on mu = 1 (N).
    pub drive_force: f64,
    /// Total brake force (N).
    pub brake_force: f64,
    /// Front share of the brake force.
    pub brake_front_share: f64,
    /// Handbrake force on the rear axle (N).
    pub handbrake_force: f64,
    /// Kr, air-resistance constant (kg/m).
    pub drag_constant: f64,
    /// Rolling-resistance coefficient.
    pub rolling_resistance: f64,
    /// Chassis box centre (m, body frame).
    pub chassis_center: [f64; 3],
    /// Chassis box half extents (m).
    pub chassis_half_extents: [f64; 3],
    /// Chassis contact frequency (Hz).
    pub chassis_contact_frequency_hz: f64,
    /// Chassis contact damping ratio.
    pub chassis_contact_damping_ratio: f64,
    /// Body-ground friction multiplier.
    pub chassis_friction: f64,
    /// Gravity (m/s^2, world, Z up: the presets' is (0, 0, -9.80665)); magnitude in
    /// [0.1, 100] and pointing down (z < 0), else `RC_STATUS_INVALID_PARAMS`.
    pub gravity: [f64; 3],
    /// Share of Ackermann geometry in the steering, 0-1.
    pub ackermann: f64,
    /// Low-speed floor of the speed in eq. (5) (m/s; 0 = the paper).
    pub cornering_speed_floor: f64,
    /// Front axle's anti-roll bar (N/m of compression difference between its wheels;
    /// 0 = none, as in the paper).
    pub anti_roll_stiffness_front: f64,
    /// Rear axle's anti-roll bar (N/m; 0 = none).
    pub anti_roll_stiffness_rear: f64,
    /// `RC_SPRING_*`.
    pub spring_mode: u32,
    /// `RC_DRIVE_*`.
    pub drive: u32,
    /// `RC_GROUND_PER_WHEEL`, `RC_GROUND_THREE_CONTACT` or `RC_GROUND_WHEEL_DISC`
    /// (reading R1).
    pub ground_plane: u32,
    /// `RC_DAMPING_*` (reading R2).
    pub damping_velocity: u32,
    /// Reading R5: 1 = friction limit on (project), 0 = off (paper).
    pub friction_limit: u32,
    /// Unused, keeps the size a multiple of 8; must be 0 (anything else is
    /// `RC_STATUS_INVALID_PARAMS`, so a later version can give it a meaning).
    pub reserved: u32,
}

/// The grid the terrain is drawn on: a heightfield's own grid, or a grid sampled over
/// a plane. Vertex (i, j) is at `origin + (i, j) * cell_size`, index `j * nx + i`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RcTerrainGrid {
    /// World x, y of vertex (0, 0) (m).
    pub origin: [f64; 2],
    /// Vertex spacing (m).
    pub cell_size: f64,
    /// Lowest and highest base-ground height on the grid (m).
    pub min_height: f64,
    /// See `min_height`.
    pub max_height: f64,
    /// Vertices along x.
    pub nx: u32,
    /// Vertices along y.
    pub ny: u32,
    /// `RC_GROUND_*`.
    pub kind: u32,
    /// Number of surfaces in the palette (indices written by
    /// [`rc_world_terrain_surfaces`] are below it).
    pub surface_count: u32,
}

/// A friction map's grid, for [`rc_world_set_surface_map`]: `nx` x `ny` square cells,
/// cell (i, j) covering world x in [origin[0] + i c, origin[0] + (i + 1) c) and y
/// likewise (c = `cell_size`), index `j * nx + i`; points off the grid read `outside`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RcSurfaceMap {
    /// World x, y of the corner of cell (0, 0) (m).
    pub origin: [f64; 2],
    /// Edge length of a cell (m), finite and > 0.
    pub cell_size: f64,
    /// Cells along x.
    pub nx: u32,
    /// Cells along y.
    pub ny: u32,
    /// Palette index of the surface off the grid.
    pub outside: u32,
}

/// A surface of the friction palette.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RcSurface {
    /// Kf.
    pub friction: f64,
    /// Name, NUL-terminated UTF-8 ("asphalt", "ice", ...).
    pub name: [u8; 32],
}

/// A solid primitive on the ground (all doubles).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RcPrimitive {
    /// `RC_PRIMITIVE_*` as a double.
    pub kind: f64,
    /// Box: centre. Ramp: centre of the low front edge (m, world).
    pub position: [f64; 3],
    /// Box: rotation `[x, y, z, w]`. Ramp: about z by `heading`.
    pub rotation: [f64; 4],
    /// Box: half extents (m). Ramp: length, width, height (m).
    pub size: [f64; 3],
    /// Kf of its surface.
    pub friction: f64,
}

impl RcPrimitive {
    /// The C description of a core primitive (what [`rc_world_primitive`] writes).
    pub fn from_primitive(p: &Primitive) -> RcPrimitive {
        use rollcage::terrain::Shape;
        let friction = p.surface().friction;
        match p.shape() {
            Shape::Box {
                center,
                half_extents,
                rotation,
            } => RcPrimitive {
                kind: RC_PRIMITIVE_BOX as f64,
                position: center.to_array(),
                rotation: rotation.to_array(),
                size: half_extents.to_array(),
                friction,
            },
            Shape::Ramp {
                start,
                heading,
                length,
                width,
                height,
            } => RcPrimitive {
                kind: RC_PRIMITIVE_RAMP as f64,
                position: start.to_array(),
                rotation: Quat::from_axis_angle(Vec3::Z, heading).to_array(),
                size: [length, width, height],
                friction,
            },
        }
    }
}

/// Doubles at the start of [`RcParams`]; its `uint32_t` enumerations follow.
pub const RC_PARAMS_DOUBLES: usize = 54;
/// `uint32_t` fields at the end of [`RcParams`].
pub const RC_PARAMS_WORDS: usize = 6;
const _: () = assert!(
    std::mem::size_of::<RcParams>() == RC_PARAMS_DOUBLES * 8 + RC_PARAMS_WORDS * 4
        && std::mem::align_of::<RcParams>() == 8
);

impl RcParams {
    /// The struct as its C memory image: the doubles, then the `uint32_t` fields, in
    /// declaration order (how the wasm viewer reads and writes it through typed arrays).
    pub fn to_words(&self) -> ([f64; RC_PARAMS_DOUBLES], [u32; RC_PARAMS_WORDS]) {
        let base = (self as *const RcParams).cast::<u8>();
        // SAFETY: RcParams is repr(C), 8-aligned, made of RC_PARAMS_DOUBLES f64 followed
        // by RC_PARAMS_WORDS u32 with no padding (the assertion above), and `self` is a
        // live reference, so both reads stay inside it and are aligned.
        unsafe {
            (
                std::ptr::read(base.cast::<[f64; RC_PARAMS_DOUBLES]>()),
                std::ptr::read(
                    base.add(RC_PARAMS_DOUBLES * 8)
                        .cast::<[u32; RC_PARAMS_WORDS]>(),
                ),
            )
        }
    }
}

// ---------------------------------------------------------------------------------
// Errors and the boundary guard.

/// An error on its way to the caller.
pub(crate) struct Error {
    code: RcStatus,
    message: String,
}

impl Error {
    pub(crate) fn new(code: RcStatus, message: impl Into<String>) -> Error {
        Error {
            code,
            message: message.into(),
        }
    }
}

pub(crate) type Result<T> = std::result::Result<T, Error>;

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    let clean: String = message.chars().filter(|&c| c != '\0').collect();
    let c = CString::new(clean).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

/// Runs `f` at the boundary: maps errors to codes, catches panics.
fn guard(f: impl FnOnce() -> Result<()>) -> RcStatus {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => RcStatus::Ok,
        Ok(Err(e)) => {
            set_last_error(&e.message);
            e.code
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            set_last_error(&format!("internal error (caught panic): {what}"));
            RcStatus::Internal
        }
    }
}

fn null(what: &str) -> Error {
    Error::new(RcStatus::NullPointer, format!("`{what}` is null"))
}

/// A pointer the library will dereference as `T`: not null, and aligned for `T`.
fn check_ptr<T>(ptr: *const T, what: &str) -> Result<()> {
    if ptr.is_null() {
        return Err(null(what));
    }
    if (ptr as usize) % std::mem::align_of::<T>() != 0 {
        return Err(Error::new(
            RcStatus::InvalidArgument,
            format!("`{what}` is not aligned to {}", std::mem::align_of::<T>()),
        ));
    }
    Ok(())
}

/// A checked `&mut T` from an out pointer with the caller's `size`.
unsafe fn out_struct<'a, T>(ptr: *mut T, size: usize, what: &str) -> Result<&'a mut T> {
    check_size::<T>(size, what)?;
    check_ptr(ptr, what)?;
    Ok(&mut *ptr)
}

/// A checked copy of `*ptr` with the caller's `size`.
unsafe fn in_struct<T: Copy>(ptr: *const T, size: usize, what: &str) -> Result<T> {
    check_size::<T>(size, what)?;
    if ptr.is_null() {
        return Err(null(what));
    }
    Ok(std::ptr::read_unaligned(ptr))
}

fn check_size<T>(size: usize, what: &str) -> Result<()> {
    if size != std::mem::size_of::<T>() {
        return Err(Error::new(
            RcStatus::WrongSize,
            format!(
                "`{what}`: size {size} given, this library's struct is {} bytes (ABI {RC_ABI_VERSION})",
                std::mem::size_of::<T>()
            ),
        ));
    }
    Ok(())
}

/// A checked plain out value (handle, count, flag).
unsafe fn out_value<'a, T>(ptr: *mut T, what: &str) -> Result<&'a mut T> {
    out_struct(ptr, std::mem::size_of::<T>(), what)
}

/// A checked mutable slice of `needed` elements from a buffer of `len` elements.
unsafe fn out_slice<'a, T>(
    ptr: *mut T,
    len: usize,
    needed: usize,
    what: &str,
) -> Result<&'a mut [T]> {
    check_ptr(ptr, what)?;
    if len < needed {
        return Err(Error::new(
            RcStatus::BufferTooSmall,
            format!("`{what}` holds {len} elements, {needed} needed"),
        ));
    }
    Ok(std::slice::from_raw_parts_mut(ptr, needed))
}

/// A checked shared slice of `len` elements (alignment checked; a null pointer is an
/// error even for `len == 0`).
unsafe fn in_slice<'a, T>(ptr: *const T, len: usize, what: &str) -> Result<&'a [T]> {
    check_ptr(ptr, what)?;
    Ok(std::slice::from_raw_parts(ptr, len))
}

/// A checked UTF-8 string from a pointer and a length in bytes (no NUL needed).
unsafe fn in_str<'a>(ptr: *const c_char, len: usize, what: &str) -> Result<&'a str> {
    if ptr.is_null() {
        return Err(null(what));
    }
    if len > 4096 {
        return Err(Error::new(
            RcStatus::InvalidArgument,
            format!("`{what}` is {len} bytes long, at most 4096 allowed"),
        ));
    }
    let bytes = std::slice::from_raw_parts(ptr as *const u8, len);
    // A length that counts the terminator (`sizeof "demo"` rather than `strlen`) is the
    // usual slip; the message, which cannot show a NUL, would read "no scene `demo`".
    if let Some(at) = bytes.iter().position(|&b| b == 0) {
        return Err(Error::new(
            RcStatus::InvalidArgument,
            format!(
                "`{what}` has a NUL byte at index {at} of its {len}: give the length without \
                 the terminator (strlen, not sizeof)"
            ),
        ));
    }
    std::str::from_utf8(bytes)
        .map_err(|_| Error::new(RcStatus::InvalidArgument, format!("`{what}` is not UTF-8")))
}

fn finite(v: f64, what: &str) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::new(
            RcStatus::InvalidArgument,
            format!("`{what}` = {v} is not finite"),
        ))
    }
}

// ---------------------------------------------------------------------------------
// Conversions between the C structs and the core's types.

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::from_array(a)
}

impl RcParams {
    /// The C struct of core parameters.
    pub fn from_params(p: &VehicleParams) -> RcParams {
        let mut inertia = [0.0; 9];
        for r in 0..3 {
            for c in 0..3 {
                inertia[3 * r + c] = p.inertia_b.rows[r][c];
            }
        }
        RcParams {
            mass: p.mass,
            inertia,
            wheel_mounts: p.wheel_mounts_b.map(|m| m.to_array()),
            wheel_radius: p.wheel_radius,
            suspension_rest_length: p.suspension_rest_length,
            suspension_travel: p.suspension_travel,
            suspension_frequency_hz: p.suspension_frequency_hz,
            suspension_damping_ratio: p.suspension_damping_ratio,
            suspension_stiffness: p.suspension_stiffness,
            suspension_damping: p.suspension_damping,
            max_steer_angle: p.max_steer_angle,
            cornering_constant: p.cornering_constant,
            tyre_grip: p.tyre_grip,
            drive_force: p.drive_force,
            brake_force: p.brake_force,
            brake_front_share: p.brake_front_share,
            handbrake_force: p.handbrake_force,
            drag_constant: p.drag_constant,
            rolling_resistance: p.rolling_resistance,
            chassis_center: p.chassis.center_b.to_array(),
            chassis_half_extents: p.chassis.half_extents.to_array(),
            chassis_contact_frequency_hz: p.chassis_contact_frequency_hz,
            chassis_contact_damping_ratio: p.chassis_contact_damping_ratio,
            chassis_friction: p.chassis_friction,
            gravity: p.gravity_w.to_array(),
            ackermann: p.ackermann,
            cornering_speed_floor: p.readings.cornering_speed_floor,
            anti_roll_stiffness_front: p.anti_roll_stiffness_front,
            anti_roll_stiffness_rear: p.anti_roll_stiffness_rear,
            spring_mode: match p.spring_mode {
                SpringMode::FrequencyAndDamping => RC_SPRING_FREQUENCY,
                SpringMode::StiffnessAndDamping => RC_SPRING_STIFFNESS,
            },
            drive: match p.drive {
                DriveLayout::Front => RC_DRIVE_FRONT,
                DriveLayout::Rear => RC_DRIVE_REAR,
                DriveLayout::All => RC_DRIVE_ALL,
            },
            ground_plane: match p.readings.ground_plane {
                GroundPlaneReading::PerWheel => RC_GROUND_PER_WHEEL,
                GroundPlaneReading::ThreeContactPlane => RC_GROUND_THREE_CONTACT,
                GroundPlaneReading::WheelDisc => RC_GROUND_WHEEL_DISC,
            },
            damping_velocity: match p.readings.damping_velocity {
                DampingVelocityReading::ContactPoint => RC_DAMPING_CONTACT_POINT,
                DampingVelocityReading::BodyLinear => RC_DAMPING_BODY_LINEAR,
            },
            friction_limit: p.readings.friction_limit as u32,
            reserved: 0,
        }
    }

    /// The core parameters (not yet validated: the model does that), or an error naming
    /// a bad enumeration field.
    pub(crate) fn to_params(self) -> Result<VehicleParams> {
        let bad = |field: &str, v: u32| {
            Error::new(
                RcStatus::InvalidParams,
                format!("invalid vehicle parameter `{field}`: {v} is not one of its constants"),
            )
        };
        if self.reserved != 0 {
            // Refused now so that a later version can give the field a meaning without
            // hosts that wrote garbage there changing behaviour.
            return Err(Error::new(
                RcStatus::InvalidParams,
                format!("RcParams.reserved must be 0, not {}", self.reserved),
            ));
        }
        let mut inertia = Mat3::ZERO;
        for r in 0..3 {
            for c in 0..3 {
                inertia.rows[r][c] = self.inertia[3 * r + c];
            }
        }
        Ok(VehicleParams {
            mass: self.mass,
            inertia_b: inertia,
            wheel_mounts_b: self.wheel_mounts.map(v3),
            wheel_radius: self.wheel_radius,
            suspension_rest_length: self.suspension_rest_length,
            suspension_travel: self.suspension_travel,
            spring_mode: match self.spring_mode {
                RC_SPRING_FREQUENCY => SpringMode::FrequencyAndDamping,
                RC_SPRING_STIFFNESS => SpringMode::StiffnessAndDamping,
                v => return Err(bad("spring_mode", v)),
            },
            suspension_frequency_hz: self.suspension_frequency_hz,
            suspension_damping_ratio: self.suspension_damping_ratio,
            suspension_stiffness: self.suspension_stiffness,
            suspension_damping: self.suspension_damping,
            anti_roll_stiffness_front: self.anti_roll_stiffness_front,
            anti_roll_stiffness_rear: self.anti_roll_stiffness_rear,
            max_steer_angle: self.max_steer_angle,
            ackermann: self.ackermann,
            cornering_constant: self.cornering_constant,
            tyre_grip: self.tyre_grip,
            drive_force: self.drive_force,
            drive: match self.drive {
                RC_DRIVE_FRONT => DriveLayout::Front,
                RC_DRIVE_REAR => DriveLayout::Rear,
                RC_DRIVE_ALL => DriveLayout::All,
                v => return Err(bad("drive", v)),
            },
            brake_force: self.brake_force,
            brake_front_share: self.brake_front_share,
            handbrake_force: self.handbrake_force,
            drag_constant: self.drag_constant,
            rolling_resistance: self.rolling_resistance,
            chassis: ChassisBox {
                center_b: v3(self.chassis_center),
                half_extents: v3(self.chassis_half_extents),
            },
            chassis_contact_frequency_hz: self.chassis_contact_frequency_hz,
            chassis_contact_damping_ratio: self.chassis_contact_damping_ratio,
            chassis_friction: self.chassis_friction,
            gravity_w: v3(self.gravity),
            readings: ModelReadings {
                ground_plane: match self.ground_plane {
                    RC_GROUND_PER_WHEEL => GroundPlaneReading::PerWheel,
                    RC_GROUND_THREE_CONTACT => GroundPlaneReading::ThreeContactPlane,
                    RC_GROUND_WHEEL_DISC => GroundPlaneReading::WheelDisc,
                    v => return Err(bad("ground_plane", v)),
                },
                damping_velocity: match self.damping_velocity {
                    RC_DAMPING_CONTACT_POINT => DampingVelocityReading::ContactPoint,
                    RC_DAMPING_BODY_LINEAR => DampingVelocityReading::BodyLinear,
                    v => return Err(bad("damping_velocity", v)),
                },
                friction_limit: match self.friction_limit {
                    0 => false,
                    1 => true,
                    v => return Err(bad("friction_limit", v)),
                },
                cornering_speed_floor: self.cornering_speed_floor,
            },
        })
    }
}

impl RcControls {
    /// The core controls, clamped, or `RC_STATUS_INVALID_ARGUMENT` naming the first NaN
    /// field (`reverse` included: NaN is neither 0 nor "any other value").
    pub(crate) fn to_controls(self) -> Result<Controls> {
        let c = Controls {
            throttle: self.throttle,
            brake: self.brake,
            steer: self.steer,
            handbrake: self.handbrake,
            reverse: self.reverse != 0.0,
        }
        .validated()
        .map_err(|e| Error::new(RcStatus::InvalidArgument, e.to_string()))?;
        if self.reverse.is_nan() {
            return Err(Error::new(
                RcStatus::InvalidArgument,
                "control `reverse` is NaN".to_string(),
            ));
        }
        Ok(c)
    }
}

impl RcVehicleState {
    /// The C struct of a core state.
    pub fn from_state(s: &VehicleState) -> RcVehicleState {
        let (yaw, pitch, roll) = s.yaw_pitch_roll();
        RcVehicleState {
            position: s.position_w.to_array(),
            rotation: s.rotation_wb.to_array(),
            velocity: s.velocity_w.to_array(),
            angular_velocity: s.angular_velocity_w.to_array(),
            yaw,
            pitch,
            roll,
            speed: s.speed(),
            forward_speed: s.forward_speed(),
            tilt: s.tilt(),
            airborne_time: s.airborne_time,
            time: s.time,
            chassis_contacts: s.chassis_contacts as f64,
            wheels: s.wheels.map(|w| RcWheelState {
                in_contact: if w.in_contact { 1.0 } else { 0.0 },
                compression: w.compression,
                suspension_length: w.suspension_length,
                load: w.load,
                contact_point: w.contact_point_w.to_array(),
                contact_normal: w.contact_normal_w.to_array(),
                surface_friction: w.surface_friction,
                tyre_force: w.tyre_force_w.to_array(),
                friction_used: w.friction_used,
                slip_angle: w.slip_angle,
                steer_angle: w.steer_angle,
                spin_angle: w.spin_angle,
                spin_rate: w.spin_rate,
            }),
        }
    }
}

// ---------------------------------------------------------------------------------
// Exports: library, names, memory.

/// The ABI version ([`RC_ABI_VERSION`]).
#[no_mangle]
pub extern "C" fn rc_abi_version() -> u32 {
    RC_ABI_VERSION
}

/// The message of the last failed call on this thread, NUL-terminated UTF-8; empty
/// before any failure. Valid until the next failing call on the same thread. Never null.
#[no_mangle]
pub extern "C" fn rc_last_error_message() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

static SCENE_NAMES: [&std::ffi::CStr; 6] = [
    c"flat",
    c"hills",
    c"slope15",
    c"ramp_jump",
    c"demo",
    c"overpass",
];
static PRESET_NAMES: [&std::ffi::CStr; 3] = [c"sedan", c"suv", c"buggy"];

/// Number of built-in scenes.
#[no_mangle]
pub extern "C" fn rc_scene_count() -> u32 {
    SCENE_NAMES.len() as u32
}

/// Name of built-in scene `index` (static, NUL-terminated), or null past the end.
#[no_mangle]
pub extern "C" fn rc_scene_name(index: u32) -> *const c_char {
    SCENE_NAMES
        .get(index as usize)
        .map_or(std::ptr::null(), |s| s.as_ptr())
}

/// Number of vehicle presets.
#[no_mangle]
pub extern "C" fn rc_preset_count() -> u32 {
    PRESET_NAMES.len() as u32
}

/// Name of preset `index` (static, NUL-terminated), or null past the end.
#[no_mangle]
pub extern "C" fn rc_preset_name(index: u32) -> *const c_char {
    PRESET_NAMES
        .get(index as usize)
        .map_or(std::ptr::null(), |s| s.as_ptr())
}

/// Allocates `size` bytes aligned to 8 (for wasm hosts, which have no malloc of their
/// own); null when `size` is 0 or too large. Free with [`rc_free`] and the same size.
#[no_mangle]
pub extern "C" fn rc_alloc(size: usize) -> *mut u8 {
    let Ok(layout) = std::alloc::Layout::from_size_align(size, 8) else {
        return std::ptr::null_mut();
    };
    if size == 0 {
        return std::ptr::null_mut();
    }
    // SAFETY: the layout has a non-zero size.
    unsafe { std::alloc::alloc_zeroed(layout) }
}

/// Frees memory from [`rc_alloc`]; `size` must be the size it was allocated with.
/// Null is ignored.
#[no_mangle]
pub unsafe extern "C" fn rc_free(ptr: *mut u8, size: usize) {
    if ptr.is_null() || size == 0 {
        return;
    }
    if let Ok(layout) = std::alloc::Layout::from_size_align(size, 8) {
        std::alloc::dealloc(ptr, layout);
    }
}

/// Writes the parameters of preset `name` (`name_len` bytes of UTF-8, no NUL needed;
/// a NUL among them, a length that counts the terminator, is
/// `RC_STATUS_INVALID_ARGUMENT`) into `out`; `size` must be `sizeof(RcParams)`.
#[no_mangle]
pub unsafe extern "C" fn rc_params_preset(
    name: *const c_char,
    name_len: usize,
    out: *mut RcParams,
    size: usize,
) -> RcStatus {
    guard(|| {
        let name = in_str(name, name_len, "name")?;
        let out = out_struct(out, size, "out")?;
        let p = VehicleParams::preset(name).ok_or_else(|| {
            Error::new(
                RcStatus::UnknownName,
                format!("no preset `{name}` (presets: sedan, suv, buggy)"),
            )
        })?;
        *out = RcParams::from_params(&p);
        Ok(())
    })
}

/// Sets the model readings of `params` to the paper-literal ones when `paper` is
/// non-zero, else to the project's: the core's `ModelReadings::paper()` or
/// `ModelReadings::default()`, which is four fields. The three readings `ground_plane`
/// (R1: `RC_GROUND_THREE_CONTACT` / `RC_GROUND_PER_WHEEL`), `damping_velocity` (R2:
/// `RC_DAMPING_BODY_LINEAR` / `RC_DAMPING_CONTACT_POINT`) and `friction_limit` (R5: 0 / 1),
/// and `cornering_speed_floor` (m/s: 0, the paper's bare `v^2` of eq. (5) / 5, the
/// project's low-speed floor), which is part of the same reading set. Every other field
/// is left as it was.
#[no_mangle]
pub unsafe extern "C" fn rc_params_set_paper_readings(
    params: *mut RcParams,
    size: usize,
    paper: u32,
) -> RcStatus {
    guard(|| {
        let p = out_struct(params, size, "params")?;
        let r = if paper != 0 {
            ModelReadings::paper()
        } else {
            ModelReadings::default()
        };
        let q = RcParams::from_params(&VehicleParams {
            readings: r,
            ..VehicleParams::sedan()
        });
        p.ground_plane = q.ground_plane;
        p.damping_velocity = q.damping_velocity;
        p.friction_limit = q.friction_limit;
        p.cornering_speed_floor = q.cornering_speed_floor;
        Ok(())
    })
}

/// Checks `params` as the simulation would: `RC_STATUS_INVALID_PARAMS` and a message
/// naming the first bad field, or OK.
#[no_mangle]
pub unsafe extern "C" fn rc_params_validate(params: *const RcParams, size: usize) -> RcStatus {
    guard(|| {
        let p = in_struct(params, size, "params")?.to_params()?;
        p.validate()
            .map_err(|e| Error::new(RcStatus::InvalidParams, e.to_string()))
    })
}

// ---------------------------------------------------------------------------------
// Exports: worlds.

/// Creates a world on built-in scene `scene` (`scene_len` bytes of UTF-8, no NUL among
/// them: `strlen`, not `sizeof`; see [`rc_scene_name`]) with the sedan preset and no
/// vehicles; writes its handle to `out`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_create(
    scene: *const c_char,
    scene_len: usize,
    out: *mut RcWorld,
) -> RcStatus {
    guard(|| {
        let name = in_str(scene, scene_len, "scene")?;
        let out = out_value(out, "out")?;
        let terrain = scenes::by_name(name).ok_or_else(|| {
            Error::new(
                RcStatus::UnknownName,
                format!("no scene `{name}` (scenes: {})", scenes::NAMES.join(", ")),
            )
        })?;
        *out = registry::insert(World::new(terrain))?;
        Ok(())
    })
}

/// Creates a world on your own terrain, with the sedan preset and no vehicles; writes
/// its handle to `out`.
///
/// - `grid`: the heightfield's `origin` (m, world x and y of vertex (0, 0)),
///   `cell_size` (m, > 0), `nx` and `ny` (vertices along x and y, each >= 2); its other
///   fields are ignored (they are outputs of [`rc_world_terrain_grid`]).
/// - `heights`: `nx * ny` heights (m, world z), row-major with x fastest (vertex
///   `(i, j)` at `heights[j * nx + i]`), all finite; `heights_len` must be `nx * ny`.
/// - `surfaces`: null for one surface everywhere (the palette's first: asphalt with the
///   standard palette), or `nx * ny` palette indices, one per vertex; the surface of
///   vertex `(i, j)` covers the square of side `cell_size` centred on it.
/// - `palette`: null for the standard palette (`rc_world_surface` of a built-in scene
///   lists it: 0 asphalt .. 5 ice), or `palette_count` (1-256) surfaces of
///   `palette_size` bytes (`sizeof(RcSurface)`), each with Kf in [0, 1]; a name that is a
///   standard surface's keeps it, any other reads back as "custom". With `surfaces` null
///   only the palette's first surface is kept, as for a mesh without
///   `triangle_surfaces`.
/// - `primitives`: `primitive_count` solids (null when 0), each of `primitive_size`
///   bytes (`sizeof(RcPrimitive)`), as [`rc_world_primitive`] writes them.
///
/// Bad input (sizes, non-finite heights, an unknown surface index, a degenerate
/// primitive) gives `RC_STATUS_INVALID_ARGUMENT` or `RC_STATUS_WRONG_SIZE` and a message
/// naming it; nothing is created.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // one flat C call; a struct of pointers is no clearer
pub unsafe extern "C" fn rc_world_create_heightfield(
    grid: *const RcTerrainGrid,
    grid_size: usize,
    heights: *const f64,
    heights_len: usize,
    surfaces: *const u8,
    palette: *const RcSurface,
    palette_count: usize,
    palette_size: usize,
    primitives: *const RcPrimitive,
    primitive_count: usize,
    primitive_size: usize,
    out: *mut RcWorld,
) -> RcStatus {
    guard(|| {
        let g = in_struct(grid, grid_size, "grid")?;
        let out = out_value(out, "out")?;
        let invalid = |m: String| Error::new(RcStatus::InvalidArgument, m);
        let (nx, ny) = (g.nx as usize, g.ny as usize);
        let count = nx
            .checked_mul(ny)
            .filter(|&c| c <= 1 << 26)
            .ok_or_else(|| {
                invalid(format!(
                    "grid: {nx} x {ny} vertices is too many (at most 2^26)"
                ))
            })?;
        if heights_len != count {
            return Err(invalid(format!(
                "heights: {heights_len} given, nx * ny = {count} needed"
            )));
        }
        let heights = in_slice(heights, count, "heights")?.to_vec();
        let hf = Heightfield::new(nx, ny, g.cell_size, g.origin, heights)
            .map_err(|e| invalid(e.to_string()))?;
        let mut terrain = Terrain::heightfield(hf);
        let custom_palette = !palette.is_null();
        let palette = checked_palette(palette, palette_count, palette_size)?;
        if surfaces.is_null() {
            // One surface everywhere, the palette's first, as for a mesh. The standard
            // palette's first is asphalt, the terrain's own default, so that case is left
            // as it is.
            if custom_palette {
                terrain = terrain
                    .with_surface(palette[0])
                    .map_err(|e| invalid(format!("palette: {e}")))?;
            }
        } else {
            let cells = in_slice(surfaces, count, "surfaces")?;
            let half = 0.5 * g.cell_size;
            let mut map = FrictionMap::standard(
                [g.origin[0] - half, g.origin[1] - half],
                g.cell_size,
                nx,
                ny,
            )
            .map_err(|e| invalid(format!("surfaces: {e}")))?;
            map.cells.copy_from_slice(cells);
            map.palette = palette;
            terrain = terrain
                .with_friction_map(map)
                .map_err(|e| invalid(format!("surfaces: {e}")))?;
        }
        add_primitives(&mut terrain, primitives, primitive_count, primitive_size)?;
        *out = registry::insert(World::new(terrain))?;
        Ok(())
    })
}

/// The palette a terrain call was given: the standard one for null, else `count` (1-256)
/// surfaces of `size` bytes each (Kf unchecked: [`checked_palette`] checks it).
unsafe fn palette_from_c(
    palette: *const RcSurface,
    count: usize,
    size: usize,
) -> Result<Vec<Surface>> {
    if palette.is_null() {
        return Ok(Surface::STANDARD.to_vec());
    }
    check_size::<RcSurface>(size, "palette")?;
    if !(1..=256).contains(&count) {
        return Err(Error::new(
            RcStatus::InvalidArgument,
            format!("palette: {count} surfaces given, 1 to 256 allowed"),
        ));
    }
    Ok(in_slice(palette, count, "palette")?
        .iter()
        .map(surface_from_c)
        .collect())
}

/// [`palette_from_c`] with every surface's Kf checked to lie in [0, 1]: the palette of
/// any terrain call, whether or not anything indexes it.
unsafe fn checked_palette(
    palette: *const RcSurface,
    count: usize,
    size: usize,
) -> Result<Vec<Surface>> {
    let palette = palette_from_c(palette, count, size)?;
    if let Some((k, s)) = palette
        .iter()
        .enumerate()
        .find(|(_, s)| !s.has_valid_friction())
    {
        return Err(Error::new(
            RcStatus::InvalidArgument,
            format!("palette: surface {k} has Kf {}, outside [0, 1]", s.friction),
        ));
    }
    Ok(palette)
}

/// Adds `count` primitives of `size` bytes each (null when 0) to `terrain`, checked as
/// [`rc_world_create_heightfield`] documents.
unsafe fn add_primitives(
    terrain: &mut Terrain,
    primitives: *const RcPrimitive,
    count: usize,
    size: usize,
) -> Result<()> {
    if count == 0 {
        return Ok(());
    }
    let invalid = |m: String| Error::new(RcStatus::InvalidArgument, m);
    check_size::<RcPrimitive>(size, "primitives")?;
    if count > 4096 {
        return Err(invalid(format!("primitives: {count} given, at most 4096")));
    }
    let prims = in_slice(primitives, count, "primitives")?;
    for (k, p) in prims.iter().enumerate() {
        let prim = primitive_from_c(p).map_err(|m| invalid(format!("primitive {k}: {m}")))?;
        terrain.add_primitive(prim);
    }
    Ok(())
}

/// Creates a world on a triangle mesh of your own (bridges, overhangs, walls: ground a
/// heightfield cannot hold), with the sedan preset and no vehicles; writes its handle to
/// `out`.
///
/// - `vertices`: `vertices_len` doubles, x, y, z of each vertex (m, world, Z up), all
///   finite; `vertices_len` a multiple of 3.
/// - `indices`: `indices_len` vertex indices, three per triangle, counter-clockwise seen
///   from the side the ground faces (the triangle's outward normal follows the
///   right-hand rule); `indices_len` a multiple of 3. Triangles of zero area are kept
///   but have no surface; at least one must have an area.
/// - `thickness`: how far behind each triangle the solid reaches (m, finite, > 0;
///   `RC_DEFAULT_MESH_THICKNESS` is 1 m). Leave more clearance than that under a
///   single-sided sheet, or close it with a bottom face (docs/ffi.md).
/// - `triangle_surfaces`: null for one surface everywhere (the palette's first), or
///   `indices_len / 3` palette indices, one per triangle: an ice patch on a bridge, a
///   gravel ramp.
/// - `palette`: null for the standard palette (0 asphalt .. 5 ice), or `palette_count`
///   (1-256) surfaces of `palette_size` bytes (`sizeof(RcSurface)`), each with Kf in
///   [0, 1], as for [`rc_world_create_heightfield`].
/// - `primitives`: `primitive_count` boxes and ramps (null when 0), each of
///   `primitive_size` bytes, as for [`rc_world_create_heightfield`].
///
/// Bad input gives `RC_STATUS_INVALID_ARGUMENT` or `RC_STATUS_WRONG_SIZE` and a message
/// naming it (the vertex or triangle); nothing is created.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // one flat C call, like rc_world_create_heightfield
pub unsafe extern "C" fn rc_world_create_mesh(
    vertices: *const f64,
    vertices_len: usize,
    indices: *const u32,
    indices_len: usize,
    thickness: f64,
    triangle_surfaces: *const u8,
    palette: *const RcSurface,
    palette_count: usize,
    palette_size: usize,
    primitives: *const RcPrimitive,
    primitive_count: usize,
    primitive_size: usize,
    out: *mut RcWorld,
) -> RcStatus {
    guard(|| {
        let out = out_value(out, "out")?;
        let invalid = |m: String| Error::new(RcStatus::InvalidArgument, m);
        for (len, what) in [(vertices_len, "vertices"), (indices_len, "indices")] {
            if len % 3 != 0 || len > 3 << 26 {
                return Err(invalid(format!(
                    "{what}: {len} given, a multiple of 3 up to 3 * 2^26 needed"
                )));
            }
        }
        let v = in_slice(vertices, vertices_len, "vertices")?;
        let vertices = v
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect();
        let t = in_slice(indices, indices_len, "indices")?;
        let triangles = t.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let mesh = TriangleMesh::with_thickness(vertices, triangles, thickness)
            .map_err(|e| invalid(e.to_string()))?;
        let palette = checked_palette(palette, palette_count, palette_size)?;
        let mut terrain = if triangle_surfaces.is_null() {
            Terrain::mesh(mesh)
                .with_surface(palette[0])
                .map_err(|e| invalid(format!("palette: {e}")))?
        } else {
            let of = in_slice(triangle_surfaces, indices_len / 3, "triangle_surfaces")?.to_vec();
            Terrain::mesh(
                mesh.with_surfaces(palette, of)
                    .map_err(|e| invalid(format!("triangle_surfaces: {e}")))?,
            )
        };
        add_primitives(&mut terrain, primitives, primitive_count, primitive_size)?;
        *out = registry::insert(World::new(terrain))?;
        Ok(())
    })
}

/// Gives the world's ground a friction map: patches of ice, gravel or grass by position,
/// on any ground kind but a mesh whose triangles carry their own surfaces (those would
/// win everywhere). For a world without vehicles or added models, right after it is
/// created: its default model, threads, vehicle contact, wheel-vector setting and
/// fixed step are kept.
///
/// - `map`: the grid (`map_size` = `sizeof(RcSurfaceMap)`), with `nx * ny` at most 2^26.
/// - `cells`: `cells_len` = `nx * ny` palette indices, row-major with x fastest.
/// - `palette`: null for the standard palette (0 asphalt .. 5 ice), or `palette_count`
///   (1-256) surfaces of `palette_size` bytes, each with Kf in [0, 1]; every cell and
///   `outside` must index it (a bad `outside` is named as such in the message).
///
/// Bad input, a world that has vehicles or added models, or a mesh with surfaces of its
/// own gives `RC_STATUS_INVALID_ARGUMENT` (or `RC_STATUS_WRONG_SIZE`) with a message,
/// and changes nothing.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // one flat C call, like rc_world_create_heightfield
pub unsafe extern "C" fn rc_world_set_surface_map(
    world: RcWorld,
    map: *const RcSurfaceMap,
    map_size: usize,
    cells: *const u8,
    cells_len: usize,
    palette: *const RcSurface,
    palette_count: usize,
    palette_size: usize,
) -> RcStatus {
    guard(|| {
        let g = in_struct(map, map_size, "map")?;
        let invalid = |m: String| Error::new(RcStatus::InvalidArgument, m);
        let (nx, ny) = (g.nx as usize, g.ny as usize);
        let count = nx
            .checked_mul(ny)
            .filter(|&c| c <= 1 << 26)
            .ok_or_else(|| invalid(format!("map: {nx} x {ny} cells is too many (at most 2^26)")))?;
        if cells_len != count {
            return Err(invalid(format!(
                "cells: {cells_len} given, nx * ny = {count} needed"
            )));
        }
        let outside = u8::try_from(g.outside).map_err(|_| {
            invalid(format!(
                "map: `outside` {} is not a palette index (at most 255)",
                g.outside
            ))
        })?;
        let friction_map = FrictionMap {
            origin: g.origin,
            cell_size: g.cell_size,
            nx,
            ny,
            cells: in_slice(cells, count, "cells")?.to_vec(),
            palette: checked_palette(palette, palette_count, palette_size)?,
            outside,
        };
        registry::with(world, |w| w.set_friction_map(friction_map))
    })
}

/// The core surface an [`RcSurface`] describes (its name kept when it is a standard
/// surface's; the friction range is checked by the friction map's validation).
fn surface_from_c(s: &RcSurface) -> Surface {
    let len = s.name.iter().position(|&b| b == 0).unwrap_or(s.name.len());
    let name = std::str::from_utf8(&s.name[..len]).unwrap_or("");
    let name = Surface::STANDARD
        .iter()
        .find(|q| q.name == name)
        .map_or("custom", |q| q.name);
    Surface {
        name,
        friction: s.friction,
    }
}

/// The core primitive an [`RcPrimitive`] describes, made of asphalt with its friction.
fn primitive_from_c(p: &RcPrimitive) -> core::result::Result<Primitive, String> {
    let v = |a: [f64; 3]| Vec3::new(a[0], a[1], a[2]);
    if !(p.friction >= 0.0 && p.friction <= 1.0) {
        return Err(format!("friction {} is outside [0, 1]", p.friction));
    }
    let surface = Surface::STANDARD
        .iter()
        .copied()
        .find(|s| s.friction == p.friction)
        .unwrap_or(Surface {
            name: "custom",
            friction: p.friction,
        });
    let made = if p.kind == RC_PRIMITIVE_BOX as f64 {
        let [x, y, z, w] = p.rotation;
        Primitive::cuboid(v(p.position), v(p.size), Quat { x, y, z, w }, surface)
    } else if p.kind == RC_PRIMITIVE_RAMP as f64 {
        // Ramps written by `rc_world_primitive` carry their heading as a rotation about z.
        let [_, _, z, w] = p.rotation;
        let heading = 2.0 * rollcage::math::atan2(z, w);
        Primitive::ramp(
            v(p.position),
            heading,
            p.size[0],
            p.size[1],
            p.size[2],
            surface,
        )
    } else {
        return Err(format!(
            "kind {} is neither RC_PRIMITIVE_BOX (0) nor RC_PRIMITIVE_RAMP (1)",
            p.kind
        ));
    };
    made.map_err(|e| e.to_string())
}

/// Destroys a world; its handle becomes invalid (a second destroy is an error).
#[no_mangle]
pub extern "C" fn rc_world_destroy(world: RcWorld) -> RcStatus {
    guard(|| registry::remove(world))
}

/// Writes the parameters of the world's default model (model 0, the one new vehicles
/// get) into `out`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_get_params(
    world: RcWorld,
    out: *mut RcParams,
    size: usize,
) -> RcStatus {
    rc_world_get_model_params(world, 0, out, size)
}

/// Replaces the parameters of the world's default model (model 0), and so of every
/// vehicle on it: all of them unless models were added (validated first; on error
/// nothing changes). Vehicle states are kept as they are.
#[no_mangle]
pub unsafe extern "C" fn rc_world_set_params(
    world: RcWorld,
    params: *const RcParams,
    size: usize,
) -> RcStatus {
    rc_world_set_model_params(world, 0, params, size)
}

/// Writes the parameters of model `model` (0 .. [`rc_world_model_count`]) to `out`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_get_model_params(
    world: RcWorld,
    model: u32,
    out: *mut RcParams,
    size: usize,
) -> RcStatus {
    guard(|| {
        let out = out_struct(out, size, "out")?;
        registry::with(world, |w| {
            *out = RcParams::from_params(&w.model_params(model)?);
            Ok(())
        })
    })
}

/// Replaces the parameters of model `model` (0 is the default model, as
/// [`rc_world_set_params`]), and so of every vehicle on it (validated first; on error
/// nothing changes). Vehicle states are kept as they are: a mixed fleet tuned one kind
/// of car at a time.
#[no_mangle]
pub unsafe extern "C" fn rc_world_set_model_params(
    world: RcWorld,
    model: u32,
    params: *const RcParams,
    size: usize,
) -> RcStatus {
    guard(|| {
        let p = in_struct(params, size, "params")?.to_params()?;
        registry::with(world, |w| w.set_model_params(model, p))
    })
}

/// Adds a vehicle model built from `params` (validated first; on error nothing
/// changes) and writes its index to `*out_model` (1, 2, ...; model 0 is the world's
/// default). Vehicles are put on it with [`rc_vehicle_set_model`]. A world holds at most
/// 256 models (`RC_STATUS_INVALID_ARGUMENT` past that).
#[no_mangle]
pub unsafe extern "C" fn rc_world_add_model(
    world: RcWorld,
    params: *const RcParams,
    size: usize,
    out_model: *mut u32,
) -> RcStatus {
    guard(|| {
        let out = out_value(out_model, "out_model")?;
        let p = in_struct(params, size, "params")?.to_params()?;
        *out = registry::with(world, |w| w.add_model(p))?;
        Ok(())
    })
}

/// Writes the number of models of the world (1 + those added) to `*out`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_model_count(world: RcWorld, out: *mut u32) -> RcStatus {
    guard(|| {
        let out = out_value(out, "out")?;
        *out = registry::with(world, |w| Ok(w.model_count() as u32))?;
        Ok(())
    })
}

/// Puts vehicle `index` on model `model` (from [`rc_world_add_model`], or 0): it keeps
/// its state and steps under that model's parameters from the next step. An index or
/// model out of range is `RC_STATUS_INDEX_OUT_OF_RANGE` and changes nothing.
#[no_mangle]
pub extern "C" fn rc_vehicle_set_model(world: RcWorld, index: u32, model: u32) -> RcStatus {
    guard(|| registry::with(world, |w| w.set_vehicle_model(index, model)))
}

/// Writes the model index of vehicle `index` to `*out`.
#[no_mangle]
pub unsafe extern "C" fn rc_vehicle_model(world: RcWorld, index: u32, out: *mut u32) -> RcStatus {
    guard(|| {
        let out = out_value(out, "out")?;
        *out = registry::with(world, |w| w.vehicle_model(index))?;
        Ok(())
    })
}

/// Sets the number of vehicles. New ones are placed at rest on the ground at the
/// origin facing +x, all in one spot; removed ones are dropped from the end. With
/// vehicle contact on ([`rc_world_set_vehicle_contact`]), place the new ones apart
/// ([`rc_vehicle_place`]) before the next step: boxes stacked in one spot push each
/// other apart at once (100 cars: car 0 at 985 m/s after 11 steps of 1/240 s, measured
/// from C).
#[no_mangle]
pub extern "C" fn rc_world_set_vehicle_count(world: RcWorld, count: u32) -> RcStatus {
    guard(|| {
        if count > RC_MAX_VEHICLES {
            return Err(Error::new(
                RcStatus::InvalidArgument,
                format!("count {count} is above RC_MAX_VEHICLES ({RC_MAX_VEHICLES})"),
            ));
        }
        registry::with(world, |w| w.set_vehicle_count(count as usize))
    })
}

/// Sets how many threads `rc_world_step` and `rc_world_advance` use: 1 (the default)
/// steps on the calling thread, more starts `threads - 1` worker threads owned by the
/// world, 0 means one per core. Results are the same bits for any count. The wasm build
/// is single-threaded: more than 1 is `RC_STATUS_INVALID_ARGUMENT` there.
#[no_mangle]
pub extern "C" fn rc_world_set_threads(world: RcWorld, threads: u32) -> RcStatus {
    guard(|| registry::with(world, |w| w.set_threads(threads as usize)))
}

/// Writes the number of threads the world steps on to `out`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_threads(world: RcWorld, out: *mut u32) -> RcStatus {
    guard(|| {
        let out = out_value(out, "out")?;
        registry::with(world, |w| {
            *out = w.threads() as u32;
            Ok(())
        })
    })
}

/// Turns contact between the world's vehicles on (`on` != 0) or off (0, the default).
/// With it on, cars' chassis boxes collide: each pair meets through the chassis
/// contact's spring and damper, worked out from every car's state before each step, so
/// results stay the same bits for any thread count. Wheels do not collide.
#[no_mangle]
pub extern "C" fn rc_world_set_vehicle_contact(world: RcWorld, on: i32) -> RcStatus {
    guard(|| {
        registry::with(world, |w| {
            w.set_vehicle_contact(on != 0);
            Ok(())
        })
    })
}

/// Keeps room for at least `pairs` pairs of vehicles whose bounding boxes overlap in one
/// step of vehicle contact (kept while contact is off; the world keeps two per vehicle
/// anyway), so that no step finding up to that many allocates: for a host that must
/// never allocate in a frame. Beyond it a step grows the list once. Never shrinks. Each
/// pair takes 488 bytes (with the contact report's); more than `RC_MAX_CONTACT_PAIRS`
/// gives `RC_STATUS_INVALID_ARGUMENT`.
#[no_mangle]
pub extern "C" fn rc_world_reserve_contact_pairs(world: RcWorld, pairs: u32) -> RcStatus {
    guard(|| registry::with(world, |w| w.reserve_contact_pairs(pairs as usize)))
}

/// Writes 1 to `out` when the world's vehicles collide with each other, else 0.
#[no_mangle]
pub unsafe extern "C" fn rc_world_vehicle_contact(world: RcWorld, out: *mut i32) -> RcStatus {
    guard(|| {
        let out = out_value(out, "out")?;
        *out = registry::with(world, |w| Ok(i32::from(w.vehicle_contact())))?;
        Ok(())
    })
}

/// Keeps each wheel's world vectors (contact point, contact normal, tyre force) in the
/// world's rows (`keep` != 0, the default) or drops them (0): compact rows of 476 B per
/// vehicle instead of 796 B, for large fleets. The vehicles step the same bits either
/// way; only what is read back changes. With them dropped, `rc_vehicle_get_state`
/// reports NaN in those three vectors of every wheel, and `rc_world_state_hash` and
/// `rc_vehicle_save` see the NaN. Kept again, the tyre forces come back with the next
/// step, a wheel's contact point and normal the next time it touches the ground.
#[no_mangle]
pub extern "C" fn rc_world_set_wheel_vectors(world: RcWorld, keep: i32) -> RcStatus {
    guard(|| {
        registry::with(world, |w| {
            w.set_wheel_vectors(keep != 0);
            Ok(())
        })
    })
}

/// Writes 1 to `out` when the world's rows keep the wheels' world vectors (the
/// default), 0 when they are compact.
#[no_mangle]
pub unsafe extern "C" fn rc_world_wheel_vectors(world: RcWorld, out: *mut i32) -> RcStatus {
    guard(|| {
        let out = out_value(out, "out")?;
        *out = registry::with(world, |w| Ok(i32::from(w.wheel_vectors())))?;
        Ok(())
    })
}

/// Writes to `out` how many contact points vehicle `index` shared with other vehicles
/// in the last step: 0 when it touched none (and always 0 with vehicle contact off), and
/// 0 after [`rc_vehicle_place`] or [`rc_vehicle_restore`] until the next step.
/// A point is a corner of the overlap of two chassis boxes, counted for both cars.
#[no_mangle]
pub unsafe extern "C" fn rc_vehicle_contact_points(
    world: RcWorld,
    index: u32,
    out: *mut u32,
) -> RcStatus {
    guard(|| {
        let out = out_value(out, "out")?;
        *out = registry::with(world, |w| w.vehicle_contact_points(index))?;
        Ok(())
    })
}

/// Writes to `*out_count` how many pairs of vehicles touched during the last
/// `rc_world_step` or `rc_world_advance` call that stepped, in any of its steps (0 with
/// vehicle contact off, before the first step, and for a vehicle placed or restored
/// since), and when `out` is not null the pairs, sorted by their vehicles' indices
/// (the same for any thread count): `out` holds `len` structs of `size` bytes each
/// (`sizeof(RcVehicleContactPair)`, else `RC_STATUS_WRONG_SIZE`, writing nothing). A
/// buffer of fewer than `*out_count` is `RC_STATUS_BUFFER_TOO_SMALL`, with `*out_count`
/// set and nothing else written (as `rc_vehicle_save`): call with `out` null first to
/// size it. Pairs of a vehicle removed by
/// `rc_world_set_vehicle_count` since the step are left out.
#[no_mangle]
pub unsafe extern "C" fn rc_world_vehicle_contact_pairs(
    world: RcWorld,
    out_count: *mut u32,
    out: *mut RcVehicleContactPair,
    size: usize,
    len: usize,
) -> RcStatus {
    guard(|| {
        let count = out_value(out_count, "out_count")?;
        if !out.is_null() {
            check_size::<RcVehicleContactPair>(size, "out")?;
        }
        registry::with(world, |w| {
            let n = w.vehicle_contact_pairs().count();
            *count = n as u32;
            if out.is_null() {
                return Ok(());
            }
            let buf = out_slice(out, len, n, "out")?;
            for (o, p) in buf.iter_mut().zip(w.vehicle_contact_pairs()) {
                *o = p;
            }
            Ok(())
        })
    })
}

/// Writes the number of vehicles to `out`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_vehicle_count(world: RcWorld, out: *mut u32) -> RcStatus {
    guard(|| {
        let out = out_value(out, "out")?;
        registry::with(world, |w| {
            *out = w.vehicle_count() as u32;
            Ok(())
        })
    })
}

/// Places vehicle `index` at rest with its wheels on the ground below (x, y), facing
/// `yaw` (rad from +x towards +y), raised by `lift` (m). Clears its interpolation.
#[no_mangle]
pub extern "C" fn rc_vehicle_place(
    world: RcWorld,
    index: u32,
    x: f64,
    y: f64,
    yaw: f64,
    lift: f64,
) -> RcStatus {
    guard(|| {
        let (x, y) = (finite(x, "x")?, finite(y, "y")?);
        let (yaw, lift) = (finite(yaw, "yaw")?, finite(lift, "lift")?);
        registry::with(world, |w| w.place(index, x, y, yaw, lift))
    })
}

/// [`rc_vehicle_place`] on the first ground below height `z` (m, world) at (x, y): the
/// road under a bridge rather than its deck, or one level of a mesh with several.
#[no_mangle]
pub extern "C" fn rc_vehicle_place_below(
    world: RcWorld,
    index: u32,
    x: f64,
    y: f64,
    z: f64,
    yaw: f64,
    lift: f64,
) -> RcStatus {
    guard(|| {
        let p = [finite(x, "x")?, finite(y, "y")?, finite(z, "z")?];
        let (yaw, lift) = (finite(yaw, "yaw")?, finite(lift, "lift")?);
        registry::with(world, |w| w.place_below(index, p, yaw, lift))
    })
}

/// Sets the controls vehicle `index` holds for the following steps (clamped to range;
/// NaN is an error and keeps the previous controls). Takes the vehicle off autopilot.
#[no_mangle]
pub unsafe extern "C" fn rc_vehicle_set_controls(
    world: RcWorld,
    index: u32,
    controls: *const RcControls,
    size: usize,
) -> RcStatus {
    guard(|| {
        let c = in_struct(controls, size, "controls")?.to_controls()?;
        registry::with(world, |w| w.set_controls(index, c))
    })
}

/// Writes the state of vehicle `index` to `out`.
#[no_mangle]
pub unsafe extern "C" fn rc_vehicle_get_state(
    world: RcWorld,
    index: u32,
    out: *mut RcVehicleState,
    size: usize,
) -> RcStatus {
    guard(|| {
        let out = out_struct(out, size, "out")?;
        registry::with(world, |w| {
            *out = RcVehicleState::from_state(&w.state(index)?);
            Ok(())
        })
    })
}

/// Saves vehicle `index` as a vehicle snapshot: the bytes of the core's
/// `Vehicle::to_bytes` (magic `RCVEHICL`, version, length, FNV-1a checksum around the
/// world's parameters, the vehicle's state and held controls, and the world's fixed-step
/// clock with its accumulated time). `*out_len` receives the snapshot's size in bytes
/// ([`RC_VEHICLE_SNAPSHOT_BYTES`]). With `out` null only the size is written (a size
/// query); otherwise `out` must hold `len >= *out_len` bytes, else
/// `RC_STATUS_BUFFER_TOO_SMALL` (with `*out_len` set and nothing else written). A vehicle
/// on autopilot is saved with the controls it holds now; the autopilot is not saved.
#[no_mangle]
pub unsafe extern "C" fn rc_vehicle_save(
    world: RcWorld,
    index: u32,
    out: *mut u8,
    len: usize,
    out_len: *mut usize,
) -> RcStatus {
    guard(|| {
        let size = out_value(out_len, "out_len")?;
        let bytes = registry::with(world, |w| Ok(w.vehicle_snapshot(index)?.to_bytes()))?;
        *size = bytes.len();
        if !out.is_null() {
            out_slice(out, len, bytes.len(), "out")?.copy_from_slice(&bytes);
        }
        Ok(())
    })
}

/// Restores vehicle `index` from a vehicle snapshot (`len` bytes at `data`, from
/// [`rc_vehicle_save`] or the core's `Vehicle::to_bytes`): its state and held controls,
/// and the world's fixed-step clock (step and accumulated time, which all the world's
/// vehicles share), so `rc_world_advance` goes on exactly as it would have. The vehicle
/// leaves autopilot and is not interpolated from its old pose. The snapshot's parameters
/// must be the world's, bit for bit, else `RC_STATUS_INVALID_PARAMS` (read them with
/// [`rc_vehicle_snapshot_params`] and set them with `rc_world_set_params` first). Bytes
/// that are cut, changed, of another kind or a newer version are
/// `RC_STATUS_INVALID_SNAPSHOT`. A failed call changes nothing.
#[no_mangle]
pub unsafe extern "C" fn rc_vehicle_restore(
    world: RcWorld,
    index: u32,
    data: *const u8,
    len: usize,
) -> RcStatus {
    guard(|| {
        let snap = in_snapshot(data, len)?;
        registry::with(world, |w| w.restore_vehicle(index, &snap))
    })
}

/// Writes the parameters stored in a vehicle snapshot (`len` bytes at `data`) to `out`,
/// after checking the snapshot as [`rc_vehicle_restore`] does.
#[no_mangle]
pub unsafe extern "C" fn rc_vehicle_snapshot_params(
    data: *const u8,
    len: usize,
    out: *mut RcParams,
    size: usize,
) -> RcStatus {
    guard(|| {
        let out = out_struct(out, size, "out")?;
        let snap = in_snapshot(data, len)?;
        *out = RcParams::from_params(snap.model.params());
        Ok(())
    })
}

/// A checked vehicle snapshot from `len` bytes at `data`.
unsafe fn in_snapshot(data: *const u8, len: usize) -> Result<VehicleSnapshot> {
    if data.is_null() {
        return Err(null("data"));
    }
    if len > 1 << 20 {
        return Err(Error::new(
            RcStatus::InvalidSnapshot,
            format!("`len` {len} is far more than a vehicle snapshot's {RC_VEHICLE_SNAPSHOT_BYTES} bytes"),
        ));
    }
    let bytes = std::slice::from_raw_parts(data, len);
    VehicleSnapshot::from_bytes(bytes).map_err(|e| {
        Error::new(
            RcStatus::InvalidSnapshot,
            format!("`data` is not a usable vehicle snapshot: {e}"),
        )
    })
}

/// Puts vehicles `first .. first + count` on autopilot: each follows the closed path
/// of `n_points` points (`path_xy`: x0, y0, x1, y1, ... in m, world; not null, aligned
/// to 8) at `target_speed` (m/s), starting from the path point nearest to it. A null
/// `path_xy` is `RC_STATUS_NULL_POINTER`, a misaligned one `RC_STATUS_INVALID_ARGUMENT`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_set_autopilot(
    world: RcWorld,
    first: u32,
    count: u32,
    path_xy: *const f64,
    n_points: u32,
    target_speed: f64,
) -> RcStatus {
    guard(|| {
        check_ptr(path_xy, "path_xy")?;
        if !(2..=1_000_000).contains(&n_points) {
            return Err(Error::new(
                RcStatus::InvalidArgument,
                format!("n_points = {n_points}: a path needs 2 to 1000000 points"),
            ));
        }
        let speed = finite(target_speed, "target_speed")?;
        if !(0.0..=150.0).contains(&speed) {
            return Err(Error::new(
                RcStatus::InvalidArgument,
                format!("target_speed = {speed} m/s is outside [0, 150]"),
            ));
        }
        let raw = in_slice(path_xy, 2 * n_points as usize, "path_xy")?;
        let mut path = Vec::with_capacity(n_points as usize);
        for (k, xy) in raw.chunks_exact(2).enumerate() {
            let coord = |v: f64, i: usize| {
                let v = finite(v, &format!("path_xy[{i}]"))?;
                if v.abs() > 1e7 {
                    return Err(Error::new(
                        RcStatus::InvalidArgument,
                        format!("path_xy[{i}] = {v} m is beyond 1e7 m"),
                    ));
                }
                Ok(v)
            };
            path.push([coord(xy[0], 2 * k)?, coord(xy[1], 2 * k + 1)?]);
        }
        registry::with(world, |w| w.set_autopilot(first, count, path, speed))
    })
}

/// Sets the fixed step used by [`rc_world_advance`] (s, default 1/240); the frame time
/// accumulated but not simulated yet is dropped (the alpha is 0 until the next frame).
#[no_mangle]
pub extern "C" fn rc_world_set_fixed_step(world: RcWorld, dt: f64) -> RcStatus {
    guard(|| {
        let dt = checked_dt(dt)?;
        registry::with(world, |w| w.set_fixed_step(dt))
    })
}

fn checked_dt(dt: f64) -> Result<f64> {
    rollcage::step::check_time_step(dt)
        .map(|_| dt)
        .map_err(|e| Error::new(RcStatus::InvalidArgument, e.to_string()))
}

/// Sets the most steps [`rc_world_advance`] takes for one frame: 1 to
/// [`RC_MAX_STEPS_PER_FRAME`] (65535; default 64), else `RC_STATUS_INVALID_ARGUMENT`. A
/// frame's time past them is dropped, so a long hitch costs at most this many steps.
/// The step and the accumulated time are kept.
#[no_mangle]
pub extern "C" fn rc_world_set_max_steps_per_frame(world: RcWorld, steps: u32) -> RcStatus {
    guard(|| registry::with(world, |w| w.set_max_steps_per_frame(steps)))
}

/// Writes the most steps [`rc_world_advance`] takes for one frame to `*out`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_max_steps_per_frame(world: RcWorld, out: *mut u32) -> RcStatus {
    guard(|| {
        let out = out_value(out, "out")?;
        registry::with(world, |w| {
            *out = w.max_steps_per_frame();
            Ok(())
        })
    })
}

/// Takes `n` fixed steps of `dt` seconds for every vehicle.
#[no_mangle]
pub extern "C" fn rc_world_step(world: RcWorld, dt: f64, n: u32) -> RcStatus {
    guard(|| {
        let dt = checked_dt(dt)?;
        registry::with(world, |w| w.step_n(dt, n))
    })
}

/// Advances by a variable frame time (s): takes as many fixed steps as have
/// accumulated (at most 64, or what [`rc_world_set_max_steps_per_frame`] set; the time
/// past them is dropped, so a long hitch slows the simulation down rather than
/// spiralling) and writes how many to `steps` (may be null; a misaligned one is refused
/// before any step). A frame time of 0 (a pause), negative or NaN takes no step.
#[no_mangle]
pub unsafe extern "C" fn rc_world_advance(
    world: RcWorld,
    frame_time: f64,
    steps: *mut u32,
) -> RcStatus {
    guard(|| {
        let ft = if frame_time.is_nan() { 0.0 } else { frame_time };
        // Checked first: a failed call changes nothing.
        let steps = if steps.is_null() {
            None
        } else {
            Some(out_value(steps, "steps")?)
        };
        let n = registry::with(world, |w| w.advance(ft))?;
        if let Some(steps) = steps {
            *steps = n;
        }
        Ok(())
    })
}

/// Writes the fraction of a fixed step accumulated by [`rc_world_advance`] but not yet
/// simulated (in [0, 1)) to `out`: pass it to [`rc_world_write_poses`].
#[no_mangle]
pub unsafe extern "C" fn rc_world_interpolation_alpha(world: RcWorld, out: *mut f64) -> RcStatus {
    guard(|| {
        let out = out_value(out, "out")?;
        registry::with(world, |w| {
            *out = w.alpha();
            Ok(())
        })
    })
}

/// Writes the poses of all vehicles for drawing, [`RC_POSE_DOUBLES`] doubles each (see
/// there), interpolated between the last two steps by `alpha` in [0, 1] (1 = the
/// current state): positions lerped, the body's rotation nlerped, and each wheel turned
/// by the part `alpha` of the spin the step gave it (so a wheel spinning over half a
/// turn a step is not drawn turning back). `len` is the buffer's length in doubles.
#[no_mangle]
pub unsafe extern "C" fn rc_world_write_poses(
    world: RcWorld,
    alpha: f64,
    out: *mut f64,
    len: usize,
) -> RcStatus {
    guard(|| {
        let alpha = finite(alpha, "alpha")?.clamp(0.0, 1.0);
        registry::with(world, |w| {
            let buf = out_slice(out, len, w.vehicle_count() * RC_POSE_DOUBLES, "out")?;
            w.write_poses(alpha, buf);
            Ok(())
        })
    })
}

/// Casts a ray in the world's terrain: from `origin` (3 doubles, m, world) along
/// `direction` (3 doubles, world, any length above 1e-9) for at most `max_distance` (m,
/// (0, 1e4]), the first ground or primitive it meets into `out` (`size` =
/// `sizeof(RcRayHit)`; `hit` 0 where it meets nothing). Vehicles are not seen. For line
/// of sight, a camera kept out of the hills, or a host's own sensors; a heightfield is
/// walked along the ray as the rangefinders walk it. A non-finite origin, a bad
/// direction or distance is `RC_STATUS_INVALID_ARGUMENT`, and `out` is left as it was.
#[no_mangle]
pub unsafe extern "C" fn rc_world_raycast(
    world: RcWorld,
    origin: *const f64,
    direction: *const f64,
    max_distance: f64,
    out: *mut RcRayHit,
    size: usize,
) -> RcStatus {
    guard(|| {
        let o = in_slice(origin, 3, "origin")?;
        let d = in_slice(direction, 3, "direction")?;
        let out = out_struct(out, size, "out")?;
        let (o, d) = (v3([o[0], o[1], o[2]]), v3([d[0], d[1], d[2]]));
        let unit = rollcage::rangefinder::checked_ray(o, d, max_distance).map_err(|e| {
            let what = rollcage::rangefinder::ray_argument_error(&e);
            Error::new(RcStatus::InvalidArgument, what)
        })?;
        registry::with(world, |w| {
            *out = match rollcage::rangefinder::first_hit(w.terrain(), o, unit, max_distance) {
                Some(h) => RcRayHit {
                    hit: 1,
                    reserved: 0,
                    distance: h.distance,
                    point: h.point.to_array(),
                    normal: h.normal.to_array(),
                    friction: h.friction,
                },
                None => RcRayHit::default(),
            };
            Ok(())
        })
    })
}

/// Most rangefinders one `rc_world_rangefinders` call reads per vehicle.
pub const RC_MAX_RANGEFINDERS: u32 = 4096;

/// Reads `count` rangefinders on every vehicle: ray k starts at `origins_b[3k..3k+3]`
/// (m, body frame, from the centre of mass) and points along `directions_b[3k..3k+3]`
/// (body frame, any length above 1e-9). `out` (`len` doubles, at least vehicle count x
/// `count`) gets, vehicle by vehicle, each ray's distance (m) to the first ground or
/// primitive within `range` (m, (0, 1e4]): `INFINITY` where it meets none, 0 where the
/// origin is inside one. Other vehicles are not seen
/// ([`rc_world_rangefinders_seeing_vehicles`] sees them). A non-finite origin, a bad
/// direction or range, or `count` over [`RC_MAX_RANGEFINDERS`] is
/// `RC_STATUS_INVALID_ARGUMENT` naming it; nothing is written then.
#[no_mangle]
pub unsafe extern "C" fn rc_world_rangefinders(
    world: RcWorld,
    origins_b: *const f64,
    directions_b: *const f64,
    count: u32,
    range: f64,
    out: *mut f64,
    len: usize,
) -> RcStatus {
    rangefinders_into(
        world,
        origins_b,
        directions_b,
        count,
        range,
        out,
        len,
        false,
    )
}

/// [`rc_world_rangefinders`], the rays also meeting the other vehicles' chassis boxes
/// (a vehicle's own box is not seen): for traffic, where a driver must see the car
/// ahead. The same arguments, refusals and buffer.
#[no_mangle]
pub unsafe extern "C" fn rc_world_rangefinders_seeing_vehicles(
    world: RcWorld,
    origins_b: *const f64,
    directions_b: *const f64,
    count: u32,
    range: f64,
    out: *mut f64,
    len: usize,
) -> RcStatus {
    rangefinders_into(world, origins_b, directions_b, count, range, out, len, true)
}

/// The two rangefinder exports' common part: arguments checked, then the readings, seeing
/// the other vehicles if `vehicles`.
#[allow(clippy::too_many_arguments)]
unsafe fn rangefinders_into(
    world: RcWorld,
    origins_b: *const f64,
    directions_b: *const f64,
    count: u32,
    range: f64,
    out: *mut f64,
    len: usize,
    vehicles: bool,
) -> RcStatus {
    guard(|| {
        if count > RC_MAX_RANGEFINDERS {
            return Err(Error::new(
                RcStatus::InvalidArgument,
                format!("`count` = {count}: at most {RC_MAX_RANGEFINDERS} rangefinders a call"),
            ));
        }
        let k = count as usize;
        let origins = in_slice(origins_b, 3 * k, "origins_b")?;
        let directions = in_slice(directions_b, 3 * k, "directions_b")?;
        let rays: Vec<Rangefinder> = origins
            .chunks_exact(3)
            .zip(directions.chunks_exact(3))
            .map(|(o, d)| Rangefinder::new(v3([o[0], o[1], o[2]]), v3([d[0], d[1], d[2]])))
            .collect();
        registry::with(world, |w| {
            let buf = out_slice(out, len, w.vehicle_count() * k, "out")?;
            w.rangefinders(&rays, range, buf, vehicles)
        })
    })
}

/// Writes a 64-bit FNV-1a hash of the exact bits of every vehicle's state (position,
/// rotation, velocities, wheel loads, compressions and spins, times) to `out`: equal
/// hashes on two platforms mean bit-identical simulations.
#[no_mangle]
pub unsafe extern "C" fn rc_world_state_hash(world: RcWorld, out: *mut u64) -> RcStatus {
    guard(|| {
        let out = out_value(out, "out")?;
        registry::with(world, |w| {
            *out = w.state_hash();
            Ok(())
        })
    })
}

// ---------------------------------------------------------------------------------
// Exports: terrain, for drawing.

/// Writes the drawing grid of the world's base ground to `out`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_terrain_grid(
    world: RcWorld,
    out: *mut RcTerrainGrid,
    size: usize,
) -> RcStatus {
    guard(|| {
        let out = out_struct(out, size, "out")?;
        registry::with(world, |w| {
            *out = w.terrain_grid();
            Ok(())
        })
    })
}

/// Writes the base-ground height at every grid vertex (`nx * ny` doubles, m).
#[no_mangle]
pub unsafe extern "C" fn rc_world_terrain_heights(
    world: RcWorld,
    out: *mut f64,
    len: usize,
) -> RcStatus {
    guard(|| {
        registry::with(world, |w| {
            let g = w.terrain_grid();
            let buf = out_slice(out, len, g.nx as usize * g.ny as usize, "out")?;
            w.write_heights(buf);
            Ok(())
        })
    })
}

/// Writes the surface palette index at every grid vertex (`nx * ny` bytes).
#[no_mangle]
pub unsafe extern "C" fn rc_world_terrain_surfaces(
    world: RcWorld,
    out: *mut u8,
    len: usize,
) -> RcStatus {
    guard(|| {
        registry::with(world, |w| {
            let g = w.terrain_grid();
            let buf = out_slice(out, len, g.nx as usize * g.ny as usize, "out")?;
            w.write_surfaces(buf);
            Ok(())
        })
    })
}

/// Writes palette entry `index` (below `RcTerrainGrid::surface_count`) to `out`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_surface(
    world: RcWorld,
    index: u32,
    out: *mut RcSurface,
    size: usize,
) -> RcStatus {
    guard(|| {
        let out = out_struct(out, size, "out")?;
        registry::with(world, |w| {
            *out = w.surface(index)?;
            Ok(())
        })
    })
}

/// Writes the vertex and triangle counts of the world's mesh ground (kind
/// `RC_GROUND_MESH`) to `vertex_count` and `triangle_count`; a world on other ground
/// gives `RC_STATUS_INVALID_ARGUMENT`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_terrain_mesh_size(
    world: RcWorld,
    vertex_count: *mut u32,
    triangle_count: *mut u32,
) -> RcStatus {
    guard(|| {
        let vc = out_value(vertex_count, "vertex_count")?;
        let tc = out_value(triangle_count, "triangle_count")?;
        registry::with(world, |w| {
            let m = w.mesh()?;
            *vc = m.vertices().len() as u32;
            *tc = m.triangles().len() as u32;
            Ok(())
        })
    })
}

/// Writes the world's mesh ground: `3 * vertex_count` doubles (x, y, z of each vertex,
/// m, world) to `vertices` and `3 * triangle_count` indices to `indices`, as given to
/// [`rc_world_create_mesh`] (counts from [`rc_world_terrain_mesh_size`]).
#[no_mangle]
pub unsafe extern "C" fn rc_world_terrain_mesh(
    world: RcWorld,
    vertices: *mut f64,
    vertices_len: usize,
    indices: *mut u32,
    indices_len: usize,
) -> RcStatus {
    guard(|| {
        registry::with(world, |w| {
            let m = w.mesh()?;
            let vs = out_slice(vertices, vertices_len, 3 * m.vertices().len(), "vertices")?;
            for (o, v) in vs.chunks_exact_mut(3).zip(m.vertices()) {
                o.copy_from_slice(&v.to_array());
            }
            let is = out_slice(indices, indices_len, 3 * m.triangles().len(), "indices")?;
            for (o, t) in is.chunks_exact_mut(3).zip(m.triangles()) {
                o.copy_from_slice(t);
            }
            Ok(())
        })
    })
}

/// Writes each triangle's palette index (`RcTerrainGrid::surface_count` entries, read
/// with [`rc_world_surface`]) of the world's mesh ground to `out` (`triangle_count`
/// bytes, as [`rc_world_terrain_mesh_size`] gives): its own surface, or for a mesh
/// without its own the friction map's surface under the triangle's centroid (0 for every
/// triangle of a mesh with one surface; for drawing: the friction itself is looked up
/// by the exact (x, y) of each contact). Other ground gives `RC_STATUS_INVALID_ARGUMENT`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_terrain_mesh_surfaces(
    world: RcWorld,
    out: *mut u8,
    len: usize,
) -> RcStatus {
    guard(|| {
        registry::with(world, |w| {
            let m = w.mesh()?;
            let buf = out_slice(out, len, m.triangles().len(), "out")?;
            match m.surfaces() {
                Some((_, of)) => buf.copy_from_slice(of),
                None => {
                    let map = w.friction_map();
                    let v = m.vertices();
                    for (o, t) in buf.iter_mut().zip(m.triangles()) {
                        let c = (v[t[0] as usize] + v[t[1] as usize] + v[t[2] as usize]) / 3.0;
                        *o = map.surface_index_at(c.x, c.y);
                    }
                }
            }
            Ok(())
        })
    })
}

/// Writes the number of primitives (ramps, boxes) to `out`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_primitive_count(world: RcWorld, out: *mut u32) -> RcStatus {
    guard(|| {
        let out = out_value(out, "out")?;
        registry::with(world, |w| {
            *out = w.primitive_count() as u32;
            Ok(())
        })
    })
}

/// Writes primitive `index` to `out`.
#[no_mangle]
pub unsafe extern "C" fn rc_world_primitive(
    world: RcWorld,
    index: u32,
    out: *mut RcPrimitive,
    size: usize,
) -> RcStatus {
    guard(|| {
        let out = out_struct(out, size, "out")?;
        registry::with(world, |w| {
            *out = w.primitive(index)?;
            Ok(())
        })
    })
}

// ---------------------------------------------------------------------------------
// Exports: reliability (canonical runs, stability check).

static CANONICAL_NAMES: [&std::ffi::CStr; 6] = [
    c"hills_weave",
    c"ramp_jump",
    c"suv_rollover",
    c"park_on_slope",
    c"demo_tour",
    c"overpass_crossing",
];

/// Number of canonical runs (the core's `scenes::CANONICAL_RUNS`).
#[no_mangle]
pub extern "C" fn rc_canonical_run_count() -> u32 {
    scenes::CANONICAL_RUNS.len() as u32
}

/// Name of canonical run `index` (static, NUL-terminated), or null past the end.
#[no_mangle]
pub extern "C" fn rc_canonical_run_name(index: u32) -> *const c_char {
    CANONICAL_NAMES
        .get(index as usize)
        .map_or(std::ptr::null(), |s| s.as_ptr())
}

/// Runs canonical run `index` inside this library (its scene, car, start and control
/// schedule, a fixed number of steps) and writes the `bit_hash` of the final state to
/// `out`: the value `crates/rollcage/tests/golden.json` pins, so a host (the wasm build
/// under Node) can check that it computes the same bits as the native tests. Takes
/// about 2-10 ms of simulation per run natively.
#[no_mangle]
pub unsafe extern "C" fn rc_canonical_run_hash(index: u32, out: *mut u64) -> RcStatus {
    guard(|| {
        let out = out_value(out, "out")?;
        let run = scenes::CANONICAL_RUNS.get(index as usize).ok_or_else(|| {
            Error::new(
                RcStatus::IndexOutOfRange,
                format!(
                    "canonical run {index} is past the count {}",
                    scenes::CANONICAL_RUNS.len()
                ),
            )
        })?;
        *out = run.run().bit_hash();
        Ok(())
    })
}

/// Checks the world's vehicle models against step `dt` (s): writes the number of
/// springs or dampers too stiff for it to `out_count` (0 = within every bound), and
/// when `text` is not null, the warnings as NUL-terminated UTF-8, one per line (an
/// empty string when there are none; with more than one model each line starts with
/// `model K: `). `text_len` is the buffer's size in bytes, including the NUL; a shorter
/// buffer is `RC_STATUS_BUFFER_TOO_SMALL` (the message says how many bytes are needed)
/// and writes nothing. 1024 bytes per model always suffice.
#[no_mangle]
pub unsafe extern "C" fn rc_world_stability_warnings(
    world: RcWorld,
    dt: f64,
    out_count: *mut u32,
    text: *mut c_char,
    text_len: usize,
) -> RcStatus {
    guard(|| {
        let dt = checked_dt(dt)?;
        let count = out_value(out_count, "out_count")?;
        let warnings = registry::with(world, |w| Ok(w.stability_warnings(dt)))?;
        if !text.is_null() {
            let joined = warnings.join("\n");
            let bytes = joined.as_bytes();
            let buf = out_slice(text.cast::<u8>(), text_len, bytes.len() + 1, "text")?;
            buf[..bytes.len()].copy_from_slice(bytes);
            buf[bytes.len()] = 0;
        }
        *count = warnings.len() as u32;
        Ok(())
    })
}

#[cfg(test)]
mod reliability_tests {
    use super::*;

    #[test]
    fn canonical_run_names_match_the_core() {
        let core: Vec<&str> = scenes::CANONICAL_RUNS.iter().map(|r| r.name).collect();
        let here: Vec<&str> = CANONICAL_NAMES
            .iter()
            .map(|c| c.to_str().unwrap())
            .collect();
        assert_eq!(core, here);
        assert_eq!(rc_canonical_run_count() as usize, here.len());
        assert!(rc_canonical_run_name(rc_canonical_run_count()).is_null());
    }
}
