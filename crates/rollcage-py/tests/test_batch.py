"""Batch: numpy in, numpy out, shapes (N, width), out= without allocation."""

import numpy as np
import pytest

import rollcage
from rollcage import Batch, Terrain, VehicleParams


def make_batch(n=6, threads=1, terrain=None):
    b = Batch(terrain or Terrain.scene("hills"), threads=threads)
    b.add_model(VehicleParams.sedan())
    poses = np.column_stack([np.arange(n) * 8.0, np.zeros(n), np.zeros(n), np.zeros(n)])
    b.add_many(0, poses)
    return b


def test_every_reader_returns_its_documented_shape():
    b = make_batch(5)
    b.step(10)
    shapes = {
        "positions": (5, 3), "quaternions": (5, 4), "velocities": (5, 3),
        "angular_velocities": (5, 3), "wheel_contacts": (5, 4), "wheel_loads": (5, 4),
        "wheel_compressions": (5, 4), "wheel_suspension_lengths": (5, 4),
        "wheel_spin_angles": (5, 4), "wheel_spin_rates": (5, 4), "controls": (5, 4),
    }
    for name, shape in shapes.items():
        a = getattr(b, name)()
        assert a.shape == shape and a.dtype == np.float64, name
    for name, width, _unit in Batch.FIELDS:
        assert b.field(name).shape == ((5,) if width == 1 else (5, width)), name


def test_cars_at_rest_carry_their_weight_on_four_wheels():
    b = make_batch(3, terrain=Terrain.flat())
    b.step(240 * 2)
    loads = b.wheel_loads()
    weight = VehicleParams.sedan().mass * 9.80665
    assert np.allclose(loads.sum(axis=1), weight, rtol=0.01)
    assert (b.wheel_contacts() == 1.0).all()
    q = b.quaternions()
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0) and np.allclose(q[:, 3], 1.0, atol=1e-3)


def test_out_arrays_are_filled_in_place_and_match_new_arrays():
    b = make_batch(4)
    b.set_controls(np.tile([0.6, 0.0, 0.1], (4, 1)))
    b.step(100)
    out = np.full((4, 3), np.nan)
    back = b.positions(out=out)
    assert back is out and np.array_equal(out, b.positions())
    loads = np.empty((4, 4))
    assert b.wheel_loads(out=loads) is loads and np.array_equal(loads, b.wheel_loads())
    t = np.empty(4)
    assert b.field("time", out=t) is t and np.allclose(t, 100 / 240)


def test_read_fields_puts_the_named_fields_side_by_side_in_one_call():
    b = make_batch(4)
    b.set_controls(np.tile([0.6, 0.0, 0.3], (4, 1)))
    b.step(240)
    names = ["position_w", "velocity_b", "wheel_in_contact", "time", "rotation_matrix_wb"]
    out = np.full((4, 3 + 3 + 4 + 1 + 9), np.nan)
    assert b.read_fields(names, out=out) is out
    at = 0
    for name in names:
        w = dict((n, w) for n, w, _ in Batch.FIELDS)[name]
        assert np.array_equal(out[:, at:at + w], b.field(name).reshape(4, w)), name
        at += w
    # The body-frame velocity is the world velocity in the body axes: R^T v.
    R = out[:, 11:20].reshape(4, 3, 3)
    v_b = np.einsum("nji,nj->ni", R, b.velocities())
    assert np.allclose(out[:, 3:6], v_b, atol=1e-12)  # a few ulps of <= 20 m/s
    assert (out[:, 3] > 1.0).all()  # driving forward: body x carries the speed
    with pytest.raises(ValueError, match="no_such_field"):
        b.read_fields(["position_w", "no_such_field"])
    with pytest.raises(ValueError, match=r"\(4, 6\)"):
        b.read_fields(["position_w", "velocity_b"], out=np.zeros((4, 5)))
    with pytest.raises(TypeError, match="`names`"):
        b.read_fields(5)  # type: ignore[arg-type]
    # Listed rows only, in the order given (negative from the end): those rows of the
    # full read, bit for bit.
    some = b.read_fields(names, rows=[3, 0, -1])
    assert np.array_equal(some, out[[3, 0, 3]])
    assert b.read_fields(names, rows=[]).shape == (0, out.shape[1])
    with pytest.raises(IndexError, match="out of range"):
        b.read_fields(names, rows=[4])


def test_bad_out_arrays_are_refused_naming_out_and_the_shape():
    b = make_batch(4)
    with pytest.raises(TypeError, match=r"`out` must be a numpy float64 array shaped \(4, 3\)"):
        b.positions(out=np.zeros((4, 3), dtype=np.float32))
    with pytest.raises(TypeError, match="`out`"):
        b.positions(out=[[0.0] * 3] * 4)
    with pytest.raises(ValueError, match=r"`out` must have shape \(4, 4\), got \(4, 3\)"):
        b.quaternions(out=np.zeros((4, 3)))
    with pytest.raises(ValueError, match="C-contiguous"):
        b.positions(out=np.zeros((3, 4)).T)
    ro = np.zeros((4, 3))
    ro.flags.writeable = False
    with pytest.raises(ValueError, match="`out` cannot be written"):
        b.positions(out=ro)


def test_throttle_from_numpy_moves_the_cars_forward_and_steer_turns_them_left():
    b = make_batch(2, terrain=Terrain.flat())
    b.set_controls(np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.5]]))
    b.step(240 * 3)
    v = b.velocities()
    assert v[0, 0] > 8.0 and abs(v[0, 1]) < 0.05  # straight along +x
    assert b.positions()[1, 1] > 1.0  # turned left (+y)


def test_controls_clamp_broadcast_and_keep_reverse():
    b = make_batch(3)
    b.set_controls([2.0, -1.0, 7.0])
    assert np.array_equal(b.controls(), np.tile([1.0, 0.0, 1.0, 0.0], (3, 1)))
    b.set_controls(np.zeros((3, 3)), handbrake=np.array([0.0, 0.5, 1.0]), reverse=np.array([False, True, False]))
    assert np.array_equal(b.controls()[:, 3], [0.0, 0.5, 1.0])
    assert b.reverse_gears().tolist() == [False, True, False]
    b.set_controls(np.zeros((3, 3)))  # reverse is kept, handbrake released
    assert b.reverse_gears().tolist() == [False, True, False] and (b.controls()[:, 3] == 0).all()


def test_reverse_gear_drives_backwards():
    b = make_batch(1, terrain=Terrain.flat())
    b.set_controls([[1.0, 0.0, 0.0]], reverse=[True])
    b.step(240)
    assert b.velocities()[0, 0] < -1.0


def test_nan_controls_raise_and_change_nothing():
    b = make_batch(3)
    b.set_controls(np.tile([0.5, 0.0, 0.2], (3, 1)))
    before = b.controls()
    bad = np.tile([0.5, 0.0, 0.2], (3, 1))
    bad[2, 2] = np.nan
    with pytest.raises(ValueError, match=r"`controls`: row 2: control `steer` is NaN"):
        b.set_controls(bad)
    with pytest.raises(ValueError, match="handbrake"):
        b.set_controls(np.zeros((3, 3)), handbrake=[0.0, np.nan, 0.0])
    assert np.array_equal(b.controls(), before)


def test_float32_controls_are_read_without_a_numpy_conversion_and_give_the_same_bits(monkeypatch):
    # float32 actions (gymnasium's Box spaces, most policies) went through
    # numpy.ascontiguousarray(a, "float64") on every call: 5-10 us per env step, a third
    # of a small DriveVectorEnv's step.
    rng = np.random.default_rng(3)
    a32 = rng.uniform([0, 0, -1], [1, 1, 1], size=(6, 3)).astype(np.float32)
    wide, narrow = make_batch(6), make_batch(6)
    wide.set_controls(a32.astype(np.float64))
    calls = []
    for fn in ("asarray", "ascontiguousarray"):
        real = getattr(np, fn)
        monkeypatch.setattr(np, fn, lambda *a, _real=real, _fn=fn, **k: calls.append(_fn) or _real(*a, **k))
    narrow.set_controls(a32)
    assert calls == []
    monkeypatch.undo()
    assert np.array_equal(narrow.controls(), wide.controls())  # widened exactly
    wide.step(30)
    narrow.step(30)
    assert [narrow.state_hash(r) for r in range(6)] == [wide.state_hash(r) for r in range(6)]
    bad = a32.copy()
    bad[4, 2] = np.nan
    with pytest.raises(ValueError, match="row 4.*steer.*NaN|NaN.*row 4"):
        narrow.set_controls(bad)


def test_wrong_control_shapes_and_dtypes_name_the_argument():
    b = make_batch(3)
    with pytest.raises(ValueError, match=r"`controls` must have shape \(3, 3\) \[throttle, brake, steer\]"):
        b.set_controls(np.zeros((3, 4)))
    with pytest.raises(ValueError, match=r"`controls` must have shape \(3, 3\)"):
        b.set_controls(np.zeros((2, 3)))
    with pytest.raises(TypeError, match="`controls` must be a numeric array"):
        b.set_controls(np.array([["a", "b", "c"]] * 3))
    with pytest.raises(TypeError, match="`controls`.*None"):
        b.set_controls(None)
    with pytest.raises(ValueError, match=r"`handbrake` must have shape \(3,\)"):
        b.set_controls(np.zeros((3, 3)), handbrake=np.zeros(2))
    # float32 and int inputs are converted, not refused.
    b.set_controls(np.ones((3, 3), dtype=np.float32))
    b.set_controls(np.zeros((3, 3), dtype=np.int32))


def test_step_time_is_validated():
    b = make_batch(2)
    for dt in (0.0, -1.0, float("nan"), 1.0, 2.2e-308, 0.5 * rollcage.MIN_TIME_STEP):
        with pytest.raises(ValueError, match="dt|time step"):
            b.step(1, dt)
    with pytest.raises(ValueError):
        Batch(Terrain.flat(), dt=0.0)
    assert b.field("time")[0] == 0.0
    b.step(1, rollcage.MIN_TIME_STEP)  # the bounds themselves are accepted
    b.step(1, rollcage.MAX_TIME_STEP)
    assert b.field("time")[0] == rollcage.MIN_TIME_STEP + rollcage.MAX_TIME_STEP


def test_thread_count_does_not_change_a_bit():
    hashes = []
    for threads in (1, 2, 3):
        b = make_batch(40, threads=threads)
        rng = np.random.default_rng(7)
        for _ in range(20):
            b.set_controls(rng.uniform([0, 0, -1], [1, 0.2, 1], size=(40, 3)))
            b.step(4)
        hashes.append([b.state_hash(r) for r in range(40)])
    assert hashes[0] == hashes[1] == hashes[2]


def test_reset_poses_and_velocities_set_what_they_say():
    b = make_batch(3, terrain=Terrain.flat())
    b.reset([1], [[50.0, -20.0, np.pi / 2, 0.0]], speeds=[5.0])
    p, v = b.positions(), b.velocities()
    assert np.allclose(p[1, :2], [50.0, -20.0]) and np.allclose(v[1], [0.0, 5.0, 0.0], atol=1e-12)
    b.set_poses([[1.0, 2.0, 3.0]], [[0.0, 0.0, 0.0, 2.0]], rows=[2])
    assert np.allclose(b.positions()[2], [1, 2, 3]) and np.allclose(b.quaternions()[2], [0, 0, 0, 1])
    b.set_velocities(np.ones((3, 3)), angular_velocities=np.zeros((3, 3)))
    assert np.array_equal(b.velocities(), np.ones((3, 3)))
    with pytest.raises(ValueError, match="quaternions"):
        b.set_poses([[0.0, 0.0, 1.0]], [[0.0, 0.0, 0.0, 0.0]], rows=[0])
    with pytest.raises(ValueError, match="finite"):
        b.set_velocities(np.full((3, 3), np.inf))
    with pytest.raises(IndexError, match="row 7"):
        b.reset([7], [[0.0, 0.0, 0.0, 0.0]])


def test_bulk_writes_check_every_row_before_they_change_any():
    b = make_batch(3, terrain=Terrain.flat())
    before = b.positions().copy(), b.velocities().copy()
    # Row 1 is faster than the core takes (MAX_LINEAR_SPEED, 1000 m/s); row 0 is fine.
    with pytest.raises(ValueError, match="row 1: state moves at 1000000 m/s"):
        b.reset([0, 1], [[10.0, 10.0, 0.0, 0.0], [20.0, 20.0, 0.0, 0.0]], speeds=[1.0, 1e6])
    with pytest.raises(ValueError, match="row 1"):
        b.set_velocities([[1.0, 0.0, 0.0], [1e9, 0.0, 0.0], [1.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="row 1"):
        b.add_many(0, np.zeros((2, 4)), speeds=[1.0, 1e6])
    assert len(b) == 3
    assert np.array_equal(b.positions(), before[0]) and np.array_equal(b.velocities(), before[1])


def test_a_nan_or_infinite_yaw_or_height_is_refused_not_turned_into_yaw_zero():
    # A NaN or infinite yaw made a NaN quaternion, which the spawn normalised to the
    # identity: the car was added or reset facing +x without a word.
    b = make_batch(2, terrain=Terrain.flat())
    b.reset([1], [[0.0, 0.0, 1.0, 0.0]])
    before = b.quaternions().copy()
    for bad in (np.nan, np.inf, -np.inf):
        with pytest.raises(ValueError, match="`pose`: yaw"):
            b.add(0, 1.0, 2.0, bad)
        with pytest.raises(ValueError, match="`poses`: row 1: yaw"):
            b.add_many(0, [[0.0, 0.0, 0.0, 0.0], [0.0, 0.0, bad, 0.0]])
        with pytest.raises(ValueError, match="`poses`: row 1: yaw"):
            b.reset([0, 1], [[0.0, 0.0, 0.0, 0.0], [0.0, 0.0, bad, 0.0]])
        with pytest.raises(ValueError, match="`below`: row 0"):
            b.reset([1], [[0.0, 0.0, 0.5, 0.0]], below=[bad])
    assert len(b) == 2 and np.array_equal(b.quaternions(), before)
    # Finite values as before: yaw 1 rad about +z is [0, 0, sin 0.5, cos 0.5] to rounding.
    assert np.allclose(before[1], [0, 0, np.sin(0.5), np.cos(0.5)], atol=1e-12)


def test_a_scalar_is_given_to_every_row():
    b = make_batch(3, terrain=Terrain.flat())
    b.reset([0, 1, 2], np.zeros((3, 4)), speeds=5.0)
    # yaw 0: each car moves 5 m/s along world +x (exact: the speed times cos 0 = 1).
    assert np.array_equal(b.velocities(), np.tile([5.0, 0.0, 0.0], (3, 1)))
    ids = b.add_many(0, np.zeros((2, 4)), speeds=2.0)
    assert len(ids) == 2 and np.array_equal(b.velocities()[3:, 0], [2.0, 2.0])
    b.set_controls(np.zeros(3), handbrake=0.5, reverse=True)
    assert b.reverse_gears().all()


def test_reverse_takes_bools_or_zero_and_one_and_refuses_other_numbers():
    b = make_batch(3, terrain=Terrain.flat())
    b.set_controls(np.zeros(3), reverse=np.array([0, 1, 0]))
    assert b.reverse_gears().tolist() == [False, True, False]
    for bad in (np.full(3, np.nan), np.full(3, 0.5), np.array([0, 2, 0])):
        with pytest.raises(ValueError, match="row 0 is NaN|row 0 is 0.5|row 1 is 2"):
            b.set_controls(np.zeros(3), reverse=bad)
        assert b.reverse_gears().tolist() == [False, True, False]


def test_index_arguments_are_integers_in_range_whatever_their_python_type():
    b = make_batch(3)
    # Numbers that are not integers are refused, as lists the same as as arrays.
    with pytest.raises(TypeError, match="`rows`"):
        b.reset([0.9, 2.2], np.zeros((2, 4)))
    with pytest.raises(TypeError, match="`rows`"):
        b.read_fields(["position_w"], rows=[1.7])
    # An unsigned index past int64 does not wrap to a negative one.
    with pytest.raises(ValueError, match="out of range"):
        b.read_fields(["position_w"], rows=np.array([2**64 - 1], np.uint64))
    # Negative ids, models and rows: the error of any unknown one, not OverflowError.
    with pytest.raises(KeyError):
        b.remove(-1)
    with pytest.raises(IndexError, match="no model -1"):
        b.model_params(-1)
    # A negative row counts from the end, as in `rows=`.
    assert b.state_hash(-1) == b.state_hash(2)
    assert b.vehicle_to_bytes(-3) == b.vehicle_to_bytes(0)
    with pytest.raises(IndexError, match="row -4"):
        b.state_hash(-4)
    # One field name as a bare string.
    assert np.array_equal(b.read_fields("position_w"), b.read_fields(["position_w"]))


def test_removed_vehicle_ids_go_stale():
    b = make_batch(3)
    ids = b.ids()
    b.remove(int(ids[0]))
    assert len(b) == 2 and not b.contains(int(ids[0])) and b.row(int(ids[2])) == 0
    with pytest.raises(KeyError, match="stale"):
        b.remove(int(ids[0]))
    new = b.add(0, 0.0, 0.0)
    assert new != ids[0] and b.contains(new)


def test_id_lookups_cost_the_same_in_a_batch_of_100_times_more_cars():
    # row(id), remove(id) and contains(id) scanned every id of the batch: 3 us at 1000
    # cars, 115 us at 100 000 (the last id), so despawning cars one by one was quadratic.
    import time

    def lookup_time(n):
        b = Batch(Terrain.flat())
        b.add_model(VehicleParams.sedan())
        last = int(b.add_many(0, np.zeros((n, 4)))[-1])
        rounds = []
        for _ in range(7):
            t = time.perf_counter()
            for _ in range(300):
                b.row(last)
            rounds.append(time.perf_counter() - t)
        return np.median(rounds)

    small, big = lookup_time(500), lookup_time(50_000)
    # One hash probe either way; a scan would make it about 100 times slower. The 5x
    # allows for this shared machine's noise between the two timings.
    assert big < 5 * small, (small, big)


def test_ids_keep_their_meaning_through_removals_slot_reuse_and_restores():
    b = make_batch(5, terrain=Terrain.flat())
    ids = [int(i) for i in b.ids()]
    snap = b.snapshot()
    assert b.row(ids[4]) == 4
    b.remove(ids[1])  # the last row moves into row 1
    assert b.row(ids[4]) == 1 and not b.contains(ids[1])
    new = b.add(0, 3.0, 0.0)  # reuses slot 1 with the next generation
    assert new != ids[1] and new & 0xFFFFFFFF == ids[1] & 0xFFFFFFFF
    assert b.row(new) == 4 and not b.contains(ids[1])
    with pytest.raises(KeyError, match="stale"):
        b.row(ids[1])
    more = b.add_many(0, np.zeros((2, 4)))
    assert [b.row(int(i)) for i in more] == [5, 6]
    b.restore(snap)  # the ids of the snapshot, and only those, again
    assert [b.row(i) for i in ids] == [0, 1, 2, 3, 4]
    assert not b.contains(new) and not b.contains(int(more[0]))
    for i in ids[::-1]:
        b.remove(i)
    assert len(b) == 0 and not any(b.contains(i) for i in ids)
    for bad in (-1, 2**64, 2**64 - 1, ids[0] + (1 << 40)):
        assert not b.contains(bad)


def test_unknown_model_index_is_an_index_error():
    b = Batch(Terrain.flat())
    with pytest.raises(IndexError, match="add_model"):
        b.add(0)


def test_vehicle_convenience_class_drives_like_the_batch():
    car = rollcage.Vehicle(Terrain.flat())
    car.set_controls(throttle=1.0, steer=0.2)
    car.step(240 * 2)
    assert car.forward_speed > 5.0 and car.position[1] > 0.0 and car.position.shape == (3,)
    assert car.wheel_contacts.shape == (4,) and abs(car.time - 2.0) < 1e-9
    b = make_batch(1, terrain=Terrain.flat())
    b.set_controls([[1.0, 0.0, 0.2]])
    b.step(240 * 2)
    assert b.state_hash(0) == car.state_hash()
    with pytest.raises(ValueError, match="NaN"):
        car.set_controls(steer=float("nan"))


def _step_in_child(conn, batch):
    batch.step(60)
    batch.threads = 1  # drops the workers: must not wait for the parent's threads
    conn.send(batch.positions().tobytes())
    conn.close()


@pytest.mark.skipif(not hasattr(__import__("os"), "fork"), reason="needs fork (POSIX)")
def test_a_two_thread_batch_keeps_stepping_in_a_forked_child():
    # A forked child (multiprocessing's default on Linux, SubprocVecEnv's workers) has
    # none of the parent's worker threads; the batch's calling thread then takes every
    # chunk itself, with the same bits as the parent, and dropping the batch does not
    # wait for threads that are not there.
    import multiprocessing as mp

    b = make_batch(64, threads=2)
    b.set_controls(np.tile([0.5, 0.0, 0.2], (64, 1)))
    b.step(30)
    ctx = mp.get_context("fork")
    parent_end, child_end = ctx.Pipe()
    child = ctx.Process(target=_step_in_child, args=(child_end, b))
    child.start()
    finished = parent_end.poll(30)
    if not finished:
        child.kill()
    assert finished, "the child hung stepping or dropping its workers"
    got = np.frombuffer(parent_end.recv(), dtype=np.float64).reshape(64, 3)
    child.join(30)
    assert child.exitcode == 0
    b.step(60)
    assert np.array_equal(got, b.positions())


def test_negative_step_and_thread_counts_are_value_errors_naming_the_argument():
    # PyO3's conversion to an unsigned int raised a bare OverflowError ("out of range
    # integral type conversion attempted", "can't convert negative int to unsigned").
    b = make_batch(2, terrain=Terrain.flat())
    before = b.state_hash(0)
    for bad in (-1, 2**32, 2**70):
        with pytest.raises(ValueError, match="`n` must be an integer in 0..=4294967295"):
            b.step(bad)
    with pytest.raises(ValueError, match="`threads`"):
        Batch(Terrain.flat(), threads=-1)
    with pytest.raises(ValueError, match="`threads`"):
        b.threads = -2
    with pytest.raises(ValueError, match="`threads`"):
        Batch.from_vehicle_bytes(Terrain.flat(), b.vehicle_to_bytes(0), threads=-1)
    with pytest.raises(ValueError, match="`threads`"):
        rollcage.load_scenario(rollcage.builtin_scenarios()[0]).batch(threads=-1)
    assert b.state_hash(0) == before and b.threads == 1
    b.step(0)  # zero steps: nothing to do
    assert b.state_hash(0) == before


def test_a_thread_count_past_the_limit_is_a_value_error_naming_threads():
    with pytest.raises(ValueError, match=r"`threads`: 100000 threads asked for; at most 256"):
        Batch(Terrain.flat(), threads=100_000)
    b = make_batch(2, threads=2)
    with pytest.raises(ValueError, match="at most 256"):
        b.threads = 257
    assert b.threads == 2


def test_dropping_the_wheel_vectors_keeps_every_field_bit_for_bit_in_476_bytes():
    full, lean = make_batch(8), make_batch(8)
    assert full.wheel_vectors and full.bytes_per_vehicle() == 796
    lean.wheel_vectors = False
    # 476 B: issue 3's 512 B bound per vehicle, a million cars in under 1 GiB.
    assert not lean.wheel_vectors and lean.bytes_per_vehicle() == 476
    names = [name for name, _w, _u in Batch.FIELDS]
    for b in (full, lean):
        b.set_controls(np.tile([0.6, 0.0, 0.2], (8, 1)))
        b.step(240)
    a, b = full.read_fields(names), lean.read_fields(names)
    assert a.tobytes() == b.tobytes()
    # Only the state hash (which covers the vectors, NaN here) tells them apart.
    assert full.state_hash(0) != lean.state_hash(0)


def test_rows_moved_onto_a_heavier_model_rest_on_wheels_that_carry_its_weight():
    # Domain randomisation: a model per variant, rows moved onto them.
    b = make_batch(6, terrain=Terrain.flat())
    heavy = VehicleParams.sedan().copy()
    heavy.mass = 2.0 * heavy.mass
    m = b.add_model(heavy)
    b.set_models(m, rows=[1, 3, 5])
    assert b.models_of().tolist() == [0, 1, 0, 1, 0, 1]
    b.step(240 * 3)
    g = 9.80665
    loads = b.wheel_loads().sum(axis=1)
    mass = np.where(b.models_of() == 1, heavy.mass, VehicleParams.sedan().mass)
    # At rest on flat ground the four normal loads carry m g; 3 s of damping leave
    # well under 1 % of bounce.
    np.testing.assert_allclose(loads, mass * g, rtol=0.01)
    # Retuning the model moves all its cars: 3x the sedan's mass now.
    heavier = VehicleParams.sedan().copy()
    heavier.mass = 3.0 * heavier.mass
    b.set_model_params(m, heavier)
    b.step(240 * 3)
    np.testing.assert_allclose(b.wheel_loads().sum(axis=1)[1::2], heavier.mass * g, rtol=0.01)
    bad = VehicleParams.sedan().copy()
    bad.mass = -1.0
    with pytest.raises(ValueError, match="mass"):
        b.set_model_params(m, bad)
    with pytest.raises(IndexError, match="no model 2"):
        b.set_models(2)
    with pytest.raises(IndexError, match="row 6"):
        b.set_models(0, rows=[0, 6])
    assert b.models_of().tolist() == [0, 1, 0, 1, 0, 1], "a refused call moves no row"


def _crash_in_the_air() -> tuple[Batch, VehicleParams]:
    """Two sedans 50 m up over flat ground without air drag, car 0 at 3 m/s into car 1
    at rest 5 cm beyond its nose, vehicle contact still off."""
    params = VehicleParams.sedan()
    params.drag_constant = 0.0
    b = Batch(Terrain.flat())
    b.add_model(params)
    length = 2.0 * params.chassis_half_extents[0]
    b.add_many(0, np.array([[0.0, 0.0, 0.0, 50.0], [length + 0.05, 0.0, 0.0, 50.0]]))
    b.set_velocities(np.array([[3.0, 0.0, 0.0], [0.0, 0.0, 0.0]]))
    return b, params


def test_cars_with_vehicle_contact_collide_and_keep_their_momentum():
    # The crash in the air: only the cars' own forces act along x, so the sum of their
    # x velocities stays 3 m/s (equal masses); they touch, and part.
    b, _ = _crash_in_the_air()
    assert not b.vehicle_contact
    b.vehicle_contact = True
    touched = np.zeros(2)
    points = np.zeros(2)
    for _ in range(120):
        b.step(1)
        touched += b.vehicle_contact_points(out=points)
    assert (touched > 0).all()
    v = b.velocities()
    assert abs(v[:, 0].sum() - 3.0) < 1e-9  # rounding of 120 steps
    assert v[0, 0] < v[1, 0]  # car 0 did not pass through car 1
    b.vehicle_contact = False
    assert (b.vehicle_contact_points() == 0).all()


def test_the_reported_contact_impulses_add_up_to_the_momentum_the_struck_car_gains():
    # Car 0 at 3 m/s into car 1, 50 m up without air drag: along x only the pair's
    # force acts on car 1, so the reported impulses on it, summed over the steps, are
    # its momentum along x (to rounding); one call of all the steps reports the same.
    b, params = _crash_in_the_air()
    b.vehicle_contact = True
    ids = b.ids()
    start = b.snapshot()
    empty = b.vehicle_contact_pairs()
    assert empty["impulse"].shape == (0, 3) and empty["a"].shape == (0,)
    impulse = 0.0
    met = 0.0
    touched = 0
    for _ in range(120):
        b.step(1)
        pairs = b.vehicle_contact_pairs()
        for k in range(len(pairs["a"])):
            assert (int(pairs["a"][k]), int(pairs["b"][k])) == (int(ids[0]), int(ids[1]))
            assert (pairs["row_a"][k], pairs["row_b"][k], pairs["steps"][k]) == (0, 1, 1)
            impulse -= pairs["impulse"][k, 0]  # on car 0 (a); car 1 got the opposite
            touched += 1
            met = max(met, pairs["approach_speed"][k])
        points = b.vehicle_contact_points()
        assert points[0] == points[1] == pairs["points"].sum()
    gained = params.mass * b.velocities()[1, 0]
    assert gained > 1000.0  # it was struck
    assert abs(impulse - gained) < 1e-9 * gained  # rounding of the sums
    assert abs(met - 3.0) < 1e-9  # closing at 3 m/s when they met
    b.restore(start)
    b.step(120)
    whole = b.vehicle_contact_pairs()
    assert whole["steps"].tolist() == [touched]
    assert abs(-whole["impulse"][0, 0] - gained) < 1e-9 * gained
    assert whole["approach_speed"][0] == met


def test_room_reserved_for_contact_pairs_changes_no_result_and_bad_counts_are_refused():
    # 16 sedans parked 1.5 m x 1 m apart, every box overlapping its neighbours': with
    # room reserved for all their pairs or not, the steps give the same bits.
    hashes = []
    for reserve in (None, 16 * 15 // 2):
        b = Batch(Terrain.flat())
        b.add_model(VehicleParams.sedan())
        b.add_many(0, np.array([[1.5 * (i % 4), 1.0 * (i // 4), 0.0, 0.0] for i in range(16)]))
        if reserve is not None:
            b.reserve_contact_pairs(reserve)
        b.vehicle_contact = True
        b.step(20)
        assert (b.vehicle_contact_points() > 0).all()
        hashes.append([b.state_hash(r) for r in range(16)])
    assert hashes[0] == hashes[1]
    with pytest.raises(ValueError, match="pairs"):
        b.reserve_contact_pairs(800_001)
    with pytest.raises(OverflowError):
        b.reserve_contact_pairs(-1)


def test_a_step_releases_the_gil_and_a_call_on_the_stepping_batch_is_refused_not_raced():
    # The documented thread behaviour: other Python threads run during a native step, and
    # the batch itself, mutably borrowed by the step, refuses a second caller.
    import threading

    b = make_batch(256, terrain=Terrain.flat())
    done, errors = threading.Event(), []

    def stepper():
        try:
            b.step(2000)
        except Exception as e:  # noqa: BLE001 (reported by the assert below)
            errors.append(e)
        done.set()

    t = threading.Thread(target=stepper)
    t.start()
    spins, refused = 0, None
    while not done.is_set():
        spins += 1  # Python bytecode running while the other thread is in the step
        if refused is None and spins > 1000:
            try:
                b.positions()
            except RuntimeError as e:
                refused = e
    t.join()
    assert not errors, errors
    assert spins > 10_000, spins  # the step released the GIL (the loop ran meanwhile)
    assert refused is not None and "borrowed" in str(refused)
    assert b.field("time")[0] == pytest.approx(2000 / 240)  # every step was taken


def test_wheel_discs_roll_onto_a_kerb_that_rays_jump():
    # A 6 cm kerb from x = 3 m; one sedan on rays, one on wheel discs, at 0.3 throttle
    # from rest (about 2 m/s at the kerb). A ray's front wheel takes the kerb's height in
    # the step its axis passes the edge; the disc's rim climbs it with the edge's slope
    # e / (r - h) = 0.7 times v dt, about 6 mm a step: under a third of the kerb.
    kerb = 0.06
    b = Batch(Terrain.flat().with_box((13.0, 0.0, 0.0), (10.0, 10.0, kerb)))
    discs = VehicleParams.sedan()
    discs.readings_ground_plane = "wheel_disc"
    b.add_model(VehicleParams.sedan())
    b.add_model(discs)
    b.add(0, x=0.0, y=-4.0)
    b.add(1, x=0.0, y=4.0)
    b.step(240)
    b.set_controls(np.array([[0.3, 0.0, 0.0], [0.3, 0.0, 0.0]]))
    before = b.wheel_compressions()
    jump = np.zeros(2)
    for _ in range(240 * 3):
        b.step(1)
        now = b.wheel_compressions()
        jump = np.maximum(jump, np.abs(now - before)[:, :2].max(axis=1))
        before = now
    assert (b.positions()[:, 0] > 3.0).all(), b.positions()
    assert jump[0] > 0.9 * kerb, jump
    assert jump[1] < kerb / 3.0, jump
