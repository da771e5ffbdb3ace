"""Shared helpers of the Python package's tests (docs/python.md). The package must be installed
(scripts/test installs it into a fresh virtual environment); the `balloon` command the tests
compare against is $BALLOON_BIN, else build/release/app/balloon of this repository."""
import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENES = ROOT / "assets" / "scenes"
# Wall-clock fields of logs and summaries: the only ones two runs of the same episode may differ in.
TIMING = {"tick_ms", "tick_ms_median", "tick_ms_p99"}


def balloon_bin():
    path = Path(os.environ.get("BALLOON_BIN", ROOT / "build" / "release" / "app" / "balloon"))
    if not path.is_file():
        pytest.skip(f"{path}: no balloon command to compare with (set BALLOON_BIN)")
    return path


def run_balloon(*args):
    return subprocess.run([str(balloon_bin()), *map(str, args)], check=True, capture_output=True, text=True)


def log_lines(path):
    """The log's lines as dicts without the timing fields."""
    out = []
    for line in Path(path).read_text().splitlines():
        d = json.loads(line)
        for k in TIMING:
            d.pop(k, None)
        out.append(d)
    return out


@pytest.fixture
def balloon_log(tmp_path):
    """balloon_log(scene, seed, planner, *extra) -> the log of `balloon run`, as log_lines()."""
    def make(scene, seed, planner="ekf-pf", *extra):
        path = tmp_path / f"run-{scene}-{seed}-{planner}.jsonl"
        run_balloon("run", "--scene", SCENES / f"{scene}.yaml", "--seed", seed, "--planner", planner,
                    "--log", path, "--force", *extra)
        return log_lines(path)
    return make
