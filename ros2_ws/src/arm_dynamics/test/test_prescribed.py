"""Prescribed joint motion (arm_dynamics.prescribed, SkeletonPlant with prescribed joints).

Bounds:
* the sigmoid's q̇, q̈ against central differences of q, q̇ with h = 1e-6 s: truncation
  h²/6·max|q'''| (≈ 4e-8 of the peak for the validation's sigmoid) plus round-off
  ε·|q|/h ≈ 4e-10: bound 1e-6 of the peak;
* partitioned dynamics: exact linear algebra (CRBA, RNEA, ABA, one solve of M_ff), so the
  round trips hold to round-off: 1e-9 (rad/s², N·m; measured ~1e-13);
* integration: RK4 of the free joints at dt = 1 ms against dt = 0.125 ms over 0.3 s of a
  sigmoid on the prescribed elbow: RK4's global error is O(dt⁴) (measured in the test's
  message); bound 1e-6 rad.
"""
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics import rigid_body as rb
from arm_dynamics.osim import load_osim
from arm_dynamics.prescribed import (Constant, Sigmoid, partitioned_acceleration,
                                     prescribed_motion, required_torque)
from arm_dynamics.skeleton import skeleton_plant
from neuromuscular_common.parameters import ParameterError

ROOT = Path(__file__).resolve().parents[4]
MODEL = ROOT / "models/limblab-monkey-arm/monkeyArm_current.osim"


@pytest.fixture(scope="module")
def osim():
    return load_osim(MODEL)


def motion(names, joints, functions, start_time, duration, start, amplitude):
    return prescribed_motion(names, joints, functions, start_time, duration, start, amplitude)


def test_sigmoid_derivatives_are_those_of_its_angle():
    f = Sigmoid(0.1, 0.2, 0.5, np.deg2rad(60.0))
    h = 1e-6
    peak_v, peak_a = f.peak_velocity, max(abs(f(t)[2]) for t in np.linspace(0, 0.4, 401))
    for t in np.linspace(0.0, 0.4, 81):
        q, v, a = f(t)
        assert abs((f(t + h)[0] - f(t - h)[0]) / (2 * h) - v) < 1e-6 * peak_v
        assert abs((f(t + h)[1] - f(t - h)[1]) / (2 * h) - a) < 1e-6 * peak_a


def test_sigmoid_shape_rise_and_peak_velocity():
    """5 % and 95 % of the amplitude at the window's ends, peak A/(4 s) = 1.472 A/T at its
    centre (60° in 0.2 s: 442 deg/s), the asymptotes start and start + amplitude."""
    a = np.deg2rad(60.0)
    f = Sigmoid(0.1, 0.2, 0.5, a)
    assert f(0.1)[0] == pytest.approx(0.5 + 0.05 * a, abs=1e-15)
    assert f(0.3)[0] == pytest.approx(0.5 + 0.95 * a, abs=1e-15)
    assert f(0.2)[1] == pytest.approx(f.peak_velocity, rel=1e-15)
    assert np.rad2deg(f.peak_velocity) == pytest.approx(441.7, abs=0.1)
    assert f(-1e3) == (0.5, 0.0, 0.0) and f(1e3)[0] == 0.5 + a
    assert Constant(0.3)(1.0) == (0.3, 0.0, 0.0)


def test_parameters_are_validated_with_their_names(osim):
    names = osim.coordinate_names
    assert motion(names, [""], [""], [0.0], [0.0], [0.0], [0.0]) is None
    cases = [
        ((["elbow"], ["sigmoid"], [0.0], [0.2], [0.5], [1.0]), "unknown name(s) ['elbow']"),
        ((["elbow_flexion"], ["sigmoid"], [0.0], [0.0], [0.5], [1.0]),
         "'prescribed_duration' = 0.0 for joint 'elbow_flexion' must be > 0"),
        ((["elbow_flexion"], ["ramp"], [0.0], [0.2], [0.5], [1.0]), "'ramp'"),
        ((["elbow_flexion", "elbow_flexion"], ["constant"] * 2, [0.0] * 2, [0.0] * 2,
          [0.5] * 2, [0.0] * 2), "names one twice"),
        ((["elbow_flexion"], ["sigmoid", "constant"], [0.0], [0.2], [0.5], [1.0]),
         "'prescribed_function' has 2 values, expected 1"),
        (([""], ["sigmoid"], [0.0], [0.0], [0.0], [0.0]),
         "given but 'prescribed_joints' is empty"),
        ((["elbow_flexion"], ["sigmoid"], [-0.1], [0.2], [0.5], [1.0]), "must be >= 0"),
    ]
    for args, message in cases:
        with pytest.raises(ParameterError, match=message.replace("(", r"\(").replace(")", r"\)")
                           .replace("[", r"\[").replace("]", r"\]")):
            motion(names, *args)
    m = motion(names, ["elbow_flexion"], ["sigmoid"], [0.5], [0.2], [0.5], [1.0])
    m.check_run(0.6)
    with pytest.raises(ParameterError, match="not before the end of the run"):
        m.check_run(0.5)


@pytest.fixture(scope="module")
def mixed(osim):
    """Elbow on a sigmoid, wrist flexion held; the other five joints free (ligaments, dampers)."""
    m = motion(osim.coordinate_names, ["elbow_flexion", "wrist_flexion"], ["sigmoid", "constant"],
               [0.05, 0.0], [0.2, 0.0], [0.6, 0.3], [1.0, 0.0])
    return skeleton_plant(osim, 20.0, 0.01, prescribed=m)


def test_prescribed_accelerations_are_the_functions_and_free_ones_satisfy_aba(mixed):
    """q̈_p = f''(t); the free q̈_f equal ABA's when the prescribed joints get their τ_ID (the
    reactions that make them follow): τ → q̈ → τ to round-off."""
    body, m = mixed.rigid_body, mixed.prescribed
    rng = np.random.default_rng(7)
    for t in (0.0, 0.1, 0.15, 0.22):
        q, qd = m.impose(t, rng.uniform(-0.5, 0.5, 7) + [0, 0, 0, 1.2, 0, 0, 0],
                         rng.uniform(-1, 1, 7))
        tau = rng.uniform(-0.2, 0.2, 7)
        a = partitioned_acceleration(body, m, t, q, qd, tau)
        np.testing.assert_allclose(a[m.indices], m.at(t)[2], rtol=0, atol=1e-12)
        effort = mixed.joint_effort(t, q, qd, tau)
        np.testing.assert_array_equal(effort[m.free], tau[m.free])
        np.testing.assert_allclose(effort[m.indices], required_torque(body, q, qd, a)[m.indices],
                                   rtol=0, atol=1e-12)
        back = rb.forward_dynamics(body, q, qd, effort, passive=True)
        np.testing.assert_allclose(back, a, rtol=0, atol=1e-9)


def test_stepping_keeps_prescribed_joints_on_their_functions_and_converges(mixed):
    m = mixed.prescribed

    def run(dt, t_end=0.3):
        q, qd = mixed.initial_state(np.array([-1.0, 0.2, 0.4, 0.0, 0.1, 0.0, 0.0]), np.zeros(7))
        for k in range(int(round(t_end / dt))):
            q, qd = mixed.step(q, qd, np.zeros(7), dt, k * dt)
            qp, vp, _ = m.at(k * dt + dt)  # the step imposes the functions at t + dt
            np.testing.assert_array_equal(q[m.indices], qp)
            np.testing.assert_array_equal(qd[m.indices], vp)
        return q, qd

    coarse, fine = run(1e-3), run(1.25e-4)
    err = np.max(np.abs(coarse[0] - fine[0]))
    assert err < 1e-6, f"RK4 free joints, dt 1 ms vs 0.125 ms: {err:.2e} rad"


def test_without_prescription_the_plant_is_unchanged(osim):
    """No prescribed joints: the same ABA + RK4 step as before, bit for bit."""
    plant = skeleton_plant(osim, 20.0, 0.01)
    assert plant.prescribed is None
    q, qd = np.array([0.0, 0.0, 0.5, 1.2, 0.0, 0.0, 0.0]), np.zeros(7)
    from arm_dynamics.integrators import rk4_step
    expected = rk4_step(plant.acceleration, q, qd, np.zeros(7), 1e-3)
    got = plant.step(q, qd, np.zeros(7), 1e-3, 0.7)
    np.testing.assert_array_equal(got[0], expected[0])
    np.testing.assert_array_equal(plant.joint_effort(0.7, q, qd, np.ones(7)), np.ones(7))


def test_all_prescribed_effort_is_inverse_dynamics_with_passive_torques(osim):
    """Every joint prescribed: the state is the functions' exactly and the effort is
    RNEA(q, q̇, f'') − τ_passive (the damper's c q̇ is added to what the motion needs)."""
    names = list(osim.coordinate_names)
    start = [-np.pi / 2, 0, 0, 0.5, 0, 0, 0]
    funcs = ["constant"] * 7
    funcs[3] = "sigmoid"
    m = motion(names, names, funcs, [0, 0, 0, 0.1, 0, 0, 0], [0, 0, 0, 0.2, 0, 0, 0], start,
               [0, 0, 0, 1.0, 0, 0, 0])
    with_damper = skeleton_plant(osim, 20.0, 0.01, prescribed=m)
    without = skeleton_plant(osim, 20.0, 0.01, dampers=False, prescribed=m)
    q, qd = with_damper.initial_state(np.zeros(7), np.zeros(7))
    q, qd = with_damper.step(q, qd, np.zeros(7), 0.2, 0.0)
    qp, vp, ap = m.at(0.2)
    np.testing.assert_array_equal(q, qp)
    e0 = without.joint_effort(0.2, q, qd, np.zeros(7))
    np.testing.assert_allclose(e0, rb.inverse_dynamics(without.rigid_body, q, qd, ap),
                               rtol=0, atol=1e-12)
    e1 = with_damper.joint_effort(0.2, q, qd, np.full(7, 5.0))  # muscle torques do not count
    np.testing.assert_allclose(e1 - e0, 0.01 * qd, rtol=0, atol=1e-12)


def test_the_plant_kind_names_the_body_and_parameter_in_its_errors():
    from arm_dynamics.plants import build_plant, plant_parameters
    from neuromuscular_common.body import load_body
    from neuromuscular_common.parameters import resolve

    body = load_body("limblab-arm")
    table = plant_parameters(body)
    values = resolve(table, {"prescribed_joints": ["elbow_flexion"],
                             "prescribed_function": ["sigmoid"], "prescribed_start_time": [0.1],
                             "prescribed_duration": [-0.2], "prescribed_start": [0.5],
                             "prescribed_amplitude": [1.0]})
    with pytest.raises(ParameterError, match="body 'limblab-arm' .*'prescribed_duration' = -0.2"):
        build_plant(body, values)
    values["prescribed_duration"] = [0.2]
    plant = build_plant(body, values)
    assert list(plant.prescribed.joint_names) == ["elbow_flexion"]
    q, qd = plant.initial_state(np.zeros(7), np.zeros(7))
    assert q[3] == plant.prescribed.at(0.0)[0][0] and q[2] == 0.0
