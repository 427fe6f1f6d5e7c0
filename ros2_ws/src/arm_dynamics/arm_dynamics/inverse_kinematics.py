"""Inverse kinematics from marker positions (P 2.14, P 2.2), ROS-free.

Per frame, weighted least squares within the joint limits:

    min_q  Σ_i ω_i ‖x_i^exp − x_i(q)‖²,   lower ≤ q ≤ upper          (P 2.14)

with x_i(q) the model's marker positions in ground (Pinocchio OP_FRAMEs of
:mod:`.rigid_body`) and the residual Jacobian √ω_i ∂x_i/∂q the markers' linear frame
Jacobians (``LOCAL_WORLD_ALIGNED``). ω_i = 1 by default (P: "uniformly set at 1"; OpenSim's
arm26 IK task set also weighs its three markers 1). A marker missing in a frame (NaN, a gap of
the capture) has weight 0 in that frame. Solved by ``scipy.optimize.least_squares`` (trust
region reflective, the bounds as box constraints), frame by frame, each frame warm-started at
the previous frame's solution — what OpenSim's InverseKinematicsSolver does (it solves the same
weighted problem with constraint_weight = ∞ and accuracy 1e-5).

Units: positions m (model/ground frame), angles rad; arrays of coordinates in
``RigidBody.coordinate_names`` order, markers in the order of the names passed. A general
OpenSim body (``RigidBody.general``, :mod:`.osim_multibody`) fits its joints (the unlocked
coordinates) with its own marker Jacobians. Its enforced CoordinateCouplerConstraints hold
exactly, as OpenSim's IK holds them (OpenSim 4.6 ``InverseKinematicsSolver``, an
``AssemblySolver``: the couplers are Simbody constraints, of weight ∞): the unknowns are the
independent coordinates s only (:func:`coupled_parameters`), each dependent joint is its
coupler's value q_d = scale·f(s), chains in dependency order
(:meth:`.osim_multibody.OsimMultibody.coupled`, :func:`coupled_joints`), and the marker
Jacobian is the chain rule ∂x/∂s = ∂x/∂q · ∂q/∂s (∂q_d/∂s = scale·∇f through the chain). The
bounds are the independent coordinates' ranges; a dependent joint's range is not imposed
(OpenSim's IK imposes a range only on a clamped coordinate, and a clamped dependent one the
coupling puts outside its range makes OpenSim's assembly fail). Checked against OpenSim's IK
in ``test/test_ik_couplers.py``: 1e-8 rad from OpenSim's optimum, the couplers to 1e-12. A
body without couplers (the shipped ones) fits every joint, as before.
Its enforced PointConstraints (the TSM's AC loop) and WeldConstraints are respected as
OpenSim's IK respects them (constraint weight ∞): each frame's problem carries the loops' gaps
(:meth:`.osim_multibody.OsimMultibody.constraint_gap`: m, and a weld's orientation rows in rad)
as residual rows of weight :data:`LOOP_WEIGHT` (m⁻¹ or rad⁻¹ against the markers' 1), and its
solution is then projected onto the loops with the least change of the coordinates
(:meth:`.osim_multibody.OsimMultibody.project`, to 1e-12): a marker fit within
≈ (marker residual / LOOP_WEIGHT)² of the exactly constrained one. With couplers too, the gap rows and the projection act on the independent
coordinates (OpenSim's IK of a loop with couplers: within 1.1e-7 rad, ``test_ik_couplers.py``;
of a welded loop: ``test_osim_weld.py``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pinocchio as pin

from .rigid_body import RigidBody

#: Step tolerance of the solver, rad (OpenSim's IK accuracy setting is 1e-5).
X_TOL = 1e-10
#: Relative cost-change and gradient tolerances.
F_TOL = 1e-12
G_TOL = 1e-12
#: Weight of a loop constraint's gap rows against the markers' unit weights (module doc).
LOOP_WEIGHT = 1e3
#: Central-difference step of the gap's Jacobian, rad or m (the gap is smooth; truncation
#: ≈ h² · curvature ≈ 1e-14 m, rounding ≈ 1e-16 / h ≈ 1e-9 relative).
LOOP_STEP = 1e-7


@dataclass(frozen=True)
class IKResult:
    """Angles per frame and the marker fit.

    Attributes:
        position: q per frame, (T, n_coordinates), rad.
        marker_error: per frame and marker, ‖x^exp − x(q)‖, (T, n_markers), m (NaN where
            the marker is missing).
        rms_error: per frame, the weighted RMS marker error √(Σ ω e² / Σ ω), (T,), m.
        success: per frame, the solver's convergence flag, (T,).
    """

    position: np.ndarray
    marker_error: np.ndarray
    rms_error: np.ndarray
    success: np.ndarray


def marker_indices(rb: RigidBody, names: Sequence[str]) -> np.ndarray:
    """Index in ``rb.markers`` of each marker name (KeyError naming the unknown ones)."""
    unknown = [n for n in names if n not in rb.markers]
    if unknown:
        raise KeyError(f"markers {unknown} are not on the model (it has {list(rb.markers)})")
    return np.array([rb.markers.index(n) for n in names], dtype=int)


def coordinate_limits(rb: RigidBody) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) joint limits of the rigid body (the URDF's = the .osim ranges), rad."""
    if rb.general is not None:
        return rb.general.lower.copy(), rb.general.upper.copy()
    return (rb.model.lowerPositionLimit[rb.perm].copy(),
            rb.model.upperPositionLimit[rb.perm].copy())


class MarkerFit:
    """The residual r(q) = √ω (x(q) − x^exp) of P 2.14 and its Jacobian for a set of markers.

    ``frames``: indices into ``rb.markers`` (:func:`marker_indices`).
    """

    def __init__(self, rb: RigidBody, frames: np.ndarray) -> None:
        self.rb = rb
        self.frame_ids = [int(rb.marker_frames[i]) for i in frames]
        self.marker_rows = np.asarray(frames, dtype=int)

    def positions(self, q: np.ndarray) -> np.ndarray:
        """Marker positions x(q) in ground, (n_markers, 3), m."""
        rb = self.rb
        if rb.general is not None:
            return rb.general.marker_positions(q)[self.marker_rows]
        pin.framesForwardKinematics(rb.model, rb.data, rb.to_pin(q))
        return np.array([rb.data.oMf[f].translation for f in self.frame_ids])

    def positions_and_jacobians(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """x(q), (n_markers, 3), and ∂x/∂q, (n_markers, 3, n_coordinates)."""
        rb = self.rb
        if rb.general is not None:
            return rb.general.marker_positions_and_jacobians(q, self.frame_ids)
        qp = rb.to_pin(q)
        pin.computeJointJacobians(rb.model, rb.data, qp)
        pin.updateFramePlacements(rb.model, rb.data)
        x = np.array([rb.data.oMf[f].translation for f in self.frame_ids])
        jac = np.array([pin.getFrameJacobian(rb.model, rb.data, f, pin.LOCAL_WORLD_ALIGNED)[:3]
                        for f in self.frame_ids])
        return x, jac[:, :, rb.perm]


def coupled_parameters(rb: RigidBody) -> np.ndarray | None:
    """Indices (joint order) of the independent coordinates IK fits on a body with enforced
    CoordinateCouplerConstraints, or None when every joint is fitted (no coupler: the shipped
    bodies, and general bodies without couplers)."""
    general = rb.general
    if general is None or len(general.independent_names) == len(general.joint_names):
        return None
    return general.independent_in_joints


def coupled_joints(general, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(q (n_joints,), ∂q/∂s (n_joints, n_s)) at the independent coordinates s: the dependent
    joints from their couplers, chains in dependency order (:meth:`.osim_multibody.OsimMultibody.coupled`)."""
    q, _, _, c = general.coupled(s)
    return q[general.joint_index], c[general.joint_index]


def solve_frame(fit: MarkerFit, observed: np.ndarray, weights: np.ndarray, q0: np.ndarray,
                lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, bool]:
    """One frame of P 2.14: q minimizing Σ ω_i ‖x_i^exp − x_i(q)‖² in [lower, upper].

    ``observed``: (n_markers, 3) m, NaN rows = missing (weight 0); ``weights``: (n_markers,)
    ≥ 0; ``q0``: start (clipped into the bounds); ``q0``, ``lower``, ``upper`` and the result
    over every joint. On a body with couplers (:func:`coupled_parameters`) the unknowns are the
    independent coordinates s (their bounds; ``q0``'s dependent entries unused), the
    dependent joints q_d = scale·f(s) of their couplers and the Jacobian ∂x/∂q · ∂q/∂s (module
    doc). Returns (q, converged).
    """
    observed = np.asarray(observed, dtype=float)
    present = np.all(np.isfinite(observed), axis=1)
    w = np.where(present, np.asarray(weights, dtype=float), 0.0)
    if not np.any(w > 0):
        raise ValueError("no marker with a positive weight in this frame")
    sw = np.sqrt(w)[:, None]
    target = np.where(present[:, None], observed, 0.0)
    cache: dict[str, tuple] = {}
    general = fit.rb.general
    loop = general is not None and general.closes_loops
    free = coupled_parameters(fit.rb)
    if free is not None:                 # unknowns s: the independent coordinates
        lower, upper = np.asarray(lower, float)[free], np.asarray(upper, float)[free]
        q0 = np.asarray(q0, float)[free]

    def joints(x):
        """(q over the joints, ∂q/∂x or None when x is q)."""
        return (x, None) if free is None else coupled_joints(general, x)

    def gap_at(x):
        """A joint vector whose independent entries are x's (all the gap reads, the dependent
        ones following from them inside ``constraint_gap``)."""
        if free is None:
            return x
        q = np.zeros(len(general.joint_names))
        q[free] = x
        return q

    def evaluate(x):
        key = x.tobytes()
        if cache.get("key") != key:
            q, dq = joints(x)
            cache["key"] = key
            cache["value"] = fit.positions_and_jacobians(q) + (q, dq)
        return cache["value"]

    def residual(x):
        xm, _, q, _ = evaluate(x)
        r = (sw * (xm - target)).ravel()
        return np.concatenate([r, LOOP_WEIGHT * general.constraint_gap(q)]) if loop else r

    def jacobian(x):
        _, jac, _, dq = evaluate(x)
        if dq is not None:
            jac = jac @ dq
        j = (sw[:, :, None] * jac).reshape(-1, len(x))
        if not loop:
            return j
        eye = np.eye(len(x)) * LOOP_STEP
        jc = np.column_stack([(general.constraint_gap(gap_at(x + e)) - general.constraint_gap(gap_at(x - e)))
                              / (2 * LOOP_STEP) for e in eye])
        return np.vstack([j, LOOP_WEIGHT * jc])

    # least_squares needs a start strictly inside finite bounds
    span = upper - lower
    x0 = np.clip(q0, lower + 1e-9 * span, upper - 1e-9 * span)
    from scipy.optimize import least_squares
    sol = least_squares(residual, x0, jac=jacobian, bounds=(lower, upper), method="trf",
                        x_scale="jac", xtol=X_TOL, ftol=F_TOL, gtol=G_TOL, max_nfev=200)
    q = joints(sol.x)[0]
    if loop:
        return general.project(q)[0], bool(sol.success)
    return q, bool(sol.success)


def solve_ik(rb: RigidBody, marker_names: Sequence[str], observed: np.ndarray,
             weights: Sequence[float] | None = None, q0: np.ndarray | None = None,
             lower: np.ndarray | None = None, upper: np.ndarray | None = None) -> IKResult:
    """P 2.14 for every frame of ``observed`` (T, n_markers, 3) m, warm-started frame to frame.

    ``marker_names``: the markers of ``observed``'s second axis (model marker names);
    ``weights``: ω per marker (default 1); ``q0``: start of the first frame (default: the
    middle of the limits clipped to include 0, i.e. 0 where it is inside them);
    ``lower``/``upper``: joint limits (default the model's, :func:`coordinate_limits`).
    """
    observed = np.asarray(observed, dtype=float)
    if observed.ndim != 3 or observed.shape[1:] != (len(marker_names), 3):
        raise ValueError(f"observed markers have shape {observed.shape}, expected "
                         f"(T, {len(marker_names)}, 3)")
    fit = MarkerFit(rb, marker_indices(rb, marker_names))
    lo, hi = coordinate_limits(rb)
    lo = lo if lower is None else np.asarray(lower, dtype=float)
    hi = hi if upper is None else np.asarray(upper, dtype=float)
    w = np.ones(len(marker_names)) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != (len(marker_names),) or np.any(w < 0):
        raise ValueError(f"weights {w.tolist()} must be one value >= 0 per marker")
    q = np.clip(np.zeros(len(lo)), lo, hi) if q0 is None else np.asarray(q0, dtype=float)
    n_frames = observed.shape[0]
    qs = np.empty((n_frames, len(lo)))
    errors = np.full((n_frames, len(marker_names)), np.nan)
    rms = np.empty(n_frames)
    success = np.empty(n_frames, dtype=bool)
    for k in range(n_frames):
        q, success[k] = solve_frame(fit, observed[k], w, q, lo, hi)
        qs[k] = q
        e = np.linalg.norm(fit.positions(q) - observed[k], axis=1)
        present = np.isfinite(e)
        errors[k, present] = e[present]
        wk = w[present]
        rms[k] = np.sqrt(np.sum(wk * e[present] ** 2) / np.sum(wk))
    return IKResult(qs, errors, rms, success)


class MarkerTracker:
    """P 2.14 frame by frame on a stream of marker frames (what the IK node runs).

    ``rb``: the body's rigid body (its markers); ``lower``/``upper``: joint limits, rad;
    ``weights``: ω per model marker name (missing names weigh 1). :meth:`solve` takes one
    frame's marker names and positions (n, 3) m — markers the model does not have are ignored,
    model markers missing from the frame or NaN weigh 0 — and warm-starts at the previous
    frame's angles (the first frame at 0 clipped into the limits).
    """

    def __init__(self, rb: RigidBody, lower: np.ndarray, upper: np.ndarray,
                 weights: dict[str, float] | None = None) -> None:
        unknown = sorted(set(weights or {}) - set(rb.markers))
        if unknown:
            raise KeyError(f"marker weights for {unknown}: not markers of the model "
                           f"(it has {list(rb.markers)})")
        self.rb, self.lower, self.upper = rb, np.asarray(lower, float), np.asarray(upper, float)
        self.weights = np.array([(weights or {}).get(m, 1.0) for m in rb.markers])
        self.fit = MarkerFit(rb, np.arange(len(rb.markers)))
        self.q = np.clip(np.zeros(len(self.lower)), self.lower, self.upper)

    def solve(self, names: Sequence[str], positions: np.ndarray) -> tuple[np.ndarray, bool]:
        """(q, converged) for one frame (module doc); ValueError if no model marker is seen."""
        observed = np.full((len(self.rb.markers), 3), np.nan)
        positions = np.asarray(positions, dtype=float)
        for name, x in zip(names, positions):
            if name in self.rb.markers:
                observed[self.rb.markers.index(name)] = x
        if not np.any(np.all(np.isfinite(observed), axis=1) & (self.weights > 0)):
            raise ValueError(f"no marker of the model in the frame (got {list(names)}, the "
                             f"model has {list(self.rb.markers)})")
        self.q, ok = solve_frame(self.fit, observed, self.weights, self.q, self.lower,
                                 self.upper)
        return self.q.copy(), ok
