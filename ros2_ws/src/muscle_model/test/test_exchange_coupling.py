"""hill_mtu across the exchange step (hill_muscles module doc, "Coupling" and the elastic
tendon's l_MT correction), on the shipped body macaque-arm (its stiffest tendons: l_s = 1 mm).

* c = ∂F_T/∂v_MT (:func:`mtu_damping`) against central finite differences of what the model
  computes: rigid tendons, of F_T in v_MT (relative 1e-5: the difference's truncation and
  rounding at ε = 1e-6 m/s are ~1e-8 of c); elastic tendons, c/Δt against the difference of
  F_T in l_MT through a full backward-Euler solve of the step into the current state
  (relative 1e-4: the root's own tolerance, 1e-9 F_max, over ε = 1e-7 m);
* the corrected fibre length is the backward-Euler root at the true l_MT,k+1 to second order:
  at least 20× closer than the root at the extrapolated l_MT (measured ≈ 10³×);
* B = rᵀ diag(c) r is symmetric (to 1e-14 of its largest entry: rounding) and positive
  semi-definite (eigenvalues ≥ −1e-12 of the largest).
"""
from __future__ import annotations

import numpy as np

from neuromuscular_common.body import load_body
from neuromuscular_common.parameters import resolve
from muscle_model.hill_mtu import rigid_tendon_state, tendon_force
from muscle_model.hill_muscles import (HILL_MTU, HillMuscles, backward_euler_fibre_length,
                                       mtu_damping)

BODY = load_body("macaque-arm")
NM = len(BODY.muscle_names)
DT = 0.004


def muscles(**values) -> HillMuscles:
    return HillMuscles(BODY, resolve(HILL_MTU.parameters,
                                     {**dict(BODY.muscle_model.parameters), "step_size": DT,
                                      "curve_set": "thelen2003", **values}))


def pose(k: int):
    w = 2 * np.pi * np.arange(1, 8) / 2.0
    t = k * DT
    return (np.array([0.0, 0.0, 0.3, 1.5, 0.0, 0.0, 0.0]) + 0.1 * np.sin(w * t),
            0.1 * w * np.cos(w * t))


def test_rigid_tendon_damping_is_the_force_velocity_slope():
    m = muscles(tendon="rigid")
    q, qd = pose(3)
    m.kinematics(q, qd)
    l_mt, v_mt = m._step[0], m._step[1]
    a = np.full(NM, 0.3)
    c = mtu_damping(l_mt, v_mt, None, None, a, DT, m.params, elastic=False)
    eps = 1e-6
    fd = (rigid_tendon_state(l_mt, v_mt + eps, a, m.params).tendon_force
          - rigid_tendon_state(l_mt, v_mt - eps, a, m.params).tendon_force) / (2 * eps)
    assert np.all(c >= 0.0) and c.max() > 0.0
    np.testing.assert_allclose(c, fd, rtol=1e-5, atol=1e-9 * c.max())


def test_elastic_tendon_damping_is_the_backward_euler_tangent_over_the_step():
    m = muscles(tendon="elastic", initial_activation=0.3)
    for k in range(5):
        m.kinematics(*pose(k))
        m.forces(np.full(NM, 0.3), np.zeros(NM), np.zeros(NM))
    m.advance()
    m.kinematics(*pose(5))
    l_mt, v_mt, _, l_m, v_m, _ = m._step
    a = m.activation
    c = mtu_damping(l_mt, v_mt, l_m, v_m, a, DT, m.params, elastic=True)
    eps = 1e-7

    # the tangent of the backward-Euler step into the current state (l_M,k−1 = l_M,k − Δt l̇_M,k,
    # a_k), which c stands for over the coming step
    def force_after_step(l_next):
        root = backward_euler_fibre_length(l_next, l_m - DT * v_m, a, DT, m.params, v_m)
        return tendon_force(l_next, root, m.params)

    fd = (force_after_step(l_mt + eps) - force_after_step(l_mt - eps)) / (2 * eps)
    moving = fd > 1e-3 * fd.max()
    assert moving.sum() > NM // 2
    np.testing.assert_allclose(c[moving] / DT, fd[moving], rtol=1e-4)


def test_the_fibre_length_is_moved_to_the_true_mtu_length():
    m = muscles(tendon="elastic", initial_activation=0.3)
    for k in range(6):
        m.kinematics(*pose(k))
        m.forces(np.full(NM, 0.3), np.zeros(NM), np.zeros(NM))
    before = m.fibre_length.copy()
    m.advance()
    predicted = m.fibre_length.copy()
    m.kinematics(*pose(6))
    l_mt = m._step[0]
    exact = backward_euler_fibre_length(l_mt, before, m.activation, DT, m.params,
                                        m._velocity_before)
    uncorrected, corrected = np.abs(predicted - exact), np.abs(m.fibre_length - exact)
    assert uncorrected.max() > 0.0
    assert corrected.max() <= uncorrected.max() / 20


def test_the_joint_damping_is_symmetric_positive_semi_definite():
    m = muscles(tendon="elastic", initial_activation=0.3)
    m.kinematics(*pose(1))
    b = m.forces(np.full(NM, 0.3), np.zeros(NM), np.zeros(NM)).joint_damping
    assert b.shape == (7, 7)
    np.testing.assert_allclose(b, b.T, rtol=0.0, atol=1e-14 * np.abs(b).max())
    eig = np.linalg.eigvalsh(b)
    assert eig.min() >= -1e-12 * eig.max() and eig.max() > 0.0
    assert muscles(joint_damping=False).forces.__self__.provides_joint_damping is False
