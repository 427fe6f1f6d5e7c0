"""``bag_player``: replay a bag's JointState trajectories and stamped arrays into the graph.

Parameters:
    bag (str, required): the rosbag2 bag to play (read fully at start-up).
    topics (str[]): JointState topics to play; default ``['/reference/joint_states']``
        (``['']``: none).
    array_topics (str[]): stamped Float64MultiArray topics to play ahead of the loop, message
        by message (e.g. ``/mocap/markers``, ``/mocap/emg``); default ``['']``: none.
    lookahead_s (float, s): how far ahead of the tick the array topics are played.
    mode (str): ``lockstep`` (the only mode so far).
    end_s (float, s): -1 plays until stopped; >= 0 ends (exit 0) after the tick >= end_s.

Lock-step: on each ``/clock`` tick t_k (``lockstep_qos()``) it publishes, on each topic, a
JointState stamped t_k with the bag's joint names and position/velocity/effort linearly
interpolated at t_k from the bag's samples (held at the first/last sample outside their
time range; see :mod:`neuromuscular_bringup.resample`). A tick not after the previous one
is ignored. Before exiting at end_s it waits (bounded) until every subscriber has
acknowledged the last messages, so they are not lost. A bag that does not read, a missing or
empty topic, one of another type, non-finite values or stamps that repeat or go backwards stop
the node with a parameter error naming the bag, topic and first bad index and stamp (exit 2;
:func:`neuromuscular_bringup.bag_checks.load_reference`, which ``nmloop replay`` runs before
starting the graph). Empty velocity/effort arrays read as zeros.
On the same tick, for each array topic, every recorded message not yet
published up to and including the first stamped ≥ t_k + lookahead_s
(:func:`cns_controller.lookahead_reference.frames_due`), with its recorded stamp: the
inverse kinematics and the CMC's zero-phase filter downstream get the future they need,
and which messages precede a step depends only on the stamps (array topics are checked
like the JointState ones).
"""
from __future__ import annotations

import sys

from rclpy.duration import Duration
from neuromuscular_common.graph_node import GraphNode
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from cns_controller.lookahead_reference import frames_due

from neuromuscular_common import topics as T
from neuromuscular_common.joint_state import time_to_ns, to_joint_state
from neuromuscular_common.node_runtime import run
from neuromuscular_common.parameters import (Param, ParameterError, check_choice, check_finite,
                                             check_non_negative, check_required, declare_all)
from neuromuscular_common.qos import lockstep_qos
from neuromuscular_common.stamped_array import seconds_to_ns, to_message

from .bag_checks import Trajectory, load_reference, series_problem
from .bag_io import ArraySeries, BagError, open_bag, read_arrays
from .resample import interpolate

NODE_NAME = "bag_player"
MODES = ("lockstep",)
ACK_TIMEOUT_S = 5.0  #: bounded wait for subscribers to acknowledge the last tick before exiting


def load_trajectories(bag: str, topic_names: list[str]) -> dict[str, Trajectory]:
    """Read and validate the JointState topics of ``bag`` (ParameterError naming the problem)."""
    try:
        return load_reference(bag, topic_names)
    except BagError as exc:
        raise ParameterError(f"parameter 'bag': {exc}") from None


def _topic_list(name: str, values: list[str]) -> list[str]:
    values = [v for v in values if v]
    if any(not v.startswith("/") for v in values) or len(set(values)) != len(values):
        raise ParameterError(f"parameter '{name}' = {values} must be distinct absolute topics")
    return list(values)


def load_arrays(bag: str, topic_names: list[str]) -> dict[str, ArraySeries]:
    """Read the stamped-array topics of ``bag`` (ParameterError naming the problem)."""
    try:
        contents = open_bag(bag)
        out = {t: read_arrays(contents, t) for t in topic_names}
    except BagError as exc:
        raise ParameterError(f"parameter 'bag': {exc}") from None
    for topic, series in out.items():
        problem = "it holds no message" if len(series.stamps_ns) == 0 else series_problem(series)
        if problem:
            raise ParameterError(f"parameter 'bag': {bag}: topic {topic}: {problem}")
    return out


PLAYER_PARAMETERS: dict[str, Param] = {
    "bag": Param("", check_required, "the bag to play (read fully at start-up)"),
    "topics": Param([T.REFERENCE_JOINT_STATES], _topic_list, "JointState topics of the bag to play"),
    "array_topics": Param([""], _topic_list, "stamped array topics played ahead of the loop"),
    "lookahead_s": Param(0.0, check_non_negative, "array topics: how far ahead of the tick, s"),
    "mode": Param("lockstep", check_choice(*MODES), "lockstep: publish on every /clock tick"),
    "end_s": Param(-1.0, check_finite, "exit 0 after the tick >= end_s; -1: never"),
}


class BagPlayer(GraphNode):
    """Publishes interpolated bag trajectories on every /clock tick; see the module docstring."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        p = declare_all(self, PLAYER_PARAMETERS)
        bag, topic_names, self.mode, end_s = p["bag"], p["topics"], p["mode"], p["end_s"]
        self._end_ns = seconds_to_ns(end_s) if end_s >= 0 else None
        if not topic_names and not p["array_topics"]:
            raise ParameterError("parameters 'topics' and 'array_topics' name no topic to play")
        self.trajectories = load_trajectories(bag, topic_names)
        self.arrays = load_arrays(bag, p["array_topics"])
        self._lookahead_ns = seconds_to_ns(p["lookahead_s"])
        self._sent = {t: 0 for t in self.arrays}
        self.done = False
        self._last_ns: int | None = None
        self._pubs = {t: self.create_publisher(JointState, t, lockstep_qos())
                      for t in self.trajectories}
        self._pubs.update({t: self.create_publisher(Float64MultiArray, t, lockstep_qos())
                           for t in self.arrays})
        self._clock_subscription = self.create_subscription(Clock, T.CLOCK, self._on_clock,
                                                            lockstep_qos())
        spans = ", ".join(f"{t} ({len(tr.stamps_ns)} samples, {tr.stamps_ns[0] * 1e-9:.3f}-"
                          f"{tr.stamps_ns[-1] * 1e-9:.3f} s)"
                          for t, tr in self.trajectories.items())
        spans += "".join(f", {t} ({len(a.stamps_ns)} messages ahead by {p['lookahead_s']} s)"
                         for t, a in self.arrays.items())
        self.get_logger().info(f"playing {bag} in lock-step on /clock: {spans}")

    def _on_clock(self, msg: Clock) -> None:
        t_ns = time_to_ns(msg.clock)
        if self.done or (self._last_ns is not None and t_ns <= self._last_ns):
            return
        self._last_ns = t_ns
        for topic, tr in self.trajectories.items():
            position, velocity, effort = interpolate(tr.stamps_ns, tr.values, t_ns)
            self._pubs[topic].publish(to_joint_state(t_ns, tr.names, position, velocity, effort))
        for topic, series in self.arrays.items():
            due = frames_due(series.stamps_ns, t_ns, self._lookahead_ns)
            for i in range(self._sent[topic], due):
                self._pubs[topic].publish(to_message(int(series.stamps_ns[i]), series.entities,
                                                     series.fields, series.values[i]))
            self._sent[topic] = max(self._sent[topic], due)
        if self._end_ns is not None and t_ns >= self._end_ns:
            # exiting destroys the publishers: make sure the last messages were delivered
            for topic, pub in self._pubs.items():
                if not pub.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S)):
                    self.get_logger().warning(f"{topic}: last messages not acknowledged "
                                              f"within {ACK_TIMEOUT_S} s")
            self.done = True


def main(args: list[str] | None = None) -> int:
    return run(BagPlayer, NODE_NAME, args)


if __name__ == "__main__":
    sys.exit(main())
