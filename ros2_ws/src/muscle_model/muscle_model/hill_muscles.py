"""Hill-type musculo-tendon units on an OpenSim model's paths, as a muscle kind (``hill_mtu``).

Per exchange step k (the muscle node's two calls, as for every muscle kind, and a third):

* ``kinematics(q, q̇)``: l_MT(q) and the moment arms r(q) = −∂l_MT/∂q from the model's path
  surrogate (:mod:`.path_surrogate`, P ch. 2 / P Appendix B), v_MT = −r·q̇; the fibre length
  and velocity of the rigid tendon (:func:`.hill_mtu.rigid_tendon_state`): the *stretch* the
  spindle pathway reads is the fibre's, x = l_M − l_opt (m), ẋ = l̇_M (m/s). With an
  elastic tendon the fibre length is the state l_M,k (on the first call: the static
  equilibrium at the initial l_MT and activation, :func:`.hill_mtu.equilibrium_fibre_length`)
  and ẋ = (l_M,k − l_M,k−1)/Δt, the velocity of the step that reached it (0 at the start);
* ``forces(α, K, reflex)``: excitation u = clip(α + reflex, 0, 1) (the descending command plus
  the reflex drive); force of the MTU at the step's activation a_k (P 2.5-2.6), joint torques
  τ = rᵀ F_T. The programmed stiffness K of the linear-Hill kinds has no meaning here and is
  ignored;
* ``advance()`` (the muscle node calls it after publishing step k, so that it runs while the
  plant steps; otherwise the next ``kinematics`` call makes it): a_{k+1} = a_k + Δt ȧ(u_k, a_k)
  (P 2.3-2.4, explicit Euler: the shortest time constant, τ_act·0.5 = 5 ms, is five steps of
  1 ms), clamped to [a_min, 1], and (elastic tendon) l_M,k+1 by one backward-Euler step
  (below).

Tendon (parameter ``tendon``):

* ``rigid`` (default): l_T = l_s, :func:`.hill_mtu.rigid_tendon_state` (a slack MTU pulls
  nothing); F_T = F_MT cos α at l̇_M = v_MT cos α.
* ``elastic``: P 2.6-2.10 with the fibre length as state. The explicit ODE of P 2.9
  (:func:`.hill_mtu.fibre_velocity`) is stiff — its time constant falls to ~0.1 ms at low
  activation — so it is integrated by **backward Euler on l_M** (L-stable): l_M,k+1 is the
  root of the force balance at k+1,
  R(l) = F_T(l_MT,k+1, l) − F_MT(a_k+1, l, (l − l_M,k)/Δt) cos α(l) = 0,
  F_T of P 2.6-2.7 (:func:`.hill_mtu.tendon_force`), F_MT of P 2.5
  (:func:`.hill_mtu.fibre_force`, the curve set's forward f_V: no inverse, no f_L floor),
  l ∈ [l_min, l_slack] (l_slack: the fibre length with the tendon at slack length, R ≤ 0
  there). R decreases with l (F_T falls, the f_V and f_PE terms rise; only a descending f_L limb
  at saturated f_V could reverse it, and the bracket then still holds a root). Solved per
  muscle, vectorized (:func:`backward_euler_fibre_length`): Newton with the analytic slope
  dR/dl (:func:`backward_euler_residual_and_slope`, the curve set's
  ``mtu_curves_with_derivatives``), warm-started at l_M,k + Δt (2 l̇_M,k − l̇_M,k−1) (the
  velocity extrapolated), safeguarded by the bracket [l_min, l_slack] that every
  residual's sign narrows (false position or bisection when a Newton step leaves it, fails to
  halve the previous step, or the slope is not negative), to |R| ≤ 1e-9 F_max or a bracket of
  1e-10 l_opt (at most 60 iterations; on arm-bench 3.3 residual calls per step on average,
  2 in 57 % of the steps). If
  R(l_min) ≤ 0 (tendon slack at l_min) the fibre stays at l_min (P 2.10). l_MT,k+1 is not known
  yet when ``forces`` runs (the next ``kinematics`` call brings it): it is extrapolated,
  l_MT,k+1 ≈ l_MT,k + Δt v_MT,k (an input, not a state: the error is O(Δt²) and is not
  integrated), and when the true l_MT,k+1 arrives (the next ``kinematics`` call) the root is
  moved to it to first order, l_M,k+1 += (dl/dl_MT)(l_MT,k+1 − l_MT,extrapolated) with
  dl/dl_MT = −(∂R/∂l_MT)/(∂R/∂l) at the root (∂R/∂l_MT = f_T'/l_s): without it a stiff tendon
  (l_s of 1 mm: ~10⁶ N/m) turns the extrapolation's error, Δt² q̈ r, into a force error of
  the order of F_max, which rings above a 1 ms step. Deterministic, no wall clock.
* ``auto``: per muscle, rigid where :func:`.hill_mtu.tendon_is_rigid` holds (the tendon's
  stretch at F_max moves the fibre by ≤ 1 % of l_opt: l_s/l_opt ≤ 0.20 Millard, 0.25 Thelen),
  elastic otherwise.

Fibre damping (per-muscle ``fiber_damping`` β, OpenSim's normalized coefficient): the fibre
force gains F_max β ṽ. As OpenSim 4.6 decides it per class: a Millard muscle of β < 0.001 is
its undamped model (β = 0); of β ≥ 0.001 its damped model, on that model's curves
(:func:`.millard2012_curves.damped_model_properties`: f_L's floor and the f-v end slopes
capped at 0); a DeGroote–Fregly muscle's β acts on a rigid tendon only (its explicit
elastic-tendon dynamics invert f_V without it). Per-muscle ``maximum_pennation_angle``: the
pennation cap, so the fibre's lower bound h/sin α_max (:class:`.hill_mtu.MTUParameters`).

Coupling to the plant (parameter ``joint_damping``, default on): the torque τ_k = rᵀ F_T is
held by the plant over the exchange step Δt, but the MTU forces answer the joint motion within
the step through the force-velocity curve (a damper F_max a f_L f_V'/(v_max l_opt) of 10²-10³
N s/m on segments of a few grams through ~1 cm moment arms). Exchanged explicitly, that damper
rings above Δt ≈ 2 ms on macaque-arm (benchmarks/README.md, "Exchange step"). So with the
torques the kind gives the plant the step's joint damping matrix

    B = −∂τ/∂q̇ = Σ_m c_m r_m r_mᵀ = rᵀ diag(c) r    (N m s/rad; v_MT = −r q̇, c_m = ∂F_T,m/∂v_MT,m ≥ 0)

(:meth:`HillMuscles.forces`, ``MuscleOutput.joint_damping``), which the plant applies to the
change of the joint velocity over the step, implicitly
(:func:`arm_dynamics.integrators.implicit_damper_correction`). Per muscle
(:func:`mtu_damping`):

* rigid tendon: c = F_max a f_L(l̃) f_V'(ṽ) cos²α / (v_max l_opt) (F_T = F_MT cos α,
  l̇_M = v_MT cos α); 0 where the tendon is slack;
* elastic tendon: F_T answers l_MT through the backward-Euler step of the fibre, whose
  consistent tangent is k = dF_T,k+1/dl_MT,k+1 = F_max (∂R/∂l_MT)(1 − (dl/dl_MT)/cos α),
  dl/dl_MT = −(∂R/∂l_MT)/(∂R/∂l), ∂R/∂l_MT = f_T'/l_s (the tendon in series with the fibre,
  whose slope ∂R/∂l holds the f-V damper a f_L f_V'/(Δt v_max l_opt)); a velocity change δv
  over the step moves l_MT by Δt δv, so c = Δt k (for a stiff tendon c → the rigid tendon's c).

Both at the current state (l_MT,k, v_MT,k, l_M,k, l̇_M,k, a_k).

Afferent inputs (/muscle/state): fibre length and velocity, l_opt, F_max, activation a,
force = F_T.
"""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from neuromuscular_common.body import Body, BodyError
from neuromuscular_common.errors import BadInput
from neuromuscular_common.parameters import (Param, ParameterError, check_choice,
                                             check_non_negative, check_positive, check_required)
from neuromuscular_common.registry import ModelKind

from .activation import (MIN_ACTIVATION, TAU_ACTIVATION, TAU_DEACTIVATION,
                         activation_derivative, check_initial_activation, clamp_activation,
                         initial_activations)
from . import pennation
from .curve_sets import CURVE_SETS, curve_set, curve_set_with_properties
from .millard2012_curves import uses_fiber_damping
from .hill_mtu import (MTUParameters, equilibrium_fibre_length, fibre_force,
                       rigid_tendon_fibre_length, rigid_tendon_state,
                       saturated_rigid_fibre, tendon_force, tendon_is_rigid)
from .muscles import MuscleOutput
from .path_surrogate import load_path_surrogate

#: Per-muscle parameters a body gives each MTU (OpenSim's names; P Table 2.5's columns).
MTU_FIELDS = ("max_isometric_force", "optimal_fibre_length", "tendon_slack_length",
              "pennation_at_optimal")
TENDONS = ("rigid", "elastic", "auto")
RESIDUAL_TOL = 1e-9            # |R|/F_max at which the backward-Euler root is accepted
LENGTH_TOL = 1e-10             # bracket width / l_opt at which it is accepted
MAX_ITERATIONS = 60


def _subset(params: MTUParameters, index: np.ndarray) -> MTUParameters:
    """The parameters of the muscles ``index`` (array order kept)."""
    return params.replace(
        max_isometric_force=params.max_isometric_force[index],
        optimal_fibre_length=params.optimal_fibre_length[index],
        tendon_slack_length=params.tendon_slack_length[index],
        pennation_at_optimal=params.pennation_at_optimal[index],
        max_contraction_velocity=params.max_contraction_velocity[index],
        fibre_damping=params.fibre_damping[index],
        maximum_pennation_angle=params.maximum_pennation_angle[index],
        names=tuple(params.names[i] for i in index) if params.names else ())


def backward_euler_residual(l_mt: np.ndarray, fibre_length: np.ndarray,
                            previous_fibre_length: np.ndarray, activation: np.ndarray, dt: float,
                            params: MTUParameters) -> np.ndarray:
    """R(l)/F_max = (F_T(l_MT, l) − F_MT(a, l, (l − l_prev)/Δt) cos α(l))/F_max (any shape
    broadcasting against (n_muscles,))."""
    c = params.curves
    l = np.asarray(fibre_length, dtype=float)
    cos_a = np.cos(pennation.pennation_angle(l, params.height, params.pennation_cap))
    f_m = fibre_force(activation, l, (l - previous_fibre_length) / dt, params, c)
    return (tendon_force(l_mt, l, params, c) - f_m * cos_a) / params.max_isometric_force


def _backward_euler_terms(l_mt: np.ndarray, fibre_length: np.ndarray,
                          previous_fibre_length: np.ndarray, activation: np.ndarray, dt: float,
                          params: MTUParameters) -> tuple[np.ndarray, ...]:
    """R(l)/F_max, dR/dl /F_max (1/m) and ∂R/∂l_MT /F_max = f_T'/l_s (1/m) at l (see
    :func:`backward_euler_residual_and_slope` for the equations)."""
    c = params.curves
    l = np.asarray(fibre_length, dtype=float)
    a = np.asarray(activation, dtype=float)
    l_opt = params.optimal_fibre_length
    sin_a = params.height / l
    cos_a = np.sqrt(1.0 - sin_a ** 2)
    l_n = l / l_opt
    dv_dl = 1.0 / (dt * params.max_velocity)            # dṽ/dl
    v_n = (l - previous_fibre_length) * dv_dl
    lt_n = (np.asarray(l_mt, dtype=float) - l * cos_a) / params.tendon_slack_length
    f_l, df_l, f_pe, df_pe, f_v, df_v, f_t, df_t = c.mtu_curves_with_derivatives(l_n, v_n, a,
                                                                              lt_n)
    beta = params.fibre_damping
    g = a * f_l * f_v + f_pe + beta * v_n
    dg = (a * df_l * f_v + df_pe) / l_opt + (a * f_l * df_v + beta) * dv_dl
    residual = f_t - g * cos_a
    slope = (-df_t / (params.tendon_slack_length * cos_a)
             - dg * cos_a - g * sin_a ** 2 / (l * cos_a))
    return residual, slope, df_t / params.tendon_slack_length


def backward_euler_residual_and_slope(l_mt: np.ndarray, fibre_length: np.ndarray,
                                      previous_fibre_length: np.ndarray, activation: np.ndarray,
                                      dt: float, params: MTUParameters
                                      ) -> tuple[np.ndarray, np.ndarray]:
    """R(l)/F_max of :func:`backward_euler_residual` and its derivative dR/dl /F_max (1/m).

    With l̃ = l/l_opt, ṽ = (l − l_prev)/(Δt v_max l_opt), l_T = l_MT − l cos α and
    (constant height h) d(l cos α)/dl = 1/cos α, d cos α/dl = sin²α/(l cos α):

        R  = f_T(l_T/l_s) − g cos α,     g = a f_L(l̃) f_V(ṽ, a) + f_PE(l̃) + β ṽ
        R' = −f_T'/(l_s cos α) − g' cos α − g sin²α/(l cos α),
        g' = (a f_L' f_V + f_PE')/l_opt + (a f_L f_V' + β)/(Δt v_max l_opt)

    (β: the fibre damping, OpenSim's ``fiber_damping``; 0 by default).

    Valid for l above the pennation cap (l > h/sin α_max, which l ≥ l_min guarantees)."""
    residual, slope, _ = _backward_euler_terms(l_mt, fibre_length, previous_fibre_length,
                                               activation, dt, params)
    return residual, slope


def mtu_damping(l_mt: np.ndarray, v_mt: np.ndarray, fibre_length: np.ndarray,
                fibre_velocity: np.ndarray, activation: np.ndarray, dt: float,
                params: MTUParameters, elastic: bool) -> np.ndarray:
    """c = ∂F_T/∂v_MT over one exchange step, N s/m per muscle (module doc, "Coupling"):
    rigid tendons F_max a f_L f_V' cos²α/(v_max l_opt) (0 if slack); elastic tendons Δt times
    the backward-Euler step's consistent tangent dF_T,k+1/dl_MT,k+1. Never negative (a
    descending f_L limb or f_PE's slope could make the tangent so: it is then 0, the explicit
    hold)."""
    l_mt = np.asarray(l_mt, dtype=float)
    a = np.asarray(activation, dtype=float)
    f_max = params.max_isometric_force
    if elastic:
        l = np.asarray(fibre_length, dtype=float)
        _, slope, dr_dlmt = _backward_euler_terms(
            l_mt, l, l - dt * np.asarray(fibre_velocity, dtype=float), a, dt, params)
        cos_a = np.sqrt(1.0 - (params.height / l) ** 2)
        with np.errstate(divide="ignore", invalid="ignore"):
            dl_dlmt = -dr_dlmt / slope
            c = dt * f_max * dr_dlmt * (1.0 - dl_dlmt / cos_a)
    else:
        l = rigid_tendon_fibre_length(l_mt, params)
        cos_a = np.cos(pennation.pennation_angle(l, params.height, params.pennation_cap))
        slack = l_mt - params.tendon_slack_length < l * cos_a * (1.0 - 1e-12)
        l_n = l / params.optimal_fibre_length
        v_n = np.asarray(v_mt, dtype=float) * cos_a / params.max_velocity
        curves = params.curves
        f_l, _, f_pe, _, f_v, df_v, _, _ = curves.mtu_curves_with_derivatives(
            l_n, v_n, a, np.ones_like(l_n))
        c = np.where(slack, 0.0, f_max * (a * f_l * df_v + params.fibre_damping)
                     * cos_a ** 2 / params.max_velocity)
        if curves.tensile_rigid_fibre:          # a saturated fibre force does not answer v
            f_m = f_max * (a * f_l * f_v + f_pe + params.fibre_damping * v_n)
            c = np.where(saturated_rigid_fibre(f_m, params), 0.0, c)
    return np.where(np.isfinite(c), np.maximum(c, 0.0), 0.0)


def backward_euler_fibre_length(l_mt: np.ndarray, previous_fibre_length: np.ndarray,
                                activation: np.ndarray, dt: float, params: MTUParameters,
                                previous_velocity: np.ndarray | None = None) -> np.ndarray:
    """l_M,k+1 of one backward-Euler step of the elastic-tendon MTU (m); see the module doc.

    Safeguarded Newton on R(l) (:func:`backward_euler_residual_and_slope`), vectorized over
    muscles: the bracket [l_min, l_slack] (R(l_min) > 0 unless the fibre stays at l_min,
    R(l_slack) ≤ 0) narrows with the sign of every residual; the first iterate is the warm
    start l_prev + Δt l̇_prev (l̇_prev: ``previous_velocity``, the velocity expected over the
    step; 0 if not given); a Newton step
    that leaves the bracket, does not halve the previous step (a cycle about a kink of R') or
    comes from a slope that is not negative is replaced by the bracket's false position, or by
    its midpoint if the previous step was such a fallback too.
    Stops at |R| ≤ RESIDUAL_TOL F_max or a bracket of LENGTH_TOL l_opt.
    """
    l_mt = np.asarray(l_mt, dtype=float)
    l_prev = np.asarray(previous_fibre_length, dtype=float)
    a = np.asarray(activation, dtype=float)
    l_min = params.minimum_fibre_length
    along = np.maximum(l_mt - params.tendon_slack_length, 0.0)
    l_slack = np.maximum(pennation.fibre_length_from_along_tendon(along, params.height), l_min)
    v_prev = np.zeros_like(l_prev) if previous_velocity is None else previous_velocity
    x = np.clip(l_prev + dt * v_prev, l_min, l_slack)
    # one call for all three: R at l_min (is the fibre held there?), at the warm start and at
    # l_slack (the bracket's ends)
    r_all, dr_all = backward_euler_residual_and_slope(l_mt, np.stack([l_min, x, l_slack]),
                                                      l_prev, a, dt, params)
    at_min = r_all[0] <= 0.0            # even l_min: F_T ≤ F_MT cos α → the fibre stays there
    r, dr = r_all[1], dr_all[1]
    lo, hi = l_min.copy(), l_slack.copy()
    r_lo, r_hi = r_all[0], np.minimum(r_all[2], 0.0)
    tol_l = LENGTH_TOL * params.optimal_fibre_length
    result = np.where(at_min, l_min, x)
    done = at_min.copy()
    previous_step = np.full(x.shape, np.inf)
    fell_back = np.zeros(x.shape, dtype=bool)
    for _ in range(MAX_ITERATIONS):
        positive = r > 0.0
        lo, r_lo = np.where(positive, x, lo), np.where(positive, r, r_lo)
        hi, r_hi = np.where(positive, hi, x), np.where(positive, r_hi, r)
        mid = 0.5 * (lo + hi)
        hit = np.abs(r) <= RESIDUAL_TOL
        # a muscle is finished at its residual (the root is x) or its bracket (the midpoint)
        result = np.where(done, result, np.where(hit, x, mid))
        done = done | hit | (hi - lo <= tol_l)
        if np.all(done):
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = x - r / dr
            secant = lo + (hi - lo) * r_lo / (r_lo - r_hi)
        # Newton where it stays inside the bracket and at least halves the previous step
        # (a kink of R', e.g. Thelen's f_V at ṽ = 0, can make it cycle); else the false
        # position of the bracket, or its midpoint after a fallback (the bracket halves at
        # least every second fallback)
        accept = ((dr < 0.0) & (newton > lo) & (newton < hi)
                  & (np.abs(newton - x) <= 0.5 * previous_step))
        fallback = np.where(fell_back | (secant <= lo) | (secant >= hi) | np.isnan(secant),
                            mid, secant)
        new = np.where(done, x, np.where(accept, newton, fallback))
        fell_back = ~accept
        previous_step = np.abs(new - x)
        x = new
        r, dr = backward_euler_residual_and_slope(l_mt, x, l_prev, a, dt, params)
    return result


#: Optional per-muscle keys of a body's muscle entries that override the kind's parameter of
#: the same name for that muscle (what ``model_import.body_description`` writes where a
#: muscle's .osim properties differ from its class's defaults).
PER_MUSCLE_OVERRIDES = ("curve_set", "tendon", "activation_time_constant",
                        "deactivation_time_constant", "min_activation")
#: Optional per-muscle keys without a kind parameter: v_max (l_opt/s, default 10), the fibre
#: damping β (default 0), the curve properties (.osim names,
#: :func:`.curve_sets.curve_set_with_properties`) and the maximum pennation angle (rad,
#: default acos(0.1); :class:`.hill_mtu.MTUParameters`).
PER_MUSCLE_OPTIONAL = ("max_contraction_velocity", "fiber_damping", "curve_properties",
                       "maximum_pennation_angle")


class _Group:
    """Muscles simulated together: one curve-set instance, one tendon model."""

    def __init__(self, index: np.ndarray, elastic: bool, params: MTUParameters,
                 position: np.ndarray):
        self.index = index            # into the body's muscles
        self.elastic = elastic
        self.params = params
        self.position = position      # elastic: into the elastic-state arrays


def load_paths(paths: str, joints: tuple[str, ...], exact_paths: str | None = None):
    """The path model of ``paths``: a path surrogate (a packaged name or a JSON file,
    :func:`~.path_surrogate.load_path_surrogate`), or an ``.osim`` file's exact paths over
    ``joints`` (:class:`~.osim_paths.JointPaths`: OpenSim's lengths and moment arms, slow).
    With ``exact_paths`` (an ``.osim`` file) beside a surrogate: one model of both,
    :class:`~.mixed_paths.MixedPaths` — the surrogate's muscles on the surrogate, the model's
    other muscles on its exact paths."""
    if exact_paths:
        if not str(exact_paths).endswith(".osim"):
            raise ValueError(f"exact_paths {exact_paths!r} must be an .osim file")
        if str(paths).endswith(".osim"):
            raise ValueError("exact_paths goes with a path surrogate in 'paths', not an .osim")
        from arm_dynamics.osim import load_osim

        from .mixed_paths import MixedPaths
        return MixedPaths(load_path_surrogate(paths), load_osim(exact_paths, urdf_skeleton=False),
                          joints)
    if str(paths).endswith(".osim"):
        from arm_dynamics.osim import load_osim

        from .osim_paths import JointPaths
        return JointPaths(load_osim(paths, urdf_skeleton=False), joints)
    return load_path_surrogate(paths)


class HillMuscles:
    """The MTUs of a body on its model's path surrogate, P 2.3-2.10: rigid, elastic (backward
    Euler on the fibre length) or per-muscle ``auto`` tendons.

    Per muscle, a body entry may override the kind's ``curve_set``, ``tendon``,
    ``activation_time_constant``, ``deactivation_time_constant`` and ``min_activation`` and give
    ``max_contraction_velocity``, ``fiber_damping`` (β of the fibre force's β ṽ term; module
    doc, "Fibre damping"), ``maximum_pennation_angle`` and ``curve_properties`` (its .osim
    properties). Muscles of
    identical curves share one :class:`~.curve_sets.CurveSet` instance
    (:func:`~.curve_sets.curve_set_with_properties`); each (curve set, rigid/elastic) group is
    evaluated vectorized, element by element as one group would be."""

    def __init__(self, body: Body, values: Mapping[str, Any]) -> None:
        self.muscle_names = body.muscle_names
        self.joint_names = body.joint_names
        try:
            self.paths = load_paths(values["paths"], self.joint_names,
                                    values.get("exact_paths") or None)
        except (OSError, KeyError, ValueError, BadInput) as exc:
            exact = (f" (exact_paths {values['exact_paths']!r})"
                     if values.get("exact_paths") else "")
            raise BodyError(f"{body.path}: muscle parameter 'paths' = {values['paths']!r}"
                            f"{exact}: {exc}") from None
        missing = [m for m in self.muscle_names if m not in self.paths.muscles]
        if missing:
            raise BodyError(f"{body.path}: muscles {missing} have no path in the surrogate "
                            f"{values['paths']!r} (it has {list(self.paths.muscles)})")
        if tuple(self.paths.coordinates) != self.joint_names:
            raise BodyError(f"{body.path}: the path surrogate {values['paths']!r} is over the "
                            f"coordinates {list(self.paths.coordinates)}, the body's joints "
                            f"are {list(self.joint_names)}")
        self._rows = np.array([self.paths.muscles.index(m) for m in self.muscle_names])
        n = len(self.muscle_names)
        own = [m.parameters for m in body.muscles]

        def per_muscle(key: str, default, check=None) -> list:
            out = []
            for m, p in zip(body.muscles, own):
                v = p.get(key, default)
                if check is not None and key in p:
                    try:
                        v = check(key, v)
                    except ParameterError as exc:
                        raise BodyError(f"{body.path}: muscle {m.name!r}: {exc}") from None
                out.append(v)
            return out

        set_names = per_muscle("curve_set", values["curve_set"], check_choice(*CURVE_SETS))
        damping = per_muscle("fiber_damping", 0.0, check_non_negative)
        # OpenSim's Millard2012EquilibriumMuscle: β < 0.001 is set to 0 (its undamped model);
        # β ≥ 0.001 is its damped model, whose curves differ (curve_set_with_properties)
        damping = [0.0 if name == "millard2012" and not uses_fiber_damping(b) else b
                   for name, b in zip(set_names, damping)]
        curves = []
        for m, name, props, beta in zip(body.muscles, set_names,
                                        per_muscle("curve_properties", None), damping):
            try:
                curves.append(curve_set_with_properties(name, props, fiber_damping=beta))
            except (ValueError, TypeError) as exc:
                raise BodyError(f"{body.path}: muscle {m.name!r}: curve_properties: "
                                f"{exc}") from None
        distinct: list = []
        for c in curves:
            if not any(c is d for d in distinct):
                distinct.append(c)
        one = len(distinct) == 1
        base = values["curve_set"] if one and distinct[0] is curve_set(values["curve_set"]) \
            else distinct[0]
        v_max = per_muscle("max_contraction_velocity", 10.0, check_positive)
        max_pennation = per_muscle("maximum_pennation_angle", pennation.MAX_PENNATION,
                                   check_positive)
        for m, cap, alpha0 in zip(body.muscles, max_pennation,
                                  body.muscle_parameter("pennation_at_optimal")):
            if not float(alpha0) < float(cap) < 0.5 * np.pi:
                raise BodyError(f"{body.path}: muscle {m.name!r}: maximum_pennation_angle = "
                                f"{cap}: supported is pennation_at_optimal ({alpha0}) < "
                                "maximum_pennation_angle < pi/2 rad")
        try:
            self.params = MTUParameters(*(np.array(body.muscle_parameter(f), dtype=float)
                                          for f in MTU_FIELDS),
                                        max_contraction_velocity=np.array(v_max, dtype=float),
                                        fibre_damping=np.array(damping, dtype=float),
                                        curve_set=base, names=self.muscle_names,
                                        maximum_pennation_angle=np.array(max_pennation,
                                                                         dtype=float))
        except ValueError as exc:
            raise BodyError(f"{body.path}: muscles: {exc}") from None
        self.dt = float(values["step_size"])

        def activation_constant(key: str, check):
            v = per_muscle(key, values[key], check)
            return float(values[key]) if all(key not in p for p in own) \
                else np.array(v, dtype=float)

        self.tau_act = activation_constant("activation_time_constant", check_positive)
        self.tau_deact = activation_constant("deactivation_time_constant", check_positive)
        self.a_min = activation_constant("min_activation", check_non_negative)
        #: P 2.3 as printed compares u with â (seed), OpenSim's first-order model with a
        self.normalized_activation = str(values.get("activation_model", "seed")) == "seed"
        try:
            self.activation = initial_activations(values["initial_activation"], n, self.a_min)
        except ValueError as exc:
            raise ParameterError(f"parameter 'initial_activation': {exc}") from None
        self.tendon = str(values.get("tendon", "rigid"))
        tendons = per_muscle("tendon", self.tendon, check_choice(*TENDONS))
        #: give the plant B = −∂τ/∂q̇ with the torques (module doc, "Coupling")
        self.provides_joint_damping = bool(values.get("joint_damping", True))
        elastic = np.zeros(n, dtype=bool)
        for c in distinct:
            members = np.array([i for i in range(n) if curves[i] is c])
            group_params = _subset(self.params, members).replace(curve_set=c) if not one \
                else self.params
            auto_elastic = ~tendon_is_rigid(group_params)
            for j, i in enumerate(members if not one else range(n)):
                elastic[i] = tendons[i] == "elastic" or (tendons[i] == "auto"
                                                         and bool(auto_elastic[j]))
        slack = [m for m, e, l_s in zip(self.muscle_names, elastic, self.params.tendon_slack_length)
                 if e and l_s <= 0]
        if slack:
            raise BodyError(f"{body.path}: muscles {slack}: an elastic tendon needs a tendon slack "
                            "length > 0 (l_T is normalized by it); give them tendon: rigid")
        #: per muscle: elastic tendon (fibre-length state) or rigid
        self.elastic = elastic
        self._elastic_index = np.flatnonzero(elastic)
        self._rigid_index = np.flatnonzero(~elastic)
        self._groups: list[_Group] = []
        for c in distinct:
            for is_elastic in (False, True):
                index = np.array([i for i in range(n) if curves[i] is c
                                  and elastic[i] == is_elastic], dtype=int)
                if not len(index):
                    continue
                gp = _subset(self.params, index)
                if not one:
                    gp = gp.replace(curve_set=c)
                if is_elastic and set_names[index[0]] == "degroote2016":
                    # DeGrooteFregly2016Muscle's explicit tendon dynamics (its default mode):
                    # ṽ = f_V⁻¹((f_T/cos α − f_PE)/(a f_L)), no damping term
                    # (DeGrooteFregly2016Muscle.cpp, calcFiberVelocityInfoHelper); β acts only
                    # on its rigid tendon
                    gp = gp.replace(fibre_damping=np.zeros(len(index)))
                self._groups.append(_Group(index, is_elastic, gp,
                                           np.searchsorted(self._elastic_index, index)))
        self._elastic_groups = [g for g in self._groups if g.elastic]
        #: l_min of the elastic muscles, in elastic-state order
        self._elastic_min_length = np.zeros(len(self._elastic_index))
        for g in self._elastic_groups:
            self._elastic_min_length[g.position] = g.params.minimum_fibre_length
        #: elastic muscles: fibre length l_M,k (m) and the velocity that reached it (m/s)
        self.fibre_length: np.ndarray | None = None
        self.fibre_velocity = np.zeros(len(self._elastic_index))
        self._velocity_before = np.zeros(len(self._elastic_index))
        self._step: tuple | None = None
        self._pending: tuple | None = None     # (u, l_MT, v_MT) of a step not yet advanced
        #: (l_MT,k+1 extrapolated, dl_M,k+1/dl_MT,k+1, l_M,k) of the last backward-Euler step,
        #: until the true l_MT,k+1 corrects it (:meth:`kinematics`)
        self._correction: tuple | None = None

    def parameter_groups(self) -> list[tuple[np.ndarray, MTUParameters, bool]]:
        """(muscle indices, their :class:`MTUParameters`, elastic tendon) per group of one
        curve set and one tendon model: the parameters the muscles are simulated with (curve
        properties, fibre damping, v_max and pennation cap per muscle)."""
        return [(g.index, g.params, g.elastic) for g in self._groups]

    def parameters_of(self, muscle: str) -> MTUParameters:
        """One muscle's parameters (n = 1) with its own curve set."""
        i = self.muscle_names.index(muscle)
        g = next(g for g in self._groups if i in g.index)
        return _subset(g.params, np.flatnonzero(g.index == i))

    def static_fibre_lengths(self, l_mt: np.ndarray, activation: float,
                             every_tendon_elastic: bool = False) -> np.ndarray:
        """Per muscle (body order), the fibre length (m) at rest at MTU lengths ``l_mt`` (m) and
        one ``activation``: the static equilibrium (P 2.8, ṽ = 0) of an elastic tendon, l_T =
        l_s for a rigid one; each muscle with its own curves and parameters.
        ``every_tendon_elastic``: the elastic equilibrium also for the rigid-tendon muscles
        whose l_s > 0 (what their fibres would do on a compliant tendon)."""
        l_mt = np.asarray(l_mt, dtype=float)
        out = rigid_tendon_fibre_length(l_mt, self.params)
        for g in self._groups:
            if not (g.elastic or every_tendon_elastic):
                continue
            k = np.flatnonzero(g.params.tendon_slack_length > 0)
            if k.size:
                out[g.index[k]] = equilibrium_fibre_length(
                    l_mt[g.index[k]], np.full(k.size, float(activation)),
                    g.params if k.size == len(g.index) else _subset(g.params, k))
        return out

    def _fibre(self, l_mt: np.ndarray, v_mt: np.ndarray, a: np.ndarray):
        """Per muscle: fibre length and velocity of the current state and the force F_T."""
        if len(self._groups) == 1 and not self._groups[0].elastic:
            s = rigid_tendon_state(l_mt, v_mt, a, self.params)
            return s.fibre_length, s.fibre_velocity, s.tendon_force
        l_m, v_m, f_t = np.empty(len(l_mt)), np.empty(len(l_mt)), np.empty(len(l_mt))
        for g in self._groups:
            i = g.index
            if g.elastic:
                l_m[i], v_m[i] = self.fibre_length[g.position], self.fibre_velocity[g.position]
                f_t[i] = tendon_force(l_mt[i], self.fibre_length[g.position], g.params)
            else:
                s = rigid_tendon_state(l_mt[i], v_mt[i], a[i], g.params)
                l_m[i], v_m[i], f_t[i] = s.fibre_length, s.fibre_velocity, s.tendon_force
        return l_m, v_m, f_t

    def kinematics(self, position: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Muscles × [length, velocity, stretch, stretch_velocity]: l_MT, v_MT and the fibre's
        stretch from l_opt and its rate (m, m/s) in the current state (the previous step's
        :meth:`advance` is made first if it is still pending)."""
        self.advance()
        q = np.asarray(position, dtype=np.float64)
        lengths, arms = self.paths.lengths_and_moment_arms(q)
        l_mt, r = lengths[self._rows], arms[self._rows]
        v_mt = -(r @ np.asarray(velocity, dtype=np.float64))
        if self.fibre_length is None and len(self._elastic_index):
            self.fibre_length = np.empty(len(self._elastic_index))
            for g in self._elastic_groups:
                self.fibre_length[g.position] = equilibrium_fibre_length(
                    l_mt[g.index], self.activation[g.index], g.params)
        if self._correction is not None:
            self._correct_fibre_length(l_mt[self._elastic_index])
        # the step's fibre state and force: the state (a_k, l_M,k) does not change before
        # forces(), which reuses them
        l_m, v_m, f_t = self._fibre(l_mt, v_mt, self.activation)
        self._step = (l_mt, v_mt, r, l_m, v_m, f_t)
        return np.column_stack([l_mt, v_mt, l_m - self.params.optimal_fibre_length, v_m])

    def forces(self, alpha_drive: np.ndarray, stiffness: np.ndarray,
               reflex_drive: np.ndarray) -> MuscleOutput:
        """The step's MTU forces in the current state (a_k, l_M,k). The updates to k+1 (the
        activation, the elastic fibre lengths) are :meth:`advance`, which the muscle node
        calls once it has published the step (off the loop's critical path) and the next
        :meth:`kinematics` call makes otherwise: the same numbers either way."""
        if self._step is None:
            raise RuntimeError("forces() called before kinematics() for this step")
        l_mt, v_mt, r, l_m, v_m, f_t = self._step
        u = np.clip(np.asarray(alpha_drive) + np.asarray(reflex_drive), 0.0, 1.0)
        a = self.activation
        damping = None
        if self.provides_joint_damping:
            damping = (r.T * self.damping(l_mt, v_mt, l_m, v_m, a)) @ r   # rᵀ diag(c) r
        out = MuscleOutput(force=f_t, activation=a.copy(), fibre_length=l_m,
                           fibre_velocity=v_m,
                           optimal_length=self.params.optimal_fibre_length.copy(),
                           max_isometric_force=self.params.max_isometric_force.copy(), drive=u,
                           joint_torque=r.T @ f_t, joint_damping=damping)
        self._pending = (u, l_mt, v_mt)
        return out

    def damping(self, l_mt: np.ndarray, v_mt: np.ndarray, l_m: np.ndarray, v_m: np.ndarray,
                a: np.ndarray) -> np.ndarray:
        """c_m = ∂F_T/∂v_MT over the coming step per muscle, N s/m (:func:`mtu_damping`)."""
        c = np.zeros(len(l_mt))
        for g in self._groups:
            i = g.index
            c[i] = mtu_damping(l_mt[i], v_mt[i], l_m[i], v_m[i], a[i], self.dt, g.params,
                               g.elastic)
        return c

    def advance(self) -> None:
        """The state from step k to k+1 after :meth:`forces` (no-op if already made):
        a_{k+1} = a_k + Δt ȧ(u_k, a_k) clamped (P 2.3-2.4), and the elastic fibre lengths by
        one backward-Euler step (module doc)."""
        if self._pending is None:
            return
        u, l_mt, v_mt = self._pending
        self._pending = None
        a = self.activation
        self.activation = clamp_activation(
            a + self.dt * activation_derivative(u, a, self.tau_act, self.tau_deact, self.a_min,
                                                self.normalized_activation),
            self.a_min)
        ei = self._elastic_index
        if len(ei):
            l_mt_next = l_mt[ei] + self.dt * v_mt[ei]       # extrapolated input (module doc)
            expected = 2.0 * self.fibre_velocity - self._velocity_before
            new = np.empty(len(ei))
            sensitivity = np.empty(len(ei))
            for g in self._elastic_groups:
                p = g.position
                new[p] = backward_euler_fibre_length(l_mt_next[p], self.fibre_length[p],
                                                     self.activation[g.index], self.dt,
                                                     g.params, expected[p])
                # the root's sensitivity to l_MT,k+1, dl/dl_MT = −(∂R/∂l_MT)/(∂R/∂l), for the
                # correction to the true l_MT,k+1 (module doc)
                _, slope, dr_dlmt = _backward_euler_terms(l_mt_next[p], new[p],
                                                          self.fibre_length[p],
                                                          self.activation[g.index], self.dt,
                                                          g.params)
                with np.errstate(divide="ignore", invalid="ignore"):
                    sensitivity[p] = np.where(slope < 0.0, -dr_dlmt / slope, 0.0)
            self._correction = (l_mt_next, sensitivity, self.fibre_length)
            self._velocity_before = self.fibre_velocity
            self.fibre_velocity = (new - self.fibre_length) / self.dt
            self.fibre_length = new

    def _correct_fibre_length(self, l_mt: np.ndarray) -> None:
        """l_M,k+1 of the backward-Euler step taken at the extrapolated l_MT,k+1, moved to the
        true one to first order: l_M += (dl/dl_MT)(l_MT,k+1 − l_MT,extrapolated), at least
        l_min (module doc); the fibre velocity of the step follows."""
        predicted, sensitivity, before = self._correction
        self._correction = None
        self.fibre_length = np.maximum(self.fibre_length + sensitivity * (l_mt - predicted),
                                       self._elastic_min_length)
        self.fibre_velocity = (self.fibre_length - before) / self.dt


HILL_MTU = ModelKind({
    "paths": Param("", check_required, "path surrogate of the body's model "
                   "(muscle_model/data/paths/<name>.json, or a JSON file), or an .osim file: "
                   "its exact paths (OpenSim's lengths and moment arms; slow)"),
    "exact_paths": Param("", None, "an .osim file beside a path surrogate in 'paths': the "
                         "model's muscles the surrogate does not hold take its exact paths "
                         "(muscle_model.mixed_paths; nmloop model import --paths auto)"),
    "curve_set": Param("millard2012", check_choice(*CURVE_SETS),
                       "OpenSim's curve set (muscle_model.curve_sets: millard2012, thelen2003, "
                       "degroote2016)"),
    "step_size": Param(0.001, check_positive,
                       "exchange step, s (the activation update's; = the plant's)"),
    "activation_time_constant": Param(TAU_ACTIVATION, check_positive, "τ_act, s (P 2.4: 10 ms)"),
    "deactivation_time_constant": Param(TAU_DEACTIVATION, check_positive,
                                        "τ_deact, s (P 2.4: 40 ms)"),
    "min_activation": Param(MIN_ACTIVATION, check_non_negative, "a_min (P 2.1.2: 0.01)"),
    "activation_model": Param("seed", check_choice("seed", "opensim"),
                              "seed: P 2.3-2.4 as printed (u compared with the normalized â); "
                              "opensim: OpenSim's MuscleFirstOrderActivationDynamicModel (with a)"),
    "initial_activation": Param(MIN_ACTIVATION, check_initial_activation,
                                "a(0), clamped to [a_min, 1]: one value, or one per muscle"),
    "tendon": Param("rigid", check_choice(*TENDONS),
                    "rigid (l_T = l_s), elastic (fibre-length state, backward Euler) or auto "
                    "(per muscle: rigid where hill_mtu.tendon_is_rigid)"),
    "joint_damping": Param(True, None, "send the plant B = -dtau/dqdot with the torques (semi-"
                           "implicit coupling, module doc); false: the torque held explicitly"),
}, HillMuscles, "P 2.3-2.10: Hill-type MTUs (rigid or elastic tendon) on an OpenSim model's "
   "path surrogate")
