#!/usr/bin/env bash
# scripts/fuzz.sh TARGET SECONDS [LIBFUZZER-OPTION...]
#
# Builds the libFuzzer program fuzz_TARGET (TARGET: gltf, envmap or cli; tests/fuzz/, and
# docs/fuzzing.md) with clang, ASan and UBSan, and fuzzes it for SECONDS seconds. Exit status:
# 0 when the campaign ends without a finding; non-zero on any crash, sanitizer report, leak,
# timeout (one input > 10 s) or out-of-memory (> 2 GiB RSS), or when the build fails. The
# input that failed is left in $BUILD_DIR/fuzz/artifacts/TARGET/ (crash-*, leak-*, timeout-*,
# oom-*); a fixed one belongs in tests/fuzz/regress/TARGET/.
#
# Output is short, for CI logs: one line for the build, libFuzzer's final statistics, and on a
# finding the end of libFuzzer's log (the whole log: $BUILD_DIR/fuzz/TARGET.log).
#
# The working corpus ($BUILD_DIR/fuzz/corpus/TARGET/) persists between runs and grows; it is
# seeded from tests/fuzz/seeds/TARGET/, tests/fuzz/regress/TARGET/ and, for gltf, the scenes and
# test fixtures under 16 KiB; inputs are capped at 8 KiB (-max_len: larger ones slow every
# execution; the replay test runs the large files whole).
# Extra arguments go to libFuzzer, e.g. -runs=1000000 or -jobs=2.
#
# Environment: MDLC_FUZZ_BUILD_DIR (default build-asan, the ASan+UBSan build of
# scripts/sanitize.sh), CCACHE_DIR as for any build.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
# Packages only (clang, libFuzzer, the sanitizer runtimes): this script builds its own tree.
MDLC_SETUP_PACKAGES_ONLY=1 bash scripts/setup.sh

if [ $# -lt 2 ]; then
    echo "usage: scripts/fuzz.sh TARGET SECONDS [LIBFUZZER-OPTION...]  (TARGET: gltf envmap cli)" >&2
    exit 2
fi
TARGET=$1
SECONDS_=$2
shift 2
case $TARGET in gltf | envmap | cli) ;; *)
    echo "fuzz.sh: unknown target '$TARGET' (gltf, envmap or cli)" >&2
    exit 2
    ;;
esac
case $SECONDS_ in '' | *[!0-9]*)
    echo "fuzz.sh: SECONDS must be a whole number, not '$SECONDS_'" >&2
    exit 2
    ;;
esac

BUILD_DIR=${MDLC_FUZZ_BUILD_DIR:-build-asan}
case $BUILD_DIR in /*) ;; *) BUILD_DIR=$ROOT/$BUILD_DIR ;; esac
# The fuzz build is the ASan+UBSan build of scripts/sanitize.sh (build-asan/, configured the
# same way whichever script comes first), so CI compiles that tree once for both.
SANITIZE_ARGS=(-DMDLC_SANITIZE=address,undefined -DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1
    -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=8)
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
FUZZ_DIR=$BUILD_DIR/fuzz
mkdir -p "$FUZZ_DIR"
BUILD_LOG=$FUZZ_DIR/build-$TARGET.log
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
    cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" \
        -DMDLC_FUZZ=ON "${SANITIZE_ARGS[@]}" >"$BUILD_LOG" 2>&1 ||
        { tail -n 40 "$BUILD_LOG"; echo "fuzz.sh: configure failed ($BUILD_LOG)" >&2; exit 1; }
fi
if ! cmake --build "$BUILD_DIR" --target "fuzz_$TARGET" -j"${MDLC_FUZZ_BUILD_JOBS:-2}" \
    >>"$BUILD_LOG" 2>&1; then
    grep -E "error|Error" "$BUILD_LOG" | head -n 40
    echo "fuzz.sh: build of fuzz_$TARGET failed ($BUILD_LOG)" >&2
    exit 1
fi
echo "fuzz.sh: built $BUILD_DIR/tests/fuzz/fuzz_$TARGET"

# --- Corpus ------------------------------------------------------------------------------------
CORPUS=$FUZZ_DIR/corpus/$TARGET
ARTIFACTS=$FUZZ_DIR/artifacts/$TARGET
mkdir -p "$CORPUS" "$ARTIFACTS"
# Absolute paths: a target may change its working folder (fuzz_cli does) before libFuzzer
# reads the corpora.
SEEDS=("$ROOT/tests/fuzz/seeds/$TARGET" "$ROOT/tests/fuzz/regress/$TARGET")
OPTS=(-max_len=8192)
case $TARGET in
gltf)
    mkdir -p "$FUZZ_DIR/seeds-gltf"
    find "$ROOT/scenes" "$ROOT/tests/data" -type f \( -name '*.gltf' -o -name '*.glb' \) -size -16k \
        -exec cp -f {} "$FUZZ_DIR/seeds-gltf/" \;
    SEEDS+=("$FUZZ_DIR/seeds-gltf")
    OPTS+=(-dict=$ROOT/tests/fuzz/gltf.dict)
    ;;
envmap) OPTS+=(-dict=$ROOT/tests/fuzz/envmap.dict) ;;
cli) OPTS=(-max_len=4096 -dict=$ROOT/tests/fuzz/cli.dict) ;;
esac

# --- Run ---------------------------------------------------------------------------------------
LOG=$FUZZ_DIR/$TARGET.log
# A leak is a finding (detect_leaks); UBSan stops at the first report (-fno-sanitize-recover and
# halt_on_error). -close_fd_mask=3 silences the code's own stdout/stderr (every refused input
# has its warning and error line); libFuzzer and the sanitizers still report on a duplicate of
# stderr.
# intercept_tls_get_addr=0: as in scripts/sanitize.sh (LeakSanitizer and the dynamic TLS of
# OpenImageIO's module, which the envmap target loads for its HDR inputs).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:symbolize=1:intercept_tls_get_addr=0}
# Leaks inside dependencies, each suppression with the dependency's bug: scripts/sanitizers/lsan.supp.
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$ROOT/scripts/sanitizers/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
"$BUILD_DIR/tests/fuzz/fuzz_$TARGET" "${OPTS[@]}" \
    -max_total_time="$SECONDS_" -timeout=10 -rss_limit_mb=2048 -close_fd_mask=3 \
    -print_final_stats=1 -artifact_prefix="$ARTIFACTS/" "$@" \
    "$CORPUS" "${SEEDS[@]}" >"$LOG" 2>&1 || status=$?

grep -E '^(#[0-9]+[[:space:]]+(INITED|DONE)|stat::(number_of_executed_units|peak_rss_mb|new_units_added))' \
    "$LOG" | sed "s/^/fuzz.sh: $TARGET: /" || true
if [ $status -ne 0 ]; then
    echo "---- end of $LOG ----"
    tail -n 60 "$LOG"
    echo "fuzz.sh: $TARGET: FINDING (exit status $status); input in $ARTIFACTS/" >&2
    exit $status
fi
echo "fuzz.sh: $TARGET: ${SECONDS_} s, no crash, leak or timeout"
