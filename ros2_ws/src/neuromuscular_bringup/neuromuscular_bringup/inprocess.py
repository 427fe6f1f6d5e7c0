"""Any scenario computed in one process, without DDS (the reference and the benchmark).

It builds the models the nodes build, from the same parameter tables, and calls them in the
order the lock-step graph computes them within a step:

  CNS(k) → muscle kinematics(k) → spindle reflex(k) → muscle forces(k) (hill_mtu: and the
  joint damping B(k) the plant applies implicitly) → afferents(k)
  → spinal map(k) → plant outputs(k) → plant step k → k+1

(roles the scenario does not have are skipped), passing each stage the same stamped tables
the nodes exchange. With ``timing``, :func:`run_inprocess` also adds up the wall time of each
role's work (:data:`STAGES`) without changing a number. It records, per topic, exactly what the nodes publish, as the series a
bag reader returns (:class:`~neuromuscular_bringup.bag_io.JointSeries`,
:class:`~neuromuscular_bringup.bag_io.ArraySeries`), so a graph's bag can be compared with an
in-process run topic by topic (the integration tests check it to the last bit).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from afferent_mapper.segments import MAPPER_PARAMETERS, segment_map_for
from arm_dynamics.ik_setup import IK_NODE_PARAMETERS, build_tracker
from arm_dynamics.plants import PLANT_NODE_PARAMETERS, build_plant, plant_parameters
from cns_controller.controllers import (CNS_NODE_PARAMETERS, build_controller,
                                        controller_parameters)
from muscle_model.muscles import (KINEMATICS_FIELDS, MUSCLE_NODE_PARAMETERS, STATE_FIELDS,
                                  build_muscles, forces_from, kinematics_table, muscle_parameters)
from neuromuscular_common import topics
from neuromuscular_common.body import load_body
from neuromuscular_common.joint_state import JointSample
from neuromuscular_common.outputs import JointValues
from neuromuscular_common.parameters import Param, resolve
from spindle_reflex.sensors import (DRIVE_FIELDS, RATE_FIELDS, SENSOR_PARAMETERS, SpinalSensors,
                                    afferents_from, reflex_from)
from neuromuscular_common.stamped_array import StampedArray

from .bag_io import ArraySeries, JointSeries
from cns_controller.lookahead_reference import frames_due

from .scenarios import CNS, PLANT, ROLE_OF_NODE, Scenario


def node_parameter_table(node: str, values: dict[str, Any]) -> dict[str, Param]:
    """The full parameter table of a graph node given its parameter values (body, kinds)."""
    role = ROLE_OF_NODE.get(node)
    if role is None:
        raise KeyError(f"no parameter table for node {node!r}")
    if role == "sensors":
        return SENSOR_PARAMETERS
    if role == "mapper":
        return MAPPER_PARAMETERS
    if role == "ik":
        return IK_NODE_PARAMETERS
    body = load_body(values.get("body", ""))
    if role == "plant":
        return {**PLANT_NODE_PARAMETERS, **plant_parameters(body)}
    if role == "muscles":
        return {**MUSCLE_NODE_PARAMETERS, **muscle_parameters(body)}
    return {**CNS_NODE_PARAMETERS, **controller_parameters(body, values.get("controller", ""))}


def resolved_parameters(s: Scenario) -> dict[str, dict[str, Any]]:
    """Every node's parameters, defaults filled in and validated (unknown names are errors)."""
    return {node: resolve(node_parameter_table(node, values), values, where=f"node {node}")
            for node, values in s.parameters.items()}


@dataclass
class Models:
    """The models of a scenario's nodes (None for a role the scenario does not have)."""

    parameters: dict[str, dict[str, Any]]
    plant: Any
    controller: Any = None
    muscles: Any = None
    sensors: SpinalSensors | None = None
    segment_map: Any = None
    tracker: Any = None


def build_models(s: Scenario) -> Models:
    """Build every node's model as the node does (same tables, same body)."""
    p = resolved_parameters(s)
    body = s.body
    models = Models(p, build_plant(body, p[PLANT]))
    models.plant.check_run(p[PLANT]["duration"])
    for node, values in p.items():
        role = ROLE_OF_NODE[node]
        if role == "cns":
            models.controller = build_controller(body, values["controller"], values,
                                                 values["reference_source"])
        elif role == "muscles":
            models.muscles = build_muscles(body, values)
        elif role == "sensors":
            models.sensors = SpinalSensors(body, values)
        elif role == "mapper":
            models.segment_map = segment_map_for(body, values["segments"])
        elif role == "ik":
            models.tracker = build_tracker(body, values)
    return models


@dataclass
class InProcessRun:
    """What the graph would publish, per topic, over the steps 0..N."""

    topics: dict[str, JointSeries | ArraySeries]

    def joints(self, topic: str = topics.JOINT_STATES) -> JointSeries:
        return self.topics[topic]

    def arrays(self, topic: str) -> ArraySeries:
        return self.topics[topic]

    def field(self, topic: str, name: str) -> np.ndarray:
        """One field of an array topic for every entity, (T, n)."""
        series = self.topics[topic]
        return series.values[:, :, series.fields.index(name)]

    @property
    def position(self) -> np.ndarray:
        return self.joints().position


#: The stages :func:`run_inprocess` times: each role's model work, and ``recording`` (copying
#: every message into the recorded series, what the graph's publishers and recorder do).
STAGES = ("ik", "cns", "muscles", "sensors", "mapper", "plant", "recording")


class _StageClock:
    """Adds the wall time since its previous call to the stage named (``timing[stage]``, s);
    with ``timing`` None it does nothing."""

    def __init__(self, timing: dict[str, float] | None) -> None:
        self.timing = timing
        if timing is not None:
            for stage in STAGES:
                timing.setdefault(stage, 0.0)
        self.last = time.perf_counter()

    def __call__(self, stage: str) -> None:
        if self.timing is not None:
            now = time.perf_counter()
            self.timing[stage] += now - self.last
            self.last = now


class _TopicBuffer:
    """One topic's messages as preallocated arrays: stamps (T,) and one (T, *shape) array per
    part (the values of a table; position, velocity, effort of a JointState), grown by
    doubling when a topic gets more messages than ``capacity`` (a player's topics)."""

    def __init__(self, capacity: int, parts: dict[str, tuple[int, ...]]) -> None:
        self.count = 0
        self.stamps = np.empty(capacity, dtype=np.int64)
        self.parts = {name: np.zeros((capacity, *shape)) for name, shape in parts.items()}

    def next_row(self, stamp_ns: int) -> int:
        """The row of the next message (stamped ``stamp_ns``), growing the buffers if full."""
        k = self.count
        if k == len(self.stamps):
            grow = max(1, k)
            self.stamps = np.concatenate([self.stamps, np.empty(grow, dtype=np.int64)])
            self.parts = {name: np.concatenate([a, np.zeros((grow, *a.shape[1:]))])
                          for name, a in self.parts.items()}
        self.stamps[k] = stamp_ns
        self.count = k + 1
        return k

    def filled(self, name: str) -> np.ndarray:
        return self.parts[name][:self.count]


class _Recorder:
    """Collects the per-step messages of each topic as the nodes would publish them: each
    message's values are copied into the topic's preallocated arrays (what the node's
    message carries at that instant), and the stage reading the topic gets a view of them."""

    def __init__(self, joint_names: tuple[str, ...], capacity: int) -> None:
        self.joint_names = joint_names
        self.capacity = capacity
        self.labels: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {}
        self.buffers: dict[str, _TopicBuffer] = {}

    def array(self, topic: str, stamp_ns: int, entities, fields, values) -> StampedArray:
        buffer = self.buffers.get(topic)
        if buffer is None:
            self.labels[topic] = (tuple(entities), tuple(fields))
            buffer = self.buffers[topic] = _TopicBuffer(
                self.capacity, {"values": (len(entities), len(fields))})
        entities, fields = self.labels[topic]
        k = buffer.next_row(stamp_ns)
        rows = buffer.parts["values"]
        values = np.asarray(values, dtype=np.float64)
        if values.shape != rows.shape[1:]:  # e.g. one row given as (m,); the size must match
            values = values.reshape(rows.shape[1:])
        rows[k] = values
        return StampedArray(stamp_ns, entities, fields, rows[k])

    def joints(self, topic: str, stamp_ns: int, value: JointValues) -> JointSample:
        buffer = self.buffers.get(topic)
        if buffer is None:
            n = len(self.joint_names)
            buffer = self.buffers[topic] = _TopicBuffer(
                self.capacity, {"position": (n,), "velocity": (n,), "effort": (n,)})
        k = buffer.next_row(stamp_ns)
        parts = buffer.parts
        position, velocity, effort = parts["position"], parts["velocity"], parts["effort"]
        for rows, v in ((position, value.position), (velocity, value.velocity),
                        (effort, value.effort)):
            if len(v):  # an empty array reads as zeros (the rows start at 0)
                rows[k] = v
        return JointSample(stamp_ns, self.joint_names, position[k], velocity[k], effort[k])

    def output(self, output, stamp_ns: int, value: Any) -> Any:
        if output.type == topics.JOINT_STATE_TYPE:
            return self.joints(output.topic, stamp_ns, value)
        return self.array(output.topic, stamp_ns, output.entities, output.fields, value)

    def series(self) -> dict[str, JointSeries | ArraySeries]:
        """Every topic as the series a bag reader returns (:func:`.bag_io.joint_series`,
        :func:`.bag_io.array_series` of the same messages)."""
        out: dict[str, JointSeries | ArraySeries] = {}
        for topic, b in self.buffers.items():
            stamps = b.stamps[:b.count].copy()
            if topic in self.labels:
                entities, fields = self.labels[topic]
                out[topic] = ArraySeries(stamps * 1e-9, entities, fields,
                                         b.filled("values").copy(), stamps)
            else:
                out[topic] = JointSeries(stamps * 1e-9, self.joint_names,
                                         b.filled("position").copy(), b.filled("velocity").copy(),
                                         b.filled("effort").copy(), stamps)
        return out


def run_inprocess(s: Scenario, reference: JointSeries | None = None,
                  timing: dict[str, float] | None = None) -> InProcessRun:
    """Run scenario ``s`` in this process.

    ``reference``: a recorded /reference/joint_states the CNS follows (as with a bag player;
    the controller must then have ``reference_source: topic``), else its own generator.
    ``timing``: a dict that gets, per stage of :data:`STAGES`, the wall seconds of the run
    spent in it (the models' building excluded); the results are the same with or without.
    """
    m = build_models(s)
    pp = m.parameters[PLANT]
    plant, cns, muscles, sensors = m.plant, m.controller, m.muscles, m.sensors
    names = tuple(plant.joint_names)
    dt_ns = int(round(pp["step_size"] * 1e9))
    steps = int(round(pp["duration"] / pp["step_size"]))
    out = _Recorder(names, steps + 1)
    q, qd = plant.initial_state(np.array(pp["initial_position"]), np.array(pp["initial_velocity"]))
    applied = np.zeros(len(names))
    cns_outputs = {o.topic: o for o in cns.outputs} if cns is not None else {}
    plant_outputs = {o.topic: o for o in getattr(plant, "outputs", ())}
    if reference is not None and (cns is None or not cns.follows_reference):
        raise ValueError("a reference to follow needs a CNS with reference_source: topic")
    player = _MarkerPlayer(s, m, out) if s.input_bag is not None else None
    clock = _StageClock(timing)
    for k in range(steps + 1):
        stamp = k * dt_ns
        t = stamp * 1e-9
        effort = plant.joint_effort(t, q, qd, applied)
        clock("plant")
        state = out.joints(topics.JOINT_STATES, stamp, JointValues(q, qd, effort))
        clock("recording")
        if player is not None:
            player.tick(stamp, clock)
        ref = None
        if reference is not None:
            ref = out.joints(topics.REFERENCE_JOINT_STATES, stamp,
                             JointValues(reference.position[k], reference.velocity[k],
                                         reference.effort[k]))
        published = {}
        clock("recording")
        if cns is not None:
            values = cns.step(t, state, ref)
            clock("cns")
            published = {topic: out.output(cns_outputs[topic], stamp, value)
                         for topic, value in values.items()}
            clock("recording")
        torque = published[topics.CNS_JOINT_TORQUES].effort if topics.CNS_JOINT_TORQUES in published \
            else np.zeros(len(names))
        extra = pp.get("extra_torque_topic")
        damping = None
        if muscles is not None:
            command = published[topics.CNS_COMMAND]
            table = kinematics_table(muscles, state)
            clock("muscles")
            kinematics = out.array(topics.MUSCLE_KINEMATICS, stamp, muscles.muscle_names,
                                   KINEMATICS_FIELDS, table)
            clock("recording")
            table = reflex_from(sensors, kinematics, command)
            clock("sensors")
            drive = out.array(topics.REFLEX_DRIVE, stamp, sensors.muscle_names, DRIVE_FIELDS,
                              table)
            clock("recording")
            mo = forces_from(muscles, command, drive)
            table = mo.state()
            clock("muscles")
            muscle_state = out.array(topics.MUSCLE_STATE, stamp, muscles.muscle_names,
                                     STATE_FIELDS, table)
            if mo.joint_damping is not None:
                damping = out.array(topics.MUSCLE_JOINT_DAMPING, stamp, names, names,
                                    mo.joint_damping).values
                if not pp.get("damping_topic"):  # published, not applied (scenarios.py)
                    damping = None
            torque = out.joints(topics.MUSCLE_JOINT_TORQUES, stamp,
                                JointValues(effort=mo.joint_torque)).effort
            clock("recording")
            table = afferents_from(sensors, muscle_state)
            clock("sensors")
            rates = out.array(topics.AFFERENT_RATES, stamp, sensors.muscle_names, RATE_FIELDS,
                              table)
            clock("recording")
            if m.segment_map is not None:
                table = m.segment_map.activity_table(rates.values)
                clock("mapper")
                out.array(topics.SPINAL_ACTIVITY, stamp, m.segment_map.segments, RATE_FIELDS,
                          table)
                clock("recording")
        if plant_outputs:
            for topic, value in plant.output_values(q, qd, torque).items():
                clock("plant")
                out.output(plant_outputs[topic], stamp, value)
                clock("recording")
        if extra:
            torque = np.asarray(torque, dtype=np.float64) + published[extra].effort
        if k < steps:
            applied = np.array(torque, dtype=np.float64)
            if damping is None:
                q, qd = plant.step(q, qd, applied, dt_ns * 1e-9, t)
            else:
                q, qd = plant.step(q, qd, applied, dt_ns * 1e-9, t, damping=damping)
        clock("plant")
    series = out.series()
    clock("recording")
    if player is not None:  # the recorder keeps, per topic, messages up to the first >= the end
        series.update({t: _until(series[t], steps * dt_ns) for t in player.topics})
    return InProcessRun(series)


class _MarkerPlayer:
    """The bag player (array topics ahead by the CMC's look-ahead) and the IK node, in process:
    on the tick t_k the frames due (:func:`cns_controller.lookahead_reference.frames_due`) are
    recorded, solved (the IK node's tracker, frame by frame) and handed to the CMC."""

    def __init__(self, s: Scenario, m: Models, out: "_Recorder") -> None:
        from .replay import load_marker_bag

        self.bag = load_marker_bag(s.input_bag)
        self.tracker, self.cns, self.out = m.tracker, m.controller, out
        self.lookahead_ns = self.cns.lookahead.lookahead_ns
        self.sent = {t: 0 for t in self.bag.series}
        self.topics = tuple(self.bag.series) + (topics.REFERENCE_JOINT_STATES,)

    def tick(self, stamp: int, clock: _StageClock) -> None:
        for topic, series in self.bag.series.items():
            due = frames_due(series.stamps_ns, stamp, self.lookahead_ns)
            for i in range(self.sent[topic], due):
                frame = self.out.array(topic, int(series.stamps_ns[i]), series.entities,
                                       series.fields, series.values[i])
                clock("recording")
                if topic == topics.MOCAP_MARKERS:
                    q, _ = self.tracker.solve(frame.entities, frame.values)
                    clock("ik")
                    self.cns.add_reference(self.out.joints(topics.REFERENCE_JOINT_STATES,
                                                           frame.stamp_ns, JointValues(q)))
                    clock("recording")
            self.sent[topic] = max(self.sent[topic], due)


def _until(series, end_ns: int):
    """A series cut after its first sample stamped >= end_ns (what the recorder writes)."""
    stamps = np.asarray(series.stamps_ns)
    n = int(np.searchsorted(stamps, end_ns, side="left")) + 1
    return type(series)(**{f: (v[:n] if isinstance(v, np.ndarray) and len(v) == len(stamps) else v)
                           for f, v in vars(series).items()})
