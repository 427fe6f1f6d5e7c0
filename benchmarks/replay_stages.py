#!/usr/bin/env python3
"""Issue 8's replay benchmark: the full replay of the 4.5 s task and of the real recording,
per stage, in process and as the multi-process graph.

    make bench-replay     # = the line below, into benchmarks/results/replay-stages-<date>.json
    source .venv/bin/activate && source ros2_ws/install/setup.bash
    python benchmarks/replay_stages.py [--bags macaque-reach-grasp-return pyomeca-arm]
        [--no-graph] [--no-inprocess] [--profile 25] [--profile-span 0.5] [--domain 47]
        [--set NODE.PARAM=VALUE ...] [--body BODY] [--out FILE]

Goals (issue 8): faster than real time in process; under 30 s as a graph.

In process, per bag (the scenario ``nmloop replay`` picks: mocap-replay-macaque for macaque-arm
markers, at the scenario's exchange step):

* ``load_s``: ``load_scenario`` with the bag (reading it, the initial-state IK and the static
  optimization of a(0));
* ``run_s``: ``run_inprocess`` (the models built, then every step), with ``stages_s`` the wall
  of each role's work over the run (``run_inprocess(..., timing=...)``, inprocess.STAGES: the
  IK of every frame, the CMC, the muscles, the sensors, the mapper, the plant, and recording
  every message) and ``build_s`` the rest (building the models);
* ``real_time_factor`` = simulated time / ``run_s`` (and ``/ (load_s + run_s)``).

``--profile N``: a cProfile of ``run_inprocess`` over the first ``--profile-span`` s, its N top
functions by internal time (which functions the dominant stage spends its time in).

As a graph (``scripts/nmloop replay BAG --out DIR --overwrite --no-report`` in its own
ROS domain, loopback discovery):

* ``end_to_end_s``: nmloop's wall, start-up to summary;
* ``plant_run_s``: the plant's own wall from its first to its last step (its /plant/progress,
  as ``nmloop bench`` reads it), and its real-time factor;
* ``cpu_s`` per process: utime + stime of each node process (processes.json's pids) read from
  /proc/<pid>/stat every ``POLL_S`` until it is gone (a process' last ``POLL_S`` may be missed;
  its CPU while shutting down, not while stepping), and nmloop's own process.

The JSON has the machine (/proc/cpuinfo), nproc, date, the load average before and after each
run, and the git commit. The machine is shared: read every figure with its load.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import pstats
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from replay_exchange_step import _commit, scenario_of, write_result  # noqa: E402
from replay_inprocess import acceptance_figures  # noqa: E402

from neuromuscular_bringup.benchmark import _machine  # noqa: E402
from neuromuscular_bringup.inprocess import STAGES, run_inprocess  # noqa: E402
from neuromuscular_bringup.scenarios import PLANT, load_scenario  # noqa: E402
from neuromuscular_common import topics  # noqa: E402

BAGS = ("macaque-reach-grasp-return", "pyomeca-arm")
GOAL_GRAPH_S = 30.0
POLL_S = 0.1
TICKS = os.sysconf("SC_CLK_TCK")


def in_process(bag: str, overrides: list[str], profile: int, profile_span: float,
               body: str | None = None) -> dict:
    """The in-process replay of ``bags/mocap/BAG`` (on ``body`` if given): load, run,
    per-stage walls (module doc)."""
    load = os.getloadavg()
    t0 = time.perf_counter()
    s = load_scenario(scenario_of(bag), overrides=overrides,
                      markers_bag=ROOT / "bags" / "mocap" / bag, body=body)
    load_s = time.perf_counter() - t0
    timing: dict[str, float] = {}
    t0, c0 = time.perf_counter(), time.process_time()
    r = run_inprocess(s, timing=timing)
    run_s, cpu_s = time.perf_counter() - t0, time.process_time() - c0
    steps = len(r.joints().stamps_ns) - 1
    sim = steps * s.step_size
    f = acceptance_figures(r)
    out = {"scenario": s.name, "body": s.body.name, "step_size_s": s.step_size, "steps": steps,
           "sim_s": sim,
           "load_s": load_s, "run_s": run_s, "cpu_s": cpu_s,
           "build_s": run_s - sum(timing.values()),
           "stages_s": {k: timing[k] for k in STAGES},
           "ms_per_step": 1e3 * run_s / (steps + 1),
           "real_time_factor": sim / run_s, "real_time_factor_with_load": sim / (load_s + run_s),
           "tracking_deg": dict(zip(f["joints"].tolist(), f["tracking_deg"].tolist())),
           "reserve_ratio": dict(zip(f["joints"].tolist(), f["ratio"].tolist())),
           "activation_range": f["activation"].tolist(),
           "load_average_before": load, "load_average_after": os.getloadavg()}
    if profile:
        s = load_scenario(scenario_of(bag), overrides=[*overrides, f"{PLANT}.duration={profile_span}"],
                          markers_bag=ROOT / "bags" / "mocap" / bag, body=body)
        prof = cProfile.Profile()
        prof.enable()
        run_inprocess(s)
        prof.disable()
        text = io.StringIO()
        stats = pstats.Stats(prof, stream=text)
        stats.sort_stats("tottime").print_stats(profile)
        rows = []
        for (file, line, name), (cc, nc, tt, ct, _) in sorted(
                stats.stats.items(), key=lambda kv: -kv[1][2])[:profile]:
            rows.append({"function": f"{Path(file).name}:{line}({name})", "calls": nc,
                         "tottime_s": tt, "cumtime_s": ct})
        out["profile"] = {"span_s": profile_span, "steps": int(round(profile_span / s.step_size)) + 1,
                          "top_tottime": rows}
        cum = sorted(stats.stats.items(), key=lambda kv: -kv[1][3])
        out["profile"]["top_cumtime"] = [
            {"function": f"{Path(fl).name}:{ln}({nm})", "calls": v[1], "cumtime_s": v[3]}
            for (fl, ln, nm), v in cum[:profile]]
    return out


def _cpu_s(pid: int) -> float | None:
    """utime + stime of a process, s (None once it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / TICKS   # fields 14, 15 of proc(5)


def as_graph(bag: str, overrides: list[str], domain: int, body: str | None = None) -> dict:
    """``nmloop replay BAG [--body BODY]`` end to end, the plant's run wall and every
    process' CPU."""
    from neuromuscular_bringup.progress import PlantProgress

    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    load = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="nmloop-replay-bench-") as tmp:
        out_dir = Path(tmp) / "replay"
        progress = PlantProgress(domain)
        cmd = [str(ROOT / "scripts" / "nmloop"), "replay", str(ROOT / "bags" / "mocap" / bag),
               "--out", str(out_dir), "--overwrite", "--no-report"]
        for o in overrides:
            cmd += ["--set", o]
        if body:
            cmd += ["--body", body]
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
        pids: dict[str, int] = {}
        cpu: dict[str, float] = {}
        while proc.poll() is None:
            if not pids and (out_dir / "processes.json").is_file():
                try:
                    pids = json.loads((out_dir / "processes.json").read_text())
                except ValueError:   # being written
                    pids = {}
            for name, pid in [*pids.items(), ("nmloop", proc.pid)]:
                value = _cpu_s(pid)
                if value is not None:
                    cpu[name] = value
            time.sleep(POLL_S)
        wall = time.perf_counter() - t0
        log = proc.stdout.read()
        try:
            steps, plant_wall, sim = progress.close()
        except RuntimeError:
            steps, plant_wall, sim = 0, float("nan"), float("nan")
        if proc.returncode != 0:
            raise RuntimeError(f"nmloop replay {bag} exited {proc.returncode}:\n{log[-3000:]}")
        s = load_scenario(scenario_of(bag), overrides=overrides,
                          markers_bag=ROOT / "bags" / "mocap" / bag, body=body)
    return {"command": " ".join(cmd[1:]), "domain_id": domain, "end_to_end_s": wall,
            "plant_run_s": plant_wall, "plant_steps": steps, "sim_s": steps * s.step_size,
            "step_size_s": s.step_size,
            "plant_real_time_factor": steps * s.step_size / plant_wall if plant_wall else None,
            "cpu_s": cpu, "cpu_s_nodes_total": sum(v for k, v in cpu.items() if k != "nmloop"),
            "missed_pids": sorted(set(pids) - set(cpu)), "goal_s": GOAL_GRAPH_S,
            "goal_met": wall < GOAL_GRAPH_S,
            "load_average_before": load, "load_average_after": os.getloadavg()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bags", nargs="+", default=list(BAGS))
    ap.add_argument("--no-graph", action="store_true")
    ap.add_argument("--no-inprocess", action="store_true")
    ap.add_argument("--profile", type=int, default=25, help="top functions (0: no profile)")
    ap.add_argument("--profile-span", type=float, default=0.5, help="s of the profiled run")
    ap.add_argument("--domain", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "0")))
    ap.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE")
    ap.add_argument("--body", default=None, help="replay every bag on this body (e.g. "
                    "macaque-arm-pyomeca: the real recording on the arm scaled to its subject)")
    ap.add_argument("--out", type=Path)
    a = ap.parse_args()
    result = {"machine": {**_machine(), "nproc": os.cpu_count()}, "commit": _commit(),
              "overrides": a.set, "body": a.body, "goals": {"in_process_real_time_factor": 1.0,
                                            "graph_end_to_end_s": GOAL_GRAPH_S},
              "load_average_before": os.getloadavg(), "bags": {}}
    for bag in a.bags:
        entry = result["bags"][bag] = {}
        if not a.no_inprocess:
            ip = entry["in_process"] = in_process(bag, a.set, a.profile, a.profile_span, a.body)
            ip["goal_met"] = ip["real_time_factor"] > 1.0
            stages = ", ".join(f"{k} {v:.1f}" for k, v in ip["stages_s"].items())
            print(f"{bag}: in process {ip['run_s']:.1f} s for {ip['sim_s']:.2f} s "
                  f"(load {ip['load_s']:.1f} s, {ip['real_time_factor']:.2f}× real time; "
                  f"build {ip['build_s']:.1f}, {stages} s), load avg {ip['load_average_after']}")
        if not a.no_graph:
            g = entry["graph"] = as_graph(bag, a.set, a.domain, a.body)
            nodes = ", ".join(f"{k} {v:.1f}" for k, v in sorted(g["cpu_s"].items()))
            print(f"{bag}: graph {g['end_to_end_s']:.1f} s end to end, plant's run "
                  f"{g['plant_run_s']:.1f} s ({g['plant_real_time_factor']:.2f}×); CPU s: "
                  f"{nodes}; load avg {g['load_average_after']}")
    result["load_average_after"] = os.getloadavg()
    write_result(a.out, result)


if __name__ == "__main__":
    main()
