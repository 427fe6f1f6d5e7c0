"""Operating ranges of normalized fibre length and the tendon slack fit (P 2.1.3).

P 2.1.3: the tendon slack length "is generally adjustable in order to preserve the operating
ranges of MTU stretching"; P ch. 4 footnote: keep l̃M = l_M/l_opt within 0.6-1.4. Issue 7
asks for a documented fit of l_s that does it, keeping F_max, l_opt and pennation.

Method (a range-centring fit; the seeds are silent, chosen here): over poses q_k of a workspace, with
the muscle's l_MT(q_k) from the path surrogate, the rigid-tendon fibre length is
(constant-thickness pennation, P 2.7 with l_T = l_s)

    l_M(q; l_s) = √((l_MT(q) − l_s)² + h²),   h = l_opt sin α0,

which decreases monotonically in l_s. The fitted l_s is the one whose range [min_k l̃M, max_k l̃M] is centred on the band's
centre c = (lo + hi)/2 = 1.0: (min + max)/2 = c, found by bisection. The range is the
rigid-tendon one, or (``activations``) the range over the rigid tendon and the elastic
static equilibria at those activations, so that the fibre shortening under force counts. A range wider than the band
(max − min > hi − lo) cannot fit, whatever l_s: the muscle is reported. l_s is kept ≥
``MIN_TENDON_SLACK`` (a fit that would need a shorter or negative tendon is reported too).

The elastic-tendon check (:func:`normalized_fibre_length_range`) takes the static
equilibrium (``hill_mtu.equilibrium_fibre_length``) at given activations as well: under force
the tendon stretches (ε ≈ 0.049 at F_max, Millard) and the fibre is shorter than rigid.
"""
from __future__ import annotations

import numpy as np

from muscle_model import pennation
from muscle_model.hill_mtu import MTUParameters, equilibrium_fibre_length, rigid_tendon_fibre_length

MIN_TENDON_SLACK = 1e-3   # m


def workspace_poses(lower: np.ndarray, upper: np.ndarray, n: int, seed: int) -> np.ndarray:
    """n poses in the box [lower, upper] (rad): a Latin hypercube (one pose per stratum of
    each coordinate) from ``seed``, plus the box's 2^d corners; deterministic."""
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    d = lower.size
    rng = np.random.default_rng(seed)
    u = (np.arange(n)[:, None] + rng.random((n, d))) / n
    for j in range(d):
        u[:, j] = u[rng.permutation(n), j]
    corners = (np.arange(2 ** d)[:, None] >> np.arange(d)) & 1
    return lower + np.concatenate([u, corners]) * (upper - lower)


def rigid_normalized_range(l_mt: np.ndarray, l_opt: float, height: float, l_s: float) -> tuple[float, float]:
    """(min, max) over poses of √((l_MT − l_s)² + h²)/l_opt, the rigid-tendon l̃M of one muscle
    (l_MT − l_s < 0 counts as 0 along the tendon)."""
    along = np.maximum(np.asarray(l_mt, float) - l_s, 0.0)
    l_n = pennation.fibre_length_from_along_tendon(along, height) / l_opt
    return float(l_n.min()), float(l_n.max())


def length_levels(l_mt: np.ndarray, n_levels: int = 2) -> np.ndarray:
    """(n_levels, n_muscles) l_MT values evenly spaced from each muscle's shortest to longest
    over the poses (rows of ``l_mt``); 2 levels = the two extremes."""
    l_mt = np.asarray(l_mt, float)
    lo, hi = l_mt.min(axis=0), l_mt.max(axis=0)
    return lo + np.linspace(0.0, 1.0, n_levels)[:, None] * (hi - lo)


def normalized_fibre_length_range(l_mt: np.ndarray, params: MTUParameters,
                                  activations: tuple[float, ...] = (0.01, 0.5, 1.0),
                                  n_levels: int = 2, xtol: float = 1e-10
                                  ) -> tuple[np.ndarray, np.ndarray]:
    """Per muscle (min, max) of l̃M over the poses (rows of ``l_mt``, m): over the rigid-tendon
    fibre length and the static elastic-tendon equilibrium at each of ``activations``.

    Both fibre lengths are nondecreasing in l_MT (rigid: √((l_MT − l_s)² + h²); elastic: a
    longer MTU stretches fibre and tendon, on the equilibrium branch the bisection follows;
    ``test_operating_range`` checks it on 9 levels), so the extremes over the poses are at each
    muscle's shortest and longest l_MT: the equilibria are solved at ``n_levels`` l_MT values
    between them (:func:`length_levels`), not at every pose."""
    levels = length_levels(l_mt, n_levels)
    ln = [rigid_tendon_fibre_length(levels, params) / params.optimal_fibre_length]
    for a in activations:
        l_m = equilibrium_fibre_length(levels, np.full(params.n, a), params, xtol=xtol)
        ln.append(l_m / params.optimal_fibre_length)
    allv = np.concatenate(ln)
    return allv.min(axis=0), allv.max(axis=0)


def fit_tendon_slack(l_mt: np.ndarray, params: MTUParameters, band: tuple[float, float] = (0.6, 1.4),
                     activations: tuple[float, ...] = (), tol: float = 1e-7) -> np.ndarray:
    """Per muscle, the l_s (m) that centres the l̃M range over the poses on the band's centre
    (module docstring): the rigid-tendon range, and with ``activations`` the range over rigid
    and elastic equilibria (:func:`normalized_fibre_length_range`). Both ranges move down
    monotonically as l_s grows; bisection on all muscles at once, to ``tol``·l_opt."""
    l_mt = np.asarray(l_mt, float)
    centre = 0.5 * (band[0] + band[1])

    def mid(l_s: np.ndarray) -> np.ndarray:
        lo, hi = normalized_fibre_length_range(l_mt, params.replace(tendon_slack_length=l_s),
                                               activations)
        return 0.5 * (lo + hi)

    a = np.full(params.n, MIN_TENDON_SLACK)
    b = np.maximum(l_mt.max(axis=0), 2 * MIN_TENDON_SLACK)   # mid(b) = h/l_opt or l_min: < centre
    clamp = mid(a) <= centre
    while np.any(b - a > tol * params.optimal_fibre_length):
        c = 0.5 * (a + b)
        up = mid(c) > centre
        a, b = np.where(up, c, a), np.where(up, b, c)
    return np.where(clamp, MIN_TENDON_SLACK, 0.5 * (a + b))
