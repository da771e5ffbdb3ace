# libFuzzer targets for the three parsers: scene YAML (fuzz_scene), the episode log that replay reads
# (fuzz_log) and play's key scripts (fuzz_keys); and for the planning library's public interface
# (fuzz_planner: contexts and inputs of every planner and both drives, planner_replay.hpp). Configured by the `fuzz` preset (clang, BC_FUZZ=ON),
# run by scripts/fuzz from the seed corpora in corpus/<target>/ (docs/reliability.md).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "BC_FUZZ needs clang for libFuzzer: use `cmake --preset fuzz` (clang++-14)")
endif()

# Every project library of this build is instrumented for coverage and checked by ASan + UBSan;
# only the fuzz targets link libFuzzer's main.
target_compile_options(bc_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined
  -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
target_link_options(bc_flags INTERFACE -fsanitize=address,undefined)

find_package(nlohmann_json 3 REQUIRED)

function(bc_fuzz_target name)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp ${ARGN})
  target_include_directories(${name} PRIVATE ${BC_ROOT} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

bc_fuzz_target(fuzz_scene)
target_link_libraries(fuzz_scene PRIVATE bc_engine bc_flags)

# The log reader and the key parser live in bc_app, which needs OpenCV: compile their sources here.
bc_fuzz_target(fuzz_log ${BC_ROOT}/app/recorder.cpp)
target_link_libraries(fuzz_log PRIVATE bc_engine nlohmann_json::nlohmann_json bc_flags)
target_compile_definitions(fuzz_log PRIVATE BC_VERSION="${PROJECT_VERSION}")

if(EXISTS ${BC_ROOT}/app/keys.cpp)
  bc_fuzz_target(fuzz_keys ${BC_ROOT}/app/keys.cpp)
  target_link_libraries(fuzz_keys PRIVATE bc_model bc_flags)
endif()

bc_fuzz_target(fuzz_planner)
target_link_libraries(fuzz_planner PRIVATE bc_planners bc_flags)
# The solver's loops are Eigen arithmetic whose comparisons guide no mutation: without their
# comparison tracing (40 % of the planning target's time) and at -O2 (Eigen at -O1 inlines little)
# the solver runs several times faster, still under ASan + UBSan.
target_compile_options(bc_control PRIVATE -fno-sanitize-coverage=trace-cmp -O2)

# The writer of fuzz_planner's seeds from scene files (planner_seeds.cpp); built on request only.
add_executable(planner_seeds EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/planner_seeds.cpp)
target_include_directories(planner_seeds PRIVATE ${BC_ROOT} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(planner_seeds PRIVATE bc_engine bc_planners bc_flags)
