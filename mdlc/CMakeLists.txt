# mdlc_md: multidimensional lightcuts (gather trees, product-graph cuts). Builds on mdlc_core.
file(GLOB MDLC_MD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mdlc_md STATIC ${MDLC_MD_SOURCES})
target_include_directories(mdlc_md PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mdlc_md PUBLIC mdlc_core PRIVATE mdlc_warnings)
