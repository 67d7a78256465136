# Helpers that make semloc's layers a property of the build, not a convention.
#
# Every library exposes exactly one source folder. Its public include root is a
# directory of the build tree holding nothing but a link to that folder, so a target
# can include "core/..." only when it links semloc_core, "sim/..." only when it links
# semloc_sim, and so on: an include of a layer a library does not link is a compile
# error, and a symbol of one a link error. scripts/check_layers.py checks the same
# rules (and docs/architecture.md's table of them) on the sources directly.

# semloc_public_folder(TARGET FOLDER): FOLDER (relative to the repository root) is the
# one folder TARGET's users may include from; installed under include/semloc/.
function(semloc_public_folder target folder)
  set(root ${PROJECT_BINARY_DIR}/include/${target})
  get_filename_component(parent ${folder} DIRECTORY)
  file(MAKE_DIRECTORY ${root}/${parent})
  if(NOT EXISTS ${root}/${folder})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${root}/${folder} SYMBOLIC)
  endif()
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${root}> $<INSTALL_INTERFACE:include/semloc>)
endfunction()

# semloc_warnings(TARGET): the project's warning flags, on this target only.
function(semloc_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)
endfunction()
