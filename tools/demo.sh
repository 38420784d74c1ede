#!/usr/bin/env bash
# The README's first command: set up, build, run the demo case on the default device.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
./build/host/fdemcl run cases/bar_wave/scene.toml "$@"
