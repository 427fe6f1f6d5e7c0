"""Controller kind ``computed_muscle_control``: CMC (P 2.16–2.19) in the lock-step graph.

Inputs per step k: the plant's /joint_states(k) and the inverse-kinematics frames q⁰ on
/reference/joint_states that arrived ahead of the loop (:mod:`.lookahead_reference`: the
6 Hz zero-phase filter of P 2.3.3 over a window ending ``lookahead_s`` after t_k).
Outputs, stamped k:

* /cns/command — the excitations u_k of :class:`.computed_muscle_control.ComputedMuscleControl`
  as α drive (γ drive 0, amplification 1: the spindle path adds no reflex drive, as for
  ``excitation_pattern``); the muscle node integrates them into a_k+1;
* /cns/reserve_torques — the reserve torque acting over step k (N·m per coordinate: the
  one the static optimization chose at step k − 1 for t_k; at k = 0 the start reserve that
  makes the first step follow q̈_exp(0) with the muscles at ``initial_activation``,
  :mod:`.computed_muscle_control`: 0 where the muscles can produce the torque when
  ``initial_activation`` is the static optimization's, one value per muscle, as
  ``nmloop replay`` sets it for ``static_optimization``); the plant adds it to
  the muscle torques (its ``extra_torque_topic``), so the graph's loop is the loop of
  :func:`.computed_muscle_control.simulate_cmc`, and the bag reports it;
* /cns/filtered_reference — q_exp, q̇_exp, q̈_exp at t_k (what the PD law of P 2.16 tracks).

The activations a_k the CMC needs are the muscle node's: the node cannot send them before it
has the step's command, so the controller integrates the same activation dynamics from the
same start (``initial_activation`` = the muscle node's; P 2.3–2.4, one explicit Euler step,
:func:`.computed_muscle_control.activation_step`): the same numbers.

The skeleton (with its passive ligaments and dampers) and the MTUs are the body's, with its
kind defaults (an internal model equal to the plant unless a scenario overrides the plant's
parameters).
"""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from arm_dynamics.plants import build_plant, plant_parameters
from muscle_model.activation import check_initial_activation, initial_activations
from muscle_model.muscles import muscle_parameters
from neuromuscular_common import topics
from neuromuscular_common.body import Body
from neuromuscular_common.joint_state import JointSample
from neuromuscular_common.outputs import JointValues, Output
from neuromuscular_common.parameters import (Param, ParameterError, check_finite,
                                             check_non_negative, check_positive, resolve)
from neuromuscular_common.registry import ModelKind

from .computed_muscle_control import (POSITION_GAIN, RESERVE_OPTIMAL_TORQUE, VELOCITY_GAIN,
                                      ComputedMuscleControl, activation_step)
from .inverse_dynamics import CUTOFF_HZ
from .lookahead_reference import DEFAULT_LOOKAHEAD_S, DEFAULT_WINDOW_S, LookaheadReference
from .programmed_cns import COMMAND_FIELDS
from .static_optimization import MuscleSet


class CMCController:
    """The ``computed_muscle_control`` kind (module doc); ``step`` needs the reference window
    filled (:attr:`lookahead`, :meth:`ready`)."""

    lockstep_topic = topics.CNS_COMMAND
    can_follow_reference = False
    follows_reference = False
    follows_lookahead = True
    extra_torque_topic = topics.CNS_RESERVE_TORQUES

    def __init__(self, body: Body, values: Mapping[str, Any], reference_source: str) -> None:
        if reference_source != "generator":
            raise ParameterError("computed_muscle_control takes its reference frames ahead of "
                                 "the loop (lookahead_s); leave reference_source at generator")
        if values["reference_end_s"] < 0:
            raise ParameterError("parameter 'reference_end_s' must be the stamp of the "
                                 "reference's last frame, s (nmloop replay sets it from the bag)")
        self.body = body
        self.outputs = (Output(topics.CNS_COMMAND, entities=body.muscle_names,
                               fields=COMMAND_FIELDS),
                        Output(topics.CNS_RESERVE_TORQUES, topics.JOINT_STATE_TYPE),
                        Output(topics.CNS_FILTERED_REFERENCE, topics.JOINT_STATE_TYPE))
        plant = build_plant(body, resolve(plant_parameters(body), {}, f"{body.path}: plant"))
        mv = resolve(muscle_parameters(body), {}, f"{body.path}: muscles")
        self.dt = float(values["step_size"])
        self.tau = (mv["activation_time_constant"], mv["deactivation_time_constant"],
                    mv["min_activation"])
        try:
            self.lookahead = LookaheadReference(
                int(round(values["reference_end_s"] * 1e9)), values["lookahead_s"],
                values["window_s"], values["cutoff_hz"] if values["cutoff_hz"] > 0 else None)
        except ValueError as exc:
            raise ParameterError(f"parameters 'lookahead_s'/'window_s': {exc}") from None
        reserve = values["reserve_optimal_torque"]
        self.cmc = ComputedMuscleControl(
            plant.rigid_body, MuscleSet.from_body(body), None, self.dt, values["kp"],
            values["kv"], reserve if reserve > 0 else None, *self.tau,
            acceleration_weight=values["acceleration_weight"],
            plant_step=lambda q, qd, tau, t: plant.step(q, qd, tau, self.dt, t),
            mean_acceleration=values["mean_acceleration"])
        try:
            self.activation = initial_activations(values["initial_activation"],
                                                  len(body.muscle_names), self.tau[2])
        except ValueError as exc:
            raise ParameterError(f"parameter 'initial_activation': {exc}") from None

    def ready(self, stamp_ns: int) -> bool:
        """The reference frames step ``stamp_ns`` needs have all arrived."""
        return self.lookahead.ready(stamp_ns)

    def add_reference(self, sample: JointSample) -> None:
        """One q⁰ frame (from the IK node), in stamp order."""
        self.lookahead.add(sample.stamp_ns, sample.position)

    def step(self, t: float, state: JointSample, reference: JointSample | None) -> dict[str, Any]:
        traj = self.lookahead.trajectory(state.stamp_ns)
        self.cmc.reference = traj
        a = self.activation
        try:
            ctrl = self.cmc.step(t, state.position, state.velocity, a)
        except RuntimeError as exc:
            raise ValueError(str(exc)) from None
        acting = ctrl.acting_reserve
        self.activation = activation_step(ctrl.excitation, a, self.dt, *self.tau)
        q, qd, qdd = traj.at(t)
        n = len(ctrl.excitation)
        return {topics.CNS_COMMAND: np.column_stack([ctrl.excitation, np.zeros(n), np.zeros(n),
                                                     np.zeros(n), np.ones(n)]),
                topics.CNS_RESERVE_TORQUES: JointValues(effort=acting),
                topics.CNS_FILTERED_REFERENCE: JointValues(q, qd, qdd)}


CMC_PARAMETERS: dict[str, Param] = {
    "step_size": Param(0.001, check_positive, "control interval T = the exchange step, s"),
    "kp": Param(POSITION_GAIN, check_non_negative, "k_p = λ², 1/s² (P 2.16: 100)"),
    "kv": Param(VELOCITY_GAIN, check_non_negative, "k_v = 2λ, 1/s (P 2.16: 20)"),
    "reserve_optimal_torque": Param(RESERVE_OPTIMAL_TORQUE, check_non_negative,
                                    "reserve actuators' optimal torque per coordinate, N m "
                                    "(penalized as an activation; 0: no reserves)"),
    "acceleration_weight": Param(0.0, check_non_negative,
                                 "c0 of P 2.17 (0: the torque equality holds exactly)"),
    "mean_acceleration": Param(True, None,
                               "the target q̈* is the mean acceleration of the plant's next step "
                               "(on its own step, dampers included), not its initial one"),
    "initial_activation": Param(0.01, check_initial_activation,
                                "a(0), one value or one per muscle: the muscle node's "
                                "initial_activation (nmloop replay: static_optimization)"),
    "lookahead_s": Param(DEFAULT_LOOKAHEAD_S, check_non_negative,
                         "reference frames needed ahead of t, s (the zero-phase filter's future)"),
    "window_s": Param(DEFAULT_WINDOW_S, check_positive, "filtered window length, s"),
    "cutoff_hz": Param(CUTOFF_HZ, check_non_negative,
                       "low-pass of q⁰, Hz (P 2.3.3: 6; 0: not filtered)"),
    "reference_end_s": Param(-1.0, check_finite,
                             "stamp of the reference's last frame, s (set by nmloop replay)"),
}

COMPUTED_MUSCLE_CONTROL = ModelKind(CMC_PARAMETERS, CMCController,
                                    "P 2.16-2.19: computed muscle control of IK frames, reserves")
