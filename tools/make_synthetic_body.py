#!/usr/bin/env python3
"""A synthetic body with many MTUs, as data: the macaque arm's skeleton with its 39 MTUs split
into N thinner copies, for measuring how the cost per step grows with the number of muscles
(benchmarks/cost_growth.py, issue 9 part 5). It is generated where it is needed (a temporary
directory on ``$NMLOOP_BODY_PATH``), not shipped: it is not a model of any animal.

    source .venv/bin/activate && source ros2_ws/install/setup.bash
    python tools/make_synthetic_body.py OUT_DIR [--mtus 100] [--seed 0]
    NMLOOP_BODY_PATH=OUT_DIR scripts/nmloop list        # lists synthetic-100

It writes two files into OUT_DIR, made of existing kinds only (adding a body adds files, edits
none: ARCHITECTURE.md, "Bodies are data"):

* ``synthetic-<N>.yaml``: the body. Joints and plant = ``macaque-arm``'s (``osim_skeleton`` on
  models/macaque-arm/macaque-arm.osim, P ch. 2); muscles ``hill_mtu`` (P 2.3-2.10) on the
  path surrogate below. Muscle i of the 39 (in the body's order) becomes n_i = N // 39 copies,
  one more for the first N mod 39, named ``<muscle>_<j>``; each copy keeps its source's spindle
  law and spinal row (P ch. 3) and tendon slack length, and takes
  F_max = F_max,i / n_i (1 + ε_F), l_opt = l_opt,i (1 + ε_l) and α_opt = α_opt,i + ε_α
  (≥ 0), with ε_F ~ U(±0.1), ε_l ~ U(±0.02), ε_α ~ U(±0.02 rad) from ``numpy.random
  .default_rng(seed)``: the copies of a muscle share its force capacity (the arm's total
  F_max stays within ≈ 10 % of the macaque's, so the motion stays alike) but are not identical.
* ``synthetic-<N>.paths.json``: its path surrogate (``muscle_model.path_surrogate``, the
  source's format): each copy gets its source's pieces with the polynomial's non-constant
  coefficients scaled by
  (1 + ε_r), ε_r ~ U(±0.03) — moment arms within ≈ 3 % of the source's (l_MT(q) = a_0 +
  (1 + ε_r) Σ_{t>0} a_t Π T(x) + straight segments) — and its own copies of the source's
  joint-crossing straight segments (each segment belongs to one muscle). A source whose whole
  path is computed with its wrap objects (format 4: ``kinematics.wraps``, one WrapEllipsoid;
  ``kinematics.multi_wraps``, several) gives each copy its own copy of that entry, pointing at
  the copy: the wrapped path is exact geometry and is copied exactly, like the straight
  segments, and (1 + ε_r) scales only the polynomial of the remainder. Same coordinates,
  ranges and model kinematics as macaque-arm.json.

:func:`write_excitation_scenario` writes the scenario the benchmark runs on every Hill-MTU body
(constant excitation, elastic tendons, one curve set).
"""
from __future__ import annotations

import argparse
import copy
import json
from pathlib import Path
from typing import Sequence

import numpy as np
import yaml

from muscle_model.path_surrogate import DATA_DIR as PATHS_DIR
from neuromuscular_common.body import BODIES_DIR

SOURCE = "macaque-arm"
#: half-widths of the uniform perturbations (module doc)
SPREAD = {"max_isometric_force": 0.1, "optimal_fibre_length": 0.02,
          "pennation_at_optimal": 0.02, "moment_arm": 0.03}


def body_name(n_mtus: int) -> str:
    """The synthetic body's name for ``n_mtus`` MTUs (``synthetic-<n>``)."""
    return f"synthetic-{n_mtus}"


def copies_per_muscle(n_source: int, n_mtus: int) -> list[int]:
    """n_i per source muscle: n // n_source each, one more for the first n mod n_source."""
    if n_mtus < n_source:
        raise ValueError(f"--mtus {n_mtus}: need at least the {n_source} MTUs of {SOURCE}")
    base, extra = divmod(n_mtus, n_source)
    return [base + (1 if i < extra else 0) for i in range(n_source)]


#: the ``kinematics`` blocks of a path surrogate (``muscle_model.path_surrogate``): the bodies,
#: and the per-muscle entries each copy needs its own copy of (segments by index from the
#: muscle; wrapped paths by their ``"muscle"`` index)
KINEMATICS_SHARED = ("bodies",)
KINEMATICS_PER_MUSCLE = ("segments", "wraps", "multi_wraps")


def _perturbed_paths(paths: dict, plan: list[tuple[str, str, float]]) -> dict:
    """The surrogate of the copies: plan = (copy name, source name, ε_r) per copy (module doc).

    Raises ValueError naming the block if the source's ``kinematics`` has one this function
    does not know how to copy (a new per-muscle block would otherwise be left pointing at the
    wrong muscles)."""
    unknown = set(paths["kinematics"]) - set(KINEMATICS_SHARED) - set(KINEMATICS_PER_MUSCLE)
    if unknown:
        raise ValueError(f"{paths.get('model')}: kinematics block(s) {sorted(unknown)} not known "
                         "to tools/make_synthetic_body.py (copy them per muscle in "
                         "_perturbed_paths)")
    source = {m["name"]: m for m in paths["muscles"]}
    source_index = {m["name"]: i for i, m in enumerate(paths["muscles"])}
    old_segments = paths["kinematics"]["segments"]
    wrapped = {key: {} for key in ("wraps", "multi_wraps")}   # source index → its entry
    for key, by_muscle in wrapped.items():
        for entry in paths["kinematics"].get(key, []):
            by_muscle[entry["muscle"]] = entry
    out = copy.deepcopy({k: v for k, v in paths.items() if k != "muscles"})
    out["model"] = body_name(len(plan))
    out["source"] = {"generated_by": "tools/make_synthetic_body.py", "from": f"{SOURCE}.json",
                     "original_source": paths.get("source")}
    segments, muscles = [], []
    new_wrapped: dict[str, list[dict]] = {key: [] for key in wrapped}
    limits = (paths.get("fit") or {}).get("length_limits_m") or {}
    new_limits = {}
    for name, src_name, eps in plan:
        for key, by_muscle in wrapped.items():
            if source_index[src_name] in by_muscle:
                entry = copy.deepcopy(by_muscle[source_index[src_name]])
                entry["muscle"] = len(muscles)
                new_wrapped[key].append(entry)
        m = copy.deepcopy(source[src_name])
        m["name"] = name
        indices = []
        for k in m.get("segments", []):
            indices.append(len(segments))
            segments.append(copy.deepcopy(old_segments[k]))
        m["segments"] = indices
        for piece in m["pieces"]:
            exps = np.asarray(piece["exponents"])
            constant = ~np.any(exps.reshape(len(piece["coefficients"]), -1) > 0, axis=1)
            coefs = np.asarray(piece["coefficients"], dtype=float)
            piece["coefficients"] = np.where(constant, coefs, coefs * (1.0 + eps)).tolist()
        muscles.append(m)
        if src_name in limits:
            new_limits[name] = limits[src_name]
    out["kinematics"]["segments"] = segments
    for key, entries in new_wrapped.items():
        if key in paths["kinematics"]:
            out["kinematics"][key] = entries
    if "fit" in out and limits:
        out["fit"]["length_limits_m"] = new_limits
    out["muscles"] = muscles
    return out


def write_synthetic_body(directory: Path | str, n_mtus: int = 100, seed: int = 0) -> Path:
    """Write ``synthetic-<n>.yaml`` and its ``.paths.json`` into ``directory`` (module doc);
    returns the body file. Deterministic for a given (n_mtus, seed)."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    body = yaml.safe_load((BODIES_DIR / f"{SOURCE}.yaml").read_text())
    paths = json.loads((PATHS_DIR / f"{SOURCE}.json").read_text())
    rng = np.random.default_rng(seed)
    muscles, plan = [], []
    for n_i, src in zip(copies_per_muscle(len(body["muscles"]["list"]), n_mtus),
                        body["muscles"]["list"]):
        for j in range(n_i):
            e_f, e_l, e_a, e_r = (rng.uniform(-SPREAD[k], SPREAD[k]) for k in
                                  ("max_isometric_force", "optimal_fibre_length",
                                   "pennation_at_optimal", "moment_arm"))
            name = f"{src['name']}_{j + 1}"
            muscles.append({**src, "name": name,
                            "max_isometric_force": float(src["max_isometric_force"] / n_i
                                                         * (1.0 + e_f)),
                            "optimal_fibre_length": float(src["optimal_fibre_length"]
                                                          * (1.0 + e_l)),
                            "pennation_at_optimal": float(max(0.0, src["pennation_at_optimal"]
                                                              + e_a))})
            plan.append((name, src["name"], float(e_r)))
    name = body_name(n_mtus)
    paths_file = directory / f"{name}.paths.json"
    paths_file.write_text(json.dumps(_perturbed_paths(paths, plan)))
    zeros = [0.0] * n_mtus
    out = {"name": name,
           "description": f"synthetic benchmark body: {SOURCE}'s skeleton with its 39 MTUs split "
                          f"into {n_mtus} (tools/make_synthetic_body.py, seed {seed}; not a model "
                          "of an animal)",
           "joints": body["joints"],
           "plant": body["plant"],
           "muscles": {"kind": "hill_mtu",
                       "parameters": {**body["muscles"]["parameters"],
                                      "paths": str(paths_file.resolve())},
                       "list": muscles},
           "controllers": {"excitation_pattern": {"excitation": zeros,
                                                  "pulse_excitation": zeros}},
           "default_controller": "excitation_pattern"}
    body_file = directory / f"{name}.yaml"
    body_file.write_text("# Generated by tools/make_synthetic_body.py; do not edit.\n"
                         + yaml.safe_dump(out, sort_keys=False))
    return body_file


def write_excitation_scenario(path: Path | str, body: str, n_muscles: int,
                              initial_position: Sequence[float], *, step_size: float = 0.001,
                              duration: float = 1.0, excitation: float = 0.2,
                              tendon: str = "elastic", curve_set: str = "thelen2003",
                              roles: Sequence[str] = ("plant", "muscles", "sensors", "cns",
                                                      "mapper")) -> Path:
    """A scenario file for a Hill-MTU body: every muscle at constant ``excitation`` from rest
    at ``initial_position`` with activation starting at the same value (arm-bench's conditions,
    P 2.3 input), ``tendon`` and ``curve_set`` for all, the given roles."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    n_joints = len(initial_position)
    data = {"description": f"{body}: {n_muscles} {tendon}-tendon MTUs at constant excitation "
                           f"{excitation} (cost growth benchmark)",
            "body": body, "controller": "excitation_pattern", "roles": list(roles),
            "step_size": step_size, "duration": duration,
            "parameters": {
                "arm_dynamics": {"initial_position": [float(x) for x in initial_position],
                                 "initial_velocity": [0.0] * n_joints},
                "muscle_model": {"tendon": tendon, "initial_activation": excitation,
                                 "curve_set": curve_set},
                "cns_controller": {"excitation": [excitation] * n_muscles,
                                   "pulse_excitation": [0.0] * n_muscles}},
            "cases": {1: {"description": "constant excitation"}}}
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out_dir", type=Path)
    parser.add_argument("--mtus", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    print(write_synthetic_body(args.out_dir, args.mtus, args.seed))


if __name__ == "__main__":
    main()
