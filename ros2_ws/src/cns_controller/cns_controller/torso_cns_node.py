"""torso_cns_node: the torso CNS (K ch. 3 and 5) as a graph node (ROS node name cns_controller).

/joint_states(k) (θ, θ̇ of theta1..3) →
  law lyapunov / soft: /cns/joint_torques(k) (JointState effort = body-axes torque N, N m)
                       [+ /cns/lyapunov(k): V, V̇ for lyapunov];
  law muscles:         /cns/command(k) (α and γ drive of the six muscles),
                       /cns/plane_control(k) (reference, bias, feedback, command per plane),
                       /reference/joint_states(k) (the reference θ, θ̇) — or, with
                       ``reference_source: topic``, it follows /reference/joint_states(k)
                       (e.g. from bag_player) instead of generating it.
"""
from __future__ import annotations

import sys

from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from neuromuscular_common import topics
from neuromuscular_common.joint_state import to_joint_state
from neuromuscular_common.node_runtime import run
from neuromuscular_common.parameters import Param, ParameterError, check_choice, declare_all
from neuromuscular_common.qos import lockstep_qos
from neuromuscular_common.stamped_array import to_message

from .controllers import CONTROLLER_PARAMETERS, build_controller
from .forearm_cns import COMMAND_FIELDS
from .state_inputs import StateAndReference
from .torso_cns import LYAPUNOV_FIELDS, MUSCLE_NAMES, PLANE_FIELDS
from .torso_muscle_model import PLANES


class TorsoCnsNode(Node):
    def __init__(self) -> None:
        super().__init__("cns_controller")
        declare_all(self, {"model": Param("torso", check_choice("torso"),
                                          "CNS model (this executable runs torso only)")})
        values = declare_all(self, CONTROLLER_PARAMETERS["torso"])
        self.controller = build_controller("torso", values)
        self.from_topic = values["reference_source"] == "topic"
        if self.from_topic and self.controller.law != "muscles":
            raise ParameterError(f"reference_source: topic needs law: muscles (law is "
                                 f"{self.controller.law!r}, which follows no reference)")
        self.error: str | None = None
        qos = lockstep_qos()
        if self.controller.law == "muscles":
            self.command_pub = self.create_publisher(Float64MultiArray, topics.CNS_COMMAND, qos)
            self.plane_pub = self.create_publisher(Float64MultiArray, topics.CNS_PLANE_CONTROL, qos)
            self.reference_pub = None if self.from_topic else self.create_publisher(
                JointState, topics.REFERENCE_JOINT_STATES, qos)
        else:
            self.torque_pub = self.create_publisher(JointState, topics.CNS_JOINT_TORQUES, qos)
            self.lyapunov_pub = self.create_publisher(Float64MultiArray, topics.CNS_LYAPUNOV, qos) \
                if self.controller.law == "lyapunov" else None
        self.inputs = StateAndReference(self, self.from_topic, qos, self._on_step)

    def _on_step(self, stamp_ns: int, s, r) -> None:
        reference = None if r is None else (r.position, r.velocity)
        out = self.controller.step(s.stamp_ns * 1e-9, s.position, s.velocity, reference)
        if out.torque is not None:
            if self.lyapunov_pub is not None:
                self.lyapunov_pub.publish(to_message(s.stamp_ns, ["lyapunov"], LYAPUNOV_FIELDS,
                                                     out.lyapunov[None, :]))
            self.torque_pub.publish(to_joint_state(s.stamp_ns, s.names, effort=out.torque))
            return
        if self.reference_pub is not None:
            ref, ref_dot = out.reference
            self.reference_pub.publish(to_joint_state(s.stamp_ns, s.names, ref, ref_dot, [0.0] * 3))
        self.plane_pub.publish(to_message(s.stamp_ns, PLANES, PLANE_FIELDS, out.planes))
        self.command_pub.publish(to_message(s.stamp_ns, MUSCLE_NAMES, COMMAND_FIELDS, out.command))


def main(args=None) -> None:
    sys.exit(run(TorsoCnsNode, "cns_controller", args))


if __name__ == "__main__":
    main()
