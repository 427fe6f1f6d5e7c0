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


class StateAndLookahead:
    """For a controller that takes its reference frames ahead of the loop (CMC,
    :mod:`.lookahead_reference`): every /reference/joint_states frame goes to
    ``controller.add_reference`` as it arrives; /joint_states(k) is buffered and
    ``on_step(stamp_ns, state, None)`` called, in stamp order, once ``controller.ready(k)``
    (the frames step k needs have arrived). Errors (frames out of order, joint names) set
    ``node.error``."""

    def __init__(self, node: Any, controller: Any, qos: Any,
                 on_step: Callable[[int, JointSample, Optional[JointSample]], None]) -> None:
        self._node, self._controller, self._on_step = node, controller, on_step
        self._states: dict[int, JointSample] = {}
        self._names = tuple(controller.body.joint_names)
        node.create_subscription(JointState, topics.JOINT_STATES, self._on_state, qos)
        node.create_subscription(JointState, topics.REFERENCE_JOINT_STATES, self._on_frame, qos)

    def _on_state(self, msg: JointState) -> None:
        sample = from_joint_state(msg, topics.JOINT_STATES)
        self._states[sample.stamp_ns] = sample
        self._drain()

    def _on_frame(self, msg: JointState) -> None:
        sample = from_joint_state(msg, topics.REFERENCE_JOINT_STATES)
        if sample.names != self._names:
            self._node.error = (f"{topics.REFERENCE_JOINT_STATES}: joints {list(sample.names)} "
                                f"are not the body's {list(self._names)}")
            return
        try:
            self._controller.add_reference(sample)
        except ValueError as exc:
            self._node.error = str(exc)
            return
        self._drain()

    def _drain(self) -> None:
        while self._states and not self._node.error:
            stamp = min(self._states)
            if not self._controller.ready(stamp):
                return
            self._on_step(stamp, self._states.pop(stamp), None)
