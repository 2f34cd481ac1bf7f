"""A short PPO run on Drive-v0 with Stable-Baselines3 (optional, not part of make test).

    .venv/bin/pip install stable-baselines3
    .venv/bin/python examples/python/train_ppo.py [timesteps]

Stable-Baselines3 wants its own VecEnv, so this uses SB3's DummyVecEnv over DriveEnv
copies; for throughput at scale, adapt a gymnasium-vector-native trainer (CleanRL-style)
to rollcage.envs.DriveVectorEnv.
"""

import sys

import gymnasium as gym

import rollcage  # noqa: F401  (registers rollcage/Drive-v0)


def main() -> None:
    try:
        from stable_baselines3 import PPO
        from stable_baselines3.common.env_util import make_vec_env
    except ImportError:
        print("stable-baselines3 is not installed: pip install stable-baselines3")
        return
    timesteps = int(sys.argv[1]) if len(sys.argv) > 1 else 50_000
    venv = make_vec_env(lambda: gym.make("rollcage/Drive-v0"), n_envs=8, seed=0)
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=512, verbose=1, seed=0)
    model.learn(total_timesteps=timesteps)
    env = gym.make("rollcage/Drive-v0")
    obs, _ = env.reset(seed=123)
    total, done = 0.0, False
    while not done:
        action, _ = model.predict(obs, deterministic=True)
        obs, r, term, trunc, info = env.step(action)
        total += float(r)
        done = term or trunc
    print(f"evaluation return {total:.1f}, waypoints reached {info['waypoints_reached']}")


if __name__ == "__main__":
    main()
