"""Bad input and failing nodes: clear errors naming the culprit, nothing hangs, nothing lost."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import NMLOOP, ROOT, graph_env, next_domain_id, nmloop, run_length
from neuromuscular_bringup.bag_io import open_bag, read_joint_states
from neuromuscular_bringup.progress import PlantProgress
from neuromuscular_common import topics

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)


#: the runs here are stopped (a signal, a kill) once they pass 0.3-0.5 s of sim time: 60 s
#: rather than the case's 2 s, so that on a busy machine the run cannot end on its own
#: between the progress message and the signal
RUN_S = "arm_dynamics.duration=60"


def _start(out: Path, *extra: str) -> subprocess.Popen:
    """Start ``nmloop run forearm --case 1`` (:data:`RUN_S` long) in its own domain, listening
    to its progress."""
    domain = next_domain_id()
    progress = PlantProgress(domain)
    # SIGINT as a terminal's foreground job has it: a test session started in the background
    # by a non-interactive shell inherits it ignored (POSIX), and so would nmloop
    proc = subprocess.Popen([str(NMLOOP), "run", "forearm", "--case", "1", "--out", str(out),
                             "--no-report", "--quiet", "--set", RUN_S, *extra], cwd=ROOT,
                            env=graph_env(domain), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    proc.progress = progress
    return proc


def _wait_for_sim_time(out: Path, t: float, proc: subprocess.Popen, timeout: float = 60.0) -> dict:
    """Wait until the plant reports sim time t on /plant/progress; return name → pid."""
    reached = proc.progress.wait_until(t, timeout, alive=lambda: proc.poll() is None)
    proc.progress.close(settle_s=0.0)
    assert proc.poll() is None, proc.communicate()
    if not reached:
        pytest.fail(f"the run did not reach t = {t} s within {timeout} s")
    return json.loads((out / "processes.json").read_text())


def _finish(proc: subprocess.Popen, timeout: float) -> tuple[int, str, float]:
    start = time.monotonic()
    try:
        _, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"nmloop did not stop within {timeout} s")
    return proc.returncode, err, time.monotonic() - start


def _steps_of(sim_s: float) -> int:
    """The number of exchange steps of forearm case 1 in sim_s seconds."""
    return round(sim_s / run_length("forearm", "1")[0])


def _partial_steps(bag: Path) -> np.ndarray:
    stamps = read_joint_states(open_bag(bag), topics.JOINT_STATES).stamps_ns
    step_s, _ = run_length("forearm", "1")
    np.testing.assert_array_equal(stamps, np.arange(len(stamps)) * int(round(step_s * 1e9)))  # no gap
    return stamps


def test_a_node_killed_mid_run_stops_the_graph_naming_it_and_the_partial_bag_is_readable(tmp_path):
    out = tmp_path / "killed"
    proc = _start(out)
    pids = _wait_for_sim_time(out, 0.5, proc)
    os.kill(pids["spindle_reflex"], signal.SIGKILL)
    code, err, _took = _finish(proc, timeout=30)
    assert code != 0, err
    # stopped by the death itself, not by a stall timeout (how fast, in wall seconds, is a
    # benchmark: benchmarks/stop_after_kill.py; no timed assertion on a busy machine)
    assert "lock-step timeout" not in err and "not ready" not in err, err
    assert "spindle_reflex" in err and "SIGKILL" in err
    stamps = _partial_steps(out / "bag")
    step_s, steps = run_length("forearm", "1")
    assert round(0.5 / step_s) <= len(stamps) < 30 * steps   # killed at sim time >= 0.5 s of 60 s
    for name, pid in pids.items():  # every process of the graph is gone
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)


def test_a_silent_node_is_named_by_the_lockstep_timeout(tmp_path):
    out = tmp_path / "silent"
    proc = _start(out, "--lockstep-timeout", "2")
    pids = _wait_for_sim_time(out, 0.3, proc)
    os.kill(pids["cns_controller"], signal.SIGSTOP)  # alive but not answering
    code, err, took = _finish(proc, timeout=40)
    assert code == 1
    assert "lock-step timeout" in err and "cns_controller (no /cns/command" in err
    assert len(_partial_steps(out / "bag")) > _steps_of(0.3)


def test_unknown_parameter_and_absurd_values_are_refused_before_anything_starts(tmp_path):
    r = nmloop("run", "forearm", "--set", "spindle_reflex.conduction_dealy=0.05",
               "--out", str(tmp_path / "a"), check=False)
    assert r.returncode == 2 and "conduction_dealy" in r.stderr and "spindle_reflex" in r.stderr
    r = nmloop("run", "forearm", "--set", "spindle_reflex.conduction_delay=3.0",
               "--out", str(tmp_path / "b"), check=False)
    assert r.returncode == 2 and "not shorter than the run" in r.stderr
    r = nmloop("run", "forearm", "--set", "arm_dynamics.inertia=[-1]",
               "--out", str(tmp_path / "c"), check=False)
    assert r.returncode == 2 and "'inertia' = [-1.0] must be > 0" in r.stderr
    r = nmloop("run", "forearm", "--set", "arm_dynamics.inertia=0.2",
               "--out", str(tmp_path / "e"), check=False)
    assert r.returncode == 2 and "'inertia' = 0.2 must be a list of numbers" in r.stderr
    r = nmloop("run", "forearm", "--case", "9", "--out", str(tmp_path / "d"), check=False)
    assert r.returncode == 2 and "unknown case '9'" in r.stderr
    assert not (tmp_path / "a" / "bag").exists()


def test_an_existing_run_directory_is_not_overwritten_silently(tmp_path):
    (tmp_path / "run").mkdir()
    r = nmloop("run", "forearm", "--out", str(tmp_path / "run"), check=False)
    assert r.returncode == 2 and "--overwrite" in r.stderr


def test_replaying_a_corrupt_bag_or_one_without_the_reference_names_the_file_and_topic(tmp_path, runs):
    corrupt = tmp_path / "corrupt"
    corrupt.mkdir()
    (corrupt / "metadata.yaml").write_text("rosbag2_bagfile_information: [unclosed\n")
    r = nmloop("replay", str(corrupt), "--scenario", "forearm", "--out", str(tmp_path / "r1"), "--no-report", check=False)
    assert r.returncode != 0 and str(corrupt) in r.stderr
    # a bag of the graph without /reference/joint_states
    from neuromuscular_bringup.bag_io import BagWriter
    source = open_bag(runs.get("case1", "--case", "1") / "bag")
    partial = tmp_path / "no_reference"
    with BagWriter(partial, {topics.JOINT_STATES: topics.JOINT_STATE_TYPE}) as w:
        for stamp, data in source.raw[topics.JOINT_STATES]:
            w.write(topics.JOINT_STATES, stamp, data)
    r = nmloop("replay", str(partial), "--scenario", "forearm", "--out", str(tmp_path / "r2"), "--no-report", check=False)
    assert r.returncode == 2  # refused before the player (or any node) starts
    assert str(partial) in r.stderr and topics.REFERENCE_JOINT_STATES in r.stderr
    assert not (tmp_path / "r2").exists()


def test_nan_in_a_reference_bag_is_reported_with_its_index(tmp_path):
    from neuromuscular_bringup.bag_io import BagWriter
    from neuromuscular_common.joint_state import to_joint_state
    from rclpy.serialization import serialize_message

    bag = tmp_path / "nan_reference"
    with BagWriter(bag, {topics.REFERENCE_JOINT_STATES: topics.JOINT_STATE_TYPE}) as w:
        for k in range(10):
            value = float("nan") if k == 7 else 0.2
            msg = to_joint_state(k * 10_000_000, ["elbow"], [value], [0.0], [0.0])
            w.write(topics.REFERENCE_JOINT_STATES, k * 10_000_000, serialize_message(msg))
    r = nmloop("replay", str(bag), "--scenario", "forearm", "--out", str(tmp_path / "r"), "--no-report", check=False)
    assert r.returncode != 0
    assert str(bag) in r.stderr and "7" in r.stderr


def test_ctrl_c_stops_the_graph_cleanly_and_keeps_the_bag(tmp_path):
    out = tmp_path / "interrupted"
    proc = _start(out)
    pids = _wait_for_sim_time(out, 0.3, proc)
    os.kill(proc.pid, signal.SIGINT)  # what Ctrl-C in the terminal sends to nmloop
    code, err, _took = _finish(proc, timeout=30)
    assert code == 130 and "interrupted" in err
    assert len(_partial_steps(out / "bag")) > _steps_of(0.3)
    for pid in pids.values():
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)


def test_killing_nmloop_itself_ends_every_node_and_the_bag_recovers(tmp_path):
    """``kill -9`` on nmloop (no chance to stop its children): every node gets SIGTERM from
    the kernel (PR_SET_PDEATHSIG), so none outlives the graph, and the recorder closes or
    leaves a bag that reads or recovers."""
    from neuromuscular_bringup.bag_recovery import recover

    out = tmp_path / "orphans"
    proc = _start(out)
    pids = _wait_for_sim_time(out, 0.3, proc)
    os.kill(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=30)
    alive = dict(pids)
    deadline = time.monotonic() + 60.0  # a bound so a regression fails instead of hanging
    while alive and time.monotonic() < deadline:
        for name, pid in list(alive.items()):
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                del alive[name]
        time.sleep(0.2)
    for pid in alive.values():  # clean up before failing
        os.kill(pid, signal.SIGKILL)
    assert not alive, f"nodes outlived nmloop: {sorted(alive)}"
    bag = out / "bag"
    try:
        stamps = read_joint_states(open_bag(bag), topics.JOINT_STATES).stamps_ns
    except Exception:  # the recorder died mid-write: what recovery is for
        recovered = recover(bag, None)
        stamps = read_joint_states(open_bag(recovered.output), topics.JOINT_STATES).stamps_ns
    assert len(stamps) >= _steps_of(0.3)


# ------------------------------------------- every wait of the supervisor is bounded (issue 16)

def _run_hooked(tmp_path: Path, hook: str, node: str, *extra: str) -> tuple[int, str, Path]:
    """``nmloop run forearm --case 1`` over 0.5 s with a test hook of node_runtime
    (NMLOOP_TEST_HANG_AT_START / _AT_EXIT) set for ``node``; (exit code, stderr, out)."""
    out = tmp_path / "run"
    env = {**graph_env(None), hook: node}
    r = subprocess.run([str(NMLOOP), "run", "forearm", "--case", "1", "--set",
                        "arm_dynamics.duration=0.5", "--out", str(out), "--no-report", "--quiet",
                        *extra], capture_output=True, text=True, timeout=300, env=env, cwd=ROOT)
    pids = json.loads((out / "processes.json").read_text()) if (out / "processes.json").exists() else {}
    for pid in pids.values():       # nothing of the graph outlives nmloop
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
    return r.returncode, r.stderr, out


def test_a_plant_that_hangs_before_its_first_step_is_named_and_stopped(tmp_path):
    # the plant hangs before its timers start, so it cannot name anyone: nmloop names it
    code, err, _ = _run_hooked(tmp_path, "NMLOOP_TEST_HANG_AT_START", "arm_dynamics",
                               "--startup-timeout", "2")
    assert code == 1, err
    assert "arm_dynamics (pid" in err and "did not start the run within 14 s" in err, err


def test_a_plant_that_does_not_exit_after_its_last_step_is_killed_and_the_bag_kept(tmp_path):
    code, err, out = _run_hooked(tmp_path, "NMLOOP_TEST_HANG_AT_EXIT", "arm_dynamics",
                                 "--exit-timeout", "3")
    assert code == 1, err
    assert "arm_dynamics (pid" in err and "logged 'run complete' but did not exit within 3 s" in err
    assert "SIGKILL" in err and "kept and readable" in err, err
    assert len(_partial_steps(out / "bag")) == _steps_of(0.5) + 1     # every step is there


def test_a_recorder_that_does_not_exit_after_closing_its_bag_is_killed_and_the_bag_kept(tmp_path):
    # 10 s: the same bound first lets the plant exit normally, which a busy machine can slow
    code, err, out = _run_hooked(tmp_path, "NMLOOP_TEST_HANG_AT_EXIT", "bag_recorder",
                                 "--exit-timeout", "10")
    assert code == 1, err
    assert "bag_recorder (pid" in err and "closed the bag but did not exit within 10 s" in err, err
    assert len(_partial_steps(out / "bag")) == _steps_of(0.5) + 1
