"""The closed-form profile planner of SPEC eq. 4 printed as C99 and as Python (issue 10 §1, §5).

Nothing here derives the profile again. :func:`build_planner_model` takes the expressions of
``trajgen.derivation`` (the case table's arc lengths r, h, c, the peaks, the state (w, a) at
the start of each arc, the time on each arc and the thresholds between the cases), arranges
them as a straight-line program per case (sympy's ``cse`` shares the common terms), and the
two printers print that one description with sympy's code printers (:class:`C99CodePrinter`,
:class:`PythonCodePrinter`) under the same rules, so the C and the Python evaluate the same
operations in the same order (bit-exact when the C is built with ``-ffp-contract=off``).

The generated planner, in both languages, is ``ep_plan_profile(length_m, v_max, a_max, u_max,
s0, w0, out)``: the rest-to-rest problem when ``w0 = 0`` (``trajgen.profile.plan_profile``
without a regularisation: the duration is infinite, the profile over s is what the
controller of eq. 6 uses) and the start-speed problem when ``w0 > 0``
(``regularisation=StartSpeed(w0)``, the one the experiment runner times). It fills the
tables a ``trajgen.profile.Profile`` holds: the case, the arc starts, lengths and levels,
w and a at the start of each arc, the arc clock, the time on each arc, the peaks, the
duration. The generated code holds no infinity (a static analyser counts one as an alarm):
where trajgen's divergent rest-to-rest profile has +inf (the time on arcs 1 and 7, the clock
after s0, the duration), the generated profile has ``divergent = 1`` and 0.

Numerical safety, what makes every operation defined for every accepted input:

- Inputs are validated first (a NaN fails every comparison, so it is refused too): L,
  v_max, a_max, u_max in [:data:`INPUT_MIN`, :data:`INPUT_MAX`], |s0| <= :data:`S0_MAX`,
  w0 = 0 or :data:`W0_MIN` <= w0 <= v_max^2, and s0 + L must keep L (the check of
  ``trajgen.profile.plan_profile``). The range is narrower than trajgen's [1e-100, 1e100]
  because the printed expressions multiply up to three inputs (L a_max u_max, u_max w0): in
  [1e-30, 1e30] every such product and square stays a normal double.
- Every square root's argument is clamped at zero (``ep_nonneg``), every asin's to [-1, 1]
  (``ep_unit``): rounding cannot make them NaN (issue 10 §5: Eva found exactly that NaN in
  hand-written profile C). Every arc length is clamped at zero.
- Every divisor is a validated input, a temporary that is a product of their powers
  (1/u_max, 1/sqrt(w_max), ...), or a compound expression floored at :data:`DIVISOR_MIN`
  (``ep_pos``; in the accepted domain each is far above it, so no value changes), or
  sqrt(w0), which only the arcs from and to rest divide by, and only under w0 >= W0_MIN.
- asinh is ``ep_asinh``, from sqrt and log (Frama-C's libc specifies both, not asinh).

An invalid input returns its error code (:data:`ERROR_CODES`) and a zeroed profile whose
case is -1: never NaN.
"""

from __future__ import annotations

import hashlib
import importlib.util
import itertools
import sys
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.pycode import PythonCodePrinter

from codegen.build import build_unit
from codegen.errors import CodegenError
from codegen.supervisor import GENERATOR_VERSION
from trajgen import derivation as dv

__all__ = ["CASES", "ERROR_CODES", "INPUT_MAX", "INPUT_MIN", "PREFIX", "S0_MAX", "W0_MIN",
           "Assign", "CPlanner", "CaseRule", "PlannerCSources", "PlannerModel",
           "build_c_planner", "build_planner_model", "derivation_arc_times",
           "load_python_planner", "planner_model", "print_c", "print_python"]

PREFIX = "ep"
"""Prefix of every generated C symbol (``ep_plan_profile``, ``ep_profile``)."""
CASES = ("A", "B", "C", "D")
"""The cases of ``trajgen.profile``; the generated ``profile_case`` is an index into it."""
INPUT_MIN, INPUT_MAX = 1e-30, 1e30
"""The accepted range of L [m], v_max [m/s], a_max [m/s^2] and u_max [1/s^2]."""
S0_MAX = 1e30
"""Largest accepted |s0| [m]."""
W0_MIN = 1e-60
"""Smallest accepted positive w0 [m^2/s^2] (a start speed of INPUT_MIN)."""
LOSES_LENGTH_TOLERANCE = 1e-9
"""s0 + L - s0 must be L within this fraction of L (``trajgen.profile.plan_profile``)."""
ERROR_CODES = {
    "OK": 0, "BAD_LENGTH": 1, "BAD_V_MAX": 2, "BAD_A_MAX": 3, "BAD_U_MAX": 4, "BAD_S0": 5,
    "BAD_W0": 6, "LOSES_LENGTH": 7,
}
"""What ``ep_plan_profile`` returns: 0 planned, else which input is refused."""

_N = len(dv.ARC_LEVELS)

# The generated code's names for the derivation's symbols; the positivity assumptions stay.
_LENGTH = sp.Symbol("length_m", positive=True)
_V_MAX = sp.Symbol("v_max", positive=True)
_S0 = sp.Symbol("s0", real=True)
_W0 = sp.Symbol("w0", nonnegative=True)
_RENAME = {dv.L: _LENGTH, dv.w0: _W0}
_INPUTS = (("length_m", "BAD_LENGTH"), ("v_max", "BAD_V_MAX"), ("a_max", "BAD_A_MAX"),
           ("u_max", "BAD_U_MAX"))


# --------------------------------------------------------------------------- the description

@dataclass(frozen=True)
class Assign:
    """One statement of the generated program: ``target = expr``.

    Attributes
    ----------
    target : str
        The local variable assigned.
    expr : sympy.Expr
        Its value, over the inputs and earlier targets.
    clamp : bool
        Print ``max(expr, 0)`` (an arc length that rounding could push below zero).
    needs_w0 : bool
        The value is defined only for w0 > 0 (a time from or to rest, and the clock after
        it); 0 when w0 = 0, where trajgen's divergent profile holds +inf.
    """

    target: str
    expr: sp.Expr
    clamp: bool = False
    needs_w0: bool = False


@dataclass(frozen=True)
class CaseRule:
    """A node of the case tree: ``then`` when ``lhs >= rhs``, else ``otherwise``.

    Attributes
    ----------
    lhs, rhs : sympy.Expr
        The two sides of the test (a threshold of ``trajgen.derivation.thresholds``).
    then, otherwise : CaseRule or str
        A further test, or the case (``"A"`` ... ``"D"``).
    """

    lhs: sp.Expr
    rhs: sp.Expr
    then: CaseRule | str
    otherwise: CaseRule | str


@dataclass(frozen=True, eq=False)
class PlannerModel:
    """The planner as printed: validation limits, the case tree, one program per case.

    Attributes
    ----------
    prelude : tuple of Assign
        Statements before the case is known (w_max = v_max^2).
    case_tree : CaseRule
        Which case the inputs are in.
    cases : tuple of (str, tuple of Assign)
        Per case, the statements that set r, h, c, the peaks, w and a at each arc start and
        the time on each arc.
    epilogue : tuple of Assign
        The arc starts and the arc clock, as running sums.
    tables : tuple of (str, tuple of sympy.Expr)
        Each output table of the profile and its entries (locals or constants).
    scalars : tuple of (str, sympy.Expr)
        The scalar outputs (a_peak, w_peak, duration_s).
    temporaries : tuple of str
        The names ``cse`` introduced (declared once, assigned per case).
    """

    prelude: tuple[Assign, ...]
    case_tree: CaseRule
    cases: tuple[tuple[str, tuple[Assign, ...]], ...]
    epilogue: tuple[Assign, ...]
    tables: tuple[tuple[str, tuple[sp.Expr, ...]], ...]
    scalars: tuple[tuple[str, sp.Expr], ...]
    temporaries: tuple[str, ...]

    def digest(self) -> str:
        """SHA-256 of every expression, limit and name the printers read.

        Returns
        -------
        str
            64 hexadecimal digits (printed in the generated files' headers).
        """
        def statements(block: tuple[Assign, ...]) -> list[str]:
            return [f"{a.target}={sp.srepr(a.expr)};{a.clamp};{a.needs_w0}" for a in block]

        def tree(rule: CaseRule | str) -> str:
            if isinstance(rule, str):
                return rule
            return (f"({sp.srepr(rule.lhs)}>={sp.srepr(rule.rhs)}?{tree(rule.then)}:"
                    f"{tree(rule.otherwise)})")

        parts = [GENERATOR_VERSION, repr((INPUT_MIN, INPUT_MAX, S0_MAX, W0_MIN,
                                          LOSES_LENGTH_TOLERANCE, sorted(ERROR_CODES.items()),
                                          DIVISOR_MIN)),
                 *statements(self.prelude), tree(self.case_tree)]
        for case, block in self.cases:
            parts += [case, *statements(block)]
        parts += statements(self.epilogue)
        parts += [f"{name}={[sp.srepr(e) for e in row]}" for name, row in self.tables]
        parts += [f"{name}={sp.srepr(e)}" for name, e in self.scalars]
        return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def _tidy(expr: sp.Expr) -> sp.Expr:
    """The derivation's expression with W = w_max - w0 known positive, in the generated names.

    Case B's arc times carry ``sqrt(W) / Abs(sqrt(W))`` from the antiderivative; with W > 0
    sympy cancels it, which removes a 0/0 at W = 0 (w0 = w_max).
    """
    rise = sp.Symbol("rise", positive=True)
    expr = sp.sympify(expr).subs(dv.w_max, dv.w0 + rise).subs(rise, dv.w_max - dv.w0)
    return expr.xreplace(_RENAME)


@cache
def derivation_arc_times(case: str) -> tuple[sp.Expr, ...]:
    """``trajgen.derivation.case_arc_times(case)``, computed once per process (seconds each).

    Parameters
    ----------
    case : str
        ``"A"``, ``"B"``, ``"C"`` or ``"D"``.

    Returns
    -------
    tuple of 7 sympy.Expr
        The time on each arc [s], for w0 > 0.
    """
    return tuple(dv.case_arc_times(case))


def _is_root(term: sp.Expr) -> bool:
    return isinstance(term, sp.Pow) and term.exp == sp.S.Half


def _root_difference(expr: sp.Expr) -> bool:
    if not (isinstance(expr, sp.Add) and len(expr.args) == 2):
        return False
    plus, minus = sorted(expr.args, key=lambda t: t.could_extract_minus_sign())
    return _is_root(plus) and _is_root(-minus)


def _rationalised(expr: sp.Expr) -> sp.Expr:
    """sqrt(X) - sqrt(Y) rewritten as (X - Y) / (sqrt(X) + sqrt(Y)), X - Y expanded.

    The derivation's time on an arc of constant a is a difference of two close square roots
    when w0 dominates (the start-speed problem): printed as is it loses up to half the digits
    (1e-9 relative against trajgen.profile); the identity cancels w0 symbolically.
    """
    def rewrite(diff: sp.Expr) -> sp.Expr:
        plus, minus = sorted(diff.args, key=lambda t: t.could_extract_minus_sign())
        x, y = plus.base, (-minus).base
        return sp.expand(x - y) / (sp.sqrt(x) + sp.sqrt(y))

    return expr.replace(_root_difference, rewrite)


def _case_program(case: str, temporaries: list[str]) -> tuple[Assign, ...]:
    lengths = dv.case_arc_lengths(case)
    a_peak, w_peak = dv.peaks(case)
    states = dv.profile_states()
    times = derivation_arc_times(case)
    named: list[tuple[str, sp.Expr, bool, bool]] = [
        ("r", lengths[dv.r], True, False), ("h", lengths[dv.h], True, False),
        ("c", lengths[dv.c], True, False), ("a_peak", a_peak, False, False),
        ("w_peak", w_peak, False, False)]
    for k in range(_N):
        w_k, a_k = states[k]
        named.append((f"w_arc_{k}", sp.simplify(w_k.subs(lengths)), False, False))
        named.append((f"a_arc_{k}", sp.simplify(a_k.subs(lengths)), False, False))
    for k, time_k in enumerate(times):
        # Arcs 1 and 7 start or end at w0: their time is finite only for w0 > 0 (eq. 4 and
        # trajgen.derivation.divergence_at_start).
        named.append((f"t_arc_{k}", time_k, False, k in (0, _N - 1)))
    exprs = [_rationalised(_tidy(e)) for _, e, _, _ in named]
    # A mirrored arc whose expression (and guard) is the same is assigned, not recomputed.
    first: dict[tuple[sp.Expr, bool, bool], str] = {}
    reused: dict[int, str] = {}
    for i, (name, _, clamp, needs) in enumerate(named):
        key = (exprs[i], clamp, needs)
        if key in first and not exprs[i].is_Atom:
            reused[i] = first[key]
        first.setdefault(key, name)
    # Common terms are shared by cse, except in the times from and to rest: those divide by
    # sqrt(w0) and must stay whole under their w0 > 0 guard.
    shared = [i for i in range(len(named)) if i not in reused and not named[i][3]]
    symbols = sp.numbered_symbols("tmp_")
    replacements, reduced = sp.cse([exprs[i] for i in shared], symbols=symbols)
    program = [Assign(str(sym), value) for sym, value in replacements]
    for sym, _ in replacements:
        if str(sym) not in temporaries:
            temporaries.append(str(sym))
    values = dict(zip(shared, reduced, strict=True))
    for i, (name, _, clamp, needs) in enumerate(named):
        if i in reused:
            value: sp.Expr = sp.Symbol(reused[i])
            needs = False            # the guarded original already holds 0 for w0 = 0
        else:
            value = values.get(i, exprs[i])
        program.append(Assign(name, value, clamp=clamp, needs_w0=needs))
    return tuple(program)


def _case_tree() -> CaseRule:
    # The branch structure of trajgen.profile's case table: rho >= 1 (w_max reachable only
    # past a_max) splits A/C/D from B/D; the thresholds are the derivation's.
    th = {k: _tidy(v) for k, v in dv.thresholds().items()}
    w_max = _tidy(dv.w_max)
    return CaseRule(w_max, th["A|B"],
                    CaseRule(_LENGTH, th["A|C"], "A", CaseRule(_LENGTH, th["C|D"], "C", "D")),
                    CaseRule(_LENGTH, th["B|D"], "B", "D"))


def build_planner_model() -> PlannerModel:
    """Assemble the planner's description from ``trajgen.derivation`` (a few seconds of sympy).

    Returns
    -------
    PlannerModel
        The description both printers print; :func:`planner_model` caches it.

    Raises
    ------
    CodegenError
        The derivation's expressions use a function the printers do not print safely.
    """
    temporaries: list[str] = []
    cases = tuple((case, _case_program(case, temporaries)) for case in CASES)
    prelude = (Assign("w_max", _V_MAX * _V_MAX),)
    sym = sp.Symbol
    epilogue = [Assign("s_arc_0", _S0)]
    for k in range(1, _N):
        length = dv.ARC_LENGTHS[k - 1].xreplace(_RENAME)
        epilogue.append(Assign(f"s_arc_{k}", sym(f"s_arc_{k - 1}") + length))
    epilogue.append(Assign("t_at_0", sp.Float(0.0)))
    for k in range(1, _N + 1):
        epilogue.append(Assign(f"t_at_{k}", sym(f"t_at_{k - 1}") + sym(f"t_arc_{k - 1}"),
                               needs_w0=True))
    tables = (
        ("arc_starts", tuple(sym(f"s_arc_{k}") for k in range(_N))),
        ("arc_lengths", tuple(e.xreplace(_RENAME) for e in dv.ARC_LENGTHS)),
        ("arc_levels", tuple(sp.sympify(e).xreplace(_RENAME) for e in dv.ARC_LEVELS)),
        ("arc_w", tuple(sym(f"w_arc_{k}") for k in range(_N))),
        ("arc_a", tuple(sym(f"a_arc_{k}") for k in range(_N))),
        ("arc_t", tuple(sym(f"t_at_{k}") for k in range(_N + 1))),
        ("arc_times", tuple(sym(f"t_arc_{k}") for k in range(_N))),
    )
    scalars = (("a_peak", sym("a_peak")), ("w_peak", sym("w_peak")),
               ("duration_s", sym(f"t_at_{_N}")))
    model = PlannerModel(prelude=prelude, case_tree=_case_tree(), cases=cases,
                         epilogue=tuple(epilogue), tables=tables, scalars=scalars,
                         temporaries=tuple(temporaries))
    _check_printable(model)
    return model


@cache
def planner_model() -> PlannerModel:
    """The planner's description, built once per process (:func:`build_planner_model`).

    Returns
    -------
    PlannerModel
        The description.
    """
    return build_planner_model()


_ALLOWED_FUNCTIONS = (sp.asin, sp.asinh)


def _check_printable(model: PlannerModel) -> None:
    exprs = [a.expr for a in model.prelude + model.epilogue]
    exprs += [a.expr for _, block in model.cases for a in block]
    for expr in exprs:
        for f in expr.atoms(sp.Function):
            if not isinstance(f, _ALLOWED_FUNCTIONS):
                raise CodegenError(f"the planner's expression {expr} uses {f.func}: the printers "
                                   "print only sqrt, asin and asinh with clamped arguments")


# --------------------------------------------------------------------------- the printers

class EpPositive(sp.Function):
    """max(x, :data:`DIVISOR_MIN`): a divisor that is not a bare input or temporary.

    Inserted at print time (:func:`_guard_divisors`) around the base of every ``1/x`` and
    ``1/sqrt(x)`` whose x is a compound expression; in the accepted domain each such x is
    far above the floor (the smallest is 2 a_max^2 >= 2e-60), so no value changes, and a
    static analyser sees a divisor bounded away from zero.
    """

    nargs = 1


DIVISOR_MIN = 1e-300
"""The floor of :class:`EpPositive`."""


def _guard_divisors(expr: sp.Expr) -> sp.Expr:
    def compound_divisor(e: sp.Expr) -> bool:
        return (isinstance(e, sp.Pow) and e.exp in (-1, -sp.S.Half) and not e.base.is_Atom
                and not isinstance(e.base, EpPositive))

    return expr.replace(compound_divisor, lambda e: sp.Pow(EpPositive(e.base), e.exp))


class _SafeMath:
    """The rules both printers share: powers as products, clamped sqrt and asin arguments.

    Printing x^2 as ``(x*x)`` in both languages (not C's ``pow`` against Python's ``**``)
    keeps them bit-exact; sqrt and asin get the clamps the module docstring lists; asinh is
    the generated ``ep_asinh`` (Frama-C's libc has no specification of asinh).
    """

    sqrt_name = "sqrt"
    asin_name = "asin"
    asinh_name = "ep_asinh"
    nonneg_name = "ep_nonneg"
    unit_name = "ep_unit"
    positive_name = "ep_pos"

    def _root(self, base: sp.Expr) -> str:
        if base.is_Number:
            if not base.is_positive:
                raise CodegenError(f"sqrt of the constant {base}")
            return f"{self.sqrt_name}({float(base)!r})"
        if isinstance(base, EpPositive):
            return f"{self.sqrt_name}({self._print(base)})"  # type: ignore[attr-defined]
        return f"{self.sqrt_name}({self.nonneg_name}({self._print(base)}))"  # type: ignore[attr-defined]

    def _print_EpPositive(self, expr: sp.Expr) -> str:
        return f"{self.positive_name}({self._print(expr.args[0])})"  # type: ignore[attr-defined]

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:
        base, exp = expr.args
        if exp == sp.S.Half:
            return self._root(base)
        if exp == -sp.S.Half:
            return f"(1.0/{self._root(base)})"
        if exp.is_Integer and 1 <= abs(int(exp)) <= 4:
            b = self._print(base)  # type: ignore[attr-defined]
            if not base.is_Atom:
                b = f"({b})"
            product = "*".join([b] * abs(int(exp)))
            return f"({product})" if exp > 0 else f"(1.0/({product}))"
        raise CodegenError(f"the power {expr} has no safe printed form")

    def _print_asin(self, expr: sp.Expr) -> str:
        return f"{self.asin_name}({self.unit_name}({self._print(expr.args[0])}))"  # type: ignore[attr-defined]

    def _print_asinh(self, expr: sp.Expr) -> str:
        return f"{self.asinh_name}({self._print(expr.args[0])})"  # type: ignore[attr-defined]

    def _print_Integer(self, expr: sp.Integer) -> str:
        return f"{float(expr)!r}"

    def _print_Float(self, expr: sp.Float) -> str:
        return f"{float(expr)!r}"


class _CPrinter(_SafeMath, C99CodePrinter):
    pass


class _PyPrinter(_SafeMath, PythonCodePrinter):
    sqrt_name = "math.sqrt"
    asin_name = "math.asin"
    asinh_name = "_asinh"
    nonneg_name = "_nonneg"
    unit_name = "_unit"
    positive_name = "_pos"


def _c(expr: sp.Expr) -> str:
    return str(_CPrinter().doprint(_guard_divisors(expr)))


def _py(expr: sp.Expr) -> str:
    return str(_PyPrinter().doprint(_guard_divisors(expr)))


# asinh(x) for x >= 0 from sqrt and log alone (both specified in Frama-C's libc):
# asinh(x) = log1p(d), d = x + x^2 / (1 + sqrt(1 + x^2)), and log1p(d) by Goldberg's
# log(u) d / (u - 1), u = 1 + d ("What every computer scientist should know about
# floating-point arithmetic", theorem 4): within 2 ulp of libm's asinh from 1e-20 to 1e75.
# x <= 1e75 in the accepted domain (a_max / sqrt(u_max w0), w0 >= W0_MIN): x*x is finite.


def _banner(model: PlannerModel) -> str:
    return (f"Generated by {GENERATOR_VERSION} from trajgen.derivation (SPEC eq. 4, cases A-D; "
            f"model sha256 {model.digest()}).")


def _statement_c(a: Assign, temporaries: tuple[str, ...] = ()) -> str:
    value = _c(a.expr)
    if a.clamp:
        value = f"ep_nonneg({value})"
    if a.needs_w0:
        value = f"(w0 >= {W0_MIN!r}) ? {value} : 0.0"
    # a cse temporary lives in its case's block only
    declare = "const double " if a.target in temporaries else ""
    return f"{declare}{a.target} = {value};"


def _statement_py(a: Assign) -> str:
    value = _py(a.expr)
    if a.clamp:
        value = f"_nonneg({value})"
    if a.needs_w0:
        value = f"{value} if w0 >= {W0_MIN!r} else 0.0"
    return f"{a.target} = {value}"


def _tree_c(rule: CaseRule | str, indent: str) -> list[str]:
    if isinstance(rule, str):
        return [f"{indent}profile_case = {CASES.index(rule)}; /* case {rule} */"]
    return [f"{indent}if ({_c(rule.lhs)} >= {_c(rule.rhs)}) {{",
            *_tree_c(rule.then, indent + "    "), f"{indent}}} else {{",
            *_tree_c(rule.otherwise, indent + "    "), f"{indent}}}"]


def _tree_py(rule: CaseRule | str, indent: str) -> list[str]:
    if isinstance(rule, str):
        return [f"{indent}profile_case = {CASES.index(rule)}  # case {rule}"]
    return [f"{indent}if {_py(rule.lhs)} >= {_py(rule.rhs)}:",
            *_tree_py(rule.then, indent + "    "), f"{indent}else:",
            *_tree_py(rule.otherwise, indent + "    ")]


def _locals(model: PlannerModel) -> list[str]:
    names = [a.target for a in model.prelude]
    for _, block in model.cases:
        names += [a.target for a in block if a.target not in names]
    names += [a.target for a in model.epilogue if a.target not in names]
    return names


@dataclass(frozen=True)
class PlannerCSources:
    """The printed C planner.

    Attributes
    ----------
    prefix : str
        ``ep_profile``: the source is ``ep_profile.c``.
    header_name : str
        The header's file name (``ep_profile.h``).
    header, source : str
        The header's and the source's text.
    cdef : str
        The declarations as cffi reads them.
    digest : str
        The model's SHA-256, as the banner prints it.
    """

    prefix: str
    header_name: str
    header: str
    source: str
    cdef: str
    digest: str


_STRUCT_FIELDS = ("    int profile_case;      /* index into A, B, C, D; -1 after an error */\n"
                  "    int divergent;         /* 1 when w0 = 0: infinite duration, held as 0 */\n"
                  "    double s0;             /* [m] */\n"
                  "    double length_m;       /* [m] */\n"
                  "    double w0;             /* [m^2/s^2] */\n"
                  "    double arc_starts[7];  /* s at each arc start [m] */\n"
                  "    double arc_lengths[7]; /* [m] */\n"
                  "    double arc_levels[7];  /* u on each arc [1/s^2] */\n"
                  "    double arc_w[7];       /* w at each arc start [m^2/s^2] */\n"
                  "    double arc_a[7];       /* a at each arc start [m/s^2] */\n"
                  "    double arc_t[8];       /* t at each arc boundary [s] */\n"
                  "    double arc_times[7];   /* time on each arc [s] */\n"
                  "    double a_peak;         /* [m/s^2] */\n"
                  "    double w_peak;         /* [m^2/s^2] */\n"
                  "    double duration_s;     /* [s] (0 when divergent) */\n")
_SIGNATURE = ("int ep_plan_profile(double length_m, double v_max, double a_max, double u_max, "
              "double s0, double w0, ep_profile *out)")


def print_c(model: PlannerModel) -> PlannerCSources:
    """Print the planner as a C99 header and source.

    Parameters
    ----------
    model : PlannerModel
        The description (:func:`planner_model`).

    Returns
    -------
    PlannerCSources
        ``ep_profile.h`` and ``ep_profile.c``: no heap, no recursion, no global state, every
        sqrt and asin argument clamped; builds with ``codegen.build.C_FLAGS``.
    """
    banner = f"/* {_banner(model)}\n   Do not edit: regenerate with codegen.profile_planner. */"
    codes = "\n".join(f"#define EP_PROFILE_{name} {value}" for name, value in ERROR_CODES.items())
    header = f"""{banner}
#ifndef EP_PROFILE_H
#define EP_PROFILE_H

#define EP_PROFILE_N_ARCS 7
{codes}

/* The minimum-time s-domain profile of SPEC eq. 4 (trajgen.profile.Profile's tables). */
typedef struct {{
{_STRUCT_FIELDS}}} ep_profile;

/* Plan L = length_m [m] under v_max [m/s], a_max [m/s^2], u_max [1/s^2] from s0 [m], at rest
   (w0 = 0) or from and to the squared speed w0 [m^2/s^2]. Returns EP_PROFILE_OK, or the code
   of the first refused input with *out zeroed (profile_case -1). */
{_SIGNATURE};

#endif
"""
    names = [n for n in _locals(model) if n not in model.temporaries]
    decl = "\n".join(f"    double {n} = 0.0;" for n in names)
    checks = "\n".join(
        f"    if (!({n} >= {INPUT_MIN!r} && {n} <= {INPUT_MAX!r})) {{\n"
        f"        return ep_refuse(out, EP_PROFILE_{code});\n    }}" for n, code in _INPUTS)
    cases = []
    for k, (case, block) in enumerate(model.cases):
        body = "\n".join(f"        {_statement_c(a, model.temporaries)}" for a in block)
        keyword = "if" if k == 0 else "} else if"
        cases.append(f"    {keyword} (profile_case == {k}) {{ /* case {case} */\n{body}")
    tables = []
    for name, row in model.tables:
        tables += [f"    out->{name}[{i}] = {_c(e)};" for i, e in enumerate(row)]
    tables += [f"    out->{name} = {_c(e)};" for name, e in model.scalars]
    source = f"""{banner}
#include <math.h>
#include "ep_profile.h"

/* max(x, 0), and 0 for a NaN: the argument of every sqrt. */
static double ep_nonneg(double x)
{{
    return x > 0.0 ? x : 0.0;
}}

/* max(x, DIVISOR_MIN), and DIVISOR_MIN for a NaN: every compound divisor. */
static double ep_pos(double x)
{{
    return x > {DIVISOR_MIN!r} ? x : {DIVISOR_MIN!r};
}}

/* The inverse hyperbolic sine of x >= 0 (a negative x or a NaN counts as 0), from sqrt and
   log: log1p(d), d = y + y^2/(1 + sqrt(1 + y^2)), as Goldberg's log(u) d/(u - 1), u = 1 + d. */
static double ep_asinh(double x)
{{
    const double y = ep_nonneg(x);
    const double y2 = y * y;
    const double d = y + y2 / (1.0 + sqrt(y2 + 1.0));
    const double u = 1.0 + d;
    if (!(u > 1.0)) {{
        return d;
    }}
    return log(u) * (d / (u - 1.0));
}}

/* x clamped to [-1, 1], and -1 for a NaN: the argument of every asin. */
static double ep_unit(double x)
{{
    if (x > 1.0) {{
        return 1.0;
    }}
    if (x >= -1.0) {{
        return x;
    }}
    return -1.0;
}}

static int ep_refuse(ep_profile *out, int code)
{{
    int k;
    out->profile_case = -1;
    out->divergent = 0;
    out->s0 = 0.0;
    out->length_m = 0.0;
    out->w0 = 0.0;
    for (k = 0; k < EP_PROFILE_N_ARCS; ++k) {{
        out->arc_starts[k] = 0.0;
        out->arc_lengths[k] = 0.0;
        out->arc_levels[k] = 0.0;
        out->arc_w[k] = 0.0;
        out->arc_a[k] = 0.0;
        out->arc_t[k] = 0.0;
        out->arc_times[k] = 0.0;
    }}
    out->arc_t[EP_PROFILE_N_ARCS] = 0.0;
    out->a_peak = 0.0;
    out->w_peak = 0.0;
    out->duration_s = 0.0;
    return code;
}}

{_SIGNATURE}
{{
    int profile_case = 0;
{decl}
{checks}
    if (!(s0 >= {-S0_MAX!r} && s0 <= {S0_MAX!r})) {{
        return ep_refuse(out, EP_PROFILE_BAD_S0);
    }}
{chr(10).join(f"    {_statement_c(a)}" for a in model.prelude)}
    if (!(w0 == 0.0 || (w0 >= {W0_MIN!r} && w0 <= w_max))) {{
        return ep_refuse(out, EP_PROFILE_BAD_W0);
    }}
    if (fabs(((s0 + length_m) - s0) - length_m) > {LOSES_LENGTH_TOLERANCE!r} * length_m) {{
        return ep_refuse(out, EP_PROFILE_LOSES_LENGTH);
    }}
{chr(10).join(_tree_c(model.case_tree, "    "))}
{chr(10).join(cases)}
    }}
{chr(10).join(f"    {_statement_c(a)}" for a in model.epilogue)}
    out->profile_case = profile_case;
    out->divergent = w0 > 0.0 ? 0 : 1;
    out->s0 = s0;
    out->length_m = length_m;
    out->w0 = w0;
{chr(10).join(tables)}
    return EP_PROFILE_OK;
}}
"""
    cdef = f"typedef struct {{\n{_STRUCT_FIELDS}}} ep_profile;\n{_SIGNATURE};\n"
    return PlannerCSources(prefix="ep_profile", header_name="ep_profile.h", header=header,
                           source=source, cdef=cdef, digest=model.digest())


def print_python(model: PlannerModel) -> str:
    """Print the planner as a Python module (standard library only).

    Parameters
    ----------
    model : PlannerModel
        The description (:func:`planner_model`).

    Returns
    -------
    str
        The module's source: ``plan_profile(length_m, v_max, a_max, u_max, s0, w0)`` returns
        ``(code, profile)``, the profile a dict of the C struct's fields (``case`` a letter,
        ``None`` after an error).
    """
    codes = "\n".join(f"{name} = {value}" for name, value in ERROR_CODES.items())
    checks = "\n".join(f"    if not ({INPUT_MIN!r} <= {n} <= {INPUT_MAX!r}):\n"
                       f"        return {code}, _refused()" for n, code in _INPUTS)
    cases = []
    for k, (case, block) in enumerate(model.cases):
        keyword = "if" if k == 0 else "elif"
        body = "\n".join(f"        {_statement_py(a)}" for a in block)
        cases.append(f"    {keyword} profile_case == {k}:  # case {case}\n{body}")
    tables = [f"        {name!r}: [{', '.join(_py(e) for e in row)}],"
              for name, row in model.tables]
    tables += [f"        {name!r}: {_py(e)}," for name, e in model.scalars]
    return f'''"""{_banner(model)}
Do not edit: regenerate with codegen.profile_planner."""

import math

{codes}
CASES = {CASES!r}
N_ARCS = 7


def _nonneg(x):
    """max(x, 0), and 0 for a NaN: the argument of every sqrt."""
    return x if x > 0.0 else 0.0


def _pos(x):
    """max(x, DIVISOR_MIN), and DIVISOR_MIN for a NaN: every compound divisor."""
    return x if x > {DIVISOR_MIN!r} else {DIVISOR_MIN!r}


def _asinh(x):
    """asinh(x) for x >= 0 (a negative x or a NaN counts as 0) from sqrt and log."""
    y = _nonneg(x)
    y2 = y * y
    d = y + y2 / (1.0 + math.sqrt(y2 + 1.0))
    u = 1.0 + d
    if not u > 1.0:
        return d
    return math.log(u) * (d / (u - 1.0))


def _unit(x):
    """x clamped to [-1, 1], and -1 for a NaN: the argument of every asin."""
    if x > 1.0:
        return 1.0
    if x >= -1.0:
        return x
    return -1.0


def _refused():
    zeros = [0.0] * N_ARCS
    return {{"case": None, "divergent": False, "s0": 0.0, "length_m": 0.0, "w0": 0.0,
            "arc_starts": list(zeros), "arc_lengths": list(zeros), "arc_levels": list(zeros),
            "arc_w": list(zeros), "arc_a": list(zeros), "arc_t": [0.0] * (N_ARCS + 1),
            "arc_times": list(zeros), "a_peak": 0.0, "w_peak": 0.0, "duration_s": 0.0}}


def plan_profile(length_m, v_max, a_max, u_max, s0, w0):
    """The profile of SPEC eq. 4 as (code, tables); see the C header for the arguments."""
{checks}
    if not ({-S0_MAX!r} <= s0 <= {S0_MAX!r}):
        return BAD_S0, _refused()
{chr(10).join(f"    {_statement_py(a)}" for a in model.prelude)}
    if not (w0 == 0.0 or {W0_MIN!r} <= w0 <= w_max):
        return BAD_W0, _refused()
    if abs(((s0 + length_m) - s0) - length_m) > {LOSES_LENGTH_TOLERANCE!r} * length_m:
        return LOSES_LENGTH, _refused()
{chr(10).join(_tree_py(model.case_tree, "    "))}
{chr(10).join(cases)}
{chr(10).join(f"    {_statement_py(a)}" for a in model.epilogue)}
    return OK, {{
        "case": CASES[profile_case], "divergent": not w0 > 0.0, "s0": s0,
        "length_m": length_m, "w0": w0,
{chr(10).join(tables)}
    }}
'''


# --------------------------------------------------------------------------- building

_FIELDS = ("arc_starts", "arc_lengths", "arc_levels", "arc_w", "arc_a", "arc_t", "arc_times")


@dataclass
class CPlanner:
    """The compiled C planner, loaded through cffi (API mode).

    Attributes
    ----------
    ffi : cffi.FFI
        The extension's ffi (``ffi.new("ep_profile *")``).
    lib : object
        The extension's library: ``lib.ep_plan_profile`` and any extra functions built in.
    """

    ffi: Any
    lib: Any

    def plan(self, length_m: float, v_max: float, a_max: float, u_max: float,
             s0: float = 0.0, w0: float = 0.0) -> tuple[int, dict[str, Any]]:
        """Call ``ep_plan_profile`` once and read the struct back.

        Parameters
        ----------
        length_m : float
            Path length L [m].
        v_max, a_max, u_max : float
            Limits [m/s], [m/s^2], [1/s^2].
        s0 : float
            Path start [m].
        w0 : float
            Squared start and stop speed [m^2/s^2]; 0 for rest to rest.

        Returns
        -------
        code : int
            0 planned, else an :data:`ERROR_CODES` value.
        profile : dict
            The struct's fields, as the generated Python returns them.
        """
        out = self.ffi.new("ep_profile *")
        code = int(self.lib.ep_plan_profile(length_m, v_max, a_max, u_max, s0, w0, out))
        record: dict[str, Any] = {
            "case": CASES[out.profile_case] if out.profile_case >= 0 else None,
            "divergent": bool(out.divergent), "s0": out.s0, "length_m": out.length_m,
            "w0": out.w0, "a_peak": out.a_peak, "w_peak": out.w_peak,
            "duration_s": out.duration_s}
        for name in _FIELDS:
            record[name] = list(getattr(out, name))
        return code, record


def build_c_planner(sources: PlannerCSources, folder: Path, *, extra_source: str = "",
                    extra_cdef: str = "") -> CPlanner:
    """Write, compile with ``codegen.build.C_FLAGS`` and load the generated C planner.

    Through ``codegen.build.build_unit``: the generated source alone is compiled with the
    strict flags into an object, and cffi's wrapper (with ``extra_source``, e.g. a benchmark
    loop) links it.

    Parameters
    ----------
    sources : PlannerCSources
        The printed header and source.
    folder : Path
        Where the files and the extension go (created if missing).
    extra_source, extra_cdef : str
        C code added to the wrapper and its declarations for cffi.

    Returns
    -------
    CPlanner
        The loaded planner.

    Raises
    ------
    CodegenError
        No compiler, or the generated C does not build under the strict flags.
    """
    module = f"_ep_profile_{sources.digest[:12]}_{next(_BUILDS)}"
    ffi, lib = build_unit(sources, folder, wrapper_source=extra_source,
                          wrapper_cdef=extra_cdef, module=module)
    return CPlanner(ffi, lib)


_BUILDS = itertools.count()


def load_python_planner(source: str, path: Path) -> Any:
    """Write and import the generated Python planner.

    Parameters
    ----------
    source : str
        The printed module (:func:`print_python`).
    path : Path
        Its file (the folder is created if missing).

    Returns
    -------
    module
        The module; ``module.plan_profile(length_m, v_max, a_max, u_max, s0, w0)``.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(source)
    name = f"_generated_profile_{abs(hash((str(path), source)))}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise CodegenError(f"cannot load the generated module {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
