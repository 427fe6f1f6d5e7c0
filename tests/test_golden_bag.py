"""Golden-bag regression: today's graph against a committed output bag, message by message.

bags/golden/forearm_case4_300ms is case 4 (50 ms delay, amplification) over 0.3 s, recorded
by scripts/regenerate-golden. Every message of every topic must match: same stamps, same
labels, values within rtol 1e-9 / atol 1e-12 (on one machine the numbers are bit-identical;
the tolerance only allows another numpy/libm build to round differently). A physics change
that moves any number more than that fails here and must re-record the bag on purpose.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from conftest import ROOT, assert_bags_match, run_length
from neuromuscular_bringup.bag_io import open_bag, topics as bag_topics

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)

GOLDEN = ROOT / "bags" / "golden" / "forearm_case4_300ms"
RTOL, ATOL = 1e-9, 1e-12
SPAN = "arm_dynamics.duration=0.3"


def test_golden_bag_matches_message_by_message(runs):
    run = runs.get("golden_case4", "--case", "4", "--set", SPAN)
    new, old = open_bag(Path(run) / "bag"), open_bag(GOLDEN)
    _, steps = run_length("forearm", "4", [SPAN])   # 0.3 s at the forearm's default step
    assert all(count == steps for _, count in bag_topics(old).values())
    assert_bags_match(new, old, rtol=RTOL, atol=ATOL)
