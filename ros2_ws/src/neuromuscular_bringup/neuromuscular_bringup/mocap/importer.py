"""``nmloop import FILE --mapping MAP --out BAG``: a capture into the project's marker bag.

Steps (issue items 1, 3, 4):

1. read the capture (:mod:`.readers`: C3D, TRC or a mocap4r2 bag) in metres, its frame;
2. per model marker of the mapping, the recorded marker (or the mean of several);
3. fill gaps up to ``max_gap_s`` (:mod:`.gaps`; longer ones: an error naming marker and frames);
4. the frame transform (P 2.12-2.13, :mod:`.frames`), then the mapping's per-frame
   registration of a segment, if it has one (:func:`.frames.register_frames`);
5. write a rosbag2 bag (``bag_io.BagWriter``) with

   * ``/mocap/markers`` (``topics.MOCAP_MARKERS``): one stamped ``Float64MultiArray`` per
     frame, model markers × [x, y, z], m, model frame, stamp = frame index / rate (frame 0 at
     t = 0; bag time = stamp);
   * ``/mocap/emg`` (``topics.MOCAP_EMG``), when the mapping names EMG channels and the
     capture has them: one array per analog sample, channels × [emg], the recorded values
     (V) unprocessed, at the analog rate (sample 0 at t = 0, with marker frame 0).

A summary (source, rates, mapping, the gaps filled) is returned and written next to the bag
as ``<BAG>.import.yaml``.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from neuromuscular_common import topics

from ..bag_io import BagError, BagWriter, serialize_stamped_array
from .frames import register_frames
from .gaps import describe, fill_gaps
from .mapping import MarkerMapping, load_mapping
from .readers import detect_format, read_recording
from .recording import UNITS_TO_M, MarkerRecording, MocapError

MARKER_FIELDS = ("x", "y", "z")
EMG_FIELDS = ("emg",)


@dataclass(frozen=True)
class ImportedMarkers:
    """The model-frame result of a mapping applied to a recording.

    Attributes:
        names: model marker names (the mapping's order), length m.
        rate_hz: frame rate; times: k / rate_hz.
        positions_m: (T, m, 3), m, model frame, no NaN.
        gaps_filled: human-readable description of each gap filled.
        registration_rms_m: (T,) the registered markers' RMS distance to their targets, m
            (empty without a registration).
        emg_names / emg_rate_hz / emg: the EMG channels (C,), their rate and (S, C) values.
    """

    names: tuple[str, ...]
    rate_hz: float
    positions_m: np.ndarray
    gaps_filled: tuple[str, ...] = ()
    emg_names: tuple[str, ...] = ()
    emg_rate_hz: float = 0.0
    emg: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    registration_rms_m: np.ndarray = field(default_factory=lambda: np.zeros(0))


def model_markers(recording: MarkerRecording, mapping: MarkerMapping) -> ImportedMarkers:
    """Apply ``mapping`` to ``recording`` (steps 2-4 of the module docstring)."""
    positions = recording.positions_m
    if mapping.units is not None:
        positions = positions * (UNITS_TO_M[mapping.units] / recording.length_scale)
    names = tuple(mapping.markers)
    columns = []
    for name in names:
        idx = [recording.index(s) for s in mapping.markers[name]]
        columns.append(positions[:, idx].mean(axis=1))   # NaN if any source is missing
    raw = np.stack(columns, axis=1)
    labels = [n if mapping.markers[n] == (n,) else f"{n} (recorded {'+'.join(mapping.markers[n])})"
              for n in names]
    max_frames = int(math.floor(mapping.max_gap_s * recording.rate_hz + 1e-9))
    filled, gaps = fill_gaps(raw, labels, max_frames, recording.frame_numbers,
                             recording.rate_hz, str(recording.source))
    emg_names: tuple[str, ...] = ()
    emg = np.zeros((0, 0))
    emg_rate = 0.0
    if mapping.emg:
        if recording.analog is None:
            raise MocapError(f"{recording.source}: the mapping {mapping.path} names EMG channels "
                             f"{list(mapping.emg)} but the capture has no analog data")
        a = recording.analog
        missing = [c for c in mapping.emg.values() if c not in a.labels]
        if missing:
            raise MocapError(f"{recording.source}: no analog channel {missing} (channels: "
                             f"{', '.join(a.labels)})")
        emg_names = tuple(mapping.emg)
        emg = a.values[:, [a.labels.index(c) for c in mapping.emg.values()]]
        emg_rate = a.rate_hz
        if not np.all(np.isfinite(emg)):
            raise MocapError(f"{recording.source}: EMG channels hold NaN/inf samples")
    positions, registration = mapping.frame.apply(filled), np.zeros(0)
    if mapping.register:
        positions, registration = register_frames(positions, names, mapping.register,
                                                  mapping.register_method)
    return ImportedMarkers(names, recording.rate_hz, positions,
                           tuple(describe(g, recording.frame_numbers, recording.rate_hz) for g in gaps),
                           emg_names, emg_rate, emg, registration)


def write_marker_bag(out: str | Path, data: ImportedMarkers, storage: str = "mcap") -> dict[str, int]:
    """Write ``data`` as the marker bag (module docstring, step 5); returns message counts."""
    bag_topics = {topics.MOCAP_MARKERS: topics.ARRAY_TYPE}
    if data.emg_names:
        bag_topics[topics.MOCAP_EMG] = topics.ARRAY_TYPE
    with BagWriter(out, bag_topics, storage) as writer:
        for k in range(data.positions_m.shape[0]):
            stamp = int(round(k * 1e9 / data.rate_hz))
            writer.write(topics.MOCAP_MARKERS, stamp,
                         serialize_stamped_array(stamp, data.names, MARKER_FIELDS, data.positions_m[k]))
        for k in range(data.emg.shape[0] if data.emg_names else 0):
            stamp = int(round(k * 1e9 / data.emg_rate_hz))
            writer.write(topics.MOCAP_EMG, stamp,
                         serialize_stamped_array(stamp, data.emg_names, EMG_FIELDS, data.emg[k][:, None]))
        return dict(writer.counts)


def import_capture(source: str | Path, mapping: MarkerMapping | str | Path, out: str | Path,
                   storage: str = "mcap", max_gap_s: float | None = None,
                   fmt: str | None = None) -> dict:
    """Steps 1-5: read ``source``, apply the mapping, write the bag ``out`` and
    ``<out>.import.yaml``; returns the summary written there.

    ``max_gap_s`` overrides the mapping's gaps/max_gap_s. Raises :class:`MocapError`
    (a bad file, mapping or gap) or :class:`~neuromuscular_bringup.bag_io.BagError`
    (``out`` exists) before anything is written."""
    source, out = Path(source), Path(out)
    if out.exists():
        raise BagError(f"{out} exists already; not overwriting a bag (choose a new --out)")
    m = mapping if isinstance(mapping, MarkerMapping) else load_mapping(mapping)
    if max_gap_s is not None:
        if not max_gap_s >= 0:
            raise MocapError(f"--max-gap {max_gap_s} must be ≥ 0 (s)")
        m = dataclasses.replace(m, max_gap_s=float(max_gap_s))
    fmt = fmt or detect_format(source)
    recording = read_recording(source, fmt, m.topic)
    data = model_markers(recording, m)
    counts = write_marker_bag(out, data, storage)
    summary = {
        "source": str(source), "format": fmt, "mapping": str(m.path),
        "frames": int(data.positions_m.shape[0]), "rate_hz": data.rate_hz,
        "duration_s": (data.positions_m.shape[0] - 1) / data.rate_hz,
        "markers": {n: list(m.markers[n]) for n in data.names},
        "frame": {"matrix": m.frame.matrix.tolist(), "offset": m.frame.offset.tolist()},
        **({"registration": {
            "method": m.register_method, "markers": list(m.register),
            "rms_mm": {"mean": float(1e3 * data.registration_rms_m.mean()),
                       "max": float(1e3 * data.registration_rms_m.max())}}} if m.register else {}),
        "max_gap_s": m.max_gap_s, "gaps_filled": list(data.gaps_filled),
        "emg": {n: m.emg[n] for n in data.emg_names}, "emg_rate_hz": data.emg_rate_hz,
        "bag": str(out), "messages": counts,
    }
    Path(f"{out}.import.yaml").write_text(
        "# nmloop import: what was read, mapped and filled (neuromuscular_bringup.mocap.importer)\n"
        + yaml.safe_dump(summary, sort_keys=False, width=100, allow_unicode=True), encoding="utf-8")
    return summary
