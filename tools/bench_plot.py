#!/usr/bin/python3
"""Element updates per second against mesh size from `fdemcl bench`'s JSON (DESIGN.md
"Performance principles").

One solid line per kind x precision (log-log), and in the same colour a dashed line for the
rate the device's copy bandwidth would allow at that case's bytes per element update
(copy GB/s / bytes per element step): where a solid line reaches its dashed one the step is as
fast as a plain copy of its data; above it the data stay in cache.

Use Debian's /usr/bin/python3 (numpy, matplotlib). Examples:
    /usr/bin/python3 tools/bench_plot.py results/bench/bench.json
    /usr/bin/python3 tools/bench_plot.py results/device-check/bench.json -o gpu.png
Without -o the PNG is written beside the JSON (bench.json -> bench.png).
"""

import argparse
import json
import pathlib
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("json", type=pathlib.Path, help="bench.json from fdemcl bench")
    parser.add_argument("-o", "--output", type=pathlib.Path, help="PNG (default: beside the JSON)")
    args = parser.parse_args()

    data = json.loads(args.json.read_text())
    copy = data["copy"]["gbps"]
    cases = [c for c in data["cases"] if c["status"] == "completed"]
    if not cases:
        sys.exit(f"{args.json}: no completed case to plot")

    fig, ax = plt.subplots(figsize=(10, 5.5))
    kinds = list(dict.fromkeys(c["kind"] for c in cases))
    precisions = list(dict.fromkeys(c["precision"] for c in cases))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    markers = {"double": "o", "float": "s"}
    line = 0
    for kind in kinds:
        for precision in precisions:
            rows = sorted((c for c in cases if c["kind"] == kind and c["precision"] == precision),
                          key=lambda c: c["triangles"])
            if not rows:
                continue
            colour = colours[line % len(colours)]
            line += 1
            n = np.array([c["triangles"] for c in rows], dtype=float)
            rate = np.array([c["element_updates_per_second"] for c in rows])
            bound = np.array([copy * 1e9 / c["bytes_per_element_step"] for c in rows])
            ax.loglog(n, rate, "-", marker=markers.get(precision, "o"), color=colour,
                      label=f"{kind}, {precision}")
            ax.loglog(n, bound, "--", color=colour, linewidth=1, alpha=0.8)
    ax.plot([], [], "k--", linewidth=1, label=f"copy-bandwidth bound ({copy:.3g} GB/s)")
    ax.set_xlabel("triangles")
    ax.set_ylabel("element updates per second (triangles + joints)")
    device = data["device"]["name"]
    ax.set_title(f"fdemcl bench on {device}", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    out = args.output or args.json.with_suffix(".png")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=130)
    print(out)


if __name__ == "__main__":
    main()
