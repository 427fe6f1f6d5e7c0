"""C² segmented quintic Bézier curves, the representation of the Millard 2012 muscle curves.

SPEC §4 asks for "the Millard 2012 equilibrium curves (C² quintic Bézier, OpenSim defaults)"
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
  iteration (each segment's X(u) is monotonic for these corner shapes).

Everything is vectorized: ``x`` may have any shape.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_BINOM5 = np.array([1.0, 5.0, 10.0, 10.0, 5.0, 1.0])
_BINOM4 = np.array([1.0, 4.0, 6.0, 4.0, 1.0])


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

    def _segment_and_u(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Segment index and Bézier parameter u with X_i(u) = x, for x inside the domain."""
        starts = self.x_points[:, 0]
        idx = np.clip(np.searchsorted(starts, x, side="right") - 1, 0, len(starts) - 1)
        px = self.x_points[idx]
        lo = np.zeros_like(x)
        hi = np.ones_like(x)
        u = np.clip((x - px[..., 0]) / (px[..., 5] - px[..., 0]), 0.0, 1.0)
        scale = max(abs(self.x_start), abs(self.x_end), 1.0)
        for _ in range(60):               # safeguarded Newton: bracket kept, bisect if it escapes
            f = bezier_value(u, px) - x
            lo = np.where(f < 0.0, u, lo)
            hi = np.where(f > 0.0, u, hi)
            if np.all(np.abs(f) <= 4.0 * np.finfo(float).eps * scale):
                break
            df = bezier_derivative(u, px)
            with np.errstate(divide="ignore", invalid="ignore"):
                step = u - f / df
            bad = ~np.isfinite(step) | (step <= lo) | (step >= hi)
            u = np.where(bad, 0.5 * (lo + hi), step)
        return idx, u

    def _split(self, x):
        x = np.asarray(x, dtype=float)
        left = x < self.x_start
        right = x > self.x_end
        inside = np.clip(x, self.x_start, self.x_end)
        return x, left, right, inside

    def value(self, x: np.ndarray) -> np.ndarray:
        """y(x); linear extrapolation outside the Bézier domain."""
        x, left, right, inside = self._split(x)
        idx, u = self._segment_and_u(inside)
        y = bezier_value(u, self.y_points[idx])
        y = np.where(left, self.y_start + self.slope_start * (x - self.x_start), y)
        return np.where(right, self.y_end + self.slope_end * (x - self.x_end), y)

    def derivative(self, x: np.ndarray) -> np.ndarray:
        """dy/dx = (dY/du)/(dX/du); the end slopes outside the domain."""
        x, left, right, inside = self._split(x)
        idx, u = self._segment_and_u(inside)
        with np.errstate(divide="ignore", invalid="ignore"):
            d = bezier_derivative(u, self.y_points[idx]) / bezier_derivative(u, self.x_points[idx])
        d = np.where(left, self.slope_start, d)
        return np.where(right, self.slope_end, d)
