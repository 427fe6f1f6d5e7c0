"""OpenSim's wrapping of a path over several wrap objects, per pose, in numpy (a reference).

A reimplementation (not a copy) of OpenSim 4.6's ``GeometryPath::applyWrapObjects``
(opensim-core, OpenSim/Simulation/Model/GeometryPath.cpp; Apache-2.0) for paths whose wrap
objects are WrapEllipsoids (``path_wrap``; a constrained quadrant in :func:`path_lengths`
only), WrapCylinders
(``path_cylinder``), WrapSpheres (``path_sphere``) and WrapTori (``path_torus``), of any mix,
over the whole path (range −1 −1) or, in :func:`path_lengths`, over each PathWrap's range of
path points (an inactive object: an empty range; ``muscle_model.osim_paths`` feeds it from an
.osim file):

- up to 8 passes (1 with a single wrap object); in each, every wrap object in the PathWrapSet's
  order: its two wrap points are removed from the current path, then each segment of the
  current path (original points and the other objects' wrap points; not a segment between two
  wrap points of one object) is tried: the first ``MANDATORY`` wrap is taken, else the
  ``WRAPPED`` one that lengthens its segment least; its tangent points are inserted there;
- the passes stop when the path length changes by < 0.5 mm;
- after the first pass, if the first object did not wrap and the second had a point inside
  (the result of the last segment tried, as OpenSim keeps it), the two swap places;
- OpenSim 4.6's stale wrap points: ``PathWrapPoint::setLocation`` does not invalidate the
  point's cached ground location (``Point::getLocationInGround``), so every straight
  distance to a wrap point (the length changes that choose a segment, the passes' lengths
  and l_MT) uses where that point was first put at this pose — the first pass in which its
  object wrapped — while the wrapping itself (``wrapPathSegment``: the local location) and
  the surface lengths use where it is now. Reproduced when ``STALE_WRAP_POINTS`` is set:
  with it the sphere-then-cylinder paths of ``test_path_sphere_torus.py`` are OpenSim's to
  1.5e-6 m, without it up to 2 mm off. Off by default: with it the limblab biceps'
  complex-step moment arms move up to 12.6 mm from OpenSim's computeMomentArm at some
  held-out poses (test_path_surrogate), whose force directions do not follow the stale
  points consistently; which to use for the surrogates is still open. One pass (a single
  wrap object) is not affected either way.

One pose at a time in Python (real arguments): the reference the vectorised surrogate is to
be checked against (``tools/opensim/multi_wrap_check.py`` compares it with OpenSim's held-out
samples), not fast. Units: m.
"""
from __future__ import annotations

import numpy as np

from .path_cylinder import INSIDE, MANDATORY, NO_WRAP, WRAPPED, wrap_cylinder
from .path_sphere import quadrant_axis, wrap_sphere
from .path_torus import wrap_torus
from .path_wrap import _wrapped_length, wrap_ellipsoid, wrap_tangent_points

KINDS = ("ellipsoid", "cylinder", "sphere", "torus")

MAX_PASSES = 8
CONVERGED = 0.0005        # m, GeometryPath::applyWrapObjects
STALE_WRAP_POINTS = False  # True: OpenSim 4.6's cached wrap-point locations (module doc)


def _wrap(obj, method, p1, p2, single):
    """(action, r1, r2, surface length) of one segment p1 p2 over ``obj`` (its frame, (3,)):
    ``obj`` {"kind": "cylinder", "radius", "length", "quadrant"}, {"kind": "ellipsoid",
    "radii", "quadrant": "all"}, {"kind": "sphere", "radius", "quadrant"} or {"kind": "torus",
    "inner_radius", "outer_radius", "quadrant"}; an ellipsoid wrap is MANDATORY (OpenSim's
    WrapEllipsoid). Spheres and tori: :func:`_wrap_many` on the one segment. A cylinder
    with ``"spiral_iteration": True`` takes OpenSim's tangency iteration rather than the
    geodesic (``path_cylinder`` step 6; real arguments)."""
    if obj["kind"] in ("sphere", "torus"):
        a, r1, r2, surf = _wrap_many(obj, method, p1[None], p2[None], single)
        if a[0] not in (MANDATORY, WRAPPED):
            return int(a[0]), None, None, 0.0
        return int(a[0]), r1[0], r2[0], float(surf[0])
    if obj["kind"] == "cylinder":
        a, length, r1, r2 = wrap_cylinder(p1[None], p2[None], obj["radius"], obj["length"],
                                          obj["quadrant"], single,
                                          bool(obj.get("spiral_iteration", False)))
        r1, r2 = r1[0], r2[0]
        return int(a[0]), r1, r2, (float(length[0]) - np.linalg.norm(p1 - r1)
                                   - np.linalg.norm(r2 - p2))
    if obj["quadrant"] != "all":
        raise ValueError(f"ellipsoid quadrant {obj['quadrant']!r} not implemented")
    radii = np.asarray(obj["radii"])
    if (np.sum((p1 / radii) ** 2) - 1 < -1e-4) or (np.sum((p2 / radii) ** 2) - 1 < -1e-4):
        return INSIDE, None, None, 0.0
    axial, midpoint = method == "axial", method == "midpoint"
    w, _ = wrap_ellipsoid(p1[None], p2[None], radii, axial, midpoint)
    if not w[0]:
        return NO_WRAP, None, None, 0.0
    r1, r2, length = wrap_tangent_points(p1[None], p2[None], radii, axial, midpoint)
    return MANDATORY, r1[0], r2[0], (float(length[0]) - np.linalg.norm(p1 - r1[0])
                                     - np.linalg.norm(r2[0] - p2))


def path_length(points: list[np.ndarray], objects: list[tuple[dict, np.ndarray, str]]) -> float:
    """l_MT of a path with fixed points ``points`` (world, m) and wrap objects ``objects``
    [(object, 4×4 world transform of its frame, PathWrap method)] in PathWrapSet order."""
    single = len(objects) == 1
    path = [(p, None, p) for p in points]   # (world point, wrap object index, cached point)
    surface = {}                                      # object index → wrapped surface length
    frozen = {}                                       # (object, 0 | 1) → first location
    order = list(range(len(objects)))
    last = np.inf

    def total():
        s = 0.0
        for (_, oa, a), (_, ob, b) in zip(path[:-1], path[1:]):
            s += surface[oa] if (oa is not None and oa == ob) else np.linalg.norm(b - a)
        return s

    for kk in range(MAX_PASSES if len(objects) > 1 else 1):
        result = [NO_WRAP] * len(objects)
        for i, k in enumerate(order):
            obj, t_world, method = objects[k]
            path = [e for e in path if e[1] != k]
            inv = np.linalg.inv(t_world)
            best, best_change = None, np.inf
            for s in range(len(path) - 1):
                (a, oa, ca), (b, ob, cb) = path[s], path[s + 1]
                if oa is not None and oa == ob:
                    continue
                pa, pb = (inv @ np.append(a, 1))[:3], (inv @ np.append(b, 1))[:3]
                action, r1, r2, surf = _wrap(obj, method, pa, pb, single)
                result[i] = action
                if action in (MANDATORY, WRAPPED):
                    qa, qb = (inv @ np.append(ca, 1))[:3], (inv @ np.append(cb, 1))[:3]
                    change = (np.linalg.norm(qa - r1) + surf + np.linalg.norm(r2 - qb)
                              - np.linalg.norm(qb - qa))
                    if action == MANDATORY or change < best_change:
                        best, best_change = (s, r1, r2, surf), change
                    if action == MANDATORY:
                        break
            if best is not None:
                s, r1, r2, surf = best
                w1 = (t_world @ np.append(r1, 1))[:3]
                w2 = (t_world @ np.append(r2, 1))[:3]
                c1, c2 = ((frozen.setdefault((k, 0), w1), frozen.setdefault((k, 1), w2))
                          if STALE_WRAP_POINTS else (w1, w2))
                path = path[:s + 1] + [(w1, k, c1), (w2, k, c2)] + path[s + 1:]
                surface[k] = surf
        length = total()
        if abs(length - last) < CONVERGED:
            break
        last = length
        if kk == 0 and len(objects) > 1 and result[0] == NO_WRAP and result[1] == INSIDE:
            order[0], order[1] = 1, 0
            path = [e for e in path if e[1] != 0]
    return total()


def _dot(a, b):
    return (a * b).sum(axis=-1)


def _wrap_many(obj, method, p1, p2, single):
    """:func:`_wrap` on segments (m, 3) at once, real or complex: (action (m,), r1, r2 (m, 3),
    surface length (m,)); rows that do not wrap get r1 = p1, r2 = p2, surface 0."""
    m = p1.shape[0]
    if obj["kind"] in ("cylinder", "sphere", "torus"):
        if obj["kind"] == "cylinder":
            a, length, r1, r2 = wrap_cylinder(p1, p2, obj["radius"], obj["length"],
                                              obj["quadrant"], single,
                                              bool(obj.get("spiral_iteration", False)))
        elif obj["kind"] == "sphere":
            a, length, r1, r2 = wrap_sphere(p1, p2, obj["radius"], obj["quadrant"])
        else:
            a, length, r1, r2 = wrap_torus(p1, p2, obj["inner_radius"], obj["outer_radius"],
                                           obj["quadrant"], single)
        w = (a == MANDATORY) | (a == WRAPPED)
        surf = np.where(w, length - np.sqrt(_dot(p1 - r1, p1 - r1))
                        - np.sqrt(_dot(r2 - p2, r2 - p2)), 0.0)
        return a, r1, r2, surf
    quadrant = None if obj["quadrant"] == "all" else quadrant_axis(obj["quadrant"])
    radii = np.asarray(obj["radii"], dtype=float)
    inside = ((np.real(_dot(p1 / radii, p1 / radii)) - 1 < -1e-4)
              | (np.real(_dot(p2 / radii, p2 / radii)) - 1 < -1e-4))
    axial, midpoint = method == "axial", method == "midpoint"
    w, _ = wrap_ellipsoid(p1, p2, radii, axial, midpoint)
    w &= ~inside
    action = np.where(inside, INSIDE, np.where(w, MANDATORY, NO_WRAP))
    r1, r2 = p1.copy(), p2.copy()
    surf = np.zeros(m, dtype=np.result_type(p1, p2))
    rows = np.flatnonzero(w)
    if len(rows):
        # wrap_tangent_points without its repeated wrap_ellipsoid check (rows wrap)
        f = 3.0 / radii.sum()
        a1, a2, ar = p1[rows] * f, p2[rows] * f, radii * f
        length, t1, t2 = _wrapped_length(a1, a2, _dot(a1 / ar, a1 / ar) - 1.0,
                                         _dot(a2 / ar, a2 / ar) - 1.0, ar,
                                         np.full(len(rows), axial), points=True,
                                         midpoint=np.full(len(rows), midpoint),
                                         quadrant=quadrant, factor=f,
                                         iterated=bool(obj.get("iterated_tangents", False)),
                                         exact_fan=bool(obj.get("exact_fan", False)))
        t1, t2, length = t1 / f, t2 / f, length / f
        r1[rows], r2[rows] = t1, t2
        surf[rows] = (length - np.sqrt(_dot(p1[rows] - t1, p1[rows] - t1))
                      - np.sqrt(_dot(t2 - p2[rows], t2 - p2[rows])))
    return action, r1, r2, surf


def path_lengths(points: np.ndarray, objects: list[tuple[dict, np.ndarray, np.ndarray, str]],
                 n_points: np.ndarray | None = None, order: np.ndarray | None = None,
                 ranges: np.ndarray | None = None, stale: bool | None = None,
                 return_path: bool = False):
    """:func:`path_length` vectorised over poses, real or complex (comparisons on real parts,
    so the complex step of the lengths is their derivative): ``points`` (n, N, 3) world m,
    ``objects`` [(object, rotation (n, 3, 3) of its frame in the world, origin (n, 3),
    method)] in PathWrapSet order; l_MT (n,). Several paths over the same objects in one
    call: ``n_points`` (n,) the number of each row's points (the rest padding), ``order``
    (n, K) each row's PathWrapSet order as indices into ``objects``. The path is held as
    (n, N + 2K) slots, a tag per slot (−1: a path point, k: a wrap point of object k, −2:
    empty). ``ranges`` (n, K, 2) int, optional: per row and object (an index into
    ``objects``) the first and last path point (0-based indices into the row's points) whose
    segments the object may wrap, OpenSim's PathWrap ``range`` resolved to the active points
    (``GeometryPath::applyWrapObjects``: only the segments of the current path between
    those two points, wrap points of other objects included, are tried); first >= last: none
    (an inactive wrap object: its result is NO_WRAP). None: the whole path. ``stale``: the
    stale wrap points (module doc) on or off for this call (None: ``STALE_WRAP_POINTS``).
    ``return_path``: also the final path, (l_MT, points (n, S, 3) where each slot is now,
    cached points (n, S, 3) where the lengths take them, tags (n, S), path point index of each
    slot (n, S), −1 for a wrap point or an empty slot)."""
    stale = STALE_WRAP_POINTS if stale is None else stale
    n, n_pts, _ = points.shape
    k_obj = len(objects)
    slots = n_pts + 2 * k_obj
    dtype = np.result_type(points, *[o[1] for o in objects], *[o[2] for o in objects])
    pts = np.zeros((n, slots, 3), dtype)
    pts[:, :n_pts] = points
    cpts = pts.copy()                         # the cached (stale) locations (module doc)
    frozen = np.zeros((n, k_obj, 2, 3), dtype)
    has_frozen = np.zeros((n, k_obj), bool)
    n_points = np.full(n, n_pts) if n_points is None else np.asarray(n_points)
    tag = np.where(np.arange(slots)[None] < n_points[:, None], -1, -2)
    pid = np.where(tag == -1, np.arange(slots)[None], -1)      # the path point in each slot
    surf = np.zeros((n, k_obj), dtype)
    order = np.tile(np.arange(k_obj), (n, 1)) if order is None else np.array(order)
    first = order.copy()                      # PathWrapSet order: the swap's reference
    last = np.full(n, np.inf)
    done = np.zeros(n, bool)
    single = k_obj == 1

    def remove(sel, k):
        keep = (tag[sel] != k) & (tag[sel] != -2)
        idx = np.argsort(~keep, axis=1, kind="stable")
        p = np.take_along_axis(pts[sel], idx[..., None], axis=1)
        cp = np.take_along_axis(cpts[sel], idx[..., None], axis=1)
        t = np.take_along_axis(tag[sel], idx, axis=1)
        pid[sel] = np.take_along_axis(pid[sel], idx, axis=1)
        t[np.arange(slots)[None] >= keep.sum(axis=1)[:, None]] = -2
        pts[sel], cpts[sel], tag[sel] = p, cp, t

    def total():
        a, b = cpts[:, :-1], cpts[:, 1:]
        ta, tb = tag[:, :-1], tag[:, 1:]
        on = (ta >= 0) & (ta == tb)
        straight = np.sqrt(_dot(b - a, b - a))
        wrapped = np.take_along_axis(surf, np.clip(ta, 0, None), axis=1)
        seg = np.where(on, wrapped, np.where((ta == -2) | (tb == -2), 0.0, straight))
        return seg.sum(axis=1)

    for kk in range(8 if k_obj > 1 else 1):
        result = np.zeros((n, k_obj), int)
        for i in range(k_obj):
            for k, (obj, rot, origin, method) in enumerate(objects):
                sel = np.flatnonzero(~done & (order[:, i] == k))
                if len(sel) == 0:
                    continue
                remove(sel, k)
                p, t = pts[sel], tag[sel]
                ta, tb = t[:, :-1], t[:, 1:]
                valid = (ta != -2) & (tb != -2) & ~((ta >= 0) & (ta == tb))
                if ranges is not None:
                    first_last = np.asarray(ranges)[sel, k]
                    ps = pid[sel]
                    start = np.argmax(ps == first_last[:, :1], axis=1)
                    end = np.argmax(ps == first_last[:, 1:], axis=1)
                    seg_i = np.arange(slots - 1)[None]
                    valid &= ((seg_i >= start[:, None]) & (seg_i < end[:, None])
                              & (first_last[:, :1] < first_last[:, 1:]))
                r, o = rot[sel], origin[sel]
                local = np.einsum("nji,nsj->nsi", r, p - o[:, None, :])
                cached = np.einsum("nji,nsj->nsi", r, cpts[sel] - o[:, None, :])
                a, b = local[:, :-1], local[:, 1:]
                ca, cb = cached[:, :-1], cached[:, 1:]
                vi = np.flatnonzero(valid.reshape(-1))
                act = np.full(valid.size, NO_WRAP)
                sf = np.zeros(valid.size, dtype)
                r1, r2 = a.reshape(-1, 3).copy(), b.reshape(-1, 3).copy()
                act[vi], r1[vi], r2[vi], sf[vi] = _wrap_many(
                    obj, method, a.reshape(-1, 3)[vi], b.reshape(-1, 3)[vi], single)
                act, sf = act.reshape(valid.shape), sf.reshape(valid.shape)
                r1, r2 = r1.reshape(a.shape), r2.reshape(a.shape)
                mand = act == MANDATORY
                wr = act == WRAPPED
                change = np.real(np.sqrt(_dot(ca - r1, ca - r1)) + sf
                                 + np.sqrt(_dot(r2 - cb, r2 - cb))
                                 - np.sqrt(_dot(cb - ca, cb - ca)))
                first_m = np.argmax(mand, axis=1)
                any_m = mand.any(axis=1)
                best_w = np.argmin(np.where(wr, change, np.inf), axis=1)
                any_w = wr.any(axis=1)
                seg = np.where(any_m, first_m, best_w)
                chosen = any_m | any_w
                last_valid = valid.shape[1] - 1 - np.argmax(valid[:, ::-1], axis=1)
                result[sel, i] = np.where(any_m, MANDATORY,
                                          act[np.arange(len(sel)), last_valid])
                c = np.flatnonzero(chosen)
                if len(c) == 0:
                    continue
                s = seg[c]
                w1 = np.einsum("nij,nj->ni", r[c], r1[c, s]) + o[c]
                w2 = np.einsum("nij,nj->ni", r[c], r2[c, s]) + o[c]
                j = np.arange(slots)[None]
                src = np.where(j <= s[:, None], j, j - 2).clip(0, slots - 1)
                pp = np.take_along_axis(p[c], src[..., None], axis=1)
                cp = np.take_along_axis(cpts[sel[c]], src[..., None], axis=1)
                tt = np.take_along_axis(t[c], src, axis=1)
                pi = np.take_along_axis(pid[sel[c]], src, axis=1)
                rc = np.arange(len(c))
                pi[rc, s + 1], pi[rc, s + 2] = -1, -1
                pid[sel[c]] = pi
                pp[rc, s + 1], pp[rc, s + 2] = w1, w2
                if stale:
                    new = ~has_frozen[sel[c], k]
                    frozen[sel[c][new], k, 0], frozen[sel[c][new], k, 1] = w1[new], w2[new]
                    has_frozen[sel[c], k] = True
                    cp[rc, s + 1], cp[rc, s + 2] = frozen[sel[c], k, 0], frozen[sel[c], k, 1]
                else:
                    cp[rc, s + 1], cp[rc, s + 2] = w1, w2
                tt[rc, s + 1] = k
                tt[rc, s + 2] = k
                pts[sel[c]], cpts[sel[c]], tag[sel[c]] = pp, cp, tt
                surf[sel[c], k] = sf[c, s]
        length = np.real(total())
        done |= np.abs(length - last) < CONVERGED
        last = np.where(done, last, length)
        if kk == 0 and k_obj > 1:
            swap = np.flatnonzero(~done & (result[:, 0] == NO_WRAP) & (result[:, 1] == INSIDE))
            if len(swap):
                order[swap, 0], order[swap, 1] = first[swap, 1], first[swap, 0]
                for k in range(k_obj):
                    sub = swap[first[swap, 0] == k]
                    if len(sub):
                        remove(sub, k)
        if done.all():
            break
    if return_path:
        return total(), pts, cpts, tag, pid
    return total()


COMPLEX_STEP = 1e-30       # rad: r = −Im l(q + i h e_j) / h, exact to rounding


def _skew(w):
    """[w]× (..., 3, 3) of vectors w (..., 3)."""
    z = np.zeros(w.shape[:-1])
    return np.stack([np.stack([z, -w[..., 2], w[..., 1]], -1),
                     np.stack([w[..., 2], z, -w[..., 0]], -1),
                     np.stack([-w[..., 1], w[..., 0], z], -1)], -2)


class MultiWrappedPaths:
    """l_MT and ∂l_MT/∂q of muscles whose whole path is computed with all its wrap objects
    (:func:`path_lengths`), for the path surrogates (``kinematics.multi_wraps`` of a
    coefficients file, written by ``tools/opensim/path_wraps.py``): per muscle its fixed path
    points [[body, [x, y, z]], …] and its wrap objects in PathWrapSet order, each {"object",
    "kind" ("ellipsoid": "radii"; "cylinder": "radius", "length"; "sphere": "radius";
    "torus": "inner_radius", "outer_radius"), "quadrant", "method",
    "body", "transform" (4×4, object frame → body frame)}; bodies are those of ``kinematics``
    (−1: ground). The gradient is the complex step of the whole computation along ∂/∂q_j of
    the points and of the objects' frames, for each coordinate in ``columns``."""

    def __init__(self, entries: list[dict], kinematics, columns: list[int]) -> None:
        self.kinematics = kinematics
        self.n_paths = len(entries)
        self.columns = np.asarray(sorted(set(columns)), dtype=np.int64)
        if len(self.columns) == 0:
            raise ValueError("multi-wrapped paths: no coordinate moves them (columns is empty)")
        self._groups = []     # paths over the same objects (any order), evaluated together
        keys: dict[frozenset, list[int]] = {}
        for i, e in enumerate(entries):
            if len(e["points"]) < 2:
                raise ValueError(f"multi-wrapped path of muscle {e['muscle']}: "
                                 f"{len(e['points'])} point(s), need 2")
            for o in e["objects"]:
                if o["kind"] not in KINDS:
                    raise ValueError(f"muscle {e['muscle']}: wrap object {o['object']} of kind "
                                     f"{o['kind']!r}, expected one of {KINDS}")
            keys.setdefault(frozenset(self._key(o) for o in e["objects"]), []).append(i)
        for rows in keys.values():
            canon = entries[rows[0]]["objects"]
            index = {self._key(o): k for k, o in enumerate(canon)}
            n_pts = max(len(entries[i]["points"]) for i in rows)
            bodies = np.zeros((len(rows), n_pts), np.int64)
            points = np.zeros((len(rows), n_pts, 3))
            for r, i in enumerate(rows):
                pts = entries[i]["points"]
                for k in range(n_pts):     # padding (an empty slot) repeats the last point
                    b, x = pts[min(k, len(pts) - 1)]
                    bodies[r, k], points[r, k] = b + 1, x
            objects = []
            for o in canon:
                t = np.asarray(o["transform"], dtype=float)
                objects.append((o, int(o["body"]) + 1, t[:3, :3], t[:3, 3], o["method"]))
            self._groups.append((np.asarray(rows), bodies, points, objects,
                                 np.asarray([len(entries[i]["points"]) for i in rows]),
                                 np.asarray([[index[self._key(o)] for o in entries[i]["objects"]]
                                             for i in rows])))

    @staticmethod
    def _key(o: dict) -> tuple:
        return (o["object"], o["body"], str(o["transform"]), o["method"])

    def lengths_and_gradients(self, q: np.ndarray, frames=None, derivative: bool = True):
        """Path lengths (n, n_paths) m and (``derivative``, else None) ∂/∂q (n, n_paths,
        n_coords) m/rad at poses q (n, n_coords) rad; ``frames``: the kinematics'
        ``body_frames(q)`` if already computed. As WrappedPaths: the lengths are the real part
        of the complex evaluation either way."""
        q = np.asarray(q, dtype=float)
        rot, pos, omega, point = self.kinematics.body_frames(q) if frames is None else frames
        n, n_c, cols = q.shape[0], q.shape[1], self.columns
        n_d = len(cols)
        rates = self.kinematics.rates[:, :, cols]                     # (n_b, n_rot, n_dir)
        lengths = np.zeros((n, self.n_paths))
        grad = np.zeros((n, self.n_paths, n_c))
        h = 1j * COMPLEX_STEP
        for rows, bodies, points, objects, n_points, order in self._groups:
            n_r = len(rows)
            x = np.einsum("nrkij,rkj->nrki", rot[:, bodies], points) + pos[:, bodies]
            arm = x[:, :, :, None, :] - point[:, None, None, :, :]          # (n, r, k, rot, 3)
            vel = np.einsum("nrkpi,rkpd->ndrki", np.cross(omega[:, None, None], arm),
                            rates[bodies])
            xc = (x[:, None] + h * vel).reshape(n * n_d * n_r, -1, 3)
            objs = []
            for o, b, r_t, p_t, method in objects:
                r_o = rot[:, b] @ r_t
                o_o = np.einsum("nij,j->ni", rot[:, b], p_t) + pos[:, b]
                big = np.einsum("npi,pd->ndi", omega, rates[b])                  # Ω_j
                v_o = np.einsum("npi,pd->ndi", np.cross(omega, o_o[:, None, :] - point),
                                rates[b])
                r_c = r_o[:, None] + h * (_skew(big) @ r_o[:, None])           # (n, d, 3, 3)
                o_c = o_o[:, None] + h * v_o
                objs.append((o, np.repeat(r_c.reshape(n * n_d, 3, 3), n_r, axis=0),
                             np.repeat(o_c.reshape(n * n_d, 3), n_r, axis=0), method))
            lc = path_lengths(xc, objs, np.tile(n_points, n * n_d),
                              np.tile(order, (n * n_d, 1))).reshape(n, n_d, n_r)
            lengths[:, rows] = np.real(lc[:, 0])
            grad[:, rows[:, None], cols[None, :]] = np.imag(lc).transpose(0, 2, 1) / COMPLEX_STEP
        return lengths, (grad if derivative else None)

    def lengths(self, q: np.ndarray) -> np.ndarray:
        """Path lengths (n, n_paths) m at poses q (n, n_coords) rad."""
        return self.lengths_and_gradients(q, derivative=False)[0]
