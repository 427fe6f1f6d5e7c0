"""Figures of a torso bag (K Figs 3.8-3.15, 5.9-5.29)."""
from __future__ import annotations

from pathlib import Path


def write_torso_report(bag_path: Path | str, out: Path | str) -> list[Path]:
    return []
