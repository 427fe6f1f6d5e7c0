"""Scale an OpenSim model's segments the way OpenSim's Scale tool does (XML in, XML out).

What OpenSim 4.6 does in ``Model::scale(state, scaleSet, preserveMassDist=false)`` (the
ScaleTool's ModelScaler with manual scale factors; P 2.2 last paragraph), for per-body scale
factors s_B = (s_x, s_y, s_z) (bodies not named keep 1 1 1):

* joint frames: a joint's frame in its parent body P is moved to s_P ⊙ p, its frame in the
  child body B to s_B ⊙ p (OpenSim 3: ``location_in_parent`` / ``location``; OpenSim 4: the
  ``translation`` of each ``PhysicalOffsetFrame`` by the factors of the body it is attached
  to); orientations are unchanged; the ellipsoid radii of an ``EllipsoidJoint`` /
  ``ScapulothoracicJoint`` → s_P ⊙ r, P the body of the parent frame, and then the
  ScapulothoracicJoint's winging axis origin (o_x, o_y) → (s_C,x o_x, s_C,y o_y), C the child's
  body (each only if that body has factors, as OpenSim's ``extendScale``);
* markers, path points and conditional path points: location p on body B → s_B ⊙ p; a
  ``MovingPathPoint``'s x, y, z location functions × s_B's x, y, z (a MultiplierFunction's
  scale multiplied, any other function wrapped in one, as OpenSim's ``extendScale``);
* wrap objects on body B: translation → s_B ⊙ t; dimensions as OpenSim's ``WrapEllipsoid``,
  ``WrapCylinder``, ``WrapTorus`` (``extendScale``): with R the wrap frame's orientation in B
  and a_i = |R[:, i] ⊙ s_B| the scale of the wrap frame's axis i, an ellipsoid's semi-axis i
  → a_i · d_i, a cylinder's length → a_z · L and radius → (a_x + a_y)/2 · r, a torus'
  inner and outer radii → (a_x + a_y)/2 · r (the torus lies in its x-y plane); with uniform
  s_B every one is multiplied by s;
* bodies: mass centre → s_B ⊙ c; mass × s_x s_y s_z (``Body::scaleInertialProperties`` with
  scaleMass: the body's density is kept) or, preserving the mass distribution, kept and then
  all masses × final/total; inertia about the mass centre × s² · (mass ratio)
  for a uniform s (``scale_inertia``; a 3-vector s is supported only for bodies without inertia);
  display geometry ``scale_factors`` ⊙ s_B;
* muscles: optimal fibre length and tendon slack length × the path-length ratio
  l_MT(scaled) / l_MT(unscaled) at the default pose (``Muscle::extendPostScale``). OpenSim's
  ratio is that of its wrapped path; this module takes the ratios as an argument
  (``length_ratios``), and :func:`polyline_length_ratios` gives the ratio of the straight
  paths through the active path points (equal to OpenSim's where no wrap surface touches the
  path at the default pose).

``tools/opensim/scale_reference.py`` runs OpenSim's own ``Model.scale`` with the same factors
and commits what it computes; ``test/test_osim_scaling.py`` compares. The seed-specific
choices (which segment length, masses, inertias, joint limits) are data, see
``models/macaque-arm/derivation.yaml`` and :mod:`neuromuscular_bringup.macaque_arm`.
XML parsing only (``xml.etree``), comments are kept.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from .osim import OsimError, OsimModel, body_transforms, path_point_location, rotation_xyz_body_fixed

WRAP_CLASSES = ("WrapEllipsoid", "WrapCylinder", "WrapTorus", "WrapSphere")


# ---------------------------------------------------------------- XML in and out

def read_tree(path: str | Path) -> ET.ElementTree:
    """The XML tree of an .osim file, comments kept (errors name the file)."""
    p = Path(path)
    try:
        parser = ET.XMLParser(target=ET.TreeBuilder(insert_comments=True))
        return ET.parse(p, parser=parser)
    except FileNotFoundError:
        raise OsimError(f"{p}: no such .osim file") from None
    except ET.ParseError as exc:
        raise OsimError(f"{p}: not well-formed XML: {exc}") from None


def tree_text(tree: ET.ElementTree) -> str:
    """The XML text of ``tree`` (with an XML declaration)."""
    return '<?xml version="1.0" encoding="UTF-8" ?>\n' + ET.tostring(tree.getroot(), encoding="unicode") + "\n"


def _vec(text: str | None, n: int, where: str) -> np.ndarray:
    try:
        v = np.array([float(s) for s in (text or "").split()], dtype=float)
    except ValueError:
        raise OsimError(f"{where}: not numbers: {text!r}") from None
    if v.size != n:
        raise OsimError(f"{where}: expected {n} numbers, got {text!r}")
    return v


def _fmt(values) -> str:
    """Numbers as OpenSim writes them (space separated), 15 significant digits."""
    return " " + " ".join(f"{float(v):.15g}" for v in np.atleast_1d(values))


def _set_vec(elem: ET.Element, tag: str, value: np.ndarray) -> None:
    child = elem.find(tag)
    if child is None:
        child = ET.SubElement(elem, tag)
    child.text = _fmt(value)


def _version(tree: ET.ElementTree, source: str) -> int:
    root = tree.getroot()
    if root.tag != "OpenSimDocument" or root.find("Model") is None:
        raise OsimError(f"{source}: not an OpenSimDocument with a Model")
    return int(root.get("Version", "0"))


def _objects(parent: ET.Element | None) -> list[ET.Element]:
    if parent is None:
        return []
    objs = parent.find("objects")
    return list(objs) if objs is not None else []


def _last(path: str | None) -> str:
    return (path or "").strip().rstrip("/").split("/")[-1]


def _bodies(model: ET.Element) -> list[ET.Element]:
    return _objects(model.find("BodySet"))


# ---------------------------------------------------------------- scale factors

def _scale_moving_point(point: ET.Element, factor: np.ndarray, where: str) -> None:
    """A MovingPathPoint's location functions × the body's factor per axis, as OpenSim's
    ``MovingPathPoint::extendScale``: a ``MultiplierFunction``'s ``scale`` multiplied, any
    other function wrapped in a MultiplierFunction of that scale (what OpenSim writes)."""
    for axis, s in zip("xyz", factor):
        holder = point.find(f"{axis}_location")
        fn = next(iter(holder), None) if holder is not None else None
        if fn is None:
            raise OsimError(f"{where}/{axis}_location: no function to scale")
        if fn.tag == "MultiplierFunction":
            scale = fn.find("scale")
            value = float(scale.text) if scale is not None and (scale.text or "").strip() else 1.0
            _set_vec(fn, "scale", np.array([value * s]))
        else:
            holder.remove(fn)
            wrapper = ET.SubElement(holder, "MultiplierFunction")
            ET.SubElement(wrapper, "function").append(fn)
            ET.SubElement(wrapper, "scale").text = _fmt(np.array([s]))


def factor_of(factors: Mapping[str, np.ndarray], body: str) -> np.ndarray:
    """s_B of ``body`` (1 1 1 if not named)."""
    return np.asarray(factors.get(body, np.ones(3)), dtype=float)


def normalized_factors(factors: Mapping[str, float | list[float]], bodies: set[str],
                       source: str) -> dict[str, np.ndarray]:
    """Per-body 3-vectors from a number (uniform) or 3 numbers per body; every name must be a
    body of the model and every factor positive."""
    out = {}
    for name, f in factors.items():
        if name not in bodies:
            raise OsimError(f"{source}: scale factor for {name!r}, which is not a body "
                            f"(bodies: {sorted(bodies)})")
        v = np.full(3, float(f)) if np.isscalar(f) else np.asarray(f, dtype=float)
        if v.shape != (3,) or not np.all(v > 0):
            raise OsimError(f"{source}: scale factor of {name!r} must be one or three positive "
                            f"numbers, got {f!r}")
        out[name] = v
    return out


def wrap_axis_scales(orientation: np.ndarray, s: np.ndarray) -> np.ndarray:
    """a_i = |R[:, i] ⊙ s|: the scale of the wrap frame's axis i under body factors ``s``
    (R = body-fixed XYZ rotation of the wrap frame in its body, OpenSim's xyz_body_rotation)."""
    r = rotation_xyz_body_fixed(orientation)
    return np.linalg.norm(r * s[:, None], axis=0)


def scale_inertia(inertia: np.ndarray, s: np.ndarray, mass_ratio: float, where: str) -> np.ndarray:
    """Inertia about the mass centre after scaling by ``s``: × s² · mass_ratio for a uniform s
    (every length × s); a zero inertia stays zero. A non-uniform s raises (OpenSim scales
    the principal moments per axis; not needed by the shipped models)."""
    if not np.any(inertia):
        return inertia.copy()
    if np.ptp(s) > 0:
        raise OsimError(f"{where}: non-uniform scale factors {s.tolist()} on a body with inertia: "
                        "only uniform factors are supported for inertias")
    return inertia * (s[0] ** 2) * mass_ratio


# ---------------------------------------------------------------- the scaling

def scale_tree(tree: ET.ElementTree, factors: Mapping[str, float | list[float]],
               length_ratios: Mapping[str, float] | None = None, source: str = "<tree>",
               preserve_mass_distribution: bool = False, final_mass: float | None = None
               ) -> ET.ElementTree:
    """Scale the model in ``tree`` in place by per-body ``factors`` (module docstring) and
    return it. ``length_ratios``: muscle name → l_MT(scaled)/l_MT(unscaled) at the default
    pose for l_opt and l_s; every muscle of the model must have one (None: l_opt, l_s kept).

    Masses as OpenSim's ``Model::scale(s, set, preserveMassDist, finalMass)``: by default each
    body keeps its density (mass × s_x s_y s_z); with ``preserve_mass_distribution`` the masses
    are kept (inertias × s² only) and, with ``final_mass`` (kg), every body's mass and inertia
    are then multiplied by final_mass / (sum of the body masses), the Scale tool's
    "preserve mass distribution" with the subject's mass."""
    version = _version(tree, source)
    model = tree.getroot().find("Model")
    bodies = _bodies(model)
    names = {b.get("name", "") for b in bodies} | {"ground"}
    s_of = normalized_factors(factors, names, source)
    if version >= 40000:
        ground = model.find("Ground")
        if ground is not None:
            _scale_wraps(ground, factor_of(s_of, ground.get("name", "ground")), source)
    for b in bodies:
        name = b.get("name", "")
        s = factor_of(s_of, name)
        _scale_body(b, s, source, scale_mass=not preserve_mass_distribution)
        _scale_wraps(b, s, source)
        if version < 40000:
            joint_wrapper = b.find("Joint")
            for j in list(joint_wrapper) if joint_wrapper is not None else []:
                parent = (j.findtext("parent_body") or "").strip()
                where = f"{source}: {j.tag} {j.get('name')!r}"
                for tag, fac in (("location_in_parent", factor_of(s_of, parent)), ("location", s)):
                    if j.find(tag) is not None:
                        _set_vec(j, tag, fac * _vec(j.findtext(tag), 3, f"{where}/{tag}"))
                _scale_joint_surface(j, s_of, parent, name, where)
    if version >= 40000:
        for j in _objects(model.find("JointSet")):
            frames = j.find("frames")
            for f in list(frames) if frames is not None else []:
                if f.find("translation") is None:
                    continue
                body = _last(f.findtext("socket_parent"))
                where = f"{source}: {j.get('name')!r}/{f.get('name')!r}/translation"
                _set_vec(f, "translation", factor_of(s_of, body) * _vec(f.findtext("translation"), 3, where))
            _scale_joint_surface(j, s_of, _joint_body(j, "socket_parent_frame"), _joint_body(j, "socket_child_frame"),
                                 f"{source}: {j.tag} {j.get('name')!r}")
    for mk in _objects(model.find("MarkerSet")):
        body = _last(mk.findtext("socket_parent_frame") or mk.findtext("body"))
        where = f"{source}: Marker {mk.get('name')!r}/location"
        _set_vec(mk, "location", factor_of(s_of, body) * _vec(mk.findtext("location"), 3, where))
    for force in _objects(model.find("ForceSet")):
        gp = force.find("GeometryPath")
        if gp is None:
            continue
        for p in _objects(gp.find("PathPointSet")):
            where = f"{source}: {force.get('name')!r}/{p.tag} {p.get('name')!r}"
            body = _last(p.findtext("socket_parent_frame") or p.findtext("body"))
            if p.tag == "MovingPathPoint":
                _scale_moving_point(p, factor_of(s_of, body), where)
                continue
            if p.tag not in ("PathPoint", "ConditionalPathPoint"):
                raise OsimError(f"{where}: scaling a {p.tag} is not supported")
            _set_vec(p, "location", factor_of(s_of, body) * _vec(p.findtext("location"), 3, f"{where}/location"))
    if preserve_mass_distribution and final_mass is not None and final_mass > 0:
        total = sum(float(b.findtext("mass") or 0.0) for b in bodies)
        if total <= 0:
            raise OsimError(f"{source}: final_mass {final_mass} for a model without mass")
        for b in bodies:
            _multiply_mass(b, final_mass / total, source)
    if length_ratios is not None:
        scale_muscle_lengths(tree, length_ratios, source)
    return tree


#: joint type → its ellipsoid radii property, scaled by the parent body's factors
JOINT_RADII = {"EllipsoidJoint": "radii_x_y_z", "ScapulothoracicJoint": "thoracic_ellipsoid_radii_x_y_z"}
WINGING_ORIGIN = "scapula_winging_axis_origin"


def _joint_body(j: ET.Element, socket: str) -> str:
    """The body an OpenSim 4 joint's parent or child frame (``socket``) is on."""
    ref = _last(j.findtext(socket))
    frames = j.find("frames")
    for f in list(frames) if frames is not None else []:
        if f.get("name") == ref:
            return _last(f.findtext("socket_parent"))
    return ref


def _scale_joint_surface(j: ET.Element, s_of: Mapping[str, np.ndarray], parent: str, child: str,
                         where: str) -> None:
    """OpenSim 4.6's ``extendScale`` of an EllipsoidJoint / ScapulothoracicJoint: if the parent
    body has factors s_P, the radii → s_P ⊙ r (in the parent frame's axes, its rotation
    ignored as in OpenSim); then, for a ScapulothoracicJoint, if the child body has factors s_C,
    the winging axis origin (o_x, o_y) → (s_C,x o_x, s_C,y o_y)."""
    tag = JOINT_RADII.get(j.tag)
    if tag is None or parent not in s_of:
        return
    if j.find(tag) is not None:
        _set_vec(j, tag, s_of[parent] * _vec(j.findtext(tag), 3, f"{where}/{tag}"))
    if j.tag == "ScapulothoracicJoint" and child in s_of and j.find(WINGING_ORIGIN) is not None:
        _set_vec(j, WINGING_ORIGIN, s_of[child][:2] * _vec(j.findtext(WINGING_ORIGIN), 2, f"{where}/{WINGING_ORIGIN}"))


def _multiply_mass(b: ET.Element, factor: float, source: str) -> None:
    """Body mass and inertia × factor (OpenSim's ``Body::scaleMass``)."""
    where = f"{source}: Body {b.get('name')!r}"
    if b.find("mass") is None:
        return
    b.find("mass").text = _fmt(float(b.findtext("mass")) * factor).strip()
    if b.find("inertia") is not None:
        _set_vec(b, "inertia", factor * _vec(b.findtext("inertia"), 6, f"{where}/inertia"))
    for k in ("xx", "yy", "zz", "xy", "xz", "yz"):
        e = b.find(f"inertia_{k}")
        if e is not None:
            e.text = _fmt(float(e.text) * factor).strip()


def scale_muscle_lengths(tree: ET.ElementTree, length_ratios: Mapping[str, float],
                         source: str = "<tree>") -> ET.ElementTree:
    """l_opt and l_s of every muscle × its path-length ratio (``Muscle::extendPostScale``);
    every muscle must have a ratio."""
    for force in _objects(tree.getroot().find("Model").find("ForceSet")):
        if force.find("optimal_fiber_length") is None:
            continue
        name = force.get("name", "")
        if name not in length_ratios:
            raise OsimError(f"{source}: no path-length ratio for muscle {name!r}")
        for tag in ("optimal_fiber_length", "tendon_slack_length"):
            e = force.find(tag)
            e.text = _fmt(float(e.text) * float(length_ratios[name])).strip()
    return tree


def _scale_body(b: ET.Element, s: np.ndarray, source: str, scale_mass: bool = True) -> None:
    where = f"{source}: Body {b.get('name')!r}"
    mass_e = b.find("mass")
    if mass_e is not None:
        mass = float(mass_e.text)
        ratio = float(abs(np.prod(s))) if scale_mass else 1.0
        mass_e.text = _fmt(mass * ratio).strip()
        if b.find("mass_center") is not None:
            _set_vec(b, "mass_center", s * _vec(b.findtext("mass_center"), 3, f"{where}/mass_center"))
        if b.find("inertia") is not None:
            i6 = _vec(b.findtext("inertia"), 6, f"{where}/inertia")
            full = _inertia(i6)
            _set_vec(b, "inertia", _six(scale_inertia(full, s, ratio, where)))
        else:
            tags = [f"inertia_{k}" for k in ("xx", "yy", "zz", "xy", "xz", "yz")]
            i6 = np.array([float(b.findtext(t) or 0.0) for t in tags])
            new = _six(scale_inertia(_inertia(i6), s, ratio, where))
            for t, v in zip(tags, new):
                if b.find(t) is not None:
                    b.find(t).text = _fmt(v).strip()
    vis = b.find("VisibleObject")                     # OpenSim 3 display geometry
    if vis is not None and vis.find("scale_factors") is not None:
        _set_vec(vis, "scale_factors", s * _vec(vis.findtext("scale_factors"), 3, f"{where}/scale_factors"))
    ag = b.find("attached_geometry")                  # OpenSim 4 meshes
    for g in list(ag) if ag is not None else []:
        if g.find("scale_factors") is not None:
            _set_vec(g, "scale_factors", s * _vec(g.findtext("scale_factors"), 3, f"{where}/{g.tag}/scale_factors"))


def _inertia(i6: np.ndarray) -> np.ndarray:
    xx, yy, zz, xy, xz, yz = i6
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def _six(m: np.ndarray) -> np.ndarray:
    return np.array([m[0, 0], m[1, 1], m[2, 2], m[0, 1], m[0, 2], m[1, 2]])


def _scale_wraps(b: ET.Element, s: np.ndarray, source: str) -> None:
    for w in _objects(b.find("WrapObjectSet")):
        where = f"{source}: Body {b.get('name')!r}/{w.tag} {w.get('name')!r}"
        if w.tag not in WRAP_CLASSES:
            raise OsimError(f"{where}: scaling a {w.tag} is not supported")
        if w.find("translation") is not None:
            _set_vec(w, "translation", s * _vec(w.findtext("translation"), 3, f"{where}/translation"))
        rot = _vec(w.findtext("xyz_body_rotation") or "0 0 0", 3, f"{where}/xyz_body_rotation")
        a = wrap_axis_scales(rot, s)
        if w.tag == "WrapEllipsoid":
            _set_vec(w, "dimensions", a * _vec(w.findtext("dimensions"), 3, f"{where}/dimensions"))
        elif w.tag == "WrapCylinder":
            w.find("radius").text = _fmt(float(w.findtext("radius")) * 0.5 * (a[0] + a[1])).strip()
            w.find("length").text = _fmt(float(w.findtext("length")) * a[2]).strip()
        elif w.tag == "WrapTorus":
            for tag in ("inner_radius", "outer_radius"):
                w.find(tag).text = _fmt(float(w.findtext(tag)) * 0.5 * (a[0] + a[1])).strip()
        else:  # WrapSphere
            if np.ptp(s) > 0:
                raise OsimError(f"{where}: a sphere scales only uniformly, factors {s.tolist()}")
            w.find("radius").text = _fmt(float(w.findtext("radius")) * s[0]).strip()


# ---------------------------------------------------------------- other edits of a model

def set_inertial_properties(tree: ET.ElementTree, body: str, mass: float, mass_center: np.ndarray,
                            inertia: np.ndarray, source: str = "<tree>") -> None:
    """Replace a body's mass (kg), mass centre (m, body frame) and inertia about the mass
    centre (3×3, kg m², body axes)."""
    version = _version(tree, source)
    for b in _bodies(tree.getroot().find("Model")):
        if b.get("name") == body:
            b.find("mass").text = _fmt(mass).strip()
            _set_vec(b, "mass_center", np.asarray(mass_center, float))
            i6 = _six(np.asarray(inertia, float))
            if version >= 40000:
                _set_vec(b, "inertia", i6)
            else:
                for k, v in zip(("xx", "yy", "zz", "xy", "xz", "yz"), i6):
                    e = b.find(f"inertia_{k}")
                    if e is None:
                        e = ET.SubElement(b, f"inertia_{k}")
                    e.text = _fmt(v).strip()
            return
    raise OsimError(f"{source}: no body {body!r}")


def set_coordinate_range(tree: ET.ElementTree, coordinate: str, lower: float, upper: float,
                         source: str = "<tree>") -> None:
    """Replace a coordinate's range (rad); its default value must stay inside."""
    for c in tree.getroot().iter("Coordinate"):
        if c.get("name") == coordinate:
            default = float(c.findtext("default_value") or 0.0)
            if not lower <= default <= upper:
                raise OsimError(f"{source}: coordinate {coordinate!r}: range [{lower}, {upper}] "
                                f"excludes its default value {default}")
            _set_vec(c, "range", np.array([lower, upper]))
            return
    raise OsimError(f"{source}: no coordinate {coordinate!r}")


def set_model_name(tree: ET.ElementTree, name: str) -> None:
    """The Model element's name attribute."""
    tree.getroot().find("Model").set("name", name)


# ---------------------------------------------------------------- measurements

def joint_centre(model: OsimModel, joint: str, values: dict[str, float] | None = None) -> np.ndarray:
    """Origin of the joint's frame in its parent body, in ground (m), at coordinate ``values``
    (default pose if None)."""
    x = body_transforms(model, values)
    for j in model.joints:
        if j.name == joint:
            return x[j.parent_body][:3, :3] @ j.parent_location + x[j.parent_body][:3, 3]
    raise OsimError(f"{model.source}: no joint {joint!r}")


def mesh_points(osim_path: str | Path, body: str) -> np.ndarray:
    """Vertices (n, 3), m, in the body frame of the display meshes (.vtp) an OpenSim 3 body
    names, with their ``transform`` and both ``scale_factors`` (the geometry's and the body's
    VisibleObject's) applied, read from the ``Geometry/`` folder next to the .osim."""
    osim_path = Path(osim_path)
    tree = read_tree(osim_path)
    for b in _bodies(tree.getroot().find("Model")):
        if b.get("name") != body:
            continue
        vis = b.find("VisibleObject")
        if vis is None:
            break
        s_body = _vec(vis.findtext("scale_factors") or "1 1 1", 3, f"{osim_path}: {body}/scale_factors")
        out = []
        for g in vis.iter("DisplayGeometry"):
            f = osim_path.parent / "Geometry" / (g.findtext("geometry_file") or "").strip()
            try:
                vtp = ET.parse(f).getroot()
            except (FileNotFoundError, ET.ParseError) as exc:
                raise OsimError(f"{f}: cannot read mesh of body {body!r}: {exc}") from None
            arr = vtp.find(".//Points/DataArray")
            if arr is None or (arr.get("format") or "ascii") != "ascii":
                raise OsimError(f"{f}: only ASCII VTK PolyData Points are read")
            p = np.array(arr.text.split(), dtype=float).reshape(-1, 3)
            t6 = _vec(g.findtext("transform") or "0 0 0 0 0 0", 6, f"{f}: transform")
            s_g = _vec(g.findtext("scale_factors") or "1 1 1", 3, f"{f}: scale_factors")
            p = (p * s_g) @ rotation_xyz_body_fixed(t6[:3]).T + t6[3:]
            out.append(p * s_body)
        if out:
            return np.concatenate(out)
        break
    raise OsimError(f"{osim_path}: body {body!r} has no display mesh")


def mesh_extent(osim_path: str | Path, body: str, axis: int = 1) -> float:
    """Extent (max − min, m) of a body's bone mesh along body axis ``axis`` (0 x, 1 y, 2 z)."""
    p = mesh_points(osim_path, body)[:, axis]
    return float(p.max() - p.min())


def active_path_points(model: OsimModel, values: dict[str, float] | None = None
                       ) -> dict[str, list[tuple[str, np.ndarray]]]:
    """Per muscle, its active path points in path order as (body, position in ground, m) at
    coordinate ``values`` (default pose if None): fixed points, and conditional points whose
    coordinate lies in their range."""
    q = {c.name: c.default_value for c in model.coordinates}
    q.update(values or {})
    x = body_transforms(model, q)
    return {m.name: [(p.body, x[p.body][:3, :3] @ path_point_location(model, p, q) + x[p.body][:3, 3])
                     for p in m.path_points
                     if p.kind != "ConditionalPathPoint" or p.range[0] <= q[p.coordinate] <= p.range[1]]
            for m in model.muscles}


def polyline_lengths(model: OsimModel, values: dict[str, float] | None = None) -> dict[str, float]:
    """Per muscle, the length of the straight path through its active path points (m) at
    coordinate ``values`` (default pose if None); wrap surfaces are not applied."""
    return {name: float(sum(np.linalg.norm(b - a) for (_, a), (_, b) in zip(pts, pts[1:])))
            for name, pts in active_path_points(model, values).items()}


def polyline_length_ratios(unscaled: OsimModel, scaled: OsimModel) -> dict[str, float]:
    """l(scaled)/l(unscaled) of :func:`polyline_lengths` at each model's default pose."""
    a, b = polyline_lengths(unscaled), polyline_lengths(scaled)
    return {k: b[k] / a[k] for k in a if a[k] > 0 and not math.isnan(a[k])}
