"""``nmloop bench SCENARIO``: lock-step throughput of the graph against two references.

1. the recorded graph of the scenario's case (default: its default case; ``--set`` overrides
   as for ``nmloop run``), and without the recorder, at the scenario's exchange step, as the
   plant measures it on /plant/progress (first to last step);
2. the same case computed in one process without DDS (``inprocess.run_inprocess``), repeated
   ``repeats`` times (median reported);
3. the floor of the scenario's graph (unless ``floor`` is off; :mod:`.floor_graph`): the same
   processes, topics, message sizes, readers, QoS, lock-step order and recorder with no
   model work, recorded and unrecorded, and ``graph_over_floor`` (recorded, unrecorded);
4. the transport floor (unless ``rings`` is off): a ring of trivial rclpy relays through 5
   processes (``relay_ring``), with the events and the single-threaded executor, and a
   2-process ring (the DDS round trip).
Wall-clock figures; they depend on the machine and its load (run it on a quiet machine).
"""
from __future__ import annotations

import contextlib
import json
import os
import platform
import shutil
import statistics
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

from .floor_graph import floor_scenario
from .graph import GraphRun
from .isolation import DomainLease, RunInfo, reserve_domain
from .inprocess import run_inprocess
from .relay_ring import run_ring
from .progress import PlantProgress
from .scenarios import PLANT, load_scenario


def _machine() -> dict:
    model = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpus": os.cpu_count(), "cpu_model": model, "python": platform.python_version(),
            "platform": platform.platform(),
            "date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")}


def graph_rate(scenario: str, duration: float, record: bool, lease: DomainLease,
               case: str | None = None, overrides: tuple[str, ...] = (),
               floor: bool = False) -> dict:
    """Steps/s of the lock-step graph as the plant measures it (first to last step); with
    ``floor``, of the scenario's floor graph (:func:`.floor_graph.floor_scenario`). The
    graph runs on the leased domain (:func:`.isolation.reserve_domain`)."""
    s = load_scenario(scenario, case, [*overrides, f"{PLANT}.duration={duration}"])
    info = RunInfo.for_scenario(s)   # the floor's messages carry a run id of the same size
    if floor:
        s = floor_scenario(s, progress_listener=True)
    out = Path(tempfile.mkdtemp(prefix="nmloop-bench-"))
    progress = PlantProgress(lease.domain_id)
    try:
        GraphRun(s, out, lease=lease, record=record, run_info=info).run()
    except BaseException:
        with contextlib.suppress(RuntimeError):   # the graph's own error is the one to see
            progress.close()
        raise
    finally:
        shutil.rmtree(out, ignore_errors=True)
    steps, wall = progress.close()[:2]
    return {"steps": steps, "wall_s": wall, "steps_per_s": steps / wall,
            "real_time_factor": steps * s.step_size / wall}


def inprocess_rate(scenario: str, duration: float, case: str | None = None,
                   overrides: tuple[str, ...] = (), repeats: int = 1) -> dict:
    """Steps/s of ``run_inprocess`` (models built, every step computed and recorded), wall
    and CPU time of each of ``repeats`` runs, the median reported."""
    s = load_scenario(scenario, case, [*overrides, f"{PLANT}.duration={duration}"])
    walls, cpus = [], []
    for _ in range(repeats):
        start, cpu = time.perf_counter(), time.process_time()
        run = run_inprocess(s)
        walls.append(time.perf_counter() - start)
        cpus.append(time.process_time() - cpu)
    steps = len(run.joints().stamps_ns) - 1
    wall = statistics.median(walls)
    return {"steps": steps, "wall_s": wall, "cpu_s": statistics.median(cpus),
            "wall_s_runs": walls, "cpu_s_runs": cpus, "steps_per_s": steps / wall,
            "real_time_factor": steps * s.step_size / wall}


def run_benchmark(scenario: str, steps_duration: float = 2.0,
                  domain_id: int | None = None, out: Path | None = None,
                  case: str | None = None, overrides: tuple[str, ...] = (),
                  rings: bool = True, repeats: int = 1, floor: bool = True,
                  in_process: bool = True) -> dict:
    with reserve_domain(domain_id) as lease:
        return _run_benchmark(scenario, steps_duration, lease, out, case, tuple(overrides),
                              rings, repeats, floor, in_process)


def _run_benchmark(scenario: str, steps_duration: float, lease: DomainLease, out: Path | None,
                   case: str | None, overrides: tuple[str, ...], rings: bool, repeats: int,
                   floor: bool, in_process: bool) -> dict:
    domain = lease.domain_id
    s = load_scenario(scenario, case, list(overrides))
    result = {"machine": _machine(), "load_average": os.getloadavg(),
              "step_size_s": s.step_size, "duration_s": steps_duration,
              "scenario": f"{s.name} case {s.case}", "overrides": list(overrides),
              "nodes": [spec.node for spec in s.nodes]}
    result["graph_recorded"] = graph_rate(scenario, steps_duration, True, lease, case, overrides)
    result["graph_unrecorded"] = graph_rate(scenario, steps_duration, False, lease, case,
                                            overrides)
    g = result["graph_recorded"]["steps_per_s"]
    result["ratios"] = {}
    if floor:
        for kind, record in (("recorded", True), ("unrecorded", False)):
            result[f"floor_{kind}"] = graph_rate(scenario, steps_duration, record, lease, case,
                                                 overrides, floor=True)
            result["ratios"][f"graph_over_floor_{kind}"] = (
                result[f"graph_{kind}"]["steps_per_s"] / result[f"floor_{kind}"]["steps_per_s"])
    if in_process:
        result["in_process"] = inprocess_rate(scenario, steps_duration, case, overrides, repeats)
        result["ratios"]["graph_over_in_process"] = g / result["in_process"]["steps_per_s"]
    if rings:
        ring_steps = 3000
        result["ring_5_events"] = run_ring(5, ring_steps, "events", domain)
        result["ring_5_single"] = run_ring(5, ring_steps, "single", domain)
        result["dds_round_trip"] = run_ring(2, ring_steps, "events", domain)
        result["ratios"]["graph_over_ring_5_events"] = g / result["ring_5_events"]["steps_per_s"]
    result["load_average_after"] = os.getloadavg()
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(result, indent=2))
    return result
