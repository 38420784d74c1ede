#!/usr/bin/python3
"""Figures and numbers of the throw-blasting case (cases/throw_blast; the seed's section 4.2).

Reads two finished runs of cases/throw_blast/scene.toml, one with detonation gas (GAS_DIR) and
one with the stress wave only (NOGAS_DIR, `--set borehole.0.gas=false`), and writes into
OUT_DIR:

  fractures.png   the seed's Figure 8a: fracture count against time, both scenarios, total,
                  tensile and shear (the seed's final totals marked)
  velocity_A.png  Figure 8b: velocity at monitor A (free face above the hole), both scenarios
  chamber.png     Figure 8c: chamber area and gas pressure against time, with gas (log
                  pressure axis; the no-gas wall pressure pulse for comparison)
  frames.png      Figure 7: the with-gas run at four instants, triangles coloured by fragment
                  (largest fragment grey), broken joints in black; a speed strip below
  passing.png     fragment passing curves by area (fragments.csv), X50 and X80 marked
  ppv.png         peak particle velocity against distance from the hole (0, 0), log-log, with a
                  power law PPV = k R^-b fitted to the monitors inside the rock mass (a monitor
                  on the free face, such as A, records the throw, not the attenuating wave, and
                  is drawn but left out of the fit)

and prints a summary: fracture counts, their ratio, peak speed at A, crack length, the extent
of the damaged zone (largest distance from the hole of a broken joint, state 2 in the last
joints_NNNN.vtu; each joint's centroid is taken at its initial position, from the first
frame, since thrown blocks carry their cracks metres away), X50/X80/largest and wall times.

Use Debian's /usr/bin/python3 (numpy, matplotlib, vtk). Example:
    /usr/bin/python3 tools/throw_blast_figures.py results/throw_blast/gas \\
        results/throw_blast/no_gas cases/throw_blast
--json PATH also writes the numbers as JSON (tools/throw_blast_study.py imports collect()).
"""

import argparse
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from histories import read_histories  # noqa: E402
from plot_fragments import passing_curve, passing_size, read_fragments  # noqa: E402

HOLE = (0.0, 0.0)
DOMAIN = (-8.0, 8.0, -5.0, 2.0)          # x0, x1, y0, y1 of the 16 m x 7 m model
SEED = {"gas": 3367, "no_gas": 1901}     # the seed's final fracture counts (section 4.2)
LABEL = {"gas": "with gas", "no_gas": "without gas (stress wave only)"}
COLOUR = {"gas": "tab:red", "no_gas": "tab:blue"}
STYLE = {"gas": "-", "no_gas": "--"}
SURFACE_TOL = 0.1                        # m: monitors this close to the free face are not fitted


# ---------------------------------------------------------------------------------------------
# reading

def read_summary(run_dir):
    with open(os.path.join(run_dir, "summary.json")) as f:
        return json.load(f)


def frame_list(run_dir):
    """[(time, triangles vtu, joints vtu)] from frames.pvd, in time order."""
    root = ET.parse(os.path.join(run_dir, "frames.pvd")).getroot()
    parts = {}
    for ds in root.iter("DataSet"):
        t = float(ds.get("timestep"))
        f = os.path.join(run_dir, ds.get("file"))
        kind = "joints" if "joints_" in os.path.basename(f) else "triangles"
        parts.setdefault(ds.get("file").replace("joints_", "triangles_"), {"time": t})[kind] = f
    frames = [(p["time"], p.get("triangles"), p.get("joints")) for p in parts.values()]
    return sorted(frames, key=lambda x: x[0])


def read_vtu(path):
    """(points (n, 2), connectivity (cells, k), cell arrays, point arrays) of a .vtu file."""
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy

    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    points = vtk_to_numpy(grid.GetPoints().GetData())[:, :2].astype(float)
    cells = grid.GetCells()
    offsets = vtk_to_numpy(cells.GetOffsetsArray())
    conn = vtk_to_numpy(cells.GetConnectivityArray())
    k = int(offsets[1] - offsets[0]) if len(offsets) > 1 else 0
    conn = conn.reshape(-1, k) if k else conn.reshape(0, 0)
    cd, pd = grid.GetCellData(), grid.GetPointData()
    cell = {cd.GetArrayName(i): vtk_to_numpy(cd.GetArray(i)) for i in range(cd.GetNumberOfArrays())}
    point = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i))
             for i in range(pd.GetNumberOfArrays())}
    return points, conn, cell, point


# ---------------------------------------------------------------------------------------------
# numbers

def speed(h, name):
    return np.hypot(h["monitor_%s_vx" % name], h["monitor_%s_vy" % name])


def monitors(summary):
    """{name: (x, y)} from summary.json's "(x, y)" strings."""
    out = {}
    for name, m in summary.get("monitors", {}).items():
        x, y = (float(v) for v in m["point"].strip("()").split(","))
        out[name] = (x, y)
    return out


def damaged_zone(run_dir):
    """Largest distance from the hole of a broken joint (state 2 in the last frame), measured
    at the joints' initial positions (first frame); also at their current positions."""
    frames = [f for f in frame_list(run_dir) if f[2]]
    if not frames:
        return float("nan"), float("nan"), 0
    p0, c0, _, _ = read_vtu(frames[0][2])
    p1, c1, cell, _ = read_vtu(frames[-1][2])
    broken = np.asarray(cell["state"]) == 2
    if not broken.any():
        return 0.0, 0.0, 0
    if c0.shape != c1.shape:
        raise SystemExit("%s: joint frames differ in size" % run_dir)
    r0 = np.hypot(*(p0[c0[broken]].mean(axis=1) - HOLE).T)
    r1 = np.hypot(*(p1[c1[broken]].mean(axis=1) - HOLE).T)
    return float(r0.max()), float(r1.max()), int(broken.sum())


def collect(run_dir):
    """The numbers of one run as a dict."""
    s = read_summary(run_dir)
    h = read_histories(os.path.join(run_dir, "histories.csv"))
    sizes, areas = read_fragments(os.path.join(run_dir, "fragments.csv"))
    d, fraction = passing_curve(sizes, areas)
    extent, extent_now, broken = damaged_zone(run_dir)
    mons = monitors(s)
    ppv = {}
    for name, (x, y) in mons.items():
        col = "monitor_%s_vx" % name
        v = speed(h, name) if col in h else None
        ppv[name] = {"point": [x, y], "distance": math.hypot(x - HOLE[0], y - HOLE[1]),
                     "ppv": float(v.max()) if v is not None else
                     s["monitors"][name]["peak_particle_velocity"],
                     "ppv_summary": s["monitors"][name].get("peak_particle_velocity")}
    fr = s.get("fractures", {})
    return {
        "dir": run_dir,
        "status": s.get("status"),
        "simulated_time": s.get("simulated_time"),
        "triangles": s.get("triangles"), "joints": s.get("joints"), "nodes": s.get("nodes"),
        "steps": s.get("steps"), "dt": s.get("dt"),
        "fractures_total": int(fr.get("total", h["fracture_total"][-1])),
        "fractures_tensile": int(fr.get("tensile", h["fracture_tensile"][-1])),
        "fractures_shear": int(fr.get("shear", h["fracture_shear"][-1])),
        "crack_length": float(fr.get("length", h["fracture_length"][-1])),
        "peak_speed_A": ppv["A"]["ppv"] if "A" in ppv else float("nan"),
        "final_speed_A": float(speed(h, "A")[-1]) if "monitor_A_vx" in h else float("nan"),
        "max_speed": float(h["max_speed"].max()) if "max_speed" in h else float("nan"),
        # issue 12's checks: runaway elements after 10 ms, overlap of rock by rock, contact work
        "max_speed_after_10ms": float(h["max_speed"][h["time"] > 0.01].max())
        if "max_speed" in h and (h["time"] > 0.01).any() else float("nan"),
        "overlap_largest": float(h["overlap_largest_fraction"].max())
        if "overlap_largest_fraction" in h else float("nan"),
        "overlap_area": float(h["overlap_area_fraction"].max())
        if "overlap_area_fraction" in h else float("nan"),
        "contact_work": float(h["energy_contact"][-1]) if "energy_contact" in h else float("nan"),
        "load_work": float(h["energy_external_work"][-1] + h["energy_gas_work"][-1]),
        "ppv": ppv,
        "damaged_zone": extent, "damaged_zone_current": extent_now, "broken_joints": broken,
        "fragments": len(d),
        "x50": passing_size(d, fraction, 0.5), "x80": passing_size(d, fraction, 0.8),
        "largest": float(d[-1]) if len(d) else float("nan"),
        "largest_fraction": float(areas.max() / areas.sum()) if len(d) else float("nan"),
        "x50_summary": s.get("fragments", {}).get("x50"),
        "wall_time": s.get("wall_time"),
        "element_updates_per_second": s.get("element_updates_per_second"),
        "energy_balance_error_relative": s.get("energy_balance_error_relative"),
        "device": s.get("device"),
        "peak_pressure": float(h["borehole_0_pressure"].max())
        if "borehole_0_pressure" in h else float("nan"),
        "final_pressure": float(h["borehole_0_pressure"][-1])
        if "borehole_0_pressure" in h else float("nan"),
        "final_area": float(h["borehole_0_area"][-1]) if "borehole_0_area" in h else float("nan"),
    }


def fit_power_law(r, v):
    """k, b of v = k r^-b (least squares in log-log); None with fewer than two points."""
    r, v = np.asarray(r, float), np.asarray(v, float)
    ok = (r > 0) & (v > 0)
    if ok.sum() < 2:
        return None
    slope, intercept = np.polyfit(np.log(r[ok]), np.log(v[ok]), 1)
    return math.exp(intercept), -slope


def fit_set(ppv, top=DOMAIN[3]):
    """Monitors inside the rock mass (not on the free face)."""
    return [n for n, m in ppv.items() if top - m["point"][1] > SURFACE_TOL]


# ---------------------------------------------------------------------------------------------
# figures

def fig_fractures(hist, out):
    fig, ax = plt.subplots(figsize=(7.5, 5.0), dpi=120)
    kinds = (("fracture_total", "total", "black"), ("fracture_tensile", "tensile", "tab:orange"),
             ("fracture_shear", "shear", "tab:purple"))
    for case in ("gas", "no_gas"):
        h = hist[case]
        for col, what, c in kinds:
            ax.plot(1e3 * h["time"], h[col], color=c, ls=STYLE[case], lw=1.8 if what == "total"
                    else 1.2, label="%s, %s" % (what, LABEL[case]))
    t_end = 1e3 * max(h["time"][-1] for h in hist.values())
    for case in ("gas", "no_gas"):
        ax.axhline(SEED[case], color="grey", lw=0.8, ls=":")
        ax.text(0.01 * t_end, SEED[case], "seed, final, %s: %d" % (LABEL[case].split(" (")[0],
                                                                     SEED[case]),
                va="bottom", ha="left", fontsize=8, color="grey")
    ax.set_xlim(0, t_end)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("broken joints")
    ax.set_title("Fracture count (seed Fig. 8a)")
    ax.grid(alpha=0.3)
    ax.set_ylim(0, 1.08 * max(max(SEED.values()), max(h["fracture_total"].max()
                                                        for h in hist.values())))
    ax.legend(fontsize=8, loc="upper right", bbox_to_anchor=(1.0, 0.9))
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def fig_velocity(hist, out):
    fig, ax = plt.subplots(figsize=(7.5, 5.0), dpi=120)
    for case in ("gas", "no_gas"):
        h = hist[case]
        t = 1e3 * h["time"]
        ax.plot(t, speed(h, "A"), color=COLOUR[case], ls="-", lw=1.8,
                label="|v|, %s" % LABEL[case])
        ax.plot(t, h["monitor_A_vy"], color=COLOUR[case], ls=":", lw=1.2,
                label="v_y, %s" % LABEL[case])
    ax.axhline(0, color="black", lw=0.6)
    ax.set_xlim(0, 1e3 * max(h["time"][-1] for h in hist.values()))
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("velocity at A (m/s)")
    ax.set_title("Velocity at monitor A (0, 1.99), free face above the hole (seed Fig. 8b)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def fig_chamber(hist, out):
    h = hist["gas"]
    t = 1e3 * h["time"]
    fig, ax = plt.subplots(figsize=(7.5, 5.0), dpi=120)
    ax.plot(t, h["borehole_0_area"], color="tab:green", lw=1.8, label="chamber area (with gas)")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("chamber area (m$^2$)", color="tab:green")
    ax.tick_params(axis="y", colors="tab:green")
    ax.set_xlim(0, t[-1])
    ax.set_ylim(0, None)
    ax.grid(alpha=0.3)
    ax2 = ax.twinx()
    p = h["borehole_0_pressure"]
    ax2.semilogy(t[p > 0], p[p > 0], color="tab:red", lw=1.8, label="gas pressure (with gas)")
    hn = hist.get("no_gas")
    if hn is not None and "borehole_0_pressure" in hn:
        pn = hn["borehole_0_pressure"]
        ax2.semilogy(1e3 * hn["time"][pn > 0], pn[pn > 0], color="tab:blue", lw=1.0, ls="--",
                     label="wall pressure pulse (without gas)")
    ax2.set_ylabel("pressure (Pa)", color="tab:red")
    ax2.tick_params(axis="y", colors="tab:red")
    lo = max(p[p > 0].min() / 3, 1e3) if (p > 0).any() else 1e3
    ax2.set_ylim(lo, 3 * p.max())
    lines = ax.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax2.legend(lines[0] + lines2[0], lines[1] + lines2[1], fontsize=8, loc="center right")
    ax.set_title("Chamber area and pressure (seed Fig. 8c)")
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def pick_frames(frames, times):
    """Indices into frames of the frames nearest to the requested times (no duplicates)."""
    ts = np.array([f[0] for f in frames])
    chosen = []
    for t in times:
        order = np.argsort(np.abs(ts - t))
        for i in order:
            if i not in chosen:
                chosen.append(int(i))
                break
    return sorted(chosen)


def fragment_colours(fragment, areas):
    """Face colours: a qualitative map by fragment id, the largest fragment neutral grey."""
    palette = plt.get_cmap("tab20")(np.array([i for i in range(20) if i not in (14, 15)]))
    ids = np.asarray(fragment, int)
    total = np.bincount(ids, weights=areas, minlength=ids.max() + 1)
    largest = int(np.argmax(total))
    # spread consecutive ids over the palette (ids are sorted by size; neighbours touch often)
    colours = palette[(ids * 7) % len(palette)]
    colours[ids == largest] = (0.75, 0.75, 0.75, 1.0)
    return colours


def fig_frames(run_dir, out, times=None):
    frames = [f for f in frame_list(run_dir) if f[1]]
    if not frames:
        raise SystemExit("%s: no frames" % run_dir)
    t_end = frames[-1][0]
    if times is None:
        times = [0.1 * t_end, 0.2 * t_end, 0.5 * t_end, t_end]
    idx = pick_frames(frames, times)
    x0, x1, y0, y1 = DOMAIN
    pad, head = 0.3, 3.0                                   # room above the face for the throw
    data = []
    vmax = 0.0
    for i in idx:
        t, tri_file, joint_file = frames[i]
        pts, conn, cell, point = read_vtu(tri_file)
        polys = pts[conn]
        a = 0.5 * np.abs((polys[:, 1, 0] - polys[:, 0, 0]) * (polys[:, 2, 1] - polys[:, 0, 1])
                         - (polys[:, 2, 0] - polys[:, 0, 0]) * (polys[:, 1, 1] - polys[:, 0, 1]))
        v = point["velocity"]
        sp = np.hypot(v[:, 0], v[:, 1])[conn].mean(axis=1)
        vmax = max(vmax, float(np.percentile(sp, 99.9)))
        cracks = None
        if joint_file:
            jp, jc, jcell, _ = read_vtu(joint_file)
            broken = np.asarray(jcell["state"]) == 2
            q = jp[jc[broken]]                            # (n, 4, 2): faces 0-1 and 2-3
            cracks = np.concatenate([q[:, 0:2], q[:, 2:4]])
        frag = cell.get("fragment")
        data.append((t, polys, a, frag, sp, cracks))
    vmax = 10 ** math.ceil(math.log10(max(vmax, 1.0)))
    norm = LogNorm(vmax / 1e3, vmax)          # the wave (~1 m/s) and the throw (~10-100 m/s)

    n = len(data)
    width = x1 - x0 + 2 * pad
    height = y1 - y0 + head + pad
    panel_w = 4.6
    fig, axes = plt.subplots(2, n, figsize=(panel_w * n, 2 * panel_w * height / width + 1.2),
                             dpi=130, squeeze=False)
    for k, (t, polys, a, frag, sp, cracks) in enumerate(data):
        for row in range(2):
            ax = axes[row][k]
            if row == 0:
                fc = fragment_colours(frag, a) if frag is not None else "0.7"
                pc = PolyCollection(polys, facecolors=fc, edgecolors="none", antialiased=False)
                ax.add_collection(pc)
                if cracks is not None and len(cracks):
                    ax.add_collection(LineCollection(cracks, colors="black", linewidths=0.3))
                nfrag = len(np.unique(frag)) if frag is not None else 0
                ax.set_title("t = %.0f ms, %d fragments" % (1e3 * t, nfrag), fontsize=10)
            else:
                pc = PolyCollection(polys, array=np.clip(sp, norm.vmin, None), cmap="viridis",
                                    norm=norm, edgecolors="none", antialiased=False)
                ax.add_collection(pc)
                sm = pc
                ax.set_title("t = %.0f ms, speed" % (1e3 * t), fontsize=9)
            ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="0.4", lw=0.6, ls="--")
            ax.plot([HOLE[0]], [HOLE[1]], marker="+", color="red", ms=6)
            ax.set_xlim(x0 - pad, x1 + pad)
            ax.set_ylim(y0 - pad, y1 + head)
            ax.set_aspect("equal")
            ax.tick_params(labelsize=7)
            if k == 0:
                ax.set_ylabel("y (m)", fontsize=8)
            ax.set_xlabel("x (m)", fontsize=8)
    fig.suptitle("Throw blasting with detonation gas (seed Fig. 7): fragments (largest grey, "
                 "broken joints black) and speed; dashed: the initial 16 m x 7 m model "
                 "(view cut %.0f m above the face)" % head, fontsize=11)
    fig.tight_layout(rect=(0, 0, 0.95, 0.95))
    cax = fig.add_axes([0.955, 0.08, 0.01, 0.36])
    cb = fig.colorbar(sm, cax=cax)
    cb.set_label("speed (m/s)", fontsize=8)
    cb.ax.tick_params(labelsize=7)
    fig.savefig(out)
    plt.close(fig)
    return [data_k[0] for data_k in data]


def fig_passing(runs, out):
    fig, ax = plt.subplots(figsize=(7.5, 5.0), dpi=120)
    for case in ("gas", "no_gas"):
        sizes, areas = read_fragments(os.path.join(runs[case]["dir"], "fragments.csv"))
        d, fraction = passing_curve(sizes, areas)
        if len(d) == 0:
            continue
        x50, x80 = passing_size(d, fraction, 0.5), passing_size(d, fraction, 0.8)
        c = COLOUR[case]
        ax.plot(np.concatenate(([d[0]], d)), 100 * np.concatenate(([0.0], fraction)), color=c,
                lw=1.8, ls=STYLE[case], marker=".", ms=3,
                label="%s: %d fragments, X50 = %.3g m, X80 = %.3g m,\nlargest %.3g m "
                "(%.1f %% of the area)" % (LABEL[case], len(d), x50, x80, d[-1],
                                          100 * areas.max() / areas.sum()))
        for x, p, marker in ((x50, 50, "o"), (x80, 80, "s")):
            ax.plot([x], [p], marker=marker, color=c, ms=7, mec="black", zorder=3)
            ax.plot([x, x], [0, p], color=c, lw=0.8, ls=":")
    for p in (50, 80):
        ax.axhline(p, color="grey", lw=0.8, ls="--")
        ax.text(0.01, p, "X%d" % p, va="bottom", ha="left", color="grey",
                transform=ax.get_yaxis_transform())
    ax.set_xscale("log")
    ax.set_ylim(0, 100)
    ax.set_xlabel("equivalent diameter 2 sqrt(A / pi) (m)")
    ax.set_ylabel("cumulative area passing (%)")
    ax.set_title("Fragment passing curves by area (points joined linearly, as fdemcl reads X50, "
                 "X80)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7.5, loc="upper left")
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def fig_ppv(runs, out):
    fig, ax = plt.subplots(figsize=(7.5, 5.0), dpi=120)
    fits = {}
    rmin, rmax = np.inf, 0.0
    for case in ("gas", "no_gas"):
        ppv = runs[case]["ppv"]
        names = sorted(ppv, key=lambda n: ppv[n]["distance"])
        fitted = fit_set(ppv)
        r = np.array([ppv[n]["distance"] for n in names])
        v = np.array([ppv[n]["ppv"] for n in names])
        rmin, rmax = min(rmin, r.min()), max(rmax, r.max())
        inside = np.array([n in fitted for n in names])
        c = COLOUR[case]
        ax.loglog(r[inside], v[inside], "o", color=c, mec="black", ms=7,
                  label="%s, in the rock" % LABEL[case])
        if (~inside).any():
            ax.loglog(r[~inside], v[~inside], "^", color=c, mec=c, mfc="white", mew=1.5, ms=8,
                      label="%s, on the free face (not fitted)" % LABEL[case])
        for n, rr, vv in zip(names, r, v):
            ax.annotate(n, (rr, vv), textcoords="offset points", xytext=(6, 4 if case == "gas"
                                                                         else -10),
                        fontsize=8, color=c)
        fit = fit_power_law([ppv[n]["distance"] for n in fitted], [ppv[n]["ppv"] for n in fitted])
        fits[case] = fit
        if fit:
            k, b = fit
            rr = np.geomspace(0.8 * r[inside].min(), 1.25 * r[inside].max(), 50)
            ax.loglog(rr, k * rr ** -b, color=c, ls=STYLE[case], lw=1.2,
                      label="fit, %s: PPV = %.3g R$^{-%.2f}$ (%s)"
                      % (LABEL[case].split(" (")[0], k, b, ", ".join(fitted)))
    ax.set_xlim(0.7 * rmin, 1.4 * rmax)
    ax.set_xlabel("distance from the hole R (m)")
    ax.set_ylabel("peak particle velocity (m/s)")
    ax.set_title("PPV attenuation")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7.5, loc="lower left")
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return fits


# ---------------------------------------------------------------------------------------------

def make_all(gas_dir, nogas_dir, out_dir, frame_times=None):
    """Draws every figure; returns {"gas": numbers, "no_gas": numbers, "ppv_fit": ...}."""
    os.makedirs(out_dir, exist_ok=True)
    runs = {"gas": collect(gas_dir), "no_gas": collect(nogas_dir)}
    hist = {"gas": read_histories(os.path.join(gas_dir, "histories.csv")),
            "no_gas": read_histories(os.path.join(nogas_dir, "histories.csv"))}
    fig_fractures(hist, os.path.join(out_dir, "fractures.png"))
    fig_velocity(hist, os.path.join(out_dir, "velocity_A.png"))
    fig_chamber(hist, os.path.join(out_dir, "chamber.png"))
    shown = fig_frames(gas_dir, os.path.join(out_dir, "frames.png"), frame_times)
    fig_passing(runs, os.path.join(out_dir, "passing.png"))
    fits = fig_ppv(runs, os.path.join(out_dir, "ppv.png"))
    runs["ppv_fit"] = {c: ({"k": f[0], "b": f[1]} if f else None) for c, f in fits.items()}
    runs["frame_times"] = shown
    return runs


def ratio(a, b):
    return a / b if b else float("nan")


def summary_text(res):
    g, n = res["gas"], res["no_gas"]
    lines = []
    w = lines.append
    w("%-34s %14s %14s" % ("", "with gas", "without gas"))
    for key, what, f in (("fractures_total", "fractures, total", "%14d"),
                         ("fractures_tensile", "fractures, tensile", "%14d"),
                         ("fractures_shear", "fractures, shear", "%14d"),
                         ("crack_length", "crack length (m)", "%14.1f"),
                         ("peak_speed_A", "peak speed at A (m/s)", "%14.2f"),
                         ("final_speed_A", "speed at A at the end (m/s)", "%14.2f"),
                         ("max_speed", "largest node speed, any time (m/s)", "%14.1f"),
                         ("damaged_zone", "damaged zone extent (m)", "%14.2f"),
                         ("damaged_zone_current", "  same, current positions (m)", "%14.2f"),
                         ("broken_joints", "broken joints (last frame)", "%14d"),
                         ("fragments", "fragments", "%14d"),
                         ("x50", "X50 (m)", "%14.3f"), ("x80", "X80 (m)", "%14.3f"),
                         ("largest", "largest (m)", "%14.3f"),
                         ("largest_fraction", "largest, area fraction", "%14.3f"),
                         ("wall_time", "wall time (s)", "%14.1f"),
                         ("element_updates_per_second", "element updates/s", "%14.3e")):
        w(("%-34s " + f + " " + f) % (what, g[key], n[key]))
    w("%-34s %14s %14s" % ("seed, fractures", SEED["gas"], SEED["no_gas"]))
    w("fracture ratio with/without gas: %.2f (seed %.2f)"
      % (ratio(g["fractures_total"], n["fractures_total"]), SEED["gas"] / SEED["no_gas"]))
    w("peak speed at A, increase with gas: %+.1f %%"
      % (100 * (ratio(g["peak_speed_A"], n["peak_speed_A"]) - 1)))
    for case in ("gas", "no_gas"):
        f = res["ppv_fit"][case]
        if f:
            w("PPV fit, %s: PPV = %.3g R^-%.2f (monitors %s)"
              % (LABEL[case], f["k"], f["b"], ", ".join(fit_set(res[case]["ppv"]))))
        w("PPV, %s: %s" % (LABEL[case], ", ".join(
            "%s (R = %.2f m) %.3g m/s" % (m, p["distance"], p["ppv"])
            for m, p in sorted(res[case]["ppv"].items(), key=lambda x: x[1]["distance"]))))
    w("frames shown (ms): %s" % ", ".join("%.0f" % (1e3 * t) for t in res["frame_times"]))
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("gas_dir")
    ap.add_argument("nogas_dir")
    ap.add_argument("out_dir")
    ap.add_argument("--frames", type=float, nargs=4, metavar="T",
                    help="the four instants (s) of frames.png (default: 0.1, 0.2, 0.5, 1 x end)")
    ap.add_argument("--json", help="also write the numbers to this JSON file")
    args = ap.parse_args()
    res = make_all(args.gas_dir, args.nogas_dir, args.out_dir, args.frames)
    print(summary_text(res))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=1, default=float)


if __name__ == "__main__":
    main()
