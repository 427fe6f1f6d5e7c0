"""The plant's lock-step barrier: step k+1 starts only when the graph has answered step k.

Each participant is a (node, topic, max_lag_steps) triple. Before the plant integrates from
step k to k+1 every participant's topic must have delivered step ``k - max_lag_steps`` (the
loop closers, e.g. the muscle torques, have lag 0; sinks such as the spinal mapper may trail
by a bounded number of steps so they stay off the critical path). A participant that has not
answered within the wall-clock timeout is named in the error, so nothing hangs silently.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

#: what the plant logs once the graph is ready and step 0 is out, and after its last step
#: (nmloop's supervisor bounds its waits on them: neuromuscular_bringup.graph)
STARTED_MARK = "lock-step started"
COMPLETE_MARK = "run complete:"


@dataclass(frozen=True)
class Participant:
    """A node of the graph the plant waits for, through one of its output topics."""

    node: str
    topic: str
    max_lag_steps: int = 0

    @classmethod
    def parse(cls, spec: str) -> "Participant":
        """Parse ``"node:/topic"`` or ``"node:/topic:lag"`` (the plant's parameter format)."""
        parts = spec.split(":")
        if len(parts) not in (2, 3) or not parts[0] or not parts[1].startswith("/"):
            raise ValueError(f"lock-step participant {spec!r} is not 'node:/topic[:max_lag_steps]'")
        lag = int(parts[2]) if len(parts) == 3 else 0
        if lag < 0:
            raise ValueError(f"lock-step participant {spec!r}: max_lag_steps must be >= 0")
        return cls(parts[0], parts[1], lag)


class LockstepBarrier:
    """Tracks the latest step each participant topic has delivered.

    Steps are indexed from 0; stamps are converted with ``step = (stamp - t0) / dt``.
    """

    def __init__(self, participants: Iterable[Participant], t0_ns: int, step_ns: int) -> None:
        self.participants = tuple(participants)
        self._t0, self._dt = t0_ns, step_ns
        self._latest: dict[str, int] = {p.topic: -1 for p in self.participants}

    @property
    def topics(self) -> tuple[str, ...]:
        return tuple(self._latest)

    def step_of(self, stamp_ns: int) -> int:
        return (stamp_ns - self._t0) // self._dt

    def record(self, topic: str, stamp_ns: int) -> None:
        """Note that ``topic`` delivered the step stamped ``stamp_ns``."""
        k = self.step_of(stamp_ns)
        if k > self._latest[topic]:
            self._latest[topic] = k

    def lagging(self, step: int, final: bool = False) -> list[Participant]:
        """Participants that have not yet delivered what step ``step`` requires.

        With ``final`` every participant must have delivered ``step`` itself (end of run).
        """
        out = []
        for p in self.participants:
            need = step if final else step - p.max_lag_steps
            if self._latest[p.topic] < need:
                out.append(p)
        return out

    def latest_step(self, topic: str) -> int:
        return self._latest[topic]
