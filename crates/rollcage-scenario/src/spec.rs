//! The scenario file's types, one struct per TOML table. Field docs are the reference
//! (`docs/scenarios.md` repeats them with examples) and become the JSON schema's
//! descriptions (`scenarios/schema.json`, made by `rollcage schema`).
//!
//! Conventions: SI units (m, s, m/s, N, kg), world frame Z-up, angles in degrees where the
//! field name ends in `_deg`, headings measured from +x towards +y (counter-clockwise
//! seen from above).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A whole scenario file.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name, shown in the summary and in `rollcage list`.
    pub name: String,
    /// One or two sentences: what the scenario shows.
    #[serde(default)]
    pub description: String,
    /// Simulated time (s), in (0, 3600].
    pub duration: f64,
    /// Fixed time step (s), in [1e-6, 0.05]. Default 1/240 s.
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// Telemetry rows per second of simulated time (Hz), in (0, 1/dt]; rows fall on the
    /// nearest whole number of steps. Default 50 Hz, or 1/dt (a row every step) when the
    /// step is longer than 1/50 s.
    #[serde(default)]
    pub record_hz: Option<f64>,
    /// The ground.
    pub terrain: TerrainSpec,
    /// One or more vehicles, all on the same terrain. Unless `vehicle_contact` is on,
    /// each is simulated independently of the others and they pass through each other.
    pub vehicles: Vec<VehicleEntry>,
    /// Whether the vehicles' chassis boxes collide with each other (the core's
    /// `Batch::set_vehicle_contact`): every vehicle then steps together with the
    /// others, and replays record the setting. Default false.
    #[serde(default)]
    pub vehicle_contact: bool,
}

fn default_dt() -> f64 {
    1.0 / 240.0
}

/// The `[terrain]` table: a ground shape, its base surface, solids on it and friction
/// patches.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// The ground's shape: exactly one of `flat`, `plane`, `scene`, `heightfield`,
    /// `procedural`, `mesh`.
    pub ground: GroundSpec,
    /// Base surface everywhere no patch says otherwise: a built-in surface name
    /// (`asphalt`, `wet_asphalt`, `gravel`, `grass`, `snow`, `ice`). Default `asphalt`.
    /// Not allowed with `scene` grounds, which carry their own surfaces.
    #[serde(default)]
    pub surface: Option<String>,
    /// Overrides the base surface's friction constant Kf (dimensionless, [0, 1]).
    #[serde(default)]
    pub friction: Option<f64>,
    /// Boxes and ramps standing on the ground.
    #[serde(default)]
    pub primitives: Vec<PrimitiveSpec>,
    /// Rectangles of other surfaces (later patches paint over earlier ones).
    #[serde(default)]
    pub patches: Vec<PatchSpec>,
    /// Cell size of the friction grid the patches are painted on (m), in [0.05, 100].
    /// Default 0.5 m.
    #[serde(default = "default_friction_cell")]
    pub friction_cell: f64,
}

fn default_friction_cell() -> f64 {
    0.5
}

/// The ground's shape.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum GroundSpec {
    /// Horizontal ground: `ground = { flat = {} }` or `{ flat = { height = 2.0 } }`.
    Flat {
        /// Ground height (m, world z). Default 0.
        #[serde(default)]
        height: f64,
    },
    /// An infinite inclined plane through (0, 0, height).
    Plane {
        /// Inclination (deg), in [0, 60).
        slope_deg: f64,
        /// Compass direction the plane climbs towards (deg from +x towards +y).
        /// Default 0 (uphill is +x).
        #[serde(default)]
        heading_deg: f64,
        /// Height of the plane above the world origin (m). Default 0.
        #[serde(default)]
        height: f64,
    },
    /// One of the core's canonical scenes (`flat`, `hills`, `slope15`, `ramp_jump`,
    /// `demo`, `overpass`; see `rollcage::scenes`), with its own surfaces.
    Scene {
        /// The scene's name.
        name: String,
    },
    /// Heights from a raster file.
    Heightfield(HeightfieldSpec),
    /// A seeded random landscape (fractal value noise).
    Procedural(ProceduralSpec),
    /// A triangle mesh from a Wavefront OBJ file (bridges, overhangs, walls: ground a
    /// heightfield cannot hold).
    Mesh(MeshSpec),
}

/// The axis a mesh file calls up.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum UpAxis {
    /// z is up, as in the world: coordinates are taken as they are.
    #[default]
    Z,
    /// y is up (most game engines and Blender's default OBJ export): file (x, y, z)
    /// becomes world (x, -z, y), a quarter turn about x, so windings are kept.
    Y,
}

/// `[terrain.ground.mesh]`.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Path of the `.obj` file, relative to the scenario file's folder. Faces are
    /// counter-clockwise seen from the side the ground faces (the usual outward
    /// winding); faces of more than three corners are split into triangles.
    pub file: String,
    /// Which file axis is up. Default `z`.
    #[serde(default)]
    pub up: UpAxis,
    /// Multiplier from file units to metres, > 0. Default 1.
    #[serde(default = "one")]
    pub scale: f64,
    /// Added to every vertex (m, world), after the axis change and the scale.
    /// Default [0, 0, 0].
    #[serde(default)]
    pub offset: [f64; 3],
    /// How far behind each triangle the solid reaches (m), > 0: leave more clearance
    /// than this under a single-sided sheet, or close it with a bottom face. Default 1.
    #[serde(default = "default_mesh_thickness")]
    pub thickness: f64,
    /// The surface of each of the file's materials (`usemtl` names) by name, e.g.
    /// `{ RoadIce = "ice" }`. A material named like a surface (`gravel`) is that surface
    /// unless mapped; any other face has the terrain's base `surface`.
    #[serde(default)]
    pub materials: std::collections::BTreeMap<String, String>,
}

fn default_mesh_thickness() -> f64 {
    rollcage::terrain::DEFAULT_MESH_THICKNESS
}

/// Raster file formats for heightfields.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RasterFormat {
    /// 8- or 16-bit grayscale PNG; height = `height_offset + height_scale * v / v_max`
    /// with `v_max` = 255 or 65535 (so `height_scale` is the height of pure white).
    Png,
    /// NumPy `.npy`, a 2-D array of any integer or float type; height =
    /// `height_offset + height_scale * v`.
    Npy,
    /// (Geo)TIFF, one band of any integer or float type; height =
    /// `height_offset + height_scale * v`. Cell size and origin default to the GeoTIFF
    /// `ModelPixelScale` and `ModelTiepoint` tags where present.
    Tiff,
}

/// Which side of the map a raster's first row lies on.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FirstRow {
    /// The first row is the northern edge (largest y), as in images and most DEMs.
    #[default]
    North,
    /// The first row is the southern edge (smallest y).
    South,
}

/// `[terrain.ground.heightfield]`.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HeightfieldSpec {
    /// Path of the raster, relative to the scenario file's folder.
    pub file: String,
    /// File format; default from the extension (`.png`, `.npy`, `.tif`/`.tiff`).
    #[serde(default)]
    pub format: Option<RasterFormat>,
    /// Distance between neighbouring samples (m), > 0. Required except for GeoTIFFs
    /// that carry a square pixel scale.
    #[serde(default)]
    pub cell_size: Option<f64>,
    /// World (x, y) of the south-west sample (m). Default: the GeoTIFF tie point where
    /// present, else the map centred on the world origin.
    #[serde(default)]
    pub origin: Option<[f64; 2]>,
    /// Multiplier from file values to metres (see the format). Default 1.
    #[serde(default = "one")]
    pub height_scale: f64,
    /// Added to every height (m), after scaling. Default 0.
    #[serde(default)]
    pub height_offset: f64,
    /// Subtract the lowest sample so the map's floor is at z = `height_offset`.
    /// Default false.
    #[serde(default)]
    pub zero_floor: bool,
    /// Which edge the first raster row is. Default `north`.
    #[serde(default)]
    pub first_row: FirstRow,
}

fn one() -> f64 {
    1.0
}

/// `[terrain.ground.procedural]`: fractal value noise, the same for the same seed on
/// every machine.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProceduralSpec {
    /// Random seed (any integer >= 0).
    pub seed: u64,
    /// Samples along x and y, each in [2, 4096].
    pub samples: [usize; 2],
    /// Distance between samples (m), > 0.
    pub cell_size: f64,
    /// Height of the largest features (m): heights lie within +-amplitude.
    pub amplitude: f64,
    /// Wavelength of the largest features (m), > 0.
    pub wavelength: f64,
    /// Number of octaves, each half the wavelength and amplitude of the last, in
    /// [1, 8]. Default 4.
    #[serde(default = "default_octaves")]
    pub octaves: u32,
    /// World (x, y) of the south-west sample (m). Default: centred on the origin.
    #[serde(default)]
    pub origin: Option<[f64; 2]>,
}

fn default_octaves() -> u32 {
    4
}

/// A solid on the ground.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum PrimitiveSpec {
    /// A wedge whose low edge lies at `start` and which climbs towards `heading_deg`.
    Ramp {
        /// Centre of the low edge (m, world).
        start: [f64; 3],
        /// Direction the ramp climbs (deg from +x towards +y). Default 0.
        #[serde(default)]
        heading_deg: f64,
        /// Horizontal length (m), > 0.
        length: f64,
        /// Width (m), > 0.
        width: f64,
        /// Height of the top edge above `start` (m), > 0.
        height: f64,
        /// Built-in surface name. Default `asphalt`.
        #[serde(default)]
        surface: Option<String>,
    },
    /// A box, turned about the vertical by `yaw_deg`.
    Box {
        /// Centre (m, world).
        center: [f64; 3],
        /// Half the edge lengths along the box's own x, y, z (m), each > 0.
        half_extents: [f64; 3],
        /// Rotation about world z (deg, positive counter-clockwise). Default 0.
        #[serde(default)]
        yaw_deg: f64,
        /// Built-in surface name. Default `asphalt`.
        #[serde(default)]
        surface: Option<String>,
    },
}

/// A rectangle `[min, max]` of the world XY plane with another surface.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PatchSpec {
    /// Built-in surface name (`ice`, `gravel`, ...).
    pub surface: String,
    /// Overrides the surface's friction constant Kf (dimensionless, [0, 1]).
    #[serde(default)]
    pub friction: Option<f64>,
    /// South-west corner (m, world x, y).
    pub min: [f64; 2],
    /// North-east corner (m, world x, y); each coordinate > the one in `min`.
    pub max: [f64; 2],
}

/// One `[[vehicles]]` entry.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VehicleEntry {
    /// Label in the summary and the telemetry's `vehicle` column. Default `car<i>`.
    #[serde(default)]
    pub name: Option<String>,
    /// A preset (`sedan`, `suv`, `buggy`). Exactly one of `preset` and `spec` is given;
    /// with neither, `sedan`.
    #[serde(default)]
    pub preset: Option<String>,
    /// Derive the parameters from a spec sheet instead of a preset.
    #[serde(default)]
    pub spec: Option<SpecSheet>,
    /// Parameter overrides by `VehicleParams` field name, applied after the preset or
    /// spec.
    #[serde(default)]
    pub set: ParamOverrides,
    /// Where and how the vehicle starts.
    #[serde(default)]
    pub start: StartSpec,
    /// Who drives.
    pub driver: DriverSpec,
}

/// `[vehicles.spec]`: the numbers of a spec sheet (`rollcage::VehicleSpec`); missing
/// entries take the sedan's value.
#[derive(Clone, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpecSheet {
    /// Kerb mass plus driver (kg).
    pub mass: Option<f64>,
    /// Wheelbase (m).
    pub wheelbase: Option<f64>,
    /// Track (m).
    pub track: Option<f64>,
    /// Height of the centre of mass (m).
    pub com_height: Option<f64>,
    /// 0-100 km/h time (s).
    pub zero_to_100_kmh_s: Option<f64>,
    /// Top speed (km/h), > 100.
    pub top_speed_kmh: Option<f64>,
    /// Maximum steady lateral acceleration (g).
    pub max_lateral_g: Option<f64>,
    /// Share of the mass on the front axle, (0, 1).
    pub front_weight_fraction: Option<f64>,
    /// Driven wheels: `front`, `rear` or `all`.
    pub drive: Option<DriveSpec>,
}

/// Driven wheels.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DriveSpec {
    /// Front-wheel drive.
    Front,
    /// Rear-wheel drive.
    Rear,
    /// All-wheel drive.
    All,
}

/// Which readings of the paper's ambiguous points to use.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ReadingsSpec {
    /// The project's readings (default).
    Project,
    /// The paper read literally (`ModelReadings::paper()`).
    Paper,
    /// The project's readings with each wheel a disc whose rim meets the ground (R1
    /// `GroundPlaneReading::WheelDisc`: rolls over kerbs and ramp ends).
    WheelDisc,
}

/// `[vehicles.set]`: overrides of `rollcage::VehicleParams` fields, by the field's name.
/// Units and valid ranges are those of the field (see the core's docs); the result is
/// validated and a bad value is reported with the field's name.
#[derive(Clone, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParamOverrides {
    /// Total mass (kg).
    pub mass: Option<f64>,
    /// Diagonal of the inertia tensor, [Ixx, Iyy, Izz] (kg m^2, body frame).
    pub inertia_diagonal: Option<[f64; 3]>,
    /// Suspension mount points FL, FR, RL, RR (m, body frame from the centre of mass).
    pub wheel_mounts_b: Option<[[f64; 3]; 4]>,
    /// Wheel radius (m).
    pub wheel_radius: Option<f64>,
    /// Suspension length at full droop (m).
    pub suspension_rest_length: Option<f64>,
    /// Suspension travel before the bump stop (m).
    pub suspension_travel: Option<f64>,
    /// Corner natural frequency (Hz); selects frequency-and-damping springs.
    pub suspension_frequency_hz: Option<f64>,
    /// Corner damping ratio (1 = critical).
    pub suspension_damping_ratio: Option<f64>,
    /// Ks per wheel (N/m); selects raw stiffness-and-damping springs.
    pub suspension_stiffness: Option<f64>,
    /// Kd per wheel (N s/m); selects raw stiffness-and-damping springs.
    pub suspension_damping: Option<f64>,
    /// Front axle's anti-roll bar (N/m of compression difference between its wheels).
    pub anti_roll_stiffness_front: Option<f64>,
    /// Rear axle's anti-roll bar (N/m).
    pub anti_roll_stiffness_rear: Option<f64>,
    /// Road-wheel angle at full steer (rad).
    pub max_steer_angle: Option<f64>,
    /// Ka, the cornering constant of eq. (5) (1/m).
    pub cornering_constant: Option<f64>,
    /// Tyre grip multiplier on the surface's Kf.
    pub tyre_grip: Option<f64>,
    /// E: propulsion force at full throttle on mu = 1 (N).
    pub drive_force: Option<f64>,
    /// Driven wheels.
    pub drive: Option<DriveSpec>,
    /// Total brake force at full brake (N).
    pub brake_force: Option<f64>,
    /// Front axle's share of the brake force, [0, 1].
    pub brake_front_share: Option<f64>,
    /// Rear handbrake force at full handbrake (N).
    pub handbrake_force: Option<f64>,
    /// Kr: air-resistance constant (kg/m).
    pub drag_constant: Option<f64>,
    /// Rolling-resistance coefficient.
    pub rolling_resistance: Option<f64>,
    /// Centre of the chassis contact box (m, body frame).
    pub chassis_center_b: Option<[f64; 3]>,
    /// Half extents of the chassis contact box (m, body frame).
    pub chassis_half_extents: Option<[f64; 3]>,
    /// Chassis contact natural frequency (Hz).
    pub chassis_contact_frequency_hz: Option<f64>,
    /// Chassis contact damping ratio.
    pub chassis_contact_damping_ratio: Option<f64>,
    /// Body-ground friction multiplier on Kf.
    pub chassis_friction: Option<f64>,
    /// Gravity (m/s^2, world frame).
    pub gravity_w: Option<[f64; 3]>,
    /// `project` (default), `paper` or `wheel_disc`.
    pub readings: Option<ReadingsSpec>,
}

/// `[vehicles.start]`.
#[derive(Clone, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    /// Start x (m, world). Default 0.
    #[serde(default)]
    pub x: f64,
    /// Start y (m, world). Default 0.
    #[serde(default)]
    pub y: f64,
    /// Heading (deg from +x towards +y). Default 0.
    #[serde(default)]
    pub yaw_deg: f64,
    /// Extra height above the resting ride height (m), >= 0. Default 0.
    #[serde(default)]
    pub lift: f64,
    /// Initial forward speed (m/s). Default: the driver's target speed where it has one,
    /// else 0.
    #[serde(default)]
    pub speed: Option<f64>,
}

/// One `[t, value]` point of a piecewise-linear schedule (s, control value).
pub type SchedulePoint = [f64; 2];

/// Who drives a vehicle: exactly one of the following tables under
/// `[vehicles.driver]`. Steering values are fractions of full steer in [-1, 1],
/// positive = left; pedal values are in [0, 1]; speeds in m/s.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum DriverSpec {
    /// Open loop: each control is a piecewise-linear function of time through its
    /// `[t, value]` points (t strictly increasing, constant before the first and after
    /// the last point; a channel with no points is 0).
    Schedule {
        /// Throttle points.
        #[serde(default)]
        throttle: Vec<SchedulePoint>,
        /// Brake points.
        #[serde(default)]
        brake: Vec<SchedulePoint>,
        /// Steer points.
        #[serde(default)]
        steer: Vec<SchedulePoint>,
        /// Handbrake points.
        #[serde(default)]
        handbrake: Vec<SchedulePoint>,
        /// Reverse gear throughout. Default false.
        #[serde(default)]
        reverse: bool,
    },
    /// Holds `speed` with throttle and brake, steering fixed.
    ConstantSpeed {
        /// Target speed (m/s), >= 0.
        speed: f64,
        /// Fixed steer. Default 0.
        #[serde(default)]
        steer: f64,
    },
    /// Follows a polyline of waypoints at `speed` (pure pursuit).
    PathFollower {
        /// Target speed (m/s), >= 0.
        speed: f64,
        /// Waypoints (m, world x, y), at least 2.
        waypoints: Vec<[f64; 2]>,
        /// Look-ahead distance along the path (m), > 0. Default 8.
        #[serde(default = "default_lookahead")]
        lookahead: f64,
        /// Brake to a stop at the last waypoint. Default true.
        #[serde(default = "yes")]
        stop_at_end: bool,
    },
    /// ISO 4138-style steady-state circular driving, constant-radius method: follows a
    /// circle of `radius` starting at the start pose and raises the speed slowly.
    SteadyStateCircle {
        /// Circle radius (m), > 0.
        radius: f64,
        /// Speed at the start (m/s), >= 0.
        speed_start: f64,
        /// Rate the target speed rises at (m/s^2), >= 0. ISO 4138 asks for a quasi-steady
        /// rise; 0.1-0.3 m/s^2 keeps it so. Default 0.2.
        #[serde(default = "default_speed_rate")]
        speed_rate: f64,
        /// Turn direction: `left` (default) or `right`.
        #[serde(default)]
        turn: TurnSpec,
    },
    /// ISO 7401-style step steer: hold `speed` straight, then at `at` ramp the steer to
    /// `steer` within `rise_time` and hold it, the throttle frozen at its last value.
    StepSteer {
        /// Entry speed (m/s).
        speed: f64,
        /// Steer after the step, [-1, 1].
        steer: f64,
        /// Time of the step (s). Default 1.
        #[serde(default = "one")]
        at: f64,
        /// Time from 0 to full step (s), > 0. Default 0.15 (ISO 7401 asks for < 0.15 s
        /// from 10 % to 90 %).
        #[serde(default = "default_rise")]
        rise_time: f64,
    },
    /// NHTSA J-turn: at `at`, release the throttle and steer to `steer` at `steer_rate`,
    /// then hold.
    JTurn {
        /// Entry speed (m/s).
        speed: f64,
        /// Steer amplitude, [-1, 1].
        steer: f64,
        /// Time the steer starts (s). Default 1.
        #[serde(default = "one")]
        at: f64,
        /// Steer rate (fractions of full steer per second), > 0. Default 4 (NHTSA's
        /// 1000 deg/s at the handwheel is about 1/0.25 s of lock).
        #[serde(default = "default_steer_rate")]
        steer_rate: f64,
    },
    /// NHTSA fishhook: at `at`, release the throttle, steer to `steer`, hold for
    /// `dwell`, steer to `-steer`, hold for `hold`, then return to centre.
    Fishhook {
        /// Entry speed (m/s).
        speed: f64,
        /// First steer amplitude, [-1, 1]; the counter-steer is its negative.
        steer: f64,
        /// Time the first steer starts (s). Default 1.
        #[serde(default = "one")]
        at: f64,
        /// Steer rate (fractions of full steer per second), > 0. Default 4.
        #[serde(default = "default_steer_rate")]
        steer_rate: f64,
        /// Dwell at the first amplitude (s), >= 0. Default 0.25.
        #[serde(default = "default_dwell")]
        dwell: f64,
        /// Hold at the counter-steer (s), >= 0. Default 3.
        #[serde(default = "default_hold")]
        hold: f64,
    },
    /// Straight-line braking: hold `speed`, then at `at` apply `brake` until the end.
    Braking {
        /// Speed before braking (m/s).
        speed: f64,
        /// Time the brake goes on (s). Default 1.
        #[serde(default = "one")]
        at: f64,
        /// Brake level, [0, 1]. Default 1.
        #[serde(default = "one")]
        brake: f64,
    },
    /// Coast-down: every control released; the car slows by drag and rolling
    /// resistance alone. Give the entry speed in `start.speed`.
    CoastDown {},
    /// Parked: service brake and handbrake held throughout.
    Parked {
        /// Service brake, [0, 1]. Default 1.
        #[serde(default = "one")]
        brake: f64,
        /// Handbrake, [0, 1]. Default 1.
        #[serde(default = "one")]
        handbrake: f64,
    },
}

/// Turn direction.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum TurnSpec {
    /// Counter-clockwise seen from above.
    #[default]
    Left,
    /// Clockwise seen from above.
    Right,
}

fn default_lookahead() -> f64 {
    8.0
}
fn yes() -> bool {
    true
}
fn default_speed_rate() -> f64 {
    0.2
}
fn default_rise() -> f64 {
    0.15
}
fn default_steer_rate() -> f64 {
    4.0
}
fn default_dwell() -> f64 {
    0.25
}
fn default_hold() -> f64 {
    3.0
}

impl DriverSpec {
    /// The speed this driver starts at or holds (m/s), if it has one.
    pub fn nominal_speed(&self) -> Option<f64> {
        match self {
            DriverSpec::ConstantSpeed { speed, .. }
            | DriverSpec::PathFollower { speed, .. }
            | DriverSpec::StepSteer { speed, .. }
            | DriverSpec::JTurn { speed, .. }
            | DriverSpec::Fishhook { speed, .. }
            | DriverSpec::Braking { speed, .. } => Some(*speed),
            DriverSpec::SteadyStateCircle { speed_start, .. } => Some(*speed_start),
            _ => None,
        }
    }
}
