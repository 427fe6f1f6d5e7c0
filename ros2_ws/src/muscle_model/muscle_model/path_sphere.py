"""OpenSim's WrapSphere in numpy: the wrapped length of a straight path segment over a sphere.

A reimplementation (not a copy) of the algorithm of OpenSim 4.6's ``WrapSphere::wrapLine``
(opensim-core, OpenSim/Simulation/Wrap/WrapSphere.cpp, Peter Loan; Apache-2.0), with the
quadrant rules of WrapObject.cpp (``±x``, ``±y``, ``±z``: axis w, sign s; sign(0) = +1). In
the sphere's frame (centre 0, radius R), for a segment p1 p2:

1. ``INSIDE`` if |p1| < R or |p2| < R; ``NO_WRAP`` unless the line p2 + λ (p1 − p2) meets
   the sphere at two λ in (0, 1) (for every quadrant: a constrained sphere, unlike a
   cylinder, never wraps a segment whose line misses it).
2. The tangent-point candidates r1a, r1b from p1 (r2a, r2b from p2) in the plane of p1, p2
   and the centre: p + |p| cos α (cos α ŷ ∓ sin α ẑ), ŷ = −p/|p|, ẑ = n̂ × ŷ, α = asin(R/|p|),
   n̂ the plane's normal unit(unit(p1 − p2) × unit(p2)).
3. Unconstrained (quadrant ``all``): the pair whose radial directions have the largest dot
   product (the short way round), action ``WRAPPED`` (OpenSim's default return: the
   multi-wrap iteration then compares it with the other segments). Constrained: if p1 or p2
   is on the active side, ``MANDATORY`` when the line's point closest to the centre, mm, is
   within R and 0 < tt < 1 (tt: its distance from p1 in metres, as OpenSim measures it
   along a unit direction), else ``WRAPPED`` if p1, p2 are on different sides and mm is not
   on the active side, else ``NO_WRAP``; and unless both are on the active side, r1 (r2) is
   the candidate nearer the direction −(p1 + p2), both flipped to the others if (r1 − p1 +
   r2 − p2) points away from the active side, and the wrap is a far-side one if
   (r1 + r2) · (r1 − p1 + r2 − p2) < 0.
4. The length on the surface is R θ, θ = acos(r̂1 · r̂2) (exact: OpenSim's wrap points are
   for display only). For a far-side wrap OpenSim takes θ = −(2π − θ): the surface length is
   then *negative*, −R (2π − θ), and so is OpenSim's muscle length's share of it; this is
   reproduced as OpenSim 4.6 computes it (checked against it in ``test_path_sphere.py``).

OpenSim falls back to the previous pose's tangent points when the line passes within 1e-5
(relative) of the centre; here the plane is then undefined and the rows are returned as
OpenSim would not (``DEGENERATE`` flags them; the tests avoid such poses).

Every step is smooth in p1, p2 between the switches of the rules and written for complex
arguments (comparisons on real parts), so ∂/∂q can be taken by complex step. Units: m;
points (..., 3).
"""
from __future__ import annotations

import numpy as np

from .path_cylinder import (INSIDE, MANDATORY, NO_WRAP, WRAPPED, _cross, _dot, _norm, _pick,
                            _sign, _unit)

QUADRANTS = {"all": (None, 0), "+x": (0, 1), "-x": (0, -1), "+y": (1, 1), "-y": (1, -1),
             "+z": (2, 1), "-z": (2, -1)}
DEGENERATE = 1e-5           # |unit(p1 − p2) × unit(p2)| below which OpenSim gives up


def quadrant_axis(quadrant: str, allowed: dict = QUADRANTS) -> tuple[int | None, int]:
    """(axis index or None, sign) of an OpenSim quadrant name (WrapObject.cpp accepts ``x``,
    ``+x``, ``X``, ``+X``, ``-x``, ``-X``, the same for y and z, ``all``/``ALL``/``All``);
    ValueError naming the accepted ones otherwise."""
    q = quadrant.strip()
    if q.lower() == "all":
        q = "all"
    else:
        q = q.lower()
        q = q if q.startswith(("+", "-")) else "+" + q
    if q not in allowed:
        raise ValueError(f"quadrant {quadrant!r}, expected one of {tuple(allowed)}")
    return allowed[q]


def _acos_unit(c):
    """acos of a cosine, real or complex-step (numpy's complex arccos is analytic)."""
    if np.iscomplexobj(c):
        return np.arccos(c)
    return np.arccos(np.clip(c, -1.0, 1.0))


def _candidates(p, n, radius):
    """The two tangent points (a, b) (..., 3) seen from p in the plane of normal n̂ through
    the centre (module doc, step 2)."""
    d = _norm(p)
    y = -p / d[..., None]
    z = _cross(n, y)
    alpha = np.arcsin(radius / d)
    c, s, reach = np.cos(alpha), np.sin(alpha), (d * np.cos(alpha))[..., None]
    return (p + reach * (c[..., None] * y - s[..., None] * z),
            p + reach * (c[..., None] * y + s[..., None] * z))


def wrap_sphere(p1, p2, radius: float, quadrant: str = "all"):
    """(action, length, r1, r2) of OpenSim's WrapSphere on segments p1 p2 (..., 3) m in the
    sphere's frame (real or complex): the WrapAction (NO_WRAP, WRAPPED, MANDATORY, INSIDE of
    ``path_cylinder``; wrapped where WRAPPED or MANDATORY), the segment's length (wrapped:
    |p1 − r1| + R θ + |r2 − p2|, module doc; else straight) and the tangent points (wrapped
    rows; elsewhere p1, p2)."""
    axis, sign = quadrant_axis(quadrant)
    if not radius > 0:
        raise ValueError(f"wrap_sphere: radius {radius} must be > 0")
    shape = np.broadcast_shapes(np.shape(p1), np.shape(p2))
    p1 = np.broadcast_to(p1, shape).reshape(-1, 3)
    p2 = np.broadcast_to(p2, shape).reshape(-1, 3)
    rp1, rp2 = np.real(p1), np.real(p2)
    straight = _norm(p1 - p2)
    r_sq = radius * radius
    inside = (_dot(rp1, rp1) < r_sq) | (_dot(rp2, rp2) < r_sq)
    ri = rp1 - rp2
    qa, qb, qc = _dot(ri, ri), 2.0 * _dot(rp2, ri), _dot(rp2, rp2) - r_sq
    disc = qb * qb - 4.0 * qa * qc
    root = np.sqrt(np.where(disc > 0, disc, 0.0))
    qa2 = 2.0 * np.where(qa > 0, qa, 1.0)
    l1, l2 = (-qb + root) / qa2, (-qb - root) / qa2
    meets = (disc >= 0) & (l1 > 0) & (l1 < 1) & (l2 > 0) & (l2 < 1)
    action = np.where(inside, INSIDE, np.where(meets, WRAPPED, NO_WRAP))
    if axis is not None:
        s1, s2 = _sign(rp1[:, axis]) == sign, _sign(rp2[:, axis]) == sign
        u = _unit(ri)
        tt = _dot(rp1, u)                              # distance p1 → mm along p1 → p2
        mm = rp1 - tt[:, None] * u
        hit = (_dot(mm, mm) < r_sq) & (tt > 0) & (tt < 1)
        other = (_sign(rp1[:, axis]) != _sign(rp2[:, axis])) & (_sign(mm[:, axis]) != sign)
        rule = np.where(hit, MANDATORY, np.where(other, WRAPPED, NO_WRAP))
        action = np.where((action == WRAPPED) & (s1 | s2), rule, action)
    out_len = straight.copy()
    r1_out, r2_out = p1.copy(), p2.copy()
    rows = np.flatnonzero((action == WRAPPED) | (action == MANDATORY))
    if len(rows):
        lw, r1, r2 = _wrap_rows(p1[rows], p2[rows], radius, axis, sign)
        out_len[rows], r1_out[rows], r2_out[rows] = lw, r1, r2
    return (action.reshape(shape[:-1]), out_len.reshape(shape[:-1]),
            r1_out.reshape(shape), r2_out.reshape(shape))


def degenerate(p1, p2) -> np.ndarray:
    """Where OpenSim's WrapSphere gives up on the plane (the line through the centre) and
    reuses the previous pose's tangent points, (...,) bool."""
    p1, p2 = np.real(np.asarray(p1)), np.real(np.asarray(p2))
    return _norm(_cross(_unit(p1 - p2), _unit(p2))) < DEGENERATE


def _wrap_rows(p1, p2, radius, axis, sign):
    """Steps 2-4 of the module doc on rows that wrap: (length, r1, r2)."""
    n = _unit(_cross(_unit(p1 - p2), _unit(p2)))
    r1a, r1b = _candidates(p1, n, radius)
    r2a, r2b = _candidates(p2, n, radius)
    u1a, u1b, u2a, u2b = (np.real(_unit(r)) for r in (r1a, r1b, r2a, r2b))
    j1, j2, j3, j4 = _dot(u1a, u2a), _dot(u1a, u2b), _dot(u1b, u2a), _dot(u1b, u2b)
    aa = (j1 > j2) & (j1 > j3) & (j1 > j4)
    ab = ~aa & (j2 > j3) & (j2 > j4)
    ba = ~aa & ~ab & (j3 > j4)
    take1a, take2a = aa | ab, aa | ba
    far = np.zeros(len(p1), bool)
    if axis is not None:
        rp1, rp2 = np.real(p1), np.real(p2)
        free = ~((_sign(rp1[:, axis]) == sign) & (_sign(rp2[:, axis]) == sign))
        towards = _unit(-rp1 - rp2)
        c1a = _dot(u1a, towards) > _dot(u1b, towards)
        c2a = _dot(u2a, towards) > _dot(u2b, towards)
        g1, g2 = np.real(_pick(c1a, r1a, r1b)), np.real(_pick(c2a, r2a, r2b))
        flip = _unit((g1 - rp1) + (g2 - rp2))[:, axis] * sign < 0
        c1a, c2a = c1a != flip, c2a != flip
        g1, g2 = np.real(_pick(c1a, r1a, r1b)), np.real(_pick(c2a, r2a, r2b))
        far_c = _dot(g1 + g2, (g1 - rp1) + (g2 - rp2)) < 0
        take1a = np.where(free, c1a, take1a)
        take2a = np.where(free, c2a, take2a)
        far = free & far_c
    r1, r2 = _pick(take1a, r1a, r1b), _pick(take2a, r2a, r2b)
    theta = _acos_unit(_dot(_unit(r1), _unit(r2)))
    theta = np.where(far, -(2 * np.pi - theta), theta)
    return _norm(p1 - r1) + radius * theta + _norm(r2 - p2), r1, r2
