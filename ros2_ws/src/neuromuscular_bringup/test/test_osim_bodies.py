"""The shipped bodies ``arm26`` and ``limblab-arm`` are what ``nmloop model import`` makes of
their models (issue 17 item 4), with the project's choices given as options (:data:`IMPORTS`):

    nmloop model import models/opensim-arm26/arm26.osim --name arm26 \\
        --out ros2_ws/src/neuromuscular_common/neuromuscular_common/bodies/arm26 \\
        --spinal-row TRIlong=triceps ... --set plant.ligaments=true ... --description "..."

(``python ros2_ws/src/neuromuscular_bringup/test/test_osim_bodies.py NAME OUT`` runs it). The
body directories are shipped without the mesh copies (``Geometry/``: the repository has them
beside the models, and no part of the loop reads them).

The import fits the path surrogate on the model's own geometry (measured: arm26 ≈ 100 s,
limblab-arm 238 s of CPU; run again, each fit wrote the committed NAME.paths.json and errors
byte for byte): too slow for the unit tests. So the tests here are

* every file but the fit's: the command run again with its path step replaying the committed
  fit (``NAME.paths.json`` and the errors of ``NAME.import.json``, after checking that the
  step is asked for the model's own paths over the body's joints with the default samples and
  seed) writes the shipped files byte for byte;
* the fit's result: the committed surrogate's errors at the fit's own held-out poses (drawn
  again as ``path_fit.import_paths`` draws them: ``SeedSequence(seed).spawn(2)[1]``,
  :func:`model_import.joint_pose_sampler`) against the exact geometry are the report's, and
  they meet the acceptance; the muscles that miss it are on the exact paths.
"""
from __future__ import annotations

import json
import sys
import types
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[4]
BODIES = ROOT / "ros2_ws/src/neuromuscular_common/neuromuscular_common/bodies"

#: name → (source .osim in the repository, the import's options)
#: Both keep the dynamics the scenarios and tests were made on (the bodies shipped before:
#: ``body_description`` with the curve set's defaults): ``--no-own-properties`` (the kind's
#: rigid tendon, the curve set's default curves, which the CMC's muscle model assumes: with
#: the .osim's own, elastic Thelen tendons and curves, CMC tracks arm26's elbow flexion at
#: 2.4° RMS instead of 0.02°, tests/test_arm26_opensim_reference.py) and the seed's
#: activation dynamics. arm26 on the fitted surrogate for all six muscles (``--paths
#: surrogate``: TRIlong and BIClong miss the acceptance, at 8.5 mm length / 248 mm moment arm
#: max where BIClong's wrap switches sides; their exact paths make CMC on arm26 ≈ 10× slower).
COMMON = ["--no-own-properties", "--set", "muscles.activation_model=seed"]
IMPORTS: dict[str, tuple[str, list[str]]] = {
    "arm26": ("models/opensim-arm26/arm26.osim", [*COMMON, "--paths", "surrogate",
        "--spinal-row", "TRIlong=triceps", "--spinal-row", "TRIlat=triceps",
        "--spinal-row", "TRImed=triceps", "--spinal-row", "BIClong=biceps",
        "--spinal-row", "BICshort=biceps", "--spinal-row", "BRA=none",
        # the seed's ligaments and dampers; a human arm: 20 N m/rad (chosen for the macaque)
        # lets the elbow run 0.3 rad past its range under a full biceps pulse, 500 N m/rad
        # keeps it within ≈ 0.02
        "--set", "plant.ligaments=true", "--set", "plant.dampers=true",
        "--set", "plant.ligament_stiffness=500",
        "--description", "OpenSim arm26 (Holzbaur 2005; CC BY 3.0): shoulder and elbow of a "
                         "human right arm, six Thelen 2003 MTUs"]),
    "limblab-arm": ("models/limblab-monkey-arm/monkeyArm_current.osim", [*COMMON,
        # the model's abbreviations of Table 3.3's ext_carpi_radialis (both heads)
        "--spinal-row", "ext_carpi_rad_longus=ext_carpi_radialis",
        "--spinal-row", "ext_carp_rad_brevis=ext_carpi_radialis",
        "--set", "plant.ligaments=true", "--set", "plant.dampers=true",
        "--description", "the seed's macaque right arm (limblab, MIT): 7 coordinates of P "
                         "Fig. 2.2, 39 MTUs of the .osim (Millard 2012 curves for its "
                         "deprecated Schutte muscle)"]),
}


ERROR_KEYS_MM = ("length_rms_mm", "length_max_mm", "moment_arm_rms_mm", "moment_arm_max_mm")


def import_argv(name: str, out: Path) -> list[str]:
    """The ``nmloop`` arguments that make the shipped body ``name`` in ``out``."""
    source, options = IMPORTS[name]
    return ["model", "import", str(ROOT / source), "--name", name, "--out", str(out), "--quiet",
            *options]


def shipped(name: str) -> Path:
    return BODIES / name


def _report(name: str) -> dict:
    return json.loads((shipped(name) / f"{name}.import.json").read_text())


def replaying_fit(name: str, calls: list) -> types.ModuleType:
    """A stand-in for ``muscle_model.path_fit`` whose ``import_paths`` replays the committed fit
    of a body: it writes the committed NAME.paths.json and returns the committed errors (m),
    after checking what it is asked for (the model's own paths over the body's joints, the
    report's seed, poses over those joints). Its calls' other arguments go to ``calls``."""
    import muscle_model.path_fit as real
    from muscle_model.osim_paths import JointPaths

    report = _report(name)
    errors = report["approximated"]["paths"]["muscles"]

    def import_paths(model, out_path, *, sample_poses=None, seed=0, progress=None,
                     paths=None, jobs=1, **kwargs):
        calls.append(kwargs)
        assert isinstance(paths, JointPaths) and seed == report["approximated"]["paths"]["seed"]
        assert tuple(paths.muscle_names) == tuple(m.name for m in model.muscles)
        assert sample_poses(3, np.random.default_rng(0)).shape == (3, len(paths.coordinate_names))
        real.write_json(json.loads((shipped(name) / f"{name}.paths.json").read_text()), out_path)
        return {"muscles": {m: {**{k: e[k] for k in ERROR_KEYS_MM}, "n": e["heldout_poses"]}
                            for m, e in errors.items()}}

    module = types.ModuleType("muscle_model.path_fit")
    module.import_paths, module.write_json = import_paths, real.write_json
    return module


@pytest.fixture
def replayed_fit(monkeypatch):
    """Install :func:`replaying_fit` of a body; returns the list its calls are recorded in."""
    def install(name: str) -> list:
        calls: list = []
        monkeypatch.setitem(sys.modules, "muscle_model.path_fit", replaying_fit(name, calls))
        return calls
    return install


@pytest.mark.parametrize("name", sorted(IMPORTS))
def test_the_shipped_body_is_the_commands_output(name, tmp_path, capsys, replayed_fit):
    from neuromuscular_bringup.cli import main

    calls = replayed_fit(name)
    out = tmp_path / name
    assert main(import_argv(name, out)) == 0, capsys.readouterr().err
    assert calls == [{}]                    # the fit's default samples (no --samples)
    made = {p.relative_to(out) for p in out.rglob("*") if p.is_file()}
    ship = {p.relative_to(shipped(name)) for p in shipped(name).rglob("*") if p.is_file()}
    assert ship == {p for p in made if p.parts[0] != "Geometry"}
    for rel in ship:
        assert (out / rel).read_bytes() == (shipped(name) / rel).read_bytes(), rel
    source = ROOT / IMPORTS[name][0]
    for rel in made - ship:                 # the meshes, as the repository has them
        assert (out / rel).read_bytes() == (source.parent / rel).read_bytes()


#: the bodies whose fit's held-out check runs here (limblab-arm's exact paths at the fit's
#: held-out poses take too long for a unit test: its surrogate is checked by the file equality
#: above, and its fit by the committed run)
HELDOUT_CHECKED = ("arm26",)


@pytest.mark.parametrize("name", HELDOUT_CHECKED)
def test_the_committed_surrogate_has_the_reported_errors_at_the_fits_heldout_poses(name):
    """The committed surrogate against the exact geometry at the fit's own held-out poses
    (drawn again as ``import_paths`` draws them): the report's errors, to 1e-6 relative (the
    exact paths here in one batch, there in batches of 256: rounding only), each within the
    acceptance, of every muscle the report passes (those failing, on the surrogate with
    ``--paths surrogate``: their wraps' exact paths at the 1000 poses take ≈ 30 s)."""
    from arm_dynamics.osim import load_osim
    from muscle_model.osim_paths import JointPaths
    from muscle_model.mixed_paths import surrogate_subset
    from muscle_model.path_fit import validate
    from neuromuscular_bringup import model_import as mi

    report = _report(name)
    paths = report["approximated"]["paths"]
    errors = paths["muscles"]
    data = json.loads((shipped(name) / f"{name}.paths.json").read_text())
    on_surrogate = [m["name"] for m in data["muscles"]]
    assert on_surrogate == paths["surrogate_muscles"]
    if paths["used"] == "mixed":         # the muscles that miss the acceptance: exact paths
        assert on_surrogate == [m for m, e in errors.items() if e["pass"]]
        assert paths["exact_muscles"] == [m for m, e in errors.items() if not e["pass"]]
    else:                                # --paths surrogate: every muscle on it
        assert paths["used"] == paths["requested"] == "surrogate"
        assert on_surrogate == list(errors)
    model = load_osim(shipped(name) / f"{name}.osim", urdf_skeleton=False)
    joints = mi.body_joints(model)
    (n,) = {e["heldout_poses"] for e in errors.values()}
    _, held = np.random.SeedSequence(paths["seed"]).spawn(2)
    q = mi.joint_pose_sampler(model, joints)(n, np.random.default_rng(held))
    checked = [m for m in on_surrogate if errors[m]["pass"]]
    exact = JointPaths(model, joints, checked)
    again = validate(surrogate_subset(data, checked), q, exact.lengths(q), exact.moment_arms(q))
    for m in checked:
        for key in ERROR_KEYS_MM:
            assert 1e3 * again[m][key[:-3]] == pytest.approx(errors[m][key], rel=1e-6), (m, key)
        assert mi.muscle_passes({k: 1e3 * again[m][k[:-3]] for k in ERROR_KEYS_MM}) \
            == errors[m]["pass"], m


@pytest.mark.parametrize("name", sorted(IMPORTS))
def test_the_body_is_found_by_name_and_runs_on_its_path_model(name):
    from muscle_model.hill_muscles import HILL_MTU, HillMuscles
    from muscle_model.mixed_paths import MixedPaths
    from neuromuscular_common.body import available_bodies, load_body
    from neuromuscular_common.parameters import resolve

    assert available_bodies()[name] == shipped(name) / f"{name}.yaml"
    body = load_body(name)
    paths = _report(name)["approximated"]["paths"]
    muscles = HillMuscles(body, resolve(HILL_MTU.parameters, dict(body.muscle_model.parameters)))
    if paths["used"] == "mixed":
        assert isinstance(muscles.paths, MixedPaths)
        assert list(muscles.paths.exact_muscles) == paths["exact_muscles"]
    assert body.muscle_model.parameters["activation_model"] == "seed"
    assert "tendon" not in body.muscle_model.parameters        # the kind's: rigid
    assert not any({"curve_properties", "fiber_damping"} & set(m.parameters) for m in body.muscles)
    assert body.plant.parameters["ligaments"] is True and body.plant.parameters["dampers"] is True


if __name__ == "__main__":
    # re-make a body: python test_osim_bodies.py NAME OUT [--replay-fit]; --replay-fit: the
    # committed fit replayed, as the test does (seconds; when only the other files change)
    sys.path.insert(0, str(ROOT))
    import conftest  # noqa: F401  (the packages' sources, as pytest's conftest)
    from neuromuscular_bringup.cli import main

    if "--replay-fit" in sys.argv:
        sys.modules["muscle_model.path_fit"] = replaying_fit(sys.argv[1], [])
    argv = import_argv(sys.argv[1], Path(sys.argv[2]))
    sys.exit(main([a for a in argv if a != "--quiet"]))
