"""OpenSim's wrapping of a path over several wrap objects, per pose, in numpy (a reference).

A reimplementation (not a copy) of OpenSim 4.6's ``GeometryPath::applyWrapObjects``
(opensim-core, OpenSim/Simulation/Model/GeometryPath.cpp; Apache-2.0) for paths whose wrap
objects are WrapEllipsoids (``path_wrap``, quadrant ``all``) and WrapCylinders
(``path_cylinder``), with range −1 −1 (the whole path):

- up to 8 passes (1 with a single wrap object); in each, every wrap object in the PathWrapSet's
  order: its two wrap points are removed from the current path, then each segment of the
  current path (original points and the other objects' wrap points; not a segment between two
  wrap points of one object) is tried: the first ``MANDATORY`` wrap is taken, else the
  ``WRAPPED`` one that lengthens its segment least; its tangent points are inserted there;
- the passes stop when the path length changes by < 0.5 mm;
- after the first pass, if the first object did not wrap and the second had a point inside
  (the result of the last segment tried, as OpenSim keeps it), the two swap places.

One pose at a time in Python (real arguments): the reference the vectorised surrogate is to
be checked against (``tools/opensim/multi_wrap_check.py`` compares it with OpenSim's held-out
samples), not fast. Units: m.
"""
from __future__ import annotations

import numpy as np

from .path_cylinder import INSIDE, MANDATORY, NO_WRAP, WRAPPED, wrap_cylinder
from .path_wrap import wrap_ellipsoid, wrap_tangent_points

MAX_PASSES = 8
CONVERGED = 0.0005        # m, GeometryPath::applyWrapObjects


def _wrap(obj, method, p1, p2, single):
    """(action, r1, r2, surface length) of one segment p1 p2 over ``obj`` (its frame, (3,)):
    ``obj`` {"kind": "cylinder", "radius", "length", "quadrant"} or {"kind": "ellipsoid",
    "radii", "quadrant": "all"}; an ellipsoid wrap is MANDATORY (OpenSim's WrapEllipsoid)."""
    if obj["kind"] == "cylinder":
        a, length, r1, r2 = wrap_cylinder(p1[None], p2[None], obj["radius"], obj["length"],
                                          obj["quadrant"], single)
        r1, r2 = r1[0], r2[0]
        return int(a[0]), r1, r2, (float(length[0]) - np.linalg.norm(p1 - r1)
                                   - np.linalg.norm(r2 - p2))
    if obj["quadrant"] != "all":
        raise ValueError(f"ellipsoid quadrant {obj['quadrant']!r} not implemented")
    radii = np.asarray(obj["radii"])
    if (np.sum((p1 / radii) ** 2) - 1 < -1e-4) or (np.sum((p2 / radii) ** 2) - 1 < -1e-4):
        return INSIDE, None, None, 0.0
    axial = method == "axial"
    w, _ = wrap_ellipsoid(p1[None], p2[None], radii, axial)
    if not w[0]:
        return NO_WRAP, None, None, 0.0
    r1, r2, length = wrap_tangent_points(p1[None], p2[None], radii, axial)
    return MANDATORY, r1[0], r2[0], (float(length[0]) - np.linalg.norm(p1 - r1[0])
                                     - np.linalg.norm(r2[0] - p2))


def path_length(points: list[np.ndarray], objects: list[tuple[dict, np.ndarray, str]]) -> float:
    """l_MT of a path with fixed points ``points`` (world, m) and wrap objects ``objects``
    [(object, 4×4 world transform of its frame, PathWrap method)] in PathWrapSet order."""
    single = len(objects) == 1
    path = [(p, None) for p in points]               # (world point, wrap object index)
    surface = {}                                      # object index → wrapped surface length
    order = list(range(len(objects)))
    last = np.inf

    def total():
        s = 0.0
        for (a, oa), (b, ob) in zip(path[:-1], path[1:]):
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
                (a, oa), (b, ob) = path[s], path[s + 1]
                if oa is not None and oa == ob:
                    continue
                pa, pb = (inv @ np.append(a, 1))[:3], (inv @ np.append(b, 1))[:3]
                action, r1, r2, surf = _wrap(obj, method, pa, pb, single)
                result[i] = action
                if action in (MANDATORY, WRAPPED):
                    change = (np.linalg.norm(pa - r1) + surf + np.linalg.norm(r2 - pb)
                              - np.linalg.norm(pb - pa))
                    if action == MANDATORY or change < best_change:
                        best, best_change = (s, r1, r2, surf), change
                    if action == MANDATORY:
                        break
            if best is not None:
                s, r1, r2, surf = best
                w1 = (t_world @ np.append(r1, 1))[:3]
                w2 = (t_world @ np.append(r2, 1))[:3]
                path = path[:s + 1] + [(w1, k), (w2, k)] + path[s + 1:]
                surface[k] = surf
        length = total()
        if abs(length - last) < CONVERGED:
            break
        last = length
        if kk == 0 and len(objects) > 1 and result[0] == NO_WRAP and result[1] == INSIDE:
            order[0], order[1] = 1, 0
            path = [e for e in path if e[1] != 0]
    return total()
