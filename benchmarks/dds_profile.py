#!/usr/bin/env python3
"""What the Fast DDS timing profile (neuromuscular_bringup/config/fastdds.xml) saves per graph
run: ``nmloop run forearm --case 1`` over 0.02 s of simulation (start-up, discovery, the
first lock-step exchanges and teardown are nearly all of it), wall seconds of the command,
with Fast DDS 2.14's defaults (an empty profile file) and with the package's profile,
interleaved.

    .venv/bin/python benchmarks/dds_profile.py [--runs 6] [--out benchmarks/results/dds-profile-<date>.json]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_common import REPO, use_source_tree, write_result

PROFILE = REPO / "ros2_ws/src/neuromuscular_bringup/config/fastdds.xml"
EMPTY = '<?xml version="1.0" encoding="UTF-8"?>\n<profiles xmlns="http://www.eprosima.com"></profiles>\n'


def one_run(profile: Path, out: Path) -> float:
    env = {**os.environ, "FASTRTPS_DEFAULT_PROFILES_FILE": str(profile),
           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    t = time.perf_counter()
    subprocess.run([str(REPO / "scripts/nmloop"), "run", "forearm", "--case", "1", "--set",
                    "arm_dynamics.duration=0.02", "--out", str(out), "--no-report"],
                   env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=6)
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    use_source_tree()
    from neuromuscular_bringup.benchmark import _machine
    walls = {"defaults": [], "profile": []}
    load_before = list(os.getloadavg())
    with tempfile.TemporaryDirectory(prefix="nmloop-dds-") as tmp:
        empty = Path(tmp) / "empty.xml"
        empty.write_text(EMPTY)
        for i in range(args.runs):
            for name, prof in (("defaults", empty), ("profile", PROFILE)):
                walls[name].append(one_run(prof, Path(tmp) / f"{name}-{i}"))
    result = {"machine": _machine(), "load_before": load_before,
              "load_after": list(os.getloadavg()), "runs": walls,
              "median_s": {k: statistics.median(v) for k, v in walls.items()},
              "mean_s": {k: statistics.fmean(v) for k, v in walls.items()}}
    print(json.dumps({k: result[k] for k in ("median_s", "mean_s")}, indent=1))
    write_result(result, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
