"""nmloop: run neuromuscular scenarios as ROS 2 graphs, record and replay bags, report.

    nmloop run forearm --case 1            # 5 node processes + recorder, bag, summary, figures
    nmloop run torso-3d                    # torso-lyapunov, -soft, -hard, -sagittal, -3d (K ch. 3, 5)
    nmloop run forearm --case 1 --bag B    # the CNS follows B's /reference/joint_states
    nmloop replay B [--case N]             # the same, B first
    nmloop record --out B [--until 2.0]    # record a running graph's topics
    nmloop report B [--out DIR]            # PNG figures + summary of a forearm bag
    nmloop analyze forearm                 # Table 4.2: eigenvalues vs F0 (linearized model)
    nmloop bench forearm                   # steps/s: graph, in-process, relay ring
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
from .scenarios import SCENARIOS, ScenarioError, load_scenario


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
    default_out = (f"out/{args.scenario}_case{scenario.case}" if args.scenario == "forearm"
                   else f"out/{args.scenario}")
    out = _out_dir(args, default_out)
    print(f"nmloop: {args.scenario} case {scenario.case}: {scenario.description}")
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


def _summary(bag: Path) -> tuple[str, dict]:
    """The summary table and JSON of a bag."""
    from .summary import summarize

    summary = summarize(bag)
    return summary.table(), summary.as_dict()


def _report(bag: Path, out: Path) -> None:
    from .report import write_report

    paths = write_report(bag, out)
    print(f"nmloop: {len(paths)} figures written to {out}")


def cmd_replay(args: argparse.Namespace) -> int:
    args.bag = args.reference_bag
    return cmd_run(args)


def cmd_report(args: argparse.Namespace) -> int:
    bag = Path(args.bag)
    out = Path(args.out) if args.out else bag.parent / "figures"
    print(_summary(bag)[0])
    _report(bag, out)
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
    params = out.parent / f"{out.name}.recorder.yaml"
    import yaml

    params.parent.mkdir(parents=True, exist_ok=True)
    params.write_text(yaml.safe_dump({"bag_recorder": {"ros__parameters": {
        "output": str(out), "storage": args.storage, "topics": specs,
        "until_s": float(args.until)}}}))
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
    if args.scenario == "torso":
        from .torso_analysis import torso_analysis_lines

        print("\n".join(torso_analysis_lines()))
        return 0
    from .forearm_analysis import TABLE_4_2_GAINS, eigenvalues_vs_recruitment

    print("Linearized forearm at the target vs F0 (K Table 4.2); gains: "
          + ", ".join(f"{k} = {v}" for k, v in TABLE_4_2_GAINS.items()))
    for f0, eig in eigenvalues_vs_recruitment(args.target).items():
        print(f"  F0 = {f0:>8.0f}: " + ", ".join(f"{complex(e):.3f}" for e in eig))
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from .benchmark import run_benchmark

    result = run_benchmark(args.scenario, steps_duration=args.duration, domain_id=args.domain_id,
                           out=Path(args.out) if args.out else None)
    print(json.dumps(result, indent=2))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="nmloop", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    def graph_options(p: argparse.ArgumentParser) -> None:
        p.add_argument("--case", default=None,
                       help="case of the scenario (forearm: 1-5, default 1; torso scenarios: "
                            "their single case)")
        p.add_argument("--out", help="run directory (default out/forearm_case<N>, out/<scenario>)")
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

    run = sub.add_parser("run", help="run a scenario as a graph and record it")
    run.add_argument("scenario", choices=tuple(SCENARIOS))
    run.add_argument("--bag", help="reference bag: the CNS follows its /reference/joint_states")
    graph_options(run)
    run.set_defaults(func=cmd_run)

    replay = sub.add_parser("replay", help="drive a scenario's graph with a bag's reference")
    replay.add_argument("reference_bag")
    replay.add_argument("--scenario", default="forearm", choices=tuple(SCENARIOS))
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

    report = sub.add_parser("report", help="summary and PNG figures of a forearm bag")
    report.add_argument("bag")
    report.add_argument("--out", help="figure directory (default: <bag>/../figures)")
    report.set_defaults(func=cmd_report)

    analyze = sub.add_parser("analyze", help="linear analysis (forearm: K Table 4.2; torso: "
                             "K 3.80-3.81, Tables 5.2-5.3)")
    analyze.add_argument("scenario", choices=("forearm", "torso"))
    analyze.add_argument("--target", type=float, default=0.2, help="θp, rad")
    analyze.set_defaults(func=cmd_analyze)

    bench = sub.add_parser("bench", help="lock-step throughput: graph vs in-process vs ring")
    bench.add_argument("scenario", choices=("forearm",))
    bench.add_argument("--duration", type=float, default=2.0, help="sim seconds per graph run")
    bench.add_argument("--domain-id", type=int, default=None)
    bench.add_argument("--out", help="write the JSON result here too")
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
