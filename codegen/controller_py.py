"""The continuous controller printed as a pure-Python module (issue 10 §1).

The same program as :mod:`codegen.controller_c` (:func:`codegen.controller_program.step_program`),
statement for statement: the same tables (tuples), the same structs (classes with
``__slots__`` whose arrays are lists), the same functions over them, the same expressions in
the same order. Sympy's ``PythonCodePrinter`` prints the expressions that come from sympy;
the module needs only :mod:`math`. With IEEE doubles on both sides and the C built without
fused multiply-add, the two agree bit for bit.
"""

from __future__ import annotations

import re

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from codegen.controller_model import CONTROLLER_GENERATOR_VERSION, ControllerModel
from codegen.controller_program import (
    Assign,
    CallStmt,
    Comment,
    Decl,
    Expr,
    For,
    Function,
    If,
    Program,
    Return,
    SetFlag,
    Stmt,
    Struct,
    Table,
    lit,
    step_program,
)

__all__ = ["print_controller_python"]

_SYMPY_PY = PythonCodePrinter({"standard": "python3"})
#: C's ``&s->member`` (a struct member passed by address) is the member itself in Python.
_TOKENS = re.compile(r"->|&&|\|\||&(?=[A-Za-z_])")
_PY_TOKENS = {"->": ".", "&&": " and ", "||": " or ", "&": ""}


def _expr(expr: Expr) -> str:
    if isinstance(expr, sp.Basic):
        return str(_SYMPY_PY.doprint(expr))
    return _TOKENS.sub(lambda m: _PY_TOKENS[m.group(0)], expr)


def _zeros(shape: tuple[int, ...]) -> str:
    if len(shape) == 1:
        return "[" + ", ".join(["0.0"] * shape[0]) + "]"
    return f"[{_zeros(shape[1:])} for _ in range({shape[0]})]"


def _stmt(stmt: Stmt, indent: int, lines: list[str]) -> None:
    pad = "    " * indent
    if isinstance(stmt, Decl):
        if stmt.shape:
            lines.append(f"{pad}{stmt.name} = {_zeros(stmt.shape)}")
        elif stmt.init is not None:
            lines.append(f"{pad}{stmt.name} = {_expr(stmt.init)}")
    elif isinstance(stmt, Assign):
        lines.append(f"{pad}{_expr(stmt.target)} = {_expr(stmt.expr)}")
    elif isinstance(stmt, For):
        step = "" if stmt.step == 1 else f", {stmt.step}"
        lines.append(f"{pad}for {stmt.var} in range({_expr(str(stmt.start))}, "
                     f"{_expr(str(stmt.stop))}{step}):")
        _block(stmt.body, indent + 1, lines)
    elif isinstance(stmt, If):
        body, orelse, cond = stmt.body, stmt.orelse, _expr(stmt.cond)
        if not body:
            body, orelse, cond = orelse, (), f"not ({cond})"
        lines.append(f"{pad}if {cond}:")
        _block(body, indent + 1, lines)
        if orelse:
            lines.append(f"{pad}else:")
            _block(orelse, indent + 1, lines)
    elif isinstance(stmt, Comment):
        lines.append(f"{pad}# {stmt.text}")
    elif isinstance(stmt, SetFlag):
        lines.append(f"{pad}{stmt.name} |= {stmt.flag}")
    elif isinstance(stmt, CallStmt):
        call = f"{stmt.fn}({', '.join(_expr(a) for a in stmt.args)})"
        lines.append(f"{pad}{stmt.target} = {call}" if stmt.target else f"{pad}{call}")
    elif isinstance(stmt, Return):
        lines.append(f"{pad}return {_expr(stmt.expr)}")
    else:  # pragma: no cover - the Stmt union is closed
        raise TypeError(f"not a statement: {stmt!r}")


def _block(body: tuple[Stmt, ...], indent: int, lines: list[str]) -> None:
    start = len(lines)
    for s in body:
        _stmt(s, indent, lines)
    if all(line.lstrip().startswith("#") for line in lines[start:]):
        lines.append("    " * indent + "pass")


def _function(fn: Function) -> str:
    params = ", ".join(p.name for p in fn.params)
    lines = [f"def {fn.name}({params}):", f'    """{fn.doc}"""']
    _block(fn.body, 1, lines)
    return "\n".join(lines)


def _values(values: object, shape: tuple[int, ...]) -> str:
    import numpy as np

    arr = np.asarray(values, dtype=float)
    assert arr.shape == shape, (arr.shape, shape)
    if arr.ndim == 1:
        return "(" + ", ".join(lit(float(v)) for v in arr) + ",)"
    return "(" + ", ".join(_values(row, shape[1:]) for row in arr) + ",)"


def _table(table: Table) -> str:
    return f"# {table.doc}\n{table.name} = {_values(table.values, table.shape)}"


def _struct(struct: Struct, structs: frozenset[str] = frozenset()) -> str:
    names = ", ".join(repr(n) for _, n, _ in struct.fields)
    lines = [f"class {struct.name}:", f'    """{struct.doc}."""', "",
             f"    __slots__ = ({names},)", "", "    def __init__(self):"]
    for ctype, name, shape in struct.fields:
        init = (f"{ctype}()" if ctype in structs else _zeros(shape) if shape
                else "0" if ctype == "int" else "0.0")
        lines.append(f"        self.{name} = {init}")
    return "\n".join(lines)


def print_controller_python(model: ControllerModel, program: Program | None = None) -> str:
    """Print a controller as a Python module.

    Parameters
    ----------
    model : ControllerModel
        The description.
    program : Program, optional
        The step program (default :func:`codegen.controller_program.step_program`).

    Returns
    -------
    str
        The module's source: the structs ``load``, ``step_data``, ``inputs``, ``outputs``,
        ``group_data``, ``group_state``; ``step(arm, load, p, inp, out) -> flags``,
        ``advance(g, prev, progress, rates, n, out) -> flags`` and
        ``group_reference(g, st, arm, out) -> flags``.
    """
    program = step_program(model) if program is None else program
    constants = "\n".join(f"{name} = {value}" for name, value in program.constants)
    names = frozenset(s.name for s in program.structs)
    structs = "\n\n\n".join(_struct(s, names) for s in program.structs)
    tables = "\n".join(_table(t) for t in program.tables)
    functions = "\n\n\n".join(_function(f) for f in program.functions)
    return f'''"""Generated by {CONTROLLER_GENERATOR_VERSION} from controller '{model.name}'
(model sha256 {model.digest()}).
Do not edit: regenerate with `eventplan codegen`."""

import math
from math import acos, cos, exp, expm1, fabs, isfinite, sin, sqrt

{constants}

{tables}


{structs}


{functions}
'''
