"""Named sets of muscle curves, the pieces an MTU (P 2.5-2.9) is composed of.

A ``CurveSet`` bundles the four curves of P ch. 2 — active force-length f_L, passive
force-length f_PE, tendon force-length f_T, force-velocity f_V and its inverse — with their
first derivatives, each a plain function of normalized arrays that can be evaluated on its
own (like OpenSim's curve objects). Force-velocity functions take (ṽ or f, activation);
Millard's ignore the activation, Thelen's use it. The ``*_with_derivative`` functions return
(value, derivative) from one evaluation (for Millard's curves one Bézier inversion x → u
instead of two), for Newton iterations.

``CURVE_SETS``: ``"thelen2003"`` (:mod:`muscle_model.thelen2003_curves`),
``"millard2012"`` (:mod:`muscle_model.millard2012_curves`) and ``"degroote2016"``
(:mod:`muscle_model.degroote2016_curves`, OpenSim's DeGrooteFregly2016Muscle), all with
OpenSim 4.6 defaults. :func:`degroote2016_curve_set` makes the De Groote–Fregly set of other
properties (e.g. a file's ``active_force_width_scale``), to pass as ``curves=`` to the
:mod:`muscle_model.hill_mtu` functions; :func:`thelen2003_curve_set` the Thelen set of other
properties, and :func:`curve_set_with_properties` any of the three from a muscle's .osim curve
properties (one shared instance per distinct set: what the ``hill_mtu`` kind groups muscles by).
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Callable, Mapping

import numpy as np

from muscle_model import degroote2016_curves as _degroote
from muscle_model import millard2012_curves as _millard
from muscle_model import thelen2003_curves as _thelen

Curve = Callable[[np.ndarray], np.ndarray]
VelocityCurve = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class CurveSet:
    """The curves of one muscle model (normalized: l̃_M, l̃_T, ṽ = v/v_max, f = F/F_max)."""

    name: str
    active_force_length: Curve
    active_force_length_derivative: Curve
    passive_force_length: Curve
    passive_force_length_derivative: Curve
    tendon_force_length: Curve
    tendon_force_length_derivative: Curve
    force_velocity: VelocityCurve
    force_velocity_derivative: VelocityCurve
    force_velocity_inverse: VelocityCurve
    force_velocity_inverse_derivative: VelocityCurve
    min_active_norm_fibre_length: float
    """Left end of the active force-length curve (Millard: 0.4441; Thelen's Gaussian: 0;
    De Groote–Fregly: OpenSim's minimum normalized fibre length 0.2)."""
    tendon_strain_at_one_norm_force: float
    """Tendon strain at F_T = F_max (Millard: 0.049; Thelen FmaxTendonStrain: 0.04;
    De Groote–Fregly tendon_strain_at_one_norm_force: 0.049)."""
    active_force_length_with_derivative: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
    passive_force_length_with_derivative: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
    tendon_force_length_with_derivative: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
    force_velocity_with_derivative: Callable[[np.ndarray, np.ndarray],
                                             tuple[np.ndarray, np.ndarray]]
    mtu_curves_with_derivatives: Callable[..., tuple[np.ndarray, ...]]
    """(l̃_M, ṽ, a, l̃_T) → (f_L, f_L', f_PE, f_PE', f_V, f_V', f_T, f_T'): the four curves of
    an MTU and their derivatives in one evaluation (Millard: one Bézier inversion for all)."""
    tensile_rigid_fibre: bool = False
    """A rigid tendon's fibre force is saturated at 0 when the damping term β ṽ would make it
    compressive (Millard: ``Millard2012EquilibriumMuscle::calcMuscleDynamicsInfo``; OpenSim's
    DeGrooteFregly2016Muscle does not)."""


def _with_derivative(value: Curve, derivative: Curve) -> Callable:
    """(value(x), derivative(x)) of a closed-form curve."""
    return lambda x: (value(x), derivative(x))


def _thelen_mtu_curves(l_norm, v_norm, activation, lt_norm) -> tuple[np.ndarray, ...]:
    """Thelen's four MTU curves with derivatives (closed forms, one call each)."""
    return (_thelen.active_force_length(l_norm), _thelen.active_force_length_derivative(l_norm),
            _thelen.passive_force_length(l_norm),
            _thelen.passive_force_length_derivative(l_norm),
            *_thelen.force_velocity_with_derivative(v_norm, activation),
            _thelen.tendon_force_length(lt_norm), _thelen.tendon_force_length_derivative(lt_norm))


THELEN2003 = CurveSet(
    "thelen2003",
    _thelen.active_force_length, _thelen.active_force_length_derivative,
    _thelen.passive_force_length, _thelen.passive_force_length_derivative,
    _thelen.tendon_force_length, _thelen.tendon_force_length_derivative,
    _thelen.force_velocity, _thelen.force_velocity_derivative,
    _thelen.force_velocity_inverse, _thelen.force_velocity_inverse_derivative,
    0.0, _thelen.DEFAULT.FmaxTendonStrain,
    _with_derivative(_thelen.active_force_length, _thelen.active_force_length_derivative),
    _with_derivative(_thelen.passive_force_length, _thelen.passive_force_length_derivative),
    _with_derivative(_thelen.tendon_force_length, _thelen.tendon_force_length_derivative),
    _thelen.force_velocity_with_derivative, _thelen_mtu_curves)

MILLARD2012 = CurveSet(
    "millard2012",
    _millard.active_force_length, _millard.active_force_length_derivative,
    _millard.passive_force_length, _millard.passive_force_length_derivative,
    _millard.tendon_force_length, _millard.tendon_force_length_derivative,
    _millard.force_velocity, _millard.force_velocity_derivative,
    _millard.muscle_force_velocity_inverse, _millard.muscle_force_velocity_inverse_derivative,
    0.4441, 0.049,
    _millard.active_force_length_with_derivative, _millard.passive_force_length_with_derivative,
    _millard.tendon_force_length_with_derivative, _millard.force_velocity_with_derivative,
    _millard.mtu_curves_with_derivatives, tensile_rigid_fibre=True)



def _length_curves(module, p) -> tuple[tuple, tuple]:
    """The force-length curves of a closed-form curve module whose functions take
    (x, properties), fixed at the properties ``p``: (f_L, f_L', f_PE, f_PE', f_T, f_T') and
    their three (value, derivative) functions, in :class:`CurveSet`'s order."""
    curves = tuple(
        (lambda x, f=getattr(module, c): f(x, p),
         lambda x, f=getattr(module, c + "_derivative"): f(x, p))
        for c in ("active_force_length", "passive_force_length", "tendon_force_length"))
    return (tuple(f for pair in curves for f in pair),
            tuple(_with_derivative(value, derivative) for value, derivative in curves))


def degroote2016_curve_set(params: _degroote.DeGrooteFregly2016Parameters = _degroote.DEFAULT
                           ) -> CurveSet:
    """The De Groote–Fregly 2016 curves with the properties ``params`` (closed forms).

    Named ``"degroote2016"`` with OpenSim's defaults, else ``"degroote2016(name=value, ...)"``
    (the non-default properties), which is not a registered name: use the set directly.
    Its minimum fibre length is OpenSim's 0.2 (where f_PE = 0; f_L has no end). Fibre damping
    is not a curve (see :mod:`muscle_model.degroote2016_curves`).
    """
    p = params
    extra = p.non_default()
    name = "degroote2016" + ("(" + ", ".join(f"{k}={v}" for k, v in extra.items()) + ")"
                             if extra else "")

    lengths, with_derivatives = _length_curves(_degroote, p)
    return CurveSet(
        name, *lengths,
        _degroote.force_velocity, _degroote.force_velocity_derivative,
        _degroote.force_velocity_inverse, _degroote.force_velocity_inverse_derivative,
        _degroote.MIN_NORM_FIBER_LENGTH, p.tendon_strain_at_one_norm_force,
        *with_derivatives,
        _degroote.force_velocity_with_derivative,
        lambda l_norm, v_norm, activation, lt_norm: _degroote.mtu_curves_with_derivatives(
            l_norm, v_norm, activation, lt_norm, p))


DEGROOTE2016 = degroote2016_curve_set()


def _millard_set(key: tuple) -> CurveSet:
    """The Millard curve set of the non-default properties ``key``
    (:func:`millard2012_curves.property_key`)."""
    c = _millard._curves_of_key(key)
    name = "millard2012(" + ", ".join(f"{k}={v}" for k, v in key) + ")"
    afl, fpe, tfl, fv = (c["active_force_length"], c["fiber_force_length"],
                         c["tendon_force_length"], c["force_velocity"])
    inv = c["muscle_force_velocity_inverse"]
    p = dict(_millard.PROPERTY_DEFAULTS)
    p.update(key)
    return CurveSet(
        name, afl.value, afl.derivative, fpe.value, fpe.derivative, tfl.value, tfl.derivative,
        lambda v, a=None: fv.value(v), lambda v, a=None: fv.derivative(v),
        lambda f, a=None: inv.value(f), lambda f, a=None: inv.derivative(f),
        p["ActiveForceLengthCurve/min_norm_active_fiber_length"],
        p["TendonForceLengthCurve/strain_at_one_norm_force"],
        afl.value_and_derivative, fpe.value_and_derivative, tfl.value_and_derivative,
        lambda v, a=None: fv.value_and_derivative(v),
        lambda l_norm, v_norm, activation, lt_norm: _millard.mtu_curves_of(
            c, l_norm, v_norm, activation, lt_norm), tensile_rigid_fibre=True)


def thelen2003_curve_set(params: _thelen.ThelenCurveParameters = _thelen.DEFAULT) -> CurveSet:
    """The Thelen 2003 curves with the properties ``params`` (closed forms): the registered
    ``"thelen2003"`` set for OpenSim's defaults, else ``"thelen2003(name=value, ...)"``."""
    if params == _thelen.DEFAULT:
        return THELEN2003
    p = params
    extra = {f.name: getattr(p, f.name) for f in fields(p)
             if getattr(p, f.name) != getattr(_thelen.DEFAULT, f.name)}
    name = "thelen2003(" + ", ".join(f"{k}={v}" for k, v in extra.items()) + ")"

    def fix_v(f):
        return lambda v, a: f(v, a, p)

    def mtu(l_norm, v_norm, activation, lt_norm):
        return (_thelen.active_force_length(l_norm, p),
                _thelen.active_force_length_derivative(l_norm, p),
                _thelen.passive_force_length(l_norm, p),
                _thelen.passive_force_length_derivative(l_norm, p),
                *_thelen.force_velocity_with_derivative(v_norm, activation, p),
                _thelen.tendon_force_length(lt_norm, p),
                _thelen.tendon_force_length_derivative(lt_norm, p))

    lengths, with_derivatives = _length_curves(_thelen, p)
    return CurveSet(
        name, *lengths,
        fix_v(_thelen.force_velocity), fix_v(_thelen.force_velocity_derivative),
        fix_v(_thelen.force_velocity_inverse), fix_v(_thelen.force_velocity_inverse_derivative),
        0.0, p.FmaxTendonStrain, *with_derivatives,
        fix_v(_thelen.force_velocity_with_derivative), mtu)


_SHARED: dict[tuple, CurveSet] = {}


def curve_set_with_properties(name: str, properties: Mapping[str, Any] | None = None,
                              fiber_damping: float = 0.0) -> CurveSet:
    """The curve set ``name`` with a muscle's curve properties (.osim names: Millard's
    ``Curve/property`` of :data:`millard2012_curves.PROPERTY_DEFAULTS`, Thelen's
    :class:`~muscle_model.thelen2003_curves.ThelenCurveParameters` fields, De Groote–Fregly's
    :class:`~muscle_model.degroote2016_curves.DeGrooteFregly2016Parameters` fields; other
    DeGrooteFregly2016Muscle properties that are not curves are ignored). Absent properties are
    OpenSim's defaults; with none that differs this is the registered set itself, so muscles of
    default curves share :data:`CURVE_SETS`'s instance, and muscles of identical properties
    share one instance (built once). A ValueError names an unknown property or curve set.

    ``fiber_damping``: the muscle's normalized fibre damping β. A Millard muscle of
    β ≥ 0.001 (:func:`millard2012_curves.uses_fiber_damping`) uses OpenSim's damped model,
    whose curves differ: :func:`millard2012_curves.damped_model_properties` (f_L's floor and
    the f-v end slopes capped at 0). Ignored for the other sets (their curves do not depend
    on β); β = 0, the default, gives the curves of the properties as they are."""
    props = dict(properties or {})
    if name == "millard2012":
        if _millard.uses_fiber_damping(fiber_damping):
            props = _millard.damped_model_properties(props)
        key = ("millard2012", _millard.property_key(props))
        if not key[1]:
            return MILLARD2012
    elif name == "thelen2003":
        known = {f.name for f in fields(_thelen.ThelenCurveParameters)}
        unknown = sorted(set(props) - known)
        if unknown:
            raise ValueError(f"unknown Thelen 2003 curve properties {unknown}; known: "
                             f"{sorted(known)}")
        params = _thelen.ThelenCurveParameters(**{k: float(v) for k, v in props.items()})
        if params == _thelen.DEFAULT:
            return THELEN2003
        key = ("thelen2003", params)
    elif name == "degroote2016":
        known = {f.name for f in fields(_degroote.DeGrooteFregly2016Parameters)} - {"fiber_damping"}
        kw = {k: v for k, v in props.items() if k in known}
        params = _degroote.DeGrooteFregly2016Parameters(**kw)
        if not params.non_default():
            return DEGROOTE2016
        key = ("degroote2016", tuple(sorted(params.non_default().items())))
    else:
        raise ValueError(f"unknown curve set {name!r}; known: {sorted(CURVE_SETS)}")
    if key not in _SHARED:
        if name == "millard2012":
            _SHARED[key] = _millard_set(key[1])
        elif name == "thelen2003":
            _SHARED[key] = thelen2003_curve_set(key[1])
        else:
            _SHARED[key] = degroote2016_curve_set(params)
    return _SHARED[key]

CURVE_SETS: dict[str, CurveSet] = {c.name: c for c in (THELEN2003, MILLARD2012, DEGROOTE2016)}


def curve_set(name: str) -> CurveSet:
    """The curve set called ``name`` (a KeyError lists the known names)."""
    try:
        return CURVE_SETS[name]
    except KeyError:
        raise KeyError(f"unknown curve set {name!r}; known: {sorted(CURVE_SETS)}") from None
