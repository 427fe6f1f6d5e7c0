"""CMC (P 2.16–2.19) on the 39-muscle macaque arm in closed loop with its plant and muscles.

The light forearm and hand (inertias down to 1.5e-5 kg m²) make the muscles' force–velocity
damping, applied once per 1 ms step, unstable unless the CMC predicts the next state from the
torque actually applied (computed_muscle_control module doc, 2). Reference: a reach inside the
joint ranges (shoulder flexion +0.3 rad, elbow +0.4 rad, wrist flexion −0.2 rad, sigmoids over
0.2 s from a mid-range pose), 0.3 s. Tolerances: q¹ − q_exp below 0.5° RMS and 1.5° peak per
joint; activations in [0.01, 1] (±1e-12); every static optimization solved (a failure raises).
"""
from __future__ import annotations

import numpy as np

from cns_controller.computed_muscle_control import simulate_cmc
from cns_controller.inverse_dynamics import JointTrajectory


def reach() -> JointTrajectory:
    t = np.arange(0.0, 0.4001, 0.01)
    s = 1.0 / (1.0 + np.exp(-(t - 0.15) / 0.025))
    start = np.array([-0.5, 0.1, 0.5, 1.2, 0.0, 0.0, 0.0])
    amplitude = np.array([0.0, 0.0, 0.3, 0.4, 0.0, -0.2, 0.0])
    return JointTrajectory.from_samples(t, start + s[:, None] * amplitude)


def test_cmc_tracks_a_reach_on_the_macaque_arm():
    run = simulate_cmc("macaque-arm", reach(), 0.3)
    err = np.rad2deg(run.position - run.reference_position)
    rms = np.sqrt(np.mean(err ** 2, axis=0))
    assert np.all(rms < 0.5), rms
    assert np.all(np.abs(err).max(axis=0) < 1.5), np.abs(err).max(axis=0)
    assert run.activation.min() >= 0.01 - 1e-12 and run.activation.max() <= 1.0 + 1e-12
