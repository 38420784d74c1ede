#!/usr/bin/python3
"""Throw-blasting study for cases/throw_blast (the seed's section 4.2, Figures 7 and 8).

Runs three configurations of cases/throw_blast/scene.toml into results/throw_blast/:

  gas            the scene as it is: detonation gas driving into the cracks, chamber
                 topology refreshed every 4 steps
  no_gas         --set borehole.0.gas=false: the stress wave only (the wall pressure pulse)
  gas_refresh_half   --set borehole.0.refresh_interval=2: SPEC 7's check that halving the refresh
                 interval does not change the result materially (fracture count within 5 %)

then draws the figures into cases/throw_blast/ with tools/throw_blast_figures.py (fractures.png,
velocity_A.png, chamber.png, frames.png, passing.png, ppv.png) and rewrites the tables between
`<!-- results start -->` and `<!-- results end -->` in cases/throw_blast/README.md, beside the
seed's numbers (3,367 fractures with gas, 1,901 without, ratio 1.77).

Each run takes a minute or two on the CPU OpenCL device. Use Debian's /usr/bin/python3 (numpy,
matplotlib, vtk):
    /usr/bin/python3 tools/throw_blast_study.py [--fdemcl PATH] [--no-run]
--no-run rebuilds the figures and tables from the results already in results/throw_blast/.
"""

import argparse
import datetime
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import provenance  # noqa: E402
import throw_blast_figures as figs  # noqa: E402

ROOT = provenance.ROOT
SCENE = "cases/throw_blast/scene.toml"
CASE_DIR = os.path.join(ROOT, "cases", "throw_blast")
CASE_README = os.path.join(CASE_DIR, "README.md")
STUDY = "results/throw_blast"
META = os.path.join(ROOT, STUDY, "study_meta.json")
START, END = "<!-- results start -->", "<!-- results end -->"
REFRESH_TOLERANCE = 0.05                   # SPEC 7 / the issue: < 5 % change in fracture count

RUNS = {
    "gas": [],
    "no_gas": ["--set", "borehole.0.gas=false"],
    "gas_refresh_half": ["--set", "borehole.0.refresh_interval=2"],
}


def run_dir(name):
    return os.path.join(ROOT, STUDY, name)


def run_case(fdemcl, name):
    return provenance.run_fdemcl(fdemcl, SCENE, os.path.join(STUDY, name), RUNS[name])


# ---------------------------------------------------------------------------------------------
# tables

def num(v, f="%.3g"):
    try:
        if v is None or v != v:
            return "-"
    except TypeError:
        return "-"
    return f % v


def thousands(v):
    return "-" if v is None else "{:,}".format(int(v))


def pct(v, digits=1):
    return "-" if v is None or v != v else "%+.*f %%" % (digits, 100.0 * v)


def rel(a, b):
    return (a - b) / b if b else float("nan")


def results_text(res, refresh, meta):
    g, n = res["gas"], res["no_gas"]
    seed_g, seed_n = figs.SEED["gas"], figs.SEED["no_gas"]
    device = g.get("device") or n.get("device") or "unknown device"
    lines = []
    if meta:
        head = ("Runs of %s by `%s` (source tree at %s; fdemcl `%s`, %s; load average %.2f "
                "before the runs)." % (meta["date"].replace("T", " "), meta["command"],
                                       meta["revision"], meta["fdemcl"], meta["fdemcl_id"],
                                       meta["loadavg"][0]))
        if provenance.this_command() != meta["command"]:
            head += " Tables rebuilt %s by `%s`." % (datetime.date.today().isoformat(),
                                                    provenance.this_command())
    else:
        head = ("Tables written %s by `%s` from the results in `%s` (source %s)."
                % (datetime.date.today().isoformat(), provenance.this_command(), STUDY,
                   provenance.revision()))
    lines.append(head + " " + provenance.machine(device) + " Mesh: %s triangles, "
                 "%s joints (the seed: 8,950 and 13,542); end time %s s."
                 % (thousands(g.get("triangles")), thousands(g.get("joints")),
                    num(g.get("simulated_time"), "%.3g")))
    lines.append("")
    lines.append("| quantity | with gas | without gas | seed, with gas | seed, without gas |")
    lines.append("|---|---:|---:|---:|---:|")
    row = lambda what, a, b, sa="", sb="": lines.append(  # noqa: E731
        "| %s | %s | %s | %s | %s |" % (what, a, b, sa, sb))
    row("fractures (broken joints), total", thousands(g["fractures_total"]),
        thousands(n["fractures_total"]), "3,367", "1,901")
    row("&nbsp;&nbsp;tensile", thousands(g["fractures_tensile"]),
        thousands(n["fractures_tensile"]), "-", "-")
    row("&nbsp;&nbsp;shear", thousands(g["fractures_shear"]), thousands(n["fractures_shear"]),
        "-", "-")
    row("fracture ratio, with / without gas",
        num(g["fractures_total"] / n["fractures_total"] if n["fractures_total"] else None,
            "%.2f"), "", "%.2f" % (seed_g / seed_n), "")
    row("crack length (m)", num(g["crack_length"], "%.1f"), num(n["crack_length"], "%.1f"),
        "-", "-")
    row("peak speed at A (0, 1.99) (m/s)", num(g["peak_speed_A"], "%.2f"),
        num(n["peak_speed_A"], "%.2f"), "not given", "not given")
    row("&nbsp;&nbsp;increase with gas", pct(rel(g["peak_speed_A"], n["peak_speed_A"])), "",
        "gas \"accelerates the throw\"", "")
    row("speed at A at the end (m/s)", num(g["final_speed_A"], "%.2f"),
        num(n["final_speed_A"], "%.2f"), "-", "-")
    row("largest node speed at any time (m/s; a check on ejected elements)",
        num(g["max_speed"], "%.0f"), num(n["max_speed"], "%.0f"), "-", "-")
    row("damaged zone extent, largest distance of a broken joint from the hole (m)",
        num(g["damaged_zone"], "%.2f"), num(n["damaged_zone"], "%.2f"), "-", "-")
    row("fragments", thousands(g["fragments"]), thousands(n["fragments"]), "-", "-")
    row("X50 (m)", num(g["x50"], "%.3g"), num(n["x50"], "%.3g"), "-", "-")
    row("X80 (m)", num(g["x80"], "%.3g"), num(n["x80"], "%.3g"), "-", "-")
    row("largest fragment (m; share of the area)",
        "%s (%s)" % (num(g["largest"], "%.3g"), pct(g["largest_fraction"]).lstrip("+")),
        "%s (%s)" % (num(n["largest"], "%.3g"), pct(n["largest_fraction"]).lstrip("+")),
        "-", "-")
    for case in ("gas", "no_gas"):
        f = res["ppv_fit"].get(case)
        res[case]["ppv_text"] = ("%.3g R^-%.2f" % (f["k"], f["b"])) if f else "-"
    row("PPV fit k R^-b (m/s, R in m; %s)" % ", ".join(figs.fit_set(g["ppv"])),
        "`%s`" % g["ppv_text"], "`%s`" % n["ppv_text"], "-", "-")
    row("wall time (s)", num(g["wall_time"], "%.1f"), num(n["wall_time"], "%.1f"), "-", "-")
    row("element updates per second", num(g["element_updates_per_second"], "%.3g"),
        num(n["element_updates_per_second"], "%.3g"), "-", "-")
    row("energy balance error (relative)", num(g["energy_balance_error_relative"], "%.1e"),
        num(n["energy_balance_error_relative"], "%.1e"), "-", "-")
    row("largest fraction of a triangle covered by another, any sample (issue 12: at most 0.5)",
        num(g["overlap_largest"], "%.2f"), num(n["overlap_largest"], "%.2f"), "-", "-")
    row("largest total overlap, fraction of the area (issue 12: at most 1e-4)",
        num(g["overlap_area"], "%.1e"), num(n["overlap_area"], "%.1e"), "-", "-")
    row("largest node speed after 10 ms (m/s; issue 12: at most 150)",
        num(g["max_speed_after_10ms"], "%.0f"), num(n["max_speed_after_10ms"], "%.0f"), "-", "-")
    row("contact work (J/m; share of the loads' work)",
        "%s (%s)" % (num(g["contact_work"], "%.3g"), pct(g["contact_work"] / g["load_work"])),
        "%s (%s)" % (num(n["contact_work"], "%.3g"), pct(n["contact_work"] / n["load_work"])),
        "-", "-")

    lines.append("")
    lines.append("Chamber refresh (SPEC 7: halving `refresh_interval` must not change the "
                 "result materially; the issue asks for < 5 % in the fracture count), with gas:")
    lines.append("")
    lines.append("| quantity | refresh every 4 steps | every 2 steps | change |")
    lines.append("|---|---:|---:|---:|")
    if refresh is None:
        lines.append("| (no results in `%s/gas_refresh_half`) | | | |" % STUDY)
    else:
        change = rel(refresh["fractures_total"], g["fractures_total"])
        ok = abs(change) < REFRESH_TOLERANCE
        lines.append("| fractures, total | %s | %s | %s (%s) |"
                     % (thousands(g["fractures_total"]), thousands(refresh["fractures_total"]),
                        pct(change, 2), "within 5 %" if ok else "**not within 5 %**"))
        for key, what, f in (("crack_length", "crack length (m)", "%.1f"),
                             ("peak_speed_A", "peak speed at A (m/s)", "%.2f"),
                             ("final_area", "chamber area at the end (m^2)", "%.3g"),
                             ("wall_time", "wall time (s)", "%.1f")):
            lines.append("| %s | %s | %s | %s |" % (what, num(g[key], f), num(refresh[key], f),
                                                     pct(rel(refresh[key], g[key]), 2)))
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fdemcl", default=os.path.join(ROOT, "build", "host", "fdemcl"),
                    help="fdemcl binary (default: build/host/fdemcl in the repository)")
    ap.add_argument("--no-run", action="store_true",
                    help="rebuild the figures and tables from the results in %s" % STUDY)
    args = ap.parse_args()
    args.fdemcl = os.path.abspath(args.fdemcl)

    if not args.no_run:
        meta = provenance.run_meta(args.fdemcl)
        failed = [name for name in RUNS if run_case(args.fdemcl, name) != 0]
        meta["failed"] = failed
        provenance.save_json(META, meta)
    meta = provenance.load_json(META)

    for name in ("gas", "no_gas"):
        if not os.path.exists(os.path.join(run_dir(name), "summary.json")):
            raise SystemExit("no results in %s (run without --no-run)" % run_dir(name))
    res = figs.make_all(run_dir("gas"), run_dir("no_gas"), CASE_DIR)
    print(figs.summary_text(res))
    refresh = None
    if os.path.exists(os.path.join(run_dir("gas_refresh_half"), "summary.json")):
        refresh = figs.collect(run_dir("gas_refresh_half"))
        change = rel(refresh["fractures_total"], res["gas"]["fractures_total"])
        print("refresh 4 -> 2 steps: fractures %d -> %d (%+.2f %%; %s)"
              % (res["gas"]["fractures_total"], refresh["fractures_total"], 100 * change,
                 "within 5 %" if abs(change) < REFRESH_TOLERANCE else "NOT within 5 %"))
    provenance.write_between_markers(CASE_README, START, END, results_text(res, refresh, meta))
    print("figures in %s, tables in %s" % (os.path.relpath(CASE_DIR, ROOT),
                                           os.path.relpath(CASE_README, ROOT)))


if __name__ == "__main__":
    main()
