//! One step of one vehicle, as its stages in order: ground under each wheel (R1) ->
//! suspension contact (eq. (1)-(2)) -> tyre forces (eq. (3)-(10), R4-R6, limited by R5)
//! -> gravity and air (eq. (11)-(12)) -> chassis contact (R8) -> integrate -> wheel spin.
//! The batch steps many vehicles through exactly this function.

use crate::anti_roll::anti_roll_bar_loads;
use crate::body_forces::{air_drag, gravity_force};
use crate::chassis_contact::add_chassis_contact;
use crate::controls::{ControlError, Controls};
use crate::integrator::integrate;
use crate::math::Vec3;
use crate::model::VehicleModel;
use crate::params::{DampingVelocityReading, GroundPlaneReading, BUMP_STOP_DEPTH, WHEEL_COUNT};
use crate::rigid_body::{BodyFrame, Wrench};
use crate::state::VehicleState;
use crate::suspension::{
    cast_wheel, cast_wheel_disc, cast_wheel_on_plane, contact_force, three_contact_plane,
    WheelGround,
};
use crate::terrain::{wheel_disc_load_share, Terrain};
use crate::tyre::{
    bounded, brake_force, brake_force_literal, cornering_force, friction_circle, propulsion_force,
    road_wheel_angles, rolling_resistance, slip_angle, slope_friction, TyreFrame,
};

/// Largest accepted step (s). Default parameters are stable up to 1/60 s
/// (docs/tuning.md); steps up to this bound run but may be inaccurate.
pub const MAX_TIME_STEP: f64 = 0.05;

/// Smallest accepted step (s): one microsecond. The step's no-reversal bounds (R5) and
/// contact stops divide momenta by `dt`; with steps far below this (the random C ABI
/// test found 2.2e-308 s) they overflow to infinity and the state turns to NaN.
pub const MIN_TIME_STEP: f64 = 1e-6;

/// Why a step was refused. The state is left unchanged.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// `dt` is not finite, or outside [[`MIN_TIME_STEP`], [`MAX_TIME_STEP`]].
    BadTimeStep(f64),
    /// A control is NaN.
    Control(ControlError),
}

impl core::fmt::Display for StepError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StepError::BadTimeStep(dt) => write!(
                f,
                "time step {dt} s must be finite, >= {MIN_TIME_STEP} s and <= {MAX_TIME_STEP} s"
            ),
            StepError::Control(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for StepError {}

impl From<ControlError> for StepError {
    fn from(e: ControlError) -> Self {
        StepError::Control(e)
    }
}

/// Checks a time step.
pub fn check_time_step(dt: f64) -> Result<(), StepError> {
    if (MIN_TIME_STEP..=MAX_TIME_STEP).contains(&dt) {
        Ok(())
    } else {
        Err(StepError::BadTimeStep(dt))
    }
}

impl VehicleModel {
    /// Advances `state` by `dt` seconds on `terrain` under `controls` (validated and
    /// clamped here; NaN is an error and leaves the state untouched).
    pub fn step(
        &self,
        terrain: &Terrain,
        state: &mut VehicleState,
        controls: &Controls,
        dt: f64,
    ) -> Result<(), StepError> {
        check_time_step(dt)?;
        let c = controls.validated()?;
        step_n_unchecked(self, terrain, state, &c, dt, 1);
        Ok(())
    }
}

/// What stage 2 found at one wheel.
#[derive(Clone, Copy, Debug)]
struct Contact {
    ground: WheelGround,
    /// Velocity of the ground point as a point of the body (m/s, world), at the start
    /// of the step: stages 2, 3 and 7 all read it.
    velocity: Vec3,
    compression: f64,
    load: f64,
}

/// Stage 2's anti-roll bars: each axle's loads from its wheels' suspension loads and
/// compressions ([`anti_roll_bar_loads`]), before the ground takes them.
#[cold]
fn add_anti_roll_bars(model: &VehicleModel, contacts: &mut [Option<Contact>; WHEEL_COUNT]) {
    for (axle, &stiffness) in model.anti_roll.iter().enumerate() {
        if stiffness == 0.0 {
            continue;
        }
        let (l, r) = (2 * axle, 2 * axle + 1);
        let loads = anti_roll_bar_loads(
            stiffness,
            [model.spring[l], model.spring[r]],
            [
                contacts[l].map(|c| c.compression),
                contacts[r].map(|c| c.compression),
            ],
            [
                contacts[l].map_or(0.0, |c| c.load),
                contacts[r].map_or(0.0, |c| c.load),
            ],
        );
        for (c, load) in contacts[l..=r].iter_mut().zip(loads) {
            if let Some(c) = c {
                c.load = load;
            }
        }
    }
}

/// Stage 1: the ground under each wheel, by reading R1.
fn ground_under_wheels(
    model: &VehicleModel,
    terrain: &Terrain,
    body: &BodyFrame,
    down: Vec3,
    headings: &[Vec3; WHEEL_COUNT],
) -> [Option<WheelGround>; WHEEL_COUNT] {
    let p = model.params();
    let mounts: [Vec3; WHEEL_COUNT] =
        core::array::from_fn(|i| body.point_to_world(p.wheel_mounts_b[i]));
    if p.readings.ground_plane == GroundPlaneReading::WheelDisc {
        return core::array::from_fn(|i| {
            cast_wheel_disc(
                terrain,
                mounts[i],
                down,
                headings[i],
                p.wheel_radius,
                model.cast_length,
            )
        });
    }
    if p.readings.ground_plane == GroundPlaneReading::ThreeContactPlane {
        let samples = mounts.map(|m| terrain.sample(m.x, m.y));
        if let [Some(fl), _, Some(rl), Some(rr)] = samples {
            let at = |m: Vec3, h: f64| Vec3::new(m.x, m.y, h);
            if let Some(plane) = three_contact_plane(
                at(mounts[0], fl.height),
                at(mounts[2], rl.height),
                at(mounts[3], rr.height),
            ) {
                return core::array::from_fn(|i| {
                    let friction = samples[i].map_or(fl.friction, |s| s.friction);
                    cast_wheel_on_plane(&plane, friction, mounts[i], down, model.cast_length)
                });
            }
        }
    }
    mounts.map(|m| cast_wheel(terrain, m, down, model.cast_length))
}

/// The road-wheel angles of the front wheels for one set of controls, and the cosine
/// and sine of each: fixed while the controls are, so taken once for the `n` steps of
/// [`step_n_unchecked`] instead of once per step (the same values either way).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Steering {
    /// Road-wheel angle of FL and FR (rad, positive = left).
    angles: [f64; 2],
    /// `(cos, sin)` of each angle; unused when the angle is 0.
    cos_sin: [(f64, f64); 2],
}

impl Steering {
    pub(crate) fn new(model: &VehicleModel, controls: &Controls) -> Steering {
        let p = model.params();
        let angles = road_wheel_angles(
            controls.steer * p.max_steer_angle,
            model.wheelbase,
            model.front_offsets[0],
            model.front_offsets[1],
            p.ackermann,
        );
        let cos_sin = angles.map(|a| {
            if a == 0.0 {
                (1.0, 0.0)
            } else {
                let (s, c) = crate::math::sin_cos(a);
                (c, s)
            }
        });
        Steering { angles, cos_sin }
    }
}

/// `n` steps without input checks: `controls` must be validated and `dt` checked. Every
/// face (single vehicle, batch, C ABI, Python) steps through this function or, for a
/// [`crate::Vehicle`], [`step_n_keeping_previous`], which holds the step loop of both.
#[inline]
pub(crate) fn step_n_unchecked(
    model: &VehicleModel,
    terrain: &Terrain,
    state: &mut VehicleState,
    controls: &Controls,
    dt: f64,
    n: u32,
) {
    step_n_keeping_previous(model, terrain, state, controls, dt, n, None);
}

/// [`step_n_unchecked`], and when `previous` is given and `n > 0`, the state before the
/// last of the `n` steps copied into it (what [`crate::Vehicle`] draws from): the same
/// steps, one steering set-up for all of them.
#[inline]
pub(crate) fn step_n_keeping_previous(
    model: &VehicleModel,
    terrain: &Terrain,
    state: &mut VehicleState,
    controls: &Controls,
    dt: f64,
    n: u32,
    previous: Option<&mut VehicleState>,
) {
    if !state.speeds_within_bounds() {
        clamp_speeds(state);
    }
    let steering = Steering::new(model, controls);
    let last = previous.filter(|_| n > 0);
    let plain = if last.is_some() { n - 1 } else { n };
    for _ in 0..plain {
        step_unchecked(model, terrain, state, controls, &steering, dt, None);
    }
    if let Some(previous) = last {
        *previous = *state;
        step_unchecked(model, terrain, state, controls, &steering, dt, None);
    }
}

/// Brings a state that moves or turns faster than the bounds (written into a
/// [`crate::Vehicle`]'s public state by hand: the batch, the snapshots and the faces
/// refuse one) down to [`crate::MAX_LINEAR_SPEED`] and [`crate::MAX_ANGULAR_SPEED`] with
/// the integrator's clamp ([`Vec3::at_most_length`]), so the first step's drag and stops stay
/// finite. States the step itself produces are within the bounds and never come here.
#[cold]
fn clamp_speeds(state: &mut VehicleState) {
    use crate::integrator::{MAX_ANGULAR_SPEED, MAX_LINEAR_SPEED};
    state.velocity_w = state.velocity_w.at_most_length(MAX_LINEAR_SPEED);
    state.angular_velocity_w = state.angular_velocity_w.at_most_length(MAX_ANGULAR_SPEED);
}

/// One step without input checks, with `external` (force and torque about the centre
/// of mass, world) added to the step's own forces after the chassis contact: the
/// contact with other vehicles of a batch (`crate::vehicle_contact`). `steering` must be
/// `Steering::new(model, controls)`, which a batch taking several steps with the same
/// controls works out once. `None` is the step of [`step_n_unchecked`], bit for bit.
#[inline]
pub(crate) fn step_with_external_unchecked(
    model: &VehicleModel,
    terrain: &Terrain,
    state: &mut VehicleState,
    controls: &Controls,
    steering: &Steering,
    dt: f64,
    external: Option<&Wrench>,
) {
    step_unchecked(model, terrain, state, controls, steering, dt, external);
}

/// One step without input checks, with the steering taken from the same controls and
/// `external` (if any) added after the chassis contact.
fn step_unchecked(
    model: &VehicleModel,
    terrain: &Terrain,
    state: &mut VehicleState,
    controls: &Controls,
    steering: &Steering,
    dt: f64,
    external: Option<&Wrench>,
) {
    let p = model.params();
    let rotation = state.rotation_wb.to_mat3();
    let body = BodyFrame {
        position: state.position_w,
        rotation,
        velocity: state.velocity_w,
        angular_velocity: state.angular_velocity_w,
        inv_mass: model.inv_mass,
        inv_inertia: model.inv_inertia_w(&rotation),
    };
    let forward = body.rotate_to_world(Vec3::X);
    let left = body.rotate_to_world(Vec3::Y);
    let down = -body.rotate_to_world(Vec3::Z);
    let friction_limit = p.readings.friction_limit;
    let mut wrench = Wrench::default();
    let steer_of = |i: usize| if i < 2 { steering.angles[i] } else { 0.0 };
    // Each wheel's heading (body forward turned by its road-wheel angle): stages 1 (for
    // a wheel disc's plane), 3 and 7 need it; the rear wheels' angle is 0, whose cosine
    // and sine are exactly 1 and 0.
    let headings: [Vec3; WHEEL_COUNT] = core::array::from_fn(|i| {
        if steer_of(i) == 0.0 {
            forward
        } else {
            let (c, s) = steering.cos_sin[i];
            forward * c + left * s
        }
    });

    // Stage 1: ground under each wheel (R1).
    let grounds = ground_under_wheels(model, terrain, &body, down, &headings);

    // Stage 2: suspension contact, eq. (1)-(2) with R2 and R3.
    let mut contacts: [Option<Contact>; WHEEL_COUNT] = [None; WHEEL_COUNT];
    let mut total_load = 0.0;
    for i in 0..WHEEL_COUNT {
        let Some(ground) = grounds[i] else { continue };
        let compression = model.cast_length - ground.distance;
        if compression <= 0.0 {
            continue;
        }
        // Past the bump stop's own give the wheel cannot move further into the body:
        // deeper ground (a mount inside a ramp, say) is the chassis contact's job.
        let compression = compression.min(p.suspension_travel + BUMP_STOP_DEPTH);
        let velocity = body.point_velocity(ground.point);
        let v_damp = match p.readings.damping_velocity {
            DampingVelocityReading::ContactPoint => velocity,
            DampingVelocityReading::BodyLinear => body.velocity,
        };
        let load = contact_force(
            model.spring[i],
            model.damper[i],
            model.bump_stop[i],
            p.suspension_travel,
            compression,
            v_damp.dot(ground.normal),
        );
        contacts[i] = Some(Contact {
            ground,
            velocity,
            compression,
            load,
        });
    }
    // Anti-roll bars move load across each axle (beyond the paper; none by default).
    if model.anti_roll != [0.0; 2] {
        add_anti_roll_bars(model, &mut contacts);
    }
    for c in contacts.iter_mut().flatten() {
        let (ground, load) = (c.ground, c.load);
        // A mount inside the ground (the cast met it at its origin) pushes only as far as
        // its suspension axis faces the ground: for a car on its side, whose wheels stick
        // out past its box, the axis lies along the ground, and the full bump-stop load
        // switching on and off as a mount dipped in and out rocked the buggy on its side
        // for good once the chassis stops below were taken together. The box carries it.
        let load = if ground.distance == 0.0 {
            load * (-down.dot(ground.normal)).max(0.0)
        } else {
            load
        };
        // A wheel disc's rim contact far round from the axis takes up its load gradually.
        let load = if p.readings.ground_plane == GroundPlaneReading::WheelDisc {
            load * wheel_disc_load_share(-down.dot(ground.normal))
        } else {
            load
        };
        wrench.add_at(ground.normal * load, ground.point, body.position);
        total_load += load;
        c.load = load;
    }
    let touching = contacts
        .iter()
        .filter(|c| c.is_some_and(|c| c.load > 0.0))
        .count();

    // Stage 3: tyre forces, eq. (3)-(10) with R4-R6, bounded by R5.
    // Each wheel's brake capacity (N), and the load on the wheels whose brakes are on:
    // on a slope static friction at the braked wheels holds the whole car, the
    // free-rolling ones none, so a braked wheel's share of the car's weight along the
    // ground is its load over that sum (with all four braked, its share of all).
    let capacities: [f64; WHEEL_COUNT] = core::array::from_fn(|i| {
        controls.brake * model.brake_per_wheel[i]
            + controls.handbrake * model.handbrake_per_wheel[i]
    });
    let mut braked_load = 0.0;
    for (c, &capacity) in contacts.iter().zip(&capacities) {
        if let (Some(c), true) = (c, capacity > 0.0) {
            braked_load += c.load;
        }
    }
    let mut tyre_force = [Vec3::ZERO; WHEEL_COUNT];
    let mut friction_used = [0.0; WHEEL_COUNT];
    let mut slip = [0.0; WHEEL_COUNT];
    let mut locked = [false; WHEEL_COUNT];
    for i in 0..WHEEL_COUNT {
        let Some(c) = contacts[i] else { continue };
        if c.load <= 0.0 {
            continue;
        }
        let n = c.ground.normal;
        let Some(frame) = TyreFrame::from_heading(headings[i], n) else {
            continue;
        };
        let point = c.ground.point;
        let mu = p.tyre_grip * c.ground.friction;
        let grip = mu * c.load;
        let v = c.velocity;
        let v_long = v.dot(frame.rolling);
        let v_lat = v.dot(frame.side);
        slip[i] = slip_angle(v_long, v_lat);
        let share = c.load / total_load;
        let mass_share = p.mass * share;
        // Effective masses for "stop this slip within the step" (R5), shared by the
        // wheels on the ground since they act on one body.
        let per = 1.0 / touching as f64;
        let m_long = body.effective_mass(point, frame.rolling) * per;
        let m_lat = body.effective_mass(point, frame.side) * per;

        // Longitudinal: propulsion (eq. (7)), rolling resistance, brakes.
        let drive = if p.drive.drives(i) {
            propulsion_force(
                mu,
                p.drive_force,
                controls.throttle,
                p.drive.driven_count(),
                controls.reverse,
            )
        } else {
            0.0
        };
        // The no-reversal bound is the numerical half of R5: explicit friction that
        // overshoots zero slip oscillates and, with eq. (5)'s v^2, diverges. It applies
        // to the paper-literal readings too; only the physical half (mu * load) is off.
        let stop_long = m_long * v_long.abs() / dt;
        let rolling = rolling_resistance(p.rolling_resistance, c.load, v_long, stop_long);
        let capacity = capacities[i];
        // The force that would stop this braked wheel's rolling within the step (R5),
        // its share of the car's weight included; 0 for a wheel whose brakes are off.
        let hold = if capacity > 0.0 {
            let held_mass = p.mass * (c.load / braked_load);
            let gravity_long = held_mass * p.gravity_w.dot(frame.rolling);
            -(m_long * v_long / dt) - gravity_long - drive - rolling
        } else {
            0.0
        };
        let braking = if capacity <= 0.0 {
            0.0
        } else if friction_limit {
            brake_force(capacity, hold)
        } else {
            brake_force_literal(mu, capacity, v_long, stop_long)
        };

        // Lateral: cornering (eq. (5)) and slope friction (eq. (9)).
        let floor = p.readings.cornering_speed_floor;
        let speed_sq = (v_long * v_long + v_lat * v_lat).max(floor * floor);
        let corner = cornering_force(
            p.cornering_constant,
            mu,
            c.load,
            model.gravity,
            speed_sq,
            slip[i],
        );
        let corner = bounded(corner, m_lat * v_lat.abs() / dt);
        let slope = slope_friction(mass_share, p.gravity_w, frame.side);

        let (mut f_long, mut f_lat) = (drive + rolling + braking, corner + slope);
        // A handbraked wheel whose brake holds more than the road can give locks and
        // slides: kinetic friction against its sliding velocity.
        let handbrake = controls.handbrake * model.handbrake_per_wheel[i];
        if friction_limit && handbrake > grip && hold.abs() > grip {
            locked[i] = true;
            let speed = (v_long * v_long + v_lat * v_lat).sqrt();
            if speed > 1e-3 {
                let stop = (m_long.min(m_lat) * speed / dt).min(grip);
                f_long = -stop * v_long / speed;
                f_lat = -stop * v_lat / speed + slope;
            }
        }
        if friction_limit {
            (f_long, f_lat) = friction_circle(f_long, f_lat, grip);
        }
        let f = frame.rolling * f_long + frame.side * f_lat;
        wrench.add_at(f, point, body.position);
        tyre_force[i] = f;
        friction_used[i] = if grip > 0.0 {
            (f_long * f_long + f_lat * f_lat).sqrt() / grip
        } else {
            0.0
        };
    }

    // Stage 4: gravity and air, eq. (11)-(12) with R7.
    wrench.add(gravity_force(p.mass, p.gravity_w));
    wrench.add(air_drag(p.drag_constant, body.velocity));

    // Stage 5: chassis contact (R8).
    state.chassis_contacts = add_chassis_contact(model, terrain, &body, dt, &mut wrench);
    // Stage 5b: other vehicles' chassis (`crate::vehicle_contact`), in a batch that
    // has vehicle contact on.
    if let Some(x) = external {
        wrench.force += x.force;
        wrench.torque += x.torque;
    }

    // Stage 6: integrate.
    integrate(
        state,
        &body,
        &p.inertia_b,
        &model.inv_inertia_b,
        &wrench,
        dt,
    );

    // Stage 7: wheel spin and outputs.
    let mut any_contact = false;
    for i in 0..WHEEL_COUNT {
        let w = &mut state.wheels[i];
        w.steer_angle = steer_of(i);
        w.tyre_force_w = tyre_force[i];
        w.friction_used = friction_used[i];
        w.slip_angle = slip[i];
        match contacts[i] {
            Some(c) => {
                any_contact = true;
                w.in_contact = true;
                w.compression = c.compression;
                w.load = c.load;
                w.contact_point_w = c.ground.point;
                w.contact_normal_w = c.ground.normal;
                w.surface_friction = c.ground.friction;
                w.suspension_length = (c.ground.distance - p.wheel_radius).clamp(
                    p.suspension_rest_length - p.suspension_travel,
                    p.suspension_rest_length,
                );
                // MODEL.md section 8: the wheel turns with the distance its contact
                // point rolls along the tyre's heading, so sliding sideways spins
                // nothing; a locked wheel does not turn.
                w.spin_rate = if locked[i] {
                    0.0
                } else {
                    c.velocity.dot(headings[i]) / p.wheel_radius
                };
            }
            None => {
                w.in_contact = false;
                w.compression = 0.0;
                w.load = 0.0;
                w.suspension_length = p.suspension_rest_length;
                w.surface_friction = 0.0;
                if controls.handbrake > 0.0 && model.handbrake_per_wheel[i] > 0.0 {
                    w.spin_rate = 0.0;
                }
            }
        }
        w.spin_angle = wrap_angle(w.spin_angle + w.spin_rate * dt);
    }
    state.airborne_time = if any_contact || state.chassis_contacts > 0 {
        0.0
    } else {
        state.airborne_time + dt
    };
    state.time += dt;
}

/// Wraps an angle into [-pi, pi).
#[inline]
pub(crate) fn wrap_angle(a: f64) -> f64 {
    use core::f64::consts::PI;
    if (-PI..PI).contains(&a) {
        a
    } else {
        a - 2.0 * PI * ((a + PI) / (2.0 * PI)).floor()
    }
}
