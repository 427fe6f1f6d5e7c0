"""Description files found by name on a search path, or given as a path (bodies, scenarios)."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence


def directories(env_var: str, shipped: Path) -> list[Path]:
    """The directories listed in ``$env_var`` (os.pathsep-separated), then ``shipped``."""
    return [Path(p) for p in os.environ.get(env_var, "").split(os.pathsep) if p] + [shipped]


def named_files(dirs: Sequence[Path], own_directories: bool = False) -> dict[str, Path]:
    """Name (file stem) → ``.yaml`` file, the first directory that has a name winning.

    ``own_directories``: a ``<name>/<name>.yaml`` in a directory counts too (a body directory
    of its own, as ``nmloop model import`` writes it), after that directory's ``*.yaml``."""
    found: dict[str, Path] = {}
    for directory in dirs:
        for path in sorted(Path(directory).glob("*.yaml")):
            found.setdefault(path.stem, path)
        if own_directories:
            for path in sorted(Path(directory).glob("*/*.yaml")):
                if path.stem == path.parent.name:
                    found.setdefault(path.stem, path)
    return found


def is_path(name_or_path: str) -> bool:
    """A ``.yaml``/``.yml`` file or anything with a directory separator is a path, not a name."""
    return name_or_path.endswith((".yaml", ".yml")) or os.sep in name_or_path


def find(name_or_path: str, dirs: Sequence[Path], what: str, error: type[Exception],
         own_directories: bool = False) -> Path:
    """The file of a ``what`` given by name (on ``dirs``) or by path; ``error`` otherwise,
    naming the path or listing the known names."""
    if is_path(name_or_path):
        path = Path(name_or_path).expanduser()
        if not path.is_file():
            raise error(f"{what} file {path} does not exist")
        return path.resolve()
    known = named_files(dirs, own_directories)
    if name_or_path not in known:
        raise error(f"unknown {what} {name_or_path!r}; known: {sorted(known)} (or give the path "
                    f"of a {what} file)")
    return known[name_or_path]
