"""Segment scale factors from marker-pair distances, as OpenSim's Scale tool computes them
from a ``scaleSettings.xml`` (P 2.2; docs/subjects.md; issue item 3).

OpenSim's ``ModelScaler`` (the ScaleTool's scaling step), for each ``Measurement`` that
applies: per marker pair (a, b), the experimental distance d_exp = the mean over the frames
in ``time_range`` of ‖x_a − x_b‖ and the model distance d_model = ‖x_a − x_b‖ of the
unscaled model's markers in ground at its default pose; the measurement's factor is
s = mean over its pairs of d_exp / d_model, given to each of its ``BodyScale`` bodies along
the axes listed there (1 on the others). ``scaling_order`` sequences ``measurements`` and
``manualScale`` (a ``ScaleSet`` entry with ``apply`` replaces that body's factors). The
factors then scale the model through :func:`arm_dynamics.osim_scaling.scale_tree` (frames,
markers, attachments, wraps, masses with ``preserve_mass_distribution`` and the subject's
``mass``); l_opt and l_s × the MTU's path-length ratio (``Muscle::extendPostScale``).

F_max is not scaled by OpenSim. Rule chosen here (:func:`scaled_max_isometric_force`,
``fmax_rule``): ``"geometric"`` F_max × r², r the MTU's path-length ratio — geometric
similarity, F_max = σ · PCSA (P 2.11) with PCSA = volume / l_opt ∝ r³ / r; ``"none"``
keeps F_max (OpenSim's behaviour).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np

from .osim import OsimError, OsimModel, body_transforms

FMAX_RULES = ("geometric", "none")
AXES = {"X": 0, "Y": 1, "Z": 2}


@dataclass(frozen=True)
class Measurement:
    """One ``Measurement``: marker pairs and the bodies (with axes) its factor scales."""

    name: str
    marker_pairs: tuple[tuple[str, str], ...]
    bodies: dict[str, tuple[int, ...]]
    apply: bool = True


@dataclass(frozen=True)
class ScaleSettings:
    """The ModelScaler part of a ScaleTool file.

    Attributes:
        mass: subject mass, kg (≤ 0: not given). preserve_mass_distribution: as in the file.
        scaling_order: e.g. ('measurements', 'manualScale').
        measurements: in file order. manual: segment → (sx, sy, sz) of the ScaleSet (applied).
        time_range: (t0, t1), s, of the marker frames averaged.
    """

    source: str
    mass: float
    scaling_order: tuple[str, ...]
    measurements: tuple[Measurement, ...]
    manual: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    preserve_mass_distribution: bool = False
    time_range: tuple[float, float] = (-np.inf, np.inf)


def _flag(text: str | None) -> bool:
    return (text or "true").strip().lower() == "true"


def load_scale_settings(path: str | Path) -> ScaleSettings:
    """Parse a ScaleTool settings file (OpenSim 3 or 4 format); errors name the file."""
    p = Path(path)
    try:
        root = ET.parse(p).getroot()
    except FileNotFoundError:
        raise OsimError(f"{p}: no such scale settings file") from None
    except ET.ParseError as exc:
        raise OsimError(f"{p}: not well-formed XML: {exc}") from None
    tool = root.find("ScaleTool")
    scaler = tool.find("ModelScaler") if tool is not None else None
    if scaler is None:
        raise OsimError(f"{p}: no ScaleTool/ModelScaler")
    measurements = []
    for m in scaler.iter("Measurement"):
        pairs = []
        for mp in m.iter("MarkerPair"):
            names = (mp.findtext("markers") or "").split()
            if len(names) != 2:
                raise OsimError(f"{p}: Measurement {m.get('name')!r}: a MarkerPair needs two "
                                f"markers, got {names}")
            pairs.append((names[0], names[1]))
        bodies = {}
        for bs in m.iter("BodyScale"):
            axes = (bs.findtext("axes") or "X Y Z").split()
            if any(a not in AXES for a in axes):
                raise OsimError(f"{p}: BodyScale {bs.get('name')!r}: axes {axes} (X, Y, Z expected)")
            bodies[bs.get("name", "")] = tuple(AXES[a] for a in axes)
        measurements.append(Measurement(m.get("name", ""), tuple(pairs), bodies,
                                        _flag(m.findtext("apply"))))
    manual = {}
    for s in scaler.iter("Scale"):
        if _flag(s.findtext("apply")):
            v = [float(x) for x in (s.findtext("scales") or "").split()]
            if len(v) != 3:
                raise OsimError(f"{p}: Scale of {s.findtext('segment')!r}: three factors expected")
            manual[(s.findtext("segment") or "").strip()] = tuple(v)
    tr = [float(x) for x in (scaler.findtext("time_range") or "").split()] or [-np.inf, np.inf]
    return ScaleSettings(str(p), float(tool.findtext("mass") or -1.0),
                         tuple((scaler.findtext("scaling_order") or "measurements").split()),
                         tuple(measurements), manual,
                         _flag(scaler.findtext("preserve_mass_distribution") or "false"),
                         (tr[0], tr[1]))


def model_marker_positions(model: OsimModel, values: Mapping[str, float] | None = None) -> dict[str, np.ndarray]:
    """Every marker of ``model`` in ground (m) at coordinate ``values`` (default pose)."""
    x = body_transforms(model, dict(values or {}))
    return {m.name: x[m.body][:3, :3] @ m.location + x[m.body][:3, 3] for m in model.markers}


def measurement_factor(measurement: Measurement, model_markers: Mapping[str, np.ndarray],
                       experimental: Mapping[str, np.ndarray], source: str = "?") -> float:
    """s = mean over pairs of d_exp / d_model (module docstring).

    Args:
        model_markers: marker → (3,) m, the unscaled model in ground at its default pose.
        experimental: marker → (T, 3) m, the subject's frames (already cut to the time range).
    """
    ratios = []
    for a, b in measurement.marker_pairs:
        for name in (a, b):
            if name not in model_markers:
                raise OsimError(f"{source}: Measurement {measurement.name!r}: the model has no "
                                f"marker {name!r}")
            if name not in experimental:
                raise OsimError(f"{source}: Measurement {measurement.name!r}: no experimental "
                                f"marker {name!r} (markers: {sorted(experimental)})")
        d_model = float(np.linalg.norm(model_markers[a] - model_markers[b]))
        d_exp = np.linalg.norm(np.asarray(experimental[a]) - np.asarray(experimental[b]), axis=-1)
        if d_model <= 0 or not np.all(np.isfinite(d_exp)):
            raise OsimError(f"{source}: Measurement {measurement.name!r}: pair {a}-{b} has model "
                            f"distance {d_model} or non-finite experimental distances")
        ratios.append(float(np.mean(d_exp)) / d_model)
    if not ratios:
        raise OsimError(f"{source}: Measurement {measurement.name!r} has no marker pair")
    return float(np.mean(ratios))


def body_scale_factors(settings: ScaleSettings, model: OsimModel,
                       experimental: Mapping[str, np.ndarray], times_s: np.ndarray | None = None,
                       manual: bool = True) -> tuple[dict[str, list[float]], dict[str, float]]:
    """Per-body (sx, sy, sz) by the settings' ``scaling_order`` and the measurement factors.

    ``experimental``: marker → (T, 3) m at ``times_s`` (cut to ``time_range`` when given).
    ``manual=False`` skips the ScaleSet (e.g. a model's factors for its own species)."""
    exp = dict(experimental)
    if times_s is not None:
        t0, t1 = settings.time_range
        keep = (np.asarray(times_s) >= t0 - 1e-9) & (np.asarray(times_s) <= t1 + 1e-9)
        if not keep.any():
            raise OsimError(f"{settings.source}: time_range {settings.time_range} holds no frame "
                            f"of the marker data (t {times_s[0]}-{times_s[-1]} s)")
        exp = {k: np.asarray(v)[keep] for k, v in exp.items()}
    mm = model_marker_positions(model)
    factors: dict[str, list[float]] = {}
    measured: dict[str, float] = {}
    for step in settings.scaling_order:
        if step == "measurements":
            for m in settings.measurements:
                if not m.apply:
                    continue
                s = measurement_factor(m, mm, exp, settings.source)
                measured[m.name] = s
                for body, axes in m.bodies.items():
                    f = factors.setdefault(body, [1.0, 1.0, 1.0])
                    for a in axes:
                        f[a] = s
        elif step == "manualScale":
            if manual:
                for seg, v in settings.manual.items():
                    factors[seg] = list(v)
        else:
            raise OsimError(f"{settings.source}: scaling_order step {step!r} (measurements or "
                            "manualScale expected)")
    return factors, measured


def scaled_max_isometric_force(f_max: float, length_ratio: float, rule: str = "geometric") -> float:
    """F_max of a scaled MTU (module docstring): × r² (``geometric``) or kept (``none``)."""
    if rule not in FMAX_RULES:
        raise ValueError(f"F_max rule {rule!r} is not one of {list(FMAX_RULES)}")
    return f_max * length_ratio ** 2 if rule == "geometric" else f_max


def scale_mtu_parameters(muscles: list[dict], length_ratios: Mapping[str, float],
                         rule: str = "geometric") -> list[dict]:
    """A body file's muscle list scaled to a subject: ``optimal_fibre_length`` and
    ``tendon_slack_length`` × r, ``max_isometric_force`` by ``rule``; r per muscle name."""
    out = []
    for m in muscles:
        if m["name"] not in length_ratios:
            raise KeyError(f"no path-length ratio for muscle {m['name']!r}")
        r = float(length_ratios[m["name"]])
        s = dict(m)
        s["optimal_fibre_length"] = m["optimal_fibre_length"] * r
        s["tendon_slack_length"] = m["tendon_slack_length"] * r
        s["max_isometric_force"] = scaled_max_isometric_force(m["max_isometric_force"], r, rule)
        out.append(s)
    return out


def scale_model_to_subject(osim_path: str | Path, settings: ScaleSettings,
                           experimental: Mapping[str, np.ndarray], times_s: np.ndarray | None = None,
                           manual: bool = True, mass: float | None = None) -> tuple[str, dict]:
    """The scaled .osim text and a summary (measurement factors, body factors, path-length
    ratios) of ``osim_path`` scaled to the subject's markers (module docstring).

    ``mass``: the subject's mass (kg; default the settings' ``mass``); with the settings'
    ``preserve_mass_distribution`` every body mass × mass / model mass, else densities kept."""
    from . import osim_scaling as sc
    from .osim import parse_osim
    from .skeleton import plant_model

    # as the plant reads it: a model of general joints (an imported body) read so
    original, general = plant_model(osim_path)
    factors, measured = body_scale_factors(settings, original, experimental, times_s, manual)
    tree = sc.read_tree(osim_path)
    subject_mass = settings.mass if mass is None else float(mass)
    sc.scale_tree(tree, factors, None, str(osim_path),
                  preserve_mass_distribution=settings.preserve_mass_distribution,
                  final_mass=subject_mass if subject_mass > 0 else None)
    ratios = sc.polyline_length_ratios(original, parse_osim(sc.tree_text(tree), "scaled",
                                                            urdf_skeleton=not general))
    sc.scale_muscle_lengths(tree, ratios, str(osim_path))
    return sc.tree_text(tree), {"measurements": measured, "body_factors": factors,
                                "length_ratios": ratios, "mass_kg": subject_mass}
