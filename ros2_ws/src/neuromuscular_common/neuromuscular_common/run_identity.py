"""Which run a message belongs to: the run id every graph message carries, and its check.

Every message a graph node publishes says which run made it, so that a node never uses a
message of another run (another graph on the same ROS domain, a stray publisher):

* ``sensor_msgs/JointState``: ``header.frame_id`` = the run id (the graph's joint states
  have no frame of their own);
* stamped ``std_msgs/Float64MultiArray`` (:mod:`.stamped_array`): a third layout dimension
  ``layout.dim[2]`` with ``label = "run=<id>"``, ``size = 1``, ``stride = 1`` — the table
  read as a (entities, fields, 1) multi-array, so the data and their count do not change;
* ``rosgraph_msgs/Clock`` has no field for it: a subscriber checks instead that the topic
  has one publisher (the run's plant).

The run id is a node parameter (``run_id``) that nmloop gives every node it starts. A node
started by hand (``run_id`` empty) publishes with an empty run id and adopts the run of the
first message it receives; either way a message of any other run is refused by
:class:`RunCheck`. ROS-free: the same functions read messages of live subscriptions, of bags
(``rosbags``) and CDR bytes of raw subscriptions.
"""
from __future__ import annotations

import struct
from typing import Any, Callable

from .cdr_stamps import _endian  # the one reader of the CDR encapsulation header

#: label prefix of the run dimension of a stamped array
RUN_LABEL_PREFIX = "run="
#: the node parameter every graph node is started with
RUN_ID_PARAMETER = "run_id"
#: what an error shows for a message that carries no run id
NO_RUN = "(none)"
#: what the ROS graph calls a publisher whose node discovery has not named yet
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"


def check_run_id(run_id: str, what: str = f"parameter '{RUN_ID_PARAMETER}'") -> str:
    """A run id is a label: no comma, no whitespace (ValueError naming ``what`` otherwise)."""
    if not isinstance(run_id, str) or any(c in run_id for c in ", \t\n\r"):
        raise ValueError(f"{what} = {run_id!r} must be a string without commas or whitespace")
    return run_id


# -- on messages --------------------------------------------------------------------------
def set_array_run_id(msg: Any, run_id: str) -> Any:
    """Give a stamped Float64MultiArray the run dimension (in place; kept when it is there)."""
    dims = msg.layout.dim
    label = RUN_LABEL_PREFIX + run_id
    if len(dims) == 3:
        if dims[2].label != label:
            dims[2].label = label
        return msg
    from std_msgs.msg import MultiArrayDimension

    msg.layout.dim = [*dims[:2], MultiArrayDimension(label=label, size=1, stride=1)]
    return msg


def array_run_id(msg: Any) -> str | None:
    """The run id of a stamped array message, None when it has no run dimension."""
    dims = msg.layout.dim
    if len(dims) < 3 or not dims[2].label.startswith(RUN_LABEL_PREFIX):
        return None
    return dims[2].label[len(RUN_LABEL_PREFIX):]


def set_joint_state_run_id(msg: Any, run_id: str) -> Any:
    """Write the run id into a JointState's ``header.frame_id`` (in place)."""
    if msg.header.frame_id != run_id:
        msg.header.frame_id = run_id
    return msg


def joint_state_run_id(msg: Any) -> str:
    """The run id of a JointState (its ``header.frame_id``; empty: none)."""
    return msg.header.frame_id


# -- on CDR bytes (raw subscriptions) ----------------------------------------------------
def _cdr_string(data: bytes, pos: int, end: str) -> tuple[str, int]:
    pos += -(pos - 4) % 4
    (length,) = struct.unpack_from(end + "I", data, pos)
    pos += 4
    text = data[pos:pos + max(length - 1, 0)].decode("utf-8", errors="replace")
    return text, pos + length


def cdr_joint_state_run_id(data: bytes) -> str:
    """The run id (``header.frame_id``) of a CDR JointState."""
    try:
        return _cdr_string(data, 12, _endian(data))[0]   # after header.stamp (sec, nanosec)
    except struct.error as exc:
        raise ValueError(f"truncated JointState CDR payload: {exc}") from None


def cdr_array_run_id(data: bytes) -> str | None:
    """The run id of a CDR stamped Float64MultiArray; None when it has no run dimension."""
    end = _endian(data)
    try:
        (ndims,) = struct.unpack_from(end + "I", data, 4)
        pos, label = 8, ""
        for i in range(ndims):
            label, pos = _cdr_string(data, pos, end)
            pos += -(pos - 4) % 4 + 8                 # size, stride (uint32, aligned)
            if i == 2:
                break
    except struct.error as exc:
        raise ValueError(f"truncated Float64MultiArray CDR payload: {exc}") from None
    if ndims < 3 or not label.startswith(RUN_LABEL_PREFIX):
        return None
    return label[len(RUN_LABEL_PREFIX):]


# -- the check ----------------------------------------------------------------------------
class ForeignMessage(Exception):
    """A message of another run (or of a second publisher of a run-less topic): ``str`` names
    the topic and the two runs; :meth:`RunCheck.explain` adds the topic's publishers."""

    def __init__(self, message: str, topic: str) -> None:
        super().__init__(message)
        self.topic = topic


class RunCheck:
    """Accepts the messages of one run and refuses every other.

    Args:
        run_id: this node's run; empty: adopt the run of the first message received (a node
            started by hand), then hold to it.
        publishers_of: ``topic -> [publisher node names]`` (the ROS graph), for the error.
    """

    def __init__(self, run_id: str, publishers_of: Callable[[str], list[str]]) -> None:
        self.run_id = check_run_id(run_id)
        self.expected: str | None = run_id or None
        self._publishers_of = publishers_of

    def check(self, topic: str, run_id: str | None) -> None:
        """Raise :class:`ForeignMessage` unless ``run_id`` (a received message's) is this run's."""
        got = run_id or ""
        if self.expected is None:
            self.expected = got
            return
        if got != self.expected:
            raise ForeignMessage(
                f"{topic}: received a message of another run ({got or NO_RUN!s}; this run is "
                f"{self.expected or NO_RUN}), not used", topic)

    def check_single_publisher(self, topic: str, count: int) -> None:
        """For a topic whose type carries no run id (``/clock``): one publisher, the run's."""
        if count > 1:
            raise ForeignMessage(f"{topic}: {count} publishers on this ROS domain, where a run "
                                 f"has one (another graph is on the domain)", topic)

    def explain(self, exc: ForeignMessage) -> str:
        """The whole error line: the refusal and the topic's publishers."""
        return f"{exc}; publishers of {exc.topic}: {self.describe_publishers(exc.topic)}"

    def publishers_named(self, topic: str) -> bool:
        """Discovery has told the names of all the topic's publishers (a node's name comes
        after its publisher, so a fresh foreign publisher may still be unnamed)."""
        return all(UNKNOWN_NODE not in n for n in self._publishers_of(topic))

    def describe_publishers(self, topic: str) -> str:
        names = self._publishers_of(topic)
        if not names:
            return "none known"
        counts: dict[str, int] = {}
        for n in names:
            counts[n] = counts.get(n, 0) + 1
        return ", ".join(n if c == 1 else f"{n} ({c} nodes of that name)"
                         for n, c in sorted(counts.items()))
