"""Golden-bag regression: today's graph against a committed output bag, message by message.

bags/golden/forearm_case4_300ms is case 4 (50 ms delay, amplification) over 0.3 s, recorded
by scripts/regenerate-golden. Every message of every topic must match: same stamps, same
labels, values within rtol 1e-9 / atol 1e-12 (on one machine the numbers are bit-identical;
the tolerance only allows another numpy/libm build to round differently). A physics change
that moves any number more than that fails here and must re-record the bag on purpose.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT, run_length
from neuromuscular_bringup.bag_io import open_bag, read_arrays, read_joint_states, topics as bag_topics
from neuromuscular_common import topics

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)

GOLDEN = ROOT / "bags" / "golden" / "forearm_case4_300ms"
RTOL, ATOL = 1e-9, 1e-12
SPAN = "arm_dynamics.duration=0.3"


def test_golden_bag_matches_message_by_message(runs):
    run = runs.get("golden_case4", "--case", "4", "--set", SPAN)
    new, old = open_bag(Path(run) / "bag"), open_bag(GOLDEN)
    assert bag_topics(new) == bag_topics(old)
    _, steps = run_length("forearm", "4", [SPAN])   # 0.3 s at the forearm's default step
    for topic, (msgtype, count) in bag_topics(old).items():
        assert count == steps, topic
        assert [t for t, _ in new.raw[topic]] == [t for t, _ in old.raw[topic]], topic
        if msgtype == topics.ARRAY_TYPE:
            a, b = read_arrays(new, topic), read_arrays(old, topic)
            assert (a.entities, a.fields) == (b.entities, b.fields), topic
            np.testing.assert_allclose(a.values, b.values, rtol=RTOL, atol=ATOL, err_msg=topic)
        elif msgtype == topics.JOINT_STATE_TYPE:
            a, b = read_joint_states(new, topic), read_joint_states(old, topic)
            assert a.names == b.names, topic
            for x, y in ((a.position, b.position), (a.velocity, b.velocity), (a.effort, b.effort)):
                np.testing.assert_allclose(x, y, rtol=RTOL, atol=ATOL, err_msg=topic)
