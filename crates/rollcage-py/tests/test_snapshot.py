"""Snapshots from Python: a Vehicle or a Batch pickled (or saved as bytes) half way and
restored steps on bit for bit like the original; bytes that were cut, changed or are of
another kind raise ValueError."""

import pickle
from pathlib import Path

import numpy as np
import pytest

import rollcage
from rollcage import Batch, Terrain, Vehicle, VehicleParams


def drive(car: Vehicle, start: int, stop: int) -> None:
    for i in range(start, stop):
        if i % 25 == 0:
            car.set_controls(throttle=0.5 + 0.4 * np.sin(i / 40), steer=np.sin(i / 70),
                             handbrake=1.0 if i % 100 > 90 else 0.0, reverse=300 <= i < 330)
        car.step(1)


def test_a_pickled_vehicle_steps_on_exactly_like_the_original():
    terrain = Terrain.scene("demo")
    straight = Vehicle(terrain, VehicleParams.buggy(), x=-20, y=4, yaw=0.3, dt=1 / 120)
    drive(straight, 0, 400)

    first = Vehicle(terrain, VehicleParams.buggy(), x=-20, y=4, yaw=0.3, dt=1 / 120)
    drive(first, 0, 200)
    restored = pickle.loads(pickle.dumps(first))
    assert restored.state_hash() == first.state_hash()
    assert restored.batch.dt == 1 / 120
    assert restored.params == first.params
    # The held controls come back (they drive steps 200..224 before the next change).
    np.testing.assert_array_equal(restored.batch.controls(), first.batch.controls())
    np.testing.assert_array_equal(restored.batch.reverse_gears(), first.batch.reverse_gears())
    del first
    drive(restored, 200, 400)
    assert restored.state_hash() == straight.state_hash()
    assert restored.to_bytes() == straight.to_bytes()
    assert np.linalg.norm(restored.position - np.array([-20, 4, 0])) > 5  # it went somewhere


def test_vehicle_bytes_round_trip_and_are_the_cores_format():
    terrain = Terrain.scene("hills")
    for preset in ["sedan", "suv", "buggy"]:
        car = Vehicle(terrain, VehicleParams(preset), x=3, y=-2, yaw=1.0, speed=4.0)
        car.set_controls(throttle=0.6, steer=-0.3, reverse=True)
        car.step(37)
        data = car.to_bytes()
        assert isinstance(data, bytes) and len(data) == 1222
        assert data[:8] == b"RCVEHICL"
        back = Vehicle.from_bytes(data, terrain)
        assert back.to_bytes() == data
        assert back.state_hash() == car.state_hash()
        car.step(50)
        back.step(50)
        assert back.state_hash() == car.state_hash()


def bad_variants(data: bytes):
    for i in range(0, len(data), 7):
        b = bytearray(data)
        b[i] ^= 0x5A
        yield bytes(b)
    for n in range(0, len(data), 11):
        yield data[:n]
    yield data + b"\0"


def test_bad_vehicle_bytes_raise_value_error():
    car = Vehicle(Terrain.flat())
    car.set_controls(throttle=1.0)
    car.step(10)
    data = car.to_bytes()
    for bad in bad_variants(data):
        with pytest.raises(ValueError):
            Vehicle.from_bytes(bad)
    with pytest.raises(ValueError, match="batch snapshot, not a rollcage vehicle snapshot"):
        Vehicle.from_bytes(car.batch.snapshot())
    with pytest.raises(ValueError, match="not a rollcage vehicle snapshot"):
        Vehicle.from_bytes(b"PK\x03\x04 a zip file")
    with pytest.raises(ValueError):
        pickle.loads(pickle.dumps(car).replace(data[100:140], bytes(40)))
    with pytest.raises(TypeError):
        Vehicle.from_bytes("not bytes")  # type: ignore[arg-type]


def busy_batch(threads: int = 1) -> Batch:
    b = Batch(Terrain.scene("demo"), threads=threads, dt=1 / 240)
    b.add_model(VehicleParams.sedan())
    b.add_model(VehicleParams.suv())
    ids = b.add_many(0, np.array([[-40 + 9 * i, -10, 0.1 * i, 0] for i in range(6)]))
    b.add(1, 0, 30, 1.0, 0.5, 3.0)
    b.remove(int(ids[2]))
    n = len(b)
    b.set_controls(np.column_stack([np.linspace(0.2, 1, n), np.zeros(n), np.linspace(-0.5, 0.5, n)]),
                   handbrake=np.linspace(0, 0.3, n), reverse=np.arange(n) == 1)
    return b


def test_a_pickled_batch_steps_on_exactly_like_the_original():
    straight = busy_batch()
    straight.step(600)
    first = busy_batch(threads=2)
    first.step(300)
    restored = pickle.loads(pickle.dumps(first))
    assert restored.threads == 2 and restored.dt == first.dt
    np.testing.assert_array_equal(restored.ids(), first.ids())
    np.testing.assert_array_equal(restored.models_of(), first.models_of())
    assert restored.model_count == 2
    restored.step(300)
    assert [restored.state_hash(r) for r in range(len(restored))] == [
        straight.state_hash(r) for r in range(len(straight))]
    # Adding after the restore works on the restored models.
    restored.add(1, 5, 5)
    assert len(restored) == len(straight) + 1


def test_batches_pickled_with_their_terrain_store_it_once():
    # Each batch pickled a copy of its terrain of its own: a pickle of a terrain and two
    # batches on it held three copies, and `batch.terrain` was a new object each read.
    terrain = Terrain.hills(samples=65, size=64.0, amplitude=1.0)
    size = len(terrain.to_bytes())  # 8 bytes a sample and a header
    a, b = Batch(terrain), Batch(terrain)
    for batch in (a, b):
        batch.add_model(VehicleParams.sedan())
        batch.add(0)
    assert a.terrain is terrain and a.terrain is a.terrain
    snapshots = len(a.snapshot()) + len(b.snapshot())
    data = pickle.dumps((terrain, a, b))
    assert size < len(data) <= size + snapshots + 1024, (len(data), size, snapshots)
    t2, a2, b2 = pickle.loads(data)
    assert a2.terrain is t2 and b2.terrain is t2
    a.step(60)
    a2.step(60)
    assert a2.state_hash(0) == a.state_hash(0)
    # A scenario's terrain is one object, shared by the batches it makes.
    sc = rollcage.load_scenario(rollcage.builtin_scenarios()[0])
    assert sc.terrain is sc.terrain and sc.batch().terrain is sc.terrain


def test_a_pickled_batch_keeps_vehicle_contact_and_compact_rows():
    b = Batch(Terrain.flat(), dt=1 / 240)
    b.add_model(VehicleParams.sedan())
    # Two cars 8 m apart driving at each other at 5 m/s: with contact they meet.
    b.add_many(0, np.array([[0.0, 0.0, 0.0, 0.0], [8.0, 0.0, np.pi, 0.0]]), speeds=[5.0, 5.0])
    b.vehicle_contact = True
    b.wheel_vectors = False
    copy = pickle.loads(pickle.dumps(b))
    assert copy.vehicle_contact and not copy.wheel_vectors
    b.step(480)
    copy.step(480)
    assert [copy.state_hash(r) for r in range(2)] == [b.state_hash(r) for r in range(2)]
    # They collided (without contact each would be about 10 m past its start).
    x = copy.positions()[:, 0]
    assert x[0] < x[1]
    # A pickle's state made before the settings were stored (the bare snapshot) is read
    # too, keeping a new batch's settings.
    old = Batch(Terrain.flat(), 1, 1 / 240)
    old.__setstate__(b.snapshot())
    assert [old.state_hash(r) for r in range(2)] == [b.state_hash(r) for r in range(2)]
    assert not old.vehicle_contact and old.wheel_vectors


def test_batch_snapshot_restore_and_bad_bytes():
    b = busy_batch()
    b.step(20)
    snap = b.snapshot()
    hashes = [b.state_hash(r) for r in range(len(b))]
    b.step(50)
    b.remove(int(b.ids()[0]))
    b.restore(snap)
    assert [b.state_hash(r) for r in range(len(b))] == hashes
    for bad in bad_variants(snap):
        with pytest.raises(ValueError):
            b.restore(bad)
    with pytest.raises(ValueError, match="terrain"):
        Batch(Terrain.flat()).restore(snap)
    with pytest.raises(ValueError, match="vehicle snapshot, not a rollcage batch snapshot"):
        b.restore(b.vehicle_to_bytes(0))
    assert [b.state_hash(r) for r in range(len(b))] == hashes  # nothing changed


def test_a_vehicle_moves_between_a_batch_and_a_single_car_exactly():
    b = busy_batch()
    b.step(40)
    data = b.vehicle_to_bytes(3)
    car = Vehicle.from_bytes(data, b.terrain)
    assert car.batch.dt == b.dt
    other = Batch(b.terrain)
    other.add_model(VehicleParams.suv())
    vid = other.add_from_bytes(data)
    assert other.model_count == 2  # the sedan was added, the suv kept
    assert other.row(vid) == 0
    b.step(100)
    car.step(100)
    other.step(100)
    assert car.state_hash() == b.state_hash(3) == other.state_hash(0)
    with pytest.raises(IndexError):
        b.vehicle_to_bytes(len(b))
    with pytest.raises(ValueError):
        other.add_from_bytes(data[:-1])
    assert len(other) == 1


def test_terrains_pickle_equal_and_bad_terrain_bytes_raise():
    for name in Terrain.SCENES:
        t = Terrain.scene(name)
        back = pickle.loads(pickle.dumps(t))
        assert back.to_bytes() == t.to_bytes()
        assert back.kind == t.kind and back.primitive_count == t.primitive_count
    data = Terrain.flat().with_ramp([0, 0, 0], 0.0, 8.0, 4.0, 1.0).to_bytes()
    for bad in bad_variants(data):
        with pytest.raises(ValueError):
            Terrain.from_bytes(bad)
    with pytest.raises(ValueError, match="not a rollcage terrain"):
        Terrain.from_bytes(Vehicle().to_bytes())


def test_the_stub_declares_the_snapshot_api():
    stub = Path(rollcage.__file__).with_name("_rollcage.pyi").read_text()
    for name in ["to_bytes", "from_bytes", "snapshot", "restore", "vehicle_to_bytes",
                 "add_from_bytes", "from_vehicle_bytes"]:
        assert f"def {name}(" in stub, name
        assert hasattr(Batch, name) or hasattr(Terrain, name), name
