"""The CMC's reference q_exp from inverse-kinematics frames that arrive ahead of the loop.

P 2.3.3 (P 2.2) low-passes the IK angles at 6 Hz, zero phase, before muscle control, and
CMC (P 2.16) needs q_exp, q̇_exp and q̈_exp at the loop's time t. A zero-phase filter needs
samples after t. In the replay graph the bag player knows the whole recording and publishes
the marker frames ahead of the loop's sim time by a horizon H (``lookahead_s``); the IK node
turns each into a q⁰ frame as it comes. At step t this module keeps the frames up to the
first one stamped ≥ t + H (:meth:`LookaheadReference.ready` says whether they have all
arrived), takes the last ``window_s`` seconds of them, and builds the
:class:`~.inverse_dynamics.JointTrajectory` of that window (OpenSim's padded 3rd-order
Butterworth forwards and backwards, then the quintic spline; ``from_samples``).

Effect of the bounded look-ahead: inside the recording the window's edges are ≥ H after t
and ≥ window_s − H before it; the filter's impulse response at 6 Hz has decayed below 1e-3
of its peak after ≈ 0.2 s, so with the defaults (H = 0.3 s, window 1 s) q_exp differs from
the whole-recording filter by far less than the IK noise (the tests bound it). Within H of
the recording's end the window ends at the last frame, exactly as the offline filter does
(OpenSim's end padding), so the end of the trajectory is treated as offline; likewise its
start. Which frames a step uses depends only on the stamps, so the same bag gives the same
reference whatever the arrival timing (deterministic).

Units: stamps ns, angles rad.
"""
from __future__ import annotations

import numpy as np

from .inverse_dynamics import CUTOFF_HZ, JointTrajectory

#: Look-ahead of the frames over the loop's sim time, s (module doc).
DEFAULT_LOOKAHEAD_S = 0.3
#: Length of the filtered window, s (ends at the first frame ≥ t + H).
DEFAULT_WINDOW_S = 1.0
#: Frames the quintic spline and the filter padding need at least.
MIN_FRAMES = 8


def frames_due(stamps_ns: np.ndarray, t_ns: int, lookahead_ns: int) -> int:
    """How many frames (from the first) a step at ``t_ns`` needs: every frame up to and
    including the first stamped ≥ t + H (all of them near the end). The bag player
    publishes exactly these on the tick t (ROS-free, shared by the player and the
    in-process runner)."""
    stamps = np.asarray(stamps_ns, dtype=np.int64)
    return int(min(np.searchsorted(stamps, t_ns + lookahead_ns, side="left") + 1, len(stamps)))


class LookaheadReference:
    """q⁰ frames in stamp order → the filtered reference trajectory of a step (module doc).

    ``end_ns``: the stamp of the recording's last frame (the player's input; a step whose
    t + H is beyond it needs the frames up to it); ``cutoff_hz`` None: not filtered.
    """

    def __init__(self, end_ns: int, lookahead_s: float = DEFAULT_LOOKAHEAD_S,
                 window_s: float = DEFAULT_WINDOW_S, cutoff_hz: float | None = CUTOFF_HZ) -> None:
        if lookahead_s < 0 or window_s <= lookahead_s:
            raise ValueError(f"look-ahead {lookahead_s} s must be >= 0 and below the window "
                             f"{window_s} s")
        self.end_ns = int(end_ns)
        self.lookahead_ns = int(round(lookahead_s * 1e9))
        self.window_ns = int(round(window_s * 1e9))
        self.cutoff_hz = cutoff_hz
        self.stamps: list[int] = []
        self.positions: list[np.ndarray] = []
        self._cached: tuple[tuple[int, int], JointTrajectory] | None = None

    def add(self, stamp_ns: int, position: np.ndarray) -> None:
        """A q⁰ frame; frames come in increasing stamp order (a repeat is ignored)."""
        if self.stamps and stamp_ns <= self.stamps[-1]:
            if stamp_ns in self.stamps:
                return
            raise ValueError(f"reference frame at {stamp_ns * 1e-9:.4f} s arrived after the "
                             f"frame at {self.stamps[-1] * 1e-9:.4f} s (frames must be in order)")
        self.stamps.append(int(stamp_ns))
        self.positions.append(np.array(position, dtype=float))

    def _due(self, t_ns: int) -> int:
        """Frames the step needs that are here: up to the first ≥ t + H, or all."""
        return frames_due(np.array(self.stamps, dtype=np.int64), t_ns, self.lookahead_ns) \
            if self.stamps else 0

    def ready(self, t_ns: int) -> bool:
        """Every frame the step at ``t_ns`` needs has arrived."""
        if not self.stamps:
            return False
        need = min(t_ns + self.lookahead_ns, self.end_ns)
        return self.stamps[-1] >= need

    def trajectory(self, t_ns: int) -> JointTrajectory:
        """The filtered trajectory of the step's window (cached while the window is the same)."""
        if not self.ready(t_ns):
            raise ValueError(f"reference frames up to {(t_ns + self.lookahead_ns) * 1e-9:.4f} s "
                             "have not arrived")
        last = self._due(t_ns)
        stamps = np.array(self.stamps[:last], dtype=np.int64)
        first = int(np.searchsorted(stamps, stamps[-1] - self.window_ns, side="left"))
        first = max(0, min(first, last - MIN_FRAMES))
        key = (first, last)
        if self._cached is None or self._cached[0] != key:
            if last - first < MIN_FRAMES:
                raise ValueError(f"the reference has {last - first} frames, CMC needs at least "
                                 f"{MIN_FRAMES}")
            t = stamps[first:last] * 1e-9
            self._cached = (key, JointTrajectory.from_samples(
                t, np.array(self.positions[first:last]), self.cutoff_hz))
        return self._cached[1]
