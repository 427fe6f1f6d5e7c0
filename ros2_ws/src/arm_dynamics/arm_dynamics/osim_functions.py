"""OpenSim's one-argument Function classes, read from .osim XML and evaluated as OpenSim does.

ROS-free, numpy only; XML parsing with ``xml.etree`` (nothing executed). Each class keeps the
arithmetic of its OpenSim 4.6 counterpart (``OpenSim/Common/*.cpp``, and SimTK's
``Function_::Linear`` / ``Polynomial`` / ``Constant`` that OpenSim's LinearFunction,
PolynomialFunction and Constant evaluate through), operation for operation, so that values
agree with OpenSim to round-off (the reference test measures it). Every function ``f`` has

* ``f.value(x)``: f(x); ``f.derivative(x, order)``: dᵏf/dxᵏ, k = ``order`` ≥ 1 (SimmSpline,
  and a MultiplierFunction of one, only k ≤ 2, as in OpenSim); ``f(x)`` is ``f.value(x)``;
* ``x`` array_like of any shape (a coordinate, rad or m); the result has the same shape,
  float64, in the function's own unit (rad or m for a TransformAxis, per unit of x for a
  derivative).

What each class does, and outside its x range (x₀ … xₙ₋₁, the knots):

* :class:`Constant` ``<value>``: the value; derivatives 0.
* :class:`LinearFunction` ``<coefficients> slope intercept``: ``x*slope + intercept``;
  derivative ``slope``, higher ones 0. Only the one-argument form (two coefficients).
* :class:`PolynomialFunction` ``<coefficients>`` highest power first (Horner's rule, as
  SimTK's ``Function_::Polynomial``); degree = number of coefficients − 1; everywhere.
* :class:`SimmSpline` ``<x> <y>`` (≥ 2 knots): OpenSim's cubic spline through the knots
  (Forsythe, Malcolm & Moler's ``spline``): for n ≥ 4 knots the end conditions match the
  third derivative at each end to that of the cubic through the four end knots (divided
  differences) — *not* a "natural" spline (zero second derivative); with 3 knots the third
  derivative is zero at both ends, so the spline is the parabola through the three knots;
  with 2 knots it is the straight line. Outside the knots it is extrapolated linearly with
  the end slope: value y₀ + (x − x₀)·f'(x₀), first derivative f'(x₀), second derivative 0
  (likewise at xₙ₋₁) — so f'' jumps at the ends. Within 2e-13 of an end knot the value is that
  knot's y exactly (OpenSim's ``EQUAL_WITHIN_ERROR``). A knot spacing below 1e-7 counts as
  1e-7 (OpenSim's ``TINY_NUMBER``).
* ``NaturalCubicSpline`` and OpenSim 2's ``natCubicSpline``: OpenSim 4 reads both as a
  SimmSpline (``Object::renameType`` in ``RegisterTypes_osimCommon.cpp``; the old class was
  not a natural spline either), and so does this reader (``SimmSpline.tag`` keeps the name
  read).
* :class:`PiecewiseLinearFunction` ``<x> <y>`` (≥ 2 knots): linear interpolation; extrapolated
  with the first / last segment's slope; the derivative is the segment's slope (at an interior
  knot the segment OpenSim's binary search lands in), higher derivatives 0.
* :class:`PiecewiseConstantFunction` ``<x> <y>`` (≥ 1 knot): y_k on (x_k, x_{k+1}), y₀ at and
  below x₀, yₙ₋₁ at and above xₙ₋₁ (at an interior knot: the value OpenSim's binary search
  gives, which is not always the same side); derivatives 0.
* :class:`MultiplierFunction` ``<function>`` (one function element inside, any of these)
  and ``<scale>``: ``scale·g(x)`` and ``scale·g⁽ᵏ⁾(x)``.

And one function of several arguments, not an :class:`OsimFunction`:
:class:`MultivariatePolynomialFunction` (``<coefficients>``, ``<dimension>``, ``<order>``),
read by :func:`parse_multivariate_function` only (a CoordinateCouplerConstraint of several
independent coordinates); :func:`parse_function` refuses it.

A NaN argument gives NaN values (OpenSim's PiecewiseConstantFunction returns one knot's y
for NaN, and its PiecewiseLinearFunction one slope; the derivatives of the other functions at
NaN are as in OpenSim, e.g. a LinearFunction's slope).

The XML forms read (:func:`function_element`): OpenSim 4 writes a property holding a function
as the function element named after the property (``<SimmSpline name="function">`` inside a
``TransformAxis``); OpenSim 3 and OpenSim 4's MultiplierFunction wrap it,
``<function><SimmSpline name="…">…</SimmSpline></function>``. This reader is stricter than
OpenSim where OpenSim would read nonsense quietly: a missing or non-numeric property, a
non-finite number, knots not strictly increasing, x and y of different lengths, too few knots
and any other function class are an :class:`OsimFunctionError` naming the element's path in the
file, never a default.
"""
from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from neuromuscular_common.errors import BadInput

TINY_NUMBER = 1e-7              #: OpenSim's SimmMacros.h: the smallest knot spacing used
ROUNDOFF_ERROR = 2e-13          #: OpenSim's SimmMacros.h: "equal within error" at an end knot
SPLINE_TAGS = ("SimmSpline", "NaturalCubicSpline", "natCubicSpline")
SUPPORTED_FUNCTIONS = ("Constant", "LinearFunction", "PolynomialFunction", *SPLINE_TAGS,
                       "PiecewiseLinearFunction", "PiecewiseConstantFunction", "MultiplierFunction")


class OsimFunctionError(BadInput):
    """A function element of an .osim file that is malformed or of a class not supported here."""


def _err(source: str, where: str, message: str) -> OsimFunctionError:
    return OsimFunctionError(f"{source}: {where}: {message}")


def _as_array(x) -> np.ndarray:
    return np.asarray(x, dtype=np.float64)


def _quiet(method):
    """Evaluate without numpy's warnings for the lanes later replaced (±inf, NaN arguments)."""
    @functools.wraps(method)
    def wrapper(*args, **kwargs):
        with np.errstate(invalid="ignore", over="ignore"):
            return method(*args, **kwargs)
    return wrapper


def _check_order(order: int, max_order: int | None, name: str) -> None:
    if not isinstance(order, (int, np.integer)) or order < 1:
        raise ValueError(f"{name}: derivative order must be an integer >= 1, got {order!r}")
    if max_order is not None and order > max_order:
        raise ValueError(f"{name}: derivative order {order} > {max_order} (OpenSim's getMaxDerivativeOrder)")


class OsimFunction:
    """Base of the function classes: ``value``, ``derivative``, ``__call__`` (module docstring)."""

    tag: str = ""
    #: highest derivative order OpenSim evaluates (None: any)
    max_derivative_order: int | None = None

    def value(self, x) -> np.ndarray:
        """f(x), same shape as ``x``."""
        raise NotImplementedError

    def derivative(self, x, order: int = 1) -> np.ndarray:
        """The ``order``-th derivative of f at ``x`` (order ≥ 1), same shape as ``x``."""
        raise NotImplementedError

    def __call__(self, x) -> np.ndarray:
        return self.value(x)

    @property
    def is_linear(self) -> bool:
        """True for a Constant or a LinearFunction (what a URDF joint can hold)."""
        return False


@dataclass(frozen=True)
class Constant(OsimFunction):
    """f(x) = ``constant``."""

    constant: float
    tag: str = field(default="Constant", init=False)

    def value(self, x) -> np.ndarray:
        return np.full(np.shape(x), self.constant, dtype=np.float64)

    def derivative(self, x, order: int = 1) -> np.ndarray:
        _check_order(order, None, self.tag)
        return np.zeros(np.shape(x), dtype=np.float64)

    @property
    def is_linear(self) -> bool:
        return True


@dataclass(frozen=True)
class LinearFunction(OsimFunction):
    """f(x) = x·``slope`` + ``intercept`` (SimTK ``Function_::Linear`` of one argument)."""

    slope: float
    intercept: float
    tag: str = field(default="LinearFunction", init=False)

    def value(self, x) -> np.ndarray:
        return _as_array(x) * self.slope + self.intercept

    def derivative(self, x, order: int = 1) -> np.ndarray:
        _check_order(order, None, self.tag)
        return np.full(np.shape(x), self.slope if order == 1 else 0.0, dtype=np.float64)

    @property
    def is_linear(self) -> bool:
        return True


@dataclass(frozen=True)
class PolynomialFunction(OsimFunction):
    """f(x) = c₀ xᵈ + c₁ xᵈ⁻¹ + … + c_d, ``coefficients`` (d + 1,) highest power first."""

    coefficients: tuple[float, ...]
    tag: str = field(default="PolynomialFunction", init=False)

    def value(self, x) -> np.ndarray:
        x = _as_array(x)
        out = np.zeros(x.shape)
        for c in self.coefficients:
            out = out * x + c
        return out

    def derivative(self, x, order: int = 1) -> np.ndarray:
        _check_order(order, None, self.tag)
        x = _as_array(x)
        p = len(self.coefficients) - 1
        out = np.zeros(x.shape)
        for i in range(p - order + 1):
            coeff = self.coefficients[i]
            for j in range(order):
                coeff *= p - i - j
            out = out * x + coeff
        return out


def _knots(x: np.ndarray, a: np.ndarray) -> np.ndarray:
    """The interval index k (x[k] ≤ a ≤ x[k+1]) OpenSim's binary search returns, for each ``a``
    strictly inside (x[0], x[-1]) — at a knot the search may stop on either side of it."""
    n = x.size
    lo = np.zeros(a.shape, dtype=np.intp)
    hi = np.full(a.shape, n, dtype=np.intp)
    k = np.zeros(a.shape, dtype=np.intp)
    active = np.ones(a.shape, dtype=bool)
    for _ in range(2 * n + 2):                       # log2(n) steps in practice
        if not active.any():
            break
        mid = (lo + hi) // 2
        below = active & (a < x[mid])
        above = active & ~below & (a > x[np.minimum(mid + 1, n - 1)])
        stop = active & ~below & ~above
        hi = np.where(below, mid, hi)
        lo = np.where(above, mid, lo)
        k = np.where(stop, mid, k)
        active &= ~stop
    return k


def _regions(x: np.ndarray, a: np.ndarray):
    """Masks (below, at_first, at_last, above, inside) of ``a`` against knots ``x``."""
    below = a < x[0]
    above = a > x[-1]
    at_first = ~below & ~above & (np.abs(a - x[0]) <= ROUNDOFF_ERROR)
    at_last = ~below & ~above & ~at_first & (np.abs(a - x[-1]) <= ROUNDOFF_ERROR)
    inside = ~(below | above | at_first | at_last)
    return below, at_first, at_last, above, inside


class _XY(OsimFunction):
    """Shared storage of the knot functions: ``x`` and ``y`` (n,) read-only arrays."""

    def __init__(self, x, y, tag: str):
        self.x = np.array(x, dtype=np.float64)
        self.y = np.array(y, dtype=np.float64)
        self.x.setflags(write=False)
        self.y.setflags(write=False)
        self.tag = tag

    def __repr__(self) -> str:
        return f"{type(self).__name__}(x={self.x.tolist()}, y={self.y.tolist()})"

    def __eq__(self, other) -> bool:
        return (type(other) is type(self) and np.array_equal(self.x, other.x)
                and np.array_equal(self.y, other.y))

    __hash__ = None  # type: ignore[assignment]


class SimmSpline(_XY):
    """OpenSim's SimmSpline through knots ``x`` (n,) strictly increasing, ``y`` (n,), n ≥ 2.

    The coefficients b, c, d (n,) are OpenSim's ``calcCoefficients``: on [x_k, x_{k+1}],
    f = y_k + t(b_k + t(c_k + t d_k)), t = x − x_k. ``tag`` is the element name read
    ("SimmSpline", or "NaturalCubicSpline" / "natCubicSpline", which OpenSim reads as one).
    """

    max_derivative_order = 2

    def __init__(self, x, y, tag: str = "SimmSpline"):
        super().__init__(x, y, tag)
        self.b, self.c, self.d = self._coefficients(self.x.tolist(), self.y.tolist())

    @staticmethod
    def _coefficients(x: list[float], y: list[float]) -> tuple[np.ndarray, ...]:
        # Forsythe-Malcolm-Moler "spline" in OpenSim's statement order (scalar, n is small).
        n = len(x)
        b, c, d = [0.0] * n, [0.0] * n, [0.0] * n
        if n == 2:
            t = max(TINY_NUMBER, x[1] - x[0])
            b[0] = b[1] = (y[1] - y[0]) / t
            return np.array(b), np.array(c), np.array(d)
        nm1, nm2 = n - 1, n - 2
        # tridiagonal system: b diagonal, d off-diagonal, c right-hand side
        d[0] = max(TINY_NUMBER, x[1] - x[0])
        c[1] = (y[1] - y[0]) / d[0]
        for i in range(1, nm1):
            d[i] = max(TINY_NUMBER, x[i + 1] - x[i])
            b[i] = 2.0 * (d[i - 1] + d[i])
            c[i + 1] = (y[i + 1] - y[i]) / d[i]
            c[i] = c[i + 1] - c[i]
        # end conditions: third derivatives at the ends from divided differences (n > 3), else 0
        b[0] = -d[0]
        b[nm1] = -d[nm2]
        c[0] = 0.0
        c[nm1] = 0.0
        if n > 3:
            d31 = max(TINY_NUMBER, x[3] - x[1])
            d20 = max(TINY_NUMBER, x[2] - x[0])
            d1 = max(TINY_NUMBER, x[nm1] - x[n - 3])
            d2 = max(TINY_NUMBER, x[nm2] - x[n - 4])
            d30 = max(TINY_NUMBER, x[3] - x[0])
            d3 = max(TINY_NUMBER, x[nm1] - x[n - 4])
            c[0] = c[2] / d31 - c[1] / d20
            c[nm1] = c[nm2] / d1 - c[n - 3] / d2
            c[0] = c[0] * d[0] * d[0] / d30
            c[nm1] = -c[nm1] * d[nm2] * d[nm2] / d3
        for i in range(1, n):                        # forward elimination
            t = d[i - 1] / b[i - 1]
            b[i] -= t * d[i - 1]
            c[i] -= t * c[i - 1]
        c[nm1] /= b[nm1]                             # back substitution
        for j in range(nm1):
            i = nm2 - j
            c[i] = (c[i] - d[i] * c[i + 1]) / b[i]
        # polynomial coefficients
        b[nm1] = (y[nm1] - y[nm2]) / d[nm2] + d[nm2] * (c[nm2] + 2.0 * c[nm1])
        for i in range(nm1):
            b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i])
            d[i] = (c[i + 1] - c[i]) / d[i]
            c[i] *= 3.0
        c[nm1] *= 3.0
        d[nm1] = d[nm2]
        return np.array(b), np.array(c), np.array(d)

    def _split(self, x):
        a = _as_array(x)
        below, at_first, at_last, above, inside = _regions(self.x, a)
        k = np.zeros(a.shape, dtype=np.intp) if self.x.size < 3 else _knots(self.x, a)
        k = np.where(inside, k, 0)
        return a, below, at_first, at_last, above, inside, k, a - self.x[k]

    @_quiet
    def value(self, x) -> np.ndarray:
        a, below, at_first, at_last, above, inside, k, dx = self._split(x)
        b, c, d, y, xs = self.b, self.c, self.d, self.y, self.x
        out = y[k] + dx * (b[k] + dx * (c[k] + dx * d[k]))
        out = np.where(below, y[0] + (a - xs[0]) * b[0], out)
        out = np.where(above, y[-1] + (a - xs[-1]) * b[-1], out)
        out = np.where(at_first, y[0], out)
        return np.where(at_last, y[-1], out)

    @_quiet
    def derivative(self, x, order: int = 1) -> np.ndarray:
        _check_order(order, self.max_derivative_order, self.tag)
        a, below, at_first, at_last, above, inside, k, dx = self._split(x)
        b, c, d = self.b, self.c, self.d
        if order == 1:
            out = b[k] + dx * (2.0 * c[k] + 3.0 * dx * d[k])
            out = np.where(below | at_first, b[0], out)
            return np.where(above | at_last, b[-1], out)
        out = 2.0 * c[k] + 6.0 * dx * d[k]
        out = np.where(at_first, 2.0 * c[0], out)
        out = np.where(at_last, 2.0 * c[-1], out)
        return np.where(below | above, 0.0, out)


class PiecewiseLinearFunction(_XY):
    """Linear interpolation of knots ``x`` (n,) strictly increasing, ``y`` (n,), n ≥ 2;
    ``slopes`` (n,): segment k's slope, the last repeated (OpenSim's ``_b``)."""

    def __init__(self, x, y):
        super().__init__(x, y, "PiecewiseLinearFunction")
        xs, ys = self.x.tolist(), self.y.tolist()
        n = len(xs)
        b = [(ys[i + 1] - ys[i]) / max(TINY_NUMBER, xs[i + 1] - xs[i]) for i in range(n - 1)]
        self.slopes = np.array(b + [b[-1]])

    def _split(self, x):
        a = _as_array(x)
        below, at_first, at_last, above, inside = _regions(self.x, a)
        k = np.where(inside, _knots(self.x, a), 0)
        return a, below, at_first, at_last, above, inside, k

    @_quiet
    def value(self, x) -> np.ndarray:
        a, below, at_first, at_last, above, inside, k = self._split(x)
        xs, ys, b = self.x, self.y, self.slopes
        out = ys[k] + (a - xs[k]) * b[k]
        out = np.where(below, ys[0] + (a - xs[0]) * b[0], out)
        out = np.where(above, ys[-1] + (a - xs[-1]) * b[-1], out)
        out = np.where(at_first, ys[0], out)
        return np.where(at_last, ys[-1], out)

    @_quiet
    def derivative(self, x, order: int = 1) -> np.ndarray:
        _check_order(order, None, self.tag)
        a, below, at_first, at_last, above, inside, k = self._split(x)
        if order > 1:
            return np.zeros(a.shape)
        out = self.slopes[k]
        out = np.where(below | at_first, self.slopes[0], out)
        out = np.where(above | at_last, self.slopes[-1], out)
        return np.where(np.isnan(a), np.nan, out)


class PiecewiseConstantFunction(_XY):
    """A step function of knots ``x`` (n,) strictly increasing, ``y`` (n,), n ≥ 1
    (module docstring)."""

    def __init__(self, x, y):
        super().__init__(x, y, "PiecewiseConstantFunction")

    @_quiet
    def value(self, x) -> np.ndarray:
        a = _as_array(x)
        xs, ys = self.x, self.y
        first = (a < xs[0]) | (np.abs(a - xs[0]) <= ROUNDOFF_ERROR)
        last = ~first & ((a > xs[-1]) | (np.abs(a - xs[-1]) <= ROUNDOFF_ERROR))
        inside = ~(first | last)
        out = ys[np.where(inside, _knots(xs, a), 0)] if xs.size > 1 else np.full(a.shape, ys[0])
        out = np.where(first, ys[0], out)
        out = np.where(last, ys[-1], out)
        return np.where(np.isnan(a), np.nan, out)

    @_quiet
    def derivative(self, x, order: int = 1) -> np.ndarray:
        _check_order(order, None, self.tag)
        return np.zeros(np.shape(x))


@dataclass(frozen=True)
class MultiplierFunction(OsimFunction):
    """f(x) = ``scale`` · ``function``(x) (and each derivative scaled alike)."""

    function: OsimFunction
    scale: float
    tag: str = field(default="MultiplierFunction", init=False)

    @property
    def max_derivative_order(self) -> int | None:  # type: ignore[override]
        return self.function.max_derivative_order

    def value(self, x) -> np.ndarray:
        return self.function.value(x) * self.scale

    def derivative(self, x, order: int = 1) -> np.ndarray:
        return self.function.derivative(x, order) * self.scale


class MultivariatePolynomialFunction:
    """OpenSim 4.6's MultivariatePolynomialFunction: a polynomial of ``dimension`` arguments
    whose terms have exponent sums ≤ ``order``; not an :class:`OsimFunction` (it takes several
    arguments; only a CoordinateCouplerConstraint of several coordinates reads one).

    ``coefficients`` (C(dimension + order, order),) go with ``exponents``, OpenSim's term order
    (``MultivariatePolynomial::generateCombinations``): the exponent of the first argument
    outermost, each from 0, the last argument's varying fastest, every combination with sum
    ≤ order — for dimension 2, order 2: 1, y, y², x, xy, x² ("ascending powers starting from
    the last independent component"). OpenSim evaluates a Horner scheme of the same
    polynomial; the direct sum here agrees to round-off. Derivatives of order 1 only (OpenSim's
    ``getMaxDerivativeOrder`` is 1).
    """

    tag = "MultivariatePolynomialFunction"
    max_derivative_order = 1

    def __init__(self, coefficients, dimension: int, order: int):
        self.dimension, self.order = int(dimension), int(order)
        self.exponents = self.combinations(self.dimension, self.order)
        self.coefficients = np.array(coefficients, dtype=np.float64)
        if self.coefficients.shape != (len(self.exponents),):
            raise ValueError(f"{self.tag}: {self.coefficients.size} coefficients, dimension {dimension} and order "
                             f"{order} need {len(self.exponents)}")
        self.coefficients.setflags(write=False)

    @staticmethod
    def combinations(dimension: int, order: int) -> tuple[tuple[int, ...], ...]:
        """The exponent tuples of every term, in OpenSim's order (class docstring)."""
        out: list[tuple[int, ...]] = []

        def walk(current: tuple[int, ...], total: int) -> None:
            if len(current) == dimension:
                out.append(current)
                return
            for e in range(order - total + 1):
                walk(current + (e,), total + e)
        walk((), 0)
        return tuple(out)

    def _args(self, xs) -> list[np.ndarray]:
        if len(xs) != self.dimension:
            raise ValueError(f"{self.tag}: {len(xs)} arguments, dimension is {self.dimension}")
        return list(np.broadcast_arrays(*[_as_array(x) for x in xs]))

    def value(self, *xs) -> np.ndarray:
        """f(x₁, …, x_N); the arguments broadcast together."""
        a = self._args(xs)
        out = np.zeros(a[0].shape)
        for c, ex in zip(self.coefficients, self.exponents):
            term = np.full(a[0].shape, c)
            for x, e in zip(a, ex):
                if e:
                    term = term * x ** e
            out = out + term
        return out

    def derivative(self, component: int, *xs) -> np.ndarray:
        """∂f/∂x_``component`` (0-based) at (x₁, …, x_N)."""
        a = self._args(xs)
        if not 0 <= component < self.dimension:
            raise ValueError(f"{self.tag}: component {component} of a function of {self.dimension} arguments")
        out = np.zeros(a[0].shape)
        for c, ex in zip(self.coefficients, self.exponents):
            if ex[component] == 0:
                continue
            term = np.full(a[0].shape, c * ex[component])
            for k, (x, e) in enumerate(zip(a, ex)):
                e = e - 1 if k == component else e
                if e:
                    term = term * x ** e
            out = out + term
        return out

    def __repr__(self) -> str:
        return (f"MultivariatePolynomialFunction(coefficients={self.coefficients.tolist()}, "
                f"dimension={self.dimension}, order={self.order})")

    def __eq__(self, other) -> bool:
        return (type(other) is type(self) and (self.dimension, self.order) == (other.dimension, other.order)
                and np.array_equal(self.coefficients, other.coefficients))

    __hash__ = None  # type: ignore[assignment]


# ---------------------------------------------------------------- XML

def function_element(holder: ET.Element, prop: str = "function") -> ET.Element | None:
    """The function element of property ``prop`` of ``holder`` (None if it has none).

    OpenSim 3, and OpenSim 4's MultiplierFunction: ``<prop><Class …>…</Class></prop>``;
    OpenSim 4: ``<Class name="prop">…</Class>`` directly in ``holder``.
    """
    wrapper = holder.find(prop)
    if wrapper is not None:
        kids = list(wrapper)
        return kids[0] if kids else None
    for kid in holder:
        if kid.get("name") == prop:
            return kid
    return None


def _numbers(elem: ET.Element, tag: str, source: str, where: str) -> np.ndarray:
    text = elem.findtext(tag)
    if text is None:
        raise _err(source, where, f"missing <{tag}>")
    try:
        v = np.array([float(s) for s in text.split()], dtype=np.float64)
    except ValueError:
        raise _err(source, f"{where}/{tag}", f"not numbers: {text.strip()!r}") from None
    if not np.all(np.isfinite(v)):
        raise _err(source, f"{where}/{tag}", f"not finite: {text.strip()!r}")
    return v


def _number(elem: ET.Element, tag: str, source: str, where: str) -> float:
    v = _numbers(elem, tag, source, where)
    if v.size != 1:
        raise _err(source, f"{where}/{tag}", f"expected one number, got {elem.findtext(tag)!r}")
    return float(v[0])


def _xy(elem: ET.Element, source: str, where: str, min_points: int) -> tuple[np.ndarray, np.ndarray]:
    x = _numbers(elem, "x", source, where)
    y = _numbers(elem, "y", source, where)
    if x.size != y.size:
        raise _err(source, where, f"{x.size} x values but {y.size} y values")
    if x.size < min_points:
        raise _err(source, where, f"{x.size} points: at least {min_points} are needed")
    if np.any(np.diff(x) <= 0.0):
        raise _err(source, f"{where}/x", f"x must be strictly increasing: {x.tolist()}")
    return x, y


def parse_function(elem: ET.Element, source: str = "<string>", where: str = "") -> OsimFunction:
    """The function an .osim function element describes (``elem.tag`` = OpenSim class name).

    Parameters
    ----------
    elem : xml.etree.ElementTree.Element
        The function element itself, e.g. ``<SimmSpline name="function">`` (use
        :func:`function_element` to find it in the property that holds it).
    source : str
        The file, named first in errors.
    where : str
        The path of the element's parent in the file, e.g.
        ``"CustomJoint 'knee'/SpatialTransform/TransformAxis 'translation1'"``; errors name
        ``"{source}: {where}/{elem.tag}…"``.

    Returns
    -------
    OsimFunction

    Raises
    ------
    OsimFunctionError
        An unsupported class (the message lists the supported ones) or a malformed element.
    """
    tag = elem.tag
    w = f"{where}/{tag}" if where else tag
    if tag == "Constant":
        return Constant(_number(elem, "value", source, w))
    if tag == "LinearFunction":
        co = _numbers(elem, "coefficients", source, w)
        if co.size != 2:
            raise _err(source, f"{w}/coefficients", f"{co.size} coefficients: only a LinearFunction of one "
                                                    "argument (slope intercept) is supported")
        return LinearFunction(float(co[0]), float(co[1]))
    if tag == "PolynomialFunction":
        co = _numbers(elem, "coefficients", source, w)
        if co.size == 0:
            raise _err(source, f"{w}/coefficients", "no coefficients")
        return PolynomialFunction(tuple(float(c) for c in co))
    if tag in SPLINE_TAGS:
        x, y = _xy(elem, source, w, 2)
        return SimmSpline(x, y, tag)
    if tag == "PiecewiseLinearFunction":
        return PiecewiseLinearFunction(*_xy(elem, source, w, 2))
    if tag == "PiecewiseConstantFunction":
        return PiecewiseConstantFunction(*_xy(elem, source, w, 1))
    if tag == "MultiplierFunction":
        inner = function_element(elem, "function")
        if inner is None:
            raise _err(source, w, "missing <function>: a MultiplierFunction scales one function")
        return MultiplierFunction(parse_function(inner, source, w), _number(elem, "scale", source, w))
    raise _err(source, w, f"unsupported function {tag} (supported: {', '.join(SUPPORTED_FUNCTIONS)})")


def _integer(elem: ET.Element, tag: str, source: str, where: str, minimum: int) -> int:
    text = (elem.findtext(tag) or "").strip()
    if not text:
        raise _err(source, where, f"missing <{tag}>")
    try:
        v = int(text)
    except ValueError:
        raise _err(source, f"{where}/{tag}", f"not an integer: {text!r}") from None
    if v < minimum:
        raise _err(source, f"{where}/{tag}", f"{v} < {minimum}")
    return v


def parse_multivariate_function(elem: ET.Element, source: str = "<string>",
                                where: str = "") -> MultivariatePolynomialFunction:
    """The MultivariatePolynomialFunction element ``elem`` (``<coefficients>``, ``<dimension>``,
    ``<order>``); errors as :func:`parse_function` (another class, a count of coefficients that
    does not match dimension and order)."""
    tag = elem.tag
    w = f"{where}/{tag}" if where else tag
    if tag != "MultivariatePolynomialFunction":
        raise _err(source, w, f"unsupported function {tag} for several arguments (supported: "
                              "MultivariatePolynomialFunction)")
    dimension = _integer(elem, "dimension", source, w, 1)
    order = _integer(elem, "order", source, w, 0)
    co = _numbers(elem, "coefficients", source, w)
    need = len(MultivariatePolynomialFunction.combinations(dimension, order))
    if co.size != need:
        raise _err(source, f"{w}/coefficients", f"{co.size} coefficients: dimension {dimension} and order {order} "
                                                f"need {need}")
    return MultivariatePolynomialFunction(co, dimension, order)


def parse_function_xml(text: str, source: str = "<string>", where: str = "") -> OsimFunction:
    """:func:`parse_function` of an XML string holding one function element."""
    try:
        elem = ET.fromstring(text)
    except ET.ParseError as exc:
        raise OsimFunctionError(f"{source}: not well-formed XML: {exc}") from None
    return parse_function(elem, source, where)


__all__ = ["OsimFunction", "OsimFunctionError", "Constant", "LinearFunction", "PolynomialFunction",
           "SimmSpline", "PiecewiseLinearFunction", "PiecewiseConstantFunction", "MultiplierFunction",
           "MultivariatePolynomialFunction", "function_element", "parse_function", "parse_function_xml",
           "parse_multivariate_function", "SUPPORTED_FUNCTIONS",
           "TINY_NUMBER", "ROUNDOFF_ERROR"]
