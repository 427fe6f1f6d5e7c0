"""Reference values of OpenSim 4.6's damped muscle models and maximum pennation angle (issue 17).

Run with the OpenSim venv (``make opensim-env``), never at test time:

    .venv-opensim/bin/python tools/opensim/muscle_damping_reference.py

writes ``ros2_ws/src/muscle_model/test/data/opensim_muscle_damping_reference.json``, which
``test_muscle_damping.py`` reads (numpy only). What is sampled, on the one-muscle slider model
of ``mtu_reference.py`` (``OneMuscle``: the coordinate value is l_MT):

* ``Millard2012EquilibriumMuscle`` with fibre damping (:data:`MILLARD_SETS`: OpenSim's default
  β = 0.1 with the default curves; β = 0.05 with non-default curves whose
  ``ActiveForceLengthCurve/minimum_value`` and ``ForceVelocityCurve`` slopes at v_max are > 0;
  β = 0.0005, below OpenSim's MIN_NONZERO_DAMPING_COEFFICIENT 0.001, i.e. the undamped model;
  and, with ``ignore_tendon_compliance``, β = 0.1 with the default curves and β = 0 with
  non-default ones): after ``initSystem``
  (``extendFinalizeFromProperties``) the curve properties the muscle uses (minimum value of
  f_L, the f-v end slopes, ``getUseFiberDamping``, the damping) and those curves' values
  (``calcValue``) on grids; states with the fibre-length state set (tendon stretched by a
  chosen strain, several fibre lengths and activations): OpenSim's fibre velocity (its Newton
  solve of the damped equilibrium, ``calcDampedNormFiberVelocity``), f_L, f_PE, f_V, fibre,
  damping and tendon forces, pennation; and ``equilibrateMuscles`` at zero velocity for
  several (l_MT, a), down to fibres short enough that the f_L minimum value matters; with
  the rigid tendon, states at set (l_MT, v_MT), fast shortening included (where the damped
  fibre force would be compressive and OpenSim saturates it at 0).
* ``DeGrooteFregly2016Muscle`` with β = 0.1 (explicit tendon dynamics, the default mode):
  states with the normalized tendon force set: fibre velocity, f_V, fibre and tendon force
  (the explicit model's fibre velocity inverts f_V without the damping term).
* ``Thelen2003Muscle`` with non-default FmaxMuscleStrain, KshapePassive, FmaxTendonStrain
  (:data:`THELEN_PROPERTIES`): f_PE at set fibre lengths (tendon slack) and the tendon force
  at set tendon strains (``getPassiveForceMultiplier``, ``getTendonForce``).
* ``Thelen2003Muscle`` and ``Millard2012EquilibriumMuscle`` with a non-default
  ``maximum_pennation_angle``: ``getMinimumFiberLength`` and ``equilibrateMuscles`` at
  MTU lengths short enough to put the fibre at that bound.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import opensim as osim

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mtu_reference import OneMuscle  # noqa: E402

OUT = (Path(__file__).resolve().parents[2] / "ros2_ws" / "src" / "muscle_model" / "test" / "data"
       / "opensim_muscle_damping_reference.json")

#: name → (fiber_damping, ignore_tendon_compliance, Millard curve properties "Curve/property")
MILLARD_SETS = {
    "default_damped": (0.1, False, {}),
    "curves_damped": (0.05, False, {
        "ActiveForceLengthCurve/minimum_value": 0.2,
        "ActiveForceLengthCurve/min_norm_active_fiber_length": 0.47,
        "ForceVelocityCurve/concentric_slope_at_vmax": 0.1,
        "ForceVelocityCurve/concentric_slope_near_vmax": 0.3,
        "ForceVelocityCurve/eccentric_slope_at_vmax": 0.05,
        "ForceVelocityCurve/eccentric_slope_near_vmax": 0.2,
        "ForceVelocityCurve/max_eccentric_velocity_force_multiplier": 1.6,
        "TendonForceLengthCurve/strain_at_one_norm_force": 0.06}),
    "below_threshold": (0.0005, False, {}),
    "rigid_damped": (0.1, True, {}),
    "curves_rigid_undamped": (0.0, True, {
        "ActiveForceLengthCurve/minimum_value": 0.2,
        "ForceVelocityCurve/concentric_slope_at_vmax": 0.1,
        "ForceVelocityCurve/eccentric_slope_at_vmax": 0.05}),
}
#: name → (F_max N, l_opt m, l_s m, α0 rad)
MUSCLES = {
    "bicep_long": (129.0, 0.046, 0.079, math.radians(11.0)),
    "tricep_long": (243.0, 0.039, 0.066, math.radians(29.0)),
    "brachialis": (66.0, 0.044, 0.021, 0.0),
}
FIBRE = (0.52, 0.56, 0.8, 1.0, 1.2, 1.5, 1.7)          # l̃_M of the set states
TENDON_STRAIN = (0.002, 0.02, 0.05)                     # of the set states
ACTIVATIONS = (0.05, 0.5, 1.0)
STRETCH = (0.8, 0.9, 1.0, 1.15, 1.3)                    # equilibria: l_MT / (l_opt cos α0 + l_s)


def _set_millard(mus, damping, rigid, props):
    mus.set_fiber_damping(damping)
    mus.set_ignore_tendon_compliance(rigid)
    for key, value in props.items():
        curve, prop = key.split("/")
        getattr(getattr(mus, "upd_" + curve)(), "set_" + prop)(value)


def _millard_factory(damping, rigid, props):
    def make(name, f_max, l_opt, l_s, alpha0):
        m = osim.Millard2012EquilibriumMuscle(name, f_max, l_opt, l_s, alpha0)
        _set_millard(m, damping, rigid, props)
        return m
    return make


def millard_set(damping, rigid, props) -> dict:
    out = {"fiber_damping_given": damping, "ignore_tendon_compliance": rigid,
           "curve_properties": props, "muscles": {}}
    for name, (f_max, l_opt, l_s, alpha0) in MUSCLES.items():
        one = OneMuscle(_millard_factory(damping, rigid, props), f_max, l_opt, l_s, alpha0,
                        rigid_tendon=rigid)
        mus = one.muscle
        afl, fv = mus.getActiveForceLengthCurve(), mus.getForceVelocityCurve()
        entry = {
            "max_isometric_force": f_max, "optimal_fibre_length": l_opt,
            "tendon_slack_length": l_s, "pennation_at_optimal": alpha0,
            "fiber_damping": mus.get_fiber_damping(), "use_fiber_damping": mus.getUseFiberDamping(),
            "minimum_fibre_length": mus.getMinimumFiberLength(),
            "curves_in_use": {
                "ActiveForceLengthCurve/minimum_value": afl.getMinValue(),
                "ForceVelocityCurve/concentric_slope_at_vmax": fv.getConcentricSlopeAtVmax(),
                "ForceVelocityCurve/eccentric_slope_at_vmax": fv.getEccentricSlopeAtVmax(),
                "ForceVelocityCurve/concentric_slope_near_vmax": fv.getConcentricSlopeNearVmax(),
                "ForceVelocityCurve/eccentric_slope_near_vmax": fv.getEccentricSlopeNearVmax()},
        }
        if name == "bicep_long":         # the curves are the muscle's, not the muscle size's
            xs = np.linspace(0.3, 1.95, 67)
            vs = np.linspace(-1.3, 1.3, 53)
            entry["curve_samples"] = {
                "norm_fiber_length": [float(x) for x in xs],
                "active_force_length": [afl.calcValue(float(x)) for x in xs],
                "norm_fiber_velocity": [float(v) for v in vs],
                "force_velocity": [fv.calcValue(float(v)) for v in vs]}
        states = []
        if not rigid:
            h = l_opt * math.sin(alpha0)
            for x in FIBRE:
                l_m = x * l_opt
                along = math.sqrt(l_m * l_m - h * h)
                for e in TENDON_STRAIN:
                    l_mt = along + l_s * (1.0 + e)
                    for a in ACTIVATIONS:
                        row = {"l_mt": l_mt, "fibre_length": l_m, "activation": a}
                        try:
                            m, st = one.set(l_mt, a, l_m)
                            row.update(_millard_state(m, st))
                        except Exception as exc:        # noqa: BLE001 – record, don't hide
                            row["error"] = str(exc).strip().splitlines()[-1]
                        states.append(row)
        else:
            for x in (0.56, 0.8, 1.0, 1.5, 1.7):
                l_mt = math.sqrt((x * l_opt) ** 2 - (l_opt * math.sin(alpha0)) ** 2) + l_s
                for v_mt in (-0.6, -0.3, 0.0, 0.2):
                    m, st = one.set(l_mt, 0.6)
                    one.coord.setSpeedValue(st, v_mt)
                    one.model.realizeDynamics(st)
                    states.append({"l_mt": l_mt, "v_mt": v_mt, "activation": 0.6,
                                   **_millard_state(m, st)})
        entry["states"] = states
        eq = []
        if not rigid:
            for s in STRETCH:
                l_mt = s * (l_opt * math.cos(alpha0) + l_s)
                for a in ACTIVATIONS:
                    row = {"l_mt": l_mt, "activation": a}
                    try:
                        m, st = one.set(l_mt, a)
                        row.update({"fibre_length": m.getFiberLength(st),
                                    "pennation_angle": m.getPennationAngle(st),
                                    "tendon_force": m.getTendonForce(st),
                                    "fibre_velocity": m.getFiberVelocity(st)})
                    except Exception as exc:            # noqa: BLE001
                        row["error"] = str(exc).strip().splitlines()[-1]
                    eq.append(row)
        entry["equilibria"] = eq
        out["muscles"][name] = entry
    return out


def _millard_state(m, st) -> dict:
    return {"fibre_length": m.getFiberLength(st),
            "fibre_velocity": m.getFiberVelocity(st),
            "norm_fibre_velocity": m.getNormalizedFiberVelocity(st),
            "pennation_angle": m.getPennationAngle(st),
            "active_force_length_multiplier": m.getActiveForceLengthMultiplier(st),
            "passive_force_multiplier": m.getPassiveForceMultiplier(st),
            "force_velocity_multiplier": m.getForceVelocityMultiplier(st),
            "fibre_force": m.getFiberForce(st),
            "damping_force": m.getPassiveFiberDampingForce(st),
            "tendon_force": m.getTendonForce(st)}


def degroote_states() -> dict:
    f_max, l_opt, l_s, alpha0 = 500.0, 0.1, 0.2, 0.1

    def make(name, f, lo, ls, al):
        m = osim.DeGrooteFregly2016Muscle()
        m.setName(name)
        m.set_max_isometric_force(f)
        m.set_optimal_fiber_length(lo)
        m.set_tendon_slack_length(ls)
        m.set_pennation_angle_at_optimal(al)
        m.set_fiber_damping(0.1)
        return m

    one = OneMuscle(make, f_max, l_opt, l_s, alpha0)
    rows = []
    for l_mt in (0.29, 0.305, 0.32):
        for a in (0.2, 0.8):
            for f_t in (0.1, 0.5, 0.9):
                mus, st = one.set(l_mt, a)
                mus.setNormalizedTendonForce(st, f_t)
                one.model.realizeDynamics(st)
                rows.append({"l_mt": l_mt, "activation": a, "norm_tendon_force": f_t,
                             "fibre_length": mus.getFiberLength(st),
                             "fibre_velocity": mus.getFiberVelocity(st),
                             "force_velocity_multiplier": mus.getForceVelocityMultiplier(st),
                             "fibre_force": mus.getFiberForce(st),
                             "tendon_force": mus.getTendonForce(st)})
    return {"max_isometric_force": f_max, "optimal_fibre_length": l_opt,
            "tendon_slack_length": l_s, "pennation_at_optimal": alpha0, "fiber_damping": 0.1,
            "states": rows}


def maximum_pennation() -> dict:
    f_max, l_opt, l_s, alpha0, alpha_max = 300.0, 0.05, 0.04, 0.5, 0.7
    out = {"max_isometric_force": f_max, "optimal_fibre_length": l_opt,
           "tendon_slack_length": l_s, "pennation_at_optimal": alpha0,
           "maximum_pennation_angle": alpha_max}
    for cls_name, cls in (("thelen2003", osim.Thelen2003Muscle),
                          ("millard2012", osim.Millard2012EquilibriumMuscle)):
        def make(name, f, lo, ls, al, cls=cls):
            m = cls(name, f, lo, ls, al)
            m.set_maximum_pennation_angle(alpha_max)
            if cls_name == "millard2012":
                m.set_fiber_damping(0.0)
            return m
        one = OneMuscle(make, f_max, l_opt, l_s, alpha0)
        rows = []
        for l_mt in (0.06, 0.065, 0.07, 0.08, 0.085):
            for a in (0.1, 1.0):
                mus, st = one.set(l_mt, a)
                rows.append({"l_mt": l_mt, "activation": a,
                             "fibre_length": mus.getFiberLength(st),
                             "pennation_angle": mus.getPennationAngle(st),
                             "tendon_force": mus.getTendonForce(st)})
        out[cls_name] = {"minimum_fibre_length": one.muscle.getMinimumFiberLength(),
                         "equilibria": rows}
    return out


THELEN_PROPERTIES = {"FmaxMuscleStrain": 0.45, "KshapePassive": 3.0, "FmaxTendonStrain": 0.05}


def thelen_passive() -> dict:
    f_max, l_opt, l_s = 1000.0, 0.1, 0.2

    def make(name, f, lo, ls, al):
        m = osim.Thelen2003Muscle(name, f, lo, ls, al)
        for k, v in THELEN_PROPERTIES.items():
            getattr(m, "set_" + k)(v)
        return m

    one = OneMuscle(make, f_max, l_opt, l_s, 0.0)
    xs = np.linspace(0.9013, 1.8013, 37)
    passive = []
    for x in xs:
        m, st = one.set(l_s + x * l_opt, 0.5, x * l_opt)          # tendon at slack
        passive.append(m.getPassiveForceMultiplier(st))
    strains = np.linspace(-0.005, 0.08, 35)
    tendon = []
    for e in strains:
        m, st = one.set((1.0 + e) * l_s + l_opt, 0.5, l_opt)
        tendon.append(m.getTendonForce(st) / f_max)
    return {"properties": dict(THELEN_PROPERTIES), "norm_fiber_length": [float(x) for x in xs],
            "passive_force_length": passive,
            "norm_tendon_length": [float(1.0 + e) for e in strains], "tendon_force_length": tendon}


def main() -> None:
    osim.Logger.setLevelString("error")
    data = {"opensim_version": osim.GetVersion(),
            "millard2012": {k: millard_set(*v) for k, v in MILLARD_SETS.items()},
            "degroote2016": degroote_states(), "maximum_pennation": maximum_pennation(),
            "thelen2003": thelen_passive()}
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {OUT} ({OUT.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
