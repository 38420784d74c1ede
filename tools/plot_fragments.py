#!/usr/bin/python3
"""Passing curve of one or more fragments.csv files (SPEC 8, DESIGN.md "Outputs").

The passing curve is by area (mass in 2D): for each size d (equivalent diameter 2 sqrt(A/pi)),
the area fraction of fragments of size <= d. Its points (d_i, F_i), sizes ascending, are joined
linearly, as fdemcl's fragment_stats does; below the first point the curve steps up from 0 at
the smallest size. X50 and X80 are read off that curve and marked; --oversize draws the user's
oversize size and gives the area fraction above it.

Use Debian's /usr/bin/python3 (numpy, matplotlib). Examples:
    /usr/bin/python3 tools/plot_fragments.py results/plots/passing.png results/fragments.csv
    /usr/bin/python3 tools/plot_fragments.py cmp.png a/fragments.csv b/fragments.csv \\
        --label "h = 0.5 m" --label "h = 0.25 m" --oversize 0.3
    /usr/bin/python3 tools/plot_fragments.py passing.png DIR/fragments.csv \
        DIR/insitu_blocks.csv --label blasted --label in-situ   # before and after the blast
X50, X80, largest and the oversize fraction of each file go to stdout too.
"""

import argparse
import csv
import pathlib
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import matplotlib.transforms  # noqa: E402


def read_fragments(path):
    """(sizes, areas) from a fragments.csv; lines starting with '#' are skipped."""
    with open(path, newline="") as f:
        rows = csv.DictReader(line for line in f if not line.startswith("#"))
        missing = {"area", "equivalent_diameter"} - set(rows.fieldnames or [])
        if missing:
            raise SystemExit(f"{path}: missing column(s) {', '.join(sorted(missing))}")
        sizes, areas = [], []
        for row in rows:
            sizes.append(float(row["equivalent_diameter"]))
            areas.append(float(row["area"]))
    return np.array(sizes), np.array(areas)


def passing_curve(sizes, areas):
    """Sizes ascending and the cumulative area fraction at each; empty without area."""
    total = areas.sum()
    if len(sizes) == 0 or not total > 0:
        return np.array([]), np.array([])
    order = np.lexsort((areas, sizes))  # as the C++ sorts (size, area) pairs
    d = sizes[order]
    fraction = np.cumsum(areas[order]) / total
    fraction[-1] = 1.0
    return d, fraction


def passing_size(d, fraction, p):
    """Size at passing fraction p: linear between points, the smallest size at or below F_0."""
    if len(d) == 0:
        return float("nan")
    i = int(np.searchsorted(fraction, p, side="left"))  # first F_i >= p
    if i == 0:
        return float(d[0])
    if i >= len(d):
        return float(d[-1])
    w = (p - fraction[i - 1]) / (fraction[i] - fraction[i - 1])
    return float(d[i - 1] + w * (d[i] - d[i - 1]))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("output", type=pathlib.Path, help="PNG to write")
    parser.add_argument("csv", nargs="+", type=pathlib.Path, help="fragments.csv file(s)")
    parser.add_argument("--label", action="append", default=[],
                        help="legend label, one per CSV in order (default: the CSV's folder)")
    parser.add_argument("--oversize", type=float, help="oversize size (m) to mark")
    parser.add_argument("--title", default="Fragment passing curve (by area)")
    args = parser.parse_args()
    if len(args.label) > len(args.csv):
        parser.error(f"{len(args.label)} labels for {len(args.csv)} CSV files")

    fig, ax = plt.subplots(figsize=(7.5, 5.0), dpi=120)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    plotted = 0
    for k, path in enumerate(args.csv):
        label = args.label[k] if k < len(args.label) else (path.parent.name or path.stem)
        sizes, areas = read_fragments(path)
        d, fraction = passing_curve(sizes, areas)
        if len(d) == 0:
            print(f"{label}: no fragments ({path})")
            continue
        x50 = passing_size(d, fraction, 0.5)
        x80 = passing_size(d, fraction, 0.8)
        text = (f"{label}: {len(d)} fragments, X50 = {x50:.4g} m, X80 = {x80:.4g} m, "
                f"largest = {d[-1]:.4g} m")
        if args.oversize is not None:
            over = areas[sizes > args.oversize].sum() / areas.sum()
            text += f", oversize (> {args.oversize:.4g} m) = {100 * over:.1f} %"
        print(text)

        colour = colours[k % len(colours)]
        # The step from 0 at the smallest size, then the points joined linearly.
        ax.plot(np.concatenate(([d[0]], d)), 100 * np.concatenate(([0.0], fraction)),
                color=colour, lw=1.8,
                label=f"{label} (X50 = {x50:.3g} m, X80 = {x80:.3g} m)")
        for x, p, marker in ((x50, 50, "o"), (x80, 80, "s")):
            ax.plot([x], [p], marker=marker, color=colour, ms=7, mec="black", zorder=3)
            ax.plot([x, x], [0, p], color=colour, lw=0.8, ls=":")
        plotted += 1

    if plotted == 0:
        raise SystemExit("no fragments in any file")
    ax.axhline(50, color="grey", lw=0.8, ls="--")
    ax.axhline(80, color="grey", lw=0.8, ls="--")
    axis_x = matplotlib.transforms.blended_transform_factory(ax.transAxes, ax.transData)
    ax.text(0.005, 50, "X50", va="bottom", ha="left", color="grey", transform=axis_x)
    ax.text(0.005, 80, "X80", va="bottom", ha="left", color="grey", transform=axis_x)
    if args.oversize is not None:
        ax.axvline(args.oversize, color="firebrick", lw=1.0, ls="-.",
                   label=f"oversize {args.oversize:.3g} m")
    ax.set_xscale("log")
    # Fragment sizes often span less than a decade: label 1, 2, 5 times powers of ten.
    ax.xaxis.set_major_locator(matplotlib.ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_ylim(0, 100)
    ax.set_xlabel("equivalent diameter $2\\sqrt{A/\\pi}$ (m)")
    ax.set_ylabel("passing, cumulative area fraction (%)")
    ax.set_title(args.title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    args.output.parent.mkdir(parents=True, exist_ok=True)
    # Atomic like the solver's outputs: write beside, then rename.
    tmp = args.output.with_name(f".{args.output.name}.tmp.png")
    fig.savefig(tmp)
    tmp.replace(args.output)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
