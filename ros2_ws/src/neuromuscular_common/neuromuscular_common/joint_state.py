"""Helpers for ``sensor_msgs/JointState`` and ``builtin_interfaces/Time`` stamps.

Joint-space signals are JointState: ``name`` = joint names, ``position`` (rad),
``velocity`` (rad/s), ``effort`` (N m); ``header.stamp`` = sim time of the step.
"""
from __future__ import annotations

import array

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np


def time_to_ns(stamp: Any) -> int:
    """``builtin_interfaces/Time`` (sec, nanosec) to integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def set_time(stamp: Any, stamp_ns: int) -> Any:
    """Write integer nanoseconds into a ``builtin_interfaces/Time`` in place."""
    stamp.sec, stamp.nanosec = divmod(int(stamp_ns), 1_000_000_000)
    return stamp


@dataclass(frozen=True)
class JointSample:
    """A joint-space sample: names, and position/velocity/effort arrays of shape (n,)."""

    stamp_ns: int
    names: tuple[str, ...]
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


def to_joint_state(stamp_ns: int, names: Sequence[str], position: Sequence[float] = (),
                   velocity: Sequence[float] = (), effort: Sequence[float] = ()) -> Any:
    """Build a stamped ``sensor_msgs/JointState`` (needs sensor_msgs)."""
    from sensor_msgs.msg import JointState

    msg = JointState()
    set_time(msg.header.stamp, stamp_ns)
    msg.name = list(names)
    msg.position = _doubles(position)
    msg.velocity = _doubles(velocity)
    msg.effort = _doubles(effort)
    return msg


def _doubles(values: Sequence[float]) -> array.array:
    """array('d'): accepted by the message setters without a per-element check."""
    data = array.array("d")
    data.frombytes(np.asarray(values, dtype=np.float64).tobytes())
    return data


def from_joint_state(msg: Any, topic: str = "?") -> JointSample:
    """Read a JointState (rclpy or rosbags object) into a :class:`JointSample`.

    Missing position/velocity/effort arrays read as zeros; a length that differs from the
    number of names raises ``ValueError`` naming the topic.
    """
    names = tuple(msg.name)
    n = len(names)

    def arr(values: Any, what: str) -> np.ndarray:
        a = np.asarray(values, dtype=np.float64)
        if a.size == 0:
            return np.zeros(n)
        if a.size != n:
            raise ValueError(f"{topic}: JointState has {n} names but {a.size} {what} values")
        return a

    return JointSample(time_to_ns(msg.header.stamp), names, arr(msg.position, "position"),
                       arr(msg.velocity, "velocity"), arr(msg.effort, "effort"))


class JointStateMessage:
    """One reusable ``sensor_msgs/JointState`` for a publisher of fixed joint names: the names
    are set once, :meth:`fill` replaces the stamp and the arrays (the message equals
    :func:`to_joint_state`'s; rclpy serializes on ``publish``, so it can be refilled)."""

    def __init__(self, names: Sequence[str]) -> None:
        self.msg = to_joint_state(0, names)

    def fill(self, stamp_ns: int, position: Sequence[float] = (), velocity: Sequence[float] = (),
             effort: Sequence[float] = ()) -> Any:
        set_time(self.msg.header.stamp, stamp_ns)
        self.msg.position = _doubles(position)
        self.msg.velocity = _doubles(velocity)
        self.msg.effort = _doubles(effort)
        return self.msg
