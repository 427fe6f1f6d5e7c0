#!/usr/bin/env python3
"""This tree against an earlier commit, on the same machine in one run: in-process costs of
the per-step work a change made faster (issue 19's kernels), the two trees interleaved.

The baseline is checked out with ``git worktree`` into a temporary directory and imported
from its source tree (as the unit tests import this one: no colcon build needed); each
measurement is a fresh process (so a kernel's one-off load of Numba is outside the timed
part: every case calls its model once before timing it).

    .venv/bin/python benchmarks/commit_ab.py [--baseline 29c6d7c] [--repeats 3] \\
        [--out benchmarks/results/commit-ab-<date>.json]

Cases (per call or per step, median of ``--repeats`` processes per tree):

* ``tsm_step``: one 1 ms step of ``body-excitation`` on the thoracoscapular shoulder
  (33 Millard MTUs, exact wrapped paths: spiral cylinders, constrained ellipsoids), s;
* ``millard_curves``: the four Millard 2012 curves of an MTU at 39 points
  (``quintic_bezier.values_and_derivatives``), µs;
* ``macaque_step``: one 1 ms step of ``arm-excitation`` on the macaque arm (39 MTUs), ms.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_common import REPO, source_packages, use_source_tree, write_result

BASELINE = "29c6d7c"      # the last commit before issue 19's kernels

CASES = {
    "tsm_step": ("s", """
import time
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
run_inprocess(load_scenario("body-excitation", body="tsm-shoulder",
                            overrides=["arm_dynamics.duration=0.002"]))
s = load_scenario("body-excitation", body="tsm-shoulder", overrides=["arm_dynamics.duration=0.02"])
t = time.perf_counter(); run_inprocess(s); print((time.perf_counter() - t) / 21)
"""),
    "millard_curves": ("us", """
import time, numpy as np
from muscle_model import millard2012_curves as mc, quintic_bezier as qb
cs = mc.default_curves(); four = [cs[k] for k in list(cs)[:4]]
xs = [np.random.default_rng(k).uniform(0.5, 1.5, 39) for k in range(4)]
qb.values_and_derivatives(four, xs)
t = time.perf_counter()
for _ in range(2000):
    qb.values_and_derivatives(four, xs)
print((time.perf_counter() - t) / 2000 * 1e6)
"""),
    "macaque_step": ("ms", """
import time
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
run_inprocess(load_scenario("arm-excitation", overrides=["arm_dynamics.duration=0.002"]))
s = load_scenario("arm-excitation", overrides=["arm_dynamics.duration=0.2"])
steps = round(0.2 / s.step_size) + 1
t = time.perf_counter(); run_inprocess(s); print((time.perf_counter() - t) / steps * 1e3)
"""),
}


def measure(tree: Path, code: str) -> float:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(source_packages(tree)),
           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    out = subprocess.run([sys.executable, "-c", code], cwd=tree, env=env, check=True,
                         capture_output=True, text=True, timeout=1800).stdout
    return float(out.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--baseline", default=BASELINE, help="the commit to compare with")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES))
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    use_source_tree()
    from neuromuscular_bringup.benchmark import _machine
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, check=True,
                          capture_output=True, text=True).stdout.strip()
    result = {"machine": _machine(), "load_before": list(os.getloadavg()), "head": head,
              "baseline": args.baseline, "repeats": args.repeats, "cases": {}}
    with tempfile.TemporaryDirectory(prefix="nmloop-ab-") as tmp:
        base = Path(tmp) / "baseline"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(base), args.baseline],
                       cwd=REPO, check=True)
        try:
            for name in args.cases:
                unit, code = CASES[name]
                runs = {"head": [], "baseline": []}
                for _ in range(args.repeats):          # interleaved: the load hits both
                    runs["head"].append(measure(REPO, code))
                    runs["baseline"].append(measure(base, code))
                med = {k: statistics.median(v) for k, v in runs.items()}
                result["cases"][name] = {"unit": unit, "runs": runs, "median": med,
                                         "speedup": med["baseline"] / med["head"]}
                print(f"{name:15s} baseline {med['baseline']:10.4g} {unit}   head "
                      f"{med['head']:10.4g} {unit}   x{med['baseline'] / med['head']:.2f}")
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(base)], cwd=REPO,
                           check=False)
    result["load_after"] = list(os.getloadavg())
    write_result(result, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
