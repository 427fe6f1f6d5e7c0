"""Test helper shared by the bringup tests: two loaded YAML/JSON documents compared (ROS-free)."""
from __future__ import annotations

import pytest


def assert_same_tree(a, b, where: str, rel: float = 1e-12, abs_: float = 1e-300) -> None:
    """Equal structure; numbers equal to ``rel`` relative (default 1e-12: libm may differ in
    the last bit) or ``abs_``."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            assert_same_tree(a[k], b[k], f"{where}.{k}", rel, abs_)
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same_tree(x, y, f"{where}[{i}]", rel, abs_)
    elif isinstance(a, float) or isinstance(b, float):
        assert a == pytest.approx(b, rel=rel, abs=abs_), where
    else:
        assert a == b, where
