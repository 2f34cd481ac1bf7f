"""`make bench-python`: env-steps per second of the Drive task, three ways.

One env-step = 1/60 s of simulated time (``substeps`` physics steps). Compared:
1. ``DriveVectorEnv`` with 1024 copies: one native call per step for all copies
   (threads = all cores, and once on one thread for the scaling), plus the vectorised
   numpy observation/reward code; with
   ``copy=True`` (the default: new arrays returned) and ``copy=False`` (its buffers);
   and the same with no physics step in its native call, which times the Python and
   binding side alone (reads, observation, reward, flags, infos; wall time);
2. the same 1024 copies as 1024 ``DriveEnv`` stepped in a Python loop (what
   ``SyncVectorEnv`` does), to show the per-call overhead;
3. the binding floor: ``Batch.set_controls`` + ``Batch.step`` + the one state read
   (``Batch.read_fields``) the env does, from Python, no env code; and the same without
   the read: the physics and its controls.
Configurations 1 and 3 run interleaved (each once per round), so their ratio is
measured under the same machine conditions; the machine is shared and noisy, so read
the ratios rather than the absolute rates across separate runs.
The Rust floor without Python is ``cargo run --release -p rollcage-py --example
bench_batch`` (run first by ``make bench-python``).

Medians over several runs.
"""

from __future__ import annotations

import os
import platform
import statistics
import subprocess
import sys
import time
from typing import Any

import numpy as np

import rollcage
from rollcage.envs import DriveEnv, DriveTask, DriveVectorEnv

N = 1024
RUNS = 7


def rate(fn, steps_per_call: int, calls: int, clock=time.perf_counter) -> float:
    t = clock()
    for _ in range(calls):
        fn()
    return steps_per_call * calls / (clock() - t)


def summary(label: str, rates: list[float]) -> str:
    return f"  {label:<58} {statistics.median(rates) / 1e6:7.3f} M env-steps/s  [min {min(rates) / 1e6:.3f}, max {max(rates) / 1e6:.3f}]"


class _Vector:
    """DriveVectorEnv(N): ``prepare`` resets it to the same seeded spawns (not timed)."""

    def __init__(self, substeps: int, frames: int, copy: bool = True, physics: bool = True,
                 threads: int = 0) -> None:
        self.env = DriveVectorEnv(N, threads=threads, substeps=substeps, copy=copy)
        if not physics:
            # Every step of the env as it is, with zero physics steps in its one native
            # call.
            self.env.task.substeps = 0
        # Wall time either way: the state read, the bookkeeping and the observation run
        # on the batch's threads, whose idle polling a CPU-time clock would count.
        self.clock = time.perf_counter
        rng = np.random.default_rng(0)
        self.actions = rng.uniform([0, 0, -1], [1, 0.2, 1], size=(frames, N, 3)).astype(np.float32)

    def prepare(self) -> None:
        self.env.reset(seed=0)
        self.it = iter(self.actions)

    def frame(self) -> None:
        self.env.step(next(self.it))


class _Floor:
    """The batch from Python without the env: ``set_controls`` + ``step`` + the one state
    read the env makes (``read``), or without the read (``physics_only``)."""

    def __init__(self, substeps: int, frames: int, physics_only: bool = False) -> None:
        self.task = DriveTask(N, threads=0, substeps=substeps)
        self.substeps, self.physics_only = substeps, physics_only
        self.clock = time.perf_counter
        rng = np.random.default_rng(0)
        self.actions = rng.uniform([0, 0, -1], [1, 0.2, 1], size=(frames, N, 3))

    def prepare(self) -> None:  # the vector env's fresh spawns, same seeds
        self.task.reset_rows(np.arange(N), [np.random.default_rng(s) for s in range(N)])
        self.it = iter(self.actions)

    def frame(self) -> None:
        b = self.task.batch
        b.set_controls(next(self.it))
        b.step(self.substeps)
        if not self.physics_only:
            self.task.read()


def bench_interleaved(substeps: int, frames: int = 300) -> dict[str, list[float]]:
    """Every configuration once per round, RUNS rounds, so all of them see the same
    machine conditions; returns the rates per configuration, in round order."""
    configs: dict[str, Any] = {
        "DriveVectorEnv(1024), one native call per step": _Vector(substeps, frames),
        "DriveVectorEnv(1024, copy=False)": _Vector(substeps, frames, copy=False),
        "DriveVectorEnv(1024, copy=False), one thread": _Vector(substeps, frames, copy=False, threads=1),
        "Batch from Python: set_controls + step + one read": _Floor(substeps, frames),
        "Batch.set_controls + step (the physics, two native calls)": _Floor(substeps, frames, physics_only=True),
    }
    if substeps == 1:
        configs["DriveVectorEnv(1024) Python side alone (no physics; wall time)"] = _Vector(
            1, frames, physics=False
        )
    rates: dict[str, list[float]] = {k: [] for k in configs}
    for _ in range(RUNS):
        for label, c in configs.items():
            c.prepare()
            rates[label].append(rate(c.frame, N, frames, c.clock))
    return rates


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
        print(f"substeps {substeps} (physics dt 1/{60 * substeps} s), {RUNS} interleaved rounds:")
        rates = bench_interleaved(substeps)
        for label, r in rates.items():
            print(summary(label, r))
        # Per round: the env's rate over the physics call's alone, same machine state.
        env, phys = rates["DriveVectorEnv(1024, copy=False)"], rates["Batch.set_controls + step (the physics, two native calls)"]
        share = statistics.median(e / p for e, p in zip(env, phys))
        print(f"  vector env (copy=False) / physics alone, median of per-round ratios: {share:.2f}")
        one = rates["DriveVectorEnv(1024, copy=False), one thread"]
        scaling = statistics.median(e / o for e, o in zip(env, one))
        print(f"  vector env (copy=False), all cores / one thread, median of per-round ratios: {scaling:.2f}")
    print("substeps 1:")
    print(summary("1024 x DriveEnv stepped in a Python loop", bench_single_loop()))
    print(f"load average at end: {os.getloadavg()}")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
