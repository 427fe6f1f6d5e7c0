"""Neural conduction delays as sim-time delay lines, exact to the exchange step."""
from __future__ import annotations

import numpy as np


def delay_steps(delay_s: float, step_s: float, name: str = "delay") -> int:
    """Number of exchange steps a delay spans; it must be a whole number of steps.

    Raises:
        ValueError: naming the parameter if the delay is negative or not a multiple of the
            step (within 1e-9 s), so that a delay is never silently rounded.
    """
    if delay_s < 0:
        raise ValueError(f"{name} = {delay_s} s is negative")
    n = round(delay_s / step_s)
    if abs(n * step_s - delay_s) > 1e-9:
        raise ValueError(f"{name} = {delay_s} s is not a whole number of exchange steps "
                         f"of {step_s} s")
    return int(n)


class DelayLine:
    """A fixed delay of ``steps`` samples on a vector signal.

    ``push(x_k)`` returns ``x_{k - steps}``. Before the line has filled, it returns the first
    sample pushed (the pathway is assumed to have carried the initial value before t = 0,
    i.e. the system was at rest in its initial state). ``steps = 0`` is a pass-through.
    """

    def __init__(self, steps: int) -> None:
        if steps < 0:
            raise ValueError(f"delay line steps must be >= 0, got {steps}")
        self.steps = steps
        self._buffer: np.ndarray | None = None
        self._head = 0

    def push(self, value: np.ndarray) -> np.ndarray:
        value = np.array(value, dtype=np.float64, copy=True)
        if self.steps == 0:
            return value
        if self._buffer is None:
            self._buffer = np.repeat(value[None, ...], self.steps, axis=0)
        out = self._buffer[self._head].copy()
        self._buffer[self._head] = value
        self._head = (self._head + 1) % self.steps
        return out

    def upcoming(self) -> np.ndarray | None:
        """What the next :meth:`push` will return, ``x_{k+1-steps}`` after ``x_k`` was pushed.

        This is the delayed signal of the next step, known one step early because the line
        delays by at least one step (a loop that must read its delayed input before the
        current sample exists, e.g. the Ia stretch reflex). None before the first push.

        Raises:
            ValueError: for ``steps = 0`` (the next output is the next input: not known yet).
        """
        if self.steps == 0:
            raise ValueError("a delay line of 0 steps cannot tell its next output before the "
                             "next input")
        return None if self._buffer is None else self._buffer[self._head].copy()
