"""Reference generalized forces of OpenSim 4.6's passive forces for arm_dynamics.osim_forces.

Run with the OpenSim venv (``make opensim-env``), never at run or test time:

    .venv-opensim/bin/python tools/opensim/passive_force_reference.py

One small model per force class (``Ligament`` with OpenSim's default force-length curve and
``LigamentCurve``, a Ligament with its own SimmSpline, ``PathSpring``, ``PathSpringWrap``, a
PathSpring over a WrapCylinder, ``SpringGeneralizedForce``,
``BushingForce`` with frame1 on ground and ``BushingBodies``, one between two moving bodies,
``PointToPointSpring``, ``CoordinateLimitForce`` on q2 with limits inside the sampled range,
``ExpressionBushing``, an ExpressionBasedBushingForce between two moving bodies with nonlinear,
coupled Lepton expressions),
and ``SpringBall`` and ``LimitBall``, a SpringGeneralizedForce and a CoordinateLimitForce on a
BallJoint's second angle (of a one-body model: OpenSim's speeds u are there the angular
velocity, q̇ = N u, and τ = M Δu̇ is per u); the
others on the same three-body chain built with OpenSim's API: ``b1`` on ground
by a PinJoint about z, ``b2`` on ``b1`` by a PinJoint whose frames turn its axis to b1's x,
``b3`` on ``b2`` by a PinJoint about b2's y, every joint frame a PhysicalOffsetFrame with a
non-trivial translation (and rotation). Pin joints: OpenSim's generalized speeds are the
coordinates' rates, so its mobility forces are the generalized forces conjugate to q̇. The
model with its one force is written with ``Model.print`` to
``ros2_ws/src/arm_dynamics/test/data/passive_forces/<Class>.osim`` and read back from that
file, so OpenSim evaluates what the project reads.

At :data:`N_STATES` random states (q in ±:data:`Q_RANGE` rad, OpenSim's speeds u in
±:data:`U_RANGE` rad/s, seeded; recorded as "qdot", which they are but on the BallJoint) the force's generalized forces are τ = M (u̇_with − u̇_without): the accelerations
(``realizeAcceleration``) with the force applied and with it switched off
(``Force.setAppliesForce(state, False)``) at the same state, times the mass matrix
(``SimbodyMatterSubsystem.calcM``); gravity, Coriolis and every other term cancel; and
u̇_with itself (the model's forward dynamics with the force, gravity on). Per
state also the path length, lengthening speed and tension (Ligament, PathSpring), the
deflection and deflection rate (BushingForce). And a short forward simulation of each model
(:func:`simulate`, accuracy 1e-8). Written to
``ros2_ws/src/arm_dynamics/test/data/passive_force_reference.json``; the tests read it with
numpy only.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import opensim as osim

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "ros2_ws/src/arm_dynamics/test/data"
MODELS = DATA / "passive_forces"
OUT = DATA / "passive_force_reference.json"
N_STATES = 16
SIM_Q0, SIM_U0 = (0.3, -0.4, 0.5), (0.5, -0.5, 1.0)     # rad, rad/s: the simulations' start
SIM_TIMES = (0.1, 0.2)                                    # s
SIM_ACCURACY = 1e-8
Q_RANGE = 0.9          # rad
U_RANGE = 1.5          # rad/s
_KEEP: list = []       # OpenSim objects handed to owners: kept alive, never freed twice

#: (parent, child, parent frame (translation, orientation), child frame, coordinate)
JOINTS = (("ground", "b1", ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), ((0.0, 0.25, 0.0), (0.0, 0.0, 0.0)), "q1"),
          ("b1", "b2", ((0.01, -0.25, 0.02), (0.0, 1.5707963267948966, 0.0)),
           ((0.0, 0.2, 0.0), (0.0, 1.5707963267948966, 0.0)), "q2"),
          ("b2", "b3", ((0.0, -0.2, 0.0), (1.5707963267948966, 0.0, 0.0)),
           ((0.02, 0.15, 0.0), (1.5707963267948966, 0.0, 0.0)), "q3"))
BODIES = {"b1": (1.5, (0.0, 0.0, 0.01), (0.03, 0.01, 0.03)), "b2": (1.0, (0.01, 0.0, 0.0), (0.02, 0.008, 0.02)),
          "b3": (0.6, (0.0, -0.02, 0.0), (0.01, 0.004, 0.01))}
#: path points: (name, body, location m)
LIGAMENT_PATH = (("origin", "ground", (0.04, 0.02, 0.03)), ("via", "b1", (0.03, -0.1, 0.03)),
                 ("mid", "b2", (0.02, 0.05, 0.03)), ("insertion", "b3", (0.02, 0.0, 0.01)))
SPRING_PATH = (("origin", "b1", (-0.03, 0.05, 0.0)), ("insertion", "b2", (-0.03, -0.05, 0.02)))
LIGAMENT = {"resting_length": 0.95, "pcsa_force": 250.0}
LIGAMENT_CURVE_RESTING_LENGTH = 1.05   # m, of "LigamentCurve" (its curve is steep near 1)
#: the force-length curve (l/resting_length, force/pcsa_force) of "LigamentCurve" (SimmSpline knots)
LIGAMENT_CURVE = ((0.95, 0.0), (1.0, 0.0), (1.02, 0.1), (1.04, 0.35), (1.06, 0.8), (1.1, 1.5))
PATH_SPRING = {"resting_length": 0.45, "stiffness": 800.0, "dissipation": 0.6}
#: "PathSpringWrap": b1 → b2 over a WrapCylinder on b1 along the b1-b2 joint axis (b1's x)
WRAP_SPRING = {"resting_length": 0.15, "path": (("origin", "b1", (0.0, -0.1, 0.04)), ("insertion", "b2", (0.0, 0.1, 0.04))),
               "radius": 0.03, "length": 0.1, "translation": (0.01, -0.25, 0.02), "rotation": (0.0, 1.5707963267948966, 0.0),
               "quadrant": "-x"}
SPRING_GF = {"coordinate": "q2", "stiffness": 3.0, "rest_length": 0.2, "viscosity": 0.4}
BUSHING = {"frame1": ("ground", (0.02, -0.3, 0.01), (0.1, 0.2, -0.1)),
           "frame2": ("b2", (0.0, 0.05, 0.02), (-0.2, 0.1, 0.3)),
           "rotational_stiffness": (2.0, 3.0, 4.0), "translational_stiffness": (100.0, 200.0, 300.0),
           "rotational_damping": (0.1, 0.2, 0.3), "translational_damping": (5.0, 6.0, 7.0)}

#: "BushingBodies": between two moving bodies, b1 and b3 (frame2 at b3's origin)
BUSHING_BODIES = {"frame1": ("b1", (0.01, -0.2, 0.03), (0.2, -0.1, 0.3)),
                  "frame2": ("b3", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
                  "rotational_stiffness": (5.0, 1.0, 2.5), "translational_stiffness": (400.0, 50.0, 150.0),
                  "rotational_damping": (0.3, 0.05, 0.2), "translational_damping": (2.0, 9.0, 4.0)}
#: "PointToPointSpring": b1 to b3, rest length between the states' distances (pulls and pushes)
P2P_SPRING = {"point1": ("b1", (0.02, -0.1, 0.03)), "point2": ("b3", (-0.01, 0.05, 0.02)),
              "stiffness": 350.0, "rest_length": 0.64}
#: "ExpressionBushing": an ExpressionBasedBushingForce, b1 to b3, its six expressions of the
#: deflections (Lepton syntax, no whitespace: OpenSim strips it) and its dampings
EXPRESSION_BUSHING = {"frame1": ("b1", (0.01, -0.2, 0.03), (0.2, -0.1, 0.3)),
                      "frame2": ("b3", (0.02, 0.1, -0.01), (-0.1, 0.2, 0.1)),
                      "Mx_expression": "1.5*theta_x+0.8*theta_x^3",
                      "My_expression": "2*sin(theta_y)+0.3*theta_x*theta_y",
                      "Mz_expression": "0.5*theta_z+step(theta_z)*square(theta_z)",
                      "Fx_expression": "120*delta_x+4000*delta_x^3",
                      "Fy_expression": "-delta_y^2*30+80*delta_y+exp(delta_y)-1-20*delta_x*delta_y",
                      # -delta_y^2*30: (-(delta_y^2))*30, unary minus binds below ^ and above *
                      "Fz_expression": "150*delta_z+sqrt(delta_z^2+1e-4)-0.01",
                      "rotational_damping": (0.1, 0.15, 0.2), "translational_damping": (3.0, 4.0, 5.0)}
#: "CoordinateLimitForce" on q2 (OpenSim's units: degrees, N m/deg, N m s/deg): limits and
#: transitions inside ±Q_RANGE, so the states are free, in a transition and past it (and the
#: simulation, q2 from -23°, in the lower transition)
LIMIT_FORCE = {"coordinate": "q2", "upper_limit": 25.0, "upper_stiffness": 0.3, "lower_limit": -15.0,
               "lower_stiffness": 0.5, "damping": 0.02, "transition": 15.0}

#: the properties each model's force is built with, as recorded in the JSON
PROPERTIES = {"Ligament": LIGAMENT,
              "LigamentCurve": {**LIGAMENT, "resting_length": LIGAMENT_CURVE_RESTING_LENGTH,
                                "force_length_curve": [list(p) for p in LIGAMENT_CURVE]},
              "PathSpring": PATH_SPRING,
              "PathSpringWrap": {**PATH_SPRING, "resting_length": WRAP_SPRING["resting_length"]},
              "SpringGeneralizedForce": SPRING_GF,
              "SpringBall": SPRING_GF,
              "BushingForce": BUSHING,
              "BushingBodies": BUSHING_BODIES,
              "PointToPointSpring": P2P_SPRING,
              "CoordinateLimitForce": LIMIT_FORCE,
              "LimitBall": LIMIT_FORCE,
              "ExpressionBushing": EXPRESSION_BUSHING}


def _v3(v) -> osim.Vec3:
    return osim.Vec3(*[float(x) for x in v])


def skeleton(name: str) -> osim.Model:
    """The three-body chain of the module docstring."""
    model = osim.Model()
    model.setName(name)
    bodies = {"ground": model.getGround()}
    for b, (mass, com, inertia) in BODIES.items():
        body = osim.Body(b, mass, _v3(com), osim.Inertia(*inertia))
        _KEEP.append(body)
        model.addBody(body)
        bodies[b] = body
    for parent, child, (pl, po), (cl, co), coord in JOINTS:
        j = osim.PinJoint(f"{parent}_{child}", bodies[parent], _v3(pl), _v3(po), bodies[child], _v3(cl), _v3(co))
        j.updCoordinate().setName(coord)
        j.updCoordinate().setRangeMin(-3.0)
        j.updCoordinate().setRangeMax(3.0)
        _KEEP.append(j)
        model.addJoint(j)
    return model


def _path(force, model: osim.Model, points) -> None:
    path = force.updGeometryPath()
    for name, body, loc in points:
        path.appendNewPathPoint(name, _frame(model, body), _v3(loc))


def _frame(model: osim.Model, body: str) -> osim.PhysicalFrame:
    return model.getGround() if body == "ground" else model.getBodySet().get(body)


def _transform(translation, orientation) -> osim.Transform:
    """[R, p] with R = Rx Ry Rz of the body-fixed X-Y-Z angles ``orientation``."""
    r = osim.Rotation()
    r.setRotationToBodyFixedXYZ(_v3(orientation))
    return osim.Transform(r, _v3(translation))


def ball_model(name: str) -> osim.Model:
    """"SpringBall": one body on ground by a BallJoint (OpenSim's speeds are then the angular
    velocity of the body in the joint's parent frame, not q̇)."""
    model = osim.Model()
    model.setName(name)
    mass, com, inertia = BODIES["b1"]
    body = osim.Body("b1", mass, _v3(com), osim.Inertia(*inertia))
    joint = osim.BallJoint("ball", model.getGround(), _v3((0.0, 0.0, 0.0)), _v3((0.2, -0.1, 0.3)),
                           body, _v3((0.0, 0.2, 0.0)), _v3((0.0, 0.0, 0.0)))
    for i in range(3):
        joint.upd_coordinates(i).setName(f"q{i + 1}")
    _KEEP.extend([body, joint])
    model.addBody(body)
    model.addJoint(joint)
    return model


def build(kind: str) -> osim.Model:
    model = (ball_model if kind.endswith("Ball") else skeleton)(f"{kind.lower()}_reference")
    if kind.startswith("Ligament"):
        f = osim.Ligament()
        f.setName("lig")
        _path(f, model, LIGAMENT_PATH)
        f.set_resting_length(LIGAMENT["resting_length"])
        f.set_pcsa_force(LIGAMENT["pcsa_force"])
        if kind == "LigamentCurve":
            f.set_resting_length(LIGAMENT_CURVE_RESTING_LENGTH)
            curve = osim.SimmSpline()
            for x, y in LIGAMENT_CURVE:
                curve.addPoint(x, y)
            f.setForceLengthCurve(curve)
    elif kind == "PathSpring":
        f = osim.PathSpring("spring", PATH_SPRING["resting_length"], PATH_SPRING["stiffness"],
                            PATH_SPRING["dissipation"])
        _path(f, model, SPRING_PATH)
    elif kind == "PathSpringWrap":
        f = osim.PathSpring("wrapped_spring", WRAP_SPRING["resting_length"], PATH_SPRING["stiffness"],
                            PATH_SPRING["dissipation"])
        _path(f, model, WRAP_SPRING["path"])
        cyl = osim.WrapCylinder()
        cyl.setName("joint_cylinder")
        cyl.set_radius(WRAP_SPRING["radius"])
        cyl.set_length(WRAP_SPRING["length"])
        cyl.set_translation(_v3(WRAP_SPRING["translation"]))
        cyl.set_xyz_body_rotation(_v3(WRAP_SPRING["rotation"]))
        cyl.set_quadrant(WRAP_SPRING["quadrant"])
        model.getBodySet().get("b1").addWrapObject(cyl)
        f.updGeometryPath().addPathWrap(cyl)
    elif kind in ("SpringGeneralizedForce", "SpringBall"):
        f = osim.SpringGeneralizedForce(SPRING_GF["coordinate"])
        f.setName("coordinate_spring")
        f.setStiffness(SPRING_GF["stiffness"])
        f.setRestLength(SPRING_GF["rest_length"])
        f.setViscosity(SPRING_GF["viscosity"])
    elif kind == "PointToPointSpring":
        (b1, p1), (b2, p2) = P2P_SPRING["point1"], P2P_SPRING["point2"]
        f = osim.PointToPointSpring(_frame(model, b1), _v3(p1), _frame(model, b2), _v3(p2),
                                    P2P_SPRING["stiffness"], P2P_SPRING["rest_length"])
        f.setName("p2p")
    elif kind == "ExpressionBushing":
        p = EXPRESSION_BUSHING
        (b1, t1, o1), (b2, t2, o2) = p["frame1"], p["frame2"]
        f = osim.ExpressionBasedBushingForce("expression_bushing", _frame(model, b1), _v3(t1), _v3(o1),
                                             _frame(model, b2), _v3(t2), _v3(o2))
        for axis in ("Mx", "My", "Mz", "Fx", "Fy", "Fz"):
            getattr(f, f"set{axis}Expression")(p[f"{axis}_expression"])
        f.set_rotational_damping(_v3(p["rotational_damping"]))
        f.set_translational_damping(_v3(p["translational_damping"]))
    elif kind in ("CoordinateLimitForce", "LimitBall"):
        p = LIMIT_FORCE
        f = osim.CoordinateLimitForce(p["coordinate"], p["upper_limit"], p["upper_stiffness"], p["lower_limit"],
                                      p["lower_stiffness"], p["damping"], p["transition"])
        f.setName("limit")
    else:
        props = BUSHING if kind == "BushingForce" else BUSHING_BODIES
        (b1, t1, o1), (b2, t2, o2) = props["frame1"], props["frame2"]
        f = osim.BushingForce("bushing", _frame(model, b1), _transform(t1, o1), _frame(model, b2),
                              _transform(t2, o2),
                              _v3(props["translational_stiffness"]), _v3(props["rotational_stiffness"]),
                              _v3(props["translational_damping"]), _v3(props["rotational_damping"]))
    _KEEP.append(f)
    model.addForce(f)
    model.finalizeConnections()
    return model


def _vec6(v) -> list[float]:
    return [float(v.get(i)) for i in range(6)]


def samples(kind: str, rng: np.random.Generator) -> dict:
    MODELS.mkdir(parents=True, exist_ok=True)
    path = MODELS / f"{kind}.osim"
    build(kind).printToXML(str(path))
    model = osim.Model(str(path))
    state = model.initSystem()
    force = model.getForceSet().get(0)
    coords = [model.getCoordinateSet().get(i) for i in range(model.getNumCoordinates())]
    names = [c.getName() for c in coords]
    matter = model.getMatterSubsystem()
    rows = []
    for _ in range(N_STATES):
        q = rng.uniform(-Q_RANGE, Q_RANGE, len(coords))
        u = rng.uniform(-U_RANGE, U_RANGE, len(coords))
        for c, qi, ui in zip(coords, q, u):
            c.setValue(state, float(qi), False)
            c.setSpeedValue(state, float(ui))
        udot = []
        for applies in (True, False):
            force.setAppliesForce(state, applies)
            model.realizeAcceleration(state)
            udot.append(np.array([state.getUDot().get(i) for i in range(state.getNU())]))
        force.setAppliesForce(state, True)
        model.realizeAcceleration(state)
        m = osim.Matrix()
        matter.calcM(state, m)
        mm = np.array([[m.get(i, j) for j in range(m.ncol())] for i in range(m.nrow())])
        row = {"q": q.tolist(), "qdot": u.tolist(), "generalized_force": (mm @ (udot[0] - udot[1])).tolist(),
               "udot": udot[0].tolist()}
        if kind.startswith("Ligament"):
            lig = osim.Ligament.safeDownCast(force)
            row |= {"length": lig.getLength(state), "tension": lig.getTension(state)}
        elif kind.startswith("PathSpring"):
            ps = osim.PathSpring.safeDownCast(force)
            row |= {"length": ps.getLength(state), "lengthening_speed": ps.getLengtheningSpeed(state),
                    "tension": ps.getTension(state)}
        elif kind.startswith("Bushing"):
            bf = osim.BushingForce.safeDownCast(force)
            row |= {"deflection": _vec6(bf.computeDeflection(state)),
                    "deflection_rate": _vec6(bf.computeDeflectionRate(state))}
        elif kind == "ExpressionBushing":
            eb = osim.ExpressionBasedBushingForce.safeDownCast(force)
            row |= {"deflection": _vec6(eb.computeDeflection(state)),
                    "deflection_rate": _vec6(eb.computeDeflectionRate(state)),
                    "stiffness_force": _vec6(eb.calcStiffnessForce(state)),
                    "damping_force": _vec6(eb.calcDampingForce(state))}
        rows.append(row)
    return {"model": f"passive_forces/{kind}.osim", "coordinates": names, "samples": rows,
            "properties": PROPERTIES[kind], "simulation": simulate(model, coords)}


def simulate(model: osim.Model, coords) -> dict:
    """A forward simulation from (:data:`SIM_Q0`, :data:`SIM_U0`), gravity on, no controls:
    ``Manager`` at accuracy :data:`SIM_ACCURACY`, (q, q̇) at :data:`SIM_TIMES`."""
    state = model.initSystem()
    for c, qi, ui in zip(coords, SIM_Q0, SIM_U0):
        c.setValue(state, qi, False)
        c.setSpeedValue(state, ui)
    state.setTime(0.0)
    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(SIM_ACCURACY)
    manager.initialize(state)
    out = {"q0": list(SIM_Q0), "qdot0": list(SIM_U0), "accuracy": SIM_ACCURACY, "times": list(SIM_TIMES),
           "q": [], "qdot": []}
    for t in SIM_TIMES:
        state = manager.integrate(t)
        out["q"].append([c.getValue(state) for c in coords])
        out["qdot"].append([c.getSpeedValue(state) for c in coords])
    return out


#: expressions covering Lepton's operators and functions (arm_dynamics.lepton.FUNCTIONS), six
#: per ExpressionBasedBushingForce, arguments kept inside the functions' domains
LEPTON_SETS = (("sqrt(2+theta_x)", "exp(theta_y)", "log(2+theta_z)", "sin(delta_x)", "cos(delta_y)", "tan(0.5*delta_z)"),
               ("sec(theta_x)", "csc(1+theta_y^2)", "cot(1+theta_z^2)", "asin(0.5*delta_x)", "acos(0.5*delta_y)",
                "atan(delta_z)"),
               ("sinh(theta_x)", "cosh(theta_y)", "tanh(theta_z)", "erf(delta_x)", "erfc(delta_y)", "step(delta_z)"),
               ("delta(theta_x-theta_x)+delta(theta_x)", "square(theta_y)", "cube(theta_z)", "recip(2+delta_x)",
                "min(delta_x,delta_y)", "max(delta_y,delta_z)"),
               ("abs(theta_x)", "-theta_y^2", "2^3^0.5-theta_x/theta_y/2", "-(delta_x+1)^-2*3", "1e-1*delta_y-2.5e+0",
                "delta_z*-2"))


def lepton_samples(n: int = 6) -> list[dict]:
    """Per set of :data:`LEPTON_SETS`: an ExpressionBasedBushingForce ground → b3 of the chain
    with those expressions, at ``n`` random states: its deflection and ``calcStiffnessForce``
    (−f_k)."""
    rng = np.random.default_rng(17)
    out = []
    for k, exprs in enumerate(LEPTON_SETS):
        model = skeleton(f"lepton_{k}")
        f = osim.ExpressionBasedBushingForce("lepton", model.getGround(), _v3((0.0, -0.5, 0.0)), _v3((0.0, 0.0, 0.0)),
                                             model.getBodySet().get("b3"), _v3((0.0, 0.0, 0.0)), _v3((0.0, 0.0, 0.0)))
        for axis, e in zip(("Mx", "My", "Mz", "Fx", "Fy", "Fz"), exprs):
            getattr(f, f"set{axis}Expression")(e)
        _KEEP.append(f)
        model.addForce(f)
        model.finalizeConnections()
        state = model.initSystem()
        coords = [model.getCoordinateSet().get(i) for i in range(model.getNumCoordinates())]
        rows = []
        for _ in range(n):
            for c in coords:
                c.setValue(state, float(rng.uniform(-Q_RANGE, Q_RANGE)), False)
            model.realizeVelocity(state)
            rows.append({"deflection": _vec6(f.computeDeflection(state)),
                         "stiffness_force": _vec6(f.calcStiffnessForce(state))})
        out.append({"expressions": list(exprs), "samples": rows})
    return out


def main() -> None:
    rng = np.random.default_rng(20261222)
    out = {"opensim_version": osim.GetVersionAndDate(), "n_states": N_STATES,
           "forces": {k: samples(k, rng) for k in ("Ligament", "LigamentCurve", "PathSpring", "PathSpringWrap", "SpringGeneralizedForce",
                                                  "BushingForce", "BushingBodies", "SpringBall",
                                                  "PointToPointSpring", "CoordinateLimitForce", "LimitBall",
                                                  "ExpressionBushing")},
           "lepton": lepton_samples()}
    OUT.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
