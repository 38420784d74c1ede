#!/usr/bin/python3
"""Throw-blasting study for cases/throw_blast (the seed's section 4.2, Figures 7 and 8).

Runs these configurations of cases/throw_blast/scene.toml into results/throw_blast/:

  gas            the scene as it is: detonation gas driving into the cracks, chamber
                 topology refreshed every 4 steps
  no_gas         --set borehole.0.gas=false: the stress wave only (the wall pressure pulse)
  gas_refresh_half   --set borehole.0.refresh_interval=2: SPEC 7's check that halving the refresh
                 interval does not change the result materially (fracture count within 5 %)
  gas_dt99 ... gas_dt91, gas_refresh_half_dt99 ... gas_refresh_half_dt91, no_gas_dt99 ...
                 no_gas_dt91
                 the same three with the step 1 to 9 % shorter (run.dt_safety 0.792 ... 0.728
                 instead of 0.8). The fracture count of one run moves by several per cent with
                 so small a change (734, 664 and 697 on 2026-12-24), more than the refresh check
                 allows, so the check compares the means of the ten steps of each interval,
                 with the 95 % confidence interval of the difference (Welch's t), and the
                 fracture ratio with and without gas is that of the two means.

then draws the figures into cases/throw_blast/ with tools/throw_blast_figures.py (fractures.png,
velocity_A.png, chamber.png, frames.png, passing.png, ppv.png) and rewrites the tables between
`<!-- results start -->` and `<!-- results end -->` in cases/throw_blast/README.md, beside the
seed's numbers (3,367 fractures with gas, 1,901 without, ratio 1.77).

Each run takes a minute or two on the CPU OpenCL device. Use Debian's /usr/bin/python3 (numpy,
matplotlib, vtk):
    /usr/bin/python3 tools/throw_blast_study.py [--fdemcl PATH] [--rerun] [--no-run]
A run that completed with the same binary is not run again (--rerun runs all); --no-run rebuilds
the figures and tables from the results already in results/throw_blast/.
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

REFRESH_HALF = ["--set", "borehole.0.refresh_interval=2"]
# the scene's dt_safety (0.8) and 1 to 9 % less: the spread of one run's result
DT_SAFETY = {"": None}
DT_SAFETY.update({"_dt%d" % (100 - k): "%.3f" % (0.8 * (1 - k / 100)) for k in range(1, 10)})
SAFETY_LIST = ", ".join(["0.8"] + [v for v in DT_SAFETY.values() if v])
RUNS = {"no_gas": ["--set", "borehole.0.gas=false"]}
for suffix, safety in DT_SAFETY.items():
    step = ["--set", "run.dt_safety=" + safety] if safety else []
    RUNS["gas" + suffix] = step
    RUNS["gas_refresh_half" + suffix] = REFRESH_HALF + step
    if safety:
        RUNS["no_gas" + suffix] = RUNS["no_gas"] + step


def run_dir(name):
    return os.path.join(ROOT, STUDY, name)


def run_case(fdemcl, name):
    return provenance.run_study_case(fdemcl, SCENE, os.path.join(STUDY, name), RUNS[name])


def finished(name, fdemcl):
    return provenance.study_finished(run_dir(name), fdemcl, SCENE, RUNS[name])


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


def mean(values):
    return sum(values) / len(values)


def std(values):
    m = mean(values)
    return (sum((x - m) ** 2 for x in values) / (len(values) - 1)) ** 0.5


# two-sided 97.5 % quantiles of Student's t by degrees of freedom, 1 ... 30 (beyond 30, that of 30:
# 2.042 against 1.96 at infinity, a slightly wider interval)
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
        2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
        2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def change_interval(a, b):
    """Relative change of the mean from sample a to sample b with its 95 % confidence
    interval (Welch's t, the standard error of the difference over the mean of a)."""
    va, vb = std(a) ** 2 / len(a), std(b) ** 2 / len(b)
    se = (va + vb) ** 0.5
    dof = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1)) if se else 1
    t = T975[min(max(int(dof), 1), len(T975)) - 1]
    return rel(mean(b), mean(a)), t * se / mean(a)


def ratio_interval(a, b):
    """Ratio of the means of samples a and b with its 95 % confidence interval (the ratio's
    relative variance as the sum of the means', Welch's degrees of freedom)."""
    va, vb = std(a) ** 2 / len(a) / mean(a) ** 2, std(b) ** 2 / len(b) / mean(b) ** 2
    dof = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1)) if va + vb else 1
    t = T975[min(max(int(dof), 1), len(T975)) - 1]
    ratio = mean(a) / mean(b)
    return ratio, t * (va + vb) ** 0.5 * ratio


def ensemble_counts(res, refresh):
    """The fracture counts of the ten steps, refresh every 4 and every 2 steps, or None
    while a run of them is missing."""
    four = [res["gas"]] + [refresh.get("gas" + k) for k in DT_SAFETY if k]
    two = [refresh.get("gas_refresh_half" + k) for k in DT_SAFETY]
    if any(x is None for x in four + two):
        return None
    return [x["fractures_total"] for x in four], [x["fractures_total"] for x in two]


def results_text(res, refresh, no_gas_counts, meta):
    g, n = res["gas"], res["no_gas"]
    ensemble = ensemble_counts(res, refresh) if refresh else None
    seed_g, seed_n = figs.SEED["gas"], figs.SEED["no_gas"]
    device = g.get("device") or n.get("device") or "unknown device"
    lines = []
    if meta:
        head = ("Runs of %s by `%s` (source tree at %s; fdemcl `%s`, %s; load average %.2f "
                "before the runs)." % (meta["date"].replace("T", " "), meta["command"],
                                       meta["revision"], meta["fdemcl"], meta["fdemcl_id"],
                                       meta["loadavg"][0]))
        if "made" in meta and len(meta["made"]) < len(RUNS):
            head += (" That call made %d of the %d runs; the others, finished earlier by the same "
                     "binary on the same scene, were kept (each run's `study_meta.json` has its "
                     "date)." % (len(meta["made"]), len(RUNS)))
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
    if ensemble and no_gas_counts:
        four = ensemble[0]
        row("fractures over the ten steps (dt_safety %s): mean (standard deviation)"
            % SAFETY_LIST, "%.0f (%s)" % (mean(four), pct(std(four) / mean(four)).lstrip("+")),
            "%.0f (%s)" % (mean(no_gas_counts),
                           pct(std(no_gas_counts) / mean(no_gas_counts)).lstrip("+")), "", "")
        ratio, half = ratio_interval(four, no_gas_counts)
        row("&nbsp;&nbsp;ratio of the means, with / without gas (95 % confidence interval)",
            "%.2f (%.2f ... %.2f)" % (ratio, ratio - half, ratio + half), "",
            "%.2f" % (seed_g / seed_n), "")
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
        return "\n".join(lines)
    r = refresh[""]
    lines.append("| fractures, total | %s | %s | %s |"
                 % (thousands(g["fractures_total"]), thousands(r["fractures_total"]),
                    pct(rel(r["fractures_total"], g["fractures_total"]), 2)))
    for key, what, f in (("crack_length", "crack length (m)", "%.1f"),
                         ("peak_speed_A", "peak speed at A (m/s)", "%.2f"),
                         ("final_area", "chamber area at the end (m^2)", "%.3g"),
                         ("wall_time", "wall time (s)", "%.1f")):
        lines.append("| %s | %s | %s | %s |" % (what, num(g[key], f), num(r[key], f),
                                                 pct(rel(r[key], g[key]), 2)))
    if ensemble:
        four, two = ensemble
        change, half_width = change_interval(four, two)
        ok = abs(change) < REFRESH_TOLERANCE
        lines.append("| fractures at dt_safety %s | %s | %s | |"
                     % (SAFETY_LIST, ", ".join(map(thousands, four)),
                        ", ".join(map(thousands, two))))
        lines.append("| &nbsp;&nbsp;mean (standard deviation, of the mean) | %.0f (%s) "
                     "| %.0f (%s) | %s (%s) |"
                     % (mean(four), pct(std(four) / mean(four)).lstrip("+"), mean(two),
                        pct(std(two) / mean(two)).lstrip("+"), pct(change, 2),
                        "within 5 %" if ok else "**not within 5 %**"))
        lines.append("| &nbsp;&nbsp;95 %% confidence interval of the change (Welch's t) | | | "
                     "%s ... %s |" % (pct(change - half_width, 1), pct(change + half_width, 1)))
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fdemcl", default=os.path.join(ROOT, "build", "host", "fdemcl"),
                    help="fdemcl binary (default: build/host/fdemcl in the repository)")
    ap.add_argument("--rerun", action="store_true", help="run even the finished runs again")
    ap.add_argument("--no-run", action="store_true",
                    help="rebuild the figures and tables from the results in %s" % STUDY)
    args = ap.parse_args()
    args.fdemcl = os.path.abspath(args.fdemcl)

    if not args.no_run:
        meta = provenance.run_meta(args.fdemcl)
        made = [name for name in RUNS if args.rerun or not finished(name, args.fdemcl)]
        meta["failed"] = [name for name in made if run_case(args.fdemcl, name) != 0]
        meta["made"] = made
        provenance.save_json(META, meta)
    meta = provenance.load_json(META)

    for name in ("gas", "no_gas"):
        if not os.path.exists(os.path.join(run_dir(name), "summary.json")):
            raise SystemExit("no results in %s (run without --no-run)" % run_dir(name))
    res = figs.make_all(run_dir("gas"), run_dir("no_gas"), CASE_DIR)
    print(figs.summary_text(res))
    # the refresh check's runs: "" for the scene's step, else "gas_dt99" ... by name
    refresh = {}
    for name in RUNS:
        if name.startswith("gas") and name != "gas" and os.path.exists(
                os.path.join(run_dir(name), "summary.json")):
            refresh[name] = figs.collect(run_dir(name))
    if "gas_refresh_half" in refresh:
        refresh[""] = refresh["gas_refresh_half"]
        change = rel(refresh[""]["fractures_total"], res["gas"]["fractures_total"])
        print("refresh 4 -> 2 steps: fractures %d -> %d (%+.2f %%)"
              % (res["gas"]["fractures_total"], refresh[""]["fractures_total"], 100 * change))
    else:
        refresh = None
    ensemble = ensemble_counts(res, refresh) if refresh else None
    if ensemble:
        four, two = ensemble
        change, half_width = change_interval(four, two)
        print("  over dt_safety %s: mean %.0f -> %.0f (%+.2f %% +- %.2f %% at 95 %%; %s), "
              "standard deviation %.1f %% and %.1f %%"
              % (SAFETY_LIST, mean(four), mean(two), 100 * change, 100 * half_width,
                 "within 5 %" if abs(change) < REFRESH_TOLERANCE else "NOT within 5 %",
                 100 * std(four) / mean(four), 100 * std(two) / mean(two)))
    no_gas = [figs.collect(run_dir("no_gas" + k)) for k in DT_SAFETY
              if os.path.exists(os.path.join(run_dir("no_gas" + k), "summary.json"))]
    no_gas_counts = ([r["fractures_total"] for r in no_gas] if len(no_gas) == len(DT_SAFETY)
                     else None)
    if ensemble and no_gas_counts:
        ratio, half = ratio_interval(ensemble[0], no_gas_counts)
        print("without gas over dt_safety %s: mean %.0f, standard deviation %.1f %%; "
              "ratio of the means with / without gas %.2f (%.2f ... %.2f at 95 %%)"
              % (SAFETY_LIST, mean(no_gas_counts), 100 * std(no_gas_counts) / mean(no_gas_counts),
                 ratio, ratio - half, ratio + half))
    provenance.write_between_markers(CASE_README, START, END,
                                     results_text(res, refresh, no_gas_counts, meta))
    print("figures in %s, tables in %s" % (os.path.relpath(CASE_DIR, ROOT),
                                           os.path.relpath(CASE_README, ROOT)))


if __name__ == "__main__":
    main()
