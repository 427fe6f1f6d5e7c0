"""arm_dynamics_node: the rigid-body plant, the graph's clock.

Publishes /clock and /joint_states (q, q̇, and as effort the plant's ``joint_effort``: the
muscle torque (plus, with ``extra_torque_topic``, e.g. CMC's reserve torques, that topic's
effort of the same step) that acted over the step into this state, or for a prescribed joint the
inverse-dynamics torque the motion needs) for every exchange step. In ``lockstep`` mode it integrates from step
k to k+1 only when every lock-step participant has answered step k (within its allowed lag)
and names the silent ones after ``lockstep_timeout`` seconds of wall time; in
``free_running`` mode it steps on a wall-clock timer at ``real_time_factor`` with the latest
torque received (zero-order hold). With ``pace`` > 0 (lockstep only) it also does not
publish step k before (k − 1)·step_size/pace wall seconds after step 1 (the schedule starts
once the graph has answered step 0): it sleeps on a one-shot timer when the graph is ahead,
and reports each step's lag behind that schedule (``neuromuscular_common.pacing``) — the same
data as the unpaced run, on the wall clock.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
from neuromuscular_common.graph_node import GraphNode
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from neuromuscular_common import topics
from neuromuscular_common.cdr_stamps import cdr_array_stamp_ns, cdr_time_ns
from neuromuscular_common.joint_state import JointStateMessage, from_joint_state, set_time
from neuromuscular_common.lockstep import COMPLETE_MARK, STARTED_MARK, LockstepBarrier, Participant
from neuromuscular_common.node_runtime import run
from neuromuscular_common.body import load_body
from neuromuscular_common.outputs import OutputPublishers
from neuromuscular_common.pacing import Pacer, report_lines
from neuromuscular_common.parameters import ParameterError, check_length_matches, declare_all
from neuromuscular_common.qos import lockstep_qos
from neuromuscular_common.stamped_array import from_message, to_message

from .plants import PLANT_NODE_PARAMETERS, build_plant, plant_parameters


class PlantNode(GraphNode):
    def __init__(self) -> None:
        super().__init__("arm_dynamics")
        p = declare_all(self, PLANT_NODE_PARAMETERS)
        body = load_body(p["body"])
        self.plant = build_plant(body, declare_all(self, plant_parameters(body)))
        self.joint_names = tuple(self.plant.joint_names)
        for name in ("initial_position", "initial_velocity"):
            check_length_matches(name, p[name], self.joint_names, "joint")
        self.plant.check_run(p["duration"])
        self.q, self.qd = self.plant.initial_state(np.array(p["initial_position"]),
                                                   np.array(p["initial_velocity"]))
        self.dt_ns = int(round(p["step_size"] * 1e9))
        self.last_step = int(round(p["duration"] / p["step_size"]))
        self.params = p
        self.step = 0
        self.applied_torque = np.zeros(len(self.joint_names))
        self.torque_by_step: dict[int, np.ndarray] = {}
        self.extra_by_step: dict[int, np.ndarray] = {}
        #: with ``damping_topic``: the muscles' B = −∂τ/∂q̇ per step (the step waits for it)
        self.damping_by_step: dict[int, np.ndarray] = {}
        self._damping_topic = p["damping_topic"]
        self.done = False
        self.error: str | None = None
        self.started = False
        self._progress_steps = max(1, int(round(p["progress_every"] / p["step_size"]))) \
            if p["progress_every"] > 0 else 0

        qos = lockstep_qos()
        self.clock_pub = self.create_publisher(Clock, topics.CLOCK, qos)
        self.state_pub = self.create_publisher(JointState, topics.JOINT_STATES, qos)
        self.progress_pub = self.create_publisher(Float64MultiArray, topics.PLANT_PROGRESS, qos)
        # one message per publisher, refilled every step (the joint names are set once)
        self.state_msg = JointStateMessage(self.joint_names)
        self.clock_msg = Clock()
        participants = [Participant.parse(s) for s in p["lockstep_participants"] if s]
        if p["mode"] == "free_running":
            participants = []
        self.barrier = LockstepBarrier(participants, 0, self.dt_ns)
        self._torque_topic = p["torque_topic"]
        self._extra_topic = p["extra_torque_topic"]
        # Extra per-step outputs the plant model declares, stamped k, published once the
        # torque of step k is known.
        self.outputs = OutputPublishers(self, getattr(self.plant, "outputs", ()), qos,
                                        self.joint_names)
        self._outputs_sent = -1
        subscribed = {q.topic for q in participants} | {self._torque_topic}
        if self._extra_topic:
            subscribed.add(self._extra_topic)
        for topic in sorted(subscribed):
            self._subscribe(topic, qos)
        if self._damping_topic:
            self.create_subscription(Float64MultiArray, self._damping_topic, self._on_damping,
                                     qos)
        self._last_progress_wall = time.monotonic()
        self._start_wall = time.monotonic()
        self._watchdog = self.create_timer(0.05, self._check)
        self._stepper = None
        self._first_step_wall = time.monotonic()
        if p["mode"] == "free_running":
            period = p["step_size"] / p["real_time_factor"]
            self._stepper = self.create_timer(period, self._free_running_step)
        # paced lock-step: the wall-clock schedule, and the one-shot timer the plant sleeps on
        # while the graph is ahead of it (armed per wait; no busy wait)
        self.pacer: Pacer | None = None
        self._held = False  # step computed, its publication waiting for its wall time
        if p["pace"] > 0:
            if p["mode"] != "lockstep":
                raise ParameterError(f"parameter 'pace' = {p['pace']} applies to mode lockstep "
                                     "(free_running steps at real_time_factor)")
            self.pacer = Pacer(p["pace"], p["step_size"], self.last_step, p["pace_warn_lag"])
            self._pace_timer = self.create_timer(1.0, self._on_pace_timer, autostart=False)

    # -- wiring ---------------------------------------------------------------------------
    def _subscribe(self, topic: str, qos) -> None:
        msg_type = JointState if topics.ALL_TOPICS.get(topic) == topics.JOINT_STATE_TYPE \
            else Float64MultiArray
        if topic not in (self._torque_topic, self._extra_topic):
            # a participant the plant only counts (the CNS command, the lagged sinks, the
            # recorder's progress): its step from the CDR bytes, never deserialized
            stamp_of = cdr_time_ns if msg_type is JointState else cdr_array_stamp_ns

            def counted(data: bytes, topic=topic):
                self.barrier.record(topic, stamp_of(data))
                self._advance()

            self.create_subscription(msg_type, topic, counted, qos, raw=True)
            return

        def callback(msg, topic=topic):
            if msg_type is JointState:
                sample = from_joint_state(msg, topic)
                stamp = sample.stamp_ns
                if topic in (self._torque_topic, self._extra_topic):
                    if sample.names != self.joint_names:
                        self.error = (f"{topic}: joint names {list(sample.names)} do not match "
                                      f"the plant's {list(self.joint_names)}")
                        return
                    by_step = self.torque_by_step if topic == self._torque_topic \
                        else self.extra_by_step
                    by_step[stamp // self.dt_ns] = sample.effort
            else:
                stamp = from_message(msg, topic).stamp_ns
            if topic in self.barrier.topics:
                self.barrier.record(topic, stamp)
                self._advance()

        self.create_subscription(msg_type, topic, callback, qos)

    def _on_damping(self, msg: Float64MultiArray) -> None:
        if self.params["mode"] == "free_running":
            return          # free running holds the latest torque explicitly (no pairing by step)
        table = from_message(msg, self._damping_topic)
        if table.entities != self.joint_names or table.fields != self.joint_names:
            self.error = (f"{self._damping_topic}: joints {list(table.entities)} x "
                          f"{list(table.fields)} are not the plant's {list(self.joint_names)}")
            return
        self.damping_by_step[table.stamp_ns // self.dt_ns] = table.values
        self._advance()

    # -- stepping -------------------------------------------------------------------------
    def _publish_state(self) -> None:
        stamp_ns = self.step * self.dt_ns
        effort = self.plant.joint_effort(stamp_ns * 1e-9, self.q, self.qd, self.applied_torque)
        self.state_pub.publish(self.state_msg.fill(stamp_ns, self.q, self.qd, effort))
        self._last_progress_wall = time.monotonic()
        if self.pacer is not None and self.pacer.published(self.step, self._last_progress_wall):
            lag = self.pacer.lags[self.step]
            self.get_logger().warning(
                f"cannot keep pace {self.pacer.pace:g}: t = {stamp_ns * 1e-9:.3f} s published "
                f"{lag * 1e3:.1f} ms late (warning threshold {self.pacer.warn_lag * 1e3:.0f} ms)")
        # /clock after the state: no node of the lock-step loop reads it (they take the sim
        # time from their inputs' stamps), so it stays off the step's critical path
        set_time(self.clock_msg.clock, stamp_ns)
        self.clock_pub.publish(self.clock_msg)
        if self._progress_steps and self.step % self._progress_steps == 0:
            self._report_progress()

    def _report_progress(self, wall: float | None = None) -> None:
        """Progress on /plant/progress and the ROS logger (sim time, share of the run)."""
        wall = time.monotonic() - self._first_step_wall if wall is None else wall
        stamp_ns = self.step * self.dt_ns
        self.progress_pub.publish(to_message(stamp_ns, ["arm_dynamics"],
                                             ("step", "last_step", "wall_s"),
                                             [[self.step, self.last_step, wall]]))
        eta = (f", ETA {wall * (self.last_step - self.step) / self.step:.0f} s"
               if 0 < self.step < self.last_step else "")
        self.get_logger().info(f"t = {stamp_ns * 1e-9:.3f} s "
                               f"({100.0 * self.step / self.last_step:.0f} %, "
                               f"{wall:.1f} s wall{eta})")

    def _publish_outputs(self, torque: np.ndarray) -> None:
        """The model's extra outputs for the state and torque of the current step."""
        if not self.outputs.outputs or self._outputs_sent >= self.step:
            return
        self.outputs.publish(self.step * self.dt_ns,
                             self.plant.output_values(self.q, self.qd, torque))
        self._outputs_sent = self.step

    def _integrate(self, torque: np.ndarray, damping: np.ndarray | None = None) -> None:
        self._publish_outputs(np.asarray(torque, dtype=np.float64))
        self.applied_torque = np.asarray(torque, dtype=np.float64)
        extra = {} if damping is None else {"damping": damping}
        self.q, self.qd = self.plant.step(self.q, self.qd, self.applied_torque,
                                          self.dt_ns * 1e-9, self.step * self.dt_ns * 1e-9,
                                          **extra)
        if not (np.all(np.isfinite(self.q)) and np.all(np.isfinite(self.qd))):
            self.error = f"state became non-finite at step {self.step + 1}: q={self.q}, qd={self.qd}"
        self.step += 1

    def _advance(self) -> None:
        while self.started and not self.done and not self.error and not self._held:
            final = self.step == self.last_step
            if final and self.step in self.torque_by_step:
                self._publish_outputs(self.torque_by_step[self.step])  # the last step's outputs
            if self.barrier.lagging(self.step, final=final):
                return
            if final:
                self.done = True
                wall = time.monotonic() - self._first_step_wall
                self._report_progress(wall)
                self.get_logger().info(
                    f"{COMPLETE_MARK} {self.last_step + 1} steps in {wall:.2f} s wall "
                    f"({self.last_step / wall:.0f} steps/s, real-time factor "
                    f"{self.last_step * self.dt_ns * 1e-9 / wall:.2f})")
                self._report_pace()
                return
            if self._extra_topic and self.step not in self.extra_by_step:
                return
            damping = None
            if self._damping_topic:
                if self.step not in self.damping_by_step or self.step not in self.torque_by_step:
                    return
                damping = self.damping_by_step.pop(self.step)
            torque = self.torque_by_step.pop(self.step, None)
            if torque is None:
                if self._torque_topic in self.barrier.topics:
                    return
                torque = np.zeros(len(self.joint_names))
            if self._extra_topic:
                torque = np.asarray(torque, dtype=np.float64) + self.extra_by_step.pop(self.step)
            self._integrate(torque, damping)
            if self._hold_until_due():
                return
            self._publish_state()

    # -- pacing (pace > 0) ----------------------------------------------------------------
    def _hold_until_due(self) -> bool:
        """Paced: if the step just computed is not due yet, hold it and arm the one-shot
        timer for its wall time (True: held; :meth:`_on_pace_timer` publishes it)."""
        if self.pacer is None:
            return False
        wait = self.pacer.wait_s(self.step, time.monotonic())
        if wait <= 0.0:
            return False
        self._held = True
        self._pace_timer.timer_period_ns = max(1, int(wait * 1e9))
        self._pace_timer.reset()
        return True

    def _on_pace_timer(self) -> None:
        self._pace_timer.cancel()
        if not self._held or self.done or self.error:
            return
        self._held = False
        if self._hold_until_due():   # woken early (timer rounding): sleep the rest
            return
        self._publish_state()
        self._advance()

    def _report_pace(self) -> None:
        """Paced: write the lag report to ``pace_report`` (JSON; nmloop prints it), or log
        it when there is no such file (a plant started by hand)."""
        if self.pacer is None:
            return
        report = self.pacer.report()
        if not self.params["pace_report"]:
            for line in report_lines(report):
                self.get_logger().info(line)
            return
        path = Path(self.params["pace_report"])
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(report, indent=2))

    def _free_running_step(self) -> None:
        if not self.started or self.done:
            return
        if self.step == self.last_step:
            self.done = True
            return
        latest = max(self.torque_by_step, default=None)  # newest torque received, else hold
        torque = self.torque_by_step[latest] if latest is not None else self.applied_torque
        self.torque_by_step.clear()
        self._integrate(torque)
        self._publish_state()

    def _another_plant(self) -> bool:
        """Before step 0: a second publisher of /joint_states or /clock is another graph's
        plant on this ROS domain; the run refuses to start (``error``)."""
        for topic in (topics.JOINT_STATES, topics.CLOCK):
            if self.count_publishers(topic) > 1:
                others = self._run_check.describe_publishers(topic)
                self.error = (f"another graph is on ROS domain {self.context.get_domain_id()}: "
                              f"{topic} has {self.count_publishers(topic)} publishers "
                              f"({others}); not starting")
                return True
        return False

    def _graph_ready(self) -> bool:
        if self.state_pub.get_subscription_count() < self.params["expected_subscribers"]:
            return False
        return all(self.count_publishers(t) > 0 for t in self.barrier.topics)

    def _check(self) -> None:
        now = time.monotonic()
        if not self.started:
            if self._another_plant():
                return
            if self._graph_ready():
                self.started = True
                self._first_step_wall = time.monotonic()
                self.get_logger().info(f"graph ready: stepping from t = 0 ({STARTED_MARK})")
                self._publish_state()
                self._advance()
            elif now - self._start_wall > self.params["startup_timeout"]:
                missing = [f"{p.node} ({p.topic})" for p in self.barrier.participants
                           if self.count_publishers(p.topic) == 0]
                self.error = (f"graph not ready after {self.params['startup_timeout']} s: "
                              f"{self.state_pub.get_subscription_count()} of "
                              f"{self.params['expected_subscribers']} /joint_states subscribers; "
                              f"no publisher yet from: {', '.join(missing) or 'none'}")
            return
        if self.done or self.params["mode"] == "free_running" or self._held:
            return      # (held: the plant itself is waiting for the step's wall time)
        final = self.step == self.last_step
        blocking = self.barrier.lagging(self.step, final=final)
        unanswered = [p for p in self.barrier.participants if self.barrier.latest_step(p.topic) < 0]
        if unanswered and all(self.barrier.latest_step(p.topic) < 0 for p in blocking):
            # Start-up: a participant that has not answered any step yet may still be
            # importing or matching its subscriptions on a busy machine; it gets the
            # start-up budget, counted from the plant's start, not the lock-step timeout —
            # unless a participant that has answered is what holds this step back (a lagged
            # sink such as the recorder not heard from yet must not hide a hung CNS).
            if now - self._start_wall > self.params["startup_timeout"]:
                names = ", ".join(f"{p.node} (no {p.topic} yet)" for p in unanswered)
                self.error = (f"graph did not answer its first step within "
                              f"{self.params['startup_timeout']} s of start-up: {names}")
            return
        if now - self._last_progress_wall > self.params["lockstep_timeout"]:
            silent = blocking
            names = ", ".join(f"{p.node} (no {p.topic} for step {self.step - (0 if final else p.max_lag_steps)}, "
                              f"last {self.barrier.latest_step(p.topic)})" for p in silent)
            self.error = (f"lock-step timeout at t = {self.step * self.dt_ns * 1e-9:.3f} s: "
                          f"no answer within {self.params['lockstep_timeout']} s from {names}")


def main(args=None) -> None:
    sys.exit(run(PlantNode, "arm_dynamics", args))


if __name__ == "__main__":
    main()
