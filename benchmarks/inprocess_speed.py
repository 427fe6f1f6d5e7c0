#!/usr/bin/env python3
"""The library path (issue 9, item 4): ``run_inprocess`` against the clock and against OpenSim.

    make bench-inprocess      # = python benchmarks/inprocess_speed.py --out benchmarks/results/inprocess-<date>.json
    python benchmarks/inprocess_speed.py [--repeats 7] [--profile 20] [--out FILE]
    python benchmarks/inprocess_speed.py --baseline-src DIR [--only forearm ...] [--rounds 3]

(needs the sourced environment: ``source .venv/bin/activate && source
ros2_ws/install/setup.bash``.) One command, one run, every item at the scenario's own exchange
step (``step_size``) and default case:

* forearm case 1 (2 s, K 4.4 case one), the median of ``--repeats`` runs, wall and CPU: the
  ratio to OpenSim 4.6's 0.039 s for a comparable 1-DoF elbow with two Thelen 2003 muscles
  over 2 s on this machine class (issue 9), target ≤ 0.08 s (≤ 2× OpenSim);
* each torso scenario (``torso-*``) over its own duration, and arm-bench case 1 and
  arm-excitation over 1 s (the 39-MTU macaque arm): the real-time factor, target ≥ 1.

A run is ``run_inprocess(load_scenario(...))`` as a user calls it: the models built from the
parameter tables, every step computed and recorded per topic. ``build_s`` is the model
building alone (``build_models``), included in ``wall_s``. The real-time factor is simulated
time / wall time. ``--profile N`` adds the N top items (internal time) of a cProfile of
forearm case 1, with the number of calls per step. The JSON records the machine, the date and
the load average before and after (the machine is shared: read the figures with the load).
``--baseline-src DIR`` compares, item by item, alternating runs of an earlier version
(``git archive COMMIT ros2_ws/src | tar -x -C DIR``) with the current packages, so that
both sides see the same load.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import pstats
import statistics
import sys
import time
from pathlib import Path

from neuromuscular_bringup.benchmark import _machine
from neuromuscular_bringup.inprocess import build_models, run_inprocess
from neuromuscular_bringup.scenarios import PLANT, available_scenarios, load_scenario

#: OpenSim 4.6, 1-DoF elbow with two Thelen 2003 muscles, 2 s (issue 9), seconds of wall time
OPENSIM_FOREARM_S = 0.039
FOREARM_TARGET_S = 0.08


def _items() -> list[tuple[str, str | None, list[str]]]:
    torso = sorted(n for n in available_scenarios() if n.startswith("torso-"))
    return ([("forearm", "1", [])] + [(n, None, []) for n in torso]
            + [("arm-bench", "1", [f"{PLANT}.duration=1.0"]),
               ("arm-excitation", None, [f"{PLANT}.duration=1.0"])])


def time_item(name: str, case: str | None, overrides: list[str], repeats: int) -> dict:
    """Wall and CPU seconds of ``repeats`` runs (after one warm-up run), medians reported."""
    s = load_scenario(name, case, overrides)
    run_inprocess(s)  # warm-up: imports, caches (e.g. the hold design), page faults
    walls, cpus, builds = [], [], []
    for _ in range(repeats):
        start = time.perf_counter()
        build_models(s)
        builds.append(time.perf_counter() - start)
        start, cpu = time.perf_counter(), time.process_time()
        run = run_inprocess(s)
        walls.append(time.perf_counter() - start)
        cpus.append(time.process_time() - cpu)
    steps = len(run.joints().stamps_ns) - 1
    sim = steps * s.step_size
    wall = statistics.median(walls)
    return {"scenario": f"{s.name} case {s.case}" if s.case is not None else s.name,
            "overrides": overrides, "step_size_s": s.step_size, "steps": steps,
            "sim_s": sim, "wall_s": wall, "wall_s_min": min(walls),
            "cpu_s": statistics.median(cpus), "build_s": statistics.median(builds),
            "wall_s_runs": walls, "cpu_s_runs": cpus,
            "real_time_factor": sim / wall, "real_time_factor_cpu": sim / statistics.median(cpus),
            "us_per_step_cpu": 1e6 * statistics.median(cpus) / steps}


def profile_forearm(top: int) -> dict:
    """cProfile (CPU time) of forearm case 1: the ``top`` items by internal time, calls per step."""
    s = load_scenario("forearm", "1", [])
    run_inprocess(s)
    profiler = cProfile.Profile(time.process_time)  # CPU time: the machine is shared
    profiler.enable()
    run = run_inprocess(s)
    profiler.disable()
    steps = len(run.joints().stamps_ns)
    stats = pstats.Stats(profiler, stream=io.StringIO())
    total_calls = stats.total_calls
    rows = sorted(stats.stats.items(), key=lambda kv: kv[1][2], reverse=True)[:top]
    items = [{"function": f"{Path(f).name}:{line}({fn})", "calls_per_step": nc / steps,
              "tottime_s": tt, "cumtime_s": ct}
             for (f, line, fn), (_, nc, tt, ct, _) in rows]
    return {"steps": steps, "function_calls_per_step": total_calls / steps,
            "profiled_s": stats.total_tt, "top": items}


def compare_with(baseline_src: Path, names: list[str] | None, rounds: int) -> list[dict]:
    """Before/after on a shared machine: for each item, ``rounds`` alternating runs of this
    script in subprocesses, one on the packages under ``baseline_src``/ros2_ws/src (e.g. a
    ``git archive`` of an earlier commit), one on the current ones; medians of CPU and wall."""
    import subprocess
    import tempfile

    here = Path(__file__).resolve().parents[1]
    paths = {"baseline": baseline_src / "ros2_ws" / "src", "current": here / "ros2_ws" / "src"}
    rows = []
    for name, case, overrides in _items():
        if names and name not in names:
            continue
        runs: dict[str, list[dict]] = {"baseline": [], "current": []}
        for _ in range(rounds):
            for side, src in paths.items():
                env = dict(os.environ, PYTHONPATH=os.pathsep.join(
                    str(p) for p in sorted(src.iterdir()) if p.is_dir()))
                with tempfile.NamedTemporaryFile(suffix=".json") as f:
                    subprocess.run([sys.executable, __file__, "--only", name, "--repeats", "1",
                                    "--profile", "0", "--out", f.name], env=env, check=True,
                                   stdout=subprocess.DEVNULL)
                    runs[side].append(json.loads(Path(f.name).read_text())["items"][0])
        row = {"scenario": runs["current"][0]["scenario"], "rounds": rounds}
        for side, items in runs.items():
            row[side] = {"cpu_s": statistics.median(i["cpu_s"] for i in items),
                         "wall_s": statistics.median(i["wall_s"] for i in items),
                         "cpu_s_runs": [i["cpu_s"] for i in items],
                         "load_average": [i["load_average"][0] for i in items]}
        row["cpu_ratio"] = row["current"]["cpu_s"] / row["baseline"]["cpu_s"]
        rows.append(row)
        print(f"{row['scenario']:<22} cpu {row['baseline']['cpu_s']:.3f} → "
              f"{row['current']['cpu_s']:.3f} s (× {row['cpu_ratio']:.2f}), runs "
              f"{row['baseline']['cpu_s_runs']} / {row['current']['cpu_s_runs']}", flush=True)
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=7, help="runs per item (median reported)")
    ap.add_argument("--profile", type=int, default=15, metavar="N",
                    help="top N cProfile items of forearm case 1 (0: no profile)")
    ap.add_argument("--only", nargs="*", default=None, help="scenario names to time")
    ap.add_argument("--out", type=Path, help="JSON file to write")
    ap.add_argument("--baseline-src", type=Path, metavar="DIR",
                    help="instead: before/after, alternating runs of the packages under "
                         "DIR/ros2_ws/src and the current ones (--rounds each)")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    if args.baseline_src:
        rows = compare_with(args.baseline_src, args.only, args.rounds)
        if args.out:
            args.out.write_text(json.dumps({"machine": _machine(), "baseline_src":
                                            str(args.baseline_src), "items": rows}, indent=1) + "\n")
        return 0
    result = {"machine": _machine(), "load_average_start": os.getloadavg(),
              "python_path": os.environ.get("PYTHONPATH", ""),
              "opensim_forearm_s": OPENSIM_FOREARM_S, "items": []}
    for name, case, overrides in _items():
        if args.only and name not in args.only:
            continue
        item = time_item(name, case, overrides, args.repeats)
        item["load_average"] = os.getloadavg()
        if name == "forearm":
            item["over_opensim"] = item["wall_s"] / OPENSIM_FOREARM_S
            item["over_opensim_cpu"] = item["cpu_s"] / OPENSIM_FOREARM_S
            item["target_s"] = FOREARM_TARGET_S
            item["met"] = item["wall_s"] <= FOREARM_TARGET_S
        else:
            item["met"] = item["real_time_factor"] >= 1.0
        result["items"].append(item)
        extra = (f"  {item['over_opensim']:.1f}x OpenSim's {OPENSIM_FOREARM_S} s"
                 if name == "forearm" else "")
        print(f"{item['scenario']:<22} {item['steps']:>5} steps of {item['step_size_s'] * 1e3:g} ms"
              f"  wall {item['wall_s']:.3f} s (min {item['wall_s_min']:.3f})"
              f"  cpu {item['cpu_s']:.3f} s  {item['us_per_step_cpu']:.0f} us/step"
              f"  RTF {item['real_time_factor']:.2f} (cpu {item['real_time_factor_cpu']:.2f})"
              f"{extra}  load {item['load_average'][0]:.1f}", flush=True)
    if args.profile:
        result["forearm_profile"] = p = profile_forearm(args.profile)
        print(f"forearm case 1 profile: {p['function_calls_per_step']:.0f} Python function calls "
              "per step; top items by internal time:")
        for row in p["top"]:
            print(f"  {row['calls_per_step']:5.1f}/step  {row['tottime_s']:.3f} s  "
                  f"{row['function']}")
    result["load_average_end"] = os.getloadavg()
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=1) + "\n")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
