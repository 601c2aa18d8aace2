# core/version.h: kVersion from project(VERSION), kGitCommit from git at configure time.
#
# Generated into build/generated/mdlc_core/core/version.h -- a root of its own, because
# build/include/mdlc_core/core is a link to src/core (see mdlcIncludeRoots.cmake) and writing
# there would write into the source tree. mdlc_core exports the generated root next to its
# include root; the header is installed as include/mdlc/core/version.h.
include_guard(GLOBAL)

set(MDLC_GIT_COMMIT unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  # Only when the source tree itself is the checkout (not a tarball unpacked inside another repo).
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --show-toplevel --short HEAD
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    OUTPUT_VARIABLE _mdlc_git RESULT_VARIABLE _mdlc_git_result
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_mdlc_git_result EQUAL 0)
    string(REPLACE "\n" ";" _mdlc_git "${_mdlc_git}")
    list(LENGTH _mdlc_git _mdlc_git_n)
    if(_mdlc_git_n EQUAL 2)
      list(GET _mdlc_git 0 _mdlc_git_top)
      list(GET _mdlc_git 1 _mdlc_git_commit)
      file(REAL_PATH "${_mdlc_git_top}" _mdlc_git_top)
      file(REAL_PATH "${PROJECT_SOURCE_DIR}" _mdlc_src)
      if(_mdlc_git_top STREQUAL _mdlc_src AND _mdlc_git_commit MATCHES "^[0-9a-f]+$")
        set(MDLC_GIT_COMMIT ${_mdlc_git_commit})
      endif()
    endif()
  endif()
endif()

set(MDLC_GENERATED_INCLUDE_DIR ${CMAKE_BINARY_DIR}/generated/mdlc_core)
configure_file(${CMAKE_CURRENT_LIST_DIR}/version.h.in ${MDLC_GENERATED_INCLUDE_DIR}/core/version.h
  @ONLY)
message(STATUS "mdlc ${PROJECT_VERSION} (commit ${MDLC_GIT_COMMIT})")

# mdlc_add_version_header(<target>): export the generated root from <target>, install the header.
function(mdlc_add_version_header target)
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${MDLC_GENERATED_INCLUDE_DIR}>)
  install(FILES ${MDLC_GENERATED_INCLUDE_DIR}/core/version.h
    DESTINATION ${MDLC_INSTALL_INCLUDEDIR}/core)
endfunction()
