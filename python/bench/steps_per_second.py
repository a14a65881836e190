#!/usr/bin/env python3
"""Env steps/s from Python: one Gymnasium env stepped by a Python loop, and the vector
env (N envs stepped in C++), with uniform random actions drawn ahead of time.
Compare with the C++ figure of `sparring-bench envsteps --env ENV --envs N`.

Usage: PYTHONPATH=build/python .venv/bin/python python/bench/steps_per_second.py [ENV] [N] [THREADS]"""
import statistics
import sys
import time

import gymnasium
import numpy as np

import sparring


def median_rate(step, steps, repeats=5):
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        done = step(steps)
        rates.append(done / (time.perf_counter() - t0))
    return statistics.median(rates)


def main():
    name = sys.argv[1] if len(sys.argv) > 1 else "hopper"
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 16
    threads = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    env_id = next(i for i, e in sparring.ENV_IDS.items() if e == name)
    rng = np.random.default_rng(1)

    env = gymnasium.make(env_id)
    env.reset(seed=1)
    actions = rng.uniform(-1, 1, (20000, env.action_space.shape[0]))

    def single(steps):
        for t in range(steps):
            _, _, terminated, truncated, _ = env.step(actions[t % len(actions)])
            if terminated or truncated:
                env.reset()
        return steps

    vec = gymnasium.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", threads=threads)
    vec.reset(seed=1)
    batches = rng.uniform(-1, 1, (200, n, vec.single_action_space.shape[0]))

    def vector(steps):
        calls = max(1, steps // n)
        for t in range(calls):
            vec.step(batches[t % len(batches)])
        return calls * n

    print(f"{name}: one env from Python {median_rate(single, 20000):.0f} steps/s; "
          f"vector env of {n} on {threads} threads {median_rate(vector, 20000):.0f} steps/s")


if __name__ == "__main__":
    main()
