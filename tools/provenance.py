"""Provenance helpers shared by the study scripts in tools/.

bar_wave_table.py, pwave_joint_study.py and throw_blast_study.py each write a table into a case
README with a header saying where the numbers came from: the command, the source revision, the
fdemcl binary, the device and host CPU, and the load average around the runs. The header is what
lets a reader tell whether two tables are comparable, so the scripts must describe a run the same
way; these functions are the one place that says how.

Plain functions, no state; standard library only (Debian's /usr/bin/python3). The scripts import
this module after putting tools/ on sys.path, so it works whether they are run from the repository
root or through their path from anywhere.
"""

import datetime
import hashlib
import json
import os
import re
import shlex
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cpu_model():
    """The host CPU's model name from /proc/cpuinfo.

    Timings in the tables depend on the host even for the OpenCL CPU device, so the header names
    it; "unknown CPU" where /proc/cpuinfo is missing (not Linux) rather than failing the table.
    """
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def revision():
    """Short git revision of the repository, plus " with local changes" when tracked files differ.

    Untracked files are ignored (results/ and build outputs would always mark the tree dirty);
    "unknown revision" outside a git checkout or without git, so a table can still be written.
    """
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, check=True,
                              capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=ROOT, capture_output=True, text=True).stdout.strip()
        return head + (" with local changes" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown revision"


def this_command():
    """The command line that is running, as a reader could paste it from the repository root.

    The script path is made relative to the repository when it lies inside it, so the header
    reads the same whether the script was started from the root or through an absolute path;
    the interpreter is written as /usr/bin/python3, the one the scripts are meant for. Comparing
    it with the command stored with the runs tells whether a table was rebuilt later.
    """
    script = os.path.abspath(sys.argv[0])
    if script.startswith(ROOT + os.sep):
        script = os.path.relpath(script, ROOT)
    return shlex.join(["/usr/bin/python3", script] + sys.argv[1:])


def binary_id(path):
    """sha256 (12 digits) and modification time of the fdemcl binary at path.

    Runs are often made with a copy of fdemcl outside build/ (so a rebuild cannot change it
    mid-study); the hash identifies which build made the numbers. "unreadable" where it cannot
    be read, since the header should not stop a study.
    """
    try:
        with open(path, "rb") as f:
            digest = hashlib.sha256(f.read()).hexdigest()[:12]
        mtime = datetime.datetime.fromtimestamp(os.path.getmtime(path)).isoformat(
            sep=" ", timespec="seconds")
        return "sha256 %s, file dated %s" % (digest, mtime)
    except OSError:
        return "unreadable"


def run_meta(fdemcl):
    """What to record before a study's runs: date, command, revision, fdemcl and its id, load.

    Taken before the runs (the load average then says whether the machine was busy when the
    timings were taken); the caller adds what it learns afterwards (loadavg_after, failed runs)
    and stores it with save_json, so that --no-run can rebuild the header later.
    """
    return {"date": datetime.datetime.now().isoformat(timespec="seconds"),
            "command": this_command(), "revision": revision(), "fdemcl": fdemcl,
            "fdemcl_id": binary_id(fdemcl), "loadavg": list(os.getloadavg())}


def save_json(path, data):
    """Writes data (a run_meta record) to path as indented JSON, creating its folder."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(data, f, indent=1)


def load_json(path):
    """The record stored at path, or None where it is missing or unreadable.

    None means "no record of the runs": the table header then says when and from what results
    it was written instead of claiming a run date.
    """
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def write_between_markers(path, start, end, text):
    """Replaces what stands between the lines `start` and `end` of `path` (a case README) by
    `text`; exits naming the file when either marker is missing, so a table is never lost."""
    with open(path) as f:
        content = f.read()
    pattern = re.compile(re.escape(start) + r".*?" + re.escape(end), re.S)
    if not pattern.search(content):
        sys.exit("%s: markers %s ... %s not found" % (path, start, end))
    new = pattern.sub(lambda _: start + "\n" + text + "\n" + end, content, count=1)
    with open(path, "w") as f:
        f.write(new)


def machine(device):
    """ "Device: ... Host CPU: ... (N logical CPUs)." for a table header.

    device is the OpenCL device string fdemcl puts in summary.json; the host CPU and its count
    are added because timings on a CPU device depend on both.
    """
    return ("Device: %s. Host CPU: %s (%d logical CPUs)."
            % (device, cpu_model(), os.cpu_count() or 0))


def run_fdemcl(fdemcl, scene, out, options=(), check=False):
    """Runs `fdemcl run scene --quiet --out out options...` from the repository root.

    scene and out are relative to the root (the scripts print and store them so); the command
    goes to stderr first so a long study shows what it is doing. With check, a failed run raises
    CalledProcessError (a table of partial results would mislead); without, the exit status is
    printed and returned, so a study can go on and report the failed runs.
    """
    cmd = [fdemcl, "run", scene, "--quiet", "--out", out] + list(options)
    print("+ " + shlex.join(cmd), file=sys.stderr, flush=True)
    rc = subprocess.run(cmd, cwd=ROOT, check=check).returncode
    if rc != 0:
        print("  (exit status %d)" % rc, file=sys.stderr, flush=True)
    return rc


def scene_id(scene, options):
    """sha256 (12 digits) of what defines a study's run besides the binary: the scene's folder's
    scene and mesh files (.toml, .geo, .msh) and the run's options, so that a run of a scene
    since edited is not taken for a run of the scene as it is now."""
    digest = hashlib.sha256(shlex.join(options).encode())
    folder = os.path.dirname(os.path.join(ROOT, scene))
    for name in sorted(os.listdir(folder)):
        if name.endswith((".toml", ".geo", ".msh")):
            digest.update(name.encode())
            with open(os.path.join(folder, name), "rb") as f:
                digest.update(f.read())
    return digest.hexdigest()[:12]


def study_finished(run_dir, fdemcl, scene, options):
    """True when a study's run in run_dir completed (summary.json) and its study_meta.json names
    this fdemcl binary and this scene and options (scene_id): such a run is not made again."""
    meta = load_json(os.path.join(run_dir, "study_meta.json"))
    summary = load_json(os.path.join(run_dir, "summary.json"))
    return (summary is not None and summary.get("status") == "completed" and meta is not None
            and meta.get("fdemcl_id") == binary_id(fdemcl)
            and meta.get("scene_id") == scene_id(scene, options))


def run_study_case(fdemcl, scene, out, options):
    """One run of a study: run_fdemcl into out (relative to the root), then, if it succeeded,
    its run_meta with the load after it as out/study_meta.json. Returns the exit status."""
    meta = run_meta(fdemcl)
    meta["scene_id"] = scene_id(scene, options)
    rc = run_fdemcl(fdemcl, scene, out, options)
    meta["loadavg_after"] = list(os.getloadavg())
    if rc == 0:  # a refused or failed run leaves the record of the results there, if any
        save_json(os.path.join(ROOT, out, "study_meta.json"), meta)
    return rc
