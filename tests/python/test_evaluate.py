"""evaluate(): balloon eval's runner from Python, for the registry's planners and Python policies."""
import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import balloon_catch
from conftest import SCENES, run_balloon

# Fields that measure time, or name the machine's run: cmp.sh's list.
TIMED = ("ms", "time", "seconds", "elapsed", "date", "version", "command", "host", "per_second", "jobs")


def untimed(d):
    if isinstance(d, dict):
        return {k: untimed(v) for k, v in d.items() if not any(t in k for t in TIMED)}
    if isinstance(d, list):
        return [untimed(v) for v in d]
    return d


def test_a_planner_evaluates_to_the_document_of_balloon_eval(tmp_path):
    path = tmp_path / "eval.json"
    run_balloon("eval", "--scene", SCENES / "paper.yaml", "--planners", "naive,ekf-pf", "--trials", 4,
                "--seed", 3, "--jobs", 2, "--json", path)
    expected = json.loads(path.read_text())
    got = balloon_catch.evaluate(["naive", "ekf-pf"], str(SCENES / "paper.yaml"), trials=4, seed=3, jobs=2)
    assert list(got) == list(expected)
    assert untimed(got) == untimed(expected)


def zero_policy(obs):
    return np.zeros(4)


def test_redrawn_futures_evaluate_as_balloon_eval_redraw_and_keep_each_trials_past(tmp_path):
    path = tmp_path / "redrawn.json"
    run_balloon("eval", "--scene", SCENES / "gusty.yaml", "--planners", "ekf-pf", "--trials", 3,
                "--seed", 5, "--jobs", 2, "--redraw", "40:2", "--json", path)
    expected = json.loads(path.read_text())
    got = balloon_catch.evaluate("ekf-pf", str(SCENES / "gusty.yaml"), trials=3, seed=5, jobs=2, redraw=(40, 2))
    assert got["redraw"] == {"tick": 40, "draw": 2}
    assert untimed(got) == untimed(expected)
    own = balloon_catch.evaluate("ekf-pf", str(SCENES / "gusty.yaml"), trials=3, seed=5, jobs=2)
    assert "redraw" not in own
    for a, b in zip(own["trials_detail"], got["trials_detail"]):
        assert a["p_catch"][:2] == b["p_catch"][:2]  # ticks 0 and 40: the same past
        assert a["eps"] != b["eps"]                   # another future
    # A policy of Python's meets the same redrawn world: standing still, it sees the balloon go elsewhere.
    still = balloon_catch.evaluate(zero_policy, "gusty", trials=2, seed=5, redraw=(10, 1))
    plain = balloon_catch.evaluate(zero_policy, "gusty", trials=2, seed=5)
    assert [t["eps"] for t in still["trials_detail"]] != [t["eps"] for t in plain["trials_detail"]]


@pytest.mark.parametrize("redraw, needle", [((80, 1), "tick 80 is not within the scene's ticks 0..79"),
                                            ((40, 0), "a draw D >= 1"), ((40,), "expected (K, D)")])
def test_a_bad_redraw_is_refused_naming_what_was_expected(redraw, needle):
    with pytest.raises(ValueError, match=re.escape(needle)):
        balloon_catch.evaluate("naive", "paper", trials=1, redraw=redraw)


def test_a_python_policy_runs_the_episodes_of_the_environment():
    got = balloon_catch.evaluate(zero_policy, "paper", trials=3, seed=20, jobs=2)
    assert got["planner_order"] == ["zero_policy"]
    env = balloon_catch.BalloonCatchEnv("paper")
    trials = got["trials_detail"]
    assert [t["trial"] for t in trials] == [0, 1, 2]
    for i, trial in enumerate(trials):
        env.reset(seed=20 + i)
        for _ in range(80):
            obs, r, terminated, truncated, info = env.step(np.zeros(4))
        assert trial["seed"] == 20 + i and trial["planner"] == "zero_policy"
        assert trial["eps"] == info["epsilon"]
        assert trial["success"] == info["success"]
    successes = sum(t["success"] for t in trials)
    assert got["planners"]["zero_policy"]["successes"] == successes


def test_results_do_not_depend_on_jobs_and_factories_make_one_policy_per_trial():
    made = []

    def factory(trial, seed):
        made.append((trial, seed))
        return lambda obs: np.array([0.1 * trial, 0.0, 0.0, 0.0])

    one = balloon_catch.evaluate(factory, "paper", trials=4, seed=8, jobs=1, name="mine", factory=True)
    two = balloon_catch.evaluate(factory, "paper", trials=4, seed=8, jobs=2, name="mine", factory=True)
    assert untimed(one) == untimed(two)
    # Once per trial and evaluation: trial i on seed 8 + i.
    assert sorted(made) == sorted([(i, 8 + i) for i in range(4)] * 2)


def test_the_written_json_is_read_by_balloon_eval_merge(tmp_path):
    path = tmp_path / "py.json"
    balloon_catch.evaluate(["naive", zero_policy], "paper", trials=2, seed=1, json=path)
    merged = tmp_path / "merged.json"
    run_balloon("eval", "merge", path, "--json", merged)
    assert json.loads(merged.read_text())["planner_order"] == ["naive", "zero_policy"]


def test_policy_errors_are_python_errors():
    with pytest.raises(ValueError, match="unknown planner 'ekf-p'"):
        balloon_catch.evaluate("ekf-p", "paper", trials=1)

    def bad(obs):
        return np.array([np.nan, 0, 0, 0])

    with pytest.raises(ValueError, match=r"action\[0\] is nan"):
        balloon_catch.evaluate(bad, "paper", trials=2)

    def raises(obs):
        raise ZeroDivisionError("mine")

    with pytest.raises(ZeroDivisionError, match="mine"):
        balloon_catch.evaluate(raises, "paper", trials=2)


@pytest.mark.parametrize("policy", ["'ekf-pf'", "lambda obs: [0.0, 0.0, 0.0, 0.0]"])
def test_ctrl_c_raises_keyboard_interrupt_promptly(policy):
    # The child takes Ctrl-C as an interactive Python does, even when this suite runs as a
    # background job (whose children start with SIGINT ignored).
    code = ("import signal, sys, balloon_catch\n"
            "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
            "print('started', flush=True)\n"
            "try:\n"
            f"    balloon_catch.evaluate({policy}, 'paper', trials=100000, seed=1, jobs=2)\n"
            "except KeyboardInterrupt:\n"
            "    print('KeyboardInterrupt', flush=True)\n")
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.5)
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    try:
        out, _ = p.communicate(timeout=30)
    finally:
        p.kill()
    assert out.strip() == "KeyboardInterrupt"
    # The episodes in flight finish or stop first: well under a second each.
    assert time.monotonic() - t0 < 3.0
