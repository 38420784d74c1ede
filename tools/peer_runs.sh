#!/bin/bash
# The whole runs of the README's "Peer and whole runs" table, each timed by its own loop
# (summary.json: wall_time, element_updates_per_second):
#   - pwave_joint as in cases/pwave_joint (h = 0.5 m, double; monitors every step, the
#     whole-model sums and the overlap diagnostic every 1 ms), three times;
#   - the peer's set-up of the same bar: a joint on every edge that cannot break
#     (kn = ks = 1e12 Pa/m), dt = 5 us, 0.15 s, the case's other settings, with a sample every 2
#     steps (the monitors as Y-Geo writes them) and every 20 steps;
#   - the peer's set-up with a sample every 2 steps and the sums and the overlap diagnostic at
#     every sample too (output.energy_interval = output.overlap_interval = 0);
#   - throw_blast with gas (skipped with --quick).
# Usage: bash tools/peer_runs.sh [--quick]   (after tools/build.sh; results in results/peer/;
# FDEMCL=path runs another binary, one that knows output.energy_interval)
set -euo pipefail
cd "$(dirname "$0")/.."
fdemcl=${FDEMCL:-./build/host/fdemcl}
out=results/peer
mkdir -p "$out"

report() { # name, run folder
  /usr/bin/python3 -c "
import json, sys
s = json.load(open(sys.argv[2] + '/summary.json'))
print(f\"{sys.argv[1]}: {s['triangles']} triangles + {s['joints']} joints, {s['steps']} steps, \"
      f\"{s['wall_time']:.2f} s, {s['element_updates_per_second']:.3g} updates/s\")" "$1" "$2"
}

for i in 1 2 3; do
  "$fdemcl" run cases/pwave_joint/scene.toml --out "$out/pwave_joint" --quiet
  report "pwave_joint (case), run $i" "$out/pwave_joint"
done

peer=(--set 'material.0.fracture="linear"' --set material.0.kn=1e12 --set material.0.ks=1e12
  --set material.0.tensile_strength=inf --set material.0.cohesion=inf
  --set material.0.friction_angle=30.0 --set run.dt=5e-6 --set run.end_time=0.15)
for every in 2 20; do
  "$fdemcl" run cases/pwave_joint/scene.toml --out "$out/peer_setup" --quiet "${peer[@]}" \
    --set "output.history_interval=$(/usr/bin/python3 -c "print($every * 5e-6)")"
  report "peer set-up, a sample every $every steps" "$out/peer_setup"
done
"$fdemcl" run cases/pwave_joint/scene.toml --out "$out/peer_setup" --quiet "${peer[@]}" \
  --set output.history_interval=1e-5 --set output.energy_interval=0 \
  --set output.overlap_interval=0
report "peer set-up, a sample every 2 steps, sums and overlap at every sample" "$out/peer_setup"

if [ "${1:-}" != "--quick" ]; then
  "$fdemcl" run cases/throw_blast/scene.toml --out "$out/throw_blast" --quiet
  report "throw_blast with gas" "$out/throw_blast"
fi
