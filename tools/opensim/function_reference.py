"""Reference values of OpenSim 4.6's Function classes for the tests of arm_dynamics.osim_functions.

Run with the OpenSim venv (``make opensim-env``), never at run or test time:

    .venv-opensim/bin/python tools/opensim/function_reference.py

writes ``ros2_ws/src/arm_dynamics/test/data/function_reference.json``. For each case:

* the function is built with OpenSim's API (Constant, LinearFunction, PolynomialFunction of
  degree 0-4, SimmSpline of 2, 3, 4, 5 and 12 unevenly spaced knots, PiecewiseLinearFunction,
  PiecewiseConstantFunction, MultiplierFunction over a SimmSpline, a PiecewiseLinearFunction, a
  PolynomialFunction and another MultiplierFunction), and serialised with ``dump()`` — the XML
  OpenSim writes. A ``NaturalCubicSpline`` case is XML written here (OpenSim 4 cannot write one:
  it reads the name as SimmSpline);
* that XML is read back by OpenSim (``OpenSimObject.makeObjectFromFile``) and the object read
  is evaluated: ``calcValue`` and ``calcDerivative`` of order 1 and 2 at points below, at,
  just inside (1e-14: OpenSim's "equal within error" at the ends), between and on the knots
  and above them. Evaluating what was read, not what was built, matters: OpenSim writes
  SimmSpline / piecewise knots with 6 significant digits, so the file is not the object built.

And one model (``model``): a CustomJoint whose SpatialTransform holds a SimmSpline, a
MultiplierFunction of a SimmSpline, a PolynomialFunction, LinearFunctions and Constants of two
coordinates (one rotational, one translational), written with ``Model.print`` and read back:
the XML text of the model, every TransformAxis's function evaluated as OpenSim reads it from
the file (value, d1, d2 at the coordinate samples), and the child body's transform in ground
(4×4) at a few poses. The tests parse the XML with numpy only.
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np
import opensim as osim

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "ros2_ws/src/arm_dynamics/test/data/function_reference.json"
_KEEP: list = []     # OpenSim objects handed to owners: kept alive, never freed twice


def _vec(x: float) -> osim.Vector:
    return osim.Vector(1, float(x))


def evaluate(f: osim.Function, xs: list[float]) -> dict[str, list[float]]:
    """calcValue, calcDerivative order 1 and 2 at each x."""
    d1, d2 = osim.StdVectorInt([0]), osim.StdVectorInt([0, 0])
    return {"value": [float(f.calcValue(_vec(x))) for x in xs],
            "d1": [float(f.calcDerivative(d1, _vec(x))) for x in xs],
            "d2": [float(f.calcDerivative(d2, _vec(x))) for x in xs]}


def read_back(xml: str, tmp: Path) -> osim.Function:
    """The function OpenSim reads from ``xml`` (one function element)."""
    path = tmp / "function.xml"
    path.write_text('<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40600">\n'
                    f"{xml}\n</OpenSimDocument>\n", encoding="utf-8")
    obj = osim.OpenSimObject.makeObjectFromFile(str(path))
    _KEEP.append(obj)
    return osim.Function.safeDownCast(obj)


def sample_points(knots: list[float] | None) -> list[float]:
    """Points inside and outside the knot range (a fixed grid for functions without knots)."""
    if not knots:
        return [float(v) for v in np.linspace(-3.0, 3.0, 25)]
    k = np.asarray(knots, dtype=float)
    lo, hi = float(k[0]), float(k[-1])
    span = max(hi - lo, 1.0)
    pts = [lo - span, lo - 1e-9, lo, lo + 1e-14, lo + 1e-9, hi - 1e-9, hi - 1e-14, hi, hi + 1e-9, hi + 0.5 * span]
    pts += [float(v) for v in k]
    pts += [float(v) for v in 0.5 * (k[1:] + k[:-1])]
    pts += [float(v) for v in np.linspace(lo, hi, 23)[1:-1]]
    return sorted(set(pts))


def _xy_function(cls, x: list[float], y: list[float]) -> osim.Function:
    f = cls()
    for a, b in zip(x, y):
        f.addPoint(a, b)
    return f


def _multiplier(inner: osim.Function, scale: float) -> osim.Function:
    m = osim.MultiplierFunction()
    m.setFunction(inner)
    inner.thisown = False            # the multiplier owns it now
    _KEEP.append(inner)
    m.setScale(scale)
    return m


def built_cases() -> list[tuple[str, osim.Function, list[float] | None]]:
    """(name, function built with the API, knots or None)."""
    rng = np.random.default_rng(20260717)
    x12 = np.round(np.sort(np.concatenate([[-2.0944, 0.1745], rng.uniform(-2.0944, 0.1745, 10)])), 5)
    y12 = np.round(0.02 * np.sin(2.0 * x12) + 0.004 * x12 ** 2 - 0.003, 6)
    splines = {
        "simm_2": ([-0.5, 1.25], [0.2, -0.35]),
        "simm_3": ([0.0, 0.3, 1.7], [0.1, 0.55, -0.2]),
        "simm_4": ([-1.0, -0.2, 0.1, 1.5], [0.0, 0.4, 0.35, -0.6]),
        "simm_5": ([0.0, 0.3, 1.1, 1.5, 2.4], [0.1, 0.5, -0.2, 0.0, 0.7]),
        "simm_12": (x12.tolist(), y12.tolist()),
        "simm_close_knots": ([0.0, 1e-8, 1.0, 2.0], [0.0, 1e-9, 0.5, 0.25]),
    }
    cases: list[tuple[str, osim.Function, list[float] | None]] = []
    for name, v in (("constant_0.3", 0.3), ("constant_neg", -1.25), ("constant_0", 0.0)):
        cases.append((name, osim.Constant(v), None))
    for name, (a, b) in (("linear_1_0", (1.0, 0.0)), ("linear_m1", (-1.0, 0.25)),
                         ("linear_2.5", (2.5, -0.7)), ("linear_0", (0.0, 0.4))):
        cases.append((name, osim.LinearFunction(a, b), None))
    for deg, co in enumerate(([0.7], [1.5, -0.2], [0.3, -1.2, 0.5], [-0.4, 0.1, 2.0, -0.3],
                              [0.05, -0.3, 0.2, 1.1, -0.6])):
        cases.append((f"polynomial_deg{deg}", osim.PolynomialFunction(osim.Vector(co)), None))
    for name, (x, y) in splines.items():
        cases.append((name, _xy_function(osim.SimmSpline, x, y), x))
    for name, (x, y) in (("plinear_2", ([0.0, 1.0], [1.0, 3.0])),
                         ("plinear_4", ([-1.0, 0.0, 0.5, 2.0], [0.3, -0.1, 0.4, 0.4])),
                         ("plinear_7", (x12[:7].tolist(), y12[:7].tolist()))):
        cases.append((name, _xy_function(osim.PiecewiseLinearFunction, x, y), x))
    for name, (x, y) in (("pconstant_1", ([0.5], [2.0])),
                         ("pconstant_3", ([0.0, 1.0, 2.0], [1.0, 2.0, 3.0])),
                         ("pconstant_6", ([-1.0, -0.5, 0.25, 0.5, 1.5, 3.0], [0.1, 0.2, -0.3, 0.4, 0.0, 0.6]))):
        cases.append((name, _xy_function(osim.PiecewiseConstantFunction, x, y), x))
    x, y = splines["simm_5"]
    cases.append(("multiplier_simm_5", _multiplier(_xy_function(osim.SimmSpline, x, y), 0.87), x))
    x, y = splines["simm_12"]
    cases.append(("multiplier_simm_12", _multiplier(_xy_function(osim.SimmSpline, x, y), -1.3), x))
    cases.append(("multiplier_plinear", _multiplier(_xy_function(
        osim.PiecewiseLinearFunction, [-1.0, 0.0, 0.5, 2.0], [0.3, -0.1, 0.4, 0.4]), 2.0), [-1.0, 0.0, 0.5, 2.0]))
    cases.append(("multiplier_polynomial", _multiplier(osim.PolynomialFunction(osim.Vector([0.3, -1.2, 0.5])), 1.1), None))
    x, y = splines["simm_3"]
    cases.append(("multiplier_multiplier", _multiplier(_multiplier(_xy_function(osim.SimmSpline, x, y), 0.5), 3.0), x))
    return cases


NATURAL_XML = """<NaturalCubicSpline name="function">
    <x> -1.2 -0.4 0.3 0.9 1.6</x>
    <y> 0.01 0.025 -0.004 0.012 0.03</y>
</NaturalCubicSpline>"""


def function_cases(tmp: Path) -> list[dict]:
    out = []
    for name, f, knots in built_cases():
        xml = f.dump().strip()
        g = read_back(xml, tmp)
        xs = sample_points(knots)
        out.append({"name": name, "class_built": f.getConcreteClassName(), "class_read": g.getConcreteClassName(),
                    "xml": xml, "xml_read": g.dump().strip(), "x": xs, **evaluate(g, xs)})
    g = read_back(NATURAL_XML, tmp)
    xs = sample_points([-1.2, -0.4, 0.3, 0.9, 1.6])
    out.append({"name": "natural_cubic_spline_5", "class_built": None, "class_read": g.getConcreteClassName(),
                "xml": NATURAL_XML, "xml_read": g.dump().strip(), "x": xs, **evaluate(g, xs)})
    return out


def _axis(st: osim.SpatialTransform, i: int, coords: list[str], f: osim.Function) -> None:
    ax = st.updTransformAxis(i)
    names = osim.ArrayStr()
    for c in coords:
        names.append(c)
    ax.setCoordinateNames(names)
    ax.setFunction(f)
    f.thisown = False
    _KEEP.append(f)


def model_case(tmp: Path) -> dict:
    """A one-joint model with a function of each kind on its axes (module docstring)."""
    model = osim.Model()
    model.setName("function_axes")
    body = osim.Body("link", 1.2, osim.Vec3(0.01, -0.1, 0.0), osim.Inertia(0.01, 0.02, 0.015, 0.0, 0.0, 0.0))
    st = osim.SpatialTransform()
    _axis(st, 0, ["flex"], _xy_function(osim.SimmSpline, [-1.5, -0.7, 0.0, 0.6, 1.4], [-1.4, -0.75, 0.05, 0.5, 1.5]))
    _axis(st, 1, ["flex"], osim.PolynomialFunction(osim.Vector([0.02, -0.05, 0.1, 0.0])))
    _axis(st, 2, [], osim.Constant(0.12))
    _axis(st, 3, ["flex"], _multiplier(_xy_function(osim.SimmSpline, [-1.5, -0.5, 0.5, 1.4],
                                                    [-0.01, 0.004, 0.012, 0.002]), 1.15))
    _axis(st, 4, ["slide"], osim.LinearFunction(1.0, 0.0))
    _axis(st, 5, ["flex"], _xy_function(osim.PiecewiseLinearFunction, [-1.5, 0.0, 1.4], [0.0, 0.02, -0.01]))
    joint = osim.CustomJoint("hinge_slide", model.getGround(), osim.Vec3(0.1, 0.5, 0.0), osim.Vec3(0.3, 0.2, -0.4),
                             body, osim.Vec3(0.0, 0.05, 0.0), osim.Vec3(0.0, 0.0, 0.25), st)
    model.addBody(body)
    model.addJoint(joint)
    flex, slide = joint.upd_coordinates(0), joint.upd_coordinates(1)
    flex.setName("flex")
    slide.setName("slide")
    flex.setRangeMin(-1.5)
    flex.setRangeMax(1.4)
    slide.setRangeMin(-0.05)
    slide.setRangeMax(0.05)
    model.finalizeConnections()
    path = tmp / "function_axes.osim"
    model.printToXML(str(path))
    text = path.read_text(encoding="utf-8")
    loaded = osim.Model(str(path))
    _KEEP.append(loaded)
    state = loaded.initSystem()
    j = osim.CustomJoint.safeDownCast(loaded.getJointSet().get("hinge_slide"))
    lst = j.getSpatialTransform()
    q_flex = [float(v) for v in np.linspace(-1.8, 1.7, 15)]
    axes = []
    for i in range(6):
        ax = lst.getTransformAxis(i)
        names = ax.getCoordinateNames()
        axes.append({"name": ax.getName(), "coordinates": [names.getValue(k) for k in range(names.size())],
                     "class": ax.getFunction().getConcreteClassName(), "x": q_flex,
                     **evaluate(ax.getFunction(), q_flex)})
    poses = []
    for qf, qs in ((0.0, 0.0), (-1.2, 0.03), (0.45, -0.02), (1.3, 0.01), (1.6, 0.04), (-1.7, -0.01)):
        loaded.getCoordinateSet().get("flex").setValue(state, qf, False)
        loaded.getCoordinateSet().get("slide").setValue(state, qs, False)
        loaded.realizePosition(state)
        t = loaded.getBodySet().get("link").getTransformInGround(state)
        r, p = t.R(), t.p()
        poses.append({"flex": qf, "slide": qs,
                      "X_GB": [[float(r.get(a, b)) for b in range(3)] + [float(p.get(a))] for a in range(3)]
                      + [[0.0, 0.0, 0.0, 1.0]]})
    return {"osim": text, "axes": axes, "poses": poses}


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        data = {"opensim_version": osim.GetVersion(), "generator": "tools/opensim/function_reference.py",
                "functions": function_cases(tmp), "model": model_case(tmp)}
    OUT.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)}: {len(data['functions'])} functions, "
          f"{len(data['model']['axes'])} axes, {len(data['model']['poses'])} poses")


if __name__ == "__main__":
    main()
    os._exit(0)      # skip interpreter teardown: OpenSim objects shared between owners
