# build_checks.install: cmake --install into a temporary prefix, check what was installed, then
# configure, build and run tests/build_checks/downstream against the prefix (and only it).
# cmake -DMDLC_SOURCE_DIR= -DMDLC_BINARY_DIR= -DWORK_DIR= -DDOWNSTREAM_SOURCE_DIR= -DGENERATOR=
#       -DCXX_COMPILER= -DBUILD_TYPE= -DVERSION= -DBINDIR= -DLIBDIR= -DINCLUDEDIR=
#       [-DDOWNSTREAM_FLAGS=] -P install_check.cmake
# (BINDIR, LIBDIR, INCLUDEDIR: the project's, relative to the prefix. DOWNSTREAM_FLAGS: compile
# and link flags for the downstream project, the sanitizer's when the tree is built with
# MDLC_SANITIZE: its static libraries need that runtime.)
cmake_minimum_required(VERSION 3.25)

set(prefix ${WORK_DIR}/prefix)
set(downstream_build ${WORK_DIR}/downstream-build)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(run step)
  message(STATUS "install_check: ${step}: ${ARGN}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result
    OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "install_check: ${step} failed (${result}):\n${out}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

# The tree must be built before it is installed (a no-op when it is up to date).
run(build ${CMAKE_COMMAND} --build ${MDLC_BINARY_DIR})
run(install ${CMAKE_COMMAND} --install ${MDLC_BINARY_DIR} --prefix ${prefix})

# What gets installed.
set(cmakedir ${prefix}/${LIBDIR}/cmake/mdlc)
foreach(f
    ${BINDIR}/mdlc
    ${LIBDIR}/libmdlc_core.a ${LIBDIR}/libmdlc_md.a
    ${LIBDIR}/libmdlc_recon.a ${LIBDIR}/libmdlc_app.a ${LIBDIR}/mdlc/mdlc_oiio.so
    ${INCLUDEDIR}/core/color.h ${INCLUDEDIR}/core/version.h ${INCLUDEDIR}/scene/gltf_loader.h
    ${INCLUDEDIR}/integrator/lightcuts.h ${INCLUDEDIR}/mdlc/gather_tree.h
    ${INCLUDEDIR}/app/integrators.h
    ${LIBDIR}/cmake/mdlc/mdlcConfig.cmake
    ${LIBDIR}/cmake/mdlc/mdlcConfigVersion.cmake
    ${LIBDIR}/cmake/mdlc/mdlcTargets.cmake
    ${LIBDIR}/cmake/mdlc/mdlcPackagingCatches.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "install_check: ${f} was not installed")
  endif()
endforeach()
file(GLOB_RECURSE not_headers ${prefix}/${INCLUDEDIR}/*.cpp ${prefix}/${INCLUDEDIR}/*.txt)
if(not_headers)
  message(FATAL_ERROR "install_check: non-headers installed: ${not_headers}")
endif()
file(STRINGS ${prefix}/${INCLUDEDIR}/core/version.h version_line REGEX "kVersion = ")
if(NOT version_line MATCHES "\"${VERSION}\"")
  message(FATAL_ERROR "install_check: core/version.h does not say ${VERSION}: ${version_line}")
endif()
# The exported targets must not point back into the source or build tree (MDLC_SOURCE_DIR,
# build/include/..., the warnings target are build-tree only).
file(GLOB target_files ${cmakedir}/mdlcTargets*.cmake)
foreach(f IN LISTS target_files)
  file(READ ${f} text)
  foreach(tree ${MDLC_SOURCE_DIR} ${MDLC_BINARY_DIR})
    string(FIND "${text}" "${tree}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "install_check: ${f} mentions ${tree}")
    endif()
  endforeach()
  foreach(word MDLC_SOURCE_DIR mdlc_warnings)
    string(FIND "${text}" "${word}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "install_check: ${f} mentions ${word}")
    endif()
  endforeach()
endforeach()

# The installed program runs.
run(program ${prefix}/${BINDIR}/mdlc methods)

# A downstream project finds the package in the prefix, and nowhere else.
run(downstream-configure ${CMAKE_COMMAND} -S ${DOWNSTREAM_SOURCE_DIR} -B ${downstream_build}
  -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
  "-DCMAKE_CXX_FLAGS=${DOWNSTREAM_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${DOWNSTREAM_FLAGS}")
file(STRINGS ${downstream_build}/CMakeCache.txt mdlc_dir REGEX "^mdlc_DIR:")
string(REGEX REPLACE "^mdlc_DIR:[A-Z]+=" "" mdlc_dir "${mdlc_dir}")
file(REAL_PATH "${mdlc_dir}" mdlc_dir)
file(REAL_PATH "${cmakedir}" cmakedir_real)
if(NOT mdlc_dir STREQUAL cmakedir_real)
  message(FATAL_ERROR "install_check: downstream found mdlc in '${mdlc_dir}', not ${cmakedir}")
endif()
run(downstream-build ${CMAKE_COMMAND} --build ${downstream_build})
run(downstream-run ${downstream_build}/mdlc_downstream ${MDLC_SOURCE_DIR}/scenes/default.gltf)
message(STATUS "install_check: downstream says: ${run_output}")
if(NOT run_output MATCHES "mdlc ${VERSION} .*: [1-9][0-9]* meshes")
  message(FATAL_ERROR "install_check: unexpected downstream output: ${run_output}")
endif()
run(downstream-run-app ${downstream_build}/mdlc_downstream_app ${MDLC_SOURCE_DIR}/scenes/default.gltf)
message(STATUS "install_check: downstream says: ${run_output}")
if(NOT run_output MATCHES "mdlc::app: [1-9][0-9]* integrators")
  message(FATAL_ERROR "install_check: unexpected downstream output: ${run_output}")
endif()
# Passed: the prefix was temporary (on failure it stays in WORK_DIR for a look).
file(REMOVE_RECURSE ${WORK_DIR})
message(STATUS "install_check: passed")
