"""The sensory side of the spinal cord a spindle node runs, with its parameters (ROS-free).

Two computations per step:
* :meth:`SpinalSensors.reflex` — the K 4.4 spindle outputs through the conduction delay and
  the programmed amplification into the reciprocal reflex drive (K 4.7-4.8), from the muscle
  kinematics and the fusimotor gains of the step, plus the Ia stretch reflex
  (:class:`.stretch_reflex.IaStretchReflex`, K 4.7 with P 3.1's Ia) of the loop's muscles;
* :meth:`SpinalSensors.afferents` — Prochazka's Ia, II and Ib ensemble rates (P 3.1-3.4) from
  the muscle state (fibre length/velocity, activation, force) of the step, through each fibre
  type's conduction delay (:class:`.stretch_reflex.AfferentConduction`): the rates arriving at
  the spinal cord, which the mapper and the stretch reflex both read.

Order within a step (graph and in-process alike): reflex(k), then afferents(k); the stretch
reflex of step k+1 reads the Ia that afferents(k) has put into the delay line
(:attr:`SpinalSensors.reflex_reads_afferents`: the node then waits for afferents(k) before
reflex(k+1)).
"""
from __future__ import annotations

import dataclasses
from typing import Any, Mapping

import numpy as np

from neuromuscular_common.delay_line import delay_steps
from neuromuscular_common.body import Body
from neuromuscular_common.parameters import (Param, ParameterError, check_finite,
                                             check_non_negative, check_positive, check_required,
                                             check_string_list)
from neuromuscular_common.stamped_array import StampedArray, column_table
from neuromuscular_common.topics import AFFERENT_TYPES

from .afferents import ProchazkaCoefficients, afferent_rates
from .reflex_arc import ReciprocalReflexArc
from .spindle import SpindlePathway
from .stretch_reflex import AfferentConduction, IaStretchReflex

DRIVE_FIELDS = ("spindle_output", "delayed_output", "amplified_output", "reflex_drive")
RATE_FIELDS = AFFERENT_TYPES   # /afferents/rates fields, P 3.1-3.3

_COEFFICIENT_DOCS = {
    "ia_velocity_gain": "Ia k_v, imp/s per (mm/s)^0.6 (P 3.1)",
    "ia_velocity_exponent": "Ia velocity exponent (P 3.1)",
    "ia_length_gain": "Ia k_dI, imp/s per mm (P 3.1)",
    "ia_activation_gain": "Ia k_nI, imp/s (P 3.1; 0 allowed, P Fig 3.6)",
    "ia_constant": "Ia const_I, imp/s (P 3.1; the seed also writes 10: 20 chosen)",
    "ib_force_gain": "Ib k_F, imp/s at F = F_max (P 3.2)",
    "ii_length_gain": "II k_dII, imp/s per mm (P 3.3)",
    "ii_activation_gain": "II k_nII, imp/s (P 3.3; 0 allowed)",
    "ii_constant": "II const_II, imp/s (P 3.3)",
}

SENSOR_PARAMETERS: dict[str, Param] = {
    "body": Param("", check_required, "body name (bodies/ search path) or body file path: "
                  "muscles, antagonist pairs (K 4.7-4.8) and spindle law per muscle"),
    "conduction_delay": Param(0.0, check_non_negative,
                              "spindle afferent conduction delay, s (K 4.4 case 4: 0.05)"),
    "step_size": Param(0.001, check_positive, "exchange step, s (the delay line's unit)"),
    "ia_conduction_delay": Param(0.0, check_non_negative,
                                 "Ia afferent conduction delay muscle → cord, s (P gives none; "
                                 "≈ 0.002-0.004 s for a macaque arm, README); the first part of "
                                 "the stretch reflex's loop delay"),
    "ii_conduction_delay": Param(0.0, check_non_negative,
                                 "group II afferent conduction delay, s (P gives none; "
                                 "≈ 0.004-0.010 s, README)"),
    "ib_conduction_delay": Param(0.0, check_non_negative,
                                 "Ib afferent conduction delay, s (P gives none; "
                                 "≈ 0.002-0.004 s, README)"),
    "stretch_reflex_muscles": Param([""], check_string_list,
                                    "muscles whose Ia excites their own α (K 4.7 with P 3.1); "
                                    "[''] = none"),
    "stretch_reflex_central_delay": Param(0.0, check_non_negative,
                                          "stretch reflex: synapse + efferent conduction delay "
                                          "after the Ia's, s (loop delay = ia_conduction_delay "
                                          "+ this)"),
    "stretch_reflex_gain": Param(0.0, check_non_negative,
                                 "stretch reflex gain g: excitation per imp/s of Ia above its "
                                 "rest rate (0 = no reflex)"),
    **{name: Param(float(field.default), check_finite, _COEFFICIENT_DOCS[name])
       for name, field in ((f.name, f) for f in dataclasses.fields(ProchazkaCoefficients))},
}


class SpinalSensors:
    """Spindle pathway + reflex arc + Prochazka afferents for a set of muscles."""

    def __init__(self, body: Body, values: Mapping[str, Any]) -> None:
        self.muscle_names = body.muscle_names
        antagonists: dict[str, list[str]] = {}
        for a, b in body.antagonist_pairs:
            antagonists.setdefault(a, []).append(b)
        try:
            self.arc = ReciprocalReflexArc(self.muscle_names, antagonists)
            steps = delay_steps(values["conduction_delay"], values["step_size"], "conduction_delay")
            self.pathway = SpindlePathway(steps, [m.spindle_law for m in body.muscles])
            self.conduction = AfferentConduction(
                {p: delay_steps(values[f"{p}_conduction_delay"], values["step_size"],
                                f"{p}_conduction_delay") for p in AFFERENT_TYPES})
            central = delay_steps(values["stretch_reflex_central_delay"], values["step_size"],
                                  "stretch_reflex_central_delay")
        except ValueError as exc:
            raise ParameterError(f"{body.path}: {exc}") from None
        loop = [m for m in values["stretch_reflex_muscles"] if m]
        try:
            self.stretch_reflex = IaStretchReflex(self.muscle_names, loop,
                                                  values["stretch_reflex_gain"],
                                                  self.conduction.lines["ia"], central)
        except ValueError as exc:
            raise ParameterError(f"{body.path}: {exc}") from None
        #: the reflex of step k+1 reads the afferents of step k (wait for them in a graph)
        self.reflex_reads_afferents = self.stretch_reflex.active
        self.coefficients = ProchazkaCoefficients(
            **{f.name: values[f.name] for f in dataclasses.fields(ProchazkaCoefficients)})

    def reflex(self, stretch: np.ndarray, stretch_velocity: np.ndarray, static_gain: np.ndarray,
               dynamic_gain: np.ndarray, delayed_gain: np.ndarray) -> np.ndarray:
        """One step of the reflex pathway: muscles x DRIVE_FIELDS."""
        s = self.pathway.step(stretch, stretch_velocity, static_gain, dynamic_gain, delayed_gain)
        drive = self.arc.drive(s.amplified_output)
        if self.stretch_reflex.active:
            drive = drive + self.stretch_reflex.drive()
        return column_table(s.spindle_output, s.delayed_output, s.amplified_output, drive)

    def afferents(self, fibre_velocity: np.ndarray, fibre_length: np.ndarray,
                  optimal_length: np.ndarray, activation: np.ndarray, force: np.ndarray,
                  max_isometric_force: np.ndarray, checked: bool = False) -> dict[str, np.ndarray]:
        """Ia, II, Ib rates (imp/s) arriving at the cord at this step (each through its
        conduction delay), keyed by fibre type, each shape (n_muscles,). ``checked``: the
        inputs are known valid (:func:`.afferents.afferent_rates`)."""
        rates = afferent_rates(fibre_velocity, fibre_length, optimal_length, activation, force,
                               max_isometric_force, self.coefficients, checked)
        self.stretch_reflex.observe(rates["ia"])
        return self.conduction.push(rates)


def reflex_from(sensors: SpinalSensors, kinematics: StampedArray,
                command: StampedArray) -> np.ndarray:
    """/reflex/drive of a step from /muscle/kinematics and the γ fields of /cns/command."""
    return sensors.reflex(kinematics.column("stretch"), kinematics.column("stretch_velocity"),
                          command.column("static_gain"), command.column("dynamic_gain"),
                          command.column("delayed_gain"))


#: the /muscle/state fields the afferents read, in the order of SpinalSensors.afferents
_AFFERENT_INPUTS = ("fibre_velocity", "fibre_length", "optimal_length", "activation", "force",
                    "max_isometric_force")
_POSITIVE_INPUTS = ("optimal_length", "max_isometric_force")


def afferents_from(sensors: SpinalSensors, state: StampedArray) -> np.ndarray:
    """/afferents/rates of a step (muscles × RATE_FIELDS, imp/s) from /muscle/state.

    The table is checked at once (every value finite, optimal length and maximal force > 0);
    a table that fails goes through the per-input checks of
    :func:`.afferents.afferent_rates`, whose error names the bad input.
    """
    inputs = [state.column(name) for name in _AFFERENT_INPUTS]
    values = state.values
    positive = values[:, [state.fields.index(name) for name in _POSITIVE_INPUTS]]
    valid = bool(np.isfinite(values).all() and (positive > 0).all())
    rates = sensors.afferents(*inputs, checked=valid)
    return column_table(*(rates[kind] for kind in RATE_FIELDS))
