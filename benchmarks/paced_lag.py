#!/usr/bin/env python3
"""Paced lock-step (issue 9, part 3): how far ``nmloop run forearm --case 1 --pace P`` falls
behind the wall clock.

One command, one run of each: forearm case 1 (2 s of sim, 1 ms exchange step, recorded) as
``scripts/nmloop run`` runs it, unpaced (the graph's own speed) and at each ``--paces`` (default
1.0 and 0.25). For each paced run it reads the plant's lag report (``<out>/pace.json``: lag max,
p99, mean and final, the sim time it first exceeded the warning threshold, the achieved
real-time factor) and whether nmloop printed the "could not keep pace" warning; for every run
the CPU seconds of each node (``NMLOOP_REPORT_CPU=1``: the paced plant sleeps on a timer, so its
CPU must not grow with the wall time) and the machine's CPU busy time over the run from
/proc/stat (what is not the graph's is other work on the machine), with the load average.

    .venv/bin/python benchmarks/paced_lag.py --out benchmarks/results/paced-lag-<date>.json
    make bench-pace                                   # the same

Only processes this script starts (through nmloop) are run; nothing else is signalled.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NMLOOP = ROOT / "scripts" / "nmloop"
sys.path[:0] = [str(p) for p in sorted((ROOT / "ros2_ws" / "src").iterdir()) if p.is_dir()]
from neuromuscular_bringup.benchmark import _machine  # noqa: E402


def _busy_cpu_s() -> float:
    """CPU seconds all cores have been busy since boot (/proc/stat: all but idle and iowait)."""
    fields = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    user, nice, system, idle, iowait, irq, softirq, steal = (fields + [0] * 8)[:8]
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def _node_cpu(logs: Path) -> dict[str, float]:
    """CPU seconds per node process (the ``[name] cpu X s`` line NMLOOP_REPORT_CPU prints)."""
    out = {}
    for log in sorted(logs.glob("*.log")):
        m = re.search(r"^\[(\S+)\] cpu ([\d.]+) s$", log.read_text(errors="replace"), re.M)
        if m:
            out[m.group(1)] = float(m.group(2))
    return out


def _plant_wall(log: Path) -> tuple[int, float]:
    m = re.search(r"run complete: (\d+) steps in ([\d.]+) s wall", log.read_text())
    if not m:
        sys.exit(f"no 'run complete' line in {log}")
    return int(m.group(1)), float(m.group(2))


def measure(pace: float | None, duration: float, domain_id: int) -> dict:
    with tempfile.TemporaryDirectory(prefix="nmloop-pace-") as tmp:
        out = Path(tmp) / "run"
        args = [str(NMLOOP), "run", "forearm", "--case", "1", "--out", str(out), "--no-report",
                "--quiet", "--domain-id", str(domain_id),
                "--set", f"arm_dynamics.duration={duration}"]
        if pace is not None:
            args += ["--pace", repr(pace)]
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", NMLOOP_REPORT_CPU="1")
        load_before, busy_before, start = os.getloadavg(), _busy_cpu_s(), time.monotonic()
        proc = subprocess.run(args, cwd=ROOT, env=env, capture_output=True, text=True)
        busy, wall = _busy_cpu_s() - busy_before, time.monotonic() - start
        if proc.returncode != 0:
            sys.exit(f"nmloop exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}")
        steps, plant_wall = _plant_wall(out / "logs" / "arm_dynamics.log")
        cpu = _node_cpu(out / "logs")
        result = {
            "pace": pace, "steps": steps, "sim_s": duration,
            "plant_wall_s": plant_wall, "real_time_factor": duration / plant_wall,
            "node_cpu_s": cpu, "graph_cpu_s": sum(cpu.values()),
            "nmloop_wall_s": wall, "machine_busy_cpu_s": busy,
            "other_cpu_s": busy - sum(cpu.values()),
            "load_average_before": load_before, "load_average_after": os.getloadavg(),
        }
        if pace is not None:
            report = json.loads((out / "pace.json").read_text())
            warnings = [l for l in proc.stderr.splitlines() if "could not keep pace" in l]
            result.update({"lag": report, "warning": warnings[0] if warnings else None,
                           "lag_over_step_budget": {
                               "max": report["max_lag_s"] / (report["step_size_s"] / pace),
                               "p99": report["p99_lag_s"] / (report["step_size_s"] / pace)}})
        return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--paces", type=float, nargs="+", default=[1.0, 0.25])
    parser.add_argument("--duration", type=float, default=2.0, help="sim s per run (case 1: 2)")
    parser.add_argument("--domain-id", type=int,
                        default=int(os.environ.get("ROS_DOMAIN_ID", "120")))
    parser.add_argument("--out", type=Path, help="write the JSON result here too")
    args = parser.parse_args()
    result = {"what": "forearm case 1 as nmloop run, unpaced and paced (--pace P)",
              "machine": _machine(), "load_average": os.getloadavg(),
              "command": " ".join(sys.argv),
              "unpaced": measure(None, args.duration, args.domain_id),
              "paced": [measure(p, args.duration, args.domain_id) for p in args.paces]}
    result["load_average_after"] = os.getloadavg()
    text = json.dumps(result, indent=2)
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
