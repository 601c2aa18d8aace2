find_package(GTest REQUIRED)
include(GoogleTest)

# Each tests/<name>_test.cpp is one executable; tests/fixtures.* is shared by all of them.
# Label: "unit" by default; files named *_slow_test.cpp get "slow" (not in the default run).
file(GLOB MDLC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB MDLC_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(mdlc_test_support STATIC ${MDLC_TEST_SUPPORT})
target_link_libraries(mdlc_test_support PUBLIC mdlc_app mdlc_recon mdlc_md mdlc_core GTest::gtest)
target_include_directories(mdlc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
target_compile_definitions(mdlc_test_support PUBLIC
  MDLC_BINARY="$<TARGET_FILE:mdlc_cli>"
  MDLC_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes"
  MDLC_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared")
foreach(src ${MDLC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mdlc_test_support GTest::gtest_main mdlc_warnings)
  add_dependencies(${name} mdlc_cli)
  if(name MATCHES "_slow_test$")
    set(label slow)
  else()
    set(label unit)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endforeach()
