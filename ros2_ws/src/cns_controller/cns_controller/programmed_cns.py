"""Gain-programming CNS (K ch. 4): from the reference angle of each joint to α commands and
fusimotor gains of its flexor/extensor pair."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from neuromuscular_common.stamped_array import column_table

from .gain_programming import (DelayAmplification, DelayedHold, InternalModel,
                               VelocityGainSchedule, program_gains)

#: /cns/command carries the α drive (to the muscles) and the γ (fusimotor) drive (to the
#: spindles) of every muscle in one message.
COMMAND_FIELDS = ("alpha_drive", "stiffness", "static_gain", "dynamic_gain", "delayed_gain")


@dataclass(frozen=True)
class CnsOutput:
    """One step of descending commands, each shape (n_muscles,).

    alpha_drive: central α command U (dimensionless); stiffness: programmed muscle
    elasticity K (N/m); static_gain: ksp (1/m); dynamic_gain: Bsp (s/m); delayed_gain:
    amplification of the delayed spindle signal.
    """

    alpha_drive: np.ndarray
    stiffness: np.ndarray
    static_gain: np.ndarray
    dynamic_gain: np.ndarray
    delayed_gain: np.ndarray

    def command(self) -> np.ndarray:
        """The /cns/command table, muscles x COMMAND_FIELDS."""
        return column_table(*(getattr(self, f) for f in COMMAND_FIELDS))


@dataclass(frozen=True)
class ProgrammedJoint:
    """One joint driven by a flexor/extensor pair (K ch. 4): its muscles' indices in the
    muscle arrays and the internal model of its link."""

    name: str
    flexor: int
    extensor: int
    model: InternalModel = InternalModel()


@dataclass
class ProgrammedCNS:
    """Gain programming for flexor/extensor pairs, one per joint (K 4.5-4.15).

    The target θp of a joint is its reference position at each step; a change of target
    (by more than ``onset_tolerance`` rad) restarts that joint's on-line schedules (movement
    onset). Each joint is programmed from its own internal model, independently. With a known
    spindle delay (``hold``) and a programmed amplification of the delayed signal, the end of
    a joint's movement switches its Bsp and amplification to the hold gains of the delayed
    loop (:class:`.gain_programming.DelayedHold`).
    """

    muscle_names: Sequence[str]
    joints: Sequence[ProgrammedJoint]
    velocity_gain: VelocityGainSchedule = VelocityGainSchedule()
    amplification: DelayAmplification = DelayAmplification()
    hold: DelayedHold = DelayedHold()
    onset_tolerance: float = 1e-6
    _target: list = field(default_factory=list, init=False)
    _onset: list = field(default_factory=list, init=False)
    _dynamic_gain: list = field(default_factory=list, init=False)
    _moved_toward: list = field(default_factory=list, init=False)
    _hold_gains: list = field(default_factory=list, init=False)
    _gains: list = field(default_factory=list, init=False)

    def __post_init__(self) -> None:
        n = len(self.joints)
        self._target, self._onset, self._dynamic_gain = [None] * n, [0.0] * n, [0.0] * n
        self._moved_toward, self._hold_gains = [False] * n, [None] * n
        self._gains = [None] * n   # program_gains of each joint's current target (K 4.11-4.15)

    @property
    def programs_hold(self) -> bool:
        """The CNS programs the delayed pathway (amplification > 1 at onset) for a known spindle
        delay, so it also programs the hold gains (:class:`.gain_programming.DelayedHold`)."""
        return self.hold.active and self.amplification.initial > 1.0

    def design_holds(self, targets: Sequence[float]) -> None:
        """Design (and cache) the hold gains of these targets now, so that a delay no gain
        holds is an error before the run and no step pauses for the design at arrival."""
        if self.programs_hold:
            for joint, target in zip(self.joints, targets):
                self.hold.gains(float(target), joint.model, self.velocity_gain.maximum)

    def step(self, time: float, target: Sequence[float], position: Sequence[float],
             velocity: Sequence[float]) -> CnsOutput:
        """Commands for sim time ``time`` (s) toward the joint targets (rad).

        ``position``/``velocity`` are the joints' θ (rad) and θ̇ (rad/s) at this step (the
        feedback the on-line Bsp law uses), in the order of :attr:`joints`.
        """
        out = CnsOutput(*np.zeros((len(COMMAND_FIELDS), len(self.muscle_names))))
        for j, joint in enumerate(self.joints):
            target_angle = float(target[j])
            if target_angle < 0.0:
                raise ValueError(f"joint {joint.name}: target angle {target_angle} rad: K's gain "
                                 "programming (K 4.11-4.15) is derived for extension targets θp >= 0")
            if self._target[j] is None or abs(target_angle - self._target[j]) > self.onset_tolerance:
                self._target[j], self._onset[j], self._dynamic_gain[j] = target_angle, time, 0.0
                self._moved_toward[j], self._hold_gains[j] = False, None
            if self._gains[j] is None or self._gains[j][0] != target_angle:  # a new target
                self._gains[j] = (target_angle, program_gains(target_angle, joint.model))
            gains = self._gains[j][1]
            since = time - self._onset[j]
            distance, rate = target_angle - float(position[j]), float(velocity[j])
            if self.programs_hold and self._hold_gains[j] is None:
                if self.hold.movement_ended(distance, rate, self._moved_toward[j]):
                    self._hold_gains[j] = self.hold.gains(target_angle, joint.model,
                                                          self.velocity_gain.maximum)
                self._moved_toward[j] = self._moved_toward[j] or distance * rate > 0.0
            if self._hold_gains[j] is None:
                self._dynamic_gain[j] = self.velocity_gain(since, distance, rate,
                                                           self._dynamic_gain[j], joint.model)
                amplification = self.amplification(since)
            else:
                self._dynamic_gain[j], amplification = self._hold_gains[j]
            out.alpha_drive[joint.extensor] = gains.extensor_command
            out.alpha_drive[joint.flexor] = gains.flexor_command
            for muscle in (joint.flexor, joint.extensor):
                out.stiffness[muscle] = gains.muscle_stiffness
                out.static_gain[muscle] = gains.spindle_position_gain
                out.dynamic_gain[muscle] = self._dynamic_gain[j]
                out.delayed_gain[muscle] = amplification
        return out
