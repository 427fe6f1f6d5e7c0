"""Muscle excitation time courses u_m(t) read from a file or a bag (ROS-free).

The input of the MTUs' activation dynamics (P 2.3-2.4, P ch. 2) is an excitation u in [0, 1]
per muscle. An OpenSim user has it as a controls/excitation file of the ForwardTool; a ROS
user as a recorded topic. Three sources, chosen by the path:

* ``.sto`` / ``.mot`` — OpenSim's Storage text format: a header ended by a line
  ``endheader`` (``nRows=``/``nColumns=`` in it are checked when present), one line of
  tab- or space-separated column labels starting with ``time``, then one row of numbers per
  time. A label written as a component path (``/forceset/BIClong``) names the muscle of its
  last element.
* ``.csv`` — a header row ``time,<muscle>,<muscle>,...`` and one row per time
  (lines starting with ``#`` are comments).
* a rosbag2 bag (its directory, or its ``.mcap``/``.db3`` file) — a stamped
  ``Float64MultiArray`` topic whose entities are muscles (default ``/cns/command``, field
  ``alpha_drive``: the excitation the controller sent), read with
  :func:`neuromuscular_bringup.bag_io.read_arrays`.

Rules (every violation is an :class:`ExcitationFileError` naming the file and the column,
row or time): times strictly increasing and finite; every value finite and within [0, 1];
labels unique; columns matched to the body's muscles by name, a column naming no muscle of
the body and a muscle without a column are both errors (a course drives all the body's
muscles or it is the wrong file). Between samples u is interpolated linearly; before the
first and after the last sample the first/last value is held (as numpy's ``interp`` and
OpenSim's piecewise-linear controls do), so a run may be longer than the file.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from neuromuscular_common import search_path
from neuromuscular_common.parameters import ParameterError

STORAGE_SUFFIXES = (".sto", ".mot")
CSV_SUFFIXES = (".csv",)
BAG_SUFFIXES = (".mcap", ".db3")
TIME_COLUMN = "time"


class ExcitationFileError(ParameterError):
    """An excitation file or bag that cannot drive the body; the message names the file and
    the column, row or time at fault."""


@dataclass(frozen=True)
class ExcitationCourse:
    """Excitations sampled at ``times``: ``values[k, m]`` is u of ``muscles[m]`` at
    ``times[k]`` (s). ``source`` names the file (for messages)."""

    times: np.ndarray
    muscles: tuple[str, ...]
    values: np.ndarray
    source: str

    def at(self, t: float) -> np.ndarray:
        """u(t) per muscle: linear interpolation between the samples around ``t``; the first
        (last) sample's values before (after) the file's time range."""
        times = self.times
        if t <= times[0]:
            return self.values[0].copy()
        if t >= times[-1]:
            return self.values[-1].copy()
        k = int(np.searchsorted(times, t, side="right")) - 1
        w = (t - times[k]) / (times[k + 1] - times[k])
        return (1.0 - w) * self.values[k] + w * self.values[k + 1]

    def for_muscles(self, muscles: Sequence[str]) -> "ExcitationCourse":
        """The course with its columns in the order of ``muscles`` (a body's muscle names).

        Raises:
            ExcitationFileError: a column naming no muscle of ``muscles``, or a muscle
                without a column (naming the file and the names)."""
        unknown = [m for m in self.muscles if m not in muscles]
        if unknown:
            raise ExcitationFileError(
                f"{self.source}: column(s) {unknown} name no muscle of the body; its muscles "
                f"are {list(muscles)}")
        missing = [m for m in muscles if m not in self.muscles]
        if missing:
            raise ExcitationFileError(
                f"{self.source}: no column for muscle(s) {missing} (every muscle of the body "
                "needs an excitation column)")
        order = [self.muscles.index(m) for m in muscles]
        return ExcitationCourse(self.times, tuple(muscles), self.values[:, order], self.source)


def checked_course(source: str, labels: Sequence[str], times: np.ndarray,
                   values: np.ndarray, row_names: Sequence[str] | None = None) -> ExcitationCourse:
    """An :class:`ExcitationCourse` after the checks of the module's rules.

    ``labels`` are the muscle columns (without ``time``); ``row_names`` say how a row is
    named in a message (e.g. ``line 12``; default ``row <k>``)."""
    rows = list(row_names) if row_names is not None else [f"row {k}" for k in range(len(times))]
    if len(times) == 0:
        raise ExcitationFileError(f"{source}: no data rows")
    if not labels:
        raise ExcitationFileError(f"{source}: no muscle column besides '{TIME_COLUMN}'")
    duplicates = sorted({m for m in labels if list(labels).count(m) > 1})
    if duplicates:
        raise ExcitationFileError(f"{source}: column(s) {duplicates} appear more than once")
    for k, t in enumerate(times):
        if not math.isfinite(t):
            raise ExcitationFileError(f"{source}: {rows[k]}: column '{TIME_COLUMN}' is {t}")
        if k and t <= times[k - 1]:
            raise ExcitationFileError(
                f"{source}: {rows[k]}: time {t} is not after the previous row's {times[k - 1]} "
                "(times must increase strictly)")
    bad = np.argwhere(~np.isfinite(values) | (values < 0.0) | (values > 1.0))
    if len(bad):
        k, m = bad[0]
        raise ExcitationFileError(
            f"{source}: {rows[k]} (time {times[k]}): column '{labels[m]}' = {values[k, m]} is "
            "not an excitation in [0, 1]")
    return ExcitationCourse(np.asarray(times, dtype=float), tuple(labels),
                            np.asarray(values, dtype=float), source)


def _muscle_label(label: str) -> str:
    """``/forceset/BIClong`` → ``BIClong`` (OpenSim 4 component paths); other labels as is."""
    return label.rstrip("/").rsplit("/", 1)[-1] if label.startswith("/") else label


def _table(source: str, labels: list[str], rows: list[tuple[int, list[str]]]) -> ExcitationCourse:
    """Rows of text fields (with their line numbers) under ``labels`` → a checked course."""
    if not labels or labels[0] != TIME_COLUMN:
        raise ExcitationFileError(f"{source}: the first column must be '{TIME_COLUMN}', got "
                                  f"{labels[0] if labels else 'no column'!r}")
    data = np.empty((len(rows), len(labels)))
    for k, (line, fields) in enumerate(rows):
        if len(fields) != len(labels):
            raise ExcitationFileError(f"{source}: line {line} has {len(fields)} values, the "
                                      f"header has {len(labels)} columns")
        for c, text in enumerate(fields):
            try:
                data[k, c] = float(text)
            except ValueError:
                raise ExcitationFileError(f"{source}: line {line}: column '{labels[c]}' = "
                                          f"{text!r} is not a number") from None
    return checked_course(source, [_muscle_label(m) for m in labels[1:]], data[:, 0], data[:, 1:],
                          [f"line {line}" for line, _ in rows])


def read_storage(path: Path) -> ExcitationCourse:
    """An OpenSim Storage file (``.sto``/``.mot``, version 1 text): header, ``endheader``,
    labels, rows. ``nRows``/``nColumns`` of the header, when given, must match the table."""
    source = str(path)
    lines = path.read_text(encoding="utf-8").splitlines()
    end = next((i for i, line in enumerate(lines) if line.strip() == "endheader"), None)
    if end is None:
        raise ExcitationFileError(f"{source}: no 'endheader' line (not an OpenSim Storage file)")
    header = dict(line.split("=", 1) for line in lines[:end] if "=" in line)
    body = [(i + 1, line.split()) for i, line in enumerate(lines[end + 1:], start=end + 1)
            if line.strip()]
    if not body:
        raise ExcitationFileError(f"{source}: no column labels after 'endheader'")
    (_, labels), rows = body[0], body[1:]
    for key, actual in (("nRows", len(rows)), ("nColumns", len(labels))):
        if key in header:
            try:
                declared = int(header[key].strip())
            except ValueError:
                raise ExcitationFileError(f"{source}: header {key}={header[key].strip()!r} is "
                                          "not an integer") from None
            if declared != actual:
                raise ExcitationFileError(f"{source}: header says {key}={declared}, the table "
                                          f"has {actual}")
    return _table(source, labels, rows)


def read_csv(path: Path) -> ExcitationCourse:
    """A CSV file: header ``time,<muscle>,...``, one row per time, ``#`` comment lines."""
    source = str(path)
    with open(path, newline="", encoding="utf-8") as f:
        rows = [(line, [v.strip() for v in fields])
                for line, fields in enumerate(csv.reader(f), start=1)
                if fields and any(v.strip() for v in fields) and not fields[0].lstrip().startswith("#")]
    if not rows:
        raise ExcitationFileError(f"{source}: empty (expected a header 'time,<muscle>,...')")
    (_, labels), data = rows[0], rows[1:]
    return _table(source, labels, data)


def read_bag(path: Path, topic: str, field: str) -> ExcitationCourse:
    """A bag topic (stamped Float64MultiArray, entities = muscles): ``field`` of every
    message at its stamp (s)."""
    # bag reading is bag_io's (one reader per convention); imported on use because
    # neuromuscular_bringup depends on this package, not the other way round
    from neuromuscular_bringup.bag_io import BagError, read_arrays

    try:
        series = read_arrays(path, topic)
    except BagError as exc:
        raise ExcitationFileError(str(exc)) from None
    source = f"{path} (topic {topic})"
    if field not in series.fields:
        raise ExcitationFileError(f"{source}: no field {field!r}; its fields are "
                                  f"{list(series.fields)}")
    return checked_course(source, list(series.entities), series.times_s,
                          series.values[:, :, series.fields.index(field)],
                          [f"message {k}" for k in range(len(series.times_s))])


def is_bag(path: Path) -> bool:
    """A rosbag2 bag: a directory with ``metadata.yaml``, or an ``.mcap``/``.db3`` file."""
    return (path.is_dir() and (path / "metadata.yaml").is_file()) or path.suffix in BAG_SUFFIXES


def read_excitation_course(path: Path, topic: str = "/cns/command",
                           field: str = "alpha_drive") -> ExcitationCourse:
    """The course in ``path`` (Storage, CSV or bag, by its suffix; ``topic``/``field`` for a
    bag)."""
    if is_bag(path):
        return read_bag(path, topic, field)
    if not path.is_file():
        raise ExcitationFileError(f"excitation file {path} does not exist")
    if path.suffix in STORAGE_SUFFIXES:
        return read_storage(path)
    if path.suffix in CSV_SUFFIXES:
        return read_csv(path)
    raise ExcitationFileError(f"{path}: unknown excitation file type {path.suffix!r}; expected "
                              f"{list(STORAGE_SUFFIXES + CSV_SUFFIXES)} or a rosbag2 bag "
                              f"(a directory with metadata.yaml, or {list(BAG_SUFFIXES)})")


def write_storage(path: Path, course: ExcitationCourse, name: str = "controls") -> Path:
    """Write ``course`` as an OpenSim Storage file (tab-separated, ``%.6f``), the format
    :func:`read_storage` reads and OpenSim's ForwardTool takes as ``controls_file``."""
    lines = [name, "version=1", f"nRows={len(course.times)}",
             f"nColumns={len(course.muscles) + 1}", "inDegrees=no", "endheader",
             "\t".join((TIME_COLUMN, *course.muscles))]
    lines += ["\t".join(f"{v:.6f}" for v in (t, *row))
              for t, row in zip(course.times, course.values)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def find_excitation_file(value: str) -> Path:
    """The file or bag that ``excitation_file`` = ``value`` names: an absolute path as is; a
    relative one in the working directory if it is there, else looked up like model files
    (``$NMLOOP_MODEL_PATH``, then the repository's ``models/``, where the built-in reach
    patterns are, under ``excitations/``)."""
    from arm_dynamics.skeleton import MODEL_PATH_ENV, repository_models

    path = Path(value).expanduser()
    if path.is_absolute() or path.exists():
        if not path.exists():
            raise ExcitationFileError(f"parameter 'excitation_file': {path} does not exist")
        return path.resolve()
    dirs = search_path.directories(MODEL_PATH_ENV, repository_models())
    for directory in dirs:
        if (directory / path).exists():
            return (directory / path).resolve()
    raise ExcitationFileError(f"parameter 'excitation_file' = {value!r} is neither in the "
                              f"working directory nor in {[str(d) for d in dirs]}")


def load_for_body(value: str, muscles: Sequence[str], topic: str = "/cns/command",
                  field: str = "alpha_drive") -> ExcitationCourse:
    """The course that ``excitation_file`` = ``value`` names, columns in ``muscles``' order."""
    return read_excitation_course(find_excitation_file(value), topic, field).for_muscles(muscles)
