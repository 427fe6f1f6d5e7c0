#!/usr/bin/env python3
"""How long ``nmloop run`` takes to stop after one of its nodes is killed (issue 2: < 5 s).

Starts ``scripts/nmloop run forearm --case 1``, waits until the plant reports sim time >=
``--at`` s, sends SIGKILL to ``--node``, and records (wall seconds from the kill) when each
other process of the graph is gone and when ``nmloop`` exits. Prints one JSON object per
repeat. Only the processes this script started are signalled.

    .venv/bin/python benchmarks/stop_after_kill.py --repeats 5 --node spindle_reflex

It waits for the sim time on the plant's /plant/progress topic (neuromuscular_bringup.progress),
so it needs the project's venv (rclpy).
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NMLOOP = ROOT / "scripts" / "nmloop"
sys.path[:0] = [str(ROOT / "ros2_ws" / "src" / p) for p in ("neuromuscular_bringup",
                                                             "neuromuscular_common")]
from neuromuscular_bringup.progress import PlantProgress  # noqa: E402


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _wait_for_sim_time(out: Path, at_s: float, proc: subprocess.Popen,
                       progress: PlantProgress) -> dict[str, int]:
    reached = progress.wait_until(at_s, 60.0, alive=lambda: proc.poll() is None)
    progress.close(settle_s=0.0)
    if proc.poll() is not None:
        sys.exit(f"nmloop exited early ({proc.returncode}): {proc.communicate()[1]}")
    if not reached:
        os.killpg(proc.pid, signal.SIGKILL)
        sys.exit(f"the run did not reach t = {at_s} s within 60 s")
    return json.loads((out / "processes.json").read_text())


def measure(node: str, at_s: float, domain_id: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
        progress = PlantProgress(domain_id)
        proc = subprocess.Popen([str(NMLOOP), "run", "forearm", "--case", "1", "--out", str(out),
                                 "--no-report", "--quiet", "--domain-id", str(domain_id)],
                                cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True)
        pids = _wait_for_sim_time(out, at_s, proc, progress)
        if node not in pids:
            os.killpg(proc.pid, signal.SIGKILL)
            sys.exit(f"--node {node!r} is not a process of the graph: {sorted(pids)}")
        killed_at = time.monotonic()
        os.kill(pids.pop(node), signal.SIGKILL)
        gone: dict[str, float] = {}
        while pids or proc.poll() is None:
            for name, pid in list(pids.items()):
                if not _alive(pid):
                    gone[name] = round(time.monotonic() - killed_at, 3)
                    del pids[name]
            time.sleep(0.005)
        stopped_s = time.monotonic() - killed_at
        err = proc.communicate()[1]
        return {"killed": node, "exit_code": proc.returncode, "stopped_s": round(stopped_s, 3),
                "named": node in err, "processes_gone_s": gone}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--node", default="spindle_reflex", help="process to SIGKILL")
    parser.add_argument("--at", type=float, default=0.5, help="sim time (s) of the kill")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--domain-id", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", 77)))
    args = parser.parse_args()
    for _ in range(args.repeats):
        print(json.dumps(measure(args.node, args.at, args.domain_id)), flush=True)


if __name__ == "__main__":
    main()
