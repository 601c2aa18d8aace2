# cmake --install: the program, the static libraries, their headers and a CMake package.
#
#   bin/mdlc
#   lib/libmdlc_{core,md,recon,app}.a
#   lib/mdlc/mdlc_oiio.so              (OpenImageIO's module, loaded at run time)
#   include/mdlc/<folder>/*.h          (core's folders, mdlc/, recon/, app/; core/version.h)
#   lib/cmake/mdlc/mdlcConfig.cmake, mdlcConfigVersion.cmake, mdlcTargets*.cmake,
#                  mdlcPackagingCatches.cmake
#
# find_package(mdlc CONFIG) gives mdlc::core, mdlc::md, mdlc::recon, mdlc::app (static) and
# mdlc::mdlc (the program). Headers are installed by mdlc_include_root (mdlcIncludeRoots.cmake)
# and mdlc_add_version_header (mdlcVersion.cmake), next to where each folder is declared.
include(CMakePackageConfigHelpers)

set(MDLC_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/mdlc)

install(TARGETS mdlc_core mdlc_md mdlc_recon mdlc_app mdlc_cli
  EXPORT mdlcTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# OpenImageIO's module, loaded at run time (src/image/oiio_module.h): lib/mdlc/mdlc_oiio.so.
install(TARGETS mdlc_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/mdlc)
install(EXPORT mdlcTargets NAMESPACE mdlc:: DESTINATION ${MDLC_INSTALL_CMAKEDIR})

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/mdlcConfig.cmake.in
  ${CMAKE_BINARY_DIR}/cmake/mdlcConfig.cmake
  INSTALL_DESTINATION ${MDLC_INSTALL_CMAKEDIR})
# 0.x: a minor release may break the interface, so only the same major.minor is compatible.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/mdlcConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES
  ${CMAKE_BINARY_DIR}/cmake/mdlcConfig.cmake
  ${CMAKE_BINARY_DIR}/cmake/mdlcConfigVersion.cmake
  ${CMAKE_CURRENT_LIST_DIR}/mdlcPackagingCatches.cmake
  DESTINATION ${MDLC_INSTALL_CMAKEDIR})
