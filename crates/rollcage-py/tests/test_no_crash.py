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
        lambda g: setattr(b, "vehicle_contact", g), lambda g: b.vehicle_contact_points(g),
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
        lambda: b.positions(out=rows_of(3)),
        lambda: b.vehicle_contact_points(),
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
