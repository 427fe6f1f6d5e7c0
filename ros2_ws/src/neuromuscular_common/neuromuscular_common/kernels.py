"""Compiled per-step kernels: one decorator, one on-disk cache, one warm-up.

A kernel is a function of scalars and float64/bool arrays, written as plain loops and
compiled by Numba (``numba.njit``) for an explicit signature. The compiled function *is* the
model: no numpy twin is kept beside it.

- Compiled (or loaded from the cache) at its first call, so a process that never calls a
  kernel never loads Numba: that costs about 1 s per process (its import, and numba.np
  importing scipy.linalg to look for BLAS), so a kernel belongs where the process's work
  repays it (the muscle model's wrap geometry and curves), not in a node on the lock-step's
  critical path for a few microseconds a step.
- ``cache=True``: the machine code is written beside the module (its ``__pycache__``) and
  loaded by every later process; ``make build`` warms it (``python -m
  neuromuscular_common.kernels``), so a first run pays no compile.
- ``error_model="numpy"``: a float division by zero gives inf/nan as numpy does (no
  ZeroDivisionError), so a kernel keeps the semantics of the numpy code it replaced.
- No ``fastmath``: IEEE arithmetic, the same result on every run (determinism).
- ``NUMBA_DISABLE_JIT=1`` runs every kernel as the Python it is written in (slowly), for
  debugging with pdb or coverage.

Writing one: loops over rows, scalars in registers, work arrays allocated once per call;
element assignments rather than slice assignments (``r[:] = x`` multiplies the compile
time by four).
"""
from __future__ import annotations

import functools
import importlib
import sys
from pathlib import Path
from typing import Callable, Iterable

#: the text that marks a module as holding kernels (what :func:`warm` imports)
DECORATOR = "@kernel("
_OPTIONS = dict(cache=True, nogil=True, error_model="numpy")


class _Lazy:
    """A function compiled by Numba at its first call (``signature`` None: for the types of
    the kernel that calls it). Compiling binds the compiled function, and the compiled
    helpers it calls, into its module's globals: Numba looks helpers up there, and the
    module's own calls then skip this wrapper."""

    def __init__(self, fn: Callable, signature: str | None) -> None:
        functools.update_wrapper(self, fn)
        self._fn, self._signature, self._compiled = fn, signature, None

    def compiled(self) -> Callable:
        if self._compiled is None:
            import numba
            scope = self._fn.__globals__
            for name in self._fn.__code__.co_names:
                if isinstance(scope.get(name), _Lazy):
                    scope[name] = scope[name].compiled()
            jit = numba.njit(**_OPTIONS)
            if self._signature is not None:
                jit = numba.njit(self._signature, **_OPTIONS)
            self._compiled = jit(self._fn)
            if scope.get(self.__name__) is self:     # later calls go straight to Numba's
                scope[self.__name__] = self._compiled
        return self._compiled

    def __call__(self, *args):
        return self.compiled()(*args)


def kernel(signature: str) -> Callable[[Callable], _Lazy]:
    """Compile ``fn`` for ``signature`` (Numba's type string, e.g.
    ``"void(f8[:, :], f8, b1[:], f8[:])"``), cached on disk. Arrays of layout ``A``
    (``f8[:, :]``) accept any strides; callers pass float64 / bool arrays."""
    return lambda fn: _Lazy(fn, signature)


def helper(fn: Callable) -> _Lazy:
    """A function called from kernels (compiled for the types a kernel calls it with)."""
    return _Lazy(fn, None)


def kernel_modules(packages: Iterable[str]) -> list[str]:
    """The modules of ``packages`` (importable names) whose source defines a kernel."""
    found = []
    for name in packages:
        pkg = importlib.import_module(name)
        for path in sorted(Path(pkg.__file__).parent.glob("*.py")):
            if path.name != "kernels.py" and DECORATOR in path.read_text(encoding="utf-8"):
                found.append(f"{name}.{path.stem}")
    return found


def warm(packages: Iterable[str]) -> list[str]:
    """Compile (or load) every kernel of ``packages``: its machine code is written to the
    on-disk cache. Returns the modules that hold kernels."""
    modules = kernel_modules(packages)
    for m in modules:
        for obj in list(vars(importlib.import_module(m)).values()):
            if isinstance(obj, _Lazy) and obj._signature is not None:
                obj.compiled()
    return modules


PACKAGES = ("neuromuscular_common", "muscle_model", "spindle_reflex", "arm_dynamics",
            "afferent_mapper", "cns_controller")


def main(argv: list[str] | None = None) -> int:
    """``python -m neuromuscular_common.kernels``: warm the cache of every package's kernels
    (those importable from this interpreter's path)."""
    present = []
    for p in PACKAGES:
        try:
            importlib.import_module(p)
        except ImportError:
            continue
        present.append(p)
    # this module's own classes, not __main__'s copy of them
    modules = importlib.import_module("neuromuscular_common.kernels").warm(present)
    origin = Path(importlib.import_module(present[0]).__file__).parents[1]
    print(f"kernels: {len(modules)} module(s) compiled or loaded from {origin}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
