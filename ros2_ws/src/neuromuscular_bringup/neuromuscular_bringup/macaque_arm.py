"""The seed's ``macaque-arm``: the limblab model scaled to P's segments, and its body file.

Everything seed-specific is data, ``models/macaque-arm/derivation.yaml``; this module applies
it (P ch. 2, issue 7 item 5). Two steps, one command each (``models/macaque-arm/README.md``):

1. ``python -m neuromuscular_bringup.macaque_arm model``: per segment, the scale factor
   s = seed length / the same length measured on the unscaled model (:func:`scale_factors`);
   :func:`arm_dynamics.osim_scaling.scale_tree` scales frames, markers, path points and wrap
   surfaces as OpenSim's Scale tool does; l_opt and l_s × the default-pose path-length
   ratio; then the seed's masses, cylinder inertias (P 2.1-2.2) and centres of mass
   (Table 2.4) and P Table A.1's joint limits. Writes ``models/macaque-arm/macaque-arm.osim``
   and ``scale_factors.json``. Then OpenSim samples and ``fit_paths.py`` fits its paths.
2. ``python -m neuromuscular_bringup.macaque_arm body``: the body
   ``neuromuscular_common/bodies/macaque-arm.yaml`` (Table 2.5's F_max, l_opt, pennation;
   tendon slack lengths fitted by :func:`muscle_model.operating_range.fit_tendon_slack`) and
   ``docs/macaque-arm.md`` with the fitted l_s beside the seed's and the l̃M ranges.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import yaml

from arm_dynamics import osim_scaling as sc
from arm_dynamics.osim import OsimModel, load_osim, parse_osim
from arm_dynamics.skeleton import find_model_file, repository_models
from muscle_model.hill_mtu import MTUParameters
from muscle_model.operating_range import (MIN_TENDON_SLACK, fit_tendon_slack,
                                          normalized_fibre_length_range, rigid_normalized_range,
                                          workspace_poses)
from muscle_model.path_surrogate import load_path_surrogate

from .model_import import body_description

DERIVATION = "macaque-arm/derivation.yaml"


def load_derivation(path: Path | None = None) -> dict:
    """The derivation data (``models/macaque-arm/derivation.yaml`` by default)."""
    p = path or find_model_file(DERIVATION)
    with open(p, encoding="utf-8") as f:
        return yaml.safe_load(f)


def measured_length(model: OsimModel, osim_path: Path, measure: dict) -> float:
    """A segment length (m) on ``model`` as ``measure`` defines it (derivation.yaml)."""
    if "joint_centres" in measure:
        a, b = measure["joint_centres"]
        return float(np.linalg.norm(sc.joint_centre(model, a) - sc.joint_centre(model, b)))
    if "mesh_extent" in measure:
        return sc.mesh_extent(osim_path, measure["mesh_extent"], axis=1)
    raise ValueError(f"{DERIVATION}: unknown measure {measure!r} (joint_centres or mesh_extent)")


def scale_factors(derivation: dict, model: OsimModel, osim_path: Path) -> dict[str, dict]:
    """Per segment: measured model length, seed length, factor and its bodies."""
    out = {}
    for seg, d in derivation["segments"].items():
        length = measured_length(model, osim_path, d["measure"])
        out[seg] = {"model_length_m": length, "length_m": float(d["length_m"]),
                    "factor": float(d["length_m"]) / length, "bodies": list(d["bodies"])}
    return out


def cylinder_inertia(mass: float, length: float, radius: float, com_fraction: float) -> np.ndarray:
    """Inertia about the centre of mass (3×3, body axes, y the long axis) of P 2.1-2.2's
    segment cylinder: about its base Ixx = Izz = m (r²/4 + l²/3), Iyy = m r²/2, moved to the
    centre of mass at com_fraction · l by the parallel-axis theorem (− m (c l)²)."""
    i_base = mass * (radius ** 2 / 4.0 + length ** 2 / 3.0)
    i_t = i_base - mass * (com_fraction * length) ** 2
    return np.diag([i_t, mass * radius ** 2 / 2.0, i_t])


def tissue_radius(mass: float, length: float, density: float) -> float:
    """r = √(m / (ρ π l)): the solid cylinder of this mass, length and density."""
    return math.sqrt(mass / (density * math.pi * length))


def make_model(derivation: dict, models: Path) -> tuple[str, dict]:
    """The scaled .osim text and a summary (factors, masses, inertias) of the derivation."""
    src = models / derivation["source_model"]
    original = load_osim(src)
    seg = scale_factors(derivation, original, src)
    factors = {b: s["factor"] for s in seg.values() for b in s["bodies"]}
    tree = sc.read_tree(src)
    sc.scale_tree(tree, factors, None, str(src))
    geometry_only = parse_osim(sc.tree_text(tree), "scaled")
    ratios = sc.polyline_length_ratios(original, geometry_only)
    sc.scale_muscle_lengths(tree, ratios, str(src))
    inertial = {}
    rho = float(derivation["tissue_density_kg_m3"])
    for name, d in derivation["segments"].items():
        m, l, c = float(d["mass_kg"]), float(d["length_m"]), float(d["com_fraction"])
        r = tissue_radius(m, l, rho)
        body = d["mass_body"]
        inertia = cylinder_inertia(m, l, r, c)
        sc.set_inertial_properties(tree, body, m, np.array([0.0, -c * l, 0.0]), inertia)
        inertial[body] = {"mass_kg": m, "com_m": [0.0, -c * l, 0.0], "radius_m": r,
                          "inertia_diag_kg_m2": np.diag(inertia).tolist()}
    for body, m in derivation["fixed_bodies"].items():
        sc.set_inertial_properties(tree, body, float(m), np.zeros(3), np.zeros((3, 3)))
        inertial[body] = {"mass_kg": float(m), "com_m": [0.0, 0.0, 0.0], "radius_m": 0.0,
                          "inertia_diag_kg_m2": [0.0, 0.0, 0.0]}
    for coord, (lo, hi) in derivation["joint_limits_deg"].items():
        sc.set_coordinate_range(tree, coord, math.radians(lo), math.radians(hi), str(src))
    sc.set_model_name(tree, derivation["name"])
    summary = {"source_model": derivation["source_model"], "segments": seg,
               "body_factors": factors, "length_ratios": ratios, "inertial": inertial}
    return sc.tree_text(tree), summary


def _mtu_table(derivation: dict, model: OsimModel) -> tuple[list[str], dict[str, dict]]:
    """Per muscle of the scaled model: F_max, l_opt, seed/model l_s, pennation and source."""
    table = derivation["table_2_5"]
    out = {}
    for m in model.muscles:
        row = table.get(m.name)
        if row is None:
            out[m.name] = {"source": "model", "f_max": m.max_isometric_force,
                           "l_opt": m.optimal_fiber_length, "l_s_given": m.tendon_slack_length,
                           "pennation": m.pennation_angle_at_optimal}
        else:
            out[m.name] = {"source": "table_2_5",
                           "f_max": float(row["f_max_n"]) / float(row.get("parts", 1)),
                           "l_opt": float(row["l_opt_cm"]) * 1e-2,
                           "l_s_given": float(row["l_s_cm"]) * 1e-2,
                           "pennation": math.radians(float(row["pennation_deg"]))}
    return [m.name for m in model.muscles], out


def fit_body(derivation: dict, models: Path) -> tuple[dict, dict]:
    """The body description of macaque-arm and the operating-range report."""
    model_file = derivation["model_file"]
    model = load_osim(models / model_file)
    names, mtu = _mtu_table(derivation, model)
    paths = load_path_surrogate(derivation["paths"])
    if paths.muscles != tuple(names):
        raise ValueError(f"path surrogate {derivation['paths']!r} has muscles {paths.muscles}, "
                         f"the model {names}")
    ws = derivation["reach_workspace"]
    lo = np.array([ws[c][0] for c in paths.coordinates])
    hi = np.array([ws[c][1] for c in paths.coordinates])
    poses = workspace_poses(lo, hi, int(derivation["workspace_samples"]), int(derivation["workspace_seed"]))
    l_mt = paths.lengths_and_moment_arms(poses)[0]
    params = MTUParameters(
        max_isometric_force=np.array([mtu[n]["f_max"] for n in names]),
        optimal_fibre_length=np.array([mtu[n]["l_opt"] for n in names]),
        tendon_slack_length=np.array([mtu[n]["l_s_given"] for n in names]),
        pennation_at_optimal=np.array([mtu[n]["pennation"] for n in names]),
        curve_set=derivation["curve_set"], names=tuple(names))
    band = tuple(derivation["operating_range"])
    acts = tuple(derivation["check_activations"])
    before = normalized_fibre_length_range(l_mt, params, acts)
    fitted = fit_tendon_slack(l_mt, params, band, acts)
    # Table 2.5 muscles: always the fitted l_s (the seed's put most outside, issue 7);
    # the model's other 18: their own l_s where it keeps l̃M in the band, else the fitted one
    inside = (before[0] >= band[0]) & (before[1] <= band[1])
    use_fit = np.array([mtu[n]["source"] == "table_2_5" or not inside[i] for i, n in enumerate(names)])
    l_s = np.where(use_fit, fitted, params.tendon_slack_length)
    final = params.replace(tendon_slack_length=l_s)
    after = normalized_fibre_length_range(l_mt, final, acts)
    rows = dict(derivation.get("spinal_rows") or {})
    body = body_description(model, model_file, derivation["name"], derivation["description"],
                            derivation["paths"], derivation["curve_set"], rows)
    for i, m in enumerate(body["muscles"]["list"]):
        m["max_isometric_force"] = float(params.max_isometric_force[i])
        m["optimal_fibre_length"] = float(params.optimal_fibre_length[i])
        m["tendon_slack_length"] = round(float(l_s[i]), 9)
        m["pennation_at_optimal"] = float(params.pennation_at_optimal[i])
    excursion = (l_mt.max(axis=0) - l_mt.min(axis=0)) / params.optimal_fibre_length
    rigid_given = [rigid_normalized_range(l_mt[:, i], float(params.optimal_fibre_length[i]),
                                          float(params.height[i]), float(params.tendon_slack_length[i]))
                   for i in range(params.n)]
    width = band[1] - band[0]
    reasons = []
    for i in range(len(names)):
        lo_i, hi_i = after[0][i], after[1][i]
        if lo_i >= band[0] and hi_i <= band[1]:
            reasons.append("")
        elif excursion[i] > width:
            reasons.append(f"l_MT excursion {excursion[i]:.2f} l_opt > {width:.1f}: no l_s fits it")
        elif use_fit[i] and fitted[i] <= MIN_TENDON_SLACK:
            reasons.append("path shorter than l_opt + 1 mm at the short end: l_s at its minimum")
        else:
            reasons.append(f"l_MT excursion {excursion[i]:.2f} l_opt, widened past {width:.1f} "
                           "by the tendon's stretch under force")
    report = {"muscles": names, "excursion": excursion.tolist(), "reasons": reasons,
              "rigid_unclamped_given": [list(r) for r in rigid_given], "source": [mtu[n]["source"] for n in names],
              "l_opt": params.optimal_fibre_length.tolist(),
              "l_s_given": params.tendon_slack_length.tolist(), "l_s_fitted": fitted.tolist(),
              "l_s_used": l_s.tolist(), "used_fit": use_fit.tolist(),
              "range_given": np.array(before).T.tolist(), "range_used": np.array(after).T.tolist(),
              "band": list(band), "activations": list(acts), "n_poses": int(len(poses))}
    return body, report


def body_text(body: dict, derivation: dict) -> str:
    """The body file: header comments (provenance, MTU sources, spinal rows) and the YAML."""
    table = derivation["table_2_5"]
    split = sorted(n for n, r in table.items() if r.get("parts", 1) > 1)
    lines = [
        "# Generated by: .venv/bin/python -m neuromuscular_bringup.macaque_arm body",
        f"# from models/{derivation['model_file']} and models/macaque-arm/derivation.yaml "
        "(test_macaque_arm.py keeps it equal).",
        "# Joints = the scaled model's coordinates with P Table A.1's limits (rad).",
        "# MTUs: the 21 P Table 2.5 muscles take its F_max, l_opt and pennation; the model's names",
        "#   for them are in derivation.yaml (tricep_sho = the seed's tricep medial;",
        "#   " + ", ".join(split) + " share",
        "#   latissimus dorsi's / pectoralis major's row, F_max split equally between the parts).",
        "#   Their tendon slack lengths are fitted (operating-range fit, docs/macaque-arm.md);",
        "#   the other 18 keep the scaled model's parameters (l_s fitted only where it left l̃M",
        "#   outside [0.6, 1.4] on the reach workspace).",
        "# spinal_row (P ch. 3, P Table 3.3): bicep_* → biceps, tricep_* → triceps, deltoid_* →",
        "#   deltoid (biceps' row), ext_carpi_rad_longus / ext_carp_rad_brevis → ext_carpi_radialis,",
        "#   the forearm muscles named in Table 3.3 → their row; null = no row (zero weight).",
    ]
    return "\n".join(lines) + "\n" + yaml.safe_dump(body, sort_keys=False, width=100, allow_unicode=True)


def report_markdown(report: dict, summary: dict, derivation: dict) -> str:
    """docs/macaque-arm.md: segments, factors, inertias and the tendon slack table."""
    out = ["# The `macaque-arm` body: scaling and tendon slack lengths",
           "",
           "Generated by `.venv/bin/python -m neuromuscular_bringup.macaque_arm body` from "
           "`models/macaque-arm/derivation.yaml` (do not edit by hand). See "
           "`models/macaque-arm/README.md` for the method.",
           "", "## Segments (P ch. 2)", "",
           "| segment | measured on the limblab model | model length (m) | seed length (m) | factor | bodies |",
           "|---|---|---|---|---|---|"]
    for seg, s in summary["segments"].items():
        meas = derivation["segments"][seg]["measure"]
        how = (f"joint centres {meas['joint_centres'][0]}–{meas['joint_centres'][1]}"
               if "joint_centres" in meas else f"bone mesh extent along y ({meas['mesh_extent']})")
        out.append(f"| {seg} | {how} | {s['model_length_m']:.5f} | {s['length_m']:.3f} | "
                   f"{s['factor']:.5f} | {', '.join(s['bodies'])} |")
    out += ["", "| body | mass (kg) | CoM (m, body frame) | cylinder r (m) | Ixx = Izz, Iyy about CoM (kg m²) |",
            "|---|---|---|---|---|"]
    for b, d in summary["inertial"].items():
        i = d["inertia_diag_kg_m2"]
        out.append(f"| {b} | {d['mass_kg']:.3f} | ({', '.join(f'{v:.4f}' for v in d['com_m'])}) | "
                   f"{d['radius_m']:.4f} | {i[0]:.3e}, {i[1]:.3e} |")
    lo, hi = report["band"]
    out += ["", "## Tendon slack lengths and normalized fibre-length ranges", "",
            f"Over {report['n_poses']} Latin-hypercube poses of the reach workspace "
            "(`reach_workspace` in derivation.yaml), the l̃M range is the min and max over the "
            "rigid-tendon fibre length and the elastic-tendon static equilibrium at activations "
            f"{', '.join(str(a) for a in report['activations'])} (Millard 2012 curves). "
            f"Band kept: [{lo}, {hi}]. 'given' l_s is the seed's (Table 2.5) or the scaled model's.",
            "", "Reach workspace (rad; chosen: P Fig. 2.12-2.13 centre-out moves shoulder and elbow "
            "flexion, P Fig. 3.2 reach-grasp-return shoulder adduction and flexion, elbow flexion "
            "and pronation, the wrist locked): "
            + ", ".join(f"{c} [{a:g}, {b:g}]" for c, (a, b) in derivation["reach_workspace"].items())
            + ". Scenarios that reach farther should widen it and regenerate.",
            "",
            "| muscle | parameters from | l_opt (cm) | l_MT excursion / l_opt | l_s given (cm) | l_s fitted (cm) | l_s used (cm) | rigid estimate, given l_s, no l_min | l̃M range with given l_s | l̃M range with used l_s | in band |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    outside = []
    for i, n in enumerate(report["muscles"]):
        rg, ru = report["range_given"][i], report["range_used"][i]
        ok = ru[0] >= lo - 1e-9 and ru[1] <= hi + 1e-9
        if not ok:
            outside.append(n)
        src = "Table 2.5" if report["source"][i] == "table_2_5" else "model (scaled)"
        out.append(f"| {n} | {src} | {report['l_opt'][i] * 100:.2f} | {report['excursion'][i]:.2f} | "
                   f"{report['l_s_given'][i] * 100:.2f} | "
                   f"{report['l_s_fitted'][i] * 100:.2f} | {report['l_s_used'][i] * 100:.2f} | "
                   f"{report['rigid_unclamped_given'][i][0]:.2f}–{report['rigid_unclamped_given'][i][1]:.2f} | "
                   f"{rg[0]:.3f}–{rg[1]:.3f} | {ru[0]:.3f}–{ru[1]:.3f} | {'yes' if ok else 'NO'} |")
    table = [i for i, src in enumerate(report["source"]) if src == "table_2_5"]
    given_out = [report["muscles"][i] for i in table
                 if report["range_given"][i][0] < lo or report["range_given"][i][1] > hi]
    out += ["", f"With Table 2.5's own l_s, {len(given_out)} of its {len(table)} MTUs leave the band: "
            + ", ".join(given_out) + "."]
    out += ["", "l̃M never goes below 0.5 (the fibre's minimum length l_min = 0.5 l_opt, P ch. 2), so "
            "a range that reaches 0.500 is clamped there. l_s fitted = the l_s that centres the "
            "range (rigid and elastic) on 1.0 (`muscle_model.operating_range.fit_tendon_slack`); "
            "the Table 2.5 muscles always use it, the model's other 18 only where their own l_s "
            "leaves the band.", "",
            "Muscles that cannot stay in the band with any l_s, and why:", ""]
    out += [f"- {n}: {report['reasons'][i]}" for i, n in enumerate(report["muscles"]) if n in outside]
    if not outside:
        out.append("- none")
    out.append("")
    return "\n".join(out)


def repo_root() -> Path:
    return repository_models().parent


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("step", choices=("model", "body"))
    args = parser.parse_args(argv)
    models = repository_models()
    derivation = load_derivation(models / DERIVATION)
    folder = models / Path(derivation["model_file"]).parent
    if args.step == "model":
        text, summary = make_model(derivation, models)
        (models / derivation["model_file"]).write_text(text, encoding="utf-8")
        (folder / "scale_factors.json").write_text(json.dumps(summary, indent=1) + "\n")
        print(f"wrote {models / derivation['model_file']}")
        for seg, s in summary["segments"].items():
            print(f"  {seg}: {s['model_length_m']:.5f} m → {s['length_m']} m, factor {s['factor']:.5f}")
    else:
        summary = json.loads((folder / "scale_factors.json").read_text())
        body, report = fit_body(derivation, models)
        root = repo_root()
        bodies = root / "ros2_ws/src/neuromuscular_common/neuromuscular_common/bodies"
        (bodies / f"{derivation['name']}.yaml").write_text(body_text(body, derivation), encoding="utf-8")
        (root / "docs" / "macaque-arm.md").write_text(report_markdown(report, summary, derivation),
                                                      encoding="utf-8")
        print(f"wrote {bodies / (derivation['name'] + '.yaml')} and docs/macaque-arm.md")


if __name__ == "__main__":
    main()
