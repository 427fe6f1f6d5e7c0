"""The muscle paths computed exactly with their wrap ellipsoid, for the path surrogates.

Used by ``fit_paths.py`` (numpy only): reads the .osim (the project's ``arm_dynamics.osim``
for bodies, joints and path points; the wrap objects and each path's PathWrap from the XML,
which that reader does not keep) and writes the ``wraps`` entries of the ``kinematics``
block that ``muscle_model.path_wrap.WrappedPaths`` evaluates: per muscle, its fixed path
points (in the frames of the moving bodies of ``path_segments.moving_bodies``) and its
WrapEllipsoid (body, 4×4 transform from the ellipsoid's frame to that body's, semi-axes,
PathWrap method).

A muscle is computed this way when its path wraps one object, a WrapEllipsoid named in
``objects`` with quadrant ``all`` over the whole path (range −1 −1, method hybrid or axial),
and all its path points are fixed ones: its l_MT is then OpenSim's (the straight segments, one
of them wrapped) up to micrometres, switches included, and the polynomial fits only that
remainder. Also when a first wrap object (pectoralis: THORAX, on the ground) always wraps a
segment fixed relative to it (``_fixed_first_wrap``): that wrap is constant, its tangent points
become path points and the named object wraps the rest as above.
"""
from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "ros2_ws" / "src" / "arm_dynamics"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from arm_dynamics.osim import homogeneous, load_osim, rotation_xyz_body_fixed  # noqa: E402
from path_segments import moving_bodies  # noqa: E402

sys.path.insert(0, str(REPO / "ros2_ws" / "src" / "muscle_model"))
from muscle_model.path_wrap import wrap_ellipsoid, wrap_tangent_points  # noqa: E402

DEFAULT_OBJECTS = ("SHOULDER_HUMERUS",)


def _floats(text: str | None) -> list[float]:
    return [float(v) for v in (text or "").split()]


def read_wrap_ellipsoids(osim_path: str | Path) -> dict[str, dict]:
    """{name: {"body", "rotation" (xyz body-fixed, rad), "translation" (m), "radii" (m),
    "quadrant"}} of every WrapEllipsoid of the model."""
    out = {}
    for body in ET.parse(osim_path).getroot().iter("Body"):
        for w in body.iter("WrapEllipsoid"):
            out[w.get("name")] = {
                "body": body.get("name"),
                "rotation": _floats(w.findtext("xyz_body_rotation")) or [0.0, 0.0, 0.0],
                "translation": _floats(w.findtext("translation")) or [0.0, 0.0, 0.0],
                "radii": _floats(w.findtext("dimensions")),
                "quadrant": (w.findtext("quadrant") or "all").strip()}
    return out


def read_path_wraps(osim_path: str | Path) -> dict[str, list[dict]]:
    """{muscle: [{"object", "method", "range"}]} from every GeometryPath's PathWrapSet."""
    out = {}
    for elem in ET.parse(osim_path).getroot().iter():
        path = elem.find("GeometryPath")
        if path is None or elem.get("name") is None:
            continue
        out[elem.get("name")] = [
            {"object": (w.findtext("wrap_object") or "").strip(),
             "method": (w.findtext("method") or "hybrid").strip(),
             "range": [int(float(v)) for v in (w.findtext("range") or "-1 -1").split()]}
            for w in path.iter("PathWrap")]
    return out


def _model_wraps(osim_path: str | Path, coordinates: list[str], read_objects):
    """What both kinds of entry are built from: the moving bodies' base frames, the wrap
    objects (``read_objects(osim_path)``), each path's wraps and the muscles by name."""
    model = load_osim(osim_path)
    _, base = moving_bodies(model, coordinates, osim_path)
    return (base, read_objects(osim_path), read_path_wraps(osim_path),
            {m.name: m for m in model.muscles})


def wrap_kinematics(osim_path: str | Path, coordinates: list[str], muscles: list[str],
                    objects: tuple[str, ...] = DEFAULT_OBJECTS) -> list[dict]:
    """The ``wraps`` entries (module doc), one per muscle computed exactly: {"muscle" (index
    in ``muscles``), "object", "method", "body" (moving body, −1 ground), "transform" (4×4,
    ellipsoid frame → that body's frame), "radii", "points": [[body, [x, y, z]], …]}."""
    base, ellipsoids, path_wraps, by_name = _model_wraps(osim_path, coordinates,
                                                          read_wrap_ellipsoids)
    out = []
    def usable(w):
        e = ellipsoids.get(w["object"])
        return (e is not None and e["quadrant"] == "all" and w["range"] == [-1, -1]
                and w["method"] in ("hybrid", "axial"))

    def frame(e):
        body, t_body = base[e["body"]]
        return body, t_body @ homogeneous(rotation_xyz_body_fixed(np.asarray(e["rotation"])),
                                          np.asarray(e["translation"]))

    for k, name in enumerate(muscles):
        wraps = path_wraps.get(name, [])
        points = by_name[name].path_points
        if (not 1 <= len(wraps) <= 2 or wraps[-1]["object"] not in objects
                or not all(usable(w) for w in wraps)
                or any(p.kind != "PathPoint" for p in points)):
            continue
        pts = []
        for p in points:
            b, t = base[p.body]
            pts.append([b, (t @ np.append(p.location, 1.0))[:3].tolist()])
        entry = {"muscle": k}
        if len(wraps) == 2:
            fixed = _fixed_first_wrap(pts, wraps[0], ellipsoids[wraps[0]["object"]], frame)
            if fixed is None:
                continue
            pts, entry["unwrapped_segments"], entry["fixed_wrap"] = fixed
        w = wraps[-1]
        e = ellipsoids[w["object"]]
        body, transform = frame(e)
        out.append(entry | {"object": w["object"], "method": w["method"], "body": body,
                            "transform": transform.tolist(), "radii": e["radii"],
                            "points": pts})
    return out


def _fixed_first_wrap(pts: list, wrap: dict, ellipsoid: dict, frame):
    """A first wrap object that wraps a segment fixed relative to it, at every pose: the
    first segment (OpenSim wraps the first segment it meets, GeometryPath.applyWrapObjects)
    whose points are on the object's body and that meets it, with every earlier segment on
    that body too (so never met). Its wrap is then constant: (the points with its tangent
    points inserted, [index of the segment between them, which the second object then never
    wraps, as OpenSim skips it], a record), or None if the path is not like that. The
    constant excess of the surface over that chord is left to the polynomial."""
    body, transform = frame(ellipsoid)
    inv = np.linalg.inv(transform)
    axial = wrap["method"] == "axial"
    for s, ((ba, xa), (bb, xb)) in enumerate(zip(pts[:-1], pts[1:])):
        if ba != body or bb != body:
            return None
        pa = (inv @ np.append(xa, 1.0))[:3]
        pb = (inv @ np.append(xb, 1.0))[:3]
        met, _ = wrap_ellipsoid(pa[None], pb[None], ellipsoid["radii"], axial)
        if met[0]:
            t1, t2, length = wrap_tangent_points(pa[None], pb[None], ellipsoid["radii"], axial)
            t1 = (transform @ np.append(t1[0], 1.0))[:3].tolist()
            t2 = (transform @ np.append(t2[0], 1.0))[:3].tolist()
            new = pts[:s + 1] + [[body, t1], [body, t2]] + pts[s + 1:]
            return new, [s + 1], {"object": wrap["object"], "segment": s,
                                  "length_m": float(length[0])}
    return None


def read_wrap_objects(osim_path) -> dict[str, dict]:
    """{name: {"kind" ("ellipsoid" | "cylinder" | "sphere" | "torus"), "body", "rotation",
    "translation", "quadrant", "radii" | "radius" and "length" | "radius" | "inner_radius" and
    "outer_radius"}} of the model's WrapEllipsoids, WrapCylinders, WrapSpheres and WrapTori."""
    out = {}
    root = ET.parse(osim_path).getroot()
    for body in [*root.iter("Ground"), *root.iter("Body")]:
        for tag, kind in (("WrapEllipsoid", "ellipsoid"), ("WrapCylinder", "cylinder"),
                          ("WrapSphere", "sphere"), ("WrapTorus", "torus")):
            for w in body.iter(tag):
                e = {"kind": kind, "body": body.get("name"),
                     "rotation": _floats(w.findtext("xyz_body_rotation")) or [0.0] * 3,
                     "translation": _floats(w.findtext("translation")) or [0.0] * 3,
                     "quadrant": (w.findtext("quadrant") or "all").strip()}
                if kind == "ellipsoid":
                    e["radii"] = _floats(w.findtext("dimensions"))
                elif kind == "torus":
                    e["inner_radius"] = float(w.findtext("inner_radius"))
                    e["outer_radius"] = float(w.findtext("outer_radius"))
                else:
                    e["radius"] = float(w.findtext("radius"))
                    if kind == "cylinder":
                        e["length"] = float(w.findtext("length"))
                out[w.get("name")] = e
    return out


def multi_wrap_kinematics(osim_path: str | Path, coordinates: list[str], muscles: list[str],
                          names: tuple[str, ...]) -> list[dict]:
    """The ``multi_wraps`` entries of the muscles ``names`` (``muscle_model.path_multiwrap.
    MultiWrappedPaths``): {"muscle" (index in ``muscles``), "points": [[body, [x, y, z]], …],
    "objects": [{"object", "kind", "quadrant", "method", "body", "transform", "radii" |
    "radius" and "length"}, …] in PathWrapSet order}. ValueError for a path this does not
    compute as OpenSim does (a conditional or moving path point, a wrap range, an ellipsoid
    quadrant other than all)."""
    base, objects, path_wraps, by_name = _model_wraps(osim_path, coordinates, read_wrap_objects)
    out = []
    for name in names:
        if name not in by_name:
            raise ValueError(f"{osim_path}: no muscle {name!r} (--multi-wrap)")
        pts = []
        for p in by_name[name].path_points:
            if p.kind != "PathPoint":
                raise ValueError(f"{name}: path point of kind {p.kind}, only fixed ones")
            b, t = base[p.body]
            pts.append([b, (t @ np.append(p.location, 1.0))[:3].tolist()])
        objs = []
        for w in path_wraps.get(name, []):
            if w["range"] != [-1, -1]:
                raise ValueError(f"{name}: wrap {w['object']} range {w['range']}, only -1 -1")
            e = objects[w["object"]]
            if e["kind"] == "ellipsoid" and e["quadrant"] != "all":
                raise ValueError(f"{name}: ellipsoid {w['object']} quadrant {e['quadrant']}")
            b, t_body = base[e["body"]]
            t = t_body @ homogeneous(rotation_xyz_body_fixed(np.asarray(e["rotation"])),
                                     np.asarray(e["translation"]))
            objs.append({"object": w["object"], "kind": e["kind"], "quadrant": e["quadrant"],
                         "method": w["method"], "body": b, "transform": t.tolist()}
                        | {k: e[k] for k in ("radii", "radius", "length", "inner_radius",
                                             "outer_radius") if k in e})
        out.append({"muscle": muscles.index(name), "points": pts, "objects": objs})
    return out
