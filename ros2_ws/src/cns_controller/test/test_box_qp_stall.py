"""The box QP's fallback when its Newton iteration stalls (:data:`cns_controller.box_qp.STALL_ITERATIONS`).

A stalled or exhausted Newton iteration hands the same problem to BVLS, so the answer is the
same minimizer: with the stall limit at 0 (every call falls back at once) the solution of
random macaque-sized problems (39 muscles, 7 joints, reserves forced: s = 0.001 N m, the
pyomeca replay's) equals the converged Newton solution within 1e-7 (the BVLS comparison of
test_box_qp.py), the bounds hold exactly and the call reports the Newton steps it took (0).
"""
from __future__ import annotations

import numpy as np
import pytest

from cns_controller import box_qp


def _problem(rng):
    n_m, n_j = 39, 7
    r = rng.uniform(-0.05, 0.05, (n_m, n_j)) * (rng.random((n_m, n_j)) < 0.4)
    f_act = rng.uniform(10.0, 2000.0, n_m)
    s = np.full(n_j, 0.001)
    b = (r.T * f_act) / s[:, None]           # the SO with the reserves eliminated, scaled by 1/s
    c = rng.normal(0.0, 0.5, n_j) / s
    a_k = rng.uniform(0.01, 0.6, n_m)
    return b, c, np.maximum(0.01, a_k - 0.02), np.minimum(1.0, a_k + 0.05)


@pytest.mark.parametrize("seed", range(5))
def test_a_stalled_newton_iteration_gives_the_same_minimizer(monkeypatch, seed):
    b, c, lo, hi = _problem(np.random.default_rng(seed))
    newton = box_qp.solve_box_qp(b, c, lo, hi)
    assert newton.success and newton.iterations > 0   # the Newton iteration converged here
    monkeypatch.setattr(box_qp, "STALL_ITERATIONS", 0)
    fallback = box_qp.solve_box_qp(b, c, lo, hi)
    assert fallback.iterations == 0
    assert np.all(fallback.x >= lo) and np.all(fallback.x <= hi)
    np.testing.assert_allclose(fallback.x, newton.x, rtol=0, atol=1e-7)
