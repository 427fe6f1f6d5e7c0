"""Check OpenSim's multi-object wrapping reimplemented in numpy against held-out OpenSim samples.

Builds, per pose, each named muscle's path points and wrap objects (WrapEllipsoids and
WrapCylinders, in the PathWrapSet's order) in world coordinates from the model's own
kinematics (the coefficients file's ``kinematics`` block) and the .osim, and evaluates
``muscle_model.path_multiwrap.path_length`` (OpenSim's GeometryPath::applyWrapObjects, one
pose at a time).

Usage: ``python tools/opensim/multi_wrap_check.py limblab-monkey-arm bicep_lh bicep_sh``:
the length and moment-arm (central difference, 1e-6 rad) errors against the held-out set on
its self-consistent poses, printed in mm.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "ros2_ws" / "src" / "muscle_model"))
sys.path.insert(0, str(REPO / "ros2_ws" / "src" / "arm_dynamics"))
sys.path.insert(0, str(REPO / "ros2_ws" / "src" / "neuromuscular_common"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from arm_dynamics.osim import homogeneous, load_osim, rotation_xyz_body_fixed  # noqa: E402
from muscle_model.path_kinematics import SegmentKinematics  # noqa: E402
from muscle_model.path_surrogate import DATA_DIR  # noqa: E402
from muscle_model.path_multiwrap import path_length, path_lengths  # noqa: E402
from path_segments import moving_bodies  # noqa: E402
from path_wraps import read_path_wraps, read_wrap_objects  # noqa: E402

MODELS = {"limblab-monkey-arm": REPO / "models" / "limblab-monkey-arm" / "monkeyArm_current.osim"}
HELDOUT = REPO / "ros2_ws" / "src" / "muscle_model" / "test" / "data" / "paths"
class MultiWrapPaths:
    """Per-pose l_MT of named muscles of a model with all their wrap objects (module doc)."""

    def __init__(self, model: str, muscles: list[str]) -> None:
        data = json.loads((DATA_DIR / f"{model}.json").read_text())
        self.coordinates = data["coordinates"]
        self.kin = SegmentKinematics(data["kinematics"], len(self.coordinates))
        osim = MODELS[model]
        m = load_osim(osim)
        _, base = moving_bodies(m, self.coordinates, osim)
        objs = read_wrap_objects(osim)
        wraps = read_path_wraps(osim)
        by_name = {x.name: x for x in m.muscles}
        self.paths = []
        for name in muscles:
            pts = []
            for p in by_name[name].path_points:
                if p.kind != "PathPoint":
                    raise ValueError(f"{name}: path point kind {p.kind} not handled")
                b, t = base[p.body]
                pts.append((b + 1, (t @ np.append(p.location, 1.0))[:3]))
            ob = []
            for w in wraps[name]:
                if w["range"] != [-1, -1]:
                    raise ValueError(f"{name}: wrap range {w['range']} not handled")
                e = objs[w["object"]]
                b, t_body = base[e["body"]]
                t = t_body @ homogeneous(rotation_xyz_body_fixed(np.asarray(e["rotation"])),
                                         np.asarray(e["translation"]))
                ob.append((e, b + 1, t, w["method"]))
            self.paths.append((pts, ob))

    def inputs(self, q: np.ndarray, velocity_of: int | None = None, h: float = 1e-30):
        """Per muscle, the (points (n, N, 3), objects) of ``path_multiwrap.path_lengths`` at
        poses q (n, n_coords); with ``velocity_of`` = j, complex-stepped by i h along
        ∂/∂q_j (points' velocities Σ_k rates_kj ω_k × (x − o_k), objects' frames rotating
        with their bodies)."""
        rot, pos, omega, point = self.kin.body_frames(np.atleast_2d(q))
        n = rot.shape[0]
        out = []

        def moved(x, b):       # x (n, 3) on body b: x + i h ∂x/∂q_j
            if velocity_of is None:
                return x
            rates = self.kin.rates[b, :, velocity_of]
            v = np.einsum("npi,p->ni", np.cross(omega, x[:, None, :] - point), rates)
            return x + 1j * h * v

        for pts, ob in self.paths:
            world = np.stack([moved(np.einsum("nij,j->ni", rot[:, b], x) + pos[:, b], b)
                              for b, x in pts], axis=1)
            objects = []
            for e, b, t, method in ob:
                r = rot[:, b] @ t[:3, :3]
                o = np.einsum("nij,j->ni", rot[:, b], t[:3, 3]) + pos[:, b]
                if velocity_of is not None:
                    rates = self.kin.rates[b, :, velocity_of]
                    big = np.einsum("npi,p->ni", omega, rates)
                    skew = np.zeros((n, 3, 3))
                    skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -big[:, 2], big[:, 1], -big[:, 0]
                    skew[:, 1, 0], skew[:, 2, 0], skew[:, 2, 1] = big[:, 2], -big[:, 1], big[:, 0]
                    r = r + 1j * h * (skew @ r)
                    o = moved(o, b)
                objects.append((e, r, o, method))
            out.append((world, objects))
        return out

    def lengths_vectorized(self, q: np.ndarray) -> np.ndarray:
        return np.stack([path_lengths(w, o) for w, o in self.inputs(q)], axis=1)

    def lengths(self, q: np.ndarray) -> np.ndarray:
        rot, pos, _, _ = self.kin.body_frames(np.atleast_2d(q))
        out = np.zeros((rot.shape[0], len(self.paths)))
        for n in range(rot.shape[0]):
            for j, (pts, ob) in enumerate(self.paths):
                world = [rot[n, b] @ x + pos[n, b] for b, x in pts]
                objects = []
                for e, b, t, method in ob:
                    tw = np.eye(4)
                    tw[:3, :3] = rot[n, b] @ t[:3, :3]
                    tw[:3, 3] = rot[n, b] @ t[:3, 3] + pos[n, b]
                    objects.append((e, tw, method))
                out[n, j] = path_length(world, objects)
        return out


def main(argv):
    model, muscles = argv[0], argv[1:]
    paths = MultiWrapPaths(model, muscles)
    with np.load(HELDOUT / f"{model}_heldout.npz") as d:
        data = {k: d[k] for k in d.files}
    names = list(data["muscles"])
    q = data["poses"]
    lengths = paths.lengths(q)
    h = 1e-6
    for j, name in enumerate(muscles):
        m = names.index(name)
        ok = data["consistent"][:, m]
        dl = (lengths[:, j] - data["lengths"][:, m])[ok]
        spanning = [c for c in range(q.shape[1])
                    if np.any(np.abs(data["moment_arms"][:, m, c]) > 1e-9)]
        dr = []
        for c in spanning:
            e = np.zeros(q.shape[1])
            e[c] = h
            arm = -(paths.lengths(q + e)[:, j] - paths.lengths(q - e)[:, j]) / (2 * h)
            dr.append((arm - data["moment_arms"][:, m, c])[ok])
        dr = np.concatenate(dr)
        print(f"{name}: {ok.sum()} poses; length RMS {np.sqrt(np.mean(dl ** 2)) * 1e3:.4f} "
              f"max {np.abs(dl).max() * 1e3:.4f} mm; moment arm RMS "
              f"{np.sqrt(np.mean(dr ** 2)) * 1e3:.4f} max {np.abs(dr).max() * 1e3:.4f} mm")


if __name__ == "__main__":
    main(sys.argv[1:])
