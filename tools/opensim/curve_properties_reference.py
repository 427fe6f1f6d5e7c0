"""Reference values of OpenSim 4.6's muscle curves with non-default properties, a TSM muscle's
equilibria and CoordinateLimitForce (P ch. 2, P 2.5-2.9).

Run with the OpenSim venv (``make opensim-env``), never at test time:

    .venv-opensim/bin/python tools/opensim/curve_properties_reference.py

writes ``ros2_ws/src/muscle_model/test/data/opensim_curve_properties_reference.json`` and
``ros2_ws/src/arm_dynamics/test/data/opensim_coordinate_limit_force_reference.json`` (numpy
only at test time). What is sampled:

* Millard 2012 curve objects (``ActiveForceLengthCurve``, ``ForceVelocityCurve``,
  ``FiberForceLengthCurve``, ``TendonForceLengthCurve``) built with the properties of each
  set of :data:`MILLARD_SETS` (the TSM's, every property non-default with the optional ones
  fitted, and with the optional ones given): ``calcValue`` and ``calcDerivative(x, 1)`` on
  grids covering both linear extrapolations; the inverse f-v curve the muscle builds
  (end slopes half the near-v_max slopes), and the optional properties OpenSim uses.
* Thelen 2003 curves with non-default properties (:data:`THELEN_PROPERTIES`: arm26's and a
  non-default ``fv_linear_extrap_threshold``), from a one-muscle model as in
  ``mtu_reference.py``: f_L, f_PE at set fibre lengths (tendon slack), f_T and its stiffness,
  and (fv, ṽ) pairs at l_M = l_opt.
* Equilibria of two TSM muscles (their .osim properties, on the one-muscle slider model):
  ``Model.equilibrateMuscles`` (``computeInitialFiberEquilibrium``) at zero velocity for a
  few (l_MT, a): fibre length, pennation angle, tendon force.
* ``CoordinateLimitForce`` (rotational and translational coordinate) at a few (q, q̇):
  ``calcLimitForce`` and ``computePotentialEnergy``.
"""
from __future__ import annotations

import json
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import opensim as osim

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from mtu_reference import OneMuscle  # noqa: E402

OUT = ROOT / "ros2_ws/src/muscle_model/test/data/opensim_curve_properties_reference.json"
OUT_FORCES = ROOT / "ros2_ws/src/arm_dynamics/test/data/opensim_coordinate_limit_force_reference.json"
TSM = ROOT / "models/tsm-shoulder/TSM_subject_noWeight.osim"
H = 1e-6

#: property sets of the Millard curves ("Curve/property" → value; absent: OpenSim's default)
MILLARD_SETS = {
    "tsm": {"ActiveForceLengthCurve/minimum_value": 0.0,
            "ForceVelocityCurve/concentric_slope_at_vmax": 0.0,
            "ForceVelocityCurve/concentric_slope_near_vmax": 0.25,
            "ForceVelocityCurve/isometric_slope": 5.0,
            "ForceVelocityCurve/eccentric_slope_at_vmax": 0.0,
            "ForceVelocityCurve/eccentric_slope_near_vmax": 0.15,
            "ForceVelocityCurve/max_eccentric_velocity_force_multiplier": 1.4},
    "non_default_fitted": {
        "ActiveForceLengthCurve/min_norm_active_fiber_length": 0.5,
        "ActiveForceLengthCurve/transition_norm_fiber_length": 0.76,
        "ActiveForceLengthCurve/max_norm_active_fiber_length": 1.7,
        "ActiveForceLengthCurve/shallow_ascending_slope": 0.7,
        "ActiveForceLengthCurve/minimum_value": 0.05,
        "ForceVelocityCurve/concentric_slope_at_vmax": 0.05,
        "ForceVelocityCurve/concentric_slope_near_vmax": 0.3,
        "ForceVelocityCurve/isometric_slope": 4.0,
        "ForceVelocityCurve/eccentric_slope_at_vmax": 0.08,
        "ForceVelocityCurve/eccentric_slope_near_vmax": 0.2,
        "ForceVelocityCurve/max_eccentric_velocity_force_multiplier": 1.5,
        "ForceVelocityCurve/concentric_curviness": 0.5,
        "ForceVelocityCurve/eccentric_curviness": 0.8,
        "FiberForceLengthCurve/strain_at_zero_force": 0.05,
        "FiberForceLengthCurve/strain_at_one_norm_force": 0.6,
        "TendonForceLengthCurve/strain_at_one_norm_force": 0.06},
    "optional_given": {
        "FiberForceLengthCurve/stiffness_at_low_force": 0.3,
        "FiberForceLengthCurve/stiffness_at_one_norm_force": 3.5,
        "FiberForceLengthCurve/curviness": 0.6,
        "TendonForceLengthCurve/strain_at_one_norm_force": 0.04,
        "TendonForceLengthCurve/stiffness_at_one_norm_force": 40.0,
        "TendonForceLengthCurve/norm_force_at_toe_end": 0.6,
        "TendonForceLengthCurve/curviness": 0.7},
}
THELEN_PROPERTIES = {"FmaxTendonStrain": 0.033, "FmaxMuscleStrain": 0.6, "KshapeActive": 0.5,
                     "KshapePassive": 4.0, "Af": 0.3, "Flen": 1.8,
                     "fv_linear_extrap_threshold": 0.9}
TSM_MUSCLES = ("DeltoideusClavicle_A", "TRIlong")
STRETCH = (0.9, 1.0, 1.1)            # l_MT = stretch · (l_opt cos α0 + l_s)
ACTIVATIONS = (0.05, 0.5, 1.0)


def _samples(curve, xs):
    return {"x": [float(x) for x in xs],
            "value": [float(curve.calcValue(float(x))) for x in xs],
            "derivative": [float(curve.calcDerivative(float(x), 1)) for x in xs]}


def _curves(props: dict):
    """The four curve objects with ``props`` set through their setters (the ``set_<property>``
    of the Python bindings does not mark a curve out of date; the setters do)."""
    p = {**MILLARD_DEFAULTS, **props}

    def g(curve, prop):
        return p[f"{curve}/{prop}"]

    afl = osim.ActiveForceLengthCurve()
    afl.setActiveFiberLengths(*(g("ActiveForceLengthCurve", k) for k in (
        "min_norm_active_fiber_length", "transition_norm_fiber_length",
        "max_norm_active_fiber_length", "shallow_ascending_slope")))
    afl.setMinValue(g("ActiveForceLengthCurve", "minimum_value"))
    fv = osim.ForceVelocityCurve()
    fv.setCurveShape(*(g("ForceVelocityCurve", k) for k in (
        "concentric_slope_at_vmax", "concentric_slope_near_vmax", "isometric_slope",
        "eccentric_slope_at_vmax", "eccentric_slope_near_vmax",
        "max_eccentric_velocity_force_multiplier")))
    fv.setConcentricCurviness(g("ForceVelocityCurve", "concentric_curviness"))
    fv.setEccentricCurviness(g("ForceVelocityCurve", "eccentric_curviness"))
    fpe = osim.FiberForceLengthCurve()
    fpe.setCurveStrains(g("FiberForceLengthCurve", "strain_at_zero_force"),
                        g("FiberForceLengthCurve", "strain_at_one_norm_force"))
    if g("FiberForceLengthCurve", "curviness") is not None:
        fpe.setOptionalProperties(*(g("FiberForceLengthCurve", k) for k in (
            "stiffness_at_low_force", "stiffness_at_one_norm_force", "curviness")))
    tfl = osim.TendonForceLengthCurve()
    tfl.setStrainAtOneNormForce(g("TendonForceLengthCurve", "strain_at_one_norm_force"))
    if g("TendonForceLengthCurve", "curviness") is not None:
        tfl.setOptionalProperties(*(g("TendonForceLengthCurve", k) for k in (
            "stiffness_at_one_norm_force", "norm_force_at_toe_end", "curviness")))
    return afl, fv, fpe, tfl


MILLARD_DEFAULTS = {
    "ActiveForceLengthCurve/min_norm_active_fiber_length": 0.4441,
    "ActiveForceLengthCurve/transition_norm_fiber_length": 0.73,
    "ActiveForceLengthCurve/max_norm_active_fiber_length": 1.8123,
    "ActiveForceLengthCurve/shallow_ascending_slope": 0.8616,
    "ActiveForceLengthCurve/minimum_value": 0.1,
    "ForceVelocityCurve/concentric_slope_at_vmax": 0.0,
    "ForceVelocityCurve/concentric_slope_near_vmax": 0.25,
    "ForceVelocityCurve/isometric_slope": 5.0,
    "ForceVelocityCurve/eccentric_slope_at_vmax": 0.0,
    "ForceVelocityCurve/eccentric_slope_near_vmax": 0.15,
    "ForceVelocityCurve/max_eccentric_velocity_force_multiplier": 1.4,
    "ForceVelocityCurve/concentric_curviness": 0.6,
    "ForceVelocityCurve/eccentric_curviness": 0.9,
    "FiberForceLengthCurve/strain_at_zero_force": 0.0,
    "FiberForceLengthCurve/strain_at_one_norm_force": 0.7,
    "FiberForceLengthCurve/stiffness_at_low_force": None,
    "FiberForceLengthCurve/stiffness_at_one_norm_force": None,
    "FiberForceLengthCurve/curviness": None,
    "TendonForceLengthCurve/strain_at_one_norm_force": 0.049,
    "TendonForceLengthCurve/stiffness_at_one_norm_force": None,
    "TendonForceLengthCurve/norm_force_at_toe_end": None,
    "TendonForceLengthCurve/curviness": None,
}


def millard_set(props: dict) -> dict:
    afl, fv, fpe, tfl = _curves(props)
    e_t = tfl.get_strain_at_one_norm_force()
    inverse = osim.ForceVelocityInverseCurve(
        0.5 * fv.get_concentric_slope_near_vmax(), fv.get_concentric_slope_near_vmax(),
        fv.get_isometric_slope(), 0.5 * fv.get_eccentric_slope_near_vmax(),
        fv.get_eccentric_slope_near_vmax(), fv.get_max_eccentric_velocity_force_multiplier(),
        fv.get_concentric_curviness(), fv.get_eccentric_curviness())
    f_max_e = fv.get_max_eccentric_velocity_force_multiplier()
    return {"properties": props,
            "active_force_length": _samples(afl, np.linspace(0.3, 1.95, 67)),
            "force_velocity": _samples(fv, np.linspace(-1.1, 1.1, 45)),
            "muscle_force_velocity_inverse": _samples(inverse,
                                                      np.linspace(-0.05, f_max_e + 0.05, 31)),
            "fiber_force_length": _samples(fpe, np.linspace(0.9, 1.8, 46)),
            "tendon_force_length": _samples(tfl, np.linspace(0.99, 1.0 + 1.5 * e_t, 41)),
            "in_use": {"FiberForceLengthCurve/stiffness_at_low_force":
                       fpe.getStiffnessAtLowForceInUse(),
                       "FiberForceLengthCurve/stiffness_at_one_norm_force":
                       fpe.getStiffnessAtOneNormForceInUse(),
                       "FiberForceLengthCurve/curviness": fpe.getCurvinessInUse(),
                       "TendonForceLengthCurve/stiffness_at_one_norm_force":
                       tfl.getStiffnessAtOneNormForceInUse(),
                       "TendonForceLengthCurve/norm_force_at_toe_end":
                       tfl.getNormForceAtToeEndInUse(),
                       "TendonForceLengthCurve/curviness": tfl.getCurvinessInUse()}}


def thelen_curves(props: dict) -> dict:
    f_max, l_opt, l_s = 1000.0, 0.1, 0.2
    m = OneMuscle(osim.Thelen2003Muscle, f_max, l_opt, l_s, 0.0)
    for k, v in props.items():
        getattr(m.muscle, f"set_{k}")(v)
    m.state = m.model.initSystem()

    def fibre(l_norm):
        mus, st = m.set(l_s + l_norm * l_opt, 0.5, l_norm * l_opt)   # tendon at slack
        return mus.getActiveForceLengthMultiplier(st), mus.getPassiveForceMultiplier(st)

    fl = {"x": [], "active": [], "active_derivative": [], "passive": [], "passive_derivative": []}
    for x in np.linspace(0.4013, 1.8013, 29):        # off the f_PE kink at 1
        fa, fp = fibre(x)
        fa_p, fp_p = fibre(x + H)
        fa_m, fp_m = fibre(x - H)
        fl["x"].append(float(x))
        fl["active"].append(fa)
        fl["passive"].append(fp)
        fl["active_derivative"].append((fa_p - fa_m) / (2 * H))
        fl["passive_derivative"].append((fp_p - fp_m) / (2 * H))
    tendon = {"x": [], "value": [], "derivative": []}
    for x in np.linspace(0.995, 1.05, 23):
        mus, st = m.set(x * l_s + 0.5 * l_opt, 0.5, 0.5 * l_opt)
        tendon["x"].append(mus.getTendonLength(st) / l_s)
        tendon["value"].append(mus.getTendonForce(st) / f_max)
        tendon["derivative"].append(mus.getTendonStiffness(st) * l_s / f_max)

    def fv_point(f_norm, a):
        target = a * f_norm
        lo, hi = 1.0, 1.2
        for _ in range(70):                          # bisection on OpenSim's own f_T
            mid = 0.5 * (lo + hi)
            mus, st = m.set(mid * l_s + l_opt, a, l_opt)
            if mus.getTendonForce(st) / f_max < target:
                lo = mid
            else:
                hi = mid
        mus, st = m.set(0.5 * (lo + hi) * l_s + l_opt, a, l_opt)
        return mus.getForceVelocityMultiplier(st), mus.getNormalizedFiberVelocity(st)

    fv = {"activation": [], "fv": [], "velocity": []}
    for a in (0.3, 1.0):
        for f in np.linspace(0.05, 1.95, 12):
            fvv, v = fv_point(f, a)
            fv["activation"].append(a)
            fv["fv"].append(fvv)
            fv["velocity"].append(v)
    return {"properties": props, "force_length": fl, "tendon_force_length": tendon,
            "force_velocity": fv}


def tsm_equilibria() -> dict:
    root = ET.parse(TSM).getroot()
    out = {}
    for m_elem in root.iter("Millard2012EquilibriumMuscle"):
        name = m_elem.get("name")
        if name not in TSM_MUSCLES:
            continue
        f_max, l_opt, l_s, alpha0 = (float(m_elem.findtext(k)) for k in (
            "max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
            "pennation_angle_at_optimal"))
        m = OneMuscle(osim.Millard2012EquilibriumMuscle, f_max, l_opt, l_s, alpha0)
        mus = m.muscle
        # the muscle's own properties, as the TSM file sets them
        mus.set_max_contraction_velocity(float(m_elem.findtext("max_contraction_velocity")))
        mus.set_minimum_activation(float(m_elem.findtext("minimum_activation")))
        afl = mus.upd_ActiveForceLengthCurve()
        afl.set_minimum_value(float(m_elem.find("ActiveForceLengthCurve").findtext("minimum_value")))
        fv = mus.upd_ForceVelocityCurve()
        for prop in ("concentric_slope_at_vmax", "concentric_slope_near_vmax", "isometric_slope",
                     "eccentric_slope_at_vmax", "eccentric_slope_near_vmax",
                     "max_eccentric_velocity_force_multiplier"):
            getattr(fv, f"set_{prop}")(float(m_elem.find("ForceVelocityCurve").findtext(prop)))
        m.state = m.model.initSystem()
        rows = []
        for s in STRETCH:
            l_mt = s * (l_opt * math.cos(alpha0) + l_s)
            for a in ACTIVATIONS:
                mm, st = m.set(l_mt, a)
                rows.append({"l_mt": l_mt, "activation": a, "fibre_length": mm.getFiberLength(st),
                             "pennation_angle": mm.getPennationAngle(st),
                             "tendon_force": mm.getTendonForce(st)})
        out[name] = {"max_isometric_force": f_max, "optimal_fibre_length": l_opt,
                     "tendon_slack_length": l_s, "pennation_at_optimal": alpha0,
                     "fiber_damping": mus.get_fiber_damping(),
                     "minimum_fibre_length": mus.getMinimumFiberLength(), "equilibria": rows}
    return out


LIMIT_FORCES = {
    "rotational": {"upper_stiffness": 2.0, "upper_limit": 60.0, "lower_stiffness": 5.0,
                   "lower_limit": -30.0, "damping": 0.05, "transition": 4.0},
    "translational": {"upper_stiffness": 300.0, "upper_limit": 0.05, "lower_stiffness": 100.0,
                      "lower_limit": -0.02, "damping": 2.0, "transition": 0.01},
}


def limit_forces() -> dict:
    out = {}
    for kind, props in LIMIT_FORCES.items():
        model = osim.Model()
        body = osim.Body("b", 1.0, osim.Vec3(0), osim.Inertia(1))
        if kind == "rotational":
            joint = osim.PinJoint("j", model.getGround(), body)
            qs = np.radians([-40.0, -33.0, -31.0, -30.0, 0.0, 59.0, 61.0, 62.5, 64.0, 70.0])
        else:
            joint = osim.SliderJoint("j", model.getGround(), body)
            qs = np.array([-0.04, -0.025, -0.021, 0.0, 0.052, 0.056, 0.06, 0.08])
        joint.updCoordinate().setName("q")
        model.addBody(body)
        model.addJoint(joint)
        f = osim.CoordinateLimitForce("q", props["upper_limit"], props["upper_stiffness"],
                                      props["lower_limit"], props["lower_stiffness"],
                                      props["damping"], props["transition"])
        f.setName("limit")
        model.addForce(f)
        state = model.initSystem()
        coord = model.getCoordinateSet().get("q")
        rows = []
        for q in qs:
            for qd in (-0.7, 0.0, 1.3):
                coord.setValue(state, float(q), False)
                coord.setSpeedValue(state, qd)
                model.realizeDynamics(state)
                rows.append({"q": float(q), "qdot": qd, "force": f.calcLimitForce(state),
                             "potential": f.computePotentialEnergy(state)})
        out[kind] = {"properties": props, "samples": rows}
    return out


def main() -> None:
    data = {"opensim_version": osim.GetVersionAndDate(),
            "millard": {k: millard_set(v) for k, v in MILLARD_SETS.items()},
            "thelen": thelen_curves(THELEN_PROPERTIES),
            "tsm_equilibria": tsm_equilibria()}
    OUT.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    forces = {"opensim_version": data["opensim_version"],
              "coordinate_limit_force": limit_forces()}
    OUT_FORCES.write_text(json.dumps(forces, indent=1, sort_keys=True) + "\n")
    print(f"wrote {OUT} and {OUT_FORCES}")


if __name__ == "__main__":
    main()
