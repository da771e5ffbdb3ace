# planning/ knows Eigen only: no Box2D, no OpenCV, no file I/O, so it can be lifted into another robot.
# Each folder is one library; its sources are globbed so that adding a file needs no edit here.
function(bc_planning_library name folder)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_include_directories(${name} PUBLIC ${BC_ROOT})
    target_link_libraries(${name} PUBLIC Eigen3::Eigen ${ARGN} PRIVATE bc_flags)
  else()  # a folder with headers only, so far
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${BC_ROOT})
    target_link_libraries(${name} INTERFACE Eigen3::Eigen ${ARGN})
  endif()
endfunction()

# model: the wind field, the balloon's map-aware model, the robot's kinematics, seeded random streams.
bc_planning_library(bc_model model)
# The particles' batch step takes square roots in loops the compiler vectorises only when sqrt need
# not set errno (the results are the same; nothing reads errno).
set_source_files_properties(model/balloon_model.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fopenmp-simd")
# estimation: the EKF and the goal predictors (particles, sigma points).
bc_planning_library(bc_estimation estimation bc_model)
# control: control-limited iLQR for the robot.
bc_planning_library(bc_control control bc_model)
# planners: the planners behind one interface, and their registry by name.
bc_planning_library(bc_planners planners bc_estimation bc_control)
