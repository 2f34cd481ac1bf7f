"""One ``rollcage/Drive-v0`` env stepped from Python: microseconds per env step.

``python bench_single_env.py`` times ``DriveEnv`` (what ``gym.make`` wraps, and what
``SyncVectorEnv`` and most trainers step one at a time) at 1 and 4 substeps.
``--before REV`` also times the env code of git revision REV (its ``envs.py`` run over
this build's native module) in the same process, alternating with the current code
round by round, and prints the median of the per-round ratios: the machine is shared
and noisy, so read that ratio rather than absolute times across runs.
Medians over 7 rounds of 2000 steps (resets included).
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from rollcage.envs import DriveEnv

ROUNDS, STEPS = 7, 2000


def old_env_class(rev: str) -> Any:
    """``DriveEnv`` of ``envs.py`` at git revision ``rev``, importing this build's native
    module (its gymnasium registration left out: the id is taken)."""
    src = subprocess.run(
        ["git", "show", f"{rev}:crates/rollcage-py/python/rollcage/envs.py"],
        check=True, capture_output=True, text=True, cwd=Path(__file__).parent,
    ).stdout
    src = src.replace("from ._rollcage import", "from rollcage._rollcage import")
    src = src[: src.index("gym.register(")]
    path = Path(tempfile.mkdtemp()) / "envs_before.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("envs_before", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.DriveEnv


def us_per_step(env: Any) -> float:
    a = np.array([0.8, 0.0, 0.2], dtype=np.float32)
    t = time.perf_counter()
    for _ in range(STEPS):
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return (time.perf_counter() - t) / STEPS * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", metavar="REV", help="also time the env code of this git revision")
    args = ap.parse_args()
    classes: dict[str, Any] = {"now": DriveEnv}
    if args.before:
        classes = {f"before ({args.before})": old_env_class(args.before), **classes}
    print(f"Python {sys.version.split()[0]}; {ROUNDS} rounds of {STEPS} env steps, medians [min-max]")
    for substeps in (1, 4):
        envs = {k: c(substeps=substeps) for k, c in classes.items()}
        for e in envs.values():
            e.reset(seed=0)
        times: dict[str, list[float]] = {k: [] for k in envs}
        for _ in range(ROUNDS):
            for k, e in envs.items():
                times[k].append(us_per_step(e))
        for k, v in times.items():
            print(f"  substeps {substeps}, {k:<24} {statistics.median(v):7.1f} us per env step [{min(v):.1f}-{max(v):.1f}]")
        if len(times) == 2:
            before, now = times.values()
            ratio = statistics.median(b / n for b, n in zip(before, now))
            print(f"  substeps {substeps}, before / now, median of per-round ratios: {ratio:.1f}x")


if __name__ == "__main__":
    main()
