#!/usr/bin/env python3
"""Issue 21's throughput ratio, measured side by side in one run: ekf-pf episodes per core-second of
`balloon eval --jobs 1` against the batched numpy peer (batched.py), both on paper.yaml.

The two run in turns (C++, numpy, C++, numpy, ...), each as a child process timed by the operating
system's accounting of its CPU time (user + sys), so a machine whose speed drifts or that other work
shares slows both alike; the ratio is taken round by round and its median printed.

    /usr/bin/python3 bench/numpy/ratio.py --balloon build/release/app/balloon [--rounds 3]

Development seeds by default (100001 on), never the evaluation seeds 1-500 of docs/results.md.
"""
import argparse
import os
import re
import resource
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def timed(cmd):
    """Runs cmd; returns (its stdout, CPU seconds user + sys of the child)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        sys.exit(f"ratio.py: {' '.join(cmd)} failed ({p.returncode}):\n{p.stdout}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return p.stdout, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--balloon", required=True, help="the balloon binary")
    ap.add_argument("--scene", default="assets/scenes/paper.yaml")
    ap.add_argument("--seed", type=int, default=100001, help="first trial seed of both")
    ap.add_argument("--trials", type=int, default=200, help="C++ episodes a round")
    ap.add_argument("--episodes", type=int, default=40, help="numpy episodes a round (one batch of 40)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="a planner setting for the C++ run (balloon eval --set), e.g. to time the release's "
                         "defaults against another; repeatable")
    args = ap.parse_args()
    cpp_cmd = [args.balloon, "eval", "--scene", args.scene, "--planners", "ekf-pf", "--trials", str(args.trials),
               "--seed", str(args.seed), "--jobs", "1"]
    for s in args.set:
        cpp_cmd += ["--set", s]
    np_cmd = [sys.executable, os.path.join(HERE, "batched.py"), "--scene", args.scene, "--episodes",
              str(args.episodes), "--seed", str(args.seed)]
    print("C++:  ", " ".join(cpp_cmd))
    print("numpy:", " ".join(np_cmd))
    cpp_rates, np_rates, ratios = [], [], []
    for r in range(args.rounds):
        out, cpu = timed(cpp_cmd)
        m = re.search(r"^ekf-pf\s+\d+ .*? (\d+\.\d)%", out, re.M)
        cpp = args.trials / cpu
        out_np, cpu_np = timed(np_cmd)
        m_np = re.search(r"success rate (\d+)/(\d+)", out_np)
        py = args.episodes / cpu_np
        cpp_rates.append(cpp)
        np_rates.append(py)
        ratios.append(cpp / py)
        print(f"round {r + 1}: C++ {cpp:.1f} episodes per CPU second ({cpu:.2f} CPU-s"
              f"{', success ' + m.group(1) + '%' if m else ''}), numpy {py:.2f} ({cpu_np:.2f} CPU-s"
              f"{', caught ' + m_np.group(1) + '/' + m_np.group(2) if m_np else ''}): {cpp / py:.1f}x", flush=True)
    print(f"median: C++ {statistics.median(cpp_rates):.1f}, numpy {statistics.median(np_rates):.2f} episodes per "
          f"CPU second; ratio {statistics.median(ratios):.1f}x (round by round {min(ratios):.1f}-{max(ratios):.1f}x)")


if __name__ == "__main__":
    main()
