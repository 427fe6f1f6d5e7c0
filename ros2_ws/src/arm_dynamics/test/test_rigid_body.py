"""Pinocchio rigid-body dynamics of the OpenSim skeletons (arm_dynamics.rigid_body), P ch. 2.

OpenSim's numbers come from test/data/skeleton_reference_<model>.json (OpenSim 4.6,
tools/opensim/skeleton_reference.py). Bounds:
* markers 1e-6 m, gravity torques 1e-6 N·m (the brief's); measured: macaque 5.4e-9 m /
  4.2e-9 N·m — OpenSim's upgrade of the 3.0 file rounds two joint orientations to 6 digits
  (test_osim_import) — arm26 1.1e-16 m / 2.7e-15 N·m;
* τ → q̈ → τ 1e-9 (ABA then RNEA are exact to round-off, ~1e-15 here);
* energy: RK4 over 2 s of free motion (no dampers, no ligaments), dt = 2e-4 s (macaque) and
  1e-3 s (arm26); RK4's energy error is O(dt⁴): measured 1.2e-9 and 8.9e-11 of the largest
  kinetic energy of the run (a scale free of the potential's arbitrary zero); bound 1e-3.
"""
import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from arm_dynamics import passive_joints as pj
from arm_dynamics import rigid_body as rb
from arm_dynamics.integrators import rk4_step
from arm_dynamics.osim import load_osim
from arm_dynamics.urdf import osim_to_urdf

ROOT = Path(__file__).resolve().parents[4]
DATA = Path(__file__).resolve().parent / "data"
MODELS = {
    "limblab-monkey-arm": ROOT / "models/limblab-monkey-arm/monkeyArm_current.osim",
    "opensim-arm26": ROOT / "models/opensim-arm26/arm26.osim",
}


@pytest.fixture(scope="module", params=sorted(MODELS))
def arm(request):
    osim = load_osim(MODELS[request.param])
    ref = json.loads((DATA / f"skeleton_reference_{request.param}.json").read_text(encoding="utf-8"))
    return request.param, osim, rb.from_osim(osim), ref


def test_pinocchio_loads_the_urdf_one_joint_per_coordinate(arm):
    _, osim, body, ref = arm
    assert body.model.nq == body.model.nv == len(osim.coordinates)
    assert body.coordinate_names == tuple(ref["coordinates"])
    assert body.markers == tuple(ref["markers"])
    np.testing.assert_array_equal(body.model.gravity.linear, osim.gravity)
    lo = np.array([c.range[0] for c in osim.coordinates])
    hi = np.array([c.range[1] for c in osim.coordinates])
    np.testing.assert_array_equal(body.passive.lower, lo)
    np.testing.assert_array_equal(body.passive.upper, hi)


def test_pinocchio_inertias_are_the_files_bodies(arm):
    """Each Pinocchio joint's inertia = the sum of the file's bodies merged onto it (fixed joints),
    each body's CoM and inertia about it moved by the body frame's placement in the joint frame."""
    _, osim, body, _ = arm
    model = body.model
    expected = [pin.Inertia.Zero() for _ in range(model.njoints)]
    for b in osim.bodies:
        fid = model.getBodyId(b.name)
        frame = model.frames[fid]
        expected[frame.parentJoint] += frame.placement.act(pin.Inertia(b.mass, b.mass_center, b.inertia))
    for jid in range(1, model.njoints):
        np.testing.assert_allclose(model.inertias[jid].matrix(), expected[jid].matrix(), rtol=0, atol=1e-15)
    moving = sum(b.mass for b in osim.bodies if model.frames[model.getBodyId(b.name)].parentJoint > 0)
    assert pin.computeTotalMass(model) == pytest.approx(moving, abs=1e-15)


def test_marker_positions_equal_opensim(arm):
    _, _, body, ref = arm
    assert len(ref["samples"]) >= 6
    for s in ref["samples"]:
        np.testing.assert_allclose(rb.marker_positions(body, np.array(s["q"])), s["markers"], rtol=0, atol=1e-6)


def test_gravity_torques_equal_opensim_static_inverse_dynamics(arm):
    _, _, body, ref = arm
    for s in ref["samples"]:
        q = np.array(s["q"])
        np.testing.assert_allclose(rb.gravity_torques(body, q), s["gravity_torque"], rtol=0, atol=1e-6)
        n = len(q)
        np.testing.assert_allclose(rb.inverse_dynamics(body, q, np.zeros(n), np.zeros(n)),
                                   s["gravity_torque"], rtol=0, atol=1e-6)


def test_tau_to_acceleration_to_tau_round_trip_and_mass_matrix(arm):
    _, _, body, ref = arm
    rng = np.random.default_rng(7)
    for s in ref["samples"]:
        q = np.array(s["q"])
        n = len(q)
        v = rng.uniform(-2.0, 2.0, n)
        tau = rng.uniform(-0.5, 0.5, n)
        a = rb.forward_dynamics(body, q, v, tau)
        np.testing.assert_allclose(rb.inverse_dynamics(body, q, v, a), tau, rtol=0, atol=1e-9)
        m = rb.mass_matrix(body, q)
        np.testing.assert_allclose(m, m.T, rtol=0, atol=0)
        assert np.all(np.linalg.eigvalsh(m) > 0)
        bias = rb.inverse_dynamics(body, q, v, np.zeros(n))
        np.testing.assert_allclose(m @ a + bias, tau, rtol=0, atol=1e-9)


def test_marker_jacobians_are_the_derivative_of_marker_positions(arm):
    _, _, body, ref = arm
    q = np.array(ref["samples"][2]["q"])
    h = 1e-6
    for k, name in enumerate(body.markers):
        jac = rb.frame_jacobian(body, q, name)[:3]
        fd = np.column_stack([(rb.marker_positions(body, q + h * e)[k] - rb.marker_positions(body, q - h * e)[k]) / (2 * h)
                              for e in np.eye(len(q))])
        np.testing.assert_allclose(jac, fd, rtol=0, atol=1e-8)   # central difference: O(h²) ≈ 1e-12 m/rad
        np.testing.assert_allclose(rb.frame_placement(body, q, name)[:3, 3], rb.marker_positions(body, q)[k],
                                   rtol=0, atol=1e-15)


FREE_MOTION = {
    "limblab-monkey-arm": ([-0.3, 0.2, 0.4, 1.2, 0.3, 0.2, -0.1], [1.0, -0.5, 1.0, -1.0, 2.0, 1.0, -1.0], 2e-4),
    "opensim-arm26": ([0.5, 1.0], [1.0, -1.0], 1e-3),
}


def test_energy_is_conserved_in_free_motion(arm):
    name, _, body, _ = arm
    q0, v0, dt = FREE_MOTION[name]
    q, v = np.array(q0), np.array(v0)
    zero = np.zeros(len(q))
    acc = lambda q, v, u: rb.forward_dynamics(body, q, v, u)          # noqa: E731 (passive off)
    energy, kinetic = [], []
    for k in range(int(round(2.0 / dt)) + 1):
        ke, pe = rb.energies(body, q, v)
        energy.append(ke + pe)
        kinetic.append(ke)
        q, v = rk4_step(acc, q, v, zero, dt)
    drift = np.max(np.abs(np.array(energy) - energy[0])) / max(kinetic)
    assert drift < 1e-3


def _passive(n: int) -> pj.PassiveJoints:
    return pj.PassiveJoints(np.full(n, -0.5), np.full(n, 1.0), np.arange(1.0, n + 1.0), np.full(n, pj.SEED_DAMPING))


def test_ligaments_are_zero_inside_the_limits_and_restoring_beyond():
    p = _passive(3)
    inside = np.array([-0.5, 0.2, 1.0])
    np.testing.assert_array_equal(pj.ligament_torques(inside, p), np.zeros(3))
    beyond = np.array([-0.7, 1.3, 1.1])          # below, above, above
    np.testing.assert_allclose(pj.ligament_torques(beyond, p), [-1.0 * -0.2, -2.0 * 0.3, -3.0 * 0.1], rtol=1e-12)
    assert np.all(np.sign(pj.ligament_torques(beyond, p)) == [1, -1, -1])   # back towards the range
    off = pj.PassiveJoints(p.lower, p.upper, p.stiffness, p.damping, ligaments=False)
    np.testing.assert_array_equal(pj.ligament_torques(beyond, off), np.zeros(3))


def test_dampers_are_minus_c_qdot_with_the_seed_constant():
    assert pj.SEED_DAMPING == pytest.approx(1.745e-4 * 180.0 / np.pi, rel=1e-15)   # N m s/deg → /rad
    p = _passive(3)
    v = np.array([0.3, -2.0, 5.0])
    np.testing.assert_allclose(pj.damper_torques(v, p), -pj.SEED_DAMPING * v, rtol=1e-15)
    np.testing.assert_allclose(pj.passive_torques(np.zeros(3), v, p), -pj.SEED_DAMPING * v, rtol=1e-15)


def test_passive_torques_enter_forward_dynamics(arm):
    _, _, body, ref = arm
    q = np.array(ref["samples"][1]["q"])
    n = len(q)
    q[0] = body.passive.upper[0] + 0.1
    v = np.linspace(-1.0, 1.0, n)
    tau = np.full(n, 0.01)
    a = rb.forward_dynamics(body, q, v, tau, passive=True)
    np.testing.assert_allclose(rb.inverse_dynamics(body, q, v, a), tau + pj.passive_torques(q, v, body.passive),
                               rtol=0, atol=1e-9)
    assert pj.passive_torques(q, np.zeros(n), body.passive)[0] == pytest.approx(-pj.DEFAULT_LIGAMENT_STIFFNESS * 0.1)


def test_build_errors_name_the_joint_or_link():
    osim = load_osim(MODELS["opensim-arm26"])
    urdf = osim_to_urdf(osim)
    with pytest.raises(KeyError, match="no joint 'r_wrist'"):
        rb.build_rigid_body(urdf, ["r_shoulder_elev", "r_wrist"])
    with pytest.raises(KeyError, match="marker 'm': URDF has no link 'femur'"):
        rb.build_rigid_body(urdf, osim.coordinate_names, markers=[("m", "femur", np.zeros(3))])
