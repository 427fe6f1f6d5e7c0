"""What a bag must hold beyond decoding, checked before it is used (ROS-free).

* :func:`load_reference`: the JointState trajectories a replay plays (``nmloop replay`` checks
  them before any process starts; the ``bag_player`` node loads them the same way). Each topic
  must be in the bag, be ``sensor_msgs/msg/JointState``, hold at least one message, keep its
  joint names, have strictly increasing stamps and finite values; otherwise a
  :class:`~neuromuscular_bringup.bag_io.BagError` names the bag, the topic and the first bad
  message (index and stamp).
* :func:`bag_warnings`: the same stamp and value checks on every topic of a run's bag, as
  warnings (``nmloop report`` prints them and still draws the bag: a run that diverged is
  worth seeing).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from neuromuscular_common import topics

from .bag_io import (ArraySeries, BagContents, BagError, BagSource, JointSeries, open_bag,
                     read_arrays, read_joint_states)
from .resample import check_samples


@dataclass(frozen=True)
class Trajectory:
    """One topic's samples: stamps (T,) int ns; values (T, 3, n) = position, velocity, effort."""

    names: tuple[str, ...]
    stamps_ns: np.ndarray
    values: np.ndarray


def _fields(series: JointSeries | ArraySeries) -> dict[str, np.ndarray]:
    if isinstance(series, JointSeries):
        return {"position": series.position, "velocity": series.velocity, "effort": series.effort}
    return {f: series.values[:, :, i] for i, f in enumerate(series.fields)}


def series_problem(series: JointSeries | ArraySeries) -> str | None:
    """Why a topic's samples cannot be interpolated (stamps not strictly increasing, a
    non-finite value; naming the first bad index and its stamp), or None."""
    try:
        check_samples(series.stamps_ns, _fields(series))
    except ValueError as exc:
        return str(exc)
    return None


def load_reference(source: BagSource, topic_names: Sequence[str]) -> dict[str, Trajectory]:
    """The JointState trajectories of ``topic_names`` in a bag, validated (see the module
    docstring); raises :class:`BagError` naming the bag, topic and first bad message."""
    bag = source if isinstance(source, BagContents) else open_bag(source)
    out = {}
    for topic in topic_names:
        bag.require_messages(topic)
        series = read_joint_states(bag, topic)
        problem = series_problem(series)
        if problem:
            raise BagError(f"{bag.path}: topic {topic}: {problem}")
        out[topic] = Trajectory(series.names, series.stamps_ns,
                                np.stack([series.position, series.velocity, series.effort],
                                         axis=1))
    return out


def bag_warnings(bag: BagContents) -> list[str]:
    """One line per topic of the bag whose stamps are not strictly increasing or that holds a
    non-finite value (JointState and stamped Float64MultiArray topics; others are skipped)."""
    lines = []
    for topic, msgtype in sorted(bag.msgtypes.items()):
        if not bag.has_messages(topic):
            continue
        if msgtype == topics.JOINT_STATE_TYPE:
            series: JointSeries | ArraySeries = read_joint_states(bag, topic)
        elif msgtype == topics.ARRAY_TYPE:
            series = read_arrays(bag, topic)
        else:
            continue
        problem = series_problem(series)
        if problem:
            lines.append(f"{bag.path}: topic {topic}: {problem}")
    return lines
