"""spindle_reflex_node: spindles, Golgi organs, conduction delays and the reflex arc.

/muscle/kinematics(k) + /cns/command(k) (its γ fields) → /reflex/drive(k);
/muscle/state(k) → /afferents/rates(k), muscles x [ia, ii, ib] (as they arrive at the cord).
With a stretch reflex, /reflex/drive(k+1) also waits for /afferents/rates(k) (its Ia input).
"""
from __future__ import annotations

import sys

from neuromuscular_common.graph_node import GraphNode
from std_msgs.msg import Float64MultiArray

from neuromuscular_common import topics
from neuromuscular_common.node_runtime import run
from neuromuscular_common.body import load_body
from neuromuscular_common.parameters import declare_all
from neuromuscular_common.qos import lockstep_qos
from neuromuscular_common.stamped_array import ArrayMessage, from_message
from neuromuscular_common.step_sync import StepAssembler

from .sensors import (DRIVE_FIELDS, RATE_FIELDS, SENSOR_PARAMETERS, SpinalSensors, afferents_from,
                      reflex_from)

#: internal input of the reflex step k+1: the afferents of step k are computed
_AFFERENTS_DONE = "afferents of the previous step"


class SpindleNode(GraphNode):
    def __init__(self) -> None:
        super().__init__("spindle_reflex")
        values = declare_all(self, SENSOR_PARAMETERS)
        self.sensors = SpinalSensors(load_body(values["body"]), values)
        self.error: str | None = None
        qos = lockstep_qos()
        self.drive_pub = self.create_publisher(Float64MultiArray, topics.REFLEX_DRIVE, qos)
        self.rates_pub = self.create_publisher(Float64MultiArray, topics.AFFERENT_RATES, qos)
        # one message per publisher, refilled every step (the labels are set once)
        self.drive_msg = ArrayMessage(self.sensors.muscle_names, DRIVE_FIELDS)
        self.rates_msg = ArrayMessage(self.sensors.muscle_names, RATE_FIELDS)
        self.step_ns = int(round(values["step_size"] * 1e9))
        gate = [_AFFERENTS_DONE] if self.sensors.reflex_reads_afferents else []
        self.reflex_inputs = StepAssembler([topics.MUSCLE_KINEMATICS, topics.CNS_COMMAND, *gate],
                                           self._on_reflex_inputs)
        if gate:
            self.reflex_inputs.add(_AFFERENTS_DONE, 0, None)   # step 0: the rest rates
        self.state_inputs = StepAssembler([topics.MUSCLE_STATE], self._on_muscle_state)
        for topic, assembler in ((topics.MUSCLE_KINEMATICS, self.reflex_inputs),
                                 (topics.CNS_COMMAND, self.reflex_inputs),
                                 (topics.MUSCLE_STATE, self.state_inputs)):
            self.create_subscription(Float64MultiArray, topic,
                                     lambda msg, t=topic, a=assembler: self._array_cb(t, a, msg),
                                     qos)

    def _array_cb(self, topic: str, assembler: StepAssembler, msg: Float64MultiArray) -> None:
        array = from_message(msg, topic)
        if array.entities != self.sensors.muscle_names:
            self.error = (f"{topic}: muscles {list(array.entities)} do not match this node's "
                          f"body's muscles {list(self.sensors.muscle_names)}")
            return
        assembler.add(topic, array.stamp_ns, array)

    def _on_reflex_inputs(self, stamp_ns: int, inputs: dict) -> None:
        table = reflex_from(self.sensors, inputs[topics.MUSCLE_KINEMATICS],
                            inputs[topics.CNS_COMMAND])
        self.drive_pub.publish(self.drive_msg.fill(stamp_ns, table))

    def _on_muscle_state(self, stamp_ns: int, inputs: dict) -> None:
        table = afferents_from(self.sensors, inputs[topics.MUSCLE_STATE])
        self.rates_pub.publish(self.rates_msg.fill(stamp_ns, table))
        if self.sensors.reflex_reads_afferents:
            self.reflex_inputs.add(_AFFERENTS_DONE, stamp_ns + self.step_ns, None)


def main(args=None) -> None:
    sys.exit(run(SpindleNode, "spindle_reflex", args))


if __name__ == "__main__":
    main()
