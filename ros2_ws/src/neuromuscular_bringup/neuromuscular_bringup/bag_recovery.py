"""Recover a readable rosbag2 bag from what a dead writer left (``nmloop bag recover``).

A recorder killed by SIGKILL, the OOM killer, a full disk or a power cut leaves a bag without
``metadata.yaml`` and, for MCAP, without the summary and footer; for sqlite3, with the last
transaction uncommitted (a hot ``-journal``) or with a truncated ``.db3``. This module reads
such a file as far as it is intact and writes the messages into a **new** bag:

- **MCAP** (:func:`scan_mcap`): the file is read record by record from the leading magic
  (opcode u8 + length u64 + body; Schema, Channel, Message, Chunk — uncompressed, lz4 or
  zstd, CRC checked when set — and the summary records, which are skipped). Every complete
  Message record whose channel is known is kept; a Chunk cut short is opened as far as its
  bytes go (an uncompressed or streamed-decompressible prefix) and its complete messages are
  kept. The first record that is cut short, has an impossible length or an unknown opcode
  ends the scan: from there on the bytes are the *damaged tail*, dropped and counted.
- **sqlite3** (:func:`scan_sqlite3`): the ``.db3`` and its ``-journal``/``-wal``/``-shm``
  companions are **copied** into a temporary directory and the copy is opened, so sqlite
  rolls an interrupted transaction back (or replays the WAL) on the copy, never on the
  original. Rows are read in ``id`` order until the first unreadable page; the rows after it
  are the damaged tail (counted from ``max(id)`` when sqlite can still tell it).

The original files are never modified or moved. The recovered bag goes to ``BAG.recovered``
next to the damaged one (or ``out``), with the same storage, every recovered topic (also the
empty ones), the messages in their original order and a regenerated ``metadata.yaml``
(:func:`recover`). It is read back with :func:`neuromuscular_bringup.bag_io.open_bag` before
it is reported. Everything is held in memory, like ``open_bag``.

Expected failures (not a bag, nothing recoverable, the output exists) raise
:class:`RecoveryError`, a :class:`~neuromuscular_bringup.bag_io.BagError` naming the file.
"""
from __future__ import annotations

import shutil
import sqlite3
import struct
import tempfile
from binascii import crc32
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Union

from .bag_io import STORAGES, BagError, BagWriter, open_bag

MCAP_MAGIC = b"\x89MCAP0\r\n"
SQLITE_MAGIC = b"SQLite format 3\x00"
RECOVERED_SUFFIX = ".recovered"
#: the opcodes of MCAP v0 (0x01 Header … 0x0F DataEnd); 0x80-0xFF are user records
KNOWN_OPCODES = set(range(0x01, 0x10))
OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 0x02, 0x03, 0x04, 0x05, 0x06
SQLITE_COMPANIONS = ("-journal", "-wal", "-shm")


class RecoveryError(BagError):
    """Nothing to recover (not a bag, no message left) or the output cannot be written."""


@dataclass
class Scan:
    """What a scan of one storage file found.

    Attributes:
        source: the file scanned.
        storage: ``'mcap'`` or ``'sqlite3'``.
        msgtypes: topic -> message type, for every channel/topic found.
        messages: the complete messages, [(topic, bag time ns, CDR bytes)] in file order.
        intact: the file ended as a finished writer leaves it (MCAP footer; sqlite3: no
            unreadable page and no pending journal).
        dropped_bytes: bytes of the damaged tail (MCAP: from the first damaged record to
            the end of the file, a cut chunk's salvaged messages included; sqlite3: the
            pages the header promises beyond the end of the file, or a partial page).
        dropped_records: damaged records that could be counted (MCAP: the cut record, and in
            a cut chunk the record cut inside it; chunks that fail to decompress or their
            CRC; messages of unknown channels. sqlite3: the unreadable rows when sqlite can
            still tell the last row id, rows of unknown topics).
        notes: what was damaged and where, one short sentence each.
    """

    source: Path
    storage: str
    msgtypes: dict[str, str] = field(default_factory=dict)
    messages: list[tuple[str, int, bytes]] = field(default_factory=list)
    intact: bool = False
    dropped_bytes: int = 0
    dropped_records: int = 0
    notes: list[str] = field(default_factory=list)

    def counts(self) -> dict[str, int]:
        """topic -> complete messages found (0 for a topic without any)."""
        out = {t: 0 for t in self.msgtypes}
        for topic, _, _ in self.messages:
            out[topic] += 1
        return out


@dataclass(frozen=True)
class Recovery:
    """The result of :func:`recover`.

    Attributes:
        source: the damaged bag as given; output: the recovered bag directory.
        counts: topic -> messages kept.
        dropped_bytes, dropped_records, notes, intact: summed over the scanned files
            (see :class:`Scan`).
        start_s, end_s: first and last message stamp of the recovered bag, sim time s.
        complete_until_s: the latest sim time up to which *every* topic that holds messages
            has them (min over topics of the last stamp): what the bag covers for sure.
    """

    source: Path
    output: Path
    storage: str
    counts: dict[str, int]
    dropped_bytes: int
    dropped_records: int
    notes: tuple[str, ...]
    intact: bool
    start_s: Optional[float]
    end_s: Optional[float]
    complete_until_s: Optional[float]

    def lines(self) -> list[str]:
        """A human summary: per-topic counts, what was dropped, the sim time covered."""
        out = [f"recovered {sum(self.counts.values())} messages from {self.source} into "
               f"{self.output} ({self.storage})"]
        width = max((len(t) for t in self.counts), default=0)
        out += [f"  {t:<{width}}  {n}" for t, n in sorted(self.counts.items())]
        out.append(f"dropped: {self.dropped_bytes} bytes, {self.dropped_records} damaged "
                   f"record(s)" + (" (the file was intact)" if self.intact else ""))
        out += [f"  {note}" for note in self.notes]
        if self.start_s is not None:
            out.append(f"sim time covered: {self.start_s:.3f}-{self.end_s:.3f} s, every topic "
                       f"up to {self.complete_until_s:.3f} s")
        return out


# ------------------------------------------------------------------------------ MCAP

class _Cut(Exception):
    """A record body ends before one of its fields does."""


class _Body:
    """Little-endian field reader over one record body; raises :class:`_Cut` past its end."""

    def __init__(self, data: bytes) -> None:
        self.data, self.pos = data, 0

    def take(self, n: int) -> bytes:
        if n < 0 or self.pos + n > len(self.data):
            raise _Cut()
        out = self.data[self.pos:self.pos + n]
        self.pos += n
        return out

    def u16(self) -> int:
        return struct.unpack("<H", self.take(2))[0]

    def u32(self) -> int:
        return struct.unpack("<I", self.take(4))[0]

    def u64(self) -> int:
        return struct.unpack("<Q", self.take(8))[0]

    def string(self) -> str:
        return self.take(self.u32()).decode("utf-8", errors="replace")

    def rest(self) -> bytes:
        return self.take(len(self.data) - self.pos)


def _decompress_prefix(data: bytes, compression: str, size: int, complete: bool) -> bytes:
    """Decompress a chunk's records; of a cut one, as much as the stream gives."""
    if compression == "":
        return data
    if compression == "zstd":
        try:
            from compression import zstd  # type: ignore[import-not-found]  # Python >= 3.14
        except ImportError:
            from backports import zstd  # type: ignore[import-not-found,no-redef]
        return zstd.ZstdDecompressor().decompress(data, max_length=size)
    if compression == "lz4":
        import lz4.frame  # type: ignore[import-untyped]

        if complete:
            return lz4.frame.decompress(data)
        return lz4.frame.LZ4FrameDecompressor().decompress(data, max_length=size)
    raise ValueError(f"unknown chunk compression {compression!r}")


class _McapScanner:
    def __init__(self, path: Path, data: bytes) -> None:
        self.scan = Scan(path, "mcap")
        self.data = data
        self.schemas: dict[int, str] = {}
        self.channels: dict[int, str] = {}
        self.orphans = 0  # messages of channels never defined

    def record(self, op: int, body: bytes, where: str) -> None:
        """Apply one complete top-level or in-chunk record (Schema, Channel, Message)."""
        b = _Body(body)
        if op == OP_SCHEMA:
            sid, name = b.u16(), b.string()
            self.schemas[sid] = name
        elif op == OP_CHANNEL:
            cid, sid, topic = b.u16(), b.u16(), b.string()
            msgtype = self.schemas.get(sid)
            if msgtype is None:
                raise _Cut()  # a channel of an unknown schema: as damaged as a cut record
            self.channels[cid] = topic
            self.scan.msgtypes.setdefault(topic, msgtype)
        elif op == OP_MESSAGE:
            cid, _seq, log_time, _pub = b.u16(), b.u32(), b.u64(), b.u64()
            payload = b.rest()
            topic = self.channels.get(cid)
            if topic is None:
                self.orphans += 1
                return
            self.scan.messages.append((topic, log_time, payload))

    def records(self, data: bytes, where: str) -> int:
        """Apply the records of an (uncompressed) chunk; return how many were cut/damaged."""
        pos = 0
        while pos < len(data):
            if pos + 9 > len(data):
                self.scan.notes.append(f"{where}: a record cut in its header at byte {pos}")
                return 1
            op, length = data[pos], struct.unpack_from("<Q", data, pos + 1)[0]
            end = pos + 9 + length
            if op not in KNOWN_OPCODES and op < 0x80 or end > len(data):
                self.scan.notes.append(f"{where}: record {op:#04x} at byte {pos} is cut "
                                       f"({len(data) - pos - 9} of {length} bytes)")
                return 1
            try:
                self.record(op, data[pos + 9:end], where)
            except _Cut:
                self.scan.notes.append(f"{where}: record {op:#04x} at byte {pos} is malformed")
                return 1
            pos = end
        return 0

    def chunk(self, body: bytes, offset: int, complete: bool) -> bool:
        """Apply one Chunk record (cut short unless ``complete``); False if nothing in it
        could be read."""
        b = _Body(body)
        try:
            _start, _end, size, crc = b.u64(), b.u64(), b.u64(), b.u32()
            compression = b.string()
            length = b.u64()
        except _Cut:
            return False
        records = b.data[b.pos:b.pos + length]
        whole = complete and len(records) == length
        where = f"chunk at offset {offset}"
        try:
            data = _decompress_prefix(records, compression, size, whole)
        except Exception as exc:  # noqa: BLE001 - zstd/lz4 raise their own types
            self.scan.notes.append(f"{where}: cannot decompress ({compression}): {exc}")
            return False
        if whole and crc and crc32(data) != crc:
            self.scan.notes.append(f"{where}: CRC mismatch; its records are not used")
            return False
        if not whole:
            self.scan.notes.append(f"{where} is cut ({len(body)} bytes of the record); "
                                   f"{len(data)} of {size} record bytes readable")
        self.scan.dropped_records += self.records(data, where)
        return True

    def run(self) -> Scan:
        data, scan = self.data, self.scan
        if not data.startswith(MCAP_MAGIC):
            raise RecoveryError(f"{scan.source} is not an MCAP file (no MCAP magic at its "
                                "start)")
        pos = len(MCAP_MAGIC)
        while pos < len(data):
            if pos + 9 > len(data):
                scan.notes.append(f"a record header cut at offset {pos}")
                scan.dropped_records += 1
                break
            op, length = data[pos], struct.unpack_from("<Q", data, pos + 1)[0]
            end = pos + 9 + length
            if op not in KNOWN_OPCODES and op < 0x80:
                scan.notes.append(f"no MCAP record at offset {pos} (opcode {op:#04x}): junk")
                break
            if end > len(data):
                scan.notes.append(f"record {op:#04x} at offset {pos} is cut: "
                                  f"{len(data) - pos - 9} of {length} bytes")
                scan.dropped_records += 1
                if op == OP_CHUNK:
                    self.chunk(data[pos + 9:], pos, complete=False)
                break
            body = data[pos + 9:end]
            if op == OP_CHUNK:
                if not self.chunk(body, pos, complete=True):
                    scan.dropped_records += 1
            elif op == OP_FOOTER:
                pos = end
                if data[pos:pos + len(MCAP_MAGIC)] == MCAP_MAGIC:
                    pos += len(MCAP_MAGIC)
                    scan.intact = pos == len(data)
                if not scan.intact:
                    scan.notes.append(f"{len(data) - pos} bytes after the footer")
                break
            elif op in (OP_SCHEMA, OP_CHANNEL, OP_MESSAGE):
                try:
                    self.record(op, body, f"offset {pos}")
                except _Cut:
                    scan.notes.append(f"record {op:#04x} at offset {pos} is malformed")
                    scan.dropped_records += 1
            pos = end
        scan.dropped_bytes = max(0, len(data) - pos)
        if not scan.intact and not any("footer" in n for n in scan.notes):
            scan.notes.append("no footer: the writer did not finish the file")
        if self.orphans:
            scan.dropped_records += self.orphans
            scan.notes.append(f"{self.orphans} message(s) of channels never defined")
        return scan


def scan_mcap(path: Union[str, Path]) -> Scan:
    """Read every complete message of an MCAP file, however it ends (see module docstring).

    Raises:
        RecoveryError: the file cannot be read or is not MCAP.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise RecoveryError(f"cannot read {path}: {exc.strerror or exc}") from None
    return _McapScanner(path, data).run()


# ------------------------------------------------------------------------------ sqlite3

def scan_sqlite3(path: Union[str, Path]) -> Scan:
    """Read every readable message row of a rosbag2 ``.db3`` (on a copy; see the module
    docstring).

    Raises:
        RecoveryError: not an SQLite file, or its schema/topics table is unreadable.
    """
    path = Path(path)
    try:
        with open(path, "rb") as f:
            head = f.read(len(SQLITE_MAGIC))
    except OSError as exc:
        raise RecoveryError(f"cannot read {path}: {exc.strerror or exc}") from None
    if head != SQLITE_MAGIC:
        raise RecoveryError(f"{path} is not an SQLite database (no 'SQLite format 3' header)")
    scan = Scan(path, "sqlite3")
    with tempfile.TemporaryDirectory(prefix="nmloop-recover-") as tmp:
        copy = Path(tmp) / path.name
        shutil.copyfile(path, copy)
        _fit_header_to_file(copy, scan)
        pending = [s for s in SQLITE_COMPANIONS if Path(f"{path}{s}").exists()]
        for suffix in pending:
            shutil.copyfile(f"{path}{suffix}", f"{copy}{suffix}")
        if "-journal" in pending or "-wal" in pending:
            scan.notes.append("an interrupted transaction (" + ", ".join(
                f"{path.name}{s}" for s in pending) + "): rolled back/replayed on a copy")
        conn = sqlite3.connect(f"file:{copy}?mode=rw", uri=True)
        try:
            _read_rows(conn, scan)
        finally:
            conn.close()
    scan.intact = not scan.notes
    return scan


def _read_rows(conn: sqlite3.Connection, scan: Scan) -> None:
    try:
        topics = {tid: (name, msgtype) for tid, name, msgtype
                  in conn.execute("SELECT id, name, type FROM topics ORDER BY id")}
    except sqlite3.DatabaseError as exc:
        raise RecoveryError(f"{scan.source}: the topics table is unreadable ({exc}): not a "
                            "rosbag2 bag, or damaged beyond recovery") from None
    for name, msgtype in topics.values():
        scan.msgtypes.setdefault(name, msgtype)
    kept, orphans, last_id = 0, 0, None
    try:
        cursor = conn.execute("SELECT id, topic_id, timestamp, data FROM messages ORDER BY id")
        for row_id, topic_id, stamp, data in cursor:
            last_id = row_id
            topic = topics.get(topic_id)
            if topic is None or data is None:
                orphans += 1
                continue
            scan.messages.append((topic[0], int(stamp), bytes(data)))
            kept += 1
    except sqlite3.DatabaseError as exc:
        after = f"after row id {last_id}" if last_id is not None else "at the first row"
        scan.notes.append(f"messages unreadable {after}: {exc}")
        lost = _max_row_id(conn)
        if lost is not None and last_id is not None and lost > last_id:
            scan.dropped_records += lost - last_id
            scan.notes[-1] += f" (up to row id {lost}: {lost - last_id} rows)"
    if orphans:
        scan.dropped_records += orphans
        scan.notes.append(f"{orphans} row(s) of unknown topics or without data")


def _fit_header_to_file(copy: Path, scan: Scan) -> None:
    """A db3 cut short promises (header bytes 28-31) more pages than it has, and sqlite
    then refuses even its intact pages; on the copy: drop a partial last page and make the
    header promise what is there, so only the B-tree branches into the lost pages fail."""
    with open(copy, "r+b") as f:
        header = f.read(100)
        if len(header) < 100:
            raise RecoveryError(f"{scan.source}: {len(header)} bytes, shorter than an SQLite "
                                "header: nothing recoverable")
        (page_size,) = struct.unpack(">H", header[16:18])
        page_size = 65536 if page_size == 1 else page_size
        (promised,) = struct.unpack(">I", header[28:32])
        size = copy.stat().st_size
        pages = size // page_size
        if pages >= promised and size % page_size == 0:
            return
        if pages < promised:
            scan.notes.append(f"the file is cut at byte {size}; its header promises {promised} "
                              f"pages of {page_size} bytes ({promised * page_size} bytes)")
            scan.dropped_bytes += promised * page_size - pages * page_size
        else:
            scan.notes.append(f"{size % page_size} bytes of a partial last page")
            scan.dropped_bytes += size % page_size
        f.truncate(pages * page_size)
        if pages < promised:
            f.seek(28)
            f.write(struct.pack(">I", pages))


def _max_row_id(conn: sqlite3.Connection) -> Optional[int]:
    try:
        row = conn.execute("SELECT max(id) FROM messages").fetchone()
    except sqlite3.DatabaseError:
        return None
    return row[0] if row else None


# ------------------------------------------------------------------------------ bags

def storage_files(bag: Path) -> list[tuple[Path, str]]:
    """The storage files of a bag directory (or a bare .mcap/.db3 file) with their storage,
    told apart by their magic bytes, in name order.

    Raises:
        RecoveryError: the path is missing or holds no MCAP/SQLite file.
    """
    if not bag.exists():
        raise RecoveryError(f"bag {bag} does not exist")
    candidates = sorted(p for p in bag.iterdir() if p.is_file()) if bag.is_dir() else [bag]
    found = []
    for path in candidates:
        if path.name.endswith(SQLITE_COMPANIONS):
            continue
        try:
            with open(path, "rb") as f:
                head = f.read(len(SQLITE_MAGIC))
        except OSError as exc:
            raise RecoveryError(f"cannot read {path}: {exc.strerror or exc}") from None
        if head.startswith(MCAP_MAGIC):
            found.append((path, "mcap"))
        elif head == SQLITE_MAGIC:
            found.append((path, "sqlite3"))
    if not found:
        what = "holds no .mcap or .db3 file" if bag.is_dir() else "is not an MCAP or SQLite file"
        raise RecoveryError(f"{bag} {what}: nothing to recover")
    if len({storage for _, storage in found}) > 1:
        raise RecoveryError(f"{bag} mixes MCAP and sqlite3 files: {[p.name for p, _ in found]}")
    return found


def scan_bag(bag: Union[str, Path]) -> list[Scan]:
    """Scan every storage file of a bag (see :func:`storage_files`)."""
    scanners = {"mcap": scan_mcap, "sqlite3": scan_sqlite3}
    return [scanners[storage](path) for path, storage in storage_files(Path(bag))]


def default_output(bag: Union[str, Path]) -> Path:
    """Where :func:`recover` writes by default: ``BAG.recovered`` beside the bag (for a bare
    file ``x.mcap``: ``x.recovered``)."""
    bag = Path(bag)
    stem = bag.stem if bag.is_file() else bag.name
    return bag.with_name(stem + RECOVERED_SUFFIX)


def recover(bag: Union[str, Path], out: Union[str, Path, None] = None) -> Recovery:
    """Write the complete messages of a damaged bag into a new bag; return what was kept.

    Args:
        bag: the bag directory (or a bare .mcap/.db3 file) a writer left.
        out: the new bag directory (default :func:`default_output`); it must not exist.

    Raises:
        RecoveryError: nothing to recover, the output exists, or it cannot be written
            (the message names the file and what to do).
    """
    bag = Path(bag)
    out = Path(out) if out is not None else default_output(bag)
    if out.exists():
        raise RecoveryError(f"{out} exists already; not overwriting (remove it or give --out)")
    if out.resolve() == bag.resolve():
        raise RecoveryError(f"{out}: the recovered bag cannot replace the damaged one")
    scans = scan_bag(bag)
    storage = scans[0].storage
    msgtypes: dict[str, str] = {}
    for scan in scans:
        for topic, msgtype in scan.msgtypes.items():
            if msgtypes.setdefault(topic, msgtype) != msgtype:
                raise RecoveryError(f"{scan.source}: topic {topic} is {msgtype} here and "
                                    f"{msgtypes[topic]} in another file of {bag}")
    if not any(scan.messages for scan in scans):
        why = "; ".join(n for s in scans for n in s.notes) or "the file holds no message"
        raise RecoveryError(f"{bag}: nothing recoverable: no complete message ({why})")
    assert storage in STORAGES
    try:
        with BagWriter(out, msgtypes, storage) as writer:
            for scan in scans:
                for topic, stamp, data in scan.messages:
                    writer.write(topic, stamp, data)
    except BagError as exc:
        raise RecoveryError(f"cannot write the recovered bag: {exc}") from None
    except OSError as exc:
        raise RecoveryError(f"cannot write the recovered bag {out}: {exc.strerror or exc}") \
            from None
    contents = open_bag(out)  # the proof that it is readable
    counts = {t: n for t, (_, n) in contents.topics().items()}
    stamps = [s for messages in contents.raw.values() for s, _ in messages]
    lasts = [max(s for s, _ in m) for m in contents.raw.values() if m]
    return Recovery(
        source=bag, output=out, storage=storage, counts=counts,
        dropped_bytes=sum(s.dropped_bytes for s in scans),
        dropped_records=sum(s.dropped_records for s in scans),
        notes=tuple(f"{s.source.name}: {n}" for s in scans for n in s.notes),
        intact=all(s.intact for s in scans),
        start_s=min(stamps) * 1e-9, end_s=max(stamps) * 1e-9,
        complete_until_s=min(lasts) * 1e-9)
