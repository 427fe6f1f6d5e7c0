"""Scenarios: which nodes a graph has, and the parameters each one runs with.

A scenario's parameters are the packages' shipped ``config/<scenario>.yaml`` files (ROS 2
parameter-file format), overlaid with the case's overrides (``config/<scenario>_cases.yaml``
of this package) and then with the user's ``--set node.param=value`` overrides. The merged
parameters are written, one ROS parameter file per node, next to the run's bag, so a run can
be repeated exactly by hand.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from neuromuscular_common import topics

from .environment import package_config


class ScenarioError(ValueError):
    """A scenario, case or override that cannot run; the message says which and why."""


@dataclass(frozen=True)
class NodeSpec:
    """One node of a graph: its package, executable, ROS node name and lock-step role."""

    package: str
    executable: str
    node: str
    lockstep_topic: str | None = None   # the output topic the plant waits for
    max_lag_steps: int = 0
    reads_joint_states: bool = False     # the plant waits for this node's /joint_states subscription


@dataclass
class Scenario:
    """A runnable graph: nodes (the plant first) and each node's parameter values."""

    name: str
    case: str
    description: str
    nodes: list[NodeSpec]
    parameters: dict[str, dict[str, Any]] = field(default_factory=dict)
    recorded_topics: dict[str, str] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return float(self.parameters["arm_dynamics"]["duration"])

    @property
    def step_size(self) -> float:
        return float(self.parameters["arm_dynamics"]["step_size"])


SINK_LAG_STEPS = 20       # afferent/segment sinks may trail the loop by this many steps
RECORDER_LAG_STEPS = 400  # the recorder reports progress every 50 steps

_PLANT = NodeSpec("arm_dynamics", "arm_dynamics_node", "arm_dynamics")
_MUSCLES = NodeSpec("muscle_model", "muscle_model_node", "muscle_model",
                    topics.MUSCLE_JOINT_TORQUES, reads_joint_states=True)
_SPINDLES = NodeSpec("spindle_reflex", "spindle_reflex_node", "spindle_reflex",
                     topics.AFFERENT_RATES, SINK_LAG_STEPS)

FOREARM_NODES = [
    _PLANT, _MUSCLES, _SPINDLES,
    NodeSpec("cns_controller", "cns_controller_node", "cns_controller", topics.CNS_COMMAND,
             reads_joint_states=True),
    NodeSpec("afferent_mapper", "afferent_mapper_node", "afferent_mapper",
             topics.SPINAL_ACTIVITY, SINK_LAG_STEPS),
]

#: K ch. 3: the plant and a CNS that produces the joint torques directly (no muscles).
TORSO_TORQUE_NODES = [
    _PLANT,
    NodeSpec("cns_controller", "torso_cns_node", "cns_controller", topics.CNS_JOINT_TORQUES,
             reads_joint_states=True),
]

#: K ch. 5: six muscles, their spindles and the CNS (no spinal-segment map: the torso muscles
#: have no row in P's Table 3.3).
TORSO_MUSCLE_NODES = [
    _PLANT, _MUSCLES, _SPINDLES,
    NodeSpec("cns_controller", "torso_cns_node", "cns_controller", topics.CNS_COMMAND,
             reads_joint_states=True),
]

_TORSO_TORQUE_TOPICS = (topics.CLOCK, topics.JOINT_STATES, topics.CNS_JOINT_TORQUES,
                        topics.PLANT_REACTION, topics.PLANT_CONSTRAINT)
_TORSO_MUSCLE_TOPICS = (topics.CLOCK, topics.JOINT_STATES, topics.REFERENCE_JOINT_STATES,
                        topics.CNS_COMMAND, topics.CNS_PLANE_CONTROL, topics.MUSCLE_KINEMATICS,
                        topics.MUSCLE_STATE, topics.MUSCLE_JOINT_TORQUES, topics.REFLEX_DRIVE,
                        topics.AFFERENT_RATES, topics.PLANT_REACTION, topics.PLANT_CONSTRAINT)


@dataclass(frozen=True)
class ScenarioSpec:
    """What a scenario name means: its nodes, the packages' parameter file (config/<config>.yaml)
    its cases file in this package and, inside it, the section of the scenario (None: top)."""

    nodes: list[NodeSpec]
    config: str
    cases_file: str
    section: str | None
    default_case: str
    recorded: tuple[str, ...] | None = None   # None: every forearm graph topic


SCENARIOS: dict[str, ScenarioSpec] = {
    "forearm": ScenarioSpec(FOREARM_NODES, "forearm", "forearm_cases.yaml", None, "1"),
    "torso-lyapunov": ScenarioSpec(TORSO_TORQUE_NODES, "torso", "torso_cases.yaml",
                                   "torso-lyapunov", "1",
                                   _TORSO_TORQUE_TOPICS + (topics.CNS_LYAPUNOV,)),
    "torso-soft": ScenarioSpec(TORSO_TORQUE_NODES, "torso", "torso_cases.yaml", "torso-soft", "2",
                               _TORSO_TORQUE_TOPICS),
    "torso-hard": ScenarioSpec(TORSO_TORQUE_NODES, "torso", "torso_cases.yaml", "torso-hard", "3",
                               _TORSO_TORQUE_TOPICS),
    "torso-sagittal": ScenarioSpec(TORSO_MUSCLE_NODES, "torso", "torso_cases.yaml",
                                   "torso-sagittal", "1", _TORSO_MUSCLE_TOPICS),
    "torso-3d": ScenarioSpec(TORSO_MUSCLE_NODES, "torso", "torso_cases.yaml", "torso-3d", "2",
                             _TORSO_MUSCLE_TOPICS),
}


def _load_yaml(path: Path) -> Any:
    try:
        with open(path, encoding="utf-8") as f:
            return yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as exc:
        raise ScenarioError(f"cannot read {path}: {exc}") from None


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


def available_cases(name: str) -> dict[str, Any]:
    spec = SCENARIOS[name]
    data = _load_yaml(package_config("neuromuscular_bringup", spec.cases_file)) or {}
    if spec.section is not None:
        data = data.get(spec.section) or {}
    cases = data.get("cases", {}) or {}
    return {str(k): v for k, v in cases.items()}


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


def load_scenario(name: str, case: str | int | None = None, overrides: list[str] = ()) -> Scenario:
    """Assemble a scenario's nodes and merged parameters (no process is started).

    ``case`` None: the scenario's default case (forearm: 1; each torso scenario has one).
    """
    if name not in SCENARIOS:
        raise ScenarioError(f"unknown scenario {name!r}; known: {sorted(SCENARIOS)}")
    spec = SCENARIOS[name]
    nodes = spec.nodes
    cases = available_cases(name)
    case = spec.default_case if case is None else str(case)
    if case not in cases:
        raise ScenarioError(f"scenario {name}: unknown case {case!r}; known: {sorted(cases)}")
    params = {n.node: node_parameters_from_file(package_config(n.package, f"{spec.config}.yaml"),
                                                n.node)
              for n in nodes}
    layers = [(f"case {case}", cases[case].get("set", {}) or {})]
    user: dict[str, dict[str, Any]] = {}
    for text in overrides:
        node, param, value = parse_override(text)
        user.setdefault(node, {})[param] = value
    layers.append(("--set", user))
    for where, layer in layers:
        for node, values in layer.items():
            if node not in params:
                raise ScenarioError(f"{where}: unknown node {node!r}; nodes: {sorted(params)}")
            params[node].update(values)
    recorded = (dict(topics.graph_topics()) if spec.recorded is None
                else {t: topics.ALL_TOPICS[t] for t in spec.recorded})
    scenario = Scenario(name, case, cases[case].get("description", ""), list(nodes), params,
                        recorded)
    _check_consistency(scenario)
    return scenario


def _check_consistency(s: Scenario) -> None:
    """Cross-node checks a single node cannot make."""
    plant = s.parameters["arm_dynamics"]
    spindle = s.parameters.get("spindle_reflex", {})
    if "step_size" in spindle and abs(float(spindle["step_size"]) - float(plant["step_size"])) > 1e-12:
        raise ScenarioError(f"spindle_reflex.step_size = {spindle['step_size']} differs from "
                            f"arm_dynamics.step_size = {plant['step_size']}")
    delay = float(spindle.get("conduction_delay", 0.0))
    if delay >= float(plant["duration"]):
        raise ScenarioError(f"spindle_reflex.conduction_delay = {delay} s is not shorter than the "
                            f"run (arm_dynamics.duration = {plant['duration']} s): no delayed "
                            "signal would ever arrive")


def lockstep_participants(s: Scenario, with_recorder: bool = True,
                          extra: list[str] = ()) -> list[str]:
    """The plant's ``lockstep_participants`` parameter for this graph."""
    out = [f"{n.node}:{n.lockstep_topic}:{n.max_lag_steps}" for n in s.nodes if n.lockstep_topic]
    if with_recorder:
        out.append(f"bag_recorder:{topics.RECORDER_PROGRESS}:{RECORDER_LAG_STEPS}")
    return out + list(extra)


def write_parameter_files(s: Scenario, directory: Path,
                          plant_extra: dict[str, Any] | None = None) -> dict[str, Path]:
    """One ROS 2 parameter file per node (``<dir>/<node>.yaml``); returns node → path."""
    directory.mkdir(parents=True, exist_ok=True)
    paths = {}
    for spec in s.nodes:
        values = dict(s.parameters[spec.node])
        if spec.node == "arm_dynamics" and plant_extra:
            values.update(plant_extra)
        path = directory / f"{spec.node}.yaml"
        with open(path, "w", encoding="utf-8") as f:
            yaml.safe_dump({spec.node: {"ros__parameters": values}}, f, sort_keys=True)
        paths[spec.node] = path
    return paths
