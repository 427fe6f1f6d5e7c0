"""The macaque arm's skeleton as a plant kind (osim_skeleton) in the arm-passive scenario, in
one process: generated body files, dissipation by the seed's dampers, the ligaments."""
import numpy as np
import pytest
import yaml

from arm_dynamics.osim import load_osim
from arm_dynamics.rigid_body import energies
from arm_dynamics.skeleton import body_description, find_model_file
from neuromuscular_bringup.inprocess import build_models, run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common.body import BodyError, load_body
from neuromuscular_common.parameters import ParameterError


@pytest.mark.parametrize("body", ["arm26", "limblab-arm"])
def test_the_skeleton_bodies_are_what_the_importer_makes_of_their_models(body):
    b = load_body(body)
    data = yaml.safe_load(b.path.read_text())
    model_file = data["plant"]["parameters"]["model_file"]
    assert data == body_description(load_osim(find_model_file(model_file)), model_file,
                                    data["name"], data["description"])


def _mechanical_energy(models, js) -> np.ndarray:
    rb = models.plant.rigid_body
    p = rb.passive
    out = []
    for q, v in zip(js.position, js.velocity):
        kinetic, potential = energies(rb, q, v)
        beyond = np.maximum(q - p.upper, 0.0) + np.minimum(q - p.lower, 0.0)
        out.append(kinetic + potential + 0.5 * np.sum(p.stiffness * beyond ** 2))
    return np.array(out)


def test_the_released_arm_swings_and_the_dampers_dissipate_energy_every_step():
    s = load_scenario("arm-passive")
    js = run_inprocess(s).joints()
    assert js.names == load_body("limblab-arm").joint_names and len(js.stamps_ns) == 1001
    energy = _mechanical_energy(build_models(s), js)
    # the dampers remove energy at every step; RK4's error at 1 ms is far below what they take
    # (the largest step-to-step change is −7e-8 J, negative)
    assert np.all(np.diff(energy) < 0.0)
    assert energy[-1] < energy[0] - 0.1                           # J: it has really moved
    assert np.abs(js.position[-1] - js.position[0]).max() > 0.3   # rad


def test_the_ligaments_hold_the_elbow_near_its_limit():
    s = load_scenario("arm-passive")
    m = build_models(s)
    js = run_inprocess(s).joints()
    lower, upper = m.plant.rigid_body.passive.lower, m.plant.rigid_body.passive.upper
    elbow = js.names.index("elbow_flexion")
    assert js.position[:, elbow].min() < lower[elbow]              # it does reach the limit
    assert np.all(js.position > lower - 0.05) and np.all(js.position < upper + 0.05)


def test_a_body_whose_joints_are_not_the_models_coordinates_is_refused(tmp_path):
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(
        {"joints": [{"name": "elbow"}], "plant": {"kind": "osim_skeleton",
                                                  "parameters": {"model_file": "opensim-arm26/arm26.osim"}}}))
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(
        {"body": "bad.yaml", "roles": ["plant"], "step_size": 0.001, "duration": 0.01,
         "cases": {1: {}}}))
    with pytest.raises(ParameterError, match=r"bad.yaml: joints \['elbow'\] are not the coordinates"):
        load_scenario(str(tmp_path / "s.yaml"))
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(
        {"joints": [{"name": "elbow"}], "plant": {"kind": "osim_skeleton",
                                                  "parameters": {"model_file": "none/x.osim"}}}))
    with pytest.raises(ParameterError, match=r"model_file.*'none/x.osim' is in none of"):
        load_scenario(str(tmp_path / "s.yaml"))
