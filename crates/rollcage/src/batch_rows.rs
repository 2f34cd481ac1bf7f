//! How a [`crate::Batch`] stores its vehicles: a full [`VehicleState`] per row (736 B),
//! or, for a batch told not to keep the wheels' world vectors, a [`CompactState`]
//! (416 B).
//!
//! 608 B of a [`VehicleState`] are per-wheel outputs of the last step, and the step reads
//! none of them back but the wheel spin. The compact row keeps every number of the state
//! except the three world vectors of each wheel (contact point, ground normal, tyre
//! force), with the four contact flags packed into one word. [`Row::expand`] and
//! [`Row::pack`] convert without rounding, so a compact batch's trajectories are
//! bit-identical to a full one's and to single vehicles'. A full row is stepped in place;
//! a compact one is expanded into a state on the stack, stepped, and packed back.

use crate::controls::Controls;
use crate::math::{Quat, Vec3};
use crate::model::VehicleModel;
use crate::params::WHEEL_COUNT;
use crate::rigid_body::Wrench;
use crate::state::{VehicleState, WheelState};
use crate::step::{step_n_unchecked, step_with_external_unchecked, Steering};
use crate::terrain::Terrain;

/// The scalars of one wheel's [`WheelState`] (same names, units and signs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CompactWheel {
    /// Spring compression (m).
    pub(crate) compression: f64,
    /// Mount to wheel centre along body -z (m).
    pub(crate) suspension_length: f64,
    /// Normal load (N).
    pub(crate) load: f64,
    /// Kf of the ground under the wheel (1).
    pub(crate) surface_friction: f64,
    /// Share of the friction limit in use (1).
    pub(crate) friction_used: f64,
    /// Slip angle (rad).
    pub(crate) slip_angle: f64,
    /// Road-wheel steering angle (rad, positive = left).
    pub(crate) steer_angle: f64,
    /// Rotation about the axle (rad).
    pub(crate) spin_angle: f64,
    /// Angular speed about the axle (rad/s).
    pub(crate) spin_rate: f64,
}

/// Every number of a [`VehicleState`] but the per-wheel world vectors: the row of a
/// batch that does not keep them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CompactState {
    /// Centre of mass (m, world).
    pub(crate) position_w: Vec3,
    /// Body to world, unit quaternion.
    pub(crate) rotation_wb: Quat,
    /// Centre-of-mass velocity (m/s, world).
    pub(crate) velocity_w: Vec3,
    /// Angular velocity (rad/s, world).
    pub(crate) angular_velocity_w: Vec3,
    /// Since the last ground contact (s).
    pub(crate) airborne_time: f64,
    /// Simulated time (s).
    pub(crate) time: f64,
    /// Per wheel, FL, FR, RL, RR.
    pub(crate) wheels: [CompactWheel; WHEEL_COUNT],
    /// Chassis points touching (count).
    pub(crate) chassis_contacts: u32,
    /// Bit i set: wheel i touched the ground in the last step.
    pub(crate) in_contact: u32,
}

/// What the wheels' world vectors read as in a state expanded from a compact row.
const NOT_KEPT: Vec3 = Vec3::new(f64::NAN, f64::NAN, f64::NAN);

/// One row of a batch: what [`Rows`] holds and the batch steps and reads.
pub(crate) trait Row: Copy + Send + Sync {
    /// The row of `s`.
    fn pack(s: &VehicleState) -> Self;
    /// The row as a full state.
    fn expand(&self) -> VehicleState;
    /// `n` steps, as [`step_n_unchecked`] (the same bits).
    fn step_n(&mut self, model: &VehicleModel, terrain: &Terrain, c: &Controls, dt: f64, n: u32);
    /// One step with `external` added to its forces, as
    /// [`step_with_external_unchecked`].
    fn step_with_external(
        &mut self,
        model: &VehicleModel,
        terrain: &Terrain,
        c: &Controls,
        steering: &Steering,
        dt: f64,
        external: Option<&Wrench>,
    );
    /// `g` of the row as a full state (the row itself when it is one).
    fn with_state<U>(&self, g: impl FnOnce(&VehicleState) -> U) -> U;
    /// Position (m, world), orientation, velocity (m/s, world), angular velocity (rad/s,
    /// world).
    fn body(&self) -> (Vec3, Quat, Vec3, Vec3);
    /// Airborne time (s), time (s), chassis contacts (count).
    fn clocks(&self) -> (f64, f64, u32);
    /// Whether wheel `i` touched the ground in the last step.
    fn in_contact(&self, i: usize) -> bool;
    /// The scalars of wheel `i`.
    fn wheel(&self, i: usize) -> CompactWheel;
}

impl CompactWheel {
    #[inline]
    fn of(w: &WheelState) -> CompactWheel {
        CompactWheel {
            compression: w.compression,
            suspension_length: w.suspension_length,
            load: w.load,
            surface_friction: w.surface_friction,
            friction_used: w.friction_used,
            slip_angle: w.slip_angle,
            steer_angle: w.steer_angle,
            spin_angle: w.spin_angle,
            spin_rate: w.spin_rate,
        }
    }
}

impl Row for VehicleState {
    #[inline]
    fn pack(s: &VehicleState) -> Self {
        *s
    }
    #[inline]
    fn expand(&self) -> VehicleState {
        *self
    }
    #[inline]
    fn step_n(&mut self, model: &VehicleModel, terrain: &Terrain, c: &Controls, dt: f64, n: u32) {
        step_n_unchecked(model, terrain, self, c, dt, n);
    }
    #[inline]
    fn step_with_external(
        &mut self,
        model: &VehicleModel,
        terrain: &Terrain,
        c: &Controls,
        steering: &Steering,
        dt: f64,
        external: Option<&Wrench>,
    ) {
        step_with_external_unchecked(model, terrain, self, c, steering, dt, external);
    }
    #[inline]
    fn with_state<U>(&self, g: impl FnOnce(&VehicleState) -> U) -> U {
        g(self)
    }
    #[inline]
    fn body(&self) -> (Vec3, Quat, Vec3, Vec3) {
        (
            self.position_w,
            self.rotation_wb,
            self.velocity_w,
            self.angular_velocity_w,
        )
    }
    #[inline]
    fn clocks(&self) -> (f64, f64, u32) {
        (self.airborne_time, self.time, self.chassis_contacts)
    }
    #[inline]
    fn in_contact(&self, i: usize) -> bool {
        self.wheels[i].in_contact
    }
    #[inline]
    fn wheel(&self, i: usize) -> CompactWheel {
        CompactWheel::of(&self.wheels[i])
    }
}

impl Row for CompactState {
    #[inline]
    fn pack(s: &VehicleState) -> CompactState {
        let mut in_contact = 0;
        for (i, w) in s.wheels.iter().enumerate() {
            in_contact |= u32::from(w.in_contact) << i;
        }
        CompactState {
            position_w: s.position_w,
            rotation_wb: s.rotation_wb,
            velocity_w: s.velocity_w,
            angular_velocity_w: s.angular_velocity_w,
            airborne_time: s.airborne_time,
            time: s.time,
            wheels: core::array::from_fn(|i| CompactWheel::of(&s.wheels[i])),
            chassis_contacts: s.chassis_contacts,
            in_contact,
        }
    }

    /// The full state, with NaN in the wheels' world vectors.
    #[inline]
    fn expand(&self) -> VehicleState {
        let wheels = core::array::from_fn(|i| {
            let c = &self.wheels[i];
            WheelState {
                in_contact: self.in_contact(i),
                compression: c.compression,
                suspension_length: c.suspension_length,
                load: c.load,
                contact_point_w: NOT_KEPT,
                contact_normal_w: NOT_KEPT,
                surface_friction: c.surface_friction,
                tyre_force_w: NOT_KEPT,
                friction_used: c.friction_used,
                slip_angle: c.slip_angle,
                steer_angle: c.steer_angle,
                spin_angle: c.spin_angle,
                spin_rate: c.spin_rate,
            }
        });
        VehicleState {
            position_w: self.position_w,
            rotation_wb: self.rotation_wb,
            velocity_w: self.velocity_w,
            angular_velocity_w: self.angular_velocity_w,
            wheels,
            chassis_contacts: self.chassis_contacts,
            airborne_time: self.airborne_time,
            time: self.time,
        }
    }

    #[inline]
    fn step_n(&mut self, model: &VehicleModel, terrain: &Terrain, c: &Controls, dt: f64, n: u32) {
        let mut s = self.expand();
        step_n_unchecked(model, terrain, &mut s, c, dt, n);
        *self = CompactState::pack(&s);
    }
    #[inline]
    fn step_with_external(
        &mut self,
        model: &VehicleModel,
        terrain: &Terrain,
        c: &Controls,
        steering: &Steering,
        dt: f64,
        external: Option<&Wrench>,
    ) {
        let mut s = self.expand();
        step_with_external_unchecked(model, terrain, &mut s, c, steering, dt, external);
        *self = CompactState::pack(&s);
    }
    #[inline]
    fn with_state<U>(&self, g: impl FnOnce(&VehicleState) -> U) -> U {
        g(&self.expand())
    }
    #[inline]
    fn body(&self) -> (Vec3, Quat, Vec3, Vec3) {
        (
            self.position_w,
            self.rotation_wb,
            self.velocity_w,
            self.angular_velocity_w,
        )
    }
    #[inline]
    fn clocks(&self) -> (f64, f64, u32) {
        (self.airborne_time, self.time, self.chassis_contacts)
    }
    #[inline]
    fn in_contact(&self, i: usize) -> bool {
        self.in_contact & (1 << i) != 0
    }
    #[inline]
    fn wheel(&self, i: usize) -> CompactWheel {
        self.wheels[i]
    }
}

/// The rows of a batch, full or compact.
#[derive(Clone, Debug)]
pub(crate) enum Rows {
    /// Every number of every state.
    Full(Vec<VehicleState>),
    /// Without the wheels' world vectors.
    Compact(Vec<CompactState>),
}

/// Runs `$body` with `$v` bound to the row vector, whichever kind it is.
macro_rules! each {
    ($rows:expr, $v:ident => $body:expr) => {
        match $rows {
            Rows::Full($v) => $body,
            Rows::Compact($v) => $body,
        }
    };
}
pub(crate) use each;

impl Rows {
    /// Number of rows.
    pub(crate) fn len(&self) -> usize {
        each!(self, v => v.len())
    }
    /// Whether the rows keep the wheels' world vectors.
    pub(crate) fn full(&self) -> bool {
        matches!(self, Rows::Full(_))
    }
    /// Room for `additional` more rows.
    pub(crate) fn reserve(&mut self, additional: usize) {
        each!(self, v => v.reserve(additional))
    }
    /// Appends `s`.
    pub(crate) fn push(&mut self, s: &VehicleState) {
        each!(self, v => v.push(Row::pack(s)))
    }
    /// Replaces row `r` with `s`.
    pub(crate) fn set(&mut self, r: usize, s: &VehicleState) {
        each!(self, v => v[r] = Row::pack(s))
    }
    /// Row `r` as a full state.
    pub(crate) fn get(&self, r: usize) -> VehicleState {
        each!(self, v => v[r].expand())
    }
    /// Removes row `r`, moving the last row into it.
    pub(crate) fn swap_remove(&mut self, r: usize) {
        each!(self, v => {
            v.swap_remove(r);
        })
    }
    /// Empty rows of the same kind.
    pub(crate) fn clear(&mut self) {
        each!(self, v => v.clear())
    }
    /// The same rows, full (`true`; the wheels' vectors read NaN until the step writes
    /// them) or compact.
    pub(crate) fn convert(&mut self, full: bool) {
        if full == self.full() {
            return;
        }
        *self = if full {
            Rows::Full(each!(self, v => v.iter().map(Row::expand).collect()))
        } else {
            Rows::Compact(each!(self, v => v.iter().map(|r| Row::pack(&r.expand())).collect()))
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> VehicleState {
        let mut s = VehicleState::at_rest(Vec3::new(1.0, -2.0, 3.0), Quat::IDENTITY);
        s.velocity_w = Vec3::new(4.0, 5.0, -6.0);
        s.angular_velocity_w = Vec3::new(-0.1, 0.2, 0.3);
        s.time = 7.0;
        s.airborne_time = 0.25;
        s.chassis_contacts = 3;
        for (i, w) in s.wheels.iter_mut().enumerate() {
            let k = i as f64;
            w.in_contact = i % 2 == 0;
            w.compression = 0.01 * k;
            w.suspension_length = 0.3 - k * 1e-3;
            w.load = 3000.0 + k;
            w.contact_point_w = Vec3::new(k, -k, 0.5 * k);
            w.contact_normal_w = Vec3::new(0.0, 0.6, 0.8);
            w.surface_friction = 0.9;
            w.tyre_force_w = Vec3::new(100.0 * k, -50.0, 1.0);
            w.friction_used = 0.125 * k;
            w.slip_angle = -0.02 * k;
            w.steer_angle = 0.1 * k;
            w.spin_angle = -1.0 + k;
            w.spin_rate = 30.0 + k;
        }
        s
    }

    #[test]
    fn a_compact_row_keeps_every_scalar_and_reads_nan_vectors() {
        let s = sample();
        let e = CompactState::pack(&s).expand();
        let mut expected = s;
        for w in &mut expected.wheels {
            w.contact_point_w = NOT_KEPT;
            w.contact_normal_w = NOT_KEPT;
            w.tyre_force_w = NOT_KEPT;
        }
        assert_eq!(e.bit_hash(), expected.bit_hash());
        assert!(e.wheels.iter().all(|w| w.contact_point_w.x.is_nan()));
        assert_eq!(CompactState::pack(&e), CompactState::pack(&s));
    }

    #[test]
    fn a_full_row_is_the_state_itself() {
        let s = sample();
        assert_eq!(
            <VehicleState as Row>::pack(&s).expand().bit_hash(),
            s.bit_hash()
        );
    }

    #[test]
    fn converting_rows_to_compact_and_back_keeps_the_scalars() {
        let s = sample();
        let mut rows = Rows::Full(vec![s, s]);
        rows.convert(false);
        assert!(!rows.full() && rows.len() == 2);
        rows.convert(true);
        assert!(rows.full());
        assert_eq!(
            rows.get(1).bit_hash(),
            CompactState::pack(&s).expand().bit_hash()
        );
    }

    #[test]
    fn the_compact_row_is_416_bytes() {
        // 13 f64 of pose and velocities, 2 of clocks, 9 per wheel, two u32 words.
        assert_eq!(core::mem::size_of::<CompactState>(), (13 + 2 + 36) * 8 + 8);
    }
}
