"""inverse_kinematics_node: marker frames (/mocap/markers) → joint angles (/reference/joint_states).

Per ``/mocap/markers`` message (stamped array, markers × [x, y, z], m, model frame; stamp =
the frame's sim time) it solves P 2.14 for the body's coordinates
(:class:`~arm_dynamics.inverse_kinematics.MarkerTracker`, warm-started at the previous frame)
and publishes a JointState with the body's joint names, the positions, and the input's stamp.
Only positions: velocities and accelerations need the zero-phase 6 Hz filter of the whole
trajectory (P 2.2), which a frame-by-frame node cannot apply.
"""
from __future__ import annotations

import sys

from neuromuscular_common.graph_node import GraphNode
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from neuromuscular_common.body import load_body
from neuromuscular_common.joint_state import to_joint_state
from neuromuscular_common.node_runtime import run
from neuromuscular_common.parameters import declare_all
from neuromuscular_common.qos import lockstep_qos
from neuromuscular_common.stamped_array import from_message

from .ik_setup import IK_NODE_PARAMETERS, MARKER_FIELDS, build_tracker


class InverseKinematicsNode(GraphNode):
    def __init__(self) -> None:
        super().__init__("inverse_kinematics")
        values = declare_all(self, IK_NODE_PARAMETERS)
        body = load_body(values["body"])
        self.joint_names = body.joint_names
        self.tracker = build_tracker(body, values)
        self.error: str | None = None
        qos = lockstep_qos()
        self.publisher = self.create_publisher(JointState, values["output_topic"], qos)
        self.input_topic = values["input_topic"]
        self.create_subscription(Float64MultiArray, self.input_topic, self._on_markers, qos)

    def _on_markers(self, msg: Float64MultiArray) -> None:
        try:
            frame = from_message(msg, self.input_topic)
            if frame.fields != MARKER_FIELDS:
                raise ValueError(f"{self.input_topic}: fields {list(frame.fields)}, expected "
                                 f"{list(MARKER_FIELDS)}")
            q, ok = self.tracker.solve(frame.entities, frame.values)
        except ValueError as exc:
            self.error = str(exc)
            return
        if not ok:
            self.get_logger().warning(f"IK did not converge at t = {frame.stamp_ns * 1e-9:.4f} s")
        self.publisher.publish(to_joint_state(frame.stamp_ns, self.joint_names, position=q))


def main(args=None) -> None:
    sys.exit(run(InverseKinematicsNode, "inverse_kinematics", args))


if __name__ == "__main__":
    main()
