"""``nmloop model import`` and ``nmloop model check``: a user's OpenSim model as a body
directory of its own, with no OpenSim installed (issue "Bring your own OpenSim model").

:func:`import_model` reads an ``.osim`` (XML only, :func:`arm_dynamics.osim.parse_osim` with
``urdf_skeleton=False``: every element the project reads), applies the user's edits, and
writes ``OUT/`` holding

* ``NAME.yaml``: the body (:func:`body_description`, the one description of an .osim as a
  body; ``macaque_arm`` uses it too), its
  model file and path surrogate named ``./NAME.osim`` and ``./NAME.paths.json``, beside it
  (:func:`neuromuscular_common.body.beside_body`), as ``nmloop scale`` writes one;
* ``NAME.osim``: the source byte for byte, or, with ``--lock`` / ``--drop``, the source's XML
  with those edits (comments and layout kept);
* the meshes the model names (``mesh_file`` of OpenSim 4, ``geometry_file`` of OpenSim 3)
  that exist beside the source or in its ``Geometry/`` (where OpenSim looks first), at the
  same relative place, and the source directory's ``LICENSE*`` / ``COPYING*`` files;
* ``NAME.urdf`` when the skeleton is URDF-able (:func:`arm_dynamics.urdf.osim_to_urdf`);
* ``NAME.paths.json``: the path surrogate fitted on the model's own geometry
  (``muscle_model.path_fit.import_paths``), with a progress bar — when the body uses it.
  ``--paths`` (:data:`PATH_MODELS`) chooses the muscles' path model: ``surrogate`` (the fit,
  fast at run time), ``exact`` (no fit: ``paths: ./NAME.osim``, the model's own geometry
  every step, :class:`muscle_model.osim_paths.JointPaths` — exact, ≈ 0.15 s a step for the
  TSM) or ``auto`` (the default, per muscle: the surrogate for the muscles that meet
  :data:`ACCEPTANCE_MM` — ``NAME.paths.json`` then holds only those — and the exact paths
  of the model for the others, ``exact_paths: ./NAME.osim`` beside ``paths``,
  :class:`muscle_model.mixed_paths.MixedPaths`; all surrogate or all exact when every or
  no muscle passes; the fit's errors are reported either way, and which muscles use which);
* ``NAME.import.json``: the import report (:func:`import_report`): what was read (counts, and
  the passive forces the plant applies by element path: :func:`passive_forces`),
  what was approximated and how well (each muscle's path errors at held-out poses against
  the acceptance of :data:`ACCEPTANCE_MM`), what was left out and why (elements read past,
  unread constraints, the user's ``--drop``), the locks, the source's sha256, the project
  version. No time stamp: the same file and options give the same bytes.

Edits (OpenSim 4.6 semantics):

* ``--lock COORD=VALUE`` sets the coordinate's ``default_value`` to VALUE (rad for a rotational
  coordinate, m for a translational one) and ``locked`` true: OpenSim holds a locked
  coordinate at its value (``Coordinate::setLocked``). The name must be a coordinate of the
  model, VALUE finite and within its ``range``, and not a coupler's dependent coordinate
  (the coupling sets it).
* ``--range COORD=LO:HI`` sets the coordinate's ``range`` (rad or m): the motion the body is
  for, where the path fit samples and its polynomials are scaled (the TSM's scapula
  coordinates span ±π; a physiological neighbourhood of the default pose is what a
  polynomial can follow). LO < HI, finite, the ``default_value`` (or the lock) inside; the
  plant of an imported body has no ligaments, so the range does not change its dynamics.
* ``--drop [KIND:]NAME`` removes one element: a ``muscle`` or another ``force`` of the
  ForceSet, a ``constraint`` of the ConstraintSet, or a ``wrap`` object of a body's (or
  ground's) WrapObjectSet, together with the PathWraps of the muscle paths that name it
  (each listed in the report). Without KIND the name must be unique among those kinds.

The body's project choices, which the .osim does not hold (each recorded in the report's
``body_options``; a bad value is one line, exit 2):

* ``--spinal-row MUSCLE=ROW``: the muscle's row of P Table 3.3
  (:data:`afferent_mapper.segments.TABLE_3_3`; ``none``: no row); a muscle not named takes
  the row its name gives (``afferent_mapper.segments.row_for_muscle``), none if none does;
* ``--set SECTION.PARAM=VALUE``: a parameter of the plant kind (``plant``: ``osim_skeleton``,
  e.g. ``plant.ligaments=true``, ``plant.ligament_stiffness=500``) or of the muscle kind
  (``muscles``: ``hill_mtu``, e.g. ``muscles.activation_model=seed``), VALUE in YAML, of the
  parameter's type and passing its check; it replaces what the import writes (OpenSim's
  semantics: ``ligaments: false``, ``dampers: false``, ``activation_model: opensim``); the
  files and the curve set are the import's (``model_file``, ``paths``, ``exact_paths``,
  ``curve_set``: refused);
* ``--description TEXT``: the body's description (default: what was imported, from where);
* ``--curve-set NAME``: every muscle on the curve set NAME (``millard2012``, ``thelen2003``,
  ``degroote2016``) with NAME's OpenSim defaults where its class has another (their own curve
  properties are the other set's: not written; listed as ``curve_set_replaces``); default:
  ``thelen2003`` when every muscle is a Thelen2003Muscle, else ``millard2012``, and each
  muscle its class's curves with its own properties.

Nothing is ever overwritten: an existing ``OUT/NAME.*`` is refused before any work. The body
is written into a temporary directory beside ``OUT`` and moved into place at the end, so a
failure at any step (a bad lock, an unsupported element, a truncated file, a muscle whose
path cannot be computed) leaves no body: one line naming the file and the element
(:class:`ModelImportError`, a :class:`~arm_dynamics.osim.OsimError`: exit 2). A force the
reader does not model (:class:`arm_dynamics.osim.UnsupportedForce`) is refused so, with
``--drop force:NAME`` as the way around it.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence, TextIO

import numpy as np
import yaml

from afferent_mapper.segments import row_for_muscle
from arm_dynamics.osim import (CURVE_PROPERTY_DEFAULTS, MUSCLE_CLASSES, Muscle, OsimError,
                               OsimModel, UnsupportedForce, parse_osim)
from muscle_model.activation import MIN_ACTIVATION, TAU_ACTIVATION, TAU_DEACTIVATION
from muscle_model.degroote2016_curves import DeGrooteFregly2016Parameters
from muscle_model.millard2012_curves import PROPERTY_DEFAULTS as _MILLARD_PROPERTIES
from muscle_model.workers import default_jobs
from muscle_model.thelen2003_curves import ThelenCurveParameters
from neuromuscular_common.errors import BadInput

#: The acceptance of issue 17, per muscle at held-out poses (mm): (RMS, max) of the MTU
#: length error and of every moment arm's error about every free coordinate.
ACCEPTANCE_MM: dict[str, tuple[float, float]] = {"length": (0.5, 2.0), "moment_arm": (1.0, 3.0)}
DROP_KINDS = ("muscle", "force", "constraint", "wrap")   #: what ``--drop`` removes
REPORT_FORMAT = 1                                         #: NAME.import.json's format
_HINT = ("nmloop model import --drop [KIND:]NAME leaves out a muscle, force, constraint or wrap "
         "object, --lock COORD=VALUE fixes a coordinate")


class ModelImportError(OsimError):
    """A model that cannot be imported as asked; one line naming the file and the element."""


@dataclass(frozen=True)
class Drop:
    """One element removed by ``--drop``: its kind, name, path in the file and what went
    with it (the PathWraps naming a dropped wrap object)."""

    kind: str
    name: str
    element: str
    also: tuple[str, ...] = ()


@dataclass
class ImportResult:
    """What :func:`import_model` wrote: the body file, every file beside it, the report."""

    body_file: Path
    files: list[Path]
    report: dict = field(default_factory=dict)


# ------------------------------------------------------------------ the body description

#: the curve properties each curve set applies (:func:`muscle_model.curve_sets.curve_set_with_properties`)
_APPLIED_CURVES = {"millard2012": set(_MILLARD_PROPERTIES),
                   "thelen2003": {f for f in ThelenCurveParameters.__dataclass_fields__},
                   "degroote2016": {f for f in DeGrooteFregly2016Parameters.__dataclass_fields__}
                   - {"fiber_damping"}}

#: .osim dynamics property → the hill_mtu per-muscle key it is written as, and the value the
#: kind uses for a muscle without the key (its parameter defaults; v_max: MTUParameters' 10)
_OWN_KEYS = {"max_contraction_velocity": ("max_contraction_velocity", 10.0),
             "activation_time_constant": ("activation_time_constant", TAU_ACTIVATION),
             "deactivation_time_constant": ("deactivation_time_constant", TAU_DEACTIVATION),
             "minimum_activation": ("min_activation", MIN_ACTIVATION),
             "fiber_damping": ("fiber_damping", 0.0)}


def own_muscle_entries(muscle: Muscle, curve_set: str, tendon: str = "elastic") -> dict:
    """The per-muscle ``hill_mtu`` keys of a muscle's own .osim properties
    (``Muscle.properties``), only where they differ from what the kind would use without them:
    ``curve_set`` where the class's (:data:`arm_dynamics.osim.MUSCLE_CURVE_SET`;
    DeGrooteFregly2016Muscle → degroote2016) is not the body's ``curve_set``;
    ``curve_properties`` (.osim names) where they differ from the class's OpenSim 4.6 defaults;
    ``tendon`` "rigid" / "elastic" from ``ignore_tendon_compliance`` where it is not the body's
    ``tendon``; v_max, τ_act, τ_deact and a_min where they differ from the kind's defaults
    (10 l_opt/s, 10 ms, 40 ms, 0.01; a Thelen muscle without its own time constants gets
    OpenSim's class defaults 15/50 ms written), and ``fiber_damping`` where not 0 (Millard's
    OpenSim default is 0.1). Not written (the kind does not model them): default_activation, ignore_activation_dynamics, maximum_pennation_angle and
    DeGroote's tendon_compliance_dynamics_mode, default_normalized_tendon_force,
    activation_dynamics_smoothing. {} for a class without a property table."""
    p = muscle.properties
    if p is None:
        return {}
    out: dict = {}
    if p.curve_set != curve_set:
        out["curve_set"] = p.curve_set
    own_tendon = "rigid" if p.ignore_tendon_compliance else "elastic"
    if own_tendon != tendon:
        out["tendon"] = own_tendon
    for prop, (key, kind_default) in _OWN_KEYS.items():
        if getattr(p, prop) != kind_default:
            out[key] = float(getattr(p, prop))
    defaults = CURVE_PROPERTY_DEFAULTS[p.class_name]
    curves = {k: v for k, v in p.curves if v != defaults[k] and k in _APPLIED_CURVES[p.curve_set]}
    if curves:
        out["curve_properties"] = {k: (v if isinstance(v, (bool, str)) else float(v))
                                   for k, v in curves.items()}
    return out


def body_description(model: OsimModel, model_file: str, name: str, description: str,
                     paths: str | None = None, curve_set: str = "millard2012",
                     spinal_rows: dict[str, str | None] | None = None,
                     own_properties: bool = False, tendon: str = "elastic") -> dict:
    """The project's body description (a body file's content) of an OpenSim model: its
    coordinates as joints with their ranges, the plant kind ``osim_skeleton`` on the file and,
    with ``paths`` (a path surrogate of the model's muscles), its muscles as Hill-type MTUs
    (kind ``hill_mtu``: F_max, l_opt, l_s, pennation of the file; spindle law heaviside; the
    P Table 3.3 row from ``spinal_rows``, else found from the name by
    ``afferent_mapper.segments.row_for_muscle``, None for no row) and the controller kind
    ``excitation_pattern`` with zero excitations (the default) and ``computed_muscle_control``
    (P 2.16-2.19, for replays of motion capture on the model's markers).

    ``own_properties``: also the muscles' own .osim properties (:func:`own_muscle_entries`),
    the kind's ``tendon`` parameter set to ``tendon`` (OpenSim's default, a compliant tendon:
    "elastic"). Off by default (``macaque_arm``: the seed's derived body, made with the curve
    set's defaults); :func:`import_model` writes them."""
    body = {"name": name, "description": description,
            "joints": [{"name": c.name, "lower": float(c.range[0]), "upper": float(c.range[1])}
                       for c in model.coordinates],
            "plant": {"kind": "osim_skeleton", "parameters": {"model_file": model_file}}}
    if paths is None:
        return body
    rows = spinal_rows or {}
    kind_parameters = {"paths": paths, "curve_set": curve_set}
    if own_properties:
        kind_parameters["tendon"] = tendon
    body["muscles"] = {
        "kind": "hill_mtu", "parameters": kind_parameters,
        "list": [{"name": m.name, "spindle_law": "heaviside",
                  "spinal_row": rows[m.name] if m.name in rows else row_for_muscle(m.name),
                  "max_isometric_force": float(m.max_isometric_force),
                  "optimal_fibre_length": float(m.optimal_fiber_length),
                  "tendon_slack_length": float(m.tendon_slack_length),
                  "pennation_at_optimal": float(m.pennation_angle_at_optimal),
                  **(own_muscle_entries(m, curve_set, tendon) if own_properties else {})}
                 for m in model.muscles]}
    n = len(model.muscles)
    body["controllers"] = {"excitation_pattern": {"excitation": [0.0] * n,
                                                  "pulse_excitation": [0.0] * n},
                           "computed_muscle_control": {}}
    body["default_controller"] = "excitation_pattern"
    return body


# ------------------------------------------------------------------ reading and editing

def read_model_xml(path: Path) -> tuple[bytes, ET.Element]:
    """The bytes of an .osim file and its XML tree (comments kept, for a faithful edited
    copy); a truncated or malformed file is a :class:`ModelImportError` naming it, in the
    form :func:`arm_dynamics.osim.parse_osim` uses."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ModelImportError(f"{path}: no such .osim file") from None
    except OSError as exc:
        raise ModelImportError(f"{path}: cannot read: {exc.strerror or exc}") from None
    parser = ET.XMLParser(target=ET.TreeBuilder(insert_comments=True))
    try:
        parser.feed(data)
        root = parser.close()
    except ET.ParseError as exc:
        raise ModelImportError(f"{path}: not well-formed XML: {exc}") from None
    return data, root


def _model_element(root: ET.Element, source: str) -> ET.Element:
    model = root.find("Model")
    if root.tag != "OpenSimDocument" or model is None:
        raise ModelImportError(f"{source}: {root.tag}: not an OpenSim model (the root element "
                               "must be OpenSimDocument holding a Model)")
    return model


def _objects(parent: ET.Element | None) -> list[ET.Element]:
    objs = parent.find("objects") if parent is not None else None
    return [e for e in (objs if objs is not None else []) if isinstance(e.tag, str)]


def _is_muscle(tag: str) -> bool:
    """A ForceSet object that :func:`arm_dynamics.osim.parse_osim` reads as a muscle."""
    return tag in MUSCLE_CLASSES or tag.endswith("Muscle") or "Muscle_" in tag


def _frames(model: ET.Element) -> list[ET.Element]:
    """Ground (OpenSim 4) and the bodies: the elements that hold WrapObjectSets."""
    ground = model.find("Ground")
    return ([ground] if ground is not None else []) + _objects(model.find("BodySet"))


def droppable(model: ET.Element) -> dict[str, list[tuple[str, ET.Element, ET.Element]]]:
    """Kind (:data:`DROP_KINDS`) → [(element path, element, its parent)] of what ``--drop``
    can remove, in file order."""
    out: dict[str, list[tuple[str, ET.Element, ET.Element]]] = {k: [] for k in DROP_KINDS}
    for set_tag, kinds in (("ForceSet", ("muscle", "force")), ("ConstraintSet", ("constraint",))):
        holder = model.find(set_tag)
        parent = holder.find("objects") if holder is not None else None
        for e in _objects(holder):
            kind = kinds[0] if len(kinds) == 1 or _is_muscle(e.tag) else kinds[1]
            out[kind].append((f"{set_tag}/{e.tag} {e.get('name', '')!r}", e, parent))
    for f in _frames(model):
        holder = f.find("WrapObjectSet")
        parent = holder.find("objects") if holder is not None else None
        for w in _objects(holder):
            out["wrap"].append((f"{f.tag} {f.get('name', '')!r}/WrapObjectSet/{w.tag} "
                                f"{w.get('name', '')!r}", w, parent))
    return out


def parse_drop(text: str) -> tuple[str | None, str]:
    """``[KIND:]NAME`` → (kind or None, name); a ModelImportError for an unknown kind."""
    kind, sep, name = text.partition(":")
    if not sep:
        return None, text
    if kind not in DROP_KINDS:
        raise ModelImportError(f"--drop {text!r}: unknown kind {kind!r}; give NAME or "
                               f"KIND:NAME with KIND one of {list(DROP_KINDS)}")
    return kind, name


def apply_drops(model: ET.Element, drops: Sequence[str], source: str) -> list[Drop]:
    """Remove each ``--drop`` element from the XML tree (module docstring); the removed
    ones, in the order given."""
    done: list[Drop] = []
    for text in drops:
        kind, name = parse_drop(text)
        table = droppable(model)
        hits = [(k, path, e, parent) for k in (DROP_KINDS if kind is None else (kind,))
                for path, e, parent in table[k] if e.get("name") == name]
        if not hits:
            known = {k: [e.get("name") for _, e, _ in v] for k, v in table.items() if v}
            raise ModelImportError(
                f"{source}: --drop {text!r}: no {kind or ' or '.join(DROP_KINDS)} named {name!r} "
                f"(the model has: " + "; ".join(f"{k} {', '.join(map(str, v))}"
                                                for k, v in known.items()) + ")")
        if len(hits) > 1:
            raise ModelImportError(f"{source}: --drop {text!r}: {len(hits)} elements are named "
                                   f"{name!r} ({', '.join(h[1] for h in hits)}): give "
                                   "KIND:NAME")
        k, path, elem, parent = hits[0]
        parent.remove(elem)
        also: list[str] = []
        if k == "wrap":
            also = _remove_path_wraps(model, name)
        done.append(Drop(k, name, path, tuple(also)))
    return done


def _remove_path_wraps(model: ET.Element, wrap: str) -> list[str]:
    """Remove every PathWrap naming the wrap object ``wrap`` from the muscle paths; their
    element paths."""
    removed = []
    for f in _objects(model.find("ForceSet")):
        for path_wrap_set in f.iter("PathWrapSet"):
            parent = path_wrap_set.find("objects")
            for pw in _objects(path_wrap_set):
                if (pw.findtext("wrap_object") or "").strip() == wrap:
                    parent.remove(pw)
                    removed.append(f"ForceSet/{f.tag} {f.get('name', '')!r}/PathWrapSet/"
                                   f"PathWrap {pw.get('name', '')!r}")
    return removed


def parse_lock(text: str) -> tuple[str, float]:
    """``COORD=VALUE`` → (coordinate, value); a ModelImportError if it is not that form or
    VALUE is not a finite number."""
    name, sep, raw = text.partition("=")
    try:
        value = float(raw)
    except ValueError:
        value = math.nan
    if not sep or not name or not math.isfinite(value):
        raise ModelImportError(f"--lock {text!r}: not COORD=VALUE with VALUE a finite number "
                               "(rad or m, the coordinate's unit)")
    return name, value


def parse_range(text: str) -> tuple[str, float, float]:
    """``COORD=LO:HI`` → (coordinate, LO, HI); a ModelImportError if it is not that form or
    LO < HI are not finite numbers."""
    name, sep, raw = text.partition("=")
    lo_text, colon, hi_text = raw.partition(":")
    try:
        lo, hi = float(lo_text), float(hi_text)
    except ValueError:
        lo = hi = math.nan
    if not sep or not colon or not name or not (math.isfinite(lo) and math.isfinite(hi)) \
            or not lo < hi:
        raise ModelImportError(f"--range {text!r}: not COORD=LO:HI with LO < HI finite numbers "
                               "(rad or m, the coordinate's unit)")
    return name, lo, hi


#: the sections ``--set SECTION.PARAM=VALUE`` sets, their role in the body file
#: (:mod:`neuromuscular_common.registry`) and kind
SET_SECTIONS = {"plant": ("plant", "osim_skeleton"), "muscles": ("muscles", "hill_mtu")}
#: kind parameters the command itself writes (the files beside the body, the curve set)
SET_BY_IMPORT = {"plant": {"model_file": "the body's NAME.osim"},
                 "muscles": {"paths": "--paths", "exact_paths": "--paths",
                             "curve_set": "--curve-set"}}


def parse_set(text: str) -> tuple[str, str, Any]:
    """``SECTION.PARAM=VALUE`` (SECTION ``plant`` or ``muscles``, VALUE in YAML) →
    (section, parameter, value), checked against the kind's parameter table (its type and its
    check, :mod:`neuromuscular_common.parameters`); a ModelImportError naming what is wrong."""
    from neuromuscular_common.parameters import resolve
    from neuromuscular_common.registry import kind

    key, sep, raw = text.partition("=")
    section, dot, param = key.partition(".")
    if not sep or not dot or not param:
        raise ModelImportError(f"--set {text!r}: not SECTION.PARAM=VALUE with SECTION one of "
                               f"{list(SET_SECTIONS)}")
    if section not in SET_SECTIONS:
        raise ModelImportError(f"--set {text!r}: unknown section {section!r}; one of "
                               f"{list(SET_SECTIONS)} (the plant's or the muscles' kind)")
    role, kind_name = SET_SECTIONS[section]
    table = kind(role, kind_name).parameters
    if param not in table:
        raise ModelImportError(f"--set {text!r}: the {section} kind {kind_name!r} has no "
                               f"parameter {param!r}; it has {', '.join(sorted(table))}")
    if param in SET_BY_IMPORT[section]:
        raise ModelImportError(f"--set {text!r}: {section}.{param} is written by the import "
                               f"({SET_BY_IMPORT[section][param]})")
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError:
        raise ModelImportError(f"--set {text!r}: VALUE is not YAML") from None
    default = table[param].default
    numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
    same = (isinstance(value, bool) if isinstance(default, bool)
            else numeric if isinstance(default, float)
            else isinstance(value, int) and not isinstance(value, bool) if isinstance(default, int)
            else isinstance(value, type(default)))
    if not same:
        raise ModelImportError(f"--set {text!r}: {section}.{param} takes a "
                               f"{type(default).__name__} (its default {default!r})")
    if isinstance(default, float):
        value = float(value)
    try:
        resolve({param: table[param]}, {param: value})
    except BadInput as exc:
        raise ModelImportError(f"--set {text!r}: {exc}") from None
    return section, param, value


def parse_spinal_row(text: str) -> tuple[str, str | None]:
    """``MUSCLE=ROW`` → (muscle, row of P Table 3.3, or None for ``none``: no row); a
    ModelImportError if it is not that form or ROW is not a row of
    :data:`afferent_mapper.segments.TABLE_3_3`."""
    from afferent_mapper.segments import TABLE_3_3

    muscle, sep, row = text.partition("=")
    if not sep or not muscle or not row:
        raise ModelImportError(f"--spinal-row {text!r}: not MUSCLE=ROW (ROW a row of P Table "
                               "3.3, or none)")
    if row.lower() in ("none", "null"):
        return muscle, None
    if row not in TABLE_3_3:
        raise ModelImportError(f"--spinal-row {text!r}: {row!r} is not a row of P Table 3.3; "
                               f"the rows are {', '.join(TABLE_3_3)} (or none)")
    return muscle, row


def check_ranges(model: OsimModel, ranges: Mapping[str, tuple[float, float]]) -> None:
    """Each range names a coordinate of the model and holds its default value (ModelImportError
    naming the file and the coordinate otherwise)."""
    coords = {c.name: c for c in model.coordinates}
    for name, (lo, hi) in ranges.items():
        c = coords.get(name)
        if c is None:
            raise ModelImportError(f"{model.source}: --range {name}={lo:g}:{hi:g}: no coordinate "
                                   f"{name!r}; the coordinates are {', '.join(coords)}")
        if not lo <= c.default_value <= hi:
            raise ModelImportError(f"{model.source}: Coordinate {name!r}: --range {lo:g}:{hi:g} "
                                   f"leaves out its default value {c.default_value:g}")


def apply_ranges(model: ET.Element, ranges: Mapping[str, tuple[float, float]]) -> None:
    """Set ``range`` of each coordinate of ``ranges`` in the XML tree."""
    for c in model.iter("Coordinate"):
        if c.get("name") in ranges:
            e = c.find("range")
            if e is None:
                e = ET.SubElement(c, "range")
            lo, hi = ranges[c.get("name")]
            e.text = f"{float(lo)!r} {float(hi)!r}"


def check_locks(model: OsimModel, locks: Mapping[str, float]) -> None:
    """Each lock names a coordinate of the model, within its range, that no enforced
    coupler sets (ModelImportError naming the file and the coordinate otherwise)."""
    coords = {c.name: c for c in model.coordinates}
    dependent = {c.dependent: c.name for c in model.couplers if c.enforced}
    for name, value in locks.items():
        c = coords.get(name)
        if c is None:
            raise ModelImportError(f"{model.source}: --lock {name}={value:g}: no coordinate "
                                   f"{name!r}; the coordinates are {', '.join(coords)}")
        lo, hi = float(c.range[0]), float(c.range[1])
        if not lo <= value <= hi:
            unit = "m" if c.motion_type == "translational" else "rad"
            raise ModelImportError(f"{model.source}: Coordinate {name!r}: --lock value {value:g} "
                                   f"{unit} is outside its range [{lo:g}, {hi:g}] {unit}")
        if name in dependent:
            raise ModelImportError(f"{model.source}: Coordinate {name!r}: --lock on a coordinate "
                                   f"the CoordinateCouplerConstraint {dependent[name]!r} sets; "
                                   "lock its independent coordinate instead")


def apply_locks(model: ET.Element, locks: Mapping[str, float]) -> None:
    """Set ``default_value`` and ``locked`` of each locked coordinate in the XML tree."""
    for c in model.iter("Coordinate"):
        name = c.get("name")
        if name not in locks:
            continue
        for tag, text in (("default_value", repr(float(locks[name]))), ("locked", "true")):
            e = c.find(tag)
            if e is None:
                e = ET.SubElement(c, tag)
            e.text = text


def _xml_text(root: ET.Element) -> str:
    return '<?xml version="1.0" encoding="UTF-8" ?>\n' + ET.tostring(root, encoding="unicode") + "\n"


# ------------------------------------------------------------------ the report

def passive_forces(model: OsimModel) -> list[str]:
    """The element paths (``ForceSet/Class 'name'``, file order within each class) of the
    passive forces the body's plant applies: CoordinateLimitForces, SpringGeneralizedForces,
    Ligaments, PathSprings, BushingForces, PointToPointSprings (``arm_dynamics.model_forces``)."""
    groups = (model.coordinate_limit_forces, model.spring_generalized_forces, model.ligaments,
              model.path_springs, model.bushing_forces, model.point_to_point_springs)
    return [f"ForceSet/{type(f).__name__} {f.name!r}" for g in groups for f in g]


def read_counts(model: OsimModel, xml_model: ET.Element) -> dict:
    """What was read: bodies (ground excluded), joints by type, coordinates (with the locked
    and the coupled ones), constraints by class, muscles by class, the other forces read by
    class (the CoordinateActuators and the passive forces; those read past are in
    :func:`left_out`) and the passive forces the plant applies by element path
    (:func:`passive_forces`), wrap objects by class, markers; from the model read and (the
    classes the reader reads past) its XML."""
    applied = passive_forces(model)
    forces = Counter(["CoordinateActuator"] * len(model.coordinate_actuators)
                     + [e.split(" ", 1)[0].split("/", 1)[1] for e in applied])
    wraps = Counter(w.tag for f in _frames(xml_model) for w in _objects(f.find("WrapObjectSet")))
    constraints = Counter(e.tag for e in _objects(xml_model.find("ConstraintSet")))
    return {
        "bodies": len(model.bodies) - 1,
        "joints": dict(sorted(Counter(j.type for j in model.joints).items())),
        "coordinates": len(model.coordinates),
        "coordinates_locked": [c.name for c in model.coordinates if c.locked],
        "coordinates_coupled": [c.dependent for c in model.couplers if c.enforced],
        "couplers": len(model.couplers),
        "point_constraints": len(model.point_constraints),
        "constraints": dict(sorted(constraints.items())),
        "muscles": dict(sorted(Counter(m.class_name for m in model.muscles).items())),
        "forces": dict(sorted(forces.items())),
        "passive_forces": applied,
        "wraps": dict(sorted(wraps.items())),
        "markers": len(model.markers),
    }


def left_out(model: OsimModel, drops: Sequence[Drop]) -> dict:
    """What is not in the body, with why: the elements the reader reads past
    (``OsimModel.skipped``), the constraints not read (``unread_constraints``), and the
    ``--drop``'ed elements."""
    return {
        "read_past": [{"element": e, "why": why} for e, why in model.skipped],
        "unread_constraints": [{"element": f"ConstraintSet/{cls} {name!r}",
                                "why": "a disabled constraint (isEnforced false): not read"}
                               for cls, name in model.unread_constraints],
        "dropped": [{"element": d.element, "kind": d.kind, "why": "--drop", "also": list(d.also)}
                    for d in drops],
    }


_ERROR_KEYS = (("length_rms_mm", "length", 0), ("length_max_mm", "length", 1),
               ("moment_arm_rms_mm", "moment_arm", 0), ("moment_arm_max_mm", "moment_arm", 1))


def path_errors(result: Mapping[str, Any], muscles: Sequence[str], source: str) -> dict:
    """Per muscle, in model order: its path errors in mm (``length_rms_mm``,
    ``length_max_mm``, ``moment_arm_rms_mm``, ``moment_arm_max_mm``) and ``pass`` against
    :data:`ACCEPTANCE_MM`, from what ``import_paths`` returned: a mapping of the muscles
    (under ``"muscles"`` or ``"validation"``, or the result itself), each with those keys in
    mm, or in m as ``..._m`` or bare (``length_rms``, …: ``path_fit.ERROR_KEYS``), and
    optionally ``n`` (the held-out poses, kept as ``heldout_poses``). A muscle without them is
    a ModelImportError: a body is never written without its validation."""
    table = result.get("muscles", result.get("validation", result))
    if isinstance(table, list):
        table = {m.get("name"): m for m in table if isinstance(m, Mapping)}
    out = {}
    for name in muscles:
        row = table.get(name) if isinstance(table, Mapping) else None
        if not isinstance(row, Mapping):
            raise ModelImportError(f"{source}: muscle {name!r}: the path fit returned no "
                                   "validation errors for it; no body written")
        values = {}
        for key, _, _ in _ERROR_KEYS:
            if key in row:
                values[key] = float(row[key])
            elif key[:-3] + "_m" in row or key[:-3] in row:
                values[key] = 1e3 * float(row.get(key[:-3] + "_m", row.get(key[:-3])))
            else:
                raise ModelImportError(f"{source}: muscle {name!r}: the path fit returned no "
                                       f"{key} (nor {key[:-3]} in m); no body written")
        if "n" in row:
            values["heldout_poses"] = int(row["n"])
        out[name] = {**values, "pass": muscle_passes(values)}
    return out


def muscle_passes(errors: Mapping[str, float]) -> bool:
    """True if a muscle's errors (mm) are all within :data:`ACCEPTANCE_MM`."""
    return all(math.isfinite(errors[k]) and errors[k] <= ACCEPTANCE_MM[what][i]
               for k, what, i in _ERROR_KEYS)


def project_version() -> str:
    """The project's version (the neuromuscular_bringup package's)."""
    try:
        from importlib.metadata import version

        return version("neuromuscular_bringup")
    except Exception:  # noqa: BLE001 - an uninstalled checkout: its package.xml
        xml = Path(__file__).resolve().parents[1] / "package.xml"
        return ET.parse(xml).getroot().findtext("version", "unknown")


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


# ------------------------------------------------------------------ files beside the model

def mesh_files(xml_model: ET.Element, source_dir: Path) -> tuple[list[str], list[str]]:
    """(found, missing): the meshes the model names (``mesh_file``, ``geometry_file``), as
    paths relative to the source directory (``Geometry/x.vtp`` if only there), sorted."""
    found, missing = set(), set()
    for e in xml_model.iter():
        if e.tag not in ("mesh_file", "geometry_file") or not (e.text or "").strip():
            continue
        for name in e.text.split():
            rel = Path(name)
            if rel.is_absolute() or ".." in rel.parts:
                missing.add(name)
                continue
            for candidate in (rel, Path("Geometry") / rel):
                if (source_dir / candidate).is_file():
                    found.add(candidate.as_posix())
                    break
            else:
                missing.add(name)
    return sorted(found), sorted(missing)


def licence_files(source_dir: Path) -> list[str]:
    """The licence files beside the source (``LICENSE*``, ``COPYING*``), sorted."""
    return sorted(p.name for p in source_dir.iterdir()
                  if p.is_file() and p.name.upper().startswith(("LICENSE", "LICENCE", "COPYING")))


# ------------------------------------------------------------------ progress

class ProgressBar:
    """A text progress bar on a stream (``[#####-----] 12/33 name``, redrawn in place on a
    terminal, a line per tenth otherwise); called as ``bar(done, total, label="")``."""

    def __init__(self, what: str, stream: TextIO | None = None, width: int = 30) -> None:
        self.what, self.stream, self.width = what, stream or sys.stderr, width
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last_tenth = -1

    def __call__(self, done: int, total: int, label: str = "", *_: Any) -> None:
        total = max(int(total), 1)
        done = min(max(int(done), 0), total)
        filled = self.width * done // total
        line = (f"  {self.what} [{'#' * filled}{'-' * (self.width - filled)}] "
                f"{done}/{total} {label}".rstrip())
        if self._tty:
            self.stream.write("\r" + line.ljust(self.width + 40) + ("\n" if done == total else ""))
        elif (tenth := 10 * done // total) > self._last_tenth:
            self._last_tenth = tenth
            self.stream.write(line + "\n")
        self.stream.flush()


# ------------------------------------------------------------------ the import

def body_files(out: Path, name: str) -> list[Path]:
    """The files ``OUT/NAME.*`` that exist (an import refuses them all)."""
    return sorted(p for p in out.glob(f"{glob_escape(name)}.*")) if out.is_dir() else []


def glob_escape(text: str) -> str:
    return "".join(f"[{c}]" if c in "*?[" else c for c in text)


def _check_name(name: str) -> None:
    if not name or name in (".", "..") or any(c in name for c in "/\\") or name.startswith("."):
        raise ModelImportError(f"--name {name!r}: a body name is a file name without '/' "
                               "(it names NAME.yaml, NAME.osim, ...)")


def _curve_set(model: OsimModel) -> str:
    """The body's curve set: Thelen 2003's when every muscle is a Thelen2003Muscle (arm26),
    Millard 2012's otherwise (limblab-arm's Schutte muscles)."""
    classes = {m.class_name for m in model.muscles}
    return "thelen2003" if classes == {"Thelen2003Muscle"} else "millard2012"


def pose_sampler(model: OsimModel, max_draws: int = 20) -> Callable[[int, np.random.Generator], np.ndarray]:
    """The poses the path fit samples, ``sample(n, rng)`` → (n, n_coords) in
    ``model.coordinate_names`` order (rad or m): each free coordinate uniform in its range, a
    locked one at its ``default_value`` (its lock), each enforced coupler's dependent
    coordinate from its independent ones (:func:`arm_dynamics.osim.coupled_values`, as
    OpenSim's ``assemble`` sets it). A pose whose coupling puts a clamped dependent coordinate
    outside its range cannot be assembled by OpenSim; it is drawn again (rejection: the poses
    are uniform over the assemblable set), a ModelImportError if fewer than one in
    ``max_draws`` can be. Point and weld constraints are not projected: the poses are open-chain, a
    superset of the assembled ones."""
    from arm_dynamics.osim import coupled_values, free_coordinates

    names = model.coordinate_names
    coords = {c.name: c for c in model.coordinates}
    free = [n for n in free_coordinates(model) if not coords[n].locked]
    cols = [names.index(n) for n in free]
    lo = np.array([coords[n].range[0] for n in free], float)
    hi = np.array([coords[n].range[1] for n in free], float)
    base = np.array([coords[n].default_value for n in names], float)
    coupled = any(c.enforced for c in model.couplers)

    def sample(n: int, rng: np.random.Generator) -> np.ndarray:
        out: list[np.ndarray] = []
        for _ in range(max_draws):
            q = np.tile(base, (n, 1))
            q[:, cols] = lo + rng.random((n, len(free))) * (hi - lo)
            if not coupled:
                return q
            for row in q:
                try:
                    v = coupled_values(model, dict(zip(free, row[cols])))
                except OsimError:
                    continue                      # not assemblable: drawn again
                out.append(np.array([v[c] for c in names]))
                if len(out) == n:
                    return np.array(out)
        raise ModelImportError(f"{model.source}: fewer than 1 in {max_draws} poses uniform in "
                               "the coordinate ranges satisfy the couplers with the clamped "
                               "coordinates in range: narrow the ranges or --lock coordinates")
    return sample


def body_joints(model: OsimModel) -> tuple[str, ...]:
    """The body's joints: what the plant integrates and publishes
    (:func:`arm_dynamics.skeleton.joint_names_of`): every coordinate of a model the URDF path
    holds, else every coordinate but the locked ones (the .osim copy's, ``--lock``)."""
    from arm_dynamics.skeleton import _urdf_able, joint_names_of

    return joint_names_of(model, not _urdf_able(model))


#: the largest change of a coordinate (rad or m) the projection onto the loop constraints may
#: make to a drawn pose: farther, the draw was far from the loop (projections of uniform draws
#: over the TSM's ±π scapula ranges wind whole turns) and it is drawn again
MAX_PROJECTION_CHANGE = 0.5


def joint_pose_sampler(model: OsimModel, joints: Sequence[str], max_draws: int = 50,
                       jobs: int = 1) -> Callable[[int, np.random.Generator], np.ndarray]:
    """The fit's poses over the body's joints, ``sample(n, rng)`` → (n, n_joints):
    :func:`pose_sampler`'s (free coordinates uniform in their ranges, couplers followed),
    then, when the model has enforced PointConstraints (the TSM's AC joint) or
    WeldConstraints, each projected onto them with the least change of the independent coordinates
    (:meth:`arm_dynamics.osim_multibody.OsimMultibody.project`, as OpenSim's ``assemble``):
    the poses the plant can reach. A pose that cannot be closed, that the projection moves by
    more than :data:`MAX_PROJECTION_CHANGE` in a coordinate, or that it leaves outside a
    coordinate's range (where the surrogate's polynomials are not scaled to go) is drawn
    again; a ModelImportError if fewer than one in ``max_draws`` is kept. ``jobs``: worker
    processes projecting a round of draws (``muscle_model.workers.ordered_map``; the same
    poses with any number: every round is drawn whole, its rows kept in order)."""
    from muscle_model.workers import ordered_map

    names = model.coordinate_names
    cols = [names.index(j) for j in joints]
    open_chain = pose_sampler(model, max_draws)
    if not any(c.enforced for c in model.point_constraints + model.weld_constraints):
        return lambda n, rng: open_chain(n, rng)[:, cols]
    from arm_dynamics.osim_multibody import OsimMultibody

    multibody = OsimMultibody(model)
    if tuple(multibody.joint_names) != tuple(joints):
        raise ModelImportError(f"{model.source}: the plant's joints {list(multibody.joint_names)} "
                               f"are not the body's {list(joints)}")
    coords = {c.name: c for c in model.coordinates}
    lower = np.array([coords[j].range[0] for j in joints], dtype=float)
    upper = np.array([coords[j].range[1] for j in joints], dtype=float)

    def closed(rows: np.ndarray) -> list[np.ndarray | None]:
        """Each row projected onto the loops, None where it is drawn again."""
        kept: list[np.ndarray | None] = []
        for row in rows:
            try:
                q = multibody.project(row)[0]
            except OsimError:
                q = None                          # the loop cannot close there: drawn again
            if q is not None and (np.abs(q - row).max() > MAX_PROJECTION_CHANGE
                                  or np.any(q < lower) or np.any(q > upper)):
                q = None
            kept.append(q)
        return kept

    def sample(n: int, rng: np.random.Generator) -> np.ndarray:
        out: list[np.ndarray] = []
        for _ in range(max_draws):
            rows = open_chain(n, rng)[:, cols]
            size = -(-len(rows) // (4 * jobs))
            for part in ordered_map(closed, [rows[i:i + size] for i in range(0, len(rows), size)],
                                    jobs):
                out.extend(q for q in part if q is not None)
                if len(out) >= n:
                    return np.array(out[:n])
        raise ModelImportError(f"{model.source}: fewer than 1 in {max_draws} poses uniform in "
                               "the coordinate ranges close the point and weld constraints within "
                               f"{MAX_PROJECTION_CHANGE} of the draw and inside the ranges: "
                               "narrow the ranges or --lock coordinates")
    return sample


def path_model_used(requested: str, errors: Mapping[str, Mapping]) -> str:
    """The body's path model: "exact" (``--paths exact``, or ``auto`` with no muscle within
    :data:`ACCEPTANCE_MM`), "surrogate" (``--paths surrogate``, or ``auto`` with every muscle
    within it) or "mixed" (``auto`` otherwise: the surrogate of the passing muscles, the exact
    paths of the others, :class:`muscle_model.mixed_paths.MixedPaths`)."""
    if requested != "auto":
        return requested
    passing = [muscle_passes(e) for e in errors.values()]
    return "exact" if not any(passing) else "surrogate" if all(passing) else "mixed"


def keep_passing(surrogate: Path, muscles: Sequence[str]) -> None:
    """Rewrite the fitted surrogate ``surrogate`` with only ``muscles``
    (:func:`muscle_model.mixed_paths.surrogate_subset`; the file's JSON layout,
    ``path_fit.write_json``)."""
    from muscle_model.mixed_paths import surrogate_subset
    from muscle_model.path_fit import write_json

    write_json(surrogate_subset(json.loads(surrogate.read_text()), muscles), surrogate)


def fit_paths(model: OsimModel, out_path: Path, n_samples: int | None, seed: int,
               progress: Callable[..., None] | None, source: str, jobs: int = 1) -> dict:
    """The path surrogate step: :func:`muscle_model.path_fit.import_paths` on the exact paths
    over the body's joints (:class:`muscle_model.osim_paths.JointPaths`, poses from
    :func:`joint_pose_sampler`);
    its per-muscle validation."""
    from muscle_model.osim_paths import JointPaths
    from muscle_model.path_fit import import_paths

    joints = body_joints(model)
    kwargs = {"seed": seed, "progress": progress, "jobs": jobs,
              "sample_poses": joint_pose_sampler(model, joints, jobs=jobs),
              "paths": JointPaths(model, joints)}
    if n_samples is not None:
        kwargs["n_samples"] = n_samples
    result = import_paths(model, out_path, **kwargs)
    if not out_path.is_file():
        raise ModelImportError(f"{source}: the path fit wrote no {out_path.name}: no body written")
    return result if isinstance(result, Mapping) else {}


#: the muscles' path models ``--paths`` chooses from (module docstring)
PATH_MODELS = ("auto", "surrogate", "exact")


def import_model(source: str | Path, name: str, out: str | Path, *,
                 locks: Sequence[str] = (), drops: Sequence[str] = (),
                 ranges: Sequence[str] = (),
                 n_samples: int | None = None, seed: int = 0,
                 progress: Callable[..., None] | None = None,
                 description: str | None = None, paths: str = "auto",
                 spinal_rows: Sequence[str] = (), settings: Sequence[str] = (),
                 curve_set: str | None = None, own_properties: bool = True,
                 jobs: int | None = None) -> ImportResult:
    """Import the OpenSim model ``source`` as the body ``name`` into the directory ``out``
    (module docstring). ``locks``: ``COORD=VALUE`` texts; ``drops``: ``[KIND:]NAME`` texts;
    ``n_samples`` (None: the fit's default) and ``seed``: the path fit's sample count and
    random seed; ``progress``: called as ``progress(done, total, label)`` by the path step.
    The body's project choices: ``description`` (the body's text; default what was imported),
    ``spinal_rows`` (``MUSCLE=ROW`` texts: a muscle's P Table 3.3 row, ``none`` for none;
    the others' from their names, ``afferent_mapper.segments.row_for_muscle``), ``settings``
    (``SECTION.PARAM=VALUE`` texts: a plant or muscle kind parameter, :func:`parse_set`) and
    ``curve_set`` (every muscle on one of ``muscle_model.curve_sets.CURVE_SETS``,
    :func:`curve_set_override`), ``own_properties`` (False, ``--no-own-properties``: the
    muscles on their curve set's defaults with the kind's tendon, none of their own .osim
    properties, :func:`body_description`'s ``own_properties``); each recorded in the report's
    ``body_options``. ``jobs``: the path fit's worker processes (default every CPU this
    process may use; the same files with any number). Raises :class:`ModelImportError`
    (nothing written) on any failure."""
    from muscle_model.curve_sets import CURVE_SETS

    src, out = Path(source), Path(out)
    _check_name(name)
    if paths not in PATH_MODELS:
        raise ModelImportError(f"--paths {paths!r}: one of {', '.join(PATH_MODELS)}")
    if curve_set is not None and curve_set not in CURVE_SETS:
        raise ModelImportError(f"--curve-set {curve_set!r}: one of {', '.join(CURVE_SETS)}")
    if description is not None and not description.strip():
        raise ModelImportError("--description: an empty text")
    set_values: dict[str, dict[str, Any]] = {}
    for text in settings:
        section, param, value = parse_set(text)
        if set_values.get(section, {}).get(param, value) != value:
            raise ModelImportError(f"--set {text!r}: {section}.{param} is set twice")
        set_values.setdefault(section, {})[param] = value
    row_values: dict[str, str | None] = {}
    for text in spinal_rows:
        muscle, row = parse_spinal_row(text)
        if row_values.get(muscle, row) != row:
            raise ModelImportError(f"--spinal-row {text!r}: muscle {muscle!r} is given two rows")
        row_values[muscle] = row
    existing = body_files(out, name)
    if existing:
        raise ModelImportError(f"{existing[0]} exists: nmloop model import never overwrites; "
                               "remove it or give another --name or --out")
    if out.exists() and not out.is_dir():
        raise ModelImportError(f"--out {out} is a file, not a directory")
    data, root = read_model_xml(src)
    xml_model = _model_element(root, str(src))
    dropped = apply_drops(xml_model, drops, str(src))
    lock_values: dict[str, float] = {}
    for text in locks:
        coord, value = parse_lock(text)
        if coord in lock_values and lock_values[coord] != value:
            raise ModelImportError(f"--lock {text!r}: coordinate {coord!r} is locked twice "
                                   f"({lock_values[coord]:g} and {value:g})")
        lock_values[coord] = value
    range_values: dict[str, tuple[float, float]] = {}
    for text in ranges:
        coord, lo, hi = parse_range(text)
        if range_values.get(coord, (lo, hi)) != (lo, hi):
            raise ModelImportError(f"--range {text!r}: coordinate {coord!r} is given two ranges")
        range_values[coord] = (lo, hi)
    edited = bool(dropped or lock_values or range_values)
    try:
        text = _xml_text(root) if edited else data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ModelImportError(f"{src}: not UTF-8 text: {exc}") from None
    try:
        model = parse_osim(text, str(src), urdf_skeleton=False)
    except ModelImportError:
        raise
    except UnsupportedForce as exc:
        raise ModelImportError(f"{exc} (nmloop model import --drop force:{exc.name} leaves it out)") from None
    except OsimError as exc:
        raise ModelImportError(f"{exc} ({_HINT})") from None
    check_ranges(model, range_values)
    if range_values:
        apply_ranges(xml_model, range_values)
        model = parse_osim(_xml_text(root), str(src), urdf_skeleton=False)
    check_locks(model, lock_values)
    if lock_values:
        apply_locks(xml_model, lock_values)
    if lock_values or range_values:
        text = _xml_text(root)
        model = parse_osim(text, str(src), urdf_skeleton=False)
    copy = text.encode("utf-8") if edited else data
    muscle_names = [m.name for m in model.muscles]
    unknown = [m for m in row_values if m not in muscle_names]
    if unknown:
        raise ModelImportError(f"{src}: --spinal-row {unknown[0]}=...: no muscle {unknown[0]!r}; "
                               f"the muscles are {', '.join(muscle_names)}")
    if "muscles" in set_values and not model.muscles:
        raise ModelImportError(f"{src}: --set muscles.*: the model has no muscles")
    found, missing = mesh_files(xml_model, src.parent)
    licences = licence_files(src.parent)

    parent = out.resolve().parent
    created = [d for d in (parent, *parent.parents) if not d.exists()]   # removed on failure
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.{name}.import-", dir=parent))
        umask = os.umask(0)
        os.umask(umask)
        tmp.chmod(0o777 & ~umask)         # mkdtemp's 0700 would make the body private
    except OSError as exc:
        raise ModelImportError(f"--out {out}: cannot write beside it: {exc.strerror or exc}") from None
    try:
        (tmp / f"{name}.osim").write_bytes(copy)
        for rel in found:
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src.parent / rel, tmp / rel)
        for lic in licences:
            shutil.copyfile(src.parent / lic, tmp / lic)
        urdf_note = _write_urdf(text, str(src), tmp / f"{name}.urdf", name)
        errors: dict = {}
        if paths != "exact":
            surrogate = tmp / f"{name}.paths.json"
            result = fit_paths(model, surrogate, n_samples, seed, progress, str(src),
                               default_jobs() if jobs is None else jobs)
            errors = path_errors(result, [m.name for m in model.muscles], str(src))
            passing = [m for m, e in errors.items() if muscle_passes(e)]
            if paths == "auto" and not passing:
                surrogate.unlink()          # the body runs on the exact paths
            elif paths == "auto" and len(passing) < len(errors):
                keep_passing(surrogate, passing)    # the others take the exact paths
        used = path_model_used(paths, errors)
        report = import_report(model, xml_model, src, data, copy, name, dropped, lock_values,
                               errors, n_samples, seed, found, missing, licences, urdf_note,
                               paths, used, range_values)
        report["body_options"] = {
            "description": description, "spinal_rows": row_values, "set": set_values,
            "curve_set": curve_set, "curve_set_replaces": curve_set_override(model, curve_set),
            **({} if own_properties else {"own_properties": False})}
        (tmp / f"{name}.import.json").write_text(json.dumps(report, indent=1) + "\n")
        body = _body(model, name, src, description, report, row_values, set_values, curve_set,
                     own_properties)
        (tmp / f"{name}.yaml").write_text(_HEADER.format(source=src.name, name=name)
                                          + yaml.safe_dump(body, sort_keys=False, width=100,
                                                           allow_unicode=True))
        files = _commit(tmp, out, name)
    except BadInput as exc:      # OsimError, or a BadInput of the path step
        _remove(tmp, created)
        if isinstance(exc, ModelImportError):
            raise
        text = str(exc)
        raise ModelImportError(text if text.startswith(str(src)) else f"{src}: {text}") from None
    except BaseException:
        _remove(tmp, created)
        raise
    return ImportResult(out / f"{name}.yaml", files, report)


def _remove(tmp: Path, created: Sequence[Path]) -> None:
    """Undo a failed import: the temporary directory and the directories it made (empty)."""
    shutil.rmtree(tmp, ignore_errors=True)
    for d in created:            # innermost first
        try:
            d.rmdir()
        except OSError:
            break


def _write_urdf(text: str, source: str, path: Path, name: str) -> str | None:
    """Write NAME.urdf if the skeleton is URDF-able (read as the URDF skeleton reads it);
    None then, else why not (naming the source by its file name: the report is the same
    wherever the source was)."""
    from arm_dynamics.urdf import osim_to_urdf

    try:
        urdf = osim_to_urdf(parse_osim(text, Path(source).name), robot_name=name)
    except OsimError as exc:
        return str(exc)
    path.write_text(urdf)
    return None


def import_report(model: OsimModel, xml_model: ET.Element, src: Path, data: bytes, copy: bytes,
                  name: str, dropped: Sequence[Drop], locks: Mapping[str, float],
                  errors: Mapping[str, dict], n_samples: int | None, seed: int,
                  meshes: Sequence[str], missing: Sequence[str], licences: Sequence[str],
                  urdf_note: str | None, requested: str = "auto", used: str = "surrogate",
                  ranges: Mapping[str, tuple[float, float]] | None = None) -> dict:
    """NAME.import.json's content (module docstring); deterministic. ``used``: the body's path
    model (:func:`path_model_used`); ``surrogate_muscles`` / ``exact_muscles`` name the muscles
    on each (model order)."""
    on_surrogate = [m.name for m in model.muscles
                    if used == "surrogate" or (used == "mixed" and muscle_passes(errors[m.name]))]
    return {
        "format": REPORT_FORMAT,
        "name": name,
        "source": {"file": src.name, "sha256": sha256(data), "bytes": len(data)},
        "model_file": {"file": f"{name}.osim", "sha256": sha256(copy),
                       "edited": copy != data},
        "project_version": project_version(),
        "read": read_counts(model, xml_model),
        "locks": {k: float(v) for k, v in locks.items()},
        "ranges": {k: [float(lo), float(hi)] for k, (lo, hi) in (ranges or {}).items()},
        "approximated": {
            "paths": {"requested": requested, "used": used,
                      "file": f"{name}.osim" if used == "exact" else f"{name}.paths.json",
                      "exact_file": f"{name}.osim" if used in ("exact", "mixed") else None,
                      "surrogate_muscles": on_surrogate,
                      "exact_muscles": [m.name for m in model.muscles
                                        if m.name not in on_surrogate],
                      "fitted": bool(errors), "n_samples": n_samples, "seed": seed,
                      "poses": "model_import.joint_pose_sampler: the body's joints, free "
                               "coordinates uniform in their ranges, locked ones at their "
                               "lock, coupled ones from the couplers, then projected onto the "
                               "enforced PointConstraints",
                      "method": "muscle_model.path_fit.import_paths: the path surrogate "
                                "fitted on the model's own path geometry, its errors at "
                                "held-out poses (MTU length; moment arms about every free "
                                "coordinate, coupled ones through the coupling)",
                      "acceptance_mm": {k: {"rms": v[0], "max": v[1]}
                                        for k, v in ACCEPTANCE_MM.items()},
                      "muscles": dict(errors)},
        },
        "left_out": left_out(model, dropped),
        "files": {"meshes": list(meshes), "meshes_missing": list(missing),
                  "licences": list(licences),
                  "urdf": None if urdf_note else f"{name}.urdf",
                  "urdf_not_written": urdf_note},
    }


def _body(model: OsimModel, name: str, src: Path, description: str | None, report: dict,
          spinal_rows: Mapping[str, str | None] | None = None,
          settings: Mapping[str, Mapping[str, Any]] | None = None,
          curve_set: str | None = None, own_properties: bool = True) -> dict:
    """The body file: the model's joints (:func:`body_joints`), its muscles with their own
    .osim properties (curves, tendon compliance, activation constants), OpenSim's activation
    dynamics, no seed ligaments or dampers — an imported body is the OpenSim model, not the
    seed's defaults — then the user's choices: ``spinal_rows`` (muscle → P Table 3.3 row,
    the others by name), ``settings`` (section → kind parameters, ``--set``) and
    ``curve_set`` (every muscle on that curve set, :func:`curve_set_override`) and
    ``own_properties`` (False: none of the muscles' own properties)."""
    read = report["read"]
    text = description or (f"imported by nmloop model import from {src.name} (sha256 "
                           f"{report['source']['sha256'][:12]}): {read['coordinates']} "
                           f"coordinates, {len(model.muscles)} muscles")
    used = report["approximated"]["paths"]["used"]
    body = body_description(model, f"./{name}.osim", name, text,
                            f"./{name}.osim" if used == "exact" else f"./{name}.paths.json",
                            curve_set or _curve_set(model), dict(spinal_rows or {}),
                            own_properties=own_properties)
    if curve_set and "muscles" in body:
        for entry in body["muscles"]["list"]:
            if entry.pop("curve_set", None) is not None:   # its class's curves: not applied
                entry.pop("curve_properties", None)
    joints = set(body_joints(model))
    body["joints"] = [j for j in body["joints"] if j["name"] in joints]
    # OpenSim's model has no joint dampers and no ligaments beyond the ranges (P ch. 2's,
    # the shipped bodies'): its own passive forces are its CoordinateLimitForces, Ligaments,
    # PathSprings, SpringGeneralizedForces, BushingForces and PointToPointSprings
    # (arm_dynamics.model_forces; listed in the report, read/passive_forces)
    body["plant"]["parameters"].update({"ligaments": False, "dampers": False})
    if "muscles" in body:
        if used == "mixed":           # the muscles the surrogate does not hold: exact paths
            parameters = body["muscles"]["parameters"]
            body["muscles"]["parameters"] = {"paths": parameters.pop("paths"),
                                             "exact_paths": f"./{name}.osim", **parameters}
        body["muscles"]["parameters"]["activation_model"] = "opensim"
    for section, values in (settings or {}).items():
        if section in body:
            body[section]["parameters"].update(values)
    return body


def curve_set_override(model: OsimModel, curve_set: str | None) -> dict[str, str]:
    """``--curve-set``: the muscles whose class's curve set
    (:data:`arm_dynamics.osim.MUSCLE_CURVE_SET`) is not ``curve_set`` → that class's curve set.
    They run on ``curve_set``'s curves with its defaults (their own curve properties are of
    the other set and are not written); the report lists them."""
    if not curve_set:
        return {}
    return {m.name: m.properties.curve_set for m in model.muscles
            if m.properties is not None and m.properties.curve_set != curve_set}


_HEADER = """# Generated by nmloop model import (neuromuscular_bringup.model_import) from {source}.
# model_file and paths: "./<file>" is beside this file; what was read, approximated and left
# out: {name}.import.json (nmloop model check {name}.yaml prints its validation table).
"""


def _commit(tmp: Path, out: Path, name: str) -> list[Path]:
    """Move what ``tmp`` holds into ``out``: a rename of the whole directory when ``out`` does
    not exist, file by file otherwise (after checking that none exists: a mesh already there
    with the same bytes is kept, another is refused). The files now in ``out``."""
    files = sorted(p.relative_to(tmp) for p in tmp.rglob("*") if p.is_file())
    existing = body_files(out, name)
    if existing:
        raise ModelImportError(f"{existing[0]} exists: nmloop model import never overwrites")
    if not out.exists():
        os.rename(tmp, out)
        return [out / f for f in files]
    moves = []
    for rel in files:
        target = out / rel
        if target.exists():
            if target.is_file() and target.read_bytes() == (tmp / rel).read_bytes():
                continue
            raise ModelImportError(f"{target} exists (and differs from the model's): nmloop "
                                   "model import never overwrites; give another --out")
        moves.append(rel)
    for rel in moves:
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        os.rename(tmp / rel, out / rel)
    shutil.rmtree(tmp, ignore_errors=True)
    return [out / f for f in files]


# ------------------------------------------------------------------ nmloop model check

def report_file(body_file: Path) -> Path:
    """NAME.import.json beside NAME.yaml."""
    return body_file.with_name(body_file.name.rsplit(".", 1)[0] + ".import.json")


def check_body(body_file: str | Path) -> tuple[str, bool]:
    """``nmloop model check``: re-read the body and its import report → (the validation table
    and what was left out, as text; True if every muscle passes). The body must load, its
    muscles must be the report's, and its model file must be the one imported (sha256)."""
    from neuromuscular_common.body import load_body

    path = Path(body_file)
    body = load_body(str(path))
    rpath = report_file(body.path)
    try:
        report = json.loads(rpath.read_text())
    except FileNotFoundError:
        raise ModelImportError(f"{rpath}: no import report beside {body.path.name} (a body "
                               "written by nmloop model import has one)") from None
    except (OSError, ValueError) as exc:
        raise ModelImportError(f"{rpath}: not a readable import report: {exc}") from None
    try:
        muscles = report["approximated"]["paths"]["muscles"]
        model_file = report["model_file"]
    except (KeyError, TypeError):
        raise ModelImportError(f"{rpath}: approximated/paths/muscles or model_file missing: not "
                               "an import report of nmloop model import") from None
    used = report["approximated"]["paths"].get("used", "surrogate")
    if used == "exact" and not muscles:      # --paths exact: nothing approximated
        lines = [f"paths: the exact geometry of {Path(str(body.plant.parameters.get('model_file', ''))).name} "
                 "(no surrogate fitted: --paths exact)"]
        lines += passive_force_lines(report)
        lines += left_out_lines(report.get("left_out") or {}, report.get("locks") or {})
        return "\n".join(lines), True
    if list(muscles) != list(body.muscle_names):
        raise ModelImportError(f"{rpath}: its muscles {list(muscles)} are not the body's "
                               f"{list(body.muscle_names)} ({body.path})")
    lines = validation_table(muscles)
    if used == "exact":
        lines.append("paths: the body uses the exact geometry of its .osim (the surrogate above "
                     "missed the acceptance, --paths auto); nothing is approximated")
    elif used == "mixed":
        exact = report["approximated"]["paths"].get("exact_muscles") or []
        lines.append(f"paths: the surrogate for the {len(muscles) - len(exact)} muscles within "
                     f"the acceptance, the exact geometry of its .osim for {', '.join(exact)} "
                     "(--paths auto)")
    osim = Path(str(body.plant.parameters.get("model_file", "")))
    if osim.is_file() and sha256(osim.read_bytes()) != model_file.get("sha256"):
        lines.append(f"warning: {osim} is not the model file imported (sha256 differs from "
                     f"{rpath.name}'s)")
    lines += passive_force_lines(report)
    lines += left_out_lines(report.get("left_out") or {}, report.get("locks") or {})
    ok = used in ("exact", "mixed") or all(muscle_passes(m) for m in muscles.values())
    return "\n".join(lines), ok


def validation_table(muscles: Mapping[str, Mapping[str, float]]) -> list[str]:
    """The per-muscle path error table (mm) with pass/fail against :data:`ACCEPTANCE_MM`."""
    (lr, lm), (ar, am) = ACCEPTANCE_MM["length"], ACCEPTANCE_MM["moment_arm"]
    width = max([len("muscle")] + [len(n) for n in muscles])
    head = (f"{'muscle':<{width}}  {'length RMS':>10} {'max':>7}  {'moment arm RMS':>14} "
            f"{'max':>7}  result")
    lines = [f"path errors at held-out poses, mm (acceptance: length {lr:g} RMS / {lm:g} max, "
             f"moment arms {ar:g} RMS / {am:g} max)", head, "-" * len(head)]
    failed = []
    for name, m in muscles.items():
        ok = muscle_passes(m)
        if not ok:
            failed.append(name)
        lines.append(f"{name:<{width}}  {m['length_rms_mm']:>10.3f} {m['length_max_mm']:>7.3f}  "
                     f"{m['moment_arm_rms_mm']:>14.3f} {m['moment_arm_max_mm']:>7.3f}  "
                     f"{'pass' if ok else 'FAIL'}")
    lines.append(f"{len(muscles) - len(failed)}/{len(muscles)} muscles pass"
                 + (f"; failing: {', '.join(failed)}" if failed else ""))
    return lines


def passive_force_lines(report: Mapping[str, Any]) -> list[str]:
    """The passive forces the body's plant applies (``read.passive_forces``), one line; none
    for a body without them (or a report from before they were listed)."""
    forces = (report.get("read") or {}).get("passive_forces") or []
    return [f"passive forces applied: {', '.join(forces)}"] if forces else []


def left_out_lines(left: Mapping[str, Any], locks: Mapping[str, float]) -> list[str]:
    """What the import left out (and the locks), one line each."""
    lines = []
    if locks:
        lines.append("locked: " + ", ".join(f"{k} = {v:g}" for k, v in locks.items()))
    rows = ([("dropped (--drop)", d["element"] + (f" (with {len(d['also'])} PathWrap(s))"
                                                  if d.get("also") else "")) for d in left.get("dropped", [])]
            + [("not read", d["element"] + ": " + d["why"]) for d in left.get("unread_constraints", [])]
            + [("read past", d["element"] + ": " + d["why"]) for d in left.get("read_past", [])])
    lines.append(f"left out ({len(rows)}):" if rows else "left out: nothing")
    lines += [f"  {kind}: {text}" for kind, text in rows]
    return lines
