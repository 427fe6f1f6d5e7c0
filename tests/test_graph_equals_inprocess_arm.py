"""The macaque-arm scenarios of test_graph_equals_inprocess.py (39 MTUs each: the slowest
half), in a file of their own so that the two halves run on two pytest-xdist workers."""
from __future__ import annotations

import pytest

from test_graph_equals_inprocess import ARM_SCENARIOS, compare_graph_with_inprocess

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)


@pytest.mark.parametrize("name", ARM_SCENARIOS)
def test_graph_equals_inprocess_on_every_recorded_topic(runs, name):
    compare_graph_with_inprocess(runs, name)
