#!/usr/bin/python3
"""Blasting with and without joints: the study of cases/jointed_blast (issue 13).

Runs cases/jointed_blast/scene.toml (the seed's throw blast in a cohesive granite cut by two
joint sets) into results/jointed_blast/:

  no_joints     --set joint_set=[]: the intact cohesive rock alone
  one_set       --unset joint_set.1: the 60 degree set alone
  both_sets     the scene as it is: sets at 60 and 150 degrees, mean spacing 1 m, traces 3 m
  spacing_0.5   both sets at a mean spacing of 0.5 m
  spacing_2     both sets at 2 m
  turned_45     both sets turned 45 degrees (105 and 195 degrees)
  mesh_coarse   both sets, mesh.size 0.3 m, size_hole 0.114 m (the mesh study: both sizes
  mesh_fine     scaled by 1/sqrt(2) from one mesh to the next; both_sets is the middle one)
                0.15 m, size_hole 0.057 m

then writes the figures into cases/jointed_blast/ (frames.png: the final frames, joints coloured
by set; passing.png: blasted and in-situ passing curves; ppv.png: PPV against distance, all runs)
and the tables between `<!-- results start -->` and `<!-- results end -->` of its README.

A run whose summary.json says "completed" for the same binary is not run again (--rerun runs
all). Use Debian's /usr/bin/python3 (numpy, matplotlib, vtk):
    /usr/bin/python3 tools/jointed_blast_study.py [--fdemcl PATH] [--only NAME,...] [--no-run]
"""

import argparse
import datetime
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import provenance  # noqa: E402
import throw_blast_figures as tbf  # noqa: E402  (the same geometry: reading and fitting)
from histories import read_histories  # noqa: E402
from plot_fragments import passing_curve, passing_size, read_fragments  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402

ROOT = provenance.ROOT
SCENE = "cases/jointed_blast/scene.toml"
CASE_DIR = os.path.join(ROOT, "cases", "jointed_blast")
CASE_README = os.path.join(CASE_DIR, "README.md")
STUDY = "results/jointed_blast"
START, END = "<!-- results start -->", "<!-- results end -->"
MESH_TOLERANCE = 0.15            # issue 13: crack length and X50 within 15 % between the finest


def both(key, a, b=None):
    """--set of one key on both sets (a on set 0, b, or a again, on set 1)."""
    return ["--set", "joint_set.0.%s=%s" % (key, a),
            "--set", "joint_set.1.%s=%s" % (key, a if b is None else b)]


RUNS = {
    "no_joints": ["--set", "joint_set=[]"],
    "one_set": ["--unset", "joint_set.1"],
    "both_sets": [],
    "spacing_0.5": both("spacing", 0.5),
    "spacing_2": both("spacing", 2.0),
    "turned_45": both("angle", 105.0, 195.0),
    "mesh_coarse": ["--set", "mesh.size=0.3", "--set", "mesh.parameters.size_hole=0.114"],
    "mesh_fine": ["--set", "mesh.size=0.15", "--set", "mesh.parameters.size_hole=0.057"],
}


SCENARIOS = ["no_joints", "one_set", "both_sets", "spacing_0.5", "spacing_2", "turned_45"]
MESH_STUDY = ["mesh_coarse", "both_sets", "mesh_fine"]
LABEL = {"no_joints": "no joints", "one_set": "one set (60 deg)", "both_sets": "both sets",
         "spacing_0.5": "both, spacing 0.5 m", "spacing_2": "both, spacing 2 m",
         "turned_45": "both, turned 45 deg", "mesh_coarse": "size 0.3 m", "mesh_fine": "size 0.15 m"}
COLOUR = {"no_joints": "black", "one_set": "tab:orange", "both_sets": "tab:red",
          "spacing_0.5": "tab:purple", "spacing_2": "tab:blue", "turned_45": "tab:green"}
SET_COLOUR = ("tab:blue", "tab:green")


def run_dir(name):
    return os.path.join(ROOT, STUDY, name)


def meta_path(name):
    return os.path.join(run_dir(name), "study_meta.json")


def finished(name, fdemcl):
    return provenance.study_finished(run_dir(name), fdemcl, SCENE, RUNS[name])


def run_case(fdemcl, name):
    return provenance.run_study_case(fdemcl, SCENE, os.path.join(STUDY, name), RUNS[name])


# ---------------------------------------------------------------------------------------------
# numbers

def damaged_radius(d, share=0.9):
    """The distance from the hole within which `share` of the broken joints' length lies, at
    their initial positions (first frame): the extent of the damaged zone, which the farthest
    broken element (a crack at a boundary, say) overstates."""
    frames = [f for f in tbf.frame_list(d) if f[2]]
    p0, c0, _, _ = tbf.read_vtu(frames[0][2])
    _, _, cell, _ = tbf.read_vtu(frames[-1][2])
    broken = np.asarray(cell["state"]) == 2
    if not broken.any():
        return 0.0
    ends = p0[c0[broken]][:, 0:2]
    r = np.hypot(*(ends.mean(axis=1) - tbf.HOLE).T)
    length = np.hypot(*(ends[:, 1] - ends[:, 0]).T)
    order = np.argsort(r)
    cumulative = np.cumsum(length[order]) / length.sum()
    return float(r[order][np.searchsorted(cumulative, share)])


def collect(name):
    """throw_blast_figures' numbers of one run, with the split by origin and the in-situ blocks."""
    d = run_dir(name)
    r = tbf.collect(d)
    r["damaged_radius"] = damaged_radius(d)
    s = tbf.read_summary(d)
    fr = s["fractures"]
    for origin in ("rock", "joint"):
        for k in ("total", "tensile", "shear", "length"):
            r["%s_%s" % (origin, k)] = fr[origin][k]
    r["sets"] = s.get("joint_sets", [])
    r["insitu"] = s.get("insitu_blocks", {})
    frag = s.get("fragments", {})
    r["oversize_fraction"] = frag.get("oversize_fraction")
    r["meta"] = provenance.load_json(meta_path(name)) or {}
    return r


def num(v, f="%.3g"):
    return "-" if v is None or v != v else f % v


def thousands(v):
    return "-" if v is None else "{:,}".format(int(v))


def pct(v):
    return "-" if v is None or v != v else "%+.1f %%" % (100.0 * v)


def rel(a, b):
    return (a - b) / b if b else float("nan")


# ---------------------------------------------------------------------------------------------
# figures

def final_frame(name):
    frames = [f for f in tbf.frame_list(run_dir(name)) if f[1] and f[2]]
    if not frames:
        raise SystemExit("%s: no frames" % run_dir(name))
    return frames[-1]


def fig_frames(names, out):
    """The last frame of each run: fragments (largest grey), the sets' joints in their colours
    (thick where they failed), new cracks through rock black."""
    x0, x1, y0, y1 = tbf.DOMAIN
    pad, head = 0.3, 2.0
    cols = 3
    rows = (len(names) + cols - 1) // cols
    width, height = x1 - x0 + 2 * pad, y1 - y0 + head + pad
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 5.2 * rows * height / width + 0.9),
                             dpi=130, squeeze=False)
    for k, name in enumerate(names):
        ax = axes[k // cols][k % cols]
        t, tri_file, joint_file = final_frame(name)
        pts, conn, cell, _ = tbf.read_vtu(tri_file)
        polys = pts[conn]
        a = 0.5 * np.abs((polys[:, 1, 0] - polys[:, 0, 0]) * (polys[:, 2, 1] - polys[:, 0, 1])
                         - (polys[:, 2, 0] - polys[:, 0, 0]) * (polys[:, 1, 1] - polys[:, 0, 1]))
        frag = cell.get("fragment")
        ax.add_collection(PolyCollection(polys, facecolors=tbf.fragment_colours(frag, a),
                                         edgecolors="none", antialiased=False, alpha=0.55))
        jp, jc, jcell, _ = tbf.read_vtu(joint_file)
        face = jp[jc][:, 0:2]                       # the A face of each joint element
        jset = np.asarray(jcell["joint_set"])
        fracture = np.asarray(jcell["fracture"])
        rock_crack = fracture == 1
        ax.add_collection(LineCollection(face[rock_crack], colors="black", linewidths=0.35))
        for sidx, colour in enumerate(SET_COLOUR):
            for failed, lw in ((False, 0.6), (True, 1.6)):
                sel = (jset == sidx) & ((fracture == 2) == failed)
                if sel.any():
                    ax.add_collection(LineCollection(face[sel], colors=colour, linewidths=lw))
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="0.4", lw=0.6, ls="--")
        ax.plot([tbf.HOLE[0]], [tbf.HOLE[1]], marker="+", color="red", ms=6)
        ax.set_xlim(x0 - pad, x1 + pad)
        ax.set_ylim(y0 - pad, y1 + head)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
        ax.set_title("%s: t = %.0f ms, %d fragments, %d rock cracks, %d joints failed"
                     % (LABEL[name], 1e3 * t, len(np.unique(frag)), rock_crack.sum(),
                        (fracture == 2).sum()), fontsize=8.5)
    for k in range(len(names), rows * cols):
        axes[k // cols][k % cols].axis("off")
    fig.suptitle("jointed_blast at the end: fragments (largest grey), new cracks through rock "
                 "black, joint set 0 blue, set 1 green (thick: failed); dashed the initial model",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    fig.savefig(out)
    plt.close(fig)


def curve(csv):
    sizes, areas = read_fragments(csv)
    return passing_curve(sizes, areas)


def fig_passing(names, out):
    """Blasted passing curves (solid) beside the in-situ blocks' (dashed), by area."""
    fig, ax = plt.subplots(figsize=(8.0, 5.2), dpi=120)
    for name in names:
        c = COLOUR[name]
        d, f = curve(os.path.join(run_dir(name), "fragments.csv"))
        ax.plot(np.concatenate(([d[0]], d)), 100 * np.concatenate(([0.0], f)), color=c, lw=1.6,
                label="%s: blasted, X50 %.3g m" % (LABEL[name], passing_size(d, f, 0.5)))
        insitu = os.path.join(run_dir(name), "insitu_blocks.csv")
        if os.path.exists(insitu) and name != "no_joints":
            d, f = curve(insitu)
            if len(d) > 1:
                ax.plot(np.concatenate(([d[0]], d)), 100 * np.concatenate(([0.0], f)), color=c,
                        lw=1.0, ls="--", label="%s: in situ, X50 %.3g m"
                        % (LABEL[name], passing_size(d, f, 0.5)))
    for p in (50, 80):
        ax.axhline(p, color="grey", lw=0.8, ls=":")
    ax.set_xscale("log")
    ax.set_ylim(0, 100)
    ax.set_xlabel("equivalent diameter 2 sqrt(A / pi) (m)")
    ax.set_ylabel("cumulative area passing (%)")
    ax.set_title("Passing curves by area: blasted (solid) and the in-situ blocks (dashed)",
                 fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper left", ncol=2)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def fig_ppv(res, names, out):
    """PPV against distance, every run, each with its power-law fit (rock monitors only)."""
    fig, ax = plt.subplots(figsize=(8.0, 5.2), dpi=120)
    for name in names:
        ppv, c = res[name]["ppv"], COLOUR[name]
        fitted = tbf.fit_set(ppv)
        r = np.array([ppv[n]["distance"] for n in fitted])
        v = np.array([ppv[n]["ppv"] for n in fitted])
        fit = res[name]["ppv_fit"]
        ax.loglog(r, v, "o", color=c, mec="black", ms=5)
        if fit:
            rr = np.geomspace(0.8 * r.min(), 1.25 * r.max(), 50)
            ax.loglog(rr, fit[0] * rr ** -fit[1], color=c, lw=1.1,
                      label="%s: %.3g R$^{-%.2f}$" % (LABEL[name], fit[0], fit[1]))
    ax.set_xlabel("distance from the hole R (m)")
    ax.set_ylabel("peak particle velocity (m/s)")
    ax.set_title("PPV attenuation, monitors in the rock (%s)"
                 % ", ".join(tbf.fit_set(res[names[0]]["ppv"])), fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7.5, loc="lower left")
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def fig_fractures(names, out):
    """Fractures against time: new cracks through rock and failed joints."""
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.4), dpi=120)
    for name in names:
        h = read_histories(os.path.join(run_dir(name), "histories.csv"))
        for ax, col in zip(axes, ("fracture_rock_total", "fracture_joint_total")):
            ax.plot(1e3 * h["time"], h[col], color=COLOUR[name], lw=1.4, label=LABEL[name])
    for ax, what in zip(axes, ("new cracks through rock", "pre-existing joints failed")):
        ax.set_xlabel("time (ms)")
        ax.set_ylabel("broken joint elements")
        ax.set_title(what, fontsize=10)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7.5)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# tables

def header(res, names):
    first = res[names[0]]
    meta = first["meta"]
    loads = ", ".join("%.1f" % res[n]["meta"].get("loadavg", [float("nan")])[0] for n in names)
    text = ("Runs of %s by `%s` (source tree at %s; fdemcl %s); load average before each run %s "
            "(two runs at a time on the 2 cores, so the wall times are of a loaded machine)."
            % (meta.get("date", "?").replace("T", " "), meta.get("command", "?"),
               meta.get("revision", "?"), meta.get("fdemcl_id", "?"), loads))
    if provenance.this_command() != meta.get("command"):
        text += " Tables rebuilt %s by `%s`." % (datetime.date.today().isoformat(),
                                               provenance.this_command())
    return text + " " + provenance.machine(first.get("device") or "unknown device")


def sets_text(r):
    if not r["sets"]:
        return "-"
    return "; ".join("%d: %d joints, P21 %.2f m/m2, spacing %s m, %.0f deg"
                     % (s["set"], s["joints"], s["p21"], num(s["spacing"], "%.2f"),
                        s["orientation"]) for s in r["sets"])


ROWS = [
    ("triangles / joint elements", lambda r: "%s / %s" % (thousands(r["triangles"]),
                                                          thousands(r["joints"]))),
    ("joint sets as meshed (index: joints, P21, mean spacing measured, orientation)", sets_text),
    ("in-situ blocks: count, X50, X80, largest (m)",
     lambda r: "%s, %s, %s, %s" % (thousands(r["insitu"].get("count")),
                                   num(r["insitu"].get("x50")), num(r["insitu"].get("x80")),
                                   num(r["insitu"].get("largest")))),
    ("fractures, total", lambda r: thousands(r["fractures_total"])),
    ("&nbsp;&nbsp;new cracks through rock: tensile / shear",
     lambda r: "%s / %s" % (thousands(r["rock_tensile"]), thousands(r["rock_shear"]))),
    ("&nbsp;&nbsp;pre-existing joints failed: tensile / shear",
     lambda r: "%s / %s" % (thousands(r["joint_tensile"]), thousands(r["joint_shear"]))),
    ("crack length, rock + joints (m)",
     lambda r: "%s + %s" % (num(r["rock_length"], "%.1f"), num(r["joint_length"], "%.1f"))),
    ("damaged zone: radius holding 90 % of the broken length / farthest broken element (m)",
     lambda r: "%s / %s" % (num(r["damaged_radius"], "%.2f"), num(r["damaged_zone"], "%.2f"))),
    ("fragments", lambda r: thousands(r["fragments"])),
    ("X50 / X80 (m)", lambda r: "%s / %s" % (num(r["x50"]), num(r["x80"]))),
    ("largest fragment (m; share of the area)",
     lambda r: "%s (%.0f %%)" % (num(r["largest"]), 100 * r["largest_fraction"])),
    ("oversize: area share above 0.5 m", lambda r: num(r["oversize_fraction"], "%.3f")),
    ("PPV fit k R^-b (m/s, R in m)",
     lambda r: "`%.3g R^-%.2f`" % r["ppv_fit"] if r["ppv_fit"] else "-"),
    ("peak / final speed at A (0, 1.99) (m/s)",
     lambda r: "%s / %s" % (num(r["peak_speed_A"], "%.2f"), num(r["final_speed_A"], "%.2f"))),
    ("largest node speed after 10 ms (m/s)", lambda r: num(r["max_speed_after_10ms"], "%.0f")),
    ("largest fraction of a triangle covered by another, any sample (at most 0.5)",
     lambda r: num(r["overlap_largest"], "%.3f")),
    ("largest total overlap, fraction of the area (at most 1e-4)",
     lambda r: num(r["overlap_area"], "%.1e")),
    ("energy balance error (relative)",
     lambda r: num(r["energy_balance_error_relative"], "%.1e")),
    ("steps; wall time (s); element updates per second",
     lambda r: "%s; %s; %s" % (thousands(r["steps"]), num(r["wall_time"], "%.0f"),
                               num(r["element_updates_per_second"], "%.3g"))),
]


def table(res, names):
    lines = ["| quantity | " + " | ".join(LABEL[n] for n in names) + " |",
             "|---|" + "---:|" * len(names)]
    for what, cell in ROWS:
        lines.append("| %s | %s |" % (what, " | ".join(cell(res[n]) for n in names)))
    return lines


def comparison(res):
    """The with/without-joints comparison in sentences of numbers."""
    n, b = res["no_joints"], res["both_sets"]
    return [
        "With both sets against the intact rock: fractures %s (%s against %s), of which %s "
        "are failed joints; crack length %s; X50 %s (%s m against %s m), X80 %s; fragments %s "
        "(%s against %s); damaged zone (90 %% of the broken length) %s m against %s m; peak "
        "speed at A %s."
        % (pct(rel(b["fractures_total"], n["fractures_total"])), thousands(b["fractures_total"]),
           thousands(n["fractures_total"]), thousands(b["joint_total"]),
           pct(rel(b["crack_length"], n["crack_length"])), pct(rel(b["x50"], n["x50"])),
           num(b["x50"]), num(n["x50"]), pct(rel(b["x80"], n["x80"])),
           pct(rel(b["fragments"], n["fragments"])), thousands(b["fragments"]),
           thousands(n["fragments"]), num(b["damaged_radius"], "%.2f"),
           num(n["damaged_radius"], "%.2f"), pct(rel(b["peak_speed_A"], n["peak_speed_A"]))),
    ]


def mesh_table(res):
    names = MESH_STUDY
    lines = ["| quantity | " + " | ".join(
        "%s (%s triangles)" % ("size 0.21 m" if n == "both_sets" else LABEL[n],
                               thousands(res[n]["triangles"])) for n in names)
             + " | change, two finest |", "|---|" + "---:|" * (len(names) + 1)]
    verdicts = []
    for key, what, f in (("crack_length", "crack length (m)", "%.1f"),
                         ("x50", "X50 (m)", "%.3g"),
                         ("rock_length", "&nbsp;&nbsp;of which through rock (m)", "%.1f"),
                         ("joint_length", "&nbsp;&nbsp;of which failed joints (m)", "%.1f"),
                         ("fractures_total", "fractures", "%.0f"),
                         ("x80", "X80 (m)", "%.3g"),
                         ("damaged_radius", "damaged zone, 90 % of the broken length (m)",
                          "%.2f"),
                         ("peak_speed_A", "peak speed at A (m/s)", "%.2f")):
        change = rel(res["mesh_fine"][key], res["both_sets"][key])
        mark = ""
        if key in ("crack_length", "x50"):
            ok = abs(change) <= MESH_TOLERANCE
            mark = " (within 15 %)" if ok else " (**not within 15 %**)"
            verdicts.append((what, ok, change))
        lines.append("| %s | %s | %s%s |" % (what, " | ".join(num(res[n][key], f) for n in names),
                                            pct(change), mark))
    return lines, verdicts


def results_text(res):
    lines = [header(res, list(dict.fromkeys(SCENARIOS + MESH_STUDY))), ""]
    lines += table(res, SCENARIOS)
    lines += [""] + comparison(res) + [""]
    lines.append("Mesh study (both sets; mesh.size and size_hole scaled together):")
    lines.append("")
    mt, _ = mesh_table(res)
    lines += mt
    return "\n".join(lines)


def analyse():
    missing = [n for n in RUNS if not os.path.exists(os.path.join(run_dir(n), "summary.json"))]
    if missing:
        sys.exit("no results for %s in %s (run without --no-run)" % (", ".join(missing), STUDY))
    res = {n: collect(n) for n in RUNS}
    for r in res.values():
        fitted = tbf.fit_set(r["ppv"])
        r["ppv_fit"] = tbf.fit_power_law([r["ppv"][m]["distance"] for m in fitted],
                                         [r["ppv"][m]["ppv"] for m in fitted])
    fig_frames(SCENARIOS, os.path.join(CASE_DIR, "frames.png"))
    fig_passing(SCENARIOS, os.path.join(CASE_DIR, "passing.png"))
    fig_ppv(res, SCENARIOS, os.path.join(CASE_DIR, "ppv.png"))
    fig_fractures(SCENARIOS, os.path.join(CASE_DIR, "fractures.png"))
    provenance.write_between_markers(CASE_README, START, END, results_text(res))
    for line in comparison(res):
        print(line)
    _, verdicts = mesh_table(res)
    for what, ok, change in verdicts:
        print("mesh study, %s: %s between the two finest (%s)"
              % (what, pct(change), "within 15 %" if ok else "NOT within 15 %"))
    bad = [n for n, r in res.items() if not (r["overlap_largest"] <= 0.5
                                             and r["overlap_area"] <= 1e-4)]
    print("overlap: every run within 0.5 of a triangle and 1e-4 of the area" if not bad
          else "overlap: NOT within the bounds in %s" % ", ".join(bad))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fdemcl", default=os.path.join(ROOT, "build", "host", "fdemcl"),
                    help="fdemcl binary (default: build/host/fdemcl in the repository)")
    ap.add_argument("--only", help="comma-separated runs to do (default: all)")
    ap.add_argument("--rerun", action="store_true", help="run even the finished runs again")
    ap.add_argument("--no-run", action="store_true",
                    help="rebuild the figures and tables from the results in %s" % STUDY)
    args = ap.parse_args()
    args.fdemcl = os.path.abspath(args.fdemcl)
    names = args.only.split(",") if args.only else list(RUNS)
    for name in names:
        if name not in RUNS:
            sys.exit("--only: no run %r (runs: %s)" % (name, ", ".join(RUNS)))

    if not args.no_run:
        for name in names:
            if args.rerun or not finished(name, args.fdemcl):
                run_case(args.fdemcl, name)
    analyse()


if __name__ == "__main__":
    main()
