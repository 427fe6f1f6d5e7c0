"""Spinal-segment map of afferent activity (P 3.5, Table 3.3).

The activity of spinal segment i for one fibre type (Ia, II or Ib) is the mean of the muscles'
firing rates f_j weighted by the proportion w_ij of muscle j's motor pool found in segment i:

    a_i = sum_j w_ij f_j / sum_j w_ij                                         (P 3.5)

* The proportions are P Table 3.3 (NHP motor-neuron distribution, C4..T2), kept whole in
  :data:`TABLE_3_3`; the map uses C5, C6, C7, C8, T1 by default (P drops C4 and T2).  The
  selected proportions are not renormalized (renormalizing a row would change the relative
  weight of that muscle in every segment).
* The deltoid row is the biceps row (P Table 3.3 footnote, from human data).
* Pool sizes (P Table 3.2) are deliberately not used (P 3.2, "Neuronal activity by spinal
  segment").
* A muscle without a Table 3.3 row gets zero weight in every segment (P 3.5 text).
* Each MTU is one term j of the sum (P sums over the N_mtu MTUs): the heads of one muscle
  (bicep long/short, tricep long/lateral/medial, ...) each carry their muscle's full row.
* A segment to which no modelled muscle projects (all w_ij = 0) has activity 0 rather than 0/0.
"""
from __future__ import annotations

import re
from typing import Optional, Sequence

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "TABLE_3_3_SEGMENTS",
    "TABLE_3_3",
    "SEGMENTS",
    "normalize_name",
    "row_for_muscle",
    "SegmentMap",
]

#: Segment labels of the columns of every :data:`TABLE_3_3` row.
TABLE_3_3_SEGMENTS: tuple[str, ...] = ("C4", "C5", "C6", "C7", "C8", "T1", "T2")

_BICEPS = (0.0, 0.2016, 0.4651, 0.2523, 0.0808, 0.0, 0.0)

#: P Table 3.3: proportion of each muscle's motor pool per segment, C4, C5, C6, C7, C8, T1, T2
#: (blank cells = 0).  Every row sums to 1 within the 4-decimal rounding of the table.
TABLE_3_3: dict[str, tuple[float, ...]] = {
    "deltoid": _BICEPS,  # taken equal to the biceps (P Table 3.3 footnote)
    "biceps": _BICEPS,
    "triceps": (0.0, 0.0054, 0.0475, 0.2608, 0.5331, 0.1498, 0.0033),
    "flex_carpi_radialis": (0.0, 0.0, 0.0, 0.7647, 0.2164, 0.0189, 0.0),
    "ext_carpi_radialis": (0.0042, 0.1446, 0.5688, 0.2307, 0.0429, 0.0088, 0.0),
    "flex_carpi_ulnaris": (0.0, 0.0, 0.0, 0.0359, 0.7122, 0.2519, 0.0),
    "ext_carpi_ulnaris": (0.0, 0.0, 0.0197, 0.0466, 0.5219, 0.4118, 0.0),
    "abd_poll_longus": (0.0, 0.0, 0.0, 0.0237, 0.3855, 0.5907, 0.0),
    "flex_digit_superficialis": (0.0, 0.0, 0.0, 0.0, 0.2614, 0.7329, 0.0056),
    "ext_digitorum": (0.0, 0.0, 0.0, 0.0325, 0.6519, 0.3156, 0.0),
    "flex_digit_profundus": (0.0, 0.0, 0.0, 0.0216, 0.4395, 0.5081, 0.0308),
    "ext_digiti": (0.0, 0.0, 0.0, 0.0, 0.3128, 0.6492, 0.0379),
}

#: Segments used by P (C4 and T2 dropped).
SEGMENTS: tuple[str, ...] = ("C5", "C6", "C7", "C8", "T1")

_PLURALS = {"biceps": "bicep", "triceps": "tricep"}


def normalize_name(name: str) -> str:
    """Lower-case; runs of spaces, hyphens, dots and underscores become one "_"; the words
    "biceps"/"triceps" lose their plural s.  E.g. "Ext. carpi radialis-longus" ->
    "ext_carpi_radialis_longus", "Biceps Brachii" -> "bicep_brachii"."""
    tokens = [t for t in re.split(r"[\s\-._]+", name.strip().lower()) if t]
    return "_".join(_PLURALS.get(t, t) for t in tokens)


_ROW_KEYS = {normalize_name(row): row for row in TABLE_3_3}


def row_for_muscle(name: str) -> Optional[str]:
    """Table 3.3 row of a muscle or muscle head, or None if it has none.

    Rule: normalize the name (:func:`normalize_name`), then the row is the Table 3.3 name
    (normalized the same way) that equals it or is a prefix of it ending at a word boundary
    ("_").  So "bicep_long", "bicep short", "biceps_brachii" -> "biceps"; "tricep_lateral" ->
    "triceps"; "deltoid_anterior" -> "deltoid"; "ext_carpi_radialis_longus" and "..._brevis" ->
    "ext_carpi_radialis"; "ext_digitorum" -> "ext_digitorum" (not "ext_digiti").  Only the
    table's abbreviations are recognized (not "extensor", "flexor", ...).  A muscle with no
    row (e.g. "brachialis") returns None; :class:`SegmentMap` gives it zero weight.
    """
    key = normalize_name(name)
    matches = [k for k in _ROW_KEYS if key == k or key.startswith(k + "_")]
    if not matches:
        return None
    return _ROW_KEYS[max(matches, key=len)]


class SegmentMap:
    """Weighted average of per-muscle firing rates by spinal segment (P 3.5).

    Parameters
    ----------
    muscle_names : names of the modelled muscles/MTUs, in the order of the rate vectors.
        Names without a Table 3.3 row are allowed: zero weight, listed in
        :attr:`muscles_without_row`.
    segments : segment labels, a subset of :data:`TABLE_3_3_SEGMENTS`; default C5..T1.
    rows : the Table 3.3 row of each muscle (None: no row), e.g. a body file's
        ``spinal_row``; default: found from the names by :func:`row_for_muscle`.

    Attributes
    ----------
    muscle_names : tuple of the muscle names.
    segments : tuple of the segment labels.
    rows : Table 3.3 row used for each muscle (None for no row).
    weights : read-only array (n_segments, n_muscles), w_ij = proportion of muscle j's motor
        pool in segment i (Table 3.3, not renormalized).
    muscles_without_row : names that got zero weight.
    """

    def __init__(self, muscle_names: Sequence[str], segments: Sequence[str] = SEGMENTS,
                 rows: Optional[Sequence[Optional[str]]] = None) -> None:
        if isinstance(muscle_names, str):
            raise TypeError("muscle_names must be a sequence of names, not a single string")
        if len(muscle_names) == 0:
            raise ValueError("muscle_names is empty: at least one muscle is needed")
        if isinstance(segments, str) or len(segments) == 0:
            raise ValueError(f"segments must be a non-empty sequence of labels, got {segments!r}")
        unknown = [s for s in segments if s not in TABLE_3_3_SEGMENTS]
        if unknown:
            raise ValueError(f"unknown segments {unknown}; Table 3.3 has {TABLE_3_3_SEGMENTS}")
        self.muscle_names: tuple[str, ...] = tuple(muscle_names)
        self.segments: tuple[str, ...] = tuple(segments)
        if rows is None:
            rows = [row_for_muscle(m) for m in self.muscle_names]
        if len(rows) != len(self.muscle_names):
            raise ValueError(f"{len(rows)} Table 3.3 rows for {len(self.muscle_names)} muscles")
        bad = sorted({r for r in rows if r is not None and r not in TABLE_3_3})
        if bad:
            raise ValueError(f"unknown Table 3.3 row(s) {bad}; rows: {sorted(TABLE_3_3)}")
        self.rows: tuple[Optional[str], ...] = tuple(rows)
        self.muscles_without_row: tuple[str, ...] = tuple(
            m for m, r in zip(self.muscle_names, self.rows) if r is None
        )
        columns = [TABLE_3_3_SEGMENTS.index(s) for s in self.segments]
        weights = np.zeros((len(self.segments), len(self.muscle_names)))
        for j, row in enumerate(self.rows):
            if row is not None:
                weights[:, j] = np.asarray(TABLE_3_3[row])[columns]
        weights.setflags(write=False)
        self.weights: np.ndarray = weights
        self._total = weights.sum(axis=1)  # (n_segments,)
        self._projected = self._total > 0   # segments some modelled muscle projects to
        self._divisor = np.where(self._projected, self._total, 1.0)  # no 0/0 for the others

    def activity(self, rates: ArrayLike) -> np.ndarray:
        """Segment activity a_i = sum_j w_ij f_j / sum_j w_ij (P 3.5), imp/s.

        Parameters
        ----------
        rates : firing rates f_j of one fibre type, shape (n_muscles,) or
            (n_times, n_muscles), in the order of ``muscle_names``.

        Returns
        -------
        Array (n_segments,) or (n_times, n_segments).  A segment with sum_j w_ij = 0 gives 0.

        Raises
        ------
        ValueError if rates has the wrong shape (message gives expected and actual shapes) or
        holds NaN/inf.
        """
        f = np.asarray(rates, dtype=float)
        n = len(self.muscle_names)
        if f.ndim not in (1, 2) or f.shape[-1] != n:
            raise ValueError(
                f"rates must have shape ({n},) or (n_times, {n}) for {n} muscles, "
                f"got shape {f.shape}"
            )
        if not np.isfinite(f).all():
            raise ValueError("rates contains NaN or infinite values")
        weighted = f @ self.weights.T  # (..., n_segments)
        return np.where(self._projected, weighted / self._divisor, 0.0)

    def activity_table(self, rates: ArrayLike) -> np.ndarray:
        """P 3.5 for several fibre types at once: rates (n_muscles, k) -> (n_segments, k).

        The mapper node and the in-process runner both call this, so they round alike.
        """
        return self.activity(np.asarray(rates, dtype=np.float64).T).T


# -- the mapper node's parameters (ROS-free table, shared with the in-process runner) -------
from neuromuscular_common.body import Body  # noqa: E402
from neuromuscular_common.parameters import (Param, ParameterError, check_names,  # noqa: E402
                                             check_required)

MAPPER_PARAMETERS: dict[str, Param] = {
    "body": Param("", check_required, "body name (bodies/ search path) or body file path: its "
                  "muscles and their Table 3.3 rows (spinal_row)"),
    "segments": Param(list(SEGMENTS), check_names, "spinal segments (P 3.5: C4 and T2 dropped)"),
}


def segment_map_for(body: Body, segments: Sequence[str]) -> SegmentMap:
    """The map of a body's muscles, each with the Table 3.3 row its body file names."""
    try:
        return SegmentMap(body.muscle_names, segments, [m.spinal_row for m in body.muscles])
    except ValueError as exc:
        raise ParameterError(f"{body.path}: {exc}") from None
