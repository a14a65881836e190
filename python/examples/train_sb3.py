#!/usr/bin/env python3
"""Train Stable-Baselines3's PPO on a sparring env (not run by the tests: it needs
`pip install stable-baselines3`, which brings PyTorch).

    pip install . stable-baselines3
    python python/examples/train_sb3.py Sparring/Hopper-v0 200000"""
import sys

import gymnasium
from stable_baselines3 import PPO

import sparring  # noqa: F401  (registers the Sparring/ ids)

env_id = sys.argv[1] if len(sys.argv) > 1 else "Sparring/Pendulum-v0"
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 100_000
env = gymnasium.make(env_id)
model = PPO("MlpPolicy", env, verbose=1, seed=1)
model.learn(total_timesteps=steps)
obs, _ = env.reset(seed=1)
total, done = 0.0, False
while not done:
    action, _ = model.predict(obs, deterministic=True)
    obs, reward, terminated, truncated, _ = env.step(action)
    total += reward
    done = terminated or truncated
print(f"{env_id}: deterministic return {total:.1f} after {steps} steps")
