# Benchmarks (docs/benchmarks.md; run them all with scripts/bench). Two executables, so that the
# planning and episode benchmarks do not load OpenCV's few hundred shared libraries.
find_package(benchmark REQUIRED)

# The planning components, one tick, whole headless episodes and the world alone: no OpenCV.
add_executable(bc_bench bench_planning.cpp bench_world.cpp)
target_link_libraries(bc_bench PRIVATE bc_sim bc_planners benchmark::benchmark bc_flags)

# Drawing one frame, and drawing plus H.264 encoding it.
if(TARGET bc_app)
  add_executable(bc_bench_render bench_render.cpp)
  target_link_libraries(bc_bench_render PRIVATE bc_app bc_sim benchmark::benchmark bc_flags)
endif()
