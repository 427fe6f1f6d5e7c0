"""The forearm CNS: from the reference (target) angle to α commands and fusimotor gains."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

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
        return np.column_stack([getattr(self, f) for f in COMMAND_FIELDS])


@dataclass
class ForearmCNS:
    """Gain programming for the flexor/extensor pair (K 4.5-4.15).

    The target θp is the reference position of the elbow at each step; a change of target
    (by more than ``onset_tolerance`` rad) restarts the on-line schedules (movement onset).
    With a known spindle delay (``hold``) and a programmed amplification of the delayed
    signal, the end of the movement switches Bsp and the amplification to the hold gains of
    the delayed loop (:class:`DelayedHold`).
    """

    muscle_names: Sequence[str]
    flexor: str
    extensor: str
    model: InternalModel = InternalModel()
    velocity_gain: VelocityGainSchedule = VelocityGainSchedule()
    amplification: DelayAmplification = DelayAmplification()
    hold: DelayedHold = DelayedHold()
    onset_tolerance: float = 1e-6
    _target: float | None = field(default=None, init=False)
    _onset: float = field(default=0.0, init=False)
    _dynamic_gain: float = field(default=0.0, init=False)
    _moved_toward: bool = field(default=False, init=False)
    _hold_gains: tuple[float, float] | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        names = list(self.muscle_names)
        for role, name in (("flexor", self.flexor), ("extensor", self.extensor)):
            if name not in names:
                raise ValueError(f"{role} {name!r} is not one of the muscles {names}")
        self._flexor = names.index(self.flexor)
        self._extensor = names.index(self.extensor)

    @property
    def programs_hold(self) -> bool:
        """The CNS programs the delayed pathway (amplification > 1 at onset) for a known spindle
        delay, so it also programs the hold gains (:class:`DelayedHold`)."""
        return self.hold.active and self.amplification.initial > 1.0

    def step(self, time: float, target_angle: float, position: float,
             velocity: float) -> CnsOutput:
        """Commands for sim time ``time`` (s) toward ``target_angle`` (rad).

        ``position``/``velocity`` are the elbow's θ (rad) and θ̇ (rad/s) at this step (the
        feedback the on-line Bsp law uses).
        """
        if target_angle < 0.0:
            raise ValueError(f"target angle {target_angle} rad: K's gain programming "
                             "(K 4.11-4.15) is derived for extension targets θp >= 0")
        if self._target is None or abs(target_angle - self._target) > self.onset_tolerance:
            self._target, self._onset, self._dynamic_gain = target_angle, time, 0.0
            self._moved_toward, self._hold_gains = False, None
        gains = program_gains(target_angle, self.model)
        since = time - self._onset
        distance = target_angle - position
        if self.programs_hold and self._hold_gains is None:
            if self.hold.movement_ended(distance, velocity, self._moved_toward):
                self._hold_gains = self.hold.gains(target_angle, self.model,
                                                   self.velocity_gain.maximum)
            self._moved_toward = self._moved_toward or distance * velocity > 0.0
        if self._hold_gains is None:
            self._dynamic_gain = self.velocity_gain(since, distance, velocity,
                                                    self._dynamic_gain, self.model)
            amplification = self.amplification(since)
        else:
            self._dynamic_gain, amplification = self._hold_gains
        n = len(self.muscle_names)
        alpha = np.zeros(n)
        alpha[self._extensor] = gains.extensor_command
        alpha[self._flexor] = gains.flexor_command
        return CnsOutput(alpha_drive=alpha,
                         stiffness=np.full(n, gains.muscle_stiffness),
                         static_gain=np.full(n, gains.spindle_position_gain),
                         dynamic_gain=np.full(n, self._dynamic_gain),
                         delayed_gain=np.full(n, amplification))
