#!/usr/bin/python3
"""Where the joint elements have broken, from one joints frame (frames/joints_NNNN.vtu,
docs/outputs.md): new cracks through rock (fracture = 1) in red, failed pre-existing joints
(fracture = 2) in blue, intact elements in grey (every 20th). Prints the counts, and with
--centre X,Y how many broken elements lie within 1 ... 10 m of that point (a hole), below
y = 0 (a bench floor) and left of --behind X; with --front C,T also how many failed
pre-existing joints lie more than C T + 0.5 m from it, where a wave leaving it at t = 0 at speed
C (a P wave) has not been by the frame's time T: failures that are not the blast's.

Use Debian's /usr/bin/python3 (numpy, matplotlib, python3-vtk9):
    /usr/bin/python3 tools/plot_broken_joints.py RUN/frames/joints_0004.vtu broken.png \\
        --centre=-4.57,4 --behind=-8.57 --front=5212,0.002
"""
import argparse

import matplotlib
import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("frame")
    ap.add_argument("out")
    ap.add_argument("--centre", help="X,Y: count broken elements by distance from it")
    ap.add_argument("--behind", type=float, help="count broken elements with x below this")
    ap.add_argument("--front", help="C,T: count failed joints beyond C T + 0.5 m of --centre")
    a = ap.parse_args()

    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(a.frame)
    r.Update()
    g = r.GetOutput()
    pts = vtk_to_numpy(g.GetPoints().GetData())[:, :2]
    conn = vtk_to_numpy(g.GetCells().GetConnectivityArray())
    off = vtk_to_numpy(g.GetCells().GetOffsetsArray())
    # each joint cell is its four nodes: the midpoint of their positions
    mid = np.add.reduceat(pts[conn], off[:-1], axis=0) / np.diff(off)[:, None]
    fracture = vtk_to_numpy(g.GetCellData().GetArray("fracture"))
    broken = fracture > 0
    print("joint elements %d, broken %d: new cracks through rock %d, failed joints %d"
          % (len(fracture), broken.sum(), (fracture == 1).sum(), (fracture == 2).sum()))
    if a.centre:
        c = np.array([float(v) for v in a.centre.split(",")])
        d = np.linalg.norm(mid - c, axis=1)
        print("broken within R of (%g, %g): " % tuple(c) +
              ", ".join("%g m %d" % (R, (broken & (d < R)).sum()) for R in (1, 2, 4, 6, 10)))
        if a.front:
            speed, t = (float(v) for v in a.front.split(","))
            print("failed joints beyond %g m (%g m/s x %g s + 0.5 m): %d"
                  % (speed * t + 0.5, speed, t, ((fracture == 2) & (d > speed * t + 0.5)).sum()))
    print("broken below y = 0: %d (below -1 m: %d, below -2 m: %d)"
          % ((broken & (mid[:, 1] < 0)).sum(), (broken & (mid[:, 1] < -1)).sum(),
             (broken & (mid[:, 1] < -2)).sum()))
    if a.behind is not None:
        print("broken at x < %g: %d" % (a.behind, (broken & (mid[:, 0] < a.behind)).sum()))

    fig, ax = plt.subplots(figsize=(13, 6))
    ax.scatter(mid[~broken, 0][::20], mid[~broken, 1][::20], s=0.1, c="0.85")
    ax.scatter(mid[fracture == 1, 0], mid[fracture == 1, 1], s=0.2, c="r",
               label="new crack through rock")
    ax.scatter(mid[fracture == 2, 0], mid[fracture == 2, 1], s=0.2, c="b",
               label="pre-existing joint failed")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(markerscale=20, loc="upper right")
    ax.set_title(a.frame)
    fig.savefig(a.out, dpi=110, bbox_inches="tight")


if __name__ == "__main__":
    main()
