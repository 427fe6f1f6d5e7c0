"""Write the built-in reach excitation files from their specs (numpy only).

    .venv/bin/python tools/excitations/reach_pattern.py            # every models/excitations/*.yaml

Each ``models/excitations/<name>.yaml`` (see ``centre-out-reach.yaml``) names a body (for the
column order: its muscles), a sample rate, a duration, a background excitation and phases on
muscle groups; this writes ``<name>.sto`` next to it, an OpenSim Storage file that the
``excitation_pattern`` controller reads (``excitation_file``) and OpenSim's ForwardTool takes as
a controls file. ``test_excitation_courses.py`` keeps the committed files equal to this
output. Deterministic: same spec, same bytes.

u_m(t) = background + Σ_phases on m's groups of
  burst: peak · ½(1 − cos 2π (t − start)/(end − start)) for start ≤ t ≤ end, else 0;
  hold:  level · ½(1 − cos π (t − start)/rise) for start ≤ t < start + rise, level after.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[2]
EXCITATIONS = REPO / "models" / "excitations"
for _pkg in ("neuromuscular_common", "cns_controller", "arm_dynamics"):
    sys.path.insert(0, str(REPO / "ros2_ws" / "src" / _pkg))

from cns_controller.excitation_courses import ExcitationCourse, write_storage  # noqa: E402
from neuromuscular_common.body import load_body  # noqa: E402


def phase(kind: str, t: np.ndarray, spec: dict) -> np.ndarray:
    """One phase's excitation over ``t`` (module docstring)."""
    start = float(spec["start"])
    if kind == "burst":
        end = float(spec["end"])
        inside = (t >= start) & (t <= end)
        return np.where(inside, spec["peak"] * 0.5 * (1 - np.cos(2 * np.pi * (t - start)
                                                                   / (end - start))), 0.0)
    if kind == "hold":
        rise = float(spec["rise"])
        ramp = 0.5 * (1 - np.cos(np.pi * np.clip((t - start) / rise, 0.0, 1.0)))
        return np.where(t >= start, spec["level"] * ramp, 0.0)
    raise ValueError(f"unknown phase kind {kind!r} (burst or hold)")


def reach_course(spec: dict, source: str) -> ExcitationCourse:
    """The excitation course a spec describes, columns = its body's muscles."""
    muscles = load_body(spec["body"]).muscle_names
    groups = spec["groups"]
    unknown = sorted({m for g in groups.values() for m in g} - set(muscles))
    if unknown:
        raise ValueError(f"{source}: muscles {unknown} are not muscles of {spec['body']}")
    n = int(round(spec["duration"] * spec["sample_rate"]))
    t = np.arange(n + 1) / spec["sample_rate"]
    u = np.full((len(t), len(muscles)), float(spec["background"]))
    for p in spec["phases"]:
        course = phase(p["kind"], t, p)
        for m in groups[p["group"]]:
            u[:, muscles.index(m)] += course
    return ExcitationCourse(t, tuple(muscles), np.round(u, 6), source)


def write(spec_path: Path) -> Path:
    """``<name>.sto`` from ``<name>.yaml``."""
    spec = yaml.safe_load(spec_path.read_text(encoding="utf-8"))
    course = reach_course(spec, str(spec_path))
    return write_storage(spec_path.with_suffix(".sto"), course, spec_path.stem)


if __name__ == "__main__":
    for path in sorted(EXCITATIONS.glob("*.yaml")):
        print(write(path))
