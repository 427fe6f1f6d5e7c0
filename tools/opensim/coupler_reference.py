"""Reference data of OpenSim 4.6's CoordinateCouplerConstraint for arm_dynamics.osim's couplers.

Run with the OpenSim venv (``make opensim-env``), never at run or test time:

    .venv-opensim/bin/python tools/opensim/coupler_reference.py

Builds one model with OpenSim's API and writes it with ``Model.print`` to
``ros2_ws/src/arm_dynamics/test/data/couplers.osim`` (the file the tests parse), then reads that
file back and records in ``couplers_reference.json``:

* the model: a chain ground → b1 → b2 → b3 → b4 of CustomJoints and a side branch b1 → b5.
  ``a`` (rotation of b1) and ``e`` (rotation of b5) are free; ``b`` (rotation of b2) is coupled
  to ``a`` through a SimmSpline; ``c`` (rotation of b3) to ``b`` through a LinearFunction with
  ``scale_factor`` 0.8 (a chain of two couplers: c = 0.8·lin(spline(a))); ``s`` (the translation
  of b4) to ``a`` through a PolynomialFunction; ``d`` (rotation of b5's child b6) to ``e``
  through a LinearFunction whose coupler is not enforced (``isEnforced`` false: ``d`` stays
  free); ``m`` (rotation of b7 on b1) coupled to both ``a`` and ``e`` through a
  MultivariatePolynomialFunction of dimension 2, order 2; one Thelen2003Muscle from ground over b1 to b4 (path points only);
* at held-out pseudo-random poses (a fixed seed): the free coordinates ``a``, ``e``, ``d`` set
  with ``setValue(…, enforceConstraints=False)``, the dependent ones set to 0, then
  ``Model.assemble`` (OpenSim's assembly, ``assembly_accuracy`` as the model states it, 1e-9
  by default; dependent coordinates get no goal, the free ones a goal of their value): every
  coordinate's value afterwards, every body's transform in ground (4×4), the muscle's length
  and its ``computeMomentArm`` about ``a`` and ``e`` (OpenSim's moment arm follows the
  coupling: the dependent speeds are those the constraints impose);
* the same poses again with ``assembly_accuracy`` 1e-13 (``poses_tight``): how far the
  default assembly is from the exact coupling;
* ``clamped``: the assembly with a clamped free coordinate given outside its range, and with a
  clamped dependent coordinate the coupling puts outside its range (``clamped_cases``).
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import opensim as osim

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "ros2_ws/src/arm_dynamics/test/data"
OSIM = DATA / "couplers.osim"
OUT = DATA / "couplers_reference.json"
SEED = 20261222
N_POSES = 8
C_SCALE = 0.8        #: scale_factor of the coupler c_of_b
TIGHT_ACCURACY = 1e-13   #: a second run's assembly_accuracy, to measure the assembly's own error
A_DEFAULT = 0.3      #: default_value of a (the default pose: initSystem assembles it)
COORDINATE_OF = {"j1": "a", "j2": "b", "j3": "c", "j4": "s", "j5": "e", "j6": "d", "j7": "m"}
#: the MultivariatePolynomialFunction of (a, e) coupling m: dimension 2, order 2 (terms 1, e, e², a, ae, a²)
M_COEFFICIENTS = [0.05, 0.3, -0.2, 0.6, 0.25, -0.15]
_KEEP: list = []     # OpenSim objects handed to owners: kept alive, never freed twice


def transform(t) -> list[list[float]]:
    r, p = t.R(), t.p()
    return [[float(r.get(i, 0)), float(r.get(i, 1)), float(r.get(i, 2)), float(p.get(i))] for i in range(3)] + \
        [[0.0, 0.0, 0.0, 1.0]]


def _own(obj):
    obj.thisown = False
    _KEEP.append(obj)
    return obj


def _spline(x: list[float], y: list[float]) -> osim.SimmSpline:
    f = osim.SimmSpline()
    for a, b in zip(x, y):
        f.addPoint(a, b)
    return f


def custom_joint(name: str, parent, body, coord: str, kind: str, axis: tuple[float, float, float],
                 p_loc, p_ori, c_loc, c_ori) -> osim.CustomJoint:
    """A CustomJoint whose one coordinate drives rotation1 (``kind`` "rotation") or
    translation1 ("translation") about ``axis`` through LinearFunction(1, 0); the rest Constant 0."""
    st = osim.SpatialTransform()
    e = [(1, 0, 0), (0, 1, 0), (0, 0, 1)]
    rest = [v for v in e if abs(float(np.dot(v, axis))) < 0.5]       # axis is ± a unit axis here
    triad = [axis, *rest]
    axes = triad + e if kind == "rotation" else e + triad
    driven = 0 if kind == "rotation" else 3
    for i in range(6):
        ax = st.updTransformAxis(i)
        ax.setAxis(osim.Vec3(*axes[i]))
        names = osim.ArrayStr()
        if i == driven:
            names.append(coord)
            ax.setFunction(_own(osim.LinearFunction(1.0, 0.0)))
        else:
            ax.setFunction(_own(osim.Constant(0.0)))
        ax.setCoordinateNames(names)
    j = osim.CustomJoint(name, parent, osim.Vec3(*p_loc), osim.Vec3(*p_ori), body, osim.Vec3(*c_loc),
                         osim.Vec3(*c_ori), st)
    return j


def coupler(name: str, independent: list[str], dependent: str, f: osim.Function, enforced: bool = True) -> osim.CoordinateCouplerConstraint:
    cc = osim.CoordinateCouplerConstraint()
    cc.setName(name)
    names = osim.ArrayStr()
    for n in independent:
        names.append(n)
    cc.setIndependentCoordinateNames(names)
    cc.setDependentCoordinateName(dependent)
    cc.setFunction(f)
    cc.set_isEnforced(enforced)
    return cc


def build() -> osim.Model:
    model = osim.Model()
    model.setName("couplers")
    bodies = {}
    for i, (m, com) in enumerate(((1.5, (0.0, -0.15, 0.0)), (1.2, (0.0, -0.12, 0.01)), (0.8, (0.01, -0.1, 0.0)),
                                  (0.5, (0.0, -0.05, 0.0)), (0.7, (0.0, 0.1, 0.0)), (0.3, (0.0, 0.05, 0.0)),
                                  (0.4, (0.02, 0.0, 0.05))),
                                 start=1):
        bodies[i] = osim.Body(f"b{i}", m, osim.Vec3(*com), osim.Inertia(0.01, 0.012, 0.009, 0.0, 0.0, 0.0))
        model.addBody(bodies[i])
    g = model.getGround()
    joints = [
        custom_joint("j1", g, bodies[1], "a", "rotation", (0, 0, 1), (0.0, 1.0, 0.0), (0.1, 0.0, 0.2),
                     (0.0, 0.02, 0.0), (0.0, 0.0, 0.0)),
        custom_joint("j2", bodies[1], bodies[2], "b", "rotation", (1, 0, 0), (0.0, -0.3, 0.02), (0.0, 0.3, 0.0),
                     (0.0, 0.01, 0.0), (0.1, 0.0, 0.0)),
        custom_joint("j3", bodies[2], bodies[3], "c", "rotation", (0, 1, 0), (0.01, -0.25, 0.0), (0.0, 0.0, 0.4),
                     (0.0, 0.0, 0.0), (0.0, 0.2, 0.0)),
        custom_joint("j4", bodies[3], bodies[4], "s", "translation", (0, -1, 0), (0.0, -0.2, 0.0), (0.2, 0.1, 0.0),
                     (0.0, 0.0, 0.01), (0.0, 0.0, 0.0)),
        custom_joint("j5", bodies[1], bodies[5], "e", "rotation", (0, 0, 1), (0.05, 0.0, 0.0), (0.0, 0.0, 0.0),
                     (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
        custom_joint("j6", bodies[5], bodies[6], "d", "rotation", (1, 0, 0), (0.0, 0.2, 0.0), (0.0, 0.1, 0.0),
                     (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
        custom_joint("j7", bodies[1], bodies[7], "m", "rotation", (0, 1, 0), (0.03, -0.1, 0.05), (0.2, 0.0, 0.1),
                     (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
    ]
    for j in joints:
        model.addJoint(j)
    ranges = {"a": (-1.2, 1.0), "b": (-2.0, 2.0), "c": (-2.0, 2.0), "s": (-0.2, 0.2), "e": (-1.0, 1.0),
              "d": (-1.5, 1.5), "m": (-3.0, 3.0)}
    for j in joints:
        c = j.upd_coordinates(0)
        c.setName(COORDINATE_OF[j.getName()])
        c.setRangeMin(ranges[c.getName()][0])
        c.setRangeMax(ranges[c.getName()][1])
    joints[0].upd_coordinates(0).setDefaultValue(A_DEFAULT)
    model.addConstraint(coupler("b_of_a", ["a"], "b", _spline([-1.2, -0.6, 0.0, 0.5, 1.0],
                                                               [-0.4, -0.1, 0.2, 0.45, 0.9])))
    model.addConstraint(coupler("c_of_b", ["b"], "c", osim.LinearFunction(-1.3, 0.25)))
    model.addConstraint(coupler("s_of_a", ["a"], "s", osim.PolynomialFunction(osim.Vector([0.02, -0.05, 0.03]))))
    model.addConstraint(coupler("d_of_e", ["e"], "d", osim.LinearFunction(2.0, 0.0), enforced=False))
    model.addConstraint(coupler("m_of_ae", ["a", "e"], "m",
                                osim.MultivariatePolynomialFunction(osim.Vector(M_COEFFICIENTS), 2, 2)))
    mus = osim.Thelen2003Muscle("m", 200.0, 0.1, 0.2, 0.0)
    mus.addNewPathPoint("origin", g, osim.Vec3(0.05, 1.05, 0.03))
    mus.addNewPathPoint("via", bodies[1], osim.Vec3(0.04, -0.2, 0.03))
    mus.addNewPathPoint("mid", bodies[3], osim.Vec3(0.03, -0.1, -0.02))
    mus.addNewPathPoint("insertion", bodies[4], osim.Vec3(0.0, -0.05, 0.02))
    model.addForce(mus)
    mus2 = osim.Thelen2003Muscle("m_side", 150.0, 0.08, 0.1, 0.0)
    mus2.addNewPathPoint("origin", g, osim.Vec3(0.2, 1.0, 0.0))
    mus2.addNewPathPoint("insertion", bodies[6], osim.Vec3(0.0, 0.1, 0.03))
    model.addForce(mus2)
    model.finalizeConnections()
    return model


def run(accuracy: float | None) -> tuple[osim.Model, dict[str, float], list[dict]]:
    """(model, the default pose after initSystem, the poses) with ``assembly_accuracy`` set to
    ``accuracy`` (None: the model's)."""
    model = osim.Model(str(OSIM))
    _KEEP.append(model)
    if accuracy is not None:
        model.set_assembly_accuracy(accuracy)
    state = model.initSystem()
    cs = model.getCoordinateSet()
    names = [cs.get(i).getName() for i in range(cs.getSize())]
    default = {n: float(cs.get(n).getValue(state)) for n in names}
    rng = np.random.default_rng(SEED)
    free = {"a": (-1.5, 1.3), "e": (-1.0, 1.0), "d": (-1.5, 1.5)}     # a beyond the spline's knots too
    poses = []
    for k in range(N_POSES):
        given = {n: float(rng.uniform(*r)) for n, r in free.items()}
        for n in names:
            cs.get(n).setValue(state, given.get(n, 0.0), False)
        model.assemble(state)
        model.realizeVelocity(state)
        bodies = {model.getBodySet().get(i).getName(): transform(model.getBodySet().get(i).getTransformInGround(state))
                  for i in range(model.getBodySet().getSize())}
        muscles = {}
        for mn in ("m", "m_side"):
            m = osim.Muscle.safeDownCast(model.getForceSet().get(mn))
            muscles[mn] = {"length": float(m.getLength(state)),
                           "moment_arm": {c: float(m.computeMomentArm(state, cs.get(c))) for c in ("a", "e", "d")}}
        poses.append({"given": given, "values": {n: float(cs.get(n).getValue(state)) for n in names},
                      "X_GB": bodies, "muscles": muscles})
    return model, default, poses


def clamped_cases() -> list[dict]:
    """OpenSim's assembly with a clamped coordinate: a free one given outside its range (a,
    clamped to its range (-1.2, 1.0), given 1.25), and a dependent one the coupling would put
    outside its range (b, clamped to (-0.1, 0.1), a given 0.8: OpenSim's assembly fails, relaxes
    and moves a). The values after ``assemble``."""
    out = []
    for clamp, lo, hi, given in (("a", None, None, 1.25), ("b", -0.1, 0.1, 0.8)):
        model = osim.Model(str(OSIM))
        _KEEP.append(model)
        c = model.getCoordinateSet().get(clamp)
        if lo is not None:
            c.setRangeMin(lo)
            c.setRangeMax(hi)
        c.setDefaultClamped(True)
        state = model.initSystem()
        cs = model.getCoordinateSet()
        cs.get("a").setValue(state, given, False)
        model.assemble(state)
        out.append({"clamped": clamp, "range": [cs.get(clamp).getRangeMin(), cs.get(clamp).getRangeMax()],
                    "given": {"a": given}, "values": {cs.get(i).getName(): float(cs.get(i).getValue(state))
                                                      for i in range(cs.getSize())}})
    return out


def main() -> None:
    build().printToXML(str(OSIM))
    # the Python API has no scale_factor setter: the file states it (OpenSim reads it back)
    text = OSIM.read_text(encoding="utf-8")
    tag = "<dependent_coordinate_name>c</dependent_coordinate_name>"
    at = text.index(tag) + len(tag)
    OSIM.write_text(text[:at] + f"\n\t\t\t\t\t<scale_factor>{C_SCALE}</scale_factor>" + text[at:], encoding="utf-8")
    model, default, poses = run(None)
    tight = run(TIGHT_ACCURACY)[2]
    c_of_b = osim.CoordinateCouplerConstraint.safeDownCast(model.getConstraintSet().get("c_of_b"))
    assert c_of_b.getPropertyByName("scale_factor").toString() == str(C_SCALE), "scale_factor not read"
    data = {"opensim_version": osim.GetVersion(), "generator": "tools/opensim/coupler_reference.py",
            "osim": OSIM.name, "assembly_accuracy": float(model.get_assembly_accuracy()), "default_pose": default,
            "poses": poses, "tight_assembly_accuracy": TIGHT_ACCURACY, "poses_tight": tight,
            "clamped": clamped_cases()}
    OUT.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {OSIM.relative_to(ROOT)} and {OUT.relative_to(ROOT)}: {len(poses)} poses")


if __name__ == "__main__":
    main()
    os._exit(0)      # skip interpreter teardown: OpenSim objects shared between owners
