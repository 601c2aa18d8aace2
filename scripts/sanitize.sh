#!/usr/bin/env bash
# Builds the project with clang++ under a sanitizer and runs tests there:
#
#   scripts/sanitize.sh asan [ctest args...]   AddressSanitizer + LeakSanitizer +
#                                              UndefinedBehaviorSanitizer, in build-asan/;
#                                              default: the default suite, `-LE 'slow|slurm'`,
#                                              less the bounds trials and build checks (below)
#   scripts/sanitize.sh tsan [ctest args...]   ThreadSanitizer, in build-tsan/; builds only the
#                                              test executables with a "threads" test, and
#                                              runs, by default, `-L threads`
#
# Extra arguments replace the default ctest selection (e.g. `scripts/sanitize.sh asan -R Loader`).
# Any finding fails its test: ASan and TSan stop at the first report (halt_on_error), UBSan is
# built with -fno-sanitize-recover (cmake/mdlcSanitizers.cmake), LeakSanitizer runs at exit.
# Suppressions are for bugs inside a dependency only, each naming that bug:
# scripts/sanitizers/*.supp.
#
# Why not the slurm test under ASan: farm_slurm_test starts a real one-node cluster (munged,
# slurmctld, slurmd) and runs mdlc inside Slurm's job steps, whose output goes to Slurm's log
# files rather than to the test, and it cancels a task at a timed moment; it checks the farm
# through Slurm more than mdlc's own code, which the cli tests run (mdlc farm's dry runs, the task
# command). It has not been tried under ASan: `scripts/sanitize.sh asan -L slurm` would.
#
# Environment: MDLC_SANITIZE_BUILD_DIR (build dir; default build-asan / build-tsan),
# MDLC_CMAKE_ARGS (extra configure arguments, e.g. -DMDLC_FUZZ=ON), CCACHE_DIR (ccache is used
# when installed).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

usage() { echo "usage: scripts/sanitize.sh asan|tsan [ctest args...]" >&2; exit 2; }
[ $# -ge 1 ] || usage
mode=$1
shift

# Packages only (clang, its sanitizer runtimes, llvm-symbolizer and the libraries): this script
# builds its own tree.
MDLC_SETUP_PACKAGES_ONLY=1 bash scripts/setup.sh

supp=$root/scripts/sanitizers
common="print_stacktrace=1:halt_on_error=1:external_symbolizer_path=$(command -v llvm-symbolizer)"
case $mode in
  asan)
    sanitize="address,undefined"
    build_dir=${MDLC_SANITIZE_BUILD_DIR:-build-asan}
    fuzz="-DMDLC_FUZZ=ON"
    targets=()  # everything: the default suite runs every test executable and mdlc
    # Not the *OverRandom* trials (bounds_test's six randomised bound checks: hundreds of
    # thousands of evaluations of the same few functions on fresh values, each a minute or more
    # under ASan for no new code path; the normal suite runs them), nor the measurements that
    # repeat renders the other tests make, to compare costs or average over seeds
    # (*OverRepresentativeSeeds*, *MeanOverSeeds*, *CheaperThan*, *FewerPairsAtTheSameAccuracy*,
    # *DarkPixelsStop*, *ShareMovingLightClusters* and *VarianceStopRuleMeets*, which compare
    # pairs with culling or instant trees on and off, at 1 and 256 gather points, or under the
    # variance, pixel and rss rules: 67 s, 7 s and 41 s under ASan in CI; and recon's
    # accuracy against mdlc at the defaults, *AtTheDefaultsAsAccurate*, three brute-force
    # references of 14M pairs each: 29 s under ASan in CI, where the other recon tests run its
    # code paths;
    # the exhaustive tests cover their code; and the micro-benchmarks' smoke run: 67 s of CPU
    # under ASan in CI), nor build_checks.* (they compile probes and a downstream project: the
    # build, not mdlc's code).
    default_tests=(-LE "slow|slurm"
      -E "OverRandom|OverRepresentativeSeeds|MeanOverSeeds|CheaperThan|FewerPairsAtTheSameAccuracy|DarkPixelsStop|ShareMovingLightClusters|VarianceStopRuleMeets|AtTheDefaultsAsAccurate|micro_bench_smoke|build_checks")
    # intercept_tls_get_addr=0: LLVM 14's LeakSanitizer misreads the dynamic TLS of libraries
    # loaded with dlopen under Debian 12's glibc (OpenImageIO's module, src/image/oiio_module.h:
    # a block "at 0x31c6-0x8000042c8") and its tracer then dies of SIGSEGV at exit, failing every
    # process that wrote a PNG. Without the interception it does not walk dynamic TLS blocks
    # (static TLS and the stacks are still scanned); no leak report has come of that.
    export ASAN_OPTIONS="$common:detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_odr_violation=2:intercept_tls_get_addr=0"
    export UBSAN_OPTIONS="$common:suppressions=$supp/ubsan.supp"
    export LSAN_OPTIONS="suppressions=$supp/lsan.supp"
    ;;
  tsan)
    sanitize="thread"
    build_dir=${MDLC_SANITIZE_BUILD_DIR:-build-tsan}
    fuzz=""
    # tests/threads_tests: under TSan, tests/CMakeLists.txt builds only the test files that hold
    # a "threads" test (a gtest name with Threads or ThreadCount in it), into this executable.
    targets=(threads_tests)
    default_tests=(-L threads)
    export TSAN_OPTIONS="$common:second_deadlock_stack=1:suppressions=$supp/tsan.supp"
    ;;
  *) usage ;;
esac
if [ $# -eq 0 ]; then set -- "${default_tests[@]}"; fi

launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# -O1: the sanitizers' documented level (readable stacks, a fraction of -O3's compile time, and
# still fast enough for the renders); line tables for file:line in the reports come from
# cmake/mdlcSanitizers.cmake. NDEBUG stays off: asserts are checks too. The ASan build also
# builds the libFuzzer targets (MDLC_FUZZ=ON, clang only): scripts/fuzz.sh runs them from the
# same build-asan/, so CI compiles the ASan+UBSan tree once for the suite and the fuzzers.
# shellcheck disable=SC2086  # MDLC_CMAKE_ARGS is a list of arguments
# Unity builds of the libraries (8 sources per unit; the test files are not, tests/CMakeLists.txt):
# these trees are built from scratch in CI, where unity units halved the libraries' compile time
# under TSan (135 s of CPU against 253 s). scripts/fuzz.sh configures build-asan the same way.
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" \
  -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=8 \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1" \
  -DMDLC_SANITIZE="$sanitize" $fuzz ${MDLC_CMAKE_ARGS:-} >/dev/null
if [ ${#targets[@]} -gt 0 ]; then
  cmake --build "$build_dir" -j"$(nproc)" --target "${targets[@]}"
else
  cmake --build "$build_dir" -j"$(nproc)"
fi
echo "sanitize: $mode: ctest $*" >&2
ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)" "$@"
