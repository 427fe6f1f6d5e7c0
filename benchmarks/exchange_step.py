#!/usr/bin/env python3
"""Every scenario's exchange step by accuracy: at which steps the seed acceptances still hold.

    source .venv/bin/activate && source ros2_ws/install/setup.bash
    python benchmarks/exchange_step.py [--scenarios forearm torso-3d ...] [--steps 1 2 5]
        [--reference MS] [--set arm_dynamics.max_substep=1.0 ...]
        [--out benchmarks/results/exchange-step-<date>.json]
    make bench-xstep                     # every forearm and torso scenario, the default steps

The acceptances are the existing tests, not copies of them: for each scenario the script
imports the test modules that check its seed numbers (K ch. 3-5: ``ACCEPTANCE`` below) and
calls their test functions with every run computed in process at the exchange step Δt under
study (``run_inprocess``, which the graph equals bit for bit at the same step:
tests/test_graph_equals_inprocess.py). A graph test's ``runs`` fixture and bag readers are
given the in-process runs instead of bags (the same series a bag reader returns), and the
tests' ``load_scenario`` gets the step as an override of the plant's ``step_size`` and of
every node that must equal it (the spindle node's delay lines). A test that needs what only a
graph has (two runs of the same case, a recorded reference bag, the equality itself) is not
an acceptance of the physics and is left out (``SKIPPED``).

Per scenario and step it reports each test's outcome (``pass`` or the assertion's message;
``refused`` when a model refuses the step, e.g. a conduction delay that is not a whole number
of steps), and per case the largest joint-angle difference from the same case at the fine
reference step (``--reference``, ms; 0.25 forearm, 0.5 torso) at their common sample times,
and the step it suggests as the default (:func:`suggested_default`: at most half the first
step at which an acceptance fails or a case leaves 0.02 rad of the reference).
The macaque/arm26
scenarios are studied by :mod:`arm_exchange_step` (their acceptances are not test functions
of this form); ``--scenarios arm`` runs that script's study with the same steps.
"""
from __future__ import annotations

import argparse
import importlib.util
import inspect
import json
import os
import sys
import time
import traceback
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from neuromuscular_bringup import bag_io, scenarios as scenario_module  # noqa: E402
from neuromuscular_bringup.benchmark import _machine  # noqa: E402
from neuromuscular_bringup.inprocess import InProcessRun, run_inprocess  # noqa: E402
from neuromuscular_bringup.scenarios import PLANT  # noqa: E402
from neuromuscular_common import topics  # noqa: E402
from neuromuscular_common.parameters import ParameterError  # noqa: E402

FOREARM_GRAPH = "tests/test_forearm_graph.py"
FOREARM_INPROCESS = "ros2_ws/src/neuromuscular_bringup/test/test_forearm_scenarios.py"
TORSO = "tests/test_torso_graph.py"

#: scenario → (its cases, [(test module, [test functions])]): the seed acceptances of K ch. 3-5.
ACCEPTANCE = {
    "forearm": (("1", "2", "3", "4", "5"), [
        (FOREARM_GRAPH, ["test_cases_1_and_2_reach_the_target_and_hold_it_with_the_flexor",
                         "test_every_topic_has_every_step_stamped_in_sim_time",
                         "test_case_4_delay_makes_the_arm_fall_and_the_amplification_restores_the_hold",
                         "test_case_5_external_force_needs_more_triceps_and_ends_in_co_activation",
                         "test_sqlite3_storage_and_case_3"]),
        (FOREARM_INPROCESS, ["test_point_to_point_cases_reach_the_target_without_overshoot",
                             "test_table_4_4_figures_are_reproduced",
                             "test_velocity_gain_rises_from_near_zero_to_the_fig_4_8_range",
                             "test_case_4_without_amplification_falls_and_with_it_holds",
                             "test_case_5_co_activation"])]),
    "torso-lyapunov": ((None,), [(TORSO, [
        "test_lyapunov_graph_bag_has_positive_decreasing_v_and_reactions",
        "test_lyapunov_case_1_settles_reactions_to_the_weight_in_process"])]),
    "torso-soft": ((None,), [(TORSO, ["test_soft_constraint_graph_is_stable_and_lets_theta2_move"])]),
    "torso-hard": ((None,), [(TORSO, ["test_hard_stop_graph_keeps_theta2_on_its_side_with_a_pushing_torque"])]),
    "torso-sagittal": ((None,), [(TORSO, ["test_sagittal_graph_reaches_the_target_and_the_rectus_shortens"])]),
    "torso-3d": ((None,), [(TORSO, ["test_3d_graph_holds_theta2_with_the_transverse_muscles",
                                    "test_without_transverse_bias_theta2_drifts_in_process"])]),
}
#: tests of those modules that are not acceptances of the physics at a step (why).
SKIPPED = {
    "test_the_delayed_case_computes_exactly_what_the_models_compute_in_one_process":
        "graph = in process (tests/test_graph_equals_inprocess.py), not a step property",
    "test_two_runs_of_a_case_give_identical_bag_data": "determinism of the graph",
    "test_a_recorded_reference_bag_drives_the_cns_and_reproduces_the_run": "bag replay",
    "test_a_recorded_torso_reference_drives_the_cns_and_reproduces_the_run": "bag replay",
    "test_golden_bag_matches_message_by_message": "regression bag of the default step",
}
#: the steps tried (forearm: whole divisors of case 4's 50 ms delay and of 2 s and 5 s) and
#: the fine reference step, ms
STEPS_MS = {"forearm": (1.0, 2.0, 2.5, 5.0, 6.25, 10.0, 12.5),
            "torso": (1.0, 2.0, 2.5, 4.0, 5.0, 8.0, 10.0, 20.0, 25.0, 40.0)}
REFERENCE_MS = {"forearm": 0.25, "torso": 0.5}
#: the accuracy bound of a default step: joint angles within this of the reference run over
#: the whole run (rad; the bound benchmarks/README.md uses for the arm scenarios' defaults)
ANGLE_BOUND_RAD = 0.02


def _group(name: str) -> str:
    return "forearm" if name == "forearm" else "torso"


def suggested_default(rows: dict) -> str | None:
    """Half the first step tried at which an acceptance fails or a case leaves ANGLE_BOUND_RAD
    of the reference run (half the largest step tried if none does), rounded down to a step
    tried at which every acceptance holds (a factor 2 of margin on both)."""
    keys = sorted(rows, key=lambda k: float(k.split()[0]))

    def bad(row) -> bool:
        errors = row["angle_error_rad"].values()
        return not row["acceptance"] or not all(isinstance(e, float) and e <= ANGLE_BOUND_RAD
                                                for e in errors)

    first_bad = [float(k.split()[0]) for k in keys if bad(rows[k])]
    limit = (first_bad[0] if first_bad else float(keys[-1].split()[0])) / 2.0
    best = None
    for key in keys:
        if float(key.split()[0]) > limit + 1e-9 or bad(rows[key]):
            break
        best = key
    return best


class StepRuns:
    """In-process runs of every scenario at one exchange step ``dt`` (s), cached by their
    arguments; what the tests' ``runs`` fixture, ``load_scenario`` and bag readers get."""

    def __init__(self, dt: float, extra: list[str]) -> None:
        self.dt, self.extra = dt, list(extra)
        self.cache: dict[tuple, InProcessRun] = {}
        self.cpu_s = 0.0

    def overrides(self, name: str, case: str | None) -> list[str]:
        """The step as overrides: the plant's step_size and every node's that must equal it."""
        base = ORIGINAL_LOAD(name, case)
        return [f"{node}.step_size={self.dt!r}" for node, values in base.parameters.items()
                if node == PLANT or "step_size" in values] + self.extra

    def load(self, name: str, case: str | None = None, overrides=()):
        s = ORIGINAL_LOAD(name, case, [*self.overrides(name, case), *overrides])
        for length in {s.duration} | {float(str(o).split("=")[1]) for o in overrides
                                      if str(o).startswith(f"{PLANT}.duration=")}:
            if abs(length / self.dt - round(length / self.dt)) > 1e-9:
                raise ParameterError(f"{PLANT}.duration = {length} s is not a whole number of "
                                     f"{self.dt * 1e3:g} ms steps")
        return s

    def run(self, name: str, case: str | None, overrides=()) -> InProcessRun:
        key = (name, case, tuple(overrides))
        if key not in self.cache:
            start = time.process_time()
            with np.errstate(all="ignore"):
                self.cache[key] = run_inprocess(self.load(name, case, overrides))
            self.cpu_s += time.process_time() - start
        return self.cache[key]

    def get(self, key: str, *args: str, scenario: str = "forearm") -> "RunBag":
        """The ``runs`` fixture: nmloop's ``--case N`` and ``--set a=b`` (``--storage`` is
        the graph's business and ignored)."""
        case, sets, it = None, [], iter(args)
        for a in it:
            if a == "--case":
                case = next(it)
            elif a == "--set":
                sets.append(next(it))
            elif a == "--storage":
                next(it)
            else:
                raise ValueError(f"argument {a!r} has no in-process meaning")
        return RunBag(self.run(scenario, case, sets))


class RunBag:
    """An in-process run where a test expects a bag (``runs.get(...) / "bag"``, ``open_bag``)."""

    def __init__(self, run: InProcessRun) -> None:
        self.run = run
        stamps = run.joints().stamps_ns
        self.series = {topics.CLOCK: None, **run.topics}
        self.raw = {t: [(int(s), None) for s in (stamps if v is None else v.stamps_ns)]
                    for t, v in self.series.items()}

    def __truediv__(self, other: str) -> "RunBag":
        return self

    def glob(self, pattern: str) -> list[str]:
        """A storage file of any kind (which storage the recorder used is the graph's test)."""
        return [pattern]

    def topics(self) -> dict[str, tuple[str, int]]:
        types = {bag_io.JointSeries: topics.JOINT_STATE_TYPE, bag_io.ArraySeries: topics.ARRAY_TYPE}
        return {t: (topics.CLOCK_TYPE if v is None else types[type(v)], len(self.raw[t]))
                for t, v in self.series.items()}


ORIGINAL_LOAD = scenario_module.load_scenario
ORIGINAL = {bag_io.open_bag: lambda bag: bag,
            bag_io.read_joint_states: lambda bag, topic: bag.run.topics[topic],
            bag_io.read_arrays: lambda bag, topic: bag.run.topics[topic],
            bag_io.topics: lambda bag: bag.topics()}


def _module(path: str):
    if path not in _MODULES:
        spec = importlib.util.spec_from_file_location(Path(path).stem, ROOT / path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        _MODULES[path] = module
    return _MODULES[path]


_MODULES: dict = {}


def _patch(modules, runs: StepRuns) -> None:
    """Point every module's bound bag readers and ``load_scenario`` at ``runs``."""
    for module in modules:
        for name, value in list(vars(module).items()):
            if value is ORIGINAL_LOAD or getattr(value, "__func__", None) is StepRuns.load:
                setattr(module, name, runs.load)
            elif callable(value) and not isinstance(value, type):
                try:
                    replacement = ORIGINAL.get(value)
                except TypeError:
                    replacement = None
                if replacement is not None:
                    setattr(module, name, replacement)


def _calls(fn):
    """The argument sets of a test function (its ``parametrize`` mark, else one call)."""
    marks = [m for m in getattr(fn, "pytestmark", []) if m.name == "parametrize"]
    if not marks:
        return [("", {})]
    names = [n.strip() for n in marks[0].args[0].split(",")]
    calls = []
    for values in marks[0].args[1]:
        values = values if isinstance(values, tuple) else (values,)
        calls.append((f"[{'-'.join(map(str, values))}]", dict(zip(names, values))))
    return calls


def _outcome(fn, kwargs: dict) -> str:
    try:
        with np.errstate(all="ignore"):
            fn(**kwargs)
        return "pass"
    except AssertionError as exc:
        text = str(exc).strip().splitlines()
        return "FAIL: " + (text[0][:160] if text else
                           traceback.extract_tb(exc.__traceback__)[-1].line or "assert")
    except (ParameterError, scenario_module.ScenarioError) as exc:
        return f"refused: {str(exc)[:160]}"
    except (ValueError, FloatingPointError, np.linalg.LinAlgError) as exc:
        return f"FAIL (diverged): {str(exc)[:120]}"


def _angle_error(run: InProcessRun, reference: InProcessRun) -> float:
    """max |q − q_ref| (rad) over the sample times both runs have."""
    a, b = run.joints(), reference.joints()
    _, i, j = np.intersect1d(a.stamps_ns, b.stamps_ns, return_indices=True)
    with np.errstate(all="ignore"):
        error = np.abs(a.position[i] - b.position[j]).max()
    return float(error) if np.isfinite(error) else float("inf")


def study_scenario(name: str, steps_ms, reference_ms: float, extra: list[str]) -> dict:
    cases, modules = ACCEPTANCE[name]
    loaded = [(_module(path), tests) for path, tests in modules]
    conftest = sys.modules.get("conftest")
    reference = StepRuns(reference_ms * 1e-3, extra)
    rows = {}
    for ms in steps_ms:
        runs = StepRuns(ms * 1e-3, extra)
        _patch([m for m, _ in loaded] + ([conftest] if conftest else []), runs)
        fixtures = {"runs": runs,
                    "results": _Lazy(lambda: {c: runs.run("forearm", c) for c in "12345"})}
        start = time.perf_counter()
        row = {"tests": {}, "angle_error_rad": {}}
        for module, tests in loaded:
            for test in tests:
                fn = getattr(module, test)
                for suffix, kwargs in _calls(fn):
                    params = inspect.signature(fn).parameters
                    kwargs = {**{p: fixtures[p].value() if isinstance(fixtures[p], _Lazy)
                                 else fixtures[p] for p in params if p in fixtures}, **kwargs}
                    row["tests"][test + suffix] = _outcome(fn, kwargs)
        for case in cases:
            key = f"case {case}" if case else "run"
            try:
                row["angle_error_rad"][key] = _angle_error(runs.run(name, case),
                                                           reference.run(name, case))
            except (ParameterError, scenario_module.ScenarioError) as exc:
                row["angle_error_rad"][key] = f"refused: {str(exc)[:100]}"
            except (ValueError, FloatingPointError, np.linalg.LinAlgError) as exc:
                row["angle_error_rad"][key] = f"diverged: {str(exc)[:100]}"
        row["acceptance"] = all(v == "pass" for v in row["tests"].values())
        row["cpu_s"] = round(runs.cpu_s, 2)
        row["wall_s"] = round(time.perf_counter() - start, 1)
        rows[f"{ms:g} ms"] = row
        failed = {k: v for k, v in row["tests"].items() if v != "pass"}
        print(f"{name} {ms:g} ms: acceptance {'holds' if row['acceptance'] else 'FAILS'}; "
              f"max |Δq| vs {reference_ms:g} ms: {json.dumps(row['angle_error_rad'])}"
              + (f"; failed: {json.dumps(failed)}" if failed else ""), flush=True)
    return rows


class _Lazy:
    def __init__(self, make) -> None:
        self.make, self._value = make, None

    def value(self):
        if self._value is None:
            self._value = self.make()
        return self._value


def largest_passing(rows: dict) -> str | None:
    """The largest step at which the acceptance holds and holds at every smaller step tried."""
    best = None
    for key in sorted(rows, key=lambda k: float(k.split()[0])):
        if not rows[key]["acceptance"]:
            break
        best = key
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenarios", nargs="+", default=list(ACCEPTANCE),
                        choices=[*ACCEPTANCE, "arm"])
    parser.add_argument("--steps", nargs="+", type=float, help="exchange steps, ms "
                        f"(default: forearm {STEPS_MS['forearm']}, torso {STEPS_MS['torso']})")
    parser.add_argument("--reference", type=float,
                        help=f"reference step, ms (default: {REFERENCE_MS})")
    parser.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE",
                        help="an override for every run (e.g. arm_dynamics.max_substep=0.001)")
    parser.add_argument("--out", help="write the JSON result here too")
    args = parser.parse_args()
    result = {"machine": _machine(), "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
              "load_average": os.getloadavg(), "overrides": args.set,
              "angle_bound_rad": ANGLE_BOUND_RAD, "command": " ".join(sys.argv), "scenarios": {}}
    for name in args.scenarios:
        if name == "arm":
            import arm_exchange_step

            result["scenarios"]["arm"] = arm_exchange_step.study(
                list(arm_exchange_step.SCENARIOS), list(args.steps or arm_exchange_step.STEPS_MS),
                args.reference or 0.25)
            continue
        reference = args.reference or REFERENCE_MS[_group(name)]
        rows = study_scenario(name, args.steps or STEPS_MS[_group(name)], reference, args.set)
        result["scenarios"][name] = {"reference_step_ms": reference, "steps": rows,
                                     "largest_passing": largest_passing(rows),
                                     "suggested_default": suggested_default(rows),
                                     "default_ms": ORIGINAL_LOAD(name).step_size * 1e3,
                                     "skipped_tests": SKIPPED}
        print(f"{name}: largest step with every acceptance: {largest_passing(rows)}; with the "
              f"margin and the {ANGLE_BOUND_RAD} rad bound: {suggested_default(rows)}; "
              f"default {ORIGINAL_LOAD(name).step_size * 1e3:g} ms", flush=True)
    result["load_average_after"] = os.getloadavg()
    text = json.dumps(result, indent=1)
    if args.out:
        Path(args.out).write_text(text + "\n")
    print(text if not args.out else f"wrote {args.out}")


if __name__ == "__main__":
    main()
