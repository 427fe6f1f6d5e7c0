"""``nmloop run … --pace P``: the lock-step graph held to the wall clock (issue 9, part 3).

The paced run computes exactly what the unpaced run computes (the plant still waits for every
node at every step; pacing only delays when a step is published), writes its lag report
(``pace.json``, and ``pace`` in ``summary.json``), and warns when it cannot keep up. No
assertion here depends on the machine's speed: an impossible pace (1000x real time) must warn;
an easy one (0.05x real time: 20 ms of wall per 1 ms step, with a 3 s warning threshold) must
not; the only wall-time check is a lower bound (a paced run cannot finish early), which load
can only make truer.
"""
from __future__ import annotations

import json
import re
from types import SimpleNamespace

import pytest

from neuromuscular_bringup.bag_io import (open_bag, read_arrays, read_joint_states,
                                          topics as bag_topics)
from neuromuscular_common import topics

from conftest import assert_bag_equals_inprocess, nmloop

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)

# 100 steps at 1 ms (the forearm's default step is 5 ms; 1 ms keeps the easy pace's bound and
# the impossible pace's many steps over its warning)
SHORT = ("--case", "1", "--set", "arm_dynamics.duration=0.1", "--set", "arm_dynamics.step_size=0.001")
EASY_PACE, EASY_WARN_LAG_S = 0.05, 3.0
REPORT_KEYS = {"pace", "step_size_s", "steps", "warn_lag_s", "max_lag_s", "min_lag_s", "p99_lag_s",
               "mean_lag_s", "final_lag_s", "final_sim_behind_s", "steps_over_warn_lag",
               "kept_up", "behind_from_sim_s", "wall_s", "sim_s", "achieved_real_time_factor"}


def _run(out, *args, check=True):
    return nmloop("run", "forearm", *SHORT, *args, "--out", str(out), "--no-report", "--quiet",
                  check=check)


@pytest.fixture(scope="module")
def easy(tmp_path_factory):
    out = tmp_path_factory.mktemp("paced") / "easy"
    proc = _run(out, "--pace", str(EASY_PACE),
                "--set", f"arm_dynamics.pace_warn_lag={EASY_WARN_LAG_S}")
    return out, proc


@pytest.fixture(scope="module")
def impossible(tmp_path_factory):
    out = tmp_path_factory.mktemp("paced") / "impossible"
    return out, _run(out, "--pace", "1000")


def _as_run(bag):
    """A bag's topics in the shape of an in-process run (``.topics[topic]``), so the paced bag
    is compared with the unpaced one by the helper that compares a bag with a run."""
    read = {topics.JOINT_STATE_TYPE: read_joint_states, topics.ARRAY_TYPE: read_arrays}
    return SimpleNamespace(topics={t: read[m](bag, t) for t, (m, _) in bag_topics(bag).items()
                                   if m in read})


def test_a_paced_run_records_the_unpaced_runs_data_bit_for_bit(runs, easy):
    paced = open_bag(easy[0] / "bag")
    unpaced = open_bag(runs.get("short_100_steps", *SHORT) / "bag")
    assert bag_topics(paced).keys() == bag_topics(unpaced).keys()
    compared = assert_bag_equals_inprocess(paced, _as_run(unpaced))
    assert topics.JOINT_STATES in compared and topics.MUSCLE_STATE in compared
    assert [t for t, _ in paced.raw[topics.CLOCK]] == [t for t, _ in unpaced.raw[topics.CLOCK]]


def test_the_lag_report_is_written_and_well_formed(easy):
    out, proc = easy
    report = json.loads((out / "pace.json").read_text())
    assert set(report) == REPORT_KEYS
    assert report["pace"] == EASY_PACE and report["step_size_s"] == 0.001
    assert report["steps"] == 101 and report["sim_s"] == pytest.approx(0.099)
    assert report["warn_lag_s"] == EASY_WARN_LAG_S
    assert 0.0 <= report["p99_lag_s"] <= report["max_lag_s"]
    assert 0.0 <= report["final_lag_s"] <= report["max_lag_s"]
    assert json.loads((out / "summary.json").read_text())["pace"] == report
    line = next(l for l in proc.stdout.splitlines() if l.startswith("nmloop: paced at"))
    assert re.search(r"lag max [\d.]+ ms, p99 [\d.]+ ms", line), line


def test_an_easy_pace_keeps_up_without_a_warning_and_publishes_no_step_early(easy):
    out, proc = easy
    report = json.loads((out / "pace.json").read_text())
    assert report["kept_up"] and report["behind_from_sim_s"] is None
    assert "could not keep pace" not in proc.stderr + proc.stdout
    # the plant slept: no step before its due time (lag >= 0), so steps 1..100 took at least
    # 99 x 20 ms of wall (a lower bound: load can only make it longer)
    assert report["min_lag_s"] >= 0.0
    assert report["wall_s"] >= 0.099 / EASY_PACE


def test_an_impossible_pace_warns_with_the_sim_time_it_fell_behind(impossible):
    out, proc = impossible
    report = json.loads((out / "pace.json").read_text())
    assert not report["kept_up"] and report["steps_over_warn_lag"] > 0
    assert 0.0 < report["behind_from_sim_s"] <= 0.1
    assert report["max_lag_s"] > report["warn_lag_s"] == pytest.approx(0.020)
    warning = next(l for l in proc.stderr.splitlines() if "warning:" in l)
    assert warning.startswith("nmloop run: warning: could not keep pace 1000")
    assert f"t = {report['behind_from_sim_s']:.3f} s" in warning
    assert "cannot keep pace 1000" in (out / "logs" / "arm_dynamics.log").read_text()


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf", "fast"])
def test_a_bad_pace_is_refused_naming_the_option(tmp_path, value):
    proc = nmloop("run", "forearm", "--pace", value, "--out", str(tmp_path / "run"),
                  check=False)
    assert proc.returncode == 2
    assert f"argument --pace: {value!r} is not a positive finite number" in proc.stderr
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("value", ["-1", ".nan"])
def test_a_bad_pace_parameter_is_refused_before_any_process_starts(tmp_path, value):
    proc = nmloop("run", "forearm", "--set", f"arm_dynamics.pace={value}",
                  "--out", str(tmp_path / "run"), check=False)
    assert proc.returncode == 2 and "'pace'" in proc.stderr, proc.stderr
    assert not (tmp_path / "run").exists()
