"""Scenario files: the shipped ones load; a bad one names the file and what is wrong."""
import pytest

from neuromuscular_bringup.scenarios import ScenarioError, available_scenarios, load_scenario
from neuromuscular_common import topics
from neuromuscular_common.parameters import ParameterError

GOOD = """
body: forearm
roles: [plant, muscles, sensors, cns, mapper]
step_size: 0.001
duration: 0.1
cases: {1: {description: one}}
"""


def test_every_shipped_scenario_loads_with_the_roles_and_topics_its_kinds_declare():
    expected = {"forearm": ("gain_programming", topics.CNS_COMMAND),
                "torso-lyapunov": ("lyapunov", topics.CNS_JOINT_TORQUES),
                "torso-soft": ("soft_constraint", topics.CNS_JOINT_TORQUES),
                "torso-hard": ("soft_constraint", topics.CNS_JOINT_TORQUES),
                "torso-sagittal": ("bias_pole_placement", topics.CNS_COMMAND),
                "torso-3d": ("bias_pole_placement", topics.CNS_COMMAND)}
    assert set(expected) <= set(available_scenarios())
    for name, (controller, loop_topic) in expected.items():
        s = load_scenario(name)
        assert s.controller == controller
        cns = next(n for n in s.nodes if n.node == "cns_controller")
        assert cns.lockstep_topic == loop_topic
        assert s.parameters["arm_dynamics"]["torque_topic"] == (
            topics.MUSCLE_JOINT_TORQUES if s.has("muscles") else topics.CNS_JOINT_TORQUES)
    assert topics.CNS_LYAPUNOV in load_scenario("torso-lyapunov").recorded_topics
    assert topics.PLANT_REACTION in load_scenario("torso-3d").recorded_topics
    assert topics.PLANT_REACTION not in load_scenario("forearm").recorded_topics


def test_a_scenario_file_of_ones_own_runs_with_node_defaults_and_the_body(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(GOOD)
    s = load_scenario(str(path))
    assert (s.name, s.case, s.default_out) == ("mine", "1", "out/mine")
    assert s.parameters["arm_dynamics"]["duration"] == 0.1


@pytest.mark.parametrize("text, message", [
    (GOOD + "colour: red\n", r"mine.yaml: unknown key\(s\) \['colour'\]"),
    (GOOD.replace("roles: [plant, muscles, sensors, cns, mapper]", "roles: [plant, muscles, cns]"),
     r"role 'muscles' needs the role\(s\) \['sensors'\]"),
    (GOOD.replace("roles: [plant, muscles, sensors, cns, mapper]", "roles: [cns, plant]"),
     "'roles' must start with plant"),
    (GOOD.replace("duration: 0.1\n", ""), "mine.yaml: 'duration' is required"),
    (GOOD.replace("cases: {1: {description: one}}", "cases: {}"), "'cases' must list at least one case"),
    (GOOD + "parameters: {spindle: {conduction_delay: 0.1}}\n", "unknown node 'spindle'"),
])
def test_a_bad_scenario_file_names_the_file_and_the_problem(tmp_path, text, message):
    path = tmp_path / "mine.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=message):
        load_scenario(str(path))


def test_a_controller_the_body_does_not_support_is_refused(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(GOOD + "controller: lyapunov\n")
    with pytest.raises(ParameterError, match="body 'forearm' has no controller 'lyapunov'"):
        load_scenario(str(path))


def test_unknown_scenarios_are_named():
    with pytest.raises(ScenarioError, match=r"unknown scenario 'forarm'; known: \[.*'forearm'"):
        load_scenario("forarm")


def test_the_muscles_and_the_spindle_node_take_the_plants_exchange_step():
    """hill_mtu integrates in the exchange step and the spindle node counts delays in it: both
    follow the plant's step (the scenario's or a --set of it); a different one is an error.
    The hill_mtu muscles of an arm send the plant their joint damping; the linear-Hill forearm's
    do not."""
    s = load_scenario("arm-bench", None, ["arm_dynamics.step_size=0.002"])
    assert s.parameters["muscle_model"]["step_size"] == 0.002
    assert s.parameters["spindle_reflex"]["step_size"] == 0.002
    assert s.parameters["arm_dynamics"]["damping_topic"] == topics.MUSCLE_JOINT_DAMPING
    assert topics.MUSCLE_JOINT_DAMPING in s.recorded_topics
    with pytest.raises(ScenarioError, match="muscle_model.step_size = 0.001 differs"):
        load_scenario("arm-bench", None, ["arm_dynamics.step_size=0.002",
                                          "muscle_model.step_size=0.001"])
    off = load_scenario("arm-bench", None, ["muscle_model.joint_damping=false"])
    assert "damping_topic" not in off.parameters["arm_dynamics"]
    assert topics.MUSCLE_JOINT_DAMPING not in off.recorded_topics
    forearm = load_scenario("forearm")
    assert "step_size" not in forearm.parameters["muscle_model"]     # linear Hill: no step
    for name in ("forearm", "torso-sagittal"):       # the packages' configs set no spindle step
        s = load_scenario(name, None, ["arm_dynamics.step_size=0.0025"])
        assert s.parameters["spindle_reflex"]["step_size"] == 0.0025, name
    assert topics.MUSCLE_JOINT_DAMPING not in forearm.recorded_topics
