#!/usr/bin/env python3
"""Where the in-process time of the arm goes, and how the arm behaves at other exchange steps.

    source .venv/bin/activate && source ros2_ws/install/setup.bash
    python benchmarks/arm_inprocess.py parts [--case 1] [--repeats 3]
    python benchmarks/arm_inprocess.py steps [--case 1]

(the headline figures, graph and in-process wall time, are ``make bench-arm``.)

``parts``: ``arm-bench`` (1 s) in one process, CPU time per exchange step of the whole run and
of its parts (path surrogate, the muscles' state update = the backward-Euler solve, the rest
of the muscle kind, everything else), the median of ``--repeats`` runs, one JSON object.

``steps``: the same scenario at exchange steps 0.5, 1, 1.5 and 2 ms (plant, muscles and
spindle stepped alike): whether the run stays finite, the fraction of steps at which the
joint acceleration changes sign (a step-to-step oscillation of the explicit plant-muscle
coupling shows as ≈ 0.2 and more, a smooth run as ≈ 0), the largest joint velocity, and the
joint angles' largest difference from the 0.5 ms run at common sample times; and, at 1 ms,
``arm-passive`` (the skeleton without muscles) and ``arm-bench`` with rigid tendons.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np

import muscle_model.hill_muscles as hill_muscles
import muscle_model.path_surrogate as path_surrogate
from neuromuscular_bringup.benchmark import _machine
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import PLANT, load_scenario

SCENARIO = "arm-bench"


def _timed(owner, name: str, totals: dict, key: str) -> None:
    """Wrap owner.name to add its CPU time to totals[key] (this process only)."""
    inner = getattr(owner, name)

    def wrapper(*args, **kwargs):
        start = time.process_time()
        try:
            return inner(*args, **kwargs)
        finally:
            totals[key] = totals.get(key, 0.0) + time.process_time() - start

    setattr(owner, name, wrapper)


def parts(case: str, repeats: int) -> dict:
    totals: dict[str, float] = {}
    _timed(path_surrogate.PathSurrogate, "lengths_and_moment_arms", totals, "path_surrogate")
    _timed(hill_muscles.HillMuscles, "advance", totals, "state_update")
    _timed(hill_muscles.HillMuscles, "kinematics", totals, "kinematics")
    _timed(hill_muscles.HillMuscles, "forces", totals, "forces")
    s = load_scenario(SCENARIO, case, [f"{PLANT}.duration=1.0"])
    steps = int(round(s.duration / s.step_size))
    runs = []
    for _ in range(repeats):
        totals.clear()
        start = time.process_time()
        run_inprocess(s)
        total = time.process_time() - start
        # kinematics() makes the pending state update first: count it once
        muscles = totals["kinematics"] + totals["forces"]
        runs.append({"total": total, "path_surrogate": totals["path_surrogate"],
                     "state_update": totals["state_update"],
                     "muscles_other": muscles - totals["path_surrogate"] - totals["state_update"],
                     "rest_of_the_loop": total - muscles})
    median = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
    return {"machine": _machine(), "scenario": f"{SCENARIO} case {case}", "steps": steps,
            "load_average": os.getloadavg(),
            "cpu_ms_per_step": {k: round(v / steps * 1e3, 3) for k, v in median.items()},
            "runs_cpu_s": runs}


def _ringing(scenario: str, case: str | None, overrides: list[str]) -> dict:
    """Run and describe: finite?, fraction of acceleration sign changes, max |q̇|."""
    s = load_scenario(scenario, case, overrides)
    with np.errstate(all="ignore"):
        run = run_inprocess(s)
    q, v = run.position, run.joints().velocity
    ok = np.all(np.isfinite(v) & (np.abs(v) < 1e3), axis=1)
    row = {"finite": bool(ok.all())}
    if ok.all():
        dv = np.diff(v, axis=0)
        row["acceleration_sign_changes"] = float(np.mean(np.sign(dv[1:]) * np.sign(dv[:-1]) < 0))
        row["max_joint_velocity_rad_s"] = float(np.abs(v).max())
    else:
        row["diverged_at_s"] = float(np.flatnonzero(~ok)[0] * s.step_size)
    return row, q


def exchange_steps(case: str) -> dict:
    results, reference = {}, None
    for dt in (0.0005, 0.001, 0.0015, 0.002):
        row, q = _ringing(SCENARIO, case, [f"{PLANT}.duration=1.0", f"{PLANT}.step_size={dt}",
                                           f"muscle_model.step_size={dt}",
                                           f"spindle_reflex.step_size={dt}"])
        if reference is None:
            reference = q
        elif row["finite"]:
            every = int(round(dt / 0.0005))
            row["max_angle_difference_from_0.5ms_rad"] = float(np.abs(q - reference[::every]).max())
            row["angle_difference_at_1s_rad"] = float(np.abs(q[-1] - reference[-1]).max())
        results[f"{dt * 1e3:g} ms"] = row
    references = {"arm-passive (no muscles), 1 ms": _ringing("arm-passive", None, [])[0],
                  f"{SCENARIO} rigid tendons, 1 ms": _ringing(SCENARIO, case,
                                                              ["muscle_model.tendon=rigid"])[0]}
    return {"machine": _machine(), "scenario": f"{SCENARIO} case {case}",
            "exchange_steps": results, "references": references}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("what", choices=("parts", "steps"))
    parser.add_argument("--case", default="1")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    result = parts(args.case, args.repeats) if args.what == "parts" else exchange_steps(args.case)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
