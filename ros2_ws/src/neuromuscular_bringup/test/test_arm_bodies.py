"""The OpenSim bodies (arm26, limblab-arm) in one process (their files, made by nmloop model
import: test_osim_bodies.py); the skeleton plant kind (osim_skeleton) in arm-passive:
dissipation by the seed's dampers, the ligaments; Hill-type MTUs on their path models
(hill_mtu: the import's surrogate and, for the muscles it misses, the exact paths) driven by
excitations in arm26-excitation."""
import numpy as np
import pytest
import yaml

from afferent_mapper.segments import TABLE_3_3, TABLE_3_3_SEGMENTS
from arm_dynamics.rigid_body import energies
from muscle_model.hill_muscles import load_paths
from neuromuscular_bringup.inprocess import build_models, run_inprocess
from neuromuscular_common import topics
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common.body import BodyError, load_body
from neuromuscular_common.parameters import ParameterError


def test_the_macaque_muscles_map_to_their_table_3_3_rows_and_heads_to_their_muscle():
    rows = {m.name: m.spinal_row for m in load_body("limblab-arm").muscles}
    assert len(rows) == 39
    assert rows["bicep_lh"] == rows["bicep_sh"] == "biceps"
    assert {rows[m] for m in ("tricep_lat", "tricep_lon", "tricep_sho")} == {"triceps"}
    assert {rows[m] for m in ("deltoid_ant", "deltoid_med", "deltoid_pos")} == {"deltoid"}
    assert rows["ext_carpi_rad_longus"] == rows["ext_carp_rad_brevis"] == "ext_carpi_radialis"
    assert rows["brachialis"] is None and rows["pronator_teres"] is None   # no Table 3.3 row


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


def test_excited_flexors_flex_the_elbow_and_activation_rises_faster_than_it_falls():
    r = run_inprocess(load_scenario("arm26-excitation", 2))
    js = r.joints()
    t = js.times_s
    elbow = js.names.index("r_elbow_flex")
    assert js.position[t <= 0.1, elbow].max() < 0.31                   # before the pulse: rest
    assert js.position[np.searchsorted(t, 0.5), elbow] > 1.5             # flexed by the pulse
    state = r.arrays(topics.MUSCLE_STATE)
    a = state.values[:, state.entities.index("BIClong"), state.fields.index("activation")]
    low, high = a[np.searchsorted(t, 0.1)], a[np.searchsorted(t, 0.5)]
    rise = t[np.argmax(a >= low + 0.9 * (high - low))] - 0.1
    fall = t[np.searchsorted(t, 0.5) + np.argmax(a[t >= 0.5] <= low + 0.1 * (high - low))] - 0.5
    assert 0.0 < rise < fall                                             # P 2.4: τ_act < τ_deact


def test_joint_torques_are_the_moment_arms_times_the_tendon_forces():
    r = run_inprocess(load_scenario("arm26-excitation", 2))
    js, torques = r.joints(), r.joints(topics.MUSCLE_JOINT_TORQUES)
    state = r.arrays(topics.MUSCLE_STATE)
    spec = load_body("arm26").muscle_model.parameters     # the body's own path model
    paths = load_paths(spec["paths"], js.names, spec.get("exact_paths") or None)
    order = [paths.muscles.index(m) for m in state.entities]
    for k in (0, 300, 700):
        arms = paths.moment_arms(js.position[k])[order]
        force = state.values[k, :, state.fields.index("force")]
        np.testing.assert_allclose(torques.effort[k], arms.T @ force, rtol=1e-12, atol=1e-12)


def test_the_spinal_map_of_the_arm26_muscles_is_p_3_5():
    r = run_inprocess(load_scenario("arm26-excitation", 2))
    rates, spinal = r.arrays(topics.AFFERENT_RATES), r.arrays(topics.SPINAL_ACTIVITY)
    rows = {m.name: m.spinal_row for m in load_body("arm26").muscles}
    c8 = TABLE_3_3_SEGMENTS.index("C8")
    w = np.array([TABLE_3_3[rows[m]][c8] if rows[m] else 0.0 for m in rates.entities])
    k = 400
    ia = rates.values[k, :, rates.fields.index("ia")]
    assert spinal.values[k, spinal.entities.index("C8"), 0] == pytest.approx(w @ ia / w.sum(),
                                                                             rel=1e-12)
