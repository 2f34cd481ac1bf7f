"""A random-policy rollout of 1024 Drive-v0 copies in the native vector env.

    .venv/bin/python examples/python/random_rollout.py
"""

import time

import gymnasium as gym
import numpy as np

import rollcage  # noqa: F401  (registers rollcage/Drive-v0)


def main(num_envs: int = 1024, steps: int = 1500) -> None:
    envs = gym.make_vec("rollcage/Drive-v0", num_envs=num_envs, vectorization_mode="vector_entry_point")
    envs.action_space.seed(0)
    obs, info = envs.reset(seed=0)
    returns = np.zeros(num_envs)
    finished, rolled = [], 0
    start = time.perf_counter()
    for _ in range(steps):
        obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
        returns += reward
        done = terminated | truncated
        finished.extend(returns[done])
        rolled += int((terminated & (reward < -10)).sum())
        returns[done] = 0.0
    elapsed = time.perf_counter() - start
    print(f"{num_envs * steps} env-steps in {elapsed:.2f} s ({num_envs * steps / elapsed / 1e6:.2f} M/s)")
    print(f"episodes finished: {len(finished)}, rolled over or left the map: {rolled}")
    if finished:
        print(f"mean return of finished episodes: {np.mean(finished):.2f}")
    envs.close()


if __name__ == "__main__":
    main()
