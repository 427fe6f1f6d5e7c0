"""A body and a scenario defined outside ros2_ws/src (tests/data/), made of existing kinds
only, run as the multi-process graph and in one process with identical data: adding a body
adds files and edits none."""
from __future__ import annotations

import os
import re

import numpy as np
import pytest

from conftest import ROOT, assert_bag_equals_inprocess, graph_env, next_domain_id
from neuromuscular_bringup.bag_io import open_bag, read_arrays, read_joint_states
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)

DATA = ROOT / "tests" / "data"
SCENARIO = DATA / "scenarios" / "two-joint-reach.yaml"
TARGET = np.array([0.15, 0.2])


@pytest.fixture(scope="module")
def graph_bag(runs):
    return open_bag(runs.get("two_joint", scenario=str(SCENARIO)) / "bag")


def test_the_body_and_scenario_are_test_files_of_existing_kinds():
    s = load_scenario(str(SCENARIO))
    assert s.body.path == (DATA / "bodies" / "two_joint_arm.yaml").resolve()
    assert not str(s.body.path).startswith(str(ROOT / "ros2_ws"))
    assert (s.body.plant.kind, s.body.muscle_model.kind, s.controller) == (
        "pendulum", "linear_hill", "gain_programming")
    assert s.body.joint_names == ("shoulder", "elbow") and len(s.body.muscles) == 4


def test_graph_and_in_process_runs_give_identical_data(graph_bag):
    compared = assert_bag_equals_inprocess(graph_bag, run_inprocess(load_scenario(str(SCENARIO))))
    assert set(compared) >= {topics.JOINT_STATES, topics.MUSCLE_STATE, topics.REFLEX_DRIVE,
                             topics.CNS_COMMAND, topics.AFFERENT_RATES, topics.SPINAL_ACTIVITY}


def test_each_joint_is_driven_by_its_own_pair_toward_its_target(graph_bag):
    js = read_joint_states(graph_bag, topics.JOINT_STATES)
    assert js.names == ("shoulder", "elbow") and len(js.stamps_ns) == 1001
    assert np.all(np.abs(js.position[-1] - TARGET) < 0.02)
    assert np.all(js.position.max(axis=0) < TARGET * 1.02)         # no overshoot beyond 2 %
    state = read_arrays(graph_bag, topics.MUSCLE_STATE)
    force = state.values[-1, :, state.fields.index("force")]
    flexors = [state.entities.index(m) for m in ("pectoralis", "biceps_long")]
    # near its target each link's weight is held by its flexor: m g l sin θ / a
    holding = np.array([2.4 * 9.8 * 0.2, 1.85 * 9.8 * 0.25]) * np.sin(js.position[-1]) / [0.06, 0.05]
    np.testing.assert_allclose(force[flexors], holding, rtol=0.05)


def test_a_muscle_without_a_spinal_row_has_zero_weight_in_every_segment(graph_bag):
    """pectoralis has spinal_row: null; the segment map is the mean over the other three."""
    rates = read_arrays(graph_bag, topics.AFFERENT_RATES)
    spinal = read_arrays(graph_bag, topics.SPINAL_ACTIVITY)
    ia = rates.values[-1, :, rates.fields.index("ia")]
    i = [rates.entities.index(m) for m in ("deltoid_posterior", "biceps_long", "triceps_long")]
    w_c8 = np.array([0.0808, 0.0808, 0.5331])      # Table 3.3, C8: deltoid = biceps row, triceps
    expected = (w_c8 @ ia[i]) / w_c8.sum()
    assert spinal.values[-1, spinal.entities.index("C8"), 0] == pytest.approx(expected, rel=1e-12)


def test_bodies_and_scenarios_on_the_search_paths_are_found_by_name(tmp_path):
    import subprocess

    env = {**graph_env(next_domain_id()), "NMLOOP_SCENARIO_PATH": str(DATA / "scenarios"),
           "NMLOOP_BODY_PATH": str(DATA / "bodies")}
    out = subprocess.run([str(ROOT / "scripts" / "nmloop"), "list"], capture_output=True,
                         text=True, env=env, timeout=120, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert re.search(r"two-joint-reach +body two_joint_arm, controller gain_programming, "
                     r"2 case\(s\)", out.stdout), out.stdout
    assert re.search(r"two_joint_arm +2 joint\(s\), 4 muscle\(s\)", out.stdout), out.stdout
    assert os.environ.get("NMLOOP_SCENARIO_PATH") is None   # the test session's env is untouched
