# mdlc_recon: reconstruction cuts. Builds on mdlc_md and mdlc_core.
file(GLOB MDLC_RECON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mdlc_recon STATIC ${MDLC_RECON_SOURCES})
target_include_directories(mdlc_recon PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mdlc_recon PUBLIC mdlc_md mdlc_core PRIVATE mdlc_warnings)
