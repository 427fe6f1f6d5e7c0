"""The IK node's parameter table and the tracker it builds from a body (ROS-free)."""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from neuromuscular_common import topics
from neuromuscular_common.body import Body, BodyError
from neuromuscular_common.parameters import (Param, ParameterError, check_float_list,
                                             check_required, check_string_list)

from .inverse_kinematics import MarkerTracker, coordinate_limits
from .osim import OsimError
from .osim_multibody import general_rigid_body
from .rigid_body import from_osim
from .skeleton import find_model_file, plant_model

MARKER_FIELDS = ("x", "y", "z")

IK_NODE_PARAMETERS: dict[str, Param] = {
    "body": Param("", check_required, "body name (bodies/ search path) or body file path; its "
                  "plant's model_file gives the skeleton and markers"),
    "weighted_markers": Param([""], check_string_list,
                              "markers whose weight is not 1 ([''] = none: every ω_i = 1, P 2.14)"),
    "marker_weights": Param([1.0], check_float_list,
                            "ω per weighted_markers entry, >= 0 (0 leaves a marker out)"),
    "input_topic": Param(topics.MOCAP_MARKERS, check_required,
                         "stamped array markers x [x, y, z], m, model frame"),
    "output_topic": Param(topics.REFERENCE_JOINT_STATES, check_required,
                          "JointState with the body's joints (positions, rad)"),
}


def marker_weights(values: Mapping[str, Any]) -> dict[str, float]:
    """{marker: ω} from the parallel lists ``weighted_markers`` / ``marker_weights``."""
    names = [n for n in values["weighted_markers"] if n]
    weights = values["marker_weights"] if names else []
    if len(weights) != len(names):
        raise ParameterError(f"parameter 'marker_weights' has {len(values['marker_weights'])} "
                             f"values, expected {len(names)} (one per weighted_markers entry)")
    if any(w < 0 for w in weights):
        raise ParameterError(f"parameter 'marker_weights' = {weights} must be >= 0")
    return dict(zip(names, weights))


def build_tracker(body: Body, values: Mapping[str, Any]) -> MarkerTracker:
    """The :class:`MarkerTracker` of a body whose plant is an OpenSim skeleton: the model's
    markers, the body's joint limits (where given; else the model's ranges), the plant's
    ``locked_coordinates`` held at their defaults as the plant holds them. On a model with
    enforced CoordinateCouplerConstraints the tracker fits the independent coordinates and
    sets the dependent joints from their couplers (:func:`.inverse_kinematics.solve_frame`):
    the limits of a dependent joint are not imposed."""
    model_file = body.plant.parameters.get("model_file")
    if body.plant.kind != "osim_skeleton" or not model_file:
        raise BodyError(f"{body.path}: inverse kinematics needs a plant of kind 'osim_skeleton' "
                        f"with a model_file, body {body.name!r} has {body.plant.kind!r}")
    # the plant's locked coordinates are no joints of the tracker either (plants._build_skeleton)
    locked = [n for n in body.plant.parameters.get("locked_coordinates") or [] if n]
    try:
        model, general = plant_model(find_model_file(model_file), locked, body.markers)
    except OsimError as exc:
        raise BodyError(f"{body.path}: {exc}") from None
    rb = general_rigid_body(model, locked=locked) if general else from_osim(model)
    if rb.coordinate_names != body.joint_names:
        raise BodyError(f"{body.path}: joints {list(body.joint_names)} are not the model's "
                        f"coordinates {list(rb.coordinate_names)}")
    lo, hi = coordinate_limits(rb)
    for i, joint in enumerate(body.joints):
        lo[i] = lo[i] if joint.lower is None else joint.lower
        hi[i] = hi[i] if joint.upper is None else joint.upper
    try:
        return MarkerTracker(rb, np.array(lo), np.array(hi), marker_weights(values))
    except KeyError as exc:
        raise ParameterError(f"parameter 'weighted_markers': {exc.args[0]}") from None
