"""afferent_mapper_node: afferent rates → spinal segment activity (P 3.5, Table 3.3).

/afferents/rates(k), muscles x [ia, ii, ib] → /spinal/activity(k), segments x [ia, ii, ib]
(imp/s). The muscle
names come from the incoming arrays (self-describing layout); muscles without a Table 3.3 row
get zero weight and are reported once in the log.
"""
from __future__ import annotations

import sys

from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from neuromuscular_common import topics
from neuromuscular_common.node_runtime import run
from neuromuscular_common.parameters import declare_all
from neuromuscular_common.qos import lockstep_qos
from neuromuscular_common.stamped_array import from_message, to_message

from .segments import MAPPER_PARAMETERS, SegmentMap



class MapperNode(Node):
    def __init__(self) -> None:
        super().__init__("afferent_mapper")
        self.segments = tuple(declare_all(self, MAPPER_PARAMETERS)["segments"])
        SegmentMap(["biceps"], self.segments)  # validate the segment labels at start-up
        self.error: str | None = None
        self.maps: dict[tuple[str, ...], SegmentMap] = {}
        qos = lockstep_qos()
        self.pub = self.create_publisher(Float64MultiArray, topics.SPINAL_ACTIVITY, qos)
        self.create_subscription(Float64MultiArray, topics.AFFERENT_RATES, self._on_rates, qos)

    def _map_for(self, muscles: tuple[str, ...]) -> SegmentMap:
        if muscles not in self.maps:
            self.maps[muscles] = m = SegmentMap(muscles, self.segments)
            if m.muscles_without_row:
                self.get_logger().warning(f"no Table 3.3 row (zero weight) for muscles "
                                          f"{list(m.muscles_without_row)}")
        return self.maps[muscles]

    def _on_rates(self, msg: Float64MultiArray) -> None:
        rates = from_message(msg, topics.AFFERENT_RATES)
        activity = self._map_for(rates.entities).activity_table(rates.values)
        self.pub.publish(to_message(rates.stamp_ns, self.segments, rates.fields, activity))


def main(args=None) -> None:
    sys.exit(run(MapperNode, "afferent_mapper", args))


if __name__ == "__main__":
    main()
