#!/usr/bin/env python3
"""The contact kernel of `fdemcl bench`'s fractured kind with two binaries, alternating
(reference, new, reference, new, ...) so that a shared machine's load falls on both alike
(README "Performance", issue 15).

Per run: the contact kernel's time per step (its profiled share of the median step), the time
per candidate pair, and the case's element updates per second. Prints each run as it ends and
then, per size and precision, the medians and the ratio reference / new.

  tools/contact_bench.py REFERENCE_BINARY [NEW_BINARY] [--triangles 100000,1000000]
                         [--precision float,double] [--rounds 3] [--steps N] [--json-dir DIR]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def one_run(binary, triangles, precision, steps, json_path):
    cmd = [binary, "bench", "--kinds", "fractured", "--min-triangles", str(triangles),
           "--max-triangles", str(triangles), "--precision", precision, "--json", str(json_path)]
    if steps:
        cmd += ["--steps", str(steps)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
    case = json.loads(Path(json_path).read_text())["cases"][0]
    if case["status"] != "completed":
        sys.exit(f"contact_bench.py: {binary} {triangles} {precision}: {case['status']}")
    contact = case["kernels"]["compute_contact_forces"]["seconds_per_step"]
    return {"pairs": case["contact_pairs"], "contact_ms": 1e3 * contact,
            "ns_per_pair": 1e9 * contact / case["contact_pairs"],
            "updates_per_second": case["element_updates_per_second"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reference")
    ap.add_argument("new", nargs="?", default=str(ROOT / "build/host/fdemcl"))
    ap.add_argument("--triangles", default="100000")
    ap.add_argument("--precision", default="float,double")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=0)
    ap.add_argument("--json-dir", help="keep each run's bench JSON here")
    args = ap.parse_args()
    binaries = {"reference": os.path.realpath(args.reference), "new": os.path.realpath(args.new)}
    out = Path(args.json_dir or tempfile.mkdtemp())
    out.mkdir(parents=True, exist_ok=True)
    cases = [(int(float(t)), p) for t in args.triangles.split(",")
             for p in args.precision.split(",")]
    runs = {}
    for r in range(args.rounds):
        for triangles, precision in cases:
            for label, binary in binaries.items():
                path = out / f"{label}_{triangles}_{precision}_{r}.json"
                res = one_run(binary, triangles, precision, args.steps, path)
                runs.setdefault((triangles, precision, label), []).append(res)
                print(f"round {r} {triangles} {precision} {label}: contact {res['contact_ms']:.2f} ms "
                      f"a step, {res['ns_per_pair']:.1f} ns a pair ({res['pairs']} pairs), "
                      f"{res['updates_per_second']:.3g} updates/s", flush=True)
    print()
    print("| triangles | precision | pairs | contact kernel, reference (ms a step, ns a pair) "
          "| new | ratio | updates/s, reference | new |")
    print("|---:|---|---:|---|---|---:|---:|---:|")
    for triangles, precision in cases:
        ref, new = runs[(triangles, precision, "reference")], runs[(triangles, precision, "new")]
        med = lambda rs, k: statistics.median(x[k] for x in rs)
        print(f"| {triangles:,} | {precision} | {ref[0]['pairs']:,} "
              f"| {med(ref, 'contact_ms'):.2f}, {med(ref, 'ns_per_pair'):.1f} "
              f"| {med(new, 'contact_ms'):.2f}, {med(new, 'ns_per_pair'):.1f} "
              f"| {med(ref, 'contact_ms') / med(new, 'contact_ms'):.2f} "
              f"| {med(ref, 'updates_per_second'):.3g} | {med(new, 'updates_per_second'):.3g} |")
    print(f"\n(medians of {args.rounds} alternating rounds; runs kept in {out})")


if __name__ == "__main__":
    main()
