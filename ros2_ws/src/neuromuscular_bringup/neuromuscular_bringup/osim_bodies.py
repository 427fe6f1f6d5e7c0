"""Body descriptions made from OpenSim models (the import of ARCHITECTURE.md's "Musculoskeletal
models from OpenSim"): joints, plant, muscles and controller of a body file, from an .osim.

The shipped bodies ``arm26`` and ``limblab-arm`` are this module's output (``write_body``);
``test_arm_bodies.py`` keeps them equal to what it makes of the committed models.
"""
from __future__ import annotations

from pathlib import Path

import yaml

from afferent_mapper.segments import row_for_muscle
from arm_dynamics.osim import CURVE_PROPERTY_DEFAULTS, Muscle, OsimModel, load_osim
from arm_dynamics.skeleton import find_model_file
from muscle_model.activation import MIN_ACTIVATION, TAU_ACTIVATION, TAU_DEACTIVATION
from muscle_model.degroote2016_curves import DeGrooteFregly2016Parameters
from muscle_model.millard2012_curves import PROPERTY_DEFAULTS as _MILLARD_PROPERTIES
from muscle_model.thelen2003_curves import ThelenCurveParameters

#: the curve properties each curve set applies (:func:`muscle_model.curve_sets.curve_set_with_properties`)
_APPLIED_CURVES = {"millard2012": set(_MILLARD_PROPERTIES),
                   "thelen2003": {f for f in ThelenCurveParameters.__dataclass_fields__},
                   "degroote2016": {f for f in DeGrooteFregly2016Parameters.__dataclass_fields__}
                   - {"fiber_damping"}}

#: .osim dynamics property → the hill_mtu per-muscle key it is written as, and the value the
#: kind uses for a muscle without the key (its parameter defaults; v_max: MTUParameters' 10)
_OWN_KEYS = {"max_contraction_velocity": ("max_contraction_velocity", 10.0),
             "activation_time_constant": ("activation_time_constant", TAU_ACTIVATION),
             "deactivation_time_constant": ("deactivation_time_constant", TAU_DEACTIVATION),
             "minimum_activation": ("min_activation", MIN_ACTIVATION),
             "fiber_damping": ("fiber_damping", 0.0)}


def own_muscle_entries(muscle: Muscle, curve_set: str, tendon: str = "elastic") -> dict:
    """The per-muscle ``hill_mtu`` keys of a muscle's own .osim properties
    (``Muscle.properties``), only where they differ from what the kind would use without them:
    ``curve_set`` where the class's (:data:`arm_dynamics.osim.MUSCLE_CURVE_SET`;
    DeGrooteFregly2016Muscle → degroote2016) is not the body's ``curve_set``;
    ``curve_properties`` (.osim names) where they differ from the class's OpenSim 4.6 defaults;
    ``tendon`` "rigid" / "elastic" from ``ignore_tendon_compliance`` where it is not the body's
    ``tendon``; v_max, τ_act, τ_deact and a_min where they differ from the kind's defaults
    (10 l_opt/s, 10 ms, 40 ms, 0.01; a Thelen muscle without its own time constants gets
    OpenSim's class defaults 15/50 ms written), and ``fiber_damping`` where not 0 (Millard's
    OpenSim default is 0.1). Not written (the kind does not model them): default_activation, ignore_activation_dynamics, maximum_pennation_angle and
    DeGroote's tendon_compliance_dynamics_mode, default_normalized_tendon_force,
    activation_dynamics_smoothing. {} for a class without a property table."""
    p = muscle.properties
    if p is None:
        return {}
    out: dict = {}
    if p.curve_set != curve_set:
        out["curve_set"] = p.curve_set
    own_tendon = "rigid" if p.ignore_tendon_compliance else "elastic"
    if own_tendon != tendon:
        out["tendon"] = own_tendon
    for prop, (key, kind_default) in _OWN_KEYS.items():
        if getattr(p, prop) != kind_default:
            out[key] = float(getattr(p, prop))
    defaults = CURVE_PROPERTY_DEFAULTS[p.class_name]
    curves = {k: v for k, v in p.curves if v != defaults[k] and k in _APPLIED_CURVES[p.curve_set]}
    if curves:
        out["curve_properties"] = {k: (v if isinstance(v, (bool, str)) else float(v))
                                   for k, v in curves.items()}
    return out


def body_description(model: OsimModel, model_file: str, name: str, description: str,
                     paths: str | None = None, curve_set: str = "millard2012",
                     spinal_rows: dict[str, str | None] | None = None,
                     own_properties: bool = False, tendon: str = "elastic") -> dict:
    """The project's body description (a body file's content) of an OpenSim model: its
    coordinates as joints with their ranges, the plant kind ``osim_skeleton`` on the file and,
    with ``paths`` (a path surrogate of the model's muscles), its muscles as Hill-type MTUs
    (kind ``hill_mtu``: F_max, l_opt, l_s, pennation of the file; spindle law heaviside; the
    P Table 3.3 row from ``spinal_rows``, else found from the name by
    ``afferent_mapper.segments.row_for_muscle``, None for no row) and the controller kind
    ``excitation_pattern`` with zero excitations (the default) and ``computed_muscle_control``
    (P 2.16-2.19, for replays of motion capture on the model's markers).

    ``own_properties``: also the muscles' own .osim properties (:func:`own_muscle_entries`),
    the kind's ``tendon`` parameter set to ``tendon`` (OpenSim's default, a compliant tendon:
    "elastic"). Off by default, so the shipped bodies (arm26, limblab-arm, macaque-arm: made
    with the curve set's defaults) stay what they are."""
    body = {"name": name, "description": description,
            "joints": [{"name": c.name, "lower": float(c.range[0]), "upper": float(c.range[1])}
                       for c in model.coordinates],
            "plant": {"kind": "osim_skeleton", "parameters": {"model_file": model_file}}}
    if paths is None:
        return body
    rows = spinal_rows or {}
    kind_parameters = {"paths": paths, "curve_set": curve_set}
    if own_properties:
        kind_parameters["tendon"] = tendon
    body["muscles"] = {
        "kind": "hill_mtu", "parameters": kind_parameters,
        "list": [{"name": m.name, "spindle_law": "heaviside",
                  "spinal_row": rows[m.name] if m.name in rows else row_for_muscle(m.name),
                  "max_isometric_force": float(m.max_isometric_force),
                  "optimal_fibre_length": float(m.optimal_fiber_length),
                  "tendon_slack_length": float(m.tendon_slack_length),
                  "pennation_at_optimal": float(m.pennation_angle_at_optimal),
                  **(own_muscle_entries(m, curve_set, tendon) if own_properties else {})}
                 for m in model.muscles]}
    n = len(model.muscles)
    body["controllers"] = {"excitation_pattern": {"excitation": [0.0] * n,
                                                  "pulse_excitation": [0.0] * n},
                           "computed_muscle_control": {}}
    body["default_controller"] = "excitation_pattern"
    return body


#: The shipped OpenSim bodies: name → (model file, description, path surrogate, curve set,
#: Table 3.3 rows that the names do not give, plant parameters other than the kind's defaults).
OSIM_BODIES: dict[str, tuple[str, str, str, str, dict[str, str | None], dict]] = {
    "arm26": ("opensim-arm26/arm26.osim",
              "OpenSim arm26 (Holzbaur 2005; CC BY 3.0): shoulder and elbow of a human right arm, "
              "six Thelen 2003 MTUs", "opensim-arm26", "thelen2003",
              {"TRIlong": "triceps", "TRIlat": "triceps", "TRImed": "triceps",
               "BIClong": "biceps", "BICshort": "biceps", "BRA": None},
              # a human arm: 20 N m/rad (chosen for the macaque) lets the elbow run 0.3 rad
              # past its range under a full biceps pulse; 500 N m/rad keeps it within ≈ 0.02
              {"ligament_stiffness": 500.0}),
    "limblab-arm": ("limblab-monkey-arm/monkeyArm_current.osim",
                    "the seed's macaque right arm (limblab, MIT): 7 coordinates of P Fig. 2.2, "
                    "39 MTUs of the .osim (Millard 2012 curves for its deprecated Schutte muscle)",
                    "limblab-monkey-arm", "millard2012",
                    # the model's abbreviations of Table 3.3's ext_carpi_radialis (both heads)
                    {"ext_carpi_rad_longus": "ext_carpi_radialis",
                     "ext_carp_rad_brevis": "ext_carpi_radialis"}, {}),
}


def shipped_body(name: str) -> dict:
    """The body description of one of :data:`OSIM_BODIES`."""
    model_file, description, paths, curves, rows, plant = OSIM_BODIES[name]
    body = body_description(load_osim(find_model_file(model_file)), model_file, name,
                            description, paths, curves, rows)
    body["plant"]["parameters"].update(plant)
    return body


def write_body(name: str, directory: Path) -> Path:
    """Write ``<directory>/<name>.yaml`` for one of :data:`OSIM_BODIES`."""
    model_file = OSIM_BODIES[name][0]
    path = directory / f"{name}.yaml"
    path.write_text(f"# Generated from models/{model_file} by neuromuscular_bringup.osim_bodies "
                    "(test_arm_bodies.py\n# keeps it equal). Joints = the model's coordinates "
                    "with their .osim ranges (rad).\n"
                    + yaml.safe_dump(shipped_body(name), sort_keys=False, width=100))
    return path
