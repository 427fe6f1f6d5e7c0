"""Reference values of OpenSim 4.6's DeGrooteFregly2016Muscle curves (issue 17).

Run with the OpenSim venv (``make opensim-env``), never at test time:

    .venv-opensim/bin/python tools/opensim/degroote_reference.py

writes ``ros2_ws/src/muscle_model/test/data/opensim_degroote_reference.json``, which
``test_degroote_curves.py`` reads (numpy only). For each property set (OpenSim's defaults and
non-default ones: a wider active curve, other passive and tendon strains, fibre damping,
``ignore_passive_fiber_force``) a ``DeGrooteFregly2016Muscle`` is made, its properties set,
``finalizeFromProperties`` called, and its public curve functions sampled on grids inside and
beyond the normal ranges (l̃_M ∈ [0.05, 2.5], ṽ ∈ [−1.6, 1.6], f_V ∈ [−0.4, 2.1],
l̃_T ∈ [0.9, 1.2], f_T ∈ [−0.19, 6]):

* ``calcActiveForceLengthMultiplier`` and ``...Derivative``;
* ``calcPassiveForceMultiplier`` and ``...Derivative``;
* ``calcForceVelocityMultiplier`` and ``calcForceVelocityInverseCurve`` (no derivative is
  public: central differences of OpenSim's values, h = 1e-6, are stored for the slopes);
* ``calcTendonForceMultiplier`` and ``...Derivative``;
* ``calcTendonForceLengthInverseCurve`` and ``calcTendonForceLengthInverseCurveDerivative(1,
  l̃_T)``, which is dl̃_T/df_T at l̃_T = that inverse.

It also records which out-of-range property values ``finalizeFromProperties`` refuses, and
MTU states of a one-muscle model (``mtu_reference.OneMuscle``, explicit tendon dynamics,
v_MT = 0) for two muscles, each with default and with non-default curve properties:
``equilibrateMuscles`` at a few (l_MT, a), and states with the normalized tendon force set
off equilibrium: fibre length, pennation, fibre velocity, f_V and tendon force; and the same
muscles with ``ignore_tendon_compliance`` (rigid tendon) at set l_MT and v_MT.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import opensim as osim

from mtu_reference import OneMuscle

OUT = (Path(__file__).resolve().parents[2] / "ros2_ws" / "src" / "muscle_model" / "test" / "data"
       / "opensim_degroote_reference.json")
H = 1e-6

PROPERTY_SETS = {
    "default": {},
    "wide_stiff": {"active_force_width_scale": 1.5, "passive_fiber_strain_at_one_norm_force": 0.4,
                   "tendon_strain_at_one_norm_force": 0.033, "fiber_damping": 0.1},
    "narrow_compliant": {"active_force_width_scale": 1.0,
                         "passive_fiber_strain_at_one_norm_force": 0.9,
                         "tendon_strain_at_one_norm_force": 0.1, "fiber_damping": 0.01},
    "no_passive": {"active_force_width_scale": 2.3, "ignore_passive_fiber_force": True},
}
REFUSED = [("active_force_width_scale", 0.99), ("passive_fiber_strain_at_one_norm_force", 0.0),
           ("tendon_strain_at_one_norm_force", -0.01), ("fiber_damping", -0.5)]

L_FIBRE = np.linspace(0.05, 2.5, 50)
V_NORM = np.linspace(-1.6, 1.6, 33)
F_V = np.linspace(-0.4, 2.1, 26)
L_TENDON = np.linspace(0.9, 1.2, 31)
F_TENDON = np.concatenate([[-0.19, -0.1], np.linspace(0.0, 6.0, 25)])


def muscle(props: dict) -> osim.DeGrooteFregly2016Muscle:
    m = osim.DeGrooteFregly2016Muscle()
    m.setName("m")
    for k, v in props.items():
        getattr(m, "set_" + k)(v)
    m.finalizeFromProperties()
    return m


def _floats(xs) -> list[float]:
    return [float(x) for x in xs]


def samples(m) -> dict:
    fv = m.calcForceVelocityMultiplier
    fvi = m.calcForceVelocityInverseCurve
    lt_inv = [m.calcTendonForceLengthInverseCurve(float(f)) for f in F_TENDON]
    return {
        "norm_fiber_length": _floats(L_FIBRE),
        "active_force_length": _floats(
            m.calcActiveForceLengthMultiplier(float(x)) for x in L_FIBRE),
        "active_force_length_derivative": _floats(
            m.calcActiveForceLengthMultiplierDerivative(float(x)) for x in L_FIBRE),
        "passive_force_length": _floats(m.calcPassiveForceMultiplier(float(x)) for x in L_FIBRE),
        "passive_force_length_derivative": _floats(
            m.calcPassiveForceMultiplierDerivative(float(x)) for x in L_FIBRE),
        "norm_fiber_velocity": _floats(V_NORM),
        "force_velocity": _floats(fv(float(v)) for v in V_NORM),
        "force_velocity_central_difference": _floats(
            (fv(float(v) + H) - fv(float(v) - H)) / (2 * H) for v in V_NORM),
        "force_velocity_multiplier": _floats(F_V),
        "force_velocity_inverse": _floats(fvi(float(f)) for f in F_V),
        "force_velocity_inverse_central_difference": _floats(
            (fvi(float(f) + H) - fvi(float(f) - H)) / (2 * H) for f in F_V),
        "norm_tendon_length": _floats(L_TENDON),
        "tendon_force_length": _floats(m.calcTendonForceMultiplier(float(x)) for x in L_TENDON),
        "tendon_force_length_derivative": _floats(
            m.calcTendonForceMultiplierDerivative(float(x)) for x in L_TENDON),
        "norm_tendon_force": _floats(F_TENDON),
        "tendon_force_length_inverse": _floats(lt_inv),
        "tendon_force_length_inverse_derivative": _floats(
            m.calcTendonForceLengthInverseCurveDerivative(1.0, lt) for lt in lt_inv),
    }


def properties(m) -> dict:
    return {"active_force_width_scale": m.get_active_force_width_scale(),
            "passive_fiber_strain_at_one_norm_force":
                m.get_passive_fiber_strain_at_one_norm_force(),
            "tendon_strain_at_one_norm_force": m.get_tendon_strain_at_one_norm_force(),
            "fiber_damping": m.get_fiber_damping(),
            "ignore_passive_fiber_force": bool(m.get_ignore_passive_fiber_force()),
            "max_contraction_velocity": m.get_max_contraction_velocity(),
            "min_norm_fiber_length": m.getMinNormalizedFiberLength(),
            "max_norm_fiber_length": m.getMaxNormalizedFiberLength()}


def refused() -> list[dict]:
    out = []
    for name, value in REFUSED:
        try:
            muscle({name: value})
        except Exception as exc:           # OpenSim raises a RuntimeError with its message
            out.append({"property": name, "value": value,
                        "message": str(exc).strip().splitlines()[-1].strip()})
        else:
            raise SystemExit(f"OpenSim accepted {name} = {value}")
    return out


MTU_MUSCLES = {   # name → F_max, l_opt, l_s, α0, l_MT values (normal and stretched)
    "long_tendon": (500.0, 0.1, 0.2, 0.1, (0.29, 0.305, 0.32)),
    "short_tendon": (300.0, 0.08, 0.05, 0.0, (0.12, 0.13, 0.145)),
}
MTU_PROPERTY_SETS = ("default", "wide_stiff")


def _dgf_factory(props):
    def make(name, f_max, l_opt, l_s, alpha0):
        m = muscle(props)
        m.setName(name)
        m.set_max_isometric_force(f_max)
        m.set_optimal_fiber_length(l_opt)
        m.set_tendon_slack_length(l_s)
        m.set_pennation_angle_at_optimal(alpha0)
        return m
    return make


def mtu_states() -> list[dict]:
    rows = []
    for set_name in MTU_PROPERTY_SETS:
        for name, (f_max, l_opt, l_s, alpha0, l_mts) in MTU_MUSCLES.items():
            one = OneMuscle(_dgf_factory(PROPERTY_SETS[set_name]), f_max, l_opt, l_s, alpha0)
            for l_mt in l_mts:
                for a in (0.05, 0.6, 1.0):
                    for norm_tendon_force in (None, 0.2, 0.9):   # None: equilibrium
                        mus, st = one.set(l_mt, a)
                        if norm_tendon_force is not None:
                            mus.setNormalizedTendonForce(st, norm_tendon_force)
                            one.model.realizeDynamics(st)
                        rows.append({
                            "property_set": set_name, "muscle": name, "max_isometric_force": f_max,
                            "optimal_fiber_length": l_opt, "tendon_slack_length": l_s,
                            "pennation_angle_at_optimal": alpha0, "l_mt": l_mt, "activation": a,
                            "equilibrium": norm_tendon_force is None,
                            "norm_tendon_force": mus.getNormalizedTendonForce(st),
                            "fibre_length": mus.getFiberLength(st),
                            "pennation_angle": mus.getPennationAngle(st),
                            "fibre_velocity": mus.getFiberVelocity(st),
                            "force_velocity_multiplier": mus.getForceVelocityMultiplier(st),
                            "tendon_force": mus.getTendonForce(st)})
    return rows


def rigid_tendon_states() -> list[dict]:
    rows = []
    for set_name in MTU_PROPERTY_SETS:
        for name, (f_max, l_opt, l_s, alpha0, l_mts) in MTU_MUSCLES.items():
            one = OneMuscle(_dgf_factory(PROPERTY_SETS[set_name]), f_max, l_opt, l_s, alpha0,
                            rigid_tendon=True)
            for l_mt in l_mts:
                for v_mt in (-0.6, 0.0, 0.25):
                    mus, st = one.set(l_mt, 0.7)
                    one.coord.setSpeedValue(st, v_mt)
                    one.model.realizeDynamics(st)
                    rows.append({
                        "property_set": set_name, "muscle": name, "max_isometric_force": f_max,
                        "optimal_fiber_length": l_opt, "tendon_slack_length": l_s,
                        "pennation_angle_at_optimal": alpha0, "l_mt": l_mt, "v_mt": v_mt,
                        "activation": 0.7, "fibre_length": mus.getFiberLength(st),
                        "fibre_velocity": mus.getFiberVelocity(st),
                        "force_velocity_multiplier": mus.getForceVelocityMultiplier(st),
                        "tendon_force": mus.getTendonForce(st)})
    return rows


def main() -> None:
    osim.Logger.setLevelString("error")
    sets = {}
    for name, props in PROPERTY_SETS.items():
        m = muscle(props)
        sets[name] = {"properties": properties(m), **samples(m)}
    data = {"opensim_version": osim.GetVersion(), "central_difference_step": H,
            "property_sets": sets, "refused": refused(), "mtu_states": mtu_states(),
            "rigid_tendon_states": rigid_tendon_states()}
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {OUT} ({OUT.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
