"""BalloonCatchEnv: one episode of a scene at a time, with Gymnasium's API (docs/python.md).

The stepping, the observation and the reward are C++ (app/sim/env_episode.hpp); this class adds
Gymnasium's frame: spaces, seeding, rendering, the log and the video.
"""
import os
import weakref

import numpy as np

from . import _core, _gym
from .scenes import load_scene

_gymnasium = _gym.gymnasium()
if _gymnasium is not None:
    _Base = _gymnasium.Env
    Box = _gymnasium.spaces.Box
    ResetNeeded = _gymnasium.error.ResetNeeded
else:
    from ._spaces import Box, Env as _Base

    class ResetNeeded(RuntimeError):
        """step() before reset(), or after the episode ended (gymnasium.error.ResetNeeded)."""

_SEED_MOD = 2 ** 64


def observation_layout(robot_states):
    """The observation's slices by name, for a robot state of `robot_states` entries (8 or 9)."""
    n = robot_states
    return {"robot": slice(0, n), "observation": slice(n, n + 4), "phi_told": n + 4, "time_left": n + 5}


def _output_path(pattern, episode, seed):
    """`pattern` with {episode} and {seed} filled in (a path without them is reused)."""
    return os.fspath(pattern).format(episode=episode, seed=seed)


class BalloonCatchEnv(_Base):
    """The balloon-catching task of a scene as a Gymnasium environment.

    scene: a shipped scene's name ("paper", "gusty", ...) or a scene file's path.
    render_mode: None, "rgb_array" (render() returns the C++ renderer's frame, H x W x 3 uint8 RGB)
        or "human" (a window; needs a display).
    reward: "sparse" (the paper's: 1 at T when caught, else 0) or "dense" (plus -d(t+1) dt a step).
    log: a path (may hold {episode} and {seed}): each episode's JSON Lines log, the format of
        `balloon run --log` that `balloon replay` reads.
    video: a path (may hold {episode} and {seed}): each episode's MP4, as `balloon run --video`.
    particles: write the predictor's particles into the log (as `balloon run --particles`).

    Observation (float64, 14 entries for the holonomic robot, 15 for a differential base):
    the robot's state x(t), the noisy observation o(t) of the balloon [x, y, vx, vy], the told phi
    and the time left in seconds; observation_layout() names the slices. Action: the command u(t),
    4 float entries within action_space (clamped to it). `info`: balloon (true state), epsilon
    (end effector to balloon distance), success (at T: epsilon <= catch radius), caught (within the
    radius at some tick so far), tick.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}

    def __init__(self, scene="paper", render_mode=None, reward="sparse", log=None, video=None, particles=False):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: {render_mode!r} (expected None, 'rgb_array' or 'human')")
        self.scene = load_scene(scene)
        self._core = _core.Env(self.scene, reward)
        self.render_mode = render_mode
        self.metadata = dict(self.metadata, render_fps=1.0 / self.scene.dt)
        n = self._core.observation_size
        self.observation_space = Box(-np.inf, np.inf, shape=(n,), dtype=np.float64)
        limit = self.scene.control_limit
        self.action_space = Box(-limit, limit, shape=(4,), dtype=np.float64)
        self.layout = observation_layout(self.scene.robot_states)
        self._log = log
        self._video_path = video
        self._particles = bool(particles)
        self._planners = weakref.WeakSet()
        self._seed = None
        self._episodes = 0
        self._video = None
        self._frames = None
        self._window = None

    # ---- Gymnasium's API ------------------------------------------------------------------------
    def reset(self, *, seed=None, options=None):
        """Starts the episode of `seed`, the same as `balloon run --seed SEED`. Without a seed: the
        previous seed + 1 (seed, seed + 1, ... as `balloon eval`'s trials), or a random one first."""
        super().reset(seed=seed)
        if options:
            raise ValueError(f"options: {sorted(options)} (this environment takes none)")
        if seed is None:
            seed = (self._seed + 1) % _SEED_MOD if self._seed is not None else int(self.np_random.integers(0, 2 ** 63))
        elif not isinstance(seed, (int, np.integer)) or not 0 <= seed < _SEED_MOD:
            raise ValueError(f"seed: {seed!r} (expected a whole number in [0, 2^64-1])")
        self._finish_video()
        self._seed = int(seed)
        planners = list(self._planners)
        name = planners[0].name if len(planners) == 1 else "policy"
        recording = self.render_mode is not None or self._video_path is not None or self._log is not None
        self._core.reset(self._seed, name, recording)
        for p in planners:
            p._follow()
        if self._log is not None:
            settings = planners[0]._settings_json if len(planners) == 1 else "{}"
            self._core.start_log(_output_path(self._log, self._episodes, self._seed), settings, self._particles)
        if self._video_path is not None:
            from . import _render
            self._video = _render.Video(self.scene, _output_path(self._video_path, self._episodes, self._seed))
        self._episodes += 1
        if self.render_mode == "human":
            self.render()
        return self._core.observation(), self._core.info()

    def step(self, action):
        """Applies the command (a ValueError for a wrong shape, dtype or a non-finite entry; it is
        clamped to action_space) and returns (observation, reward, terminated, truncated, info)."""
        try:
            out = self._core.step(action)
        except _core.ResetNeeded as e:
            raise ResetNeeded(str(e)) from None
        if self._video is not None:
            self._video.push(self._core.last_record())
            if out[2]:
                self._finish_video()
        if self.render_mode == "human":
            self.render()
        return out

    def render(self):
        """rgb_array: the frame of the current state (H x W x 3 uint8, RGB); human: shows it."""
        if self.render_mode is None:
            return None
        if not self._core.started:
            raise ResetNeeded("render() before reset()")
        if self._frames is None:
            from . import _render
            self._frames = _render.Frames(self.scene)
        frame = self._frames.draw(self._core.current_record(), self._core.caught_at, self._core.done)
        if self.render_mode == "rgb_array":
            return frame
        from . import _render
        if self._window is None:
            self._window = _render.Window(f"balloon_catch: {self.scene.name}")
        self._window.show(frame, int(1000 * self.scene.dt))
        return None

    def close(self):
        """Ends the log and video of an unfinished episode (as `balloon run` ends an interrupted one)."""
        if getattr(self, "_core", None) is not None and self._core.started:
            self._core.finish_log(True)
        self._finish_video()
        if self._window is not None:
            self._window.close()
            self._window = None

    # ---- beyond Gymnasium -----------------------------------------------------------------------
    @property
    def seed_used(self):
        """The seed of the current episode (None before the first reset)."""
        return self._seed

    def summary(self):
        """The episode's summary so far, the summary line of its log, as a dict."""
        import json
        return json.loads(self._core.summary_json())

    def _attach(self, planner):
        self._planners.add(planner)

    def _finish_video(self):
        video, self._video = self._video, None
        if video is not None:
            if self._core.started:
                video.push(self._core.final_record())
            video.finish_and_commit()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
