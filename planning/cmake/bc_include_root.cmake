# bc_include_root(<target> <PUBLIC|INTERFACE> <prefix> <folder>)
#
# Each library's headers are included by a path that names its layer: "planning/model/types.hpp",
# "engine/world.hpp". If the include path held the folder above all the layers, any library could
# include any header and the dependency direction (docs/architecture.md) would hold only by
# discipline. So each library gets an include root of its own in the build tree that holds one entry,
# <prefix>, a symbolic link to the library's <folder>: a target sees the headers of the libraries it
# links and no others, and a wrong-way include fails to compile ("No such file or directory").
# <folder> may be one header instead, for a library whose header sits among those of the layer above
# (app/render_settings.hpp); a root may hold several entries, given by one call each.
# Installed headers keep one root (include/balloon_catch), as a user expects.
include_guard(GLOBAL)

function(bc_include_root target scope prefix folder)
  set(root ${CMAKE_CURRENT_BINARY_DIR}/include-roots/${target})
  get_filename_component(parent ${root}/${prefix} DIRECTORY)
  file(MAKE_DIRECTORY ${parent})
  file(CREATE_LINK ${folder} ${root}/${prefix} SYMBOLIC)
  target_include_directories(${target} ${scope} $<BUILD_INTERFACE:${root}>)
endfunction()
