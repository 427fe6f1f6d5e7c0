"""The straight joint-crossing segments of a model's muscle paths, for the path surrogates.

Used by ``fit_paths.py`` (numpy only): reads the .osim with ``arm_dynamics.osim`` (the
project's own kinematics) and writes the ``kinematics`` block of the coefficients JSON that
``muscle_model.path_kinematics.SegmentKinematics`` evaluates: the moving bodies (welded
bodies folded into their moving ancestor, whose frame their points are then given in) and,
per muscle, the segments between consecutive fixed path points (conditional points skipped)
whose bodies move relative to each other.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "ros2_ws" / "src" / "arm_dynamics"))
from arm_dynamics.osim import joint_frame_transforms, homogeneous, load_osim, rotation_about  # noqa: E402


def moving_bodies(model, coordinates: list[str], osim_path: str | Path = "<model>"):
    """(bodies, base): the ``bodies`` list of the kinematics block (moving bodies in tree
    order) and, per body name, (index of its moving ancestor, −1: ground; 4×4 transform from
    the body's frame to that ancestor's) — welded bodies folded into their moving ancestor."""
    base: dict[str, tuple[int, np.ndarray]] = {model.ground: (-1, np.eye(4))}
    bodies: list[dict] = []
    pending = list(model.joints)
    while pending:
        progressed = False
        for j in list(pending):
            if j.parent_body not in base:
                continue
            pending.remove(j)
            progressed = True
            parent, t_parent = base[j.parent_body]
            x_pf, x_bm = joint_frame_transforms(j)
            rotations, translation = [], np.zeros(3)
            fixed_rot = np.eye(3)
            for ax in j.transform:
                if ax.kind == "translation":
                    if ax.coordinate is not None:
                        raise ValueError(f"{osim_path}: {j.name} has a coordinate translation")
                    translation += ax.offset * ax.axis / np.linalg.norm(ax.axis)
                else:
                    if ax.coordinate is None and ax.offset == 0.0:
                        continue
                    rotations.append({"axis": (ax.axis / np.linalg.norm(ax.axis)).tolist(),
                                      "coordinate": None if ax.coordinate is None
                                      else coordinates.index(ax.coordinate),
                                      "slope": float(ax.slope), "offset": float(ax.offset)})
                    fixed_rot = fixed_rot @ rotation_about(ax.axis, ax.offset)
            if all(r["coordinate"] is None for r in rotations):   # a weld (or constant joint)
                base[j.child_body] = (parent, t_parent @ x_pf @ homogeneous(fixed_rot, translation)
                                      @ np.linalg.inv(x_bm))
                continue
            bodies.append({"name": j.child_body, "parent": parent,
                           "before": (t_parent @ x_pf).tolist(),
                           "after": np.linalg.inv(x_bm).tolist(),
                           "rotations": rotations, "translation": translation.tolist()})
            base[j.child_body] = (len(bodies) - 1, np.eye(4))
        if not progressed:
            raise ValueError(f"{osim_path}: joints not connected to ground")
    return bodies, base


def segment_kinematics(osim_path: str | Path, coordinates: list[str],
                       muscles: list[str], skip: tuple[str, ...] = ()) -> tuple[dict, list[list[int]]]:
    """({"bodies", "segments"}, per muscle the indices of its segments) of the model at
    ``osim_path``; ``coordinates`` and ``muscles`` in the surrogate's order; muscles in
    ``skip`` (whose whole path is computed exactly with its wrap, ``path_wraps.py``) get none."""
    model = load_osim(osim_path)
    bodies, base = moving_bodies(model, coordinates, osim_path)
    by_name = {m.name: m for m in model.muscles}
    segments: list[list] = []
    per_muscle: list[list[int]] = []
    for name in muscles:
        if name in skip:
            per_muscle.append([])
            continue
        fixed = [p for p in by_name[name].path_points if p.kind == "PathPoint"]
        mine = []
        for a, b in zip(fixed[:-1], fixed[1:]):
            (ia, ta), (ib, tb) = base[a.body], base[b.body]
            if ia == ib:
                continue
            pa = (ta @ np.append(a.location, 1.0))[:3]
            pb = (tb @ np.append(b.location, 1.0))[:3]
            mine.append(len(segments))
            segments.append([ia, pa.tolist(), ib, pb.tolist()])
        per_muscle.append(mine)
    return {"bodies": bodies, "segments": segments}, per_muscle
