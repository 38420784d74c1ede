#!/usr/bin/env bash
# Installs what is missing and builds fdemcl into build/ (incremental: quick when up to date).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
[ -f build/build.ninja ] || cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build
