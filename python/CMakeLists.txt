# The Python package's extension modules (docs/python.md), built by `pip install ./python` through
# python/setup.py, or by hand with -DBC_BUILD_PYTHON=ON:
#   _core    the environment, planners and scenes over bc_sim; no OpenCV, so the import stays quick
#   _render  the renderer and the video writer over bc_app (OpenCV), imported on first render
#   _eval    `balloon eval`'s runner over bc_eval_core; no OpenCV, imported on the first evaluate()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The modules' own headers are "python/src/...", from an include root of their own
# (planning/cmake/bc_include_root.cmake); the rest comes from the libraries they link.
# The log writer (app/recorder.cpp) is plain JSON: compiled in here rather than linking bc_app, so
# the root holds its header too, and no other of app/'s top.
pybind11_add_module(_core MODULE NO_EXTRAS src/core.cpp ${BC_ROOT}/app/recorder.cpp)
bc_include_root(_core PRIVATE python/src ${CMAKE_CURRENT_SOURCE_DIR}/src)
bc_include_root(_core PRIVATE app/recorder.hpp ${BC_ROOT}/app/recorder.hpp)
target_link_libraries(_core PRIVATE bc_sim bc_io nlohmann_json::nlohmann_json bc_flags)
target_compile_definitions(_core PRIVATE BC_VERSION="${PROJECT_VERSION}")

if(BC_BUILD_APP)
  # The renderer and the video writer alone (not the command's CLI, play or replay): what
  # render() and video= need, and all of the app a fresh `pip install` compiles for them.
  # The drawing is linked in (bc_draw, draw_linked.cpp), as in the tests: the module is itself
  # loaded on first use, so it needs no module of its own to load.
  pybind11_add_module(_render MODULE NO_EXTRAS src/render.cpp ${BC_ROOT}/app/frame_outputs.cpp
    ${BC_ROOT}/app/window.cpp ${BC_ROOT}/app/keys.cpp ${BC_ROOT}/app/draw_linked.cpp)
  target_link_libraries(_render PRIVATE bc_draw bc_io ${CMAKE_DL_LIBS} bc_flags)
endif()
if(TARGET bc_eval_core)
  # The runner and its JSON only (bc_eval_core, not bc_eval's plot): the linker takes no part of the
  # command, so nothing calls the drawing and the first evaluate() loads no OpenCV (about 0.1 s).
  pybind11_add_module(_eval MODULE NO_EXTRAS src/eval.cpp)
  bc_include_root(_eval PRIVATE python/src ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(_eval PRIVATE bc_eval_core bc_flags)
endif()
