"""A small, whitelisted expression language for fields: numbers, x, y, z, named values, arithmetic,
comparisons, and/or and a few numpy functions, parsed with the ast module and evaluated over arrays
(never eval)."""

from __future__ import annotations

import ast
import math
from collections.abc import Callable, Mapping

import numpy as np

from .errors import did_you_mean

COORDINATES = ("x", "y", "z")
BUILTIN_CONSTANTS: dict[str, float] = {"pi": math.pi, "e": math.e}


def _minimum(*args: np.ndarray) -> np.ndarray:
    result = args[0]
    for value in args[1:]:
        result = np.minimum(result, value)
    return result


def _maximum(*args: np.ndarray) -> np.ndarray:
    result = args[0]
    for value in args[1:]:
        result = np.maximum(result, value)
    return result


# name -> (function, smallest number of arguments, largest number of arguments)
FUNCTIONS: dict[str, tuple[Callable[..., np.ndarray], int, int]] = {
    "sin": (np.sin, 1, 1),
    "cos": (np.cos, 1, 1),
    "tan": (np.tan, 1, 1),
    "exp": (np.exp, 1, 1),
    "log": (np.log, 1, 1),
    "sqrt": (np.sqrt, 1, 1),
    "abs": (np.abs, 1, 1),
    "tanh": (np.tanh, 1, 1),
    "where": (np.where, 3, 3),
    "min": (_minimum, 2, 64),
    "max": (_maximum, 2, 64),
}

_BINARY: dict[type, Callable[[np.ndarray, np.ndarray], np.ndarray]] = {
    ast.Add: np.add,
    ast.Sub: np.subtract,
    ast.Mult: np.multiply,
    ast.Div: np.true_divide,
    ast.Pow: np.power,
}
_COMPARE: dict[type, Callable[[np.ndarray, np.ndarray], np.ndarray]] = {
    ast.Lt: np.less,
    ast.LtE: np.less_equal,
    ast.Gt: np.greater,
    ast.GtE: np.greater_equal,
    ast.Eq: np.equal,
    ast.NotEq: np.not_equal,
}
_OPERATOR_SPELLING = {ast.FloorDiv: "//", ast.Mod: "%", ast.MatMult: "@", ast.BitAnd: "&", ast.BitOr: "|",
                      ast.BitXor: "^", ast.LShift: "<<", ast.RShift: ">>", ast.Invert: "~", ast.Not: "not",
                      ast.In: "in", ast.NotIn: "not in", ast.Is: "is", ast.IsNot: "is not"}


class ExpressionError(ValueError):
    """An expression that is not in the whitelisted language; the loader turns it into a SceneError."""


class Expression:
    """A parsed field expression of x, y, z and named constants, evaluated over numpy arrays."""

    def __init__(self, source: str, names: Mapping[str, float | Expression]) -> None:
        """names: numbers and earlier expressions the source may use besides x, y, z, pi and e."""
        self.source = source
        try:
            tree = ast.parse(source.strip(), mode="eval")
        except SyntaxError as error:
            raise ExpressionError(f"invalid expression '{source}': {error.msg}") from None
        self._constants: dict[str, float | Expression] = {**BUILTIN_CONSTANTS, **names}
        self._check(tree.body)
        self._tree = tree.body

    def evaluate(self, points: np.ndarray) -> np.ndarray:
        """Values at points (N, 3): a float array of shape (N,)."""
        variables: dict[str, np.ndarray | float] = {name: points[:, axis] for axis, name in enumerate(COORDINATES)}
        with np.errstate(all="ignore"):
            value = self._evaluate(self._tree, variables)
        return np.broadcast_to(np.asarray(value, dtype=float), (points.shape[0],)).copy()

    def _check(self, node: ast.AST) -> None:
        """Rejects every node outside the whitelist, with what was found."""
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                raise ExpressionError(f"in '{self.source}': only numbers are allowed, got {node.value!r}")
        elif isinstance(node, ast.Name):
            if node.id not in COORDINATES and node.id not in self._constants:
                valid = [*COORDINATES, *self._constants]
                hint = " (it is a function: call it)" if node.id in FUNCTIONS else did_you_mean(node.id, valid)
                raise ExpressionError(f"in '{self.source}': unknown name '{node.id}'{hint}; "
                                      f"known names: {', '.join(valid)}")
        elif isinstance(node, ast.BinOp):
            if type(node.op) not in _BINARY:
                raise ExpressionError(f"in '{self.source}': operator "
                                      f"'{_OPERATOR_SPELLING.get(type(node.op), type(node.op).__name__)}' "
                                      f"is not allowed (allowed: + - * / **)")
            self._check(node.left)
            self._check(node.right)
        elif isinstance(node, ast.UnaryOp):
            if not isinstance(node.op, (ast.USub, ast.UAdd)):
                raise ExpressionError(f"in '{self.source}': unary "
                                      f"'{_OPERATOR_SPELLING.get(type(node.op), type(node.op).__name__)}' "
                                      f"is not allowed (allowed: -, +)")
            self._check(node.operand)
        elif isinstance(node, ast.Compare):
            for operator in node.ops:
                if type(operator) not in _COMPARE:
                    raise ExpressionError(f"in '{self.source}': comparison "
                                          f"'{_OPERATOR_SPELLING.get(type(operator), type(operator).__name__)}' "
                                          f"is not allowed (allowed: < <= > >= == !=)")
            for operand in (node.left, *node.comparators):
                self._check(operand)
        elif isinstance(node, ast.BoolOp):
            for operand in node.values:
                self._check(operand)
        elif isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
                name = node.func.id if isinstance(node.func, ast.Name) else ast.unparse(node.func)
                raise ExpressionError(f"in '{self.source}': unknown function '{name}'"
                                      f"{did_you_mean(name, FUNCTIONS)}; known functions: {', '.join(FUNCTIONS)}")
            if node.keywords or any(isinstance(arg, ast.Starred) for arg in node.args):
                raise ExpressionError(f"in '{self.source}': {node.func.id}() takes positional arguments only")
            _, fewest, most = FUNCTIONS[node.func.id]
            if not fewest <= len(node.args) <= most:
                expected = str(fewest) if fewest == most else f"at least {fewest}"
                raise ExpressionError(f"in '{self.source}': {node.func.id}() takes {expected} argument(s), "
                                      f"got {len(node.args)}")
            for arg in node.args:
                self._check(arg)
        else:
            raise ExpressionError(f"in '{self.source}': '{ast.unparse(node)}' ({type(node).__name__}) is not "
                                  f"allowed; use numbers, x, y, z, + - * / **, comparisons, and/or and "
                                  f"{', '.join(FUNCTIONS)}")

    def _evaluate(self, node: ast.AST, variables: dict[str, np.ndarray | float]) -> np.ndarray | float:
        if isinstance(node, ast.Constant):
            return float(node.value)
        if isinstance(node, ast.Name):
            if node.id not in variables:
                named = self._constants[node.id]
                variables[node.id] = named._evaluate(named._tree, variables) if isinstance(named, Expression) \
                    else named
            return variables[node.id]
        if isinstance(node, ast.BinOp):
            left = self._evaluate(node.left, variables)
            right = self._evaluate(node.right, variables)
            return _BINARY[type(node.op)](np.asarray(left, dtype=float), np.asarray(right, dtype=float))
        if isinstance(node, ast.UnaryOp):
            operand = np.asarray(self._evaluate(node.operand, variables), dtype=float)
            return -operand if isinstance(node.op, ast.USub) else operand
        if isinstance(node, ast.Compare):
            result: np.ndarray | bool = True
            left = self._evaluate(node.left, variables)
            for operator, comparator in zip(node.ops, node.comparators):
                right = self._evaluate(comparator, variables)
                result = np.logical_and(result, _COMPARE[type(operator)](left, right))
                left = right
            return result
        if isinstance(node, ast.BoolOp):
            combine = np.logical_and if isinstance(node.op, ast.And) else np.logical_or
            values = [np.asarray(self._evaluate(operand, variables)) != 0 for operand in node.values]
            result = values[0]
            for value in values[1:]:
                result = combine(result, value)
            return result
        assert isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
        function = FUNCTIONS[node.func.id][0]
        args = [self._evaluate(arg, variables) for arg in node.args]
        if node.func.id == "where":
            args[0] = np.asarray(args[0]) != 0
        return function(*args)
