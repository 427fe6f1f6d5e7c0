"""rosbag2 bags of the graph: writing and reading with ``rosbags`` (no rclpy import).

Bags are rosbag2 version 9 directories (``metadata.yaml`` + one ``.mcap`` or ``.db3`` file)
with the ROS 2 Jazzy message definitions, so they open with ``rosbags``, the ``mcap`` tools
and ``ros2 bag info/play``. Payloads are CDR, exactly the bytes of
``rclpy.serialization.serialize_message``. The bag time of every message is its sim time in
integer nanoseconds (JointState ``header.stamp``, Clock ``clock``, stamped array ``data[0]``).

Reading loads a whole bag into memory (:func:`open_bag`); the readers take a path or the
loaded :class:`BagContents` and return numpy series whose times are the message stamps in
seconds. Every failure is a :class:`BagError` naming the file (and the topic).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any, Callable, Mapping, Sequence, TypeVar, Union

import numpy as np

from neuromuscular_common.errors import BadInput
from neuromuscular_common.joint_state import JointSample, from_joint_state
from neuromuscular_common.qos import LOCKSTEP_DEPTH
# the sim-time stamps of CDR bytes (cdr_time_ns, cdr_array_stamp_ns), re-exported here
from neuromuscular_common.cdr_stamps import cdr_array_stamp_ns, cdr_time_ns  # noqa: F401
from neuromuscular_common.stamped_array import (STAMP_OFFSET, StampedArray, from_message,
                                                ns_to_seconds, seconds_to_ns)

STORAGES = ("mcap", "sqlite3")
BAG_VERSION = 9
T = TypeVar("T")


class BagError(BadInput):
    """A bag that cannot be written or read as asked; the message names the file/topic."""


class BagNotFoundError(BagError, FileNotFoundError):
    """The bag path does not exist."""


class BagWriteError(BagError):
    """Writing to the bag's file failed (e.g. a full disk); the message names the file."""


_TYPESTORE: Any = None


def typestore() -> Any:
    """The rosbags ROS 2 Jazzy typestore (created once, ~0.15 s)."""
    global _TYPESTORE
    if _TYPESTORE is None:
        from rosbags.typesys import Stores, get_typestore

        _TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
    return _TYPESTORE


def lockstep_offered_qos() -> list[Any]:
    """The offered QoS recorded for every topic: ``neuromuscular_common.qos.lockstep_qos()``
    (reliable, transient-local, keep-last LOCKSTEP_DEPTH), so ``ros2 bag play`` replays
    with the graph's QoS."""
    from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                    QosReliability, QosTime)

    return [Qos(QosHistory.KEEP_LAST, LOCKSTEP_DEPTH, QosReliability.RELIABLE,
                QosDurability.TRANSIENT_LOCAL, QosTime(0, 0), QosTime(0, 0),
                QosLiveliness.AUTOMATIC, QosTime(0, 0), False)]


# ----------------------------------------------------------------------------- writing

class BagWriter:
    """Write serialized (CDR) messages into a new rosbag2 bag.

    Args:
        path: the bag directory to create; it must not exist (never overwritten).
        topics: topic -> message type, e.g. ``{'/joint_states': 'sensor_msgs/msg/JointState'}``.
        storage: ``'mcap'`` (default) or ``'sqlite3'``.
        custom_data: key → text for the bag's metadata (``custom_data`` of metadata.yaml;
            nmloop's run record, ``nmloop.run``).

    The bag is complete only after :meth:`close` (MCAP writes its summary and sqlite3
    commits its transaction there; ``metadata.yaml`` is written last). Leaving the
    ``with`` block closes the bag normally even when an exception (e.g. KeyboardInterrupt)
    is propagating, so an interrupted recording is a readable partial bag — unlike
    ``rosbags.rosbag2.Writer``, whose context manager aborts (and loses everything) then.

    :meth:`flush` puts everything written so far into the file (MCAP: the pending chunk is
    written as a complete Chunk record and the file flushed to the OS; sqlite3: the
    transaction is committed), so a writer killed later loses only what came after the last
    flush; ``neuromuscular_bringup.bag_recovery`` rebuilds a readable bag from such a file.
    A write or flush that fails (e.g. ENOSPC, a full disk) raises :class:`BagWriteError`;
    the bag is then left as it is on disk (no summary, no metadata.yaml) for recovery.
    """

    def __init__(self, path: Union[str, Path], topics: Mapping[str, str],
                 storage: str = "mcap", custom_data: Mapping[str, str] | None = None) -> None:
        from rosbags.rosbag2 import StoragePlugin, Writer

        self.path = Path(path)
        if storage not in STORAGES:
            raise BagError(f"{self.path}: storage {storage!r} is not one of {list(STORAGES)}")
        if self.path.exists():
            raise BagError(f"{self.path} exists already; not overwriting a bag (choose a new "
                           "output path or remove the old one)")
        if not topics:
            raise BagError(f"{self.path}: a bag needs at least one topic")
        store = typestore()
        for topic, msgtype in topics.items():
            if not topic.startswith("/"):
                raise BagError(f"{self.path}: topic {topic!r} must be absolute ('/...')")
            if msgtype not in store.fielddefs:
                raise BagError(f"{self.path}: topic {topic}: unknown message type {msgtype!r} "
                               "(expected e.g. 'sensor_msgs/msg/JointState')")
        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        self.storage = storage
        self._writer = Writer(self.path, version=BAG_VERSION, storage_plugin=plugin)
        for key, value in (custom_data or {}).items():
            self._writer.set_custom_data(key, value)
        self._writer.open()
        self.storage_file = Path(self._writer.storage.path)  #: the .mcap / .db3 file
        qos = lockstep_offered_qos()
        self._connections = {
            topic: self._writer.add_connection(topic, msgtype, typestore=store,
                                               offered_qos_profiles=qos)
            for topic, msgtype in topics.items()}
        self.counts: dict[str, int] = {topic: 0 for topic in topics}
        self._open = True
        self.failed: str | None = None  #: the write error that stopped the bag, if any

    @property
    def closed(self) -> bool:
        return not self._open

    def write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """Append one message: ``stamp_ns`` = bag time (sim time, integer ns), ``data`` = CDR.

        Messages are stored in the order written; readers return each topic in time order.
        """
        if not self._open:
            raise BagError(f"{self.path}: bag is closed; cannot write {topic}")
        try:
            connection = self._connections[topic]
        except KeyError:
            raise BagError(f"{self.path}: topic {topic} is not in this bag "
                           f"(topics: {sorted(self._connections)})") from None
        self._guarded(f"cannot write a {topic} message",
                      lambda: self._writer.write(connection, int(stamp_ns), data))
        self.counts[topic] += 1

    def flush(self) -> None:
        """Put every message written so far into the file, readable by
        :mod:`neuromuscular_bringup.bag_recovery` if the writer dies later.

        MCAP: the pending chunk becomes a complete Chunk record (with its message indexes)
        and the file is flushed to the OS (not fsync'ed: a kill loses nothing flushed; a
        power cut may lose what the OS had not written back yet). sqlite3: commit.
        Uses rosbags' storage writers (``McapWriter.chunk/close_chunk/bio``,
        ``Sqlite3Writer.conn``; rosbags is pinned in requirements.lock).
        """
        if not self._open:
            return
        storage = self._writer.storage

        def flush() -> None:
            if self.storage == "mcap":
                if storage.chunk.bio.tell():
                    storage.close_chunk()
                storage.bio.flush()
            else:
                storage.conn.commit()

        self._guarded("cannot flush", flush)

    def _guarded(self, what: str, action: Callable[[], Any]) -> None:
        """Run a write/flush; turn a storage error into :class:`BagWriteError`."""
        import sqlite3

        try:
            action()
        except (OSError, sqlite3.Error) as exc:
            self.failed = f"{self.storage_file}: {what}: {type(exc).__name__}: {exc}"
            raise BagWriteError(self.failed) from exc

    def close(self) -> None:
        """Finish the bag (summary, index, metadata.yaml). Idempotent.

        After a failed write the file is closed as it is (``Writer.abort``: no summary, no
        metadata.yaml; sqlite3 rolls back to the last :meth:`flush`), ready for recovery.
        A close that fails raises :class:`BagWriteError` and leaves the file the same way.
        """
        if not self._open:
            return
        self._open = False
        if self.failed is None:
            try:
                self._writer.close()
                return
            except Exception as exc:  # noqa: BLE001 - OSError, sqlite3.Error, rosbags errors
                self.failed = f"{self.storage_file}: cannot close: {type(exc).__name__}: {exc}"
                self._abort()
                raise BagWriteError(self.failed) from exc
        self._abort()

    def _abort(self) -> None:
        try:
            self._writer.abort()
        except Exception:  # noqa: BLE001 - the file stays as it is; recovery reads it
            pass

    def __enter__(self) -> "BagWriter":
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


def serialize_stamped_array(stamp_ns: int, entities: Sequence[str], fields: Sequence[str],
                            values: np.ndarray) -> bytes:
    """CDR of a stamped ``Float64MultiArray`` (``neuromuscular_common.stamped_array``'s
    convention) made with rosbags, without rclpy: values (len(entities), len(fields))."""
    store = typestore()
    values = np.asarray(values, dtype=np.float64)
    n, m = len(entities), len(fields)
    if values.shape != (n, m):
        raise ValueError(f"values have shape {values.shape}, expected ({n}, {m})")
    for name in (*entities, *fields):
        if not name or "," in name:
            raise ValueError(f"name {name!r} must be non-empty and contain no comma")
    dim = store.types["std_msgs/msg/MultiArrayDimension"]
    layout = store.types["std_msgs/msg/MultiArrayLayout"](
        dim=[dim(label=",".join(entities), size=n, stride=n * m),
             dim(label=",".join(fields), size=m, stride=m)], data_offset=STAMP_OFFSET)
    data = np.concatenate(([ns_to_seconds(stamp_ns)], values.ravel()))
    msg = store.types["std_msgs/msg/Float64MultiArray"](layout=layout, data=data)
    return bytes(store.serialize_cdr(msg, "std_msgs/msg/Float64MultiArray"))


# ----------------------------------------------------------------------------- reading

@dataclass(frozen=True)
class BagContents:
    """A whole bag in memory.

    Attributes:
        path: the bag path as opened.
        msgtypes: topic -> message type.
        raw: topic -> list of (bag time ns, CDR bytes), in bag-time order.
    """

    path: Path
    msgtypes: Mapping[str, str]
    raw: Mapping[str, list[tuple[int, bytes]]]
    msgdefs: Mapping[str, str] = field(default_factory=dict)
    custom_data: Mapping[str, str] = field(default_factory=dict)  #: metadata.yaml custom_data

    def topics(self) -> dict[str, tuple[str, int]]:
        """topic -> (message type, message count)."""
        return {t: (self.msgtypes[t], len(self.raw[t])) for t in self.msgtypes}

    def require(self, topic: str) -> None:
        """Raise :class:`BagError` naming the topic and the topics present if it is absent."""
        if topic not in self.msgtypes:
            present = ", ".join(f"{t} ({m})" for t, m in sorted(self.msgtypes.items())) or "none"
            raise BagError(f"{self.path}: topic {topic} is not in the bag; topics present: "
                           f"{present}")

    def has_messages(self, topic: str) -> bool:
        """True if ``topic`` is in the bag and holds at least one message."""
        return bool(self.raw.get(topic))

    def require_messages(self, topic: str) -> None:
        """:meth:`require`, and raise :class:`BagError` if the topic holds no message."""
        self.require(topic)
        if not self.has_messages(topic):
            raise BagError(f"{self.path}: topic {topic} holds no message")

    def messages(self, topic: str) -> list[tuple[int, Any]]:
        """The messages of one topic, deserialized with rosbags: [(bag time ns, msg)]."""
        self.require(topic)
        msgtype = self.msgtypes[topic]
        store = typestore()
        if msgtype not in store.fielddefs:
            store = _typestore_with(msgtype, self.msgdefs.get(msgtype, ""), self.path)
        out = []
        for i, (stamp, data) in enumerate(self.raw[topic]):
            try:
                out.append((stamp, deserialize_cdr(store, data, msgtype)))
            except Exception as exc:  # noqa: BLE001 - any decoding failure is a bad bag
                raise BagError(f"{self.path}: topic {topic}: message {i} does not decode as "
                               f"{msgtype}: {type(exc).__name__}: {exc}") from exc
        return out


def deserialize_cdr(store: Any, data: bytes, msgtype: str) -> Any:
    """Deserialize a CDR payload with a rosbags typestore, tolerating trailing bytes.

    rclpy/Fast CDR payloads can end with up to 4 bytes of alignment slack per empty
    float64 sequence (e.g. a JointState with no velocity and effort has 8), which
    ``Typestore.deserialize_cdr`` rejects as a size mismatch (it allows 3); Fast CDR
    itself, ``ros2 bag play`` and rclpy ignore them, and so does this reader.
    """
    try:
        return store.deserialize_cdr(data, msgtype)
    except Exception as exc:  # noqa: BLE001 - retried leniently below only on size mismatch
        if "size mismatch" not in str(exc):
            raise
    msgdef = store.get_msgdef(msgtype)
    func = msgdef.deserialize_cdr_le if data[1] else msgdef.deserialize_cdr_be
    message, _ = func(memoryview(data)[4:], 0, msgdef.cls, store)
    return message


def _typestore_with(msgtype: str, msgdef: str, path: Path) -> Any:
    """A private typestore extended with a type defined only in the bag (ros2msg text)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    if not msgdef:
        raise BagError(f"{path}: message type {msgtype} is not a Jazzy type and the bag "
                       "carries no definition of it")
    store = get_typestore(Stores.ROS2_JAZZY)
    try:
        store.register(get_types_from_msg(msgdef, msgtype))
    except Exception as exc:  # noqa: BLE001
        raise BagError(f"{path}: cannot parse the bag's definition of {msgtype}: {exc}") from exc
    return store


BagSource = Union[str, Path, BagContents]


def open_bag(path: Union[str, Path]) -> BagContents:
    """Read a whole rosbag2 bag (directory, or a bare .mcap/.db3 file) into memory.

    Raises:
        BagNotFoundError: the path does not exist.
        BagError: not a bag, or a corrupt/truncated one (the message names the file).
    """
    from rosbags.rosbag2 import Reader

    path = Path(path)
    if not path.exists():
        raise BagNotFoundError(f"bag {path} does not exist")
    if path.is_dir() and not (path / "metadata.yaml").exists():
        raise BagError(f"{path} is not a rosbag2 bag: it has no metadata.yaml")
    try:
        with Reader(path) as reader:
            msgtypes = {c.topic: c.msgtype for c in reader.connections}
            msgdefs = {c.msgtype: c.msgdef.data for c in reader.connections if c.msgdef.data}
            raw: dict[str, list[tuple[int, bytes]]] = {t: [] for t in msgtypes}
            for connection, stamp, data in reader.messages():
                raw[connection.topic].append((int(stamp), bytes(data)))
            custom = _custom_data(path)
    except BagError:
        raise
    except Exception as exc:  # noqa: BLE001 - rosbags raises many types on corrupt files
        raise BagError(f"{path} is not a readable rosbag2 bag (corrupt or truncated?): "
                       f"{type(exc).__name__}: {exc}") from exc
    return BagContents(path, msgtypes, raw, msgdefs, custom)


def _custom_data(path: Path) -> dict[str, str]:
    """``custom_data`` of a bag directory's metadata.yaml (rosbag2 ≥ 6); {} for a bare file."""
    import yaml

    if not path.is_dir():
        return {}
    meta = yaml.safe_load((path / "metadata.yaml").read_text()) or {}
    info = meta.get("rosbag2_bagfile_information", {}) if isinstance(meta, dict) else {}
    custom = info.get("custom_data") if isinstance(info, dict) else None
    return {str(k): str(v) for k, v in custom.items()} if isinstance(custom, dict) else {}


def _contents(source: BagSource) -> BagContents:
    return source if isinstance(source, BagContents) else open_bag(source)


def topics(source: BagSource) -> dict[str, tuple[str, int]]:
    """topic -> (message type, message count) of a bag."""
    return _contents(source).topics()


def read_messages(source: BagSource, topic: str) -> list[tuple[int, Any]]:
    """Deserialized (rosbags) messages of any topic: [(bag time ns, message)], time order."""
    return _contents(source).messages(topic)


@dataclass(frozen=True)
class JointSeries:
    """A JointState topic as arrays (T samples, n joints).

    Attributes:
        times_s: (T,) message stamps, sim time in seconds.
        names: joint names, length n (the same in every message).
        position: (T, n) rad; velocity: (T, n) rad/s; effort: (T, n) N m
            (an empty array in a message reads as zeros).
        stamps_ns: (T,) int64 message stamps in nanoseconds (exact).
    """

    times_s: np.ndarray
    names: tuple[str, ...]
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray
    stamps_ns: np.ndarray


@dataclass(frozen=True)
class ArraySeries:
    """A stamped Float64MultiArray topic as arrays (T samples, n entities, m fields).

    Attributes:
        times_s: (T,) stamps (``data[0]``), sim time in seconds.
        entities: n entity names; fields: m field names (the same in every message).
        values: (T, n, m) float64.
        stamps_ns: (T,) int64 stamps in nanoseconds.
    """

    times_s: np.ndarray
    entities: tuple[str, ...]
    fields: tuple[str, ...]
    values: np.ndarray
    stamps_ns: np.ndarray


def _check_type(bag: BagContents, topic: str, expected: str) -> None:
    bag.require(topic)
    if bag.msgtypes[topic] != expected:
        raise BagError(f"{bag.path}: topic {topic} is {bag.msgtypes[topic]}, not {expected}")


def _decode_uniform(bag: BagContents, topic: str, decode: Callable[[Any, str], T],
                    labels: Callable[[T], Any], describe: Callable[[T], str]) -> list[T]:
    """Decode every message of ``topic`` with ``decode(msg, topic)``; all must carry the
    labels of message 0. Raises :class:`BagError` naming the file, topic and message index."""
    items: list[T] = []
    for i, (_, msg) in enumerate(bag.messages(topic)):
        try:
            item = decode(msg, topic)
        except ValueError as exc:
            raise BagError(f"{bag.path}: message {i}: {exc}") from None
        if items and labels(item) != labels(items[0]):
            raise BagError(f"{bag.path}: topic {topic}: message {i} {describe(item)}, "
                           f"message 0 {describe(items[0])}")
        items.append(item)
    return items


def read_joint_states(source: BagSource, topic: str) -> JointSeries:
    """Read a ``sensor_msgs/msg/JointState`` topic into a :class:`JointSeries`.

    Raises:
        BagError: topic missing or not JointState, or joint names/array lengths that
            change between messages (naming the file, topic and message index).
    """
    bag = _contents(source)
    _check_type(bag, topic, "sensor_msgs/msg/JointState")
    return joint_series(_decode_uniform(bag, topic, from_joint_state, lambda s: s.names,
                                        lambda s: f"has joint names {list(s.names)}"))


def joint_series(samples: list[JointSample]) -> JointSeries:
    """Stack joint samples of one topic (same names) into a :class:`JointSeries`."""
    names = samples[0].names if samples else ()
    n = len(names)
    stamps = np.array([s.stamp_ns for s in samples], dtype=np.int64)

    def stack(attr: str) -> np.ndarray:
        return np.array([getattr(s, attr) for s in samples], dtype=np.float64).reshape(
            len(samples), n)

    return JointSeries(stamps * 1e-9, names, stack("position"), stack("velocity"),
                       stack("effort"), stamps)


def read_arrays(source: BagSource, topic: str) -> ArraySeries:
    """Read a stamped ``std_msgs/msg/Float64MultiArray`` topic into an :class:`ArraySeries`.

    Raises:
        BagError: topic missing or of another type, a message not following the stamped
            layout, or labels that change between messages (naming file, topic, index).
    """
    bag = _contents(source)
    _check_type(bag, topic, "std_msgs/msg/Float64MultiArray")
    return array_series(_decode_uniform(bag, topic, from_message, lambda a: (a.entities, a.fields),
                                        lambda a: f"is labelled {list(a.entities)} x {list(a.fields)}"))


def array_series(arrays: list[StampedArray]) -> ArraySeries:
    """Stack stamped arrays of one topic (same labels) into an :class:`ArraySeries`."""
    entities = arrays[0].entities if arrays else ()
    fields = arrays[0].fields if arrays else ()
    stamps = np.array([a.stamp_ns for a in arrays], dtype=np.int64)
    values = np.array([a.values for a in arrays], dtype=np.float64).reshape(
        len(arrays), len(entities), len(fields))
    return ArraySeries(stamps * 1e-9, entities, fields, values, stamps)


