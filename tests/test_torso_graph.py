"""The torso experiments of K ch. 3 and 5 as real graphs (rosbag-based) and in one process.

Graph runs (one per scenario, shared through the session ``runs`` fixture) are kept short —
a torso step costs ≈4 ms of wall time with 2 cores — so slow settling (K 3.8 case 1 takes
≈10 s) is checked in-process over a longer run; the graph is checked to equal the in-process
computation exactly (test_graph_equals_inprocess.py), which carries the in-process physics
over to the graph.
"""
from __future__ import annotations

import numpy as np
import pytest

from neuromuscular_bringup.bag_io import open_bag, read_arrays, read_joint_states
from neuromuscular_bringup.bag_io import topics as bag_topics
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics

from conftest import run_length

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)

WEIGHT = 41.0 * 9.81  # N, Table 3.1 with g = 9.81


def bag_of(runs, scenario):
    return open_bag(runs.get(scenario, scenario=scenario) / "bag")


def array(bag, topic):
    return read_arrays(bag, topic).values[:, 0, :]


# -- torso-lyapunov (K 3.8 case 1) -------------------------------------------------------------
def test_lyapunov_graph_bag_has_positive_decreasing_v_and_reactions(runs):
    """Graph run of 5 s at the scenario's step: V > 0, V̇ ≤ 0 and V non-increasing (to 1e-6 J
    per step: the torque is held over a step), reaction near the weight, θ(0) as K 3.8."""
    bag = bag_of(runs, "torso-lyapunov")
    js = read_joint_states(bag, topics.JOINT_STATES)
    _, steps = run_length("torso-lyapunov")
    assert len(js.stamps_ns) == steps
    np.testing.assert_array_equal(js.position[0], [-0.25, 0.0, 0.3])
    v = array(bag, topics.CNS_LYAPUNOV)
    assert np.all(v[:, 0] > 0.0) and np.all(v[:, 1] <= 0.0)
    assert np.all(np.diff(v[:, 0]) < 1e-6)
    assert v[-1, 0] < 0.01 * v[0, 0]
    reaction = array(bag, topics.PLANT_REACTION)
    assert len(reaction) == steps
    assert abs(reaction[-1, 1] - WEIGHT) < 0.02 * WEIGHT
    counts = bag_topics(bag)
    assert set(counts) == set(load_scenario("torso-lyapunov").recorded_topics)
    assert all(c == steps for _, c in counts.values())


def test_lyapunov_case_1_settles_reactions_to_the_weight_in_process():
    """In-process, 12 s (K: settling ≈10 s): vertical reaction within 1 % of the weight and
    horizontal reactions within 1 % of it from 10 s on; V̇ ≤ 0 throughout."""
    r = run_inprocess(load_scenario("torso-lyapunov", None, ["arm_dynamics.duration=12.0"]))
    late = r.joints().times_s >= 10.0
    reaction = r.arrays(topics.PLANT_REACTION).values[:, 0, :]
    assert np.all(np.abs(reaction[late, 1] - WEIGHT) < 0.01 * WEIGHT)
    assert np.all(np.abs(reaction[late][:, [0, 2]]) < 0.01 * WEIGHT)
    assert np.all(np.abs(r.position[late]) < 0.01)
    assert np.all(r.field(topics.CNS_LYAPUNOV, "V_dot") <= 0.0)
    # oscillatory: θ1 changes sign several times before settling
    assert np.count_nonzero(np.diff(np.sign(r.position[:, 0]))) >= 4


# -- torso-hard and torso-soft (K 3.8 cases 3 and 2) -------------------------------------------
def test_hard_stop_graph_keeps_theta2_on_its_side_with_a_pushing_torque(runs):
    """Graph run of 3 s: θ2 ≥ −1e-6 throughout; τ ≥ 0, zero out of contact; the
    initial press (≈ 37 N m; K ≈ 35 ft lb ≈ 47 N m) and contact lost and made again."""
    bag = bag_of(runs, "torso-hard")
    theta2 = read_joint_states(bag, topics.JOINT_STATES).position[:, 1]
    assert theta2.min() >= -1e-6
    c = array(bag, topics.PLANT_CONSTRAINT)
    tau, contact = c[:, 0], c[:, 1]
    assert np.all(tau >= 0.0)
    assert np.all(tau[contact == 0.0] == 0.0)
    assert 30.0 < tau[0] < 50.0
    assert np.count_nonzero(np.diff(contact)) >= 4          # lift-off and touch-down, repeatedly


def test_soft_constraint_graph_is_stable_and_lets_theta2_move(runs):
    """Graph run of 3 s: the K 3.99 law brings θ1, θ3 back toward 0 without a stop
    (θ2 free: it goes negative, which the hard stop forbids); no stop torque."""
    bag = bag_of(runs, "torso-soft")
    js = read_joint_states(bag, topics.JOINT_STATES)
    assert np.all(np.abs(js.position) < 0.5)
    assert np.all(np.abs(js.position[-1, [0, 2]]) < 0.12)
    assert js.position[:, 1].min() < -0.05
    assert np.all(array(bag, topics.PLANT_CONSTRAINT)[:, 0] == 0.0)


# -- torso-sagittal and torso-3d (K 5.5 cases 1 and 2) ----------------------------------------
def muscle_field(bag, topic, name):
    s = read_arrays(bag, topic)
    return s.values[:, :, s.fields.index(name)], s.entities


def test_sagittal_graph_reaches_the_target_and_the_rectus_shortens(runs):
    """Graph run of 5 s: θ1 → 0.2 rad (steady-state error < 0.002), θ2 = θ3 = 0;
    muscle lengths start at Table 5.4's resting lengths, rectus 0.33 → ≈0.30 m (Fig. 5.28);
    the stretched sacrospinalis holds the weight; exactly the in-process numbers."""
    bag = bag_of(runs, "torso-sagittal")
    js = read_joint_states(bag, topics.JOINT_STATES)
    assert abs(js.position[-1, 0] - 0.2) < 0.002
    assert np.all(np.abs(js.position[:, 1:]) < 1e-9)
    length, muscles = muscle_field(bag, topics.MUSCLE_KINEMATICS, "length")
    np.testing.assert_allclose(length[0, :4], [0.33, 0.46, 0.20, 0.20], atol=1e-12)
    rectus, sacro = muscles.index("rectus_abdominis"), muscles.index("sacrospinalis")
    assert length[-1, rectus] == pytest.approx(0.30, abs=0.005)
    assert length[-1, sacro] > 0.48
    force, _ = muscle_field(bag, topics.MUSCLE_STATE, "force")
    holding = 41 * 9.81 * 0.42 * np.sin(0.2) / (0.14 * np.cos(0.2))   # m g ℓ sin θ1 / (x cos θ1)
    assert force[-1, sacro] - force[-1, rectus] == pytest.approx(holding, rel=0.01)
    spindle, _ = muscle_field(bag, topics.REFLEX_DRIVE, "spindle_output")
    assert spindle[-1, sacro] == pytest.approx(0.1546 * 0.2, rel=0.01) and spindle[-1, rectus] == 0.0


def test_3d_graph_holds_theta2_with_the_transverse_muscles(runs):
    """Graph run of 5 s: θ1 = θ3 = 0.2 within 0.002, |θ2| < 0.01 throughout, held by a
    transverse force of the order of 50 N (K 5.5 case 2)."""
    bag = bag_of(runs, "torso-3d")
    js = read_joint_states(bag, topics.JOINT_STATES)
    assert abs(js.position[-1, 0] - 0.2) < 0.002 and abs(js.position[-1, 2] - 0.2) < 0.002
    assert np.all(np.abs(js.position[:, 1]) < 0.01)
    force, muscles = muscle_field(bag, topics.MUSCLE_STATE, "force")
    transverse = force[-1, [muscles.index("right_transverse"), muscles.index("left_transverse")]]
    assert 30.0 < transverse.max() < 80.0
    length, _ = muscle_field(bag, topics.MUSCLE_KINEMATICS, "length")
    np.testing.assert_allclose(length[0], [0.33, 0.46, 0.20, 0.20, 0.14 * np.sqrt(2), 0.14 * np.sqrt(2)],
                               atol=1e-12)       # transverse: geometric 0.198 m (Table 5.4 prints 0.28)
    assert abs(read_arrays(bag, topics.PLANT_REACTION).values[-1, 0, 1] - WEIGHT) < 0.01 * WEIGHT


def test_without_transverse_bias_theta2_drifts_in_process():
    """K 5.5 case 2: without the transverse force the coupling moves θ2 (in-process, 2 s)."""
    from cns_controller import torso_muscle_model as tm

    s = load_scenario("torso-3d", None, ["arm_dynamics.duration=2.0",
                                         "cns_controller.transversal_poles=[-9.62, -46.37]"])
    original = tm.gravity_bias

    def no_transverse(*args, **kwargs):
        u = original(*args, **kwargs)
        u[1] = 0.0
        return u
    import cns_controller.torso_cns as tc
    tc.gravity_bias = no_transverse
    try:
        r = run_inprocess(s)
    finally:
        tc.gravity_bias = original
    assert np.abs(r.position[:, 1]).max() > 0.02


def test_a_recorded_torso_reference_drives_the_cns_and_reproduces_the_run(runs):
    """Bag replay for the muscle-driven torso: the CNS follows the bag's /reference/joint_states
    (reference_source: topic) and the run is reproduced exactly."""
    source = runs.get("torso-sagittal", scenario="torso-sagittal") / "bag"
    replay = open_bag(runs.get("torso-sagittal-replayed", "--bag", str(source),
                               scenario="torso-sagittal") / "bag")
    original = open_bag(source)
    for topic in (topics.REFERENCE_JOINT_STATES, topics.JOINT_STATES):
        np.testing.assert_array_equal(read_joint_states(replay, topic).position,
                                      read_joint_states(original, topic).position, err_msg=topic)
