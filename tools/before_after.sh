#!/bin/bash
# Wall times of the same runs with two binaries, alternating (reference, new, reference, new, ...)
# so that a shared machine's load falls on both alike:
#   - pwave_joint as in its case;
#   - the peer's set-up (a joint on every edge, dt = 5 us, 0.15 s, a sample every 2 steps), its
#     other settings the case's (since 24b1bb8 the whole-model sums and the overlap diagnostic
#     every 1 ms, the monitors at every sample as Y-Geo writes them), and with --every-sample
#     also with those at every sample (output.energy_interval = output.overlap_interval = 0: a
#     binary from before 2026-12-17 refuses the keys, and the line says so);
#   - with --peer DIR, Y-Geo on the same bar in each round (DIR/run_ygeo.sh, ../shared/peer);
#   - with --blast, throw_blast with gas.
# Prints one line per run (summary.json: wall_time, updates/s) with the load average before it.
# --reference-rev REV runs the reference binary on the cases as they were at commit REV (an older
# binary may not know a key a case has since gained).
#
#   tools/before_after.sh REFERENCE_BINARY [NEW_BINARY] [--repeat N] [--every-sample]
#                         [--peer DIR] [--blast] [--reference-rev REV]
set -euo pipefail
cd "$(dirname "$0")/.."
ref=$(realpath "$1")
shift
new=$(realpath build/host/fdemcl)
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then
  new=$(realpath "$1")
  shift
fi
repeat=2 blast=0 every_sample=0 peer_dir="" ref_rev=""
while [ $# -gt 0 ]; do
  case $1 in
  --repeat) repeat=$2 && shift ;;
  --blast) blast=1 ;;
  --every-sample) every_sample=1 ;;
  --peer) peer_dir=$(realpath "$2") && shift ;;
  --reference-rev) ref_rev=$2 && shift ;;
  *) echo "before_after.sh: unknown option $1" >&2 && exit 2 ;;
  esac
  shift
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
ref_cases=cases
if [ -n "$ref_rev" ]; then
  mkdir -p "$out/ref"
  git archive "$ref_rev" cases | tar -x -C "$out/ref"
  ref_cases=$out/ref/cases
fi

peer=(--set 'material.0.fracture="linear"' --set material.0.kn=1e12 --set material.0.ks=1e12
  --set material.0.tensile_strength=inf --set material.0.cohesion=inf
  --set material.0.friction_angle=30.0 --set run.dt=5e-6 --set run.end_time=0.15
  --set output.history_interval=1e-5)
dense=(--set output.energy_interval=0 --set output.overlap_interval=0)
runs=("pwave_joint|pwave_joint/scene.toml|" "peer_setup|pwave_joint/scene.toml|${peer[*]}")
[ $every_sample = 1 ] && runs+=("peer_every|pwave_joint/scene.toml|${peer[*]} ${dense[*]}")
[ $blast = 1 ] && runs+=("throw_blast|throw_blast/scene.toml|")

report() { # run folder, name, which, load
  /usr/bin/python3 -c "
import json, sys
s = json.load(open(sys.argv[1] + '/summary.json'))
print(f'{sys.argv[2]:<15} {sys.argv[3]:<9} load {sys.argv[4]:>5}: {s[\"wall_time\"]:7.2f} s, '
      f'{s[\"element_updates_per_second\"]:.3g} updates/s')" "$@"
}

for entry in "${runs[@]}"; do
  IFS='|' read -r name scene extra <<<"$entry"
  for ((i = 1; i <= repeat; ++i)); do
    for which in reference new; do
      bin=$new cases=cases
      [ $which = reference ] && bin=$ref cases=$ref_cases
      load=$(cut -d' ' -f1 /proc/loadavg)
      # shellcheck disable=SC2086
      if ! "$bin" run "$cases/$scene" --out "$out/$name" --quiet $extra 2>"$out/stderr"; then
        echo "$name $which: refused or failed: $(head -c 200 "$out/stderr")"
        continue
      fi
      report "$out/$name" "$name" "$which" "$load"
    done
    if [ -n "$peer_dir" ] && [ "$name" = peer_setup ]; then
      load=$(cut -d' ' -f1 /proc/loadavg)
      wall=$(PEER_DIR="$peer_dir" bash "$peer_dir/run_ygeo.sh" 1e12 0.5 "$out/ygeo" --dt 5e-6 \
        --t-end 0.15 | /usr/bin/python3 -c "import json, sys; print(json.load(sys.stdin)['wall'])")
      printf '%-15s %-9s load %5s: %7.2f s\n' peer_setup Y-Geo "$load" "$wall"
    fi
  done
done
