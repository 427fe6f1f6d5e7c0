"""nmloop scale (neuromuscular_bringup.subject, muscle_model.path_scaling): a body scaled to a
subject from a marker bag, as OpenSim's Scale tool scales a model.

- A uniform scale s of every body maps every path onto s × itself: the scaled surrogate's
  l_MT(q) and r(q) are s × the unscaled ones (l to 1e-12 relative: the same arithmetic on
  scaled numbers; r to 1e-10 of the largest moment arm: the wrapped paths' tangent points are
  solved iteratively, measured 1.8e-15 m on 0.03 m).
- The shipped body ``macaque-arm-pyomeca`` is what ``nmloop scale`` writes from
  bags/mocap/pyomeca-arm and data/vicon-pyomeca/scaleSettings.xml with the paths fitted on its
  .osim (``--paths macaque-arm-pyomeca``; numbers to 1e-12 relative: regenerated here and
  compared field for field), and that fit is of this very .osim (its sha256).
- Bad input names the file or the value: non-uniform or split factors, an existing output,
  a settings file naming a marker the bag lacks.
(How far the scaled surrogate is from OpenSim's lengths of the scaled model:
test_subject_paths.py.)
"""
from __future__ import annotations

import hashlib
import json
import sys
import types
from pathlib import Path

import numpy as np
import pytest
import yaml

from arm_dynamics.osim import load_osim
from arm_dynamics.skeleton import find_model_file
from muscle_model.path_scaling import GROUND, scale_path_coefficients
from muscle_model.path_surrogate import DATA_DIR, PathSurrogate
from neuromuscular_bringup import subject
from neuromuscular_bringup.replay import load_marker_bag
from neuromuscular_common.body import BODIES_DIR, load_body

from same_tree import assert_same_tree as _assert_same

REPO = Path(__file__).resolve().parents[4]
BAG = REPO / "bags" / "mocap" / "pyomeca-arm"
SETTINGS = REPO / "data" / "vicon-pyomeca" / "scaleSettings.xml"
NAME = "macaque-arm-pyomeca"


def _markers():
    m = load_marker_bag(BAG).markers
    return {n: m.values[:, i, :] for i, n in enumerate(m.entities)}, m.times_s


def _poses(surrogate: PathSurrogate, n: int = 200) -> np.ndarray:
    """Seeded uniform poses over the surrogate's coordinate ranges (rad)."""
    rng = np.random.default_rng(11)
    lo, hi = np.asarray(surrogate.range_min), np.asarray(surrogate.range_max)
    return lo + rng.random((n, lo.size)) * (hi - lo)


def test_a_uniform_scale_scales_every_length_and_moment_arm_by_itself():
    data = json.loads((DATA_DIR / "macaque-arm.json").read_text())
    s = 2.5
    groups = {GROUND: s, **{b["name"]: s for b in data["kinematics"]["bodies"]}}
    scaled = scale_path_coefficients(data, groups, {m["name"]: s for m in data["muscles"]},
                                     "uniform")
    before, after = PathSurrogate(data), PathSurrogate(scaled)
    q = _poses(before)
    l0, r0 = before.lengths_and_moment_arms(q)
    l1, r1 = after.lengths_and_moment_arms(q)
    np.testing.assert_allclose(l1, s * l0, rtol=1e-12, atol=0)
    np.testing.assert_allclose(r1, s * r0, rtol=0, atol=1e-10 * s * np.abs(r0).max())
    assert data["kinematics"]["segments"][0] != scaled["kinematics"]["segments"][0]  # not aliased


def test_the_shipped_subject_body_is_what_nmloop_scale_writes(tmp_path, monkeypatch):
    markers, times = _markers()
    monkeypatch.chdir(REPO)     # the command as docs/subjects.md gives it, from the repo root
    out = subject.scale_body_to_subject("macaque-arm", "data/vicon-pyomeca/scaleSettings.xml",
                                        markers, times, NAME, tmp_path,
                                        source="bags/mocap/pyomeca-arm", paths=NAME)
    assert not (tmp_path / f"{NAME}.paths.json").exists()   # the body names the packaged fit
    for suffix in (".yaml", ".scale.json"):
        fresh, shipped = tmp_path / f"{NAME}{suffix}", BODIES_DIR / f"{NAME}{suffix}"
        load = json.loads if suffix.endswith("json") else yaml.safe_load
        _assert_same(load(fresh.read_text()), load(shipped.read_text()), suffix)
    assert (tmp_path / f"{NAME}.osim").read_text() == (BODIES_DIR / f"{NAME}.osim").read_text()
    fit = json.loads((DATA_DIR / f"{NAME}.json").read_text())["source"]
    assert fit["osim_sha256"] == hashlib.sha256((BODIES_DIR / f"{NAME}.osim").read_bytes()).hexdigest()
    s = out.summary
    assert s["paths"] == f"given: {NAME}" and s["approximate_paths"] == []
    # every group's factor is its measurement's (the settings scale welded bodies together)
    assert s["group_factors"]["ground"] == s["measurement_factors"]["humerus"]
    assert s["group_factors"]["ulna1"] == s["measurement_factors"]["ulna"]
    assert 1.5 < min(s["measurement_factors"].values()) < max(s["measurement_factors"].values()) < 3.5


def test_the_subject_body_loads_with_its_files_beside_it():
    body = load_body(NAME)
    assert body.plant.parameters["model_file"] == str((BODIES_DIR / f"{NAME}.osim").resolve())
    assert body.muscle_model.parameters["paths"] == NAME   # the packaged fit of its .osim
    source = load_body("macaque-arm")
    assert body.joint_names == source.joint_names and body.muscle_names == source.muscle_names
    summary = json.loads((BODIES_DIR / f"{NAME}.scale.json").read_text())
    for m, src in zip(body.muscles, source.muscles):
        r = summary["path_length_ratio_at_default_pose"][m.name]
        assert m.parameters["optimal_fibre_length"] == pytest.approx(
            r * src.parameters["optimal_fibre_length"], rel=1e-12)
        assert m.parameters["tendon_slack_length"] == pytest.approx(
            r * src.parameters["tendon_slack_length"], rel=1e-12)
        assert m.parameters["max_isometric_force"] == pytest.approx(      # geometric: × r²
            r * r * src.parameters["max_isometric_force"], rel=1e-12)


def test_the_path_length_ratio_is_that_of_the_surrogates_at_the_default_pose():
    """l_opt and l_s follow OpenSim's Muscle::extendPostScale: × l_MT(scaled)/l_MT(unscaled)."""
    summary = json.loads((BODIES_DIR / f"{NAME}.scale.json").read_text())
    before = PathSurrogate.load("macaque-arm")
    after = PathSurrogate.load(NAME)
    model = load_osim(find_model_file("macaque-arm/macaque-arm.osim"))
    default = {c.name: c.default_value for c in model.coordinates}
    q0 = np.array([[default[c] for c in before.coordinates]])
    ratio = after.lengths(q0)[0] / before.lengths(q0)[0]
    for i, m in enumerate(before.muscles):
        assert summary["path_length_ratio_at_default_pose"][m] == pytest.approx(ratio[i], rel=1e-12)


def test_body_groups_fold_welds_into_the_moving_body():
    model = load_osim(find_model_file("macaque-arm/macaque-arm.osim"))
    groups = subject.body_groups(model)
    assert groups == {"ground": "ground", "sternum": "ground", "clavicle": "ground",
                      "scapula": "ground", "humerus": "humerus", "ulna1": "ulna1",
                      "ulna": "ulna1", "radius_jcc": "radius_jcc", "radius": "radius_jcc",
                      "radius1": "radius_jcc", "hand": "hand"}
    kinematics = json.loads((DATA_DIR / "macaque-arm.json").read_text())["kinematics"]
    assert set(groups.values()) == {GROUND, *(b["name"] for b in kinematics["bodies"])}


def test_factors_the_surrogate_cannot_follow_are_refused_by_name():
    groups = {"humerus": "humerus", "ulna1": "ulna1", "ulna": "ulna1"}
    with pytest.raises(subject.SubjectError, match=r"s.xml: body 'humerus' is scaled by "
                                                   r"\[2.0, 2.0, 1.0\]"):
        subject.group_factors({"humerus": [2.0, 2.0, 1.0]}, groups, "s.xml")
    with pytest.raises(subject.SubjectError, match=r"welded bodies \['ulna1', 'ulna'\].*'ulna'"):
        subject.group_factors({"ulna1": [2.0] * 3, "ulna": [1.5] * 3}, groups, "s.xml")
    assert subject.group_factors({"ulna1": [2.0] * 3, "ulna": [2.0] * 3}, groups, "s.xml") == \
        {"humerus": 1.0, "ulna1": 2.0}


def test_an_existing_output_is_refused_and_left_alone(tmp_path):
    markers, times = _markers()
    kept = tmp_path / f"{NAME}.paths.json"
    kept.write_text("mine")
    with pytest.raises(subject.SubjectError, match=f"{kept}.*never overwrites"):
        subject.scale_body_to_subject("macaque-arm", SETTINGS, markers, times, NAME, tmp_path,
                                      source="x")
    assert kept.read_text() == "mine"
    assert not (tmp_path / f"{NAME}.yaml").exists()


def test_a_marker_the_bag_lacks_is_named_with_the_settings_file(tmp_path):
    markers, times = _markers()
    del markers["Marker_1"]
    with pytest.raises(subject.SubjectError, match=r"scaleSettings.xml: Measurement 'hand': no "
                                                   r"experimental marker 'Marker_1'"):
        subject.scale_body_to_subject("macaque-arm", SETTINGS, markers, times, NAME, tmp_path,
                                      source="x")
    assert not any(tmp_path.iterdir())


def test_a_body_without_an_osim_skeleton_is_refused(tmp_path):
    markers, times = _markers()
    with pytest.raises(subject.SubjectError, match="forearm.*osim_skeleton body with hill_mtu"):
        subject.scale_body_to_subject("forearm", SETTINGS, markers, times, NAME, tmp_path,
                                      source="x")


TSM_SETTINGS = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><ScaleTool name="uniform"><mass>-1</mass><ModelScaler>
<apply>true</apply><scaling_order> measurements</scaling_order><MeasurementSet><objects>
<Measurement name="all"><apply>true</apply>
<MarkerPairSet><objects><MarkerPair><markers> ij EpL</markers></MarkerPair></objects></MarkerPairSet>
<BodyScaleSet><objects>{}</objects></BodyScaleSet></Measurement>
</objects></MeasurementSet></ModelScaler></ScaleTool></OpenSimDocument>"""


#: arm26's marker pair for a uniform ScaleTool settings file (TSM_SETTINGS names the TSM's)
ARM26_PAIR = " r_acromion r_humerus_epicondyle"


def _uniform_scaling(model, tmp_path: Path, s: float, pair: str | None = None):
    """(settings file, markers): every body of ``model`` scaled by one marker pair (the TSM's,
    or ``pair``), the subject's markers the model's at its default pose (assembled, as the
    Scale tool measures it) × ``s``, two frames."""
    from arm_dynamics.scale_settings import assembled_default, model_marker_positions

    settings = tmp_path / "uniform.xml"
    text = TSM_SETTINGS if pair is None else TSM_SETTINGS.replace(" ij EpL", pair)
    settings.write_text(text.format("".join(f'<BodyScale name="{b}"><axes> X Y Z</axes></BodyScale>'
                                            for b in [b.name for b in model.bodies] + ["ground"])))
    return settings, {k: np.tile(s * np.asarray(v), (2, 1))
                      for k, v in model_marker_positions(model, assembled_default(model, True)).items()}


def _install_fit(monkeypatch, import_paths) -> None:
    """``muscle_model.path_fit`` replaced by a stand-in whose ``import_paths`` is given."""
    import muscle_model.path_fit as real

    fit = types.ModuleType("muscle_model.path_fit")
    fit.import_paths, fit.write_json = import_paths, real.write_json
    monkeypatch.setitem(sys.modules, "muscle_model.path_fit", fit)


def test_a_body_on_exact_paths_scales_with_its_model(tmp_path):
    """An imported body on its model's exact paths (the TSM: ScapulothoracicJoint, ellipsoid
    and cylinder wraps): every body scaled by s (one marker pair; the subject's markers are the
    model's at its default pose × s) scales every path by s — the scaled .osim is the scaled
    body's paths, so its l_MT at the default pose is s × the unscaled one (1e-9 relative: the
    wraps' tangent points are solved to 1e-12 m-order tolerances; 1e-4 where a cylinder shares
    the path with another wrap object, whose tangency iteration, as OpenSim's, counts chords of
    2 mm and stops at 0.1°, neither scaled: 3.8e-5 measured), and l_opt, l_s follow."""
    from arm_dynamics.skeleton import plant_model

    body = load_body("tsm-shoulder")
    model, _ = plant_model(body.plant.parameters["model_file"])
    s = 1.1
    settings, markers = _uniform_scaling(model, tmp_path, s)
    out = subject.scale_body_to_subject("tsm-shoulder", settings, markers, np.array([0.0, 0.01]),
                                        "tsm-s", tmp_path / "tsm-s", source="synthetic")
    assert sorted(p.name for p in (tmp_path / "tsm-s").iterdir()) == \
        ["tsm-s.osim", "tsm-s.scale.json", "tsm-s.yaml"]
    assert out.summary["paths"].startswith("exact")
    np.testing.assert_allclose(list(out.summary["measurement_factors"].values()), s, rtol=1e-12)
    ratio = out.summary["path_length_ratio_at_default_pose"]
    assert set(ratio) == set(body.muscle_names)
    osim_model = load_osim(body.plant.parameters["model_file"], urdf_skeleton=False)
    spiral = {m.name for m in osim_model.muscles if len(m.path_wraps) > 1 and any(
        osim_model.wrap_object(w.wrap_object).kind == "WrapCylinder" for w in m.path_wraps)}
    assert spiral == {"TeresMajor", "Infraspinatus_I", "Infraspinatus_S", "Subscapularis_S",
                      "Subscapularis_M", "Subscapularis_I"}
    for name, r in ratio.items():
        assert r == pytest.approx(s, rel=1e-4 if name in spiral else 1e-9), name
    scaled = load_body(str(out.body_file))
    assert scaled.muscle_model.parameters["paths"] == str(out.model_file.resolve())
    for old, new in zip(body.muscles, scaled.muscles):
        for key in ("optimal_fibre_length", "tendon_slack_length"):
            assert new.parameters[key] == pytest.approx(ratio[old.name] * old.parameters[key],
                                                        rel=1e-9)


def test_an_imported_body_on_mixed_paths_refits_its_surrogate_on_the_scaled_model(
        tmp_path, monkeypatch):
    """An imported body on mixed paths (``--paths auto``: a surrogate for four of arm26's
    muscles, the model's exact paths for TRIlong and BIClong), scaled uniformly by s: the
    surrogate fitted at import holds no parts the factors could scale, so the scale fits it
    again as the import did (same samples and seed, from the body's import report) on the
    scaled .osim, keeping the four; the two name the scaled .osim as ``exact_paths``; every
    MTU's l_opt and l_s follow the exact paths' l_MT ratio, s to 1e-9 (the wraps' tangent
    points are solved to 1e-12 m-order tolerances). The fit is a stand-in recording what it
    is asked (the fit itself: muscle_model's test_path_fit.py)."""
    import muscle_model.path_fit as real
    from arm_dynamics.skeleton import plant_model
    from neuromuscular_bringup import model_import as mi

    asked = []

    def import_paths(model, out_path, **kwargs):     # the packaged arm26 fit, two failing
        asked.append((model, kwargs["seed"], kwargs.get("n_samples")))
        real.write_json(json.loads((DATA_DIR / "opensim-arm26.json").read_text()), out_path)
        bad = {"length_rms_mm": 0.9, "length_max_mm": 2.4, "moment_arm_rms_mm": 0.2,
               "moment_arm_max_mm": 0.5}
        good = {"length_rms_mm": 0.1, "length_max_mm": 0.3, "moment_arm_rms_mm": 0.2,
                "moment_arm_max_mm": 0.5}
        return {"muscles": {m.name: dict(bad if m.name in ("TRIlong", "BIClong") else good)
                            for m in model.muscles}}

    _install_fit(monkeypatch, import_paths)
    mi.import_model(REPO / "models/opensim-arm26/arm26.osim", "a", tmp_path / "a",
                    n_samples=500, seed=7)
    body = load_body(str(tmp_path / "a/a.yaml"))
    assert body.muscle_model.parameters["exact_paths"] == str((tmp_path / "a/a.osim").resolve())

    model, _ = plant_model(body.plant.parameters["model_file"])
    s = 1.1
    settings, markers = _uniform_scaling(model, tmp_path, s, ARM26_PAIR)
    out = subject.scale_body_to_subject(str(tmp_path / "a/a.yaml"), settings, markers,
                                        np.array([0.0, 0.01]), "a-s", tmp_path / "a-s",
                                        source="synthetic")
    assert sorted(p.name for p in (tmp_path / "a-s").iterdir()) == \
        ["a-s.osim", "a-s.paths.json", "a-s.scale.json", "a-s.yaml"]
    # the fit was asked of the scaled model, as the import asked it
    fitted, seed, n = asked[-1]
    assert (seed, n) == (7, 500) and len(asked) == 2
    elbow = {j.name: j for j in model.joints}["r_elbow"].parent_location
    np.testing.assert_allclose({j.name: j for j in fitted.joints}["r_elbow"].parent_location,
                               s * np.asarray(elbow), rtol=1e-12)
    # the refit's errors are those of the muscles it holds (the stand-in's: within)
    assert list(out.summary["path_fit"]["errors_mm"]) == ["TRIlat", "TRImed", "BICshort", "BRA"]
    assert out.summary["path_fit"]["outside_acceptance"] == []
    assert out.summary["paths"].startswith("fitted:")
    ratio = out.summary["path_length_ratio_at_default_pose"]
    assert list(ratio) == list(body.muscle_names)
    np.testing.assert_allclose(list(ratio.values()), s, rtol=1e-9)
    scaled = load_body(str(out.body_file))
    params = scaled.muscle_model.parameters
    assert params["paths"] == str((tmp_path / "a-s/a-s.paths.json").resolve())
    assert params["exact_paths"] == str(out.model_file.resolve())
    assert [m["name"] for m in json.loads(out.paths_file.read_text())["muscles"]] == \
        ["TRIlat", "TRImed", "BICshort", "BRA"]
    for old, new in zip(body.muscles, scaled.muscles):
        for key in ("optimal_fibre_length", "tendon_slack_length"):
            assert new.parameters[key] == pytest.approx(s * old.parameters[key], rel=1e-9)


def test_the_shipped_arm26_scales_with_its_surrogate_fitted_again(tmp_path, monkeypatch):
    """``nmloop scale`` on the shipped arm26 (made by ``nmloop model import --paths
    surrogate``, test_osim_bodies.py: a surrogate fitted at import for all six muscles, no
    exact_paths): scaled uniformly by s, the fit is asked again, of the scaled model, with
    the import report's samples and seed, and holds the six; the scaled body names it and no
    exact paths, keeps the shipped body's choices (seed activation, rigid tendon, ligament
    stiffness) and scales l_opt, l_s by the exact paths' l_MT ratio (s to 1e-9). The fit is
    a stand-in returning the shipped surrogate (the fit itself: test_path_fit.py)."""
    import muscle_model.path_fit as real
    from arm_dynamics.skeleton import plant_model

    body = load_body("arm26")
    shipped = body.path.parent
    fitted = json.loads((shipped / "arm26.import.json").read_text())["approximated"]["paths"]
    asked = []

    def import_paths(model, out_path, **kwargs):
        asked.append((model, kwargs["seed"], kwargs.get("n_samples")))
        real.write_json(json.loads((shipped / "arm26.paths.json").read_text()), out_path)
        return {"muscles": {m.name: {"length_rms_mm": 0.1, "length_max_mm": 0.3,
                                     "moment_arm_rms_mm": 0.2, "moment_arm_max_mm": 0.5}
                            for m in model.muscles}}

    _install_fit(monkeypatch, import_paths)
    model, _ = plant_model(body.plant.parameters["model_file"])
    s = 1.1
    settings, markers = _uniform_scaling(model, tmp_path, s, ARM26_PAIR)
    out = subject.scale_body_to_subject("arm26", settings, markers, np.array([0.0, 0.01]),
                                        "arm26-s", tmp_path / "arm26-s", source="synthetic")
    assert sorted(p.name for p in (tmp_path / "arm26-s").iterdir()) == \
        ["arm26-s.osim", "arm26-s.paths.json", "arm26-s.scale.json", "arm26-s.yaml"]
    ((scaled_model, seed, n),) = asked
    assert (seed, n) == (fitted["seed"], fitted["n_samples"])
    elbow = {j.name: j for j in model.joints}["r_elbow"].parent_location
    np.testing.assert_allclose({j.name: j for j in scaled_model.joints}["r_elbow"].parent_location,
                               s * np.asarray(elbow), rtol=1e-12)
    assert out.summary["paths"].startswith("fitted:")
    assert list(out.summary["path_fit"]["errors_mm"]) == list(body.muscle_names)
    ratio = out.summary["path_length_ratio_at_default_pose"]
    np.testing.assert_allclose([ratio[m] for m in body.muscle_names], s, rtol=1e-9)
    scaled = load_body(str(out.body_file))
    params = scaled.muscle_model.parameters
    assert params["paths"] == str(out.paths_file.resolve()) and "exact_paths" not in params
    assert params["activation_model"] == "seed" and "tendon" not in params
    assert scaled.plant.parameters["ligament_stiffness"] == 500.0
    for old, new in zip(body.muscles, scaled.muscles):
        for key in ("optimal_fibre_length", "tendon_slack_length"):
            assert new.parameters[key] == pytest.approx(s * old.parameters[key], rel=1e-9)
