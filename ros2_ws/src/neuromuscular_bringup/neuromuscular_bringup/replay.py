"""Replay of a marker bag (``nmloop replay BAG``): what the graph takes from the bag (ROS-free).

A marker bag (``nmloop import``) holds ``/mocap/markers`` (markers × [x, y, z], m, model
frame) and maybe ``/mocap/emg``. The replay graph is

    bag_player → inverse_kinematics → cns_controller (computed_muscle_control)
    → muscle_model / arm_dynamics / spindle_reflex → afferent_mapper → bag_recorder

and a replay scenario (roles including ``ik``, controller ``computed_muscle_control``)
takes from the bag:

* the run's length: ``duration: bag`` in the scenario = the last marker frame's stamp,
  rounded down to the exchange step;
* the CMC's ``reference_end_s`` (the last frame's stamp) and ``step_size``;
* the plant's initial state: q_exp(0), q̇_exp(0) of the CMC's own first reference window —
  IK (the IK node's tracker, cold start, frame by frame) of the frames the step t = 0 needs,
  filtered as the CMC filters them (:mod:`cns_controller.lookahead_reference`), so the run
  starts on its reference;
* with ``cns_controller.initial_activation: static_optimization``, both the CMC's and the
  muscle node's a(0): one value per muscle, the CMC's static optimization at that first
  state and q̈_exp(0) (:func:`static_start`), so step 0 needs no start reserve where the
  muscles can produce the torque (the uniform a(0) of a scalar needs one).

The first frame must be stamped 0 (the importer writes it so).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from arm_dynamics.ik_setup import IK_NODE_PARAMETERS, build_tracker
from cns_controller.cmc_controller import CMC_PARAMETERS
from cns_controller.lookahead_reference import LookaheadReference, frames_due
from neuromuscular_common import topics
from neuromuscular_common.body import Body
from neuromuscular_common.parameters import resolve

from .bag_io import ArraySeries, BagError, open_bag, read_arrays

#: ``cns_controller.initial_activation`` value asking the replay for :func:`static_start`.
STATIC_START = "static_optimization"
#: The topics a marker bag may hold that the replay plays (and records) as they are.
INPUT_TOPICS = (topics.MOCAP_MARKERS, topics.MOCAP_EMG)


class ReplayError(ValueError):
    """A bag that cannot drive a replay; the message names the bag and the problem."""


@dataclass(frozen=True)
class MarkerInput:
    """A marker bag's input topics (``series``: topic → ArraySeries; markers always)."""

    path: Path
    series: dict[str, ArraySeries]

    @property
    def markers(self) -> ArraySeries:
        return self.series[topics.MOCAP_MARKERS]

    @property
    def end_ns(self) -> int:
        return int(self.markers.stamps_ns[-1])


def is_marker_bag(path: Path) -> bool:
    """The bag holds /mocap/markers."""
    try:
        return topics.MOCAP_MARKERS in open_bag(path).topics()
    except BagError:
        return False


def load_marker_bag(path: Path | str) -> MarkerInput:
    path = Path(path)
    try:
        contents = open_bag(path)
        present = contents.topics()
        if topics.MOCAP_MARKERS not in present:
            raise ReplayError(f"bag {path} has no {topics.MOCAP_MARKERS} (topics: "
                              f"{sorted(present)}); make one with nmloop import")
        series = {t: read_arrays(contents, t) for t in INPUT_TOPICS if t in present}
    except BagError as exc:
        raise ReplayError(f"bag {path}: {exc}") from None
    stamps = series[topics.MOCAP_MARKERS].stamps_ns
    if stamps[0] != 0 or np.any(np.diff(stamps) <= 0) or len(stamps) < 8:
        raise ReplayError(f"bag {path}: {topics.MOCAP_MARKERS} must start at t = 0 with "
                          f"increasing stamps and at least 8 frames (first "
                          f"{stamps[0] * 1e-9} s, {len(stamps)} frames)")
    return MarkerInput(path, series)


def initial_state(body: Body, ik_values: dict[str, Any], cns_values: dict[str, Any],
                  bag: MarkerInput) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q_exp(0), q̇_exp(0), q̈_exp(0)) of the CMC's first reference window (module doc)."""
    tracker = build_tracker(body, resolve(IK_NODE_PARAMETERS, ik_values, "inverse_kinematics"))
    c = resolve(CMC_PARAMETERS, {k: v for k, v in cns_values.items()
                                 if k in CMC_PARAMETERS and k != "initial_activation"},
                "cns_controller")
    ref = LookaheadReference(bag.end_ns, c["lookahead_s"], c["window_s"],
                             c["cutoff_hz"] if c["cutoff_hz"] > 0 else None)
    m = bag.markers
    for i in range(frames_due(m.stamps_ns, 0, ref.lookahead_ns)):
        q, _ = tracker.solve(m.entities, m.values[i])
        ref.add(int(m.stamps_ns[i]), q)
    q0, qd0, qdd0 = ref.trajectory(0).at(0.0)
    return tuple(np.asarray(v, dtype=float) for v in (q0, qd0, qdd0))


def static_start(body: Body, cns_values: dict[str, Any], muscle_values: dict[str, Any],
                 q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> list[float]:
    """a(0) per muscle: the CMC's static optimization (P 2.17–2.18, its reserves) at the
    plant's first state (q, q̇) and q̈_exp(0)
    (:meth:`cns_controller.computed_muscle_control.ComputedMuscleControl.static_activation`),
    so that step 0 needs no start reserve where the muscles can produce its torque."""
    from arm_dynamics.plants import build_plant, plant_parameters
    from cns_controller.computed_muscle_control import ComputedMuscleControl
    from cns_controller.static_optimization import MuscleSet
    from muscle_model.muscles import muscle_parameters

    plant = build_plant(body, resolve(plant_parameters(body), {}, f"{body.path}: plant"))
    c = resolve(CMC_PARAMETERS, {k: v for k, v in cns_values.items()
                                 if k in CMC_PARAMETERS and k != "initial_activation"},
                "cns_controller")
    table = muscle_parameters(body)
    m = resolve(table, {k: v for k, v in muscle_values.items()
                        if k in table and k != "initial_activation"}, "muscle_model")
    reserve = c["reserve_optimal_torque"]
    cmc = ComputedMuscleControl(plant.rigid_body, MuscleSet.from_body(body), None,
                                c["step_size"], reserve_optimal_torque=reserve if reserve > 0
                                else None, a_min=m["min_activation"])
    q, qd = plant.initial_state(q, qd)
    return [float(v) for v in np.clip(cmc.static_activation(q, qd, qdd), m["min_activation"], 1.0)]


def bind(params: dict[str, dict[str, Any]], body: Body, bag: MarkerInput, plant: str, cns: str,
         ik: str, duration_from_bag: bool, muscles: str | None = None) -> None:
    """Set the replay parameters the bag decides (module doc), in place."""
    step = float(params[plant]["step_size"])
    if duration_from_bag:
        params[plant]["duration"] = float(np.floor(bag.end_ns * 1e-9 / step + 1e-9) * step)
    params[cns]["reference_end_s"] = bag.end_ns * 1e-9
    params[cns]["step_size"] = step
    q0, qd0, qdd0 = initial_state(body, params[ik], params[cns], bag)
    params[plant]["initial_position"] = [float(v) for v in q0]
    params[plant]["initial_velocity"] = [float(v) for v in qd0]
    if params[cns].get("initial_activation") == STATIC_START:
        mv = params.get(muscles, {}) if muscles else {}
        if mv.get("initial_activation", STATIC_START) != STATIC_START:
            raise ReplayError(f"cns_controller.initial_activation is {STATIC_START}: leave "
                              f"muscle_model.initial_activation unset or {STATIC_START} (it "
                              f"is {mv['initial_activation']!r})")
        a0 = static_start(body, params[cns], mv, q0, qd0, qdd0)
        params[cns]["initial_activation"] = a0
        if muscles:
            params.setdefault(muscles, {})["initial_activation"] = list(a0)
