"""De Groote–Fregly 2016 muscle curves in closed form, as OpenSim 4.6's
``DeGrooteFregly2016Muscle`` computes them (issue 17: a user's model may use this class).

De Groote, Kinney, Rao & Fregly (2016), Ann. Biomed. Eng. 44(10), supplement, with the
changes OpenSim made so that the curves pass through their key points:

* active force–length f_L: a sum of three Gaussian-like terms
  b1 exp(−½ (x − b2)²/(b3 + b4 x)²) through (1, 1), evaluated at
  x = (l̃_M − 1)/s + 1 where s = ``active_force_width_scale`` (≥ 1 widens the curve about its
  peak; its slope carries the factor 1/s);
* passive force–length f_PE = (e^(k_PE (l̃_M − 1)/ε0) − o)/(e^(k_PE) − o), k_PE = 4,
  ε0 = ``passive_fiber_strain_at_one_norm_force``, o = e^(k_PE (0.2 − 1)/ε0): the offset makes
  it 0 at l̃_M = 0.2 (OpenSim's minimum normalized fibre length), 1 at l̃_M = 1 + ε0, negative
  below 0.2; 0 everywhere with ``ignore_passive_fiber_force``;
* force–velocity f_V = d1 ln(t + √(t² + 1)) + d4, t = d2 ṽ + d3 (an asinh), through (−1, 0)
  and (0, 1), defined for every ṽ (f_V < 0 below ṽ = −1, about 1.79 at ṽ = 1), and its exact
  inverse ṽ = (sinh((f − d4)/d1) − d3)/d2, defined for every f; neither depends on activation
  or on any property (``max_contraction_velocity`` only normalizes ṽ = v/(v_max l_opt));
* tendon force–length f_T = c1 e^(k_T (l̃_T − c2)) − c3, c1 = c3 = 0.2, c2 = 1, with
  k_T = ln((1 + c3)/c1)/(1 + ε_T − c2) from ε_T = ``tendon_strain_at_one_norm_force``, so
  f_T(1) = 0 and f_T(1 + ε_T) = 1; negative for l̃_T < 1 (towards −c3); its inverse
  l̃_T = ln((f + c3)/c1)/k_T + c2 is defined for f > −c3 (−∞ at f = −c3 and NaN below, as
  OpenSim's log gives).

``fiber_damping`` is not part of any curve: OpenSim adds a damping force
``fiber_damping`` · ṽ · F_max to the fibre force (default 0); it is kept in the parameters so
that a muscle's properties travel together and are checked together. In the MTU it is
:class:`~muscle_model.hill_mtu.MTUParameters`' ``fibre_damping``: in the fibre force and so
in the rigid tendon's force; OpenSim's explicit elastic-tendon dynamics (the default
``tendon_compliance_dynamics_mode``) invert f_V without it
(``DeGrooteFregly2016Muscle::calcFiberVelocityInfoHelper``), so the ``hill_mtu`` kind's
elastic DeGroote muscles carry β = 0 (test_muscle_damping.py).

OpenSim 4.6 defaults and admissible ranges (its ``extendFinalizeFromProperties``; an
out-of-range value is a ``ValueError`` here, as it is an exception there):
active_force_width_scale 1 (≥ 1), passive_fiber_strain_at_one_norm_force 0.6 (> 0),
tendon_strain_at_one_norm_force 0.049 (> 0), fiber_damping 0 (≥ 0),
ignore_passive_fiber_force false. Parameters may be scalars or arrays broadcasting against
the curves' arguments (one value per muscle).

Every function is numpy-vectorized and written in the order of OpenSim's operations, so values
agree with OpenSim's to rounding (test_degroote_curves.py: ≤ 1e-12 relative).

Used by :mod:`muscle_model.hill_mtu` (curve set ``degroote2016``): its explicit fibre velocity
off equilibrium, its static equilibrium and its rigid tendon are OpenSim's (tests, to 1e-12),
within these differences of the project's MTU, not of the curves: hill_mtu's state is the
fibre length (OpenSim's: the normalized tendon force, bounded to [0, 5]), so a slack tendon
gives a slightly negative f_T here; P 2.9 floors f_L at 0.1 and P 2.10 clamps l_M at
0.5 l_opt (OpenSim neither); the muscle's own activation dynamics (tanh-smoothed, 15/60 ms)
are not the project's.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

# Active force–length: (b1, b2, b3, b4) of the three Gaussian-like terms (OpenSim 4.6).
_B = ((0.8150671134243542, 1.055033428970575, 0.162384573599574, 0.063303448465465),
      (0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188),
      (0.1, 1.0, 0.353553390593274, 0.0))
K_PE = 4.0                      # passive exponential shape factor
MIN_NORM_FIBER_LENGTH = 0.2     # OpenSim's getMinNormalizedFiberLength(): f_PE = 0 there
MAX_NORM_FIBER_LENGTH = 1.8     # OpenSim's getMaxNormalizedFiberLength()
C1, C2, C3 = 0.2, 1.0, 0.2      # tendon curve
D1, D2, D3, D4 = -0.3211346127989808, -8.149, -0.374, 0.8825327733249912   # force–velocity


@dataclass(frozen=True, eq=False)
class DeGrooteFregly2016Parameters:
    """The curve properties of a ``DeGrooteFregly2016Muscle`` (.osim property names, OpenSim
    4.6 defaults). Scalars or arrays (one per muscle); checked as OpenSim checks them."""

    active_force_width_scale: float = 1.0
    passive_fiber_strain_at_one_norm_force: float = 0.6
    tendon_strain_at_one_norm_force: float = 0.049
    fiber_damping: float = 0.0
    ignore_passive_fiber_force: bool = False

    def __post_init__(self):
        for name, ok, rule in (("active_force_width_scale", lambda v: v >= 1.0, ">= 1"),
                               ("passive_fiber_strain_at_one_norm_force", lambda v: v > 0.0, "> 0"),
                               ("tendon_strain_at_one_norm_force", lambda v: v > 0.0, "> 0"),
                               ("fiber_damping", lambda v: v >= 0.0, ">= 0")):
            value = getattr(self, name)
            if np.ndim(value):                      # one value per muscle
                value = np.asarray(value, dtype=float)
                value.setflags(write=False)
                object.__setattr__(self, name, value)
            v = np.atleast_1d(np.asarray(value, dtype=float))
            bad = ~(np.isfinite(v) & ok(v))
            if np.any(bad):
                raise ValueError(f"DeGrooteFregly2016Muscle property {name} must be finite and "
                                 f"{rule} (OpenSim 4.6 refuses it otherwise), got "
                                 f"{v[bad][0]:g}")
        if not isinstance(self.ignore_passive_fiber_force, (bool, np.bool_)):
            raise ValueError("DeGrooteFregly2016Muscle property ignore_passive_fiber_force must "
                             f"be true or false, got {self.ignore_passive_fiber_force!r}")

    @property
    def tendon_stiffness_kT(self) -> np.ndarray | float:
        """k_T = ln((1 + c3)/c1)/(1 + ε_T − c2) (OpenSim's m_kT; 36.57 at ε_T = 0.049)."""
        return np.log((1.0 + C3) / C1) / (1.0 + self.tendon_strain_at_one_norm_force - C2)

    def non_default(self) -> dict:
        """The properties that differ from OpenSim's defaults (name → value)."""
        return {f.name: getattr(self, f.name) for f in fields(self)
                if not np.all(np.asarray(getattr(self, f.name)) == f.default)}


DEFAULT = DeGrooteFregly2016Parameters()


def _arg(x) -> np.ndarray:
    return np.asarray(x, dtype=float)


def _gaussian_like(x, b1, b2, b3, b4):
    return b1 * np.exp(-0.5 * (x - b2) ** 2 / (b3 + b4 * x) ** 2)


def _gaussian_like_derivative(x, b1, b2, b3, b4):
    return (b1 * np.exp(-(b2 - x) ** 2 / (2.0 * (b3 + b4 * x) ** 2)) * (b2 - x)
            * (b3 + b2 * b4)) / (b3 + b4 * x) ** 3


def _width_scaled(l_norm, p):
    return (_arg(l_norm) - 1.0) / p.active_force_width_scale + 1.0


def active_force_length(l_norm, p: DeGrooteFregly2016Parameters = DEFAULT) -> np.ndarray:
    """f_L(l̃_M): the three Gaussian-like terms at x = (l̃_M − 1)/s + 1 (OpenSim's
    ``calcActiveForceLengthMultiplier``); f_L(1) = 1, > 0 everywhere."""
    x = _width_scaled(l_norm, p)
    return _gaussian_like(x, *_B[0]) + _gaussian_like(x, *_B[1]) + _gaussian_like(x, *_B[2])


def active_force_length_derivative(l_norm, p: DeGrooteFregly2016Parameters = DEFAULT
                                   ) -> np.ndarray:
    """df_L/dl̃_M (OpenSim's ``calcActiveForceLengthMultiplierDerivative``): 1/s times the
    terms' derivative b1 e^(…) (b2 − x)(b3 + b2 b4)/(b3 + b4 x)³ at x."""
    x = _width_scaled(l_norm, p)
    return (1.0 / p.active_force_width_scale) * (
        _gaussian_like_derivative(x, *_B[0]) + _gaussian_like_derivative(x, *_B[1])
        + _gaussian_like_derivative(x, *_B[2]))


def _passive_offset(e0):
    return np.exp(K_PE * (MIN_NORM_FIBER_LENGTH - 1.0) / e0)


def passive_force_length(l_norm, p: DeGrooteFregly2016Parameters = DEFAULT) -> np.ndarray:
    """f_PE(l̃_M) = (e^(k_PE (l̃_M − 1)/ε0) − o)/(e^(k_PE) − o) (OpenSim's
    ``calcPassiveForceMultiplier``); 0 with ``ignore_passive_fiber_force``."""
    l = _arg(l_norm)
    e0 = p.passive_fiber_strain_at_one_norm_force
    offset = _passive_offset(e0)
    f = (np.exp(K_PE * (l - 1.0) / e0) - offset) / (np.exp(K_PE) - offset)
    return np.zeros_like(f) if p.ignore_passive_fiber_force else f


def passive_force_length_derivative(l_norm, p: DeGrooteFregly2016Parameters = DEFAULT
                                    ) -> np.ndarray:
    """df_PE/dl̃_M = k_PE e^(k_PE (l̃_M − 1)/ε0)/(ε0 (e^(k_PE) − o)) (OpenSim's
    ``calcPassiveForceMultiplierDerivative``)."""
    l = _arg(l_norm)
    e0 = p.passive_fiber_strain_at_one_norm_force
    d = (K_PE * np.exp((K_PE * (l - 1.0)) / e0)) / (e0 * (np.exp(K_PE) - _passive_offset(e0)))
    return np.zeros_like(d) if p.ignore_passive_fiber_force else d


def tendon_force_length(lt_norm, p: DeGrooteFregly2016Parameters = DEFAULT) -> np.ndarray:
    """f_T(l̃_T) = c1 e^(k_T (l̃_T − c2)) − c3 (OpenSim's ``calcTendonForceMultiplier``)."""
    return C1 * np.exp(p.tendon_stiffness_kT * (_arg(lt_norm) - C2)) - C3


def tendon_force_length_derivative(lt_norm, p: DeGrooteFregly2016Parameters = DEFAULT
                                   ) -> np.ndarray:
    """df_T/dl̃_T = c1 k_T e^(k_T (l̃_T − c2)) (OpenSim's
    ``calcTendonForceMultiplierDerivative``)."""
    k_t = p.tendon_stiffness_kT
    return C1 * k_t * np.exp(k_t * (_arg(lt_norm) - C2))


def tendon_force_length_inverse(ft, p: DeGrooteFregly2016Parameters = DEFAULT) -> np.ndarray:
    """l̃_T(f_T) = ln((f_T + c3)/c1)/k_T + c2 (OpenSim's ``calcTendonForceLengthInverseCurve``);
    −∞ at f_T = −c3 = −0.2 and NaN below, where the tendon curve has no value."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.log((1.0 / C1) * (_arg(ft) + C3)) / p.tendon_stiffness_kT + C2


def tendon_force_length_inverse_derivative(ft, p: DeGrooteFregly2016Parameters = DEFAULT
                                           ) -> np.ndarray:
    """dl̃_T/df_T = 1/(k_T (f_T + c3)) = 1/f_T'(l̃_T(f_T)) (OpenSim's
    ``calcTendonForceLengthInverseCurveDerivative(1, l̃_T)`` is 1/f_T'(l̃_T)); +∞ at
    f_T = −c3 and NaN below."""
    f = _arg(ft)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(f >= -C3, 1.0 / (p.tendon_stiffness_kT * (f + C3)), np.nan)


def force_velocity(v_norm, activation=None) -> np.ndarray:
    """f_V(ṽ) = d1 ln(t + √(t² + 1)) + d4, t = d2 ṽ + d3 (OpenSim's
    ``calcForceVelocityMultiplier``); independent of activation."""
    t = D2 * _arg(v_norm) + D3
    return D1 * np.log(t + np.sqrt(t * t + 1.0)) + D4


def force_velocity_derivative(v_norm, activation=None) -> np.ndarray:
    """df_V/dṽ = d1 d2/√(t² + 1) (> 0; OpenSim has no public function for it)."""
    t = D2 * _arg(v_norm) + D3
    return D1 * D2 / np.sqrt(t * t + 1.0)


def force_velocity_inverse(fv, activation=None) -> np.ndarray:
    """ṽ(f_V) = (sinh((f_V − d4)/d1) − d3)/d2 (OpenSim's ``calcForceVelocityInverseCurve``),
    the exact inverse of :func:`force_velocity`; independent of activation."""
    return (np.sinh(1.0 / D1 * (_arg(fv) - D4)) - D3) / D2


def force_velocity_inverse_derivative(fv, activation=None) -> np.ndarray:
    """dṽ/df_V = cosh((f_V − d4)/d1)/(d1 d2) = 1/f_V'(ṽ(f_V))."""
    return np.cosh(1.0 / D1 * (_arg(fv) - D4)) / (D1 * D2)


def force_velocity_with_derivative(v_norm, activation=None) -> tuple[np.ndarray, np.ndarray]:
    """(f_V, df_V/dṽ) sharing t = d2 ṽ + d3 and √(t² + 1)."""
    t = D2 * _arg(v_norm) + D3
    root = np.sqrt(t * t + 1.0)
    return D1 * np.log(t + root) + D4, D1 * D2 / root


def mtu_curves_with_derivatives(l_norm, v_norm, activation, lt_norm,
                                p: DeGrooteFregly2016Parameters = DEFAULT
                                ) -> tuple[np.ndarray, ...]:
    """(f_L, f_L', f_PE, f_PE', f_V, f_V', f_T, f_T') at (l̃_M, ṽ, l̃_T)."""
    return (active_force_length(l_norm, p), active_force_length_derivative(l_norm, p),
            passive_force_length(l_norm, p), passive_force_length_derivative(l_norm, p),
            *force_velocity_with_derivative(v_norm),
            tendon_force_length(lt_norm, p), tendon_force_length_derivative(lt_norm, p))
