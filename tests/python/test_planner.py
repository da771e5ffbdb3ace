"""Planner: the paper's planners from Python, driving an episode that logs what `balloon run` logs."""
import numpy as np
import pytest

import balloon_catch
from conftest import log_lines


def drive(env, planner, seed):
    obs, info = env.reset(seed=seed)
    terminated = False
    while not terminated:
        obs, reward, terminated, truncated, info = env.step(planner.act(obs))
    return info


@pytest.mark.parametrize("scene, seed, planner, particles", [
    ("paper", 7, "ekf-pf", True),
    ("gusty", 3, "ekf-pf", False),
    ("paper-differential", 2, "ekf-pf", False),
    ("paper", 4, "oracle", False),
    ("occluded", 5, "ekf-pf", False),
])
def test_a_python_episode_logs_what_balloon_run_logs(tmp_path, balloon_log, scene, seed, planner, particles):
    extra = ["--particles"] if particles else []
    expected = balloon_log(scene, seed, planner, *extra)
    path = tmp_path / "py.jsonl"
    env = balloon_catch.BalloonCatchEnv(scene, log=str(path), particles=particles)
    p = balloon_catch.Planner(planner, env)
    drive(env, p, seed)
    got = log_lines(path)
    assert len(got) == len(expected) == 80 + 3  # header, ticks 0..T, summary
    for a, b in zip(got, expected):
        assert a == b, f"line of type {b['type']} tick {b.get('tick')} differs"


def test_the_log_names_the_settings_given(tmp_path, balloon_log):
    expected = balloon_log("paper", 2, "ekf-pf", "--set", "predictor.particles=40")
    path = tmp_path / "py.jsonl"
    env = balloon_catch.BalloonCatchEnv("paper", log=str(path))
    drive(env, balloon_catch.Planner("ekf-pf", env, settings={"predictor.particles": 40}), 2)
    assert log_lines(path) == expected


def test_the_belief_comes_as_numpy_arrays():
    env = balloon_catch.BalloonCatchEnv("paper")
    p = balloon_catch.Planner("ekf-pf", env, settings={"predictor.particles": 50})
    obs, _ = env.reset(seed=1)
    for _ in range(10):
        obs, *_ = env.step(p.act(obs))
    assert p.has_estimate
    assert p.estimate.shape == (4,)
    S = p.covariance
    assert S.shape == (4, 4)
    np.testing.assert_allclose(S, S.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(S) > 0)
    assert p.particles.shape == (50, 2)
    # The plan runs from t+1 to T: 80 - 9 points after the tenth act (t = 9).
    assert p.plan.shape == (71, 2)
    assert p.goal.shape == (2,)
    assert 0.0 <= p.p_catch <= 1.0
    assert balloon_catch.Planner("naive", env).p_catch is None
    # The filter's estimate is nearer the truth than nothing: within 1 m after 10 ticks.
    assert np.linalg.norm(p.estimate[:2] - env._core.info()["balloon"][:2]) < 1.0


def test_unknown_planners_and_settings_are_value_errors():
    env = balloon_catch.BalloonCatchEnv("paper")
    with pytest.raises(ValueError, match="ekf-pf"):
        balloon_catch.Planner("ekf-p", env)
    with pytest.raises(ValueError, match="predictor.particle"):
        balloon_catch.Planner("ekf-pf", env, settings={"predictor.particle": 5})


def test_a_planner_made_mid_episode_follows_that_episode():
    env = balloon_catch.BalloonCatchEnv("paper")
    obs, _ = env.reset(seed=1)
    obs, *_ = env.step(np.zeros(4))
    p = balloon_catch.Planner("naive", env)
    a = p.act(obs)
    assert a.shape == (4,) and np.all(np.abs(a) <= env.action_space.high)


def test_acting_before_the_environment_is_reset_is_reset_needed():
    env = balloon_catch.BalloonCatchEnv("paper")
    p = balloon_catch.Planner("naive", env)
    with pytest.raises(balloon_catch.ResetNeeded, match="reset"):
        p.act(np.zeros(env.observation_space.shape))


def test_a_lost_observation_is_nan_throughout_and_info_says_why():
    env = balloon_catch.BalloonCatchEnv("occluded")
    obs, info = env.reset(seed=5)
    words, nan_rows = [], 0
    terminated = False
    while not terminated:
        o = obs[env.layout["observation"]]
        lost = info["observation_lost"]
        words.append(lost)
        if lost is None:
            assert np.isfinite(o).all()
        else:
            assert lost in ("dropout", "occlusion") and np.isnan(o).all()
            nan_rows += 1
        obs, reward, terminated, truncated, info = env.step(np.zeros(4))
    # occluded.yaml drops 3 in 10 observations (fewer than 2 in 10 over 80 ticks: 1.6 % of seeds)
    # and hides more behind its squares.
    assert 0.2 * len(words) <= nan_rows < len(words)
