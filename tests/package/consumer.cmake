# Another project's view of the planning libraries (docs/library.md), run by CTest with cmake -P:
#   1. install this build's planning libraries and their package into a fresh prefix, the headers under
#      include/balloon_catch/planning (nothing under a bare include/planning, no private internal/ header);
#   2. configure examples/own-robot against it (find_package(bc_planning)), warnings as errors, and
#      build it, which compiles the installed headers with someone else's flags;
#   3. run it: its derivatives must agree with their finite differences (--check); ekf-pf must catch
#      the balloon on seed 1, which is no lucky seed (ekf-pf caught on 49 of seeds 1-50, naive on 2;
#      docs/library.md); naive must run; an unknown planner must fail with exit 2; when the
#      libraries are shared (BUILD_SHARED_LIBS), it must load them from the prefix, not the build tree;
#   4. configure it from source instead (add_subdirectory of planning/), to check that route's CMake.
# Inputs: -DBUILD_DIR (this build), -DSOURCE_DIR (the repository), -DWORK_DIR (scratch, emptied).
foreach(v BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "consumer.cmake: -D${v}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

set(example ${SOURCE_DIR}/examples/own-robot)
run("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix)
set(prefix ${WORK_DIR}/prefix)
if(NOT EXISTS ${prefix}/lib/cmake/bc_planning/bc_planning-config.cmake
   OR NOT EXISTS ${prefix}/include/balloon_catch/planning/planners/planner.hpp)
  message(FATAL_ERROR "install: the package or the headers are missing under ${prefix}")
endif()
if(EXISTS ${prefix}/include/planning)
  message(FATAL_ERROR "install: ${prefix}/include/planning exists: the headers belong under include/balloon_catch")
endif()
# A library's private headers (a folder's internal/) are not part of the package.
file(GLOB_RECURSE private_headers ${prefix}/include/*)
list(FILTER private_headers INCLUDE REGEX "/internal/")
if(private_headers OR NOT EXISTS ${SOURCE_DIR}/planning/estimation/internal/gaussian.hpp)
  message(FATAL_ERROR "install: private headers installed (${private_headers}), or the test's example of one moved")
endif()
file(GLOB shared_libs ${prefix}/lib/libbc_*.so)
run("configure (installed)" ${CMAKE_COMMAND} -S ${example} -B ${WORK_DIR}/installed
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix}
  "-DCMAKE_CXX_FLAGS=-Wall -Wextra -Wpedantic -Wshadow -Werror")
run("build (installed)" ${CMAKE_COMMAND} --build ${WORK_DIR}/installed)

set(exe ${WORK_DIR}/installed/own_robot)
run("own_robot --check" ${exe} --check)
if(NOT out MATCHES "\nderivatives agree\n$")
  message(FATAL_ERROR "own_robot --check: expected the derivatives to agree, printed: ${out}")
endif()
run("own_robot naive 1" ${exe} naive 1)
if(NOT out MATCHES "^naive: final distance [0-9]+\\.[0-9][0-9][0-9] m, (caught|missed)\n$")
  message(FATAL_ERROR "own_robot naive 1: expected its final distance, printed: ${out}")
endif()
run("own_robot ekf-pf 1" ${exe} ekf-pf 1)
if(NOT out MATCHES "^ekf-pf: final distance 0\\.[0-2][0-9][0-9] m, caught\n$")
  message(FATAL_ERROR "own_robot ekf-pf 1: expected a catch within 0.3 m, printed: ${out}")
endif()
set(caught "${out}")
execute_process(COMMAND ${exe} magic RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "unknown planner 'magic'")
  message(FATAL_ERROR "own_robot magic: expected exit 2 and the unknown planner named, got ${rc}: ${err}")
endif()

# Shared libraries: what own_robot and the four installed libraries load, each resolved as the loader
# would (RUNPATH, no LD_LIBRARY_PATH) to the prefix. The installed libraries' own RUNPATH ($ORIGIN)
# must let them find each other there. own_robot links estimation and control (and through them
# model); planners depends on those three too, and nothing loads planners itself.
if(shared_libs)
  file(GET_RUNTIME_DEPENDENCIES EXECUTABLES ${exe} LIBRARIES ${shared_libs}
    RESOLVED_DEPENDENCIES_VAR resolved UNRESOLVED_DEPENDENCIES_VAR unresolved
    PRE_INCLUDE_REGEXES "^libbc_" PRE_EXCLUDE_REGEXES ".*")
  if(unresolved)
    message(FATAL_ERROR "own_robot or the installed libraries: unresolved ${unresolved}")
  endif()
  file(REAL_PATH ${prefix}/lib prefix_lib)
  set(names)
  foreach(lib IN LISTS resolved)
    get_filename_component(dir ${lib} DIRECTORY)
    file(REAL_PATH ${dir} dir)
    if(NOT dir STREQUAL prefix_lib)
      message(FATAL_ERROR "own_robot loads ${lib}, outside the prefix's ${prefix_lib}")
    endif()
    get_filename_component(name ${lib} NAME)
    string(REGEX REPLACE "\\.so.*$" "" name ${name})
    list(APPEND names ${name})
  endforeach()
  list(SORT names)
  if(NOT names STREQUAL "libbc_control;libbc_estimation;libbc_model")
    message(FATAL_ERROR "own_robot and the installed libraries load ${names} (expected libbc_control, "
      "libbc_estimation and libbc_model): ${resolved}")
  endif()
endif()

run("configure (from source)" ${CMAKE_COMMAND} -S ${example} -B ${WORK_DIR}/source
  -DCMAKE_BUILD_TYPE=Release -DBC_PLANNING_SOURCE=${SOURCE_DIR}/planning)
message(STATUS "the installed package built own_robot, which printed: ${caught}")
