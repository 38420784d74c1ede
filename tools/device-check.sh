#!/usr/bin/env bash
# The device check, on a machine with a GPU (DESIGN.md "Performance principles"): builds
# (tools/build.sh), runs the tests (ctest), then `fdemcl bench --device gpu --max-triangles
# 1000000` and its plot, and leaves everything in one folder, results/device-check/:
#   clinfo.txt     the OpenCL platforms and devices seen (and nvidia-smi where there is one)
#   device.txt     each device's OpenCL and OpenCL C versions and extensions (from clinfo)
#   build.log      tools/build.sh
#   kernel_build.log  the device compiler's log of every kernel program (FDEMCL_BUILD_LOG=1,
#                  warnings included): throw_blast for a few steps in float and double (joints,
#                  fracture, contact, gas) and the smallest bench (fused update, copy kernel);
#                  their outputs in kernel-runs/
#   ctest.log      ctest --output-on-failure
#   bench.txt      the bench's table and progress lines
#   bench.json     the bench's results; bench.png their plot (tools/bench_plot.py)
#   work_group_N.{txt,json}  the joints case at 3e5 triangles, float, work groups of N = 64, 128, 256
#   small.txt      pwave_joint and the peer's set-up (2,400 triangles), the force kernels fused
#                  and separate: us per step (runs in small/)
#   bench_blast.txt  cases/bench_blast (about 2e5 triangles) to 0.05 s or as far as 150 s take it
#                  (the time limit's SIGTERM stops it at a status read, its summary in
#                  bench_blast.partial/): steps, wall, the whole run's updates/s and phase shares
#   status.txt     one line per stage: its exit code and seconds
# Sized for under 8 minutes on 16 cores: build ~2 min from scratch, kernel builds and their
# short runs < 1 min, tests < 1 min, bench ~3-4 min (mostly the host's set-up of the
# 1e6-triangle meshes: meshing, node splitting, broad phase), work-group sweep ~1 min (its
# set-up is the host's too), bench_blast 2.5 min (its meshing about 30 s). Each stage has its own
# time limit, so a slow stage leaves the others their time.
# Usage: tools/device-check.sh [extra fdemcl bench options, e.g. --kinds elastic]
# FDEMCL_CHECK_DEVICE (default gpu) and FDEMCL_CHECK_MAX_TRIANGLES (default 1000000) change the
# device of the kernel builds and benches, and the bench's largest mesh (a dry run on a CPU:
# FDEMCL_CHECK_DEVICE=cpu ...=10000).
set -uo pipefail
cd "$(dirname "$0")/.."
out=results/device-check
rm -rf "$out"
mkdir -p "$out"
: >"$out/status.txt"

stage() { # stage NAME LIMIT_S COMMAND... : runs it, logs its exit code and time
  local name=$1 limit=$2 start=$SECONDS rc
  shift 2
  timeout --kill-after=10 "$limit" "$@"
  rc=$?
  echo "$name: exit $rc after $((SECONDS - start)) s$([ $rc -eq 124 ] && echo " (time limit ${limit} s)")" |
    tee -a "$out/status.txt"
  return $rc
}

{
  clinfo 2>&1 || echo "clinfo: not available"
  command -v nvidia-smi >/dev/null && nvidia-smi 2>&1
} >"$out/clinfo.txt"
# NVIDIA's OpenCL library may be installed without its ICD entry (containers): register it
if ! grep -qi "nvidia" "$out/clinfo.txt" && ldconfig -p 2>/dev/null | grep -q libnvidia-opencl.so.1 &&
  [ -w /etc ]; then
  mkdir -p /etc/OpenCL/vendors && echo libnvidia-opencl.so.1 >/etc/OpenCL/vendors/nvidia.icd
  echo "device-check: registered /etc/OpenCL/vendors/nvidia.icd" | tee -a "$out/status.txt"
  clinfo >>"$out/clinfo.txt" 2>&1
fi
grep -E "^  (Device Name|Device Type|Device Version|Driver Version|Device OpenCL C Version|Device Extensions) {2,}" \
  "$out/clinfo.txt" | tr -s ' ' | tee "$out/device.txt"

stage build 240 bash tools/build.sh >"$out/build.log" 2>&1 || {
  echo "device-check: the build failed, see $out/build.log" >&2
  exit 1
}
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
device=${FDEMCL_CHECK_DEVICE:-gpu}
mkdir -p "$out/kernel-runs"
for precision in float double; do
  FDEMCL_BUILD_LOG=1 stage "kernels $precision" 60 build/host/fdemcl run cases/throw_blast/scene.toml \
    --device "$device" --precision $precision --set run.end_time=2e-5 --quiet \
    --out "$out/kernel-runs/throw_blast_$precision" 2>>"$out/kernel-runs/stderr.txt" >/dev/null
done
FDEMCL_BUILD_LOG=1 stage "kernels bench" 60 build/host/fdemcl bench --device "$device" \
  --min-triangles 1000 --max-triangles 1000 --steps 10 --json "$out/kernel-runs/bench.json" \
  2>>"$out/kernel-runs/stderr.txt" >/dev/null
# the bench's progress lines are not the compiler's
grep -av "^bench: " "$out/kernel-runs/stderr.txt" | tee "$out/kernel_build.log"
stage ctest 120 ctest --test-dir build --output-on-failure -j "$(nproc)" >"$out/ctest.log" 2>&1
tests_rc=$?
stage bench 330 build/host/fdemcl bench --device "$device" \
  --max-triangles "${FDEMCL_CHECK_MAX_TRIANGLES:-1000000}" \
  --json "$out/bench.json" "$@" >"$out/bench.txt" 2>&1
bench_rc=$?
cat "$out/bench.txt"
# the work-group size, measured rather than assumed: joints on every edge at 3e5 triangles
for wg in 64 128 256; do
  FDEMCL_WORK_GROUP=$wg stage "work-group $wg" 90 build/host/fdemcl bench \
    --device "$device" --kinds joints --precision float --min-triangles 300000 \
    --max-triangles 300000 --json "$out/work_group_$wg.json" >"$out/work_group_$wg.txt" 2>&1
  grep -E "^joints " "$out/work_group_$wg.txt" | sed "s/^/work group $wg: /"
done

# Debian's interpreter has numpy and matplotlib; elsewhere the first python3 that does
py=/usr/bin/python3
"$py" -c "import matplotlib, numpy" 2>/dev/null || py=python3

# small meshes, where launches rather than elements set the step (issue 16): pwave_joint as in
# its case and the peer's set-up (a joint on every edge, dt 5 us, 30,000 steps, a sample every
# 2 steps), each with the force kernels fused and with every kernel on its own
peer=(--set 'material.0.fracture="linear"' --set material.0.kn=1e12 --set material.0.ks=1e12
  --set material.0.tensile_strength=inf --set material.0.cohesion=inf --set run.dt=5e-6
  --set run.end_time=0.15 --set output.history_interval=1e-5 --set output.energy_interval=1e-3
  --set output.overlap_interval=1e-3)
for kernels in fused separate; do
  flag=()
  [ $kernels = separate ] && flag=(--separate-kernels)
  stage "pwave_joint $kernels" 60 build/host/fdemcl run cases/pwave_joint/scene.toml \
    --device "$device" --quiet "${flag[@]}" --out "$out/small/pwave_joint_$kernels" >/dev/null 2>&1
  stage "peer set-up $kernels" 90 build/host/fdemcl run cases/pwave_joint/scene.toml \
    --device "$device" --quiet "${flag[@]}" "${peer[@]}" --out "$out/small/peer_$kernels" \
    >/dev/null 2>&1
done
for run in "$out"/small/*/summary.json; do
  "$py" -c "
import json, sys
s = json.load(open(sys.argv[1]))
print(f\"{sys.argv[1].split('/')[-2]}: {s['steps']} steps in {s['wall_time']:.2f} s, \"
      f\"{1e6 * s['wall_time'] / s['steps']:.1f} us per step\")" "$run"
done | tee "$out/small.txt"

# the whole run of a production-sized case beside the bench's rates (issue 15)
stage bench_blast 150 build/host/fdemcl run cases/bench_blast/scene.toml --device "$device" \
  --set run.end_time=0.05 --set output.frame_interval=0.0 --quiet \
  --out "$out/bench_blast" >"$out/bench_blast.txt" 2>&1
summary=$out/bench_blast/summary.json
[ -f "$summary" ] || summary=$out/bench_blast.partial/summary.json
[ -f "$summary" ] && "$py" -c "
import json, sys
s = json.load(open(sys.argv[1]))
print(f\"bench_blast: {s['triangles']} triangles + {s['joints']} joints, {s['steps']} steps \"
      f\"({s['simulated_time']:.3g} s) in {s['wall_time']:.1f} s: {s['element_updates_per_second']:.3g} \"
      f\"updates/s, {s['status']}\")
for phase, share in s['phase_time_share'].items():
    print(f'  {phase}: {100 * share:.1f} %')" "$summary" | tee -a "$out/bench_blast.txt"
[ -f "$out/bench.json" ] && stage plot 60 "$py" tools/bench_plot.py "$out/bench.json" \
  -o "$out/bench.png" >>"$out/bench.txt" 2>&1
cat "$out/status.txt"
[ $tests_rc -eq 0 ] && [ $bench_rc -eq 0 ]
