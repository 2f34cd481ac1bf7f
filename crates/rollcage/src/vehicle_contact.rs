//! Contact between the vehicles of a batch (beyond the paper, which has one car): each
//! car's chassis box meets another's through the chassis contact's damped spring (R8,
//! `crate::chassis_contact`), the two bodies' springs in series, with the same
//! inelastic stop of the approach and Coulomb friction bounded so it never reverses the
//! sliding it opposes (R5); static friction also holds the upper car's weight along the
//! contact, the lower car taken as held by what is under it.
//!
//! Every force is worked out from the states at the start of the step, before any car
//! moves (so the order the cars are stepped in, and the thread count, cannot matter),
//! and each pair's force acts on both cars, equal and opposite, at the same point: the
//! pair's momentum is conserved. The contact points come from the separating-axis test
//! of the two boxes ([`box_box`]): the corners of the overlap of a face with the other
//! box's face, or one point where two edges cross. (The chassis contact's 20 sampled
//! points would miss two aligned boxes meeting face to face, whose points all lie on
//! the other box's surface.) Wheels do not collide.
//!
//! Broad phase: each car's world bounding box is swept by its step's travel (velocity
//! times dt), so that cars apart at the start of a step that would meet within it are a
//! pair (their speculative contact: `box_box_ahead`). The world is cut into strips
//! along y, each at least as wide as any car's world bounding box can be (its box's
//! diagonal, whatever the car's attitude), and wider in a step whose swept boxes need
//! it, so two cars whose swept boxes overlap lie in one strip or in two neighbouring
//! ones. The rows are sorted by (strip, lower x, row) of the unswept boxes and each
//! strip is swept along x against itself and against the next strip. A single sweep along x over the whole world
//! meets every car whose x range overlaps (about 160 per car for 16384 cars on 512 m);
//! a strip meets only its own (about 5). The key is a function of the states alone, so
//! pairs are visited, and their forces summed, in one order whatever came before: a
//! restored snapshot steps the same bits. Cars move little in a step, so the sort
//! starts from the last step's order and inserts each row where it now belongs (about
//! one comparison per car), falling back to a full sort when that would move too much;
//! the key is a strict order, so either way gives the one sorted order.

use crate::chassis_contact::{IMPACT_SPEED, JOINT_STOP_SWEEPS};
use crate::math::{Mat3, Vec3};
use crate::model::VehicleModel;
use crate::params::CHASSIS_SPRING_DEPTH;
use crate::rigid_body::{BodyFrame, Wrench};
use crate::step::Steering;

/// A car's position (m, world), `rot_wb`, velocity (m/s, world) and angular velocity
/// (rad/s, world) at the start of a step: what the narrow phase reads of a row.
pub(crate) type Body = (Vec3, Mat3, Vec3, Vec3);

/// One car's chassis box at the start of a step, for the narrow phase (worked out for
/// the cars of each pair, from their rows).
#[derive(Clone, Copy, Debug)]
struct Pose {
    /// Centre of mass (m, world).
    position: Vec3,
    /// `rot_wb`.
    rotation: Mat3,
    /// Velocity (m/s, world).
    velocity: Vec3,
    /// Angular velocity (rad/s, world).
    angular_velocity: Vec3,
    /// Centre of the chassis box (m, world).
    centre: Vec3,
}

impl Pose {
    fn of(model: &VehicleModel, (position, rotation, velocity, angular_velocity): Body) -> Pose {
        Pose {
            position,
            rotation,
            velocity,
            angular_velocity,
            centre: position + rotation.mul_vec(model.chassis_center_b),
        }
    }
}

/// One car's world bounding box swept over the step, by row for the broad phase's sort,
/// and in its sorted order (with the row) for the sweep. The broad phase keeps only
/// these per car, 72 bytes each, so that with 1024 cars its buffers and the rows stay
/// within a 1 MB L2 (docs/performance.md).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bounds {
    /// Lower and upper corners (m, world) of the box swept by the step: the chassis's
    /// world bounding box at the start of the step and where its velocity would carry
    /// it by the end (`velocity * dt`), so that two cars that would meet within the step
    /// are a pair even when they are apart at its start.
    lo: Vec3,
    hi: Vec3,
    /// The lower x and y (m, world) of the box at the start of the step, unswept: the
    /// sort's key and the strip's, so that the order of the pairs, and with it how each
    /// car's forces are summed, does not depend on the velocities.
    key: [f64; 2],
    /// The strip of the broad phase that `key[1]` falls in, set by the sweep (its width
    /// depends on every car's bounds: [`strip_width`]).
    strip: i64,
}

impl Bounds {
    /// The world bounding box of the chassis box of a car of `model` at `position` (m,
    /// world) and `rotation` (`rot_wb`), swept by `velocity` (m/s, world) over `dt` (s).
    #[inline]
    pub(crate) fn of(
        model: &VehicleModel,
        position: Vec3,
        rotation: &Mat3,
        velocity: Vec3,
        dt: f64,
    ) -> Bounds {
        let centre = position + rotation.mul_vec(model.chassis_center_b);
        let reach = rotation.abs_mul_vec(model.chassis_half_b);
        let (lo, hi) = (centre - reach, centre + reach);
        let travel = velocity * dt;
        Bounds {
            lo: lo.min(lo + travel),
            hi: hi.max(hi + travel),
            key: [lo.x, lo.y],
            strip: 0,
        }
    }
}

/// [`Bounds`] with its row, in the sweep's order.
#[derive(Clone, Copy, Debug)]
struct SweepBox {
    /// Lower and upper corners (m, world) swept over the step, the lower x unswept (the
    /// sort's key) and the strip, as the row's [`Bounds`].
    lo: Vec3,
    hi: Vec3,
    key_x: f64,
    strip: i64,
    /// Its row.
    row: u32,
}

/// Least width of the broad phase's strips (m) for cars of `models`: the longest
/// chassis box diagonal, which bounds the y extent of every car's world bounding box at
/// any attitude (each row of the rotation is a unit vector), plus 0.1 % and 1 mm so that
/// rounding in `key.y / width` can never put two overlapping boxes two strips apart (for
/// |y| below about 1e9 m). A step whose swept boxes reach further along y than this
/// widens its strips to what they need ([`VehicleContacts::find_pairs`]).
pub(crate) fn strip_width(models: &[VehicleModel]) -> f64 {
    let diagonal = models
        .iter()
        .map(|m| 2.0 * m.chassis_half_b.length())
        .fold(0.0, f64::max);
    diagonal * 1.001 + 1e-3
}

/// The broad phase's buffers and the last step's results, kept by the batch so a step
/// allocates nothing (`reserve` grows them as cars are added).
#[derive(Clone, Debug, Default)]
pub(crate) struct VehicleContacts {
    /// Per row, its car's bounding box this step.
    bounds: Vec<Bounds>,
    /// Rows sorted by (strip, lower x, row) at the last step; between steps, a
    /// permutation of the rows that the next sort starts from.
    order: Vec<u32>,
    /// The rows' bounding boxes in `order`, for the sweep to read in sequence.
    boxes: Vec<SweepBox>,
    /// The pairs whose bounding boxes overlap, in the sweep's order, with what the
    /// narrow phase found for each.
    pairs: Vec<Pair>,
    /// Per row: the force and torque the other cars put on it (world, about its centre
    /// of mass); left over from an earlier step where `points` is 0.
    pub wrenches: Vec<Wrench>,
    /// Per row: how many contact points it shares with other cars (0 = none).
    pub points: Vec<u32>,
    /// Per row: the steering of its controls, worked out once for the `n` steps of a
    /// batch step (the controls hold for all of them).
    pub steering: Vec<Steering>,
    /// The width of the strips at the last step (m, along world y): [`strip_width`], or
    /// wider where the swept boxes needed it.
    width: f64,
    /// The pairs that touched in the steps since the report was last cleared, one entry
    /// per pair of rows, sorted by (a, b) while steps add to it.
    report: Vec<Reported>,
    /// Scratch for [`VehicleContacts::add_to_report`]: the step's touching pairs, then
    /// the merge.
    step_report: Vec<Reported>,
    merged_report: Vec<Reported>,
}

/// A pair of rows in the contact report: what they did over the steps they touched in.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Reported {
    /// The rows (A < B when the entry was made).
    pub a: u32,
    pub b: u32,
    /// Steps they touched in.
    pub steps: u32,
    /// The most contact points of one of those steps.
    pub points: u32,
    /// The impulse B gave A over those steps (N s, world): the force times dt, summed.
    pub impulse: Vec3,
    /// Where and how they touched in the step they closed fastest in (the normal along
    /// which B pushes A).
    pub touch: Touch,
}

impl VehicleContacts {
    /// Buffers for a batch of `len` rows, no contact yet.
    pub fn for_rows(len: usize) -> VehicleContacts {
        let mut vc = VehicleContacts::default();
        vc.reserve_rows(len);
        vc.points.resize(len, 0);
        vc.wrenches.resize(len, Wrench::default());
        vc.order.extend(0..len as u32);
        vc
    }

    /// Room for `len` rows without reallocating.
    pub fn reserve_rows(&mut self, len: usize) {
        self.bounds.reserve(len.saturating_sub(self.bounds.len()));
        self.order.reserve(len.saturating_sub(self.order.len()));
        self.boxes.reserve(len.saturating_sub(self.boxes.len()));
        self.reserve_pairs(PAIRS_RESERVED_PER_ROW * len);
        self.wrenches
            .reserve(len.saturating_sub(self.wrenches.len()));
        self.points.reserve(len.saturating_sub(self.points.len()));
        self.steering
            .reserve(len.saturating_sub(self.steering.len()));
    }

    /// Room for `pairs` overlapping pairs in a step without reallocating (and as many in
    /// the contact report).
    pub fn reserve_pairs(&mut self, pairs: usize) {
        self.pairs.reserve(pairs.saturating_sub(self.pairs.len()));
        for r in [
            &mut self.report,
            &mut self.step_report,
            &mut self.merged_report,
        ] {
            r.reserve(pairs.saturating_sub(r.len()));
        }
    }

    /// A row added at the end (no contact yet), with room for the step's buffers.
    pub fn push_row(&mut self) {
        self.order.push(self.points.len() as u32);
        self.points.push(0);
        self.wrenches.push(Wrench::default());
        self.reserve_rows(self.points.len());
    }

    /// Row `row` removed by moving the last into its place, as the batch's rows.
    pub fn swap_remove_row(&mut self, row: usize) {
        let last = (self.points.len() - 1) as u32;
        self.order.retain(|&r| r as usize != row);
        for r in &mut self.order {
            if *r == last {
                *r = row as u32;
            }
        }
        self.points.swap_remove(row);
        self.wrenches.swap_remove(row);
        // The report: the removed row's pairs go, the last row's follow it into its
        // place, turned round where that puts B first, and sorted again for the steps
        // that may still add to it. (The step's own pairs are listed afresh each step.)
        let row = row as u32;
        self.report.retain(|r| r.a != row && r.b != row);
        for r in &mut self.report {
            for x in [&mut r.a, &mut r.b] {
                if *x == last {
                    *x = row;
                }
            }
            if r.a > r.b {
                *r = r.turned();
            }
        }
        self.report.sort_unstable_by_key(|r| (r.a, r.b));
    }

    /// Row `row`'s state was set from outside: it touched nothing, so its count of
    /// points and its pairs in the report go.
    pub fn forget_row(&mut self, row: usize) {
        if let Some(p) = self.points.get_mut(row) {
            *p = 0;
        }
        self.report
            .retain(|r| r.a as usize != row && r.b as usize != row);
    }

    /// The contact report: the pairs that touched since it was last cleared, by rows
    /// (A before B).
    pub fn report(&self) -> &[Reported] {
        &self.report
    }

    /// Starts a new contact report.
    pub fn clear_report(&mut self) {
        self.report.clear();
    }

    /// Adds the pairs that touched in the step just summed ([`VehicleContacts::sum_pairs`])
    /// to the report: a pair already in it adds the step's impulse (force times `dt`), and
    /// keeps the step's touch when it closed faster in it. One merge of the step's pairs,
    /// sorted by rows, into the report; nothing is allocated while the room reserved for
    /// the pairs holds them.
    pub fn add_to_report(&mut self, dt: f64) {
        self.step_report.clear();
        for p in self.pairs.iter().filter(|p| p.count > 0) {
            let r = Reported {
                a: p.a,
                b: p.b,
                steps: 1,
                points: p.count,
                impulse: p.wrenches[0].force * dt,
                touch: p.touch,
            };
            self.step_report
                .push(if r.a > r.b { r.turned() } else { r });
        }
        if self.step_report.is_empty() {
            return;
        }
        self.step_report.sort_unstable_by_key(|r| (r.a, r.b));
        if self.report.is_empty() {
            // The first step of a report (every step of one-step calls): nothing to merge.
            core::mem::swap(&mut self.report, &mut self.step_report);
            return;
        }
        let (old, new) = (&self.report, &self.step_report);
        let merged = &mut self.merged_report;
        merged.clear();
        let key = |r: &Reported| (r.a, r.b);
        let (mut i, mut j) = (0, 0);
        while i < old.len() || j < new.len() {
            if j == new.len() || (i < old.len() && key(&old[i]) < key(&new[j])) {
                merged.push(old[i]);
                i += 1;
            } else if i == old.len() || key(&new[j]) < key(&old[i]) {
                merged.push(new[j]);
                j += 1;
            } else {
                let (o, n) = (old[i], new[j]);
                merged.push(Reported {
                    steps: o.steps + 1,
                    points: o.points.max(n.points),
                    impulse: o.impulse + n.impulse,
                    touch: if n.touch.approach > o.touch.approach {
                        n.touch
                    } else {
                        o.touch
                    },
                    ..o
                });
                i += 1;
                j += 1;
            }
        }
        core::mem::swap(&mut self.report, &mut self.merged_report);
    }

    /// Works out the contact wrench on every row from `body_of(row)` and
    /// `model_of[row]`, for a step of `dt`, on the calling thread:
    /// [`VehicleContacts::find_pairs`], the narrow phase of every pair, and
    /// [`VehicleContacts::sum_pairs`], which a batch on several threads calls with the
    /// narrow phase shared out between them.
    #[cfg(test)]
    pub fn compute(
        &mut self,
        models: &[VehicleModel],
        model_of: &[u32],
        body_of: &(impl Fn(usize) -> Body + Sync),
        dt: f64,
    ) {
        self.find_pairs(
            models,
            model_of,
            (0..model_of.len()).map(|row| {
                let (p, r, v, _) = body_of(row);
                (p, r, v)
            }),
            dt,
        );
        let (narrow, pairs) = self.narrow_phase(models, model_of, body_of, dt);
        narrow.run(pairs);
        self.sum_pairs();
    }

    /// The broad phase: the bounding box of every row's chassis from its position
    /// (m, world), `rot_wb` and velocity (m/s, world) in `bodies`, and `model_of[row]`,
    /// swept over a step of `dt` (s), and the pairs of rows whose swept boxes overlap,
    /// in the sweep's order.
    pub fn find_pairs(
        &mut self,
        models: &[VehicleModel],
        model_of: &[u32],
        bodies: impl Iterator<Item = (Vec3, Mat3, Vec3)>,
        dt: f64,
    ) {
        self.bounds.clear();
        for ((position, rotation, velocity), &m) in bodies.zip(model_of) {
            self.bounds.push(Bounds::of(
                &models[m as usize],
                position,
                &rotation,
                velocity,
                dt,
            ));
        }
        self.pair_bounds(strip_width(models));
    }

    /// [`VehicleContacts::find_pairs`] with the bounding boxes worked out by `fill`
    /// (given every row's slot, `len` of them, to fill with [`Bounds::of`] of each
    /// row), which a batch of many cars runs on its threads; `models` are the batch's.
    #[cfg(feature = "parallel")]
    pub fn find_pairs_filled(
        &mut self,
        models: &[VehicleModel],
        len: usize,
        fill: impl FnOnce(&mut [Bounds]),
    ) {
        self.bounds.clear();
        self.bounds.resize(
            len,
            Bounds {
                lo: Vec3::ZERO,
                hi: Vec3::ZERO,
                key: [0.0; 2],
                strip: 0,
            },
        );
        fill(&mut self.bounds);
        self.pair_bounds(strip_width(models));
    }

    /// The strips, the sort and the sweep of the broad phase over `self.bounds`, with
    /// strips at least `least_width` wide ([`strip_width`]).
    fn pair_bounds(&mut self, least_width: f64) {
        let len = self.bounds.len();
        if self.order.len() != len {
            // Not kept in step with the rows (cannot happen through the batch): start
            // from the rows' own order.
            self.order.clear();
            self.order.extend(0..len as u32);
        }
        // How far a swept box reaches past its key: up along y (its extent and its
        // travel up), back along y and back along x (its travel down). Two swept boxes
        // that overlap have keys at most `up_y + back_y` apart along y, so strips that
        // wide keep them in one strip or two neighbouring ones; a sweep along x that
        // meets boxes until their keys pass its upper x by `back_x` meets every box that
        // overlaps it. Without travel, `up_y` is the box's y extent, within the least
        // width, and the strips are the least width whatever the velocities.
        let (mut up_y, mut back_y, mut back_x) = (0.0f64, 0.0f64, 0.0f64);
        for b in &self.bounds {
            up_y = up_y.max(b.hi.y - b.key[1]);
            back_y = back_y.max(b.key[1] - b.lo.y);
            back_x = back_x.max(b.key[0] - b.lo.x);
        }
        let width = least_width.max((up_y + back_y) * 1.001 + 1e-3);
        self.width = width;
        for b in &mut self.bounds {
            // Saturating; a NaN state lands in strip 0 and overlaps nothing.
            b.strip = (b.key[1] / width).floor() as i64;
        }
        let bounds = &self.bounds;
        // The row breaks ties, so the order is a function of the states alone.
        let key = |a: u32, b: u32| {
            let (pa, pb) = (&bounds[a as usize], &bounds[b as usize]);
            pa.strip
                .cmp(&pb.strip)
                .then(pa.key[0].total_cmp(&pb.key[0]))
                .then(a.cmp(&b))
        };
        if !insertion_sort(&mut self.order, 4 * len + 64, |a, b| key(a, b).is_lt()) {
            // Too far from the last order (cars reset or teleported): `sort_unstable_by`
            // does not allocate.
            self.order.sort_unstable_by(|&a, &b| key(a, b));
        }
        self.boxes.clear();
        self.boxes.extend(self.order.iter().map(|&row| {
            let p = &bounds[row as usize];
            SweepBox {
                lo: p.lo,
                hi: p.hi,
                key_x: p.key[0],
                strip: p.strip,
                row,
            }
        }));
        self.pairs.clear();
        let boxes = &self.boxes[..];
        let pairs = &mut self.pairs;
        let mut s = 0;
        while s < boxes.len() {
            let strip = boxes[s].strip;
            let e = s + boxes[s..].iter().take_while(|b| b.strip == strip).count();
            let run = &boxes[s..e];
            for (k, a) in run.iter().enumerate() {
                for b in &run[k + 1..] {
                    if b.key_x - back_x > a.hi.x {
                        break;
                    }
                    push_if_overlapping(pairs, a, b);
                }
            }
            // Boxes two strips apart cannot overlap (see above).
            if e < boxes.len() && boxes[e].strip == strip.wrapping_add(1) {
                let next = boxes[e].strip;
                let f = e + boxes[e..].iter().take_while(|b| b.strip == next).count();
                sweep_across(pairs, run, &boxes[e..f], back_x);
            }
            s = e;
        }
    }

    /// The narrow phase of this step's pairs, reading the two cars of a pair through
    /// `body_of(row)` and `model_of[row]` (the states of [`VehicleContacts::find_pairs`]),
    /// and the pairs for it to fill in: any split of them between threads gives the
    /// same results.
    pub fn narrow_phase<'a, B: Fn(usize) -> Body + Sync>(
        &'a mut self,
        models: &'a [VehicleModel],
        model_of: &'a [u32],
        body_of: &'a B,
        dt: f64,
    ) -> (NarrowPhase<'a, B>, &'a mut [Pair]) {
        (
            NarrowPhase {
                models,
                model_of,
                body_of,
                dt,
            },
            &mut self.pairs,
        )
    }

    /// Adds every pair's forces to its two rows' wrenches and contact points, in the
    /// sweep's order (one order for given states, whatever the thread count). A row's
    /// wrench is only meaningful when its points are not 0 (as the step reads it), so
    /// only the wrenches of touching rows are written: a row's first pair starts it
    /// from zero, which is the same arithmetic as adding every pair to a cleared
    /// buffer, without rewriting every row's 48 bytes each step.
    pub fn sum_pairs(&mut self) {
        let len = self.bounds.len();
        self.wrenches.resize(len, Wrench::default());
        self.points.clear();
        self.points.resize(len, 0);
        let (wrenches, points) = (&mut self.wrenches, &mut self.points);
        let mut add = |row: usize, w: &Wrench, count: u32| {
            if points[row] == 0 {
                wrenches[row] = Wrench::default();
            }
            wrenches[row].force += w.force;
            wrenches[row].torque += w.torque;
            points[row] += count;
        };
        for p in &self.pairs {
            if p.count == 0 {
                continue;
            }
            add(p.a as usize, &p.wrenches[0], p.count);
            add(p.b as usize, &p.wrenches[1], p.count);
        }
    }
}

/// Room for pairs kept per row: a car among others parked side by side and nose to
/// tail overlaps about four neighbours' bounding boxes, two pairs per car. A step that
/// finds more pairs than this grows the buffer, once, to what it needs.
const PAIRS_RESERVED_PER_ROW: usize = 2;

/// Two rows whose bounding boxes overlap, and what the narrow phase found for them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pair {
    /// The rows, A first in the sweep's order.
    a: u32,
    b: u32,
    /// Contact points of the two chassis boxes (0 = they do not touch).
    count: u32,
    /// The force and torque on A, then on B (world, each about its own centre of mass).
    wrenches: [Wrench; 2],
    /// Where and how they touched, for the batch's report (meaningful when `count` > 0).
    touch: Touch,
}

/// What the narrow phase found of a touching pair beyond its forces, for
/// [`crate::batch::VehicleContactPair`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Touch {
    /// Unit normal along which B pushes A (world).
    pub normal: Vec3,
    /// The mean of the contact points (m, world, at the start of the step).
    pub point: Vec3,
    /// The deepest point's overlap (m); negative for a pair apart that meets within
    /// the step (the gap its nearest point closes).
    pub depth: f64,
    /// The fastest closing of a point along the normal (m/s; negative when every point
    /// separates).
    pub approach: f64,
}

impl Reported {
    /// The same entry with A and B swapped: the impulse and the normal turn round.
    fn turned(self) -> Reported {
        Reported {
            a: self.b,
            b: self.a,
            impulse: -self.impulse,
            touch: Touch {
                normal: -self.touch.normal,
                ..self.touch
            },
            ..self
        }
    }
}

impl Touch {
    /// Of manifold `m`, with each point's relative velocity along the normal in `vn`
    /// (m/s, negative approaching).
    fn of(m: &Manifold, vn: &[f64]) -> Touch {
        let count = m.count;
        let mut sum = Vec3::ZERO;
        let (mut depth, mut approach) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        for (&(point, d), &v) in m.points[..count].iter().zip(vn) {
            sum += point;
            depth = depth.max(d);
            approach = approach.max(-v);
        }
        Touch {
            normal: m.normal,
            point: sum * (1.0 / count as f64),
            depth,
            approach,
        }
    }
}

/// Two boxes: a pair if they overlap.
#[inline]
fn push_if_overlapping(pairs: &mut Vec<Pair>, a: &SweepBox, b: &SweepBox) {
    if b.lo.x > a.hi.x
        || a.lo.x > b.hi.x
        || b.lo.y > a.hi.y
        || a.lo.y > b.hi.y
        || b.lo.z > a.hi.z
        || a.lo.z > b.hi.z
    {
        return;
    }
    pairs.push(Pair {
        a: a.row,
        b: b.row,
        count: 0,
        wrenches: [Wrench::default(); 2],
        touch: Touch::default(),
    });
}

/// Every pair of one box of `a` and one of `b` (each sorted by its key, the lower x of
/// its box unswept, which the swept lower x is at most `back_x` behind) that overlaps,
/// each once: a merge by key, where the box that comes first meets the other run's
/// boxes whose keys start before it ends (by `back_x`).
fn sweep_across(pairs: &mut Vec<Pair>, a: &[SweepBox], b: &[SweepBox], back_x: f64) {
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if a[i].key_x <= b[j].key_x {
            for bb in &b[j..] {
                if bb.key_x - back_x > a[i].hi.x {
                    break;
                }
                push_if_overlapping(pairs, &a[i], bb);
            }
            i += 1;
        } else {
            for aa in &a[i..] {
                if aa.key_x - back_x > b[j].hi.x {
                    break;
                }
                push_if_overlapping(pairs, aa, &b[j]);
            }
            j += 1;
        }
    }
}

/// The narrow phase: the contact of each pair's chassis boxes, from the two cars'
/// states at the start of the step.
pub(crate) struct NarrowPhase<'a, B> {
    models: &'a [VehicleModel],
    model_of: &'a [u32],
    body_of: &'a B,
    dt: f64,
}

impl<B: Fn(usize) -> Body + Sync> NarrowPhase<'_, B> {
    /// Fills in `pairs` (any part of the step's pairs).
    pub fn run(&self, pairs: &mut [Pair]) {
        for p in pairs {
            let (a, b) = (p.a as usize, p.b as usize);
            let ma = &self.models[self.model_of[a] as usize];
            let mb = &self.models[self.model_of[b] as usize];
            let (pa, pb) = (
                Pose::of(ma, (self.body_of)(a)),
                Pose::of(mb, (self.body_of)(b)),
            );
            p.wrenches = [Wrench::default(); 2];
            p.count = add_pair_contact(ma, &pa, mb, &pb, self.dt, &mut p.wrenches, &mut p.touch);
        }
    }
}

/// Sorts `v` by `before` (a strict order) by insertion, moving at most `budget` entries
/// in all; returns false, with `v` a permutation of what it was, once the budget is
/// spent (the caller then sorts it another way).
fn insertion_sort(v: &mut [u32], budget: usize, before: impl Fn(u32, u32) -> bool) -> bool {
    let mut moved = 0usize;
    for i in 1..v.len() {
        let x = v[i];
        let mut j = i;
        while j > 0 && before(x, v[j - 1]) {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = x;
        moved += i - j;
        if moved > budget {
            return false;
        }
    }
    true
}

/// The rigid body of a pose, with its world inverse inertia.
fn body_of(model: &VehicleModel, p: &Pose) -> BodyFrame {
    BodyFrame {
        position: p.position,
        rotation: p.rotation,
        velocity: p.velocity,
        angular_velocity: p.angular_velocity,
        inv_mass: model.inv_mass,
        inv_inertia: model.inv_inertia_w(&p.rotation),
    }
}

/// A chassis box in the world: centre, unit axes and half extents.
#[derive(Clone, Copy, Debug)]
struct Obb {
    /// Centre (m, world).
    centre: Vec3,
    /// The body's x, y and z axes (world, unit).
    axes: [Vec3; 3],
    /// Half extents along them (m).
    half: [f64; 3],
}

impl Obb {
    fn of(model: &VehicleModel, pose: &Pose) -> Obb {
        let r = &pose.rotation.rows;
        let h = model.chassis_half_b;
        Obb {
            centre: pose.centre,
            axes: core::array::from_fn(|k| Vec3::new(r[0][k], r[1][k], r[2][k])),
            half: [h.x, h.y, h.z],
        }
    }

    /// Half the box's extent along unit `l`.
    fn reach(&self, l: Vec3) -> f64 {
        (0..3)
            .map(|k| self.half[k] * self.axes[k].dot(l).abs())
            .sum()
    }
}

/// Most contact points of one pair: a face clipped against a face has at most 8.
const MAX_PAIR_POINTS: usize = 8;

/// Where two boxes overlap: the contact points, each with how deep it is (m), and one
/// unit normal along which the force on A acts (world; B gets the opposite).
#[derive(Clone, Copy, Debug)]
struct Manifold {
    normal: Vec3,
    points: [(Vec3, f64); MAX_PAIR_POINTS],
    count: usize,
}

/// The separating-axis test of boxes `a` and `b` and, when they overlap, their contact
/// points (the method of ODE's `dBoxBox`): the axis of least overlap among the 15
/// candidates (3 face normals of each box, 9 edge-edge cross products) gives the
/// normal. For a face axis the other box's most opposed face is clipped to the
/// reference face's sides, and each clipped vertex below the reference face is a
/// point, halfway between the vertex and the face. For an edge-edge axis the one point
/// is midway between the two edges' closest points. Edge axes win only when clearly
/// shallower (5 %, 1 mm), so faces resting on faces keep a steady set of points.
///
/// A pair meeting faster than `IMPACT_SPEED` that was apart a step before (A's centre
/// back by `rel`, its displacement relative to B over a step of `dt`) takes instead the
/// axis along which the boxes began to overlap last within that step (the separating-
/// axis time of impact of the boxes' translation), on the side A came from: the axis
/// they met along, however deep one step carried them in.
fn box_box(a: &Obb, b: &Obb, rel: Vec3, dt: f64) -> Option<Manifold> {
    let d = a.centre - b.centre;
    // Where A's centre was relative to B's a step before, had they moved as they move
    // now (`rel`: A's displacement relative to B over a step).
    let d_prev = d - rel;
    // Only for a pair meeting faster than `IMPACT_SPEED` (`rel` over a step of `dt`):
    // slower contacts keep the axis of least overlap, whose points a resting pair needs.
    let fast = rel.length() > IMPACT_SPEED * dt;
    // (overlap, axis, kind): kind 0..3 a face of A, 3..6 a face of B, 6.. edge pair.
    let mut best: Option<(f64, Vec3, usize)> = None;
    // The axis along which the boxes began to overlap last within that step, when they
    // were apart at its start: (fraction of the step, overlap now, axis, kind).
    let mut first_touch: Option<(f64, f64, Vec3, usize)> = None;
    let mut consider = |l: Vec3, kind: usize| -> bool {
        let reach = a.reach(l) + b.reach(l);
        let overlap = reach - d.dot(l).abs();
        if !(overlap > 0.0) {
            return false;
        }
        let better = match best {
            None => true,
            Some((o, _, _)) if kind < 6 => overlap < o,
            Some((o, _, _)) => overlap * 1.05 + 1e-3 < o,
        };
        if better {
            best = Some((overlap, l, kind));
        }
        let before = reach - d_prev.dot(l).abs();
        if fast && before <= 0.0 {
            let s = -before / (overlap - before);
            let later = match first_touch {
                None => true,
                Some((t, _, _, _)) if kind < 6 => s > t,
                Some((t, _, _, _)) => s > t + 0.05,
            };
            if later {
                first_touch = Some((s, overlap, l, kind));
            }
        }
        true
    };
    if !each_axis(a, b, &mut consider) {
        return None;
    }
    // A pair that has just met (apart a step before) takes the axis they met along, on
    // the side A came from: in a crash deeper than the cars' half height within one
    // step, the axis of least overlap is the vertical one and pushed one car over or
    // through the other. A pair already touching keeps the axis of least overlap.
    let (depth, l, kind, side) = match first_touch {
        Some((_, overlap, l, kind)) => (overlap, l, kind, d_prev.dot(l)),
        None => {
            let (overlap, l, kind) = best?;
            (overlap, l, kind, d.dot(l))
        }
    };
    manifold_along(a, b, l, kind, side, depth)
}

/// Calls `f(l, kind)` for the 15 candidate separating axes of boxes `a` and `b` (unit
/// `l`; `kind` 0..3 a face of A, 3..6 a face of B, 6.. the cross product of A's edge
/// `(kind - 6) / 3` and B's edge `(kind - 6) % 3`, skipped where the edges are parallel)
/// until it returns false; false if it did.
#[inline]
fn each_axis(a: &Obb, b: &Obb, f: &mut impl FnMut(Vec3, usize) -> bool) -> bool {
    for k in 0..3 {
        if !f(a.axes[k], k) || !f(b.axes[k], 3 + k) {
            return false;
        }
    }
    for i in 0..3 {
        for j in 0..3 {
            let l = a.axes[i].cross(b.axes[j]);
            let len = l.length();
            if len > 1e-6 && !f(l * (1.0 / len), 6 + 3 * i + j) {
                return false;
            }
        }
    }
    true
}

/// Where boxes `a` and `b`, apart at the start of the step, first touch within it as A
/// moves by `rel` relative to B (the translation of the step, the attitudes held): the
/// separating-axis test of the translation, in which the boxes touch from the latest
/// time any of the 15 axes begins to overlap until the earliest time one stops. The
/// contact points are those of the boxes a little past that time (up to 1 cm deep along
/// the axis they meet on), taken back to midway between where they meet and where they
/// are now; each one's depth is minus the gap the translation closes before it touches
/// (m, >= 0). None when they stay apart for the whole step.
fn box_box_ahead(a: &Obb, b: &Obb, rel: Vec3) -> Option<Manifold> {
    let d = a.centre - b.centre;
    // The fractions of the step (along `rel`) between which the boxes overlap on every
    // axis so far, and the axis the latest start belongs to: (start, axis, kind,
    // closing along it per step). Edge axes take over only when clearly later (5 % of
    // the step), as in `box_box`.
    let (mut enter, mut exit) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut met: Option<(f64, Vec3, usize, f64)> = None;
    let apart = !each_axis(a, b, &mut |l: Vec3, kind: usize| {
        let reach = a.reach(l) + b.reach(l);
        let (p, q) = (d.dot(l), rel.dot(l));
        // Along `l` they overlap where |p + q s| < reach.
        let (s0, s1) = if q != 0.0 {
            let (u, v) = ((-reach - p) / q, (reach - p) / q);
            (u.min(v), u.max(v))
        } else if p.abs() < reach {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            return false;
        };
        enter = enter.max(s0);
        exit = exit.min(s1);
        let later = match met {
            None => true,
            Some((t, _, _, _)) if kind < 6 => s0 > t,
            Some((t, _, _, _)) => s0 > t + 0.05 || t < 0.0,
        };
        if later {
            met = Some((s0, l, kind, q.abs()));
        }
        // `enter` is not NaN: its start was a finite number or minus infinity.
        enter < exit && enter < 1.0
    });
    if apart || !(enter >= 0.0) {
        return None;
    }
    let (_, l, kind, closing) = met?;
    // A little past the touch, where the face clipping finds points below the face.
    let s = enter + (0.01 / closing).min(0.5 * (exit - enter)).min(1.0 - enter);
    let moved = Obb {
        centre: a.centre + rel * s,
        ..*a
    };
    let side = d.dot(l);
    let depth = reach_overlap(&moved, b, l);
    let mut m = manifold_along(&moved, b, l, kind, side, depth)?;
    // The gap each point closes before it touches: the translation's approach along the
    // normal up to `s`, less how deep it then is.
    let approach = -(rel * s).dot(m.normal);
    let back = rel * (-0.5 * s);
    for (p, depth) in &mut m.points[..m.count] {
        *depth = -(approach - *depth).max(0.0);
        *p += back;
    }
    Some(m)
}

/// How far boxes `a` and `b` overlap along unit `l` (m; < 0 apart).
fn reach_overlap(a: &Obb, b: &Obb, l: Vec3) -> f64 {
    a.reach(l) + b.reach(l) - (a.centre - b.centre).dot(l).abs()
}

/// The contact points of boxes `a` and `b` overlapping along unit axis `l` of `kind`
/// (0..3 a face of A, 3..6 a face of B, 6.. the cross product of A's edge
/// `(kind - 6) / 3` and B's edge `(kind - 6) % 3`), with A on the side of `l` that
/// `side` has the sign of and `depth` the overlap along it (m): a face clipped against
/// the other box's face, or the one point between two edges ([`box_box`]).
fn manifold_along(
    a: &Obb,
    b: &Obb,
    l: Vec3,
    kind: usize,
    side: f64,
    depth: f64,
) -> Option<Manifold> {
    // From B towards A.
    let normal = if side < 0.0 { -l } else { l };
    let mut m = Manifold {
        normal,
        points: [(Vec3::ZERO, 0.0); MAX_PAIR_POINTS],
        count: 0,
    };
    if kind < 3 {
        // A's face is the reference: its outward normal points at B, -normal.
        face_points(a, kind, -normal, b, &mut m);
    } else if kind < 6 {
        face_points(b, kind - 3, normal, a, &mut m);
    } else {
        let (i, j) = ((kind - 6) / 3, (kind - 6) % 3);
        // A's edge along axis i nearest B, B's edge along axis j nearest A.
        let edge = |o: &Obb, axis: usize, towards: Vec3| {
            let mut p = o.centre;
            for k in (0..3).filter(|&k| k != axis) {
                let s = if o.axes[k].dot(towards) < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                p += o.axes[k] * (s * o.half[k]);
            }
            p
        };
        let (pa, ua) = (edge(a, i, -normal), a.axes[i]);
        let (pb, ub) = (edge(b, j, normal), b.axes[j]);
        // Closest points of the two lines, clamped to the edges.
        let r = pa - pb;
        let c = ua.dot(ub);
        let denom = 1.0 - c * c;
        let (e, f) = (ua.dot(r), ub.dot(r));
        let (mut s, mut t) = if denom > 1e-12 {
            ((c * f - e) / denom, (f - c * e) / denom)
        } else {
            (0.0, f)
        };
        s = s.clamp(-a.half[i], a.half[i]);
        t = t.clamp(-b.half[j], b.half[j]);
        let point = (pa + ua * s + pb + ub * t) * 0.5;
        m.points[0] = (point, depth);
        m.count = 1;
    }
    (m.count > 0).then_some(m)
}

/// How far outside a reference face's sides the clipping of [`face_points`] keeps a
/// vertex (m): the faces of two equal boxes side by side at one y lie on each other's
/// side planes, and their corners then fell on either side by rounding, giving 3 points
/// or 2 where the overlap has 4 (and a turn that the pair's symmetry forbids). A
/// nanometre is far above the rounding of coordinates within 1e5 m and far below any
/// length that matters.
const SIDE_SLACK: f64 = 1e-9;

/// Clips the face of box `inc` most opposed to `n` (the outward normal of face `axis`
/// of box `rf`, pointing at `inc`) to that face's four sides, and adds each clipped
/// vertex below the reference face to `m`.
fn face_points(rf: &Obb, axis: usize, n: Vec3, inc: &Obb, m: &mut Manifold) {
    // The incident face: inc's face whose outward normal is most against n.
    let k = (0..3)
        .max_by(|&x, &y| {
            inc.axes[x]
                .dot(n)
                .abs()
                .total_cmp(&inc.axes[y].dot(n).abs())
        })
        .unwrap_or(0);
    let s = if inc.axes[k].dot(n) > 0.0 { -1.0 } else { 1.0 };
    let face = inc.centre + inc.axes[k] * (s * inc.half[k]);
    let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
    let (e1, e2) = (inc.axes[k1] * inc.half[k1], inc.axes[k2] * inc.half[k2]);
    let mut poly = [Vec3::ZERO; MAX_PAIR_POINTS];
    poly[..4].copy_from_slice(&[
        face + e1 + e2,
        face - e1 + e2,
        face - e1 - e2,
        face + e1 - e2,
    ]);
    let mut len = 4;
    // Sutherland-Hodgman against the side planes |(p - c) . u_t| <= h_t.
    for t in [(axis + 1) % 3, (axis + 2) % 3] {
        for sign in [1.0, -1.0] {
            let u = rf.axes[t] * sign;
            let limit = rf.half[t] + SIDE_SLACK + u.dot(rf.centre);
            let mut out = [Vec3::ZERO; MAX_PAIR_POINTS];
            let mut out_len = 0;
            for v in 0..len {
                let (p, q) = (poly[v], poly[(v + 1) % len]);
                let (dp, dq) = (u.dot(p) - limit, u.dot(q) - limit);
                if dp <= 0.0 && out_len < MAX_PAIR_POINTS {
                    out[out_len] = p;
                    out_len += 1;
                }
                if (dp < 0.0) != (dq < 0.0) && dp != dq && out_len < MAX_PAIR_POINTS {
                    out[out_len] = p + (q - p) * (dp / (dp - dq));
                    out_len += 1;
                }
            }
            poly = out;
            len = out_len;
            if len == 0 {
                return;
            }
        }
    }
    // Depth below the reference face: the face is at h along n from the centre.
    let plane = rf.half[axis] + n.dot(rf.centre);
    for (v, &p) in poly[..len].iter().enumerate() {
        let depth = plane - n.dot(p);
        // A vertex on a side plane can come back as itself and as a crossing a
        // rounding error away: one point, not two.
        let repeat = poly[..v].iter().any(|&q| (q - p).length_squared() < 1e-12);
        if depth > 0.0 && !repeat {
            m.points[m.count] = (p + n * (0.5 * depth), depth);
            m.count += 1;
        }
    }
}

/// Adds the contact of cars A and B (models and poses) to `out[0]` (on A) and `out[1]`
/// (on B) and says where they touched in `touch`; returns the number of contact points.
fn add_pair_contact(
    ma: &VehicleModel,
    pa: &Pose,
    mb: &VehicleModel,
    pb: &Pose,
    dt: f64,
    out: &mut [Wrench; 2],
    touch: &mut Touch,
) -> u32 {
    let rel = (pa.velocity - pb.velocity) * dt;
    let (oa, ob) = (Obb::of(ma, pa), Obb::of(mb, pb));
    let Some(m) = box_box(&oa, &ob, rel, dt) else {
        // Apart: a pair meeting faster than `IMPACT_SPEED` may still meet within the
        // step.
        if rel.length() > IMPACT_SPEED * dt {
            if let Some(m) = box_box_ahead(&oa, &ob, rel) {
                return add_speculative_contact(ma, pa, mb, pb, &m, dt, out, touch);
            }
        }
        return 0;
    };
    let count = m.count;
    let n = m.normal;
    let (a, b) = (body_of(ma, pa), body_of(mb, pb));
    // Springs and dampers in series.
    let series = |x: f64, y: f64| if x + y > 0.0 { x * y / (x + y) } else { 0.0 };
    let spring = series(ma.chassis_spring, mb.chassis_spring);
    let damper = series(ma.chassis_damper, mb.chassis_damper);
    // The mass of the pair at a point along a direction: the impulse that changes the
    // two points' relative velocity along it by 1 m/s.
    let pair_mass = |p: Vec3, u: Vec3| {
        let (ea, eb) = (a.effective_mass(p, u), b.effective_mass(p, u));
        ea * eb / (ea + eb)
    };
    let share = dt * count as f64;
    // First pass, as the chassis contact: the spring up to its depth and the damper,
    // the damper taken implicitly over the pair's points (`implicit_damped_approach`)
    // and bounded by the stop of the approach within the step, the force never less
    // than that stop. Explicit, the dampers of a car resting on another's roof
    // overshot at 1/60 s and it rocked for good (the buggy on a buggy at 0.5 rad/s, an
    // SUV on a buggy at 1.9 rad/s, sliding 1.2 m in 20 s).
    //
    // The force is also bounded so that it alone never separates the two faster than
    // `MAX_PUSH_SPEED` by the step's end, plus the upper car's weight along the normal
    // while the pair is not yet separating (the allowance fades out on the way to that
    // speed). Box2D v3 bounds its contacts' push-out the same way
    // (`b2WorldDef::maxContactPushSpeed`). Without the bound, cars that spawn or are
    // teleported overlapping past the springs' working depth were thrown apart by the
    // full spring, and the implicit dampers, unlike the explicit ones, did not cancel it:
    // of the bench's 16 384 sedans spawned 2.8 m apart, 2 964 climbed more than 3 m over
    // the others within 38 frames at 1/60 s.
    let mut normals = [0.0; MAX_PAIR_POINTS];
    // Each point's relative velocity along the normal (m/s, < 0 approaching) and the
    // pair's mass there along it (kg).
    let mut vn = [0.0; MAX_PAIR_POINTS];
    let mut mass = [0.0; MAX_PAIR_POINTS];
    for (k, &(point, _)) in m.points[..count].iter().enumerate() {
        vn[k] = (a.point_velocity(point) - b.point_velocity(point)).dot(n);
        mass[k] = pair_mass(point, n);
    }
    *touch = Touch::of(&m, &vn[..count]);
    let k_mat = pair_inverse_mass(&a, &b, &m);
    // The dampers see the approach at the end of the step under the pair's springs too
    // (each point's relative velocity along the normal after the springs' impulses over
    // the step, through K), as the chassis contact's dampers see its springs'.
    let (ga, gb) = (ma.params().gravity_w, mb.params().gravity_w);
    // The upper car's weight along the normal, per point: A's for n.z > 0, B's below.
    let hold = (ma.params().mass * (-ga.dot(n)).max(0.0) + mb.params().mass * gb.dot(n).max(0.0))
        / count as f64;
    let springs: [f64; MAX_PAIR_POINTS] = core::array::from_fn(|k| {
        if k < count {
            spring * m.points[k].1.min(CHASSIS_SPRING_DEPTH) - hold
        } else {
            0.0
        }
    });
    let sprung: [f64; MAX_PAIR_POINTS] = core::array::from_fn(|i| {
        vn[i] + dt * (0..count).map(|j| k_mat[i][j] * springs[j]).sum::<f64>()
    });
    let damped = implicit_damped_approach(&k_mat, &sprung, count, damper, dt);
    // The inelastic stops of the approach within the step (N). In an impact (a point
    // approaching faster than `IMPACT_SPEED`) they are worked out together, as the
    // chassis contact's are: shared point by point (each point's own stop over the
    // number of points), they took out only part of the approach a step, since a point
    // off the line of the centres sees less than the pair's mass; two sedans closing at
    // 60 m/s then still closed at 25 m/s after the first step, and at 1/60 s one passed
    // through the other. Slower contacts keep the shared stops, which leave resting
    // to the springs.
    let stops: [f64; MAX_PAIR_POINTS] = if vn[..count].iter().any(|&v| -v > IMPACT_SPEED) {
        let dv = vn.map(|v| (-v).max(0.0));
        let mut lambda = [0.0; MAX_PAIR_POINTS];
        crate::math::projected_gauss_seidel(&k_mat, &dv, count, JOINT_STOP_SWEEPS, &mut lambda);
        lambda.map(|l| l / dt)
    } else {
        core::array::from_fn(|k| {
            if k < count && vn[k] < 0.0 {
                mass[k] * -vn[k] / share
            } else {
                0.0
            }
        })
    };
    for (k, (fn_k, &(_, depth))) in normals.iter_mut().zip(&m.points[..count]).enumerate() {
        let (vn, stop, mass) = (vn[k], stops[k], mass[k]);
        let push = mass * (MAX_PUSH_SPEED - vn) / share
            + hold * (1.0 - vn / MAX_PUSH_SPEED).clamp(0.0, 1.0);
        *fn_k = (spring * depth.min(CHASSIS_SPRING_DEPTH) + (-damper * damped[k]).min(stop))
            .min(push)
            .max(stop)
            .max(0.0);
    }
    // Static friction also holds the upper car's weight along the contact, as the
    // chassis contact holds the body's on a slope: the lower car is taken as held by
    // what is under it, and the upper one is the car the normal pushes up (A for
    // n.z > 0), weighted by n.z so that side-by-side contacts hold no weight. Friction
    // that only stopped the sliding let the weight back every step, and a car resting
    // on another's slightly pitched roof crept (1.4e-4 m/s for the sedan at 1/240 s).
    let weight = gb.reject_from(n) * (mb.params().mass * (-n.z).max(0.0))
        - ga.reject_from(n) * (ma.params().mass * n.z.max(0.0));
    add_pair_forces(ma, mb, &a, &b, &m, &normals, weight, share, out);
    count as u32
}

/// Adds to `out` (A's wrench, then B's) the normal forces `normals` (N, along
/// `m.normal` on A, one per point of `m`) and each point's friction: what stops the
/// sliding between the two within the step (`share`: dt times the number of points)
/// and holds its share (by normal force) of `weight`, the force on A that holds the
/// upper car's weight along the contact (N, world), at most the friction coefficient
/// (the geometric mean of the two cars', as Box2D's `b2MixFriction` mixes them) times
/// the normal force.
#[allow(clippy::too_many_arguments)]
fn add_pair_forces(
    ma: &VehicleModel,
    mb: &VehicleModel,
    a: &BodyFrame,
    b: &BodyFrame,
    m: &Manifold,
    normals: &[f64; MAX_PAIR_POINTS],
    weight: Vec3,
    share: f64,
    out: &mut [Wrench; 2],
) {
    let n = m.normal;
    let count = m.count;
    let friction = (ma.params().chassis_friction * mb.params().chassis_friction).sqrt();
    let pair_mass = |p: Vec3, u: Vec3| {
        let (ea, eb) = (a.effective_mass(p, u), b.effective_mass(p, u));
        ea * eb / (ea + eb)
    };
    let total: f64 = normals[..count].iter().sum();
    for (&(point, _), &fn_) in m.points[..count].iter().zip(normals) {
        let v = a.point_velocity(point) - b.point_velocity(point);
        let mut tangential = if total > 0.0 {
            weight * (fn_ / total)
        } else {
            Vec3::ZERO
        };
        let v_t = v.reject_from(n);
        let slide = v_t.length();
        if slide > 0.0 {
            let dir = v_t * (1.0 / slide);
            tangential -= dir * (pair_mass(point, dir) * slide / share);
        }
        let limit = friction * fn_;
        let mag = tangential.length();
        if mag > limit {
            tangential *= limit / mag;
        }
        let f = n * fn_ + tangential;
        out[0].add_at(f, point, a.position);
        out[1].add_at(-f, point, b.position);
    }
}

/// Adds the speculative contact of cars A and B, apart at the start of the step but
/// meeting within it at the points of `m` ([`box_box_ahead`]: minus each one's depth
/// is the gap it closes before it touches), to `out[0]` (on A) and `out[1]` (on B);
/// returns the number of contact points (0 when the points' velocities do not close
/// their gaps). The stops are the impact's joint ones ([`add_pair_contact`]), of only
/// the approach that would carry each point past its gap by the end of the step
/// (Box2D's speculative contact, and the chassis contact's points ahead): the pair
/// arrives touching, at the speed the stops leave, and the contact of the next step
/// takes it from there. No spring or damper acts, since nothing overlaps, and the
/// friction holds no weight. Without this, a car driven into another's side at 45-60
/// m/s at 1/30 s travelled up to a car's width in the step before they first
/// overlapped, and ended inside or beyond it.
#[allow(clippy::too_many_arguments)]
fn add_speculative_contact(
    ma: &VehicleModel,
    pa: &Pose,
    mb: &VehicleModel,
    pb: &Pose,
    m: &Manifold,
    dt: f64,
    out: &mut [Wrench; 2],
    touch: &mut Touch,
) -> u32 {
    let count = m.count;
    let n = m.normal;
    let (a, b) = (body_of(ma, pa), body_of(mb, pb));
    let mut dv = [0.0; MAX_PAIR_POINTS];
    let mut vn = [0.0; MAX_PAIR_POINTS];
    for (k, &(point, depth)) in m.points[..count].iter().enumerate() {
        vn[k] = (a.point_velocity(point) - b.point_velocity(point)).dot(n);
        dv[k] = (-vn[k] + depth / dt).max(0.0);
    }
    if dv[..count].iter().all(|&v| v <= 0.0) {
        return 0;
    }
    *touch = Touch::of(m, &vn[..count]);
    let k_mat = pair_inverse_mass(&a, &b, m);
    let mut lambda = [0.0; MAX_PAIR_POINTS];
    crate::math::projected_gauss_seidel(&k_mat, &dv, count, JOINT_STOP_SWEEPS, &mut lambda);
    let normals = lambda.map(|l| l / dt);
    add_pair_forces(
        ma,
        mb,
        &a,
        &b,
        m,
        &normals,
        Vec3::ZERO,
        dt * count as f64,
        out,
    );
    count as u32
}

/// The fastest two chassis in contact are pushed apart (m/s): a pair's normal force
/// alone never separates its points faster than this by the end of a step. 2 m/s is
/// about the speed at which the explicit pair dampers used to cancel the springs (2.3
/// m/s for two sedans). Measured with `examples/contact_limits.rs` at 1/60 s: from 2 to 3
/// m/s no car of the bench's crowd climbs onto another and no stack of two presets
/// rocks; at 4 m/s 369 of the crowd climb, at 1 m/s an SUV on a buggy rocks at 0.07 rad/s.
const MAX_PUSH_SPEED: f64 = 2.0;

/// The pair's inverse mass seen by its contact points along the normal `n`: the
/// relative velocity along `n` that a unit impulse pair (+n on A, -n on B) at point `j`
/// gives point `i`, `K_ij = 1 / m_a + 1 / m_b + (r_ai x n) . I_a^-1 (r_aj x n) +
/// (r_bi x n) . I_b^-1 (r_bj x n)`, in the first `m.count` rows and columns.
fn pair_inverse_mass(a: &BodyFrame, b: &BodyFrame, m: &Manifold) -> PairMatrix {
    let n = m.normal;
    let count = m.count;
    let mut ra = [Vec3::ZERO; MAX_PAIR_POINTS];
    let mut rb = [Vec3::ZERO; MAX_PAIR_POINTS];
    for (k, &(p, _)) in m.points[..count].iter().enumerate() {
        ra[k] = (p - a.position).cross(n);
        rb[k] = (p - b.position).cross(n);
    }
    let mut k_mat = [[0.0; MAX_PAIR_POINTS]; MAX_PAIR_POINTS];
    for i in 0..count {
        let (wa, wb) = (a.inv_inertia.mul_vec(ra[i]), b.inv_inertia.mul_vec(rb[i]));
        for j in 0..count {
            k_mat[i][j] = a.inv_mass + b.inv_mass + wa.dot(ra[j]) + wb.dot(rb[j]);
        }
    }
    k_mat
}

/// An inverse mass matrix over a pair's contact points (s/kg seen along the normal).
type PairMatrix = [[f64; MAX_PAIR_POINTS]; MAX_PAIR_POINTS];

/// The relative normal velocity (m/s) of each contact point of a pair at the end of the
/// step under the pair's dampers alone (damper `c` at each point), taken implicitly as
/// the chassis contact takes its own: with `K` the pair's inverse mass seen by the
/// points along the normal ([`pair_inverse_mass`]), backward Euler gives
/// `v' = (I + c dt K)^-1 v`, stable at any step and the explicit damper as dt -> 0.
fn implicit_damped_approach(
    k_mat: &PairMatrix,
    vn: &[f64; MAX_PAIR_POINTS],
    count: usize,
    c: f64,
    dt: f64,
) -> [f64; MAX_PAIR_POINTS] {
    let mut sys = [[0.0; MAX_PAIR_POINTS + 1]; MAX_PAIR_POINTS];
    for i in 0..count {
        sys[i][MAX_PAIR_POINTS] = vn[i];
        for j in 0..count {
            sys[i][j] = c * dt * k_mat[i][j] + if i == j { 1.0 } else { 0.0 };
        }
    }
    // I + (c dt) K with K positive semi-definite is never singular.
    let x = crate::math::solve_augmented(&mut sys, count);
    core::array::from_fn(|k| x[k])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Quat;
    use crate::params::VehicleParams;

    #[test]
    fn the_insertion_sort_gives_the_full_sorts_order_or_hands_over() {
        // Keys with ties, broken by the value itself as the batch breaks them by row.
        let key = |r: u32| (r * 7919 % 13) as f64;
        let before = |a: u32, b: u32| key(a).total_cmp(&key(b)).then(a.cmp(&b)).is_lt();
        let mut want: Vec<u32> = (0..200).collect();
        want.sort_unstable_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
        // From a nearly sorted order (two neighbours swapped every 10): sorted exactly.
        let mut near = want.clone();
        for k in (0..190).step_by(10) {
            near.swap(k, k + 1);
        }
        assert!(insertion_sort(&mut near, 4 * 200, before));
        assert_eq!(near, want);
        // From the reverse order the budget runs out, leaving a permutation.
        let mut far: Vec<u32> = want.iter().rev().copied().collect();
        assert!(!insertion_sort(&mut far, 4 * 200, before));
        far.sort_unstable();
        assert_eq!(far, (0..200).collect::<Vec<u32>>());
    }

    #[test]
    fn the_strip_sweep_finds_every_touching_pair_once() {
        // 300 cars of three sizes dropped at random positions and attitudes in a
        // 40 m x 40 m x 3 m box, so that many touch, some across strip boundaries: the
        // contact points per row equal those of testing every pair (a pair missed or met
        // twice would change a count), and the forces agree to rounding (they are
        // summed in another order). Slow (up to 0.5 m/s along each axis at 1/240 s),
        // then fast (up to 30 m/s at 1/30 s, a metre a step), where pairs apart at the
        // start of the step meet within it, which only their swept boxes find, and the
        // strips widen to hold them.
        let (models, width, _) = strip_sweep_against_every_pair(1.0, 1.0 / 240.0);
        // At most the least width plus twice the largest travel along y (2 mm): a box
        // tilted so its diagonal lies near y reaches almost the least width unswept.
        assert!(
            width <= strip_width(&models) + 2.0 * 0.5 / 240.0 * 1.001,
            "width {width}"
        );
        let (models, width, ahead) = strip_sweep_against_every_pair(60.0, 1.0 / 30.0);
        assert!(width > strip_width(&models), "width {width}");
        assert!(ahead > 10, "{ahead} pairs met within the step");
    }

    /// [`the_strip_sweep_finds_every_touching_pair_once`] with velocities up to
    /// `speed / 2` m/s along each axis at step `dt`: the models, the strips' width and
    /// how many pairs, apart at the start, met within the step.
    fn strip_sweep_against_every_pair(speed: f64, dt: f64) -> (Vec<VehicleModel>, f64, usize) {
        let models: Vec<VehicleModel> = [
            VehicleParams::sedan(),
            VehicleParams::suv(),
            VehicleParams::buggy(),
        ]
        .map(|p| VehicleModel::new(p).unwrap())
        .to_vec();
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 300;
        let model_of: Vec<u32> = (0..n).map(|i| (i % 3) as u32).collect();
        let bodies: Vec<(Vec3, Mat3, Vec3, Vec3)> = (0..n)
            .map(|_| {
                let p = Vec3::new(40.0 * rnd() - 20.0, 40.0 * rnd() - 20.0, 3.0 * rnd());
                let q = Quat::from_yaw_pitch_roll(6.3 * rnd(), rnd() - 0.5, rnd() - 0.5);
                let v = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * speed;
                (p, q.to_mat3(), v, Vec3::ZERO)
            })
            .collect();
        let mut vc = VehicleContacts::for_rows(n);
        vc.compute(&models, &model_of, &|row| bodies[row], dt);
        let width = vc.width;
        let strips: std::collections::BTreeSet<i64> = vc.bounds.iter().map(|p| p.strip).collect();
        assert!(strips.len() >= 6, "{} strips of {width} m", strips.len());

        let mut points = vec![0u32; n];
        let mut wrenches = vec![Wrench::default(); n];
        let mut ahead = 0;
        for a in 0..n {
            for b in a + 1..n {
                let (ma, mb) = (&models[model_of[a] as usize], &models[model_of[b] as usize]);
                let mut pair = [Wrench::default(); 2];
                let count = add_pair_contact(
                    ma,
                    &Pose::of(ma, bodies[a]),
                    mb,
                    &Pose::of(mb, bodies[b]),
                    dt,
                    &mut pair,
                    &mut Touch::default(),
                );
                let (oa, ob) = (
                    Obb::of(ma, &Pose::of(ma, bodies[a])),
                    Obb::of(mb, &Pose::of(mb, bodies[b])),
                );
                let apart = (0..3).any(|k| {
                    reach_overlap(&oa, &ob, oa.axes[k]) <= 0.0
                        || reach_overlap(&oa, &ob, ob.axes[k]) <= 0.0
                });
                ahead += usize::from(count > 0 && apart);
                points[a] += count;
                points[b] += count;
                wrenches[a].force += pair[0].force;
                wrenches[b].force += pair[1].force;
            }
        }
        assert!(
            points.iter().filter(|&&c| c > 0).count() > n / 3,
            "too few cars touch for the test to mean much"
        );
        assert_eq!(vc.points, points);
        for (got, want) in vc.wrenches.iter().zip(&wrenches) {
            let err = (got.force - want.force).length();
            assert!(
                err <= 1e-9 * (1.0 + want.force.length()),
                "{got:?} {want:?}"
            );
        }
        (models, width, ahead)
    }

    #[test]
    fn a_pair_takes_the_488_bytes_reserve_contact_pairs_quotes() {
        // Two u32 rows and a u32 count (padded to 16), two force-and-torque wrenches,
        // the touch's normal, point, depth and approach.
        assert_eq!(core::mem::size_of::<Pair>(), 16 + 2 * 48 + 64);
        // The report's entry: rows, steps and points, the impulse and the touch; kept
        // three times (the report, the step's pairs, the merge).
        assert_eq!(core::mem::size_of::<Reported>(), 16 + 24 + 64);
        assert_eq!(
            core::mem::size_of::<Pair>() + 3 * core::mem::size_of::<Reported>(),
            488
        );
    }

    #[test]
    fn the_broad_phase_records_take_the_72_bytes_the_docs_quote() {
        // Swept box (6 f64), unswept key (2 f64) and strip; the sweep's copy has the
        // key's x and the row (padded).
        assert_eq!(core::mem::size_of::<Bounds>(), 72);
        assert_eq!(core::mem::size_of::<SweepBox>(), 72);
    }

    #[test]
    fn removing_rows_keeps_the_order_a_permutation_of_the_rows() {
        let mut vc = VehicleContacts::for_rows(6);
        vc.order = vec![3, 0, 5, 1, 4, 2];
        vc.swap_remove_row(1); // row 5 moves into row 1
        assert_eq!(vc.order, vec![3, 0, 1, 4, 2]);
        vc.swap_remove_row(4); // the last row itself
        assert_eq!(vc.order, vec![3, 0, 1, 2]);
        vc.push_row();
        assert_eq!(vc.order, vec![3, 0, 1, 2, 4]);
        assert_eq!((vc.points.len(), vc.wrenches.len()), (5, 5));
    }

    fn pose(model: &VehicleModel, position: Vec3, yaw: f64, velocity: Vec3) -> Pose {
        let rotation = Quat::from_yaw_pitch_roll(yaw, 0.0, 0.0).to_mat3();
        Pose::of(model, (position, rotation, velocity, Vec3::ZERO))
    }

    #[test]
    fn boxes_overlapping_face_to_face_touch_at_the_four_corners_of_the_overlap() {
        // Two aligned sedans, B 5 cm into A's front and 0.5 m to its left: the manifold
        // is the overlap rectangle's 4 corners, each 5 cm deep, pushing A back (-x).
        let m = VehicleModel::new(VehicleParams::sedan()).unwrap();
        let len = 2.0 * m.chassis_half_b.x;
        let a = Obb::of(&m, &pose(&m, Vec3::ZERO, 0.0, Vec3::ZERO));
        let b = Obb::of(
            &m,
            &pose(&m, Vec3::new(len - 0.05, 0.5, 0.0), 0.0, Vec3::ZERO),
        );
        let c = box_box(&a, &b, Vec3::ZERO, 1.0).unwrap();
        assert!(
            (c.normal + Vec3::X).length() < 1e-12,
            "normal {:?}",
            c.normal
        );
        assert_eq!(c.count, 4);
        for &(p, depth) in &c.points[..4] {
            assert!((depth - 0.05).abs() < 1e-9, "depth {depth}");
            // On the overlap's y range [0.5 - hy, hy] at its corners.
            let y = p.y - a.centre.y;
            let hy = m.chassis_half_b.y;
            assert!(
                (y - hy).abs() < 1e-9 || (y - (0.5 - hy)).abs() < 1e-9,
                "y {y}"
            );
        }
        // Apart by 1 cm: nothing.
        let far = Obb::of(
            &m,
            &pose(&m, Vec3::new(len + 0.01, 0.5, 0.0), 0.0, Vec3::ZERO),
        );
        assert!(box_box(&a, &far, Vec3::ZERO, 1.0).is_none());
    }

    #[test]
    fn crossed_boxes_touch_edge_to_edge_at_one_point() {
        // B above A, turned 90 degrees and rolled 45 degrees, so its lowest edge lies
        // across A's roof 2 cm deep: the least overlap is along A's z, and the points
        // are the ends of that edge inside A's roof (1 or 2), each 2 cm deep.
        let m = VehicleModel::new(VehicleParams::sedan()).unwrap();
        let h = m.chassis_half_b;
        let a = Obb::of(&m, &pose(&m, Vec3::ZERO, 0.0, Vec3::ZERO));
        let mut pb = pose(&m, Vec3::ZERO, 0.0, Vec3::ZERO);
        pb.rotation = Quat::from_yaw_pitch_roll(
            core::f64::consts::FRAC_PI_2,
            0.0,
            core::f64::consts::FRAC_PI_4,
        )
        .to_mat3();
        let lowest = (h.y + h.z) * core::f64::consts::FRAC_1_SQRT_2;
        pb.centre = a.centre + Vec3::new(0.0, 0.0, h.z + lowest - 0.02);
        let b = Obb::of(&m, &pb);
        let c = box_box(&a, &b, Vec3::ZERO, 1.0).unwrap();
        assert!(
            (c.normal + Vec3::Z).length() < 1e-9,
            "A pushed down: {:?}",
            c.normal
        );
        assert!((1..=2).contains(&c.count), "{} points", c.count);
        for &(_, depth) in &c.points[..c.count] {
            assert!((depth - 0.02).abs() < 1e-9, "depth {depth}");
        }
    }

    #[test]
    fn a_pair_force_is_equal_and_opposite() {
        // Two sedans nose to tail, 5 cm overlapped, closing at 2 m/s: the forces on
        // the two sum to zero (rounding only), and so do the torques about one point.
        let m = VehicleModel::new(VehicleParams::sedan()).unwrap();
        let len = 2.0 * m.chassis_half_b.x;
        let pa = pose(&m, Vec3::ZERO, 0.0, Vec3::new(1.0, 0.0, 0.0));
        let pb = pose(
            &m,
            Vec3::new(len - 0.05, 0.3, 0.0),
            0.1,
            Vec3::new(-1.0, 0.0, 0.0),
        );
        let mut out = [Wrench::default(); 2];
        let count = add_pair_contact(
            &m,
            &pa,
            &m,
            &pb,
            1.0 / 240.0,
            &mut out,
            &mut Touch::default(),
        );
        assert!(count > 0);
        let f = out[0].force + out[1].force;
        assert!(f.length() < 1e-9 * out[0].force.length(), "net force {f:?}");
        // Torque about the world origin: each torque about its own centre of mass plus
        // r x F for the force moved there.
        let t = out[0].torque
            + pa.position.cross(out[0].force)
            + out[1].torque
            + pb.position.cross(out[1].force);
        assert!(
            t.length() < 1e-9 * out[0].force.length() * len,
            "net torque {t:?}"
        );
        // A is pushed back (-x), B forward.
        assert!(out[0].force.x < 0.0 && out[1].force.x > 0.0);
    }
}
