"""OpenSim's WrapTorus in numpy: the wrapped length of a straight path segment through a torus.

A reimplementation (not a copy) of the algorithm of OpenSim 4.6's ``WrapTorus::wrapLine`` and
``findClosestPoint`` (opensim-core, OpenSim/Simulation/Wrap/WrapTorus.cpp, Peter Loan;
Apache-2.0). In the torus's frame (axis z through the origin; ``outer_radius`` R the radius of
the tube's centre circle in z = 0, ``inner_radius`` r the tube's), for a segment p1 p2:

1. The point of the line closest to the circle, as OpenSim finds it: twice, from p1 towards p2
   and from p2 towards p1, a root u of OpenSim's residual
   f(u) = 2 x₀·n̂ + 2u − 4R (c₄u + c₃)/ρ(u) along x(u) = x₀ + u n̂ (ρ: the distance of x(u)
   from the axis; c₃ = x₀·n̂ and c₄ = |n̂|² over x, y), found by Levenberg–Marquardt from
   u = 0 (lmdif, tolerances 1e-4). That residual is the derivative of the squared distance
   to the circle of radius *2R*, not R (OpenSim's factor; reproduced). Here: Newton's method
   from u = 0 on the real parts, the step halved while |f| does not decrease (lmdif's
   trust region in one dimension takes the Newton step once it is inside it), to rounding;
   then one Newton step on the complex residual gives the complex-step derivative.
2. Of the two line points, the one nearer the circle (radius R); with a quadrant (axis w,
   sign s) the one with sign(x_w) = s, the nearer if both, ``NO_WRAP`` if neither. Its
   radial projection c (|c| = R, z = 0) is the circle point.
3. A cylinder of radius r and length 10 000 (``path_cylinder.wrap_cylinder``) with its axis
   through c along the circle's tangent, its x axis −ĉ (towards the torus's axis), its y
   axis −ẑ, quadrant ``+x``: so the path is wrapped round the inside of the ring (a path
   through the hole). The points in the cylinder's frame: M (p − c), M's rows those axes.
4. The segment is ``WRAPPED`` (OpenSim's WrapTorus never returns ``MANDATORY`` or
   ``INSIDE``) where the cylinder wraps it; its length is the cylinder's (with the
   cylinder's single-wrap rule: ``single_wrap`` for a path with this one wrap object).

Where the cylinder does not wrap, OpenSim's WrapTorus still returns ``wrapped`` with no wrap
points, and its GeometryPath then compares that segment's length change, computed from the
*previous* wrap's tangent points, with the other segments': on a path of one segment that
is no wrap (as here, ``NO_WRAP``); on several it can hide another segment's wrap, which is
not reproduced (state-dependent).

Written for complex arguments (comparisons on real parts), so ∂/∂q can be taken by complex
step. Units: m; points (..., 3).
"""
from __future__ import annotations

import numpy as np

from .path_cylinder import INSIDE, MANDATORY, NO_WRAP, WRAPPED, _dot, _sign, wrap_cylinder
from .path_sphere import QUADRANTS, quadrant_axis

CYLINDER_LENGTH = 10000.0     # m, WrapTorus.cpp's CYL_LENGTH
NEWTON_STEPS = 60
HALVINGS = 30

__all__ = ["wrap_torus", "closest_circle_point", "INSIDE", "MANDATORY", "NO_WRAP", "WRAPPED"]


def _residual(u, x0, n, radius):
    """OpenSim's residual f(u) and f'(u) (module doc, step 1), (m,)."""
    c3 = x0[:, 0] * n[:, 0] + x0[:, 1] * n[:, 1]
    c4 = n[:, 0] * n[:, 0] + n[:, 1] * n[:, 1]
    c5 = x0[:, 0] * x0[:, 0] + x0[:, 1] * x0[:, 1]
    rho = np.sqrt(u * u * c4 + 2.0 * c3 * u + c5)
    g = c4 * u + c3
    f = 2.0 * _dot(x0, n) + 2.0 * u - 4.0 * radius * g / rho
    df = 2.0 - 4.0 * radius * (c4 / rho - g * g / rho ** 3)
    return f, df


def _root(x0, n, radius):
    """The root u (m,) of the residual that OpenSim's lmdif reaches from u = 0 (module doc)."""
    xr, nr = np.real(x0), np.real(n)
    u = np.zeros(len(xr))
    f, df = _residual(u, xr, nr, radius)
    for _ in range(NEWTON_STEPS):
        step = -f / np.where(df == 0, 1.0, df)
        new = u + step
        fn, dfn = _residual(new, xr, nr, radius)
        for _ in range(HALVINGS):           # backtrack while |f| does not decrease
            bad = np.abs(fn) > np.abs(f)
            if not bad.any():
                break
            step = np.where(bad, 0.5 * step, step)
            new = u + step
            fn, dfn = _residual(new, xr, nr, radius)
        done = np.abs(new - u) <= 1e-15 * (1.0 + np.abs(u))
        u, f, df = new, fn, dfn
        if done.all():
            break
    if np.iscomplexobj(x0) or np.iscomplexobj(n):
        fc, _ = _residual(u + 0j, x0, n, radius)
        u = u - fc / df
    return u


def closest_circle_point(p1, p2, radius: float, quadrant: str = "all"):
    """(found (m,) bool, c (m, 3)): OpenSim's point of the circle |c| = ``radius``, z = 0
    nearest the line p1 p2 (m, 3) (module doc, steps 1-2); ``found`` False where a quadrant
    rules both line points out."""
    axis, sign = quadrant_axis(quadrant, QUADRANTS)
    d = p2 - p1
    n = d / np.sqrt(_dot(d, d))[:, None]
    a1 = p1 + _root(p1, n, radius)[:, None] * n
    a2 = p2 + _root(p2, -n, radius)[:, None] * (-n)

    def dist(a):
        ar = np.real(a)
        rho = np.sqrt(ar[:, 0] ** 2 + ar[:, 1] ** 2)
        return np.sqrt(np.maximum(_dot(ar, ar) + radius * radius - 2.0 * radius * rho, 0.0))

    nearer1 = dist(a1) < dist(a2)
    found = np.ones(len(p1), bool)
    if axis is None:
        first = nearer1
    else:
        on1 = _sign(np.real(a1[:, axis])) == sign
        on2 = _sign(np.real(a2[:, axis])) == sign
        first = np.where(on1 & on2, nearer1, on1)
        found = on1 | on2
    a = np.where(first[:, None], a1, a2)
    rho = np.sqrt(a[:, 0] ** 2 + a[:, 1] ** 2)
    c = np.stack([a[:, 0] * radius / rho, a[:, 1] * radius / rho, np.zeros_like(rho)], axis=-1)
    return found, c


def wrap_torus(p1, p2, inner_radius: float, outer_radius: float, quadrant: str = "all",
               single_wrap: bool = False):
    """(action, length, r1, r2) of OpenSim's WrapTorus on segments p1 p2 (..., 3) m in the
    torus's frame (real or complex): the WrapAction (``NO_WRAP`` or ``WRAPPED``, module doc
    step 4), the segment's length (wrapped: the cylinder's |p1 − r1| + surface + |r2 − p2|;
    else straight) and the tangent points in the torus's frame (wrapped rows; elsewhere p1,
    p2). ``inner_radius``: the tube's radius; ``outer_radius``: its centre circle's (m)."""
    if not 0 < inner_radius < outer_radius:
        raise ValueError(f"wrap_torus: need 0 < inner_radius ({inner_radius}) < outer_radius "
                         f"({outer_radius})")
    shape = np.broadcast_shapes(np.shape(p1), np.shape(p2))
    p1 = np.broadcast_to(p1, shape).reshape(-1, 3)
    p2 = np.broadcast_to(p2, shape).reshape(-1, 3)
    d = p1 - p2
    out_len = np.sqrt(_dot(d, d))
    r1_out, r2_out = p1.copy(), p2.copy()
    action = np.full(len(p1), NO_WRAP)
    found, c = closest_circle_point(p1, p2, outer_radius, quadrant)
    rows = np.flatnonzero(found)
    if len(rows) == 0:
        return (action.reshape(shape[:-1]), out_len.reshape(shape[:-1]), r1_out.reshape(shape),
                r2_out.reshape(shape))
    c = c[rows]
    x_ax = -c / outer_radius                                  # rows of M: −ĉ, −ẑ, −ĉ × ẑ
    y_ax = np.broadcast_to(np.array([0.0, 0.0, -1.0]), c.shape)
    z_ax = np.stack([-x_ax[:, 1], x_ax[:, 0], np.zeros(len(rows))], axis=-1)
    m = np.stack([x_ax, y_ax, z_ax], axis=1)                  # (rows, 3, 3)
    q1 = np.einsum("nij,nj->ni", m, p1[rows] - c)
    q2 = np.einsum("nij,nj->ni", m, p2[rows] - c)
    a, length, s1, s2 = wrap_cylinder(q1, q2, inner_radius, CYLINDER_LENGTH, "+x", single_wrap)
    w = (a == WRAPPED) | (a == MANDATORY)
    rw = rows[w]
    action[rw] = WRAPPED
    out_len[rw] = length[w]
    r1_out[rw] = np.einsum("nji,nj->ni", m[w], s1[w]) + c[w]
    r2_out[rw] = np.einsum("nji,nj->ni", m[w], s2[w]) + c[w]
    return (action.reshape(shape[:-1]), out_len.reshape(shape[:-1]), r1_out.reshape(shape),
            r2_out.reshape(shape))
