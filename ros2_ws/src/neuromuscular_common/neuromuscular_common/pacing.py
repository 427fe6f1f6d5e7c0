"""Paced lock-step: sim time held to the wall clock, and how far the run fell behind it.

A paced run (``nmloop run … --pace P``) is the ordinary lock-step run — the plant still waits
for every participant at every step, so its data are those of the unpaced run bit for bit —
with one more condition on each step: the plant does not publish step k before the wall time

    due_k = t1 + (k − 1) · dt / P           (t1: wall time step 1 is published, k ≥ 1)

(``P`` sim seconds per wall second; 1.0 is real time). The schedule starts at step 1, once
every node has answered step 0: the first answer is the graph's start-up handshake (nodes
finishing their imports, DDS endpoints matching; hundreds of ms), not part of its pace. When
the graph is ahead, the plant sleeps until ``due_k`` (a one-shot executor timer, no busy
wait); when it is behind, it publishes as soon as the step is computed. The lag of step k is

    lag_k = (wall time step k is published) − due_k               (lag_0 = lag_1 = 0)

which is ≥ 0 when the plant keeps the schedule (the report's ``min_lag_s`` shows it: a
negative lag is a step published early). The run reports the lag's maximum and 99th
percentile, the lag of the last step (how far the run ended behind the wall clock: ``lag × P``
sim seconds), and the sim time at which the lag first exceeded the warning threshold
(``warn_lag``, wall seconds; by default the larger of 10 exchange steps of wall time,
10 · dt / P, and 20 ms: the jitter a real-time ROS peer at ≥ 50 Hz can absorb), the moment
the graph could not keep up.

No ROS here: :class:`Pacer` is driven by the plant node (``arm_dynamics/plant_node.py``) with
``time.monotonic()`` readings; :func:`report_lines` is what ``nmloop run`` prints.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

#: The default warning threshold: the larger of this many exchange steps of wall time …
WARN_LAG_STEPS = 10
#: … and this many wall seconds.
WARN_LAG_FLOOR_S = 0.020


def check_pace(value: Any, name: str = "--pace") -> float:
    """``value`` as a pace (sim s per wall s): a positive finite number, else ``ValueError``
    naming ``name`` and the value."""
    try:
        pace = float(value)
    except (TypeError, ValueError):
        pace = math.nan
    if not (math.isfinite(pace) and pace > 0.0):
        raise ValueError(f"{name} {value!r} is not a positive finite number (sim seconds per "
                         "wall second: 1.0 is real time, 0.5 half of it)")
    return pace


def default_warn_lag(step_s: float, pace: float) -> float:
    """The default warning threshold, wall s: max(10 · dt / P, 20 ms)."""
    return max(WARN_LAG_STEPS * step_s / pace, WARN_LAG_FLOOR_S)


class Pacer:
    """The wall-clock schedule of a paced run and the lag of each published step.

    Args:
        pace: sim seconds per wall second (> 0).
        step_s: the exchange step dt, sim s.
        last_step: the index of the run's last step (steps 0..last_step are published).
        warn_lag: warning threshold, wall s; 0 for :func:`default_warn_lag`.
    """

    def __init__(self, pace: float, step_s: float, last_step: int, warn_lag: float = 0.0) -> None:
        self.pace = check_pace(pace, "pace")
        if not (math.isfinite(warn_lag) and warn_lag >= 0.0):
            raise ValueError(f"pace_warn_lag {warn_lag!r} must be a finite number >= 0 "
                             "(0: the default)")
        self.step_s = float(step_s)
        self.last_step = int(last_step)
        self.warn_lag = warn_lag if warn_lag > 0.0 else default_warn_lag(step_s, self.pace)
        self.t0: float | None = None
        #: lag of each step, wall s (NaN: not published yet)
        self.lags = np.full(self.last_step + 1, np.nan)
        #: the first step whose lag exceeded ``warn_lag`` (None: kept up so far)
        self.first_behind: int | None = None
        self._published = -1
        self._last_wall: float | None = None   # wall time the newest step was published

    def due(self, step: int) -> float:
        """Wall time (the clock of ``now``) before which step ``step`` is not published:
        t0 + k · dt / P, t0 = t1 − dt / P."""
        if self.t0 is None:
            raise RuntimeError("Pacer.due before step 1 was published")
        return self.t0 + step * self.step_s / self.pace

    def wait_s(self, step: int, now: float) -> float:
        """Wall seconds to sleep before publishing ``step`` at ``now`` (0: publish now)."""
        return 0.0 if self.t0 is None else max(0.0, self.due(step) - now)

    def published(self, step: int, now: float) -> bool:
        """Record that ``step`` was published at wall time ``now`` (step 1 sets ``t0``);
        True exactly once: when a step's lag first exceeds ``warn_lag``."""
        if not 0 <= step <= self.last_step:
            raise ValueError(f"step {step} is outside the run's 0..{self.last_step}")
        if step == 1 and self.t0 is None:
            self.t0 = now - self.step_s / self.pace   # due_1 = t1: the schedule starts here
        lag = 0.0 if step == 0 else now - self.due(step)
        self.lags[step] = lag
        if step >= self._published:
            self._published, self._last_wall = step, now
        if self.first_behind is None and lag > self.warn_lag:
            self.first_behind = step
            return True
        return False

    def report(self) -> dict[str, Any]:
        """The run's lag report (JSON-ready): what ``nmloop run`` prints and stores."""
        lags = self.lags[: self._published + 1]
        done = lags[~np.isnan(lags)]
        final = float(done[-1]) if done.size else 0.0
        # wall (measured) and sim time from step 1 (the schedule's start) to the newest step
        wall = self._last_wall - self.due(1) if self.t0 is not None else 0.0
        sim = (self._published - 1) * self.step_s if self._published >= 1 else 0.0
        behind = self.first_behind
        return {
            "pace": self.pace,
            "step_size_s": self.step_s,
            "steps": int(done.size),
            "warn_lag_s": self.warn_lag,
            "max_lag_s": float(done.max()) if done.size else 0.0,
            "min_lag_s": float(done.min()) if done.size else 0.0,
            "p99_lag_s": float(np.percentile(done, 99)) if done.size else 0.0,
            "mean_lag_s": float(done.mean()) if done.size else 0.0,
            "final_lag_s": final,
            "final_sim_behind_s": final * self.pace,
            "steps_over_warn_lag": int(np.count_nonzero(done > self.warn_lag)),
            "kept_up": behind is None,
            "behind_from_sim_s": None if behind is None else behind * self.step_s,
            "wall_s": wall,
            "sim_s": sim,
            "achieved_real_time_factor": sim / wall if wall > 0 else None,
        }


def warning_line(report: dict[str, Any]) -> str | None:
    """The warning of a run that could not keep its pace (None when it kept up)."""
    if report["kept_up"]:
        return None
    return (f"could not keep pace {report['pace']:g}: the lag exceeded "
            f"{report['warn_lag_s'] * 1e3:.0f} ms from sim time t = "
            f"{report['behind_from_sim_s']:.3f} s (max lag {report['max_lag_s']:.3f} s, "
            f"{report['steps_over_warn_lag']} of {report['steps']} steps over; the graph ran at "
            f"{report['achieved_real_time_factor']:.2f}x real time)")


def report_lines(report: dict[str, Any]) -> list[str]:
    """The lag report as ``nmloop run`` prints it: one summary line (+ the warning)."""
    line = (f"paced at {report['pace']:g}x real time: lag max {report['max_lag_s'] * 1e3:.1f} ms, "
            f"p99 {report['p99_lag_s'] * 1e3:.1f} ms, at the end {report['final_lag_s'] * 1e3:.1f} ms "
            f"({report['final_sim_behind_s'] * 1e3:.1f} ms of sim time behind) over "
            f"{report['steps']} steps")
    warning = warning_line(report)
    return [line] if warning is None else [line, f"warning: {warning}"]
