"""The shipped scenes by name, and scene files by path."""
import os

from . import _core

# os.path, not pathlib: pathlib (with fnmatch and re) would be most of the import's time.
_SCENES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scenes")


def scene_names():
    """The shipped scenes' names: paper, gusty, ..."""
    return sorted(f[:-5] for f in os.listdir(_SCENES) if f.endswith(".yaml"))


def scene_path(scene):
    """The file of a shipped scene's name, or `scene` itself when it is a path."""
    scene = os.fspath(scene)
    shipped = os.path.join(_SCENES, f"{scene}.yaml")
    if os.sep not in scene and os.path.isfile(shipped):
        return shipped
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
