#!/usr/bin/python3
"""A run's phase table (markdown) from its summary.json: device and host seconds per phase, each
phase's share of the time the phases worked, the host phases' total share, and the run's rate.

    /usr/bin/python3 tools/phase_table.py RUN [RUN ...]
"""
import json
import sys
from pathlib import Path


def phase_table(run):
    summary = json.loads((Path(run) / "summary.json").read_text())
    waiting = "waiting for the device"  # the host idle behind the device: not a phase's work
    phases = {k: v for k, v in summary["phase_seconds"].items() if k != waiting}
    total = sum(p["device"] + p["host"] for p in phases.values())
    lines = [f"{run}: {summary['steps']:,} steps to t = {summary['simulated_time']:.4g} s in "
             f"{summary['wall_time']:,.1f} s ({summary['steps_per_second']:.1f} steps/s, "
             f"{summary['element_updates_per_second']:.3g} element updates/s), "
             f"{summary['triangles']:,} triangles, {summary['joints']:,} joints", "",
             "| phase | device s | host s | share |", "|---|---:|---:|---:|"]

    def cell(seconds):
        return f"{seconds:,.1f}" if seconds > 0 else ""

    for name in sorted(phases, key=lambda k: -(phases[k]["device"] + phases[k]["host"])):
        p = phases[name]
        share = (p["device"] + p["host"]) / total if total > 0 else 0.0
        lines.append(f"| {name} | {cell(p['device'])} | {cell(p['host'])} | {100 * share:.1f} % |")
    idle = summary["phase_seconds"].get(waiting, {"host": 0.0})["host"]
    lines.append(f"| {waiting} | | {cell(idle)} | - |")
    host = sum(p["host"] for p in phases.values())
    lines += ["", f"Host phases: {host:,.1f} s, {100 * host / total:.1f} % of the time the phases "
              f"worked ({total:,.1f} s; the device's seconds from profiled steps)."]
    return "\n".join(lines)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    print("\n\n".join(phase_table(run) for run in sys.argv[1:]))
