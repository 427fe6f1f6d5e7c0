"""nmloop: run neuromuscular scenarios as ROS 2 graphs, record and replay bags, report.

    nmloop list                            # the scenarios and bodies, one line each
    nmloop run SCENARIO [--case N]         # one node process per role + recorder, bag, summary, figures
    nmloop run path/to/scenario.yaml       # a scenario file of your own (its body: a name or a file)
    nmloop run SCENARIO --bag B            # the CNS follows B's /reference/joint_states
    nmloop replay B --scenario SCENARIO    # the same, B first
    nmloop replay MARKERS_BAG              # markers → IK → CMC → muscles, plant → afferents → maps
    nmloop record --out B [--until 2.0]    # record a running graph's topics
    nmloop report B [--out DIR]            # PNG figures + summary of any bag
    nmloop report B --forward B2 --animation   # + q̃¹ of a forward run, arm.gif
    nmloop bag recover B [--out OUT]       # a readable bag (OUT, default B.recovered) from a dead writer's
    nmloop analyze BODY                    # the linear analysis the body registers
    nmloop bench SCENARIO                  # steps/s: graph, its floor, in-process, relay ring
    nmloop inspect BODY [--q ...] [--json] # MTU lengths, moment arms, l~M at a pose
    nmloop inspect BODY --muscle M --lmt L --activation A   # one MTU's equilibrium
    nmloop import FILE --mapping MAP --out BAG   # C3D / TRC / mocap4r2 bag → /mocap/markers bag
    nmloop generate TASK --out FILE.trc    # a generated macaque task: Vicon-like markers + angles
    nmloop model import FILE.osim --name NAME --out DIR   # your OpenSim model as a body directory
    nmloop model check DIR/NAME.yaml       # its path validation table and what was left out

Errors: an expected failure prints ``nmloop <command>: <message>`` (a few lines naming the
file, topic, parameter or process) on stderr, no traceback, and exits 2 for bad input, 1 for
a run that failed (a node died or hung), 130 on Ctrl-C; ``nmloop --debug ...`` also prints
the traceback. See docs/bad-input.md.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import traceback
from pathlib import Path

import yaml

from neuromuscular_common import topics
from neuromuscular_common.errors import (EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_RUNTIME_FAILURE,
                                         BadInput, RuntimeFailure)
from neuromuscular_common.parameters import ParameterError

from .environment import end_with_parent, executable, ros_environment
from .graph import EXIT_TIMEOUT_S
from .scenarios import ScenarioError, available_scenarios, load_scenario, write_parameter_file


#: Expected failures → exit code, the first matching class wins; anything else is a bug and
#: keeps its traceback. A subcommand raises one of these with a message naming the file,
#: topic, parameter or process; :func:`main` prints ``nmloop <command>: <message>``.
EXIT_CODES: tuple[tuple[type[BaseException], int], ...] = (
    (BadInput, EXIT_BAD_INPUT),          # BagError, ScenarioError, ParameterError, BodyError, ...
    (RuntimeFailure, EXIT_RUNTIME_FAILURE),  # GraphError (a node died or hung), RingError
    (yaml.YAMLError, EXIT_BAD_INPUT),    # a YAML file or value that does not parse
    (FileNotFoundError, EXIT_BAD_INPUT),  # a path given that does not exist
    (NotADirectoryError, EXIT_BAD_INPUT),
    (PermissionError, EXIT_BAD_INPUT),   # a path given that cannot be read or written
    (OSError, EXIT_RUNTIME_FAILURE),     # I/O failing during a run (e.g. a full disk)
)
DEBUG_ENV = "NMLOOP_DEBUG"  #: NMLOOP_DEBUG=1 is --debug


def exit_code(exc: BaseException) -> int | None:
    """The exit code of an expected failure (:data:`EXIT_CODES`), None for a bug."""
    return next((code for cls, code in EXIT_CODES if isinstance(exc, cls)), None)


def _writable_dir(path: Path, what: str) -> Path:
    """Create ``path`` (and its parents) if needed and check that a file can be written in
    it, before anything is started; a :class:`BadInput` naming it otherwise."""
    if path.exists() and not path.is_dir():
        raise BadInput(f"{what} {path} is a file, not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        raise BadInput(f"{what} {path} is not writable: {exc.strerror or exc}") from None
    return path


def _out_dir(args: argparse.Namespace, default: str) -> Path:
    out = Path(args.out or default)
    if out.exists():
        if not args.overwrite:
            raise BadInput(f"output directory {out} exists: choose another --out or pass "
                           "--overwrite to replace it")
        if not out.is_dir():
            raise BadInput(f"output directory {out} is a file, not a directory")
        try:
            shutil.rmtree(out)
        except OSError as exc:
            raise BadInput(f"output directory {out} cannot be replaced: {exc}") from None
    return _writable_dir(out, "output directory")


def cmd_run(args: argparse.Namespace, markers_bag: Path | None = None) -> int:
    from .bag_checks import load_reference
    from .bag_io import BagError
    from .graph import GraphError, GraphRun
    from .inprocess import resolved_parameters
    from .isolation import reserve_domain

    from .scenarios import PLANT

    pace = [f"{PLANT}.pace={args.pace!r}"] if getattr(args, "pace", None) else []
    scenario = load_scenario(args.scenario, args.case, [*(args.set or []), *pace], markers_bag,
                             args.body)
    resolved_parameters(scenario)  # every parameter checked before any process starts
    if scenario.input_bag is not None:
        print(f"nmloop: replaying the marker bag {scenario.input_bag} "
              f"({', '.join(scenario.input_topics)}; {scenario.duration:g} s)")
    reference = Path(args.bag).resolve() if args.bag else None
    if reference is not None:  # the bag the player will play, checked before it starts
        load_reference(reference, [topics.REFERENCE_JOINT_STATES])
    with reserve_domain(args.domain_id) as lease:   # before the output directory is touched
        out = _out_dir(args, scenario.default_out)
        print(f"nmloop: {scenario.name} case {scenario.case}: {scenario.description}")
        if reference:
            print(f"nmloop: reference trajectory from {reference}")
        run = GraphRun(scenario, out, storage=args.storage, lease=lease,
                       reference_bag=reference, lockstep_timeout=args.lockstep_timeout,
                       startup_timeout=args.startup_timeout, exit_timeout=args.exit_timeout,
                       on_progress=None if args.quiet else (lambda line: print("  " + line,
                                                                               flush=True)))
        try:
            run.run()
        except (GraphError, KeyboardInterrupt) as exc:
            if isinstance(exc, KeyboardInterrupt):
                exc.add_note("graph stopped")
            note = _partial_note(run.bag_path)
            if note:
                exc.add_note(note)
            raise
    print(f"nmloop: bag written to {run.bag_path}")
    pace_report = _pace_report(run.pace_report_path)
    try:
        table, data = _summary(run.bag_path)
    except BagError as exc:
        raise RuntimeFailure(f"the run's bag is not readable: {exc}") from exc
    print(table)
    if pace_report is not None:
        data["pace"] = pace_report
    (out / "summary.json").write_text(json.dumps(data, indent=2))
    if not args.no_report:
        _report(run.bag_path, out / "figures")
    return 0


def _pace_report(path: Path) -> dict | None:
    """A paced run's lag report (the plant's ``pace.json``), printed: the summary line on
    stdout, the warning of a run that could not keep up on stderr; None for an unpaced run."""
    from neuromuscular_common.pacing import report_lines

    if not path.exists():
        return None
    report = json.loads(path.read_text())
    for line in report_lines(report):
        if line.startswith("warning: "):
            print(f"nmloop run: {line}", file=sys.stderr, flush=True)
        else:
            print(f"nmloop: {line} ({path})")
    return report


def _partial_note(bag: Path) -> str | None:
    """A line on the partial bag a failed run left (None when it wrote none)."""
    from .bag_io import BagError, open_bag, read_joint_states

    if not bag.exists():
        return None
    try:
        contents = open_bag(bag)
        counts = contents.topics()
        n = counts.get(topics.JOINT_STATES, ("", 0))[1]
        until = (f" (sim time up to {read_joint_states(contents, topics.JOINT_STATES).times_s[-1]:.3f} s)"
                 if n else "")
    except BagError as exc:
        return _recovery_note(bag, exc)
    return (f"partial bag {bag} kept and readable: {sum(c for _, c in counts.values())} "
            f"messages, {n} steps of {topics.JOINT_STATES}{until}")


def _recovery_note(bag: Path, exc: Exception) -> str:
    """Lines on the recovery of a dead recorder's unreadable bag (bag_recovery.recover, run
    by itself: the original stays as it is, the new bag is BAG.recovered)."""
    from .bag_recovery import RecoveryError, recover

    lines = [f"the partial bag {bag} is not readable ({exc}); recovering it"]
    try:
        lines += recover(bag, None).lines()
    except RecoveryError as err:
        lines.append(f"recovery failed: {err}")
    return "\n".join(lines)


def cmd_bag_recover(args: argparse.Namespace) -> int:
    from .bag_recovery import recover

    # RecoveryError is a BagError (BadInput): main() prints it on one line and exits 2
    print("\n".join(recover(Path(args.bag), Path(args.out) if args.out else None).lines()))
    return 0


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
    from .replay import is_marker_bag

    bag = Path(args.reference_bag)
    if not bag.exists():
        raise ScenarioError(f"bag {bag} does not exist")
    if is_marker_bag(bag):   # markers → IK → CMC → muscles/plant → sensors → mapper
        if args.scenario is None:
            args.scenario = _replay_scenario_for(bag)
        args.bag = None
        return cmd_run(args, markers_bag=bag.resolve())
    if args.scenario is None:
        raise ScenarioError(f"bag {bag} has no /mocap/markers: give --scenario (the scenario "
                            "whose CNS follows its /reference/joint_states)")
    args.bag = args.reference_bag
    return cmd_run(args)


def _replay_scenario_for(bag: Path) -> str:
    """The replay scenario (role ik) whose body has every marker of the bag."""
    import yaml

    from arm_dynamics.osim import load_osim
    from arm_dynamics.rigid_body import from_osim
    from arm_dynamics.skeleton import find_model_file
    from neuromuscular_common.body import load_body

    from .replay import load_marker_bag

    wanted = set(load_marker_bag(bag).markers.entities)
    fits, seen = [], []
    for name, path in available_scenarios().items():
        data = yaml.safe_load(path.read_text()) or {}
        if "ik" not in (data.get("roles") or []):
            continue
        body = load_body(str(data.get("body")))
        markers = set(from_osim(load_osim(find_model_file(
            body.plant.parameters["model_file"]))).markers)
        seen.append(f"{name} (body {body.name})")
        if wanted <= markers:
            fits.append(name)
    if len(fits) != 1:
        raise ScenarioError(f"bag {bag}: markers {sorted(wanted)}: "
                            f"{'no' if not fits else 'more than one'} replay scenario fits "
                            f"({', '.join(fits or seen)}); give --scenario")
    print(f"nmloop: the bag's markers are on scenario {fits[0]}'s body")
    return fits[0]


def cmd_report(args: argparse.Namespace) -> int:
    from .bag_checks import bag_warnings
    from .bag_io import open_bag

    bag = open_bag(args.bag)
    bag.require_messages(topics.JOINT_STATES)  # what every summary and report needs
    out = _writable_dir(Path(args.out) if args.out else Path(args.bag).parent / "figures",
                        "figure directory")
    forward = Path(args.forward) if args.forward else None
    for line in bag_warnings(bag):
        print(f"nmloop report: warning: {line}", file=sys.stderr)
    table, data = _summary(bag, forward, args.emg_mapping)
    print(table)
    (out / "summary.json").write_text(json.dumps(data, indent=2))
    _report(bag, out, forward, args.emg_mapping)
    if args.animation:
        from .animation import write_animation

        gif = write_animation(bag, out / "arm.gif", body=args.body, fps=args.fps)
        print(f"nmloop: animation written to {gif}")
    return 0


def cmd_record(args: argparse.Namespace) -> int:
    out = Path(args.out)
    if out.exists():
        raise BadInput(f"bag {out} exists: choose another --out (a recording never replaces "
                       "a bag)")
    _writable_dir(out.parent, "the directory of the bag")
    names = args.topics or sorted(topics.graph_topics())
    known = topics.graph_topics()
    unknown = [t for t in names if t not in known and "|" not in t]
    if unknown:
        raise ScenarioError(f"unknown topic(s) {unknown}: give 'topic|pkg/msg/Type' for topics "
                            f"outside the graph ({sorted(known)})")
    specs = [t if "|" in t else f"{t}|{known[t]}" for t in names]
    params = write_parameter_file(out.parent / f"{out.name}.recorder.yaml", "bag_recorder", {
        "output": str(out), "storage": args.storage, "topics": specs,
        "until_s": float(args.until), "publish_progress": False})
    cmd = [str(executable("neuromuscular_bringup", "bag_recorder")), "--ros-args",
           "--params-file", str(params)]
    print(f"nmloop: recording {len(specs)} topics into {out} (Ctrl-C to stop)")
    proc = subprocess.Popen(cmd, env=ros_environment(args.domain_id),
                            preexec_fn=end_with_parent(os.getpid()))
    try:
        code = proc.wait()
    except KeyboardInterrupt:
        proc.send_signal(2)
        code = proc.wait()
    if code == EXIT_BAD_INPUT:
        raise BadInput(f"bag_recorder refused its parameters ({params}; its message above)")
    if code not in (0, EXIT_INTERRUPTED):
        raise RuntimeFailure(f"bag_recorder (pid {proc.pid}) exited with code {code}; the bag "
                             f"{out} holds what it wrote")
    return code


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
    for name, path in sorted(available_bodies().items(), key=lambda kv: kv[1].name):
        try:
            body = load_body(str(path))
            line = (f"{len(body.joints)} joint(s), {len(body.muscles)} muscle(s): "
                    f"{body.description}")
        except ParameterError as exc:
            line = f"cannot load: {exc}"
        print(f"  {name:<16} {line}")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from .benchmark import run_benchmark

    result = run_benchmark(args.scenario, steps_duration=args.duration, domain_id=args.domain_id,
                           out=Path(args.out) if args.out else None, case=args.case,
                           overrides=tuple(args.set), rings=not (args.no_ring or args.floor_only),
                           repeats=args.repeats, floor=not args.no_floor,
                           in_process=not args.floor_only)
    print(json.dumps(result, indent=2))
    return 0


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive number of seconds")
    return value


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive integer")
    return value


def _pace(text: str) -> float:
    """``--pace``: a positive finite number (argparse names the option in its error)."""
    from neuromuscular_common.pacing import check_pace

    try:
        return check_pace(text, "")
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc).strip()) from None


def cmd_import(args: argparse.Namespace) -> int:
    from .mocap.importer import import_capture

    # MocapError and BagError are BadInput: main() prints them and exits 2
    summary = import_capture(args.file, args.mapping, args.out, storage=args.storage,
                             max_gap_s=args.max_gap)
    print(f"nmloop: {summary['source']} ({summary['format']}): {summary['frames']} frames at "
          f"{summary['rate_hz']:g} Hz, {len(summary['markers'])} markers, "
          f"{len(summary['gaps_filled'])} gap(s) filled, {len(summary['emg'])} EMG channel(s)")
    for line in summary["gaps_filled"]:
        print(f"  filled: {line}")
    print(f"nmloop: bag written to {summary['bag']} ({summary['bag']}.import.yaml: the summary)")
    return 0


def cmd_generate(args: argparse.Namespace) -> int:
    from .mocap.tasks import generate

    # MocapError is BadInput: main() prints it and exits 2
    summary = generate(args.task, args.out, noise_mm=args.noise_mm, seed=args.seed, gaps=args.gaps)
    print(f"nmloop: {summary['task']}: {summary['frames']} frames at {summary['rate_hz']:g} Hz, "
          f"{summary['markers']} markers, noise σ {summary['noise_mm']:g} mm, seed {summary['seed']}, "
          f"{len(summary['gaps'])} gap(s)")
    for line in summary["gaps"]:
        print(f"  gap: {line}")
    print(f"nmloop: markers written to {summary['out']}, generating angles to {summary['angles']}")
    return 0


def cmd_scale(args: argparse.Namespace) -> int:
    from .replay import ReplayError, load_marker_bag
    from .model_import import ProgressBar
    from .subject import SubjectError, scale_body_to_subject

    try:
        markers = load_marker_bag(args.markers_bag).markers
    except ReplayError as exc:
        raise SubjectError(str(exc)) from None
    experimental = {n: markers.values[:, i, :] for i, n in enumerate(markers.entities)}
    # SubjectError is BadInput: main() prints it and exits 2
    scaled = scale_body_to_subject(args.body, args.settings, experimental, markers.times_s,
                                   args.name, args.out, source=str(args.markers_bag),
                                   mass=args.mass, fmax_rule=args.fmax_rule,
                                   manual=not args.no_manual, paths=args.paths,
                                   progress=ProgressBar("paths"))
    s = scaled.summary
    print(f"nmloop: {s['body']} scaled to the subject of {s['source']} ({s['frames']} frames): "
          + ", ".join(f"{k} {v:.4g}" for k, v in s["measurement_factors"].items()))
    r = s["path_length_ratio_at_default_pose"].values()
    print(f"nmloop: path-length ratios {min(r):.3g}-{max(r):.3g}; F_max rule {s['fmax_rule']}; "
          f"paths {s['paths']}")
    if s.get("path_fit", {}).get("outside_acceptance"):
        print(f"nmloop: warning: the surrogate fitted on the scaled model misses the acceptance "
              f"for {', '.join(s['path_fit']['outside_acceptance'])} (errors: the .scale.json's "
              "path_fit)")
    if s["approximate_paths"]:
        print(f"nmloop: warning: the scaled paths of {', '.join(s['approximate_paths'])} may "
              "be approximate (wrap objects and path points on segments scaled differently); "
              "for paths fitted on the scaled .osim see docs/subjects.md (--paths)")
    if s.get("marker_placement"):
        moved = s["marker_placement"]["moved_m"]
        print(f"nmloop: markers added {s.get('markers_added', [])}; placed on the static pose "
              f"(MarkerPlacer, t {s['marker_placement']['time_range_s']} s): {len(moved)} moved, "
              f"by {1e3 * min(moved.values()):.1f}-{1e3 * max(moved.values()):.1f} mm")
    beside = list(dict.fromkeys(p.name for p in (scaled.model_file, scaled.paths_file,
                                                 scaled.summary_file) if p.exists()))
    print(f"nmloop: body {args.name} written to {scaled.body_file} (beside it: "
          f"{', '.join(beside)}); use it with NMLOOP_BODY_PATH={Path(args.out).resolve()} "
          f"and --body {args.name}")
    return 0


def cmd_ik(args: argparse.Namespace) -> int:
    from neuromuscular_common.body import load_body

    from .marker_ik import IKError, marker_ik, parse_weights

    if args.every < 1:
        raise IKError(f"--every {args.every}: a frame count >= 1")
    for name in ("ik.json", "ik.mot"):
        if args.out and Path(args.out, name).exists():
            raise IKError(f"{Path(args.out, name)} exists; not overwriting it")
    report = marker_ik(args.markers_bag, load_body(args.body), parse_weights(args.weight),
                       args.every)
    s = report.summary()
    print(f"nmloop ik: {s['frames']} frames of {args.markers_bag} on {s['body']}: weighted RMS "
          f"marker error {1e3 * s['rms_error_m']['mean']:.1f} mm on average, "
          f"{1e3 * s['rms_error_m']['max']:.1f} mm at most; loop gap {s['loop_gap_max_m']:.1e} m "
          f"at most; {s['converged_frames']} of {s['frames']} frames converged")
    print(f"{'marker':12s} {'weight':>6s} {'mean (mm)':>10s} {'max (mm)':>9s}")
    for name, e in s["markers_m"].items():
        print(f"{name:12s} {s['weights'][name]:6.2f} {1e3 * e['mean']:10.1f} {1e3 * e['max']:9.1f}")
    if args.out:
        print(f"nmloop ik: written to {report.write(args.out)} and ik.mot beside it")
    return 0


def cmd_model_import(args: argparse.Namespace) -> int:
    from .model_import import ProgressBar, import_model

    # ModelImportError is an OsimError (BadInput): main() prints its one line and exits 2
    result = import_model(args.file, args.name, args.out, locks=args.lock or (),
                          drops=args.drop or (), ranges=args.range or (), n_samples=args.samples, seed=args.seed,
                          progress=None if args.quiet else ProgressBar("paths"),
                          paths=args.paths, description=args.description,
                          spinal_rows=args.spinal_row or (), settings=args.set or (),
                          curve_set=args.curve_set,
                          own_properties=not args.no_own_properties, jobs=args.jobs)
    r = result.report
    read = r["read"]
    print(f"nmloop: {r['source']['file']}: {read['bodies']} bodies, {read['coordinates']} "
          f"coordinates ({len(read['coordinates_locked'])} locked, "
          f"{len(read['coordinates_coupled'])} coupled), "
          + ", ".join([f"{n} {k}" for k, n in read["muscles"].items()]
                      + [f"{sum(read['wraps'].values())} wrap objects", f"{read['markers']} markers"]))
    if read.get("passive_forces"):
        print(f"nmloop: passive forces applied: {', '.join(read['passive_forces'])}")
    paths = r["approximated"]["paths"]
    muscles = paths["muscles"]
    failing = [m for m, e in muscles.items() if not e["pass"]]
    shown = ", ".join(failing[:6]) + (f", … {len(failing) - 6} more" if len(failing) > 6 else "")
    if muscles:
        print(f"nmloop: path surrogate: {len(muscles) - len(failing)}/{len(muscles)} muscles "
              "within the acceptance" + (f" (failing: {shown}; nmloop model check prints the "
                                         "table)" if failing else ""))
    if paths["used"] == "mixed":
        print(f"nmloop: paths: the surrogate ({paths['file']}) for "
              f"{len(paths['surrogate_muscles'])} muscles, the exact geometry "
              f"({paths['exact_file']}, slower) for {', '.join(paths['exact_muscles'])}")
    else:
        print(f"nmloop: paths: the body uses the {paths['used']} paths ({paths['file']})"
              + (": exact geometry every step, slow (--paths surrogate to use the fit anyway)"
                 if paths["used"] == "exact" and muscles else ""))
    left = r["left_out"]
    print(f"nmloop: left out: {len(left['dropped'])} dropped, {len(left['unread_constraints'])} "
          f"unread constraint(s), {len(left['read_past'])} element(s) read past "
          f"({Path(args.out) / (args.name + '.import.json')})")
    top = sorted({p.relative_to(result.body_file.parent).parts[0] + ("/" if p.parent !=
                  result.body_file.parent else "") for p in result.files} - {result.body_file.name})
    print(f"nmloop: body {args.name} written to {result.body_file} (beside it: "
          f"{', '.join(top)}); "
          f"use it with --body {result.body_file} or NMLOOP_BODY_PATH="
          f"{Path(args.out).resolve()} and --body {args.name}")
    return 0


def cmd_model_check(args: argparse.Namespace) -> int:
    from .model_import import check_body

    text, ok = check_body(args.body)
    print(text)
    return 0 if ok else 1


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="nmloop", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--debug", action="store_true", default=False,
                        help="print the traceback of an error too (also NMLOOP_DEBUG=1)")
    # --debug is accepted after the subcommand too (SUPPRESS: absent there, the global one stays)
    debug = argparse.ArgumentParser(add_help=False)
    debug.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help=argparse.SUPPRESS)
    sub = parser.add_subparsers(dest="command", required=True)

    def command(name: str, **kwargs) -> argparse.ArgumentParser:
        """A subcommand's parser (with --debug); its ``func`` runs under :func:`main`'s error
        handling."""
        return sub.add_parser(name, parents=[debug], **kwargs)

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
                       help="ROS domain of the graph, to attach nodes of your own or nmloop "
                            "record (default: ROS_DOMAIN_ID if set, else a free domain of "
                            "the run's own); a second graph on it is refused")
        p.add_argument("--lockstep-timeout", type=_positive_seconds, default=10.0,
                       help="mid-run stall: wall seconds without a step's answer before the "
                            "plant names the silent node (default 10; a step takes ms)")
        p.add_argument("--startup-timeout", type=_positive_seconds, default=60.0,
                       help="start-up hang: wall seconds for every node to become ready "
                            "before the plant names the ones that did not (default 60)")
        p.add_argument("--exit-timeout", type=_positive_seconds, default=EXIT_TIMEOUT_S,
                       help="wall seconds for the plant and the recorder to finish and exit "
                            "after the last step before they are named and killed (default "
                            f"{EXIT_TIMEOUT_S:g}: it bounds a hang, not the work)")
        p.add_argument("--pace", type=_pace, default=None, metavar="P",
                       help="paced lock-step: sim time no faster than P x the wall clock "
                            "(1.0: real time; the plant sleeps when ahead), for graphs beside "
                            "real-time ROS nodes; same data as unpaced; reports the lag (max, "
                            "p99) and warns when the graph cannot keep up (pace.json, "
                            "summary.json 'pace')")
        p.add_argument("--body", default=None,
                       help="run the scenario on this body instead (name or file), e.g. one "
                            "scaled to a subject by nmloop scale")
        p.add_argument("--no-report", action="store_true", help="skip the PNG figures")
        p.add_argument("--quiet", action="store_true", help="no progress lines")

    lst = command("list", help="the scenarios and bodies, one line each")
    lst.set_defaults(func=cmd_list)

    run = command("run", help="run a scenario as a graph and record it")
    run.add_argument("scenario", help="scenario name (nmloop list) or scenario file")
    run.add_argument("--bag", help="reference bag: the CNS follows its /reference/joint_states")
    graph_options(run)
    run.set_defaults(func=cmd_run)

    replay = command("replay", help="replay a marker bag through IK and CMC (player → IK "
                            "→ CMC → muscles/plant → sensors → mapper → recorder), or drive a "
                            "scenario's graph with a bag's /reference/joint_states")
    replay.add_argument("reference_bag", help="a marker bag (/mocap/markers, nmloop import) or "
                        "a bag with /reference/joint_states")
    replay.add_argument("--scenario", default=None,
                        help="scenario name (nmloop list) or file (a marker bag: default the "
                             "mocap-replay-* scenario whose body has the bag's markers)")
    graph_options(replay)
    replay.set_defaults(func=cmd_replay)

    record = command("record", help="record a running graph's topics into a bag")
    record.add_argument("--out", required=True)
    record.add_argument("--topics", nargs="*", help="topics (default: every graph topic)")
    record.add_argument("--until", type=float, default=-1.0,
                        help="stop once every topic reached this sim time (s); -1: until Ctrl-C")
    record.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    record.add_argument("--domain-id", type=int, default=None)
    record.set_defaults(func=cmd_record)

    report = command("report", help="summary and PNG figures of any bag of the graph")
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

    bag = command("bag", help="bag tools: recover")
    bag_sub = bag.add_subparsers(dest="bag_command", required=True)
    recover = bag_sub.add_parser("recover", parents=[debug],
                                 help="rebuild a readable bag from what a dead writer left "
                                      "(the original is never modified)")
    recover.add_argument("bag", help="bag directory, or a bare .mcap/.db3 file")
    recover.add_argument("--out", help="the new bag (default: BAG.recovered beside it)")
    recover.set_defaults(func=cmd_bag_recover, command_name="bag recover")

    analyze = command("analyze", help="the linear analysis a body registers (e.g. K Table "
                             "4.2; K 3.80-3.81, Tables 5.2-5.3)")
    analyze.add_argument("body", help="body name (nmloop list) or body file")
    analyze.add_argument("--target", type=float, default=0.2, help="target angle, rad (if used)")
    analyze.set_defaults(func=cmd_analyze)

    inspect = command("inspect", help="MTU lengths, moment arms and fibre lengths of a "
                             "body at a pose, or one MTU's equilibrium at a length")
    inspect.add_argument("body", help="body name (nmloop list) or body file, with Hill MTUs")
    inspect.add_argument("--q", type=float, nargs="+", help="joint angles, rad, one per joint "
                         "(default: an OpenSim body's default pose, else the middle of each range)")
    inspect.add_argument("--muscle", help="one muscle: its equilibrium at --lmt and --activation")
    inspect.add_argument("--lmt", type=float, help="MTU length, m (with --muscle)")
    inspect.add_argument("--activation", type=float, default=0.01, help="activation, 0..1")
    inspect.add_argument("--json", action="store_true", help="print JSON")
    inspect.set_defaults(func=cmd_inspect)

    bench = command("bench", help="lock-step throughput: graph vs its floor vs in-process vs ring")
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
    bench.add_argument("--no-floor", action="store_true",
                       help="skip the scenario's floor graph (floor_graph.py)")
    bench.add_argument("--floor-only", action="store_true",
                       help="only the graph and its floor, recorded and unrecorded (no "
                            "in-process run, no relay ring)")
    bench.set_defaults(func=cmd_bench)

    imp = command("import", help="a motion capture (C3D, TRC, mocap4r2 bag) into a "
                         "/mocap/markers (+ /mocap/emg) bag in the model frame")
    imp.add_argument("file", help="a .c3d, .trc, or rosbag2 bag of mocap4r2_msgs/msg/Markers")
    imp.add_argument("--mapping", required=True, help="marker-mapping YAML (recorded → model "
                     "markers, frame transform, gap limit, EMG channels)")
    imp.add_argument("--out", required=True, help="the bag to write (must not exist)")
    imp.add_argument("--max-gap", type=float, default=None,
                     help="longest gap filled, s (default: the mapping's gaps.max_gap_s)")
    imp.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    imp.set_defaults(func=cmd_import)

    gen = command("generate", help="a generated macaque task (P Appendix C): sigmoidal joint "
                  "trajectories → model markers → Vicon frame (mm) + noise + gaps, as TRC or C3D")
    gen.add_argument("task", help="a task file, or a name in models/macaque-arm/tasks/ "
                     "(centre-out, reach-grasp-return)")
    gen.add_argument("--out", required=True, help="the capture to write, .trc or .c3d (the "
                     "generating angles go beside it as .mot); must not exist")
    gen.add_argument("--noise-mm", type=float, default=None,
                     help="marker noise σ per axis, mm (default: the task's capture/noise_mm)")
    gen.add_argument("--seed", type=int, default=0, help="random seed of noise and gaps (default 0)")
    gen.add_argument("--gaps", type=int, default=None,
                     help="number of gaps (default: the task's capture/gaps)")
    gen.set_defaults(func=cmd_generate)

    scale = command("scale", help="a body scaled to a subject from a marker bag (OpenSim's "
                    "Scale tool: marker-pair factors → segments, attachments, wraps, masses, "
                    "paths, l_opt, l_s, F_max), written as a body directory")
    scale.add_argument("markers_bag", help="the subject's marker bag (nmloop import)")
    scale.add_argument("--body", required=True, help="the body to scale (nmloop list): an "
                       "osim_skeleton body with hill_mtu muscles")
    scale.add_argument("--settings", required=True, help="ScaleTool settings .xml (marker "
                       "pairs, bodies, mass, time_range), e.g. data/vicon-pyomeca/scaleSettings.xml")
    scale.add_argument("--name", required=True, help="the scaled body's name")
    scale.add_argument("--out", required=True, help="directory for NAME.yaml, NAME.osim, "
                       "NAME.paths.json, NAME.scale.json (none may exist)")
    scale.add_argument("--mass", type=float, default=None,
                       help="subject mass, kg (default: the settings' mass; ≤ 0 keeps densities)")
    scale.add_argument("--fmax-rule", choices=("geometric", "none"), default="geometric",
                       help="F_max × r² (geometric similarity, default) or kept (OpenSim)")
    scale.add_argument("--no-manual", action="store_true",
                       help="skip the settings' manual ScaleSet")
    scale.add_argument("--paths", default=None,
                       help="a path surrogate fitted on the scaled .osim (packaged name or "
                            "JSON file, tools/opensim) instead of the body's scaled one")
    scale.set_defaults(func=cmd_scale)

    ik = command("ik", help="inverse kinematics of a marker bag on a body: the angles and the "
                 "per-frame and per-marker residuals (as OpenSim's IK tool reports them)")
    ik.add_argument("markers_bag", help="a marker bag (nmloop import)")
    ik.add_argument("--body", required=True, help="an osim_skeleton body (nmloop list) or body file")
    ik.add_argument("--weight", action="append", metavar="MARKER=W",
                    help="a marker's weight (default 1), repeatable")
    ik.add_argument("--every", type=int, default=1, help="every N-th frame (default 1: all)")
    ik.add_argument("--out", help="directory for ik.json (angles, errors per frame and marker) "
                    "and ik.mot (the angles as OpenSim's IK tool writes them)")
    ik.set_defaults(func=cmd_ik)

    model = command("model", help="your own OpenSim model as a body: import, check")
    model_sub = model.add_subparsers(dest="model_command", required=True)
    mimp = model_sub.add_parser("import", parents=[debug], help="an .osim as a body directory "
                                "(NAME.yaml, the .osim, its meshes, NAME.urdf if URDF-able, "
                                "NAME.paths.json, NAME.import.json); no OpenSim needed")
    mimp.add_argument("file", help="the OpenSim model (.osim, OpenSim 3 or 4 format)")
    mimp.add_argument("--name", required=True, help="the body's name (NAME.yaml, ...)")
    mimp.add_argument("--out", required=True, help="directory for the body (no NAME.* may "
                      "exist there: never overwritten)")
    mimp.add_argument("--lock", action="append", metavar="COORD=VALUE",
                      help="lock a coordinate at VALUE (rad or m, within its range), "
                           "repeatable; e.g. the thorax translations")
    mimp.add_argument("--range", action="append", metavar="COORD=LO:HI",
                      help="set a coordinate's range (rad or m; its default inside), "
                           "repeatable: where the path fit samples, e.g. the shoulder girdle "
                           "near its default pose")
    mimp.add_argument("--drop", action="append", metavar="[KIND:]NAME",
                      help="leave out a muscle, force, constraint or wrap object (KIND one of "
                           "muscle, force, constraint, wrap; needed only when the name is not "
                           "unique), repeatable; recorded in NAME.import.json")
    mimp.add_argument("--samples", type=_positive_int, default=None, metavar="N",
                      help="path samples of the surrogate fit (default: the fit's own)")
    mimp.add_argument("--seed", type=int, default=0, help="random seed of the path samples "
                      "(default 0; the same file and seed give the same files)")
    mimp.add_argument("--jobs", type=_positive_int, default=None, metavar="N",
                      help="worker processes of the path fit (default: every CPU this process "
                           "may use; the same files with any number)")
    mimp.add_argument("--quiet", action="store_true", help="no progress bar")
    mimp.add_argument("--paths", choices=("auto", "surrogate", "exact"), default="auto",
                      help="the muscles' path model: the fitted surrogate, the exact geometry "
                           "of the .osim (slow, no fit), or auto (default): per muscle, the "
                           "surrogate where it meets the acceptance, the exact geometry where "
                           "not (listed in NAME.import.json)")
    mimp.add_argument("--spinal-row", action="append", metavar="MUSCLE=ROW",
                      help="the muscle's row of P Table 3.3 (afferent_mapper.segments; none: "
                           "no row), repeatable; default the row its name gives, if any")
    mimp.add_argument("--set", action="append", metavar="SECTION.PARAM=VALUE",
                      help="a parameter of the body's plant kind (plant.*, osim_skeleton: "
                           "e.g. plant.ligaments=true, plant.ligament_stiffness=500) or muscle "
                           "kind (muscles.*, hill_mtu), VALUE in YAML, repeatable; replaces "
                           "the import's (ligaments and dampers off, OpenSim's activation)")
    mimp.add_argument("--description", default=None, metavar="TEXT",
                      help="the body's description (default: the file imported and its counts)")
    mimp.add_argument("--curve-set", default=None, metavar="NAME",
                      help="every muscle on the curve set NAME (millard2012, thelen2003, "
                           "degroote2016) with its defaults (default: each muscle its class's "
                           "curves with its own .osim properties)")
    mimp.add_argument("--no-own-properties", action="store_true",
                      help="the muscles on their curve set's defaults and the kind's tendon, "
                           "none of their own .osim properties (curves, tendon compliance, "
                           "time constants, v_max, damping; the seed's bodies' choice)")
    mimp.set_defaults(func=cmd_model_import, command_name="model import")
    mcheck = model_sub.add_parser("check", parents=[debug], help="the validation table of an "
                                  "imported body again (exit 1 if a muscle fails)")
    mcheck.add_argument("body", help="DIR/NAME.yaml written by nmloop model import")
    mcheck.set_defaults(func=cmd_model_check, command_name="model check")
    return parser


def report_failure(command: str, exc: BaseException, code: int, debug: bool) -> int:
    """Print an expected failure as ``nmloop <command>: <message>`` (and its notes, e.g. the
    partial bag), after its traceback with ``debug``; returns ``code``."""
    if debug:
        traceback.print_exception(exc)
    text = str(exc) if not isinstance(exc, KeyboardInterrupt) else "interrupted"
    lines = [text, *getattr(exc, "__notes__", ())]
    print(f"nmloop {command}: " + "\n  ".join(lines), file=sys.stderr, flush=True)
    return code


def main(argv: list[str] | None = None) -> int:
    """Parse the command line and run the subcommand; map its expected failures to exit
    codes (:data:`EXIT_CODES`): the one place where errors become exit codes."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    args = build_parser().parse_args(argv)
    debug = args.debug or os.environ.get(DEBUG_ENV, "") not in ("", "0")
    command = getattr(args, "command_name", None) or args.command
    try:
        return args.func(args)
    except KeyboardInterrupt as exc:
        return report_failure(command, exc, EXIT_INTERRUPTED, debug)
    except Exception as exc:  # noqa: BLE001 - expected failures become messages, bugs re-raise
        code = exit_code(exc)
        if code is None:
            raise
        return report_failure(command, exc, code, debug)


if __name__ == "__main__":
    sys.exit(main())
