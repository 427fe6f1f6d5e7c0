"""Polynomial surrogates of OpenSim muscle-tendon lengths l_MT(q) and their moment arms.

OpenSim's wrapped muscle paths (via points, conditional points, wrap ellipsoids, cylinders and
tori) are replaced by one polynomial per muscle in the scaled coordinates of the joints it
spans (plus, format 3, the exact lengths of its straight joint-crossing segments, below),
fitted on samples OpenSim 4.6 computed from the .osim (``tools/opensim/``). The fitted
coefficients are package data, ``data/paths/<model>.json``. Moment arms are the exact
derivative of the same function (P ch. 2, P Appendix B):

    x_j = (q_j − c_j) / h_j         c, h: centre and half-width of the piece's domain (the
                                    .osim range, or a split piece's interval of it)
    l_MT(q) = Σ_t a_t Π_j T_{e_tj}(x_j)          T_n: Chebyshev polynomials, e_tj their degrees
    r_j(q) = −∂l_MT/∂q_j = −(1/h_j) Σ_t a_t e_tj U_{e_tj − 1}(x_j) Π_{k≠j} T_{e_tk}(x_k)

with total degree Σ_j e_tj ≤ d over the muscle's spanning coordinates.

A muscle whose OpenSim l_MT is not smooth has pieces, each a polynomial with conditions on
single coordinates, all of which must hold where it is in force:
- a conditional path point (active while coordinate c lies in [lo, hi]): one piece fitted
  where it is active, one where it is not, chosen exactly as OpenSim chooses the point
  (lo ≤ q_c ≤ hi);
- a jump or kink of l_MT at a fixed value of one coordinate (wrapping switches that
  ``tools/opensim/path_samples.py`` found on every scanned line): pieces on the intervals
  lo < q_c ≤ hi between the splits.
l_MT may then jump at a piece bound as OpenSim's does; the moment arm there is that of the
piece in force.

Joint-crossing straight segments (format 3): l_MT is the polynomial plus the exact lengths
of the muscle's straight segments between consecutive fixed path points on bodies that move
relative to each other (:mod:`.path_kinematics`, the model's own kinematics in the file's
``kinematics`` block), and r adds their −∂|p_b − p_a|/∂q. Where two such points pass close to
each other (shoulder muscles of the monkey arm) the segment's length is a cone in q, a jump of
the moment arm no polynomial can follow; with the segments exact, the polynomial fits only
the smooth rest (wrapping excess and the constant within-body segments).

Wrapped paths (format 4): a muscle whose path wraps one WrapEllipsoid (the shoulder's
SHOULDER_HUMERUS) has its whole path computed as OpenSim does (:mod:`.path_wrap`: the
straight segments, the first one the ellipsoid meets wrapped over it), so the switches of
the wrap (contact on and off, the side it takes) are in l_MT exactly; its polynomial fits
only the micrometres left (OpenSim's polyline on the surface), and r adds the path's
−∂l/∂q (complex step). A muscle listed in ``kinematics.multi_wraps`` has its whole path
computed with all its wrap objects, ellipsoids and cylinders, as OpenSim's GeometryPath
applies them one after the other (:mod:`.path_multiwrap`, :mod:`.path_cylinder`), the same
way.

Everything is numpy, vectorized over the muscles (all terms of all muscles are evaluated at
once) and over any leading batch axes of q. Units: q in rad, l_MT and r in m (m/rad).
"""
from __future__ import annotations

import copy
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .path_kinematics import SegmentKinematics
from .path_multiwrap import MultiWrappedPaths
from .path_wrap import WrappedPaths

DATA_DIR = Path(__file__).resolve().parent / "data" / "paths"
FORMAT = "muscle_model.path_surrogate/4"
FORMATS = ("muscle_model.path_surrogate/2", "muscle_model.path_surrogate/3",
           FORMAT)   # 2: no segments; 3: no wrapped paths
_CHUNK = 16  # poses per evaluation block: (poses × coordinates × terms) temporaries stay in cache


def available_models() -> tuple[str, ...]:
    """Names of the models whose coefficients ship with the package (``data/paths/*.json``)."""
    return tuple(sorted(p.stem for p in DATA_DIR.glob("*.json")))


def total_degree_exponents(n_vars: int, degree: int) -> np.ndarray:
    """All exponent vectors of ``n_vars`` variables with total degree ≤ ``degree``,
    (n_terms, n_vars) int, ordered by total degree then lexicographically (descending)."""
    rows = [e for d in range(degree + 1)
            for e in sorted(_compositions(d, n_vars), reverse=True)]
    return np.array(rows, dtype=np.int64).reshape(-1, n_vars)


def _compositions(total: int, parts: int) -> list[tuple[int, ...]]:
    """Exponent vectors of ``parts`` non-negative integers summing to ``total``."""
    if parts == 1:
        return [(total,)]
    return [(e,) + rest for e in range(total + 1) for rest in _compositions(total - e, parts - 1)]


def chebyshev_tables(x: np.ndarray, max_degree: int) -> tuple[np.ndarray, np.ndarray]:
    """T_n(x) and T_n'(x) = n U_{n−1}(x) for n = 0 … ``max_degree``: two arrays
    (..., max_degree + 1), by the one recurrence both kinds share, P_{n+1} = 2x P_n − P_{n−1}
    (T_0 = 1, T_1 = x; U_0 = 1, U_1 = 2x), run on T and U together."""
    x = np.asarray(x, dtype=float)
    tu = np.ones((2,) + x.shape + (max_degree + 1,))        # [T, U]
    if max_degree >= 1:
        tu[0, ..., 1] = x
        tu[1, ..., 1] = 2 * x
    two_x = 2 * x
    for e in range(2, max_degree + 1):
        tu[..., e] = two_x * tu[..., e - 1] - tu[..., e - 2]
    t, u = tu
    dt = np.zeros_like(t)
    dt[..., 1:] = np.arange(1, max_degree + 1) * u[..., :-1]
    return t, dt


def chebyshev_terms(x: np.ndarray, exponents: np.ndarray, derivative: bool = False):
    """Tensor Chebyshev terms Π_j T_{e_tj}(x_j) of scaled coordinates ``x`` (..., n_vars) for
    the degree rows (n_terms, n_vars): (..., n_terms); with ``derivative`` also ∂/∂x_j,
    (..., n_vars, n_terms), from T_n' = n U_{n−1}.

    Chebyshev rather than monomials: |T_n| ≤ 1 on [−1, 1] and the fitted coefficients stay the
    size of l_MT's variation, so Σ_t |a_t T_t| stays below 1 m and float64 rounding of l_MT
    stays below 1e-15 m (monomial coefficients of degree-12 fits reach 1e4, 1e8 on a narrow
    piece). Products are formed coordinate by coordinate (prefix and suffix products for
    the derivatives), so no division by anything."""
    x = np.asarray(x, dtype=float)
    n_vars = exponents.shape[1]
    max_e = int(exponents.max(initial=0))
    t = np.ones(x.shape + (max_e + 1,))
    u = np.ones(x.shape + (max_e + 1,))
    if max_e >= 1:
        t[..., 1] = x
        u[..., 1] = 2 * x
    for e in range(2, max_e + 1):
        t[..., e] = 2 * x * t[..., e - 1] - t[..., e - 2]
        u[..., e] = 2 * x * u[..., e - 1] - u[..., e - 2]
    factors = [t[..., j, :][..., exponents[:, j]] for j in range(n_vars)]
    value = np.ones(x.shape[:-1] + (exponents.shape[0],))
    for f in factors:
        value = value * f
    if not derivative:
        return value
    prefix = [np.ones_like(value)]
    for f in factors[:-1]:
        prefix.append(prefix[-1] * f)
    suffix = [np.ones_like(value)]
    for f in factors[:0:-1]:
        suffix.append(suffix[-1] * f)
    suffix = suffix[::-1]
    grad = np.empty(x.shape[:-1] + (n_vars, exponents.shape[0]))
    for j in range(n_vars):
        e = exponents[:, j]
        dt = np.where(e > 0, e * u[..., j, :][..., np.maximum(e - 1, 0)], 0.0)
        grad[..., j, :] = prefix[j] * dt * suffix[j]
    return value, grad


@dataclass(frozen=True)
class MusclePath:
    """One muscle's surrogate as stored: spanning coordinates, and per piece its degree,
    Chebyshev degrees ``exponents`` (n_terms, n_span), ``coefficients`` (n_terms,) in m, the
    scaling ``center`` / ``half_width`` (n_span,) and its ``conditions`` (none: always)."""

    name: str
    coordinates: tuple[str, ...]
    pieces: tuple[dict, ...]


class PathSurrogate:
    """l_MT(q) and r(q) = −∂l_MT/∂q of every muscle of one model.

    ``lengths(q)``: q (..., n_coords) → (..., n_muscles); ``moment_arms(q)`` → (..., n_muscles,
    n_coords), zero for coordinates a muscle does not span. Coordinates are in the order of
    ``coordinates`` (the .osim's); poses outside the .osim ranges extrapolate the polynomial
    (not fitted there)."""

    def __init__(self, data: dict) -> None:
        if data.get("format") not in FORMATS:
            raise ValueError(f"path surrogate format {data.get('format')!r}, expected one of "
                             f"{FORMATS}")
        self.model: str = data["model"]
        self.coordinates: tuple[str, ...] = tuple(data["coordinates"])
        self.range_min = np.asarray(data["range_min"], dtype=float)
        self.range_max = np.asarray(data["range_max"], dtype=float)
        self.center = 0.5 * (self.range_min + self.range_max)
        self.half_width = 0.5 * (self.range_max - self.range_min)
        self.paths = tuple(MusclePath(m["name"], tuple(m["coordinates"]), tuple(m["pieces"]))
                           for m in data["muscles"])
        self.muscles: tuple[str, ...] = tuple(p.name for p in self.paths)
        n_c = len(self.coordinates)
        exps, coefs, starts, piece_muscle, cond, scale = [], [], [], [], [], []
        n_terms = 0
        for m, path in enumerate(self.paths):
            cols = [self.coordinates.index(c) for c in path.coordinates]
            for piece in path.pieces:
                e = np.asarray(piece["exponents"], dtype=np.int64).reshape(-1, len(cols))
                full = np.zeros((e.shape[0], n_c), dtype=np.int64)
                full[:, cols] = e
                exps.append(full)
                coefs.append(np.asarray(piece["coefficients"], dtype=float))
                starts.append(n_terms)
                n_terms += e.shape[0]
                piece_muscle.append(m)
                c_p, h_p = self.center.copy(), self.half_width.copy()
                c_p[cols] = piece["center"]
                h_p[cols] = piece["half_width"]
                scale.append((tuple(c_p), tuple(h_p), e.shape[0]))
                cond.append([self._condition(c) for c in piece.get("conditions", [])])
        self.exponents = np.concatenate(exps)
        self.coefficients = np.concatenate(coefs)
        self._starts = np.asarray(starts)
        self._piece_muscle = np.asarray(piece_muscle)
        self._cond = cond
        self._conditional = [(k, c) for k, c in enumerate(cond) if c]
        self._membership = np.zeros((len(piece_muscle), len(self.paths)))
        self._membership[np.arange(len(piece_muscle)), piece_muscle] = 1.0
        self._build_term_tables(scale, starts)
        self._segments = None
        self._kinematics = None
        self._wraps = None
        self._multi = None
        if data.get("kinematics") and (data["kinematics"]["segments"]
                                       or data["kinematics"].get("wraps")
                                       or data["kinematics"].get("multi_wraps")):
            self._kinematics = SegmentKinematics(data["kinematics"], n_c)
        if self._kinematics is not None and data["kinematics"].get("wraps"):
            wraps = data["kinematics"]["wraps"]
            spans = [[self.coordinates.index(c) for c in data["muscles"][w["muscle"]]["coordinates"]]
                     for w in wraps]
            self._wraps = WrappedPaths(wraps, self._kinematics, sorted({j for s in spans for j in s}))
            self._wrap_membership = np.zeros((len(wraps), len(self.paths)))
            self._wrap_span = np.zeros((len(wraps), n_c))
            for k, (w, cols) in enumerate(zip(wraps, spans)):
                self._wrap_membership[k, w["muscle"]] = 1.0
                self._wrap_span[k, cols] = 1.0
            if np.any(self._wrap_membership.sum(axis=0) > 1):
                raise ValueError(f"{self.model}: a muscle has two wrapped paths")
        if self._kinematics is not None and data["kinematics"].get("multi_wraps"):
            multi = data["kinematics"]["multi_wraps"]
            spans = [[self.coordinates.index(c) for c in data["muscles"][w["muscle"]]["coordinates"]]
                     for w in multi]
            self._multi = MultiWrappedPaths(multi, self._kinematics,
                                            sorted({j for s in spans for j in s}))
            self._multi_membership = np.zeros((len(multi), len(self.paths)))
            self._multi_span = np.zeros((len(multi), n_c))
            for k, (w, cols) in enumerate(zip(multi, spans)):
                self._multi_membership[k, w["muscle"]] = 1.0
                self._multi_span[k, cols] = 1.0
            both = self._multi_membership.sum(axis=0) + (
                self._wrap_membership.sum(axis=0) if self._wraps is not None else 0.0)
            if np.any(both > 1):
                raise ValueError(f"{self.model}: a muscle has two wrapped paths")
        if self._kinematics is not None and data["kinematics"]["segments"]:
            self._segments = self._kinematics
            n_s = self._segments.n_segments
            self._segment_membership = np.zeros((n_s, len(self.paths)))
            self._segment_span = np.zeros((n_s, n_c))
            for m, muscle in enumerate(data["muscles"]):
                cols = [self.coordinates.index(c) for c in muscle["coordinates"]]
                for k in muscle.get("segments", []):
                    self._segment_membership[k, m] = 1.0
                    self._segment_span[k, cols] = 1.0
            if np.any(self._segment_membership.sum(axis=1) != 1):
                raise ValueError(f"{self.model}: every segment must belong to one muscle")

    def _build_term_tables(self, scale: list, starts: list) -> None:
        """The nested (sum-factorized) form of every piece's polynomial, for :meth:`_evaluate`.

        A piece's scaling (centre, half-width per coordinate) is one of a few *groups* (most
        share the .osim ranges). Its spanning coordinates fill ``n_slots`` slots, padded at
        the front with a padding coordinate (x = 0, degree 0: T_0 = 1, T_0' = 0). With its
        terms sorted by their degrees (e_1, …, e_S), the sum Σ_t a_t Π_k T_{e_tk}(x_k) is
        nested, innermost slot first:

            l = Σ_{e_1} T_{e_1}(x_1) Σ_{e_2} T_{e_2}(x_2) … Σ_{e_S} a_{e_1…e_S} T_{e_S}(x_S)

        — a tree whose depth-d nodes are the distinct (piece, e_1 … e_d); each level is one
        gather of T values, one product and one sum over each node's children (``reduceat``
        over contiguous children). Stored per depth d = 1 … S: the flat index of each node's
        T_{e_d}(x_d) in the (n_groups × n_coordinates+1 × degree+1) Chebyshev table, and the
        start of each parent's children."""
        n_c, n_t = len(self.coordinates), len(self.exponents)
        group_of: dict[tuple, int] = {}
        piece_group = np.array([group_of.setdefault((c_p, h_p), len(group_of))
                                for c_p, h_p, _ in scale])
        self._group_center = np.array([c for c, _ in group_of])        # (n_groups, n_c)
        self._group_half_width = np.array([h for _, h in group_of])
        sizes = np.diff(np.append(starts, n_t))
        spans = [np.flatnonzero(np.any(self.exponents[s:s + n] > 0, axis=0))
                 for s, n in zip(starts, sizes)]
        n_slots = max(max((len(j) for j in spans), default=1), 1)
        self._piece_cols = np.full((len(starts), n_slots), n_c)          # n_c: padding
        for p, js in enumerate(spans):
            self._piece_cols[p, n_slots - len(js):] = js
        piece = np.repeat(np.arange(len(starts)), sizes)
        cols = self._piece_cols[piece]                                  # (n_terms, n_slots)
        padded = np.concatenate([self.exponents, np.zeros((n_t, 1), np.int64)], axis=1)
        degree = np.take_along_axis(padded, cols, axis=1)
        key = np.column_stack([piece, degree])                          # (piece, e_1 … e_S)
        order = np.lexsort(key.T[::-1])
        key, cols = key[order], cols[order]
        if np.any(np.all(key[1:] == key[:-1], axis=1)):
            raise ValueError(f"{self.model}: a piece has the same term twice")
        self._max_degree = int(self.exponents.max(initial=0))
        self._nested_coefficients = self.coefficients[order]
        # first row of every node at each depth d = 0 … S (depth 0: the pieces)
        first = []
        for d in range(n_slots + 1):
            new = np.ones(n_t, dtype=bool)
            new[1:] = np.any(key[1:, :d + 1] != key[:-1, :d + 1], axis=1)
            first.append(np.flatnonzero(new))
        self._level_index, self._level_starts = [], []
        for d in range(1, n_slots + 1):
            rows = first[d]
            g = piece_group[key[rows, 0]]
            self._level_index.append((g * (n_c + 1) + cols[rows, d - 1])
                                     * (self._max_degree + 1) + key[rows, d])
            # the children of depth-(d-1) node i start where its first row is
            self._level_starts.append(np.searchsorted(rows, first[d - 1]))
        # h_j per slot (1 on padding): ∂/∂q_j = (1/h_j) ∂/∂x_j
        h = np.concatenate([self._group_half_width, np.ones((len(group_of), 1))], axis=1)
        self._piece_half_width = h[piece_group[:, None], self._piece_cols]
        self._piece_range = np.arange(len(starts))

    @classmethod
    def load(cls, model_or_path: str | Path) -> "PathSurrogate":
        """A packaged model by name (``available_models()``) or a coefficients JSON file."""
        return cls(load_coefficients(model_or_path))

    @property
    def n_straight_segments(self) -> int:
        """Number of exact joint-crossing straight segments (format 3 and 4; 0 otherwise)."""
        return 0 if self._segments is None else int(self._segments.n_segments)

    def without_straight_segments(self) -> "PathSurrogate":
        """A copy that leaves out the exact straight segments (their lengths and moment arms):
        not a model of the paths, only for measuring what the segments cost
        (``benchmarks/cost_growth.py``)."""
        out = copy.copy(self)
        out._segments = None
        return out

    def degrees(self) -> dict[str, list[int]]:
        """Polynomial total degree of each muscle's pieces."""
        return {p.name: [int(piece["degree"]) for piece in p.pieces] for p in self.paths}

    def _condition(self, c: dict) -> tuple[int, float, float, bool, bool]:
        """(coordinate index, lower, upper, lower inclusive, wanted) of a stored condition."""
        j = self.coordinates.index(c["coordinate"])
        if "range" in c:      # conditional path point: active iff lo <= q <= hi
            return (j, float(c["range"][0]), float(c["range"][1]), True, bool(c["active"]))
        lo, hi = c["interval"]  # a split: lo < q <= hi (null: unbounded)
        return (j, -np.inf if lo is None else float(lo), np.inf if hi is None else float(hi),
                False, True)

    def _piece_mask(self, q: np.ndarray) -> np.ndarray:
        """(..., n_pieces): 1 where a piece is in force (all its conditions hold), else 0."""
        mask = np.ones(q.shape[:-1] + (len(self._cond),))
        for k, conditions in self._conditional:
            for j, lo, hi, lower_inclusive, wanted in conditions:
                above = q[..., j] >= lo if lower_inclusive else q[..., j] > lo
                inside = above & (q[..., j] <= hi)
                mask[..., k] *= inside if wanted else ~inside
        return mask

    def _evaluate(self, q: np.ndarray, derivative: bool):
        """l_MT and (with ``derivative``) r = −∂l_MT/∂q at poses q, every piece of every muscle
        at once: the Chebyshev tables T_n(x), T_n'(x) of each scaling group's x = (q − c)/h
        (:func:`chebyshev_tables`), the nested sums of :meth:`_build_term_tables` level by
        level (for ∂/∂x_k the same with T' at slot k: the sums inside slot k are shared with the
        value), and the piece in force per muscle (module doc)."""
        q = np.asarray(q, dtype=float)
        if q.shape[-1] != len(self.coordinates):
            raise ValueError(f"q has {q.shape[-1]} coordinates, {self.model} has "
                             f"{len(self.coordinates)} ({', '.join(self.coordinates)})")
        batch = q.shape[:-1]
        flat = q.reshape(-1, q.shape[-1])
        n_m, n_c = len(self.paths), len(self.coordinates)
        n_p = len(self._starts)
        lengths = np.empty((flat.shape[0], n_m))
        arms = np.empty((flat.shape[0], n_m, n_c)) if derivative else None
        for s in range(0, flat.shape[0], _CHUNK):
            qs = flat[s:s + _CHUNK]
            mask = self._piece_mask(qs)
            x = (qs[:, None, :] - self._group_center) / self._group_half_width
            x = np.concatenate([x, np.zeros(x.shape[:-1] + (1,))], axis=-1)   # padding slot
            t, dt = chebyshev_tables(x, self._max_degree)     # (n, groups, n_c + 1, degree + 1)
            t, dt = t.reshape(len(qs), -1), dt.reshape(len(qs), -1)
            # inner sums, innermost slot first: below[d] at the depth-d nodes (below[S]: a_t)
            n_slots = len(self._level_index)
            below = [None] * n_slots + [np.broadcast_to(self._nested_coefficients,
                                                        (len(qs), len(self._nested_coefficients)))]
            for d in range(n_slots, 0, -1):
                below[d - 1] = np.add.reduceat(
                    below[d] * np.take(t, self._level_index[d - 1], axis=1),
                    self._level_starts[d - 1], axis=-1)
            pieces = below[0]
            lengths[s:s + _CHUNK] = (pieces * mask) @ self._membership
            frames = self._kinematics.body_frames(qs) if self._kinematics is not None else None
            if self._segments is not None:
                seg_l, seg_g = self._segments.lengths_and_gradients(qs, frames)
                lengths[s:s + _CHUNK] += seg_l @ self._segment_membership
            if self._wraps is not None:
                wrap_l, wrap_g = self._wraps.lengths_and_gradients(qs, frames, derivative)
                lengths[s:s + _CHUNK] += wrap_l @ self._wrap_membership
            if self._multi is not None:
                multi_l, multi_g = self._multi.lengths_and_gradients(qs, frames, derivative)
                lengths[s:s + _CHUNK] += multi_l @ self._multi_membership
            if derivative:
                dpieces = np.zeros((len(qs), n_p, n_c + 1))
                for k in range(1, n_slots + 1):   # ∂/∂x of slot k: T' at depth k, T outside
                    g = np.add.reduceat(below[k] * np.take(dt, self._level_index[k - 1], axis=1),
                                        self._level_starts[k - 1], axis=-1)
                    for d in range(k - 1, 0, -1):
                        g = np.add.reduceat(g * np.take(t, self._level_index[d - 1], axis=1),
                                            self._level_starts[d - 1], axis=-1)
                    dpieces[:, self._piece_range, self._piece_cols[:, k - 1]] = (
                        g / self._piece_half_width[:, k - 1])
                # r = −∂l/∂q of the piece in force: (muscles × pieces) @ (pieces × coordinates)
                arms[s:s + _CHUNK] = -(self._membership.T
                                       @ (dpieces[..., :n_c] * mask[..., None]))
                if self._segments is not None:   # structural zeros off the spanning set
                    arms[s:s + _CHUNK] -= self._segment_membership.T @ (seg_g * self._segment_span)
                if self._wraps is not None:
                    arms[s:s + _CHUNK] -= self._wrap_membership.T @ (wrap_g * self._wrap_span)
                if self._multi is not None:
                    arms[s:s + _CHUNK] -= self._multi_membership.T @ (multi_g * self._multi_span)
        lengths = lengths.reshape(batch + (n_m,))
        if derivative:
            return lengths, arms.reshape(batch + (n_m, n_c))
        return lengths

    def lengths(self, q: np.ndarray) -> np.ndarray:
        """Muscle-tendon lengths l_MT (m), (..., n_muscles), at poses q (..., n_coords) (rad)."""
        return self._evaluate(q, derivative=False)

    def moment_arms(self, q: np.ndarray) -> np.ndarray:
        """Moment arms r = −∂l_MT/∂q (m/rad), (..., n_muscles, n_coords), at poses q."""
        return self._evaluate(q, derivative=True)[1]

    def lengths_and_moment_arms(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Both at once (one evaluation of the Chebyshev terms)."""
        return self._evaluate(q, derivative=True)


def load_coefficients(model_or_path: str | Path) -> dict:
    """The parsed coefficients of a packaged model by name (``available_models()``) or of a
    JSON file (FileNotFoundError naming the packaged ones for an unknown name)."""
    path = Path(model_or_path)
    if not path.suffix:
        path = DATA_DIR / f"{model_or_path}.json"
        if not path.is_file():
            raise FileNotFoundError(f"no path surrogate {model_or_path!r}; packaged: "
                                    f"{', '.join(available_models())}")
    return json.loads(path.read_text())


def load_path_surrogate(model_or_path: str | Path) -> PathSurrogate:
    """``PathSurrogate.load``: a packaged model name (e.g. ``"opensim-arm26"``) or a JSON file."""
    return PathSurrogate.load(model_or_path)
