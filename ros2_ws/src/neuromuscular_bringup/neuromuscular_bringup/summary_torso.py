"""The summary of a torso run (K ch. 3 and 5), read from its bag."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from neuromuscular_common import topics

from .bag_io import open_bag, read_arrays, read_joint_states
from .bag_io import topics as bag_topics


def is_torso_bag(bag_path: Path | str) -> bool:
    return topics.PLANT_REACTION in bag_topics(open_bag(bag_path))


def torso_summary(bag_path: Path | str) -> dict[str, Any]:
    """Final and extreme values of a torso bag (every topic it holds)."""
    bag = open_bag(bag_path)
    present = bag_topics(bag)
    js = read_joint_states(bag, topics.JOINT_STATES)
    reaction = read_arrays(bag, topics.PLANT_REACTION).values[:, 0, :]
    constraint = read_arrays(bag, topics.PLANT_CONSTRAINT)
    tau = constraint.values[:, 0, 0]
    out: dict[str, Any] = {
        "duration": float(js.times_s[-1]),
        "final_angle": js.position[-1].tolist(),
        "min_angle": js.position.min(axis=0).tolist(),
        "max_angle": js.position.max(axis=0).tolist(),
        "max_abs_rate": np.abs(js.velocity).max(axis=0).tolist(),
        "final_reaction": reaction[-1].tolist(),
        "max_stop_torque": float(tau.max()),
        "contact_fraction": float(constraint.values[:, 0, 1].mean()),
    }
    if topics.CNS_LYAPUNOV in present:
        v = read_arrays(bag, topics.CNS_LYAPUNOV).values[:, 0, :]
        out.update(V_initial=float(v[0, 0]), V_final=float(v[-1, 0]), max_V_dot=float(v[:, 1].max()))
    if topics.MUSCLE_STATE in present:
        state = read_arrays(bag, topics.MUSCLE_STATE)
        force = state.values[:, :, state.fields.index("force")]
        length = state.values[:, :, state.fields.index("fibre_length")]
        out["muscles"] = {m: {"max_force": float(force[:, i].max()),
                              "final_force": float(force[-1, i]),
                              "initial_length": float(length[0, i]),
                              "final_length": float(length[-1, i])}
                          for i, m in enumerate(state.entities)}
    return out


def torso_table(summary: dict[str, Any]) -> str:
    f = lambda v: "[" + ", ".join(f"{x:+.4f}" for x in v) + "]"  # noqa: E731
    lines = [f"run {summary['duration']:.3f} s: final θ {f(summary['final_angle'])} rad, "
             f"min θ {f(summary['min_angle'])}, max |θ̇| {f(summary['max_abs_rate'])} rad/s",
             f"final base reaction {f(summary['final_reaction'])} N (inertial x, y up, z); "
             f"max stop torque {summary['max_stop_torque']:.2f} N m, in contact "
             f"{100 * summary['contact_fraction']:.0f} % of the steps"]
    if "V_initial" in summary:
        lines.append(f"V {summary['V_initial']:.4f} → {summary['V_final']:.3e} J, "
                     f"max V̇ {summary['max_V_dot']:.3e} W")
    if "muscles" in summary:
        lines.append(f"{'muscle':<22}{'F max (N)':>11}{'F end (N)':>11}{'L0 (m)':>9}{'L end (m)':>11}")
        for m, d in summary["muscles"].items():
            lines.append(f"{m:<22}{d['max_force']:>11.2f}{d['final_force']:>11.2f}"
                         f"{d['initial_length']:>9.4f}{d['final_length']:>11.4f}")
    return "\n".join(lines)
