"""The Python examples of README.md and docs/python.md run as written (so the docs cannot drift from the API)."""

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[3] / "README.md"


def test_the_readme_python_example_runs_and_moves_the_cars():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert blocks, "README has a python example"
    scope: dict = {}
    exec(compile(blocks[0], str(README), "exec"), scope)
    pos = scope["batch"].positions()
    assert pos.shape == (2, 3)
    # One second at full and half throttle from rest: both cars have moved off their
    # spawn points (x = 0), by more than a metre at the propulsion's ~3.8 m/s^2.
    assert np.all(np.abs(pos[:, 0]) > 0.3) and abs(pos[0, 0]) > 1.0


PYTHON_DOC = README.parent / "docs" / "python.md"


def test_the_python_doc_examples_run():
    # docs/python.md's API, collision, rangefinder and snapshot examples, each in a fresh scope, as written
    # (the third one asserts that a restored and a pickled car step on bit for bit).
    blocks = re.findall(r"```python\n(.*?)```", PYTHON_DOC.read_text(), re.S)
    assert len(blocks) == 4, "docs/python.md has its API, collision, rangefinder and snapshot examples"
    scopes = []
    for block in blocks:
        scope: dict = {}
        exec(compile(block, str(PYTHON_DOC), "exec"), scope)
        scopes.append(scope)
    api, collision, rays, snap = scopes
    assert rays["d"].shape == (4, 9) and np.all(rays["obs"] <= 1.0)
    assert collision["penalty"][0] > 7.0  # as its assert says
    assert api["pos"].shape == (2, 3) and np.all(np.isfinite(api["q"]))
    assert len(snap["data"]) == 1222  # as its comment says
