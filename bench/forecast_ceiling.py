#!/usr/bin/env python3
"""How well could any forecast at tick K predict the catch? A measurement, not a test
(docs/evaluation.md, "How predictable the outcome is").

  python3 bench/forecast_ceiling.py --scene assets/scenes/gusty.yaml --tick 40 --draws 12 \\
      --trials 2000 --seed 100001 --out recordings/ceiling-gusty-40

Runs `balloon eval` once with the seeds' own noise and once per draw D = 1..draws with
`--redraw K:D`: every trial's episode is the same up to tick K and has draws + 1 independent futures
after it. The share of futures caught, per trial, estimates q_i = P(catch | everything up to K),
which is what a perfect forecast at tick K would say. From the counts:

  bayes       E[q (1 - q)], the expected Brier score of that perfect forecast (unbiased per trial:
              k (n - k) / (n (n - 1)) for k catches of n futures)
  constant    p (1 - p), p the catch rate over all futures: the constant forecast's
  resolution  constant - bayes = Var(q): the most any forecast at K can gain over the constant
  forecast    the planner's p_catch at K (when K is a calibration tick: 0, T/2 or T - 10) scored
              against every future, and its excess over bayes, E[(p_catch - q)^2]

Standard errors are over trials (the trials are independent; a trial's futures are not): of a mean
of per-trial terms directly, of Var(q) by 400 bootstrap resamples of the trials. The JSON files go
to --out, which must not exist yet (nothing is overwritten).
"""
import argparse
import json
import math
import random
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run_eval(args, out_json, redraw):
    cmd = [args.balloon, "eval", "--scene", args.scene, "--planners", args.planner,
           "--trials", str(args.trials), "--seed", str(args.seed), "--jobs", str(args.jobs),
           "--json", str(out_json)]
    if redraw is not None:
        cmd += ["--redraw", f"{args.tick}:{redraw}"]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def mean_se(values):
    n = len(values)
    m = sum(values) / n
    var = sum((v - m) ** 2 for v in values) / (n - 1) if n > 1 else 0.0
    return m, math.sqrt(var / n)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--balloon", default=str(ROOT / "build/release/app/balloon"))
    ap.add_argument("--scene", required=True)
    ap.add_argument("--planner", default="ekf-pf")
    ap.add_argument("--tick", type=int, required=True, help="K: the futures part after tick K")
    ap.add_argument("--draws", type=int, default=12, help="redrawn futures per trial, besides the seed's own")
    ap.add_argument("--trials", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=0)
    ap.add_argument("--out", required=True, help="a new directory for the evaluations' JSON")
    ap.add_argument("--analyse", action="store_true", help="only read the JSON a run left in --out")
    args = ap.parse_args()
    if args.draws < 1:
        sys.exit("forecast_ceiling.py: --draws: expected 1 or more")
    out = Path(args.out)
    files = [out / "draw-0.json"] + [out / f"draw-{d}.json" for d in range(1, args.draws + 1)]
    if args.analyse:
        missing = [str(f) for f in files if not f.exists()]
        if missing:
            sys.exit(f"forecast_ceiling.py: --analyse: missing {', '.join(missing)}")
    else:
        if out.exists():
            sys.exit(f"forecast_ceiling.py: {out} exists; give a new directory (or --analyse to read it)")
        out.mkdir(parents=True)
        for d, f in enumerate(files):
            run_eval(args, f, None if d == 0 else d)
            print(f"future {d} of {args.draws}: {f}", file=sys.stderr)

    results = [json.load(open(f)) for f in files]
    ticks = results[0]["ticks"]
    names = {0: 0, ticks // 2: 1, max(ticks - 10, 0): 2}
    slot = names.get(args.tick)
    caught = {}
    forecast = {}
    for r in results:
        for t in r["trials_detail"]:
            caught.setdefault(t["trial"], []).append(1.0 if t["success"] else 0.0)
            if slot is not None and t["p_catch"] and t["p_catch"][slot] is not None:
                forecast[t["trial"]] = t["p_catch"][slot]
    n = len(files)
    trials = sorted(caught)
    k = [sum(caught[i]) for i in trials]
    p = sum(k) / (n * len(trials))
    bayes_i = [ki * (n - ki) / (n * (n - 1)) for ki in k]
    bayes, bayes_se = mean_se(bayes_i)
    constant = p * (1.0 - p)

    def resolution(sample):
        rate = sum(k[i] for i in sample) / (n * len(sample))
        return rate * (1.0 - rate) - sum(bayes_i[i] for i in sample) / len(sample)

    res = resolution(range(len(trials)))
    rng = random.Random(1)
    boot = [resolution([rng.randrange(len(trials)) for _ in trials]) for _ in range(400)]
    res_se = math.sqrt(sum((b - res) ** 2 for b in boot) / (len(boot) - 1))
    print(f"scene {results[0]['scene']}, planner {args.planner}, {len(trials)} trials from seed {args.seed}, "
          f"{n} futures each after tick {args.tick} (the seed's own and draws 1-{args.draws})")
    print(f"catch rate over all futures          {p:.4f}")
    print(f"constant forecast's Brier  p (1 - p) {constant:.5f}")
    print(f"a perfect forecast's Brier E[q(1-q)] {bayes:.5f} +- {bayes_se:.5f}")
    print(f"the most any forecast gains, Var(q)  {res:.5f} +- {res_se:.5f}")
    if len(forecast) == len(trials):
        brier_i = [sum((forecast[i] - y) ** 2 for y in caught[i]) / n for i in trials]
        brier, brier_se = mean_se(brier_i)
        excess, excess_se = mean_se([b - bi for b, bi in zip(brier_i, bayes_i)])
        print(f"{args.planner}'s p_catch at tick {args.tick}: Brier {brier:.5f} +- {brier_se:.5f} over all futures, "
              f"{excess:.5f} +- {excess_se:.5f} above the perfect forecast's")
    elif slot is None:
        print(f"(tick {args.tick} is no calibration tick: the eval JSON holds p_catch at 0, {ticks // 2} and "
              f"{max(ticks - 10, 0)})")


if __name__ == "__main__":
    main()
