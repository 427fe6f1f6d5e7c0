"""``nmloop inspect``: what an OpenSim user checks in a model, for a body with Hill-type MTUs.

* at a pose q: every MTU's length l_MT (m), its moment arms r = −∂l_MT/∂q per joint (m), and
  its normalized fibre length l̃_M = l_M/l_opt — with the rigid tendon (l_T = l_s) and at the
  static equilibrium of the elastic tendon at activation a (``hill_mtu.equilibrium_state``);
* for one muscle at a given l_MT and activation: the equilibrium fibre length, pennation,
  tendon length, the curve multipliers and the fibre and tendon forces, with the MTU's
  parameters (F_max, l_opt, l_s, pennation at l_opt, curve set).

Plain functions returning JSON-able dicts; :func:`pose_table` / :func:`muscle_lines` print them.
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from muscle_model.hill_mtu import equilibrium_state, rigid_tendon_fibre_length, rigid_tendon_state
from muscle_model.muscles import build_muscles, muscle_parameters
from neuromuscular_common.body import Body, BodyError
from neuromuscular_common.parameters import resolve


def hill_model(body: Body) -> Any:
    """The body's MTU set as its muscle node builds it (kind ``hill_mtu`` required)."""
    if body.muscle_model is None or body.muscle_model.kind != "hill_mtu":
        kind = body.muscle_model.kind if body.muscle_model else None
        raise BodyError(f"{body.path}: inspect needs a body with Hill-type MTUs (muscle kind "
                        f"'hill_mtu'); body {body.name!r} has {kind!r}")
    return build_muscles(body, resolve(muscle_parameters(body)))


def default_inspection_pose(body: Body) -> np.ndarray:
    """The pose ``inspect`` shows without ``--q``: an OpenSim body's default pose (each joint at
    its coordinate's ``default_value``, as OpenSim shows a model it loads: on a model with
    constraints, the pose its author made consistent), else the middle of each joint's range."""
    if body.plant is not None and body.plant.kind == "osim_skeleton":
        from .scenarios import default_pose

        return np.array(default_pose(body, body.path))
    return np.array([0.5 * (j.lower + j.upper) if j.lower is not None and j.upper is not None
                     else 0.0 for j in body.joints])


def _pose(body: Body, q: Sequence[float] | None) -> np.ndarray:
    if q is None:
        return default_inspection_pose(body)
    q = np.asarray(q, dtype=float)
    if q.shape != (len(body.joints),) or not np.all(np.isfinite(q)):
        raise BodyError(f"--q needs {len(body.joints)} finite values, one per joint "
                        f"{list(body.joint_names)}; got {q.tolist()}")
    return q


def inspect_pose(body: Body, q: Sequence[float] | None = None,
                 activation: float = 0.01) -> dict[str, Any]:
    """l_MT, moment arms and l̃_M of every MTU at pose ``q`` (rad; default:
    :func:`default_inspection_pose`), each MTU with its own curves; the equilibrium l̃_M is
    the elastic tendon's (the rigid one where l_s = 0: no tendon to stretch)."""
    model = hill_model(body)
    pose = _pose(body, q)
    lengths, arms = model.paths.lengths_and_moment_arms(pose)
    order = [model.paths.muscles.index(m) for m in model.muscle_names]
    l_mt, r = lengths[order], arms[order]
    p = model.params
    rigid = rigid_tendon_fibre_length(l_mt, p) / p.optimal_fibre_length
    elastic = model.static_fibre_lengths(l_mt, activation,
                                         every_tendon_elastic=True) / p.optimal_fibre_length
    return {"body": body.name, "joints": dict(zip(body.joint_names, pose.tolist())),
            "activation": float(activation),
            "muscles": {m: {"length": float(l_mt[i]),
                            "moment_arms": dict(zip(body.joint_names, r[i].tolist())),
                            "norm_fibre_length_rigid": float(rigid[i]),
                            "norm_fibre_length_equilibrium": float(elastic[i])}
                        for i, m in enumerate(model.muscle_names)}}


def inspect_muscle(body: Body, muscle: str, l_mt: float, activation: float) -> dict[str, Any]:
    """One MTU at l_MT (m) and activation a, with its own curves: the elastic tendon's
    static equilibrium (the rigid tendon's state at rest where l_s = 0)."""
    model = hill_model(body)
    if muscle not in model.muscle_names:
        raise BodyError(f"{body.path}: no muscle {muscle!r}; muscles: {list(model.muscle_names)}")
    if not (np.isfinite(l_mt) and l_mt > 0):
        raise BodyError(f"--lmt = {l_mt} must be a positive length, m")
    if not 0.0 <= activation <= 1.0:
        raise BodyError(f"--activation = {activation} must be in [0, 1]")
    p = model.parameters_of(muscle)
    one, a = np.array([float(l_mt)]), np.array([float(activation)])
    # l_s = 0: no tendon to stretch, the rigid tendon's state at rest
    s = (equilibrium_state(one, a, p) if p.tendon_slack_length[0] > 0
         else rigid_tendon_state(one, np.zeros(1), a, p))
    i = 0
    pick = {name: float(getattr(s, name)[i]) for name in (
        "fibre_length", "norm_fibre_length", "pennation_angle", "tendon_length",
        "active_force_length", "passive_force_length", "tendon_force_length", "fibre_force",
        "tendon_force")}
    return {"body": body.name, "muscle": muscle, "length": float(l_mt),
            "activation": float(activation),
            "parameters": {"max_isometric_force": float(p.max_isometric_force[i]),
                           "optimal_fibre_length": float(p.optimal_fibre_length[i]),
                           "tendon_slack_length": float(p.tendon_slack_length[i]),
                           "pennation_at_optimal": float(p.pennation_at_optimal[i]),
                           "curve_set": p.curves.name},
            "equilibrium": pick}


def pose_table(result: dict[str, Any]) -> str:
    """The pose inspection as a text table (m, and l̃_M)."""
    joints = list(result["joints"])
    lines = [f"{result['body']} at " + ", ".join(f"{j} = {v:.4f}" for j, v in result["joints"].items())
             + f" rad (equilibrium at activation {result['activation']:g})",
             f"{'muscle':<26}{'l_MT (m)':>10}{'l~M rigid':>10}{'l~M eq':>9}  "
             + "".join(f"{'r ' + j:>20}" for j in joints)]
    for m, d in result["muscles"].items():
        lines.append(f"{m:<26}{d['length']:>10.4f}{d['norm_fibre_length_rigid']:>10.3f}"
                     f"{d['norm_fibre_length_equilibrium']:>9.3f}  "
                     + "".join(f"{d['moment_arms'][j]:>20.5f}" for j in joints))
    return "\n".join(lines)


def muscle_lines(result: dict[str, Any]) -> str:
    """The one-muscle inspection as text."""
    p, e = result["parameters"], result["equilibrium"]
    return "\n".join([
        f"{result['body']} / {result['muscle']} at l_MT = {result['length']:.4f} m, "
        f"activation {result['activation']:g} ({p['curve_set']}, elastic tendon, static equilibrium)",
        f"  F_max {p['max_isometric_force']:.2f} N, l_opt {p['optimal_fibre_length']:.4f} m, "
        f"l_s {p['tendon_slack_length']:.4f} m, pennation {p['pennation_at_optimal']:.4f} rad",
        f"  fibre length {e['fibre_length']:.5f} m (l~M {e['norm_fibre_length']:.4f}), "
        f"pennation {e['pennation_angle']:.4f} rad, tendon length {e['tendon_length']:.5f} m",
        f"  f_L {e['active_force_length']:.4f}, f_PE {e['passive_force_length']:.4f}, "
        f"f_T {e['tendon_force_length']:.4f}",
        f"  fibre force {e['fibre_force']:.3f} N, tendon force {e['tendon_force']:.3f} N"])
