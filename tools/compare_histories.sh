#!/usr/bin/env bash
# A restructuring changes no result: runs the scenes of record with a reference binary and with
# the current one and compares, bitwise, histories.csv (every row and every header line except
# the wall time), fragments.csv and the VTK frames, and every physics field of summary.json (all
# but timings, shares and memory). Exit 0 when all agree, 1 otherwise.
#
#   tools/compare_histories.sh REFERENCE_BINARY [NEW_BINARY] [WORK_DIR]
#
# Reference runs are kept in WORK_DIR/reference (reused when the binary has not changed).
set -euo pipefail
cd "$(dirname "$0")/.."
ref_bin=$(realpath "$1")
new_bin=$(realpath "${2:-build/host/fdemcl}")
work=$(realpath -m "${3:-/tmp/fdemcl-compare}")
mkdir -p "$work/reference" "$work/new"

scenes=(
  "bar_wave|cases/bar_wave/scene.toml|"
  "pwave_joint|cases/pwave_joint/scene.toml|"
  "throw_blast_gas|cases/throw_blast/scene.toml|--set run.end_time=0.02"
  "throw_blast_no_gas|cases/throw_blast/scene.toml|--set run.end_time=0.02 --set borehole.0.gas=false"
  "two_holes|tools/refactor_check/two_holes.toml|"
  "jointed_bar|cases/jointed_bar/scene.toml|"
  "jointed_blast|cases/jointed_blast/scene.toml|--set run.end_time=0.001"
  "peer_setup|cases/pwave_joint/scene.toml|--set material.0.fracture=\"linear\" --set material.0.kn=1e12 --set material.0.ks=1e12 --set material.0.tensile_strength=inf --set material.0.cohesion=inf --set run.dt=5e-6 --set run.end_time=0.02 --set output.history_interval=1e-5"
)

ref_stamp=$(sha256sum "$ref_bin" | cut -c1-16)
status=0
for entry in "${scenes[@]}"; do
  IFS='|' read -r name scene extra <<<"$entry"
  ref="$work/reference/$name"
  if [ "$(cat "$ref/.binary" 2>/dev/null)" != "$ref_stamp" ]; then
    rm -rf "$ref"
    # shellcheck disable=SC2086
    "$ref_bin" run "$scene" --out "$ref" --quiet $extra
    echo "$ref_stamp" >"$ref/.binary"
  fi
  new="$work/new/$name"
  rm -rf "$new"
  # shellcheck disable=SC2086
  "$new_bin" run "$scene" --out "$new" --quiet $extra
  if python3 tools/compare_outputs.py "$ref" "$new"; then
    echo "same    $name"
  else
    echo "DIFFERS $name"
    status=1
  fi
done
exit $status
