"""``muscle_model.workers.ordered_map``: the items' results in order, from forked workers."""
from __future__ import annotations

import os

import numpy as np
import pytest

from muscle_model.workers import default_jobs, ordered_map


def test_results_come_in_order_from_other_processes():
    parent = os.getpid()
    got = list(ordered_map(lambda k: (k, np.arange(k) * 0.5, os.getpid()), range(9), jobs=2))
    assert [g[0] for g in got] == list(range(9))
    for k, a, _ in got:
        np.testing.assert_array_equal(a, np.arange(k) * 0.5)
    assert {pid for *_, pid in got} - {parent}                # computed in the workers


def test_one_job_or_one_item_runs_here():
    parent = os.getpid()
    assert list(ordered_map(lambda k: os.getpid(), range(3), jobs=1)) == [parent] * 3
    assert list(ordered_map(lambda k: os.getpid(), [0], jobs=4)) == [parent]
    assert list(ordered_map(lambda k: k, [], jobs=2)) == []


def test_a_workers_error_is_raised_here():
    def f(k):
        if k == 3:
            raise ValueError(f"item {k}")
        return k
    with pytest.raises(ValueError, match="item 3"):
        list(ordered_map(f, range(6), jobs=2))


def test_nested_maps_run_in_the_worker():
    got = list(ordered_map(lambda k: list(ordered_map(lambda j: (j, os.getpid()), range(2), 2)),
                           range(2), jobs=2))
    for inner in got:
        assert len({pid for _, pid in inner}) == 1            # one worker ran both


def test_default_jobs_is_the_cpus_this_process_may_use():
    assert default_jobs() == len(os.sched_getaffinity(0)) >= 1
