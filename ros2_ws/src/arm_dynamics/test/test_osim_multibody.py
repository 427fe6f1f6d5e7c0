"""The general OpenSim plant (arm_dynamics.osim_multibody) against OpenSim 4.6
(``data/multibody_reference.json``, made by ``tools/opensim/multibody_reference.py``; OpenSim's
numbers converted to the q̇ convention with Simbody's N there).

Tolerances and what sets them (measured values in the comments):

* frames vs :func:`arm_dynamics.osim.body_transforms` (the reader's numpy kinematics, itself
  checked against OpenSim to 1e-15 m): the same products of rotations in another order,
  round-off: 1e-12 m / 1e-12 per matrix entry (measured 9e-16);
* G = ∂Φ/∂q and Ġq̇ vs central differences with h = 1e-4: truncation h²·|Φ'''| ≲ 1e-8 plus
  round-off ε/h² ≈ 2e-8: 1e-6 (measured 1e-9 and 6e-9);
* gravity torques vs OpenSim's inverse dynamics: both are exact recursions in double
  precision, |τ| ≲ 50 N m: 1e-6 N m (measured 1.1e-13 for the TSM, ≤ 4e-15 for the joint
  models); mass matrices 1e-9 (measured 2e-15);
* forward accelerations: a solve with M, so the round-off bound is ε·cond(M)·‖q̈‖ (the TSM's
  M has cond ≈ 1e5–3e6: its light clavicle and scapula); bound 100·ε·cond(M)·‖q̈‖∞ per pose
  (measured 2.4e-7 rad/s² at ‖q̈‖ ≈ 7e4 for the TSM, ≤ 7e-12 for the joint models, 3e-14 for
  the couplers);
* markers 1e-6 m (measured 9e-16);
* assembly: OpenSim's ``assemble`` stops at its ``assembly_accuracy`` (1e-9) on the
  constraint; the coordinates it finds are then within accuracy / σ_min(J_c) of the exact
  least-change pose (σ_min: the AC constraint Jacobian's smallest singular value): bound
  10·that (measured 2.7e-10 rad);
* the passive 1 s TSM run with the AC loop enforced (thorax locked, dampers and ligaments
  off): the loop is projected at every 1 ms sub-step to 1e-12 m: bound 1e-6 m (measured
  1e-12 m), and its velocity (mass-weighted projection, exact up to round-off) 1e-9 m/s; energy: RK4 is 4th order, so over 0.3 s the energy error falls 16× per halving of
  the step (measured 9.7e-5 J at 2 ms, 6.1e-6 J at 1 ms: ratio 16); bound: ratio > 8 and
  |ΔE| over the 1 s run ≤ 1 % of the largest kinetic energy (measured 0.0081 J of 4.0 J peak).

The TSM plant's step (1 ms, one RK4 sub-step, AC enforced, thorax locked: 11 joints) costs
≈ 1.6 ms here (printed by ``test_the_plant_step_cost_of_the_tsm``).
"""
from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics import rigid_body as rbm
from arm_dynamics.osim import OsimError, body_transforms, coupled_values, coupling_jacobian, load_osim
from arm_dynamics.osim_multibody import OsimMultibody, _coupler_derivatives, general_rigid_body
from arm_dynamics.plants import OSIM_SKELETON
from arm_dynamics.skeleton import ConstrainedSkeletonPlant, joint_names_of, plant_model, skeleton_plant
from neuromuscular_common.body import parse_body
from neuromuscular_common.parameters import ParameterError, resolve

ROOT = Path(__file__).resolve().parents[4]
TSM = ROOT / "models/tsm-shoulder/TSM_subject_noWeight.osim"
DATA = Path(__file__).parent / "data"
REF = DATA / "multibody_reference.json"
THORAX = ["ground_thorax_rot_x", "ground_thorax_rot_y", "ground_thorax_rot_z",
          "ground_thorax_tx", "ground_thorax_ty", "ground_thorax_tz"]
EPS = np.finfo(float).eps


@pytest.fixture(scope="module")
def ref() -> dict:
    return json.loads(REF.read_text(encoding="utf-8"))


def _open_chain(model):
    """The model with its PointConstraints disabled (the reference's open-chain data)."""
    return replace(model, point_constraints=tuple(replace(p, enforced=False) for p in model.point_constraints))


@pytest.fixture(scope="module")
def tsm():
    return load_osim(TSM, urdf_skeleton=False)


@pytest.fixture(scope="module")
def tsm_open(tsm):
    return OsimMultibody(_open_chain(tsm))


def _random_pose(model, rng):
    return np.array([rng.uniform(*c.range) if c.range[1] - c.range[0] <= 20 else rng.uniform(-1, 1)
                     for c in model.coordinates])


MODELS = [TSM] + sorted((DATA / "joints").glob("*.osim")) + [DATA / "couplers.osim"]


@pytest.mark.parametrize("path", MODELS, ids=lambda p: p.stem)
def test_the_pinocchio_frames_are_the_readers_kinematics(path):
    model = load_osim(path, urdf_skeleton=False)
    mb = OsimMultibody(_open_chain(model))
    rng = np.random.default_rng(7)
    for _ in range(4):
        q = _random_pose(model, rng)
        expected = body_transforms(model, dict(zip(model.coordinate_names, q)))
        got = mb.body_transforms(q[mb.joint_index])
        for body, x in expected.items():
            assert np.abs(got[body] - x).max() < 1e-12, (path.stem, body)


@pytest.mark.parametrize("path", [TSM, DATA / "joints/ScapulothoracicJoint.osim",
                                  DATA / "joints/EllipsoidJoint.osim", DATA / "couplers.osim"],
                         ids=lambda p: p.stem)
def test_the_pinocchio_velocities_and_accelerations_are_the_derivatives_of_the_map(path):
    mb = OsimMultibody(_open_chain(load_osim(path, urdf_skeleton=False)))
    rng = np.random.default_rng(3)
    ns = len(mb.independent_index)
    s = mb.q_default[mb.independent_index] + 0.2 * rng.standard_normal(ns)
    sd, sdd = rng.standard_normal(ns), rng.standard_normal(ns)

    def p_of(t):
        q = mb.coupled(s + t * sd + 0.5 * t * t * sdd)[0]
        return mb.pin_map(q, np.zeros(len(q)))[0]

    h = 1e-4
    q, qd, qdd, _ = mb.coupled(s, sd, sdd)
    p, g, bias = mb.pin_map(q, qd)
    assert np.abs((p_of(h) - p_of(-h)) / (2 * h) - g @ qd).max() < 1e-6
    assert np.abs((p_of(h) - 2 * p + p_of(-h)) / h ** 2 - (g @ qdd + bias)).max() < 1e-6


def test_the_multivariate_couplers_hessian_is_its_second_derivative():
    model = load_osim(DATA / "couplers.osim", urdf_skeleton=False)
    cp = next(c for c in model.couplers if len(c.independent) == 2)
    x, h = np.array([0.3, -0.4]), 1e-5
    _, _, hess = _coupler_derivatives(cp, x)
    for k in range(2):
        e = np.eye(2)[k] * h
        fd = (_coupler_derivatives(cp, x + e)[1] - _coupler_derivatives(cp, x - e)[1]) / (2 * h)
        assert np.abs(fd - hess[k]).max() < 1e-8     # a polynomial: truncation 0, round-off ε/h


def _check_forward(mb, pose, what):
    f = pose["forward"]
    a = mb.forward_dynamics(np.array(pose["q"]), np.array(f["qdot"]), np.array(f["tau"]))
    expected = np.array(f["qddot"])
    bound = 100 * EPS * np.linalg.cond(np.array(pose["mass_matrix"])) * np.abs(expected).max()
    assert np.abs(a - expected).max() <= bound, (what, np.abs(a - expected).max(), bound)


def test_tsm_open_chain_dynamics_and_markers_are_opensims(tsm_open, ref):
    data = ref["models"]["tsm"]
    mb = tsm_open
    assert list(mb.joint_names) == data["coordinates"]
    assert any(np.abs(np.array(p["N"]) - np.eye(len(mb.joint_names))).max() > 0.1 for p in data["poses"])
    for pose in data["poses"]:
        q = np.array(pose["q"])
        assert np.abs(mb.gravity_torques(q) - pose["gravity"]).max() < 1e-6
        assert np.abs(mb.mass_matrix(q) - pose["mass_matrix"]).max() < 1e-9
        _check_forward(mb, pose, "tsm")
        markers = np.array([pose["markers"][n] for n in mb.marker_names])
        assert np.abs(mb.marker_positions(q) - markers).max() < 1e-6


@pytest.mark.parametrize("name", ["BallJoint", "EllipsoidJoint", "FreeJoint", "GimbalJoint", "PlanarJoint",
                                  "ScapulothoracicJoint", "SliderJoint", "UniversalJoint"])
def test_each_joint_type_has_opensims_dynamics(name, ref):
    data = ref["models"][name]
    mb = OsimMultibody(load_osim(ROOT / data["file"], urdf_skeleton=False))
    assert list(mb.joint_names) == data["coordinates"]
    for pose in data["poses"]:
        q = np.array(pose["q"])
        assert np.abs(mb.gravity_torques(q) - pose["gravity"]).max() < 1e-6
        assert np.abs(mb.mass_matrix(q) - pose["mass_matrix"]).max() < 1e-9
        _check_forward(mb, pose, name)


def test_coupled_coordinates_have_opensims_constrained_dynamics(ref):
    data = ref["coupled_forward"]
    model = load_osim(ROOT / data["file"], urdf_skeleton=False)
    model = replace(model, couplers=tuple(replace(c, enforced=c.enforced and c.name not in data["disabled"])
                                          for c in model.couplers))
    mb = OsimMultibody(model)
    assert set(mb.joint_names) - set(mb.independent_names) == set(data["dependent"])
    for pose in data["poses"]:
        q, qd = np.array(pose["q"]), np.array(pose["qdot"])
        # the reference's dependent values are the reader's coupling
        values = coupled_values(model, {n: v for n, v in zip(mb.joint_names, q) if n in mb.independent_names})
        assert np.abs(np.array([values[n] for n in mb.joint_names]) - q).max() < 1e-12
        a = mb.forward_dynamics(q, qd, np.array(pose["tau"]))
        expected = np.array(pose["qddot"])
        bound = 100 * EPS * np.linalg.cond(mb.mass_matrix(q)) * np.abs(expected).max()
        assert np.abs(a - expected).max() <= bound


def test_a_torque_on_a_dependent_joint_acts_through_the_coupling():
    model = load_osim(DATA / "couplers.osim", urdf_skeleton=False)
    mb = OsimMultibody(model)
    rng = np.random.default_rng(5)
    s = 0.3 * rng.standard_normal(len(mb.independent_names))
    q, qd = mb.joints_from_independent(s, rng.standard_normal(len(s)))
    tau = rng.standard_normal(len(q))
    jac = coupling_jacobian(model, dict(zip(mb.independent_names, s)))
    c = jac.matrix[[jac.rows.index(n) for n in mb.joint_names]][:, [jac.columns.index(n) for n in mb.independent_names]]
    only_independent = np.zeros(len(q))
    only_independent[mb.independent_in_joints] = c.T @ tau
    a1, a2 = mb.forward_dynamics(q, qd, tau), mb.forward_dynamics(q, qd, only_independent)
    assert np.abs(a1 - a2).max() < 1e-9 * np.abs(a1).max()
    # and the dependent accelerations follow the coupling: C q̈_s + Ċ q̇_s
    _, _, qdd, _ = mb.coupled(mb.independent(q), mb.independent(qd), mb.independent(a1))
    assert np.abs(qdd[mb.joint_index] - a1).max() < 1e-12 * max(1.0, np.abs(a1).max())


def test_inverse_dynamics_inverts_forward_dynamics_on_the_open_chain(tsm_open):
    rng = np.random.default_rng(11)
    q = tsm_open.q_default + 0.1 * rng.standard_normal(len(tsm_open.joint_names))
    qd, tau = rng.standard_normal(len(q)), rng.standard_normal(len(q))
    a = tsm_open.forward_dynamics(q, qd, tau)
    back = tsm_open.inverse_dynamics(q, qd, a)
    assert np.abs(back - tau).max() < 100 * EPS * np.linalg.cond(tsm_open.mass_matrix(q)) * np.abs(tau).max() + 1e-9


@pytest.mark.parametrize("case", ["free", "thorax_locked"])
def test_assemble_finds_opensims_assembled_pose(tsm, ref, case):
    data = ref["assembled"][case]
    mb = OsimMultibody(tsm, data["locked"])
    q = mb.assemble()
    expected = np.array([data["q"][n] for n in mb.joint_names])
    p, _, j, _, _, _, _ = mb._state_terms(mb.independent(q), np.zeros(len(mb.independent_names)))
    _, jc = mb._constraint_jacobian(p, j)
    sigma = np.linalg.svd(jc, compute_uv=False)
    bound = 10 * data["assembly_accuracy"] / sigma[sigma > 1e-9 * sigma[0]].min()
    assert np.abs(q - expected).max() < bound, (np.abs(q - expected).max(), bound)
    assert np.linalg.norm(mb.constraint_gap(q)) < 1e-12
    assert np.linalg.norm(mb.constraint_gap(mb.q_default[mb.joint_index])) > 1e-3   # the default pose is open


def _passive_run(model, substep, duration, exchange=0.002):
    plant = skeleton_plant(model, 0.0, 0.0, False, False, None, substep, True, THORAX)
    mb = plant.multibody
    q, v = plant.initial_state(mb.assemble(), np.zeros(len(mb.joint_names)))
    e0 = sum(rbm.energies(plant.rigid_body, q, v))
    zero = np.zeros(len(q))
    gap = drift = peak = speed = 0.0
    for _ in range(int(round(duration / exchange))):
        q, v = plant.step(q, v, zero, exchange)
        gap = max(gap, float(np.linalg.norm(mb.constraint_gap(q))))
        speed = max(speed, float(np.linalg.norm(mb.constraint_velocity(q, v))))
        ke, pe = rbm.energies(plant.rigid_body, q, v)
        drift, peak = max(drift, abs(ke + pe - e0)), max(peak, ke)
    return gap, drift, peak, speed


def test_the_tsm_plant_keeps_the_ac_loop_closed_and_conserves_energy(tsm):
    plant = skeleton_plant(tsm, 0.0, 0.0, False, False, None, 0.001, True, THORAX)
    assert isinstance(plant, ConstrainedSkeletonPlant)
    assert plant.joint_names == tuple(n for n in tsm.coordinate_names if n not in THORAX)
    gap, drift, peak, speed = _passive_run(tsm, 0.001, 1.0)
    assert gap < 1e-6
    assert speed < 1e-9             # the velocities projected: J_c q̇ = 0 to round-off
    assert peak > 0.5                        # the arm falls and swings: energy is exchanged
    assert drift < 0.01 * peak, (drift, peak)
    drift_2 = _passive_run(tsm, 0.002, 0.3)[1]
    drift_1 = _passive_run(tsm, 0.001, 0.3)[1]
    assert drift_2 / drift_1 > 8.0, (drift_2, drift_1)      # RK4: 16 for a 4th-order error


def test_the_rigid_body_functions_hand_over_to_the_general_model(tsm):
    rb = general_rigid_body(tsm, locked=THORAX)
    mb = rb.general
    assert rb.coordinate_names == mb.joint_names and len(rb.coordinate_names) == 11
    q = mb.assemble()
    v = np.linspace(-1, 1, len(q))
    assert np.array_equal(rbm.mass_matrix(rb, q), mb.mass_matrix(q))
    assert np.array_equal(rbm.gravity_torques(rb, q), mb.gravity_torques(q))
    assert np.array_equal(rbm.marker_positions(rb, q), mb.marker_positions(q))
    x = rbm.frame_placement(rb, q, "humerus")
    assert np.abs(x - body_transforms(tsm, dict(zip(mb.joint_names, q)))["humerus"]).max() < 1e-12
    jac = rbm.frame_jacobian(rb, q, "hand")
    h = 1e-6
    dq = np.zeros(len(q))
    dq[3] = h
    fd = (rbm.frame_placement(rb, q + dq, "hand")[:3, 3] - rbm.frame_placement(rb, q - dq, "hand")[:3, 3]) / (2 * h)
    assert np.abs(jac[:3, 3] - fd).max() < 1e-8
    assert rbm.energies(rb, q, v) == mb.energies(q, v)
    import pinocchio as pin       # code placing frames itself (the animation) through to_pin
    pin.framesForwardKinematics(rb.model, rb.data, rb.to_pin(q))
    assert np.abs(rb.data.oMf[rb.model.getFrameId("scapula", pin.FrameType.BODY)].homogeneous
                  - body_transforms(tsm, dict(zip(mb.joint_names, q)))["scapula"]).max() < 1e-12
    with pytest.raises(TypeError):
        rb.from_pin(np.zeros(rb.model.nv))
    assert rbm.state_derivative(rb, np.concatenate([q, v]), np.zeros(len(q))).shape == (22,)


def test_inverse_kinematics_fits_the_general_models_markers(tsm):
    from arm_dynamics.inverse_kinematics import coordinate_limits, solve_ik
    rb = general_rigid_body(_open_chain(tsm), locked=THORAX)
    q_true = rb.general.q_default[rb.general.joint_index] + 0.05
    names = list(rb.markers)
    observed = rbm.marker_positions(rb, q_true)[None]
    lo, hi = coordinate_limits(rb)
    assert np.array_equal(lo, [c.range[0] for c in tsm.coordinates if c.name not in THORAX])
    result = solve_ik(rb, names, observed, q0=rb.general.q_default[rb.general.joint_index])
    assert result.rms_error[0] < 1e-8


def test_inverse_kinematics_keeps_the_ac_loop_closed(tsm):
    """With the AC PointConstraint enforced, IK of the markers of an assembled pose recovers
    that pose and closes the loop (projected: 1e-12 m); markers displaced by up to 5 mm (a real
    capture) still give a closed loop, and a marker fit no worse than the noise."""
    from arm_dynamics.inverse_kinematics import solve_ik
    rb = general_rigid_body(tsm, locked=THORAX)
    mb = rb.general
    # the TSM's 24 markers are on the thorax, clavicle, scapula and humerus: the elbow and the
    # forearm are not seen, and stay where the fit starts (the default pose)
    seen = np.array([n not in ("elbow_flexion", "pro_sup") for n in mb.joint_names])
    q_true = mb.assemble(mb.q_default[mb.joint_index] + 0.1 * seen)
    assert np.linalg.norm(mb.constraint_gap(q_true)) < 1e-11
    names = list(rb.markers)
    exact = rbm.marker_positions(rb, q_true)
    noisy = exact + np.random.default_rng(4).uniform(-0.005, 0.005, exact.shape)
    result = solve_ik(rb, names, np.stack([exact, noisy]), q0=mb.q_default[mb.joint_index])
    np.testing.assert_allclose(result.position[0], q_true, atol=1e-6)   # solver tolerance
    for q in result.position:
        assert np.linalg.norm(mb.constraint_gap(q)) < 1e-11
    assert result.rms_error[0] < 1e-7 and result.rms_error[1] < 0.005


def test_locked_coordinates_are_checked(tsm):
    with pytest.raises(OsimError, match="not coordinates of the model"):
        OsimMultibody(tsm, ["no_such"])
    model, general = plant_model(TSM, THORAX)
    assert general and joint_names_of(model, general, THORAX) == tuple(n for n in tsm.coordinate_names
                                                                       if n not in THORAX)


BODIES = ROOT / "ros2_ws/src/neuromuscular_common/neuromuscular_common/bodies"


@pytest.mark.parametrize("path", [ROOT / "models/opensim-arm26/arm26.osim", ROOT / "models/macaque-arm/macaque-arm.osim",
                                  ROOT / "models/limblab-monkey-arm/monkeyArm_current.osim",
                                  BODIES / "macaque-arm-pyomeca.osim"], ids=lambda p: p.stem)
def test_the_shipped_bodies_keep_the_urdf_path(path):
    model, general = plant_model(path)
    assert not general
    plant = skeleton_plant(model, 20.0, 0.01)
    reference = rbm.from_osim(load_osim(path))
    assert plant.rigid_body.general is None
    q = np.full(len(model.coordinate_names), 0.2)
    assert np.array_equal(rbm.gravity_torques(plant.rigid_body, q), rbm.gravity_torques(reference, q))


def _tsm_body(joints, locked):
    return parse_body({"name": "tsm", "joints": [{"name": n} for n in joints],
                       "plant": {"kind": "osim_skeleton",
                                 "parameters": {"model_file": str(TSM), "locked_coordinates": locked}}},
                      Path("tsm.yaml"))


def test_the_osim_skeleton_kind_builds_the_general_plant(tsm):
    joints = [n for n in tsm.coordinate_names if n not in THORAX]
    body = _tsm_body(joints, THORAX)
    values = resolve(OSIM_SKELETON.parameters, body.plant.parameters)
    plant = OSIM_SKELETON.build(body, values)
    assert isinstance(plant, ConstrainedSkeletonPlant) and plant.joint_names == tuple(joints)
    with pytest.raises(ParameterError, match="are not the coordinates"):
        OSIM_SKELETON.build(_tsm_body(list(tsm.coordinate_names), THORAX), values)
    bad = _tsm_body(joints, THORAX)
    with pytest.raises(ParameterError, match="locked_coordinates"):
        OSIM_SKELETON.build(bad, resolve(OSIM_SKELETON.parameters, {**body.plant.parameters,
                                                                    "locked_coordinates": ["nope"]}))
    with pytest.raises(ParameterError, match="prescribed joints are not supported"):
        OSIM_SKELETON.build(body, resolve(OSIM_SKELETON.parameters, {
            **body.plant.parameters, "prescribed_joints": ["elbow_flexion"], "prescribed_function": ["constant"],
            "prescribed_start_time": [0.0], "prescribed_duration": [0.0], "prescribed_start": [0.0],
            "prescribed_amplitude": [0.0]}))


def test_the_plant_applies_the_models_coordinate_limit_forces():
    """A CoordinateLimitForce added to arm26's ForceSet (on the elbow, limits 10°..120°) acts in
    the plant, URDF path and general path alike: q̈ with it − q̈ without it = M⁻¹ τ_limit(q, q̇),
    τ_limit the function checked against OpenSim (test_osim_muscle_properties.py)."""
    from arm_dynamics.osim import parse_osim
    from arm_dynamics.osim_forces import coordinate_limit_force
    from arm_dynamics.rigid_body import mass_matrix

    text = (Path(__file__).resolve().parents[4] / "models/opensim-arm26/arm26.osim").read_text()
    force = ("<CoordinateLimitForce name=\"elbow_limit\"><coordinate>r_elbow_flex</coordinate>"
             "<upper_stiffness>2</upper_stiffness><upper_limit>120</upper_limit>"
             "<lower_stiffness>3</lower_stiffness><lower_limit>10</lower_limit>"
             "<damping>0.05</damping><transition>4</transition></CoordinateLimitForce>")
    with_force = text.replace("<ForceSet name=\"forceset\">\n\t\t\t<objects>",
                              "<ForceSet name=\"forceset\">\n\t\t\t<objects>" + force, 1)
    assert with_force != text
    q, v = np.array([0.3, np.deg2rad(125.0)]), np.array([0.2, 1.5])     # past the upper limit
    for general in (False, True):
        plants = [skeleton_plant(parse_osim(t, "arm26.osim", urdf_skeleton=not general), 20.0,
                                 0.01, True, True, None, 0.001, general)
                  for t in (text, with_force)]
        assert len(plants[1].rigid_body.passive.limit_forces) == 1
        f = parse_osim(with_force, "arm26.osim").coordinate_limit_forces[0]
        tau = np.array([0.0, float(coordinate_limit_force(f, q[1], v[1]))])
        assert tau[1] < 0                                                 # it pushes back
        delta = plants[1].acceleration(q, v, np.zeros(2)) - plants[0].acceleration(q, v, np.zeros(2))
        np.testing.assert_allclose(delta, np.linalg.solve(mass_matrix(plants[0].rigid_body, q), tau),
                                   rtol=1e-9, atol=1e-9)
