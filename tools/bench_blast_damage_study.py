#!/usr/bin/python3
"""What breaks the rock of bench_blast: the study behind its README's "Where the rock breaks".

The 2e5 case broke every element over 12 m x 13 m around one hole, and the zone went on growing
at about 1 m/ms for 6 ms after the waves had passed. This study looks for the cause on the coarse
variant (--set mesh.size=1.0, 17,953 triangles, hole0 alone fires in the 8 ms) and at one finer
mesh, changing one thing at a time:

  undamped          the scene without its viscosity (material.viscosity = 0), as it was when the
                    2e5 case broke
  damping_0.03      viscous damping xi = 0.03, 0.1, 0.3 (docs/physics.md 2.3: about the damping
  damping_0.1       ratio of each element's highest mode; far less at the wavelengths of the
  damping_0.3       blast, which are many elements long)
  viscosity         the scene as it is: a viscosity of 1.146e5 Pa s, the granite's Q = 100 at
                    1 kHz (docs/physics.md 2.3), the same in every element
  no_gas            undamped, hole0 without detonation gas (the stress wave only)
  rise_50us         undamped, hole0's pressure rising over 50 us instead of a step
  mesh_0.7          mesh.size = 0.7 (about twice the triangles), undamped and with the viscosity
  mesh_0.7_viscosity
  elastic           rock that cannot break (no cohesive law, no joint sets), without and with the
  elastic_viscosity viscosity: what the viscosity does to the waves alone (the PPVs)

Runs go into results/bench_blast_damage/NAME (a finished run of the same binary is not run
again; --rerun runs all), then the table goes between `<!-- damage start -->` and
`<!-- damage end -->` of cases/bench_blast/README.md and the figure into
cases/bench_blast/damage.png. Use Debian's /usr/bin/python3 (numpy, matplotlib, vtk):
    /usr/bin/python3 tools/bench_blast_damage_study.py [--fdemcl PATH] [--only NAME,...]
        [--no-run] [--rerun]
"""

import argparse
import datetime
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import provenance  # noqa: E402
import throw_blast_figures as tbf  # noqa: E402  (frames.pvd and .vtu reading)
from histories import read_histories  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = provenance.ROOT
SCENE = "cases/bench_blast/scene.toml"
CASE_DIR = os.path.join(ROOT, "cases", "bench_blast")
CASE_README = os.path.join(CASE_DIR, "README.md")
STUDY = "results/bench_blast_damage"
START, END = "<!-- damage start -->", "<!-- damage end -->"
HOLE0 = np.array([-4.571797, 4.0])
HOLE1_X = -8.571797
END_TIME = 0.008
COMMON = ["--set", "run.end_time=%g" % END_TIME, "--set", "output.frame_interval=1e-3"]


def coarse(*extra, size=1.0):
    return ["--set", "mesh.size=%g" % size] + COMMON + list(extra)


# the scene's viscosity off (it and damping exclude each other)
UNDAMPED = ["--set", "material.0.viscosity=0"]


def damping(xi):
    return UNDAMPED + ["--set", "material.0.damping=%g" % xi]


# rock that cannot break: a continuous mesh, no joints, no contact
ELASTIC = ["--set", 'material.0.fracture="none"'] + [
    a for k in ("tensile_strength", "cohesion", "friction_angle", "GI", "GII", "penalty")
    for a in ("--unset", "material.0." + k)] + ["--set", "joint_set=[]"]

RUNS = {
    "undamped": coarse(*UNDAMPED),
    "damping_0.03": coarse(*damping(0.03)),
    "damping_0.1": coarse(*damping(0.1)),
    "damping_0.3": coarse(*damping(0.3)),
    "viscosity": coarse(),
    "no_gas": coarse(*UNDAMPED, "--set", "borehole.0.gas=false"),
    "rise_50us": coarse(*UNDAMPED, "--set", "borehole.0.rise_time=5e-5"),
    "mesh_0.7": coarse(*UNDAMPED, size=0.7),
    "mesh_0.7_viscosity": coarse(size=0.7),
    "elastic": coarse(*ELASTIC, *UNDAMPED),
    "elastic_viscosity": coarse(*ELASTIC),
}
MONITORS = ("face", "crest", "T4", "B4", "sub")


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

def broken_rock(d):
    """Midpoints (at the first frame's positions: thrown pieces carry their cracks away) and
    lengths of the new cracks through rock (joint cells with fracture = 1) in the last frame."""
    frames = [f for f in tbf.frame_list(d) if f[2]]
    if not frames:  # no joints: nothing can crack
        return np.zeros((0, 2)), np.zeros(0)
    p0, c0, _, _ = tbf.read_vtu(frames[0][2])
    _, _, cell, _ = tbf.read_vtu(frames[-1][2])
    rock = np.asarray(cell["fracture"]) == 1
    ends = p0[c0[rock]]  # nodes a0, a1, b0, b1 of each element
    mid = ends.mean(axis=1)
    length = np.hypot(*(ends[:, 1] - ends[:, 0]).T)
    return mid, length


def radius_of_share(r, length, share):
    """The distance from hole0 within which `share` of the crack length lies."""
    if not len(r):
        return 0.0
    order = np.argsort(r)
    cumulative = np.cumsum(length[order]) / length.sum()
    return float(r[order][min(np.searchsorted(cumulative, share), len(r) - 1)])


def collect(name):
    d = run_dir(name)
    s = provenance.load_json(os.path.join(d, "summary.json"))
    h = read_histories(os.path.join(d, "histories.csv"))
    mid, length = broken_rock(d)
    r = np.hypot(*(mid - HOLE0).T)
    t = h["time"]
    rock = h["fracture_rock_length"]
    at = lambda when: float(np.interp(when, t, rock))  # noqa: E731
    e = {k: float(h["energy_" + k][-1]) for k in ("gas_work", "kinetic", "fracture", "damping",
                                                   "contact", "friction")}
    return {
        "name": name,
        "device": s["device"],
        "triangles": s["triangles"],
        "dt": s["dt"],
        "wall": s["wall_time"],
        "rock_cracks": s["fractures"]["rock"]["total"],
        "rock_length": s["fractures"]["rock"]["length"],
        "joints_failed": s["fractures"]["joint"]["total"],
        "length_at": {ms: at(ms * 1e-3) for ms in (1, 2, 4, 6, 8)},
        "r50": radius_of_share(r, length, 0.5),
        "r90": radius_of_share(r, length, 0.9),
        "below_floor": float(length[mid[:, 1] < 0].sum()),
        "behind_hole1": float(length[mid[:, 0] < HOLE1_X].sum()),
        "ppv": {m: s["monitors"][m]["peak_particle_velocity"] for m in MONITORS},
        "energy": e,
        "time": t,
        "rock_series": rock,
    }


# ---------------------------------------------------------------------------------------------
# outputs

def fig_damage(res, out):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for r in res:
        if r["name"].startswith("elastic"):  # nothing breaks there
            continue
        style = "--" if r["name"].startswith("mesh_0.7") else "-"
        ax.plot(r["time"] * 1e3, r["rock_series"], style, label=r["name"])
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("crack length through rock (m)")
    ax.set_title("bench_blast, hole0 alone: new cracks through rock")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


# each run against the undamped run of its mesh and rock
BASE = {"mesh_0.7_viscosity": "mesh_0.7", "elastic": "elastic", "elastic_viscosity": "elastic"}


def table(res):
    by_name = {r["name"]: r for r in res}
    lines = [
        "| run | triangles | crack length through rock at 2 / 4 / 8 ms (m) | grown 4-8 ms | "
        "half / 90 % of it within (m of hole0) | below the floor (m) | behind hole1's line (m) "
        "| failed joints | PPV face / crest / T4 / B4 / sub (m/s) | damping / gas work |",
        "|---|---:|---|---:|---|---:|---:|---:|---|---:|"]
    for r in res:
        base = by_name.get(BASE.get(r["name"], "undamped"))
        la = r["length_at"]
        grown = (la[8] - la[4]) / la[8] if la[8] else 0.0
        e = r["energy"]
        lines.append(
            "| %s | %s | %.0f / %.0f / %.0f%s | %.0f %% | %.1f / %.1f | %.0f | %.0f | %d | %s | %.2f |"
            % (r["name"], f"{r['triangles']:,}", la[2], la[4], la[8],
               "" if base is None or r is base or not base["length_at"][8] else " (%+.0f %%)"
               % (100 * (la[8] / base["length_at"][8] - 1)),
               100 * grown, r["r50"], r["r90"], r["below_floor"], r["behind_hole1"],
               r["joints_failed"], " / ".join("%.2f" % r["ppv"][m] for m in MONITORS),
               e["damping"] / e["gas_work"] if e["gas_work"] else 0.0))
    lines.append("\nIn brackets: the change against the undamped run of the same mesh and rock (mesh_0.7 "
                 "against the coarse mesh's).")
    return "\n".join(lines)


def header(res):
    metas = {r["name"]: provenance.load_json(meta_path(r["name"])) or {} for r in res}
    load = [x for m in metas.values()
            for x in m.get("loadavg", [])[:1] + m.get("loadavg_after", [])[:1]]
    binaries = {}
    for name, m in metas.items():
        binaries.setdefault("%s (%s)" % (m.get("fdemcl", "?"), m.get("fdemcl_id", "?")),
                            []).append(name)
    return ("Runs of %s by `/usr/bin/python3 tools/bench_blast_damage_study.py`, source tree %s, "
            "load average %.1f-%.1f; fdemcl %s. %s Each run is `fdemcl run %s %s` with the "
            "row's change; crack lengths are measured at the elements' first-frame positions "
            "(thrown pieces carry their cracks away).\n\n"
            % (datetime.date.today().isoformat(), provenance.revision(), min(load, default=0),
               max(load, default=0),
               "; ".join("%s for %s" % (b, ", ".join(n)) for b, n in binaries.items()),
               provenance.machine(res[0]["device"]), SCENE, " ".join(coarse())))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fdemcl", default=os.path.join(ROOT, "build", "host", "fdemcl"))
    ap.add_argument("--only", help="comma-separated runs to do (default: all)")
    ap.add_argument("--rerun", action="store_true", help="run even the finished runs again")
    ap.add_argument("--no-run", action="store_true", help="only read the runs there are")
    a = ap.parse_args()
    names = a.only.split(",") if a.only else list(RUNS)
    for n in names:
        if n not in RUNS:
            sys.exit("bench_blast_damage_study: no run %r (runs: %s)" % (n, ", ".join(RUNS)))
    if not a.no_run:
        for n in names:
            if a.rerun or not finished(n, a.fdemcl):
                print("run", n, flush=True)
                if run_case(a.fdemcl, n) != 0:
                    sys.exit("bench_blast_damage_study: run %s failed" % n)
    res = [collect(n) for n in RUNS if os.path.exists(os.path.join(run_dir(n), "summary.json"))]
    print(table(res))
    fig_damage(res, os.path.join(CASE_DIR, "damage.png"))
    provenance.write_between_markers(CASE_README, START, END,
                                     header(res) + table(res) + "\n")


if __name__ == "__main__":
    main()
