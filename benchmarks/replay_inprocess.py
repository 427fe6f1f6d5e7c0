"""In-process replay of a marker bag: wall time and the CMC acceptance figures.

    .venv/bin/python benchmarks/replay_inprocess.py SCENARIO [DURATION_S|bag] [MARKER_BAG]

Prints the load and run wall times, the per-step cost, q¹ − q⁰ RMS per joint (deg; q⁰ the IK
frames interpolated onto the steps), reserve and muscle torque RMS per joint and their ratio,
(also from step 1 on: step 0's start reserve excluded), and the activation range
(benchmarks/README.md, "Replay of a marker bag"). :func:`acceptance_figures` is the same
figures as numbers (benchmarks/replay_exchange_step.py, replay_stages.py).
"""
from __future__ import annotations

import sys
import time

import numpy as np

from neuromuscular_bringup.inprocess import InProcessRun, run_inprocess
from neuromuscular_bringup.scenarios import PLANT, load_scenario
from neuromuscular_common import topics


def rms(x: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(np.asarray(x) ** 2, axis=0))


def acceptance_figures(r: InProcessRun, until_s: float | None = None) -> dict[str, np.ndarray]:
    """Issue 8's CMC acceptance figures of a replay run, per joint (steps up to ``until_s``,
    None: all): ``tracking_deg`` q¹ − q⁰ RMS (q⁰ the IK frames interpolated onto the steps),
    ``reserve``/``muscle`` torque RMS (N m, every step from step 0; ``ratio`` their ratio,
    ``ratio_from_step_1`` without step 0's start reserve), ``activation`` [min, max]."""
    q1, q0 = r.joints(topics.JOINT_STATES), r.joints(topics.REFERENCE_JOINT_STATES)
    n = len(q1.times_s) if until_s is None else int(np.searchsorted(q1.times_s, until_s + 1e-9))
    q0s = np.column_stack([np.interp(q1.times_s[:n], q0.times_s, q0.position[:, j])
                           for j in range(len(q0.names))])
    res = r.joints(topics.CNS_RESERVE_TORQUES).effort[:n]
    mus = r.joints(topics.MUSCLE_JOINT_TORQUES).effort[:n]
    a = r.field(topics.MUSCLE_STATE, "activation")[:n]
    return {"joints": np.array(q1.names), "tracking_deg": np.rad2deg(rms(q1.position[:n] - q0s)),
            "reserve": rms(res), "muscle": rms(mus), "ratio": rms(res) / rms(mus),
            "ratio_from_step_1": rms(res[1:]) / rms(mus[1:]),
            "activation": np.array([a.min(), a.max()])}


def main(name: str, duration: float | None = None, bag: str | None = None) -> None:
    np.set_printoptions(precision=3, suppress=True, linewidth=200)
    t0 = time.perf_counter()
    s = load_scenario(name, markers_bag=bag)
    load = time.perf_counter() - t0
    if duration is not None:
        s.parameters[PLANT]["duration"] = duration
    t0 = time.perf_counter()
    r = run_inprocess(s)
    run = time.perf_counter() - t0
    f = acceptance_figures(r)
    times = r.joints(topics.JOINT_STATES).times_s
    print(f"{name}: load {load:.2f} s, run {run:.2f} s for {times[-1]:.3f} s "
          f"({1e3 * run / len(times):.2f} ms per step)")
    print("joints", list(f["joints"]))
    print("q1 - q0 RMS (deg)", f["tracking_deg"])
    g = {"float_kind": lambda v: f"{v:.2g}"}   # two significant digits: reserves reach 1e-6
    print("reserve RMS (N m)", np.array2string(f["reserve"], formatter=g),
          "\nmuscle RMS (N m) ", f["muscle"])
    print("reserve / muscle ", np.array2string(f["ratio"], formatter=g))
    print("  from step 1 on ", np.array2string(f["ratio_from_step_1"], formatter=g))
    print(f"activations in [{f['activation'][0]:.4f}, {f['activation'][1]:.4f}]")


if __name__ == "__main__":
    span = sys.argv[2] if len(sys.argv) > 2 else "bag"
    main(sys.argv[1], None if span == "bag" else float(span),
         sys.argv[3] if len(sys.argv) > 3 else None)
