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

Markers: the settings' ``GenericModelMaker/marker_set_file`` (a MarkerSet document, beside the
settings file when relative) is added to the generic model first, with the body file's own
``markers`` (:mod:`arm_dynamics.osim_markers`; OpenSim's ``Model::updateMarkerSet``). Then,
with ``MarkerPlacer/apply``, as OpenSim 4.6's ``MarkerPlacer::processModel``: the subject's
markers averaged over the placer's ``time_range`` are the static pose; IK of the scaled model
there (:func:`arm_dynamics.inverse_kinematics.solve_ik`; every recorded marker of the model
weighs its applied ``IKMarkerTask``'s weight, or 1 without one: OpenSim's ``MarkersReference``
default weight); every model marker that is not ``fixed`` and has a static
position is moved onto it (``moveModelMarkersToPose``: its location in its body's frame at the
IK pose); the model's markers the static pose lacks are deleted (``deleteUnusedMarkers``), and a
marker that moves more than ``max_marker_movement`` (m, > 0) over the averaged frames is named
in the record (OpenSim warns). Applied ``IKCoordinateTask`` entries are refused, not ignored
(one line naming the file).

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
class MarkerPlacement:
    """The ``MarkerPlacer`` of a ScaleTool file: the static pose's ``time_range`` (s), the
    ``IKMarkerTask`` weights (marker → ω, applied tasks only; a marker without one weighs 1)
    and ``max_marker_movement`` (m; ≤ 0: no check)."""

    time_range: tuple[float, float]
    weights: dict[str, float]
    max_marker_movement: float = -1.0


@dataclass(frozen=True)
class ScaleSettings:
    """The ModelScaler part of a ScaleTool file.

    Attributes:
        mass: subject mass, kg (≤ 0: not given). preserve_mass_distribution: as in the file.
        scaling_order: e.g. ('measurements', 'manualScale').
        measurements: in file order. manual: segment → (sx, sy, sz) of the ScaleSet (applied).
        time_range: (t0, t1), s, of the marker frames averaged.
        marker_set_file: the GenericModelMaker's marker set (absolute path), or None.
        placement: the MarkerPlacer when it applies, or None.
    """

    source: str
    mass: float
    scaling_order: tuple[str, ...]
    measurements: tuple[Measurement, ...]
    manual: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    preserve_mass_distribution: bool = False
    time_range: tuple[float, float] = (-np.inf, np.inf)
    marker_set_file: str | None = None
    placement: MarkerPlacement | None = None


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
    tr = _time_range(scaler, p)
    return ScaleSettings(str(p), float(tool.findtext("mass") or -1.0),
                         tuple((scaler.findtext("scaling_order") or "measurements").split()),
                         tuple(measurements), manual,
                         _flag(scaler.findtext("preserve_mass_distribution") or "false"),
                         tr, _marker_set_file(tool, p), _placement(tool, p))


def _time_range(elem: ET.Element, p: Path) -> tuple[float, float]:
    try:
        tr = [float(x) for x in (elem.findtext("time_range") or "").split()] or [-np.inf, np.inf]
    except ValueError:
        tr = []
    if len(tr) != 2:
        raise OsimError(f"{p}: {elem.tag}/time_range {elem.findtext('time_range')!r}: two "
                        "times (s) expected")
    return (tr[0], tr[1])


def _unassigned(text: str | None) -> bool:
    return not (text or "").strip() or (text or "").strip() == "Unassigned"


def _marker_set_file(tool: ET.Element, p: Path) -> str | None:
    """GenericModelMaker/marker_set_file, relative to the settings file's folder."""
    text = tool.findtext("GenericModelMaker/marker_set_file")
    if _unassigned(text):
        return None
    f = Path(text.strip())
    return str(f if f.is_absolute() else p.parent / f)


def _placement(tool: ET.Element, p: Path) -> MarkerPlacement | None:
    placer = tool.find("MarkerPlacer")
    if placer is None or not _flag(placer.findtext("apply") or "false"):
        return None
    weights = {}
    for task in placer.iter("IKMarkerTask"):
        try:
            w = float(task.findtext("weight") or 1.0)
        except ValueError:
            w = -1.0
        if not w >= 0:
            raise OsimError(f"{p}: IKMarkerTask {task.get('name')!r}: weight "
                            f"{task.findtext('weight')!r} must be a number >= 0")
        if _flag(task.findtext("apply")):
            weights[task.get("name", "")] = w
    coord = [t.get("name") for t in placer.iter("IKCoordinateTask") if _flag(t.findtext("apply"))]
    if coord:
        raise OsimError(f"{p}: MarkerPlacer: IKCoordinateTask {coord} applied: coordinate tasks "
                        "are not supported (set apply false; the static pose is fitted to markers)")
    try:
        movement = float(placer.findtext("max_marker_movement") or -1)
    except ValueError:
        raise OsimError(f"{p}: MarkerPlacer/max_marker_movement "
                        f"{placer.findtext('max_marker_movement')!r} is not a number (m)") from None
    return MarkerPlacement(_time_range(placer, p), weights, movement)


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


def assembled_default(model: OsimModel, general: bool) -> dict[str, float]:
    """The model's default pose as OpenSim's ``initSystem`` leaves it: the coordinates' default
    values, with a model's enforced point and weld constraints closed by its assembly
    (:meth:`.osim_multibody.OsimMultibody.assemble`; the TSM's AC loop). {} for a model
    without them (its defaults as they are)."""
    if not general or not any(c.enforced for c in model.point_constraints + model.weld_constraints):
        return {}
    from .osim_multibody import OsimMultibody

    mb = OsimMultibody(model)
    return dict(zip(mb.joint_names, mb.assemble()))


def body_scale_factors(settings: ScaleSettings, model: OsimModel,
                       experimental: Mapping[str, np.ndarray], times_s: np.ndarray | None = None,
                       manual: bool = True, pose: Mapping[str, float] | None = None
                       ) -> tuple[dict[str, list[float]], dict[str, float]]:
    """Per-body (sx, sy, sz) by the settings' ``scaling_order`` and the measurement factors.

    ``experimental``: marker → (T, 3) m at ``times_s`` (cut to ``time_range`` when given).
    ``manual=False`` skips the ScaleSet (e.g. a model's factors for its own species).
    ``pose``: the coordinates of the model's distances (default: its default values; OpenSim
    measures the assembled default, :func:`assembled_default`)."""
    exp = dict(experimental)
    if times_s is not None:
        t0, t1 = settings.time_range
        keep = (np.asarray(times_s) >= t0 - 1e-9) & (np.asarray(times_s) <= t1 + 1e-9)
        if not keep.any():
            raise OsimError(f"{settings.source}: time_range {settings.time_range} holds no frame "
                            f"of the marker data (t {times_s[0]}-{times_s[-1]} s)")
        exp = {k: np.asarray(v)[keep] for k, v in exp.items()}
    mm = model_marker_positions(model, pose)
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
                           manual: bool = True, mass: float | None = None,
                           markers: tuple = ()) -> tuple[str, dict]:
    """The scaled .osim text and a summary (measurement factors, body factors, path-length
    ratios, the markers added and placed) of ``osim_path`` scaled to the subject's markers
    (module docstring); ``markers``: the body file's, added before the settings' marker set.

    ``mass``: the subject's mass (kg; default the settings' ``mass``); with the settings'
    ``preserve_mass_distribution`` every body mass × mass / model mass, else densities kept."""
    from . import osim_scaling as sc
    from .osim import parse_osim
    from .osim_markers import add_markers, read_marker_set_file
    from .skeleton import plant_model

    added = tuple(markers)
    if settings.marker_set_file is not None:
        added += read_marker_set_file(settings.marker_set_file)
    tree = sc.read_tree(osim_path)
    add_markers(tree.getroot(), added, str(osim_path))
    # as the plant reads it: a model of general joints (an imported body) read so
    original, general = plant_model(osim_path, markers=added)
    factors, measured = body_scale_factors(settings, original, experimental, times_s, manual,
                                           assembled_default(original, general))
    subject_mass = settings.mass if mass is None else float(mass)
    sc.scale_tree(tree, factors, None, str(osim_path),
                  preserve_mass_distribution=settings.preserve_mass_distribution,
                  final_mass=subject_mass if subject_mass > 0 else None)
    # (scaling the muscle lengths next changes no frame, marker or path: the placement reuses it)
    scaled = parse_osim(sc.tree_text(tree), "scaled", urdf_skeleton=not general)
    ratios = sc.polyline_length_ratios(original, scaled)
    sc.scale_muscle_lengths(tree, ratios, str(osim_path))
    summary = {"measurements": measured, "body_factors": factors, "length_ratios": ratios,
               "mass_kg": subject_mass, "markers_added": [m.name for m in added]}
    if settings.placement is not None:
        summary["marker_placement"] = place_markers(tree, scaled, general, settings,
                                                    experimental, times_s)
    return sc.tree_text(tree), summary


def static_pose(settings: ScaleSettings, experimental: Mapping[str, np.ndarray],
                times_s: np.ndarray | None) -> tuple[dict[str, np.ndarray], dict[str, float]]:
    """The MarkerPlacer's static pose: each marker's mean position over its ``time_range``
    (frames where it is missing left out; a marker never seen there is left out), and the
    markers that moved more than ``max_marker_movement`` there (name → the diagonal of the
    box of their positions, m; OpenSim's ``averageFrames`` warning)."""
    t0, t1 = settings.placement.time_range
    n = len(next(iter(experimental.values())))
    t = np.arange(n, dtype=float) if times_s is None else np.asarray(times_s, dtype=float)
    keep = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    if not keep.any():
        raise OsimError(f"{settings.source}: MarkerPlacer/time_range {settings.placement.time_range} "
                        f"holds no frame of the marker data (t {t[0]}-{t[-1]} s)")
    out, moved = {}, {}
    limit = settings.placement.max_marker_movement
    for name, x in experimental.items():
        x = np.asarray(x, dtype=float)[keep]
        seen = np.all(np.isfinite(x), axis=1)
        if seen.any():
            out[name] = x[seen].mean(axis=0)
            extent = float(np.linalg.norm(np.ptp(x[seen], axis=0)))
            if limit > 0 and extent > limit:
                moved[name] = extent
    return out, moved


def place_markers(tree: ET.ElementTree, scaled: OsimModel, general: bool,
                  settings: ScaleSettings, experimental: Mapping[str, np.ndarray],
                  times_s: np.ndarray | None) -> dict:
    """OpenSim's MarkerPlacer on the scaled model (module docstring): the static pose's IK,
    then every non-fixed model marker with a static position moved onto it, in ``tree``.
    Returns the record: the static pose's coordinates (rad or m), its weighted RMS marker
    error before placement (m), per moved marker the distance it moved (m), the markers
    deleted (not in the static pose) and those that moved more than max_marker_movement."""
    from .inverse_kinematics import solve_ik
    from .osim_multibody import general_rigid_body
    from .rigid_body import from_osim

    pose, unsteady = static_pose(settings, experimental, times_s)
    weights = settings.placement.weights
    names = [m.name for m in scaled.markers
             if m.name in pose and weights.get(m.name, 1.0) > 0]
    if len(names) < 3:
        raise OsimError(f"{settings.source}: MarkerPlacer: {names} are the only weighted "
                        "markers of the static pose; at least 3 are needed")
    rb = general_rigid_body(scaled) if general else from_osim(scaled)
    observed = np.array([[pose[n] for n in names]])
    default = {c.name: c.default_value for c in scaled.coordinates}
    ik = solve_ik(rb, names, observed, [weights.get(n, 1.0) for n in names],
                  q0=np.array([default[c] for c in rb.coordinate_names]))
    values = dict(zip(rb.coordinate_names, ik.position[0]))
    x = body_transforms(scaled, values)
    moved = {}
    by_name = {m.get("name"): m for m in tree.getroot().iter("Marker")}
    deleted = [m.name for m in scaled.markers if m.name not in pose]
    marker_objects = tree.getroot().find("Model/MarkerSet/objects")
    for name in deleted:                          # OpenSim's deleteUnusedMarkers
        marker_objects.remove(by_name[name])
    for m in scaled.markers:
        if m.fixed or m.name not in pose:
            continue
        r, o = x[m.body][:3, :3], x[m.body][:3, 3]
        location = r.T @ (pose[m.name] - o)
        moved[m.name] = float(np.linalg.norm(location - m.location))
        by_name[m.name].find("location").text = " ".join(repr(float(v)) for v in location)
    return {"time_range_s": list(settings.placement.time_range),
            "static_pose": {k: float(v) for k, v in values.items()},
            "static_rms_before_m": float(ik.rms_error[0]), "ik_converged": bool(ik.success[0]),
            "moved_m": moved, "deleted": deleted,
            **({"moved_more_than_max_marker_movement_m": unsteady} if unsteady else {})}
