#!/usr/bin/env python3
"""Checkpoints on a real case (issue 14): the cost of writing them and a kill-and-resume check.

  tools/checkpoint_study.py [--binary build/host/fdemcl] [--scene cases/throw_blast/scene.toml]
                            [--interval 0.01] [--kills 3] [--work /tmp/fdemcl-checkpoints]
                            [--set KEY=VALUE]... [--seed N] [--json FILE]

Three runs of the scene:
  1. uninterrupted, no checkpoints (the reference, and the wall time without them);
  2. uninterrupted, a checkpoint every --interval s of simulated time (the wall time with them,
     each checkpoint's size and the time to write it, from summary.json);
  3. with the same checkpoints, killed with SIGKILL at a random moment after a new checkpoint
     (up to one and a half checkpoint spacings of run 2's wall time later) --kills times in a
     row, resumed with --resume each time, then finished;
and compares run 3 with run 1 by tools/compare_outputs.py (histories.csv, fragments.csv,
frames, summary.json physics: bitwise). Prints a table and writes --json. Exit 0 when run 3 is
bitwise run 1.
"""
import argparse
import json
import os
import random
import re
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def checkpoints(out):
    folder = out / "checkpoints"
    if not folder.is_dir():
        return []
    found = []
    for p in folder.iterdir():
        name = p.name
        if name.startswith("checkpoint_") and name.endswith(".h5") and name[11:-3].isdigit():
            found.append((int(name[11:-3]), p))
    return sorted(found)


def partial(out):
    """The working folder of a run into `out`, where a run that has not completed keeps its
    outputs and checkpoints."""
    return out.with_name(out.name + ".partial")


def newest(out):
    c = checkpoints(out)
    return c[-1][0] if c else 0


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(cmd, log):
    """Runs to the end; returns (exit code, wall s, CPU s)."""
    cpu0, t0 = children_cpu(), time.monotonic()
    with open(log, "a") as f:
        code = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT)
    return code, time.monotonic() - t0, children_cpu() - cpu0


def continued_at(text):
    """(step, time) of the line 'fdemcl: continuing from FILE at step N (t = T s)'."""
    m = re.search(r"continuing from \S+ at step (\d+) \(t = ([0-9.eE+-]+) s\)", text)
    return (int(m.group(1)), float(m.group(2))) if m else (None, None)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--binary", default=str(ROOT / "build/host/fdemcl"))
    ap.add_argument("--scene", default=str(ROOT / "cases/throw_blast/scene.toml"))
    ap.add_argument("--interval", type=float, default=0.01)
    ap.add_argument("--kills", type=int, default=3)
    ap.add_argument("--work", default="/tmp/fdemcl-checkpoints")
    ap.add_argument("--set", action="append", default=[], dest="sets")
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    work = Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    seed = a.seed if a.seed is not None else random.SystemRandom().randrange(1 << 30)
    rng = random.Random(seed)
    sets = sum((["--set", s] for s in a.sets), [])
    base = [a.binary, "run", a.scene] + sets
    every = ["--set", f"output.checkpoint_interval={a.interval}"]
    none = ["--set", "output.checkpoint_interval=0", "--set", "output.checkpoint_every_s=0"]
    log = work / "log.txt"
    log.write_text("")
    result = {"scene": a.scene, "sets": a.sets, "interval": a.interval, "seed": seed}

    ref, with_ck, killed = work / "no_checkpoints", work / "checkpoints", work / "killed"
    code, wall0, cpu0 = run(base + none + ["--quiet", "--out", str(ref)], log)
    if code != 0:
        sys.exit(f"the run without checkpoints failed ({code}); see {log}")
    code, wall1, cpu1 = run(base + every + ["--quiet", "--out", str(with_ck)], log)
    if code != 0:
        sys.exit(f"the run with checkpoints failed ({code}); see {log}")
    s0 = json.loads((ref / "summary.json").read_text())
    s1 = json.loads((with_ck / "summary.json").read_text())
    ck = s1["checkpoint"]
    sizes = [p.stat().st_size for _, p in checkpoints(with_ck)]
    result["without"] = {"wall_time": s0["wall_time"], "process_wall": wall0, "process_cpu": cpu0}
    result["with"] = {"wall_time": s1["wall_time"], "process_wall": wall1, "process_cpu": cpu1,
                      "written": ck["written"], "seconds": ck["seconds"],
                      "seconds_per_checkpoint": ck["seconds_per_checkpoint"],
                      "bytes_last": ck["bytes"], "bytes_kept": sizes}
    same_with = subprocess.call([sys.executable, str(ROOT / "tools/compare_outputs.py"), str(ref),
                                 str(with_ck)], stdout=subprocess.DEVNULL) == 0
    result["with_checkpoints_same_as_without"] = same_with

    # kill and resume
    spacing = s1["wall_time"] / max(1, ck["written"] + 1)
    if killed.exists():
        subprocess.call(["rm", "-rf", str(killed)])
    kills, resumed_from = [], 0
    t_start = time.monotonic()
    for k in range(a.kills):
        cmd = base + every + (["--out", str(killed)] if k == 0 else ["--resume", str(killed)])
        segment_log = work / f"segment_{k}.txt"
        with open(segment_log, "w") as f:
            p = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT)
        while newest(partial(killed)) <= resumed_from:
            if p.poll() is not None:
                sys.exit(f"kill {k}: the run ended before a new checkpoint ({p.returncode})")
            time.sleep(0.01)
        seen = newest(partial(killed))
        delay = rng.uniform(0, 1.5 * spacing)
        time.sleep(delay)
        if p.poll() is not None:
            sys.exit(f"kill {k}: the run ended before the kill ({p.returncode})")
        p.send_signal(signal.SIGKILL)
        p.wait()
        resumed_from = newest(partial(killed))
        kills.append({"after_checkpoint": seen, "delay_s": delay, "resumes_from": resumed_from})
        if k > 0:
            kills[k - 1]["resume_step"], kills[k - 1]["resume_time"] = continued_at(
                segment_log.read_text())
    final_log = work / f"segment_{a.kills}.txt"
    final_log.write_text("")
    code, _, _ = run(base + every + ["--resume", str(killed)], final_log)
    kills[-1]["resume_step"], kills[-1]["resume_time"] = continued_at(final_log.read_text())
    result["kills"] = kills
    result["kill_resume_wall"] = time.monotonic() - t_start
    if code != 0:
        sys.exit(f"the final resume failed ({code}); see {log}")
    cmp = subprocess.run([sys.executable, str(ROOT / "tools/compare_outputs.py"), str(ref),
                          str(killed)], capture_output=True, text=True)
    result["killed_same_as_uninterrupted"] = cmp.returncode == 0
    result["compare_output"] = cmp.stdout.strip()

    w0, w1 = result["without"]["wall_time"], result["with"]["wall_time"]
    print(f"scene {a.scene} {' '.join(a.sets)}: {s0['steps']} steps, seed {seed}")
    print(f"  no checkpoints:          wall {w0:.1f} s (process {wall0:.1f} s, CPU {cpu0:.1f} s)")
    print(f"  checkpoint every {a.interval:g} s: wall {w1:.1f} s (process {wall1:.1f} s, CPU "
          f"{cpu1:.1f} s), {ck['written']} checkpoints, {ck['seconds_per_checkpoint'] * 1e3:.0f} "
          f"ms and {ck['bytes'] / 2**20:.1f} MiB each (last), {ck['seconds']:.2f} s in all "
          f"({100 * ck['seconds'] / w1:.2f} % of the run); results "
          f"{'bitwise the same' if same_with else 'DIFFERENT'}")
    for k in kills:
        print(f"  killed {k['delay_s']:.1f} s after checkpoint {k['after_checkpoint']}, resumed "
              f"from checkpoint {k['resumes_from']} (step {k['resume_step']}, t = "
              f"{k['resume_time']})")
    print(f"  killed {a.kills} times and resumed: "
          f"{'bitwise the same as the uninterrupted run' if result['killed_same_as_uninterrupted'] else 'DIFFERENT: ' + cmp.stdout}")
    if a.json:
        Path(a.json).write_text(json.dumps(result, indent=1) + "\n")
    return 0 if result["killed_same_as_uninterrupted"] and same_with else 1


if __name__ == "__main__":
    sys.exit(main())
