//! rollcage configured from a CommonRoad vehicle parameter set (the BMW 320i,
//! `parameters_vehicle2`) and driven through the manoeuvres that
//! `validation/validate.py` also runs with the CommonRoad KS, ST and MB models.
//!
//! The Python side writes one JSON file with the package's parameter values and the
//! manoeuvres; this module maps the parameters (the mapping is documented in
//! `docs/validation.md` and returned by [`mapping_json`]), runs each manoeuvre and
//! returns its trajectory. Nothing here knows the reference results.

use rollcage::params::Layout;
use rollcage::{Controls, DriveLayout, Surface, Terrain, Vec3, Vehicle, VehicleParams};
use serde_json::{json, Value};

use crate::{Series, Variant};

/// The step of every run here (s).
pub const DT: f64 = 1.0 / 240.0;

/// Output sample rate of the trajectories (Hz), the CommonRoad example's 0.01 s grid.
pub const RECORD_HZ: f64 = 100.0;

fn num(v: &Value, key: &str) -> Result<f64, String> {
    v.get(key)
        .and_then(Value::as_f64)
        .ok_or_else(|| format!("missing number `{key}`"))
}

/// The CommonRoad parameters rollcage takes, with the values derived from them.
#[derive(Clone, Debug)]
pub struct Mapping {
    /// The rollcage parameters.
    pub params: VehicleParams,
    /// Surface friction Kf used (the tyre's peak friction goes into `tyre_grip`).
    pub surface_friction: f64,
    /// Cornering stiffness per unit load of the ST model, `mu C_S` (1/rad).
    pub st_stiffness_per_load: f64,
    /// Reference speed at which rollcage's cornering stiffness equals the ST model's.
    pub v_ref: f64,
    /// Front and rear suspension frequencies from K_sf, K_sr and the corner masses (Hz).
    pub frequency_fr: [f64; 2],
    /// Front and rear damping ratios from K_sdf, K_sdr (-).
    pub damping_fr: [f64; 2],
}

/// Maps a CommonRoad parameter set (`vehicle` object of the input JSON) onto rollcage.
///
/// - mass `m`, CoM `a` behind the front axle and `b` ahead of the rear one, tracks
///   `T_f`/`T_r`, CoM height `h_cg`, wheel radius `R_w`, inertia
///   diag(`I_Phi_s`, `I_y_s`, `I_z`), steering limit `steering.max`;
/// - suspension: frequency and damping ratio from `K_sf`, `K_sdf` (front) and `K_sr`,
///   `K_sdr` (rear) on the corner masses, averaged (rollcage has one frequency);
/// - tyres: peak friction `tire.p_dy1` as `tyre_grip` on a surface of Kf = 1; Ka so that
///   eq. (5)'s cornering stiffness `Ka mu (F_z / g) v^2` equals the ST model's
///   `mu C_S F_z` at `v_ref`: `Ka = C_S g / v_ref^2`;
/// - brakes: `T_sb` front share; drag and rolling resistance 0 (the CommonRoad models
///   have neither); rear drive (BMW 320i).
pub fn map_parameters(vehicle: &Value, v_ref: f64) -> Result<Mapping, String> {
    let m = num(vehicle, "m")?;
    let (a, b) = (num(vehicle, "a")?, num(vehicle, "b")?);
    let (tf, tr) = (num(vehicle, "T_f")?, num(vehicle, "T_r")?);
    let h = num(vehicle, "h_cg")?;
    let r_w = num(vehicle, "R_w")?;
    let (ix, iy, iz) = (
        num(vehicle, "I_Phi_s")?,
        num(vehicle, "I_y_s")?,
        num(vehicle, "I_z")?,
    );
    let (ksf, ksr) = (num(vehicle, "K_sf")?, num(vehicle, "K_sr")?);
    let (kdf, kdr) = (num(vehicle, "K_sdf")?, num(vehicle, "K_sdr")?);
    let steer_max = num(&vehicle["steering"], "max")?;
    let p_dy1 = num(&vehicle["tire"], "p_dy1")?;
    let p_ky1 = num(&vehicle["tire"], "p_ky1")?;
    let t_sb = num(vehicle, "T_sb")?;
    let (length, width) = (num(vehicle, "l")?, num(vehicle, "w")?);
    let g = rollcage::params::STANDARD_GRAVITY;
    let wheelbase = a + b;
    let corner = [0.5 * m * b / wheelbase, 0.5 * m * a / wheelbase];
    let two_pi = 2.0 * std::f64::consts::PI;
    let f = [
        (ksf / corner[0]).sqrt() / two_pi,
        (ksr / corner[1]).sqrt() / two_pi,
    ];
    let zeta = [
        kdf / (2.0 * corner[0] * two_pi * f[0]),
        kdr / (2.0 * corner[1] * two_pi * f[1]),
    ];
    let freq = 0.5 * (f[0] + f[1]);
    let damping = 0.5 * (zeta[0] + zeta[1]);

    let mut p = VehicleParams::sedan();
    let layout = Layout {
        wheelbase,
        track: tf,
        com_behind_front_axle: a,
        com_height: h,
        body_size: Vec3::new(length, width, 1.42),
        ground_clearance: 0.14,
    };
    let omega = two_pi * freq;
    let static_length = p.suspension_rest_length - g / (omega * omega);
    p.mass = m;
    p.inertia_b = rollcage::math::Mat3::diagonal(Vec3::new(ix, iy, iz));
    p.wheel_radius = r_w;
    p.wheel_mounts_b = layout.wheel_mounts_b(r_w, static_length);
    // Rear track differs from the front one.
    p.wheel_mounts_b[2].y = 0.5 * tr;
    p.wheel_mounts_b[3].y = -0.5 * tr;
    p.chassis = layout.chassis();
    p.suspension_frequency_hz = freq;
    p.suspension_damping_ratio = damping;
    p.max_steer_angle = steer_max;
    p.ackermann = 1.0;
    p.tyre_grip = p_dy1;
    let c_s = -p_ky1 / p_dy1;
    p.cornering_constant = c_s * g / (v_ref * v_ref);
    p.drive = DriveLayout::Rear;
    p.drive_force = 0.5 * m * g;
    p.brake_front_share = t_sb;
    p.drag_constant = 0.0;
    p.rolling_resistance = 0.0;
    p.validate().map_err(|e| e.to_string())?;
    Ok(Mapping {
        params: p,
        surface_friction: 1.0,
        st_stiffness_per_load: -p_ky1,
        v_ref,
        frequency_fr: f,
        damping_fr: zeta,
    })
}

/// The mapping as JSON for the report.
pub fn mapping_json(map: &Mapping) -> Value {
    let p = &map.params;
    json!({
        "mass_kg": p.mass,
        "wheelbase_m": p.wheelbase(),
        "front_track_m": p.track(),
        "rear_track_m": p.wheel_mounts_b[2].y - p.wheel_mounts_b[3].y,
        "com_behind_front_axle_m": p.wheel_mounts_b[0].x,
        "inertia_diag_kgm2": [p.inertia_b.rows[0][0], p.inertia_b.rows[1][1], p.inertia_b.rows[2][2]],
        "wheel_radius_m": p.wheel_radius,
        "suspension_frequency_hz": p.suspension_frequency_hz,
        "suspension_damping_ratio": p.suspension_damping_ratio,
        "frequency_front_rear_hz": map.frequency_fr,
        "damping_front_rear": map.damping_fr,
        "max_steer_angle_rad": p.max_steer_angle,
        "tyre_grip": p.tyre_grip,
        "surface_friction": map.surface_friction,
        "cornering_constant_per_m": p.cornering_constant,
        "v_ref_mps": map.v_ref,
        "st_stiffness_per_load_per_rad": map.st_stiffness_per_load,
        "brake_front_share": p.brake_front_share,
        "drive": "rear",
    })
}

/// One manoeuvre of the input JSON.
#[derive(Clone, Debug, PartialEq)]
pub enum Manoeuvre {
    /// Straight at `v0`, the front wheels' angle rising at `steer_rate` (rad/s) from 0,
    /// no throttle (CommonRoad's `cornering_left(v_delta, 0)`).
    SteerRamp {
        /// Initial speed (m/s).
        v0: f64,
        /// Steering rate (rad/s).
        steer_rate: f64,
        /// Length (s).
        duration: f64,
    },
    /// Fixed front wheel angle `delta` (rad) from the start, speed held at `v0`.
    Circle {
        /// Speed (m/s).
        v0: f64,
        /// Front wheel angle (rad).
        delta: f64,
        /// Length (s).
        duration: f64,
    },
    /// Straight braking from `v0` at `decel` (m/s^2, > 0).
    Braking {
        /// Initial speed (m/s).
        v0: f64,
        /// Deceleration asked for (m/s^2).
        decel: f64,
        /// Length (s).
        duration: f64,
    },
}

impl Manoeuvre {
    /// Parses one entry of the `manoeuvres` list.
    pub fn from_json(v: &Value) -> Result<Manoeuvre, String> {
        let kind = v.get("kind").and_then(Value::as_str).unwrap_or("");
        let duration = num(v, "duration")?;
        let v0 = num(v, "v0")?;
        match kind {
            "steer_ramp" => Ok(Manoeuvre::SteerRamp {
                v0,
                steer_rate: num(v, "steer_rate")?,
                duration,
            }),
            "circle" => Ok(Manoeuvre::Circle {
                v0,
                delta: num(v, "delta")?,
                duration,
            }),
            "braking" => Ok(Manoeuvre::Braking {
                v0,
                decel: num(v, "decel")?,
                duration,
            }),
            other => Err(format!("unknown manoeuvre kind `{other}`")),
        }
    }
}

/// Columns of every trajectory: time, CoM position, yaw, yaw rate, roll, body slip
/// angle, speed and the front wheel angle of the virtual centre wheel.
pub const COLUMNS: [&str; 10] = [
    "t_s",
    "x_m",
    "y_m",
    "yaw_rad",
    "yaw_rate_radps",
    "roll_rad",
    "pitch_rad",
    "beta_rad",
    "speed_mps",
    "delta_rad",
];

/// Runs one manoeuvre with the mapped parameters and `variant`'s readings; the car
/// starts settled at the origin facing +x with its CoM there, at time 0.
pub fn run(map: &Mapping, variant: Variant, name: &str, m: &Manoeuvre) -> Series {
    let mut p = map.params.clone();
    p.readings = variant.readings();
    let terrain = Terrain::flat()
        .with_surface(Surface {
            name: "commonroad",
            friction: map.surface_friction,
        })
        .expect("the mapping's Kf is in [0, 1]");
    let g = p.gravity_w.length();
    let (v0, duration) = match *m {
        Manoeuvre::SteerRamp { v0, duration, .. }
        | Manoeuvre::Circle { v0, duration, .. }
        | Manoeuvre::Braking { v0, duration, .. } => (v0, duration),
    };
    if let Manoeuvre::Braking { decel, .. } = *m {
        // Full pedal gives exactly the asked deceleration while the tyres have grip.
        p.brake_force = decel * p.mass;
    }
    let mut car = Vehicle::new(p.clone()).expect("mapped parameters validate");
    car.place_on_ground(&terrain, 0.0, 0.0, 0.0, 0.0);
    car.step_n(&terrain, DT, (3.0 / DT) as u32)
        .expect("valid step");
    car.state.position_w.x = 0.0;
    car.state.position_w.y = 0.0;
    car.state.velocity_w = Vec3::new(v0, 0.0, 0.0);
    car.state.time = 0.0;
    let mut series = Series::new(format!("{name}.{}", variant.name()), &COLUMNS);
    let every = (1.0 / (RECORD_HZ * DT)).round() as usize;
    let steps = (duration / DT).round() as usize;
    let record = |car: &Vehicle, delta: f64, series: &mut Series| {
        let s = &car.state;
        let (yaw, pitch, roll) = s.yaw_pitch_roll();
        let vb = s.velocity_b();
        series.push(vec![
            s.time,
            s.position_w.x,
            s.position_w.y,
            yaw,
            s.angular_velocity_b().z,
            roll,
            pitch,
            vb.y.atan2(vb.x.max(1e-9)),
            Vec3::new(vb.x, vb.y, 0.0).length(),
            delta,
        ]);
    };
    record(&car, 0.0, &mut series);
    for k in 0..steps {
        let t = car.state.time;
        let (delta, controls) = match *m {
            Manoeuvre::SteerRamp { steer_rate, .. } => {
                // The steer held over this step is the ramp at its midpoint.
                let delta = steer_rate * (t + 0.5 * DT);
                (delta, Controls::default())
            }
            Manoeuvre::Circle { delta, .. } => {
                let err = v0 - car.state.forward_speed();
                let throttle = (2.0 * err * p.mass / (p.tyre_grip * p.drive_force)).clamp(0.0, 1.0);
                (
                    delta,
                    Controls {
                        throttle,
                        ..Controls::default()
                    },
                )
            }
            Manoeuvre::Braking { .. } => (
                0.0,
                Controls {
                    brake: 1.0,
                    ..Controls::default()
                },
            ),
        };
        let steer = (delta / p.max_steer_angle).clamp(-1.0, 1.0);
        car.set_controls(Controls { steer, ..controls })
            .expect("finite controls");
        car.step(&terrain, DT).expect("valid step");
        if (k + 1) % every == 0 {
            record(&car, steer * p.max_steer_angle, &mut series);
        }
    }
    let _ = g;
    series
}
