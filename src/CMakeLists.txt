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
  PRIVATE embree OpenImageIO::OpenImageIO OpenEXR::OpenEXR PkgConfig::OCIO TinyGLTF::TinyGLTF
          $<BUILD_INTERFACE:mdlc_warnings>)
# MDLC_SOURCE_DIR names this checkout: build tree only, never part of the installed interface.
target_compile_definitions(mdlc_core PUBLIC GLM_FORCE_XYZW_ONLY
  $<BUILD_INTERFACE:MDLC_SOURCE_DIR="${CMAKE_SOURCE_DIR}">)
