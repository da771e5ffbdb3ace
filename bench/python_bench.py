#!/usr/bin/env python3
"""Benchmarks of the Python package (docs/python.md, docs/benchmarks.md): a measurement, not a test.

  python bench/python_bench.py [--balloon build/release/app/balloon] [--trials 40] [--json out.json]

Run with the interpreter of a virtual environment the package is installed in. Measures:
  step_rate        one BalloonCatchEnv stepped from Python with a random policy, steps/s (one core)
  vector_rate      VectorEnv of 64 environments on 2 threads, environment steps/s
  import_ms        `import balloon_catch` in a fresh interpreter (median of 7), and with numpy
  evaluate         evaluate("ekf-pf") against `balloon eval --planners ekf-pf`, same trials and jobs
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import balloon_catch

ROOT = Path(__file__).resolve().parents[1]


def rates(steps, wall0, cpu0):
    """Steps per wall second and per CPU second of this process (all its threads): on a shared
    machine the CPU rate leaves out the time other processes held the cores."""
    return {"wall": steps / (time.perf_counter() - wall0), "cpu": steps / (time.process_time() - cpu0)}


def step_rate(seconds=3.0):
    """Random actions drawn in blocks (a policy's cost is the caller's), the episode reset at T."""
    env = balloon_catch.BalloonCatchEnv("paper")
    rng = np.random.default_rng(0)
    low, high = env.action_space.low, env.action_space.high
    env.reset(seed=1)
    steps, t0, c0 = 0, time.perf_counter(), time.process_time()
    while time.perf_counter() - t0 < seconds:
        actions = rng.uniform(low, high, (1000, 4))
        for a in actions:
            if env.step(a)[2]:
                env.reset()
        steps += len(actions)
    return rates(steps, t0, c0)


def vector_rate(num_envs=64, threads=2, seconds=3.0):
    vec = balloon_catch.VectorEnv("paper", num_envs=num_envs, threads=threads)
    rng = np.random.default_rng(0)
    high = vec.single_action_space.high
    actions = rng.uniform(-high, high, (100, num_envs, 4))
    vec.reset(seed=1)
    steps, t0, c0 = 0, time.perf_counter(), time.process_time()
    while time.perf_counter() - t0 < seconds:
        for a in actions:
            vec.step(a)
        steps += len(actions) * num_envs
    return rates(steps, t0, c0)


def import_ms(code, runs=7):
    out = []
    for _ in range(runs):
        r = subprocess.run([sys.executable, "-c", f"import time; t = time.perf_counter(); {code}; "
                            "print(1000 * (time.perf_counter() - t))"], check=True, capture_output=True, text=True)
        out.append(float(r.stdout))
    return statistics.median(out)


def evaluate_vs_balloon(balloon, trials, jobs=2):
    scene = str(ROOT / "assets" / "scenes" / "paper.yaml")
    t0 = time.perf_counter()
    py = balloon_catch.evaluate("ekf-pf", scene, trials=trials, seed=1, jobs=jobs)
    py_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    subprocess.run([balloon, "eval", "--scene", scene, "--planners", "ekf-pf", "--trials", str(trials),
                    "--seed", "1", "--jobs", str(jobs), "--json", os.devnull, "--force"],
                   check=True, capture_output=True)
    cli_s = time.perf_counter() - t0
    return {"trials": trials, "jobs": jobs, "evaluate_s": py_s, "balloon_eval_s": cli_s,
            "ratio": py_s / cli_s, "success_rate": py["planners"]["ekf-pf"]["success_rate"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--balloon", default=str(ROOT / "build" / "release" / "app" / "balloon"))
    ap.add_argument("--trials", type=int, default=40)
    ap.add_argument("--json")
    a = ap.parse_args()
    r = {"load_average": os.getloadavg()[0]}
    r["step_rate"] = s = step_rate()
    print(f"one env, random policy:    {s['wall']:9.0f} steps/s ({s['cpu']:.0f} per CPU second)", flush=True)
    r["vector_rate"] = v = vector_rate()
    print(f"VectorEnv 64 on 2 threads: {v['wall']:9.0f} env steps/s ({v['cpu']:.0f} per CPU second, "
          f"x2 cores: {2 * v['cpu']:.0f})", flush=True)
    r["import_ms"] = import_ms("import balloon_catch")
    r["import_with_numpy_ms"] = import_ms("import balloon_catch, numpy")
    r["numpy_import_ms"] = import_ms("import numpy")
    print(f"import balloon_catch:      {r['import_ms']:9.1f} ms (with numpy {r['import_with_numpy_ms']:.1f} ms; "
          f"numpy alone {r['numpy_import_ms']:.1f} ms)", flush=True)
    if Path(a.balloon).is_file():
        r["evaluate"] = e = evaluate_vs_balloon(a.balloon, a.trials)
        print(f"evaluate ekf-pf {e['trials']} trials: {e['evaluate_s']:.2f} s, balloon eval {e['balloon_eval_s']:.2f} s "
              f"(ratio {e['ratio']:.3f})", flush=True)
    print(f"load average at the start: {r['load_average']:.2f}")
    if a.json:
        Path(a.json).write_text(json.dumps(r, indent=1) + "\n")


if __name__ == "__main__":
    main()
