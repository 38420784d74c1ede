#!/usr/bin/env python3
"""Registers and local memory per kernel on AMD and NVIDIA GPUs, from clang's builds (README
"Portability").

The sources, plans and clang commands are the portability test's (tests/test_portability.cpp,
which takes them from the solver's kernel_source and build_options): this script runs that
test with FDEMCL_PORTABILITY_KEEP and reads its manifests, so nothing here restates a kernel
file, a switch or an option. It rebuilds the nvptx and amdgcn outputs with libclc linked
(Debian package libclc-15, for clang-15): without a builtin library sqrt, sin, ... stay calls
to unknown functions, for which the AMD backend reserves 16 KiB of scratch and PTX holds call
frames, which would read as spills. Then it reads:
  amdgcn (gfx90a): .amdhsa_next_free_vgpr / _sgpr, .amdhsa_private_segment_fixed_size
    (scratch: private arrays or spills in memory), .amdhsa_group_segment_fixed_size (static
    local memory), the "; Occupancy:" comment (waves per SIMD);
  nvptx: the entry's .reg declarations (virtual registers before ptxas allocates them) and
    its __local_depot (private arrays in local memory); with ptxas on PATH also `ptxas -v
    -arch=sm_90`: registers, stack frame and spill bytes on an H100;
  spir64: that it compiles and the bitcode's size (SPIR has no registers).
Each figure is the worst over the plans the test builds (every switch combination the
solver can emit): the largest use, the smallest occupancy, printed as the README's tables. Usage: tools/kernel_resources.py [--build DIR]
"""
import argparse
import collections
import os
import re
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LIBCLC = {"nvptx64-nvidia-nvcl": "/usr/lib/clc/nvptx64--nvidiacl.bc",
          "amdgcn-amd-amdhsa": "/usr/lib/clc/amdgcn--amdhsa.bc"}
PRECISIONS = ("float", "double")  # on a device with fp64, as the README's tables


def manifest(keep, triple):
    """(file, precision, switches, argv) of each build the test ran for a target."""
    rows = []
    for line in (keep / f"{triple}.tsv").read_text().splitlines():
        file, precision, switches, *argv = line.split("\t")
        rows.append((file, precision, switches, argv))
    return rows


def relink(argv, library):
    """The test's command with the builtin library linked; libclc's triple spelling differs
    from clang's (nvptx64-unknown-nvidiacl), which only warns."""
    out = argv[argv.index("-o") + 1]
    linked = str(Path(out).with_suffix(".linked" + Path(out).suffix))
    cmd = argv[:argv.index("-o")] + ["-Wno-linker-warnings", "-Xclang", "-mlink-builtin-bitcode",
                                     "-Xclang", library, "-o", linked]
    r = subprocess.run(cmd, capture_output=True, text=True)
    return (linked, None) if r.returncode == 0 else (out, r.stderr.strip().splitlines()[0])


def amdgcn(path):
    """kernel -> {vgpr, sgpr, scratch, lds, occupancy}"""
    kernels, name = {}, None
    keys = {".amdhsa_next_free_vgpr": "vgpr", ".amdhsa_next_free_sgpr": "sgpr",
            ".amdhsa_private_segment_fixed_size": "scratch",
            ".amdhsa_group_segment_fixed_size": "lds"}
    for line in Path(path).read_text().splitlines():
        w = line.split()
        if len(w) == 2 and w[0] == ".amdhsa_kernel":
            name = w[1]
            kernels[name] = {}
        elif name and len(w) == 2 and w[0] in keys:
            kernels[name][keys[w[0]]] = int(w[1])
        elif name and line.startswith("; Occupancy:"):
            kernels[name]["occupancy"] = int(w[2])
            name = None
    return kernels


def ptx(path):
    """kernel -> {regs, depot}: virtual registers declared and local depot bytes"""
    kernels, name = {}, None
    for line in Path(path).read_text().splitlines():
        m = re.match(r"\s*\.entry\s+(\w+)", line)
        if m:
            name = m.group(1)
            kernels[name] = {"regs": 0, "depot": 0}
        elif name:
            if (m := re.match(r"\s*\.reg\s+\.\w+\s+%\w+<(\d+)>;", line)):
                kernels[name]["regs"] += int(m.group(1))
            elif (m := re.search(r"__local_depot\d+\[(\d+)\]", line)):
                kernels[name]["depot"] = int(m.group(1))
            elif line.startswith("}"):
                name = None
    return kernels


def ptxas(path):
    """kernel -> {sm90_regs, stack, spill}: ptxas -v for an H100 (sm_90)"""
    r = subprocess.run(["ptxas", "-v", "-arch=sm_90", path, "-o", os.devnull],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"ptxas failed on {path}:\n{r.stderr}")
    kernels, name = {}, None
    for line in r.stderr.splitlines():
        if (m := re.search(r"Compiling entry function '(\w+)'", line)):
            name = m.group(1)
            kernels[name] = {}
        elif (m := re.search(r"(\d+) bytes stack frame, (\d+) bytes spill stores", line)):
            kernels[name].update(stack=int(m.group(1)), spill=int(m.group(2)))
        elif (m := re.search(r"Used (\d+) registers", line)):
            kernels[name]["sm90_regs"] = int(m.group(1))
    return kernels


def worst(into, key, values):
    """the largest use, the smallest occupancy"""
    for k, v in values.items():
        pick = min if k == "occupancy" else max
        into[key][k] = pick(into[key].get(k, v), v)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=str(ROOT / "build"), help="the CMake build folder")
    args = ap.parse_args()
    build = Path(args.build)
    keep = build / "kernel-resources"
    test = build / "tests" / "test_portability"
    r = subprocess.run([str(test), "--gtest_filter=Portability/ClangTarget.*"],
                       env=dict(os.environ, FDEMCL_PORTABILITY_KEEP=str(keep)),
                       capture_output=True, text=True)
    if r.returncode != 0 or "SKIPPED" in r.stdout:
        sys.exit(f"{test} did not build every kernel:\n{r.stdout}{r.stderr}")
    have_ptxas = shutil.which("ptxas") is not None

    figures = collections.defaultdict(dict)  # (target, precision, file, kernel) -> figures
    notes = set()
    jobs = []
    for triple in ("nvptx64-nvidia-nvcl", "amdgcn-amd-amdhsa"):
        for file, precision, _, argv in manifest(keep, triple):
            if precision in PRECISIONS:
                jobs.append((triple, file, precision, argv))
    clang = jobs[0][3][0]

    def measure(job):
        triple, file, precision, argv = job
        lib = LIBCLC[triple]
        out, why = relink(argv, lib) if Path(lib).exists() else (argv[-1], f"no {lib}")
        if triple == "amdgcn-amd-amdhsa":
            found = amdgcn(out)
        else:
            found = ptx(out)
            if have_ptxas and why is None:
                for k, v in ptxas(out).items():
                    found.setdefault(k, {}).update(v)
        return job, found, why

    with ThreadPoolExecutor(os.cpu_count()) as pool:
        for (triple, file, precision, _), found, why in pool.map(measure, jobs):
            if why:
                notes.add(f"{triple}: builtins not linked ({why}): calls to them count as "
                          "scratch / call frames")
            for kernel, v in found.items():
                worst(figures, (triple, precision, file, kernel), v)

    spir = collections.defaultdict(int)  # (precision, file) -> largest bitcode bytes
    for file, precision, _, argv in manifest(keep, "spir64"):
        if precision in PRECISIONS:
            spir[precision, file] = max(spir[precision, file], Path(argv[-1]).stat().st_size)

    kernels = sorted({(f, k) for (_, _, f, k) in figures})
    ptxas_cols = " sm_90 registers | sm_90 stack B | sm_90 spill B |" if have_ptxas else ""
    print(f"clang: {clang}; libclc: /usr/lib/clc; ptxas: "
          f"{shutil.which('ptxas') or 'not on PATH (no sm_90 columns)'}")
    for note in sorted(notes):
        print(note)
    for precision in PRECISIONS:
        print(f"\n{precision}:\n")
        print("| file | kernel | gfx90a VGPRs | SGPRs | scratch B | static LDS B | occupancy |"
              f" PTX virtual registers | PTX local depot B |{ptxas_cols}")
        print("|---|---|" + "---:|" * (7 + (3 if have_ptxas else 0)))
        for f, k in kernels:
            a = figures[("amdgcn-amd-amdhsa", precision, f, k)]
            n = figures[("nvptx64-nvidia-nvcl", precision, f, k)]
            row = [f, f"`{k}`", a.get("vgpr"), a.get("sgpr"), a.get("scratch"), a.get("lds"),
                   a.get("occupancy"), n.get("regs"), n.get("depot")]
            if have_ptxas:
                row += [n.get("sm90_regs"), n.get("stack"), n.get("spill")]
            print("| " + " | ".join("-" if v is None else str(v) for v in row) + " |")
    files = sorted({f for (_, f) in spir})
    print("\nspir64 (LLVM bitcode, compiles for every plan; largest bytes, float / double): " +
          ", ".join(f"{f} {spir['float', f]:,} / {spir['double', f]:,}" for f in files))
    def using(what, label):
        found = {}
        for (_, precision, _, k), v in figures.items():
            if v.get(what, 0):
                found.setdefault(k, set()).add(precision)
        listed = ", ".join(f"`{k}` ({' and '.join(sorted(p))})" for k, p in sorted(found.items()))
        print(f"{label}: {listed or 'none'}")

    print("\nprivate arrays or spills in memory, by kernel:")
    using("scratch", "- gfx90a scratch > 0")
    using("depot", "- PTX local depot > 0")
    if have_ptxas:
        using("stack", "- sm_90 stack frame > 0 (after ptxas)")
        using("spill", "- sm_90 register spills")


if __name__ == "__main__":
    main()
