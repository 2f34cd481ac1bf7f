//! The Drive task's per-step arithmetic (`rollcage.envs.DriveTask`): reward, episode
//! flags, waypoint advance and observation, row by row over the task's numpy buffers.
//!
//! The task itself (episodes, resets, spaces, rendering) is Python; only this inner
//! loop is native. Written with numpy calls it cost about 25 calls of 1-5 us each per
//! step whatever the number of rows, which for one env (`rollcage/Drive-v0`) was about
//! 20 times the physics of its frame. The arithmetic is the numpy code's, operation for
//! operation in float64 (the C library's `hypot`, which numpy's calls too), so
//! observations and rewards are the same bits (`tests/test_envs.py` checks it against
//! that code).
//!
//! Errors: a buffer of the wrong dtype raises `TypeError` (pyo3's conversion), of the
//! wrong shape or not contiguous `ValueError`; counters saturate instead of
//! overflowing, and both calls run under [`guard`] like the rest of the module.

use numpy::{
    PyReadonlyArray2, PyReadonlyArray3, PyReadwriteArray1, PyReadwriteArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::shape_str;
use crate::guard;

/// Columns of the task's state rows (`envs._STATE_FIELDS`, 25 wide): position_w 0:3,
/// velocity_b 3:6, angular_velocity_b 6:9, world_down_b 9:12, wheel_in_contact 12:16,
/// rotation_matrix_wb 16:25 (row-major, `R[r][c]` at `ROTATION + 3 r + c`).
const STATE_WIDTH: usize = 25;
const ROTATION: usize = 16;
/// Observation width (`envs.OBS_SIZE`); columns 0:13 are state columns 3:16.
const OBS_WIDTH: usize = 16;

/// A buffer's data (`as_slice()` or `as_slice_mut()`), if its shape is `want` and it
/// is C-contiguous.
fn slice_of<S>(
    data: Result<S, numpy::AsSliceError>,
    shape: &[usize],
    want: &[usize],
    name: &str,
) -> PyResult<S> {
    if shape != want {
        return Err(PyValueError::new_err(format!(
            "`{name}` must be shaped {}, got {}",
            shape_str(want),
            shape_str(shape)
        )));
    }
    data.map_err(|_| PyValueError::new_err(format!("`{name}` must be C-contiguous")))
}

/// Horizontal offset (m, world) from a row's position to its target, and its length.
#[inline]
fn offset_to(state: &[f64], target: &[f64]) -> (f64, f64, f64) {
    let (dx, dy) = (target[0] - state[0], target[1] - state[1]);
    (dx, dy, dx.hypot(dy))
}

/// One step's bookkeeping of every row, after the physics and the state read:
/// `steps += 1`; reward = progress towards the target (`prev_dist - dist`), plus
/// `waypoint_bonus` when it comes within `reach_radius` (the target then moves to the
/// next waypoint, clamped to the last), minus `rollover_penalty` when lost (tilted
/// below `tilt_limit_cos`, beyond `half_map` of the origin in x or y, or a non-finite
/// position); `prev_dist` becomes the distance to the (new) target; terminated = lost
/// or every waypoint reached; truncated = `steps >= max_steps` and not terminated.
#[pyfunction]
#[allow(clippy::too_many_arguments)] // the task's buffers, passed as they are
pub(crate) fn drive_task_step(
    state: PyReadonlyArray2<'_, f64>,
    waypoints: PyReadonlyArray3<'_, f64>,
    mut target: PyReadwriteArray1<'_, i64>,
    mut target_xy: PyReadwriteArray2<'_, f64>,
    mut steps: PyReadwriteArray1<'_, i64>,
    mut prev_dist: PyReadwriteArray1<'_, f64>,
    mut reward: PyReadwriteArray1<'_, f64>,
    mut terminated: PyReadwriteArray1<'_, bool>,
    mut truncated: PyReadwriteArray1<'_, bool>,
    reach_radius: f64,
    waypoint_bonus: f64,
    rollover_penalty: f64,
    max_steps: i64,
    half_map: f64,
    tilt_limit_cos: f64,
) -> PyResult<()> {
    guard(|| {
        let n = state.shape()[0];
        let wshape = waypoints.shape().to_vec();
        let count = wshape.get(1).copied().unwrap_or(0);
        if count == 0 {
            return Err(PyValueError::new_err(
                "`waypoints` must hold at least one waypoint per row",
            ));
        }
        let st = slice_of(state.as_slice(), state.shape(), &[n, STATE_WIDTH], "state")?;
        let wps = slice_of(waypoints.as_slice(), &wshape, &[n, count, 2], "waypoints")?;
        let shape = target.shape().to_vec();
        let target = slice_of(target.as_slice_mut(), &shape, &[n], "target")?;
        let shape = target_xy.shape().to_vec();
        let target_xy = slice_of(target_xy.as_slice_mut(), &shape, &[n, 2], "target_xy")?;
        let shape = steps.shape().to_vec();
        let steps = slice_of(steps.as_slice_mut(), &shape, &[n], "steps")?;
        let shape = prev_dist.shape().to_vec();
        let prev_dist = slice_of(prev_dist.as_slice_mut(), &shape, &[n], "prev_dist")?;
        let shape = reward.shape().to_vec();
        let reward = slice_of(reward.as_slice_mut(), &shape, &[n], "reward")?;
        let shape = terminated.shape().to_vec();
        let terminated = slice_of(terminated.as_slice_mut(), &shape, &[n], "terminated")?;
        let shape = truncated.shape().to_vec();
        let truncated = slice_of(truncated.as_slice_mut(), &shape, &[n], "truncated")?;
        let last = count as i64 - 1;
        for r in 0..n {
            let s = &st[r * STATE_WIDTH..(r + 1) * STATE_WIDTH];
            let txy = &mut target_xy[2 * r..2 * r + 2];
            steps[r] = steps[r].saturating_add(1);
            let (_, _, mut dist) = offset_to(s, txy);
            let mut rew = prev_dist[r] - dist;
            if dist < reach_radius {
                rew += waypoint_bonus;
                target[r] = target[r].saturating_add(1);
                let k = target[r].clamp(0, last) as usize;
                let w = &wps[(r * count + k) * 2..(r * count + k) * 2 + 2];
                txy.copy_from_slice(w);
                dist = offset_to(s, txy).2;
            }
            prev_dist[r] = dist;
            // Tilted past the limit (body z . world z = R[2][2]), off the map, or NaN.
            let lost = s[ROTATION + 8] < tilt_limit_cos
                || s[0].abs() > half_map
                || s[1].abs() > half_map
                || !(s[0] + s[1] + s[2]).is_finite();
            if lost {
                rew -= rollover_penalty;
            }
            reward[r] = rew;
            terminated[r] = target[r] >= count as i64 || lost;
            truncated[r] = steps[r] >= max_steps && !terminated[r];
        }
        Ok(())
    })
}

/// Observations of every row into `obs` (N, 16) float32 (module doc of `envs`): state
/// columns 3:16, then the horizontal unit direction to the target in the body frame
/// (the world offset turned by `R^T`, its length floored at 1e-9 m) and the distance.
#[pyfunction]
pub(crate) fn drive_task_observe(
    state: PyReadonlyArray2<'_, f64>,
    target_xy: PyReadonlyArray2<'_, f64>,
    mut obs: PyReadwriteArray2<'_, f32>,
) -> PyResult<()> {
    guard(|| {
        let n = state.shape()[0];
        let st = slice_of(state.as_slice(), state.shape(), &[n, STATE_WIDTH], "state")?;
        let txy = slice_of(
            target_xy.as_slice(),
            target_xy.shape(),
            &[n, 2],
            "target_xy",
        )?;
        let shape = obs.shape().to_vec();
        let obs = slice_of(obs.as_slice_mut(), &shape, &[n, OBS_WIDTH], "obs")?;
        for r in 0..n {
            let s = &st[r * STATE_WIDTH..(r + 1) * STATE_WIDTH];
            let o = &mut obs[r * OBS_WIDTH..(r + 1) * OBS_WIDTH];
            for (o, &v) in o[..13].iter_mut().zip(&s[3..16]) {
                *o = v as f32;
            }
            let (dx, dy, dist) = offset_to(s, &txy[2 * r..2 * r + 2]);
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
        Ok(())
    })
}
