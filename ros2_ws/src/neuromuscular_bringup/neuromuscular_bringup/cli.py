"""nmloop: run neuromuscular scenarios as ROS 2 graphs, record and replay bags, report.

    nmloop list                            # the scenarios and bodies, one line each
    nmloop run SCENARIO [--case N]         # one node process per role + recorder, bag, summary, figures
    nmloop run path/to/scenario.yaml       # a scenario file of your own (its body: a name or a file)
    nmloop run SCENARIO --bag B            # the CNS follows B's /reference/joint_states
    nmloop replay B --scenario SCENARIO    # the same, B first
    nmloop record --out B [--until 2.0]    # record a running graph's topics
    nmloop report B [--out DIR]            # PNG figures + summary of any bag
    nmloop report B --forward B2 --animation   # + q̃¹ of a forward run, arm.gif
    nmloop analyze BODY                    # the linear analysis the body registers
    nmloop bench SCENARIO                  # steps/s: graph, in-process, relay ring
    nmloop inspect BODY [--q ...] [--json] # MTU lengths, moment arms, l~M at a pose
    nmloop inspect BODY --muscle M --lmt L --activation A   # one MTU's equilibrium
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from neuromuscular_common import topics
from neuromuscular_common.parameters import ParameterError

from .environment import executable, ros_environment
from .scenarios import ScenarioError, available_scenarios, load_scenario, write_parameter_file


def _out_dir(args: argparse.Namespace, default: str) -> Path:
    out = Path(args.out or default)
    if out.exists():
        if not args.overwrite:
            raise ScenarioError(f"output directory {out} exists: choose another --out or pass "
                                "--overwrite to replace it")
        shutil.rmtree(out)
    out.mkdir(parents=True)
    return out


def cmd_run(args: argparse.Namespace) -> int:
    from .bag_io import BagError
    from .graph import GraphError, GraphRun
    from .inprocess import resolved_parameters

    scenario = load_scenario(args.scenario, args.case, args.set or [])
    resolved_parameters(scenario)  # every parameter checked before any process starts
    reference = Path(args.bag).resolve() if args.bag else None
    if reference is not None and not reference.exists():
        raise ScenarioError(f"reference bag {reference} does not exist")
    out = _out_dir(args, scenario.default_out)
    print(f"nmloop: {scenario.name} case {scenario.case}: {scenario.description}")
    if reference:
        print(f"nmloop: reference trajectory from {reference}")
    run = GraphRun(scenario, out, storage=args.storage, domain_id=args.domain_id,
                   reference_bag=reference, lockstep_timeout=args.lockstep_timeout,
                   on_progress=None if args.quiet else (lambda line: print("  " + line, flush=True)))
    try:
        run.run()
    except GraphError as exc:
        print(f"nmloop: error: {exc}", file=sys.stderr)
        _print_partial(run.bag_path)
        return 1
    except KeyboardInterrupt:
        print("nmloop: interrupted; graph stopped", file=sys.stderr)
        _print_partial(run.bag_path)
        return 130
    print(f"nmloop: bag written to {run.bag_path}")
    try:
        table, data = _summary(run.bag_path)
    except BagError as exc:
        print(f"nmloop: error: {exc}", file=sys.stderr)
        return 1
    print(table)
    (out / "summary.json").write_text(json.dumps(data, indent=2))
    if not args.no_report:
        _report(run.bag_path, out / "figures")
    return 0


def _print_partial(bag: Path) -> None:
    from .bag_io import BagError, open_bag, read_joint_states

    if not bag.exists():
        return
    try:
        contents = open_bag(bag)
        counts = contents.topics()
        n = counts.get(topics.JOINT_STATES, ("", 0))[1]
        until = (f" (sim time up to {read_joint_states(contents, topics.JOINT_STATES).times_s[-1]:.3f} s)"
                 if n else "")
    except BagError as exc:
        print(f"nmloop: the partial bag {bag} is not readable: {exc}", file=sys.stderr)
        return
    print(f"nmloop: partial bag {bag} kept and readable: {sum(c for _, c in counts.values())} "
          f"messages, {n} steps of {topics.JOINT_STATES}{until}", file=sys.stderr)


def _summary(bag: Path, forward: Path | None = None,
             emg_mapping: str | None = None) -> tuple[str, dict]:
    """The summary table and JSON of a bag (``forward``: the forward-dynamics run's bag)."""
    from .summary import summarize

    summary = summarize(bag, forward, emg_mapping)
    return summary.table(), summary.as_dict()


def _report(bag: Path, out: Path, forward: Path | None = None,
            emg_mapping: str | None = None) -> None:
    from .report import write_report

    paths = write_report(bag, out, forward, emg_mapping)
    print(f"nmloop: {len(paths)} figures written to {out}")


def cmd_replay(args: argparse.Namespace) -> int:
    args.bag = args.reference_bag
    return cmd_run(args)


def cmd_report(args: argparse.Namespace) -> int:
    from .bag_io import BagError

    bag = Path(args.bag)
    out = Path(args.out) if args.out else bag.parent / "figures"
    forward = Path(args.forward) if args.forward else None
    try:
        table, data = _summary(bag, forward, args.emg_mapping)
        print(table)
        out.mkdir(parents=True, exist_ok=True)
        (out / "summary.json").write_text(json.dumps(data, indent=2))
        _report(bag, out, forward, args.emg_mapping)
        if args.animation:
            from .animation import write_animation

            gif = write_animation(bag, out / "arm.gif", body=args.body, fps=args.fps)
            print(f"nmloop: animation written to {gif}")
    except BagError as exc:
        print(f"nmloop: error: {exc}", file=sys.stderr)
        return 1
    return 0


def cmd_record(args: argparse.Namespace) -> int:
    out = Path(args.out)
    if out.exists():
        raise ScenarioError(f"bag {out} exists: choose another --out")
    names = args.topics or sorted(topics.graph_topics())
    known = topics.graph_topics()
    unknown = [t for t in names if t not in known and "|" not in t]
    if unknown:
        raise ScenarioError(f"unknown topic(s) {unknown}: give 'topic|pkg/msg/Type' for topics "
                            f"outside the graph ({sorted(known)})")
    specs = [t if "|" in t else f"{t}|{known[t]}" for t in names]
    params = write_parameter_file(out.parent / f"{out.name}.recorder.yaml", "bag_recorder", {
        "output": str(out), "storage": args.storage, "topics": specs,
        "until_s": float(args.until)})
    cmd = [str(executable("neuromuscular_bringup", "bag_recorder")), "--ros-args",
           "--params-file", str(params)]
    print(f"nmloop: recording {len(specs)} topics into {out} (Ctrl-C to stop)")
    proc = subprocess.Popen(cmd, env=ros_environment(args.domain_id))
    try:
        return proc.wait()
    except KeyboardInterrupt:
        proc.send_signal(2)
        return proc.wait()


def cmd_analyze(args: argparse.Namespace) -> int:
    from neuromuscular_common import registry
    from neuromuscular_common.body import load_body

    body = load_body(args.body)
    if not body.analysis:
        raise ScenarioError(f"body {body.name!r} ({body.path}) registers no analysis")
    print("\n".join(registry.kind("analysis", body.analysis)(body, target=args.target)))
    return 0


def cmd_inspect(args: argparse.Namespace) -> int:
    from neuromuscular_common.body import load_body

    from .model_inspection import inspect_muscle, inspect_pose, muscle_lines, pose_table

    body = load_body(args.body)
    if args.muscle is not None:
        if args.lmt is None:
            raise ScenarioError("--muscle needs --lmt (the MTU length, m)")
        result = inspect_muscle(body, args.muscle, args.lmt, args.activation)
        text = muscle_lines(result)
    else:
        result = inspect_pose(body, args.q, args.activation)
        text = pose_table(result)
    print(json.dumps(result, indent=2) if args.json else text)
    return 0


def cmd_list(args: argparse.Namespace) -> int:
    from neuromuscular_common.body import available_bodies, load_body

    print("scenarios (nmloop run NAME):")
    for name, path in available_scenarios().items():
        try:
            s = load_scenario(name)
            controller = s.controller if s.has("cns") and s.controller else "(none)"
            line = (f"body {s.body.name}, controller {controller}, {len(s.cases)} case(s), "
                    f"{s.duration:g} s at {s.step_size * 1e3:g} ms")
        except (ScenarioError, ParameterError) as exc:
            line = f"cannot load: {exc}"
        print(f"  {name:<20} {line}")
    print("bodies (body: NAME in a scenario or node parameter):")
    for name, path in available_bodies().items():
        body = load_body(str(path))
        print(f"  {name:<16} {len(body.joints)} joint(s), {len(body.muscles)} muscle(s): "
              f"{body.description}")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from .benchmark import run_benchmark

    result = run_benchmark(args.scenario, steps_duration=args.duration, domain_id=args.domain_id,
                           out=Path(args.out) if args.out else None, case=args.case,
                           overrides=tuple(args.set), rings=not args.no_ring,
                           repeats=args.repeats)
    print(json.dumps(result, indent=2))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="nmloop", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    def graph_options(p: argparse.ArgumentParser) -> None:
        p.add_argument("--case", default=None,
                       help="case of the scenario (default: its default_case)")
        p.add_argument("--out", help="run directory (default out/<scenario>_case<N>, or "
                                     "out/<scenario> for a one-case scenario)")
        p.add_argument("--overwrite", action="store_true", help="replace an existing run dir")
        p.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
        p.add_argument("--set", action="append", metavar="NODE.PARAM=VALUE",
                       help="override a node parameter (YAML value), repeatable")
        p.add_argument("--domain-id", type=int, default=None,
                       help="ROS_DOMAIN_ID of the graph (default: the environment's)")
        p.add_argument("--lockstep-timeout", type=float, default=10.0,
                       help="wall seconds the plant waits for a step before naming the silent node")
        p.add_argument("--no-report", action="store_true", help="skip the PNG figures")
        p.add_argument("--quiet", action="store_true", help="no progress lines")

    lst = sub.add_parser("list", help="the scenarios and bodies, one line each")
    lst.set_defaults(func=cmd_list)

    run = sub.add_parser("run", help="run a scenario as a graph and record it")
    run.add_argument("scenario", help="scenario name (nmloop list) or scenario file")
    run.add_argument("--bag", help="reference bag: the CNS follows its /reference/joint_states")
    graph_options(run)
    run.set_defaults(func=cmd_run)

    replay = sub.add_parser("replay", help="drive a scenario's graph with a bag's reference")
    replay.add_argument("reference_bag")
    replay.add_argument("--scenario", required=True,
                        help="scenario name (nmloop list) or scenario file")
    graph_options(replay)
    replay.set_defaults(func=cmd_replay)

    record = sub.add_parser("record", help="record a running graph's topics into a bag")
    record.add_argument("--out", required=True)
    record.add_argument("--topics", nargs="*", help="topics (default: every graph topic)")
    record.add_argument("--until", type=float, default=-1.0,
                        help="stop once every topic reached this sim time (s); -1: until Ctrl-C")
    record.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    record.add_argument("--domain-id", type=int, default=None)
    record.set_defaults(func=cmd_record)

    report = sub.add_parser("report", help="summary and PNG figures of any bag of the graph")
    report.add_argument("bag")
    report.add_argument("--out", help="figure directory (default: <bag>/../figures); "
                        "summary.json goes there too")
    report.add_argument("--forward", metavar="BAG2", help="the forward-dynamics run's bag: its "
                        "/joint_states is q̃¹ in joint_loop.png (P Figs 2.19-2.21)")
    report.add_argument("--emg-mapping", metavar="YAML", help="EMG channel → muscles file "
                        "(default: neuromuscular_bringup config/emg_muscles.yaml)")
    report.add_argument("--animation", action="store_true", help="also arm.gif: the body's "
                        "stick figure from /joint_states, muscles coloured by activation")
    report.add_argument("--fps", type=float, default=20.0,
                        help="animation frames per sim second (default 20)")
    report.add_argument("--body", help="the animation's body (default: the run's params/, else "
                        "the one body whose joints and muscles are the bag's)")
    report.set_defaults(func=cmd_report)

    analyze = sub.add_parser("analyze", help="the linear analysis a body registers (e.g. K Table "
                             "4.2; K 3.80-3.81, Tables 5.2-5.3)")
    analyze.add_argument("body", help="body name (nmloop list) or body file")
    analyze.add_argument("--target", type=float, default=0.2, help="target angle, rad (if used)")
    analyze.set_defaults(func=cmd_analyze)

    inspect = sub.add_parser("inspect", help="MTU lengths, moment arms and fibre lengths of a "
                             "body at a pose, or one MTU's equilibrium at a length")
    inspect.add_argument("body", help="body name (nmloop list) or body file, with Hill MTUs")
    inspect.add_argument("--q", type=float, nargs="+", help="joint angles, rad, one per joint "
                         "(default: the middle of each range)")
    inspect.add_argument("--muscle", help="one muscle: its equilibrium at --lmt and --activation")
    inspect.add_argument("--lmt", type=float, help="MTU length, m (with --muscle)")
    inspect.add_argument("--activation", type=float, default=0.01, help="activation, 0..1")
    inspect.add_argument("--json", action="store_true", help="print JSON")
    inspect.set_defaults(func=cmd_inspect)

    bench = sub.add_parser("bench", help="lock-step throughput: graph vs in-process vs ring")
    bench.add_argument("scenario", help="scenario name (nmloop list) or scenario file")
    bench.add_argument("--duration", type=float, default=2.0, help="sim seconds per graph run")
    bench.add_argument("--domain-id", type=int, default=None)
    bench.add_argument("--out", help="write the JSON result here too")
    bench.add_argument("--case", default=None, help="case (default: the scenario's default case)")
    bench.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE",
                       help="parameter override, as for nmloop run (repeatable)")
    bench.add_argument("--no-ring", action="store_true",
                       help="skip the relay-ring transport floor")
    bench.add_argument("--repeats", type=int, default=1,
                       help="in-process runs (the median is reported)")
    bench.set_defaults(func=cmd_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ScenarioError, ParameterError, FileNotFoundError) as exc:
        print(f"nmloop: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
