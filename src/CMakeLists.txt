# mdlc_core: math, scene description and glTF loading, render scene, Embree, light points,
# gather points, shading, image I/O, statistics, and the brute-force integrator.
file(GLOB_RECURSE MDLC_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/scene/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/light/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/gather/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/image/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/integrator/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/job/*.cpp)
add_library(mdlc_core STATIC ${MDLC_CORE_SOURCES})
target_include_directories(mdlc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
file(WRITE ${CMAKE_BINARY_DIR}/generated/core/version.h.tmp
  "#pragma once\nnamespace mdlc {\ninline constexpr const char* kVersion = \"${PROJECT_VERSION}\";\ninline constexpr const char* kGitCommit = \"unknown\";\n}\n")
configure_file(${CMAKE_BINARY_DIR}/generated/core/version.h.tmp ${CMAKE_BINARY_DIR}/generated/core/version.h COPYONLY)
target_link_libraries(mdlc_core
  PUBLIC glm::glm TBB::tbb nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE embree OpenImageIO::OpenImageIO OpenEXR::OpenEXR PkgConfig::OCIO TinyGLTF::TinyGLTF
          mdlc_warnings)
target_compile_definitions(mdlc_core PUBLIC GLM_FORCE_XYZW_ONLY
  MDLC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
