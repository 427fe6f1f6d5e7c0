"""Validated ROS parameters: a missing or absurd value stops the node with a clear message."""
from __future__ import annotations

import math
from typing import Any, Callable, Sequence

from .errors import BadInput


class ParameterError(BadInput):
    """A parameter value that the node cannot run with; the message names the parameter."""


def check_finite(name: str, value: float) -> float:
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(f"parameter '{name}' = {value!r} must be a finite number")
    return float(value)


def check_at_least(minimum: float, meaning: str = "") -> Callable[[str, Any], float]:
    """A check for a finite number >= ``minimum`` (``meaning`` says why, in the message)."""
    def check(name: str, value: float) -> float:
        value = check_finite(name, value)
        if value < minimum:
            why = f" ({meaning})" if meaning else ""
            raise ParameterError(f"parameter '{name}' = {value} must be >= {minimum:g}{why}")
        return value
    return check


def check_positive(name: str, value: float) -> float:
    value = check_finite(name, value)
    if value <= 0:
        raise ParameterError(f"parameter '{name}' = {value} must be > 0")
    return value


check_non_negative = check_at_least(0.0)


def check_names(name: str, values: Sequence[str]) -> tuple[str, ...]:
    names = tuple(values)
    if not names or any(not n or "," in n for n in names):
        raise ParameterError(f"parameter '{name}' = {list(names)} must be a non-empty list of "
                             "names without commas")
    if len(set(names)) != len(names):
        raise ParameterError(f"parameter '{name}' = {list(names)} has duplicate names")
    return names


def check_known_names(name: str, values: Sequence[str], known: Sequence[str],
                      what: str) -> tuple[str, ...]:
    """A parameter's list of names (possibly empty): each one of ``known`` (the ``what``, e.g.
    "the body's muscles"), none twice; a ParameterError names the parameter otherwise."""
    names, known = tuple(values), tuple(known)
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ParameterError(f"parameter '{name}': unknown name(s) {unknown}; {what}: "
                             f"{list(known)}")
    if len(set(names)) != len(names):
        raise ParameterError(f"parameter '{name}' = {list(names)} names one twice")
    return names


class Param:
    """Declaration of one node parameter: its default (which fixes its type), a check, a doc.

    The same table serves the ROS node (:func:`declare_all`) and the in-process runner
    (:func:`resolve`), so both see the same defaults and the same validation.
    """

    def __init__(self, default: Any, check: Callable[[str, Any], Any] | None = None,
                 description: str = "") -> None:
        self.default, self.check, self.description = default, check, description

    def with_default(self, default: Any) -> "Param":
        """The same parameter with another default (e.g. a body file's value)."""
        if isinstance(self.default, float) and isinstance(default, int) and not isinstance(default, bool):
            default = float(default)
        if (isinstance(self.default, list) and self.default and isinstance(self.default[0], float)
                and isinstance(default, (list, tuple))):
            default = [float(v) if isinstance(v, int) and not isinstance(v, bool) else v
                       for v in default]
        return Param(default, self.check, self.description)


def with_defaults(table: dict[str, Param], defaults: dict[str, Any] | None,
                  where: str) -> dict[str, Param]:
    """``table`` with the defaults given in ``defaults`` (a body file's section ``where``).

    A name the table does not have is an error naming ``where``, so that a typo in a body file
    is not silently ignored."""
    defaults = dict(defaults or {})
    unknown = sorted(set(defaults) - set(table))
    if unknown:
        raise ParameterError(f"{where}: unknown parameter(s) {unknown}; known: {sorted(table)}")
    return {name: spec.with_default(defaults[name]) if name in defaults else spec
            for name, spec in table.items()}


def _validated(table: dict[str, Param], name: str, value: Any) -> Any:
    spec = table[name]
    if isinstance(spec.default, float) and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if (isinstance(spec.default, list) and spec.default and isinstance(spec.default[0], float)
            and isinstance(value, (list, tuple))):
        value = [float(v) if isinstance(v, int) and not isinstance(v, bool) else v for v in value]
    return spec.check(name, value) if spec.check else value


def resolve(table: dict[str, Param], values: dict[str, Any] | None = None,
            where: str = "parameters") -> dict[str, Any]:
    """Defaults overlaid with ``values``, validated; unknown names are an error."""
    values = dict(values or {})
    unknown = sorted(set(values) - set(table))
    if unknown:
        raise ParameterError(f"{where}: unknown parameter(s) {unknown}; known: {sorted(table)}")
    return {name: _validated(table, name, values.get(name, spec.default))
            for name, spec in table.items()}


def declare_all(node: Any, table: dict[str, Param]) -> dict[str, Any]:
    """Declare every parameter of ``table`` on an rclpy node and return the validated values."""
    from rcl_interfaces.msg import ParameterDescriptor

    values = {}
    for name, spec in table.items():
        default = spec.default
        if isinstance(default, list) and not default:
            raise ValueError(f"parameter {name}: an empty-list default has no ROS type")
        # floats accept integers written in YAML (e.g. 0 for 0.0): dynamic typing, coerced here
        dynamic = isinstance(default, float) or (isinstance(default, list) and default
                                                 and isinstance(default[0], float))
        descriptor = ParameterDescriptor(description=spec.description, dynamic_typing=bool(dynamic))
        node.declare_parameter(name, default, descriptor)
        values[name] = node.get_parameter(name).value
    return resolve(table, values, where=node.get_name())


def check_string_list(name: str, values: Any) -> list[str]:
    values = list(values)
    if any(not isinstance(v, str) for v in values):
        raise ParameterError(f"parameter '{name}' = {values!r} must be a list of strings")
    return values


def check_choice(*choices: str) -> Callable[[str, Any], str]:
    def check(name: str, value: Any) -> str:
        if value not in choices:
            raise ParameterError(f"parameter '{name}' = {value!r} must be one of {list(choices)}")
        return value
    return check


def check_required(name: str, value: str) -> str:
    if not value:
        raise ParameterError(f"parameter '{name}' is required (got an empty string)")
    return value


def check_positive_int(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ParameterError(f"parameter '{name}' = {value!r} must be an integer >= 1")
    return value


def check_float_list(name: str, values: Any) -> list[float]:
    if isinstance(values, (str, bytes)) or not isinstance(values, (list, tuple)):
        raise ParameterError(f"parameter '{name}' = {values!r} must be a list of numbers")
    return [check_finite(f"{name}[{i}]", v) for i, v in enumerate(values)]


def float_list(length: int | None = None, positive: bool = False) -> Callable[[str, Any], list[float]]:
    """A check for a list of finite numbers, optionally of a fixed length and all > 0."""
    def check(name: str, values: Any) -> list[float]:
        values = check_float_list(name, values)
        if length is not None and len(values) != length:
            raise ParameterError(f"parameter '{name}' has {len(values)} values, expected {length}")
        if positive and any(v <= 0 for v in values):
            raise ParameterError(f"parameter '{name}' = {values} must be > 0")
        return values
    return check


def check_length_matches(name: str, values: Sequence[Any], names: Sequence[str], what: str) -> None:
    """A per-entity list parameter must have one value per entity (joint, muscle...)."""
    if len(values) != len(names):
        raise ParameterError(f"parameter '{name}' has {len(values)} values, expected "
                             f"{len(names)} (one per {what} {list(names)})")
