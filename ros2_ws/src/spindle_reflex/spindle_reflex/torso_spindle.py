"""Spindles of the six torso muscles (K 5.9, Table 5.1).

    MS_i = (Ksp s_i + Bsp ṡ_i) · H_i                                             (K 5.9)

with s_i the muscle's stretch written on its plane's angle (rad,
:func:`muscle_model.torso_geometry.angular_stretch`), Ksp = 0.1546 per rad, Bsp = 0.01 s/rad
(Table 5.1; Table 5.2 varies Bsp), and H_i = 1 only on the stretched side. Stretched side: s > 0,
or s = 0 with ṡ > 0 (a muscle at its resting length being stretched). The second clause is this
project's choice: K 4.4's unit step is silent at x = 0, which would hide Bsp from a
linearization at the upright rest state, whereas K's Table 5.2 shows Bsp acting there. As in the
forearm spindle, MS is not clipped at 0 while the stretched muscle shortens fast.
"""
from __future__ import annotations

import numpy as np

#: Table 5.1 spindle gains: Ksp (1/rad) and Bsp (s/rad).
TORSO_SPINDLE_POSITION_GAIN = 0.1546
TORSO_SPINDLE_VELOCITY_GAIN = 0.01


def torso_spindle_output(stretch: np.ndarray, stretch_rate: np.ndarray,
                         position_gain: float | np.ndarray = TORSO_SPINDLE_POSITION_GAIN,
                         velocity_gain: float | np.ndarray = TORSO_SPINDLE_VELOCITY_GAIN
                         ) -> np.ndarray:
    """MS (…, 6), dimensionless, from s (rad) and ṡ (rad/s) of shape (…, 6) (K 5.9).

    ``position_gain`` Ksp and ``velocity_gain`` Bsp may be scalars or broadcastable arrays
    (per muscle, or per time step when the CNS programmes them).
    """
    s = np.asarray(stretch, dtype=np.float64)
    s_dot = np.asarray(stretch_rate, dtype=np.float64)
    stretched = (s > 0.0) | ((s == 0.0) & (s_dot > 0.0))
    return np.where(stretched, np.asarray(position_gain) * s + np.asarray(velocity_gain) * s_dot, 0.0)
