#!/usr/bin/python3
"""Parameter sweeps of one scene on Dask distributed (issue 15 item 4, DESIGN.md "Sweeps").

A sweep file (TOML) names a base scene and the `--set` values of its members, as a grid (every
combination of the listed values) or as an explicit list; each member runs as

    fdemcl run SCENE --out OUT/members/<member> --quiet --set KEY=VALUE ...

on a Dask cluster: a LocalCluster of one worker per OpenCL device by default (one GPU each, or
one worker for a CPU-only machine, where PoCL already uses every core), `--workers N` of them,
or the workers of a running scheduler (`--scheduler tcp://host:port`, e.g. one that
dask-jobqueue started on a Slurm cluster; docs/sweeps.md). A member is finished when
OUT/members/<member>/summary.json says "completed" (fdemcl moves a run's outputs there only when
it completes), and finished members are never run again; a failed member (non-zero exit, killed,
unstable) is reported with its exit code and the last lines of its log
(OUT/members/<member>.log, fdemcl's stderr) and run again only with --retry. OUT/sweep.csv has
one row per member (its swept values, status, exit code, wall time and the scalar fields of its
summary.json), OUT/sweep_meta.json the expansion and every attempt, and `--plot KEY...` draws
chosen columns against the swept values into OUT/sweep.png.

Exit codes: 0 every member finished, 1 some failed (listed), 2 bad sweep file or arguments.

    /usr/bin/python3 tools/sweep.py SWEEP.toml [--out DIR] [--workers N | --scheduler ADDRESS]
                                    [--retry] [--plot KEY [KEY ...]] [--x PARAM] [--dry-run]
                                    [--fdemcl PATH] [--member-timeout S]

The sweep file format is in docs/sweeps.md; tools/sweeps/two_holes.toml is an example.
"""

import argparse
import csv
import datetime
import itertools
import json
import math
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
import tomllib

TOOLS = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(TOOLS)
LOG_MARK = "== sweep: "            # the lines sweep.py writes into a member's log
NAME_OK = re.compile(r"^[A-Za-z0-9._+=-]+$")
SWEEP_KEYS = {"scene", "out", "set", "unset", "force_dt", "separate_kernels", "short_names"}
TOP_KEYS = {"sweep", "grid", "axis", "member"}
MEMBER_RESERVED = {"name", "unset"}
RECORD_KEYS = ("status", "exit_code", "wall_s", "tail", "attempts")  # of sweep_meta.json


class SweepError(Exception):
    """Bad input: a sweep file or argument that cannot work (exit 2)."""


# ----------------------------------------------------------------------------------------------
# The sweep file


def toml_value(v):
    """v as a TOML value, the text of one --set (fdemcl reads it as TOML, scene.md)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)       # a JSON string is a TOML basic string
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join("%s = %s" % (toml_key(k), toml_value(x)) for k, x in v.items()) + "}"
    if isinstance(v, (datetime.date, datetime.time, datetime.datetime)):
        return v.isoformat()
    raise TypeError("no TOML form for %r" % (v,))


def toml_key(k):
    return k if re.match(r"^[A-Za-z0-9_-]+$", k) else json.dumps(k)


def plain_value(v):
    """v as a table cell and in a member name: numbers and strings as they are, else TOML."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return v
    return toml_value(v)


def name_value(v):
    """v as it reads in a member's name: numbers to 6 digits (2e+08, 0.0001), else as in the
    table; the name's index keeps two members apart whose values round alike."""
    if isinstance(v, float) and math.isfinite(v):
        return "%.6g" % v
    return plain_value(v)


def flatten(table, prefix, where):
    """The dotted keys of a TOML table down to its values: [(key, value)], in file order.

    TOML cannot tell `a.b = 1` from `a = { b = 1 }`, so a table is always keys below it.
    """
    out = []
    for k, v in table.items():
        key = prefix + k if not prefix else prefix + "." + k
        if isinstance(v, dict):
            if not v:
                raise SweepError("%s: %s: expected a value or keys below it, got an empty table"
                                 % (where, key))
            out += flatten(v, key, where)
        else:
            out.append((key, v))
    return out


def expect_str_list(v, where, key):
    if not isinstance(v, list) or not all(isinstance(x, str) and x for x in v):
        raise SweepError("%s: %s: expected a list of scene keys (strings), got %s"
                         % (where, key, toml_value(v) if not isinstance(v, str) else json.dumps(v)))
    return list(v)


def load_sweep(path, out_override=None):
    """The sweep file at `path`, checked and expanded into its members."""
    where = path
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except OSError as e:
        raise SweepError("%s: cannot read the sweep file (%s)" % (where, e.strerror or e))
    except tomllib.TOMLDecodeError as e:
        raise SweepError("%s: not valid TOML: %s" % (where, e))
    for k in doc:
        if k not in TOP_KEYS:
            raise SweepError("%s: %s: unknown table (expected [sweep], [grid], [axis.NAME] or "
                             "[[member]])" % (where, k))
    sw = doc.get("sweep")
    if not isinstance(sw, dict):
        raise SweepError("%s: sweep: expected a [sweep] table with the base scene (scene = "
                         "\"PATH\") and the output folder (out = \"DIR\")" % where)
    for k in sw:
        if k not in SWEEP_KEYS:
            raise SweepError("%s: sweep.%s: unknown key (expected one of %s)"
                             % (where, k, ", ".join(sorted(SWEEP_KEYS))))
    scene = sw.get("scene")
    if not isinstance(scene, str) or not scene:
        raise SweepError("%s: sweep.scene: expected the base scene's path (a string, relative to "
                         "the sweep file)" % where)
    scene = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(path)), scene))
    if not os.path.isfile(scene):
        raise SweepError("%s: sweep.scene: no scene file %s" % (where, scene))
    out = out_override if out_override else sw.get("out")
    if not isinstance(out, str) or not out:
        raise SweepError("%s: sweep.out: expected the output folder (a string, relative to the "
                         "working directory), or --out DIR" % where)
    out = os.path.abspath(out)
    common_set = sw.get("set", {})
    if not isinstance(common_set, dict):
        raise SweepError("%s: sweep.set: expected a table of scene keys and values, e.g. "
                         "set = { \"run.end_time\" = 1e-3 }" % where)
    common_set = flatten(common_set, "", where + ": sweep.set")
    common_unset = expect_str_list(sw.get("unset", []), where, "sweep.unset")
    options = []
    for k, flag in (("force_dt", "--force-dt"), ("separate_kernels", "--separate-kernels")):
        v = sw.get(k, False)
        if not isinstance(v, bool):
            raise SweepError("%s: sweep.%s: expected true or false, got %s"
                             % (where, k, toml_value(v)))
        if v:
            options.append(flag)
    short_names = sw.get("short_names", {})
    if not isinstance(short_names, dict) or not all(
            isinstance(v, str) and NAME_OK.match(v) for v in short_names.values()):
        raise SweepError("%s: sweep.short_names: expected a table of scene key = short name "
                         "(letters, digits, . _ + = -), e.g. { \"borehole.1.detonation_time\" "
                         "= \"delay\" }" % where)

    grid, axes, listed = doc.get("grid"), doc.get("axis"), doc.get("member")
    if listed is not None and (grid is not None or axes is not None):
        raise SweepError("%s: member: expected either a grid ([grid], [axis.NAME]) or a list of "
                         "members ([[member]]), not both" % where)
    if listed is None and grid is None and axes is None:
        raise SweepError("%s: expected a [grid] of scene keys and their lists of values, or "
                         "[[member]] tables of scene keys and values" % where)
    common_keys = {k for k, _ in common_set}
    if listed is not None:
        members, params, short = expand_members(listed, where)
    else:
        members, params, short = expand_grid(grid or {}, axes or {}, where,
                                             {k: v for k, v in short_names.items()})
    for m in members:
        for k, _ in m["sets"]:
            if k in common_keys:
                raise SweepError("%s: %s: swept and also fixed in sweep.set (expected one of the "
                                 "two)" % (where, k))
    return {"file": os.path.abspath(path), "scene": scene, "out": out,
            "set": [[k, toml_value(v)] for k, v in common_set], "unset": common_unset,
            "options": options, "params": params, "short": short, "members": members}


def check_value(v, where, key):
    try:
        toml_value(v)
    except TypeError:
        raise SweepError("%s: %s: expected a TOML value, got %r" % (where, key, v))
    return v


def shortest_suffixes(keys):
    """Per dotted key the shortest dotted suffix that no other key ends with (for names)."""
    out = {}
    for k in keys:
        parts = k.split(".")
        for n in range(1, len(parts) + 1):
            s = ".".join(parts[-n:])
            if not any(o != k and (o == s or o.endswith("." + s)) for o in keys):
                break
        out[k] = s
    return out


def name_part(label, value_text):
    v = re.sub(r"[^A-Za-z0-9._+=-]+", "-", value_text).strip("-")[:40] or "-"
    return "%s=%s" % (re.sub(r"[^A-Za-z0-9._+-]+", "-", label), v)


def member_name(index, width, parts):
    name = "m%0*d" % (width, index)
    if parts:
        name += "_" + "_".join(parts)
    return name[:160]


def expand_grid(grid, axes, where, short_names):
    """Every combination of the grid's values and the axes' labelled sets, last key fastest."""
    if not isinstance(grid, dict):
        raise SweepError("%s: grid: expected a table of scene keys and their lists of values"
                         % where)
    dims = []             # (param, [(value_text, sets, unset)])
    for key, values in flatten(grid, "", where + ": grid"):
        if not isinstance(values, list) or not values:
            raise SweepError("%s: grid.%s: expected a non-empty list of values, e.g. [1.0, 2.0], "
                             "got %s" % (where, key, toml_value(values)))
        for v in values:
            check_value(v, where, "grid." + key)
        if len({toml_value(v) for v in values}) != len(values):
            raise SweepError("%s: grid.%s: expected distinct values, got %s"
                             % (where, key, toml_value(values)))
        dims.append((key, [(plain_value(v), [(key, v)], [], name_value(v)) for v in values]))
    if not isinstance(axes, dict):
        raise SweepError("%s: axis: expected [axis.NAME] tables of label = { key = value, ... }"
                         % where)
    for name, labels in axes.items():
        if not isinstance(labels, dict) or not labels:
            raise SweepError("%s: axis.%s: expected a table of label = { scene key = value, ... } "
                             "(at least one label)" % (where, name))
        choices = []
        for label, table in labels.items():
            w = "axis.%s.%s" % (name, label)
            if not isinstance(table, dict) or not table:
                raise SweepError("%s: %s: expected a table of the scene keys this label sets, e.g. "
                                 "{ \"borehole.0.peak_pressure\" = 2e8 }" % (where, w))
            unset = expect_str_list(table.get("unset", []), where, w + ".unset")
            sets = flatten({k: v for k, v in table.items() if k != "unset"}, "", where + ": " + w)
            if not sets and not unset:
                raise SweepError("%s: %s: expected at least one scene key to set" % (where, w))
            choices.append((label, sets, unset, label))
        dims.append((name, choices))
    if not dims:
        raise SweepError("%s: grid: expected at least one scene key with a list of values"
                         % where)
    names = [d[0] for d in dims]
    if len(set(names)) != len(names):
        raise SweepError("%s: axis: a name used twice (%s)" % (where, ", ".join(names)))
    short = shortest_suffixes(names)
    short.update({k: v for k, v in short_names.items() if k in short})
    combos = list(itertools.product(*[d[1] for d in dims]))
    width = max(3, len(str(len(combos) - 1)))
    members = []
    for i, combo in enumerate(combos):
        params, sets, unset, parts = {}, [], [], []
        for (param, _), (text, s, u, in_name) in zip(dims, combo):
            params[param] = text
            sets += s
            unset += u
            parts.append(name_part(short[param], in_name))
        keys = [k for k, _ in sets]
        dup = {k for k in keys if keys.count(k) > 1}
        if dup:
            raise SweepError("%s: %s: set by more than one grid key or axis (expected each key "
                             "once per member)" % (where, sorted(dup)[0]))
        members.append({"name": member_name(i, width, parts), "index": i, "params": params,
                        "sets": [[k, toml_value(v)] for k, v in sets], "unset": unset})
    return members, names, short


def expand_members(listed, where):
    if not isinstance(listed, list) or not listed:
        raise SweepError("%s: member: expected [[member]] tables of scene keys and values"
                         % where)
    raw = []
    for i, table in enumerate(listed):
        w = "member.%d" % i
        name = table.get("name")
        if name is not None and (not isinstance(name, str) or not NAME_OK.match(name)):
            raise SweepError("%s: %s.name: expected a folder name of letters, digits and . _ + = -"
                             ", got %s" % (where, w, toml_value(name)))
        unset = expect_str_list(table.get("unset", []), where, w + ".unset")
        sets = flatten({k: v for k, v in table.items() if k not in MEMBER_RESERVED}, "",
                       where + ": " + w)
        for k, v in sets:
            check_value(v, where, w + "." + k)
        if not sets and not unset:
            raise SweepError("%s: %s: expected at least one scene key = value (or unset)"
                             % (where, w))
        raw.append((name, sets, unset))
    keys = []
    for _, sets, _ in raw:
        keys += [k for k, _ in sets if k not in keys]
    # the swept parameters: keys whose value is not the same in every member
    params = [k for k in keys
              if len({toml_value(dict(s).get(k)) if k in dict(s) else None
                      for _, s, _ in raw}) > 1 or any(k not in dict(s) for _, s, _ in raw)]
    if any(u for _, _, u in raw):
        params.append("unset")
    short = shortest_suffixes([k for k in params if k != "unset"])
    width = max(3, len(str(len(raw) - 1)))
    members, seen = [], set()
    for i, (name, sets, unset) in enumerate(raw):
        d = dict(sets)
        p = {k: plain_value(d[k]) for k in params if k in d}
        if unset:
            p["unset"] = " ".join(unset)
        if name is None:
            name = member_name(i, width, [name_part(short[k], name_value(d[k])) for k in params
                                          if k in d and k != "unset"])
        if name in seen:
            raise SweepError("%s: member.%d.name: %s names two members (expected names that "
                             "differ)" % (where, i, name))
        seen.add(name)
        members.append({"name": name, "index": i, "params": p,
                        "sets": [[k, toml_value(v)] for k, v in sets], "unset": unset})
    return members, params, short


# ----------------------------------------------------------------------------------------------
# One member, on a worker. Self-contained (imports inside), since a worker of a remote scheduler
# gets the function by value.


def run_member(job):
    """Runs one member's fdemcl to its end; its output goes to the member's log."""
    import ctypes
    import datetime
    import json
    import os
    import signal
    import socket
    import subprocess
    import time

    def completed(path):
        try:
            with open(path) as f:
                return json.load(f).get("status") == "completed"
        except (OSError, ValueError, AttributeError):
            return False

    worker = None
    try:
        from distributed import get_worker
        worker = get_worker().name
    except Exception:  # noqa: BLE001  (not on a worker: a plain call)
        pass
    cmd = list(job["cmd"])
    devices = job.get("devices")
    if devices and worker is not None:
        try:
            cmd += ["--device", str(devices[int(worker) % len(devices)])]
        except (TypeError, ValueError):
            pass
    result = {"name": job["name"], "worker": str(worker), "host": socket.gethostname(),
              "started": datetime.datetime.now().isoformat(timespec="seconds"),
              "started_epoch": time.time(),
              "command": cmd, "exit_code": None, "wall_s": 0.0, "timed_out": False,
              "skipped": False}
    if completed(os.path.join(job["out"], "summary.json")):
        result["skipped"] = True          # finished meanwhile (another sweep process)
        return result

    def die_with_parent():
        # the run gets SIGTERM (checkpoint, "interrupted") when its worker dies (Linux)
        try:
            ctypes.CDLL(None).prctl(1, int(signal.SIGTERM))   # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass

    os.makedirs(os.path.dirname(job["log"]), exist_ok=True)
    with open(job["log"], "a") as log:
        log.write("%sattempt started %s on %s worker %s: %s\n"
                  % (job["mark"], result["started"], result["host"], worker,
                     " ".join(json.dumps(c) if " " in c else c for c in cmd)))
        log.flush()
        start = time.monotonic()
        p = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=log,
                             preexec_fn=die_with_parent)
        try:
            rc = p.wait(timeout=job.get("timeout"))
        except subprocess.TimeoutExpired:
            result["timed_out"] = True
            p.send_signal(signal.SIGTERM)     # checkpoint and stop at the next status read
            try:
                rc = p.wait(timeout=60)
            except subprocess.TimeoutExpired:
                p.kill()
                rc = p.wait()
        result["wall_s"] = time.monotonic() - start
        result["exit_code"] = rc
        log.write("%sattempt ended: exit code %d after %.2f s\n"
                  % (job["mark"], rc, result["wall_s"]))
    return result


# ----------------------------------------------------------------------------------------------
# The members' state on disk


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def member_dir(sweep, name):
    return os.path.join(sweep["out"], "members", name)


def finished(sweep, name):
    s = read_json(os.path.join(member_dir(sweep, name), "summary.json"))
    return isinstance(s, dict) and s.get("status") == "completed"


def log_tail(path, lines=6):
    """The last lines fdemcl wrote in the latest attempt of the log at path."""
    try:
        with open(path, errors="replace") as f:
            text = f.read().splitlines()
    except OSError:
        return []
    last = [i for i, t in enumerate(text) if t.startswith(LOG_MARK + "attempt started")]
    body = text[last[-1] + 1:] if last else text
    body = [t for t in body if t.strip() and not t.startswith(LOG_MARK)]
    return body[-lines:]


def describe_exit(rc, timed_out=False):
    if rc is None:
        return "did not run"
    if timed_out:
        return "timed out (exit %d)" % rc
    if rc < 0:
        try:
            return "killed by %s" % signal.Signals(-rc).name
        except ValueError:
            return "killed by signal %d" % -rc
    return {0: "completed", 1: "run failure", 2: "bad input"}.get(rc, "exit %d" % rc)


def member_command(sweep, member, fdemcl):
    cmd = [fdemcl, "run", sweep["scene"], "--out", member_dir(sweep, member["name"]), "--quiet"]
    for k, v in sweep["set"] + member["sets"]:
        cmd += ["--set", "%s=%s" % (k, v)]
    for k in sweep["unset"] + member["unset"]:
        cmd += ["--unset", k]
    return cmd + sweep["options"]


def identity(sweep, member):
    """What makes a member the same run: scene, fixed and swept edits, options."""
    return {"scene": sweep["scene"], "set": sweep["set"] + member["sets"],
            "unset": sweep["unset"] + member["unset"], "options": sweep["options"]}


def identity_change(was, now):
    """What differs between two identities, as text: "run.end_time 0.001 -> 0.003"."""
    said = []
    if was.get("scene") != now.get("scene"):
        said.append("scene %s -> %s" % (was.get("scene"), now.get("scene")))
    a, b = dict(map(tuple, was.get("set", []))), dict(map(tuple, now.get("set", [])))
    for k in list(a) + [k for k in b if k not in a]:
        if a.get(k) != b.get(k):
            said.append("%s %s -> %s" % (k, a.get(k, "(not set)"), b.get(k, "(not set)")))
    for k in ("unset", "options"):
        if was.get(k) != now.get(k):
            said.append("%s %s -> %s" % (k, " ".join(was.get(k) or []) or "none",
                                         " ".join(now.get(k) or []) or "none"))
    return "; ".join(said) or "recorded differently"


# ----------------------------------------------------------------------------------------------
# The table and the plot


def flatten_summary(d, prefix="", out=None, max_list=4):
    """Scalar fields of summary.json as {"a/b": value}; lists longer than max_list are left out."""
    out = {} if out is None else out
    for k, v in d.items():
        key = prefix + str(k)
        if isinstance(v, dict):
            flatten_summary(v, key + "/", out, max_list)
        elif isinstance(v, list):
            if len(v) <= max_list and all(not isinstance(x, (dict, list)) for x in v):
                for i, x in enumerate(v):
                    out["%s/%d" % (key, i)] = x
        else:
            out[key] = v
    return out


def member_row(sweep, member, record):
    d = member_dir(sweep, member["name"])
    summary = read_json(os.path.join(d, "summary.json"))
    if not (isinstance(summary, dict) and summary.get("status") == "completed"):
        partial = read_json(os.path.join(d + ".partial", "summary.json"))
        # only the latest attempt's: a later run removes what the one before left there
        attempts = record.get("attempts") or [{}]
        started = attempts[-1].get("started_epoch") or 0
        p = os.path.join(d + ".partial", "summary.json")
        summary = partial if isinstance(partial, dict) and os.path.getmtime(p) >= started else None
    row = {"member": member["name"]}
    row["status"] = record.get("status", "not run")
    row["exit_code"] = "" if record.get("exit_code") is None else record["exit_code"]
    row["member_wall_s"] = "" if record.get("wall_s") is None else round(record["wall_s"], 3)
    tail = record.get("tail") or [""]
    said = [t for t in tail if t.startswith("fdemcl:")]   # fdemcl's own message, else the end
    row["error"] = "" if row["status"] == "completed" else (said or tail)[-1]
    for k in sweep["params"]:
        row[k] = member["params"].get(k, "")
    if isinstance(summary, dict):
        for k, v in flatten_summary(summary).items():
            if k in ("status",) or k in row:
                continue
            row[k] = "" if v is None else v
    return row


def write_csv(path, rows):
    columns = []
    for r in rows:
        columns += [k for k in r if k not in columns]
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, restval="")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    os.replace(tmp, path)
    return columns


def as_number(v):
    if isinstance(v, bool):
        return None
    if isinstance(v, (int, float)):
        return float(v)
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def plot(path, sweep, rows, outputs, x, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    params = sweep["params"]
    # a member of a [[member]] list that does not set x has no place on the axis
    done = [r for r in rows if r["status"] == "completed" and r.get(x, "") != ""]
    others = [p for p in params if p != x]
    xs_text = []
    for m in sweep["members"]:
        t = m["params"].get(x, "")
        if t != "" and t not in xs_text:
            xs_text.append(t)
    numeric = all(as_number(t) is not None for t in xs_text)
    position = {t: (as_number(t) if numeric else i) for i, t in enumerate(xs_text)}
    short = dict(shortest_suffixes(params), **sweep["short"])
    n = len(outputs)
    cols = 1 if n < 3 else 2
    nrows = (n + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(6.0 * cols, 3.4 * nrows), squeeze=False)
    groups = {}
    for r in done:
        groups.setdefault(tuple(r.get(o, "") for o in others), []).append(r)
    colours = plt.rcParams["axes.prop_cycle"].by_key().get("color", ["C0"])
    for i, out in enumerate(outputs):
        ax = axes[i // cols][i % cols]
        for j, (g, members) in enumerate(groups.items()):
            pts = sorted((position[r.get(x, "")], as_number(r.get(out))) for r in members
                         if as_number(r.get(out)) is not None)
            if not pts:
                continue
            label = ", ".join("%s = %s" % (short[o], v) for o, v in zip(others, g) if v != "")
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-",
                    color=colours[j % len(colours)], label=label or "base values")
        ax.set_ylabel(out)
        ax.set_xlabel(x)
        if numeric and len(xs_text) > 8:
            pass                          # many values: matplotlib's own ticks read better
        else:
            ax.set_xticks([position[t] for t in xs_text],
                          ["%g" % as_number(t) for t in xs_text] if numeric else xs_text)
        ax.grid(True, alpha=0.3)
        if i == 0 and others:
            ax.legend(fontsize="small")
    for j in range(n, nrows * cols):
        axes[j // cols][j % cols].axis("off")
    import textwrap

    fig.suptitle("\n".join(textwrap.wrap(title, 60 * cols)), fontsize="medium")
    fig.tight_layout()
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)


# ----------------------------------------------------------------------------------------------
# The engine


def find_fdemcl(given):
    for c in ([given] if given else []) + [os.environ.get("FDEMCL"), shutil.which("fdemcl"),
                                          os.path.join(ROOT, "build", "host", "fdemcl")]:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.abspath(c)
    if given:
        raise SweepError("--fdemcl: %s is not an executable file" % given)
    raise SweepError("no fdemcl binary (expected --fdemcl PATH, $FDEMCL, fdemcl on PATH or %s)"
                     % os.path.join(ROOT, "build", "host", "fdemcl"))


def opencl_devices(fdemcl):
    """[(index, is_gpu)] of the devices `fdemcl info` lists (empty when it cannot say)."""
    try:
        text = subprocess.run([fdemcl, "info"], capture_output=True, text=True, timeout=120).stdout
    except (OSError, subprocess.TimeoutExpired):
        return []
    return [(int(m.group(1)), m.group(2) == "GPU")
            for m in re.finditer(r"^\s+(\d+): .*?, (GPU|CPU), \d+ compute units", text, re.M)]


def start_engine(args, fdemcl, pin_devices, members):
    """(client, cluster, devices to pin or None, description), for `members` members to run."""
    import logging

    import dask
    from dask.distributed import Client, LocalCluster

    if args.scheduler:
        try:
            client = Client(args.scheduler, timeout=args.connect_timeout)
        except (OSError, TimeoutError, ValueError) as e:
            raise SweepError("--scheduler: cannot reach a Dask scheduler at %s (%s)"
                             % (args.scheduler, e))
        n = len(client.scheduler_info().get("workers", {}))
        return client, None, None, "scheduler %s (%d workers now)" % (args.scheduler, n)
    devices = opencl_devices(fdemcl)
    gpus = [i for i, g in devices if g]
    wanted = args.workers or max(1, len(gpus))
    n = min(wanted, members)          # no idle workers (a --retry of one member: one)
    pin = gpus if pin_devices and len(gpus) > 1 else None
    # a worker lost with its member fails the member (reported, --retry), not a silent rerun
    dask.config.set({"distributed.scheduler.allowed-failures": 0})
    # the scheduler's and workers' HTTP routes start even without a dashboard, the scheduler's
    # on 0.0.0.0:8787, the workers' on 0.0.0.0: loopback and free ports instead, so that
    # nothing listens beyond this machine and sweeps side by side never meet
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None, worker_dashboard_address="127.0.0.1:0",
                           memory_limit=0, silence_logs=logging.CRITICAL,
                           scheduler_kwargs={"dashboard": False,
                                             "dashboard_address": "127.0.0.1:0"})
    client = Client(cluster)
    if args.workers:
        why = "--workers %d" % args.workers
    elif gpus:
        why = "one per OpenCL GPU, %d" % len(gpus)
    else:
        why = "no OpenCL GPU: one for the CPU device"
    if n < wanted:
        why += ", %d member%s to run" % (members, "" if members == 1 else "s")
    what = "LocalCluster of %d worker%s (%s)" % (n, "" if n == 1 else "s", why)
    if pin:
        what += ", worker i on GPU %s" % ", ".join(map(str, pin))
    return client, cluster, pin, what


# ----------------------------------------------------------------------------------------------


def parse_args(argv):
    p = argparse.ArgumentParser(
        prog="sweep.py", description="Runs the members of a sweep file as fdemcl runs on Dask "
        "distributed (docs/sweeps.md).")
    p.add_argument("sweep", help="sweep file (.toml)")
    p.add_argument("--out", help="output folder instead of the sweep file's sweep.out")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, help="workers of the LocalCluster (default: one per "
                   "OpenCL GPU, one on a CPU-only machine)")
    g.add_argument("--scheduler", help="address of a running Dask scheduler, tcp://host:port")
    p.add_argument("--retry", action="store_true",
                   help="run the members that failed before again (the finished never are)")
    p.add_argument("--plot", nargs="+", metavar="KEY",
                   help="sweep.csv columns to draw against the swept values into sweep.png")
    p.add_argument("--x", help="the swept parameter along the plot's x axis (default the first)")
    p.add_argument("--dry-run", action="store_true", help="print the members and what would run")
    p.add_argument("--fdemcl", help="fdemcl binary (default $FDEMCL, PATH, build/host/fdemcl)")
    p.add_argument("--member-timeout", type=float, metavar="S",
                   help="stop a member after S seconds of wall time (SIGTERM: it checkpoints)")
    p.add_argument("--connect-timeout", type=float, default=30.0, metavar="S",
                   help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        raise SweepError("--workers: expected a whole number >= 1, got %d" % args.workers)
    if args.member_timeout is not None and not args.member_timeout > 0:
        raise SweepError("--member-timeout: expected seconds > 0, got %g" % args.member_timeout)
    return args


def take_lock(out):
    """An exclusive lock on OUT/.sweep.lock (released by the system however sweep.py ends)."""
    import fcntl

    os.makedirs(os.path.join(out, "members"), exist_ok=True)
    f = open(os.path.join(out, ".sweep.lock"), "a")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        raise SweepError("%s: in use by another sweep.py (expected one at a time per output "
                         "folder; its members would meet in the same run folders)" % out)
    return f


def save_meta(path, meta):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(meta, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)


def main(argv):
    args = parse_args(argv)
    sweep = load_sweep(args.sweep, args.out)
    if args.plot:
        params = sweep["params"]
        x = args.x or params[0]
        if x not in params:
            raise SweepError("--x: %s is not a swept parameter (expected one of %s)"
                             % (x, ", ".join(params)))
    fdemcl = find_fdemcl(args.fdemcl)
    out = sweep["out"]
    meta_path = os.path.join(out, "sweep_meta.json")
    old = read_json(meta_path) or {}
    old_members = {m["name"]: m for m in old.get("members", [])} if isinstance(old, dict) else {}

    # the record of each member: carried over from the last invocation when it is the same run
    records = {}
    for m in sweep["members"]:
        rec = old_members.get(m["name"])
        same = rec is not None and rec.get("identity") == identity(sweep, m)
        if rec is not None and not same and finished(sweep, m["name"]):
            raise SweepError(
                "%s: member %s: %s holds a completed run of other settings (%s); expected the "
                "same expansion: use another output folder (--out) or remove that member's folder"
                % (args.sweep, m["name"], member_dir(sweep, m["name"]),
                   identity_change(rec.get("identity") or {}, identity(sweep, m))))
        records[m["name"]] = ({k: rec[k] for k in RECORD_KEYS if k in rec} if same
                              else {"attempts": []})
        records[m["name"]]["identity"] = identity(sweep, m)

    # what runs now: never the finished; the failed only with --retry
    to_run, held = [], []
    for m in sweep["members"]:
        rec = records[m["name"]]
        if finished(sweep, m["name"]):
            if rec.get("status") != "completed":
                rec["status"], rec["exit_code"] = "completed", rec.get("exit_code", 0)
            continue
        failed_before = rec.get("status") not in (None, "completed", "not run")
        if failed_before and not args.retry:
            held.append(m)
        else:
            to_run.append(m)
    names = {m["name"] for m in sweep["members"]}
    stale = sorted(set(old_members) - names)

    retried = sum(1 for m in to_run
                  if records[m["name"]].get("status") not in (None, "completed"))
    print("sweep: %s: %d members: %d finished, %d to run%s%s; base scene %s, into %s"
          % (args.sweep, len(sweep["members"]), len(sweep["members"]) - len(to_run) - len(held),
             len(to_run), " (%d of them failed before: --retry)" % retried if retried else "",
             ", %d failed before and held (no --retry)" % len(held) if held else "",
             sweep["scene"], out), flush=True)
    if stale:
        print("sweep: %d member(s) of an earlier expansion are not in this one and are left as "
              "they are: %s" % (len(stale), ", ".join(stale)))
    if args.dry_run:
        for m in sweep["members"]:
            state = ("finished" if finished(sweep, m["name"]) else
                     "runs" if m in to_run else "failed, not rerun without --retry")
            print("  %s [%s]: %s" % (m["name"], state, shlex.join(member_command(sweep, m,
                                                                                fdemcl))))
        return 0

    meta = {"sweep_file": sweep["file"], "scene": sweep["scene"], "out": out, "fdemcl": fdemcl,
            "created": old.get("created") if isinstance(old, dict) and old.get("created") else
            datetime.datetime.now().isoformat(timespec="seconds"),
            "updated": datetime.datetime.now().isoformat(timespec="seconds"),
            "command": shlex.join([sys.executable, os.path.abspath(sys.argv[0])] + argv),
            "params": sweep["params"], "set": sweep["set"], "unset": sweep["unset"],
            "options": sweep["options"], "engine": None, "members": []}
    try:
        sys.path.insert(0, TOOLS)
        import provenance
        meta["revision"], meta["fdemcl_id"] = provenance.revision(), provenance.binary_id(fdemcl)
    except ImportError:
        pass

    def write_meta():
        meta["members"] = [dict(name=m["name"], index=m["index"], params=m["params"],
                                sets=m["sets"], unset=m["unset"],
                                command=member_command(sweep, m, fdemcl), **records[m["name"]])
                           for m in sweep["members"]]
        os.makedirs(os.path.join(out, "members"), exist_ok=True)
        save_meta(meta_path, meta)

    lock = take_lock(out)              # held to the end: one sweep process per folder
    wall_start = time.monotonic()
    interrupted = False
    ran = 0
    if to_run:
        pin = not any(k == "run.device" for k, _ in sweep["set"] + [kv for m in sweep["members"]
                                                                    for kv in m["sets"]])
        t0 = time.monotonic()
        client, cluster, devices, what = start_engine(args, fdemcl, pin, len(to_run))
        meta["engine"] = what
        print("sweep: engine: %s, %s in %.1f s" % (what, "connected" if args.scheduler else
                                                   "started", time.monotonic() - t0), flush=True)
        write_meta()
        try:
            from dask.distributed import as_completed

            futures = {}
            for m in to_run:
                job = {"name": m["name"], "cmd": member_command(sweep, m, fdemcl),
                       "out": member_dir(sweep, m["name"]),
                       "log": member_dir(sweep, m["name"]) + ".log", "mark": LOG_MARK,
                       "timeout": args.member_timeout, "devices": devices}
                f = client.submit(run_member, job, key="member-%s-%d" % (m["name"], os.getpid()),
                                  pure=False)
                futures[f] = m
            for f in as_completed(list(futures)):
                m = futures[f]
                rec = records[m["name"]]
                try:
                    r = f.result()
                except Exception as e:  # noqa: BLE001  (the worker died or the task broke)
                    r = {"exit_code": None, "wall_s": None, "error": "%s: %s" % (
                        type(e).__name__, e), "worker": None, "host": None, "timed_out": False,
                        "skipped": False, "started": None}
                if r.get("skipped"):
                    continue
                ran += 1
                attempt = {k: r.get(k) for k in ("started", "started_epoch", "host", "worker",
                                                 "exit_code", "wall_s", "timed_out")}
                if finished(sweep, m["name"]) and r.get("exit_code") == 0:
                    status = "completed"
                else:
                    partial = read_json(os.path.join(member_dir(sweep, m["name"]) + ".partial",
                                                     "summary.json"))
                    status = describe_exit(r.get("exit_code"), r.get("timed_out"))
                    if r.get("error"):
                        status = "worker lost"
                    elif (isinstance(partial, dict) and r.get("exit_code") == 1 and
                          partial.get("status") in ("unstable", "interrupted")):
                        status = partial["status"]
                attempt["status"] = status
                rec["attempts"] = rec.get("attempts", []) + [attempt]
                rec.update(status=status, exit_code=r.get("exit_code"), wall_s=r.get("wall_s"))
                rec["tail"] = ([] if status == "completed" else
                               ([r["error"]] if r.get("error") else
                                log_tail(member_dir(sweep, m["name"]) + ".log")))
                print("sweep: [%d/%d] %s: %s%s%s" % (
                    ran, len(to_run), m["name"], status,
                    "" if r.get("exit_code") in (None, 0) else " (exit %d)" % r["exit_code"],
                    "" if r.get("wall_s") is None else " in %.1f s" % r["wall_s"]), flush=True)
                write_meta()
        except KeyboardInterrupt:
            interrupted = True
            print("sweep: interrupted; members still running end with their workers (fdemcl "
                  "gets SIGTERM: it checkpoints and stops), and the unfinished run on the next "
                  "invocation", file=sys.stderr)
        finally:
            t0 = time.monotonic()
            client.close()
            if cluster is not None:
                cluster.close()
            meta["engine_close_s"] = time.monotonic() - t0
    sweep_wall = time.monotonic() - wall_start
    for m in sweep["members"]:     # finished while the sweep was stopping, result not delivered
        if finished(sweep, m["name"]) and records[m["name"]].get("status") != "completed":
            records[m["name"]].update(status="completed", exit_code=0, tail=[])
    meta["wall_s"] = sweep_wall
    write_meta()

    rows = [member_row(sweep, m, records[m["name"]]) for m in sweep["members"]]
    columns = write_csv(os.path.join(out, "sweep.csv"), rows)
    done = sum(1 for r in rows if r["status"] == "completed")
    walls = [records[m["name"]].get("wall_s") or 0 for m in to_run]
    print("sweep: %d of %d members finished; ran %d now in %.1f s of wall time (the members' "
          "own %.1f s); table %s" % (done, len(rows), ran, sweep_wall, sum(walls),
                                     os.path.join(out, "sweep.csv")))
    code = 0
    unrun = [m["name"] for m in sweep["members"] if records[m["name"]].get("status") is None]
    failed = [m for m in sweep["members"]
              if records[m["name"]].get("status") not in (None, "completed")]
    if unrun:
        code = 1
        print("sweep: %d member(s) not run%s; they run on the next invocation: %s"
              % (len(unrun), " (interrupted)" if interrupted else "", ", ".join(unrun)),
              file=sys.stderr)
    if failed:
        code = 1
        print("sweep: %d member(s) failed:" % len(failed), file=sys.stderr)
        for m in failed:
            rec = records[m["name"]]
            when = "" if m in to_run else " (an earlier attempt; not rerun without --retry)"
            print("  %s: %s%s%s; log %s" % (
                m["name"], rec.get("status", "not run"),
                "" if rec.get("exit_code") is None else ", exit code %d" % rec["exit_code"], when,
                member_dir(sweep, m["name"]) + ".log"), file=sys.stderr)
            for line in rec.get("tail") or []:
                print("      " + line, file=sys.stderr)
        if not interrupted:
            print("sweep: run them again with --retry once the cause is fixed", file=sys.stderr)
    if args.plot:
        missing = [k for k in args.plot if k not in columns]
        if missing:
            import difflib

            candidates = [c for c in columns if c not in sweep["params"]]
            close = difflib.get_close_matches(missing[0], candidates, n=6, cutoff=0.4)
            print("sweep.py: error: --plot: %s: no such column in sweep.csv (expected a column "
                  "such as %s; the header of sweep.csv lists all %d)"
                  % (missing[0], ", ".join(close or candidates[:12]), len(columns)),
                  file=sys.stderr)
            return code or 2
        png = os.path.join(out, "sweep.png")
        plot(png, sweep, rows, args.plot, args.x or sweep["params"][0],
             "sweep %s of %s (%d of %d members completed)"
             % (os.path.relpath(sweep["file"]), os.path.relpath(sweep["scene"]), done,
                len(rows)))
        print("sweep: plot %s" % png)
    return code


def stop_on_sigterm(signum, frame):
    raise KeyboardInterrupt          # the same orderly stop as Ctrl-C: workers closed


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, stop_on_sigterm)
    try:
        sys.exit(main(sys.argv[1:]))
    except SweepError as e:
        print("sweep.py: error: %s" % e, file=sys.stderr)
        sys.exit(2)
