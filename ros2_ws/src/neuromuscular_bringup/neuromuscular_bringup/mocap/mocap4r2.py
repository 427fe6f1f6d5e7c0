"""``mocap4r2_msgs`` (the mocap4r2 Vicon driver's messages) for rosbags, from their message definitions (mocap4r2; P 2.2).

The definitions are registered in a rosbags typestore with ``get_types_from_msg``, so bags
recorded from the driver open without the package installed.
"""
from __future__ import annotations

from typing import Any

MARKERS_TYPE = "mocap4r2_msgs/msg/Markers"
MARKER_TYPE = "mocap4r2_msgs/msg/Marker"

#: as the mocap4r2 driver defines them (translation in metres).
MARKERS_MSG = """std_msgs/Header header
uint32 frame_number
mocap4r2_msgs/Marker[] markers
"""
MARKER_MSG = """int8 USE_NAME=0
int8 USE_INDEX=1
int8 USE_BOTH=2
int8 id_type
int32 marker_index
string marker_name
geometry_msgs/Point translation
"""
USE_NAME, USE_INDEX, USE_BOTH = 0, 1, 2


def mocap4r2_typestore() -> Any:
    """A ROS 2 Jazzy rosbags typestore with Markers and Marker registered (a new one per call)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    types: dict = {}
    types.update(get_types_from_msg(MARKER_MSG, MARKER_TYPE))
    types.update(get_types_from_msg(MARKERS_MSG, MARKERS_TYPE))
    store.register(types)
    return store


def marker_key(marker: Any) -> str:
    """The label of one Marker: its name (USE_NAME, USE_BOTH with a name), else
    ``marker_<index>`` (USE_INDEX, or an empty name)."""
    name = str(marker.marker_name)
    if marker.id_type != USE_INDEX and name:
        return name
    return f"marker_{int(marker.marker_index)}"
