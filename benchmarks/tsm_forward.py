#!/usr/bin/env python3
"""Issue 17's TSM forward run, ours beside OpenSim 4.6's, in the same run of this script:
``body-excitation`` on the thoracoscapular shoulder (six thorax coordinates locked, every
muscle at excitation 0.2 from the default pose, 0.3 s), wall seconds of

* OpenSim 4.6: ``tools/opensim/tsm_forward_reference.py`` in the side venv (``make
  opensim-env``), its integration alone (Manager, accuracy 1e-4) and with set-up;
* ours in process: ``neuromuscular_bringup.inprocess.run_inprocess`` (the same model objects
  as the graph's nodes, no DDS), set-up and run;
* ours as the graph: ``scripts/nmloop run body-excitation --body tsm-shoulder --no-report``
  (one process per node, lock-step over DDS on loopback, recorded), the command's wall time.

    .venv/bin/python benchmarks/tsm_forward.py [--out benchmarks/results/tsm-forward-<date>.json]

The JSON holds the machine, the date, the load average before and after (the machine may be
shared: read the figures with the load) and the worst joint-angle difference from OpenSim's
run (the acceptance: 3°).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
for _p in sorted((REPO / "ros2_ws/src").iterdir()):
    sys.path.insert(0, str(_p))
from neuromuscular_bringup.benchmark import _machine  # noqa: E402

OPENSIM_PY = REPO / ".venv-opensim/bin/python"
BODY = "tsm-shoulder"


def opensim_run(out: Path) -> dict:
    """OpenSim's forward run (side venv) written to ``out``; its JSON."""
    if not OPENSIM_PY.is_file():
        raise SystemExit(f"benchmarks/tsm_forward.py: {OPENSIM_PY} missing: make opensim-env")
    subprocess.run([str(OPENSIM_PY), str(REPO / "tools/opensim/tsm_forward_reference.py"),
                    str(out)], check=True, stdout=subprocess.DEVNULL)
    return json.loads(out.read_text())


def inprocess_run() -> tuple[float, float, object]:
    """(set-up s, run s, the run) of body-excitation on the TSM in one process."""
    from neuromuscular_bringup.inprocess import run_inprocess
    from neuromuscular_bringup.scenarios import load_scenario
    t0 = time.perf_counter()
    s = load_scenario("body-excitation", body=BODY)
    t1 = time.perf_counter()
    run = run_inprocess(s)
    return t1 - t0, time.perf_counter() - t1, run


def graph_run(tmp: Path) -> float:
    """Wall seconds of ``nmloop run body-excitation --body tsm-shoulder`` (recorded graph)."""
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    t0 = time.perf_counter()
    subprocess.run([str(REPO / "scripts/nmloop"), "run", "body-excitation", "--body", BODY,
                    "--out", str(tmp / "graph"), "--no-report", "--quiet"], check=True, env=env,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def worst_angle_deg(run, ref: dict) -> float:
    from neuromuscular_common import topics
    js = run.joints(topics.JOINT_STATES)
    t_ref, q_ref = np.array(ref["times_s"]), np.array(ref["q"])
    times = np.asarray(js.stamps_ns) * 1e-9
    worst = 0.0
    for j, name in enumerate(js.names):
        if name not in ref["locked"]:
            ours = np.interp(t_ref, times, js.position[:, j])
            k = ref["coordinates"].index(name)
            worst = max(worst, float(np.rad2deg(np.abs(ours - q_ref[:, k]).max())))
    return worst


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    day = datetime.now(timezone.utc).strftime("%Y%m%d")
    ap.add_argument("--out", type=Path, default=REPO / f"benchmarks/results/tsm-forward-{day}.json")
    args = ap.parse_args()
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="nmloop-bench-tsm-") as tmp:
        ref = opensim_run(Path(tmp) / "opensim.json")
        setup_s, run_s, run = inprocess_run()
        graph_s = graph_run(Path(tmp))
    result = {
        "machine": _machine(), "load_before": load_before, "load_after": os.getloadavg(),
        "what": "body-excitation on tsm-shoulder: 6 thorax coordinates locked, 33 muscles at "
                "0.2, 0.3 s from the default pose",
        "opensim": {"version": ref["opensim_version"], "integration_s": ref["wall_s"],
                    "with_setup_s": ref["wall_total_s"], "accuracy": ref["accuracy"]},
        "ours_inprocess": {"setup_s": setup_s, "run_s": run_s},
        "ours_graph": {"command_s": graph_s},
        "worst_angle_difference_deg": worst_angle_deg(run, ref),
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"OpenSim {ref['wall_s']:.2f} s (with set-up {ref['wall_total_s']:.2f} s); ours in "
          f"process {run_s:.2f} s (+ {setup_s:.2f} s set-up), graph {graph_s:.2f} s; worst "
          f"angle difference {result['worst_angle_difference_deg']:.2f}°; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
