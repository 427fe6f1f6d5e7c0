#!/usr/bin/env python3
"""The marker replays' exchange step by accuracy: at which steps issue 8's acceptance holds.

    source .venv/bin/activate && source ros2_ws/install/setup.bash
    python benchmarks/replay_exchange_step.py [--bags arm26-elbow-flex ...] [--steps 1 2 5 10]
        [--reference 0.5] [--jobs 2] [--set NODE.PARAM=VALUE ...]
        [--out benchmarks/results/replay-exchange-step-<date>.json]
    make bench-replay-xstep     # every bag, 0.5-20 ms, into benchmarks/results/

Every run is the whole replay in process (``run_inprocess`` of mocap-replay-arm26 for
bags/mocap/arm26-elbow-flex, mocap-replay-macaque for the others; the graph equals it bit for
bit at the same step: tests/test_graph_equals_inprocess.py), with ``arm_dynamics.step_size``
= Δt (the CMC's control interval T, the muscles' and the spindles' steps follow it; the plant
sub-steps at ``max_substep`` 1 ms). Per bag and step it reports the acceptance figures of
:func:`replay_inprocess.acceptance_figures` and checks:

* the generated macaque tasks and arm26 (issue 8, "Generated macaque markers", and the CMC
  part of tests/test_arm26_opensim_reference.py): q¹ − q⁰ < 2° RMS per joint, reserves
  < 10 % of the muscle torques (RMS per joint, from step 0), activations in [0.01, 1];
* the pyomeca recording (no reserve bound: the human pose lies outside the macaque's range):
  q¹ − q⁰ < 2° RMS per joint over the first 0.5 s (what tests/test_replay_subject_graph.py
  asserts on the subject-scaled arm), activations in [0.01, 1], the run finite;
* every bag: the largest joint-angle difference from the run at the reference step
  (``--reference``, default 0.5 ms) at the common sample times ≤ 0.02 rad (the rule of
  benchmarks/exchange_step.py). The same difference from the 1 ms run (the replays' step
  before), and the activations' difference from both (max and RMS at the common times), are
  reported, not checked.

``suggested_default_ms``: the largest step that passes, at most half the first failing step
(every smaller step passing).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from replay_inprocess import acceptance_figures  # noqa: E402

from neuromuscular_bringup.benchmark import _machine  # noqa: E402
from neuromuscular_bringup.inprocess import run_inprocess  # noqa: E402
from neuromuscular_bringup.scenarios import PLANT, load_scenario  # noqa: E402
from neuromuscular_common import topics  # noqa: E402

BAGS = ("arm26-elbow-flex", "macaque-centre-out", "macaque-reach-grasp-return", "pyomeca-arm")
STEPS_MS = (0.5, 1.0, 2.0, 4.0, 5.0, 10.0, 20.0)
REFERENCE_MS = 0.5
#: the replays' exchange step before this study, ms (the differences from it are reported)
OLD_MS = 1.0
#: the largest joint-angle difference from the fine run a default may have, rad
FINE_RUN_BOUND_RAD = 0.02
#: pyomeca: the span over which tests/test_replay_subject_graph.py asserts the tracking, s
PYOMECA_TRACKING_SPAN_S = 0.5


def scenario_of(bag: str) -> str:
    return "mocap-replay-arm26" if bag.startswith("arm26") else "mocap-replay-macaque"


def run_one(bag: str, step_ms: float, overrides: tuple[str, ...] = (),
            body: str | None = None) -> dict:
    """One whole replay in process at Δt = ``step_ms`` (on ``body`` instead of the scenario's,
    if given): figures, checks, q¹ for the comparison."""
    t0 = time.perf_counter()
    out: dict = {"bag": bag, "step_ms": step_ms, "scenario": scenario_of(bag)}
    try:
        s = load_scenario(scenario_of(bag),
                          overrides=[*overrides, f"{PLANT}.step_size={step_ms * 1e-3}"],
                          markers_bag=ROOT / "bags" / "mocap" / bag, body=body)
        r = run_inprocess(s)
    except Exception as exc:  # refused or failed (e.g. the static optimization): reported
        out.update(outcome=f"{type(exc).__name__}: {exc}", wall_s=time.perf_counter() - t0)
        return out
    out["wall_s"] = time.perf_counter() - t0
    js = r.joints(topics.JOINT_STATES)
    out["times_s"], out["position"] = js.times_s.tolist(), js.position.tolist()
    out["activation_series"] = r.field(topics.MUSCLE_STATE, "activation").tolist()
    f = acceptance_figures(r)
    out["joints"] = f["joints"].tolist()
    for key in ("tracking_deg", "reserve", "muscle", "ratio", "ratio_from_step_1", "activation"):
        out[key] = [float(v) for v in f[key]]
    finite = bool(np.all(np.isfinite(js.position)) and np.all(np.abs(js.velocity) < 1e3))
    lo, hi = f["activation"]
    failures = [] if finite else ["not finite (|q̇| ≥ 1e3 rad/s or nan)"]
    if not (lo >= 0.01 - 1e-12 and hi <= 1.0 + 1e-12):
        failures.append(f"activations in [{lo:.4f}, {hi:.4f}]")
    if bag == "pyomeca-arm":
        span = acceptance_figures(r, PYOMECA_TRACKING_SPAN_S)["tracking_deg"]
        out["tracking_first_0.5s_deg"] = [float(v) for v in span]
        bad = {j: round(float(e), 3) for j, e in zip(out["joints"], span) if not e < 2.0}
        if bad:
            failures.append(f"q1 - q0 RMS over 0.5 s ≥ 2°: {bad}")
    else:
        bad = {j: round(e, 3) for j, e in zip(out["joints"], out["tracking_deg"]) if not e < 2.0}
        if bad:
            failures.append(f"q1 - q0 RMS ≥ 2°: {bad}")
        bad = {j: round(x, 4) for j, x in zip(out["joints"], out["ratio"]) if not x < 0.10}
        if bad:
            failures.append(f"reserve / muscle RMS ≥ 0.10: {bad}")
    out["outcome"] = "; ".join(failures) or "pass"
    return out


def compare_to(runs: list[dict], fine_ms: float, checked: bool) -> None:
    """Add each run's largest joint-angle and activation differences from the same bag's run
    at ``fine_ms`` (``vs_<fine_ms>ms``), in place; ``checked``: a difference over
    FINE_RUN_BOUND_RAD fails the run."""
    fine = {r["bag"]: r for r in runs if r["step_ms"] == fine_ms and "position" in r}
    for r in runs:
        f = fine.get(r["bag"])
        if f is None or "position" not in r:
            continue
        tf, pf = np.round(np.array(f["times_s"]) * 1e6), np.array(f["position"])
        t, p = np.round(np.array(r["times_s"]) * 1e6), np.array(r["position"])
        common, i, j = np.intersect1d(t, tf, return_indices=True)
        d = np.abs(p[i] - pf[j])
        da = np.array(r["activation_series"])[i] - np.array(f["activation_series"])[j]
        r[f"vs_{fine_ms:g}ms"] = {
            "max_angle_error_rad": float(d.max()),
            "max_angle_error_per_joint_rad": d.max(axis=0).tolist(),
            "activation_difference": {"max": float(np.abs(da).max()),
                                      "rms": float(np.sqrt(np.mean(da ** 2)))}}
        if checked and r["outcome"] == "pass" and not d.max() <= FINE_RUN_BOUND_RAD:
            r["outcome"] = (f"max |q - q({fine_ms:g} ms)| = {d.max():.4f} rad > "
                            f"{FINE_RUN_BOUND_RAD}")


def suggested_default(runs: list[dict]) -> float | None:
    """The largest passing step at most half the first failing one, every smaller step passing."""
    ordered = sorted(runs, key=lambda r: r["step_ms"])
    failing = [r["step_ms"] for r in ordered if r["outcome"] != "pass"]
    limit = failing[0] / 2 if failing else float("inf")
    ok = [r["step_ms"] for r in ordered if r["outcome"] == "pass" and r["step_ms"] <= limit]
    return max(ok) if ok else None


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bags", nargs="+", default=list(BAGS))
    ap.add_argument("--steps", nargs="+", type=float, default=list(STEPS_MS), help="ms")
    ap.add_argument("--reference", type=float, default=REFERENCE_MS, help="ms")
    ap.add_argument("--jobs", type=int, default=1, help="runs in parallel processes")
    ap.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE")
    ap.add_argument("--body", default=None,
                    help="run every bag on this body (e.g. macaque-arm-pyomeca for pyomeca-arm)")
    ap.add_argument("--out", type=Path)
    a = ap.parse_args()
    steps = sorted(set(a.steps) | {a.reference, OLD_MS})
    jobs = [(b, dt, tuple(a.set), a.body) for dt in steps for b in a.bags]
    jobs.sort(key=lambda j: (-(j[0] == "pyomeca-arm"), j[1]))   # the longest first
    load_before = os.getloadavg()
    with ProcessPoolExecutor(max_workers=max(1, a.jobs)) as pool:
        runs = list(pool.map(run_one, *zip(*jobs)))
    compare_to(runs, a.reference, True)
    compare_to(runs, OLD_MS, False)
    result = {"machine": {**_machine(), "nproc": os.cpu_count()}, "commit": _commit(),
              "overrides": a.set, "body": a.body, "reference_ms": a.reference,
              "fine_run_bound_rad": FINE_RUN_BOUND_RAD, "load_average_before": load_before,
              "load_average_after": os.getloadavg(), "jobs": a.jobs, "bags": {}}
    for bag in a.bags:
        mine = sorted((r for r in runs if r["bag"] == bag), key=lambda r: r["step_ms"])
        for r in mine:
            for key in ("times_s", "position", "activation_series"):
                r.pop(key, None)
            ref = r.get(f"vs_{a.reference:g}ms", {})
            err, da = ref.get("max_angle_error_rad"), ref.get("activation_difference", {})
            print(f"{bag:28s} {r['step_ms']:5.1f} ms  wall {r['wall_s']:7.1f} s  "
                  f"|q-q({a.reference:g})| {'-' if err is None else f'{err:.4f}'} rad  "
                  f"track {np.round(r.get('tracking_deg', []), 2).tolist()}°  "
                  f"ratio {np.round(r.get('ratio', []), 3).tolist()}  "
                  f"Δa max {da.get('max', float('nan')):.3f}  {r['outcome']}")
        default = suggested_default(mine)
        print(f"{bag}: suggested default {default} ms")
        result["bags"][bag] = {"runs": mine, "suggested_default_ms": default}
    write_result(a.out, result)


def write_result(path: Path | None, result: dict) -> None:
    """The benchmark's JSON into ``path`` (its directory made), if one was given."""
    if path:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
