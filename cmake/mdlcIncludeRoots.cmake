# One include root per library, so the build itself rejects an upward include.
#
# The sources spell their includes by folder: "core/color.h", "integrator/lightcuts.h",
# "mdlc/gather_tree.h", "recon/...", "app/integrators.h". In the source tree those folders share
# parents: src/ holds core's folders *and* app/, the repository root holds mdlc/ and recon/. An
# include directory names a parent, so exporting src/ or the root (as the layers used to) makes
# every layer's headers visible to every other layer, and nothing stops mdlc/ from including
# "recon/..." or core from including "app/...".
#
# Mechanism: each library gets its own root in the build tree, holding only its own folders as
# symbolic links to the source folders,
#
#   build/include/mdlc_core/{core,scene,render,light,gather,image,integrator,job} -> src/<folder>
#   build/include/mdlc_md/mdlc       -> mdlc/
#   build/include/mdlc_recon/recon   -> recon/
#   build/include/mdlc_app/app       -> src/app
#
# and exports only that root (PUBLIC, build tree only; installed targets use include/mdlc). A
# library sees a lower layer's root only because it links that layer, so an upward include is a
# compile error ("No such file or directory"). tests/build_checks/ proves it both ways.
#
# Why links to whole folders, rather than
#  - one include directory per folder: "core/color.h" needs a directory that *contains* core/;
#  - copying headers into the build tree: copies go stale between configure and build, need a
#    copy step per edit, and send "go to definition" to the copy;
#  - moving the sources into per-library trees (src/core/include/core/...): every #include and
#    every open branch would have to change.
# A folder link is live: a header edited or added in the source is seen at once, with no copy
# and no reconfigure; a folder that does not exist yet (src/job) is a dangling link that starts
# working the moment the folder appears. Ninja's stat follows the link, so header edits still
# rebuild their dependents. Header-to-header includes behave as before: a quoted include is first
# looked up next to the including file -- "core/x.h" is not found inside core/ itself and falls
# through to the roots; a same-folder "x.h" resolves through the link to the real folder. (That
# first lookup also means a relative spelling such as "../app/x.h" is not stopped by the roots;
# the sources do not use one.) #pragma once is safe when one header is reached both through a
# link and directly (tests add src/ themselves): GCC and Clang identify the file, not the path.
# Cost: the build tree needs a filesystem with symbolic links (any Linux or macOS one).
#
# Never write a generated file under these roots: a path under a link is a path in the source
# tree. Generated headers (core/version.h) go to build/generated/<library>/ (mdlcVersion.cmake).
include_guard(GLOBAL)
include(GNUInstallDirs)

set(MDLC_INCLUDE_ROOTS_DIR ${CMAKE_BINARY_DIR}/include)
# Installed headers: include/mdlc/<folder>/..., and include/mdlc is every installed target's
# include directory, so the spellings are the same for a downstream project.
set(MDLC_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/mdlc)

# mdlc_include_root(<target> <source parent> <folder>...)
# Makes build/include/<target>/<folder> -> <source parent>/<folder> for each folder (existing or
# not), exports that root from <target>, and installs the folders' headers.
function(mdlc_include_root target parent)
  set(root ${MDLC_INCLUDE_ROOTS_DIR}/${target})
  file(MAKE_DIRECTORY ${root})
  # Drop links left by an earlier configure for folders no longer listed.
  file(GLOB stale LIST_DIRECTORIES true RELATIVE ${root} ${root}/*)
  foreach(entry IN LISTS stale)
    if(NOT entry IN_LIST ARGN AND IS_SYMLINK ${root}/${entry})
      file(REMOVE ${root}/${entry})
    endif()
  endforeach()
  foreach(folder IN LISTS ARGN)
    # CREATE_LINK replaces an existing link, so a moved source tree is picked up on reconfigure.
    file(CREATE_LINK ${parent}/${folder} ${root}/${folder} RESULT result SYMBOLIC)
    if(NOT result EQUAL 0)
      message(FATAL_ERROR "mdlc: cannot create the symbolic link ${root}/${folder} -> "
        "${parent}/${folder} (${result}); the per-library include roots need a build directory "
        "on a filesystem with symbolic links (see cmake/mdlcIncludeRoots.cmake).")
    endif()
    install(DIRECTORY ${parent}/${folder} DESTINATION ${MDLC_INSTALL_INCLUDEDIR} OPTIONAL
      FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp" PATTERN "*.inl")
  endforeach()
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${root}> $<INSTALL_INTERFACE:${MDLC_INSTALL_INCLUDEDIR}>)
endfunction()
