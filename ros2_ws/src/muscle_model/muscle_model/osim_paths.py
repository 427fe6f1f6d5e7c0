"""Muscle paths of any OpenSim model from its own geometry: l_MT and moment arms, batched.

The geometry is what :func:`arm_dynamics.osim.load_osim` reads with ``urdf_skeleton=False``
(no OpenSim at run time): the body kinematics (``osim.body_transforms_many``, the vectorised
:func:`~arm_dynamics.osim.body_transforms`), the path points (``osim.path_point_locations``:
PathPoint, ConditionalPathPoint, MovingPathPoint), the wrap objects (``OsimModel.wrap_objects``)
and each path's PathWrapSet (``Muscle.path_wraps``). A path is OpenSim 4.6's GeometryPath
(``GeometryPath::computePath``, ``applyWrapObjects``):

* the active points: a ConditionalPathPoint is active while its coordinate is within its
  range widened by 1e-5 (``ConditionalPathPoint::isActive``), a MovingPathPoint moves with its
  (clamped) coordinate;
* every PathWrap in PathWrapSet order through :func:`muscle_model.path_multiwrap.path_lengths`
  (the passes, the segment choice, the order swap), each wrap object placed in ground from its
  body (X_GW = X_GB X_BW), over the segments of its ``range`` (1-based point indices, < 1:
  the first / last point; resolved to the first and last *active* point inside it, as
  OpenSim does); an inactive wrap object (``active`` false) takes part as OpenSim's does
  (counted in the set's size, never wraps);
* l_MT is the length of the wrapped path.

Wrap algorithms (checked against OpenSim in their own tests): WrapEllipsoid (``path_wrap``:
every quadrant; methods hybrid, midpoint, axial), WrapCylinder (``path_cylinder``:
quadrants all, ±x, ±y), WrapSphere (``path_sphere``: all, ±x, ±y, ±z), WrapTorus
(``path_torus``). Refused at construction with an :class:`~arm_dynamics.osim.OsimError`
naming the muscle's PathWrap: a WrapCylinder with quadrant ±z, a wrap object twice on one
path. A range with no active point
inside it (OpenSim then stops wrapping the whole path at that pose) wraps nothing here.

Tangent points of an unconstrained WrapEllipsoid: OpenSim's ``calcTangentPoint`` iterates
from c1 (or, axial, from the line's intersections) to one of the two tangent points in the
wrapping plane; near an ellipsoid's tip that is not always the one nearest its start, which
``path_wrap`` takes by default. Here (:data:`ITERATED_TANGENTS`), as for a constrained
ellipsoid, the exact root nearest where that iteration ends (``path_wrap.
_iterated_tangent_point``, vectorised): with the roots nearest c1 the limblab forearm
muscles over RADIUS_SUP are up to 78 mm off; with the pair of the shortest wrapped length
(taken here before) the TSM's Thorax paths were up to 58 mm off at 0.02-0.1 % of random
poses (SerratusAnterior, LatissimusDorsi_M, PectoralisMinor: OpenSim's iteration ends on
the longer root there). The fan of the hybrid method (:data:`EXACT_FAN`): OpenSim's sum of
its 298 blades with OpenSim's closest points (``path_wrap.opensim_closest_point``), not the
quadrature of the true closest points ``path_wrap`` uses by default (where the blades turn
within a few samples, near the ellipsoid's centre, that is 10-40 mm off at 0.04 % of
random TSM poses: TrapeziusScapula_I, SerratusAnterior_M); ≈ 1.5× the time of a length.

A WrapCylinder on a path with other wrap objects (:data:`SPIRAL_ITERATION`): OpenSim's own
tangency iteration of its helix (``path_cylinder`` step 6), not the geodesic: where the
passes do not settle, micrometres of a tangent point decide which segment the next object
wraps (the TSM's Infraspinatus, Subscapularis, TeresMajor: up to 50 mm off with the geodesic,
OpenSim's to 0.09 mm on 5000 random poses with the iteration).

OpenSim 4.6's stale wrap points (``path_multiwrap`` docstring) are reproduced by default
(``stale_wrap_points=True``): with them the TSM's Infraspinatus and Subscapularis paths (a
cylinder and a sphere or ellipsoid) are OpenSim's to 0.25 mm, without them up to 13.7 mm off.
Not modelled: the rest of OpenSim's state (the previous wrap a WrapTorus or a degenerate
WrapSphere falls back on): every pose is computed afresh.

Moment arms (:meth:`ModelPaths.moment_arms`): r_j = −∂l_MT/∂q_j, every coordinate
independent (couplers ignored), the derivative of :meth:`ModelPaths.lengths`, by central
differences with step :data:`ROTATION_STEP` (rad) for a rotational or coupled coordinate,
:data:`TRANSLATION_STEP` (m) for a translational one. The step: a point at distance d ≤ 1 m
from a joint axis moves ≤ h·d = 10 µm, the truncation error h² |l'''|/6 is ≲ 1e-11 m for
|l'''| ≲ 1 m (moment arms vary over O(1) rad with amplitudes ≤ 0.1 m) and the rounding error
ε·l/h ≈ 1e-16 · 1 m / 1e-5 = 1e-11 m; the wrap solvers are closed-form or iterated to
rounding (torus) so they add nothing larger. The active set of the ConditionalPathPoints is
held at the unperturbed pose's (OpenSim's moment arm is that of the path at the pose).
Within h of a wrap switch (a segment starting or ending to wrap, a Frans/fan blend limit)
the difference straddles the switch, as any derivative there would. OpenSim's own
``computeMomentArm`` is not that derivative where a wrap is not a geodesic (its ellipsoid
wraps, several objects on one path; on the TSM's reference poses the two differ by up to
93 mm, Rhomboideus_I over the Thorax ellipsoid, where OpenSim's length itself is smooth):
it applies the tension at the path's points
(:meth:`ModelPaths.force_moment_arms`, the same differences on the points' motion), and
about a Ball-type mobilizer's Euler angle it is per unit angular speed
(:func:`speed_matrix`); :func:`coupled_moment_arms` gives it about one coordinate through the
enforced couplers (``osim.moment_arm_coupling``). Units: m, rad.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from arm_dynamics import osim
from arm_dynamics.osim import OsimError, OsimModel

from .path_cylinder import QUADRANTS as CYLINDER_QUADRANTS
from .path_multiwrap import path_lengths

ROTATION_STEP = 1e-5        # rad, central-difference step of a rotational / coupled coordinate
TRANSLATION_STEP = 1e-5     # m, of a translational coordinate
CONDITIONAL_TOLERANCE = 1e-5   # ConditionalPathPoint::isActive widens its range by this
SIGNIFICANT_REAL = np.finfo(float).eps ** 0.875   # SimTK::SignificantReal (≈ 1.8e-14)
#: unconstrained ellipsoids: of the two tangent points from each end, the one where OpenSim's
#: ``calcTangentPoint`` iteration ends (``path_wrap._wrapped_length(iterated=True)``) rather
#: than the root nearest c1 (path_wrap's default; module docstring)
ITERATED_TANGENTS = True
#: the hybrid ellipsoid wrap's fan by OpenSim's own 298-sample sum
#: (``path_wrap._fan_direction(exact=True)``) rather than its quadrature (module docstring)
EXACT_FAN = True
#: cylinders on a path with other wrap objects: OpenSim's tangency iteration (its tangent
#: points), not the geodesic (``path_cylinder`` step 6; module docstring)
SPIRAL_ITERATION = True
CHUNK = 200                 # poses evaluated together (larger batches run slower: memory)
KIND = {"WrapEllipsoid": "ellipsoid", "WrapCylinder": "cylinder", "WrapSphere": "sphere",
        "WrapTorus": "torus"}


def _object_dict(w: osim.WrapObject) -> dict:
    """The wrap object as ``path_multiwrap`` takes it ({"kind", dimensions, "quadrant"})."""
    d = {"kind": KIND[w.kind], "quadrant": w.quadrant, "object": w.name, "iterated_tangents": ITERATED_TANGENTS,
         "exact_fan": EXACT_FAN, "spiral_iteration": SPIRAL_ITERATION}
    for k, v in w.dimensions.items():
        d[k] = np.asarray(v, dtype=float) if k == "radii" else float(v)
    return d


class ModelPaths:
    """l_MT (m) and moment arms (m) of the muscles of ``model`` (read with
    ``urdf_skeleton=False``) at batches of poses (module docstring).

    ``muscles``: the names to compute (default every muscle of the model, file order); an
    unknown name or an unsupported wrap (module docstring) is an :class:`OsimError`.
    ``stale_wrap_points``: OpenSim 4.6's cached wrap-point locations (module docstring).
    Poses are evaluated :data:`CHUNK` at a time.
    """

    def __init__(self, model: OsimModel, muscles: Sequence[str] | None = None,
                 stale_wrap_points: bool = True) -> None:
        self.model = model
        self.stale_wrap_points = stale_wrap_points
        by_name = {m.name: m for m in model.muscles}
        names = tuple(by_name) if muscles is None else tuple(muscles)
        for n in names:
            if n not in by_name:
                raise OsimError(f"{model.source}: no muscle {n!r} (muscles: {list(by_name)})")
        self.muscle_names: tuple[str, ...] = names
        self.coordinate_names: tuple[str, ...] = model.coordinate_names
        self._muscles = [by_name[n] for n in names]
        cidx = {c: i for i, c in enumerate(self.coordinate_names)}
        self._steps = np.array([TRANSLATION_STEP if c.motion_type == "translational" else ROTATION_STEP
                                for c in model.coordinates])
        self._conditional = []     # per muscle: [(point index, coordinate index, lo, hi)]
        for mu in self._muscles:
            if len(mu.path_points) < 2:
                raise OsimError(f"{model.source}: {mu.class_name} {mu.name!r}/GeometryPath: "
                                f"{len(mu.path_points)} path point(s), need 2")
            self._conditional.append([(k, cidx[p.coordinate], p.range[0], p.range[1])
                                      for k, p in enumerate(mu.path_points)
                                      if p.kind == "ConditionalPathPoint"])
        groups: dict[tuple, list[int]] = {}
        for i, mu in enumerate(self._muscles):
            key = []
            for pw in mu.path_wraps:
                w = model.wrap_object(pw.wrap_object)
                where = (f"{model.source}: {mu.class_name} {mu.name!r}/GeometryPath/PathWrapSet/"
                         f"PathWrap {pw.name!r}")
                if w.kind == "WrapCylinder" and w.quadrant not in CYLINDER_QUADRANTS:
                    raise OsimError(f"{where}: wrap object {w.name!r} is a WrapCylinder with quadrant "
                                    f"{w.quadrant}: supported {', '.join(CYLINDER_QUADRANTS)}")
                if (pw.wrap_object, pw.method) in key or any(k[0] == pw.wrap_object for k in key):
                    raise OsimError(f"{where}: wrap object {w.name!r} is on the path twice")
                key.append((pw.wrap_object, pw.method))
            groups.setdefault((tuple(sorted(key)), self._spanned_of(mu)), []).append(i)
        self._groups = []
        for (key, _), rows in groups.items():      # muscles of one wrap set and one span together
            objects = [(_object_dict(model.wrap_object(o)), model.wrap_object(o), method)
                       for o, method in key]
            index = {o: k for k, (o, _) in enumerate(key)}
            order = np.array([[index[pw.wrap_object] for pw in self._muscles[i].path_wraps]
                              for i in rows], dtype=np.int64).reshape(len(rows), len(key))
            ranges = np.array([[next(pw.range for pw in self._muscles[i].path_wraps if pw.wrap_object == o)
                                for o, _ in key] for i in rows], dtype=np.int64).reshape(len(rows), len(key), 2)
            active_obj = np.array([w.active for _, w, _ in objects], dtype=bool)
            self._groups.append((np.asarray(rows), objects, order, ranges, active_obj))
        self._spanned = [self._spanned_of(mu) for mu in self._muscles]
        self._movers = [self._spanned_of(mu, relative=False) for mu in self._muscles]

    # ------------------------------------------------------------------ structure
    def _ancestors(self, body: str) -> set[str]:
        """Names of the joints between ground and ``body``."""
        parent = {j.child_body: j for j in self.model.joints}
        out, b = set(), body
        while b in parent:
            out.add(parent[b].name)
            b = parent[b].parent_body
        return out

    def _spanned_of(self, mu: osim.Muscle, relative: bool = True) -> tuple[str, ...]:
        """:meth:`spanned`, or (``relative`` False) every coordinate that moves a body of the
        path, also with the others (what OpenSim's force-based moment arms may respond to)."""
        bodies = {p.body for p in mu.path_points} | {self.model.wrap_object(pw.wrap_object).body
                                                      for pw in mu.path_wraps}
        chains = [self._ancestors(b) for b in bodies]
        moving = set.union(*chains) - (set.intersection(*chains) if relative else set())
        coords = {c.name for j in self.model.joints if j.name in moving for c in j.coordinates}
        coords |= {p.coordinate for p in mu.path_points if p.coordinate is not None}
        return tuple(c for c in self.coordinate_names if c in coords)

    def spanned(self, muscle: str) -> tuple[str, ...]:
        """The coordinates that move the path of ``muscle`` (model order): those of the joints
        between the bodies of its points and wrap objects (the bodies moving relative to each
        other), and the coordinates of its MovingPathPoints and ConditionalPathPoints."""
        return self._spanned[self._index(muscle)]

    def conditions(self, muscle: str) -> tuple[tuple[str, float, float], ...]:
        """(coordinate, lo, hi) of each ConditionalPathPoint of ``muscle``, path order: the
        point is on the path while lo − 1e-5 ≤ q ≤ hi + 1e-5."""
        return tuple((self.coordinate_names[c], lo, hi) for _, c, lo, hi in self._conditional[self._index(muscle)])

    def _index(self, muscle: str) -> int:
        try:
            return self.muscle_names.index(muscle)
        except ValueError:
            raise OsimError(f"{self.model.source}: no muscle {muscle!r} in these paths "
                            f"(muscles: {list(self.muscle_names)})") from None

    # ------------------------------------------------------------------ geometry
    def _check(self, q: np.ndarray) -> np.ndarray:
        q = np.atleast_2d(np.asarray(q, dtype=float))
        if q.ndim != 2 or q.shape[1] != len(self.coordinate_names):
            raise ValueError(f"q must be (n_poses, {len(self.coordinate_names)}) (coordinates "
                             f"{list(self.coordinate_names)}), got {np.shape(q)}")
        return q

    def _active(self, q: np.ndarray) -> list[np.ndarray]:
        """Per muscle, (n, P) bool: which path points are on the path at poses q."""
        out = []
        for mu, cond in zip(self._muscles, self._conditional):
            a = np.ones((q.shape[0], len(mu.path_points)), bool)
            for k, c, lo, hi in cond:
                a[:, k] = (q[:, c] >= lo - CONDITIONAL_TOLERANCE) & (q[:, c] <= hi + CONDITIONAL_TOLERANCE)
            out.append(a)
        return out

    def _point_positions(self, i: int, q: np.ndarray, frames: dict, active: np.ndarray) -> np.ndarray:
        """Muscle ``i``'s path points in ground (n, P, 3), the active ones first in path order
        (``active`` (n, P))."""
        mu = self._muscles[i]
        g_pts = np.zeros((q.shape[0], len(mu.path_points), 3))
        for k, p in enumerate(mu.path_points):
            x = frames[p.body]
            loc = osim.path_point_locations(self.model, p, q)
            g_pts[:, k] = np.einsum("nij,nj->ni", x[:, :3, :3], loc) + x[:, :3, 3]
        idx = np.argsort(~active, axis=1, kind="stable")
        return np.take_along_axis(g_pts, idx[..., None], axis=1)

    def _group_lengths(self, g: int, q: np.ndarray, frames: dict, active: list[np.ndarray],
                       path: bool = False, smooth: bool = False):
        """l_MT (n, len(rows)) of group ``g``'s muscles at poses q with body transforms
        ``frames`` and active points ``active`` (per muscle); with ``path`` also
        ``path_lengths``'s final path, each (n, rows, ...). ``smooth``: the
        cylinders' geodesic instead of OpenSim's spiral iteration (for differences, :meth:`moment_arms`)."""
        rows, objects, order, ranges, active_obj = self._groups[g]
        n, m = q.shape[0], len(rows)
        p_max = max(len(self._muscles[i].path_points) for i in rows)
        points = np.zeros((n, m, p_max, 3))
        n_points = np.zeros((n, m), np.int64)
        first_last = np.zeros((n, m, len(objects), 2), np.int64)
        for r, i in enumerate(rows):
            act = active[i]
            n_p = act.shape[1]
            points[:, r, :n_p] = self._point_positions(i, q, frames, act)
            n_points[:, r] = act.sum(axis=1)
            rank = np.cumsum(act, axis=1) - 1                      # a point's index among the active
            for k in range(len(objects)):
                lo, hi = ranges[r, k]
                start = 0 if lo < 1 else min(lo - 1, n_p - 1)
                end = n_p - 1 if hi < 1 else min(hi - 1, n_p - 1)
                inside = np.zeros(n_p, bool)
                inside[start:end + 1] = True
                cand = act & inside[None]
                has = cand.any(axis=1) & active_obj[k]
                j0 = np.argmax(cand, axis=1)
                j1 = n_p - 1 - np.argmax(cand[:, ::-1], axis=1)
                first_last[:, r, k, 0] = np.where(has, rank[np.arange(n), j0], 0)
                first_last[:, r, k, 1] = np.where(has, rank[np.arange(n), j1], 0)
        points = points.reshape(n * m, p_max, 3)
        n_points = n_points.reshape(-1)
        if not objects:
            if path:
                tag = np.where(np.arange(p_max)[None] < n_points[:, None], -1, -2)
                pid = np.where(tag == -1, np.arange(p_max)[None], -1)
                out = (points, points, tag, pid)
            d = np.linalg.norm(np.diff(points, axis=1), axis=-1)
            seg = np.arange(p_max - 1)[None] < (n_points[:, None] - 1)
            lengths = np.where(seg, d, 0.0).sum(axis=1).reshape(n, m)
            return (lengths, *[o.reshape((n, m) + o.shape[1:]) for o in out]) if path else lengths
        objs = []
        for o, w, method in objects:
            x = frames[w.body] @ w.transform()
            if smooth and o.get("spiral_iteration"):
                o = {**o, "spiral_iteration": False}
            objs.append((o, np.repeat(x[:, :3, :3], m, axis=0), np.repeat(x[:, :3, 3], m, axis=0), method))
        res = path_lengths(points, objs, n_points, np.tile(order, (n, 1)),
                           first_last.reshape(n * m, len(objects), 2), stale=self.stale_wrap_points,
                           return_path=path)
        if not path:
            return np.real(res).reshape(n, m)
        return (np.real(res[0]).reshape(n, m), *[o.reshape((n, m) + o.shape[1:]) for o in res[1:]])

    def _chunked(self, f, q: np.ndarray) -> np.ndarray:
        q = self._check(q)
        if q.shape[0] <= CHUNK:
            return f(q)
        return np.concatenate([f(q[k:k + CHUNK]) for k in range(0, q.shape[0], CHUNK)])

    def lengths(self, q: np.ndarray) -> np.ndarray:
        """l_MT (n_poses, n_muscles) m at poses ``q`` (n_poses, n_coords), every coordinate in
        ``coordinate_names`` order (rad or m)."""
        return self._chunked(self._lengths, q)

    def _lengths(self, q: np.ndarray) -> np.ndarray:
        frames = osim.body_transforms_many(self.model, q)
        active = self._active(q)
        out = np.zeros((q.shape[0], len(self._muscles)))
        for g, (rows, *_rest) in enumerate(self._groups):
            out[:, rows] = self._group_lengths(g, q, frames, active)
        return out

    def moment_arms(self, q: np.ndarray) -> np.ndarray:
        """Moment arms (n_poses, n_muscles, n_coords) m: −∂l_MT/∂q_j at poses ``q``, every
        coordinate independent (module docstring: central differences, the active points
        held); 0 for a coordinate the muscle does not span. A WrapCylinder on a path with
        other wrap objects is differentiated as its geodesic (:data:`SPIRAL_ITERATION`: OpenSim's
        iteration stops at 0.1° and counts 2 mm chords, so its length steps by micrometres and
        its difference quotient over 1e-5 was up to 70 mm off on the TSM)."""
        return self._chunked(self._moment_arms, q)

    def _moment_arms(self, q: np.ndarray) -> np.ndarray:
        n, n_c = q.shape
        active = self._active(q)
        out = np.zeros((n, len(self._muscles), n_c))
        qq_all, fr_all, every = self._shifted_frames(q, self._spanned)
        for g, (rows, *_rest) in enumerate(self._groups):
            cols = sorted({self.coordinate_names.index(c) for i in rows for c in self._spanned[i]})
            if not cols:
                continue
            steps = self._steps[cols]
            pick = np.array([every.index(c) for c in cols] + [len(every) + every.index(c) for c in cols])
            qq = qq_all[pick].reshape(-1, n_c)
            frames = {b: x[pick].reshape(-1, 4, 4) for b, x in fr_all.items()}
            act = [np.tile(a, (2 * len(cols), 1)) for a in active]
            ll = self._group_lengths(g, qq, frames, act, smooth=True).reshape(2, len(cols), n, len(rows))
            r = -(ll[0] - ll[1]) / (2 * steps[:, None, None])        # (cols, n, rows)
            for r_i, i in enumerate(rows):
                span = {self.coordinate_names.index(c) for c in self._spanned[i]}
                for c_i, c in enumerate(cols):
                    if c in span:
                        out[:, i, c] = r[c_i, :, r_i]
        return out

    def _shifted_frames(self, q: np.ndarray, coordinates: list[tuple[str, ...]]):
        """The poses q shifted by ± one step (:data:`ROTATION_STEP`, :data:`TRANSLATION_STEP`)
        of every coordinate of ``coordinates`` (per muscle), and the body frames there,
        computed once for all groups: (poses (2 k, n, n_coords), frames {body: (2 k, n, 4, 4)},
        the k coordinate indices, + shifts first)."""
        n, n_c = q.shape
        every = sorted({self.coordinate_names.index(c) for m in coordinates for c in m})
        shift = np.zeros((2 * len(every), n_c))
        shift[np.arange(len(every)), every] = self._steps[every]
        shift[len(every) + np.arange(len(every)), every] = -self._steps[every]
        qq = q[None] + shift[:, None]
        frames = osim.body_transforms_many(self.model, qq.reshape(-1, n_c))
        return qq, {b: x.reshape((2 * len(every), n, 4, 4)) for b, x in frames.items()}, every

    def force_moment_arms(self, q: np.ndarray) -> np.ndarray:
        """OpenSim's moment arms (n_poses, n_muscles, n_coords) m per coordinate rate, as its
        MomentArmSolver computes them (``GeometryPath::addInEquivalentForces``): a unit tension
        along every segment of the wrapped path (not the surface between one object's two wrap
        points) applied at its end points, each fixed in its frame (a wrap point in its wrap
        object's body), direction from the points' cached ground locations; the generalized
        force per unit rate of q_j, −Σ û·(∂x_end/∂q_j − ∂x_start/∂q_j), ∂x/∂q_j by central
        differences (module docstring's steps; a MovingPathPoint's own motion included). It
        equals :meth:`moment_arms` where the wrap is a geodesic (tangent at its wrap points);
        OpenSim's wraps over ellipsoids and over several objects are not, and their moment
        arms differ by millimetres (even about a coordinate that moves the whole path
        rigidly). NaN, as OpenSim's, for every coordinate the muscle's path moves with, at a pose
        where a segment between two bodies is shorter than :data:`SIGNIFICANT_REAL` (its
        direction ``dir·NaN`` in addInEquivalentForces: e.g. an end point on an ellipsoid's
        surface, within its 1e-4 band, is its own tangent point — the TSM's
        TrapeziusClavicle_S at one of 5000 random poses)."""
        return self._chunked(self._force_moment_arms, q)

    def lengths_and_force_moment_arms(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(:meth:`lengths`, :meth:`force_moment_arms`) at poses ``q`` from one evaluation of
        the wrapped paths (the lengths are those the moment arms' path pass computes)."""
        q = self._check(q)
        parts = [self._force_moment_arms(q[k:k + CHUNK], with_lengths=True)
                 for k in range(0, q.shape[0], CHUNK)]
        return (np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]))

    def _force_moment_arms(self, q: np.ndarray, with_lengths: bool = False):
        n, n_c = q.shape
        active = self._active(q)
        frames = osim.body_transforms_many(self.model, q)
        out = np.zeros((n, len(self._muscles), n_c))
        lengths = np.zeros((n, len(self._muscles)))
        qq_all, fr_all, every = self._shifted_frames(q, self._movers)
        for g, (rows, objects, *_rest) in enumerate(self._groups):
            cols = sorted({self.coordinate_names.index(c) for i in rows for c in self._movers[i]})
            if not cols:
                if with_lengths:
                    lengths[:, rows] = self._group_lengths(g, q, frames, active)
                continue
            lengths[:, rows], pts, cpts, tag, pid = self._group_lengths(g, q, frames, active,
                                                                        path=True)
            steps = self._steps[cols]
            pick = np.array([every.index(c) for c in cols] + [len(every) + every.index(c) for c in cols])
            qq = qq_all[pick].reshape(-1, n_c)
            fr = {b: x[pick].reshape(-1, 4, 4) for b, x in fr_all.items()}
            n_s = 2 * len(cols)
            moved = np.zeros((n_s, n) + pts.shape[1:])              # (shift, n, rows, slots, 3)
            for r, i in enumerate(rows):
                act = np.tile(active[i], (n_s, 1))
                pp = self._point_positions(i, qq, fr, act).reshape(n_s, n, -1, 3)
                src = np.clip(pid[:, r], 0, None)                     # (n, slots)
                moved[:, :, r] = np.take_along_axis(pp, np.broadcast_to(src[None, ..., None],
                                                                        (n_s,) + src.shape + (3,)), axis=2)
            body_id = {b.name: k for k, b in enumerate(self.model.bodies)}
            slot_body = np.full(tag.shape, -1)
            for r, i in enumerate(rows):
                ids = np.array([body_id[pt.body] for pt in self._muscles[i].path_points])
                order_i = np.argsort(~active[i], axis=1, kind="stable")      # (n, P) compacted
                compact = np.take_along_axis(np.broadcast_to(ids, active[i].shape), order_i, axis=1)
                slot_body[:, r] = np.where(tag[:, r] == -1,
                                           np.take_along_axis(compact, np.clip(pid[:, r], 0, None), axis=1), -1)
            for k, (_, w, _) in enumerate(objects):
                slot_body = np.where(tag == k, body_id[w.body], slot_body)
            for k, (_, w, _) in enumerate(objects):
                x0 = np.linalg.inv(frames[w.body])                     # (n, 4, 4)
                x1 = fr[w.body].reshape(n_s, n, 4, 4) @ x0[None]       # ground → ground, moved
                on = tag == k                                          # (n, rows, slots)
                y = np.einsum("anij,nrtj->anrti", x1[..., :3, :3], pts) + x1[:, :, None, None, :3, 3]
                moved = np.where(on[None, ..., None], y, moved)
            v = (moved[:len(cols)] - moved[len(cols):]) / (2 * steps[:, None, None, None, None])
            d = cpts[:, :, 1:] - cpts[:, :, :-1]
            ta, tb = tag[:, :, :-1], tag[:, :, 1:]
            # GeometryPath::addInEquivalentForces: only segments between two mobilized bodies
            seg = (ta != -2) & (tb != -2) & (slot_body[:, :, 1:] != slot_body[:, :, :-1])
            # a segment shorter than SimTK::SignificantReal has no direction: OpenSim takes
            # dir·NaN (addInEquivalentForces), so the moment arms are NaN at that pose
            norm = np.linalg.norm(d, axis=-1)
            coincident = seg & (norm < SIGNIFICANT_REAL)
            u = np.where(coincident[..., None], np.nan,
                         d / np.where(seg & ~coincident, norm, 1.0)[..., None])
            rel = v[:, :, :, 1:] - v[:, :, :, :-1]                     # (cols, n, rows, segs, 3)
            r_all = -np.where(seg[None], np.einsum("nrsi,cnrsi->cnrs", u, rel), 0.0).sum(axis=-1)
            for r_i, i in enumerate(rows):
                span = {self.coordinate_names.index(c) for c in self._movers[i]}
                for c_i, c in enumerate(cols):
                    if c in span:
                        out[:, i, c] = r_all[c_i, :, r_i]
        return (lengths, out) if with_lengths else out


#: joints whose first three coordinates are Euler angles of a Simbody Ball-type mobilizer
#: (generalized speeds u = the angular velocity, not the angles' rates)
ANGULAR_VELOCITY_JOINTS = ("EllipsoidJoint", "ScapulothoracicJoint", "BallJoint", "FreeJoint")


def speed_matrix(model: OsimModel, q: np.ndarray) -> np.ndarray:
    """N (n, n_coords, n_coords) with q̇ = N u, u the generalized speeds OpenSim's coordinates
    carry (``Coordinate::getSpeedValue``), at poses q (n, n_coords).

    The identity except for the joints of :data:`ANGULAR_VELOCITY_JOINTS`: Simbody's Ellipsoid
    and Ball mobilizers with Euler angles (OpenSim sets them so) take as u the angular velocity
    of M in F, in F: ω = W(q) q̇, W's columns x̂, Rx(q0) ŷ, Rx(q0) Ry(q1) ẑ (body-fixed X-Y-Z),
    so that block of N is W⁻¹ (checked against OpenSim's q̇ of the TSM's ScapulothoracicJoint,
    whose ellipsoid part this is; Ball and Free joints by Simbody's same mobilizer type)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    n, names = q.shape[0], model.coordinate_names
    out = np.broadcast_to(np.eye(len(names)), (n, len(names), len(names))).copy()
    e = np.eye(3)
    for j in model.joints:
        if j.type not in ANGULAR_VELOCITY_JOINTS:
            continue
        idx = [names.index(c.name) for c in j.coordinates[:3]]
        rx = osim._rotations_about(e[0], q[:, idx[0]])
        w = np.stack([np.broadcast_to(e[0], (n, 3)), rx @ e[1],
                      rx @ osim._rotations_about(e[1], q[:, idx[1]]) @ e[2]], axis=2)
        out[:, np.array(idx)[:, None], np.array(idx)[None, :]] = np.linalg.inv(w)
    return out


def coupled_moment_arms(paths: ModelPaths, q: np.ndarray, coordinate: str,
                        moment_arms: np.ndarray | None = None) -> np.ndarray:
    """OpenSim's ``Muscle::computeMomentArm`` about ``coordinate`` (n_poses, n_muscles) m at
    poses ``q`` (n_poses, n_coords, every coordinate, the dependent ones as the couplers set
    them): Σ_k v_k r_k, r = :meth:`ModelPaths.force_moment_arms` (or ``moment_arms`` if
    already computed) and v = N u the coordinates' rates when OpenSim's MomentArmSolver sets the
    speeds u (``osim.moment_arm_coupling`` at each pose's free coordinates: the unit speed of
    ``coordinate`` projected onto what the enforced couplers allow; N :func:`speed_matrix`).
    With u = q̇ and no enforced coupler this is the column of ``coordinate`` of the moment
    arms; about an Euler angle of a Ball-type mobilizer (the TSM's scapula) it is the moment
    about that speed's axis of the angular velocity, as OpenSim reports it."""
    model = paths.model
    q = paths._check(q)
    r = paths.force_moment_arms(q) if moment_arms is None else np.asarray(moment_arms)
    free = set(osim.free_coordinates(model))
    names = paths.coordinate_names
    u = np.array([osim.moment_arm_coupling(model, coordinate,
                                           {c: float(v) for c, v in zip(names, row) if c in free})
                  for row in q])
    v = np.einsum("nij,nj->ni", speed_matrix(model, q), u)
    return np.einsum("nmc,nc->nm", r, v)


class JointPaths:
    """A model's exact paths (:class:`ModelPaths`) over some of its coordinates — a body's
    joints — with the others held at their ``default_value`` (the locked coordinates of an
    imported body's ``.osim``). Two uses:

    * the interface :func:`muscle_model.path_fit.import_paths` fits (``muscle_names``,
      ``coordinate_names``, ``spanned``, ``conditions``, ``lengths``, ``moment_arms``), so that
      the surrogate is over the joints the muscle node receives; ``moment_arms`` is
      −∂l_MT/∂q_j of the exact lengths;
    * a path model of the muscle kind ``hill_mtu`` (``paths: ./NAME.osim``): ``muscles``,
      ``coordinates`` and :meth:`lengths_and_moment_arms` like a
      :class:`~muscle_model.path_surrogate.PathSurrogate`, the moment arms OpenSim's
      (:meth:`ModelPaths.force_moment_arms`: the generalized forces OpenSim applies per unit
      tension). Exact but slow: every step computes every wrap in Python (≈ 0.2 s per step
      for the TSM's 33 muscles), for checking a surrogate or a model whose surrogate misses
      its targets.

    ``muscles``: the muscles computed (default every muscle of the model, file order;
    :class:`ModelPaths`' ``muscles``), e.g. those of a body whose path surrogate misses the
    acceptance (:class:`muscle_model.mixed_paths.MixedPaths`).

    Units: q in rad or m per coordinate, lengths m, moment arms m (m/rad)."""

    def __init__(self, model: OsimModel, joints: Sequence[str],
                 muscles: Sequence[str] | None = None) -> None:
        self.exact = ModelPaths(model, muscles)
        self.muscle_names = tuple(self.exact.muscle_names)
        self.muscles = self.muscle_names
        self.coordinate_names = tuple(joints)
        self.coordinates = self.coordinate_names
        names = model.coordinate_names
        unknown = [j for j in joints if j not in names]
        if unknown:
            raise osim.OsimError(f"{model.source}: joints {unknown} are not coordinates of the "
                                 f"model ({list(names)})")
        self._columns = np.array([names.index(j) for j in joints], dtype=int)
        self._held = np.array([c.default_value for c in model.coordinates], dtype=float)

    def full(self, q: np.ndarray) -> np.ndarray:
        """(n, n_coords) every coordinate of the model from (n, n_joints) joint values."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        out = np.tile(self._held, (len(q), 1))
        out[:, self._columns] = q
        return out

    def spanned(self, muscle: str) -> tuple[str, ...]:
        return tuple(c for c in self.exact.spanned(muscle) if c in self.coordinate_names)

    def conditions(self, muscle: str) -> tuple[tuple[str, float, float], ...]:
        # a condition on a held coordinate is constant: the path is the same at every pose
        return tuple(c for c in self.exact.conditions(muscle) if c[0] in self.coordinate_names)

    def lengths(self, q: np.ndarray) -> np.ndarray:
        return self.exact.lengths(self.full(q))

    def moment_arms(self, q: np.ndarray) -> np.ndarray:
        return self.exact.moment_arms(self.full(q))[:, :, self._columns]

    def lengths_and_moment_arms(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """l_MT (n_muscles,) and OpenSim's moment arms (n_muscles, n_joints) at one pose q
        (n_joints,), or with a leading batch axis."""
        lengths, arms = self.exact.lengths_and_force_moment_arms(self.full(q))
        arms = arms[:, :, self._columns]
        if np.ndim(q) == 1:
            return lengths[0], arms[0]
        return lengths, arms
