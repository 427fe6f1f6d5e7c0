"""CoordinateCouplerConstraints in arm_dynamics.osim (``urdf_skeleton=False``) against OpenSim 4.6.

Reference: ``data/couplers.osim`` and ``data/couplers_reference.json``, made by
``tools/opensim/coupler_reference.py``: a chain whose coordinates b (SimmSpline of a, poses
beyond the knots too), c (LinearFunction of b, scale_factor 0.8: a chain of two couplers) and
the translation s (PolynomialFunction of a) are coupled, m coupled to both a and e
(MultivariatePolynomialFunction), and a disabled coupler (d free); OpenSim's
``Model.assemble`` at 8 held-out poses of the free coordinates a, e, d, with the model's
assembly_accuracy (1e-9) and again with 1e-13. Tolerances and what was measured:

* dependent values from the free values OpenSim's assembly returned: 1e-12 (measured 1.1e-14;
  with assembly_accuracy 1e-13: 2.2e-16); from the free values set before the assembly
  (OpenSim's assembly moves them too, within its accuracy): 1e-9 (measured 9.1e-10; 3.2e-13
  at 1e-13, tolerance 1e-12); the default pose (initSystem's assembly): 1e-9 (5.4e-10);
* body frames in ground ``body_transforms(model, coupled_values(...))``: 1e-6 m (measured
  1.1e-14; 4.4e-16 at 1e-13); muscle lengths over path points: 1e-12 m (measured 2.2e-15);
* moment arms about the free coordinates, u·(−∂L/∂q) with ``moment_arm_coupling``, against
  OpenSim's ``computeMomentArm``: 1e-8 m (measured 1.8e-10, the central difference's error).
  Jᵀ·(−∂L/∂q) with ``coupling_jacobian`` differs from OpenSim's by up to 0.029 m here: the
  coupler of two coordinates makes OpenSim move e when it takes the moment arm about a; for d
  (in no enforced coupler) the two agree. The Jacobian against a central difference of
  ``coupled_values``: 1e-8.

Then small models built here: every error the coupler reader, ``coupler_order`` and
``coupled_values`` give, the default reader's unchanged behaviour (constraints only listed),
and coordinates' ``locked`` / ``clamped`` / ``default_value`` / ``range`` as the file states them.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics.osim import (CoordinateCoupler, LinearFunction, OsimError, body_transforms, coupled_values,
                               coupler_order, coupling_jacobian, free_coordinates, load_osim, moment_arm_coupling,
                               parse_osim, require_urdf_skeleton)
from arm_dynamics.osim_functions import MultivariatePolynomialFunction, PolynomialFunction, SimmSpline

DATA = Path(__file__).parent / "data"
H = 1e-6       # central-difference step (rad)


@pytest.fixture(scope="module")
def ref() -> dict:
    return json.loads((DATA / "couplers_reference.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def model():
    return load_osim(DATA / "couplers.osim", urdf_skeleton=False)


def _free(model, values: dict[str, float]) -> dict[str, float]:
    return {k: values[k] for k in free_coordinates(model)}


def _length(model, muscle, q: dict[str, float]) -> float:
    x = body_transforms(model, q)
    pts = [x[p.body][:3, :3] @ p.location + x[p.body][:3, 3] for p in muscle.path_points]
    return float(sum(np.linalg.norm(b - a) for a, b in zip(pts, pts[1:])))


def test_couplers_are_read_as_opensim_states_them(model):
    by_name = {c.name: c for c in model.couplers}
    assert list(by_name) == ["b_of_a", "c_of_b", "s_of_a", "d_of_e", "m_of_ae"] and model.unread_constraints == ()
    b, c, s, d, m = by_name.values()
    assert (b.independent, b.dependent, b.scale_factor, b.enforced) == (("a",), "b", 1.0, True)
    assert isinstance(b.function, SimmSpline) and isinstance(s.function, PolynomialFunction)
    assert c.function == LinearFunction(-1.3, 0.25) and c.scale_factor == 0.8
    assert not d.enforced
    assert m.independent == ("a", "e") and m.function == MultivariatePolynomialFunction(
        [0.05, 0.3, -0.2, 0.6, 0.25, -0.15], 2, 2)
    assert m.function.exponents == ((0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (2, 0))
    assert free_coordinates(model) == ("a", "e", "d")
    assert [k.name for k in coupler_order(model)] == ["b_of_a", "c_of_b", "s_of_a", "m_of_ae"]
    assert model.coordinates[0].default_value == 0.3
    assert {k.name: k.motion_type for k in model.coordinates}["s"] == "translational"


def test_dependent_values_match_opensim_assembly(model, ref):
    assert ref["assembly_accuracy"] == 1e-9
    for key, given_tol in (("poses", 1e-9), ("poses_tight", 1e-12)):
        for pose in ref[key]:
            want = pose["values"]
            got = coupled_values(model, _free(model, want))
            assert set(got) == set(want)
            for k in want:
                assert abs(got[k] - want[k]) <= 1e-12, (key, k, got[k], want[k])
            got_given = coupled_values(model, pose["given"])
            for k in want:
                assert abs(got_given[k] - want[k]) <= given_tol, (key, k, got_given[k], want[k])
            assert got_given["d"] == pose["given"]["d"] != 2.0 * pose["given"]["e"]     # d_of_e is disabled


def test_default_pose_is_the_coupled_defaults(model, ref):
    got = coupled_values(model)
    for k, v in ref["default_pose"].items():
        assert abs(got[k] - v) <= 1e-9, k


def test_body_frames_and_lengths_match_opensim(model, ref):
    for key in ("poses", "poses_tight"):
        for pose in ref[key]:
            q = coupled_values(model, _free(model, pose["values"]))
            x = body_transforms(model, q)
            for body, want in pose["X_GB"].items():
                np.testing.assert_allclose(x[body], np.array(want), rtol=0, atol=1e-6, err_msg=f"{key} {body}")
            for mus in model.muscles:
                assert abs(_length(model, mus, q) - pose["muscles"][mus.name]["length"]) <= 1e-12


def test_jacobian_matches_a_central_difference(model, ref):
    for pose in ref["poses"][:4]:
        free = _free(model, pose["values"])
        jac = coupling_jacobian(model, free)
        assert jac.rows == model.coordinate_names and jac.columns == ("a", "e", "d")
        for j, name in enumerate(jac.columns):
            up, down = dict(free), dict(free)
            up[name] += H
            down[name] -= H
            qu, qd = coupled_values(model, up), coupled_values(model, down)
            fd = np.array([(qu[r] - qd[r]) / (2 * H) for r in jac.rows])
            np.testing.assert_allclose(jac.matrix[:, j], fd, rtol=0, atol=1e-8, err_msg=name)


def test_moment_arms_about_the_free_coordinates_match_compute_moment_arm(model, ref):
    for pose in ref["poses"]:
        free = _free(model, pose["values"])
        q = coupled_values(model, free)
        jac = coupling_jacobian(model, free)
        for mus in model.muscles:
            r = []
            for name in jac.rows:            # every coordinate moved alone: −∂L/∂q_k
                up, down = dict(q), dict(q)
                up[name] += H
                down[name] -= H
                r.append(-(_length(model, mus, up) - _length(model, mus, down)) / (2 * H))
            want = pose["muscles"][mus.name]["moment_arm"]
            r_free = jac.matrix.T @ np.array(r)
            for j, name in enumerate(jac.columns):
                got = moment_arm_coupling(model, name, free) @ np.array(r)
                assert abs(got - want[name]) <= 1e-8, (mus.name, name, got, want[name])
                if name == "d":              # d is in no enforced coupler: OpenSim's is the Jacobian's
                    assert abs(r_free[j] - want[name]) <= 1e-8
            # m_of_ae couples a and e: OpenSim's moment arm about a moves e too (not Jᵀ r)
            if mus.name == "m":
                assert abs(want["e"]) > 1e-4 and r_free[jac.columns.index("e")] == 0.0


# ---------------------------------------------------------------- small models built here

MINI = """<?xml version="1.0"?>
<OpenSimDocument Version="40000"><Model name="mini"><Ground name="ground"/>
 <BodySet><objects>{bodies}</objects></BodySet>
 <JointSet><objects>{joints}</objects></JointSet>
 <ConstraintSet><objects>{constraints}</objects></ConstraintSet>
</Model></OpenSimDocument>"""
BODY = '<Body name="{0}"><mass>1</mass><mass_center>0 0 0</mass_center><inertia>0.1 0.1 0.1 0 0 0</inertia></Body>'
JOINT = """<CustomJoint name="j_{q}"><socket_parent_frame>{parent}</socket_parent_frame>
 <socket_child_frame>/bodyset/{child}</socket_child_frame>
 <coordinates><Coordinate name="{q}"><default_value>{default}</default_value><range>-1 1</range>
  <locked>{locked}</locked></Coordinate></coordinates>
 <SpatialTransform><TransformAxis name="rotation1"><coordinates>{q}</coordinates><axis>0 0 1</axis>
  <LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction></TransformAxis>
 </SpatialTransform></CustomJoint>"""
LIN2 = "<LinearFunction><coefficients>2 0.1</coefficients></LinearFunction>"
MVP = ("<coupled_coordinates_function><MultivariatePolynomialFunction><coefficients>{co}</coefficients>"
       "<dimension>{dim}</dimension><order>{order}</order></MultivariatePolynomialFunction>"
       "</coupled_coordinates_function>")


def coupler_xml(name: str, indep: str, dep: str, function: str = f"<coupled_coordinates_function>{LIN2}"
                "</coupled_coordinates_function>", extra: str = "") -> str:
    return (f'<CoordinateCouplerConstraint name="{name}">{extra}{function}'
            f"<independent_coordinate_names>{indep}</independent_coordinate_names>"
            f"<dependent_coordinate_name>{dep}</dependent_coordinate_name></CoordinateCouplerConstraint>")


def mini(constraints: str, coords=("p", "q", "r"), locked: str = "") -> str:
    bodies = "".join(BODY.format(f"b{i}") for i in range(len(coords)))
    joints = "".join(JOINT.format(q=q, parent="/ground" if i == 0 else f"/bodyset/b{i - 1}", child=f"b{i}",
                                  default=0.1 * i, locked="true" if q in locked else "false")
                     for i, q in enumerate(coords))
    return MINI.format(bodies=bodies, joints=joints, constraints=constraints)


def test_by_default_constraints_are_not_read_and_listed():
    two = coupler_xml("multi", "p q", "r", "<coupled_coordinates_function><MultivariatePolynomialFunction/>"
                                           "</coupled_coordinates_function>")
    text = mini(coupler_xml("q_of_p", "p", "q") + two + '<PointConstraint name="ac"/>')
    m = parse_osim(text, "m.osim")
    assert m.couplers == ()
    assert m.unread_constraints == (("CoordinateCouplerConstraint", "q_of_p"), ("CoordinateCouplerConstraint", "multi"),
                                    ("PointConstraint", "ac"))
    assert coupled_values(m, {"q": 0.5})["q"] == 0.5          # nothing coupled: as before
    require_urdf_skeleton(m)


def test_both_function_forms_scale_factor_and_opensim3_is_disabled():
    v4 = ('<SimmSpline name="coupled_coordinates_function"><x>-1 0 1</x><y>-0.5 0 0.8</y></SimmSpline>')
    text = mini(coupler_xml("q_of_p", "p", "q", v4, "<isEnforced>True</isEnforced>")
                + coupler_xml("r_of_q", "q", "r", extra="<isDisabled>false</isDisabled><scale_factor>-0.5</scale_factor>"))
    m = parse_osim(text, "m.osim", urdf_skeleton=False)
    q = coupled_values(m, {"p": 0.4})
    spline = SimmSpline([-1, 0, 1], [-0.5, 0, 0.8])
    assert q["q"] == float(spline(0.4)) and q["r"] == -0.5 * (2 * q["q"] + 0.1)
    jac = coupling_jacobian(m, {"p": 0.4})
    assert jac.columns == ("p",)
    np.testing.assert_allclose(jac.matrix[:, 0], [1.0, float(spline.derivative(0.4)),
                                                  -0.5 * 2 * float(spline.derivative(0.4))], rtol=1e-15)
    off = parse_osim(mini(coupler_xml("q_of_p", "p", "q", extra="<isDisabled>1</isDisabled>")), "m.osim",
                     urdf_skeleton=False)
    assert not off.couplers[0].enforced and free_coordinates(off) == ("p", "q", "r")
    require_urdf_skeleton(off)                                 # a disabled coupler couples nothing
    with pytest.raises(OsimError, match=r"m\.osim: ConstraintSet/CoordinateCouplerConstraint 'q_of_p': coordinate "
                                        r"'q' is coupled to \['p'\]: the URDF skeleton has no coupled coordinates"):
        require_urdf_skeleton(m)


def test_a_disabled_constraint_of_another_class_is_listed():
    m = parse_osim(mini('<ConstantDistanceConstraint name="ac"><isEnforced>false</isEnforced>'
                        '</ConstantDistanceConstraint>'), "m.osim", urdf_skeleton=False)
    assert m.unread_constraints == (("ConstantDistanceConstraint", "ac"),) and m.couplers == ()


W = r"m\.osim: ConstraintSet/CoordinateCouplerConstraint 'c'"


@pytest.mark.parametrize("constraints, message", [
    (coupler_xml("c", "p q", "r", "<coupled_coordinates_function><MultivariatePolynomialFunction/>"
                                  "</coupled_coordinates_function>"),
     W + r"/coupled_coordinates_function/MultivariatePolynomialFunction: missing <dimension> \(2 independent "
         r"coordinates \['p', 'q'\]\)"),
    (coupler_xml("c", "p q", "r", f"<coupled_coordinates_function>{LIN2}</coupled_coordinates_function>"),
     W + r"/coupled_coordinates_function/LinearFunction: unsupported function LinearFunction for several arguments "
         r"\(supported: MultivariatePolynomialFunction\) \(2 independent coordinates \['p', 'q'\]\)"),
    (coupler_xml("c", "p q", "r", MVP.format(co="1 2 3", dim=3, order=1)),
     W + r"/coupled_coordinates_function/MultivariatePolynomialFunction/coefficients: 3 coefficients: dimension 3 "
         r"and order 1 need 4"),
    (coupler_xml("c", "p q", "r", MVP.format(co="1 2 3", dim=2, order=1.5)),
     W + r"/coupled_coordinates_function/MultivariatePolynomialFunction/order: not an integer: '1\.5'"),
    (coupler_xml("c", "p q", "r", MVP.format(co="1 2 3", dim=0, order=1)),
     W + r"/coupled_coordinates_function/MultivariatePolynomialFunction/dimension: 0 < 1"),
    (coupler_xml("c", "p", "r", MVP.format(co="1 2 3", dim=2, order=1)),
     W + r"/coupled_coordinates_function/MultivariatePolynomialFunction/dimension: 2 arguments for 1 independent "
         r"coordinates \['p'\]"),
    (coupler_xml("c", "", "r"), W + r"/independent_coordinate_names: no independent coordinate"),
    (coupler_xml("c", "p", ""), W + r"/dependent_coordinate_name: no dependent coordinate"),
    (coupler_xml("c", "x", "r"), W + r"/independent_coordinate_names: 'x' is not a coordinate of the model "
                                     r"\(coordinates: \['p', 'q', 'r'\]\)"),
    (coupler_xml("c", "p", "y"), W + r"/dependent_coordinate_name: 'y' is not a coordinate of the model"),
    (coupler_xml("c", "p", "p"), W + r": coordinate 'p' is both dependent and independent"),
    (coupler_xml("c", "p", "q", ""), W + r": missing <coupled_coordinates_function>"),
    (coupler_xml("c", "p", "q", "<coupled_coordinates_function/>"), W + r": missing <coupled_coordinates_function>"),
    (coupler_xml("c", "p", "q", "<coupled_coordinates_function><StepFunction/></coupled_coordinates_function>"),
     W + r"/coupled_coordinates_function/StepFunction: unsupported function StepFunction \(supported: Constant"),
    (coupler_xml("c", "p", "q", "<coupled_coordinates_function><LinearFunction><coefficients>1 2 3</coefficients>"
                                "</LinearFunction></coupled_coordinates_function>"),
     W + r"/coupled_coordinates_function/LinearFunction/coefficients: 3 coefficients"),
    (coupler_xml("c", "p", "q", extra="<scale_factor>two</scale_factor>"),
     W + r"/scale_factor: not numbers: 'two'"),
    (coupler_xml("c", "p", "q", extra="<scale_factor>inf</scale_factor>"), W + r"/scale_factor: not finite: inf"),
    (coupler_xml("c", "p", "q", extra="<isEnforced>yes</isEnforced>"),
     W + r"/isEnforced: expected true or false, got 'yes'"),
    (coupler_xml("c", "p", "q", extra="<isEnforced>true</isEnforced><isDisabled>true</isDisabled>"),
     W + r": isEnforced true and isDisabled true contradict each other"),
    ('<ConstantDistanceConstraint name="ac"/>',
     r"m\.osim: ConstraintSet/ConstantDistanceConstraint 'ac': unsupported constraint type "
     r"ConstantDistanceConstraint \(supported: CoordinateCouplerConstraint, PointConstraint, WeldConstraint; a "
     r"constraint with isEnforced false is listed as unread\)"),
    (coupler_xml("c1", "p", "q") + coupler_xml("c", "r", "q"),
     W + r": coordinate 'q' is already the dependent coordinate of CoordinateCouplerConstraint 'c1': one coupler "
         r"per dependent coordinate"),
    (coupler_xml("c1", "p", "q") + coupler_xml("c2", "q", "r") + coupler_xml("c3", "r", "p"),
     r"m\.osim: ConstraintSet: CoordinateCouplerConstraints \['c1', 'c2', 'c3'\] form a cycle \(p -> q -> r -> p\): "
     r"no coordinate of it is independent"),
])
def test_errors_name_the_element(constraints, message):
    with pytest.raises(OsimError, match=message):
        parse_osim(mini(constraints), "m.osim", urdf_skeleton=False)


def test_a_cycle_behind_a_chain_names_only_the_cycle():
    # s -> p is fed by the cycle p -> q -> r -> p; the message names c1..c3, not c0
    text = mini(coupler_xml("c1", "p", "q") + coupler_xml("c2", "q", "r") + coupler_xml("c3", "r", "p")
                + coupler_xml("c0", "p", "s"), coords=("p", "q", "r", "s"))
    with pytest.raises(OsimError, match=r"CoordinateCouplerConstraints \['c1', 'c2', 'c3'\] form a cycle"):
        parse_osim(text, "m.osim", urdf_skeleton=False)


def test_errors_of_coupled_values(model):
    with pytest.raises(OsimError, match=r"couplers\.osim: no coordinate 'x' \(coordinates: \['a', 'b'"):
        coupled_values(model, {"x": 0.1})
    with pytest.raises(OsimError, match=r"couplers\.osim: ConstraintSet/CoordinateCouplerConstraint 'c_of_b': "
                                        r"coordinate 'c' is dependent: its value comes from the coupling, do not give it"):
        coupled_values(model, {"a": 0.1, "c": 0.2})
    locked = parse_osim(mini(coupler_xml("c", "p", "q"), locked="q"), "m.osim", urdf_skeleton=False)
    for f in (coupled_values, coupling_jacobian):
        with pytest.raises(OsimError, match=W + r": dependent coordinate 'q' is locked: the coupling and the lock "
                                                r"both set it"):
            f(locked, {"p": 0.2})
    # a model changed by hand is checked again: a self-coupling is a cycle of one
    from dataclasses import replace
    selfish = replace(model, couplers=(CoordinateCoupler("loop", ("a",), "a", LinearFunction(1.0, 0.0)),))
    with pytest.raises(OsimError, match=r"CoordinateCouplerConstraints \['loop'\] form a cycle \(a -> a\)"):
        coupled_values(selfish, {})


# ---------------------------------------------------------------- coordinates' own properties

def _coordinate_q(text: str, old: str, new: str) -> str:
    """``text`` with the XML of coordinate q's property ``old`` replaced by ``new``."""
    at = text.index('<Coordinate name="q">')
    end = text.index("</Coordinate>", at)
    assert old in text[at:end], old
    return text[:at] + text[at:end].replace(old, new) + text[end:]


def test_coordinates_as_the_file_states_them():
    text = mini("")
    m = parse_osim(text, "m.osim", urdf_skeleton=False)
    q = {c.name: c for c in m.coordinates}["q"]
    assert (q.default_value, q.range, q.clamped, q.locked, q.free_to_satisfy_constraints) == \
        (0.1, (-1.0, 1.0), False, False, False)
    stated = _coordinate_q(text, "<locked>false</locked>", "<locked>TRUE</locked><clamped> 1 </clamped>"
                           "<is_free_to_satisfy_constraints>true</is_free_to_satisfy_constraints>"
                           "<prescribed>true</prescribed>")       # prescribed without a function: ignored
    q = {c.name: c for c in parse_osim(stated, "m.osim", urdf_skeleton=False).coordinates}["q"]
    assert (q.clamped, q.locked, q.free_to_satisfy_constraints) == (True, True, True)
    # OpenSim writes no <range> when it is the default (-10, 10); the URDF reader keeps refusing it
    no_range = _coordinate_q(text, "<range>-1 1</range>", "")
    assert {c.name: c for c in parse_osim(no_range, "m.osim", urdf_skeleton=False).coordinates}["q"].range == \
        (-10.0, 10.0)
    with pytest.raises(OsimError, match=r"m\.osim: CustomJoint 'j_q'/Coordinate 'q'/range: expected 2 numbers, "
                                        r"got None"):
        parse_osim(no_range, "m.osim")


@pytest.mark.parametrize("old, new, message", [
    ("<locked>false</locked>", "<locked>yes</locked>", r"Coordinate 'q'/locked: expected true or false, got 'yes'"),
    ("<locked>false</locked>", "<locked>2</locked>", r"Coordinate 'q'/locked: expected true or false, got '2'"),
    ("<locked>false</locked>", "<clamped>yes</clamped>", r"Coordinate 'q'/clamped: expected true or false, got 'yes'"),
    ("<range>-1 1</range>", "<range>1 -1</range>", r"Coordinate 'q'/range: expected finite lower <= upper, got '1 -1'"),
    ("<range>-1 1</range>", "<range>-1 nan</range>", r"Coordinate 'q'/range: expected finite lower <= upper"),
    ("<default_value>0.1</default_value>", "<default_value>inf</default_value>",
     r"Coordinate 'q'/default_value: not finite: inf"),
    ("<locked>false</locked>", "<prescribed>true</prescribed><prescribed_function><Constant><value>0</value>"
                               "</Constant></prescribed_function>",
     r"m\.osim: CustomJoint 'j_q'/Coordinate 'q'/prescribed: a coordinate prescribed by a function of time is "
     r"not supported"),
])
def test_coordinate_errors_name_the_element(old, new, message):
    text = _coordinate_q(mini(""), old, new)
    with pytest.raises(OsimError, match=message):
        parse_osim(text, "m.osim", urdf_skeleton=False)


def test_a_locked_coordinate_keeps_its_default_value():
    m = parse_osim(mini(coupler_xml("c", "q", "r"), locked="q"), "m.osim", urdf_skeleton=False)
    assert coupled_values(m, {"q": 0.1})["r"] == 2 * 0.1 + 0.1          # its default_value: accepted
    assert coupled_values(m, {"p": 0.5})["q"] == 0.1
    with pytest.raises(OsimError, match=r"m\.osim: coordinate 'q' is locked at its default_value 0\.1: it cannot "
                                        r"take 0\.3"):
        coupled_values(m, {"q": 0.3})


def test_a_coupler_of_two_coordinates_and_its_moment_arm_coupling():
    # r = 0.5 + 2 q - p (terms 1, q, p): a MultivariatePolynomialFunction of (p, q), order 1
    text = mini(coupler_xml("c", "p q", "r", MVP.format(co="0.5 2 -1", dim=2, order=1)))
    m = parse_osim(text, "m.osim", urdf_skeleton=False)
    assert coupled_values(m, {"p": 0.2, "q": -0.3})["r"] == pytest.approx(0.5 + 2 * -0.3 - 0.2, abs=1e-15)
    jac = coupling_jacobian(m, {"p": 0.2, "q": -0.3})
    np.testing.assert_allclose(jac.matrix, [[1, 0], [0, 1], [-1, 2]], rtol=0, atol=0)
    # OpenSim's coupling for p: the least-squares speeds with u_p = 1 move q as well
    u = moment_arm_coupling(m, "p", {"p": 0.2, "q": -0.3})
    j = jac.matrix
    want = j @ np.linalg.solve(j.T @ j, j[0])
    np.testing.assert_allclose(u, want / want[0], rtol=1e-14)
    assert u[1] != 0.0 and u[2] == pytest.approx(-1 + 2 * u[1], abs=1e-15)
    # one independent coordinate per coupler: OpenSim's coupling is the Jacobian's column
    chain = parse_osim(mini(coupler_xml("c1", "p", "q") + coupler_xml("c2", "q", "r")), "m.osim",
                       urdf_skeleton=False)
    np.testing.assert_allclose(moment_arm_coupling(chain, "p"), coupling_jacobian(chain).matrix[:, 0], rtol=1e-15)
    with pytest.raises(OsimError, match=r"m\.osim: no coordinate 'x'"):
        moment_arm_coupling(chain, "x")
    # about a dependent coordinate too, as OpenSim: the chain moves along with it
    u = moment_arm_coupling(chain, "q")
    np.testing.assert_allclose(u, coupling_jacobian(chain).matrix[:, 0] / 2.0, rtol=1e-15)
    flat = parse_osim(mini(coupler_xml("c", "p", "q", "<coupled_coordinates_function><LinearFunction><coefficients>"
                                                      "0 0.1</coefficients></LinearFunction>"
                                                      "</coupled_coordinates_function>")), "m.osim",
                      urdf_skeleton=False)
    with pytest.raises(OsimError, match=r"m\.osim: coordinate 'q' cannot move under the couplers at this pose "
                                        r"\(its projected speed is 0\)"):
        moment_arm_coupling(flat, "q")


def test_multivariate_polynomial_terms_and_derivatives():
    f = MultivariatePolynomialFunction([0.1, 0.2, -0.3, 0.4, 0.5, -0.6], 2, 2)
    # OpenSim 4.6's calcValue / calcDerivative of this function (probed in the side venv)
    assert f.value(0.3, -0.7) == pytest.approx(-0.226, abs=1e-15)
    assert f.derivative(0, 0.3, -0.7) == pytest.approx(-0.31, abs=1e-15)
    assert f.derivative(1, 0.3, -0.7) == pytest.approx(0.77, abs=1e-15)
    assert f.value(1.1, 0.4) == pytest.approx(0.066, abs=1e-15)
    assert MultivariatePolynomialFunction.combinations(3, 1) == ((0, 0, 0), (0, 0, 1), (0, 1, 0), (1, 0, 0))
    with pytest.raises(ValueError, match=r"2 arguments, dimension is 3"):
        MultivariatePolynomialFunction([1, 2, 3, 4], 3, 1).value(0.1, 0.2)


def _clamp(text: str, name: str, rng: str | None) -> str:
    """couplers.osim with coordinate ``name`` clamped (and its range set to ``rng``)."""
    at = text.index(f'<Coordinate name="{name}">') + len(f'<Coordinate name="{name}">')
    end = text.index("</Coordinate>", at)
    block = text[at:end]
    if rng is not None:
        start = block.index("<range>")
        block = block[:start] + f"<range>{rng}</range>" + block[block.index("</range>") + 8:]
    return text[:at] + "<clamped>true</clamped>" + block + text[end:]


def test_clamped_coordinates_as_opensim_assembles_them(ref):
    """A clamped free coordinate outside its range is held at the range's end (OpenSim's
    relaxed assembly reaches 1.5e-7 here: 1e-6); a clamped dependent coordinate the coupling
    puts outside its range is refused (OpenSim's assembly fails, relaxes the constraints and
    returns a moved a and a b = 0.1 that violates the coupler)."""
    text = (DATA / "couplers.osim").read_text(encoding="utf-8")
    free_case, dep_case = ref["clamped"]
    m = parse_osim(_clamp(text, "a", None), "c.osim", urdf_skeleton=False)
    got = coupled_values(m, free_case["given"])
    assert got["a"] == 1.0 == free_case["values"]["a"]
    for k, v in free_case["values"].items():
        assert abs(got[k] - v) <= 1e-6, k
    assert coupling_jacobian(m, free_case["given"]).matrix.shape == (7, 3)
    m = parse_osim(_clamp(text, "b", "-0.1 0.1"), "c.osim", urdf_skeleton=False)
    assert abs(dep_case["values"]["a"] - dep_case["given"]["a"]) > 0.5          # OpenSim moved a
    for f in (coupled_values, coupling_jacobian):
        with pytest.raises(OsimError, match=r"c\.osim: ConstraintSet/CoordinateCouplerConstraint 'b_of_a': the "
                                            r"coupling gives 0\.68247\d+ to coordinate 'b', clamped to \[-0\.1, 0\.1\]: "
                                            r"OpenSim cannot assemble that pose \(it moves the free coordinates "
                                            r"instead\)"):
            f(m, dep_case["given"])
    assert abs(coupled_values(m, {"a": -0.3})["b"]) < 0.1                         # inside: as before
    # what OpenSim's relaxed assembly returned does not even satisfy the coupler
    b_of_a = next(c for c in m.couplers if c.name == "b_of_a")
    assert abs(b_of_a.value(dep_case["values"]) - dep_case["values"]["b"]) > 0.05
