"""Thelen 2003 muscle curves in closed form, as OpenSim 4.6's ``Thelen2003Muscle`` computes them.

P ch. 2 (P 2.5-2.9) asks for "OpenSim-compatible Thelen 2003 curves (closed form)". The
formulas are those of Thelen (2003, J. Biomech. Eng. 125, eqs 1-7) with OpenSim's additions:
the exact toe constants of the tendon curve and the linear extrapolation of the
force-velocity relation beyond ``fv_linear_extrap_threshold``·Flen (and below fv = 0).
Normalization as in :mod:`muscle_model.millard2012_curves` (ṽ in units of v_max, > 0
lengthening).

OpenSim 4.6 defaults (``ThelenCurveParameters``): FmaxTendonStrain 0.04 (OpenSim < 4.0 and
Thelen's paper: 0.033), FmaxMuscleStrain 0.6, KshapeActive 0.45, KshapePassive 5, Af 0.25,
Flen 1.4 (OpenSim < 4.0: 1.8), fv_linear_extrap_threshold 0.95.

Thelen's force-velocity relation depends on activation (the factor 0.25 + 0.75 a), so both
f-v functions take ``activation``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_K_TOE = 3.0
_F_TOE = 0.33


@dataclass(frozen=True)
class ThelenCurveParameters:
    """Shape parameters of the Thelen 2003 curves (OpenSim property names)."""

    FmaxTendonStrain: float = 0.04
    FmaxMuscleStrain: float = 0.6
    KshapeActive: float = 0.45
    KshapePassive: float = 5.0
    Af: float = 0.25
    Flen: float = 1.4
    fv_linear_extrap_threshold: float = 0.95


DEFAULT = ThelenCurveParameters()


def active_force_length(l_norm: np.ndarray, p: ThelenCurveParameters = DEFAULT) -> np.ndarray:
    """f_L = exp(−(l̃ − 1)²/γ), γ = KshapeActive (Thelen eq. 2)."""
    x = np.asarray(l_norm, dtype=float) - 1.0
    return np.exp(-x * x / p.KshapeActive)


def active_force_length_derivative(l_norm: np.ndarray, p: ThelenCurveParameters = DEFAULT) -> np.ndarray:
    """df_L/dl̃ = −2 (l̃ − 1)/γ · f_L."""
    x = np.asarray(l_norm, dtype=float) - 1.0
    return -2.0 * x / p.KshapeActive * np.exp(-x * x / p.KshapeActive)


def passive_force_length(l_norm: np.ndarray, p: ThelenCurveParameters = DEFAULT) -> np.ndarray:
    """f_PE = (exp(k (l̃ − 1)/ε0) − 1)/(exp(k) − 1) for l̃ > 1, else 0 (Thelen eq. 3)."""
    x = np.asarray(l_norm, dtype=float) - 1.0
    k, e0 = p.KshapePassive, p.FmaxMuscleStrain
    return np.where(x > 0.0, np.expm1(k * np.maximum(x, 0.0) / e0) / np.expm1(k), 0.0)


def passive_force_length_derivative(l_norm: np.ndarray, p: ThelenCurveParameters = DEFAULT) -> np.ndarray:
    """df_PE/dl̃ = k/ε0 · exp(k (l̃ − 1)/ε0)/(exp(k) − 1) for l̃ > 1, else 0."""
    x = np.asarray(l_norm, dtype=float) - 1.0
    k, e0 = p.KshapePassive, p.FmaxMuscleStrain
    return np.where(x > 0.0, k / e0 * np.exp(k * np.maximum(x, 0.0) / e0) / np.expm1(k), 0.0)


def _tendon_constants(p: ThelenCurveParameters) -> tuple[float, float]:
    """(ε_toe, k_lin): the exact values behind Thelen's rounded ε_toe = 0.609 ε0, k_lin = 1.712/ε0."""
    e0, e3 = p.FmaxTendonStrain, np.exp(3.0)
    e_toe = 99.0 * e0 * e3 / (166.0 * e3 - 67.0)
    k_lin = 0.67 / (e0 - e_toe)
    return e_toe, k_lin


def tendon_force_length(lt_norm: np.ndarray, p: ThelenCurveParameters = DEFAULT) -> np.ndarray:
    """f_T: 0 at ε ≤ 0, F_toe (e^(3ε/ε_toe) − 1)/(e³ − 1) on the toe, F_toe + k_lin (ε − ε_toe) above (Thelen eq. 4)."""
    eps = np.asarray(lt_norm, dtype=float) - 1.0
    e_toe, k_lin = _tendon_constants(p)
    toe = _F_TOE / np.expm1(_K_TOE) * np.expm1(_K_TOE * np.clip(eps, 0.0, e_toe) / e_toe)
    return np.where(eps > e_toe, k_lin * (eps - e_toe) + _F_TOE, np.where(eps > 0.0, toe, 0.0))


def tendon_force_length_derivative(lt_norm: np.ndarray, p: ThelenCurveParameters = DEFAULT) -> np.ndarray:
    """df_T/dl̃_T."""
    eps = np.asarray(lt_norm, dtype=float) - 1.0
    e_toe, k_lin = _tendon_constants(p)
    toe = _F_TOE / np.expm1(_K_TOE) * (_K_TOE / e_toe) * np.exp(
        _K_TOE * np.clip(eps, 0.0, e_toe) / e_toe)
    return np.where(eps > e_toe, k_lin, np.where(eps > 0.0, toe, 0.0))


def _fv_pieces(activation, p):
    c = 0.25 + 0.75 * np.asarray(activation, dtype=float)
    af, flen = p.Af, p.Flen
    kk = 2.0 + 2.0 / af
    f0 = p.fv_linear_extrap_threshold * flen            # start of the eccentric extrapolation
    v_f0 = c * (f0 - 1.0) * (flen - 1.0) / (kk * (flen - f0))
    dv_f0 = c * (flen - 1.0) ** 2 / (kk * (flen - f0) ** 2)
    dv_0 = c * (1.0 + 1.0 / af)                         # slope at fv = 0
    return c, af, flen, kk, f0, v_f0, dv_f0, dv_0


def force_velocity_inverse(fv: np.ndarray, activation: np.ndarray,
                           p: ThelenCurveParameters = DEFAULT) -> np.ndarray:
    """ṽ(f_V, a): Thelen eqs 6-7 (OpenSim ``calcdlceN``), linear beyond its validity range.

    Concentric (0 < f ≤ 1): ṽ = c (f − 1)/(1 + f/A_f); eccentric (1 < f < 0.95 Flen):
    ṽ = c (f − 1)(Flen − 1)/((2 + 2/A_f)(Flen − f)); c = 0.25 + 0.75 a. Independent of f_L
    (OpenSim's a f_L factor cancels).
    """
    f = np.asarray(fv, dtype=float)
    c, af, flen, kk, f0, v_f0, dv_f0, dv_0 = _fv_pieces(activation, p)
    f_conc = np.clip(f, 0.0, 1.0)
    f_ecc = np.clip(f, 1.0, f0)
    conc = c * (f_conc - 1.0) / (1.0 + f_conc / af)
    ecc = c * (f_ecc - 1.0) * (flen - 1.0) / (kk * (flen - f_ecc))
    v = np.where(f <= 1.0, conc, ecc)
    v = np.where(f <= 0.0, -c + dv_0 * f, v)
    return np.where(f >= f0, v_f0 + dv_f0 * (f - f0), v)


def force_velocity_inverse_derivative(fv: np.ndarray, activation: np.ndarray,
                                      p: ThelenCurveParameters = DEFAULT) -> np.ndarray:
    """dṽ/df_V (OpenSim ``calcDdlceDaFalFv`` · a f_L); not continuous at f = 1 (Thelen's curve is C⁰ there)."""
    f = np.asarray(fv, dtype=float)
    c, af, flen, kk, f0, v_f0, dv_f0, dv_0 = _fv_pieces(activation, p)
    f_conc = np.clip(f, 0.0, 1.0)
    f_ecc = np.clip(f, 1.0, f0)
    d = np.where(f <= 1.0, c * (1.0 + 1.0 / af) / (1.0 + f_conc / af) ** 2,
                 c * (flen - 1.0) ** 2 / (kk * (flen - f_ecc) ** 2))
    d = np.where(f <= 0.0, dv_0, d)
    return np.where(f >= f0, dv_f0, d)


def force_velocity(v_norm: np.ndarray, activation: np.ndarray,
                   p: ThelenCurveParameters = DEFAULT) -> np.ndarray:
    """f_V(ṽ, a), the closed-form inverse of :func:`force_velocity_inverse`, clamped at 0.

    OpenSim obtains it by Newton iteration (``calcfvInv``) and returns max(0, f); solving
    the two rational branches for f gives the same values exactly:
    concentric (−c < ṽ ≤ 0): f = A_f (c + ṽ)/(A_f c − ṽ); eccentric (0 < ṽ < ṽ(0.95 Flen)):
    f = (ṽ K Flen + c (Flen − 1))/(c (Flen − 1) + ṽ K), K = 2 + 2/A_f; linear above.
    """
    v = np.asarray(v_norm, dtype=float)
    c, af, flen, kk, f0, v_f0, dv_f0, dv_0 = _fv_pieces(activation, p)
    v_conc = np.clip(v, -c, 0.0)
    v_ecc = np.clip(v, 0.0, v_f0)
    conc = af * (c + v_conc) / (af * c - v_conc)
    ecc = (v_ecc * kk * flen + c * (flen - 1.0)) / (c * (flen - 1.0) + v_ecc * kk)
    f = np.where(v <= 0.0, conc, ecc)
    f = np.where(v >= v_f0, f0 + (v - v_f0) / dv_f0, f)
    return np.where(v <= -c, 0.0, f)


def force_velocity_derivative(v_norm: np.ndarray, activation: np.ndarray,
                              p: ThelenCurveParameters = DEFAULT) -> np.ndarray:
    """df_V/dṽ = 1/(dṽ/df) at f_V(ṽ); 0 where f_V is clamped at 0 (ṽ ≤ −c)."""
    v = np.asarray(v_norm, dtype=float)
    c = 0.25 + 0.75 * np.asarray(activation, dtype=float)
    d = 1.0 / force_velocity_inverse_derivative(force_velocity(v, activation, p), activation, p)
    return np.where(v <= -c, 0.0, d)


def force_velocity_with_derivative(v_norm: np.ndarray, activation: np.ndarray,
                                   p: ThelenCurveParameters = DEFAULT
                                   ) -> tuple[np.ndarray, np.ndarray]:
    """(f_V, df_V/dṽ) of :func:`force_velocity` in one pass, the derivative of its branches in
    closed form: concentric d/dṽ [A_f (c + ṽ)/(A_f c − ṽ)] = A_f c (A_f + 1)/(A_f c − ṽ)²;
    eccentric d/dṽ [(ṽ K Flen + c (Flen − 1))/(c (Flen − 1) + ṽ K)]
    = K c (Flen − 1)²/(c (Flen − 1) + ṽ K)²; 1/(dṽ/df at 0.95 Flen) on the linear
    extrapolation; 0 where f_V is clamped (ṽ ≤ −c). Equals :func:`force_velocity_derivative`
    (1/(dṽ/df) at f_V(ṽ)) to rounding."""
    v = np.asarray(v_norm, dtype=float)
    c, af, flen, kk, f0, v_f0, dv_f0, dv_0 = _fv_pieces(activation, p)
    v_conc = np.clip(v, -c, 0.0)
    v_ecc = np.clip(v, 0.0, v_f0)
    den_conc = af * c - v_conc
    den_ecc = c * (flen - 1.0) + v_ecc * kk
    f = np.where(v <= 0.0, af * (c + v_conc) / den_conc,
                 (v_ecc * kk * flen + c * (flen - 1.0)) / den_ecc)
    d = np.where(v <= 0.0, af * c * (af + 1.0) / den_conc ** 2,
                 kk * c * (flen - 1.0) ** 2 / den_ecc ** 2)
    beyond = v >= v_f0
    f = np.where(beyond, f0 + (v - v_f0) / dv_f0, f)
    d = np.where(beyond, 1.0 / dv_f0, d)
    clamped = v <= -c
    return np.where(clamped, 0.0, f), np.where(clamped, 0.0, d)
