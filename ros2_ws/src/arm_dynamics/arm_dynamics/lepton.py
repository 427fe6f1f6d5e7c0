"""OpenSim's Lepton expressions (the ``*_expression`` properties of ExpressionBased forces),
parsed once and evaluated in numpy (ROS-free).

Lepton's grammar (OpenSim 4.6's ``Lepton::Parser``): numbers (``1``, ``2.5``, ``.5``,
``1e-4``), variables, ``+ - * /``, unary minus (no unary plus), ``^`` (power,
right-associative, above unary minus: ``-x^2`` is −(x²)), parentheses and the functions of
:data:`FUNCTIONS` (``step(x)`` 1 for x ≥ 0 else 0, ``delta(x)`` 1 at 0, ``square``, ``cube``,
``recip``, ``min``, ``max``, ``abs``, the usual elementary functions; OpenSim 4.6 has no
``floor``, ``ceil``, ``select`` or ``atan2``); OpenSim removes whitespace first. The
expression is translated to a Python expression tree (``^`` → ``**``) and only these nodes
are accepted, so anything else (another name, ``**``, an attribute, a string) is a
:class:`LeptonError`; an unknown variable too (OpenSim fails on it when it evaluates).
Checked against OpenSim 4.6 (``test_osim_passive_forces.py``, every function and operator).
"""
from __future__ import annotations

import ast
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np
from scipy import special

#: Lepton's functions, name → (number of arguments, numpy implementation)
FUNCTIONS: dict[str, tuple[int, Callable]] = {
    "sqrt": (1, np.sqrt), "exp": (1, np.exp), "log": (1, np.log),
    "sin": (1, np.sin), "cos": (1, np.cos), "tan": (1, np.tan),
    "sec": (1, lambda x: 1.0 / np.cos(x)), "csc": (1, lambda x: 1.0 / np.sin(x)),
    "cot": (1, lambda x: 1.0 / np.tan(x)),
    "asin": (1, np.arcsin), "acos": (1, np.arccos), "atan": (1, np.arctan),
    "sinh": (1, np.sinh), "cosh": (1, np.cosh), "tanh": (1, np.tanh),
    "erf": (1, special.erf), "erfc": (1, special.erfc),
    "step": (1, lambda x: np.where(np.asarray(x) >= 0.0, 1.0, 0.0)),
    "delta": (1, lambda x: np.where(np.asarray(x) == 0.0, 1.0, 0.0)),
    "square": (1, np.square), "cube": (1, lambda x: np.asarray(x) ** 3), "recip": (1, lambda x: 1.0 / np.asarray(x)),
    "min": (2, np.minimum), "max": (2, np.maximum), "abs": (1, np.abs),
}
_BINARY = {ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply, ast.Div: np.divide, ast.Pow: np.power}


class LeptonError(ValueError):
    """An expression Lepton would not parse, or one naming an unknown variable or function."""


@dataclass(frozen=True)
class Expression:
    """A parsed Lepton expression of ``variables``; ``expression(values)`` evaluates it at a
    mapping variable → value (floats or arrays, broadcast)."""

    text: str
    variables: tuple[str, ...]
    _tree: ast.AST

    def __call__(self, values: Mapping[str, np.ndarray | float]) -> np.ndarray:
        return _eval(self._tree, values)


def parse(text: str, variables: tuple[str, ...] | list[str]) -> Expression:
    """Parse ``text`` (module docstring) over ``variables``; LeptonError naming what is wrong."""
    src = "".join(str(text).split())
    if not src:
        raise LeptonError("empty expression")
    if "**" in src:
        raise LeptonError(f"{src!r}: '**' is not Lepton ('^' is the power)")
    try:
        tree = ast.parse(src.replace("^", "**"), mode="eval").body
    except SyntaxError:
        raise LeptonError(f"{src!r}: not a Lepton expression") from None
    _check(tree, src, tuple(variables))
    return Expression(src, tuple(variables), tree)


def _check(node: ast.AST, src: str, variables: tuple[str, ...]) -> None:
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            raise LeptonError(f"{src!r}: {node.value!r} is not a number")
    elif isinstance(node, ast.Name):
        if node.id not in variables:
            raise LeptonError(f"{src!r}: unknown variable {node.id!r} (the variables are {', '.join(variables)})")
    elif isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        _check(node.left, src, variables)
        _check(node.right, src, variables)
    elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        _check(node.operand, src, variables)
    elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
        if node.func.id not in FUNCTIONS:
            raise LeptonError(f"{src!r}: unknown function {node.func.id!r}")
        n = FUNCTIONS[node.func.id][0]
        if len(node.args) != n:
            raise LeptonError(f"{src!r}: {node.func.id} takes {n} argument(s), not {len(node.args)}")
        for a in node.args:
            _check(a, src, variables)
    else:
        raise LeptonError(f"{src!r}: not a Lepton expression")


def _eval(node: ast.AST, values: Mapping[str, np.ndarray | float]) -> np.ndarray:
    if isinstance(node, ast.Constant):
        return np.float64(node.value)
    if isinstance(node, ast.Name):
        return np.asarray(values[node.id], dtype=float)
    if isinstance(node, ast.BinOp):
        return _BINARY[type(node.op)](_eval(node.left, values), _eval(node.right, values))
    if isinstance(node, ast.UnaryOp):
        return -_eval(node.operand, values)
    return FUNCTIONS[node.func.id][1](*(_eval(a, values) for a in node.args))
