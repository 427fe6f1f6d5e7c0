#!/usr/bin/env python3
"""How much sim time a SIGKILL of the recorder loses (issue "Nothing lost, nothing cryptic").

For each ``--at`` sim time and each ``--delays`` wall delay: starts ``scripts/nmloop run
forearm --case 1`` in its own domain, waits until the recorder reports on
/nmloop/recorder_progress that every topic is written up to >= AT, waits DELAY wall seconds
(so that the kills fall at every phase of the flush period), sends SIGKILL to
``bag_recorder``, lets nmloop stop the graph and recover the bag on its own, then reads the
recovered bag (``bag.recovered/``, or ``bag/`` if it was readable) with rosbags. Prints one
JSON object per run:

- ``recorder_progress_s``: the recorder's last progress received (listening until 0.5 s after
  the kill, so nothing it published is missed); it publishes every 50 steps under nmloop
  run, so at the kill it had every topic up to [this, this + 0.05 s),
- ``recovered_until_s``: the recovered bag's sim time up to which every topic has messages,
- ``lost_s`` = recorder_progress_s - recovered_until_s (lower estimate) and
  ``lost_max_s`` = lost_s + 0.05 s (upper estimate),
- ``plant_s``: the plant's last /plant/progress (every 0.25 s) before the kill,
- ``flush_every_s``, ``storage``, the nmloop exit code and whether it named the recorder.

    .venv/bin/python benchmarks/recorder_kill_loss.py --at 0.3 1.0 1.5 --delays 0 0.1 0.2 0.3 0.4

Only the processes this script started are signalled. Needs the project's venv (rclpy).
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
from neuromuscular_bringup.progress import PlantProgress, RecorderProgress  # noqa: E402
from neuromuscular_bringup.recorder_node import RECORDER_PARAMETERS  # noqa: E402

FLUSH_EVERY_S = RECORDER_PARAMETERS["flush_every_s"].default  #: what nmloop run uses

PROGRESS_STEP_S = 0.05  #: 50 steps of 1 ms: the recorder's progress period under nmloop run


def _complete_until(bag: Path) -> float:
    from neuromuscular_bringup.bag_io import open_bag

    contents = open_bag(bag)
    return min(max(s for s, _ in m) for m in contents.raw.values() if m) * 1e-9


def measure(at_s: float, delay_s: float, domain_id: int, storage: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
        plant, recorder = PlantProgress(domain_id), RecorderProgress(domain_id)
        proc = subprocess.Popen([str(NMLOOP), "run", "forearm", "--case", "1", "--out", str(out),
                                 "--no-report", "--quiet", "--domain-id", str(domain_id),
                                 "--storage", storage], cwd=ROOT, env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                start_new_session=True)
        try:
            reached = recorder.wait_until(at_s, 120.0, alive=lambda: proc.poll() is None)
            if not reached:
                raise SystemExit(f"the recorder did not reach t = {at_s} s (nmloop "
                                 f"{proc.poll()})")
            pids = json.loads((out / "processes.json").read_text())
            time.sleep(delay_s)
            os.kill(pids["bag_recorder"], signal.SIGKILL)
            plant_s = plant.latest[2] if plant.latest else None
            time.sleep(0.5)  # what the recorder published before the kill arrives
            progress_s = recorder.latest[2]
            _, err = proc.communicate(timeout=120)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.communicate()
            for listener in (recorder, plant):
                try:
                    listener.close(settle_s=0.0)
                except RuntimeError:  # no message: nothing to report from it
                    pass
        recovered = out / "bag.recovered"
        bag = recovered if recovered.exists() else out / "bag"
        until = _complete_until(bag)
        lost = progress_s - until
        return {"at_s": at_s, "delay_s": delay_s, "storage": storage, "flush_every_s": FLUSH_EVERY_S,
                "recorder_progress_s": round(progress_s, 4), "plant_s": plant_s,
                "recovered_until_s": round(until, 4), "lost_s": round(lost, 4),
                "lost_max_s": round(lost + PROGRESS_STEP_S, 4), "exit_code": proc.returncode,
                "named_recorder": "bag_recorder" in err, "recovered": recovered.exists()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--at", type=float, nargs="+", default=[0.3, 1.0, 1.5],
                        help="sim times (s) the recorder reaches before the kill")
    parser.add_argument("--delays", type=float, nargs="+", default=[0.0, 0.1, 0.2, 0.3, 0.4],
                        help="wall seconds between reaching AT and the kill")
    parser.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    parser.add_argument("--domain-id", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", 77)))
    args = parser.parse_args()
    for at in args.at:
        for delay in args.delays:
            print(json.dumps(measure(at, delay, args.domain_id, args.storage)), flush=True)


if __name__ == "__main__":
    main()
