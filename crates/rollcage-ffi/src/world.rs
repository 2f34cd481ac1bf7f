//! [`World`]: one terrain, its vehicle models (model 0, the default, and any added; each
//! vehicle is on one), the vehicles' states and controls, and a fixed-step clock. The vehicles are the rows of a core
//! [`Batch`] (vehicle `i` is row `i`: vehicles are only added and removed at the end),
//! so the C ABI steps them through the same code as the Rust and Python batches, on as
//! many threads as `rc_world_set_threads` asks, with the same bits for any count.

use std::sync::Arc;

use rollcage::batch::{Batch, BatchError, ModelId};
use rollcage::snapshot::{write_params, Writer};
use rollcage::terrain::FrictionMap;
use rollcage::{
    interpolated_pose, spawn_state, spawn_state_below, Controls, FixedStepClock, Ground, Quat,
    Rangefinder, Terrain, TriangleMesh, Vec3, VehicleModel, VehicleParams, VehicleSnapshot,
    VehicleState,
};

use crate::autopilot::Autopilot;
use crate::{
    Error, RcPrimitive, RcStatus, RcSurface, RcTerrainGrid, RcVehicleContactPair, Result,
    RC_GROUND_HEIGHTFIELD, RC_GROUND_MESH, RC_GROUND_NONE, RC_GROUND_PLANE, RC_MAX_STEPS_PER_FRAME,
    RC_POSE_DOUBLES,
};

/// Most models one world holds: far more than a scene has kinds of car, few enough that
/// a runaway loop of `rc_world_add_model` is refused rather than eating memory.
pub(crate) const MAX_MODELS: usize = 256;

/// Grid over which a plane ground is drawn: 241 x 241 vertices, 1 m apart, centred on
/// the origin (the size of the demo scene).
const PLANE_GRID: (u32, f64) = (241, 1.0);

/// A scene with its vehicles.
pub(crate) struct World {
    /// The vehicles (row `i` = vehicle `i`) on the terrain, and the models.
    batch: Batch,
    /// The default model (0): what new vehicles get and `rc_world_set_params` replaces.
    model_id: ModelId,
    /// Per vehicle: what the world keeps beside its batch row.
    rows: Vec<Row>,
    clock: FixedStepClock,
}

/// What the world keeps per vehicle beside the batch's row.
#[derive(Clone)]
struct Row {
    /// The state before the last step, for interpolation.
    previous: VehicleState,
    autopilot: Option<Autopilot>,
    /// The autopilot's controls for the coming step and the pose (x, y, yaw) to reset
    /// to first, if any: worked out in parallel, set by the calling thread.
    plan: Option<(Controls, Option<[f64; 3]>)>,
}

/// A batch error of a call the world has already checked (an index in range, validated
/// controls, a finite state): reported as internal rather than unwrapped.
fn internal(e: BatchError) -> Error {
    Error::new(RcStatus::Internal, e.to_string())
}

impl World {
    /// A world on `terrain` with the sedan and no vehicles, stepping on the calling
    /// thread.
    pub fn new(terrain: Terrain) -> World {
        let mut batch = Batch::new(Arc::new(terrain));
        let model_id = batch
            .add_model(
                VehicleModel::new(VehicleParams::sedan()).expect("the sedan preset is valid"),
            )
            .expect("a new batch takes a model");
        World {
            batch,
            model_id,
            rows: Vec::new(),
            clock: FixedStepClock::default(),
        }
    }

    /// The terrain every vehicle of the world drives on.
    pub fn terrain(&self) -> &Terrain {
        self.batch.terrain()
    }

    /// The ground's friction map.
    pub fn friction_map(&self) -> &FrictionMap {
        self.terrain().friction_map()
    }

    /// The same world on its terrain with `map` as the friction map
    /// (`rc_world_set_surface_map`): only before vehicles or models are added, so that
    /// nothing has run on the old map; the default model and the settings are kept.
    pub fn set_friction_map(&mut self, map: FrictionMap) -> Result<()> {
        let invalid = |m: String| Error::new(RcStatus::InvalidArgument, m);
        if !self.rows.is_empty() || self.batch.models().len() > 1 {
            return Err(invalid(
                "the surface map must be set before vehicles or models are added".into(),
            ));
        }
        if matches!(self.terrain().ground(), Ground::Mesh(m) if m.surfaces().is_some()) {
            return Err(invalid(
                "the mesh's triangles carry their own surfaces, which a surface map would not change"
                    .into(),
            ));
        }
        let terrain = self
            .terrain()
            .clone()
            .with_friction_map(map)
            .map_err(|e| invalid(format!("map: {e}")))?;
        let mut batch = Batch::new(Arc::new(terrain));
        batch.set_threads(self.batch.threads()).map_err(internal)?;
        batch.set_vehicle_contact(self.batch.vehicle_contact());
        batch.set_keep_wheel_vectors(self.batch.keeps_wheel_vectors());
        self.model_id = batch.add_model(self.model().clone()).map_err(internal)?;
        self.batch = batch;
        Ok(())
    }

    /// The default model (model 0): the one new vehicles get.
    pub fn model(&self) -> &VehicleModel {
        &self.batch.models()[self.model_id.index()]
    }

    /// The model index of vehicle `i` (an index already checked).
    fn model_index_at(&self, i: usize) -> usize {
        let id = self.batch.ids()[i];
        self.batch
            .model_of(id)
            .expect("a checked row has a model")
            .index()
    }

    /// The model of vehicle `i` (an index already checked).
    fn model_at(&self, i: usize) -> &VehicleModel {
        &self.batch.models()[self.model_index_at(i)]
    }

    /// Number of models (1 + those added).
    pub fn model_count(&self) -> usize {
        self.batch.models().len()
    }

    /// Adds a model built from `params` (validated first); returns its index.
    pub fn add_model(&mut self, params: VehicleParams) -> Result<u32> {
        if self.model_count() >= MAX_MODELS {
            return Err(Error::new(
                RcStatus::InvalidArgument,
                format!("a world holds at most {MAX_MODELS} models"),
            ));
        }
        let model = VehicleModel::new(params)
            .map_err(|e| Error::new(RcStatus::InvalidParams, e.to_string()))?;
        let id = self.batch.add_model(model).map_err(internal)?;
        Ok(id.index() as u32)
    }

    /// The model index of vehicle `index`.
    pub fn vehicle_model(&self, index: u32) -> Result<u32> {
        Ok(self.model_index_at(self.check(index)?) as u32)
    }

    /// Puts vehicle `index` on model `model`, keeping its state.
    pub fn set_vehicle_model(&mut self, index: u32, model: u32) -> Result<()> {
        let i = self.check(index)?;
        let m = self.batch.model_id(model as usize).ok_or_else(|| {
            Error::new(
                RcStatus::IndexOutOfRange,
                format!(
                    "model {model} is past the model count {}",
                    self.model_count()
                ),
            )
        })?;
        let id = self.batch.ids()[i];
        self.batch.set_model_of(id, m).map_err(internal)
    }

    /// Stability warnings of every model at `dt`; with more than one model each is
    /// prefixed with its index.
    pub fn stability_warnings(&self, dt: f64) -> Vec<String> {
        let many = self.model_count() > 1;
        self.batch
            .stability_warnings(dt)
            .into_iter()
            .map(|(m, w)| {
                if many {
                    format!("model {}: {w}", m.index())
                } else {
                    w.to_string()
                }
            })
            .collect()
    }

    /// The id of model `model`, or `RC_STATUS_INDEX_OUT_OF_RANGE`.
    fn model_id_of(&self, model: u32) -> Result<ModelId> {
        self.batch.model_id(model as usize).ok_or_else(|| {
            Error::new(
                RcStatus::IndexOutOfRange,
                format!(
                    "model {model} (the world has {} models)",
                    self.model_count()
                ),
            )
        })
    }

    /// The parameters of model `model`.
    pub fn model_params(&self, model: u32) -> Result<VehicleParams> {
        let id = self.model_id_of(model)?;
        Ok(self.batch.models()[id.index()].params().clone())
    }

    /// Replaces the parameters of model `model` (validated first); its vehicles keep
    /// their states and step under them from the next step.
    pub fn set_model_params(&mut self, model: u32, params: VehicleParams) -> Result<()> {
        let id = self.model_id_of(model)?;
        let built = VehicleModel::new(params)
            .map_err(|e| Error::new(RcStatus::InvalidParams, e.to_string()))?;
        self.batch.set_model(id, built).map_err(internal)
    }

    /// Threads `step` uses (1 = the calling thread; 0 = one per core).
    pub fn set_threads(&mut self, threads: usize) -> Result<()> {
        self.batch
            .set_threads(threads)
            .map_err(|e| Error::new(RcStatus::InvalidArgument, e.to_string()))
    }

    /// Threads `step` uses.
    pub fn threads(&self) -> usize {
        self.batch.threads()
    }

    /// [`Batch::reserve_contact_pairs`]; too many is `RC_STATUS_INVALID_ARGUMENT`.
    pub fn reserve_contact_pairs(&mut self, pairs: usize) -> Result<()> {
        self.batch
            .reserve_contact_pairs(pairs)
            .map_err(|e| Error::new(RcStatus::InvalidArgument, format!("pairs: {e}")))
    }

    /// Turns the contact between the vehicles' chassis boxes on or off
    /// ([`Batch::set_vehicle_contact`]).
    pub fn set_vehicle_contact(&mut self, on: bool) {
        self.batch.set_vehicle_contact(on);
    }

    /// Whether the vehicles collide with each other.
    pub fn vehicle_contact(&self) -> bool {
        self.batch.vehicle_contact()
    }

    /// Keeps every wheel's world vectors in the rows (`true`, the default) or drops
    /// them for compact rows ([`Batch::set_keep_wheel_vectors`]).
    pub fn set_wheel_vectors(&mut self, keep: bool) {
        self.batch.set_keep_wheel_vectors(keep);
    }

    /// Whether the rows keep the wheels' world vectors.
    pub fn wheel_vectors(&self) -> bool {
        self.batch.keeps_wheel_vectors()
    }

    /// How many contact points vehicle `index` shared with other vehicles in the last
    /// step ([`Batch::vehicle_contact_points`]).
    pub fn vehicle_contact_points(&self, index: u32) -> Result<u32> {
        let id = self.batch.ids()[self.check(index)?];
        self.batch.vehicle_contact_points_of(id).map_err(internal)
    }

    /// The pairs of vehicles that touched during the last [`World::step_n`] that stepped
    /// ([`Batch::vehicle_contact_pairs`]), by vehicle index.
    pub fn vehicle_contact_pairs(&self) -> impl Iterator<Item = RcVehicleContactPair> + '_ {
        let index = |id| self.batch.row(id).map_or(u32::MAX, |r| r as u32);
        self.batch
            .vehicle_contact_pairs()
            .map(move |p| RcVehicleContactPair {
                a: index(p.a),
                b: index(p.b),
                points: p.points,
                steps: p.steps,
                impulse: p.impulse_w.to_array(),
                normal: p.normal_w.to_array(),
                point: p.point_w.to_array(),
                depth: p.depth,
                approach_speed: p.approach_speed,
            })
    }

    /// Number of vehicles.
    pub fn vehicle_count(&self) -> usize {
        self.batch.len()
    }

    /// Grows or shrinks the vehicle list; new vehicles rest at the origin facing +x.
    pub fn set_vehicle_count(&mut self, n: usize) -> Result<()> {
        while self.batch.len() > n {
            let last = self.batch.ids()[self.batch.len() - 1];
            self.batch.remove(last).map_err(internal)?;
        }
        if self.batch.len() < n {
            let start = spawn_state(self.model(), self.terrain(), 0.0, 0.0, 0.0, 0.0);
            self.batch.reserve(n - self.batch.len());
            while self.batch.len() < n {
                self.batch.add(self.model_id, start).map_err(internal)?;
            }
        }
        // Kept vehicles keep their interpolation; new ones start from their state.
        self.rows.truncate(n);
        let (kept, batch) = (self.rows.len(), &self.batch);
        self.rows.extend((kept..batch.len()).map(|r| Row {
            previous: batch.state_at(r),
            autopilot: None,
            plan: None,
        }));
        Ok(())
    }

    fn check(&self, index: u32) -> Result<usize> {
        let i = index as usize;
        if i < self.batch.len() {
            Ok(i)
        } else {
            Err(Error::new(
                RcStatus::IndexOutOfRange,
                format!(
                    "vehicle index {index} is past the vehicle count {}",
                    self.batch.len()
                ),
            ))
        }
    }

    /// Vehicle `i`'s state, for an `i` already checked.
    fn set_state(&mut self, i: usize, state: VehicleState) -> Result<()> {
        let id = self.batch.ids()[i];
        self.batch.set_state(id, state).map_err(internal)
    }

    /// The state of vehicle `index`.
    pub fn state(&self, index: u32) -> Result<VehicleState> {
        Ok(self.batch.state_at(self.check(index)?))
    }

    /// Puts vehicle `index` at rest on the ground below (x, y).
    pub fn place(&mut self, index: u32, x: f64, y: f64, yaw: f64, lift: f64) -> Result<()> {
        let i = self.check(index)?;
        let state = spawn_state(self.model_at(i), self.terrain(), x, y, yaw, lift);
        self.set_state(i, state)?;
        self.rows[i].previous = state;
        Ok(())
    }

    /// [`World::place`] on the first ground below height `z`.
    pub fn place_below(
        &mut self,
        index: u32,
        [x, y, z]: [f64; 3],
        yaw: f64,
        lift: f64,
    ) -> Result<()> {
        let i = self.check(index)?;
        let state = spawn_state_below(self.model_at(i), self.terrain(), x, y, z, yaw, lift);
        self.set_state(i, state)?;
        self.rows[i].previous = state;
        Ok(())
    }

    /// Sets the controls of vehicle `index` and takes it off autopilot.
    pub fn set_controls(&mut self, index: u32, c: Controls) -> Result<()> {
        let i = self.check(index)?;
        let id = self.batch.ids()[i];
        self.batch
            .set_controls(id, c)
            .map_err(|e| Error::new(RcStatus::InvalidArgument, e.to_string()))?;
        self.rows[i].autopilot = None;
        Ok(())
    }

    /// Vehicle `index` as a core vehicle snapshot: its model, the world's clock, the
    /// vehicle's state and controls.
    pub fn vehicle_snapshot(&self, index: u32) -> Result<VehicleSnapshot> {
        let i = self.check(index)?;
        let id = self.batch.ids()[i];
        Ok(VehicleSnapshot {
            model: self.model_at(i).clone(),
            state: self.batch.state_at(i),
            controls: self.batch.controls(id).map_err(internal)?,
            clock: self.clock,
        })
    }

    /// Restores vehicle `index` (state, controls, off autopilot) and the world's clock
    /// from `snap`, whose parameters must be those of one of the world's models, bit for
    /// bit: the vehicle is put on that model (the first such, in index order).
    pub fn restore_vehicle(&mut self, index: u32, snap: &VehicleSnapshot) -> Result<()> {
        let i = self.check(index)?;
        let bits = |p: &VehicleParams| {
            let mut w = Writer::new();
            write_params(&mut w, p);
            w.into_bytes()
        };
        let want = bits(snap.model.params());
        let Some(model) = (0..self.model_count())
            .find(|&k| bits(self.batch.models()[k].params()) == want)
            .and_then(|k| self.batch.model_id(k))
        else {
            return Err(Error::new(
                RcStatus::InvalidParams,
                "the snapshot's vehicle parameters are none of this world's models: add them \
                 first (rc_vehicle_snapshot_params, then rc_world_add_model or \
                 rc_world_set_params)",
            ));
        };
        let id = self.batch.ids()[i];
        let before = self.batch.model_of(id).map_err(internal)?;
        self.batch.set_model_of(id, model).map_err(internal)?;
        // A state or controls the batch refuses leave the vehicle as it was.
        let old_controls = self.batch.controls(id).map_err(internal)?;
        let refused = |b: &mut Batch, e: BatchError| {
            let _ = b.set_model_of(id, before);
            let _ = b.set_controls(id, old_controls);
            Error::new(RcStatus::InvalidSnapshot, e.to_string())
        };
        if let Err(e) = self.batch.set_controls(id, snap.controls) {
            return Err(refused(&mut self.batch, e));
        }
        if let Err(e) = self.batch.set_state(id, snap.state) {
            return Err(refused(&mut self.batch, e));
        }
        self.rows[i].previous = snap.state;
        self.rows[i].autopilot = None;
        self.clock = snap.clock;
        Ok(())
    }

    /// Puts vehicles `first .. first + count` on autopilot along `path`.
    pub fn set_autopilot(
        &mut self,
        first: u32,
        count: u32,
        path: Vec<[f64; 2]>,
        speed: f64,
    ) -> Result<()> {
        let end = first as u64 + count as u64;
        if end > self.batch.len() as u64 {
            return Err(Error::new(
                RcStatus::IndexOutOfRange,
                format!(
                    "vehicles {first}..{end} run past the vehicle count {}",
                    self.batch.len()
                ),
            ));
        }
        let path = std::sync::Arc::new(path);
        for i in first as usize..end as usize {
            let state = &self.batch.state_at(i);
            self.rows[i].autopilot = Some(Autopilot::new(path.clone(), speed, state));
        }
        Ok(())
    }

    /// Sets the step of [`World::advance`]; a step that is not a valid time step is
    /// refused and leaves the clock as it was.
    pub fn set_fixed_step(&mut self, dt: f64) -> Result<()> {
        self.clock = FixedStepClock::new(dt, self.clock.max_steps_per_frame())
            .map_err(|e| Error::new(RcStatus::InvalidArgument, e.to_string()))?;
        Ok(())
    }

    /// Sets the most steps [`World::advance`] takes for one frame (1 to 65535); the step
    /// and the accumulated frame time are kept.
    pub fn set_max_steps_per_frame(&mut self, steps: u32) -> Result<()> {
        self.clock.set_max_steps_per_frame(steps).map_err(|_| {
            Error::new(
                RcStatus::InvalidArgument,
                format!("`steps` = {steps} must be in [1, {RC_MAX_STEPS_PER_FRAME}]"),
            )
        })
    }

    /// The most steps [`World::advance`] takes for one frame.
    pub fn max_steps_per_frame(&self) -> u32 {
        self.clock.max_steps_per_frame()
    }

    /// Readies the coming step: remembers every state in `previous` and, for the cars on
    /// autopilot, works out and sets their controls (and resets); every other car keeps
    /// its controls. The per-car work runs on the batch's threads
    /// ([`Batch::for_each_row`]); the controls and resets are set on this one, in row
    /// order, so the bits are those of one thread.
    fn prepare_step(&mut self, dt: f64) -> Result<()> {
        self.batch
            .for_each_row(&mut self.rows, |_, model, state, row| {
                row.previous = *state;
                if let Some(ap) = &mut row.autopilot {
                    // A path or speed the follower cannot make sense of must not fail
                    // the step half way (the other cars have stepped): brake instead.
                    let controls = ap.controls(model, state).validated().unwrap_or(Controls {
                        brake: 1.0,
                        ..Controls::default()
                    });
                    let reset = ap.wants_reset(state, dt).then(|| ap.reset_pose());
                    row.plan = Some((controls, reset));
                }
            })
            .map_err(internal)?;
        for i in 0..self.rows.len() {
            let Some((controls, reset)) = self.rows[i].plan.take() else {
                continue;
            };
            let id = self.batch.ids()[i];
            self.batch.set_controls(id, controls).map_err(internal)?;
            if let Some([x, y, yaw]) = reset {
                let s = spawn_state(self.model_at(i), self.terrain(), x, y, yaw, 0.2);
                self.batch.set_state(id, s).map_err(internal)?;
                // Interpolate from the reset pose, not from where the car rolled over.
                self.rows[i].previous = s;
            }
        }
        Ok(())
    }

    /// `n` steps of `dt`. Without autopilots the first `n - 1` go to the batch in one
    /// call (the same bits as one at a time); the last is always its own, so `previous`
    /// holds the states before it for interpolation. The contact report covers all `n`.
    pub fn step_n(&mut self, dt: f64, n: u32) -> Result<()> {
        let step = |b: &mut Batch, k: u32| {
            b.step_keeping_contact_report(dt, k)
                .map_err(|e| Error::new(RcStatus::InvalidArgument, e.to_string()))
        };
        if n == 0 {
            return Ok(());
        }
        // `dt` is checked by the callers (`rc_world_step`, the clock's own step).
        self.batch.clear_vehicle_contact_pairs();
        if self.rows.iter().all(|r| r.autopilot.is_none()) {
            if n > 1 {
                step(&mut self.batch, n - 1)?;
            }
            self.prepare_step(dt)?; // no autopilot: remembers the states only
            return step(&mut self.batch, 1);
        }
        for _ in 0..n {
            self.prepare_step(dt)?;
            step(&mut self.batch, 1)?;
        }
        Ok(())
    }

    /// Steps for a frame of `frame_time` seconds; returns the number of steps taken.
    pub fn advance(&mut self, frame_time: f64) -> Result<u32> {
        let n = self.clock.advance(frame_time);
        let dt = self.clock.dt();
        self.step_n(dt, n)?;
        Ok(n)
    }

    /// Interpolation fraction of the clock.
    pub fn alpha(&self) -> f64 {
        self.clock.alpha()
    }

    /// Rangefinder readings of every vehicle (`Batch::rangefinders_on_threads`: on the
    /// world's threads), `rays.len()` per vehicle in `out`, seeing the other vehicles'
    /// boxes if `vehicles`; a bad ray or range is `RC_STATUS_INVALID_ARGUMENT`.
    pub fn rangefinders(
        &mut self,
        rays: &[Rangefinder],
        range: f64,
        out: &mut [f64],
        vehicles: bool,
    ) -> Result<()> {
        let read = if vehicles {
            self.batch.rangefinders_seeing_vehicles(rays, range, out)
        } else {
            self.batch.rangefinders_on_threads(rays, range, out)
        };
        read.map_err(|e| match e {
            BatchError::Rangefinder(e) => Error::new(RcStatus::InvalidArgument, e.to_string()),
            e => internal(e),
        })
    }

    /// Poses of every vehicle between the previous and the current state.
    pub fn write_poses(&self, alpha: f64, out: &mut [f64]) {
        for (k, chunk) in out.chunks_exact_mut(RC_POSE_DOUBLES).enumerate() {
            let (a, b) = (&self.rows[k].previous, &self.batch.state_at(k));
            let pose = interpolated_pose(self.model_at(k), a, b, alpha);
            let mut put = |slot: usize, p: Vec3, q: Quat| {
                chunk[7 * slot..7 * slot + 3].copy_from_slice(&p.to_array());
                chunk[7 * slot + 3..7 * slot + 7].copy_from_slice(&q.to_array());
            };
            put(0, pose.position_w, pose.rotation_wb);
            for (w, wheel) in pose.wheels.iter().enumerate() {
                put(w + 1, wheel.center_w, wheel.rotation_wb);
            }
        }
    }

    /// FNV-1a over the bits of every state.
    pub fn state_hash(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |v: f64| {
            for b in v.to_bits().to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        for s in self.batch.states() {
            s.position_w.to_array().into_iter().for_each(&mut eat);
            s.rotation_wb.to_array().into_iter().for_each(&mut eat);
            s.velocity_w.to_array().into_iter().for_each(&mut eat);
            s.angular_velocity_w
                .to_array()
                .into_iter()
                .for_each(&mut eat);
            for w in &s.wheels {
                for v in [
                    w.compression,
                    w.load,
                    w.spin_angle,
                    w.spin_rate,
                    w.steer_angle,
                ] {
                    eat(v);
                }
            }
            eat(s.airborne_time);
            eat(s.time);
        }
        h
    }

    /// The grid the base ground is drawn on.
    pub fn terrain_grid(&self) -> RcTerrainGrid {
        let surface_count = self.terrain().friction_map().palette.len() as u32;
        match self.terrain().ground() {
            Ground::Heightfield(hf) => RcTerrainGrid {
                origin: hf.origin(),
                cell_size: hf.cell_size(),
                min_height: hf.min_height(),
                max_height: hf.max_height(),
                nx: hf.nx() as u32,
                ny: hf.ny() as u32,
                kind: RC_GROUND_HEIGHTFIELD,
                surface_count,
            },
            Ground::Mesh(m) => {
                // The mesh's extent, sampled at about 1 m (at most 241 x 241 vertices).
                let (lo, hi) = m.vertices().iter().fold(
                    ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
                    |(lo, hi), v| {
                        (
                            [lo[0].min(v.x), lo[1].min(v.y)],
                            [hi[0].max(v.x), hi[1].max(v.y)],
                        )
                    },
                );
                let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-3);
                let cell = (span / 240.0).max(1.0);
                let n = |k: usize| (((hi[k] - lo[k]) / cell).ceil() as u32 + 1).clamp(2, 241);
                let mut g = RcTerrainGrid {
                    origin: lo,
                    cell_size: cell,
                    min_height: 0.0,
                    max_height: 0.0,
                    nx: n(0),
                    ny: n(1),
                    kind: RC_GROUND_MESH,
                    surface_count,
                };
                let (mut zmin, mut zmax) = (f64::INFINITY, f64::NEG_INFINITY);
                for v in m.vertices() {
                    zmin = zmin.min(v.z);
                    zmax = zmax.max(v.z);
                }
                (g.min_height, g.max_height) = (zmin, zmax);
                g
            }
            ground => {
                let (n, cell) = PLANE_GRID;
                let half = 0.5 * (n - 1) as f64 * cell;
                let mut g = RcTerrainGrid {
                    origin: [-half, -half],
                    cell_size: cell,
                    min_height: 0.0,
                    max_height: 0.0,
                    nx: n,
                    ny: n,
                    kind: if matches!(ground, Ground::Plane(_)) {
                        RC_GROUND_PLANE
                    } else {
                        RC_GROUND_NONE
                    },
                    surface_count,
                };
                if let Ground::Plane(p) = ground {
                    let corners = [(-half, -half), (half, -half), (-half, half), (half, half)];
                    let hs = corners.map(|(x, y)| p.height_at(x, y).unwrap_or(0.0));
                    g.min_height = hs.iter().copied().fold(f64::INFINITY, f64::min);
                    g.max_height = hs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                }
                g
            }
        }
    }

    fn vertices(&self) -> impl Iterator<Item = (f64, f64)> {
        let g = self.terrain_grid();
        (0..g.ny).flat_map(move |j| {
            (0..g.nx).map(move |i| {
                (
                    g.origin[0] + i as f64 * g.cell_size,
                    g.origin[1] + j as f64 * g.cell_size,
                )
            })
        })
    }

    /// Base-ground height at every grid vertex.
    pub fn write_heights(&self, out: &mut [f64]) {
        match self.terrain().ground() {
            Ground::Heightfield(hf) => out.copy_from_slice(hf.heights()),
            Ground::Plane(p) => {
                for (o, (x, y)) in out.iter_mut().zip(self.vertices()) {
                    *o = p.height_at(x, y).unwrap_or(0.0);
                }
            }
            Ground::Mesh(m) => {
                // The topmost surface, or the mesh's lowest vertex where none is below.
                let floor = m
                    .vertices()
                    .iter()
                    .map(|v| v.z)
                    .fold(f64::INFINITY, f64::min);
                for (o, (x, y)) in out.iter_mut().zip(self.vertices()) {
                    *o = self.terrain().height_at(x, y).unwrap_or(floor);
                }
            }
            Ground::None => out.fill(0.0),
        }
    }

    /// The mesh of a world on mesh ground.
    pub fn mesh(&self) -> Result<&TriangleMesh> {
        match self.terrain().ground() {
            Ground::Mesh(m) => Ok(m),
            _ => Err(Error::new(
                RcStatus::InvalidArgument,
                "the world's ground is not a mesh (RcTerrainGrid::kind is not RC_GROUND_MESH)",
            )),
        }
    }

    /// Surface palette index at every grid vertex.
    pub fn write_surfaces(&self, out: &mut [u8]) {
        let map = self.terrain().friction_map();
        for (o, (x, y)) in out.iter_mut().zip(self.vertices()) {
            *o = map.surface_index_at(x, y);
        }
    }

    /// Palette entry `index`.
    pub fn surface(&self, index: u32) -> Result<RcSurface> {
        let palette = &self.terrain().friction_map().palette;
        let s = palette.get(index as usize).ok_or_else(|| {
            Error::new(
                RcStatus::IndexOutOfRange,
                format!("surface {index} is past the palette size {}", palette.len()),
            )
        })?;
        let mut name = [0u8; 32];
        let bytes = s.name.as_bytes();
        let n = bytes.len().min(31);
        name[..n].copy_from_slice(&bytes[..n]);
        Ok(RcSurface {
            friction: s.friction,
            name,
        })
    }

    /// Number of primitives.
    pub fn primitive_count(&self) -> usize {
        self.terrain().primitives().len()
    }

    /// Primitive `index`.
    pub fn primitive(&self, index: u32) -> Result<RcPrimitive> {
        let prims = self.terrain().primitives();
        let p = prims.get(index as usize).ok_or_else(|| {
            Error::new(
                RcStatus::IndexOutOfRange,
                format!("primitive {index} is past the count {}", prims.len()),
            )
        })?;
        Ok(RcPrimitive::from_primitive(p))
    }
}
