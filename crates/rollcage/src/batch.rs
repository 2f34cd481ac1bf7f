//! [`Batch`]: many vehicles on one shared terrain, stepped together.
//!
//! Users who train policies or run Monte-Carlo sweeps step thousands of cars at once.
//! The batch owns them as rows of plain arrays and advances every row through
//! `crate::step::step_n_unchecked`, the very function a single [`crate::Vehicle`] runs,
//! so a batch of N is bit-for-bit N single-vehicle runs, whatever the thread count.
//!
//! Layout (argued in ARCHITECTURE.md, "The batch"):
//! - rows are dense: `rows[r]`, `controls[r]`, `model_of[r]` for `r in 0..len()`; a row
//!   is the full [`VehicleState`] (736 B), or, when the batch drops the wheels' world
//!   vectors, a compact state of every other number (416 B; `crate::batch_rows`);
//!   removing a vehicle moves the last row into its place (swap-remove), so rows stay
//!   contiguous and a step never skips holes;
//! - a [`VehicleId`] is a slot index plus a generation, so an id of a removed vehicle is
//!   refused (`BatchError::StaleId`) rather than silently naming its successor;
//! - models are shared by index (`model_of[r]` into a short `Vec<VehicleModel>`), so the
//!   per-vehicle cost is the state, the controls and two small indices;
//! - the terrain is an `Arc<Terrain>`: immutable, shared with other batches or the host
//!   without a lifetime on `Batch`, which bindings (PyO3 classes, wasm handles) cannot
//!   carry; the step reads it through a plain `&Terrain`.
//!
//! [`Batch::step`] advances each vehicle `n` steps in a row before moving to the next
//! vehicle (its state stays in L1 cache), with the rows split into chunks that the calling
//! thread and the batch's own workers (`crate::workers`) share out, each taking its own
//! segment of them first, when the `parallel` feature is on and more than one thread is
//! asked for.

use crate::rangefinder::{
    checked_rangefinders, read_rangefinders, Rangefinder, RangefinderError, VehicleBoxes,
};
use std::sync::Arc;

use crate::batch_rows::{each, CompactState, Row, Rows};
use crate::controls::{ControlError, Controls};
use crate::integrator::{MAX_ANGULAR_SPEED, MAX_LINEAR_SPEED};
use crate::math::Vec3;
use crate::model::VehicleModel;
use crate::params::WHEEL_COUNT;
use crate::snapshot::{self, Reader, SnapshotError, Writer};
use crate::stability::StabilityWarning;
use crate::state::VehicleState;
use crate::step::{check_time_step, Steering, StepError};
use crate::terrain::Terrain;
use crate::vehicle::spawn_state;
#[cfg(feature = "parallel")]
use crate::vehicle_contact::Bounds;
use crate::vehicle_contact::VehicleContacts;

/// Handle of a vehicle in a [`Batch`]: slot index plus generation. An id outlives its
/// vehicle harmlessly: once the vehicle is removed, every call with the id returns
/// [`BatchError::StaleId`], even after the slot is reused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VehicleId {
    index: u32,
    generation: u32,
}

impl VehicleId {
    /// The slot index (stable for the vehicle's life; reused after removal).
    pub fn index(self) -> u32 {
        self.index
    }
    /// The slot's generation when the vehicle was added.
    pub fn generation(self) -> u32 {
        self.generation
    }
}

/// Two vehicles whose chassis boxes touched during the last [`Batch::step`] call
/// ([`Batch::vehicle_contact_pairs`]): who, how hard, where and how fast they met. For a
/// crash sound graded by `approach_speed`, damage from the impulse, or an RL penalty for
/// hitting another car. `a` is the vehicle of the lower row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleContactPair {
    /// The vehicle `impulse_w` acts on.
    pub a: VehicleId,
    /// The other vehicle; it got `-impulse_w`.
    pub b: VehicleId,
    /// How many of the call's steps they touched in.
    pub steps: u32,
    /// The most contact points of one of those steps (1 to 8): the corners of the
    /// overlap of one box's face with the other's, or 1 where two edges cross.
    pub points: u32,
    /// The impulse `b` gave `a` over those steps (N s, world): each step's force (the
    /// normal push and friction, summed over the points) times dt, summed. `b` got the
    /// opposite, at the same points; over one step it is that step's force times dt.
    pub impulse_w: Vec3,
    /// The rest is of the step in which they closed fastest (the first of them, if
    /// several): the unit contact normal along which `b` pushes `a` (world).
    pub normal_w: Vec3,
    /// The mean of that step's contact points (m, world), at the start of the step.
    pub point_w: Vec3,
    /// How deep the boxes overlapped at the deepest point at the start of that step (m);
    /// negative for a pair apart then that met within the step (a fast crash's
    /// speculative contact: the gap it closed).
    pub depth: f64,
    /// How fast the two closed along the normal at the start of that step (m/s), the
    /// fastest of the points; negative when every point was already separating.
    pub approach_speed: f64,
}

/// Index of a model added with [`Batch::add_model`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ModelId(u32);

impl ModelId {
    /// Position of the model in [`Batch::models`].
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Why a batch call was refused. Nothing in the batch changed.
#[derive(Clone, Debug, PartialEq)]
pub enum BatchError {
    /// The step was refused: bad `dt` (or a NaN control, for whole-batch control setters).
    Step(StepError),
    /// A control is NaN; `row` is the row of the offending vehicle (or 0 for one vehicle).
    Control {
        /// Row of the vehicle whose control is NaN.
        row: usize,
        /// Which control.
        error: ControlError,
    },
    /// The id names a vehicle that was removed (or never belonged to this batch).
    StaleId(VehicleId),
    /// No model with this id.
    UnknownModel(ModelId),
    /// A caller slice has the wrong length.
    WrongLength {
        /// Length the call needs (rows x width).
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A state with a NaN or infinite pose or velocity.
    NonFiniteState,
    /// A state faster than [`crate::MAX_LINEAR_SPEED`] or spinning faster than
    /// [`crate::MAX_ANGULAR_SPEED`] (its speed, m/s, and angular speed, rad/s).
    TooFast {
        /// Speed given (m/s).
        speed: f64,
        /// Angular speed given (rad/s).
        angular_speed: f64,
    },
    /// More than `u32::MAX - 1` vehicles or models.
    Full,
    /// The thread pool could not be built, or more than one thread was asked for
    /// without the `parallel` feature.
    Threads(String),
    /// More threads asked for than [`MAX_THREADS`] (the count asked for).
    TooManyThreads(usize),
    /// A row index past the last row.
    NoRow {
        /// The row asked for.
        row: usize,
        /// Rows in the batch.
        len: usize,
    },
    /// Room asked for more overlapping pairs than [`MAX_CONTACT_PAIRS`] (the count asked
    /// for).
    TooManyContactPairs(usize),
    /// A rangefinder or its range was refused.
    Rangefinder(RangefinderError),
}

impl core::fmt::Display for BatchError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            BatchError::Step(e) => e.fmt(f),
            BatchError::Control { row, error } => write!(f, "row {row}: {error}"),
            BatchError::StaleId(id) => write!(
                f,
                "vehicle id {}:{} is stale (removed) or unknown",
                id.index, id.generation
            ),
            BatchError::UnknownModel(m) => write!(f, "no model with index {}", m.0),
            BatchError::WrongLength { expected, got } => {
                write!(f, "slice length {got}, expected {expected}")
            }
            BatchError::NonFiniteState => write!(f, "state is not finite"),
            BatchError::TooFast {
                speed,
                angular_speed,
            } => write!(
                f,
                "state moves at {speed} m/s and turns at {angular_speed} rad/s; at most \
                 {MAX_LINEAR_SPEED} m/s and {MAX_ANGULAR_SPEED} rad/s"
            ),
            BatchError::Full => write!(f, "batch is full"),
            BatchError::Threads(s) => write!(f, "threads: {s}"),
            BatchError::TooManyThreads(n) => {
                write!(f, "{n} threads asked for; at most {MAX_THREADS}")
            }
            BatchError::NoRow { row, len } => {
                write!(f, "row {row} asked for; the batch has {len} rows")
            }
            BatchError::TooManyContactPairs(n) => {
                write!(
                    f,
                    "room for {n} contact pairs asked for; at most {MAX_CONTACT_PAIRS}"
                )
            }
            BatchError::Rangefinder(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for BatchError {}

impl From<StepError> for BatchError {
    fn from(e: StepError) -> Self {
        BatchError::Step(e)
    }
}

/// One state field that [`Batch::copy_field`] writes for every row: the single list
/// from which the (rows, width) views of the bindings are made (DESIGN.md example 5).
/// Every value is written as `f64`, row-major: row `r` occupies
/// `out[r * width .. (r + 1) * width]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Field {
    /// Centre-of-mass position (m, world), width 3: x, y, z.
    Position,
    /// Orientation `rot_wb` (unit quaternion, body to world), width 4: x, y, z, w.
    Rotation,
    /// Centre-of-mass velocity (m/s, world), width 3.
    Velocity,
    /// Angular velocity (rad/s, world), width 3.
    AngularVelocity,
    /// Wheel touched the ground in the last step (1.0 or 0.0), width 4 (FL, FR, RL, RR).
    WheelInContact,
    /// Spring compression d (m, >= 0), width 4.
    WheelCompression,
    /// Normal load (N, >= 0), width 4.
    WheelLoad,
    /// Suspension length, mount to wheel centre along body -z (m), width 4.
    WheelSuspensionLength,
    /// Slip angle (rad, positive when the contact point moves to the tyre's left), width 4.
    WheelSlipAngle,
    /// Share of the friction limit in use (dimensionless, [0, 1]), width 4.
    WheelFrictionUsed,
    /// Road-wheel steering angle (rad, positive = left), width 4.
    WheelSteerAngle,
    /// Wheel rotation about its axle (rad, [-pi, pi), positive rolls forward), width 4.
    WheelSpinAngle,
    /// Wheel angular speed about its axle (rad/s, positive rolls forward), width 4.
    WheelSpinRate,
    /// Chassis points touching the ground in the last step (count, 0-20), width 1.
    ChassisContacts,
    /// Time since the car last touched the ground (s), width 1.
    AirborneTime,
    /// Simulated time of the vehicle (s), width 1.
    Time,
    /// Centre-of-mass velocity in the body frame (m/s, body ISO 8855: x forward, y left,
    /// z up), width 3: `rot_wb^T v_w`.
    VelocityBody,
    /// Angular velocity in the body frame (rad/s, body ISO 8855; x roll rate, y pitch
    /// rate, z yaw rate), width 3.
    AngularVelocityBody,
    /// The world's straight-down direction (-z) in the body frame (unit, body ISO 8855),
    /// width 3: (0, 0, -1) when level; its z is minus the cosine of the tilt.
    WorldDownBody,
    /// Rotation matrix `rot_wb` (body to world), row-major, width 9: column k is body
    /// axis k (forward, left, up) in the world.
    RotationMatrix,
}

impl Field {
    /// Every field, in a fixed order.
    pub const ALL: [Field; 20] = [
        Field::Position,
        Field::Rotation,
        Field::Velocity,
        Field::AngularVelocity,
        Field::WheelInContact,
        Field::WheelCompression,
        Field::WheelLoad,
        Field::WheelSuspensionLength,
        Field::WheelSlipAngle,
        Field::WheelFrictionUsed,
        Field::WheelSteerAngle,
        Field::WheelSpinAngle,
        Field::WheelSpinRate,
        Field::ChassisContacts,
        Field::AirborneTime,
        Field::Time,
        Field::VelocityBody,
        Field::AngularVelocityBody,
        Field::WorldDownBody,
        Field::RotationMatrix,
    ];

    /// Name for bindings (snake case, frame suffix where it has one).
    pub fn name(self) -> &'static str {
        match self {
            Field::Position => "position_w",
            Field::Rotation => "rotation_wb",
            Field::Velocity => "velocity_w",
            Field::AngularVelocity => "angular_velocity_w",
            Field::WheelInContact => "wheel_in_contact",
            Field::WheelCompression => "wheel_compression",
            Field::WheelLoad => "wheel_load",
            Field::WheelSuspensionLength => "wheel_suspension_length",
            Field::WheelSlipAngle => "wheel_slip_angle",
            Field::WheelFrictionUsed => "wheel_friction_used",
            Field::WheelSteerAngle => "wheel_steer_angle",
            Field::WheelSpinAngle => "wheel_spin_angle",
            Field::WheelSpinRate => "wheel_spin_rate",
            Field::ChassisContacts => "chassis_contacts",
            Field::AirborneTime => "airborne_time",
            Field::Time => "time",
            Field::VelocityBody => "velocity_b",
            Field::AngularVelocityBody => "angular_velocity_b",
            Field::WorldDownBody => "world_down_b",
            Field::RotationMatrix => "rotation_matrix_wb",
        }
    }

    /// Unit of the values.
    pub fn unit(self) -> &'static str {
        match self {
            Field::Position | Field::WheelCompression | Field::WheelSuspensionLength => "m",
            Field::Rotation
            | Field::WheelFrictionUsed
            | Field::WorldDownBody
            | Field::RotationMatrix => "1",
            Field::Velocity | Field::VelocityBody => "m/s",
            Field::AngularVelocity | Field::AngularVelocityBody | Field::WheelSpinRate => "rad/s",
            Field::WheelInContact => "bool",
            Field::WheelLoad => "N",
            Field::WheelSlipAngle | Field::WheelSteerAngle | Field::WheelSpinAngle => "rad",
            Field::ChassisContacts => "count",
            Field::AirborneTime | Field::Time => "s",
        }
    }

    /// Values per row.
    pub fn width(self) -> usize {
        match self {
            Field::Position
            | Field::Velocity
            | Field::AngularVelocity
            | Field::VelocityBody
            | Field::AngularVelocityBody
            | Field::WorldDownBody => 3,
            Field::Rotation => 4,
            Field::RotationMatrix => 9,
            Field::ChassisContacts | Field::AirborneTime | Field::Time => 1,
            _ => WHEEL_COUNT,
        }
    }

    /// Writes this field of row `s` into `out` (`out.len() == self.width()`). Each arm
    /// writes a fixed-size array element by element ([`put`]): `copy_from_slice` on these
    /// short runtime-length slices was a `memmove` call each, 15 % of the gymnasium
    /// task's per-car pass under perf.
    #[inline]
    fn write<R: Row>(self, s: &R, out: &mut [f64]) {
        let wheels = |out: &mut [f64], f: &dyn Fn(&crate::batch_rows::CompactWheel) -> f64| {
            put(
                out,
                core::array::from_fn::<f64, WHEEL_COUNT, _>(|i| f(&s.wheel(i))),
            );
        };
        let (position_w, rotation_wb, velocity_w, angular_velocity_w) = s.body();
        let (airborne_time, time, chassis_contacts) = s.clocks();
        match self {
            Field::Position => put(out, position_w.to_array()),
            Field::Rotation => {
                let q = rotation_wb;
                put(out, [q.x, q.y, q.z, q.w]);
            }
            Field::Velocity => put(out, velocity_w.to_array()),
            Field::AngularVelocity => put(out, angular_velocity_w.to_array()),
            Field::WheelInContact => put(
                out,
                core::array::from_fn::<f64, WHEEL_COUNT, _>(|i| {
                    if s.in_contact(i) {
                        1.0
                    } else {
                        0.0
                    }
                }),
            ),
            Field::WheelCompression => wheels(out, &|w| w.compression),
            Field::WheelLoad => wheels(out, &|w| w.load),
            Field::WheelSuspensionLength => wheels(out, &|w| w.suspension_length),
            Field::WheelSlipAngle => wheels(out, &|w| w.slip_angle),
            Field::WheelFrictionUsed => wheels(out, &|w| w.friction_used),
            Field::WheelSteerAngle => wheels(out, &|w| w.steer_angle),
            Field::WheelSpinAngle => wheels(out, &|w| w.spin_angle),
            Field::WheelSpinRate => wheels(out, &|w| w.spin_rate),
            Field::ChassisContacts => out[0] = f64::from(chassis_contacts),
            Field::AirborneTime => out[0] = airborne_time,
            Field::Time => out[0] = time,
            Field::VelocityBody => put(out, rotation_wb.inverse_rotate(velocity_w).to_array()),
            Field::AngularVelocityBody => put(
                out,
                rotation_wb.inverse_rotate(angular_velocity_w).to_array(),
            ),
            Field::WorldDownBody => put(
                out,
                rotation_wb
                    .inverse_rotate(Vec3::new(0.0, 0.0, -1.0))
                    .to_array(),
            ),
            Field::RotationMatrix => {
                let r = rotation_wb.to_mat3().rows;
                put(
                    out,
                    [
                        r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1],
                        r[2][2],
                    ],
                );
            }
        }
    }
}

/// Writes `values` into `out` (of the same length) one element at a time: a loop of
/// known length, inlined, where `copy_from_slice` would call `memmove`.
#[inline(always)]
fn put<const N: usize>(out: &mut [f64], values: [f64; N]) {
    debug_assert_eq!(out.len(), N);
    for (o, v) in out.iter_mut().zip(values) {
        *o = v;
    }
}

/// A slot of the id table: the generation it is at and the row it points to
/// (`FREE` when no vehicle holds it).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Slot {
    generation: u32,
    row: u32,
}

const FREE: u32 = u32::MAX;

/// Many vehicles on one shared, immutable terrain. See the module docs for the layout.
///
/// ```
/// use std::sync::Arc;
/// use rollcage::{batch::Batch, scenes, Controls, VehicleModel, VehicleParams};
///
/// let mut batch = Batch::new(Arc::new(scenes::bench_hills()));
/// let sedan = batch.add_model(VehicleModel::new(VehicleParams::sedan()).unwrap()).unwrap();
/// let ids: Vec<_> = (0..8)
///     .map(|i| batch.add_on_ground(sedan, 10.0 * i as f64, 0.0, 0.0, 0.0).unwrap())
///     .collect();
/// for &id in &ids {
///     batch.set_controls(id, Controls::throttle(0.5)).unwrap();
/// }
/// batch.step(1.0 / 240.0, 240).unwrap(); // one second for every car
/// let mut positions = vec![0.0; batch.len() * 3]; // shape (N, 3), metres, world
/// batch.copy_field(rollcage::batch::Field::Position, &mut positions).unwrap();
/// assert!(positions.iter().all(|v| v.is_finite()));
/// ```
#[derive(Debug)]
pub struct Batch {
    terrain: Arc<Terrain>,
    models: Vec<VehicleModel>,
    /// Per row: the state, full or compact (`crate::batch_rows`).
    rows: Rows,
    controls: Vec<Controls>,
    model_of: Vec<u32>,
    row_ids: Vec<VehicleId>,
    slots: Vec<Slot>,
    free_slots: Vec<u32>,
    threads: usize,
    #[cfg(feature = "parallel")]
    pool: Option<crate::workers::Workers>,
    /// [`snapshot::terrain_fingerprint`] of `terrain`, computed on first use.
    terrain_fingerprint: std::sync::OnceLock<u64>,
    /// Contact between the vehicles' chassis boxes: `None` when off (the default).
    vehicle_contact: Option<Box<VehicleContacts>>,
    /// Overlapping pairs the vehicle contact keeps room for at least
    /// ([`Batch::reserve_contact_pairs`]), kept while contact is off.
    contact_pairs: usize,
}

/// Most threads [`Batch::set_threads`] accepts: far past any useful count, low enough
/// that a mistaken huge value is refused rather than spawning threads until the system
/// runs out.
pub const MAX_THREADS: usize = 256;

/// Most overlapping pairs [`Batch::reserve_contact_pairs`] keeps room for: 8 per car of
/// 100 000 cars, about 90 MB, so that a mistaken huge count is refused rather than
/// taking all memory at once.
pub const MAX_CONTACT_PAIRS: usize = 800_000;

/// Fewest cars whose broad-phase bounding boxes (about 130 instructions each) the batch
/// works out on its threads: below it, waking the workers for the extra pass costs more
/// than it saves (1024 spread cars ran slower that way; docs/performance.md).
#[cfg(feature = "parallel")]
const MIN_ROWS_TO_SHARE_BOUNDS: usize = 4096;

/// Fewest rows [`Batch::copy_fields_on_threads`] shares out between the threads: a row
/// is read in about 100-250 ns, and waking a parked worker takes some microseconds to
/// tens of them on a virtual machine, so a few hundred rows are read sooner alone.
pub const MIN_ROWS_TO_SHARE_A_READ: usize = 512;

/// Rows per parallel chunk at least: a row is `n` steps of one to two microseconds, and
/// taking a chunk costs one atomic add, so even small chunks amortise it.
#[cfg(feature = "parallel")]
const MIN_ROWS_PER_CHUNK: usize = 4;

/// Chunks per thread at most: many small chunks, stolen once a thread's own segment is
/// done, keep both the late-waking worker and the uneven car (chassis contact,
/// primitives) from leaving a thread idle at the end of a call.
#[cfg(feature = "parallel")]
const CHUNKS_PER_THREAD: usize = 64;

/// Fewest overlapping pairs of cars whose narrow phase the batch shares out between its
/// threads: a pair's box-box test and contact forces take about 1-3 thousand
/// instructions (about a microsecond), waking the workers some microseconds, so a
/// handful of pairs is done sooner on the calling thread alone.
#[cfg(feature = "parallel")]
const MIN_PAIRS_TO_SHARE: usize = 32;

/// `*mut T` that may cross threads: each parallel chunk turns it into a slice of rows no
/// other chunk touches.
#[cfg(feature = "parallel")]
struct RowsPtr<T>(*mut T);
// By hand: derived, they would ask `T: Copy` of the rows.
#[cfg(feature = "parallel")]
impl<T> Clone for RowsPtr<T> {
    fn clone(&self) -> Self {
        *self
    }
}
#[cfg(feature = "parallel")]
impl<T> Copy for RowsPtr<T> {}
// SAFETY: only used by `Batch::step` to hand disjoint row ranges to the workers.
#[cfg(feature = "parallel")]
unsafe impl<T: Send> Send for RowsPtr<T> {}
// SAFETY: as above; the chunks a pointer is shared for are disjoint.
#[cfg(feature = "parallel")]
unsafe impl<T: Send> Sync for RowsPtr<T> {}

#[cfg(feature = "parallel")]
impl<T> RowsPtr<T> {
    /// The pointer (a method, so closures capture the `Sync` wrapper, not the field).
    fn get(self) -> *mut T {
        self.0
    }
}

/// Advances `rows[r]` by `n` steps each, in row order, through
/// [`crate::step::step_n_unchecked`] ([`Row::step_n`]).
#[inline]
fn step_rows<R: Row>(
    models: &[VehicleModel],
    terrain: &Terrain,
    rows: &mut [R],
    controls: &[Controls],
    model_of: &[u32],
    dt: f64,
    n: u32,
) {
    for ((row, c), &m) in rows.iter_mut().zip(controls).zip(model_of) {
        row.step_n(&models[m as usize], terrain, c, dt, n);
    }
}

/// Advances `rows[r]` by one step each, in row order, with the contact force of the
/// other vehicles (`wrenches[r]`, when `points[r] > 0`) added: [`Row::step_with_external`].
#[allow(clippy::too_many_arguments)]
#[inline]
fn step_rows_in_contact<R: Row>(
    models: &[VehicleModel],
    terrain: &Terrain,
    rows: &mut [R],
    controls: &[Controls],
    model_of: &[u32],
    wrenches: &[crate::rigid_body::Wrench],
    points: &[u32],
    steering: Option<&[Steering]>,
    dt: f64,
) {
    for (k, ((row, c), &m)) in rows.iter_mut().zip(controls).zip(model_of).enumerate() {
        let external = (points[k] > 0).then(|| &wrenches[k]);
        let model = &models[m as usize];
        let steering = steering.map_or_else(|| Steering::new(model, c), |s| s[k]);
        row.step_with_external(model, terrain, c, &steering, dt, external);
    }
}

/// Calls `f(row, model, state, &mut user[row])` for rows `first..first + rows.len()`
/// (`rows` and `user` are those rows).
#[inline]
fn visit_rows<R: Row, T, F>(
    models: &[VehicleModel],
    first: usize,
    rows: &[R],
    model_of: &[u32],
    user: &mut [T],
    f: &F,
) where
    F: Fn(usize, &VehicleModel, &VehicleState, &mut T),
{
    for (k, ((row, &m), u)) in rows.iter().zip(model_of).zip(user).enumerate() {
        row.with_state(|s| f(first + k, &models[m as usize], s, u));
    }
}

/// The summed width W of `fields`, after checking that `out` holds `rows` rows of it
/// ([`BatchError::WrongLength`] if not): the one shape check of the field reads.
fn row_width(fields: &[Field], rows: usize, out: &[f64]) -> Result<usize, BatchError> {
    let w: usize = fields.iter().map(|f| f.width()).sum();
    if out.len() == rows * w {
        Ok(w)
    } else {
        Err(BatchError::WrongLength {
            expected: rows * w,
            got: out.len(),
        })
    }
}

/// Writes `fields` of each row of `rows` side by side into its `w` values of `out`
/// (row k at `out[k * w..]`, `w` the fields' widths summed), one field at a time over
/// all the rows. Field by field, the match on the field is taken once per field and row
/// and only its arm runs: row by row (every field of a row, then the next row), the
/// compiler hoisted the arithmetic of every arm (body-frame velocities, world down, the
/// rotation matrix) out of the loop over the fields, about 300 instructions a row
/// whatever was read.
#[inline]
fn write_fields<'a, R: Row + 'a, I>(fields: &[Field], rows: I, out: &mut [f64], w: usize)
where
    I: Iterator<Item = &'a R> + Clone,
{
    let mut at = 0;
    for &f in fields {
        let fw = f.width();
        for (s, o) in rows.clone().zip(out.chunks_exact_mut(w)) {
            f.write(s, &mut o[at..at + fw]);
        }
        at += fw;
    }
}

/// Rows a visiting read writes before it visits them: few enough that they are still in
/// cache for the visit.
const VISIT_BLOCK: usize = 64;

/// For rows `first..first + rows.len()`: writes each row's `fields` into its `w` values
/// of `out`, then calls `f(row, &those values, &mut user[row])`, a block of
/// [`VISIT_BLOCK`] rows at a time.
#[inline]
fn read_and_visit<R: Row, T, F>(
    fields: &[Field],
    w: usize,
    first: usize,
    rows: &[R],
    out: &mut [f64],
    user: &mut [T],
    f: &F,
) where
    F: Fn(usize, &[f64], &mut T),
{
    let blocks = rows
        .chunks(VISIT_BLOCK)
        .zip(out.chunks_mut(VISIT_BLOCK * w))
        .zip(user.chunks_mut(VISIT_BLOCK));
    for (b, ((rows, out), user)) in blocks.enumerate() {
        write_fields(fields, rows.iter(), out, w);
        for (k, (o, u)) in out.chunks_exact(w).zip(user).enumerate() {
            f(first + b * VISIT_BLOCK + k, o, u);
        }
    }
}

/// Calls `f(start, &mut items[start..start + len])` for consecutive chunks covering
/// `items`, which the calling thread and `pool`'s workers share out: the one place the
/// batch hands disjoint slices to other threads.
#[cfg(feature = "parallel")]
fn for_each_chunk<T: Send, F>(pool: &mut crate::workers::Workers, items: &mut [T], f: F)
where
    F: Fn(usize, &mut [T]) + Sync,
{
    let len = items.len();
    let chunk = len
        .div_ceil(CHUNKS_PER_THREAD * pool.threads())
        .max(MIN_ROWS_PER_CHUNK);
    let ptr = RowsPtr(items.as_mut_ptr());
    pool.run(len.div_ceil(chunk), &|i| {
        let (start, count) = (i * chunk, chunk.min(len - i * chunk));
        // SAFETY: `run` hands out each chunk index once, so the ranges
        // `start..start + count` are disjoint and inside `items`, which this call
        // borrows mutably until `run` returns.
        let part = unsafe { std::slice::from_raw_parts_mut(ptr.get().add(start), count) };
        f(start, part);
    });
}

impl Batch {
    /// An empty batch on `terrain`, stepping on the calling thread.
    pub fn new(terrain: Arc<Terrain>) -> Batch {
        Batch {
            terrain,
            models: Vec::new(),
            rows: Rows::Full(Vec::new()),
            controls: Vec::new(),
            model_of: Vec::new(),
            row_ids: Vec::new(),
            slots: Vec::new(),
            free_slots: Vec::new(),
            threads: 1,
            #[cfg(feature = "parallel")]
            pool: None,
            terrain_fingerprint: std::sync::OnceLock::new(),
            vehicle_contact: None,
            contact_pairs: 0,
        }
    }

    /// The shared terrain.
    pub fn terrain(&self) -> &Arc<Terrain> {
        &self.terrain
    }

    /// Adds a model that vehicles can share; returns its id.
    pub fn add_model(&mut self, model: VehicleModel) -> Result<ModelId, BatchError> {
        let id = u32::try_from(self.models.len()).map_err(|_| BatchError::Full)?;
        self.models.push(model);
        Ok(ModelId(id))
    }

    /// Replaces model `id` with `model`; every vehicle on it keeps its state and steps
    /// under the new one from the next step (a host that retunes a car's parameters).
    pub fn set_model(&mut self, id: ModelId, model: VehicleModel) -> Result<(), BatchError> {
        let slot = self
            .models
            .get_mut(id.0 as usize)
            .ok_or(BatchError::UnknownModel(id))?;
        *slot = model;
        Ok(())
    }

    /// The id of model `index` (the `index`-th added, or of a restored snapshot), if
    /// there is one.
    pub fn model_id(&self, index: usize) -> Option<ModelId> {
        (index < self.models.len()).then_some(ModelId(index as u32))
    }

    /// The models, indexed by [`ModelId::index`].
    pub fn models(&self) -> &[VehicleModel] {
        &self.models
    }

    /// Number of vehicles (rows).
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether the batch has no vehicle.
    pub fn is_empty(&self) -> bool {
        self.rows.len() == 0
    }

    /// Reserves room for `additional` more vehicles, so adding them does not reallocate.
    pub fn reserve(&mut self, additional: usize) {
        self.rows.reserve(additional);
        self.controls.reserve(additional);
        self.model_of.reserve(additional);
        self.row_ids.reserve(additional);
        self.slots.reserve(additional);
        if let Some(vc) = &mut self.vehicle_contact {
            vc.reserve_rows(self.row_ids.len() + additional);
        }
    }

    /// Adds a vehicle of `model` in `state` with released controls; returns its id.
    /// The state must be finite (pose and velocities).
    pub fn add(&mut self, model: ModelId, state: VehicleState) -> Result<VehicleId, BatchError> {
        if model.index() >= self.models.len() {
            return Err(BatchError::UnknownModel(model));
        }
        check_state(&state)?;
        let row = u32::try_from(self.rows.len())
            .ok()
            .filter(|&r| r != FREE)
            .ok_or(BatchError::Full)?;
        let id = if let Some(index) = self.free_slots.pop() {
            let slot = &mut self.slots[index as usize];
            slot.row = row;
            VehicleId {
                index,
                generation: slot.generation,
            }
        } else {
            let index = u32::try_from(self.slots.len()).map_err(|_| BatchError::Full)?;
            self.slots.push(Slot { generation: 0, row });
            VehicleId {
                index,
                generation: 0,
            }
        };
        self.rows.push(&state);
        self.controls.push(Controls::default());
        self.model_of.push(model.0);
        self.row_ids.push(id);
        if let Some(vc) = &mut self.vehicle_contact {
            vc.push_row();
        }
        Ok(id)
    }

    /// Adds a vehicle of `model` at rest on the ground below world (x, y) (m), facing
    /// `yaw` (rad from +x towards +y), raised by `lift` (m): [`crate::spawn_state`].
    pub fn add_on_ground(
        &mut self,
        model: ModelId,
        x: f64,
        y: f64,
        yaw: f64,
        lift: f64,
    ) -> Result<VehicleId, BatchError> {
        let m = self
            .models
            .get(model.index())
            .ok_or(BatchError::UnknownModel(model))?;
        let state = spawn_state(m, &self.terrain, x, y, yaw, lift);
        self.add(model, state)
    }

    /// Removes a vehicle. The last row moves into its row (swap-remove); its id stays
    /// valid. The removed id becomes stale.
    pub fn remove(&mut self, id: VehicleId) -> Result<VehicleState, BatchError> {
        let row = self.row(id)?;
        let state = self.state_at(row);
        self.rows.swap_remove(row);
        self.controls.swap_remove(row);
        self.model_of.swap_remove(row);
        self.row_ids.swap_remove(row);
        if let Some(vc) = &mut self.vehicle_contact {
            vc.swap_remove_row(row);
        }
        if let Some(moved) = self.row_ids.get(row) {
            self.slots[moved.index as usize].row = row as u32;
        }
        let slot = &mut self.slots[id.index as usize];
        slot.row = FREE;
        // A slot whose generation would wrap is retired, so no id can ever alias.
        if let Some(g) = slot.generation.checked_add(1) {
            slot.generation = g;
            self.free_slots.push(id.index);
        }
        Ok(state)
    }

    /// Whether `id` names a vehicle of this batch.
    pub fn contains(&self, id: VehicleId) -> bool {
        self.row(id).is_ok()
    }

    /// Row of vehicle `id` in the row-ordered views ([`Batch::state_at`],
    /// [`Batch::copy_field`]). Rows change when vehicles are removed.
    pub fn row(&self, id: VehicleId) -> Result<usize, BatchError> {
        match self.slots.get(id.index as usize) {
            Some(s) if s.generation == id.generation && s.row != FREE => Ok(s.row as usize),
            _ => Err(BatchError::StaleId(id)),
        }
    }

    /// The ids in row order.
    pub fn ids(&self) -> &[VehicleId] {
        &self.row_ids
    }

    /// The states in row order, by value: a copy of each row, or a state assembled from
    /// it when the batch keeps compact rows (see [`Batch::set_keep_wheel_vectors`] for
    /// what the wheels' vectors read as then).
    pub fn states(&self) -> impl ExactSizeIterator<Item = VehicleState> + '_ {
        (0..self.len()).map(|r| self.state_at(r))
    }

    /// The state of the vehicle in `row` (`row < len()`, else a panic, as slice indexing).
    pub fn state_at(&self, row: usize) -> VehicleState {
        self.rows.get(row)
    }

    /// The state of vehicle `id`.
    pub fn state(&self, id: VehicleId) -> Result<VehicleState, BatchError> {
        Ok(self.state_at(self.row(id)?))
    }

    /// Whether [`Batch::add`], [`Batch::set_state`] and the resets would accept `state`:
    /// `NonFiniteState` for a NaN or infinite position, rotation or velocity, `TooFast`
    /// beyond [`crate::MAX_LINEAR_SPEED`] or [`crate::MAX_ANGULAR_SPEED`]. For a face
    /// that changes many rows in one call, so that it can check them all before it
    /// changes any.
    pub fn check_state(state: &VehicleState) -> Result<(), BatchError> {
        check_state(state)
    }

    /// Replaces the state of vehicle `id` (teleport, reset); it must pass
    /// [`Batch::check_state`].
    pub fn set_state(&mut self, id: VehicleId, state: VehicleState) -> Result<(), BatchError> {
        let row = self.row(id)?;
        check_state(&state)?;
        self.rows.set(row, &state);
        self.forget_vehicle_contacts(row);
        Ok(())
    }

    /// A row whose state was set from outside touched no other car: its vehicle
    /// contact count (of the last step, at the old place) goes to 0, as the state's
    /// `chassis_contacts` does. The step works every contact out afresh, so the
    /// trajectories are the same either way.
    fn forget_vehicle_contacts(&mut self, row: usize) {
        if let Some(vc) = &mut self.vehicle_contact {
            vc.forget_row(row);
        }
    }

    /// Whether the batch keeps each wheel's world vectors of the last step (contact
    /// point, ground normal, tyre force): on for a new batch.
    pub fn keeps_wheel_vectors(&self) -> bool {
        self.rows.full()
    }

    /// Keeps (`true`) or drops (`false`) each wheel's world vectors of the last step:
    /// `contact_point_w`, `contact_normal_w` and `tyre_force_w` of [`crate::WheelState`].
    /// Without them a row is 416 B instead of 736 B ([`Batch::bytes_per_vehicle`]). The
    /// step never reads them, so the trajectories and every other number are the same
    /// bits either way, and every [`Field`] is unaffected. Without them, a state read
    /// from the batch (and a snapshot) has NaN in those vectors. Turned back on, the
    /// tyre forces are written by the next step, a wheel's contact point and normal the
    /// next time it touches the ground.
    pub fn set_keep_wheel_vectors(&mut self, keep: bool) {
        self.rows.convert(keep);
    }

    /// Resets vehicle `id` to rest on the ground below world (x, y) facing `yaw`,
    /// raised by `lift` (as [`Batch::add_on_ground`]), with released controls.
    pub fn reset_on_ground(
        &mut self,
        id: VehicleId,
        x: f64,
        y: f64,
        yaw: f64,
        lift: f64,
    ) -> Result<(), BatchError> {
        self.respawn(id, |model, terrain| {
            spawn_state(model, terrain, x, y, yaw, lift)
        })
    }

    /// [`Batch::reset_on_ground`] on the first ground below height `z` (m, world)
    /// ([`crate::Terrain::sample_below`]): under a bridge rather than on its deck.
    pub fn reset_on_ground_below(
        &mut self,
        id: VehicleId,
        x: f64,
        y: f64,
        z: f64,
        yaw: f64,
        lift: f64,
    ) -> Result<(), BatchError> {
        self.respawn(id, |model, terrain| {
            crate::vehicle::spawn_state_below(model, terrain, x, y, z, yaw, lift)
        })
    }

    /// Vehicle `id` in the state `spawn` gives for its model on the terrain, with
    /// released controls; a non-finite state is an error and changes nothing.
    fn respawn(
        &mut self,
        id: VehicleId,
        spawn: impl FnOnce(&VehicleModel, &Terrain) -> VehicleState,
    ) -> Result<(), BatchError> {
        let row = self.row(id)?;
        let state = spawn(&self.models[self.model_of[row] as usize], &self.terrain);
        check_state(&state)?;
        self.rows.set(row, &state);
        self.forget_vehicle_contacts(row);
        self.controls[row] = Controls::default();
        Ok(())
    }

    /// The model of vehicle `id`.
    pub fn model_of(&self, id: VehicleId) -> Result<ModelId, BatchError> {
        Ok(ModelId(self.model_of[self.row(id)?]))
    }

    /// Moves vehicle `id` onto model `model`: it keeps its state and steps under the
    /// model from the next step (a car swapped for another kind where it stands).
    pub fn set_model_of(&mut self, id: VehicleId, model: ModelId) -> Result<(), BatchError> {
        let row = self.row(id)?;
        if model.index() >= self.models.len() {
            return Err(BatchError::UnknownModel(model));
        }
        self.model_of[row] = model.0;
        Ok(())
    }

    /// The controls of vehicle `id` (validated: in range).
    pub fn controls(&self, id: VehicleId) -> Result<Controls, BatchError> {
        Ok(self.controls[self.row(id)?])
    }

    /// Sets the controls of vehicle `id`: clamped to range; NaN is an error and keeps
    /// the previous controls.
    pub fn set_controls(&mut self, id: VehicleId, controls: Controls) -> Result<(), BatchError> {
        let row = self.row(id)?;
        self.controls[row] = controls
            .validated()
            .map_err(|error| BatchError::Control { row, error })?;
        Ok(())
    }

    /// Sets every vehicle's controls from a row-major slice shaped (N, 4):
    /// `[throttle, brake, steer, handbrake]` per row, in the units of [`Controls`]
    /// (fractions; steer positive = left). The reverse gear of each row is kept. All rows
    /// are checked before any is set: a NaN anywhere changes nothing.
    pub fn set_controls_rows(&mut self, values: &[f64]) -> Result<(), BatchError> {
        let expected = self.len() * 4;
        if values.len() != expected {
            return Err(BatchError::WrongLength {
                expected,
                got: values.len(),
            });
        }
        let as_controls = |row: usize, v: &[f64], reverse: bool| {
            Controls {
                throttle: v[0],
                brake: v[1],
                steer: v[2],
                handbrake: v[3],
                reverse,
            }
            .validated()
            .map_err(|error| BatchError::Control { row, error })
        };
        for (row, (v, c)) in values.chunks_exact(4).zip(&self.controls).enumerate() {
            as_controls(row, v, c.reverse)?;
        }
        for (row, (v, c)) in values.chunks_exact(4).zip(&mut self.controls).enumerate() {
            *c = as_controls(row, v, c.reverse)?;
        }
        Ok(())
    }

    /// Threads used by [`Batch::step`] (1 = the calling thread).
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Sets how many threads [`Batch::step`] uses: 1 runs inline on the calling thread;
    /// more starts `threads - 1` worker threads owned by the batch, which join the
    /// calling thread in every step (needs the `parallel` feature); 0 means one per
    /// available core; more than [`MAX_THREADS`] is refused. Results do not depend on it.
    /// If the threads cannot be started, the error says why and the batch steps on the
    /// calling thread (`threads() == 1`).
    pub fn set_threads(&mut self, threads: usize) -> Result<(), BatchError> {
        let threads = if threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            threads
        };
        if threads > MAX_THREADS {
            return Err(BatchError::TooManyThreads(threads));
        }
        if threads == self.threads {
            return Ok(());
        }
        #[cfg(feature = "parallel")]
        {
            self.pool = None; // joins the old workers first
            if threads > 1 {
                match crate::workers::Workers::new(threads) {
                    Ok(w) => self.pool = Some(w),
                    Err(e) => {
                        // The old workers are gone: say so, and step on this thread.
                        self.threads = 1;
                        return Err(BatchError::Threads(e.to_string()));
                    }
                }
            }
            self.threads = threads;
            Ok(())
        }
        #[cfg(not(feature = "parallel"))]
        {
            if threads > 1 {
                return Err(BatchError::Threads(
                    "built without the `parallel` feature: one thread only".into(),
                ));
            }
            self.threads = threads;
            Ok(())
        }
    }

    /// Advances every vehicle by `n` steps of `dt` seconds under its controls. Each
    /// vehicle takes its `n` steps through `crate::step::step_n_unchecked`, the step of a
    /// single [`crate::Vehicle`]. No allocation, except with vehicle contact on when
    /// more pairs of cars' bounding boxes overlap than the room kept for them (two
    /// per car, what [`Batch::reserve_contact_pairs`] asked for, and whatever an
    /// earlier step needed). A bad `dt` is an error and changes nothing; `n = 0` checks
    /// `dt` and returns without waking the threads. With vehicle contact on, a call of
    /// `n > 0` steps starts a new contact report ([`Batch::vehicle_contact_pairs`]) of
    /// the pairs that touch in them.
    pub fn step(&mut self, dt: f64, n: u32) -> Result<(), BatchError> {
        check_time_step(dt)?;
        if n > 0 {
            self.clear_vehicle_contact_pairs();
        }
        self.step_keeping_contact_report(dt, n)
    }

    /// [`Batch::step`], but the pairs that touch in these steps are added to the contact
    /// report of the calls before, not reported afresh: for a host that steps one step
    /// at a time within a frame and reads who hit whom once per frame (the C ABI's
    /// `rc_world_advance`). A pair in the report sums its impulses over all its steps.
    /// [`Batch::clear_vehicle_contact_pairs`] starts a new report.
    pub fn step_keeping_contact_report(&mut self, dt: f64, n: u32) -> Result<(), BatchError> {
        check_time_step(dt)?;
        if n == 0 || self.is_empty() {
            // Nothing to step: the threads are not woken.
            return Ok(());
        }
        if self.vehicle_contact.is_some() {
            // With several steps under the same controls, each row's steering once.
            let cached = n > 1 && self.work_out_steering();
            for _ in 0..n {
                self.step_with_vehicle_contact(dt, cached);
            }
            return Ok(());
        }
        let terrain: &Terrain = &self.terrain;
        let models = &self.models[..];
        let (controls, model_of) = (&self.controls[..], &self.model_of[..]);
        #[cfg(feature = "parallel")]
        if let Some(pool) = &mut self.pool {
            each!(&mut self.rows, rows => for_each_chunk(pool, rows, |start, s| {
                let r = start..start + s.len();
                step_rows(models, terrain, s, &controls[r.clone()], &model_of[r], dt, n);
            }));
            return Ok(());
        }
        each!(&mut self.rows, rows => step_rows(models, terrain, rows, controls, model_of, dt, n));
        Ok(())
    }

    /// One step of every row with the contact between vehicles: the contact forces from
    /// every state first (the broad phase on the calling thread, the pairs' narrow
    /// phase shared out like the rows, their sum in one order), then each row's step
    /// with its share of them.
    fn step_with_vehicle_contact(&mut self, dt: f64, cached_steering: bool) {
        let Some(vc) = self.vehicle_contact.as_deref_mut() else {
            return;
        };
        let terrain: &Terrain = &self.terrain;
        let models = &self.models[..];
        let (controls, model_of) = (&self.controls[..], &self.model_of[..]);
        #[cfg(feature = "parallel")]
        let pool = &mut self.pool;
        each!(&self.rows, rows => {
            let pose = |r: &_| {
                let (p, q, v, _) = Row::body(r);
                (p, q.to_mat3(), v)
            };
            #[cfg(feature = "parallel")]
            match pool {
                Some(pool) if rows.len() >= MIN_ROWS_TO_SHARE_BOUNDS => {
                    vc.find_pairs_filled(models, rows.len(), |bounds| {
                        for_each_chunk(pool, bounds, |start, part| {
                            for (k, b) in part.iter_mut().enumerate() {
                                let (p, r, v) = pose(&rows[start + k]);
                                let m = &models[model_of[start + k] as usize];
                                *b = Bounds::of(m, p, &r, v, dt);
                            }
                        })
                    });
                }
                _ => vc.find_pairs(models, model_of, rows.iter().map(pose), dt),
            }
            #[cfg(not(feature = "parallel"))]
            vc.find_pairs(models, model_of, rows.iter().map(pose), dt);
            let body_of = |row: usize| {
                let (p, q, v, w) = rows[row].body();
                (p, q.to_mat3(), v, w)
            };
            let (narrow, pairs) = vc.narrow_phase(models, model_of, &body_of, dt);
            #[cfg(feature = "parallel")]
            match pool {
                Some(pool) if pairs.len() >= MIN_PAIRS_TO_SHARE => {
                    for_each_chunk(pool, pairs, |_, part| narrow.run(part))
                }
                _ => narrow.run(pairs),
            }
            #[cfg(not(feature = "parallel"))]
            narrow.run(pairs);
        });
        vc.sum_pairs();
        vc.add_to_report(dt);
        let (wrenches, points) = (&vc.wrenches[..], &vc.points[..]);
        let steering = cached_steering.then_some(&vc.steering[..]);
        #[cfg(feature = "parallel")]
        if let Some(pool) = &mut self.pool {
            each!(&mut self.rows, rows => for_each_chunk(pool, rows, |start, s| {
                let r = start..start + s.len();
                step_rows_in_contact(
                    models,
                    terrain,
                    s,
                    &controls[r.clone()],
                    &model_of[r.clone()],
                    &wrenches[r.clone()],
                    &points[r.clone()],
                    steering.map(|s| &s[r]),
                    dt,
                );
            }));
            return;
        }
        each!(&mut self.rows, rows => step_rows_in_contact(
            models, terrain, rows, controls, model_of, wrenches, points, steering, dt
        ));
    }

    /// Works out every row's steering from its controls into the vehicle contact's
    /// buffer (on the batch's threads), for the `n` steps of one [`Batch::step`] call;
    /// false (nothing done) when vehicle contact is off.
    fn work_out_steering(&mut self) -> bool {
        let Some(vc) = self.vehicle_contact.as_deref_mut() else {
            return false;
        };
        let models = &self.models[..];
        let (controls, model_of) = (&self.controls[..], &self.model_of[..]);
        vc.steering.clear();
        vc.steering.resize(controls.len(), Steering::default());
        let fill = |start: usize, out: &mut [Steering]| {
            for (k, s) in out.iter_mut().enumerate() {
                let row = start + k;
                *s = Steering::new(&models[model_of[row] as usize], &controls[row]);
            }
        };
        #[cfg(feature = "parallel")]
        if let Some(pool) = &mut self.pool {
            for_each_chunk(pool, &mut vc.steering, fill);
            return true;
        }
        fill(0, &mut vc.steering);
        true
    }

    /// Whether the vehicles' chassis boxes collide with each other (off by default).
    pub fn vehicle_contact(&self) -> bool {
        self.vehicle_contact.is_some()
    }

    /// Turns the contact between the vehicles' chassis boxes on or off. With it on,
    /// each car's box meets every other car's through the chassis contact's damped
    /// spring and friction (the two cars' springs in series; see ARCHITECTURE.md,
    /// "Vehicle contact"), worked out from the states at the start of each step, so
    /// results stay the same whatever the thread count. Cars that never come near each
    /// other step the same bits as with it off. [`Batch::step`] then takes its `n`
    /// steps one at a time for all cars (the contact needs every car's state of the
    /// step), so of the per-call saving of `n > 1` only the steering, worked out once
    /// per call, is kept.
    pub fn set_vehicle_contact(&mut self, on: bool) {
        match (on, self.vehicle_contact.is_some()) {
            (true, false) => {
                let mut vc = VehicleContacts::for_rows(self.rows.len());
                vc.reserve_pairs(self.contact_pairs);
                self.vehicle_contact = Some(Box::new(vc));
            }
            (false, true) => self.vehicle_contact = None,
            _ => {}
        }
    }

    /// Keeps room for at least `pairs` pairs of cars whose bounding boxes overlap in one
    /// step of vehicle contact (now if it is on, else when it is turned on; the batch
    /// keeps two per car anyway), so that no step finding up to that many allocates: for a
    /// host that must never allocate in a frame, with cars that may pile up (a car
    /// among a heap touches up to a dozen others). Beyond it a step grows the list,
    /// once. Never shrinks. The room (488 bytes a pair, with the contact report's) is
    /// taken at once; more than [`MAX_CONTACT_PAIRS`] is refused and changes nothing.
    pub fn reserve_contact_pairs(&mut self, pairs: usize) -> Result<(), BatchError> {
        if pairs > MAX_CONTACT_PAIRS {
            return Err(BatchError::TooManyContactPairs(pairs));
        }
        self.contact_pairs = self.contact_pairs.max(pairs);
        if let Some(vc) = &mut self.vehicle_contact {
            vc.reserve_pairs(self.contact_pairs);
        }
        Ok(())
    }

    /// Per row: how many contact points the vehicle shared with other vehicles in the
    /// last step (0 = touching none; all 0 before the first step, for rows added since,
    /// and when vehicle contact is off). A point is a chassis corner or edge midpoint
    /// of one car inside the other's box, counted for both cars.
    pub fn vehicle_contact_points(&self, out: &mut [u32]) -> Result<(), BatchError> {
        let len = self.rows.len();
        if out.len() != len {
            return Err(BatchError::WrongLength {
                expected: len,
                got: out.len(),
            });
        }
        match &self.vehicle_contact {
            Some(vc) => out.copy_from_slice(&vc.points),
            None => out.fill(0),
        }
        Ok(())
    }

    /// How many contact points vehicle `id` shared with other vehicles in the last step
    /// (as [`Batch::vehicle_contact_points`], for one vehicle); 0 once its state is set
    /// or reset ([`Batch::set_state`], [`Batch::reset_on_ground`]) until the next step.
    pub fn vehicle_contact_points_of(&self, id: VehicleId) -> Result<u32, BatchError> {
        let row = self.row(id)?;
        Ok(self.vehicle_contact.as_ref().map_or(0, |vc| vc.points[row]))
    }

    /// The contact report: each pair of vehicles whose chassis boxes touched in the
    /// steps of the last [`Batch::step`] call (and of any
    /// [`Batch::step_keeping_contact_report`] calls since), once, with what they did over
    /// those steps. Sorted by the two vehicles' rows, the same for any thread count.
    /// Empty with vehicle contact off, before the first step and after
    /// [`Batch::restore`]; a vehicle removed, or whose state is set or reset, since is in
    /// none of them (the others keep theirs, under their rows of now). Allocates
    /// nothing. To see contacts begin and end, compare two calls' pairs by their ids.
    ///
    /// ```
    /// use std::sync::Arc;
    /// use rollcage::{Batch, Terrain, VehicleModel, VehicleParams};
    ///
    /// let mut batch = Batch::new(Arc::new(Terrain::flat()));
    /// let sedan = batch.add_model(VehicleModel::new(VehicleParams::sedan()).unwrap()).unwrap();
    /// let a = batch.add_on_ground(sedan, 0.0, 0.0, 0.0, 0.0).unwrap();
    /// let b = batch.add_on_ground(sedan, 6.0, 0.0, 0.0, 0.0).unwrap(); // 1.1 m behind its tail
    /// batch.set_vehicle_contact(true);
    /// let mut state = batch.state(a).unwrap();
    /// state.velocity_w.x = 10.0; // A runs into B's back at 10 m/s
    /// batch.set_state(a, state).unwrap();
    /// batch.step(1.0 / 240.0, 60).unwrap(); // a quarter of a second
    /// let hit = batch.vehicle_contact_pairs().next().expect("they met");
    /// assert_eq!((hit.a, hit.b), (a, b));
    /// assert!(hit.approach_speed > 9.0); // closing at about 10 m/s when they met
    /// assert!(hit.impulse_w.x < -5000.0); // B pushed A back: at least 3.3 m/s of 1500 kg
    /// ```
    pub fn vehicle_contact_pairs(&self) -> impl Iterator<Item = VehicleContactPair> + '_ {
        let ids = &self.row_ids;
        self.vehicle_contact
            .iter()
            .flat_map(|vc| vc.report())
            .map(|r| VehicleContactPair {
                a: ids[r.a as usize],
                b: ids[r.b as usize],
                steps: r.steps,
                points: r.points,
                impulse_w: r.impulse,
                normal_w: r.touch.normal,
                point_w: r.touch.point,
                depth: r.touch.depth,
                approach_speed: r.touch.approach,
            })
    }

    /// Empties the contact report ([`Batch::vehicle_contact_pairs`]) until the next
    /// step; [`Batch::step`] does so itself.
    pub fn clear_vehicle_contact_pairs(&mut self) {
        if let Some(vc) = &mut self.vehicle_contact {
            vc.clear_report();
        }
    }

    /// Calls `f(row, model, state, &mut user[row])` for every row (`user.len() ==
    /// len()`), spread over the batch's threads as [`Batch::step`] spreads its rows:
    /// per-vehicle work that reads the states, such as a controller that works out each
    /// car's next controls (into `user`, to be set with [`Batch::set_controls`]) or an
    /// observation, in parallel and without changing the batch. Which thread makes which
    /// call, and in what order, is unspecified; each `user[row]` is given to one call.
    /// A panic in `f` reaches the caller once every thread is off the rows.
    pub fn for_each_row<T: Send, F>(&mut self, user: &mut [T], f: F) -> Result<(), BatchError>
    where
        F: Fn(usize, &VehicleModel, &VehicleState, &mut T) + Sync,
    {
        let len = self.rows.len();
        if user.len() != len {
            return Err(BatchError::WrongLength {
                expected: len,
                got: user.len(),
            });
        }
        let (models, model_of) = (&self.models[..], &self.model_of[..]);
        #[cfg(feature = "parallel")]
        if let Some(pool) = &mut self.pool {
            each!(&self.rows, rows => for_each_chunk(pool, user, |start, u| {
                let r = start..start + u.len();
                visit_rows(models, start, &rows[r.clone()], &model_of[r], u, &f);
            }));
            return Ok(());
        }
        each!(&self.rows, rows => visit_rows(models, 0, rows, model_of, user, &f));
        Ok(())
    }

    /// Copies `field` of every row into `out`, row-major shaped (N, `field.width()`);
    /// see [`Field`] for units and frames.
    pub fn copy_field(&self, field: Field, out: &mut [f64]) -> Result<(), BatchError> {
        self.copy_fields(core::slice::from_ref(&field), out)
    }

    /// Several fields side by side in one pass over the rows: row `r` of `out` (shaped
    /// (N, W), W the sum of the fields' widths) holds `fields[0]` of vehicle `r`, then
    /// `fields[1]`, and so on. What an observation reads in one call instead of one per
    /// field.
    pub fn copy_fields(&self, fields: &[Field], out: &mut [f64]) -> Result<(), BatchError> {
        let w = row_width(fields, self.len(), out)?;
        if w == 0 {
            return Ok(());
        }
        each!(&self.rows, rows => write_fields(fields, rows.iter(), out, w));
        Ok(())
    }

    /// [`Batch::copy_fields`] spread over the batch's threads, for a batch of at least
    /// [`MIN_ROWS_TO_SHARE_A_READ`] rows (fewer are read on the calling thread): the same
    /// values. What a binding reads after a step, while the workers are still awake.
    pub fn copy_fields_on_threads(
        &mut self,
        fields: &[Field],
        out: &mut [f64],
    ) -> Result<(), BatchError> {
        if self.threads <= 1 || self.len() < MIN_ROWS_TO_SHARE_A_READ {
            return self.copy_fields(fields, out);
        }
        // Zero-sized slots: no allocation.
        let mut none = vec![(); self.len()];
        self.copy_fields_and_visit(fields, out, &mut none, |_, _, _| {})
    }

    /// [`Batch::copy_fields`] for the rows listed: row `k` of `out` (shaped (K, W), K =
    /// `rows.len()`) holds the fields of row `rows[k]`. What a host reads after
    /// resetting a few vehicles, instead of every row. A row past the last is
    /// [`BatchError::NoRow`] and nothing is written.
    pub fn copy_fields_of_rows(
        &self,
        fields: &[Field],
        rows: &[usize],
        out: &mut [f64],
    ) -> Result<(), BatchError> {
        let w = row_width(fields, rows.len(), out)?;
        let len = self.len();
        if let Some(&row) = rows.iter().find(|&&r| r >= len) {
            return Err(BatchError::NoRow { row, len });
        }
        if w == 0 {
            return Ok(());
        }
        each!(&self.rows, all => write_fields(fields, rows.iter().map(|&r| &all[r]), out, w));
        Ok(())
    }

    /// [`Batch::copy_fields`] spread over the batch's threads, with `f(row, &out_row,
    /// &mut user[row])` called for each row soon after its fields are written (a block
    /// of 64 rows is written, then visited), on the thread that wrote them (`user.len() == len()`): per-vehicle work on what was
    /// just read, such as an observation and a reward, in the same parallel pass as the
    /// read. Each row is written and given to `f` once; which thread makes which call,
    /// and in what order, is unspecified. A panic in `f` reaches the caller once every
    /// thread is off the rows. `out` is written even where `f` panics part way.
    pub fn copy_fields_and_visit<T: Send, F>(
        &mut self,
        fields: &[Field],
        out: &mut [f64],
        user: &mut [T],
        f: F,
    ) -> Result<(), BatchError>
    where
        F: Fn(usize, &[f64], &mut T) + Sync,
    {
        let len = self.rows.len();
        let w = row_width(fields, len, out)?;
        if user.len() != len {
            return Err(BatchError::WrongLength {
                expected: len,
                got: user.len(),
            });
        }
        #[cfg(feature = "parallel")]
        if let Some(pool) = &mut self.pool {
            let out_at = RowsPtr(out.as_mut_ptr());
            each!(&self.rows, rows => for_each_chunk(pool, user, |start, u| {
                // SAFETY: the chunks of `user` are disjoint ranges `start..start +
                // u.len()` of rows, so their ranges of `out` (W values a row, whose
                // length was checked above) are disjoint too, and `out` is borrowed
                // mutably until the pass returns.
                let o = unsafe {
                    std::slice::from_raw_parts_mut(out_at.get().add(start * w), u.len() * w)
                };
                read_and_visit(fields, w, start, &rows[start..start + u.len()], o, u, &f);
            }));
            return Ok(());
        }
        each!(&self.rows, rows => read_and_visit(fields, w, 0, rows, out, user, &f));
        Ok(())
    }

    /// Rangefinder readings of every car (`crate::rangefinder`): row `r` of `out`
    /// (shaped (N, K), K = `rays.len()`) holds the distance (m) from each ray's origin
    /// on car `r` along its direction (both fixed to the body) to the first ground or
    /// primitive within `range` (m), `f64::INFINITY` where there is none, 0 where the
    /// origin is inside one. Other cars are not seen
    /// ([`Batch::rangefinders_seeing_vehicles`] sees them). Refused before anything is
    /// written: a non-finite origin, a direction not finite or shorter than 1e-9, a
    /// range outside (0, [`crate::rangefinder::MAX_RANGE`]] m, or a wrong `out` length.
    pub fn rangefinders(
        &self,
        rays: &[Rangefinder],
        range: f64,
        out: &mut [f64],
    ) -> Result<(), BatchError> {
        let unit = self.checked_rays(rays, range, out)?;
        self.read_rays_here(&unit, range, out, None);
        Ok(())
    }

    /// [`Batch::rangefinders`] spread over the batch's threads, for a batch of at least
    /// [`MIN_ROWS_TO_SHARE_A_READ`] rows (fewer are read on the calling thread): the
    /// same values, refused the same way. What a binding reads for a policy after a
    /// step. It allocates one slice handle a row for the pass.
    pub fn rangefinders_on_threads(
        &mut self,
        rays: &[Rangefinder],
        range: f64,
        out: &mut [f64],
    ) -> Result<(), BatchError> {
        self.read_rays(rays, range, out, false)
    }

    /// [`Batch::rangefinders_on_threads`], the rays also meeting the chassis boxes of
    /// the other cars (a car's own box is not seen): for traffic, where a policy must
    /// see the car ahead. The boxes are taken at the cars' current states, once for the
    /// call (a sorted list, allocated for it); a ray tests those whose bounding box
    /// overlaps its own.
    pub fn rangefinders_seeing_vehicles(
        &mut self,
        rays: &[Rangefinder],
        range: f64,
        out: &mut [f64],
    ) -> Result<(), BatchError> {
        self.read_rays(rays, range, out, true)
    }

    /// The rays with unit directions, once `rays`, `range` and `out`'s length (N x K)
    /// are checked.
    fn checked_rays(
        &self,
        rays: &[Rangefinder],
        range: f64,
        out: &[f64],
    ) -> Result<Vec<Rangefinder>, BatchError> {
        let unit: Vec<Rangefinder> = checked_rangefinders(rays, range)
            .map_err(BatchError::Rangefinder)?
            .collect();
        if out.len() != self.len() * rays.len() {
            return Err(BatchError::WrongLength {
                expected: self.len() * rays.len(),
                got: out.len(),
            });
        }
        Ok(unit)
    }

    /// The rangefinders of every row, on the batch's threads from
    /// [`MIN_ROWS_TO_SHARE_A_READ`] rows, seeing the other cars' boxes if `vehicles`.
    fn read_rays(
        &mut self,
        rays: &[Rangefinder],
        range: f64,
        out: &mut [f64],
        vehicles: bool,
    ) -> Result<(), BatchError> {
        let unit = self.checked_rays(rays, range, out)?;
        let k = rays.len();
        if k == 0 || self.is_empty() {
            return Ok(());
        }
        let boxes = vehicles.then(|| {
            VehicleBoxes::new(
                (0..self.len())
                    .map(|r| (&self.models[self.model_of[r] as usize], self.state_at(r))),
            )
        });
        if self.threads <= 1 || self.len() < MIN_ROWS_TO_SHARE_A_READ {
            self.read_rays_here(&unit, range, out, boxes.as_ref());
            return Ok(());
        }
        let terrain = Arc::clone(&self.terrain);
        let mut rows: Vec<&mut [f64]> = out.chunks_exact_mut(k).collect();
        self.for_each_row(&mut rows, |row, _, state, o| {
            let seen = boxes.as_ref().map(|b| (b, row));
            read_rangefinders(&terrain, state, unit.iter().copied(), range, o, seen);
        })
    }

    /// The unit rays `unit` of every row on the calling thread into `out` (checked: N x
    /// K), seeing `boxes` (the other cars') if given.
    fn read_rays_here(
        &self,
        unit: &[Rangefinder],
        range: f64,
        out: &mut [f64],
        boxes: Option<&VehicleBoxes>,
    ) {
        for (row, o) in out.chunks_exact_mut(unit.len().max(1)).enumerate() {
            let seen = boxes.map(|b| (b, row));
            let state = self.state_at(row);
            read_rangefinders(&self.terrain, &state, unit.iter().copied(), range, o, seen);
        }
    }

    /// Centre-of-mass positions (m, world), shaped (N, 3).
    pub fn positions(&self, out: &mut [f64]) -> Result<(), BatchError> {
        self.copy_field(Field::Position, out)
    }

    /// Orientations `rot_wb` as unit quaternions `[x, y, z, w]`, shaped (N, 4).
    pub fn rotations(&self, out: &mut [f64]) -> Result<(), BatchError> {
        self.copy_field(Field::Rotation, out)
    }

    /// Centre-of-mass velocities (m/s, world), shaped (N, 3).
    pub fn velocities(&self, out: &mut [f64]) -> Result<(), BatchError> {
        self.copy_field(Field::Velocity, out)
    }

    /// Angular velocities (rad/s, world), shaped (N, 3).
    pub fn angular_velocities(&self, out: &mut [f64]) -> Result<(), BatchError> {
        self.copy_field(Field::AngularVelocity, out)
    }

    /// Wheel contact flags (1.0 touching, 0.0 not), shaped (N, 4), wheels FL, FR, RL, RR.
    pub fn wheel_contacts(&self, out: &mut [f64]) -> Result<(), BatchError> {
        self.copy_field(Field::WheelInContact, out)
    }

    /// Wheel normal loads (N), shaped (N, 4), wheels FL, FR, RL, RR.
    pub fn wheel_loads(&self, out: &mut [f64]) -> Result<(), BatchError> {
        self.copy_field(Field::WheelLoad, out)
    }

    /// Bytes a batch stores per vehicle (state row, controls, model index, id tables),
    /// from the types' sizes, with or without the wheels' world vectors
    /// ([`Batch::set_keep_wheel_vectors`]); the models themselves are shared and not
    /// counted. 796 with the wheel vectors, 476 without.
    pub const fn bytes_per_vehicle(keep_wheel_vectors: bool) -> usize {
        (if keep_wheel_vectors {
            core::mem::size_of::<VehicleState>()
        } else {
            core::mem::size_of::<CompactState>()
        }) + core::mem::size_of::<Controls>()
            + core::mem::size_of::<u32>()
            + core::mem::size_of::<VehicleId>()
            + core::mem::size_of::<Slot>()
    }
}

/// [`Batch::check_state`]'s test, shared by every method that takes a state.
fn check_state(s: &VehicleState) -> Result<(), BatchError> {
    if s.position_w.is_finite()
        && s.rotation_wb.is_finite()
        && s.velocity_w.is_finite()
        && s.angular_velocity_w.is_finite()
    {
        if s.speeds_within_bounds() {
            Ok(())
        } else {
            Err(BatchError::TooFast {
                speed: s.velocity_w.length(),
                angular_speed: s.angular_velocity_w.length(),
            })
        }
    } else {
        Err(BatchError::NonFiniteState)
    }
}

// ---------------------------------------------------------------------------------
// Snapshot and restore.

/// Magic of [`BatchSnapshot::to_bytes`]: "RCBATCH" and a NUL.
pub const BATCH_SNAPSHOT_MAGIC: [u8; 8] = *b"RCBATCH\0";
/// Version of the byte format of [`BatchSnapshot`]; bumped on any layout change.
/// Version 2 added the anti-roll bars to the parameters; version 1 files are still
/// read, as cars without bars.
pub const BATCH_SNAPSHOT_VERSION: u32 = 2;
/// What a batch snapshot is called in errors.
pub(crate) const BATCH_SNAPSHOT_NAME: &str = "rollcage batch snapshot";

/// Everything a [`Batch`] holds apart from its terrain and thread setting: the models,
/// the id table (slots with their generations and the free list), and per row the id,
/// model, controls and full state (whose `time` is the vehicle's clock). Restoring it
/// continues the simulation bit for bit, and ids issued before the snapshot stay valid
/// (or stale) exactly as they were.
#[derive(Clone, Debug, PartialEq)]
pub struct BatchSnapshot {
    terrain_fingerprint: u64,
    models: Vec<VehicleModel>,
    slots: Vec<Slot>,
    free_slots: Vec<u32>,
    row_ids: Vec<VehicleId>,
    model_of: Vec<u32>,
    controls: Vec<Controls>,
    states: Vec<VehicleState>,
}

impl BatchSnapshot {
    /// Number of vehicles.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Whether it holds no vehicle.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// The states in row order.
    pub fn states(&self) -> &[VehicleState] {
        &self.states
    }

    /// [`snapshot::terrain_fingerprint`] of the terrain it was taken on.
    pub fn terrain_fingerprint(&self) -> u64 {
        self.terrain_fingerprint
    }

    /// The versioned little-endian encoding (layout in `docs/reliability.md`):
    /// a frame ([`snapshot::frame`]: magic `RCBATCH\0`, version, length, FNV-1a
    /// checksum) around the terrain fingerprint, the models' parameters, the slots,
    /// the free list and the rows.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::new();
        w.u64(self.terrain_fingerprint);
        w.len(self.models.len());
        for m in &self.models {
            snapshot::write_params(&mut w, m.params());
        }
        w.len(self.slots.len());
        for s in &self.slots {
            w.u32(s.generation);
            w.u32(s.row);
        }
        w.len(self.free_slots.len());
        for &f in &self.free_slots {
            w.u32(f);
        }
        w.len(self.states.len());
        for r in 0..self.states.len() {
            w.u32(self.row_ids[r].index);
            w.u32(self.row_ids[r].generation);
            w.u32(self.model_of[r]);
            snapshot::write_controls(&mut w, &self.controls[r]);
            snapshot::write_state(&mut w, &self.states[r]);
        }
        snapshot::frame(
            &BATCH_SNAPSHOT_MAGIC,
            BATCH_SNAPSHOT_VERSION,
            &w.into_bytes(),
        )
    }

    /// Reads [`BatchSnapshot::to_bytes`]. Never panics: a cut, changed, foreign or
    /// newer input is an error, and so is content that no batch could hold (invalid
    /// parameters, an id table that does not match the rows, a non-finite state).
    pub fn from_bytes(bytes: &[u8]) -> Result<BatchSnapshot, SnapshotError> {
        let (version, body) = snapshot::unframe_versions(
            bytes,
            &BATCH_SNAPSHOT_MAGIC,
            1..=BATCH_SNAPSHOT_VERSION,
            BATCH_SNAPSHOT_NAME,
        )?;
        let layout = if version == 1 {
            snapshot::ParamsLayout::BeforeAntiRoll
        } else {
            snapshot::ParamsLayout::WithAntiRoll
        };
        let bad = |m: String| SnapshotError::Invalid(m);
        let mut r = Reader::new(body);
        let terrain_fingerprint = r.u64()?;
        let n_models = r.count(8)?;
        let mut models = Vec::with_capacity(n_models);
        for k in 0..n_models {
            let p = snapshot::read_params_in(&mut r, layout)?;
            models.push(VehicleModel::new(p).map_err(|e| bad(format!("model {k}: {e}")))?);
        }
        let n_slots = r.count(8)?;
        let mut slots = Vec::with_capacity(n_slots);
        for _ in 0..n_slots {
            slots.push(Slot {
                generation: r.u32()?,
                row: r.u32()?,
            });
        }
        let n_free = r.count(4)?;
        let mut free_slots = Vec::with_capacity(n_free);
        for _ in 0..n_free {
            free_slots.push(r.u32()?);
        }
        let rows = r.count(12)?;
        let mut row_ids = Vec::with_capacity(rows);
        let mut model_of = Vec::with_capacity(rows);
        let mut controls = Vec::with_capacity(rows);
        let mut states = Vec::with_capacity(rows);
        for _ in 0..rows {
            row_ids.push(VehicleId {
                index: r.u32()?,
                generation: r.u32()?,
            });
            model_of.push(r.u32()?);
            controls.push(snapshot::read_controls(&mut r)?);
            states.push(snapshot::read_state(&mut r)?);
        }
        r.finish()?;
        // The id table must be one a batch could have built.
        if rows >= FREE as usize {
            return Err(bad(format!("{rows} rows is more than a batch holds")));
        }
        for (row, (id, &m)) in row_ids.iter().zip(&model_of).enumerate() {
            if m as usize >= models.len() {
                return Err(bad(format!("row {row}: model {m} of {}", models.len())));
            }
            match slots.get(id.index as usize) {
                Some(s) if s.generation == id.generation && s.row as usize == row => {}
                _ => {
                    return Err(bad(format!(
                        "row {row}: id {}:{} does not match the slot table",
                        id.index, id.generation
                    )))
                }
            }
        }
        let live = slots.iter().filter(|s| s.row != FREE).count();
        if live != rows {
            return Err(bad(format!("{live} live slots for {rows} rows")));
        }
        let mut seen = vec![false; slots.len()];
        for &f in &free_slots {
            match slots.get(f as usize) {
                Some(s) if s.row == FREE && !seen[f as usize] => seen[f as usize] = true,
                _ => return Err(bad(format!("free slot {f} is in use, repeated or unknown"))),
            }
        }
        Ok(BatchSnapshot {
            terrain_fingerprint,
            models,
            slots,
            free_slots,
            row_ids,
            model_of,
            controls,
            states,
        })
    }
}

impl Batch {
    /// [`snapshot::terrain_fingerprint`] of this batch's terrain (computed once).
    pub fn terrain_fingerprint(&self) -> u64 {
        *self
            .terrain_fingerprint
            .get_or_init(|| snapshot::terrain_fingerprint(&self.terrain))
    }

    /// The batch's full state (see [`BatchSnapshot`]); the terrain is referred to by
    /// its fingerprint, not copied.
    pub fn snapshot(&self) -> BatchSnapshot {
        BatchSnapshot {
            terrain_fingerprint: self.terrain_fingerprint(),
            models: self.models.clone(),
            slots: self.slots.clone(),
            free_slots: self.free_slots.clone(),
            row_ids: self.row_ids.clone(),
            model_of: self.model_of.clone(),
            controls: self.controls.clone(),
            states: self.states().collect(),
        }
    }

    /// A batch on `terrain` holding `snapshot` (stepping on the calling thread). The
    /// terrain must be the one the snapshot was taken on (same fingerprint).
    pub fn from_snapshot(
        terrain: Arc<Terrain>,
        snapshot: &BatchSnapshot,
    ) -> Result<Batch, SnapshotError> {
        let mut b = Batch::new(terrain);
        b.restore(snapshot)?;
        Ok(b)
    }

    /// Replaces everything but the terrain and the thread setting with `snapshot`.
    /// Refused (and nothing changes) when the snapshot was taken on another terrain.
    pub fn restore(&mut self, snapshot: &BatchSnapshot) -> Result<(), SnapshotError> {
        let given = self.terrain_fingerprint();
        if snapshot.terrain_fingerprint != given {
            return Err(SnapshotError::TerrainMismatch {
                snapshot: snapshot.terrain_fingerprint,
                given,
            });
        }
        let s = snapshot.clone();
        self.models = s.models;
        self.slots = s.slots;
        self.free_slots = s.free_slots;
        self.row_ids = s.row_ids;
        self.model_of = s.model_of;
        self.controls = s.controls;
        self.rows.clear();
        for state in &s.states {
            self.rows.push(state);
        }
        if let Some(vc) = &mut self.vehicle_contact {
            **vc = VehicleContacts::for_rows(self.row_ids.len());
        }
        Ok(())
    }

    /// [`VehicleModel::stability_warnings`] of every model for step `dt` (s), with the
    /// model each belongs to; empty when every model is within its bounds at `dt`.
    pub fn stability_warnings(&self, dt: f64) -> Vec<(ModelId, StabilityWarning)> {
        let mut out = Vec::new();
        for (k, m) in self.models.iter().enumerate() {
            for w in m.stability_warnings(dt) {
                out.push((ModelId(k as u32), w));
            }
        }
        out
    }
}

#[cfg(all(test, feature = "parallel"))]
mod tests {
    use super::*;
    use crate::{scenes, VehicleParams};

    /// Small enough for Miri (`cargo +nightly miri test -p rollcage --lib batch`), which
    /// checks the row slices `step` hands to the workers, of whole and of compact rows;
    /// tests/batch.rs covers big fleets.
    #[test]
    fn rows_stepped_on_three_threads_equal_rows_stepped_on_one() {
        // Small hills (17 x 17 samples over 64 m), so Miri builds the terrain quickly.
        let terrain = Arc::new(scenes::hills(17, 64.0, 1.0));
        let fleet = |threads: usize, whole: bool| {
            let mut b = Batch::new(terrain.clone());
            b.set_threads(threads).unwrap();
            b.set_keep_wheel_vectors(whole);
            let m = b
                .add_model(VehicleModel::new(VehicleParams::sedan()).unwrap())
                .unwrap();
            for i in 0..13 {
                let (x, y, yaw) = (
                    4.0 * (i % 5) as f64 - 8.0,
                    6.0 * (i / 5) as f64 - 6.0,
                    0.5 * i as f64,
                );
                let id = b.add_on_ground(m, x, y, yaw, 0.0).unwrap();
                b.set_controls(id, scenes::bench_fleet_controls(i, 0.0))
                    .unwrap();
            }
            b.step(1.0 / 60.0, 3).unwrap();
            b
        };
        let (one, three) = (fleet(1, true), fleet(3, true));
        assert_eq!(three.threads(), 3);
        for (a, b) in one.states().zip(three.states()) {
            assert_eq!(a.bit_hash(), b.bit_hash());
        }
        let (one, three) = (fleet(1, false), fleet(3, false));
        for (a, b) in one.states().zip(three.states()) {
            assert_eq!(a.bit_hash(), b.bit_hash());
        }
        // for_each_row hands each caller slot to exactly one call, of its own row.
        let mut three = three;
        let mut seen = vec![(usize::MAX, 0u64); three.len()];
        three
            .for_each_row(&mut seen, |row, _, s, slot| *slot = (row, s.bit_hash()))
            .unwrap();
        for (r, (&(row, hash), s)) in seen.iter().zip(one.states()).enumerate() {
            assert_eq!((row, hash), (r, s.bit_hash()));
        }
    }
}
