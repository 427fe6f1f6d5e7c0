"""Computed muscle control (P 2.16–2.19, P 2.2): excitations that make the body track q_exp.

At every exchange step t_k (control interval T = the step Δt) with the plant state (q, q̇)
and the muscles' activations a_k:

1. PD target accelerations (P 2.16), k_p = λ² = 100, k_v = 2λ = 20 (P footnote 14):
   q̈* = q̈_exp(t + T) + k_v (q̇_exp(t) − q̇) + k_p (q_exp(t) − q)   (:func:`pd_target_acceleration`);
2. the torque the actuators must add at t + T (P 2.15 with the plant's passive torques, P 2.19):
   τ* = M q̈* + C + G − τ_passive at the state (q_p, q̇_p) predicted for t + T. The torque that
   acts over the step from t to t + T is already fixed — the muscles at a_k in the current
   state plus the reserve chosen one step earlier — so, given the plant's step
   (``plant_step``), the prediction is one step of the plant itself under that torque
   (the muscles' rigid-tendon torque rᵀ(a_k F_act + F_pass) at (q, q̇)). Without it:
   q_p = q + T q̇, q̇_p = q̇ + T q̈* (first order: it assumes q̈* was reached over the step).
   Why the plant step: the muscle forces fall with the shortening velocity (f_V), a damping
   D = Σ_m F_act,m f_V'/v_max r r ᵀ that the lock-step exchange applies explicitly (held over
   each step). A velocity error δ at t + T becomes a torque error −D δ over the next step,
   δ ← (I − T M⁻¹ D) δ: on the macaque arm (hand and forearm inertias ~1e-5 kg m²) the
   eigenvalues of T M⁻¹ D reach 3–7 at full activation (> 2: the error grows and alternates
   step to step). Predicting t + T from the torque actually applied removes δ (to the
   integrator's O(T²)), so the static optimization's forces are those the muscles will
   produce. With the plant's step, τ* is then the torque that, held over the next step,
   makes q̈* that step's mean acceleration — q̇(t + 2T) = q̇_p + T q̈* on the plant's own step
   (:func:`mean_acceleration_torque`; ``mean_acceleration``, default on) — rather than its
   acceleration at t + T only: the plant's joint dampers (P ch. 2, c = 0.01 N m s/rad) act
   within the step, and on the macaque's forearm (I/c ≈ 1.5 ms) they took a large part of
   the velocity change of a 1 ms step and most of a 5 ms one (the forward simulation then
   drifted from the reference as T grew: benchmarks/README.md, "Exchange step of the
   replays");
3. static optimization (P 2.17–2.18, :mod:`.static_optimization`) for the activations a_k+1
   at t + T: the muscles' rigid-tendon forces at (q_p, q̇_p), f_V at a_k (Thelen's f_V depends
   on a; linearized at the current value), passive fibre forces included — the forward
   model's own force law —, reserves τ_res penalized, and the activation bounds those
   reachable in one step from a_k (:func:`reachable_activation`), so the target is exactly
   attainable;
4. the excitation from the inverse of the activation dynamics (P 2.3–2.4 as the muscle model
   integrates them: one explicit Euler step per exchange step,
   a_k+1 = clip(a_k + Δt (u − â_k)/τ(u, â_k), a_min, 1)): :func:`excitation_for_activation`
   gives the u that lands on a_k+1 exactly.

Step 0 has no earlier step to have chosen its reserve: its reserve is the start reserve
τ(q, q̇, q̈_exp(0)) − τ_muscle(a_0) (muscles at a_0 in the initial state), so the first step
follows the reference whatever a_0 is (on the macaque arm a step without it kicks the
forearm, inertia 1.5e-5 kg m², to 7 rad/s). It is reported like every reserve. With a_0 the
static optimization at that state and q̈_exp(0) (:meth:`ComputedMuscleControl.static_activation`;
:func:`simulate_cmc`, and ``nmloop replay`` with ``initial_activation: static_optimization``)
it is that optimization's own reserve, 0 where the muscles can produce the torque; with one
scalar a_0 for every muscle it makes up the difference. The prediction of 2 uses the
rigid-tendon force law; with elastic tendons in the muscle model it is approximate.

The forward simulation (P 2.19) then applies the muscle torques of a_k+1 and the reserve
torques over the next step; :func:`simulate_cmc` runs this loop in process with the body's
own plant (``arm_dynamics.plants.build_plant``) and muscles (``muscle_model`` kind
``hill_mtu``), which is the loop the graph closes with the muscle node and the plant.

Units: rad, rad/s, rad/s², N·m, s; arrays in the body's joint / muscle order.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np

from arm_dynamics.passive_joints import passive_torques
from arm_dynamics.plants import build_plant, plant_parameters
from arm_dynamics.rigid_body import inverse_dynamics, mass_matrix
from muscle_model.activation import (MIN_ACTIVATION, TAU_ACTIVATION, TAU_DEACTIVATION,
                                     activation_derivative, clamp_activation,
                                     normalized_activation)
from muscle_model.muscles import build_muscles, muscle_parameters
from neuromuscular_common.body import Body, load_body
from neuromuscular_common.parameters import resolve

from .inverse_dynamics import JointTrajectory
from .static_optimization import MuscleSet, solve_static_optimization, solution_vector

#: P 2.2.4 footnote 14: k_p = λ² = 100, k_v = 2λ = 20 (1/s², 1/s).
POSITION_GAIN = 100.0
VELOCITY_GAIN = 20.0
#: Reserve actuators' optimal torque, N·m per coordinate (chosen: a reserve of 0.1 N·m costs
#: as much as one muscle at full activation).
RESERVE_OPTIMAL_TORQUE = 0.1
#: Torque probe of :func:`mean_acceleration_torque`'s forward differences, N·m.
MEAN_ACCELERATION_PROBE = 1e-6


def pd_target_acceleration(q_ref: np.ndarray, qd_ref: np.ndarray, qdd_ref_next: np.ndarray,
                           q: np.ndarray, qd: np.ndarray, kp: float | np.ndarray = POSITION_GAIN,
                           kv: float | np.ndarray = VELOCITY_GAIN) -> np.ndarray:
    """P 2.16: q̈*(t+T) = q̈_exp(t+T) + k_v (q̇_exp(t) − q̇(t)) + k_p (q_exp(t) − q(t))."""
    return (np.asarray(qdd_ref_next, dtype=float) + kv * (np.asarray(qd_ref) - qd)
            + kp * (np.asarray(q_ref) - q))


def activation_step(excitation: np.ndarray, activation: np.ndarray, dt: float,
                    tau_act: float = TAU_ACTIVATION, tau_deact: float = TAU_DEACTIVATION,
                    a_min: float = MIN_ACTIVATION) -> np.ndarray:
    """a_k+1 of one explicit Euler step of P 2.3–2.4, clamped to [a_min, 1] (the muscle model's
    update, ``muscle_model.hill_muscles.HillMuscles.advance``)."""
    a = np.asarray(activation, dtype=float)
    return clamp_activation(a + dt * activation_derivative(excitation, a, tau_act, tau_deact,
                                                           a_min), a_min)


def reachable_activation(activation: np.ndarray, dt: float, tau_act: float = TAU_ACTIVATION,
                         tau_deact: float = TAU_DEACTIVATION, a_min: float = MIN_ACTIVATION
                         ) -> tuple[np.ndarray, np.ndarray]:
    """(lowest, highest) a_k+1 reachable from a_k in one step: u = 0 and u = 1."""
    a = np.asarray(activation, dtype=float)
    return (activation_step(np.zeros_like(a), a, dt, tau_act, tau_deact, a_min),
            activation_step(np.ones_like(a), a, dt, tau_act, tau_deact, a_min))


#: Passes of the start's static optimization: each holds the elastic fibres at the previous
#: pass's activations (the first at a = 1; rigid tendons need one).
STATIC_START_PASSES = 4


def mean_acceleration_torque(plant_step: Callable[[np.ndarray, np.ndarray, np.ndarray, float],
                                                   tuple[np.ndarray, np.ndarray]],
                             q: np.ndarray, qd: np.ndarray, torque: np.ndarray,
                             qdd_target: np.ndarray, dt: float, t: float,
                             probe: float = MEAN_ACCELERATION_PROBE,
                             basis: np.ndarray | None = None) -> np.ndarray:
    """The torque that, held over one plant step of Δt from (q, q̇) at t, makes the step's
    mean acceleration the target: q̇(t + Δt) = q̇ + Δt q̈* (P 2.16's q̈* over the control
    interval T = Δt, as OpenSim's CMC integrates its targets over the interval).

    ``torque`` τ₀ = M q̈* + C + G − τ_passive at (q, q̇) (P 2.15) gives q̈* at the step's start
    only: the plant's dampers (c = 0.01 N m s/rad, P ch. 2) and ligaments act within the step,
    and on light segments they change the velocity on the scale of the step (the macaque's
    forearm, 1.5e-5 kg m²: I/c = 1.5 ms). One Newton step on the plant's own step
    (``plant_step``: (q, q̇, τ, t) → (q, q̇), τ held): τ = τ₀ + S⁻¹ (q̇ + Δt q̈* − q̇₁(τ₀)), with
    S = ∂q̇₁/∂τ by forward differences of ``probe`` N m per coordinate (the step is linear in
    τ but for M(q) and the ligaments' kinks over one step, so one step is enough). On a body
    with loop constraints (``basis`` N, the joint velocities that keep them closed) a torque
    J_cᵀλ moves nothing and S is singular: the correction is N z, z the least-squares solution
    of S N z = q̇ + Δt q̈* − q̇₁(τ₀) (probes along N's k columns; the target's part the loops
    allow).
    """
    tau0 = np.asarray(torque, dtype=float)
    target = np.asarray(qd, dtype=float) + dt * np.asarray(qdd_target, dtype=float)
    v0 = plant_step(q, qd, tau0, t)[1]
    n = len(tau0)
    directions = np.eye(n) if basis is None else np.asarray(basis, dtype=float)
    sens = np.empty((n, directions.shape[1]))
    for j in range(directions.shape[1]):
        sens[:, j] = (plant_step(q, qd, tau0 + probe * directions[:, j], t)[1] - v0) / probe
    if basis is None:
        return tau0 + np.linalg.solve(sens, target - v0)
    return tau0 + directions @ np.linalg.lstsq(sens, target - v0, rcond=None)[0]


def excitation_for_activation(target: np.ndarray, activation: np.ndarray, dt: float,
                              tau_act: float = TAU_ACTIVATION, tau_deact: float = TAU_DEACTIVATION,
                              a_min: float = MIN_ACTIVATION) -> np.ndarray:
    """The inverse of :func:`activation_step`: u ∈ [0, 1] with a_k+1 = ``target``.

    ȧ = (u − â)/τ (P 2.3) with τ = τ_act (0.5 + 1.5 â) if u > â else τ_deact/(0.5 + 1.5 â)
    (P 2.4): u > â exactly when the target is above a_k, so the branch is known and
    u = â + τ (a_k+1 − a_k)/Δt. Exact for targets in :func:`reachable_activation`'s range;
    clipped to [0, 1] otherwise.
    """
    a = clamp_activation(activation, a_min)
    a_hat = normalized_activation(a, a_min)
    rising = np.asarray(target) > a
    tau = np.where(rising, tau_act * (0.5 + 1.5 * a_hat), tau_deact / (0.5 + 1.5 * a_hat))
    return np.clip(a_hat + tau * (np.asarray(target, dtype=float) - a) / dt, 0.0, 1.0)


@dataclass(frozen=True)
class CMCStep:
    """One control step: excitation u_k and what it was computed from (body orders).

    target_activation a_k+1, target_acceleration q̈*, required_torque τ* (N·m), muscle_torque
    and reserve_torque (N·m) of the static optimization at t + T; acting_reserve: the reserve
    that acts over step k (the one chosen at k − 1; at k = 0 the start reserve, module doc).
    """

    excitation: np.ndarray
    target_activation: np.ndarray
    target_acceleration: np.ndarray
    required_torque: np.ndarray
    muscle_torque: np.ndarray
    reserve_torque: np.ndarray
    acting_reserve: np.ndarray


class ComputedMuscleControl:
    """P 2.16–2.18 for one body (module doc): :meth:`step` maps (t, q, q̇, a_k) → u_k.

    ``rigid_body``: the plant's Pinocchio body (its ``passive`` ligaments and dampers are
    what the plant adds); ``muscles``: the body's MTUs (:class:`.static_optimization.MuscleSet`);
    ``reference``: q_exp(t) (:class:`.inverse_dynamics.JointTrajectory`); ``dt``: the exchange
    step = control interval T, s; ``reserve_optimal_torque``: s per coordinate, N·m (None: no
    reserves); ``acceleration_weight``: c0 of P 2.17 (0: the torque equality);
    ``plant_step``: (q, q̇, τ, t) → (q, q̇) one step T of the plant under τ held (the module
    doc, 2; None: the first-order prediction); ``mean_acceleration`` (with ``plant_step``):
    τ* makes q̈* the mean acceleration of the plant's next step, not its initial one (module
    doc, 2; :func:`mean_acceleration_torque`).
    """

    def __init__(self, rigid_body: Any, muscles: MuscleSet, reference: JointTrajectory,
                 dt: float, kp: float = POSITION_GAIN, kv: float = VELOCITY_GAIN,
                 reserve_optimal_torque: float | None = RESERVE_OPTIMAL_TORQUE,
                 tau_act: float = TAU_ACTIVATION, tau_deact: float = TAU_DEACTIVATION,
                 a_min: float = MIN_ACTIVATION, acceleration_weight: float = 0.0,
                 plant_step: Callable[[np.ndarray, np.ndarray, np.ndarray, float],
                                      tuple[np.ndarray, np.ndarray]] | None = None,
                 mean_acceleration: bool = True) -> None:
        if dt <= 0:
            raise ValueError(f"control interval {dt} must be > 0")
        self.rb, self.muscles, self.reference = rigid_body, muscles, reference
        self.dt, self.kp, self.kv = float(dt), kp, kv
        n_j = len(muscles.joint_names)
        self.reserve = (None if reserve_optimal_torque is None
                        else np.full(n_j, float(reserve_optimal_torque)))
        self.tau_act, self.tau_deact, self.a_min = tau_act, tau_deact, a_min
        self.acceleration_weight = float(acceleration_weight)
        self._x0: np.ndarray | None = None
        self.plant_step = plant_step
        self.mean_acceleration = bool(mean_acceleration) and plant_step is not None
        self._acting_reserve = np.zeros(n_j)   # the reserve acting over the current step
        self._first = True

    def required_torque(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """τ = M q̈ + C + G − τ_passive(q, q̇): what muscles and reserves add (P 2.15, 2.19)."""
        return inverse_dynamics(self.rb, q, qd, qdd) - passive_torques(q, qd, self.rb.passive)

    def muscle_torque(self, q: np.ndarray, qd: np.ndarray, activation: np.ndarray) -> np.ndarray:
        """rᵀ (a F_act + F_pass), N·m: the rigid-tendon MTUs' joint torques at (q, q̇), a."""
        l_mt, v_mt, r = self.muscles.geometry(q, qd)
        f_act, f_pass = self.muscles.force_coefficients(l_mt, v_mt, activation, True)
        return r.T @ (np.asarray(activation, dtype=float) * f_act + f_pass)

    def loop_basis(self, q: np.ndarray) -> np.ndarray | None:
        """The joint velocities that keep the body's loops closed at q (None without loops):
        the static optimization's equality holds along them (:mod:`.static_optimization`)."""
        general = getattr(self.rb, "general", None)
        return None if general is None else general.loop_velocity_basis(q)

    def static_activation(self, q: np.ndarray, qd: np.ndarray | None = None,
                          qdd: np.ndarray | None = None) -> np.ndarray:
        """Activations of the static optimization (P 2.17–2.18) at (q, q̇, q̈) (default q̇ = q̈
        = 0: those that hold pose q at rest), e.g. a(0) of a run.

        At the run's first state and q̈_exp(0) the muscles at these activations produce the
        torque step 0 needs, so the start reserve (module doc) is the static optimization's
        own reserve there (0 where the muscles can produce the torque).
        """
        q = np.asarray(q, dtype=float)
        qd = np.zeros_like(q) if qd is None else np.asarray(qd, dtype=float)
        qdd = np.zeros_like(q) if qdd is None else np.asarray(qdd, dtype=float)
        l_mt, v_mt, r = self.muscles.geometry(q, qd)
        tau, basis = self.required_torque(q, qd, qdd), self.loop_basis(q)
        operating = 1.0
        for _ in range(STATIC_START_PASSES):   # elastic tendons: held at the solution's a
            f_act, f_pass = self.muscles.force_coefficients(l_mt, v_mt, operating, True)
            s = solve_static_optimization(r, f_act, f_pass, tau, self.a_min, 1.0, self.reserve,
                                          loop_basis=basis)
            if np.all(operating == s.activation):
                break
            operating = s.activation
        return s.activation

    def step(self, t: float, q: np.ndarray, qd: np.ndarray, activation: np.ndarray) -> CMCStep:
        """u_k at time t from the state (q, q̇) and the activations a_k (module doc, 1–4)."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        q_ref, qd_ref, _ = self.reference.at(t)
        qdd_next = self.reference.at(t + self.dt)[2]
        qdd_star = pd_target_acceleration(q_ref, qd_ref, qdd_next, q, qd, self.kp, self.kv)
        if self._first:
            self._first = False
            if self.reserve is not None:   # start reserve: step 0 as the CMC wants it
                self._acting_reserve = (self.required_torque(q, qd, self.reference.at(t)[2])
                                        - self.muscle_torque(q, qd, activation))
        acting = self._acting_reserve
        if self.plant_step is None:
            q_p, qd_p = q + self.dt * qd, qd + self.dt * qdd_star
        else:
            q_p, qd_p = self.plant_step(q, qd, self.muscle_torque(q, qd, activation)
                                        + self._acting_reserve, t)
        basis = self.loop_basis(q_p)
        tau = self.required_torque(q_p, qd_p, qdd_star)
        if basis is not None:       # its part the loops' constraint forces J_cᵀλ would hold
            tau = basis @ (basis.T @ tau)
        if self.mean_acceleration:
            tau = mean_acceleration_torque(self.plant_step, q_p, qd_p, tau, qdd_star, self.dt,
                                           t + self.dt, basis=basis)
        l_mt, v_mt, r = self.muscles.geometry(q_p, qd_p)
        f_act, f_pass = self.muscles.force_coefficients(l_mt, v_mt, activation, True)
        lo, hi = reachable_activation(activation, self.dt, self.tau_act, self.tau_deact,
                                      self.a_min)
        so = solve_static_optimization(
            r, f_act, f_pass, tau, lo, hi, self.reserve, self._x0, self.acceleration_weight,
            mass_matrix(self.rb, q_p) if self.acceleration_weight > 0 else None,
            loop_basis=basis)
        if not so.success:
            raise RuntimeError(f"CMC at t = {t:.4f} s: static optimization failed (torque "
                               f"residual {so.residual.tolist()} N m); allow reserves")
        self._x0 = solution_vector(so, self.reserve)
        self._acting_reserve = so.reserve_torque
        u = excitation_for_activation(so.activation, activation, self.dt, self.tau_act,
                                      self.tau_deact, self.a_min)
        return CMCStep(u, so.activation, qdd_star, tau, so.muscle_torque, so.reserve_torque,
                       acting)


@dataclass(frozen=True)
class CMCRun:
    """A CMC forward simulation, sampled at every exchange step k = 0..N.

    time (N+1,) s; position, velocity (N+1, n_j); reference_position (N+1, n_j);
    activation, excitation (N+1, n_m); muscle_torque, reserve_torque (N+1, n_j) N·m — the
    torques acting over step k (muscles at a_k, the reserve chosen for it).
    """

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    reference_position: np.ndarray
    activation: np.ndarray
    excitation: np.ndarray
    muscle_torque: np.ndarray
    reserve_torque: np.ndarray


def simulate_cmc(body: Body | str, reference: JointTrajectory, duration: float,
                 step_size: float = 0.001, plant_values: Mapping[str, Any] | None = None,
                 muscle_values: Mapping[str, Any] | None = None, **cmc_options: Any) -> CMCRun:
    """Run CMC in closed loop with the body's plant and ``hill_mtu`` muscles, in process.

    Start: the reference's q, q̇ at t = 0, the static optimization's activations at that
    state and q̈_exp(0) (:meth:`ComputedMuscleControl.static_activation`: step 0's start
    reserve is then that optimization's reserve, not the gap left by uniform activations). Per step k: the muscles' kinematics
    at (q_k, q̇_k) (their activation becomes a_k), u_k = CMC(t_k, q_k, q̇_k, a_k), the muscle
    torques of a_k plus the reserve chosen at k − 1, one plant step (RK4, torque held).
    ``plant_values``/``muscle_values`` override the body's kind parameters; ``cmc_options``
    go to :class:`ComputedMuscleControl` (kp, kv, reserve_optimal_torque, acceleration_weight).
    """
    body = load_body(body) if isinstance(body, str) else body
    plant = build_plant(body, resolve(plant_parameters(body), dict(plant_values or {}),
                                      "plant parameters"))
    mvalues = resolve(muscle_parameters(body), {"step_size": step_size, **(muscle_values or {})},
                      "muscle parameters")
    muscles = build_muscles(body, mvalues)
    cmc = ComputedMuscleControl(plant.rigid_body, MuscleSet.from_body(body), reference, step_size,
                                tau_act=mvalues["activation_time_constant"],
                                tau_deact=mvalues["deactivation_time_constant"],
                                a_min=mvalues["min_activation"],
                                plant_step=lambda q, qd, tau, t: plant.step(q, qd, tau,
                                                                            step_size, t),
                                **cmc_options)
    q, qd, qdd = reference.at(0.0)
    q, qd = plant.initial_state(q, qd)
    muscles.activation = clamp_activation(cmc.static_activation(q, qd, qdd), cmc.a_min)
    steps = int(round(duration / step_size))
    rec: dict[str, list] = {k: [] for k in ("time", "position", "velocity", "reference_position",
                                            "activation", "excitation", "muscle_torque",
                                            "reserve_torque")}
    for k in range(steps + 1):
        t = k * step_size
        muscles.kinematics(q, qd)
        a = muscles.activation.copy()
        ctrl = cmc.step(t, q, qd, a)
        reserve = ctrl.acting_reserve
        out = muscles.forces(ctrl.excitation, np.zeros_like(a), np.zeros_like(a))
        for key, value in (("time", t), ("position", q), ("velocity", qd),
                           ("reference_position", reference.at(t)[0]), ("activation", a),
                           ("excitation", ctrl.excitation), ("muscle_torque", out.joint_torque),
                           ("reserve_torque", reserve)):
            rec[key].append(np.array(value, dtype=float))
        if k < steps:
            q, qd = plant.step(q, qd, out.joint_torque + reserve, step_size, t)
    return CMCRun(*(np.array(rec[f]) for f in ("time", "position", "velocity",
                                               "reference_position", "activation", "excitation",
                                               "muscle_torque", "reserve_torque")))
