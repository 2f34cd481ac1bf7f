"""The README's Python example runs as written (so the docs cannot drift from the API)."""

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
