"""The plant's and the recorder's progress as topics: listeners for tools that supervise or
measure a graph.

The plant publishes ``/plant/progress`` (``[arm_dynamics] × [step, last_step, wall_s]``,
stamped with the sim time) every ``progress_every`` sim seconds and at the last step;
:class:`PlantProgress` subscribes to it in the run's ROS domain from a background thread, so a
benchmark reads the plant's own step count and wall time, and a test or tool can wait for a
sim time, without reading any process's log. :class:`RecorderProgress` does the same for the
recorder's ``/nmloop/recorder_progress`` (the sim time up to which every topic is written).
"""
from __future__ import annotations

import time
from typing import Callable

from .scenarios import PLANT


class PlantProgress:
    """Listens to the plant's /plant/progress in the run's domain (a background rclpy node),
    so the benchmark reads the plant's own step count and wall time, not its log."""

    def __init__(self, domain_id: int | None, topic: str | None = None) -> None:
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
        self._node = rclpy.create_node(f"nmloop_{type(self).__name__.lower()}",
                                       context=self._context)

        topic = topic or topics.PLANT_PROGRESS

        def on_progress(msg) -> None:
            array = from_message(msg, topic)
            step, wall = self._parse(array)
            if self.latest is None or step >= self.latest[0]:
                self.latest = (step, wall, array.stamp_ns * 1e-9)

        self._node.create_subscription(Float64MultiArray, topic, on_progress, lockstep_qos())
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    @staticmethod
    def _parse(array) -> tuple[int, float]:
        row = array.row(PLANT)
        return int(row[0]), float(row[2])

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


class RecorderProgress(PlantProgress):
    """Listens to the recorder's /nmloop/recorder_progress: ``latest`` is (stamp ns, wall s
    of receipt, sim time s) of the newest message, ``wait_until`` waits until every recorded
    topic is written up to a sim time. (The recorder publishes it every ``progress_every``
    advances, 50 steps under ``nmloop run``.)"""

    def __init__(self, domain_id: int | None) -> None:
        from neuromuscular_common import topics

        super().__init__(domain_id, topics.RECORDER_PROGRESS)

    @staticmethod
    def _parse(array) -> tuple[int, float]:
        return array.stamp_ns, time.monotonic()

    def close(self, settle_s: float = 0.0) -> tuple[int, float, float]:
        """Stop listening → the latest (stamp ns, wall s, sim time s); RuntimeError if none."""
        try:
            return super().close(settle_s)
        except RuntimeError:
            raise RuntimeError("no bag_recorder progress received") from None
