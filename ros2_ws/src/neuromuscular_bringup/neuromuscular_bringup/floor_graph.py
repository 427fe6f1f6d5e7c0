"""The floor of a scenario's graph: the same processes and messages, and no model work.

``floor_scenario(s)`` turns scenario ``s`` into a graph that :class:`~.graph.GraphRun` runs
like the real one: one ``floor_node`` process per node of ``s``, under the same node name,
publishing the same topics with the same message types, sizes and labels (the entities and
fields of every array, the joint names and filled arrays of every JointState), read by the
same subscribers, with the same QoS (:func:`neuromuscular_common.qos.lockstep_qos`), in the
same lock-step dependency order within a step, and recorded by the same recorder
(``bag_recorder``, the scenario's recorded topics). Each node only waits until the inputs of
its step are in and then publishes preallocated messages (the stamp set, the values zero).
So ``graph / floor`` says how much of a step the models cost against what the transport, the
recorder and the executor cost (``nmloop bench``: ``floor_recorded``, ``floor_unrecorded``).

What each node publishes and when is derived from the scenario, not written per scenario:

* the topics and their layouts: the tables ``run_inprocess`` computes for the scenario
  (the same tables the nodes publish, tests/test_graph_equals_inprocess.py) -- entities,
  fields and joint names; which arrays a JointState fills: :data:`JOINT_STATE_ARRAYS`;
* the lock-step order: :func:`node_rules`, each role's rule "these inputs of step k in →
  these outputs of step k, in this order", as the role's node does it (muscle_node.py,
  spindle_node.py, cns_node.py, mapper_node.py), with the model flags that change it (a
  stretch reflex that reads the previous step's afferents, a CNS that follows a reference
  topic, muscles that send their joint damping);
* the plant: ``arm_dynamics_node``'s barrier (:class:`~neuromuscular_common.lockstep.
  LockstepBarrier`, the same ``lockstep_participants`` and lags ``GraphRun`` gives the real
  plant, plus its torque, damping and extra-torque topics; what it reads deserialized, what it
  only counts raw), /joint_states then /clock per step, its model's extra outputs, and
  /plant/progress (so the benchmark times it the same way).

Roles the floor does not model (``ik``: a marker-bag replay, whose player feeds the CNS ahead
of the loop) are refused with :class:`FloorError`.
"""
from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, replace
from typing import Any

from neuromuscular_common import topics
from neuromuscular_common.errors import BadInput

from .scenarios import CNS, PLANT, ROLE_OF_NODE, ROLES, Scenario

PACKAGE = "neuromuscular_bringup"
EXECUTABLE = "floor_node"

#: The arrays each JointState topic fills (the others are empty), as its publisher does:
#: the plant's state (plant_node.py), a generated reference and CMC's filtered reference
#: (controllers.py, cmc_controller.py) fill all three; torques only the effort
#: (muscle_node.py, controllers.py).
JOINT_STATE_ARRAYS: dict[str, tuple[str, ...]] = {
    topics.JOINT_STATES: ("position", "velocity", "effort"),
    topics.REFERENCE_JOINT_STATES: ("position", "velocity", "effort"),
    topics.CNS_FILTERED_REFERENCE: ("position", "velocity", "effort"),
    topics.MUSCLE_JOINT_TORQUES: ("effort",),
    topics.CNS_JOINT_TORQUES: ("effort",),
    topics.CNS_RESERVE_TORQUES: ("effort",),
}


class FloorError(BadInput):
    """A scenario whose floor graph cannot be built; the message says which role or topic."""


def done(topic: str, lag: int = 0) -> str:
    """The internal input "this node has published ``topic`` of step k - ``lag``"."""
    return f"@{topic}@{lag}"


def parse_done(token: str) -> tuple[str, int] | None:
    """``done(topic, lag)`` → (topic, lag); None for a topic input."""
    if not token.startswith("@"):
        return None
    topic, lag = token[1:].rsplit("@", 1)
    return topic, int(lag)


@dataclass(frozen=True)
class Rule:
    """Once every input of step k is in (topics, or :func:`done` markers), publish
    ``outputs`` of step k in this order."""

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]


def node_rules(s: Scenario, models: Any) -> dict[str, list[Rule]]:
    """Each non-plant node's rules, as its real node computes a step (module docstring)."""
    rules: dict[str, list[Rule]] = {}
    for spec in s.nodes[1:]:
        role = ROLE_OF_NODE[spec.node]
        if role == "muscles":
            after = tuple([topics.MUSCLE_JOINT_DAMPING]
                          if getattr(models.muscles, "provides_joint_damping", False) else [])
            rules[spec.node] = [
                Rule((topics.JOINT_STATES,), (topics.MUSCLE_KINEMATICS,)),
                Rule((topics.REFLEX_DRIVE, topics.CNS_COMMAND, done(topics.MUSCLE_KINEMATICS)),
                     after + (topics.MUSCLE_JOINT_TORQUES, topics.MUSCLE_STATE))]
        elif role == "sensors":
            gate = (done(topics.AFFERENT_RATES, 1),) if models.sensors.reflex_reads_afferents \
                else ()
            rules[spec.node] = [
                Rule((topics.MUSCLE_KINEMATICS, topics.CNS_COMMAND) + gate, (topics.REFLEX_DRIVE,)),
                Rule((topics.MUSCLE_STATE,), (topics.AFFERENT_RATES,))]
        elif role == "cns":
            c = models.controller
            if getattr(c, "follows_lookahead", False):
                raise FloorError(f"scenario {s.name}: the floor graph does not model a CNS that "
                                 "reads its reference ahead of the loop (computed muscle control)")
            inputs = (topics.JOINT_STATES,) + ((topics.REFERENCE_JOINT_STATES,)
                                               if c.follows_reference else ())
            rules[spec.node] = [Rule(inputs, tuple(o.topic for o in c.outputs))]
        elif role == "mapper":
            rules[spec.node] = [Rule((topics.AFFERENT_RATES,), (topics.SPINAL_ACTIVITY,))]
        else:
            raise FloorError(f"scenario {s.name}: the floor graph has no rule for the role "
                             f"{role!r} (node {spec.node}); it models {sorted(_MODELLED)}")
    return rules


_MODELLED = ("plant", "muscles", "sensors", "cns", "mapper")


def message_templates(s: Scenario) -> dict[str, dict]:
    """topic → the layout of its message (JSON-able): ``{"type", "entities", "fields"}`` for
    an array, ``{"type", "names", "arrays"}`` for a JointState, ``{"type"}`` for /clock;
    from the tables ``run_inprocess`` computes for ``s`` (what the nodes publish)."""
    from .inprocess import run_inprocess

    run = run_inprocess(s)   # the whole run: a shorter one may end before a model's events
    out: dict[str, dict] = {topics.CLOCK: {"type": topics.CLOCK_TYPE}}
    for topic, series in run.topics.items():
        kind = topics.ALL_TOPICS[topic]
        if kind == topics.JOINT_STATE_TYPE:
            if topic not in JOINT_STATE_ARRAYS:
                raise FloorError(f"{topic}: no entry in floor_graph.JOINT_STATE_ARRAYS (which "
                                 "of position/velocity/effort its publisher fills)")
            out[topic] = {"type": kind, "names": list(series.names),
                          "arrays": list(JOINT_STATE_ARRAYS[topic])}
        else:
            out[topic] = {"type": kind, "entities": list(series.entities),
                          "fields": list(series.fields)}
    return out


def floor_specs(s: Scenario) -> dict[str, dict]:
    """node → its floor specification (the ``floor`` parameter of its process, as JSON)."""
    from .inprocess import build_models

    if s.input_bag is not None or s.has("ik"):
        raise FloorError(f"scenario {s.name}: the floor graph does not model a marker-bag "
                         "replay (role ik)")
    models = build_models(s)
    p = models.parameters[PLANT]
    step_ns = int(round(p["step_size"] * 1e9))
    templates = message_templates(s)
    rules = node_rules(s, models)
    specs: dict[str, dict] = {}
    for node, node_rules_ in rules.items():
        outputs = [t for r in node_rules_ for t in r.outputs]
        missing = [t for t in outputs if t not in templates]
        if missing:
            raise FloorError(f"node {node}: the in-process run computes no table for {missing}")
        specs[node] = {"rules": [{"inputs": list(r.inputs), "outputs": list(r.outputs)}
                                 for r in node_rules_],
                       "messages": {t: templates[t] for t in outputs},
                       "input_types": {t: topics.ALL_TOPICS[t] for r in node_rules_
                                       for t in r.inputs if parse_done(t) is None},
                       "step_ns": step_ns}
    plant_outputs = [o.topic for o in getattr(models.plant, "outputs", ())]
    specs[PLANT] = {
        "step_ns": step_ns,
        "last_step": int(round(p["duration"] / p["step_size"])),
        "progress_steps": max(1, int(round(p["progress_every"] / p["step_size"])))
        if p["progress_every"] > 0 else 0,
        "torque_topic": p["torque_topic"], "damping_topic": p["damping_topic"],
        "extra_torque_topic": p["extra_torque_topic"],
        "messages": {t: templates[t] for t in
                     [topics.JOINT_STATES, topics.CLOCK, *plant_outputs]},
        "outputs": plant_outputs,
    }
    return specs


def floor_scenario(s: Scenario, progress_listener: bool = False) -> Scenario:
    """``s`` with every node replaced by a ``floor_node`` of the same name (module
    docstring); the recorded topics, duration and step are those of ``s``. With
    ``progress_listener`` (the benchmark's) the plant does not start before /plant/progress
    has a subscriber: a floor run can end within a second, before DDS discovery would let a
    listener hear it."""
    specs = floor_specs(s)
    specs[PLANT]["progress_listener"] = progress_listener
    nodes = [replace(spec, package=PACKAGE, executable=EXECUTABLE) for spec in s.nodes]
    params: dict[str, dict[str, Any]] = {n.node: {"floor": json.dumps(specs[n.node])}
                                         for n in s.nodes}
    for key in ("step_size", "duration"):   # Scenario.step_size/.duration (GraphRun reads them)
        params[PLANT][key] = s.parameters[PLANT][key]
    return replace(s, name=f"{s.name}-floor", nodes=nodes, parameters=params,
                   recorded_topics=dict(s.recorded_topics))


# ----------------------------------------------------------------------------- the process

def _message(layout: dict) -> Any:
    """A preallocated message of ``layout`` (values zero, stamp 0)."""
    import numpy as np

    from neuromuscular_common.joint_state import to_joint_state
    from neuromuscular_common.stamped_array import to_message

    if layout["type"] == topics.CLOCK_TYPE:
        from rosgraph_msgs.msg import Clock

        return Clock()
    if layout["type"] == topics.JOINT_STATE_TYPE:
        n = len(layout["names"])
        arrays = {a: np.zeros(n) for a in layout["arrays"]}
        return to_joint_state(0, layout["names"], **arrays)
    return to_message(0, layout["entities"], layout["fields"],
                      np.zeros((len(layout["entities"]), len(layout["fields"]))))


def _message_class(msgtype: str) -> Any:
    if msgtype == topics.JOINT_STATE_TYPE:
        from sensor_msgs.msg import JointState

        return JointState
    if msgtype == topics.CLOCK_TYPE:
        from rosgraph_msgs.msg import Clock

        return Clock
    from std_msgs.msg import Float64MultiArray

    return Float64MultiArray


class _Stamper:
    """Sets the stamp of step ``stamp_ns`` into a preallocated message and reads it back."""

    @staticmethod
    def write(msg: Any, msgtype: str, stamp_ns: int) -> Any:
        from neuromuscular_common.joint_state import set_time

        if msgtype == topics.JOINT_STATE_TYPE:
            set_time(msg.header.stamp, stamp_ns)
        elif msgtype == topics.CLOCK_TYPE:
            set_time(msg.clock, stamp_ns)
        else:
            msg.data[0] = stamp_ns * 1e-9
        return msg

    @staticmethod
    def read(msg: Any, msgtype: str) -> int:
        from neuromuscular_common.joint_state import time_to_ns
        from neuromuscular_common.stamped_array import seconds_to_ns

        if msgtype == topics.JOINT_STATE_TYPE:
            return time_to_ns(msg.header.stamp)
        return seconds_to_ns(msg.data[0])


def make_floor_node(name: str) -> Any:
    """The rclpy node of one floor process (the plant's, or a relay's by its rules)."""
    from neuromuscular_common.graph_node import GraphNode

    from neuromuscular_common.cdr_stamps import cdr_array_stamp_ns, cdr_time_ns
    from neuromuscular_common.lockstep import LockstepBarrier, Participant
    from neuromuscular_common.qos import lockstep_qos
    from neuromuscular_common.step_sync import StepAssembler
    from neuromuscular_common.stamped_array import to_message

    class FloorNode(GraphNode):
        def __init__(self) -> None:
            super().__init__(name)
            text = self.declare_parameter("floor", "").value
            try:
                spec = json.loads(text)
            except ValueError:
                raise FloorError(f"parameter 'floor' of {name} is not a floor specification "
                                 f"(JSON): {text[:80]!r}") from None
            self.error: str | None = None
            self.done = False
            qos = self.qos = lockstep_qos()
            self.step_ns = spec["step_ns"]
            self.types = {t: m["type"] for t, m in spec["messages"].items()}
            self.msgs = {t: _message(m) for t, m in spec["messages"].items()}
            self.pubs = {t: self.create_publisher(_message_class(m["type"]), t, qos)
                         for t, m in spec["messages"].items()}
            if name == PLANT:
                self._init_plant(spec)
            else:
                self._init_relay(spec)

        def _publish(self, topic: str, stamp_ns: int) -> None:
            self.pubs[topic].publish(_Stamper.write(self.msgs[topic], self.types[topic],
                                                    stamp_ns))

        # -- a node of the loop: rules ----------------------------------------------------
        def _init_relay(self, spec: dict) -> None:
            self.assemblers: list[StepAssembler] = []
            self.by_input: dict[str, list[StepAssembler]] = {}
            for r in spec["rules"]:
                outputs = tuple(r["outputs"])
                assembler = StepAssembler(r["inputs"],
                                          lambda stamp, _inputs, o=outputs: self._fire(stamp, o))
                self.assemblers.append(assembler)
                for token in r["inputs"]:
                    self.by_input.setdefault(token, []).append(assembler)
                    marker = parse_done(token)
                    if marker is not None and marker[1] > 0:   # step 0 has no previous step
                        for k in range(marker[1]):
                            assembler.add(token, k * self.step_ns, None)
            for topic, msgtype in spec["input_types"].items():
                self.create_subscription(_message_class(msgtype), topic,
                                         lambda msg, t=topic, m=msgtype: self._received(t, m, msg),
                                         self.qos)

        def _received(self, topic: str, msgtype: str, msg: Any) -> None:
            stamp = _Stamper.read(msg, msgtype)
            for assembler in self.by_input[topic]:
                assembler.add(topic, stamp, None)

        def _fire(self, stamp_ns: int, outputs: tuple[str, ...]) -> None:
            for topic in outputs:
                self._publish(topic, stamp_ns)
            for topic in outputs:
                for lag in (0, 1):
                    for assembler in self.by_input.get(done(topic, lag), ()):
                        assembler.add(done(topic, lag), stamp_ns + lag * self.step_ns, None)

        # -- the plant: the barrier -------------------------------------------------------
        def _init_plant(self, spec: dict) -> None:
            from arm_dynamics.plants import PLANT_NODE_PARAMETERS
            from neuromuscular_common.parameters import declare_all

            # the real plant's declarations of the parameters the floor plant reads (types,
            # int → float coercion, checks)
            p = declare_all(self, {k: PLANT_NODE_PARAMETERS[k] for k in (
                "lockstep_participants", "expected_subscribers", "lockstep_timeout",
                "startup_timeout", "step_size", "duration")})
            self.params = p
            self.last_step, self.progress_steps = spec["last_step"], spec["progress_steps"]
            self.progress_listener = spec.get("progress_listener", False)
            self.outputs = spec["outputs"]
            participants = [Participant.parse(x) for x in p["lockstep_participants"] if x]
            self.barrier = LockstepBarrier(participants, 0, self.step_ns)
            self.torque_topic = spec["torque_topic"]
            self.damping_topic = spec["damping_topic"]
            self.extra_topic = spec["extra_torque_topic"]
            self.seen: dict[str, set[int]] = {t: set() for t in
                                              (self.torque_topic, self.damping_topic,
                                               self.extra_topic) if t}
            self.progress_pub = self.create_publisher(_message_class(topics.ARRAY_TYPE),
                                                      topics.PLANT_PROGRESS, self.qos)
            for topic in sorted(set(self.barrier.topics) | set(self.seen)):
                msgtype = topics.ALL_TOPICS.get(topic, topics.ARRAY_TYPE)
                if topic in self.seen:   # what the plant reads (torque, damping): deserialized
                    self.create_subscription(
                        _message_class(msgtype), topic,
                        lambda msg, t=topic, m=msgtype: self._plant_input(t, _Stamper.read(msg, m)),
                        self.qos)
                else:                    # what it only counts: raw, as plant_node.py
                    stamp_of = cdr_time_ns if msgtype == topics.JOINT_STATE_TYPE \
                        else cdr_array_stamp_ns
                    self.create_subscription(
                        _message_class(msgtype), topic,
                        lambda data, t=topic, f=stamp_of: self._plant_input(t, f(data)),
                        self.qos, raw=True)
            self.step = 0
            self.started = False
            self.outputs_sent = -1
            self.start_wall = self.last_wall = self.first_wall = time.monotonic()
            self.create_timer(0.05, self._check)

        def _plant_input(self, topic: str, stamp: int) -> None:
            if topic in self.seen:
                self.seen[topic].add(stamp // self.step_ns)
            if topic in self.barrier.topics:
                self.barrier.record(topic, stamp)
            self._advance()

        def _publish_outputs(self) -> None:
            if self.outputs and self.outputs_sent < self.step:
                for topic in self.outputs:
                    self._publish(topic, self.step * self.step_ns)
                self.outputs_sent = self.step

        def _publish_state(self) -> None:
            stamp = self.step * self.step_ns
            for topic in (topics.JOINT_STATES, topics.CLOCK):   # the state first, as the plant
                if topic in self.msgs:
                    self._publish(topic, stamp)
            self.last_wall = time.monotonic()
            if self.progress_steps and self.step % self.progress_steps == 0:
                self._progress()

        def _progress(self) -> None:
            wall = time.monotonic() - self.first_wall
            self.progress_pub.publish(to_message(self.step * self.step_ns, [PLANT],
                                                 ("step", "last_step", "wall_s"),
                                                 [[self.step, self.last_step, wall]]))

        def _has(self, topic: str) -> bool:
            """Step k of ``topic`` is in (or the plant does not wait for it: no topic, or a
            torque topic that is no lock-step participant steps with zero torque)."""
            if not topic or (topic == self.torque_topic and topic not in self.barrier.topics):
                return True
            return self.step in self.seen[topic]

        def _advance(self) -> None:
            while self.started and not self.done:
                final = self.step == self.last_step
                if final and self._has(self.torque_topic):
                    self._publish_outputs()
                if self.barrier.lagging(self.step, final=final):
                    return
                if final:
                    self.done = True
                    self._progress()
                    wall = time.monotonic() - self.first_wall
                    self.get_logger().info(f"floor run complete: {self.last_step + 1} steps in "
                                           f"{wall:.2f} s wall ({self.last_step / wall:.0f} "
                                           "steps/s)")
                    return
                if not (self._has(self.extra_topic) and self._has(self.damping_topic)
                        and self._has(self.torque_topic)):
                    return
                for seen in self.seen.values():
                    seen.discard(self.step)
                self._publish_outputs()
                self.step += 1
                self._publish_state()

        def _check(self) -> None:
            now = time.monotonic()
            if not self.started:
                ready = (self.pubs[topics.JOINT_STATES].get_subscription_count()
                         >= self.params["expected_subscribers"]
                         and all(self.count_publishers(t) > 0 for t in self.barrier.topics)
                         and (not self.progress_listener
                              or self.progress_pub.get_subscription_count() > 0))
                if ready:
                    self.started = True
                    self.first_wall = self.last_wall = time.monotonic()
                    self._publish_state()
                    self._advance()
                elif now - self.start_wall > self.params["startup_timeout"]:
                    self.error = (f"floor graph not ready after {self.params['startup_timeout']}"
                                  " s")
                return
            if not self.done and now - self.last_wall > max(self.params["lockstep_timeout"],
                                                            self.params["startup_timeout"]):
                silent = self.barrier.lagging(self.step, final=self.step == self.last_step)
                self.error = (f"floor lock-step timeout at step {self.step}: no answer from "
                              f"{', '.join(f'{q.node} ({q.topic})' for q in silent) or 'torque'}")

    return FloorNode()


def node_name_from_arguments(argv: list[str]) -> str:
    """The node name: the one section of the ``--params-file`` GraphRun passes."""
    import yaml

    try:
        path = argv[argv.index("--params-file") + 1]
    except (ValueError, IndexError):
        raise FloorError("floor_node needs --ros-args --params-file FILE (a file with one node "
                         "section, as GraphRun writes it)") from None
    with open(path, encoding="utf-8") as f:
        sections = list((yaml.safe_load(f) or {}).keys())
    if len(sections) != 1:
        raise FloorError(f"{path}: floor_node needs exactly one node section, got {sections}")
    return sections[0]


def main(args: list[str] | None = None) -> None:
    from neuromuscular_common.node_runtime import run

    argv = sys.argv if args is None else args
    name = node_name_from_arguments(argv)
    sys.exit(run(lambda: make_floor_node(name), name, args))


if __name__ == "__main__":
    main()
