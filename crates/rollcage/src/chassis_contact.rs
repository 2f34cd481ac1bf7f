//! Chassis-terrain contact (reading R8, the paper's future work): once the car has
//! rolled or bottomed out, the body box's corners and edge midpoints meet the ground
//! through the same damped spring as eq. (1), plus Coulomb friction bounded so it never
//! reverses the sliding it opposes (R5). A rolled car rests on its side or roof.

use crate::math::Vec3;
use crate::model::{VehicleModel, CHASSIS_POINT_COUNT};
use crate::rigid_body::{BodyFrame, Wrench};
use crate::terrain::Terrain;

/// One chassis point inside the terrain.
#[derive(Clone, Copy, Debug)]
struct Touch {
    point: Vec3,
    depth: f64,
    normal: Vec3,
    friction: f64,
}

/// Adds the contact forces of every chassis point that is inside the terrain to
/// `wrench`; returns how many touch.
pub(crate) fn add_chassis_contact(
    model: &VehicleModel,
    terrain: &Terrain,
    body: &BodyFrame,
    dt: f64,
    wrench: &mut Wrench,
) -> u32 {
    let points: [Vec3; CHASSIS_POINT_COUNT] =
        core::array::from_fn(|i| body.point_to_world(model.chassis_points_b[i]));
    // Cheap exact early-out: a point above every solid under the box's footprint cannot
    // touch; `max_height_in` bounds the terrain there from the heightfield samples (the
    // 1 mm margin covers rounding in the interpolated height). It skips the points
    // of the upper body on any ground, and all of them on ground flatter than the
    // clearance over the footprint; results are the same bits as querying every point.
    let (mut lo, mut hi) = (points[0], points[0]);
    for p in &points[1..] {
        lo = Vec3::new(lo.x.min(p.x), lo.y.min(p.y), lo.z.min(p.z));
        hi = Vec3::new(hi.x.max(p.x), hi.y.max(p.y), hi.z.max(p.z));
    }
    if lo.z > terrain.top() {
        return 0;
    }
    let bound = terrain
        .max_height_in(lo.x, lo.y, hi.x, hi.y)
        .min(terrain.top())
        + 1e-3;
    let mut touches = [None::<Touch>; CHASSIS_POINT_COUNT];
    let mut count = 0u32;
    for (slot, &point) in touches.iter_mut().zip(points.iter()) {
        if point.z > bound {
            continue;
        }
        if let Some(pen) = terrain.penetration(point) {
            *slot = Some(Touch {
                point,
                depth: pen.depth,
                normal: pen.normal,
                friction: pen.friction,
            });
            count += 1;
        }
    }
    if count == 0 {
        return 0;
    }
    let friction_scale = model.params().chassis_friction;
    for t in touches.iter().flatten() {
        let v = body.point_velocity(t.point);
        let vn = v.dot(t.normal);
        // Eq. (1) applied to a body point, unilateral (R3).
        let normal_force = (model.chassis_spring * t.depth - model.chassis_damper * vn).max(0.0);
        let mut f = t.normal * normal_force;
        let v_t = v - t.normal * vn;
        let slide = v_t.length();
        if slide > 0.0 {
            let dir = v_t * (1.0 / slide);
            // Friction may stop the sliding within this step but not reverse it; the
            // touching points share the body, so each takes its share of the stop.
            let stop = body.effective_mass(t.point, dir) * slide / (dt * count as f64);
            let mag = (friction_scale * t.friction * normal_force).min(stop);
            f -= dir * mag;
        }
        wrench.add_at(f, t.point, body.position);
    }
    count
}
