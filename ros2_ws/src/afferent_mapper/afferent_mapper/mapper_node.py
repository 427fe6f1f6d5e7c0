"""afferent_mapper_node: afferent rates → spinal segment activity (P 3.5, Table 3.3).

/afferents/rates(k), muscles x [ia, ii, ib] → /spinal/activity(k), segments x [ia, ii, ib]
(imp/s). The muscles and their Table 3.3 rows come from the body file; muscles without a row
get zero weight and are reported once in the log.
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

from .segments import MAPPER_PARAMETERS, segment_map_for


class MapperNode(GraphNode):
    def __init__(self) -> None:
        super().__init__("afferent_mapper")
        values = declare_all(self, MAPPER_PARAMETERS)
        self.map = segment_map_for(load_body(values["body"]), values["segments"])
        if self.map.muscles_without_row:
            self.get_logger().warning(f"no Table 3.3 row (zero weight) for muscles "
                                      f"{list(self.map.muscles_without_row)}")
        self.error: str | None = None
        qos = lockstep_qos()
        self.pub = self.create_publisher(Float64MultiArray, topics.SPINAL_ACTIVITY, qos)
        self.msg: ArrayMessage | None = None     # made on the first step (the rates' fields)
        self.create_subscription(Float64MultiArray, topics.AFFERENT_RATES, self._on_rates, qos)

    def _on_rates(self, msg: Float64MultiArray) -> None:
        rates = from_message(msg, topics.AFFERENT_RATES)
        if rates.entities != self.map.muscle_names:
            self.error = (f"{topics.AFFERENT_RATES}: muscles {list(rates.entities)} do not match "
                          f"the body's {list(self.map.muscle_names)}")
            return
        activity = self.map.activity_table(rates.values)
        if self.msg is None or self.msg.fields != rates.fields:
            self.msg = ArrayMessage(self.map.segments, rates.fields)
        self.pub.publish(self.msg.fill(rates.stamp_ns, activity))


def main(args=None) -> None:
    sys.exit(run(MapperNode, "afferent_mapper", args))


if __name__ == "__main__":
    main()
