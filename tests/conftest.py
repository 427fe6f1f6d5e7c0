"""Fixtures for the integration tests: run real multi-process graphs through scripts/nmloop.

Each graph gets a ROS domain of its own and loopback-only discovery: ``nmloop()`` runs
without ROS_DOMAIN_ID, so nmloop chooses a free domain as it does for a user; a test that
attaches its own nodes to a graph gives it an explicit one (:func:`next_domain_id`). Runs of
the same case are shared between tests of a session.
"""
from __future__ import annotations

import itertools
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from neuromuscular_bringup.bag_io import topics as bag_topics
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics

ROOT = Path(__file__).resolve().parents[1]
NMLOOP = ROOT / "scripts" / "nmloop"
INSTALL = ROOT / "ros2_ws" / "install"
#: Graphs of this test session use domains BASE..BASE+SPAN-1 (set NMLOOP_TEST_DOMAIN_BASE to
#: run two test sessions side by side without their graphs seeing each other).
DOMAIN_BASE = int(os.environ.get("NMLOOP_TEST_DOMAIN_BASE", "100"))
DOMAIN_SPAN = 30
#: under pytest-xdist each worker takes its own share of the span
_WORKERS = max(1, int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1")))
_WORKER = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0")[2:] or 0) % _WORKERS
_SHARE = DOMAIN_SPAN // _WORKERS
_domains = itertools.count(os.getpid() % _SHARE)


def next_domain_id() -> int:
    """An explicit ROS_DOMAIN_ID for a graph a test attaches to (Linux allows 0-232)."""
    return DOMAIN_BASE + _WORKER * _SHARE + next(_domains) % _SHARE


def graph_env(domain_id: int | None) -> dict[str, str]:
    """The environment of a sourced workspace (install/setup.bash), loopback-only, with
    ``domain_id`` as ROS_DOMAIN_ID (None: none, so nmloop chooses the run's own domain)."""
    from neuromuscular_bringup.environment import ros_environment

    env = ros_environment(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    if domain_id is None:
        env.pop("ROS_DOMAIN_ID", None)
    return env


def nmloop(*args: str, timeout: float = 180.0, check: bool = True) -> subprocess.CompletedProcess:
    """Run ``scripts/nmloop ARGS`` (its graph on a domain nmloop chooses); returns the
    completed process."""
    if not (INSTALL / "neuromuscular_bringup").is_dir():
        pytest.fail("the workspace is not built: run the tests with `make test`")
    proc = subprocess.run([str(NMLOOP), *args], capture_output=True, text=True,
                          timeout=timeout, env=graph_env(None), cwd=ROOT)
    if check and proc.returncode != 0:
        pytest.fail(f"nmloop {' '.join(args)} exited {proc.returncode}\n"
                    f"stdout:\n{proc.stdout}\nstderr:\n{proc.stderr}")
    return proc


class RunCache:
    """Graph runs shared across tests: key → run directory."""

    def __init__(self, base: Path) -> None:
        self.base = base
        self.runs: dict[str, Path] = {}
        self.failed: dict[str, str] = {}

    def get(self, key: str, *args: str, scenario: str = "forearm") -> Path:
        if key in self.failed:        # the run's own error, not "output directory exists"
            pytest.fail(f"the shared run {key!r} failed in an earlier test:\n{self.failed[key]}")
        if key not in self.runs:
            out = self.base / key
            try:
                nmloop("run", scenario, *args, "--out", str(out), "--no-report", "--quiet")
            except pytest.fail.Exception as exc:
                self.failed[key] = str(exc)
                raise
            self.runs[key] = out
        return self.runs[key]


def run_length(name: str, case: str | None = None, overrides=()) -> tuple[float, int]:
    """(exchange step in s, messages per topic = steps 0..N) of scenario ``name``'s run, from
    its files (the tests read the step instead of assuming one)."""
    s = load_scenario(name, case, list(overrides))
    return s.step_size, int(round(s.duration / s.step_size)) + 1


def rms(x, axis: int = 0) -> np.ndarray:
    """Root mean square of ``x`` along ``axis`` (default: over time, per column)."""
    return np.sqrt(np.mean(np.asarray(x) ** 2, axis=axis))


def tracking_error_deg(bag) -> dict[str, float]:
    """RMS of q¹ (/joint_states) − q⁰ (/reference/joint_states, interpolated on the steps) per
    joint, degrees: the CMC's tracking in a replay bag."""
    from neuromuscular_bringup.bag_io import read_joint_states

    q1 = read_joint_states(bag, topics.JOINT_STATES)
    q0 = read_joint_states(bag, topics.REFERENCE_JOINT_STATES)
    q0_on_steps = np.column_stack([np.interp(q1.times_s, q0.times_s, q0.position[:, j])
                                   for j in range(len(q0.names))])
    return dict(zip(q1.names, np.rad2deg(rms(q1.position - q0_on_steps))))


def assert_bag_equals_inprocess(bag, run, skip=(topics.CLOCK,)) -> list[str]:
    """Every topic of ``bag`` holds exactly (bit for bit) what the in-process ``run`` computed
    for it; returns the topics compared. A recorded topic the run lacks is a failure."""
    from neuromuscular_bringup.bag_io import read_arrays, read_joint_states

    compared = []
    for topic, (msgtype, _) in bag_topics(bag).items():
        if topic in skip:
            continue
        assert topic in run.topics, f"{topic} is in the bag but not in the in-process run"
        ref = run.topics[topic]
        if msgtype == topics.JOINT_STATE_TYPE:
            got = read_joint_states(bag, topic)
            assert got.names == ref.names, topic
            for attr in ("stamps_ns", "position", "velocity", "effort"):
                np.testing.assert_array_equal(getattr(got, attr), getattr(ref, attr),
                                              err_msg=f"{topic} {attr}")
        else:
            got = read_arrays(bag, topic)
            assert (got.entities, got.fields) == (ref.entities, ref.fields), topic
            np.testing.assert_array_equal(got.stamps_ns, ref.stamps_ns, err_msg=topic)
            np.testing.assert_array_equal(got.values, ref.values, err_msg=topic)
        compared.append(topic)
    return compared


@pytest.fixture(scope="session")
def runs(tmp_path_factory) -> RunCache:
    return RunCache(tmp_path_factory.mktemp("runs"))


sys.path.insert(0, str(ROOT / "tests"))


def assert_spinal_maps_are_p3_5(bag, body_name: str) -> None:
    """/spinal/activity of ``bag`` is P 3.5 recomputed offline from its /afferents/rates with
    the body's segment map (rtol 1e-12: the same arithmetic; same stamps)."""
    from afferent_mapper.segments import MAPPER_PARAMETERS, segment_map_for
    from neuromuscular_bringup.bag_io import read_arrays
    from neuromuscular_common.body import load_body

    rates = read_arrays(bag, topics.AFFERENT_RATES)
    maps = read_arrays(bag, topics.SPINAL_ACTIVITY)
    smap = segment_map_for(load_body(body_name), MAPPER_PARAMETERS["segments"].default)
    assert maps.entities == tuple(smap.segments)
    np.testing.assert_array_equal(maps.stamps_ns, rates.stamps_ns)
    offline = np.array([smap.activity_table(r) for r in rates.values])
    np.testing.assert_allclose(maps.values, offline, rtol=1e-12, atol=1e-12)


def assert_bags_match(new, old, rtol: float = 0.0, atol: float = 0.0) -> None:
    """``new`` holds what ``old`` holds, message for message: the same topics, counts and
    bag times, the same labels and joint names, values equal (within ``rtol``/``atol``;
    0: bit for bit). Decoded, not byte-compared: the run id a message carries differs between
    two runs, and CDR alignment padding is not initialized by the rmw."""
    from neuromuscular_bringup.bag_io import read_arrays, read_joint_states

    assert bag_topics(new) == bag_topics(old)
    for topic, (msgtype, _) in bag_topics(old).items():
        assert [t for t, _ in new.raw[topic]] == [t for t, _ in old.raw[topic]], topic
        if msgtype == topics.ARRAY_TYPE:
            a, b = read_arrays(new, topic), read_arrays(old, topic)
            assert (a.entities, a.fields) == (b.entities, b.fields), topic
            np.testing.assert_allclose(a.values, b.values, rtol=rtol, atol=atol, err_msg=topic)
        elif msgtype == topics.JOINT_STATE_TYPE:
            a, b = read_joint_states(new, topic), read_joint_states(old, topic)
            assert a.names == b.names, topic
            for x, y in ((a.position, b.position), (a.velocity, b.velocity), (a.effort, b.effort)):
                np.testing.assert_allclose(x, y, rtol=rtol, atol=atol, err_msg=topic)
