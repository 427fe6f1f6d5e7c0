"""Every registered scenario: the multi-process graph computes exactly what the same models
compute in one process, on every recorded topic, bit for bit (lock-step over DDS, the stamped
array convention and the delay lines change no number)."""
from __future__ import annotations

from pathlib import Path

import pytest

from neuromuscular_bringup.bag_io import open_bag
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import available_scenarios, load_scenario
from neuromuscular_common import topics

from conftest import assert_bag_equals_inprocess

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)

#: the macaque-arm scenarios (39 MTUs each) are compared in test_graph_equals_inprocess_arm.py,
#: so that pytest-xdist's --dist loadfile runs the two halves on two workers
ARM_SCENARIOS = ("arm-bench", "arm-elbow-validation", "arm-excitation", "arm-passive",
                 "arm-stretch-reflex")
#: scenarios whose graph is compared with their in-process run by another file: the Vicon
#: replay (39 MTUs, IK, CMC) over the recording's first 0.5 s at the demo's 5 ms step on the
#: subject's scaled arm, test_replay_subject_graph.py (a run here would repeat that comparison
#: on the same code paths: CMC window, delay lines, lock-step)
ELSEWHERE = {"mocap-replay-macaque": "test_replay_subject_graph.py"}
SCENARIOS = [s for s in sorted(available_scenarios()) if s not in ARM_SCENARIOS + tuple(ELSEWHERE)]
SPANS: dict[str, tuple[str, ...]] = {}    #: scenario → overrides that shorten its compared run


def test_every_shipped_scenario_is_compared():
    assert {"forearm", "torso-lyapunov", "torso-soft", "torso-hard", "torso-sagittal",
            "torso-3d"} <= set(SCENARIOS)
    assert set(ARM_SCENARIOS) <= set(available_scenarios())
    here = Path(__file__).parent
    for name, where in ELSEWHERE.items():
        text = (here / where).read_text()
        assert f'"{name}"' in text and "assert_bag_equals_inprocess" in text, (name, where)


def compare_graph_with_inprocess(runs, name: str) -> None:
    """The scenario's graph bag (shared with the session's other graph tests) equals its
    in-process run on every recorded topic but /clock."""
    span = list(SPANS.get(name, ()))
    scenario = load_scenario(name, overrides=span)
    # runs shared with the other graph tests of the session (the forearm's case 1 is "case1")
    key, args = ("case1", ("--case", "1")) if name == "forearm" else \
        (name, tuple(a for o in span for a in ("--set", o)))
    bag = open_bag(runs.get(key, *args, scenario=name) / "bag")
    compared = assert_bag_equals_inprocess(bag, run_inprocess(scenario))
    assert set(compared) == set(scenario.recorded_topics) - {topics.CLOCK}


@pytest.mark.parametrize("name", SCENARIOS)
def test_graph_equals_inprocess_on_every_recorded_topic(runs, name):
    compare_graph_with_inprocess(runs, name)
