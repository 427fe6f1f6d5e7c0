"""The plant's progress as a topic: a listener for tools that supervise or measure a graph.

The plant publishes ``/plant/progress`` (``[arm_dynamics] × [step, last_step, wall_s]``,
stamped with the sim time) every ``progress_every`` sim seconds and at the last step;
:class:`PlantProgress` subscribes to it in the run's ROS domain from a background thread, so a
benchmark reads the plant's own step count and wall time, and a test or tool can wait for a
sim time, without reading any process's log.
"""
from __future__ import annotations

import time
from typing import Callable

from .scenarios import PLANT


class PlantProgress:
    """Listens to the plant's /plant/progress in the run's domain (a background rclpy node),
    so the benchmark reads the plant's own step count and wall time, not its log."""

    def __init__(self, domain_id: int | None) -> None:
        import threading

        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from std_msgs.msg import Float64MultiArray

        from neuromuscular_common import topics
        from neuromuscular_common.qos import lockstep_qos
        from neuromuscular_common.stamped_array import from_message

        #: (step, wall s since step 0, sim time s) of the newest progress message
        self.latest: tuple[int, float, float] | None = None
        self._context = Context()
        rclpy.init(context=self._context, domain_id=domain_id)
        self._node = rclpy.create_node("nmloop_bench", context=self._context)

        def on_progress(msg) -> None:
            array = from_message(msg, topics.PLANT_PROGRESS)
            row = array.row(PLANT)
            step, wall = int(row[0]), float(row[2])
            if self.latest is None or step >= self.latest[0]:
                self.latest = (step, wall, array.stamp_ns * 1e-9)

        self._node.create_subscription(Float64MultiArray, topics.PLANT_PROGRESS, on_progress,
                                       lockstep_qos())
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set():
            self._executor.spin_once(timeout_sec=0.05)

    def wait_until(self, sim_time_s: float, timeout_s: float,
                   alive: Callable[[], bool] = lambda: True) -> bool:
        """Wait until the plant reports sim time ≥ ``sim_time_s``; False on timeout or when
        ``alive()`` turns False (the run ended first)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and alive():
            if self.latest is not None and self.latest[2] >= sim_time_s:
                return True
            time.sleep(0.02)
        return False

    def close(self, settle_s: float = 2.0) -> tuple[int, float, float]:
        """Stop listening (after up to ``settle_s`` for a first message) → the latest
        (step, wall s, sim time s)."""
        import rclpy

        deadline = time.monotonic() + settle_s
        while self.latest is None and time.monotonic() < deadline:
            time.sleep(0.05)
        self._stop.set()
        self._thread.join()
        self._node.destroy_node()
        rclpy.shutdown(context=self._context)
        if self.latest is None:
            raise RuntimeError(f"no {PLANT} progress received")
        return self.latest
