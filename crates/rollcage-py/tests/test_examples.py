"""The Python examples in examples/python run: the path plot is written headless, the
random rollout steps the native vector env (shortened here)."""

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[3] / "examples" / "python"


def test_drive_and_plot_writes_a_non_blank_png_headless(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib.image

    out = tmp_path / "path.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("DISPLAY", None)
    run = subprocess.run(
        [sys.executable, str(EXAMPLES / "drive_and_plot.py"), str(out)],
        env=env, capture_output=True, text=True, timeout=300, cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    assert f"wrote {out}" in run.stdout
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = matplotlib.image.imread(out)  # (720, 720, 4) float in [0, 1] at 6 in x 120 dpi
    assert img.shape[:2] == (720, 720)
    rgb = img[..., :3]
    assert len(np.unique(rgb.reshape(-1, 3), axis=0)) > 100  # not one flat colour
    # The path itself: coloured (viridis, neither grey nor white) pixels in the left
    # three quarters, where the axes are; the colour bar is in the right quarter.
    saturated = rgb.max(axis=2) - rgb.min(axis=2) > 0.3
    assert saturated[:, :540].sum() > 1000


def test_random_rollout_steps_the_vector_env(capsys):
    spec = importlib.util.spec_from_file_location("random_rollout", EXAMPLES / "random_rollout.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.main(num_envs=16, steps=60)
    out = capsys.readouterr().out
    assert "960 env-steps in" in out
    assert "episodes finished:" in out
