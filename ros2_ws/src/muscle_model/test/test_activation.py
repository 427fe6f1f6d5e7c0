"""Activation dynamics P 2.3-2.4 and OpenSim's MuscleFirstOrderActivationDynamicModel."""
import json
from pathlib import Path

import numpy as np
import pytest

from muscle_model.activation import (activation_derivative, activation_time_constant,
                                     clamp_activation, normalized_activation)

REF = json.loads((Path(__file__).parent / "data" / "opensim_mtu_reference.json").read_text())


@pytest.mark.parametrize("model", ["thelen2003", "millard2012"])
def test_unnormalized_variant_is_opensims_first_order_model(model):
    r = REF["activation"][model]
    rate = activation_derivative(r["excitation"], r["activation"], r["tau_act"], r["tau_deact"],
                                 r["a_min"], normalized=False)
    # same closed form, double precision on both sides: a few ulps of rates up to ~200 /s
    assert np.max(np.abs(rate - np.array(r["rate"]))) < 1e-10


def test_p_2_4_time_constants_as_printed():
    a_hat = 0.4
    a = 0.01 + a_hat * 0.99
    assert normalized_activation(a) == pytest.approx(a_hat)
    assert activation_time_constant(0.9, a) == pytest.approx(0.010 * (0.5 + 1.5 * a_hat))
    assert activation_time_constant(0.1, a) == pytest.approx(0.040 / (0.5 + 1.5 * a_hat))
    assert activation_derivative(0.9, a) == pytest.approx((0.9 - a_hat) / (0.010 * 1.1))
    assert clamp_activation(np.array([-1.0, 0.5, 2.0])) == pytest.approx([0.01, 0.5, 1.0])


def _step_responses(u, a0, t_end=0.3, dt=2e-4):
    """RK4 with the excitation held; one column per muscle."""
    a, out = np.asarray(a0, dtype=float), []
    for _ in range(int(round(t_end / dt))):
        k1 = activation_derivative(u, a)
        k2 = activation_derivative(u, a + 0.5 * dt * k1)
        k3 = activation_derivative(u, a + 0.5 * dt * k2)
        k4 = activation_derivative(u, a + dt * k3)
        a = clamp_activation(a + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
        out.append(a)
    return np.array(out)


def test_activation_rises_faster_than_it_falls():
    dt = 2e-4
    both = _step_responses(np.array([1.0, 0.0]), np.array([0.01, 1.0]), dt=dt)  # vectorized
    rise, fall = both[:, 0], both[:, 1]
    t_rise = np.argmax(rise >= 0.01 + 0.9 * 0.99) * dt     # 90 % of the swing
    t_fall = np.argmax(fall <= 1.0 - 0.9 * 0.99) * dt
    # τ_act(0.5 + 1.5 â) ≤ 20 ms while rising, τ_deact/(0.5 + 1.5 â) ≥ 20 ms while falling
    assert 0.0 < t_rise < t_fall
    assert t_rise < 0.035 and t_fall > 0.05
    assert rise[-1] == pytest.approx(1.0, abs=1e-3) and 0.01 <= fall[-1] < 0.02
