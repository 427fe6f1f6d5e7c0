"""Hill-type musculo-tendon units on an OpenSim model's paths, as a muscle kind (``hill_mtu``).

Per exchange step k (the muscle node's two calls, as for every muscle kind):

* ``kinematics(q, q̇)``: l_MT(q) and the moment arms r(q) = −∂l_MT/∂q from the model's path
  surrogate (:mod:`.path_surrogate`, SPEC §4 / P Appendix B), v_MT = −r·q̇; the fibre length
  and velocity of the rigid tendon (:func:`.hill_mtu.rigid_tendon_state`): the *stretch* the
  spindle pathway reads is the fibre's, x = l_M − l_opt (m), ẋ = l̇_M (m/s). With an
  elastic tendon the fibre length is the state l_M,k (on the first call: the static
  equilibrium at the initial l_MT and activation, :func:`.hill_mtu.equilibrium_fibre_length`)
  and ẋ = (l_M,k − l_M,k−1)/Δt, the velocity of the step that reached it (0 at the start);
* ``forces(α, K, reflex)``: excitation u = clip(α + reflex, 0, 1) (the descending command plus
  the reflex drive); force of the MTU at the step's activation a_k (P 2.5-2.6), joint torques
  τ = rᵀ F_T; then a_{k+1} = a_k + Δt ȧ(u_k, a_k) (P 2.3-2.4, explicit Euler: the shortest
  time constant, τ_act·0.5 = 5 ms, is five steps of 1 ms), clamped to [a_min, 1], and (elastic
  tendon) l_M,k+1 by one backward-Euler step (below). The programmed stiffness K of the
  linear-Hill kinds has no meaning here and is ignored.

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
  muscle, vectorized: the local bracket l_M,k ± 2 v_max l_opt Δt (≈ every physiological
  velocity), widened to [l_min, l_slack] where R does not change sign there, is narrowed by two
  grids of 15 points (one residual call each: the curves cost per call, not per point), then
  the Illinois variant of regula falsi to |R| ≤ 1e-9 F_max or a bracket of 1e-10 l_opt (at
  most 60 iterations; a bisection step whenever two steps shrank the bracket by less than
  half). If
  R(l_min) ≤ 0 (tendon slack at l_min) the fibre stays at l_min (P 2.10). l_MT,k+1 is not known
  yet when ``forces`` runs (the next ``kinematics`` call brings it): it is extrapolated,
  l_MT,k+1 ≈ l_MT,k + Δt v_MT,k (an input, not a state: the error is O(Δt²) and is not
  integrated; the forces of step k+1 use the true l_MT,k+1). Deterministic, no wall clock.
* ``auto``: per muscle, rigid where :func:`.hill_mtu.tendon_is_rigid` holds (the tendon's
  stretch at F_max moves the fibre by ≤ 1 % of l_opt: l_s/l_opt ≤ 0.20 Millard, 0.25 Thelen),
  elastic otherwise.

Afferent inputs (/muscle/state): fibre length and velocity, l_opt, F_max, activation a,
force = F_T.
"""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from neuromuscular_common.body import Body, BodyError
from neuromuscular_common.parameters import (Param, check_choice, check_non_negative,
                                             check_positive, check_required)
from neuromuscular_common.registry import ModelKind

from .activation import (MIN_ACTIVATION, TAU_ACTIVATION, TAU_DEACTIVATION,
                         activation_derivative, clamp_activation)
from . import pennation
from .hill_mtu import (MTUParameters, equilibrium_fibre_length, fibre_force, rigid_tendon_state,
                       tendon_force, tendon_is_rigid)
from .muscles import MuscleOutput
from .path_surrogate import load_path_surrogate

#: Per-muscle parameters a body gives each MTU (OpenSim's names; P Table 2.5's columns).
MTU_FIELDS = ("max_isometric_force", "optimal_fibre_length", "tendon_slack_length",
              "pennation_at_optimal")
TENDONS = ("rigid", "elastic", "auto")
RESIDUAL_TOL = 1e-9            # |R|/F_max at which the backward-Euler root is accepted
LENGTH_TOL = 1e-10             # bracket width / l_opt at which it is accepted
MAX_ITERATIONS = 60
LOCAL_BRACKET = 2.0            # local bracket half-width, in v_max l_opt Δt
GRID = 15                      # residual points per bracketing call
GRID_PASSES = 2                # bracketing calls (each shrinks the bracket 16×) before Illinois


def _subset(params: MTUParameters, index: np.ndarray) -> MTUParameters:
    """The parameters of the muscles ``index`` (array order kept)."""
    return params.replace(
        max_isometric_force=params.max_isometric_force[index],
        optimal_fibre_length=params.optimal_fibre_length[index],
        tendon_slack_length=params.tendon_slack_length[index],
        pennation_at_optimal=params.pennation_at_optimal[index],
        max_contraction_velocity=params.max_contraction_velocity[index],
        names=tuple(params.names[i] for i in index) if params.names else ())


def backward_euler_residual(l_mt: np.ndarray, fibre_length: np.ndarray,
                            previous_fibre_length: np.ndarray, activation: np.ndarray, dt: float,
                            params: MTUParameters) -> np.ndarray:
    """R(l)/F_max = (F_T(l_MT, l) − F_MT(a, l, (l − l_prev)/Δt) cos α(l))/F_max (any shape
    broadcasting against (n_muscles,))."""
    c = params.curves
    l = np.asarray(fibre_length, dtype=float)
    cos_a = np.cos(pennation.pennation_angle(l, params.height))
    f_m = fibre_force(activation, l, (l - previous_fibre_length) / dt, params, c)
    return (tendon_force(l_mt, l, params, c) - f_m * cos_a) / params.max_isometric_force


def _grid(lo: np.ndarray, hi: np.ndarray, points: int, ends: bool) -> np.ndarray:
    """Equally spaced fibre lengths across [lo, hi], shape (points, n): with or without the
    ends."""
    j = np.arange(points)[:, None]
    return lo + (hi - lo) * ((j / (points - 1)) if ends else ((j + 1) / (points + 1)))


def _first_sign_change(x: np.ndarray, r: np.ndarray):
    """Per column, the first pair of neighbours with r > 0 then r ≤ 0 (given r[0] > 0 and
    r[-1] ≤ 0): (lo, hi, r_lo, r_hi)."""
    i = np.argmax(r[1:] <= 0.0, axis=0)
    col = np.arange(x.shape[1])
    return x[i, col], x[i + 1, col], r[i, col], r[i + 1, col]


def backward_euler_fibre_length(l_mt: np.ndarray, previous_fibre_length: np.ndarray,
                                activation: np.ndarray, dt: float,
                                params: MTUParameters) -> np.ndarray:
    """l_M,k+1 of one backward-Euler step of the elastic-tendon MTU (m); see the module doc.

    The residual's cost is mostly per call (the Bézier curves' x → u iteration), not per
    point, so the root is bracketed by grids of ``GRID`` points per call (vectorized over
    muscles and points), then polished by Illinois regula falsi.
    """
    l_mt = np.asarray(l_mt, dtype=float)
    l_prev = np.asarray(previous_fibre_length, dtype=float)
    a = np.asarray(activation, dtype=float)
    l_min = params.minimum_fibre_length
    along = np.maximum(l_mt - params.tendon_slack_length, 0.0)
    l_slack = np.maximum(pennation.fibre_length_from_along_tendon(along, params.height), l_min)

    def residual(l):
        return backward_euler_residual(l_mt, l, l_prev, a, dt, params)

    width = LOCAL_BRACKET * params.max_velocity * dt
    lo = np.clip(l_prev - width, l_min, l_slack)
    hi = np.clip(l_prev + width, l_min, l_slack)
    x = _grid(lo, hi, GRID + 2, ends=True)
    r = residual(x)
    below, above = r[0] <= 0.0, r[-1] > 0.0     # no sign change in the local bracket
    if np.any(below | above):
        # widen: [l_min, lo] or [hi, l_slack] (R(l_slack) ≤ 0 always: F_T = 0 there)
        wide = _grid(np.where(below, l_min, np.where(above, hi, lo)),
                     np.where(below, lo, np.where(above, l_slack, hi)), GRID + 2, ends=True)
        r_wide = residual(wide)
        x = np.where(below | above, wide, x)
        r = np.where(below | above, r_wide, r)
    at_min = r[0] <= 0.0               # even l_min: F_T ≤ F_MT cos α → the fibre stays there
    r[-1] = np.minimum(r[-1], 0.0)
    r[0] = np.where(at_min, 1.0, r[0])
    lo, hi, r_lo, r_hi = _first_sign_change(x, r)
    for _ in range(GRID_PASSES - 1):
        x = _grid(lo, hi, GRID, ends=False)
        lo, hi, r_lo, r_hi = _first_sign_change(np.concatenate([lo[None], x, hi[None]]),
                                                np.concatenate([r_lo[None], residual(x),
                                                                r_hi[None]]))
    tol_l = LENGTH_TOL * params.optimal_fibre_length
    result = np.where(at_min, l_min, 0.5 * (lo + hi))
    done = at_min | (hi - lo <= tol_l) | (np.abs(r_lo) <= RESIDUAL_TOL)
    result = np.where(~at_min & (np.abs(r_lo) <= RESIDUAL_TOL), lo, result)
    side = np.zeros(lo.shape)           # Illinois: +1 lo moved last, −1 hi moved last
    gap_before = np.full(lo.shape, np.inf)      # the bracket one iteration earlier
    for _ in range(MAX_ITERATIONS):
        if np.all(done):
            break
        gap = hi - lo
        denom = r_lo - r_hi
        x = np.where(denom > 0.0, lo + gap * r_lo / np.where(denom > 0.0, denom, 1.0),
                     0.5 * (lo + hi))
        x = np.clip(x, lo, hi)
        r_x = residual(x)
        positive = r_x > 0.0
        new_lo, new_hi = np.where(positive, x, lo), np.where(positive, hi, x)
        # Illinois: halve the residual of an end retained twice in a row
        new_r_lo = np.where(positive, r_x, np.where(side < 0, 0.5 * r_lo, r_lo))
        new_r_hi = np.where(positive, np.where(side > 0, 0.5 * r_hi, r_hi), r_x)
        new_side = np.where(positive, 1.0, -1.0)
        hit = np.abs(r_x) <= RESIDUAL_TOL
        # safeguard: a bisection step where two steps shrank the bracket by less than half
        slow = ~hit & ~done & ((new_hi - new_lo) > 0.5 * gap_before)
        gap_before = np.where(slow, np.inf, gap)
        if np.any(slow):
            mid = 0.5 * (new_lo + new_hi)
            r_mid = residual(mid)
            up, down = slow & (r_mid > 0.0), slow & (r_mid <= 0.0)
            new_lo, new_r_lo = np.where(up, mid, new_lo), np.where(up, r_mid, new_r_lo)
            new_hi, new_r_hi = np.where(down, mid, new_hi), np.where(down, r_mid, new_r_hi)
            new_side = np.where(slow, 0.0, new_side)
        active = ~done
        lo, hi = np.where(active, new_lo, lo), np.where(active, new_hi, hi)
        r_lo, r_hi = np.where(active, new_r_lo, r_lo), np.where(active, new_r_hi, r_hi)
        side = np.where(active, new_side, side)
        result = np.where(active & hit, x, np.where(active, 0.5 * (lo + hi), result))
        done = done | hit | (hi - lo <= tol_l)
    return result


class HillMuscles:
    """The MTUs of a body on its model's path surrogate, P 2.3-2.10: rigid, elastic (backward
    Euler on the fibre length) or per-muscle ``auto`` tendons."""

    def __init__(self, body: Body, values: Mapping[str, Any]) -> None:
        self.muscle_names = body.muscle_names
        self.joint_names = body.joint_names
        try:
            self.paths = load_path_surrogate(values["paths"])
        except (OSError, KeyError, ValueError) as exc:
            raise BodyError(f"{body.path}: muscle parameter 'paths' = {values['paths']!r}: "
                            f"{exc}") from None
        missing = [m for m in self.muscle_names if m not in self.paths.muscles]
        if missing:
            raise BodyError(f"{body.path}: muscles {missing} have no path in the surrogate "
                            f"{values['paths']!r} (it has {list(self.paths.muscles)})")
        if tuple(self.paths.coordinates) != self.joint_names:
            raise BodyError(f"{body.path}: the path surrogate {values['paths']!r} is over the "
                            f"coordinates {list(self.paths.coordinates)}, the body's joints "
                            f"are {list(self.joint_names)}")
        self._rows = np.array([self.paths.muscles.index(m) for m in self.muscle_names])
        self.params = MTUParameters(*(np.array(body.muscle_parameter(f), dtype=float)
                                      for f in MTU_FIELDS),
                                    curve_set=values["curve_set"], names=self.muscle_names)
        self.dt = float(values["step_size"])
        self.tau_act = float(values["activation_time_constant"])
        self.tau_deact = float(values["deactivation_time_constant"])
        self.a_min = float(values["min_activation"])
        self.activation = clamp_activation(np.full(len(self.muscle_names),
                                                   float(values["initial_activation"])), self.a_min)
        self.tendon = str(values.get("tendon", "rigid"))
        n = len(self.muscle_names)
        if self.tendon == "rigid":
            elastic = np.zeros(n, dtype=bool)
        elif self.tendon == "elastic":
            elastic = np.ones(n, dtype=bool)
        else:
            elastic = ~tendon_is_rigid(self.params)
        #: per muscle: elastic tendon (fibre-length state) or rigid
        self.elastic = elastic
        self._elastic_index = np.flatnonzero(elastic)
        self._rigid_index = np.flatnonzero(~elastic)
        self._elastic_params = _subset(self.params, self._elastic_index)
        self._rigid_params = _subset(self.params, self._rigid_index)
        #: elastic muscles: fibre length l_M,k (m) and the velocity that reached it (m/s)
        self.fibre_length: np.ndarray | None = None
        self.fibre_velocity = np.zeros(len(self._elastic_index))
        self._step: tuple | None = None

    def _fibre(self, l_mt: np.ndarray, v_mt: np.ndarray, a: np.ndarray):
        """Per muscle: fibre length and velocity of the current state and the force F_T."""
        if self.tendon == "rigid":
            s = rigid_tendon_state(l_mt, v_mt, a, self.params)
            return s.fibre_length, s.fibre_velocity, s.tendon_force
        l_m, v_m, f_t = np.empty(len(l_mt)), np.empty(len(l_mt)), np.empty(len(l_mt))
        ri, ei = self._rigid_index, self._elastic_index
        if len(ri):
            s = rigid_tendon_state(l_mt[ri], v_mt[ri], a[ri], self._rigid_params)
            l_m[ri], v_m[ri], f_t[ri] = s.fibre_length, s.fibre_velocity, s.tendon_force
        if len(ei):
            l_m[ei], v_m[ei] = self.fibre_length, self.fibre_velocity
            f_t[ei] = tendon_force(l_mt[ei], self.fibre_length, self._elastic_params)
        return l_m, v_m, f_t

    def kinematics(self, position: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Muscles × [length, velocity, stretch, stretch_velocity]: l_MT, v_MT and the fibre's
        stretch from l_opt and its rate (m, m/s) in the current state."""
        q = np.asarray(position, dtype=np.float64)
        lengths, arms = self.paths.lengths_and_moment_arms(q)
        l_mt, r = lengths[self._rows], arms[self._rows]
        v_mt = -(r @ np.asarray(velocity, dtype=np.float64))
        if self.fibre_length is None and len(self._elastic_index):
            ei = self._elastic_index
            self.fibre_length = equilibrium_fibre_length(l_mt[ei], self.activation[ei],
                                                         self._elastic_params)
        l_m, v_m, _ = self._fibre(l_mt, v_mt, self.activation)
        self._step = (l_mt, v_mt, r)
        return np.column_stack([l_mt, v_mt, l_m - self.params.optimal_fibre_length, v_m])

    def forces(self, alpha_drive: np.ndarray, stiffness: np.ndarray,
               reflex_drive: np.ndarray) -> MuscleOutput:
        """The step's MTU forces in the current state (a_k, l_M,k), then the updates to k+1 of
        the activation and (elastic tendons) the fibre length."""
        if self._step is None:
            raise RuntimeError("forces() called before kinematics() for this step")
        l_mt, v_mt, r = self._step
        u = np.clip(np.asarray(alpha_drive) + np.asarray(reflex_drive), 0.0, 1.0)
        a = self.activation
        l_m, v_m, f_t = self._fibre(l_mt, v_mt, a)
        out = MuscleOutput(force=f_t, activation=a.copy(), fibre_length=l_m,
                           fibre_velocity=v_m,
                           optimal_length=self.params.optimal_fibre_length.copy(),
                           max_isometric_force=self.params.max_isometric_force.copy(), drive=u,
                           joint_torque=r.T @ f_t)
        self.activation = clamp_activation(
            a + self.dt * activation_derivative(u, a, self.tau_act, self.tau_deact, self.a_min),
            self.a_min)
        ei = self._elastic_index
        if len(ei):
            l_mt_next = l_mt[ei] + self.dt * v_mt[ei]       # extrapolated input (module doc)
            new = backward_euler_fibre_length(l_mt_next, self.fibre_length,
                                              self.activation[ei], self.dt,
                                              self._elastic_params)
            self.fibre_velocity = (new - self.fibre_length) / self.dt
            self.fibre_length = new
        return out


HILL_MTU = ModelKind({
    "paths": Param("", check_required, "path surrogate of the body's model "
                   "(muscle_model/data/paths/<name>.json, or a JSON file)"),
    "curve_set": Param("millard2012", check_choice("millard2012", "thelen2003"),
                       "OpenSim's curve set (muscle_model.curve_sets)"),
    "step_size": Param(0.001, check_positive,
                       "exchange step, s (the activation update's; = the plant's)"),
    "activation_time_constant": Param(TAU_ACTIVATION, check_positive, "τ_act, s (P 2.4: 10 ms)"),
    "deactivation_time_constant": Param(TAU_DEACTIVATION, check_positive,
                                        "τ_deact, s (P 2.4: 40 ms)"),
    "min_activation": Param(MIN_ACTIVATION, check_non_negative, "a_min (P 2.1.2: 0.01)"),
    "initial_activation": Param(MIN_ACTIVATION, check_non_negative,
                                "a(0), clamped to [a_min, 1]"),
    "tendon": Param("rigid", check_choice(*TENDONS),
                    "rigid (l_T = l_s), elastic (fibre-length state, backward Euler) or auto "
                    "(per muscle: rigid where hill_mtu.tendon_is_rigid)"),
}, HillMuscles, "P 2.3-2.10: Hill-type MTUs (rigid or elastic tendon) on an OpenSim model's "
   "path surrogate")
