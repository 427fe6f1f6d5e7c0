"""report and summary: the figures and the summary of synthetic bags (rclpy only serializes).

Three kinds of bag, each holding the topics of one kind of graph: a forearm-like run (K 4.4
case 1-4: one joint, two muscles, spinal map), a K ch. 3-like torso run (torque-driven,
reaction, hard stop, Lyapunov) and a K ch. 5-like torso run (six muscles, plane control).
The report and the summary must pick their figures and sections from what each bag holds.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from neuromuscular_bringup import report
from neuromuscular_bringup.bag_io import BagError, BagWriter, open_bag
from neuromuscular_bringup.summary import summarize
from neuromuscular_common import topics
from neuromuscular_common.joint_state import to_joint_state
from neuromuscular_common.stamped_array import to_message

STEP_NS = 10_000_000  # 100 Hz
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
JS, ARR = topics.JOINT_STATE_TYPE, topics.ARRAY_TYPE

# ----------------------------------------------------------------------------- forearm-like
FOREARM_STEPS = 200  # 2 s
MUSCLES, SEGMENTS, JOINT = ("biceps", "triceps"), ("C5", "C6", "C7", "C8", "T1"), ("elbow",)
FOREARM_FIGURES = ["angle_velocity.png", "muscle_forces.png", "spindle_output.png",
                   "velocity_gain.png", "delayed_spindle.png", "spinal_map.png", "afferents.png"]
FOREARM_TOPICS = {topics.JOINT_STATES: JS, topics.REFERENCE_JOINT_STATES: JS,
                  topics.MUSCLE_STATE: ARR, topics.REFLEX_DRIVE: ARR, topics.CNS_COMMAND: ARR,
                  topics.AFFERENT_RATES: ARR, topics.SPINAL_ACTIVITY: ARR}
WEIGHTS = np.array([[.2016, .4651, .2523, .0808, 0.0], [.0054, .0475, .2608, .5331, .1498]])

# ----------------------------------------------------------------------------- torso-like
TORSO_STEPS = 300  # 3 s
JOINTS = ("theta1", "theta2", "theta3")
PLANES = ("sagittal", "transversal", "coronal")
TORSO_MUSCLES = ("rectus_abdominis", "sacrospinalis", "right_lateral_flexor",
                 "left_lateral_flexor", "right_transverse", "left_transverse")
CH3_TOPICS = {topics.JOINT_STATES: JS, topics.CNS_JOINT_TORQUES: JS, topics.PLANT_REACTION: ARR,
              topics.PLANT_CONSTRAINT: ARR, topics.CNS_LYAPUNOV: ARR}
CH5_TOPICS = {topics.JOINT_STATES: JS, topics.MUSCLE_STATE: ARR, topics.REFLEX_DRIVE: ARR,
              topics.CNS_PLANE_CONTROL: ARR, topics.CNS_COMMAND: ARR,
              topics.MUSCLE_KINEMATICS: ARR}
CH3_FIGURES = ["angle_velocity.png", "reactions.png", "torques.png", "lyapunov.png",
               "constraint.png"]
CH5_FIGURES = ["angle_velocity.png", "muscle_forces.png", "spindle_output.png",
               "control_inputs.png", "muscle_lengths.png"]


def elbow_angle(t: float) -> float:
    """Critically damped rise 0 -> 0.2 rad (case 1 of K 4.4), 0 before the onset."""
    return 0.2 * (1 - np.exp(-3 * t) * (1 + 3 * t)) if t >= 0 else 0.0


def forearm_step(t: float, delayed: bool = True) -> dict[str, tuple]:
    """Step at t of a case-1-like run (case-4-like delay and amplification if ``delayed``):
    topic -> ("js", q, q̇, effort) or (entities, fields, values); triceps spindle silent."""
    theta = elbow_angle(t)
    x = 0.05 * np.sin(theta)                               # flexor stretch, m
    ms = np.array([0.22 * x, 0.0])
    delay_out = np.array([0.22 * 0.05 * np.sin(elbow_angle(t - 0.05)), 0.0]) if delayed else ms
    gain = 1 + 2 * np.exp(-t / 0.2) if delayed else 1.0
    bsp = min(0.01 * np.exp(t / 0.4), 1.4) if delayed else 0.2
    force = np.array([18 * theta / 0.2, 2 + 8 * np.exp(-2 * t)])
    activation = force / 8000
    state = np.column_stack([force, activation, [0.1157 + x, 0.134 - x], [0.01, -0.01],
                             [0.1157, 0.134], [8000, 8000], activation])
    rates = {"ia": 20 + 2000 * ms, "ii": 10 + 13.5 * 1e3 * np.array([x, -x]).clip(0),
             "ib": 333 * force / 8000}
    return {
        topics.JOINT_STATES: ("js", [theta], [0.2 * 9 * t * np.exp(-3 * t)], [0.0]),
        topics.REFERENCE_JOINT_STATES: ("js", [0.2], [0.0], [0.0]),
        topics.MUSCLE_STATE: (MUSCLES, ("force", "activation", "fibre_length", "fibre_velocity",
                                        "optimal_length", "max_isometric_force", "drive"), state),
        topics.REFLEX_DRIVE: (MUSCLES, ("spindle_output", "delayed_output", "amplified_output",
                                        "reflex_drive"),
                              np.column_stack([ms, delay_out, delay_out * gain, ms - ms[::-1]])),
        topics.CNS_COMMAND: (MUSCLES, ("alpha_drive", "stiffness", "static_gain", "dynamic_gain",
                                       "delayed_gain"),
                             np.tile([0.002, 35.0, 0.2223, bsp, gain], (2, 1))),
        topics.AFFERENT_RATES: (MUSCLES, ("ia", "ii", "ib"),
                                np.column_stack([rates[k] for k in ("ia", "ii", "ib")])),
        topics.SPINAL_ACTIVITY: (SEGMENTS, ("ia", "ii", "ib"),
                                 np.column_stack([WEIGHTS.T @ rates[k] / WEIGHTS.sum(axis=0)
                                                  for k in ("ia", "ii", "ib")])),
    }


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
        topics.MUSCLE_STATE: (TORSO_MUSCLES, state_fields, state),
        topics.REFLEX_DRIVE: (TORSO_MUSCLES, ("spindle_output", "reflex_drive"),
                              np.column_stack([spindle, spindle])),
        topics.CNS_PLANE_CONTROL: (PLANES, ("reference_position", "reference_velocity", "bias",
                                            "feedback", "command"),
                                   np.array([[ref, ref_dot, 0.03, u[0] - 0.03, u[0]],
                                             [0.0, 0.0, 0.0, 0.0, 0.0],
                                             [0.0, 0.0, 0.0, 0.0, 0.0]])),
        topics.CNS_COMMAND: (TORSO_MUSCLES, ("alpha_drive", "stiffness", "static_gain",
                                             "dynamic_gain", "delayed_gain"),
                             np.column_stack([alpha, np.full(6, 38.26), np.full(6, 0.1546),
                                              np.full(6, 0.01), np.ones(6)])),
        topics.MUSCLE_KINEMATICS: (TORSO_MUSCLES, ("length", "velocity", "stretch",
                                                   "stretch_velocity"),
                                   np.column_stack([length, np.zeros(6), stretch, np.zeros(6)])),
    }


#: kind of bag -> (step, joint names, steps, topics)
KINDS = {"forearm": (forearm_step, JOINT, FOREARM_STEPS, FOREARM_TOPICS),
         "ch3": (ch3_step, JOINTS, TORSO_STEPS, CH3_TOPICS),
         "ch5": (ch5_step, JOINTS, TORSO_STEPS, CH5_TOPICS)}


def write_bag(path: Path, kind: str, drop: tuple[str, ...] = (), empty: tuple[str, ...] = (),
              step=None, add: dict[str, str] | None = None, **kwargs) -> Path:
    """A bag of ``kind`` without the ``drop`` topics, with the ``add`` ones and with the
    ``empty`` ones recorded but holding no message; ``step`` replaces the kind's step."""
    default_step, joints, steps, kind_topics = KINDS[kind]
    bag_topics = {t: m for t, m in {**kind_topics, **(add or {})}.items() if t not in drop}
    with BagWriter(path, bag_topics, storage="mcap") as writer:
        for k in range(steps):
            stamp = k * STEP_NS
            for topic, sample in (step or default_step)(stamp * 1e-9, **kwargs).items():
                if topic not in bag_topics or topic in empty:
                    continue
                if sample[0] == "js":
                    message = to_joint_state(stamp, list(joints), *sample[1:])
                else:
                    message = to_message(stamp, *sample)
                writer.write(topic, stamp, serialize_message(message))
    return path


@pytest.fixture(scope="module")
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    base = tmp_path_factory.mktemp("bags")
    return {kind: write_bag(base / kind, kind) for kind in KINDS}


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


# ============================================================================= report

def test_forearm_bag_writes_every_figure(bags: dict[str, Path], tmp_path: Path) -> None:
    written = report.write_report(bags["forearm"], tmp_path / "report")
    check_report(written, tmp_path / "report", FOREARM_FIGURES)


def test_chapter3_bag(bags: dict[str, Path], tmp_path: Path,
                      capsys: pytest.CaptureFixture[str]) -> None:
    written = report.write_report(bags["ch3"], tmp_path / "out")
    check_report(written, tmp_path / "out", CH3_FIGURES)
    assert "warning" not in capsys.readouterr().err  # muscle figures: not in a ch. 3 graph


def test_chapter5_bag(bags: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str],
                      monkeypatch: pytest.MonkeyPatch) -> None:
    """Also: an opened BagContents is accepted, and long series are plotted with a stride;
    a constant Bsp and an undelayed, unamplified spindle draw no velocity-gain or delay figure."""
    monkeypatch.setattr(report, "MAX_POINTS", 100)   # 300 samples -> stride 3
    assert report._stride(TORSO_STEPS) == 3
    written = report.write_report(open_bag(bags["ch5"]), tmp_path / "out")
    check_report(written, tmp_path / "out", CH5_FIGURES)
    err = capsys.readouterr().err
    assert "warning" not in err and "without the α inputs" not in err


def test_a_recorded_but_empty_topic_is_reported(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str],
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    """A partial bag: a topic was recorded (it is in the bag) but holds no message; its figure
    alone is skipped, with a warning. Also: an opened bag, a stride."""
    monkeypatch.setattr(report, "MAX_POINTS", 40)   # 200 samples -> stride 5
    assert report._stride(FOREARM_STEPS) == 5
    bag = write_bag(tmp_path / "partial", "forearm", empty=(topics.SPINAL_ACTIVITY,))
    written = report.write_report(open_bag(bag), tmp_path / "out")
    check_report(written, tmp_path / "out", [f for f in FOREARM_FIGURES if f != "spinal_map.png"])
    assert (f"warning: {bag}: no messages on {topics.SPINAL_ACTIVITY}; skipping spinal_map.png"
            in capsys.readouterr().err)
    written = report.write_report(write_bag(tmp_path / "ch3", "ch3", empty=(topics.CNS_LYAPUNOV,)),
                                  tmp_path / "out3")
    assert [p.name for p in written] == [f for f in CH3_FIGURES if f != "lyapunov.png"]
    assert f"no messages on {topics.CNS_LYAPUNOV}; skipping lyapunov.png" in capsys.readouterr().err


def test_an_absent_topic_skips_its_figure_silently(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    bag = write_bag(tmp_path / "no_map", "forearm",
                    drop=(topics.SPINAL_ACTIVITY, topics.REFERENCE_JOINT_STATES))
    written = report.write_report(bag, tmp_path / "out")
    check_report(written, tmp_path / "out", [f for f in FOREARM_FIGURES if f != "spinal_map.png"])
    assert capsys.readouterr().err == ""


def test_an_empty_reference_is_reported(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    bag = write_bag(tmp_path / "no_ref", "forearm", empty=(topics.REFERENCE_JOINT_STATES,))
    written = report.write_report(bag, tmp_path / "out")
    assert [p.name for p in written] == FOREARM_FIGURES
    assert "angle_velocity.png drawn without the reference" in capsys.readouterr().err


def test_no_delay_and_constant_bsp_skip_their_figures(tmp_path: Path) -> None:
    """delayed_spindle.png only when the delay or the amplification change the spindle signal,
    velocity_gain.png only when Bsp is programmed (varies)."""
    bag = write_bag(tmp_path / "case1", "forearm", delayed=False)
    written = report.write_report(bag, tmp_path / "out")
    assert [p.name for p in written] == [f for f in FOREARM_FIGURES
                                         if f not in ("velocity_gain.png", "delayed_spindle.png")]


@pytest.mark.parametrize("kind", ["forearm", "ch3"])
def test_missing_joint_states_raises_naming_bag_and_topic(tmp_path: Path, kind: str) -> None:
    bag = write_bag(tmp_path / "no_joints", kind, drop=(topics.JOINT_STATES,))
    for call in (lambda: report.write_report(bag, tmp_path / "out"), lambda: summarize(bag)):
        with pytest.raises(BagError, match="/joint_states") as info:
            call()
        assert str(bag) in str(info.value)
    assert not (tmp_path / "out").exists()
    empty = write_bag(tmp_path / "empty_joints", kind, empty=(topics.JOINT_STATES,))
    with pytest.raises(BagError, match="/joint_states holds no message"):
        report.write_report(empty, tmp_path / "out")


def test_fields_choose_figures_and_a_missing_needed_field_raises(tmp_path: Path) -> None:
    """A topic without a figure's key field (/muscle/state without ``force``) draws no such
    figure; a chosen figure whose topic lacks another field it needs raises, naming it."""
    def bag(name: str, topic: str, entities: tuple[str, ...], fields: tuple[str, ...]) -> Path:
        with BagWriter(tmp_path / name, {topics.JOINT_STATES: JS, topic: ARR}) as writer:
            for k in range(3):
                writer.write(topics.JOINT_STATES, k, serialize_message(
                    to_joint_state(k, list(JOINT), [0.0], [0.0], [0.0])))
                writer.write(topic, k, serialize_message(
                    to_message(k, entities, fields, np.ones((len(entities), len(fields))))))
        return tmp_path / name

    written = report.write_report(bag("no_force", topics.MUSCLE_STATE, MUSCLES, ("activation",)),
                                  tmp_path / "out")
    assert [p.name for p in written] == ["angle_velocity.png"]
    with pytest.raises(BagError, match="no field 'in_contact'"):
        report.write_report(bag("bad_stop", topics.PLANT_CONSTRAINT, ("stop",), ("torque",)),
                            tmp_path / "out")


def test_alpha_inputs_from_command_and_reflex_without_muscle_state(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "no_state", "ch5", drop=(topics.MUSCLE_STATE,))
    written = report.write_report(bag, tmp_path / "out")
    assert [p.name for p in written] == [f for f in CH5_FIGURES if f != "muscle_forces.png"]
    other = report.write_report(write_bag(tmp_path / "no_drive", "ch5", muscle_drive=False),
                                tmp_path / "out2")
    assert [p.name for p in other] == CH5_FIGURES
    for path in written + other:
        check_png(path)


def test_control_inputs_without_alpha_sources_warns(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    bag = write_bag(tmp_path / "planes_only", "ch5",
                    drop=tuple(t for t in CH5_TOPICS
                               if t not in (topics.JOINT_STATES, topics.CNS_PLANE_CONTROL)))
    written = report.write_report(bag, tmp_path / "out")
    assert [p.name for p in written] == ["angle_velocity.png", "control_inputs.png"]
    check_png(written[-1])
    assert "control_inputs.png drawn without the α inputs" in capsys.readouterr().err


def test_stop_never_in_contact_skips_constraint(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    def free(t: float) -> dict[str, tuple]:
        step = ch3_step(t)
        step[topics.PLANT_CONSTRAINT] = (("theta2_stop",), ("torque", "in_contact"),
                                         np.zeros((1, 2)))
        return step

    written = report.write_report(write_bag(tmp_path / "soft", "ch3", step=free),
                                  tmp_path / "out")
    assert [p.name for p in written] == [f for f in CH3_FIGURES if f != "constraint.png"]
    assert "constraint.png" not in capsys.readouterr().err  # a stop that never engaged: no figure


def drawn(monkeypatch: pytest.MonkeyPatch, bag: Path, out: Path) -> dict[str, object]:
    """file -> matplotlib figure of every figure written (as saved, legends included)."""
    figures: dict[str, object] = {}
    save = report._save

    def keep(fig, out_dir, name):
        figures[name] = fig
        return save(fig, out_dir, name)

    monkeypatch.setattr(report, "_save", keep)
    report.write_report(bag, out)
    return figures


def test_reaction_level_line_is_the_final_vertical_reaction(bags: dict[str, Path], tmp_path: Path,
                                                            monkeypatch: pytest.MonkeyPatch
                                                            ) -> None:
    """The dotted level line of reactions.png (the former weight line) is the last fy sample."""
    fig = drawn(monkeypatch, bags["ch3"], tmp_path / "out")["reactions.png"]
    final_fy = ch3_step((TORSO_STEPS - 1) * STEP_NS * 1e-9)[topics.PLANT_REACTION][2][0, 1]
    (level,) = [line for line in fig.axes[0].get_lines() if line.get_label().startswith("final")]
    assert level.get_ydata()[0] == pytest.approx(final_fy)
    assert level.get_label() == f"final fy = {final_fy:.1f} N"


def test_stop_figure_shows_the_joint_named_by_the_stop(bags: dict[str, Path], tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    fig = drawn(monkeypatch, bags["ch3"], tmp_path / "out")["constraint.png"]
    assert [line.get_label() for line in fig.axes[1].get_lines()][0] == "θ2"
    assert "θ2_stop" in fig.axes[0].get_title()


def test_coincident_lines_are_marked(bags: dict[str, Path], tmp_path: Path,
                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """ch. 5 bag: the two lateral flexors keep the same length; the later is labelled ≈."""
    fig = drawn(monkeypatch, bags["ch5"], tmp_path / "out")["muscle_lengths.png"]
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "left_lateral_flexor (≈ right_lateral_flexor)" in labels
    assert fig.get_figwidth() > 8  # six lines: legends outside, the figure widened


# ============================================================================= summary

def test_forearm_summary(bags: dict[str, Path]) -> None:
    """K Table 4.4 columns: final angle, target, overshoot, max velocity, forces, spindles;
    and the peak segment activity."""
    s = summarize(bags["forearm"])
    last = (FOREARM_STEPS - 1) * STEP_NS * 1e-9
    assert s.duration == pytest.approx(last)
    elbow = s.joints["elbow"]
    assert elbow["final_angle"] == pytest.approx(elbow_angle(last))
    assert elbow["target_angle"] == 0.2
    assert elbow["overshoot_percent"] == pytest.approx((elbow_angle(last) - 0.2) / 0.2 * 100)
    assert elbow["max_abs_velocity"] == pytest.approx(0.2 * 3 * np.exp(-1), rel=1e-3)  # t = 1/3
    step = forearm_step(last)
    force, spindle = step[topics.MUSCLE_STATE][2][:, 0], step[topics.REFLEX_DRIVE][2][:, 0]
    for i, muscle in enumerate(MUSCLES):
        assert s.muscles[muscle]["steady_force"] == pytest.approx(force[i])
        assert s.muscles[muscle]["steady_spindle"] == pytest.approx(spindle[i])
        assert "initial_length" not in s.muscles[muscle]  # no /muscle/kinematics
    assert s.muscles["triceps"]["max_force"] == pytest.approx(10.0)  # 2 + 8 at t = 0
    assert s.muscles["triceps"]["max_spindle"] == 0.0
    assert set(s.peak_activity) == {"ia", "ii", "ib"}
    assert s.peak_activity["ii"]["segment"] in SEGMENTS
    table = s.table()
    for text in ("elbow", "+0.2000", "biceps", "triceps", "F ss (N)", "MS max",
                 "peak ia  segment activity", "run 1.990 s"):
        assert text in table
    data = json.loads(json.dumps(s.as_dict()))
    assert set(data) == {"duration", "joints", "muscles", "peak_activity"}


def test_chapter3_summary(bags: dict[str, Path]) -> None:
    s = summarize(bags["ch3"])
    last = (TORSO_STEPS - 1) * STEP_NS * 1e-9
    step = ch3_step(last)
    assert [s.joints[j]["final_angle"] for j in JOINTS] == pytest.approx(
        list(step[topics.JOINT_STATES][1]))
    assert "target_angle" not in s.joints["theta1"]  # no reference in a ch. 3 graph
    assert s.joints["theta2"]["min_angle"] >= 0.0
    assert s.reaction == {"entity": "base", "final": pytest.approx(
        dict(zip(("fx", "fy", "fz"), step[topics.PLANT_REACTION][2][0])))}
    assert s.stop["entity"] == "theta2_stop"
    assert s.stop["max_torque"] == pytest.approx(47.0, rel=0.1)
    assert 0.3 < s.stop["contact_fraction"] < 0.7
    assert s.stop["contact_switches"] == 4  # sin(4t) ≤ 0: off at 0.01 s, on π/4, off π/2, on 3π/4
    assert s.lyapunov["V_initial"] == pytest.approx(8.0)
    assert s.lyapunov["V_final"] == pytest.approx(8 * np.exp(-last))
    assert not s.muscles and not s.peak_activity
    table = s.table()
    for text in ("theta2", "final base reaction fx", "theta2_stop: max stop torque",
                 "contact switches", "V 8.0000 →"):
        assert text in table
    assert set(json.loads(json.dumps(s.as_dict()))) == {"duration", "joints", "reaction", "stop",
                                                        "lyapunov"}


def test_chapter5_summary(bags: dict[str, Path]) -> None:
    s = summarize(bags["ch5"])
    last = (TORSO_STEPS - 1) * STEP_NS * 1e-9
    length = ch5_step(last)[topics.MUSCLE_KINEMATICS][2][:, 0]
    for i, muscle in enumerate(TORSO_MUSCLES):
        assert s.muscles[muscle]["initial_length"] == pytest.approx(
            [0.33, 0.46, 0.20, 0.20, 0.28, 0.28][i])
        assert s.muscles[muscle]["final_length"] == pytest.approx(length[i])
        assert {"max_force", "steady_force", "max_spindle", "steady_spindle"} <= set(
            s.muscles[muscle])
    assert s.reaction is None and s.stop is None and s.lyapunov is None
    assert "L end (m)" in s.table() and "sacrospinalis" in s.table()


def test_summary_target_and_overshoot_per_joint(tmp_path: Path) -> None:
    """With a reference per joint: the target of each joint; no overshoot for a joint the
    reference does not move."""
    def with_reference(t: float) -> dict[str, tuple]:
        step = ch5_step(t)
        step[topics.REFERENCE_JOINT_STATES] = ("js", [0.2, 0.0, 0.0], [0.0] * 3, [0.0] * 3)
        return step

    s = summarize(write_bag(tmp_path / "ref", "ch5", step=with_reference,
                            add={topics.REFERENCE_JOINT_STATES: JS}))
    assert s.joints["theta1"]["target_angle"] == 0.2
    assert s.joints["theta1"]["overshoot_percent"] < 0.0
    assert s.joints["theta2"]["overshoot_percent"] is None
    assert "—" in s.table()
