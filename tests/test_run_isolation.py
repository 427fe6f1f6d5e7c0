"""Two runs at once never mix (issue 16): each graph on a domain of its own by default, an
explicit shared domain refused to a second graph, every message carrying its run id, a stray
publisher of a foreign run named, ``nmloop record`` still attaching with ``--domain-id``."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import NMLOOP, ROOT, assert_bags_match, graph_env, next_domain_id, run_length
from neuromuscular_bringup.bag_io import open_bag, read_joint_states
from neuromuscular_bringup.progress import PlantProgress
from neuromuscular_bringup.summary import run_record
from neuromuscular_common import topics

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)


def _start(scenario: str, out: Path, *args: str, domain: int | None = None) -> subprocess.Popen:
    return subprocess.Popen([str(NMLOOP), "run", scenario, *args, "--out", str(out),
                             "--no-report", "--quiet"], cwd=ROOT, env=graph_env(domain),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _finish(proc: subprocess.Popen, timeout: float = 300.0) -> tuple[int, str]:
    try:
        _, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        pytest.fail(f"nmloop did not end within {timeout} s")
    return proc.returncode, err


def _run_record(out: Path) -> dict:
    return json.loads((out / "run.json").read_text())


def test_two_identical_runs_at_once_each_give_the_bag_of_the_run_made_alone(runs, tmp_path):
    alone = open_bag(runs.get("case1", "--case", "1") / "bag")
    outs = [tmp_path / "a", tmp_path / "b"]
    procs = [_start("forearm", out, "--case", "1") for out in outs]   # no ROS_DOMAIN_ID
    for proc in procs:
        code, err = _finish(proc)
        assert code == 0, err
    records = [_run_record(out) for out in outs]
    assert records[0]["domain_id"] != records[1]["domain_id"]
    assert records[0]["run_id"] != records[1]["run_id"]
    for out, record in zip(outs, records):
        bag = open_bag(out / "bag")
        assert_bags_match(bag, alone)
        assert run_record(bag) == record      # the bag says which run it is


def test_a_forearm_and_a_torso_run_at_once_each_give_their_run_made_alone(runs, tmp_path):
    forearm_alone = open_bag(runs.get("case1", "--case", "1") / "bag")
    torso_alone = open_bag(runs.get("torso-3d", scenario="torso-3d") / "bag")
    procs = {"forearm": _start("forearm", tmp_path / "f", "--case", "1"),
             "torso-3d": _start("torso-3d", tmp_path / "t")}
    for proc in procs.values():
        code, err = _finish(proc)
        assert code == 0, err
    assert_bags_match(open_bag(tmp_path / "f" / "bag"), forearm_alone)
    assert_bags_match(open_bag(tmp_path / "t" / "bag"), torso_alone)


def test_on_one_explicit_domain_the_second_run_is_refused_or_both_equal_alone(runs, tmp_path):
    alone = open_bag(runs.get("case1", "--case", "1") / "bag")
    domain = next_domain_id()
    outs = [tmp_path / "a", tmp_path / "b"]
    procs = [_start("forearm", out, "--case", "1", domain=domain) for out in outs]
    results = [_finish(proc) for proc in procs]
    assert any(code == 0 for code, _ in results), results
    for (code, err), out, other in zip(results, outs, reversed(outs)):
        if code == 0:
            assert _run_record(out)["domain_id"] == domain
            assert_bags_match(open_bag(out / "bag"), alone)
        else:   # refused at start-up: one line naming the domain and the run that holds it
            assert code == 2, err
            lines = err.strip().splitlines()
            assert len(lines) == 1, err
            assert f"ROS domain {domain} is in use by run {_run_record(other)['run_id']}" in lines[0]
            assert not (out / "bag").exists()


def test_a_stray_publisher_of_a_foreign_run_is_refused_by_name(tmp_path):
    import rclpy
    from std_msgs.msg import Float64MultiArray

    from neuromuscular_common.qos import lockstep_qos
    from neuromuscular_common.run_identity import set_array_run_id
    from neuromuscular_common.stamped_array import to_message

    domain = next_domain_id()
    out = tmp_path / "run"
    progress = PlantProgress(domain)
    proc = _start("forearm", out, "--case", "1", "--set", "arm_dynamics.duration=60",
                  domain=domain)
    context = rclpy.Context()
    try:
        reached = progress.wait_until(0.2, timeout_s=600, alive=lambda: proc.poll() is None)
        progress.close(settle_s=0.0)
        assert reached and proc.poll() is None, proc.communicate()
        rclpy.init(context=context, domain_id=domain)
        node = rclpy.create_node("stray_publisher", context=context)
        pub = node.create_publisher(Float64MultiArray, topics.CNS_COMMAND, lockstep_qos())
        msg = set_array_run_id(to_message(10**12, ["biceps", "triceps"], ["alpha_drive"],
                                          np.zeros((2, 1))), "someone-else-1-cafef00d")
        deadline = time.monotonic() + 120.0
        while proc.poll() is None and time.monotonic() < deadline:
            pub.publish(msg)
            time.sleep(0.05)
        code, err = _finish(proc, timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
        if context.ok():
            rclpy.shutdown(context=context)
    assert code == 1, err
    assert "/cns/command: received a message of another run (someone-else-1-cafef00d" in err, err
    assert "/stray_publisher" in err, err
    stamps = read_joint_states(open_bag(out / "bag"), topics.JOINT_STATES).stamps_ns
    assert len(stamps) > 0 and "partial bag" in err and "readable" in err


def test_nmloop_record_attached_with_the_domain_id_records_the_run(runs, tmp_path):
    domain = next_domain_id()
    until = 1.0
    rec_topics = [topics.JOINT_STATES, topics.MUSCLE_STATE]
    recorder = subprocess.Popen([str(NMLOOP), "record", "--domain-id", str(domain), "--out",
                                 str(tmp_path / "attached"), "--until", str(until),
                                 "--topics", *rec_topics], cwd=ROOT, env=graph_env(None),
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                start_new_session=True)
    try:
        run = _start("forearm", tmp_path / "run", "--case", "1", "--domain-id", str(domain))
        code, err = _finish(run)
        assert code == 0, err
        rec_code, rec_err = _finish(recorder, timeout=120)
    finally:
        if recorder.poll() is None:
            os.killpg(recorder.pid, signal.SIGKILL)   # nmloop record and its recorder
            recorder.communicate()
    assert rec_code == 0, rec_err
    attached, own = open_bag(tmp_path / "attached"), open_bag(tmp_path / "run" / "bag")
    step_s, _ = run_length("forearm", "1")
    n = int(round(until / step_s)) + 1
    for topic in rec_topics:
        assert [t for t, _ in attached.raw[topic]] == [t for t, _ in own.raw[topic]][:n], topic
    a, b = read_joint_states(attached, topics.JOINT_STATES), read_joint_states(own, topics.JOINT_STATES)
    np.testing.assert_array_equal(a.position, b.position[:n])
