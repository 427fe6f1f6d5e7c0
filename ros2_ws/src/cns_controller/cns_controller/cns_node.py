"""cns_controller_node: the CNS, any controller kind, for any body.

Per step: /joint_states(k) [+ /reference/joint_states(k) when ``reference_source`` is
``topic``, e.g. replayed from a bag; for computed muscle control, the IK frames that arrive
ahead of the loop] → the outputs the controller declares (α and γ drive on
/cns/command, or a joint torque on /cns/joint_torques, plus its diagnostics); a controller
with its own reference generator also publishes the reference it used on
/reference/joint_states(k), so every run's bag can drive another run.
"""
from __future__ import annotations

import sys

from neuromuscular_common.graph_node import GraphNode

from neuromuscular_common.body import load_body
from neuromuscular_common.node_runtime import run
from neuromuscular_common.outputs import OutputPublishers
from neuromuscular_common.parameters import declare_all
from neuromuscular_common.qos import lockstep_qos

from .controllers import CNS_NODE_PARAMETERS, build_controller, controller_parameters
from .state_inputs import StateAndLookahead, StateAndReference


class CnsNode(GraphNode):
    def __init__(self) -> None:
        super().__init__("cns_controller")
        p = declare_all(self, CNS_NODE_PARAMETERS)
        body = load_body(p["body"])
        values = declare_all(self, controller_parameters(body, p["controller"]))
        self.controller = build_controller(body, p["controller"], values, p["reference_source"])
        self.error: str | None = None
        qos = lockstep_qos()
        self.outputs = OutputPublishers(self, self.controller.outputs, qos, body.joint_names)
        if getattr(self.controller, "follows_lookahead", False):
            self.inputs = StateAndLookahead(self, self.controller, qos, self._on_step)
        else:
            self.inputs = StateAndReference(self, self.controller.follows_reference, qos,
                                            self._on_step)

    def _on_step(self, stamp_ns: int, state, reference) -> None:
        try:
            values = self.controller.step(stamp_ns * 1e-9, state, reference)
        except ValueError as exc:
            self.error = f"at t = {stamp_ns * 1e-9:.3f} s: {exc}"
            return
        self.outputs.publish(stamp_ns, values)


def main(args=None) -> None:
    sys.exit(run(CnsNode, "cns_controller", args))


if __name__ == "__main__":
    main()
