"""Markers added to an OpenSim model without editing its file (ROS-free).

Two sources, one semantics — OpenSim 4.6's ``Model::updateMarkerSet``: a marker whose name the
model's MarkerSet already has replaces it, any other is appended:

* a body file's ``markers:`` list (:class:`neuromuscular_common.body.BodyMarker`: name, body,
  location in the body's frame in m, ``fixed``), read wherever the body's model is read
  (:func:`arm_dynamics.skeleton.plant_model`), so the plant, IK and ``nmloop scale`` see them;
* a ScaleTool's ``GenericModelMaker/marker_set_file``, an OpenSim ``MarkerSet`` document
  (:func:`read_marker_set_file`), added to the generic model before it is scaled, as OpenSim's
  ScaleTool adds it.

``fixed`` is OpenSim's Marker property: a marker that is not fixed is moved by the ScaleTool's
MarkerPlacer onto the subject's static pose (:mod:`arm_dynamics.scale_settings`).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Iterable

import numpy as np

from neuromuscular_common.body import BodyMarker

from .osim import OsimError


def _fmt(v: Iterable[float]) -> str:
    return " ".join(repr(float(x)) for x in v)


def _model(root: ET.Element, source: str) -> tuple[ET.Element, int]:
    model = root.find("Model")
    if root.tag != "OpenSimDocument" or model is None:
        raise OsimError(f"{source}: not an OpenSim model document (OpenSimDocument/Model)")
    return model, int(root.get("Version", "0") or 0)


def add_markers(root: ET.Element, markers: Iterable[BodyMarker], source: str) -> None:
    """Put ``markers`` into the MarkerSet of the .osim document ``root`` (module docstring:
    same name replaced, others appended), in the model's own format (OpenSim 4:
    ``socket_parent_frame``; OpenSim 3: ``body``). Raises OsimError naming ``source`` and the
    marker when its body is not a body of the model."""
    model, version = _model(root, source)
    bodies = {b.get("name") for b in model.iter("Body")}
    ground = model.find("Ground")
    bodies.add(ground.get("name", "ground") if ground is not None else "ground")
    marker_set = model.find("MarkerSet")
    if marker_set is None:
        marker_set = ET.SubElement(model, "MarkerSet", name="markerset")
    objects = marker_set.find("objects")
    if objects is None:
        objects = ET.SubElement(marker_set, "objects")
    existing = {m.get("name"): m for m in objects.findall("Marker")}
    for mk in markers:
        if mk.body not in bodies:
            raise OsimError(f"{source}: marker {mk.name!r}: body {mk.body!r} is not a body of the "
                            f"model ({sorted(b for b in bodies if b)})")
        elem = ET.Element("Marker", name=mk.name)
        if version >= 40000:
            parent = "/ground" if mk.body == "ground" else f"/bodyset/{mk.body}"
            ET.SubElement(elem, "socket_parent_frame").text = parent
        else:
            ET.SubElement(elem, "body").text = mk.body
        ET.SubElement(elem, "location").text = _fmt(mk.location)
        ET.SubElement(elem, "fixed").text = "true" if mk.fixed else "false"
        if mk.name in existing:
            objects.insert(list(objects).index(existing[mk.name]), elem)
            objects.remove(existing[mk.name])
        else:
            objects.append(elem)
        existing[mk.name] = elem


def _read_xml(p: Path, what: str) -> ET.Element:
    """The root element of the XML file ``p``; OsimError naming it and ``what`` it should be."""
    try:
        return ET.parse(p).getroot()
    except FileNotFoundError:
        raise OsimError(f"{p}: no such {what}") from None
    except (OSError, ET.ParseError) as exc:
        raise OsimError(f"{p}: cannot read the {what}: {exc}") from None


def osim_text_with_markers(path: str | Path, markers: Iterable[BodyMarker]) -> str:
    """The .osim file ``path`` as text, with ``markers`` added (:func:`add_markers`)."""
    p = Path(path)
    root = _read_xml(p, ".osim file")
    add_markers(root, markers, str(p))
    return ET.tostring(root, encoding="unicode")


def read_marker_set_file(path: str | Path) -> tuple[BodyMarker, ...]:
    """The markers of an OpenSim ``MarkerSet`` document (a ScaleTool's ``marker_set_file``):
    ``<OpenSimDocument><MarkerSet><objects><Marker name=..>`` with ``socket_parent_frame`` (or
    OpenSim 3's ``body``), ``location`` (m) and ``fixed``. Errors name the file and the marker."""
    p = Path(path)
    root = _read_xml(p, "marker set file")
    ms = root if root.tag == "MarkerSet" else root.find("MarkerSet")
    if ms is None:
        raise OsimError(f"{p}: no <MarkerSet> (an OpenSim marker set file is "
                        "OpenSimDocument/MarkerSet/objects/Marker)")
    out = []
    for m in ms.iter("Marker"):
        name = (m.get("name") or "").strip()
        where = f"{p}: Marker {name!r}"
        body = (m.findtext("socket_parent_frame") or m.findtext("body") or "").strip()
        body = body.rstrip("/").split("/")[-1]
        try:
            loc = np.array([float(x) for x in (m.findtext("location") or "").split()])
        except ValueError:
            loc = np.zeros(0)
        fixed = (m.findtext("fixed") or "false").strip().lower()
        if not name or not body or loc.shape != (3,) or not np.all(np.isfinite(loc)) \
                or fixed not in ("true", "false"):
            raise OsimError(f"{where}: needs a name, a body (socket_parent_frame), a location "
                            "of 3 numbers (m) and fixed true/false")
        out.append(BodyMarker(name, body, tuple(loc), fixed == "true"))
    if not out:
        raise OsimError(f"{p}: the marker set holds no Marker")
    return tuple(out)
