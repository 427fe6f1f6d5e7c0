"""What OpenSim 4.6's own scaling makes of the limblab model with the macaque-arm factors.

Run with the OpenSim venv (``make opensim-env``), never at run or test time, after
``python -m neuromuscular_bringup.macaque_arm model``:

    .venv-opensim/bin/python tools/opensim/scale_reference.py

Reads the per-body factors of ``models/macaque-arm/scale_factors.json`` (uniform per segment),
scales ``models/limblab-monkey-arm/monkeyArm_current.osim`` with OpenSim's
``Model.scale(state, ScaleSet, preserveMassDist=False)`` — what the Scale tool's ModelScaler
does with manual factors — and writes
``ros2_ws/src/arm_dynamics/test/data/scale_reference_macaque-arm.json``: per body mass, mass
centre and inertia; per joint the parent and child frame offsets in their bodies; every
marker's and path point's location in its body; every wrap object's translation and
dimensions; every muscle's l_opt and l_s before and after; and at six poses (defaults and five
seeded poses inside the ranges) marker positions in ground and l_MT of the OpenSim-scaled
model and of the committed ``models/macaque-arm/macaque-arm.osim`` (its sha256 recorded),
which ``arm_dynamics/test/test_osim_scaling.py`` compares; and the body masses and inertias of
the same scaling with ``preserveMassDist=True`` and a final mass of 5.7 kg.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import opensim as osim

ROOT = Path(__file__).resolve().parents[2]
ORIGINAL = ROOT / "models/limblab-monkey-arm/monkeyArm_current.osim"
SCALED = ROOT / "models/macaque-arm/macaque-arm.osim"
FACTORS = ROOT / "models/macaque-arm/scale_factors.json"
OUT = ROOT / "ros2_ws/src/arm_dynamics/test/data/scale_reference_macaque-arm.json"
SEED = 11
N_RANDOM_POSES = 5
PRESERVED_FINAL_MASS = 5.7   # kg, the seed's body mass (any positive mass would do)


def vec3(v) -> list[float]:
    return [float(v.get(i)) for i in range(3)]


def poses(model: osim.Model) -> list[dict[str, float]]:
    rng = np.random.default_rng(SEED)
    cs = model.getCoordinateSet()
    names = [cs.get(i).getName() for i in range(cs.getSize())]
    out = [{n: float(cs.get(i).getDefaultValue()) for i, n in enumerate(names)}]
    for _ in range(N_RANDOM_POSES):
        out.append({n: float(rng.uniform(cs.get(i).getRangeMin() * 0.9, cs.get(i).getRangeMax() * 0.9))
                    for i, n in enumerate(names)})
    return out


def at_poses(model: osim.Model, state, pose_list) -> dict:
    cs = model.getCoordinateSet()
    muscles = model.getMuscles()
    markers = model.getMarkerSet()
    out = {"lengths": [], "markers_in_ground": []}
    for pose in pose_list:
        for n, v in pose.items():
            cs.get(n).setValue(state, v, False)
        model.realizePosition(state)
        out["lengths"].append([muscles.get(i).getLength(state) for i in range(muscles.getSize())])
        out["markers_in_ground"].append({markers.get(i).getName(): vec3(markers.get(i).getLocationInGround(state))
                                         for i in range(markers.getSize())})
    return out


def describe(model: osim.Model, state) -> dict:
    bodies = {}
    for i in range(model.getBodySet().getSize()):
        b = model.getBodySet().get(i)
        ine = b.getInertia()
        m, p = ine.getMoments(), ine.getProducts()
        bodies[b.getName()] = {"mass": b.getMass(), "mass_center": vec3(b.getMassCenter()),
                               "inertia": [m.get(0), m.get(1), m.get(2), p.get(0), p.get(1), p.get(2)]}
    joints = {}
    for i in range(model.getJointSet().getSize()):
        j = model.getJointSet().get(i)
        pf, cf = j.getParentFrame(), j.getChildFrame()
        joints[j.getName()] = {
            "parent_location": vec3(pf.findTransformInBaseFrame().p()),
            "child_location": vec3(cf.findTransformInBaseFrame().p())}
    markers = {model.getMarkerSet().get(i).getName(): vec3(model.getMarkerSet().get(i).get_location())
               for i in range(model.getMarkerSet().getSize())}
    muscles = {}
    for i in range(model.getMuscles().getSize()):
        mu = model.getMuscles().get(i)
        pps = mu.getGeometryPath().getPathPointSet()
        pts = []
        for k in range(pps.getSize()):
            pp = pps.get(k)
            pts.append(vec3(pp.getLocation(state)))
        muscles[mu.getName()] = {"optimal_fiber_length": mu.getOptimalFiberLength(),
                                 "tendon_slack_length": mu.getTendonSlackLength(),
                                 "path_points": pts}
    wraps = {}
    for i in range(model.getBodySet().getSize()):
        b = model.getBodySet().get(i)
        ws = b.getWrapObjectSet()
        for k in range(ws.getSize()):
            w = ws.get(k)
            d = {"body": b.getName(), "type": w.getConcreteClassName(),
                 "translation": vec3(w.get_translation())}
            e = osim.WrapEllipsoid.safeDownCast(w)
            c = osim.WrapCylinder.safeDownCast(w)
            t = osim.WrapTorus.safeDownCast(w)
            if e is not None:
                d["dimensions"] = vec3(e.get_dimensions())
            if c is not None:
                d["radius"], d["length"] = c.get_radius(), c.get_length()
            if t is not None:
                d["inner_radius"], d["outer_radius"] = t.get_inner_radius(), t.get_outer_radius()
            wraps[f"{b.getName()}/{w.getName()}"] = d
    return {"bodies": bodies, "joints": joints, "markers": markers, "muscles": muscles, "wraps": wraps}


def main() -> None:
    factors = json.loads(FACTORS.read_text())["body_factors"]
    model = osim.Model(str(ORIGINAL))
    state = model.initSystem()
    before = describe(model, state)
    pose_list = poses(model)
    scale_set = osim.ScaleSet()
    for body, f in factors.items():
        s = osim.Scale()
        s.setName(body)
        s.setSegmentName(body)
        s.setScaleFactors(osim.Vec3(f, f, f))
        s.setApply(True)
        scale_set.cloneAndAppend(s)
    model.scale(state, scale_set, False, -1.0)
    state = model.initSystem()
    after = describe(model, state)
    opensim_scaled = at_poses(model, state, pose_list)
    # the Scale tool's "preserve mass distribution" with a subject mass (P 2.2), for the API
    preserved = osim.Model(str(ORIGINAL))
    pstate = preserved.initSystem()
    preserved.scale(pstate, scale_set, True, PRESERVED_FINAL_MASS)
    pstate = preserved.initSystem()
    preserved_bodies = describe(preserved, pstate)["bodies"]
    committed = osim.Model(str(SCALED))
    cstate = committed.initSystem()
    committed_at = at_poses(committed, cstate, pose_list)
    out = {"command": ".venv-opensim/bin/python tools/opensim/scale_reference.py",
           "opensim_version": osim.GetVersion(),
           "original": str(ORIGINAL.relative_to(ROOT)),
           "committed": str(SCALED.relative_to(ROOT)),
           "committed_sha256": hashlib.sha256(SCALED.read_bytes()).hexdigest(),
           "body_factors": factors, "preserve_mass_distribution": False,
           "before": before, "scaled": after, "poses": pose_list,
           "preserved_final_mass": PRESERVED_FINAL_MASS, "preserved_bodies": preserved_bodies,
           "opensim_scaled_at_poses": opensim_scaled, "committed_at_poses": committed_at}
    OUT.write_text(json.dumps(out, indent=1) + "\n")
    dl = np.abs(np.array(opensim_scaled["lengths"]) - np.array(committed_at["lengths"]))
    print(f"wrote {OUT}; max |l_MT(OpenSim-scaled) - l_MT(committed)| = {dl.max():.3e} m")
    names = list(after["muscles"])
    worst = np.argsort(dl.max(axis=0))[::-1][:5]
    print("  worst:", [(names[i], float(dl.max(axis=0)[i])) for i in worst])


if __name__ == "__main__":
    main()
