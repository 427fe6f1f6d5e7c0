"""report_torso: the torso figures from synthetic K ch. 3 and ch. 5 bags (rclpy only serializes)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from neuromuscular_bringup import report, report_torso
from neuromuscular_bringup.bag_io import BagError, BagWriter, open_bag
from neuromuscular_common import topics
from neuromuscular_common.joint_state import to_joint_state
from neuromuscular_common.stamped_array import to_message

STEPS, STEP_NS = 300, 10_000_000  # 3 s at 100 Hz
JOINTS = ("theta1", "theta2", "theta3")
PLANES = ("sagittal", "transversal", "coronal")
MUSCLES = ("rectus_abdominis", "sacrospinalis", "right_lateral_flexor", "left_lateral_flexor",
           "right_transverse", "left_transverse")
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
JS, ARR = topics.JOINT_STATE_TYPE, topics.ARRAY_TYPE
CH3_TOPICS = {topics.JOINT_STATES: JS, topics.CNS_JOINT_TORQUES: JS, topics.PLANT_REACTION: ARR,
              topics.PLANT_CONSTRAINT: ARR, topics.CNS_LYAPUNOV: ARR}
CH5_TOPICS = {topics.JOINT_STATES: JS, topics.MUSCLE_STATE: ARR, topics.REFLEX_DRIVE: ARR,
              topics.CNS_PLANE_CONTROL: ARR, topics.CNS_COMMAND: ARR,
              topics.MUSCLE_KINEMATICS: ARR}
CH3_FIGURES = ["angles.png", "velocities.png", "reactions.png", "torques.png", "lyapunov.png",
               "constraint.png"]
CH5_FIGURES = ["angles.png", "velocities.png", "muscle_forces.png", "spindle_outputs.png",
               "control_inputs.png", "muscle_lengths.png"]


def ch3_step(t: float) -> dict[str, tuple]:
    """Case-3-like (K 3.8): decaying oscillation from [−0.25, 0, 0.3], θ2 pressed on its stop."""
    decay = np.exp(-0.5 * t)
    q = decay * np.array([-0.25 * np.cos(3.6 * t), 0.02 * max(np.sin(4 * t), 0.0),
                          0.3 * np.cos(3.6 * t)])
    qd = decay * np.array([0.9 * np.sin(3.6 * t), 0.08 * np.cos(4 * t), -1.1 * np.sin(3.6 * t)])
    contact = float(np.sin(4 * t) <= 0.0)
    effort = -100 * q - 10 * qd
    return {
        topics.JOINT_STATES: ("js", q, qd, effort),
        topics.CNS_JOINT_TORQUES: ("js", q, qd, effort),
        topics.PLANT_REACTION: (("base",), ("fx", "fy", "fz"),
                                np.array([[30 * qd[0], 402.2 + 50 * decay * np.cos(7 * t),
                                           -30 * qd[2]]])),
        topics.PLANT_CONSTRAINT: (("theta2_stop",), ("torque", "in_contact"),
                                  np.array([[47 * decay * contact, contact]])),
        topics.CNS_LYAPUNOV: (("lyapunov",), ("V", "V_dot"),
                              np.array([[8 * decay**2, -8 * decay**2 * (1 + np.sin(7 * t))]])),
    }


def ch5_step(t: float, muscle_drive: bool = True) -> dict[str, tuple]:
    """Case-1-like (K 5.5): sagittal θ1 0 → 0.2 rad lagging a smooth reference."""
    ref = 0.2 * min(t / 0.5, 1.0) ** 2 * (3 - 2 * min(t / 0.5, 1.0))
    ref_dot = 1.2 * (t / 0.5) * (1 - t / 0.5) if t < 0.5 else 0.0
    q = np.array([0.2 * (1 - np.exp(-2.1 * t) * (1 + 2.1 * t)), 0.0, 0.0])
    qd = np.array([0.2 * 2.1**2 * t * np.exp(-2.1 * t), 0.0, 0.0])
    stretch = 0.14 * np.sin(q[0]) * np.array([-1, 1, 0, 0, 0, 0])
    spindle = 0.1546 * stretch.clip(0)
    alpha = np.array([0.02 + 0.01 * np.exp(-t), 0, 0, 0, 0.001, 0.001])
    force = 8000 * (alpha + spindle) + 38.26 * stretch
    length = np.array([0.33, 0.46, 0.20, 0.20, 0.28, 0.28]) + stretch
    state_fields = ("force", "activation", "fibre_length", "drive")[:4 if muscle_drive else 3]
    state = np.column_stack([force, alpha + spindle, length, alpha + spindle][:len(state_fields)])
    u = np.array([0.03 + 0.04 * (ref - q[0]), 0.0, 0.0])
    return {
        topics.JOINT_STATES: ("js", q, qd, np.zeros(3)),
        topics.MUSCLE_STATE: (MUSCLES, state_fields, state),
        topics.REFLEX_DRIVE: (MUSCLES, ("spindle_output", "reflex_drive"),
                              np.column_stack([spindle, spindle])),
        topics.CNS_PLANE_CONTROL: (PLANES, ("reference_position", "reference_velocity", "bias",
                                            "feedback", "command"),
                                   np.array([[ref, ref_dot, 0.03, u[0] - 0.03, u[0]],
                                             [0.0, 0.0, 0.0, 0.0, 0.0],
                                             [0.0, 0.0, 0.0, 0.0, 0.0]])),
        topics.CNS_COMMAND: (MUSCLES, ("alpha_drive", "stiffness", "static_gain",
                                       "dynamic_gain", "delayed_gain"),
                             np.column_stack([alpha, np.full(6, 38.26), np.full(6, 0.1546),
                                              np.full(6, 0.01), np.ones(6)])),
        topics.MUSCLE_KINEMATICS: (MUSCLES, ("length", "velocity", "stretch",
                                             "stretch_velocity"),
                                   np.column_stack([length, np.zeros(6), stretch, np.zeros(6)])),
    }


def write_bag(path: Path, bag_topics: dict[str, str], step, **kwargs) -> Path:
    with BagWriter(path, bag_topics, storage="mcap") as writer:
        for k in range(STEPS):
            stamp = k * STEP_NS
            for topic, sample in step(stamp * 1e-9, **kwargs).items():
                if topic not in bag_topics:
                    continue
                if sample[0] == "js":
                    message = to_joint_state(stamp, list(JOINTS), *sample[1:])
                else:
                    message = to_message(stamp, *sample)
                writer.write(topic, stamp, serialize_message(message))
    return path


@pytest.fixture(scope="module")
def ch3_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_bag(tmp_path_factory.mktemp("bags") / "torso_hard", CH3_TOPICS, ch3_step)


@pytest.fixture(scope="module")
def ch5_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_bag(tmp_path_factory.mktemp("bags") / "torso_sagittal", CH5_TOPICS, ch5_step)


def check_png(path: Path) -> None:
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE, path
    assert len(data) > 10_000, f"{path}: only {len(data)} bytes"


def check_report(written: list[Path], out: Path, expected: list[str]) -> None:
    assert [p.name for p in written] == expected
    assert sorted(p.name for p in out.iterdir()) == sorted(expected)
    for path in written:
        assert path.parent == out
        check_png(path)


def test_chapter3_bag(ch3_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    written = report_torso.write_torso_report(ch3_bag, tmp_path / "out")
    check_report(written, tmp_path / "out", CH3_FIGURES)
    assert "skipping" not in capsys.readouterr().err  # muscle figures: not in a ch. 3 graph


def test_chapter5_bag(ch5_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                      monkeypatch: pytest.MonkeyPatch) -> None:
    """Also: an opened BagContents is accepted, and long series are plotted with a stride."""
    monkeypatch.setattr(report, "MAX_POINTS", 100)   # 300 samples -> stride 3
    written = report_torso.write_torso_report(open_bag(ch5_bag), tmp_path / "out", weight=400.0)
    check_report(written, tmp_path / "out", CH5_FIGURES)
    err = capsys.readouterr().err
    assert "skipping" not in err and "without the α inputs" not in err


def test_a_recorded_but_empty_topic_is_reported(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    """A partial bag: the topic was recorded (it is in the bag) but holds no message."""
    def no_lyapunov(t: float) -> dict[str, tuple]:
        step = ch3_step(t)
        del step[topics.CNS_LYAPUNOV]
        return step

    written = report_torso.write_torso_report(write_bag(tmp_path / "partial", CH3_TOPICS,
                                                        no_lyapunov), tmp_path / "out")
    assert "lyapunov.png" not in [p.name for p in written]
    assert f"no messages on {topics.CNS_LYAPUNOV}; skipping lyapunov.png" in capsys.readouterr().err


def test_alpha_inputs_from_command_and_reflex_without_muscle_state(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "no_state", {t: m for t, m in CH5_TOPICS.items()
                                            if t != topics.MUSCLE_STATE}, ch5_step)
    written = report_torso.write_torso_report(bag, tmp_path / "out")
    assert [p.name for p in written] == [f for f in CH5_FIGURES if f != "muscle_forces.png"]
    other = report_torso.write_torso_report(
        write_bag(tmp_path / "no_drive", CH5_TOPICS, ch5_step, muscle_drive=False),
        tmp_path / "out2")
    assert [p.name for p in other] == CH5_FIGURES
    for path in written + other:
        check_png(path)


def test_control_inputs_without_alpha_sources_warns(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    bag = write_bag(tmp_path / "planes_only", {topics.JOINT_STATES: JS,
                                               topics.CNS_PLANE_CONTROL: ARR}, ch5_step)
    written = report_torso.write_torso_report(bag, tmp_path / "out")
    assert [p.name for p in written] == ["angles.png", "velocities.png", "control_inputs.png"]
    check_png(written[-1])
    assert "control_inputs.png drawn without the α inputs" in capsys.readouterr().err


def test_stop_never_in_contact_skips_constraint(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    def free(t: float) -> dict[str, tuple]:
        step = ch3_step(t)
        step[topics.PLANT_CONSTRAINT] = (("theta2_stop",), ("torque", "in_contact"),
                                         np.zeros((1, 2)))
        return step

    written = report_torso.write_torso_report(write_bag(tmp_path / "soft", CH3_TOPICS, free),
                                              tmp_path / "out")
    assert [p.name for p in written] == [f for f in CH3_FIGURES if f != "constraint.png"]
    assert "constraint.png" not in capsys.readouterr().err  # a stop that never engaged: no figure


def test_default_weight_is_table_3_1() -> None:
    assert report_torso.default_weight() == pytest.approx(41.0 * 9.81)


def test_missing_joint_states_raises_naming_bag_and_topic(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "no_joints", {t: m for t, m in CH3_TOPICS.items()
                                             if t != topics.JOINT_STATES}, ch3_step)
    with pytest.raises(BagError, match="/joint_states") as info:
        report_torso.write_torso_report(bag, tmp_path / "out")
    assert str(bag) in str(info.value)
    assert not (tmp_path / "out").exists()
