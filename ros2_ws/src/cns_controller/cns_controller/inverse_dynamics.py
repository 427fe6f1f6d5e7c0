"""Inverse dynamics of a joint trajectory (P 2.15), with OpenSim's coordinate processing.

P 2.15: τ = M(q) q̈ + C(q, q̇) + G(q), per time sample, by Pinocchio's RNEA
(:func:`arm_dynamics.rigid_body.inverse_dynamics`). P 2.3.3 (P 2.2) low-passes the joint
angles at 6 Hz, zero phase, before muscle control; q̇ and q̈ then come from a spline of the
filtered angles. To compare like for like with OpenSim's InverseDynamicsTool and
AnalyzeTool/StaticOptimization (``lowpass_cutoff_frequency_for_coordinates`` = 6 in the arm26
setups), this module reproduces their processing:

* :func:`opensim_lowpass` — OpenSim's ``Storage::pad(N/2)`` then ``Signal::LowpassIIR``: the
  signal is extended at both ends by N/2 samples reflected through the end value (odd
  reflection: value and slope kept), then filtered by a 3rd-order Butterworth low-pass
  (bilinear transform with pre-warping, the coefficients of ``scipy.signal.butter(3, …)``)
  forwards and backwards (zero phase, the magnitude squared: −6 dB at the cutoff), the first
  three output samples of each pass being the input's (OpenSim's start-up);
* :func:`spline_kinematics` — OpenSim's ``GCVSplineSet(5, …)`` with zero error variance is an
  interpolating quintic spline of the (padded, filtered) samples; q̇ and q̈ are its
  derivatives. Here: ``scipy.interpolate.make_interp_spline(k=5)`` with the natural end
  conditions of a degree-5 smoothing spline (3rd and 4th derivatives 0); the padding keeps
  the ends away from the kept samples.

Units: t s, q rad, q̇ rad/s, q̈ rad/s², τ N·m; arrays (T, n_coordinates), coordinate order.
"""
from __future__ import annotations

import math

import numpy as np

from arm_dynamics.passive_joints import passive_torques
from arm_dynamics.rigid_body import RigidBody, inverse_dynamics

#: P 2.2 / P 2.3.3: joint angles low-passed at 6 Hz (OpenSim's tools use the same here).
CUTOFF_HZ = 6.0


def butterworth3(dt: float, cutoff: float) -> tuple[np.ndarray, np.ndarray]:
    """(b, a) of OpenSim's 3rd-order Butterworth low-pass (``Signal::LowpassIIR``) for the
    sample interval ``dt`` s and cutoff Hz: w = tan(π f_c dt) (pre-warped), bilinear."""
    if cutoff >= 0.5 / dt:
        raise ValueError(f"cutoff {cutoff} Hz is not below the Nyquist frequency {0.5 / dt} Hz")
    w = math.tan(math.pi * cutoff * dt)
    w2, w3 = w * w, w * w * w
    d = (w + 1.0) * (w2 + w + 1.0)
    b = np.array([w3, 3.0 * w3, 3.0 * w3, w3]) / d
    a = np.array([1.0, (3 * w3 + 2 * w2 - 2 * w - 3) / d, (3 * w3 - 2 * w2 - 2 * w + 3) / d,
                  (w - 1.0) * (w2 - w + 1.0) / d])
    return b, a


def _recursive_pass(x: np.ndarray, b: np.ndarray, a: np.ndarray) -> np.ndarray:
    """One causal pass of the 3rd-order filter along axis 0, the first 3 samples copied:
    y[i] = Σ b_j x[i−j] − Σ a_j y[i−j] for i ≥ 3 (``scipy.signal.lfilter`` started from the
    state of those copied samples, ``lfiltic``)."""
    from scipy.signal import lfilter, lfiltic  # in the function: ~1 s to import
    y = np.array(x, dtype=float)
    if len(x) <= 3:
        return y
    flat = y.reshape(len(y), -1)
    for c in range(flat.shape[1]):
        zi = lfiltic(b, a, flat[2::-1, c], flat[2::-1, c])
        flat[3:, c] = lfilter(b, a, flat[3:, c], zi=zi)[0]
    return flat.reshape(y.shape)


def pad_reflect(x: np.ndarray, n_pad: int) -> np.ndarray:
    """OpenSim's ``Signal::Pad``: n_pad samples before and after, the signal reflected about
    its end samples and negated about their values (2 x_0 − x_k; 2 x_N−1 − x_N−1−k)."""
    x = np.asarray(x, dtype=float)
    if not 0 <= n_pad < len(x):
        raise ValueError(f"pad {n_pad} must be in [0, {len(x)})")
    if n_pad == 0:
        return x.copy()
    before = 2.0 * x[0] - x[n_pad:0:-1]
    after = 2.0 * x[-1] - x[-2:-2 - n_pad:-1]
    return np.concatenate([before, x, after])


def opensim_lowpass(x: np.ndarray, dt: float, cutoff: float = CUTOFF_HZ,
                    pad: int | None = None) -> tuple[np.ndarray, int]:
    """Zero-phase 3rd-order Butterworth low-pass of OpenSim's tools, along axis 0.

    ``x``: (T, …) uniformly sampled at ``dt`` s. Pads by ``pad`` samples (default T // 2, as
    OpenSim) at each end (:func:`pad_reflect`), filters forwards then backwards. Returns
    (the padded filtered signal (T + 2 pad, …), pad) — OpenSim keeps the padding for its
    spline; ``y[pad:pad + T]`` are the filtered samples.
    """
    x = np.asarray(x, dtype=float)
    n_pad = len(x) // 2 if pad is None else int(pad)
    padded = pad_reflect(x, n_pad)
    b, a = butterworth3(dt, cutoff)
    forward = _recursive_pass(padded, b, a)
    return _recursive_pass(forward[::-1], b, a)[::-1], n_pad


def _natural_ends(q: np.ndarray) -> list[tuple[int, np.ndarray]]:
    """The end conditions q''' = q'''' = 0, one value per coordinate (q: (T, …))."""
    zero = np.zeros(np.shape(q)[1:])
    return [(3, zero), (4, zero)]


def spline_kinematics(t: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, q̇, q̈) at the times ``t`` from the interpolating quintic spline through (t, q)."""
    q = np.asarray(q, dtype=float)
    bc = _natural_ends(q)
    from scipy.interpolate import make_interp_spline
    spline = make_interp_spline(np.asarray(t, dtype=float), q, k=5,
                                bc_type=(bc, bc), axis=0)
    return spline(t), spline(t, 1), spline(t, 2)


def filtered_kinematics(t: np.ndarray, q: np.ndarray, cutoff: float | None = CUTOFF_HZ
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, q̇, q̈) at ``t`` (T,), from angles q (T, n) rad sampled uniformly: low-passed at
    ``cutoff`` Hz (:func:`opensim_lowpass`; None: not filtered), then the quintic spline's
    values and derivatives (:func:`spline_kinematics`) — OpenSim's ID/SO processing."""
    t = np.asarray(t, dtype=float)
    dt = float(np.mean(np.diff(t)))
    if not np.allclose(np.diff(t), dt, rtol=1e-4, atol=0.0):
        raise ValueError("filtered_kinematics needs uniformly sampled times")
    if cutoff is None:
        return spline_kinematics(t, q)
    padded, n_pad = opensim_lowpass(q, dt, cutoff)
    tp = t[0] + dt * np.arange(-n_pad, len(t) + n_pad)
    qf, qd, qdd = spline_kinematics(tp, padded)
    keep = slice(n_pad, n_pad + len(t))
    return qf[keep], qd[keep], qdd[keep]


def inverse_dynamics_torques(rb: RigidBody, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
                             passive: bool = False) -> np.ndarray:
    """τ (T, n) N·m of P 2.15 at every sample; ``passive``: minus the plant's passive joint
    torques (ligaments, dampers, ``rb.passive``), i.e. what the actuators must add to them
    (OpenSim ID semantics: the model's passive forces counted, muscles excluded)."""
    q, qd, qdd = (np.atleast_2d(np.asarray(v, dtype=float)) for v in (q, qd, qdd))
    tau = np.array([inverse_dynamics(rb, q[k], qd[k], qdd[k]) for k in range(len(q))])
    if passive:
        tau -= np.array([passive_torques(q[k], qd[k], rb.passive) for k in range(len(q))])
    return tau


class JointTrajectory:
    """A reference joint trajectory q(t) with q̇, q̈ at any time (the CMC's q_exp, P 2.16).

    Built from uniformly sampled angles (e.g. inverse kinematics at the capture's rate) by
    :meth:`from_samples`: low-passed like OpenSim's tools (:func:`opensim_lowpass`, 6 Hz by
    default, P 2.3.3), then the interpolating quintic spline of the padded filtered samples
    (:func:`spline_kinematics`), evaluated between the first and last sample times (held
    outside them with zero velocity and acceleration).
    """

    def __init__(self, t: np.ndarray, spline, t_start: float, t_end: float) -> None:
        self.t = np.asarray(t, dtype=float)
        self._spline = spline
        self.start, self.end = float(t_start), float(t_end)

    @classmethod
    def from_samples(cls, t: np.ndarray, q: np.ndarray,
                     cutoff: float | None = CUTOFF_HZ) -> "JointTrajectory":
        from scipy.interpolate import make_interp_spline
        t = np.asarray(t, dtype=float)
        dt = float(np.mean(np.diff(t)))
        if cutoff is None:
            tp, qp = t, np.asarray(q, dtype=float)
        else:
            qp, n_pad = opensim_lowpass(q, dt, cutoff)
            tp = t[0] + dt * np.arange(-n_pad, len(t) + n_pad)
        bc = _natural_ends(np.asarray(qp))
        return cls(t, make_interp_spline(tp, qp, k=5, bc_type=(bc, bc), axis=0), t[0], t[-1])

    def at(self, time: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q̇, q̈) at ``time`` (scalar → (n,), array (T,) → (T, n))."""
        tc = np.clip(np.asarray(time, dtype=float), self.start, self.end)
        inside = ((np.asarray(time) >= self.start) & (np.asarray(time) <= self.end))
        inside = np.asarray(inside, dtype=float)[..., None] if np.ndim(time) else float(inside)
        return self._spline(tc), inside * self._spline(tc, 1), inside * self._spline(tc, 2)
