"""A recorder that dies mid-run (SIGKILL, a full disk): nmloop stops the graph naming it,
recovers the bag on its own, and the recovered bag holds every step up to within the
documented bound (flush_every_s) of what the recorder had written."""
from __future__ import annotations

import hashlib
import json
import os
import re
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import NMLOOP, ROOT, graph_env, next_domain_id, nmloop, run_length
from neuromuscular_bringup.bag_io import open_bag, read_joint_states
from neuromuscular_bringup.progress import RecorderProgress
from neuromuscular_bringup.recorder_node import DISK_FULL_ENV, RECORDER_PARAMETERS
from neuromuscular_common import topics

pytestmark = pytest.mark.graph

FLUSH_EVERY_S = RECORDER_PARAMETERS["flush_every_s"].default
STEP_S = run_length("forearm", "1")[0]  # the forearm scenario's exchange step
#: nmloop run has the recorder publish progress every 50 steps: at the kill it had written
#: every topic up to [last progress, last progress + 50 steps)
PROGRESS_PERIOD_S = 50 * STEP_S


def _run(out: Path, env_extra: dict | None = None,
         listen: bool = True) -> tuple[subprocess.Popen, RecorderProgress | None]:
    domain = next_domain_id()
    progress = RecorderProgress(domain) if listen else None
    env = dict(graph_env(domain), **(env_extra or {}))
    proc = subprocess.Popen([str(NMLOOP), "run", "forearm", "--case", "1", "--out", str(out),
                             "--no-report", "--quiet"], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    return proc, progress


def _finish(proc: subprocess.Popen, timeout: float = 120.0) -> tuple[int, str]:
    try:
        _, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"nmloop did not stop within {timeout} s")
    return proc.returncode, err


def _steps(bag: Path) -> np.ndarray:
    """The /joint_states stamps of a bag (rosbags), checked gap-free from step 0."""
    stamps = read_joint_states(open_bag(bag), topics.JOINT_STATES).stamps_ns
    np.testing.assert_array_equal(stamps, np.arange(len(stamps)) * int(round(STEP_S * 1e9)))
    return stamps


def _digest(bag: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(bag.iterdir())}


def test_a_recorder_killed_mid_run_is_named_and_its_bag_recovered_within_the_bound(tmp_path):
    out = tmp_path / "killed"
    proc, progress = _run(out)
    try:
        reached = progress.wait_until(0.5, 120.0, alive=lambda: proc.poll() is None)
        assert reached, f"the recorder did not reach t = 0.5 s: {proc.poll()}"
        pids = json.loads((out / "processes.json").read_text())
        os.kill(pids["bag_recorder"], signal.SIGKILL)
        code, err = _finish(proc)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        _, _, written_s = progress.close()  # the last progress it published before dying
    assert code == 1, err
    assert "bag_recorder" in err and "SIGKILL" in err
    assert "not readable" in err and "recovering it" in err
    match = re.search(r"every topic up to (\d+\.\d+) s", err)
    assert match, err
    recovered = out / "bag.recovered"
    bag = open_bag(recovered)  # rosbags reads it
    last_s = _steps(recovered)[-1] * 1e-9
    until_s = min(max(s for s, _ in m) for m in bag.raw.values() if m) * 1e-9
    assert float(match.group(1)) == pytest.approx(until_s, abs=5e-4)
    # the documented bound: every topic complete up to (what was written) - flush_every_s
    # - one step (written_s is a lower estimate of what was written, which makes this
    # a conservative check: it holds for any kill time within the progress period)
    assert until_s >= written_s - FLUSH_EVERY_S - STEP_S - 1e-9, (until_s, written_s)
    assert last_s < written_s + PROGRESS_PERIOD_S + FLUSH_EVERY_S  # nothing from after the kill
    # the damaged original was not touched: recovering it again gives the same bag
    damaged = out / "bag"
    before = _digest(damaged)
    again = nmloop("bag", "recover", str(damaged), "--out", str(tmp_path / "again"))
    assert "sim time covered" in again.stdout
    assert _digest(damaged) == before
    assert open_bag(tmp_path / "again").raw == bag.raw


def test_a_full_disk_stops_the_run_naming_the_recorder_and_the_bag_so_far_recovers(tmp_path):
    out = tmp_path / "full"
    proc, _ = _run(out, {DISK_FULL_ENV: "400000"}, listen=False)  # 0.4 MB: a few 0.1 s
    code, err = _finish(proc)
    assert code == 1, err
    assert "bag_recorder" in err and "exited with code 1" in err
    assert "No space left on device" in err and "bag.mcap" in err
    assert "recovering it" in err and "sim time covered" in err
    stamps = _steps(out / "bag.recovered")
    assert 0.05 <= stamps[-1] * 1e-9 < 2.0  # some of the run, not all of it
    assert (out / "bag" / "bag.mcap").stat().st_size <= 400_000
