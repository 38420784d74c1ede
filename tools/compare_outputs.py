#!/usr/bin/env python3
"""Compares two fdemcl output folders: every column of the reference's histories.csv as text
(columns a newer binary adds are listed, not compared; the wall-time header line excepted),
fragments.csv and frames.pvd bitwise, the frames (frames/*.vtu) array by array (every array of
the reference's, decompressed, byte for byte, with its type, components and the piece's sizes;
arrays a newer binary adds are listed, not compared), and summary.json's physics fields exactly
(keys a newer binary adds, also inside tables, are listed, not compared). Prints what differs;
exit 0 when nothing does. Used by tools/compare_histories.sh."""
import json
import re
import struct
import sys
import zlib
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


def vtu_arrays(path):
    """The arrays of a .vtu that fdemcl writes (raw appended data, UInt64 headers, zlib blocks):
    {(section, name): (attributes, decompressed bytes)} plus the piece's sizes under
    ("Piece", "")."""
    data = path.read_bytes()
    start = data.index(b'<AppendedData encoding="raw">')
    appended = data.index(b"_", start) + 1
    xml = data[:start].decode()
    compressed = "vtkZLibDataCompressor" in xml
    out = {}
    piece = re.search(r"<Piece ([^>]*)>", xml)
    out[("Piece", "")] = (re.sub(r"\s+", " ", piece.group(1)).strip() if piece else "", b"")
    section = "FieldData"
    for tag in re.finditer(r"<(/?)(FieldData|PointData|CellData|Points|Cells|DataArray)([^>]*)>", xml):
        closing, name, attrs = tag.groups()
        if name != "DataArray":
            section = name if not closing else section
            continue
        fields = dict(re.findall(r'(\w+)="([^"]*)"', attrs))
        offset = appended + int(fields["offset"])
        if compressed:
            blocks = struct.unpack_from("<Q", data, offset)[0]
            sizes = struct.unpack_from(f"<{3 + blocks}Q", data, offset)
            pos = offset + 8 * (3 + blocks)
            raw = b""
            for size in sizes[3:]:
                raw += zlib.decompress(data[pos:pos + size])
                pos += size
        else:
            size = struct.unpack_from("<Q", data, offset)[0]
            raw = data[offset + 8:offset + 8 + size]
        described = {k: v.strip() for k, v in fields.items() if k not in ("offset",)}
        out[(section, fields.get("Name", ""))] = (described, raw)
    return out


def compare_vtu(ref, new, name):
    """Every array of the reference frame the same in the new one; returns whether they are."""
    a, b = vtu_arrays(ref), vtu_arrays(new)
    same = True
    for key, value in a.items():
        if key not in b:
            same = False
            print(f"{name}: array {key[0]}/{key[1]} is missing")
        elif b[key] != value:
            same = False
            print(f"{name}: array {key[0]}/{key[1]} differs")
    added = [f"{k[0]}/{k[1]}" for k in b if k not in a]
    if added and name.endswith("_0000.vtu"):
        print(f"{name}: new arrays {', '.join(added)} (not compared)")
    return same


def compare_json(a, b, path):
    """Every key of the reference the same in the new table; new keys listed. Returns whether
    they are the same."""
    if not (isinstance(a, dict) and isinstance(b, dict)):
        if a != b:
            print(f"summary.json {path}: {a!r} against {b!r}")
            return False
        return True
    same = True
    for key in a:
        if key not in b:
            same = False
            print(f"summary.json {path}{key} is missing")
        else:
            same = compare_json(a[key], b[key], f"{path}{key}.") and same
    added = [key for key in b if key not in a]
    if added:
        print(f"summary.json: new keys {', '.join(path + k for k in added)} (not compared)")
    return same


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
    for name in ["fragments.csv", "frames.pvd"]:
        if (ref / name).exists() != (new / name).exists() or (
                (ref / name).exists() and (ref / name).read_bytes() != (new / name).read_bytes()):
            same = False
            print(f"{name} differs")
    for name in frames:
        if (new / name).exists() and (ref / name).read_bytes() != (new / name).read_bytes():
            same = compare_vtu(ref / name, new / name, name) and same
    sa = physics(json.loads((ref / "summary.json").read_text()))
    sb = physics(json.loads((new / "summary.json").read_text()))
    warnings, new_warnings = sa.pop("warnings", []), sb.pop("warnings", [])
    missing = [w for w in warnings if w not in new_warnings]  # a newer binary may warn of more
    if missing:
        same = False
        print(f"summary.json warnings lost: {missing!r}")
    same = compare_json(sa, sb, "") and same
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
