"""Lock-step input assembly: wait until every input of step k has arrived, then compute.

A node in the lock-step graph computes step k only from inputs stamped with step k's sim
time. Messages arrive in any order over DDS; :class:`StepAssembler` buffers them by stamp and
calls back once per stamp, when every required topic has delivered it. Topics that are
``optional`` are passed when present but not waited for.
"""
from __future__ import annotations

from typing import Any, Callable, Iterable


class StepAssembler:
    """Collects one message per required topic per stamp and fires ``on_complete``.

    Args:
        required: topic names that must all deliver a stamp before it is complete.
        on_complete: called as ``on_complete(stamp_ns, {topic: decoded_message})`` in stamp
            order of completion.
    """

    def __init__(self, required: Iterable[str],
                 on_complete: Callable[[int, dict[str, Any]], None]) -> None:
        self.required = frozenset(required)
        if not self.required:
            raise ValueError("a step assembler needs at least one required topic")
        self._on_complete = on_complete
        self._pending: dict[int, dict[str, Any]] = {}
        self.last_completed_ns: int | None = None

    def add(self, topic: str, stamp_ns: int, message: Any) -> None:
        """Offer a decoded message of ``topic`` stamped ``stamp_ns``."""
        if topic not in self.required:
            raise KeyError(f"topic {topic} is not an input of this step assembler")
        if self.last_completed_ns is not None and stamp_ns <= self.last_completed_ns:
            return  # a late duplicate of a step already computed (e.g. transient-local replay)
        inputs = self._pending.setdefault(stamp_ns, {})
        inputs[topic] = message
        if len(inputs) == len(self.required):
            del self._pending[stamp_ns]
            # anything older than a completed step can never complete in order: drop it
            for old in [s for s in self._pending if s < stamp_ns]:
                del self._pending[old]
            self.last_completed_ns = stamp_ns
            self._on_complete(stamp_ns, inputs)

    def waiting_for(self) -> dict[int, set[str]]:
        """For each incomplete stamp, the topics still missing (for diagnostics)."""
        return {s: set(self.required - got.keys()) for s, got in sorted(self._pending.items())}
