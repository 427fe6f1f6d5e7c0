"""The ``body-excitation`` scenario (issue 17 item 4): any body, every muscle at a constant
excitation 0.2 from the body's default pose, written once for any number of muscles and
joints (scenarios.SCALAR_PER_ENTITY, DEFAULT_POSE); in process here, as the graph in
tests/test_body_excitation_graph.py."""
from __future__ import annotations

import numpy as np
import pytest

from arm_dynamics.osim import load_osim
from arm_dynamics.skeleton import find_model_file
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import ScenarioError, load_scenario
from neuromuscular_common import topics
from neuromuscular_common.parameters import ParameterError

SHORT = ["arm_dynamics.duration=0.1"]


@pytest.mark.parametrize("body", ["arm26", "limblab-arm"])
def test_one_excitation_and_the_default_pose_for_any_body(body):
    s = load_scenario("body-excitation", body=body, overrides=SHORT)
    assert s.body.name == body
    n = len(s.body.muscle_names)
    assert s.parameters["cns_controller"]["excitation"] == [0.2] * n
    assert s.parameters["cns_controller"]["pulse_excitation"] == [0.0] * n
    model = load_osim(find_model_file(s.body.plant.parameters["model_file"]), urdf_skeleton=False)
    defaults = {c.name: c.default_value for c in model.coordinates}
    assert s.parameters["arm_dynamics"]["initial_position"] == [defaults[j] for j in s.body.joint_names]
    assert s.parameters["arm_dynamics"]["initial_velocity"] == [0.0] * len(s.body.joint_names)


def test_arm26_runs_in_process_every_muscle_driven_at_0_2():
    """0.1 s: the command sent is 0.2 for every muscle at every step, the activations rise
    from 0.05 to a plateau near it (first-order activation dynamics, τ_act 10 ms: monotone,
    settled after 10 τ), the arm starts at the default pose and moves."""
    s = load_scenario("body-excitation", body="arm26", overrides=SHORT)
    run = run_inprocess(s)
    u = run.field(topics.CNS_COMMAND, "alpha_drive")
    assert u.shape == (101, 6) and np.all(u == 0.2)
    a = run.field(topics.MUSCLE_STATE, "activation")
    assert np.allclose(a[0], 0.05, atol=1e-3)
    assert np.all(np.diff(a, axis=0) >= -1e-12)
    assert np.all(np.abs(a[-1] - a[-2]) < 1e-6)          # settled: e^-10 of the rise left
    assert np.all(np.abs(a[-1] - 0.2) < 0.02)            # near the excitation (a_min 0.01)
    q = run.position
    np.testing.assert_array_equal(q[0], s.parameters["arm_dynamics"]["initial_position"])
    assert np.all(np.isfinite(q)) and np.ptp(q, axis=0).max() > 1e-3


def test_the_per_muscle_list_keeps_its_meaning():
    """A list is still one value per muscle, and the wrong length still an error (what
    arm26-excitation and every earlier scenario give)."""
    s = load_scenario("body-excitation", body="arm26",
                      overrides=SHORT + ["cns_controller.excitation=[0.1,0.2,0.3,0.4,0.5,0.6]"])
    assert s.parameters["cns_controller"]["excitation"] == [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    with pytest.raises((ParameterError, ScenarioError), match="excitation"):
        load_scenario("body-excitation", body="arm26",
                      overrides=SHORT + ["cns_controller.excitation=[0.1,0.2]"])
    assert load_scenario("arm26-excitation", case=2).parameters["cns_controller"]["excitation"] \
        == [0.05] * 6


def test_the_default_pose_needs_an_osim_body():
    with pytest.raises(ScenarioError, match="default_pose needs a body of plant kind osim_skeleton"):
        load_scenario("body-excitation", body="forearm", overrides=SHORT)
