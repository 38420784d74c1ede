#!/usr/bin/env python3
"""Compares two fdemcl output folders: every column of the reference's histories.csv as text
(columns a newer binary adds are listed, not compared; the wall-time header line excepted),
fragments.csv and the frames (frames.pvd, frames/*.vtu) bitwise, and summary.json's physics
fields exactly. Prints what differs;
exit 0 when nothing does. Used by tools/compare_histories.sh."""
import json
import sys
from pathlib import Path

# summary.json fields that measure the run, not the physics
TIMING = {"wall_time", "steps_per_second", "element_updates_per_second", "kernel_time_share",
          "phase_time_share", "phase_seconds", "device_memory_bytes", "share_of_step_time", "broad_phase",
          "broad_phase_seconds", "broad_phase_seconds_per_rebuild",
          "checkpoint"}  # checkpoint: what this run (segment) wrote and continued from


def columns(folder):
    """The header lines (but the wall time) and each column's text, by name: a new column is
    allowed, every old one must be the same text."""
    lines = (folder / "histories.csv").read_text().splitlines()
    header = [l for l in lines if l.startswith("#") and not l.startswith("# wall_time")]
    body = [l.split(",") for l in lines if not l.startswith("#")]
    out = {"#header": header}
    for k, name in enumerate(body[0]):
        out[name] = [row[k] for row in body[1:]]
    return out


def physics(value):
    if isinstance(value, dict):
        return {k: physics(v) for k, v in value.items() if k not in TIMING}
    return value


def main(ref, new):
    ref, new = Path(ref), Path(new)
    same = True
    a, b = columns(ref), columns(new)
    for name, values in a.items():
        if b.get(name) != values:
            same = False
            print(f"histories.csv: column {name} differs" if name in b else
                  f"histories.csv: column {name} is missing")
    added = [name for name in b if name not in a]
    if added:
        print(f"histories.csv: new columns {', '.join(added)} (not compared)")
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
    for key in sa:
        if key == "warnings":  # a newer binary may warn of more
            missing = [w for w in sa[key] if w not in sb.get(key, [])]
            if missing:
                same = False
                print(f"summary.json warnings lost: {missing!r}")
        elif sa[key] != sb.get(key):
            same = False
            print(f"summary.json {key}: {sa[key]!r} against {sb.get(key)!r}")
    added = [key for key in sb if key not in sa]
    if added:
        print(f"summary.json: new keys {', '.join(added)} (not compared)")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
