"""Skeleton reference data from OpenSim 4.6 for the tests of arm_dynamics.osim / urdf / rigid_body.

Run with the OpenSim venv (``make opensim-env``), never at run or test time:

    .venv-opensim/bin/python tools/opensim/skeleton_reference.py

For each shipped model (models/limblab-monkey-arm, models/opensim-arm26) it writes
``ros2_ws/src/arm_dynamics/test/data/skeleton_reference_<model>.json`` with what OpenSim
reports: gravity; every body's mass, centre of mass and inertia (about the CoM, body axes);
every joint's parent and child frame (transform in its base body, 4×4); and at six poses
(the defaults and five pseudo-random poses inside the coordinate ranges, 5 % margins, the
shoulder rotation kept 0.3 rad away from the gimbal lock at ±π/2): the coordinate values,
marker positions in ground (``Marker.getLocationInGround``), body transforms in ground, and
the generalized gravity forces per coordinate — the forces that hold the pose static:
``InverseDynamicsSolver.solve`` at zero speeds and accelerations with every force element
(muscles) removed, mapped from mobility order to coordinate order.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import opensim as osim

ROOT = Path(__file__).resolve().parents[2]
MODELS = {
    "limblab-monkey-arm": ROOT / "models/limblab-monkey-arm/monkeyArm_current.osim",
    "opensim-arm26": ROOT / "models/opensim-arm26/arm26.osim",
}
OUT = ROOT / "ros2_ws/src/arm_dynamics/test/data"
N_RANDOM_POSES = 5
SEED = 20261214


def vec3(v) -> list[float]:
    return [float(v.get(i)) for i in range(3)]


def transform(t) -> list[list[float]]:
    r = t.R()
    p = t.p()
    return [[float(r.get(i, 0)), float(r.get(i, 1)), float(r.get(i, 2)), float(p.get(i))] for i in range(3)] + \
        [[0.0, 0.0, 0.0, 1.0]]


def poses(model: osim.Model, rng: np.random.Generator) -> list[dict[str, float]]:
    cs = model.getCoordinateSet()
    names = [cs.get(i).getName() for i in range(cs.getSize())]
    out = [{n: float(cs.get(i).getDefaultValue()) for i, n in enumerate(names)}]
    for _ in range(N_RANDOM_POSES):
        pose = {}
        for i, n in enumerate(names):
            lo, hi = cs.get(i).getRangeMin(), cs.get(i).getRangeMax()
            if n == "shoulder_rotation":
                hi = min(hi, np.pi / 2 - 0.3)
                lo = max(lo, -np.pi / 2 + 0.3)
            m = 0.05 * (hi - lo)
            pose[n] = float(rng.uniform(lo + m, hi - m))
        out.append(pose)
    return out


def reference(name: str, path: Path, rng: np.random.Generator) -> dict:
    model = osim.Model(str(path))
    model.updForceSet().clearAndDestroy()       # gravity only: no muscles
    state = model.initSystem()
    cs = model.getCoordinateSet()
    names = [cs.get(i).getName() for i in range(cs.getSize())]
    # mobility index of each coordinate: set one speed at a time and see where it lands in u
    u_index = []
    for i in range(cs.getSize()):
        for k in range(cs.getSize()):
            cs.get(k).setSpeedValue(state, 0.0)
        cs.get(i).setSpeedValue(state, 1.0)
        u = state.getU()
        u_index.append(int(np.argmax([abs(u.get(k)) for k in range(u.size())])))
    for k in range(cs.getSize()):
        cs.get(k).setSpeedValue(state, 0.0)

    bodies = {}
    bs = model.getBodySet()
    for i in range(bs.getSize()):
        b = bs.get(i)
        inertia = b.getInertia()
        mom, prod = vec3(inertia.getMoments()), vec3(inertia.getProducts())
        bodies[b.getName()] = {
            "mass": float(b.getMass()), "mass_center": vec3(b.getMassCenter()),
            "inertia": [[mom[0], prod[0], prod[1]], [prod[0], mom[1], prod[2]], [prod[1], prod[2], mom[2]]],
        }
    joints = {}
    js = model.getJointSet()
    for i in range(js.getSize()):
        j = js.get(i)
        pf, cf = j.getParentFrame(), j.getChildFrame()
        joints[j.getName()] = {
            "type": j.getConcreteClassName(),
            "parent_body": pf.findBaseFrame().getName(), "child_body": cf.findBaseFrame().getName(),
            "parent_frame_in_body": transform(pf.findTransformInBaseFrame()),
            "child_frame_in_body": transform(cf.findTransformInBaseFrame()),
        }
    ms = model.getMarkerSet()
    markers = [ms.get(i).getName() for i in range(ms.getSize())]
    solver = osim.InverseDynamicsSolver(model)
    samples = []
    for pose in poses(model, rng):
        for i, n in enumerate(names):
            cs.get(i).setValue(state, pose[n], False)
        model.realizeDynamics(state)
        udot = osim.Vector(state.getNU(), 0.0)
        tau_u = solver.solve(state, udot)
        samples.append({
            "q": [pose[n] for n in names],
            "markers": [vec3(ms.get(i).getLocationInGround(state)) for i in range(ms.getSize())],
            "body_in_ground": {bs.get(i).getName(): transform(bs.get(i).getTransformInGround(state))
                               for i in range(bs.getSize())},
            "gravity_torque": [float(tau_u.get(u_index[i])) for i in range(len(names))],
        })
    g = model.getGravity()
    return {
        "model": name, "file": str(path.relative_to(ROOT)), "opensim_version": osim.GetVersion(),
        "gravity": vec3(g), "coordinates": names, "markers": markers,
        "bodies": bodies, "joints": joints, "samples": samples,
        "notes": "OpenSim 4.6 via tools/opensim/skeleton_reference.py; gravity_torque = generalized "
                 "forces holding the pose static (InverseDynamicsSolver, zero u and u-dot, no muscles), "
                 "per coordinate; transforms are 4x4 row-major [R p; 0 1], m.",
    }


def main() -> int:
    rng = np.random.default_rng(SEED)
    OUT.mkdir(parents=True, exist_ok=True)
    for name, path in MODELS.items():
        data = reference(name, path, rng)
        out = OUT / f"skeleton_reference_{name}.json"
        out.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
        print(f"wrote {out.relative_to(ROOT)}: {len(data['samples'])} poses, {len(data['markers'])} markers")
    return 0


if __name__ == "__main__":
    sys.exit(main())
