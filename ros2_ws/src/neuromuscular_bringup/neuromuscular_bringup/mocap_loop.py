"""The motion-capture loop of a bag (P 2.2-2.3): what the report and the summary read
for P Figs 2.16-2.21, the reserve torques and the EMG comparison (ROS-free; rosbags).

The chain's signals and where a bag holds them:

============= ============================================================================
q⁰            /reference/joint_states ``position`` (IK, 6 Hz filtered; P Fig 2.19 "IK")
q¹            /joint_states ``position`` (the plant under CMC's closed loop; "CMC")
q̃¹            /forward/joint_states ``position`` in the same bag, else the /joint_states of a
              second bag (the forward-dynamics run driven by this run's controls, e.g. an
              ``arm-excitation``-like run on the bag's /cns/command: ``nmloop report BAG
              --forward BAG2``); "FD"
a             /muscle/state ``activation`` (and ``max_isometric_force`` for combining parts)
reserve       /cns/reserve_torques ``effort`` per coordinate (N m) against
              /muscle/joint_torques ``effort`` (P 2.2: at least 10× below)
EMG           /mocap/emg ``emg`` per channel (raw analog as nmloop import writes it; ``envelope`` if already processed)
kinematic     the /mocap/markers stamps, else /reference/joint_states', else /joint_states'
time base
============= ============================================================================

A bag belongs to the mocap loop (:func:`is_mocap_loop`) when it holds any of /mocap/markers,
/mocap/emg, /cns/reserve_torques or /forward/joint_states, or a forward bag is given.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from neuromuscular_common import topics

from .bag_io import BagContents, BagError, JointSeries, read_arrays, read_joint_states
from .emg_comparison import EmgComparison, EmgError, compare_emg, load_emg_mapping

LOOP_TOPICS = (topics.MOCAP_MARKERS, topics.MOCAP_EMG, topics.CNS_RESERVE_TORQUES,
               topics.FORWARD_JOINT_STATES)
RESERVE_LIMIT = 0.1   #: P 2.2 / P 2.4: reserve torques at least 10× below the muscle torques
EMG_FIELDS = ("emg", "envelope")  #: /mocap/emg raw as nmloop import writes it (filtered here) or already an envelope


def is_mocap_loop(bag: BagContents, forward: Optional[JointSeries] = None) -> bool:
    """The bag holds a topic of the motion-capture loop (module docstring) or q̃¹ is given."""
    return forward is not None or any(bag.has_messages(t) for t in LOOP_TOPICS)


def kinematic_times(bag: BagContents) -> np.ndarray:
    """(K,) s: the kinematic time base (module docstring)."""
    if bag.has_messages(topics.MOCAP_MARKERS):
        return read_arrays(bag, topics.MOCAP_MARKERS).times_s
    for topic in (topics.REFERENCE_JOINT_STATES, topics.JOINT_STATES):
        if bag.has_messages(topic):
            return read_joint_states(bag, topic).times_s
    raise BagError(f"{bag.path}: no {topics.MOCAP_MARKERS}, {topics.REFERENCE_JOINT_STATES} or "
                   f"{topics.JOINT_STATES} to give the kinematic time base")


@dataclass(frozen=True)
class LoopAngles:
    """q⁰, q¹ and (if known) q̃¹ of a run, each a :class:`JointSeries` (rad)."""

    ik: Optional[JointSeries]
    closed_loop: JointSeries
    forward: Optional[JointSeries]


def loop_angles(bag: BagContents, forward: Optional[JointSeries] = None) -> LoopAngles:
    """q⁰ (/reference/joint_states), q¹ (/joint_states), q̃¹ (/forward/joint_states, else
    ``forward``: the /joint_states of the forward-dynamics bag)."""
    ik = (read_joint_states(bag, topics.REFERENCE_JOINT_STATES)
          if bag.has_messages(topics.REFERENCE_JOINT_STATES) else None)
    if bag.has_messages(topics.FORWARD_JOINT_STATES):
        forward = read_joint_states(bag, topics.FORWARD_JOINT_STATES)
    return LoopAngles(ik, read_joint_states(bag, topics.JOINT_STATES), forward)


def tracking(angles: LoopAngles) -> dict[str, dict[str, float]]:
    """Per joint of q¹: RMS and max |q¹ − q⁰| and |q̃¹ − q¹| (deg) over q¹'s samples (the
    other series interpolated linearly at q¹'s times, held outside their records)."""
    q1 = angles.closed_loop
    out: dict[str, dict[str, float]] = {}
    for j, name in enumerate(q1.names):
        row: dict[str, float] = {}
        for key, other in (("ik", angles.ik), ("forward", angles.forward)):
            if other is None or name not in other.names:
                continue
            x = np.interp(q1.times_s, other.times_s, other.position[:, other.names.index(name)])
            err = np.degrees(q1.position[:, j] - x)
            label = "q1_minus_q0" if key == "ik" else "q1tilde_minus_q1"
            row[f"rms_{label}_deg"] = float(np.sqrt(np.mean(err**2)))
            row[f"max_abs_{label}_deg"] = float(np.abs(err).max())
        if row:
            out[name] = row
    return out


def reserve_use(bag: BagContents) -> dict[str, dict[str, Optional[float]]]:
    """Per coordinate of /cns/reserve_torques: ``max_abs_reserve`` and ``max_abs_muscle``
    (N m, /muscle/joint_torques), ``ratio`` = their quotient (P 2.2: ≤ 0.1) and
    ``within_limit``; {} without reserve torques. The muscle entries are None without
    /muscle/joint_torques (or for a coordinate it lacks)."""
    if not bag.has_messages(topics.CNS_RESERVE_TORQUES):
        return {}
    reserve = read_joint_states(bag, topics.CNS_RESERVE_TORQUES)
    muscle = (read_joint_states(bag, topics.MUSCLE_JOINT_TORQUES)
              if bag.has_messages(topics.MUSCLE_JOINT_TORQUES) else None)
    out: dict[str, dict[str, Optional[float]]] = {}
    for j, name in enumerate(reserve.names):
        r = float(np.abs(reserve.effort[:, j]).max())
        m = (float(np.abs(muscle.effort[:, muscle.names.index(name)]).max())
             if muscle is not None and name in muscle.names else None)
        ratio = (r / m if m else None) if m is not None else None
        out[name] = {"max_abs_reserve": r, "max_abs_muscle": m, "ratio": ratio,
                     "within_limit": None if ratio is None else bool(ratio <= RESERVE_LIMIT)}
    return out


def emg_comparisons(bag: BagContents, mapping_file: Optional[str] = None) -> list[EmgComparison]:
    """Every EMG channel of /mocap/emg that maps to muscles of /muscle/state, compared with
    :func:`~neuromuscular_bringup.emg_comparison.compare_emg` on the kinematic time base;
    [] without both topics.

    Raises:
        BagError: /mocap/emg without an ``emg`` or ``envelope`` field, or signals that cannot
            be compared (naming the bag, topic and channel).
    """
    if not (bag.has_messages(topics.MOCAP_EMG) and bag.has_messages(topics.MUSCLE_STATE)):
        return []
    emg = read_arrays(bag, topics.MOCAP_EMG)
    kind = next((f for f in EMG_FIELDS if f in emg.fields), None)
    if kind is None:
        raise BagError(f"{bag.path}: topic {topics.MOCAP_EMG} has none of the fields "
                       f"{list(EMG_FIELDS)} (fields: {list(emg.fields)})")
    state = read_arrays(bag, topics.MUSCLE_STATE)
    if "activation" not in state.fields:
        raise BagError(f"{bag.path}: topic {topics.MUSCLE_STATE} has no field 'activation'")
    activation = state.values[:, :, state.fields.index("activation")]
    max_forces = (state.values[0, :, state.fields.index("max_isometric_force")]
                  if "max_isometric_force" in state.fields else np.ones(len(state.entities)))
    try:
        return compare_emg(emg.times_s, emg.values[:, :, emg.fields.index(kind)], emg.entities,
                           state.times_s, activation, state.entities, kinematic_times(bag),
                           load_emg_mapping(mapping_file), max_forces=max_forces,
                           envelope=kind == "emg")
    except EmgError as exc:
        raise BagError(f"{bag.path}: {topics.MOCAP_EMG} against {topics.MUSCLE_STATE}: "
                       f"{exc}") from None
