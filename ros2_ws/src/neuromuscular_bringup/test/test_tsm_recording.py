"""The real recording on the human shoulder model (issue 18, items 1-3): the ISB markers of
data/vicon-pyomeca mapped onto the thoracoscapular model (``tsm-shoulder.mapping.yaml``), the
thorax registered frame by frame, the TSM scaled to the subject with the forearm and hand
markers it lacks added and placed (``tsm-shoulder.scale.xml``), and IK of the recording with
the scapulothoracic joint and the AC loop.

- The mapping's registration targets are ``tsm-shoulder``'s thorax markers at its default pose
  (to its 0.01 mm rounding); the shipped bag ``bags/mocap/pyomeca-tsm`` is a fresh import.
- The shipped subject ``tsm-shoulder-pyomeca`` is what ``nmloop scale`` writes (numbers to
  1e-12 relative; the placed markers to 1e-9 m: they come from an iterative IK).
- The MarkerPlacer moved every marker that is not fixed, and only those; the fixed radial
  styloid kept its mesh-vertex location (scaled with the radius).
- IK on the subject over the recording (every 10th frame, warm-started from frame to frame,
  as the IK node runs; the suite's time): the acceptance's RMS marker error ≤ 2 cm per frame
  on average (the 11 ISB markers), every frame converged, the AC loop closed (≤ 1 mm; the
  projection holds it to 1e-9 m); per-marker residuals printed.
"""
from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml

from arm_dynamics.osim import load_osim
from arm_dynamics.scale_settings import model_marker_positions
from arm_dynamics.skeleton import find_model_file, plant_model
from neuromuscular_bringup import bag_io, subject
from neuromuscular_bringup.mocap.importer import import_capture
from neuromuscular_bringup.mocap.mapping import load_mapping
from neuromuscular_bringup.replay import load_marker_bag
from neuromuscular_common import topics
from neuromuscular_common.body import BODIES_DIR, load_body

from same_tree import assert_same_tree

REPO = Path(__file__).resolve().parents[4]
DATA = REPO / "data" / "vicon-pyomeca"
MAPPING = DATA / "tsm-shoulder.mapping.yaml"
SETTINGS = "data/vicon-pyomeca/tsm-shoulder.scale.xml"
BAG = REPO / "bags" / "mocap" / "pyomeca-tsm"
NAME = "tsm-shoulder-pyomeca"
SHIPPED = BODIES_DIR / NAME
ISB = ("ij", "px", "c7", "t8", "sc", "ac", "aa", "ts", "ai", "EpL", "EpM")
#: the static-pose IK weights of the settings and the IK below: IKSetup_2019.xml's
STUDY_WEIGHTS = {"aa": 0.5, "ts": 0.5, "ai": 0.5}
#: the first 0.1 s of the bag as a TRC: the input of OpenSim's ScaleTool in the reference
STATIC_TRC = Path(__file__).parent / "data" / "tsm_static_pose.trc"
REFERENCE = Path(__file__).parent / "data" / "tsm_marker_placer_reference.json"


def write_static_trc(path: Path = STATIC_TRC) -> None:
    """The committed TRC: the bag's frames of t <= 0.1 s (mm, model frame)."""
    from neuromuscular_bringup.mocap.tasks import write_trc

    m = load_marker_bag(BAG).markers
    keep = m.times_s <= 0.1 + 1e-9
    write_trc(path, m.entities, 100.0, 1e3 * m.values[keep])


def test_the_registration_targets_are_the_thorax_markers_of_the_model():
    body = load_body("tsm-shoulder")
    model, _ = plant_model(find_model_file(body.plant.parameters["model_file"]))
    at_default = model_marker_positions(model)
    m = load_mapping(MAPPING)
    assert m.register_method == "isb_thorax" and set(m.register) == {"ij", "px", "c7", "t8"}
    for name, target in m.register.items():
        np.testing.assert_allclose(target, at_default[name], rtol=0, atol=5e-6, err_msg=name)
    assert set(ISB) <= set(m.markers) and len(m.emg) == 13


def test_the_shipped_marker_bag_is_the_import_of_the_real_c3d(tmp_path):
    summary = import_capture(DATA / "markers_analogs.c3d", MAPPING, tmp_path / "fresh")
    for topic in (topics.MOCAP_MARKERS, topics.MOCAP_EMG):
        shipped = bag_io.read_arrays(BAG, topic)
        fresh = bag_io.read_arrays(tmp_path / "fresh", topic)
        assert shipped.entities == fresh.entities, topic
        np.testing.assert_array_equal(shipped.stamps_ns, fresh.stamps_ns)
        np.testing.assert_allclose(shipped.values, fresh.values, rtol=0, atol=1e-12, err_msg=topic)
    assert summary["frames"] == 580 and len(summary["emg"]) == 13
    # the thorax markers after the registration: the anatomical mismatch of the recorded T1 and
    # T10 with the model's C7 and T8 (the ISB frame puts IJ on ij exactly)
    reg = summary["registration"]
    assert reg["method"] == "isb_thorax" and 20 < reg["rms_mm"]["mean"] < 80
    markers = bag_io.read_arrays(BAG, topics.MOCAP_MARKERS)
    ij = markers.values[:, markers.entities.index("ij")]
    target = load_mapping(MAPPING).register["ij"]
    assert np.abs(ij - target).max() < 1e-12


def _same(a, b, where: str) -> None:
    """The shared comparison, numbers to 1e-9: the static pose and the placed markers come
    from an iterative IK."""
    assert_same_tree(a, b, where, rel=1e-9, abs_=1e-9)


def _marker_locations(osim_text: str) -> tuple[str, dict[str, np.ndarray]]:
    """(the text with every Marker location blanked, name → location)."""
    root = ET.fromstring(osim_text)
    locs = {}
    for m in root.iter("Marker"):
        loc = m.find("location")
        locs[m.get("name")] = np.array(loc.text.split(), dtype=float)
        loc.text = ""
    return ET.tostring(root, encoding="unicode"), locs


@pytest.fixture(scope="module")
def scaled(tmp_path_factory):
    out = tmp_path_factory.mktemp("tsm-subject")
    m = load_marker_bag(BAG).markers
    experimental = {n: m.values[:, i, :] for i, n in enumerate(m.entities)}
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(REPO)      # the command as docs/subjects.md gives it, from the repo root
        result = subject.scale_body_to_subject("tsm-shoulder", SETTINGS, experimental, m.times_s,
                                               NAME, out, source="bags/mocap/pyomeca-tsm")
    return out, result


def test_the_shipped_subject_is_what_nmloop_scale_writes(scaled):
    out, result = scaled
    assert sorted(p.name for p in out.iterdir()) == [f"{NAME}.osim", f"{NAME}.scale.json",
                                                       f"{NAME}.yaml"]
    _same(yaml.safe_load((out / f"{NAME}.yaml").read_text()),
          yaml.safe_load((SHIPPED / f"{NAME}.yaml").read_text()), "yaml")
    _same(json.loads((out / f"{NAME}.scale.json").read_text()),
          json.loads((SHIPPED / f"{NAME}.scale.json").read_text()), "scale.json")
    fresh_text, fresh_locs = _marker_locations((out / f"{NAME}.osim").read_text())
    shipped_text, shipped_locs = _marker_locations((SHIPPED / f"{NAME}.osim").read_text())
    assert fresh_text == shipped_text
    for name, loc in shipped_locs.items():
        np.testing.assert_allclose(fresh_locs[name], loc, rtol=0, atol=1e-9, err_msg=name)
    s = result.summary
    assert set(s["measurement_factors"]) == {"thorax", "clavicle", "scapula", "humerus", "forearm"}
    assert 0.8 < min(s["measurement_factors"].values()) < max(s["measurement_factors"].values()) < 1.2


def test_the_marker_placer_moved_every_marker_that_is_not_fixed_and_only_those(scaled):
    out, result = scaled
    placement = result.summary["marker_placement"]
    assert placement["ik_converged"] and placement["time_range_s"] == [0.0, 0.1]
    model = load_osim(out / f"{NAME}.osim", urdf_skeleton=False)
    recorded = set(load_marker_bag(BAG).markers.entities)
    fixed = {m.name for m in model.markers if m.fixed}
    assert "STYLr" in fixed
    assert set(placement["moved_m"]) == {m.name for m in model.markers
                                         if not m.fixed and m.name in recorded}
    added = ET.parse(DATA / "tsm-shoulder.markers.xml").getroot()
    styl = next(m for m in added.iter("Marker") if m.get("name") == "STYLr")
    radius = np.array(result.summary["body_factors"]["radius"])
    at = {m.name: m.location for m in model.markers}
    np.testing.assert_allclose(at["STYLr"], radius * np.array(styl.findtext("location").split(),
                                                               dtype=float), rtol=1e-12)
    # a placed marker sits on its static-pose position: the model's marker there, at the IK pose
    bag = load_marker_bag(BAG).markers
    static = bag.values[(bag.times_s >= -1e-9) & (bag.times_s <= 0.1 + 1e-9)].mean(axis=0)
    x = model_marker_positions(model, placement["static_pose"])
    for name in placement["moved_m"]:
        np.testing.assert_allclose(x[name], static[bag.entities.index(name)], rtol=0, atol=1e-9,
                                   err_msg=name)


def test_ik_of_the_recording_on_the_subject_meets_the_acceptance():
    from neuromuscular_bringup.marker_ik import marker_ik

    ik = marker_ik(BAG, load_body(NAME), STUDY_WEIGHTS, every=10)
    assert set(ISB) <= set(ik.markers) and len(ik.markers) == 23
    assert ik.converged.all()
    isb = [ik.markers.index(n) for n in ISB]
    per_frame = np.sqrt(np.mean(ik.marker_error[:, isb] ** 2, axis=1))
    print(f"IK on {NAME}: {len(ik.times_s)} frames, RMS of the 11 ISB markers "
          f"{1e3 * per_frame.mean():.1f} mm on average (max {1e3 * per_frame.max():.1f})")
    assert per_frame.mean() <= 0.02
    assert ik.loop_gap.max() <= 1e-3, ik.loop_gap.max()


def test_nmloop_ik_prints_the_residuals_and_writes_them(tmp_path, capsys):
    from neuromuscular_bringup.cli import main

    args = ["ik", str(BAG), "--body", NAME, "--every", "58", "--weight", "aa=0.5",
            "--out", str(tmp_path)]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "10 frames" in out and "loop gap" in out and "\naa             0.50" in out
    data = json.loads((tmp_path / "ik.json").read_text())
    assert len(data["position"]) == 10 and len(data["coordinates"]) == 11
    assert set(data["markers_m"]) == set(data["marker_names"])
    from neuromuscular_bringup.mocap.tasks import read_angles
    names, times, q = read_angles(tmp_path / "ik.mot")       # degrees in the file, rad back
    assert names == tuple(data["coordinates"])
    np.testing.assert_allclose(times, data["times_s"], atol=1e-6)
    np.testing.assert_allclose(q, data["position"], rtol=0, atol=1e-10)
    assert main(args) == 2                                   # ik.json exists: not overwritten
    assert "exists" in capsys.readouterr().err
    for bad, message in ((["--weight", "nope=1"], "not markers of body"),
                         (["--weight", "aa=x"], "expected MARKER=W"), (["--every", "0"], "--every 0")):
        assert main(["ik", str(BAG), "--body", NAME, *bad]) == 2
        assert message in capsys.readouterr().err


def test_the_committed_static_trc_is_write_static_trc(tmp_path):
    write_static_trc(tmp_path / STATIC_TRC.name)
    assert (tmp_path / STATIC_TRC.name).read_text() == STATIC_TRC.read_text()


def test_scale_and_marker_placement_match_opensims_scale_tool():
    """The settings as they are, the TRC of the first 0.1 s as the marker file of both steps
    (tools/opensim/marker_placer_reference.py, OpenSim 4.6's ScaleTool):

    - the measurements' factors equal OpenSim's (1e-9 relative; the model's distances at its
      assembled default pose, as OpenSim's initSystem leaves it);
    - the static pose is at least as good an optimum of the same weighted marker objective as
      OpenSim's (its IK stops at accuracy 1e-5; the objective is flat along pronation and axial
      rotation, with STYLr the only weighted forearm marker: the poses differ there by up to
      0.44 rad for a 0.25 % difference of the objective), with the AC loop closed to 1e-9 m;
    - the placed model holds OpenSim's markers (those the static pose lacks deleted), the
      thorax's (the thorax locked: the same pose) at OpenSim's locations (1e-9 m), the fixed
      STYLr where OpenSim keeps it (1e-12 m)."""
    import dataclasses

    from arm_dynamics.inverse_kinematics import MarkerFit, marker_indices
    from arm_dynamics.osim import parse_osim
    from arm_dynamics.osim_multibody import general_rigid_body
    from arm_dynamics.scale_settings import load_scale_settings, scale_model_to_subject, static_pose
    from neuromuscular_bringup.mocap.readers import read_trc

    ref = json.loads(REFERENCE.read_text())
    rec = read_trc(STATIC_TRC)
    experimental = {n: rec.positions_m[:, i] for i, n in enumerate(rec.labels)}
    osim_path = find_model_file(load_body("tsm-shoulder").plant.parameters["model_file"])
    settings = load_scale_settings(REPO / SETTINGS)
    text, summary = scale_model_to_subject(osim_path, settings, experimental, rec.times_s)
    for name, m in ref["measurements"].items():
        assert summary["measurements"][name] == pytest.approx(m["factor"], rel=1e-9), name
    # the objective of the static pose on the scaled model before placement
    unplaced, _ = scale_model_to_subject(osim_path, dataclasses.replace(settings, placement=None),
                                         experimental, rec.times_s)
    rb = general_rigid_body(parse_osim(unplaced, "scaled", urdf_skeleton=False))
    pose, _ = static_pose(settings, experimental, rec.times_s)
    weights = settings.placement.weights
    names = [n for n in rb.markers if n in pose and weights.get(n, 1.0) > 0]
    fit = MarkerFit(rb, marker_indices(rb, names))
    w, observed = np.array([weights.get(n, 1.0) for n in names]), np.array([pose[n] for n in names])

    def objective(q: np.ndarray) -> float:
        return float(np.sum(w * np.sum((fit.positions(q) - observed) ** 2, axis=1)))

    ours = np.array([summary["marker_placement"]["static_pose"][c] for c in rb.coordinate_names])
    theirs = np.array([ref["static_pose"][c] for c in rb.coordinate_names])
    print(f"static pose objective: ours {objective(ours):.6g}, OpenSim's {objective(theirs):.6g} "
          f"(m²); largest coordinate difference {np.abs(ours - theirs).max():.3g} rad")
    assert objective(ours) <= objective(theirs) * (1 + 1e-9)
    assert np.abs(rb.general.constraint_gap(ours)).max() <= 1e-9
    placed = {m.name: m for m in parse_osim(text, "placed", urdf_skeleton=False).markers}
    assert set(placed) == set(ref["markers"])
    for name, loc in ref["markers"].items():
        if placed[name].body == "thorax":
            np.testing.assert_allclose(placed[name].location, loc, rtol=0, atol=1e-9, err_msg=name)
    np.testing.assert_allclose(placed["STYLr"].location, ref["markers"]["STYLr"], rtol=0, atol=1e-12)
