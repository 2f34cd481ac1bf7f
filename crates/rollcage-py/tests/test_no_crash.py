"""No Python call can crash the interpreter: garbage into every entry point raises an
ordinary exception (an Exception subclass, never pyo3's PanicException)."""

import numpy as np
import pytest

import rollcage
from rollcage import Batch, FrictionMap, Terrain, VehicleParams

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
        except Exception:
            pass  # ValueError, TypeError, KeyError, IndexError, OverflowError...
    # The batch is still usable and finite.
    b.step(10)
    assert np.isfinite(b.positions()).all()


def test_an_extreme_but_valid_state_steps_without_crashing():
    b = Batch(Terrain.scene("demo"))
    b.add_model(VehicleParams())
    b.add(0)
    b.set_velocities([[1e6, -1e6, 1e6]], angular_velocities=[[1e6, 1e6, 1e6]])
    b.step(100)  # may fly off, but returns
    b.positions()
