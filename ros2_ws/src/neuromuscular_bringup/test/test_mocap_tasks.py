"""Generated macaque tasks (issue "From motion capture to spinal maps", item 2; P Appendix C).

Acceptance "Generated macaque markers": IK (P 2.14) on the generated markers, after
``nmloop import`` (TRC → Vicon frame back to the model frame, P 2.12-2.13, gaps filled),
recovers the generating angles to < 0.5° RMS per joint without noise, and < 2° RMS per joint
with the default noise (σ = 0.5 mm per axis, 3 gaps of 5 frames) once the IK angles are
low-passed at 6 Hz, zero phase, as the chain does before muscle control (P 2.3.3, P 2.2).
Measured (seed 0): without noise ≤ 1e-4° (the TRC's 1e-6 mm); with the default noise, raw
0.09-0.23° at the shoulder and elbow but 2.2° at the radial pronation and 1.0° at the wrist
(markers 1-2 cm from those axes), filtered ≤ 0.95°. The filter alone moves the noise-free
angles by ≤ 0.03° RMS.
Other tolerances: the shipped files are a fresh generate + import to 1e-5 mm (the TRC's 6
decimals) and 1e-9 m; at a phase boundary a joint is within 5 % of its largest change of the
plan's angle (a sigmoid is at 5 % / 95 % of its change at its window's ends; its neighbours'
tails add < 2 %); a gap filled by the importer's spline is within 0.05 mm of the motion
without noise (measured ≤ 0.008 mm over seeds 0-4), within 3 mm with the default noise (the
spline interpolates noisy knots: the 3D noise norm is ≈ 0.8 mm; measured ≤ 2.3 mm).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from arm_dynamics.inverse_kinematics import solve_ik
from neuromuscular_bringup import bag_io
from neuromuscular_bringup.cli import main
from neuromuscular_bringup.mocap import tasks
from neuromuscular_bringup.mocap.filters import lowpass_zero_phase
from neuromuscular_bringup.mocap.importer import import_capture
from neuromuscular_bringup.mocap.readers import read_recording
from neuromuscular_bringup.mocap.recording import MocapError
from neuromuscular_common import topics

ROOT = Path(__file__).resolve().parents[4]
DATA = ROOT / "data" / "macaque-tasks"
MAPPING = DATA / "macaque-arm.mapping.yaml"
TASKS = ("centre-out", "reach-grasp-return")
SHIPPED_BAG = {t: ROOT / "bags" / "mocap" / f"macaque-{t}" for t in TASKS}


@pytest.fixture(scope="module")
def loaded():
    return {t: tasks.load_task(t) for t in TASKS}


def _rms_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.degrees(np.sqrt(np.mean((a - b) ** 2, axis=0)))


def _ik_from_bag(rb, bag: Path) -> np.ndarray:
    markers = bag_io.read_arrays(bag, topics.MOCAP_MARKERS)
    assert markers.entities == rb.markers and not np.isnan(markers.values).any()
    result = solve_ik(rb, markers.entities, markers.values)
    assert result.success.all()
    return result.position


# ------------------------------------------------------------------ the tasks as specified

def test_task_phases_durations_and_moving_joints(loaded) -> None:
    co, rb = loaded["centre-out"]
    rgr, _ = loaded["reach-grasp-return"]
    assert (co.rate_hz, co.duration_s, co.n_frames) == (100.0, 1.0, 101)
    assert [p.name for p in co.phases] == ["preparation", "reaching"]
    assert (rgr.rate_hz, rgr.duration_s, rgr.n_frames) == (100.0, 4.5, 451)
    assert [p.name for p in rgr.phases] == ["preparation", "reaching", "grasping", "returning"]
    assert tuple(co.joints) == rb.coordinate_names == tuple(rgr.joints)

    def moving(task):
        q = tasks.joint_angles(task)
        return {c for j, c in enumerate(task.joints) if np.ptp(q[:, j]) > 0}

    # P Fig. 2.12: "essentially two joints are moving: the shoulder and the elbow flexion"
    assert moving(co) == {"shoulder_flexion", "elbow_flexion"}
    # P 3.2: θSa, θSf, θEf and θp evolve; the wrist is locked (exactly constant)
    assert moving(rgr) == {"shoulder_adduction", "shoulder_flexion", "elbow_flexion",
                           "radial_pronation"}
    assert set(rgr.locked) == {"wrist_flexion", "wrist_abduction"}


@pytest.mark.parametrize("name", TASKS)
def test_at_each_phase_boundary_the_joints_are_at_the_planned_angles(loaded, name) -> None:
    task, _ = loaded[name]
    bounds = [p.end_s for p in task.phases[:-1]] + [task.duration_s]
    q = tasks.joint_angles(task, np.array(bounds))
    for j, (c, plan) in enumerate(task.joints.items()):
        changes = [abs(s.end - a) for s, a in zip(plan.segments,
                                                   (plan.start, *(s.end for s in plan.segments)))]
        tol = 0.05 * max(changes, default=0.0) + 1e-9
        for k, tb in enumerate(bounds):
            done = [s.end for s in plan.segments if s.onset_s + s.duration_s <= tb + 1e-9]
            target = done[-1] if done else plan.start
            assert abs(q[k, j] - target) <= tol, (c, tb, math.degrees(q[k, j]), math.degrees(target))
        # the velocity of each segment peaks inside its phase
        for s in plan.segments:
            ph = task.phase(s.phase)
            assert ph.start_s < s.onset_s + s.duration_s / 2 < ph.end_s


# ------------------------------------------------------------------ IK acceptance

@pytest.mark.parametrize("name", TASKS)
def test_ik_recovers_the_generating_angles_without_noise(loaded, name, tmp_path) -> None:
    _, rb = loaded[name]
    trc = tmp_path / f"{name}.trc"
    tasks.generate(name, trc, noise_mm=0.0, gaps=0)
    import_capture(trc, MAPPING, tmp_path / "bag")
    names, _, truth = tasks.read_angles(tasks.angles_path(trc))
    assert names == rb.coordinate_names
    rms = _rms_deg(_ik_from_bag(rb, tmp_path / "bag"), truth)
    assert np.all(rms < 0.5), dict(zip(names, rms.round(4)))


@pytest.mark.parametrize("name", TASKS)
def test_ik_with_the_default_noise_and_the_6hz_lowpass_is_within_2_degrees(loaded, name) -> None:
    task, rb = loaded[name]
    names, _, truth = tasks.read_angles(DATA / f"{name}.mot")
    q = _ik_from_bag(rb, SHIPPED_BAG[name])
    raw = _rms_deg(q, truth)
    filtered = _rms_deg(lowpass_zero_phase(q, task.rate_hz), truth)
    assert np.all(filtered < 2.0), dict(zip(names, filtered.round(3)))
    assert np.all(raw[:4] < 2.0), dict(zip(names, raw.round(3)))   # shoulder and elbow unfiltered


# ------------------------------------------------------------------ gaps, files, determinism

@pytest.mark.parametrize("name", TASKS)
def test_the_gaps_are_short_and_filled_by_the_importer(loaded, name, tmp_path) -> None:
    task, rb = loaded[name]
    rec = read_recording(DATA / f"{name}.trc")
    missing = np.isnan(rec.positions_m).any(axis=2)
    assert missing.sum() == task.gaps * task.gap_frames == 15
    assert (missing.sum(axis=0) > 0).sum() == task.gaps          # one gap per marker
    summary = yaml.safe_load(Path(f"{SHIPPED_BAG[name]}.import.yaml").read_text())
    assert len(summary["gaps_filled"]) == task.gaps
    assert all(f"{task.gap_frames} frames missing" in g for g in summary["gaps_filled"])
    assert task.gap_frames / task.rate_hz < summary["max_gap_s"]
    filled = bag_io.read_arrays(SHIPPED_BAG[name], topics.MOCAP_MARKERS).values
    clean = tasks.markers_model(rb, tasks.joint_angles(task))
    err = np.linalg.norm(filled - clean, axis=2)[missing]
    assert err.max() < 3e-3, err.max()
    # without noise the spline fill is the motion itself (to 0.05 mm)
    trc = tmp_path / "clean.trc"
    tasks.generate(name, trc, noise_mm=0.0, seed=1)
    assert np.isnan(read_recording(trc).positions_m).any()
    import_capture(trc, MAPPING, tmp_path / "bag")
    filled = bag_io.read_arrays(tmp_path / "bag", topics.MOCAP_MARKERS).values
    assert np.abs(filled - clean).max() < 5e-5


@pytest.mark.parametrize("name", TASKS)
def test_the_shipped_files_and_bags_are_a_fresh_generate_and_import(name, tmp_path) -> None:
    trc = tmp_path / f"{name}.trc"
    assert main(["generate", name, "--out", str(trc), "--seed", "0"]) == 0
    fresh, shipped = read_recording(trc), read_recording(DATA / f"{name}.trc")
    assert fresh.labels == shipped.labels
    np.testing.assert_array_equal(np.isnan(fresh.positions_m), np.isnan(shipped.positions_m))
    np.testing.assert_allclose(fresh.positions_m, shipped.positions_m, rtol=0, atol=1e-8,
                               equal_nan=True)
    np.testing.assert_allclose(tasks.read_angles(tasks.angles_path(trc))[2],
                               tasks.read_angles(DATA / f"{name}.mot")[2], rtol=0, atol=1e-12)
    import_capture(trc, MAPPING, tmp_path / "bag")
    a = bag_io.read_arrays(tmp_path / "bag", topics.MOCAP_MARKERS)
    b = bag_io.read_arrays(SHIPPED_BAG[name], topics.MOCAP_MARKERS)
    assert a.entities == b.entities
    np.testing.assert_array_equal(a.stamps_ns, b.stamps_ns)
    np.testing.assert_allclose(a.values, b.values, rtol=0, atol=1e-9)


def test_the_seed_decides_noise_and_gaps_and_c3d_holds_the_same_markers(loaded, tmp_path) -> None:
    task, rb = loaded["centre-out"]
    a, b = tasks.synthesize(task, rb, seed=3), tasks.synthesize(task, rb, seed=3)
    np.testing.assert_array_equal(a.markers_mm, b.markers_mm)
    c = tasks.synthesize(task, rb, seed=4)
    assert a.gaps != c.gaps
    assert not np.allclose(np.nan_to_num(a.markers_mm), np.nan_to_num(c.markers_mm))
    clean = tasks.synthesize(task, rb, noise_mm=0.0, gaps=0)
    noise = (a.markers_mm - clean.markers_mm)[np.isfinite(a.markers_mm)]
    assert abs(noise.std() - 0.5) < 0.05                            # σ 0.5 mm, ≈ 3900 samples
    tasks.generate("centre-out", tmp_path / "co.c3d", seed=3)
    tasks.generate("centre-out", tmp_path / "co-trc.trc", seed=3)
    c3d, trc = read_recording(tmp_path / "co.c3d"), read_recording(tmp_path / "co-trc.trc")
    np.testing.assert_array_equal(np.isnan(c3d.positions_m), np.isnan(trc.positions_m))
    np.testing.assert_allclose(c3d.positions_m, trc.positions_m, rtol=0, atol=1e-7, equal_nan=True)


def _task_doc(**changes) -> dict:
    doc = yaml.safe_load((ROOT / "models" / "macaque-arm" / "tasks" / "centre-out.yaml").read_text())
    for path, value in changes.items():
        node = doc
        *head, last = path.split("/")
        for key in head:
            node = node[int(key)] if isinstance(node, list) else node[key]
        node[int(last) if isinstance(node, list) else last] = value
    return doc


@pytest.mark.parametrize("changes, message", [
    ({"joints/elbow_flexion/segments/0/end_deg": 150}, "outside the joint limits"),
    ({"joints/elbow_flexion/segments/0/phase": "preparation"}, "not inside phase preparation"),
    ({"joints/elbow_flexion/segments/0/onset_s": 0.8}, "must start after the previous segment"),
    ({"phases/1/start_s": 0.6}, "contiguous"),
    ({"locked": ["elbow_flexion"]}, "locked joint 'elbow_flexion'"),
    ({"joints/elbow_flexion/bogus": 1}, "unknown key"),
])
def test_bad_task_files_name_the_file_and_key(loaded, tmp_path, changes, message) -> None:
    _, rb = loaded["centre-out"]
    from arm_dynamics.inverse_kinematics import coordinate_limits

    lo, hi = coordinate_limits(rb)
    with pytest.raises(MocapError, match=message) as err:
        tasks.parse_task(_task_doc(**changes), "bad.yaml", rb.coordinate_names, lo, hi)
    assert "bad.yaml" in str(err.value)


def test_generate_refuses_to_overwrite_and_unknown_tasks(tmp_path, capsys) -> None:
    out = tmp_path / "co.trc"
    out.write_text("x")
    assert main(["generate", "centre-out", "--out", str(out)]) == 2
    assert main(["generate", "nope", "--out", str(tmp_path / "n.trc")]) == 2
    err = capsys.readouterr().err
    assert "exists already" in err and "no task 'nope'" in err
