"""Static optimization: muscle activations that produce the required joint torques (P 2.17–2.18).

Per time sample, with the muscle forces linear in the activations (rigid tendon, the
force-length-velocity multipliers evaluated at the sample's fibre length and velocity):

    F_m(a_m) = a_m F_act,m + F_pass,m,
    F_act,m = F_max f_L(l̃_M) f_V(ṽ_M) cos α,   F_pass,m = F_max f_PE(l̃_M) cos α    (P 2.5)

(along the tendon, N; :func:`force_coefficients`), the torque equality of P 2.18 with reserve
torques τ_res = s ρ (s: the reserves' optimal torque per coordinate, N·m, ρ their control),

    Σ_m r_jm (a_m F_act,m + F_pass,m) + s_j ρ_j = τ_j                              (P 2.18)

(on a body with loop constraints, the TSM's AC joint, only its part Nᵀ(·) along the joint
velocities N that keep the loops closed: the rest, J_cᵀλ, the constraints hold, whatever the
actuators do) and the cost of P 2.17 (exponent 2, "as generally recommended", P 2.2.4)

    J = Σ_m a_m² + Σ_j ρ_j²                          (c0 = 0: the equality holds exactly)
    J = Σ_m a_m² + Σ_j ρ_j² + c0 Σ_j ω_j (q̈*_j − q̈_j)²   (c0 > 0, the "acceleration term":
        the equality is replaced by this penalty, q̈ − q̈* = M⁻¹ (τ_muscle + τ_res − τ))

subject to a_lo ≤ a ≤ a_hi. Reserves are penalized like an activation of ρ = τ_res/s
(OpenSim's reserve-actuator convention: a small optimal torque s makes them expensive) and
reported.

Solvers. With reserves (s_j > 0) and c0 = 0 the reserves are free variables that appear in
the equality only, so the equality *defines* them, ρ_j = (b − A a)_j / s_j with
A = rᵀ diag(F_act), b = τ − rᵀ F_pass, and substituting turns the equality-constrained
problem into the bounded least squares

    min_a  Σ_m a_m² + Σ_j ((b − A a)_j / s_j)²,   a_lo ≤ a ≤ a_hi

(on a body with loops: the least-cost reserves of the projected equality,
ρ_τ = S² N (Nᵀ S² N)⁻¹ Nᵀ (b − A a), S = diag(s), and the penalty ‖G (b − A a)‖² with
G = (Nᵀ S² N)^(−1/2) Nᵀ, which is ‖S⁻¹(b − A a)‖² when N = I)
— the same problem, not an approximation of it: every a feasible in one is feasible in the
other with the same cost, so the minimizers coincide and the torque equality holds to
rounding (the reserves absorb what the muscles do not produce; their penalty 1/s² is the
only thing that keeps them small). It is solved exactly by
:mod:`.box_qp` (semismooth Newton on its m-variable dual; the optimal activations are
a = clip(Aᵀρ/s, a_lo, a_hi)), warm-started from the previous sample's reserves.
c0 > 0: the acceleration-penalty form, a bounded least squares in [a, ρ] (ρ unbounded),
solved by the same routine. No reserves and c0 = 0 (OpenSim's setup, a hard equality with
nothing to absorb it): SLSQP (``scipy.optimize.minimize``), analytic gradients, warm-started.

OpenSim's StaticOptimization (``use_muscle_physiology`` true) is this problem with c0 = 0, no
reserves unless the setup adds actuators, the muscles' capacities F_act from
``calcInextensibleTendonActiveFiberForce(s, 1.0)`` — rigid tendon, f_V at activation 1 —, and
no passive fibre force (the muscles' actuation is overridden by a · F_act). ``OPENSIM_SO``
holds those choices (``fv_activation=1``, ``passive=False``) for like-for-like comparisons.

Units: m, m/s, N, N·m, rad; a muscle axis in the order of the :class:`MuscleSet`.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from muscle_model.hill_mtu import MTUParameters, rigid_tendon_state
from muscle_model.path_surrogate import PathSurrogate
from neuromuscular_common.body import Body, BodyError

from .box_qp import solve_box_qp

#: SLSQP's tolerance on the cost (activations² ≈ 1e-4 … 1).
SLSQP_FTOL = 1e-12
#: Torque-equality residual accepted from SLSQP, N·m (well below the 5 % ID comparison).
EQUALITY_TOL = 1e-6
#: OpenSim StaticOptimization's muscle model: f_V at activation 1, no passive fibre force.
OPENSIM_SO = {"fv_activation": 1.0, "passive": False}


class MuscleSet:
    """The MTUs of a body on its path surrogate: geometry and linear force coefficients.

    ``paths``: the surrogate over the body's joints; ``params``: one entry per muscle;
    ``muscle_names``: the body's muscle order (the surrogate's rows are picked by name);
    ``groups``: (muscle indices, parameters, elastic tendon) of muscles whose curves or
    tendon models differ (a body's own curve properties and fibre damping:
    :meth:`muscle_model.hill_muscles.HillMuscles.parameter_groups`; default one rigid-tendon
    group, ``params``).
    """

    def __init__(self, paths: PathSurrogate, params: MTUParameters,
                 muscle_names: Sequence[str],
                 groups: Sequence[tuple[np.ndarray, MTUParameters, bool]] | None = None) -> None:
        missing = [m for m in muscle_names if m not in paths.muscles]
        if missing:
            raise KeyError(f"muscles {missing} have no path in the surrogate "
                           f"(it has {list(paths.muscles)})")
        self.paths = paths
        self.params = params
        self.muscle_names = tuple(muscle_names)
        self.joint_names = tuple(paths.coordinates)
        self._rows = np.array([paths.muscles.index(m) for m in muscle_names])
        self.groups = list(groups) if groups is not None else [(np.arange(len(muscle_names)),
                                                                 params, False)]

    @classmethod
    def from_body(cls, body: Body) -> "MuscleSet":
        """The body's ``hill_mtu`` muscles as the muscle kind builds them with its defaults
        (:class:`muscle_model.hill_muscles.HillMuscles`: its paths — a surrogate, an .osim's
        exact paths, or both per muscle —, curve sets, each muscle's own curve properties,
        fibre damping, v_max and pennation cap)."""
        from muscle_model.hill_muscles import HillMuscles
        from muscle_model.muscles import muscle_parameters
        from neuromuscular_common.parameters import resolve

        spec = body.muscle_model
        if spec is None or spec.kind != "hill_mtu":
            raise BodyError(f"{body.path}: static optimization needs muscle kind 'hill_mtu', "
                            f"body {body.name!r} has {spec.kind if spec else None!r}")
        hill = HillMuscles(body, resolve(muscle_parameters(body), {}, f"{body.path}: muscles"))
        return cls(hill.paths, hill.params, body.muscle_names, hill.parameter_groups())

    def geometry(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(l_MT (…, n_m) m, v_MT = −r·q̇ (…, n_m) m/s, r (…, n_m, n_j) m) at q (…, n_j)."""
        lengths, arms = self.paths.lengths_and_moment_arms(np.asarray(q, dtype=float))
        l_mt, r = lengths[..., self._rows], arms[..., self._rows, :]
        v_mt = -np.einsum("...mj,...j->...m", r, np.asarray(qd, dtype=float))
        return l_mt, v_mt, r

    def force_coefficients(self, l_mt: np.ndarray, v_mt: np.ndarray,
                           fv_activation: float | np.ndarray = 1.0, passive: bool = True
                           ) -> tuple[np.ndarray, np.ndarray]:
        """(F_act, F_pass) along the tendon, N (P 2.5): F = a F_act + F_pass at a fibre length
        held: the rigid tendon's (l_T = l_s), or an elastic tendon's static equilibrium at the
        activation ``fv_activation`` (:func:`muscle_model.hill_mtu.equilibrium_fibre_length`:
        the force is then the MTU's own at that activation; OpenSim's CMC likewise holds the
        fibre state); the fibre velocity v_MT cos α either way.

        ``fv_activation``: the activation at which f_V and an elastic fibre are evaluated
        (Thelen's f_V depends on it; Millard's does not); ``passive``: False drops the passive
        fibre force (OpenSim SO). A slack MTU (l_MT − l_s shorter than the fibre can be) has
        both 0.
        """
        l_mt, v_mt = np.asarray(l_mt, dtype=float), np.asarray(v_mt, dtype=float)
        f_act, f_pass = np.zeros(l_mt.shape), np.zeros(l_mt.shape)
        fv_a = np.asarray(fv_activation, dtype=float)
        for index, p, elastic in self.groups:
            a_op = fv_a[..., index] if fv_a.ndim else fv_a
            if elastic:
                s = _held_fibre_state(l_mt[..., index], v_mt[..., index], a_op, p)
                slack = s.tendon_force <= 0.0
            else:
                s = rigid_tendon_state(l_mt[..., index], v_mt[..., index], a_op, p)
                slack = (l_mt[..., index] - p.tendon_slack_length
                         < s.fibre_length * np.cos(s.pennation_angle) * (1.0 - 1e-12))
            cos_a = np.cos(s.pennation_angle)
            f_act[..., index] = np.where(slack, 0.0, p.max_isometric_force * s.active_force_length
                                         * s.force_velocity * cos_a)
            # the fibre damping β ṽ (Millard's damped model) does not scale with a: passive
            f_pass[..., index] = np.where(slack | (not passive), 0.0, p.max_isometric_force
                                          * (s.passive_force_length + p.fibre_damping
                                             * s.norm_fibre_velocity) * cos_a)
        return f_act, f_pass


def _held_fibre_state(l_mt: np.ndarray, v_mt: np.ndarray, activation, params: MTUParameters):
    """An elastic-tendon MTU's fibre at its static equilibrium for ``activation`` (its tendon
    force, pennation, f_L, f_PE; f_V at v_MT cos α): :meth:`MuscleSet.force_coefficients`."""
    from muscle_model import pennation
    from muscle_model.hill_mtu import MTUState, equilibrium_fibre_length, tendon_force, tendon_length

    a = np.clip(np.asarray(activation, dtype=float), 0.0, 1.0)
    l_m = equilibrium_fibre_length(l_mt, a, params)
    alpha = pennation.pennation_angle(l_m, params.height, params.pennation_cap)
    v_m = np.asarray(v_mt, dtype=float) * np.cos(alpha)
    l_n, v_n = l_m / params.optimal_fibre_length, v_m / params.max_velocity
    c = params.curves
    f_l, f_pe, f_v = c.active_force_length(l_n), c.passive_force_length(l_n), c.force_velocity(v_n, a)
    f_t = tendon_force(l_mt, l_m, params)
    return MTUState(l_m, v_m, alpha, tendon_length(l_mt, l_m, params), f_l, f_pe, f_v,
                    f_t / params.max_isometric_force,
                    params.max_isometric_force * (a * f_l * f_v + f_pe + params.fibre_damping * v_n),
                    f_t, l_n, v_n)


@dataclass(frozen=True)
class SOSolution:
    """One sample's static optimization.

    Attributes:
        activation: a (n_m,).
        reserve_torque: τ_res (n_j,), N·m (zeros without reserves).
        muscle_torque: Σ_m r_jm F_m (n_j,), N·m.
        force: F_m = a F_act + F_pass (n_m,), N.
        residual: muscle + reserve − required torque (n_j,), N·m.
        success: the solver converged (and, c0 = 0, met EQUALITY_TOL).
    """

    activation: np.ndarray
    reserve_torque: np.ndarray
    muscle_torque: np.ndarray
    force: np.ndarray
    residual: np.ndarray
    success: bool


def solve_static_optimization(moment_arms: np.ndarray, active: np.ndarray, passive: np.ndarray,
                              required: np.ndarray, lower: float | np.ndarray = 0.0,
                              upper: float | np.ndarray = 1.0,
                              reserve_optimal_torque: np.ndarray | None = None,
                              x0: np.ndarray | None = None, acceleration_weight: float = 0.0,
                              mass_matrix: np.ndarray | None = None,
                              joint_weights: np.ndarray | None = None,
                              loop_basis: np.ndarray | None = None) -> SOSolution:
    """P 2.17–2.18 at one sample (module doc).

    Args:
        moment_arms: r (n_m, n_j), m (r = −∂l_MT/∂q).
        active, passive: F_act, F_pass (n_m,), N (:meth:`MuscleSet.force_coefficients`).
        required: τ (n_j,), N·m, the torque the actuators must produce (inverse dynamics).
        lower, upper: activation bounds (scalars or (n_m,)).
        reserve_optimal_torque: s (n_j,) N·m per coordinate, or None for no reserves.
        x0: warm start [a, ρ] (a previous solution's :func:`solution_vector`; the box QP
            starts its dual from ρ).
        acceleration_weight: c0 of P 2.17 (0: torque equality; > 0: acceleration penalty,
            needs ``mass_matrix`` M(q) (n_j, n_j)); joint_weights: ω_j (default 1).
        loop_basis: N (n_j, k), the joint velocities that keep a body's loops closed
            (:meth:`arm_dynamics.osim_multibody.OsimMultibody.loop_velocity_basis`): the
            equality holds along N only (module doc; needs reserves, c0 = 0). ``residual`` is
            then the part the constraints hold, J_cᵀλ.
    """
    r = np.asarray(moment_arms, dtype=float)
    n_m, n_j = r.shape
    scale = (np.zeros(0) if reserve_optimal_torque is None
             else np.asarray(reserve_optimal_torque, dtype=float) * np.ones(n_j))
    n_r = scale.size
    a_mat = np.hstack([r.T * np.asarray(active, dtype=float)[None, :],
                       np.diag(scale) if n_r else np.zeros((n_j, 0))])
    b = np.asarray(required, dtype=float) - r.T @ np.asarray(passive, dtype=float)
    lo = np.concatenate([np.broadcast_to(np.asarray(lower, dtype=float), (n_m,)),
                         np.full(n_r, -np.inf)])
    hi = np.concatenate([np.broadcast_to(np.asarray(upper, dtype=float), (n_m,)),
                         np.full(n_r, np.inf)])
    if np.any(lo[:n_m] > hi[:n_m]):
        raise ValueError("activation lower bound above the upper bound")
    if loop_basis is not None and (not n_r or acceleration_weight > 0.0):
        raise ValueError("the static optimization of a body with loops needs reserves and c0 = 0")
    if acceleration_weight > 0.0:
        if mass_matrix is None:
            raise ValueError("the acceleration term (c0 > 0) needs the mass matrix")
        w = np.ones(n_j) if joint_weights is None else np.asarray(joint_weights, dtype=float)
        m_inv = np.linalg.inv(np.asarray(mass_matrix, dtype=float))
        g = np.sqrt(acceleration_weight * w)[:, None] * m_inv
        qp = solve_box_qp(g @ a_mat, g @ b, lo, hi)
        x, ok = qp.x, qp.success
    elif n_r:
        if np.any(scale <= 0):
            raise ValueError("reserve optimal torques must be > 0")
        # the reserves eliminated: ρ = (b − A a)/s (module doc, "Solvers")
        a_only = a_mat[:, :n_m]
        if loop_basis is None:
            warm = None if x0 is None else np.asarray(x0, dtype=float)[n_m:]   # y = ρ
            qp = solve_box_qp(a_only / scale[:, None], b / scale, lo[:n_m], hi[:n_m], warm)
            x = np.concatenate([qp.x, (b - a_only @ qp.x) / scale])
        else:
            n = np.asarray(loop_basis, dtype=float)
            w, v = np.linalg.eigh(n.T @ (scale[:, None] ** 2 * n))
            g = (v / np.sqrt(w)) @ v.T @ n.T                          # (Nᵀ S² N)^(−1/2) Nᵀ
            warm = None if x0 is None else g @ (scale * np.asarray(x0, dtype=float)[n_m:])
            qp = solve_box_qp(g @ a_only, g @ b, lo[:n_m], hi[:n_m], warm)
            rest = n @ np.linalg.solve(n.T @ (scale[:, None] ** 2 * n), n.T @ (b - a_only @ qp.x))
            x = np.concatenate([qp.x, scale * rest])
        ok = qp.success
    else:
        start = np.clip(np.zeros(n_m + n_r) if x0 is None else np.asarray(x0, dtype=float),
                        lo, hi)
        norm = 1.0 / max(1.0, float(np.max(np.abs(b))))
        from scipy.optimize import minimize
        res = minimize(lambda x: float(x @ x), start, jac=lambda x: 2.0 * x, method="SLSQP",
                       bounds=list(zip(lo, hi)),
                       constraints=[{"type": "eq", "fun": lambda x: norm * (a_mat @ x - b),
                                     "jac": lambda x: norm * a_mat}],
                       options={"ftol": SLSQP_FTOL, "maxiter": 500})
        x = np.clip(res.x, lo, hi)
        ok = bool(res.success) and float(np.max(np.abs(a_mat @ x - b))) <= EQUALITY_TOL
    a = x[:n_m]
    reserve = scale * x[n_m:] if n_r else np.zeros(n_j)
    force = a * active + passive
    muscle_torque = r.T @ force
    return SOSolution(a, reserve, muscle_torque, force,
                      muscle_torque + reserve - np.asarray(required, dtype=float), ok)


def solution_vector(s: SOSolution, reserve_optimal_torque: np.ndarray | None) -> np.ndarray:
    """[a, ρ] of a solution, to warm-start the next sample."""
    if reserve_optimal_torque is None:
        return s.activation.copy()
    return np.concatenate([s.activation, s.reserve_torque / reserve_optimal_torque])


@dataclass(frozen=True)
class SOTrajectory:
    """Static optimization over T samples: activation (T, n_m), reserve_torque (T, n_j),
    muscle_torque (T, n_j), force (T, n_m), residual (T, n_j), success (T,)."""

    activation: np.ndarray
    reserve_torque: np.ndarray
    muscle_torque: np.ndarray
    force: np.ndarray
    residual: np.ndarray
    success: np.ndarray


def static_optimization(muscles: MuscleSet, q: np.ndarray, qd: np.ndarray,
                        required: np.ndarray, lower: float = 0.0, upper: float = 1.0,
                        reserve_optimal_torque: np.ndarray | None = None,
                        fv_activation: float = 1.0, passive: bool = True) -> SOTrajectory:
    """P 2.17–2.18 (c0 = 0) at every sample of (q, q̇) (T, n_j) for the torques ``required``
    (T, n_j) N·m (inverse dynamics), warm-started sample to sample.

    ``fv_activation``/``passive``: the force model (:meth:`MuscleSet.force_coefficients`;
    ``**OPENSIM_SO`` for OpenSim's); raises RuntimeError naming the first sample that failed.
    """
    l_mt, v_mt, r = muscles.geometry(q, qd)
    f_act, f_pass = muscles.force_coefficients(l_mt, v_mt, fv_activation, passive)
    out, x0 = [], None
    for k in range(len(l_mt)):
        s = solve_static_optimization(r[k], f_act[k], f_pass[k], required[k], lower, upper,
                                      reserve_optimal_torque, x0)
        if not s.success:
            raise RuntimeError(f"static optimization failed at sample {k}: torque residual "
                               f"{s.residual.tolist()} N m (add reserves?)")
        out.append(s)
        x0 = solution_vector(s, reserve_optimal_torque)
    return SOTrajectory(*(np.array([getattr(s, f) for s in out])
                          for f in ("activation", "reserve_torque", "muscle_torque", "force",
                                    "residual", "success")))
