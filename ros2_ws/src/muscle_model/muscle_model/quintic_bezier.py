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
  The lookup, the iteration and the evaluation at u are one compiled kernel
  (:func:`_curve_values`), point by point.

Everything is vectorized: ``x`` may have any shape.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from math import comb

import numpy as np

from neuromuscular_common.kernels import helper, kernel

_BINOM5 = np.array([1.0, 5.0, 10.0, 10.0, 5.0, 1.0])
_BINOM4 = np.array([1.0, 4.0, 6.0, 4.0, 1.0])
U_TABLE_POINTS = 65            # X(u) samples per segment for the Newton start (error ~1e-5)
NEWTON_ITERATIONS = 60         # at most; from the table's start 2-3 reach the tolerance
_EPS = float(np.finfo(float).eps)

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

    @cached_property
    def _tables(self) -> tuple[np.ndarray, ...]:
        """What :func:`_curve_values` reads: segment starts, the u table (X, s), X and Y in
        power form, the tolerances, and (x_start, x_end, y_start, y_end, slope_start,
        slope_end)."""
        table_x, table_s = self._u_table
        ends = np.array([self.x_start, self.x_end, self.y_start, self.y_end, self.slope_start,
                         self.slope_end], dtype=float)
        return tuple(np.ascontiguousarray(a, dtype=float) for a in (
            self.x_points[:, 0], table_x, table_s, self._x_power, self._y_power,
            self._tolerance, ends))

    def value_and_derivative(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """y(x) and dy/dx from one inversion x → u (see :meth:`value`, :meth:`derivative`)."""
        x = np.asarray(x, dtype=float)
        flat = np.array(x).reshape(-1)
        y, d = np.empty(flat.shape), np.empty(flat.shape)
        _curve_values(flat, *self._tables, y, d)
        return y.reshape(x.shape), d.reshape(x.shape)

    def value(self, x: np.ndarray) -> np.ndarray:
        """y(x); linear extrapolation outside the Bézier domain."""
        return self.value_and_derivative(x)[0]

    def derivative(self, x: np.ndarray) -> np.ndarray:
        """dy/dx = (dY/du)/(dX/du); the end slopes outside the domain."""
        return self.value_and_derivative(x)[1]


@helper
def _horner5(c, u):
    """Σ_j c_j u^j, j = 0 … 5 (Horner's rule, highest power first)."""
    value = c[5]
    for j in range(4, -1, -1):
        value = value * u + c[j]
    return value


@helper
def _horner5_slope(c, u):
    """d/du Σ_j c_j u^j = Σ_j j c_j u^(j−1) (Horner's rule on the coefficients j c_j)."""
    value = 5.0 * c[5]
    for j in range(4, 0, -1):
        value = value * u + j * c[j]
    return value


@helper
def _newton_u(c, x, u, tol):
    """u ∈ [0, 1] with X(u) = x, X = Σ c_j u^j: Newton from ``u`` kept in a bracket
    [lo, hi] (bisection if a step escapes it), until |X(u) − x| ≤ ``tol`` or a step moves
    u by no more than 4 ε (at most NEWTON_ITERATIONS)."""
    lo, hi = 0.0, 1.0
    for _ in range(NEWTON_ITERATIONS):
        f = _horner5(c, u) - x
        if f < 0.0:
            lo = u
        if f > 0.0:
            hi = u
        if abs(f) <= tol:
            break
        step = u - f / _horner5_slope(c, u)
        # a step onto a bracket end is the rounding floor, not an escape
        new = 0.5 * (lo + hi) if (not np.isfinite(step) or step < lo or step > hi) else step
        moved = abs(new - u) > 4.0 * _EPS
        u = new
        if not moved:
            break
    return u


@kernel("void(f8[:], f8[:], f8[:], f8[:], f8[:, :], f8[:, :], f8[:], f8[:], f8[:], f8[:])")
def _curve_values(x, starts, table_x, table_s, x_power, y_power, tolerance, ends, y, dydx):
    """y(x) and dy/dx of one curve at points x (n,) into ``y``, ``dydx`` (n,) (its tables:
    :attr:`SegmentedQuinticBezierCurve._tables`). Inside the Bézier domain: the segment
    whose start is the last ≤ x, u from the table's linear interpolation, Newton to X(u) =
    x (:func:`_newton_u`), y = Y(u), dy/dx = Y'(u) / X'(u); outside: the end lines."""
    x_start, x_end, y_start, y_end, slope_start, slope_end = (ends[0], ends[1], ends[2],
                                                              ends[3], ends[4], ends[5])
    last = starts.shape[0] - 1
    for i in range(x.shape[0]):
        xi = x[i]
        if xi != xi:                                       # NaN in, NaN out
            y[i], dydx[i] = xi, xi
            continue
        if xi < x_start:
            y[i], dydx[i] = y_start + slope_start * (xi - x_start), slope_start
            continue
        if xi > x_end:
            y[i], dydx[i] = y_end + slope_end * (xi - x_end), slope_end
            continue
        k = np.searchsorted(starts, xi, side="right") - 1
        k = 0 if k < 0 else (last if k > last else k)
        u = np.interp(xi, table_x, table_s) - k
        u = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
        u = _newton_u(x_power[k], xi, u, tolerance[k])
        y[i] = _horner5(y_power[k], u)
        dydx[i] = _horner5_slope(y_power[k], u) / _horner5_slope(x_power[k], u)


def values_and_derivatives(curves, xs) -> list[tuple[np.ndarray, np.ndarray]]:
    """(y, dy/dx) of each curve at its points, ``curves[i]`` at ``xs[i]`` (any shapes)."""
    return [curve.value_and_derivative(x) for curve, x in zip(curves, xs)]
