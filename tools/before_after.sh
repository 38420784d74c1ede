#!/bin/bash
# Wall times of the same runs with two binaries, alternating (reference, new, reference, new, ...)
# so that a shared machine's load falls on both alike: pwave_joint as in its case, the peer's
# set-up (a joint on every edge, dt = 5 us, 0.15 s, a sample every 2 steps) and, with --blast,
# throw_blast with gas. Prints one line per run (summary.json: wall_time, updates/s) with the
# load average before it.
#
#   tools/before_after.sh REFERENCE_BINARY [NEW_BINARY] [--repeat N] [--blast]
set -euo pipefail
cd "$(dirname "$0")/.."
ref=$(realpath "$1")
shift
new=$(realpath build/host/fdemcl)
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then
  new=$(realpath "$1")
  shift
fi
repeat=2 blast=0
while [ $# -gt 0 ]; do
  case $1 in
  --repeat) repeat=$2 && shift ;;
  --blast) blast=1 ;;
  *) echo "before_after.sh: unknown option $1" >&2 && exit 2 ;;
  esac
  shift
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

peer=(--set 'material.0.fracture="linear"' --set material.0.kn=1e12 --set material.0.ks=1e12
  --set material.0.tensile_strength=inf --set material.0.cohesion=inf
  --set material.0.friction_angle=30.0 --set run.dt=5e-6 --set run.end_time=0.15
  --set output.history_interval=1e-5)
runs=("pwave_joint|cases/pwave_joint/scene.toml|" "peer_setup|cases/pwave_joint/scene.toml|${peer[*]}")
[ $blast = 1 ] && runs+=("throw_blast|cases/throw_blast/scene.toml|")

for entry in "${runs[@]}"; do
  IFS='|' read -r name scene extra <<<"$entry"
  for ((i = 1; i <= repeat; ++i)); do
    for which in reference new; do
      bin=$ref
      [ $which = new ] && bin=$new
      load=$(cut -d' ' -f1 /proc/loadavg)
      # shellcheck disable=SC2086
      "$bin" run "$scene" --out "$out/$name" --quiet $extra
      /usr/bin/python3 -c "
import json, sys
s = json.load(open(sys.argv[1] + '/summary.json'))
print(f'{sys.argv[2]:<12} {sys.argv[3]:<9} load {sys.argv[4]:>5}: {s[\"wall_time\"]:7.2f} s, '
      f'{s[\"element_updates_per_second\"]:.3g} updates/s')" "$out/$name" "$name" "$which" "$load"
    done
  done
done
