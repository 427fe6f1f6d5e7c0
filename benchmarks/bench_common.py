"""What the benchmark scripts of this folder share: the workspace's source packages on the
path (as the unit tests import them) and writing a result file."""
from __future__ import annotations

import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def source_packages(tree: Path = REPO) -> list[str]:
    """The package folders of ``tree``'s ros2_ws/src (each holds a package.xml)."""
    return [str(p) for p in sorted((tree / "ros2_ws" / "src").iterdir())
            if (p / "package.xml").exists()]


def use_source_tree() -> None:
    """Put this tree's packages first on sys.path (no colcon install needed)."""
    sys.path[:0] = source_packages()


def write_result(result: dict, out: Path | None) -> None:
    """``result`` as indented JSON to ``out`` (its folder made), if given."""
    if out:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(result, indent=1) + "\n")
