"""A body scaled to a subject from a marker recording: what ``nmloop scale`` writes (ROS-free).

P 2.2; docs/subjects.md (issue "From motion capture to spinal maps", item 3), as
OpenSim's Scale tool does it and the recording's own markers allow:

1. segment factors from marker-pair distances, the mean over the recording's frames (in
   ``time_range``) of the experimental distance over the model's at its default pose, per a
   ScaleTool settings file (:func:`arm_dynamics.scale_settings.body_scale_factors`);
2. the .osim scaled with them (frames, markers, attachments, wraps, masses;
   :func:`arm_dynamics.scale_settings.scale_model_to_subject`, checked against OpenSim 4.6's
   ScaleTool in ``test_scale_settings.py``);
3. the body's path surrogate scaled with the same factors
   (:func:`muscle_model.path_scaling.scale_path_coefficients`), its polynomial of the remainder
   by the ratio of each muscle's within-body straight segments (:func:`remainder_ratios`);
4. the body's MTUs: l_opt and l_s × the muscle's path-length ratio r = l_MT(scaled) /
   l_MT(unscaled) at the default pose, as OpenSim's ``Muscle::extendPostScale`` (here the
   surrogates' l_MT, wrapping included), F_max by the rule ``fmax_rule`` (× r², geometric
   similarity, or kept as OpenSim does; :func:`arm_dynamics.scale_settings.scaled_max_isometric_force`).

The result is a directory holding ``<name>.yaml`` (the body, naming its files ``./<name>.osim``
and ``./<name>.paths.json`` beside it: :func:`neuromuscular_common.body.beside_body`) and
``<name>.scale.json`` (what was read and computed). Put the directory on ``$NMLOOP_BODY_PATH``
to use the body by name. Nothing is overwritten: an existing file is refused.
"""
from __future__ import annotations

import json
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np
import yaml

from arm_dynamics import osim_scaling as sc
from arm_dynamics import scale_settings as ss
from arm_dynamics.osim import OsimError, OsimModel, parse_osim
from arm_dynamics.skeleton import find_model_file, plant_model
from muscle_model.path_scaling import GROUND, scale_path_coefficients
from muscle_model.path_surrogate import PathSurrogate, load_coefficients
from neuromuscular_common.body import Body, BodyError, load_body
from neuromuscular_common.errors import BadInput


class SubjectError(BadInput):
    """A body that cannot be scaled to the subject; the message names the file or the value."""


@dataclass(frozen=True)
class ScaledBody:
    """What :func:`scale_body_to_subject` wrote and computed."""

    body_file: Path
    model_file: Path
    paths_file: Path
    summary_file: Path
    summary: dict


def body_groups(model: OsimModel) -> dict[str, str]:
    """Every body of the model → the body it is welded to that a joint with coordinates moves
    (its group), or ``"ground"`` for those welded to the ground: the bodies of a path
    surrogate's ``kinematics`` (``tools/opensim/path_segments.py`` folds welds the same way)."""
    parent = {j.child_body: j for j in model.joints}
    groups: dict[str, str] = {}
    for b in model.bodies:
        name = b.name
        while name in parent and not parent[name].coordinates:
            name = parent[name].parent_body
        groups[b.name] = GROUND if name not in parent else name
    return groups


def group_factors(factors: Mapping[str, list[float]], groups: Mapping[str, str],
                  source: str) -> dict[str, float]:
    """The uniform factor of each group; SubjectError if a body's factors are not uniform or
    the bodies of a group differ (the path surrogate cannot be scaled then: refit it)."""
    out: dict[str, float] = {}
    members: dict[str, list[str]] = {}
    for body, group in groups.items():
        f = np.asarray(factors.get(body, [1.0, 1.0, 1.0]), dtype=float)
        if not np.allclose(f, f[0], rtol=1e-12, atol=0.0):
            raise SubjectError(f"{source}: body {body!r} is scaled by {f.tolist()}, not the "
                               "same factor on X, Y and Z: the path surrogate is scaled only "
                               "by uniform factors")
        members.setdefault(group, []).append(body)
        if group in out and not np.isclose(out[group], f[0], rtol=1e-12, atol=0.0):
            raise SubjectError(f"{source}: the welded bodies {members[group]} move as one but "
                               f"are scaled by different factors ({out[group]} and {f[0]} on "
                               f"{body!r}): give them one measurement")
        out.setdefault(group, float(f[0]))
    return out


def within_body_lengths(model: OsimModel, groups: Mapping[str, str]) -> dict[str, float]:
    """Per muscle, the summed length (m) of the straight segments between consecutive active
    path points of one group, at the default pose: the part of the path a scaling of that
    group alone scales exactly (the rest crosses joints and is computed exactly)."""
    out = {}
    for name, pts in sc.active_path_points(model).items():
        out[name] = float(sum(np.linalg.norm(b - a) for (ba, a), (bb, b) in zip(pts, pts[1:])
                              if groups[ba] == groups[bb]))
    return out


def remainder_ratios(unscaled: OsimModel, scaled: OsimModel, groups: Mapping[str, str],
                     fallback: Mapping[str, float]) -> dict[str, float]:
    """Per muscle, within-body straight length scaled / unscaled (:func:`within_body_lengths`);
    ``fallback[name]`` for a muscle without one (its path crosses a joint at every segment)."""
    a, b = within_body_lengths(unscaled, groups), within_body_lengths(scaled, groups)
    return {n: (b[n] / a[n] if a[n] > 0 else float(fallback[n])) for n in a}


def _default_pose(paths: PathSurrogate, model: OsimModel) -> np.ndarray:
    values = {c.name: c.default_value for c in model.coordinates}
    return np.array([values[c] for c in paths.coordinates])


def _paths_data(value: str) -> dict:
    try:
        return load_coefficients(value)
    except (OSError, ValueError) as exc:
        raise SubjectError(f"path surrogate {value!r}: {exc}") from None


def _refuse_existing(*paths: Path) -> None:
    for p in paths:
        if p.exists():
            raise SubjectError(f"{p} exists: nmloop scale never overwrites; remove it or give "
                               "another --name or --out")


def scale_body_to_subject(body_name: str, settings_path: str | Path,
                          markers: Mapping[str, np.ndarray], times_s: np.ndarray, name: str,
                          out_dir: str | Path, *, source: str, mass: float | None = None,
                          fmax_rule: str = "geometric", manual: bool = True,
                          paths: str | None = None, progress=None) -> ScaledBody:
    """Scale the body ``body_name`` (plant ``osim_skeleton``, muscles ``hill_mtu``) to the
    subject whose markers (model marker name → (T, 3) m in the model frame, at ``times_s``)
    are given, by the ScaleTool settings ``settings_path``; write it as ``name`` into
    ``out_dir`` (module docstring). ``source``: the recording, for the summary.

    ``paths``: a path surrogate fitted on the scaled .osim (a packaged name or a JSON file,
    e.g. by ``tools/opensim/path_samples.py`` and ``fit_paths.py`` on ``<name>.osim`` of a
    first run) to use instead of scaling the body's; the body names it (a file is copied
    beside it). Without it, the muscles whose scaled surrogate is approximate (wrap objects
    and path points on groups of different factors, outside the surrogate's exact parts) are
    listed in the summary's ``approximate_paths``. A surrogate fitted at import (``nmloop model
    import``) is fitted again on the scaled .osim (:func:`_refitted_surrogate`; minutes, with
    ``progress(done, total)``); a body on mixed paths names the scaled .osim as its
    ``exact_paths`` too."""
    body = _load(body_name)
    if body.plant.kind != "osim_skeleton" or body.muscle_model is None \
            or body.muscle_model.kind != "hill_mtu":
        raise SubjectError(f"{body.path}: body {body.name!r} (plant {body.plant.kind!r}, "
                           "muscles "
                           f"{body.muscle_model.kind if body.muscle_model else None!r}) cannot "
                           "be scaled: nmloop scale takes an osim_skeleton body with hill_mtu "
                           "muscles")
    if fmax_rule not in ss.FMAX_RULES:
        raise SubjectError(f"F_max rule {fmax_rule!r} is not one of {list(ss.FMAX_RULES)}")
    out = Path(out_dir)
    files = [out / f"{name}{suffix}" for suffix in (".yaml", ".osim", ".paths.json", ".scale.json")]
    _refuse_existing(*files)
    try:
        osim_path = find_model_file(body.plant.parameters["model_file"])
        settings = ss.load_scale_settings(settings_path)
        text, scaling = ss.scale_model_to_subject(osim_path, settings, markers, times_s,
                                                  manual=manual, mass=mass, markers=body.markers)
        unscaled, general = plant_model(osim_path, markers=body.markers)
        scaled = parse_osim(text, f"{name}.osim", urdf_skeleton=not general)
    except (OSError, OsimError, KeyError) as exc:
        raise SubjectError(f"scaling body {body.name!r} with {settings_path}: {exc}") from None
    groups = body_groups(unscaled)
    factors = group_factors(scaling["body_factors"], groups, str(settings_path))
    own_paths = str(body.muscle_model.parameters["paths"])
    mixed = body.muscle_model.parameters.get("exact_paths") is not None and paths is None
    ratios_rem, approximate, scaled_data, path_fit = {}, [], None, None
    if own_paths.endswith(".osim") and paths is None:
        # exact paths: the scaled .osim is the scaled paths (every point and wrap object
        # scaled with its body), the length ratio at the default pose the exact paths'
        paths_value, paths_note = f"./{name}.osim", "exact: the scaled model's own paths"
        length_ratio = exact_length_ratios(unscaled, scaled, body.joint_names)
    else:
        data = _paths_data(own_paths) if paths is None else None
        if data is not None and not data.get("kinematics"):
            # a surrogate fitted at import: fitted again on the scaled model, l_MT ratios of
            # the exact paths (OpenSim's extendPostScale takes the model's own path lengths)
            scaled_data, path_fit = _refitted_surrogate(body, name, text, data, progress)
            paths_value = f"./{name}.paths.json"
            paths_note = (f"fitted: muscle_model.path_fit on {name}.osim, the scaled model's own "
                          "paths, as nmloop model import fits them")
            length_ratio = exact_length_ratios(unscaled, scaled, body.joint_names)
        else:
            paths_value, scaled_data, length_ratio, paths_note, ratios_rem, approximate = \
                _scaled_surrogate(body, name, paths, osim_path, unscaled, scaled, groups,
                                  factors, scaling, mixed)
        if mixed:       # the muscles the surrogate does not hold: the scaled model's paths
            exact = exact_length_ratios(unscaled, scaled, body.joint_names)
            length_ratio = {m: length_ratio.get(m, exact[m]) for m in body.muscle_names}
            paths_note += f"; exact: the scaled model's own paths for the others ({name}.osim)"
    body_data = _body_data(body, name, paths_value, length_ratio, fmax_rule, str(settings_path),
                           source, f"./{name}.osim" if mixed else None)
    summary = {
        "source": source, "body": body.name, "settings": str(settings_path),
        "frames": int(len(times_s)), "time_s": [float(times_s[0]), float(times_s[-1])],
        "measurement_factors": {k: float(v) for k, v in scaling["measurements"].items()},
        "group_factors": factors,
        "body_factors": {k: [float(x) for x in v] for k, v in scaling["body_factors"].items()},
        "mass_kg": {b.name: float(b.mass) for b in scaled.bodies},
        **({"markers_added": scaling["markers_added"]} if scaling["markers_added"] else {}),
        **({"marker_placement": scaling["marker_placement"]}
           if "marker_placement" in scaling else {}),
        "fmax_rule": fmax_rule,
        "paths": paths_note,
        "approximate_paths": approximate,
        "path_length_ratio_at_default_pose": length_ratio,
        "remainder_ratio": ratios_rem,
    }
    if path_fit is not None:
        summary["path_fit"] = path_fit
    out.mkdir(parents=True, exist_ok=True)
    files[1].write_text(text)
    if scaled_data is not None and paths_value.startswith("./"):
        files[2].write_text(json.dumps(scaled_data, separators=(",", ":")) + "\n")
    files[0].write_text(_HEADER.format(source=source, settings=settings_path, body=body.name)
                        + yaml.safe_dump(body_data, sort_keys=False, width=100,
                                                       allow_unicode=True))
    files[3].write_text(json.dumps(summary, indent=1) + "\n")
    return ScaledBody(files[0], files[1], files[2] if scaled_data is not None else files[1],
                      files[3], summary)


def exact_length_ratios(unscaled: OsimModel, scaled: OsimModel,
                        joints: tuple[str, ...]) -> dict[str, float]:
    """l_MT(scaled) / l_MT(unscaled) per muscle at each model's default pose, on the models'
    exact paths (:class:`muscle_model.osim_paths.JointPaths` over ``joints``)."""
    from muscle_model.osim_paths import JointPaths

    lengths = []
    for model in (unscaled, scaled):
        jp = JointPaths(model, joints)
        values = {c.name: c.default_value for c in model.coordinates}
        lengths.append(dict(zip(jp.muscles, jp.lengths(np.array([values[j] for j in joints]))[0])))
    return {m: float(lengths[1][m] / lengths[0][m]) for m in lengths[0]}


def _scaled_surrogate(body: Body, name: str, paths: str | None, osim_path: Path,
                      unscaled: OsimModel, scaled: OsimModel, groups: dict, factors: dict,
                      scaling: dict, mixed: bool = False):
    """(paths value, scaled surrogate data, length ratios, summary note, remainder ratios,
    approximate muscles) of a body on a path surrogate (module docstring, step 3); ``mixed``:
    the surrogate holds some of the body's muscles, the others are on ``exact_paths``
    (``muscle_model.mixed_paths``), and the length ratios are those of its muscles."""
    data = _paths_data(str(body.muscle_model.parameters["paths"]))
    before = PathSurrogate(data)
    ratios_rem, approximate = {}, []
    if paths is None:
        ratios_rem = remainder_ratios(unscaled, scaled, groups, scaling["length_ratios"])
        try:
            scaled_data = scale_path_coefficients(data, factors, ratios_rem, name)
        except ValueError as exc:
            raise SubjectError(f"{body.path}: {exc}") from None
        paths_value, approximate = f"./{name}.paths.json", approximate_paths(
            unscaled, wrap_object_bodies(osim_path), groups, factors, data)
    else:
        scaled_data = _paths_data(paths)
        paths_value = paths if not Path(paths).suffix else f"./{name}.paths.json"
    after = PathSurrogate(scaled_data)
    held = set(before.muscles) if mixed else set(body.muscle_names)
    if after.coordinates != before.coordinates or not held <= set(after.muscles):
        raise SubjectError(f"path surrogate {paths!r}: coordinates {list(after.coordinates)} and "
                           f"muscles {list(after.muscles)} are not those of body {body.name!r}")
    q0 = _default_pose(before, unscaled)
    l_before, l_after = before.lengths(q0[None])[0], after.lengths(q0[None])[0]
    length_ratio = {m: float(l_after[after.muscles.index(m)] / l_before[i])
                    for i, m in enumerate(before.muscles)}
    note = ("scaled: muscle_model.path_scaling of " + str(body.muscle_model.parameters["paths"])
            if paths is None else f"given: {paths}")
    return paths_value, scaled_data, length_ratio, note, ratios_rem, approximate


def _refitted_surrogate(body: Body, name: str, scaled_text: str, data: dict,
                        progress=None) -> tuple[dict, dict]:
    """(surrogate data, summary note) of a body whose surrogate ``data`` was fitted at import
    (``nmloop model import``: a polynomial of the model's whole paths, no ``kinematics`` block
    of the parts the factors scale): fitted again, the way the import fitted it
    (``model_import.fit_paths``: the same number of samples and seed, from the body's
    ``NAME.import.json`` when it is beside it), on the scaled model's own geometry
    (``scaled_text``); it holds the muscles ``data`` holds (a mixed body keeps its split).
    The record (the scale summary's ``path_fit``) holds the fit's errors (mm) per muscle at
    its held-out poses and the muscles outside the acceptance."""
    from muscle_model.workers import default_jobs

    from .model_import import fit_paths, keep_passing, muscle_passes, path_errors

    report = body.path.with_name(f"{body.path.stem}.import.json")
    fitted = {}
    if report.is_file():
        fitted = json.loads(report.read_text()).get("approximated", {}).get("paths", {})
    try:
        model = parse_osim(scaled_text, f"{name}.osim", urdf_skeleton=False)
    except OsimError as exc:
        raise SubjectError(f"scaling body {body.name!r}: {exc}") from None
    muscles = [m["name"] for m in data["muscles"]]
    with tempfile.TemporaryDirectory(prefix="nmloop-scale-") as tmp:
        out = Path(tmp) / f"{name}.paths.json"
        result = fit_paths(model, out, fitted.get("n_samples"), int(fitted.get("seed") or 0),
                           progress, f"{name}.osim", default_jobs())
        if set(muscles) != {m.name for m in model.muscles}:
            keep_passing(out, muscles)
        refit = json.loads(out.read_text())
    errors = path_errors(result, muscles, f"{name}.osim")
    failing = [m for m, e in errors.items() if not muscle_passes(e)]
    return refit, {"n_samples": fitted.get("n_samples"), "seed": int(fitted.get("seed") or 0),
                   "errors_mm": errors, "outside_acceptance": failing}


def wrap_object_bodies(osim_path: str | Path) -> dict[str, str]:
    """Wrap object name → the body it is attached to, read from the .osim (any ``Wrap*``)."""
    root = ET.parse(osim_path).getroot()
    return {w.get("name"): body.get("name") for body in root.iter("Body")
            for w in body.iter() if w.tag.startswith("Wrap") and w.get("name")}


def approximate_paths(model: OsimModel, wrap_bodies: Mapping[str, str],
                      groups: Mapping[str, str], factors: Mapping[str, float],
                      data: dict) -> list[str]:
    """Muscles whose scaled surrogate is not exact: a wrap object of theirs that the surrogate
    leaves to its polynomial lies on, or their path points lie on, groups of different
    factors (the wrapped path is then not a scaled copy of the unscaled one)."""
    kin = data.get("kinematics") or {}
    muscles = [m["name"] for m in data["muscles"]]
    exact = {muscles[w["muscle"]]: {w["object"]} for w in kin.get("wraps", [])}
    for w in kin.get("multi_wraps", []):
        exact.setdefault(muscles[w["muscle"]], set()).update(o["object"] for o in w["objects"])
    out = []
    for m in model.muscles:
        if m.name not in muscles:       # not the surrogate's (mixed paths: the exact model's)
            continue
        left = [o for o in m.wrap_objects if o not in exact.get(m.name, set())]
        bodies = {p.body for p in m.path_points} | {wrap_bodies.get(o, "") for o in left}
        if left and len({factors[groups[b]] for b in bodies if b in groups}) > 1:
            out.append(m.name)
    return out


_HEADER = """# Generated by nmloop scale (neuromuscular_bringup.subject) from the markers of {source},
# scale settings {settings}: body {body} scaled to that subject (docs/subjects.md).
# model_file and paths: "./<file>" is beside this file; what was computed: <name>.scale.json.
"""


def _load(body_name: str) -> Body:
    try:
        return load_body(body_name)
    except BodyError as exc:
        raise SubjectError(str(exc)) from None


def _body_data(body: Body, name: str, paths: str, length_ratio: Mapping[str, float],
               fmax_rule: str, settings: str, source: str, exact_paths: str | None = None) -> dict:
    """The scaled body's description: the source's, with its files and MTUs scaled
    (``exact_paths``: the scaled model, for a body on mixed paths)."""
    data = yaml.safe_load(body.path.read_text())
    data["name"] = name
    data["description"] = (f"{body.name} scaled to the subject of {source} ({settings}; "
                           f"F_max rule {fmax_rule}): {data.get('description', '')}")
    data["plant"]["parameters"]["model_file"] = f"./{name}.osim"
    data.pop("markers", None)   # in the scaled .osim's MarkerSet now, scaled (and placed)
    data["muscles"]["parameters"]["paths"] = paths
    if exact_paths is not None:
        data["muscles"]["parameters"]["exact_paths"] = exact_paths
    data["muscles"]["list"] = ss.scale_mtu_parameters(data["muscles"]["list"], length_ratio,
                                                      fmax_rule)
    return data
