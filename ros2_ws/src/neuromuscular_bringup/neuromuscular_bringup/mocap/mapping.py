"""The marker-mapping file (YAML): which recorded marker is which model marker, and how the
recording becomes the model's frame.

```yaml
model: macaque-arm                # informational: whose markers the names are
markers:                          # model marker: recorded marker, or a list of them
  Marker_7: "Daphnee:ARMl"        #   (a list is their mean, frame by frame: a virtual marker,
  Elbow_JC: ["Daphnee:EPICl", "Daphnee:EPICm"]   # e.g. a joint centre between epicondyles)
frame:                            # P 2.12-2.13: x_model = matrix · x[m] + offset
  matrix: [[1, 0, 0], [0, 0, 1], [0, -1, 0]]
  offset: [0.17, 0.25, 0.05]      # m, model frame
  register:                       # optional, then per frame: the rigid motion putting the
    method: points                #   frame of these markers on that of these positions (m,
    markers:                      #   model frame): points (least squares, ≥ 3 markers) or
      ij: [0.005, -0.003, 0.001]  #   isb_thorax (ij, px, c7, t8; mocap.frames.register_frames)
      c7: [-0.095, 0.033, 0.0]
      px: [0.074, -0.168, 0.0]
units: null                       # mm, cm or m to override the file's (null: the file's)
gaps:
  max_gap_s: 0.1                  # longer gaps are refused (default 0.1 s)
emg:                              # optional: output channel: analog channel label
  deltoid_ant: "Delt_ant.EMG1"
topic: null                       # a bag's Markers topic, if it has several
```

Only ``markers`` is required; ``frame`` defaults to P 2.12-2.13. Read with ``yaml.safe_load``;
unknown keys, empty names and commas in names (the array convention joins names with commas)
are errors naming the file and the key.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .frames import ISB_THORAX, P212_MATRIX, P213_OFFSET, REGISTRATION_METHODS, FrameTransform
from .recording import UNITS_TO_M, MocapError

DEFAULT_MAX_GAP_S = 0.1
KEYS = ("model", "description", "markers", "frame", "units", "gaps", "emg", "topic")


@dataclass(frozen=True)
class MarkerMapping:
    """A parsed mapping file.

    Attributes:
        path: the file (or '<dict>').
        markers: model marker → recorded markers (one, or several averaged), in file order.
        frame: the capture → model transform.
        units: override of the file's length units, or None.
        max_gap_s: the longest gap filled (s).
        emg: output channel name → analog channel label, in file order.
        topic: a bag's Markers topic, or None.
        model: informational model name.
        register: model marker → its target position (m, model frame) of the per-frame
            registration (empty: none); register_method: its method.
    """

    path: str
    markers: dict[str, tuple[str, ...]]
    frame: FrameTransform
    units: str | None = None
    max_gap_s: float = DEFAULT_MAX_GAP_S
    emg: dict[str, str] = field(default_factory=dict)
    topic: str | None = None
    model: str | None = None
    register: dict[str, np.ndarray] = field(default_factory=dict)
    register_method: str = "points"


def _name(value: Any, where: str) -> str:
    if not isinstance(value, str) or not value.strip() or "," in value:
        raise MocapError(f"{where}: {value!r} must be a non-empty name without commas")
    return value.strip()


def parse_mapping(data: Any, path: str = "<dict>") -> MarkerMapping:
    """Validate a mapping document (module docstring)."""
    if not isinstance(data, dict):
        raise MocapError(f"{path}: a marker mapping is a YAML mapping with 'markers:', got "
                         f"{type(data).__name__}")
    unknown = sorted(set(data) - set(KEYS))
    if unknown:
        raise MocapError(f"{path}: unknown key(s) {unknown} (known: {list(KEYS)})")
    raw = data.get("markers")
    if not isinstance(raw, dict) or not raw:
        raise MocapError(f"{path}: 'markers' must map model marker names to recorded ones")
    markers: dict[str, tuple[str, ...]] = {}
    for model_name, src in raw.items():
        where = f"{path}: markers/{model_name}"
        name = _name(model_name, f"{path}: markers")
        sources = src if isinstance(src, list) else [src]
        if not sources:
            raise MocapError(f"{where}: an empty list of recorded markers")
        markers[name] = tuple(_name(s, where) for s in sources)
    frame_d = data.get("frame") or {}
    if not isinstance(frame_d, dict) or set(frame_d) - {"matrix", "offset", "register"}:
        raise MocapError(f"{path}: 'frame' takes 'matrix' (3×3), 'offset' (3 numbers, m) and "
                         f"'register' (model marker: [x, y, z] m), got {frame_d!r}")
    register, method = _register(frame_d.get("register"), markers, f"{path}: frame/register")
    frame = FrameTransform.from_values(frame_d.get("matrix", P212_MATRIX),
                                       frame_d.get("offset", P213_OFFSET), f"{path}: frame")
    units = data.get("units")
    if units is not None and str(units).lower() not in UNITS_TO_M:
        raise MocapError(f"{path}: units {units!r} is not one of {sorted(UNITS_TO_M)} (or null)")
    gaps = data.get("gaps") or {}
    if not isinstance(gaps, dict) or set(gaps) - {"max_gap_s"}:
        raise MocapError(f"{path}: 'gaps' takes 'max_gap_s' only, got {gaps!r}")
    max_gap = gaps.get("max_gap_s", DEFAULT_MAX_GAP_S)
    if isinstance(max_gap, bool) or not isinstance(max_gap, (int, float)) or not max_gap >= 0:
        raise MocapError(f"{path}: gaps/max_gap_s = {max_gap!r} must be a number ≥ 0 (s)")
    emg_d = data.get("emg") or {}
    if not isinstance(emg_d, dict):
        raise MocapError(f"{path}: 'emg' must map output channel names to analog labels")
    emg = {_name(k, f"{path}: emg"): _name(v, f"{path}: emg/{k}") for k, v in emg_d.items()}
    topic = data.get("topic")
    if topic is not None and (not isinstance(topic, str) or not topic.startswith("/")):
        raise MocapError(f"{path}: topic {topic!r} must be an absolute topic name")
    return MarkerMapping(path, markers, frame, None if units is None else str(units).lower(),
                         float(max_gap), emg, topic, data.get("model"), register, method)


def _register(value: Any, markers: dict[str, tuple[str, ...]], where: str
              ) -> tuple[dict[str, np.ndarray], str]:
    """The ``frame: register:`` block: its method and ≥ 3 mapped model markers, each 3 finite
    numbers (m); ``isb_thorax`` takes exactly ij, px, c7 and t8."""
    if value is None:
        return {}, "points"
    if not isinstance(value, dict) or set(value) - {"method", "markers"}:
        raise MocapError(f"{where}: takes 'method' ({' or '.join(REGISTRATION_METHODS)}) and "
                         f"'markers' (model marker: [x, y, z] m), got {value!r}")
    method = value.get("method", "points")
    if method not in REGISTRATION_METHODS:
        raise MocapError(f"{where}/method: {method!r} is not one of {list(REGISTRATION_METHODS)}")
    points = value.get("markers")
    if not isinstance(points, dict) or len(points) < 3:
        raise MocapError(f"{where}/markers: must map at least 3 model markers to [x, y, z] (m), "
                         f"got {points!r}")
    if method == "isb_thorax" and set(points) != set(ISB_THORAX):
        raise MocapError(f"{where}/markers: isb_thorax takes exactly {list(ISB_THORAX)}, got "
                         f"{list(points)}")
    out = {}
    for name, xyz in points.items():
        if name not in markers:
            raise MocapError(f"{where}/{name}: not a marker of 'markers' ({list(markers)})")
        try:
            x = np.array(xyz, dtype=np.float64)
        except (TypeError, ValueError):
            x = np.array([np.nan])
        if x.shape != (3,) or not np.all(np.isfinite(x)):
            raise MocapError(f"{where}/{name}: {xyz!r} must be 3 finite numbers (m, model frame)")
        out[name] = x
    pts = np.array(list(out.values()))
    if np.linalg.matrix_rank(pts[1:] - pts[0], tol=1e-6) < 2:
        raise MocapError(f"{where}: the markers {list(out)} are collinear: a rigid motion needs "
                         "3 points not on one line")
    return out, method


def load_mapping(path: str | Path) -> MarkerMapping:
    """Read and validate a mapping file."""
    p = Path(path)
    try:
        with open(p, encoding="utf-8") as f:
            data = yaml.safe_load(f)
    except FileNotFoundError:
        raise MocapError(f"{p}: no such marker-mapping file") from None
    except yaml.YAMLError as exc:
        raise MocapError(f"{p}: not valid YAML: {exc}") from None
    return parse_mapping(data, str(p))
