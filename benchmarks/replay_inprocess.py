"""In-process replay of a marker bag: wall time and the CMC acceptance figures.

    .venv/bin/python benchmarks/replay_inprocess.py SCENARIO [DURATION_S|bag] [MARKER_BAG]

Prints the load and run wall times, the per-step cost, q¹ − q⁰ RMS per joint (deg; q⁰ the IK
frames interpolated onto the steps), reserve and muscle torque RMS per joint and their ratio,
(also from step 1 on: step 0's start reserve excluded), and the activation range
(benchmarks/README.md, "Replay of a marker bag").
"""
from __future__ import annotations

import sys
import time

import numpy as np

from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import PLANT, load_scenario
from neuromuscular_common import topics


def rms(x: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(np.asarray(x) ** 2, axis=0))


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
    q1, q0 = r.joints(topics.JOINT_STATES), r.joints(topics.REFERENCE_JOINT_STATES)
    q0s = np.column_stack([np.interp(q1.times_s, q0.times_s, q0.position[:, j])
                           for j in range(len(q0.names))])
    res = r.joints(topics.CNS_RESERVE_TORQUES).effort
    mus = r.joints(topics.MUSCLE_JOINT_TORQUES).effort
    a = r.field(topics.MUSCLE_STATE, "activation")
    print(f"{name}: load {load:.2f} s, run {run:.2f} s for {q1.times_s[-1]:.3f} s "
          f"({1e3 * run / len(q1.times_s):.2f} ms per step)")
    print("joints", q1.names)
    print("q1 - q0 RMS (deg)", np.rad2deg(rms(q1.position - q0s)))
    g = {"float_kind": lambda v: f"{v:.2g}"}   # two significant digits: reserves reach 1e-6
    print("reserve RMS (N m)", np.array2string(rms(res), formatter=g),
          "\nmuscle RMS (N m) ", rms(mus))
    print("reserve / muscle ", np.array2string(rms(res) / rms(mus), formatter=g))
    print("  from step 1 on ", np.array2string(rms(res[1:]) / rms(mus[1:]), formatter=g))
    print(f"activations in [{a.min():.4f}, {a.max():.4f}]")


if __name__ == "__main__":
    span = sys.argv[2] if len(sys.argv) > 2 else "bag"
    main(sys.argv[1], None if span == "bag" else float(span),
         sys.argv[3] if len(sys.argv) > 3 else None)
