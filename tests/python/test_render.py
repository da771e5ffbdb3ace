"""Recording: render() draws the C++ renderer's frames, and log=/video= write what `balloon run`
writes."""
import json
import shutil
import struct
import subprocess
import zlib

import numpy as np
import pytest

import balloon_catch
from conftest import SCENES, log_lines, run_balloon


def read_png(path):
    """An 8-bit RGB, non-interlaced PNG (what OpenCV writes) decoded by hand: H x W x 3 uint8."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert (depth, colour, interlace) == (8, 2, 0)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(height, 1 + 3 * width)
    out = np.zeros((height, 3 * width), dtype=np.int32)
    prev = np.zeros(3 * width, dtype=np.int32)
    for y in range(height):
        f, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        cur = np.zeros(3 * width, dtype=np.int32)
        for x in range(3 * width):
            a = cur[x - 3] if x >= 3 else 0
            b = prev[x]
            c = prev[x - 3] if x >= 3 else 0
            if f == 0:
                p = 0
            elif f == 1:
                p = a
            elif f == 2:
                p = b
            elif f == 3:
                p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            cur[x] = (line[x] + p) & 0xFF
        out[y], prev = cur, cur
    return out.reshape(height, width, 3).astype(np.uint8)


def test_frames_are_the_renderers_frames_of_balloon_run(tmp_path):
    """The frames of ticks 40 and T of `balloon run --png` (the planner having acted for tick 40)."""
    run_balloon("run", "--scene", SCENES / "paper.yaml", "--seed", 7, "--planner", "ekf-pf",
                "--png", tmp_path / "png", "--png-every", 40)
    env = balloon_catch.BalloonCatchEnv("paper", render_mode="rgb_array")
    planner = balloon_catch.Planner("ekf-pf", env)
    obs, info = env.reset(seed=7)
    frames = {}
    terminated = False
    while not terminated:
        action = planner.act(obs)
        if info["tick"] == 40:
            frames[40] = env.render()
        obs, reward, terminated, truncated, info = env.step(action)
    frames[80] = env.render()
    for tick, frame in frames.items():
        expected = read_png(tmp_path / "png" / f"tick-{tick:04d}.png")
        assert frame.shape == expected.shape == (800, 800, 3)
        if tick < 80:
            # The HUD's second line (baseline at row 42) prints the tick's wall-clock planning time,
            # which no two runs share: those rows are left out, every other pixel must match.
            differ = np.argwhere(np.any(frame != expected, axis=2))
            assert differ.size == 0 or (differ[:, 0].min() >= 26 and differ[:, 0].max() <= 48), differ[:5]
            frame, expected = np.delete(frame, np.s_[26:49], 0), np.delete(expected, np.s_[26:49], 0)
        assert np.array_equal(frame, expected), f"tick {tick}: {np.sum(frame != expected)} values differ"


def test_render_without_a_mode_is_none_and_before_reset_an_error():
    assert balloon_catch.BalloonCatchEnv("paper").render() is None
    with pytest.raises(balloon_catch.ResetNeeded):
        balloon_catch.BalloonCatchEnv("paper", render_mode="rgb_array").render()


@pytest.mark.skipif(shutil.which("ffprobe") is None, reason="needs ffprobe (ffmpeg)")
def test_video_and_log_are_written_per_episode_and_replay_reads_the_log(tmp_path):
    scene = tmp_path / "short.yaml"  # 2 s: T = 20 ticks
    scene.write_text((SCENES / "paper.yaml").read_text().replace("duration: 8.0", "duration: 2.0"))
    env = balloon_catch.BalloonCatchEnv(str(scene), video=str(tmp_path / "ep{episode}.mp4"),
                                        log=str(tmp_path / "ep{episode}-{seed}.jsonl"))
    for seed in (3, 4):
        env.reset(seed=seed)
        for _ in range(20):
            env.step(np.zeros(4))
    env.close()
    for i, seed in enumerate((3, 4)):
        frames = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                                 "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0",
                                 str(tmp_path / f"ep{i}.mp4")], check=True, capture_output=True, text=True)
        # 3 sub-frames per tick of 0.1 s for 30 frames/s, and the final frame: 20 * 3 + 1.
        assert int(frames.stdout) == 61
        log = log_lines(tmp_path / f"ep{i}-{seed}.jsonl")
        assert log[0]["seed"] == seed and log[0]["planner"]["name"] == "policy"
        assert [d["tick"] for d in log if d["type"] == "tick"] == list(range(21))
        assert log[-1]["type"] == "summary" and log[-1]["interrupted"] is False
    out = run_balloon("replay", tmp_path / "ep0-3.jsonl", "--png", tmp_path / "png")
    assert "seed=3" in out.stdout


def test_an_episode_cut_short_ends_its_log_as_interrupted(tmp_path):
    env = balloon_catch.BalloonCatchEnv("paper", log=str(tmp_path / "cut.jsonl"))
    env.reset(seed=1)
    for _ in range(10):
        env.step(np.zeros(4))
    env.close()
    log = log_lines(tmp_path / "cut.jsonl")
    assert [d["tick"] for d in log if d["type"] == "tick"] == list(range(11))
    assert log[-1]["interrupted"] is True and log[-1]["ticks"] == 10


def _human(env_vars, wrapper=()):
    import os
    import sys
    code = ("import numpy as np, balloon_catch\n"
            "env = balloon_catch.BalloonCatchEnv('paper', render_mode='human')\n"
            "try:\n"
            "    env.reset(seed=1)\n"
            "    env.step(np.zeros(4))\n"
            "    print('shown')\n"
            "except RuntimeError as e:\n"
            "    print('RuntimeError', e)\n")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM")}
    env.update(env_vars)
    return subprocess.run([*wrapper, sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          timeout=120).stdout


def test_human_mode_without_a_display_is_a_runtime_error_not_a_crash():
    assert _human({}).startswith("RuntimeError render_mode='human': no display")


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="needs xvfb-run")
def test_human_mode_shows_the_frames_in_a_window():
    assert _human({}, ("xvfb-run", "-a")).strip() == "shown"
