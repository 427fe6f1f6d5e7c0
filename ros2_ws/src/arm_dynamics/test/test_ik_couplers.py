"""Inverse kinematics on a model with CoordinateCouplerConstraints, against OpenSim 4.6's IK.

Reference: ``tools/opensim/ik_coupler_reference.py`` (``data/ik_coupler_reference.json``):
``couplers_markers.osim`` (the coupler model of ``coupler_reference.py`` + 14 markers, two per
body; free a, e, d; b = spline(a), c = 0.8·lin(b) (a chain), s = poly(a), m = poly(a, e)),
10 frames of markers from known coordinates plus 1 mm Gaussian noise, non-uniform weights,
solved by OpenSim's ``InverseKinematicsSolver`` (constraint weight ∞) at accuracy 1e-5 (the
InverseKinematicsTool default) and at 1e-10.

Tolerances:

* against OpenSim's 1e-10 run: both solvers stop at a relative cost tolerance ε ≤ 1e-10
  (OpenSim's accuracy; ours ftol 1e-12, xtol 1e-10 rad). A cost change ε·F (F = Σ ω e², m²)
  moves the independent coordinates by ≲ √(2 ε F) / σ_min (σ_min the smallest singular value
  of the weighted marker Jacobian ∂x/∂s at the solution, m/rad): the bound is that, computed
  from the data below (≈ 4e-7 rad; measured 1.1e-8 rad, on d), and the same bound times
  the largest coupling slope |∂q/∂s| for the dependent coordinates;
* against OpenSim's 1e-5 run: OpenSim's own distance from the optimum at that accuracy,
  |q(1e-5) − q(1e-10)| per coordinate and frame (up to 1.6e-3 rad on d), plus the bound above;
* the couplers: our dependent coordinates are their couplers' values (evaluated by
  :meth:`arm_dynamics.osim.CoordinateCoupler.value`, chains in order) to 1e-12; OpenSim's
  1e-5 run violates them by up to 7e-7 (its constraint accuracy), its 1e-10 run by < 1e-12.

A second reference (``ik_loop_coupler_reference.json``, same script) has couplers and a
PointConstraint loop together (:func:`test_a_loop_with_couplers_is_opensims_ik` states its
bound).
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics import rigid_body as rbm
from arm_dynamics.inverse_kinematics import (MarkerFit, MarkerTracker, coordinate_limits, coupled_joints,
                                             coupled_parameters, marker_indices, solve_ik)
from arm_dynamics.osim import coupler_order, load_osim
from arm_dynamics.osim_multibody import general_rigid_body

DATA = Path(__file__).resolve().parent / "data"
COUPLER_TOLERANCE = 1e-12     #: q_dep − scale·f(q_indep), rad or m


@pytest.fixture(scope="module")
def ref():
    return json.loads((DATA / "ik_coupler_reference.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def model():
    return load_osim(DATA / "couplers_markers.osim", urdf_skeleton=False)


@pytest.fixture(scope="module")
def rb(model):
    return general_rigid_body(model)


def _values(frames, names):
    return np.array([[f["values"][n] for n in names] for f in frames])


def _coupler_residual(model, names, q):
    """max |q_dep − scale·f(q_indep)| over the enforced couplers and frames."""
    worst = 0.0
    for qk in np.atleast_2d(q):
        v = dict(zip(names, qk))
        worst = max([worst] + [abs(v[c.dependent] - c.value(v)) for c in coupler_order(model)])
    return worst


def _solve(rb, ref, observed=None):
    return solve_ik(rb, ref["markers"], np.array(ref["observed"] if observed is None else observed),
                    weights=ref["weights"], q0=rb.general.q_default[rb.general.joint_index])


def test_the_ik_of_a_coupled_model_is_opensims(rb, model, ref):
    names = rb.coordinate_names
    assert coupled_parameters(rb) is not None and rb.general.independent_names == ("a", "e", "d")
    result = _solve(rb, ref)
    assert result.success.all()
    loose, tight = (_values(s["frames"], names) for s in ref["solutions"])
    assert [s["accuracy"] for s in ref["solutions"]] == [1e-5, 1e-10]
    # the bound √(2 ε F) / σ_min per frame (module doc)
    fit = MarkerFit(rb, marker_indices(rb, ref["markers"]))
    sw = np.sqrt(np.array(ref["weights"]))
    free = coupled_parameters(rb)
    bound = np.empty(len(tight))
    slope = 1.0
    for k, q in enumerate(result.position):
        qj, dq = coupled_joints(rb.general, q[free])
        x, jac = fit.positions_and_jacobians(qj)
        j = (sw[:, None, None] * (jac @ dq)).reshape(-1, len(free))
        cost = np.sum(np.array(ref["weights"]) * np.sum((x - np.array(ref["observed"][k])) ** 2, axis=1))
        bound[k] = np.sqrt(2 * 1e-10 * cost) / np.linalg.svd(j, compute_uv=False)[-1]
        slope = max(slope, np.abs(dq).max())
    assert bound.max() < 1e-6
    per_coordinate = np.where(np.isin(np.arange(len(names)), free), 1.0, slope)
    np.testing.assert_array_less(np.abs(result.position - tight), bound[:, None] * per_coordinate)
    np.testing.assert_array_less(np.abs(result.position - loose),
                                 np.abs(loose - tight) + bound[:, None] * per_coordinate)
    # the couplers hold exactly in ours; OpenSim's hold to its accuracy
    assert _coupler_residual(model, names, result.position) <= COUPLER_TOLERANCE
    assert _coupler_residual(model, names, tight) <= COUPLER_TOLERANCE
    assert 1e-9 < _coupler_residual(model, names, loose) < 1e-5
    # the marker errors are OpenSim's (a 1e-8 rad move shifts a marker 0.3 m away by 3e-9 m)
    errors = np.array([[f["marker_error"][n] for n in ref["markers"]] for f in ref["solutions"][1]["frames"]])
    np.testing.assert_allclose(result.marker_error, errors, atol=1e-6 * 0.3)


def test_fitting_the_dependent_coordinates_as_free_is_not_opensims(model, ref):
    """The reference tells the two apart: with the couplers off (every coordinate fitted, as
    the IK did before) the fit is more than 100× the tolerance from OpenSim's and breaks them."""
    off = dataclasses.replace(model, couplers=tuple(dataclasses.replace(c, enforced=False) for c in model.couplers))
    rb_free = general_rigid_body(off)
    assert coupled_parameters(rb_free) is None
    result = _solve(rb_free, ref)
    tight = _values(ref["solutions"][1]["frames"], rb_free.coordinate_names)
    assert np.abs(result.position - tight).max() > 1e-4
    assert _coupler_residual(model, rb_free.coordinate_names, result.position) > 1e-4


def test_noise_free_markers_give_the_generating_coordinates(rb, model, ref):
    """Markers at OpenSim's assembled poses (1e-13): recovered to the solver's step, 1e-10 rad
    (bound 1e-8: the poses' own assembly error is < 1e-12)."""
    result = _solve(rb, ref, ref["exact_markers"])
    true = _values(ref["true"], rb.coordinate_names)
    assert np.abs(result.position - true).max() < 1e-8
    assert result.rms_error.max() < 1e-9
    assert _coupler_residual(model, rb.coordinate_names, result.position) <= COUPLER_TOLERANCE


def test_the_marker_jacobian_follows_the_coupling(rb, ref):
    """∂x/∂s = ∂x/∂q · ∂q/∂s against central differences of x(q(s)), h = 1e-6 (truncation
    ≈ h² · curvature ≈ 1e-12 m, rounding ≈ 1e-16 / h: 1e-9 relative to the 0.3 m levers)."""
    fit = MarkerFit(rb, np.arange(len(rb.markers)))
    free = coupled_parameters(rb)
    s = _values(ref["true"], rb.coordinate_names)[3][free]
    qj, dq = coupled_joints(rb.general, s)
    _, jac = fit.positions_and_jacobians(qj)
    h = 1e-6
    fd = np.stack([(fit.positions(coupled_joints(rb.general, s + e)[0])
                    - fit.positions(coupled_joints(rb.general, s - e)[0])) / (2 * h)
                   for e in np.eye(len(s)) * h], axis=-1)
    np.testing.assert_allclose(jac @ dq, fd, atol=1e-8)
    # and the dependent joints are the couplers' values there
    v = dict(zip(rb.coordinate_names, qj))
    for c in coupler_order(rb.general.osim):
        assert v[c.dependent] == pytest.approx(c.value(v), abs=COUPLER_TOLERANCE)


def test_the_bounds_hold_the_independent_coordinates_and_the_dependents_follow(rb, model):
    """Markers of a = 1.1, beyond a's range (−1.2, 1.0): a stops at 1.0 and b, c, s, m are the
    couplers' values at a = 1.0 (their ranges are not imposed: OpenSim imposes a range only on a
    clamped coordinate, and none is here)."""
    names = rb.coordinate_names
    s = np.array([1.1, 0.2, -0.4])                         # a, e, d
    q_true = coupled_joints(rb.general, s)[0]
    result = solve_ik(rb, rb.markers, rbm.marker_positions(rb, q_true)[None])
    lo, hi = coordinate_limits(rb)
    assert result.position[0, names.index("a")] == pytest.approx(hi[names.index("a")], abs=1e-9)
    assert _coupler_residual(model, names, result.position) <= COUPLER_TOLERANCE


def test_the_tracker_solves_a_coupled_body_frame_by_frame(rb, model, ref):
    """MarkerTracker (the IK node's solver) gives solve_ik's numbers, a missing marker weighs 0."""
    lo, hi = coordinate_limits(rb)
    tracker = MarkerTracker(rb, lo, hi, dict(zip(ref["markers"], ref["weights"])))
    tracker.q = rb.general.q_default[rb.general.joint_index]
    observed = np.array(ref["observed"])
    expected = _solve(rb, ref)
    for k, frame in enumerate(observed):
        q, ok = tracker.solve(ref["markers"], frame)
        assert ok and np.array_equal(q, expected.position[k])
    q, ok = tracker.solve(ref["markers"][1:], observed[-1, 1:])      # b1_lat not seen
    assert ok and _coupler_residual(model, rb.coordinate_names, q) <= COUPLER_TOLERANCE
    assert np.abs(q - expected.position[-1]).max() < 1e-2


def _body(path, joints, locked=()):
    from neuromuscular_common.body import parse_body
    return parse_body({"name": "b", "joints": [{"name": n} for n in joints],
                       "plant": {"kind": "osim_skeleton",
                                 "parameters": {"model_file": str(path), "locked_coordinates": list(locked)}}},
                      Path("b.yaml"))


def test_the_ik_node_set_up_builds_the_coupled_tracker_and_honours_locked_coordinates(rb, ref):
    """build_tracker (the IK node's set-up) on a coupled model gives solve_ik's numbers; on a
    body whose plant locks coordinates (the TSM's thorax) its joints are the unlocked ones."""
    from arm_dynamics.ik_setup import IK_NODE_PARAMETERS, build_tracker
    from neuromuscular_common.parameters import resolve
    values = resolve(IK_NODE_PARAMETERS, {"body": "b", "weighted_markers": [n for n, w in zip(ref["markers"], ref["weights"])
                                                                            if w != 1.0],
                                          "marker_weights": [w for w in ref["weights"] if w != 1.0]})
    tracker = build_tracker(_body(DATA / "couplers_markers.osim", rb.coordinate_names), values)
    assert coupled_parameters(tracker.rb) is not None
    tracker.q = rb.general.q_default[rb.general.joint_index]
    expected = _solve(rb, ref)
    for k, frame in enumerate(np.array(ref["observed"][:3])):
        np.testing.assert_array_equal(tracker.solve(ref["markers"], frame)[0], expected.position[k])
    tsm = DATA.parents[4] / "models/tsm-shoulder/TSM_subject_noWeight.osim"
    thorax = [f"ground_thorax_{a}" for a in ("rot_x", "rot_y", "rot_z", "tx", "ty", "tz")]
    names = [c.name for c in load_osim(tsm, urdf_skeleton=False).coordinates if c.name not in thorax]
    tracker = build_tracker(_body(tsm, names, thorax), resolve(IK_NODE_PARAMETERS, {"body": "tsm"}))
    assert tracker.rb.coordinate_names == tuple(names)


def test_a_loop_with_couplers_is_opensims_ik():
    """``loop_couplers_markers.osim`` (``ik_loop_coupler_reference.json``): two chains from ground
    joined at their tips by a PointConstraint, p2 = spline(p1) in one and q3 = 0.5·q1 in the
    other; 5 independent coordinates, 2 left by the loop. Against OpenSim's IK at 1e-10 the bound
    per frame adds to the solvers' √(2 ε F)/σ_min (σ_min now of the marker Jacobian within the
    loop's null space) the loop penalty's offset ‖J_x‖ ‖r‖ / (W² σ_c²) (W = LOOP_WEIGHT, σ_c the
    smallest singular value of the gap's Jacobian, r the weighted marker residual): ≈ 8e-7 rad,
    measured 1.1e-7. The loop is closed to 1e-11 m (projection tolerance 1e-12 m; OpenSim's 1e-5
    run: 6.5e-7 m), the couplers to 1e-12."""
    from arm_dynamics.inverse_kinematics import LOOP_WEIGHT
    lref = json.loads((DATA / "ik_loop_coupler_reference.json").read_text(encoding="utf-8"))
    model = load_osim(DATA / "loop_couplers_markers.osim", urdf_skeleton=False)
    rb = general_rigid_body(model)
    mb, names, free = rb.general, rb.coordinate_names, coupled_parameters(rb)
    assert mb.independent_names == ("p1", "p3", "p4", "q1", "q2") and len(mb.point_constraints) == 1
    result = _solve(rb, lref)
    assert result.success.all()
    loose, tight = (_values(s["frames"], names) for s in lref["solutions"])
    fit = MarkerFit(rb, marker_indices(rb, lref["markers"]))
    w = np.array(lref["weights"])

    def gap(s):
        q = np.zeros(len(names))
        q[free] = s
        return mb.constraint_gap(q)

    bound, slope = np.empty(len(tight)), 1.0
    for k, q in enumerate(result.position):
        s = q[free]
        qj, dq = coupled_joints(mb, s)
        x, jac = fit.positions_and_jacobians(qj)
        jx = (np.sqrt(w)[:, None, None] * (jac @ dq)).reshape(-1, len(s))
        r = (np.sqrt(w)[:, None] * (x - np.array(lref["observed"][k]))).ravel()
        h = 1e-7
        jc = np.column_stack([(gap(s + e) - gap(s - e)) / (2 * h) for e in np.eye(len(s)) * h])
        null = np.linalg.svd(jc)[2][jc.shape[0]:].T
        solver = np.sqrt(2 * 1e-10 * (r @ r)) / np.linalg.svd(jx @ null, compute_uv=False)[-1]
        penalty = (np.linalg.norm(jx, 2) * np.linalg.norm(r)
                   / (LOOP_WEIGHT ** 2 * np.linalg.svd(jc, compute_uv=False)[-1] ** 2))
        bound[k] = solver + penalty
        slope = max(slope, np.abs(dq).max())
    assert bound.max() < 2e-6
    per_coordinate = np.where(np.isin(np.arange(len(names)), free), 1.0, slope)
    np.testing.assert_array_less(np.abs(result.position - tight), bound[:, None] * per_coordinate)
    np.testing.assert_array_less(np.abs(result.position - loose),
                                 np.abs(loose - tight) + bound[:, None] * per_coordinate)
    assert max(np.linalg.norm(mb.constraint_gap(q)) for q in result.position) < 1e-11
    assert _coupler_residual(model, names, result.position) <= COUPLER_TOLERANCE
    assert max(max(f["point_constraint_gaps"].values()) for f in lref["solutions"][0]["frames"]) > 1e-8
    # noise-free markers of OpenSim's assembled (closed) poses: recovered to the solver's step
    exact = _solve(rb, {**lref, "observed": lref["exact_markers"][:3]})
    np.testing.assert_allclose(exact.position, _values(lref["true"][:3], names), atol=1e-8)
