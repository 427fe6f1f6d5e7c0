"""The summary table of a forearm run (the columns of K Table 4.4), read from its bag."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from neuromuscular_common import topics

from .bag_io import open_bag, read_arrays, read_joint_states


@dataclass(frozen=True)
class ForearmSummary:
    """What K Table 4.4 reports, for every muscle, plus the peak spinal segment activity."""

    final_angle: float                  # rad
    target_angle: float                 # rad (last reference sample)
    overshoot_percent: float            # (max θ − θp)/|θp − θ0| × 100, ≤ 0 if none
    max_velocity: float                 # rad/s
    muscle_names: tuple[str, ...]
    max_force: np.ndarray               # N, per muscle
    steady_force: np.ndarray            # N, last sample
    max_spindle: np.ndarray             # per muscle
    steady_spindle: np.ndarray
    peak_activity: dict[str, tuple[float, str, float]]  # kind -> (imp/s, segment, time s)
    duration: float

    def table(self) -> str:
        lines = [f"final angle {self.final_angle:.4f} rad (target {self.target_angle:.4f}, "
                 f"overshoot {max(self.overshoot_percent, 0.0):.2f} %), "
                 f"max velocity {self.max_velocity:.3f} rad/s, run {self.duration:.3f} s",
                 f"{'muscle':<12}{'F max (N)':>11}{'F ss (N)':>11}{'MS max':>11}{'MS ss':>11}"]
        for i, name in enumerate(self.muscle_names):
            lines.append(f"{name:<12}{self.max_force[i]:>11.2f}{self.steady_force[i]:>11.2f}"
                         f"{self.max_spindle[i]:>11.2e}{self.steady_spindle[i]:>11.2e}")
        for kind, (value, segment, t) in self.peak_activity.items():
            lines.append(f"peak {kind:<3} segment activity {value:8.2f} imp/s in {segment} at {t:.3f} s")
        return "\n".join(lines)

    def as_dict(self) -> dict[str, Any]:
        return {"final_angle": self.final_angle, "target_angle": self.target_angle,
                "overshoot_percent": self.overshoot_percent, "max_velocity": self.max_velocity,
                "muscles": {m: {"max_force": float(self.max_force[i]),
                                "steady_force": float(self.steady_force[i]),
                                "max_spindle": float(self.max_spindle[i]),
                                "steady_spindle": float(self.steady_spindle[i])}
                            for i, m in enumerate(self.muscle_names)},
                "peak_activity": {k: {"rate": v[0], "segment": v[1], "time": v[2]}
                                  for k, v in self.peak_activity.items()}}


def forearm_summary(bag_path: Path | str) -> ForearmSummary:
    bag = open_bag(bag_path)
    joints = read_joint_states(bag, topics.JOINT_STATES)
    reference = read_joint_states(bag, topics.REFERENCE_JOINT_STATES)
    state = read_arrays(bag, topics.MUSCLE_STATE)
    drive = read_arrays(bag, topics.REFLEX_DRIVE)
    theta = joints.position[:, 0]
    target = float(reference.position[-1, 0])
    span = abs(target - theta[0]) or 1.0
    force = state.values[:, :, state.fields.index("force")]
    spindle = drive.values[:, :, drive.fields.index("spindle_output")]
    peaks = {}
    spinal = read_arrays(bag, topics.SPINAL_ACTIVITY)
    for kind in topics.AFFERENT_TYPES:
        activity = spinal.values[:, :, spinal.fields.index(kind)]
        t, j = np.unravel_index(int(np.argmax(activity)), activity.shape)
        peaks[kind] = (float(activity[t, j]), spinal.entities[j], float(spinal.times_s[t]))
    return ForearmSummary(
        final_angle=float(theta[-1]), target_angle=target,
        overshoot_percent=float((np.max(theta) - target) / span * 100.0) if target >= theta[0]
        else float((target - np.min(theta)) / span * 100.0),
        max_velocity=float(np.max(np.abs(joints.velocity[:, 0]))),
        muscle_names=state.entities, max_force=force.max(axis=0), steady_force=force[-1],
        max_spindle=spindle.max(axis=0), steady_spindle=spindle[-1], peak_activity=peaks,
        duration=float(joints.times_s[-1]))
