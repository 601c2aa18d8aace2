# Two catches in Debian 12's packaging of mdlc's dependencies, shared by the build
# (cmake/dependencies.cmake) and the installed package (mdlcConfig.cmake includes its installed
# copy), so a downstream project that links mdlc's static libraries gets the same fixes.
include_guard(GLOBAL)

# Packaging catch 1: OpenImageIO's exported target lists /usr/include/opencv4, which exists only
# when OpenCV's headers are installed; CMake refuses to generate with a missing include dir.
# Call after find_package(OpenImageIO).
macro(mdlc_fix_openimageio_target)
  if(TARGET OpenImageIO::OpenImageIO)
    foreach(_mdlc_prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
      get_target_property(_mdlc_dirs OpenImageIO::OpenImageIO ${_mdlc_prop})
      if(_mdlc_dirs)
        list(FILTER _mdlc_dirs EXCLUDE REGEX "opencv4")
        set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${_mdlc_prop} "${_mdlc_dirs}")
      endif()
    endforeach()
    unset(_mdlc_prop)
    unset(_mdlc_dirs)
  endif()
endmacro()

# Packaging catch 2: OpenColorIO's CMake config computes a wrong prefix; use pkg-config.
# Defines the imported target PkgConfig::OCIO (the name mdlc_core's exported link interface uses).
# Extra arguments go to pkg_check_modules (REQUIRED, QUIET). Sets OCIO_FOUND.
macro(mdlc_find_opencolorio)
  if(TARGET PkgConfig::OCIO)
    set(OCIO_FOUND TRUE)
  else()
    find_package(PkgConfig ${ARGN})
    if(PKG_CONFIG_FOUND)
      pkg_check_modules(OCIO ${ARGN} IMPORTED_TARGET OpenColorIO)
    else()
      set(OCIO_FOUND FALSE)
    endif()
  endif()
endmacro()
