"""Test-session set-up shared by tests/ and every package's test/ folder.

* Puts each workspace package's source folder on sys.path, so the ROS-free model layers are
  importable without sourcing the colcon install (integration tests use the install).
* Keeps DDS discovery on loopback and gives this test session its own ROS_DOMAIN_ID (for the
  tests' own rclpy nodes; the graphs nmloop runs choose theirs, tests/conftest.py).
"""
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent
for pkg in sorted((ROOT / "ros2_ws" / "src").iterdir()):
    if (pkg / "package.xml").exists():
        sys.path.insert(0, str(pkg))

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
# outside 1-100, where nmloop's runs choose their own domains (neuromuscular_bringup.isolation);
# under pytest-xdist (make test: -n 2) each worker has its own
_worker = os.environ.get("PYTEST_XDIST_WORKER", "")
if _worker.startswith("gw"):
    os.environ["ROS_DOMAIN_ID"] = str(180 + int(_worker[2:]) % 50)
else:
    os.environ.setdefault("ROS_DOMAIN_ID", str(130 + os.getpid() % 50))


def pytest_collection_modifyitems(config, items):
    """Every test not marked ``graph`` (it starts node processes) is a ``unit`` test."""
    import pytest

    for item in items:
        if item.get_closest_marker("graph") is None:
            item.add_marker(pytest.mark.unit)
