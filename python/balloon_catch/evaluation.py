"""evaluate(): `balloon eval` from Python (docs/evaluation.md), with the paper's planners or a
policy of one's own, returning the dict of `balloon eval --json`."""
import json as _json
import os

from . import _core
from .scenes import load_scene


def evaluate(policy, scene="paper", trials=100, seed=1, jobs=0, *, name=None, factory=False,
             settings=None, redraw=None, json=None):
    """Runs `trials` seeded trials (trial i on seed + i, the episode of `balloon run --seed`) and
    returns the `balloon eval --json` document as a dict (same keys, same statistics).

    policy: a planner's name ("ekf-pf"), a list of names and policies, or a callable obs -> action.
        A callable runs as the planner `name` (default: its __name__); with factory=True it is
        called as policy(trial, seed) once per trial to make that trial's policy.
    jobs: worker threads (0: all cores). The registry's planners run in C++ in parallel; a Python
        policy's episodes run on the workers too, its calls one at a time under the GIL.
    settings: the planners' setting overrides, {"solver.iterations": 7} (`--set`).
    redraw: (K, D): every trial as its seed has it up to tick K, then under draw D >= 1 of the
        world's noise, another future of the same past (`--redraw K:D`, docs/evaluation.md).
    json: also write the document there (atomically), for `balloon eval merge`, `--plot`, `--table`.
    Ctrl-C raises KeyboardInterrupt once the episodes in flight have stopped.
    """
    from . import _eval
    items = policy if isinstance(policy, (list, tuple)) else [policy]
    planners, policies = [], {}
    known = set(_core.planner_names())
    for item in items:
        if isinstance(item, str):
            if item not in known:
                raise ValueError(f"policy: unknown planner '{item}' (expected one of: {', '.join(sorted(known))})")
            planners.append(item)
        elif callable(item):
            label = name if name is not None and len(items) == 1 else getattr(item, "__name__", "policy")
            if label in known or label in policies:
                raise ValueError(f"policy name '{label}' is taken (pass name=...)")
            make = item if factory else (lambda trial, s, p=item: p)
            policies[label] = make
            planners.append(label)
        else:
            raise TypeError(f"policy: {item!r} is neither a planner's name nor callable")
    if not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials: {trials!r} (expected a whole number >= 1)")
    items_settings = [f"{k}={v}" for k, v in (settings or {}).items()]
    if redraw is not None:
        if (not isinstance(redraw, (tuple, list)) or len(redraw) != 2
                or not all(isinstance(v, int) and not isinstance(v, bool) for v in redraw)
                or redraw[0] < 0 or redraw[1] < 1):
            raise ValueError(f"redraw: {redraw!r} (expected (K, D), a tick K and a draw D >= 1)")
        redraw = (int(redraw[0]), int(redraw[1]))
    text = _eval.evaluate(load_scene(scene), planners, policies, trials, int(seed), int(jobs), items_settings,
                          redraw)
    if json is not None:
        path = os.fspath(json)
        tmp = f"{path}.partial-{os.getpid()}"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    return _json.loads(text)
