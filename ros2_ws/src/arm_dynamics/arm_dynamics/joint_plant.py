"""What every plant kind gives the plant node and the in-process runner (ROS-free).

A plant has ``joint_names``, ``outputs`` (extra per-step outputs,
:class:`neuromuscular_common.outputs.Output`), ``output_values(q, q̇, τ)``, and

* ``step(q, q̇, τ, dt, t)`` — advance the state from time t by dt with τ held;
* ``initial_state(q, q̇)`` — the state at t = 0 from the node's ``initial_position`` /
  ``initial_velocity`` (a plant with prescribed joints imposes their functions);
* ``joint_effort(t, q, q̇, τ)`` — the JointState effort published with the state of time t,
  τ being the torque that acted over the step into it (default: τ itself);
* ``check_run(duration)`` — reject parameters that make no sense for a run of that length.

:class:`JointPlant` gives the defaults of a time-invariant plant without prescribed joints.
"""
from __future__ import annotations

import numpy as np


class JointPlant:
    """Defaults of the plant interface (module docstring); subclasses define ``step``."""

    joint_names: tuple[str, ...] = ()
    outputs: tuple = ()

    def step(self, q: np.ndarray, qd: np.ndarray, torque: np.ndarray, dt: float,
             t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Advance (q, q̇) from time t by dt s with the torque held."""
        raise NotImplementedError

    def initial_state(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) at t = 0: the given ones."""
        return np.asarray(q, dtype=np.float64), np.asarray(qd, dtype=np.float64)

    def joint_effort(self, t: float, q: np.ndarray, qd: np.ndarray,
                     torque: np.ndarray) -> np.ndarray:
        """The published effort at time t: the torque that acted over the step into (q, q̇)."""
        return torque

    def check_run(self, duration: float) -> None:
        """Nothing to check for a time-invariant plant."""
