"""The torso scenarios computed in one process, without DDS (reference for the graph tests).

Same model objects, same order within a step as the lock-step graph (see inprocess.py):
torque laws — CNS(k) → plant outputs(k) → plant step; muscle law — CNS(k), muscle kinematics(k),
spindle reflex(k), muscle forces(k), afferents(k), plant outputs(k), plant step.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from arm_dynamics.plants import build_plant
from cns_controller.controllers import build_controller
from muscle_model.muscles import build_muscles
from spindle_reflex.sensors import RATE_FIELDS, SpinalSensors

from .inprocess import resolved_parameters
from .scenarios import Scenario


@dataclass
class TorsoRun:
    """Arrays over the steps 0..N, time-major. Muscle fields are empty for the torque laws."""

    time: np.ndarray
    position: np.ndarray              # (T, 3) θ, rad
    velocity: np.ndarray              # (T, 3) θ̇, rad/s
    torque: np.ndarray                # (T, 3) body-axes N of step k, N m
    reaction: np.ndarray              # (T, 3) base reaction, N, inertial
    constraint: np.ndarray            # (T, 2) [τ, in_contact]
    lyapunov: np.ndarray | None = None    # (T, 2) [V, V̇]
    muscles: dict[str, np.ndarray] = field(default_factory=dict)  # name -> (T, 6) or (T, 3)


def run_inprocess_torso(s: Scenario) -> TorsoRun:
    p = resolved_parameters(s)
    pp, cp = p["arm_dynamics"], p["cns_controller"]
    plant = build_plant(pp["model"], pp)
    cns = build_controller(cp["model"], cp)
    muscle_law = cp["law"] == "muscles"
    if muscle_law:
        muscles = build_muscles(p["muscle_model"]["model"], p["muscle_model"])
        sensors = SpinalSensors(p["spindle_reflex"])
    dt_ns = int(round(pp["step_size"] * 1e9))
    steps = int(round(pp["duration"] / pp["step_size"]))
    q, qd = np.array(pp["initial_position"]), np.array(pp["initial_velocity"])
    rows: dict[str, list] = {}

    def keep(key, value):
        rows.setdefault(key, []).append(np.array(value, dtype=np.float64, copy=True))

    for k in range(steps + 1):
        t = (k * dt_ns) * 1e-9
        out = cns.step(t, q, qd)
        if muscle_law:
            kin = muscles.kinematics(q, qd)
            c = out.command
            drive = sensors.reflex(kin[:, 2], kin[:, 3], c[:, 2], c[:, 3], c[:, 4])
            mo = muscles.forces(c[:, 0], c[:, 1], drive[:, 3])
            rates = sensors.afferents(mo.fibre_velocity, mo.fibre_length, mo.optimal_length,
                                      mo.activation, mo.force, mo.max_isometric_force)
            torque = mo.joint_torque
            for key, value in (("length", kin[:, 0]), ("stretch", kin[:, 2]), ("force", mo.force),
                               ("spindle_output", drive[:, 0]), ("reflex_drive", drive[:, 3]),
                               ("alpha_drive", c[:, 0]), ("planes", out.planes),
                               ("reference", out.reference[0])):
                keep(key, value)
            for kind in RATE_FIELDS:
                keep(kind, rates[kind])
        else:
            torque = out.torque
            if out.lyapunov is not None:
                keep("lyapunov", out.lyapunov)
        extra = plant.outputs(q, qd, torque)
        for key, value in (("t", t), ("q", q), ("qd", qd), ("tau", torque),
                           ("reaction", extra["reaction"]), ("constraint", extra["constraint"])):
            keep(key, value)
        if k < steps:
            q, qd = plant.step(q, qd, torque, dt_ns * 1e-9)
    arr = {k: np.array(v) for k, v in rows.items()}
    muscle_keys = [k for k in arr if k not in ("t", "q", "qd", "tau", "reaction", "constraint",
                                               "lyapunov")]
    return TorsoRun(arr["t"], arr["q"], arr["qd"], arr["tau"], arr["reaction"], arr["constraint"],
                    arr.get("lyapunov"), {k: arr[k] for k in muscle_keys})
