"""Validated ROS parameters: a missing or absurd value stops the node with a clear message."""
from __future__ import annotations

import math
from typing import Any, Callable, Sequence


class ParameterError(ValueError):
    """A parameter value that the node cannot run with; the message names the parameter."""


def check_finite(name: str, value: float) -> float:
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(f"parameter '{name}' = {value!r} must be a finite number")
    return float(value)


def check_positive(name: str, value: float) -> float:
    value = check_finite(name, value)
    if value <= 0:
        raise ParameterError(f"parameter '{name}' = {value} must be > 0")
    return value


def check_non_negative(name: str, value: float) -> float:
    value = check_finite(name, value)
    if value < 0:
        raise ParameterError(f"parameter '{name}' = {value} must be >= 0")
    return value


def check_names(name: str, values: Sequence[str]) -> tuple[str, ...]:
    names = tuple(values)
    if not names or any(not n or "," in n for n in names):
        raise ParameterError(f"parameter '{name}' = {list(names)} must be a non-empty list of "
                             "names without commas")
    if len(set(names)) != len(names):
        raise ParameterError(f"parameter '{name}' = {list(names)} has duplicate names")
    return names


def check_length(name: str, values: Sequence[float], n: int, what: str) -> list[float]:
    values = [check_finite(f"{name}[{i}]", v) for i, v in enumerate(values)]
    if len(values) != n:
        raise ParameterError(f"parameter '{name}' has {len(values)} values, expected {n} "
                             f"(one per {what})")
    return values


def declare(node: Any, name: str, default: Any, check: Callable[[str, Any], Any] | None = None,
            description: str = "") -> Any:
    """Declare a ROS parameter on ``node``, read it back, and validate it.

    Args:
        node: an ``rclpy.node.Node``.
        default: its default value (its type fixes the parameter type).
        check: ``check(name, value) -> value`` raising :class:`ParameterError`.
    """
    from rcl_interfaces.msg import ParameterDescriptor

    node.declare_parameter(name, default, ParameterDescriptor(description=description))
    value = node.get_parameter(name).value
    return check(name, value) if check else value
