# mdlc_md: multidimensional lightcuts (gather trees, product-graph cuts). Builds on mdlc_core.
# Exports build/include/mdlc_md (mdlc/ only): code here sees core through linking it, and cannot
# see recon/ or app/.
file(GLOB MDLC_MD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mdlc_md STATIC ${MDLC_MD_SOURCES})
set_target_properties(mdlc_md PROPERTIES EXPORT_NAME md)
mdlc_include_root(mdlc_md ${CMAKE_SOURCE_DIR} mdlc)
target_link_libraries(mdlc_md PUBLIC mdlc_core PRIVATE $<BUILD_INTERFACE:mdlc_warnings>)
