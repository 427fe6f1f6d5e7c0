"""Readers of OpenSim's tutorial text files (test helpers, not the project's mocap import).

``read_trc``: a TRC marker file (OpenSim's marker text format) → times, marker names, positions
in metres; ``read_storage``: a ``.mot``/``.sto`` Storage table → times, column labels, values
(angles converted to radians when the header says ``inDegrees=yes``).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

ARM26 = Path(__file__).resolve().parents[1] / "models" / "opensim-arm26"
UNIT_SCALE = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


def read_trc(path: Path) -> tuple[np.ndarray, list[str], np.ndarray]:
    """(times (T,), marker names, positions (T, n_markers, 3) m); empty cells → NaN."""
    lines = Path(path).read_text().splitlines()
    keys, values = lines[1].split("\t"), lines[2].split("\t")
    header = dict(zip(keys, values))
    scale = UNIT_SCALE[header["Units"].strip()]
    n_markers = int(header["NumMarkers"])
    names = [n for n in lines[3].split("\t")[2:] if n.strip()][:n_markers]
    rows = []
    for line in lines[5:]:
        cells = line.split("\t")
        if len(cells) < 2 or not cells[0].strip():
            continue
        rows.append([float(c) if c.strip() else np.nan for c in cells[1:2 + 3 * n_markers]])
    data = np.array(rows)
    return data[:, 0], names, data[:, 1:].reshape(len(data), n_markers, 3) * scale


def read_storage(path: Path) -> tuple[np.ndarray, list[str], np.ndarray]:
    """(times (T,), labels (without time), values (T, n)); degrees → rad if inDegrees=yes."""
    lines = Path(path).read_text().splitlines()
    end = next(i for i, l in enumerate(lines) if l.strip() == "endheader")
    degrees = any(l.strip().replace(" ", "") == "inDegrees=yes" for l in lines[:end])
    labels = lines[end + 1].split()
    data = np.array([[float(v) for v in l.split()] for l in lines[end + 2:] if l.strip()])
    values = np.deg2rad(data[:, 1:]) if degrees else data[:, 1:]
    return data[:, 0], labels[1:], values
