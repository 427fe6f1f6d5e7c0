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

No coordinate is clamped in the model (OpenSim 4.6's default), so OpenSim's IK has no bounds;
the trajectory stays inside the ranges, so the project's bounded IK has none active either.
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import opensim as osim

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


def truth() -> tuple[list[dict], np.ndarray]:
    model = osim.Model(str(OSIM))
    model.set_assembly_accuracy(TRUTH_ACCURACY)
    state = model.initSystem()
    cs = model.getCoordinateSet()
    names = coordinate_names(model)
    poses, markers = [], []
    for given in trajectory():
        for n in names:
            cs.get(n).setValue(state, given.get(n, 0.0), False)
        model.assemble(state)
        model.realizePosition(state)
        poses.append({"given": given, "values": values(model, state),
                      "coupler_residuals": coupler_residuals(model, state)})
        ms = model.getMarkerSet()
        markers.append([[ms.get(name).getLocationInGround(state).get(j) for j in range(3)]
                        for name, _, _ in MARKERS])
    return poses, np.array(markers)


def solve(observed: np.ndarray, accuracy: float) -> list[dict]:
    """OpenSim's IK on ``observed`` (T, n_markers, 3) as InverseKinematicsTool::run drives it."""
    model = osim.Model(str(OSIM))
    state = model.initSystem()
    table = osim.TimeSeriesTableVec3()
    labels = osim.StdVectorString()
    for name, _, _ in MARKERS:
        labels.append(name)
    table.setColumnLabels(labels)
    times = [0.01 * k for k in range(len(observed))]
    for t, frame in zip(times, observed):
        row = osim.RowVectorVec3(len(MARKERS))
        for j, x in enumerate(frame):
            row[j] = osim.Vec3(*[float(v) for v in x])
        table.appendRow(t, row)
    table.addTableMetaDataString("Units", "m")
    weights = osim.SetMarkerWeights()
    for name, _, _ in MARKERS:
        weights.cloneAndAppend(osim.MarkerWeight(name, WEIGHTS.get(name, 1.0)))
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
                    "coupler_residuals": coupler_residuals(model, state)})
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


if __name__ == "__main__":
    main()
    os._exit(0)      # skip interpreter teardown: OpenSim objects shared between owners
