//! `Batch`: N vehicles on one shared terrain (the core's `Batch`), set and read through
//! numpy arrays shaped (N, width) in row order.

use std::collections::HashMap;

use pyo3::exceptions::{PyIndexError, PyKeyError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedBytes;
use pyo3::types::{PyBytes, PyTuple};
use rollcage::snapshot::{write_params, Writer};
use rollcage::{
    spawn_state, Batch, BatchSnapshot, Controls, Field, FixedStepClock, ModelId, Quat, Rangefinder,
    Vec3, VehicleId, VehicleModel, VehicleParams, VehicleSnapshot, VehicleState,
};

use crate::arrays::{bools, count, indices, leading_len, with_out, with_rows};
use crate::errors::{batch_err, value_err};
use crate::guard;
use crate::params::PyVehicleParams;
use crate::terrain::PyTerrain;

/// Python int of a vehicle id: generation in the high 32 bits, slot in the low 32.
fn id_to_int(id: VehicleId) -> u64 {
    (u64::from(id.generation()) << 32) | u64::from(id.index())
}

fn field_by_name(name: &str) -> PyResult<Field> {
    Field::ALL
        .iter()
        .copied()
        .find(|f| f.name() == name)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "unknown field {name:?}; fields: {}",
                Field::ALL.map(|f| f.name()).join(", ")
            ))
        })
}

/// `ValueError` unless every number of `pose` ([x, y, yaw, lift]) is finite. The spawn
/// itself would turn a NaN or infinite yaw into the identity rotation (yaw 0) without a
/// word: its quaternion normalises to the identity when it is not finite. `what` starts
/// the message (`` `poses`: row 3: ``).
pub(crate) fn check_pose(pose: &[f64], what: &str) -> PyResult<()> {
    const NAMES: [&str; 4] = ["x", "y", "yaw", "lift"];
    match pose.iter().zip(NAMES).find(|(v, _)| !v.is_finite()) {
        None => Ok(()),
        Some((v, name)) => Err(PyValueError::new_err(format!(
            "{what}{name} is {v}; [x m, y m, yaw rad, lift m] must be finite"
        ))),
    }
}

/// A state at rest on the ground below (x, y) facing `yaw` (rad), raised by `lift` (m),
/// moving at `speed` (m/s) along its heading: the start of a canonical run.
pub(crate) fn start_state(
    model: &VehicleModel,
    terrain: &rollcage::Terrain,
    pose: &[f64],
    speed: f64,
) -> VehicleState {
    let mut s = spawn_state(model, terrain, pose[0], pose[1], pose[2], pose[3]);
    if speed != 0.0 {
        s.velocity_w = s.heading_w() * speed;
    }
    s
}

/// N vehicles on one shared, immutable terrain, stepped together in one native call
/// (the core's `Batch`; the same step as a single car, bit for bit, for any thread
/// count). Rows are 0..N in the order vehicles were added; removing one moves the last
/// row into its place. Every array is row-major shaped (N, width), SI units, world
/// frame (Z up) unless stated. Quaternions are [x, y, z, w] (scalar last), rotating
/// body vectors into the world. Wheels are ordered FL, FR, RL, RR.
#[pyclass(name = "Batch", module = "rollcage")]
pub struct PyBatch {
    pub(crate) inner: Batch,
    /// Ids of the models, by index (`ModelId` has no public constructor).
    models: Vec<ModelId>,
    dt: f64,
    /// The Python `Terrain` object the batch was made on (its `Arc` is the one `inner`
    /// steps on): what `terrain` returns and what a pickle stores, so that a pickle of a
    /// batch and its terrain (an env holding both) stores the terrain once, and
    /// `batch.terrain is batch.terrain`.
    terrain_obj: Py<PyTerrain>,
    /// (N, 4) control rows handed to `Batch::set_controls_rows`, kept to avoid allocating.
    scratch: Vec<f64>,
    /// Vehicle ids by their Python int, so that `row`, `remove` and `contains` take one
    /// lookup instead of a scan of every id. A hint only: an entry is believed once the
    /// core's `row` (its slot and generation check) accepts it, and an int it lacks is
    /// looked for among the batch's ids, which then fill it again.
    id_hint: HashMap<u64, VehicleId>,
}

impl PyBatch {
    pub(crate) fn build(terrain_obj: Py<PyTerrain>, threads: usize, dt: f64) -> PyResult<Self> {
        rollcage::step::check_time_step(dt).map_err(|e| value_err(format!("`dt`: {e}")))?;
        let mut inner = Batch::new(terrain_obj.get().inner.clone());
        inner
            .set_threads(threads)
            .map_err(|e| batch_err(e, "threads"))?;
        Ok(PyBatch {
            inner,
            models: Vec::new(),
            dt,
            terrain_obj,
            scratch: Vec::new(),
            id_hint: HashMap::new(),
        })
    }

    /// Records a model added straight to `inner` (by the scenario loader).
    pub(crate) fn push_model(&mut self, m: ModelId) {
        self.models.push(m);
    }

    fn model_id(&self, model: i64) -> PyResult<ModelId> {
        let found = usize::try_from(model)
            .ok()
            .and_then(|m| self.models.get(m).copied());
        found.ok_or_else(|| {
            PyIndexError::new_err(format!(
                "no model {model} (the batch has {}): add one first with Batch.add_model(params)",
                self.models.len()
            ))
        })
    }

    /// The vehicle of the Python int `id` (i128 so that a negative or too large int is
    /// a `KeyError` like any other unknown id, not an `OverflowError`): one lookup in
    /// `id_hint`, confirmed by the core, for an id the hint holds; otherwise a scan of
    /// the ids (what every lookup was before, 0.1 ms at 100 000 cars), which refills the
    /// hint when it finds the id.
    fn id_of(&mut self, id: i128) -> PyResult<VehicleId> {
        let unknown =
            || PyKeyError::new_err(format!("vehicle id {id} is stale (removed) or unknown"));
        let key = u64::try_from(id).map_err(|_| unknown())?;
        if let Some(&v) = self.id_hint.get(&key) {
            // The int holds the slot and its generation, so the core's verdict on this
            // VehicleId is the verdict on the int.
            if self.inner.row(v).is_ok() {
                return Ok(v);
            }
            self.id_hint.remove(&key);
            return Err(unknown());
        }
        let found = self
            .inner
            .ids()
            .iter()
            .copied()
            .find(|v| id_to_int(*v) == key)
            .ok_or_else(unknown)?;
        self.id_hint.clear();
        let ids = self.inner.ids().iter().map(|&v| (id_to_int(v), v));
        self.id_hint.extend(ids);
        Ok(found)
    }

    fn rows_of(&self, rows: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<usize>> {
        let n = self.inner.len();
        match rows {
            None => Ok((0..n).collect()),
            Some(r) => indices(r, "rows")?
                .into_iter()
                .map(|i| self.row_index(i, "`rows`: "))
                .collect(),
        }
    }

    /// Row `i` of the batch, counted from the end when negative (as Python indexes);
    /// `IndexError` outside, its message starting with `what`.
    fn row_index(&self, i: i64, what: &str) -> PyResult<usize> {
        let n = self.inner.len();
        let j = if i < 0 { i + n as i64 } else { i };
        if (0..n as i64).contains(&j) {
            Ok(j as usize)
        } else {
            Err(PyIndexError::new_err(format!(
                "{what}row {i} is out of range for a batch of {n}"
            )))
        }
    }

    /// Adds the vehicle of `snap`: its model (an existing one with the same parameters,
    /// bit for bit, or a new one), state and controls.
    fn add_snapshot(&mut self, snap: &VehicleSnapshot) -> PyResult<u64> {
        let bits = |p: &VehicleParams| {
            let mut w = Writer::new();
            write_params(&mut w, p);
            w.into_bytes()
        };
        let wanted = bits(snap.model.params());
        let existing = self
            .models
            .iter()
            .copied()
            .find(|m| bits(self.inner.models()[m.index()].params()) == wanted);
        let m = match existing {
            Some(m) => m,
            None => {
                let m = self
                    .inner
                    .add_model(snap.model.clone())
                    .map_err(|e| batch_err(e, ""))?;
                self.models.push(m);
                m
            }
        };
        let id = self
            .inner
            .add(m, snap.state)
            .map_err(|e| batch_err(e, "data"))?;
        self.id_hint.insert(id_to_int(id), id);
        self.inner
            .set_controls(id, snap.controls)
            .map_err(|e| batch_err(e, "data"))?;
        Ok(id_to_int(id))
    }

    /// `n` steps of `dt` (default `self.dt`) with the GIL released: `step` from Python,
    /// and the Drive task's step.
    pub(crate) fn step(&mut self, py: Python<'_>, n: u32, dt: Option<f64>) -> PyResult<()> {
        let dt = dt.unwrap_or(self.dt);
        let batch = &mut self.inner;
        py.detach(|| guard(|| batch.step(dt, n).map_err(|e| batch_err(e, "dt"))))
    }

    fn read(
        &mut self,
        py: Python<'_>,
        field: Field,
        out: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        let n = self.inner.len();
        let batch = &mut self.inner;
        with_out(py, out, n, field.width(), true, |o| {
            batch
                .copy_fields_on_threads(core::slice::from_ref(&field), o)
                .map_err(|e| batch_err(e, "out"))
        })
        .map(Bound::unbind)
    }
}

#[pymethods]
impl PyBatch {
    /// An empty batch on `terrain`. `threads`: 1 steps on the calling thread, more uses
    /// an owned pool of that many, 0 one per core (results are identical for any
    /// count). `dt`: the default step (s, [MIN_TIME_STEP, MAX_TIME_STEP]) of `step`.
    #[new]
    #[pyo3(signature = (terrain, threads = 1, dt = 1.0 / 240.0))]
    fn new(terrain: Bound<'_, PyTerrain>, threads: i128, dt: f64) -> PyResult<Self> {
        let threads = count(threads, "threads", usize::MAX as u128)?;
        PyBatch::build(terrain.unbind(), threads, dt)
    }

    /// Validates `params` and adds them as a model vehicles can share; returns the model
    /// index (0, 1, ...). Raises `ValueError` with the core's message naming the bad
    /// field.
    fn add_model(&mut self, params: &PyVehicleParams) -> PyResult<usize> {
        let model = VehicleModel::new(params.inner.clone()).map_err(value_err)?;
        let id = self.inner.add_model(model).map_err(|e| batch_err(e, ""))?;
        self.models.push(id);
        Ok(self.models.len() - 1)
    }

    /// Number of models.
    #[getter]
    fn model_count(&self) -> usize {
        self.models.len()
    }

    /// The parameters of model `model`.
    fn model_params(&self, model: i64) -> PyResult<PyVehicleParams> {
        let id = self.model_id(model)?;
        Ok(PyVehicleParams {
            inner: self.inner.models()[id.index()].params().clone(),
        })
    }

    /// Adds a vehicle of `model` at rest on the ground below world (`x`, `y`) (m),
    /// facing `yaw` (rad from +x towards +y), raised by `lift` (m), moving at `speed`
    /// (m/s) along its heading (wheels not yet spinning). Controls released. Returns its
    /// id (an int; see `row`).
    #[pyo3(signature = (model = 0, x = 0.0, y = 0.0, yaw = 0.0, lift = 0.0, speed = 0.0))]
    fn add(
        &mut self,
        model: i64,
        x: f64,
        y: f64,
        yaw: f64,
        lift: f64,
        speed: f64,
    ) -> PyResult<u64> {
        let m = self.model_id(model)?;
        check_pose(&[x, y, yaw, lift], "`pose`: ")?;
        let state = start_state(
            &self.inner.models()[m.index()],
            self.inner.terrain(),
            &[x, y, yaw, lift],
            speed,
        );
        let id = self.inner.add(m, state).map_err(|e| batch_err(e, "pose"))?;
        self.id_hint.insert(id_to_int(id), id);
        Ok(id_to_int(id))
    }

    /// Adds M vehicles of `model`: `poses` shaped (M, 4) [x m, y m, yaw rad, lift m],
    /// `speeds` (M,) m/s along the heading (default 0). Returns their ids, (M,) uint64.
    /// All poses are checked before any vehicle is added.
    #[pyo3(signature = (model, poses, speeds = None))]
    fn add_many<'py>(
        &mut self,
        py: Python<'py>,
        model: i64,
        poses: &Bound<'py, PyAny>,
        speeds: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let m = self.model_id(model)?;
        let count = leading_len(poses);
        let pose = with_rows(poses, "poses", count, 4, false, "[x, y, yaw, lift]", |p| {
            Ok(p.to_vec())
        })?;
        let speed = match speeds {
            None => vec![0.0; count],
            Some(s) => with_rows(s, "speeds", count, 0, true, "(m/s)", |v| Ok(v.to_vec()))?,
        };
        for (j, p) in pose.chunks_exact(4).enumerate() {
            check_pose(p, &format!("`poses`: row {j}: "))?;
        }
        let model_ref = &self.inner.models()[m.index()];
        let states: Vec<VehicleState> = pose
            .chunks_exact(4)
            .zip(&speed)
            .map(|(p, &v)| start_state(model_ref, self.inner.terrain(), p, v))
            .collect();
        for (j, s) in states.iter().enumerate() {
            Batch::check_state(s)
                .map_err(|e| value_err(format!("`poses`/`speeds`: row {j}: {e}")))?;
        }
        self.inner.reserve(states.len());
        let mut ids = Vec::with_capacity(states.len());
        for s in states {
            let id = self.inner.add(m, s).map_err(|e| batch_err(e, "poses"))?;
            self.id_hint.insert(id_to_int(id), id);
            ids.push(id);
        }
        let ints: Vec<u64> = ids.into_iter().map(id_to_int).collect();
        Ok(numpy::PyArray1::from_vec(py, ints).into_any())
    }

    /// Removes the vehicle `id`; the last row moves into its row. Raises `KeyError` for a
    /// stale id.
    fn remove(&mut self, id: i128) -> PyResult<()> {
        let vid = self.id_of(id)?;
        self.inner.remove(vid).map_err(|e| batch_err(e, "id"))?;
        self.id_hint.remove(&id_to_int(vid));
        Ok(())
    }

    /// Whether `id` names a vehicle of this batch.
    fn contains(&mut self, id: i128) -> bool {
        self.id_of(id).is_ok()
    }

    /// Row of vehicle `id` in the arrays (changes when vehicles are removed).
    fn row(&mut self, id: i128) -> PyResult<usize> {
        let vid = self.id_of(id)?;
        self.inner.row(vid).map_err(|e| batch_err(e, "id"))
    }

    /// The vehicle ids in row order, (N,) uint64.
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let ints: Vec<u64> = self.inner.ids().iter().copied().map(id_to_int).collect();
        numpy::PyArray1::from_vec(py, ints).into_any()
    }

    /// Model index of each row, (N,) int64.
    fn models_of<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = Vec::with_capacity(self.inner.len());
        for &id in self.inner.ids() {
            v.push(
                self.inner
                    .model_of(id)
                    .map_err(|e| batch_err(e, ""))?
                    .index() as i64,
            );
        }
        Ok(numpy::PyArray1::from_vec(py, v).into_any())
    }

    /// Puts rows `rows` ((K,) ints; default all N) on model `model`: each keeps its state
    /// and steps under that model from the next step (for domain randomisation: add a
    /// model per variant, then move rows onto them). All rows are checked first.
    #[pyo3(signature = (model, rows = None))]
    fn set_models(&mut self, model: i64, rows: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let m = self.model_id(model)?;
        let rows = self.rows_of(rows)?;
        for r in rows {
            let id = self.inner.ids()[r];
            self.inner
                .set_model_of(id, m)
                .map_err(|e| batch_err(e, "rows"))?;
        }
        Ok(())
    }

    /// Replaces the parameters of model `model` (validated first; `ValueError` naming the
    /// field, nothing changed): every vehicle on it keeps its state and steps under the
    /// new parameters from the next step.
    fn set_model_params(&mut self, model: i64, params: &PyVehicleParams) -> PyResult<()> {
        let m = self.model_id(model)?;
        let built = VehicleModel::new(params.inner.clone()).map_err(value_err)?;
        self.inner.set_model(m, built).map_err(|e| batch_err(e, ""))
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// Resets rows `rows` ((K,) ints) to rest on the ground at `poses` (K, 4) [x m, y m,
    /// yaw rad, lift m], moving at `speeds` (K,) m/s along the heading (default 0), with
    /// released controls. With `below` (K,) heights (m), each rests on the first ground
    /// below its height instead of the topmost (under a bridge of a mesh terrain). All
    /// rows are checked before any changes.
    #[pyo3(signature = (rows, poses, speeds = None, below = None))]
    fn reset(
        &mut self,
        rows: &Bound<'_, PyAny>,
        poses: &Bound<'_, PyAny>,
        speeds: Option<&Bound<'_, PyAny>>,
        below: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let rows = self.rows_of(Some(rows))?;
        let k = rows.len();
        let pose = with_rows(poses, "poses", k, 4, false, "[x, y, yaw, lift]", |p| {
            Ok(p.to_vec())
        })?;
        let speed = match speeds {
            None => vec![0.0; k],
            Some(s) => with_rows(s, "speeds", k, 0, true, "(m/s)", |v| Ok(v.to_vec()))?,
        };
        let below = below
            .map(|b| with_rows(b, "below", k, 0, true, "(m)", |v| Ok(v.to_vec())))
            .transpose()?;
        for (j, p) in pose.chunks_exact(4).enumerate() {
            check_pose(p, &format!("`poses`: row {j}: "))?;
        }
        // A height that is not finite finds no ground (the spawn would rest the car at
        // z = 0 as where there is none).
        if let Some(j) = below.iter().flatten().position(|z| !z.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "`below`: row {j} is {}; heights (m) must be finite",
                below.as_ref().map_or(f64::NAN, |b| b[j])
            )));
        }
        let mut planned = Vec::with_capacity(k);
        for (j, ((&r, p), &v)) in rows
            .iter()
            .zip(pose.chunks_exact(4))
            .zip(&speed)
            .enumerate()
        {
            let id = self.inner.ids()[r];
            let m = self.inner.model_of(id).map_err(|e| batch_err(e, ""))?;
            let model = &self.inner.models()[m.index()];
            let s = match &below {
                None => start_state(model, self.inner.terrain(), p, v),
                Some(z) => {
                    let mut s = rollcage::spawn_state_below(
                        model,
                        self.inner.terrain(),
                        p[0],
                        p[1],
                        z[j],
                        p[2],
                        p[3],
                    );
                    s.velocity_w = s.heading_w() * v;
                    s
                }
            };
            Batch::check_state(&s)
                .map_err(|e| value_err(format!("`poses`/`speeds`: row {r}: {e}")))?;
            planned.push((id, s));
        }
        for (id, s) in planned {
            self.inner
                .set_state(id, s)
                .map_err(|e| batch_err(e, "poses"))?;
            self.inner
                .set_controls(id, Controls::default())
                .map_err(|e| batch_err(e, ""))?;
        }
        Ok(())
    }

    /// Sets the pose of rows `rows` (default all N): `positions` (K, 3) m of the centre
    /// of mass, `quaternions` (K, 4) [x, y, z, w] body to world (normalised here).
    /// Velocities are kept.
    #[pyo3(signature = (positions, quaternions, rows = None))]
    fn set_poses(
        &mut self,
        positions: &Bound<'_, PyAny>,
        quaternions: &Bound<'_, PyAny>,
        rows: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let rows = self.rows_of(rows)?;
        let k = rows.len();
        let pos = with_rows(positions, "positions", k, 3, false, "[x, y, z] m", |p| {
            Ok(p.to_vec())
        })?;
        let quat = with_rows(
            quaternions,
            "quaternions",
            k,
            4,
            false,
            "[x, y, z, w]",
            |q| Ok(q.to_vec()),
        )?;
        let mut planned = Vec::with_capacity(k);
        for (i, &r) in rows.iter().enumerate() {
            let id = self.inner.ids()[r];
            let mut s = self.inner.state(id).map_err(|e| batch_err(e, ""))?;
            let q = Quat::from_array([
                quat[4 * i],
                quat[4 * i + 1],
                quat[4 * i + 2],
                quat[4 * i + 3],
            ]);
            let norm2: f64 = quat[4 * i..4 * i + 4].iter().map(|c| c * c).sum();
            if !(norm2 > 1e-24 && norm2.is_finite()) {
                return Err(PyValueError::new_err(format!(
                    "`quaternions`: row {i} must be a finite non-zero quaternion [x, y, z, w]"
                )));
            }
            s.position_w = Vec3::new(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
            s.rotation_wb = q.normalize();
            Batch::check_state(&s).map_err(|e| value_err(format!("`positions`: row {i}: {e}")))?;
            planned.push((id, s));
        }
        for (id, s) in planned {
            self.inner
                .set_state(id, s)
                .map_err(|e| batch_err(e, "positions"))?;
        }
        Ok(())
    }

    /// Sets the velocities of rows `rows` (default all N): `velocities` (K, 3) m/s and
    /// `angular_velocities` (K, 3) rad/s (kept when None), world frame.
    #[pyo3(signature = (velocities, angular_velocities = None, rows = None))]
    fn set_velocities(
        &mut self,
        velocities: &Bound<'_, PyAny>,
        angular_velocities: Option<&Bound<'_, PyAny>>,
        rows: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let rows = self.rows_of(rows)?;
        let k = rows.len();
        let vel = with_rows(
            velocities,
            "velocities",
            k,
            3,
            false,
            "[vx, vy, vz] m/s",
            |v| Ok(v.to_vec()),
        )?;
        let ang = match angular_velocities {
            None => None,
            Some(a) => Some(with_rows(
                a,
                "angular_velocities",
                k,
                3,
                false,
                "[wx, wy, wz] rad/s",
                |v| Ok(v.to_vec()),
            )?),
        };
        if vel
            .iter()
            .chain(ang.iter().flatten())
            .any(|v| !v.is_finite())
        {
            return Err(PyValueError::new_err(
                "`velocities`/`angular_velocities` must be finite",
            ));
        }
        let mut planned = Vec::with_capacity(k);
        for (i, &r) in rows.iter().enumerate() {
            let id = self.inner.ids()[r];
            let mut s = self.inner.state(id).map_err(|e| batch_err(e, ""))?;
            s.velocity_w = Vec3::new(vel[3 * i], vel[3 * i + 1], vel[3 * i + 2]);
            if let Some(a) = &ang {
                s.angular_velocity_w = Vec3::new(a[3 * i], a[3 * i + 1], a[3 * i + 2]);
            }
            Batch::check_state(&s).map_err(|e| value_err(format!("`velocities`: row {i}: {e}")))?;
            planned.push((id, s));
        }
        for (id, s) in planned {
            self.inner
                .set_state(id, s)
                .map_err(|e| batch_err(e, "velocities"))?;
        }
        Ok(())
    }

    /// Sets every vehicle's controls from `controls` shaped (N, 3) [throttle 0..1,
    /// brake 0..1, steer -1..1 (positive = left)] (or (3,) for all rows), with optional
    /// `handbrake` (N,) 0..1 (released when None) and `reverse` (N,) bool (kept when
    /// None). Out-of-range values are clamped; a NaN anywhere raises `ValueError` naming
    /// the row and control and changes nothing.
    #[pyo3(signature = (controls, handbrake = None, reverse = None))]
    pub(crate) fn set_controls(
        &mut self,
        controls: &Bound<'_, PyAny>,
        handbrake: Option<&Bound<'_, PyAny>>,
        reverse: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let n = self.inner.len();
        let mut buf = std::mem::take(&mut self.scratch);
        buf.clear();
        buf.resize(n * 4, 0.0);
        let filled = with_rows(
            controls,
            "controls",
            n,
            3,
            true,
            "[throttle, brake, steer]",
            |c| {
                for (row, dst) in c.chunks_exact(3).zip(buf.chunks_exact_mut(4)) {
                    dst[..3].copy_from_slice(row);
                }
                Ok(())
            },
        )
        .and_then(|_| match handbrake {
            None => Ok(()),
            Some(h) => with_rows(h, "handbrake", n, 0, true, "(0..1)", |h| {
                for (v, dst) in h.iter().zip(buf.chunks_exact_mut(4)) {
                    dst[3] = *v;
                }
                Ok(())
            }),
        });
        let result = filled.and_then(|_| match reverse {
            None => self
                .inner
                .set_controls_rows(&buf)
                .map_err(|e| batch_err(e, "controls")),
            Some(r) => {
                let rev = bools(r, "reverse", n, true)?;
                let mut all = Vec::with_capacity(n);
                for (row, (v, &back)) in buf.chunks_exact(4).zip(&rev).enumerate() {
                    let c = Controls {
                        throttle: v[0],
                        brake: v[1],
                        steer: v[2],
                        handbrake: v[3],
                        reverse: back,
                    }
                    .validated()
                    .map_err(|error| {
                        batch_err(rollcage::BatchError::Control { row, error }, "controls")
                    })?;
                    all.push(c);
                }
                for (id, c) in self.inner.ids().to_vec().into_iter().zip(all) {
                    self.inner
                        .set_controls(id, c)
                        .map_err(|e| batch_err(e, "controls"))?;
                }
                Ok(())
            }
        });
        self.scratch = buf;
        result
    }

    /// The controls in force, (N, 4) [throttle, brake, steer, handbrake] (clamped).
    #[pyo3(signature = (out = None))]
    fn controls<'py>(
        &self,
        py: Python<'py>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.inner.len();
        with_out(py, out, n, 4, false, |o| {
            for (dst, &id) in o.chunks_exact_mut(4).zip(self.inner.ids()) {
                let c = self.inner.controls(id).map_err(|e| batch_err(e, ""))?;
                dst.copy_from_slice(&[c.throttle, c.brake, c.steer, c.handbrake]);
            }
            Ok(())
        })
    }

    /// Reverse gear of each row, (N,) bool.
    fn reverse_gears<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = Vec::with_capacity(self.inner.len());
        for &id in self.inner.ids() {
            v.push(
                self.inner
                    .controls(id)
                    .map_err(|e| batch_err(e, ""))?
                    .reverse,
            );
        }
        Ok(numpy::PyArray1::from_vec(py, v).into_any())
    }

    /// Advances every vehicle `n` steps of `dt` seconds (default `self.dt`) under its
    /// controls, in one native call with the GIL released. A bad `dt` raises
    /// `ValueError` and changes nothing.
    #[pyo3(signature = (n = 1, dt = None))]
    #[pyo3(name = "step")]
    fn py_step(&mut self, py: Python<'_>, n: i128, dt: Option<f64>) -> PyResult<()> {
        let n = count(n, "n", u128::from(u32::MAX))?;
        self.step(py, n, dt)
    }

    /// The default step of `step` (s).
    #[getter]
    fn get_dt(&self) -> f64 {
        self.dt
    }

    #[setter]
    fn set_dt(&mut self, dt: f64) -> PyResult<()> {
        rollcage::step::check_time_step(dt).map_err(|e| value_err(format!("`dt`: {e}")))?;
        self.dt = dt;
        Ok(())
    }

    /// Threads `step` uses.
    #[getter]
    fn get_threads(&self) -> usize {
        self.inner.threads()
    }

    #[setter]
    fn set_threads(&mut self, threads: i128) -> PyResult<()> {
        let threads: usize = count(threads, "threads", usize::MAX as u128)?;
        self.inner
            .set_threads(threads)
            .map_err(|e| batch_err(e, "threads"))
    }

    /// The shared terrain: the very `Terrain` object the batch was made on.
    #[getter]
    fn terrain(&self, py: Python<'_>) -> Py<PyTerrain> {
        self.terrain_obj.clone_ref(py)
    }

    /// Rangefinder readings (m), (N, K): ray k starts at `origins_b[k]` (m, body frame,
    /// from the centre of mass) and points along `directions_b[k]` (body frame, any
    /// length > 1e-9), both (K, 3); the reading is the distance along it to the first
    /// ground or primitive within `range` (m, (0, 1e4]), `inf` where there is none, 0
    /// where the origin is inside one. `out=`: a float64
    /// (N, K) array to fill instead. ValueError naming the bad ray, range or `out`.
    /// Read on the batch's threads from 512 cars up (the same values). `vehicles=True`:
    /// the rays also meet the other cars' chassis boxes (a car's own is not seen).
    #[pyo3(signature = (origins_b, directions_b, range, out = None, vehicles = false))]
    fn rangefinders<'py>(
        &mut self,
        py: Python<'py>,
        origins_b: &Bound<'py, PyAny>,
        directions_b: &Bound<'py, PyAny>,
        range: f64,
        out: Option<&Bound<'py, PyAny>>,
        vehicles: bool,
    ) -> PyResult<Py<PyAny>> {
        let k = leading_len(origins_b);
        let n = self.inner.len();
        let batch = &mut self.inner;
        with_rows(origins_b, "origins_b", k, 3, false, "[x, y, z]", |o| {
            with_rows(
                directions_b,
                "directions_b",
                k,
                3,
                false,
                "[x, y, z]",
                |d| {
                    let rays: Vec<Rangefinder> = o
                        .chunks_exact(3)
                        .zip(d.chunks_exact(3))
                        .map(|(o, d)| {
                            Rangefinder::new(
                                Vec3::new(o[0], o[1], o[2]),
                                Vec3::new(d[0], d[1], d[2]),
                            )
                        })
                        .collect();
                    with_out(py, out, n, k, false, |buf| {
                        py.detach(|| {
                            guard(|| {
                                if vehicles {
                                    batch.rangefinders_seeing_vehicles(&rays, range, buf)
                                } else {
                                    batch.rangefinders_on_threads(&rays, range, buf)
                                }
                                .map_err(|e| batch_err(e, ""))
                            })
                        })
                    })
                },
            )
        })
        .map(Bound::unbind)
    }

    /// Centre-of-mass positions (m, world), (N, 3). `out=`: a float64 (N, 3) array to
    /// fill (no allocation) and return.
    #[pyo3(signature = (out = None))]
    fn positions(&mut self, py: Python<'_>, out: Option<&Bound<'_, PyAny>>) -> PyResult<Py<PyAny>> {
        self.read(py, Field::Position, out)
    }

    /// Orientations `rot_wb` as unit quaternions [x, y, z, w] (scalar last), (N, 4).
    #[pyo3(signature = (out = None))]
    fn quaternions(
        &mut self,
        py: Python<'_>,
        out: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        self.read(py, Field::Rotation, out)
    }

    /// Centre-of-mass velocities (m/s, world), (N, 3).
    #[pyo3(signature = (out = None))]
    fn velocities(
        &mut self,
        py: Python<'_>,
        out: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        self.read(py, Field::Velocity, out)
    }

    /// Angular velocities (rad/s, world), (N, 3).
    #[pyo3(signature = (out = None))]
    fn angular_velocities(
        &mut self,
        py: Python<'_>,
        out: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        self.read(py, Field::AngularVelocity, out)
    }

    /// Wheel touched the ground in the last step (1.0 / 0.0), (N, 4) FL, FR, RL, RR.
    #[pyo3(signature = (out = None))]
    fn wheel_contacts(
        &mut self,
        py: Python<'_>,
        out: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        self.read(py, Field::WheelInContact, out)
    }

    /// Wheel normal loads (N, >= 0), (N, 4).
    #[pyo3(signature = (out = None))]
    fn wheel_loads(
        &mut self,
        py: Python<'_>,
        out: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        self.read(py, Field::WheelLoad, out)
    }

    /// Suspension travel: spring compression d (m, >= 0, 0 when airborne), (N, 4).
    #[pyo3(signature = (out = None))]
    fn wheel_compressions(
        &mut self,
        py: Python<'_>,
        out: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        self.read(py, Field::WheelCompression, out)
    }

    /// Suspension length, mount to wheel centre along body -z (m), (N, 4).
    #[pyo3(signature = (out = None))]
    fn wheel_suspension_lengths(
        &mut self,
        py: Python<'_>,
        out: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        self.read(py, Field::WheelSuspensionLength, out)
    }

    /// Wheel rotation about the axle (rad, [-pi, pi), positive rolls forward), (N, 4).
    #[pyo3(signature = (out = None))]
    fn wheel_spin_angles(
        &mut self,
        py: Python<'_>,
        out: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        self.read(py, Field::WheelSpinAngle, out)
    }

    /// Wheel angular speed about the axle (rad/s, positive rolls forward), (N, 4).
    #[pyo3(signature = (out = None))]
    fn wheel_spin_rates(
        &mut self,
        py: Python<'_>,
        out: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        self.read(py, Field::WheelSpinRate, out)
    }

    /// Any state field by name (`Batch.FIELDS`), (N, width); width-1 fields (chassis
    /// contacts, airborne time, time) come as (N,).
    #[pyo3(signature = (name, out = None))]
    fn field(
        &mut self,
        py: Python<'_>,
        name: &str,
        out: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        self.read(py, field_by_name(name)?, out)
    }

    /// Several state fields by name, side by side, in one native call: (N, W) with W the
    /// sum of their widths (`Batch.FIELDS`), row r holding vehicle r's `names[0]`, then
    /// `names[1]`, ... `out=`: a C-contiguous float64 (N, W) array to fill and return.
    /// What an observation reads per step, instead of one call per field. `rows=`: only
    /// these rows (indices, negative from the end), (K, W) in their order: what a host
    /// reads after resetting a few cars (`IndexError` for a row out of range). One name
    /// given as a bare string reads as a list of it.
    #[pyo3(signature = (names, out = None, rows = None))]
    fn read_fields(
        &mut self,
        py: Python<'_>,
        names: &Bound<'_, PyAny>,
        out: Option<&Bound<'_, PyAny>>,
        rows: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        let names: Vec<String> = match names.extract::<String>() {
            Ok(one) => vec![one],
            Err(_) => names.extract().map_err(|_| {
                PyTypeError::new_err("`names` must be a field name or a sequence of them")
            })?,
        };
        let fields = names
            .iter()
            .map(|n| field_by_name(n))
            .collect::<PyResult<Vec<Field>>>()?;
        let width = fields.iter().map(|f| f.width()).sum();
        match rows {
            None => {
                let n = self.inner.len();
                let batch = &mut self.inner;
                with_out(py, out, n, width, false, |o| {
                    batch
                        .copy_fields_on_threads(&fields, o)
                        .map_err(|e| batch_err(e, "out"))
                })
            }
            Some(_) => {
                let rows = self.rows_of(rows)?;
                with_out(py, out, rows.len(), width, false, |o| {
                    self.inner
                        .copy_fields_of_rows(&fields, &rows, o)
                        .map_err(|e| batch_err(e, "out"))
                })
            }
        }
        .map(Bound::unbind)
    }

    /// (name, width, unit) of every state field `field` reads.
    #[classattr]
    #[pyo3(name = "FIELDS")]
    fn fields() -> Vec<(&'static str, usize, &'static str)> {
        Field::ALL
            .iter()
            .map(|f| (f.name(), f.width(), f.unit()))
            .collect()
    }

    /// Bit-exact hash of row `row`'s whole state (the core's `VehicleState::bit_hash`,
    /// FNV-1a over every number), as the golden tests pin it.
    fn state_hash(&self, row: i64) -> PyResult<u64> {
        let row = self.row_index(row, "")?;
        Ok(self.inner.state_at(row).bit_hash())
    }

    /// The whole batch as bytes (the core's `BatchSnapshot::to_bytes`: models, ids,
    /// controls and full states, versioned and checksummed; the terrain by its
    /// fingerprint, not copied). `restore` continues from it bit for bit.
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        guard(|| Ok(PyBytes::new(py, &self.inner.snapshot().to_bytes())))
    }

    /// Replaces the vehicles, models and ids with those of `data` (from `snapshot`),
    /// which must have been taken on this batch's terrain. Cut, changed, foreign or
    /// newer bytes, or another terrain, raise `ValueError` and change nothing.
    fn restore(&mut self, data: PyBackedBytes) -> PyResult<()> {
        guard(|| {
            let snap =
                BatchSnapshot::from_bytes(&data).map_err(|e| value_err(format!("`data`: {e}")))?;
            self.inner
                .restore(&snap)
                .map_err(|e| value_err(format!("`data`: {e}")))?;
            // Other ids now (filled again by the next lookup).
            self.id_hint.clear();
            self.models = (0..self.inner.models().len())
                .filter_map(|k| self.inner.model_id(k))
                .collect();
            Ok(())
        })
    }

    /// Row `row` as a vehicle snapshot (the core's `Vehicle::to_bytes`: parameters,
    /// state, controls and a fixed-step clock of this batch's `dt` with nothing
    /// accumulated), readable by `Vehicle.from_bytes`, `add_from_bytes`, the core and the
    /// C ABI's `rc_vehicle_restore`.
    fn vehicle_to_bytes<'py>(&self, py: Python<'py>, row: i64) -> PyResult<Bound<'py, PyBytes>> {
        guard(|| {
            let row = self.row_index(row, "")?;
            let id = self.inner.ids()[row];
            let m = self.inner.model_of(id).map_err(|e| batch_err(e, ""))?;
            let snap = VehicleSnapshot {
                model: self.inner.models()[m.index()].clone(),
                state: self.inner.state_at(row),
                controls: self.inner.controls(id).map_err(|e| batch_err(e, ""))?,
                clock: FixedStepClock::new(self.dt, 64).map_err(value_err)?,
            };
            Ok(PyBytes::new(py, &snap.to_bytes()))
        })
    }

    /// Adds the vehicle of a vehicle snapshot (`vehicle_to_bytes`, `Vehicle.to_bytes`,
    /// the core's `Vehicle::to_bytes`, the C ABI's `rc_vehicle_save`) with its state and
    /// controls; its parameters reuse an equal model or add one. Returns its id. The
    /// snapshot's clock is not used (the batch steps by `step`). Bad bytes raise
    /// `ValueError` and add nothing.
    fn add_from_bytes(&mut self, data: PyBackedBytes) -> PyResult<u64> {
        guard(|| {
            let snap = VehicleSnapshot::from_bytes(&data)
                .map_err(|e| value_err(format!("`data`: {e}")))?;
            self.add_snapshot(&snap)
        })
    }

    /// A batch of one on `terrain` holding the vehicle of a vehicle snapshot, with its
    /// `dt` the snapshot clock's step. Bad bytes raise `ValueError`.
    #[staticmethod]
    #[pyo3(signature = (terrain, data, threads = 1))]
    fn from_vehicle_bytes(
        terrain: Bound<'_, PyTerrain>,
        data: PyBackedBytes,
        threads: i128,
    ) -> PyResult<Self> {
        let threads = count(threads, "threads", usize::MAX as u128)?;
        guard(|| {
            let snap = VehicleSnapshot::from_bytes(&data)
                .map_err(|e| value_err(format!("`data`: {e}")))?;
            let mut b = PyBatch::build(terrain.clone().unbind(), threads, snap.clock.dt())?;
            b.add_snapshot(&snap)?;
            Ok(b)
        })
    }

    /// Pickle support: a batch is rebuilt on its terrain (pickled with it) with its
    /// thread count and `dt`, then given the state of `__getstate__`. The terrain is
    /// the batch's own `Terrain` object, so pickle's memo stores it once however many
    /// batches and envs of one pickle hold it.
    fn __getnewargs__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let terrain = self.terrain_obj.bind(py).clone().into_any();
        let threads = self.inner.threads().into_pyobject(py)?.into_any();
        let dt = self.dt.into_pyobject(py)?.into_any();
        PyTuple::new(py, [terrain, threads, dt])
    }

    /// `(snapshot(), vehicle_contact, wheel_vectors)`: the core's snapshot and the two
    /// settings that change what a step does or what it keeps.
    fn __getstate__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let snap = self.snapshot(py)?.into_any();
        let contact = self
            .inner
            .vehicle_contact()
            .into_pyobject(py)?
            .to_owned()
            .into_any();
        let keep = self
            .inner
            .keeps_wheel_vectors()
            .into_pyobject(py)?
            .to_owned()
            .into_any();
        PyTuple::new(py, [snap, contact, keep])
    }

    /// Reads `__getstate__`'s tuple, or the bare snapshot bytes that pickles made
    /// before the settings were stored (those keep a new batch's settings).
    fn __setstate__(&mut self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        if let Ok(data) = state.extract::<PyBackedBytes>() {
            return self.restore(data);
        }
        let (data, contact, keep): (PyBackedBytes, bool, bool) = state.extract()?;
        self.restore(data)?;
        self.inner.set_vehicle_contact(contact);
        self.inner.set_keep_wheel_vectors(keep);
        Ok(())
    }

    /// Bytes this batch stores per vehicle (state, the wheels' vectors when kept,
    /// controls, indices): 796, or 476 with `wheel_vectors` off.
    fn bytes_per_vehicle(&self) -> usize {
        Batch::bytes_per_vehicle(self.inner.keeps_wheel_vectors())
    }

    /// Whether the batch keeps each wheel's world vectors of the last step (contact
    /// point, ground normal, tyre force; on for a new batch). No field reads them and the
    /// step never does, so turning it off changes no trajectory and no field: it saves
    /// 320 B per vehicle, and `state_hash` and snapshots then see NaN in those vectors
    /// (turned back on: the tyre forces from the next step, a contact point and normal
    /// when the wheel next touches the ground).
    #[getter]
    fn wheel_vectors(&self) -> bool {
        self.inner.keeps_wheel_vectors()
    }

    #[setter]
    fn set_wheel_vectors(&mut self, keep: bool) {
        self.inner.set_keep_wheel_vectors(keep);
    }

    /// Whether the cars' chassis boxes collide with each other (off for a new batch).
    /// On, each pair meets through the chassis contact's spring and damper in series,
    /// worked out from every car's state before each step (so any thread count gives
    /// the same bits); `step(n)` then takes its n steps one at a time for all cars.
    /// Wheels do not collide. Cars that never meet step the same bits either way.
    #[getter]
    fn vehicle_contact(&self) -> bool {
        self.inner.vehicle_contact()
    }

    #[setter]
    fn set_vehicle_contact(&mut self, on: bool) {
        self.inner.set_vehicle_contact(on);
    }

    /// Keeps room for at least `pairs` (0-800000) pairs of cars whose bounding boxes
    /// overlap in one step of vehicle contact (two per car are kept anyway), so that no
    /// step finding up to that many allocates; beyond it a step grows the list once.
    /// Never shrinks; 488 bytes a pair (with the contact report's).
    fn reserve_contact_pairs(&mut self, pairs: usize) -> PyResult<()> {
        self.inner
            .reserve_contact_pairs(pairs)
            .map_err(|e| batch_err(e, "pairs"))
    }

    /// Per car, how many contact points it shared with other cars in the last step
    /// (0 = touching none; all 0 with `vehicle_contact` off), float64 (N,) like the
    /// other fields. `out=`: a float64 (N,) array to fill and return.
    #[pyo3(signature = (out = None))]
    fn vehicle_contact_points(
        &self,
        py: Python<'_>,
        out: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        let n = self.inner.len();
        with_out(py, out, n, 1, true, |o| {
            let mut points = vec![0u32; n];
            self.inner
                .vehicle_contact_points(&mut points)
                .map_err(|e| batch_err(e, "out"))?;
            for (o, &p) in o.iter_mut().zip(&points) {
                *o = f64::from(p);
            }
            Ok(())
        })
        .map(Bound::unbind)
    }

    /// The pairs of cars whose chassis boxes touched during the last `step` call (in
    /// any of its steps), as a dict of arrays over the P pairs, sorted by rows: `a`, `b`
    /// (uint64 ids) and `row_a` < `row_b` (int64 rows), `steps` (int64, how many of the
    /// call's steps they touched in), `points` (int64, 1-8, the most in a step),
    /// `impulse` (P, 3: the impulse `b` gave `a` over those steps, N s, world; `b` got
    /// the opposite), and of the step they closed fastest in: `normal` (P, 3: the unit
    /// normal along which `b` pushes `a`), `point` (P, 3: the contact points' mean, m,
    /// world), `depth` (the deepest overlap at the step's start, m; negative for a fast
    /// crash that closed a gap within the step) and `approach_speed` (m/s, closing along
    /// the normal at the step's start; negative when separating). Empty arrays with
    /// `vehicle_contact` off, before the first step, and for a car whose state was set
    /// since.
    fn vehicle_contact_pairs<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let pairs: Vec<_> = self.inner.vehicle_contact_pairs().collect();
        let n = pairs.len();
        let d = pyo3::types::PyDict::new(py);
        let row = |id| {
            self.inner
                .row(id)
                .map(|r| r as i64)
                .map_err(|e| batch_err(e, "id"))
        };
        let ids = |f: fn(&rollcage::VehicleContactPair) -> VehicleId| {
            numpy::PyArray1::from_vec(py, pairs.iter().map(|p| id_to_int(f(p))).collect())
        };
        d.set_item("a", ids(|p| p.a))?;
        d.set_item("b", ids(|p| p.b))?;
        let rows_a: Vec<i64> = pairs.iter().map(|p| row(p.a)).collect::<PyResult<_>>()?;
        let rows_b: Vec<i64> = pairs.iter().map(|p| row(p.b)).collect::<PyResult<_>>()?;
        d.set_item("row_a", numpy::PyArray1::from_vec(py, rows_a))?;
        d.set_item("row_b", numpy::PyArray1::from_vec(py, rows_b))?;
        let count = |f: fn(&rollcage::VehicleContactPair) -> u32| {
            numpy::PyArray1::from_vec(py, pairs.iter().map(|p| i64::from(f(p))).collect())
        };
        d.set_item("steps", count(|p| p.steps))?;
        d.set_item("points", count(|p| p.points))?;
        let vectors = |f: fn(&rollcage::VehicleContactPair) -> Vec3| {
            let flat: Vec<f64> = pairs.iter().flat_map(|p| f(p).to_array()).collect();
            numpy::PyArrayMethods::reshape(&numpy::PyArray1::from_vec(py, flat), [n, 3])
        };
        d.set_item("impulse", vectors(|p| p.impulse_w)?)?;
        d.set_item("normal", vectors(|p| p.normal_w)?)?;
        d.set_item("point", vectors(|p| p.point_w)?)?;
        let scalars = |f: fn(&rollcage::VehicleContactPair) -> f64| {
            numpy::PyArray1::from_vec(py, pairs.iter().map(f).collect())
        };
        d.set_item("depth", scalars(|p| p.depth))?;
        d.set_item("approach_speed", scalars(|p| p.approach_speed))?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Batch(vehicles={}, models={}, threads={}, dt={})",
            self.inner.len(),
            self.models.len(),
            self.inner.threads(),
            self.dt
        )
    }
}
