"""nmloop inspect: MTU lengths, moment arms and fibre lengths at a pose; one MTU's equilibrium."""
import json

import numpy as np
import pytest

from muscle_model.hill_muscles import load_paths
from neuromuscular_bringup.cli import main
from neuromuscular_bringup.model_inspection import inspect_muscle, inspect_pose
from neuromuscular_common.body import BodyError, load_body

#: OpenSim 4.6 on models/opensim-arm26 at r_shoulder_elev = 0, r_elbow_flex = 1 rad
#: (model.getMuscles().get(name).getLength(state), computeMomentArm(state, coordinate)).
OPENSIM = {"TRIlong": (0.30077146751135386, -0.03746394575990245, -0.021586396946686907),
           "BIClong": (0.39926328321947013, 0.02156994061673074, 0.03946241889587176),
           "BRA": (0.13363157590696834, 0.0, 0.015991501107813902)}


def test_pose_lengths_and_moment_arms_are_the_bodys_paths_close_to_opensim():
    """The body's own path model (arm26: the surrogate nmloop model import fitted), within
    2 mm / 3 mm of OpenSim here."""
    body = load_body("arm26")
    result = inspect_pose(body, [0.0, 1.0])
    spec = body.muscle_model.parameters
    paths = load_paths(spec["paths"], body.joint_names, spec.get("exact_paths") or None)
    lengths, arms = paths.lengths_and_moment_arms(np.array([0.0, 1.0]))
    for i, m in enumerate(paths.muscles):
        d = result["muscles"][m]
        assert d["length"] == lengths[i]
        assert list(d["moment_arms"].values()) == arms[i].tolist()
    for m, (length, r_shoulder, r_elbow) in OPENSIM.items():   # the surrogate's test bounds
        d = result["muscles"][m]
        assert abs(d["length"] - length) < 2e-3
        assert abs(d["moment_arms"]["r_shoulder_elev"] - r_shoulder) < 3e-3
        assert abs(d["moment_arms"]["r_elbow_flex"] - r_elbow) < 3e-3


def test_normalized_fibre_lengths_rigid_and_at_the_elastic_equilibrium():
    body = load_body("arm26")
    d = inspect_pose(body, [0.0, 1.0], activation=0.01)["muscles"]["BRA"]
    bra = next(m for m in body.muscles if m.name == "BRA").parameters
    rigid = (d["length"] - bra["tendon_slack_length"]) / bra["optimal_fibre_length"]  # α0 = 0
    assert d["norm_fibre_length_rigid"] == pytest.approx(rigid, rel=1e-12)
    assert 0.9 < d["norm_fibre_length_equilibrium"] <= d["norm_fibre_length_rigid"]


def test_one_muscle_at_equilibrium_balances_fibre_and_tendon_forces():
    r = inspect_muscle(load_body("arm26"), "BIClong", 0.38, 0.5)
    e, p = r["equilibrium"], r["parameters"]
    assert p["curve_set"] == "thelen2003" and p["max_isometric_force"] == pytest.approx(624.3)
    assert e["fibre_force"] * np.cos(e["pennation_angle"]) == pytest.approx(e["tendon_force"], rel=1e-6)
    assert e["tendon_force"] == pytest.approx(p["max_isometric_force"] * e["tendon_force_length"],
                                              rel=1e-12)
    assert e["fibre_length"] * np.cos(e["pennation_angle"]) + e["tendon_length"] == pytest.approx(0.38)


def test_the_command_prints_json_and_names_bad_input(capsys):
    assert main(["inspect", "arm26", "--q", "0", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["muscles"]) == set(load_body("arm26").muscle_names)
    assert main(["inspect", "arm26", "--muscle", "biceps", "--lmt", "0.3"]) == 2
    assert "no muscle 'biceps'; muscles: ['TRIlong'" in capsys.readouterr().err
    assert main(["inspect", "arm26", "--q", "1"]) == 2
    assert "--q needs 2 finite values" in capsys.readouterr().err
    with pytest.raises(BodyError, match="inspect needs a body with Hill-type MTUs"):
        inspect_pose(load_body("forearm"))


def test_an_imported_body_is_inspected_at_its_default_pose_with_its_own_muscles(recwarn):
    """The TSM (an imported body: AC loop, muscles with l_s = 0 on rigid tendons, per-muscle
    curves): without --q the pose is the model's default (the scapula's coordinates are only
    consistent there, not at the middle of their ±π ranges); an l_s = 0 muscle's equilibrium
    is its rigid state, with no division by l_s."""
    from neuromuscular_bringup.scenarios import default_pose

    body = load_body("tsm-shoulder")
    result = inspect_pose(body)
    assert list(result["joints"].values()) == default_pose(body, body.path)
    zero = [m.name for m in body.muscles if m.parameters["tendon_slack_length"] == 0.0]
    assert zero, "the TSM has muscles without tendon"
    for m in zero:
        d = result["muscles"][m]
        assert d["norm_fibre_length_equilibrium"] == d["norm_fibre_length_rigid"]
    one = inspect_muscle(body, zero[0], result["muscles"][zero[0]]["length"], 0.2)
    assert one["equilibrium"]["tendon_length"] == 0.0
    assert one["parameters"]["curve_set"].startswith("millard2012")   # with its own properties
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)], \
        [str(w.message) for w in recwarn]
