"""A body is a description file plus the model kinds it names (ROS-free).

One YAML file per body (``bodies/<name>.yaml`` of this package, or any path a user gives):

.. code-block:: yaml

    name: forearm
    description: one line
    joints:                       # state order of the plant
      - {name: elbow, lower: -1.57, upper: 1.57}   # limits optional, rad
    plant: {kind: pendulum, parameters: {...}}     # arm_dynamics kind + its parameter defaults
                                  # (a value "./file.ext": that file beside this one)
    muscles:                      # array order of every muscle-space topic; each name once
      kind: linear_hill           # muscle_model kind
      parameters: {...}           # that kind's parameter defaults
      list:
        - {name: biceps, joint: elbow, moment_arm: -0.05, resting_length: 0.1157,
           spindle_law: heaviside, spinal_row: biceps}
    antagonist_pairs: [[biceps, triceps]]
    controllers:                  # cns_controller kinds this body can run, with defaults
      gain_programming: {...}
    default_controller: gain_programming
    analysis: table_4_2           # what `nmloop analyze <body>` runs (optional)
    markers:                      # optional, an osim_skeleton's: added to its .osim MarkerSet
      - {name: STYLr, body: radius, location: [0.041, -0.243, 0.025], fixed: true}
    definitions: {...}            # free: YAML anchors shared by the sections above

Per muscle, ``spindle_law`` names a law of ``spindle_reflex.spindle.SPINDLE_LAWS``,
``spinal_row`` a row of P Table 3.3 (``afferent_mapper.segments.TABLE_3_3``; absent or null:
no motor-pool distribution, zero weight in every segment); every other key is a per-muscle
parameter of the muscle kind (e.g. ``moment_arm``). A marker (``markers``) is OpenSim's: on the
named body at ``location`` (m, the body's frame), ``fixed`` (default false) kept in place by the
Scale tool's marker placement; one of the model's names replaces that marker
(:mod:`arm_dynamics.osim_markers`). The kinds are looked up in
:mod:`neuromuscular_common.registry`; no node or tool branches on a body's name.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

from . import search_path
from .parameters import ParameterError

#: The bodies shipped with the project (package data of neuromuscular_common).
BODIES_DIR = Path(__file__).resolve().parent / "bodies"
#: Extra directories searched for ``<name>.yaml`` bodies, os.pathsep-separated.
BODY_PATH_ENV = "NMLOOP_BODY_PATH"


class BodyError(ParameterError):
    """A body description that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class ModelSpec:
    """A model kind named by a body and the body's defaults for its parameters."""

    kind: str
    parameters: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Joint:
    """A joint of the plant: name and optional limits (rad)."""

    name: str
    lower: float | None = None
    upper: float | None = None


@dataclass(frozen=True)
class Muscle:
    """A muscle: its joint (if it spans one), sensor law, spinal row, kind parameters."""

    name: str
    joint: str | None = None
    spindle_law: str = "heaviside"
    spinal_row: str | None = None
    parameters: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class BodyMarker:
    """A marker a body file adds to its model: on ``body`` at ``location`` (m, body frame)."""

    name: str
    body: str
    location: tuple[float, float, float]
    fixed: bool = False


@dataclass(frozen=True)
class Body:
    """A parsed body description (see the module docstring for the file layout)."""

    name: str
    path: Path
    description: str
    joints: tuple[Joint, ...]
    plant: ModelSpec
    muscle_model: ModelSpec | None
    muscles: tuple[Muscle, ...]
    antagonist_pairs: tuple[tuple[str, str], ...]
    controllers: Mapping[str, Mapping[str, Any]]
    default_controller: str
    analysis: str | None = None
    markers: tuple[BodyMarker, ...] = ()

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def muscle_names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.muscles)

    def muscle_parameter(self, key: str) -> list[Any]:
        """One per-muscle parameter of every muscle, in array order (error if one lacks it)."""
        missing = [m.name for m in self.muscles if key not in m.parameters]
        if missing:
            raise BodyError(f"{self.path}: muscles {missing} have no '{key}' "
                            f"(needed by muscle kind {self.muscle_model.kind if self.muscle_model else None!r})")
        return [m.parameters[key] for m in self.muscles]

    def joint_index(self, muscle: Muscle) -> int:
        """Index of the joint a muscle spans."""
        if muscle.joint not in self.joint_names:
            raise BodyError(f"{self.path}: muscle {muscle.name!r} spans joint {muscle.joint!r}, "
                            f"which is not one of the joints {list(self.joint_names)}")
        return self.joint_names.index(muscle.joint)

    def controller_defaults(self, kind: str) -> Mapping[str, Any]:
        """The body's parameter defaults for a controller kind it supports."""
        if kind not in self.controllers:
            raise BodyError(f"{self.path}: body {self.name!r} has no controller {kind!r}; "
                            f"it supports {sorted(self.controllers)}")
        return self.controllers[kind] or {}


def body_directories() -> list[Path]:
    """Where body names are looked up: $NMLOOP_BODY_PATH entries, then the shipped bodies."""
    return search_path.directories(BODY_PATH_ENV, BODIES_DIR)


def available_bodies() -> dict[str, Path]:
    """Body name → description file, for every body on the search path (first one wins)."""
    return search_path.named_files(body_directories(), own_directories=True)


def find_body(name_or_path: str) -> Path:
    """The file of a body given by name (search path) or by a path to a ``.yaml`` file."""
    if not name_or_path:
        raise BodyError("parameter 'body' is required: a body name "
                        f"({sorted(available_bodies())}) or a path to a body file")
    return search_path.find(name_or_path, body_directories(), "body", BodyError,
                            own_directories=True)


def _mapping(value: Any, path: Path, key: str) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise BodyError(f"{path}: '{key}' must be a mapping, got {type(value).__name__}")
    return dict(value)


def beside_body(value: Any, path: Path) -> Any:
    """A model parameter naming a file beside the body file (``./<name>`` with a suffix, e.g.
    ``./subject.osim``) as that file's absolute path; any other value unchanged.

    This is how a body written into a directory of its own (``nmloop scale``) carries its
    model and path-surrogate files: they are found wherever the directory is moved."""
    if isinstance(value, str) and value.startswith("./") and Path(value).suffix:
        return str((path.parent / value).resolve())
    return value


def _spec(value: Any, path: Path, key: str) -> ModelSpec:
    data = _mapping(value, path, key)
    if not isinstance(data.get("kind"), str) or not data["kind"]:
        raise BodyError(f"{path}: '{key}.kind' must name a model kind")
    parameters = _mapping(data.get("parameters"), path, f"{key}.parameters")
    return ModelSpec(data["kind"], {k: beside_body(v, path) for k, v in parameters.items()})


def _names_unique(names: list[str], path: Path, what: str) -> None:
    for n in names:
        if not isinstance(n, str) or not n or "," in n:
            raise BodyError(f"{path}: {what} name {n!r} must be a non-empty string without commas")
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise BodyError(f"{path}: {what} names {dup} are written more than once")


_TOP_LEVEL_KEYS = {"name", "description", "definitions", "joints", "plant", "muscles",
                   "antagonist_pairs", "controllers", "default_controller", "analysis", "markers"}


def _markers(value: Any, path: Path) -> tuple[BodyMarker, ...]:
    """The ``markers`` list: each {name, body, location: 3 numbers (m), fixed: bool}."""
    if value is None:
        return ()
    if not isinstance(value, list):
        raise BodyError(f"{path}: 'markers' must be a list of {{name, body, location, fixed}}")
    out = []
    for i, m in enumerate(value):
        m = _mapping(m, path, f"markers[{i}]")
        where = f"{path}: markers[{i}]"
        unknown = sorted(set(m) - {"name", "body", "location", "fixed"})
        if unknown:
            raise BodyError(f"{where}: unknown key(s) {unknown}; a marker has name, body, "
                            "location, fixed")
        loc = m.get("location")
        if (not isinstance(loc, list) or len(loc) != 3
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                           and x == x and abs(x) != float("inf") for x in loc)):
            raise BodyError(f"{where}: location {loc!r} must be 3 finite numbers (m, body frame)")
        if not isinstance(m.get("body"), str) or not m["body"]:
            raise BodyError(f"{where}: 'body' must name a body of the model")
        fixed = m.get("fixed", False)
        if not isinstance(fixed, bool):
            raise BodyError(f"{where}: fixed {fixed!r} must be true or false")
        out.append(BodyMarker(m.get("name"), m["body"], tuple(float(x) for x in loc), fixed))
    _names_unique([m.name for m in out], path, "marker")
    return tuple(out)


def parse_body(data: Any, path: Path) -> Body:
    """Validate a loaded body description; errors name the file and the key."""
    data = _mapping(data, path, "the body file")
    unknown = sorted(set(data) - _TOP_LEVEL_KEYS)
    if unknown:
        raise BodyError(f"{path}: unknown key(s) {unknown}; a body file has {sorted(_TOP_LEVEL_KEYS)}")
    joints = []
    for i, j in enumerate(data.get("joints") or []):
        j = _mapping(j, path, f"joints[{i}]")
        joints.append(Joint(j.get("name"), j.get("lower"), j.get("upper")))
    if not joints:
        raise BodyError(f"{path}: 'joints' must list at least one joint")
    _names_unique([j.name for j in joints], path, "joint")
    muscle_section = data.get("muscles")
    muscles: list[Muscle] = []
    muscle_model = None
    if muscle_section is not None:
        section = _mapping(muscle_section, path, "muscles")
        muscle_model = _spec(section, path, "muscles")
        for i, m in enumerate(section.get("list") or []):
            m = _mapping(m, path, f"muscles.list[{i}]")
            known = {"name", "joint", "spindle_law", "spinal_row"}
            muscles.append(Muscle(m.get("name"), m.get("joint"), m.get("spindle_law", "heaviside"),
                                  m.get("spinal_row"),
                                  {k: v for k, v in m.items() if k not in known}))
        if not muscles:
            raise BodyError(f"{path}: 'muscles.list' must list at least one muscle")
        _names_unique([m.name for m in muscles], path, "muscle")
    names = [m.name for m in muscles]
    pairs = []
    for i, pair in enumerate(data.get("antagonist_pairs") or []):
        if (not isinstance(pair, (list, tuple)) or len(pair) != 2
                or any(p not in names for p in pair) or pair[0] == pair[1]):
            raise BodyError(f"{path}: antagonist_pairs[{i}] = {pair!r} must be two different "
                            f"muscles of {names}")
        pairs.append((pair[0], pair[1]))
    controllers = _mapping(data.get("controllers"), path, "controllers")
    default = data.get("default_controller") or (next(iter(controllers)) if controllers else "")
    if controllers and default not in controllers:
        raise BodyError(f"{path}: default_controller {default!r} is not one of its "
                        f"controllers {sorted(controllers)}")
    body = Body(name=str(data.get("name") or path.stem), path=path,
                description=str(data.get("description", "")), joints=tuple(joints),
                plant=_spec(data.get("plant"), path, "plant"), muscle_model=muscle_model,
                muscles=tuple(muscles), antagonist_pairs=tuple(pairs),
                controllers={k: _mapping(v, path, f"controllers.{k}") for k, v in controllers.items()},
                default_controller=default, analysis=data.get("analysis"),
                markers=_markers(data.get("markers"), path))
    for m in body.muscles:
        if m.joint is not None:
            body.joint_index(m)
    return body


_CACHE: dict[tuple[Path, int], Body] = {}


def load_body(name_or_path: str) -> Body:
    """Load and validate a body by name or path (cached per file and modification time)."""
    path = find_body(name_or_path)
    key = (path, path.stat().st_mtime_ns)
    if key not in _CACHE:
        try:
            with open(path, encoding="utf-8") as f:
                data = yaml.safe_load(f)
        except (OSError, yaml.YAMLError) as exc:
            raise BodyError(f"cannot read body file {path}: {exc}") from None
        _CACHE[key] = parse_body(data, path)
    return _CACHE[key]
