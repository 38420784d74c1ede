#!/usr/bin/env python3
"""Compares two fdemcl output folders: histories.csv, fragments.csv and the frames (frames.pvd,
frames/*.vtu) bitwise (histories' wall-time header line excepted) and summary.json's physics
fields exactly. Prints what differs;
exit 0 when nothing does. Used by tools/compare_histories.sh."""
import json
import sys
from pathlib import Path

# summary.json fields that measure the run, not the physics
TIMING = {"wall_time", "steps_per_second", "element_updates_per_second", "kernel_time_share",
          "phase_time_share", "phase_seconds", "device_memory_bytes", "share_of_step_time", "broad_phase"}


def histories(folder):
    lines = (folder / "histories.csv").read_text().splitlines()
    return [l for l in lines if not l.startswith("# wall_time")]


def physics(value):
    if isinstance(value, dict):
        return {k: physics(v) for k, v in value.items() if k not in TIMING}
    return value


def main(ref, new):
    ref, new = Path(ref), Path(new)
    same = True
    a, b = histories(ref), histories(new)
    if a != b:
        same = False
        rows = [i for i, (x, y) in enumerate(zip(a, b)) if x != y]
        print(f"histories.csv: {len(rows)} lines differ (first at line {rows[0] + 1 if rows else '?'}),"
              f" {len(a)} against {len(b)} lines")
    frames = sorted(str(p.relative_to(ref)) for p in ref.glob("frames/*.vtu"))
    if frames != sorted(str(p.relative_to(new)) for p in new.glob("frames/*.vtu")):
        same = False
        print("the frames differ in number or names")
    for name in ["fragments.csv", "frames.pvd"] + frames:
        if (ref / name).exists() != (new / name).exists() or (
                (ref / name).exists() and (ref / name).read_bytes() != (new / name).read_bytes()):
            same = False
            print(f"{name} differs")
    sa = physics(json.loads((ref / "summary.json").read_text()))
    sb = physics(json.loads((new / "summary.json").read_text()))
    for key in sorted(set(sa) | set(sb)):
        if sa.get(key) != sb.get(key):
            same = False
            print(f"summary.json {key}: {sa.get(key)!r} against {sb.get(key)!r}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
