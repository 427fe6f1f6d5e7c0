"""Sim-time stamps read straight from a message's CDR bytes, without deserializing it.

For subscriptions with ``raw=True`` that only need the step a message belongs to: the
recorder (every topic it writes) and the plant (the lock-step participants it only counts,
never reads). The layouts are the graph's conventions: a JointState's ``header.stamp`` or a
Clock's ``clock`` first, and a Float64MultiArray stamped in ``data[0]`` (seconds) with
``layout.data_offset == 1`` (:mod:`neuromuscular_common.stamped_array`).
"""
from __future__ import annotations

import struct

from .stamped_array import STAMP_OFFSET, seconds_to_ns


def _endian(data: bytes) -> str:
    if len(data) < 4 or data[0] != 0 or data[1] not in (0, 1):
        raise ValueError("not a CDR payload (bad encapsulation header)")
    return "<" if data[1] == 1 else ">"


def cdr_time_ns(data: bytes) -> int:
    """Stamp (ns) of a CDR message whose first field is a ``std_msgs/Header`` or a
    ``builtin_interfaces/Time`` (JointState ``header.stamp``, Clock ``clock``)."""
    if len(data) < 12:
        raise ValueError(f"CDR payload of {len(data)} bytes is too short for a stamp")
    sec, nanosec = struct.unpack_from(_endian(data) + "iI", data, 4)
    return sec * 1_000_000_000 + nanosec


def cdr_array_stamp_ns(data: bytes) -> int:
    """Stamp (ns) of a CDR ``Float64MultiArray`` following the stamped convention:
    ``data[0]`` seconds with ``layout.data_offset == 1`` (ValueError otherwise)."""
    end = _endian(data)
    u32 = struct.Struct(end + "I")
    pos = 4  # CDR alignment is relative to the end of the 4-byte encapsulation header

    def align(p: int, n: int) -> int:
        return p + (-(p - 4) % n)

    def read_u32(p: int) -> tuple[int, int]:
        p = align(p, 4)
        return u32.unpack_from(data, p)[0], p + 4

    try:
        ndims, pos = read_u32(pos)
        for _ in range(ndims):
            length, pos = read_u32(pos)  # label (length includes the NUL)
            pos += length
            _, pos = read_u32(pos)       # size
            _, pos = read_u32(pos)       # stride
        data_offset, pos = read_u32(pos)
        count, pos = read_u32(pos)
        if data_offset != STAMP_OFFSET or count < STAMP_OFFSET:
            raise ValueError(f"Float64MultiArray is not stamped (data_offset={data_offset}, "
                             f"{count} data elements)")
        pos = align(pos, 8)
        (seconds,) = struct.unpack_from(end + "d", data, pos)
    except struct.error as exc:
        raise ValueError(f"truncated Float64MultiArray CDR payload: {exc}") from None
    return seconds_to_ns(seconds)
