"""Reference data of OpenSim 4.6's WeldConstraint closing a loop, for arm_dynamics' constrained
dynamics (:mod:`arm_dynamics.osim_multibody`).

Run with the OpenSim venv (``make opensim-env``), never at run or test time:

    .venv-opensim/bin/python tools/opensim/weld_reference.py

Builds with OpenSim's API, and writes with ``Model.print`` to
``ros2_ws/src/arm_dynamics/test/data/weld_loop.osim`` (the file the tests parse), a model of
two chains of four PinJoints from ground (``l1..l4``, ``r1..r4``; every joint's parent and
child frames PhysicalOffsetFrames with translations and orientations, so the eight axes are
in general position) whose tips are welded by one WeldConstraint ``tip_weld``:
``socket_frame1`` a PhysicalOffsetFrame of the constraint's own ``<frames>`` on ``l4``,
``socket_frame2`` the child frame of joint ``r4j`` (a PhysicalOffsetFrame of the joint's
``<frames>``, on ``r4``). The weld is closed at the pose :data:`Q_CLOSED` (frame 1's offset is
chosen there: X_l4,F1 = X_G,l4⁻¹ X_G,F2); the default values are that pose plus
:data:`DEFAULT_OFFSET`, so ``initSystem`` assembles a non-trivial default pose. 8 pins − 6
weld rows = 2 degrees of freedom. One CoordinateActuator per coordinate (optimal force 1 N m,
its actuation overridden: a torque on the coordinate); gravity −9.80665 m/s² along y.

Then reads that file back and records in ``weld_reference.json`` (with the model's
``assembly_accuracy`` set to :data:`ASSEMBLY_ACCURACY`):

* ``assembled``: ``initSystem``'s pose (the defaults assembled) and, for
  :data:`N_ASSEMBLE` perturbed starts (the defaults + N(0, 0.15²) rad, fixed seed),
  the start and ``Model.assemble``'s pose; each with the weld's position gap (m, ‖p_F2 −
  p_F1‖ in ground) and orientation gap (rad, the angle of R_F1ᵀ R_F2) by OpenSim's frames;
* ``accelerations``: at :data:`N_STATES` random consistent states — a perturbed start
  assembled, speeds random in the null space of the weld's velocity map (the relative
  spatial velocity of F2 and F1, by OpenSim's ``getVelocityInGround``, at unit speeds of
  each coordinate) — and random torques (N(0, 1) N m), ``realizeAcceleration`` and every
  coordinate's ``getAccelerationValue`` (its mobility's entry of ``getUDot``; PinJoints:
  u = q̇, so q̈ = u̇);
* ``forward``: from ``initSystem``'s pose at rest, constant random torques, a
  :data:`DURATION` s ``Manager`` simulation (Runge-Kutta-Merson, accuracy
  :data:`INTEGRATOR_ACCURACY`): the coordinates every 0.1 s and at the end, the weld's gaps;
* ``ik``: :data:`N_IK` poses (perturbed defaults assembled at ``ik_coupler_reference``'s
  ``TRUTH_ACCURACY``), their markers (:data:`MARKERS`, two per body) plus N(0, σ²) noise
  (σ = :data:`IK_NOISE` m), and OpenSim's ``InverseKinematicsSolver`` on them (constraint weight
  ∞: the weld a hard constraint; unit marker weights; accuracy :data:`IK_ACCURACY`), driven as
  ``InverseKinematicsTool::run`` does (``ik_coupler_reference.solve``).

Tests read the JSON with numpy only (``test/test_osim_weld.py``).
"""
from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

import numpy as np
import opensim as osim

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ik_coupler_reference as ikr  # noqa: E402  (its OpenSim IK driver: truth, solve)

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "ros2_ws/src/arm_dynamics/test/data"
OSIM = DATA / "weld_loop.osim"
OUT = DATA / "weld_reference.json"
SEED = 20261226
ASSEMBLY_ACCURACY = 1e-12
INTEGRATOR_ACCURACY = 1e-8
DURATION = 1.0
N_ASSEMBLE = 4
N_STATES = 6
#: (joint, parent, body, coordinate, location in parent, orientation in parent, location in child,
#:  orientation in child, mass centre in the body)
JOINTS = [
    ("l1j", "ground", "l1", "a1", (0.0, 0.0, 0.0), (0.0, 0.3, 0.0), (0.0, 0.12, 0.0), (0.1, 0.0, 0.0), (0.0, -0.1, 0.0)),
    ("l2j", "l1", "l2", "a2", (0.0, -0.25, 0.0), (1.3, 0.2, 0.0), (0.0, 0.1, 0.0), (0.0, 0.0, 0.2), (0.0, -0.1, 0.02)),
    ("l3j", "l2", "l3", "a3", (0.0, -0.22, 0.03), (0.0, 1.4, 0.3), (0.02, 0.1, 0.0), (0.0, 0.2, 0.0), (0.0, -0.08, 0.0)),
    ("l4j", "l3", "l4", "a4", (0.0, -0.2, 0.0), (0.6, 0.0, 0.9), (0.0, 0.08, 0.0), (0.0, 0.0, 0.0), (0.03, -0.06, 0.0)),
    ("r1j", "ground", "r1", "b1", (0.45, 0.0, 0.05), (0.2, -0.4, 0.0), (0.0, 0.12, 0.0), (0.0, 0.0, 0.1), (0.0, -0.12, 0.0)),
    ("r2j", "r1", "r2", "b2", (0.0, -0.26, 0.0), (-1.2, 0.0, 0.3), (0.0, 0.1, 0.0), (0.2, 0.0, 0.0), (0.0, -0.1, 0.0)),
    ("r3j", "r2", "r3", "b3", (0.02, -0.24, 0.0), (0.0, -1.3, 0.0), (0.0, 0.09, 0.02), (0.0, 0.0, -0.3), (0.0, -0.09, 0.01)),
    ("r4j", "r3", "r4", "b4", (0.0, -0.21, 0.0), (0.4, 0.7, -0.5), (-0.05, 0.1, 0.0), (0.3, -0.2, 0.1), (0.0, -0.05, 0.02)),
]
MASSES = {"l1": 1.0, "l2": 0.8, "l3": 0.7, "l4": 0.5, "r1": 1.1, "r2": 0.9, "r3": 0.6, "r4": 0.4}
#: the pose at which the weld closes (rad, coordinate order)
Q_CLOSED = (0.3, -0.5, 0.4, 0.7, -0.2, 0.6, -0.4, 0.5)
#: the default values: Q_CLOSED + this (initSystem assembles them)
DEFAULT_OFFSET = (0.05, -0.04, 0.03, 0.02, -0.03, 0.04, 0.01, -0.05)
#: two markers per body: (name, body, location in the body, m)
MARKERS = [(f"{b}_{k}", b, loc) for b, locs in (
    ("l1", ((0.05, -0.1, 0.02), (-0.03, -0.2, -0.04))), ("l2", ((0.04, -0.1, 0.05), (-0.05, -0.18, -0.02))),
    ("l3", ((0.06, -0.05, 0.03), (-0.02, -0.15, -0.06))), ("l4", ((0.05, -0.1, 0.04), (-0.04, -0.12, -0.03))),
    ("r1", ((0.06, -0.1, 0.03), (-0.04, -0.2, -0.05))), ("r2", ((0.05, -0.15, 0.04), (-0.03, -0.2, -0.06))),
    ("r3", ((-0.06, -0.05, 0.05), (0.05, -0.15, -0.04))), ("r4", ((0.04, -0.05, -0.03), (-0.05, -0.1, 0.04))))
    for k, loc in zip("ab", locs)]
N_IK = 4                      #: IK frames
IK_NOISE = 0.001              #: σ of the marker noise per axis, m
IK_ACCURACY = 1e-10           #: OpenSim IK's accuracy (a tight run)


def _vec3(v) -> list[float]:
    return [float(v.get(k)) for k in range(3)]


def _rotation(frame, state) -> np.ndarray:
    """R_G,frame (3×3) by OpenSim: its columns are the frame's axes expressed in ground."""
    return np.column_stack([_vec3(frame.expressVectorInGround(state, osim.Vec3(*e))) for e in np.eye(3)])


def _xyz_body_fixed(r: np.ndarray) -> tuple[float, float, float]:
    """(a, b, c) with R = Rx(a) Ry(b) Rz(c) (OpenSim's orientation convention)."""
    return (math.atan2(-r[1, 2], r[2, 2]), math.asin(max(-1.0, min(1.0, r[0, 2]))), math.atan2(-r[0, 1], r[0, 0]))


def build() -> None:
    model = osim.Model()
    model.setName("weld_loop")
    bodies = {"ground": model.getGround()}
    joints = {}
    for name, parent, body, coord, pl, po, cl, co, com in JOINTS:
        b = osim.Body(body, MASSES[body], osim.Vec3(*com), osim.Inertia(0.012, 0.008, 0.010, 0.001, -0.0005, 0.0008))
        bodies[body] = b
        model.addBody(b)
        j = osim.PinJoint(name, bodies[parent], osim.Vec3(*pl), osim.Vec3(*po), b, osim.Vec3(*cl), osim.Vec3(*co))
        c = j.updCoordinate()
        c.setName(coord)
        c.setRangeMin(-3.0)
        c.setRangeMax(3.0)
        model.addJoint(j)
        joints[name] = j
    state = model.initSystem()
    cs = model.getCoordinateSet()
    for k, v in enumerate(Q_CLOSED):
        cs.get(k).setValue(state, v, False)
    model.realizePosition(state)
    f2 = joints["r4j"].getChildFrame()
    l4 = bodies["l4"]
    r_l4, p_l4 = _rotation(l4, state), np.array(_vec3(l4.getPositionInGround(state)))
    r_f2, p_f2 = _rotation(f2, state), np.array(_vec3(f2.getPositionInGround(state)))
    r_off = r_l4.T @ r_f2
    p_off = r_l4.T @ (p_f2 - p_l4)
    weld = osim.WeldConstraint("tip_weld", l4, osim.Vec3(*p_off), osim.Vec3(*_xyz_body_fixed(r_off)),
                               bodies["r4"], osim.Vec3(0.0), osim.Vec3(0.0))
    model.addConstraint(weld)
    weld.connectSocket_frame2(f2)
    for k, (v, d) in enumerate(zip(Q_CLOSED, DEFAULT_OFFSET)):
        cs.get(k).setDefaultValue(v + d)
    for k in range(cs.getSize()):
        act = osim.CoordinateActuator(cs.get(k).getName())
        act.setName(f"act_{cs.get(k).getName()}")
        act.setOptimalForce(1.0)
        act.setMinControl(-math.inf)
        act.setMaxControl(math.inf)
        model.addForce(act)
    for name, body, loc in MARKERS:
        model.addMarker(osim.Marker(name, bodies[body], osim.Vec3(*loc)))
    model.finalizeConnections()
    model.printToXML(str(OSIM))


def weld_gaps(model: osim.Model, state) -> tuple[float, float]:
    """(‖p_F2 − p_F1‖ m, angle of R_F1ᵀ R_F2 rad) of the weld, by OpenSim's frames."""
    w = osim.WeldConstraint.safeDownCast(model.getConstraintSet().get("tip_weld"))
    f1, f2 = w.getFrame1(), w.getFrame2()
    dp = np.array(_vec3(f2.getPositionInGround(state))) - np.array(_vec3(f1.getPositionInGround(state)))
    r = _rotation(f1, state).T @ _rotation(f2, state)
    c = max(-1.0, min(1.0, (np.trace(r) - 1.0) / 2.0))
    s = 0.5 * np.linalg.norm([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return float(np.linalg.norm(dp)), float(math.atan2(s, c))


def velocity_map(model: osim.Model, state, coords) -> np.ndarray:
    """The 6×n map u → (ω_F2 − ω_F1, v_F2 − v_F1) in ground, by OpenSim at unit speeds."""
    w = osim.WeldConstraint.safeDownCast(model.getConstraintSet().get("tip_weld"))
    f1, f2 = w.getFrame1(), w.getFrame2()
    cols = []
    for k in range(len(coords)):
        for i, c in enumerate(coords):
            c.setSpeedValue(state, 1.0 if i == k else 0.0)
        model.realizeVelocity(state)
        v1, v2 = f1.getVelocityInGround(state), f2.getVelocityInGround(state)
        cols.append(np.array(_vec3(v2.get(0)) + _vec3(v2.get(1))) - np.array(_vec3(v1.get(0)) + _vec3(v1.get(1))))
    for c in coords:
        c.setSpeedValue(state, 0.0)
    return np.column_stack(cols)


def main() -> None:
    osim.Logger.setLevelString("warn")
    build()
    rng = np.random.default_rng(SEED)
    model = osim.Model(str(OSIM))
    model.set_assembly_accuracy(ASSEMBLY_ACCURACY)
    state = model.initSystem()
    cs = model.getCoordinateSet()
    coords = [cs.get(i) for i in range(cs.getSize())]
    names = [c.getName() for c in coords]
    acts = [osim.CoordinateActuator.safeDownCast(model.getForceSet().get(f"act_{n}")) for n in names]
    for a in acts:
        a.overrideActuation(state, True)
        a.setOverrideActuation(state, 0.0)
    default = [float(c.getDefaultValue()) for c in coords]
    model.realizePosition(state)
    init = [float(c.getValue(state)) for c in coords]
    data = {"opensim_version": osim.GetVersion(), "generator": "tools/opensim/weld_reference.py", "seed": SEED,
            "file": str(OSIM.relative_to(ROOT)), "coordinates": names, "assembly_accuracy": ASSEMBLY_ACCURACY,
            "integrator_accuracy": INTEGRATOR_ACCURACY, "q_closed": list(Q_CLOSED), "default": default}
    data["init_system"] = {"q": init, "gaps": weld_gaps(model, state)}

    def assemble_from(start):
        for c, v in zip(coords, start):
            c.setValue(state, float(v), False)
        model.assemble(state)
        model.realizePosition(state)
        return [float(c.getValue(state)) for c in coords]

    assembled = []
    for _ in range(N_ASSEMBLE):
        start = np.array(default) + rng.normal(0.0, 0.15, len(coords))
        q = assemble_from(start)
        assembled.append({"start": start.tolist(), "q": q, "gaps": weld_gaps(model, state)})
    data["assembled"] = assembled

    states = []
    for _ in range(N_STATES):
        start = np.array(default) + rng.normal(0.0, 0.3, len(coords))
        q = assemble_from(start)
        a = velocity_map(model, state, coords)
        _, sv, vt = np.linalg.svd(a)
        null = vt[int(np.sum(sv > 1e-10 * sv[0])):]
        u = null.T @ rng.standard_normal(null.shape[0])
        for c, v in zip(coords, u):
            c.setSpeedValue(state, float(v))
        tau = rng.standard_normal(len(coords))
        for ac, t in zip(acts, tau):
            ac.setOverrideActuation(state, float(t))
        model.realizeAcceleration(state)
        qdd = [float(c.getAccelerationValue(state)) for c in coords]
        states.append({"q": q, "qdot": u.tolist(), "tau": tau.tolist(), "qddot": qdd,
                       "gaps": weld_gaps(model, state), "velocity_gap": float(np.linalg.norm(a @ u))})
        for ac in acts:
            ac.setOverrideActuation(state, 0.0)
        for c in coords:
            c.setSpeedValue(state, 0.0)
    data["accelerations"] = states

    # forward: initSystem's pose at rest, constant torques
    tau = 0.5 * rng.standard_normal(len(coords))
    state = model.initSystem()
    for ac, t in zip(acts, tau):
        ac.overrideActuation(state, True)
        ac.setOverrideActuation(state, float(t))
    q0 = [float(c.getValue(state)) for c in coords]
    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(INTEGRATOR_ACCURACY)
    state.setTime(0.0)
    manager.initialize(state)
    samples = []
    for k in range(1, 11):
        state = manager.integrate(DURATION * k / 10)
        model.realizePosition(state)
        samples.append({"t": float(state.getTime()), "q": [float(c.getValue(state)) for c in coords],
                        "qdot": [float(c.getSpeedValue(state)) for c in coords], "gaps": weld_gaps(model, state)})
    data["forward"] = {"q0": q0, "tau": tau.tolist(), "duration": DURATION, "samples": samples}

    # IK: markers of assembled poses (accuracy ikr.TRUTH_ACCURACY) + noise, OpenSim's IK at IK_ACCURACY
    given = [dict(zip(names, (np.array(default) + rng.normal(0.0, 0.1, len(names))).tolist())) for _ in range(N_IK)]
    poses, exact = ikr.truth(OSIM, MARKERS, given)
    observed = exact + rng.normal(0.0, IK_NOISE, exact.shape)
    frames = ikr.solve(observed, IK_ACCURACY, OSIM, MARKERS, {})
    data["ik"] = {"markers": [m[0] for m in MARKERS], "noise": IK_NOISE, "accuracy": IK_ACCURACY,
                  "truth_accuracy": ikr.TRUTH_ACCURACY, "true": [p["values"] for p in poses],
                  "exact_markers": exact.tolist(), "observed": observed.tolist(),
                  "solution": [f["values"] for f in frames],
                  "marker_error": [f["marker_error"] for f in frames]}
    OUT.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)}: init gaps {data['init_system']['gaps']}, "
          f"max assembled gaps {max(max(a['gaps']) for a in assembled):.3g}, "
          f"end gaps {samples[-1]['gaps']}")


if __name__ == "__main__":
    main()
    os._exit(0)      # skip interpreter teardown: OpenSim objects shared between owners
