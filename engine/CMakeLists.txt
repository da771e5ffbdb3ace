# engine/: the ground-truth world. Knows Box2D, Eigen and yaml-cpp; no Box2D type escapes its headers.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bc_engine ${srcs})
# Its headers are "engine/...": an include root of its own (planning/cmake/bc_include_root.cmake).
bc_include_root(bc_engine PUBLIC engine ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_engine PUBLIC bc_model PRIVATE box2d::box2d yaml-cpp::yaml-cpp bc_flags)
