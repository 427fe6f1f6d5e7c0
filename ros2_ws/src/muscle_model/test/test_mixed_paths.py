"""The per-muscle mix of path models (muscle_model.mixed_paths): a surrogate for the muscles it
holds, the model's exact paths for the rest — each row its own source's, bit for bit."""
import json
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics.osim import load_osim
from muscle_model.hill_muscles import load_paths
from muscle_model.mixed_paths import MixedPaths, surrogate_subset
from muscle_model.osim_paths import JointPaths
from muscle_model.path_surrogate import PathSurrogate, load_coefficients, load_path_surrogate

ROOT = Path(__file__).resolve().parents[4]
ARM26 = ROOT / "models/opensim-arm26/arm26.osim"
JOINTS = ("r_shoulder_elev", "r_elbow_flex")
#: the arm26 muscles whose import-fitted surrogate meets the acceptance (the others do not)
PASSING = ("TRIlat", "TRImed", "BICshort", "BRA")


def _poses(n: int) -> np.ndarray:
    model = load_osim(ARM26, urdf_skeleton=False)
    lo = np.array([c.range[0] for c in model.coordinates])
    hi = np.array([c.range[1] for c in model.coordinates])
    return lo + np.random.default_rng(3).random((n, 2)) * (hi - lo)


def test_each_muscle_takes_its_row_from_its_own_source_exactly(tmp_path):
    data = load_coefficients("opensim-arm26")
    (tmp_path / "part.json").write_text(json.dumps(surrogate_subset(data, PASSING)))
    mixed = load_paths(str(tmp_path / "part.json"), JOINTS, str(ARM26))
    assert isinstance(mixed, MixedPaths)
    model = load_osim(ARM26, urdf_skeleton=False)
    assert mixed.muscles == tuple(m.name for m in model.muscles)     # the model's order
    assert mixed.coordinates == JOINTS
    assert mixed.exact_muscles == ("TRIlong", "BIClong")
    assert [m for m, s in mixed.sources.items() if s == "surrogate"] == list(PASSING)
    q = _poses(5)
    lengths, arms = mixed.lengths_and_moment_arms(q)
    full_s = load_path_surrogate("opensim-arm26")          # every muscle, on the surrogate
    full_e = JointPaths(model, JOINTS)                       # every muscle, exact
    ls, rs = full_s.lengths_and_moment_arms(q)
    le, re = full_e.lengths_and_moment_arms(q)
    for i, m in enumerate(mixed.muscles):
        if m in PASSING:
            j = full_s.muscles.index(m)
            assert np.array_equal(lengths[:, i], ls[:, j]) and np.array_equal(arms[:, i], rs[:, j]), m
        else:
            j = full_e.muscles.index(m)
            assert np.array_equal(lengths[:, i], le[:, j]) and np.array_equal(arms[:, i], re[:, j]), m
    # one pose: the batch's row; the exact rows really are the geometry's (not the surrogate's)
    l1, r1 = mixed.lengths_and_moment_arms(q[2])
    assert l1.shape == (6,) and r1.shape == (6, 2)
    assert np.array_equal(l1, lengths[2]) and np.array_equal(r1, arms[2])
    tri = mixed.muscles.index("TRIlong")
    assert not np.array_equal(lengths[:, tri], ls[:, full_s.muscles.index("TRIlong")])


def test_the_subset_keeps_the_files_order_and_refuses_what_it_cannot_split():
    data = load_coefficients("opensim-arm26")
    part = surrogate_subset(data, ("BRA", "TRIlat"))
    assert [m["name"] for m in part["muscles"]] == ["TRIlat", "BRA"]
    assert PathSurrogate(part).muscles == ("TRIlat", "BRA")
    with pytest.raises(ValueError, match=r"no muscles \['biceps'\]"):
        surrogate_subset(data, ("biceps",))
    with pytest.raises(ValueError, match="kinematics block"):
        surrogate_subset({**data, "kinematics": {"segments": [[0, [0, 0, 0], 1, [0, 0, 0]]]}},
                         ("BRA",))


def test_a_surrogate_over_other_joints_or_other_muscles_is_refused(tmp_path):
    data = load_coefficients("opensim-arm26")
    model = load_osim(ARM26, urdf_skeleton=False)
    part = PathSurrogate(surrogate_subset(data, PASSING))
    with pytest.raises(ValueError, match=r"over \['r_shoulder_elev', 'r_elbow_flex'\], not the "
                                         r"joints \['r_elbow_flex'\]"):
        MixedPaths(part, model, ("r_elbow_flex",))
    renamed = surrogate_subset(data, ("BRA",))
    renamed["muscles"] = [{**renamed["muscles"][0], "name": "brachialis"}]
    with pytest.raises(ValueError, match=r"muscles \['brachialis'\] are not muscles of"):
        MixedPaths(PathSurrogate(renamed), model, JOINTS)
    with pytest.raises(ValueError, match="must be an .osim file"):
        load_paths("opensim-arm26", JOINTS, "arm26.json")
