"""The same scenario computed in one process, without DDS (reference and benchmark).

It calls exactly the model objects the nodes call, in the order the lock-step graph
computes them within a step, so a graph run and an in-process run of one scenario give the
same numbers (the integration tests check it to the last bit). Every parameter goes through
the same tables and checks as the nodes' ROS parameters.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from afferent_mapper.segments import MAPPER_PARAMETERS, SegmentMap
from arm_dynamics.plants import build_plant, plant_node_parameters
from cns_controller.controllers import build_controller, cns_node_parameters
from muscle_model.muscles import build_muscles, muscle_node_parameters
from neuromuscular_common.parameters import Param, resolve
from spindle_reflex.sensors import RATE_FIELDS, SENSOR_PARAMETERS, SpinalSensors

from .scenarios import Scenario


def node_parameter_table(node: str, values: dict[str, Any]) -> dict[str, Param]:
    """The full parameter table of a graph node given its (model) parameter values."""
    if node == "arm_dynamics":
        return plant_node_parameters(values.get("model", "forearm"))
    if node == "muscle_model":
        return muscle_node_parameters(values.get("model", "forearm"))
    if node == "cns_controller":
        return cns_node_parameters(values.get("model", "forearm"))
    if node == "spindle_reflex":
        return SENSOR_PARAMETERS
    if node == "afferent_mapper":
        return MAPPER_PARAMETERS
    raise KeyError(f"no parameter table for node {node!r}")


def resolved_parameters(s: Scenario) -> dict[str, dict[str, Any]]:
    """Every node's parameters, defaults filled in and validated (unknown names are errors)."""
    return {node: resolve(node_parameter_table(node, values), values, where=f"node {node}")
            for node, values in s.parameters.items()}


@dataclass
class InProcessRun:
    """Arrays over the steps 0..N, time-major (T, ...)."""

    time: np.ndarray
    position: np.ndarray            # (T, n_joints)
    velocity: np.ndarray            # (T, n_joints)
    joint_torque: np.ndarray        # (T, n_joints): torque computed at each step
    muscle_names: tuple[str, ...]
    force: np.ndarray               # (T, n_muscles)
    spindle_output: np.ndarray      # (T, n_muscles)
    reflex_drive: np.ndarray        # (T, n_muscles): full DRIVE_FIELDS table is (T, n, 4)
    drive_table: np.ndarray         # (T, n_muscles, 4)
    dynamic_gain: np.ndarray        # (T, n_muscles)
    afferents: dict[str, np.ndarray]  # kind -> (T, n_muscles)
    segments: tuple[str, ...]
    spinal: dict[str, np.ndarray]     # kind -> (T, n_segments)


def run_inprocess(s: Scenario, reference: np.ndarray | None = None) -> InProcessRun:
    """Run scenario ``s`` in this process. ``reference``: target per step (T,), else generated."""
    p = resolved_parameters(s)
    pp, mp, cp = p["arm_dynamics"], p["muscle_model"], p["cns_controller"]
    plant = build_plant(pp["model"], pp)
    muscles = build_muscles(mp["model"], mp)
    sensors = SpinalSensors(p["spindle_reflex"])
    cns = build_controller(cp["model"], cp)
    segment_map = SegmentMap(muscles.muscle_names, p["afferent_mapper"]["segments"])
    dt_ns = int(round(pp["step_size"] * 1e9))
    steps = int(round(pp["duration"] / pp["step_size"]))
    q, qd = np.array(pp["initial_position"]), np.array(pp["initial_velocity"])
    rows: dict[str, list] = {k: [] for k in ("t", "q", "qd", "tau", "force", "drive", "bsp")}
    aff: dict[str, list] = {"ia": [], "ii": [], "ib": []}
    spinal: dict[str, list] = {"ia": [], "ii": [], "ib": []}
    for k in range(steps + 1):
        t = (k * dt_ns) * 1e-9
        target = cp["target_position"] if reference is None else float(reference[k])
        out = cns.step(t, target, float(q[0]), float(qd[0]))
        kin = muscles.kinematics(q, qd)
        drive = sensors.reflex(kin[:, 2], kin[:, 3], out.static_gain, out.dynamic_gain,
                               out.delayed_gain)
        mo = muscles.forces(out.alpha_drive, out.stiffness, drive[:, 3])
        rates = sensors.afferents(mo.fibre_velocity, mo.fibre_length, mo.optimal_length,
                                  mo.activation, mo.force, mo.max_isometric_force)
        table = np.column_stack([rates[kind] for kind in RATE_FIELDS])  # as /afferents/rates
        activity = segment_map.activity_table(table)                      # as /spinal/activity
        for j, kind in enumerate(RATE_FIELDS):
            aff[kind].append(table[:, j])
            spinal[kind].append(activity[:, j])
        for key, value in (("t", t), ("q", q), ("qd", qd), ("tau", mo.joint_torque),
                           ("force", mo.force), ("drive", drive), ("bsp", out.dynamic_gain)):
            rows[key].append(np.array(value, copy=True))
        if k < steps:
            q, qd = plant.step(q, qd, mo.joint_torque, dt_ns * 1e-9)
    drive_table = np.array(rows["drive"])
    return InProcessRun(np.array(rows["t"]), np.array(rows["q"]), np.array(rows["qd"]),
                        np.array(rows["tau"]), muscles.muscle_names, np.array(rows["force"]),
                        drive_table[:, :, 0], drive_table[:, :, 3], drive_table,
                        np.array(rows["bsp"]), {k: np.array(v) for k, v in aff.items()},
                        segment_map.segments, {k: np.array(v) for k, v in spinal.items()})
