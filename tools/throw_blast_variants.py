#!/usr/bin/python3
"""Issue 12's variants of cases/throw_blast: a stiff contact, a finer wall, finer meshes.

Runs into results/throw_blast/ (beside the runs of tools/throw_blast_study.py, whose `gas` and
`no_gas` are the reference rows here):

  penalty_E_gas, penalty_E_no_gas     --set contact.penalty=5e10 (= E of the granite)
  size_hole_004_gas, size_hole_004_no_gas   --set mesh.parameters.size_hole=0.04
  mesh_015_gas, mesh_011_gas          --set mesh.size=0.15 / 0.11 (the mesh study, with gas)
  gas_in_hole                         --set borehole.0.gas_in_cracks=false (issue 13 item 5: the
                                      gas's equation of state on the hole alone, a second
                                      no-gas model beside the pulse)
  gershgorin_gas, gershgorin_no_gas   --set run.stable_step="gershgorin" (Gershgorin's bound on
                                      the largest eigenvalue, the default of fdemcl: the case takes
                                      the eigenvalue's step, 1.35 times longer: docs/physics.md 5.2)
  gershgorin_gas_dt99 ... _dt91, gershgorin_no_gas_dt99 ... _dt91
                                      the same with the step 1 to 9 % shorter, as the study's
                                      gas_dt99 ... and no_gas_dt99 ...: the change of the mean
                                      fracture count from Gershgorin's step to the eigenvalue's,
                                      with its confidence interval

and rewrites the tables between `<!-- variants start -->` and `<!-- variants end -->` in
cases/throw_blast/README.md: for each run its time step, wall time, fractures, crack length,
X50, the overlap checks of issue 12 and the contact work. Each variant takes 3 to 15 minutes on
a two-core CPU. Use Debian's /usr/bin/python3 (numpy, vtk):
    /usr/bin/python3 tools/throw_blast_variants.py [--fdemcl PATH] [--no-run] [--only NAME...]
"""

import argparse
import datetime
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import provenance  # noqa: E402
import throw_blast_figures as figs  # noqa: E402
from throw_blast_study import DT_SAFETY, change_interval, mean, num, std, thousands  # noqa: E402

ROOT = provenance.ROOT
SCENE = "cases/throw_blast/scene.toml"
STUDY = "results/throw_blast"
CASE_README = os.path.join(ROOT, "cases", "throw_blast", "README.md")
META = os.path.join(ROOT, STUDY, "variants_meta.json")
START, END = "<!-- variants start -->", "<!-- variants end -->"
NO_GAS = ["--set", "borehole.0.gas=false"]

RUNS = {
    "penalty_E_gas": ["--set", "contact.penalty=5e10"],
    "penalty_E_no_gas": ["--set", "contact.penalty=5e10"] + NO_GAS,
    "size_hole_004_gas": ["--set", "mesh.parameters.size_hole=0.04"],
    "size_hole_004_no_gas": ["--set", "mesh.parameters.size_hole=0.04"] + NO_GAS,
    "mesh_015_gas": ["--set", "mesh.size=0.15"],
    "mesh_011_gas": ["--set", "mesh.size=0.11"],
    "gas_in_hole": ["--set", "borehole.0.gas_in_cracks=false"],
    "gershgorin_gas": ["--set", 'run.stable_step="gershgorin"'],
    "gershgorin_no_gas": ["--set", 'run.stable_step="gershgorin"'] + NO_GAS,
}
RUNS.update({"gershgorin_" + scenario + suffix: RUNS["gershgorin_" + scenario]
             + ["--set", "run.dt_safety=" + v]
             for scenario in ("gas", "no_gas") for suffix, v in DT_SAFETY.items() if v})
ROWS = [  # (label, run, reference run of the same scenario)
    ("the case, with gas", "gas", None),
    ("the case, without gas", "no_gas", None),
    ("penalty 5e10 Pa (= E), with gas", "penalty_E_gas", "gas"),
    ("penalty 5e10 Pa (= E), without gas", "penalty_E_no_gas", "no_gas"),
    ("size_hole 0.04 m, with gas", "size_hole_004_gas", "gas"),
    ("size_hole 0.04 m, without gas", "size_hole_004_no_gas", "no_gas"),
    ("gas in the hole alone (`gas_in_cracks = false`)", "gas_in_hole", "no_gas"),
    ("Gershgorin's step (`stable_step = \"gershgorin\"`), with gas", "gershgorin_gas", "gas"),
    ("Gershgorin's step, without gas", "gershgorin_no_gas", "no_gas"),
]
MESH = [("0.21 (the case)", "gas"), ("0.15", "mesh_015_gas"), ("0.11", "mesh_011_gas")]


def run_dir(name):
    return os.path.join(ROOT, STUDY, name)


def checks(r):
    """Issue 12's checks of one run, as table cells."""
    share = r["contact_work"] / r["load_work"] if r["load_work"] else float("nan")
    return [num(r["overlap_largest"], "%.2f"), num(r["overlap_area"], "%.1e"),
            num(r["max_speed_after_10ms"], "%.0f"),
            "%s (%s)" % (num(r["contact_work"], "%.3g"), num(100 * share, "%+.1f %%")),
            num(r["energy_balance_error_relative"], "%.1e")]


def batches(meta):
    """The batches of runs behind the tables, oldest first: a run of every variant starts the
    list again, a run of some (--only) adds to it."""
    if not meta:
        return []
    return meta if isinstance(meta, list) else [meta]


def tables(res, meta):
    lines = []
    if not meta:
        lines.append("Tables written %s by `%s` from the results in `%s` (source %s)."
                     % (datetime.date.today().isoformat(), provenance.this_command(), STUDY,
                        provenance.revision()))
    for m in batches(meta):
        lines.append("Runs of %s by `%s` (source tree at %s; fdemcl %s; load average %.2f "
                     "before the runs)." % (m["date"].replace("T", " "), m["command"],
                                            m["revision"], m["fdemcl_id"], m["loadavg"][0]))
    device = next((r.get("device") for r in res.values() if r.get("device")), "unknown")
    lines.append(provenance.machine(device) + " Every run to 0.1 s.")
    lines.append("")
    lines.append("| run | status | triangles | dt (s) | wall time (s) | fractures | crack "
                 "length (m) | X50 (m) | largest covered fraction | largest total overlap | "
                 "largest speed after 10 ms (m/s) | contact work (J/m; of the loads' work) | "
                 "energy balance error |")
    lines.append("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for label, name, ref in ROWS:
        r = res.get(name)
        if r is None:
            lines.append("| %s | not run | | | | | | | | | | | |" % label)
            continue
        wall = num(r["wall_time"], "%.1f")
        if ref in res and res[ref]["wall_time"]:
            wall += " (x%.2f)" % (r["wall_time"] / res[ref]["wall_time"])
        lines.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            label, r["status"], thousands(r["triangles"]), num(r["dt"], "%.3g"), wall,
            thousands(r["fractures_total"]), num(r["crack_length"], "%.1f"),
            num(r["x50"], "%.3g"), " | ".join(checks(r))))
    gas, pulse, hole = res.get("gas"), res.get("no_gas"), res.get("gas_in_hole")
    if gas and pulse and hole:
        lines.append("")
        lines.append("Fracture ratio, with gas over without (the seed: 1.77): %.2f against the "
                     "pulse on the wall, %.2f against the gas in the hole alone." % (
                         gas["fractures_total"] / pulse["fractures_total"],
                         gas["fractures_total"] / hole["fractures_total"]))
    for scenario, what in (("gas", "with gas"), ("no_gas", "without gas")):
        ensembles = [[res.get(base + k) for k in DT_SAFETY]
                     for base in ("gershgorin_" + scenario, scenario)]
        if any(r is None for e in ensembles for r in e):
            continue
        counts = [[r["fractures_total"] for r in e] for e in ensembles]
        change, half = change_interval(*counts)
        lines.append("")
        lines.append("The eigenvalue's step (the case's) against Gershgorin's, %s, over the ten "
                     "steps dt_safety 0.8 ... 0.728 (the eigenvalue's runs are the study's): "
                     "fractures %s against %s, mean %.0f (standard deviation %.1f %%) against "
                     "%.0f (%.1f %%), %+.1f %% (95 %% confidence interval %+.1f ... %+.1f %%)."
                     % (what, ", ".join(map(thousands, counts[1])),
                        ", ".join(map(thousands, counts[0])), mean(counts[1]),
                        100 * std(counts[1]) / mean(counts[1]), mean(counts[0]),
                        100 * std(counts[0]) / mean(counts[0]), 100 * change,
                        100 * (change - half), 100 * (change + half)))
    lines.append("")
    lines.append("Mesh study (with gas; far size `mesh.size`, the wall at 0.08 m in all three):")
    lines.append("")
    lines.append("| far size (m) | triangles | fractures | crack length (m) | X50 (m) | largest "
                 "total overlap | wall time (s) |")
    lines.append("|---|---:|---:|---:|---:|---:|---:|")
    for label, name in MESH:
        r = res.get(name)
        if r is None:
            lines.append("| %s | not run | | | | | |" % label)
            continue
        lines.append("| %s | %s | %s | %s | %s | %s | %s |" % (
            label, thousands(r["triangles"]), thousands(r["fractures_total"]),
            num(r["crack_length"], "%.1f"), num(r["x50"], "%.3g"), num(r["overlap_area"], "%.1e"),
            num(r["wall_time"], "%.1f")))
    fine, finer = res.get("mesh_015_gas"), res.get("mesh_011_gas")
    if fine and finer:
        change = finer["crack_length"] / fine["crack_length"] - 1
        lines.append("")
        lines.append("Crack length from 0.15 to 0.11 m: %+.1f %%; X50: %+.1f %%."
                     % (100 * change, 100 * (finer["x50"] / fine["x50"] - 1)))
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fdemcl", default=os.path.join(ROOT, "build", "host", "fdemcl"))
    ap.add_argument("--no-run", action="store_true",
                    help="rebuild the tables from the results in %s" % STUDY)
    ap.add_argument("--only", nargs="*", default=list(RUNS), help="which variants to run")
    args = ap.parse_args()
    if not args.no_run:
        meta = provenance.run_meta(os.path.abspath(args.fdemcl))
        for name in args.only:
            provenance.run_fdemcl(meta["fdemcl"], SCENE, os.path.join(STUDY, name), RUNS[name])
        earlier = [] if set(args.only) >= set(RUNS) else batches(provenance.load_json(META))
        provenance.save_json(META, earlier + [meta])
    names = ([n for _, n, _ in ROWS] + [n for _, n in MESH]
             + [base + k for base in ("gas", "no_gas", "gershgorin_gas", "gershgorin_no_gas")
                for k in DT_SAFETY])
    res = {n: figs.collect(run_dir(n)) for n in dict.fromkeys(names)
           if os.path.exists(os.path.join(run_dir(n), "summary.json"))}
    provenance.write_between_markers(CASE_README, START, END,
                                     tables(res, provenance.load_json(META)))
    print("tables in %s" % os.path.relpath(CASE_README, ROOT))


if __name__ == "__main__":
    main()
