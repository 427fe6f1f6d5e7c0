"""Every node runs on its own from its installed executable, with its package's YAML.

This is what ``ros2 run <pkg> <node> --ros-args --params-file <pkg>/config/forearm.yaml``
runs on a full ROS 2 install; the test plays the rest of the graph from this process.
"""
from __future__ import annotations

import os
import signal
import subprocess
import time

import numpy as np
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from conftest import INSTALL, ROOT, graph_env, next_domain_id
from neuromuscular_common import topics
from neuromuscular_common.joint_state import from_joint_state, to_joint_state
from neuromuscular_common.qos import lockstep_qos
from neuromuscular_common.stamped_array import from_message, to_message

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)


class Harness:
    """One node process plus a test node in the same (private) domain."""

    def __init__(self, package: str, executable: str, *ros_args: str) -> None:
        self.domain = next_domain_id()
        exe = INSTALL / package / "lib" / package / executable
        config = ROOT / "ros2_ws" / "src" / package / "config" / "forearm.yaml"
        self.proc = subprocess.Popen([str(exe), "--ros-args", "--params-file", str(config),
                                      *ros_args], env=graph_env(self.domain),
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     start_new_session=True, text=True)
        self.context = Context()
        rclpy.init(context=self.context, domain_id=self.domain)
        self.node = rclpy.create_node("test_harness", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.received: dict[str, list] = {}

    def publisher(self, msg_type, topic):
        return self.node.create_publisher(msg_type, topic, lockstep_qos())

    def listen(self, msg_type, topic):
        self.received[topic] = []
        self.node.create_subscription(msg_type, topic, self.received[topic].append, lockstep_qos())

    def wait_matched(self, publishers, timeout=20.0):
        self.spin_until(lambda: all(p.get_subscription_count() > 0 for p in publishers), timeout)

    def spin_until(self, condition, timeout=20.0):
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                out = self.proc.stdout.read() if self.proc.poll() is not None else ""
                pytest.fail(f"timed out; node exit {self.proc.poll()}: {out}")
            self.executor.spin_once(timeout_sec=0.05)

    def close(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture
def harness(request):
    created = []

    def make(*args):
        h = Harness(*args)
        created.append(h)
        return h

    yield make
    for h in created:
        h.close()


def test_plant_runs_alone_and_falls_under_gravity_without_muscles(harness):
    h = harness("arm_dynamics", "arm_dynamics_node", "-p", "duration:=0.2",
                "-p", "initial_position:=[0.1]", "-p", "expected_subscribers:=1")
    h.listen(JointState, topics.JOINT_STATES)
    h.spin_until(lambda: len(h.received[topics.JOINT_STATES]) == 201)
    states = [from_joint_state(m) for m in h.received[topics.JOINT_STATES]]
    assert [s.stamp_ns for s in states] == [k * 1_000_000 for k in range(201)]
    assert states[-1].position[0] > 0.1 and states[-1].velocity[0] > 0  # falls into extension
    assert h.proc.wait(timeout=10) == 0


def test_plant_free_running_mode_steps_on_the_wall_clock(harness):
    h = harness("arm_dynamics", "arm_dynamics_node", "-p", "duration:=0.05", "-p",
                "mode:=free_running", "-p", "expected_subscribers:=1")
    h.listen(JointState, topics.JOINT_STATES)
    h.spin_until(lambda: len(h.received[topics.JOINT_STATES]) == 51)
    stamps = [from_joint_state(m).stamp_ns for m in h.received[topics.JOINT_STATES]]
    assert stamps == [k * 1_000_000 for k in range(51)]
    assert h.proc.wait(timeout=10) == 0


def test_muscle_node_answers_a_joint_state_and_its_drive(harness):
    h = harness("muscle_model", "muscle_model_node")
    js = h.publisher(JointState, topics.JOINT_STATES)
    drive = h.publisher(Float64MultiArray, topics.REFLEX_DRIVE)
    command = h.publisher(Float64MultiArray, topics.CNS_COMMAND)
    for t in (topics.MUSCLE_KINEMATICS, topics.MUSCLE_STATE):
        h.listen(Float64MultiArray, t)
    h.listen(JointState, topics.MUSCLE_JOINT_TORQUES)
    h.wait_matched([js, drive, command])
    muscles = ["biceps", "triceps"]
    js.publish(to_joint_state(0, ["elbow"], [0.2], [0.0], [0.0]))
    h.spin_until(lambda: h.received[topics.MUSCLE_KINEMATICS])
    kin = from_message(h.received[topics.MUSCLE_KINEMATICS][0])
    assert kin.column("stretch")[0] == pytest.approx(0.05 * np.sin(0.2))
    drive.publish(to_message(0, muscles, ["spindle_output", "delayed_output", "amplified_output",
                                          "reflex_drive"], np.zeros((2, 4))))
    command.publish(to_message(0, muscles, ["alpha_drive", "stiffness", "static_gain",
                                            "dynamic_gain", "delayed_gain"],
                               [[0.0, 35.0, 0.2, 0.1, 1.0], [0.002, 35.0, 0.2, 0.1, 1.0]]))
    h.spin_until(lambda: h.received[topics.MUSCLE_JOINT_TORQUES])
    x = 0.05 * np.sin(0.2)
    ff, fe = 35.0 * x, max(16.0 - 35.0 * x, 0.0)
    torque = from_joint_state(h.received[topics.MUSCLE_JOINT_TORQUES][0]).effort[0]
    assert torque == pytest.approx(0.05 * (fe - ff))


def test_spindle_node_turns_kinematics_and_gamma_drive_into_reflex_drive(harness):
    h = harness("spindle_reflex", "spindle_reflex_node")
    kin = h.publisher(Float64MultiArray, topics.MUSCLE_KINEMATICS)
    fusi = h.publisher(Float64MultiArray, topics.CNS_COMMAND)
    h.listen(Float64MultiArray, topics.REFLEX_DRIVE)
    h.wait_matched([kin, fusi])
    muscles = ["biceps", "triceps"]
    kin.publish(to_message(0, muscles, ["length", "velocity", "stretch", "stretch_velocity"],
                           [[0.13, 0.01, 0.01, 0.01], [0.12, -0.01, -0.01, -0.01]]))
    fusi.publish(to_message(0, muscles, ["alpha_drive", "stiffness", "static_gain",
                                         "dynamic_gain", "delayed_gain"],
                            [[0.0, 35.0, 0.22, 1.0, 1.0], [0.002, 35.0, 0.22, 1.0, 1.0]]))
    h.spin_until(lambda: h.received[topics.REFLEX_DRIVE])
    d = from_message(h.received[topics.REFLEX_DRIVE][0])
    ms = 0.22 * 0.01 + 1.0 * 0.01
    np.testing.assert_allclose(d.column("reflex_drive"), [ms, -ms])


def test_cns_node_programs_the_gains_for_its_target(harness):
    h = harness("cns_controller", "cns_controller_node", "-p", "target_position:=[0.4]")
    js = h.publisher(JointState, topics.JOINT_STATES)
    h.listen(Float64MultiArray, topics.CNS_COMMAND)
    h.listen(JointState, topics.REFERENCE_JOINT_STATES)
    h.wait_matched([js])
    js.publish(to_joint_state(0, ["elbow"], [0.0], [0.0], [0.0]))
    h.spin_until(lambda: h.received[topics.CNS_COMMAND])
    f = from_message(h.received[topics.CNS_COMMAND][0])
    assert f.column("static_gain")[0] == pytest.approx(0.2183, rel=1e-3)  # K 4.14 at θp = 0.4
    h.spin_until(lambda: h.received[topics.REFERENCE_JOINT_STATES])
    assert from_joint_state(h.received[topics.REFERENCE_JOINT_STATES][0]).position[0] == 0.4


def test_mapper_node_maps_biceps_and_triceps_rates_to_segments(harness):
    h = harness("afferent_mapper", "afferent_mapper_node")
    rates = h.publisher(Float64MultiArray, topics.AFFERENT_RATES)
    h.listen(Float64MultiArray, topics.SPINAL_ACTIVITY)
    h.wait_matched([rates])
    rates.publish(to_message(5_000_000, ["biceps", "triceps"], ["ia", "ii", "ib"],
                             [[10.0, 1.0, 0.0], [30.0, 3.0, 5.0]]))
    h.spin_until(lambda: h.received[topics.SPINAL_ACTIVITY])
    a = from_message(h.received[topics.SPINAL_ACTIVITY][0])
    assert a.stamp_ns == 5_000_000 and a.entities == ("C5", "C6", "C7", "C8", "T1")
    assert a.fields == ("ia", "ii", "ib")
    # C5: (0.2016·10 + 0.0054·30) / (0.2016 + 0.0054); T1: triceps only
    assert a.row("C5")[0] == pytest.approx((2.016 + 0.162) / 0.207, rel=1e-6)
    assert a.row("C5")[2] == pytest.approx(0.0054 * 5 / 0.207, rel=1e-6)
    assert a.row("T1").tolist() == pytest.approx([30.0, 3.0, 5.0])


def test_a_node_with_an_absurd_parameter_exits_with_a_message_naming_it():
    exe = INSTALL / "arm_dynamics" / "lib" / "arm_dynamics" / "arm_dynamics_node"
    r = subprocess.run([str(exe), "--ros-args", "-p", "body:=forearm", "-p", "step_size:=-0.001"],
                       capture_output=True, text=True, timeout=30, env=graph_env(next_domain_id()))
    assert r.returncode == 2 and "'step_size' = -0.001 must be > 0" in r.stderr
    r = subprocess.run([str(exe), "--ros-args", "-p", "body:=forarm"], capture_output=True,
                       text=True, timeout=30, env=graph_env(next_domain_id()))
    assert r.returncode == 2 and "unknown body 'forarm'" in r.stderr and "forearm" in r.stderr


def test_ik_node_turns_marker_frames_into_reference_joint_states(harness):
    from arm_dynamics.ik_setup import IK_NODE_PARAMETERS, build_tracker
    from neuromuscular_common.body import load_body
    from neuromuscular_common.parameters import resolve
    from opensim_results import ARM26, read_storage, read_trc

    h = harness("arm_dynamics", "inverse_kinematics_node", "-p", "body:=arm26")
    markers = h.publisher(Float64MultiArray, topics.MOCAP_MARKERS)
    h.listen(JointState, topics.REFERENCE_JOINT_STATES)
    h.wait_matched([markers])
    _, names, x = read_trc(ARM26 / "arm26_elbow_flex.trc")
    frames = (0, 60, 120)
    for k in frames:
        # an extra marker the model does not have is ignored
        markers.publish(to_message(round(k / 120 * 1e9), [*names, "extra"], ["x", "y", "z"],
                                   np.vstack([x[k], [[1.0, 2.0, 3.0]]])))
    h.spin_until(lambda: len(h.received[topics.REFERENCE_JOINT_STATES]) == len(frames))
    states = [from_joint_state(m) for m in h.received[topics.REFERENCE_JOINT_STATES]]
    assert [s.stamp_ns for s in states] == [round(k / 120 * 1e9) for k in frames]
    assert states[0].names == ("r_shoulder_elev", "r_elbow_flex")
    # the node's numbers are the library's on the same frames in the same order
    tracker = build_tracker(load_body("arm26"), resolve(IK_NODE_PARAMETERS, {"body": "arm26"}))
    for s, k in zip(states, frames):
        np.testing.assert_array_equal(s.position, tracker.solve(names, x[k])[0])
    # and OpenSim's IK of the same frames (the library's agreement: ≤ 0.06°)
    _, _, q_osim = read_storage(ARM26 / "reference" / "arm26_InverseKinematics.mot")
    for s, k in zip(states, frames):
        np.testing.assert_allclose(np.rad2deg(s.position), np.rad2deg(q_osim[k]), atol=0.1)
