#!/usr/bin/env bash
# The README's second command: set up, build, run every test (labels unit, kernel, validation).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
