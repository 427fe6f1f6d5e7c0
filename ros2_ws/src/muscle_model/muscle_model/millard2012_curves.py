"""Millard 2012 equilibrium-muscle curves with OpenSim 4.6's defaults (P ch. 2, P 2.5-2.9).

Each curve is built from its handful of parameters exactly as OpenSim's
``SmoothSegmentedFunctionFactory`` does (corner points → :mod:`muscle_model.quintic_bezier`)
and can be evaluated on its own, like OpenSim's ``ActiveForceLengthCurve``,
``FiberForceLengthCurve``, ``TendonForceLengthCurve``, ``ForceVelocityCurve`` and
``ForceVelocityInverseCurve``. All lengths are normalized (fibre by l_opt, tendon by l_s),
velocities by v_max (ṽ ∈ [−1, 1], > 0 lengthening), forces by F_max.

The module-level functions (``active_force_length``, ``..._derivative``, …) evaluate the
default curves; the ``*_curve`` builders take other parameters and :func:`curves` builds
all of them from a muscle's .osim curve properties (``Curve/property``, e.g. the TSM's
``ActiveForceLengthCurve/minimum_value`` 0), once per distinct set. The MTU (curve set
``millard2012``) inverts f-v with ``muscle_force_velocity_inverse``, the curve OpenSim's
Millard2012EquilibriumMuscle builds for itself (end slopes 0.125/0.075), not with a default
``ForceVelocityInverseCurve`` (end slopes 0.1/0.1).

A muscle of ``fiber_damping`` ≥ 0.001 (OpenSim's default 0.1) uses OpenSim's damped model,
whose curves differ from the file's: :func:`damped_model_properties` (f_L's floor and the f-v
slopes at ±v_max capped at 0), applied by
:func:`muscle_model.curve_sets.curve_set_with_properties` with the muscle's damping.
"""
from __future__ import annotations

from functools import lru_cache
from typing import Mapping

import numpy as np

from arm_dynamics.osim import CURVE_PROPERTY_DEFAULTS
from muscle_model.quintic_bezier import (SegmentedQuinticBezierCurve, corner_control_points,
                                         scale_curviness, values_and_derivatives)


def active_force_length_curve(min_active_norm_fiber_length: float = 0.4441,
                              transition_norm_fiber_length: float = 0.73,
                              max_active_norm_fiber_length: float = 1.8123,
                              shallow_ascending_slope: float = 0.8616,
                              minimum_value: float = 0.1) -> SegmentedQuinticBezierCurve:
    """f_L(l̃_M) of P 2.5: OpenSim's ``ActiveForceLengthCurve`` (five corners, curviness 1).

    Ascending limb from x0 = 0.4441 to the shallow plateau start x1 = 0.73, peak 1 at
    l̃ = 1, descending limb to x3 = 1.8123; the value never drops below ``minimum_value``
    (0.1: OpenSim's default, which is also the P 2.9 floor f_L ≥ 0.1).
    """
    x0, x1, x2, x3 = (min_active_norm_fiber_length, transition_norm_fiber_length, 1.0,
                      max_active_norm_fiber_length)
    ylow, dydx = minimum_value, shallow_ascending_slope
    c = scale_curviness(1.0)
    x_delta = 0.05 * x2                      # half-width of the plateau shoulder
    xs = x2 - x_delta
    y0, dydx0 = 0.0, 0.0
    y1 = 1.0 - dydx * (xs - x1)
    dydx01 = 1.25 * (y1 - y0) / (x1 - x0)
    x01, y01 = x0 + 0.5 * (x1 - x0), y0 + 0.5 * (y1 - y0)
    x1s, y1s, dydx1s = x1 + 0.5 * (xs - x1), y1 + 0.5 * (1.0 - y1), dydx
    y2, dydx2 = 1.0, 0.0
    y3, dydx3 = 0.0, 0.0
    x23 = (x2 + x_delta) + 0.5 * (x3 - (x2 + x_delta))
    y23 = y2 + 0.5 * (y3 - y2)
    dydx23 = (y3 - y2) / ((x3 - x_delta) - (x2 + x_delta))
    corners = [corner_control_points(x0, ylow, dydx0, x01, y01, dydx01, c),
               corner_control_points(x01, y01, dydx01, x1s, y1s, dydx1s, c),
               corner_control_points(x1s, y1s, dydx1s, x2, y2, dydx2, c),
               corner_control_points(x2, y2, dydx2, x23, y23, dydx23, c),
               corner_control_points(x23, y23, dydx23, x3, ylow, dydx3, c)]
    return SegmentedQuinticBezierCurve.from_corners(corners, ylow, ylow, 0.0, 0.0,
                                                    "active_force_length")


def fiber_force_length_curve(strain_at_zero_force: float = 0.0,
                             strain_at_one_norm_force: float = 0.7,
                             stiffness_at_low_force: float | None = None,
                             stiffness_at_one_norm_force: float | None = None,
                             curviness: float | None = None) -> SegmentedQuinticBezierCurve:
    """f_PE(l̃_M) of P 2.5: OpenSim's ``FiberForceLengthCurve`` (two corners).

    Zero up to 1 + e0, one at 1 + e1, linear beyond with slope k_iso. OpenSim's defaults when
    the optional properties are empty: k_low = 0.2, k_iso = 2/(e1 − e0), curviness 0.75.
    """
    e0, e1 = strain_at_zero_force, strain_at_one_norm_force
    k_low = 0.2 if stiffness_at_low_force is None else stiffness_at_low_force
    k_iso = 2.0 / (e1 - e0) if stiffness_at_one_norm_force is None else stiffness_at_one_norm_force
    c = scale_curviness(0.75 if curviness is None else curviness)
    x_zero, x_iso = 1.0 + e0, 1.0 + e1
    delta_x = min(0.1 * (1.0 / k_iso), 0.1 * (x_iso - x_zero))
    x_low = x_zero + delta_x
    x_foot = x_zero + 0.5 * (x_low - x_zero)
    y_low = k_low * (x_low - x_foot)
    corners = [corner_control_points(x_zero, 0.0, 0.0, x_low, y_low, k_low, c),
               corner_control_points(x_low, y_low, k_low, x_iso, 1.0, k_iso, c)]
    return SegmentedQuinticBezierCurve.from_corners(corners, 0.0, 1.0, 0.0, k_iso,
                                                    "fiber_force_length")


def tendon_force_length_curve(strain_at_one_norm_force: float = 0.049,
                              stiffness_at_one_norm_force: float | None = None,
                              norm_force_at_toe_end: float | None = None,
                              curviness: float | None = None) -> SegmentedQuinticBezierCurve:
    """f_T(l̃_T) of P 2.6: OpenSim's ``TendonForceLengthCurve`` (toe of two corners + line).

    Zero up to slack (l̃_T = 1), force 1 at strain e_iso = 0.049, linear above the toe end
    (force 2/3); OpenSim's defaults: k_iso = 1.375/e_iso, toe force 2/3, curviness 0.5.
    """
    e_iso = strain_at_one_norm_force
    k_iso = 1.375 / e_iso if stiffness_at_one_norm_force is None else stiffness_at_one_norm_force
    f_toe = 2.0 / 3.0 if norm_force_at_toe_end is None else norm_force_at_toe_end
    c = scale_curviness(0.5 if curviness is None else curviness)
    x0, x_iso = 1.0, 1.0 + e_iso
    x_toe = (f_toe - 1.0) / k_iso + x_iso
    x_foot = 1.0 + (x_toe - 1.0) / 10.0
    y_toe_mid = 0.5 * f_toe
    x_toe_mid = (y_toe_mid - 1.0) / k_iso + x_iso
    dydx_toe_mid = y_toe_mid / (x_toe_mid - x_foot)
    x_toe_ctrl = x_foot + 0.5 * (x_toe_mid - x_foot)
    y_toe_ctrl = dydx_toe_mid * (x_toe_ctrl - x_foot)
    corners = [corner_control_points(x0, 0.0, 0.0, x_toe_ctrl, y_toe_ctrl, dydx_toe_mid, c),
               corner_control_points(x_toe_ctrl, y_toe_ctrl, dydx_toe_mid, x_toe, f_toe, k_iso, c)]
    return SegmentedQuinticBezierCurve.from_corners(corners, 0.0, f_toe, 0.0, k_iso,
                                                    "tendon_force_length")


def _force_velocity_corners(concentric_slope_at_vmax, concentric_slope_near_vmax,
                            isometric_slope, eccentric_slope_at_vmax, eccentric_slope_near_vmax,
                            max_eccentric_velocity_force_multiplier, concentric_curviness,
                            eccentric_curviness):
    cc, ce = scale_curviness(concentric_curviness), scale_curviness(eccentric_curviness)
    dc, dnc, diso = concentric_slope_at_vmax, concentric_slope_near_vmax, isometric_slope
    de, dne, fmax_e = eccentric_slope_at_vmax, eccentric_slope_near_vmax, \
        max_eccentric_velocity_force_multiplier
    xc, yc = -1.0, 0.0
    xnc = -0.9
    ync = yc + 0.5 * dnc * (xnc - xc) + 0.5 * dc * (xnc - xc)
    xe, ye = 1.0, fmax_e
    xne = 0.9
    yne = ye + 0.5 * dne * (xne - xe) + 0.5 * de * (xne - xe)
    return [corner_control_points(xc, yc, dc, xnc, ync, dnc, cc),
            corner_control_points(xnc, ync, dnc, 0.0, 1.0, diso, cc),
            corner_control_points(0.0, 1.0, diso, xne, yne, dne, ce),
            corner_control_points(xne, yne, dne, xe, ye, de, ce)]


def force_velocity_curve(concentric_slope_at_vmax: float = 0.0,
                         concentric_slope_near_vmax: float = 0.25,
                         isometric_slope: float = 5.0,
                         eccentric_slope_at_vmax: float = 0.0,
                         eccentric_slope_near_vmax: float = 0.15,
                         max_eccentric_velocity_force_multiplier: float = 1.4,
                         concentric_curviness: float = 0.6,
                         eccentric_curviness: float = 0.9) -> SegmentedQuinticBezierCurve:
    """f_V(ṽ) of P 2.5: OpenSim's ``ForceVelocityCurve`` (four corners on ṽ ∈ [−1, 1])."""
    corners = _force_velocity_corners(
        concentric_slope_at_vmax, concentric_slope_near_vmax, isometric_slope,
        eccentric_slope_at_vmax, eccentric_slope_near_vmax,
        max_eccentric_velocity_force_multiplier, concentric_curviness, eccentric_curviness)
    return SegmentedQuinticBezierCurve.from_corners(
        corners, 0.0, max_eccentric_velocity_force_multiplier, concentric_slope_at_vmax,
        eccentric_slope_at_vmax, "force_velocity")


def force_velocity_inverse_curve(concentric_slope_at_vmax: float = 0.1,
                                 concentric_slope_near_vmax: float = 0.25,
                                 isometric_slope: float = 5.0,
                                 eccentric_slope_at_vmax: float = 0.1,
                                 eccentric_slope_near_vmax: float = 0.15,
                                 max_eccentric_velocity_force_multiplier: float = 1.4,
                                 concentric_curviness: float = 0.6,
                                 eccentric_curviness: float = 0.9) -> SegmentedQuinticBezierCurve:
    """ṽ(f_V), the inverse used by P 2.9: OpenSim's ``ForceVelocityInverseCurve``.

    The same corners as the force-velocity curve with the axes swapped; OpenSim's defaults
    differ from the forward curve's in the end slopes (0.1, not 0), so that the inverse is
    finite everywhere (slopes 1/0.1 = 10 outside f ∈ [0, 1.4]).
    """
    corners = _force_velocity_corners(
        concentric_slope_at_vmax, concentric_slope_near_vmax, isometric_slope,
        eccentric_slope_at_vmax, eccentric_slope_near_vmax,
        max_eccentric_velocity_force_multiplier, concentric_curviness, eccentric_curviness)
    forward = SegmentedQuinticBezierCurve.from_corners(
        corners, 0.0, max_eccentric_velocity_force_multiplier, concentric_slope_at_vmax,
        eccentric_slope_at_vmax, "force_velocity")
    return forward.inverted("force_velocity_inverse")


def muscle_force_velocity_inverse_curve(concentric_slope_near_vmax: float = 0.25,
                                        isometric_slope: float = 5.0,
                                        eccentric_slope_near_vmax: float = 0.15,
                                        max_eccentric_velocity_force_multiplier: float = 1.4,
                                        concentric_curviness: float = 0.6,
                                        eccentric_curviness: float = 0.9,
                                        ) -> SegmentedQuinticBezierCurve:
    """The inverse f-v curve ``Millard2012EquilibriumMuscle`` builds from its f-v curve.

    OpenSim 4.6's muscle does not use a default ``ForceVelocityInverseCurve``: it builds one
    from its ``ForceVelocityCurve``'s properties with the end slopes set to half the
    near-v_max slopes (0.125 concentric, 0.075 eccentric), checked against the undamped
    muscle's fibre velocity in the test data. This is the curve P 2.9 uses here.
    """
    return force_velocity_inverse_curve(
        0.5 * concentric_slope_near_vmax, concentric_slope_near_vmax, isometric_slope,
        0.5 * eccentric_slope_near_vmax, eccentric_slope_near_vmax,
        max_eccentric_velocity_force_multiplier, concentric_curviness, eccentric_curviness)


@lru_cache(maxsize=None)
def default_curves() -> dict[str, SegmentedQuinticBezierCurve]:
    """OpenSim 4.6's default Millard curves (and the muscle's own inverse f-v), built once."""
    return {"active_force_length": active_force_length_curve(),
            "fiber_force_length": fiber_force_length_curve(),
            "tendon_force_length": tendon_force_length_curve(),
            "force_velocity": force_velocity_curve(),
            "force_velocity_inverse": force_velocity_inverse_curve(),
            "muscle_force_velocity_inverse": muscle_force_velocity_inverse_curve()}


#: The properties of OpenSim's four Millard curve objects, as ``Curve/property`` (the .osim
#: element path inside the muscle), with OpenSim 4.6's defaults; None: an optional property
#: empty by default, which OpenSim then fits (the ``*_curve`` builders' None).
PROPERTY_DEFAULTS: dict[str, float | None] = dict(
    CURVE_PROPERTY_DEFAULTS["Millard2012EquilibriumMuscle"])     # the reader's table, one copy


def property_key(properties: Mapping[str, float | None] | None) -> tuple:
    """The non-default properties of ``properties`` as a sorted tuple of (name, value): the
    key under which identical curves are shared (() for OpenSim's defaults). A ValueError
    names an unknown property."""
    unknown = sorted(set(properties or {}) - set(PROPERTY_DEFAULTS))
    if unknown:
        raise ValueError(f"unknown Millard curve properties {unknown}; known: "
                         f"{sorted(PROPERTY_DEFAULTS)}")
    return tuple(sorted((k, None if v is None else float(v))
                        for k, v in (properties or {}).items() if v != PROPERTY_DEFAULTS[k]))


#: OpenSim's ``MIN_NONZERO_DAMPING_COEFFICIENT`` (Millard2012EquilibriumMuscle.cpp): a
#: ``fiber_damping`` below it is set to 0 and the muscle uses its undamped model.
MIN_NONZERO_DAMPING_COEFFICIENT = 0.001

#: The curve properties OpenSim 4.6's damped model (and its rigid tendon) caps at 0
#: (``Millard2012EquilibriumMuscle::extendFinalizeFromProperties``, "Parameter update for the
#: damped-model"): f_L's floor and the f-v slopes at ±v_max, each set to 0 where it is > 0.
DAMPED_MODEL_ZEROED = ("ActiveForceLengthCurve/minimum_value",
                       "ForceVelocityCurve/concentric_slope_at_vmax",
                       "ForceVelocityCurve/eccentric_slope_at_vmax")


def uses_fiber_damping(fiber_damping: float) -> bool:
    """Does a Millard2012EquilibriumMuscle of this ``fiber_damping`` (normalized, ≥ 0) use its
    damped model? OpenSim: β ≥ :data:`MIN_NONZERO_DAMPING_COEFFICIENT` (0.001); below, β is
    set to 0 and the undamped (classic Hill) model is used."""
    return float(fiber_damping) >= MIN_NONZERO_DAMPING_COEFFICIENT


def damped_model_properties(properties: Mapping[str, float | None] | None
                            ) -> dict[str, float | None]:
    """The curve properties (``Curve/property``, as :data:`PROPERTY_DEFAULTS`; absent: the
    default) a Millard2012EquilibriumMuscle's damped model uses, OpenSim 4.6's
    ``extendFinalizeFromProperties``: ``ActiveForceLengthCurve/minimum_value`` (default 0.1)
    and the ``ForceVelocityCurve`` slopes at ±v_max, where > 0, become 0 — the damping term
    β ṽ keeps the fibre velocity finite without them (Millard et al. 2013, eq. 8). The other
    properties are unchanged. So the default damped muscle (β = 0.1) has f_L → 0 at the ends
    of its active range, not 0.1 (test_muscle_damping.py, against OpenSim's curves in use).
    (OpenSim applies the same update with ``ignore_tendon_compliance``; its undamped elastic
    model raises f_L's floor to ≥ 0.1 and the f-v end slopes to ≥ half the near-v_max
    slopes instead.)"""
    out = dict(properties or {})
    for k in DAMPED_MODEL_ZEROED:
        value = out.get(k, PROPERTY_DEFAULTS[k])
        if value is not None and value > 0.0:
            out[k] = 0.0
    return out


@lru_cache(maxsize=None)
def _curves_of_key(key: tuple) -> dict[str, SegmentedQuinticBezierCurve]:
    if not key:
        return default_curves()
    p = {**PROPERTY_DEFAULTS, **dict(key)}

    def of(curve: str, *names: str) -> list:
        return [p[f"{curve}/{n}"] for n in names]

    fv = of("ForceVelocityCurve", "concentric_slope_at_vmax", "concentric_slope_near_vmax",
            "isometric_slope", "eccentric_slope_at_vmax", "eccentric_slope_near_vmax",
            "max_eccentric_velocity_force_multiplier", "concentric_curviness",
            "eccentric_curviness")
    return {"active_force_length": active_force_length_curve(*of(
                "ActiveForceLengthCurve", "min_norm_active_fiber_length",
                "transition_norm_fiber_length", "max_norm_active_fiber_length",
                "shallow_ascending_slope", "minimum_value")),
            "fiber_force_length": fiber_force_length_curve(*of(
                "FiberForceLengthCurve", "strain_at_zero_force", "strain_at_one_norm_force",
                "stiffness_at_low_force", "stiffness_at_one_norm_force", "curviness")),
            "tendon_force_length": tendon_force_length_curve(*of(
                "TendonForceLengthCurve", "strain_at_one_norm_force",
                "stiffness_at_one_norm_force", "norm_force_at_toe_end", "curviness")),
            "force_velocity": force_velocity_curve(*fv),
            "force_velocity_inverse": force_velocity_inverse_curve(
                0.1, fv[1], fv[2], 0.1, *fv[4:]),
            "muscle_force_velocity_inverse": muscle_force_velocity_inverse_curve(
                fv[1], fv[2], fv[4], fv[5], fv[6], fv[7])}


def curves(properties: Mapping[str, float | None] | None = None
           ) -> dict[str, SegmentedQuinticBezierCurve]:
    """The Millard curves of a muscle's curve properties (``Curve/property`` → value, as
    :data:`PROPERTY_DEFAULTS`; absent: OpenSim's default), built once per distinct set:
    :func:`default_curves` itself when none differs. Keys as :func:`default_curves`
    (``force_velocity_inverse``: a ``ForceVelocityInverseCurve`` with end slopes 0.1 on the
    muscle's f-v shape; ``muscle_force_velocity_inverse``: the one the muscle uses)."""
    return _curves_of_key(property_key(properties))


def mtu_curves_of(c: Mapping[str, SegmentedQuinticBezierCurve], l_norm: np.ndarray,
                  v_norm: np.ndarray, activation: np.ndarray | None, lt_norm: np.ndarray
                  ) -> tuple[np.ndarray, ...]:
    """:func:`mtu_curves_with_derivatives` of the curves ``c`` (a :func:`curves` dict)."""
    (f_l, df_l), (f_pe, df_pe), (f_v, df_v), (f_t, df_t) = values_and_derivatives(
        (c["active_force_length"], c["fiber_force_length"], c["force_velocity"],
         c["tendon_force_length"]), (l_norm, l_norm, v_norm, lt_norm))
    return f_l, df_l, f_pe, df_pe, f_v, df_v, f_t, df_t


def active_force_length(l_norm: np.ndarray) -> np.ndarray:
    """f_L(l̃_M) (P 2.5), default ``ActiveForceLengthCurve``."""
    return default_curves()["active_force_length"].value(l_norm)


def active_force_length_derivative(l_norm: np.ndarray) -> np.ndarray:
    """df_L/dl̃_M."""
    return default_curves()["active_force_length"].derivative(l_norm)


def passive_force_length(l_norm: np.ndarray) -> np.ndarray:
    """f_PE(l̃_M) (P 2.5), default ``FiberForceLengthCurve``."""
    return default_curves()["fiber_force_length"].value(l_norm)


def passive_force_length_derivative(l_norm: np.ndarray) -> np.ndarray:
    """df_PE/dl̃_M."""
    return default_curves()["fiber_force_length"].derivative(l_norm)


def tendon_force_length(lt_norm: np.ndarray) -> np.ndarray:
    """f_T(l̃_T) (P 2.6), default ``TendonForceLengthCurve``."""
    return default_curves()["tendon_force_length"].value(lt_norm)


def tendon_force_length_derivative(lt_norm: np.ndarray) -> np.ndarray:
    """df_T/dl̃_T."""
    return default_curves()["tendon_force_length"].derivative(lt_norm)


def force_velocity(v_norm: np.ndarray, activation: np.ndarray | None = None) -> np.ndarray:
    """f_V(ṽ) (P 2.5), default ``ForceVelocityCurve``; independent of activation."""
    return default_curves()["force_velocity"].value(v_norm)


def force_velocity_derivative(v_norm: np.ndarray, activation: np.ndarray | None = None) -> np.ndarray:
    """df_V/dṽ."""
    return default_curves()["force_velocity"].derivative(v_norm)


def force_velocity_inverse(fv: np.ndarray, activation: np.ndarray | None = None) -> np.ndarray:
    """ṽ = f_V⁻¹(f) (P 2.9), default ``ForceVelocityInverseCurve``."""
    return default_curves()["force_velocity_inverse"].value(fv)


def force_velocity_inverse_derivative(fv: np.ndarray,
                                      activation: np.ndarray | None = None) -> np.ndarray:
    """dṽ/df of the inverse curve."""
    return default_curves()["force_velocity_inverse"].derivative(fv)


def muscle_force_velocity_inverse(fv: np.ndarray, activation: np.ndarray | None = None) -> np.ndarray:
    """ṽ = f_V⁻¹(f) as Millard2012EquilibriumMuscle evaluates it (P 2.9), see
    :func:`muscle_force_velocity_inverse_curve`."""
    return default_curves()["muscle_force_velocity_inverse"].value(fv)


def muscle_force_velocity_inverse_derivative(fv: np.ndarray,
                                             activation: np.ndarray | None = None) -> np.ndarray:
    """dṽ/df of the muscle's inverse curve."""
    return default_curves()["muscle_force_velocity_inverse"].derivative(fv)


def active_force_length_with_derivative(l_norm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(f_L, df_L/dl̃_M) from one Bézier inversion."""
    return default_curves()["active_force_length"].value_and_derivative(l_norm)


def passive_force_length_with_derivative(l_norm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(f_PE, df_PE/dl̃_M) from one Bézier inversion."""
    return default_curves()["fiber_force_length"].value_and_derivative(l_norm)


def tendon_force_length_with_derivative(lt_norm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(f_T, df_T/dl̃_T) from one Bézier inversion."""
    return default_curves()["tendon_force_length"].value_and_derivative(lt_norm)


def force_velocity_with_derivative(v_norm: np.ndarray, activation: np.ndarray | None = None
                                   ) -> tuple[np.ndarray, np.ndarray]:
    """(f_V, df_V/dṽ) from one Bézier inversion; independent of activation."""
    return default_curves()["force_velocity"].value_and_derivative(v_norm)


def mtu_curves_with_derivatives(l_norm: np.ndarray, v_norm: np.ndarray,
                                activation: np.ndarray | None, lt_norm: np.ndarray
                                ) -> tuple[np.ndarray, ...]:
    """(f_L, f_L', f_PE, f_PE', f_V, f_V', f_T, f_T') at (l̃_M, ṽ, l̃_T) of the four default
    curves (:func:`mtu_curves_of` on :func:`default_curves`)."""
    return mtu_curves_of(default_curves(), l_norm, v_norm, activation, lt_norm)
