"""Hill-type musculo-tendon units of P 2.1.2 (P ch. 2, eqs P 2.5-2.11), vectorized over muscles.

A contractile element ‖ a passive fibre, in series with a tendon; massless. Composition:
the curves of a :class:`~muscle_model.curve_sets.CurveSet` (``params.curve_set`` names it),
constant-thickness pennation (:mod:`muscle_model.pennation`) and, per variant:

* **elastic tendon** (state: fibre length l_M): P 2.7 l_T = l_MT − l_M cos α; P 2.6
  F_T = F_max f_T(l_T/l_s); P 2.8 equilibrium F_MT cos α = F_T solved for the fibre velocity
  through the inverse force-velocity curve, P 2.9
  ṽ = f_V⁻¹((f_T/cos α − f_PE)/(a f_L)), with f_L ≥ 0.1 in that division; P 2.10 ṽ = 0 when
  l_M ≤ l_min and ṽ < 0. :func:`elastic_tendon_state`, :func:`fibre_velocity`.
* **rigid tendon** (no state): l_T = l_s, so l_M cos α = l_MT − l_s and l̇_M = v_MT cos α;
  force P 2.5 along the tendon. :func:`rigid_tendon_state`.
* the **static equilibrium** (ṽ = 0) of the elastic MTU for a given l_MT and a:
  :func:`equilibrium_fibre_length` (what OpenSim's ``equilibrateMuscles`` computes).

Units: m, m/s, N, rad; ṽ is l̇_M/(v_max l_opt), v_max in optimal lengths per second.
Minimum fibre length l_min = max(0.5 l_opt (P 2.10), h/sin α_max (pennation)); OpenSim's
Millard2012EquilibriumMuscle clamps at max(0.4441 l_opt — the left end of its f_L curve —,
h/sin α_max), Thelen2003Muscle at h/sin α_max only; ``min_norm_fibre_length`` sets the first
term (0.4441 reproduces Millard's clamp).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from functools import cached_property

import numpy as np

from muscle_model import pennation
from muscle_model.curve_sets import CurveSet, curve_set

PEAK_STRESS = 0.3e6            # Pa = 0.3 N/mm², P 2.11
RIGID_FIBRE_SHIFT = 0.01       # tendon stretch at F_max, in l_opt, below which it is "rigid"


def max_isometric_force(pcsa_mm2: np.ndarray, stress_n_per_mm2: float = 0.3) -> np.ndarray:
    """F_max = σ · PCSA (P 2.11), PCSA in mm², σ = 0.3 N/mm² → N."""
    return stress_n_per_mm2 * np.asarray(pcsa_mm2, dtype=float)


@dataclass(frozen=True, eq=False)
class MTUParameters:
    """Parameters of a set of MTUs, one entry per muscle (P Table 2.5 columns). Frozen: the
    derived arrays (``height``, ``minimum_fibre_length``, ``max_velocity``) are computed once.

    Attributes:
        max_isometric_force: F_max, N (P 2.11).
        optimal_fibre_length: l_opt, m.
        tendon_slack_length: l_s, m.
        pennation_at_optimal: α0 at l_M = l_opt, rad (0 where Table 2.5 is blank).
        max_contraction_velocity: v_max in l_opt/s (OpenSim's default 10).
        curve_set: name in ``curve_sets.CURVE_SETS`` ("millard2012", "thelen2003" or
            "degroote2016"), or a :class:`~muscle_model.curve_sets.CurveSet` (one for all
            the muscles of these parameters).
        min_norm_fibre_length: l_min/l_opt = 0.5 (P 2.10).
        min_active_force_length: floor of f_L where P 2.9 divides by it (0.1, P 2.1.2).
        names: optional muscle names, in array order.
        maximum_pennation_angle: α_max, rad, per muscle (OpenSim's ``maximum_pennation_angle``
            of Thelen2003Muscle and Millard2012EquilibriumMuscle, default acos(0.1)): the
            pennation cap, which sets the fibre's lower bound h/sin α_max
            (``MuscleFixedWidthPennationModel``); 0 < α_max < π/2 and α0 < α_max.
    """

    max_isometric_force: np.ndarray
    optimal_fibre_length: np.ndarray
    tendon_slack_length: np.ndarray
    pennation_at_optimal: np.ndarray
    max_contraction_velocity: np.ndarray = 10.0
    curve_set: str | CurveSet = "millard2012"
    #: β: the fibre's damping force F_max β ṽ along the fibre (OpenSim's ``fiber_damping`` of
    #: Millard2012EquilibriumMuscle, default 0.1 there, and DeGrooteFregly2016Muscle); 0: none
    fibre_damping: np.ndarray = 0.0
    min_norm_fibre_length: float = 0.5
    min_active_force_length: float = 0.1
    names: tuple[str, ...] = field(default=())
    maximum_pennation_angle: np.ndarray = pennation.MAX_PENNATION

    def __post_init__(self):
        arrays = ("max_isometric_force", "optimal_fibre_length", "tendon_slack_length",
                  "pennation_at_optimal", "max_contraction_velocity", "fibre_damping",
                  "maximum_pennation_angle")
        values = np.broadcast_arrays(*(np.atleast_1d(np.asarray(getattr(self, a), dtype=float))
                                       for a in arrays))
        for name, v in zip(arrays, values):
            v = np.array(v)
            v.setflags(write=False)
            object.__setattr__(self, name, v)
        if not isinstance(self.curve_set, CurveSet):
            curve_set(self.curve_set)                   # unknown name → KeyError now
        if self.names and len(self.names) != self.n:
            raise ValueError(f"{len(self.names)} names for {self.n} muscles")
        if np.any(self.optimal_fibre_length <= 0) or np.any(self.max_isometric_force <= 0):
            raise ValueError("optimal fibre length and max isometric force must be > 0")
        if np.any(self.tendon_slack_length < 0):
            raise ValueError("tendon slack length must be >= 0 (0: a rigid tendon of no length, "
                             "as OpenSim allows with ignore_tendon_compliance)")
        if np.any(self.fibre_damping < 0):
            raise ValueError("fibre damping must be >= 0")
        if np.any(self.maximum_pennation_angle <= 0) or np.any(
                self.maximum_pennation_angle >= 0.5 * np.pi):
            raise ValueError("maximum pennation angle must be in (0, pi/2) rad")
        if np.any(self.pennation_at_optimal < 0) or np.any(
                self.pennation_at_optimal >= self.maximum_pennation_angle):
            raise ValueError("pennation at optimal length must be in [0, maximum pennation "
                             "angle) (default acos(0.1))")

    @property
    def n(self) -> int:
        """Number of muscles."""
        return int(self.max_isometric_force.shape[0])

    @cached_property
    def height(self) -> np.ndarray:
        """Parallelogram height l_opt sin α0 (m)."""
        return pennation.parallelogram_height(self.optimal_fibre_length, self.pennation_at_optimal)

    @cached_property
    def pennation_cap(self) -> float | np.ndarray:
        """α_max for :mod:`muscle_model.pennation`: the default ``MAX_PENNATION`` itself (a
        float) when no muscle has its own, else the per-muscle array."""
        if np.all(self.maximum_pennation_angle == pennation.MAX_PENNATION):
            return pennation.MAX_PENNATION
        return self.maximum_pennation_angle

    @cached_property
    def minimum_fibre_length(self) -> np.ndarray:
        """l_min = max(min_norm_fibre_length · l_opt, h/sin α_max) (m)."""
        return np.maximum(self.min_norm_fibre_length * self.optimal_fibre_length,
                          pennation.minimum_fibre_length(self.height, self.pennation_cap))

    @cached_property
    def max_velocity(self) -> np.ndarray:
        """v_max l_opt (m/s)."""
        return self.max_contraction_velocity * self.optimal_fibre_length

    @property
    def curves(self) -> CurveSet:
        """The curve set: the named one, or the instance given (e.g. of a muscle's own
        properties, :func:`muscle_model.curve_sets.curve_set_with_properties`)."""
        if isinstance(self.curve_set, CurveSet):
            return self.curve_set
        return curve_set(self.curve_set)

    def replace(self, **changes) -> "MTUParameters":
        """A copy with some attributes changed."""
        kw = {f.name: getattr(self, f.name) for f in fields(self)}
        kw.update(changes)
        return MTUParameters(**kw)


@dataclass(frozen=True, eq=False)
class MTUState:
    """Every quantity of an MTU at one instant, arrays of shape (n_muscles,)."""

    fibre_length: np.ndarray            # l_M, m
    fibre_velocity: np.ndarray          # l̇_M, m/s (> 0 lengthening)
    pennation_angle: np.ndarray         # α, rad
    tendon_length: np.ndarray           # l_T, m
    active_force_length: np.ndarray     # f_L(l̃_M)
    passive_force_length: np.ndarray    # f_PE(l̃_M)
    force_velocity: np.ndarray          # f_V(ṽ)
    tendon_force_length: np.ndarray     # f_T(l̃_T) (rigid tendon: the fibre force along it / F_max)
    fibre_force: np.ndarray             # F_MT of P 2.5, N
    tendon_force: np.ndarray            # F_T, N: what the MTU pulls on the bones with
    norm_fibre_length: np.ndarray       # l̃_M = l_M/l_opt
    norm_fibre_velocity: np.ndarray     # ṽ = l̇_M/(v_max l_opt)


def tendon_length(l_mt: np.ndarray, fibre_length: np.ndarray, params: MTUParameters) -> np.ndarray:
    """l_T = l_MT − l_M cos α (P 2.7), m."""
    return np.asarray(l_mt, dtype=float) - pennation.fibre_length_along_tendon(
        fibre_length, params.height, params.pennation_cap)


def fibre_force(activation: np.ndarray, fibre_length: np.ndarray, fibre_velocity: np.ndarray,
                params: MTUParameters, curves: CurveSet | None = None) -> np.ndarray:
    """F_MT = F_max (a f_L(l̃_M) f_V(ṽ_M) + f_PE(l̃_M) + β ṽ_M) (P 2.5; β ṽ: OpenSim's
    fibre damping, ``Millard2012EquilibriumMuscle::calcFiberForce``), N, along the fibre."""
    c = curves or params.curves
    l_n = np.asarray(fibre_length, dtype=float) / params.optimal_fibre_length
    v_n = np.asarray(fibre_velocity, dtype=float) / params.max_velocity
    a = np.asarray(activation, dtype=float)
    return params.max_isometric_force * (a * c.active_force_length(l_n) * c.force_velocity(v_n, a)
                                         + c.passive_force_length(l_n)
                                         + params.fibre_damping * v_n)


def tendon_force(l_mt: np.ndarray, fibre_length: np.ndarray, params: MTUParameters,
                 curves: CurveSet | None = None) -> np.ndarray:
    """F_T = F_max f_T(l_T/l_s) (P 2.6), N."""
    c = curves or params.curves
    return params.max_isometric_force * c.tendon_force_length(
        tendon_length(l_mt, fibre_length, params) / params.tendon_slack_length)


def elastic_tendon_state(l_mt: np.ndarray, fibre_length: np.ndarray, activation: np.ndarray,
                         params: MTUParameters, curves: CurveSet | None = None) -> MTUState:
    """The elastic-tendon MTU at fibre length l_M: fibre velocity by P 2.9-2.10, forces P 2.5-2.6.

    ``fibre_length`` is clamped to l_min first (the state may undershoot it by a step). The
    tendon force is the output. As in OpenSim's equilibrium models, the force-velocity
    multiplier reported is the one the force balance demands (P 2.9's argument; 1 where P 2.10
    clamps), so the fibre force P 2.5 equals F_T/cos α except where the f_L floor (0.1) or the
    l_min clamp is active. (Millard's inverse curve is not the exact inverse of its
    ``ForceVelocityCurve``: |f_V(f_V⁻¹(f)) − f| ≤ 0.0063 on [0, 1.4], as in OpenSim, which
    also reports the demanded multiplier.)
    """
    if np.any(params.fibre_damping != 0):
        raise ValueError("elastic_tendon_state: P 2.9's explicit inverse has no fibre damping "
                         "term; a damped fibre's velocity is the backward-Euler state's "
                         "(hill_muscles.backward_euler_fibre_length)")
    c = curves or params.curves
    a = np.clip(np.asarray(activation, dtype=float), 0.0, 1.0)
    l_m = np.maximum(np.asarray(fibre_length, dtype=float), params.minimum_fibre_length)
    alpha = pennation.pennation_angle(l_m, params.height, params.pennation_cap)
    cos_a = np.cos(alpha)
    l_t = np.asarray(l_mt, dtype=float) - l_m * cos_a
    l_n = l_m / params.optimal_fibre_length
    f_l = c.active_force_length(l_n)
    f_pe = c.passive_force_length(l_n)
    f_t = c.tendon_force_length(l_t / params.tendon_slack_length)
    # P 2.9: the force-velocity multiplier the equilibrium demands, f_L floored at 0.1
    a_fl = np.maximum(a * np.maximum(f_l, params.min_active_force_length), 1e-12)
    f_v = (f_t / cos_a - f_pe) / a_fl
    v_n = c.force_velocity_inverse(f_v, a)
    clamped = (l_m <= params.minimum_fibre_length) & (v_n < 0.0)
    v_n = np.where(clamped, 0.0, v_n)                                           # P 2.10
    f_v = np.where(clamped, 1.0, f_v)
    f_max = params.max_isometric_force
    return MTUState(l_m, v_n * params.max_velocity, alpha, l_t, f_l, f_pe, f_v, f_t,
                    f_max * (a * f_l * f_v + f_pe), f_max * f_t, l_n, v_n)


def fibre_velocity(l_mt: np.ndarray, fibre_length: np.ndarray, activation: np.ndarray,
                   params: MTUParameters, curves: CurveSet | None = None) -> np.ndarray:
    """dl_M/dt of the elastic-tendon MTU (P 2.9-2.10), m/s: the state derivative to integrate."""
    return elastic_tendon_state(l_mt, fibre_length, activation, params, curves).fibre_velocity


def rigid_tendon_fibre_length(l_mt: np.ndarray, params: MTUParameters) -> np.ndarray:
    """l_M from l_MT with l_T = l_s: l_M = √((l_MT − l_s)² + h²), at least l_min (m)."""
    along = np.maximum(np.asarray(l_mt, dtype=float) - params.tendon_slack_length, 0.0)
    return np.maximum(pennation.fibre_length_from_along_tendon(along, params.height),
                      params.minimum_fibre_length)


def rigid_tendon_state(l_mt: np.ndarray, v_mt: np.ndarray, activation: np.ndarray,
                       params: MTUParameters, curves: CurveSet | None = None) -> MTUState:
    """The rigid-tendon MTU: l_M from l_MT, l̇_M = v_MT cos α, F_T = F_MT cos α (P 2.5).

    Where l_MT − l_s is shorter than the fibre can be along the tendon (l_M would fall below
    l_min) the tendon is slack: force 0 and fibre velocity 0. With fibre damping β > 0 and a
    curve set whose rigid fibre is tensile only (``CurveSet.tensile_rigid_fibre``: Millard's),
    a fibre force the damping term would make compressive is 0, as OpenSim's
    Millard2012EquilibriumMuscle saturates it.
    """
    c = curves or params.curves
    a = np.clip(np.asarray(activation, dtype=float), 0.0, 1.0)
    l_mt = np.asarray(l_mt, dtype=float)
    l_m = rigid_tendon_fibre_length(l_mt, params)
    alpha = pennation.pennation_angle(l_m, params.height, params.pennation_cap)
    cos_a = np.cos(alpha)
    slack = l_mt - params.tendon_slack_length < l_m * cos_a * (1.0 - 1e-12)
    v_m = np.where(slack, 0.0, np.asarray(v_mt, dtype=float) * cos_a)
    l_n = l_m / params.optimal_fibre_length
    v_n = v_m / params.max_velocity
    f_l = c.active_force_length(l_n)
    f_pe = c.passive_force_length(l_n)
    f_v = c.force_velocity(v_n, a)
    f_m = np.where(slack, 0.0, params.max_isometric_force * (a * f_l * f_v + f_pe
                                                             + params.fibre_damping * v_n))
    if c.tensile_rigid_fibre:
        f_m = np.where(saturated_rigid_fibre(f_m, params), 0.0, f_m)
    f_t = f_m * cos_a
    return MTUState(l_m, v_m, alpha, l_mt - l_m * cos_a, f_l, f_pe, f_v,
                    f_t / params.max_isometric_force, f_m, f_t, l_n, v_n)


def saturated_rigid_fibre(fibre_force_n: np.ndarray, params: MTUParameters) -> np.ndarray:
    """Per muscle: is a rigid tendon's fibre force (N) one the damping made compressive, so
    saturated at 0 (Millard's rule, :func:`rigid_tendon_state`)? Only where β > 0: without
    damping the fibre force is never negative."""
    return (params.fibre_damping > 0.0) & (np.asarray(fibre_force_n) < 0.0)


def tendon_is_rigid(params: MTUParameters, max_fibre_shift: float = RIGID_FIBRE_SHIFT,
                    curves: CurveSet | None = None) -> np.ndarray:
    """Per muscle: may the tendon be treated as rigid? (documented rule; the seeds are silent)

    A tendon stretches by ε_iso l_s at F_max (ε_iso = 0.049 Millard, 0.04 Thelen), which moves
    the fibre by about ε_iso l_s/l_opt optimal lengths. The tendon counts as rigid when that
    shift is at most ``max_fibre_shift`` (default 1 % of l_opt), i.e. l_s/l_opt ≤ 0.01/ε_iso
    ≈ 0.20 (Millard) or 0.25 (Thelen). The rule of thumb often quoted with OpenSim, rigid when
    l_s < l_opt, is ``max_fibre_shift = ε_iso``. Measured against the elastic equilibrium
    (test data): l_s/l_opt = 0.02 (deltoid anterior) differs by ≤ 0.1 % in force,
    l_s/l_opt = 0.48 (brachialis) by up to 2.5 %.
    """
    c = curves or params.curves
    shift = c.tendon_strain_at_one_norm_force * params.tendon_slack_length \
        / params.optimal_fibre_length
    return shift <= max_fibre_shift


def equilibrium_residual(l_mt: np.ndarray, fibre_length: np.ndarray, activation: np.ndarray,
                         params: MTUParameters, curves: CurveSet | None = None) -> np.ndarray:
    """(a f_L + f_PE) cos α − f_T at ṽ = 0 (f_V = 1): P 2.8 normalized by F_max."""
    c = curves or params.curves
    l_m = np.asarray(fibre_length, dtype=float)
    alpha = pennation.pennation_angle(l_m, params.height, params.pennation_cap)
    l_n = l_m / params.optimal_fibre_length
    l_t = np.asarray(l_mt, dtype=float) - l_m * np.cos(alpha)
    return ((np.asarray(activation, dtype=float) * c.active_force_length(l_n)
             + c.passive_force_length(l_n)) * np.cos(alpha)
            - c.tendon_force_length(l_t / params.tendon_slack_length))


def equilibrium_fibre_length(l_mt: np.ndarray, activation: np.ndarray, params: MTUParameters,
                             curves: CurveSet | None = None, xtol: float = 1e-12) -> np.ndarray:
    """Fibre length (m) of the static elastic-tendon equilibrium (P 2.8 with ṽ = 0).

    Solves (a f_L + f_PE) cos α = f_T(l̃_T) by bisection on l_M ∈ [l_min, l_slack], where
    l_slack is the fibre length with the tendon at slack (residual ≥ 0 there), to
    |Δl_M| ≤ ``xtol``·l_opt. Where even l_min leaves the residual ≥ 0 (tendon slack or the
    fibre too weak to be pulled shorter) the fibre sits at l_min, as OpenSim's
    ``Warning_FiberAtLowerBound``. If several equilibria exist (a descending f_L limb steeper
    than the tendon) the bisection returns one of them.
    """
    a = np.clip(np.asarray(activation, dtype=float), 0.0, 1.0)
    l_mt = np.asarray(l_mt, dtype=float) * np.ones(params.n)
    l_min = params.minimum_fibre_length
    along = np.maximum(l_mt - params.tendon_slack_length, 0.0)
    hi = np.maximum(pennation.fibre_length_from_along_tendon(along, params.height), l_min)
    lo = l_min.copy()
    at_min = equilibrium_residual(l_mt, lo, a, params, curves) >= 0.0
    n_iter = int(np.ceil(np.log2(max(float(np.max(hi - lo) / np.min(params.optimal_fibre_length)),
                                     1e-300) / xtol))) + 1
    for _ in range(max(n_iter, 1)):
        mid = 0.5 * (lo + hi)
        positive = equilibrium_residual(l_mt, mid, a, params, curves) >= 0.0
        hi = np.where(positive, mid, hi)
        lo = np.where(positive, lo, mid)
    return np.where(at_min, l_min, 0.5 * (lo + hi))


def equilibrium_state(l_mt: np.ndarray, activation: np.ndarray, params: MTUParameters,
                      curves: CurveSet | None = None) -> MTUState:
    """The static elastic-tendon equilibrium as an :class:`MTUState` (ṽ = 0, f_V = 1)."""
    c = curves or params.curves
    a = np.clip(np.asarray(activation, dtype=float), 0.0, 1.0) * np.ones(params.n)
    l_m = equilibrium_fibre_length(l_mt, a, params, c)
    alpha = pennation.pennation_angle(l_m, params.height, params.pennation_cap)
    l_t = np.asarray(l_mt, dtype=float) - l_m * np.cos(alpha)
    l_n = l_m / params.optimal_fibre_length
    f_l, f_pe = c.active_force_length(l_n), c.passive_force_length(l_n)
    f_t = c.tendon_force_length(l_t / params.tendon_slack_length)
    zero = np.zeros(params.n)
    f_max = params.max_isometric_force
    return MTUState(l_m, zero, alpha, l_t, f_l, f_pe, np.ones(params.n), f_t,
                    f_max * (a * f_l + f_pe), f_max * f_t, l_n, zero)
