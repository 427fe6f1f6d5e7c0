"""``bag_recorder``: record graph topics into a rosbag2 bag, bag time = sim time.

Parameters:
    output (str, required): bag directory to create (never overwritten).
    run_info (str): the run's record (JSON; nmloop gives it), kept in the bag's metadata.
    run_id (str): the run whose messages are recorded; a message of another run stops the
        recorder (exit 1; the bag so far is closed and readable). Empty: the run of the
        first message (``nmloop record`` attached to a graph).
    storage (str): ``mcap`` (default) or ``sqlite3``.
    topics (str[]): ``'topic|msgtype'`` entries; default: every topic of the graph.
    until_s (float, s): -1 records until interrupted; >= 0 stops (exit 0) once every topic
        has delivered a message stamped >= until_s. Per topic, messages after that first
        one are not written, so the bag does not depend on how topics interleave.
    progress_every (int, steps): publish progress every this many advances of the fully
        recorded sim time.
    flush_every_s (float, sim s, default 0.1): put the bag into its file (``BagWriter.flush``:
        MCAP writes the pending chunk as a complete Chunk record and flushes the file; sqlite3
        commits) at the first fully recorded step and then each time the fully recorded sim
        time has advanced this much; 0 flushes at every step. A recorder killed (SIGKILL,
        OOM, power cut after the OS wrote back) therefore loses at most the messages after the
        last flush: every topic stays complete up to at least (last fully recorded time -
        flush_every_s), and ``nmloop bag recover`` (``bag_recovery``) rebuilds a readable bag
        from the file. Measured in benchmarks/README.md ("sim time lost when the recorder is
        killed").

Subscriptions are serialized (``raw=True``, as ``ros2 bag record``) with ``lockstep_qos()``;
messages are written in arrival order, stamped with their sim time (JointState
``header.stamp``, Clock ``clock``, stamped Float64MultiArray ``data[0]``; read straight from
the CDR bytes). With ``publish_progress`` (default; ``nmloop record`` turns it off, as the
run's own recorder is the one the plant waits for) it publishes
``/nmloop/recorder_progress``, stamped convention with no entities
and no fields, the latest sim time up to which every recorded topic has been written.
SIGINT/SIGTERM end the recording between two writes and close the bag, so it is readable.
A write that fails (a full disk: ENOSPC; sqlite3 "database or disk is full") ends the node
with exit code 1 and an error naming the bag file and the OS error; the file is left as it
is, readable by ``nmloop bag recover`` up to the last flush.

Test-only hook: with ``NMLOOP_TEST_DISK_FULL_AFTER_BYTES=N`` in its environment the recorder
behaves as if the disk filled up once the storage file reaches N bytes (MCAP: the file's
writes raise ENOSPC past N bytes, the bytes before N being written; sqlite3: ``PRAGMA
max_page_count``). It exists so that tests exercise the full-disk path without a tmpfs.
"""
from __future__ import annotations

import errno
import functools
import importlib
import os
import signal
import sys
from typing import Any, Callable

import numpy as np
from rclpy.duration import Duration
from neuromuscular_common.graph_node import GraphNode
from std_msgs.msg import Float64MultiArray

from neuromuscular_common import topics as T
from neuromuscular_common.node_runtime import run
from neuromuscular_common.parameters import (Param, ParameterError, check_choice, check_finite,
                                             check_non_negative, check_positive_int,
                                             check_required, declare_all)
from neuromuscular_common.qos import lockstep_qos
from neuromuscular_common.stamped_array import seconds_to_ns, to_message

from .isolation import BAG_METADATA_KEY
from .bag_io import (STORAGES, BagError, BagWriteError, BagWriter, cdr_array_stamp_ns,
                     cdr_time_ns)

NODE_NAME = "bag_recorder"
STAMP_FIRST_TYPES = ("std_msgs/Header", "builtin_interfaces/Time")
ACK_TIMEOUT_S = 2.0  #: bounded wait for the final progress message to be delivered
DISK_FULL_ENV = "NMLOOP_TEST_DISK_FULL_AFTER_BYTES"  #: test-only hook, see the docstring


def message_class(msgtype: str) -> Any:
    """The rclpy message class of ``'pkg/msg/Name'``."""
    pkg, kind, name = (msgtype.split("/") + ["", ""])[:3]
    try:
        return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
    except (ImportError, AttributeError, ValueError):
        raise ParameterError(f"message type {msgtype!r} is not importable (expected "
                             "'pkg/msg/Name', e.g. 'sensor_msgs/msg/JointState')") from None


def stamp_reader(msgtype: str) -> Callable[[bytes], int]:
    """The function reading the sim-time stamp (ns) out of a CDR message of ``msgtype``."""
    if msgtype == T.ARRAY_TYPE:
        return cdr_array_stamp_ns
    fields = list(message_class(msgtype).get_fields_and_field_types().values())
    if fields and fields[0] in STAMP_FIRST_TYPES:
        return cdr_time_ns
    raise ParameterError(f"message type {msgtype} carries no sim-time stamp the recorder "
                         "knows (a leading header/Time field, or a stamped Float64MultiArray)")


def parse_topic_specs(name: str, specs: list[str]) -> dict[str, str]:
    """``['topic|msgtype', ...]`` -> {topic: msgtype}, validated."""
    out: dict[str, str] = {}
    for spec in specs:
        topic, sep, msgtype = spec.partition("|")
        if not sep or not topic.startswith("/") or msgtype.count("/") != 2:
            raise ParameterError(f"parameter '{name}': entry {spec!r} is not "
                                 "'/topic|pkg/msg/Type'")
        if topic in out:
            raise ParameterError(f"parameter '{name}': topic {topic} is listed twice")
        out[topic] = msgtype
    if not out:
        raise ParameterError(f"parameter '{name}' must list at least one topic")
    return out


RECORDER_PARAMETERS: dict[str, Param] = {
    "output": Param("", check_required, "bag directory to create (an existing path is refused)"),
    "storage": Param("mcap", check_choice(*STORAGES), "rosbag2 storage: mcap or sqlite3"),
    "topics": Param([f"{t}|{m}" for t, m in T.graph_topics().items()], parse_topic_specs,
                    "'/topic|pkg/msg/Type' entries to record"),
    "until_s": Param(-1.0, check_finite, "stop once every topic reached this sim time, s; "
                                         "-1: until SIGINT/SIGTERM"),
    "progress_every": Param(50, check_positive_int, "publish progress every N steps"),
    "flush_every_s": Param(0.1, check_non_negative, "flush the bag to its file every this "
                                                   "much fully recorded sim time, s (0: every step)"),
    "publish_progress": Param(True, None, "publish /nmloop/recorder_progress (false for a "
                                          "recorder attached to a run: nmloop record)"),
    "run_info": Param("", None, "the run's record (JSON, nmloop), written into the bag's "
                                "metadata as custom_data['nmloop.run']"),
}


class _DiskFullFile:
    """Test-only stand-in for a file on a disk with ``limit`` bytes: writes past it write
    what fits, then raise OSError(ENOSPC) like a full disk."""

    def __init__(self, raw: Any, limit: int) -> None:
        self._raw, self._limit = raw, limit

    def write(self, data: Any) -> int:
        room = self._limit - self._raw.tell()
        if len(data) > room:
            self._raw.write(bytes(data[:max(room, 0)]))
            self._raw.flush()
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(self._raw.name))
        return self._raw.write(data)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._raw, name)


def inject_disk_full(writer: BagWriter, limit: int) -> None:
    """The test-only hook of the module docstring (``NMLOOP_TEST_DISK_FULL_AFTER_BYTES``)."""
    storage = writer._writer.storage  # noqa: SLF001 - test hook into rosbags' storage writer
    if writer.storage == "mcap":
        storage.bio = _DiskFullFile(storage.bio, limit)
    else:
        page_size = storage.conn.execute("PRAGMA page_size").fetchone()[0]
        storage.conn.execute(f"PRAGMA max_page_count = {max(limit // page_size, 8)}")


class BagRecorder(GraphNode):
    """Records the listed topics; see the module docstring."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        p = declare_all(self, RECORDER_PARAMETERS)
        output, storage, self.msgtypes = p["output"], p["storage"], p["topics"]
        until_s, self.progress_every = p["until_s"], p["progress_every"]
        self._publishes_progress = p["publish_progress"]
        self._flush_every_ns = seconds_to_ns(p["flush_every_s"])
        self._flushed_ns: int | None = None
        self._until_ns = seconds_to_ns(until_s) if until_s >= 0 else None
        self._stamp_of = {t: stamp_reader(m) for t, m in self.msgtypes.items()}
        classes = {t: message_class(m) for t, m in self.msgtypes.items()}

        self.done = False
        self.error: str | None = None
        self._latest: dict[str, int | None] = {t: None for t in self.msgtypes}
        self._reached: set[str] = set()
        self._dropped = {t: 0 for t in self.msgtypes}
        self._completed_ns: int | None = None
        self._published_ns: int | None = None
        self._advances = 0
        self._closed = False

        try:
            self.writer = BagWriter(output, self.msgtypes, storage,
                                    {BAG_METADATA_KEY: p["run_info"]} if p["run_info"] else None)
        except BagError as exc:
            raise ParameterError(f"parameter 'output': {exc}") from None
        if os.environ.get(DISK_FULL_ENV):
            inject_disk_full(self.writer, int(os.environ[DISK_FULL_ENV]))
        try:
            self._progress = self.create_publisher(Float64MultiArray, T.RECORDER_PROGRESS,
                                                   lockstep_qos())
            self._subs = [self.create_subscription(cls, topic,
                                                   functools.partial(self._on_message, topic),
                                                   lockstep_qos(), raw=True)
                          for topic, cls in classes.items()]
            self._defer_sigint()
        except BaseException:  # the runtime only closes a constructed node: close it here
            self.writer.close()
            raise
        until = "until interrupted" if self._until_ns is None else f"until t >= {until_s} s"
        self.get_logger().info(f"recording {len(self.msgtypes)} topics to {output} "
                               f"({storage}) {until}")

    def _defer_sigint(self) -> None:
        """Handle SIGINT like SIGTERM: stop spinning between two callbacks, then close.

        rclpy's own SIGINT handler raises KeyboardInterrupt inside whichever callback is
        running (possibly half-way through a bag write) and shuts the context down.
        """
        term = signal.getsignal(signal.SIGTERM)

        def on_sigint(signum: int, frame: Any) -> None:
            if callable(term):
                term(signum, frame)  # node_runtime's handler: leave the spin, exit 130
            else:
                self.done = True

        try:
            signal.signal(signal.SIGINT, on_sigint)
        except ValueError:  # not the main thread (e.g. a test spinning it): leave as is
            pass

    def _on_message(self, topic: str, data: bytes) -> None:
        if self._closed or self.error:
            return
        try:
            stamp = self._stamp_of[topic](data)
        except ValueError as exc:
            self.error = f"{topic}: cannot read the sim-time stamp of a message: {exc}"
            return
        if topic in self._reached:  # after its until_s message: keep the bag deterministic
            self._dropped[topic] += 1
            return
        try:
            self.writer.write(topic, stamp, data)
        except BagWriteError as exc:
            self.error = f"writing the bag failed (disk full?): {exc}"
            return
        latest = self._latest[topic]
        self._latest[topic] = stamp if latest is None else max(latest, stamp)
        if self._until_ns is not None and stamp >= self._until_ns:
            self._reached.add(topic)
        self._update_progress()
        if self._until_ns is not None and len(self._reached) == len(self.msgtypes):
            self._publish_progress(final=True)
            self.done = True

    def _update_progress(self) -> None:
        stamps = self._latest.values()
        if any(s is None for s in stamps):
            return
        completed = min(stamps)  # type: ignore[type-var]
        if self._completed_ns is not None and completed <= self._completed_ns:
            return
        self._completed_ns = completed
        if self._flushed_ns is None or completed - self._flushed_ns >= self._flush_every_ns:
            try:
                self.writer.flush()
            except BagWriteError as exc:
                self.error = f"writing the bag failed (disk full?): {exc}"
                return
            self._flushed_ns = completed
        self._advances += 1
        if self._published_ns is None or self._advances >= self.progress_every:
            self._publish_progress()

    def _publish_progress(self, final: bool = False) -> None:
        if self._completed_ns is None or self._completed_ns == self._published_ns:
            return
        if not self._publishes_progress:   # nmloop record: the run's own recorder reports
            return
        self._progress.publish(to_message(self._completed_ns, [], [], np.zeros((0, 0))))
        self._published_ns = self._completed_ns
        self._advances = 0
        if final:  # the node is about to exit and destroy the publisher
            self._progress.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))

    def close(self) -> None:
        """Close the bag, print the message counts, publish the final progress."""
        if self._closed:
            return
        self._closed = True
        try:
            self.writer.close()
        except BagWriteError as exc:  # after the exit code was chosen: say it at least
            print(f"[{NODE_NAME}] error: closing the bag failed (disk full?): {exc}",
                  file=sys.stderr, flush=True)
        counts = ", ".join(f"{t}: {n}" for t, n in self.writer.counts.items())
        dropped = sum(self._dropped.values())
        extra = f" ({dropped} after until_s not written)" if dropped else ""
        state = ("; the file is left for `nmloop bag recover` (complete up to the last flush)"
                 if self.writer.failed else "")
        print(f"[{NODE_NAME}] wrote {sum(self.writer.counts.values())} messages to "
              f"{self.writer.path}{extra}: {counts}{state}", flush=True)
        complete = len(self._reached) == len(self.msgtypes)
        if self.context.ok() and complete:  # interrupted: nobody waits for the progress
            try:
                self._publish_progress(final=True)
            except Exception:  # noqa: BLE001 - the bag is safe; progress is best effort
                pass


def main(args: list[str] | None = None) -> int:
    return run(BagRecorder, NODE_NAME, args)


if __name__ == "__main__":
    sys.exit(main())
