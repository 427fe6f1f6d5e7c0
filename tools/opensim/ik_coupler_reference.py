"""Reference data of OpenSim 4.6's inverse kinematics on a model with CoordinateCouplerConstraints.

Run with the OpenSim venv (``make opensim-env``), never at run or test time:

    .venv-opensim/bin/python tools/opensim/ik_coupler_reference.py

Reads ``ros2_ws/src/arm_dynamics/test/data/couplers.osim`` (made by
``tools/opensim/coupler_reference.py``: free ``a``, ``e``; ``b`` = spline(a), ``c`` =
0.8·lin(b) (a chain), ``s`` = poly(a), ``m`` = poly(a, e) (a MultivariatePolynomialFunction);
``d`` coupled to ``e`` by a coupler that is not enforced, so free), adds two markers on each of
its seven bodies with OpenSim's API and writes the model with ``Model.print`` to
``couplers_markers.osim`` (the file the tests parse). Then records in
``ik_coupler_reference.json``:

* ``true``: a smooth trajectory of the free coordinates (``a``, ``e``, ``d``, inside their
  ranges and the spline's knots) at ``N_FRAMES`` frames, each pose assembled by
  ``Model.assemble`` at ``assembly_accuracy`` 1e-13 (the couplers resolved), every
  coordinate's value and every marker's location in ground;
* ``observed``: those marker locations plus Gaussian noise (σ = ``NOISE`` m per axis, a fixed
  seed), and the marker weights (``WEIGHTS``: not all 1);
* ``solutions``: OpenSim's ``InverseKinematicsSolver`` on ``observed`` (a ``MarkersReference``
  from a ``TimeSeriesTableVec3``, no coordinate tasks, constraint weight ∞, so the couplers
  are hard constraints) run as ``InverseKinematicsTool::run`` does — the default pose from
  ``initSystem``, ``assemble`` at the first frame, ``track`` at each later one — at accuracy
  1e-5 (the tool's default) and again at ``TIGHT_ACCURACY`` (how far the default accuracy is
  from the optimum): per frame every coordinate's value, every marker's error (m), and the
  couplers' residuals q_dep − scale·f(q_indep) evaluated by OpenSim's own functions.

Then the same for a second model built here, ``loop_couplers_markers.osim`` →
``ik_loop_coupler_reference.json``: two chains of four and three one-axis CustomJoints from
ground whose tips a PointConstraint joins (closed at the zero pose), ``p2`` = SimmSpline(``p1``)
in one chain and ``q3`` = 0.5·``q1`` in the other (5 independent coordinates, 2 left by the
loop), two markers per body, the generating poses closed by ``Model.assemble`` from guesses
(:func:`loop_trajectory`); each record also carries the PointConstraint's gap ‖p₂ − p₁‖ (m).

No coordinate is clamped in the models (OpenSim 4.6's default), so OpenSim's IK has no bounds;
the trajectory stays inside the ranges, so the project's bounded IK has none active either.
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

import sys

import numpy as np
import opensim as osim

sys.path.insert(0, str(Path(__file__).resolve().parent))
import coupler_reference as cr  # noqa: E402  (its model-building helpers)

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "ros2_ws/src/arm_dynamics/test/data"
SOURCE = DATA / "couplers.osim"
OSIM = DATA / "couplers_markers.osim"
OUT = DATA / "ik_coupler_reference.json"
SEED = 20261223
N_FRAMES = 10
NOISE = 0.001                 #: σ of the marker noise per axis, m
ACCURACIES = (1e-5, 1e-10)    #: the InverseKinematicsTool default, and a tight run
TRUTH_ACCURACY = 1e-13        #: assembly accuracy of the generating poses
#: markers: (name, body, location in the body, m)
MARKERS = [
    ("b1_lat", "b1", (0.06, -0.10, 0.02)), ("b1_dist", "b1", (-0.03, -0.28, -0.04)),
    ("b2_lat", "b2", (0.05, -0.08, 0.03)), ("b2_dist", "b2", (-0.02, -0.22, -0.05)),
    ("b3_lat", "b3", (0.07, -0.05, 0.00)), ("b3_dist", "b3", (0.00, -0.18, 0.06)),
    ("b4_a", "b4", (0.04, -0.03, 0.05)), ("b4_b", "b4", (-0.05, -0.06, -0.02)),
    ("b5_a", "b5", (0.08, 0.12, 0.02)), ("b5_b", "b5", (-0.04, 0.18, -0.03)),
    ("b6_a", "b6", (0.05, 0.08, 0.04)), ("b6_b", "b6", (-0.03, 0.12, -0.05)),
    ("b7_a", "b7", (0.09, 0.02, 0.01)), ("b7_b", "b7", (-0.02, -0.03, 0.08)),
]
#: IK weight per marker (the rest 1)
WEIGHTS = {"b1_dist": 2.0, "b3_lat": 0.5, "b6_b": 3.0}
FREE = ("a", "e", "d")

# ---- the loop model: two chains from ground whose tips a PointConstraint joins, one coupler in each
LOOP_OSIM = DATA / "loop_couplers_markers.osim"
LOOP_OUT = DATA / "ik_loop_coupler_reference.json"
LOOP_SEED = 20261224
#: (joint, parent, body, coordinate, axis, location in parent, body's mass centre)
LOOP_JOINTS = [
    ("l1j", "ground", "l1", "p1", (0, 0, 1), (0.0, 0.0, 0.0), (0.0, -0.15, 0.0)),
    ("l2j", "l1", "l2", "p2", (1, 0, 0), (0.0, -0.3, 0.0), (0.0, -0.15, 0.0)),
    ("l3j", "l2", "l3", "p3", (0, 1, 0), (0.0, -0.3, 0.0), (0.0, -0.1, 0.0)),
    ("l4j", "l3", "l4", "p4", (0, 0, 1), (0.0, -0.2, 0.0), (0.0, -0.1, 0.0)),
    ("r1j", "ground", "r1", "q1", (0, 0, 1), (0.5, 0.0, 0.0), (0.0, -0.2, 0.0)),
    ("r2j", "r1", "r2", "q2", (1, 0, 0), (0.0, -0.4, 0.0), (0.0, -0.2, 0.0)),
    ("r3j", "r2", "r3", "q3", (0, 1, 0), (0.0, -0.4, 0.0), (-0.25, -0.1, 0.0)),
]
#: the tips: (0, −0.2, 0) in l4 and (−0.5, −0.2, 0) in r3 meet at the zero pose
LOOP_TIPS = (("l4", (0.0, -0.2, 0.0)), ("r3", (-0.5, -0.2, 0.0)))
LOOP_MARKERS = [(f"{b}_{k}", b, loc) for b, locs in (
    ("l1", ((0.05, -0.1, 0.02), (-0.03, -0.25, -0.04))), ("l2", ((0.04, -0.1, 0.05), (-0.05, -0.2, -0.02))),
    ("l3", ((0.06, -0.05, 0.03), (-0.02, -0.15, -0.06))), ("l4", ((0.05, -0.1, 0.04), (-0.04, -0.15, -0.03))),
    ("r1", ((0.06, -0.2, 0.03), (-0.04, -0.35, -0.05))), ("r2", ((0.05, -0.15, 0.04), (-0.03, -0.3, -0.06))),
    ("r3", ((-0.1, -0.05, 0.05), (-0.35, -0.15, -0.04)))) for k, loc in zip("ab", locs)]
LOOP_WEIGHTS = {"l2_b": 2.0, "r1_a": 0.5}


def loop_trajectory() -> list[dict[str, float]]:
    """Guesses of the free coordinates per frame, near the zero pose (assembly closes the loop)."""
    out = []
    for k in range(N_FRAMES):
        t = k / (N_FRAMES - 1)
        out.append({"p1": 0.25 * math.sin(3.0 * t), "p3": 0.2 * math.sin(2.0 * t + 0.5), "p4": -0.3 + 0.5 * t,
                    "q1": 0.15 * math.cos(2.5 * t), "q2": 0.2 * t - 0.1})
    return out


def build_loop() -> None:
    """p2 = spline(p1) (SimmSpline), q3 = 0.5·q1 (LinearFunction); the PointConstraint joins the
    tips; two markers per body."""
    model = osim.Model()
    model.setName("loop_couplers")
    bodies = {"ground": model.getGround()}
    joints = []
    for name, parent, body, coord, axis, loc, com in LOOP_JOINTS:
        bodies[body] = osim.Body(body, 1.0, osim.Vec3(*com), osim.Inertia(0.01, 0.01, 0.01, 0.0, 0.0, 0.0))
        model.addBody(bodies[body])
        j = cr.custom_joint(name, bodies[parent], bodies[body], coord, "rotation", axis, loc, (0.0, 0.0, 0.0),
                            (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        model.addJoint(j)
        joints.append(j)
    for j, (_, _, _, coord, _, _, _) in zip(joints, LOOP_JOINTS):
        c = j.upd_coordinates(0)
        c.setName(coord)
        c.setRangeMin(-1.5)
        c.setRangeMax(1.5)
    model.addConstraint(cr.coupler("p2_of_p1", ["p1"], "p2", cr._spline([-1.0, -0.4, 0.0, 0.5, 1.0],
                                                                        [-0.5, -0.25, 0.0, 0.3, 0.45])))
    model.addConstraint(cr.coupler("q3_of_q1", ["q1"], "q3", osim.LinearFunction(0.5, 0.0)))
    (b1, l1), (b2, l2) = LOOP_TIPS
    model.addConstraint(osim.PointConstraint(bodies[b1], osim.Vec3(*l1), bodies[b2], osim.Vec3(*l2)))
    for name, body, loc in LOOP_MARKERS:
        model.addMarker(osim.Marker(name, bodies[body], osim.Vec3(*loc)))
    model.finalizeConnections()
    model.printToXML(str(LOOP_OSIM))


def point_constraint_gaps(model: osim.Model, state) -> dict[str, float]:
    """‖p₂ − p₁‖ (m) of every enforced PointConstraint."""
    out = {}
    for i in range(model.getConstraintSet().getSize()):
        pc = osim.PointConstraint.safeDownCast(model.getConstraintSet().get(i))
        if pc is None or not pc.get_isEnforced():
            continue
        b1, b2 = (osim.PhysicalFrame.safeDownCast(pc.getSocket(f"body_{k}").getConnecteeAsObject()) for k in (1, 2))
        p1 = b1.findStationLocationInGround(state, pc.get_location_body_1())
        p2 = b2.findStationLocationInGround(state, pc.get_location_body_2())
        out[pc.getName()] = float(math.sqrt(sum((p2.get(k) - p1.get(k)) ** 2 for k in range(3))))
    return out


def trajectory() -> list[dict[str, float]]:
    """The free coordinates per frame: smooth, inside the ranges (a within the spline's knots)."""
    out = []
    for k in range(N_FRAMES):
        t = k / (N_FRAMES - 1)
        out.append({"a": -0.9 + 1.7 * t + 0.1 * math.sin(5.0 * t),
                    "e": 0.7 * math.sin(2.5 * t + 0.3),
                    "d": -1.1 + 2.0 * t ** 2})
    return out


def build() -> None:
    model = osim.Model(str(SOURCE))
    for name, body, loc in MARKERS:
        model.addMarker(osim.Marker(name, model.getBodySet().get(body), osim.Vec3(*loc)))
    model.finalizeConnections()
    model.printToXML(str(OSIM))


def coordinate_names(model: osim.Model) -> list[str]:
    cs = model.getCoordinateSet()
    return [cs.get(i).getName() for i in range(cs.getSize())]


def values(model: osim.Model, state) -> dict[str, float]:
    cs = model.getCoordinateSet()
    return {n: float(cs.get(n).getValue(state)) for n in coordinate_names(model)}


def coupler_residuals(model: osim.Model, state) -> dict[str, float]:
    """q_dep − scale·f(q_indep) of every enforced coupler, by OpenSim's functions."""
    cs = model.getCoordinateSet()
    out = {}
    for i in range(model.getConstraintSet().getSize()):
        cc = osim.CoordinateCouplerConstraint.safeDownCast(model.getConstraintSet().get(i))
        if cc is None or not cc.get_isEnforced():
            continue
        names = cc.getIndependentCoordinateNames()
        x = osim.Vector(names.getSize(), 0.0)
        for k in range(names.getSize()):
            x.set(k, cs.get(names.get(k)).getValue(state))
        scale = float(cc.getPropertyByName("scale_factor").toString())
        dep = cs.get(cc.getDependentCoordinateName()).getValue(state)
        out[cc.getName()] = float(dep - scale * cc.getFunction().calcValue(x))
    return out


def truth(path: Path = OSIM, markers: list = MARKERS, poses_given: list | None = None) -> tuple[list[dict], np.ndarray]:
    """The assembled poses (values, coupler residuals) and marker locations (T, n, 3) of the
    given free coordinates (default :func:`trajectory`) at ``TRUTH_ACCURACY``."""
    model = osim.Model(str(path))
    model.set_assembly_accuracy(TRUTH_ACCURACY)
    state = model.initSystem()
    cs = model.getCoordinateSet()
    names = coordinate_names(model)
    poses, locations = [], []
    for given in trajectory() if poses_given is None else poses_given:
        for n in names:
            cs.get(n).setValue(state, given.get(n, 0.0), False)
        model.assemble(state)
        model.realizePosition(state)
        poses.append({"given": given, "values": values(model, state),
                      "coupler_residuals": coupler_residuals(model, state),
                      "point_constraint_gaps": point_constraint_gaps(model, state)})
        ms = model.getMarkerSet()
        locations.append([[ms.get(name).getLocationInGround(state).get(j) for j in range(3)]
                          for name, _, _ in markers])
    return poses, np.array(locations)


def solve(observed: np.ndarray, accuracy: float, path: Path = OSIM, markers: list = MARKERS,
          weights_of: dict = WEIGHTS) -> list[dict]:
    """OpenSim's IK on ``observed`` (T, n_markers, 3) as InverseKinematicsTool::run drives it."""
    model = osim.Model(str(path))
    state = model.initSystem()
    table = osim.TimeSeriesTableVec3()
    labels = osim.StdVectorString()
    for name, _, _ in markers:
        labels.append(name)
    table.setColumnLabels(labels)
    times = [0.01 * k for k in range(len(observed))]
    for t, frame in zip(times, observed):
        row = osim.RowVectorVec3(len(markers))
        for j, x in enumerate(frame):
            row[j] = osim.Vec3(*[float(v) for v in x])
        table.appendRow(t, row)
    table.addTableMetaDataString("Units", "m")
    weights = osim.SetMarkerWeights()
    for name, _, _ in markers:
        weights.cloneAndAppend(osim.MarkerWeight(name, weights_of.get(name, 1.0)))
    reference = osim.MarkersReference(table, weights)
    solver = osim.InverseKinematicsSolver(model, reference, osim.SimTKArrayCoordinateReference(), math.inf)
    solver.setAccuracy(accuracy)
    out = []
    for k, t in enumerate(times):
        state.setTime(t)
        if k == 0:
            solver.assemble(state)
        else:
            solver.track(state)
        model.realizePosition(state)
        errors = osim.SimTKArrayDouble()
        solver.computeCurrentMarkerErrors(errors)
        err = {solver.getMarkerNameForIndex(i): float(errors.getElt(i)) for i in range(errors.size())}
        out.append({"values": values(model, state), "marker_error": err,
                    "coupler_residuals": coupler_residuals(model, state),
                    "point_constraint_gaps": point_constraint_gaps(model, state)})
    return out


def main() -> None:
    build()
    poses, exact = truth()
    rng = np.random.default_rng(SEED)
    observed = exact + rng.normal(0.0, NOISE, exact.shape)
    data = {"opensim_version": osim.GetVersion(), "generator": "tools/opensim/ik_coupler_reference.py",
            "osim": OSIM.name, "markers": [m[0] for m in MARKERS], "weights": [WEIGHTS.get(m[0], 1.0) for m in MARKERS],
            "noise": NOISE, "seed": SEED, "truth_accuracy": TRUTH_ACCURACY, "true": poses,
            "exact_markers": exact.tolist(), "observed": observed.tolist(),
            "solutions": [{"accuracy": acc, "frames": solve(observed, acc)} for acc in ACCURACIES]}
    OUT.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {OSIM.relative_to(ROOT)} and {OUT.relative_to(ROOT)}: {N_FRAMES} frames")
    build_loop()
    poses, exact = truth(LOOP_OSIM, LOOP_MARKERS, loop_trajectory())
    observed = exact + np.random.default_rng(LOOP_SEED).normal(0.0, NOISE, exact.shape)
    data = {"opensim_version": osim.GetVersion(), "generator": "tools/opensim/ik_coupler_reference.py",
            "osim": LOOP_OSIM.name, "markers": [m[0] for m in LOOP_MARKERS],
            "weights": [LOOP_WEIGHTS.get(m[0], 1.0) for m in LOOP_MARKERS], "noise": NOISE, "seed": LOOP_SEED,
            "truth_accuracy": TRUTH_ACCURACY, "true": poses, "exact_markers": exact.tolist(),
            "observed": observed.tolist(),
            "solutions": [{"accuracy": acc, "frames": solve(observed, acc, LOOP_OSIM, LOOP_MARKERS, LOOP_WEIGHTS)}
                          for acc in ACCURACIES]}
    LOOP_OUT.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {LOOP_OSIM.relative_to(ROOT)} and {LOOP_OUT.relative_to(ROOT)}: {N_FRAMES} frames")


if __name__ == "__main__":
    main()
    os._exit(0)      # skip interpreter teardown: OpenSim objects shared between owners
