"""arm-excitation (the seed's macaque arm, 39 MTUs) and arm26-excitation (OpenSim's arm26, its
own six muscles) as multi-process graphs driven by their excitation files: the bag holds the
whole chain of P ch. 2-3 for every joint, muscle, fibre type and segment (so do the bags of
arm-elbow-validation and arm-stretch-reflex, relaxed muscles on prescribed motion); the excitations sent
are the file's; a bag's /cns/command drives a run exactly as the file did; the report draws
the arm figures. (Graph == in-process for these runs: test_graph_equals_inprocess.py.)"""
from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from cns_controller.excitation_courses import find_excitation_file, read_excitation_course
from neuromuscular_bringup import report
from neuromuscular_bringup.bag_io import open_bag, read_arrays, read_joint_states
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)

SCENARIOS = ["arm-excitation", "arm26-excitation"]
SEGMENTS = ("C5", "C6", "C7", "C8", "T1")   # P ch. 3
FIBRES = ("ia", "ii", "ib")
MACAQUE_ARM_TEST = (Path(__file__).resolve().parents[1] / "ros2_ws" / "src" / "neuromuscular_bringup"
                    / "test" / "test_macaque_arm.py")


def graph_bag(runs, name: str):
    return open_bag(runs.get(name, scenario=name) / "bag")


@pytest.mark.parametrize("name", SCENARIOS + ["arm-elbow-validation", "arm-stretch-reflex"])
def test_the_bag_holds_every_joint_muscle_fibre_type_and_segment(runs, name):
    s = load_scenario(name)
    bag = graph_bag(runs, name)
    steps = int(round(s.duration / s.step_size)) + 1
    js = read_joint_states(bag, topics.JOINT_STATES)
    assert js.names == s.body.joint_names and len(js.stamps_ns) == steps
    muscles = s.body.muscle_names
    for topic, fields in ((topics.MUSCLE_STATE, ("force", "activation", "fibre_length",
                                                 "fibre_velocity")),
                          (topics.MUSCLE_KINEMATICS, ("length", "velocity")),
                          (topics.AFFERENT_RATES, FIBRES)):
        series = read_arrays(bag, topic)
        assert series.entities == muscles, topic
        assert set(fields) <= set(series.fields), topic
        assert np.all(np.isfinite(series.values)), topic
        assert len(series.stamps_ns) >= steps - 1, topic
    rates = read_arrays(bag, topics.AFFERENT_RATES)
    assert np.all(rates.values >= 0.0)                       # P 3.4: clipped at 0
    spinal = read_arrays(bag, topics.SPINAL_ACTIVITY)
    assert spinal.entities == SEGMENTS and spinal.fields == FIBRES
    assert np.all(spinal.values.max(axis=0) > 0.0)           # every segment map active
    state = read_arrays(bag, topics.MUSCLE_STATE)
    force = state.values[:, :, state.fields.index("force")]
    if name in SCENARIOS:   # driven by excitations: every MTU pulls at some time (in the
        # relaxed elbow-validation and stretch-reflex runs a slack MTU pulls nothing)
        assert np.all(force.max(axis=0) > 0.0)
    assert np.all(force >= 0.0)


def test_the_macaque_reach_keeps_fibre_lengths_in_the_operating_range(runs):
    """Issue 7 / P ch. 4 footnote: every MTU of macaque-arm keeps l̃M in [0.6, 1.4] over the
    built-in reach, except the muscles test_macaque_arm.OUTSIDE_BAND documents (no tendon
    slack length fits their excursion); of those, at most anconeus and pectoralis_sup leave
    it on this reach (measured: anconeus 0.50-1.57, pectoralis_sup 0.59-0.79)."""
    spec = importlib.util.spec_from_file_location("test_macaque_arm", MACAQUE_ARM_TEST)
    documented = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(documented)
    OUTSIDE_BAND = documented.OUTSIDE_BAND
    s = load_scenario("arm-excitation")
    assert s.body.name == "macaque-arm"
    state = read_arrays(graph_bag(runs, "arm-excitation"), topics.MUSCLE_STATE)
    norm = (state.values[:, :, state.fields.index("fibre_length")]
            / state.values[:, :, state.fields.index("optimal_length")])
    outside = {m for i, m in enumerate(state.entities)
               if norm[:, i].min() < 0.6 or norm[:, i].max() > 1.4}
    assert outside <= set(OUTSIDE_BAND), outside - set(OUTSIDE_BAND)


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_excitations_sent_are_the_files_at_every_step(runs, name):
    s = load_scenario(name)
    course = read_excitation_course(find_excitation_file(
        s.parameters["cns_controller"]["excitation_file"])).for_muscles(s.body.muscle_names)
    command = read_arrays(graph_bag(runs, name), topics.CNS_COMMAND)
    u = command.values[:, :, command.fields.index("alpha_drive")]
    expected = np.array([course.at(t) for t in command.times_s])
    # interpolation at a stamp rounded to ns: ≤ 1e-9 s × slope ≤ 30/s, so 1e-12 is ample
    np.testing.assert_allclose(u, expected, rtol=0.0, atol=1e-12)
    at_samples = np.searchsorted(command.times_s, course.times - 1e-9)
    np.testing.assert_allclose(u[at_samples], course.values, rtol=0.0, atol=1e-12)


def test_a_recorded_command_drives_a_run_exactly_as_the_file_did(runs):
    """arm26: the graph bag's /cns/command as excitation_file reproduces the run bit for bit."""
    bag_path = runs.get("arm26-excitation", scenario="arm26-excitation") / "bag"
    replay = run_inprocess(load_scenario("arm26-excitation", overrides=[
        f"cns_controller.excitation_file={bag_path}"]))
    bag = open_bag(bag_path)
    for topic in (topics.CNS_COMMAND, topics.MUSCLE_STATE):
        np.testing.assert_array_equal(replay.arrays(topic).values, read_arrays(bag, topic).values)
    np.testing.assert_array_equal(replay.joints().position,
                                  read_joint_states(bag, topics.JOINT_STATES).position)


ARM_FIGURES = {"angle_velocity.png", "muscle_forces.png", "spinal_map.png", "afferents.png",
               "activations.png", "fibre_lengths.png", "muscle_torques.png",
               "muscle_lengths.png"}


@pytest.mark.parametrize("name, extra", [("arm-excitation", {"afferent_maps.png"}),
                                         ("arm26-excitation", set())])
def test_the_report_draws_the_arm_figures(runs, name, extra, tmp_path: Path):
    """Heat maps per muscle only where lines would be too many (39 muscles, not 6)."""
    written = report.write_report(graph_bag(runs, name), tmp_path)
    assert ARM_FIGURES | extra <= {p.name for p in written}
    assert ("afferent_maps.png" in {p.name for p in written}) == bool(extra)
