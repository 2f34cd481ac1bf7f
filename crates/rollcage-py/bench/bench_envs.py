"""`make bench-python`: env-steps per second of the Drive task, three ways.

One env-step = 1/60 s of simulated time (``substeps`` physics steps). Compared:
1. ``DriveVectorEnv`` with 1024 copies: one native call per step for all copies
   (threads = all cores), plus the vectorised numpy observation/reward code; with
   ``copy=True`` (the default: new arrays returned) and ``copy=False`` (its buffers);
   and the same with the physics call replaced by a no-op, which times the Python and
   binding side alone (reads, observation, reward, flags, infos; CPU time of the process);
2. the same 1024 copies as 1024 ``DriveEnv`` stepped in a Python loop (what
   ``SyncVectorEnv`` does), to show the per-call overhead;
3. the binding floor: ``Batch.set_controls`` + ``Batch.step`` + the five state reads
   the env does, from Python, no env code.
The Rust floor without Python is ``cargo run --release -p rollcage-py --example
bench_batch`` (run first by ``make bench-python``).

Medians over several runs; the machine is shared, so the numbers are noisy.
"""

from __future__ import annotations

import os
import platform
import statistics
import subprocess
import sys
import time

import numpy as np

import rollcage
from rollcage.envs import DriveEnv, DriveTask, DriveVectorEnv

N = 1024
RUNS = 5


def rate(fn, steps_per_call: int, calls: int, clock=time.perf_counter) -> float:
    t = clock()
    for _ in range(calls):
        fn()
    return steps_per_call * calls / (clock() - t)


def summary(label: str, rates: list[float]) -> str:
    return f"  {label:<58} {statistics.median(rates) / 1e6:7.3f} M env-steps/s  [min {min(rates) / 1e6:.3f}, max {max(rates) / 1e6:.3f}]"


class _NoPhysics:
    """A Batch whose ``step`` does nothing (everything else passes through)."""

    def __init__(self, batch):
        self._batch = batch

    def step(self, *args, **kwargs):
        pass

    def __getattr__(self, name):
        return getattr(self._batch, name)


def bench_vector(substeps: int, frames: int = 300, copy: bool = True, physics: bool = True) -> list[float]:
    env = DriveVectorEnv(N, threads=0, substeps=substeps, copy=copy)
    if not physics:
        env.task.batch = _NoPhysics(env.task.batch)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform([0, 0, -1], [1, 0.2, 1], size=(frames, N, 3)).astype(np.float32)
    out = []
    for _ in range(RUNS):  # each run from the same fresh spawns (not timed)
        env.reset(seed=0)
        it = iter(actions)
        # Without physics all the work is on this thread: its CPU time is steadier than
        # wall time on a shared machine.
        clock = time.perf_counter if physics else time.process_time
        out.append(rate(lambda: env.step(next(it)), N, frames, clock))
    return out


def bench_single_loop(frames: int = 20) -> list[float]:
    envs = [DriveEnv() for _ in range(N)]
    for i, e in enumerate(envs):
        e.reset(seed=i)
    rng = np.random.default_rng(0)
    actions = rng.uniform([0, 0, -1], [1, 0.2, 1], size=(N, 3)).astype(np.float32)

    def frame():
        for e, a in zip(envs, actions):
            _, _, term, trunc, _ = e.step(a)
            if term or trunc:
                e.reset()

    return [rate(frame, N, frames) for _ in range(3)]


def bench_binding_floor(substeps: int, frames: int = 300) -> list[float]:
    task = DriveTask(N, threads=0, substeps=substeps)
    b = task.batch
    rng = np.random.default_rng(0)
    actions = rng.uniform([0, 0, -1], [1, 0.2, 1], size=(frames, N, 3))
    out = []
    for _ in range(RUNS):  # the vector env's fresh spawns, same seeds (not timed)
        task.reset_rows(np.arange(N), [np.random.default_rng(s) for s in range(N)])
        it = iter(actions)

        def frame():
            b.set_controls(next(it))
            b.step(substeps)
            task.read()

        out.append(rate(frame, N, frames))
    return out


def main() -> None:
    cores = os.cpu_count()
    print(f"rollcage {rollcage.__version__}, Python {platform.python_version()}, numpy {np.__version__}, {cores} cores")
    try:
        print(subprocess.run(["sh", "-c", "lscpu | head -n 15"], capture_output=True, text=True).stdout.rstrip())
    except OSError:
        pass
    print(f"load average at start: {os.getloadavg()}")
    print(f"Drive task, N = {N}, one env-step = 1/60 s; medians of {RUNS} runs (3 for the loop)")
    for substeps in (1, 4):
        print(f"substeps {substeps} (physics dt 1/{60 * substeps} s):")
        print(summary("DriveVectorEnv(1024), one native call per step", bench_vector(substeps)))
        print(summary("DriveVectorEnv(1024, copy=False)", bench_vector(substeps, copy=False)))
        if substeps == 1:
            print(summary("DriveVectorEnv(1024) Python side alone (no physics; CPU time)", bench_vector(1, physics=False)))
        print(summary("Batch from Python: set_controls + step + 5 reads", bench_binding_floor(substeps)))
    print("substeps 1:")
    print(summary("1024 x DriveEnv stepped in a Python loop", bench_single_loop()))
    print(f"load average at end: {os.getloadavg()}")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
