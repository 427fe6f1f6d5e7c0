"""Reference body transforms of OpenSim 4.6's joint types for the tests of arm_dynamics.osim.

Run with the OpenSim venv (``make opensim-env``), never at run or test time:

    .venv-opensim/bin/python tools/opensim/joint_reference.py

For each joint type (ScapulothoracicJoint, SliderJoint, UniversalJoint, BallJoint, FreeJoint,
EllipsoidJoint, GimbalJoint, PlanarJoint) it builds a small model with OpenSim's API: a body ``base`` welded to ground
through offset frames, and a body ``link`` on ``base`` through the joint under test, whose
parent and child frames are PhysicalOffsetFrames with non-trivial translations and rotations
(for the ScapulothoracicJoint: unequal ellipsoid radii and a winging axis whose origin and
direction are not zero). The model is written with ``Model.print`` to
``ros2_ws/src/arm_dynamics/test/data/joints/<JointType>.osim`` and read back; at the default
pose and at random poses within the coordinate ranges (``realizePosition``, no constraints)
the transform in ground (4×4) of every body is recorded in
``ros2_ws/src/arm_dynamics/test/data/joint_reference.json``. The EllipsoidJoint and
ScapulothoracicJoint models are also scaled by OpenSim (``Model.scale``, the Scale tool's
ModelScaler with manual factors :data:`SCALE_FACTORS`): their radii (and winging axis origin)
after scaling and the body
transforms of the scaled model at the same poses (``"scaled"``). The tests parse the .osim
files with numpy only.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import opensim as osim

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "ros2_ws/src/arm_dynamics/test/data"
MODELS = DATA / "joints"
OUT = DATA / "joint_reference.json"
N_POSES = 12
_KEEP: list = []     # OpenSim objects handed to owners: kept alive, never freed twice

# parent frame on base, child frame on link: (translation m, body-fixed XYZ orientation rad)
PARENT_FRAME = ((0.03, -0.12, 0.05), (0.4, -0.7, 0.25))
CHILD_FRAME = ((-0.02, 0.09, 0.015), (-0.35, 0.2, 1.1))
COORDINATE_NAMES = {"ScapulothoracicJoint": dict(enumerate(("scapula_abduction", "scapula_elevation",
                                                          "scapula_upward_rot", "scapula_winging")))}
ROT = (-1.2, 1.2)          # rotational coordinate range, rad
TRANS = (-0.08, 0.08)      # translational coordinate range, m


def _v3(v) -> osim.Vec3:
    return osim.Vec3(*[float(x) for x in v])


def _joint(kind: str, base: osim.Body, link: osim.Body) -> osim.Joint:
    (pl, po), (cl, co) = PARENT_FRAME, CHILD_FRAME
    args = (f"{kind.lower()}_joint", base, _v3(pl), _v3(po), link, _v3(cl), _v3(co))
    if kind == "ScapulothoracicJoint":
        return osim.ScapulothoracicJoint(*args, osim.Vec3(0.07, 0.16, 0.09), osim.Vec2(-0.012, 0.021), 0.37)
    if kind == "EllipsoidJoint":
        return osim.EllipsoidJoint(*args, osim.Vec3(0.05, 0.11, 0.08))
    return getattr(osim, kind)(*args)


def build(kind: str) -> osim.Model:
    """The two-body model of the module docstring for joint type ``kind``."""
    model = osim.Model()
    model.setName(f"{kind.lower()}_reference")
    base = osim.Body("base", 2.0, osim.Vec3(0.0, -0.05, 0.01), osim.Inertia(0.02, 0.03, 0.025, 0.0, 0.0, 0.0))
    link = osim.Body("link", 1.1, osim.Vec3(0.01, -0.1, 0.0), osim.Inertia(0.01, 0.012, 0.009, 0.0, 0.0, 0.0))
    weld = osim.WeldJoint("ground_base", model.getGround(), osim.Vec3(0.1, 0.9, -0.2), osim.Vec3(0.2, 0.5, -0.3),
                          base, osim.Vec3(0.01, 0.02, -0.03), osim.Vec3(-0.1, 0.05, 0.15))
    joint = _joint(kind, base, link)
    for obj in (base, link, weld, joint):
        _KEEP.append(obj)
    model.addBody(base)
    model.addBody(link)
    model.addJoint(weld)
    model.addJoint(joint)
    for i in range(joint.numCoordinates()):
        c = joint.upd_coordinates(i)
        c.setName(COORDINATE_NAMES.get(kind, {}).get(i, f"{kind.lower()[:-5]}_q{i}"))
        lo, hi = TRANS if c.getMotionType() == osim.Coordinate.Translational else ROT
        c.setRangeMin(lo)
        c.setRangeMax(hi)
        c.setDefaultValue(0.1 * (i + 1) * (hi - lo) / 2.0)
    model.finalizeConnections()
    return model


def _x(t: osim.Transform) -> list[list[float]]:
    r, p = t.R(), t.p()
    return [[float(r.get(a, b)) for b in range(3)] + [float(p.get(a))] for a in range(3)] + [[0.0, 0.0, 0.0, 1.0]]


def reference(kind: str, rng: np.random.Generator) -> dict:
    path = MODELS / f"{kind}.osim"
    build(kind).printToXML(str(path))
    loaded = osim.Model(str(path))
    _KEEP.append(loaded)
    state = loaded.initSystem()
    cs = loaded.getCoordinateSet()
    coords = [cs.get(i) for i in range(cs.getSize())]
    motion = {c.getName(): {osim.Coordinate.Rotational: "rotational",
                            osim.Coordinate.Translational: "translational"}.get(c.getMotionType(), "other")
              for c in coords}
    poses = []
    for k in range(N_POSES + 1):
        q = {}
        for c in coords:
            q[c.getName()] = (c.getDefaultValue() if k == 0
                              else float(rng.uniform(c.getRangeMin(), c.getRangeMax())))
            c.setValue(state, q[c.getName()], False)
        loaded.realizePosition(state)
        bodies = {"ground": _x(loaded.getGround().getTransformInGround(state))}
        for name in ("base", "link"):
            bodies[name] = _x(loaded.getBodySet().get(name).getTransformInGround(state))
        back = {c.getName(): float(c.getValue(state)) for c in coords}
        assert back == q, (kind, back, q)
        poses.append({"q": q, "X_GB": bodies})
    return {"osim": str(path.relative_to(DATA)), "joint": f"{kind.lower()}_joint",
            "coordinates": [c.getName() for c in coords], "motion_types": motion, "poses": poses}


SCALE_FACTORS = {"base": 1.3, "link": 0.8}     # uniform per body (the reader scales inertias uniformly)
RADII = {"EllipsoidJoint": "radii_x_y_z", "ScapulothoracicJoint": "thoracic_ellipsoid_radii_x_y_z"}


def _transforms(model: osim.Model, state, coords, q: dict[str, float]) -> dict:
    for c in coords:
        c.setValue(state, q[c.getName()], False)
    model.realizePosition(state)
    out = {"ground": _x(model.getGround().getTransformInGround(state))}
    for name in ("base", "link"):
        out[name] = _x(model.getBodySet().get(name).getTransformInGround(state))
    return out


def scaled(kind: str, poses: list[dict]) -> dict:
    """OpenSim's scaling of the committed model of ``kind`` (module docstring)."""
    model = osim.Model(str(MODELS / f"{kind}.osim"))
    _KEEP.append(model)
    state = model.initSystem()
    scale_set = osim.ScaleSet()
    for body, f in SCALE_FACTORS.items():
        s = osim.Scale()
        s.setSegmentName(body)
        s.setScaleFactors(osim.Vec3(f, f, f))
        s.setApply(True)
        scale_set.cloneAndAppend(s)
    model.scale(state, scale_set, False, -1.0)
    state = model.initSystem()
    joint = model.getJointSet().get(f"{kind.lower()}_joint")
    radii = getattr(getattr(osim, kind).safeDownCast(joint), f"get_{RADII[kind]}")()
    cs = model.getCoordinateSet()
    coords = [cs.get(i) for i in range(cs.getSize())]
    extra = {}
    if kind == "ScapulothoracicJoint":
        st = osim.ScapulothoracicJoint.safeDownCast(joint)
        extra["winging_origin"] = [float(st.get_scapula_winging_axis_origin(i)) for i in range(2)]
    return {"factors": SCALE_FACTORS, "radii": [float(radii.get(i)) for i in range(3)], **extra,
            "poses": [{"q": p["q"], "X_GB": _transforms(model, state, coords, p["q"])} for p in poses]}


KINDS = ("ScapulothoracicJoint", "SliderJoint", "UniversalJoint", "BallJoint", "FreeJoint", "EllipsoidJoint",
         "GimbalJoint", "PlanarJoint")


def main() -> None:
    MODELS.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(20261222)
    data = {"opensim_version": osim.GetVersion(), "generator": "tools/opensim/joint_reference.py",
            "joints": {kind: reference(kind, rng) for kind in KINDS}}
    for kind in RADII:
        data["joints"][kind]["scaled"] = scaled(kind, data["joints"][kind]["poses"])
    OUT.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)}: {len(KINDS)} joint types, {N_POSES + 1} poses each")


if __name__ == "__main__":
    main()
    os._exit(0)      # skip interpreter teardown: OpenSim objects shared between owners
