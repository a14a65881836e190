#!/usr/bin/env python3
"""Baseline for `sparring-bench overhead --pycma`: pycma's time per generation
excluding the objective (ask + tell on the sphere), printed as JSON lines.
Needs the PyPI package `cma` (pip install cma)."""
import json
import sys
import time
import warnings

warnings.filterwarnings("ignore")
import cma  # noqa: E402


def per_generation(n, generations, repeats):
    times = []
    for rep in range(repeats):
        es = cma.CMAEvolutionStrategy([1.0] * n, 0.5, {"seed": rep + 1, "verbose": -9, "tolfun": 0, "tolx": 0})
        spent = 0.0
        for _ in range(generations):
            t0 = time.perf_counter()
            xs = es.ask()
            spent += time.perf_counter() - t0
            fs = [float(sum(v * v for v in x)) for x in xs]
            t0 = time.perf_counter()
            es.tell(xs, fs)
            spent += time.perf_counter() - t0
        times.append(spent / generations)
    times.sort()
    return times[len(times) // 2]


if __name__ == "__main__":
    for arg in sys.argv[1:]:
        n, gens, reps = (int(v) for v in arg.split(":"))
        print(json.dumps({"n": n, "us_per_generation": 1e6 * per_generation(n, gens, reps), "version": cma.__version__}))
        sys.stdout.flush()
