"""The muscle kind ``hill_mtu`` (hill_muscles.HillMuscles) on arm26 with the curve set's
defaults (test/data/arm26-defaults.yaml, the body shipped before bodies/arm26/): the rigid
tendon as before, the elastic tendon (fibre-length state, backward Euler) stable at 1 ms,
converging to the static equilibrium, and close to the rigid one for a short tendon."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from neuromuscular_common.body import load_body
from neuromuscular_common.parameters import ParameterError, resolve
from muscle_model import hill_mtu
from muscle_model.activation import normalized_activation
from muscle_model.hill_muscles import HILL_MTU, HillMuscles

#: arm26 with the curve set's defaults on the OpenSim-sampled surrogate (test/data)
BODY = load_body(str(Path(__file__).parent / "data" / "arm26-defaults.yaml"))
NM, NJ = len(BODY.muscle_names), len(BODY.joint_names)
ZERO = np.zeros(NM)


def muscles(body=BODY, **values) -> HillMuscles:
    return HillMuscles(body, resolve(HILL_MTU.parameters,
                                     {**dict(body.muscle_model.parameters), **values}))


def movement(k: int, dt: float = 1e-3):
    """The posture and velocity of step k (the trajectory the rigid numbers were taken on)."""
    t, w = k * dt, 2 * np.pi * np.arange(1, NJ + 1)
    return 0.3 + 0.2 * np.sin(w * t), 0.2 * w * np.cos(w * t)


def excitation(k: int, dt: float = 1e-3):
    return 0.5 + 0.5 * np.sin(2 * np.pi * 3 * k * dt + np.arange(NM))


def run(m: HillMuscles, steps: int, drive=excitation, pose=movement, dt: float = 1e-3):
    forces, kin = [], []
    for k in range(steps):
        kin.append(m.kinematics(*pose(k, dt)))
        forces.append(m.forces(drive(k, dt), ZERO, ZERO))
    return np.array(forces, dtype=object), np.array(kin)


# today's (rigid-only) code on this trajectory, before the elastic tendon was added
RIGID_REFERENCE = {
    0: ([24.714995781879917, 6.461124562498386, 6.017202389945931, 25.149472093301576,
         6.590576154981285, 7.969709048426752],
        [0.02118566714440795, -0.036334708187400366, -0.04135872231510257,
         0.02586084119253121, 0.013434911381303066, 0.0036996743805369353],
        [-0.45068123482361777, -0.17529503470435817]),
    150: ([622.3807612927449, 191.2407474077192, 63.86590224567565, 158.2391230104991,
           331.8796957587842, 1024.5533901678918],
          [0.031437762093593946, -0.03183838499686978, -0.036878899781576255,
           0.018388609984419296, 0.011360692635125874, 0.0011574321413397731],
          [-24.449936748740722, 4.403264326173498]),
    299: ([91.44707541455911, 201.11139848615477, 322.835333898756, 647.7331654941273,
           301.51598575766263, 329.0356495231135],
          [0.025181009517769498, -0.03899691518978439, -0.0440096485847464,
           0.02404463464259418, 0.01817529446595692, 0.005339674667761793],
          [3.7521909046927706, 5.19698386961693]),
}


def test_rigid_tendon_is_the_default_and_unchanged():
    assert HILL_MTU.parameters["tendon"].default == "rigid"
    m = muscles()
    assert m.tendon == "rigid" and not m.elastic.any()
    outs, kin = run(m, 300)
    for k, (force, stretch, torque) in RIGID_REFERENCE.items():
        np.testing.assert_allclose(outs[k].force, force, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(kin[k][:, 2], stretch, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(outs[k].joint_torque, torque, rtol=1e-12, atol=1e-12)


def test_tendon_choice_is_validated():
    with pytest.raises(ParameterError):
        muscles(tendon="springy")


def held(a: float):
    """Excitation that holds the activation at a (ȧ = 0: u = â, P 2.3)."""
    return lambda k, dt: np.full(NM, float(normalized_activation(a)))


def still(k, dt):
    return np.full(NJ, 0.4), np.zeros(NJ)


@pytest.mark.parametrize("a", [0.01, 0.2, 1.0])
def test_elastic_state_converges_to_the_static_equilibrium(a):
    m = muscles(tendon="elastic", initial_activation=a)
    q, _ = still(0, 0)
    l_mt = m.kinematics(q, np.zeros(NJ))[:, 0]
    eq = hill_mtu.equilibrium_state(l_mt, np.full(NM, a), m.params)
    # the initial state is the static equilibrium
    np.testing.assert_allclose(m.fibre_length, eq.fibre_length, rtol=0, atol=1e-9)
    m.fibre_length = eq.fibre_length * np.array([1.05, 0.95, 1.03, 0.97, 1.02, 0.98])
    outs, kin = run(m, 600, drive=held(a), pose=still)
    np.testing.assert_allclose(outs[-1].activation, a, atol=1e-12)
    l_opt, f_max = m.params.optimal_fibre_length, m.params.max_isometric_force
    # stated tolerance after 0.6 s from 2-5 % off: 1e-5 l_opt in length, 1e-4 F_max in force,
    # velocity ≤ 1e-4 l_opt/s (the slowest to settle: BIClong at a = 1, its long tendon)
    assert np.all(np.abs(m.fibre_length - eq.fibre_length) <= 1e-5 * l_opt)
    assert np.all(np.abs(outs[-1].force - eq.tendon_force) <= 1e-4 * f_max)
    assert np.all(np.abs(kin[-1][:, 3]) <= 1e-4 * l_opt)
    np.testing.assert_allclose(kin[-1][:, 2], outs[-1].fibre_length - l_opt)


def test_elastic_tendon_is_stable_at_1ms_from_min_activation_to_full():
    """Excitation 0 → 1 → 0 at a still posture: forces finite, bounded, monotone while the
    activation is monotone (no step-to-step oscillation of the stiff fibre ODE), and within
    3 % of F_max of the same kind at Δt = 0.1 ms (measured ≤ 2.1 %, most of it the explicit
    Euler activation's own error at 1 ms: up to 0.047 in a)."""
    def steps(k, dt):
        t = k * dt
        return np.full(NM, 1.0 if 0.05 <= t < 0.15 else 0.0)

    m = muscles(tendon="elastic")
    outs, _ = run(m, 250, drive=steps, pose=still)
    f = np.array([o.force for o in outs])
    a = np.array([o.activation for o in outs])
    f_max = m.params.max_isometric_force
    assert np.all(np.isfinite(f)) and np.all(f >= 0) and np.all(f <= 1.8 * f_max)
    assert a[:50].max() == pytest.approx(0.01) and a[149].min() > 0.99
    df = np.diff(f, axis=0) / f_max
    assert np.all(df[50:149] >= -1e-6)          # rising activation: force never falls
    assert np.all(df[151:] <= 1e-6)             # falling activation: force never rises
    fine = muscles(tendon="elastic", step_size=1e-4)
    f_fine = np.array([o.force for o in run(fine, 2500, drive=steps, pose=still, dt=1e-4)[0]])
    assert np.all(np.abs(f - f_fine[::10]) <= 0.03 * f_max)


def test_explicit_euler_of_the_same_ode_is_unstable_at_1ms():
    """Why the implicit step: at a_min, explicit Euler of P 2.9 (hill_mtu.fibre_velocity) at
    1 ms leaves the equilibrium it is started 1 % away from, the backward-Euler kind does not."""
    m = muscles(tendon="elastic")
    l_mt = m.kinematics(*still(0, 0))[:, 0]
    a = np.full(NM, 0.01)
    eq = hill_mtu.equilibrium_fibre_length(l_mt, a, m.params)
    l = eq * 1.01
    for _ in range(50):
        l = l + 1e-3 * hill_mtu.fibre_velocity(l_mt, l, a, m.params)
    explicit_error = np.abs(l - eq) / m.params.optimal_fibre_length
    m.fibre_length = eq * 1.01
    run(m, 50, drive=held(0.01), pose=still)
    implicit_error = np.abs(m.fibre_length - eq) / m.params.optimal_fibre_length
    assert explicit_error.max() > 0.01 and implicit_error.max() < 1e-4


class ShiftedPaths:
    """The body's paths with every MTU length shifted by ``offset`` (per path row)."""

    def __init__(self, paths, offset):
        self.paths, self.offset = paths, offset

    def lengths_and_moment_arms(self, q):
        lengths, arms = self.paths.lengths_and_moment_arms(q)
        return lengths + self.offset, arms


def short_tendon(tendon: str) -> HillMuscles:
    """arm26 with l_s = 0.02 l_opt and the paths shortened by as much (same fibre range)."""
    body = dataclasses.replace(BODY, muscles=tuple(
        dataclasses.replace(mu, parameters={**mu.parameters, "tendon_slack_length":
                                            0.02 * mu.parameters["optimal_fibre_length"]})
        for mu in BODY.muscles))
    m = muscles(body, tendon=tendon, initial_activation=0.5)
    offset = np.zeros(len(m.paths.muscles))
    offset[m._rows] = (0.02 * np.array(BODY.muscle_parameter("optimal_fibre_length"))
                       - np.array(BODY.muscle_parameter("tendon_slack_length")))
    m.paths = ShiftedPaths(m.paths, offset)
    return m


def test_elastic_equals_rigid_within_2_percent_for_a_short_tendon():
    def slow(k, dt):
        t, w = k * dt, 2 * np.pi * np.arange(1, NJ + 1) * 0.5
        return 0.3 + 0.2 * np.sin(w * t), 0.2 * w * np.cos(w * t)

    rigid, elastic = short_tendon("rigid"), short_tendon("elastic")
    assert hill_mtu.tendon_is_rigid(rigid.params).all()
    f_r = np.array([o.force for o in run(rigid, 300, drive=held(0.5), pose=slow)[0]])
    f_e = np.array([o.force for o in run(elastic, 300, drive=held(0.5), pose=slow)[0]])
    # after the first 20 ms: the elastic state starts at the static equilibrium (ṽ = 0), the
    # rigid fibre at ṽ = v_MT cos α, and the short tendon takes a few ms to catch up
    f_floor = 0.05 * rigid.params.max_isometric_force
    assert np.all(np.abs(f_e[20:] - f_r[20:]) <= 0.02 * np.maximum(f_r[20:], f_floor))
    auto = short_tendon("auto")
    assert not auto.elastic.any()


def test_auto_uses_the_rule_per_muscle():
    m = muscles(tendon="auto")
    np.testing.assert_array_equal(m.elastic, ~hill_mtu.tendon_is_rigid(m.params))
    e = muscles(tendon="elastic")
    a, b = run(m, 5)[0], run(e, 5)[0]
    np.testing.assert_array_equal(a[-1].force, b[-1].force)     # arm26: no rigid tendon


@pytest.mark.parametrize("curves", ["thelen2003", "millard2012", "degroote2016"])
def test_backward_euler_slope_is_the_derivative_of_the_residual(curves):
    """dR/dl of the Newton iteration against the central difference of R, on fibre lengths,
    velocities and activations across the curves' pieces (tolerance: the difference's
    truncation, h² R''' ~ 1e-7 relative at h = 1e-7 l_opt, with 10× margin)."""
    from muscle_model.hill_muscles import (backward_euler_residual,
                                           backward_euler_residual_and_slope)
    p = dataclasses.replace(muscles().params, curve_set=curves)
    rng = np.random.default_rng(3)
    for _ in range(20):
        l = p.optimal_fibre_length * rng.uniform(0.6, 1.5, p.n)
        l_prev = l * (1.0 + rng.uniform(-0.005, 0.005, p.n))
        l_mt = l + p.tendon_slack_length * rng.uniform(0.99, 1.04, p.n)
        a = rng.uniform(0.01, 1.0, p.n)
        r, slope = backward_euler_residual_and_slope(l_mt, l, l_prev, a, 1e-3, p)
        np.testing.assert_allclose(r, backward_euler_residual(l_mt, l, l_prev, a, 1e-3, p),
                                   rtol=0, atol=1e-12)
        h = 1e-7 * p.optimal_fibre_length
        fd = (backward_euler_residual(l_mt, l + h, l_prev, a, 1e-3, p)
              - backward_euler_residual(l_mt, l - h, l_prev, a, 1e-3, p)) / (2 * h)
        np.testing.assert_allclose(slope, fd, rtol=1e-6, atol=1e-6 * np.abs(fd).max())


def test_backward_euler_root_meets_its_tolerance():
    """The fibre length returned solves R = 0 to RESIDUAL_TOL F_max (or sits at l_min with
    R(l_min) ≤ 0), from warm starts far from the root."""
    from muscle_model.hill_muscles import (RESIDUAL_TOL, backward_euler_fibre_length,
                                           backward_euler_residual)
    p = muscles().params
    rng = np.random.default_rng(4)
    for _ in range(20):
        l_prev = p.optimal_fibre_length * rng.uniform(0.6, 1.4, p.n)
        l_mt = l_prev + p.tendon_slack_length * rng.uniform(0.98, 1.05, p.n)
        a = rng.uniform(0.01, 1.0, p.n)
        v_prev = rng.uniform(-1.0, 1.0, p.n) * p.max_velocity
        l = backward_euler_fibre_length(l_mt, l_prev, a, 1e-3, p, v_prev)
        r = backward_euler_residual(l_mt, l, l_prev, a, 1e-3, p)
        at_min = l == p.minimum_fibre_length
        assert np.all(np.abs(r[~at_min]) <= RESIDUAL_TOL * (1 + 1e-6))
        assert np.all(r[at_min] <= 0.0)


def test_advance_after_forces_or_at_the_next_kinematics_is_the_same():
    """The node calls advance() right after publishing a step; the in-process runner leaves it
    to the next kinematics() call: the same numbers, bit for bit."""
    eager, lazy = muscles(tendon="elastic"), muscles(tendon="elastic")
    for k in range(50):
        pose, drive = movement(k), excitation(k)
        kin_e, kin_l = eager.kinematics(*pose), lazy.kinematics(*pose)
        out_e, out_l = eager.forces(drive, ZERO, ZERO), lazy.forces(drive, ZERO, ZERO)
        eager.advance()
        np.testing.assert_array_equal(kin_e, kin_l)
        np.testing.assert_array_equal(out_e.force, out_l.force)
        np.testing.assert_array_equal(out_e.joint_torque, out_l.joint_torque)
    eager.advance()                     # a second call is a no-op
    lazy.advance()
    np.testing.assert_array_equal(eager.fibre_length, lazy.fibre_length)
    np.testing.assert_array_equal(eager.activation, lazy.activation)
