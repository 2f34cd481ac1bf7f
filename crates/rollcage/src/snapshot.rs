//! Bit-exact snapshots: a versioned, little-endian byte format for parameters, states,
//! controls and terrains, framed with a magic, a version, a length and a checksum.
//!
//! [`crate::Batch::snapshot`] and [`crate::Batch::from_snapshot`] use it to save and
//! restore a whole batch; the replay files of `rollcage-scenario` reuse the same pieces.
//! Every `f64` is stored as its IEEE-754 bits, so a restored simulation continues
//! bit for bit. Decoding never panics: a short, corrupt, foreign or newer input is a
//! [`SnapshotError`]. The layout is documented in `docs/reliability.md`.
//!
//! No I/O here: bytes in, bytes out. Files are the callers' business.

use crate::controls::Controls;
use crate::math::{Mat3, Quat, Vec3};
use crate::params::{
    ChassisBox, DampingVelocityReading, DriveLayout, GroundPlaneReading, ModelReadings, SpringMode,
    VehicleParams, WHEEL_COUNT,
};
use crate::state::{VehicleState, WheelState};
use crate::terrain::{
    FrictionMap, Ground, Heightfield, Plane, Primitive, Shape, Surface, Terrain, TriangleMesh,
};

/// Why bytes could not be read back.
#[derive(Clone, Debug, PartialEq)]
pub enum SnapshotError {
    /// The input ends before the data it announces (a cut-off file).
    Truncated {
        /// Byte offset where more was needed.
        at: usize,
    },
    /// The first 8 bytes are not this kind of file.
    WrongMagic {
        /// What was expected (for the message).
        expected: &'static str,
    },
    /// A format version this build cannot read.
    UnsupportedVersion {
        /// Version in the input.
        found: u32,
        /// The newest version this build reads (the one it writes).
        supported: u32,
    },
    /// The checksum does not match: the bytes were changed after they were written.
    ChecksumMismatch {
        /// Checksum stored in the input.
        stored: u64,
        /// Checksum of the bytes as read.
        computed: u64,
    },
    /// The input is another kind of rollcage file (a batch snapshot given where a
    /// vehicle snapshot is expected, a replay, ...).
    WrongKind {
        /// What was expected.
        expected: &'static str,
        /// What the input is.
        found: &'static str,
    },
    /// Bytes after the end of the data.
    TrailingBytes {
        /// How many.
        count: usize,
    },
    /// The data decodes but describes something impossible (a bad parameter, an index
    /// out of range, a non-finite state); the message says what.
    Invalid(String),
    /// The snapshot was taken on another terrain than the one it is restored onto.
    TerrainMismatch {
        /// Fingerprint stored in the snapshot.
        snapshot: u64,
        /// Fingerprint of the terrain given.
        given: u64,
    },
}

impl core::fmt::Display for SnapshotError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SnapshotError::Truncated { at } => {
                write!(f, "truncated: the data ends at byte {at}, before its end")
            }
            SnapshotError::WrongMagic { expected } => {
                write!(f, "not a {expected} (the first 8 bytes do not match)")
            }
            SnapshotError::UnsupportedVersion { found, supported } => write!(
                f,
                "format version {found} is not supported (this build reads versions up to {supported})"
            ),
            SnapshotError::ChecksumMismatch { stored, computed } => write!(
                f,
                "corrupt: checksum {computed:#018x} of the data != stored {stored:#018x}"
            ),
            SnapshotError::WrongKind { expected, found } => {
                write!(f, "this is a {found}, not a {expected}")
            }
            SnapshotError::TrailingBytes { count } => {
                write!(f, "corrupt: {count} unexpected byte(s) after the end")
            }
            SnapshotError::Invalid(m) => write!(f, "invalid content: {m}"),
            SnapshotError::TerrainMismatch { snapshot, given } => write!(
                f,
                "the snapshot belongs to terrain {snapshot:#018x}, not to this terrain ({given:#018x})"
            ),
        }
    }
}

impl std::error::Error for SnapshotError {}

fn invalid(m: impl Into<String>) -> SnapshotError {
    SnapshotError::Invalid(m.into())
}

/// FNV-1a, 64 bit, over bytes: the checksum of framed data and the terrain fingerprint.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Appends little-endian values to a byte buffer.
#[derive(Clone, Debug, Default)]
pub struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    /// An empty buffer.
    pub fn new() -> Writer {
        Writer::default()
    }
    /// The bytes written.
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }
    /// One byte.
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    /// A `u32`, little-endian.
    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// A `u64`, little-endian.
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// An `f64` as its IEEE-754 bits, little-endian.
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    /// A length or count, as `u64`.
    pub fn len(&mut self, n: usize) {
        self.u64(n as u64);
    }
    /// A boolean as one byte, 0 or 1.
    pub fn bool(&mut self, v: bool) {
        self.u8(v as u8);
    }
    /// A vector: x, y, z.
    pub fn vec3(&mut self, v: Vec3) {
        self.f64(v.x);
        self.f64(v.y);
        self.f64(v.z);
    }
    /// A quaternion: x, y, z, w.
    pub fn quat(&mut self, q: Quat) {
        for c in q.to_array() {
            self.f64(c);
        }
    }
    /// A UTF-8 string: byte length (`u64`), then the bytes.
    pub fn str(&mut self, s: &str) {
        self.bytes(s.as_bytes());
    }
    /// A byte string: length (`u64`), then the bytes.
    pub fn bytes(&mut self, b: &[u8]) {
        self.len(b.len());
        self.buf.extend_from_slice(b);
    }
}

/// Reads little-endian values; every read checks the length first.
#[derive(Clone, Debug)]
pub struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// Reads `data` from its start.
    pub fn new(data: &'a [u8]) -> Reader<'a> {
        Reader { data, pos: 0 }
    }
    /// Bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }
    /// Fails unless every byte was read.
    pub fn finish(&self) -> Result<(), SnapshotError> {
        match self.remaining() {
            0 => Ok(()),
            count => Err(SnapshotError::TrailingBytes { count }),
        }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], SnapshotError> {
        if self.remaining() < n {
            return Err(SnapshotError::Truncated {
                at: self.data.len(),
            });
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    /// One byte.
    pub fn u8(&mut self) -> Result<u8, SnapshotError> {
        Ok(self.take(1)?[0])
    }
    /// A `u32`.
    pub fn u32(&mut self) -> Result<u32, SnapshotError> {
        let mut b = [0; 4];
        b.copy_from_slice(self.take(4)?);
        Ok(u32::from_le_bytes(b))
    }
    /// A `u64`.
    pub fn u64(&mut self) -> Result<u64, SnapshotError> {
        let mut b = [0; 8];
        b.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(b))
    }
    /// An `f64` from its bits.
    pub fn f64(&mut self) -> Result<f64, SnapshotError> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// A count of items of at least `item_bytes` bytes each; refused when the rest of
    /// the input could not hold that many (so a corrupt count cannot ask for a huge
    /// allocation).
    pub fn count(&mut self, item_bytes: usize) -> Result<usize, SnapshotError> {
        let n = self.u64()?;
        let fits = usize::try_from(n)
            .ok()
            .filter(|&n| n.saturating_mul(item_bytes.max(1)) <= self.remaining());
        fits.ok_or(SnapshotError::Truncated {
            at: self.data.len(),
        })
    }
    /// A boolean byte (0 or 1; anything else is invalid).
    pub fn bool(&mut self) -> Result<bool, SnapshotError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            v => Err(invalid(format!("boolean byte {v} is neither 0 nor 1"))),
        }
    }
    /// A vector.
    pub fn vec3(&mut self) -> Result<Vec3, SnapshotError> {
        Ok(Vec3::new(self.f64()?, self.f64()?, self.f64()?))
    }
    /// A quaternion (not renormalised: the bits are kept).
    pub fn quat(&mut self) -> Result<Quat, SnapshotError> {
        Ok(Quat::from_array([
            self.f64()?,
            self.f64()?,
            self.f64()?,
            self.f64()?,
        ]))
    }
    /// A byte string.
    pub fn bytes(&mut self) -> Result<&'a [u8], SnapshotError> {
        let n = self.count(1)?;
        self.take(n)
    }
    /// A UTF-8 string.
    pub fn str(&mut self) -> Result<&'a str, SnapshotError> {
        std::str::from_utf8(self.bytes()?).map_err(|_| invalid("a string is not UTF-8"))
    }
}

/// Bytes of the frame around a body: magic (8), version (4), body length (8), and after
/// the body the checksum (8).
pub const FRAME_OVERHEAD: usize = 8 + 4 + 8 + 8;

/// Frames `body`: `magic | version u32 | body length u64 | body | fnv1a64 of all before`.
pub fn frame(magic: &[u8; 8], version: u32, body: &[u8]) -> Vec<u8> {
    let mut w = Writer::new();
    w.buf.extend_from_slice(magic);
    w.u32(version);
    w.bytes(body);
    let sum = fnv1a(&w.buf);
    w.u64(sum);
    w.into_bytes()
}

/// The rollcage files framed by [`frame`]: magic and name. The replay's magic is
/// `rollcage_scenario::replay::REPLAY_MAGIC`.
pub const KNOWN_MAGICS: [(&[u8; 8], &str); 4] = [
    (&TERRAIN_MAGIC, TERRAIN_NAME),
    (
        &crate::batch::BATCH_SNAPSHOT_MAGIC,
        crate::batch::BATCH_SNAPSHOT_NAME,
    ),
    (
        &crate::vehicle::VEHICLE_SNAPSHOT_MAGIC,
        crate::vehicle::VEHICLE_SNAPSHOT_NAME,
    ),
    (b"RCREPLAY", "rollcage replay"),
];

/// Checks the frame written by [`frame`] and returns the body. `what` names the kind of
/// file in errors. Checked in this order: magic, version, length, checksum. Another
/// rollcage file's magic ([`KNOWN_MAGICS`]) is [`SnapshotError::WrongKind`], any other
/// [`SnapshotError::WrongMagic`].
pub fn unframe<'a>(
    bytes: &'a [u8],
    magic: &[u8; 8],
    version: u32,
    what: &'static str,
) -> Result<&'a [u8], SnapshotError> {
    unframe_versions(bytes, magic, version..=version, what).map(|(_, body)| body)
}

/// [`unframe`] for a reader of several format versions: any in `versions` is
/// accepted, and returned with the body. A version outside it is
/// [`SnapshotError::UnsupportedVersion`] naming the newest.
pub fn unframe_versions<'a>(
    bytes: &'a [u8],
    magic: &[u8; 8],
    versions: core::ops::RangeInclusive<u32>,
    what: &'static str,
) -> Result<(u32, &'a [u8]), SnapshotError> {
    if bytes.len() < 8 || &bytes[..8] != magic {
        let other = KNOWN_MAGICS
            .iter()
            .find(|(m, _)| bytes.len() >= 8 && &bytes[..8] == *m && *m != magic);
        return Err(match other {
            Some(&(_, found)) => SnapshotError::WrongKind {
                expected: what,
                found,
            },
            None => SnapshotError::WrongMagic { expected: what },
        });
    }
    let mut r = Reader::new(&bytes[8..]);
    let found = r
        .u32()
        .map_err(|_| SnapshotError::Truncated { at: bytes.len() })?;
    if !versions.contains(&found) {
        return Err(SnapshotError::UnsupportedVersion {
            found,
            supported: *versions.end(),
        });
    }
    let body = r.bytes()?;
    let body_end = bytes.len() - r.remaining();
    let stored = r.u64()?;
    r.finish()?;
    let computed = fnv1a(&bytes[..body_end]);
    if stored != computed {
        return Err(SnapshotError::ChecksumMismatch { stored, computed });
    }
    Ok((found, body))
}

// ---------------------------------------------------------------------------------
// Parameters, controls, states.

/// Writes every field of `p` (enums as one byte each), in declaration order but for the
/// anti-roll bars, which come last ([`ParamsLayout::WithAntiRoll`]).
pub fn write_params(w: &mut Writer, p: &VehicleParams) {
    w.f64(p.mass);
    for row in p.inertia_b.rows {
        for v in row {
            w.f64(v);
        }
    }
    for m in p.wheel_mounts_b {
        w.vec3(m);
    }
    w.f64(p.wheel_radius);
    w.f64(p.suspension_rest_length);
    w.f64(p.suspension_travel);
    w.u8(match p.spring_mode {
        SpringMode::FrequencyAndDamping => 0,
        SpringMode::StiffnessAndDamping => 1,
    });
    w.f64(p.suspension_frequency_hz);
    w.f64(p.suspension_damping_ratio);
    w.f64(p.suspension_stiffness);
    w.f64(p.suspension_damping);
    w.f64(p.max_steer_angle);
    w.f64(p.ackermann);
    w.f64(p.cornering_constant);
    w.f64(p.tyre_grip);
    w.f64(p.drive_force);
    w.u8(match p.drive {
        DriveLayout::Front => 0,
        DriveLayout::Rear => 1,
        DriveLayout::All => 2,
    });
    w.f64(p.brake_force);
    w.f64(p.brake_front_share);
    w.f64(p.handbrake_force);
    w.f64(p.drag_constant);
    w.f64(p.rolling_resistance);
    w.vec3(p.chassis.center_b);
    w.vec3(p.chassis.half_extents);
    w.f64(p.chassis_contact_frequency_hz);
    w.f64(p.chassis_contact_damping_ratio);
    w.f64(p.chassis_friction);
    w.vec3(p.gravity_w);
    w.u8(match p.readings.ground_plane {
        GroundPlaneReading::PerWheel => 0,
        GroundPlaneReading::ThreeContactPlane => 1,
        GroundPlaneReading::WheelDisc => 2,
    });
    w.u8(match p.readings.damping_velocity {
        DampingVelocityReading::ContactPoint => 0,
        DampingVelocityReading::BodyLinear => 1,
    });
    w.bool(p.readings.friction_limit);
    w.f64(p.readings.cornering_speed_floor);
    w.f64(p.anti_roll_stiffness_front);
    w.f64(p.anti_roll_stiffness_rear);
}

/// Which fields a file's parameters hold: files written before the anti-roll bars
/// (vehicle and batch snapshots of version 1, replays of versions 1 and 2) end at
/// `readings.cornering_speed_floor`, and read as cars without bars.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamsLayout {
    /// Without `anti_roll_stiffness_front` and `_rear` (both read as 0).
    BeforeAntiRoll,
    /// Every field, the bars last: what [`write_params`] writes.
    WithAntiRoll,
}

fn enum_byte<T>(r: &mut Reader, field: &str, values: &[T]) -> Result<T, SnapshotError>
where
    T: Copy,
{
    let v = r.u8()?;
    values
        .get(v as usize)
        .copied()
        .ok_or_else(|| invalid(format!("`{field}` = {v} is not a known value")))
}

/// Reads parameters written by [`write_params`] (not validated: the model does that).
pub fn read_params(r: &mut Reader) -> Result<VehicleParams, SnapshotError> {
    read_params_in(r, ParamsLayout::WithAntiRoll)
}

/// Reads parameters of `layout` (not validated: the model does that).
pub fn read_params_in(
    r: &mut Reader,
    layout: ParamsLayout,
) -> Result<VehicleParams, SnapshotError> {
    let mut p = read_params_before_anti_roll(r)?;
    if layout == ParamsLayout::WithAntiRoll {
        p.anti_roll_stiffness_front = r.f64()?;
        p.anti_roll_stiffness_rear = r.f64()?;
    }
    Ok(p)
}

fn read_params_before_anti_roll(r: &mut Reader) -> Result<VehicleParams, SnapshotError> {
    let mass = r.f64()?;
    let mut rows = [[0.0; 3]; 3];
    for row in &mut rows {
        for v in row.iter_mut() {
            *v = r.f64()?;
        }
    }
    let mut wheel_mounts_b = [Vec3::ZERO; WHEEL_COUNT];
    for m in &mut wheel_mounts_b {
        *m = r.vec3()?;
    }
    Ok(VehicleParams {
        mass,
        inertia_b: Mat3 { rows },
        wheel_mounts_b,
        wheel_radius: r.f64()?,
        suspension_rest_length: r.f64()?,
        suspension_travel: r.f64()?,
        spring_mode: enum_byte(
            r,
            "spring_mode",
            &[
                SpringMode::FrequencyAndDamping,
                SpringMode::StiffnessAndDamping,
            ],
        )?,
        suspension_frequency_hz: r.f64()?,
        suspension_damping_ratio: r.f64()?,
        suspension_stiffness: r.f64()?,
        suspension_damping: r.f64()?,
        anti_roll_stiffness_front: 0.0,
        anti_roll_stiffness_rear: 0.0,
        max_steer_angle: r.f64()?,
        ackermann: r.f64()?,
        cornering_constant: r.f64()?,
        tyre_grip: r.f64()?,
        drive_force: r.f64()?,
        drive: enum_byte(
            r,
            "drive",
            &[DriveLayout::Front, DriveLayout::Rear, DriveLayout::All],
        )?,
        brake_force: r.f64()?,
        brake_front_share: r.f64()?,
        handbrake_force: r.f64()?,
        drag_constant: r.f64()?,
        rolling_resistance: r.f64()?,
        chassis: ChassisBox {
            center_b: r.vec3()?,
            half_extents: r.vec3()?,
        },
        chassis_contact_frequency_hz: r.f64()?,
        chassis_contact_damping_ratio: r.f64()?,
        chassis_friction: r.f64()?,
        gravity_w: r.vec3()?,
        readings: ModelReadings {
            ground_plane: enum_byte(
                r,
                "readings.ground_plane",
                &[
                    GroundPlaneReading::PerWheel,
                    GroundPlaneReading::ThreeContactPlane,
                    GroundPlaneReading::WheelDisc,
                ],
            )?,
            damping_velocity: enum_byte(
                r,
                "readings.damping_velocity",
                &[
                    DampingVelocityReading::ContactPoint,
                    DampingVelocityReading::BodyLinear,
                ],
            )?,
            friction_limit: r.bool()?,
            cornering_speed_floor: r.f64()?,
        },
    })
}

/// Bytes [`write_controls`] writes.
pub const CONTROLS_BYTES: usize = 4 * 8 + 1;

/// Writes controls: throttle, brake, steer, handbrake (f64), reverse (byte).
pub fn write_controls(w: &mut Writer, c: &Controls) {
    w.f64(c.throttle);
    w.f64(c.brake);
    w.f64(c.steer);
    w.f64(c.handbrake);
    w.bool(c.reverse);
}

/// Reads controls; NaN is refused, out-of-range values must already be clamped (what
/// [`Controls::validated`] returns), so a restored control is exactly the one saved.
pub fn read_controls(r: &mut Reader) -> Result<Controls, SnapshotError> {
    let c = Controls {
        throttle: r.f64()?,
        brake: r.f64()?,
        steer: r.f64()?,
        handbrake: r.f64()?,
        reverse: r.bool()?,
    };
    match c.validated() {
        Ok(v) if v == c => Ok(c),
        Ok(_) => Err(invalid("a control is out of its range")),
        Err(e) => Err(invalid(e.to_string())),
    }
}

/// Writes every field of a state, in the order of [`VehicleState::hash_into`].
pub fn write_state(w: &mut Writer, s: &VehicleState) {
    w.vec3(s.position_w);
    w.quat(s.rotation_wb);
    w.vec3(s.velocity_w);
    w.vec3(s.angular_velocity_w);
    w.f64(s.time);
    w.f64(s.airborne_time);
    w.u32(s.chassis_contacts);
    for wh in &s.wheels {
        w.bool(wh.in_contact);
        w.f64(wh.compression);
        w.f64(wh.suspension_length);
        w.f64(wh.load);
        w.vec3(wh.contact_point_w);
        w.vec3(wh.contact_normal_w);
        w.f64(wh.surface_friction);
        w.vec3(wh.tyre_force_w);
        w.f64(wh.friction_used);
        w.f64(wh.slip_angle);
        w.f64(wh.steer_angle);
        w.f64(wh.spin_angle);
        w.f64(wh.spin_rate);
    }
}

/// Reads a state written by [`write_state`]; a non-finite pose or velocity is refused.
pub fn read_state(r: &mut Reader) -> Result<VehicleState, SnapshotError> {
    let mut s = VehicleState {
        position_w: r.vec3()?,
        rotation_wb: r.quat()?,
        velocity_w: r.vec3()?,
        angular_velocity_w: r.vec3()?,
        time: r.f64()?,
        airborne_time: r.f64()?,
        chassis_contacts: r.u32()?,
        wheels: [WheelState::default(); WHEEL_COUNT],
    };
    for wh in &mut s.wheels {
        *wh = WheelState {
            in_contact: r.bool()?,
            compression: r.f64()?,
            suspension_length: r.f64()?,
            load: r.f64()?,
            contact_point_w: r.vec3()?,
            contact_normal_w: r.vec3()?,
            surface_friction: r.f64()?,
            tyre_force_w: r.vec3()?,
            friction_used: r.f64()?,
            slip_angle: r.f64()?,
            steer_angle: r.f64()?,
            spin_angle: r.f64()?,
            spin_rate: r.f64()?,
        };
    }
    if !s.is_finite() {
        return Err(invalid("a vehicle state is not finite"));
    }
    if !s.speeds_within_bounds() {
        return Err(invalid(
            "a vehicle state moves faster than MAX_LINEAR_SPEED or MAX_ANGULAR_SPEED",
        ));
    }
    Ok(s)
}

// ---------------------------------------------------------------------------------
// Terrain.

fn write_surface(w: &mut Writer, s: &Surface) {
    w.str(s.name);
    w.f64(s.friction);
}

/// A surface's name must be `'static`: standard names map back to themselves, any
/// other to `"custom"` (names do not enter the physics; the friction is kept exactly).
fn read_surface(r: &mut Reader) -> Result<Surface, SnapshotError> {
    let name = r.str()?;
    let friction = r.f64()?;
    let name = Surface::STANDARD
        .iter()
        .find(|s| s.name == name)
        .map_or("custom", |s| s.name);
    Ok(Surface { name, friction })
}

/// Writes a terrain: the base ground, the friction map, then the primitives.
pub fn write_terrain(w: &mut Writer, t: &Terrain) {
    match t.ground() {
        Ground::None => w.u8(0),
        Ground::Plane(p) => {
            w.u8(1);
            w.vec3(p.normal);
            w.f64(p.offset);
        }
        Ground::Heightfield(h) => {
            w.u8(2);
            w.len(h.nx());
            w.len(h.ny());
            w.f64(h.cell_size());
            w.f64(h.origin()[0]);
            w.f64(h.origin()[1]);
            for &z in h.heights() {
                w.f64(z);
            }
        }
        Ground::Mesh(m) => {
            w.u8(3);
            w.f64(m.thickness());
            w.len(m.vertices().len());
            for &v in m.vertices() {
                w.vec3(v);
            }
            w.len(m.triangles().len());
            for t in m.triangles() {
                for &i in t {
                    w.u32(i);
                }
            }
            match m.surfaces() {
                None => w.u8(0),
                Some((palette, of)) => {
                    w.u8(1);
                    w.len(palette.len());
                    for s in palette {
                        write_surface(w, s);
                    }
                    w.bytes(of);
                }
            }
        }
    }
    let m = t.friction_map();
    w.f64(m.origin[0]);
    w.f64(m.origin[1]);
    w.f64(m.cell_size);
    w.len(m.nx);
    w.len(m.ny);
    w.bytes(&m.cells);
    w.len(m.palette.len());
    for s in &m.palette {
        write_surface(w, s);
    }
    w.u8(m.outside);
    w.len(t.primitives().len());
    for p in t.primitives() {
        match p.shape() {
            Shape::Box {
                center,
                half_extents,
                rotation,
            } => {
                w.u8(0);
                w.vec3(center);
                w.vec3(half_extents);
                w.quat(rotation);
            }
            Shape::Ramp {
                start,
                heading,
                length,
                width,
                height,
            } => {
                w.u8(1);
                w.vec3(start);
                w.f64(heading);
                w.f64(length);
                w.f64(width);
                w.f64(height);
            }
        }
        write_surface(w, &p.surface());
    }
}

/// Reads a terrain written by [`write_terrain`], validating it as its constructors do.
pub fn read_terrain(r: &mut Reader) -> Result<Terrain, SnapshotError> {
    let ground = match r.u8()? {
        0 => Ground::None,
        1 => Ground::Plane(Plane {
            normal: r.vec3()?,
            offset: r.f64()?,
        }),
        2 => {
            let nx = r.u64()?;
            let ny = r.u64()?;
            let cell = r.f64()?;
            let origin = [r.f64()?, r.f64()?];
            let n = nx
                .checked_mul(ny)
                .and_then(|n| usize::try_from(n).ok())
                .filter(|&n| n.saturating_mul(8) <= r.remaining())
                .ok_or(SnapshotError::Truncated { at: usize::MAX })?;
            let mut heights = Vec::with_capacity(n);
            for _ in 0..n {
                heights.push(r.f64()?);
            }
            let hf = Heightfield::new(nx as usize, ny as usize, cell, origin, heights)
                .map_err(|e| invalid(format!("heightfield: {e}")))?;
            Ground::Heightfield(hf)
        }
        3 => {
            // The hierarchy is not stored: it is rebuilt, and the build is deterministic.
            let thickness = r.f64()?;
            let nv = r.count(24)?;
            let mut vertices = Vec::with_capacity(nv);
            for _ in 0..nv {
                vertices.push(r.vec3()?);
            }
            let nt = r.count(12)?;
            let mut triangles = Vec::with_capacity(nt);
            for _ in 0..nt {
                triangles.push([r.u32()?, r.u32()?, r.u32()?]);
            }
            let mut mesh = TriangleMesh::with_thickness(vertices, triangles, thickness)
                .map_err(|e| invalid(format!("{e}")))?;
            if r.bool()? {
                let n = r.count(9)?;
                let mut palette = Vec::with_capacity(n);
                for _ in 0..n {
                    palette.push(read_surface(r)?);
                }
                let of = r.bytes()?.to_vec();
                mesh = mesh
                    .with_surfaces(palette, of)
                    .map_err(|e| invalid(format!("{e}")))?;
            }
            Ground::Mesh(mesh)
        }
        v => return Err(invalid(format!("ground kind {v} is not 0, 1, 2 or 3"))),
    };
    let origin = [r.f64()?, r.f64()?];
    let cell_size = r.f64()?;
    let nx = r.u64()? as usize;
    let ny = r.u64()? as usize;
    let cells = r.bytes()?.to_vec();
    let palette_len = r.count(9)?;
    let mut palette = Vec::with_capacity(palette_len);
    for _ in 0..palette_len {
        palette.push(read_surface(r)?);
    }
    let map = FrictionMap {
        origin,
        cell_size,
        nx,
        ny,
        cells,
        palette,
        outside: r.u8()?,
    };
    let mut t = Terrain::new(ground)
        .map_err(|e| invalid(format!("ground: {e}")))?
        .with_friction_map(map)
        .map_err(|e| invalid(format!("friction map: {e}")))?;
    let n = r.count(1)?;
    for k in 0..n {
        let shape = match r.u8()? {
            0 => Shape::Box {
                center: r.vec3()?,
                half_extents: r.vec3()?,
                rotation: r.quat()?,
            },
            1 => Shape::Ramp {
                start: r.vec3()?,
                heading: r.f64()?,
                length: r.f64()?,
                width: r.f64()?,
                height: r.f64()?,
            },
            v => return Err(invalid(format!("primitive {k}: kind {v} is not 0 or 1"))),
        };
        let surface = read_surface(r)?;
        let p =
            Primitive::new(shape, surface).map_err(|e| invalid(format!("primitive {k}: {e}")))?;
        t.add_primitive(p);
    }
    Ok(t)
}

/// The terrain's encoding as bytes ([`write_terrain`]).
pub fn terrain_bytes(t: &Terrain) -> Vec<u8> {
    let mut w = Writer::new();
    write_terrain(&mut w, t);
    w.into_bytes()
}

/// Magic of [`terrain_to_bytes`]: "RCTERRN" and a NUL.
pub const TERRAIN_MAGIC: [u8; 8] = *b"RCTERRN\0";
/// Version of the framed terrain format; bumped on any layout change.
pub const TERRAIN_VERSION: u32 = 1;
const TERRAIN_NAME: &str = "rollcage terrain";

/// A terrain as a file of its own: [`terrain_bytes`] in a [`frame`] (magic `RCTERRN\0`,
/// version, length, checksum), for hosts that save a terrain beside a vehicle snapshot
/// (the Python binding pickles terrains this way).
pub fn terrain_to_bytes(t: &Terrain) -> Vec<u8> {
    frame(&TERRAIN_MAGIC, TERRAIN_VERSION, &terrain_bytes(t))
}

/// Reads [`terrain_to_bytes`]: the frame is checked as [`unframe`] does, the terrain as
/// its constructors check it. Never panics.
pub fn terrain_from_bytes(bytes: &[u8]) -> Result<Terrain, SnapshotError> {
    let body = unframe(bytes, &TERRAIN_MAGIC, TERRAIN_VERSION, TERRAIN_NAME)?;
    let mut r = Reader::new(body);
    let t = read_terrain(&mut r)?;
    r.finish()?;
    Ok(t)
}

/// FNV-1a of [`terrain_bytes`]: equal fingerprints mean the same ground, surfaces and
/// primitives, bit for bit (barring collisions).
pub fn terrain_fingerprint(t: &Terrain) -> u64 {
    fnv1a(&terrain_bytes(t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scene_survives_a_round_trip_through_bytes() {
        for name in crate::scenes::NAMES {
            let t = crate::scenes::by_name(name).unwrap();
            let bytes = terrain_bytes(&t);
            let mut r = Reader::new(&bytes);
            let back = read_terrain(&mut r).unwrap();
            r.finish().unwrap();
            assert_eq!(back, t, "{name}");
            assert_eq!(terrain_fingerprint(&back), terrain_fingerprint(&t));
        }
    }

    #[test]
    fn a_mesh_terrain_comes_back_equal_with_the_same_casts() {
        let Ground::Heightfield(hf) = crate::scenes::hills(9, 16.0, 1.0).ground().clone() else {
            unreachable!("hills is a heightfield")
        };
        let m = TriangleMesh::from_heightfield(&hf).unwrap();
        // Every third triangle gravel, the rest snow: the surfaces travel too.
        let of = (0..m.triangles().len())
            .map(|k| u8::from(k % 3 == 0))
            .collect();
        let mesh = TriangleMesh::with_thickness(m.vertices().to_vec(), m.triangles().to_vec(), 0.4)
            .unwrap()
            .with_surfaces(vec![Surface::SNOW, Surface::GRAVEL], of)
            .unwrap();
        let t = Terrain::mesh(mesh);
        let bytes = terrain_to_bytes(&t);
        let back = terrain_from_bytes(&bytes).unwrap();
        assert_eq!(back, t);
        // The hierarchy is rebuilt, not stored: the same casts, bit for bit.
        let o = Vec3::new(1.3, -2.7, 3.0);
        assert_eq!(back.raycast(o, -Vec3::Z, 9.0), t.raycast(o, -Vec3::Z, 9.0));
        assert!(t.raycast(o, -Vec3::Z, 9.0).is_some());
        for n in (0..bytes.len()).step_by(131) {
            assert!(terrain_from_bytes(&bytes[..n]).is_err(), "cut {n}");
        }
    }

    #[test]
    fn a_framed_terrain_comes_back_equal_and_refuses_cuts_and_other_kinds() {
        let t = crate::scenes::by_name("demo").unwrap();
        let bytes = terrain_to_bytes(&t);
        assert_eq!(terrain_from_bytes(&bytes).unwrap(), t);
        for n in (0..bytes.len()).step_by(97) {
            assert!(terrain_from_bytes(&bytes[..n]).is_err(), "cut {n}");
        }
        let mut bad = bytes.clone();
        bad[bytes.len() / 2] ^= 1;
        assert!(terrain_from_bytes(&bad).is_err());
        let err = unframe(&bytes, &crate::batch::BATCH_SNAPSHOT_MAGIC, 1, "batch").unwrap_err();
        assert_eq!(
            err,
            SnapshotError::WrongKind {
                expected: "batch",
                found: "rollcage terrain"
            }
        );
    }

    #[test]
    fn every_preset_survives_a_round_trip_through_bytes() {
        for name in VehicleParams::PRESETS {
            let mut p = VehicleParams::preset(name).unwrap();
            p.readings = ModelReadings::paper();
            let mut w = Writer::new();
            write_params(&mut w, &p);
            let bytes = w.into_bytes();
            let mut r = Reader::new(&bytes);
            assert_eq!(read_params(&mut r).unwrap(), p, "{name}");
            r.finish().unwrap();
        }
    }

    #[test]
    fn a_frame_refuses_every_one_byte_change_and_every_cut() {
        let framed = frame(b"RCTEST\0\x01", 3, b"some body bytes");
        assert_eq!(
            unframe(&framed, b"RCTEST\0\x01", 3, "test").unwrap(),
            b"some body bytes"
        );
        for i in 0..framed.len() {
            let mut bad = framed.clone();
            bad[i] ^= 0x10;
            assert!(
                unframe(&bad, b"RCTEST\0\x01", 3, "test").is_err(),
                "byte {i}"
            );
            assert!(
                unframe(&framed[..i], b"RCTEST\0\x01", 3, "test").is_err(),
                "cut {i}"
            );
        }
        assert_eq!(
            unframe(&framed, b"RCTEST\0\x01", 4, "test"),
            Err(SnapshotError::UnsupportedVersion {
                found: 3,
                supported: 4
            })
        );
    }
}
