"""Prochazka's ensemble afferent firing rates, Ia, II and Ib (P 3.1-3.4).

The rates are the polynomial fits of Prochazka (cat locomotion) used by P, section 3.2:

    Ia:  f = k_v sign(v) |v|^p_v + k_dI (l_M - l_opt) + k_nI a + const_I     (P 3.1)
    Ib:  f = k_F F_M / F_max                                                  (P 3.2)
    II:  f = k_dII (l_M - l_opt) + k_nII a + const_II                         (P 3.3)
    f = max(f, 0) for every fibre type                                       (P 3.4)

Units.  The equations are written with v in mm/s and lengths in mm; rates are in imp/s.
The functions here take SI (m, m/s, N), as everything on the graph is SI, and convert to mm
inside (multiply lengths and the velocity by 1000) before applying the coefficients, so the
coefficients keep the values printed in P.  The velocity is the fibre *lengthening* velocity
d l_M / dt: positive while the fibre is stretched, which raises the Ia rate.

Shapes.  Every argument is a scalar or an array; they are broadcast together with numpy rules,
so per-muscle vectors of shape (n_muscles,) and time series of shape (n_times, n_muscles) (with
per-muscle constants such as l_opt of shape (n_muscles,)) both work.  The result has the
broadcast shape (a 0-d array for scalar inputs).

Constants.  The seed is inconsistent: it gives const_I = 20 with the Ia model (P 3.1) and later
writes "const_II = const_I = 10" with the II model (P 3.3).  The defaults here are 20 imp/s for
Ia and 10 imp/s for II (Prochazka's values), both exposed as parameters.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "ProchazkaCoefficients",
    "DEFAULT_COEFFICIENTS",
    "ia_rate",
    "ii_rate",
    "ib_rate",
    "afferent_rates",
]

#: metres (or m/s) to millimetres (or mm/s), the units of P 3.1 and P 3.3.
_M_TO_MM = 1000.0


@dataclass(frozen=True)
class ProchazkaCoefficients:
    """Coefficients of Prochazka's afferent models (P 3.1-3.3), defaults from P section 3.2.

    Attributes
    ----------
    ia_velocity_gain : k_v, imp/s per (mm/s)^p_v. Default 4.3.
    ia_velocity_exponent : p_v, dimensionless. Default 0.6. Must be > 0.
    ia_length_gain : k_dI, imp/s per mm of stretch beyond l_opt. Default 2.
    ia_activation_gain : k_nI, imp/s per unit of normalized activation (alpha-gamma
        linkage). Default 50. Set to 0 to drop the activation term (P Fig. 3.6).
    ia_constant : const_I, imp/s. Default 20 (the seed also writes 10, see module docstring).
    ib_force_gain : k_F, imp/s at F_M = F_max. Default 333.
    ii_length_gain : k_dII, imp/s per mm. Default 13.5.
    ii_activation_gain : k_nII, imp/s per unit of activation. Default 20. May be 0 (P Fig. 3.6).
    ii_constant : const_II, imp/s. Default 10.

    Every value must be finite.  Build a variant with ``dataclasses.replace`` or
    :meth:`replace`, e.g. ``DEFAULT_COEFFICIENTS.replace(ia_activation_gain=0.0)``.
    """

    ia_velocity_gain: float = 4.3
    ia_velocity_exponent: float = 0.6
    ia_length_gain: float = 2.0
    ia_activation_gain: float = 50.0
    ia_constant: float = 20.0
    ib_force_gain: float = 333.0
    ii_length_gain: float = 13.5
    ii_activation_gain: float = 20.0
    ii_constant: float = 10.0

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if not np.isfinite(value):
                raise ValueError(f"ProchazkaCoefficients.{field.name} must be finite, got {value!r}")
        if self.ia_velocity_exponent <= 0:
            raise ValueError(
                "ProchazkaCoefficients.ia_velocity_exponent must be > 0, "
                f"got {self.ia_velocity_exponent!r}"
            )

    def replace(self, **changes: float) -> "ProchazkaCoefficients":
        """Return a copy with the given coefficients changed (validated again)."""
        return dataclasses.replace(self, **changes)


#: The defaults of P section 3.2 (const_I = 20, const_II = 10).
DEFAULT_COEFFICIENTS = ProchazkaCoefficients()


def _as_float(name: str, value: ArrayLike) -> np.ndarray:
    return np.asarray(value, dtype=float)


def _finite(name: str, value: ArrayLike) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains NaN or infinite values")
    return arr


def _positive(name: str, value: ArrayLike) -> np.ndarray:
    arr = _finite(name, value)
    if not (arr > 0).all():
        raise ValueError(f"{name} must be > 0 everywhere, got minimum {arr.min()!r}")
    return arr


def _clip(rate: np.ndarray) -> np.ndarray:
    """Rates are non-negative (P 3.4)."""
    return np.asarray(np.maximum(rate, 0.0))


# The equations on checked inputs already in mm and mm/s (the public functions below check
# and convert; :func:`afferent_rates` does so once for the three fibre types).

def _ia_mm(v: np.ndarray, l_m: np.ndarray, l_opt: np.ndarray, a: np.ndarray,
           c: ProchazkaCoefficients) -> np.ndarray:
    """P 3.1 clipped by P 3.4: max(k_v sign(v)|v|^p_v + k_dI (l_M - l_opt) + k_nI a + const_I, 0)."""
    rate = (
        c.ia_velocity_gain * np.sign(v) * np.abs(v) ** c.ia_velocity_exponent
        + c.ia_length_gain * (l_m - l_opt)
        + c.ia_activation_gain * a
        + c.ia_constant
    )
    return _clip(rate)


def _ii_mm(l_m: np.ndarray, l_opt: np.ndarray, a: np.ndarray,
           c: ProchazkaCoefficients) -> np.ndarray:
    """P 3.3 clipped by P 3.4: max(k_dII (l_M - l_opt) + k_nII a + const_II, 0)."""
    rate = c.ii_length_gain * (l_m - l_opt) + c.ii_activation_gain * a + c.ii_constant
    return _clip(rate)


def _ib(force: np.ndarray, f_max: np.ndarray, c: ProchazkaCoefficients) -> np.ndarray:
    """P 3.2 clipped by P 3.4: max(k_F F_M / F_max, 0)."""
    return _clip(c.ib_force_gain * force / f_max)


def ia_rate(
    fibre_velocity: ArrayLike,
    fibre_length: ArrayLike,
    optimal_length: ArrayLike,
    activation: ArrayLike,
    coeffs: ProchazkaCoefficients = DEFAULT_COEFFICIENTS,
) -> np.ndarray:
    """Ia (primary spindle) ensemble firing rate, imp/s (P 3.1, clipped by P 3.4).

    Parameters
    ----------
    fibre_velocity : fibre lengthening velocity v_M, m/s (positive = stretching); converted
        to mm/s inside.
    fibre_length : fibre length l_M, m; converted to mm inside.
    optimal_length : optimal fibre length l_opt, m (> 0); converted to mm inside.
    activation : normalized activation a, dimensionless, nominally in [0, 1].
    coeffs : model coefficients.

    All array arguments broadcast together (e.g. (n_muscles,) or (n_times, n_muscles)).

    Returns
    -------
    max(k_v sign(v)|v|^p_v + k_dI (l_M - l_opt) + k_nI a + const_I, 0) with v, l in mm(/s),
    with the broadcast shape.

    Raises
    ------
    ValueError if an input holds NaN/inf (the message names it) or optimal_length <= 0.
    """
    v = _finite("fibre_velocity", fibre_velocity) * _M_TO_MM
    l_m = _finite("fibre_length", fibre_length) * _M_TO_MM
    l_opt = _positive("optimal_length", optimal_length) * _M_TO_MM
    a = _finite("activation", activation)
    return _ia_mm(v, l_m, l_opt, a, coeffs)


def ii_rate(
    fibre_length: ArrayLike,
    optimal_length: ArrayLike,
    activation: ArrayLike,
    coeffs: ProchazkaCoefficients = DEFAULT_COEFFICIENTS,
) -> np.ndarray:
    """II (secondary spindle) ensemble firing rate, imp/s (P 3.3, clipped by P 3.4).

    Parameters
    ----------
    fibre_length : fibre length l_M, m; converted to mm inside.
    optimal_length : optimal fibre length l_opt, m (> 0); converted to mm inside.
    activation : normalized activation a, dimensionless, nominally in [0, 1].
    coeffs : model coefficients.

    Returns
    -------
    max(k_dII (l_M - l_opt) + k_nII a + const_II, 0) with lengths in mm, broadcast shape.

    Raises
    ------
    ValueError if an input holds NaN/inf (the message names it) or optimal_length <= 0.
    """
    l_m = _finite("fibre_length", fibre_length) * _M_TO_MM
    l_opt = _positive("optimal_length", optimal_length) * _M_TO_MM
    a = _finite("activation", activation)
    return _ii_mm(l_m, l_opt, a, coeffs)


def ib_rate(
    fibre_force: ArrayLike,
    max_isometric_force: ArrayLike,
    coeffs: ProchazkaCoefficients = DEFAULT_COEFFICIENTS,
) -> np.ndarray:
    """Ib (Golgi tendon organ) ensemble firing rate, imp/s (P 3.2, clipped by P 3.4).

    Parameters
    ----------
    fibre_force : fibre force F_M, N.
    max_isometric_force : maximal isometric force F_max, N (> 0).
    coeffs : model coefficients.

    Returns
    -------
    max(k_F F_M / F_max, 0), broadcast shape.  (The ratio is unit-free: no conversion.)

    Raises
    ------
    ValueError if an input holds NaN/inf (the message names it) or max_isometric_force <= 0.
    """
    force = _finite("fibre_force", fibre_force)
    f_max = _positive("max_isometric_force", max_isometric_force)
    return _ib(force, f_max, coeffs)


def afferent_rates(
    fibre_velocity: ArrayLike,
    fibre_length: ArrayLike,
    optimal_length: ArrayLike,
    activation: ArrayLike,
    fibre_force: ArrayLike,
    max_isometric_force: ArrayLike,
    coeffs: ProchazkaCoefficients = DEFAULT_COEFFICIENTS,
    checked: bool = False,
) -> dict[str, np.ndarray]:
    """All three fibre types at once (P 3.1-3.4), SI inputs as in :func:`ia_rate`/:func:`ib_rate`.

    Each input is checked and converted to mm once (the same values as the three functions
    separately, with the same errors). ``checked=True``: the caller has checked every input
    already (all finite, optimal_length and max_isometric_force > 0; e.g.
    :func:`spindle_reflex.sensors.afferents_from` checks a whole /muscle/state table at once),
    so the per-input checks are skipped.

    Returns
    -------
    {"ia": ia_rate(...), "ii": ii_rate(...), "ib": ib_rate(...)}, each in imp/s.
    """
    if checked:
        finite = positive = _as_float
    else:
        finite, positive = _finite, _positive
    v = finite("fibre_velocity", fibre_velocity) * _M_TO_MM
    l_m = finite("fibre_length", fibre_length) * _M_TO_MM
    l_opt = positive("optimal_length", optimal_length) * _M_TO_MM
    a = finite("activation", activation)
    force = finite("fibre_force", fibre_force)
    f_max = positive("max_isometric_force", max_isometric_force)
    return {
        "ia": _ia_mm(v, l_m, l_opt, a, coeffs),
        "ii": _ii_mm(l_m, l_opt, a, coeffs),
        "ib": _ib(force, f_max, coeffs),
    }
