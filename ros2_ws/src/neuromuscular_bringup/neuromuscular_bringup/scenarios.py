"""Scenarios are files: a body, a controller, the graph's roles, cases, step, duration.

A scenario file (``scenarios/<name>.yaml`` of this package, a directory on
``$NMLOOP_SCENARIO_PATH``, or any path given to ``nmloop run``):

.. code-block:: yaml

    description: one line
    body: forearm                 # a body name, or a body file path (relative to this file)
    controller: gain_programming  # a controller kind the body supports (default: the body's)
    roles: [plant, muscles, sensors, cns, mapper]   # the graph's nodes, see ROLES
    step_size: 0.001              # exchange step, s
    duration: 2.0                 # s
    reference_source: generator   # or topic (a bag player drives /reference/joint_states)
    markers_bag: bags/mocap/x     # replay scenarios (role ik): the marker bag played by default
                                  # (absolute, or relative to the repository; nmloop replay BAG
                                  # plays another); duration may then be ``bag``
    config: forearm               # optional: the packages' config/<config>.yaml are the base
    parameters: {node: {param: value}}   # optional per-node parameters of the scenario
    recorded_topics: [...]        # optional; default: every topic the graph publishes
    default_case: 1
    cases:
      1: {description: ..., set: {node: {param: value}}}

A node's parameters are, from weakest to strongest: its kind's defaults and the body file's
(resolved by the node itself), the packages' ``config/<config>.yaml``, the scenario's own
fields (body, step_size, duration, controller, reference_source), its ``parameters``, the
case's ``set``, and the user's ``--set node.param=value``. The merged parameters are written,
one ROS parameter file per node, next to the run's bag, so a run can be repeated by hand.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from neuromuscular_common import search_path, topics
from neuromuscular_common.body import Body, load_body
from neuromuscular_common.errors import BadInput

from .environment import package_config, package_share


class ScenarioError(BadInput):
    """A scenario, case or override that cannot run; the message says which and why."""


SCENARIO_PATH_ENV = "NMLOOP_SCENARIO_PATH"
SINK_LAG_STEPS = 20       # afferent/segment sinks may trail the loop by this many steps
RECORDER_LAG_STEPS = 400  # the recorder reports progress every 50 steps


@dataclass(frozen=True)
class NodeSpec:
    """One node of a graph: its package, executable, ROS node name and lock-step role."""

    package: str
    executable: str
    node: str
    lockstep_topic: str | None = None   # the output topic the plant waits for
    max_lag_steps: int = 0
    reads_joint_states: bool = False     # the plant waits for this node's /joint_states subscription
    publishes: tuple[str, ...] = ()      # fixed topics of the role (controller/plant add theirs)


#: The roles a scenario can put in its graph. The CNS's loop-closing topic and the plant's
#: extra outputs depend on the controller and plant kinds (filled in by load_scenario).
ROLES: dict[str, NodeSpec] = {
    "plant": NodeSpec("arm_dynamics", "arm_dynamics_node", "arm_dynamics",
                      publishes=(topics.CLOCK, topics.JOINT_STATES)),
    "muscles": NodeSpec("muscle_model", "muscle_model_node", "muscle_model",
                        topics.MUSCLE_JOINT_TORQUES, reads_joint_states=True,
                        publishes=(topics.MUSCLE_KINEMATICS, topics.MUSCLE_STATE,
                                   topics.MUSCLE_JOINT_TORQUES)),
    "sensors": NodeSpec("spindle_reflex", "spindle_reflex_node", "spindle_reflex",
                        topics.AFFERENT_RATES, SINK_LAG_STEPS,
                        publishes=(topics.REFLEX_DRIVE, topics.AFFERENT_RATES)),
    "cns": NodeSpec("cns_controller", "cns_controller_node", "cns_controller",
                    reads_joint_states=True),
    "mapper": NodeSpec("afferent_mapper", "afferent_mapper_node", "afferent_mapper",
                       topics.SPINAL_ACTIVITY, SINK_LAG_STEPS, publishes=(topics.SPINAL_ACTIVITY,)),
    # replay of a marker bag: /mocap/markers (from the bag player) → q⁰ on /reference/joint_states
    "ik": NodeSpec("arm_dynamics", "inverse_kinematics_node", "inverse_kinematics",
                   publishes=(topics.REFERENCE_JOINT_STATES,)),
}
ROLE_OF_NODE = {spec.node: role for role, spec in ROLES.items()}
PLANT = ROLES["plant"].node
CNS = ROLES["cns"].node


@dataclass
class Scenario:
    """A runnable graph: nodes (the plant first) and each node's parameter values."""

    name: str
    case: str
    description: str
    body: Body
    controller: str
    nodes: list[NodeSpec]
    parameters: dict[str, dict[str, Any]] = field(default_factory=dict)
    recorded_topics: dict[str, str] = field(default_factory=dict)
    path: Path | None = None
    cases: tuple[str, ...] = ()
    input_bag: Path | None = None        # the marker bag a replay scenario plays
    input_topics: tuple[str, ...] = ()   # the bag's topics the player plays (and the bag records)

    @property
    def duration(self) -> float:
        return float(self.parameters[PLANT]["duration"])

    @property
    def step_size(self) -> float:
        return float(self.parameters[PLANT]["step_size"])

    @property
    def default_out(self) -> str:
        """out/<name>, or out/<name>_case<N> for a scenario with several cases."""
        return f"out/{self.name}_case{self.case}" if len(self.cases) > 1 else f"out/{self.name}"

    def has(self, role: str) -> bool:
        return any(n.node == ROLES[role].node for n in self.nodes)


def _load_yaml(path: Path) -> Any:
    try:
        with open(path, encoding="utf-8") as f:
            return yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as exc:
        raise ScenarioError(f"cannot read {path}: {exc}") from None


def scenario_directories() -> list[Path]:
    """Where scenario names are looked up: $NMLOOP_SCENARIO_PATH, then the shipped ones."""
    return search_path.directories(SCENARIO_PATH_ENV,
                                   package_share("neuromuscular_bringup", "scenarios"))


def available_scenarios() -> dict[str, Path]:
    """Scenario name → file, for every scenario on the search path (first one wins)."""
    return search_path.named_files(scenario_directories())


def find_scenario(name_or_path: str) -> Path:
    return search_path.find(name_or_path, scenario_directories(), "scenario", ScenarioError)


def node_parameters_from_file(path: Path, node: str) -> dict[str, Any]:
    """The ``ros__parameters`` of ``node`` (or of ``/**``) in a ROS 2 parameter file."""
    data = _load_yaml(path) or {}
    values: dict[str, Any] = {}
    for key in ("/**", node, "/" + node):
        section = data.get(key)
        if section is not None:
            if not isinstance(section, dict) or "ros__parameters" not in section:
                raise ScenarioError(f"{path}: section {key!r} has no ros__parameters")
            values.update(section["ros__parameters"] or {})
    return values


def parse_override(text: str) -> tuple[str, str, Any]:
    """``node.param=value`` (value parsed as YAML, e.g. ``[0.1]`` or ``true``)."""
    if "=" not in text or "." not in text.split("=", 1)[0]:
        raise ScenarioError(f"override {text!r} is not node.param=value")
    key, raw = text.split("=", 1)
    node, param = key.split(".", 1)
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError as exc:
        raise ScenarioError(f"override {text!r}: value is not valid YAML ({exc})") from None
    return node, param, value


_SCENARIO_KEYS = {"description", "body", "controller", "roles", "step_size", "duration",
                  "reference_source", "config", "parameters", "recorded_topics", "default_case",
                  "cases", "markers_bag"}


def _body_reference(value: Any, path: Path) -> str:
    """A body name as is; a body file path made absolute, relative to the scenario file."""
    if not isinstance(value, str) or not value:
        raise ScenarioError(f"{path}: 'body' must name a body or a body file")
    if search_path.is_path(value):
        return str((path.parent / value).resolve())
    return value


#: Roles a role needs in the same graph (the muscle node waits for the reflex drive and the
#: CNS command; the mapper for the afferent rates).
_NEEDS = {"muscles": ("sensors", "cns"), "sensors": ("muscles",), "mapper": ("sensors",)}


def _mapping(value: Any, where: str) -> dict:
    """A YAML mapping (None reads as empty); a ScenarioError naming ``where`` otherwise."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ScenarioError(f"{where} must be a mapping, got {type(value).__name__} {value!r}")
    return value


def _node_layer(value: Any, where: str) -> dict[str, dict[str, Any]]:
    """``{node: {param: value}}`` (a scenario's ``parameters``, a case's ``set``), checked."""
    layer = _mapping(value, where)
    return {node: _mapping(values, f"{where}: {node}") for node, values in layer.items()}


def _positive_number(data: dict, path: Path, key: str) -> float:
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise ScenarioError(f"{path}: '{key}' = {value!r} must be a number > 0")
    return float(value)


def _roles(data: dict, path: Path) -> list[str]:
    roles = data.get("roles") or []
    if not isinstance(roles, list):
        raise ScenarioError(f"{path}: 'roles' must be a list of roles, got {roles!r}")
    bad = [r for r in roles if r not in ROLES]
    if bad or not roles or roles[0] != "plant":
        raise ScenarioError(f"{path}: 'roles' must start with plant and name roles of "
                            f"{sorted(ROLES)}; got {roles}")
    for role in roles:
        missing = [n for n in _NEEDS.get(role, ()) if n not in roles]
        if missing:
            raise ScenarioError(f"{path}: role {role!r} needs the role(s) {missing} in the graph")
    return roles


def _scenario_parameters(data: dict, path: Path, specs: list[NodeSpec], body_ref: str,
                         controller: str) -> dict[str, dict[str, Any]]:
    """Per node: the packages' config file (if the scenario names one), then the scenario's
    own fields (body, step, duration, controller, reference source, torque topic)."""
    params: dict[str, dict[str, Any]] = {}
    for spec in specs:
        params[spec.node] = (node_parameters_from_file(
            package_config(spec.package, f"{data['config']}.yaml"), spec.node)
            if data.get("config") else {})
        params[spec.node]["body"] = body_ref
    for key in ("step_size", "duration"):
        if key not in data:
            raise ScenarioError(f"{path}: '{key}' is required")
        if data[key] != "bag":  # "bag": the replay sets it from the input bag
            params[PLANT][key] = _positive_number(data, path, key)
    nodes = set(params)
    params[PLANT]["torque_topic"] = (topics.MUSCLE_JOINT_TORQUES
                                     if ROLES["muscles"].node in nodes else topics.CNS_JOINT_TORQUES)
    if CNS in nodes:
        params[CNS].update(controller=controller,
                           reference_source=data.get("reference_source", "generator"))
    return params


def _markers_bag(value: Any, path: Path) -> Path:
    """A replay scenario's marker bag: absolute, or relative to the repository."""
    from arm_dynamics.skeleton import repository_models

    if not isinstance(value, str) or not value:
        raise ScenarioError(f"{path}: 'markers_bag' must name a marker bag")
    bag = Path(value).expanduser()
    return bag if bag.is_absolute() else repository_models().parent / bag


def load_scenario(name: str, case: str | int | None = None, overrides: list[str] = (),
                  markers_bag: Path | str | None = None, body: str | None = None) -> Scenario:
    """Assemble a scenario's nodes and merged parameters (no process is started).

    ``name``: a scenario name or file; ``case`` None: the scenario's default case;
    ``markers_bag``: for a replay scenario (role ``ik``), the marker bag to play instead of
    its ``markers_bag`` (:mod:`.replay`); ``body``: a body (name, or file relative to the
    working directory) instead of the scenario's, e.g. one scaled to a subject by
    ``nmloop scale`` (same joints and muscles, other geometry and parameters).
    """
    path = find_scenario(name)
    data = _load_yaml(path) or {}
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: a scenario file is a mapping")
    unknown = sorted(set(data) - _SCENARIO_KEYS)
    if unknown:
        raise ScenarioError(f"{path}: unknown key(s) {unknown}; a scenario has {sorted(_SCENARIO_KEYS)}")
    body_ref = (_body_reference(data.get("body"), path) if body is None
                else _body_reference(body, Path.cwd() / "--body"))
    body = load_body(body_ref)
    roles = _roles(data, path)
    controller = str(data.get("controller") or body.default_controller)
    cases = {str(k): _mapping(v, f"{path}: case {k}")
             for k, v in _mapping(data.get("cases"), f"{path}: 'cases'").items()}
    if not cases:
        raise ScenarioError(f"{path}: 'cases' must list at least one case")
    case = str(data.get("default_case", next(iter(cases)))) if case is None else str(case)
    if case not in cases:
        raise ScenarioError(f"scenario {path.stem}: unknown case {case!r}; known: {sorted(cases)}")
    specs = [ROLES[r] for r in roles]
    params = _scenario_parameters(data, path, specs, body_ref, controller)
    bag = None
    if "ik" in roles:
        from .replay import ReplayError, bind, load_marker_bag

        if markers_bag is None and "markers_bag" not in data:
            raise ScenarioError(f"{path}: a scenario with the role ik needs 'markers_bag' (or "
                                "nmloop replay BAG)")
        try:
            bag = load_marker_bag(markers_bag if markers_bag is not None
                                  else _markers_bag(data["markers_bag"], path))
        except ReplayError as exc:
            raise ScenarioError(str(exc)) from None
    elif markers_bag is not None:
        raise ScenarioError(f"scenario {path.stem} has no ik role: it cannot replay the marker "
                            f"bag {markers_bag} (nmloop list: the mocap-replay-* scenarios)")
    elif data.get("duration") == "bag":
        raise ScenarioError(f"{path}: 'duration: bag' needs the role ik and a marker bag")
    user: dict[str, dict[str, Any]] = {}
    for text in overrides:
        node, param, value = parse_override(text)
        user.setdefault(node, {})[param] = value
    for where, layer in ((f"{path}: parameters", data.get("parameters")),
                         (f"{path}: case {case}: set", cases[case].get("set")), ("--set", user)):
        for node, values in _node_layer(layer, where).items():
            if node not in params:
                raise ScenarioError(f"{where}: unknown node {node!r}; nodes: {sorted(params)}")
            params[node].update(values or {})
    if bag is not None:
        if CNS not in params:
            raise ScenarioError(f"{path}: the role ik needs the role cns (computed_muscle_control)")
        bind(params, body, bag, PLANT, CNS, ROLES["ik"].node,
             data.get("duration") == "bag" and "duration" not in user.get(PLANT, {}),
             ROLES["muscles"].node)
    _expand_per_body(params, body, path)
    _follow_exchange_step(params, body)
    scenario = Scenario(path.stem, case, str(cases[case].get("description", "")), body,
                        controller, specs, params, {}, path, tuple(cases),
                        bag.path if bag is not None else None,
                        tuple(bag.series) if bag is not None else ())
    _check_consistency(scenario)
    _complete_from_models(scenario, data.get("recorded_topics"))
    return scenario


#: Per-entity parameters a scenario for any body may give as one number, the same for every
#: muscle or joint of the body it runs on (``body-excitation``): node → parameter → entity.
#: A number there used to be refused (a list per entity is required), so no scenario that
#: ran before means anything else now.
SCALAR_PER_ENTITY: dict[str, dict[str, str]] = {
    CNS: {"excitation": "muscle", "pulse_excitation": "muscle"},
    PLANT: {"initial_velocity": "joint"},
}
#: ``arm_dynamics.initial_position: default_pose``: the body's default pose, each joint at its
#: coordinate's ``default_value`` in the body's .osim (a locked one at its lock)
DEFAULT_POSE = "default_pose"


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _expand_per_body(params: dict[str, dict[str, Any]], body: Body, path: Path) -> None:
    """Expand the one-number forms of :data:`SCALAR_PER_ENTITY` to one value per muscle or
    joint of ``body``, and ``initial_position: default_pose`` (:data:`DEFAULT_POSE`) to the
    body's default pose, in place (before the parameter files are written: the graph and an
    in-process run get the same lists)."""
    counts = {"muscle": len(body.muscle_names), "joint": len(body.joint_names)}
    for node, keys in SCALAR_PER_ENTITY.items():
        for key, entity in keys.items():
            value = params.get(node, {}).get(key)
            if _is_number(value):
                params[node][key] = [float(value)] * counts[entity]
    if params[PLANT].get("initial_position") == DEFAULT_POSE:
        params[PLANT]["initial_position"] = default_pose(body, path)


def default_pose(body: Body, where: Path | str) -> list[float]:
    """The default pose of an ``osim_skeleton`` body: per joint, in the body's joint order, its
    coordinate's ``default_value`` in the body's .osim (rad or m)."""
    from arm_dynamics.osim import load_osim
    from arm_dynamics.skeleton import find_model_file

    if body.plant.kind != "osim_skeleton":
        raise ScenarioError(f"{where}: arm_dynamics.initial_position: {DEFAULT_POSE} needs a "
                            f"body of plant kind osim_skeleton (an .osim's default values); "
                            f"body {body.name!r} has {body.plant.kind!r}: give a list")
    model = load_osim(find_model_file(str(body.plant.parameters["model_file"])),
                      urdf_skeleton=False)
    values = {c.name: float(c.default_value) for c in model.coordinates}
    missing = [j for j in body.joint_names if j not in values]
    if missing:
        raise ScenarioError(f"{where}: {DEFAULT_POSE}: joints {missing} of body {body.name!r} "
                            f"are not coordinates of {model.source}")
    return [values[j] for j in body.joint_names]


#: The spindle node's conduction delays (s), each checked against the run's length.
_DELAY_PARAMETERS = ("conduction_delay", "ia_conduction_delay", "ii_conduction_delay",
                     "ib_conduction_delay", "stretch_reflex_central_delay")


def _number(s: Scenario, node: str, key: str, default: float | None = None) -> float:
    """A node parameter that must be a number (before the nodes' own checks run)."""
    value = s.parameters.get(node, {}).get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f"parameter {node}.{key} = {value!r} must be a number")
    return float(value)


def _follow_exchange_step(params: dict[str, dict[str, Any]], body: Any) -> None:
    """The nodes that integrate or delay in steps (the spindle node's delay lines, a muscle
    kind with a ``step_size``: hill_mtu's activation and fibre states) take the plant's
    exchange step unless a layer set theirs (then it must be equal: _check_consistency)."""
    from muscle_model.muscles import muscle_parameters

    step = params[PLANT]["step_size"]
    sensors, muscles = ROLES["sensors"].node, ROLES["muscles"].node
    if sensors in params:
        params[sensors].setdefault("step_size", step)
    if muscles in params and "step_size" in muscle_parameters(body):
        params[muscles].setdefault("step_size", step)


def _same_activation(a: Any, b: Any) -> bool:
    """Two ``initial_activation`` values (a number or one per muscle) are the same start."""
    try:
        return b is not None and np.array_equal(np.asarray(a, dtype=float),
                                                np.asarray(b, dtype=float))
    except (TypeError, ValueError):
        return False


def _check_consistency(s: Scenario) -> None:
    """Cross-node checks a single node cannot make."""
    plant = s.parameters[PLANT]
    sensors = ROLES["sensors"].node
    spindle = s.parameters.get(sensors, {})
    step, duration = _number(s, PLANT, "step_size"), _number(s, PLANT, "duration")
    if "step_size" in spindle and abs(_number(s, sensors, "step_size") - step) > 1e-12:
        raise ScenarioError(f"spindle_reflex.step_size = {spindle['step_size']} differs from "
                            f"arm_dynamics.step_size = {plant['step_size']}")
    cns, muscles = s.parameters.get(CNS, {}), s.parameters.get(ROLES["muscles"].node, {})
    if "initial_activation" in cns and not _same_activation(cns["initial_activation"],
                                                            muscles.get("initial_activation")):
        raise ScenarioError(f"cns_controller.initial_activation = {cns['initial_activation']} "
                            f"must equal muscle_model.initial_activation = "
                            f"{muscles.get('initial_activation', '(its default)')}: the CMC "
                            "integrates the muscles' activation dynamics from the same start")
    if "step_size" in cns and abs(float(cns["step_size"]) - float(plant["step_size"])) > 1e-12:
        raise ScenarioError(f"cns_controller.step_size = {cns['step_size']} differs from "
                            f"arm_dynamics.step_size = {plant['step_size']}")
    if "step_size" in muscles and abs(float(muscles["step_size"]) - float(plant["step_size"])) > 1e-12:
        raise ScenarioError(f"muscle_model.step_size = {muscles['step_size']} differs from "
                            f"arm_dynamics.step_size = {plant['step_size']}")
    for name in _DELAY_PARAMETERS:
        delay = _number(s, sensors, name, 0.0)
        if delay >= duration:
            raise ScenarioError(f"spindle_reflex.{name} = {delay} s is not shorter than the "
                                f"run (arm_dynamics.duration = {plant['duration']} s): no delayed "
                                "signal would ever arrive")


def _complete_from_models(s: Scenario, recorded: Any) -> None:
    """The CNS's loop-closing topic and the recorded topics, from the models' declarations
    (the parameters are resolved and the models built here, so errors surface now)."""
    from .inprocess import build_models

    models = build_models(s)
    published = dict.fromkeys(t for spec in s.nodes for t in spec.publishes)
    published.update(dict.fromkeys(o.topic for o in getattr(models.plant, "outputs", ())))
    published.update(dict.fromkeys(s.input_topics))
    if models.controller is not None:
        s.nodes = [replace(spec, lockstep_topic=models.controller.lockstep_topic)
                   if spec.node == CNS else spec for spec in s.nodes]
        extra = getattr(models.controller, "extra_torque_topic", None)
        if extra:
            s.parameters[PLANT]["extra_torque_topic"] = extra
        published.update(dict.fromkeys(o.topic for o in models.controller.outputs))
        if models.controller.can_follow_reference:
            published[topics.REFERENCE_JOINT_STATES] = None
    if getattr(models.muscles, "provides_joint_damping", False):
        # the muscles send B = −∂τ/∂q̇ with their torques; the plant waits for both, unless
        # the scenario sets arm_dynamics.damping_topic: '' (the torque held explicitly over the
        # step: the CMC replays, whose one-step plant prediction does not model B)
        published[topics.MUSCLE_JOINT_DAMPING] = None
        s.parameters[PLANT].setdefault("damping_topic", topics.MUSCLE_JOINT_DAMPING)
    if recorded is not None:
        if not isinstance(recorded, list):
            raise ScenarioError(f"{s.path}: 'recorded_topics' must be a list of topics, got "
                                f"{recorded!r}")
        unknown = [t for t in recorded if t not in topics.ALL_TOPICS]
        if unknown:
            raise ScenarioError(f"{s.path}: recorded_topics {unknown} are not graph topics "
                                f"({sorted(topics.ALL_TOPICS)})")
        published = dict.fromkeys(recorded)
    s.recorded_topics = {t: topics.ALL_TOPICS[t] for t in published}


def lockstep_participants(s: Scenario, with_recorder: bool = True,
                          extra: list[str] = ()) -> list[str]:
    """The plant's ``lockstep_participants`` parameter for this graph.

    A plant alone and unrecorded waits for nobody: ``[""]`` (a ROS parameter file cannot give
    an empty list its string type; the plant skips empty entries)."""
    out = [f"{n.node}:{n.lockstep_topic}:{n.max_lag_steps}" for n in s.nodes if n.lockstep_topic]
    added = s.parameters[PLANT].get("extra_torque_topic")
    if added:   # e.g. CMC's reserve torques: the plant adds them at the same step
        out.append(f"{CNS}:{added}:0")
    if with_recorder:
        out.append(f"bag_recorder:{topics.RECORDER_PROGRESS}:{RECORDER_LAG_STEPS}")
    return out + list(extra) or [""]


def write_parameter_file(path: Path, node: str, values: dict[str, Any]) -> Path:
    """One ROS 2 parameter file (``{node: {ros__parameters: values}}``)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        yaml.safe_dump({node: {"ros__parameters": values}}, f, sort_keys=True)
    return path


def write_parameter_files(s: Scenario, directory: Path,
                          plant_extra: dict[str, Any] | None = None,
                          common: dict[str, Any] | None = None) -> dict[str, Path]:
    """One ROS 2 parameter file per node (``<dir>/<node>.yaml``); returns node → path.
    ``common``: parameters every node gets (the run id)."""
    paths = {}
    for spec in s.nodes:
        values = {**s.parameters[spec.node], **(common or {})}
        if spec.node == PLANT and plant_extra:
            values.update(plant_extra)
        paths[spec.node] = write_parameter_file(directory / f"{spec.node}.yaml", spec.node, values)
    return paths
