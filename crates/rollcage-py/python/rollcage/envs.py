"""gymnasium environments over :class:`rollcage.Batch`: drive to waypoints on hills.

``rollcage/Drive-v0`` (:class:`DriveEnv`) and its native vector form
(:class:`DriveVectorEnv`, ``gymnasium.make_vec("rollcage/Drive-v0", num_envs=N)``) run
the same vectorised task code (:class:`DriveTask`) over a batch of 1 or N cars; the
vector env steps all copies in one native call and autoresets in any of gymnasium's
modes (``NEXT_STEP`` by default, ``SAME_STEP``, ``DISABLED``), matching
``SyncVectorEnv`` over N ``DriveEnv`` step for step.

Task (one episode): a sedan starts at rest at a random place and heading on hills of
about +-3 m (256 m x 256 m heightfield) and must pass ``n_waypoints`` waypoints in
order, each 15-30 m from the previous.

- Action, ``Box(3,)`` float32: [throttle 0..1, brake 0..1, steer -1..1 (positive = left)].
- Observation, ``Box(16,)`` (``Box(16 + K,)`` with K rangefinders) float32, body frame (x forward, y left, z up), with finite
  bounds that the physics and the task guarantee (:func:`observation_bounds`):

  ========  =====================================================  ==================
  index     component                                              bounds
  ========  =====================================================  ==================
  0:3       centre-of-mass velocity, body x (+ forward), y (+      +-MAX_LINEAR_SPEED
            left), z (+ up) (m/s)
  3:6       angular velocity about body x, y, z (rad/s, right-     +-MAX_ANGULAR_SPEED
            handed: + z turns left, + x rolls the right side down)
  6:9       gravity direction (world -z) in body x, y, z (unit;    [-1, 1]
            (0, 0, -1) upright)
  9:13      wheel touches the ground, FL, FR, RL, RR (1 / 0)       [0, 1]
  13:15     horizontal unit direction to the current waypoint in   [-1, 1]
            body x, y (the world offset turned into the body;
            (1, 0) dead ahead, + y to the left)
  15        horizontal distance to the current waypoint (m)        [0, D]
  16:16+K   only with ``rangefinders=(origins_b, directions_b,     [0, 1]
            range)``: each ray's reading over ``range``, 1 where
            it meets nothing within it (:class:`DriveTask`)
  ========  =====================================================  ==================

  The step clamps speed to ``rollcage.MAX_LINEAR_SPEED`` (1000 m/s) and angular speed
  to ``rollcage.MAX_ANGULAR_SPEED`` (200 rad/s), so no component of either vector in
  any frame exceeds them (the float32 rounding of the observation absorbs the clamp's
  last-bit rounding). ``D = ceil(sqrt(2) (100 + 126 + MAX_LINEAR_SPEED frame_time))``
  m (344 m at the default 1/60 s): waypoints lie within 100 m of the origin in x and y,
  a car further than 126 m out in x or y ends its episode, and one env step moves it at
  most ``MAX_LINEAR_SPEED frame_time``. The bounds hold for every state the env's own
  steps and resets produce; a state written by hand (``task.batch.set_poses``, or
  stepping on after an episode ended without a reset) may leave them.
- Reward per step: metres of progress towards the current waypoint, ``waypoint_bonus``
  per waypoint reached (within ``reach_radius`` m), ``-rollover_penalty`` when the car
  rolls over (tilt > 70 degrees) or leaves the map.
- Terminated: rolled over, left the map, or every waypoint reached. Truncated: after
  ``max_steps`` steps (default 1200 = 20 s).
- One env step is ``frame_time`` = 1/60 s of simulated time in ``substeps`` equal
  physics steps (default 1 step of 1/60 s; ``substeps=4`` gives 1/240 s steps).
"""

from __future__ import annotations

from collections import deque
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ._rollcage import MAX_ANGULAR_SPEED, MAX_LINEAR_SPEED, Batch, DriveTaskCore, Terrain, VehicleParams

__all__ = ["DriveEnv", "DriveVectorEnv", "DriveTask", "drive_terrain", "observation_bounds", "OBS_SIZE"]

OBS_SIZE = 16
MAP_SIZE = 256.0  # m, side of the square heightfield centred on the origin
# m: a car beyond this in world x or y is off the map (its episode ends)
_HALF_MAP = 0.5 * MAP_SIZE - 2.0
_START_LIMIT = 40.0  # m: starts are drawn with |x|, |y| < this
_WAYPOINT_LIMIT = 100.0  # m: waypoints are clipped to |x|, |y| <= this
_TILT_LIMIT_COS = float(np.cos(np.radians(70.0)))
_DEFAULT_MAX_STEPS = 1200  # env steps per episode unless told (20 s at 1/60 s)


def observation_bounds(frame_time: float = 1.0 / 60.0, rangefinders: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) float32 (16 + ``rangefinders``,) of the Drive observation for env steps of
    ``frame_time`` s (module doc): velocity +-``MAX_LINEAR_SPEED`` m/s and angular
    velocity +-``MAX_ANGULAR_SPEED`` rad/s (the step's clamps), the unit gravity
    direction and waypoint direction in [-1, 1], contacts in [0, 1], and the distance
    to the waypoint in [0, D] m, ``D = ceil(sqrt(2) (100 + 126 + MAX_LINEAR_SPEED
    frame_time))``: a waypoint within 100 m of the origin per axis, the car within the
    126 m of the map per axis before the step, plus the most one step can move it; then
    each rangefinder's reading over its range in [0, 1]."""
    reach = _WAYPOINT_LIMIT + _HALF_MAP + MAX_LINEAR_SPEED * float(frame_time)
    high = np.ones(OBS_SIZE + int(rangefinders), dtype=np.float32)
    high[0:3] = MAX_LINEAR_SPEED
    high[3:6] = MAX_ANGULAR_SPEED
    high[6:15] = 1.0
    high[15] = np.ceil(np.hypot(reach, reach))
    low = -high
    low[9:13] = 0.0
    low[15:] = 0.0
    return low, high
_TERRAIN: Terrain | None = None


def drive_terrain() -> Terrain:
    """The Drive task's hills (built once and shared: terrains are immutable)."""
    global _TERRAIN
    if _TERRAIN is None:
        _TERRAIN = Terrain.hills(samples=129, size=MAP_SIZE, amplitude=3.0)
    return _TERRAIN


def _check_rangefinders(rays: tuple[Any, Any, float] | None) -> tuple[np.ndarray, np.ndarray, float] | None:
    """``rangefinders`` as (origins (K, 3), directions (K, 3), range), checked once by
    reading them on a batch of one car (the core's messages name the bad ray)."""
    if rays is None:
        return None
    try:
        origins, directions, rng = rays
    except (TypeError, ValueError):
        raise ValueError("`rangefinders` must be (origins_b (K, 3), directions_b (K, 3), range m)") from None
    origins = np.array(origins, dtype=float, ndmin=2)
    directions = np.array(directions, dtype=float, ndmin=2)
    if origins.shape != directions.shape or origins.ndim != 2 or origins.shape[1] != 3 or len(origins) == 0:
        raise ValueError(f"`rangefinders`: origins {origins.shape} and directions {directions.shape} must both be (K, 3), K >= 1")
    probe = Batch(Terrain.flat())
    probe.add(probe.add_model(VehicleParams.sedan()))
    try:
        probe.rangefinders(origins, directions, float(rng))
    except ValueError as e:
        raise ValueError(f"`rangefinders`: {e}") from None
    return origins, directions, float(rng)


# Up to this many randomised fields, construction checks every corner of their ranges.
_MAX_CORNER_FIELDS = 12


def _check_randomize(
    params: VehicleParams, randomize: dict[str, tuple[float, float]] | None
) -> dict[str, tuple[float, float]]:
    """``randomize`` checked: float fields of :class:`VehicleParams` with finite ranges
    ``low <= high``, whose corners (every combination of low and high ends, up to
    ``_MAX_CORNER_FIELDS`` fields; the two all-low and all-high ones beyond) give valid
    parameters. Each limit of the parameters is monotone in each field, so a box whose
    corners are valid is valid throughout."""
    out: dict[str, tuple[float, float]] = {}
    for name, rng in (randomize or {}).items():
        if not isinstance(getattr(params, name, None), float):
            raise ValueError(f"`randomize`: {name!r} is not a number field of VehicleParams")
        lo, hi = (float(x) for x in rng)
        if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
            raise ValueError(f"`randomize`: {name!r} range ({lo}, {hi}) must be finite with low <= high")
        out[name] = (lo, hi)
    k = len(out)
    corners = range(2**k) if k <= _MAX_CORNER_FIELDS else (0, 2**k - 1)
    ranges = list(out.values())
    for bits in corners:
        ends = [(bits >> f) & 1 for f in range(k)]
        values = np.array([r[e] for r, e in zip(ranges, ends)])
        try:
            _randomized_params(params, list(out), values).validate()
        except ValueError as e:
            which = ", ".join(f"{n}={v:g}" for n, v in zip(out, values))
            raise ValueError(f"`randomize`: the corner ({which}) of the ranges gives invalid parameters: {e}") from None
    return out


def _randomized_params(params: VehicleParams, fields: list[str], values: np.ndarray) -> VehicleParams:
    """A copy of ``params`` with ``fields`` set to ``values``; a mass scales the inertia
    with it (the same body, denser or lighter)."""
    p = params.copy()
    for f, v in zip(fields, values):
        if f == "mass":
            k = float(v) / params.mass
            p.inertia_b = tuple(tuple(k * x for x in row) for row in params.inertia_b)  # type: ignore[assignment]
        setattr(p, f, float(v))
    return p


def sample_episodes(
    rngs: list[np.random.Generator], n_waypoints: int
) -> tuple[np.ndarray, np.ndarray]:
    """New episodes, one per generator: start poses [x m, y m, yaw rad, lift m] (K, 4)
    and waypoints (K, n_waypoints, 2) (m). Each row draws ``3 + 2 n_waypoints`` numbers
    from its own generator, in one call: x and y uniform in [-40, 40) m, the yaw in
    [-pi, pi), then per waypoint a turn of the heading in [-1, 1) rad and a distance in
    [15, 30) m from the previous point, each point clipped to +-100 m. The arithmetic
    runs over all rows at once (a reset of 1024 copies took about 70 us a row with one
    draw call per number)."""
    k = len(rngs)
    u = np.empty((k, 3 + 2 * n_waypoints))
    for row, rng in zip(u, rngs):
        rng.random(out=row)
    # `Generator.uniform(low, high)` is `low + (high - low) * random()`: the same values.
    s0, s1 = -_START_LIMIT, 2.0 * _START_LIMIT
    x, y = s0 + s1 * u[:, 0], s0 + s1 * u[:, 1]
    yaw = -np.pi + (np.pi - -np.pi) * u[:, 2]
    turns = -1.0 + 2.0 * u[:, 3::2]
    dists = 15.0 + 15.0 * u[:, 4::2]
    # Sequential sums along each row: heading k = yaw + turn 0 + ... + turn k.
    headings = np.cumsum(np.concatenate((yaw[:, None], turns), axis=1), axis=1)[:, 1:]
    dx, dy = dists * np.cos(headings), dists * np.sin(headings)
    wps = np.empty((k, n_waypoints, 2))
    px, py = x, y
    for w in range(n_waypoints):
        px = np.clip(px + dx[:, w], -_WAYPOINT_LIMIT, _WAYPOINT_LIMIT)
        py = np.clip(py + dy[:, w], -_WAYPOINT_LIMIT, _WAYPOINT_LIMIT)
        wps[:, w, 0], wps[:, w, 1] = px, py
    poses = np.stack([x, y, yaw, np.zeros(k)], axis=1)
    return poses, wps


# What the task reads from the batch each step (``DriveTaskCore.STATE_FIELDS``), as the
# columns of ``DriveTask.state`` (N, 25): position_w 0:3 | velocity_b 3:6 |
# angular_velocity_b 6:9 | world_down_b 9:12 | wheel_in_contact 12:16 |
# rotation_matrix_wb 16:25 (row-major). Columns 3:16 are observation 0:13 as they are.
_STATE_FIELDS = tuple(DriveTaskCore.STATE_FIELDS)
_STATE_WIDTH = sum(w for name, w, _ in Batch.FIELDS if name in _STATE_FIELDS)  # 25
_R = 16  # first column of the rotation matrix: R[r][c] is column _R + 3 r + c


class DriveTask:
    """The Drive task vectorised over the N rows of one :class:`Batch`.

    Holds the batch, the per-row episode data (waypoints, target index, step count) and
    preallocated arrays: the state read each step (``state``, (N, 25), columns as listed
    at ``_STATE_FIELDS``; ``pos`` and ``contacts`` are views of it), and the outputs of
    :meth:`step` and :meth:`observe`, which the next call overwrites (copy what you
    keep). The body-frame quantities come from the core already rotated; a step
    allocates no numpy array unless a row is reset. A step is one native call
    (``DriveTaskCore.step``: controls, physics with the GIL released, then each row's
    state read, reward, flags and observation in one pass over the batch's threads, the
    numpy code it replaced operation for operation), over these buffers, which the core
    checked once and updates in place (they are never rebound), so one row costs what
    the physics does. A reset reads and observes only the rows it resets.

    ``randomize`` maps number fields of :class:`VehicleParams` to uniform ranges
    ``(low, high)``: each row then has a model of its own, redrawn at every reset of the
    row (``randomized``, (N, fields), holds the current values; a mass scales the
    inertia with it).

    ``terrain`` is the ground to drive on (default :func:`drive_terrain`, the hills): any
    :class:`Terrain`, a mesh included. Starts are drawn within 40 m of the origin and
    waypoints within 100 m, and leaving the 256 m square around the origin ends an
    episode, so it needs ground over that square.

    ``rangefinders`` ``(origins_b, directions_b, range)`` adds K rays fixed to each car
    (both (K, 3), body frame; :meth:`Batch.rangefinders`) to the observation: columns
    16:16+K hold each reading over ``range`` (m), 1 where a ray meets nothing within it,
    so the observation stays finite and in [0, 1] there. They are read after every step
    and reset, on the batch's threads from 512 cars up.
    """

    def __init__(
        self,
        num_envs: int,
        *,
        params: VehicleParams | None = None,
        frame_time: float = 1.0 / 60.0,
        substeps: int = 1,
        max_steps: int = _DEFAULT_MAX_STEPS,
        n_waypoints: int = 5,
        reach_radius: float = 4.0,
        waypoint_bonus: float = 5.0,
        rollover_penalty: float = 20.0,
        threads: int = 1,
        randomize: dict[str, tuple[float, float]] | None = None,
        terrain: Terrain | None = None,
        rangefinders: tuple[Any, Any, float] | None = None,
    ) -> None:
        if num_envs < 1 or substeps < 1 or max_steps < 1 or n_waypoints < 1:
            raise ValueError("num_envs, substeps, max_steps and n_waypoints must be >= 1")
        for name, value in (("reach_radius", reach_radius), ("waypoint_bonus", waypoint_bonus),
                            ("rollover_penalty", rollover_penalty)):
            if not np.isfinite(float(value)):
                raise ValueError(f"`{name}` must be finite, got {value}")
        if reach_radius < 0:
            raise ValueError(f"`reach_radius` must be >= 0 m, got {reach_radius}")
        n = self.n = int(num_envs)
        self.substeps = int(substeps)
        self.max_steps = int(max_steps)
        self.n_waypoints = int(n_waypoints)
        self.reach_radius = float(reach_radius)
        self.waypoint_bonus = float(waypoint_bonus)
        self.rollover_penalty = float(rollover_penalty)
        self.frame_time = float(frame_time)  # s per env step
        self.terrain = terrain if terrain is not None else drive_terrain()
        self.batch = Batch(self.terrain, threads=threads, dt=frame_time / substeps)
        self.batch.wheel_vectors = False  # observations read fields only: 476 B per car
        self.params = (params if params is not None else VehicleParams.sedan()).copy()
        self.batch.add_model(self.params)
        self.batch.add_many(0, np.zeros((n, 4)))
        self.randomize = _check_randomize(self.params, randomize)
        # Per row, the values of the randomised fields this episode (columns in the order
        # of ``randomize``); each row on a model of its own when any field is randomised.
        self.randomized = np.tile([getattr(self.params, f) for f in self.randomize], (n, 1))
        self._draw_low = np.array([lo for lo, _ in self.randomize.values()])
        self._draw_high = np.array([hi for _, hi in self.randomize.values()])
        if self.randomize:
            for r in range(1, n):
                self.batch.set_models(self.batch.add_model(self.params), rows=[r])
        self.waypoints = np.zeros((n, n_waypoints, 2))
        self.target_xy = np.zeros((n, 2))  # current waypoint of each row (m)
        self.target = np.zeros(n, dtype=np.int64)
        self.steps = np.zeros(n, dtype=np.int64)
        self.prev_dist = np.zeros(n)
        # State, row per car, filled by read().
        self.state = np.zeros((n, _STATE_WIDTH))
        self.pos = self.state[:, 0:3]
        self.contacts = self.state[:, 12:16]
        # Outputs. The native core writes the first 16 columns of the observation into
        # `_core_obs`; with rangefinders, `obs` is wider and gets a copy of them.
        self._rays = _check_rangefinders(rangefinders)
        k = 0 if self._rays is None else len(self._rays[0])
        self._core_obs = np.zeros((n, OBS_SIZE), dtype=np.float32)
        self.obs = self._core_obs if k == 0 else np.zeros((n, OBS_SIZE + k), dtype=np.float32)
        self._readings = np.zeros((n, k))
        self.reward = np.zeros(n)
        self.terminated = np.zeros(n, dtype=bool)
        self.truncated = np.zeros(n, dtype=bool)
        # The native half of step, observe and read, over these buffers (checked once;
        # they are updated in place and never rebound).
        self._core = self._make_core()

    def _make_core(self) -> DriveTaskCore:
        return DriveTaskCore(
            self.state, self.waypoints, self.target, self.target_xy, self.steps,
            self.prev_dist, self.reward, self.terminated, self.truncated, self._core_obs,
            self.reach_radius, self.waypoint_bonus, self.rollover_penalty, self.max_steps,
            _HALF_MAP, _TILT_LIMIT_COS,
        )

    # -- copy.deepcopy and pickle: the batch pickles itself (a snapshot: the copy steps
    # on bit for bit), the arrays as they are; the native core, which holds no state of
    # its own, and the views of ``state`` are made again over the copy's arrays.
    def __getstate__(self) -> dict[str, Any]:
        d = self.__dict__.copy()
        for k in ("_core", "pos", "contacts"):
            del d[k]
        return d

    def __setstate__(self, d: dict[str, Any]) -> None:
        self.__dict__.update(d)
        self.pos = self.state[:, 0:3]
        self.contacts = self.state[:, 12:16]
        self._core = self._make_core()

    @property
    def axes(self) -> np.ndarray:
        """Body axes in the world, (N, 3, 3): ``axes[:, i]`` is body axis i (a copy)."""
        return np.ascontiguousarray(self.state[:, _R:].reshape(self.n, 3, 3).transpose(0, 2, 1))

    # -- state ------------------------------------------------------------------------
    def read(self) -> None:
        """Reads the batch state into ``state`` in one native call (no allocation)."""
        self._core.read(self.batch)

    def reset_rows(self, rows: np.ndarray, rngs: list[np.random.Generator]) -> None:
        """New episodes for ``rows`` (K,), drawing from ``rngs[i]`` for row ``rows[i]``."""
        poses, waypoints = sample_episodes(rngs, self.n_waypoints)
        if self.randomize:
            # Drawn after the episode, so a seed gives the same episodes either way; all
            # checked before any row changes.
            fields = list(self.randomize)
            drawn = np.array([rng.uniform(self._draw_low, self._draw_high) for rng in rngs])
            drawn = drawn.reshape(len(rngs), len(fields))
            params = [_randomized_params(self.params, fields, v) for v in drawn]
            for r, p in zip(rows, params):
                try:
                    p.validate()
                except ValueError as e:
                    raise ValueError(f"`randomize`: the values drawn for row {r} give invalid parameters: {e}") from None
            for r, p in zip(rows, params):
                self.batch.set_model_params(r, p)
            self.randomized[rows] = drawn
        self.waypoints[rows] = waypoints
        self.batch.reset(rows, poses)
        self.target[rows] = 0
        self.steps[rows] = 0
        self.target_xy[rows] = self.waypoints[rows, 0]
        # The state, distance to the target and observation of these rows only (every
        # row's are read and worked out by each step).
        self._core.read_rows(self.batch, rows)
        self._observe_rangefinders()

    @property
    def rangefinder_count(self) -> int:
        """K, the rangefinders the observation holds after its 16 columns."""
        return self._readings.shape[1]

    def _observe_rangefinders(self) -> None:
        """Columns 16: of ``obs``: every row's rangefinders over their range, and a copy
        of the 16 columns the core wrote (nothing to do without rangefinders)."""
        if self._rays is None:
            return
        origins, directions, rng = self._rays
        self.batch.rangefinders(origins, directions, rng, out=self._readings)
        np.minimum(self._readings, rng, out=self._readings)
        self._readings *= 1.0 / rng
        self.obs[:, :OBS_SIZE] = self._core_obs
        self.obs[:, OBS_SIZE:] = self._readings


    def observe(self) -> np.ndarray:
        """Observations (N, 16 + K) float32 from the state last read (see module doc), in
        a buffer that the next call overwrites. ``step`` and ``reset_rows`` keep ``obs``
        up to date themselves; this recomputes every row, for a state edited since (the
        rangefinders from the batch's current state)."""
        self._core.observe()
        self._observe_rangefinders()
        return self.obs

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Applies ``actions`` (N, 3), steps one frame, returns (reward (N,) float64,
        terminated (N,) bool, truncated (N,) bool), in buffers that the next call
        overwrites.

        Per row: progress towards the current waypoint (m), plus ``waypoint_bonus`` when
        within ``reach_radius`` of it (the next one becomes the target), minus
        ``rollover_penalty`` when lost (tilted past 70 degrees: body z . world z =
        R[2][2]; off the map; or a non-finite position). Terminated: lost or every
        waypoint reached; truncated: ``max_steps`` steps and not terminated. Also reads
        the state and writes the observations (``obs``) of every row: after the physics,
        all of it is one pass over the batch's threads."""
        self._core.step(self.batch, actions, self.substeps)
        self._observe_rangefinders()
        return self.reward, self.terminated, self.truncated

    def info_row(self, r: int) -> dict[str, Any]:
        return {"waypoints_reached": int(self.target[r]), "distance": float(self.prev_dist[r])}


# -- drawing (numpy only) ---------------------------------------------------------------
def _background(size: int, t: Terrain) -> np.ndarray:
    """Hill-shaded top-down image of the task's terrain, (size, size, 3) uint8, row 0 at
    the north edge (y = +MAP_SIZE/2)."""
    c = (np.arange(size) + 0.5) / size * MAP_SIZE - 0.5 * MAP_SIZE
    gx, gy = np.meshgrid(c, c[::-1])
    h = t.heights_at(np.stack([gx.ravel(), gy.ravel()], axis=1)).reshape(size, size)
    h = np.nan_to_num(h)
    dy, dx = np.gradient(h)
    shade = np.clip(0.75 + 2.0 * (dx - dy), 0.35, 1.0)
    tone = (h - h.min()) / max(np.ptp(h), 1e-9)
    img = np.empty((size, size, 3))
    img[..., 0] = (90 + 60 * tone) * shade
    img[..., 1] = (140 + 60 * tone) * shade
    img[..., 2] = (80 + 40 * tone) * shade
    return img.astype(np.uint8)


def _to_px(xy: np.ndarray, size: int) -> np.ndarray:
    s = size / MAP_SIZE
    return np.stack([(xy[..., 0] + 0.5 * MAP_SIZE) * s, (0.5 * MAP_SIZE - xy[..., 1]) * s], -1)


def _disc(img: np.ndarray, centre: np.ndarray, radius: float, colour: tuple[int, int, int]) -> None:
    size = img.shape[0]
    cx, cy = centre
    x0, x1 = int(max(cx - radius - 1, 0)), int(min(cx + radius + 2, size))
    y0, y1 = int(max(cy - radius - 1, 0)), int(min(cy + radius + 2, size))
    if x0 >= x1 or y0 >= y1:
        return
    yy, xx = np.mgrid[y0:y1, x0:x1]
    mask = (xx + 0.5 - cx) ** 2 + (yy + 0.5 - cy) ** 2 <= radius * radius
    img[y0:y1, x0:x1][mask] = colour


def _polygon(img: np.ndarray, pts: np.ndarray, colour: tuple[int, int, int]) -> None:
    """Fills a convex polygon given in pixel coordinates (counter-clockwise or not)."""
    size = img.shape[0]
    x0, y0 = np.floor(pts.min(axis=0)).astype(int).clip(0, size)
    x1, y1 = (np.ceil(pts.max(axis=0)).astype(int) + 1).clip(0, size)
    if x0 >= x1 or y0 >= y1:
        return
    yy, xx = np.mgrid[y0:y1, x0:x1] + 0.5
    inside_pos = np.ones(xx.shape, dtype=bool)
    inside_neg = np.ones(xx.shape, dtype=bool)
    for a, b in zip(pts, np.roll(pts, -1, axis=0)):
        cross = (b[0] - a[0]) * (yy - a[1]) - (b[1] - a[1]) * (xx - a[0])
        inside_pos &= cross >= 0
        inside_neg &= cross <= 0
    img[y0:y1, x0:x1][inside_pos | inside_neg] = colour


class DriveEnv(gym.Env[np.ndarray, np.ndarray]):
    """``rollcage/Drive-v0``: drive a sedan through waypoints on hills (module doc).

    Keyword arguments are those of :class:`DriveTask` (``frame_time``, ``substeps``,
    ``max_steps``, ``n_waypoints``, ``reach_radius``, ``waypoint_bonus``,
    ``rollover_penalty``, ``params``) plus ``render_mode`` ("rgb_array": a top-down
    (256, 256, 3) uint8 image of the whole map) and ``render_size`` (pixels). The
    instance's ``metadata["render_fps"]`` is 1 / ``frame_time`` (60 by default).
    ``observation_space`` is ``Box(*observation_bounds(frame_time))``: finite bounds per
    component, each from the physics or the task (module doc).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 60}

    def __init__(self, render_mode: str | None = None, render_size: int = 256, **task: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.task = DriveTask(1, **task)
        # One frame per env step: a video (RecordVideo) plays at the simulation's rate.
        fps = 1.0 / float(task.get("frame_time", 1.0 / 60.0))
        self.metadata = {**DriveEnv.metadata, "render_fps": round(fps) if abs(fps - round(fps)) < 1e-9 else fps}
        self.action_space = spaces.Box(
            low=np.array([0.0, 0.0, -1.0], dtype=np.float32),
            high=np.array([1.0, 1.0, 1.0], dtype=np.float32),
            dtype=np.float32,
        )
        low, high = observation_bounds(self.task.frame_time, self.task.rangefinder_count)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self._render_size = int(render_size)
        self._background: np.ndarray | None = None
        self._action = np.zeros((1, 3))
        # The path drawn by render(): the last 600 positions, kept only when rendering.
        self._trail: deque[np.ndarray] = deque(maxlen=600)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.task.reset_rows(np.array([0]), [self.np_random])
        self._trail.clear()
        if self.render_mode is not None:
            self._trail.append(self.task.pos[0, :2].copy())
        return self.task.obs[0].copy(), self.task.info_row(0)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        # (np.shape itself costs 0.5-1 us a call here, the attribute about 0.2 us)
        shape = action.shape if isinstance(action, np.ndarray) else np.shape(action)
        if shape != (3,):  # numpy would broadcast a scalar to all three
            raise ValueError(f"action must have shape (3,) [throttle, brake, steer], got {shape}")
        self._action[0] = action
        reward, terminated, truncated = self.task.step(self._action)
        if self.render_mode is not None:
            self._trail.append(self.task.pos[0, :2].copy())
        return (
            self.task.obs[0].copy(),
            float(reward[0]),
            bool(terminated[0]),
            bool(truncated[0]),
            self.task.info_row(0),
        )

    def render(self) -> np.ndarray | None:
        """Top-down image (render_size, render_size, 3) uint8: hills shaded, past and
        future waypoints (grey / yellow, current one red), the path, and the car (blue
        body, white nose)."""
        if self.render_mode != "rgb_array":
            return None
        size = self._render_size
        if self._background is None:
            self._background = _background(size, self.task.terrain)
        img = self._background.copy()
        s = size / MAP_SIZE
        for k, wp in enumerate(self.task.waypoints[0]):
            t = self.task.target[0]
            colour = (150, 150, 150) if k < t else (230, 40, 40) if k == t else (240, 220, 60)
            _disc(img, _to_px(wp, size), max(self.task.reach_radius * s, 2.0), colour)
        if len(self._trail) > 1:
            for p in _to_px(np.array(self._trail), size)[::3]:
                _disc(img, p, 0.8, (30, 30, 30))
        x, y = self.task.pos[0, :2]
        axes = self.task.axes[0]
        fwd, left = axes[0, :2], axes[1, :2]
        half_l, half_w = max(2.4, 3.0 / s), max(0.9, 1.5 / s)
        corners = np.array([
            (x, y) + half_l * fwd + half_w * left,
            (x, y) - half_l * fwd + half_w * left,
            (x, y) - half_l * fwd - half_w * left,
            (x, y) + half_l * fwd - half_w * left,
        ])
        _polygon(img, _to_px(corners, size), (40, 70, 200))
        _disc(img, _to_px(np.array([x, y]) + 0.8 * half_l * fwd, size), 1.2, (255, 255, 255))
        return img


class DriveVectorEnv(VectorEnv):
    """``num_envs`` copies of ``rollcage/Drive-v0`` in one :class:`Batch`, stepped in one
    native call per ``step`` (``threads`` native threads; 0 = one per core).

    gymnasium ``VectorEnv`` with the three autoreset modes of gymnasium 1.x, as
    ``SyncVectorEnv`` steps them (``autoreset_mode``, default ``AutoresetMode.NEXT_STEP``,
    also in ``metadata["autoreset_mode"]``):

    - ``NEXT_STEP``: a copy that terminated or truncated is reset by the following
      ``step`` (its action ignored, a NaN too, reward 0, not done);
    - ``SAME_STEP``: it is reset within the step that ended it, which returns the new
      episode's first observation and info, the ending step's reward and flags, and
      ``infos["final_obs"]`` ((N,) object array: the last observation of each copy that
      ended, None for the others) and ``infos["final_info"]`` (the ending step's infos),
      each with its ``_`` mask;
    - ``DISABLED``: nothing is reset by ``step``; reset ended copies with
      ``reset(options={"reset_mask": mask})`` before the next step (a step with an ended
      copy not reset raises ``RuntimeError``).

    Sub-env i uses its own random generator, seeded ``seed + i`` by
    ``reset(seed=seed)``, so the copies match ``SyncVectorEnv`` of ``DriveEnv`` exactly;
    ``np_random`` is copy 0's generator and ``np_random_seed`` its seed.
    ``reset(options={"reset_mask": mask})`` resets only the masked copies (``mask`` a
    bool array of shape (N,) with at least one True, else ``ValueError``). Infos hold
    ``waypoints_reached`` and ``distance`` (N,) with their ``_`` masks.

    ``max_episode_steps`` (what ``gymnasium.make_vec(..., max_episode_steps=k)`` passes;
    ``SyncVectorEnv`` then wraps each ``DriveEnv`` in ``TimeLimit(k)``) truncates episodes
    after ``min(max_steps, k)`` steps. (``TimeLimit`` also marks truncated a step that
    terminates at the limit; the task marks it terminated only.)

    ``copy`` (default True, as in ``SyncVectorEnv``): ``reset`` and ``step`` return new
    arrays. With ``copy=False`` they return the env's own buffers (observations,
    rewards, flags and infos), which the next ``step`` or ``reset`` overwrites: no
    allocation per step, for a trainer that copies what it keeps.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        *,
        threads: int = 0,
        copy: bool = True,
        render_mode: str | None = None,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        max_episode_steps: int | None = None,
        **task: Any,
    ) -> None:
        if render_mode is not None:
            raise ValueError("DriveVectorEnv does not render; use DriveEnv")
        try:
            self.autoreset_mode = AutoresetMode(autoreset_mode)
        except ValueError:
            modes = ", ".join(repr(m.value) for m in AutoresetMode)
            raise ValueError(f"autoreset_mode must be an AutoresetMode or one of {modes}, got {autoreset_mode!r}") from None
        self.metadata = {**DriveVectorEnv.metadata, "autoreset_mode": self.autoreset_mode}
        if max_episode_steps is not None:
            # gymnasium's make_vec hands a vector entry point the time limit it would give
            # a single env as a TimeLimit wrapper: here the task's own, the lower of the two.
            if int(max_episode_steps) < 1:
                raise ValueError(f"max_episode_steps must be >= 1, got {max_episode_steps}")
            task["max_steps"] = min(int(task.get("max_steps", _DEFAULT_MAX_STEPS)), int(max_episode_steps))
        self.num_envs = int(num_envs)
        self.render_mode = None
        self.copy = bool(copy)
        self.task = DriveTask(self.num_envs, threads=threads, **task)
        self.single_action_space = spaces.Box(
            low=np.array([0.0, 0.0, -1.0], dtype=np.float32),
            high=np.array([1.0, 1.0, 1.0], dtype=np.float32),
            dtype=np.float32,
        )
        low, high = observation_bounds(self.task.frame_time, self.task.rangefinder_count)
        self.single_observation_space = spaces.Box(low, high, dtype=np.float32)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs: list[np.random.Generator] | None = None
        self._rng_seeds: list[int] = []  # the seed of each generator (as Env.np_random_seed)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._info_mask = np.zeros(self.num_envs, dtype=bool)
        self._info_reached = np.zeros(self.num_envs, dtype=np.int64)
        self._info_dist = np.zeros(self.num_envs)

    def _seeds(self, seed: int | list[int | None] | None) -> list[int | None]:
        """Per-copy seeds as SyncVectorEnv assigns them: ``seed + i``, or a list."""
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)):
            return [int(seed) + i for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"seed list must have num_envs={self.num_envs} entries, got {len(seeds)}")
        return seeds

    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        mask = None if options is None else options.get("reset_mask")
        if mask is not None:
            mask = np.asarray(mask)
            if mask.shape != (self.num_envs,) or mask.dtype != np.bool_:
                raise ValueError(f"options['reset_mask'] must be a bool array of shape ({self.num_envs},)")
            if not mask.any():  # as SyncVectorEnv: a reset that resets nothing is a slip
                raise ValueError("options['reset_mask'] must have at least one True value")
            rows = np.flatnonzero(mask)
        else:
            rows = np.arange(self.num_envs)
        seeds = self._seeds(seed)
        if self._rngs is None:  # first reset: a generator per copy, as Env.reset makes it
            made = [gym.utils.seeding.np_random(s) for s in seeds]
            self._rngs = [g for g, _ in made]
            self._rng_seeds = [s for _, s in made]
        else:
            for r in rows:
                if seeds[r] is not None:
                    self._rngs[r], self._rng_seeds[r] = gym.utils.seeding.np_random(seeds[r])
        # `np_random` is copy 0's generator and `np_random_seed` its seed (VectorEnv's
        # property would otherwise make a generator of its own on first read).
        self._np_random = self._rngs[0]
        self._np_random_seed = self._rng_seeds[0]
        self.task.reset_rows(rows, [self._rngs[r] for r in rows])
        self._autoreset[rows] = False
        obs = self.task.obs
        return (obs.copy() if self.copy else obs), self._infos(rows)

    def _final_infos(self, rows: np.ndarray) -> dict[str, Any]:
        """SAME_STEP's ``final_obs`` and ``final_info`` (new arrays) of the copies ``rows``
        that the step ended, taken before they are reset."""
        mask = np.zeros(self.num_envs, dtype=bool)
        mask[rows] = True
        final_obs = np.full(self.num_envs, None, dtype=object)
        for r in rows:
            final_obs[r] = self.task.obs[r].copy()
        reached = np.zeros(self.num_envs, dtype=np.int64)
        dist = np.zeros(self.num_envs)
        reached[rows] = self.task.target[rows]
        dist[rows] = self.task.prev_dist[rows]
        final_info = {"waypoints_reached": reached, "_waypoints_reached": mask.copy(),
                      "distance": dist, "_distance": mask.copy()}
        return {"final_obs": final_obs, "_final_obs": mask.copy(), "final_info": final_info, "_final_info": mask}

    def _infos(self, rows: np.ndarray | None) -> dict[str, Any]:
        """Infos of ``rows`` (None: every copy); the other entries are 0 and unmasked."""
        mask, reached, dist = self._info_mask, self._info_reached, self._info_dist
        if rows is None:
            mask[:] = True
            reached[:] = self.task.target
            dist[:] = self.task.prev_dist
        else:
            mask[:] = False
            mask[rows] = True
            reached[:] = 0
            dist[:] = 0.0
            reached[rows] = self.task.target[rows]
            dist[rows] = self.task.prev_dist[rows]
        if self.copy:
            return {"waypoints_reached": reached.copy(), "_waypoints_reached": mask.copy(),
                    "distance": dist.copy(), "_distance": mask.copy()}
        return {"waypoints_reached": reached, "_waypoints_reached": mask, "distance": dist, "_distance": mask}

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self._rngs is None:
            raise RuntimeError("call reset() before step()")
        shape = actions.shape if isinstance(actions, np.ndarray) else np.shape(actions)
        if shape != (self.num_envs, 3):  # the batch would give a (3,) to every copy
            raise ValueError(f"actions must have shape ({self.num_envs}, 3) [throttle, brake, steer], got {shape}")
        pending = self._autoreset.any()
        if pending:
            rows = np.flatnonzero(self._autoreset)
            if self.autoreset_mode == AutoresetMode.DISABLED:
                raise RuntimeError(
                    f"copies {rows.tolist()} ended and were not reset (autoreset_mode DISABLED): "
                    "reset them with reset(options={'reset_mask': mask}) before the next step"
                )
            # Their actions are ignored (SyncVectorEnv never reads them): zeros, so that
            # a NaN there is no error. The reset below overwrites what the step did to them.
            actions = np.array(actions, dtype=np.float64)
            actions[rows] = 0.0
        reward, terminated, truncated = self.task.step(actions)
        if pending:  # NEXT_STEP: copies done last step start over now
            self.task.reset_rows(rows, [self._rngs[r] for r in rows])
            reward[rows] = 0.0
            terminated[rows] = False
            truncated[rows] = False
        np.logical_or(terminated, truncated, out=self._autoreset)
        final: dict[str, Any] = {}
        if self.autoreset_mode == AutoresetMode.SAME_STEP and self._autoreset.any():
            # The copies that ended start over now; their last observation and info go
            # into final_obs / final_info, the reward and flags stay the ending step's.
            ended = np.flatnonzero(self._autoreset)
            final = self._final_infos(ended)
            self.task.reset_rows(ended, [self._rngs[r] for r in ended])
            self._autoreset[:] = False
        obs = self.task.obs
        if self.copy:
            out = obs.copy(), reward.copy(), terminated.copy(), truncated.copy(), self._infos(None)
        else:
            out = obs, reward, terminated, truncated, self._infos(None)
        if final:
            out[4].update(final)
        return out

    def close_extras(self, **kwargs: Any) -> None:
        pass


gym.register(
    id="rollcage/Drive-v0",
    entry_point="rollcage.envs:DriveEnv",
    vector_entry_point="rollcage.envs:DriveVectorEnv",
)
