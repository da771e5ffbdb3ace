"""The import is lean (numpy, OpenCV and the renderer load on first use), and with Gymnasium
importable the environment is a gymnasium.Env registered as BalloonCatch-v0."""
import os
import subprocess
import sys
from pathlib import Path

FAKE = Path(__file__).resolve().parent / "fake_gymnasium"


def python(code, extra_path=None):
    env = dict(os.environ)
    if extra_path:
        env["PYTHONPATH"] = os.pathsep.join([str(extra_path), env.get("PYTHONPATH", "")])
    return subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True, env=env).stdout


def test_import_loads_neither_numpy_nor_opencv():
    out = python("import sys, balloon_catch\n"
                 "maps = open('/proc/self/maps').read()\n"
                 "print('numpy' in sys.modules, 'balloon_catch._render' in sys.modules, 'libopencv' in maps)")
    assert out.split() == ["False", "False", "False"]


def test_evaluate_loads_no_opencv():
    out = python("import balloon_catch\n"
                 "r = balloon_catch.evaluate('naive', 'paper', trials=1, seed=1, jobs=1)\n"
                 "maps = open('/proc/self/maps').read()\n"
                 "print(r['trials'], 'libopencv' in maps)")
    assert out.split() == ["1", "False"]


def test_rendering_loads_the_renderer_only_then():
    out = python("import sys, balloon_catch\n"
                 "env = balloon_catch.BalloonCatchEnv('paper', render_mode='rgb_array')\n"
                 "env.reset(seed=1)\n"
                 "before = 'balloon_catch._render' in sys.modules\n"
                 "frame = env.render()\n"
                 "print(before, 'balloon_catch._render' in sys.modules, frame.shape, frame.dtype)")
    assert out.split() == ["False", "True", "(800,", "800,", "3)", "uint8"]


def test_without_gymnasium_the_stand_ins_serve():
    out = python("import balloon_catch, balloon_catch._spaces as s\n"
                 "env = balloon_catch.BalloonCatchEnv('paper')\n"
                 "print(isinstance(env, s.Env), type(env.action_space) is s.Box)",)
    assert out.split() == ["True", "True"]


def test_with_gymnasium_it_subclasses_env_uses_its_box_and_registers():
    out = python("import gymnasium, balloon_catch\n"
                 "env = gymnasium.make('BalloonCatch-v0', scene='gusty')\n"
                 "print(isinstance(env, gymnasium.Env), type(env.observation_space) is gymnasium.spaces.Box,\n"
                 "      gymnasium.registry['BalloonCatch-v0'].entry_point, env.scene.name)\n"
                 "env.reset(seed=1)\n"
                 "for _ in range(80): env.step([0.0, 0.0, 0.0, 0.0])\n"
                 "try:\n"
                 "    env.step([0.0, 0.0, 0.0, 0.0])\n"
                 "except gymnasium.error.ResetNeeded as e:\n"
                 "    print('ResetNeeded')\n", extra_path=FAKE)
    assert out.split() == ["True", "True", "balloon_catch.env:BalloonCatchEnv", "gusty", "ResetNeeded"]
