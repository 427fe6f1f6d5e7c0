"""Fitting the polynomial path surrogates (:mod:`.path_surrogate`, format 2) from samples.

The one fitter of the project: ``tools/opensim/fit_paths.py`` calls it on OpenSim's samples,
and :func:`import_paths` on the project's own exact paths of an imported .osim
(``muscle_model.osim_paths.ModelPaths``), so that an imported model needs no OpenSim.

Per muscle, per piece and per total degree d = 1, 2, …: the tensor Chebyshev polynomial of
total degree ≤ d in the muscle's spanning coordinates, scaled to [−1, 1] over the piece's
domain (:mod:`.path_surrogate` module doc), fitted in linear least squares to the training
lengths *and* moment arms together: rows l(q_i) and −∂l/∂q_j(q_i) = r_j(q_i), the moment-arm
rows weighted by ``arm_weight``, both in m (P ch. 2: r = −∂l/∂q, so the lengths fix the
constant and the moment arms the shape). The degree kept is the lowest whose errors on the
validation samples (never used in the least squares) are within ``select`` × the targets (a
margin for poses not sampled), else, up to ``max_degree`` and ``max_terms`` (and at most one
term per ``rows_per_term`` least-squares rows), the one with the smallest worst ratio
error/target.

Pieces: a conditional path point (OpenSim's ``ConditionalPathPoint``: active while
lo ≤ q_c ≤ hi) gives one piece where it is active and one where it is not; a split at a fixed
value of one coordinate (a wrapping switch found on every scanned line) gives the pieces
lo < q_c ≤ hi between the splits; the pieces of a muscle are the product of those. Each piece
is fitted on its own samples; a split piece is scaled to its own interval. The splits come
from :func:`scan_splits` (lines along one coordinate at a time, the same scan
``tools/opensim/path_samples.py`` runs on OpenSim's lengths).

Least squares (rank-revealing, for poses on a manifold): the total-degree terms are ordered
by degree (:func:`.path_surrogate.total_degree_exponents`), so the design of degree d is the
first columns of that of degree d + 1; the normal matrix G = AᵀA and Aᵀb are accumulated over
chunks of samples (memory bounded, fixed summation order), its new rows added degree by
degree (cost ≈ that of the final degree alone), and every degree solved by Cholesky of the
unit-diagonal (column-equilibrated) normal matrix plus ``ridge`` × I — Tikhonov
regularisation that damps the directions with singular value below √ridge × the column norm
(1e-5 by default): those the samples do not determine. Poses on a constraint manifold (the
AC PointConstraint of the thoracoscapular shoulder: clavicle and scapula coordinates tied by
three equations) make such directions exactly singular; the ridge gives them zero
coefficients instead of arbitrary large ones, and off-manifold values of the polynomial are
never used. The equilibrated Gram's rounding (≲ 1e-16 × number of terms) stays far below the
ridge, so the solution is as stable as an SVD cutoff at √ridge. Deterministic: the same
samples give the same coefficients, bit for bit (fixed chunk order, no randomness), and
:func:`write_json` the same bytes.

Limits: a polynomial per piece follows what is smooth between piece bounds at fixed values
of one coordinate. A wrap that switches (contact on or off, side flips) along a surface in
the space of several coordinates leaves a moment-arm jump no polynomial can follow; the scan
records such boundaries under ``unsplit`` (flags on some lines only) and the validation
shows the muscle above the targets. The packaged shoulder models handle those muscles with
their exact wrapped path (formats 3 and 4, ``tools/opensim/fit_paths.py``), which this
module does not write.

Units: q in rad (m for translations), l and r in m (m/rad).
"""
from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .path_surrogate import FORMATS, PathSurrogate, chebyshev_terms, total_degree_exponents
from .workers import default_jobs, ordered_map

FORMAT = FORMATS[0]   #: the format written: polynomials with pieces, no segments or wraps
#: acceptance targets (m): length RMS, length max, moment-arm RMS, moment-arm max (issue 17)
TARGETS = (0.5e-3, 2e-3, 1e-3, 3e-3)
ERROR_KEYS = ("length_rms", "length_max", "moment_arm_rms", "moment_arm_max")

Progress = Callable[[int, int], None]
Condition = tuple[str, float, float]   # a conditional point: (coordinate, lo, hi), active iff lo ≤ q ≤ hi


@dataclass(frozen=True)
class FitOptions:
    """The fitter's settings (stored in the JSON's ``fit`` block).

    ``targets``: (length RMS, length max, moment-arm RMS, moment-arm max), m; ``select``: the
    fraction of them the validation errors must meet to stop at a degree; ``ridge``: Tikhonov
    parameter on the unit-diagonal normal matrix (module doc); ``validation_every``: with no
    validation set given, every k-th sample (index ≡ k − 1 mod k) is held out for the degree
    choice; ``min_piece_samples``: a piece with fewer training samples is fitted on all the
    muscle's samples (a sliver of the domain the sampling hardly reached)."""

    targets: tuple[float, float, float, float] = TARGETS
    select: float = 0.3
    max_degree: int = 12
    max_terms: int = 2100
    rows_per_term: int = 10
    arm_weight: float = 1.0
    ridge: float = 1e-10
    validation_every: int = 5
    min_piece_samples: int = 20


@dataclass(frozen=True)
class PieceFit:
    """One piece's polynomial: total ``degree``, Chebyshev degrees ``exponents`` (n_terms,
    n_span), ``coefficients`` (n_terms,) in m, the validation ``errors`` (ERROR_KEYS, m) and
    ``score`` max(errors / targets)."""

    degree: int
    exponents: np.ndarray
    coefficients: np.ndarray
    errors: np.ndarray
    score: float


def errors(pred_l: np.ndarray, pred_r: np.ndarray, l: np.ndarray, r: np.ndarray) -> np.ndarray:
    """[length RMS, length max, moment-arm RMS, moment-arm max] (m) of predictions against
    samples: l (n,), r (n, n_span) over all its columns; zeros for no samples."""
    if l.size == 0:
        return np.zeros(4)
    dl, dr = pred_l - l, pred_r - r
    if dr.size == 0:
        return np.array([np.sqrt(np.mean(dl ** 2)), np.abs(dl).max(), 0.0, 0.0])
    return np.array([np.sqrt(np.mean(dl ** 2)), np.abs(dl).max(),
                     np.sqrt(np.mean(dr ** 2)), np.abs(dr).max()])


def piece_conditions(points: Sequence[Condition] = (),
                     splits: Mapping[str, Sequence[float]] | None = None) -> list[list[dict]]:
    """The pieces of one muscle as lists of JSON conditions (:mod:`.path_surrogate`): the
    product of its conditional points (active / inactive, ``{"coordinate", "range",
    "active"}``) and of the intervals between its splits on each coordinate
    (``{"coordinate", "interval": [lo, hi]}``, None unbounded), in the order given."""
    factors: list[list[dict]] = []
    for coord, lo, hi in points:
        factors.append([{"coordinate": coord, "range": [float(lo), float(hi)], "active": a}
                        for a in (True, False)])
    for coord, at in (splits or {}).items():
        bounds = [None] + sorted(float(a) for a in at) + [None]
        factors.append([{"coordinate": coord, "interval": [bounds[i], bounds[i + 1]]}
                        for i in range(len(bounds) - 1)])
    pieces: list[list[dict]] = [[]]
    for f in factors:
        pieces = [p + [c] for p in pieces for c in f]
    return pieces


POINT_SWITCH_TOL = 1e-3   # rad: a split this close to a conditional point's bound is that switch


def split_values(found: Sequence[dict], points: Sequence[Condition] = (),
                 failure_jump_m: float = math.inf) -> dict[str, list[float]]:
    """The splits of one muscle for :func:`piece_conditions`, {coordinate: [values]}, from
    those a scan found (:func:`scan_splits`: [{"coordinate", "at", "kind", "size_m"}]) less
    jumps larger than ``failure_jump_m`` (a wrapping failure, not a split) and those within
    POINT_SWITCH_TOL of one of its conditional points' bounds (that point's own switch,
    already a piece bound)."""
    bounds = [(c, b) for c, lo, hi in points for b in (lo, hi)]
    out: dict[str, list[float]] = {}
    for s in found:
        if s["kind"] == "jump" and s["size_m"] > failure_jump_m:
            continue
        if any(c == s["coordinate"] and abs(b - s["at"]) < POINT_SWITCH_TOL for c, b in bounds):
            continue
        out.setdefault(s["coordinate"], []).append(s["at"])
    return out


SCAN_POINTS = 301   # poses per scanned line
SCAN_LINES = 4      # base poses per coordinate
SCAN_SEED = 4
FD_STEP = 1e-6      # rad: central-difference step of the slopes a kink is bisected on


def scan_splits(lengths: Callable[[np.ndarray], np.ndarray], range_min: Sequence[float],
                range_max: Sequence[float], spans: Sequence[Sequence[int]],
                muscles: Sequence[str], coordinates: Sequence[str],
                bases: Callable[[int, np.random.Generator], np.ndarray] | None = None,
                progress: Progress | None = None, jobs: int = 1) -> dict:
    """Jumps and kinks of l_MT at a fixed value of one coordinate, whatever the others (the
    wrapping switches that become piece bounds).

    ``lengths(q)``: (n, n_coords) → (n, n_muscles), m; ``spans``: per muscle the indices of
    its spanned coordinates. Along SCAN_LINES lines per coordinate (the others at the values
    of random base poses: ``bases(n, rng)``, default uniform in the ranges, seed SCAN_SEED)
    l_MT is sampled at SCAN_POINTS poses; a second difference above 20× the line's median and
    above 20 µm flags a jump or a kink (moment-arm change ≳ 2 mm) there. A location flagged on
    every line within two steps is a threshold of that coordinate, refined by bisection on the
    first line (a jump's on the length, a kink's on the slope, central difference FD_STEP).
    Returned: {"splits": {muscle: [{"coordinate", "at", "kind", "size_m"}]}, "unsplit":
    {muscle: {coordinate: flags}}} (flags not on every line: boundaries that move with the
    other coordinates, for the report). ``progress(done, total)`` per coordinate; ``jobs``:
    coordinates scanned at once (:func:`.workers.ordered_map`; the same result)."""
    lo, hi = np.asarray(range_min, float), np.asarray(range_max, float)
    rng = np.random.default_rng(SCAN_SEED)
    work = []                  # (j, muscles spanning it, base poses), drawn in coordinate order
    for j in range(len(coordinates)):
        muscles_j = [m for m, s in enumerate(spans) if j in s]
        if not muscles_j or hi[j] <= lo[j]:
            continue
        base_q = (lo + rng.random((SCAN_LINES, lo.size)) * (hi - lo) if bases is None
                  else np.asarray(bases(SCAN_LINES, rng), float))
        work.append((j, muscles_j, base_q))
    out: dict = {"splits": {}, "unsplit": {}}
    if progress is not None:
        progress(0, len(coordinates))
    done = len(coordinates) - len(work)
    for splits, unsplit in ordered_map(
            lambda w: _scan_coordinate(lengths, lo, hi, muscles, coordinates, *w), work, jobs):
        for name, found in splits:
            out["splits"].setdefault(name, []).append(found)
        for name, cname, flags in unsplit:
            out["unsplit"].setdefault(name, {})[cname] = flags
        done += 1
        if progress is not None:
            progress(done, len(coordinates))
    return out


def _scan_coordinate(lengths: Callable[[np.ndarray], np.ndarray], lo: np.ndarray,
                     hi: np.ndarray, muscles: Sequence[str], coordinates: Sequence[str],
                     j: int, muscles_j: Sequence[int], base_q: np.ndarray
                     ) -> tuple[list[tuple[str, dict]], list[tuple[str, str, int]]]:
    """:func:`scan_splits` along coordinate ``j`` from the base poses ``base_q``: the splits
    found [(muscle, split)] and the flags not on every line [(muscle, coordinate, flags)]."""
    cname = coordinates[j]
    splits: list[tuple[str, dict]] = []
    unsplit: list[tuple[str, str, int]] = []

    def at(base: np.ndarray, value: float, m: int) -> float:
        q = base.copy()
        q[j] = value
        return float(np.asarray(lengths(q[None]))[0, m])

    grid = np.linspace(lo[j], hi[j], SCAN_POINTS)
    step = grid[1] - grid[0]
    lines = []
    for base in base_q:
        poses = np.repeat(base[None], SCAN_POINTS, axis=0)
        poses[:, j] = grid
        lines.append(np.asarray(lengths(poses), float))
    lines = np.array(lines)  # (lines, points, muscles)
    for m in muscles_j:
        flagged = []
        for line in lines[:, :, m]:
            d2 = np.abs(np.diff(line, 2))
            flagged.append(np.nonzero((d2 > 20 * np.median(d2)) & (d2 > 2e-5))[0] + 1)
        common = [i for i in flagged[0]
                  if all(np.any(np.abs(f - i) <= 2) for f in flagged[1:])]
        clusters: list[list[int]] = []       # one location per cluster of neighbouring flags
        for i in common:
            if clusters and i - clusters[-1][-1] <= 2:
                clusters[-1].append(i)
            else:
                clusters.append([i])
        for cl in clusters:
            i0, i1 = cl[0] - 1, cl[-1] + 1
            d1 = np.diff(lines[0, :, m])
            k = i0 + int(np.argmax(np.abs(d1[i0:i1 + 1])))  # largest step: k → k+1
            jump = abs(d1[k]) > 5 * np.median(np.abs(d1)) + 2e-4
            if jump:
                a, b = grid[k], grid[k + 1]
                la = at(base_q[0], a, m)
                for _ in range(30):
                    mid = 0.5 * (a + b)
                    if abs(at(base_q[0], mid, m) - la) < 0.5 * abs(d1[k]):
                        a = mid
                    else:
                        b = mid
            else:  # a kink: bisect on which side's slope the midpoint's slope is nearer
                a, b = grid[max(k - 1, 0)], grid[min(k + 2, SCAN_POINTS - 1)]

                def slope(v: float) -> float:
                    return (at(base_q[0], v + FD_STEP, m)
                            - at(base_q[0], v - FD_STEP, m)) / (2 * FD_STEP)

                sa, sb = slope(a), slope(b)
                for _ in range(30):
                    mid = 0.5 * (a + b)
                    sm = slope(mid)
                    if abs(sm - sa) < abs(sm - sb):
                        a = mid
                    else:
                        b = mid
            splits.append((muscles[m], {
                "coordinate": cname, "at": float(0.5 * (a + b)),
                "kind": "jump" if jump else "kink",
                "size_m": float(abs(d1[k]) if jump else np.max(np.abs(
                    np.diff(lines[0, :, m], 2)[i0 - 1:i1])) / step)}))
        rest = sum(len(f) for f in flagged) - len(common) * len(flagged)
        if rest > 0:
            unsplit.append((muscles[m], cname, int(rest)))
    return splits, unsplit


def condition_mask(poses: np.ndarray, coordinates: Sequence[str], conditions: Sequence[dict]) -> np.ndarray:
    """(n,) bool: poses (n, n_coords) where every condition holds, with the semantics of
    :class:`.path_surrogate.PathSurrogate` (range: lo ≤ q ≤ hi; interval: lo < q ≤ hi)."""
    coordinates = list(coordinates)
    mask = np.ones(len(poses), bool)
    for c in conditions:
        q = poses[:, coordinates.index(c["coordinate"])]
        if "range" in c:
            inside = (q >= c["range"][0]) & (q <= c["range"][1])
            mask &= inside if c["active"] else ~inside
        else:
            lo, hi = c["interval"]
            mask &= (q > (-np.inf if lo is None else lo)) & (q <= (np.inf if hi is None else hi))
    return mask


def piece_scaling(conditions: Sequence[dict], cols: Sequence[int], coordinates: Sequence[str],
                  range_min: np.ndarray, range_max: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(centre, half-width) (n_span,) of a piece's scaled coordinates x = (q − c)/h: the
    coordinate ranges, a split piece's spanning coordinate its interval within the range."""
    cols = list(cols)
    lo, hi = np.asarray(range_min, float)[cols].copy(), np.asarray(range_max, float)[cols].copy()
    for cond in conditions:
        j = list(coordinates).index(cond["coordinate"])
        if "interval" in cond and j in cols:
            k = cols.index(j)
            a, b = cond["interval"]
            lo[k] = lo[k] if a is None else max(a, lo[k])
            hi[k] = hi[k] if b is None else min(b, hi[k])
    return 0.5 * (lo + hi), 0.5 * (hi - lo)


def _chunk(n_terms: int, n_span: int) -> int:
    """Samples per block of the design: (samples × (n_span + 1) × terms) temporaries ≲ 32 MB."""
    return int(np.clip(2 ** 22 // max(n_terms * (n_span + 1) * 2, 1), 16, 4096))


def _design(x: np.ndarray, exps: np.ndarray, half: np.ndarray, arm_weight: float) -> np.ndarray:
    """Least-squares rows of samples x (n, s) for the terms ``exps``: the n value rows, then
    for each coordinate j the n rows −arm_weight/h_j ∂/∂x_j, ((1 + s) n, n_terms)."""
    value, grad = chebyshev_terms(x, exps, derivative=True)
    arms = (-arm_weight / half)[None, :, None] * grad               # (n, s, terms)
    return np.concatenate([value[None], arms.transpose(1, 0, 2)]).reshape(-1, len(exps))


def _targets(l: np.ndarray, r: np.ndarray, arm_weight: float) -> np.ndarray:
    """The right-hand side in the row order of :func:`_design`."""
    return np.concatenate([l, arm_weight * r.T.ravel()])


def predict(x: np.ndarray, exps: np.ndarray, coefficients: np.ndarray,
            half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """l (n,) and r = −∂l/∂q (n, s) of one piece at scaled samples x (n, s)."""
    n, s = x.shape
    pl, pr = np.empty(n), np.empty((n, s))
    step = _chunk(len(exps), s)
    for i in range(0, n, step):
        value, grad = chebyshev_terms(x[i:i + step], exps, derivative=True)
        pl[i:i + step] = value @ coefficients
        pr[i:i + step] = -(grad @ coefficients) / half
    return pl, pr


def fit_piece(x: np.ndarray, l: np.ndarray, r: np.ndarray, x_val: np.ndarray, l_val: np.ndarray,
              r_val: np.ndarray, half: np.ndarray, options: FitOptions = FitOptions(),
              max_degree: int | None = None) -> PieceFit:
    """The polynomial of one piece (module doc): training samples x (n, s) scaled to
    [−1, 1], l (n,), r (n, s); validation samples likewise (they choose the degree; none:
    judged on the training samples); ``half`` (s,) the half-widths (∂/∂q = ∂/∂x / h);
    ``max_degree`` caps ``options.max_degree`` (e.g. for a remainder that is not a function a
    polynomial should chase)."""
    from scipy.linalg import cho_factor, cho_solve   # here: the OpenSim venv scans, not fits
    x, l, r = np.asarray(x, float), np.asarray(l, float), np.asarray(r, float)
    if len(x_val) == 0:
        x_val, l_val, r_val = x, l, r
    n, s = x.shape
    targets = np.asarray(options.targets, float)
    select = options.select * targets
    cap = options.max_degree if max_degree is None else min(max_degree, options.max_degree)
    n_rows = n * (1 + s)
    max_k = min(options.max_terms, n_rows // options.rows_per_term)
    top = 1    # the highest degree the term limits allow (degree 1 always)
    while top < cap and math.comb(s + top + 1, top + 1) <= max_k:
        top += 1
    all_exps = total_degree_exponents(s, top)
    b = _targets(l, r, options.arm_weight)
    gram = np.zeros((0, 0))
    rhs = np.zeros(0)
    best: PieceFit | None = None
    for d in range(1, top + 1):
        k = math.comb(s + d, d)
        exps, k0 = all_exps[:k], len(rhs)
        g = np.zeros((k, k))
        g[:k0, :k0] = gram
        h = np.zeros(k)
        h[:k0] = rhs
        step = _chunk(k, s)
        for i in range(0, n, step):     # the new rows of G and Aᵀb, chunk by chunk
            a = _design(x[i:i + step], exps, half, options.arm_weight)
            new = a[:, k0:].T
            g[k0:] += new @ a
            rows = np.concatenate([np.arange(i, min(i + step, n)) + j * n for j in range(s + 1)])
            h[k0:] += new @ b[rows]
        g[:k0, k0:] = g[k0:, :k0].T
        gram, rhs = g, h
        norm = np.sqrt(np.diag(g))
        norm[norm == 0] = 1.0
        eq = g / np.outer(norm, norm)
        eq[np.diag_indices(k)] += options.ridge
        coef = cho_solve(cho_factor(eq, lower=True), h / norm) / norm
        err = errors(*predict(x_val, exps, coef, half), l_val, r_val)
        score = float(np.max(err / targets))
        ok = bool(np.all(err <= select))
        if best is None or score < best.score or ok:
            best = PieceFit(d, exps, coef, err, score)
        if ok:
            break
    return best


def piece_json(fit: PieceFit, center: np.ndarray, half: np.ndarray, conditions: Sequence[dict],
               n_train: int, n_validation: int) -> dict:
    """The stored form of a piece (:mod:`.path_surrogate`), with its validation errors."""
    piece = {"degree": int(fit.degree), "n_terms": int(len(fit.exponents)),
             "center": [float(v) for v in center], "half_width": [float(v) for v in half],
             "exponents": fit.exponents.tolist(),
             "coefficients": [float(v) for v in fit.coefficients],
             "validation_errors_m": {k: float(e) for k, e in zip(ERROR_KEYS, fit.errors)},
             "n_train": int(n_train), "n_validation": int(n_validation)}
    if conditions:
        piece["conditions"] = [dict(c) for c in conditions]
    return piece


def _region_nonempty(conditions: Sequence[dict], coordinates: Sequence[str],
                     range_min: np.ndarray, range_max: np.ndarray) -> bool:
    """Whether a piece's conditions can hold anywhere within the coordinate ranges."""
    coordinates = list(coordinates)
    for c in conditions:
        j = coordinates.index(c["coordinate"])
        lo, hi = range_min[j], range_max[j]
        if "range" in c:
            a, b = c["range"]
            if c["active"] and (b < lo or a > hi or a > b):
                return False
            if not c["active"] and a <= lo and b >= hi:
                return False
        else:
            a, b = c["interval"]
            if (b is not None and b < lo) or (a is not None and a >= hi):
                return False
    return True


def fit_surrogate(model: str, coordinates: Sequence[str], range_min: Sequence[float],
                  range_max: Sequence[float], muscles: Sequence[str],
                  spanned: Sequence[Sequence[str]], q: np.ndarray, lengths: np.ndarray,
                  moment_arms: np.ndarray, *,
                  conditions: Sequence[Sequence[Condition]] | None = None,
                  splits: Sequence[Mapping[str, Sequence[float]]] | None = None,
                  validation: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
                  options: FitOptions = FitOptions(), progress: Progress | None = None,
                  info: Mapping | None = None, jobs: int = 1) -> tuple[dict, dict[str, dict]]:
    """The path-surrogate JSON (format 2) of one model fitted on samples, and its validation.

    ``coordinates`` (n_coords,) with ``range_min`` / ``range_max`` (rad or m); per muscle
    (n_muscles,) its ``spanned`` coordinates (the others' moment arms are zero), its
    conditional points ``conditions`` [(coordinate, lo, hi)] and its ``splits``
    {coordinate: [values]} (module doc); samples ``q`` (n, n_coords), ``lengths`` (n,
    n_muscles) m and ``moment_arms`` (n, n_muscles, n_coords) m (−∂l/∂q_j; only the spanned
    columns are used). ``validation`` (q, l, r) of the same shapes chooses the degrees; None:
    every ``options.validation_every``-th sample is held out of the least squares for that.
    A coordinate whose range is a single value is left out of every span (no motion to fit).
    ``progress(done, total)`` is called after each muscle's pieces (total: all pieces of all
    muscles). ``jobs``: muscles fitted at once (:func:`.workers.ordered_map`; the same result).
    ``info``: extra top-level JSON entries (``source``, ``sampling``).

    Returns (data, validation): data for :class:`.path_surrogate.PathSurrogate` (and
    :func:`write_json`); validation per muscle: :func:`validate`'s errors of the fitted
    surrogate on the validation samples."""
    coordinates = [str(c) for c in coordinates]
    lo, hi = np.asarray(range_min, float), np.asarray(range_max, float)
    q, lengths, moment_arms = (np.asarray(a, float) for a in (q, lengths, moment_arms))
    n_m, n_c = len(muscles), len(coordinates)
    if q.ndim != 2 or q.shape[1] != n_c or lengths.shape != (len(q), n_m) \
            or moment_arms.shape != (len(q), n_m, n_c):
        raise ValueError(f"{model}: samples q {q.shape}, lengths {lengths.shape}, moment arms "
                         f"{moment_arms.shape}; expected (n, {n_c}), (n, {n_m}), (n, {n_m}, {n_c})")
    known = set(coordinates)
    for m, name in enumerate(muscles):
        unknown = [c for c in spanned[m] if c not in known] + [
            c[0] for c in (conditions[m] if conditions is not None else ()) if c[0] not in known] + [
            c for c in (splits[m] if splits is not None else {}) if c not in known]
        if unknown:
            raise ValueError(f"{model}: muscle {name!r}: unknown coordinate(s) {unknown}; "
                             f"the model's are {coordinates}")
        if not any(hi[coordinates.index(c)] > lo[coordinates.index(c)] for c in spanned[m]):
            raise ValueError(f"{model}: muscle {name!r} spans no coordinate with a range "
                             f"({list(spanned[m])}): its length is constant, nothing to fit")
    if np.any(hi < lo) or not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError(f"{model}: coordinate ranges must be finite with min <= max")
    for label, a in (("q", q), ("lengths", lengths), ("moment arms", moment_arms)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{model}: {label} not finite at {int(np.sum(~np.isfinite(a)))} entries")
    if validation is None:
        held = np.arange(len(q)) % options.validation_every == options.validation_every - 1
        validation = (q[held], lengths[held], moment_arms[held])
        q, lengths, moment_arms = q[~held], lengths[~held], moment_arms[~held]
    qv, lv, rv = (np.asarray(a, float) for a in validation)
    conditions = conditions if conditions is not None else [()] * n_m
    splits = splits if splits is not None else [{}] * n_m
    specs = []
    for m in range(n_m):
        conds = [c for c in piece_conditions(conditions[m], splits[m])
                 if _region_nonempty(c, coordinates, lo, hi)]
        specs.append(conds or [[]])
    total, done = sum(len(s) for s in specs), 0
    if progress is not None:
        progress(0, total)

    def fit_muscle(m: int) -> dict:
        span = [c for c in coordinates if c in set(spanned[m])
                and hi[coordinates.index(c)] > lo[coordinates.index(c)]]
        cols = [coordinates.index(c) for c in span]
        pieces = []
        for conds in specs[m]:
            st = condition_mask(q, coordinates, conds)
            sv = condition_mask(qv, coordinates, conds)
            if st.sum() < options.min_piece_samples:
                st = np.ones(len(q), bool)
            c_p, h_p = piece_scaling(conds, cols, coordinates, lo, hi)
            xt = (q[st][:, cols] - c_p) / h_p
            xv = (qv[sv][:, cols] - c_p) / h_p
            fit = fit_piece(xt, lengths[st, m], moment_arms[st, m][:, cols],
                            xv, lv[sv, m], rv[sv, m][:, cols], h_p, options)
            pieces.append(piece_json(fit, c_p, h_p, conds, int(st.sum()), int(sv.sum())))
        return {"name": str(muscles[m]), "coordinates": span, "pieces": pieces}

    out = []
    for m, entry in enumerate(ordered_map(fit_muscle, range(n_m), jobs)):
        out.append(entry)
        done += len(specs[m])
        if progress is not None:
            progress(done, total)
    data = {"format": FORMAT, "model": str(model), **dict(info or {}),
            "fit": {"command": "muscle_model.path_fit.fit_surrogate", **asdict(options),
                    "n_train": int(len(q)), "n_validation": int(len(qv))},
            "coordinates": coordinates, "range_min": lo.tolist(), "range_max": hi.tolist(),
            "muscles": out}
    data["fit"]["targets"] = list(options.targets)
    return data, validate(data, qv, lv, rv, options.targets)


def validate(data: dict, q: np.ndarray, lengths: np.ndarray, moment_arms: np.ndarray,
             targets: Sequence[float] = TARGETS) -> dict[str, dict]:
    """Per muscle, the errors (ERROR_KEYS, m) of the surrogate ``data`` as
    :class:`.path_surrogate.PathSurrogate` evaluates it (what the muscles use) against samples
    q (n, n_coords), lengths (n, n_muscles), moment arms (n, n_muscles, n_coords) over the
    muscle's spanned coordinates, with ``n`` the samples, ``degrees`` of its pieces and
    ``meets_targets``."""
    surrogate = PathSurrogate(data)
    q = np.asarray(q, float)
    pl, pr = surrogate.lengths_and_moment_arms(q)
    report = {}
    for m, path in enumerate(surrogate.paths):
        cols = [surrogate.coordinates.index(c) for c in path.coordinates]
        err = errors(pl[:, m], pr[:, m][:, cols], np.asarray(lengths)[:, m],
                     np.asarray(moment_arms)[:, m][:, cols])
        report[path.name] = {**{k: float(e) for k, e in zip(ERROR_KEYS, err)},
                             "n": int(len(q)), "degrees": [int(p["degree"]) for p in path.pieces],
                             "meets_targets": bool(np.all(err <= np.asarray(targets)))}
    return report


def write_json(data: dict, path: str | Path) -> None:
    """The surrogate JSON as compact text (the same bytes for the same data)."""
    Path(path).write_text(json.dumps(data, separators=(",", ":")) + "\n")


def uniform_poses(range_min: Sequence[float], range_max: Sequence[float]) -> Callable[[int, np.random.Generator], np.ndarray]:
    """The default sampler: n poses (n, n_coords) uniform within the coordinate ranges."""
    lo, hi = np.asarray(range_min, float), np.asarray(range_max, float)

    def sample(n: int, rng: np.random.Generator) -> np.ndarray:
        return lo + rng.random((n, lo.size)) * (hi - lo)
    return sample


_BATCH = 256   # poses per call of the exact paths (progress granularity)


def import_paths(model, out_path: str | Path, *,
                 sample_poses: Callable[[int, np.random.Generator], np.ndarray] | None = None,
                 n_samples: int = 4000, seed: int = 0, progress: Progress | None = None,
                 n_heldout: int | None = None, options: FitOptions = FitOptions(),
                 scan: bool = True, paths=None, jobs: int | None = None) -> dict[str, dict]:
    """Fit the path surrogate of an imported model from its exact paths, write it to
    ``out_path`` (format 2 JSON) and return the validation per muscle (:func:`validate`) on
    held-out poses the fit never saw.

    ``model``: the ``arm_dynamics.osim.OsimModel`` (its coordinate ranges, name and source);
    ``paths``: its ``muscle_model.osim_paths.ModelPaths`` (built from ``model`` when None):
    ``muscle_names``, ``coordinate_names``, ``spanned(muscle)``, ``conditions(muscle)`` and
    ``lengths(q)`` / ``moment_arms(q)`` of the exact geometry. ``sample_poses(n, rng)`` gives
    poses (n, n_coords) (the caller projects them onto the constraints); default uniform in
    the ranges. With ``scan``, :func:`scan_splits` on the exact lengths (its base poses from
    ``sample_poses``) finds the jumps and kinks at fixed values of one coordinate, which
    become piece bounds (:func:`split_values`: not those at a conditional point's own bounds);
    they and the flags not on every line are stored in the JSON's ``scan`` block. Poses:
    ``n_samples`` to fit (every ``options.validation_every``-th chooses the
    degrees) and ``n_heldout`` (default max(200, n_samples // 4)) for the report, from two
    independent streams of ``seed`` (``numpy.random.SeedSequence(seed).spawn(2)``).
    ``progress(done, total)``: total = coordinates scanned + batches of exact paths + muscles
    fitted, done rising to it. A non-finite
    exact length or moment arm is an ``OsimError`` naming the file and the muscle. ``jobs``
    (default :func:`.workers.default_jobs`): worker processes for the scan, the exact paths and
    the fits (:func:`.workers.ordered_map`): the same file with any number."""
    from arm_dynamics.osim import OsimError
    jobs = default_jobs() if jobs is None else int(jobs)
    if paths is None:
        from .osim_paths import ModelPaths
        paths = ModelPaths(model)
    names = tuple(paths.coordinate_names)
    ranges = {c.name: c.range for c in model.coordinates}
    lo = np.array([ranges[c][0] for c in names], float)
    hi = np.array([ranges[c][1] for c in names], float)
    sampler = sample_poses if sample_poses is not None else uniform_poses(lo, hi)
    n_heldout = max(200, n_samples // 4) if n_heldout is None else n_heldout
    fit_seq, held_seq = np.random.SeedSequence(seed).spawn(2)
    muscles = tuple(paths.muscle_names)
    conditions = [tuple(paths.conditions(mu)) for mu in muscles]
    spanned = [tuple(paths.spanned(mu)) for mu in muscles]
    n_scan = len(names) if scan else 0
    batches = -(-n_samples // _BATCH) + -(-n_heldout // _BATCH)
    total = n_scan + batches + len(muscles)
    state = {"done": 0}

    def report_progress(done: int) -> None:
        state["done"] = max(state["done"], done)
        if progress is not None:
            progress(state["done"], total)

    def tick() -> None:
        report_progress(state["done"] + 1)

    def batch(q_b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (np.asarray(paths.lengths(q_b), float), np.asarray(paths.moment_arms(q_b), float))

    def exact(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ls, rs = [], []
        for l_b, r_b in ordered_map(batch, [q[i:i + _BATCH] for i in range(0, len(q), _BATCH)],
                                    jobs):
            ls.append(l_b)
            rs.append(r_b)
            tick()
        l, r = np.concatenate(ls), np.concatenate(rs)
        bad = ~(np.isfinite(l) & np.all(np.isfinite(r), axis=2))
        if bad.any():
            i, m = np.argwhere(bad)[0]
            cls = {mu.name: mu.class_name for mu in getattr(model, "muscles", ())}.get(
                muscles[m], "Muscle")
            raise OsimError(f"{model.source}: ForceSet/{cls} {muscles[m]!r}/GeometryPath: "
                            f"the exact path has no finite length or moment arm at q = "
                            f"{np.round(q[i], 6).tolist()} ({int(bad[:, m].sum())} of {len(q)} "
                            f"poses); lock or narrow the coordinates that reach there (--lock)")
        return l, r

    def poses(n: int, seq) -> np.ndarray:
        rng = seq if isinstance(seq, np.random.Generator) else np.random.default_rng(seq)
        q = np.asarray(sampler(n, rng), float)
        if q.shape != (n, len(names)):
            raise ValueError(f"sample_poses gave {q.shape}, expected ({n}, {len(names)})")
        return q

    report_progress(0)
    found = {"splits": {}, "unsplit": {}}
    if scan:
        def scan_lengths(q: np.ndarray) -> np.ndarray:
            l = np.asarray(paths.lengths(q), float)
            if not np.all(np.isfinite(l)):
                exact(q)      # the one-line error naming the muscle
            return l

        found = scan_splits(scan_lengths, lo, hi,
                            [[names.index(c) for c in s] for s in spanned], muscles, names,
                            bases=lambda n, rng: poses(n, rng),
                            progress=lambda d, t: report_progress(d), jobs=jobs)
    splits = [split_values(found["splits"].get(mu, []), conditions[m])
              for m, mu in enumerate(muscles)]
    q = poses(n_samples, fit_seq)
    l, r = exact(q)
    q_h = poses(n_heldout, held_seq)
    l_h, r_h = exact(q_h)
    source = Path(model.source)
    info = {"source": {"osim": source.name,
                       "osim_sha256": hashlib.sha256(source.read_bytes()).hexdigest()
                       if source.is_file() else None},
            "sampling": {"command": "muscle_model.path_fit.import_paths",
                         "exact_paths": "muscle_model.osim_paths.ModelPaths",
                         "sampler": "uniform" if sample_poses is None else "caller",
                         "n_samples": int(n_samples), "n_heldout": int(n_heldout),
                         "seed": int(seed)},
            "scan": {"command": "muscle_model.path_fit.scan_splits" if scan else None,
                     "splits": found["splits"], "unsplit": found["unsplit"]}}
    base = n_scan + batches

    def fit_progress(done: int, pieces: int) -> None:   # pieces → muscles, rounded down
        report_progress(base + (done * len(muscles)) // max(pieces, 1))

    data, _ = fit_surrogate(model.name, names, lo, hi, muscles, spanned, q, l, r,
                            conditions=conditions, splits=splits, options=options,
                            progress=fit_progress, info=info, jobs=jobs)
    report_progress(total)
    report = validate(data, q_h, l_h, r_h, options.targets)
    write_json(data, out_path)
    return report
