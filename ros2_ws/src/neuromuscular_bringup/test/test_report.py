"""report: the forearm figures from a synthetic forearm bag (rclpy only serializes messages)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from neuromuscular_bringup import report
from neuromuscular_bringup.bag_io import BagError, BagWriter, open_bag
from neuromuscular_common import topics
from neuromuscular_common.joint_state import to_joint_state
from neuromuscular_common.stamped_array import to_message

STEPS, STEP_NS = 200, 10_000_000  # 2 s at 100 Hz
MUSCLES, SEGMENTS, JOINT = ("biceps", "triceps"), ("C5", "C6", "C7", "C8", "T1"), "elbow"
FIGURES = ["angle_velocity.png", "muscle_forces.png", "spindle_output.png", "velocity_gain.png",
           "delayed_spindle.png", "spinal_map.png", "afferents.png"]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
JS, ARR = topics.JOINT_STATE_TYPE, topics.ARRAY_TYPE
ALL_TOPICS = {topics.JOINT_STATES: JS, topics.REFERENCE_JOINT_STATES: JS,
              topics.MUSCLE_STATE: ARR, topics.REFLEX_DRIVE: ARR, topics.CNS_COMMAND: ARR,
              topics.AFFERENT_RATES: ARR, topics.SPINAL_ACTIVITY: ARR}
WEIGHTS = np.array([[.2016, .4651, .2523, .0808, 0.0], [.0054, .0475, .2608, .5331, .1498]])


def elbow_angle(t: float) -> float:
    """Critically damped rise 0 -> 0.2 rad (case 1 of K 4.4), 0 before the onset."""
    return 0.2 * (1 - np.exp(-3 * t) * (1 + 3 * t)) if t >= 0 else 0.0


def forearm_step(k: int) -> dict[str, tuple[tuple[str, ...], tuple[str, ...], np.ndarray]]:
    """Step k of a case-1-like run: topic -> (entities, fields, values); triceps spindle silent."""
    t = k * STEP_NS * 1e-9
    theta = elbow_angle(t)
    x = 0.05 * np.sin(theta)                               # flexor stretch, m
    ms = np.array([0.22 * x, 0.0])
    delayed = np.array([0.22 * 0.05 * np.sin(elbow_angle(t - 0.05)), 0.0])
    gain = 1 + 2 * np.exp(-t / 0.2)
    force = np.array([18 * theta / 0.2, 2 + 8 * np.exp(-2 * t)])
    activation = force / 8000
    state = np.column_stack([force, activation, [0.1157 + x, 0.134 - x], [0.01, -0.01],
                             [0.1157, 0.134], [8000, 8000], activation])
    rates = {"ia": 20 + 2000 * ms, "ii": 10 + 13.5 * 1e3 * np.array([x, -x]).clip(0),
             "ib": 333 * force / 8000}
    steps = {
        topics.MUSCLE_STATE: (MUSCLES, ("force", "activation", "fibre_length", "fibre_velocity",
                                        "optimal_length", "max_isometric_force", "drive"), state),
        topics.REFLEX_DRIVE: (MUSCLES, ("spindle_output", "delayed_output", "amplified_output",
                                        "reflex_drive"),
                              np.column_stack([ms, delayed, delayed * gain, ms - ms[::-1]])),
        topics.CNS_COMMAND: (MUSCLES, ("alpha_drive", "stiffness", "static_gain", "dynamic_gain",
                                       "delayed_gain"),
                             np.tile([0.002, 35.0, 0.2223, min(0.01 * np.exp(t / 0.4), 1.4), gain],
                                     (2, 1))),
        topics.AFFERENT_RATES: (MUSCLES, ("ia", "ii", "ib"),
                                np.column_stack([rates[k] for k in ("ia", "ii", "ib")])),
        topics.SPINAL_ACTIVITY: (SEGMENTS, ("ia", "ii", "ib"),
                                 np.column_stack([WEIGHTS.T @ rates[k] / WEIGHTS.sum(axis=0)
                                                  for k in ("ia", "ii", "ib")])),
    }
    return steps


def write_forearm_bag(path: Path, drop: tuple[str, ...] = ()) -> Path:
    bag_topics = {t: m for t, m in ALL_TOPICS.items() if t not in drop}
    with BagWriter(path, bag_topics, storage="mcap") as writer:
        for k in range(STEPS):
            stamp = k * STEP_NS
            t = k * STEP_NS * 1e-9
            velocity = 0.2 * 9 * t * np.exp(-3 * t)
            joints = {topics.JOINT_STATES: ([elbow_angle(t)], [velocity], [0.0]),
                      topics.REFERENCE_JOINT_STATES: ([0.2], [0.0], [0.0])}
            for topic, (q, v, e) in joints.items():
                if topic in bag_topics:
                    writer.write(topic, stamp, serialize_message(
                        to_joint_state(stamp, [JOINT], q, v, e)))
            for topic, (entities, fields, values) in forearm_step(k).items():
                if topic in bag_topics:
                    writer.write(topic, stamp, serialize_message(
                        to_message(stamp, entities, fields, values)))
    return path


@pytest.fixture(scope="module")
def forearm_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_forearm_bag(tmp_path_factory.mktemp("bags") / "forearm")


def check_png(path: Path) -> None:
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE, path
    assert len(data) > 10_000, f"{path}: only {len(data)} bytes"


def test_full_bag_writes_every_figure(forearm_bag: Path, tmp_path: Path) -> None:
    written = report.write_forearm_report(forearm_bag, tmp_path / "report")
    assert [p.name for p in written] == FIGURES
    for path in written:
        assert path.parent == tmp_path / "report"
        check_png(path)


def test_partial_bag_skips_only_the_missing_figures(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str],
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """Also: an opened BagContents is accepted, and long series are plotted with a stride."""
    monkeypatch.setattr(report, "MAX_POINTS", 40)   # 200 samples -> stride 5
    assert report._stride(STEPS) == 5
    bag = write_forearm_bag(tmp_path / "partial", drop=(topics.SPINAL_ACTIVITY,))
    written = report.write_forearm_report(open_bag(bag), tmp_path / "out")
    assert [p.name for p in written] == [f for f in FIGURES if f != "spinal_map.png"]
    for path in written:
        check_png(path)
    assert not (tmp_path / "out" / "spinal_map.png").exists()
    err = capsys.readouterr().err
    assert "warning" in err and "/spinal/activity" in err and "spinal_map.png" in err


def test_missing_joint_states_raises_naming_bag_and_topic(tmp_path: Path) -> None:
    bag = write_forearm_bag(tmp_path / "no_joints", drop=(topics.JOINT_STATES,))
    with pytest.raises(BagError, match="/joint_states") as info:
        report.write_forearm_report(bag, tmp_path / "out")
    assert str(bag) in str(info.value)
    assert not (tmp_path / "out").exists()


def test_missing_field_raises(tmp_path: Path) -> None:
    path = tmp_path / "bad"
    with BagWriter(path, {topics.JOINT_STATES: JS, topics.MUSCLE_STATE: ARR}) as writer:
        for k in range(3):
            writer.write(topics.JOINT_STATES, k, serialize_message(
                to_joint_state(k, [JOINT], [0.0], [0.0], [0.0])))
            writer.write(topics.MUSCLE_STATE, k, serialize_message(
                to_message(k, MUSCLES, ("activation",), np.zeros((2, 1)))))
    with pytest.raises(BagError, match="no field 'force'"):
        report.write_forearm_report(path, tmp_path / "out")
