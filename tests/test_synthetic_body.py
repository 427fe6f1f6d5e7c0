"""The synthetic 100-MTU body of the cost-growth benchmark (tools/make_synthetic_body.py,
benchmarks/cost_growth.py) is data found on the body search path: it loads by name, has 100
MTUs over the macaque arm's joints, and runs a few in-process steps with finite outputs."""
from __future__ import annotations

import importlib.util
import json

import numpy as np
import pytest

from conftest import ROOT
from muscle_model.path_surrogate import DATA_DIR as PATHS_DIR, PathSurrogate, load_path_surrogate
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics
from neuromuscular_common.body import BODY_PATH_ENV, available_bodies, load_body

_spec = importlib.util.spec_from_file_location("make_synthetic_body",
                                               ROOT / "tools" / "make_synthetic_body.py")
make_synthetic_body = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make_synthetic_body)

POSE = [0.0, 0.0, 0.0, 1.57079633, 0.0, 0.0, 0.0]


@pytest.fixture()
def body_dir(tmp_path, monkeypatch):
    directory = tmp_path / "bodies"
    make_synthetic_body.write_synthetic_body(directory, 100)
    monkeypatch.setenv(BODY_PATH_ENV, str(directory))
    return directory


def test_the_synthetic_body_is_found_by_name_and_has_100_mtus(body_dir):
    assert "synthetic-100" in available_bodies()
    body = load_body("synthetic-100")
    macaque = load_body("macaque-arm")
    assert len(body.muscles) == 100 and len(set(body.muscle_names)) == 100
    assert body.joint_names == macaque.joint_names
    # every source muscle is split into 2 or 3 copies sharing its force capacity (±10 %)
    f = dict(zip(body.muscle_names, body.muscle_parameter("max_isometric_force")))
    for name, f_max in zip(macaque.muscle_names, macaque.muscle_parameter("max_isometric_force")):
        copies = [v for m, v in f.items() if m.rsplit("_", 1)[0] == name]
        assert len(copies) in (2, 3), name
        assert sum(copies) == pytest.approx(f_max, rel=0.1)
    paths = load_path_surrogate(body.muscle_model.parameters["paths"])
    assert set(paths.muscles) == set(body.muscle_names)


def test_the_copies_differ_from_their_source_by_the_stated_spread(body_dir):
    body = load_body("synthetic-100")
    source = load_path_surrogate("macaque-arm")
    paths = load_path_surrogate(body.muscle_model.parameters["paths"])
    q = np.array(POSE)
    l_src, r_src = source.lengths_and_moment_arms(q)
    l_new, r_new = paths.lengths_and_moment_arms(q)
    for name in body.muscle_names:
        j = source.muscles.index(name.rsplit("_", 1)[0])
        k = paths.muscles.index(name)
        # moment arms within ≈ 3 % of the source's (the straight segments are copied exactly)
        assert np.all(np.abs(r_new[k] - r_src[j]) <= 0.03 * np.abs(r_src[j]) + 1e-4), name
        assert abs(l_new[k] - l_src[j]) < 0.03 * abs(l_src[j]) + 1e-3, name
    first, second = paths.muscles.index("bicep_lh_1"), paths.muscles.index("bicep_lh_2")
    assert not np.allclose(r_new[first], r_new[second])   # two copies are not identical


def test_the_synthetic_body_runs_a_few_steps_in_process(body_dir, tmp_path):
    scenario = make_synthetic_body.write_excitation_scenario(
        tmp_path / "synthetic.yaml", "synthetic-100", 100, POSE, duration=0.005)
    s = load_scenario(str(scenario))
    assert len(s.body.muscles) == 100
    run = run_inprocess(s)
    assert run.position.shape == (6, 7)
    assert np.all(np.isfinite(run.position)) and np.all(np.isfinite(run.joints().velocity))
    force = run.field(topics.MUSCLE_STATE, "force")
    assert force.shape == (6, 100) and np.all(np.isfinite(force)) and np.all(force >= 0.0)
    assert np.all(force[-1] > 0.0)                 # excited at 0.2: every MTU pulls
    for topic in (topics.AFFERENT_RATES, topics.SPINAL_ACTIVITY):
        assert np.all(np.isfinite(run.arrays(topic).values)), topic


def test_too_few_mtus_is_refused_naming_the_value(tmp_path):
    with pytest.raises(ValueError, match="--mtus 20"):
        make_synthetic_body.write_synthetic_body(tmp_path, 20)


@pytest.mark.parametrize("model", ["macaque-arm", "limblab-monkey-arm"])
def test_unperturbed_copies_carry_their_source_path_exactly(model):
    """With ε_r = 0 every copy's l_MT and r equal its source's at any pose: the straight
    segments and the wrapped paths (macaque-arm: ``kinematics.wraps``; limblab-monkey-arm:
    ``kinematics.multi_wraps``) follow the copy, not the index the source had."""
    data = json.loads((PATHS_DIR / f"{model}.json").read_text())
    assert any(data["kinematics"].get(k) for k in ("wraps", "multi_wraps")), model
    names = [m["name"] for m in data["muscles"]]
    plan = [(f"{n}_{j}", n, 0.0) for n in names for j in (1, 2)]
    source = PathSurrogate(data)
    copies = PathSurrogate(make_synthetic_body._perturbed_paths(data, plan))
    rng = np.random.default_rng(1)
    q = source.range_min + (source.range_max - source.range_min) * rng.uniform(size=(5, len(
        source.coordinates)))
    l_src, r_src = source.lengths_and_moment_arms(q)
    l_new, r_new = copies.lengths_and_moment_arms(q)
    for k, (name, src, _) in enumerate(plan):
        j = names.index(src)
        np.testing.assert_allclose(l_new[:, k], l_src[:, j], rtol=1e-12, atol=0, err_msg=name)
        np.testing.assert_allclose(r_new[:, k], r_src[:, j], rtol=1e-9, atol=1e-15,
                                   err_msg=name)


def test_an_unknown_kinematics_block_is_refused_naming_it():
    data = json.loads((PATHS_DIR / "macaque-arm.json").read_text())
    data["kinematics"]["tori"] = []
    with pytest.raises(ValueError, match="tori"):
        make_synthetic_body._perturbed_paths(data, [("anconeus_1", "anconeus", 0.0)])
