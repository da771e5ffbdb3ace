"""Builds balloon_catch's extension modules with the project's CMake (the repository above this
directory) and puts them, and the shipped scenes, into the package.

Environment: BALLOON_CATCH_JOBS (parallel build jobs, default 2), BALLOON_CATCH_CMAKE_ARGS (extra
arguments for the CMake configure step, split on spaces), CMAKE_CXX_COMPILER_LAUNCHER (e.g. ccache,
read by CMake itself).
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
MODULES = ("_core", "_render", "_eval")


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def run(self):
        if not (ROOT / "CMakeLists.txt").is_file() or not (ROOT / "app" / "sim").is_dir():
            raise RuntimeError(f"{ROOT}: not the balloon-catch repository (build from its python/ directory)")
        build_dir = Path(self.build_temp).resolve() / "cmake"
        build_dir.mkdir(parents=True, exist_ok=True)
        configure = ["cmake", "-S", str(ROOT), "-B", str(build_dir),
                     "-DCMAKE_BUILD_TYPE=Release", "-DBC_BUILD_PYTHON=ON", "-DBC_BUILD_TESTS=OFF",
                     "-DBC_BUILD_BENCH=OFF", "-DBC_BUILD_APP=ON", f"-DPython3_EXECUTABLE={sys.executable}"]
        configure += os.environ.get("BALLOON_CATCH_CMAKE_ARGS", "").split()
        jobs = os.environ.get("BALLOON_CATCH_JOBS", "2")
        subprocess.run(configure, check=True)
        # Only the modules and what they link: not the tests, the benchmarks or the command.
        subprocess.run(["cmake", "--build", str(build_dir), "-j", jobs, "--target", *MODULES], check=True)
        for ext in self.extensions:
            built = list((build_dir / "python").glob(ext.name.split(".")[-1] + ".*.so"))
            if len(built) != 1:
                raise RuntimeError(f"{ext.name}: expected one built module in {build_dir / 'python'}, found {built}")
            target = Path(self.get_ext_fullpath(ext.name))
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(built[0], target)
        # The shipped scenes, by name: BalloonCatchEnv(scene="paper").
        scenes = Path(self.get_ext_fullpath(self.extensions[0].name)).parent / "scenes"
        scenes.mkdir(exist_ok=True)
        for f in sorted((ROOT / "assets" / "scenes").glob("*.yaml")):
            shutil.copyfile(f, scenes / f.name)


setup(ext_modules=[CMakeExtension(f"balloon_catch.{m}") for m in MODULES],
      cmdclass={"build_ext": CMakeBuild})
