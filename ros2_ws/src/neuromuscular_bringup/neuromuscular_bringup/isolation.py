"""Two runs on one machine never mix: each run's identity and its own ROS domain.

* :class:`RunInfo` — who a run is: its run id (carried by every message of the graph,
  :mod:`neuromuscular_common.run_identity`), scenario, case, body, a digest of its node
  parameters, the project version (``git describe``), its ROS domain, and when and where it
  started. The recorder writes it into the bag's metadata (``custom_data["nmloop.run"]``).
* :func:`reserve_domain` — the ROS domain the run's processes use, held for the run:
  - by default (no ``--domain-id``, no ``ROS_DOMAIN_ID``) a free domain of its own, chosen
    the way ROS's ``domain_coordinator`` (launch_testing) chooses one: a domain d in 1..100 is
    taken by binding the local port 32768 + d, so nmloop runs and launch tests never share
    a domain, and the kernel frees it when the process ends however it ends;
  - with ``--domain-id N`` or ``ROS_DOMAIN_ID=N`` that domain, reserved the same way; a second
    run on it is refused (:class:`DomainInUse`, exit 2) with a line naming the domain and
    the run that holds it (from the lease file the holder wrote, ``<tmp>/nmloop-domains-<uid>/
    <N>.json``).
  Only the port is bound (127.0.0.1, never listened on): no traffic is sent.
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
import random
import socket
import subprocess
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from neuromuscular_common.errors import BadInput

#: domain_coordinator's port base: domain d is reserved by binding PORT_BASE + d
PORT_BASE = 32768
#: the domains a run picks from when it chooses its own (domain_coordinator's range)
AUTO_DOMAINS = range(1, 101)
#: the domains ROS allows on Linux (the DDS ports of larger ones overflow)
VALID_DOMAINS = range(0, 233)
#: bag metadata key of the run record
BAG_METADATA_KEY = "nmloop.run"


class DomainInUse(BadInput):
    """The explicit ROS domain of a run is held by another run (the message names both)."""


@functools.lru_cache(maxsize=1)
def project_version() -> str:
    """``git describe --always --dirty --tags`` of the checkout nmloop runs from, else
    ``unknown`` (an installed copy outside a git checkout)."""
    from .environment import workspace_root

    try:
        out = subprocess.run(["git", "describe", "--always", "--dirty", "--tags"],
                             cwd=workspace_root().parent, capture_output=True, text=True,
                             timeout=10, check=False)
    except (OSError, subprocess.SubprocessError, RuntimeError):
        return "unknown"
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else "unknown"


def parameters_digest(parameters: dict[str, Any]) -> str:
    """sha256 of the node parameters (node → name → value), canonical JSON: equal for two
    runs of the same scenario, case, body and overrides."""
    text = json.dumps(parameters, sort_keys=True, default=str, separators=(",", ":"))
    return "sha256:" + hashlib.sha256(text.encode()).hexdigest()


def new_run_id(label: str) -> str:
    """A run id unique on the machine: ``<label>-<12 hex>`` (label: the scenario with the
    case, commas and whitespace replaced; the random part is of fixed length, so two runs
    of one scenario send messages of one size)."""
    clean = "".join(c if c.isalnum() or c in "-_." else "_" for c in label) or "run"
    return f"{clean}-{random.SystemRandom().getrandbits(48):012x}"


@dataclass(frozen=True)
class RunInfo:
    """The record of one run (bag metadata, the domain's lease file, ``nmloop report``)."""

    run_id: str
    scenario: str
    case: str
    body: str
    parameters: str
    version: str
    domain_id: int | None = None
    out: str = ""
    pid: int = 0
    started: str = ""

    @classmethod
    def for_scenario(cls, scenario: Any, out: Path | str = "") -> "RunInfo":
        label = scenario.name + (f"_case{scenario.case}" if scenario.case not in (None, "") else "")
        return cls(run_id=new_run_id(label), scenario=str(scenario.name),
                   case=str(scenario.case if scenario.case is not None else ""),
                   body=str(getattr(scenario.body, "name", "") or ""),
                   parameters=parameters_digest(scenario.parameters), version=project_version(),
                   out=str(out), pid=os.getpid(),
                   started=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()))

    def with_domain(self, domain_id: int) -> "RunInfo":
        return RunInfo(**{**asdict(self), "domain_id": domain_id})

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> "RunInfo":
        data = json.loads(text)
        known = {k: data[k] for k in cls.__dataclass_fields__ if k in data}
        return cls(**known)

    def describe(self) -> str:
        """One line: the run id, what ran, its pid and output folder."""
        where = f", out {self.out}" if self.out else ""
        return (f"run {self.run_id} ({self.scenario}"
                + (f" case {self.case}" if self.case else "")
                + f", nmloop pid {self.pid}{where})")


def lease_dir() -> Path:
    return Path(tempfile.gettempdir()) / f"nmloop-domains-{os.getuid()}"


def _bind(domain_id: int) -> socket.socket | None:
    """The reservation of ``domain_id`` (a bound socket), None when another process holds it."""
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        s.bind(("127.0.0.1", PORT_BASE + domain_id))
    except OSError:
        s.close()
        return None
    return s


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class DomainLease:
    """A ROS domain held for one run; :meth:`release` (or the process's end) frees it."""

    def __init__(self, domain_id: int, sock: socket.socket, explicit: bool) -> None:
        self.domain_id, self._sock, self.explicit = domain_id, sock, explicit
        self._file: Path | None = None

    def publish(self, info: RunInfo) -> None:
        """Write the lease file naming the run (what a refused second run prints)."""
        directory = lease_dir()
        try:
            directory.mkdir(mode=0o700, exist_ok=True)
            path = directory / f"{self.domain_id}.json"
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(info.to_json())
            os.replace(tmp, path)
            self._file = path
        except OSError:
            self._file = None  # the reservation holds without it; only the message is poorer

    def release(self) -> None:
        if self._file is not None:
            try:
                held = RunInfo.from_json(self._file.read_text())
                if held.pid == os.getpid():
                    self._file.unlink()
            except (OSError, ValueError, TypeError):
                pass
            self._file = None
        if self._sock is not None:
            self._sock.close()
            self._sock = None

    def __enter__(self) -> "DomainLease":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.release()


#: wall seconds a refused run waits for the holder's lease file: a run binds the domain's port
#: first and writes its lease once it knows its run record, a moment later (longer on a busy
#: machine)
LEASE_WAIT_S = 5.0


def holder_of(domain_id: int, wait_s: float = LEASE_WAIT_S) -> str:
    """Who holds ``domain_id``: the run its lease file names (waiting up to ``wait_s`` for a
    holder that has bound the port but not yet written it), or what is known."""
    path = lease_dir() / f"{domain_id}.json"
    deadline = time.monotonic() + wait_s
    while True:
        try:
            info = RunInfo.from_json(path.read_text())
        except (OSError, ValueError, TypeError):
            info = None
        if info is not None and _pid_alive(info.pid):
            return info.describe()
        if time.monotonic() >= deadline:
            break
        time.sleep(0.05)
    return (f"a process that reserved it the way ROS's domain_coordinator does (local port "
            f"{PORT_BASE + domain_id} is bound: a launch test, or a run that left no record)")


def explicit_domain(domain_id: int | None) -> int | None:
    """The domain the user chose: ``--domain-id``, else ``ROS_DOMAIN_ID``, else None."""
    if domain_id is not None:
        chosen, what = domain_id, "--domain-id"
    elif os.environ.get("ROS_DOMAIN_ID", "").strip():
        chosen, what = os.environ["ROS_DOMAIN_ID"].strip(), "ROS_DOMAIN_ID"
    else:
        return None
    try:
        value = int(chosen)
    except ValueError:
        raise BadInput(f"{what} = {chosen!r} is not an integer") from None
    if value not in VALID_DOMAINS:
        raise BadInput(f"{what} = {value}: a ROS domain id is 0-232")
    return value


def reserve_domain(domain_id: int | None = None, *, environment: bool = True) -> DomainLease:
    """The run's domain (module docstring): the explicit one, or a free one of its own
    (``environment=False``: ROS_DOMAIN_ID is not looked at).

    Raises:
        DomainInUse: the explicit domain is held by another run (exit 2), or every domain of
            :data:`AUTO_DOMAINS` is taken.
    """
    explicit = explicit_domain(domain_id) if environment or domain_id is not None else None
    if explicit is not None:
        sock = _bind(explicit)
        if sock is None:
            raise DomainInUse(f"ROS domain {explicit} is in use by {holder_of(explicit)}: "
                              "not starting a second graph on it (choose another "
                              "--domain-id, or leave it out for a domain of this run's own)")
        return DomainLease(explicit, sock, True)
    candidates = list(AUTO_DOMAINS)
    start = random.SystemRandom().randrange(len(candidates))
    for d in candidates[start:] + candidates[:start]:
        sock = _bind(d)
        if sock is not None:
            return DomainLease(d, sock, False)
    raise DomainInUse(f"every ROS domain {AUTO_DOMAINS.start}-{AUTO_DOMAINS.stop - 1} is "
                      "reserved by another run or launch test: pass --domain-id")
