"""An in-order map over forked worker processes, for the import's independent pieces of work
(the path fit's scan lines, batches of exact paths and per-muscle fits: :mod:`.path_fit`).

The function and its items are not pickled: the workers are forked after they are set, and
only the item's index goes to a worker and its result (numpy arrays, dicts) comes back. The
results are those of the same calls in this process, in the items' order, whatever the number
of workers: a fit made with one job or with several writes the same bytes.
"""
from __future__ import annotations

import multiprocessing
import os
import signal
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

_WORK: dict[str, Any] = {}


def default_jobs() -> int:
    """The CPUs this process may run on (``os.sched_getaffinity``), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:          # not on Linux
        return max(1, os.cpu_count() or 1)


def _call(index: int) -> Any:
    return _WORK["fn"](_WORK["items"][index])


def ordered_map(fn: Callable[[Any], Any], items: Sequence[Any], jobs: int = 1) -> Iterator[Any]:
    """``fn(item)`` for every item, yielded in the items' order; with ``jobs`` > 1 (and more
    than one item, on a platform that forks) computed in ``min(jobs, len(items))`` forked
    worker processes. An exception raised by ``fn`` is raised here, the workers stopped."""
    items = list(items)
    if jobs <= 1 or len(items) <= 1 or "fork" not in multiprocessing.get_all_start_methods() \
            or _WORK:          # nested: the worker runs its own items in itself
        for item in items:
            yield fn(item)
        return
    _WORK.update(fn=fn, items=items)
    try:
        # Ctrl-C is the parent's to handle: it stops the map after the running items
        with ProcessPoolExecutor(max_workers=min(jobs, len(items)),
                                 mp_context=multiprocessing.get_context("fork"),
                                 initializer=signal.signal,
                                 initargs=(signal.SIGINT, signal.SIG_IGN)) as pool:
            futures = [pool.submit(_call, i) for i in range(len(items))]
            try:
                for future in futures:
                    yield future.result()
            finally:
                for future in futures:
                    future.cancel()
    finally:
        _WORK.clear()
