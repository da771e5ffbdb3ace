find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per area, from every tests/<area>/*.cpp, so that adding a test file needs no edit
# here. Areas that need no OpenCV stay in binaries that do not link it (each OpenCV-linked process
# costs about 0.3 s to start).
#   bc_test_area(area libraries... [SLOW pattern...])
# The tests matching a SLOW pattern (gtest's: Suite.*, Suite.*Video*) get the CTest label `slow`, which
# the quick loop leaves out: `ctest --preset quick`, or `-LE slow` (docs/reliability.md).
function(bc_test_area area)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SLOW")
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${area}_tests ${srcs})
  target_link_libraries(${area}_tests PRIVATE ${arg_UNPARSED_ARGUMENTS} GTest::gtest GTest::gtest_main bc_flags)
  target_include_directories(${area}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${area}_tests PRIVATE
    BC_SOURCE_DIR="${BC_ROOT}" BC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  set(discover WORKING_DIRECTORY ${BC_ROOT} DISCOVERY_TIMEOUT 60)
  if(arg_SLOW)
    list(JOIN arg_SLOW ":" slow)
    gtest_discover_tests(${area}_tests ${discover} TEST_FILTER "${slow}" PROPERTIES LABELS slow
      TEST_LIST ${area}_slow_tests)
    gtest_discover_tests(${area}_tests ${discover} TEST_FILTER "-${slow}")
  else()
    gtest_discover_tests(${area}_tests ${discover})
  endif()
endfunction()

bc_test_area(model bc_model)
# The scene loader's tests (and the recorder's, in app) read YAML themselves, and the Box2D timers'
# test steps a b2World of its own: bc_engine keeps yaml-cpp and Box2D private, which a shared
# bc_engine does not pass on.
bc_test_area(engine bc_engine yaml-cpp::yaml-cpp box2d::box2d)
bc_test_area(estimation bc_estimation bc_engine)
bc_test_area(control bc_control)
bc_test_area(planners bc_sim)
bc_test_area(sim bc_sim)
if(BC_BUILD_APP)
  # Slow: a real window under xvfb-run, and the tests that write videos through the encoder.
  bc_test_area(app bc_app yaml-cpp::yaml-cpp SLOW PlayWindow.* Video.* Run.*Video*)
  # Slow: the interruption tests spawn the command and wait for it to reach mid-episode.
  bc_test_area(reliability bc_app SLOW Interrupt.*)
  if(TARGET reliability_tests)  # the interruption tests spawn the real command
    target_compile_definitions(reliability_tests PRIVATE BC_BALLOON_EXE="$<TARGET_FILE:balloon>")
    add_dependencies(reliability_tests balloon)
  endif()
  if(TARGET bc_eval)
    bc_test_area(eval bc_eval)
  endif()
endif()

# The planning libraries as another project sees them: installed, found with find_package and used by
# examples/own-robot, which must catch the balloon (tests/package/consumer.cmake, docs/library.md).
# Not under the sanitizers: the installed libraries do not carry their link flags.
if(NOT BC_SANITIZE)
  add_test(NAME Package.AnotherProjectBuildsOnTheInstalledPlanningLibrariesAndCatches
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${BC_ROOT}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package -P ${CMAKE_CURRENT_SOURCE_DIR}/package/consumer.cmake)
  set_tests_properties(Package.AnotherProjectBuildsOnTheInstalledPlanningLibrariesAndCatches PROPERTIES
    TIMEOUT 300 LABELS slow)
endif()

# The layers' dependency direction, as the compiler enforces it (planning/cmake/bc_include_root.cmake):
# a source preprocessed with exactly the include path of a library's own sources finds the headers of
# the libraries it links and not those of the libraries above it (a header-only library: the
# include path it gives its users). Each case is one #include; a refusal must be the compiler's
# "not found" for that header (g++: "HEADER: No such file or directory", clang: "'HEADER' file not
# found"), not some other error.
#   bc_layer_check(library header FOUND|REFUSED)
function(bc_layer_check library header expect)
  string(MAKE_C_IDENTIFIER "${library}_${header}" id)
  set(src ${CMAKE_CURRENT_BINARY_DIR}/layering/${id}.cpp)
  file(WRITE ${src} "#include \"${header}\"\n")
  set(name "Layering.${library}.${expect}.${header}")
  get_target_property(type ${library} TYPE)
  set(property INCLUDE_DIRECTORIES)
  if(type STREQUAL INTERFACE_LIBRARY)
    set(property INTERFACE_INCLUDE_DIRECTORIES)
  endif()
  add_test(NAME ${name} COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -E -o ${src}.i
    "-I$<JOIN:$<TARGET_PROPERTY:${library},${property}>,;-I>" ${src}
    COMMAND_EXPAND_LISTS)
  if(expect STREQUAL REFUSED)
    set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION
      "${header}: No such file or directory;'${header}' file not found")
  endif()
endfunction()
bc_layer_check(bc_model planning/model/types.hpp FOUND)
bc_layer_check(bc_model planning/estimation/ekf.hpp REFUSED)
bc_layer_check(bc_model planning/control/ilqr.hpp REFUSED)
bc_layer_check(bc_model engine/world.hpp REFUSED)
bc_layer_check(bc_estimation planning/estimation/ekf.hpp FOUND)
bc_layer_check(bc_estimation planning/model/balloon_model.hpp FOUND)
bc_layer_check(bc_estimation planning/control/ilqr.hpp REFUSED)
bc_layer_check(bc_estimation planning/planners/planner.hpp REFUSED)
bc_layer_check(bc_control planning/control/ilqr.hpp FOUND)
bc_layer_check(bc_control planning/estimation/ekf.hpp REFUSED)
bc_layer_check(bc_planners planning/planners/registry.hpp FOUND)
bc_layer_check(bc_planners engine/world.hpp REFUSED)
bc_layer_check(bc_engine engine/world.hpp FOUND)
bc_layer_check(bc_engine planning/estimation/ekf.hpp REFUSED)
bc_layer_check(bc_engine app/sim/episode.hpp REFUSED)
# The app layer: the text and JSON helpers, the episode loop and the evaluation below the command.
bc_layer_check(bc_io app/io/json_writer.hpp FOUND)
bc_layer_check(bc_io app/io/contacts_json.hpp FOUND)
bc_layer_check(bc_io app/sim/episode.hpp REFUSED)
bc_layer_check(bc_io app/recorder.hpp REFUSED)
bc_layer_check(bc_io planning/planners/registry.hpp REFUSED)
bc_layer_check(bc_sim app/sim/episode.hpp FOUND)
bc_layer_check(bc_sim app/io/text.hpp FOUND)
bc_layer_check(bc_sim app/eval/eval.hpp REFUSED)
bc_layer_check(bc_sim app/commands.hpp REFUSED)
bc_layer_check(bc_sim app/cli.hpp REFUSED)
bc_layer_check(bc_sim app/render_settings.hpp REFUSED)
if(BC_BUILD_APP)
  bc_layer_check(bc_eval_core app/eval/eval.hpp FOUND)
  bc_layer_check(bc_eval_core app/draw_api.hpp FOUND)
  bc_layer_check(bc_eval_core app/commands.hpp REFUSED)
  bc_layer_check(bc_eval_core app/play.hpp REFUSED)
  bc_layer_check(bc_eval_core app/renderer.hpp REFUSED)
  bc_layer_check(bc_render_settings app/render_settings.hpp FOUND)
  bc_layer_check(bc_render_settings app/draw_api.hpp REFUSED)
  bc_layer_check(bc_render_settings app/eval/eval.hpp REFUSED)
  bc_layer_check(bc_app_core app/commands.hpp FOUND)
  bc_layer_check(bc_app_core engine/world.hpp FOUND)
endif()
