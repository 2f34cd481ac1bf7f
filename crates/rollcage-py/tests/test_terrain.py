"""Terrain from Python: heightfields from numpy, friction maps, primitives, scenes."""

import numpy as np
import pytest

from rollcage import Batch, FrictionMap, Terrain, VehicleParams


def test_heightfield_samples_sit_where_the_docstring_says():
    ny, nx, cell, origin = 4, 5, 2.0, (-3.0, 10.0)
    heights = np.arange(ny * nx, dtype=float).reshape(ny, nx) * 0.1
    t = Terrain.heightfield(heights, cell, origin)
    for j in range(ny):
        for i in range(nx):
            assert t.height_at(origin[0] + i * cell, origin[1] + j * cell) == pytest.approx(heights[j, i])
    assert t.extent == (-3.0, 10.0, -3.0 + 4 * cell, 10.0 + 3 * cell)
    assert t.height_at(-100.0, 0.0) is None  # no ground outside the grid
    xy = np.array([[-3.0, 10.0], [5.0, 16.0], [500.0, 0.0]])
    h = t.heights_at(xy)
    assert h[0] == 0.0 and h[1] == pytest.approx(heights[3, 4]) and np.isnan(h[2])


def test_a_car_settles_on_a_numpy_heightfield_at_its_height():
    heights = np.full((50, 50), 3.0)
    t = Terrain.heightfield(heights, 1.0, (-25.0, -25.0))
    b = Batch(t)
    b.add_model(VehicleParams.sedan())
    b.add(0, 0.0, 0.0)
    b.step(480)
    z = b.positions()[0, 2]
    assert 3.3 < z < 3.9 and (b.wheel_contacts() == 1).all()


def _deck_over_ground() -> tuple[np.ndarray, np.ndarray]:
    """Ground 120 m square at z = 0 and a closed deck with its top at 3 m, 0.3 m thick."""
    v = [[-60, -60, 0], [60, -60, 0], [60, 60, 0], [-60, 60, 0]]
    t = [[0, 1, 2], [0, 2, 3]]
    lo, hi = (-10.0, -3.0, 2.7), (10.0, 3.0, 3.0)
    v += [[hi[a] if k >> a & 1 else lo[a] for a in range(3)] for k in range(8)]
    for a, b, c, d in [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]:
        t += [[4 + a, 4 + b, 4 + c], [4 + a, 4 + c, 4 + d]]
    return np.array(v, dtype=float), np.array(t)


def test_a_car_parked_on_a_mesh_bridge_rests_on_the_deck_and_one_beside_it_on_the_ground():
    v, t = _deck_over_ground()
    mesh = Terrain.mesh(v, t)
    assert mesh.kind == "mesh" and mesh.extent == (-60.0, -60.0, 60.0, 60.0)
    # The topmost surface: the deck over it, the ground beside it.
    assert mesh.height_at(0.0, 0.0) == pytest.approx(3.0, abs=1e-12)
    assert mesh.height_at(0.0, 20.0) == pytest.approx(0.0, abs=1e-12)
    b = Batch(mesh)
    b.add_model(VehicleParams.sedan())
    b.add(0, 0.0, 0.0)
    b.add(0, 0.0, 20.0)
    b.step(240 * 4)
    z = b.positions()[:, 2]
    # The same springs on both: the deck car rests 3 m above the other (1 mm settle).
    assert z[0] - z[1] == pytest.approx(3.0, abs=1e-3)
    assert (b.wheel_contacts() == 1).all()


def test_a_car_reset_below_the_deck_rests_on_the_ground_under_it():
    v, t = _deck_over_ground()
    b = Batch(Terrain.mesh(v, t))
    b.add_model(VehicleParams.sedan())
    b.add(0, 0.0, 0.0)
    b.add(0, 0.0, 0.0)
    # Car 0 on the topmost ground (the deck, 3 m), car 1 below 2.5 m (the ground under
    # the deck's 2.7 m underside): 3 m apart once settled, to 1 mm.
    b.reset(np.array([1]), np.array([[0.0, 0.0, 0.0, 0.0]]), below=np.array([2.5]))
    b.step(240 * 3)
    z = b.positions()[:, 2]
    assert z[0] - z[1] == pytest.approx(3.0, abs=1e-3)
    with pytest.raises(ValueError, match="below"):
        b.reset(np.array([1]), np.array([[0.0, 0.0, 0.0, 0.0]]), below=np.array([1.0, 2.0]))


def test_each_triangle_of_a_mesh_can_bring_its_own_surface():
    v, t = _deck_over_ground()
    # The deck's top (triangles 4 and 5: the box's second face, after the 2 ground ones
    # and its bottom) is ice; the rest asphalt.
    of = np.zeros(len(t), dtype=np.int64)
    of[4:6] = 1
    mesh = Terrain.mesh(v, t, surfaces=of, palette=["asphalt", "ice"])
    assert mesh.sample(0.0, 0.0)[2] == pytest.approx(0.1)  # on the deck
    assert mesh.sample(0.0, 20.0)[2] == pytest.approx(0.9)  # on the ground beside it
    with pytest.raises(ValueError, match="triangle 4 names surface 2"):
        Terrain.mesh(v, t, surfaces=np.where(of == 1, 2, 0), palette=["asphalt", "ice"])
    with pytest.raises(ValueError, match="go together"):
        Terrain.mesh(v, t, surfaces=of)


def test_a_bad_mesh_is_refused_with_the_reason():
    v, t = _deck_over_ground()
    with pytest.raises(ValueError, match="vertex 99"):
        Terrain.mesh(v, np.array([[0, 1, 99]]))
    with pytest.raises(ValueError, match=r"vertex -1"):
        Terrain.mesh(v, np.array([[0, 1, -1]]))
    with pytest.raises(ValueError, match=r"\(V, 3\)"):
        Terrain.mesh(v[:, :2], t)
    with pytest.raises(ValueError, match="thickness"):
        Terrain.mesh(v, t, thickness=0.0)
    bad = v.copy()
    bad[3, 2] = np.nan
    with pytest.raises(ValueError, match="vertex 3"):
        Terrain.mesh(bad, t)


_Y_UP_SQUARE = """# a 100 m square, y up: file (x, y, z) is world (x, -z, y)
v -50 0 50
v 50 0 50
v 50 0 -50
v -50 0 -50
usemtl Slick
f 1 2 3 4
"""


def test_an_obj_file_loads_turned_to_z_up_scaled_offset_and_with_its_materials(tmp_path):
    path = tmp_path / "square.obj"
    path.write_text(_Y_UP_SQUARE)
    t = Terrain.from_obj(path, up="y", scale=2.0, offset=(0.0, 0.0, 1.5), materials={"Slick": "ice"})
    assert t.kind == "mesh" and t.extent == (-100.0, -100.0, 100.0, 100.0)
    assert t.height_at(30.0, -70.0) == pytest.approx(1.5, abs=1e-12)
    assert t.sample(30.0, -70.0)[2] == pytest.approx(0.1)  # the ice Kf
    # Unmapped, the material is no surface's name: the faces are on `surface`.
    plain = Terrain.from_obj(str(path), up="y", surface="gravel")
    assert plain.sample(0.0, 0.0)[2] == pytest.approx(Terrain.flat(surface="gravel").sample(0.0, 0.0)[2])
    b = Batch(t)
    b.add_model(VehicleParams.sedan())
    b.add(0, 0.0, 0.0)
    b.step(480)
    assert (b.wheel_contacts() == 1).all() and 1.5 < b.positions()[0, 2] < 2.5


def test_a_bad_obj_import_is_refused_with_the_reason(tmp_path):
    path = tmp_path / "square.obj"
    path.write_text(_Y_UP_SQUARE)
    with pytest.raises(FileNotFoundError, match="no OBJ file"):
        Terrain.from_obj(tmp_path / "missing.obj")
    with pytest.raises(ValueError, match="`up`"):
        Terrain.from_obj(path, up="x")
    with pytest.raises(ValueError, match="scale"):
        Terrain.from_obj(path, scale=0.0)
    with pytest.raises(ValueError, match="materials.Nope"):
        Terrain.from_obj(path, materials={"Nope": "ice"})
    with pytest.raises(ValueError, match="unknown surface"):
        Terrain.from_obj(path, materials={"Slick": "lava"})
    (tmp_path / "broken.obj").write_text("v 0 0\n")
    with pytest.raises(ValueError, match="line 1"):
        Terrain.from_obj(tmp_path / "broken.obj")


def test_friction_map_sets_the_friction_under_each_cell():
    cells = np.zeros((2, 2), dtype=np.uint8)
    cells[1, 1] = 5  # ice in the standard palette
    fm = FrictionMap(cells, cell_size=10.0, origin=(0.0, 0.0))
    t = Terrain.flat().with_friction_map(fm)
    assert t.sample(5.0, 5.0)[2] == pytest.approx(0.9)
    assert t.sample(15.0, 15.0)[2] == pytest.approx(0.1)
    custom = FrictionMap(np.array([[0, 1]]), 1.0, palette=["gravel", 0.33])
    assert custom.surface_at(1.5, 0.5) == ("custom", 0.33)
    hf = Terrain.heightfield(np.zeros((3, 3)), 10.0, friction="snow")
    assert hf.sample(5.0, 5.0)[2] == pytest.approx(0.2)
    painted = FrictionMap.standard(10, 10, 1.0)
    painted.paint_rect(0.0, 0.0, 3.0, 3.0, 5)
    assert painted.surface_at(1.0, 1.0)[0] == "ice" and painted.surface_at(8.0, 8.0)[0] == "asphalt"


def test_primitives_raise_the_ground():
    t = Terrain.flat().with_ramp([0.0, 0.0, 0.0], 0.0, 10.0, 4.0, 2.0)
    assert t.height_at(5.0, 0.0) == pytest.approx(1.0) and t.primitive_count == 1
    t = t.with_box([30.0, 0.0, 0.5], [1.0, 1.0, 0.5], yaw=0.3)
    assert t.height_at(30.0, 0.0) == pytest.approx(1.0) and t.primitive_count == 2
    assert Terrain.flat().primitive_count == 0  # with_* returns a new terrain


def test_planes_slopes_and_scenes():
    s = Terrain.slope(np.radians(15.0))
    assert s.height_at(10.0, 0.0) == pytest.approx(10.0 * np.tan(np.radians(15.0)))
    p = Terrain.plane([0.0, 0.0, 1.0], point=[0.0, 0.0, 2.0], surface=0.5)
    assert p.sample(1.0, 1.0)[0] == pytest.approx(2.0) and p.sample(1.0, 1.0)[2] == 0.5
    kinds = {name: Terrain.scene(name).kind for name in Terrain.SCENES}
    assert kinds["overpass"] == "mesh"
    assert all(k in ("plane", "heightfield") for n, k in kinds.items() if n != "overpass")
    assert Terrain.hills(33, 64.0, 1.0).extent == (-32.0, -32.0, 32.0, 32.0)


def test_bad_terrain_input_is_refused_by_name():
    with pytest.raises(ValueError, match="heightfield: sample 4 is not a finite number"):
        Terrain.heightfield(np.array([[0, 0, 0], [0, np.nan, 0]]), 1.0)
    with pytest.raises(ValueError, match=r"`heights` must be 2-D \(ny, nx\)"):
        Terrain.heightfield(np.zeros(9), 1.0)
    with pytest.raises(TypeError, match="`heights`"):
        Terrain.heightfield("flat", 1.0)
    with pytest.raises(ValueError, match="cell size"):
        Terrain.heightfield(np.zeros((3, 3)), -1.0)
    with pytest.raises(ValueError, match="at least 2x2"):
        Terrain.heightfield(np.zeros((1, 5)), 1.0)
    with pytest.raises(ValueError, match="unknown surface"):
        Terrain.flat(surface="lava")
    with pytest.raises(ValueError, match=r"outside \[0, 1\]"):
        Terrain.flat(surface=1.5)
    with pytest.raises(ValueError, match="unknown scene"):
        Terrain.scene("moon")
    with pytest.raises(ValueError, match="primitive"):
        Terrain.flat().with_ramp([0.0, 0.0, 0.0], 0.0, -1.0, 4.0, 1.0)
    with pytest.raises(ValueError, match="palette"):
        FrictionMap(np.array([[9]]), 1.0, palette=["asphalt"])
    with pytest.raises(ValueError, match=r"`cells`: entry 0 is 300"):
        FrictionMap(np.array([[300]]), 1.0)
    with pytest.raises(ValueError, match="angle"):
        Terrain.slope(2.0)


def test_a_ray_meets_the_ground_and_a_box_where_geometry_says_and_refuses_bad_arguments():
    # Down at 30 degrees from 3 m over flat ground: 3 / sin(30 deg) = 6 m away.
    t = Terrain.flat().with_box((20.0, 0.0, 1.0), (0.5, 4.0, 1.0))
    d, point, normal, kf = t.raycast((0.0, 0.0, 3.0), (np.cos(np.pi / 6), 0.0, -0.5), 100.0)
    assert d == pytest.approx(6.0, abs=1e-12) and point[2] == pytest.approx(0.0, abs=1e-12)
    assert normal == pytest.approx((0.0, 0.0, 1.0)) and 0.0 < kf <= 1.0
    # Level at 1 m towards the box: its face at x = 19.5 m, facing -x.
    d, point, normal, _ = t.raycast((0.0, 0.0, 1.0), (2.0, 0.0, 0.0), 100.0)
    assert d == pytest.approx(19.5, abs=1e-12) and normal == pytest.approx((-1.0, 0.0, 0.0))
    assert t.raycast((0.0, 0.0, 1.0), (0.0, 0.0, 1.0), 100.0) is None  # up into the sky
    assert t.raycast((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), 10.0) is None  # short of the box
    assert t.raycast((0.0, 0.0, -1.0), (1.0, 0.0, 0.0), 10.0)[0] == 0.0  # inside the ground
    for bad in [((np.nan, 0.0, 0.0), (1.0, 0.0, 0.0), 1.0, "origin"),
                ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 1.0, "direction"),
                ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 0.0, "max_distance"),
                ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 1e5, "max_distance")]:
        with pytest.raises(ValueError, match=bad[3]):
            t.raycast(*bad[:3])


def test_rangefinders_fixed_to_each_car_read_the_distance_to_the_ground_ahead():
    # Two sedans parked on flat ground, one turned round; a ray from 2 m ahead of the
    # centre of mass, pointing forward and down at 0.2 rad, meets the ground at the
    # origin's height over sin(0.2) along it, whichever way the car faces.
    b = Batch(Terrain.flat())
    sedan = b.add_model(VehicleParams.sedan())
    b.add(sedan, x=0.0, yaw=0.0)
    b.add(sedan, x=50.0, yaw=np.pi)
    b.step(480)
    origins = np.array([[2.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    directions = np.array([[np.cos(0.2), 0.0, -np.sin(0.2)], [0.0, 0.0, 1.0]])
    d = b.rangefinders(origins, directions, 50.0)
    assert d.shape == (2, 2)
    # The ray in the world: body to world by each car's quaternion [x, y, z, w].
    for car, (p, q) in enumerate(zip(b.positions(), b.quaternions())):
        o = p + rotate(q, origins[0])
        u = rotate(q, directions[0])
        assert d[car, 0] == pytest.approx(o[2] / -u[2], abs=1e-9)  # one cast's rounding
    assert np.all(np.isinf(d[:, 1]))  # straight up: nothing
    out = np.empty((2, 2))
    assert b.rangefinders(origins, directions, 50.0, out=out) is out
    with pytest.raises(ValueError, match="rangefinder 1"):
        b.rangefinders(origins, [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]], 50.0)
    with pytest.raises(ValueError, match="range"):
        b.rangefinders(origins, directions, -1.0)


def rotate(q, v):
    """``v`` turned by the unit quaternion ``q`` = [x, y, z, w]."""
    r, w = np.asarray(q[:3]), q[3]
    t = 2.0 * np.cross(r, v)
    return np.asarray(v) + w * t + np.cross(r, t)


def test_a_vehicle_reads_the_rangefinders_of_its_batch_of_one():
    import rollcage

    car = rollcage.Vehicle(Terrain.flat().with_box((15.0, 0.0, 1.0), (0.5, 3.0, 1.0)))
    car.step(240)
    origins, directions = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
    d = car.rangefinders(origins, directions, 30.0)
    assert d.shape == (2,)
    assert np.array_equal(d, car.batch.rangefinders(origins, directions, 30.0)[0])
    z = car.position[2]
    assert d[1] == pytest.approx(z, rel=1e-3)  # straight down (body -z), the car nearly level
    assert d[0] == pytest.approx(14.5, rel=1e-3)  # the box's face 14.5 m ahead of the centre


def test_rangefinders_see_the_other_cars_only_when_asked():
    # Two sedans parked on flat ground, the second 12 m ahead of the first; a level ray
    # forward from each centre of mass meets nothing but, with vehicles=True, the car
    # ahead at its rear face (box centre less half its 4.885 m length).
    b = Batch(Terrain.flat())
    sedan = b.add_model(VehicleParams.sedan())
    b.add(sedan, x=0.0)
    b.add(sedan, x=12.0)
    b.step(480)
    o, d = [[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]]
    assert np.all(np.isinf(b.rangefinders(o, d, 30.0)))
    seen = b.rangefinders(o, d, 30.0, vehicles=True)
    p = VehicleParams.sedan()
    pos = b.positions()
    face = pos[1, 0] + p.chassis_center_b[0] - p.chassis_half_extents[0]
    assert seen[0, 0] == pytest.approx(face - pos[0, 0], abs=0.01)  # 1 cm: the bodies' pitch at rest
    assert np.isinf(seen[1, 0])  # nothing ahead of the second, and not its own box
