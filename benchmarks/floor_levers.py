#!/usr/bin/env python3
"""Issue 9's levers on the lock-step graph, each measured on its own, on the graph and on its
floor (neuromuscular_bringup/floor_graph.py: the same message pattern with no model work).

    source .venv/bin/activate && source ros2_ws/install/setup.bash
    python benchmarks/floor_levers.py [--scenario forearm] [--case 1] [--repeats 3]
                                      [--variants base,single,...] [--out FILE.json]

Every variant is run ``--repeats`` times, the variants interleaved (base, v1, v2, ..., base,
v1, ...) so slow drift in the machine's load hits them alike. Each run is measured over its
steady state, from the plant's progress report at 12.5 % of the run to the one at 87.5 %
(start-up and shutdown excluded): steps/s from the plant's own step count and wall clock, and
the CPU time per step of every process (/proc/PID/stat, user + system), which a loaded machine
disturbs far less than the wall clock. Medians are reported with the load average before
each run. Variants (each changes one thing against ``base``):

* ``base``: the graph and the floor as they are, recorded;
* ``single``: every node with ``NMLOOP_EXECUTOR=single`` (SingleThreadedExecutor) instead of
  the events executor;
* ``torque_only``: the plant waits only for the loop-closing torque (and the recorder's sparse
  progress): it no longer subscribes to the CNS command and to the lagged sinks' outputs
  (afferent rates, spinal activity), i.e. three fewer deliveries per step into the process on
  the critical path;
* ``no_clock_reference`` (floor only): /clock and /reference/joint_states not published (two
  messages per step that only the recorder reads);
* ``unrecorded``: no recorder.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
import threading
import time
from dataclasses import replace
from pathlib import Path

from neuromuscular_bringup.benchmark import _machine
from neuromuscular_bringup.floor_graph import floor_scenario
from neuromuscular_bringup.graph import GraphRun
from neuromuscular_bringup.progress import PlantProgress
from neuromuscular_bringup.scenarios import ROLES, load_scenario
from neuromuscular_common import topics

VARIANTS = ("base", "single", "torque_only", "no_clock_reference", "unrecorded")
FLOOR_ONLY = {"no_clock_reference"}


def _torque_only(s):
    """The plant waits for the loop-closing torque only (the muscles' participant)."""
    keep = ROLES["muscles"].node if s.has("muscles") else None
    s.nodes = [n if n.node == keep else replace(n, lockstep_topic=None) for n in s.nodes]
    return s


def _without(s, dropped: tuple[str, ...]):
    """A floor scenario whose nodes do not publish (and whose recorder does not record)
    ``dropped``."""
    for node, values in s.parameters.items():
        spec = json.loads(values["floor"])
        for t in dropped:
            spec["messages"].pop(t, None)
        if "rules" in spec:
            for r in spec["rules"]:
                r["outputs"] = [t for t in r["outputs"] if t not in dropped]
        values["floor"] = json.dumps(spec)
    s.recorded_topics = {t: m for t, m in s.recorded_topics.items() if t not in dropped}
    return s


def _proc_cpu_s(pid: int) -> float:
    """User + system CPU seconds of process ``pid`` so far (/proc/PID/stat), NaN if gone."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return float("nan")
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run_once(scenario: str, case: str, duration: float, floor: bool, variant: str,
             domain: int, window: tuple[float, float]) -> dict:
    """One run; steps/s and CPU per step of every process over the steady-state window
    (the plant's progress reports nearest after ``window`` = (start, end) fractions of the
    run), so start-up (imports, discovery) and the shutdown are not counted."""
    s = load_scenario(scenario, case, [f"arm_dynamics.duration={duration}"])
    record = variant != "unrecorded"
    if variant == "torque_only":
        s = _torque_only(s)
    if floor:
        s = floor_scenario(s)
    if variant == "no_clock_reference":
        s = _without(s, (topics.CLOCK, topics.REFERENCE_JOINT_STATES))
    saved = os.environ.get("NMLOOP_EXECUTOR")
    if variant == "single":
        os.environ["NMLOOP_EXECUTOR"] = "single"
    out = Path(tempfile.mkdtemp(prefix="nmloop-levers-"))
    load0 = os.getloadavg()[0]
    progress = PlantProgress(domain)
    graph = GraphRun(s, out, domain_id=domain, record=record)
    failure: list[BaseException] = []
    marks: list[tuple[int, float, dict[str, float]]] = []
    last = int(round(duration / s.step_size))
    targets = [int(f * last) for f in window]
    try:
        graph.start()

        def supervise() -> None:
            try:
                graph.wait()
            except BaseException as exc:  # noqa: BLE001 - re-raised below
                failure.append(exc)

        waiter = threading.Thread(target=supervise, daemon=True)
        waiter.start()
        while waiter.is_alive() and len(marks) < len(targets):
            latest = progress.latest
            if latest is not None and latest[0] >= targets[len(marks)]:
                marks.append((latest[0], latest[1],
                              {p.name: _proc_cpu_s(p.popen.pid) for p in graph.processes}))
            time.sleep(0.002)
        waiter.join()
        if failure:
            raise failure[0]
    finally:
        graph.stop()
        progress.close()
        shutil.rmtree(out, ignore_errors=True)
        if saved is None:
            os.environ.pop("NMLOOP_EXECUTOR", None)
        else:
            os.environ["NMLOOP_EXECUTOR"] = saved
    if len(marks) < 2:
        raise RuntimeError(f"the plant's progress never reached steps {targets}")
    (k0, w0, c0), (k1, w1, c1) = marks
    cpu = {n: (c1[n] - c0[n]) / (k1 - k0) * 1e3 for n in c0}
    return {"steps_per_s": (k1 - k0) / (w1 - w0), "window_steps": [k0, k1],
            "load_before": load0, "load_after": os.getloadavg()[0],
            "cpu_ms_per_step": cpu, "total_cpu_ms_per_step": sum(cpu.values())}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default="forearm")
    parser.add_argument("--case", default="1")
    parser.add_argument("--duration", type=float, default=2.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--variants", default=",".join(VARIANTS))
    parser.add_argument("--domain-id", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "0")))
    parser.add_argument("--out")
    args = parser.parse_args(argv)
    variants = [v for v in args.variants.split(",") if v]
    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        parser.error(f"--variants: unknown {unknown}; known: {list(VARIANTS)}")
    runs: dict[str, list[dict]] = {}
    for _ in range(args.repeats):
        for v in variants:
            for floor in (False, True):
                if v in FLOOR_ONLY and not floor:
                    continue
                key = f"{'floor' if floor else 'graph'}:{v}"
                r = run_once(args.scenario, args.case, args.duration, floor, v, args.domain_id,
                             (0.125, 0.875))
                runs.setdefault(key, []).append(r)
                print(f"{key:<28} {r['steps_per_s']:7.1f} steps/s  "
                      f"{r['total_cpu_ms_per_step']:5.2f} CPU-ms/step  load {r['load_before']:.1f}"
                      f"->{r['load_after']:.1f}", file=sys.stderr, flush=True)
    table = {k: {"median_steps_per_s": statistics.median(r["steps_per_s"] for r in rs),
                 "steps_per_s": [round(r["steps_per_s"], 1) for r in rs],
                 "median_cpu_ms_per_step": statistics.median(r["total_cpu_ms_per_step"]
                                                             for r in rs),
                 "cpu_ms_per_step": [r["cpu_ms_per_step"] for r in rs],
                 "load": [round(r["load_before"], 1) for r in rs]} for k, rs in runs.items()}
    result = {"machine": _machine(), "scenario": f"{args.scenario} case {args.case}",
              "duration_s": args.duration, "repeats": args.repeats, "variants": table}
    text = json.dumps(result, indent=2)
    print(text)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
