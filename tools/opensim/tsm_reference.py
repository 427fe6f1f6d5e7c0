"""Reference kinematics of the thoracoscapular shoulder model (TSM) from OpenSim 4.6.

Run with the OpenSim venv (``make opensim-env``), never at run or test time:

    .venv-opensim/bin/python tools/opensim/tsm_reference.py

Loads ``models/tsm-shoulder/TSM_subject_noWeight.osim`` as shipped and, at the file's default
pose and at :data:`N_POSES` random poses (every coordinate uniform within its range; all 17
are free), sets the coordinates with ``Coordinate.setValue(state, q, enforceConstraints=False)``
and ``realizePosition``: the poses are **open-chain**, the AC PointConstraint is not enforced
and the model is never assembled (the clavicle and scapula are where their own coordinates put
them). Recorded per pose in ``ros2_ws/src/arm_dynamics/test/data/tsm_reference.json``:

* ``X_GB``: every body's transform in ground (4×4, ground included);
* ``markers``: every marker's position in ground (m);
* ``path_points``: every muscle path point's position in ground (m), keyed
  ``"muscle/point"`` (the MovingPathPoints of the latissimus dorsi included);
* ``ac_gap``: the AC PointConstraint's p₂ − p₁ in ground (m), the scapula's point minus the
  clavicle's (``findStationLocationInGround``): how far the open-chain pose is from closing it.

``assembled``: the default pose after OpenSim's ``Model.assemble`` (the AC loop closed to
its assembly accuracy): the coordinates it found and the AC gap there.

One more pose, ``beyond_range``, puts ``shoulder_elv`` 0.3 rad above its range (the other
coordinates at their defaults) and records the MovingPathPoints only, in ground and in their
body: OpenSim 4.6 clamps a MovingPathPoint's coordinate to its range. The test
(``test_osim_tsm.py``) reads the .osim with numpy only.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import opensim as osim

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "models/tsm-shoulder/TSM_subject_noWeight.osim"
OUT = ROOT / "ros2_ws/src/arm_dynamics/test/data/tsm_reference.json"
N_POSES = 16
SEED = 20261222


def _x(t: osim.Transform) -> list[list[float]]:
    r, p = t.R(), t.p()
    return [[float(r.get(a, b)) for b in range(3)] + [float(p.get(a))] for a in range(3)] + [[0.0, 0.0, 0.0, 1.0]]


def _v(v: osim.Vec3) -> list[float]:
    return [float(v.get(i)) for i in range(3)]


def _points(model: osim.Model):
    """(key, muscle, point) of every path point of every muscle, in file order."""
    muscles = model.getMuscles()
    for i in range(muscles.getSize()):
        m = muscles.get(i)
        pps = m.getGeometryPath().getPathPointSet()
        for k in range(pps.getSize()):
            p = pps.get(k)
            yield f"{m.getName()}/{p.getName()}", m, p


def _pose(model: osim.Model, state, coords, q: dict[str, float]) -> dict:
    for c in coords:
        c.setValue(state, q[c.getName()], False)
    model.realizePosition(state)
    back = {c.getName(): float(c.getValue(state)) for c in coords}
    assert back == q, (back, q)          # not assembled: every coordinate as set
    bodies = {"ground": _x(model.getGround().getTransformInGround(state))}
    bs = model.getBodySet()
    for i in range(bs.getSize()):
        bodies[bs.get(i).getName()] = _x(bs.get(i).getTransformInGround(state))
    ms = model.getMarkerSet()
    markers = {ms.get(i).getName(): _v(ms.get(i).getLocationInGround(state)) for i in range(ms.getSize())}
    points = {key: _v(p.getLocationInGround(state)) for key, _, p in _points(model)}
    return {"q": q, "X_GB": bodies, "markers": markers, "path_points": points, "ac_gap": _ac_gap(model, state)}


def _ac_gap(model: osim.Model, state) -> list[float]:
    ac = osim.PointConstraint.safeDownCast(model.getConstraintSet().get("AC"))
    b1 = osim.PhysicalFrame.safeDownCast(ac.getConnectee("body_1"))
    b2 = osim.PhysicalFrame.safeDownCast(ac.getConnectee("body_2"))
    p1 = b1.findStationLocationInGround(state, ac.get_location_body_1())
    p2 = b2.findStationLocationInGround(state, ac.get_location_body_2())
    return [float(p2.get(i) - p1.get(i)) for i in range(3)]


def main() -> None:
    model = osim.Model(str(MODEL))
    state = model.initSystem()
    cs = model.getCoordinateSet()
    coords = [cs.get(i) for i in range(cs.getSize())]
    assert not any(c.getLocked(state) for c in coords)
    rng = np.random.default_rng(SEED)
    defaults = {c.getName(): float(c.getDefaultValue()) for c in coords}
    poses = [_pose(model, state, coords, dict(defaults))]
    for _ in range(N_POSES):
        q = {c.getName(): float(rng.uniform(c.getRangeMin(), c.getRangeMax())) for c in coords}
        poses.append(_pose(model, state, coords, q))
    elv = cs.get("shoulder_elv")
    beyond = dict(defaults, shoulder_elv=float(elv.getRangeMax()) + 0.3)
    for c in coords:
        c.setValue(state, beyond[c.getName()], False)
    model.realizePosition(state)
    moving = {}
    for key, _, p in _points(model):
        mp = osim.MovingPathPoint.safeDownCast(p)
        if mp is not None:
            moving[key] = {"ground": _v(mp.getLocationInGround(state)), "body": _v(mp.getLocation(state))}
    for c in coords:
        c.setValue(state, defaults[c.getName()], False)
    model.assemble(state)
    assembled = {"q": {c.getName(): float(c.getValue(state)) for c in coords}, "ac_gap": _ac_gap(model, state),
                 "assembly_accuracy": float(model.get_assembly_accuracy())}
    data = {"opensim_version": osim.GetVersion(), "generator": "tools/opensim/tsm_reference.py",
            "model": str(MODEL.relative_to(ROOT)), "seed": SEED,
            "note": "open-chain poses: coordinates set with enforceConstraints=False, no assemble; "
                    "the AC PointConstraint is not enforced",
            "coordinates": {c.getName(): {"range": [float(c.getRangeMin()), float(c.getRangeMax())],
                                          "default": float(c.getDefaultValue())} for c in coords},
            "poses": poses, "beyond_range": {"q": beyond, "moving_points": moving}, "assembled": assembled}
    OUT.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)}: {len(poses)} poses, {len(poses[0]['X_GB'])} frames, "
          f"{len(poses[0]['markers'])} markers, {len(poses[0]['path_points'])} path points")


if __name__ == "__main__":
    main()
