"""Body descriptions made from OpenSim models (the import of ARCHITECTURE.md's "Musculoskeletal
models from OpenSim"): joints, plant, muscles and controller of a body file, from an .osim.

The shipped bodies ``arm26`` and ``limblab-arm`` are this module's output (``write_body``);
``test_arm_bodies.py`` keeps them equal to what it makes of the committed models.
"""
from __future__ import annotations

from pathlib import Path

import yaml

from afferent_mapper.segments import row_for_muscle
from arm_dynamics.osim import OsimModel, load_osim
from arm_dynamics.skeleton import find_model_file

def body_description(model: OsimModel, model_file: str, name: str, description: str,
                     paths: str | None = None, curve_set: str = "millard2012",
                     spinal_rows: dict[str, str | None] | None = None) -> dict:
    """The project's body description (a body file's content) of an OpenSim model: its
    coordinates as joints with their ranges, the plant kind ``osim_skeleton`` on the file and,
    with ``paths`` (a path surrogate of the model's muscles), its muscles as Hill-type MTUs
    (kind ``hill_mtu``: F_max, l_opt, l_s, pennation of the file; spindle law heaviside; the
    P Table 3.3 row from ``spinal_rows``, else found from the name by
    ``afferent_mapper.segments.row_for_muscle``, None for no row) and the controller kind
    ``excitation_pattern`` with zero excitations (the default) and ``computed_muscle_control``
    (P 2.16-2.19, for replays of motion capture on the model's markers)."""
    body = {"name": name, "description": description,
            "joints": [{"name": c.name, "lower": float(c.range[0]), "upper": float(c.range[1])}
                       for c in model.coordinates],
            "plant": {"kind": "osim_skeleton", "parameters": {"model_file": model_file}}}
    if paths is None:
        return body
    rows = spinal_rows or {}
    body["muscles"] = {
        "kind": "hill_mtu", "parameters": {"paths": paths, "curve_set": curve_set},
        "list": [{"name": m.name, "spindle_law": "heaviside",
                  "spinal_row": rows[m.name] if m.name in rows else row_for_muscle(m.name),
                  "max_isometric_force": float(m.max_isometric_force),
                  "optimal_fibre_length": float(m.optimal_fiber_length),
                  "tendon_slack_length": float(m.tendon_slack_length),
                  "pennation_at_optimal": float(m.pennation_angle_at_optimal)}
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
