"""Exact solver of the bound-constrained least squares of the static optimization (P 2.17–2.18).

    minimize  f(x) = ‖x‖² + ‖B x − c‖²   subject to  lo ≤ x ≤ hi          (bounds may be ±inf)

with B (m, n), m ≪ n (m: the joints, 2–7; n: the muscles, 6–39). This is the static
optimization with the reserves eliminated (:mod:`.static_optimization`, module doc) and the
acceleration-penalty form of P 2.17. f is strictly convex, so the minimizer is unique.

Method: the dual, which has only m variables. With the residual y = c − B x as multiplier,
the KKT conditions of the problem are

    x = clip(Bᵀ y, lo, hi),     F(y) = y + B clip(Bᵀ y, lo, hi) − c = 0

(x minimizes ‖x‖² − 2 yᵀB x over the box, i.e. ‖x − Bᵀy‖²: the clipped Bᵀy). F is the
gradient of the strongly convex, piecewise-quadratic dual function

    ψ(y) = ½ ‖y‖² − cᵀy + Σ_i h_i((Bᵀy)_i),   h_i(z) = ½ p² + p (z − p),  p = clip(z, lo_i, hi_i)

(h_i' = clip), so F(y) = 0 is solved by the semismooth Newton method on ψ: the generalized
Jacobian I + B_F B_Fᵀ (F: the variables with Bᵀy strictly inside their bounds) is symmetric
positive definite (m × m), the Newton step is a descent direction of ψ, and a backtracking
(Armijo) line search on ψ makes it converge from any start, locally in finitely many steps
once the bound sets are right (ψ is quadratic there). Stop: ‖F(y)‖∞ ≤ ``TOL`` (1 + ‖c‖∞).
The primal x = clip(Bᵀy) is then feasible by construction and optimal to the same tolerance.
Fallback (after ``MAX_ITERATIONS``, or once the best ‖F(y)‖∞ has not halved for
``STALL_ITERATIONS`` Newton steps): ``scipy.optimize.lsq_linear`` (BVLS) on [I; B] x ≈ [0; c],
the same minimizer to BVLS's tolerance. (On the pyomeca recording's macaque replay, whose
reserves are forced and B reaches 4e3, the Newton iteration stalls at ‖F‖ ≈ 1e1–1e3 on nearly
every step: 100 iterations of ≈ 7 line-search evaluations each were ≈ 60 % of the replay's
time before the fallback; benchmarks/README.md, "Replay benchmark per stage".)
Warm start: the previous sample's y (for the static optimization, y are the reserve controls
ρ = τ_res/s), usually one or two Newton steps from one 1 ms step to the next.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Stopping tolerance on the dual residual F(y), relative to 1 + ‖c‖∞.
TOL = 1e-12
#: Newton iterations allowed (each one m × m solve).
MAX_ITERATIONS = 100
#: Newton steps without halving the best ‖F(y)‖∞ after which the iteration is taken as stalled.
STALL_ITERATIONS = 10
#: Armijo constant and backtracking factor of the line search on ψ.
ARMIJO = 1e-4
BACKTRACK = 0.5


@dataclass(frozen=True)
class BoxQPResult:
    """x (n,) the minimizer; y (m,) = c − B x, the dual (the warm start of the next call);
    iterations: Newton steps; success: ‖F(y)‖∞ met the tolerance."""

    x: np.ndarray
    y: np.ndarray
    iterations: int
    success: bool


def _dual(b: np.ndarray, c: np.ndarray, lo: np.ndarray, hi: np.ndarray, y: np.ndarray
          ) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """(ψ(y), F(y), x = clip(Bᵀy), free mask) (module doc)."""
    z = b.T @ y
    p = np.clip(z, lo, hi)
    psi = 0.5 * float(y @ y) - float(c @ y) + float(np.sum(0.5 * p * p + p * (z - p)))
    return psi, y + b @ p - c, p, (z > lo) & (z < hi)


def solve_box_qp(b: np.ndarray, c: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                 y0: np.ndarray | None = None) -> BoxQPResult:
    """min ‖x‖² + ‖B x − c‖², lo ≤ x ≤ hi (module doc). ``y0``: warm start of the dual."""
    b, c = np.asarray(b, dtype=float), np.asarray(c, dtype=float)
    m, n = b.shape
    lo = np.broadcast_to(np.asarray(lo, dtype=float), (n,))
    hi = np.broadcast_to(np.asarray(hi, dtype=float), (n,))
    if np.any(lo > hi):
        raise ValueError("a lower bound is above its upper bound")
    tol = TOL * (1.0 + float(np.max(np.abs(c), initial=0.0)))
    y = np.zeros(m) if y0 is None else np.array(y0, dtype=float).reshape(m)
    psi, grad, x, free = _dual(b, c, lo, hi, y)
    eye = np.eye(m)
    best, best_it = np.inf, 0
    for it in range(MAX_ITERATIONS + 1):
        residual = float(np.max(np.abs(grad), initial=0.0))
        if residual <= tol:
            return BoxQPResult(x, y, it, True)
        if residual <= 0.5 * best:
            best, best_it = residual, it
        if it == MAX_ITERATIONS or it - best_it >= STALL_ITERATIONS:
            break
        bf = b[:, free]
        d = -np.linalg.solve(eye + bf @ bf.T, grad)
        slope = float(grad @ d)            # < 0: the Jacobian is positive definite
        step = 1.0
        while True:
            y_new = y + step * d
            psi_new, grad_new, x_new, free_new = _dual(b, c, lo, hi, y_new)
            # Armijo on ψ, or (where ψ's rounding, ~eps ‖B‖² ‖y‖², hides the decrease
            # near the solution) the residual halved
            if (psi_new <= psi + ARMIJO * step * slope or step < 1e-12
                    or np.max(np.abs(grad_new)) <= 0.5 * np.max(np.abs(grad))):
                break
            step *= BACKTRACK
        y, psi, grad, x, free = y_new, psi_new, grad_new, x_new, free_new
    # stalled or out of iterations: BVLS on the stacked system [I; B] x ≈ [0; c]
    from scipy.optimize import lsq_linear
    sol = lsq_linear(np.vstack([np.eye(n), b]), np.concatenate([np.zeros(n), c]),
                     bounds=(lo, hi), method="bvls", tol=1e-12)
    x = np.clip(sol.x, lo, hi)
    return BoxQPResult(x, c - b @ x, it, bool(sol.success))
