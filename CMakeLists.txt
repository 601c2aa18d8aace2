cmake_minimum_required(VERSION 3.25)
project(mdlc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MDLC_BUILD_TESTS "Build the test suite" ON)

include(GNUInstallDirs)
include(cmake/mdlcSanitizers.cmake)   # MDLC_SANITIZE: before any target, so all get it
include(cmake/dependencies.cmake)
include(cmake/mdlcIncludeRoots.cmake)  # per-library include roots: why, in that file
include(cmake/mdlcVersion.cmake)       # core/version.h
include(cmake/mdlcFuzz.cmake)          # MDLC_FUZZ: libFuzzer targets in tests/fuzz

# Warnings for the project's own code only (linked as $<BUILD_INTERFACE:...>: not installed).
add_library(mdlc_warnings INTERFACE)
target_compile_options(mdlc_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter)

# Layers, one direction of dependency: core (src/) <- mdlc/ <- recon/ <- the program.
# Each library exports only its own include root, so an upward include does not compile.
add_subdirectory(src)
add_subdirectory(mdlc)
add_subdirectory(recon)

# The factory table of integrators, over all layers (shared by the program and the tests).
add_library(mdlc_app STATIC src/app/integrators.cpp)
set_target_properties(mdlc_app PROPERTIES EXPORT_NAME app)
mdlc_include_root(mdlc_app ${CMAKE_SOURCE_DIR}/src app)
target_link_libraries(mdlc_app PUBLIC mdlc_recon mdlc_md mdlc_core
  PRIVATE $<BUILD_INTERFACE:mdlc_warnings>)

# The command-line program: a thin executable over the libraries. cli.cpp dispatches; each
# subcommand may live in its own cmd_<name>.cpp (cli*.cpp and cmd_*.cpp are both globbed);
# render_options.cpp binds the render options `render` and `report` share.
file(GLOB MDLC_CLI_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/app/cli*.cpp ${CMAKE_SOURCE_DIR}/src/app/cmd_*.cpp
  ${CMAKE_SOURCE_DIR}/src/app/render_options.cpp)
# The subcommands are a static library of their own, so that the program and the CLI fuzz
# target (tests/fuzz) link one compilation of them. CLI11 (Debian's 2.1, header-only) costs
# about 7 s of parsing in every file that includes it, so the library is a unity build: its
# files are compiled in two batches instead of one by one (CI's build time, README).
add_library(mdlc_commands STATIC ${MDLC_CLI_SOURCES})
set_target_properties(mdlc_commands PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
target_link_libraries(mdlc_commands PUBLIC mdlc_app mdlc_recon mdlc_md mdlc_core CLI11::CLI11
  PRIVATE $<BUILD_INTERFACE:mdlc_warnings>)
add_executable(mdlc_cli src/app/main.cpp)
set_target_properties(mdlc_cli PROPERTIES OUTPUT_NAME mdlc EXPORT_NAME mdlc
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(mdlc_cli PRIVATE mdlc_commands $<BUILD_INTERFACE:mdlc_warnings>)

# cmake --install: bin/mdlc, the static libraries, include/mdlc/<folder>/*.h, lib/cmake/mdlc.
include(cmake/mdlcInstall.cmake)

if(MDLC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(tests/fuzz)  # fuzz targets' corpus replays (and the fuzzers: MDLC_FUZZ)
  # Checks of the build itself: layering of the include roots, the installed package.
  add_subdirectory(tests/build_checks)
endif()
