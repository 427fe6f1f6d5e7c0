"""The one layout convention for muscle-, afferent- and segment-space vectors.

Every ``std_msgs/Float64MultiArray`` on the graph is a stamped, labelled 2-D table:

* ``layout.dim[0]``: ``label`` = the entity names, comma-separated (muscles, segments...),
  ``size`` = number of entities, ``stride`` = entities x fields;
* ``layout.dim[1]``: ``label`` = the field names, comma-separated, ``size`` = number of
  fields, ``stride`` = number of fields;
* ``layout.data_offset`` = 1 and ``data[0]`` = the sim time of the step, in seconds;
* ``data[1:]`` = the values, row-major (entity-major): ``values[i, j]`` is field j of entity i;
* on the graph, ``layout.dim[2]`` (size 1) names the run the message belongs to
  (:mod:`neuromuscular_common.run_identity`); a table without it reads the same.

This module is ROS-agnostic in its core (:class:`StampedArray`) and converts to and from the
message only in :func:`to_message` / :func:`from_message`, so the same code reads arrays out of
live subscriptions and out of bags deserialized with ``rosbags``.
"""
from __future__ import annotations

import array
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

STAMP_OFFSET = 1  #: number of padding elements before the values (the stamp)


def seconds_to_ns(seconds: float) -> int:
    """Sim time in seconds (as carried in ``data[0]``) to integer nanoseconds."""
    return int(round(float(seconds) * 1e9))


def ns_to_seconds(stamp_ns: int) -> float:
    """Integer nanoseconds to seconds (float64)."""
    return stamp_ns * 1e-9


def column_table(*columns: np.ndarray) -> np.ndarray:
    """The entity x field table (n, m) whose column j is ``columns[j]`` (each shape (n,)).

    The values of ``np.column_stack(columns)`` (float64) without its per-call overhead, which
    counts at one table per topic per step; the result is a transposed (column-major) view.
    """
    return np.array(columns, dtype=np.float64).T


@dataclass(frozen=True)
class StampedArray:
    """A labelled entity x field table at one sim time.

    Attributes:
        stamp_ns: sim time of the step, integer nanoseconds.
        entities: names of the rows (e.g. muscle names), length n.
        fields: names of the columns (e.g. ``force``), length m.
        values: float64 array, shape (n, m).
    """

    stamp_ns: int
    entities: tuple[str, ...]
    fields: tuple[str, ...]
    values: np.ndarray

    def column(self, field: str) -> np.ndarray:
        """The values of one field for every entity, shape (n,)."""
        try:
            j = self.fields.index(field)
        except ValueError:
            raise KeyError(f"field {field!r} not in array fields {list(self.fields)}") from None
        return self.values[:, j]

    def row(self, entity: str) -> np.ndarray:
        """The values of every field for one entity, shape (m,)."""
        try:
            i = self.entities.index(entity)
        except ValueError:
            raise KeyError(f"entity {entity!r} not in array entities {list(self.entities)}") from None
        return self.values[i, :]


def _join(names: Sequence[str], what: str) -> str:
    for n in names:
        if "," in n or not n:
            raise ValueError(f"{what} name {n!r} must be non-empty and contain no comma")
    return ",".join(names)


def fill_message(msg: Any, stamp_ns: int, entities: Sequence[str], fields: Sequence[str],
                 values: np.ndarray) -> Any:
    """Fill a ``Float64MultiArray`` (or any object with its attributes) with the convention.

    Args:
        msg: a ``std_msgs.msg.Float64MultiArray`` instance whose ``layout.dim`` holds two
            ``MultiArrayDimension`` entries (see :func:`to_message`).
        values: shape (len(entities), len(fields)).
    """
    values = np.asarray(values, dtype=np.float64)
    n, m = len(entities), len(fields)
    if values.shape != (n, m):
        raise ValueError(f"values have shape {values.shape}, expected ({n}, {m}) for "
                         f"entities {list(entities)} x fields {list(fields)}")
    d0, d1 = msg.layout.dim[:2]
    d0.label, d0.size, d0.stride = _join(entities, "entity"), n, n * m
    d1.label, d1.size, d1.stride = _join(fields, "field"), m, m
    msg.layout.data_offset = STAMP_OFFSET
    msg.data = _stamped_data(stamp_ns, values)
    return msg


def _stamped_data(stamp_ns: int, values: np.ndarray) -> array.array:
    """[stamp s, values row-major] as array('d'): the message setter takes it without a
    per-element check, which matters at 1000 messages per second."""
    flat = np.empty(STAMP_OFFSET + values.size)
    flat[0] = ns_to_seconds(stamp_ns)
    flat[1:] = values.ravel()
    data = array.array("d")
    data.frombytes(flat.tobytes())
    return data


def to_message(stamp_ns: int, entities: Sequence[str], fields: Sequence[str],
               values: np.ndarray) -> Any:
    """Build a ``std_msgs/Float64MultiArray`` following the convention (needs std_msgs)."""
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension

    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(), MultiArrayDimension()]
    return fill_message(msg, stamp_ns, entities, fields, values)


def from_message(msg: Any, topic: str = "?") -> StampedArray:
    """Read a ``Float64MultiArray`` (rclpy or rosbags object) following the convention.

    Raises:
        ValueError: naming ``topic`` when the layout does not follow the convention.
    """
    dims = list(msg.layout.dim)
    if len(dims) == 3 and int(dims[2].size) == 1:
        dims = dims[:2]   # the run dimension (neuromuscular_common.run_identity)
    if len(dims) != 2 or msg.layout.data_offset != STAMP_OFFSET:
        raise ValueError(f"{topic}: Float64MultiArray does not follow the stamped layout "
                         f"(need 2 dims (a third of size 1: the run) and "
                         f"data_offset={STAMP_OFFSET}, got {len(msg.layout.dim)} dims and "
                         f"data_offset={msg.layout.data_offset})")
    n, m = int(dims[0].size), int(dims[1].size)
    data = np.asarray(msg.data, dtype=np.float64)
    if data.size != STAMP_OFFSET + n * m:
        raise ValueError(f"{topic}: {data.size} data elements, layout says {STAMP_OFFSET}+{n}x{m}")
    entities = tuple(dims[0].label.split(",")) if n else ()
    fields = tuple(dims[1].label.split(",")) if m else ()
    if len(entities) != n or len(fields) != m:
        raise ValueError(f"{topic}: layout labels {dims[0].label!r}/{dims[1].label!r} do not "
                         f"match sizes {n}x{m}")
    return StampedArray(seconds_to_ns(data[0]), entities, fields, data[1:].reshape(n, m))


class ArrayMessage:
    """One reusable ``Float64MultiArray`` for a publisher whose entities and fields never
    change: the layout (the labels) is filled once, :meth:`fill` replaces the stamp and the
    values only. The message equals :func:`to_message`'s for the same arguments; rclpy
    serializes on ``publish``, so the object can be refilled for the next step."""

    def __init__(self, entities: Sequence[str], fields: Sequence[str]) -> None:
        self.fields = tuple(fields)
        self.shape = (len(entities), len(fields))
        self.msg = to_message(0, entities, fields, np.zeros(self.shape))

    def fill(self, stamp_ns: int, values: np.ndarray) -> Any:
        values = np.asarray(values, dtype=np.float64)
        if values.shape != self.shape:
            raise ValueError(f"values have shape {values.shape}, expected {self.shape}")
        self.msg.data = _stamped_data(stamp_ns, values)
        return self.msg
