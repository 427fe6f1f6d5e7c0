"""C² segmented quintic Bézier curves, the representation of the Millard 2012 muscle curves.

P ch. 2 asks for "the Millard 2012 equilibrium curves (C² quintic Bézier, OpenSim defaults)"
(P 2.1.2, footnote 5: "The C² continuity is enforced by using Bézier splines"). OpenSim builds
every such curve from a few corner points with ``SegmentedQuinticBezierToolkit`` and evaluates
it with ``SmoothSegmentedFunction``; this module is an independent reimplementation of that
scheme (Millard et al. 2013, J. Biomech. Eng. 135(2), Appendix):

* a *corner* joins the line through (x0, y0) with slope dydx0 to the line through (x1, y1)
  with slope dydx1 by one quintic Bézier segment whose six control points sit on those two
  lines (:func:`corner_control_points`; the curviness c ∈ [0, 1] places the middle points
  between the end points and the lines' intersection);
* a curve is a chain of corners x ∈ [x_start, x_end], extrapolated linearly outside;
* y(x) needs the Bézier parameter u with X(u) = x, found per point by a safeguarded Newton
  iteration (each segment's X(u) is monotonic for these corner shapes) from the linear
  interpolation of a table of X(u) (``U_TABLE_POINTS`` per segment), as OpenSim's
  ``SegmentedQuinticBezierToolkit::calcU`` starts from an interpolated guess; the segment
  polynomials are evaluated in power form by Horner's rule (:func:`power_coefficients`).

Everything is vectorized: ``x`` may have any shape.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from math import comb

import numpy as np

_BINOM5 = np.array([1.0, 5.0, 10.0, 10.0, 5.0, 1.0])
_BINOM4 = np.array([1.0, 4.0, 6.0, 4.0, 1.0])
U_TABLE_POINTS = 65            # X(u) samples per segment for the Newton start (error ~1e-5)
NEWTON_ITERATIONS = 60         # at most; from the table's start 2-3 reach the tolerance
_EPS = float(np.finfo(float).eps)
_POWERS = np.arange(1.0, 6.0)  # d/du of the power form: c_j u^j → j c_j u^(j−1)

#: Bernstein → power basis of degree 5: c_j = Σ_k C(5, j) C(j, k) (−1)^(j−k) P_k
_BERNSTEIN_TO_POWER = np.array([[comb(5, j) * comb(j, k) * (-1) ** (j - k) if k <= j else 0
                                 for k in range(6)] for j in range(6)], dtype=float)


def power_coefficients(points: np.ndarray) -> np.ndarray:
    """Coefficients c_0 … c_5 (..., 6) of Σ_j c_j u^j = Σ_k C(5,k) (1−u)^(5−k) u^k P_k."""
    return np.asarray(points, dtype=float) @ _BERNSTEIN_TO_POWER.T


def horner(coefficients: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Σ_j c_j u^j for coefficients (..., m) lowest power first and u (...)."""
    value = coefficients[..., -1]
    for j in range(coefficients.shape[-1] - 2, -1, -1):
        value = value * u + coefficients[..., j]
    return value


def scale_curviness(curviness: float) -> float:
    """OpenSim's map of a user curviness in [0, 1] to the corner parameter 0.1 + 0.8 c."""
    return 0.1 + 0.8 * curviness


def corner_control_points(x0: float, y0: float, dydx0: float, x1: float, y1: float,
                          dydx1: float, c: float) -> tuple[np.ndarray, np.ndarray]:
    """Control points (x, y), each shape (6,), of the quintic corner from (x0, y0) to (x1, y1).

    The two lines y = y0 + dydx0 (x − x0) and y = y1 + dydx1 (x − x1) meet at C; the
    points are [P0, M0, M0, M1, M1, P1] with M0 = P0 + c (C − P0), M1 = P1 + c (C − P1), so
    the segment leaves P0 along the first line and enters P1 along the second, with zero
    curvature at both ends (the doubled points), which makes chained corners C².
    ``c`` is the already-scaled curviness (see :func:`scale_curviness`).
    """
    if not 0.0 <= c <= 1.0:
        raise ValueError(f"corner parameter must be in [0, 1], got {c}")
    if abs(dydx0 - dydx1) > np.sqrt(np.finfo(float).eps):
        xc = (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1)
    else:
        xc = 0.5 * (x0 + x1)
    yc = (xc - x1) * dydx1 + y1
    d0 = (xc - x0) ** 2 + (yc - y0) ** 2
    d1 = (xc - x1) ** 2 + (yc - y1) ** 2
    d01 = (x1 - x0) ** 2 + (y1 - y0) ** 2
    if not (d01 > d0 and d01 > d1):
        raise ValueError("the two lines do not form a C-shaped corner between the points")
    mx0, my0 = x0 + c * (xc - x0), y0 + c * (yc - y0)
    mx1, my1 = x1 + c * (xc - x1), y1 + c * (yc - y1)
    return (np.array([x0, mx0, mx0, mx1, mx1, x1]), np.array([y0, my0, my0, my1, my1, y1]))


def bezier_value(u: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Σ_k C(5,k) (1−u)^(5−k) u^k P_k for u (...,) and points (..., 6)."""
    u = np.asarray(u, dtype=float)[..., None]
    k = np.arange(6)
    basis = _BINOM5 * u ** k * (1.0 - u) ** (5 - k)
    return np.sum(basis * points, axis=-1)


def bezier_derivative(u: np.ndarray, points: np.ndarray) -> np.ndarray:
    """dP/du = 5 Σ_k C(4,k) (1−u)^(4−k) u^k (P_{k+1} − P_k)."""
    u = np.asarray(u, dtype=float)[..., None]
    k = np.arange(5)
    basis = _BINOM4 * u ** k * (1.0 - u) ** (4 - k)
    return 5.0 * np.sum(basis * np.diff(points, axis=-1), axis=-1)


@dataclass(frozen=True, eq=False)
class SegmentedQuinticBezierCurve:
    """A chain of quintic Bézier segments y(x), linear outside [x_start, x_end].

    Attributes:
        x_points, y_points: control points, shape (n_segments, 6), segment i spanning
            x_points[i, 0] … x_points[i, 5] (contiguous, increasing).
        x_start, x_end: the Bézier domain; y_start, y_end and slope_start, slope_end define
            the lines continued to the left and right (as OpenSim's SmoothSegmentedFunction).
        name: for messages.
    """

    x_points: np.ndarray
    y_points: np.ndarray
    x_start: float
    x_end: float
    y_start: float
    y_end: float
    slope_start: float
    slope_end: float
    name: str = "curve"

    @classmethod
    def from_corners(cls, corners: list[tuple[np.ndarray, np.ndarray]], y_start: float,
                     y_end: float, slope_start: float, slope_end: float,
                     name: str = "curve") -> "SegmentedQuinticBezierCurve":
        """Chain corners from :func:`corner_control_points` into one curve."""
        xs = np.array([c[0] for c in corners])
        ys = np.array([c[1] for c in corners])
        return cls(xs, ys, float(xs[0, 0]), float(xs[-1, 5]), y_start, y_end, slope_start,
                   slope_end, name)

    def inverted(self, name: str | None = None) -> "SegmentedQuinticBezierCurve":
        """x(y) of a monotonic curve: the same control points with the axes swapped."""
        return SegmentedQuinticBezierCurve(
            self.y_points, self.x_points, self.y_start, self.y_end, self.x_start, self.x_end,
            1.0 / self.slope_start, 1.0 / self.slope_end, name or self.name + "_inverse")

    @cached_property
    def _x_power(self) -> np.ndarray:
        """Per segment, X(u) in power form (n_segments, 6)."""
        return power_coefficients(self.x_points)

    @cached_property
    def _y_power(self) -> np.ndarray:
        """Per segment, Y(u) in power form (n_segments, 6)."""
        return power_coefficients(self.y_points)

    @cached_property
    def _u_table(self) -> tuple[np.ndarray, np.ndarray]:
        """(X, s) at ``U_TABLE_POINTS`` values of u per segment, s = segment + u: the table the
        Newton iteration starts from (X increases along the chain)."""
        u = np.linspace(0.0, 1.0, U_TABLE_POINTS)
        x = horner(self._x_power[:, None, :], u)                 # (n_segments, points)
        s = np.arange(len(self.x_points))[:, None] + u
        return x.ravel(), s.ravel()

    @cached_property
    def _tolerance(self) -> np.ndarray:
        """Per segment, the tolerance on |X(u) − x|: 4 ε times the rounding floor of X(u) − x
        in power form, the larger of Σ_j |c_j| (Horner's rule on [0, 1]) and max(|x_start|,
        |x_end|, 1)."""
        floor = np.maximum(np.abs(self._x_power).sum(axis=-1),
                           max(abs(self.x_start), abs(self.x_end), 1.0))
        return 4.0 * _EPS * floor

    def _inversion_start(self, inside: np.ndarray):
        """For points inside the domain: the segment's X and Y in power form, (..., 6) each,
        the table's interpolated u, the tolerance on |X(u) − x| (:attr:`_tolerance`) and the
        segment index."""
        starts = self.x_points[:, 0]
        idx = (np.searchsorted(starts, inside, side="right") - 1).clip(0, len(starts) - 1)
        table_x, table_s = self._u_table
        u = np.clip(np.interp(inside, table_x, table_s) - idx, 0.0, 1.0)
        return self._x_power[idx], self._y_power[idx], u, self._tolerance[idx], idx

    def _segment_and_u(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Segment index and Bézier parameter u with X_i(u) = x, for x inside the domain
        (:func:`solve_u` from the table's interpolated u)."""
        x = np.asarray(x, dtype=float)
        cx, _, u, tol, idx = self._inversion_start(x)
        return idx, solve_u(cx, x, u, tol)

    def _extrapolate(self, x, left, right, y, d):
        """The lines continued beyond the Bézier domain (value and slope)."""
        y = np.where(left, self.y_start + self.slope_start * (x - self.x_start), y)
        y = np.where(right, self.y_end + self.slope_end * (x - self.x_end), y)
        d = np.where(left, self.slope_start, d)
        return y, np.where(right, self.slope_end, d)

    def value_and_derivative(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """y(x) and dy/dx from one inversion x → u (see :meth:`value`, :meth:`derivative`)."""
        return values_and_derivatives((self,), (x,))[0]

    def _split(self, x):
        x = np.asarray(x, dtype=float)
        left = x < self.x_start
        right = x > self.x_end
        inside = x.clip(self.x_start, self.x_end)
        return x, left, right, inside

    def value(self, x: np.ndarray) -> np.ndarray:
        """y(x); linear extrapolation outside the Bézier domain."""
        x, left, right, inside = self._split(x)
        idx, u = self._segment_and_u(inside)
        y = horner(self._y_power[idx], u)
        y = np.where(left, self.y_start + self.slope_start * (x - self.x_start), y)
        return np.where(right, self.y_end + self.slope_end * (x - self.x_end), y)

    def derivative(self, x: np.ndarray) -> np.ndarray:
        """dy/dx = (dY/du)/(dX/du); the end slopes outside the domain."""
        return self.value_and_derivative(x)[1]


def solve_u(cx: np.ndarray, x: np.ndarray, u: np.ndarray, tol: np.ndarray) -> np.ndarray:
    """u ∈ [0, 1] with X(u) = x per point, X in power form ``cx`` (..., 6): Newton from ``u``
    kept in a bracket [lo, hi] (bisection if a step escapes it), until every
    |X(u) − x| ≤ ``tol`` or no step moves u by more than 4 ε."""
    dcx = cx[..., 1:] * _POWERS                                     # dX/du in power form
    lo = np.zeros_like(x)
    hi = np.ones_like(x)
    for _ in range(NEWTON_ITERATIONS):
        f = horner(cx, u) - x
        lo = np.where(f < 0.0, u, lo)
        hi = np.where(f > 0.0, u, hi)
        if (np.abs(f) <= tol).all():
            break
        df = horner(dcx, u)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = u - f / df
        # a step onto a bracket end is the rounding floor, not an escape
        bad = ~np.isfinite(step) | (step < lo) | (step > hi)
        new = np.where(bad, 0.5 * (lo + hi), step)
        moved = np.abs(new - u) > 4.0 * _EPS
        u = new
        if not moved.any():
            break
    return u


def values_and_derivatives(curves, xs) -> list[tuple[np.ndarray, np.ndarray]]:
    """(y, dy/dx) of each curve at its points, ``curves[i]`` at ``xs[i]`` (any shapes), with
    one Newton iteration x → u for all the points of all the curves: the inversion costs
    per call far more than per point, so several curves evaluated together (the four of an
    MTU) cost little more than one."""
    split = [curve._split(x) for curve, x in zip(curves, xs)]        # (x, left, right, inside)
    begun = [curve._inversion_start(inside) for curve, (_, _, _, inside) in zip(curves, split)]
    cx = np.concatenate([b[0].reshape(-1, 6) for b in begun])
    cy = np.concatenate([b[1].reshape(-1, 6) for b in begun])
    u0 = np.concatenate([np.ravel(b[2]) for b in begun])
    tol = np.concatenate([np.ravel(b[3]) for b in begun])
    inside = np.concatenate([np.ravel(sp[3]) for sp in split])
    u = solve_u(cx, inside, u0, tol)
    y = horner(cy, u)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = horner(cy[:, 1:] * _POWERS, u) / horner(cx[:, 1:] * _POWERS, u)
    out, at = [], 0
    for curve, (x, left, right, _) in zip(curves, split):
        n = x.size
        out.append(curve._extrapolate(x, left, right, y[at:at + n].reshape(x.shape),
                                      d[at:at + n].reshape(x.shape)))
        at += n
    return out
