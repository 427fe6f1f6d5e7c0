"""Reference values of OpenSim 4.6's muscle curves, activation and equilibria (P ch. 2, P 2.3-2.10).

Run with the OpenSim venv (``make opensim-env``), never at test time:

    .venv-opensim/bin/python tools/opensim/mtu_reference.py

writes ``ros2_ws/src/muscle_model/test/data/opensim_mtu_reference.json``, which the
muscle_model tests read (numpy only). What is sampled:

* Millard 2012 curves: the default ``ActiveForceLengthCurve``, ``FiberForceLengthCurve``,
  ``TendonForceLengthCurve``, ``ForceVelocityCurve``, ``ForceVelocityInverseCurve``:
  ``calcValue(x)`` and ``calcDerivative(x, 1)`` on a grid that includes both linear
  extrapolation ends.
* Thelen 2003 curves (OpenSim exposes no curve objects for them): a one-muscle model
  (ground → slider body, α0 = 0) whose fibre-length state is set and realized; the
  multipliers are read with ``getActiveForceLengthMultiplier``, ``getPassiveForceMultiplier``,
  ``getTendonForce``/F_max, ``getTendonStiffness`` (exact tendon slope). The force-velocity
  pairs (fv, ṽ) come from the same model at l_M = l_opt (f_L = 1, f_PE = 0), where
  Thelen2003Muscle computes fv = f_T/a and ṽ by its inverse f-v (``calcdlceN``); slopes of
  f_L, f_PE and dṽ/dfv are central differences of the OpenSim values (h = 1e-6: truncation
  ~1e-12, round-off ~1e-10).
* Activation: ``MuscleFirstOrderActivationDynamicModel.calcDerivative(a, u)`` with the
  Thelen2003Muscle (15/50 ms) and Millard2012EquilibriumMuscle (10/40 ms) time constants.
* Fibre velocities (P 2.9) at set, non-equilibrium fibre lengths: Thelen2003Muscle and
  Millard2012EquilibriumMuscle with fiber_damping = 0.
* Equilibria: the one-muscle model with each muscle class (elastic tendon) at a few
  (l_MT, a), ``Model.equilibrateMuscles`` at zero velocity, then fibre length, pennation
  angle and tendon force; and Millard2012EquilibriumMuscle with
  ``ignore_tendon_compliance`` (OpenSim's rigid tendon) for the two short-tendon muscles.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import opensim as osim

OUT = (Path(__file__).resolve().parents[2] / "ros2_ws" / "src" / "muscle_model" / "test" / "data"
       / "opensim_mtu_reference.json")
H = 1e-6


def _curve_samples(curve, xs):
    return {"x": [float(x) for x in xs],
            "value": [float(curve.calcValue(float(x))) for x in xs],
            "derivative": [float(curve.calcDerivative(float(x), 1)) for x in xs]}


def millard_curves() -> dict:
    afl = osim.ActiveForceLengthCurve()
    fpe = osim.FiberForceLengthCurve()
    tfl = osim.TendonForceLengthCurve()
    fv = osim.ForceVelocityCurve()
    fvi = osim.ForceVelocityInverseCurve()
    return {
        "active_force_length": _curve_samples(afl, np.linspace(0.3, 1.95, 67)),
        "fiber_force_length": _curve_samples(fpe, np.linspace(0.9, 1.8, 46)),
        "tendon_force_length": _curve_samples(tfl, np.linspace(0.99, 1.07, 41)),
        "force_velocity": _curve_samples(fv, np.linspace(-1.1, 1.1, 45)),
        "force_velocity_inverse": _curve_samples(fvi, np.linspace(-0.05, 1.45, 31)),
        # the inverse Millard2012EquilibriumMuscle builds from its f-v curve (end slopes = half
        # the near-vmax slopes; see the fibre velocities below, which use it)
        "muscle_force_velocity_inverse": _curve_samples(
            osim.ForceVelocityInverseCurve(0.5 * fv.get_concentric_slope_near_vmax(),
                                           fv.get_concentric_slope_near_vmax(),
                                           fv.get_isometric_slope(),
                                           0.5 * fv.get_eccentric_slope_near_vmax(),
                                           fv.get_eccentric_slope_near_vmax(),
                                           fv.get_max_eccentric_velocity_force_multiplier(),
                                           fv.get_concentric_curviness(),
                                           fv.get_eccentric_curviness()),
            np.linspace(-0.05, 1.45, 31)),
        "parameters": {
            "active_force_length": [afl.getMinActiveFiberLength(), afl.getTransitionFiberLength(),
                                    afl.getMaxActiveFiberLength(), afl.getShallowAscendingSlope(),
                                    afl.getMinValue()],
            "fiber_force_length": [fpe.getStrainAtZeroForce(), fpe.getStrainAtOneNormForce(),
                                   fpe.getStiffnessAtLowForceInUse(),
                                   fpe.getStiffnessAtOneNormForceInUse(), fpe.getCurvinessInUse()],
            "tendon_force_length": [tfl.getStrainAtOneNormForce(),
                                    tfl.getStiffnessAtOneNormForceInUse(),
                                    tfl.getNormForceAtToeEndInUse(), tfl.getCurvinessInUse()],
        },
    }


class OneMuscle:
    """Ground → slider body, one straight-line muscle: the coordinate value is l_MT."""

    def __init__(self, cls, f_max, l_opt, l_s, alpha0, rigid_tendon=False):
        self.model = osim.Model()
        body = osim.Body("b", 1.0, osim.Vec3(0), osim.Inertia(1))
        self.joint = osim.SliderJoint("s", self.model.getGround(), body)
        self.model.addBody(body)
        self.model.addJoint(self.joint)
        self.muscle = cls("m", f_max, l_opt, l_s, alpha0)
        self.muscle.set_ignore_tendon_compliance(rigid_tendon)
        self.muscle.addNewPathPoint("o", self.model.getGround(), osim.Vec3(0))
        self.muscle.addNewPathPoint("i", body, osim.Vec3(0))
        self.model.addForce(self.muscle)
        self.state = self.model.initSystem()
        self.coord = self.joint.updCoordinate()

    def set(self, l_mt, activation, fibre_length=None):
        self.coord.setValue(self.state, l_mt)
        self.coord.setSpeedValue(self.state, 0.0)
        self.muscle.setActivation(self.state, activation)
        if fibre_length is None:
            self.model.equilibrateMuscles(self.state)
        else:
            self.muscle.setFiberLength(self.state, fibre_length)
        self.model.realizeDynamics(self.state)
        return self.muscle, self.state


def thelen_curves() -> dict:
    f_max, l_opt, l_s = 1000.0, 0.1, 0.2
    m = OneMuscle(osim.Thelen2003Muscle, f_max, l_opt, l_s, 0.0)
    t = m.muscle
    props = {"FmaxTendonStrain": t.get_FmaxTendonStrain(), "FmaxMuscleStrain": t.get_FmaxMuscleStrain(),
             "KshapeActive": t.get_KshapeActive(), "KshapePassive": t.get_KshapePassive(),
             "Af": t.get_Af(), "Flen": t.get_Flen(),
             "fv_linear_extrap_threshold": t.get_fv_linear_extrap_threshold(),
             "max_contraction_velocity": t.get_max_contraction_velocity(),
             "activation_time_constant": t.get_activation_time_constant(),
             "deactivation_time_constant": t.get_deactivation_time_constant(),
             "minimum_activation": t.get_minimum_activation()}

    def fibre(l_norm):
        mus, st = m.set(l_s + l_norm * l_opt, 0.5, l_norm * l_opt)   # tendon at slack
        return mus.getActiveForceLengthMultiplier(st), mus.getPassiveForceMultiplier(st)

    xs = np.linspace(0.4013, 1.8013, 57)             # off the f_PE kink at 1
    fl = {"x": [], "active": [], "active_derivative": [], "passive": [], "passive_derivative": []}
    for x in xs:
        fa, fp = fibre(x)
        fa_p, fp_p = fibre(x + H)
        fa_m, fp_m = fibre(x - H)
        fl["x"].append(float(x))                                # fibre state set exactly
        fl["active"].append(fa)
        fl["passive"].append(fp)
        fl["active_derivative"].append((fa_p - fa_m) / (2 * H))
        fl["passive_derivative"].append((fp_p - fp_m) / (2 * H))

    tendon = {"x": [], "value": [], "derivative": []}
    for x in np.linspace(0.995, 1.06, 53):                      # tendon strain −0.5 % … 6 %
        mus, st = m.set(x * l_s + 0.5 * l_opt, 0.5, 0.5 * l_opt)
        tendon["x"].append(mus.getTendonLength(st) / l_s)
        tendon["value"].append(mus.getTendonForce(st) / f_max)
        tendon["derivative"].append(mus.getTendonStiffness(st) * l_s / f_max)

    def fv_point(f_norm, a):
        # l_M = l_opt, α = 0: f_T(l̃_T) = a·fv → choose the tendon length whose Thelen force is a·f
        target = a * f_norm
        lo, hi = 1.0, 1.2
        for _ in range(70):                                    # bisection on OpenSim's own f_T
            mid = 0.5 * (lo + hi)
            mus, st = m.set(mid * l_s + l_opt, a, l_opt)
            if mus.getTendonForce(st) / f_max < target:
                lo = mid
            else:
                hi = mid
        mus, st = m.set(0.5 * (lo + hi) * l_s + l_opt, a, l_opt)
        return mus.getForceVelocityMultiplier(st), mus.getNormalizedFiberVelocity(st)

    fv = {"activation": [], "fv": [], "velocity": [], "dvelocity_dfv": []}
    for a in (0.2, 0.6, 1.0):
        for f in np.linspace(0.05, 1.55, 16):
            fvv, v = fv_point(f, a)
            # dṽ/dfv from OpenSim by central differences in fv (h = 1e-5)
            fvp, vp = fv_point(f + 1e-5, a)
            fvm, vm = fv_point(f - 1e-5, a)
            fv["activation"].append(a)
            fv["fv"].append(fvv)
            fv["velocity"].append(v)
            fv["dvelocity_dfv"].append((vp - vm) / (fvp - fvm))
    return {"properties": props, "force_length": fl, "tendon_force_length": tendon,
            "force_velocity": fv}


def activation_rates() -> dict:
    out = {}
    for name, (ta, td) in {"thelen2003": (0.015, 0.05), "millard2012": (0.01, 0.04)}.items():
        mdl = osim.MuscleFirstOrderActivationDynamicModel()
        mdl.set_activation_time_constant(ta)
        mdl.set_deactivation_time_constant(td)
        mdl.set_minimum_activation(0.01)
        mdl.finalizeFromProperties()
        pts = [(a, u) for a in (0.0, 0.01, 0.2, 0.5, 0.9, 1.0) for u in (0.0, 0.1, 0.5, 1.0)]
        out[name] = {"tau_act": ta, "tau_deact": td, "a_min": 0.01,
                     "activation": [a for a, _ in pts], "excitation": [u for _, u in pts],
                     "rate": [mdl.calcDerivative(a, u) for a, u in pts]}
    return out


# Muscles of P Table 2.5 (l_opt, l_s in m, α0 in rad, F_max N) and a synthetic long-tendon one.
MUSCLES = {
    "bicep_long": (129.0, 0.046, 0.079, math.radians(11.0)),
    "tricep_long": (243.0, 0.039, 0.066, math.radians(29.0)),
    "brachialis": (66.0, 0.044, 0.021, 0.0),
    "deltoid_anterior": (45.0, 0.051, 0.001, 0.0),                  # l_s/l_opt = 0.02: stiff
}
STRETCH = (0.85, 1.0, 1.15)          # l_MT = stretch · (l_opt cos α0 + l_s)
ACTIVATIONS = (0.05, 0.5, 1.0)


def equilibria() -> dict:
    out = {}
    for cls_name, cls in (("thelen2003", osim.Thelen2003Muscle),
                          ("millard2012", osim.Millard2012EquilibriumMuscle)):
        rows = []
        for name, (f_max, l_opt, l_s, alpha0) in MUSCLES.items():
            m = OneMuscle(cls, f_max, l_opt, l_s, alpha0)
            for s in STRETCH:
                l_mt = s * (l_opt * math.cos(alpha0) + l_s)
                for a in ACTIVATIONS:
                    try:
                        mus, st = m.set(l_mt, a)
                    except Exception as exc:          # noqa: BLE001 – record, don't hide
                        rows.append({"muscle": name, "l_mt": l_mt, "activation": a,
                                     "error": str(exc).splitlines()[0]})
                        continue
                    rows.append({"muscle": name, "l_mt": l_mt, "activation": a,
                                 "fibre_length": mus.getFiberLength(st),
                                 "pennation_angle": mus.getPennationAngle(st),
                                 "tendon_force": mus.getTendonForce(st),
                                 "minimum_fibre_length": mus.getMinimumFiberLength()})
        out[cls_name] = rows
    # Millard2012EquilibriumMuscle with ignore_tendon_compliance (OpenSim's rigid tendon)
    rows = []
    for name in ("brachialis", "deltoid_anterior"):
        f_max, l_opt, l_s, alpha0 = MUSCLES[name]
        m = OneMuscle(osim.Millard2012EquilibriumMuscle, f_max, l_opt, l_s, alpha0, True)
        for s in STRETCH:
            l_mt = s * (l_opt * math.cos(alpha0) + l_s)
            for a in ACTIVATIONS:
                mus, st = m.set(l_mt, a)
                rows.append({"muscle": name, "l_mt": l_mt, "activation": a,
                             "fibre_length": mus.getFiberLength(st),
                             "tendon_force": mus.getTendonForce(st)})
    out["millard2012_rigid_tendon"] = rows
    return {"muscles": {k: {"max_isometric_force": v[0], "optimal_fibre_length": v[1],
                            "tendon_slack_length": v[2], "pennation_at_optimal": v[3]}
                        for k, v in MUSCLES.items()},
            "equilibria": out}


def fibre_velocities() -> dict:
    """P 2.9 away from equilibrium: the fibre-length state set, OpenSim's fibre velocity read.

    Thelen2003Muscle with its defaults; Millard2012EquilibriumMuscle with fiber_damping = 0
    (its undamped equilibrium model, the form of P 2.9; the default damping 0.1 is another
    model with the same statics).
    """
    out = {}
    for cls_name, cls in (("thelen2003", osim.Thelen2003Muscle),
                          ("millard2012", osim.Millard2012EquilibriumMuscle)):
        rows = []
        for name in ("bicep_long", "tricep_long", "brachialis"):
            f_max, l_opt, l_s, alpha0 = MUSCLES[name]
            m = OneMuscle(cls, f_max, l_opt, l_s, alpha0)
            if cls_name == "millard2012":
                m.muscle.set_fiber_damping(0.0)
                m.state = m.model.initSystem()
            l_mt = l_opt * math.cos(alpha0) + l_s
            for l_norm in (0.75, 0.9, 1.0, 1.1):
                for a in (0.2, 1.0):
                    mus, st = m.set(l_mt, a, l_norm * l_opt)
                    rows.append({"muscle": name, "l_mt": l_mt, "activation": a,
                                 "fibre_length": l_norm * l_opt,
                                 "fibre_velocity": mus.getFiberVelocity(st),
                                 "norm_fibre_velocity": mus.getNormalizedFiberVelocity(st),
                                 "force_velocity_multiplier": mus.getForceVelocityMultiplier(st),
                                 "tendon_force": mus.getTendonForce(st)})
        out[cls_name] = rows
    return out


def main() -> None:
    osim.Logger.setLevelString("error")
    data = {"opensim_version": osim.GetVersion(), "millard2012": millard_curves(),
            "thelen2003": thelen_curves(), "activation": activation_rates(), **equilibria(),
            "fibre_velocities": fibre_velocities()}
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {OUT} ({OUT.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
