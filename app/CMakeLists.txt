# app/: the only place that links OpenCV and CLI11. `main` is thin; the runner is a library the
# tests call.
# sim: the episode loop (engine + planners, no OpenCV), shared by run, replay, eval, play and tests.
file(GLOB sim_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
add_library(bc_sim ${sim_srcs})
target_include_directories(bc_sim PUBLIC ${BC_ROOT})
target_link_libraries(bc_sim PUBLIC bc_engine bc_planners PRIVATE bc_flags)

if(NOT BC_BUILD_APP)
  return()
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER srcs EXCLUDE REGEX ".*/main\\.cpp$")
add_library(bc_app ${srcs})
target_include_directories(bc_app PUBLIC ${BC_ROOT} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(bc_app PUBLIC bc_sim nlohmann_json::nlohmann_json
  opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_highgui PRIVATE bc_flags)
target_compile_definitions(bc_app PUBLIC BC_VERSION="${PROJECT_VERSION}")

# eval: many seeded trials in parallel, their statistics, tables, JSON/CSV and the plot.
file(GLOB eval_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/eval/*.cpp)
if(eval_srcs)
  add_library(bc_eval ${eval_srcs})
  target_include_directories(bc_eval PUBLIC ${BC_ROOT} ${OpenCV_INCLUDE_DIRS})
  find_package(Threads REQUIRED)
  target_link_libraries(bc_eval PUBLIC bc_sim nlohmann_json::nlohmann_json Threads::Threads
    opencv_core opencv_imgproc opencv_imgcodecs PRIVATE bc_flags)
  target_link_libraries(bc_app PUBLIC bc_eval)
endif()

add_executable(balloon main.cpp)
target_link_libraries(balloon PRIVATE bc_app CLI11::CLI11 bc_flags)
