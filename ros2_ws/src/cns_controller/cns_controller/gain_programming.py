"""CNS gain programming for a point-to-point forearm movement (K 4.5-4.15).

From the target angle θp the CNS presets (K 4.11, 4.14, 4.15), with e = exp(−0.1 sin θp):

* extensor central command  Ue  = m g l sin θp / (a F0)
* spindle position gain     ksp = m g l / (F0 a² (2 − e))
* muscle elasticity         K   = m g l (1 − e) / (a² (2 − e))

so that at θp the extensor is relaxed (Fe = 0, K 4.5) and the flexor holds the weight
(Ff = m g l sin θp / a, K 4.6). The dynamic spindle gain Bsp is programmed on line
(:func:`velocity_gain_schedule`) and the delayed reflex is amplified
(:func:`delay_amplification`); K prints neither law, see their docstrings for the design.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass


@dataclass(frozen=True)
class InternalModel:
    """What the CNS knows of the forearm (defaults = the plant's Table 4.1 values).

    Kept separate from the plant's parameters on purpose: a mismatch between the CNS's
    internal model and the body is then an experiment, not a bug.
    """

    inertia: float = 0.2
    mass: float = 1.85
    gravity: float = 9.8
    weight_lever_arm: float = 0.25
    muscle_moment_arm: float = 0.05
    recruitment_gain: float = 8000.0
    viscosity: float = 80.0
    external_force: float = 0.0
    external_force_lever_arm: float = 0.30

    @property
    def gravity_moment(self) -> float:
        return self.mass * self.gravity * self.weight_lever_arm


@dataclass(frozen=True)
class ProgrammedGains:
    """Gains preset for a target (K 4.11, 4.14, 4.15)."""

    extensor_command: float      # Ue, dimensionless drive
    flexor_command: float        # Uf = 0
    spindle_position_gain: float  # ksp, 1/m
    muscle_stiffness: float      # K, N/m


def program_gains(target_angle: float, model: InternalModel = InternalModel()) -> ProgrammedGains:
    """The preset gains for target θp (rad), K 4.11, 4.14, 4.15.

    With an anticipated external wrist force F resisting extension (K 4.4 case 5) the
    extensor command also carries it: Ue = (m g l sin θp + L_w F) / (a F0), so at θp the
    flexor still holds the weight (K 4.14-4.15 unchanged) and the extensor holds F
    (Fe = L_w F / a): both muscles end active, as K Fig. 4.10 shows. F = 0 gives K 4.11.
    """
    e = math.exp(-0.1 * math.sin(target_angle))
    mgl, a, f0 = model.gravity_moment, model.muscle_moment_arm, model.recruitment_gain
    load = model.external_force_lever_arm * model.external_force
    return ProgrammedGains(
        extensor_command=(mgl * math.sin(target_angle) + load) / (a * f0),
        flexor_command=0.0,
        spindle_position_gain=mgl / (f0 * a * a * (2.0 - e)),
        muscle_stiffness=mgl * (1.0 - e) / (a * a * (2.0 - e)),
    )


@dataclass(frozen=True)
class VelocityGainSchedule:
    """The on-line law of the dynamic gamma gain Bsp (s/m); K prints no law, this is ours.

    K 4.3 / Fig. 4.8: Bsp "should be evaluated on-line": small at first so the forearm gets
    the energy to move, increasing so that the velocity is zero just when the target is
    reached, rising from ≈0 to ≈1.0-1.4 over the 2 s. The law here programs it with and
    without feedback, as K says the CNS does:

    * a feedforward floor ``initial · exp(t / time_constant)`` (the exponential rise);
    * a feedback braking gain (:meth:`braking_gain`): the Bsp whose damping
      c = 2 a² (B + F0 Bsp) makes the velocity proportional to the distance left,
      c = I |θ̇| / |θp − θ|, so the velocity reaches zero at the target (for a pure damper
      the approach is then exponential and cannot overshoot);
    * once the target is reached (within ``arrival_tolerance`` rad) or passed, ``maximum``;
    * the result never decreases during a movement (a ratchet, as in Fig. 4.8) and is capped
      at ``maximum``.
    Defaults: initial 0.01 s/m, time constant 0.5 s, maximum 1.4 s/m (Fig. 4.8's top).
    """

    initial: float = 0.01
    time_constant: float = 0.5
    maximum: float = 1.4
    arrival_tolerance: float = 1e-4

    def floor(self, time_since_onset: float) -> float:
        """The feedforward exponential rise, s/m."""
        t = max(time_since_onset, 0.0)
        return min(self.initial * math.exp(t / self.time_constant), self.maximum)

    def braking_gain(self, distance: float, velocity: float, model: InternalModel) -> float:
        """Bsp that damps the approach so the velocity reaches zero at the target, s/m.

        Args:
            distance: θp − θ (rad); velocity: θ̇ (rad/s).
        """
        if abs(distance) <= self.arrival_tolerance or distance * velocity < 0.0:
            return self.maximum if abs(distance) <= self.arrival_tolerance else 0.0
        a2 = model.muscle_moment_arm ** 2
        damping = model.inertia * abs(velocity) / abs(distance)
        return max((damping / (2.0 * a2) - model.viscosity) / model.recruitment_gain, 0.0)

    def __call__(self, time_since_onset: float, distance: float, velocity: float,
                 previous: float, model: InternalModel) -> float:
        """Bsp for this step given the previous step's value (the ratchet)."""
        value = max(self.floor(time_since_onset), self.braking_gain(distance, velocity, model),
                    previous)
        return min(value, self.maximum)


@dataclass(frozen=True)
class DelayAmplification:
    """Programmable amplification of the delayed spindle signal (K 4.4 case 4, Fig. 4.9a).

    g(t) = 1 + (initial − 1) · exp(−t / time_constant): high at first, decaying to 1 at the
    target. ``initial = 1`` switches it off (cases 1-3, 5). The law is the project's design
    (K prints only the figure); case 4 uses initial 2, time constant 0.2 s.
    """

    initial: float = 1.0
    time_constant: float = 0.2

    def __call__(self, time_since_onset: float) -> float:
        t = max(time_since_onset, 0.0)
        return 1.0 + (self.initial - 1.0) * math.exp(-t / self.time_constant)


@functools.lru_cache(maxsize=64)
def _hold_design(target: float, delay: float, model: InternalModel, maximum: float):
    from .delayed_loop import design_hold

    return design_hold(target, delay, model, maximum)


@dataclass(frozen=True)
class DelayedHold:
    """Hold gains for a spindle pathway with a conduction delay (K 4.4 case 4); ours.

    The CNS's internal model knows the conduction delay d of its spindle afferents
    (``spindle_delay``). During the movement nothing changes (the Bsp schedule above and the
    amplification g(t)); once the movement has ended — the target is within
    ``arrival_tolerance`` or the elbow, having moved toward the target, turns back
    (θ̇ (θp − θ) < 0: the velocity has just passed zero, so switching Bsp there is bumpless) —
    the CNS programs the hold gains it computes from the linearized delayed loop
    (:func:`cns_controller.delayed_loop.design_hold`): the Bsp for which the slowest mode
    decays fastest, and the amplification back to 1 (the hold angle is θp only at A = 1).
    They stay until the next movement onset. With Bsp at the movement schedule's 1.4 s/m the
    delayed loop is unstable at rest (roots +31.9 ± 44.3i 1/s at d = 0.05 s).

    The hold ends the programming of the delayed pathway (K Fig. 4.9a: the amplification is
    high at first and back to 1 at the target): :class:`~cns_controller.programmed_cns.ProgrammedCNS`
    engages it only when the CNS also amplifies the delayed signal (``DelayAmplification``
    initial > 1). A CNS that does not program the delayed pathway keeps "the same gains" as
    without delay, and the arm falls (K 4.4 case 4). ``spindle_delay = 0`` (cases 1-3, 5)
    switches the hold off: the schedules act alone, exactly as before.
    """

    spindle_delay: float = 0.0
    arrival_tolerance: float = 1e-4

    @property
    def active(self) -> bool:
        return self.spindle_delay > 0.0

    def movement_ended(self, distance: float, velocity: float, moved_toward: bool) -> bool:
        """distance θp − θ (rad), velocity θ̇ (rad/s); ``moved_toward``: the elbow has moved
        toward the target since onset."""
        return (abs(distance) <= self.arrival_tolerance
                or (moved_toward and distance * velocity < 0.0))

    def gains(self, target: float, model: InternalModel, maximum: float) -> tuple[float, float]:
        """(Bsp s/m, amplification) of the hold at θp (designs are cached per target)."""
        design = _hold_design(float(target), float(self.spindle_delay), model, float(maximum))
        return design.dynamic_gain, design.amplification
