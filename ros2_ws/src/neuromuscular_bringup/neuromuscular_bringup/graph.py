"""Running a scenario as a graph of OS processes, one per node, the ROS way.

:class:`GraphRun` starts the recorder, the bag player (when a reference bag drives the run),
(or of a marker bag, for a replay scenario) the nodes and last the plant; it supervises them until the plant has completed the run and
the recorder has written its last step, then stops everything. A process that dies, a plant
that reports a silent node, or Ctrl-C stops the whole graph within seconds: the recorder is
asked to close the bag first (SIGINT), so the partial bag stays readable, and the error names
the process. Every process gets loopback-only DDS discovery and the run's ROS_DOMAIN_ID.

Hangs are named too, by the plant (it is the clock): a node that never becomes ready (never
publishes its lock-step topic or subscribes to /joint_states) within ``startup_timeout`` wall
seconds of the plant's start, and a node whose output stops advancing for ``lockstep_timeout``
wall seconds mid-run (a step takes milliseconds; the default 10 s is thousands of steps). The
plant then exits with its error, which :meth:`GraphRun.wait` raises as the run's error.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from cns_controller.lookahead_reference import DEFAULT_LOOKAHEAD_S
from neuromuscular_common import topics
from neuromuscular_common.errors import EXIT_BAD_INPUT, BadInput, RuntimeFailure

from .environment import (clean_shared_memory, executable, ros_environment,
                          stop_process_groups)
from .scenarios import (CNS, PLANT, Scenario, lockstep_participants, write_parameter_file,
                        write_parameter_files)


class GraphError(RuntimeFailure):
    """The graph could not complete the run; the message names the process and the cause."""


class GraphInputError(GraphError, BadInput):
    """A node of the graph refused its input (it exited with code 2: a parameter or bag)."""


#: How a node's runtime prints the error it exits with (``neuromuscular_common.node_runtime``).
_ERROR_MARKS = ("error: ", "parameter error: ", "bad input: ")


def _end_with_parent(parent_pid: int) -> Callable[[], None] | None:
    """A ``preexec_fn`` that makes a node receive SIGTERM when nmloop dies, however it dies
    (``kill -9`` included: Linux's PR_SET_PDEATHSIG), so no node outlives its graph (each runs
    in its own session, so a signal to nmloop's group does not reach it). None off Linux."""
    if not sys.platform.startswith("linux"):
        return None

    def set_parent_death_signal() -> None:
        import ctypes

        pr_set_pdeathsig = 1
        ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, signal.SIGTERM, 0, 0, 0)
        if os.getppid() != parent_pid:  # nmloop already gone before the call took effect
            os._exit(1)

    return set_parent_death_signal


def reported_error(name: str, log_text: str) -> str | None:
    """The last error line a node printed as ``[name] error: ...`` (or parameter error /
    bad input), without the prefix; None if it printed none."""
    found = None
    for line in log_text.splitlines():
        for mark in _ERROR_MARKS:
            prefix = f"[{name}] {mark}"
            if line.startswith(prefix):
                found = line[len(prefix):].strip()
    return found


@dataclass
class Process:
    name: str
    popen: subprocess.Popen
    log: Path

    def tail(self, lines: int = 12) -> str:
        try:
            text = self.log.read_text(errors="replace").rstrip().splitlines()
        except OSError:
            return ""
        return "\n".join("    " + line for line in text[-lines:]) or "    (empty)"


def describe_exit(code: int) -> str:
    if code < 0:
        try:
            return f"was killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"was killed by signal {-code}"
    return f"exited with code {code}"


@dataclass
class GraphRun:
    """One run of ``scenario`` writing into ``out_dir`` (bag/, params/, logs/).

    Args:
        reference_bag: a bag whose /reference/joint_states drives the CNS (bag replay).
        record: record every graph topic into ``out_dir/bag``.
        on_progress: called with each line the plant logs (its ROS logger: progress,
            lock-step status, and a paced run's lag warning and report).
    """

    scenario: Scenario
    out_dir: Path
    storage: str = "mcap"
    domain_id: int | None = None
    reference_bag: Path | None = None
    record: bool = True
    lockstep_timeout: float = 10.0
    startup_timeout: float = 60.0
    stop_timeout: float = 3.0
    on_progress: Callable[[str], None] | None = None
    processes: list[Process] = field(default_factory=list)

    @property
    def bag_path(self) -> Path:
        return self.out_dir / "bag"

    @property
    def pace_report_path(self) -> Path:
        """Where a paced plant (``arm_dynamics.pace`` > 0) writes its lag report."""
        return self.out_dir / "pace.json"

    # -- start ----------------------------------------------------------------------------
    def _spawn(self, name: str, package: str, exe: str, params_file: Path, env: dict) -> Process:
        log = self.out_dir / "logs" / f"{name}.log"
        log.parent.mkdir(parents=True, exist_ok=True)
        cmd = [str(executable(package, exe)), "--ros-args", "--params-file", str(params_file)]
        with open(log, "wb") as out:
            popen = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env=env,
                                     stdin=subprocess.DEVNULL, start_new_session=True,
                                     preexec_fn=_end_with_parent(os.getpid()))
        proc = Process(name, popen, log)
        self.processes.append(proc)
        return proc

    def _write_params(self, node: str, values: dict) -> Path:
        return write_parameter_file(self.out_dir / "params" / f"{node}.yaml", node, values)

    def start(self) -> None:
        s = self.scenario
        env = ros_environment(self.domain_id)
        extra = []
        if self.reference_bag is not None:
            s.parameters[CNS]["reference_source"] = "topic"
            extra.append(f"bag_player:{topics.REFERENCE_JOINT_STATES}:0")
        plant_extra = {
            "lockstep_participants": lockstep_participants(s, self.record, extra),
            "expected_subscribers": sum(n.reads_joint_states for n in s.nodes)
                                    + (1 if self.record else 0),
            "lockstep_timeout": self.lockstep_timeout,
            "startup_timeout": self.startup_timeout,
            "pace_report": str(self.pace_report_path),
        }
        params = write_parameter_files(s, self.out_dir / "params", plant_extra)
        if self.record:
            recorder = self._write_params("bag_recorder", {
                "output": str(self.bag_path), "storage": self.storage,
                "topics": [f"{t}|{m}" for t, m in sorted(s.recorded_topics.items())],
                "until_s": s.duration, "progress_every": 50})
            self._spawn("bag_recorder", "neuromuscular_bringup", "bag_recorder", recorder, env)
        if s.input_bag is not None:   # a marker bag, played ahead of the loop (replay.py)
            lookahead = s.parameters[CNS].get("lookahead_s", DEFAULT_LOOKAHEAD_S)
            player = self._write_params("bag_player", {
                "bag": str(s.input_bag), "topics": [""], "array_topics": list(s.input_topics),
                "lookahead_s": float(lookahead), "mode": "lockstep", "end_s": s.duration})
            self._spawn("bag_player", "neuromuscular_bringup", "bag_player", player, env)
        if self.reference_bag is not None:
            player = self._write_params("bag_player", {
                "bag": str(self.reference_bag), "topics": [topics.REFERENCE_JOINT_STATES],
                "mode": "lockstep", "end_s": s.duration})
            self._spawn("bag_player", "neuromuscular_bringup", "bag_player", player, env)
        plant, others = s.nodes[0], s.nodes[1:]
        for spec in others:
            self._spawn(spec.node, spec.package, spec.executable, params[spec.node], env)
        self._spawn(plant.node, plant.package, plant.executable, params[plant.node], env)
        (self.out_dir / "processes.json").write_text(json.dumps(
            {p.name: p.popen.pid for p in self.processes}, indent=2))

    # -- supervise ------------------------------------------------------------------------
    def _plant(self) -> Process:
        return next(p for p in self.processes if p.name == PLANT)

    def _relay_progress(self, seen: int) -> int:
        if self.on_progress is None:
            return seen
        try:
            lines = self._plant().log.read_text(errors="replace").splitlines()
        except OSError:
            return seen
        for line in lines[seen:]:
            if line.startswith(("[INFO]", "[WARN]")) and f"[{PLANT}]" in line:
                self.on_progress(line.split("]: ", 1)[-1])
        return len(lines)

    def wait(self) -> None:
        """Supervise until done; raise :class:`GraphError` naming the culprit otherwise."""
        plant = self._plant()
        recorder = next((p for p in self.processes if p.name == "bag_recorder"), None)
        seen = 0
        plant_done_at = None
        while True:
            time.sleep(0.05)
            seen = self._relay_progress(seen)
            for proc in self.processes:
                code = proc.popen.poll()
                if code is None or proc is plant:
                    continue
                if code == 0 and proc.name in ("bag_player", "bag_recorder"):
                    continue  # both end by themselves once they have the last step (end_s/until_s)
                error = GraphInputError if code == EXIT_BAD_INPUT else GraphError
                raise error(f"{proc.name} (pid {proc.popen.pid}) {describe_exit(code)} "
                            f"before the run completed; its log ({proc.log}):\n{proc.tail()}")
            code = plant.popen.poll()
            if code is not None and code != 0:
                raise self._plant_error(plant, code)
            if code == 0 and plant_done_at is None:
                plant_done_at = time.monotonic()
            if plant_done_at is not None:
                if recorder is None or recorder.popen.poll() == 0:
                    return
                if time.monotonic() - plant_done_at > 15.0:
                    raise GraphError("the run completed but bag_recorder did not receive the "
                                     f"last step of every topic within 15 s; its log:\n"
                                     f"{recorder.tail()}")

    def _plant_error(self, plant: Process, code: int) -> GraphError:
        """The plant's exit as an error: the error it reported (a hang it named: start-up or
        lock-step timeout), else its exit and the tail of its log."""
        try:
            reported = reported_error(plant.name, plant.log.read_text(errors="replace"))
        except OSError:
            reported = None
        error = GraphInputError if code == EXIT_BAD_INPUT else GraphError
        if reported:
            return error(f"{reported} (reported by {plant.name}; node logs in "
                         f"{plant.log.parent})")
        return error(f"{plant.name} (pid {plant.popen.pid}) {describe_exit(code)}; "
                     f"its log ({plant.log}):\n{plant.tail()}")

    def stop(self) -> None:
        """Stop every process still running, all at once: the recorder with SIGINT (it closes
        the bag between two writes), the nodes with SIGTERM; SIGKILL whatever is left after
        ``stop_timeout``. The recorder does not depend on the nodes to close its bag, so
        nothing is gained by stopping them one after the other."""
        killed = stop_process_groups(
            [(p.popen, signal.SIGINT if p.name == "bag_recorder" else signal.SIGTERM)
             for p in self.processes], self.stop_timeout)
        if killed or any((p.popen.returncode or 0) < 0 for p in self.processes):
            clean_shared_memory()

    def run(self) -> None:
        """start + wait + stop; the graph is always stopped, also on errors and Ctrl-C."""
        try:
            self.start()
            self.wait()
        finally:
            self.stop()
