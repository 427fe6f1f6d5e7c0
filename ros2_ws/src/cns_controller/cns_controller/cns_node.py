"""cns_controller_node: descending α commands and fusimotor (γ) gains from the reference.

Per step: /joint_states(k) [+ /reference/joint_states(k) when ``reference_source`` is
``topic``, e.g. replayed from a bag] → /cns/command(k) (α and γ drive per muscle); with the built-in
generator it also publishes the reference it used on /reference/joint_states(k), so every
run's bag can drive another run.
"""
from __future__ import annotations

import sys

from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from neuromuscular_common import topics
from neuromuscular_common.joint_state import to_joint_state
from neuromuscular_common.node_runtime import run
from neuromuscular_common.parameters import declare_all
from neuromuscular_common.qos import lockstep_qos
from neuromuscular_common.stamped_array import to_message

from .controllers import CNS_NODE_PARAMETERS, CONTROLLER_PARAMETERS, build_controller
from .forearm_cns import COMMAND_FIELDS
from .state_inputs import StateAndReference


class CnsNode(Node):
    def __init__(self) -> None:
        super().__init__("cns_controller")
        p = declare_all(self, CNS_NODE_PARAMETERS)
        values = declare_all(self, CONTROLLER_PARAMETERS[p["model"]])
        self.controller = build_controller(p["model"], values)
        self.target = values["target_position"]
        self.from_topic = p["reference_source"] == "topic"
        self.error: str | None = None
        qos = lockstep_qos()
        self.command_pub = self.create_publisher(Float64MultiArray, topics.CNS_COMMAND, qos)
        self.reference_pub = None if self.from_topic else self.create_publisher(
            JointState, topics.REFERENCE_JOINT_STATES, qos)
        self.inputs = StateAndReference(self, self.from_topic, qos, self._on_step)

    def _on_step(self, stamp_ns: int, state, reference) -> None:
        if reference is not None:
            target = float(reference.position[0])
        else:
            target = self.target
            self.reference_pub.publish(to_joint_state(stamp_ns, state.names, [target], [0.0], [0.0]))
        try:
            out = self.controller.step(stamp_ns * 1e-9, target, float(state.position[0]),
                                       float(state.velocity[0]))
        except ValueError as exc:
            self.error = f"at t = {stamp_ns * 1e-9:.3f} s: {exc}"
            return
        names = self.controller.muscle_names
        self.command_pub.publish(to_message(stamp_ns, names, COMMAND_FIELDS, out.command()))


def main(args=None) -> None:
    sys.exit(run(CnsNode, "cns_controller", args))


if __name__ == "__main__":
    main()
