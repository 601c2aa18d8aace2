# MDLC_SANITIZE: build every project target (libraries, the program, the tests, and any fuzz
# target) under a sanitizer. Values:
#   ""                   no sanitizer (default)
#   "address,undefined"  AddressSanitizer (with LeakSanitizer) + UndefinedBehaviorSanitizer
#   "thread"             ThreadSanitizer
# ASan and TSan cannot share a process, and UBSan is only offered with ASan, so these are the only
# accepted values. scripts/sanitize.sh configures build-asan / build-tsan with clang++ and runs
# the tests; any compiler that takes these GCC/Clang flags works (clang++ 14 and g++ 12 do).
#
# The flags go on every target through add_compile_options/add_link_options (this file is included
# from the top CMakeLists.txt before any target), so a static library and the executable it ends
# up in are always instrumented alike. Debian's shared libraries (TBB, Embree, OIIO...) are not
# instrumented: ASan still sees their heap through its malloc interposition, TSan does not see
# their synchronisation (scripts/sanitizers/tsan.supp says what that means for TBB).
#
# MDLC_SANITIZE_TIMEOUT_FACTOR (set here when a sanitizer is on) scales every test's TIMEOUT in
# tests/CMakeLists.txt: instrumented renders are several times slower than the Release build.

set(MDLC_SANITIZE "" CACHE STRING
  "Sanitizers for every target: empty, \"address,undefined\" (ASan+UBSan) or \"thread\" (TSan)")
set_property(CACHE MDLC_SANITIZE PROPERTY STRINGS "" "address,undefined" "thread")

set(MDLC_SANITIZE_TIMEOUT_FACTOR 1)
set(MDLC_SANITIZE_FLAGS "")
if(MDLC_SANITIZE STREQUAL "")
  return()
endif()

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang|GNU")
  message(FATAL_ERROR "MDLC_SANITIZE=${MDLC_SANITIZE} needs clang++ or g++ "
    "(the compiler is ${CMAKE_CXX_COMPILER_ID}); configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

if(MDLC_SANITIZE STREQUAL "address,undefined")
  # -fno-sanitize-recover: a UBSan finding aborts the test (by default UBSan prints and goes on,
  # and the test would pass). ASan always stops at the first error.
  set(_mdlc_san_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined)
  set(MDLC_SANITIZE_TIMEOUT_FACTOR 3)
elseif(MDLC_SANITIZE STREQUAL "thread")
  set(_mdlc_san_flags -fsanitize=thread)
  set(MDLC_SANITIZE_TIMEOUT_FACTOR 10)
else()
  message(FATAL_ERROR "MDLC_SANITIZE is \"${MDLC_SANITIZE}\"; it must be empty, "
    "\"address,undefined\" (ASan+UBSan together) or \"thread\" (TSan alone: it cannot be "
    "combined with ASan, and UBSan is only offered with ASan)")
endif()

# Frame pointers and line tables: readable stacks with file:line in the reports (and fast
# unwinding for ASan's malloc/free stacks) at a fraction of full debug info's compile and link
# time (CI builds this twice). The optimisation level is the build type's.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(_mdlc_san_debug -gline-tables-only)
else()
  set(_mdlc_san_debug -g1)
endif()
add_compile_options(${_mdlc_san_flags} -fno-omit-frame-pointer ${_mdlc_san_debug})
add_link_options(${_mdlc_san_flags})
# The same flags as one string, for a project built against this one's static libraries (they
# need the sanitizer's runtime at link time): tests/build_checks' downstream project.
list(JOIN _mdlc_san_flags " " MDLC_SANITIZE_FLAGS)
message(STATUS "mdlc: sanitizers ${MDLC_SANITIZE} on every target "
  "(test timeouts x${MDLC_SANITIZE_TIMEOUT_FACTOR})")
