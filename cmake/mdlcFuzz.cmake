# libFuzzer targets (tests/fuzz/, docs/fuzzing.md).
#
# MDLC_FUZZ=ON (clang only) instruments all of the project's code for libFuzzer's coverage
# feedback (-fsanitize=fuzzer-no-link: compile and link flags of every target, so a test
# executable linking the instrumented libraries gets the coverage callbacks from libFuzzer's
# no-main runtime) and builds one libFuzzer executable fuzz_<name> per target in tests/fuzz/.
# Sanitizers are not set here: the fuzz build is configured with them (scripts/fuzz.sh).
#
# Whatever MDLC_FUZZ says, each target's LLVMFuzzerTestOneInput is also built with
# tests/fuzz/replay_main.cpp into fuzz_<name>_replay, a plain program that runs every file of
# the target's seed and regression corpora through it; ctest runs it (label unit), so inputs
# that once crashed keep being checked in the default (g++) build.
option(MDLC_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)

if(MDLC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MDLC_FUZZ=ON needs clang (libFuzzer); CMAKE_CXX_COMPILER is "
                        "${CMAKE_CXX_COMPILER_ID}. Configure with -DCMAKE_CXX_COMPILER=clang++.")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  add_link_options(-fsanitize=fuzzer-no-link)
endif()

# mdlc_add_fuzz_target(NAME SOURCES src... LIBS lib... CORPORA dir...)
#   fuzz_NAME_replay (always) and fuzz_NAME (MDLC_FUZZ only) from SOURCES, linked with LIBS;
#   the ctest fuzz_replay_NAME replays every file under CORPORA (directories, recursively).
function(mdlc_add_fuzz_target name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;LIBS;CORPORA")
  add_executable(fuzz_${name}_replay ${CMAKE_SOURCE_DIR}/tests/fuzz/replay_main.cpp
                                     ${arg_SOURCES})
  target_link_libraries(fuzz_${name}_replay PRIVATE ${arg_LIBS} mdlc_warnings)
  add_test(NAME fuzz_replay_${name} COMMAND fuzz_${name}_replay ${arg_CORPORA})
  # In a sanitizer build the replay meets the dependencies' known leaks (scripts/sanitizers/lsan.supp,
  # each with its bug); elsewhere LSAN_OPTIONS is ignored.
  set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS unit TIMEOUT 60 ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/scripts/sanitizers/lsan.supp:print_suppressions=0")
  if(MDLC_FUZZ)
    add_executable(fuzz_${name} ${arg_SOURCES})
    target_link_libraries(fuzz_${name} PRIVATE ${arg_LIBS} mdlc_warnings)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()
