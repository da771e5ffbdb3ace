# engine/: the ground-truth world. Knows Box2D, Eigen and yaml-cpp; no Box2D type escapes its headers.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bc_engine ${srcs})
# world.cpp's Box2D helpers live in an anonymous namespace and are members of World::Impl; merged
# into a unity batch (the release preset's CMAKE_UNITY_BUILD), GCC takes the file for a header and
# warns (-Wsubobject-linkage). It compiles alone.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/world.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# Its headers are "engine/...": an include root of its own (planning/cmake/bc_include_root.cmake).
bc_include_root(bc_engine PUBLIC engine ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bc_engine PUBLIC bc_model PRIVATE box2d::box2d yaml-cpp::yaml-cpp bc_flags)
