"""BalloonCatchEnv: Gymnasium's API, the observation and reward as documented, and seeds that mean
what they mean for `balloon run`."""
import math

import numpy as np
import pytest

import balloon_catch
from conftest import SCENES


def end_effector(x, links=(0.5, 0.5)):
    """FK_E of the holonomic robot by hand: base + l1 (cos t1, sin t1) + l2 (cos(t1+t2), sin(t1+t2))."""
    t1, t2 = x[2], x[2] + x[3]
    return np.array([x[0] + links[0] * math.cos(t1) + links[1] * math.cos(t2),
                     x[1] + links[0] * math.sin(t1) + links[1] * math.sin(t2)])


def test_spaces_and_metadata_follow_the_scene():
    env = balloon_catch.BalloonCatchEnv("paper")
    assert env.observation_space.shape == (14,)
    assert env.observation_space.dtype == np.float64
    # paper.yaml: max_base_accel 2 m/s^2, max_joint_accel 6 rad/s^2.
    np.testing.assert_array_equal(env.action_space.high, [2.0, 2.0, 6.0, 6.0])
    np.testing.assert_array_equal(env.action_space.low, [-2.0, -2.0, -6.0, -6.0])
    assert env.metadata["render_modes"] == ["rgb_array", "human"]
    assert env.metadata["render_fps"] == pytest.approx(10.0)  # dt = 0.1 s
    diff = balloon_catch.BalloonCatchEnv("paper-differential")
    assert diff.observation_space.shape == (15,)  # the differential base's 9 states


def test_reset_starts_the_episode_of_balloon_run_with_that_seed(balloon_log):
    """Stepping the logged commands of `balloon run --seed 5` reproduces its every tick: the start,
    the observation noise, the told phi and the balloon's path are the same bits."""
    log = balloon_log("paper", 5, "ekf")
    header, ticks = log[0], [d for d in log if d["type"] == "tick"]
    env = balloon_catch.BalloonCatchEnv("paper")
    obs, info = env.reset(seed=5)
    lay = env.layout
    for rec in ticks[:-1]:
        assert info["tick"] == rec["tick"]
        np.testing.assert_array_equal(obs[lay["robot"]], rec["robot"])
        np.testing.assert_array_equal(obs[lay["observation"]], rec["observation"])
        assert obs[lay["phi_told"]] == header["phi_told"]
        assert obs[lay["time_left"]] == pytest.approx((80 - rec["tick"]) * 0.1, abs=1e-12)
        np.testing.assert_array_equal(info["balloon"], rec["balloon"])
        assert info["epsilon"] == rec["distance"]
        obs, reward, terminated, truncated, info = env.step(np.array(rec["control"]))
    final = ticks[-1]
    assert terminated and not truncated and info["tick"] == 80
    np.testing.assert_array_equal(info["balloon"], final["balloon"])
    assert info["success"] == log[-1]["success"]


def test_info_and_sparse_reward_are_the_papers_rule():
    env = balloon_catch.BalloonCatchEnv("paper")
    obs, info = env.reset(seed=3)
    assert set(info) >= {"balloon", "epsilon", "success", "caught", "tick"}
    total, caught_before, rewards = 0.0, False, []
    terminated = False
    rng = np.random.default_rng(0)
    while not terminated:
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 4))
        rewards.append(reward)
        # epsilon is the distance from FK_E(x) to the balloon's centre.
        d = np.linalg.norm(end_effector(obs[:8]) - info["balloon"][:2])
        assert info["epsilon"] == pytest.approx(d, abs=1e-6)
        assert info["caught"] >= caught_before  # once caught, always caught
        caught_before = info["caught"]
        if not terminated:
            assert reward == 0.0 and info["success"] is False
    assert info["success"] == (info["epsilon"] <= 0.3)
    assert rewards[-1] == (1.0 if info["success"] else 0.0)
    assert len(rewards) == 80


def test_dense_reward_adds_minus_distance_times_dt():
    env = balloon_catch.BalloonCatchEnv("paper", reward="dense")
    env.reset(seed=2)
    terminated = False
    while not terminated:
        obs, reward, terminated, truncated, info = env.step(np.zeros(4))
        expected = -0.1 * info["epsilon"] + (1.0 if terminated and info["epsilon"] <= 0.3 else 0.0)
        assert reward == pytest.approx(expected, abs=1e-12)


def test_commands_outside_the_box_are_clamped_to_it(balloon_log):
    env = balloon_catch.BalloonCatchEnv("paper")
    env.reset(seed=4)
    a, _, _, _, _ = env.step(np.array([50.0, -50.0, 60.0, -60.0]))
    env.reset(seed=4)
    b, _, _, _, _ = env.step(np.array([2.0, -2.0, 6.0, -6.0]))
    np.testing.assert_array_equal(a, b)
    # v = u dt from rest: vx = 2 * 0.1.
    assert a[4] == pytest.approx(0.2, abs=1e-6)


def test_seeds_decide_episodes_and_reset_without_seed_takes_the_next():
    env = balloon_catch.BalloonCatchEnv("paper")
    first, _ = env.reset(seed=11)
    again, _ = env.reset(seed=11)
    np.testing.assert_array_equal(first, again)
    following, _ = env.reset()
    twelve, _ = balloon_catch.BalloonCatchEnv("paper").reset(seed=12)
    np.testing.assert_array_equal(following, twelve)
    assert env.seed_used == 12
    assert not np.array_equal(first, twelve)


def test_float32_and_lists_are_taken_as_actions():
    env = balloon_catch.BalloonCatchEnv("paper")
    env.reset(seed=1)
    env.step(np.zeros(4, dtype=np.float32))
    env.step([0.5, 0.0, 0.0, 0.0])
    env.step(np.zeros(4, dtype=np.int64))


@pytest.mark.parametrize("action, message", [
    (np.zeros(3), r"action: shape \(3,\) \(expected \(4,\)\)"),
    (np.zeros((1, 4)), r"action: shape \(1, 4\)"),
    (np.zeros(4, dtype=complex), r"action: dtype complex128"),
    (np.array([True, False, True, False]), r"action: dtype bool"),
    (np.array([0.0, 0.0, np.nan, 0.0]), r"action\[2\] is nan \(expected finite numbers\)"),
    (np.array([np.inf, 0.0, 0.0, 0.0]), r"action\[0\] is inf"),
    ("left", r"action: dtype <U4"),
    ([0.0, "a", 0.0, 0.0], r"action: dtype <U"),
])
def test_bad_actions_raise_value_error_naming_the_problem(action, message):
    env = balloon_catch.BalloonCatchEnv("paper")
    env.reset(seed=1)
    with pytest.raises(ValueError, match=message):
        env.step(action)
    assert env.step(np.zeros(4))[4]["tick"] == 1  # the episode goes on, untouched


def test_step_needs_a_reset_before_and_after_an_episode():
    env = balloon_catch.BalloonCatchEnv("paper")
    with pytest.raises(balloon_catch.ResetNeeded, match="before reset"):
        env.step(np.zeros(4))
    env.reset(seed=1)
    for _ in range(80):
        env.step(np.zeros(4))
    with pytest.raises(balloon_catch.ResetNeeded, match="ended"):
        env.step(np.zeros(4))
    env.reset(seed=1)
    env.step(np.zeros(4))


def test_a_broken_scene_file_raises_its_file_line_col_message(tmp_path):
    text = (SCENES / "paper.yaml").read_text().replace("catch_radius: 0.3", "catch_radius: wide")
    line = next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith("catch_radius"))
    path = tmp_path / "broken.yaml"
    path.write_text(text)
    with pytest.raises(balloon_catch.SceneError) as e:
        balloon_catch.BalloonCatchEnv(str(path))
    # The value starts after "catch_radius: " (14 bytes): column 15.
    assert str(e.value).startswith(f"{path}:{line}:15: catch_radius:")
    assert isinstance(e.value, ValueError)


def test_unknown_scene_names_list_the_shipped_ones():
    with pytest.raises(ValueError, match="'papr' is neither a shipped scene .*paper"):
        balloon_catch.BalloonCatchEnv("papr")
    assert {"paper", "gusty"} <= set(balloon_catch.scene_names())


def test_options_and_render_mode_are_checked():
    with pytest.raises(ValueError, match="render_mode"):
        balloon_catch.BalloonCatchEnv("paper", render_mode="ascii")
    with pytest.raises(ValueError, match="reward"):
        balloon_catch.BalloonCatchEnv("paper", reward="shaped")
    env = balloon_catch.BalloonCatchEnv("paper")
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match="options"):
        env.reset(seed=1, options={"planner": "ekf"})
