# All dependencies come from Debian 12 packages (scripts/setup.sh installs them).
# The installed package finds the ones its static libraries need again: cmake/mdlcConfig.cmake.in
# (keep the two lists in step).

find_package(embree 3 REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

# The two packaging catches (opencv4 in OpenImageIO's target; OpenColorIO through pkg-config)
# live in cmake/mdlcPackagingCatches.cmake, which is installed with the package config.
include(${CMAKE_CURRENT_LIST_DIR}/mdlcPackagingCatches.cmake)
mdlc_fix_openimageio_target()
mdlc_find_opencolorio(REQUIRED)
