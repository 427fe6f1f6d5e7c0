"""``nmloop model import`` / ``nmloop model check`` (issue 17 item 1), the parts that do not
need the path fit: never overwriting, leaving nothing on an error, ``--lock`` and ``--drop``,
the one-line errors of an unsupported element and of a truncated file, the report's read and
left-out sections, and the check's table from a given import report.

The path step itself (``muscle_model.path_fit.import_paths``) is tested where it is written;
here a stand-in replaces it only where a test is about what happens around it (an error in
it must leave no body; the files the command writes beside the paths), never as a proof that a
body's paths are right.
"""
from __future__ import annotations

import json
import re
import sys
import types
from pathlib import Path

import numpy as np
import pytest
import yaml

from arm_dynamics.osim import load_osim, parse_osim
from neuromuscular_bringup import model_import as mi
from neuromuscular_bringup.cli import main
from neuromuscular_bringup.model_import import body_description
from neuromuscular_common.errors import EXIT_BAD_INPUT

ROOT = Path(__file__).resolve().parents[4]
ARM26 = ROOT / "models/opensim-arm26/arm26.osim"
TSM = ROOT / "models/tsm-shoulder/TSM_subject_noWeight.osim"
ARM26_MUSCLES = ("TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA")


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(["model", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code: int, err: str, *contains: str) -> None:
    assert code == EXIT_BAD_INPUT
    lines = [ln for ln in err.strip().splitlines() if not ln.lstrip().startswith("paths [")]  # the bar
    assert len(lines) == 1, err
    for text in contains:
        assert text in lines[0], lines[0]


def nothing_written(parent: Path, out: Path) -> bool:
    """No body directory and no temporary directory left beside it."""
    return not out.exists() and not any(p.name.startswith(f".{out.name}.")
                                        for p in parent.iterdir())


@pytest.fixture
def stand_in_fit(monkeypatch):
    """A stand-in ``muscle_model.path_fit`` whose ``import_paths`` writes a file and returns
    the given per-muscle errors (or raises ``fail``); records its calls."""
    calls = []

    def install(errors=None, fail: Exception | None = None):
        def import_paths(model, out_path, *, sample_poses=None, n_samples=None, seed=0,
                         progress=None, paths=None, jobs=1):
            calls.append({"muscles": [m.name for m in model.muscles], "n_samples": n_samples,
                          "seed": seed, "poses": sample_poses(5, np.random.default_rng(seed))})
            if progress is not None:
                progress(0, len(model.muscles), "")
            if fail is not None:
                raise fail
            Path(out_path).write_text('{"stand-in": true}\n')
            if progress is not None:
                progress(len(model.muscles), len(model.muscles), "")
            return {"muscles": {m.name: dict(errors or {"length_rms_mm": 0.1, "length_max_mm": 0.3,
                                                       "moment_arm_rms_mm": 0.2,
                                                       "moment_arm_max_mm": 0.5})
                                for m in model.muscles}}

        module = types.ModuleType("muscle_model.path_fit")
        module.import_paths = import_paths
        monkeypatch.setitem(sys.modules, "muscle_model.path_fit", module)
        return calls

    return install


# ---------------------------------------------------------------- errors: one line, no body

def test_a_truncated_file_is_one_line_naming_it_and_nothing_is_written(tmp_path, capsys):
    bad = tmp_path / "arm26_cut.osim"
    text = ARM26.read_text()
    bad.write_text(text[: len(text) // 2])
    out = tmp_path / "body"
    code, _, err = run(capsys, "import", str(bad), "--name", "a", "--out", str(out))
    assert_one_line_error(code, err, str(bad), "not well-formed XML")
    assert nothing_written(tmp_path, out)


def test_an_unsupported_element_is_one_line_naming_the_file_and_element(tmp_path, capsys):
    """A joint type no reader supports: the line names the file and the joint, and says how
    to leave an element out or fix a coordinate."""
    text = ARM26.read_text()
    first = re.search(r"<(CustomJoint|PinJoint) name=\"([^\"]+)\"", text)
    tag, joint = first.group(1), first.group(2)
    start = first.start()
    end = text.index(f"</{tag}>", start)
    bad = tmp_path / "arm26_zebra.osim"
    bad.write_text(text[:start] + text[start:end].replace(f"<{tag} ", "<ZebraJoint ", 1)
                   + f"</ZebraJoint>" + text[end + len(f"</{tag}>"):])
    out = tmp_path / "body"
    code, _, err = run(capsys, "import", str(bad), "--name", "a", "--out", str(out))
    assert_one_line_error(code, err, str(bad), "ZebraJoint", joint, "--drop", "--lock")
    assert nothing_written(tmp_path, out)


@pytest.mark.parametrize("lock, message", [
    ("nonsense_coord=0.1", "no coordinate 'nonsense_coord'"),
    ("r_elbow_flex=9", "outside its range"),
    ("r_elbow_flex=-0.5", "outside its range"),
    ("r_elbow_flex", "not COORD=VALUE"),
    ("r_elbow_flex=abc", "not COORD=VALUE"),
    ("r_elbow_flex=nan", "not COORD=VALUE"),
])
def test_a_bad_lock_is_one_line_and_nothing_is_written(tmp_path, capsys, lock, message):
    out = tmp_path / "body"
    code, _, err = run(capsys, "import", str(ARM26), "--name", "a", "--out", str(out),
                       "--lock", lock)
    assert_one_line_error(code, err, message)
    assert nothing_written(tmp_path, out)


def test_a_lock_within_the_range_bounds_is_accepted_and_the_range_is_the_files():
    model = load_osim(ARM26, urdf_skeleton=False)
    c = {c.name: c for c in model.coordinates}["r_elbow_flex"]
    lo, hi = map(float, c.range)
    mi.check_locks(model, {"r_elbow_flex": lo})
    mi.check_locks(model, {"r_elbow_flex": hi})
    with pytest.raises(mi.ModelImportError, match="outside its range"):
        mi.check_locks(model, {"r_elbow_flex": np.nextafter(hi, np.inf)})


def test_a_lock_on_a_coupled_coordinate_is_refused():
    """A coupler's dependent coordinate is set by the coupling: lock its independent one."""
    text = ARM26.read_text().replace(
        "<ConstraintSet name=\"constraintset\">\n\t\t\t<objects />",
        "<ConstraintSet name=\"constraintset\">\n\t\t\t<objects>"
        "<CoordinateCouplerConstraint name=\"elbow_follows\">"
        "<independent_coordinate_names>r_shoulder_elev</independent_coordinate_names>"
        "<dependent_coordinate_name>r_elbow_flex</dependent_coordinate_name>"
        "<coupled_coordinates_function><LinearFunction><coefficients>0.5 1</coefficients>"
        "</LinearFunction></coupled_coordinates_function></CoordinateCouplerConstraint>"
        "</objects>")
    model = parse_osim(text, "coupled.osim", urdf_skeleton=False)
    assert [c.dependent for c in model.couplers] == ["r_elbow_flex"]
    with pytest.raises(mi.ModelImportError, match="CoordinateCouplerConstraint 'elbow_follows'"):
        mi.check_locks(model, {"r_elbow_flex": 1.0})
    mi.check_locks(model, {"r_shoulder_elev": 0.1})


def test_the_fits_poses_hold_locks_follow_couplers_and_stay_in_range():
    """pose_sampler: free coordinates uniform within their ranges, a locked one at its lock,
    a coupled one at scale·f(independent) (OpenSim's CoordinateCouplerConstraint), the same
    poses for the same seed."""
    text = ARM26.read_text().replace(
        "<ConstraintSet name=\"constraintset\">\n\t\t\t<objects />",
        "<ConstraintSet name=\"constraintset\">\n\t\t\t<objects>"
        "<CoordinateCouplerConstraint name=\"elbow_follows\">"
        "<independent_coordinate_names>r_shoulder_elev</independent_coordinate_names>"
        "<dependent_coordinate_name>r_elbow_flex</dependent_coordinate_name>"
        "<coupled_coordinates_function><LinearFunction><coefficients>0.5 1</coefficients>"
        "</LinearFunction></coupled_coordinates_function></CoordinateCouplerConstraint>"
        "</objects>")
    model = parse_osim(text, "coupled.osim", urdf_skeleton=False)
    sample = mi.pose_sampler(model)
    q = sample(400, np.random.default_rng(7))
    names = model.coordinate_names
    s, e = names.index("r_shoulder_elev"), names.index("r_elbow_flex")
    lo, hi = {c.name: c.range for c in model.coordinates}["r_shoulder_elev"]
    assert q.shape == (400, 2) and np.all((q[:, s] >= lo) & (q[:, s] <= hi))
    np.testing.assert_allclose(q[:, e], 0.5 * q[:, s] + 1.0, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(sample(400, np.random.default_rng(7)), q)
    _, root = mi.read_model_xml(TSM)
    mi.apply_locks(root.find("Model"), {"ground_thorax_ty": 0.01})
    tsm = parse_osim(mi._xml_text(root), str(TSM), urdf_skeleton=False)
    q = mi.pose_sampler(tsm)(300, np.random.default_rng(1))
    ranges = np.array([c.range for c in tsm.coordinates])
    assert np.all(q[:, tsm.coordinate_names.index("ground_thorax_ty")] == 0.01)
    assert np.all((q >= ranges[:, 0]) & (q <= ranges[:, 1]))


def test_a_muscle_whose_path_cannot_be_computed_leaves_no_body(tmp_path, capsys, stand_in_fit):
    """An error of the path step, after the .osim, meshes and URDF were written into the
    temporary directory: one line naming the file, and none of them is left."""
    from arm_dynamics.osim import OsimError

    stand_in_fit(fail=OsimError(f"{ARM26}: Thelen2003Muscle 'BRA'/GeometryPath: the path "
                                "cannot be computed at a sample pose"))
    out = tmp_path / "body"
    code, _, err = run(capsys, "import", str(ARM26), "--name", "a", "--out", str(out))
    assert_one_line_error(code, err, str(ARM26), "'BRA'")
    assert nothing_written(tmp_path, out)


def test_a_fit_without_errors_for_a_muscle_writes_no_body(tmp_path, capsys, stand_in_fit):
    stand_in_fit(errors={"length_rms_mm": 0.1})
    out = tmp_path / "body"
    code, _, err = run(capsys, "import", str(ARM26), "--name", "a", "--out", str(out))
    assert_one_line_error(code, err, "length_max_mm", "no body written")
    assert nothing_written(tmp_path, out)


# ---------------------------------------------------------------- never overwrite

def test_an_existing_body_file_is_never_overwritten(tmp_path, capsys, stand_in_fit):
    calls = stand_in_fit()
    out = tmp_path / "bodies"
    out.mkdir()
    kept = out / "a.import.json"
    kept.write_text("mine\n")
    code, _, err = run(capsys, "import", str(ARM26), "--name", "a", "--out", str(out))
    assert_one_line_error(code, err, str(kept), "never overwrites")
    assert kept.read_text() == "mine\n" and sorted(p.name for p in out.iterdir()) == ["a.import.json"]
    assert calls == []            # refused before any work


def test_a_second_import_is_refused_and_another_name_goes_beside(tmp_path, capsys, stand_in_fit):
    """What the command writes beside the paths (stand-in path step): the body loads, the
    .osim is the source's bytes, the URDF is written for a URDF-able model; then the same
    name again is refused, and another name goes into the same directory."""
    from neuromuscular_common.body import load_body

    stand_in_fit()
    out = tmp_path / "bodies"
    code, stdout, _ = run(capsys, "import", str(ARM26), "--name", "a", "--out", str(out),
                          "--quiet")
    assert code == 0, stdout
    assert f"body a written to {out / 'a.yaml'}" in stdout and "6/6 muscles within" in stdout
    names = sorted(p.name for p in out.iterdir())
    assert names == ["a.import.json", "a.osim", "a.paths.json", "a.urdf", "a.yaml"]
    assert (out / "a.osim").read_bytes() == ARM26.read_bytes()
    body = load_body(str(out / "a.yaml"))
    assert body.muscle_names == ARM26_MUSCLES
    assert body.plant.parameters["model_file"] == str((out / "a.osim").resolve())
    assert body.muscle_model.parameters["paths"] == str((out / "a.paths.json").resolve())
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    code, _, err = run(capsys, "import", str(ARM26), "--name", "a", "--out", str(out))
    assert_one_line_error(code, err, "exists", "never overwrites")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    code, _, _ = run(capsys, "import", str(ARM26), "--name", "b", "--out", str(out), "--quiet")
    assert code == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(names + [n.replace("a.", "b.", 1)
                                                                    for n in names])
    # the same file, name and options elsewhere: the same bytes (no time stamp, no path)
    again = tmp_path / "again"
    assert run(capsys, "import", str(ARM26), "--name", "a", "--out", str(again), "--quiet")[0] == 0
    assert {p.name: p.read_bytes() for p in again.iterdir()} == before


# ---------------------------------------------------------------- --lock and --drop edits

def test_locks_are_written_into_the_copy_and_the_report(tmp_path, stand_in_fit):
    calls = stand_in_fit()
    locks = {f"ground_thorax_{k}": 0.0 for k in ("tx", "ty", "tz")}
    locks["elbow_flexion"] = 0.5
    res = mi.import_model(TSM, "tsm", tmp_path / "tsm",
                          locks=[f"{k}={v}" for k, v in locks.items()], n_samples=7, seed=3)
    copy = load_osim(tmp_path / "tsm" / "tsm.osim", urdf_skeleton=False)
    coords = {c.name: c for c in copy.coordinates}
    source = {c.name: c for c in load_osim(TSM, urdf_skeleton=False).coordinates}
    for name, c in coords.items():
        if name in locks:
            assert c.locked and c.default_value == locks[name]
        else:   # everything else as in the file
            assert (c.locked, c.default_value, c.range) == (source[name].locked,
                                                           source[name].default_value,
                                                           source[name].range)
    r = res.report
    assert r["locks"] == locks
    assert r["read"]["coordinates_locked"] == [n for n in coords if n in locks]
    assert r["model_file"]["edited"] and r["source"]["sha256"] == mi.sha256(TSM.read_bytes())
    assert [{k: v for k, v in c.items() if k != "poses"} for c in calls] == \
        [{"muscles": [m.name for m in copy.muscles], "n_samples": 7, "seed": 3}]
    # the fit samples the body's joints (the locked coordinates are not joints) on poses that
    # close the AC loop (projected with the plant's tolerance, 1e-12 m)
    poses = calls[0]["poses"]
    joints = mi.body_joints(copy)
    assert joints == tuple(n for n in copy.coordinate_names if n not in locks)
    assert poses.shape == (5, len(joints))
    assert np.ptp(poses[:, joints.index("shoulder_elv")]) > 0
    from arm_dynamics.osim_multibody import OsimMultibody
    multibody = OsimMultibody(copy)
    ranges = np.array([coords[j].range for j in joints])
    for row in poses:
        assert np.linalg.norm(multibody.constraint_gap(row)) <= 1e-11
        assert np.all((row >= ranges[:, 0]) & (row <= ranges[:, 1]))   # where the fit scales

    # the meshes the TSM names, from its Geometry/, and its licence; not URDF-able (the
    # ScapulothoracicJoint), said why
    geometry = sorted(p.name for p in (TSM.parent / "Geometry").iterdir())
    assert r["files"]["meshes"] == [f"Geometry/{g}" for g in geometry]
    for g in geometry:
        assert (tmp_path / "tsm" / "Geometry" / g).read_bytes() == \
            (TSM.parent / "Geometry" / g).read_bytes()
    assert r["files"]["licences"] == ["LICENSE"] and (tmp_path / "tsm" / "LICENSE").exists()
    assert r["files"]["urdf"] is None and r["files"]["urdf_not_written"].startswith(f"{TSM.name}: ")
    assert not (tmp_path / "tsm" / "tsm.urdf").exists()


def test_projected_poses_stay_near_their_draws_and_in_range():
    """Uniform draws over the TSM's ±π scapula ranges projected onto the AC loop wind whole
    turns (the polynomial then extrapolates); the sampler keeps the poses the projection
    moves by at most MAX_PROJECTION_CHANGE and that stay in the ranges."""
    model = load_osim(TSM, urdf_skeleton=False)
    joints = mi.body_joints(model)
    rng = np.random.default_rng(7)
    poses = mi.joint_pose_sampler(model, joints)(20, rng)
    coords = {c.name: c for c in model.coordinates}
    ranges = np.array([coords[j].range for j in joints])
    assert np.all((poses >= ranges[:, 0]) & (poses <= ranges[:, 1]))
    draws = mi.pose_sampler(model)(20, np.random.default_rng(7))[:, [model.coordinate_names.index(j) for j in joints]]
    from arm_dynamics.osim_multibody import OsimMultibody
    moved = [np.abs(OsimMultibody(model).project(d)[0] - d).max() for d in draws]
    assert max(moved) > mi.MAX_PROJECTION_CHANGE      # what would be kept without the rule


def test_the_poses_of_a_welded_loop_are_projected_onto_the_weld():
    """A WeldConstraint closes a loop as a PointConstraint does: the fit's poses are the
    plant's, the weld closed (arm_dynamics' two welded chains, ranges ±0.3 rad about the
    defaults so that the projections stay near their draws)."""
    from arm_dynamics.osim_multibody import PROJECTION_TOLERANCE, OsimMultibody

    text = (ROOT / "ros2_ws/src/arm_dynamics/test/data/weld_loop.osim").read_text(encoding="utf-8")
    text, n = re.subn(r"(<default_value>([^<]+)</default_value>\s*<!--[^>]*-->\s*)<range>-3 3</range>",
                      lambda m: f"{m.group(1)}<range>{float(m.group(2)) - 0.3} {float(m.group(2)) + 0.3}</range>",
                      text)
    assert n == 8
    model = parse_osim(text, "w.osim", urdf_skeleton=False)
    joints = mi.body_joints(model)
    poses = mi.joint_pose_sampler(model, joints)(10, np.random.default_rng(3))
    mb = OsimMultibody(model)
    assert max(np.linalg.norm(mb.constraint_gap(q)) for q in poses) <= PROJECTION_TOLERANCE
    ranges = np.array([{c.name: c for c in model.coordinates}[j].range for j in joints])
    assert np.all((poses >= ranges[:, 0]) & (poses <= ranges[:, 1]))
    draws = mi.pose_sampler(model)(10, np.random.default_rng(3))
    assert min(np.linalg.norm(mb.constraint_gap(d)) for d in draws) > 0.1     # open without the projection


def test_drop_removes_a_wrap_with_its_path_wraps_and_a_muscle(tmp_path, stand_in_fit):
    stand_in_fit()
    text = ARM26.read_text()
    _, root = mi.read_model_xml(ARM26)
    wraps = mi.read_counts(load_osim(ARM26), root.find("Model"))["wraps"]
    wrapped = re.findall(r"<wrap_object>TRIlonghh</wrap_object>", text)
    assert wrapped
    res = mi.import_model(ARM26, "a", tmp_path / "a", drops=["wrap:TRIlonghh", "BRA"])
    copy = (tmp_path / "a" / "a.osim").read_text()
    assert "TRIlonghh" not in copy
    model = load_osim(tmp_path / "a" / "a.osim")
    assert [m.name for m in model.muscles] == list(ARM26_MUSCLES[:-1])
    assert all("TRIlonghh" not in m.wrap_objects for m in model.muscles)
    dropped = res.report["left_out"]["dropped"]
    assert [(d["kind"], d["why"]) for d in dropped] == [("wrap", "--drop"), ("muscle", "--drop")]
    assert "WrapEllipsoid 'TRIlonghh'" in dropped[0]["element"]
    assert len(dropped[0]["also"]) == len(wrapped)
    assert dropped[1]["element"] == "ForceSet/Thelen2003Muscle 'BRA'" and dropped[1]["also"] == []
    assert res.report["read"]["wraps"] == {**wraps, "WrapEllipsoid": wraps["WrapEllipsoid"] - 1}
    assert list(res.report["approximated"]["paths"]["muscles"]) == list(ARM26_MUSCLES[:-1])


@pytest.mark.parametrize("drop, message", [
    ("nothing_called_this", "no muscle or force or constraint or wrap named"),
    ("wrap:BRA", "no wrap named 'BRA'"),
    ("bone:BRA", "unknown kind 'bone'"),
])
def test_a_bad_drop_is_one_line(tmp_path, capsys, drop, message):
    out = tmp_path / "body"
    code, _, err = run(capsys, "import", str(ARM26), "--name", "a", "--out", str(out),
                       "--drop", drop)
    assert_one_line_error(code, err, message)
    assert nothing_written(tmp_path, out)


def test_an_ambiguous_drop_asks_for_the_kind():
    _, root = mi.read_model_xml(ARM26)
    model = root.find("Model")
    muscle = model.find("ForceSet/objects/Thelen2003Muscle")
    wrap = next(model.iter("WrapCylinder"))
    wrap.set("name", muscle.get("name"))
    with pytest.raises(mi.ModelImportError, match="give KIND:NAME"):
        mi.apply_drops(model, [muscle.get("name")], "x.osim")
    assert [d.kind for d in mi.apply_drops(model, [f"wrap:{muscle.get('name')}"], "x.osim")] == ["wrap"]


# ---------------------------------------------------------------- the report's sections

def _xml_count(text: str, pattern: str) -> int:
    return len(re.findall(pattern, text))


@pytest.mark.parametrize("path", [ARM26, TSM, ROOT / "models/limblab-monkey-arm/monkeyArm_current.osim"])
def test_the_read_section_counts_what_the_file_holds(path):
    """Counts against the file's text, counted another way (regular expressions on the
    XML), and the model's documented figures (models/README.md)."""
    whole = path.read_text()
    text = whole[whole.index("<BodySet"):]   # not the <defaults> of OpenSim 3
    model = load_osim(path, urdf_skeleton=False)
    _, root = mi.read_model_xml(path)
    read = mi.read_counts(model, root.find("Model"))
    muscles = {cls: _xml_count(text, rf"<{cls} name=") for cls in
               ("Thelen2003Muscle", "Millard2012EquilibriumMuscle", "Schutte1993Muscle_Deprecated")}
    assert read["muscles"] == {k: v for k, v in muscles.items() if v}
    assert read["markers"] == _xml_count(text, r"<Marker name=")
    wraps = {cls: _xml_count(text, rf"<{cls} name=") for cls in
             ("WrapCylinder", "WrapEllipsoid", "WrapSphere", "WrapTorus")}
    assert read["wraps"] == {k: v for k, v in wraps.items() if v}
    assert read["coordinates"] == _xml_count(text, r"<Coordinate name=")
    assert sum(read["joints"].values()) == read["bodies"]     # a tree: one joint per body
    documented = {"arm26.osim": (2, 6, 3), "TSM_subject_noWeight.osim": (17, 33, 24),
                  "monkeyArm_current.osim": (7, 39, 13)}[path.name]
    assert (read["coordinates"], sum(read["muscles"].values()), read["markers"]) == documented


def test_the_left_out_section_lists_what_was_read_past_and_dropped():
    model = load_osim(TSM, urdf_skeleton=False)
    drop = mi.Drop("muscle", "BIC_long", "ForceSet/Millard2012EquilibriumMuscle 'BIC_long'")
    left = mi.left_out(model, [drop])
    text = TSM.read_text()
    actuators = re.findall(r"<CoordinateActuator name=\"([^\"]+)\"", text)
    past = [d["element"] for d in left["read_past"]]
    # the reserves are read (OsimModel.coordinate_actuators), not read past
    assert [a.name for a in model.coordinate_actuators] == actuators and len(actuators) == 17
    assert not [e for e in past if e.startswith("ForceSet/")]
    assert len(past) == len(model.skipped) and all(d["why"] for d in left["read_past"])
    assert left["dropped"] == [{"element": drop.element, "kind": "muscle", "why": "--drop",
                                "also": []}]
    assert left["unread_constraints"] == []            # the AC PointConstraint is read


def test_path_errors_take_mm_or_m_and_judge_the_acceptance():
    result = {"muscles": {"a": {"length_rms": 0.0005, "length_max": 0.002,     # m, path_fit's
                                "moment_arm_rms": 0.001, "moment_arm_max_m": 0.003, "n": 250},
                          "b": {"length_rms_mm": 0.51, "length_max_mm": 1.0,
                                "moment_arm_rms_mm": 0.1, "moment_arm_max_mm": 0.1}}}
    errors = mi.path_errors(result, ["a", "b"], "x.osim")
    assert errors["a"]["length_rms_mm"] == pytest.approx(0.5, rel=1e-12)
    assert errors["a"]["pass"] is True           # at the bounds: within
    assert errors["a"]["heldout_poses"] == 250 and "heldout_poses" not in errors["b"]
    assert errors["b"]["pass"] is False          # 0.51 mm RMS > 0.5
    with pytest.raises(mi.ModelImportError, match="'c'"):
        mi.path_errors(result, ["a", "c"], "x.osim")


# ---------------------------------------------------------------- nmloop model check

def _checked_body(tmp_path: Path, errors: dict, left: dict | None = None, read: dict | None = None) -> Path:
    """An arm26 body (its packaged paths) with an import report of the given errors (and
    ``read`` section, if given)."""
    model = load_osim(ARM26)
    body = body_description(model, str(ARM26), "c", "check test", "opensim-arm26", "thelen2003")
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    report = {"format": 1, "model_file": {"file": "c.osim", "sha256": mi.sha256(ARM26.read_bytes())},
              "locks": {"r_shoulder_elev": 0.0},
              "approximated": {"paths": {"muscles": errors}},
              "left_out": left or {"read_past": [], "unread_constraints": [], "dropped": []}}
    if read is not None:
        report["read"] = read
    (tmp_path / "c.import.json").write_text(json.dumps(report))
    return path


def _row(l_rms, l_max, a_rms, a_max):
    return {"length_rms_mm": l_rms, "length_max_mm": l_max, "moment_arm_rms_mm": a_rms,
            "moment_arm_max_mm": a_max}


def test_model_check_prints_the_table_and_exits_1_when_a_muscle_fails(tmp_path, capsys):
    errors = {m: _row(0.1, 0.4, 0.3, 1.0) for m in ARM26_MUSCLES}
    errors["BRA"] = _row(0.2, 2.5, 0.3, 1.0)            # max length error over 2 mm
    errors["TRImed"] = _row(0.2, 1.5, 1.2, 2.0)         # moment arm RMS over 1 mm
    left = {"read_past": [{"element": "ForceSet/X 'y'", "why": "a force"}],
            "unread_constraints": [],
            "dropped": [{"element": "ForceSet/Thelen2003Muscle 'z'", "kind": "muscle",
                         "why": "--drop", "also": []}]}
    read = {"passive_forces": ["ForceSet/CoordinateLimitForce 'elbow'", "ForceSet/Ligament 'l'"]}
    code, out, _ = run(capsys, "check", str(_checked_body(tmp_path, errors, left, read)))
    assert code == 1
    assert "passive forces applied: ForceSet/CoordinateLimitForce 'elbow', ForceSet/Ligament 'l'" in out
    rows = {line.split()[0]: line for line in out.splitlines() if line.split()
            and line.split()[0] in ARM26_MUSCLES}
    assert set(rows) == set(ARM26_MUSCLES)
    assert {m for m, line in rows.items() if line.endswith("FAIL")} == {"BRA", "TRImed"}
    assert all(line.endswith("pass") for m, line in rows.items() if m not in ("BRA", "TRImed"))
    assert rows["BRA"].split()[1:5] == ["0.200", "2.500", "0.300", "1.000"]
    assert "4/6 muscles pass; failing: TRImed, BRA" in out
    assert "dropped (--drop): ForceSet/Thelen2003Muscle 'z'" in out
    assert "read past: ForceSet/X 'y': a force" in out
    assert "locked: r_shoulder_elev = 0" in out


def test_model_check_exits_0_when_every_muscle_passes(tmp_path, capsys):
    errors = {m: _row(0.5, 2.0, 1.0, 3.0) for m in ARM26_MUSCLES}   # the bounds pass
    code, out, _ = run(capsys, "check", str(_checked_body(tmp_path, errors)))
    assert code == 0 and "6/6 muscles pass" in out and "left out: nothing" in out


def test_model_check_refuses_a_report_of_other_muscles_or_none(tmp_path, capsys):
    errors = {m: _row(0.1, 0.1, 0.1, 0.1) for m in ARM26_MUSCLES[:-1]}
    body = _checked_body(tmp_path, errors)
    code, _, err = run(capsys, "check", str(body))
    assert_one_line_error(code, err, "c.import.json", "are not the body's")
    (tmp_path / "c.import.json").unlink()
    code, _, err = run(capsys, "check", str(body))
    assert_one_line_error(code, err, "c.import.json", "no import report")


def test_progress_bar_lines_on_a_stream(tmp_path):
    import io

    stream = io.StringIO()
    bar = mi.ProgressBar("paths", stream, width=10)
    for k in range(0, 34):
        bar(k, 33, f"m{k}")
    lines = stream.getvalue().splitlines()
    assert lines[0].startswith("  paths [----------] 0/33")
    assert lines[-1] == "  paths [##########] 33/33 m33"
    assert len(lines) == 11                       # one per tenth, not one per muscle


@pytest.mark.parametrize("text, message", [
    ("elbow_flexion=0:x", "not COORD=LO:HI"),
    ("elbow_flexion=1:0.5", "not COORD=LO:HI"),
    ("no_such=0:1", "no coordinate 'no_such'"),
    ("elbow_flexion=0.5:1.0", "--range 0.5:1 leaves out its default value"),
])
def test_a_bad_range_is_one_line_and_nothing_is_written(tmp_path, capsys, text, message):
    out = tmp_path / "tsm"
    code, _, err = run(capsys, "import", str(TSM), "--name", "tsm", "--out", str(out),
                       "--range", text)
    assert code == 2 and len(err.strip().splitlines()) == 1 and message in err, err
    assert nothing_written(tmp_path, out)


def test_ranges_are_written_into_the_copy_and_the_fit_samples_within_them(tmp_path, stand_in_fit):
    calls = stand_in_fit()
    ranges = {"shoulder_elv": (0.1, 0.6), "plane_elv": (-0.2, 0.3)}
    res = mi.import_model(TSM, "tsm", tmp_path / "tsm", n_samples=7,
                          ranges=[f"{k}={lo}:{hi}" for k, (lo, hi) in ranges.items()])
    copy = {c.name: c for c in load_osim(tmp_path / "tsm" / "tsm.osim",
                                         urdf_skeleton=False).coordinates}
    for k, (lo, hi) in ranges.items():
        assert copy[k].range == (lo, hi)
    assert res.report["ranges"] == {k: list(v) for k, v in ranges.items()}
    joints = mi.body_joints(load_osim(tmp_path / "tsm" / "tsm.osim", urdf_skeleton=False))
    poses = calls[0]["poses"]
    for k, (lo, hi) in ranges.items():
        col = poses[:, joints.index(k)]
        assert np.all((col >= lo) & (col <= hi))
