"""The continuous controller printed as C99: one header, one source (issue 10 §1).

The unit is printed from :func:`codegen.controller_program.step_program`: fixed-size arrays,
``static const double`` tables of the arms' constants, the run-time data in structs the
caller owns (``<prefix>_load``, ``<prefix>_step``, ``<prefix>_inputs``, ``<prefix>_outputs``),
no heap, no recursion, no global mutable state; every sqrt, acos and division argument is
clamped in the statements themselves. Expressions that come from sympy (the law of eq. 6,
the bias of eq. 7, the profile's arc formula) are printed by sympy's ``C99CodePrinter``.
The file header carries the generator's version and the model's SHA-256. The code builds
with :data:`codegen.build.C_FLAGS` (``-ffp-contract=off``: no fused multiply-add, so that the
C and the printed Python agree bit for bit).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import sympy as sp
from sympy.printing.c import C99CodePrinter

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
    Param,
    Program,
    Return,
    SetFlag,
    Stmt,
    Struct,
    Table,
    lit,
    step_program,
)

__all__ = ["ControllerCSources", "print_controller_c"]

_SYMPY_C = C99CodePrinter()


@dataclass(frozen=True)
class ControllerCSources:
    """The printed C of a controller.

    Attributes
    ----------
    prefix : str
        The prefix of every exported symbol (``ep_<name>``).
    header_name : str
        The header's file name.
    header : str
        Declarations: constants, the structs, the exported functions (the step, the
        common reference's advance and an arm's reference from it).
    source : str
        Tables and functions.
    cdef : str
        The declarations as cffi reads them (no preprocessor).
    n_arms : int
        The arms printed.
    """

    prefix: str
    header_name: str
    header: str
    source: str
    cdef: str
    n_arms: int


def _identifier(name: str) -> str:
    """A C identifier from a name (as codegen.c_printer.c_identifier)."""
    ident = re.sub(r"[^0-9A-Za-z_]", "_", name) or "controller"
    return f"n_{ident}" if ident[0].isdigit() else ident


def _expr(expr: Expr) -> str:
    if isinstance(expr, sp.Basic):
        return str(_SYMPY_C.doprint(expr))
    return expr


def _dims(shape: tuple[int, ...]) -> str:
    return "".join(f"[{n}]" for n in shape)


def _ctype(param: Param, prefix: str) -> str:
    if param.struct:
        const = "const " if param.const else ""
        return f"{const}{prefix}_{param.ctype} *{param.name}"
    const = "const " if param.const and param.shape else ""
    return f"{const}{param.ctype} {param.name}{_dims(param.shape)}"


def _stmt(stmt: Stmt, indent: int, lines: list[str]) -> None:
    pad = "    " * indent
    if isinstance(stmt, Decl):
        init = f" = {stmt.init}" if stmt.init is not None and not stmt.shape else ""
        lines.append(f"{pad}{stmt.ctype} {stmt.name}{_dims(stmt.shape)}{init};")
    elif isinstance(stmt, Assign):
        lines.append(f"{pad}{stmt.target} = {_expr(stmt.expr)};")
    elif isinstance(stmt, For):
        if stmt.step == 1:
            head = f"for ({stmt.var} = {stmt.start}; {stmt.var} < {stmt.stop}; ++{stmt.var})"
        else:
            head = f"for ({stmt.var} = {stmt.start}; {stmt.var} > {stmt.stop}; --{stmt.var})"
        lines.append(f"{pad}{head} {{")
        for s in stmt.body:
            _stmt(s, indent + 1, lines)
        lines.append(f"{pad}}}")
    elif isinstance(stmt, If):
        body, orelse, cond = stmt.body, stmt.orelse, stmt.cond
        if not body:
            body, orelse, cond = orelse, (), f"!({cond})"
        lines.append(f"{pad}if ({cond}) {{")
        for s in body:
            _stmt(s, indent + 1, lines)
        if orelse:
            lines.append(f"{pad}}} else {{")
            for s in orelse:
                _stmt(s, indent + 1, lines)
        lines.append(f"{pad}}}")
    elif isinstance(stmt, Comment):
        lines.append(f"{pad}/* {stmt.text} */")
    elif isinstance(stmt, SetFlag):
        lines.append(f"{pad}{stmt.name} |= {stmt.flag};")
    elif isinstance(stmt, CallStmt):
        call = f"{stmt.fn}({', '.join(stmt.args)})"
        lines.append(f"{pad}{stmt.target} = {call};" if stmt.target else f"{pad}{call};")
    elif isinstance(stmt, Return):
        lines.append(f"{pad}return {stmt.expr};")
    else:  # pragma: no cover - the Stmt union is closed
        raise TypeError(f"not a statement: {stmt!r}")


def _signature(fn: Function, prefix: str) -> str:
    name = f"{prefix}_{fn.name}" if fn.exported else fn.name
    params = ", ".join(_ctype(p, prefix) for p in fn.params)
    storage = "" if fn.exported else "static "
    return f"{storage}{fn.ret} {name}({params})"


def _function(fn: Function, prefix: str) -> str:
    lines = [f"/* {fn.doc} */", _signature(fn, prefix), "{"]
    decls = [s for s in fn.body if isinstance(s, Decl)]
    rest = [s for s in fn.body if not isinstance(s, Decl)]
    for s in [*decls, *rest]:
        _stmt(s, 1, lines)
    lines.append("}")
    return "\n".join(lines)


def _values(values: object, shape: tuple[int, ...]) -> str:
    arr = np.asarray(values, dtype=float)
    assert arr.shape == shape, (arr.shape, shape)
    if arr.ndim == 1:
        return "{" + ", ".join(lit(float(v)) for v in arr) + "}"
    return "{" + ", ".join(_values(row, shape[1:]) for row in arr) + "}"


def _table(table: Table) -> str:
    return (f"/* {table.doc} */\nstatic const double {table.name}{_dims(table.shape)} = "
            f"{_values(table.values, table.shape)};")


def _struct(struct: Struct, prefix: str, names: frozenset[str] = frozenset()) -> str:
    """The typedef; a field whose type is one of ``names`` is that (earlier) struct."""
    body = " ".join(f"{prefix + '_' + t if t in names else t} {n}{_dims(s)};"
                    for t, n, s in struct.fields)
    return f"typedef struct {{ {body} }} {prefix}_{struct.name};"


#: Frama-C 25's libc specifies exp but not expm1 (as it lacks fmin/fmax): without a contract
#: Eva would take any double for its result. The contract states what C99 guarantees of
#: expm1 on the arguments the bias of eq. 7 gives it (x = -k1 |k2 D| <= 0); it is an
#: assumption of the analysis, the one libm fact the generated code relies on unproven.
_EXPM1_SPEC = """/*@ requires finite_arg: \\is_finite(x);
    requires not_positive: x <= 0.0;
    assigns \\result \\from x;
    ensures finite_result: \\is_finite(\\result);
    ensures in_range: -1.0 <= \\result <= 0.0;
*/
extern double expm1(double x);"""


def _banner(model: ControllerModel) -> str:
    return (f"/* Generated by {CONTROLLER_GENERATOR_VERSION} from controller '{model.name}' "
            f"(model sha256 {model.digest()}).\n   Do not edit: regenerate with "
            "`eventplan codegen`. */")


def print_controller_c(model: ControllerModel, program: Program | None = None
                       ) -> ControllerCSources:
    """Print a controller as a C99 header and source.

    Parameters
    ----------
    model : ControllerModel
        The description.
    program : Program, optional
        The step program (default :func:`codegen.controller_program.step_program` of the
        model; a test passes a changed one to show that the checks catch it).

    Returns
    -------
    ControllerCSources
        The header, the source and the cffi declarations.
    """
    program = step_program(model) if program is None else program
    prefix = f"ep_{_identifier(model.name)}"
    guard = f"{prefix.upper()}_H"
    header_name = f"{prefix}.h"
    defines = "\n".join(f"#define {prefix.upper()}_{name} {value}"
                        for name, value in program.constants)
    names = frozenset(s.name for s in program.structs)
    structs = "\n".join(f"/* {s.doc} */\n{_struct(s, prefix, names)}" for s in program.structs)
    entries = [f for f in program.functions if f.exported]
    prototype = "\n".join(f"{_signature(f, prefix)};" for f in entries)
    documented = "\n\n".join(f"/* {f.doc} */\n{_signature(f, prefix)};" for f in entries)
    header = f"""{_banner(model)}
#ifndef {guard}
#define {guard}

{defines}

{structs}

{documented}

#endif
"""
    tables = "\n\n".join(_table(t) for t in program.tables)
    functions = "\n\n".join(_function(f, prefix) for f in program.functions)
    source = f"""{_banner(model)}
#include <math.h>
#include "{header_name}"

{_EXPM1_SPEC}

{tables}

{functions}
"""
    cdef = "\n".join([defines, *(_struct(s, prefix, names) for s in program.structs),
                      prototype]) + "\n"
    return ControllerCSources(prefix=prefix, header_name=header_name, header=header,
                              source=source, cdef=cdef, n_arms=model.n_arms)
