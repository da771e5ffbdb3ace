"""VectorEnv: environments stepped together in C++ threads, with Gymnasium's vector API."""
import numpy as np
import pytest

import balloon_catch


def roll(num_envs, threads, steps, seed=10):
    env = balloon_catch.VectorEnv("gusty", num_envs=num_envs, threads=threads)
    rng = np.random.default_rng(0)
    obs, infos = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, infos = env.step(rng.uniform(-2, 2, (num_envs, 4)))
        out += [obs, reward, terminated, infos["balloon"], infos["seed"]]
    return out


def test_results_do_not_depend_on_threads():
    one, two, five = roll(7, 1, 170), roll(7, 2, 170), roll(7, 5, 170)
    for a, b, c in zip(one, two, five):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a, c)


def test_env_i_runs_seed_s_plus_i_as_a_single_env_would():
    vec = balloon_catch.VectorEnv("paper", num_envs=3, threads=2)
    obs, infos = vec.reset(seed=40)
    np.testing.assert_array_equal(infos["seed"], [40, 41, 42])
    actions = np.tile([[0.5, -0.25, 1.0, 0.0]], (3, 1))
    singles = [balloon_catch.BalloonCatchEnv("paper") for _ in range(3)]
    single_obs = [e.reset(seed=40 + i)[0] for i, e in enumerate(singles)]
    for i in range(3):
        np.testing.assert_array_equal(obs[i], single_obs[i])
    for _ in range(80):
        obs, reward, terminated, truncated, infos = vec.step(actions)
        for i, e in enumerate(singles):
            o, r, t, tr, info = e.step(actions[i])
            np.testing.assert_array_equal(obs[i], o)
            assert reward[i] == r and terminated[i] == t
            assert infos["epsilon"][i] == info["epsilon"]
    assert terminated.all() and not truncated.any()


def test_autoreset_starts_the_next_episode_on_the_next_step():
    vec = balloon_catch.VectorEnv("paper", num_envs=2, threads=1)
    vec.reset(seed=5)
    zeros = np.zeros((2, 4))
    for _ in range(80):
        obs, reward, terminated, truncated, infos = vec.step(zeros)
    assert terminated.all()
    obs, reward, terminated, truncated, infos = vec.step(np.full((2, 4), 1.0))  # ignored
    # The next episodes: seeds 5 + 2 and 6 + 2, at tick 0, reward 0.
    np.testing.assert_array_equal(infos["seed"], [7, 8])
    np.testing.assert_array_equal(infos["tick"], [0, 0])
    assert not terminated.any() and (reward == 0).all()
    fresh = balloon_catch.BalloonCatchEnv("paper").reset(seed=7)[0]
    np.testing.assert_array_equal(obs[0], fresh)


def test_batched_spaces_and_bad_actions():
    vec = balloon_catch.VectorEnv("paper", num_envs=4)
    assert vec.observation_space.shape == (4, 14) and vec.action_space.shape == (4, 4)
    assert vec.single_action_space.shape == (4,)
    with pytest.raises(balloon_catch.ResetNeeded):
        vec.step(np.zeros((4, 4)))
    vec.reset(seed=1)
    with pytest.raises(ValueError, match=r"actions: shape \(3, 4\) \(expected \(4, 4\)\)"):
        vec.step(np.zeros((3, 4)))
    bad = np.zeros((4, 4))
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"actions\[2, 1\] is nan"):
        vec.step(bad)
    with pytest.raises(ValueError, match="num_envs"):
        balloon_catch.VectorEnv("paper", num_envs=0)
