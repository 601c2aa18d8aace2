# mdlc_core: math, scene description and glTF loading, render scene, Embree, light points,
# gather points, shading, image I/O, statistics, the brute-force and lightcuts integrators, and
# the render job (job/). src/app/ is not core: it is the program, above every layer (top level).
#
# A new folder is added to this list; CONFIGURE_DEPENDS re-globs on every build, so new
# sources in a listed folder trigger a reconfigure by themselves.
set(MDLC_CORE_FOLDERS core scene render light gather image integrator job)
set(_globs)
foreach(folder IN LISTS MDLC_CORE_FOLDERS)
  list(APPEND _globs ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
endforeach()
file(GLOB_RECURSE MDLC_CORE_SOURCES CONFIGURE_DEPENDS ${_globs})
# OpenImageIO's module is not core: it is a shared object of its own (below).
list(FILTER MDLC_CORE_SOURCES EXCLUDE REGEX "/image/oiio_module\\.cpp$")
add_library(mdlc_core STATIC ${MDLC_CORE_SOURCES})
# Under CMAKE_UNITY_BUILD (the sanitizer builds, scripts/sanitize.sh): the file that compiles
# tinygltf's implementation must see the header first, alone.
set_source_files_properties(scene/gltf/gltf_loader.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
set_target_properties(mdlc_core PROPERTIES EXPORT_NAME core)
# Exports build/include/mdlc_core (the folders above, not src/, which also holds app/).
mdlc_include_root(mdlc_core ${CMAKE_CURRENT_SOURCE_DIR} ${MDLC_CORE_FOLDERS})
mdlc_add_version_header(mdlc_core)  # core/version.h, generated
target_link_libraries(mdlc_core
  PUBLIC glm::glm TBB::tbb nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE embree OpenEXR::OpenEXR PkgConfig::OCIO TinyGLTF::TinyGLTF ${CMAKE_DL_LIBS}
          $<BUILD_INTERFACE:mdlc_warnings>)

# OpenImageIO's module (image/oiio_module.h): PNG writing and every image format but EXR, in a
# shared object that image_io.cpp loads with dlopen the first time it needs it, so that a process
# that reads and writes only EXR never loads OpenImageIO's 260 libraries (0.3-0.5 s and 120 MB at
# start-up). Built into lib/mdlc/ next to bin/, where the program and the tests find it; its
# build-tree and installed paths are compiled in as the fallbacks.
add_library(mdlc_oiio MODULE image/oiio_module.cpp)
set_target_properties(mdlc_oiio PROPERTIES PREFIX "" OUTPUT_NAME mdlc_oiio
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/mdlc)
target_include_directories(mdlc_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mdlc_oiio PRIVATE OpenImageIO::OpenImageIO $<BUILD_INTERFACE:mdlc_warnings>)
add_dependencies(mdlc_core mdlc_oiio)
target_compile_definitions(mdlc_core PRIVATE
  MDLC_OIIO_MODULE_BUILD_PATH="${CMAKE_BINARY_DIR}/lib/mdlc/mdlc_oiio.so"
  MDLC_OIIO_MODULE_INSTALL_PATH="${CMAKE_INSTALL_FULL_LIBDIR}/mdlc/mdlc_oiio.so")
# MDLC_SOURCE_DIR names this checkout: build tree only, never part of the installed interface.
target_compile_definitions(mdlc_core PUBLIC GLM_FORCE_XYZW_ONLY
  $<BUILD_INTERFACE:MDLC_SOURCE_DIR="${CMAKE_SOURCE_DIR}">)
