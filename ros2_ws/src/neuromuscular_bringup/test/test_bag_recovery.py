"""bag_recovery: readable bags from what a dead writer left (cut MCAP, junk, sqlite3 journals
and truncated db3), the original files never modified, and `nmloop bag recover`'s errors."""
from __future__ import annotations

import functools
import hashlib
import os
import shutil
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from neuromuscular_bringup import bag_recovery as R
from neuromuscular_bringup.bag_io import BagWriteError, BagWriter, open_bag, read_joint_states
from neuromuscular_common.joint_state import to_joint_state

JS = "sensor_msgs/msg/JointState"
TOPICS = {"/joint_states": JS, "/reference/joint_states": JS}
STEP_NS = 1_000_000
FLUSH_EVERY = 100  # steps between BagWriter.flush calls, as the recorder does in sim time


@functools.lru_cache(maxsize=None)
def message(k: int, topic: str) -> bytes:
    """A distinct CDR payload per step and topic (so the file offset of each can be found).
    Cached: rclpy leaves CDR alignment padding uninitialized, so two serializations of the
    same message may differ in those bytes."""
    value = float(k) + (0.5 if topic.startswith("/reference") else 0.0)
    return serialize_message(to_joint_state(k * STEP_NS, ["elbow"], [value], [0.0], [0.0]))


def expected(steps: int) -> list[tuple[str, int, bytes]]:
    return [(t, k * STEP_NS, message(k, t)) for k in range(steps) for t in TOPICS]


def write_bag(path: Path, storage: str, steps: int, close: bool = True) -> BagWriter:
    writer = BagWriter(path, TOPICS, storage)
    for k in range(steps):
        for topic in TOPICS:
            writer.write(topic, k * STEP_NS, message(k, topic))
        if k % FLUSH_EVERY == FLUSH_EVERY - 1:
            writer.flush()
    if close:
        writer.close()
    return writer


def killed_writer(path: Path, storage: str, steps: int) -> None:
    """A writer process that flushes every FLUSH_EVERY steps and dies by SIGKILL after
    ``steps`` steps (nothing closed: no summary, no metadata.yaml, sqlite3 mid-transaction)."""
    here = Path(__file__).resolve().parent
    script = textwrap.dedent(f"""
        import os, signal, sys
        sys.path.insert(0, {str(here)!r})
        from test_bag_recovery import write_bag
        from pathlib import Path
        write_bag(Path({str(path)!r}), {storage!r}, {steps}, close=False)
        os.kill(os.getpid(), signal.SIGKILL)
    """)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120, env=env)
    assert proc.returncode == -signal.SIGKILL, proc.stderr


def recovered(out: Path) -> list[tuple[str, int, bytes]]:
    """The recovered bag read back with rosbags, in the order of ``expected``."""
    bag = open_bag(out)
    rows = [(t, s, d) for t, msgs in bag.raw.items() for s, d in msgs]
    order = {t: i for i, t in enumerate(TOPICS)}
    return sorted(rows, key=lambda r: (r[1], order[r[0]]))


def digest(bag: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(bag.iterdir())} if bag.is_dir() else \
        {bag.name: hashlib.sha256(bag.read_bytes()).hexdigest()}


def cut_copy(source: Path, target: Path, length: int, junk: bytes = b"") -> Path:
    """A bag directory holding the first ``length`` bytes of ``source``'s storage file."""
    target.mkdir()
    (storage_file,) = [p for p in source.iterdir() if p.suffix in (".mcap", ".db3")]
    (target / storage_file.name).write_bytes(storage_file.read_bytes()[:length] + junk)
    return target


# ------------------------------------------------------------------------- killed writers

@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_killed_writer_loses_only_what_came_after_its_last_flush(tmp_path, storage):
    bag = tmp_path / "bag"
    killed_writer(bag, storage, steps=456)
    assert not (bag / "metadata.yaml").exists()
    before = digest(bag)
    result = R.recover(bag)
    assert digest(bag) == before, "the damaged bag was modified"
    assert result.output == tmp_path / "bag.recovered"
    # every step up to the last flush (step 399), none invented; written after it: lost
    # (mcap: the pending chunk was only in memory; sqlite3: the open transaction rolled back)
    # (the payloads were serialized in the writer process: compare stamps and values)
    got = recovered(result.output)
    assert [(t, s) for t, s, _ in got] == [(t, s) for t, s, _ in expected(400)]
    series = read_joint_states(result.output, "/reference/joint_states")
    np.testing.assert_array_equal(series.position[:, 0], np.arange(400) + 0.5)
    assert result.counts == {t: 400 for t in TOPICS}
    assert result.complete_until_s == pytest.approx(0.399, abs=1e-12)
    assert not result.intact


# --------------------------------------------------------------------------- MCAP cut

@pytest.fixture(scope="module")
def mcap_bag(tmp_path_factory) -> tuple[Path, bytes]:
    bag = tmp_path_factory.mktemp("mcap") / "bag"
    write_bag(bag, "mcap", steps=350)
    return bag, (bag / "bag.mcap").read_bytes()


def complete_before(data: bytes, cut: int) -> list[tuple[str, int, bytes]]:
    """The oracle: the messages whose record ends before the cut, found by their payloads
    (unique per step and topic) in the uncompressed chunks."""
    return [m for m in expected(350) if 0 <= data.find(m[2]) and data.find(m[2]) + len(m[2]) <= cut]


def chunk_offsets(data: bytes) -> list[int]:
    """Top-level Chunk record offsets, by the record framing (opcode u8, length u64)."""
    pos, out = 8, []
    while pos + 9 <= len(data) and data[pos] != R.OP_FOOTER:
        if data[pos] == R.OP_CHUNK:
            out.append(pos)
        pos += 9 + int.from_bytes(data[pos + 1:pos + 9], "little")
    return out


def record_start(data: bytes, cut: int) -> int:
    """Offset of the top-level record the cut falls in (``cut`` itself at a boundary)."""
    pos = 8
    while True:
        end = pos + 9 + int.from_bytes(data[pos + 1:pos + 9], "little")
        if end > cut:
            return pos if pos < cut else cut
        pos = end


@pytest.mark.parametrize("where", ["mid-chunk", "mid-message", "record-header", "no-footer",
                                   "first-chunk"])
def test_a_cut_mcap_keeps_every_complete_message(tmp_path, mcap_bag, where):
    source, data = mcap_bag
    chunks = chunk_offsets(data)
    assert len(chunks) == 4  # 350 steps flushed every 100: the writer wrote 4 chunks
    payload = message(250, "/joint_states")
    cut = {"mid-chunk": (chunks[2] + chunks[3]) // 2,
           "mid-message": data.find(payload) + len(payload) // 2,
           "record-header": chunks[3] + 5,
           "no-footer": chunks[3] + 9 + int.from_bytes(data[chunks[3] + 1:chunks[3] + 9], "little"),
           "first-chunk": chunks[0] + 2000}[where]
    bag = cut_copy(source, tmp_path / "cut", cut)
    before = digest(bag)
    result = R.recover(bag, tmp_path / "out")
    assert digest(bag) == before
    want = complete_before(data, cut)
    assert 0 < len(want) < 700 or where == "no-footer"
    assert recovered(tmp_path / "out") == want
    assert result.dropped_bytes == cut - record_start(data, cut)
    # the cut record, and inside a cut chunk the message record cut with it
    assert result.dropped_records == {"no-footer": 0, "record-header": 1}.get(where, 2)
    assert not result.intact


def test_a_complete_mcap_with_junk_appended_keeps_all_and_counts_the_junk(tmp_path, mcap_bag):
    source, data = mcap_bag
    junk = os.urandom(777)
    bag = cut_copy(source, tmp_path / "junk", len(data), junk)
    result = R.recover(bag, tmp_path / "out")
    assert recovered(tmp_path / "out") == expected(350)
    assert result.dropped_bytes == len(junk) and not result.intact
    assert any("after the footer" in n for n in result.notes)


def test_junk_after_a_cut_is_dropped_with_the_damaged_tail(tmp_path, mcap_bag):
    source, data = mcap_bag
    cut = chunk_offsets(data)[3] - 1  # the last byte of chunk 3's message index is lost
    bag = cut_copy(source, tmp_path / "junk", cut, b"\x00" * 64 + os.urandom(300))
    R.recover(bag, tmp_path / "out")
    assert recovered(tmp_path / "out") == expected(300)


def test_an_intact_bag_recovers_to_the_same_messages(tmp_path, mcap_bag):
    source, _ = mcap_bag
    result = R.recover(source, tmp_path / "out")
    assert result.intact and result.dropped_bytes == 0 and result.dropped_records == 0
    assert recovered(tmp_path / "out") == expected(350)
    assert open_bag(tmp_path / "out").msgtypes == TOPICS


# ------------------------------------------------------------------------------ sqlite3

def test_a_sqlite3_bag_without_metadata_recovers_whole(tmp_path):
    bag = tmp_path / "bag"
    write_bag(bag, "sqlite3", steps=300)
    (bag / "metadata.yaml").unlink()
    result = R.recover(bag)
    assert recovered(result.output) == expected(300)
    assert result.intact and result.storage == "sqlite3"
    assert (result.output / "metadata.yaml").exists()


def test_a_truncated_db3_keeps_its_readable_rows(tmp_path):
    source = tmp_path / "bag"
    write_bag(source, "sqlite3", steps=3000)
    size = (source / "bag.db3").stat().st_size
    bag = cut_copy(source, tmp_path / "cut", int(size * 0.6) + 123)  # mid-page, too
    before = digest(bag)
    result = R.recover(bag)
    assert digest(bag) == before
    got = recovered(result.output)
    n = len(got)
    assert 1000 < n < 6000  # most of the first 60 % of the rows; tolerance: B-tree layout
    assert got == expected(3000)[:n]  # a prefix in row order: nothing invented or reordered
    assert result.dropped_bytes > 0.3 * size  # the pages the header promises beyond the cut
    assert any("cut at byte" in note for note in result.notes)
    assert any("unreadable after row id" in note for note in result.notes)


# ------------------------------------------------------------------------------ errors

def test_not_a_bag_and_nothing_recoverable_are_recovery_errors_naming_the_file(tmp_path):
    text = tmp_path / "notes.txt"
    text.write_text("hello")
    with pytest.raises(R.RecoveryError, match="notes.txt is not an MCAP or SQLite file"):
        R.recover(text)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(R.RecoveryError, match="holds no .mcap or .db3 file"):
        R.recover(empty)
    source = tmp_path / "bag"
    write_bag(source, "mcap", steps=10)
    header_only = cut_copy(source, tmp_path / "header_only", 40)
    with pytest.raises(R.RecoveryError, match="nothing recoverable"):
        R.recover(header_only)
    assert not (tmp_path / "header_only.recovered").exists()
    with pytest.raises(R.RecoveryError, match="exists already"):
        R.recover(source, out=empty)


def test_cli_prints_counts_span_and_fails_with_one_line(tmp_path, capsys):
    from neuromuscular_bringup.cli import main

    source = tmp_path / "bag"
    write_bag(source, "mcap", steps=250)
    bag = cut_copy(source, tmp_path / "cut", (source / "bag.mcap").stat().st_size // 2)
    assert main(["bag", "recover", str(bag), "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "/joint_states" in out and "dropped:" in out and "sim time covered: 0.000-" in out
    assert main(["bag", "recover", str(tmp_path / "nope")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nope does not exist" in err and "Traceback" not in err


# ------------------------------------------------------------------------------ disk full

@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_full_disk_fails_the_write_clearly_and_the_bag_so_far_recovers(tmp_path, storage):
    from neuromuscular_bringup.recorder_node import inject_disk_full

    bag = tmp_path / "bag"
    writer = BagWriter(bag, TOPICS, storage)
    inject_disk_full(writer, 150_000)
    flushed = 0  # messages in the file at the last flush that succeeded
    with pytest.raises(BagWriteError) as failure:
        for k in range(100_000):
            for topic in TOPICS:
                writer.write(topic, k * STEP_NS, message(k, topic))
            if k % FLUSH_EVERY == FLUSH_EVERY - 1:
                writer.flush()
                flushed = sum(writer.counts.values())
    assert str(writer.storage_file) in str(failure.value)
    assert ("No space left on device" if storage == "mcap" else "full") in str(failure.value)
    writer.close()  # leaves the file as it is, does not raise
    assert writer.storage_file.stat().st_size <= 150_000 or storage == "sqlite3"
    result = R.recover(bag)
    got = recovered(result.output)
    written = sum(writer.counts.values())  # accepted before the failing write/flush
    # everything flushed, plus (mcap) the complete messages of the chunk the disk cut short
    assert flushed >= 2 * FLUSH_EVERY and flushed <= len(got) <= written
    assert got == expected(FLUSH_EVERY * 1000)[:len(got)]


def test_flush_makes_the_file_readable_without_close(tmp_path):
    bag = tmp_path / "bag"
    writer = write_bag(bag, "mcap", steps=FLUSH_EVERY, close=False)
    shutil.copytree(bag, tmp_path / "copy")  # what a kill right now would leave
    writer.close()
    assert recovered(R.recover(tmp_path / "copy").output) == expected(FLUSH_EVERY)
