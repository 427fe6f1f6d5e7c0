"""The registry: model kinds by role, so that nodes and tools never branch on a body's name.

A body file (:mod:`neuromuscular_common.body`) names a kind per role; this table says where
the implementation of each kind lives (``module:attribute``, imported lazily, so this package
needs none of the model packages to import). Every kind object has

* ``parameters: dict[str, Param]`` — its ROS parameters with the seed's values as defaults
  (a body file may give other defaults; ``--set`` and parameter files override both);
* ``build(body, values)`` — the model for a body and its validated parameter values.

Controller kinds also declare what they publish (``outputs``) and which of their topics the
plant's lock-step barrier waits for; plant kinds declare their extra per-step outputs.
Adding a kind is one module plus one line here; adding a body that uses existing kinds adds
a file and edits nothing.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any, Callable, Mapping

from .parameters import Param, ParameterError


@dataclass(frozen=True)
class ModelKind:
    """A model implementation: its parameters and how to build it for a body.

    ``build(body, values)`` gets the :class:`~neuromuscular_common.body.Body` and the kind's
    validated parameter values and returns the model (or raises ParameterError)."""

    parameters: dict[str, Param]
    build: Callable[[Any, Mapping[str, Any]], Any]
    description: str = ""

KINDS: dict[str, dict[str, str]] = {
    "plant": {
        "pendulum": "arm_dynamics.plants:PENDULUM",            # K 4.1, one link per joint
        "torso": "arm_dynamics.plants:TORSO",                  # K ch. 3, Euler angles
        "osim_skeleton": "arm_dynamics.plants:OSIM_SKELETON",  # P 2.15-2.19, Pinocchio
    },
    "muscles": {
        "linear_hill": "muscle_model.muscles:LINEAR_HILL",     # K 4.3, constant moment arms
        "torso_linear_hill": "muscle_model.muscles:TORSO_LINEAR_HILL",  # K 5.1-5.8
        "hill_mtu": "muscle_model.hill_muscles:HILL_MTU",      # P 2.3-2.6 on .osim paths
    },
    "controller": {
        "gain_programming": "cns_controller.controllers:GAIN_PROGRAMMING",   # K 4.11-4.15
        "lyapunov": "cns_controller.controllers:LYAPUNOV",                   # K 3.73
        "soft_constraint": "cns_controller.controllers:SOFT_CONSTRAINT",     # K 3.99
        "bias_pole_placement": "cns_controller.controllers:BIAS_POLE_PLACEMENT",  # K 5.5
        "excitation_pattern": "cns_controller.controllers:EXCITATION_PATTERN",    # P 2.3 input
        "computed_muscle_control": "cns_controller.cmc_controller:COMPUTED_MUSCLE_CONTROL",  # P 2.16-2.19
    },
    "analysis": {
        "table_4_2": "neuromuscular_bringup.forearm_analysis:analysis_lines",  # K Table 4.2
        "torso_linear": "neuromuscular_bringup.torso_analysis:torso_analysis_lines",  # K 3.80, 5.2-5.3
    },
}


def kind(role: str, name: str) -> Any:
    """The implementation of kind ``name`` for ``role``; an unknown one is a ParameterError."""
    table = KINDS.get(role)
    if table is None:
        raise KeyError(f"unknown role {role!r}; roles: {sorted(KINDS)}")
    if name not in table:
        raise ParameterError(f"unknown {role} kind {name!r}; known: {sorted(table)}")
    module, attribute = table[name].split(":")
    return getattr(importlib.import_module(module), attribute)
