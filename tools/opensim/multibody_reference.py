"""Reference rigid-body dynamics from OpenSim 4.6 for the tests of arm_dynamics.osim_multibody.

Run with the OpenSim venv (``make opensim-env``), never at run or test time:

    .venv-opensim/bin/python tools/opensim/multibody_reference.py

Models: the TSM (``models/tsm-shoulder/TSM_subject_noWeight.osim``) and the joint-type models
``ros2_ws/src/arm_dynamics/test/data/joints/*.osim``. Every force of the model is removed
(muscles off: ``ForceSet`` emptied) and one ``CoordinateActuator`` per coordinate added, its
actuation overridden (``ScalarActuator::setOverrideActuation``, N m or N per unit of the
coordinate's *mobility*). For the open-chain data the TSM's AC PointConstraint is disabled
(``isEnforced`` false).

Simbody's generalized speeds u are not q̇ for a Ball / Ellipsoid / Free mobilizer (the
ScapulothoracicJoint uses an Ellipsoid): q̇ = N(q) u. Every number here is converted to the
q̇ convention of the plant (forces conjugate to q̇) with N from ``multiplyByN``:
τ_q = N⁻ᵀ τ_u, M_q = N⁻ᵀ M_u N⁻¹, u = N⁻¹ q̇, and q̈ is Simbody's ``getQDotDot``
(= N u̇ + Ṅ u). Coordinates map onto state q entries by perturbing each one (found by perturbing each value
and speed). Recorded in ``ros2_ws/src/arm_dynamics/test/data/multibody_reference.json`` per
model, at :data:`N_POSES` random poses (each coordinate uniform in its range, ±1 where the
range is wider than 20):

* ``gravity``: τ_q holding the pose static (``InverseDynamicsSolver`` at u = u̇ = 0, no
  actuation);
* ``mass_matrix``: M_q (``SimbodyMatterSubsystem::calcM``);
* ``forward``: q̈ at random q̇ (normal, 1 rad/s or m/s) and τ_q (normal, 1 N m or N);
* ``markers``: marker positions in ground (the TSM's).

``coupled_forward``: ``couplers.osim`` (the CoordinateCouplerConstraints of
``coupler_reference.py``: chains, a spline, a polynomial translation, a function of two
coordinates) with its couplers enforced: q̈ of every coordinate at random free coordinates
(uniform ±0.5), the dependent ones and their speeds set from the couplers by OpenSim's own
functions and derivatives, and random τ on every coordinate. The coupler of two independent
coordinates (a MultivariatePolynomialFunction) is disabled there (listed in ``disabled``):
OpenSim 4.6's MultivariatePolynomialFunction has derivatives of order 1 only, and the
acceleration-level constraint Simbody builds from it is not the second time derivative of its
position constraint (its q̈ violate q̈_m = ∇f·q̈ + q̇ᵀ∇²f q̇ by up to ~1 rad/s² here), which
the plant does use.

And for the TSM with the AC constraint enforced, ``assembled``: OpenSim's ``Model::assemble``
of the default pose, with every coordinate free and with the six ``ground_thorax_*`` locked
(``Coordinate::setLocked``), the coordinates it found and the AC gap there.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import opensim as osim

ROOT = Path(__file__).resolve().parents[2]
TSM = ROOT / "models/tsm-shoulder/TSM_subject_noWeight.osim"
JOINTS = ROOT / "ros2_ws/src/arm_dynamics/test/data/joints"
OUT = ROOT / "ros2_ws/src/arm_dynamics/test/data/multibody_reference.json"
COUPLERS = ROOT / "ros2_ws/src/arm_dynamics/test/data/couplers.osim"
N_POSES = 8
SEED = 20261223
THORAX = ["ground_thorax_rot_x", "ground_thorax_rot_y", "ground_thorax_rot_z",
          "ground_thorax_tx", "ground_thorax_ty", "ground_thorax_tz"]


def _vec(values) -> osim.Vector:
    v = osim.Vector(len(values), 0.0)
    for i, x in enumerate(values):
        v.set(i, float(x))
    return v


def _np(v) -> np.ndarray:
    return np.array([v.get(i) for i in range(v.size())])


def _prepare(path: Path, enforce_ac: bool, multivariate_couplers: bool = True):
    """(model, state, coordinates, actuators) with the forces removed and an overridden
    CoordinateActuator per coordinate."""
    model = osim.Model(str(path))
    model.updForceSet().clearAndDestroy()
    cs = model.getCoordinateSet()
    names = [cs.get(i).getName() for i in range(cs.getSize())]
    for n in names:
        act = osim.CoordinateActuator(n)
        act.setName(f"act_{n}")
        act.setOptimalForce(1.0)
        act.setMinControl(-np.inf)
        act.setMaxControl(np.inf)
        model.addForce(act)
    cons = model.updConstraintSet()
    for i in range(cons.getSize()):
        if cons.get(i).getConcreteClassName() == "PointConstraint":
            cons.get(i).set_isEnforced(enforce_ac)
        cc = osim.CoordinateCouplerConstraint.safeDownCast(cons.get(i))
        if cc is not None and not multivariate_couplers and cc.getIndependentCoordinateNames().getSize() > 1:
            cc.set_isEnforced(False)
    state = model.initSystem()
    coords = [model.getCoordinateSet().get(n) for n in names]
    acts = [osim.CoordinateActuator.safeDownCast(model.getForceSet().get(f"act_{n}")) for n in names]
    for a in acts:
        a.overrideActuation(state, True)
        a.setOverrideActuation(state, 0.0)
    return model, state, coords, acts


def _indices(model, state, coords) -> tuple[list[int], list[int]]:
    """The state q entry and u entry of each coordinate (found by perturbing its value and
    its speed; Simbody may hold an unused q slot, e.g. the TSM's 18 q for 17 u)."""
    qi, ui = [], []
    for c in coords:
        q0 = _np(state.getQ())
        v = c.getValue(state)
        c.setValue(state, v + 0.125, False)
        d = np.flatnonzero(_np(state.getQ()) != q0)
        c.setValue(state, v, False)
        assert d.size == 1, (c.getName(), d)
        qi.append(int(d[0]))
        u0 = _np(state.getU())
        c.setSpeedValue(state, 0.5)
        d = np.flatnonzero(_np(state.getU()) != u0)
        c.setSpeedValue(state, 0.0)
        assert d.size == 1, (c.getName(), d)
        ui.append(int(d[0]))
    assert state.getNU() == len(coords) and sorted(ui) == list(range(len(coords)))
    return qi, ui


def _set_pose(model, state, coords, q) -> None:
    for c, v in zip(coords, q):
        c.setValue(state, float(v), False)
    state.setU(osim.Vector(state.getNU(), 0.0))
    model.realizePosition(state)


def _n_matrix(model, state, qi, ui) -> np.ndarray:
    """N (q̇ = N u) in coordinate order (rows the coordinates' q, columns their u)."""
    matter = model.getMatterSubsystem()
    nu, nq = state.getNU(), state.getNQ()
    out = np.zeros((nq, nu))
    for k in range(nu):
        e = np.zeros(nu)
        e[k] = 1.0
        res = osim.Vector(nq, 0.0)
        matter.multiplyByN(state, False, _vec(e), res)
        out[:, k] = _np(res)
    assert not np.any(np.delete(out, qi, axis=0)), "an unused q slot moves"
    return out[np.ix_(qi, ui)]


def _sample(coords, rng) -> np.ndarray:
    q = []
    for c in coords:
        lo, hi = c.getRangeMin(), c.getRangeMax()
        q.append(rng.uniform(lo, hi) if hi - lo <= 20.0 else rng.uniform(-1.0, 1.0))
    return np.array(q)


def _dynamics(path: Path, rng, markers: bool) -> dict:
    model, state, coords, acts = _prepare(path, enforce_ac=False)
    qi, ui = _indices(model, state, coords)
    inv = np.argsort(ui)
    matter = model.getMatterSubsystem()
    ids = osim.InverseDynamicsSolver(model)
    n = len(coords)
    poses = []
    for _ in range(N_POSES):
        q = _sample(coords, rng)
        _set_pose(model, state, coords, q)
        nm = _n_matrix(model, state, qi, ui)
        nmi = np.linalg.inv(nm)
        for a in acts:
            a.setOverrideActuation(state, 0.0)
        model.realizeVelocity(state)
        tau_u = _np(ids.solve(state, osim.Vector(n, 0.0)))[ui]
        gravity = nmi.T @ tau_u
        mm = osim.Matrix()
        matter.calcM(state, mm)
        m_u = np.array([[mm.get(i, j) for j in range(n)] for i in range(n)])[np.ix_(ui, ui)]
        m_q = nmi.T @ m_u @ nmi
        entry = {"q": q.tolist(), "gravity": gravity.tolist(), "mass_matrix": m_q.tolist(),
                 "N": nm.tolist()}
        if markers:
            ms = model.getMarkerSet()
            entry["markers"] = {ms.get(i).getName(): [ms.get(i).getLocationInGround(state).get(k) for k in range(3)]
                                for i in range(ms.getSize())}
        qd = rng.standard_normal(n)
        tau_q = rng.standard_normal(n)
        u = nmi @ qd
        state.setU(_vec(u[inv]))
        tau_u = nm.T @ tau_q
        for a, t in zip(acts, tau_u):
            a.setOverrideActuation(state, float(t))
        model.realizeAcceleration(state)
        qdd = _np(state.getQDotDot())[qi]
        back = _np(state.getQDot())[qi]
        assert np.allclose(back, qd, atol=1e-12), (back, qd)
        entry["forward"] = {"qdot": qd.tolist(), "tau": tau_q.tolist(), "qddot": qdd.tolist()}
        poses.append(entry)
        state.setU(osim.Vector(n, 0.0))
    return {"coordinates": [c.getName() for c in coords], "poses": poses}


def _ac_gap(model, state) -> list[float]:
    ac = osim.PointConstraint.safeDownCast(model.getConstraintSet().get("AC"))
    b1 = osim.PhysicalFrame.safeDownCast(ac.getConnectee("body_1"))
    b2 = osim.PhysicalFrame.safeDownCast(ac.getConnectee("body_2"))
    p1 = b1.findStationLocationInGround(state, ac.get_location_body_1())
    p2 = b2.findStationLocationInGround(state, ac.get_location_body_2())
    return [float(p2.get(i) - p1.get(i)) for i in range(3)]


def _assembled(locked: list[str]) -> dict:
    model = osim.Model(str(TSM))
    state = model.initSystem()
    cs = model.getCoordinateSet()
    coords = [cs.get(i) for i in range(cs.getSize())]
    for c in coords:
        c.setValue(state, c.getDefaultValue(), False)
        if c.getName() in locked:
            c.setLocked(state, True)
    model.assemble(state)
    model.realizePosition(state)
    return {"locked": locked, "q": {c.getName(): float(c.getValue(state)) for c in coords},
            "ac_gap": _ac_gap(model, state), "assembly_accuracy": float(model.get_assembly_accuracy())}


def _names(cc) -> list[str]:
    a = cc.getIndependentCoordinateNames()
    return [a.get(i) for i in range(a.getSize())]


def _coupler_value(cc, values: dict[str, float]) -> tuple[float, dict[str, float]]:
    """scale·f(q_independent) and its partial derivatives, by OpenSim's own Function."""
    names = _names(cc)
    x = _vec([values[n] for n in names])
    f = cc.getFunction()
    scale = osim.PropertyHelper.getValueDouble(cc.getPropertyByName("scale_factor"))
    grads = {}
    for k, n in enumerate(names):
        comps = osim.StdVectorInt()
        comps.append(k)
        grads[n] = scale * f.calcDerivative(comps, x)
    return scale * f.calcValue(x), grads


def _coupled_forward(path: Path, rng) -> dict:
    """q̈ of every coordinate of a model with CoordinateCouplerConstraints (all its joints
    FunctionBased, u = q̇) at poses where the free coordinates are random and the dependent
    ones set from the couplers (OpenSim's functions, in dependency order), the dependent speeds
    from their derivatives, and random τ on every coordinate (dependent ones included)."""
    model, state, coords, acts = _prepare(path, enforce_ac=False, multivariate_couplers=False)
    qi, ui = _indices(model, state, coords)
    names = [c.getName() for c in coords]
    cons = model.getConstraintSet()
    couplers = [osim.CoordinateCouplerConstraint.safeDownCast(cons.get(i)) for i in range(cons.getSize())]
    couplers = [c for c in couplers if c is not None and c.get_isEnforced()]
    dependent = {c.getDependentCoordinateName() for c in couplers}
    poses = []
    for _ in range(N_POSES):
        q = {n: (float(rng.uniform(-0.5, 0.5)) if n not in dependent else 0.0) for n in names}
        qd = {n: (float(rng.standard_normal()) if n not in dependent else 0.0) for n in names}
        pending = list(couplers)
        while pending:                   # dependency order: a coupler once its inputs are set
            for c in list(pending):
                ind = _names(c)
                if any(i in dependent and i in {p.getDependentCoordinateName() for p in pending} for i in ind):
                    continue
                v, g = _coupler_value(c, q)
                q[c.getDependentCoordinateName()] = v
                qd[c.getDependentCoordinateName()] = sum(g[i] * qd[i] for i in ind)
                pending.remove(c)
        for c in coords:
            c.setValue(state, q[c.getName()], False)
        model.realizePosition(state)
        for c in coords:
            c.setSpeedValue(state, qd[c.getName()])
        tau = rng.standard_normal(len(coords))
        for a, t in zip(acts, tau):
            a.setOverrideActuation(state, float(t))
        model.realizeAcceleration(state)
        qdd = _np(state.getQDotDot())[qi]
        poses.append({"q": [q[n] for n in names], "qdot": [qd[n] for n in names], "tau": tau.tolist(),
                      "qddot": qdd.tolist()})
    disabled = [cons.get(i).getName() for i in range(cons.getSize()) if not cons.get(i).get_isEnforced()]
    return {"coordinates": names, "dependent": sorted(dependent), "disabled": disabled, "poses": poses}


def main() -> None:
    rng = np.random.default_rng(SEED)
    data = {"opensim_version": osim.GetVersion(), "generator": "tools/opensim/multibody_reference.py",
            "seed": SEED, "convention": "q-dot: tau_q = N^-T tau_u, M_q = N^-T M_u N^-1, qddot = Simbody QDotDot",
            "models": {}}
    data["models"]["tsm"] = dict(_dynamics(TSM, rng, True), file=str(TSM.relative_to(ROOT)))
    for path in sorted(JOINTS.glob("*.osim")):
        data["models"][path.stem] = dict(_dynamics(path, rng, False), file=str(path.relative_to(ROOT)))
    data["coupled_forward"] = dict(_coupled_forward(COUPLERS, rng), file=str(COUPLERS.relative_to(ROOT)))
    data["assembled"] = {"free": _assembled([]), "thorax_locked": _assembled(THORAX)}
    OUT.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)}: {len(data['models'])} models")


if __name__ == "__main__":
    main()
