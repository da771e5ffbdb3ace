# app/: the only place that links OpenCV and CLI11. `main` is thin; the runner is a library the
# tests call.
# Like planning/ and engine/, each library below the command has an include root of its own
# (planning/cmake/bc_include_root.cmake): app/io, app/sim and app/eval see the headers of what they
# link and no others, so the episode loop cannot include the evaluation or the command. The top
# layer (the command's libraries, the drawing) has a root holding the whole of app/.
find_package(nlohmann_json 3 REQUIRED)

# io: the text and JSON helpers of the log, the eval files and the messages; header-only. It links
# the engine for contacts_json.hpp, which spells the engine's contact counts.
add_library(bc_io INTERFACE)
bc_include_root(bc_io INTERFACE app/io ${CMAKE_CURRENT_SOURCE_DIR}/io)
target_link_libraries(bc_io INTERFACE bc_engine nlohmann_json::nlohmann_json)

# sim: the episode loop (engine + planners, no OpenCV), shared by run, replay, eval, play and tests.
file(GLOB sim_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
add_library(bc_sim ${sim_srcs})
bc_include_root(bc_sim PUBLIC app/sim ${CMAKE_CURRENT_SOURCE_DIR}/sim)
target_link_libraries(bc_sim PUBLIC bc_engine bc_planners PRIVATE bc_io bc_flags)

if(NOT BC_BUILD_APP)
  return()
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
include(GNUInstallDirs)

# Everything that needs OpenCV, behind app/draw_api.hpp: the renderer, the frame writer (video and
# PNGs), the window and the evaluation's plot. The `balloon` command links none of it and loads it as
# a module on first use: Debian's OpenCV brings about 250 shared libraries, a quarter of a second
# before main() (docs/architecture.md).
set(bc_draw_srcs renderer.cpp video.cpp frame_writer.cpp highgui_window.cpp draw_library.cpp eval/plot.cpp)
# Who provides draw_api(): the module's loader (the command) or the linked-in code (bc_app).
set(bc_draw_door_srcs draw_loader.cpp draw_linked.cpp draw_module.cpp)

# The frame layout both sides use (app/render_settings.hpp). Its root holds that one header, since
# the evaluation sees it (through app/draw_api.hpp) and must not see the rest of app/.
add_library(bc_render_settings STATIC render_settings.cpp)
bc_include_root(bc_render_settings PUBLIC app/render_settings.hpp ${CMAKE_CURRENT_SOURCE_DIR}/render_settings.hpp)
target_link_libraries(bc_render_settings PUBLIC bc_sim PRIVATE bc_flags)

# The door to the drawing, app/draw_api.hpp, alone: a header whose draw_api() the program brings
# (draw_loader.cpp in the command, draw_linked.cpp with bc_eval and bc_app). The evaluation links it
# for its plot; the rest of the top layer sees it through the whole of app/.
add_library(bc_draw_api INTERFACE)
bc_include_root(bc_draw_api INTERFACE app/draw_api.hpp ${CMAKE_CURRENT_SOURCE_DIR}/draw_api.hpp)
target_link_libraries(bc_draw_api INTERFACE bc_render_settings bc_sim)

# The commands without the drawing: the CLI, run, replay, play, the recorder and the key map; no OpenCV.
file(GLOB core_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(TRANSFORM bc_draw_srcs PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE bc_draw_paths)
list(TRANSFORM bc_draw_door_srcs PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE bc_draw_door_paths)
list(REMOVE_ITEM core_srcs ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/render_settings.cpp
  ${bc_draw_paths} ${bc_draw_door_paths})

# eval: many seeded trials in parallel, their statistics, tables, JSON/CSV (the plot is drawing code).
file(GLOB eval_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/eval/*.cpp)
list(REMOVE_ITEM eval_srcs ${CMAKE_CURRENT_SOURCE_DIR}/eval/plot.cpp)
add_library(bc_eval_core ${eval_srcs})
# eval.cpp calls draw_api() for the plot, which the program brings, not the drawing module that
# links this library too: it stays an object of its own, so that a unity batch (the release
# preset's CMAKE_UNITY_BUILD) does not drag the call into the module.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/eval/eval.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
bc_include_root(bc_eval_core PUBLIC app/eval ${CMAKE_CURRENT_SOURCE_DIR}/eval)
target_link_libraries(bc_eval_core PUBLIC bc_sim nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE bc_io bc_draw_api bc_flags)

add_library(bc_app_core ${core_srcs})
bc_include_root(bc_app_core PUBLIC app ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_app_core PUBLIC bc_eval_core bc_render_settings bc_sim nlohmann_json::nlohmann_json
  PRIVATE bc_io CLI11::CLI11 bc_flags ${CMAKE_DL_LIBS})
target_compile_definitions(bc_app_core PUBLIC BC_VERSION="${PROJECT_VERSION}")

# The drawing code; static, position-independent, so that both the module and bc_app take it in.
add_library(bc_draw STATIC ${bc_draw_srcs})
bc_include_root(bc_draw PUBLIC app ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(bc_draw PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(bc_draw PUBLIC bc_eval_core bc_render_settings bc_sim
  opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_highgui PRIVATE bc_io bc_flags)
set_target_properties(bc_draw PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The drawing module the command loads. Self-contained (-z defs) and exporting only its entry
# point: the copies of the project's static libraries inside it stay its own. Under the sanitizers
# the module leaves their runtime to the executable, hence no -z defs there.
add_library(balloon_draw MODULE draw_module.cpp)
target_link_libraries(balloon_draw PRIVATE bc_draw bc_flags)
target_link_options(balloon_draw PRIVATE LINKER:--exclude-libs,ALL)
if(NOT BC_SANITIZE)
  target_link_options(balloon_draw PRIVATE LINKER:-z,defs)
endif()
set_target_properties(balloon_draw PROPERTIES PREFIX "" OUTPUT_NAME balloon-draw
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

# The drawing linked in, for the tests, the benchmarks and other programs: bc_eval (the evaluation
# with its plot) and bc_app (everything). draw_linked.cpp is compiled into each program that links
# them, since as a member of a static library it would have to come after the libraries that call
# draw_api() and before bc_draw, which calls back into them.
add_library(bc_eval INTERFACE)
target_sources(bc_eval INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/draw_linked.cpp)
target_link_libraries(bc_eval INTERFACE bc_eval_core bc_draw)
add_library(bc_app INTERFACE)
target_link_libraries(bc_app INTERFACE bc_app_core bc_eval)

# The command: no OpenCV; it finds balloon-draw.so beside itself (build tree) or in
# ${CMAKE_INSTALL_LIBDIR}/balloon (installed tree), relative to its own path.
set(bc_draw_install_dir ${CMAKE_INSTALL_LIBDIR}/balloon)
file(RELATIVE_PATH bc_draw_relative_dir ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
  ${CMAKE_INSTALL_PREFIX}/${bc_draw_install_dir})
add_executable(balloon main.cpp draw_loader.cpp)
target_link_libraries(balloon PRIVATE bc_app_core CLI11::CLI11 bc_flags ${CMAKE_DL_LIBS})
target_compile_definitions(balloon PRIVATE BC_DRAW_MODULE_NAME="$<TARGET_FILE_NAME:balloon_draw>"
  BC_DRAW_MODULE_DIR="${bc_draw_relative_dir}")
# Building the command builds what it loads.
add_dependencies(balloon balloon_draw)

install(TARGETS balloon RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS balloon_draw LIBRARY DESTINATION ${bc_draw_install_dir})
