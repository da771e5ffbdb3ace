# planning/ knows Eigen only: no Box2D, no OpenCV, no file I/O, so it can be lifted into another robot
# (docs/library.md). This file serves three builds:
#   - balloon-catch's own, as a subdirectory of the top level (bc_flags comes from there);
#   - another project's, copied in and added with add_subdirectory(planning);
#   - on its own, `cmake -S planning`, to build and install the libraries and their CMake package.
# Each folder is one library; its sources are globbed so that adding a file needs no edit here.
cmake_minimum_required(VERSION 3.22)
# Its own project in all three, so that the package's version is set here (balloon-catch's version).
project(bc_planning VERSION 0.1.0 LANGUAGES CXX)
# On its own: Release unless told otherwise (single-config generators; an explicit build type wins).
# Inside another project its build type is that project's business.
get_property(bc_planning_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(PROJECT_IS_TOP_LEVEL AND NOT bc_planning_multi_config AND NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Debug, Release, RelWithDebInfo, MinSizeRel)" FORCE)
endif()
# Static unless BUILD_SHARED_LIBS says shared: this option on its own, else the enclosing project's.
if(PROJECT_IS_TOP_LEVEL)
  option(BUILD_SHARED_LIBS "Build the libraries shared instead of static" OFF)
endif()
include(GNUInstallDirs)
if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
endif()

# The flags the libraries are compiled with, kept out of what they export: inside balloon-catch its
# warnings and sanitizers (bc_flags); elsewhere only what the results depend on. Without fused
# multiply-adds chosen by the compiler, the same inputs give the same bits in every build.
if(TARGET bc_flags)
  set(bc_planning_flags bc_flags)
else()
  add_library(bc_planning_flags INTERFACE)
  target_compile_options(bc_planning_flags INTERFACE -ffp-contract=off)
  set(bc_planning_flags bc_planning_flags)
endif()
# Headers are included by their path from the folder that holds planning/: "planning/model/types.hpp".
# In the build, each library has an include root of its own holding only its folder, so that the
# compiler refuses a wrong-way include (model including estimation, say: cmake/bc_include_root.cmake).
# Installed, the root is include/balloon_catch, so that planning/ is not a bare name in include/.
# Headers in a folder's internal/ are the library's own: included by relative path, never installed.
include(${CMAKE_CURRENT_LIST_DIR}/cmake/bc_include_root.cmake)
set(bc_planning_install_include_root ${CMAKE_INSTALL_INCLUDEDIR}/balloon_catch)

set(bc_planning_targets)
set(bc_planning_folders)
# bc_planning_library(name folder [dependencies...]): the library of one folder, also as bc::<folder>.
function(bc_planning_library name folder)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(srcs)
    add_library(${name} ${srcs})
    set(scope PUBLIC)
    target_link_libraries(${name} PRIVATE $<BUILD_INTERFACE:${bc_planning_flags}>)
    # Position-independent even when static, so that a shared object (a Python module, a ROS plugin)
    # can link them. Shared, an installed library finds its siblings in its own folder.
    set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON
      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
      INSTALL_RPATH "$ORIGIN")
  else()  # a folder with headers only
    add_library(${name} INTERFACE)
    set(scope INTERFACE)
  endif()
  target_compile_features(${name} ${scope} cxx_std_17)
  bc_include_root(${name} ${scope} planning/${folder} ${CMAKE_CURRENT_SOURCE_DIR}/${folder})
  target_include_directories(${name} ${scope} $<INSTALL_INTERFACE:${bc_planning_install_include_root}>)
  target_link_libraries(${name} ${scope} Eigen3::Eigen ${ARGN})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${folder})
  add_library(bc::${folder} ALIAS ${name})
  set(bc_planning_targets ${bc_planning_targets} ${name} PARENT_SCOPE)
  set(bc_planning_folders ${bc_planning_folders} ${folder} PARENT_SCOPE)
endfunction()

# model: the wind field, the balloon's map-aware model, the robot's kinematics, seeded random streams.
bc_planning_library(bc_model model)
# The particles' batch step takes square roots in loops the compiler vectorises only when sqrt need
# not set errno (the results are the same; nothing reads errno).
set_source_files_properties(model/balloon_model.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fopenmp-simd")
# estimation: the EKF and the goal predictors (particles, sigma points). The eigensolver of the
# covariance repair compiles alone: in a unity batch with the filter it would be inlined into the
# filter's functions again, which is what made that file the slowest of the build
# (covariance_repair.hpp).
set_source_files_properties(estimation/covariance_repair.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
bc_planning_library(bc_estimation estimation bc_model)
# control: control-limited iLQR for the robot.
bc_planning_library(bc_control control bc_model)
# planners: the planners behind one interface, and their registry by name.
bc_planning_library(bc_planners planners bc_estimation bc_control)

# `cmake --install`: the four libraries, their headers and the package bc_planning, so that another
# project finds them with find_package(bc_planning) and links bc::planners (docs/library.md).
include(CMakePackageConfigHelpers)
set(bc_planning_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/bc_planning)
install(TARGETS ${bc_planning_targets} EXPORT bc_planning_targets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(folder ${bc_planning_folders})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${folder} DESTINATION ${bc_planning_install_include_root}/planning
    FILES_MATCHING PATTERN "*.hpp" PATTERN internal EXCLUDE)
endforeach()
install(EXPORT bc_planning_targets NAMESPACE bc:: FILE bc_planning-targets.cmake
  DESTINATION ${bc_planning_cmake_dir})
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/bc_planning-config.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/bc_planning-config.cmake INSTALL_DESTINATION ${bc_planning_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/bc_planning-config-version.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/bc_planning-config.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/bc_planning-config-version.cmake DESTINATION ${bc_planning_cmake_dir})
