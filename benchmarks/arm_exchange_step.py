#!/usr/bin/env python3
"""The arm scenarios' exchange step by accuracy: which steps keep each scenario's acceptance.

    source .venv/bin/activate && source ros2_ws/install/setup.bash
    python benchmarks/arm_exchange_step.py [--scenarios arm-bench ...] [--steps 1 2 3 4]
        [--out benchmarks/results/arm-exchange-step-<date>.json]

Every run is in process (``run_inprocess``, which the graph equals bit for bit at the same
step), the whole scenario at each exchange step Δt (ms; the plant, the muscles and the spindle
node all take the scenario's ``step_size``). Per scenario and step it reports:

* ``finite``: the run stays finite (|q̇| < 10³ rad/s), else when it diverged;
* ``sign_changes``: the fraction of steps at which a joint acceleration changes sign (a
  step-to-step oscillation of the explicit exchange shows as ≳ 0.2, a smooth run as ≈ 0);
* ``max_angle_error_rad``: the largest joint-angle difference from the same scenario at the
  reference step (``--reference``, 0.25 ms) at the common sample times, and at the end;
* the scenario's own acceptance (tests/test_arm_*.py, at that step):
  - arm-elbow-validation: the plant's shoulder and elbow torques against P 2.20-2.21
    (largest error / peak closed-form torque, acceptance ≤ 1 %);
  - arm-stretch-reflex: every conduction delay a whole number of steps; the biceps' reflex
    force (case 1 − case 2) exactly 0 through t0 + d and ≥ 1 % of F_max within t0 + d + 20 ms
    (first and 1 % times after t0 + d, ms);
  - arm-excitation: the muscles whose l̃M leaves [0.6, 1.4] on the reach, against the
    documented OUTSIDE_BAND of test_macaque_arm.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import os
import time
from pathlib import Path

import numpy as np

from neuromuscular_bringup.benchmark import _machine
from neuromuscular_bringup.inprocess import build_models, run_inprocess
from neuromuscular_bringup.scenarios import PLANT, load_scenario
from neuromuscular_common import topics
from neuromuscular_common.parameters import ParameterError

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {"arm-bench": ("1", "2"), "arm-excitation": ("1",), "arm26-excitation": ("1", "2"),
             "arm-passive": ("1",), "arm-elbow-validation": ("1",),
             "arm-stretch-reflex": ("1",)}
STEPS_MS = (0.5, 1.0, 2.0, 2.5, 4.0, 5.0)


def _run(name: str, case: str, dt: float):
    """(scenario, run or None, why not): None when a model refused the step (ParameterError,
    e.g. a delay that is not a whole number of steps) or non-finite inputs (diverged)."""
    try:
        s = load_scenario(name, case, [f"{PLANT}.step_size={dt}"])
    except ParameterError as exc:
        return None, None, str(exc)
    try:
        with np.errstate(all="ignore"):
            return s, run_inprocess(s), None
    except ParameterError as exc:
        return s, None, str(exc)
    except (ValueError, FloatingPointError, np.linalg.LinAlgError):
        return s, None, "diverged"         # a model refused non-finite inputs


def _motion(s, run, reference, dt: float, ref_dt: float) -> dict:
    if run is None:
        return {"finite": False}
    v = run.joints().velocity
    ok = np.all(np.isfinite(v) & (np.abs(v) < 1e3), axis=1)
    if not ok.all():
        return {"finite": False, "diverged_at_s": float(np.flatnonzero(~ok)[0] * dt)}
    dv = np.diff(v, axis=0)
    row = {"finite": True,
           "sign_changes": float(np.mean(np.sign(dv[1:]) * np.sign(dv[:-1]) < 0))}
    if reference is not None:
        every = int(round(dt / ref_dt))
        q, qr = run.position, reference.position[::every]
        n = min(len(q), len(qr))
        row["max_angle_error_rad"] = float(np.abs(q[:n] - qr[:n]).max())
        row["end_angle_error_rad"] = float(np.abs(q[n - 1] - qr[n - 1]).max())
    return row


def _elbow_validation(s, run) -> dict:
    from arm_dynamics.two_link_closed_form import shoulder_elbow_torques, two_link_from_rigid_body

    js = run.joints()
    plant = build_models(s).plant
    arm = two_link_from_rigid_body(plant.rigid_body, js.position[0], "shoulder_flexion",
                                   "elbow_flexion")
    i, j = js.names.index("shoulder_flexion"), js.names.index("elbow_flexion")
    names = list(plant.prescribed.joint_names)
    acc = np.array([plant.prescribed.at(t)[2] for t in js.times_s])
    tau = shoulder_elbow_torques(
        arm, (js.position[:, i], js.velocity[:, i], acc[:, names.index("shoulder_flexion")]),
        (js.position[:, j], js.velocity[:, j], acc[:, names.index("elbow_flexion")]))
    errors = [float(np.max(np.abs(js.effort[:, k] - want)) / np.max(np.abs(want)))
              for k, want in zip((i, j), tau)]
    return {"torque_error_of_peak": max(errors), "acceptance": max(errors) <= 0.01}


def _stretch_reflex(s, run, dt: float) -> dict:
    sp = s.parameters["spindle_reflex"]
    delays = [sp[k] for k in ("ia_conduction_delay", "ii_conduction_delay",
                              "ib_conduction_delay", "stretch_reflex_central_delay")]
    whole = all(abs(d / dt - round(d / dt)) < 1e-9 for d in delays)
    row = {"delays_whole_steps": whole}
    if not whole:
        return {**row, "acceptance": False}
    _, passive, _ = _run("arm-stretch-reflex", "2", dt)
    muscles = list(sp["stretch_reflex_muscles"])
    names = run.arrays(topics.MUSCLE_STATE).entities
    idx = [names.index(m) for m in muscles]
    force = run.field(topics.MUSCLE_STATE, "force")[:, idx]
    reflex = (force - passive.field(topics.MUSCLE_STATE, "force")[:, idx]).sum(axis=1)
    f_max = run.field(topics.MUSCLE_STATE, "max_isometric_force")[0, idx].sum()
    k0 = int(round(s.parameters[PLANT]["prescribed_start_time"][3] / dt))
    d = int(round((sp["ia_conduction_delay"] + sp["stretch_reflex_central_delay"]) / dt))
    first = int(np.argmax(reflex > 0.0))
    crossing = int(np.argmax(reflex >= 0.01 * f_max))
    row.update(zero_through_delay=bool(np.all(reflex[:k0 + d + 1] == 0.0)),
               first_force_after_delay_ms=(first - k0 - d) * dt * 1e3,
               one_percent_after_delay_ms=(crossing - k0 - d) * dt * 1e3)
    row["acceptance"] = bool(row["zero_through_delay"] and k0 + d < crossing
                             and crossing <= k0 + d + round(0.020 / dt))
    return row


def _reach_band(s, run) -> dict:
    spec = importlib.util.spec_from_file_location(
        "test_macaque_arm", ROOT / "ros2_ws/src/neuromuscular_bringup/test/test_macaque_arm.py")
    documented = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(documented)
    state = run.arrays(topics.MUSCLE_STATE)
    norm = (state.values[:, :, state.fields.index("fibre_length")]
            / state.values[:, :, state.fields.index("optimal_length")])
    outside = sorted(m for i, m in enumerate(state.entities)
                     if norm[:, i].min() < 0.6 or norm[:, i].max() > 1.4)
    return {"outside_band": outside,
            "acceptance": set(outside) <= set(documented.OUTSIDE_BAND)}


def study(names: list[str], steps_ms: list[float], reference_ms: float) -> dict:
    out = {}
    for name in names:
        for case in SCENARIOS[name]:
            ref_s, reference, _ = _run(name, case, reference_ms * 1e-3)
            rows = {}
            for ms in steps_ms:
                dt = ms * 1e-3
                duration = ref_s.parameters[PLANT]["duration"]
                if abs(duration / dt - round(duration / dt)) > 1e-9:
                    continue
                start = time.process_time()
                s, run, why = _run(name, case, dt)
                row = _motion(s, run, reference, dt, reference_ms * 1e-3)
                if why is not None:
                    row["refused"] = why
                row["cpu_s"] = round(time.process_time() - start, 2)
                if row["finite"]:
                    if name == "arm-elbow-validation":
                        row.update(_elbow_validation(s, run))
                    elif name == "arm-stretch-reflex":
                        row.update(_stretch_reflex(s, run, dt))
                    elif name == "arm-excitation":
                        row.update(_reach_band(s, run))
                rows[f"{ms:g} ms"] = row
                print(name, case, f"{ms:g} ms", json.dumps(row), flush=True)
            out[f"{name} case {case}"] = rows
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS), choices=SCENARIOS)
    parser.add_argument("--steps", nargs="+", type=float, default=list(STEPS_MS),
                        help="exchange steps, ms")
    parser.add_argument("--reference", type=float, default=0.25, help="reference step, ms")
    parser.add_argument("--out", help="write the JSON result here too")
    args = parser.parse_args()
    result = {"machine": _machine(), "load_average": os.getloadavg(),
              "reference_step_ms": args.reference,
              "scenarios": study(args.scenarios, args.steps, args.reference)}
    result["load_average_after"] = os.getloadavg()
    text = json.dumps(result, indent=1)
    if args.out:
        Path(args.out).write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
