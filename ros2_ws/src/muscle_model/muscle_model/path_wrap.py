"""OpenSim's WrapEllipsoid: the wrapped length of a straight path segment over an ellipsoid.

A reimplementation (not a copy) of the algorithm of OpenSim 4.6's ``WrapEllipsoid::wrapLine``
(opensim-core, OpenSim/Simulation/Wrap/WrapEllipsoid.cpp, Peter Loan; Apache-2.0), for the
``hybrid`` method on an unconstrained (``quadrant all``) ellipsoid, as the shoulder muscles of
the monkey arm use it over SHOULDER_HUMERUS. In the ellipsoid's frame (centre 0, semi-axes
a along x, y, z), all coordinates scaled by 3 / (a_x + a_y + a_z) as OpenSim does:

1. No wrap if p1 or p2 is inside (Σ (p/a)² − 1 < −1e-4), if p1 and p2 are collinear with the
   centre, or unless the line p2 + λ (p1 − p2) meets the ellipsoid at two λ in (0, 1) (r1, r2).
2. The point c1 that fixes the wrapping plane (the plane through p1, p2 and c1):
   - Frans: on the axis k most parallel to the line, s_v = the line's point with x_k = 0 and
     c1 = its closest point on the ellipse x_k = 0 (used alone when μ_k = |û_k| > 0.9, faded
     out when s_v is near or beyond the ends of r1 r2);
   - fan: the mean direction of the unit vectors from the points of r1 r2 to their closest
     ellipsoid points (OpenSim sums 298 samples; here the same integral by Gauss–Legendre on
     the pieces either side of the plane x_j = 0 of the smallest semi-axis j, where the
     closest point of an interior point jumps), c1 = the closest point of mid + that unit
     vector (used alone for μ_k ≤ 0.7073, blended with Frans's between). With
     ``exact_fan`` (``_wrapped_length``) OpenSim's own sum of the 298 blades, each with
     OpenSim's closest point (:func:`opensim_closest_point`: inside the ellipsoid its Newton
     can end on another stationary point of the distance).
3. The tangent points r1, r2 from p1, p2 in that plane, on c1's side (OpenSim iterates from
   c1 to 1e-8 in its normalised units; solved exactly here: the plane, the polar plane
   r · (p/a²) = 1 of p and the ellipsoid, a quadratic).
4. The length on the surface: the curve of the plane from r1 to r2 through the short way,
   the ellipsoid points along rays from the plane's point a0 on the axis of the plane
   normal's largest component (OpenSim: a polyline of int(|r1 − r2| / 1 mm) segments, ≤ 499;
   here a fixed ARC_SEGMENTS, so the length is smooth: they differ by micrometres).

A constrained ellipsoid (quadrant ±x, ±y, ±z: axis w, sign s; only through
``path_multiwrap.path_lengths``, ``_wrapped_length(quadrant=…)``), as WrapEllipsoid.cpp: if
c1 lies on the inactive side (sign c1_w ≠ s, sign(0) = +1), it is mirrored (c1_w → −c1_w;
the tangent points start there) and, with the fan's weight f (1 for the fan alone, 1 − t in
the Frans/fan blend, else 1 − (μ − 0.7073) / (0.9 − 0.7073), at most 1) if f > 0, moved to
the closest point of (…, (1 − f) c1_w, …); then, where OpenSim's polyline has ≥ 2 chords
(|r1 − r2| ≥ 2 mm, int(|r1 − r2| / 1 mm) ≤ 499 chords), the wrap is taken the far way round
if its first chord turns back towards p1 or its last towards p2, its length that polyline's
(arm26's TRIlonghh, quadrant +z, is OpenSim's to 0.06 mm, 7.5 mm without the rule; with the
quadrants reversed its BIClong takes the far side at half the reference poses and matches
OpenSim). Of the two exact tangent points from each end, the one nearest where OpenSim's
``calcTangentPoint`` iteration ends (:func:`_iterated_tangent_point`, compiled; constrained
ellipsoids only) — near a tip it is not the one nearest its start. The segment
still wraps only where its line meets the ellipsoid (MANDATORY). PathWrap method ``midpoint`` (``midpoint=True``): c1 is the closest point of the middle of
r1 r2 instead of step 2's, the rest as hybrid (WrapEllipsoid.cpp's ``else // method ==
midpoint``). The wrapped segment's length is |p1 − r1| + surface length + |r2 − p2|. Every step is a
smooth function of p1 and p2 between the switches of step 1 and of the Frans/fan blend, and
is written for complex arguments too, so ``∂/∂q`` can be taken by complex step (no
subtraction: exact to rounding); numpy, but for the real-valued tangent iteration, a kernel. Comparisons use real parts. Units: m; shapes (..., 3).
"""
from __future__ import annotations

import numpy as np

from neuromuscular_common.kernels import helper, kernel

from .path_kinematics import SegmentKinematics

MU_BLEND_MIN = 0.7073      # OpenSim's constants (WrapEllipsoid.cpp)
MU_BLEND_MAX = 0.9
SV_BOUNDARY_BLEND = 0.3
INSIDE_TOLERANCE = 1e-4
FAN_SAMPLES = 300          # OpenSim's fan: samples i / 300, i = 1 … 298
FAN_NODES = 8              # Gauss–Legendre nodes per piece of the fan integral
ARC_SEGMENTS = 16
NEWTON_STEPS = 40         # closest_point: at most (converged to rounding in ≤ 12)
METHODS = ("hybrid", "axial")
PINNED = 1e3              # × the largest semi-axis: the Frans ellipse's pinned axis

_GL_X, _GL_W = np.polynomial.legendre.leggauss(FAN_NODES)


def _dot(a, b):
    """a · b over the last axis, without conjugation (complex-step safe)."""
    return (a * b).sum(axis=-1)


def _unit(v):
    return v / np.sqrt(_dot(v, v))[..., None]


def _unit_or_zero(v):
    """OpenSim's ``Mtx::Normalize``: v / |v|, the zero vector left zero (a fan sample on the
    surface is its own closest point: its blade adds nothing)."""
    m = np.sqrt(_dot(v, v))
    zero = np.real(m) == 0.0
    return v / np.where(zero, 1.0, m)[..., None]


def _atan2(y, x):
    """arctan2 for real or complex-step arguments: the real angle plus the first-order
    imaginary part (x dy − y dx) / (x² + y²)."""
    if not np.iscomplexobj(y) and not np.iscomplexobj(x):
        return np.arctan2(y, x)
    xr, yr, xi, yi = np.real(x), np.real(y), np.imag(x), np.imag(y)
    return np.arctan2(yr, xr) + 1j * (xr * yi - yr * xi) / (xr * xr + yr * yr)


_NEXT, _AFTER = [1, 2, 0], [2, 0, 1]


def _cross(a, b):
    """a × b over the last axis (3), broadcasting."""
    return a[..., _NEXT] * b[..., _AFTER] - a[..., _AFTER] * b[..., _NEXT]


def closest_point(u, a):
    """The point of the ellipsoid Σ (x/a)² = 1 closest to u, inside or outside, (n, 3) with
    semi-axes a (3,) or per row (n, 3) (a semi-axis of PINNED with u = 0 there: the closest
    point of the ellipse of the other two, as OpenSim's Frans technique takes it): x = a² u /
    (t + a²) with t the root of g(t) = Σ (a u / (t + a²))² = 1 on t > −min a² (g decreases
    there: one root). Newton on the real parts from max(Eberly's lower bound −a_m² + a_m |u_m|
    (m: the smallest semi-axis), 0 for u outside) converges monotonically (g convex) to
    rounding; for complex-step arguments one more Newton step on the complex g then gives t's
    imaginary part (first order: −Im g / g')."""
    a = np.broadcast_to(a, u.shape)
    rows = np.arange(u.shape[0])
    m = np.argmin(np.real(a), axis=-1)
    am, ur = a[rows, m], np.real(u)
    um = ur[rows, m]
    a2 = (a * a).T
    au2 = ((a * ur) ** 2).T
    t = -am * am + am * np.abs(um) + 1e-14 * am * am
    t = np.where(np.sum(au2 / (a2 * a2), axis=0) > 1.0, np.maximum(t, 0.0), t)
    active = np.ones(t.shape, bool)       # a converged row stops: batch-independent bits
    for _ in range(NEWTON_STEPS):
        inv = 1.0 / (t + a2)
        w = au2 * inv
        w *= inv
        g = w[0] + w[1] + w[2] - 1.0
        w *= inv
        step = g / (2.0 * (w[0] + w[1] + w[2]))
        t = np.where(active, t + step, t)
        active &= np.abs(step) > 1e-15 * (1.0 + np.abs(t))
        if not active.any():
            break
    if np.iscomplexobj(u):
        au2 = ((a * u) ** 2).T
        inv = 1.0 / (t + a2)
        w = au2 * inv
        w *= inv
        g = w[0] + w[1] + w[2] - 1.0
        w *= inv
        t = t + g / (2.0 * np.real(w[0] + w[1] + w[2]))
    return (a2 * u.T / (t + a2)).T


def opensim_closest_point(u, a):
    """OpenSim's ``WrapEllipsoid::findClosestPoint`` (general case: Eberly's Newton on the
    polynomial P²Q²R² − a²u²Q²R² − b²v²P²R² − c²w²P²Q², P = t + a², …, from t = 0 for a point
    inside, t = max a · |u| outside; converged where |f| < 1e-9, at most 64 steps), (n, 3)
    points u, semi-axes a (3,); (closest points (n, 3), converged (n,) bool). Inside the
    ellipsoid the polynomial's Newton can end on a root below −min a² (a stationary point of
    the distance, not the closest one), as OpenSim's does: the fan's blades near the centre."""
    ur = np.real(u)
    a2 = np.real(a) ** 2
    u2 = ur * ur
    a2u2 = a2 * u2
    inside = _dot(ur / np.real(a), ur / np.real(a)) < 1.0
    t = np.where(inside, 0.0, np.real(a).max() * np.sqrt(_dot(ur, ur)))
    done = np.zeros(t.shape, bool)
    t_end = t.copy()
    for _ in range(64):
        p, q, r = t + a2[0], t + a2[1], t + a2[2]
        p2, q2, r2 = p * p, q * q, r * r
        f = p2 * q2 * r2 - a2u2[:, 0] * q2 * r2 - a2u2[:, 1] * p2 * r2 - a2u2[:, 2] * p2 * q2
        new = ~done & (np.abs(f) < 1e-9)
        t_end = np.where(new, t, t_end)
        done |= new
        if done.all():
            break
        pq, pr, qr, pqr = p * q, p * r, q * r, p * q * r
        fp = 2.0 * (pqr * (qr + pr + pq) - a2u2[:, 0] * qr * (q + r) - a2u2[:, 1] * pr * (p + r)
                    - a2u2[:, 2] * pq * (p + q))
        t = np.where(done, t, t - f / fp)
    t_end = t_end[:, None]
    if np.iscomplexobj(u) or np.iscomplexobj(a):
        # t's first-order imaginary part: one Newton step of g = Σ (a u / (t + a²))² − 1
        aa = a * a
        inv = 1.0 / (t_end + aa)
        w = (a * u) ** 2 * inv * inv
        g = w.sum(axis=-1, keepdims=True) - 1.0
        t_end = t_end + 1j * np.imag(g / (2.0 * np.real((w * inv).sum(axis=-1, keepdims=True))))
        return aa * u / (t_end + aa), done
    return a2 * ur / (t_end + a2), done


def _fan_direction(r1, r12, a, extra=None, exact=False):
    """Unit mean of the fan blades unit(closest(s) − s) over s = r1 + τ r12, τ over
    [0.5, 298.5] / 300 (OpenSim's 298 samples as a midpoint rule), by Gauss–Legendre on the
    pieces either side of τ where s crosses the plane of the smallest semi-axis, (n, 3);
    ``exact``: OpenSim's own sum over its 298 samples τ = i / 300, i = 1 … 298 (19× the
    closest points; where s passes near the ellipsoid's centre the blades turn within a few
    samples and the quadrature's plane is off: the TSM's TrapeziusScapula_I 40 mm at one
    random pose). ``extra``: (points (m, 3), semi-axes (m, 3)) whose closest points are
    computed in the same batch, returned second."""
    n = r1.shape[0]
    if exact:
        taus = np.broadcast_to(np.arange(1, FAN_SAMPLES - 1) / FAN_SAMPLES, (n, FAN_SAMPLES - 2))
        s = (r1[:, None, :] + taus[:, :, None] * r12[:, None, :]).reshape(-1, 3)
        c, ok = opensim_closest_point(s, a)
        c, ok = c.reshape(n, -1, 3), ok.reshape(n, -1)
        if not ok.all():
            # OpenSim leaves the output as it was: the previous blade's point (the first
            # blade's: the true closest point)
            c[:, 0] = np.where(ok[:, :1], c[:, 0], closest_point(s.reshape(n, -1, 3)[:, 0], a))
            last = np.maximum.accumulate(np.where(ok, np.arange(ok.shape[1])[None], 0), axis=1)
            c = np.take_along_axis(c, last[..., None], axis=1)
        other = None if extra is None else closest_point(*extra)
        return _unit_or_zero(_unit_or_zero(c - s.reshape(n, -1, 3)).sum(axis=1)), other
    lo, hi = 0.5 / FAN_SAMPLES, (FAN_SAMPLES - 1.5) / FAN_SAMPLES
    j = int(np.argmin(a))
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = -r1[:, j] / r12[:, j]
    tau = np.where(np.isfinite(np.real(tau)), tau, lo)
    split = np.where((np.real(tau) > lo) & (np.real(tau) < hi), tau, lo)
    n = r1.shape[0]
    half = np.stack([0.5 * (split - lo), 0.5 * (hi - split)], axis=1)        # (n, 2)
    mid = np.stack([0.5 * (split + lo), 0.5 * (hi + split)], axis=1)
    taus = (mid[:, :, None] + half[:, :, None] * _GL_X).reshape(n, -1)       # (n, 2 nodes)
    s = (r1[:, None, :] + taus[:, :, None] * r12[:, None, :]).reshape(-1, 3)
    radii = np.broadcast_to(a, s.shape)
    if extra is not None:
        s_all = np.concatenate([s, extra[0]])
        c_all = closest_point(s_all, np.concatenate([radii, extra[1]]))
        c, other = c_all[:len(s)], c_all[len(s):]
    else:
        c, other = closest_point(s, radii), None
    blade = _unit_or_zero(c - s).reshape(n, 2, FAN_NODES, 3)
    total = np.einsum("nh,nhki,k->ni", half, blade, _GL_W)
    return _unit_or_zero(total), other


def _tangent_point(p, vs, vs4, a, near):
    """The point r of the ellipsoid in the plane vs · r + vs4 = 0 whose tangent line passes
    through p (r · p / a² = 1, the polar plane), of the two the one nearer ``near``."""
    x1, x2 = _tangent_roots(p, vs, vs4, a)
    pick = np.real(_dot(x1 - near, x1 - near)) <= np.real(_dot(x2 - near, x2 - near))
    return np.where(pick[..., None], x1, x2)


def _tangent_roots(p, vs, vs4, a):
    """Both points of :func:`_tangent_point` (the two tangent points from p in the plane)."""
    n1 = p / (a * a)
    n11, n12, n22 = _dot(n1, n1), _dot(n1, vs), _dot(vs, vs)
    det = n11 * n22 - n12 * n12
    alpha = (n22 + n12 * vs4) / det
    beta = (-n11 * vs4 - n12) / det
    r0 = alpha[..., None] * n1 + beta[..., None] * vs
    d = _cross(n1, vs)
    qa, qb, qc = _dot(d / a, d / a), 2.0 * _dot(r0 / a, d / a), _dot(r0 / a, r0 / a) - 1.0
    root = np.sqrt(np.where(np.real(qb * qb - 4 * qa * qc) > 0, qb * qb - 4 * qa * qc, 0.0))
    s1, s2 = (-qb + root) / (2 * qa), (-qb - root) / (2 * qa)
    return r0 + s1[..., None] * d, r0 + s2[..., None] * d


def _arc_points(r1, r2, vs, vs4, a, phi, far=None):
    """OpenSim's CalcDistanceOnEllipsoid points: the ellipsoid points on the rays from a0 (the
    plane's point on the axis of vs's largest component) at angles ``phi`` (n, k) from r1
    towards r2, as fractions of the short angle φ0 between them (``far`` (n,) bool: of
    −(2π − φ0), the long way); (n, k, 3)."""
    rows = np.arange(r1.shape[0])
    k = np.argmax(np.abs(np.real(vs)), axis=-1)
    a0 = np.zeros(r1.shape, dtype=np.result_type(r1, vs))
    a0[rows, k] = -vs4 / vs[rows, k]
    ar1, ar2 = _unit(r1 - a0), _unit(r2 - a0)
    vsz = _unit(_cross(ar1, ar2))
    vsy = _cross(vsz, ar1)
    phi0 = np.arccos(np.clip(_dot(ar1, ar2), -1.0, 1.0))
    span = phi0 if far is None else np.where(far, -(2 * np.pi - phi0), phi0)
    ang = span[:, None] * phi
    ray = np.cos(ang)[..., None] * ar1[:, None, :] + np.sin(ang)[..., None] * vsy[:, None, :]
    f1, f2 = ray / a, (a0 / a)[:, None, :]
    qa, qb, qc = _dot(f1, f1), 2.0 * _dot(f1, f2), _dot(f2, f2) - 1.0
    with np.errstate(invalid="ignore"):       # a ray that misses the ellipsoid: NaN, as OpenSim's
        mu = (-qb + np.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
    return a0[:, None, :] + mu[..., None] * ray


def _far_side(p1, p2, t1, t2, vs, vs4, a, n_seg):
    """OpenSim's wrong-way test of a constrained ellipsoid's wrap (WrapEllipsoid::wrapLine,
    after CalcDistanceOnEllipsoid): with its polyline of ``n_seg`` (n,) chords (≥ 2), the wrap
    is redone the far way round if its first chord turns back towards p1, or its last
    towards p2; (n,) bool."""
    w = _arc_points(t1, t2, vs, vs4, a, np.stack([1.0 / n_seg, 1.0 - 1.0 / n_seg], axis=1))
    return ((np.real(_dot(_unit(p1 - t1), _unit(w[:, 0] - t1))) > 0)
            | (np.real(_dot(_unit(p2 - t2), _unit(w[:, 1] - t2))) > 0))


def _iterated_tangent_point(p, start, vs, vs4, a):
    """Where OpenSim's ``WrapEllipsoid::calcTangentPoint`` ends from ``start`` (rows (n, 3),
    real parts, normalised units, ellipsoid centre 0; ``vs4`` (n,)): :func:`_tangent_rows`.
    Used only to tell which of the two exact tangent points OpenSim reaches."""
    p, r, vs = (np.ascontiguousarray(np.real(np.asarray(x)), dtype=float).reshape(-1, 3)
                for x in (p, start, vs))
    vs4 = np.ascontiguousarray(np.real(np.asarray(vs4)), dtype=float).reshape(-1)
    out = np.empty_like(r)
    _tangent_rows(p, r, vs, vs4, np.ascontiguousarray(np.real(np.asarray(a)), dtype=float), out)
    return out


@helper
def _tangent_residual(r, d1, p, vs, vs4, a, a2, e):
    """calcTangentPoint's residual into e (4,): the plane, the surface, the polar plane of r
    through r and through p; returns |e|²."""
    e[0] = vs[0] * r[0] + vs[1] * r[1] + vs[2] * r[2] + vs4
    e[1] = (r[0] / a[0]) ** 2 + (r[1] / a[1]) ** 2 + (r[2] / a[2]) ** 2 - 1.0
    n0, n1, n2 = 2.0 * r[0] / a2[0], 2.0 * r[1] / a2[1], 2.0 * r[2] / a2[2]
    e[2] = n0 * r[0] + n1 * r[1] + n2 * r[2] + d1
    e[3] = n0 * p[0] + n1 * p[1] + n2 * p[2] + d1
    return e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3]


@helper
def _solve4(m, b, x):
    """x = m⁻¹ b for a 4 × 4 m (Gaussian elimination, partial pivoting; m, b overwritten)."""
    for c in range(4):
        piv = c
        for i in range(c + 1, 4):
            if abs(m[i, c]) > abs(m[piv, c]):
                piv = i
        if piv != c:
            for k in range(4):
                m[c, k], m[piv, k] = m[piv, k], m[c, k]
            b[c], b[piv] = b[piv], b[c]
        for i in range(c + 1, 4):
            f = m[i, c] / m[c, c]
            for k in range(c, 4):
                m[i, k] -= f * m[c, k]
            b[i] -= f * b[c]
    for c in range(3, -1, -1):
        s = b[c]
        for k in range(c + 1, 4):
            s -= m[c, k] * x[k]
        x[c] = s / m[c, c]


@kernel("void(f8[:, :], f8[:, :], f8[:, :], f8[:], f8[:], f8[:, :])")
def _tangent_rows(p, start, vs, vs4, a, out):
    """OpenSim's ``calcTangentPoint`` from ``start`` for each row into ``out`` (n, 3): its
    damped Gauss–Newton on the plane vs · r + vs4 = 0, the surface and the tangency through
    p (unknowns r and d1; ELLIPSOID_TINY 1e-8, ≤ 50 steps, each a damping search — the
    normal matrix' diagonal × (1 + α), α × 4 until the residual drops, then α / 8 — and a
    doubling line search), every row on its own."""
    a2 = a * a
    jac = np.empty((4, 4))
    normal = np.empty((4, 4))
    nm = np.empty((4, 4))
    e = np.empty(4)
    v = np.empty(4)
    rhs = np.empty(4)
    vt = np.empty(4)
    r = np.empty(3)
    for j in range(p.shape[0]):
        pp, vv, v4 = p[j], vs[j], vs4[j]
        r[0], r[1], r[2] = start[j, 0], start[j, 1], start[j, 2]
        d1 = -((2.0 * r[0] / a2[0]) * r[0] + (2.0 * r[1] / a2[1]) * r[1]
               + (2.0 * r[2] / a2[2]) * r[2])
        ssq = _tangent_residual(r, d1, pp, vv, v4, a, a2, e)
        ssqo = ssq
        alpha = 0.01
        pn = np.sqrt(pp[0] * pp[0] + pp[1] * pp[1] + pp[2] * pp[2])
        for _ in range(50):
            if not ssq > 1e-8:
                break
            for i in range(3):
                jac[i, 0], jac[i, 1] = vv[i], 2.0 * r[i] / a2[i]
                jac[i, 2], jac[i, 3] = 4.0 * r[i] / a2[i], 2.0 * pp[i] / a2[i]
            jac[3, 0], jac[3, 1], jac[3, 2], jac[3, 3] = 0.0, 0.0, 1.0, 1.0
            u0, u1, u2 = pp[0] - r[0], pp[1] - r[1], pp[2] - r[2]
            un = np.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
            pcos = (u0 / un) * (pp[0] / pn) + (u1 / un) * (pp[1] / pn) + (u2 / un) * (pp[2] / pn)
            dd = 1.0 - pcos ** 100.0 if pcos > 0.1 else 1.0
            for i in range(4):
                v[i] = -(jac[i, 0] * e[0] + jac[i, 1] * e[1] + jac[i, 2] * e[2] + jac[i, 3] * e[3])
                for k in range(4):
                    normal[i, k] = (jac[i, 0] * jac[k, 0] + jac[i, 1] * jac[k, 1]
                                    + jac[i, 2] * jac[k, 2] + jac[i, 3] * jac[k, 3])
            vt[0], vt[1], vt[2], vt[3] = 0.0, 0.0, 0.0, 0.0
            for _ in range(1000):              # damping raised until the residual drops
                if not ssq >= ssqo:
                    break
                for i in range(4):               # (no slice assignments: 4x the compile)
                    for k in range(4):
                        nm[i, k] = normal[i, k]
                    nm[i, i] = normal[i, i] * (1.0 + alpha)
                    rhs[i] = v[i]
                _solve4(nm, rhs, vt)
                for i in range(4):
                    vt[i] = dd * vt[i] / 16.0
                r[0], r[1], r[2] = r[0] + vt[0], r[1] + vt[1], r[2] + vt[2]
                d1 = d1 + vt[3]
                ssqo, ssq = ssq, _tangent_residual(r, d1, pp, vv, v4, a, a2, e)
                alpha *= 4.0
            alpha /= 8.0
            fakt = 0.5
            for _ in range(1000):              # the step doubled while the residual drops
                if not ssq <= ssqo:
                    break
                fakt *= 2.0
                r[0], r[1], r[2] = r[0] + vt[0] * fakt, r[1] + vt[1] * fakt, r[2] + vt[2] * fakt
                d1 = d1 + vt[3] * fakt
                ssqo, ssq = ssq, _tangent_residual(r, d1, pp, vv, v4, a, a2, e)
            r[0], r[1], r[2] = r[0] - vt[0] * fakt, r[1] - vt[1] * fakt, r[2] - vt[2] * fakt
            d1 = d1 - vt[3] * fakt
            ssq = _tangent_residual(r, d1, pp, vv, v4, a, a2, e)
            ssqo = ssq
        out[j, 0], out[j, 1], out[j, 2] = r[0], r[1], r[2]


def _surface_length(r1, r2, vs, vs4, a):
    """Length of the plane's curve on the ellipsoid from r1 to r2 the short way: ARC_SEGMENTS
    chords between the ellipsoid points on rays from a0 (the plane's point on the axis of
    vs's largest component) at equal angles (OpenSim's CalcDistanceOnEllipsoid)."""
    rows = np.arange(r1.shape[0])
    k = np.argmax(np.abs(np.real(vs)), axis=-1)
    a0 = np.zeros(r1.shape, dtype=np.result_type(r1, vs))
    a0[rows, k] = -vs4 / vs[rows, k]
    ar1, ar2 = _unit(r1 - a0), _unit(r2 - a0)
    c12 = _cross(ar1, ar2)
    side = np.where(np.real(_dot(c12, vs)) < 0, -1.0, 1.0)
    vsz = vs * side[..., None]
    vsy = _cross(vsz, ar1)
    phi0 = _atan2(_dot(c12, vsz), _dot(ar1, ar2))
    phi = phi0[..., None] * (np.arange(1, ARC_SEGMENTS) / ARC_SEGMENTS)   # interior points
    ray = (np.cos(phi)[..., None] * ar1[..., None, :] + np.sin(phi)[..., None] * vsy[..., None, :])
    f1, f2 = ray / a, (a0 / a)[..., None, :]
    qa, qb, qc = _dot(f1, f1), 2.0 * _dot(f1, f2), _dot(f2, f2) - 1.0
    mu = (-qb + np.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
    pts = np.concatenate([r1[..., None, :], a0[..., None, :] + mu[..., None] * ray,
                          r2[..., None, :]], axis=-2)
    step = np.diff(pts, axis=-2)
    return np.sum(np.sqrt(_dot(step, step)), axis=-1)


def wrap_ellipsoid(p1, p2, radii, axial=False, midpoint=False):
    """(wrapped, length): whether OpenSim's WrapEllipsoid wraps the segment p1 p2 (in the
    ellipsoid's frame, m, (..., 3), real or complex) over the ellipsoid of semi-axes
    ``radii`` (3,) m with PathWrap method ``hybrid``, or ``axial`` where ``axial`` (bool,
    broadcast to (...)), and the segment's length, wrapped (|p1 − r1| + surface + |r2 − p2|)
    or straight (module doc). The wrap itself is computed only where it wraps. ``midpoint``
    (bool, broadcast to (...)): the PathWrap method ``midpoint`` there instead (OpenSim's
    WrapEllipsoid: c1 is the ellipsoid point closest to the middle of r1 r2)."""
    radii = np.asarray(radii, dtype=float)
    factor = 3.0 / radii.sum()
    shape = np.broadcast_shapes(np.shape(p1), np.shape(p2))
    axial = np.broadcast_to(axial, shape[:-1]).reshape(-1)
    midpoint = np.broadcast_to(midpoint, shape[:-1]).reshape(-1)
    p1 = np.broadcast_to(p1, shape).reshape(-1, 3) * factor
    p2 = np.broadcast_to(p2, shape).reshape(-1, 3) * factor
    a = radii * factor
    d12 = p1 - p2
    length = np.sqrt(_dot(d12, d12))
    p1e, p2e = _dot(p1 / a, p1 / a) - 1.0, _dot(p2 / a, p2 / a) - 1.0
    r1, r2 = np.real(p1), np.real(p2)
    ppm = _dot(r1, r2) / np.sqrt(_dot(r1, r1) * _dot(r2, r2)) - 1.0
    f1, f2 = (r1 - r2) / a, r2 / a
    qa, qb, qc = _dot(f1, f1), 2.0 * _dot(f1, f2), _dot(f2, f2) - 1.0
    disc = qb * qb - 4.0 * qa * qc
    root = np.sqrt(np.where(disc > 0, disc, 1.0))
    qa2 = 2.0 * np.where(qa > 0, qa, 1.0)     # qa = 0: p1 = p2
    l1, l2 = (-qb + root) / qa2, (-qb - root) / qa2
    wrapped = ((np.real(p1e) >= -INSIDE_TOLERANCE) & (np.real(p2e) >= -INSIDE_TOLERANCE)
               & (np.abs(ppm) >= 1e-4) & (disc >= 0)
               & (l1 > 0) & (l1 < 1) & (l2 > 0) & (l2 < 1))
    w = np.flatnonzero(wrapped)
    if len(w):
        length = length.copy()
        length[w] = _wrapped_length(p1[w], p2[w], p1e[w], p2e[w], a, axial[w], midpoint=midpoint[w])
    return wrapped.reshape(shape[:-1]), (length / factor).reshape(shape[:-1])


def wrap_tangent_points(p1, p2, radii, axial=False, midpoint=False):
    """The tangent points (r1, r2) (n, 3) m and the wrapped length (n,) m of segments p1 p2
    (n, 3) that :func:`wrap_ellipsoid` wraps (ValueError if one does not)."""
    wrapped, _ = wrap_ellipsoid(p1, p2, radii, axial, midpoint)
    if not np.all(wrapped):
        raise ValueError("wrap_tangent_points: a segment does not wrap the ellipsoid")
    radii = np.asarray(radii, dtype=float)
    factor = 3.0 / radii.sum()
    p1, p2 = np.asarray(p1) * factor, np.asarray(p2) * factor
    a = radii * factor
    p1e, p2e = np.sum((p1 / a) ** 2, axis=-1) - 1.0, np.sum((p2 / a) ** 2, axis=-1) - 1.0
    length, t1, t2 = _wrapped_length(p1, p2, p1e, p2e, a,
                                     np.broadcast_to(axial, p1.shape[:-1]), points=True,
                                     midpoint=np.broadcast_to(midpoint, p1.shape[:-1]))
    return t1 / factor, t2 / factor, length / factor


def _wrapped_length(p1, p2, p1e, p2e, a, axial, points=False, midpoint=None, quadrant=None,
                    factor=1.0, iterated=False, exact_fan=False):
    """|p1 − r1| + surface + |r2 − p2| of segments that wrap (normalised units, (n, 3);
    ``axial`` (n,) bool: that method, ``midpoint`` (n,) bool or None: that one (c1 the
    closest point of the middle of r1 r2, WrapEllipsoid.cpp), else hybrid); with ``points``
    also r1, r2. ``quadrant``: None (all) or (axis, sign) of a constrained ellipsoid, whose
    rules (module doc) need ``factor``, the normalisation (3 / Σ radii, 1/m). ``iterated``:
    of the two tangent points from each end, the one nearest where OpenSim's iteration ends
    (:func:`_iterated_tangent_point`, as a constrained ellipsoid always takes them) instead
    of the root nearest c1 (``muscle_model.osim_paths`` docstring). ``exact_fan``: the fan's
    direction by OpenSim's 298-sample sum (:func:`_fan_direction`)."""
    d12 = p1 - p2
    f1, f2 = d12 / a, p2 / a
    qa, qb, qc = _dot(f1, f1), 2.0 * _dot(f1, f2), _dot(f2, f2) - 1.0
    root = np.sqrt(qb * qb - 4.0 * qa * qc)
    r1 = p2 + ((-qb + root) / (2 * qa))[:, None] * d12      # the intersections, r1 near p1
    r2 = p2 + ((-qb - root) / (2 * qa))[:, None] * d12
    r12 = r2 - r1
    rows = np.arange(p1.shape[0])
    # (2) Frans: the axis k most parallel to the line, s_v where x_k = 0, c1 on the ellipse
    # x_k = 0 (semi-axis k PINNED: x_k stays 0)
    u = _unit(d12)
    k = np.argmax(np.abs(np.real(u)), axis=-1)
    u_k = u[rows, k]
    mu_k = u_k * np.where(np.real(u_k) < 0, -1.0, 1.0)
    t_k = -r1[rows, k] / r12[rows, k]
    sv = r1 + t_k[:, None] * r12
    sv[rows, k] = 0.0
    a_frans = np.repeat(a[None], len(rows), axis=0)
    a_frans[rows, k] = PINNED * a.max()
    tr = np.real(t_k)
    # hybrid: the Frans solution faded out near the ends of r1 r2, then blended with the fan
    s = np.where((tr < 0) | (tr > 1), 0.0,
                 np.where(tr < SV_BOUNDARY_BLEND, t_k / SV_BOUNDARY_BLEND,
                          np.where(tr > 1 - SV_BOUNDARY_BLEND, (1 - t_k) / SV_BOUNDARY_BLEND, 1.0)))
    mu_b = np.where(np.real(mu_k) > MU_BLEND_MIN, MU_BLEND_MIN + s * (mu_k - MU_BLEND_MIN), mu_k)
    mr = np.real(mu_b)
    f = np.flatnonzero(~axial & (mr < MU_BLEND_MAX))               # rows that use the fan
    if len(f) == 0:
        c1 = closest_point(sv, a_frans)
    else:
        direction, c1 = _fan_direction(r1[f], r12[f], a, (sv, a_frans), exact_fan)
        fan = closest_point(r1[f] + 0.5 * r12[f] + direction, a)
        b = np.flatnonzero(mr[f] > MU_BLEND_MIN)                   # fan and Frans blended
        if len(b):
            tt = ((mu_b[f[b]] - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN))[:, None]
            fan[b] = closest_point(tt * c1[f[b]] + (1 - tt) * fan[b], a)
        c1[f] = fan
    if midpoint is not None and np.any(midpoint):
        m = np.flatnonzero(midpoint)
        c1[m] = closest_point(r1[m] + 0.5 * r12[m], a)
    # axial: the tangent points found from the intersections unless s_v lies between them
    start_r = (axial & ~((tr > 0) & (tr < 1)))[:, None]
    near1, near2 = np.where(start_r, r1, c1), np.where(start_r, r2, c1)
    if quadrant is not None:
        # c1 on the inactive side: mirrored to the active one (the tangent points start
        # there), then moved back towards the plane x_w = 0 by the fan's weight
        w_axis, w_sign = quadrant
        hybrid = ~axial & (np.zeros(len(rows), bool) if midpoint is None else ~midpoint)
        weight = np.where(hybrid & (mr < MU_BLEND_MAX) & (mr <= MU_BLEND_MIN), 1.0,
                          np.where(hybrid & (mr < MU_BLEND_MAX),
                                   1.0 - (mr - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN),
                                   1.0 - (np.where(hybrid, mr, np.real(mu_k)) - MU_BLEND_MIN)
                                   / (MU_BLEND_MAX - MU_BLEND_MIN)))
        weight = np.minimum(weight, 1.0)
        flip = np.where(np.real(c1[:, w_axis]) >= 0, 1, -1) != w_sign
        if np.any(flip):
            c1 = c1.copy()
            c1[flip, w_axis] = -c1[flip, w_axis]
            near1 = np.where(flip[:, None], c1, near1)
            near2 = np.where(flip[:, None], c1, near2)
            adj = np.flatnonzero(flip & (weight > 0))
            if len(adj):
                moved = c1[adj].copy()
                moved[:, w_axis] = moved[:, w_axis] * (1.0 - weight[adj])
                # a point on the plane x_w = 0 (weight 1): OpenSim's findClosestPoint keeps it
                # there (the ellipse of that plane; semi-axis w PINNED as for Frans)
                a_pin = np.repeat(a[None], len(adj), axis=0)
                a_pin[:, w_axis] = np.where(weight[adj] >= 1.0, PINNED * a.max(), a[w_axis])
                c1[adj] = closest_point(moved, a_pin)
    # (3) the plane through p1, p2, c1 and the tangent points
    vs = _unit(_cross(d12, p1 - c1))
    vs4 = -_dot(vs, c1)
    n = len(rows)
    tp = _tangent_point(np.concatenate([p1, p2]), np.concatenate([vs, vs]),
                        np.concatenate([vs4, vs4]), a, np.concatenate([near1, near2]))
    if quadrant is not None or iterated:
        # the exact tangent point nearest where OpenSim's iteration from the start point ends
        # (near a tip, or where the start lies between the two, not always the one nearest
        # the start)
        ra, rb = _tangent_roots(np.concatenate([p1, p2]), np.concatenate([vs, vs]),
                                np.concatenate([vs4, vs4]), a)
        pp, st = np.concatenate([p1, p2]), np.concatenate([near1, near2])
        vv, v4 = np.concatenate([vs, vs]), np.concatenate([vs4, vs4])
        end = _iterated_tangent_point(pp, st, vv, v4, a)
        pick = np.real(_dot(ra - end, ra - end)) <= np.real(_dot(rb - end, rb - end))
        tp = np.where(pick[:, None], ra, rb)
    t1 = np.where((np.abs(np.real(p1e)) < 1e-4)[:, None], p1, tp[:n])   # on the surface
    t2 = np.where((np.abs(np.real(p2e)) < 1e-4)[:, None], p2, tp[n:])
    surface = _surface_length(t1, t2, vs, vs4, a)
    if quadrant is not None:
        # OpenSim's polyline of int(|r1 − r2| / 1 mm) ≤ 499 chords; from 2 chords on, the
        # wrong-way test; a far-side wrap's length is that polyline's, the long way round
        n_seg = np.clip((np.real(np.sqrt(_dot(t1 - t2, t1 - t2))) / factor / 0.001).astype(int), 0, 499)
        test = np.flatnonzero(n_seg >= 2)
        if len(test):
            far = _far_side(p1[test], p2[test], t1[test], t2[test], vs[test], vs4[test], a, n_seg[test])
            fr = test[far]
            if len(fr):
                n_max = int(n_seg[fr].max())
                k = np.arange(1, n_max)[None] / n_seg[fr][:, None]         # interior fractions
                pts = _arc_points(t1[fr], t2[fr], vs[fr], vs4[fr], a, np.minimum(k, 1.0),
                                  far=np.ones(len(fr), bool))
                # (a row of fewer chords has its extra points at t2: chords of length 0)
                pts = np.concatenate([t1[fr][:, None], pts, t2[fr][:, None]], axis=1)
                step = np.diff(pts, axis=1)
                surface = surface.copy()
                surface[fr] = np.sqrt(_dot(step, step)).sum(axis=1)
    length = (np.sqrt(_dot(p1 - t1, p1 - t1)) + surface + np.sqrt(_dot(p2 - t2, p2 - t2)))
    return (length, t1, t2) if points else length


COMPLEX_STEP = 1e-30       # rad: r = −Im l(q + i h e_j) / h, exact to rounding


class WrappedPaths:
    """l_MT and ∂l_MT/∂q of the muscles whose whole path is computed with its wrap ellipsoid.

    ``wraps``: the ``kinematics.wraps`` entries of a coefficients file (``tools/opensim/
    path_wraps.py``): per muscle its fixed path points [[body, [x, y, z]], …] and its
    ellipsoid (``body``, 4×4 ``transform`` ellipsoid → body frame, ``radii``, ``method``);
    bodies are those of ``kinematics`` (−1: ground). As OpenSim's GeometryPath with one wrap
    object, the first segment (in path order) that the ellipsoid wraps is wrapped
    (:func:`wrap_ellipsoid`), the others are straight; segments listed in an entry's
    ``unwrapped_segments`` are never wrapped (the chord between the tangent points of a
    constant first wrap, ``tools/opensim/path_wraps.py``). The gradient is the complex step
    of the whole computation along the points' velocities for each coordinate in ``columns``
    (those that move any of these paths; the others' entries are 0)."""

    def __init__(self, wraps: list[dict], kinematics: SegmentKinematics,
                 columns: list[int]) -> None:
        self.kinematics = kinematics
        self.n_paths = len(wraps)
        self.columns = np.asarray(sorted(set(columns)), dtype=np.int64)
        if len(self.columns) == 0:
            raise ValueError("wrapped paths: no coordinate moves them (columns is empty)")
        self._groups = []     # one per ellipsoid: rows, point arrays, ellipsoid
        keys: dict[tuple, list[int]] = {}
        for i, w in enumerate(wraps):
            if w["method"] not in METHODS:
                raise ValueError(f"wrap of muscle {w['muscle']}: method {w['method']!r}, "
                                 f"expected one of {METHODS}")
            key = (w["object"], w["body"], str(w["transform"]), tuple(w["radii"]))
            keys.setdefault(key, []).append(i)
        for (_, body, _, radii), rows in keys.items():
            n_pts = max(len(wraps[i]["points"]) for i in rows)
            if n_pts < 2:
                raise ValueError(f"wrapped path of muscle {wraps[rows[0]]['muscle']}: "
                                 f"{n_pts} point(s), need 2")
            may_wrap = np.zeros((len(rows), n_pts - 1), bool)
            for r, i in enumerate(rows):
                fixed = set(wraps[i].get("unwrapped_segments", []))
                n_s = len(wraps[i]["points"]) - 1
                may_wrap[r, :n_s] = [k not in fixed for k in range(n_s)]
            bodies = np.zeros((len(rows), n_pts), np.int64)    # shifted: 0 is ground
            points = np.zeros((len(rows), n_pts, 3))
            for r, i in enumerate(rows):
                pts = wraps[i]["points"]
                for k in range(n_pts):   # padding repeats the last point: a 0-length segment
                    b, x = pts[min(k, len(pts) - 1)]
                    bodies[r, k], points[r, k] = b + 1, x
            t = np.asarray(wraps[rows[0]]["transform"], dtype=float)
            self._groups.append((np.asarray(rows), bodies, points, int(body) + 1, t[:3, :3],
                                 t[:3, 3], np.asarray(radii, dtype=float),
                                 np.asarray([wraps[i]["method"] == "axial" for i in rows])[:, None],
                                 may_wrap))

    def _group_lengths(self, p1, p2, radii, axial, may_wrap):
        """Lengths (..., rows) of paths whose consecutive points p1 → p2 (..., rows, segments,
        3) are in the ellipsoid's frame: the first wrapped segment wrapped, the rest straight."""
        d = p1 - p2
        straight = np.sqrt(np.sum(d * d, axis=-1))
        wrapped, length = wrap_ellipsoid(p1, p2, radii, axial)
        wrapped &= may_wrap
        first = wrapped & (np.cumsum(wrapped, axis=-1) == 1)
        return np.sum(np.where(first, length, straight), axis=-1)

    def lengths_and_gradients(self, q: np.ndarray, frames=None, derivative: bool = True):
        """Path lengths (n, n_paths) m and (``derivative``, else None) ∂/∂q (n, n_paths,
        n_coords) m/rad at poses q (n, n_coords) rad; ``frames``: the kinematics'
        ``body_frames(q)`` if already computed. The points' velocities ∂x/∂q_j = Σ_k rates_kj
        ω_k × (x − o_k), in the ellipsoid's (moving) frame, give the complex step's direction.
        The lengths are the real part of the same complex evaluation either way (so lengths
        alone and with gradients are the same bits)."""
        q = np.asarray(q, dtype=float)
        rot, pos, omega, point = self.kinematics.body_frames(q) if frames is None else frames
        n, n_c, cols = q.shape[0], q.shape[1], self.columns
        lengths = np.zeros((n, self.n_paths))
        grad = np.zeros((n, self.n_paths, n_c))
        rates = self.kinematics.rates[:, :, cols]                     # (n_b, n_rot, n_dir)
        for rows, bodies, points, e_body, e_rot, e_pos, radii, axial, may_wrap in self._groups:
            x = np.einsum("nrkij,rkj->nrki", rot[:, bodies], points) + pos[:, bodies]
            r_e = rot[:, e_body] @ e_rot                              # ellipsoid frame in world
            o_e = rot[:, e_body] @ e_pos + pos[:, e_body]
            rel = x - o_e[:, None, None, :]
            x_e = np.einsum("nji,nrkj->nrki", r_e, rel)
            # ∂x/∂q_j (n, dir, rows, pts, 3); the ellipsoid frame's Ω_j and ∂o_e/∂q_j
            arm = x[:, :, :, None, :] - point[:, None, None, :, :]          # (n, r, k, rot, 3)
            vel = np.einsum("nrkpi,rkpd->ndrki", _cross(omega[:, None, None], arm),
                            rates[bodies])
            big = np.einsum("npi,pd->ndi", omega, rates[e_body])                  # Ω_j
            v_o = np.einsum("npi,pd->ndi", _cross(omega, o_e[:, None, :] - point), rates[e_body])
            v_rel = vel - v_o[:, :, None, None, :] - _cross(big[:, :, None, None, :],
                                                            rel[:, None])
            v_e = np.einsum("nji,ndrkj->ndrki", r_e, v_rel)
            xc = x_e[:, None] + (1j * COMPLEX_STEP) * v_e                 # (n, dir, rows, pts, 3)
            lc = self._group_lengths(xc[..., :-1, :], xc[..., 1:, :], radii, axial, may_wrap)
            lengths[:, rows] = np.real(lc[:, 0])
            grad[:, rows[:, None], cols[None, :]] = np.imag(lc).transpose(0, 2, 1) / COMPLEX_STEP
        return lengths, (grad if derivative else None)

    def lengths(self, q: np.ndarray) -> np.ndarray:
        """Path lengths (n, n_paths) m at poses q (n, n_coords) rad."""
        return self.lengths_and_gradients(q, derivative=False)[0]
