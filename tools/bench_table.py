#!/usr/bin/python3
"""The README's "Performance" table from `fdemcl bench`'s JSON: for each kind and each mesh of at
least --min-triangles triangles, element updates per second, achieved GB/s (with its share of the
copy bandwidth measured in the same run) and bytes per element update, in float and in double.

    /usr/bin/python3 tools/bench_table.py results/bench/bench.json
"""

import argparse
import json
import pathlib


def cell(case, copy):
    if case is None or case["status"] != "completed":
        return "-"
    return (f"{case['element_updates_per_second']:.3g}, {case['gbps']:.3g} GB/s "
            f"({100 * case['gbps'] / copy:.0f} %), {case['bytes_per_element_step']:.0f} B")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("json", type=pathlib.Path, help="bench.json from fdemcl bench")
    parser.add_argument("--min-triangles", type=float, default=9e4)
    args = parser.parse_args()
    data = json.loads(args.json.read_text())
    copy = data["copy"]["gbps"]
    launch = data["launch_overhead"]
    print(f"`fdemcl bench` on {data['device']['description']}, {data['date']}: copy bandwidth "
          f"{copy:.3g} GB/s (best of before and after the cases: "
          f"{data['copy']['gbps_before_cases']:.3g}, {data['copy']['gbps_after_cases']:.3g}), "
          f"empty launch {1e6 * launch['wall_seconds']:.2g} us back to back, "
          f"{1e6 * launch['round_trip_seconds']:.3g} us with clFinish.\n")
    print("| kind | triangles | joints | contact pairs | float: updates/s, GB/s (of copy), "
          "bytes/update | double: updates/s, GB/s (of copy), bytes/update |")
    print("|---|---:|---:|---:|---|---|")
    cases = data["cases"]
    seen = []
    for c in cases:
        key = (c["kind"], c["triangles"])
        if c["triangles"] < args.min_triangles or key in seen:
            continue
        seen.append(key)
        by = {x["precision"]: x for x in cases if (x["kind"], x["triangles"]) == key}
        print(f"| {c['kind']} | {c['triangles']:,} | {c['joints']:,} | {c['contact_pairs']:,} | "
              f"{cell(by.get('float'), copy)} | {cell(by.get('double'), copy)} |")


if __name__ == "__main__":
    main()
