"""The one central-difference Jacobian: shapes, step rule, accuracy."""
import numpy as np
import pytest

from neuromuscular_common.numerics import (CUBE_ROOT_EPS, central_difference_steps,
                                           numerical_jacobian)


def test_step_rule_relative_and_absolute():
    x = np.array([0.0, 0.5, -3.0])
    np.testing.assert_array_equal(central_difference_steps(x), CUBE_ROOT_EPS * np.array([1, 1, 3]))
    np.testing.assert_array_equal(central_difference_steps(x, 1e-6, absolute=True), np.full(3, 1e-6))
    assert CUBE_ROOT_EPS == pytest.approx(6.055e-6, rel=1e-3)


def test_jacobian_of_a_smooth_map_and_its_shapes():
    a = np.array([[1.0, 2.0, 0.5], [-1.0, 0.0, 3.0]])

    def f(x):
        return a @ x + np.array([x[0] ** 2, np.sin(x[2])])

    x0 = np.array([0.3, -2.0, 1.0])
    exact = a + np.array([[2 * x0[0], 0, 0], [0, 0, np.cos(x0[2])]])
    for kwargs in ({}, {"step": 1e-6}, {"step": 1e-6, "absolute": True}):
        jac = numerical_jacobian(f, x0, **kwargs)
        assert jac.shape == (2, 3) and jac.dtype == np.float64
        np.testing.assert_allclose(jac, exact, atol=1e-8)
    assert numerical_jacobian(lambda x: np.outer(x, x), np.ones(2)).shape == (2, 2, 2)
    assert numerical_jacobian(lambda x: np.ones(4), np.zeros(0)).shape == (4, 0)


def test_each_column_moves_one_component_by_its_step():
    calls = []

    def f(x):
        calls.append(x.copy())
        return x.copy()

    numerical_jacobian(f, np.array([2.0, 0.0]), step=0.5)
    np.testing.assert_array_equal(calls, [[3.0, 0.0], [1.0, 0.0], [2.0, 0.5], [2.0, -0.5]])
