#!/usr/bin/python3
"""Throw, muck-pile profile and PPV of a bench_blast run (cases/bench_blast/README.md).

Reads a run folder (docs/outputs.md): fragments.csv (final fragments: area, centroid,
velocity), state.h5 (the final node positions, triangles and joint states; written also by a
run that was interrupted, which writes no last frame), the first triangle frame of frames.pvd
(the reference positions, for each node's displacement), histories.csv (monitor velocities) and
summary.json (the scene, for the holes). Writes into --out (default DIR/figures):

- profile.png: the section before (first frame) and at the end (state.h5), the rock's upper
  outline along x (the highest rock point in each x bin: the muck pile's profile once the
  rock has landed), the fragments' centroids coloured by their speed, and, for fragments still
  in flight above the floor, where each would land on the floor flying on ballistically (no
  drag, no collisions; an estimate of the pile's reach, marked as such; in flight: faster than
  --min-speed with the centroid above the section's first outline);
- throw.png: the throw distance histogram, area-weighted: each fragment's horizontal
  displacement (area-weighted mean of its triangles' nodes' displacement x; + is out of the
  face; the fragments are found again from state.h5 as fdemcl does, triangles joined by intact
  joints and shared nodes, and their count checked against fragments.csv), and the projected
  landing distance from the toe;
- ppv.png: velocity magnitude at each monitor against time, and the PPV (peak |v|) of the
  monitors behind the last hole against their distance from it.

and prints one table (profile.csv: x bin, outline before and after, fragment area over the bin)
and the PPV table (ppv.csv) beside the figures.

Use Debian's /usr/bin/python3 (numpy, matplotlib, python3-vtk9). Example:
    /usr/bin/python3 tools/bench_blast_profile.py results/bench_blast
    /usr/bin/python3 tools/bench_blast_profile.py results/bench_blast --bin 0.5 --floor-y 0
"""

import argparse
import csv
import json
import math
import pathlib
import re
import sys
import tomllib
import xml.etree.ElementTree as ET

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

G = 9.81


def read_csv_columns(path):
    """{column: np.array} of a CSV whose '#' lines are comments."""
    with open(path, newline="") as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    if not rows:
        raise SystemExit(f"{path}: empty")
    head, body = rows[0], rows[1:]
    data = np.array([[float(v) for v in r] for r in body]) if body else np.zeros((0, len(head)))
    return {h: data[:, i] for i, h in enumerate(head)}


def triangle_frames(run):
    """(time, path) of every triangle frame listed in run/frames.pvd, in time order."""
    pvd = run / "frames.pvd"
    if not pvd.exists():
        raise SystemExit(f"{pvd}: missing (run with output.frame_interval > 0)")
    frames = []
    for ds in ET.parse(pvd).getroot().iter("DataSet"):
        if ds.get("part") == "0":
            frames.append((float(ds.get("timestep")), run / ds.get("file")))
    if not frames:
        raise SystemExit(f"{pvd}: no triangle frames")
    return sorted(frames)


def read_frame(path):
    """Node positions (n x 2), displacement (n x 2), triangles (t x 3) and the triangles'
    fragment ids (or None) of one triangles_NNNN.vtu."""
    import vtk  # python3-vtk9
    from vtk.util.numpy_support import vtk_to_numpy

    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(str(path))
    r.Update()
    g = r.GetOutput()
    x = vtk_to_numpy(g.GetPoints().GetData())[:, :2].astype(float)
    u = vtk_to_numpy(g.GetPointData().GetArray("displacement"))[:, :2].astype(float)
    tri = vtk_to_numpy(g.GetCells().GetConnectivityArray()).reshape(-1, 3)
    frag = g.GetCellData().GetArray("fragment")
    frag = vtk_to_numpy(frag).astype(int) if frag is not None else None
    return x, u, tri, frag


def read_state(run):
    """Final positions (n x 2), triangles (t x 3), joint nodes (j x 4) and joint flags of
    run/state.h5, and its time."""
    import h5py

    with h5py.File(run / "state.h5", "r") as f:
        return (np.asarray(f["x"]), np.asarray(f["triangles"]), np.asarray(f["joint_nodes"]),
                np.asarray(f["joint_flags"]), float(f.attrs["time"]))


def fragment_labels(n_nodes, tri, joint_nodes, joint_flags):
    """Each triangle's fragment (docs/outputs.md fragments.csv): triangles connected through
    intact joints (flag bit 3, value 8, unset) and shared nodes; labels by area rank are left
    to the caller."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    nt = len(tri)
    node_tri = np.full(n_nodes, -1)
    node_tri[tri.ravel()] = np.repeat(np.arange(nt), 3)
    rows = [np.repeat(np.arange(nt), 3)]  # triangle -> its nodes (vertices nt + node)
    cols = [nt + tri.ravel()]
    intact = (joint_flags & 8) == 0
    if len(joint_nodes):
        rows.append(node_tri[joint_nodes[intact, 0]])
        cols.append(node_tri[joint_nodes[intact, 2]])
    r, c = np.concatenate(rows), np.concatenate(cols)
    g = coo_matrix((np.ones(len(r)), (r, c)), shape=(nt + n_nodes, nt + n_nodes))
    _, labels = connected_components(g, directed=False)
    return labels[:nt]


def triangle_areas(x, tri):
    a, b, c = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    return 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
                        - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1]))


def outline(x, tri, edges):
    """The highest rock point in each x bin [edges[i], edges[i+1]): every triangle's top,
    sampled at its three nodes and centroid (NaN where a bin holds no rock)."""
    top = np.full(len(edges) - 1, np.nan)
    pts = np.concatenate([x[tri].reshape(-1, 2), x[tri].mean(axis=1)])
    k = np.digitize(pts[:, 0], edges) - 1
    ok = (k >= 0) & (k < len(top))
    np.fmax.at(top, k[ok], pts[ok, 1])
    return top


def landing_x(x, y, vx, vy, floor_y):
    """Where a fragment at (x, y) with velocity (vx, vy) reaches y = floor_y flying under
    gravity alone: y + vy t - g t^2 / 2 = floor_y, the positive root."""
    dy = y - floor_y
    t = (vy + np.sqrt(np.maximum(vy * vy + 2.0 * G * dy, 0.0))) / G
    return x + vx * t


def scene_of(run, summary):
    """The scene's TOML (holes, monitors), read from summary.json's `scene`, else None."""
    path = pathlib.Path(summary.get("scene", ""))
    for p in (path, run / path.name):
        if p.is_file():
            with open(p, "rb") as f:
                return tomllib.load(f)
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", type=pathlib.Path, help="a bench_blast run folder")
    ap.add_argument("--out", type=pathlib.Path, help="figure folder (default RUN/figures)")
    ap.add_argument("--bin", type=float, default=0.5, help="x bin of the profile, m")
    ap.add_argument("--floor-y", type=float, default=0.0, help="floor level, m")
    ap.add_argument("--toe-x", type=float, default=0.0, help="x of the toe, m")
    ap.add_argument("--reach", type=float, default=20.0,
                    help="the profile figure shows this far beyond the section's front, m")
    ap.add_argument("--min-speed", type=float, default=0.5,
                    help="fragments faster than this (m/s) count as thrown in the landing "
                         "projection")
    a = ap.parse_args()
    run = a.run
    out = a.out or run / "figures"
    out.mkdir(parents=True, exist_ok=True)
    summary = json.loads((run / "summary.json").read_text())
    scene = scene_of(run, summary)
    t_end = summary.get("simulated_time", float("nan"))

    # fragments and the frames
    fr = read_csv_columns(run / "fragments.csv")
    frames = triangle_frames(run)
    x0, u0, tri0, _ = read_frame(frames[0][1])
    x1, tri1, joint_nodes, joint_flags, t_state = read_state(run)
    if len(x1) != len(x0):
        raise SystemExit(f"{run}: state.h5 has {len(x1)} nodes, {frames[0][1]} {len(x0)}")
    u1 = x1 - (x0 - u0)  # displacement from the reference positions
    lo = min(x0[:, 0].min(), x1[:, 0].min())
    hi = max(x0[:, 0].max(), x1[:, 0].max())
    edges = np.arange(math.floor(lo / a.bin) * a.bin, hi + a.bin, a.bin)
    centres = 0.5 * (edges[1:] + edges[:-1])
    before = outline(x0, tri0, edges)
    after = outline(x1, tri1, edges)

    # throw of each fragment: area-weighted mean horizontal displacement of its triangles, the
    # fragments ranked by area (0 = the largest, the rock mass left behind)
    area1 = triangle_areas(x1, tri1)
    n_frag = len(fr["id"])
    labels = fragment_labels(len(x1), tri1, joint_nodes, joint_flags)
    n_found = labels.max() + 1
    w = np.bincount(labels, weights=area1, minlength=n_found)
    s = np.bincount(labels, weights=area1 * u1[tri1, 0].mean(axis=1), minlength=n_found)
    rank = np.argsort(-w, kind="stable")
    frag_area = w[rank]
    throw = (s / np.maximum(w, 1e-300))[rank]
    if n_found != n_frag:
        print(f"warning: {n_found} fragments in state.h5, {n_frag} in fragments.csv",
              file=sys.stderr)
    speed = np.hypot(fr["velocity_x"], fr["velocity_y"])
    # in flight: moving, and out of the section as it was (above the first frame's outline)
    ground = np.interp(fr["centroid_x"], centres[np.isfinite(before)],
                       before[np.isfinite(before)])
    flying = (speed > a.min_speed) & (fr["centroid_y"] > ground + a.bin)
    land = landing_x(fr["centroid_x"], fr["centroid_y"], fr["velocity_x"], fr["velocity_y"],
                     a.floor_y)
    pile = np.bincount(np.clip(np.digitize(fr["centroid_x"], edges) - 1, 0, len(centres) - 1),
                       weights=fr["area"], minlength=len(centres)) / a.bin

    with open(out / "profile.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["x", "outline_before", "outline_after", "fragment_area_per_m"])
        for row in zip(centres, before, after, pile):
            w.writerow([f"{v:.6g}" for v in row])

    # profile.png
    fig, ax = plt.subplots(figsize=(11, 5))
    ax.plot(centres, before, color="0.6", lw=1.2, label="outline before (first frame)")
    ax.plot(centres, after, color="k", lw=1.5, label=f"outline at t = {t_state:.4g} s")
    small = fr["area"] < 0.5 * fr["area"].max() if n_frag else np.zeros(0, bool)
    sc = ax.scatter(fr["centroid_x"][small], fr["centroid_y"][small],
                    s=np.clip(fr["area"][small] * 40, 2, 60), c=speed[small], cmap="viridis",
                    label="fragment centroids (size ~ area)")
    if n_frag:
        fig.colorbar(sc, ax=ax, label="fragment speed, m/s")
    if flying.any():
        ax.scatter(land[flying], np.full(flying.sum(), a.floor_y), marker="|", color="tab:red",
                   s=40, label="ballistic landing of fragments in flight (estimate)")
    if scene:
        for b in scene.get("borehole", []):
            ax.plot(*b["center"], "r*", ms=9)
    ax.set_xlabel("x, m (toe at %.3g)" % a.toe_x)
    ax.set_ylabel("y, m (floor at %.3g)" % a.floor_y)
    ax.set_aspect("equal")
    ax.set_xlim(lo - 1.0, hi + a.reach)
    ax.set_ylim(np.nanmin(before) - 1.0, np.nanmax(before) + 6.0)
    ax.legend(loc="upper left", fontsize=7)
    ax.set_title(f"{run.name}: section and muck-pile outline, t = {t_end:.4g} s")
    fig.tight_layout()
    fig.savefig(out / "profile.png", dpi=150)
    plt.close(fig)

    # throw.png (the largest fragment, the rock mass behind, left out)
    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    moved = np.arange(n_found) > 0
    if moved.any():
        axs[0].hist(throw[moved], bins=40, weights=frag_area[moved])
    axs[0].set_xlabel("horizontal throw (displacement x of the fragment), m")
    axs[0].set_ylabel("fragment area, m^2")
    axs[0].set_title(f"throw at t = {t_end:.4g} s (all fragments but the largest)")
    if flying.any():
        axs[1].hist(land[flying] - a.toe_x, bins=40, weights=fr["area"][flying],
                    color="tab:red")
    axs[1].set_xlabel("projected landing distance from the toe, m")
    axs[1].set_ylabel("fragment area, m^2")
    axs[1].set_title(f"ballistic estimate, {int(flying.sum())} fragments above "
                     f"{a.min_speed:g} m/s")
    fig.tight_layout()
    fig.savefig(out / "throw.png", dpi=150)
    plt.close(fig)

    # ppv.png
    h = read_csv_columns(run / "histories.csv")
    names = sorted({m.group(1) for k in h for m in [re.match(r"monitor_(.+)_vx$", k)] if m})
    points = {}
    for name, m in summary.get("monitors", {}).items():
        p = re.findall(r"[-+0-9.eE]+", m.get("point", ""))
        if len(p) == 2:
            points[name] = (float(p[0]), float(p[1]))
    last_hole = None
    if scene and scene.get("borehole"):
        last_hole = max(scene["borehole"], key=lambda b: b.get("detonation_time", 0.0))["center"]
    rows = []
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5))
    for name in names:
        v = np.hypot(h[f"monitor_{name}_vx"], h[f"monitor_{name}_vy"])
        ppv = float(v.max()) if len(v) else float("nan")
        t_ppv = float(h["time"][int(v.argmax())]) if len(v) else float("nan")
        d = (math.dist(points[name], last_hole) if last_hole and name in points
             else float("nan"))
        rows.append((name, points.get(name, (math.nan, math.nan)), d, ppv, t_ppv))
        axs[0].plot(h["time"] * 1e3, v, lw=0.8, label=name)
    axs[0].set_xlabel("t, ms")
    axs[0].set_ylabel("|v|, m/s")
    axs[0].set_yscale("log")
    axs[0].legend(fontsize=7)
    axs[0].set_title("particle speed at the monitors")
    behind = [r for r in rows if last_hole and r[1][0] < last_hole[0]]
    if behind:
        d = np.array([r[2] for r in behind])
        p = np.array([r[3] for r in behind])
        axs[1].loglog(d, p, "o-")
        for r in behind:
            axs[1].annotate(r[0], (r[2], r[3]), fontsize=7)
    axs[1].set_xlabel("distance from the last hole, m")
    axs[1].set_ylabel("PPV, m/s")
    axs[1].set_title("PPV behind the bench")
    fig.tight_layout()
    fig.savefig(out / "ppv.png", dpi=150)
    plt.close(fig)
    with open(out / "ppv.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["monitor", "x", "y", "distance_from_last_hole", "ppv", "time_of_ppv"])
        for name, (px, py), d, ppv, tp in rows:
            w.writerow([name, px, py, f"{d:.4g}", f"{ppv:.6g}", f"{tp:.6g}"])

    print(f"{run}: t = {t_end:.6g} s, {n_frag} fragments, "
          f"{int(flying.sum())} in flight above {a.min_speed:g} m/s")
    if n_found > 1:
        m = moved
        print(f"  throw of the fragments but the largest (area-weighted): mean "
              f"{np.average(throw[m], weights=frag_area[m]):.4g} m, max {throw[m].max():.4g} m,"
              f" {frag_area[m].sum():.4g} m^2 broken loose")
    if flying.any():
        print(f"  projected landing from the toe: mean "
              f"{np.average(land[flying] - a.toe_x, weights=fr['area'][flying]):.4g} m, "
              f"max {(land[flying] - a.toe_x).max():.4g} m")
    print("  monitor   distance from last hole (m)   PPV (m/s)   at t (s)")
    for name, _, d, ppv, tp in rows:
        print(f"  {name:8s}  {d:10.3g}                    {ppv:10.4g}  {tp:10.4g}")
    print(f"figures and tables in {out}")


if __name__ == "__main__":
    sys.exit(main())
