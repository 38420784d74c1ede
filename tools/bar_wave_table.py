#!/usr/bin/python3
"""Accuracy and speed table for cases/bar_wave (issue 2).

Runs the bar at h = 0.5 m and h = 0.25 m in double and float, reads each run's histories.csv
and summary.json, and checks the acceptance figures:

  * peak x-velocity at monitors A (x = 75 m) and B (x = 225 m) within 1 % of 1 m/s;
  * time of each peak within 1 % of x / Cp + T/4 (T = 1/20 s, so T/4 = 0.0125 s);
  * after the pulse has left through the right end (t > L/Cp + 0.025 s, plus a 5 ms margin),
    the largest speed anywhere (max_speed) below 2 % of the peak.

The markdown table goes between the markers in cases/bar_wave/README.md and to stdout; a plot
of vx at A and B against the analytic half-sine pulses goes to cases/bar_wave/velocity.png.

Use Debian's /usr/bin/python3 (numpy, matplotlib).  Run from anywhere:
    /usr/bin/python3 tools/bar_wave_table.py [--fdemcl PATH] [--repeat N] [--no-run]
"""

import argparse
import datetime
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from histories import read_histories  # noqa: E402
import provenance  # noqa: E402

ROOT = provenance.ROOT
SCENE = "cases/bar_wave/scene.toml"
CASE_README = os.path.join(ROOT, "cases", "bar_wave", "README.md")
PNG = os.path.join(ROOT, "cases", "bar_wave", "velocity.png")
STUDY = "results/bar_wave_study"

START = "<!-- bar_wave table start -->"
END = "<!-- bar_wave table end -->"

CP = 3010.0            # m/s, the P-wave speed
FREQ = 20.0            # Hz
AMP = 1.0              # m/s
DURATION = 0.5 / FREQ  # half-sine length, 0.025 s
LENGTH = 300.0         # m
MONITORS = {"A": 75.0, "B": 225.0}
SIZES = [0.5, 0.25]
PRECISIONS = ["double", "float"]
QUIET_AFTER = LENGTH / CP + DURATION + 0.005  # s, the pulse has left plus a margin

TOL_PEAK = 0.01
TOL_TIME = 0.01
TOL_RESIDUAL = 0.02


def tag(h, precision):
    return "h%s_%s" % (("%g" % h).replace(".", "p"), precision)


def run_case(fdemcl, h, precision):
    out = os.path.join(STUDY, tag(h, precision))
    provenance.run_fdemcl(fdemcl, SCENE, out, ["--set", "mesh.size=%g" % h,
                                               "--set", "run.precision=%s" % precision],
                          check=True)
    out = os.path.join(ROOT, out)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    if summary.get("precision") != precision or summary.get("status") != "completed":
        sys.exit("%s: precision %r, status %r; expected %s, completed"
                 % (out, summary.get("precision"), summary.get("status"), precision))
    return out, summary


def analyse(out_dir, timings=None):
    """Accuracy from the run in out_dir; timings: the summaries of every repeat (fastest kept)."""
    hist = read_histories(os.path.join(out_dir, "histories.csv"))
    with open(os.path.join(out_dir, "summary.json")) as f:
        summary = json.load(f)
    timings = timings or [summary]
    walls = [s["wall_time"] for s in timings]
    best = timings[int(np.argmin(walls))]
    t = hist["time"]
    res = {"summary": summary, "best": best, "walls": walls, "hist": hist, "monitors": {}}
    peak_all = 0.0
    for name, x in MONITORS.items():
        vx = hist["monitor_%s_vx" % name]
        i = int(np.argmax(vx))
        peak, t_peak = float(vx[i]), float(t[i])
        t_exp = x / CP + DURATION / 2.0
        res["monitors"][name] = {
            "peak": peak, "t_peak": t_peak, "t_expected": t_exp,
            "peak_error": (peak - AMP) / AMP,
            "time_error": (t_peak - t_exp) / t_exp,
        }
        peak_all = max(peak_all, peak)
    late = t > QUIET_AFTER
    residual = float(np.max(hist["max_speed"][late])) if np.any(late) else float("nan")
    res["residual"] = residual
    res["residual_fraction"] = residual / peak_all
    res["late_samples"] = int(np.count_nonzero(late))
    return res


def pct(v):
    return "%+.3f %%" % (100.0 * v)


def mark(ok):
    return "yes" if ok else "**no**"


def table(results):
    first = results[(SIZES[0], PRECISIONS[0])]["summary"]
    device = first.get("device", "unknown device")
    lines = []
    lines.append("Measured %s by `tools/bar_wave_table.py` (source %s). %s"
                 % (datetime.date.today().isoformat(), provenance.revision(),
                    provenance.machine(device)))
    lines.append("")
    lines.append("Accuracy (peak vx vs %g m/s; peak time vs x/Cp + %g s with Cp = %g m/s; "
                 "residual = largest max_speed after t = %.4f s over the larger peak):"
                 % (AMP, DURATION / 2.0, CP, QUIET_AFTER))
    lines.append("")
    lines.append("| h (m) | precision | peak A (m/s) | err A | peak B (m/s) | err B "
                 "| t peak A (s) | err | t peak B (s) | err | residual | pass |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for h in SIZES:
        for p in PRECISIONS:
            r = results[(h, p)]
            a, b = r["monitors"]["A"], r["monitors"]["B"]
            ok = (all(abs(m["peak_error"]) <= TOL_PEAK and abs(m["time_error"]) <= TOL_TIME
                      for m in (a, b)) and r["residual_fraction"] < TOL_RESIDUAL)
            lines.append("| %g | %s | %.4f | %s | %.4f | %s | %.5f | %s | %.5f | %s | %.3f %% | %s |"
                         % (h, p, a["peak"], pct(a["peak_error"]), b["peak"],
                            pct(b["peak_error"]), a["t_peak"], pct(a["time_error"]),
                            b["t_peak"], pct(b["time_error"]),
                            100.0 * r["residual_fraction"], mark(ok)))
    lines.append("")
    lines.append("Expected peak times: A %.5f s, B %.5f s. Peak times are history samples "
                 "(one per step at these sizes), so they are resolved to about dt."
                 % (MONITORS["A"] / CP + DURATION / 2.0, MONITORS["B"] / CP + DURATION / 2.0))
    lines.append("")
    n = len(first_walls(results))
    lines.append("Figures of merit (wall time and element updates per second as reported in "
                 "summary.json; fastest of %d run%s, with the range of the wall times):"
                 % (n, "" if n == 1 else "s"))
    lines.append("")
    lines.append("| h (m) | precision | triangles | steps | dt (s) | dt set by | wall time (s) "
                 "| wall time range (s) | element updates/s |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for h in SIZES:
        for p in PRECISIONS:
            r = results[(h, p)]
            s = r["best"]
            lines.append("| %g | %s | %d | %d | %.4e | %s | %.3f | %.3f - %.3f | %.3e |"
                         % (h, p, s["triangles"], s["steps"], s["dt"], s.get("dt_limit", ""),
                            s["wall_time"], min(r["walls"]), max(r["walls"]),
                            s["element_updates_per_second"]))
    return "\n".join(lines)


def first_walls(results):
    return next(iter(results.values()))["walls"]


def analytic(t, x):
    tau = t - x / CP
    v = AMP * np.sin(2.0 * np.pi * FREQ * tau)
    return np.where((tau >= 0.0) & (tau <= DURATION), v, 0.0)


def plot(res, h, precision):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    hist = res["hist"]
    t = hist["time"]
    tf = np.linspace(0.0, t[-1], 4000)
    fig, ax = plt.subplots(figsize=(8, 4.2))
    colours = {"A": "tab:blue", "B": "tab:red"}
    for name, x in MONITORS.items():
        ax.plot(t, hist["monitor_%s_vx" % name], color=colours[name], lw=1.4,
                label="%s (x = %g m), fdemcl" % (name, x))
        ax.plot(tf, analytic(tf, x), color="k", lw=0.9, ls="--",
                label="%s analytic" % name)
    ax.plot(t, hist["max_speed"], color="0.6", lw=0.8, label="max speed anywhere")
    ax.axvline(QUIET_AFTER, color="0.4", lw=0.6, ls=":",
               label="residual window from %.4f s" % QUIET_AFTER)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("x-velocity (m/s)")
    ax.set_title("bar_wave: 20 Hz half-sine P wave, h = %g m, %s" % (h, precision))
    ax.set_xlim(0.0, t[-1])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(PNG, dpi=120)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fdemcl", default=os.path.join(ROOT, "build", "host", "fdemcl"),
                    help="fdemcl binary (default: build/host/fdemcl in the repository)")
    ap.add_argument("--repeat", type=int, default=3,
                    help="runs per configuration; the fastest gives the timing (default 3)")
    ap.add_argument("--no-run", action="store_true",
                    help="reuse the results already in %s" % STUDY)
    args = ap.parse_args()
    fdemcl = os.path.abspath(args.fdemcl)  # runs start in the repository root

    results = {}
    for h in SIZES:
        for p in PRECISIONS:
            out = os.path.join(ROOT, STUDY, tag(h, p))
            timings = []
            if not args.no_run:
                for _ in range(max(1, args.repeat)):
                    out, summary = run_case(fdemcl, h, p)
                    timings.append(summary)
            results[(h, p)] = analyse(out, timings)

    text = table(results)
    provenance.write_between_markers(CASE_README, START, END, text)
    plot(results[(0.5, "double")], 0.5, "double")
    print(text)


if __name__ == "__main__":
    main()
