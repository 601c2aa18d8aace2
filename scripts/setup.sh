#!/usr/bin/env bash
# Installs every package mdlc needs (Debian 12), configures and builds a Release build in build/
# (with MDLC_SETUP_PACKAGES_ONLY=1, the packages only).
# Idempotent: packages already present are not reinstalled and the build is incremental.
# Runs apt-get as root (directly, or through sudo when not root).
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake ninja-build pkg-config python3
  libembree-dev libopenimageio-dev openimageio-tools libopenexr-dev
  libopencolorio-dev libtinygltf-dev libglm-dev libtbb-dev
  libgtest-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev
  slurm-wlm munge
  # scripts/sanitize.sh: clang++ with its sanitizer runtimes, llvm-symbolizer for the stacks
  clang libclang-rt-14-dev llvm
  # scripts/fuzz.sh: libFuzzer
  libfuzzer-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# MDLC_SETUP_PACKAGES_ONLY=1: the packages alone, no build (scripts/sanitize.sh builds its own).
if [ "${MDLC_SETUP_PACKAGES_ONLY:-0}" = 1 ]; then exit 0; fi

BUILD_DIR=${MDLC_BUILD_DIR:-build}
# Unity builds of the libraries (8 sources per unit; not the test files): a build from scratch,
# as on a new machine or in CI, compiles in about half the CPU time. MDLC_UNITY=OFF for
# one object per source (quicker rebuilds while editing one file).
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_UNITY_BUILD="${MDLC_UNITY:-ON}" -DCMAKE_UNITY_BUILD_BATCH_SIZE=8 >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
echo "setup: built $BUILD_DIR/bin/mdlc" >&2
