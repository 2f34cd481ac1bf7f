"""No Python call can crash the interpreter: garbage into every entry point raises one
of the documented exceptions (ValueError, TypeError, KeyError, IndexError,
OverflowError), never pyo3's PanicException or the panic guard's RuntimeError, and no
sequence of calls leaves a batch holding a non-finite state."""

import os

import numpy as np
import pytest

import rollcage
from rollcage import Batch, FrictionMap, Terrain, VehicleParams

# What a bad argument may raise. A RuntimeError would be the panic guard's "internal
# error" (a core panic), and PanicException is not an Exception at all.
REFUSALS = (ValueError, TypeError, KeyError, IndexError, OverflowError)

GARBAGE = [None, "x", -1, 2**70, float("nan"), float("inf"), [], [[1, 2]], np.zeros((0, 3)),
           np.full((2, 3), np.nan), np.zeros((5, 5, 5)), object(), {"a": 1}, np.array(["a"])]


def calls(b):
    yield from [
        lambda g: b.set_controls(g), lambda g: b.set_controls(np.zeros((3, 3)), handbrake=g),
        lambda g: b.set_controls(np.zeros((3, 3)), reverse=g), lambda g: b.step(g),
        lambda g: b.step(1, g), lambda g: b.positions(out=g), lambda g: b.field(g),
        lambda g: b.reset(g, g), lambda g: b.reset([0], g), lambda g: b.set_poses(g, g),
        lambda g: b.set_velocities(g), lambda g: b.add_many(0, g), lambda g: b.add(g),
        lambda g: b.remove(g), lambda g: b.state_hash(g), lambda g: b.model_params(g),
        lambda g: setattr(b, "threads", g), lambda g: setattr(b, "dt", g),
        lambda g: Terrain.heightfield(g, 1.0), lambda g: Terrain.heightfield(np.zeros((3, 3)), g),
        lambda g: Terrain.hills(g), lambda g: Terrain.flat().heights_at(g),
        lambda g: FrictionMap(g, 1.0), lambda g: VehicleParams.from_spec(mass=g),
        lambda g: setattr(VehicleParams(), "inertia_b", g), lambda g: rollcage.load_scenario(g),
        lambda g: rollcage.canonical_controls(g), lambda g: Terrain.flat().with_box(g, g),
        lambda g: b.restore(g), lambda g: b.add_from_bytes(g), lambda g: b.vehicle_to_bytes(g),
        lambda g: Terrain.from_bytes(g), lambda g: Batch.from_vehicle_bytes(Terrain.flat(), g),
        lambda g: rollcage.Vehicle.from_bytes(g), lambda g: b.__setstate__(g),
        lambda g: b.set_models(g), lambda g: b.set_models(0, rows=g),
        lambda g: b.set_model_params(g, VehicleParams()), lambda g: b.set_model_params(0, g),
        lambda g: setattr(b, "wheel_vectors", g), lambda g: b.read_fields(g),
        lambda g: b.read_fields(["time"], rows=g),
        lambda g: setattr(b, "vehicle_contact", g), lambda g: b.vehicle_contact_points(g),
        lambda g: b.rangefinders(g, [[1.0, 0.0, 0.0]], 10.0), lambda g: b.rangefinders([[0.0, 0.0, 0.0]], g, 10.0),
        lambda g: b.rangefinders([[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]], g),
        lambda g: b.rangefinders([[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]], 10.0, out=g),
        lambda g: Terrain.flat().raycast(g, (1.0, 0.0, 0.0), 10.0), lambda g: Terrain.flat().raycast((0.0, 0.0, 1.0), g, 10.0),
        lambda g: Terrain.flat().raycast((0.0, 0.0, 1.0), (0.0, 0.0, -1.0), g),
    ]


@pytest.mark.parametrize("garbage", GARBAGE, ids=[repr(g)[:20] for g in GARBAGE])
def test_garbage_input_raises_ordinary_exceptions(garbage):
    b = Batch(Terrain.flat())
    b.add_model(VehicleParams())
    b.add_many(0, np.zeros((3, 4)))
    for call in calls(b):
        try:
            call(garbage)
        except REFUSALS:
            pass
    # The batch is still usable and finite.
    b.step(10)
    assert np.isfinite(b.positions()).all()


def test_an_extreme_but_valid_state_steps_without_crashing():
    b = Batch(Terrain.scene("demo"))
    b.add_model(VehicleParams())
    b.add(0)
    with pytest.raises(ValueError, match="m/s"):  # beyond MAX_LINEAR_SPEED: refused
        b.set_velocities([[1e6, -1e6, 1e6]], angular_velocities=[[1e6, 1e6, 1e6]])
    v, w = 0.999 * rollcage.MAX_LINEAR_SPEED / 3**0.5, 0.999 * rollcage.MAX_ANGULAR_SPEED / 3**0.5
    b.set_velocities([[v, -v, v]], angular_velocities=[[w, w, w]])  # at the bounds
    b.step(100)  # may fly off, but stays finite and within the bounds
    assert np.isfinite(b.positions()).all()
    assert np.linalg.norm(b.velocities()) <= 1.01 * rollcage.MAX_LINEAR_SPEED


def _random_calls(seed: int, count: int) -> None:
    """``count`` random calls on one batch, each drawing its arguments from shapes that
    fit, shapes that nearly fit and garbage; every call either works or raises one of
    ``REFUSALS``, and after each the batch is consistent and every state finite."""
    rng = np.random.default_rng(seed)
    b = Batch(Terrain.scene("demo"))
    b.add_model(VehicleParams())
    b.add_many(0, np.zeros((3, 4)))
    nasty = [np.nan, np.inf, -np.inf, 1e308, -1e308, 0.0, -0.0, 1e-320]

    def rows_of(width: int):
        n = len(b) + int(rng.choice([0, 0, 0, -1, 1]))
        a = rng.uniform(-50.0, 50.0, size=(max(n, 0), width))
        kind = rng.integers(8)
        if kind == 0 and a.size:
            a.flat[rng.integers(a.size)] = rng.choice(nasty)
        elif kind == 1:
            a = a.astype(np.float32)
        elif kind == 2:
            a = np.asfortranarray(a)
        elif kind == 3:
            a = a.astype(np.int64)
        return a

    def few(width: int):
        # A handful of new rows (the batch stays small, so a sequence stays fast).
        a = rng.uniform(-50.0, 50.0, size=(int(rng.integers(0, 3)), width))
        if a.size and rng.integers(4) == 0:
            a.flat[rng.integers(a.size)] = rng.choice(nasty)
        return a

    def index():
        return int(rng.choice([0, 1, len(b) - 1, len(b), -1, 2**40]))

    def rows_arg():
        k = int(rng.integers(0, 4))
        return rng.integers(-1, len(b) + 1, size=k)

    def garbage():
        return GARBAGE[int(rng.integers(len(GARBAGE)))]

    calls = [
        lambda: b.set_controls(rows_of(3)),
        lambda: b.set_controls(rows_of(3), handbrake=rows_of(1)[:, 0]),
        lambda: b.step(int(rng.integers(0, 4)), float(rng.choice([1 / 240, 1 / 60, 0.05, 0.06, -1.0, np.nan]))),
        lambda: b.step(int(rng.integers(1, 4))),
        lambda: b.add(0, *rng.uniform(-100, 100, size=3)),
        lambda: b.add_many(int(rng.choice([0, 0, 1, -1])), few(4)),
        lambda: b.remove(int(rng.choice(b.ids()))) if len(b) else None,
        lambda: b.remove(int(rng.integers(0, 2**63))),
        lambda: b.reset(rows_arg(), rng.uniform(-100, 100, size=(int(rng.integers(0, 4)), 4))),
        lambda: b.set_poses(rows_of(3), rows_of(4)),
        lambda: b.set_velocities(rows_of(3), angular_velocities=rows_of(3)),
        lambda: b.set_models(int(rng.choice([0, 1, -1])), rows=rows_arg()),
        lambda: b.add_model(VehicleParams.suv()),
        lambda: b.set_model_params(int(rng.choice([0, 1, 5])), VehicleParams.buggy()),
        lambda: setattr(b, "threads", int(rng.choice([0, 1, 2, 3, 10**6]))),
        lambda: setattr(b, "vehicle_contact", bool(rng.integers(2))),
        lambda: setattr(b, "wheel_vectors", bool(rng.integers(2))),
        lambda: b.reserve_contact_pairs(int(rng.choice([0, 10, 800_001, -1]))),
        lambda: b.state_hash(index()),
        lambda: b.vehicle_to_bytes(index()),
        lambda: b.restore(b.snapshot()[: int(rng.integers(0, 200))]),
        lambda: b.restore(b.snapshot()),
        lambda: b.read_fields(list(rng.choice([n for n, _, _ in Batch.FIELDS] + ["nope"], size=2))),
        lambda: b.read_fields(["position_w", "velocity_b"], rows=rows_arg()),
        lambda: b.positions(out=rows_of(3)),
        lambda: b.vehicle_contact_points(),
        lambda: b.vehicle_contact_pairs(),
        lambda: b.set_controls(garbage()),
        lambda: b.set_poses(garbage(), rows_of(4)),
        lambda: b.reset(garbage(), garbage()),
    ]
    for _ in range(count):
        if len(b) > 24:
            b.reset(np.arange(len(b)), np.zeros((len(b), 4)))
            for vid in b.ids()[12:]:
                b.remove(int(vid))
        k = int(rng.integers(len(calls)))
        try:
            calls[k]()
        except REFUSALS:
            pass
        n = len(b)
        where = f"seed {seed}, call {k} ({calls[k].__code__.co_firstlineno - calls[0].__code__.co_firstlineno} lines into the list)"
        assert len(b.ids()) == n and b.positions().shape == (n, 3), where
        for read in (b.positions, b.quaternions, b.velocities, b.angular_velocities):
            assert np.isfinite(read()).all(), f"{read.__name__} after {where}"


def test_random_call_sequences_refuse_cleanly_and_keep_every_state_finite():
    # ROLLCAGE_FUZZ_CASES (make fuzz) runs longer sequences; a seed a sequence.
    count = int(os.environ.get("ROLLCAGE_FUZZ_CASES", "400"))
    for seed in range(4):
        _random_calls(seed, count)


def _random_terrain(rng: np.random.Generator):
    """A terrain from random, often hostile, arguments, or the refusal it raised."""
    nasty = [np.nan, np.inf, -np.inf, 1e308, -1e308, 0.0, 1e-320, -5.0]
    hostile = rng.integers(2) == 0  # half the cases; the others only random in shape

    def poison(a: np.ndarray) -> np.ndarray:
        if hostile and a.size and rng.integers(3) == 0:
            a.flat[rng.integers(a.size)] = rng.choice(nasty)
        return a

    def number(lo: float, hi: float) -> float:
        if hostile and rng.integers(4) == 0:
            return float(rng.choice(nasty))
        return float(rng.uniform(lo, hi))

    kind = int(rng.integers(6))
    if kind == 0:
        ny, nx = (int(x) for x in rng.integers(0, 7, size=2))
        t = Terrain.heightfield(poison(rng.uniform(-3, 3, size=(ny, nx))), number(0.1, 20.0),
                                (number(-20, 0), number(-20, 0)))
    elif kind == 1:
        v = poison(rng.uniform(-15, 15, size=(int(rng.integers(0, 12)), 3)))
        tri = rng.integers(-1, len(v) + 1, size=(int(rng.integers(0, 10)), 3))
        t = Terrain.mesh(v, tri, thickness=number(0.01, 3.0))
    elif kind == 2:
        t = Terrain.plane((number(-1, 1), number(-1, 1), number(-0.2, 1)), (0.0, 0.0, number(-2, 2)))
    elif kind == 3:
        t = Terrain.slope(number(-0.2, 1.7), number(-4, 4))
    elif kind == 4:
        t = Terrain.flat(number(-5, 5))
    else:
        cells = rng.integers(-1, 8, size=(int(rng.integers(0, 4)), int(rng.integers(0, 4))))
        t = Terrain.flat().with_friction_map(FrictionMap(cells, number(0.1, 10.0), outside=int(rng.integers(-1, 7))))
    for _ in range(int(rng.integers(0, 3))):
        if rng.integers(2):
            t = t.with_box((number(-5, 5), number(-5, 5), number(-1, 1)),
                           (number(0, 3), number(0, 3), number(0, 1)), yaw=number(-3, 3))
        else:
            t = t.with_ramp((number(-5, 5), number(-5, 5), 0.0), number(-3, 3),
                            number(0, 10), number(0, 5), number(0, 3))
    return t


def test_random_terrains_are_refused_or_driven_on_with_finite_states():
    # Terrains built from random arguments (NaN, infinities, 1e308, empty and tiny grids,
    # bad triangle indices, boxes and ramps of zero or negative size, bad palette
    # indices): each constructor raises one of REFUSALS or gives a terrain that a car
    # placed anywhere near the origin drives on for 0.25 s with finite states.
    count = int(os.environ.get("ROLLCAGE_FUZZ_CASES", "400")) // 4
    rng = np.random.default_rng(11)
    made = refused = 0
    for _ in range(count):
        try:
            t = _random_terrain(rng)
        except REFUSALS:
            refused += 1
            continue
        made += 1
        b = Batch(t, threads=1)
        b.add_model(VehicleParams.buggy() if rng.integers(2) else VehicleParams())
        try:
            b.add_many(0, np.column_stack([rng.uniform(-12, 12, size=(3, 2)), rng.uniform(-3, 3, size=3),
                                           rng.uniform(0, 2, size=3)]))
        except REFUSALS:
            continue  # no ground to place a car on
        b.set_controls(rng.uniform([0, 0, -1], [1, 0.3, 1], size=(3, 3)))
        b.step(60)
        for read in (b.positions, b.quaternions, b.velocities, b.angular_velocities):
            assert np.isfinite(read()).all(), read.__name__
    assert made >= count // 4 and refused >= count // 4, (made, refused)
