//! Vehicle parameters: plain data with every default in one place, a `validate()` that
//! names the bad field, and presets with their sources.
//!
//! Frames: "body" is ISO 8855 (x forward, y left, z up) with its origin at the centre of
//! mass; "world" is Z-up. Wheels are indexed `0 = front left, 1 = front right,
//! 2 = rear left, 3 = rear right` everywhere ([`WHEEL_NAMES`]).

use crate::math::{Mat3, Vec3};

/// Number of wheels of every vehicle.
pub const WHEEL_COUNT: usize = 4;

/// Names of the wheels by index.
pub const WHEEL_NAMES: [&str; WHEEL_COUNT] =
    ["front_left", "front_right", "rear_left", "rear_right"];

/// Standard gravity (m/s^2), the default magnitude of `VehicleParams::gravity`.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Which wheels the propulsion force (eq. (7)) acts on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DriveLayout {
    /// Front-wheel drive.
    Front,
    /// Rear-wheel drive.
    Rear,
    /// All-wheel drive, force split evenly over the four wheels.
    All,
}

impl DriveLayout {
    /// Whether wheel `i` is driven.
    #[inline]
    pub fn drives(self, i: usize) -> bool {
        match self {
            DriveLayout::Front => i < 2,
            DriveLayout::Rear => i >= 2,
            DriveLayout::All => true,
        }
    }
    /// Number of driven wheels.
    pub fn driven_count(self) -> usize {
        match self {
            DriveLayout::All => 4,
            _ => 2,
        }
    }
}

/// How the suspension spring and damper constants are given.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SpringMode {
    /// From `suspension_frequency_hz` and `suspension_damping_ratio`; each wheel's Ks
    /// and Kd follow from the mass it carries at rest (the default, and the way to keep
    /// the ride the same when mass changes).
    FrequencyAndDamping,
    /// From `suspension_stiffness` and `suspension_damping` directly, the same at every
    /// wheel (the paper's Ks and Kd).
    StiffnessAndDamping,
}

/// Where the suspension contact force's ground plane comes from (reading R1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GroundPlaneReading {
    /// Each wheel casts along its suspension axis and uses the exact surface it meets
    /// (project default).
    PerWheel,
    /// The paper: one plane through the ground points under three wheels (front left,
    /// rear left, rear right, counter-clockwise seen from above) serves all four.
    ThreeContactPlane,
    /// Each wheel is a disc of `wheel_radius` in its own plane (its rolling direction
    /// and the suspension axis), moved down the axis until its rim meets the ground
    /// ([`crate::Terrain::disc_cast`]): the contact point and normal are where the rim
    /// touches, taken within 60 degrees of the axis and carrying its load in full from
    /// 46 degrees ([`crate::wheel_disc_load_share`]; steeper ground, a wall beside a
    /// tilted wheel, is the chassis box's). On level ground it is `PerWheel`; at an
    /// edge (a kerb, a ramp's end, a step) the rim meets it first and rolls over it,
    /// where a cast along the axis jumps from one side's ground to the other's in one
    /// step; on a slope the disc rests on it, `r (1 / cos(slope) - 1)` higher than a
    /// cast's wheel (which sinks into it). Costs more than a cast: every triangle and primitive near the wheel
    /// is cut by its plane (one sedan on the demo scene: 2.7 against 1.4 us a step).
    /// The disc has no width: where its plane crosses a primitive's side face (a wheel
    /// running beside a ramp), the ramp's cut appears inside the disc in one step
    /// (docs/reliability.md, "Passivity").
    WheelDisc,
}

/// Which velocity the suspension damper sees (reading R2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DampingVelocityReading {
    /// The contact point's velocity `v + omega x a`, which damps roll and pitch too
    /// (project default).
    ContactPoint,
    /// The paper, literally: the body's linear velocity `v` (roll and pitch undamped).
    BodyLinear,
}

/// The readings of MODEL.md's ambiguous points, selectable so the paper-literal model can
/// be run beside the project's. `ModelReadings::default()` is the project's reading;
/// [`ModelReadings::paper`] is the literal one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelReadings {
    /// R1.
    pub ground_plane: GroundPlaneReading,
    /// R2.
    pub damping_velocity: DampingVelocityReading,
    /// R5, the physical half: when true (default), no tyre force exceeds `mu * load`,
    /// braking holds the car (it supplies up to its capacity the force that stops the
    /// rolling within the step) and a handbraked wheel can lock. When false (the paper),
    /// tyre forces are the closed forms of eq. (5), (7), (9) and a brake force of `mu`
    /// times the brake's capacity against the travel, not capped by grip. R5's numerical
    /// half, that friction never reverses the slip it opposes within one step, applies
    /// either way (to the brake too): without it the explicit v^2 law of eq. (5)
    /// diverges.
    pub friction_limit: bool,
    /// Low-speed floor of the speed in eq. (5) (m/s, >= 0). The paper's `v^2` vanishes
    /// at rest, which would leave a stopped car free to slide sideways (after a landing,
    /// on a slope); below this speed the tyre keeps the cornering stiffness it has at
    /// this speed, so sideways slip at a standstill meets full friction (R5 still bounds
    /// it). Default 5 m/s; the paper: 0.
    pub cornering_speed_floor: f64,
}

impl Default for ModelReadings {
    fn default() -> Self {
        ModelReadings {
            ground_plane: GroundPlaneReading::PerWheel,
            damping_velocity: DampingVelocityReading::ContactPoint,
            friction_limit: true,
            cornering_speed_floor: 5.0,
        }
    }
}

impl ModelReadings {
    /// The paper read literally: three-contact plane, linear damping velocity, no
    /// friction cap, and no low-speed cornering floor (the bare `v^2` of eq. (5)).
    pub fn paper() -> ModelReadings {
        ModelReadings {
            ground_plane: GroundPlaneReading::ThreeContactPlane,
            damping_velocity: DampingVelocityReading::BodyLinear,
            friction_limit: false,
            cornering_speed_floor: 0.0,
        }
    }
}

/// The body box used for chassis-terrain contact (reading R8): its 8 corners and 12
/// edge midpoints get a damped-spring contact with friction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChassisBox {
    /// Centre of the box (m, body frame, relative to the centre of mass).
    pub center_b: Vec3,
    /// Half of length (x), width (y) and height (z) (m, body frame), each > 0.
    pub half_extents: Vec3,
}

/// Everything that defines a vehicle and does not change while it drives.
///
/// Build one with a preset ([`VehicleParams::sedan`], [`VehicleParams::suv`],
/// [`VehicleParams::buggy`]) or from a spec sheet ([`VehicleParams::from_spec`]), change
/// fields freely, then call [`VehicleParams::validate`] (the simulation does it for you
/// when you build a [`crate::VehicleModel`]).
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleParams {
    /// m: total mass (kg). Valid: [1, 1e5].
    /// Sedan default: 1500 kg.
    pub mass: f64,
    /// Inertia tensor about the centre of mass (kg m^2, body frame). Valid: finite,
    /// symmetric, positive definite, and each axis's radius of gyration
    /// `sqrt(I_kk / mass)` in [0.01, 20] m. Default: a solid box of the chassis' size,
    /// scaled (see presets).
    /// Sedan default: diag(547, 2595, 2725) kg m^2 (0.8 x a 4.885 x 1.84 x 1.445 m box).
    pub inertia_b: Mat3,
    /// Suspension mount points: where each strut meets the body (m, body frame, relative
    /// to the centre of mass), in wheel order FL, FR, RL, RR. The wheel hangs below its
    /// mount along body -z. Valid: front wheels ahead of rear ones, left wheels at y > 0,
    /// and every mount inside the chassis box's footprint grown by one wheel radius.
    /// Sedan default: x +1.13 / -1.695 m, y +-0.79 m, z +0.003 m.
    pub wheel_mounts_b: [Vec3; WHEEL_COUNT],
    /// Wheel radius (m). Valid: (0, 2].
    /// Sedan default: 0.33 m.
    pub wheel_radius: f64,
    /// Suspension length at full droop: mount to wheel centre with the spring unloaded
    /// (m). Valid: (0, 2].
    /// Sedan default: 0.35 m.
    pub suspension_rest_length: f64,
    /// Compression the suspension allows before the bump stop (m). Beyond it, a spring
    /// `BUMP_STOP_STIFFNESS_RATIO` times stiffer acts. Valid: (0, rest length].
    /// Sedan default: 0.2 m.
    pub suspension_travel: f64,
    /// Which pair of suspension constants applies.
    /// Sedan default: `FrequencyAndDamping`.
    pub spring_mode: SpringMode,
    /// Natural frequency of each corner's sprung mass on its spring (Hz), used when
    /// `spring_mode = FrequencyAndDamping`. Ks = m_corner (2 pi f)^2. Valid: (0, 10];
    /// stable when `2 pi f dt < 0.5` (see docs/tuning.md).
    /// Sedan default: 1.4 Hz.
    pub suspension_frequency_hz: f64,
    /// Damping ratio zeta of each corner (1 = critical), used when
    /// `spring_mode = FrequencyAndDamping`. Kd = 2 zeta m_corner (2 pi f). Valid: [0, 2].
    /// Sedan default: 0.35.
    pub suspension_damping_ratio: f64,
    /// Ks: spring constant per wheel (N/m), used when `spring_mode = StiffnessAndDamping`.
    /// Valid (checked in that mode): (0, 1e8] N/m, and stiff enough that each corner's
    /// static sag fits in `suspension_rest_length`.
    /// Sedan default: 29 020 N/m (the quarter-car value of the frequency mode).
    pub suspension_stiffness: f64,
    /// Kd: damper constant per wheel (N s/m), used when
    /// `spring_mode = StiffnessAndDamping`. Valid (checked in that mode): [0, 1e7] N s/m.
    /// Sedan default: 2 310 N s/m.
    pub suspension_damping: f64,
    /// Anti-roll bar of the front axle (beyond the paper): the force (N) it adds to the
    /// more compressed front wheel's load, and takes from the other's, per metre that
    /// their suspension compressions differ (N/m). Its roll stiffness is this times the
    /// track squared (N m/rad). A wheel the bar lifts off the ground, or one in the air,
    /// holds the bar on its spring alone, so the other wheel then gets
    /// `k_bar Ks / (k_bar + Ks)` per metre of its own compression (`crate::anti_roll`).
    /// Valid: [0, 1e8] N/m.
    /// Sedan default: 0 N/m (none, as in the paper).
    pub anti_roll_stiffness_front: f64,
    /// Anti-roll bar of the rear axle (N/m), as `anti_roll_stiffness_front`.
    /// Valid: [0, 1e8] N/m.
    /// Sedan default: 0 N/m.
    pub anti_roll_stiffness_rear: f64,
    /// Road-wheel angle of the front wheels at full steer (rad). Positive steer input
    /// turns left. Valid: [0, 1.2].
    /// Sedan default: 0.6 rad (34 deg).
    pub max_steer_angle: f64,
    /// Share of Ackermann geometry in the steering, in [0, 1]. `max_steer_angle` is the
    /// angle of a virtual wheel midway between the front wheels; with 1 (default) each
    /// front wheel turns to the angle that points it at the same turn centre (the inner
    /// wheel more), with 0 both turn by the same angle (parallel steer, whose front
    /// tyres fight each other and widen the turn).
    /// Sedan default: 1.
    pub ackermann: f64,
    /// Ka: cornering-force constant of eq. (5) (1/m). The lateral force of a tyre is
    /// `Ka * mu * m_wheel * v^2 * slip_angle`; in a steady turn every tyre runs at a slip
    /// angle `1 / (Ka mu R)` for a turn of radius R. Valid: (0, 10].
    /// Sedan default: 0.4 1/m.
    pub cornering_constant: f64,
    /// Grip of the tyres as a multiplier on the surface's Kf: the friction coefficient
    /// used is `mu = tyre_grip * Kf` (dimensionless). Valid: (0, 3].
    /// Sedan default: 1.
    pub tyre_grip: f64,
    /// E: engine propulsion force at full throttle on a surface with `mu = 1` (N); the
    /// force is `throttle * mu * E` along the driven wheels' rolling direction, eq. (7).
    /// Valid: [0, 5 m g].
    /// Sedan default: 6 620 N (0.45 m g).
    pub drive_force: f64,
    /// Which wheels are driven.
    /// Sedan default: `Front`.
    pub drive: DriveLayout,
    /// Total brake force at full brake, before the friction limit (N), summed over the
    /// four wheels. Valid: [0, 20 m g].
    /// Sedan default: 22 065 N (1.5 m g: more than the tyres can pass, so full brake is friction-limited).
    pub brake_force: f64,
    /// Fraction of `brake_force` on the front axle. Valid: [0, 1].
    /// Sedan default: 0.65.
    pub brake_front_share: f64,
    /// Handbrake force on the rear axle at full handbrake (N), before the friction
    /// limit; a rear wheel whose handbrake holds more than its grip locks and slides.
    /// Valid: [0, 20 m g].
    /// Sedan default: 11 768 N (0.8 m g).
    pub handbrake_force: f64,
    /// Kr: air-resistance constant (kg/m): drag `F = -Kr |v| v`, eq. (12) with R7. For a
    /// real car `Kr = 0.5 rho Cd A`. Valid: [0, 100].
    /// Sedan default: 0.377 kg/m (Cd 0.28, A 2.2 m^2, rho 1.225 kg/m^3).
    pub drag_constant: f64,
    /// Rolling-resistance coefficient: force `c_rr * load` against the rolling direction
    /// at each tyre in contact (dimensionless). Valid: [0, 0.5].
    /// Sedan default: 0.012.
    pub rolling_resistance: f64,
    /// The body box for chassis-terrain contact.
    /// Sedan default: the 4.885 x 1.84 x 1.295 m box from 0.15 m above the ground.
    pub chassis: ChassisBox,
    /// Natural frequency of the whole car bouncing on four chassis contact points (Hz).
    /// Valid: (0, 20].
    /// Sedan default: 5 Hz.
    pub chassis_contact_frequency_hz: f64,
    /// Damping ratio of the chassis contact. Valid: [0, 2].
    /// Sedan default: 0.7.
    pub chassis_contact_damping_ratio: f64,
    /// Friction coefficient between the body and the ground, as a multiplier on Kf.
    /// Valid: [0, 3].
    /// Sedan default: 0.6.
    pub chassis_friction: f64,
    /// Gravity acceleration (m/s^2, world frame, Z up). Valid: finite, magnitude in
    /// [0.1, 100] m/s^2, pointing down (z < 0; a tilt is allowed). Default (0, 0, -9.80665).
    /// Sedan default: (0, 0, -9.80665) m/s^2.
    pub gravity_w: Vec3,
    /// Readings R1, R2, R5 (paper-literal or project).
    /// Sedan default: `ModelReadings::default()` (project readings).
    pub readings: ModelReadings,
}

/// How much stiffer the bump stop is than the suspension spring.
pub const BUMP_STOP_STIFFNESS_RATIO: f64 = 10.0;

/// How far the bump stop itself compresses (m): the suspension's compression never
/// exceeds `suspension_travel + BUMP_STOP_DEPTH`, so its force is bounded; ground even
/// closer to the body meets the chassis contact instead.
pub const BUMP_STOP_DEPTH: f64 = 0.05;

/// Deepest penetration the chassis contact spring responds to (m). Deeper points (a
/// body pushed into a wall between two steps, solids that overlap) get this spring force
/// plus the inelastic stop of their approach, never a force that grows with a sudden
/// depth and launches the car.
pub const CHASSIS_SPRING_DEPTH: f64 = 0.1;

/// A field that failed validation, with why.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The field's name as written in [`VehicleParams`] (e.g. `"mass"`,
    /// `"wheel_mounts_b[2]"`).
    pub field: String,
    /// What is wrong and what is expected.
    pub reason: String,
}

impl core::fmt::Display for ParamError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "invalid vehicle parameter `{}`: {}",
            self.field, self.reason
        )
    }
}

impl std::error::Error for ParamError {}

fn err(field: impl Into<String>, reason: impl Into<String>) -> ParamError {
    ParamError {
        field: field.into(),
        reason: reason.into(),
    }
}

fn check_range(field: &str, v: f64, lo: f64, hi: f64, lo_open: bool) -> Result<(), ParamError> {
    let lo_ok = if lo_open { v > lo } else { v >= lo };
    if !v.is_finite() || !lo_ok || v > hi {
        let open = if lo_open { "(" } else { "[" };
        return Err(err(field, format!("{v} is outside {open}{lo}, {hi}]")));
    }
    Ok(())
}

/// Body dimensions from which a preset's wheel mounts, chassis box and inertia follow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Distance between front and rear axles (m).
    pub wheelbase: f64,
    /// Distance between the left and right wheel centres (m).
    pub track: f64,
    /// Horizontal distance from the front axle back to the centre of mass (m).
    pub com_behind_front_axle: f64,
    /// Height of the centre of mass above the ground at static ride height (m).
    pub com_height: f64,
    /// Overall body length, width and height (m).
    pub body_size: Vec3,
    /// Height of the body's underside above the ground at static ride height (m).
    pub ground_clearance: f64,
}

impl Layout {
    /// Wheel mount points (body frame) for a suspension whose wheel centre sits
    /// `static_length` below the mount at static ride height.
    pub fn wheel_mounts_b(&self, wheel_radius: f64, static_length: f64) -> [Vec3; WHEEL_COUNT] {
        let xf = self.com_behind_front_axle;
        let xr = xf - self.wheelbase;
        let y = 0.5 * self.track;
        // Mount height relative to the CoM: wheel centre at `wheel_radius` above ground.
        let z = wheel_radius + static_length - self.com_height;
        [
            Vec3::new(xf, y, z),
            Vec3::new(xf, -y, z),
            Vec3::new(xr, y, z),
            Vec3::new(xr, -y, z),
        ]
    }

    /// The chassis box (body frame): centred between the axles, from the ground
    /// clearance up to the body height.
    pub fn chassis(&self) -> ChassisBox {
        let mid_x = self.com_behind_front_axle - 0.5 * self.wheelbase;
        let bottom = self.ground_clearance - self.com_height;
        let top = self.body_size.z - self.com_height;
        ChassisBox {
            center_b: Vec3::new(mid_x, 0.0, 0.5 * (bottom + top)),
            half_extents: Vec3::new(
                0.5 * self.body_size.x,
                0.5 * self.body_size.y,
                0.5 * (top - bottom),
            ),
        }
    }

    /// Inertia of a uniform box of the body's size and `mass`, times `scale`
    /// (body frame, principal axes). Real cars concentrate mass low and central; a scale
    /// of about 0.8 matches published yaw inertias of sedans (docs/tuning.md).
    pub fn box_inertia(&self, mass: f64, scale: f64) -> Mat3 {
        let (l, w, h) = (self.body_size.x, self.body_size.y, self.body_size.z);
        let k = scale * mass / 12.0;
        Mat3::diagonal(Vec3::new(
            k * (w * w + h * h),
            k * (l * l + h * h),
            k * (l * l + w * w),
        ))
    }
}

impl Default for VehicleParams {
    /// The `sedan` preset.
    fn default() -> Self {
        VehicleParams::sedan()
    }
}

impl VehicleParams {
    /// Assembles parameters from a layout and the remaining constants, placing the
    /// mounts so the car rests at `layout.com_height` under `mass` with the given
    /// suspension frequency (the static sag `g / (2 pi f)^2` is taken into account).
    #[allow(clippy::too_many_arguments)]
    fn from_layout(
        layout: Layout,
        mass: f64,
        inertia_scale: f64,
        wheel_radius: f64,
        rest_length: f64,
        travel: f64,
        frequency_hz: f64,
        damping_ratio: f64,
    ) -> VehicleParams {
        let omega = 2.0 * core::f64::consts::PI * frequency_hz;
        let sag = STANDARD_GRAVITY / (omega * omega);
        let static_length = rest_length - sag;
        VehicleParams {
            mass,
            inertia_b: layout.box_inertia(mass, inertia_scale),
            wheel_mounts_b: layout.wheel_mounts_b(wheel_radius, static_length),
            wheel_radius,
            suspension_rest_length: rest_length,
            suspension_travel: travel,
            spring_mode: SpringMode::FrequencyAndDamping,
            suspension_frequency_hz: frequency_hz,
            suspension_damping_ratio: damping_ratio,
            suspension_stiffness: 0.25 * mass * omega * omega,
            suspension_damping: 2.0 * damping_ratio * 0.25 * mass * omega,
            anti_roll_stiffness_front: 0.0,
            anti_roll_stiffness_rear: 0.0,
            max_steer_angle: 0.6,
            ackermann: 1.0,
            cornering_constant: 0.4,
            tyre_grip: 1.0,
            drive_force: 0.45 * mass * STANDARD_GRAVITY,
            drive: DriveLayout::Front,
            brake_force: 1.5 * mass * STANDARD_GRAVITY,
            brake_front_share: 0.65,
            handbrake_force: 0.8 * mass * STANDARD_GRAVITY,
            drag_constant: 0.4,
            rolling_resistance: 0.012,
            chassis: layout.chassis(),
            chassis_contact_frequency_hz: 5.0,
            chassis_contact_damping_ratio: 0.7,
            chassis_friction: 0.6,
            gravity_w: Vec3::new(0.0, 0.0, -STANDARD_GRAVITY),
            readings: ModelReadings::default(),
        }
    }

    /// A mid-size front-wheel-drive sedan (the default vehicle).
    ///
    /// Source: Toyota Camry XV70 (2018) as published by the maker: wheelbase 2.825 m,
    /// front track 1.58 m, length 4.885 m, width 1.84 m, height 1.445 m, curb mass about
    /// 1500 kg, 0-100 km/h in about 8 s (2.5 L). The CoM height 0.55 m and 60/40 weight
    /// split are typical of front-engined sedans (static stability factor
    /// T / 2H = 1.44, inside the 1.3-1.5 band NHTSA reports for passenger cars).
    pub fn sedan() -> VehicleParams {
        let layout = Layout {
            wheelbase: 2.825,
            track: 1.58,
            com_behind_front_axle: 0.4 * 2.825,
            com_height: 0.55,
            body_size: Vec3::new(4.885, 1.84, 1.445),
            ground_clearance: 0.15,
        };
        let mut p = VehicleParams::from_layout(layout, 1500.0, 0.8, 0.33, 0.35, 0.2, 1.4, 0.35);
        p.drag_constant = 0.5 * 1.225 * 0.28 * 2.2; // Cd 0.28, frontal area 2.2 m^2
        p
    }

    /// A tall sport-utility vehicle with a high centre of mass, rear-biased all-wheel
    /// drive left as all-wheel drive.
    ///
    /// Source: dimensions of a mid-1990s mid-size SUV (Ford Explorer class: wheelbase
    /// 2.83 m, track 1.49 m, height 1.8 m, mass about 2000 kg). CoM height 0.74 m gives
    /// a static stability factor T / 2H = 1.0, at the low end of the 1.0-1.2 band NHTSA
    /// reported for SUVs of that era, so it can roll on high-friction ground.
    pub fn suv() -> VehicleParams {
        let layout = Layout {
            wheelbase: 2.83,
            track: 1.49,
            com_behind_front_axle: 0.47 * 2.83,
            com_height: 0.745,
            body_size: Vec3::new(4.8, 1.8, 1.8),
            ground_clearance: 0.22,
        };
        let mut p = VehicleParams::from_layout(layout, 2000.0, 0.8, 0.38, 0.42, 0.25, 1.2, 0.3);
        p.drive = DriveLayout::All;
        p.drag_constant = 0.5 * 1.225 * 0.42 * 2.8;
        p.drive_force = 0.4 * p.mass * STANDARD_GRAVITY;
        p
    }

    /// A light off-road buggy: soft, long-travel suspension made for jumps, rear drive.
    ///
    /// Source: a two-seat sand-rail class of buggy (about 650 kg with driver, wheelbase
    /// 2.5 m, track 1.6 m, 0.35 m of wheel travel as in long-travel off-road kits);
    /// low CoM (0.5 m) and wide track give a stability factor of 1.6.
    pub fn buggy() -> VehicleParams {
        let layout = Layout {
            wheelbase: 2.5,
            track: 1.6,
            com_behind_front_axle: 0.55 * 2.5,
            com_height: 0.5,
            body_size: Vec3::new(3.4, 1.6, 1.3),
            ground_clearance: 0.3,
        };
        let mut p = VehicleParams::from_layout(layout, 650.0, 0.7, 0.36, 0.55, 0.35, 1.1, 0.4);
        p.drive = DriveLayout::Rear;
        p.drag_constant = 0.5 * 1.225 * 0.6 * 1.6;
        p.drive_force = 0.6 * p.mass * STANDARD_GRAVITY;
        p.max_steer_angle = 0.55;
        p
    }

    /// A preset by name: `"sedan"`, `"suv"` or `"buggy"`.
    pub fn preset(name: &str) -> Option<VehicleParams> {
        match name {
            "sedan" => Some(VehicleParams::sedan()),
            "suv" => Some(VehicleParams::suv()),
            "buggy" => Some(VehicleParams::buggy()),
            _ => None,
        }
    }

    /// Names accepted by [`VehicleParams::preset`].
    pub const PRESETS: [&'static str; 3] = ["sedan", "suv", "buggy"];

    /// Mass each wheel carries at rest on level ground (kg), from the mount positions
    /// relative to the centre of mass (lever rule front/rear, then left/right).
    pub fn corner_masses(&self) -> [f64; WHEEL_COUNT] {
        let m = &self.wheel_mounts_b;
        let xf = 0.5 * (m[0].x + m[1].x);
        let xr = 0.5 * (m[2].x + m[3].x);
        let front = self.mass * (-xr) / (xf - xr);
        let rear = self.mass - front;
        let split = |axle: f64, yl: f64, yr: f64| {
            let left = axle * (-yr) / (yl - yr);
            (left, axle - left)
        };
        let (fl, fr) = split(front, m[0].y, m[1].y);
        let (rl, rr) = split(rear, m[2].y, m[3].y);
        [fl, fr, rl, rr]
    }

    /// The spring constant Ks (N/m) and damper constant Kd (N s/m) of each wheel, as the
    /// simulation uses them.
    pub fn suspension_constants(&self) -> [(f64, f64); WHEEL_COUNT] {
        match self.spring_mode {
            SpringMode::StiffnessAndDamping => {
                [(self.suspension_stiffness, self.suspension_damping); WHEEL_COUNT]
            }
            SpringMode::FrequencyAndDamping => {
                let omega = 2.0 * core::f64::consts::PI * self.suspension_frequency_hz;
                self.corner_masses().map(|mc| {
                    (
                        mc * omega * omega,
                        2.0 * self.suspension_damping_ratio * mc * omega,
                    )
                })
            }
        }
    }

    /// Switches to raw constants: every wheel gets spring `ks` (N/m) and damper `kd`
    /// (N s/m).
    pub fn set_suspension_constants(&mut self, ks: f64, kd: f64) {
        self.spring_mode = SpringMode::StiffnessAndDamping;
        self.suspension_stiffness = ks;
        self.suspension_damping = kd;
    }

    /// Wheelbase (m): mean front mount x minus mean rear mount x.
    pub fn wheelbase(&self) -> f64 {
        let m = &self.wheel_mounts_b;
        0.5 * (m[0].x + m[1].x) - 0.5 * (m[2].x + m[3].x)
    }

    /// Front track (m).
    pub fn track(&self) -> f64 {
        self.wheel_mounts_b[0].y - self.wheel_mounts_b[1].y
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("mass", self.mass, 1.0, 1e5, false)?;
        for r in 0..3 {
            for c in 0..3 {
                let v = self.inertia_b.rows[r][c];
                if !v.is_finite() {
                    return Err(err(format!("inertia_b[{r}][{c}]"), "not a finite number"));
                }
                if (v - self.inertia_b.rows[c][r]).abs() > 1e-9 * (1.0 + v.abs()) {
                    return Err(err("inertia_b", "must be symmetric"));
                }
            }
        }
        // Positive definite: leading principal minors > 0 (Sylvester's criterion).
        let i = &self.inertia_b.rows;
        let m1 = i[0][0];
        let m2 = i[0][0] * i[1][1] - i[0][1] * i[1][0];
        let m3 = self.inertia_b.determinant();
        if !(m1 > 0.0 && m2 > 0.0 && m3 > 0.0) {
            return Err(err("inertia_b", "must be positive definite"));
        }
        // Radii of gyration sqrt(I / m) between 1 cm and 20 m: a car, not a needle or a
        // planet.
        for (k, row) in i.iter().enumerate() {
            let r2 = row[k] / self.mass;
            if !(1e-4..=400.0).contains(&r2) {
                return Err(err(
                    "inertia_b",
                    format!("radius of gyration {:.3} m about axis {k} is outside [0.01, 20] m for this mass", r2.sqrt()),
                ));
            }
        }
        check_range("wheel_radius", self.wheel_radius, 0.0, 2.0, true)?;
        check_range(
            "suspension_rest_length",
            self.suspension_rest_length,
            0.0,
            2.0,
            true,
        )?;
        check_range(
            "suspension_travel",
            self.suspension_travel,
            0.0,
            self.suspension_rest_length,
            true,
        )?;
        match self.spring_mode {
            SpringMode::FrequencyAndDamping => {
                check_range(
                    "suspension_frequency_hz",
                    self.suspension_frequency_hz,
                    0.0,
                    10.0,
                    true,
                )?;
                check_range(
                    "suspension_damping_ratio",
                    self.suspension_damping_ratio,
                    0.0,
                    2.0,
                    false,
                )?;
            }
            SpringMode::StiffnessAndDamping => {
                check_range(
                    "suspension_stiffness",
                    self.suspension_stiffness,
                    0.0,
                    1e8,
                    true,
                )?;
                check_range(
                    "suspension_damping",
                    self.suspension_damping,
                    0.0,
                    1e7,
                    false,
                )?;
            }
        }
        check_range(
            "anti_roll_stiffness_front",
            self.anti_roll_stiffness_front,
            0.0,
            1e8,
            false,
        )?;
        check_range(
            "anti_roll_stiffness_rear",
            self.anti_roll_stiffness_rear,
            0.0,
            1e8,
            false,
        )?;
        check_range("max_steer_angle", self.max_steer_angle, 0.0, 1.2, false)?;
        // Documented as [0, 1] but was never checked: NaN steered every front wheel NaN.
        check_range("ackermann", self.ackermann, 0.0, 1.0, false)?;
        check_range(
            "cornering_constant",
            self.cornering_constant,
            0.0,
            10.0,
            true,
        )?;
        check_range("tyre_grip", self.tyre_grip, 0.0, 3.0, true)?;
        let weight = self.mass * self.gravity_w.length().max(STANDARD_GRAVITY);
        check_range("drive_force", self.drive_force, 0.0, 5.0 * weight, false)?;
        check_range("brake_force", self.brake_force, 0.0, 20.0 * weight, false)?;
        check_range("brake_front_share", self.brake_front_share, 0.0, 1.0, false)?;
        check_range(
            "handbrake_force",
            self.handbrake_force,
            0.0,
            20.0 * weight,
            false,
        )?;
        check_range("drag_constant", self.drag_constant, 0.0, 100.0, false)?;
        check_range(
            "rolling_resistance",
            self.rolling_resistance,
            0.0,
            0.5,
            false,
        )?;
        let e = self.chassis.half_extents;
        for (name, v) in [("x", e.x), ("y", e.y), ("z", e.z)] {
            check_range(&format!("chassis.half_extents.{name}"), v, 0.0, 20.0, true)?;
        }
        if !self.chassis.center_b.is_finite() {
            return Err(err("chassis.center_b", "not a finite vector"));
        }
        check_range(
            "chassis_contact_frequency_hz",
            self.chassis_contact_frequency_hz,
            0.0,
            20.0,
            true,
        )?;
        check_range(
            "chassis_contact_damping_ratio",
            self.chassis_contact_damping_ratio,
            0.0,
            2.0,
            false,
        )?;
        check_range("chassis_friction", self.chassis_friction, 0.0, 3.0, false)?;
        // Squared in eq. (5): an unchecked value overflowed to inf and made the state NaN
        // (found by the C ABI fuzz test, tests/issue_7_unchecked_readings.rs).
        check_range(
            "readings.cornering_speed_floor",
            self.readings.cornering_speed_floor,
            0.0,
            50.0,
            false,
        )?;
        // Eq. (5) divides the load by g: zero gravity made an airborne car's cornering
        // force 0 / 0 = NaN (found by the C ABI fuzz test, issue 7).
        if !self.gravity_w.is_finite()
            || !(self.gravity_w.length() >= 0.1 && self.gravity_w.length() <= 100.0)
        {
            return Err(err(
                "gravity_w",
                "must be finite with magnitude in [0.1, 100] m/s^2",
            ));
        }
        // The world is Z up and every ground pushes up: a gravity with no downward part
        // (a sign slip such as +9.81) would lift the car off for good.
        if !(self.gravity_w.z < 0.0) {
            return Err(err(
                "gravity_w",
                "must point down (z < 0: the world is Z up), e.g. (0, 0, -9.80665)",
            ));
        }
        let c = self.chassis;
        let r = self.wheel_radius;
        for (k, m) in self.wheel_mounts_b.iter().enumerate() {
            let field = format!("wheel_mounts_b[{k}]");
            if !m.is_finite() {
                return Err(err(field, "not a finite vector"));
            }
            let d = *m - c.center_b;
            if d.x.abs() > c.half_extents.x + r || d.y.abs() > c.half_extents.y + r {
                return Err(err(
                    field,
                    "wheel mount lies outside the chassis box footprint (grown by the wheel radius)",
                ));
            }
            if d.z.abs() > c.half_extents.z + self.suspension_rest_length + r {
                return Err(err(
                    field,
                    "wheel mount lies too far above or below the chassis box",
                ));
            }
        }
        let m = &self.wheel_mounts_b;
        if !(m[0].x > m[2].x && m[1].x > m[3].x) {
            return Err(err(
                "wheel_mounts_b",
                "front wheels (0, 1) must be ahead of rear wheels (2, 3)",
            ));
        }
        if !(m[0].y > m[1].y && m[2].y > m[3].y) {
            return Err(err(
                "wheel_mounts_b",
                "left wheels (0, 2) must be at larger y than right wheels (1, 3)",
            ));
        }
        let xf = 0.5 * (m[0].x + m[1].x);
        let xr = 0.5 * (m[2].x + m[3].x);
        if !(xf > 0.0 && xr < 0.0) {
            return Err(err(
                "wheel_mounts_b",
                "the centre of mass must lie between the axles (front x > 0 > rear x)",
            ));
        }
        if !(m[0].y > 0.0 && m[1].y < 0.0 && m[2].y > 0.0 && m[3].y < 0.0) {
            return Err(err(
                "wheel_mounts_b",
                "the centre of mass must lie between the left and right wheels",
            ));
        }
        // The static sag must fit inside the suspension, or the car rests on its bump
        // stops (and a spawn at ride height would start far inside the ground). Last,
        // because it uses the mass, gravity, the mounts (corner masses) and the springs:
        // a bad one of those is named as itself, not as a NaN sag.
        let g = self.gravity_w.length();
        let masses = self.corner_masses();
        for (i, (ks, _)) in self.suspension_constants().iter().enumerate() {
            let sag = masses[i] * g / ks;
            if !(sag <= self.suspension_rest_length) {
                let field = match self.spring_mode {
                    SpringMode::FrequencyAndDamping => "suspension_frequency_hz",
                    SpringMode::StiffnessAndDamping => "suspension_stiffness",
                };
                return Err(err(
                    field,
                    format!("too soft: wheel {i} sags {sag:.3} m at rest, more than the rest length {:.3} m", self.suspension_rest_length),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_validates() {
        for name in VehicleParams::PRESETS {
            VehicleParams::preset(name).unwrap().validate().unwrap();
        }
    }

    #[test]
    fn validation_names_the_bad_field() {
        let mut p = VehicleParams::sedan();
        p.mass = -1.0;
        assert_eq!(p.validate().unwrap_err().field, "mass");
        let mut p = VehicleParams::sedan();
        p.wheel_radius = f64::NAN;
        assert_eq!(p.validate().unwrap_err().field, "wheel_radius");
        let mut p = VehicleParams::sedan();
        p.wheel_mounts_b[2].x = 9.0;
        assert_eq!(p.validate().unwrap_err().field, "wheel_mounts_b[2]");
        let mut p = VehicleParams::sedan();
        p.inertia_b.rows[0][1] = 5.0;
        assert_eq!(p.validate().unwrap_err().field, "inertia_b");
    }

    #[test]
    fn non_finite_gravity_is_named_as_gravity_not_as_a_nan_sag() {
        for g in [f64::NAN, f64::INFINITY, 0.0] {
            for mode in [
                SpringMode::FrequencyAndDamping,
                SpringMode::StiffnessAndDamping,
            ] {
                let mut p = VehicleParams::sedan();
                p.spring_mode = mode;
                p.gravity_w = Vec3::new(0.0, 0.0, g);
                let e = p.validate().unwrap_err();
                assert_eq!(e.field, "gravity_w", "gravity {g}, {mode:?}: {e}");
            }
        }
    }

    #[test]
    fn gravity_that_does_not_point_down_is_refused_as_a_sign_slip() {
        // +9.81 up, sideways, and the standard value tilted 60 degrees (z < 0: allowed).
        for (g, valid) in [
            (Vec3::new(0.0, 0.0, STANDARD_GRAVITY), false),
            (Vec3::new(STANDARD_GRAVITY, 0.0, 0.0), false),
            (Vec3::new(0.0, 0.0, -STANDARD_GRAVITY), true),
            (Vec3::new(8.5, 0.0, -4.9), true),
        ] {
            let mut p = VehicleParams::sedan();
            p.gravity_w = g;
            match p.validate() {
                Ok(_) => assert!(valid, "{g:?} taken"),
                Err(e) => assert!(!valid && e.field == "gravity_w", "{g:?}: {e}"),
            }
        }
    }

    #[test]
    fn degenerate_wheel_mounts_are_named_as_mounts_not_as_a_nan_sag() {
        // All four mounts on one point: the lever rule of the corner masses is 0 / 0.
        let mut p = VehicleParams::sedan();
        p.wheel_mounts_b = [Vec3::ZERO; WHEEL_COUNT];
        let e = p.validate().unwrap_err();
        assert!(e.field.starts_with("wheel_mounts_b"), "{e}");
        // A NaN mount.
        let mut p = VehicleParams::sedan();
        p.wheel_mounts_b[2].x = f64::NAN;
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "wheel_mounts_b[2]", "{e}");
        // Both axles at one x (the front "ahead" of the rear by nothing).
        let mut p = VehicleParams::sedan();
        for m in &mut p.wheel_mounts_b {
            m.x = 0.0;
        }
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "wheel_mounts_b", "{e}");
    }

    #[test]
    fn a_too_soft_spring_is_still_named_after_the_other_checks() {
        let mut p = VehicleParams::sedan();
        p.suspension_frequency_hz = 0.05;
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "suspension_frequency_hz", "{e}");
        assert!(e.reason.contains("too soft"), "{e}");
    }

    #[test]
    fn corner_masses_sum_to_the_mass_and_follow_the_lever_rule() {
        let p = VehicleParams::sedan();
        let m = p.corner_masses();
        let total: f64 = m.iter().sum();
        assert!((total - p.mass).abs() < 1e-9);
        // CoM 40 % of the wheelbase behind the front axle: the front carries 60 %.
        assert!(((m[0] + m[1]) / p.mass - 0.6).abs() < 1e-9);
    }

    #[test]
    fn frequency_mode_and_raw_mode_agree_on_equal_corners() {
        let mut p = VehicleParams::buggy();
        let (ks, kd) = p.suspension_constants()[0];
        let w = 2.0 * core::f64::consts::PI * 1.1;
        let expected_ks = p.corner_masses()[0] * w * w;
        assert!((ks - expected_ks).abs() < 1e-6 * expected_ks);
        p.set_suspension_constants(ks, kd);
        assert_eq!(p.suspension_constants()[0], (ks, kd));
    }
}
