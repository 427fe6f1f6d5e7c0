"""report and summary of a motion-capture loop's bag (P 2.2-2.3): a synthetic bag with
q⁰ (/reference/joint_states), q¹ (/joint_states), /mocap/markers, /mocap/emg (raw 2 kHz EMG
with known delays to the activations), /muscle/state, /muscle/joint_torques and
/cns/reserve_torques; q̃¹ from a second bag. The report must add the loop figures, the
summary the EMG table (peak and lag per EMG'd muscle), the reserve use and the tracking."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from neuromuscular_bringup import report
from neuromuscular_bringup.bag_io import BagWriter
from neuromuscular_bringup.cli import main
from neuromuscular_bringup.summary import summarize
from neuromuscular_common import topics
from neuromuscular_common.joint_state import to_joint_state
from neuromuscular_common.stamped_array import to_message

JS, ARR = topics.JOINT_STATE_TYPE, topics.ARRAY_TYPE
DURATION = 2.0
PLANT_NS, MARKER_NS, EMG_NS = 1_000_000, 10_000_000, 500_000    # 1 kHz, 100 Hz, 2 kHz
JOINTS = ("shoulder_flexion", "elbow_flexion", "wrist_flexion")
MUSCLES = ("bicep_lh", "bicep_sh", "deltoid_ant", "tricep_lon")
F_MAX = np.array([129.0, 39.0, 45.0, 243.0])          # P Table 2.5
CHANNELS = ("Delt_ant.EMG1", "Biceps.EMG4", "Trap_sup.EMG6")
#: the activation of each EMG'd muscle comes this much after its EMG (s): the lags to recover
LAGS = {"Delt_ant.EMG1": 0.07, "Biceps.EMG4": 0.04}
CENTRES = {"Delt_ant.EMG1": 0.7, "Biceps.EMG4": 1.1, "Trap_sup.EMG6": 0.9}
LOOP_FIGURES = ["joint_loop.png", "activations_filtered.png", "reserve_torques.png",
                "emg_activation.png", "emg_xcorr.png"]


def burst(t, centre, width=0.12):
    return np.exp(-0.5 * ((np.asarray(t) - centre) / width) ** 2)


def q0(t: float) -> np.ndarray:
    """IK angles: a sigmoidal shoulder and elbow flexion (P Appendix C), wrist still, rad."""
    s = 1.0 / (1.0 + np.exp(-(t - 1.0) / 0.08))
    return np.array([0.2 + 0.6 * s, 1.2 + 0.5 * s, 0.0])


def activations(t: float) -> np.ndarray:
    """Each EMG'd muscle's activation bursts LAGS later than its EMG; tricep tonic."""
    d, b = CENTRES["Delt_ant.EMG1"] + LAGS["Delt_ant.EMG1"], CENTRES["Biceps.EMG4"] + LAGS["Biceps.EMG4"]
    return np.array([0.02 + 0.5 * burst(t, b), 0.02 + 0.3 * burst(t, b),
                     0.02 + 0.6 * burst(t, d), 0.05])


def write_loop_bag(path: Path, forward_topic: bool = False) -> Path:
    rng = np.random.default_rng(11)
    names = list(JOINTS)
    bag_topics = {topics.JOINT_STATES: JS, topics.REFERENCE_JOINT_STATES: JS,
                  topics.MUSCLE_STATE: ARR, topics.MUSCLE_JOINT_TORQUES: JS,
                  topics.CNS_RESERVE_TORQUES: JS, topics.MOCAP_MARKERS: ARR,
                  topics.MOCAP_EMG: ARR}
    if forward_topic:
        bag_topics[topics.FORWARD_JOINT_STATES] = JS
    with BagWriter(path, bag_topics) as w:
        for k in range(int(DURATION * 1e9 / EMG_NS) + 1):          # 2 kHz raw EMG
            stamp = k * EMG_NS
            t = stamp * 1e-9
            raw = [(0.05 + burst(t, CENTRES[c])) * rng.standard_normal() * 1e-3 for c in CHANNELS]
            w.write(topics.MOCAP_EMG, stamp, serialize_message(
                to_message(stamp, CHANNELS, ("emg",), np.array(raw)[:, None])))
        for k in range(int(DURATION * 1e9 / MARKER_NS) + 1):       # 100 Hz markers
            stamp = k * MARKER_NS
            w.write(topics.MOCAP_MARKERS, stamp, serialize_message(
                to_message(stamp, ("shoulder", "elbow"), ("x", "y", "z"), np.zeros((2, 3)))))
        for k in range(int(DURATION * 1e9 / PLANT_NS) + 1):        # the 1 kHz loop
            stamp = k * PLANT_NS
            t = stamp * 1e-9
            ref = q0(t)
            q1 = q0(t - 0.02) + np.array([0.01, -0.01, 0.0])       # tracks 20 ms late
            a = activations(t)
            state = np.column_stack([F_MAX * a, a, np.full(4, 0.05), np.zeros(4),
                                     np.full(4, 0.05), F_MAX, a])
            tau_m = np.array([2.0 * np.sin(3 * t), 1.0 + np.cos(2 * t), 0.2 * np.sin(t)])
            tau_r = np.array([0.05, -0.3 * np.sin(3 * t), 0.0])    # elbow beyond 10 %
            w.write(topics.REFERENCE_JOINT_STATES, stamp, serialize_message(
                to_joint_state(stamp, names, ref, np.zeros(3), np.zeros(3))))
            w.write(topics.JOINT_STATES, stamp, serialize_message(
                to_joint_state(stamp, names, q1, np.zeros(3), tau_m + tau_r)))
            w.write(topics.MUSCLE_STATE, stamp, serialize_message(to_message(
                stamp, MUSCLES, ("force", "activation", "fibre_length", "fibre_velocity",
                                 "optimal_length", "max_isometric_force", "drive"), state)))
            w.write(topics.MUSCLE_JOINT_TORQUES, stamp, serialize_message(
                to_joint_state(stamp, names, [], [], tau_m)))
            w.write(topics.CNS_RESERVE_TORQUES, stamp, serialize_message(
                to_joint_state(stamp, names, [], [], tau_r)))
            if forward_topic:
                w.write(topics.FORWARD_JOINT_STATES, stamp, serialize_message(
                    to_joint_state(stamp, names, q1 + 0.02, np.zeros(3), np.zeros(3))))
    return path


def write_forward_bag(path: Path) -> Path:
    """The forward-dynamics run: q̃¹ = q¹ + 0.02 rad on the shoulder (its /joint_states)."""
    with BagWriter(path, {topics.JOINT_STATES: JS}) as w:
        for k in range(int(DURATION * 1e9 / PLANT_NS) + 1):
            stamp = k * PLANT_NS
            t = stamp * 1e-9
            q = q0(t - 0.02) + np.array([0.03, -0.01, 0.0])
            w.write(topics.JOINT_STATES, stamp, serialize_message(
                to_joint_state(stamp, list(JOINTS), q, np.zeros(3), np.zeros(3))))
    return path


@pytest.fixture(scope="module")
def loop_bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    base = tmp_path_factory.mktemp("loop")
    return {"loop": write_loop_bag(base / "loop"), "forward": write_forward_bag(base / "fwd")}


def test_the_report_adds_the_loop_figures(loop_bags, tmp_path) -> None:
    """The loop's five figures after the existing ones chosen by the same topics
    (angle_velocity, muscle_forces, muscle_torques); each a PNG of > 10 kB."""
    written = report.write_report(loop_bags["loop"], tmp_path / "r", forward=loop_bags["forward"])
    names = [p.name for p in written]
    assert names == ["angle_velocity.png", "muscle_forces.png", "muscle_torques.png",
                     *LOOP_FIGURES]
    for p in written:
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, p


def test_no_loop_figures_without_the_loop_topics(tmp_path) -> None:
    """A bag with a reference and muscle activations but none of the loop's topics (an
    arm-excitation or forearm run) gets none of the loop figures."""
    bag = tmp_path / "plain"
    with BagWriter(bag, {topics.JOINT_STATES: JS, topics.REFERENCE_JOINT_STATES: JS,
                         topics.MUSCLE_STATE: ARR}) as w:
        for k in range(300):
            stamp = k * PLANT_NS
            a = activations(stamp * 1e-9)
            for topic in (topics.JOINT_STATES, topics.REFERENCE_JOINT_STATES):
                w.write(topic, stamp, serialize_message(
                    to_joint_state(stamp, list(JOINTS), q0(stamp * 1e-9), np.zeros(3),
                                   np.zeros(3))))
            w.write(topics.MUSCLE_STATE, stamp, serialize_message(to_message(
                stamp, MUSCLES, ("force", "activation"), np.column_stack([F_MAX * a, a]))))
    written = report.write_report(bag, tmp_path / "r")
    assert [p.name for p in written] == ["angle_velocity.png", "muscle_forces.png"]


def test_the_summary_gives_each_emg_d_muscle_s_peak_and_lag(loop_bags) -> None:
    """Acceptance of the issue: per EMG'd channel the peak cross-correlation and the lag
    (P 2.22): the synthetic delays 70 ms (deltoid) and 40 ms (biceps) recovered within 10 ms
    (one kinematic sample at 100 Hz), peaks > 0.95; the trapezius (no model muscle) is left
    out. Reserve: the shoulder within 10 %, the elbow not. Tracking: q¹ − q⁰ and q̃¹ − q¹."""
    summary = summarize(loop_bags["loop"], forward=loop_bags["forward"])
    emg = summary.as_dict()["emg_comparison"]
    assert list(emg) == ["Delt_ant.EMG1", "Biceps.EMG4"]
    assert emg["Biceps.EMG4"]["muscles"] == ["bicep_lh", "bicep_sh"]
    for channel, lag in LAGS.items():
        assert emg[channel]["lag_s"] == pytest.approx(lag, abs=0.01), channel
        assert emg[channel]["peak"] > 0.95, channel
        assert abs(emg[channel]["lag_s"]) <= 0.1
    reserve = summary.as_dict()["reserve"]
    assert reserve["shoulder_flexion"]["ratio"] == pytest.approx(0.05 / 2.0, rel=1e-3)
    assert reserve["shoulder_flexion"]["within_limit"] is True
    assert reserve["elbow_flexion"]["within_limit"] is False
    tracking = summary.as_dict()["tracking"]
    assert tracking["wrist_flexion"]["max_abs_q1_minus_q0_deg"] == pytest.approx(0.0, abs=1e-9)
    assert tracking["shoulder_flexion"]["max_abs_q1tilde_minus_q1_deg"] == pytest.approx(
        np.degrees(0.02), rel=1e-6)
    table = summary.table()
    assert "Biceps.EMG4" in table and "lag" in table and "reserve" in table
    json.dumps(summary.as_dict())


def test_a_forward_topic_in_the_bag_is_q_tilde(tmp_path) -> None:
    """/forward/joint_states in the bag itself gives q̃¹ (no second bag needed)."""
    bag = write_loop_bag(tmp_path / "with_fwd", forward_topic=True)
    tracking = summarize(bag).as_dict()["tracking"]
    assert tracking["elbow_flexion"]["max_abs_q1tilde_minus_q1_deg"] == pytest.approx(
        np.degrees(0.02), rel=1e-6)


def test_nmloop_report_with_forward_writes_summary_json(loop_bags, tmp_path, capsys) -> None:
    out = tmp_path / "figs"
    assert main(["report", str(loop_bags["loop"]), "--out", str(out),
                 "--forward", str(loop_bags["forward"])]) == 0
    printed = capsys.readouterr().out
    assert "Delt_ant.EMG1" in printed
    data = json.loads((out / "summary.json").read_text())
    assert data["emg_comparison"]["Biceps.EMG4"]["lag_s"] == pytest.approx(0.04, abs=0.01)
    assert (out / "emg_xcorr.png").exists()
