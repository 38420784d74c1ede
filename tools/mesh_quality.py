#!/usr/bin/python3
"""The thinnest triangles of a mesh, from a run's triangles frame (frames/triangles_0000.vtu).

The smallest triangle sets the stable time step of the whole model (docs/physics.md, the stable
step): this lists the triangles' heights (twice the area over the longest side), their quantiles,
and the sites where the thinnest lie (triangles within 0.3 m of each other are one site), so
that a sliver can be traced to its cause (in bench_blast: shallow joint crossings, docs/scene.md
"Shallow crossings").

    /usr/bin/python3 tools/mesh_quality.py RUN/frames/triangles_0000.vtu [--sites 10]
"""
import argparse

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader


def triangle_heights(path):
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    points = vtk_to_numpy(grid.GetPoints().GetData())[:, :2]
    corners = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, 3)
    a, b, c = (points[corners[:, k]] for k in range(3))
    area2 = np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
                   - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1]))
    sides = np.stack([np.hypot(*(b - a).T), np.hypot(*(c - b).T), np.hypot(*(a - c).T)], 1)
    return area2 / sides.max(1), sides, (a + b + c) / 3


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("frame", help="a triangles frame (.vtu) of fdemcl run")
    parser.add_argument("--sites", type=int, default=10, help="how many sites to list")
    args = parser.parse_args()
    height, sides, centroid = triangle_heights(args.frame)
    q = np.percentile(height, [0.01, 0.1, 1, 50]) * 1e3
    print(f"{len(height)} triangles; height: smallest {height.min() * 1e3:.2f} mm, quantiles "
          f"0.01 % {q[0]:.1f}, 0.1 % {q[1]:.1f}, 1 % {q[2]:.1f}, median {q[3]:.1f} mm")
    sites = []  # [centroid, smallest height, count, longest side there]
    for t in np.argsort(height)[:400]:
        for site in sites:
            if np.hypot(*(centroid[t] - site[0])) < 0.3:
                site[2] += 1
                break
        else:
            sites.append([centroid[t], height[t], 1, sides[t].max()])
    for site in sites[:args.sites]:
        print(f"  ({site[0][0]:.2f}, {site[0][1]:.2f}): {site[1] * 1e3:.1f} mm high, "
              f"{site[2]} of the 400 thinnest, sides up to {site[3] * 1e3:.0f} mm")


if __name__ == "__main__":
    main()
