"""muscle_model_node: muscle geometry and force between the plant and the spinal cord.

On /joint_states(k) it publishes /muscle/kinematics(k); once /reflex/drive(k) and
/cns/command(k) have arrived it publishes (``hill_mtu``) /muscle/joint_damping(k), then
/muscle/joint_torques(k) — what the plant waits for — and then /muscle/state(k) (read by the
afferents, off the step's critical path), then (a kind with a separate state update,
``hill_mtu``) advances the model's state to k+1 while the plant computes its step.
"""
from __future__ import annotations

import sys

from neuromuscular_common.graph_node import GraphNode
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from neuromuscular_common import topics
from neuromuscular_common.joint_state import JointStateMessage, from_joint_state
from neuromuscular_common.node_runtime import run
from neuromuscular_common.body import load_body
from neuromuscular_common.parameters import declare_all
from neuromuscular_common.qos import lockstep_qos
from neuromuscular_common.stamped_array import ArrayMessage, from_message
from neuromuscular_common.step_sync import StepAssembler

from .muscles import (KINEMATICS_FIELDS, MUSCLE_NODE_PARAMETERS, STATE_FIELDS, build_muscles,
                      forces_from, kinematics_table, muscle_parameters)


class MuscleNode(GraphNode):
    def __init__(self) -> None:
        super().__init__("muscle_model")
        body = load_body(declare_all(self, MUSCLE_NODE_PARAMETERS)["body"])
        self.model = build_muscles(body, declare_all(self, muscle_parameters(body)))
        self.error: str | None = None
        qos = lockstep_qos()
        self.kinematics_pub = self.create_publisher(Float64MultiArray, topics.MUSCLE_KINEMATICS, qos)
        self.state_pub = self.create_publisher(Float64MultiArray, topics.MUSCLE_STATE, qos)
        self.torque_pub = self.create_publisher(JointState, topics.MUSCLE_JOINT_TORQUES, qos)
        # one message per publisher, refilled every step (names and labels are set once)
        self.kinematics_msg = ArrayMessage(self.model.muscle_names, KINEMATICS_FIELDS)
        self.state_msg = ArrayMessage(self.model.muscle_names, STATE_FIELDS)
        self.torque_msg = JointStateMessage(self.model.joint_names)
        # hill_mtu: B = −∂τ/∂q̇ of the step, for the plant's implicit coupling
        self.damping_pub = self.damping_msg = None
        if getattr(self.model, "provides_joint_damping", False):
            self.damping_pub = self.create_publisher(Float64MultiArray,
                                                     topics.MUSCLE_JOINT_DAMPING, qos)
            self.damping_msg = ArrayMessage(self.model.joint_names, self.model.joint_names)
        self.joints = StepAssembler([topics.JOINT_STATES], self._on_joint_state)
        self.drive = StepAssembler([topics.REFLEX_DRIVE, topics.CNS_COMMAND, "kinematics"],
                                   self._on_drive)
        self.create_subscription(JointState, topics.JOINT_STATES, self._joint_state_cb, qos)
        for topic in (topics.REFLEX_DRIVE, topics.CNS_COMMAND):
            self.create_subscription(Float64MultiArray, topic,
                                     lambda msg, t=topic: self._array_cb(t, msg), qos)

    def _joint_state_cb(self, msg: JointState) -> None:
        sample = from_joint_state(msg, topics.JOINT_STATES)
        self.joints.add(topics.JOINT_STATES, sample.stamp_ns, sample)

    def _array_cb(self, topic: str, msg: Float64MultiArray) -> None:
        array = from_message(msg, topic)
        if array.entities != self.model.muscle_names:
            self.error = (f"{topic}: muscles {list(array.entities)} do not match this model's "
                          f"{list(self.model.muscle_names)}")
            return
        self.drive.add(topic, array.stamp_ns, array)

    def _on_joint_state(self, stamp_ns: int, inputs: dict) -> None:
        sample = inputs[topics.JOINT_STATES]
        if sample.names != self.model.joint_names:
            self.error = (f"{topics.JOINT_STATES}: joints {list(sample.names)} do not match the "
                          f"muscle model's {list(self.model.joint_names)}")
            return
        table = kinematics_table(self.model, sample)
        self.kinematics_pub.publish(self.kinematics_msg.fill(stamp_ns, table))
        self.drive.add("kinematics", stamp_ns, None)

    def _on_drive(self, stamp_ns: int, inputs: dict) -> None:
        out = forces_from(self.model, inputs[topics.CNS_COMMAND], inputs[topics.REFLEX_DRIVE])
        if self.damping_pub is not None:     # before the torque the plant steps on
            self.damping_pub.publish(self.damping_msg.fill(stamp_ns, out.joint_damping))
        self.torque_pub.publish(self.torque_msg.fill(stamp_ns, effort=out.joint_torque))
        self.state_pub.publish(self.state_msg.fill(stamp_ns, out.state()))
        # a kind whose state update is separate (hill_mtu) makes it now, while the plant steps
        advance = getattr(self.model, "advance", None)
        if advance is not None:
            advance()


def main(args=None) -> None:
    sys.exit(run(MuscleNode, "muscle_model", args))


if __name__ == "__main__":
    main()
