"""WeldConstraint: read (arm_dynamics.osim) and enforced (arm_dynamics.osim_multibody: KKT
dynamics, Baumgarte, projection, assembly; skeleton.ConstrainedSkeletonPlant; IK), against
OpenSim 4.6.

Reference: ``tools/opensim/weld_reference.py`` (``data/weld_reference.json``) on
``data/weld_loop.osim``: two chains of four PinJoints from ground whose tips ``l4`` and ``r4``
a WeldConstraint joins (frame 1 a PhysicalOffsetFrame of the constraint's own ``<frames>``,
frame 2 the child frame of joint ``r4j``, a PhysicalOffsetFrame of the joint's ``<frames>``); 8
coordinates − 6 weld rows = 2 degrees of freedom; a CoordinateActuator per coordinate.

Tolerances:

* assembly: OpenSim's ``Model::assemble`` at ``assembly_accuracy`` 1e-12 (its weld gaps
  ≤ 1e-15 m / rad) against our least-change assembly solved to ‖gap‖ ≤ 1e-12: both are the
  same optimum, apart by ≲ the constraint accuracy × ‖J_c⁺‖ (≈ 10 m⁻¹ here, computed below)
  plus OpenSim's optimality tolerance: 1e-10 rad (measured 3e-13 rad);
* accelerations: at OpenSim's consistent states (gaps ≤ 1e-15, the velocity map's residual
  ≤ 1e-15) both solve the same KKT system [[M, J_cᵀ], [J_c, 0]]; rounding (2.2e-16) × its
  condition (asserted < 1e5, measured 60) ≈ 2e-11: 1e-10 of max |q̈| (measured 1.4e-14);
* the 1 s run of our plant (RK4, 1 ms sub-steps, projection at every sub-step's end) against
  OpenSim's ``Manager`` at accuracy 1e-8: RK4's global error at h = 1 ms is ≈ 1.8e-8 rad here
  (it falls to 2.4e-9 at h = 0.5 ms, the h⁴ rate down to OpenSim's own error): 1e-7 rad; the
  weld's gaps along the run ≤ 1e-6 m / 1e-6 rad (issue 17's bound; measured 5e-13);
* IK against OpenSim's IK at accuracy 1e-10 (constraint weight ∞): the bound of
  ``test_ik_couplers.test_a_loop_with_couplers_is_opensims_ik`` (the solvers' cost tolerance
  through the marker Jacobian in the loop's null space, plus the LOOP_WEIGHT penalty's offset),
  computed per frame (≈ 8e-7 rad here; measured 2e-8); the weld closed after the projection
  to 1e-11 (measured 5e-16); noise-free markers recovered to 1e-8 (measured 2e-14).
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics.inverse_kinematics import LOOP_WEIGHT, MarkerFit, marker_indices, solve_ik
from arm_dynamics.osim import (OsimError, homogeneous, joint_frame_transforms, load_osim, parse_osim,
                               rotation_xyz_body_fixed)
from arm_dynamics.osim_multibody import PROJECTION_TOLERANCE, OsimMultibody, general_rigid_body
from arm_dynamics.skeleton import plant_model, skeleton_plant

DATA = Path(__file__).resolve().parent / "data"
OSIM = DATA / "weld_loop.osim"


@pytest.fixture(scope="module")
def ref():
    return json.loads((DATA / "weld_reference.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def model():
    return load_osim(OSIM, urdf_skeleton=False)


@pytest.fixture(scope="module")
def mb(model):
    return OsimMultibody(model)


def _with_weld(weld_xml: str) -> str:
    """weld_loop.osim with its WeldConstraint replaced by ``weld_xml``."""
    text = OSIM.read_text(encoding="utf-8")
    return re.sub(r"<WeldConstraint .*?</WeldConstraint>", weld_xml, text, count=1, flags=re.S)


# ---------------------------------------------------------------- reading

def test_the_weld_frames_are_resolved_through_their_paths(model, mb, ref):
    (w,) = model.weld_constraints
    assert (w.name, w.body_1, w.body_2, w.enforced) == ("tip_weld", "l4", "r4", True)
    # socket_frame2 = /jointset/r4j/r4_offset: the joint's child frame, not the constraint's own
    # (identity) frame of the same name
    r4j = next(j for j in model.joints if j.name == "r4j")
    np.testing.assert_array_equal(w.offset_2, joint_frame_transforms(r4j)[1])
    assert not np.allclose(w.offset_2, np.eye(4))
    # socket_frame1 = l4_offset (relative: the constraint's <frames>), closed where OpenSim closes it
    assert mb.joint_names == tuple(ref["coordinates"]) and mb.closes_loops and mb.constrained
    pos, ang = mb.loop_gaps(np.array(ref["init_system"]["q"]))
    assert pos.shape == (1,) and ang.shape == (1,) and pos[0] < 1e-14 and ang[0] < 1e-14
    assert plant_model(OSIM)[1]          # an enforced weld takes the general (Pinocchio) path


def test_opensim3_bodies_ground_and_chained_offset_frames():
    loc, ori = np.array([0.1, -0.2, 0.05]), np.array([0.3, -0.1, 0.7])
    v3 = ('<WeldConstraint name="w3"><isDisabled>true</isDisabled><body_1>l4</body_1>'
          '<location_body_1>0.1 -0.2 0.05</location_body_1><orientation_body_1>0.3 -0.1 0.7</orientation_body_1>'
          '<body_2>r4</body_2></WeldConstraint>')
    (w,) = parse_osim(_with_weld(v3), "m.osim", urdf_skeleton=False).weld_constraints
    assert (w.body_1, w.body_2, w.enforced) == ("l4", "r4", False)
    np.testing.assert_array_equal(w.offset_1, homogeneous(rotation_xyz_body_fixed(ori), loc))
    np.testing.assert_array_equal(w.offset_2, np.eye(4))
    frame = ('<PhysicalOffsetFrame name="{n}"><socket_parent>{p}</socket_parent><translation>{t}</translation>'
             '<orientation>{o}</orientation></PhysicalOffsetFrame>')
    chained = ('<WeldConstraint name="w"><socket_frame1>f1</socket_frame1><socket_frame2>{f2}</socket_frame2>'
               '<frames>' + frame.format(n="f0", p="/bodyset/l3", t="0 0.1 0", o="0.2 0 0")
               + frame.format(n="f1", p="../f0", t="0.05 0 0", o="0 0 -0.4") + '</frames></WeldConstraint>')
    x0 = homogeneous(rotation_xyz_body_fixed([0.2, 0.0, 0.0]), [0.0, 0.1, 0.0])
    x1 = homogeneous(rotation_xyz_body_fixed([0.0, 0.0, -0.4]), [0.05, 0.0, 0.0])
    (w,) = parse_osim(_with_weld(chained.format(f2="/ground")), "m.osim", urdf_skeleton=False).weld_constraints
    assert (w.body_1, w.body_2) == ("l3", "ground")
    np.testing.assert_allclose(w.offset_1, x0 @ x1, atol=1e-15)
    np.testing.assert_array_equal(w.offset_2, np.eye(4))
    # l3's chained frame welded to r4's origin: 3 + 4 pins − 6 rows; the assembly closes it
    m = parse_osim(_with_weld(chained.format(f2="../../bodyset/r4")), "m.osim", urdf_skeleton=False)
    (w,) = m.weld_constraints
    assert (w.body_1, w.body_2) == ("l3", "r4")
    mb = OsimMultibody(m)
    q = mb.assemble()
    assert np.linalg.norm(mb.constraint_gap(q)) <= PROJECTION_TOLERANCE
    np.testing.assert_allclose(mb.frame_placement(q, "l3") @ x0 @ x1, mb.frame_placement(q, "r4"), atol=1e-12)


W = r"m\.osim: ConstraintSet/WeldConstraint 'w'"


@pytest.mark.parametrize("weld, message", [
    ('<WeldConstraint name="w"><socket_frame1>/jointset/r4j/nope</socket_frame1>'
     '<socket_frame2>/ground</socket_frame2></WeldConstraint>',
     W + r"/socket_frame1: '/jointset/r4j/nope' names no body, ground or offset frame of the model"),
    ('<WeldConstraint name="w"><socket_frame1>/bodyset/l4</socket_frame1>'
     '<socket_frame2>/jointset/l4j/l4_offset</socket_frame2></WeldConstraint>',
     W + r": both frames are on 'l4': a weld of a body to itself constrains nothing"),
    ('<WeldConstraint name="w"><socket_frame1>../../../bodyset/l4</socket_frame1>'
     '<socket_frame2>/ground</socket_frame2></WeldConstraint>',
     W + r"/socket_frame1: '../../../bodyset/l4' climbs above the model \(relative to /constraintset/w\)"),
    ('<WeldConstraint name="w"><socket_frame2>/ground</socket_frame2></WeldConstraint>',
     W + r": missing <socket_frame1> \(OpenSim 3: <body_1>\)"),
    ('<WeldConstraint name="w"><socket_frame1>f</socket_frame1><socket_frame2>/ground</socket_frame2>'
     '<frames><PhysicalOffsetFrame name="f"><socket_parent>/bodyset/zz</socket_parent></PhysicalOffsetFrame>'
     '</frames></WeldConstraint>',
     W + r"/socket_frame1/PhysicalOffsetFrame 'f': '/bodyset/zz' names no body"),
    ('<WeldConstraint name="w"><body_1>l4</body_1><body_2>r4</body_2><location_body_2>1 2</location_body_2>'
     '</WeldConstraint>', W + r"/location_body_2: "),
])
def test_errors_name_the_element(weld, message):
    with pytest.raises(OsimError, match=message):
        parse_osim(_with_weld(weld), "m.osim", urdf_skeleton=False)


def test_another_constraint_class_is_still_refused():
    with pytest.raises(OsimError, match=r"m\.osim: ConstraintSet/ConstantDistanceConstraint 'c': unsupported "
                                        r"constraint type ConstantDistanceConstraint \(supported: "
                                        r"CoordinateCouplerConstraint, PointConstraint, WeldConstraint;"):
        parse_osim(_with_weld('<ConstantDistanceConstraint name="c"/>'), "m.osim", urdf_skeleton=False)


# ---------------------------------------------------------------- against OpenSim

def test_the_assembly_is_opensims(mb, ref):
    cases = [(ref["default"], ref["init_system"]["q"])] + [(a["start"], a["q"]) for a in ref["assembled"]]
    for start, expected in cases:
        q = mb.assemble(np.array(start))
        assert np.linalg.norm(mb.constraint_gap(q)) <= PROJECTION_TOLERANCE
        _, jc = mb._constraint_jacobian(mb.pin_configuration(q), np.eye(len(q)))
        assert np.linalg.norm(np.linalg.pinv(jc), 2) < 100.0       # the bound's ‖J_c⁺‖, m⁻¹ (rad⁻¹)
        np.testing.assert_allclose(q, expected, rtol=0, atol=1e-10)
        assert np.abs(q - np.array(start)).max() > 1e-3          # the start was open: assembly moved it


def test_the_constrained_accelerations_are_opensims(mb, ref):
    for st in ref["accelerations"]:
        q, qd, tau = (np.array(st[k]) for k in ("q", "qdot", "tau"))
        assert max(st["gaps"]) < 1e-14 and st["velocity_gap"] < 1e-14
        assert np.abs(mb.constraint_velocity(q, qd)).max() < 1e-14
        _, jc = mb._constraint_jacobian(mb.pin_configuration(q), np.eye(len(q)))
        kkt = np.block([[mb.mass_matrix(q), jc.T], [jc, np.zeros((len(jc), len(jc)))]])
        assert np.linalg.cond(kkt) < 1e5                              # the bound's condition
        qdd = mb.forward_dynamics(q, qd, tau)
        expected = np.array(st["qddot"])
        np.testing.assert_allclose(qdd, expected, rtol=0, atol=1e-10 * np.abs(expected).max())
        # the open chain (no weld) is far from it: the weld's forces act
        open_chain = np.linalg.solve(mb.mass_matrix(q), tau - mb.inverse_dynamics(q, qd, np.zeros(len(q))))
        assert np.abs(open_chain - expected).max() > 0.1 * np.abs(expected).max()


def test_a_second_of_our_plant_keeps_the_weld_closed_and_follows_opensim(model, ref):
    plant = skeleton_plant(model, 0.0, 0.0, ligaments=False, dampers=False, general=True, max_substep=0.001)
    mb = plant.multibody
    fwd = ref["forward"]
    q, qd = plant.initial_state(np.array(ref["default"]), np.zeros(len(ref["default"])))
    np.testing.assert_allclose(q, fwd["q0"], rtol=0, atol=1e-10)       # initSystem's assembly
    tau = np.array(fwd["tau"])
    worst = np.zeros(2)
    samples = iter(fwd["samples"])
    for k in range(1, 101):
        q, qd = plant.step(q, qd, tau, 0.01)
        pos, ang = mb.loop_gaps(q)
        worst = np.maximum(worst, [pos.max(), ang.max()])
        if k % 10 == 0:
            s = next(samples)
            np.testing.assert_allclose(q, s["q"], rtol=0, atol=1e-7, err_msg=f"t = {s['t']}")
    assert worst[0] <= 1e-6 and worst[1] <= 1e-6
    assert np.abs(q - np.array(fwd["q0"])).max() > 0.1          # it moved


def test_the_ik_keeps_the_weld_closed_and_is_opensims(ref):
    ik = ref["ik"]
    rb = general_rigid_body(load_osim(OSIM, urdf_skeleton=False))
    mb, names = rb.general, rb.coordinate_names
    result = solve_ik(rb, ik["markers"], np.array(ik["observed"]), q0=mb.q_default[mb.joint_index])
    assert result.success.all()
    tight = np.array([[f[n] for n in names] for f in ik["solution"]])
    fit = MarkerFit(rb, marker_indices(rb, ik["markers"]))
    bound = np.empty(len(tight))
    for k, q in enumerate(result.position):
        x, jac = fit.positions_and_jacobians(q)
        jx = jac.reshape(-1, len(q))
        r = (x - np.array(ik["observed"][k])).ravel()
        _, jc = mb._constraint_jacobian(mb.pin_configuration(q), np.eye(len(q)))
        null = np.linalg.svd(jc)[2][jc.shape[0]:].T
        solver = np.sqrt(2 * ik["accuracy"] * (r @ r)) / np.linalg.svd(jx @ null, compute_uv=False)[-1]
        sigma_c = np.linalg.svd(jc, compute_uv=False)[-1]
        penalty = np.linalg.norm(jx, 2) * np.linalg.norm(r) / (LOOP_WEIGHT ** 2 * sigma_c ** 2)
        bound[k] = solver + penalty
        pos, ang = mb.loop_gaps(q)
        assert pos.max() < 1e-11 and ang.max() < 1e-11
    assert bound.max() < 1e-5
    np.testing.assert_array_less(np.abs(result.position - tight), np.broadcast_to(bound[:, None], tight.shape))
    # noise-free markers of OpenSim's assembled poses: recovered to the solver's step
    exact = solve_ik(rb, ik["markers"], np.array(ik["exact_markers"]), q0=mb.q_default[mb.joint_index])
    true = np.array([[f[n] for n in names] for f in ik["true"]])
    np.testing.assert_allclose(exact.position, true, rtol=0, atol=1e-8)
