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
is fitted on its own samples; a split piece is scaled to its own interval.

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
from scipy.linalg import cho_factor, cho_solve

from .path_surrogate import FORMATS, PathSurrogate, chebyshev_terms, total_degree_exponents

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
                  info: Mapping | None = None) -> tuple[dict, dict[str, dict]]:
    """The path-surrogate JSON (format 2) of one model fitted on samples, and its validation.

    ``coordinates`` (n_coords,) with ``range_min`` / ``range_max`` (rad or m); per muscle
    (n_muscles,) its ``spanned`` coordinates (the others' moment arms are zero), its
    conditional points ``conditions`` [(coordinate, lo, hi)] and its ``splits``
    {coordinate: [values]} (module doc); samples ``q`` (n, n_coords), ``lengths`` (n,
    n_muscles) m and ``moment_arms`` (n, n_muscles, n_coords) m (−∂l/∂q_j; only the spanned
    columns are used). ``validation`` (q, l, r) of the same shapes chooses the degrees; None:
    every ``options.validation_every``-th sample is held out of the least squares for that.
    A coordinate whose range is a single value is left out of every span (no motion to fit).
    ``progress(done, total)`` is called after each piece (total: all pieces of all muscles).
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
    out = []
    for m, name in enumerate(muscles):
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
            done += 1
            if progress is not None:
                progress(done, total)
        out.append({"name": str(name), "coordinates": span, "pieces": pieces})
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
                 paths=None) -> dict[str, dict]:
    """Fit the path surrogate of an imported model from its exact paths, write it to
    ``out_path`` (format 2 JSON) and return the validation per muscle (:func:`validate`) on
    held-out poses the fit never saw.

    ``model``: the ``arm_dynamics.osim.OsimModel`` (its coordinate ranges, name and source);
    ``paths``: its ``muscle_model.osim_paths.ModelPaths`` (built from ``model`` when None):
    ``muscle_names``, ``coordinate_names``, ``spanned(muscle)``, ``conditions(muscle)`` and
    ``lengths(q)`` / ``moment_arms(q)`` of the exact geometry. ``sample_poses(n, rng)`` gives
    poses (n, n_coords) (the caller projects them onto the constraints); default uniform in
    the ranges. Poses: ``n_samples`` to fit (every ``options.validation_every``-th chooses the
    degrees) and ``n_heldout`` (default max(200, n_samples // 4)) for the report, from two
    independent streams of ``seed`` (``numpy.random.SeedSequence(seed).spawn(2)``).
    ``progress(done, total)`` counts batches of exact paths and fitted pieces. A non-finite
    exact length or moment arm is an ``OsimError`` naming the file and the muscle."""
    from arm_dynamics.osim import OsimError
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
    n_pieces = sum(max(1, len(piece_conditions(c))) for c in conditions)   # an upper bound
    batches = -(-n_samples // _BATCH) + -(-n_heldout // _BATCH)
    state = {"done": 0}

    def tick(k: int = 1) -> None:
        state["done"] += k
        if progress is not None:
            progress(state["done"], batches + n_pieces)

    def exact(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ls, rs = [], []
        for i in range(0, len(q), _BATCH):
            ls.append(np.asarray(paths.lengths(q[i:i + _BATCH]), float))
            rs.append(np.asarray(paths.moment_arms(q[i:i + _BATCH]), float))
            tick()
        l, r = np.concatenate(ls), np.concatenate(rs)
        bad = ~(np.isfinite(l) & np.all(np.isfinite(r), axis=2))
        if bad.any():
            i, m = np.argwhere(bad)[0]
            raise OsimError(f"{Path(model.source).name}: ForceSet/{muscles[m]}/GeometryPath: "
                            f"the exact path has no finite length or moment arm at q = "
                            f"{np.round(q[i], 6).tolist()} ({int(bad[:, m].sum())} of {len(q)} "
                            f"poses); lock or narrow the coordinates that reach there (--lock)")
        return l, r

    def poses(n: int, seq) -> np.ndarray:
        q = np.asarray(sampler(n, np.random.default_rng(seq)), float)
        if q.shape != (n, len(names)):
            raise ValueError(f"sample_poses gave {q.shape}, expected ({n}, {len(names)})")
        return q

    if progress is not None:
        progress(0, batches + n_pieces)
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
                         "seed": int(seed)}}
    base = state["done"]

    def fit_progress(done: int, total: int) -> None:
        state["done"] = base + done
        if progress is not None:
            progress(state["done"], batches + n_pieces)

    data, _ = fit_surrogate(model.name, names, lo, hi, muscles,
                            [tuple(paths.spanned(mu)) for mu in muscles], q, l, r,
                            conditions=conditions, options=options, progress=fit_progress,
                            info=info)
    if progress is not None and state["done"] < batches + n_pieces:
        progress(batches + n_pieces, batches + n_pieces)
    report = validate(data, q_h, l_h, r_h, options.targets)
    write_json(data, out_path)
    return report
