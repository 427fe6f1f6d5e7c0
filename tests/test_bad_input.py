"""The bad-input matrix (docs/bad-input.md): each row one test, each asserting the exit code
(2 bad input, 1 a run that failed), that stderr names the file, topic, parameter or process,
and that it holds no traceback (with ``--debug`` it does: test_debug_shows_the_traceback).

Only the node processes (the player on its own, the two hangs) are marked ``graph``; every
other row fails before any process is started, which is part of what it checks.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import INSTALL, NMLOOP, ROOT, graph_env, next_domain_id, nmloop, run_length
from neuromuscular_bringup.bag_io import BagWriter
from neuromuscular_bringup.scenarios import RECORDER_LAG_STEPS
from neuromuscular_common import topics

GOLDEN = ROOT / "bags" / "golden" / "forearm_case4_300ms"
REF = topics.REFERENCE_JOINT_STATES
STEP_NS = 10_000_000


def _refused(r: subprocess.CompletedProcess, code: int, *names: str) -> None:
    """Exit ``code``, every one of ``names`` on stderr, no traceback; nothing is left running."""
    assert r.returncode == code, f"exit {r.returncode}\nstdout:\n{r.stdout}\nstderr:\n{r.stderr}"
    for name in names:
        assert name in r.stderr, f"{name!r} not in stderr:\n{r.stderr}"
    assert "Traceback" not in r.stderr, r.stderr


# ------------------------------------------------------------------------- bags to break

def _copy_golden(path: Path) -> Path:
    shutil.copytree(GOLDEN, path)
    return path


def _truncated(tmp: Path) -> Path:
    bag = _copy_golden(tmp / "truncated")
    data = (bag / "bag.mcap").read_bytes()
    (bag / "bag.mcap").write_bytes(data[:len(data) // 2])
    return bag


def _corrupted(tmp: Path) -> Path:
    bag = _copy_golden(tmp / "corrupted")
    size = (bag / "bag.mcap").stat().st_size
    (bag / "bag.mcap").write_bytes(np.random.default_rng(7).bytes(size))
    return bag


def _junk_without_metadata(tmp: Path) -> Path:
    bag = tmp / "junk"
    bag.mkdir()
    (bag / "bag.mcap").write_bytes(np.random.default_rng(8).bytes(4096))
    return bag


def _empty_dir(tmp: Path) -> Path:
    bag = tmp / "empty_dir"
    bag.mkdir()
    return bag


def _no_messages(tmp: Path) -> Path:
    bag = tmp / "no_messages"
    BagWriter(bag, {topics.JOINT_STATES: topics.JOINT_STATE_TYPE,
                    REF: topics.JOINT_STATE_TYPE}).close()
    return bag


BAD_BAGS = {"truncated": (_truncated, "corrupt or truncated"),
            "corrupted": (_corrupted, "corrupt or truncated"),
            "junk .mcap, no metadata": (_junk_without_metadata, "no metadata.yaml"),
            "empty directory": (_empty_dir, "no metadata.yaml"),
            "bag without messages": (_no_messages, "holds no message")}


def _joint_bag(path: Path, topic: str = REF, positions=(0.2,) * 10, stamps_ns=None,
               as_array: bool = False) -> Path:
    """A one-joint trajectory on ``topic`` (bag time always increasing, header stamps
    ``stamps_ns``); ``as_array``: the same values as a stamped Float64MultiArray."""
    from rclpy.serialization import serialize_message

    from neuromuscular_common.joint_state import to_joint_state
    from neuromuscular_common.stamped_array import to_message

    stamps_ns = stamps_ns or [k * STEP_NS for k in range(len(positions))]
    msgtype = topics.ARRAY_TYPE if as_array else topics.JOINT_STATE_TYPE
    with BagWriter(path, {topic: msgtype}) as w:
        for k, (stamp, q) in enumerate(zip(stamps_ns, positions)):
            msg = (to_message(stamp, ["elbow"], ["position"], [[q]]) if as_array
                   else to_joint_state(stamp, ["elbow"], [q], [0.0], [0.0]))
            w.write(topic, k * STEP_NS, serialize_message(msg))
    return path


def _report(bag: Path, tmp: Path) -> subprocess.CompletedProcess:
    return nmloop("report", str(bag), "--out", str(tmp / "figures"), check=False)


def _replay(bag: Path, tmp: Path) -> subprocess.CompletedProcess:
    return nmloop("replay", str(bag), "--scenario", "forearm", "--out", str(tmp / "run"),
                  "--no-report", check=False)


# ------------------------------------------------------- truncated, corrupted, empty bags

@pytest.mark.parametrize("kind", BAD_BAGS)
def test_report_of_a_bad_bag(tmp_path, kind):
    make, why = BAD_BAGS[kind]
    bag = make(tmp_path)
    _refused(_report(bag, tmp_path), 2, "nmloop report:", str(bag), why)
    assert not (tmp_path / "figures").exists()  # refused before the figure directory is made


@pytest.mark.parametrize("kind", BAD_BAGS)
def test_replay_of_a_bad_bag_starts_nothing(tmp_path, kind):
    make, why = BAD_BAGS[kind]
    bag = make(tmp_path)
    _refused(_replay(bag, tmp_path), 2, "nmloop replay:", str(bag), why)
    assert not (tmp_path / "run").exists()  # refused before the run directory or a process


@pytest.mark.parametrize("kind", ["truncated", "corrupted", "empty directory"])
def test_record_onto_an_existing_bad_bag_is_refused(tmp_path, kind):
    bag = BAD_BAGS[kind][0](tmp_path)
    before = sorted(p.name for p in bag.iterdir())
    _refused(nmloop("record", "--out", str(bag), "--until", "1", check=False), 2,
             "nmloop record:", str(bag), "exists")
    assert sorted(p.name for p in bag.iterdir()) == before  # untouched


@pytest.mark.graph
@pytest.mark.parametrize("kind", ["truncated", "corrupted", "bag without messages"])
def test_the_player_node_on_a_bad_bag_exits_2_naming_it(tmp_path, kind):
    make, why = BAD_BAGS[kind]
    bag = make(tmp_path)
    player = INSTALL / "neuromuscular_bringup" / "lib" / "neuromuscular_bringup" / "bag_player"
    r = subprocess.run([str(player), "--ros-args", "-p", f"bag:={bag}", "-p", "end_s:=1.0"],
                       capture_output=True, text=True, timeout=120,
                       env=graph_env(next_domain_id()), cwd=ROOT)
    _refused(r, 2, "[bag_player] parameter error: parameter 'bag'", str(bag), why)


# ------------------------------------------------- missing topic, wrong type, NaN and Inf

def test_report_of_a_bag_without_joint_states(tmp_path):
    bag = _joint_bag(tmp_path / "only_reference", topic=REF)
    _refused(_report(bag, tmp_path), 2, str(bag), topics.JOINT_STATES, "is not in the bag")


def test_replay_of_a_bag_without_the_reference(tmp_path):
    bag = _joint_bag(tmp_path / "only_states", topic=topics.JOINT_STATES)
    _refused(_replay(bag, tmp_path), 2, str(bag), REF, "is not in the bag")


def test_report_of_a_bag_whose_joint_states_have_the_wrong_type(tmp_path):
    bag = _joint_bag(tmp_path / "wrong_type", topic=topics.JOINT_STATES, as_array=True)
    _refused(_report(bag, tmp_path), 2, str(bag), topics.JOINT_STATES,
             "is std_msgs/msg/Float64MultiArray, not sensor_msgs/msg/JointState")


def test_replay_of_a_bag_whose_reference_has_the_wrong_type(tmp_path):
    bag = _joint_bag(tmp_path / "wrong_type", as_array=True)
    _refused(_replay(bag, tmp_path), 2, str(bag), REF,
             "is std_msgs/msg/Float64MultiArray, not sensor_msgs/msg/JointState")


@pytest.mark.parametrize("bad", [float("nan"), float("inf")], ids=["nan", "inf"])
def test_replay_of_a_reference_with_nan_or_inf_names_topic_and_first_stamp(tmp_path, bad):
    positions = [0.2] * 10
    positions[7] = positions[8] = bad
    bag = _joint_bag(tmp_path / "non_finite", positions=positions)
    _refused(_replay(bag, tmp_path), 2, str(bag), REF,
             "non-finite position at index 7 (t = 0.070000000 s)")


def test_report_of_a_bag_with_nan_warns_naming_topic_and_first_stamp(tmp_path):
    positions = [0.2] * 10
    positions[4] = float("nan")
    bag = _joint_bag(tmp_path / "non_finite", topic=topics.JOINT_STATES, positions=positions)
    r = _report(bag, tmp_path)
    _refused(r, 0, "nmloop report: warning:", str(bag), topics.JOINT_STATES,
             "non-finite position at index 4 (t = 0.040000000 s)")
    assert list((tmp_path / "figures").glob("*.png"))  # the run is still drawn


# ------------------------------------------------------- stamps going backwards or repeating

STAMP_CASES = {"backwards": ([0, 10, 20, 30, 25, 40], "goes backwards", "index 4",
                             "0.025000000 s after 0.030000000 s"),
               "repeating": ([0, 10, 20, 20, 30, 40], "repeats", "index 3",
                             "0.020000000 s after 0.020000000 s")}


@pytest.mark.parametrize("case", STAMP_CASES)
def test_replay_of_a_reference_whose_stamps_go_backwards_or_repeat(tmp_path, case):
    ms, *expected = STAMP_CASES[case]
    bag = _joint_bag(tmp_path / case, positions=[0.2] * len(ms),
                     stamps_ns=[t * 1_000_000 for t in ms])
    _refused(_replay(bag, tmp_path), 2, str(bag), REF, *expected)


@pytest.mark.parametrize("case", STAMP_CASES)
def test_report_of_a_bag_whose_stamps_go_backwards_or_repeat_warns(tmp_path, case):
    ms, *expected = STAMP_CASES[case]
    bag = _joint_bag(tmp_path / case, topic=topics.JOINT_STATES, positions=[0.2] * len(ms),
                     stamps_ns=[t * 1_000_000 for t in ms])
    _refused(_report(bag, tmp_path), 0, "nmloop report: warning:", str(bag),
             topics.JOINT_STATES, *expected)


# ------------------------------------------------------------- unknown names, wrong YAML

UNKNOWN_NAMES = {
    "scenario": (("run", "no-such-scenario"), ("unknown scenario 'no-such-scenario'", "forearm")),
    "body": (("analyze", "no-such-body"), ("unknown body 'no-such-body'", "forearm")),
    "case": (("run", "forearm", "--case", "9"), ("unknown case '9'",)),
    "parameter": (("run", "forearm", "--set", "spindle_reflex.conduction_dealy=0.05"),
                  ("spindle_reflex", "conduction_dealy")),
    "node": (("run", "forearm", "--set", "spindle.conduction_delay=0.05"),
             ("--set", "unknown node 'spindle'")),
    "muscle (inspect)": (("inspect", "arm26", "--muscle", "BICEPS", "--lmt", "0.3"),
                         ("arm26.yaml", "no muscle 'BICEPS'", "BIClong")),
    "muscle (parameter)": (("run", "arm-stretch-reflex", "--set",
                            "spindle_reflex.stretch_reflex_muscles=[bicep_lh, bicepz]"),
                           ("stretch_reflex_muscles", "unknown name(s) ['bicepz']")),
}


@pytest.mark.parametrize("what", UNKNOWN_NAMES)
def test_unknown_names(tmp_path, what):
    args, names = UNKNOWN_NAMES[what]
    if args[0] == "run":
        args = (*args, "--out", str(tmp_path / "run"))
    _refused(nmloop(*args, check=False), 2, f"nmloop {args[0]}:", *names)
    assert not (tmp_path / "run").exists()


SCENARIO = (ROOT / "tests" / "data" / "scenarios" / "two-joint-reach.yaml").read_text().replace(
    "../bodies/", str(ROOT / "tests" / "data" / "bodies") + "/")
_CASES = SCENARIO[SCENARIO.index("cases:"):]
BAD_YAML = {
    "step_size a string": (SCENARIO.replace("step_size: 0.001", "step_size: fast"),
                           ("'step_size' = 'fast' must be a number > 0",)),
    "cases a list": (SCENARIO.replace(_CASES, "cases: [1, 2]\n"),
                     ("'cases' must be a mapping, got list",)),
    "a case's set a list": (SCENARIO.replace(_CASES, "cases:\n  1: {set: [1]}\n"),
                            ("case 1: set must be a mapping, got list",)),
    "parameters of a node a list": (SCENARIO.replace("  cns_controller:\n", "  cns_controller: [1]\n  x:\n"),
                                    ("parameters: cns_controller must be a mapping",)),
    "not a mapping": ("- plant\n- cns\n", ("a scenario file is a mapping",)),
    "not YAML": ("roles: [plant\n", ("cannot read",)),
}


@pytest.mark.parametrize("what", BAD_YAML)
def test_wrong_yaml_in_a_scenario_file_names_file_and_key(tmp_path, what):
    text, names = BAD_YAML[what]
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(text)
    r = nmloop("run", str(scenario), "--out", str(tmp_path / "run"), check=False)
    _refused(r, 2, "nmloop run:", str(scenario), *names)


def test_a_body_file_that_is_not_a_mapping(tmp_path):
    body = tmp_path / "body.yaml"
    body.write_text("[shoulder, elbow]\n")
    _refused(nmloop("inspect", str(body), check=False), 2, "nmloop inspect:", str(body),
             "must be a mapping, got list")


@pytest.mark.parametrize("override,names", [
    ("arm_dynamics.step_size=abc", ("arm_dynamics.step_size = 'abc' must be a number",)),
    ("arm_dynamics.inertia=0.2", ("'inertia' = 0.2 must be a list of numbers",)),
], ids=["string for a number", "number for a list"])
def test_a_set_value_of_the_wrong_type(tmp_path, override, names):
    r = nmloop("run", "forearm", "--set", override, "--out", str(tmp_path / "run"), check=False)
    _refused(r, 2, "nmloop run:", *names)


# --------------------------------------------------------------------------- output dirs

def test_an_existing_output_dir_is_refused_without_overwrite(tmp_path):
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "keep.txt").write_text("mine")
    r = nmloop("run", "forearm", "--out", str(tmp_path / "run"), check=False)
    _refused(r, 2, "nmloop run:", str(tmp_path / "run"), "exists", "--overwrite")
    assert (tmp_path / "run" / "keep.txt").read_text() == "mine"


@pytest.mark.parametrize("command", ["run", "report", "record"])
def test_an_unwritable_output_dir_is_refused_before_anything_starts(tmp_path, command):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    out = blocker / "out"
    args = {"run": ("run", "forearm", "--out", str(out)),
            "report": ("report", str(GOLDEN), "--out", str(out)),
            "record": ("record", "--out", str(out / "bag"))}[command]
    _refused(nmloop(*args, check=False), 2, f"nmloop {command}:", str(out if command != "record"
                                                                     else blocker))
    assert blocker.read_text() == "not a directory"


def test_a_read_only_output_dir_is_refused(tmp_path, monkeypatch, capsys):
    """A directory mode 0500. Root writes there anyway (as CI may run), so for root the
    refusal the kernel would give a user is injected at the probe write (EACCES)."""
    import errno
    import tempfile

    from neuromuscular_bringup.cli import main

    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    if os.geteuid() == 0:
        real = tempfile.TemporaryFile

        def refuse_under_ro(*args, dir=None, **kwargs):
            if dir is not None and Path(dir).is_relative_to(ro):
                raise PermissionError(errno.EACCES, "Permission denied", str(dir))
            return real(*args, dir=dir, **kwargs)

        monkeypatch.setattr(tempfile, "TemporaryFile", refuse_under_ro)
    try:
        code = main(["run", "forearm", "--out", str(ro / "run")])
    finally:
        ro.chmod(0o700)
    err = capsys.readouterr().err
    assert code == 2, err
    assert "nmloop run:" in err and str(ro / "run") in err and "not writable" in err, err
    assert "Traceback" not in err


# -------------------------------------------------------------------------------- --debug

def test_debug_shows_the_traceback(tmp_path):
    bag = _truncated(tmp_path)
    r = nmloop("--debug", "report", str(bag), check=False)
    assert r.returncode == 2 and "Traceback" in r.stderr and "BagError" in r.stderr
    assert r.stderr.rstrip().splitlines()[-1].startswith(f"nmloop report: {bag}")
    r = nmloop("report", str(bag), "--debug", check=False)  # after the subcommand too
    assert r.returncode == 2 and "Traceback" in r.stderr


# ------------------------------------------------------------ a node that hangs: start-up

TORSO = "torso-lyapunov"  # the smallest graph: plant + CNS (+ recorder)


@pytest.mark.graph
def test_a_node_that_hangs_at_start_up_is_named_by_the_start_up_timeout(tmp_path):
    # A test hook makes cns_controller's process hang before it creates its node, so it never
    # becomes ready however long the wait; the 5 s start-up timeout cannot race it.
    env = {**graph_env(next_domain_id()), "NMLOOP_TEST_HANG_AT_START": "cns_controller"}
    r = subprocess.run([str(NMLOOP), "run", TORSO, "--startup-timeout", "5", "--out",
                        str(tmp_path / "run"), "--no-report", "--quiet"], capture_output=True,
                       text=True, timeout=180, env=env, cwd=ROOT)
    _refused(r, 1, "nmloop run:", "graph not ready after 5.0 s",
             "no publisher yet from: cns_controller", "reported by arm_dynamics")


# --------------------------------------------------------------- a node that hangs mid-run

@pytest.mark.graph
def test_a_node_that_hangs_mid_run_is_named_by_the_lockstep_timeout(tmp_path):
    from neuromuscular_bringup.progress import PlantProgress

    out = tmp_path / "run"
    domain = next_domain_id()
    progress = PlantProgress(domain)
    proc = subprocess.Popen([str(NMLOOP), "run", TORSO, "--lockstep-timeout", "2", "--out",
                             str(out), "--no-report", "--quiet"], cwd=ROOT,
                            env=graph_env(domain), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    # under way = past the recorder's allowed lag: the plant got there only if the recorder
    # reported progress, i.e. it had matched every publisher, the CNS's too (a recorder that
    # had not yet matched the CNS when it was stopped waited on it as a start-up failure)
    step, _ = run_length(TORSO)
    under_way_s = (RECORDER_LAG_STEPS + 50) * step
    try:
        # (no time limit that could race start-up: until it ends)
        reached = progress.wait_until(under_way_s, timeout_s=600, alive=lambda: proc.poll() is None)
        progress.close(settle_s=0.0)
        assert reached and proc.poll() is None, proc.communicate()
        pids = json.loads((out / "processes.json").read_text())
        os.kill(pids["cns_controller"], signal.SIGSTOP)  # alive, but its output stops
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    r = subprocess.CompletedProcess(proc.args, proc.returncode, "", err)
    _refused(r, 1, "nmloop run:", "lock-step timeout", "no answer within 2.0 s from "
             "cns_controller (no /cns/joint_torques", "partial bag")


# ----------------------------------------------------------------- the matrix stays listed

#: the other test files whose tests the matrix lists (the sections that say so)
ELSEWHERE = ("tests/test_graph_failures.py", "tests/test_run_isolation.py",
             "ros2_ws/src/neuromuscular_bringup/test/test_isolation.py",
             "ros2_ws/src/neuromuscular_common/test/test_run_identity.py",
             "ros2_ws/src/neuromuscular_bringup/test/test_model_import.py")


def test_docs_list_every_row_of_this_file_and_only_those():
    import re

    doc = (ROOT / "docs" / "bad-input.md").read_text()
    listed = set(re.findall(r"`(test_\w+)", doc))
    here = {name for name in globals() if name.startswith("test_")} - {
        "test_docs_list_every_row_of_this_file_and_only_those"}
    elsewhere = {name for path in ELSEWHERE
                 for name in re.findall(r"^def (test_\w+)", (ROOT / path).read_text(), re.M)}
    assert here <= listed, f"only here: {here - listed}"
    assert listed <= here | elsewhere, f"only in docs: {listed - here - elsewhere}"
