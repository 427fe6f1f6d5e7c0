"""Prescribed joint motion (OpenSim's ``Coordinate.prescribed`` / ``prescribed_function``), ROS-free.

A prescribed joint follows a given function of time q_p(t) whatever the torques; the other
(free) joints follow the forward dynamics with the prescribed ones' motion as an input. With
the equations of motion of P ch. 2 (P 2.15, 2.19) partitioned into free (f) and prescribed (p)
joints,

    M_ff q̈_f = τ_f + τ_passive,f − M_fp q̈_p − h_f,      h = C(q, q̇) + G(q),

solved here through Pinocchio as b = RNEA(q, q̇, [0, q̈_p]) = M_·p q̈_p + h and
M_ff q̈_f = τ_f + τ_passive,f − b_f (CRBA's M_ff, a Cholesky-free ``numpy.linalg.solve``).
The torque the motion needs at the prescribed joints is the inverse dynamics of the whole
motion (:func:`required_torque`), with OpenSim's inverse-dynamics semantics: the net
generalized force the actuators must supply, τ_ID = M q̈ + C + G − τ_passive(q, q̇) — the
passive ligaments and dampers of the model are counted (they help or resist), the muscles are
not (like OpenSim's ID with muscles excluded): the prescription's own "motor" torque is
τ_ID − τ_muscle.

Functions (one per prescribed joint):

* ``sigmoid`` — the seed's sigmoidal joint angle (P 2.3.1, Appendix C; bell-shaped velocity):
  the logistic q(t) = q0 + A σ((t − t_c)/s), σ(x) = 1/(1 + e^(−x)), centred at
  t_c = start_time + duration/2 with s = duration / (2 ln 19), so that the motion covers 5 % to
  95 % of the amplitude A between start_time and start_time + duration. Its velocity peaks at
  t_c with A/(4 s) = 1.472 A/duration (60° over 0.2 s: 442 deg/s; P reads ≈ 400 deg/s off its
  Fig. 2.11). The seed does not print its sigmoid; this form is chosen. q0 (``start``) is the
  angle before the motion, the lower asymptote.
* ``minimum_jerk`` — the quintic of least jerk between two rests (Flash & Hogan 1985):
  q(t) = q0 + A (10 τ³ − 15 τ⁴ + 6 τ⁵), τ = (t − start_time)/duration clipped to [0, 1].
  Exactly at rest before ``start_time`` and after ``start_time + duration`` (q̇ = q̈ = 0 there,
  C² at both ends), so a motion has a sharp onset: what a stretch-reflex latency is measured
  from (scenario ``arm-stretch-reflex``). Peak velocity 1.875 A/duration at mid-motion.
* ``constant`` — hold q = ``start`` (q̇ = q̈ = 0).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from neuromuscular_common.parameters import ParameterError, check_known_names

from .passive_joints import passive_torques
from .rigid_body import RigidBody, inverse_dynamics, mass_matrix

SIGMOID_SPAN = 2.0 * math.log(19.0)
"""duration / s of the logistic: the 5 %–95 % rise time in units of its scale s."""

FUNCTIONS = ("constant", "sigmoid", "minimum_jerk")
"""The prescribed functions a joint can follow."""


def _logistic(x: float) -> float:
    """σ(x) = 1/(1 + e^(−x)), without overflow for large |x|."""
    if x >= 0.0:
        return 1.0 / (1.0 + math.exp(-x))
    e = math.exp(x)
    return e / (1.0 + e)


@dataclass(frozen=True)
class Sigmoid:
    """The logistic joint angle of P 2.3.1 / Appendix C (module docstring): ``start`` and
    ``amplitude`` in rad, ``start_time`` and ``duration`` (5 %–95 % rise) in s."""

    start_time: float
    duration: float
    start: float
    amplitude: float

    @property
    def scale(self) -> float:
        """s of the logistic, s."""
        return self.duration / SIGMOID_SPAN

    @property
    def peak_velocity(self) -> float:
        """A / (4 s), rad/s, at t_c = start_time + duration/2."""
        return self.amplitude / (4.0 * self.scale)

    def __call__(self, t: float) -> tuple[float, float, float]:
        """(q, q̇, q̈) at time t: q0 + A σ, A σ(1 − σ)/s, A σ(1 − σ)(1 − 2σ)/s²."""
        s = self.scale
        sig = _logistic((t - self.start_time - 0.5 * self.duration) / s)
        slope = sig * (1.0 - sig)
        return (self.start + self.amplitude * sig, self.amplitude * slope / s,
                self.amplitude * slope * (1.0 - 2.0 * sig) / (s * s))


@dataclass(frozen=True)
class MinimumJerk:
    """The minimum-jerk quintic (module docstring): from ``start`` at ``start_time`` to
    ``start + amplitude`` at ``start_time + duration`` (rad, s), at rest outside."""

    start_time: float
    duration: float
    start: float
    amplitude: float

    def __call__(self, t: float) -> tuple[float, float, float]:
        """(q, q̇, q̈) at time t: q0 + A p(τ), A p'(τ)/T, A p''(τ)/T², p = 10τ³ − 15τ⁴ + 6τ⁵."""
        tau = (t - self.start_time) / self.duration
        if tau <= 0.0:
            return self.start, 0.0, 0.0
        if tau >= 1.0:
            return self.start + self.amplitude, 0.0, 0.0
        T, A = self.duration, self.amplitude
        p = tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau * tau)
        dp = 30.0 * tau * tau * (1.0 - tau) ** 2
        ddp = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
        return self.start + A * p, A * dp / T, A * ddp / (T * T)


@dataclass(frozen=True)
class Constant:
    """Hold the joint at ``start`` rad."""

    start: float

    def __call__(self, t: float) -> tuple[float, float, float]:
        """(q, 0, 0)."""
        return self.start, 0.0, 0.0


@dataclass(frozen=True)
class PrescribedMotion:
    """Which joints are prescribed (indices into the plant's joint order) and their functions."""

    joint_names: tuple[str, ...]
    indices: np.ndarray
    functions: tuple[Sigmoid | MinimumJerk | Constant, ...]
    free: np.ndarray

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q_p, q̇_p, q̈_p) of the prescribed joints at time t, in ``joint_names`` order."""
        values = np.array([f(t) for f in self.functions], dtype=np.float64).reshape(-1, 3)
        return values[:, 0], values[:, 1], values[:, 2]

    def impose(self, t: float, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) with the prescribed joints' entries replaced by their functions at t."""
        qp, vp, _ = self.at(t)
        q, qd = np.array(q, dtype=np.float64), np.array(qd, dtype=np.float64)
        q[self.indices], qd[self.indices] = qp, vp
        return q, qd

    def check_run(self, duration: float) -> None:
        """A motion that starts at or after the end of the run (``duration`` s) is an error."""
        for name, f in zip(self.joint_names, self.functions):
            if isinstance(f, (Sigmoid, MinimumJerk)) and f.start_time >= duration:
                raise ParameterError(
                    f"parameter 'prescribed_start_time' = {f.start_time} for joint {name!r} is "
                    f"not before the end of the run (duration = {duration} s)")


def prescribed_motion(joint_names: Sequence[str], prescribed_joints: Sequence[str],
                      functions: Sequence[str], start_time: Sequence[float],
                      duration: Sequence[float], start: Sequence[float],
                      amplitude: Sequence[float]) -> PrescribedMotion | None:
    """The prescription of the plant parameters ``prescribed_*`` (parallel lists, one entry per
    prescribed joint), or None when ``prescribed_joints`` is [''] / empty (then the others must
    be left at their defaults). Raises ParameterError naming the parameter and value."""
    joints = [j for j in prescribed_joints if j]
    lists = {"prescribed_function": list(functions), "prescribed_start_time": list(start_time),
             "prescribed_duration": list(duration), "prescribed_start": list(start),
             "prescribed_amplitude": list(amplitude)}
    if not joints:
        given = [n for n, v in lists.items() if v not in ([""], [0.0], [])]
        if given:
            raise ParameterError(f"parameter(s) {given} given but 'prescribed_joints' is empty")
        return None
    if len(joints) != len(prescribed_joints):
        raise ParameterError(f"parameter 'prescribed_joints' = {list(prescribed_joints)} has an "
                             "empty name")
    check_known_names("prescribed_joints", joints, joint_names, "the plant's joints")
    for name, values in lists.items():
        if len(values) != len(joints):
            raise ParameterError(f"parameter '{name}' has {len(values)} values, expected "
                                 f"{len(joints)} (one per prescribed joint {joints})")
    built = []
    for i, joint in enumerate(joints):
        kind = lists["prescribed_function"][i]
        if kind not in FUNCTIONS:
            raise ParameterError(f"parameter 'prescribed_function' = {kind!r} for joint "
                                 f"{joint!r} must be one of {list(FUNCTIONS)}")
        if kind == "constant":
            built.append(Constant(float(start[i])))
            continue
        if not duration[i] > 0.0:
            raise ParameterError(f"parameter 'prescribed_duration' = {duration[i]} for joint "
                                 f"{joint!r} must be > 0 (the {kind}'s rise time, s)")
        if start_time[i] < 0.0:
            raise ParameterError(f"parameter 'prescribed_start_time' = {start_time[i]} for "
                                 f"joint {joint!r} must be >= 0 s")
        motion = MinimumJerk if kind == "minimum_jerk" else Sigmoid
        built.append(motion(float(start_time[i]), float(duration[i]), float(start[i]),
                            float(amplitude[i])))
    index = {n: k for k, n in enumerate(joint_names)}
    indices = np.array([index[j] for j in joints], dtype=int)
    free = np.array([k for k in range(len(joint_names)) if k not in set(indices.tolist())],
                    dtype=int)
    return PrescribedMotion(tuple(joints), indices, tuple(built), free)


def partitioned_acceleration(rb: RigidBody, motion: PrescribedMotion, t: float,
                             q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """q̈ of every joint at time t: q̈_p = the functions' second derivatives, q̈_f from
    M_ff q̈_f = τ_f + τ_passive,f − M_fp q̈_p − h_f (module docstring), with (q, q̇) whose
    prescribed entries are the functions' values at t. ``rb.passive`` gives τ_passive."""
    _, _, ap = motion.at(t)
    a = np.zeros(len(q))
    a[motion.indices] = ap
    f = motion.free
    if f.size:
        b = inverse_dynamics(rb, q, qd, a)          # M_.p q̈_p + h
        m = mass_matrix(rb, q)
        rhs = np.asarray(tau, dtype=np.float64)[f] + passive_torques(q, qd, rb.passive)[f] - b[f]
        a[f] = np.linalg.solve(m[np.ix_(f, f)], rhs)
    return a


def required_torque(rb: RigidBody, q: np.ndarray, qd: np.ndarray,
                    qdd: np.ndarray) -> np.ndarray:
    """τ_ID = M q̈ + C + G − τ_passive(q, q̇) (RNEA): OpenSim's inverse dynamics with the
    model's ligaments and dampers counted and the muscles excluded (module docstring)."""
    return inverse_dynamics(rb, q, qd, qdd) - passive_torques(q, qd, rb.passive)
