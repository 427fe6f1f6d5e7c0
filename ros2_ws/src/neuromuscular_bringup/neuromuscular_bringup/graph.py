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

from neuromuscular_common import topics
from neuromuscular_common.lockstep import COMPLETE_MARK as PLANT_COMPLETE_MARK
from neuromuscular_common.lockstep import STARTED_MARK as PLANT_STARTED_MARK
from neuromuscular_common.errors import EXIT_BAD_INPUT, BadInput, RuntimeFailure

from .environment import (clean_shared_memory, end_with_parent, executable,
                          ros_environment, stop_process_groups)
from .isolation import DomainLease, RunInfo, reserve_domain
from .scenarios import (CNS, PLANT, Scenario, lockstep_participants, write_parameter_file,
                        write_parameter_files)

#: what the recorder prints once it has closed the bag
RECORDER_CLOSED_MARK = "[bag_recorder] wrote "
#: after the plant's "run complete": wall seconds for it to exit, and for the recorder to
#: write its last step and exit (its flush budget is 1 s; these bound a hang, not the work:
#: 15 s was once exceeded by a recorder that had closed its bag, on a CI machine busy with two
#: test workers)
EXIT_TIMEOUT_S = 60.0


class GraphError(RuntimeFailure):
    """The graph could not complete the run; the message names the process and the cause."""


class GraphInputError(GraphError, BadInput):
    """A node of the graph refused its input (it exited with code 2: a parameter or bag)."""


#: How a node's runtime prints the error it exits with (``neuromuscular_common.node_runtime``).
_ERROR_MARKS = ("error: ", "parameter error: ", "bad input: ")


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
    lease: DomainLease | None = None
    run_info: RunInfo | None = None
    reference_bag: Path | None = None
    record: bool = True
    lockstep_timeout: float = 10.0
    startup_timeout: float = 60.0
    stop_timeout: float = 3.0
    on_progress: Callable[[str], None] | None = None
    exit_timeout: float = EXIT_TIMEOUT_S
    processes: list[Process] = field(default_factory=list)
    _own_lease: bool = False
    _plant_log_offset: int = 0
    _plant_started: bool = False
    _plant_completed_at: float | None = None
    _plant_spawned_at: float = 0.0

    @property
    def start_bound_s(self) -> float:
        """Wall seconds from the plant's spawn to its step 0 before nmloop names it: twice the
        plant's own start-up budget (it has its imports and its body to build before its
        timers start) + 10 s."""
        return 2.0 * self.startup_timeout + 10.0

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
                                     preexec_fn=end_with_parent(os.getpid()))
        proc = Process(name, popen, log)
        self.processes.append(proc)
        return proc

    def _write_params(self, node: str, values: dict) -> Path:
        values = {**values, "run_id": self.run_info.run_id}
        return write_parameter_file(self.out_dir / "params" / f"{node}.yaml", node, values)

    def _reserve(self) -> None:
        """The run's domain (:func:`~.isolation.reserve_domain`, unless a lease was given)
        and its record; ``out_dir/run.json`` holds the record."""
        if self.lease is None:
            self.lease = reserve_domain(self.domain_id)
            self._own_lease = True
        self.domain_id = self.lease.domain_id
        info = self.run_info or RunInfo.for_scenario(self.scenario, self.out_dir)
        self.run_info = info.with_domain(self.domain_id)
        self.lease.publish(self.run_info)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        (self.out_dir / "run.json").write_text(json.dumps(json.loads(self.run_info.to_json()),
                                                          indent=2) + "\n")

    def start(self) -> None:
        s = self.scenario
        self._reserve()
        run_id = self.run_info.run_id
        if self.on_progress is not None:
            how = "given" if self.lease.explicit else "its own"
            self.on_progress(f"run {run_id} on ROS domain {self.domain_id} ({how}; "
                             f"nodes started with run_id={run_id})")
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
        params = write_parameter_files(s, self.out_dir / "params", plant_extra,
                                       {"run_id": run_id})
        if self.record:
            recorder = self._write_params("bag_recorder", {
                "output": str(self.bag_path), "storage": self.storage,
                "topics": [f"{t}|{m}" for t, m in sorted(s.recorded_topics.items())],
                "until_s": s.duration, "progress_every": 50,
                "run_info": self.run_info.to_json()})
            self._spawn("bag_recorder", "neuromuscular_bringup", "bag_recorder", recorder, env)
        if s.input_bag is not None:   # a marker bag, played ahead of the loop (replay.py)
            # imported here: it brings scipy (≈ 2.5 s), which no other command of nmloop's
            # start-up needs
            from cns_controller.lookahead_reference import DEFAULT_LOOKAHEAD_S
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
        self._plant_spawned_at = time.monotonic()
        (self.out_dir / "processes.json").write_text(json.dumps(
            {p.name: p.popen.pid for p in self.processes}, indent=2))

    # -- supervise ------------------------------------------------------------------------
    def _plant(self) -> Process:
        return next(p for p in self.processes if p.name == PLANT)

    def _read_plant_log(self) -> None:
        """The plant's new log lines: its progress (to ``on_progress``), and the marks of its
        step 0 and of its last step."""
        try:
            with open(self._plant().log, "rb") as f:
                f.seek(self._plant_log_offset)
                chunk = f.read()
        except OSError:
            return
        end = chunk.rfind(b"\n") + 1       # whole lines only
        self._plant_log_offset += end
        for line in chunk[:end].decode(errors="replace").splitlines():
            if f"[{PLANT}]" not in line:
                continue
            if PLANT_STARTED_MARK in line:
                self._plant_started = True
            if PLANT_COMPLETE_MARK in line and self._plant_completed_at is None:
                self._plant_completed_at = time.monotonic()
            if self.on_progress is not None and line.startswith(("[INFO]", "[WARN]")):
                self.on_progress(line.split("]: ", 1)[-1])

    def wait(self) -> None:
        """Supervise until done; raise :class:`GraphError` naming the culprit otherwise.

        Every wait is bounded: the plant's step 0 (:attr:`start_bound_s` after its spawn),
        its exit after its last step and the recorder's last step and exit
        (``exit_timeout`` each); mid-run the plant names a silent node itself."""
        plant = self._plant()
        recorder = next((p for p in self.processes if p.name == "bag_recorder"), None)
        plant_done_at = None
        while True:
            time.sleep(0.05)
            self._read_plant_log()
            for proc in self.processes:
                code = proc.popen.poll()
                if code is None or proc is plant:
                    continue
                if code == 0 and proc.name in ("bag_player", "bag_recorder"):
                    continue  # both end by themselves once they have the last step (end_s/until_s)
                error = GraphInputError if code == EXIT_BAD_INPUT else GraphError
                try:
                    reported = reported_error(proc.name, proc.log.read_text(errors="replace"))
                except OSError:
                    reported = None
                if reported:
                    raise error(f"{proc.name} (pid {proc.popen.pid}) {describe_exit(code)} "
                                f"before the run completed: {reported} (node logs in "
                                f"{proc.log.parent})")
                raise error(f"{proc.name} (pid {proc.popen.pid}) {describe_exit(code)} "
                            f"before the run completed; its log ({proc.log}):\n{proc.tail()}")
            code = plant.popen.poll()
            if code is not None and code != 0:
                raise self._plant_error(plant, code)
            now = time.monotonic()
            if code is None and not self._plant_started \
                    and now - self._plant_spawned_at > self.start_bound_s:
                raise GraphError(
                    f"{plant.name} (pid {plant.popen.pid}) did not start the run within "
                    f"{self.start_bound_s:.0f} s (no step 0; it hangs before its lock-step "
                    f"timers start, so it cannot name anyone itself); it was stopped; its log "
                    f"({plant.log}):\n{plant.tail()}")
            if code is None and self._plant_completed_at is not None \
                    and now - self._plant_completed_at > self.exit_timeout:
                raise GraphError(
                    f"{plant.name} (pid {plant.popen.pid}) logged 'run complete' but did not "
                    f"exit within {self.exit_timeout:g} s; it was stopped (SIGTERM, then "
                    f"SIGKILL); its log ({plant.log}):\n{plant.tail()}")
            if code == 0 and plant_done_at is None:
                plant_done_at = now
            if plant_done_at is not None:
                if recorder is None or recorder.popen.poll() == 0:
                    return
                if now - plant_done_at > self.exit_timeout:
                    raise self._recorder_hang(recorder)

    def _recorder_hang(self, recorder: Process) -> GraphError:
        """The recorder did not exit within ``exit_timeout`` of the plant's exit: it had
        closed the bag (its last line says so) and hangs on its way out, or it still waits
        for the last step of a topic."""
        try:
            text = recorder.log.read_text(errors="replace")
        except OSError:
            text = ""
        closed = next((line for line in text.splitlines()
                       if line.startswith(RECORDER_CLOSED_MARK)), None)
        if closed:
            return GraphError(f"bag_recorder (pid {recorder.popen.pid}) closed the bag but did "
                              f"not exit within {self.exit_timeout:g} s of the plant's exit; "
                              f"it was stopped (SIGINT, then SIGKILL); the bag is complete: "
                              f"{closed[len('[bag_recorder] '):]}")
        return GraphError(f"the run completed but bag_recorder (pid {recorder.popen.pid}) did "
                          f"not receive the last step of every topic within "
                          f"{self.exit_timeout:g} s; its log:\n{recorder.tail()}")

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
        if self._own_lease and self.lease is not None:
            self.lease.release()

    def run(self) -> None:
        """start + wait + stop; the graph is always stopped, also on errors and Ctrl-C."""
        try:
            self.start()
            self.wait()
        finally:
            self.stop()
