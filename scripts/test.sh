#!/usr/bin/env bash
# Sets up (installs, builds) and runs the default test suite: every ctest label except "slow"
# (unit, cli, accuracy; about 3 minutes on 2 cores). Extra arguments go to ctest instead, e.g.
# `scripts/test.sh -L slow` for the long randomised trials, `scripts/test.sh -L unit` for the
# fast unit tests alone. Each test has its own TIMEOUT (tests/CMakeLists.txt).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
BUILD_DIR=${MDLC_BUILD_DIR:-build}
if [ $# -eq 0 ]; then set -- -LE slow; fi
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" "$@"
