"""OpenSim 4.6's passive forces — CoordinateLimitForce, Ligament, PathSpring,
SpringGeneralizedForce, BushingForce, ExpressionBasedBushingForce, PointToPointSpring — read (``arm_dynamics.osim.read_passive_forces``), evaluated (``arm_dynamics.osim_forces``) and
applied in the plant (``arm_dynamics.model_forces``), against OpenSim's own numbers
(``data/passive_force_reference.json`` and the models ``data/passive_forces/*.osim``, written by
``tools/opensim/passive_force_reference.py``: generalized forces τ = M (u̇_with − u̇_without)
and u̇ at random states of a three-body pin chain, OpenSim's speeds = q̇ there).

Tolerances:

* closed-form forces (CoordinateLimitForce, SpringGeneralizedForce, BushingForce,
  ExpressionBasedBushingForce, PointToPointSpring): 1e-9 of the largest |τ| — the
  reference is M Δu̇, exact to ~cond(M)·1e-16 relative; the bushing's kinematics
  (Pinocchio's placements and Jacobians vs Simbody's) agree to round-off;
* path forces: the path lengths to 1e-12 m (same points, same kinematics), the moment arms
  are central differences of the path geometry (``ModelPaths``: error ≲ 2e-11 m), so
  |Δτ| ≤ T·1e-10 m + 1e-9·max|τ| (T the tension);
* plant accelerations (q̈ of the plant, ligaments and dampers off, vs OpenSim's u̇ with the
  force and gravity): 1e-8 of the largest |u̇| plus the path-force bound through M⁻¹ — the
  rigid-body dynamics agree with OpenSim's to round-off (test_osim_multibody.py);
* forward simulations (the plant's RK4 at 1 ms vs OpenSim's Manager at accuracy 1e-8, from
  the same state, no controls): 1e-7 rad and 1e-6 rad/s — OpenSim's error control at 1e-8 per
  step over ~10² steps; the plant's RK4 at 1 ms and at 0.5 ms agree to ≤ 2e-10 rad and
  1.2e-9 rad/s (measured), so the difference is OpenSim's integration error (measured
  ≤ 5e-9 rad, 5e-8 rad/s, but 1.5e-8 rad, 3.6e-7 rad/s at 0.1 s on the
  ExpressionBasedBushingForce with its cubic stiffnesses, where the plant at 1, 0.5 and
  0.25 ms agrees to 3e-10 rad, 7e-9 rad/s).
"""
from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics.osim import (LIGAMENT_CURVE_X, LIGAMENT_CURVE_Y, OsimError, load_osim, parse_osim)
from arm_dynamics.osim_forces import (bushing_deflection, bushing_generalized_force, coordinate_limit_force,
                                      ligament_tension,
                                      path_generalized_forces, path_spring_tension,
                                      point_to_point_spring_generalized_force, spring_generalized_force,
                                      xyz_body_fixed_angles)
from arm_dynamics.osim import rotation_xyz_body_fixed
from arm_dynamics.osim_multibody import general_rigid_body
from arm_dynamics.rigid_body import frame_jacobian, frame_placement, mass_matrix
from arm_dynamics.skeleton import plant_model, skeleton_plant

DATA = Path(__file__).resolve().parent / "data"
_DATA = json.loads((DATA / "passive_force_reference.json").read_text())
REF, LEPTON = _DATA["forces"], _DATA["lepton"]
PATH_KINDS = ("Ligament", "LigamentCurve", "PathSpring")
MOMENT_ARM_ERROR = 1e-10      # m, bound on the central-difference moment arms (module docstring)


def _model(kind: str):
    return load_osim(DATA / REF[kind]["model"], urdf_skeleton=False)


def _samples(kind: str):
    for s in REF[kind]["samples"]:
        yield np.array(s["q"]), np.array(s["qdot"]), s


def _paths(model, force):
    from muscle_model.osim_paths import ModelPaths

    return ModelPaths(replace(model, muscles=(force.as_path(),)))


# ---------------------------------------------------------------- reading
def test_each_force_is_read_with_its_properties():
    lig = _model("Ligament").ligaments[0]
    p = REF["Ligament"]["properties"]
    assert (lig.name, lig.resting_length, lig.pcsa_force) == ("lig", p["resting_length"], p["pcsa_force"])
    assert [pt.body for pt in lig.path_points] == ["ground", "b1", "b2", "b3"]
    # no force_length_curve in the file: OpenSim's default SimmSpline
    np.testing.assert_array_equal(lig.force_length_curve.x, LIGAMENT_CURVE_X)
    np.testing.assert_array_equal(lig.force_length_curve.y, LIGAMENT_CURVE_Y)
    own = _model("LigamentCurve").ligaments[0].force_length_curve
    np.testing.assert_array_equal(np.c_[own.x, own.y], REF["LigamentCurve"]["properties"]["force_length_curve"])
    ps = _model("PathSpring").path_springs[0]
    p = REF["PathSpring"]["properties"]
    assert (ps.resting_length, ps.stiffness, ps.dissipation) == (p["resting_length"], p["stiffness"], p["dissipation"])
    wrapped = _model("PathSpringWrap").path_springs[0]
    assert [w.wrap_object for w in wrapped.path_wraps] == ["joint_cylinder"]
    sg = _model("SpringGeneralizedForce").spring_generalized_forces[0]
    p = REF["SpringGeneralizedForce"]["properties"]
    assert (sg.coordinate, sg.stiffness, sg.rest_length, sg.viscosity) == \
        (p["coordinate"], p["stiffness"], p["rest_length"], p["viscosity"])
    b = _model("BushingForce").bushing_forces[0]
    p = REF["BushingForce"]["properties"]
    assert (b.body_1, b.body_2) == (p["frame1"][0], p["frame2"][0])
    np.testing.assert_allclose(np.r_[b.translation_1, b.orientation_1, b.translation_2, b.orientation_2],
                               np.r_[p["frame1"][1], p["frame1"][2], p["frame2"][1], p["frame2"][2]], rtol=1e-15)
    for k in ("rotational_stiffness", "translational_stiffness", "rotational_damping", "translational_damping"):
        np.testing.assert_array_equal(getattr(b, k), p[k])
    lim = _model("CoordinateLimitForce").coordinate_limit_forces[0]
    p = REF["CoordinateLimitForce"]["properties"]
    assert {k: getattr(lim, k) for k in p} == p
    for kind in REF:                                        # read, so not listed as read past
        assert not [e for e, _ in _model(kind).skipped if e.startswith("ForceSet/")]


def test_the_default_reader_keeps_path_forces_and_bushings_read_past():
    """``urdf_skeleton=True`` (the URDF plant): SpringGeneralizedForce read, the rest skipped."""
    m = load_osim(DATA / REF["BushingForce"]["model"])
    assert m.bushing_forces == () and [e for e, _ in m.skipped] == ["ForceSet/BushingForce 'bushing'"]
    assert len(load_osim(DATA / REF["SpringGeneralizedForce"]["model"]).spring_generalized_forces) == 1
    assert load_osim(DATA / REF["Ligament"]["model"]).ligaments == ()


def _edit(kind: str, old: str, new: str) -> str:
    text = (DATA / REF[kind]["model"]).read_text()
    assert old in text
    return text.replace(old, new, 1)


def test_defaults_and_bad_values():
    text = _edit("SpringGeneralizedForce", "<stiffness>3</stiffness>", "")
    f = parse_osim(text, "x.osim", urdf_skeleton=False).spring_generalized_forces[0]
    assert f.stiffness == 0.0                                        # OpenSim's default
    bad = [("Ligament", "<resting_length>0.94999999999999996</resting_length>", "<resting_length>0</resting_length>",
            r"x.osim: ForceSet/Ligament 'lig'/resting_length: 0.0 is not > 0"),
           ("PathSpring", "<stiffness>800</stiffness>", "",
            r"x.osim: ForceSet/PathSpring 'spring'/stiffness: missing"),
           ("PathSpring", "<dissipation>0.59999999999999998</dissipation>", "<dissipation>-1</dissipation>",
            r"ForceSet/PathSpring 'spring'/dissipation: -1.0 is not >= 0"),
           ("SpringGeneralizedForce", "<coordinate>q2</coordinate>", "<coordinate>nope</coordinate>",
            r"ForceSet/SpringGeneralizedForce 'coordinate_spring'/coordinate: 'nope' is not a coordinate"),
           ("BushingForce", "<socket_frame2>b2_offset</socket_frame2>", "<socket_frame2>nowhere</socket_frame2>",
            r"ForceSet/BushingForce 'bushing': socket_frame2 'nowhere' names neither"),
           ("BushingForce", "<rotational_stiffness>2 3 4</rotational_stiffness>",
            "<rotational_stiffness>2 3</rotational_stiffness>", r"ForceSet/BushingForce 'bushing'/rotational_stiffness"),
           ("ExpressionBushing", "<Fy_expression>", "<Fy_expression>2*theta_w+",
            r"ForceSet/ExpressionBasedBushingForce 'expression_bushing'/Fy_expression: '2\*theta_w\+.*': "
            r"unknown variable 'theta_w'"),
           ("ExpressionBushing", "<Mz_expression>", "<Mz_expression>sinh(1,2)+",
            r"/Mz_expression: 'sinh\(1,2\)\+.*': sinh takes 1 argument"),
           ("PathSpringWrap", "<wrap_object>joint_cylinder</wrap_object>", "<wrap_object>nope</wrap_object>",
            r"ForceSet/PathSpring 'wrapped_spring'/GeometryPath/PathWrapSet/PathWrap 'pathwrap'/wrap_object: 'nope'")]
    for kind, old, new, message in bad:
        with pytest.raises(OsimError, match=message):
            parse_osim(_edit(kind, old, new), "x.osim", urdf_skeleton=False)
    off = _edit("Ligament", "<resting_length>", "<appliesForce>false</appliesForce><resting_length>")
    m = parse_osim(off, "x.osim", urdf_skeleton=False)
    assert m.ligaments == () and [e for e, _ in m.skipped] == ["ForceSet/Ligament 'lig'"]


# ---------------------------------------------------------------- the force laws vs OpenSim
def test_spring_generalized_force_matches_opensim():
    m = _model("SpringGeneralizedForce")
    f = m.spring_generalized_forces[0]
    i = m.coordinate_names.index(f.coordinate)
    scale = max(np.abs(s["generalized_force"]).max() for s in REF["SpringGeneralizedForce"]["samples"])
    for q, v, s in _samples("SpringGeneralizedForce"):
        tau = np.zeros(len(q))
        tau[i] = spring_generalized_force(f, q[i], v[i])
        np.testing.assert_allclose(tau, s["generalized_force"], rtol=0, atol=1e-9 * scale)


def test_coordinate_limit_force_matches_opensim():
    """On q2 of the chain (degrees in the file): free, in a transition and past a limit."""
    m = _model("CoordinateLimitForce")
    f = m.coordinate_limit_forces[0]
    i = m.coordinate_names.index(f.coordinate)
    scale = max(np.abs(s["generalized_force"]).max() for s in REF["CoordinateLimitForce"]["samples"])
    active = []
    for q, v, s in _samples("CoordinateLimitForce"):
        tau = np.zeros(len(q))
        tau[i] = coordinate_limit_force(f, q[i], v[i], rotational=True)
        active.append(tau[i] != 0.0)
        np.testing.assert_allclose(tau, s["generalized_force"], rtol=0, atol=1e-9 * scale)
    assert any(active) and not all(active)


def _frames(rb, q, body):
    if body == "ground":
        return np.eye(4), np.zeros((6, len(q)))
    return frame_placement(rb, q, body), frame_jacobian(rb, q, body)


@pytest.mark.parametrize("kind", ["SpringBall", "LimitBall"])
def test_a_force_on_a_ball_joint_acts_on_opensims_speed(kind):
    """SpringGeneralizedForce / CoordinateLimitForce on a BallJoint's second angle: OpenSim's
    force is on u_2 (the angular velocity's component), damped with u_2; the plant's
    τ_q = Wᵀ e₂ f is OpenSim's τ_u = Nᵀ τ_q (q̇ = N u) and its q̈ is OpenSim's u̇ through
    q̈ = N u̇ + Ṅ u."""
    from muscle_model.osim_paths import speed_matrix

    model, general = plant_model(DATA / REF[kind]["model"])
    assert general and model.joints[0].type == "BallJoint"
    plant = skeleton_plant(model, 0.0, 0.0, False, False, None, 0.001, general)
    forces = plant.rigid_body.passive.model_forces
    assert not plant.rigid_body.passive.limit_forces          # not on q̇
    scale = max(np.abs(s["generalized_force"]).max() for s in REF[kind]["samples"])
    assert scale > 1.0
    h = 1e-6
    for q, u, s in _samples(kind):
        n = speed_matrix(model, q[None])[0]
        qdot = n @ u
        np.testing.assert_allclose(n.T @ forces(q, qdot), s["generalized_force"], rtol=0, atol=1e-9 * scale)
        # q̈ = N u̇ + Ṅ u, Ṅ by a central difference along q̇ (truncation ~h², rounding ~1e-16/h
        # = 1e-10 per unit |u|; the plant's q̈ is OpenSim's to round-off otherwise)
        n_dot = (speed_matrix(model, (q + h * qdot)[None])[0] - speed_matrix(model, (q - h * qdot)[None])[0]) / (2 * h)
        np.testing.assert_allclose(plant.acceleration(q, qdot, np.zeros(3)), n @ s["udot"] + n_dot @ u,
                                   rtol=0, atol=1e-8)


@pytest.mark.parametrize("kind", ["BushingForce", "BushingBodies", "ExpressionBushing"])
def test_bushing_force_matches_opensim(kind):
    """Frame1 on ground (BushingForce) and on a moving body (BushingBodies, b1 to b3); an
    ExpressionBasedBushingForce b1 to b3 (ExpressionBushing: its stiffness force, −f_k, is
    OpenSim's ``calcStiffnessForce``)."""
    m = _model(kind)
    f = m.bushing_forces[0]
    assert f.body_1 == REF[kind]["properties"]["frame1"][0]
    assert (type(f).__name__ == "ExpressionBasedBushingForce") == (kind == "ExpressionBushing")
    rb = general_rigid_body(m)
    scale = max(np.abs(s["generalized_force"]).max() for s in REF[kind]["samples"])
    for q, v, s in _samples(kind):
        (x1, j1), (x2, j2) = _frames(rb, q, f.body_1), _frames(rb, q, f.body_2)
        tau, dq, dqdot = bushing_generalized_force(f, x1, x2, j1, j2, v)
        np.testing.assert_allclose(dq, s["deflection"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(bushing_deflection(f, x1, x2), dq, rtol=0, atol=1e-15)
        np.testing.assert_allclose(dqdot, s["deflection_rate"], rtol=0, atol=1e-11)
        np.testing.assert_allclose(tau, s["generalized_force"], rtol=0, atol=1e-9 * scale)
        if "stiffness_force" in s:
            ref = np.array(s["stiffness_force"])
            np.testing.assert_allclose(-f.stiffness_force(np.array(s["deflection"])), ref,
                                       rtol=0, atol=1e-12 * np.abs(ref).max())


def test_point_to_point_spring_matches_opensim():
    m = _model("PointToPointSpring")
    f = m.point_to_point_springs[0]
    p = REF["PointToPointSpring"]["properties"]
    assert (f.body1, f.body2, f.stiffness, f.rest_length) == (p["point1"][0], p["point2"][0], p["stiffness"],
                                                              p["rest_length"])
    np.testing.assert_array_equal(np.r_[f.point1, f.point2], np.r_[p["point1"][1], p["point2"][1]])
    rb = general_rigid_body(m)
    scale = max(np.abs(s["generalized_force"]).max() for s in REF["PointToPointSpring"]["samples"])
    stretched = []
    for q, v, s in _samples("PointToPointSpring"):
        (x1, j1), (x2, j2) = _frames(rb, q, f.body1), _frames(rb, q, f.body2)
        tau, d = point_to_point_spring_generalized_force(f, x1, x2, j1, j2)
        stretched.append(d > f.rest_length)
        np.testing.assert_allclose(tau, s["generalized_force"], rtol=0, atol=1e-9 * scale)
    assert any(stretched) and not all(stretched)             # it pulls and it pushes


def test_lepton_expressions_evaluate_as_opensims():
    """Every operator and function of arm_dynamics.lepton against OpenSim 4.6's Lepton (an
    ExpressionBasedBushingForce's calcStiffnessForce = −f_k at its deflection), and what OpenSim's
    parser refuses is refused."""
    import re

    from arm_dynamics.lepton import FUNCTIONS, LeptonError, parse
    from arm_dynamics.osim import BUSHING_VARIABLES

    for group in LEPTON:
        exprs = [parse(e, BUSHING_VARIABLES) for e in group["expressions"]]
        for s in group["samples"]:
            values = dict(zip(BUSHING_VARIABLES, s["deflection"]))
            got = -np.array([float(e(values)) for e in exprs])
            np.testing.assert_allclose(got, s["stiffness_force"], rtol=1e-13, atol=1e-15)
    text = " ".join(e for g in LEPTON for e in g["expressions"])
    assert {f for f in FUNCTIONS if re.search(rf"(?<![a-z]){f}\(", text)} == set(FUNCTIONS)
    assert "-theta_y^2" in text and "2^3^0.5" in text          # unary minus below ^, ^ right-assoc
    for bad, why in [("+delta_z", "not a Lepton expression"), ("floor(theta_x)", "unknown function 'floor'"),
                     ("sin(1,2)", "sin takes 1 argument"), ("theta_x**2", "'\\*\\*' is not Lepton"),
                     ("sqrt(theta_x", "not a Lepton expression"), ("x", "unknown variable 'x'"),
                     ("theta_x.real", "not a Lepton expression"), ("'a'", "is not a number"), ("", "empty")]:
        with pytest.raises(LeptonError, match=why):
            parse(bad, BUSHING_VARIABLES)


def test_a_bushing_socket_may_name_a_body():
    """socket_frame2 naming the body b3 itself: the body frame (as the zero offset frame)."""
    m = _model("BushingBodies")
    edited = parse_osim(_edit("BushingBodies", "<socket_frame2>b3_offset</socket_frame2>",
                              "<socket_frame2>/bodyset/b3</socket_frame2>"), "x.osim", urdf_skeleton=False)
    a, b = m.bushing_forces[0], edited.bushing_forces[0]
    assert b.body_2 == "b3" and not b.translation_2.any() and not b.orientation_2.any()
    np.testing.assert_array_equal(a.frame_in_body(2), b.frame_in_body(2))


def test_xyz_angles_invert_the_body_fixed_rotation():
    angles = np.random.default_rng(3).uniform(-1.4, 1.4, (50, 3))
    r = np.array([rotation_xyz_body_fixed(a) for a in angles])
    np.testing.assert_allclose(xyz_body_fixed_angles(r), angles, rtol=0, atol=1e-13)


@pytest.mark.parametrize("kind", PATH_KINDS)
def test_path_forces_match_opensim(kind):
    m = _model(kind)
    f = (m.ligaments + m.path_springs)[0]
    paths = _paths(m, f)
    rows = REF[kind]["samples"]
    q, v = np.array([s["q"] for s in rows]), np.array([s["qdot"] for s in rows])
    lengths = paths.lengths(q)[:, 0]
    arms = paths.force_moment_arms(q)[:, 0]                        # (n, n_coords)
    np.testing.assert_allclose(lengths, [s["length"] for s in rows], rtol=0, atol=1e-12)
    speed = -(arms * v).sum(axis=1)
    if kind.startswith("Ligament"):
        tension = ligament_tension(f, lengths)
    else:
        np.testing.assert_allclose(speed, [s["lengthening_speed"] for s in rows], rtol=0, atol=1e-9)
        tension = path_spring_tension(f, lengths, speed)
    ref_t = np.array([s["tension"] for s in rows])
    np.testing.assert_allclose(tension, ref_t, rtol=1e-9, atol=1e-9)
    tau, ref = path_generalized_forces(tension, arms), np.array([s["generalized_force"] for s in rows])
    scale = np.abs(ref).max()
    assert np.all(np.abs(tau - ref) <= ref_t[:, None] * MOMENT_ARM_ERROR + 1e-9 * scale)
    if kind == "LigamentCurve":
        assert (ref_t == 0).any() and (ref_t > 0).any()              # slack and taut states both


def test_path_spring_over_a_cylinder_tension_law():
    """The PathSpring over a WrapCylinder: OpenSim's tension from its own l and l̇."""
    f = _model("PathSpringWrap").path_springs[0]
    rows = REF["PathSpringWrap"]["samples"]
    t = path_spring_tension(f, np.array([s["length"] for s in rows]), np.array([s["lengthening_speed"] for s in rows]))
    np.testing.assert_allclose(t, [s["tension"] for s in rows], rtol=1e-12, atol=1e-12)


def test_path_spring_over_a_cylinder_length_matches_opensim(monkeypatch):
    """The single-WrapCylinder path: OpenSim's lengths to rounding (1e-9 m). The insertion lies
    in the cylinder's z = 0 plane (to rounding): for WrapMath::NormalizeOrZero that axis point
    is no direction, and OpenSim keeps the tangent point unslid; taken as a direction, the
    slid points make the path up to 5 mm shorter."""
    m = _model("PathSpringWrap")
    rows = REF["PathSpringWrap"]["samples"]
    q, ref = np.array([s["q"] for s in rows]), np.array([s["length"] for s in rows])
    lengths = _paths(m, m.path_springs[0]).lengths(q)[:, 0]
    np.testing.assert_allclose(lengths, ref, rtol=0, atol=1e-9)
    import muscle_model.path_cylinder as pc
    monkeypatch.setattr(pc, "NORMALIZE_EPS", 0.0)
    slid = _paths(m, m.path_springs[0]).lengths(q)[:, 0]
    assert np.abs(slid - ref).max() > 2e-3


# ---------------------------------------------------------------- in the plant
@pytest.mark.parametrize("kind", PATH_KINDS + ("SpringGeneralizedForce", "BushingForce", "BushingBodies",
                                                "ExpressionBushing", "PointToPointSpring", "CoordinateLimitForce"))
def test_the_plant_applies_the_force_as_opensim(kind):
    """q̈ of the plant built from the .osim (ligaments and dampers off) = OpenSim's u̇ with the
    force (gravity on); and the force's part of it is M⁻¹ τ_OpenSim."""
    model, general = plant_model(DATA / REF[kind]["model"])
    # the forces on bodies: the general path; the coordinate forces keep the URDF one
    assert general == (kind not in ("SpringGeneralizedForce", "CoordinateLimitForce"))
    plant = skeleton_plant(model, 0.0, 0.0, False, False, None, 0.001, general)
    passive = plant.rigid_body.passive
    assert (passive.model_forces is not None) == (kind != "CoordinateLimitForce")
    assert len(passive.limit_forces) == (kind == "CoordinateLimitForce")
    bare = replace(model, ligaments=(), path_springs=(), spring_generalized_forces=(), bushing_forces=(),
                   point_to_point_springs=(), coordinate_limit_forces=())
    without = skeleton_plant(bare, 0.0, 0.0, False, False, None, 0.001, general)
    assert without.rigid_body.passive.model_forces is None and not without.rigid_body.passive.limit_forces
    rows = REF[kind]["samples"]
    scale = max(np.abs(s["udot"]).max() for s in rows)
    for q, v, s in _samples(kind):
        zero = np.zeros(len(q))
        qdd = plant.acceleration(q, v, zero)
        m_inv = np.linalg.inv(mass_matrix(plant.rigid_body, q))
        path_bound = np.abs(m_inv).sum(axis=1) * s.get("tension", 0.0) * MOMENT_ARM_ERROR
        np.testing.assert_array_less(np.abs(qdd - s["udot"]), 1e-8 * scale + path_bound)
        delta = qdd - without.acceleration(q, v, zero)
        np.testing.assert_array_less(np.abs(delta - m_inv @ s["generalized_force"]),
                                     1e-8 * scale + path_bound)


def test_a_locked_coordinate_holds_its_default_under_a_path_force():
    """A plant with q3 locked (at its default 0): the ligament's τ on q1, q2 is the full
    model's at q3 = 0, and the plant takes it (its joints are q1, q2)."""
    from arm_dynamics.model_forces import ModelForces

    model = _model("Ligament")
    assert model.coordinates[2].default_value == 0.0
    full = ModelForces(model, model.coordinate_names)
    two = ModelForces(model, ("q1", "q2"))
    plant = skeleton_plant(model, 0.0, 0.0, False, False, None, 0.001, True, locked=("q3",))
    assert plant.joint_names == ("q1", "q2")
    for q, v, _ in _samples("Ligament"):
        expected = full(np.r_[q[:2], 0.0], np.r_[v[:2], 0.0])[:2]
        np.testing.assert_array_equal(two(q[:2], v[:2]), expected)
        np.testing.assert_array_equal(plant.rigid_body.passive.model_forces(q[:2], v[:2]), expected)
        assert np.abs(expected).max() > 0


def test_the_plant_refuses_a_force_it_would_not_apply(tmp_path):
    """A SpringGeneralizedForce renamed HuntCrossleyForce: the general reader refuses it, and the
    plant does not fall back on the URDF reader, which would read it past."""
    from arm_dynamics.osim import UnsupportedForce

    path = tmp_path / "contact.osim"
    path.write_text((DATA / REF["SpringGeneralizedForce"]["model"]).read_text()
                    .replace("SpringGeneralizedForce", "HuntCrossleyForce"))
    assert [e for e, _ in load_osim(path).skipped] == ["ForceSet/HuntCrossleyForce 'coordinate_spring'"]
    with pytest.raises(UnsupportedForce, match=r"contact\.osim: ForceSet/HuntCrossleyForce 'coordinate_spring': "):
        plant_model(path)


def test_a_body_without_these_forces_keeps_its_arithmetic():
    """arm26 (no passive forces): no model_forces term, on either path (bit-identical plant)."""
    path = Path(__file__).resolve().parents[4] / "models/opensim-arm26/arm26.osim"
    for general in (False, True):
        m = load_osim(path, urdf_skeleton=not general)
        assert skeleton_plant(m, 20.0, 0.01, True, True, None, 0.001, general).rigid_body.passive.model_forces is None


#: simulated to (s): the path models cost ~5 ms per acceleration, so 0.1 s of them
SIM_UNTIL = {"SpringGeneralizedForce": 0.2, "BushingForce": 0.2, "BushingBodies": 0.2, "Ligament": 0.1,
             "PathSpring": 0.1, "PointToPointSpring": 0.2, "CoordinateLimitForce": 0.2,
             "ExpressionBushing": 0.2}


@pytest.mark.parametrize("kind", sorted(SIM_UNTIL))
def test_a_forward_simulation_follows_opensim(kind):
    sim = REF[kind]["simulation"]
    model, general = plant_model(DATA / REF[kind]["model"])
    plant = skeleton_plant(model, 0.0, 0.0, False, False, None, 0.001, general)
    q, v = np.array(sim["q0"]), np.array(sim["qdot0"])
    steps = 0
    for k, t in enumerate(sim["times"]):
        if t > SIM_UNTIL[kind] + 1e-12:
            break
        while steps < round(t / 0.001):
            q, v = plant.step(q, v, np.zeros(len(q)), 0.001)
            steps += 1
        np.testing.assert_allclose(q, sim["q"][k], rtol=0, atol=1e-7)
        np.testing.assert_allclose(v, sim["qdot"][k], rtol=0, atol=1e-6)
    assert steps >= 100


@pytest.mark.parametrize("kind", ["SpringBall", "LimitBall"])
def test_a_forward_simulation_on_a_ball_joint_follows_opensim(kind):
    """As above on the BallJoint, whose OpenSim speeds are u = W q̇ (q̇₀ = N u₀; u compared)."""
    from muscle_model.osim_paths import speed_matrix

    sim = REF[kind]["simulation"]
    model, general = plant_model(DATA / REF[kind]["model"])
    plant = skeleton_plant(model, 0.0, 0.0, False, False, None, 0.001, general)
    q = np.array(sim["q0"])
    v = speed_matrix(model, q[None])[0] @ np.array(sim["qdot0"])
    steps = 0
    for k, t in enumerate(sim["times"]):
        while steps < round(t / 0.001):
            q, v = plant.step(q, v, np.zeros(len(q)), 0.001)
            steps += 1
        np.testing.assert_allclose(q, sim["q"][k], rtol=0, atol=1e-7)
        np.testing.assert_allclose(np.linalg.solve(speed_matrix(model, q[None])[0], v), sim["qdot"][k],
                                   rtol=0, atol=1e-6)
    assert steps == 200
