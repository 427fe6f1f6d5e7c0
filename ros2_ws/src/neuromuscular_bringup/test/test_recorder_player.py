"""bag_recorder and bag_player as subprocesses on a private DDS domain, driven from here."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np
import pytest
import yaml

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from neuromuscular_bringup import bag_io
from neuromuscular_bringup.bag_io import BagWriter
from neuromuscular_bringup.isolation import reserve_domain
from neuromuscular_bringup.resample import interpolate
from neuromuscular_common import topics as T
from neuromuscular_common.joint_state import from_joint_state, set_time, to_joint_state
from neuromuscular_common.qos import lockstep_qos
from neuromuscular_common.stamped_array import from_message, to_message

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)

SRC = Path(__file__).resolve().parents[2]
#: a domain of this module's own, held while it runs (never one a graph run chose)
_LEASE = reserve_domain(environment=False)
DOMAIN = _LEASE.domain_id
STEP_NS = 1_000_000
JOINTS = ("shoulder", "elbow")
MUSCLES, FIELDS = ("biceps", "triceps", "brachialis"), ("force", "activation")


def ros_env() -> dict[str, str]:
    paths = [str(p) for p in sorted(SRC.iterdir()) if (p / "package.xml").exists()]
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=str(DOMAIN),
               PYTHONUNBUFFERED="1")
    env["PYTHONPATH"] = os.pathsep.join(paths + [env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


class Procs:
    """Starts node subprocesses (own session each) and kills their process groups at the end."""

    def __init__(self, tmp_path: Path) -> None:
        self.tmp_path = tmp_path
        self.started: list[subprocess.Popen] = []

    def start(self, module: str, params: dict[str, Any]) -> subprocess.Popen:
        params_file = self.tmp_path / f"{module.rsplit('.', 1)[-1]}_{len(self.started)}.yaml"
        params_file.write_text(yaml.safe_dump({"/**": {"ros__parameters": params}}))
        proc = subprocess.Popen([sys.executable, "-m", module, "--ros-args", "--params-file",
                                 str(params_file)], env=ros_env(), start_new_session=True,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.started.append(proc)
        return proc

    def kill_all(self) -> None:
        for proc in self.started:
            if proc.poll() is None:
                try:
                    os.killpg(proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            try:
                proc.communicate(timeout=10)
            except (subprocess.TimeoutExpired, ValueError):
                pass


@pytest.fixture
def procs(tmp_path: Path) -> Iterator[Procs]:
    p = Procs(tmp_path)
    try:
        yield p
    finally:
        p.kill_all()


class Peer:
    """This test's own rclpy node on the private domain."""

    def __init__(self) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=DOMAIN)
        self.node = Node("test_peer", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, done: Callable[[], bool], timeout: float, what: Any,
                   proc: subprocess.Popen | None = None) -> None:
        """Spin until ``done()``; fail (with ``what``, called if callable) on timeout or
        when ``proc`` exits first."""
        deadline = time.monotonic() + timeout
        while not done():
            if proc is not None and proc.poll() is not None:
                out, err = proc.communicate()
                pytest.fail(f"node exited ({proc.returncode}) while waiting for "
                            f"{what() if callable(what) else what}:\n{out}{err}")
            if time.monotonic() > deadline:
                pytest.fail(f"timed out after {timeout} s waiting for "
                            f"{what() if callable(what) else what}")
            self.executor.spin_once(timeout_sec=0.02)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture
def peer() -> Iterator[Peer]:
    p = Peer()
    try:
        yield p
    finally:
        p.close()


def wait_exit(proc: subprocess.Popen, timeout: float = 20.0) -> tuple[int, str, str]:
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        pytest.fail(f"node did not exit within {timeout} s")
    return proc.returncode, out, err


def joint_values(k: int) -> np.ndarray:
    """(3, n_joints) position, velocity, effort of step k."""
    return np.array([[0.01 * k, -0.02 * k], [1.0 + k, 2.0], [0.5, -0.25 * k]])


def muscle_values(k: int) -> np.ndarray:
    return np.arange(6.0).reshape(3, 2) * k + 0.125


RECORDED = {T.JOINT_STATES: T.JOINT_STATE_TYPE, T.MUSCLE_STATE: T.ARRAY_TYPE, T.CLOCK: T.CLOCK_TYPE}


def start_recorder(procs: Procs, peer: Peer, output: Path, **params: Any):
    proc = procs.start("neuromuscular_bringup.recorder_node", {
        "output": str(output), "topics": [f"{t}|{m}" for t, m in RECORDED.items()], **params})
    pubs = {T.JOINT_STATES: peer.node.create_publisher(JointState, T.JOINT_STATES, lockstep_qos()),
            T.MUSCLE_STATE: peer.node.create_publisher(Float64MultiArray, T.MUSCLE_STATE,
                                                        lockstep_qos()),
            T.CLOCK: peer.node.create_publisher(Clock, T.CLOCK, lockstep_qos())}
    progress: list[int] = []
    peer.node.create_subscription(Float64MultiArray, T.RECORDER_PROGRESS,
                                  lambda m: progress.append(from_message(m).stamp_ns),
                                  lockstep_qos())
    peer.spin_until(lambda: all(p.get_subscription_count() >= 1 for p in pubs.values()), 20.0,
                    "the recorder's subscriptions", proc)
    return proc, pubs, progress


def publish_step(pubs: dict, k: int) -> None:
    t = k * STEP_NS
    clock = Clock()
    set_time(clock.clock, t)
    pubs[T.CLOCK].publish(clock)
    pubs[T.JOINT_STATES].publish(to_joint_state(t, JOINTS, *joint_values(k)))
    pubs[T.MUSCLE_STATE].publish(to_message(t, MUSCLES, FIELDS, muscle_values(k)))


def test_recorder_records_until_s_and_exits(procs: Procs, peer: Peer, tmp_path: Path) -> None:
    output = tmp_path / "out_bag"
    proc, pubs, progress = start_recorder(procs, peer, output, until_s=0.05, progress_every=10)
    for k in range(51):  # t = 0 .. 50 ms
        publish_step(pubs, k)
    peer.spin_until(lambda: proc.poll() is not None or 50 * STEP_NS in progress, 20.0,
                    "the recorder to finish")
    code, out, err = wait_exit(proc)
    assert code == 0, err
    assert "wrote 153 messages" in out

    stamps = np.arange(51) * STEP_NS
    assert bag_io.topics(output) == {t: (m, 51) for t, m in RECORDED.items()}
    bag = bag_io.open_bag(output)
    for topic in RECORDED:  # bag time = sim time
        assert [t for t, _ in bag.raw[topic]] == stamps.tolist()
    joints = bag_io.read_joint_states(bag, T.JOINT_STATES)
    assert joints.names == JOINTS
    np.testing.assert_array_equal(joints.stamps_ns, stamps)
    expected = np.array([joint_values(k) for k in range(51)])
    np.testing.assert_array_equal(joints.position, expected[:, 0])
    np.testing.assert_array_equal(joints.velocity, expected[:, 1])
    np.testing.assert_array_equal(joints.effort, expected[:, 2])
    arrays = bag_io.read_arrays(bag, T.MUSCLE_STATE)
    assert (arrays.entities, arrays.fields) == (MUSCLES, FIELDS)
    np.testing.assert_array_equal(arrays.values, [muscle_values(k) for k in range(51)])
    # progress: the first step, then every 10 steps, up to the end
    peer.spin_until(lambda: 50 * STEP_NS in progress, 5.0, "the final progress message")
    assert progress == [k * 10 * STEP_NS for k in range(6)]


def test_recorder_sigint_leaves_readable_partial_bag(procs: Procs, peer: Peer,
                                                     tmp_path: Path) -> None:
    output = tmp_path / "partial_bag"
    proc, pubs, progress = start_recorder(procs, peer, output, storage="sqlite3",
                                          progress_every=1)
    for k in range(20):
        publish_step(pubs, k)
    peer.spin_until(lambda: 19 * STEP_NS in progress, 20.0, "progress to reach 19 ms", proc)
    assert progress == sorted(progress) and progress[0] == 0
    os.killpg(proc.pid, signal.SIGINT)
    code, out, err = wait_exit(proc)
    assert code == 130, err
    assert "wrote 60 messages" in out
    assert bag_io.topics(output) == {t: (m, 20) for t, m in RECORDED.items()}
    assert bag_io.read_joint_states(output, T.JOINT_STATES).stamps_ns[-1] == 19 * STEP_NS


def test_recorder_refuses_existing_output(procs: Procs, tmp_path: Path) -> None:
    (tmp_path / "exists").mkdir()
    code, _, err = wait_exit(procs.start("neuromuscular_bringup.recorder_node",
                                         {"output": str(tmp_path / "exists")}))
    assert code == 2 and str(tmp_path / "exists") in err and "not overwriting" in err


PLAYED = ("/reference/joint_states", "/vicon/joint_states")
SAMPLE_MS = np.array([5, 10, 20])


def write_reference_bag(path: Path, position_at_1: float = 0.4) -> None:
    with BagWriter(path, {t: T.JOINT_STATE_TYPE for t in PLAYED}) as writer:
        for i, ms in enumerate(SAMPLE_MS):
            t = int(ms) * STEP_NS
            for j, topic in enumerate(PLAYED):
                pos = [position_at_1 if i == 1 else 0.1 * i, j + 0.0]
                msg = to_joint_state(t, JOINTS, pos, [i * 2.0, -1.0], [0.0, 3.0 * i])
                writer.write(topic, t, serialize_message(msg))


def test_player_interpolates_on_clock_ticks(procs: Procs, peer: Peer, tmp_path: Path) -> None:
    bag = tmp_path / "reference"
    write_reference_bag(bag)
    proc = procs.start("neuromuscular_bringup.player_node",
                       {"bag": str(bag), "topics": list(PLAYED), "end_s": 0.025})
    received: dict[str, list[Any]] = {t: [] for t in PLAYED}
    for topic in PLAYED:
        peer.node.create_subscription(JointState, topic,
                                      lambda m, t=topic: received[t].append(from_joint_state(m)),
                                      lockstep_qos())
    clock = peer.node.create_publisher(Clock, T.CLOCK, lockstep_qos())
    peer.spin_until(lambda: clock.get_subscription_count() >= 1
                    and all(peer.node.count_publishers(t) >= 1 for t in PLAYED), 20.0,
                    "the player", proc)
    ticks = list(range(0, 26))
    for ms in ticks[:11] + [10] + ticks[11:]:  # a repeated tick is ignored
        msg = Clock()
        set_time(msg.clock, ms * STEP_NS)
        clock.publish(msg)
    peer.spin_until(lambda: all(len(r) >= len(ticks) for r in received.values()), 20.0,
                    lambda: f"{len(ticks)} interpolated joint states per topic, got "
                            f"{ {t: len(r) for t, r in received.items()} } (player exit code "
                            f"{proc.poll()})")
    code, _, err = wait_exit(proc)
    assert code == 0, err

    source = bag_io.read_joint_states(bag, PLAYED[0])
    values = np.stack([source.position, source.velocity, source.effort], axis=1)
    for j, topic in enumerate(PLAYED):
        got = received[topic]
        assert [s.stamp_ns for s in got] == [ms * STEP_NS for ms in ticks]
        assert all(s.names == JOINTS for s in got)
        for s in got:
            want = interpolate(source.stamps_ns, values, s.stamp_ns)
            want[0, 1] = j  # the second topic's elbow position
            np.testing.assert_allclose([s.position, s.velocity, s.effort], want, rtol=0,
                                       atol=1e-12)
    by_ms = {s.stamp_ns // STEP_NS: s for s in received[PLAYED[0]]}
    assert by_ms[0].position[0] == 0.0 and by_ms[25].position[0] == pytest.approx(0.2)  # held
    assert by_ms[10].position[0] == 0.4                                                 # exact
    assert by_ms[15].position[0] == pytest.approx(0.3)                                  # linear
    assert by_ms[7].velocity[0] == pytest.approx(0.8)


def test_player_rejects_bad_bags(procs: Procs, tmp_path: Path) -> None:
    write_reference_bag(tmp_path / "nan_bag", position_at_1=float("nan"))
    code, _, err = wait_exit(procs.start("neuromuscular_bringup.player_node",
                                         {"bag": str(tmp_path / "nan_bag")}))
    assert code == 2, err
    assert str(tmp_path / "nan_bag") in err and "/reference/joint_states" in err
    assert "index 1" in err

    write_reference_bag(tmp_path / "ok_bag")
    code, _, err = wait_exit(procs.start("neuromuscular_bringup.player_node",
                                         {"bag": str(tmp_path / "ok_bag"),
                                          "topics": ["/missing/joint_states"]}))
    assert code == 2, err
    assert "/missing/joint_states" in err and "/vicon/joint_states" in err
