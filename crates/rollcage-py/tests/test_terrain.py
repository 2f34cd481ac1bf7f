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
    for name in Terrain.SCENES:
        assert Terrain.scene(name).kind in ("plane", "heightfield")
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
