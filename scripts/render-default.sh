#!/usr/bin/env bash
# Sets up (installs, builds) and renders the default scene into out/: an EXR, a PNG preview and
# statistics as JSON.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p out
BUILD_DIR=${MDLC_BUILD_DIR:-build}
"$BUILD_DIR/bin/mdlc" render scenes/default.gltf -o out/default.exr --png out/default.png \
  --stats out/default.json --spp 4 "$@"
