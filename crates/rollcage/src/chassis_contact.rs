//! Chassis-terrain contact (reading R8, the paper's future work): once the car has
//! rolled or bottomed out, the body box's corners and edge midpoints meet the ground
//! through the same damped spring as eq. (1), plus Coulomb friction bounded so it never
//! reverses the sliding it opposes (R5). A rolled car rests on its side or roof.

use crate::math::Vec3;
use crate::model::{VehicleModel, CHASSIS_POINT_COUNT};
use crate::params::CHASSIS_SPRING_DEPTH;
use crate::rigid_body::{BodyFrame, Wrench};
use crate::terrain::Terrain;

/// Approach speed along the normal above which a chassis contact is an impact (m/s):
/// its stops are then worked out jointly ([`joint_stops`]), and points falling faster
/// than this are also checked for where the step would carry them (speculative
/// contact). Below it the stops are shared point by point, as resting contacts need
/// (joint stops on a body at rest on its springs made some rock). Box2D's restitution
/// threshold (1 m/s) draws the same line between an impact and a resting contact.
pub(crate) const IMPACT_SPEED: f64 = 1.0;

/// Sweeps of projected Gauss-Seidel for the joint stops ([`joint_stops`]).
pub(crate) const JOINT_STOP_SWEEPS: usize = 8;

/// One chassis point inside the terrain.
#[derive(Clone, Copy, Debug, Default)]
struct Touch {
    point: Vec3,
    depth: f64,
    normal: Vec3,
    friction: f64,
}

/// What a chassis point's probe found.
enum Probe {
    /// The point is inside the terrain.
    Touch(Touch),
    /// The point is outside, but the step would carry it `depth` m (along `normal`)
    /// into the terrain.
    Ahead {
        point: Vec3,
        normal: Vec3,
        depth: f64,
    },
}

/// The chassis points a step's probes found, in the points' order.
#[derive(Default)]
struct Found {
    touches: [Touch; CHASSIS_POINT_COUNT],
    count: usize,
    /// Point, normal and predicted depth of each [`Probe::Ahead`].
    ahead: [(Vec3, Vec3, f64); CHASSIS_POINT_COUNT],
    n_ahead: usize,
}

impl Found {
    fn push(&mut self, hit: Probe) {
        match hit {
            Probe::Touch(t) => {
                self.touches[self.count] = t;
                self.count += 1;
            }
            Probe::Ahead {
                point,
                normal,
                depth,
            } => {
                self.ahead[self.n_ahead] = (point, normal, depth);
                self.n_ahead += 1;
            }
        }
    }
}

/// Adds the contact forces of every chassis point that is inside the terrain to
/// `wrench`, and the speculative stops of the points falling into it within the step;
/// returns how many touch.
pub(crate) fn add_chassis_contact(
    model: &VehicleModel,
    terrain: &Terrain,
    body: &BodyFrame,
    dt: f64,
    wrench: &mut Wrench,
) -> u32 {
    // Cheap exact early-out: a point above every solid under the box's footprint cannot
    // touch; `max_height_in` bounds the terrain there from the heightfield samples (the
    // 1 mm margin covers rounding in the interpolated height). The footprint is the
    // box's world bounding box, from its centre and |R| times its half extents (padded
    // by a micrometre, so rounding never shrinks it below the points' own bounds):
    // nothing is transformed while the whole box is above the bound (by more than a
    // step's fall), and then only the points at or below it are queried. Results are
    // the same bits as querying every point, since a point above the bound is never
    // inside the terrain, nor carried into it within the step.
    let centre = body.point_to_world(model.chassis_center_b);
    let h = model.chassis_half_b;
    let r = &body.rotation.rows;
    // The body's velocity at the end of the step under the step's other forces, and
    // how far any box point can travel in the step with it (m): the sweep of the
    // speculative contact below. A point's offset from the centre of mass is at most the
    // box centre's plus the half diagonal.
    let v_end = body.velocity + wrench.force * (body.inv_mass * dt);
    let w_end = body.angular_velocity + body.inv_inertia.mul_vec(wrench.torque) * dt;
    let spin = w_end.length() * (model.chassis_center_b.length() + h.length());
    let sweep_down = dt * ((-v_end.z).max(0.0) + spin);
    let sweep_side = dt * (v_end.x.abs().max(v_end.y.abs()) + spin);
    // A world point's velocity at the end of the step with them.
    let end_velocity = |p: Vec3| v_end + w_end.cross(p - body.position);
    let reach = body.rotation.abs_mul_vec(h) + Vec3::new(1e-6, 1e-6, 1e-6);
    let reach = Vec3::new(reach.x + sweep_side, reach.y + sweep_side, reach.z);
    let (lo, hi) = (centre - reach, centre + reach);
    if lo.z - sweep_down > terrain.top() {
        return 0;
    }
    let bound = terrain
        .max_height_in(lo.x, lo.y, hi.x, hi.y)
        .min(terrain.top())
        + 1e-3;
    if lo.z - sweep_down > bound {
        return 0;
    }
    // Whether a primitive is within the box's reach this step (its sweep included):
    // only then are the points swept against the primitives (below).
    let sweep_up = dt * (v_end.z.max(0.0) + spin);
    let sweep_primitives = terrain.primitive_near(
        Vec3::new(lo.x, lo.y, lo.z - sweep_down),
        Vec3::new(hi.x, hi.y, hi.z + sweep_up),
    );
    // Whether the points are swept against a mesh ground: only one with walls
    // (`TriangleMesh::has_walls`) can be passed through within a step.
    let sweep_mesh = matches!(terrain.ground(), crate::terrain::Ground::Mesh(m) if m.has_walls());
    let rz = r[2];
    let probe = |p_b: &Vec3| -> Option<Probe> {
        // The world height first (the same bits as `point_to_world(p_b).z`): most
        // points are above the bound and need nothing more.
        let z = body.position.z + (rz[0] * p_b.x + rz[1] * p_b.y + rz[2] * p_b.z);
        if z - sweep_down > bound {
            return None;
        }
        let point = body.point_to_world(*p_b);
        // Where the point was a step before, at its present velocity: a primitive may push
        // it back out of the face it came in by (only a primitive reads it, and none is
        // within reach unless `sweep_primitives`).
        let came_from = sweep_primitives.then(|| point - body.point_velocity(point) * dt);
        if let Some(pen) = terrain.penetration_facing(point, Some(centre), came_from) {
            return Some(Probe::Touch(Touch {
                point,
                depth: pen.depth,
                normal: pen.normal,
                friction: pen.friction,
            }));
        }
        // Speculative contact: a point outside the terrain falling faster than
        // `IMPACT_SPEED` that the step would carry into it, moving with the end-of-step
        // velocity (a landing; slower points are left to the springs as they meet them).
        let v_point = end_velocity(point);
        let end = point + v_point * dt;
        if v_point.z <= -IMPACT_SPEED && end.z <= bound {
            if let Some(pen) = terrain.penetration_facing(end, Some(centre), Some(point)) {
                return Some(Probe::Ahead {
                    point,
                    normal: pen.normal,
                    depth: pen.depth,
                });
            }
        }
        // Swept against the primitives and a mesh ground, in any direction: a point
        // faster than `IMPACT_SPEED` whose path within the step enters one gets the stop
        // it would get caught inside at the path's last point in it (the face chosen as
        // for a touching point, `depth` how far past that face the step would carry it).
        // So a wall thinner than the step's travel, which a point tested only where each
        // step leaves it passes, stops it at the face it came in by, while an edge
        // grazing a kerb's top is lifted over it. (A heightfield or plane has no walls:
        // a point that passes its surface ends below it, and is caught there.)
        if !(sweep_primitives || sweep_mesh) {
            return None;
        }
        let speed = v_point.length();
        if speed > IMPACT_SPEED {
            let dir = v_point * (1.0 / speed);
            let hit = sweep_primitives
                .then(|| terrain.primitive_sweep(point, dir, speed * dt, centre))
                .flatten()
                .or_else(|| {
                    sweep_mesh
                        .then(|| terrain.mesh_sweep(point, dir, speed * dt, centre))
                        .flatten()
                });
            if let Some((depth, normal)) = hit {
                return Some(Probe::Ahead {
                    point,
                    normal,
                    depth,
                });
            }
        }
        None
    };
    // Most steps nothing touches: the lists are set up at the first hit.
    let mut found: Option<Found> = None;
    for p_b in &model.chassis_points_b {
        if let Some(hit) = probe(p_b) {
            found.get_or_insert_with(Found::default).push(hit);
        }
    }
    let Some(Found {
        touches,
        count,
        ahead,
        n_ahead,
    }) = found
    else {
        return 0;
    };
    // The inelastic stops: a touching point's approach (its velocity at the start of the
    // step, into the terrain) is stopped within the step, and a point still outside that
    // the step would carry in arrives at the surface instead (its end-of-step approach
    // cut by its predicted depth over dt). In an impact (any of them approaching faster
    // than `IMPACT_SPEED`) they are worked out together (`joint_stops`); shared point by
    // point (each its own stop over the number of points), the stops of a face landing
    // flat took out only a third of its approach a step, and without the speculative
    // points a point met the ground only after sinking up to a step's travel into it;
    // the springs then threw the body back: a 10 m drop of the sedan rebounded 0.66 m
    // at 1/60 s and 0.57 at 1/240, against 0.14 at 1/16000 (now 0.27, 0.13 and 0.13).
    // Slower contacts keep the shared stops, which leave resting to the springs. A point
    // that stays outside gets nothing, and no stop reverses an approach, so they add no
    // energy.
    let mut rows = [(Vec3::ZERO, Vec3::ZERO, 0.0); CHASSIS_POINT_COUNT];
    let approach_end = |p: Vec3, normal: Vec3| (-end_velocity(p).dot(normal)).max(0.0);
    for (row, t) in rows.iter_mut().zip(&touches[..count]) {
        let vn = body.point_velocity(t.point).dot(t.normal);
        *row = (t.point, t.normal, (-vn).max(0.0));
    }
    for (row, &(point, normal, depth)) in rows[count..].iter_mut().zip(&ahead[..n_ahead]) {
        *row = (point, normal, (depth / dt).min(approach_end(point, normal)));
    }
    let rows = &rows[..count + n_ahead];
    let stops = if rows.iter().any(|r| r.2 > IMPACT_SPEED) {
        joint_stops(body, rows, dt)
    } else {
        let mut s = [0.0; CHASSIS_POINT_COUNT];
        for (s_k, &(p, normal, dv)) in s.iter_mut().zip(rows) {
            *s_k = body.effective_mass(p, normal) * dv / (dt * rows.len() as f64);
        }
        s
    };
    for (k, &(point, normal, _)) in ahead[..n_ahead].iter().enumerate() {
        wrench.add_at(normal * stops[count + k], point, body.position);
    }
    if count == 0 {
        return 0;
    }
    let touches = &touches[..count];
    let params = model.params();
    let friction_scale = params.chassis_friction;
    // The dampers act on one body, so they are taken implicitly (backward Euler): each
    // point's damper sees the body's velocity at the end of the step under all the
    // dampers together. Explicit dampers overshoot once `dt` times the largest eigenvalue
    // of M^-1 C passes 1 and diverge past 2: on its roof at 1/60 s the sedan's pitch and
    // roll modes reach 3.8 and 3.4, and the body rocked in a period-2 cycle (0.09 rad/s,
    // held bounded by the stops) and crept. The implicit damper is stable at any step and
    // tends to the explicit one as dt -> 0.
    //
    // That end-of-step velocity also carries what the step's other forces (`wrench`:
    // suspension, tyres, gravity, air) and the contact springs do to the body within the
    // step, so the dampers resist the push-out of a point that sank deep in one coarse
    // step as they would a slow push. Damping only the velocity at the start of the step
    // let the springs throw the body off unresisted: a 10 m drop of the sedan rebounded
    // 1.33 m at 1/60 s against 0.29 m at 1/1000 s. At rest the springs balance the other
    // forces, so the rest state is the same.
    let mut pushed = *wrench;
    for t in touches {
        let spring = model.chassis_spring * t.depth.min(CHASSIS_SPRING_DEPTH);
        pushed.add_at(t.normal * spring, t.point, body.position);
    }
    let damped = implicit_damped_velocity(body, touches, &pushed, model.chassis_damper, dt);
    // First pass: the spring-damper normal force of each touching point (eq. (1), R3).
    let mut normal_forces = [0.0; CHASSIS_POINT_COUNT];
    let mut total_normal = 0.0;
    for (k, (fn_k, t)) in normal_forces.iter_mut().zip(touches.iter()).enumerate() {
        let depth = t.depth.min(CHASSIS_SPRING_DEPTH);
        // The body is soft for stability, so a crash at speed would sink into a wall
        // by v / omega. Whatever the spring gives, the contact also stops the point's
        // approach within the step (an inelastic impact, `stops` above), and a point
        // inside a primitive is pushed out on its body's side, so nothing tunnels
        // through the ground; a point whose path within the step enters a primitive is
        // stopped at its face (the sweep in `probe`), so no wall is passed, however thin
        // (docs/reliability.md). The damper is bounded by the same
        // stop, so a corner hitting fast cannot be thrown back harder than it came.
        let stop = stops[k];
        let spring = model.chassis_spring * depth;
        let damper = (-model.chassis_damper * damped[k]).min(stop);
        *fn_k = (spring + damper).max(stop).max(0.0);
        total_normal += *fn_k;
    }
    for (t, &normal_force) in touches.iter().zip(normal_forces.iter()) {
        let v = body.point_velocity(t.point);
        let v_t = v.reject_from(t.normal);
        // Static friction target (R5): the tangential force that would stop this point's
        // sliding within the step and hold its share of gravity along the surface; the
        // touching points act on one body, so each stops its share of the sliding.
        let share = if total_normal > 0.0 {
            normal_force / total_normal
        } else {
            0.0
        };
        let mut target = -(params.gravity_w.reject_from(t.normal) * (params.mass * share));
        let slide = v_t.length();
        if slide > 0.0 {
            let dir = v_t * (1.0 / slide);
            let stop = body.effective_mass(t.point, dir) * slide / (dt * count as f64);
            target -= dir * stop;
        }
        // Coulomb bound.
        let limit = friction_scale * t.friction * normal_force;
        let mag = target.length();
        if mag > limit {
            target *= limit / mag;
        }
        wrench.add_at(t.normal * normal_force + target, t.point, body.position);
    }
    count as u32
}

/// The inelastic stops (N, normal forces over the step) of the points `rows` (world
/// point, outward normal, `dv`: how much the point's velocity along its normal must
/// rise), together: impulses `lambda >= 0` with `K lambda >= dv` where they push, K the
/// body's inverse mass seen by the points along their normals (`K_ij = n_i . n_j / m +
/// (r_i x n_i) . I^-1 (r_j x n_j)`), by projected Gauss-Seidel (`JOINT_STOP_SWEEPS`
/// sweeps in the points' order, each impulse kept non-negative). Each sweep lowers
/// `lambda^T K lambda / 2 - dv^T lambda`, so the stops never grow past what the points
/// need, even where several points of one face make K singular.
fn joint_stops(
    body: &BodyFrame,
    rows: &[(Vec3, Vec3, f64)],
    dt: f64,
) -> [f64; CHASSIS_POINT_COUNT] {
    let n = rows.len();
    let mut lambda = [0.0; CHASSIS_POINT_COUNT];
    if rows.iter().all(|r| r.2 <= 0.0) {
        return lambda;
    }
    let mut arm = [Vec3::ZERO; CHASSIS_POINT_COUNT];
    let mut w_arm = [Vec3::ZERO; CHASSIS_POINT_COUNT];
    for (k, &(p, normal, _)) in rows.iter().enumerate() {
        arm[k] = (p - body.position).cross(normal);
        w_arm[k] = body.inv_inertia.mul_vec(arm[k]);
    }
    let mut k_mat = [[0.0; CHASSIS_POINT_COUNT]; CHASSIS_POINT_COUNT];
    for i in 0..n {
        for j in 0..n {
            k_mat[i][j] = body.inv_mass * rows[i].1.dot(rows[j].1) + w_arm[i].dot(arm[j]);
        }
    }
    let dv: [f64; CHASSIS_POINT_COUNT] = core::array::from_fn(|k| rows.get(k).map_or(0.0, |r| r.2));
    crate::math::projected_gauss_seidel(&k_mat, &dv, n, JOINT_STOP_SWEEPS, &mut lambda);
    for l in &mut lambda[..n] {
        *l /= dt;
    }
    lambda
}

/// The normal velocity (m/s) of each touching point at the end of the step under the
/// wrench `pushed` (N and N m, world, about the centre of mass: the step's other forces
/// and the contact springs) and the chassis dampers, the dampers taken implicitly: the
/// body's velocity `u'` (linear and angular, world) solves
/// `(I + dt W C) u' = u + dt W F`, with `u` the velocity at the start of the step, `F`
/// the wrench, `W` the inverse mass and inertia and `C = c sum_k J_k^T J_k` the dampers
/// (`J_k u` is point k's velocity along its normal).
fn implicit_damped_velocity(
    body: &BodyFrame,
    touches: &[Touch],
    pushed: &Wrench,
    damper: f64,
    dt: f64,
) -> [f64; CHASSIS_POINT_COUNT] {
    // Each point's row J_k = (n, r x n), r from the centre of mass.
    let rows: [[f64; 6]; CHASSIS_POINT_COUNT] = core::array::from_fn(|k| match touches.get(k) {
        Some(t) => {
            let a = (t.point - body.position).cross(t.normal);
            [t.normal.x, t.normal.y, t.normal.z, a.x, a.y, a.z]
        }
        None => [0.0; 6],
    });
    let v = body.velocity + pushed.force * (body.inv_mass * dt);
    let w = body.angular_velocity + body.inv_inertia.mul_vec(pushed.torque) * dt;
    let u = [v.x, v.y, v.z, w.x, w.y, w.z];
    // C = c sum J^T J, then A = I + dt W C.
    let mut c = [[0.0; 6]; 6];
    for j in &rows[..touches.len()] {
        for (r, c_r) in c.iter_mut().enumerate() {
            for (col, c_rc) in c_r.iter_mut().enumerate() {
                *c_rc += damper * j[r] * j[col];
            }
        }
    }
    let inv_i = &body.inv_inertia.rows;
    let mut a = [[0.0; 7]; 6];
    for r in 0..6 {
        for col in 0..6 {
            let wc = if r < 3 {
                body.inv_mass * c[r][col]
            } else {
                (0..3).map(|m| inv_i[r - 3][m] * c[3 + m][col]).sum()
            };
            a[r][col] = dt * wc + if r == col { 1.0 } else { 0.0 };
        }
        a[r][6] = u[r];
    }
    // A = I + (positive semi-definite times positive definite) is never singular.
    let x = crate::math::solve_augmented(&mut a, 6);
    core::array::from_fn(|k| rows[k].iter().zip(&x).map(|(j, x)| j * x).sum())
}
