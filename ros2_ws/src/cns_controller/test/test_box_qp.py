"""The fast static optimization (reserves eliminated, :mod:`cns_controller.box_qp`) is the
equality-constrained problem of P 2.17–2.18.

On random feasible problems shaped like the macaque arm's (39 muscles, 7 joints; moment arms
±5 cm, capacities 10–2000 N, passive forces, activation bounds a one-step reach around a
random a_k, reserves s = 0.1–10 N m) the solution equals SLSQP's solution of the problem in
[a, ρ] with the torque equality as a constraint: activations within 1e-5 (absolute), reserve
torques within 1e-5 N m + 1e-5 relative, the cost within 1e-7 relative; the bounds hold exactly
and the torque residual is below 1e-8 N m. The box QP (random ill-scaled problems, some bounds
infinite) agrees with scipy's BVLS within 1e-7 and meets the KKT conditions; a warm start
from the previous reserves gives the same solution (1e-9).
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import lsq_linear, minimize

from cns_controller.box_qp import solve_box_qp
from cns_controller.static_optimization import solve_static_optimization


def random_problem(rng, n_m=39, n_j=7):
    r = rng.uniform(-0.05, 0.05, (n_m, n_j)) * (rng.random((n_m, n_j)) < 0.4)
    f_act = rng.uniform(10.0, 2000.0, n_m)
    f_pass = rng.uniform(0.0, 50.0, n_m) * (rng.random(n_m) < 0.3)
    a_k = rng.uniform(0.01, 0.6, n_m)
    lo, hi = np.maximum(0.01, a_k - 0.02), np.minimum(1.0, a_k + 0.05)
    tau = rng.normal(0.0, 20.0, n_j)
    s = rng.uniform(0.1, 10.0, n_j)
    return r, f_act, f_pass, tau, lo, hi, s


def slsqp_reference(r, f_act, f_pass, tau, lo, hi, s):
    """min Σa² + Σρ² s.t. rᵀ(a F_act + F_pass) + s ρ = τ, lo ≤ a ≤ hi (SLSQP, tight)."""
    n_m, n_j = r.shape
    a_mat = np.hstack([r.T * f_act, np.diag(s)])
    b = tau - r.T @ f_pass
    bounds = list(zip(lo, hi)) + [(None, None)] * n_j
    norm = 1.0 / np.max(np.abs(a_mat), axis=1)       # rows scaled to O(1)
    res = minimize(lambda x: x @ x, np.concatenate([(lo + hi) / 2, b / s]),
                   jac=lambda x: 2 * x, method="SLSQP", bounds=bounds,
                   constraints=[{"type": "eq", "fun": lambda x: norm * (a_mat @ x - b),
                                 "jac": lambda x: norm[:, None] * a_mat}],
                   options={"ftol": 1e-14, "maxiter": 2000})
    # status 8 ("positive directional derivative"): no descent left at this ftol — accepted
    # when the equality holds in the rows SLSQP sees (scaled to O(1): 1e-8 there is 1e-8 of a
    # row's largest coefficient in torque units; unscaled, 1.08e-8 N·m failed one seed on AMD)
    # — the comparison below then decides
    assert res.success or (res.status == 8
                           and np.max(np.abs(norm * (a_mat @ res.x - b))) < 1e-8), res.message
    return res.x[:n_m], s * res.x[n_m:]


@pytest.mark.parametrize("seed", range(20))
def test_fast_so_equals_the_equality_constrained_solution(seed):
    rng = np.random.default_rng(seed)
    r, f_act, f_pass, tau, lo, hi, s = random_problem(rng)
    fast = solve_static_optimization(r, f_act, f_pass, tau, lo, hi, s)
    a_ref, res_ref = slsqp_reference(r, f_act, f_pass, tau, lo, hi, s)
    assert fast.success
    assert np.all(fast.activation >= lo) and np.all(fast.activation <= hi)
    np.testing.assert_allclose(fast.residual, 0.0, atol=1e-8)
    np.testing.assert_allclose(fast.activation, a_ref, rtol=0, atol=1e-5)
    np.testing.assert_allclose(fast.reserve_torque, res_ref, rtol=1e-5, atol=1e-5)
    cost = lambda a, res: a @ a + np.sum((res / s) ** 2)
    assert cost(fast.activation, fast.reserve_torque) <= cost(a_ref, res_ref) * (1 + 1e-7)
    # warm start from its own reserves, perturbed problem: same as a cold start
    tau2 = tau + rng.normal(0.0, 0.5, tau.size)
    warm = solve_static_optimization(r, f_act, f_pass, tau2, lo, hi, s,
                                     x0=np.concatenate([fast.activation,
                                                        fast.reserve_torque / s]))
    cold = solve_static_optimization(r, f_act, f_pass, tau2, lo, hi, s)
    np.testing.assert_allclose(warm.activation, cold.activation, rtol=0, atol=1e-9)


@pytest.mark.parametrize("seed", range(20))
def test_box_qp_meets_the_kkt_conditions(seed):
    rng = np.random.default_rng(100 + seed)
    m, n = rng.integers(1, 8), rng.integers(2, 40)
    b = rng.normal(0.0, rng.choice([1.0, 100.0, 1e4]), (m, n))
    c = rng.normal(0.0, 100.0, m)
    lo = rng.uniform(-1.0, 0.0, n)
    hi = lo + rng.uniform(0.0, 1.0, n)
    lo[rng.random(n) < 0.2] = -np.inf
    hi[rng.random(n) < 0.2] = np.inf
    res = solve_box_qp(b, c, lo, hi)
    x = res.x
    assert res.success and np.all(x >= lo) and np.all(x <= hi)
    # an independent solver: scipy's BVLS on the stacked system [I; B] x ≈ [0; c]
    ref = lsq_linear(np.vstack([np.eye(n), b]), np.concatenate([np.zeros(n), c]),
                     bounds=(lo, hi), method="bvls", tol=1e-14).x
    np.testing.assert_allclose(x, ref, rtol=0, atol=1e-7)
    # KKT, to the gradient's rounding: 1e-8 (1 + |Bᵀc| + ‖B‖² (1 + |x|))
    g = x + b.T @ (b @ x - c)
    tol = 1e-8 * (1 + np.max(np.abs(b.T @ c)) + np.sum(b * b) * (1 + np.max(np.abs(x))))
    free = (x > lo) & (x < hi)
    assert np.all(np.abs(g[free]) <= tol)
    assert np.all(g[(x == lo) & (lo < hi)] >= -tol)
    assert np.all(g[(x == hi) & (lo < hi)] <= tol)


def test_box_qp_rejects_crossed_bounds():
    with pytest.raises(ValueError, match="lower bound"):
        solve_box_qp(np.ones((1, 2)), np.ones(1), np.array([0.0, 1.0]), np.array([1.0, 0.0]))
