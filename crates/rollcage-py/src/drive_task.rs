//! The Drive task's native half (`rollcage.envs.DriveTask`): one call per env step
//! sets the controls, steps the batch, reads the state and does the task's reward,
//! episode flags and waypoint advance, row by row; a second call writes the
//! observations. Both work over the task's numpy buffers, held by [`DriveTaskCore`].
//!
//! The task itself (episodes, resets, spaces, rendering) is Python; only this inner
//! loop is native. Written with numpy calls it cost about 25 calls of 1-5 us each per
//! step whatever the number of rows, which for one env (`rollcage/Drive-v0`) was about
//! 20 times the physics of its frame; as one native function per buffer set it still
//! spent a few microseconds taking its dozen buffers through the numpy crate's checked
//! borrows. The core checks its buffers once, when it is made, and then reads and
//! writes them in place. The arithmetic is the numpy code's, operation for operation in
//! float64 (the C library's `hypot`, which numpy's calls too), so observations and
//! rewards are the same bits (`tests/test_envs.py` checks it against that code).
//!
//! Errors: a buffer of the wrong dtype raises `TypeError` (pyo3's conversion), of the
//! wrong shape, not contiguous, read-only or overlapping another `ValueError`; a batch
//! of another size `ValueError`; NaN actions `ValueError` as `Batch.set_controls`.
//! Counters saturate instead of overflowing, and every call runs under [`guard`].

use numpy::{Element, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rollcage::Field;

use crate::arrays::shape_str;
use crate::batch::PyBatch;
use crate::errors::batch_err;
use crate::guard;

/// Columns of the task's state rows (`envs._STATE_FIELDS`, 25 wide): position_w 0:3,
/// velocity_b 3:6, angular_velocity_b 6:9, world_down_b 9:12, wheel_in_contact 12:16,
/// rotation_matrix_wb 16:25 (row-major, `R[r][c]` at `ROTATION + 3 r + c`).
const STATE_FIELDS: [Field; 6] = [
    Field::Position,
    Field::VelocityBody,
    Field::AngularVelocityBody,
    Field::WorldDownBody,
    Field::WheelInContact,
    Field::RotationMatrix,
];
const STATE_WIDTH: usize = 25;
const ROTATION: usize = 16;
/// Observation width (`envs.OBS_SIZE`); columns 0:13 are state columns 3:16.
const OBS_WIDTH: usize = 16;

/// One of the task's numpy buffers, kept by the core: its array and the shape it must
/// keep.
struct Buffer<T: Element> {
    /// The numpy array (a reference: numpy will not resize it while the core lives).
    array: Py<PyArrayDyn<T>>,
    /// The shape it was checked at.
    shape: Vec<usize>,
    /// Its argument name, for errors.
    name: &'static str,
}

impl<T: Element> Buffer<T> {
    /// `array` if it has `shape`, is C-contiguous and writeable.
    fn new(
        array: &Bound<'_, PyArrayDyn<T>>,
        shape: &[usize],
        name: &'static str,
    ) -> PyResult<Self> {
        if array.shape() != shape {
            return Err(PyValueError::new_err(format!(
                "`{name}` must be shaped {}, got {}",
                shape_str(shape),
                shape_str(array.shape())
            )));
        }
        if !array.is_c_contiguous() {
            return Err(PyValueError::new_err(format!(
                "`{name}` must be C-contiguous"
            )));
        }
        // Writeable (and not borrowed elsewhere) now: the checked borrow says so.
        array
            .try_readwrite()
            .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?;
        Ok(Buffer {
            array: array.clone().unbind(),
            shape: shape.to_vec(),
            name,
        })
    }

    /// Where its data lies: (first byte, bytes).
    fn span(&self, py: Python<'_>) -> (usize, usize) {
        let a = self.array.bind(py);
        (a.data() as usize, a.len() * core::mem::size_of::<T>())
    }

    /// Whether the array still has the shape it was checked at, is C-contiguous and
    /// writeable: [`Buffer::slice`]'s checks, for a call to make before it changes
    /// anything.
    fn check(&self, py: Python<'_>) -> PyResult<()> {
        let a = self.array.bind(py);
        if a.shape() != self.shape.as_slice() || !a.is_c_contiguous() {
            return Err(PyValueError::new_err(format!(
                "`{}` was reshaped to {} (the task needs {})",
                self.name,
                shape_str(a.shape()),
                shape_str(&self.shape)
            )));
        }
        // SAFETY: `as_array_ptr` is a live array object while `a` is bound; numpy's own
        // flag checks read its fields the same way.
        let flags = unsafe { (*numpy::npyffi::_PyArray_GET_ITEM_DATA(a.as_array_ptr())).flags };
        if flags & numpy::npyffi::flags::NPY_ARRAY_WRITEABLE == 0 {
            return Err(PyValueError::new_err(format!(
                "`{}` was made read-only (the task writes into it)",
                self.name
            )));
        }
        Ok(())
    }

    /// The data, for the length of one call of the core.
    ///
    /// # Safety
    /// The caller holds the GIL for as long as the slice lives and runs no Python code
    /// meanwhile (so neither Python nor another native call can touch the buffer), and
    /// holds no other slice of it. The buffers of one core never overlap
    /// ([`DriveTaskCore::new`] checks), so slices of different buffers may be held
    /// together. Its shape and writeability are checked again here, since Python may
    /// reshape an array in place or clear its `writeable` flag; its memory cannot move
    /// while the core holds a reference to it (numpy refuses to resize an array that is
    /// referenced).
    #[allow(clippy::mut_from_ref)] // each buffer is sliced once per call, under the GIL
    unsafe fn slice<'a>(&'a self, py: Python<'a>) -> PyResult<&'a mut [T]> {
        self.check(py)?;
        let a = self.array.bind(py);
        // SAFETY: as this function's contract; contiguity and writeability were just
        // checked.
        unsafe { a.as_slice_mut() }
            .map_err(|e| PyValueError::new_err(format!("`{}`: {e}", self.name)))
    }
}

/// The constants of the task's bookkeeping (`envs.DriveTask`'s arguments).
#[derive(Clone, Copy, Debug)]
struct Rules {
    /// Horizontal distance (m) within which a waypoint counts as reached.
    reach_radius: f64,
    /// Reward added when a waypoint is reached.
    waypoint_bonus: f64,
    /// Reward taken away when the car is lost (tilted, off the map, not finite).
    rollover_penalty: f64,
    /// Steps after which an episode is truncated.
    max_steps: i64,
    /// Half the side of the square (m, world x and y about the origin) beyond which
    /// the car is off the map.
    half_map: f64,
    /// Cosine of the tilt limit: the car is lost when its body z . world z (R[2][2])
    /// falls below it.
    tilt_limit_cos: f64,
}

/// The Drive task's buffers, checked once: state (N, 25) as `envs._STATE_FIELDS`,
/// waypoints (N, W, 2), target (N,) int64, target_xy (N, 2), steps (N,) int64,
/// prev_dist (N,), reward (N,), terminated and truncated (N,) bool, obs (N, 16) float32;
/// and the rules of the task. Internal to `rollcage.envs`.
#[pyclass(module = "rollcage._rollcage", name = "DriveTaskCore")]
pub(crate) struct DriveTaskCore {
    /// Rows (cars) of the task.
    n: usize,
    /// (N, 25) state read after each step (m, m/s, rad/s; columns at `STATE_FIELDS`).
    state: Buffer<f64>,
    /// (N, W, 2) waypoints per row (m, world x, y).
    waypoints: Buffer<f64>,
    /// (N,) index of each row's current waypoint.
    target: Buffer<i64>,
    /// (N, 2) each row's current waypoint (m, world x, y).
    target_xy: Buffer<f64>,
    /// (N,) steps of each row's episode.
    steps: Buffer<i64>,
    /// (N,) horizontal distance to the current waypoint after the last step (m).
    prev_dist: Buffer<f64>,
    /// (N,) reward of the last step.
    reward: Buffer<f64>,
    /// (N,) whether the last step ended the episode (lost or every waypoint reached).
    terminated: Buffer<bool>,
    /// (N,) whether the last step ran out of steps (and did not terminate).
    truncated: Buffer<bool>,
    /// (N, 16) observations (module doc of `envs`).
    obs: Buffer<f32>,
    /// The task's constants.
    rules: Rules,
}

#[pymethods]
impl DriveTaskCore {
    /// The state fields read into `state`, in column order (`Batch.FIELDS` names).
    #[classattr]
    #[pyo3(name = "STATE_FIELDS")]
    fn state_fields() -> Vec<&'static str> {
        STATE_FIELDS.iter().map(|f| f.name()).collect()
    }

    #[new]
    #[allow(clippy::too_many_arguments)] // the task's buffers, passed as they are
    #[pyo3(signature = (state, waypoints, target, target_xy, steps, prev_dist, reward,
        terminated, truncated, obs, reach_radius, waypoint_bonus, rollover_penalty,
        max_steps, half_map, tilt_limit_cos))]
    fn new(
        py: Python<'_>,
        state: &Bound<'_, PyArrayDyn<f64>>,
        waypoints: &Bound<'_, PyArrayDyn<f64>>,
        target: &Bound<'_, PyArrayDyn<i64>>,
        target_xy: &Bound<'_, PyArrayDyn<f64>>,
        steps: &Bound<'_, PyArrayDyn<i64>>,
        prev_dist: &Bound<'_, PyArrayDyn<f64>>,
        reward: &Bound<'_, PyArrayDyn<f64>>,
        terminated: &Bound<'_, PyArrayDyn<bool>>,
        truncated: &Bound<'_, PyArrayDyn<bool>>,
        obs: &Bound<'_, PyArrayDyn<f32>>,
        reach_radius: f64,
        waypoint_bonus: f64,
        rollover_penalty: f64,
        max_steps: i64,
        half_map: f64,
        tilt_limit_cos: f64,
    ) -> PyResult<Self> {
        guard(|| {
            let n = state.shape().first().copied().unwrap_or(0);
            let count = waypoints.shape().get(1).copied().unwrap_or(0);
            if count == 0 {
                return Err(PyValueError::new_err(
                    "`waypoints` must hold at least one waypoint per row",
                ));
            }
            let core = DriveTaskCore {
                n,
                state: Buffer::new(state, &[n, STATE_WIDTH], "state")?,
                waypoints: Buffer::new(waypoints, &[n, count, 2], "waypoints")?,
                target: Buffer::new(target, &[n], "target")?,
                target_xy: Buffer::new(target_xy, &[n, 2], "target_xy")?,
                steps: Buffer::new(steps, &[n], "steps")?,
                prev_dist: Buffer::new(prev_dist, &[n], "prev_dist")?,
                reward: Buffer::new(reward, &[n], "reward")?,
                terminated: Buffer::new(terminated, &[n], "terminated")?,
                truncated: Buffer::new(truncated, &[n], "truncated")?,
                obs: Buffer::new(obs, &[n, OBS_WIDTH], "obs")?,
                rules: Rules {
                    reach_radius,
                    waypoint_bonus,
                    rollover_penalty,
                    max_steps,
                    half_map,
                    tilt_limit_cos,
                },
            };
            core.check_disjoint(py)?;
            Ok(core)
        })
    }

    /// Reads the batch's state into `state` (the batch must have the task's N rows).
    fn read(&self, py: Python<'_>, mut batch: PyRefMut<'_, PyBatch>) -> PyResult<()> {
        guard(|| {
            self.check_rows(&batch)?;
            // SAFETY: GIL held, no Python code runs while the slice lives (the batch's
            // threads run Rust only, and this one waits for them), one slice.
            let state = unsafe { self.state.slice(py)? };
            batch
                .inner
                .copy_fields_on_threads(&STATE_FIELDS, state)
                .map_err(|e| batch_err(e, "state"))
        })
    }

    /// One env step of every row: `Batch.set_controls(actions)`, `Batch.step(substeps)`
    /// (the GIL released), the state read, then the bookkeeping
    /// (`envs.DriveTask.step`) into reward, terminated and truncated. NaN actions raise
    /// `ValueError` and change nothing.
    fn step(
        &self,
        py: Python<'_>,
        mut batch: PyRefMut<'_, PyBatch>,
        actions: &Bound<'_, PyAny>,
        substeps: u32,
    ) -> PyResult<()> {
        guard(|| {
            self.check_rows(&batch)?;
            self.check_buffers(py)?;
            batch.set_controls(actions, None, None)?;
            batch.step(py, substeps, None)?;
            // SAFETY: GIL held from here to the end of the call, no Python code runs
            // while the slices live (the batch's worker threads below run Rust only, and
            // this thread waits for them), one slice per buffer, and the buffers are
            // disjoint.
            let (
                state,
                wps,
                target,
                target_xy,
                steps,
                prev_dist,
                reward,
                terminated,
                truncated,
                obs,
            ) = unsafe {
                (
                    self.state.slice(py)?,
                    self.waypoints.slice(py)?,
                    self.target.slice(py)?,
                    self.target_xy.slice(py)?,
                    self.steps.slice(py)?,
                    self.prev_dist.slice(py)?,
                    self.reward.slice(py)?,
                    self.terminated.slice(py)?,
                    self.truncated.slice(py)?,
                    self.obs.slice(py)?,
                )
            };
            let rows = TaskRows::new(
                self.n, target, target_xy, steps, prev_dist, terminated, truncated, obs,
            );
            let count = self.waypoints.shape[1];
            let (rules, wps) = (&self.rules, &*wps);
            // The state read, the bookkeeping and the observation of each row in one
            // pass over the batch's threads, each row by the thread that read it.
            batch
                .inner
                .copy_fields_and_visit(&STATE_FIELDS, state, reward, |r, s, reward| {
                    // SAFETY: the pass gives each row `r < n` to one call, once.
                    let mut row = unsafe { rows.row(r) };
                    let (reward_r, offset) =
                        book_row(rules, &wps[r * count * 2..(r + 1) * count * 2], s, &mut row);
                    *reward = reward_r;
                    // The bookkeeping's offset to the (new) target: what `observe_row`
                    // would work out again.
                    observe_with(s, offset, row.obs);
                })
                .map_err(|e| batch_err(e, "state"))
        })
    }

    /// Reads the state of `rows` (indices of the batch's rows) into their rows of
    /// `state`, and writes their distance to the target into `prev_dist` and their
    /// observations, after a reset of those rows (their `target_xy` set): every other
    /// row is left as it is. A row out of range raises `IndexError` and changes nothing.
    fn read_rows(&self, py: Python<'_>, batch: PyRef<'_, PyBatch>, rows: Vec<i64>) -> PyResult<()> {
        guard(|| {
            self.check_rows(&batch)?;
            let rows = row_indices(&rows, self.n)?;
            // SAFETY: GIL held, no Python code runs while the slices live, one slice per
            // buffer, and the buffers are disjoint.
            let (st, txy, prev_dist, obs) = unsafe {
                (
                    self.state.slice(py)?,
                    self.target_xy.slice(py)?,
                    self.prev_dist.slice(py)?,
                    self.obs.slice(py)?,
                )
            };
            for &r in &rows {
                let s = &mut st[r * STATE_WIDTH..(r + 1) * STATE_WIDTH];
                batch
                    .inner
                    .copy_fields_of_rows(&STATE_FIELDS, &[r], s)
                    .map_err(|e| batch_err(e, "rows"))?;
                // The distance the first step's progress is measured from, as the step's
                // bookkeeping keeps it.
                let offset = offset_to(s, &txy[2 * r..2 * r + 2]);
                prev_dist[r] = offset.2;
                observe_with(s, offset, &mut obs[r * OBS_WIDTH..(r + 1) * OBS_WIDTH]);
            }
            Ok(())
        })
    }

    /// Observations of every row into `obs` (module doc of `envs`), from the state last
    /// read: state columns 3:16, then the horizontal unit direction to the target in the
    /// body frame (the world offset turned by `R^T`, its length floored at 1e-9 m) and
    /// the distance.
    fn observe(&self, py: Python<'_>) -> PyResult<()> {
        guard(|| {
            // SAFETY: GIL held, no Python code runs while the slices live, one slice per
            // buffer, and the buffers are disjoint.
            let (st, txy, obs) = unsafe {
                (
                    self.state.slice(py)?,
                    self.target_xy.slice(py)?,
                    self.obs.slice(py)?,
                )
            };
            for r in 0..self.n {
                observe_row(
                    &st[r * STATE_WIDTH..(r + 1) * STATE_WIDTH],
                    &txy[2 * r..2 * r + 2],
                    &mut obs[r * OBS_WIDTH..(r + 1) * OBS_WIDTH],
                );
            }
            Ok(())
        })
    }
}

impl DriveTaskCore {
    /// `ValueError` unless `batch` has the task's N rows.
    fn check_rows(&self, batch: &PyBatch) -> PyResult<()> {
        let len = batch.inner.len();
        if len == self.n {
            Ok(())
        } else {
            Err(PyValueError::new_err(format!(
                "the batch has {len} vehicles, the task {} rows",
                self.n
            )))
        }
    }

    /// `ValueError` unless every buffer still has its shape, C-contiguous and writeable
    /// (checked before a call changes anything; the slices check again).
    fn check_buffers(&self, py: Python<'_>) -> PyResult<()> {
        self.state.check(py)?;
        self.waypoints.check(py)?;
        self.target.check(py)?;
        self.target_xy.check(py)?;
        self.steps.check(py)?;
        self.prev_dist.check(py)?;
        self.reward.check(py)?;
        self.terminated.check(py)?;
        self.truncated.check(py)?;
        self.obs.check(py)
    }

    /// `ValueError` if two of the buffers share memory (views of one array, say).
    fn check_disjoint(&self, py: Python<'_>) -> PyResult<()> {
        let spans = [
            (self.state.name, self.state.span(py)),
            (self.waypoints.name, self.waypoints.span(py)),
            (self.target.name, self.target.span(py)),
            (self.target_xy.name, self.target_xy.span(py)),
            (self.steps.name, self.steps.span(py)),
            (self.prev_dist.name, self.prev_dist.span(py)),
            (self.reward.name, self.reward.span(py)),
            (self.terminated.name, self.terminated.span(py)),
            (self.truncated.name, self.truncated.span(py)),
            (self.obs.name, self.obs.span(py)),
        ];
        for (k, (a, (sa, la))) in spans.iter().enumerate() {
            for (b, (sb, lb)) in &spans[k + 1..] {
                if *la > 0 && *lb > 0 && sa < &(sb + lb) && sb < &(sa + la) {
                    return Err(PyValueError::new_err(format!(
                        "`{a}` and `{b}` share memory; the task needs separate buffers"
                    )));
                }
            }
        }
        Ok(())
    }
}

/// Horizontal offset (m, world) from a row's position to its target, and its length.
#[inline]
fn offset_to(state: &[f64], target: &[f64]) -> (f64, f64, f64) {
    let (dx, dy) = (target[0] - state[0], target[1] - state[1]);
    (dx, dy, dx.hypot(dy))
}

/// Row indices from Python: `IndexError` for one outside `0..n`.
fn row_indices(rows: &[i64], n: usize) -> PyResult<Vec<usize>> {
    rows.iter()
        .map(|&r| {
            usize::try_from(r).ok().filter(|&r| r < n).ok_or_else(|| {
                pyo3::exceptions::PyIndexError::new_err(format!(
                    "row {r} out of range for {n} rows"
                ))
            })
        })
        .collect()
}

/// One row's bookkeeping after a step (`envs.DriveTask.step`), from its state row `s`
/// and its waypoints `wps` (W x 2): counts the step, advances the target when it is
/// within reach, updates the distance and the episode flags, and returns the reward
/// and the offset to the (new) target with its length, as [`offset_to`] gives them.
#[inline]
fn book_row(
    rules: &Rules,
    wps: &[f64],
    s: &[f64],
    row: &mut TaskRow<'_>,
) -> (f64, (f64, f64, f64)) {
    let count = wps.len() / 2;
    let last = count as i64 - 1;
    *row.steps = row.steps.saturating_add(1);
    let mut offset = offset_to(s, row.target_xy);
    let mut reward = *row.prev_dist - offset.2;
    if offset.2 < rules.reach_radius {
        reward += rules.waypoint_bonus;
        *row.target = row.target.saturating_add(1);
        let k = (*row.target).clamp(0, last) as usize;
        row.target_xy.copy_from_slice(&wps[2 * k..2 * k + 2]);
        offset = offset_to(s, row.target_xy);
    }
    *row.prev_dist = offset.2;
    // Tilted past the limit (body z . world z = R[2][2]), off the map, or NaN.
    let lost = s[ROTATION + 8] < rules.tilt_limit_cos
        || s[0].abs() > rules.half_map
        || s[1].abs() > rules.half_map
        || !(s[0] + s[1] + s[2]).is_finite();
    if lost {
        reward -= rules.rollover_penalty;
    }
    *row.terminated = *row.target >= count as i64 || lost;
    *row.truncated = *row.steps >= rules.max_steps && !*row.terminated;
    (reward, offset)
}

/// One row's observation (module doc of `envs`) from its state row `s` and target
/// `txy`: state columns 3:16, then the horizontal unit direction to the target in the
/// body frame (the world offset turned by `R^T`, its length floored at 1e-9 m) and the
/// distance.
#[inline]
fn observe_row(s: &[f64], txy: &[f64], o: &mut [f32]) {
    observe_with(s, offset_to(s, txy), o);
}

/// [`observe_row`] with the offset to the target and its length already worked out
/// (`offset_to(s, txy)`).
#[inline]
fn observe_with(s: &[f64], (dx, dy, dist): (f64, f64, f64), o: &mut [f32]) {
    for (o, &v) in o[..13].iter_mut().zip(&s[3..16]) {
        *o = v as f32;
    }
    // Body x and y of the world offset (dx, dy, 0): R[0][k] dx + R[1][k] dy.
    let bx = dx * s[ROTATION] + dy * s[ROTATION + 3];
    let by = dx * s[ROTATION + 1] + dy * s[ROTATION + 4];
    let norm = bx.hypot(by);
    // As numpy's `maximum`: a NaN length stays NaN.
    let norm = if norm < 1e-9 { 1e-9 } else { norm };
    o[13] = (bx / norm) as f32;
    o[14] = (by / norm) as f32;
    o[15] = dist as f32;
}

/// One row of the task's per-row buffers (all but the state, the waypoints and the
/// reward), borrowed for one call of the step's pass.
struct TaskRow<'a> {
    /// Index of the current waypoint.
    target: &'a mut i64,
    /// The current waypoint (m, world x, y).
    target_xy: &'a mut [f64],
    /// Steps of the episode.
    steps: &'a mut i64,
    /// Horizontal distance to the current waypoint after the last step (m).
    prev_dist: &'a mut f64,
    /// Whether the last step ended the episode.
    terminated: &'a mut bool,
    /// Whether the last step ran out of steps.
    truncated: &'a mut bool,
    /// The observation (16 values).
    obs: &'a mut [f32],
}

/// The task's per-row buffers as raw pointers, so that the threads of one pass over
/// the batch each write the rows they were given. Made from the buffers' slices, which
/// it borrows for `'a`.
struct TaskRows<'a> {
    n: usize,
    target: *mut i64,
    target_xy: *mut f64,
    steps: *mut i64,
    prev_dist: *mut f64,
    terminated: *mut bool,
    truncated: *mut bool,
    obs: *mut f32,
    _borrow: core::marker::PhantomData<&'a mut [f64]>,
}

// SAFETY: the pointers are only turned into references by `row`, whose contract keeps
// the rows handed to different threads apart; the data are plain numbers.
unsafe impl Sync for TaskRows<'_> {}

impl<'a> TaskRows<'a> {
    /// The buffers of `n` rows (their lengths are the task's: checked by the shapes).
    #[allow(clippy::too_many_arguments)] // the task's buffers, one each
    fn new(
        n: usize,
        target: &'a mut [i64],
        target_xy: &'a mut [f64],
        steps: &'a mut [i64],
        prev_dist: &'a mut [f64],
        terminated: &'a mut [bool],
        truncated: &'a mut [bool],
        obs: &'a mut [f32],
    ) -> Self {
        assert!(
            target.len() == n
                && target_xy.len() == 2 * n
                && steps.len() == n
                && prev_dist.len() == n
                && terminated.len() == n
                && truncated.len() == n
                && obs.len() == OBS_WIDTH * n,
            "the task's buffers were checked to be shaped for {n} rows"
        );
        TaskRows {
            n,
            target: target.as_mut_ptr(),
            target_xy: target_xy.as_mut_ptr(),
            steps: steps.as_mut_ptr(),
            prev_dist: prev_dist.as_mut_ptr(),
            terminated: terminated.as_mut_ptr(),
            truncated: truncated.as_mut_ptr(),
            obs: obs.as_mut_ptr(),
            _borrow: core::marker::PhantomData,
        }
    }

    /// Row `r` of every buffer.
    ///
    /// # Safety
    /// No other `TaskRow` of row `r` may be alive: each row is taken once per pass.
    #[allow(clippy::mut_from_ref)] // disjoint rows, by the contract above
    unsafe fn row(&self, r: usize) -> TaskRow<'_> {
        assert!(r < self.n, "row {r} of {}", self.n);
        // SAFETY: `r < n` keeps every pointer inside its buffer (`new` checked the
        // lengths), and the caller keeps row `r` to one borrower.
        unsafe {
            TaskRow {
                target: &mut *self.target.add(r),
                target_xy: core::slice::from_raw_parts_mut(self.target_xy.add(2 * r), 2),
                steps: &mut *self.steps.add(r),
                prev_dist: &mut *self.prev_dist.add(r),
                terminated: &mut *self.terminated.add(r),
                truncated: &mut *self.truncated.add(r),
                obs: core::slice::from_raw_parts_mut(self.obs.add(OBS_WIDTH * r), OBS_WIDTH),
            }
        }
    }
}
