# Fuzz targets (docs/fuzzing.md): each LLVMFuzzerTestOneInput is built into fuzz_<name>_replay
# (always; the ctest fuzz_replay_<name> replays the seed and regression corpora) and, with
# MDLC_FUZZ=ON, into the libFuzzer program fuzz_<name> (cmake/mdlcFuzz.cmake). scripts/fuzz.sh
# builds and runs one of them.
#
# Corpora: seeds/<name>/ (committed seeds; the glTF seeds are the samples made self-contained by
# make_seeds.py), regress/<name>/ (every input that once failed, kept for good), and for the
# loader the repository's scenes and test fixtures as they are.

add_library(mdlc_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(mdlc_fuzz_support PUBLIC TBB::tbb mdlc_core PRIVATE mdlc_warnings)

set(_fz ${CMAKE_CURRENT_SOURCE_DIR})
mdlc_add_fuzz_target(gltf SOURCES fuzz_gltf.cpp LIBS mdlc_core mdlc_fuzz_support
  CORPORA ${_fz}/seeds/gltf ${_fz}/regress/gltf ${CMAKE_SOURCE_DIR}/scenes
          ${CMAKE_SOURCE_DIR}/tests/data/gltf-samples)
mdlc_add_fuzz_target(envmap SOURCES fuzz_envmap.cpp LIBS mdlc_core mdlc_fuzz_support
  CORPORA ${_fz}/seeds/envmap ${_fz}/regress/envmap ${CMAKE_SOURCE_DIR}/scenes/sky.exr)
mdlc_add_fuzz_target(cli SOURCES fuzz_cli.cpp LIBS mdlc_commands mdlc_fuzz_support
  CORPORA ${_fz}/seeds/cli ${_fz}/regress/cli)
