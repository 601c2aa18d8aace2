find_package(GTest REQUIRED)
include(GoogleTest)

# Each tests/<name>_test.cpp belongs to one of three executables by its label (below):
# tests/unit_tests, tests/cli_tests and tests/accuracy_tests; bounds_test.cpp is an executable
# of its own (tests/bounds_test), built again as tests/bounds_slow_test. Few executables, because
# each one links the whole renderer and gtest_discover_tests runs it once per label at build
# time: 28 executables were 28 links and ~100 runs, a third of CI's build time under ASan.
# ctest runs every test in its own process all the same (Suite.Test, --gtest_filter), so one
# test file's globals cannot leak into another's. The test files share one precompiled header
# (gtest, the support headers, the standard library), tests/test_pch.h.
# tests/support/*.cpp (scratch dirs, running the mdlc program, scene builders, glTF fixtures) is
# a static library shared by all of them, and tests/data/ holds the files they read (the Khronos
# samples, with their licences).
#
# Labels, each with its own per-test TIMEOUT (seconds):
#   unit      fast tests of one module (values, invariants, formulas)                   60
#   cli       tests that run the built mdlc program                                     300
#   accuracy  a renderer's or bound's output against brute force or a closed form      300
#   slow      the long randomised trials (not in the default run, scripts/test.sh)      1800
#   slurm     mdlc farm through a one-node Slurm cluster the test starts and stops       300
#             (tests/slurm/farm_slurm_test.py; needs root, slurm-wlm and munge from
#             scripts/setup.sh; skipped where the cluster cannot start, a failure under CI=1)
#   threads   renders the same thing with 1 and with 2 threads and compares (determinism 300
#             for any thread count); the ThreadSanitizer run is these (scripts/sanitize.sh)
# A test file has one label (MDLC_TEST_LABEL_<name> below, "unit" if none), except that the
# tests named *Threads* or *ThreadCount* (gtest's full Suite.Test name) are "threads" in any
# executable but a slow one, and within the unit executable the other tests named *Cli* are "cli"
# and those named *BruteForce* are "accuracy". bounds_slow_test is bounds_test.cpp built again
# with 10x the trials. Under a sanitizer (MDLC_SANITIZE, cmake/mdlcSanitizers.cmake) every
# TIMEOUT is multiplied by MDLC_SANITIZE_TIMEOUT_FACTOR.
set(MDLC_TEST_TIMEOUT_unit 60)
set(MDLC_TEST_TIMEOUT_cli 300)
set(MDLC_TEST_TIMEOUT_accuracy 300)
set(MDLC_TEST_TIMEOUT_slow 1800)
set(MDLC_TEST_TIMEOUT_slurm 300)
set(MDLC_TEST_TIMEOUT_threads 300)
set(MDLC_TEST_LABEL_cli_animation_test cli)
set(MDLC_TEST_LABEL_cli_badinput_test cli)
set(MDLC_TEST_LABEL_cli_batch_test cli)
set(MDLC_TEST_LABEL_cli_options_test cli)
set(MDLC_TEST_LABEL_cli_signal_test cli)
set(MDLC_TEST_LABEL_lightcuts_test accuracy)
set(MDLC_TEST_LABEL_mdlc_test accuracy)
set(MDLC_TEST_LABEL_motion_blur_test accuracy)
set(MDLC_TEST_LABEL_render_analytic_test accuracy)
set(MDLC_TEST_LABEL_recon_test accuracy)

# The test executables' own code and tests/support (fixtures, scene builders, assertions, the
# loops over a few pixels that compare images) are compiled at MDLC_TEST_OPT rather than the
# build type's level (Release's -O3): what the tests exercise is the renderer, in the libraries,
# which keep the build type's, and the test files are half of a build's compile time. -O1 left
# the default suite's times within the machine's noise (docs/reliability.md, "CI").
# bounds_test keeps the build type's level: its randomised trials run the header-inline bound
# kernels millions of times. Under a sanitizer (built at -O1) nothing is changed: -O0 there
# saved 40% of a test file's compile but made the ASan suite take 442 s instead of 240 s,
# since the fixtures and the inline renderer code they instantiate ran unoptimised under ASan.
if(MDLC_SANITIZE STREQUAL "")
  set(_mdlc_test_opt "-O1")
else()
  set(_mdlc_test_opt "")
endif()
set(MDLC_TEST_OPT "${_mdlc_test_opt}" CACHE STRING
  "Optimisation flag of the test executables' own code (empty: the build type's)")

file(GLOB MDLC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB MDLC_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(mdlc_test_support STATIC ${MDLC_TEST_SUPPORT})
target_link_libraries(mdlc_test_support PUBLIC mdlc_app mdlc_recon mdlc_md mdlc_core GTest::gtest)
target_include_directories(mdlc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
if(MDLC_TEST_OPT)
  target_compile_options(mdlc_test_support PRIVATE ${MDLC_TEST_OPT})
endif()
target_compile_definitions(mdlc_test_support PUBLIC
  MDLC_BINARY="$<TARGET_FILE:mdlc_cli>"
  MDLC_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes"
  MDLC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# gtest_discover_tests for `name`, with the test filter `filter`, under `label`.
function(mdlc_discover_tests name label filter)
  math(EXPR timeout "${MDLC_TEST_TIMEOUT_${label}} * ${MDLC_SANITIZE_TIMEOUT_FACTOR}")
  gtest_discover_tests(${name} TEST_FILTER "${filter}" DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${label} TIMEOUT ${timeout})
endfunction()

# One executable `name` from the sources `srcs`, its tests labelled `label` as above, with its
# own compilation of the precompiled header (CMake 3.25's REUSE_FROM between these targets fails
# to generate on a fresh configure: "Unable to resolve full path of PCH-header").
function(mdlc_add_test name label srcs)
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE mdlc_test_support GTest::gtest_main mdlc_warnings)
  target_precompile_headers(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test_pch.h)
  if(MDLC_TEST_OPT AND NOT name MATCHES "^bounds")
    target_compile_options(${name} PRIVATE ${MDLC_TEST_OPT})
  endif()
  # Test files are not unity-built (CMAKE_UNITY_BUILD, scripts/sanitize.sh): each keeps its own
  # file-local helpers (kPos, lum, Rng, readBytes, ...), which would collide in one unit.
  set_target_properties(${name} PROPERTIES UNITY_BUILD OFF)
  add_dependencies(${name} mdlc_cli)
  # gtest filters: POSITIVE[-NEGATIVE], each a ':'-separated list of patterns.
  set(threads "*Threads*:*ThreadCount*")
  if(label STREQUAL "slow")
    mdlc_discover_tests(${name} slow "*")
  elseif(label STREQUAL "unit")
    mdlc_discover_tests(${name} threads "${threads}")
    mdlc_discover_tests(${name} cli "*Cli*-${threads}")
    mdlc_discover_tests(${name} accuracy "*BruteForce*-*Cli*:${threads}")
    mdlc_discover_tests(${name} unit "*-*Cli*:*BruteForce*:${threads}")
  else()
    mdlc_discover_tests(${name} threads "${threads}")
    mdlc_discover_tests(${name} ${label} "*-${threads}")
  endif()
endfunction()

# Under ThreadSanitizer (scripts/sanitize.sh tsan) only the "threads" tests run, so only the test
# files holding one (a gtest name with Threads or ThreadCount in it) are built, into one
# executable, tests/threads_tests: the TSan tree then compiles the libraries and these few files,
# not the program or the other tests.
if(MDLC_SANITIZE STREQUAL "thread")
  set(_threads_sources "")
  foreach(src ${MDLC_TEST_SOURCES})
    file(STRINGS ${src} _hits REGEX "^TEST(_F|_P)?\\(.*(Threads|ThreadCount)")
    if(_hits)
      list(APPEND _threads_sources ${src})
    endif()
  endforeach()
  if(NOT _threads_sources)
    message(FATAL_ERROR "MDLC_SANITIZE=thread: no test named *Threads* or *ThreadCount* in tests/")
  endif()
  add_executable(threads_tests ${_threads_sources})
  target_link_libraries(threads_tests PRIVATE mdlc_test_support GTest::gtest_main mdlc_warnings)
  target_precompile_headers(threads_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test_pch.h)
  if(MDLC_TEST_OPT)
    target_compile_options(threads_tests PRIVATE ${MDLC_TEST_OPT})
  endif()
  set_target_properties(threads_tests PROPERTIES UNITY_BUILD OFF)
  mdlc_discover_tests(threads_tests threads "*Threads*:*ThreadCount*")
  # The canary (tsan_canary.cpp): a race in a parallel body must still be reported.
  add_executable(tsan_canary tsan_canary.cpp)
  target_link_libraries(tsan_canary PRIVATE mdlc_core mdlc_warnings)
  add_dependencies(threads_tests tsan_canary)
  add_test(NAME TsanCanary.RaceInAParallelBodyIsReported COMMAND tsan_canary)
  set_tests_properties(TsanCanary.RaceInAParallelBodyIsReported PROPERTIES LABELS threads
    TIMEOUT 60 PASS_REGULAR_EXPRESSION "WARNING: ThreadSanitizer: data race.*tsan_canary.cpp")
  return()
endif()

set(MDLC_TEST_LABEL_bounds_test bounds)  # its own executable (docs/bounds.md runs it alone)
foreach(src ${MDLC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  set(label unit)
  if(DEFINED MDLC_TEST_LABEL_${name})
    set(label ${MDLC_TEST_LABEL_${name}})
  endif()
  list(APPEND MDLC_TEST_SOURCES_${label} ${src})
endforeach()
foreach(label unit cli accuracy)
  mdlc_add_test(${label}_tests ${label} "${MDLC_TEST_SOURCES_${label}}")
endforeach()
mdlc_add_test(bounds_test accuracy ${CMAKE_CURRENT_SOURCE_DIR}/bounds_test.cpp)
mdlc_add_test(bounds_slow_test slow ${CMAKE_CURRENT_SOURCE_DIR}/bounds_test.cpp)
target_compile_definitions(bounds_slow_test PRIVATE MDLC_BOUNDS_TRIAL_SCALE=10)

# The micro-benchmarks (tests/bench/micro_bench.cpp, Google Benchmark): bound kernels and whole
# cuts against brute force, as ns per pair. ctest runs a few iterations of each so that they keep
# building and running; their figures go in docs/benchmarks.md, not in assertions.
find_package(benchmark REQUIRED)
add_executable(micro_bench bench/micro_bench.cpp)
target_link_libraries(micro_bench PRIVATE mdlc_test_support benchmark::benchmark mdlc_warnings)
add_test(NAME micro_bench_smoke COMMAND micro_bench --benchmark_min_time=0.001)
math(EXPR _bench_timeout "${MDLC_TEST_TIMEOUT_unit} * ${MDLC_SANITIZE_TIMEOUT_FACTOR}")
set_tests_properties(micro_bench_smoke PROPERTIES LABELS unit TIMEOUT ${_bench_timeout})

find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME farm_slurm_test
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/slurm/farm_slurm_test.py
          $<TARGET_FILE:mdlc_cli> ${CMAKE_SOURCE_DIR}/scenes)
math(EXPR _slurm_timeout "${MDLC_TEST_TIMEOUT_slurm} * ${MDLC_SANITIZE_TIMEOUT_FACTOR}")
set_tests_properties(farm_slurm_test PROPERTIES LABELS slurm TIMEOUT ${_slurm_timeout}
  SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
