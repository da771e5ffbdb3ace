# A robot of your own, with its own planner and loop, on balloon-catch's planning libraries
# (docs/library.md, "Your own robot"). It needs Eigen and two of the libraries (the filter and
# predictor, the solver), nothing else of balloon-catch (no Box2D, OpenCV or yaml-cpp). Two ways in:
#   installed:  cmake -S . -B build -DCMAKE_PREFIX_PATH=<where planning was installed>
#   from source: cmake -S . -B build -DBC_PLANNING_SOURCE=<the planning/ folder>
cmake_minimum_required(VERSION 3.22)
project(own_robot LANGUAGES CXX)

set(BC_PLANNING_SOURCE "" CACHE PATH "A planning/ folder to build from source (else find_package)")
if(BC_PLANNING_SOURCE)
  add_subdirectory(${BC_PLANNING_SOURCE} bc_planning)
else()
  find_package(bc_planning 0.1 REQUIRED)
endif()

add_executable(own_robot main.cpp)
target_compile_features(own_robot PRIVATE cxx_std_17)
target_link_libraries(own_robot PRIVATE bc::estimation bc::control)
