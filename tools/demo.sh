#!/usr/bin/env bash
# The README's first command: set up, build, run the demo on the default device: the seed's
# throw-blasting example with detonation gas, the stress-wave-only run beside it for the
# comparison figures, then the figures (results/throw_blast/figures/). Extra arguments go to
# both runs (e.g. --device cpu).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
out=results/throw_blast
./build/host/fdemcl run cases/throw_blast/scene.toml --out "$out/gas" "$@"
./build/host/fdemcl run cases/throw_blast/scene.toml --out "$out/no_gas" \
  --set borehole.0.gas=false "$@"
/usr/bin/python3 tools/throw_blast_figures.py "$out/gas" "$out/no_gas" "$out/figures"
echo "demo: results and figures in $out/"
