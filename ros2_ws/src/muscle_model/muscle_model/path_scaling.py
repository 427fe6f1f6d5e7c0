"""A path surrogate scaled to a subject, the way OpenSim's Scale tool scales the model's
geometry (P 2.2; docs/subjects.md; issue "From motion capture to spinal maps",
item 3), without sampling OpenSim again.

OpenSim scales a body B's path points, wrap objects and joint frames by its factors s_B
(``arm_dynamics.osim_scaling``). A surrogate (:mod:`.path_surrogate`, format 3 or 4) is made
of three parts, which this module scales as follows, for factors that are uniform
(s_x = s_y = s_z) and equal over every group of welded bodies (the bodies folded into one
moving body of ``kinematics.bodies``, or into the ground frame):

* the model kinematics (``kinematics.bodies``): the translation of ``before`` (the joint's
  frame in its parent, welds above it folded in) × s of the parent group, that of ``after``
  (X_BM⁻¹, in the child) × s of the child group — exactly OpenSim's scaling of joint frames;
* the exact parts (``kinematics.segments``, ``wraps``, ``multi_wraps``): every path point ×
  s of its body's group, every wrap object's translation and dimensions (ellipsoid radii,
  cylinder radius and length) × s of its body's group — exact: a uniform scale of a body maps
  OpenSim's wrapped path on it onto the scaled one;
* the polynomial of the remainder (what the exact parts leave: the straight segments within
  one body, and wrapping the exact parts do not compute, e.g. the elbow's cylinders and tori):
  every coefficient × the muscle's ``remainder_ratios`` entry, which the caller takes as the
  ratio of that muscle's within-body straight segments, scaled over unscaled, at the default
  pose (``neuromuscular_bringup.subject``). Exact where the remainder lies on one group;
  otherwise an approximation, whose error against OpenSim's own lengths of the scaled model is
  measured by ``test_subject_paths.py``.

Units: factors dimensionless, lengths m. The input dictionary is not modified.
"""
from __future__ import annotations

import copy
from typing import Mapping

import numpy as np

GROUND = "ground"


def _scaled(point, factor: float) -> list[float]:
    return (np.asarray(point, dtype=float) * factor).tolist()


def _scaled_transform(transform, factor: float) -> list[list[float]]:
    t = np.array(transform, dtype=float)
    t[:3, 3] *= factor
    return t.tolist()


def scale_path_coefficients(data: dict, group_factors: Mapping[str, float],
                            remainder_ratios: Mapping[str, float], model: str) -> dict:
    """The coefficients file ``data`` (a parsed ``data/paths/<model>.json``) scaled (module
    docstring).

    ``group_factors``: the uniform factor of every moving body of ``kinematics.bodies`` by
    name and of ``"ground"`` (the frame of body index −1); ``remainder_ratios``: per muscle
    name, the factor of its polynomial. ``model``: the scaled model's name (``model``).
    Raises ValueError naming what cannot be scaled (a missing factor or ratio, a format
    without model kinematics, a joint with a constant translation)."""
    kin = data.get("kinematics")
    if not kin:
        raise ValueError(f"path surrogate {data.get('model')!r} ({data.get('format')}) has no "
                         "model kinematics: only format 3 and 4 files can be scaled")
    names = [b["name"] for b in kin["bodies"]]
    missing = sorted({GROUND, *names} - set(group_factors))
    if missing:
        raise ValueError(f"path surrogate {data.get('model')!r}: no scale factor for the "
                         f"body group(s) {missing}")
    factor = [float(group_factors[n]) for n in names] + [float(group_factors[GROUND])]
    # index −1 (ground) reads the last entry
    out = copy.deepcopy(data)
    out["model"] = model
    out["scaled_from"] = {"model": data.get("model"), "by": "muscle_model.path_scaling",
                          "group_factors": dict(group_factors),
                          "remainder_ratios": dict(remainder_ratios)}
    k = out["kinematics"]
    for i, b in enumerate(k["bodies"]):
        if np.any(np.asarray(b["translation"], dtype=float) != 0.0):
            raise ValueError(f"path surrogate {data.get('model')!r}: body {b['name']!r} has a "
                             "constant joint translation; its scaling is not implemented")
        b["before"] = _scaled_transform(b["before"], factor[b["parent"]])
        b["after"] = _scaled_transform(b["after"], factor[i])
    k["segments"] = [[a, _scaled(pa, factor[a]), b, _scaled(pb, factor[b])]
                     for a, pa, b, pb in k["segments"]]
    for w in k.get("wraps", []):
        s = factor[w["body"]]
        w["transform"] = _scaled_transform(w["transform"], s)
        w["radii"] = _scaled(w["radii"], s)
        w["points"] = [[b, _scaled(p, factor[b])] for b, p in w["points"]]
        if "fixed_wrap" in w:
            w["fixed_wrap"]["length_m"] *= s
    for w in k.get("multi_wraps", []):
        w["points"] = [[b, _scaled(p, factor[b])] for b, p in w["points"]]
        for o in w["objects"]:
            s = factor[o["body"]]
            o["transform"] = _scaled_transform(o["transform"], s)
            for key in ("radii", "radius", "length"):
                if key in o:
                    o[key] = _scaled(o[key], s) if isinstance(o[key], list) else o[key] * s
    unknown = sorted(m["name"] for m in out["muscles"] if m["name"] not in remainder_ratios)
    if unknown:
        raise ValueError(f"path surrogate {data.get('model')!r}: no remainder ratio for "
                         f"muscle(s) {unknown}")
    for m in out["muscles"]:
        r = float(remainder_ratios[m["name"]])
        for piece in m["pieces"]:
            piece["coefficients"] = _scaled(piece["coefficients"], r)
            piece.pop("validation_errors_m", None)   # those of the unscaled fit
    limits = out.get("fit", {}).get("length_limits_m")
    if limits:
        out["fit"]["length_limits_m"] = {n: v * float(remainder_ratios.get(n, 1.0))
                                         for n, v in limits.items()}
    return out
