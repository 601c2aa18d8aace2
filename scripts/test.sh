#!/usr/bin/env bash
# Sets up (installs, builds) and runs the default test suite (ctest label "unit").
# Extra arguments go to ctest, e.g. `scripts/test.sh -L slow` for the heavier comparisons.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
BUILD_DIR=${MDLC_BUILD_DIR:-build}
if [ $# -eq 0 ]; then set -- -L unit; fi
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" --timeout 900 "$@"
