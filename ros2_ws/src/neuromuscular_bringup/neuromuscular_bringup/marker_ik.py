"""``nmloop ik BAG --body NAME``: inverse kinematics of a marker bag on a body, with the
residuals OpenSim's IK tool reports (ROS-free).

Frame by frame, warm-started, with the IK node's tracker (:func:`arm_dynamics.ik_setup.build_tracker`:
the body's markers — its ``.osim``'s and its body file's —, joint limits, locked coordinates,
loop constraints held; P 2.14) and marker weights (``--weight MARKER=W``; 1 otherwise). Every
marker of the bag the model has is used. The result (:class:`IKReport`):

* per frame: the coordinates (rad or m), the weighted RMS of the markers' errors (m), the
  largest loop-constraint gap (m; 0 without loops);
* per marker: the mean and largest error over the frames (m), as OpenSim's IK tool prints
  "marker error: RMS, max" per frame and the per-marker errors of its ``_ik_marker_errors.sto``.

Written (``--out``): ``ik.json`` (all of it) and ``ik.mot``, the coordinates as an OpenSim
storage file (degrees, m; load it on the model in OpenSim's GUI).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

from arm_dynamics.ik_setup import IK_NODE_PARAMETERS, build_tracker
from arm_dynamics.inverse_kinematics import solve_ik
from neuromuscular_common.body import Body
from neuromuscular_common.errors import BadInput

from .replay import load_marker_bag


class IKError(BadInput):
    """Bad input to ``nmloop ik``: the message names the bag, body or marker."""


@dataclass(frozen=True)
class IKReport:
    """``nmloop ik``'s result: coordinates (T, n) over ``times_s`` (T,), per-frame weighted RMS
    marker error and loop gap (m), per-marker errors (T, m) of ``markers``."""

    body: str
    coordinates: tuple[str, ...]
    markers: tuple[str, ...]
    weights: dict[str, float]
    times_s: np.ndarray
    position: np.ndarray
    rms_error: np.ndarray
    marker_error: np.ndarray
    loop_gap: np.ndarray
    converged: np.ndarray
    rotational: np.ndarray

    def summary(self) -> dict:
        e = self.marker_error
        return {
            "body": self.body, "frames": int(len(self.times_s)),
            "weights": self.weights,
            "rms_error_m": {"mean": float(self.rms_error.mean()), "max": float(self.rms_error.max())},
            "loop_gap_max_m": float(self.loop_gap.max()),
            "converged_frames": int(self.converged.sum()),
            "markers_m": {n: {"mean": float(np.nanmean(e[:, k])), "max": float(np.nanmax(e[:, k]))}
                          for k, n in enumerate(self.markers)},
        }

    def write(self, out: str | Path) -> Path:
        """``out/ik.json``: the summary and, per frame, time, coordinates and marker errors;
        ``out/ik.mot``: the coordinates as OpenSim's IK tool writes them (degrees, m)."""
        from .mocap.tasks import write_angles

        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        write_angles(out / "ik.mot", self.coordinates, self.times_s, self.position, self.rotational)
        path = out / "ik.json"
        path.write_text(json.dumps({
            **self.summary(), "coordinates": list(self.coordinates),
            "marker_names": list(self.markers), "times_s": self.times_s.tolist(),
            "position": self.position.tolist(), "marker_error_m": self.marker_error.tolist(),
            "frame_rms_error_m": self.rms_error.tolist()}) + "\n")
        return path


def parse_weights(items: list[str] | None) -> dict[str, float]:
    """``MARKER=W`` items (W ≥ 0) as {marker: W}; IKError naming the item otherwise."""
    out = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        try:
            w = float(value)
        except ValueError:
            w = -1.0
        if not sep or not name or not w >= 0:
            raise IKError(f"--weight {item!r}: expected MARKER=W with W a number >= 0")
        out[name] = w
    return out


def marker_ik(bag: str | Path, body: Body, weights: Mapping[str, float] | None = None,
              every: int = 1) -> IKReport:
    """IK of every ``every``-th frame of the marker bag ``bag`` on ``body`` (module doc)."""
    markers = load_marker_bag(bag).markers
    values = {k: p.default for k, p in IK_NODE_PARAMETERS.items()}
    tracker = build_tracker(body, values)
    rb = tracker.rb
    weights = dict(weights or {})
    unknown = sorted(set(weights) - set(rb.markers))
    if unknown:
        raise IKError(f"--weight {unknown}: not markers of body {body.name!r} "
                      f"(it has {list(rb.markers)})")
    names = [n for n in markers.entities if n in rb.markers]
    if not names:
        raise IKError(f"{bag}: none of its markers {list(markers.entities)} is a marker of body "
                      f"{body.name!r} ({list(rb.markers)})")
    frames = markers.values[::every][:, [markers.entities.index(n) for n in names]]
    ik = solve_ik(rb, names, frames, [weights.get(n, 1.0) for n in names],
                  q0=tracker.q, lower=tracker.lower, upper=tracker.upper)
    general = rb.general
    gaps = np.array([np.abs(general.constraint_gap(q)).max() if general is not None
                     and general.closes_loops else 0.0 for q in ik.position])
    # the URDF path holds rotations only; a general model says per coordinate
    motion = {} if general is None else {c.name: c.motion_type for c in general.osim.coordinates}
    rotational = np.array([motion.get(c, "rotational") != "translational"
                           for c in rb.coordinate_names])
    return IKReport(body.name, tuple(rb.coordinate_names), tuple(names),
                    {n: weights.get(n, 1.0) for n in names}, markers.times_s[::every],
                    ik.position, ik.rms_error, ik.marker_error, gaps, ik.success, rotational)
