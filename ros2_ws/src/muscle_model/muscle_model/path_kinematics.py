"""Straight joint-crossing segments of muscle paths, from the model's own kinematics (numpy only).

A muscle path's straight segment between a point fixed on one body and a point fixed on
another body across a joint has length |p_b(q) − p_a(q)|: smooth where the points are apart,
but a cone (|x|-like, a jump of the moment arm) where the two points pass close to each other,
as the shoulder points of the monkey arm's dorsoepitrochlearis, pectoralis and teres major do.
:class:`~muscle_model.path_surrogate.PathSurrogate` adds these lengths, computed exactly here,
to a polynomial of the rest (wrapping, and the constant within-body segments), so the
polynomial fits only the smooth remainder.

Kinematics (OpenSim's, as ``arm_dynamics.osim`` reads it): a moving body B with parent P is
placed by X_GB = X_GP · A · X_FM(q) · C, with A = X_PF (and any welds above it) and C = X_BM⁻¹
constant, X_FM = [R_1(f_1) R_2(f_2) …, p] the body-fixed rotations about unit axes u_k by
f_k = slope_k q_{c_k} + offset_k, p constant. Welded bodies are folded into their moving
ancestor by the fitting tool (points are stored in that ancestor's frame), so only moving
bodies are evaluated. Rotation k turns everything distal to it about the world axis
ω_k = R_F R_1 … R_{k−1} u_k through the world point o_k = X_GF p, so a point x distal to it
moves as ∂x/∂f_k = ω_k × (x − o_k), and for a segment v = p_b − p_a of length |v| with unit
vector e,

    e · (ω_k × (x − o_k)) = (x × e) · ω_k − e · m_k,      m_k = ω_k × o_k

(ω_k, m_k: the Plücker coordinates of the axis line), so ∂|v|/∂q_j = Σ_k slope_k [c_k = j]
([b distal to k] ((p_b × e)·ω_k − e·m_k) − [a distal to k] ((p_a × e)·ω_k − e·m_k)).

Units: q in rad, lengths in m; shapes documented per function. Everything is vectorized over
the poses (leading axis) and the segments.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _skew(u: np.ndarray) -> np.ndarray:
    """[u]× of unit axes u (..., 3): (..., 3, 3)."""
    k = np.zeros(u.shape[:-1] + (3, 3))
    k[..., 0, 1], k[..., 0, 2], k[..., 1, 2] = -u[..., 2], u[..., 1], -u[..., 0]
    k[..., 1, 0], k[..., 2, 0], k[..., 2, 1] = u[..., 2], -u[..., 1], u[..., 0]
    return k


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the last axis (3), broadcasting."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


@dataclass(frozen=True)
class MovingJoint:
    """One moving body's joint: parent index into the moving bodies (−1: fixed to ground),
    the constant rotations and translations of A (``before``) and C (``after``), the rotation
    axes (n_rot, 3) unit, their coordinate indices (−1: constant), slopes and offsets (rad),
    and X_FM's constant translation p (3,) m."""

    parent: int
    rot_before: np.ndarray
    pos_before: np.ndarray
    rot_after: np.ndarray
    pos_after: np.ndarray
    axes: np.ndarray
    coordinates: np.ndarray
    slopes: np.ndarray
    offsets: np.ndarray
    translation: np.ndarray


class SegmentKinematics:
    """Lengths of straight segments between points on moving bodies, and their gradients.

    ``data``: {"bodies": [{"name", "parent", "before", "after", "rotations": [{"axis",
    "coordinate", "slope", "offset"}], "translation"}] in tree order (parents first; parent
    −1 is the ground frame, points on it have body −1; ``before``/``after`` 4×4), "segments":
    [[body_a, [x, y, z], body_b, [x, y, z]], …]} with points in m in their body's frame and
    coordinates as indices into the model's coordinates (``n_coords`` of them)."""

    def __init__(self, data: dict, n_coords: int) -> None:
        self.n_coords = n_coords
        self.bodies = tuple(b["name"] for b in data["bodies"])
        joints = []
        for b in data["bodies"]:
            before, after = np.asarray(b["before"], float), np.asarray(b["after"], float)
            joints.append(MovingJoint(
                int(b["parent"]), before[:3, :3], before[:3, 3], after[:3, :3], after[:3, 3],
                np.asarray([r["axis"] for r in b["rotations"]], float).reshape(-1, 3),
                np.asarray([-1 if r["coordinate"] is None else r["coordinate"]
                            for r in b["rotations"]], np.int64),
                np.asarray([r["slope"] for r in b["rotations"]], float),
                np.asarray([r["offset"] for r in b["rotations"]], float),
                np.asarray(b["translation"], float)))
        self.joints = tuple(joints)
        for k, j in enumerate(self.joints):
            if not -1 <= j.parent < k:
                raise ValueError(f"body {self.bodies[k]!r}: parent {j.parent} not before it")
        seg = data["segments"]
        self.n_segments = len(seg)
        # endpoint bodies, shifted by one: index 0 is the ground frame
        self._body_a = np.array([s[0] + 1 for s in seg], np.int64)
        self._body_b = np.array([s[2] + 1 for s in seg], np.int64)
        self._point_a = np.asarray([s[1] for s in seg], float).reshape(-1, 3)
        self._point_b = np.asarray([s[3] for s in seg], float).reshape(-1, 3)
        # rotations, all joints: axis, angle function, and which bodies each one moves
        self._rot_joint = np.array([k for k, j in enumerate(self.joints) for _ in j.axes], np.int64)
        self._rot_axes = np.concatenate([j.axes for j in self.joints] or [np.zeros((0, 3))])
        self._rot_skew = _skew(self._rot_axes)
        self._rot_coord = np.concatenate([j.coordinates for j in self.joints]
                                         or [np.zeros(0, np.int64)])
        self._rot_slope = np.concatenate([j.slopes for j in self.joints] or [np.zeros(0)])
        self._rot_offset = np.concatenate([j.offsets for j in self.joints] or [np.zeros(0)])
        self._rot_first = np.cumsum([0] + [len(j.axes) for j in self.joints])
        n_b, n_r = len(self.joints) + 1, len(self._rot_axes)
        distal = np.zeros((n_b, len(self.joints)), bool)    # body (shifted) below joint k
        for k, j in enumerate(self.joints):
            distal[k + 1] = distal[j.parent + 1] if j.parent >= 0 else False
            distal[k + 1, k] = True
        moves = distal[:, self._rot_joint]                     # (n_b, n_rot)
        weight = np.zeros((n_r, n_coords))                     # slope_k [c_k = j]
        driven = self._rot_coord >= 0
        weight[np.flatnonzero(driven), self._rot_coord[driven]] = self._rot_slope[driven]
        # per body (shifted: 0 is ground), ∂(rotation k's angle)/∂q_j of the rotations that
        # move it: a point x on body b moves as ∂x/∂q_j = Σ_k rates[b, k, j] ω_k × (x − o_k)
        self.rates = moves[:, :, None] * weight                 # (n_b, n_rot, n_coords)
        # both endpoints of every segment stacked (a then b), gradient sign −1 for a
        self._ends_body = np.concatenate([self._body_a, self._body_b])
        self._ends_point = np.concatenate([self._point_a, self._point_b])
        self._ends_weight = np.concatenate([-(moves[self._body_a][:, :, None] * weight),
                                            moves[self._body_b][:, :, None] * weight])
        # joints on ground: their joint frame F and the axes' point are constant
        self._fixed_frame = [(j.rot_before, j.pos_before, j.pos_before + j.rot_before @ j.translation)
                             if j.parent < 0 else None for j in self.joints]

    def _rotations(self, q: np.ndarray) -> np.ndarray:
        """All elementary rotations R_k(f_k), (n, n_rot, 3, 3) (Rodrigues,
        R = I + sin f K + (1 − cos f) K², K = [u]×)."""
        f = self._rot_offset + self._rot_slope * np.where(
            self._rot_coord >= 0, q[:, np.maximum(self._rot_coord, 0)], 0.0)
        k = self._rot_skew
        return (np.eye(3) + np.sin(f)[..., None, None] * k
                + (1.0 - np.cos(f))[..., None, None] * (k @ k))

    def body_frames(self, q: np.ndarray):
        """World rotation (n, 1 + n_bodies, 3, 3) and origin (n, 1 + n_bodies, 3) of ground
        (index 0) and every moving body, and per rotation its world axis ω and a world point o
        on it, (n, n_rot, 3) each, at poses q (n, n_coords) rad."""
        n = q.shape[0]
        r_all = self._rotations(q)
        rots = [np.broadcast_to(np.eye(3), (n, 3, 3))]
        pos = [np.zeros((n, 3))]
        omegas, points = [], []
        for k, j in enumerate(self.joints):
            if self._fixed_frame[k] is not None:
                r_f, _, origin = self._fixed_frame[k]
                origin = np.broadcast_to(origin, (n, 3))
            else:
                r_p, t_p = rots[j.parent + 1], pos[j.parent + 1]
                r_f = r_p @ j.rot_before
                origin = t_p + r_p @ (j.pos_before + j.rot_before @ j.translation)
            cur = r_f
            for i in range(self._rot_first[k], self._rot_first[k + 1]):
                omegas.append(np.broadcast_to(cur @ self._rot_axes[i], (n, 3)))
                points.append(origin)
                cur = cur @ r_all[:, i]
            rots.append(cur @ j.rot_after)
            pos.append(origin + cur @ j.pos_after)
        omega = np.stack(omegas, axis=1) if omegas else np.zeros((n, 0, 3))
        point = np.stack(points, axis=1) if points else np.zeros((n, 0, 3))
        return np.stack(rots, axis=1), np.stack(pos, axis=1), omega, point

    def lengths_and_gradients(self, q: np.ndarray, frames=None) -> tuple[np.ndarray, np.ndarray]:
        """Segment lengths |p_b − p_a| (n, n_segments) m and their gradients ∂/∂q
        (n, n_segments, n_coords) m/rad, at poses q (n, n_coords) rad (module doc);
        ``frames``: :meth:`body_frames` at q if already computed."""
        rot, pos, omega, point = self.body_frames(q) if frames is None else frames
        n_s = self.n_segments
        ends = (np.einsum("nsij,sj->nsi", rot[:, self._ends_body], self._ends_point)
                + pos[:, self._ends_body])                          # (n, 2 n_seg, 3): a, b
        v = ends[:, n_s:] - ends[:, :n_s]
        length = np.sqrt(np.einsum("nsi,nsi->ns", v, v))
        unit = v / np.where(length > 0, length, 1.0)[..., None]   # 0-length: gradient 0
        unit2 = np.concatenate([unit, unit], axis=1)
        axes = np.concatenate([omega, _cross(omega, point)], axis=2)   # (n, n_rot, 6): ω, m
        # (x × e) · ω − e · m for both endpoints, then Σ_k ± slope_k [c_k = j]
        t = np.concatenate([_cross(ends, unit2), -unit2], axis=2) @ axes.transpose(0, 2, 1)
        grad = np.einsum("nsr,src->nsc", t, self._ends_weight)
        return length, grad[:, n_s:] + grad[:, :n_s]
