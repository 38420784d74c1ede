#!/usr/bin/python3
"""Fracture counts against time from one run's histories.csv (docs/outputs.md): the total, and
split by origin, new cracks through intact rock (fracture_rock_*) and failures of pre-existing
joints (fracture_joint_*), each tensile and shear (issue 13). The final counts go to stdout.

Use Debian's /usr/bin/python3 (numpy, matplotlib):
    /usr/bin/python3 tools/plot_fractures.py results/run/histories.csv results/run/plots/fractures.png
"""

import argparse
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from histories import read_histories  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SERIES = (("fracture_total", "all", "black", "-", 2.0),
          ("fracture_rock_tensile", "new rock cracks, tensile", "tab:orange", "-", 1.3),
          ("fracture_rock_shear", "new rock cracks, shear", "tab:purple", "-", 1.3),
          ("fracture_joint_tensile", "old joints failed, tensile", "tab:orange", "--", 1.3),
          ("fracture_joint_shear", "old joints failed, shear", "tab:purple", "--", 1.3))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("histories", help="a run's histories.csv")
    p.add_argument("png", help="the figure to write")
    args = p.parse_args()
    h = read_histories(args.histories)
    missing = [name for name, *_ in SERIES if name not in h]
    if missing:
        raise SystemExit(f"{args.histories}: no column(s) {', '.join(missing)} (an fdemcl before "
                         "issue 13?)")
    fig, ax = plt.subplots(figsize=(7.5, 5.0), dpi=120)
    for name, label, color, style, width in SERIES:
        ax.plot(1e3 * h["time"], h[name], color=color, ls=style, lw=width, label=label)
        print(f"{label:30s} {int(h[name][-1]):8d}")
    for origin in ("rock", "joint"):
        print(f"{origin + ' length (m)':30s} {h['fracture_' + origin + '_length'][-1]:8.4g}")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("broken joint elements")
    ax.set_title("Fractures: new cracks through rock and failures of old joints")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    pathlib.Path(args.png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.png)
    plt.close(fig)


if __name__ == "__main__":
    main()
