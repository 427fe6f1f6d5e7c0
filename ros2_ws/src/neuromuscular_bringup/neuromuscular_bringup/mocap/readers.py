"""Capture files into a :class:`~.recording.MarkerRecording` (metres, recording frame, NaN gaps).

* C3D (what Vicon Nexus writes), read with ``ezc3d``: POINT:LABELS, POINT:RATE,
  POINT:UNITS (mm when absent, the C3D default); a point whose residual is negative is missing
  (ezc3d gives NaN). ANALOG channels (with their SCALE/OFFSET already applied by ezc3d) at
  ANALOG:RATE. Frame numbers: the header's first frame (1-based, as Vicon numbers them) on.
* TRC (OpenSim's marker text, tab- or comma-separated): the 5-line header (PathFileType;
  the DataRate... names; their values; Frame#, Time, marker names every third column; X1 Y1
  Z1...), then one row per frame; an empty or NaN field is missing. Units from the header.
* rosbag2 bags of ``mocap4r2_msgs/msg/Markers`` (:mod:`.mocap4r2`): translation in metres,
  each message one frame; rows are placed by ``frame_number`` (a dropped frame or a marker
  absent from a message is a gap); the rate from the median of Δstamp/Δframe_number.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np

from .mocap4r2 import MARKERS_TYPE, marker_key, mocap4r2_typestore
from .recording import AnalogRecording, MarkerRecording, MocapError, unit_scale

FORMATS = ("c3d", "trc", "bag")


def detect_format(path: Path) -> str:
    """'c3d', 'trc' or 'bag' from the path (a directory with metadata.yaml, .mcap, .db3: bag)."""
    suffix = path.suffix.lower()
    if path.is_dir() or suffix in (".mcap", ".db3"):
        return "bag"
    if suffix in (".c3d", ".trc"):
        return suffix[1:]
    raise MocapError(f"{path}: unknown capture format {suffix!r} (expected .c3d, .trc or a "
                     "rosbag2 bag of mocap4r2_msgs/msg/Markers)")


def read_recording(path: str | Path, fmt: str | None = None, topic: str | None = None) -> MarkerRecording:
    """Read any supported capture (format from the suffix unless ``fmt``)."""
    path = Path(path)
    if not path.exists():
        raise MocapError(f"{path}: no such capture file")
    fmt = fmt or detect_format(path)
    if fmt == "c3d":
        return read_c3d(path)
    if fmt == "trc":
        return read_trc(path)
    if fmt == "bag":
        return read_mocap4r2_bag(path, topic)
    raise MocapError(f"{path}: format {fmt!r} is not one of {list(FORMATS)}")


# ----------------------------------------------------------------------------- C3D

def _param(params: dict, group: str, name: str, default: Any = None) -> Any:
    try:
        return params[group][name]["value"]
    except KeyError:
        return default


def _c3d_size_check(path: Path) -> None:
    """Refuse a truncated C3D, which ezc3d reads silently as fewer frames: the 512-byte header
    gives the points, analog samples per frame, first and last frame, the scale (negative:
    float32 data) and the data start block, so the data's size is known (C3D.org format)."""
    import struct

    data = path.read_bytes()
    if len(data) < 512 or data[1] != 0x50:
        raise MocapError(f"{path}: not a C3D file (no 0x50 key in the header's second byte)")
    param_block = data[0]
    proc_at = (param_block - 1) * 512 + 3
    endian = ">" if proc_at < len(data) and data[proc_at] == 86 else "<"   # 86: MIPS
    points, analog, first, last = struct.unpack_from(endian + "HHHH", data, 2)
    (scale,) = struct.unpack_from(endian + "f", data, 12)
    (start,) = struct.unpack_from(endian + "H", data, 16)
    if last == 0xFFFF or last < first or start < 1:
        return                                   # long files keep the count in POINT:FRAMES
    frames = last - first + 1
    need = (start - 1) * 512 + frames * (4 * points + analog) * (4 if scale < 0 else 2)
    if len(data) < need:
        raise MocapError(f"{path}: truncated C3D: the header announces {frames} frames of "
                         f"{points} markers and {analog} analog samples ({need} bytes), the "
                         f"file has {len(data)} bytes")


def read_c3d(path: str | Path) -> MarkerRecording:
    """A C3D file (module docstring); :class:`MocapError` naming the file if ezc3d cannot
    read it or the POINT section is unusable."""
    import ezc3d

    path = Path(path)
    try:
        _c3d_size_check(path)
    except OSError as exc:
        raise MocapError(f"{path}: cannot read: {exc}") from None
    try:
        c = ezc3d.c3d(str(path), extract_forceplat_data=False)
    except Exception as exc:  # noqa: BLE001 - ezc3d raises OSError/RuntimeError on bad files
        raise MocapError(f"{path}: not a readable C3D file: {exc}") from None
    params = c["parameters"]
    labels = tuple(str(s).strip() for s in (_param(params, "POINT", "LABELS") or []))
    points = np.asarray(c["data"]["points"], dtype=np.float64)
    if not labels or points.ndim != 3 or points.shape[1] != len(labels) or points.shape[2] == 0:
        raise MocapError(f"{path}: the C3D has no marker data (POINT:LABELS {len(labels)}, "
                         f"points {points.shape})")
    if len(set(labels)) != len(labels):
        dup = sorted({l for l in labels if labels.count(l) > 1})
        raise MocapError(f"{path}: duplicate marker labels {dup}")
    rate = float(np.atleast_1d(_param(params, "POINT", "RATE", [c["header"]["points"]["frame_rate"]]))[0])
    if not rate > 0:
        raise MocapError(f"{path}: POINT:RATE {rate} is not a positive frame rate")
    units = (list(_param(params, "POINT", "UNITS", ["mm"])) or ["mm"])[0]
    scale = unit_scale(units, f"{path}: POINT:UNITS")
    positions = np.transpose(points[:3], (2, 1, 0)) * scale          # (T, n, 3)
    first = int(c["header"]["points"]["first_frame"]) + 1
    frames = np.arange(first, first + positions.shape[0])
    analog = None
    a_labels = tuple(str(s).strip() for s in (_param(params, "ANALOG", "LABELS") or []))
    a_data = np.asarray(c["data"]["analogs"], dtype=np.float64)
    if a_labels and a_data.ndim == 3 and a_data.shape[1] == len(a_labels) and a_data.shape[2]:
        a_rate = float(np.atleast_1d(_param(params, "ANALOG", "RATE", [0.0]))[0])
        if not a_rate > 0:
            raise MocapError(f"{path}: ANALOG:RATE {a_rate} is not a positive rate")
        a_units = list(_param(params, "ANALOG", "UNITS", []) or [])
        a_units += [""] * (len(a_labels) - len(a_units))
        analog = AnalogRecording(a_labels, a_rate, a_data[0].T.copy(),
                                 tuple(str(u) for u in a_units[:len(a_labels)]))
    return MarkerRecording(path, labels, rate, positions, frames, analog, scale)


# ----------------------------------------------------------------------------- TRC

def _trc_rows(path: Path) -> list[list[str]]:
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise MocapError(f"{path}: cannot read: {exc}") from None
    lines = text.splitlines()
    if not lines or not lines[0].startswith("PathFileType"):
        raise MocapError(f"{path}: not a TRC file (line 1 does not start with 'PathFileType')")
    delimiter = "\t" if "\t" in lines[0] else ","
    return [[f.strip() for f in row] for row in csv.reader(lines, delimiter=delimiter)]


def read_trc(path: str | Path) -> MarkerRecording:
    """An OpenSim TRC file (module docstring); errors name the file and the line."""
    path = Path(path)
    rows = _trc_rows(path)
    if len(rows) < 5:
        raise MocapError(f"{path}: a TRC needs 5 header lines, the file has {len(rows)} lines")
    keys, values = rows[1], rows[2]
    header = {k: v for k, v in zip(keys, values) if k}
    for key in ("DataRate", "NumMarkers", "Units"):
        if key not in header:
            raise MocapError(f"{path}: line 2-3: the TRC header has no {key} (keys: "
                             f"{[k for k in keys if k]})")
    try:
        rate = float(header["DataRate"])
        n_markers = int(float(header["NumMarkers"]))
    except ValueError:
        raise MocapError(f"{path}: line 3: DataRate {header['DataRate']!r} / NumMarkers "
                         f"{header['NumMarkers']!r} are not numbers") from None
    if not (rate > 0 and math.isfinite(rate)):
        raise MocapError(f"{path}: line 3: DataRate {rate} is not a positive rate")
    scale = unit_scale(header["Units"], f"{path}: line 3: Units")
    names_row = rows[3]
    if len(names_row) < 2 or names_row[0] != "Frame#":
        raise MocapError(f"{path}: line 4 must start with 'Frame#', 'Time' and the marker names")
    labels = tuple(names_row[2 + 3 * i] if 2 + 3 * i < len(names_row) else ""
                   for i in range(n_markers))
    if any(not l for l in labels):
        raise MocapError(f"{path}: line 4 names {sum(1 for l in labels if l)} markers, "
                         f"NumMarkers says {n_markers}")
    if len(set(labels)) != len(labels):
        raise MocapError(f"{path}: duplicate marker labels {sorted({l for l in labels if labels.count(l) > 1})}")
    width = 2 + 3 * n_markers
    frames, data = [], []
    for lineno, row in enumerate(rows[5:], start=6):
        if not any(row):
            continue
        fields = row[:width] + [""] * max(0, width - len(row))
        if any(f for f in row[width:]):
            raise MocapError(f"{path}: line {lineno}: {len([f for f in row if f])} values, more "
                             f"than Frame#, Time and {n_markers} markers × 3")
        try:
            frames.append(int(float(fields[0])))
            data.append([float(f) if f else math.nan for f in fields[2:]])
        except ValueError as exc:
            raise MocapError(f"{path}: line {lineno}: not a number: {exc}") from None
    if not data:
        raise MocapError(f"{path}: no frame rows after the header")
    positions = np.array(data, dtype=np.float64).reshape(len(data), n_markers, 3) * scale
    return MarkerRecording(path, labels, rate, positions, np.array(frames, dtype=np.int64),
                           None, scale)


# ----------------------------------------------------------------------------- mocap4r2 bags

def read_mocap4r2_bag(path: str | Path, topic: str | None = None) -> MarkerRecording:
    """A rosbag2 bag with a ``mocap4r2_msgs/msg/Markers`` topic (module docstring).

    ``topic``: which one, if the bag has several (default: the only one)."""
    from ..bag_io import BagError, deserialize_cdr, open_bag

    path = Path(path)
    try:
        bag = open_bag(path)
    except BagError as exc:
        raise MocapError(str(exc)) from None
    candidates = [t for t, m in bag.msgtypes.items() if m == MARKERS_TYPE]
    if topic is None:
        if len(candidates) != 1:
            raise MocapError(f"{path}: expected one {MARKERS_TYPE} topic, found "
                             f"{candidates or 'none'} (topics: {dict(bag.msgtypes)}); name it with --topic")
        topic = candidates[0]
    elif topic not in candidates:
        raise MocapError(f"{path}: topic {topic} is not a {MARKERS_TYPE} topic (those: {candidates})")
    store = mocap4r2_typestore()
    msgs = []
    for i, (stamp, data) in enumerate(bag.raw[topic]):
        try:
            msgs.append(deserialize_cdr(store, data, MARKERS_TYPE))
        except Exception as exc:  # noqa: BLE001
            raise MocapError(f"{path}: {topic}: message {i} does not decode as {MARKERS_TYPE}: "
                             f"{exc}") from None
    if not msgs:
        raise MocapError(f"{path}: {topic} holds no message")
    msgs.sort(key=lambda m: int(m.frame_number))
    numbers = np.array([int(m.frame_number) for m in msgs], dtype=np.int64)
    if np.any(np.diff(numbers) == 0):
        k = int(np.nonzero(np.diff(numbers) == 0)[0][0])
        raise MocapError(f"{path}: {topic}: frame_number {numbers[k]} appears twice")
    stamps = np.array([m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec for m in msgs],
                      dtype=np.int64)
    if len(msgs) < 2:
        raise MocapError(f"{path}: {topic}: one frame only, no frame rate")
    period = np.median(np.diff(stamps) / np.diff(numbers)) * 1e-9
    if not period > 0:
        raise MocapError(f"{path}: {topic}: header stamps do not increase with frame_number")
    labels: list[str] = []
    for m in msgs:
        for mk in m.markers:
            key = marker_key(mk)
            if key not in labels:
                labels.append(key)
    frames = np.arange(numbers[0], numbers[-1] + 1)
    positions = np.full((frames.size, len(labels), 3), np.nan)
    col = {l: j for j, l in enumerate(labels)}
    for m, n in zip(msgs, numbers):
        for mk in m.markers:
            p = mk.translation
            positions[n - numbers[0], col[marker_key(mk)]] = (p.x, p.y, p.z)
    rate = float(f"{1.0 / period:.9g}")  # 100 Hz, not 99.99999999999997
    return MarkerRecording(path, tuple(labels), rate, positions, frames)
