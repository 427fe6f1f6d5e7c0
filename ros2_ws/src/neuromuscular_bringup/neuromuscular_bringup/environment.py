"""Where the workspace is, and the environment every process nmloop starts gets.

Every child process gets ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (unless the user set it)
so DDS discovery never leaves the loopback interface, the ``ROS_DOMAIN_ID`` of the run, and
the package's Fast DDS timing profile (``config/fastdds.xml``: heartbeats and announcements
for one machine, not a network; unless the user set ``FASTRTPS_DEFAULT_PROFILES_FILE``).
"""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable, Sequence


def workspace_root() -> Path:
    """The colcon workspace (``ros2_ws``): from $NMLOOP_WORKSPACE, or from this file's place
    in either the source tree (ros2_ws/src/<pkg>/<pkg>/) or the install tree
    (ros2_ws/install/<pkg>/lib/python3.X/site-packages/<pkg>/)."""
    if os.environ.get("NMLOOP_WORKSPACE"):
        return Path(os.environ["NMLOOP_WORKSPACE"]).resolve()
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "src").is_dir() and (parent / "src" / "neuromuscular_bringup").is_dir():
            return parent
    raise RuntimeError(f"cannot find the ros2_ws workspace above {here}; set NMLOOP_WORKSPACE")


def install_dir() -> Path:
    return workspace_root() / "install"


def executable(package: str, name: str) -> Path:
    """``install/<pkg>/lib/<pkg>/<name>``: what ``ros2 run <pkg> <name>`` runs."""
    path = install_dir() / package / "lib" / package / name
    if not path.exists():
        raise FileNotFoundError(f"executable {path} not found: build the workspace first "
                                "(make setup, or colcon build in ros2_ws)")
    return path


def package_share(package: str, subdir: str) -> Path:
    """A package's shipped data folder (``config``, ``scenarios``...): the installed share/
    copy, else the source one."""
    for base in (install_dir() / package / "share" / package / subdir,
                 workspace_root() / "src" / package / subdir):
        if base.is_dir():
            return base
    raise FileNotFoundError(f"package {package} has no {subdir}/ folder")


def package_config(package: str, filename: str) -> Path:
    """A package's shipped parameter file: the installed share/ copy, else the source one."""
    path = package_share(package, "config") / filename
    if not path.exists():
        raise FileNotFoundError(f"no config/{filename} in package {package}")
    return path


def ros_environment(domain_id: int | None = None) -> dict[str, str]:
    """The environment for a graph process: loopback discovery, the run's domain, the Fast DDS
    timing profile, and the workspace's Python packages on PYTHONPATH (as sourcing
    install/setup.bash would)."""
    env = dict(os.environ)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env.setdefault("FASTRTPS_DEFAULT_PROFILES_FILE", str(package_config("neuromuscular_bringup",
                                                                        "fastdds.xml")))
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    env.setdefault("PYTHONUNBUFFERED", "1")
    paths = []
    install = install_dir()
    if install.is_dir():
        for pkg in sorted(install.iterdir()):
            paths += [str(p) for p in (pkg / "lib").glob("python3*/site-packages")]
        env["AMENT_PREFIX_PATH"] = os.pathsep.join(
            [str(p) for p in sorted(install.iterdir()) if p.is_dir()]
            + [x for x in env.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if x])
    env["PYTHONPATH"] = os.pathsep.join(paths + [x for x in env.get("PYTHONPATH", "").split(os.pathsep) if x])
    return env


def end_with_parent(parent_pid: int) -> Callable[[], None] | None:
    """A ``preexec_fn`` that makes a node receive SIGTERM when nmloop dies, however it dies
    (``kill -9`` included: Linux's PR_SET_PDEATHSIG), so no node outlives its graph (each runs
    in its own session, so a signal to nmloop's group does not reach it). None off Linux."""
    if not sys.platform.startswith("linux"):
        return None

    def set_parent_death_signal() -> None:
        import ctypes

        pr_set_pdeathsig = 1
        ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, signal.SIGTERM, 0, 0, 0)
        if os.getppid() != parent_pid:  # nmloop already gone before the call took effect
            os._exit(1)

    return set_parent_death_signal


def clean_shared_memory() -> None:
    """Remove Fast DDS shared-memory files left by killed processes (``fastdds shm clean``)."""
    tool = shutil.which("fastdds") or str(Path(sys.executable).parent / "fastdds")
    if Path(tool).exists():
        subprocess.run([tool, "shm", "clean"], stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, timeout=30, check=False)


def stop_process_groups(stops: Sequence[tuple[subprocess.Popen, signal.Signals]],
                        timeout_s: float) -> bool:
    """Send each live process group its signal, all at once; SIGKILL the groups still running
    after ``timeout_s`` (one deadline for all). Returns True when one had to be killed.

    Each process must have been started with ``start_new_session=True`` (its own group)."""
    for popen, sig in stops:
        if popen.poll() is None:
            try:
                os.killpg(popen.pid, sig)
            except ProcessLookupError:
                pass
    deadline = time.monotonic() + timeout_s
    killed = False
    for popen, _ in stops:
        try:
            popen.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            try:
                os.killpg(popen.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            popen.wait()
            killed = True
    return killed
