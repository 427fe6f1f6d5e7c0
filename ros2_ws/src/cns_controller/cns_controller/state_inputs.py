"""The CNS nodes' inputs of a step: /joint_states(k), and /reference/joint_states(k) when the
reference comes from a topic (a bag player) rather than the node's own generator."""
from __future__ import annotations

from typing import Any, Callable, Optional

from sensor_msgs.msg import JointState

from neuromuscular_common import topics
from neuromuscular_common.joint_state import JointSample, from_joint_state
from neuromuscular_common.step_sync import StepAssembler


class StateAndReference:
    """Subscribes ``node`` to the step's joint-space inputs and calls
    ``on_step(stamp_ns, state, reference)`` once both (or the state alone) have arrived;
    ``reference`` is None without ``from_topic``. Mismatched joint names set ``node.error``."""

    def __init__(self, node: Any, from_topic: bool, qos: Any,
                 on_step: Callable[[int, JointSample, Optional[JointSample]], None]) -> None:
        self._node, self._on_step = node, on_step
        self.from_topic = from_topic
        required = [topics.JOINT_STATES] + ([topics.REFERENCE_JOINT_STATES] if from_topic else [])
        self._inputs = StepAssembler(required, self._complete)
        for topic in required:
            node.create_subscription(JointState, topic,
                                     lambda msg, t=topic: self._received(t, msg), qos)

    def _received(self, topic: str, msg: JointState) -> None:
        sample = from_joint_state(msg, topic)
        self._inputs.add(topic, sample.stamp_ns, sample)

    def _complete(self, stamp_ns: int, inputs: dict) -> None:
        state = inputs[topics.JOINT_STATES]
        reference = inputs.get(topics.REFERENCE_JOINT_STATES)
        if reference is not None and reference.names != state.names:
            self._node.error = (f"{topics.REFERENCE_JOINT_STATES}: joints {list(reference.names)} "
                                f"do not match {topics.JOINT_STATES} joints {list(state.names)}")
            return
        self._on_step(stamp_ns, state, reference)
