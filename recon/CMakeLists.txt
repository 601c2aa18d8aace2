# mdlc_recon: reconstruction cuts. Builds on mdlc_md and mdlc_core.
# Exports build/include/mdlc_recon (recon/ only): code here cannot see app/.
file(GLOB MDLC_RECON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mdlc_recon STATIC ${MDLC_RECON_SOURCES})
set_target_properties(mdlc_recon PROPERTIES EXPORT_NAME recon)
mdlc_include_root(mdlc_recon ${CMAKE_SOURCE_DIR} recon)
target_link_libraries(mdlc_recon PUBLIC mdlc_md mdlc_core PRIVATE $<BUILD_INTERFACE:mdlc_warnings>)
