//! Running a prepared scenario: step every vehicle, record telemetry at the chosen rate,
//! and summarise what each vehicle did.

use std::io::Write;

use std::sync::Arc;

use rollcage::{
    Batch, Controls, Terrain, Vehicle, VehicleModel, VehicleParams, VehicleState, WheelState,
    WHEEL_COUNT,
};
use serde::Serialize;

use crate::driver::Driver;
use crate::Prepared;

/// One telemetry row: the state after a step and the controls that drove it. The row at
/// t = 0 is the spawn state with the wheel outputs and controls of the first step, which
/// the step works out on that state.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Simulated time (s).
    pub t: f64,
    /// The vehicle's state.
    pub state: VehicleState,
    /// Controls applied during the step that ended here; in the row at t = 0, those of
    /// the first step, whose wheel outputs that row shows.
    pub controls: Controls,
}

impl Sample {
    /// Completes the row at t = 0 (the spawn state) with what the first step, `first`
    /// under controls `c`, worked out on that state. A step computes its wheel outputs
    /// (contact, load, compression, suspension length, slip, tyre force, friction use,
    /// steering angle) and chassis contacts from the state it starts from, so these are
    /// the spawn pose's own; before, the row showed the spawn state's empty outputs: a car
    /// resting on its wheels read as airborne, with no load. Pose, velocities, wheel spin
    /// and time stay the spawn state's, so nothing about the trajectory changes.
    fn take_first_step_outputs(&mut self, first: &VehicleState, c: &Controls) {
        let s = &mut self.state;
        for (w, f) in s.wheels.iter_mut().zip(&first.wheels) {
            // Every output of the first step; the spin is the spawn state's.
            *w = WheelState {
                spin_angle: w.spin_angle,
                spin_rate: w.spin_rate,
                ..*f
            };
        }
        s.chassis_contacts = first.chassis_contacts;
        self.controls = *c;
    }
}

/// What one vehicle did over the run. Angles in degrees, distances in metres, speeds
/// in m/s.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Summary {
    /// The vehicle's label.
    pub name: String,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Path length of the centre of mass (m).
    pub distance_m: f64,
    /// Straight-line distance from start to end position (m).
    pub displacement_m: f64,
    /// Straight-line distance between the positions at half time and at the end (m):
    /// how far a parked car crept once it had settled.
    pub last_half_displacement_m: f64,
    /// Highest speed (m/s).
    pub max_speed_mps: f64,
    /// Speed at the end (m/s).
    pub final_speed_mps: f64,
    /// Largest |roll| (deg), Z-Y'-X'' angles of ISO 8855.
    pub max_roll_deg: f64,
    /// Largest |pitch| (deg).
    pub max_pitch_deg: f64,
    /// Largest angle between the body's up axis and the world's up (deg).
    pub max_tilt_deg: f64,
    /// Whether the tilt ever passed 90 degrees (on its side or further).
    pub rolled_over: bool,
    /// Total time with no wheel and no body point touching the ground (s).
    pub airborne_s: f64,
    /// Longest single flight (s).
    pub longest_airborne_s: f64,
    /// Largest lateral acceleration estimate |yaw rate * horizontal speed| with all four
    /// wheels on the ground (in g).
    pub max_lateral_accel_g: f64,
    /// Speed when the brake first went past half (m/s), if it did while moving.
    pub brake_speed_mps: Option<f64>,
    /// Path length from that moment until the speed first fell below 0.1 m/s (m); none if
    /// the car did not brake or did not stop.
    pub stopping_distance_m: Option<f64>,
    /// Time from brake onset to stop (s).
    pub stopping_time_s: Option<f64>,
}

/// One vehicle's telemetry and summary.
#[derive(Clone, Debug)]
pub struct VehicleRun {
    /// Label.
    pub name: String,
    /// Rows at the recording rate, the first at t = 0.
    pub samples: Vec<Sample>,
    /// Summary.
    pub summary: Summary,
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Per vehicle, in file order.
    pub vehicles: Vec<VehicleRun>,
}

/// A run that had to stop.
#[derive(Clone, Debug, PartialEq)]
pub struct RunError(pub String);

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RunError {}

/// Runs every vehicle of `p` for the scenario's duration. `progress(done, total)` is
/// called now and then with steps done and steps in all (over all vehicles).
pub fn run(p: &Prepared, progress: &mut dyn FnMut(u64, u64)) -> Result<RunResult, RunError> {
    run_inner(p, progress, None)
}

/// As [`run`], and also records a [`crate::replay::Replay`]: the terrain, each
/// vehicle's parameters and initial state, the controls its driver applied at every
/// step and the hash of its final state, from which [`crate::replay::play`] reproduces
/// the run bit for bit.
pub fn run_recorded(
    p: &Prepared,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<(RunResult, crate::replay::Replay), RunError> {
    let mut rec = Vec::new();
    let result = run_inner(p, progress, Some(&mut rec))?;
    let replay = crate::replay::Replay {
        scenario: p.scenario.name.clone(),
        dt: p.scenario.dt,
        steps: p.steps,
        record_every: p.record_every,
        terrain: p.terrain.clone(),
        vehicles: rec,
        vehicle_contact: p.scenario.vehicle_contact,
    };
    Ok((result, replay))
}

/// Vehicle `pv` placed where the scenario starts it, at its initial speed.
fn initial_state(
    pv: &crate::assemble::PreparedVehicle,
    terrain: &Terrain,
) -> Result<Vehicle, RunError> {
    let mut car = Vehicle::new(pv.params.clone())
        .map_err(|e| RunError(format!("vehicle {}: {e}", pv.name)))?;
    let [x, y, yaw, lift] = pv.start;
    // The core tilts the spawn to the ground normal and sets the ride height.
    car.place_on_ground(terrain, x, y, yaw, lift);
    car.state.velocity_w = car.state.heading_w() * pv.speed;
    for w in &mut car.state.wheels {
        w.spin_rate = pv.speed / pv.params.wheel_radius;
    }
    Ok(car)
}

/// The run of a scenario with vehicle contact on: every vehicle steps together.
fn run_lockstep(
    p: &Prepared,
    progress: &mut dyn FnMut(u64, u64),
    record: Option<&mut Vec<crate::replay::ReplayVehicle>>,
) -> Result<RunResult, RunError> {
    let total = p.steps * p.vehicles.len() as u64;
    let mut cars = Vec::new();
    let mut drivers = Vec::new();
    for pv in &p.vehicles {
        let car = initial_state(pv, &p.terrain)?;
        cars.push(LockstepCar {
            name: &pv.name,
            params: &pv.params,
            initial: car.state,
        });
        drivers.push(Driver::new(
            pv.driver.clone(),
            pv.start[0],
            pv.start[1],
            pv.start[2],
        ));
    }
    let mut logs = vec![Vec::new(); cars.len()];
    let logging = record.is_some();
    let steps = Steps {
        name: "",
        terrain: &p.terrain,
        dt: p.scenario.dt,
        steps: p.steps,
        record_every: p.record_every,
    };
    let mut done = 0;
    let (vehicles, finals) = steps.lockstep(
        &cars,
        &mut |i, _, t, s| Ok(drivers[i].controls(t, &p.vehicles[i].params, s)),
        &mut |i, c| {
            if logging {
                logs[i].push(*c)
            }
        },
        &mut |n| {
            done += n;
            progress(done, total);
        },
    )?;
    if let Some(rec) = record {
        for ((car, controls), last) in cars.iter().zip(logs).zip(&finals) {
            rec.push(crate::replay::ReplayVehicle {
                name: car.name.to_string(),
                params: car.params.clone(),
                initial: car.initial,
                controls,
                final_hash: last.bit_hash(),
            });
        }
    }
    progress(total, total);
    Ok(RunResult { vehicles })
}

/// The controls of car `i` at step `k` (time `t`, s) from its state, for
/// [`Steps::lockstep`].
pub(crate) type LockstepControls<'a> =
    dyn FnMut(usize, u64, f64, &VehicleState) -> Result<Controls, RunError> + 'a;

/// One vehicle of [`Steps::lockstep`].
pub(crate) struct LockstepCar<'a> {
    pub name: &'a str,
    pub params: &'a VehicleParams,
    pub initial: VehicleState,
}

fn run_inner(
    p: &Prepared,
    progress: &mut dyn FnMut(u64, u64),
    mut record: Option<&mut Vec<crate::replay::ReplayVehicle>>,
) -> Result<RunResult, RunError> {
    if p.scenario.vehicle_contact {
        return run_lockstep(p, progress, record);
    }
    let dt = p.scenario.dt;
    let total = p.steps * p.vehicles.len() as u64;
    let mut done = 0;
    let mut vehicles = Vec::new();
    for pv in &p.vehicles {
        let mut car = initial_state(pv, &p.terrain)?;
        let [x, y, yaw, _] = pv.start;
        let initial = car.state;
        let mut driver = Driver::new(pv.driver.clone(), x, y, yaw);
        let mut log = Vec::new();
        let logging = record.is_some();
        let steps = Steps {
            name: &pv.name,
            terrain: &p.terrain,
            dt,
            steps: p.steps,
            record_every: p.record_every,
        };
        let vr = steps.drive(
            &mut car,
            &mut |t, s| {
                let c = driver.controls(t, &pv.params, s);
                Ok(c)
            },
            &mut |c| {
                if logging {
                    log.push(*c)
                }
            },
            &mut |n| {
                done += n;
                progress(done, total);
            },
        )?;
        if let Some(rec) = record.as_deref_mut() {
            rec.push(crate::replay::ReplayVehicle {
                name: pv.name.clone(),
                params: pv.params.clone(),
                initial,
                controls: log,
                final_hash: car.state.bit_hash(),
            });
        }
        vehicles.push(vr);
    }
    progress(total, total);
    Ok(RunResult { vehicles })
}

/// The stepping loop shared by [`run`] and [`crate::replay::play`].
pub(crate) struct Steps<'a> {
    pub name: &'a str,
    pub terrain: &'a rollcage::Terrain,
    pub dt: f64,
    pub steps: u64,
    pub record_every: u64,
}

impl Steps<'_> {
    /// Steps `car` `self.steps` times under `controls(t, state)`, calling `applied` with
    /// the validated controls of each step and `progress` with steps done now and then.
    pub fn drive(
        &self,
        car: &mut Vehicle,
        controls: &mut dyn FnMut(f64, &VehicleState) -> Result<Controls, RunError>,
        applied: &mut dyn FnMut(&Controls),
        progress: &mut dyn FnMut(u64),
    ) -> Result<VehicleRun, RunError> {
        let (name, dt) = (self.name, self.dt);
        let mut track = Track::new(&car.state);
        for k in 0..self.steps {
            let t = k as f64 * dt;
            let c = controls(t, &car.state)?;
            car.set_controls(c)
                .map_err(|e| RunError(format!("vehicle {name}: driver gave {e}")))?;
            applied(&car.controls());
            car.step(self.terrain, dt)
                .map_err(|e| RunError(format!("vehicle {name}: {e}")))?;
            track.after_step(self, name, k, &car.state, &car.controls())?;
            if (k + 1) % 2048 == 0 {
                progress(2048);
            }
        }
        progress(self.steps % 2048);
        Ok(track.finish(self, name, &car.state))
    }

    /// Steps `cars` together, `self.steps` times, in one batch with vehicle contact on,
    /// each under `controls(i, k, t, state)` at step `k` (time `t`); calls `applied(i, c)` with each car's
    /// validated controls of each step and `progress` with car-steps done now and then.
    /// Returns each car's run and final state.
    pub fn lockstep(
        &self,
        cars: &[LockstepCar<'_>],
        controls: &mut LockstepControls<'_>,
        applied: &mut dyn FnMut(usize, &Controls),
        progress: &mut dyn FnMut(u64),
    ) -> Result<(Vec<VehicleRun>, Vec<VehicleState>), RunError> {
        let dt = self.dt;
        let internal = |e: rollcage::BatchError| RunError(format!("batch: {e}"));
        let mut batch = Batch::new(Arc::new(self.terrain.clone()));
        let mut ids = Vec::with_capacity(cars.len());
        for car in cars {
            let model = VehicleModel::new(car.params.clone())
                .map_err(|e| RunError(format!("vehicle {}: {e}", car.name)))?;
            let m = batch.add_model(model).map_err(internal)?;
            ids.push(batch.add(m, car.initial).map_err(internal)?);
        }
        batch.set_vehicle_contact(true);
        let mut tracks: Vec<Track> = cars.iter().map(|c| Track::new(&c.initial)).collect();
        let mut now = vec![Controls::default(); cars.len()];
        let mut pending = 0;
        for k in 0..self.steps {
            let t = k as f64 * dt;
            for (i, &id) in ids.iter().enumerate() {
                let s = batch.state(id).map_err(internal)?;
                let c = controls(i, k, t, &s)?
                    .validated()
                    .map_err(|e| RunError(format!("vehicle {}: driver gave {e}", cars[i].name)))?;
                batch.set_controls(id, c).map_err(internal)?;
                applied(i, &c);
                now[i] = c;
            }
            batch
                .step(dt, 1)
                .map_err(|e| RunError(format!("vehicles: {e}")))?;
            for (i, &id) in ids.iter().enumerate() {
                let s = batch.state(id).map_err(internal)?;
                tracks[i].after_step(self, cars[i].name, k, &s, &now[i])?;
            }
            pending += cars.len() as u64;
            if pending >= 2048 {
                progress(pending);
                pending = 0;
            }
        }
        progress(pending);
        let mut runs = Vec::with_capacity(cars.len());
        let mut finals = Vec::with_capacity(cars.len());
        for ((car, track), &id) in cars.iter().zip(tracks).zip(&ids) {
            let state = batch.state(id).map_err(internal)?;
            runs.push(track.finish(self, car.name, &state));
            finals.push(state);
        }
        Ok((runs, finals))
    }
}

/// One vehicle's telemetry rows and running summary while [`Steps`] steps it.
struct Track {
    samples: Vec<Sample>,
    acc: Accumulator,
}

impl Track {
    /// The row at t = 0 of a vehicle starting in `initial`.
    fn new(initial: &VehicleState) -> Track {
        Track {
            samples: vec![Sample {
                t: 0.0,
                state: *initial,
                controls: Controls::default(),
            }],
            acc: Accumulator::new(initial),
        }
    }

    /// Takes in state `s` after step `k` (from 0) under controls `c`: the summary, the
    /// half-time position and, every `record_every` steps, a row. A state that is not
    /// finite stops the run.
    fn after_step(
        &mut self,
        steps: &Steps<'_>,
        name: &str,
        k: u64,
        s: &VehicleState,
        c: &Controls,
    ) -> Result<(), RunError> {
        let dt = steps.dt;
        if !s.is_finite() {
            return Err(RunError(format!(
                "vehicle {name}: the state stopped being finite at t = {:.3} s",
                k as f64 * dt + dt
            )));
        }
        if k == 0 {
            self.samples[0].take_first_step_outputs(s, c);
        }
        self.acc.add(s, c, dt);
        if k + 1 == steps.steps / 2 {
            self.acc.half_position = s.position_w;
        }
        if (k + 1) % steps.record_every.max(1) == 0 {
            self.samples.push(Sample {
                t: (k + 1) as f64 * dt,
                state: *s,
                controls: *c,
            });
        }
        Ok(())
    }

    /// The run of vehicle `name`, which ended in `last`.
    fn finish(self, steps: &Steps<'_>, name: &str, last: &VehicleState) -> VehicleRun {
        VehicleRun {
            name: name.to_string(),
            samples: self.samples,
            summary: self.acc.finish(name, last, steps.steps as f64 * steps.dt),
        }
    }
}

struct Accumulator {
    start: rollcage::Vec3,
    prev: rollcage::Vec3,
    half_position: rollcage::Vec3,
    distance: f64,
    max_speed: f64,
    max_roll: f64,
    max_pitch: f64,
    max_tilt: f64,
    airborne: f64,
    flight: f64,
    longest_flight: f64,
    max_lat: f64,
    brake_speed: Option<f64>,
    brake_distance: f64,
    brake_time: f64,
    stopped: Option<(f64, f64)>,
}

impl Accumulator {
    fn new(s: &VehicleState) -> Accumulator {
        Accumulator {
            start: s.position_w,
            prev: s.position_w,
            half_position: s.position_w,
            distance: 0.0,
            max_speed: s.speed(),
            max_roll: 0.0,
            max_pitch: 0.0,
            max_tilt: 0.0,
            airborne: 0.0,
            flight: 0.0,
            longest_flight: 0.0,
            max_lat: 0.0,
            brake_speed: None,
            brake_distance: 0.0,
            brake_time: 0.0,
            stopped: None,
        }
    }

    fn add(&mut self, s: &VehicleState, c: &Controls, dt: f64) {
        let step = (s.position_w - self.prev).length();
        self.prev = s.position_w;
        self.distance += step;
        let speed = s.speed();
        self.max_speed = self.max_speed.max(speed);
        let (_, pitch, roll) = s.yaw_pitch_roll();
        self.max_roll = self.max_roll.max(roll.abs().to_degrees());
        self.max_pitch = self.max_pitch.max(pitch.abs().to_degrees());
        self.max_tilt = self.max_tilt.max(s.tilt().to_degrees());
        if s.airborne() {
            self.airborne += dt;
            self.flight += dt;
            self.longest_flight = self.longest_flight.max(self.flight);
        } else {
            self.flight = 0.0;
        }
        if s.wheels.iter().all(|w| w.in_contact) {
            let v_h = s.velocity_w.x.hypot(s.velocity_w.y);
            let g = 9.80665;
            self.max_lat = self.max_lat.max((s.angular_velocity_w.z * v_h).abs() / g);
        }
        match (self.brake_speed, self.stopped) {
            (None, _) if c.brake >= 0.5 && speed > 0.5 => {
                // The step that just ended is the first braked one.
                self.brake_speed = Some(speed);
                self.brake_distance = step;
                self.brake_time = dt;
            }
            (Some(_), None) => {
                self.brake_distance += step;
                self.brake_time += dt;
                if speed < 0.1 {
                    self.stopped = Some((self.brake_distance, self.brake_time));
                }
            }
            _ => {}
        }
    }

    fn finish(&self, name: &str, s: &VehicleState, duration: f64) -> Summary {
        Summary {
            name: name.to_string(),
            duration_s: duration,
            distance_m: self.distance,
            displacement_m: (s.position_w - self.start).length(),
            last_half_displacement_m: (s.position_w - self.half_position).length(),
            max_speed_mps: self.max_speed,
            final_speed_mps: s.speed(),
            max_roll_deg: self.max_roll,
            max_pitch_deg: self.max_pitch,
            max_tilt_deg: self.max_tilt,
            rolled_over: self.max_tilt > 90.0,
            airborne_s: self.airborne,
            longest_airborne_s: self.longest_flight,
            max_lateral_accel_g: self.max_lat,
            brake_speed_mps: self.brake_speed,
            stopping_distance_m: self.stopped.map(|s| s.0),
            stopping_time_s: self.stopped.map(|s| s.1),
        }
    }
}

/// Telemetry columns: (name, unit, meaning). `{w}` stands for each wheel's prefix
/// `fl`, `fr`, `rl`, `rr` (front left, front right, rear left, rear right).
pub const COLUMNS: &[(&str, &str, &str)] = &[
    ("vehicle", "-", "vehicle label"),
    ("t_s", "s", "simulated time"),
    ("x_m", "m", "centre of mass x, world"),
    ("y_m", "m", "centre of mass y, world"),
    ("z_m", "m", "centre of mass z, world (up)"),
    ("qx", "-", "orientation quaternion x (body to world)"),
    ("qy", "-", "orientation quaternion y"),
    ("qz", "-", "orientation quaternion z"),
    ("qw", "-", "orientation quaternion w"),
    ("vx_mps", "m/s", "velocity x, world"),
    ("vy_mps", "m/s", "velocity y, world"),
    ("vz_mps", "m/s", "velocity z, world"),
    ("wx_radps", "rad/s", "angular velocity x, world"),
    ("wy_radps", "rad/s", "angular velocity y, world"),
    (
        "wz_radps",
        "rad/s",
        "angular velocity z, world (positive turns left)",
    ),
    ("speed_mps", "m/s", "|velocity|"),
    (
        "forward_speed_mps",
        "m/s",
        "velocity along the body's forward axis",
    ),
    ("yaw_deg", "deg", "yaw, ISO 8855 Z-Y'-X'', positive left"),
    ("pitch_deg", "deg", "pitch, positive nose down"),
    ("roll_deg", "deg", "roll, positive right side down"),
    (
        "tilt_deg",
        "deg",
        "angle of the body's up axis from world up",
    ),
    (
        "airborne",
        "0/1",
        "1 when no wheel and no body point touches the ground",
    ),
    (
        "chassis_contacts",
        "count",
        "body points touching the ground",
    ),
    ("{w}_contact", "0/1", "1 when the wheel touches the ground"),
    ("{w}_load_N", "N", "normal load (contact force of eq. (1))"),
    ("{w}_compression_m", "m", "spring compression d"),
    (
        "{w}_suspension_m",
        "m",
        "mount-to-wheel-centre length (travel state)",
    ),
    (
        "{w}_slip_deg",
        "deg",
        "slip angle, positive when the contact moves to the tyre's left",
    ),
    (
        "{w}_spin_radps",
        "rad/s",
        "wheel spin rate, positive rolls forward",
    ),
    (
        "{w}_friction_used",
        "-",
        "|tyre force| / (mu load), in [0, 1]",
    ),
    ("throttle", "-", "throttle [0, 1]"),
    ("brake", "-", "brake [0, 1]"),
    ("steer", "-", "steer [-1, 1], positive left"),
    ("handbrake", "-", "handbrake [0, 1]"),
    ("reverse", "0/1", "reverse gear"),
];

const WHEEL_PREFIXES: [&str; WHEEL_COUNT] = ["fl", "fr", "rl", "rr"];

/// The CSV header: [`COLUMNS`] with the wheel templates expanded.
pub fn csv_header() -> Vec<String> {
    let mut out = Vec::new();
    let mut wheel_cols = Vec::new();
    for (name, _, _) in COLUMNS {
        if name.starts_with("{w}") {
            wheel_cols.push(*name);
            continue;
        }
        if !wheel_cols.is_empty() {
            for w in WHEEL_PREFIXES {
                for c in &wheel_cols {
                    out.push(c.replace("{w}", w));
                }
            }
            wheel_cols.clear();
        }
        out.push(name.to_string());
    }
    out
}

/// Writes every vehicle's samples as CSV (one header line, then one line per sample,
/// vehicles one after the other).
pub fn write_csv(result: &RunResult, w: &mut dyn Write) -> std::io::Result<()> {
    writeln!(w, "{}", csv_header().join(","))?;
    let b = |x: bool| if x { "1" } else { "0" };
    for v in &result.vehicles {
        let name: String = v
            .name
            .chars()
            .map(|c| {
                if c == ',' || c == '"' || c.is_control() {
                    '_'
                } else {
                    c
                }
            })
            .collect();
        for s in &v.samples {
            let st = &s.state;
            let q = st.rotation_wb;
            let (yaw, pitch, roll) = st.yaw_pitch_roll();
            write!(
                w,
                "{name},{:.5},{:.5},{:.5},{:.5},{:.7},{:.7},{:.7},{:.7},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.4},{:.4},{:.4},{:.4},{},{}",
                s.t,
                st.position_w.x,
                st.position_w.y,
                st.position_w.z,
                q.x,
                q.y,
                q.z,
                q.w,
                st.velocity_w.x,
                st.velocity_w.y,
                st.velocity_w.z,
                st.angular_velocity_w.x,
                st.angular_velocity_w.y,
                st.angular_velocity_w.z,
                st.speed(),
                st.forward_speed(),
                yaw.to_degrees(),
                pitch.to_degrees(),
                roll.to_degrees(),
                st.tilt().to_degrees(),
                b(st.airborne()),
                st.chassis_contacts,
            )?;
            for wh in &st.wheels {
                write!(
                    w,
                    ",{},{:.2},{:.5},{:.5},{:.4},{:.4},{:.4}",
                    b(wh.in_contact),
                    wh.load,
                    wh.compression,
                    wh.suspension_length,
                    wh.slip_angle.to_degrees(),
                    wh.spin_rate,
                    wh.friction_used
                )?;
            }
            let c = &s.controls;
            writeln!(
                w,
                ",{:.4},{:.4},{:.4},{:.4},{}",
                c.throttle,
                c.brake,
                c.steer,
                c.handbrake,
                b(c.reverse)
            )?;
        }
    }
    Ok(())
}
