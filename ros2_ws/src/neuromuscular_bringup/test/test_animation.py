"""animation: the GIF of an arm bag. The bag is the arm-excitation scenario (macaque-arm, 39
MTUs, the built-in centre-out reach) run in process and written with the project's writer
(/joint_states and /muscle/state, what the animation reads); the GIF must exist, have one
frame per 1/fps s of sim time, and its frames must change as the arm moves."""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageChops
from rclpy.serialization import serialize_message

from neuromuscular_bringup import animation
from neuromuscular_bringup.bag_io import BagError, BagWriter
from neuromuscular_bringup.cli import main
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics
from neuromuscular_common.body import load_body
from neuromuscular_common.joint_state import to_joint_state
from neuromuscular_common.stamped_array import to_message

FPS = 20.0


@pytest.fixture(scope="module")
def arm_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """arm-excitation case 1 (1 s at 1 ms) in process, every 5th step written (200 Hz)."""
    run = run_inprocess(load_scenario("arm-excitation"))
    js, state = run.joints(), run.arrays(topics.MUSCLE_STATE)
    path = tmp_path_factory.mktemp("arm") / "bag"
    with BagWriter(path, {topics.JOINT_STATES: topics.JOINT_STATE_TYPE,
                          topics.MUSCLE_STATE: topics.ARRAY_TYPE}) as w:
        for k in range(0, len(js.stamps_ns), 5):
            stamp = int(js.stamps_ns[k])
            w.write(topics.JOINT_STATES, stamp, serialize_message(to_joint_state(
                stamp, list(js.names), js.position[k], js.velocity[k], js.effort[k])))
            w.write(topics.MUSCLE_STATE, stamp, serialize_message(to_message(
                stamp, state.entities, state.fields, state.values[k])))
    return path


def frames(gif: Path) -> list[Image.Image]:
    out = []
    with Image.open(gif) as im:
        for i in range(im.n_frames):
            im.seek(i)
            out.append(im.convert("RGB").copy())
    return out


def test_the_gif_has_a_frame_per_1_over_fps_and_moves(arm_bag, tmp_path) -> None:
    """1 s at 20 fps: 21 frames (t = 0, 0.05, ..., 1.0); written in < 10 s of this process's
    CPU time (measured 2.3 s; CPU, not wall time, on a machine shared by many); the first and last frames differ in > 1 % of their pixels (the
    reach flexes shoulder and elbow), and so do consecutive frames while the arm moves."""
    start = time.process_time()
    gif = animation.write_animation(arm_bag, tmp_path / "arm.gif", body="macaque-arm", fps=FPS)
    elapsed = time.process_time() - start
    assert gif.exists() and gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    images = frames(gif)
    assert len(images) == 21
    assert elapsed < 10.0

    def changed(a: Image.Image, b: Image.Image) -> float:
        diff = np.asarray(ImageChops.difference(a, b).convert("L"))
        return float(np.mean(diff > 0))

    assert changed(images[0], images[-1]) > 0.01
    assert sum(changed(a, b) > 0.001 for a, b in zip(images, images[1:])) >= 10


def test_the_stick_figure_follows_the_joints() -> None:
    """The geometry: the shoulder at the origin, the humerus 10.5 cm (P Table 2.2, the
    macaque-arm's scaled segments: elbow 10.5 ± 0.5 cm from the shoulder); flexing the elbow
    moves the wrist but not the elbow (to 1e-12 m); every muscle of the body has ≥ 2 points."""
    geometry = animation.arm_geometry(load_body("macaque-arm"))
    q = np.array([0.0, 0.0, 0.3, 1.2, 0.0, 0.0, 0.0])
    x = geometry.frames(q)
    elbow = x["ulna1"][:3, 3]
    assert np.linalg.norm(elbow - x["humerus"][:3, 3]) == pytest.approx(0.105, abs=0.005)
    q2 = q.copy()
    q2[3] += 0.5
    x2 = geometry.frames(q2)
    np.testing.assert_allclose(x2["ulna1"][:3, 3], elbow, atol=1e-12)
    assert np.linalg.norm(x2["radius1"][:3, 3] - x["radius1"][:3, 3]) > 0.02
    bones, lines = geometry.pose(q, list(geometry.muscles))
    assert len(geometry.muscles) == 39 and all(len(line) >= 2 for line in lines)


def test_frame_indices() -> None:
    t = np.arange(0, 1001) * 1e-3
    idx = animation.frame_indices(t, 10.0)
    np.testing.assert_array_equal(idx, np.arange(0, 1001, 100))


def test_a_body_without_an_osim_model_is_refused() -> None:
    with pytest.raises(BagError, match="forearm.*osim_skeleton"):
        animation.arm_geometry(load_body("forearm"))


def test_nmloop_report_animation(arm_bag, tmp_path, capsys) -> None:
    """``nmloop report BAG --animation``: a bag outside a run directory (no params/) whose
    joints and muscles two bodies share (macaque-arm and limblab-arm) is an error naming
    both and asking for --body (bad input: exit 2); with --body, arm.gif is written next to the figures."""
    out = tmp_path / "figs"
    assert main(["report", str(arm_bag), "--out", str(out), "--animation"]) == 2
    err = capsys.readouterr().err
    assert "limblab-arm" in err and "macaque-arm" in err and "--body" in err
    assert main(["report", str(arm_bag), "--out", str(out), "--animation", "--fps", "10",
                 "--body", "macaque-arm"]) == 0
    assert len(frames(out / "arm.gif")) == 11
    assert "animation written" in capsys.readouterr().out


def test_the_body_comes_from_the_run_directory(arm_bag, tmp_path) -> None:
    """A bag in a run directory: the body parameter of its params/ files decides."""
    run = tmp_path / "run"
    (run / "params").mkdir(parents=True)
    (run / "params" / "arm_dynamics.yaml").write_text(
        "arm_dynamics:\n  ros__parameters:\n    body: macaque-arm\n")
    import shutil

    shutil.copytree(arm_bag, run / "bag")
    from neuromuscular_bringup.bag_io import open_bag

    assert animation.bag_body(open_bag(run / "bag")).name == "macaque-arm"
