"""The ``rollcage/Drive-v0`` env step from Python: microseconds per env step.

``python bench_env_step.py`` times one ``DriveEnv`` (what ``gym.make`` wraps, and what
``SyncVectorEnv`` and most trainers step one at a time) at 1 and 4 substeps;
``--num-envs N`` times ``DriveVectorEnv(N)`` instead (all cores, ``copy=False``, random
actions; ``--max-steps K`` ends every episode after K steps, so that autoresets, one per
row every K steps, are part of what is timed; the task's default is 1200 = 20 s).
``--before REV`` also times the package as built at git revision REV (built once into
a temporary folder: a worktree, ``maturin build``, ``pip install --target``), each
round in a fresh process alternating with this build, and prints the median of the
per-round ratios: the machine is shared and noisy, so read that ratio rather than
absolute times across runs. Medians over 7 rounds of 2000 steps (200 for a vector
env; resets included), each after 200 (20) steps of warm-up.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROUNDS, STEPS, WARMUP = 7, 2000, 200
HERE = Path(__file__).resolve()


def one_round(substeps: int, num_envs: int, max_steps: int) -> float:
    """Microseconds per env step of one fresh ``DriveEnv``, or of ``DriveVectorEnv(num_envs)``
    when ``num_envs > 0`` (run in a child process)."""
    import time

    import numpy as np

    from rollcage.envs import DriveEnv, DriveVectorEnv

    if num_envs > 0:
        venv = DriveVectorEnv(num_envs, threads=0, substeps=substeps, copy=False, max_steps=max_steps)
        venv.reset(seed=0)
        rng = np.random.default_rng(0)
        actions = rng.uniform([0, 0, -1], [1, 0.3, 1], size=(WARMUP // 10 + STEPS // 10, num_envs, 3))
        for k, act in enumerate(actions):
            if k == WARMUP // 10:
                t = time.perf_counter()
            venv.step(act)
        return (time.perf_counter() - t) / (STEPS // 10) * 1e6
    env = DriveEnv(substeps=substeps)
    env.reset(seed=0)
    a = np.array([0.8, 0.0, 0.2], dtype=np.float32)
    for k in range(WARMUP + STEPS):
        if k == WARMUP:
            t = time.perf_counter()
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return (time.perf_counter() - t) / STEPS * 1e6


def build_before(rev: str) -> Path:
    """A folder holding the ``rollcage`` package built at ``rev`` (kept for reuse)."""
    repo = Path(subprocess.run(["git", "rev-parse", "--show-toplevel"], check=True,
                               capture_output=True, text=True, cwd=HERE.parent).stdout.strip())
    sha = subprocess.run(["git", "rev-parse", "--short", rev], check=True, capture_output=True,
                         text=True, cwd=repo).stdout.strip()
    site = Path(tempfile.gettempdir()) / f"rollcage-bench-{sha}"
    if (site / "rollcage").is_dir():
        return site
    work = Path(tempfile.mkdtemp())
    tree = work / "tree"
    subprocess.run(["git", "worktree", "add", "--detach", "-q", str(tree), sha], check=True, cwd=repo)
    try:
        maturin = Path(sys.executable).parent / "maturin"
        env = {**os.environ, "CARGO_TARGET_DIR": str(repo / "target" / "bench-before")}
        print(f"building {sha} (a few minutes)...", flush=True)
        subprocess.run([str(maturin), "build", "--release", "-q", "-o", str(work / "wheels")],
                       check=True, cwd=tree / "crates" / "rollcage-py", env=env)
        wheel = next((work / "wheels").glob("*.whl"))
        subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target",
                        str(site), str(wheel)], check=True)
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", str(tree)], check=True, cwd=repo)
    return site


def child(substeps: int, num_envs: int, max_steps: int, site: Path | None) -> float:
    """One round in a fresh process, importing the package from ``site`` if given."""
    env = dict(os.environ)
    if site is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(site), env.get("PYTHONPATH", "")])
    out = subprocess.run([sys.executable, str(HERE), "--round", str(substeps), "--num-envs",
                          str(num_envs), "--max-steps", str(max_steps)], check=True, capture_output=True, text=True, env=env).stdout
    return float(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", metavar="REV", help="also time the package built at this git revision")
    ap.add_argument("--num-envs", type=int, default=0, metavar="N",
                    help="time DriveVectorEnv(N) instead of one DriveEnv")
    ap.add_argument("--max-steps", type=int, default=1200, metavar="K",
                    help="episode length of the vector env (default 1200, the task's)")
    ap.add_argument("--round", type=int, metavar="SUBSTEPS", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.round is not None:
        print(one_round(args.round, args.num_envs, args.max_steps))
        return
    builds: dict[str, Path | None] = {"now": None}
    if args.before:
        builds = {f"before ({args.before})": build_before(args.before), **builds}
    what = (f"DriveVectorEnv({args.num_envs}, max_steps={args.max_steps})" if args.num_envs > 0
            else "one DriveEnv")
    steps = STEPS // 10 if args.num_envs > 0 else STEPS
    print(f"Python {sys.version.split()[0]}; {what}; {ROUNDS} rounds of {steps} env steps, "
          "each in a fresh process, medians [min-max]")
    for substeps in (1, 4):
        times: dict[str, list[float]] = {k: [] for k in builds}
        for _ in range(ROUNDS):
            for k, site in builds.items():
                times[k].append(child(substeps, args.num_envs, args.max_steps, site))
        for k, v in times.items():
            print(f"  substeps {substeps}, {k:<24} {statistics.median(v):7.1f} us per env step "
                  f"[{min(v):.1f}-{max(v):.1f}]")
        if len(times) == 2:
            before, now = times.values()
            ratio = statistics.median(b / n for b, n in zip(before, now))
            print(f"  substeps {substeps}, before / now, median of per-round ratios: {ratio:.2f}x")


if __name__ == "__main__":
    main()
