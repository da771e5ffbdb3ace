"""The shipped scenes by name, and scene files by path."""
import os
from pathlib import Path

from . import _core

_SCENES = Path(__file__).resolve().parent / "scenes"


def scene_names():
    """The shipped scenes' names: paper, gusty, ..."""
    return sorted(p.stem for p in _SCENES.glob("*.yaml"))


def scene_path(scene):
    """The file of a shipped scene's name, or `scene` itself when it is a path."""
    scene = os.fspath(scene)
    if (_SCENES / f"{scene}.yaml").is_file() and os.sep not in scene:
        return str(_SCENES / f"{scene}.yaml")
    if not os.path.exists(scene) and os.sep not in scene and not scene.endswith((".yaml", ".yml")):
        raise ValueError(f"scene: '{scene}' is neither a shipped scene ({', '.join(scene_names())}) nor a file")
    return scene


def load_scene(scene):
    """A shipped scene by name or a scene file by path, as a Scene; a scene object is returned as
    it is. A broken file raises SceneError (a ValueError) whose message is `FILE:LINE:COL: field:
    what is wrong (expected ...)`."""
    if isinstance(scene, _core.Scene):
        return scene
    return _core.load_scene(scene_path(scene))
