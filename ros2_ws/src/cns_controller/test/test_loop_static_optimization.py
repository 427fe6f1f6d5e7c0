"""Static optimization and CMC's torque on a body with a loop constraint (the TSM's AC joint).

- The loop's joint-velocity basis N is orthonormal and spans the velocities that keep the AC
  gap closed (J_c N = 0, to the Jacobian's rounding), k = 11 − 3 = 8.
- With N the equality holds along N only: Nᵀ(τ_m + τ_r − τ) = 0 (1e-9 N m), the reserves are
  the least-cost ones of the projected equality (an added J_cᵀλ direction changes nothing:
  the same activations to 1e-9), and the cost is below that of the full equality.
- N = I is the unconstrained problem: the same solution (1e-12).
- The SO's muscle set is the muscle kind's: its forces at a rigid-tendon muscle's state are
  HillMuscles' (each muscle's own curve properties and fibre damping), to 1e-9 N; an elastic
  one at rest is held at its static equilibrium, HillMuscles' initial fibre state: the same
  force (1e-6 relative: the equilibrium's bisection tolerance).
"""
from __future__ import annotations

import numpy as np
import pytest

from arm_dynamics.plants import build_plant, plant_parameters
from cns_controller.static_optimization import MuscleSet, solve_static_optimization
from muscle_model.muscles import build_muscles, muscle_parameters
from neuromuscular_common.body import load_body
from neuromuscular_common.parameters import resolve

BODY = "tsm-shoulder-pyomeca"


@pytest.fixture(scope="module")
def tsm():
    body = load_body(BODY)
    plant = build_plant(body, resolve(plant_parameters(body), {}, "plant"))
    rb = plant.rigid_body
    q = np.array([-0.27, -0.03, -0.07, -0.03, 0.2, 0.06, -0.43, 0.65, -0.32, 0.25, -0.02])
    q, _ = plant.initial_state(q, np.zeros(len(q)))
    return body, rb, q


def test_the_loop_basis_spans_the_velocities_that_keep_the_ac_joint_closed(tsm):
    _, rb, q = tsm
    n = rb.general.loop_velocity_basis(q)
    assert n.shape == (11, 8)
    np.testing.assert_allclose(n.T @ n, np.eye(8), atol=1e-12)
    h = 1e-6
    for k in range(8):                     # moving along N keeps the gap closed (to h²)
        gap = rb.general.constraint_gap(q + h * n[:, k])
        assert np.abs(gap).max() < 1e-9, k


def test_the_projected_equality_and_its_least_cost_reserves(tsm):
    body, rb, q = tsm
    muscles = MuscleSet.from_body(body)
    l_mt, v_mt, r = muscles.geometry(q, np.zeros(11))
    f_act, f_pass = muscles.force_coefficients(l_mt, v_mt, 1.0)
    rng = np.random.default_rng(3)
    tau = rng.normal(scale=2.0, size=11)
    n = rb.general.loop_velocity_basis(q)
    reserve = np.full(11, 1.0)
    sol = solve_static_optimization(r, f_act, f_pass, tau, 0.01, 1.0, reserve, loop_basis=n)
    assert sol.success
    np.testing.assert_allclose(n.T @ (sol.muscle_torque + sol.reserve_torque - tau), 0.0,
                               atol=1e-9)
    # a torque the constraint holds (J_cᵀλ: orthogonal to N) changes nothing
    jc_dir = np.linalg.svd(n.T)[2][-3:].T @ rng.normal(size=3)
    again = solve_static_optimization(r, f_act, f_pass, tau + 50.0 * jc_dir, 0.01, 1.0, reserve,
                                      loop_basis=n)
    np.testing.assert_allclose(again.activation, sol.activation, atol=1e-9)
    np.testing.assert_allclose(n.T @ again.reserve_torque, n.T @ sol.reserve_torque, atol=1e-9)
    full = solve_static_optimization(r, f_act, f_pass, tau, 0.01, 1.0, reserve)
    cost = lambda s: float(s.activation @ s.activation + np.sum((s.reserve_torque / reserve) ** 2))
    assert cost(sol) <= cost(full) + 1e-12
    # N = I: the unconstrained problem
    same = solve_static_optimization(r, f_act, f_pass, tau, 0.01, 1.0, reserve,
                                     loop_basis=np.eye(11))
    np.testing.assert_allclose(same.activation, full.activation, atol=1e-12)
    np.testing.assert_allclose(same.reserve_torque, full.reserve_torque, atol=1e-12)
    with pytest.raises(ValueError, match="needs reserves"):
        solve_static_optimization(r, f_act, f_pass, tau, 0.01, 1.0, None, loop_basis=n)


def test_the_so_muscles_are_the_muscle_kinds_own(tsm):
    """Rigid-tendon muscles of the TSM (own curve properties, fibre damping 0.1): the SO's
    a F_act + F_pass is HillMuscles' fibre force along the tendon."""
    body, rb, q = tsm
    muscles = MuscleSet.from_body(body)
    qd = np.linspace(-0.3, 0.3, 11)
    l_mt, v_mt, r = muscles.geometry(q, qd)
    hill = build_muscles(body, resolve(muscle_parameters(body), {}, "muscles"))
    hill.activation = np.full(len(body.muscles), 0.3)
    hill.kinematics(q, qd)
    force = hill.forces(np.zeros(33), np.zeros(33), np.zeros(33)).force
    f_act, f_pass = muscles.force_coefficients(l_mt, v_mt, 0.3)
    rigid = ~hill.elastic
    assert rigid.sum() >= 10
    np.testing.assert_allclose((0.3 * f_act + f_pass)[rigid], force[rigid], rtol=1e-12, atol=1e-9)


def test_an_elastic_muscle_is_held_at_its_equilibrium(tsm):
    body, rb, q = tsm
    muscles = MuscleSet.from_body(body)
    l_mt, v_mt, r = muscles.geometry(q, np.zeros(11))
    a = np.linspace(0.02, 0.6, 33)
    hill = build_muscles(body, resolve(muscle_parameters(body), {}, "muscles"))
    hill.activation = a.copy()
    hill.kinematics(q, np.zeros(11))              # elastic fibres start at their equilibrium
    force = hill.forces(np.zeros(33), np.zeros(33), np.zeros(33)).force
    f_act, f_pass = muscles.force_coefficients(l_mt, v_mt, a)
    elastic = hill.elastic
    assert elastic.sum() >= 10
    np.testing.assert_allclose((a * f_act + f_pass)[elastic], force[elastic], rtol=1e-6, atol=1e-9)
