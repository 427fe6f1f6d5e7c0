"""P 2.3.1's skeleton validation, scenario ``arm-elbow-validation``: a 60° horizontal elbow
flexion over 0.2 s, prescribed; the torques the plant publishes against P 2.20–2.21.

The graph tests run the scenario as the graph (the whole chain, muscles relaxed: the published torques are the skeleton's) and read
its bag; the in-process test checks the same on the in-process run (test-fast).
The closed forms' parameters come from the skeleton of the body the scenario names
(arm_dynamics.two_link_closed_form.two_link_from_rigid_body), so nothing here depends on one
body's numbers.

Bounds:
* the acceptance: |τ_plant − τ_P2.20/2.21| ≤ 1 % of the peak |τ| of the closed form, per joint
  (shoulder and elbow flexion), without the damper; with it the same against τ_closed + c q̇;
* the solver's: the effort is RNEA at the exact prescribed q, q̇, q̈ and the closed forms
  are exact for the skeleton's parallel, vertical axes, so they agree to round-off: 1e-9 of
  the peak (measured ~1e-15); the damper case minus the undamped one is c q̇ to 1e-12 N·m;
* the bag's elbow q̇ against the central difference of its q (dt = the scenario's exchange
  step, 4 ms): truncation dt²/6·max|q'''| = 7.2e-5 (dt/1 ms)² of the peak velocity for this
  sigmoid (A/(8 s³) at its centre): bound 1e-4 (dt/1 ms)² (1.6e-3 at 4 ms).

Measured (macaque-arm, the seed's segments: upper arm 0.217 kg, 105.0 mm; forearm + hand
0.212 kg, CoM 77.2 mm from the elbow, 7.0e-4 kg m² about it): peak closed-form torques 0.260 N m
(shoulder) and 0.172 N m (elbow), largest difference 1.1e-16 / 5.6e-17 N m; damper case −
undamped − c q̇: 1.4e-17 N m; the elbow's peak shift 0.0771 N m (P: ≈ 7e-2 N m). (limblab-arm:
0.263 and 0.174 N m.)
"""
from __future__ import annotations

import numpy as np
import pytest

from arm_dynamics.two_link_closed_form import shoulder_elbow_torques, two_link_from_rigid_body
from neuromuscular_bringup.bag_io import open_bag, read_joint_states
from neuromuscular_bringup.inprocess import build_models, run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics

SCENARIO = "arm-elbow-validation"
SHOULDER, ELBOW = "shoulder_flexion", "elbow_flexion"


def closed_form(case: str, js):
    """(τ_S, τ_E) of P 2.20–2.21 along the recorded motion, the damping c and the plant."""
    models = build_models(load_scenario(SCENARIO, case))
    plant = models.plant
    arm = two_link_from_rigid_body(plant.rigid_body, js.position[0], SHOULDER, ELBOW)
    i, j = js.names.index(SHOULDER), js.names.index(ELBOW)
    acc = np.array([plant.prescribed.at(t)[2] for t in js.times_s])
    k = {n: list(plant.prescribed.joint_names).index(n) for n in (SHOULDER, ELBOW)}
    tau = shoulder_elbow_torques(
        arm, (js.position[:, i], js.velocity[:, i], acc[:, k[SHOULDER]]),
        (js.position[:, j], js.velocity[:, j], acc[:, k[ELBOW]]))
    return dict(zip((SHOULDER, ELBOW), tau)), models.parameters["arm_dynamics"]["damping"]


def check_motion(js):
    """0.4 s of 7 joints at the scenario's step; the elbow flexes 60° from 30° with a
    bell-shaped velocity whose peak is the sigmoid's (442 deg/s, P: ≈ 400, at 0.2 s: a sample
    time), and q̇ is the derivative of q."""
    dt = load_scenario(SCENARIO).step_size
    assert js.position.shape == (int(round(0.4 / dt)) + 1, 7)
    e = js.names.index(ELBOW)
    q, v = js.position[:, e], js.velocity[:, e]
    assert np.rad2deg(q[-1] - q[0]) == pytest.approx(60.0, abs=0.5)
    assert np.rad2deg(v.max()) == pytest.approx(441.7, abs=0.1)
    assert js.times_s[np.argmax(v)] == pytest.approx(0.2, abs=1e-9)
    fd = (q[2:] - q[:-2]) / (js.times_s[2:] - js.times_s[:-2])
    assert np.max(np.abs(fd - v[1:-1])) < 1e-4 * (dt / 1e-3) ** 2 * v.max()
    others = [k for k in range(7) if k != e]
    assert np.all(js.position[:, others] == js.position[0, others])


def check_without_damper(js):
    check_motion(js)
    tau, _ = closed_form("1", js)
    for name in (SHOULDER, ELBOW):
        got, want = js.effort[:, js.names.index(name)], tau[name]
        peak = np.max(np.abs(want))
        err = np.max(np.abs(got - want))
        assert err <= 0.01 * peak, f"{name}: {err:.3g} N m of a {peak:.3g} N m peak"
        assert err <= 1e-9 * peak, f"{name}: {err:.3g} N m of a {peak:.3g} N m peak"
    return tau


def check_with_damper(damped, undamped):
    check_motion(damped)
    tau, c = closed_form("2", damped)
    assert c > 0
    np.testing.assert_allclose(damped.effort - undamped.effort, c * damped.velocity,
                               rtol=0, atol=1e-12)
    for name in (SHOULDER, ELBOW):
        k = damped.names.index(name)
        want = tau[name] + c * damped.velocity[:, k]
        assert np.max(np.abs(damped.effort[:, k] - want)) <= 0.01 * np.max(np.abs(want))
    # P 2.3.1: the peak shift is c × the peak velocity (P: 1.745e-4 × 400 deg/s ≈ 7e-2 N m)
    shift = damped.effort[:, damped.names.index(ELBOW)] - tau[ELBOW]
    assert shift.max() == pytest.approx(1.745e-4 * 441.7, rel=1e-3)


def test_in_process_torques_match_p_2_20_21_and_the_damper_adds_c_qdot():
    undamped = run_inprocess(load_scenario(SCENARIO, "1")).joints()
    damped = run_inprocess(load_scenario(SCENARIO, "2")).joints()
    check_without_damper(undamped)
    check_with_damper(damped, undamped)


@pytest.mark.graph
def test_graph_bag_torques_match_p_2_20_21_without_the_damper(runs):
    bag = open_bag(runs.get(SCENARIO, scenario=SCENARIO) / "bag")
    check_without_damper(read_joint_states(bag, topics.JOINT_STATES))


@pytest.mark.graph
def test_graph_bag_torques_differ_by_the_damper_torque_with_it(runs):
    undamped = read_joint_states(open_bag(runs.get(SCENARIO, scenario=SCENARIO) / "bag"),
                                 topics.JOINT_STATES)
    bag = open_bag(runs.get(f"{SCENARIO}_case2", "--case", "2", scenario=SCENARIO) / "bag")
    check_with_damper(read_joint_states(bag, topics.JOINT_STATES), undamped)


def test_a_sigmoid_after_the_end_of_the_run_is_refused_before_anything_runs():
    from neuromuscular_common.parameters import ParameterError

    with pytest.raises(ParameterError, match="'prescribed_start_time' = 0.1 for joint "
                                             "'elbow_flexion' is not before the end of the run"):
        load_scenario(SCENARIO, "1", ["arm_dynamics.duration=0.05"])
