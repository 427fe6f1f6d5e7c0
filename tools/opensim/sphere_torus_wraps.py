"""OpenSim 4.6 reference data for the WrapSphere and WrapTorus geometry (issue 17).

Run with the OpenSim venv (``make opensim-env``), never at test time:

    .venv-opensim/bin/python tools/opensim/sphere_torus_wraps.py

Builds three small test models with the OpenSim API and writes them, as OpenSim prints
them, to ``ros2_ws/src/muscle_model/test/data/wraps/<model>.osim``, and samples them into
``ros2_ws/src/muscle_model/test/data/opensim_sphere_torus_wraps.json``, which
``test_path_sphere_torus.py`` reads (numpy only):

* ``sphere_arm``: ground → upper (PinJoint, oblique axis) → lower (PinJoint at the elbow);
  spheres on the upper body at the elbow. Muscles: ``s_all`` (quadrant all, upper → lower),
  ``s_negx`` (quadrant −x, sent round the back: OpenSim's far-side wraps, whose surface
  length it makes negative), ``s_posz`` (+z), ``s_via`` (three points: the wrap is chosen
  among the segments by the least length change), ``s_biart`` (ground → lower, over both
  joints, smaller radius), ``s_far`` (−y, points either side of the sphere's top: far-side
  wraps at some elbow angles, where OpenSim's length is negative).
* ``torus_arm``: ground → arm (PinJoint) → hand (PinJoint); muscles through the hole of a
  torus on the ground (``t_all``, quadrant all) and of one on the arm (``t_posy``, +y).
* ``sphere_cylinder_arm``: ground → upper → lower (PinJoints); a WrapCylinder on the ground
  at the shoulder and a WrapSphere on the upper body at the elbow: ``sc_cyl_first`` (the
  PathWrapSet lists the cylinder first) and ``sc_sphere_first`` (the other order), both from
  the ground to the lower body.

At each pose (a sweep of every coordinate and uniform random poses over the ranges, fixed
seed; some poses touch no wrap object): ``Muscle.getLength`` (m), ``computeMomentArm`` about
each coordinate (m), the number of points of the current path (2 per wrap object wrapped),
and every body's frame in the ground (rotation, origin) and its spatial velocity (ω, v of
its origin) for a unit speed of each coordinate: the test computes the geometry from those
frames, so it checks the wrapping, not the kinematics.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import opensim as osim

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "ros2_ws" / "src" / "muscle_model" / "test" / "data"
OUT = DATA / "opensim_sphere_torus_wraps.json"
SEED = 17
N_RANDOM = 40
N_SWEEP = 15


def _v(x) -> osim.Vec3:
    return osim.Vec3(float(x[0]), float(x[1]), float(x[2]))


def _body(model, name):
    b = osim.Body(name, 1.0, osim.Vec3(0), osim.Inertia(0.01, 0.01, 0.01))
    model.addBody(b)
    return b


def _pin(model, name, parent, loc_parent, ori_parent, child, ori_child, coord, lo, hi):
    j = osim.PinJoint(name, parent, _v(loc_parent), _v(ori_parent), child, osim.Vec3(0),
                      _v(ori_child))
    c = j.upd_coordinates(0)
    c.setName(coord)
    c.setRangeMin(lo)
    c.setRangeMax(hi)
    model.addJoint(j)
    return j


def _muscle(model, name, points, wraps):
    mus = osim.Thelen2003Muscle(name, 100.0, 0.05, 0.05, 0.0)
    for k, (frame, x) in enumerate(points):
        mus.addNewPathPoint(f"{name}-P{k + 1}", frame, _v(x))
    for w in wraps:
        mus.updGeometryPath().addPathWrap(w)
    model.addForce(mus)
    return mus


def _sphere(frame, name, radius, translation, rotation=(0, 0, 0), quadrant="all"):
    w = osim.WrapSphere()
    w.setName(name)
    w.set_radius(radius)
    w.set_translation(_v(translation))
    w.set_xyz_body_rotation(_v(rotation))
    w.set_quadrant(quadrant)
    frame.addWrapObject(w)
    return w


def _torus(frame, name, inner, outer, translation, rotation=(0, 0, 0), quadrant="all"):
    w = osim.WrapTorus()
    w.setName(name)
    w.set_inner_radius(inner)
    w.set_outer_radius(outer)
    w.set_translation(_v(translation))
    w.set_xyz_body_rotation(_v(rotation))
    w.set_quadrant(quadrant)
    frame.addWrapObject(w)
    return w


def _cylinder(frame, name, radius, length, translation, rotation=(0, 0, 0), quadrant="all"):
    w = osim.WrapCylinder()
    w.setName(name)
    w.set_radius(radius)
    w.set_length(length)
    w.set_translation(_v(translation))
    w.set_xyz_body_rotation(_v(rotation))
    w.set_quadrant(quadrant)
    frame.addWrapObject(w)
    return w


def sphere_arm():
    m = osim.Model()
    m.setName("sphere_arm")
    m.setGravity(osim.Vec3(0, 0, 0))
    g = m.getGround()
    upper, lower = _body(m, "upper"), _body(m, "lower")
    _pin(m, "shoulder", g, (0, 0, 0), (0.2, -0.3, 0.1), upper, (0, 0, 0), "q_shoulder", -1.0, 1.0)
    _pin(m, "elbow", upper, (0, -0.12, 0), (0, 0, 0), lower, (0, 0, 0), "q_elbow", -1.6, 0.9)
    s1 = _sphere(upper, "S_all", 0.02, (0, -0.12, 0))
    s2 = _sphere(upper, "S_negx", 0.016, (0.002, -0.118, 0.001), (0.1, 0.2, 0.0), "-x")
    s3 = _sphere(upper, "S_posz", 0.018, (0.0, -0.121, -0.002), (0.0, 0.0, 0.3), "+z")
    s4 = _sphere(upper, "S_via", 0.017, (0.001, -0.12, 0.0))
    s5 = _sphere(upper, "S_biart", 0.012, (0.0, -0.12, 0.0), (0.3, 0.0, 0.0))
    _muscle(m, "s_all", [(upper, (0.025, -0.04, 0.002)), (lower, (0.022, -0.06, 0.004))], [s1])
    _muscle(m, "s_negx", [(upper, (0.02, -0.05, 0.01)), (lower, (0.018, -0.05, -0.008))], [s2])
    _muscle(m, "s_posz", [(upper, (0.012, -0.06, 0.006)), (lower, (0.012, -0.05, -0.01))], [s3])
    _muscle(m, "s_via", [(upper, (0.024, -0.03, -0.003)), (upper, (0.022, -0.08, 0.0)),
                         (lower, (0.02, -0.07, 0.002))], [s4])
    _muscle(m, "s_biart", [(g, (0.03, 0.03, 0.005)), (lower, (0.017, -0.05, 0.0))], [s5])
    s6 = _sphere(upper, "S_far", 0.02, (0, -0.12, 0), quadrant="-y")
    _muscle(m, "s_far", [(upper, (-0.01769, -0.10516, 0.003)), (lower, (0.01769, 0.01484, 0.0))],
            [s6])
    return m


def torus_arm():
    m = osim.Model()
    m.setName("torus_arm")
    m.setGravity(osim.Vec3(0, 0, 0))
    g = m.getGround()
    arm, hand = _body(m, "arm"), _body(m, "hand")
    _pin(m, "pivot", g, (0, 0, -0.03), (np.pi / 2, 0, 0), arm, (np.pi / 2, 0, 0), "q_pivot",
         -1.2, 1.2)
    _pin(m, "wrist", arm, (0, 0, -0.07), (0, np.pi / 2, 0), hand, (0, np.pi / 2, 0), "q_wrist",
         -1.0, 1.0)
    t1 = _torus(g, "T_all", 0.01, 0.03, (0, 0, 0))
    t2 = _torus(arm, "T_posy", 0.008, 0.025, (0.002, 0.001, -0.02), (0.1, -0.05, 0.2), "+y")
    _muscle(m, "t_all", [(g, (0.004, 0.002, 0.05)), (arm, (0.0, -0.002, -0.05))], [t1])
    _muscle(m, "t_posy", [(arm, (0.0, 0.016, 0.03)), (hand, (0.0, 0.014, -0.03))], [t2])
    return m


def sphere_cylinder_arm():
    m = osim.Model()
    m.setName("sphere_cylinder_arm")
    m.setGravity(osim.Vec3(0, 0, 0))
    g = m.getGround()
    upper, lower = _body(m, "upper"), _body(m, "lower")
    _pin(m, "shoulder", g, (0, 0, 0), (0, 0, 0), upper, (0, 0, 0), "q_shoulder", -1.2, 1.0)
    _pin(m, "elbow", upper, (0, -0.15, 0), (0.05, 0.05, 0), lower, (0, 0, 0), "q_elbow",
         -1.5, 0.5)
    cyl = _cylinder(g, "C_shoulder", 0.018, 0.08, (0, 0, 0), (0.0, 0.1, 0.0))
    sph = _sphere(upper, "S_elbow", 0.016, (0, -0.15, 0))
    pts = lambda: [(g, (-0.03, 0.035, 0.003)), (upper, (-0.024, -0.07, 0.0)),  # noqa: E731
                   (lower, (-0.02, -0.06, 0.002))]
    _muscle(m, "sc_cyl_first", pts(), [cyl, sph])
    _muscle(m, "sc_sphere_first", [(g, (-0.028, 0.03, -0.004)), (lower, (-0.018, -0.07, 0.0))],
            [sph, cyl])
    return m


def _mat(r) -> list:
    return [[float(r.get(i, j)) for j in range(3)] for i in range(3)]


def _vec(v) -> list:
    return [float(v.get(i)) for i in range(3)]


def _describe(model, state):
    """The muscles' path points and wrap objects as the test reads them."""
    muscles = {}
    for k in range(model.getMuscles().getSize()):
        mus = model.getMuscles().get(k)
        path = mus.getGeometryPath()
        pts = []
        for i in range(path.getPathPointSet().getSize()):
            p = osim.PathPoint.safeDownCast(path.getPathPointSet().get(i))
            pts.append([p.getParentFrame().getName(), _vec(p.get_location())])
        objs = []
        for i in range(path.getWrapSet().getSize()):
            pw = path.getWrapSet().get(i)
            w = pw.getWrapObject()
            t = w.getTransform()
            transform = np.eye(4)
            transform[:3, :3] = _mat(t.R().asMat33())
            transform[:3, 3] = _vec(t.p())
            o = {"object": w.getName(), "body": w.getFrame().getName(),
                 "transform": transform.tolist(), "quadrant": w.get_quadrant(),
                 "method": pw.getMethodName() if hasattr(pw, "getMethodName") else "hybrid"}
            kind = w.getConcreteClassName()
            if kind == "WrapSphere":
                o |= {"kind": "sphere", "radius": osim.WrapSphere.safeDownCast(w).get_radius()}
            elif kind == "WrapTorus":
                wt = osim.WrapTorus.safeDownCast(w)
                o |= {"kind": "torus", "inner_radius": wt.get_inner_radius(),
                      "outer_radius": wt.get_outer_radius()}
            elif kind == "WrapCylinder":
                wc = osim.WrapCylinder.safeDownCast(w)
                o |= {"kind": "cylinder", "radius": wc.get_radius(), "length": wc.get_length()}
            else:
                raise ValueError(f"{kind} not sampled here")
            objs.append(o)
        muscles[mus.getName()] = {"points": pts, "objects": objs}
    return muscles


def sample(model) -> dict:
    state = model.initSystem()
    coords = [model.getCoordinateSet().get(i) for i in range(model.getNumCoordinates())]
    bodies = ["ground"] + [model.getBodySet().get(i).getName()
                           for i in range(model.getBodySet().getSize())]
    frames = [model.getGround()] + [model.getBodySet().get(i)
                                    for i in range(model.getBodySet().getSize())]
    lo = np.array([c.getRangeMin() for c in coords])
    hi = np.array([c.getRangeMax() for c in coords])
    poses = []
    for j in range(len(coords)):                       # a sweep of each coordinate
        for x in np.linspace(lo[j], hi[j], N_SWEEP):
            q = np.zeros(len(coords))
            q[j] = x
            poses.append(q)
    rng = np.random.default_rng(SEED)
    poses += list(rng.uniform(lo, hi, size=(N_RANDOM, len(coords))))
    muscles = [model.getMuscles().get(k) for k in range(model.getMuscles().getSize())]
    out = {"bodies": bodies, "coordinates": [c.getName() for c in coords],
           "muscles": _describe(model, state), "poses": [q.tolist() for q in poses],
           "rotation": [], "origin": [], "omega": [], "velocity": [],
           "lengths": {m.getName(): [] for m in muscles},
           "moment_arms": {m.getName(): [] for m in muscles},
           "path_points": {m.getName(): [] for m in muscles}}
    for q in poses:
        for c, x in zip(coords, q):
            c.setValue(state, float(x), False)
        for c in coords:
            c.setSpeedValue(state, 0.0)
        model.assemble(state)
        model.realizePosition(state)
        out["rotation"].append([_mat(f.getTransformInGround(state).R().asMat33())
                                for f in frames])
        out["origin"].append([_vec(f.getTransformInGround(state).p()) for f in frames])
        for m in muscles:
            out["lengths"][m.getName()].append(m.getLength(state))
            out["moment_arms"][m.getName()].append([m.computeMomentArm(state, c)
                                                    for c in coords])
            out["path_points"][m.getName()].append(
                m.getGeometryPath().getCurrentPath(state).getSize())
        om, ve = [], []
        for c in coords:
            for c2 in coords:
                c2.setSpeedValue(state, 1.0 if c2 is c else 0.0)
            model.realizeVelocity(state)
            om.append([_vec(f.getVelocityInGround(state).get(0)) for f in frames])
            ve.append([_vec(f.getVelocityInGround(state).get(1)) for f in frames])
        out["omega"].append(om)
        out["velocity"].append(ve)
    return out


def main() -> None:
    (DATA / "wraps").mkdir(parents=True, exist_ok=True)
    result = {"opensim_version": osim.__version__, "models": {}}
    for build in (sphere_arm, torus_arm, sphere_cylinder_arm):
        model = build()
        model.finalizeConnections()
        path = DATA / "wraps" / f"{model.getName()}.osim"
        model.printToXML(str(path))
        data = sample(model)
        data["osim"] = f"wraps/{path.name}"
        result["models"][model.getName()] = data
        for name, n in data["path_points"].items():
            n_pts = len(data["muscles"][name]["points"])
            frac = np.mean(np.asarray(n) > n_pts)
            print(f"{model.getName()} {name}: wrapped at {frac:.0%} of {len(n)} poses")
    OUT.write_text(json.dumps(result, indent=None, separators=(",", ":")) + "\n")
    print(f"wrote {OUT.relative_to(REPO)}")


if __name__ == "__main__":
    main()
