#!/usr/bin/env bash
# Issue 15 must-show 5 on the two-hole blast: the 8 members of two_holes_2x2x2.toml on a
# LocalCluster of two workers, member m005's fdemcl killed with SIGKILL while it runs (once its
# working folder DIR.partial exists), a second invocation that runs nothing, and --retry that
# runs m005 alone and draws the plot. Prints what it did and the times; keeps the table and
# plot in results/sweeps/two_holes_2x2x2/. FDEMCL=PATH picks the binary (default build/host/fdemcl).
set -uo pipefail
cd "$(dirname "$0")/../.."
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
fdemcl="${FDEMCL:-$PWD/build/host/fdemcl}"
sweep=(/usr/bin/python3 tools/sweep.py tools/sweeps/two_holes_2x2x2.toml --fdemcl "$fdemcl"
       --workers 2)
out=results/sweeps/two_holes_2x2x2
seconds() { echo "$(date +%s.%N) - $1" | bc; }
rm -rf "$out"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"

t0=$(date +%s.%N)
"${sweep[@]}" > "$out.first.log" 2>&1 &
sweep_pid=$!
pid=""
for _ in $(seq 1 1200); do
  pid=$(pgrep -f "fdemcl run .*members/m005_" | head -1)
  [ -n "$pid" ] && break
  sleep 0.05
done
for _ in $(seq 1 600); do
  compgen -G "$out/members/m005*.partial" > /dev/null && break
  sleep 0.05
done
sleep 0.3
if [ -n "$pid" ] && kill -0 "$pid" 2> /dev/null; then
  echo "m005: fdemcl pid $pid, $(awk '{print ($14 + $15) / 100}' "/proc/$pid/stat") s of CPU so far: SIGKILL"
  kill -KILL "$pid"
else
  echo "m005 was not found running (it ended first): nothing killed"
fi
wait "$sweep_pid"
echo "first invocation: exit $? after $(seconds "$t0") s"
cat "$out.first.log"
stat -c '%Y %n' "$out"/members/*/summary.json > "$out.mtimes.before"

echo "--- again, without --retry"
t0=$(date +%s.%N)
"${sweep[@]}"
echo "exit $? after $(seconds "$t0") s"

echo "--- --retry --plot"
t0=$(date +%s.%N)
"${sweep[@]}" --retry --plot fractures/total fractures/length fragments/x50 \
  energy_balance_error_relative
echo "exit $? after $(seconds "$t0") s"
stat -c '%Y %n' "$out"/members/*/summary.json > "$out.mtimes.after"
echo "--- summary.json files whose modification time changed:"
diff "$out.mtimes.before" "$out.mtimes.after" | sed -n 's/^> //p'
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
