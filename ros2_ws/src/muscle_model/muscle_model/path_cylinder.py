"""OpenSim's WrapCylinder: the wrapped length of a straight path segment over a cylinder.

A reimplementation (not a copy) of the algorithm of OpenSim 4.6's ``WrapCylinder::wrapLine``
and ``_make_spiral_path`` (opensim-core, OpenSim/Simulation/Wrap/WrapCylinder.cpp, Peter Loan;
Apache-2.0) with the helpers of WrapMath.cpp it uses. In the cylinder's frame (axis z through
the origin, radius R, length L centred on z = 0), for a segment p1 p2:

1. ``INSIDE`` if p1 or p2 is closer than R to the (infinite) axis.
2. near12 = p1 + t12 (p2 − p1), near00: the closest points of the line p1 p2 and the axis.
   Unconstrained (quadrant ``all``): ``MANDATORY`` if |near12 − near00| < R and 0 < t12 < 1,
   else ``NO_WRAP``. Constrained (quadrant ±x, ±y: axis w, sign s; sign(0) = +1): if p1 or p2
   is on the active side (sign p_w = s), ``MANDATORY`` on that intersection, else ``WRAPPED``
   if p1, p2 are on different sides and near12 is not on the active side, else ``NO_WRAP``;
   if neither is on the active side, ``WRAPPED``.
3. The tangent-point candidates r1a, r1b from p1 (and r2a, r2b from p2) in the plane z = z_p1
   through p1 normal to the axis: the circle's two tangent points seen from p1.
   Unconstrained: the pair (r1, r2) whose radial directions have the largest dot product.
   Constrained: OpenSim's active-side rule (``_constrained_choice``), which also gives
   far_side_wrap and long_wrap ((r1 − p1 + r2 − p2) · (r1 + r2 radial) < 0).
4. OpenSim slides r1, r2 along the axis to the plane through p1, p2 and an apex point of the
   cylinder (``_slide``); ``NO_WRAP`` if both slid points are beyond ±L/2 in z.
5. The length on the surface: the helix from r1 to r2 through the angle θ between their
   radial directions, OpenSim 4.6's (``_make_spiral_path``): θ = atan2((u × v) · ẑ, u · v)
   signed, its magnitude, or for long_wrap 2π − θ, which is 2π + |θ| (more than a turn) where
   u → v turns clockwise (the TSM's TeresMajor over Tmajscapula: OpenSim's lengths to
   0.01 mm with it, 3.9 mm off with 2π − |θ|). With one wrap object on the path (OpenSim's
   ``singleWrap``) OpenSim keeps the slid points: length |p1 − r1| + √((Rθ)² + Δz²) +
   |r2 − p2|. With several, it moves r1, r2 along the axis until the lines p1 r1 and r2 p2
   are tangent to the helix (to 0.1°): the geodesic, which unrolled onto the plane is a
   straight line, so length = √((d1 + Rθ + d2)² + (z2 − z1)²) with d1 = √(ρ1² − R²) the
   tangent lengths in the plane normal to the axis (ρ: distance from the axis), exact here
   (OpenSim's 0.1° tangency changes the length only to second order).
6. ``spiral_iteration`` (several wrap objects; real arguments): instead of the geodesic,
   OpenSim's own iteration (``_make_spiral_path``, ``_adjust_tangent_point``), for where the
   tangent points end matters (``path_multiwrap``: the other objects then wrap the segments
   to them, and OpenSim's stale wrap points keep a first pass's): the helix from r1 to r2 is
   cut into n = int(length / 2 mm) chords; if n ≥ 2, r1 is slid along the axis (z += 1.5
   (z* − z), z* the point of its axial line nearest the line from p1 through the first
   chord's end) when the angles to the axis of p1 → r1 and of that chord differ by more
   than :data:`TANGENCY_THRESHOLD`, then r2 likewise against the last chord's start — a
   point of the helix rotated from the r1 just adjusted (OpenSim's wrap-point lambda reads
   the current r1; θ and Δz stay the pass's) — and the helix is rebuilt from the slid
   points, at most :data:`MAX_SPIRAL_ITERATIONS` times; with n < 2 (a helix shorter than
   4 mm) the slid points of step 4 are kept. The length is |p1 − r1| + helix + |r2 − p2|
   with the last r1, r2. Those points are up to millimetres from the geodesic's (a chord is
   not the helix' tangent; the over-relaxed steps stop at 0.1°), and where the passes do
   not settle that decides the path: on 5000 random TSM poses the paths over a cylinder
   and an ellipsoid or sphere (Infraspinatus, Subscapularis, TeresMajor) are OpenSim's to
   0.09 mm with it, up to 50 mm off with the geodesic. The length is piecewise (the chord
   count, the 0.1° stop): differences of it across a step of 1e-5 are noise.

In numpy, but step 6, a compiled kernel (:func:`_spiral_rows`, real arguments only).
Every step is smooth in p1, p2 between the switches of the rules and written for complex
arguments (comparisons on real parts), so ∂/∂q can be taken by complex step. Units: m.
"""
from __future__ import annotations

import numpy as np

from neuromuscular_common.kernels import helper, kernel

NO_WRAP, WRAPPED, MANDATORY, INSIDE = 0, 1, 2, 3     # OpenSim's WrapObject::WrapAction
QUADRANTS = {"all": (None, 0), "+x": (0, 1), "-x": (0, -1), "+y": (1, 1), "-y": (1, -1)}
LINE_EPSILON = 1e-5       # WrapMath::IntersectLineSegPlane
SLIDE_REACH = 10.0        # m: OpenSim slides r1, r2 within ±10 along the axis
SPIRAL_CHORD = 0.002      # m: _make_spiral_path's chord length (n = int(length / chord))
TANGENCY_THRESHOLD = np.radians(0.1)   # rad, WrapCylinder.cpp's TANGENCY_THRESHOLD
MAX_SPIRAL_ITERATIONS = 100            # WrapCylinder.cpp's MAX_ITERATIONS
TANGENT_RELAXATION = 1.5  # _adjust_tangent_point: r += 1.5 (intersection − r)
#: WrapMath::NormalizeOrZero: a vector shorter than this (machine epsilon) is no direction
NORMALIZE_EPS = np.finfo(float).eps


def _dot(a, b):
    """a · b over the last axis, without conjugation (complex-step safe)."""
    return (a * b).sum(axis=-1)


def _norm(v):
    return np.sqrt(_dot(v, v))


def _unit(v):
    """v / |v|, or 0 where |v| < machine epsilon (WrapMath::NormalizeOrZero)."""
    n = _norm(v)
    small = np.real(n) < NORMALIZE_EPS
    return np.where(small[..., None], 0.0, v / np.where(small, 1.0, n)[..., None])


def _cross(a, b):
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def _sign(x):
    """OpenSim's DSIGN on the real part: +1 for x ≥ 0, else −1."""
    return np.where(np.real(x) >= 0, 1, -1)


def _angle(u, v, signed: bool = False):
    """The angle in [0, π] between vectors u, v (..., 3) normal to z: atan2(|u × v|, u · v),
    complex-step safe (the sign of the real z cross product makes |·| analytic); ``signed``:
    the angle from u to v about +z, in (−π, π]: atan2((u × v) · ẑ, u · v)."""
    cz = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    c = _dot(u, v)
    s = np.where(np.real(cz) < 0, -1.0, 1.0)
    cz = cz if signed else cz * s
    if not np.iscomplexobj(cz) and not np.iscomplexobj(c):
        return np.arctan2(cz, c)
    xr, yr, xi, yi = np.real(c), np.real(cz), np.imag(c), np.imag(cz)
    return np.arctan2(yr, xr) + 1j * (xr * yi - yr * xi) / (xr * xr + yr * yr)


def _tangent_candidates(p, radius):
    """(a, b, ρ): the circle's two tangent points seen from p in the plane z = p_z (OpenSim's
    r1a = pp + dist (ẑ × v), r1b = pp − dist (ẑ × v), pp = axis point + (R²/ρ) v, v the
    radial unit vector, dist = √(R² − R⁴/ρ²)) and ρ, p's distance from the axis."""
    radial = p * np.array([1.0, 1.0, 0.0])
    rho = _norm(radial)
    v = radial / rho[..., None]
    axis_pt = p - radial
    pp = axis_pt + (radius * radius / rho)[..., None] * v
    dist = np.sqrt(radius * radius - (radius * radius / rho) ** 2)
    u = np.stack([-v[..., 1], v[..., 0], np.zeros_like(v[..., 0])], axis=-1)   # ẑ × v
    return pp + dist[..., None] * u, pp - dist[..., None] * u, rho


def _pick(cond, x, y):
    return np.where(cond[..., None], x, y)


def _constrained_choice(r1a, r1b, r2a, r2b, axis, sign):
    """OpenSim's active-side rule: (take (r1a, r2b) rather than (r1b, r2a), far_side_wrap).
    alpha = ∠(r1a, r2b), beta = ∠(r1b, r2a) (radial parts)."""
    alpha = np.real(_angle(r1a, r2b))
    beta = np.real(_angle(r1b, r2a))
    on = lambda r: _sign(r[..., axis]) == sign                          # noqa: E731
    a1, b1, a2, b2 = on(r1a), on(r1b), on(r2a), on(r2b)
    both = a1 & b1
    none = ~a1 & ~b1
    take_ab = np.where(both, ~a2,
                       np.where(a1 & ~b1, True,
                                np.where(~a1 & b1, False,
                                         np.where(a2, False, np.where(b2, True, alpha > beta)))))
    far = np.where(none & ~a2 & ~b2, True, np.where(take_ab, alpha > beta, ~(alpha > beta)))
    return take_ab, far


def _slide(p1, p2, r1, r2, rho1, rho2, radius, far):
    """OpenSim's preliminary slide of r1, r2 along the axis to the plane through p1, p2 and
    the apex (the cylinder point, on the far side for far_side_wrap, on the axis' normal of
    the plane of p1, p2 and the axis point nearest mpt = p1 + ρ1/(ρ1+ρ2) (p2 − p1)), each
    kept only if the slid point's axial position is nearer the other end's than its own
    (WrapMath::GetClosestPointOnLineToPoint called with the other axis point as the line's
    direction, as OpenSim does: a direction shorter than machine epsilon is zero for
    ``WrapMath::NormalizeOrZero`` and leaves the point at its own end — the other end in the
    plane z = 0 up to rounding keeps the point unslid)."""
    t = rho1 / (rho1 + rho2)
    mpt = p1 + t[..., None] * (p2 - p1)
    axispt = mpt * np.array([0.0, 0.0, 1.0])
    normal = _unit(_cross(_unit(p1 - axispt), _unit(p2 - axispt)))
    vert = _unit(np.stack([-normal[..., 1], normal[..., 0], np.zeros_like(normal[..., 0])],
                          axis=-1))                                       # ẑ × n
    apex1, apex2 = axispt + radius * vert, axispt - radius * vert
    nearer1 = np.real(_dot(mpt - apex1, mpt - apex1)) < np.real(_dot(mpt - apex2, mpt - apex2))
    apex = _pick(nearer1 != far, apex1, apex2)
    plane = _unit(_cross(_unit(p1 - apex), _unit(p2 - apex)))
    d = -_dot(p1, plane)
    z1, z2 = p1[..., 2], p2[..., 2]

    def one(r, own, other):
        dot = 2 * SLIDE_REACH * plane[..., 2]
        ok = np.abs(np.real(dot)) >= LINE_EPSILON
        dot_safe = np.where(ok, dot, 1.0)
        s = (-d - _dot(plane, r) + SLIDE_REACH * plane[..., 2]) / dot_safe
        ok &= (np.real(s) >= -LINE_EPSILON) & (np.real(s) <= 1 + LINE_EPSILON)
        z = r[..., 2] - SLIDE_REACH + 2 * SLIDE_REACH * s
        proj = np.where(np.abs(np.real(other)) < NORMALIZE_EPS, own, z)
        ok &= np.real((proj - other) ** 2) < np.real((own - other) ** 2)
        return np.where(ok, z, r[..., 2])

    zr1, zr2 = one(r1, z1, z2), one(r2, z2, z1)
    return (np.concatenate([r1[..., :2], zr1[..., None]], axis=-1),
            np.concatenate([r2[..., :2], zr2[..., None]], axis=-1))


def wrap_cylinder(p1, p2, radius: float, length: float, quadrant: str = "all",
                  single_wrap: bool = False, spiral_iteration: bool = False):
    """(action, length, r1, r2) of OpenSim's WrapCylinder on segments p1 p2 (..., 3) m in the
    cylinder's frame (real or complex): the WrapAction (NO_WRAP, WRAPPED, MANDATORY, INSIDE;
    the segment is wrapped where WRAPPED or MANDATORY), the segment's length (wrapped:
    |p1 − r1| + surface + |r2 − p2|; else straight) and the tangent points (wrapped rows;
    elsewhere p1, p2). ``single_wrap``: the path has this one wrap object (OpenSim then keeps
    the slid tangent points, module doc step 5). ``spiral_iteration`` (used without
    ``single_wrap``; real arguments only): OpenSim's tangency iteration instead of the
    geodesic (module doc step 6)."""
    if spiral_iteration and (np.iscomplexobj(p1) or np.iscomplexobj(p2)):
        raise ValueError("wrap_cylinder: spiral_iteration takes real points (its stopping "
                         "rules are not differentiable)")
    if quadrant not in QUADRANTS:
        raise ValueError(f"wrap_cylinder: quadrant {quadrant!r}, expected one of "
                         f"{tuple(QUADRANTS)}")
    if not radius > 0 or not length > 0:
        raise ValueError(f"wrap_cylinder: radius {radius} and length {length} must be > 0")
    axis, sign = QUADRANTS[quadrant]
    shape = np.broadcast_shapes(np.shape(p1), np.shape(p2))
    p1 = np.broadcast_to(p1, shape).reshape(-1, 3)
    p2 = np.broadcast_to(p2, shape).reshape(-1, 3)
    d12 = p2 - p1
    straight = _norm(d12)
    rho1_sq = np.real(p1[:, 0] ** 2 + p1[:, 1] ** 2)
    rho2_sq = np.real(p2[:, 0] ** 2 + p2[:, 1] ** 2)
    inside = (rho1_sq < radius * radius) | (rho2_sq < radius * radius)
    # (2) closest points of the line p1 p2 and the axis (WrapMath::IntersectLines)
    rd = np.real(d12)
    u = rd / np.where(np.real(straight) > 0, np.real(straight), 1.0)[:, None]
    cz = np.stack([u[:, 1], -u[:, 0], np.zeros_like(u[:, 0])], axis=-1)     # u × ẑ
    denom = _dot(cz, cz)
    parallel = denom < 1e-12
    denom = np.where(parallel, 1.0, denom)
    w = -np.real(p1)
    ez = np.array([0.0, 0.0, 1.0])
    s_len = np.linalg.det(np.stack([w, np.broadcast_to(ez, w.shape), cz], axis=1)) / denom
    t_ax = np.linalg.det(np.stack([w, u, cz], axis=1)) / denom
    near12 = np.real(p1) + s_len[:, None] * u
    near00 = t_ax[:, None] * ez
    t12 = s_len / np.where(np.real(straight) > 0, np.real(straight), 1.0)
    hits = ~parallel & (_dot(near12 - near00, near12 - near00) < radius * radius) \
        & (t12 > 0) & (t12 < 1)
    if axis is None:
        action = np.where(hits, MANDATORY, NO_WRAP)
    else:
        s1, s2 = _sign(p1[:, axis]) == sign, _sign(p2[:, axis]) == sign
        either = s1 | s2
        other = (_sign(p1[:, axis]) != _sign(p2[:, axis])) & (_sign(near12[:, axis]) != sign)
        action = np.where(either, np.where(hits, MANDATORY, np.where(other, WRAPPED, NO_WRAP)),
                          WRAPPED)
    action = np.where(inside, INSIDE, action)
    out_len = straight.copy()
    r1_out, r2_out = p1.copy(), p2.copy()
    rows = np.flatnonzero((action == WRAPPED) | (action == MANDATORY))
    if len(rows):
        ok, lw, r1, r2 = _wrap_rows(p1[rows], p2[rows], radius, length, axis, sign, single_wrap,
                                    spiral_iteration)
        action[rows[~ok]] = NO_WRAP
        out_len[rows[ok]] = lw[ok]
        r1_out[rows[ok]], r2_out[rows[ok]] = r1[ok], r2[ok]
    return (action.reshape(shape[:-1]), out_len.reshape(shape[:-1]),
            r1_out.reshape(shape), r2_out.reshape(shape))


def _spiral_iteration(p1, p2, r1, r2, radius, long_wrap):
    """Module doc step 6 on rows (m, 3) (real): OpenSim's tangent points r1, r2 and the
    wrapped length |p1 − r1| + helix + |r2 − p2|, from the slid points r1, r2
    (:func:`_spiral_rows`, compiled)."""
    p1, p2, r1, r2 = (np.ascontiguousarray(np.real(x), dtype=float) for x in (p1, p2, r1, r2))
    length, t1, t2 = np.empty(len(p1)), np.empty_like(r1), np.empty_like(r2)
    _spiral_rows(p1, p2, r1, r2, float(radius), np.ascontiguousarray(long_wrap, dtype=bool),
                 length, t1, t2)
    return length, t1, t2


@helper
def _adjust_tangent_point(rz, px, py, pz, rx, ry, pr_xy, wx, wy, wz):
    """OpenSim's ``_adjust_tangent_point`` of r (on its axial line: only z moves) against the
    helix point w from p: (new z, slid). Slid where the angles to the axis of p → r and of
    r → w differ by more than TANGENCY_THRESHOLD: r moves 1.5 × towards the point of its
    axial line nearest the line p w (WrapMath::IntersectLines). A nan angle (p at r) slides
    nothing."""
    pr_z, rw_z = rz - pz, wz - rz
    c = pr_z / np.sqrt(pr_xy + pr_z * pr_z)
    c = 1.0 if c > 1.0 else (-1.0 if c < -1.0 else c)
    alpha = np.arccos(c)
    c = rw_z / np.sqrt((wx - rx) ** 2 + (wy - ry) ** 2 + rw_z * rw_z)
    c = 1.0 if c > 1.0 else (-1.0 if c < -1.0 else c)
    omega = np.arccos(c)
    if not abs(alpha - omega) > TANGENCY_THRESHOLD:
        return rz, False
    dx, dy, dz = wx - px, wy - py, wz - pz
    d = np.sqrt(dx * dx + dy * dy + dz * dz)
    e_z = dz / d
    e_d0 = (dx * (px - rx) + dy * (py - ry) + dz * (pz - rz)) / d
    den = 1.0 - e_z * e_z
    near = rz + (pz - e_z * e_d0 - rz) / (den if den > 0 else 1.0)
    return rz + TANGENT_RELAXATION * (near - rz), True


@kernel("void(f8[:, :], f8[:, :], f8[:, :], f8[:, :], f8, b1[:], f8[:], f8[:, :], f8[:, :])")
def _spiral_rows(p1, p2, s1, s2, radius, long_wrap, length, r1, r2):
    """Module doc step 6, row by row: from the slid points s1, s2 (m, 3) of segments p1 p2
    over a cylinder of ``radius`` (m), OpenSim's tangent points into r1, r2 (m, 3) and the
    wrapped length into ``length`` (m,).

    r1, r2 move only along the axis, so the helix' radial directions (u of r1, v of r2), its
    angle θ and turning axis (ẑ × u, the sign of u × v; OpenSim's rotation about
    unit(u × v)) stay; each pass recomputes the chord count from the axial offset, adjusts
    r1 against the first chord's end from p1, then r2 against the last chord's start from
    p2 — a point rotated from the r1 just adjusted (OpenSim's wrap-point lambda reads the
    current r1; θ and Δz stay the pass's)."""
    for j in range(p1.shape[0]):
        ux, uy = s1[j, 0] / radius, s1[j, 1] / radius
        vx, vy = s2[j, 0] / radius, s2[j, 1] / radius
        theta = np.arctan2(ux * vy - uy * vx, ux * vx + uy * vy)   # OpenSim 4.6: signed about +z
        sweep = theta                                               # OpenSim's sense × θ
        if long_wrap[j]:
            theta = 2 * np.pi - theta
            sweep = -theta
        tx, ty = -uy, ux                                            # ẑ × u: R(angle, ẑ) r1
        pr1 = (s1[j, 0] - p1[j, 0]) ** 2 + (s1[j, 1] - p1[j, 1]) ** 2  # |p → r|² normal to z
        pr2 = (s2[j, 0] - p2[j, 0]) ** 2 + (s2[j, 1] - p2[j, 1]) ** 2
        z1, z2 = s1[j, 2], s2[j, 2]
        count = 0
        while count < MAX_SPIRAL_ITERATIONS:
            dz = z2 - z1
            n = np.floor(np.sqrt((radius * theta) ** 2 + dz * dz) / SPIRAL_CHORD)
            if not n >= 2:                                          # OpenSim adjusts at chord 1
                break
            t = 1.0 / n                                             # the first chord's end
            a = sweep * t
            wx = radius * (ux * np.cos(a) + tx * np.sin(a))
            wy = radius * (uy * np.cos(a) + ty * np.sin(a))
            z1, slid1 = _adjust_tangent_point(z1, p1[j, 0], p1[j, 1], p1[j, 2], s1[j, 0],
                                              s1[j, 1], pr1, wx, wy, z1 + t * dz)
            t = 1.0 - 1.0 / n                                       # the last chord's start
            a = sweep * t
            wx = radius * (ux * np.cos(a) + tx * np.sin(a))
            wy = radius * (uy * np.cos(a) + ty * np.sin(a))
            z2, slid2 = _adjust_tangent_point(z2, p2[j, 0], p2[j, 1], p2[j, 2], s2[j, 0],
                                              s2[j, 1], pr2, wx, wy, z1 + t * dz)
            if not (slid1 or slid2):
                break
            count += 1
        r1[j, 0], r1[j, 1], r1[j, 2] = s1[j, 0], s1[j, 1], z1
        r2[j, 0], r2[j, 1], r2[j, 2] = s2[j, 0], s2[j, 1], z2
        arc = np.sqrt((radius * theta) ** 2 + (z2 - z1) ** 2)
        length[j] = (np.sqrt((p1[j, 0] - s1[j, 0]) ** 2 + (p1[j, 1] - s1[j, 1]) ** 2
                             + (p1[j, 2] - z1) ** 2) + arc
                     + np.sqrt((s2[j, 0] - p2[j, 0]) ** 2 + (s2[j, 1] - p2[j, 1]) ** 2
                               + (z2 - p2[j, 2]) ** 2))


def _wrap_rows(p1, p2, radius, length, axis, sign, single_wrap, spiral_iteration=False):
    """Steps 3-6 of the module doc on rows that wrap: (still wraps after the length check,
    wrapped length, r1, r2)."""
    r1a, r1b, rho1 = _tangent_candidates(p1, radius)
    r2a, r2b, rho2 = _tangent_candidates(p2, radius)
    ax1 = p1 * np.array([0.0, 0.0, 1.0])
    ax2 = p2 * np.array([0.0, 0.0, 1.0])
    if axis is None:
        d = [np.real(_dot(x - ax1, y - ax2)) for x, y in
             ((r1a, r2a), (r1a, r2b), (r1b, r2a), (r1b, r2b))]
        aa = (d[0] > d[1]) & (d[0] > d[2]) & (d[0] > d[3])
        ab = ~aa & (d[1] > d[2]) & (d[1] > d[3])
        ba = ~aa & ~ab & (d[2] > d[3])
        r1 = _pick(aa | ab, r1a, r1b)
        r2 = _pick(aa | ba, r2a, r2b)
        far = np.zeros(len(p1), bool)
        long_wrap = far
    else:
        take_ab, far = _constrained_choice(r1a, r1b, r2a, r2b, axis, sign)
        r1 = _pick(take_ab, r1a, r1b)
        r2 = _pick(take_ab, r2b, r2a)
        sum_musc = (r1 - p1) + (r2 - p2)
        sum_r = (r1 - ax1) + (r2 - ax2)
        long_wrap = np.real(_dot(sum_r, sum_musc)) < 0
    # OpenSim 4.6's _make_spiral_path: θ = atan2((u × v) · ẑ, u · v), signed, and for a long
    # wrap 2π − θ: where u → v turns clockwise that is 2π + |θ|, more than a turn
    theta = _angle(r1 - ax1, r2 - ax2, signed=True)
    theta = np.where(long_wrap, 2 * np.pi - theta, np.abs(theta) if not np.iscomplexobj(theta)
                     else theta * np.where(np.real(theta) < 0, -1.0, 1.0))
    s1, s2 = _slide(p1, p2, r1, r2, rho1, rho2, radius, far)
    half = 0.5 * length
    beyond = lambda z: (np.real(z) < -half) | (np.real(z) > half)      # noqa: E731
    ok = ~(beyond(s1[:, 2]) & beyond(s2[:, 2]))
    if single_wrap:
        arc = np.sqrt((radius * theta) ** 2 + (s2[:, 2] - s1[:, 2]) ** 2)
        return ok, _norm(p1 - s1) + arc + _norm(s2 - p2), s1, s2
    if spiral_iteration:
        return (ok, *_spiral_iteration(p1, p2, s1, s2, radius, long_wrap))
    d1 = np.sqrt(rho1 * rho1 - radius * radius)
    d2 = np.sqrt(rho2 * rho2 - radius * radius)
    horizontal = d1 + radius * theta + d2
    dz = p2[:, 2] - p1[:, 2]
    z1 = p1[:, 2] + dz * d1 / horizontal
    z2 = p1[:, 2] + dz * (d1 + radius * theta) / horizontal
    g1 = np.concatenate([r1[:, :2], z1[:, None]], axis=-1)
    g2 = np.concatenate([r2[:, :2], z2[:, None]], axis=-1)
    return ok, np.sqrt(horizontal * horizontal + dz * dz), g1, g2
