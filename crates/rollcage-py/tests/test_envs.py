"""gymnasium: Drive-v0 passes check_env; the native vector env follows the VectorEnv
API (NEXT_STEP autoreset) and matches SyncVectorEnv over single envs step for step."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from gymnasium.vector.utils import batch_space

import rollcage  # (registers rollcage/Drive-v0)
from rollcage.envs import (  # _R: first rotation column of DriveTask.state
    _HALF_MAP,
    _R,
    OBS_SIZE,
    DriveEnv,
    DriveVectorEnv,
    observation_bounds,
)


def test_drive_v0_passes_gymnasiums_env_checker():
    env = gym.make("rollcage/Drive-v0", render_mode="rgb_array")
    check_env(env.unwrapped)
    env.close()


def test_check_env_finds_the_observation_space_bounded():
    # The observation space was Box(-inf, inf), which check_env warns about.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(gym.make("rollcage/Drive-v0").unwrapped)
    unbounded = [str(w.message) for w in caught if "infinity" in str(w.message)]
    assert not unbounded, unbounded
    for space in (DriveEnv().observation_space, DriveVectorEnv(2).single_observation_space):
        assert space.dtype == np.float32 and space.is_bounded("both")


def test_observation_bounds_are_the_speed_clamps_unit_vectors_and_the_reach_of_one_step():
    low, high = observation_bounds(1 / 60)
    assert np.array_equal(high[:6], [rollcage.MAX_LINEAR_SPEED] * 3 + [rollcage.MAX_ANGULAR_SPEED] * 3)
    assert np.array_equal(low[:6], -high[:6])
    assert np.array_equal(low[6:9], [-1] * 3) and np.array_equal(high[6:9], [1] * 3)  # unit vector
    assert np.array_equal(low[9:13], [0] * 4) and np.array_equal(high[9:13], [1] * 4)  # 0/1 flags
    assert np.array_equal(low[13:15], [-1] * 2) and np.array_equal(high[13:15], [1] * 2)  # unit vector
    # Distance: waypoint within 100 m per axis, car within 126 m per axis before the
    # step, plus 1000 m/s for 1/60 s: sqrt(2) * 242.67 m = 343.2 m, rounded up.
    assert low[15] == 0 and high[15] == 344
    assert observation_bounds(1 / 30)[1][15] == np.ceil(np.sqrt(2) * (226 + 1000 / 30))
    assert DriveEnv(frame_time=1 / 30, substeps=2).observation_space.high[15] == 367  # sqrt(2) * 259.3 m


def test_observations_stay_in_the_space_through_long_random_episodes_rollovers_and_edges():
    # Random actions for 1500 steps of 24 copies, episodes ended by the time limit, by
    # rollovers and by leaving the map, with copies flung from the map's edge at the
    # speed bound and spinning at the angular bound (the corners of the box).
    n = 24
    env = DriveVectorEnv(n, threads=2, max_steps=150)
    space = env.observation_space
    obs, _ = env.reset(seed=7)
    env.action_space.seed(7)
    assert obs in space
    rng = np.random.default_rng(1)
    rolled = [np.sin(0.8), 0.0, 0.0, np.cos(0.8)]  # 92 degrees of roll
    batch = env.unwrapped.task.batch
    truncated = rolled_over = left = 0
    peak = np.zeros(OBS_SIZE, dtype=np.float32)
    fastest = np.zeros(2)  # the largest speed (m/s) and angular speed (rad/s) observed
    for t in range(1500):
        j = int(rng.integers(n))
        if t % 9 == 4:  # roll a copy over where it is
            batch.set_poses([env.task.pos[j]], [rolled], rows=[j])
        elif t % 9 == 8:  # at the map's edge, heading out at the speed bound, spinning
            batch.reset([j], [[_HALF_MAP - 0.5, 0.0, 0.0, 0.0]])  # at rest on the ground, facing +x
            batch.set_velocities([[rollcage.MAX_LINEAR_SPEED, 0.0, 0.0]],
                                 [[0.0, 0.0, rollcage.MAX_ANGULAR_SPEED]], rows=[j])
        obs, reward, term, trunc, _ = env.step(env.action_space.sample() if t % 2 else
                                              rng.uniform([0, 0, -1], [1, 1, 1], (n, 3)).astype(np.float32))
        assert obs in space, (t, obs[~np.array([o in env.single_observation_space for o in obs])])
        np.maximum(peak, np.abs(obs).max(axis=0), out=peak)
        speeds = np.linalg.norm(obs[:, 0:3], axis=1).max(), np.linalg.norm(obs[:, 3:6], axis=1).max()
        np.maximum(fastest, speeds, out=fastest)
        truncated += int(trunc.sum())
        rolled_over += int((term & (np.abs(env.task.pos[:, 0]) <= _HALF_MAP)).sum())
        left += int((term & (np.abs(env.task.pos[:, 0]) > _HALF_MAP)).sum())
    assert truncated >= n and rolled_over >= 50 and left >= 50, (truncated, rolled_over, left)
    # The flung copies came near the bounds: drag (about 260 m/s^2 at 1000 m/s) and the
    # ground slow them by well under 5 % within the one step. (Spinning, each turns by
    # 3.3 rad in that step, so its speed lies across the body axes.)
    assert fastest[0] > 0.95 * rollcage.MAX_LINEAR_SPEED and fastest[1] > 0.95 * rollcage.MAX_ANGULAR_SPEED
    assert peak[0:2].max() > 0.7 * rollcage.MAX_LINEAR_SPEED and peak[15] > 200.0
    # The single env too, with its own resets after each end.
    single = DriveEnv(max_steps=200)
    o, _ = single.reset(seed=3)
    single.action_space.seed(3)
    for t in range(1500):
        if t % 97 == 50:
            single.task.batch.set_poses([single.task.pos[0]], [rolled])
        o, _, term, trunc, _ = single.step(single.action_space.sample())
        assert o in single.observation_space, (t, o)
        if term or trunc:
            o, _ = single.reset()
            assert o in single.observation_space


def _steer_at_waypoints(env, obs, steps):
    """Up to `steps` env steps at 0.7 throttle, steering at the target in proportion to
    its bearing (obs 13:15); returns the last observation, the summed reward and info."""
    total, info = 0.0, {}
    for _ in range(steps):
        steer = float(np.clip(2.0 * np.arctan2(obs[14], obs[13]), -1, 1))
        obs, r, term, trunc, info = env.step(np.array([0.7, 0.0, steer], dtype=np.float32))
        total += r
        if term or trunc:
            break
    return obs, total, info


def test_drive_v0_observation_is_body_frame_and_rewards_progress():
    env = gym.make("rollcage/Drive-v0")
    obs, info = env.reset(seed=4)
    assert obs.shape == (OBS_SIZE,) and obs.dtype == np.float32
    assert np.linalg.norm(obs[6:9]) == pytest.approx(1.0, abs=1e-5) and obs[8] < -0.9  # gravity down
    assert obs[15] == pytest.approx(info["distance"])
    # Drive straight at the target with a proportional steer: progress is rewarded.
    obs, total, info = _steer_at_waypoints(env, obs, 240)
    assert total > 10.0 and obs[0] > 3.0  # metres of progress, moving forward in body x
    assert info["waypoints_reached"] >= 1


def test_a_rollover_terminates_with_the_penalty():
    env = DriveEnv(params=rollcage.VehicleParams.suv())
    env.reset(seed=0)
    env.task.batch.set_poses([env.task.pos[0]], [[np.sin(0.7), 0.0, 0.0, np.cos(0.7)]])  # 80 deg roll
    _, r, term, trunc, _ = env.step(np.zeros(3, dtype=np.float32))
    assert term and not trunc and r < -10.0


def test_time_out_truncates():
    env = DriveEnv(max_steps=5)
    env.reset(seed=1)
    flags = [env.step(np.zeros(3, dtype=np.float32))[3] for _ in range(5)]
    assert flags == [False] * 4 + [True]


def test_render_draws_a_top_down_rgb_image_with_the_car():
    env = gym.make("rollcage/Drive-v0", render_mode="rgb_array")
    env.reset(seed=2)
    img = env.render()
    assert img.shape == (256, 256, 3) and img.dtype == np.uint8
    assert ((img[..., 2] == 200) & (img[..., 0] == 40)).any()  # the blue car body
    assert ((img[..., 0] == 230) & (img[..., 1] == 40)).any()  # the current waypoint


def test_nan_actions_raise_value_error():
    env = DriveEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0, 0], dtype=np.float32))


def test_task_constants_that_are_not_finite_are_refused():
    # A NaN reach radius ran on, every waypoint out of reach; a NaN bonus or penalty gave
    # a NaN reward on the step that reached a waypoint or lost the car.
    for kw in (dict(reach_radius=np.nan), dict(reach_radius=-1.0), dict(waypoint_bonus=np.inf),
               dict(rollover_penalty=np.nan)):
        with pytest.raises(ValueError, match=next(iter(kw))):
            DriveEnv(**kw)


def test_vector_env_declares_the_vectorenv_api():
    env = gym.make_vec("rollcage/Drive-v0", num_envs=4, vectorization_mode="vector_entry_point")
    assert isinstance(env.unwrapped, DriveVectorEnv) and env.num_envs == 4
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert env.observation_space == batch_space(env.single_observation_space, 4)
    assert env.action_space == batch_space(env.single_action_space, 4)
    obs, info = env.reset(seed=0)
    assert obs in env.observation_space and set(info) >= {"distance", "_distance"}
    out = env.step(env.action_space.sample())
    assert out[0] in env.observation_space
    assert out[1].dtype == np.float64 and out[2].dtype == np.bool_ and out[3].dtype == np.bool_
    env.close()


def test_vector_env_matches_sync_vector_env_of_single_envs_through_autoresets():
    n, steps = 6, 160
    kwargs = dict(max_steps=37)  # forces truncations and NEXT_STEP autoresets
    native = DriveVectorEnv(n, threads=2, **kwargs)
    sync = SyncVectorEnv([lambda: DriveEnv(**kwargs) for _ in range(n)], autoreset_mode=AutoresetMode.NEXT_STEP)
    o1, i1 = native.reset(seed=11)
    o2, i2 = sync.reset(seed=11)
    assert data_equivalence(o1, o2) and data_equivalence(i1, i2)
    rng = np.random.default_rng(0)
    resets = 0
    for _ in range(steps):
        a = rng.uniform([0, 0, -1], [1, 0.3, 1], size=(n, 3)).astype(np.float32)
        a[:, 0] = 1.0
        r1 = native.step(a)
        r2 = sync.step(a)
        assert np.allclose(r1[0], r2[0], rtol=1e-6, atol=1e-6)
        assert np.allclose(r1[1], r2[1], rtol=1e-9, atol=1e-9)
        assert np.array_equal(r1[2], r2[2]) and np.array_equal(r1[3], r2[3])
        assert set(r1[4]) == set(r2[4])
        resets += int(r1[3].sum())
    assert resets >= n * 3  # every copy truncated and was reset several times


def test_vector_env_reset_mask_resets_only_those_copies():
    env = DriveVectorEnv(4, threads=1)
    obs0, _ = env.reset(seed=3)
    for _ in range(30):
        obs, *_ = env.step(np.tile([1.0, 0.0, 0.0], (4, 1)).astype(np.float32))
    mask = np.array([True, False, False, True])
    obs2, info = env.reset(options={"reset_mask": mask})
    assert np.array_equal(info["_distance"], mask)
    assert np.abs(obs2[1:3, 0]).min() > 1.0  # still driving
    assert np.allclose(obs2[mask, 0:3], 0.0)  # reset copies at rest
    # A mask with no True value resets nothing: refused, as SyncVectorEnv refuses it.
    before = env.unwrapped.task.obs.copy()
    with pytest.raises(ValueError, match="at least one True"):
        env.reset(options={"reset_mask": np.zeros(4, dtype=bool)})
    assert np.array_equal(env.unwrapped.task.obs, before)


def test_gymnasium_vector_wrappers_run_on_the_native_vector_env():
    env = DriveVectorEnv(8, threads=1, max_steps=20)
    env = gym.wrappers.vector.RecordEpisodeStatistics(env)
    env = gym.wrappers.vector.ClipAction(env)
    env = gym.wrappers.vector.NormalizeObservation(env)
    env.reset(seed=0)
    episodes = 0
    for _ in range(45):
        _, _, term, trunc, info = env.step(env.action_space.sample())
        if "episode" in info:
            episodes += int(info["_episode"].sum())
    assert episodes >= 8


def _reference_observation(task, row):
    """The observation of one row computed the slow, obvious way from the batch state."""
    b = task.batch
    x, y, z, w = b.quaternions()[row]
    r = np.array([  # body to world; column i is body axis i
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    d = np.append(task.target_xy[row] - b.positions()[row, :2], 0.0)
    db = r.T @ d
    return np.concatenate([
        r.T @ b.velocities()[row],
        r.T @ b.angular_velocities()[row],
        r.T @ np.array([0.0, 0.0, -1.0]),
        b.wheel_contacts()[row],
        db[:2] / np.linalg.norm(db[:2]),
        [np.linalg.norm(d)],
    ])


def test_vector_env_observation_matches_a_per_row_reference_while_tilted_and_moving():
    env = DriveVectorEnv(5, threads=1)
    env.reset(seed=7)
    rng = np.random.default_rng(1)
    for _ in range(90):
        obs, *_ = env.step(rng.uniform([0.5, 0, -1], [1, 0.1, 1], size=(5, 3)).astype(np.float32))
    # Tilt and spin two cars so that every body axis has world components in all of x, y, z.
    q = np.array([[0.2, -0.3, 0.4, 0.0], [-0.1, 0.25, -0.6, 0.0]])
    q[:, 3] = np.sqrt(1 - (q[:, :3] ** 2).sum(axis=1))
    env.task.batch.set_poses(env.task.pos[:2] + [0, 0, 1.0], q, rows=[0, 1])
    env.task.batch.set_velocities([[3.0, -2.0, 1.0], [-1.0, 4.0, 0.5]], [[0.3, -0.2, 1.1], [0.0, 0.5, -0.7]], rows=[0, 1])
    env.task.read()
    obs = env.task.observe()
    assert abs(obs[0, 0]) > 0.5 and abs(obs[0, 1]) > 0.5 and abs(obs[0, 2]) > 0.5
    for row in range(5):
        np.testing.assert_allclose(obs[row], _reference_observation(env.task, row), rtol=1e-5, atol=1e-5)


def test_vector_env_copy_false_returns_its_buffers_and_copy_true_new_arrays():
    a = np.tile([1.0, 0.0, 0.0], (3, 1)).astype(np.float32)
    shared = DriveVectorEnv(3, threads=1, copy=False)
    o0, _ = shared.reset(seed=0)
    o1, r1, t1, u1, i1 = shared.step(a)
    o2, r2, t2, u2, i2 = shared.step(a)
    assert o0 is o1 is o2 and r1 is r2 and t1 is t2 and u1 is u2
    assert i1["distance"] is i2["distance"]
    own = DriveVectorEnv(3, threads=1)
    p0, _ = own.reset(seed=0)
    p1, q1, *_ = own.step(a)
    p2, q2, *_ = own.step(a)
    assert p1 is not p2 and q1 is not q2 and not np.array_equal(p1, p2)  # the cars moved
    np.testing.assert_array_equal(p2, o2)  # same seeds and actions, same values
    np.testing.assert_array_equal(q2, r2)


def test_randomized_parameters_are_drawn_per_copy_and_reset_and_leave_the_episodes_alone():
    ranges = {"mass": (1000.0, 2000.0), "tyre_grip": (0.8, 1.1)}
    env = DriveVectorEnv(6, threads=1, randomize=ranges)
    plain = DriveVectorEnv(6, threads=1)
    env.reset(seed=5)
    plain.reset(seed=5)
    task, base = env.task, plain.task
    drawn = task.randomized.copy()
    assert drawn.shape == (6, 2)
    assert (drawn[:, 0] >= 1000).all() and (drawn[:, 0] <= 2000).all()
    assert (drawn[:, 1] >= 0.8).all() and (drawn[:, 1] <= 1.1).all()
    assert len(set(drawn[:, 0])) == 6, "each copy draws its own"
    # Each copy steps under its draw: its row is on a model of those parameters, the
    # inertia scaled with the mass (the same body, denser or lighter).
    assert task.batch.models_of().tolist() == list(range(6))
    for r in range(6):
        p = task.batch.model_params(r)
        assert (p.mass, p.tyre_grip) == tuple(drawn[r])
        k = drawn[r, 0] / task.params.mass
        np.testing.assert_allclose(p.inertia_b, np.array(task.params.inertia_b) * k, rtol=1e-12)
    # The draws come after the episode's: the same seed gives the same waypoints.
    np.testing.assert_array_equal(task.waypoints, base.waypoints)
    # Deterministic per seed, and new draws on the next reset.
    again = DriveVectorEnv(6, threads=1, randomize=ranges)
    again.reset(seed=5)
    np.testing.assert_array_equal(again.task.randomized, drawn)
    env.reset()
    assert not np.array_equal(task.randomized, drawn)
    # Each copy carries its own drawn weight: braked for 2 s on the gentle hills (slopes
    # of a few degrees, cos > 0.99), its four normal loads add up to m g within 2 %.
    env.reset(seed=5)
    for _ in range(120):
        env.step(np.tile([0.0, 1.0, 0.0], (6, 1)).astype(np.float32))
    loads = env.task.batch.wheel_loads().sum(axis=1)
    np.testing.assert_allclose(loads, env.task.randomized[:, 0] * 9.80665, rtol=0.02)


def test_bad_randomization_ranges_are_refused_naming_the_field():
    with pytest.raises(ValueError, match="'colour' is not a number field"):
        DriveVectorEnv(2, randomize={"colour": (0.0, 1.0)})
    with pytest.raises(ValueError, match="'mass' range"):
        DriveVectorEnv(2, randomize={"mass": (2000.0, 1000.0)})
    with pytest.raises(ValueError, match=r"corner \(mass=-5\) of the ranges gives invalid"):
        DriveVectorEnv(2, randomize={"mass": (-5.0, 1000.0)})
    # Each end valid on its own (travel <= rest length at both), but the long travel on
    # the short rest length is not: a corner that only a check of mixed ends finds.
    with pytest.raises(ValueError, match="suspension_travel=0.34, suspension_rest_length=0.3"):
        DriveVectorEnv(2, randomize={"suspension_travel": (0.05, 0.34),
                                     "suspension_rest_length": (0.3, 0.35)})


def test_a_reset_checks_its_randomized_draws_before_it_changes_a_row():
    # Past 12 fields only the all-low and all-high corners are checked at construction;
    # eleven fixed ranges and the travel and rest length as above.
    fixed = {f: (v, v) for f, v in [
        ("tyre_grip", 1.0), ("ackermann", 0.5), ("drag_constant", 0.4),
        ("rolling_resistance", 0.01), ("brake_front_share", 0.6), ("chassis_friction", 0.5),
        ("max_steer_angle", 0.5), ("cornering_constant", 1.0), ("handbrake_force", 1000.0),
        ("drive_force", 4000.0), ("brake_force", 9000.0)]}
    ranges = {**fixed, "suspension_travel": (0.05, 0.34), "suspension_rest_length": (0.3, 0.35)}
    env = DriveVectorEnv(8, threads=1, randomize=ranges)
    with pytest.raises(ValueError, match="values drawn for row"):
        for seed in range(20):  # some draw is a long travel on a short rest length
            env.reset(seed=seed)
    task = env.task
    randomized, models = task.randomized.copy(), [task.batch.model_params(r) for r in range(8)]
    state = task.state.copy()
    with pytest.raises(ValueError, match="values drawn for row"):
        env.reset(seed=seed)
    assert np.array_equal(task.randomized, randomized) and np.array_equal(task.state, state)
    assert all(task.batch.model_params(r) == models[r] for r in range(8))


def test_drive_v0_drives_on_a_terrain_given_to_it_a_mesh_included():
    # The overpass scene is a triangle mesh 260 m square, over the task's 256 m.
    overpass = rollcage.Terrain.scene("overpass")
    env = gym.make("rollcage/Drive-v0", terrain=overpass, render_mode="rgb_array")
    assert env.unwrapped.task.terrain.kind == "mesh"
    obs, info = env.reset(seed=3)
    # On its wheels on the ground: gravity straight down in the body frame (flat road).
    assert obs[8] == pytest.approx(-1.0, abs=1e-3)
    obs, total, info = _steer_at_waypoints(env, obs, 240)
    # The same proportional steer makes progress on the mesh as on the hills.
    assert total > 10.0 and np.isfinite(obs).all()
    assert env.render().shape == (256, 256, 3)
    env.close()


# -- the native step arithmetic against the numpy code it replaced ---------------------


def _update_targets(task):
    """Every row's current waypoint into ``target_xy`` (numpy reference)."""
    idx = np.minimum(task.target, task.n_waypoints - 1)
    task.target_xy[:] = task.waypoints[np.arange(task.n), idx]


def _distance(task):
    """Horizontal distance (m) to the current waypoint, (N,), and the world offset
    (N, 2) (numpy reference)."""
    d = np.subtract(task.target_xy, task.state[:, 0:2])
    return np.hypot(d[:, 0], d[:, 1]), d


def _numpy_step(task, actions):
    """DriveTask.step as it was written in numpy (before it was native), kept as the
    reference the native arithmetic must reproduce bit for bit."""
    n = task.n
    task.batch.set_controls(actions)
    task.batch.step(task.substeps)
    task.read()
    task.steps += 1
    reward = np.zeros(n)
    dist = _distance(task)[0]
    np.subtract(task.prev_dist, dist, out=reward)
    reached = np.less(dist, task.reach_radius)
    if reached.any():
        np.add(reward, task.waypoint_bonus, out=reward, where=reached)
        task.target += reached
        _update_targets(task)
        dist = _distance(task)[0]
    np.copyto(task.prev_dist, dist)
    st = task.state
    lost = np.less(st[:, _R + 8], np.cos(np.radians(70.0)))
    half = 0.5 * 256.0 - 2.0
    lost |= np.greater(np.abs(st[:, 0]), half)
    lost |= np.greater(np.abs(st[:, 1]), half)
    lost |= np.logical_not(np.isfinite(np.sum(st[:, 0:3], axis=1)))
    np.subtract(reward, task.rollover_penalty, out=reward, where=lost)
    terminated = np.greater_equal(task.target, task.n_waypoints) | lost
    truncated = np.greater_equal(task.steps, task.max_steps) & ~terminated
    task.reward[:], task.terminated[:], task.truncated[:] = reward, terminated, truncated
    return task.reward, task.terminated, task.truncated, reached, lost


def _numpy_observe(task):
    """DriveTask.observe as it was written in numpy (the reference)."""
    o, s = np.zeros((task.n, OBS_SIZE), dtype=np.float32), task.state
    np.copyto(o[:, 0:13], s[:, 3:16], casting="same_kind")
    dist, offset = _distance(task)
    dx, dy = offset[:, 0], offset[:, 1]
    bx = np.multiply(dx, s[:, _R + 0])
    bx += np.multiply(dy, s[:, _R + 3])
    by = np.multiply(dx, s[:, _R + 1])
    by += np.multiply(dy, s[:, _R + 4])
    norm = np.maximum(np.hypot(bx, by), 1e-9)
    np.divide(bx, norm, out=o[:, 13], casting="same_kind")
    np.divide(by, norm, out=o[:, 14], casting="same_kind")
    np.copyto(o[:, 15], dist, casting="same_kind")
    return o


def test_native_step_and_observation_are_the_numpy_codes_bits_through_waypoints_rollovers_and_timeouts():
    # Two identical tasks, one stepped by the env's native arithmetic, one by the numpy
    # code it replaced, given the same actions and the same edits: every few steps some
    # cars are put on their waypoint (reached; the last one terminates), turned upside
    # down or put off the map (lost), and short episodes time out the rest. After each
    # step both must hold the same bits.
    # The native side runs on two threads (its read, bookkeeping and observation are
    # one pass over the batch's threads), the reference on one.
    kw = dict(max_steps=60, n_waypoints=2)
    native, numpy_ = DriveVectorEnv(32, threads=2, **kw), DriveVectorEnv(32, threads=1, **kw)
    native.reset(seed=5)
    numpy_.reset(seed=5)
    t1, t2 = native.task, numpy_.task
    rng = np.random.default_rng(2)
    seen = {"reached": 0, "lost": 0, "terminated": 0, "truncated": 0}
    upside_down = [1.0, 0.0, 0.0, 0.0]  # half a turn about x
    for k in range(300):
        a = rng.uniform([0, 0, -1], [1, 0.2, 1], size=(32, 3))
        if k % 7 == 3:
            rows = rng.choice(32, size=6, replace=False)
            pos = t1.pos[rows].copy()
            quat = t1.batch.quaternions()[rows]
            pos[0:2, 0:2] = t1.target_xy[rows[0:2]] + 0.5  # on the waypoint
            quat[2:4] = upside_down
            pos[4:6, 0] = 150.0  # off the 256 m map
            for t in (t1, t2):
                t.batch.set_poses(pos, quat, rows=rows)
        r1, term1, trunc1 = t1.step(a)
        r2, term2, trunc2, reached, lost = _numpy_step(t2, a)
        for name, x, y in [("reward", r1, r2), ("terminated", term1, term2), ("truncated", trunc1, trunc2),
                           ("target", t1.target, t2.target), ("prev_dist", t1.prev_dist, t2.prev_dist),
                           ("target_xy", t1.target_xy, t2.target_xy), ("steps", t1.steps, t2.steps)]:
            assert np.array_equal(x.view(np.uint8), y.view(np.uint8)), name
        # The observations the native step wrote, not recomputed.
        assert np.array_equal(t1.obs.view(np.uint32), _numpy_observe(t2).view(np.uint32))
        seen["reached"] += int(reached.sum())
        seen["lost"] += int(lost.sum())
        seen["terminated"] += int(term1.sum())
        seen["truncated"] += int(trunc1.sum())
        done = np.flatnonzero(term1 | trunc1)
        if len(done):  # new episodes for the finished rows, the same in both
            for t in (t1, t2):
                t.reset_rows(done, [np.random.default_rng(1000 * k + int(r)) for r in done])
            # The rows reset were read and observed alone; the reference reads all.
            t2.read()
            assert np.array_equal(t1.state.view(np.uint64), t2.state.view(np.uint64))
            assert np.array_equal(t1.obs.view(np.uint32), _numpy_observe(t2).view(np.uint32))
            assert np.array_equal(t1.prev_dist.view(np.uint64), _distance(t2)[0].view(np.uint64))
    assert min(seen.values()) >= 10, seen  # every branch was taken, many times


def test_the_native_core_refuses_buffers_of_the_wrong_shape_dtype_or_memory():
    from rollcage._rollcage import DriveTaskCore

    t = DriveVectorEnv(2, threads=1).task
    args = [t.state, t.waypoints, t.target, t.target_xy, t.steps, t.prev_dist, t.reward,
            t.terminated, t.truncated, t.obs, 4.0, 5.0, 20.0, 100, 126.0, 0.34]
    DriveTaskCore(*args)  # the task's own buffers are accepted
    bad = list(args)
    bad[5] = np.zeros(3)  # prev_dist of 3 rows for 2
    with pytest.raises(ValueError, match="prev_dist"):
        DriveTaskCore(*bad)
    bad = list(args)
    bad[2] = np.zeros(2)  # float target indices
    with pytest.raises(TypeError):
        DriveTaskCore(*bad)
    bad = list(args)
    bad[9] = np.zeros((2, 15), dtype=np.float32)
    with pytest.raises(ValueError, match="obs"):
        DriveTaskCore(*bad)
    bad = list(args)
    bad[3] = np.zeros((2, 4))[:, ::2]
    with pytest.raises(ValueError, match="C-contiguous"):
        DriveTaskCore(*bad)
    bad = list(args)
    bad[6] = t.prev_dist  # reward written over prev_dist
    with pytest.raises(ValueError, match="share memory"):
        DriveTaskCore(*bad)
    bad = list(args)
    bad[6] = np.zeros(4)[1:3]  # a view overlapping nothing of the task's is fine ...
    DriveTaskCore(*bad)
    bad[5] = np.zeros(4)  # ... but two views of one array that overlap are not
    bad[5], bad[6] = bad[5][0:2], bad[5][1:3]
    with pytest.raises(ValueError, match="share memory"):
        DriveTaskCore(*bad)
    frozen = np.zeros(2)
    frozen.flags.writeable = False
    bad = list(args)
    bad[6] = frozen
    with pytest.raises(ValueError, match="reward"):
        DriveTaskCore(*bad)
    # A batch of another size, and a buffer reshaped in place after the check.
    other = DriveVectorEnv(3, threads=1).task.batch
    with pytest.raises(ValueError, match="3 vehicles"):
        t._core.step(other, np.zeros((3, 3)), 1)
    t.state.shape = (25, 2)
    with pytest.raises(ValueError, match="reshaped"):
        t._core.observe()
    t.state.shape = (2, 25)
    t._core.observe()
    # A buffer made read-only after the check: refused before the batch steps.
    positions = t.batch.positions()
    t.obs.flags.writeable = False
    with pytest.raises(ValueError, match="`obs` was made read-only"):
        t._core.step(t.batch, np.ones((2, 3)), 1)
    assert np.array_equal(t.batch.positions(), positions)
    t.obs.flags.writeable = True
    # Rows out of range for the reset read: IndexError, and no row is read.
    before = t.state.copy()
    t.batch.set_poses(t.pos + 1.0, t.batch.quaternions())
    for rows in ([0, 2], [-1]):
        with pytest.raises(IndexError, match="out of range"):
            t._core.read_rows(t.batch, rows)
        assert np.array_equal(t.state, before)
    t._core.read_rows(t.batch, [1])
    assert np.array_equal(t.state[0], before[0]) and not np.array_equal(t.state[1], before[1])
    # Counters at their limits saturate, and a target index out of range reads the
    # nearest waypoint: no overflow, no panic.
    t.steps[:] = np.iinfo(np.int64).max
    t.target[:] = [-5, 10**6]
    t.prev_dist[:] = 1e9  # so the car is not "within reach" by accident of zeros
    t.step(np.zeros((2, 3)))
    assert (t.steps == np.iinfo(np.int64).max).all()
    assert np.array_equal(t.truncated, ~t.terminated)  # past max_steps unless ended


def test_hostile_actions_are_refused_or_clamped_and_observations_stay_finite():
    # Random actions with infinities, 1e308 and out-of-range values (clamped to the
    # controls' ranges) and, in one step of five, a NaN for a copy that steps (ValueError,
    # nothing stepped; the action of a copy being autoreset is ignored): over 600 steps
    # of 8 copies with autoresets, every observation and reward is finite.
    env = DriveVectorEnv(8, threads=2, max_steps=90)
    obs, _ = env.reset(seed=3)
    rng = np.random.default_rng(4)
    nasty = np.array([np.inf, -np.inf, 1e308, -1e308, 5.0, -5.0])
    refused = 0
    done = np.zeros(8, dtype=bool)  # copies that the next step resets
    for k in range(600):
        a = rng.uniform([0, 0, -1], [1, 0.3, 1], size=(8, 3))  # float64: 1e308 stays finite
        mask = rng.random((8, 3)) < 0.2
        a[mask] = rng.choice(nasty, size=mask.sum())
        if k % 5 == 4 and not done.all():
            a[rng.choice(np.flatnonzero(~done)), rng.integers(3)] = np.nan
            before = env.task.state.copy()
            with pytest.raises(ValueError, match="NaN"):
                env.step(a)
            assert np.array_equal(before, env.task.state)  # nothing moved
            refused += 1
            continue
        obs, reward, term, trunc, _ = env.step(a)
        assert np.isfinite(obs).all() and np.isfinite(reward).all(), k
        done = term | trunc
    assert refused >= 115  # all but the steps on which every copy was being reset


def test_episodes_are_drawn_per_generator_within_the_documented_ranges():
    from rollcage.envs import sample_episodes

    n = 6
    poses, wps = sample_episodes([np.random.default_rng(s) for s in range(300)], n)
    assert poses.shape == (300, 4) and wps.shape == (300, n, 2)
    # Each row is its own generator's: the same row drawn alone, or among others, is
    # the same episode (bit for bit: the same arithmetic on the same draws).
    alone = sample_episodes([np.random.default_rng(17)], n)
    assert np.array_equal(alone[0][0], poses[17]) and np.array_equal(alone[1][0], wps[17])
    # The start: x, y, yaw are the generator's first three uniform draws (to one
    # rounding of low + range * u), and the car starts on the ground (lift 0).
    for s in (0, 17, 299):
        g = np.random.default_rng(s)
        want = [g.uniform(-40.0, 40.0), g.uniform(-40.0, 40.0), g.uniform(-np.pi, np.pi)]
        assert np.allclose(poses[s, :3], want, rtol=0, atol=1e-12)
    assert (np.abs(poses[:, :2]) <= 40.0).all() and (np.abs(poses[:, 2]) <= np.pi).all()
    assert (poses[:, 3] == 0.0).all()
    # Waypoints inside the +-100 m square; a step between waypoints is 15-30 m wherever
    # neither end was clipped (1e-9 m: rounding of the sums), and turns are at most 1 rad.
    assert (np.abs(wps) <= 100.0).all()
    pts = np.concatenate([poses[:, None, :2], wps], axis=1)
    steps = np.diff(pts, axis=1)
    length = np.hypot(steps[..., 0], steps[..., 1])
    unclipped = (np.abs(pts[:, 1:]) < 100.0).all(axis=2) & (np.abs(pts[:, :-1]) < 100.0).all(axis=2)
    assert unclipped.mean() > 0.7  # most steps stay inside the square (81 % here)
    assert ((length[unclipped] >= 15.0 - 1e-9) & (length[unclipped] <= 30.0 + 1e-9)).all()
    heading = np.arctan2(steps[..., 1], steps[..., 0])
    start = np.concatenate([poses[:, None, 2], heading[:, :-1]], axis=1)
    turn = np.angle(np.exp(1j * (heading - start)))  # wrapped to (-pi, pi]
    ok = unclipped & np.concatenate([np.ones((300, 1), bool), unclipped[:, :-1]], axis=1)
    assert (np.abs(turn[ok]) <= 1.0 + 1e-9).all()


def test_vector_env_np_random_seed_is_the_seed_of_its_np_random_after_reset():
    # VectorEnv.np_random_seed is the seed of np_random (copy 0's generator here); read
    # before it was ever set, gymnasium's property makes a new generator and seed.
    env = DriveVectorEnv(3, threads=1)
    env.reset(seed=3)
    rng = env.np_random
    assert env.np_random_seed == 3
    assert env.np_random is rng  # reading the seed did not replace the generator
    env.reset(seed=[10, 11, 12])
    assert env.np_random_seed == 10 and env.np_random is not rng
    env.reset(seed=7, options={"reset_mask": np.array([False, True, True])})
    assert env.np_random_seed == 10  # copy 0 kept its generator
    fresh = DriveVectorEnv(2, threads=1)
    fresh.reset()
    seed = fresh.np_random_seed
    assert isinstance(seed, int) and seed >= 0
    assert fresh.np_random_seed == seed
    again, _ = DriveVectorEnv(2, threads=1).reset(seed=[seed, None])
    np.testing.assert_array_equal(again[0], fresh.task.obs[0])  # the seed of copy 0's episode


def test_actions_of_another_shape_than_the_action_space_are_refused_not_broadcast():
    # A scalar or a (1,) action would have set throttle, brake and steer all to it, and a
    # (3,) action to a vector env would have driven every copy with it.
    env = DriveEnv()
    env.reset(seed=0)
    before = env.task.state.copy()
    for bad in (np.float32(1.0), np.array([1.0], dtype=np.float32), np.zeros((1, 3), dtype=np.float32), [1.0, 0.0]):
        with pytest.raises(ValueError, match=r"shape \(3,\)"):
            env.step(bad)
    assert np.array_equal(before, env.task.state)  # nothing stepped
    env.step([1.0, 0.0, 0.0])  # a list of three is an action
    vec = DriveVectorEnv(4, threads=1)
    vec.reset(seed=0)
    for bad in (np.array([1.0, 0.0, 0.0], dtype=np.float32), np.zeros((1, 3), dtype=np.float32)):
        with pytest.raises(ValueError, match=r"shape \(4, 3\)"):
            vec.step(bad)
    one = DriveVectorEnv(1, threads=1)
    one.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(1, 3\)"):
        one.step(np.zeros(3, dtype=np.float32))
    one.step(np.zeros((1, 3), dtype=np.float32))


def test_render_fps_is_the_rate_of_env_steps_for_any_frame_time():
    # RecordVideo plays frames at metadata["render_fps"]: with frame_time=1/30 a video at
    # the declared 60 fps ran twice as fast as the simulation.
    assert DriveEnv().metadata["render_fps"] == 60
    assert gym.make("rollcage/Drive-v0", frame_time=1 / 30, render_mode="rgb_array").metadata["render_fps"] == 30
    odd = DriveEnv(frame_time=0.015, substeps=3)
    assert odd.metadata["render_fps"] == pytest.approx(1 / 0.015)
    assert DriveEnv.metadata["render_fps"] == 60  # the class's own is left alone


@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
def test_envs_copy_and_pickle_mid_episode_and_the_copy_steps_on_bit_for_bit(how):
    # copy.deepcopy(env) (planning, evaluation from a saved state) and pickle raised
    # TypeError on the task's native core.
    import copy
    import pickle

    clone = copy.deepcopy if how == "deepcopy" else (lambda e: pickle.loads(pickle.dumps(e)))
    rng = np.random.default_rng(5)
    single = DriveEnv(max_steps=40, render_mode="rgb_array", randomize={"mass": (1200.0, 1800.0)})
    vector = DriveVectorEnv(3, threads=2, max_steps=40)
    single.reset(seed=1)
    vector.reset(seed=1)
    for _ in range(25):
        single.step(rng.uniform([0, 0, -1], [1, 0.2, 1]).astype(np.float32))
        vector.step(rng.uniform([0, 0, -1], [1, 0.2, 1], size=(3, 3)).astype(np.float32))
    for env, shape in ((single, (3,)), (vector, (3, 3))):
        twin = clone(env)
        assert twin.task.pos.base is twin.task.state  # views of the twin's own state
        for _ in range(60):  # through a truncation and the reset after it
            a = rng.uniform([0, 0, -1], [1, 0.2, 1], size=shape).astype(np.float32)
            out, out_twin = env.step(a), twin.step(a)
            for x, y in zip(out, out_twin):
                assert data_equivalence(x, y, exact=True)
        assert data_equivalence(env.reset(seed=9), twin.reset(seed=9), exact=True)
    assert np.array_equal(single.render(), clone(single).render())


def test_a_pickled_env_stores_its_terrain_once_and_steps_on_bit_for_bit():
    # The pickle held the terrain twice (the task's and the batch's copy): 271 889 bytes
    # for one DriveEnv on 133 285 bytes of terrain.
    import pickle

    terrain = len(rollcage.envs.drive_terrain().to_bytes())
    rng = np.random.default_rng(4)
    for env, shape in ((DriveEnv(), (3,)), (DriveVectorEnv(64, threads=2), (64, 3))):
        env.reset(seed=2)
        for _ in range(20):
            env.step(rng.uniform([0, 0, -1], [1, 0.2, 1], size=shape).astype(np.float32))
        data = pickle.dumps(env)
        task = env.task
        # One terrain, the batch's snapshot and the task's numpy arrays, plus at most
        # 8 KiB and 512 bytes per copy (its generator's state) for the rest: each of
        # those is far below the 133 kB of a second terrain.
        arrays = sum(v.nbytes for v in vars(task).values() if isinstance(v, np.ndarray))
        rest = len(data) - terrain - len(task.batch.snapshot()) - arrays
        assert 0 < rest <= 8192 + 512 * task.n, (len(data), terrain, rest)
        twin = pickle.loads(data)
        assert twin.task.batch.terrain is twin.task.terrain
        for _ in range(40):
            a = rng.uniform([0, 0, -1], [1, 0.2, 1], size=shape).astype(np.float32)
            assert data_equivalence(env.step(a), twin.step(a), exact=True)


def test_the_ignored_action_of_a_copy_being_autoreset_may_be_nan_as_in_sync_vector_env():
    # NEXT_STEP: the step after a copy ends resets it and ignores its action, so
    # SyncVectorEnv never looks at that action; the native env raised ValueError on a NaN
    # there. NaN in the action of a copy that steps is still refused.
    n, kwargs = 3, dict(max_steps=4)
    native = DriveVectorEnv(n, threads=1, **kwargs)
    sync = SyncVectorEnv([lambda: DriveEnv(**kwargs) for _ in range(n)], autoreset_mode=AutoresetMode.NEXT_STEP)
    native.reset(seed=2)
    sync.reset(seed=2)
    a = np.tile(np.float32([1.0, 0.0, 0.3]), (n, 1))
    for _ in range(3):
        native.step(a)
        sync.step(a)
    native.task.steps[1] = 0  # copy 1 runs on past the time limit
    sync.envs[1].unwrapped.task.steps[0] = 0
    out = native.step(a)
    assert data_equivalence(out, sync.step(a))
    assert out[3].tolist() == [True, False, True]  # copies 0 and 2 are reset by the next step
    bad = a.copy()
    bad[0, 0] = bad[2, 2] = np.nan  # the actions of the copies being reset
    for _ in range(2):  # the reset step, then one with every copy stepping
        out = native.step(bad)
        want = sync.step(bad)
        assert data_equivalence(out, want), out
        bad = a.copy()
    bad[1, 1] = np.nan  # copy 1 steps
    with pytest.raises(ValueError, match="NaN"):
        native.step(bad)


def test_vector_env_matches_sync_vector_env_through_rollovers_and_leaving_the_map():
    # The autoreset test above ends episodes by the time limit only; here copies are
    # rolled over and moved off the map, in both envs alike, so that they terminate.
    n, kwargs = 6, dict(max_steps=120)
    native = DriveVectorEnv(n, threads=2, **kwargs)
    sync = SyncVectorEnv([lambda: DriveEnv(**kwargs) for _ in range(n)], autoreset_mode=AutoresetMode.NEXT_STEP)
    assert data_equivalence(native.reset(seed=4), sync.reset(seed=4))
    rng = np.random.default_rng(2)
    rolled = [np.sin(0.7), 0.0, 0.0, np.cos(0.7)]
    lost = 0
    for t in range(300):
        if t % 11 == 3:  # roll a copy over, or put it beyond the map's edge
            j = int(rng.integers(n))
            pos, q = (native.task.pos[j], rolled) if t % 2 else ([130.0, 0.0, 5.0], [0, 0, 0, 1.0])
            sync.envs[j].unwrapped.task.batch.set_poses([pos], [q])
            native.task.batch.set_poses([pos], [q], rows=[j])
        a = rng.uniform([0, 0, -1], [1, 0.2, 1], size=(n, 3)).astype(np.float32)
        out, want = native.step(a), sync.step(a)
        assert data_equivalence(out, want), t
        assert out[0] in native.observation_space and np.isfinite(out[1]).all()
        assert not (out[2] & out[3]).any()
        lost += int((out[2] & (out[1] < -10)).sum())
    assert lost >= 20


@pytest.mark.parametrize("mode", [AutoresetMode.SAME_STEP, AutoresetMode.DISABLED])
def test_vector_env_steps_same_step_and_disabled_autoreset_as_sync_vector_env(mode):
    # gymnasium 1.x documents three autoreset modes and SyncVectorEnv takes each; the
    # native env knew NEXT_STEP only (autoreset_mode= raised TypeError from the task).
    n, kwargs = 5, dict(max_steps=30)
    native = gym.make_vec("rollcage/Drive-v0", num_envs=n, vectorization_mode="vector_entry_point",
                          autoreset_mode=mode, **kwargs)
    assert native.metadata["autoreset_mode"] == mode
    sync = SyncVectorEnv([lambda: DriveEnv(**kwargs) for _ in range(n)], autoreset_mode=mode)
    assert data_equivalence(native.reset(seed=5), sync.reset(seed=5))
    rng = np.random.default_rng(8)
    rolled = [np.sin(0.8), 0.0, 0.0, np.cos(0.8)]
    ended = 0
    for t in range(100):
        if t % 13 == 6:  # a rollover, so that episodes also terminate
            j = int(rng.integers(n))
            pos = native.unwrapped.task.pos[j].copy()
            native.unwrapped.task.batch.set_poses([pos], [rolled], rows=[j])
            sync.envs[j].unwrapped.task.batch.set_poses([pos], [rolled])
        a = rng.uniform([0, 0, -1], [1, 0.2, 1], size=(n, 3)).astype(np.float32)
        out, want = native.step(a), sync.step(a)
        assert data_equivalence(out, want), (t, out[4].keys(), want[4].keys())
        done = out[2] | out[3]
        ended += int(done.sum())
        if mode == AutoresetMode.SAME_STEP and done.any():
            # The ended copies are already in their next episode: at rest, step 0.
            assert np.array_equal(out[4]["_final_obs"], done)
            assert np.allclose(out[0][done, 0:3], 0.0) and (native.unwrapped.task.steps[done] == 0).all()
            assert all(o in native.single_observation_space for o in out[4]["final_obs"][done])
        if mode == AutoresetMode.DISABLED and done.any():
            if t == 29:  # stepping on without the reset is refused, nothing stepped
                with pytest.raises(RuntimeError, match="reset_mask"):
                    native.step(a)
            assert data_equivalence(native.reset(options={"reset_mask": done}),
                                    sync.reset(options={"reset_mask": done.copy()}))
    assert ended >= 2 * n


def test_vector_env_refuses_an_unknown_autoreset_mode():
    with pytest.raises(ValueError, match="autoreset_mode"):
        DriveVectorEnv(2, autoreset_mode="sometimes")


def test_make_vec_max_episode_steps_truncates_the_native_vector_env_as_time_limit_does():
    # make_vec(..., max_episode_steps=k) passes k to a vector entry point (and wraps each
    # single env in TimeLimit(k) for SyncVectorEnv); the native env raised TypeError.
    kw = dict(num_envs=3, max_episode_steps=25)
    native = gym.make_vec("rollcage/Drive-v0", vectorization_mode="vector_entry_point", **kw)
    sync = gym.make_vec("rollcage/Drive-v0", vectorization_mode="sync", **kw)
    assert data_equivalence(native.reset(seed=6), sync.reset(seed=6))
    rng = np.random.default_rng(6)
    truncations = 0
    for _ in range(80):
        a = rng.uniform([0, 0, -1], [1, 0.2, 1], size=(3, 3)).astype(np.float32)
        out, want = native.step(a), sync.step(a)
        assert data_equivalence(out, want)
        truncations += int(out[3].sum())
    assert truncations == 3 * 3  # steps 25, 51 and 77 of each copy (one reset step each)
    with pytest.raises(ValueError, match="max_episode_steps"):
        DriveVectorEnv(2, max_episode_steps=0)


# A fan of five rays from the front of the car, 8 degrees down, -30 to +30 degrees of yaw.
_FAN_YAW = np.radians(np.linspace(-30.0, 30.0, 5))
_FAN = (
    np.tile([2.4, 0.0, 0.0], (5, 1)),
    np.stack([np.cos(_FAN_YAW) * np.cos(0.14), np.sin(_FAN_YAW) * np.cos(0.14), -np.full(5, np.sin(0.14))], 1),
    40.0,
)


def test_rangefinders_widen_the_observation_with_readings_over_their_range():
    env = gym.make("rollcage/Drive-v0", rangefinders=_FAN).unwrapped
    assert env.observation_space.shape == (OBS_SIZE + 5,)
    assert np.array_equal(env.observation_space.low[16:], [0] * 5) and np.array_equal(env.observation_space.high[16:], [1] * 5)
    check_env(env)
    plain = DriveEnv()
    o, _ = env.reset(seed=3)
    p, _ = plain.reset(seed=3)
    assert np.array_equal(o[:16], p)  # the first 16 columns are the plain observation
    rng = np.random.default_rng(1)
    for _ in range(120):
        a = rng.uniform([0, 0, -1], [1, 0.2, 1]).astype(np.float32)
        o, *_ = env.step(a)
        p, *_ = plain.step(a)
        assert np.array_equal(o[:16], p) and o in env.observation_space
        # Columns 16: are the batch's own readings over the range (float32 of them).
        d = env.task.batch.rangefinders(*_FAN)[0]
        assert np.array_equal(o[16:], (np.minimum(d, 40.0) / 40.0).astype(np.float32))
    # On the hills, rays 8 degrees down from about 0.55 m meet the ground within 40 m.
    assert np.all(o[16:] < 1.0)


def test_rangefinders_keep_the_vector_env_equal_to_sync_vector_env_through_same_step_resets():
    n, kwargs = 4, dict(max_steps=25, rangefinders=_FAN)
    native = DriveVectorEnv(n, threads=2, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)
    sync = SyncVectorEnv([lambda: DriveEnv(**kwargs) for _ in range(n)], autoreset_mode=AutoresetMode.SAME_STEP)
    assert native.single_observation_space.shape == (OBS_SIZE + 5,)
    assert data_equivalence(native.reset(seed=2), sync.reset(seed=2))
    rng = np.random.default_rng(4)
    for _ in range(60):
        a = rng.uniform([0, 0, -1], [1, 0.2, 1], size=(n, 3)).astype(np.float32)
        out, want = native.step(a), sync.step(a)
        # final_obs of the ended copies too: read before their reset.
        assert data_equivalence(out, want)


def test_bad_rangefinders_are_refused_when_the_env_is_made():
    with pytest.raises(ValueError, match="rangefinders"):
        DriveEnv(rangefinders=(np.zeros((2, 3)), np.zeros((3, 3)), 10.0))
    with pytest.raises(ValueError, match="rangefinder 1"):
        DriveEnv(rangefinders=([[0, 0, 0], [0, 0, 0]], [[1, 0, 0], [0, 0, 0]], 10.0))
    with pytest.raises(ValueError, match="range"):
        DriveEnv(rangefinders=(_FAN[0], _FAN[1], 0.0))
    with pytest.raises(ValueError, match="rangefinders"):
        DriveEnv(rangefinders=5)
