#!/usr/bin/python3
"""Transmission, convergence and stiff-joint study for cases/pwave_joint (seed section 4.1).

A 20 Hz half-sine P wave of 1 m/s crosses a linear joint (kn = ks) at x = 150 m of the 300 m
bar; monitor A (75 m) records the incident and the reflected pulse, monitor B (225 m) the
transmitted one. Measured as SPEC 9 defines it:

  * incident window at A: t < 75 / Cp + 1 / (2 f) + MARGIN, the reflected window: after it
    (MARGIN puts the split midway between the end of the incident pulse at A and the arrival
    of the reflected pulse there);
  * T = max(v_B) / max(v_A, incident window);
  * R = max|v_A, reflected window| / max(v_A, incident window) (the reflected pulse has two
    lobes of opposite sign; the larger magnitude counts);
  * energies: integrals of v^2 dt over the incident window at A (E_i), the reflected window at
    A (E_r) and all of B (E_t); (E_t + E_r) / E_i should be 1.

References, computed here:

  * exact time domain (SPEC 9): tau dv_t/dt + v_t = v_i, tau = Z / (2 kn), closed form for the
    half sine, v_r = v_i - v_t; T = max v_t, R = max |v_r| on a fine grid;
  * harmonic: |T| = 2 Kn / sqrt(1 + 4 Kn^2), |R| = 1 / sqrt(1 + 4 Kn^2), Kn = kn / (omega Z);
  * a 1D lumped-mass chain with the run's own h and dt (nodes every h, springs rho Cp^2 / h,
    the joint spring kn between the two joint nodes, central differences, viscous ends with
    the input 2 Z v_in): the same discretisation in 1D, so the difference between fdemcl and
    the chain is what the 2D code adds, and the difference between the chain and the exact
    value is the discretisation itself.

Studies (results in results/pwave_joint_study/<tag>/, tables between the markers in
cases/pwave_joint/README.md, figures in cases/pwave_joint/):

  sweep        kn = 5e7 ... 5e9 Pa/m (Kn = 0.05 ... 4.99), h = 0.5 m, double: transmission.png
  convergence  kn = 5e8, h = 2, 1, 0.5, 0.25, 0.125 m, float and double: error_vs_time.png
  stiff        kn = 1e5, 1e7, 1e9, 1e11, 1e13, 1e14 Pa/m, h = 0.5 m, float and double: stiff.png
  all          the three

Y-Geo on the convergence study (--peer DIR): Y-Geo, the open serial C FDEM code, is built and
kept outside the project (its licence forbids copying it in; ../shared/peer/README.md says how);
DIR holds its binary (bin/ygeo) and the peer's scripts, of which this script only calls
`PEER_DIR=DIR bash DIR/run_ygeo.sh KN H OUTDIR --dt DT --t-end T` (it writes the peer's deck for
the bar at mesh size h, with a joint element on every edge, and runs Y-Geo in OUTDIR). For each
h the runs alternate, so the two codes are timed back to back: fdemcl double, fdemcl float, then
Y-Geo, at dt = PEER_DT_PER_H * h (its stable step, set by the penalty joints: 5 us at h = 0.5 m)
and to fdemcl's end time. This script reads what Y-Geo writes: OUTDIR/wall.json (its wall time,
exit status and load) and the monitor histories OUTDIR/bar.yh0 (A) and bar.yh1 (B), and
measures T and R with the same `measure` as fdemcl's runs. A size whose wall time, predicted
from the last Y-Geo run (triangles x steps), exceeds --peer-max-wall is not run. The record,
with its provenance (machine, date, load before and after every run of either code), goes to
results/pwave_joint_study/convergence_peer.json; without --peer the study draws the points
recorded there (saying when they were measured), or none if there are none. On a shared machine
--max-load L makes each convergence run (either code) wait, at most --max-wait s, until the
1-minute load average is at most L.

Use Debian's /usr/bin/python3 (numpy, matplotlib). Run from anywhere:
    /usr/bin/python3 tools/pwave_joint_study.py {sweep,convergence,stiff,all} [--fdemcl PATH]
                                                [--no-run] [--peer DIR] [--peer-max-wall S]
                                                [--max-load L] [--max-wait S]
"""

import argparse
import datetime
import ast
import json
import math
import os
import platform
import re
import shlex
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from histories import read_histories  # noqa: E402
import provenance  # noqa: E402

ROOT = provenance.ROOT
SCENE = "cases/pwave_joint/scene.toml"
CASE_DIR = os.path.join(ROOT, "cases", "pwave_joint")
CASE_README = os.path.join(CASE_DIR, "README.md")
PNG_SWEEP = os.path.join(CASE_DIR, "transmission.png")
PNG_CONV = os.path.join(CASE_DIR, "error_vs_time.png")
PNG_STIFF = os.path.join(CASE_DIR, "stiff.png")
STUDY = "results/pwave_joint_study"

# the case (cases/pwave_joint/scene.toml)
RHO = 2650.0
YOUNG = 20.008e9
POISSON = 0.25
CP = 3010.0                    # m/s, SPEC 9
Z = RHO * CP                   # 7.98e6 Pa s/m, SPEC 9
FREQ = 20.0                    # Hz
OMEGA = 2.0 * math.pi * FREQ
AMP = 1.0                      # m/s
DURATION = 0.5 / FREQ          # half-sine length, 0.025 s
X_A, X_B, X_JOINT, LENGTH = 75.0, 225.0, 150.0, 300.0
END_TIME = 0.3
# split between the incident and the reflected window at A: midway between the end of the
# incident pulse (75 / Cp + 0.025 s) and the arrival of the reflected one (225 / Cp)
MARGIN = 0.5 * ((2.0 * X_JOINT - X_A) / CP - (X_A / CP + DURATION))
T_SPLIT = X_A / CP + DURATION + MARGIN

KN_SWEEP = [5e7, 1e8, 2e8, 5e8, 1e9, 2e9, 5e9]
KN_CONV = 5e8
SIZES_CONV = [2.0, 1.0, 0.5, 0.25, 0.125]
KN_STIFF = [1e5, 1e7, 1e9, 1e11, 1e13, 1e14]
H_DEFAULT = 0.5
PRECISIONS = ["double", "float"]

# SPEC 9's list, checked against the closed form on every run of this script
SPEC_T = [.1725, .3035, .4879, .7556, .9010, .9702, .9950]
SPEC_R = [.910, .835, .719, .522, .401, .236, .0992]

TOL_T, TOL_R, TOL_E, TOL_T_STIFF = 0.01, 0.02, 0.01, 0.03

# Y-Geo (the open serial C FDEM code) run through --peer DIR: its step is set by the penalty
# joints on every edge, 5 microseconds at h = 0.5 m, and scales with h
PEER_DT_PER_H = 1.0e-5         # s per m of mesh size
PEER_MAX_WALL = 300.0          # s: default --peer-max-wall
PEER_RECORD = "convergence_peer.json"

MARKERS = {s: ("<!-- %s start -->" % s, "<!-- %s end -->" % s)
           for s in ("sweep", "convergence", "stiff")}


# ---------------------------------------------------------------------------------------------
# runs

def kn_tag(kn):
    """5e+07 -> 5e7, 1e+14 -> 1e14."""
    return re.sub(r"e\+?0*(\d)", r"e\1", "%.0e" % kn)


def h_tag(h):
    """0.125 -> 0p125, 2 -> 2."""
    return ("%g" % h).replace(".", "p")


def tag(study, kn, h, precision):
    return "%s_kn%s_h%s_%s" % (study, kn_tag(kn), h_tag(h), precision)


def run_case(fdemcl, study, kn, h, precision):
    """Runs one configuration; returns its output directory (relative to ROOT)."""
    out = os.path.join(STUDY, tag(study, kn, h, precision))
    sets = ["joint.0.kn=%g" % kn, "joint.0.ks=%g" % kn, "mesh.size=%g" % h,
            "run.precision=%s" % precision]
    if study == "stiff":  # its stability bound max(E_k + E_e) <= W at every step, not every 1 ms
        sets.append("output.energy_interval=0")
    provenance.run_fdemcl(fdemcl, SCENE, out, [a for s in sets for a in ("--set", s)])
    return out


def integral_v2(t, v):
    """Trapezoidal integral of v^2 dt."""
    if len(t) < 2:
        return 0.0
    y = v * v
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def measure(t, va, vb):
    """T, R and the energy ratio from monitor x-velocities at A and B (SPEC 9)."""
    inc = t < T_SPLIT
    ref = ~inc
    peak_i = float(np.max(va[inc]))
    peak_t = float(np.max(vb))
    peak_r = float(np.max(np.abs(va[ref])))
    e_i = integral_v2(t[inc], va[inc])
    e_r = integral_v2(t[ref], va[ref])
    e_t = integral_v2(t, vb)
    return {"peak_i": peak_i, "T": peak_t / peak_i, "R": peak_r / peak_i,
            "R_pos": float(np.max(va[ref])) / peak_i, "R_neg": -float(np.min(va[ref])) / peak_i,
            "E_i": e_i, "E_r": e_r, "E_t": e_t, "energy_ratio": (e_t + e_r) / e_i}


def analyse(out_dir, kn, h, precision, with_chain=True):
    """Measurement, references and summary of one run; None values where it did not finish."""
    out = os.path.join(ROOT, out_dir)
    res = {"kn": kn, "h": h, "precision": precision, "Kn": kn / (OMEGA * Z), "dir": out_dir,
           "exact": exact_td(kn), "harmonic": harmonic(kn), "num": None, "chain": None,
           "finite": False}
    try:
        with open(os.path.join(out, "summary.json")) as f:
            res["summary"] = json.load(f)
    except (OSError, ValueError):
        res["summary"] = {"status": "no summary.json"}
        return res
    s = res["summary"]
    try:
        hist = read_histories(os.path.join(out, "histories.csv"))
    except (OSError, ValueError, StopIteration):
        return res
    t, va, vb = hist["time"], hist["monitor_A_vx"], hist["monitor_B_vx"]
    res["finite"] = bool(np.all(np.isfinite(va)) and np.all(np.isfinite(vb)))
    if res["finite"] and np.any(t >= T_SPLIT):
        res["num"] = measure(t, va, vb)
    ek = hist.get("energy_kinetic")
    ee = hist.get("energy_elastic")
    w = hist.get("energy_external_work")
    if ek is not None and ee is not None and w is not None:
        # bounded: the energy in the bar never exceeds the work put in through the left end
        res["energy_peak_fraction"] = float(np.max(ek + ee) / max(np.max(w), 1e-300))
    if with_chain and s.get("dt") and s.get("steps"):
        res["chain"] = chain(kn, h, float(s["dt"]), int(s["steps"]))
    return res


# ---------------------------------------------------------------------------------------------
# the peer: Y-Geo, run through its own scripts outside the project (--peer DIR)

def peer_dt(h):
    return PEER_DT_PER_H * h


def peer_dir_of(h):
    """Y-Geo's output directory for mesh size h (relative to ROOT)."""
    return os.path.join(STUDY, "convergence_peer_kn%s_h%s" % (kn_tag(KN_CONV), h_tag(h)))


def peer_record_path():
    return os.path.join(ROOT, STUDY, PEER_RECORD)


def host_description():
    return {"host": platform.node(), "cpu": provenance.cpu_model(), "cpus": os.cpu_count() or 0,
            "kernel": platform.release()}


def wait_quiet(max_load, max_wait, poll=15.0):
    """With --max-load: waits (at most max_wait s) until the 1-minute load average is at most
    max_load, so that a run is not timed while another job holds the CPUs; the seconds waited
    (None without --max-load)."""
    if max_load is None:
        return None
    t0 = time.time()
    while os.getloadavg()[0] > max_load and time.time() - t0 < max_wait:
        print("  (load %.2f > %g: waiting)" % (os.getloadavg()[0], max_load), file=sys.stderr,
              flush=True)
        time.sleep(poll)
    return round(time.time() - t0, 1)


def run_peer(peer, h, end_time, args):
    """Runs Y-Geo on the bar at mesh size h through DIR/run_ygeo.sh; the record of the run.

    run_ygeo.sh writes the deck (its ygeo_deck.py, given --dt and --t-end) into the output
    directory, runs DIR/bin/ygeo there and writes wall.json ({"rc", "wall", "load"}: Y-Geo exits
    255 on success, which says "ORDERLY FINISHED" on stderr, kept in err.txt).
    """
    out = peer_dir_of(h)
    dt = peer_dt(h)
    cmd = ["bash", os.path.join(peer, "run_ygeo.sh"), "%g" % KN_CONV, "%g" % h,
           os.path.join(ROOT, out), "--dt", "%.10g" % dt, "--t-end", "%.10g" % end_time]
    waited = wait_quiet(args.max_load, args.max_wait)
    print("+ PEER_DIR=%s %s" % (shlex.quote(peer), shlex.join(cmd)), file=sys.stderr, flush=True)
    rec = {"h": h, "dt": dt, "end_time": end_time, "dir": out,
           "started": datetime.datetime.now().isoformat(timespec="seconds"),
           "loadavg_before": list(os.getloadavg()), "waited": waited}
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=ROOT, env=dict(os.environ, PEER_DIR=peer),
                       stdin=subprocess.DEVNULL, capture_output=True, text=True)
    rec["process_wall"] = time.perf_counter() - t0  # the deck's writing included
    rec["loadavg_after"] = list(os.getloadavg())
    rec["script_rc"] = p.returncode
    rec.update(read_peer_run(out))
    return rec


def read_peer_run(out_dir):
    """wall.json, the deck's counts (deck_info.txt, a Python dict literal) and whether Y-Geo
    finished (err.txt) of one Y-Geo run."""
    out = os.path.join(ROOT, out_dir)
    rec = {"wall": None, "rc": None, "finished": False}
    try:
        with open(os.path.join(out, "wall.json")) as f:
            # the wall time comes from bc, which writes 0.85 as .85: not JSON as it stands
            w = json.loads(re.sub(r"(:\s*-?)\.(\d)", r"\g<1>0.\2", f.read()))
        rec.update({"wall": float(w["wall"]), "rc": w.get("rc"), "wall_load": w.get("load")})
    except (OSError, ValueError, KeyError, TypeError):
        pass
    try:
        with open(os.path.join(out, "deck_info.txt")) as f:
            info = ast.literal_eval(f.read().strip())
        rec.update({k: info.get(k) for k in ("nodes", "triangles", "steps")})
    except (OSError, ValueError, SyntaxError, AttributeError):
        pass
    try:
        with open(os.path.join(out, "err.txt"), errors="replace") as f:
            rec["finished"] = "ORDERLY FINISHED" in f.read()
    except OSError:
        pass
    return rec


def read_peer_histories(out_dir, dt):
    """Y-Geo's monitor histories: t, v_A, v_B.

    bar.yh0 (A) and bar.yh1 (B) hold one line per step from step 0, two tab-separated numbers:
    the time and the monitor value (here the x-velocity averaged over the triangle holding the
    point). The time is printed to 4 digits, too coarse for the step, so t = line number x dt;
    the printed times are checked against it to half a printed digit.
    """
    a = np.loadtxt(os.path.join(out_dir, "bar.yh0"), ndmin=2)
    b = np.loadtxt(os.path.join(out_dir, "bar.yh1"), ndmin=2)
    n = min(len(a), len(b))
    t = np.arange(n) * dt
    printed = a[:n, 0]
    if np.any(np.abs(printed - t) > 5e-4 * np.maximum(np.abs(t), dt) + 1e-12):
        raise ValueError("%s: printed times are not line x dt (dt = %g)" % (out_dir, dt))
    return t, a[:n, 1], b[:n, 1]


def analyse_peer(rec):
    """T and R of a Y-Geo run, measured as fdemcl's; num None where it did not finish."""
    res = {"num": None, "finite": False, "exact": exact_td(KN_CONV)}
    if not rec.get("finished"):
        return res
    try:
        t, va, vb = read_peer_histories(os.path.join(ROOT, rec["dir"]), rec["dt"])
    except (OSError, ValueError) as e:
        res["error"] = str(e)
        return res
    res["lines"] = len(t)
    res["finite"] = bool(np.all(np.isfinite(va)) and np.all(np.isfinite(vb)))
    if res["finite"] and np.any(t >= T_SPLIT):
        res["num"] = measure(t, va, vb)
    return res


def predicted_peer_wall(last, h, results):
    """Y-Geo's wall time at h from its last run (wall, h, triangles): x triangles x steps (the
    steps go as 1 / h); the triangles are fdemcl's at h (the same structured mesh sizes)."""
    if not last:
        return None
    wall, h0, tri0 = last
    tri = (results.get((h, "double")) or {}).get("summary", {}).get("triangles")
    ratio = (tri / tri0 if tri and tri0 else (h0 / h) ** 2) * (h0 / h)
    return wall * ratio


# ---------------------------------------------------------------------------------------------
# references

def exact_td(kn, n=200001):
    """SPEC 9's exact time-domain peak ratios for the 1 m/s half sine: (T, R, t of R)."""
    tau = Z / (2.0 * kn)
    wt = OMEGA * tau
    t = np.linspace(0.0, DURATION, n)
    vi = AMP * np.sin(OMEGA * t)
    vi[-1] = 0.0
    # A/(1 + w^2 tau^2) [sin wt - w tau cos wt + w tau e^(-t/tau)], with the cancelling pair
    # written as w tau [(e^(-t/tau) - 1) + 2 sin^2(wt/2)] for large w tau
    vt = AMP / (1.0 + wt * wt) * (np.sin(OMEGA * t)
                                  + wt * (np.expm1(-t / tau) + 2.0 * np.sin(0.5 * OMEGA * t) ** 2))
    vr = vi - vt
    # after the pulse v_t decays from v_t(pi/w) with tau and v_r = -v_t: no larger extremes
    i = int(np.argmax(np.abs(vr)))
    return {"T": float(np.max(vt)) / AMP, "R": float(np.abs(vr[i])) / AMP, "t_R": float(t[i]),
            "R_pos": float(np.max(vr)) / AMP, "R_neg": -float(np.min(vr)) / AMP, "tau": tau}


def harmonic(kn):
    k = kn / (OMEGA * Z)
    return {"T": 2.0 * k / math.sqrt(1.0 + 4.0 * k * k), "R": 1.0 / math.sqrt(1.0 + 4.0 * k * k)}


def v_in(t):
    return np.where((t >= 0.0) & (t <= DURATION), AMP * np.sin(OMEGA * t), 0.0)


def chain(kn, h, dt, steps):
    """1D lumped-mass chain of the bar with the run's h, dt and step count (per unit area)."""
    modulus = YOUNG * (1.0 - POISSON) / ((1.0 + POISSON) * (1.0 - 2.0 * POISSON))  # lambda+2mu
    z = math.sqrt(RHO * modulus)  # the viscous ends' rho Cp of the material, as fdemcl's
    n1 = int(round(X_JOINT / h)) + 1
    dx = X_JOINT / (n1 - 1)
    n = 2 * n1
    mass = np.full(n, RHO * dx)
    mass[[0, n1 - 1, n1, n - 1]] *= 0.5
    dt_m = dt / mass
    k = np.full(n - 1, modulus / dx)
    k[n1 - 1] = kn  # the joint spring between the two joint nodes
    ia = int(round(X_A / dx))
    ib = n1 + int(round((X_B - X_JOINT) / dx))
    vin = 2.0 * z * v_in(np.arange(steps) * dt)
    u = np.zeros(n)
    v = np.zeros(n)
    f = np.zeros(n)
    s = np.zeros(n - 1)
    va = np.zeros(steps + 1)
    vb = np.zeros(steps + 1)
    for step in range(steps):
        # f_k from u_k, the dashpots on v_(k-1/2) and the input at t_k, as fdemcl's leapfrog
        np.subtract(u[1:], u[:-1], out=s)
        s *= k
        f[:-1] = s
        f[-1] = 0.0
        f[1:] -= s
        f[0] += vin[step] - z * v[0]
        f[-1] -= z * v[-1]
        f *= dt_m
        v += f
        u += dt * v
        va[step + 1] = v[ia]
        vb[step + 1] = v[ib]
    t = np.arange(steps + 1) * dt
    return measure(t, va, vb)


def check_spec_list():
    """The closed form against SPEC 9's list (4 and 3 decimals)."""
    worst = 0.0
    for kn, te, re_ in zip(KN_SWEEP, SPEC_T, SPEC_R):
        e = exact_td(kn)
        worst = max(worst, abs(e["T"] - te), abs(e["R"] - re_))
        if abs(e["T"] - te) > 6e-5 or abs(e["R"] - re_) > 6e-4:
            sys.exit("exact T, R for kn = %g: %.4f, %.4f; SPEC 9 lists %.4f, %.4f"
                     % (kn, e["T"], e["R"], te, re_))
    return worst


# ---------------------------------------------------------------------------------------------
# tables

def meta_path(study):
    return os.path.join(ROOT, STUDY, "%s_meta.json" % study)


def save_meta(study, fdemcl):
    meta = provenance.run_meta(fdemcl)
    provenance.save_json(meta_path(study), meta)
    return meta


def load_meta(study):
    return provenance.load_json(meta_path(study))


def header(results, meta, what):
    device = next((r["summary"].get("device") for r in results if r["summary"].get("device")),
                  "unknown device")
    lines = []
    if meta:
        lines.append("%s: runs of %s by `%s` (source tree at %s; fdemcl `%s`, %s; load "
                     "average %.2f before the runs, %s after)."
                     % (what, meta["date"].replace("T", " "), meta["command"],
                        meta["revision"], meta["fdemcl"], meta.get("fdemcl_id", "?"),
                        meta["loadavg"][0],
                        "%.2f" % meta["loadavg_after"][0] if "loadavg_after" in meta else "?"))
        cmd = provenance.this_command()
        if cmd != meta["command"]:
            lines[-1] += " Table rebuilt %s by `%s`." % (datetime.date.today().isoformat(), cmd)
    else:
        lines.append("%s: table written %s by `%s` from the results in `%s` (source %s)."
                     % (what, datetime.date.today().isoformat(), provenance.this_command(),
                        STUDY, provenance.revision()))
    lines.append(provenance.machine(device))
    return " ".join(lines)


def rel(a, b):
    return (a - b) / b


def pct(v, digits=2):
    if v is None or not np.isfinite(v):
        return "-"
    return "%+.*f %%" % (digits, 100.0 * v)


def mark(ok):
    return "yes" if ok else "**no**"


def fmt_or_dash(fmt, v):
    return "-" if v is None else fmt % v


def sweep_table(results, meta):
    lines = [header(results, meta, "Transmission sweep (h = %g m, double)" % H_DEFAULT), ""]
    lines.append("Exact = SPEC 9's time-domain peak ratios of the half sine (closed form, "
                 "reproduces SPEC 9's list); harmonic = |T(omega)|, |R(omega)| at 20 Hz; "
                 "1D chain = the lumped-mass chain with the run's h and dt. Errors are against "
                 "the exact values; pass: |T| within %g %% and |R| within %g %%; E pass: "
                 "(E_t + E_r) / E_i within %g %% of 1. Incident window at A: t < %.4f s."
                 % (100 * TOL_T, 100 * TOL_R, 100 * TOL_E, T_SPLIT))
    lines.append("")
    lines.append("| Kn | kn (Pa/m) | T num | T 1D chain | T exact | T harmonic | err T "
                 "| R num | R 1D chain | R exact | R harmonic | err R "
                 "| (E_t+E_r)/E_i | pass | E pass |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    n_pass_t = n_pass_r = n_pass_e = 0
    worst = {"T": (0.0, None), "R": (0.0, None), "E": (0.0, None)}
    for r in results:
        num, ch, ex, hm = r["num"], r["chain"], r["exact"], r["harmonic"]
        if num is None:
            lines.append("| %.3f | %.0e | %s | - | %.4f | %.4f | - | - | - | %.4f | %.4f | - | - "
                         "| **no** | **no** |" % (r["Kn"], r["kn"], r["summary"].get("status"),
                                                  ex["T"], hm["T"], ex["R"], hm["R"]))
            continue
        et, er = rel(num["T"], ex["T"]), rel(num["R"], ex["R"])
        ee = num["energy_ratio"] - 1.0
        ok_t, ok_r, ok_e = abs(et) <= TOL_T, abs(er) <= TOL_R, abs(ee) <= TOL_E
        n_pass_t += ok_t
        n_pass_r += ok_r
        n_pass_e += ok_e
        for key, e in (("T", et), ("R", er), ("E", ee)):
            if abs(e) >= abs(worst[key][0]):
                worst[key] = (e, r["Kn"])
        lines.append("| %.3f | %.0e | %.4f | %s | %.4f | %.4f | %s | %.4f | %s | %.4f | %.4f | %s "
                     "| %.4f | %s | %s |"
                     % (r["Kn"], r["kn"], num["T"], fmt_or_dash("%.4f", ch and ch["T"]),
                        ex["T"], hm["T"], pct(et), num["R"],
                        fmt_or_dash("%.4f", ch and ch["R"]), ex["R"], hm["R"], pct(er),
                        num["energy_ratio"], mark(ok_t and ok_r), mark(ok_e)))
    lines.append("")
    n = len(results)
    lines.append("|T| within %g %%: %d of %d (largest error %s at Kn = %s). |R| within %g %%: "
                 "%d of %d (largest error %s at Kn = %s). Energy within %g %%: %d of %d "
                 "(largest deviation %s at Kn = %s)."
                 % (100 * TOL_T, n_pass_t, n, pct(worst["T"][0]), fmt_or_dash("%.3f", worst["T"][1]),
                    100 * TOL_R, n_pass_r, n, pct(worst["R"][0]), fmt_or_dash("%.3f", worst["R"][1]),
                    100 * TOL_E, n_pass_e, n, pct(worst["E"][0]), fmt_or_dash("%.3f", worst["E"][1])))
    lines.append("")
    lines.append("Errors of the 1D chain against the exact values (the discretisation alone): "
                 + "; ".join("Kn = %.3f: T %s, R %s" % (r["Kn"], pct(rel(r["chain"]["T"], r["exact"]["T"])),
                                                       pct(rel(r["chain"]["R"], r["exact"]["R"])))
                             for r in results if r["chain"]) + ".")
    lines.append("")
    lines.append("The two lobes of the reflected pulse at A over the incident peak (R is the "
                 "larger): the first (+) lobe while the pulse crosses the joint, the second "
                 "(-) lobe, whose exact extreme for Kn >= 0.5 is the corner at the end of the "
                 "half sine.")
    lines.append("")
    lines.append("| Kn | + lobe num | + lobe chain | + lobe exact | err + | - lobe num "
                 "| - lobe chain | - lobe exact | err - |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for r in results:
        num, ch, ex = r["num"], r["chain"], r["exact"]
        if num is None:
            continue
        lines.append("| %.3f | %.4f | %s | %.4f | %s | %.4f | %s | %.4f | %s |"
                     % (r["Kn"], num["R_pos"], fmt_or_dash("%.4f", ch and ch["R_pos"]),
                        ex["R_pos"], pct(rel(num["R_pos"], ex["R_pos"])), num["R_neg"],
                        fmt_or_dash("%.4f", ch and ch["R_neg"]), ex["R_neg"],
                        pct(rel(num["R_neg"], ex["R_neg"]))))
    return "\n".join(lines)


def order(e1, e2, h1, h2):
    if e1 is None or e2 is None or e1 == 0 or e2 == 0:
        return None
    return math.log(abs(e1) / abs(e2)) / math.log(h1 / h2)


def conv_table(results, meta, peer):
    lines = [header(list(results.values()), meta,
                    "Convergence (kn = %.0e Pa/m, Kn = %.3f)" % (KN_CONV, KN_CONV / (OMEGA * Z))),
             ""]
    ex = exact_td(KN_CONV)
    lines.append("Errors against the exact time-domain values T = %.4f, R = %.4f; order = "
                 "log(e1/e2) / log(h1/h2) from the next coarser h (of |err|; a sign change makes "
                 "it meaningless); chain = the 1D lumped-mass chain with the run's h and dt; "
                 "f - d = float minus double. Wall time and element updates per second from "
                 "summary.json (one run each)." % (ex["T"], ex["R"]))
    lines.append("")
    lines.append("| h (m) | precision | triangles | joints | steps | dt (s) | wall time (s) "
                 "| element updates/s | T num | err T | order T | err T chain | R num | err R "
                 "| order R | err R chain | T f - d | R f - d |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for p in PRECISIONS:
        prev = None
        for h in SIZES_CONV:
            r = results[(h, p)]
            s, num, ch = r["summary"], r["num"], r["chain"]
            if num is None:
                lines.append("| %g | %s | %s | - | - | - | - | - | %s | | | | | | | | | |"
                             % (h, p, s.get("triangles", "-"), s.get("status")))
                prev = None
                continue
            et, er = rel(num["T"], ex["T"]), rel(num["R"], ex["R"])
            ot = order(prev[0], et, prev[2], h) if prev else None
            orr = order(prev[1], er, prev[2], h) if prev else None
            dtf = drf = "-"
            if p == "float":
                d = results.get((h, "double"))
                if d and d["num"]:
                    dtf = "%+.1e" % (num["T"] - d["num"]["T"])
                    drf = "%+.1e" % (num["R"] - d["num"]["R"])
            lines.append("| %g | %s | %d | %d | %d | %.3e | %.2f | %.3e | %.4f | %s | %s | %s "
                         "| %.4f | %s | %s | %s | %s | %s |"
                         % (h, p, s["triangles"], s["joints"], s["steps"], s["dt"],
                            s["wall_time"], s["element_updates_per_second"], num["T"], pct(et),
                            fmt_or_dash("%.2f", ot), pct(ch and rel(ch["T"], ex["T"])), num["R"],
                            pct(er), fmt_or_dash("%.2f", orr),
                            pct(ch and rel(ch["R"], ex["R"])), dtf, drf))
            prev = (et, er, h)
    lines.append("")
    lines.extend(peer_table(results, meta, peer))
    d05 = results.get((0.5, "double"))
    if d05 and d05["num"]:
        lines.append("")
        lines.extend(chain_refinement(d05["summary"]["dt"]))
    return "\n".join(lines)


def fdemcl_runs(meta):
    """{(h, precision): the study's record of that run (load, process wall time)}."""
    return {(r["h"], r["precision"]): r for r in (meta or {}).get("runs", [])}


def load_cell(run):
    """'before / after' 1-minute load averages of a run, '-' without a record."""
    if not run or "loadavg_before" not in run:
        return "-"
    return "%.2f / %s" % (run["loadavg_before"][0], "%.2f" % run["loadavg_after"][0]
                          if "loadavg_after" in run else "?")


def peer_table(results, meta, peer):
    """Y-Geo's points beside fdemcl's at each h, with where and when they were measured."""
    if not peer:
        return ["No Y-Geo points: none recorded in `%s/%s` (`--peer DIR` runs Y-Geo after "
                "fdemcl at each h)." % (STUDY, PEER_RECORD)]
    ex = exact_td(KN_CONV)
    m = peer["machine"]
    same = bool(meta) and peer.get("fdemcl_runs_date") == meta.get("date")
    runs = fdemcl_runs(meta) if same else {}
    lines = ["Y-Geo (the open serial C FDEM code, built and run outside the project: `--peer "
             "DIR` calls DIR/run_ygeo.sh, which writes the peer's deck for the bar at mesh size h "
             "and runs DIR/bin/ygeo) beside fdemcl: runs of %s by `%s` (Y-Geo `%s`, %s) on %s, "
             "%s (%d logical CPUs, Linux %s); load average %.2f before the runs, %s after%s. %s"
             % (peer["date"].replace("T", " "), peer["command"], peer["ygeo"], peer["ygeo_id"],
                m["host"], m["cpu"], m["cpus"], m["kernel"], peer["loadavg_before"][0],
                "%.2f" % peer["loadavg_after"][0] if "loadavg_after" in peer else "?",
                "" if peer.get("max_load") is None else
                "; each run, of either code, waited until the 1-minute load average was at "
                "most %g, for at most %g s" % (peer["max_load"], peer["max_wait"]),
                ("The runs alternated, %s, so the two codes were timed back to back under the "
                 "same load." % peer["order"]) if same else
                ("These Y-Geo points are from that earlier session (alternating with the fdemcl "
                 "runs of %s), not from the fdemcl runs above." % peer["fdemcl_runs_date"]))]
    lines.append("")
    lines.append("Y-Geo's deck: the same structured triangles of size h, a joint element on every "
                 "edge (penalty 100 E on the intact ones, kn times the edge length on the "
                 "x = 150 m ones), contact off, absorbing ends with the 2 Z v_in input; dt = %g s "
                 "per m of h (%g us at h = 0.5 m, its stable step, set by the penalty joints), "
                 "to t = %g s (fdemcl: %g s). Its monitors are the x-velocities averaged over the "
                 "triangles holding A and B (fdemcl interpolates at the points); T and R are "
                 "measured by the same function as fdemcl's. Wall time: Y-Geo's process "
                 "(wall.json); fdemcl's step loop (summary.json, the figure's) and its whole "
                 "process (mesh, OpenCL set-up, outputs). Load: the 1-minute load average before "
                 "each run and after it (a second job starting during a run shows only in the "
                 "second). Y-Geo prints the monitor values to 4 digits, so its T and R are "
                 "resolved to about 0.02 %%."
                 % (peer["dt_per_h"], 0.5e6 * peer["dt_per_h"], peer["end_time"], END_TIME))
    lines.append("")
    lines.append("| h (m) | triangles | Y-Geo steps | Y-Geo dt (s) | Y-Geo wall (s) | Y-Geo err T "
                 "| Y-Geo err R | load before / after | " + " | ".join(
                     "fdemcl %s wall loop / process (s) | err T | err R | load before / after" % p
                     for p in PRECISIONS) + " |")
    lines.append("|---|---|---|---|---|---|---|---|" + "---|---|---|---|" * len(PRECISIONS))
    by_h = {r["h"]: r for r in peer["runs"]}
    skipped = {r["h"]: r for r in peer.get("not_run", [])}
    for h in SIZES_CONV:
        cells = ["%g" % h]
        r = by_h.get(h)
        if r:
            num = r.get("num")
            cells += [fmt_or_dash("%d", r.get("triangles")), fmt_or_dash("%d", r.get("steps")),
                      "%.3e" % r["dt"], fmt_or_dash("%.2f", r.get("wall")),
                      pct(num and rel(num["T"], ex["T"])), pct(num and rel(num["R"], ex["R"])),
                      load_cell(r)]
            if not r.get("finished"):
                cells[5] = "did not finish (rc %s)" % r.get("rc")
        elif h in skipped:
            cells += ["-", "-", "%.3e" % peer_dt(h), "not run (about %.0f s predicted)"
                      % skipped[h]["predicted_wall"], "-", "-", "-"]
        else:
            cells += ["-"] * 7
        for p in PRECISIONS:
            f = results.get((h, p))
            num = f and f["num"]
            run = runs.get((h, p))
            cells += ["%s / %s" % (fmt_or_dash("%.2f", f and f["summary"].get("wall_time")),
                                   fmt_or_dash("%.2f", run and run.get("process_wall"))),
                      pct(num and rel(num["T"], ex["T"])), pct(num and rel(num["R"], ex["R"])),
                      load_cell(run)]
        lines.append("| " + " | ".join(cells) + " |")
    if skipped:
        lines.append("")
        lines.append("Y-Geo sizes not run: %s, their wall time predicted from the last Y-Geo run "
                     "(x triangles x steps) over the limit of %g s a run (`--peer-max-wall`)."
                     % (", ".join("h = %g m" % h for h in sorted(skipped, reverse=True)),
                        peer["max_wall"]))
    return lines


CHAIN_KN = [5e8, 1e9, 2e9, 5e9]
CHAIN_H = [0.5, 0.25, 0.125, 0.0625]


def chain_refinement(dt05):
    """err R of the 1D chain alone against exact, for the Kn where R misses at h = 0.5 m."""
    rows = []
    worst_t = 0.0
    for kn in CHAIN_KN:
        ex = exact_td(kn)
        errs = []
        for h in CHAIN_H:
            dt = dt05 * h / 0.5
            c = chain(kn, h, dt, int(math.ceil(END_TIME / dt)))
            errs.append(rel(c["R"], ex["R"]))
            worst_t = max(worst_t, abs(rel(c["T"], ex["T"])))
        c = chain(kn, 0.5, peer_dt(0.5), int(math.ceil(END_TIME / peer_dt(0.5))))
        small_dt = rel(c["R"], ex["R"])
        rows.append("| %.0e | %.3f | %s | %s | %s |"
                     % (kn, kn / (OMEGA * Z), " | ".join(pct(e) for e in errs),
                        fmt_or_dash("%.2f", order(errs[-2], errs[-1], CHAIN_H[-2], CHAIN_H[-1])),
                        pct(small_dt)))
    return (["The 1D chain alone (no fdemcl run; dt = fdemcl's h = 0.5 m step, %.4e s, times "
             "h / 0.5 m, the same Courant number): err R against the exact value, and the "
             "order between the two finest h; |err T| of these chains is at most %.3f %%. "
             "Last column: h = 0.5 m with Y-Geo's step of %g microseconds."
             % (dt05, 100 * worst_t, 1e6 * peer_dt(0.5)), "",
             "| kn (Pa/m) | Kn | " + " | ".join("h = %g" % h for h in CHAIN_H)
             + " | order | h = 0.5, dt = %g us |" % (1e6 * peer_dt(0.5)),
             "|---|---|" + "---|" * len(CHAIN_H) + "---|---|"] + rows)


def stiff_table(results, meta):
    lines = [header(list(results.values()), meta,
                    "Stiff and extreme joints (h = %g m)" % H_DEFAULT), ""]
    lines.append("completed = summary.json status; finite = no NaN or Inf in the monitor "
                 "histories; max(E_k+E_e)/W = the largest energy in the bar over the largest "
                 "work put in through the left end (bounded: at most 1); energy balance = "
                 "summary.json energy_balance_error_relative. err T against the exact value, "
                 "pass within %g %%. At the stiff end R exact is tau times the largest slope of "
                 "the pulse, far below the dispersion ripple that any grid leaves behind the incident "
                 "pulse (the 1D chain has it too), so R num there measures that ripple."
                 % (100 * TOL_T_STIFF))
    lines.append("")
    lines.append("| Kn | kn (Pa/m) | precision | completed | finite | dt (s) | dt limit | steps "
                 "| wall time (s) | T num | T chain | T exact | err T | pass | R num | R chain "
                 "| R exact | max(E_k+E_e)/W | energy balance |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    n_ok = 0
    for kn in KN_STIFF:
        for p in PRECISIONS:
            r = results[(kn, p)]
            s, num, ch, ex = r["summary"], r["num"], r["chain"], r["exact"]
            et = rel(num["T"], ex["T"]) if num else None
            stable = (s.get("status") == "completed" and r["finite"]
                      and r.get("energy_peak_fraction", 2.0) <= 1.0 + 1e-6)
            ok = stable and et is not None and abs(et) <= TOL_T_STIFF
            n_ok += ok
            lines.append("| %.3g | %.0e | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.5g | %s "
                         "| %s | %s | %s | %.4g | %s | %s |"
                         % (r["Kn"], kn, p, s.get("status", "-"), mark(r["finite"]),
                            fmt_or_dash("%.3e", s.get("dt")), s.get("dt_limit", "-"),
                            fmt_or_dash("%d", s.get("steps")),
                            fmt_or_dash("%.2f", s.get("wall_time")),
                            fmt_or_dash("%.5g", num and num["T"]),
                            fmt_or_dash("%.5g", ch and ch["T"]), ex["T"], pct(et), mark(ok),
                            fmt_or_dash("%.4g", num and num["R"]),
                            fmt_or_dash("%.4g", ch and ch["R"]), ex["R"],
                            fmt_or_dash("%.4f", r.get("energy_peak_fraction")),
                            fmt_or_dash("%.2e", s.get("energy_balance_error_relative"))))
    lines.append("")
    lines.append("Stable with |T| within %g %% of exact: %d of %d runs."
                 % (100 * TOL_T_STIFF, n_ok, len(KN_STIFF) * len(PRECISIONS)))
    return "\n".join(lines)


def write_readme(study, text):
    provenance.write_between_markers(CASE_README, *MARKERS[study], text)


# ---------------------------------------------------------------------------------------------
# figures

def pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def curves(kn_lo, kn_hi, n=300):
    kns = np.logspace(math.log10(kn_lo), math.log10(kn_hi), n)
    ex = [exact_td(k, 20001) for k in kns]
    hm = [harmonic(k) for k in kns]
    return (kns / (OMEGA * Z), np.array([e["T"] for e in ex]), np.array([e["R"] for e in ex]),
            np.array([e["T"] for e in hm]), np.array([e["R"] for e in hm]))


def plot_sweep(results):
    plt = pyplot()
    kn_c, te, re_, th, rh = curves(1e7, 2e10)
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    ax.plot(kn_c, te, color="tab:blue", lw=1.5, label="|T| exact (time domain)")
    ax.plot(kn_c, th, color="tab:blue", lw=1.2, ls="--", label="|T| harmonic")
    ax.plot(kn_c, re_, color="tab:red", lw=1.5, label="|R| exact (time domain)")
    ax.plot(kn_c, rh, color="tab:red", lw=1.2, ls="--", label="|R| harmonic")
    ok = [r for r in results if r["num"]]
    ks = [r["Kn"] for r in ok]
    ax.plot(ks, [r["num"]["T"] for r in ok], "o", color="tab:blue", ms=7,
            label="|T| fdemcl (h = %g m, double)" % H_DEFAULT)
    ax.plot(ks, [r["num"]["R"] for r in ok], "s", color="tab:red", ms=7,
            label="|R| fdemcl (h = %g m, double)" % H_DEFAULT)
    ch = [r for r in ok if r["chain"]]
    ax.plot([r["Kn"] for r in ch], [r["chain"]["T"] for r in ch], "x", color="k", ms=6,
            label="1D chain (same h, dt)")
    ax.plot([r["Kn"] for r in ch], [r["chain"]["R"] for r in ch], "x", color="k", ms=6)
    ax.set_xscale("log")
    ax.set_xlabel("Kn = kn / (omega Z)")
    ax.set_ylabel("peak ratio |T|, |R|")
    ax.set_ylim(0.0, 1.05)
    ax.set_xlim(kn_c[0], kn_c[-1])
    ax.set_title("pwave_joint: 20 Hz half-sine P wave across a linear joint")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="center left")
    fig.tight_layout()
    fig.savefig(PNG_SWEEP, dpi=120)
    plt.close(fig)


LABEL_BOX = {"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.7}


def plot_conv(results, peer):
    plt = pyplot()
    ex = exact_td(KN_CONV)
    fig, ax = plt.subplots(figsize=(8.0, 6.4))
    style = {("T", "double"): ("tab:blue", "o", "-"), ("R", "double"): ("tab:red", "s", "-"),
             ("T", "float"): ("tab:cyan", "^", "--"), ("R", "float"): ("tab:orange", "v", "--")}
    floor = 1e-4  # % (errors of exactly 0 on a log axis)
    for (q, p), (c, m, ls) in style.items():
        pts = [(results[(h, p)]["summary"]["wall_time"],
                max(100.0 * abs(rel(results[(h, p)]["num"][q], ex[q])), floor), h)
               for h in SIZES_CONV if results[(h, p)]["num"]]
        if not pts:
            continue
        ax.plot([x for x, _, _ in pts], [y for _, y, _ in pts], color=c, marker=m, ls=ls,
                label="|%s| error, fdemcl %s" % (q, p))
        if p == "double":
            for x, y, h in pts:
                ax.annotate("h = %g" % h, (x, y), textcoords="offset points", xytext=(5, 4),
                            fontsize=7, color=c, bbox=LABEL_BOX)
    ygeo = [r for r in (peer or {}).get("runs", []) if r.get("num") and r.get("wall")]
    for q, m, mfc in (("T", "D", "none"), ("R", "*", "k")):
        pts = [(r["wall"], max(100.0 * abs(rel(r["num"][q], ex[q])), floor), r["h"])
               for r in ygeo]
        if not pts:
            continue
        ax.plot([x for x, _, _ in pts], [y for _, y, _ in pts], color="k", marker=m, mfc=mfc,
                ms=9 if m == "*" else 6, ls=":", lw=1.0,
                label="|%s| error, Y-Geo (serial C, %s)" % (q, peer["date"][:10]))
        for x, y, h in pts:
            ax.annotate("h = %g" % h, (x, y), textcoords="offset points",
                        xytext=(6, -10) if q == "T" else (6, 4), fontsize=7, color="k",
                        bbox=LABEL_BOX)
    ax.axhline(100 * TOL_T, color="tab:blue", lw=0.7, ls=":", label="T tolerance 1 %")
    ax.axhline(100 * TOL_R, color="tab:red", lw=0.7, ls=":", label="R tolerance 2 %")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.margins(x=0.12, y=0.1)  # room for the labels of the outermost points
    ax.set_xlabel("wall time (s): fdemcl's step loop, Y-Geo's whole process")
    ax.set_ylabel("error against the exact time-domain value (%)")
    ax.set_title("pwave_joint, kn = %.0e Pa/m (Kn = %.2f): error against run time"
                 % (KN_CONV, KN_CONV / (OMEGA * Z)))
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3)
    fig.tight_layout()
    fig.savefig(PNG_CONV, dpi=120)
    plt.close(fig)


def plot_stiff(results):
    plt = pyplot()
    kn_c, te, re_, th, rh = curves(3e4, 3e14)
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    ax.plot(kn_c, te, color="tab:blue", lw=1.5, label="|T| exact (time domain)")
    ax.plot(kn_c, th, color="tab:blue", lw=1.2, ls="--", label="|T| harmonic")
    ax.plot(kn_c, re_, color="tab:red", lw=1.5, label="|R| exact (time domain)")
    ax.plot(kn_c, rh, color="tab:red", lw=1.2, ls="--", label="|R| harmonic")
    for p, mt, mr in (("double", "o", "s"), ("float", "^", "v")):
        ok = [results[(kn, p)] for kn in KN_STIFF if results[(kn, p)]["num"]]
        ax.plot([r["Kn"] for r in ok], [r["num"]["T"] for r in ok], mt, color="tab:blue",
                mfc="none" if p == "float" else "tab:blue", ms=7, label="|T| fdemcl, %s" % p)
        ax.plot([r["Kn"] for r in ok], [r["num"]["R"] for r in ok], mr, color="tab:red",
                mfc="none" if p == "float" else "tab:red", ms=7, label="|R| fdemcl, %s" % p)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("Kn = kn / (omega Z)")
    ax.set_ylabel("peak ratio |T|, |R|")
    ax.set_xlim(kn_c[0], kn_c[-1])
    ax.set_ylim(1e-7, 2.0)
    ax.set_title("pwave_joint, stiff and extreme joints (h = %g m)" % H_DEFAULT)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(PNG_STIFF, dpi=120)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# studies

def study_runs(name, configs, args):
    """Runs (unless --no-run) and analyses [(kn, h, precision)] for study `name`."""
    meta = None if args.no_run else save_meta(name, args.fdemcl)
    results = []
    for kn, h, p in configs:
        out = (os.path.join(STUDY, tag(name, kn, h, p)) if args.no_run
               else run_case(args.fdemcl, name, kn, h, p))
        results.append(analyse(out, kn, h, p))
    if meta:
        meta["loadavg_after"] = list(os.getloadavg())
        provenance.save_json(meta_path(name), meta)
    return results, meta if meta else load_meta(name)


def do_sweep(args):
    results, meta = study_runs("sweep", [(kn, H_DEFAULT, "double") for kn in KN_SWEEP], args)
    text = sweep_table(results, meta)
    write_readme("sweep", text)
    plot_sweep(results)
    return text


def timed_run(args, kn, h, precision):
    """run_case with the load average before and after and the process's wall time."""
    waited = wait_quiet(args.max_load, args.max_wait)
    rec = {"h": h, "precision": precision, "dir": os.path.join(STUDY, tag("convergence", kn, h,
                                                                        precision)),
           "started": datetime.datetime.now().isoformat(timespec="seconds"),
           "loadavg_before": list(os.getloadavg()), "waited": waited}
    fdemcl = args.fdemcl
    t0 = time.perf_counter()
    run_case(fdemcl, "convergence", kn, h, precision)
    rec["process_wall"] = time.perf_counter() - t0
    rec["loadavg_after"] = list(os.getloadavg())
    return rec


def new_peer_record(args, meta):
    peer = args.peer
    return {"date": datetime.datetime.now().isoformat(timespec="seconds"),
            "command": provenance.this_command(), "revision": provenance.revision(),
            "peer_dir": peer, "ygeo": os.path.join(peer, "bin", "ygeo"),
            "ygeo_id": provenance.binary_id(os.path.join(peer, "bin", "ygeo")),
            "machine": host_description(), "kn": KN_CONV, "dt_per_h": PEER_DT_PER_H,
            "end_time": args.peer_end_time, "max_wall": args.peer_max_wall,
            "max_load": args.max_load, "max_wait": args.max_wait,
            "fdemcl_runs_date": meta["date"], "order": "for each h: fdemcl " + ", fdemcl ".join(
                PRECISIONS) + ", then Y-Geo", "loadavg_before": list(os.getloadavg()),
            "runs": [], "not_run": []}


def do_convergence(args):
    """fdemcl at each h in both precisions and, with --peer, Y-Geo right after them."""
    meta = None if args.no_run else save_meta("convergence", args.fdemcl)
    peer = new_peer_record(args, meta) if (args.peer and meta) else None
    if meta:
        meta["runs"] = []
    res = {}
    last = None  # (wall, h, triangles) of the last Y-Geo run
    for h in SIZES_CONV:
        for p in PRECISIONS:
            out = os.path.join(STUDY, tag("convergence", KN_CONV, h, p))
            if meta:
                meta["runs"].append(timed_run(args, KN_CONV, h, p))
                provenance.save_json(meta_path("convergence"), meta)
            res[(h, p)] = analyse(out, KN_CONV, h, p)
        if not peer:
            continue
        guess = predicted_peer_wall(last, h, res)
        if guess is not None and guess > args.peer_max_wall:
            print("  (Y-Geo at h = %g m not run: about %.0f s predicted, over --peer-max-wall "
                  "%g s)" % (h, guess, args.peer_max_wall), file=sys.stderr, flush=True)
            peer["not_run"].append({"h": h, "predicted_wall": guess})
        else:
            rec = run_peer(args.peer, h, args.peer_end_time, args)
            rec.update(analyse_peer(rec))
            peer["runs"].append(rec)
            if rec["wall"] is not None and rec.get("triangles"):
                last = (rec["wall"], h, rec["triangles"])
            print("  Y-Geo h = %g m: %s s, %s" % (h, rec["wall"], "finished" if rec["finished"]
                                                  else "did not finish"),
                  file=sys.stderr, flush=True)
        peer["loadavg_after"] = list(os.getloadavg())
        provenance.save_json(peer_record_path(), peer)
    if meta:
        meta["loadavg_after"] = list(os.getloadavg())
        provenance.save_json(meta_path("convergence"), meta)
    else:
        meta = load_meta("convergence")
    if not peer:
        peer = provenance.load_json(peer_record_path())
    text = conv_table(res, meta, peer)
    write_readme("convergence", text)
    plot_conv(res, peer)
    return text


def do_stiff(args):
    configs = [(kn, H_DEFAULT, p) for kn in KN_STIFF for p in PRECISIONS]
    results, meta = study_runs("stiff", configs, args)
    res = {(r["kn"], r["precision"]): r for r in results}
    text = stiff_table(res, meta)
    write_readme("stiff", text)
    plot_stiff(res)
    return text


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study", choices=["sweep", "convergence", "stiff", "all"])
    ap.add_argument("--fdemcl", default=os.path.join(ROOT, "build", "host", "fdemcl"),
                    help="fdemcl binary (default: build/host/fdemcl in the repository)")
    ap.add_argument("--no-run", action="store_true",
                    help="rebuild the tables and figures from the results in %s" % STUDY)
    ap.add_argument("--peer", metavar="DIR",
                    help="convergence: also run Y-Geo (DIR/run_ygeo.sh, DIR/bin/ygeo) after "
                         "fdemcl at each h; without it the last recorded Y-Geo points are drawn")
    ap.add_argument("--peer-max-wall", type=float, default=PEER_MAX_WALL, metavar="S",
                    help="skip the Y-Geo sizes predicted to take longer than S seconds "
                         "(default %g)" % PEER_MAX_WALL)
    ap.add_argument("--max-load", type=float, metavar="L",
                    help="convergence: before each run wait until the 1-minute load average "
                         "is at most L (at most --max-wait s; default: no wait)")
    ap.add_argument("--max-wait", type=float, default=300.0, metavar="S",
                    help="the longest wait for --max-load before a run (default 300 s)")
    ap.add_argument("--peer-end-time", type=float, default=END_TIME, metavar="T",
                    help="Y-Geo's simulated time (default %g s, fdemcl's end time)" % END_TIME)
    args = ap.parse_args()
    args.fdemcl = os.path.abspath(args.fdemcl)  # runs start in the repository root
    if args.peer:
        args.peer = os.path.abspath(args.peer)
        if not os.path.isfile(os.path.join(args.peer, "run_ygeo.sh")):
            sys.exit("--peer %s: no run_ygeo.sh there" % args.peer)
        if args.no_run:
            print("--peer is ignored with --no-run (the recorded Y-Geo points are drawn)",
                  file=sys.stderr)

    worst = check_spec_list()
    print("exact time-domain T, R reproduce SPEC 9's list (largest difference %.1e)" % worst,
          file=sys.stderr)
    studies = {"sweep": do_sweep, "convergence": do_convergence, "stiff": do_stiff}
    names = list(studies) if args.study == "all" else [args.study]
    for name in names:
        print(studies[name](args))
        print()


if __name__ == "__main__":
    main()
