"""``nmloop run body-excitation --body arm26`` as the graph computes exactly what the same
scenario computes in one process (0.1 s; the scenario's own 0.3 s on its default body is in
test_graph_equals_inprocess.py with every shipped scenario)."""
from __future__ import annotations

import pytest

from neuromuscular_bringup.bag_io import open_bag
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics

from conftest import assert_bag_equals_inprocess

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS

SHORT = "arm_dynamics.duration=0.1"


def test_body_excitation_graph_equals_inprocess_on_a_body_given(runs):
    out = runs.get("body-excitation-arm26", "--body", "arm26", "--set", SHORT,
                   scenario="body-excitation")
    bag = open_bag(out / "bag")
    scenario = load_scenario("body-excitation", body="arm26", overrides=[SHORT])
    compared = assert_bag_equals_inprocess(bag, run_inprocess(scenario))
    assert set(compared) == set(scenario.recorded_topics) - {topics.CLOCK}
    assert topics.CNS_COMMAND in compared and topics.MUSCLE_STATE in compared


#: 20 steps: the exact paths of the TSM's 33 muscles cost ≈ 0.15 s a step in each process
TSM_SPAN = "arm_dynamics.duration=0.02"


def test_body_excitation_on_the_tsm_graph_equals_inprocess(runs):
    """The imported thoracoscapular shoulder (general plant: ScapulothoracicJoint, the AC loop
    closed; exact wrapped paths) as the graph: the same numbers as in process."""
    out = runs.get("body-excitation-tsm", "--body", "tsm-shoulder", "--set", TSM_SPAN,
                   scenario="body-excitation")
    bag = open_bag(out / "bag")
    scenario = load_scenario("body-excitation", body="tsm-shoulder", overrides=[TSM_SPAN])
    compared = assert_bag_equals_inprocess(bag, run_inprocess(scenario))
    assert set(compared) == set(scenario.recorded_topics) - {topics.CLOCK}
