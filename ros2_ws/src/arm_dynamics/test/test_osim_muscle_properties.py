"""Muscles read with their own .osim properties (OpenSim 4.6 defaults where absent), the
ForceSet's CoordinateActuators and CoordinateLimitForces, and the limit force's generalized
force against OpenSim 4.6 (``data/opensim_coordinate_limit_force_reference.json``, written by
``tools/opensim/curve_properties_reference.py``).

Limit-force tolerance: 1e-9 relative to the largest |τ| of the samples plus 1e-12 absolute;
both sides evaluate the same closed form (Simbody's step polynomial) in double precision, so
they agree to rounding (measured ≤ 1e-14 relative)."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics.osim import (CURVE_PROPERTY_DEFAULTS, MUSCLE_PROPERTY_DEFAULTS, OsimError,
                               parse_osim)
from arm_dynamics.osim_forces import coordinate_limit_force, coordinate_limit_force_potential

REF = json.loads((Path(__file__).parent / "data"
                  / "opensim_coordinate_limit_force_reference.json").read_text())

PATH = """<GeometryPath><PathPointSet><objects>
  <PathPoint name="a"><socket_parent_frame>/ground</socket_parent_frame><location>0 0 0</location></PathPoint>
  <PathPoint name="b"><socket_parent_frame>/bodyset/b</socket_parent_frame><location>0 0.1 0</location></PathPoint>
</objects></PathPointSet></GeometryPath>"""
MTU = """<max_isometric_force>100</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>
<tendon_slack_length>0.2</tendon_slack_length><pennation_angle_at_optimal>0.1</pennation_angle_at_optimal>"""


def model(forces: str) -> str:
    return f"""<OpenSimDocument Version="40000"><Model name="t">
<Ground name="ground"/>
<BodySet><objects><Body name="b"><mass>1</mass><mass_center>0 0 0</mass_center><inertia>1 1 1 0 0 0</inertia></Body></objects></BodySet>
<JointSet><objects><PinJoint name="j"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame>
<coordinates><Coordinate name="q"><range>-1 1</range></Coordinate></coordinates></PinJoint></objects></JointSet>
<ForceSet><objects>{forces}</objects></ForceSet></Model></OpenSimDocument>"""


def one(tag: str, body: str = ""):
    return parse_osim(model(f'<{tag} name="m">{PATH}{MTU}{body}</{tag}>'), "t.osim").muscles[0]


@pytest.mark.parametrize("cls", sorted(MUSCLE_PROPERTY_DEFAULTS))
def test_a_muscle_without_properties_has_its_classs_opensim_defaults(cls):
    p = one(cls).properties
    assert p.class_name == cls and p.non_default() == {}
    for k, v in MUSCLE_PROPERTY_DEFAULTS[cls].items():
        assert getattr(p, k) == v
    assert p.curve_properties() == CURVE_PROPERTY_DEFAULTS[cls]


def test_thelen_properties_are_read():
    values = {"max_contraction_velocity": 8.0, "activation_time_constant": 0.02,
              "deactivation_time_constant": 0.07, "minimum_activation": 0.03,
              "default_activation": 0.2, "FmaxTendonStrain": 0.033, "FmaxMuscleStrain": 0.5,
              "KshapeActive": 0.5, "KshapePassive": 4.0, "Af": 0.3, "Flen": 1.8,
              "fv_linear_extrap_threshold": 0.9}
    xml = "".join(f"<{k}>{v}</{k}>" for k, v in values.items())
    p = one("Thelen2003Muscle", xml + "<ignore_tendon_compliance>true</ignore_tendon_compliance>"
            "<ignore_activation_dynamics>1</ignore_activation_dynamics>").properties
    assert p.non_default() == {**values, "ignore_tendon_compliance": True,
                               "ignore_activation_dynamics": True}
    assert p.curve_set == "thelen2003"


def test_millard_properties_and_curve_objects_are_read():
    xml = """<max_contraction_velocity>12</max_contraction_velocity><fiber_damping>0</fiber_damping>
    <activation_time_constant>0.012</activation_time_constant><deactivation_time_constant>0.05</deactivation_time_constant>
    <minimum_activation>0.02</minimum_activation><default_activation>0.1</default_activation>
    <ActiveForceLengthCurve name="x"><min_norm_active_fiber_length>0.5</min_norm_active_fiber_length>
      <transition_norm_fiber_length>0.76</transition_norm_fiber_length><max_norm_active_fiber_length>1.7</max_norm_active_fiber_length>
      <shallow_ascending_slope>0.7</shallow_ascending_slope><minimum_value>0</minimum_value></ActiveForceLengthCurve>
    <ForceVelocityCurve name="y"><concentric_slope_at_vmax>0.05</concentric_slope_at_vmax>
      <concentric_slope_near_vmax>0.3</concentric_slope_near_vmax><isometric_slope>4</isometric_slope>
      <eccentric_slope_at_vmax>0.08</eccentric_slope_at_vmax><eccentric_slope_near_vmax>0.2</eccentric_slope_near_vmax>
      <max_eccentric_velocity_force_multiplier>1.5</max_eccentric_velocity_force_multiplier></ForceVelocityCurve>
    <FiberForceLengthCurve name="z"><strain_at_zero_force>0.05</strain_at_zero_force><strain_at_one_norm_force>0.6</strain_at_one_norm_force>
      <stiffness_at_low_force>0.3</stiffness_at_low_force><stiffness_at_one_norm_force>3.5</stiffness_at_one_norm_force><curviness>0.6</curviness></FiberForceLengthCurve>
    <TendonForceLengthCurve name="w"><strain_at_one_norm_force>0.04</strain_at_one_norm_force>
      <stiffness_at_one_norm_force>40</stiffness_at_one_norm_force><norm_force_at_toe_end>0.6</norm_force_at_toe_end><curviness>0.7</curviness></TendonForceLengthCurve>"""
    for cls in ("Millard2012EquilibriumMuscle", "Millard2012AccelerationMuscle"):
        body = xml
        if cls == "Millard2012AccelerationMuscle":      # its activation is on a sub-object
            body = xml.replace("<activation_time_constant>0.012</activation_time_constant>"
                               "<deactivation_time_constant>0.05</deactivation_time_constant>",
                               "").replace("<minimum_activation>0.02</minimum_activation>", "")
            body += ("<MuscleFirstOrderActivationDynamicModel><activation_time_constant>0.012"
                     "</activation_time_constant><deactivation_time_constant>0.05"
                     "</deactivation_time_constant><minimum_activation>0.02</minimum_activation>"
                     "</MuscleFirstOrderActivationDynamicModel>")
        p = one(cls, body).properties
        c = p.curve_properties()
        assert (p.max_contraction_velocity, p.fiber_damping, p.activation_time_constant,
                p.deactivation_time_constant, p.minimum_activation, p.default_activation) == \
            (12.0, 0.0, 0.012, 0.05, 0.02, 0.1)
        assert c["ActiveForceLengthCurve/min_norm_active_fiber_length"] == 0.5
        assert c["ActiveForceLengthCurve/minimum_value"] == 0.0
        assert c["ForceVelocityCurve/isometric_slope"] == 4.0
        assert c["ForceVelocityCurve/max_eccentric_velocity_force_multiplier"] == 1.5
        assert c["ForceVelocityCurve/concentric_curviness"] == 0.6          # absent: default
        assert c["FiberForceLengthCurve/stiffness_at_low_force"] == 0.3
        assert c["TendonForceLengthCurve/norm_force_at_toe_end"] == 0.6
        assert c["TendonForceLengthCurve/curviness"] == 0.7
        assert len(p.non_default()) == 6 + 20       # 6 dynamics, 20 curve properties


def test_degroote_properties_select_its_curve_set():
    p = one("DeGrooteFregly2016Muscle", """<active_force_width_scale>1.5</active_force_width_scale>
        <fiber_damping>0.01</fiber_damping><passive_fiber_strain_at_one_norm_force>0.5</passive_fiber_strain_at_one_norm_force>
        <tendon_strain_at_one_norm_force>0.06</tendon_strain_at_one_norm_force>
        <tendon_compliance_dynamics_mode>implicit</tendon_compliance_dynamics_mode>
        <activation_time_constant>0.01</activation_time_constant><deactivation_time_constant>0.04</deactivation_time_constant>""").properties
    assert p.curve_set == "degroote2016"
    assert p.non_default() == {"activation_time_constant": 0.01, "deactivation_time_constant": 0.04,
                               "fiber_damping": 0.01, "active_force_width_scale": 1.5,
                               "passive_fiber_strain_at_one_norm_force": 0.5,
                               "tendon_strain_at_one_norm_force": 0.06,
                               "tendon_compliance_dynamics_mode": "implicit"}


def test_schutte_is_mapped_to_millard_with_its_velocity_and_damping():
    p = one("Schutte1993Muscle_Deprecated", "<max_contraction_velocity>0.3</max_contraction_velocity>"
            "<damping>0.05</damping><activation1>7</activation1>").properties
    assert p.curve_set == "millard2012"
    assert p.non_default() == {"max_contraction_velocity": 0.3, "fiber_damping": 0.05}


@pytest.mark.parametrize("body,match", [
    ("<max_contraction_velocity>0</max_contraction_velocity>", r"max_contraction_velocity: 0.0 is not > 0"),
    ("<activation_time_constant>-1</activation_time_constant>", r"activation_time_constant: -1.0 is not > 0"),
    ("<minimum_activation>1</minimum_activation>", r"minimum_activation: 1.0 is not in \[0, 1\)"),
    ("<ignore_tendon_compliance>yes</ignore_tendon_compliance>", r"ignore_tendon_compliance: expected true or false"),
    ("<fiber_damping>nan</fiber_damping>", r"fiber_damping: 'nan' is not finite"),
    ("<FiberForceLengthCurve><curviness>0.6</curviness></FiberForceLengthCurve>",
     r"FiberForceLengthCurve: curviness given without stiffness_at_low_force, stiffness_at_one_norm_force"),
])
def test_bad_properties_are_refused_naming_the_element(body, match):
    with pytest.raises(OsimError, match=r"^t\.osim: Millard2012EquilibriumMuscle 'm'/.*" + match):
        one("Millard2012EquilibriumMuscle", body)


def test_coordinate_actuators_and_limit_forces_are_read_other_forces_skipped():
    m = parse_osim(model("""
      <CoordinateActuator name="res"><coordinate>q</coordinate><optimal_force>20</optimal_force>
        <min_control>-Inf</min_control><max_control>5</max_control></CoordinateActuator>
      <CoordinateActuator name="plain"><coordinate>q</coordinate></CoordinateActuator>
      <CoordinateLimitForce name="lim"><coordinate>q</coordinate><upper_stiffness>2</upper_stiffness>
        <upper_limit>60</upper_limit><lower_stiffness>5</lower_stiffness><lower_limit>-30</lower_limit>
        <damping>0.05</damping><transition>4</transition></CoordinateLimitForce>
      <CoordinateLimitForce name="dflt"><coordinate>q</coordinate></CoordinateLimitForce>
      <PointActuator name="push"/>"""), "t.osim")
    a, b = m.coordinate_actuators
    assert (a.name, a.coordinate, a.optimal_force, a.min_control, a.max_control) == \
        ("res", "q", 20.0, -math.inf, 5.0)
    assert (b.optimal_force, b.min_control, b.max_control) == (1.0, -math.inf, math.inf)
    lim, dflt = m.coordinate_limit_forces
    assert (lim.upper_stiffness, lim.upper_limit, lim.lower_stiffness, lim.lower_limit,
            lim.damping, lim.transition) == (2.0, 60.0, 5.0, -30.0, 0.05, 4.0)
    assert (dflt.upper_stiffness, dflt.upper_limit, dflt.lower_stiffness, dflt.lower_limit,
            dflt.damping, dflt.transition) == (1.0, 0.0, 1.0, 0.0, 0.001, 0.1)   # OpenSim 4.6
    assert [s[0] for s in m.skipped if s[0].startswith("ForceSet")] == \
        ["ForceSet/PointActuator 'push'"]


@pytest.mark.parametrize("xml,match", [
    ("<CoordinateActuator name='r'><coordinate>nope</coordinate></CoordinateActuator>",
     r"ForceSet/CoordinateActuator 'r'/coordinate: 'nope' is not a coordinate"),
    ("<CoordinateLimitForce name='l'><coordinate>q</coordinate><transition>0</transition></CoordinateLimitForce>",
     r"ForceSet/CoordinateLimitForce 'l'/transition: 0.0 is not > 0"),
    ("<CoordinateLimitForce name='l'><coordinate>q</coordinate><upper_limit>-5</upper_limit></CoordinateLimitForce>",
     r"ForceSet/CoordinateLimitForce 'l': lower_limit 0.0 > upper_limit -5.0"),
])
def test_bad_forces_are_refused_naming_the_element(xml, match):
    with pytest.raises(OsimError, match=r"^t\.osim: " + match):
        parse_osim(model(xml), "t.osim")


def test_the_tsm_reserves_are_read():
    from arm_dynamics.skeleton import find_model_file
    from arm_dynamics.osim import load_osim
    m = load_osim(find_model_file("tsm-shoulder/TSM_subject_noWeight.osim"), urdf_skeleton=False)
    assert len(m.coordinate_actuators) == 17
    assert {a.coordinate for a in m.coordinate_actuators} <= set(m.coordinate_names)
    assert not [s for s in m.skipped if s[0].startswith("ForceSet")]
    rigid = [mu.name for mu in m.muscles if mu.properties.ignore_tendon_compliance]
    assert "TrapeziusScapula_M" in rigid and "TRIlong" not in rigid
    assert all(mu.properties.non_default().get("ActiveForceLengthCurve/minimum_value") == 0.0
               for mu in m.muscles)


@pytest.mark.parametrize("kind", sorted(REF["coordinate_limit_force"]))
def test_coordinate_limit_force_matches_opensim(kind):
    ref = REF["coordinate_limit_force"][kind]
    m = parse_osim(model(f"<CoordinateLimitForce name='l'><coordinate>q</coordinate>"
                         + "".join(f"<{k}>{v}</{k}>" for k, v in ref["properties"].items())
                         + "</CoordinateLimitForce>"), "t.osim")
    f = m.coordinate_limit_forces[0]
    q = np.array([s["q"] for s in ref["samples"]])
    qd = np.array([s["qdot"] for s in ref["samples"]])
    tau = np.array([s["force"] for s in ref["samples"]])
    energy = np.array([s["potential"] for s in ref["samples"]])
    rot = kind == "rotational"
    got = coordinate_limit_force(f, q, qd, rotational=rot)
    assert np.max(np.abs(got - tau)) <= 1e-9 * np.max(np.abs(tau)) + 1e-12
    got_e = coordinate_limit_force_potential(f, q, rotational=rot)
    assert np.max(np.abs(got_e - energy)) <= 1e-9 * np.max(np.abs(energy)) + 1e-12
    assert np.any(tau == 0.0) and np.any(tau > 0) and np.any(tau < 0)   # inside, both limits
