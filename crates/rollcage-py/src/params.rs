//! `VehicleParams`: the core's plain parameter struct, every field readable and settable
//! by name through one table ([`FIELDS`], [`get_field`], [`set_field`]).

use pyo3::exceptions::{PyAttributeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rollcage::{
    DampingVelocityReading, DriveLayout, GroundPlaneReading, SpringMode, Vec3, VehicleParams,
    VehicleSpec,
};

use crate::errors::value_err;
use crate::guard;

/// (Python attribute name, unit and meaning) of every field, in declaration order. Nested
/// core fields are flattened: `chassis.center_b` -> `chassis_center_b`,
/// `readings.friction_limit` -> `readings_friction_limit`.
pub(crate) const FIELDS: &[(&str, &str)] = &[
    ("mass", "kg, [1, 1e5]"),
    (
        "inertia_b",
        "kg m^2, body frame, 3x3 symmetric positive definite",
    ),
    (
        "wheel_mounts_b",
        "m, body frame from the CoM, 4x3 (FL, FR, RL, RR)",
    ),
    ("wheel_radius", "m, (0, 2]"),
    ("suspension_rest_length", "m, (0, 2]"),
    ("suspension_travel", "m, (0, rest length]"),
    (
        "spring_mode",
        "'frequency_and_damping' | 'stiffness_and_damping'",
    ),
    ("suspension_frequency_hz", "Hz, (0, 10]"),
    ("suspension_damping_ratio", "1 = critical, [0, 2]"),
    ("suspension_stiffness", "Ks, N/m per wheel, > 0"),
    ("suspension_damping", "Kd, N s/m per wheel, >= 0"),
    (
        "anti_roll_stiffness_front",
        "N/m of left-right compression difference, front axle, [0, 1e8]; 0 = none",
    ),
    (
        "anti_roll_stiffness_rear",
        "N/m, rear axle, [0, 1e8]; 0 = none",
    ),
    (
        "max_steer_angle",
        "rad, [0, 1.2], positive steer turns left",
    ),
    ("ackermann", "share of Ackermann geometry, [0, 1]"),
    ("cornering_constant", "Ka of eq. (5), 1/m, (0, 10]"),
    ("tyre_grip", "multiplier on the surface Kf, (0, 3]"),
    ("drive_force", "E of eq. (7), N at full throttle on mu = 1"),
    ("drive", "'front' | 'rear' | 'all'"),
    ("brake_force", "N, total at full brake"),
    ("brake_front_share", "[0, 1]"),
    ("handbrake_force", "N, rear axle"),
    ("drag_constant", "Kr, kg/m: drag = -Kr |v| v"),
    ("rolling_resistance", "c_rr, [0, 0.5]"),
    (
        "chassis_center_b",
        "m, body frame: centre of the chassis contact box",
    ),
    (
        "chassis_half_extents",
        "m, body frame: half length, width, height of the box",
    ),
    ("chassis_contact_frequency_hz", "Hz, (0, 20]"),
    ("chassis_contact_damping_ratio", "[0, 2]"),
    ("chassis_friction", "multiplier on Kf, [0, 3]"),
    ("gravity_w", "m/s^2, world frame"),
    (
        "readings_ground_plane",
        "R1: 'per_wheel' | 'three_contact_plane' | 'wheel_disc'",
    ),
    (
        "readings_damping_velocity",
        "R2: 'contact_point' | 'body_linear'",
    ),
    ("readings_friction_limit", "R5: bool"),
    ("readings_cornering_speed_floor", "m/s, >= 0"),
];

fn v3(v: Vec3) -> (f64, f64, f64) {
    (v.x, v.y, v.z)
}

fn get_field<'py>(py: Python<'py>, p: &VehicleParams, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let o = match name {
        "mass" => p.mass.into_pyobject(py)?.into_any(),
        "inertia_b" => {
            let r = p.inertia_b.rows;
            (
                (r[0][0], r[0][1], r[0][2]),
                (r[1][0], r[1][1], r[1][2]),
                (r[2][0], r[2][1], r[2][2]),
            )
                .into_pyobject(py)?
                .into_any()
        }
        "wheel_mounts_b" => {
            let m = p.wheel_mounts_b;
            (v3(m[0]), v3(m[1]), v3(m[2]), v3(m[3]))
                .into_pyobject(py)?
                .into_any()
        }
        "wheel_radius" => p.wheel_radius.into_pyobject(py)?.into_any(),
        "suspension_rest_length" => p.suspension_rest_length.into_pyobject(py)?.into_any(),
        "suspension_travel" => p.suspension_travel.into_pyobject(py)?.into_any(),
        "spring_mode" => match p.spring_mode {
            SpringMode::FrequencyAndDamping => "frequency_and_damping",
            SpringMode::StiffnessAndDamping => "stiffness_and_damping",
        }
        .into_pyobject(py)?
        .into_any(),
        "suspension_frequency_hz" => p.suspension_frequency_hz.into_pyobject(py)?.into_any(),
        "suspension_damping_ratio" => p.suspension_damping_ratio.into_pyobject(py)?.into_any(),
        "suspension_stiffness" => p.suspension_stiffness.into_pyobject(py)?.into_any(),
        "suspension_damping" => p.suspension_damping.into_pyobject(py)?.into_any(),
        "anti_roll_stiffness_front" => p.anti_roll_stiffness_front.into_pyobject(py)?.into_any(),
        "anti_roll_stiffness_rear" => p.anti_roll_stiffness_rear.into_pyobject(py)?.into_any(),
        "max_steer_angle" => p.max_steer_angle.into_pyobject(py)?.into_any(),
        "ackermann" => p.ackermann.into_pyobject(py)?.into_any(),
        "cornering_constant" => p.cornering_constant.into_pyobject(py)?.into_any(),
        "tyre_grip" => p.tyre_grip.into_pyobject(py)?.into_any(),
        "drive_force" => p.drive_force.into_pyobject(py)?.into_any(),
        "drive" => drive_name(p.drive).into_pyobject(py)?.into_any(),
        "brake_force" => p.brake_force.into_pyobject(py)?.into_any(),
        "brake_front_share" => p.brake_front_share.into_pyobject(py)?.into_any(),
        "handbrake_force" => p.handbrake_force.into_pyobject(py)?.into_any(),
        "drag_constant" => p.drag_constant.into_pyobject(py)?.into_any(),
        "rolling_resistance" => p.rolling_resistance.into_pyobject(py)?.into_any(),
        "chassis_center_b" => v3(p.chassis.center_b).into_pyobject(py)?.into_any(),
        "chassis_half_extents" => v3(p.chassis.half_extents).into_pyobject(py)?.into_any(),
        "chassis_contact_frequency_hz" => {
            p.chassis_contact_frequency_hz.into_pyobject(py)?.into_any()
        }
        "chassis_contact_damping_ratio" => p
            .chassis_contact_damping_ratio
            .into_pyobject(py)?
            .into_any(),
        "chassis_friction" => p.chassis_friction.into_pyobject(py)?.into_any(),
        "gravity_w" => v3(p.gravity_w).into_pyobject(py)?.into_any(),
        "readings_ground_plane" => match p.readings.ground_plane {
            GroundPlaneReading::PerWheel => "per_wheel",
            GroundPlaneReading::ThreeContactPlane => "three_contact_plane",
            GroundPlaneReading::WheelDisc => "wheel_disc",
        }
        .into_pyobject(py)?
        .into_any(),
        "readings_damping_velocity" => match p.readings.damping_velocity {
            DampingVelocityReading::ContactPoint => "contact_point",
            DampingVelocityReading::BodyLinear => "body_linear",
        }
        .into_pyobject(py)?
        .into_any(),
        "readings_friction_limit" => p
            .readings
            .friction_limit
            .into_pyobject(py)?
            .to_owned()
            .into_any(),
        "readings_cornering_speed_floor" => p
            .readings
            .cornering_speed_floor
            .into_pyobject(py)?
            .into_any(),
        _ => return Err(no_field(name)),
    };
    Ok(o)
}

fn no_field(name: &str) -> PyErr {
    PyAttributeError::new_err(format!(
        "VehicleParams has no field `{name}`; fields: {}",
        FIELDS.iter().map(|f| f.0).collect::<Vec<_>>().join(", ")
    ))
}

fn drive_name(d: DriveLayout) -> &'static str {
    match d {
        DriveLayout::Front => "front",
        DriveLayout::Rear => "rear",
        DriveLayout::All => "all",
    }
}

pub(crate) fn parse_drive(s: &str) -> PyResult<DriveLayout> {
    match s {
        "front" => Ok(DriveLayout::Front),
        "rear" => Ok(DriveLayout::Rear),
        "all" => Ok(DriveLayout::All),
        _ => Err(PyValueError::new_err(format!(
            "`drive` must be 'front', 'rear' or 'all', got {s:?}"
        ))),
    }
}

fn num(v: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    v.extract::<f64>()
        .map_err(|_| PyTypeError::new_err(format!("`{name}` must be a number, got {v}")))
}

fn vec3(v: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec3> {
    v.extract::<[f64; 3]>()
        .map(Vec3::from_array)
        .map_err(|_| PyTypeError::new_err(format!("`{name}` must be 3 numbers (x, y, z), got {v}")))
}

fn text(v: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    v.extract::<String>()
        .map_err(|_| PyTypeError::new_err(format!("`{name}` must be a string, got {v}")))
}

fn set_field(p: &mut VehicleParams, name: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
    match name {
        "mass" => p.mass = num(v, name)?,
        "inertia_b" => {
            let r = v.extract::<[[f64; 3]; 3]>().map_err(|_| {
                PyTypeError::new_err(format!("`inertia_b` must be 3x3 numbers, got {v}"))
            })?;
            p.inertia_b.rows = r;
        }
        "wheel_mounts_b" => {
            let m = v.extract::<[[f64; 3]; 4]>().map_err(|_| {
                PyTypeError::new_err(format!(
                    "`wheel_mounts_b` must be 4x3 numbers (FL, FR, RL, RR; x, y, z), got {v}"
                ))
            })?;
            p.wheel_mounts_b = m.map(Vec3::from_array);
        }
        "wheel_radius" => p.wheel_radius = num(v, name)?,
        "suspension_rest_length" => p.suspension_rest_length = num(v, name)?,
        "suspension_travel" => p.suspension_travel = num(v, name)?,
        "spring_mode" => {
            p.spring_mode = match text(v, name)?.as_str() {
                "frequency_and_damping" => SpringMode::FrequencyAndDamping,
                "stiffness_and_damping" => SpringMode::StiffnessAndDamping,
                s => {
                    return Err(PyValueError::new_err(format!(
                    "`spring_mode` must be 'frequency_and_damping' or 'stiffness_and_damping', got {s:?}"
                )))
                }
            }
        }
        "suspension_frequency_hz" => p.suspension_frequency_hz = num(v, name)?,
        "suspension_damping_ratio" => p.suspension_damping_ratio = num(v, name)?,
        "suspension_stiffness" => p.suspension_stiffness = num(v, name)?,
        "suspension_damping" => p.suspension_damping = num(v, name)?,
        "anti_roll_stiffness_front" => p.anti_roll_stiffness_front = num(v, name)?,
        "anti_roll_stiffness_rear" => p.anti_roll_stiffness_rear = num(v, name)?,
        "max_steer_angle" => p.max_steer_angle = num(v, name)?,
        "ackermann" => p.ackermann = num(v, name)?,
        "cornering_constant" => p.cornering_constant = num(v, name)?,
        "tyre_grip" => p.tyre_grip = num(v, name)?,
        "drive_force" => p.drive_force = num(v, name)?,
        "drive" => p.drive = parse_drive(&text(v, name)?)?,
        "brake_force" => p.brake_force = num(v, name)?,
        "brake_front_share" => p.brake_front_share = num(v, name)?,
        "handbrake_force" => p.handbrake_force = num(v, name)?,
        "drag_constant" => p.drag_constant = num(v, name)?,
        "rolling_resistance" => p.rolling_resistance = num(v, name)?,
        "chassis_center_b" => p.chassis.center_b = vec3(v, name)?,
        "chassis_half_extents" => p.chassis.half_extents = vec3(v, name)?,
        "chassis_contact_frequency_hz" => p.chassis_contact_frequency_hz = num(v, name)?,
        "chassis_contact_damping_ratio" => p.chassis_contact_damping_ratio = num(v, name)?,
        "chassis_friction" => p.chassis_friction = num(v, name)?,
        "gravity_w" => p.gravity_w = vec3(v, name)?,
        "readings_ground_plane" => {
            p.readings.ground_plane = match text(v, name)?.as_str() {
                "per_wheel" => GroundPlaneReading::PerWheel,
                "three_contact_plane" => GroundPlaneReading::ThreeContactPlane,
                "wheel_disc" => GroundPlaneReading::WheelDisc,
                s => {
                    return Err(PyValueError::new_err(format!(
                        "`readings_ground_plane` must be 'per_wheel', 'three_contact_plane' or 'wheel_disc', got {s:?}"
                    )))
                }
            }
        }
        "readings_damping_velocity" => {
            p.readings.damping_velocity = match text(v, name)?.as_str() {
                "contact_point" => DampingVelocityReading::ContactPoint,
                "body_linear" => DampingVelocityReading::BodyLinear,
                s => {
                    return Err(PyValueError::new_err(format!(
                        "`readings_damping_velocity` must be 'contact_point' or 'body_linear', got {s:?}"
                    )))
                }
            }
        }
        "readings_friction_limit" => {
            p.readings.friction_limit = v.extract::<bool>().map_err(|_| {
                PyTypeError::new_err(format!("`readings_friction_limit` must be a bool, got {v}"))
            })?
        }
        "readings_cornering_speed_floor" => p.readings.cornering_speed_floor = num(v, name)?,
        _ => return Err(no_field(name)),
    }
    Ok(())
}

/// Everything that defines a vehicle and does not change while it drives (the core's
/// `VehicleParams`). SI units; body frame ISO 8855 (x forward, y left, z up) from the
/// centre of mass; wheels FL, FR, RL, RR. Every field in `VehicleParams.FIELDS` is an
/// attribute, readable and settable; setting checks only the type, `validate()` (or
/// `Batch.add_model`) checks the values and raises `ValueError` naming the bad field.
#[pyclass(name = "VehicleParams", module = "rollcage")]
#[derive(Clone)]
pub struct PyVehicleParams {
    pub(crate) inner: VehicleParams,
}

#[pymethods]
impl PyVehicleParams {
    /// `VehicleParams(preset="sedan", **fields)`: a preset with some fields replaced.
    #[new]
    #[pyo3(signature = (preset = "sedan", **fields))]
    fn new(preset: &str, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let inner = VehicleParams::preset(preset).ok_or_else(|| {
            PyValueError::new_err(format!(
                "unknown preset {preset:?}; presets: {}",
                VehicleParams::PRESETS.join(", ")
            ))
        })?;
        let mut p = PyVehicleParams { inner };
        if let Some(f) = fields {
            for (k, v) in f.iter() {
                set_field(&mut p.inner, &k.extract::<String>()?, &v)?;
            }
        }
        Ok(p)
    }

    /// The front-wheel-drive sedan (Toyota Camry XV70 class), the default vehicle.
    #[staticmethod]
    fn sedan() -> Self {
        PyVehicleParams {
            inner: VehicleParams::sedan(),
        }
    }

    /// The tall all-wheel-drive SUV (mid-1990s Explorer class) that can roll over.
    #[staticmethod]
    fn suv() -> Self {
        PyVehicleParams {
            inner: VehicleParams::suv(),
        }
    }

    /// The light rear-drive off-road buggy with long-travel suspension.
    #[staticmethod]
    fn buggy() -> Self {
        PyVehicleParams {
            inner: VehicleParams::buggy(),
        }
    }

    /// Derives every coefficient from a spec sheet (the core's `from_spec`): mass (kg),
    /// wheelbase, track, com_height (m), zero_to_100_kmh_s (s), top_speed_kmh (km/h,
    /// > 100), max_lateral_g (g), front_weight_fraction (0-1), drive. Defaults are the
    /// sedan's sheet. Raises `ValueError` with the core's message on a bad sheet.
    #[staticmethod]
    #[pyo3(signature = (*, mass = 1500.0, wheelbase = 2.825, track = 1.58, com_height = 0.55,
        zero_to_100_kmh_s = 8.0, top_speed_kmh = 210.0, max_lateral_g = 0.85,
        front_weight_fraction = 0.6, drive = "front"))]
    #[allow(clippy::too_many_arguments)]
    fn from_spec(
        mass: f64,
        wheelbase: f64,
        track: f64,
        com_height: f64,
        zero_to_100_kmh_s: f64,
        top_speed_kmh: f64,
        max_lateral_g: f64,
        front_weight_fraction: f64,
        drive: &str,
    ) -> PyResult<Self> {
        let spec = VehicleSpec {
            mass,
            wheelbase,
            track,
            com_height,
            zero_to_100_kmh_s,
            top_speed_kmh,
            max_lateral_g,
            front_weight_fraction,
            drive: parse_drive(drive)?,
        };
        guard(|| {
            VehicleParams::from_spec(&spec)
                .map(|inner| PyVehicleParams { inner })
                .map_err(value_err)
        })
    }

    /// Names of the presets (`sedan`, `suv`, `buggy`).
    #[classattr]
    const PRESETS: [&'static str; 3] = VehicleParams::PRESETS;

    /// Names of every field (attributes of this class), in declaration order.
    #[classattr]
    #[pyo3(name = "FIELDS")]
    fn fields() -> Vec<&'static str> {
        FIELDS.iter().map(|f| f.0).collect()
    }

    /// Unit and valid range of each field, as {name: description}.
    #[staticmethod]
    fn field_docs() -> Vec<(&'static str, &'static str)> {
        FIELDS.to_vec()
    }

    /// Checks every field; raises `ValueError` with the core's message naming the first
    /// bad one (e.g. "invalid vehicle parameter `mass`: -1 is outside [1, 100000]").
    fn validate(&self) -> PyResult<()> {
        guard(|| self.inner.validate().map_err(value_err))
    }

    /// A copy.
    fn copy(&self) -> Self {
        self.clone()
    }

    /// Every field as {name: value} (tuples for vectors and matrices).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, _) in FIELDS {
            d.set_item(name, get_field(py, &self.inner, name)?)?;
        }
        Ok(d)
    }

    /// Mass each wheel carries at rest on level ground (kg), (FL, FR, RL, RR).
    fn corner_masses(&self) -> [f64; 4] {
        self.inner.corner_masses()
    }

    /// (Ks N/m, Kd N s/m) of each wheel as the simulation uses them.
    fn suspension_constants(&self) -> [(f64, f64); 4] {
        self.inner.suspension_constants()
    }

    /// Wheelbase (m) from the mounts.
    fn wheelbase(&self) -> f64 {
        self.inner.wheelbase()
    }

    /// Front track (m) from the mounts.
    fn track(&self) -> f64 {
        self.inner.track()
    }

    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        get_field(py, &self.inner, name)
    }

    fn __setattr__(&mut self, name: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        set_field(&mut self.inner, name, value)
    }

    fn __dir__(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        let mut names: Vec<String> = FIELDS.iter().map(|f| f.0.to_string()).collect();
        let ty = py.get_type::<PyVehicleParams>();
        for n in ty.dir()?.iter() {
            names.push(n.extract()?);
        }
        Ok(names)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .extract::<PyRef<'_, PyVehicleParams>>()
            .is_ok_and(|o| o.inner == self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "VehicleParams(mass={}, wheel_radius={}, drive='{}', drive_force={}, ...)",
            self.inner.mass,
            self.inner.wheel_radius,
            drive_name(self.inner.drive),
            self.inner.drive_force
        )
    }

    /// Pickle support: the fields as a dict.
    fn __getstate__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.to_dict(py)
    }

    fn __setstate__(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        for (k, v) in state.iter() {
            set_field(&mut self.inner, &k.extract::<String>()?, &v)?;
        }
        Ok(())
    }

    fn __getnewargs__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, ["sedan"])
    }
}
