"""``nmloop model import``: the per-muscle mix of path models of ``--paths auto`` and the options
that set a body's project extras (spinal rows, plant and kind parameters, description, curve
set). The path step is a stand-in here (it writes a known surrogate and returns given errors):
these tests are about what the command makes of the fit's result, never a proof that a body's
paths are right (muscle_model's test_path_fit.py, test_mixed_paths.py)."""
from __future__ import annotations

import json
import sys
import types
from pathlib import Path

import numpy as np
import pytest
import yaml

from arm_dynamics.osim import load_osim
from muscle_model.hill_muscles import HILL_MTU, HillMuscles
from muscle_model.mixed_paths import MixedPaths
from muscle_model.path_surrogate import DATA_DIR, load_path_surrogate
from neuromuscular_bringup import model_import as mi
from neuromuscular_bringup.cli import main
from neuromuscular_common.body import load_body
from neuromuscular_common.errors import EXIT_BAD_INPUT
from neuromuscular_common.parameters import resolve

ROOT = Path(__file__).resolve().parents[4]
ARM26 = ROOT / "models/opensim-arm26/arm26.osim"
ARM26_MUSCLES = ("TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA")
PASS = {"length_rms_mm": 0.1, "length_max_mm": 0.3, "moment_arm_rms_mm": 0.2,
        "moment_arm_max_mm": 0.5}
FAIL = {"length_rms_mm": 0.9, "length_max_mm": 2.4, "moment_arm_rms_mm": 0.2,
        "moment_arm_max_mm": 0.5}


@pytest.fixture
def fit(monkeypatch):
    """A stand-in ``muscle_model.path_fit.import_paths``: writes the packaged arm26 surrogate
    (over the body's joints, every muscle) and returns ``errors`` (muscle → row)."""
    def install(errors):
        import muscle_model.path_fit as real

        def import_paths(model, out_path, **_):
            real.write_json(json.loads((DATA_DIR / "opensim-arm26.json").read_text()), out_path)
            return {"muscles": {m.name: dict(errors[m.name]) for m in model.muscles}}

        module = types.ModuleType("muscle_model.path_fit")
        module.import_paths, module.write_json = import_paths, real.write_json
        monkeypatch.setitem(sys.modules, "muscle_model.path_fit", module)
    return install


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(["model", *argv])
    out, err = capsys.readouterr()
    return code, out, err


# ---------------------------------------------------------------- (A) --paths auto, per muscle

def test_auto_keeps_the_surrogate_of_the_passing_muscles_and_exact_paths_for_the_rest(
        tmp_path, capsys, fit):
    fit({m: FAIL if m in ("TRIlong", "BIClong") else PASS for m in ARM26_MUSCLES})
    out = tmp_path / "b"
    code, stdout, _ = run(capsys, "import", str(ARM26), "--name", "a", "--out", str(out), "--quiet")
    assert code == 0
    assert "exact geometry (a.osim, slower) for TRIlong, BIClong" in stdout
    surrogate = json.loads((out / "a.paths.json").read_text())
    assert [m["name"] for m in surrogate["muscles"]] == ["TRIlat", "TRImed", "BICshort", "BRA"]
    paths = json.loads((out / "a.import.json").read_text())["approximated"]["paths"]
    assert paths["used"] == "mixed" and paths["file"] == "a.paths.json"
    assert paths["exact_file"] == "a.osim"
    assert paths["surrogate_muscles"] == ["TRIlat", "TRImed", "BICshort", "BRA"]
    assert paths["exact_muscles"] == ["TRIlong", "BIClong"]
    body = load_body(str(out / "a.yaml"))
    params = body.muscle_model.parameters
    assert params["paths"] == str((out / "a.paths.json").resolve())
    assert params["exact_paths"] == str((out / "a.osim").resolve())
    muscles = HillMuscles(body, resolve(HILL_MTU.parameters, dict(params)))
    assert isinstance(muscles.paths, MixedPaths)
    assert muscles.paths.exact_muscles == ("TRIlong", "BIClong")
    # the surrogate rows are the packaged surrogate's
    q = np.array([0.3, 1.1])
    lengths, _ = muscles.paths.lengths_and_moment_arms(q)
    full = load_path_surrogate("opensim-arm26").lengths(q)
    assert lengths[ARM26_MUSCLES.index("BRA")] == full[ARM26_MUSCLES.index("BRA")]
    code, text, _ = run(capsys, "check", str(out / "a.yaml"))
    assert code == 0 and "4/6 muscles pass" in text
    assert "the exact geometry of its .osim for TRIlong, BIClong" in text


@pytest.mark.parametrize("failing, used, files", [
    ((), "surrogate", ["a.import.json", "a.osim", "a.paths.json", "a.urdf", "a.yaml"]),
    (ARM26_MUSCLES, "exact", ["a.import.json", "a.osim", "a.urdf", "a.yaml"]),
])
def test_auto_is_all_surrogate_or_all_exact_when_every_or_no_muscle_passes(
        tmp_path, fit, failing, used, files):
    fit({m: FAIL if m in failing else PASS for m in ARM26_MUSCLES})
    result = mi.import_model(ARM26, "a", tmp_path / "b")
    paths = result.report["approximated"]["paths"]
    assert paths["used"] == used
    assert sorted(p.name for p in (tmp_path / "b").iterdir()) == files
    assert paths["exact_muscles"] == (list(ARM26_MUSCLES) if failing else [])
    params = yaml.safe_load((tmp_path / "b/a.yaml").read_text())["muscles"]["parameters"]
    assert "exact_paths" not in params
    assert params["paths"] == ("./a.osim" if failing else "./a.paths.json")


# ---------------------------------------------------------------- (B) the body's project choices

def test_spinal_rows_settings_description_and_curve_set_are_written_and_recorded(tmp_path, fit):
    fit({m: PASS for m in ARM26_MUSCLES})
    result = mi.import_model(
        ARM26, "a", tmp_path / "b", description="my arm",
        spinal_rows=["TRIlong=triceps", "BIClong=biceps", "BRA=none"],
        settings=["plant.ligaments=true", "plant.ligament_stiffness=500",
                  "muscles.activation_model=seed"], curve_set="millard2012")
    body = yaml.safe_load((tmp_path / "b/a.yaml").read_text())
    assert body["description"] == "my arm"
    rows = {m["name"]: m["spinal_row"] for m in body["muscles"]["list"]}
    # given ones, then the names' (TRIlat, TRImed, BICshort have no row by name in arm26)
    from afferent_mapper.segments import row_for_muscle
    assert rows == {"TRIlong": "triceps", "BIClong": "biceps", "BRA": None,
                    **{m: row_for_muscle(m) for m in ("TRIlat", "TRImed", "BICshort")}}
    plant = body["plant"]["parameters"]
    assert plant["ligaments"] is True and plant["ligament_stiffness"] == 500.0
    assert plant["dampers"] is False                       # the import's, not set
    params = body["muscles"]["parameters"]
    assert params["activation_model"] == "seed" and params["curve_set"] == "millard2012"
    # Thelen muscles on Millard's curves: no per-muscle curve set, no Thelen curve properties
    assert all("curve_set" not in m and "curve_properties" not in m
               for m in body["muscles"]["list"])
    options = result.report["body_options"]
    assert options["spinal_rows"] == {"TRIlong": "triceps", "BIClong": "biceps", "BRA": None}
    assert options["set"] == {"plant": {"ligaments": True, "ligament_stiffness": 500.0},
                              "muscles": {"activation_model": "seed"}}
    assert options["curve_set_replaces"] == {m: "thelen2003" for m in ARM26_MUSCLES}
    assert load_body(str(tmp_path / "b/a.yaml")).muscle_names == ARM26_MUSCLES   # it loads
    # without the choices: the .osim's semantics, the class's own curves and properties
    fit({m: PASS for m in ARM26_MUSCLES})
    plain = yaml.safe_load(mi.import_model(ARM26, "a", tmp_path / "c").body_file.read_text())
    assert plain["plant"]["parameters"]["ligaments"] is False
    assert plain["muscles"]["parameters"]["curve_set"] == "thelen2003"
    assert plain["muscles"]["list"][0]["curve_properties"]["FmaxTendonStrain"] == 0.033


@pytest.mark.parametrize("argv, message", [
    (["--spinal-row", "TRIlong"], "not MUSCLE=ROW"),
    (["--spinal-row", "TRIlong=tricep"], "'tricep' is not a row of P Table 3.3"),
    (["--spinal-row", "biceps=biceps"], "no muscle 'biceps'; the muscles are TRIlong"),
    (["--spinal-row", "BRA=biceps", "--spinal-row", "BRA=none"], "is given two rows"),
    (["--set", "plant.ligament_stiffness"], "not SECTION.PARAM=VALUE"),
    (["--set", "spindles.x=1"], "unknown section 'spindles'"),
    (["--set", "plant.stiffness=1"], "has no parameter 'stiffness'"),
    (["--set", "plant.ligament_stiffness=stiff"], "takes a float"),
    (["--set", "plant.ligament_stiffness=-5"], "ligament_stiffness"),
    (["--set", "plant.ligaments=1"], "takes a bool"),
    (["--set", "muscles.activation_model=fast"], "must be one of ['seed', 'opensim']"),
    (["--set", "muscles.paths=x.json"], "written by the import (--paths)"),
    (["--set", "plant.model_file=x.osim"], "written by the import"),
    (["--curve-set", "hill"], "--curve-set 'hill': one of thelen2003, millard2012"),
    (["--description", " "], "--description: an empty text"),
])
def test_a_bad_choice_is_one_line_exit_2_and_nothing_is_written(tmp_path, capsys, fit, argv,
                                                                message):
    fit({m: PASS for m in ARM26_MUSCLES})
    out = tmp_path / "b"
    code, _, err = run(capsys, "import", str(ARM26), "--name", "a", "--out", str(out), "--quiet",
                       *argv)
    assert code == EXIT_BAD_INPUT
    assert len(err.strip().splitlines()) == 1 and message in err, err
    assert not out.exists()
