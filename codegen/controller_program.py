"""The controller's step as a small structured program, printed by both printers.

The step of :mod:`codegen.controller_model` is built here once, as a tree of statements
(:class:`Assign`, :class:`For`, :class:`If`, ...) over expressions; :mod:`codegen.controller_c`
prints it as C99 and :mod:`codegen.controller_py` as Python. Because both print the same
statements and the same expressions (in the same order, with the same parentheses), the two
generated controllers compute the same IEEE operations and agree bit for bit when the C is
built with ``-ffp-contract=off`` (no fused multiply-add).

Expressions are either sympy expressions (the laws of :mod:`trajgen.control` evaluated on
symbols, the bias shape of eq. 7, the profile's arc formula), printed by sympy's
``C99CodePrinter`` and ``PythonCodePrinter``, or short strings in the common subset of the
two languages: names, float literals, ``+ - * /``, calls of ``sqrt sin cos acos expm1 fabs
isfinite``, indexing, comparisons, ``&&`` and ``||``, and ``p->field`` for a struct member
(``p.field`` in Python).

The statements mirror, operation for operation, the reference that they print:
``verification.robot._kernels`` (``fk_all``, ``jacobian``, ``rne``, ``bias_acceleration``),
:func:`trajgen.profile.evaluate`, :func:`trajgen.paths.rotation_vector` and
:func:`trajgen.paths.rotation_about`, and the composition of ``eventplan.controller.law``.
Sums of more than two terms from numpy's matrix products (BLAS) may associate differently:
there the generated code agrees with the reference to rounding, not bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TypeAlias

import sympy as sp
from sympy.codegen.cfunctions import expm1

from codegen.controller_model import N_ARCS, SAFE_STOP_K_V, ControllerModel
from trajgen.control import event_based_law

__all__ = [
    "FLAG_BAD_INPUT", "FLAG_NONFINITE", "FLAG_NONFINITE_OUTPUT", "FLAG_QD_RANGE", "FLAG_Q_RANGE",
    "FLAG_SATURATED", "FLAG_SINGULAR", "FLAG_TARGET_RANGE", "MODE_EVENT", "MODE_HOLD",
    "MODE_REFERENCE", "MODE_TIME",
    "SAFE_STOP_MASK", "Assign", "CallStmt", "Comment", "Decl", "For", "Function", "If", "Param",
    "Program", "RATIO_MIN", "Return", "SetFlag", "Stmt", "Struct", "Table", "step_program",
]

# Modes of the step (the source of the reference).
MODE_EVENT = 0       # eq. 6–7: s measured from the arm, profile v_d(s), a(s) + bias
MODE_REFERENCE = 1   # a reference (s, v, a) given by the caller (common reference, time-based)
MODE_HOLD = 2        # hold a pose at rest (eq. 5 with a constant reference)
MODE_TIME = 3        # eq. 5: the profile planned in time, read t seconds into the step

# Flags of the step's result; any of SAFE_STOP_MASK means the arm is in a safe stop.
FLAG_NONFINITE = 1          # q or qd holds NaN or inf: zero torque
FLAG_Q_RANGE = 2            # a joint angle outside its declared range: brake
FLAG_QD_RANGE = 4           # a joint rate above its declared bound: brake
FLAG_BAD_INPUT = 8          # bad arm index or mode, a reference, pose or step datum not finite
FLAG_SINGULAR = 16          # the Jacobian's LU has a pivot below pivot_min: no task-space law
FLAG_NONFINITE_OUTPUT = 32  # a torque came out non-finite (never in range): set to zero
FLAG_SATURATED = 64         # a torque was clipped at tau_max (not a safe stop)
FLAG_TARGET_RANGE = 128     # the located vision target is NaN, inf or outside its region: brake
SAFE_STOP_MASK = 63 | FLAG_TARGET_RANGE

#: Bound on the joint acceleration the computed torque asks for [rad/s²]: two orders of
#: magnitude past what the PUMA's motors give, so it only bounds the dynamics' inputs.
QDD_MAX_RAD_S2 = 1e4

#: A ratio k_i = l_i / l_max of a synchronised step below this in magnitude is a bad group
#: datum (the advance divides by it); trajgen's action sets give |k_i| >= l_min / l_max.
RATIO_MIN = 1e-9

Expr: TypeAlias = "str | sp.Basic"


@dataclass(frozen=True)
class Decl:
    """A local variable: ``ctype name[shape] = init``."""

    ctype: str
    name: str
    shape: tuple[int, ...] = ()
    init: str | None = None


@dataclass(frozen=True)
class Assign:
    """``target = expr``."""

    target: str
    expr: Expr


@dataclass(frozen=True)
class For:
    """``for var in range(start, stop, step)`` (step +1 or -1)."""

    var: str
    start: int | str
    stop: int | str
    body: tuple[Stmt, ...]
    step: int = 1


@dataclass(frozen=True)
class If:
    """``if cond: body else: orelse``."""

    cond: str
    body: tuple[Stmt, ...]
    orelse: tuple[Stmt, ...] = ()


@dataclass(frozen=True)
class Comment:
    """A one-line comment."""

    text: str


@dataclass(frozen=True)
class SetFlag:
    """``name |= FLAG``: a bit of the step's flags."""

    name: str
    flag: int


@dataclass(frozen=True)
class CallStmt:
    """A call whose result, if any, is discarded (helpers fill arrays in place)."""

    fn: str
    args: tuple[str, ...]
    target: str | None = None


@dataclass(frozen=True)
class Return:
    """``return expr``."""

    expr: str


Stmt = Decl | Assign | For | If | Comment | SetFlag | CallStmt | Return


@dataclass(frozen=True)
class Param:
    """A function parameter: a scalar, an array (in place), or a pointer to a struct."""

    ctype: str
    name: str
    shape: tuple[int, ...] = ()
    const: bool = False
    struct: bool = False


@dataclass(frozen=True)
class Function:
    """A function: ``static`` unless ``exported``; arrays are filled in place."""

    name: str
    ret: str
    params: tuple[Param, ...]
    body: tuple[Stmt, ...]
    doc: str
    exported: bool = False


@dataclass(frozen=True)
class Table:
    """A constant table, indexed by arm first (the arms' constants) or not (the region)."""

    name: str
    values: tuple[object, ...]
    shape: tuple[int, ...]
    doc: str


@dataclass(frozen=True)
class Struct:
    """A struct the caller owns: its fields (type, name, shape) and what it holds."""

    name: str
    fields: tuple[tuple[str, str, tuple[int, ...]], ...]
    doc: str


@dataclass(frozen=True)
class Program:
    """The whole generated unit: constants, structs, tables and functions."""

    constants: tuple[tuple[str, int], ...]
    structs: tuple[Struct, ...]
    tables: tuple[Table, ...]
    functions: tuple[Function, ...]
    n_arms: int
    entry: str = "step"
    notes: tuple[str, ...] = field(default_factory=tuple)


# --------------------------------------------------------------------------- expressions

def lit(x: float) -> str:
    """A float literal both languages read as the same double (repr round-trips)."""
    if not math.isfinite(x):
        raise ValueError(f"literal {x!r} should be finite")
    text = repr(float(x))
    return f"({text})" if text.startswith("-") else text


def _sym(*names: str) -> tuple[sp.Symbol, ...]:
    return tuple(sp.Symbol(n, real=True) for n in names)


A_D, V_D, X_D, V_M, X_M, K_P, K_V = _sym("a_d", "v_d", "x_d", "v_m", "x_m", "k_p", "k_v")
#: Eq. 6 with the bias folded into a_d (eventplan.controller.law adds it to the reference's
#: acceleration): the law of trajgen.control evaluated on symbols, printed by sympy.
LAW = event_based_law(A_D, V_D, X_D, V_M, X_M, K_P, K_V, sp.Integer(0))
DELTA, K0, K1, K2 = _sym("delta", "k0", "k1", "k2")
#: Eq. 7, SPEC's [reconstructed] default shape: k0 sign(D) (1 - exp(-k1 |k2 D|)).
BIAS = K0 * (sp.sign(DELTA) * -expm1(-K1 * sp.Abs(K2 * DELTA)))
SIGMA, U_K, A_K, W_K = _sym("sigma", "u_k", "a_k", "w_k")
#: The profile on one arc (trajgen.profile.evaluate): w = w_k + sigma (2 a_k + u_k sigma).
ARC_W = W_K + SIGMA * (sp.Float(2.0) * A_K + U_K * SIGMA)
ARC_A = U_K * SIGMA + A_K


def _cross(u: str, v: str, i: int) -> str:
    """Component i of u x v for arrays u, v (as _kernels._cross)."""
    j, k = (i + 1) % 3, (i + 2) % 3
    return f"{u}[{j}] * {v}[{k}] - {u}[{k}] * {v}[{j}]"


def _mtv(r: str, v: str, i: int) -> str:
    """Component i of r^T v (as _kernels._mtv)."""
    return f"{r}[0][{i}] * {v}[0] + {r}[1][{i}] * {v}[1] + {r}[2][{i}] * {v}[2]"


def _mv(r: str, v: str, i: int) -> str:
    """Component i of r v (as _kernels._mv)."""
    return f"{r}[{i}][0] * {v}[0] + {r}[{i}][1] * {v}[1] + {r}[{i}][2] * {v}[2]"


def _vec3(target: str, expr: object) -> tuple[Stmt, ...]:
    """target[i] = expr(i) for i = 0, 1, 2 (unrolled)."""
    assert callable(expr)
    return tuple(Assign(f"{target}[{i}]", expr(i)) for i in range(3))


def _p(name: str, shape: tuple[int, ...] = (), ctype: str = "double", const: bool = False
       ) -> Param:
    return Param(ctype, name, shape, const)


# --------------------------------------------------------------------------- helpers

def _rotation_vector() -> Function:
    """trajgen.paths.rotation_vector, its three branches, every argument clamped."""
    body: list[Stmt] = [
        Decl("double", "c", init="0.0"), Decl("double", "angle", init="0.0"),
        Decl("double", "den", init="0.0"), Decl("double", "nrm", init="0.0"),
        Decl("double", "sk", (3,)), Decl("double", "sym", (3, 3)), Decl("double", "ax", (3,)),
        Decl("int", "i", init="0"), Decl("int", "k", init="0"), Decl("int", "j", init="0"),
        Assign("c", "0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0)"),
        If("c < (-1.0)", (Assign("c", "(-1.0)"),)), If("c > 1.0", (Assign("c", "1.0"),)),
        Assign("sk[0]", "r[2][1] - r[1][2]"), Assign("sk[1]", "r[0][2] - r[2][0]"),
        Assign("sk[2]", "r[1][0] - r[0][1]"),
        Assign("angle", "acos(c)"),
        If("angle < 1e-06", _vec3("out", lambda i: f"0.5 * sk[{i}]"), (
            If(f"angle < {lit(math.pi)} - 0.0001", (
                Assign("den", "2.0 * sin(angle)"),
                If("den < 1e-300", (Assign("den", "1e-300"),)),
                *_vec3("out", lambda i: f"sk[{i}] * (angle / den)"),
            ), (
                Comment("near pi: the largest column of ((R + R^T)/2 + I)/2 ~ k k^T"),
                For("i", 0, 3, (For("k", 0, 3, (
                    Assign("sym[i][k]", "0.5 * (0.5 * (r[i][k] + r[k][i]))"),
                    If("i == k", (Assign("sym[i][k]", "0.5 * (0.5 * (r[i][k] + r[k][i]) + 1.0)"),)),
                )),)),
                Assign("j", "0"),
                If("sym[1][1] > sym[0][0]", (Assign("j", "1"),)),
                If("sym[2][2] > sym[j][j]", (Assign("j", "2"),)),
                Assign("den", "sym[j][j]"), If("den < 1e-300", (Assign("den", "1e-300"),)),
                Assign("den", "sqrt(den)"),
                *_vec3("ax", lambda i: f"sym[{i}][j] / den"),
                Comment("|sym_ij| <= sqrt(sym_ii sym_jj) for a rotation: |ax_i| <= 1 (bound kept"),
                Comment("for a matrix that is not one, so that the norm below stays finite)"),
                *(If(f"ax[{i}] > 1.0", (Assign(f"ax[{i}]", "1.0"),)) for i in range(3)),
                *(If(f"ax[{i}] < (-1.0)", (Assign(f"ax[{i}]", "(-1.0)"),)) for i in range(3)),
                If("ax[0] * sk[0] + ax[1] * sk[1] + ax[2] * sk[2] < 0.0",
                   _vec3("ax", lambda i: f"-ax[{i}]")),
                Assign("nrm", "ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]"),
                If("nrm < 1e-300", (Assign("nrm", "1e-300"),)),
                Assign("nrm", "sqrt(nrm)"),
                *_vec3("out", lambda i: f"ax[{i}] / nrm * angle"),
            )),
        )),
    ]
    body += [
        Comment("|out_i| <= angle <= pi for a rotation; the bound 4 (never reached) keeps the"),
        Comment("result finite for a matrix that is not one"),
        *(If(f"out[{i}] > 4.0", (Assign(f"out[{i}]", "4.0"),)) for i in range(3)),
        *(If(f"out[{i}] < (-4.0)", (Assign(f"out[{i}]", "(-4.0)"),)) for i in range(3)),
    ]
    return Function("rotation_vector", "void", (_p("r", (3, 3)), _p("out", (3,))),
                    tuple(body), "The log map of SO(3) (trajgen.paths.rotation_vector).")


def _mul_abt() -> Function:
    """out = a b^T for 3x3 arrays (the rotation error R_d R^T)."""
    return Function("mul_abt", "void", (_p("a", (3, 3)), _p("b", (3, 3)), _p("out", (3, 3))), (
        Decl("int", "i", init="0"), Decl("int", "k", init="0"),
        For("i", 0, 3, (For("k", 0, 3, (
            Assign("out[i][k]", "a[i][0] * b[k][0] + a[i][1] * b[k][1] + a[i][2] * b[k][2]"),)),)),
    ), "out = a b^T (3 x 3).")


def _mul_ab() -> Function:
    """out = a b for 3x3 arrays."""
    return Function("mul_ab", "void", (_p("a", (3, 3)), _p("b", (3, 3)), _p("out", (3, 3))), (
        Decl("int", "i", init="0"), Decl("int", "k", init="0"),
        For("i", 0, 3, (For("k", 0, 3, (
            Assign("out[i][k]", "a[i][0] * b[0][k] + a[i][1] * b[1][k] + a[i][2] * b[2][k]"),)),)),
    ), "out = a b (3 x 3).")


def _rotation_about() -> Function:
    """trajgen.paths.rotation_about for one angle: I + sin K + (1 - cos) K K."""
    return Function("rotation_about", "void", (_p("k", (3,), const=True), _p("angle"),
                                               _p("out", (3, 3))), (
        Decl("double", "sk", (3, 3)), Decl("double", "kk", (3, 3)),
        Decl("double", "sn", init="0.0"), Decl("double", "cs", init="0.0"),
        Decl("int", "i", init="0"), Decl("int", "j", init="0"),
        Assign("sk[0][0]", "0.0"), Assign("sk[0][1]", "-k[2]"), Assign("sk[0][2]", "k[1]"),
        Assign("sk[1][0]", "k[2]"), Assign("sk[1][1]", "0.0"), Assign("sk[1][2]", "-k[0]"),
        Assign("sk[2][0]", "-k[1]"), Assign("sk[2][1]", "k[0]"), Assign("sk[2][2]", "0.0"),
        CallStmt("mul_ab", ("sk", "sk", "kk")),
        Assign("sn", "sin(angle)"), Assign("cs", "1.0 - cos(angle)"),
        For("i", 0, 3, (For("j", 0, 3, (
            Assign("out[i][j]", "sn * sk[i][j]"),
            If("i == j", (Assign("out[i][j]", "1.0 + sn * sk[i][j]"),),
               (Assign("out[i][j]", "0.0 + sn * sk[i][j]"),)),
            Assign("out[i][j]", "out[i][j] + cs * kk[i][j]"),
        )),)),
    ), "Rodrigues' formula (trajgen.paths.rotation_about) for one angle [rad].")


def _profile_state(name: str = "profile_state", table: str = "") -> Function:
    """trajgen.profile.evaluate at one s: out = (v, a), the end state held outside [s0, s_f].

    ``table`` is the prefix of the step data's fields: "" for the s-domain profile of eq. 6,
    "time_" for the profile planned in time (eq. 5).
    """
    c = f"p->{table}"
    return Function(name, "void", (Param("step_data", "p", const=True, struct=True),
                                              _p("s"), _p("out", (2,))), (
        Decl("double", "sigma", init="0.0"), Decl("double", "u_k", init="0.0"),
        Decl("double", "a_k", init="0.0"), Decl("double", "w_k", init="0.0"),
        Decl("double", "w", init="0.0"), Decl("double", "a", init="0.0"),
        Decl("int", "k", init="0"), Decl("int", "kk", init="0"),
        Comment("the last arc that starts at or before s (searchsorted right, minus one)"),
        For("kk", 0, N_ARCS, (If(f"{c}arc_start[kk] <= s", (Assign("k", "kk"),)),)),
        Assign("sigma", f"s - {c}arc_start[k]"),
        If("sigma < 0.0", (Assign("sigma", "0.0"),)),
        If(f"sigma > {c}arc_length[k]", (Assign("sigma", f"{c}arc_length[k]"),)),
        Assign("u_k", f"{c}arc_u[k]"), Assign("a_k", f"{c}arc_a[k]"),
        Assign("w_k", f"{c}arc_w[k]"),
        Assign("w", ARC_W), Assign("a", ARC_A),
        If("w < 0.0", (Assign("w", "0.0"),)),
        If(f"s <= {c}s0 || s >= {c}s0 + {c}length", (
            Assign("a", "0.0"), Assign("w", f"{c}arc_w[0]"),
            If("w < 0.0", (Assign("w", "0.0"),)))),
        Assign("out[0]", "sqrt(w)"), Assign("out[1]", "a"),
    ), "(v_d, a) of the profile at s [m/s, m/s²] (trajgen.profile.evaluate).")


def _time_reference() -> Function:
    """time_reference of eventplan.controller.law: s(t) (trajgen.profile.s_at_time without a
    velocity bias, on the first half mirrored), then the time profile's v and a at s.

    out = (s - s0, v, a); past the duration, the goal at rest.
    """
    c = "p->t_"
    sigma1 = (f"{c}r + 0.5 * (big_a * exp(-x) - big_b * exp(x)) - {c}a_p / u_max")
    body: tuple[Stmt, ...] = (
        Decl("double", "tt", init="0.0"), Decl("double", "tau", init="0.0"),
        Decl("double", "sigma", init="0.0"), Decl("double", "x", init="0.0"),
        Decl("double", "om", init="0.0"), Decl("double", "q_p", init="0.0"),
        Decl("double", "q1", init="0.0"), Decl("double", "q2", init="0.0"),
        Decl("double", "big_a", init="0.0"), Decl("double", "big_b", init="0.0"),
        Decl("double", "den", init="0.0"), Decl("double", "u_max", init="0.0"),
        Decl("double", "w", init="0.0"), Decl("double", "s", init="0.0"),
        Decl("double", "va", (2,)), Decl("int", "second", init="0"),
        If(f"t >= {c}duration", (
            Assign("out[0]", "p->time_length"), Assign("out[1]", "0.0"),
            Assign("out[2]", "0.0"), Return(""))),
        Assign("tt", "t"), If("tt < 0.0", (Assign("tt", "0.0"),)),
        Assign("u_max", f"{c}u_max"), If("u_max < 1e-300", (Assign("u_max", "1e-300"),)),
        Assign("om", "sqrt(u_max)"),
        Assign("w", f"{c}w_peak"), If("w < 0.0", (Assign("w", "0.0"),)),
        Assign("q_p", "sqrt(w)"),
        If(f"tt > {c}mid", (Assign("second", "1"), Assign("tau", f"tt - {c}mid")),
           (Assign("tau", f"{c}mid - tt"),)),
        Comment("the arc the time falls on, from the midpoint backwards"),
        If(f"tau <= {c}hs[3]", (Assign("sigma", f"{c}half - q_p * tau"),), (
            If(f"tau <= {c}hs[2]", (
                Assign("x", f"om * (tau - {c}hs[3])"),
                If(f"x > {lit(0.5 * math.pi)}", (Assign("x", lit(0.5 * math.pi)),)),
                Assign("sigma", f"2.0 * {c}r + {c}h - (q_p / om) * sin(x)"),
            ), (
                If(f"tau <= {c}hs[1]", (
                    Assign("x", f"tau - {c}hs[2]"),
                    Assign("w", f"{c}w2"), If("w < 0.0", (Assign("w", "0.0"),)),
                    Assign("q2", "sqrt(w)"),
                    Assign("sigma", f"{c}r + {c}h - x * (q2 - 0.5 * {c}a_p * x)"),
                ), (
                    Assign("x", f"om * (tau - {c}hs[1])"),
                    Assign("w", f"{c}w1"), If("w < 0.0", (Assign("w", "0.0"),)),
                    Assign("q1", "sqrt(w)"),
                    Assign("big_a", f"q1 / om + {c}a_p / u_max"),
                    Assign("big_b", "0.0"), Assign("den", f"om * q1 + {c}a_p"),
                    If("den > 1e-300", (Assign("big_b", f"{c}w0 / den"),)),
                    Assign("sigma", sigma1),
                    If("isfinite(sigma)", (), (Assign("sigma", "0.0"),)),
                )),
            )),
        )),
        If("sigma < 0.0", (Assign("sigma", "0.0"),)),
        If(f"sigma > {c}half", (Assign("sigma", f"{c}half"),)),
        If("second", (Assign("s", "p->time_s0 + (p->time_length - sigma)"),),
           (Assign("s", "p->time_s0 + sigma"),)),
        CallStmt("time_profile_state", ("p", "s", "va")),
        Assign("out[0]", "s - p->time_s0"), Assign("out[1]", "va[0]"), Assign("out[2]", "va[1]"),
    )
    return Function("time_reference", "void", (Param("step_data", "p", const=True, struct=True),
                                               _p("t"), _p("out", (3,))), body,
                    "The time-based reference (s [m], v [m/s], a [m/s²]) t seconds into the step.")


def _kinematics() -> Function:
    """fk_all, the tool pose, the geometric Jacobian (verification.robot._kernels)."""
    body: tuple[Stmt, ...] = (
        Decl("double", "ca", init="0.0"),
        Decl("double", "sa", init="0.0"), Decl("double", "p0", init="0.0"),
        Decl("double", "p1", init="0.0"), Decl("double", "p2", init="0.0"),
        Decl("double", "z", (3,)), Decl("double", "rel", (3,)),
        Decl("int", "i", init="0"), Decl("int", "j", init="0"), Decl("int", "k", init="0"),
        For("i", 0, 4, (For("k", 0, 4, (Assign("frames[0][i][k]", "T_BASE[arm][i][k]"),)),)),
        For("j", 0, 6, (
            Decl("double", "th", init="q[j] + T_OFFSET[arm][j]"),
            Assign("ct[j]", "cos(th)"), Assign("st[j]", "sin(th)"),
            Decl("double", "c", init="ct[j]"), Decl("double", "s", init="st[j]"),
            Decl("double", "aj", init="T_A[arm][j]"), Decl("double", "dj", init="T_D[arm][j]"),
            Assign("ca", "T_CA[arm][j]"), Assign("sa", "T_SA[arm][j]"),
            For("i", 0, 3, (
                Assign("p0", "frames[j][i][0]"), Assign("p1", "frames[j][i][1]"),
                Assign("p2", "frames[j][i][2]"),
                Assign("frames[j + 1][i][0]", "p0 * c + p1 * s"),
                Assign("frames[j + 1][i][1]", "-p0 * s * ca + p1 * c * ca + p2 * sa"),
                Assign("frames[j + 1][i][2]", "p0 * s * sa - p1 * c * sa + p2 * ca"),
                Assign("frames[j + 1][i][3]",
                       "p0 * aj * c + p1 * aj * s + p2 * dj + frames[j][i][3]"),
            )),
        )),
        Comment("the tool frame: base T06 tool (rows 0-2; row 3 is [0, 0, 0, 1])"),
        For("i", 0, 3, (For("k", 0, 4, (Assign(
            "tool[i][k]", "frames[6][i][0] * T_TOOL[arm][0][k] + frames[6][i][1] * "
            "T_TOOL[arm][1][k] + frames[6][i][2] * T_TOOL[arm][2][k] + frames[6][i][3] * "
            "T_TOOL[arm][3][k]"),)),)),
        *_link_rotations(),
        Comment("column j of J: [z_j x (p - o_j); z_j]"),
        For("j", 0, 6, (
            *_vec3("z", lambda i: f"frames[j][{i}][2]"),
            *_vec3("rel", lambda i: f"tool[{i}][3] - frames[j][{i}][3]"),
            *(Assign(f"jac[{i}][j]", _cross("z", "rel", i)) for i in range(3)),
            *(Assign(f"jac[{3 + i}][j]", f"z[{i}]") for i in range(3)),
        )),
    )
    return Function("kinematics", "void", (
        _p("arm", ctype="int"), _p("q", (6,), const=True), _p("ct", (6,)), _p("st", (6,)),
        _p("frames", (7, 4, 4)), _p("tool", (4, 4)), _p("jac", (6, 6)), _p("rot", (6, 3, 3)),
        _p("pstar", (6, 3))), body,
        "DH frames {0}..{6} (rows 0-2), the tool pose, the geometric Jacobian (world) and the "
        "link rotations R(j-1, j) with the origins p*_j of the dynamics.")


def _link_rotations() -> tuple[Stmt, ...]:
    """rot[j], pstar[j] of _kernels._link_rotations, from ct, st."""
    return (For("j", 0, 6, (
        Assign("ca", "T_CA[arm][j]"), Assign("sa", "T_SA[arm][j]"),
        Assign("rot[j][0][0]", "ct[j]"), Assign("rot[j][0][1]", "-st[j] * ca"),
        Assign("rot[j][0][2]", "st[j] * sa"), Assign("rot[j][1][0]", "st[j]"),
        Assign("rot[j][1][1]", "ct[j] * ca"), Assign("rot[j][1][2]", "-ct[j] * sa"),
        Assign("rot[j][2][0]", "0.0"), Assign("rot[j][2][1]", "sa"), Assign("rot[j][2][2]", "ca"),
        Assign("pstar[j][0]", "T_A[arm][j]"), Assign("pstar[j][1]", "T_D[arm][j] * sa"),
        Assign("pstar[j][2]", "T_D[arm][j] * ca"),
    )),)


def _forward(with_qdd: bool) -> tuple[Stmt, ...]:
    """One joint j of the outward recursion (rne and bias_acceleration of _kernels)."""
    t2 = "wd[2] + qdd[j]" if with_qdd else "wd[2]"
    return (
        Assign("t[0]", "wd[0] + w[1] * qd[j]"), Assign("t[1]", "wd[1] - w[0] * qd[j]"),
        Assign("t[2]", t2),
        *_vec3("wd", lambda i: _mtv("rot[j]", "t", i)),
        Assign("t[0]", "w[0]"), Assign("t[1]", "w[1]"), Assign("t[2]", "w[2] + qd[j]"),
        *_vec3("w", lambda i: _mtv("rot[j]", "t", i)),
        *_vec3("ps", lambda i: f"pstar[j][{i}]"),
        *_vec3("c1", lambda i: _cross("wd", "ps", i)),
        *_vec3("c2", lambda i: _cross("w", "ps", i)),
        *_vec3("c3", lambda i: _cross("w", "c2", i)),
        *_vec3("m3", lambda i: _mtv("rot[j]", "vd", i)),
        *_vec3("vd", lambda i: f"c1[{i}] + c3[{i}] + m3[{i}]"),
    )


_FWD_DECLS: tuple[Stmt, ...] = (
    Decl("double", "w", (3,)), Decl("double", "wd", (3,)), Decl("double", "vd", (3,)),
    Decl("double", "t", (3,)), Decl("double", "ps", (3,)), Decl("double", "c1", (3,)),
    Decl("double", "c2", (3,)), Decl("double", "c3", (3,)), Decl("double", "m3", (3,)),
    Decl("int", "j", init="0"),
)


def _jdot_qd() -> Function:
    """Jdot qd of the tool (kinematics.jacob_dot_qd over _kernels.bias_acceleration)."""
    body: tuple[Stmt, ...] = (
        *_FWD_DECLS, Decl("double", "tp", (3,)), Decl("double", "acc", (3,)),
        *_vec3("w", lambda i: "0.0"), *_vec3("wd", lambda i: "0.0"),
        *_vec3("vd", lambda i: "0.0"),
        For("j", 0, 6, _forward(with_qdd=False)),
        *_vec3("tp", lambda i: f"T_TOOL[arm][{i}][3]"),
        *_vec3("c1", lambda i: _cross("wd", "tp", i)),
        *_vec3("c2", lambda i: _cross("w", "tp", i)),
        *_vec3("c3", lambda i: _cross("w", "c2", i)),
        *_vec3("acc", lambda i: f"vd[{i}] + c1[{i}] + c3[{i}]"),
        *(Assign(f"out[{i}]", f"frames[6][{i}][0] * acc[0] + frames[6][{i}][1] * acc[1] + "
                 f"frames[6][{i}][2] * acc[2]") for i in range(3)),
        *(Assign(f"out[{3 + i}]", f"frames[6][{i}][0] * wd[0] + frames[6][{i}][1] * wd[1] + "
                 f"frames[6][{i}][2] * wd[2]") for i in range(3)),
    )
    return Function("jdot_qd", "void", (
        _p("arm", ctype="int"), _p("rot", (6, 3, 3)), _p("pstar", (6, 3)),
        _p("qd", (6,), const=True), _p("frames", (7, 4, 4)), _p("out", (6,))), body,
        "Jdot qd of the tool [m/s², rad/s²] (world).")


def _rne() -> Function:
    """_kernels.rne with no external wrench; link 6 from the run-time load."""
    body: tuple[Stmt, ...] = (
        *_FWD_DECLS,
        Decl("double", "vh", (3,)), Decl("double", "rj", (3,)), Decl("double", "ij", (3, 3)),
        Decl("double", "iw", (3,)), Decl("double", "iwd", (3,)), Decl("double", "fl", (6, 3)),
        Decl("double", "nl", (6, 3)), Decl("double", "com", (6, 3)), Decl("double", "f", (3,)),
        Decl("double", "nn", (3,)), Decl("double", "arm_", (3,)), Decl("double", "y", (3,)),
        Decl("double", "fj", (3,)),
        Decl("double", "mj", init="0.0"),
        Decl("int", "i", init="0"), Decl("int", "k", init="0"),
        *_vec3("w", lambda i: "0.0"), *_vec3("wd", lambda i: "0.0"),
        *_vec3("vd", lambda i: f"-T_GRAVITY[arm][{i}]"),
        For("j", 0, 6, (
            *_forward(with_qdd=True),
            If("j == 5", (
                Assign("mj", "load->mass"),
                *_vec3("rj", lambda i: f"load->com[{i}]"),
                For("i", 0, 3, (For("k", 0, 3, (Assign("ij[i][k]", "load->inertia[i][k]"),)),)),
            ), (
                Assign("mj", "T_MASS[arm][j]"),
                *_vec3("rj", lambda i: f"T_COM[arm][j][{i}]"),
                For("i", 0, 3, (For("k", 0, 3, (Assign("ij[i][k]", "T_INERTIA[arm][j][i][k]"),)),)),
            )),
            *_vec3("com[j]", lambda i: f"rj[{i}]"),
            *_vec3("c1", lambda i: _cross("wd", "rj", i)),
            *_vec3("c2", lambda i: _cross("w", "rj", i)),
            *_vec3("c3", lambda i: _cross("w", "c2", i)),
            *_vec3("vh", lambda i: f"c1[{i}] + c3[{i}] + vd[{i}]"),
            *_vec3("fl[j]", lambda i: f"mj * vh[{i}]"),
            *_vec3("iwd", lambda i: _mv("ij", "wd", i)),
            *_vec3("iw", lambda i: _mv("ij", "w", i)),
            *_vec3("c1", lambda i: _cross("w", "iw", i)),
            *_vec3("nl[j]", lambda i: f"iwd[{i}] + c1[{i}]"),
        )),
        *_vec3("f", lambda i: "0.0"), *_vec3("nn", lambda i: "0.0"),
        For("j", 5, -1, (
            *_vec3("ps", lambda i: f"pstar[j][{i}]"),
            *_vec3("fj", lambda i: f"fl[j][{i}]"),
            *_vec3("arm_", lambda i: f"ps[{i}] + com[j][{i}]"),
            If("j == 5", (
                *_vec3("c1", lambda i: _cross("ps", "f", i)),
                *_vec3("c2", lambda i: _cross("arm_", "fj", i)),
                *_vec3("nn", lambda i: f"nn[{i}] + c1[{i}] + c2[{i}] + nl[j][{i}]"),
                *_vec3("f", lambda i: f"f[{i}] + fj[{i}]"),
            ), (
                *_vec3("t", lambda i: _mtv("rot[j + 1]", "ps", i)),
                *_vec3("c1", lambda i: _cross("t", "f", i)),
                *_vec3("y", lambda i: f"nn[{i}] + c1[{i}]"),
                *_vec3("m3", lambda i: _mv("rot[j + 1]", "y", i)),
                *_vec3("c2", lambda i: _cross("arm_", "fj", i)),
                *_vec3("nn", lambda i: f"m3[{i}] + c2[{i}] + nl[j][{i}]"),
                *_vec3("m3", lambda i: _mv("rot[j + 1]", "f", i)),
                *_vec3("f", lambda i: f"m3[{i}] + fj[{i}]"),
            )),
            Assign("tau[j]", "nn[0] * rot[j][2][0] + nn[1] * rot[j][2][1] + nn[2] * rot[j][2][2]"
                   " + T_JM_G2[arm][j] * qdd[j]"),
        ), step=-1),
    )
    return Function("rne", "void", (
        _p("arm", ctype="int"), Param("load", "load", const=True, struct=True),
        _p("rot", (6, 3, 3)), _p("pstar", (6, 3)), _p("qd", (6,), const=True),
        _p("qdd", (6,), const=True), _p("tau", (6,))), body,
        "Recursive Newton-Euler inverse dynamics [N m] (verification.robot._kernels.rne).")


def _solve6(pivot_min: float) -> Function:
    """LU with partial pivoting of J qdd = b, unrolled; 1 when a pivot is below pivot_min.

    The printer unrolls the loops (the indices are literals), except the pivot's row, which
    is chosen at run time. Only the columns right of the pivot are swapped and eliminated:
    the multipliers are used at once and never stored.
    """
    body: list[Stmt] = [
        Decl("double", "m", (6, 6)), Decl("double", "x", (6,)), Decl("double", "rcp", (6,)),
        Decl("double", "piv", init="0.0"), Decl("double", "fct", init="0.0"),
        Decl("double", "tmp", init="0.0"), Decl("double", "acc", init="0.0"),
        Decl("int", "i", init="0"), Decl("int", "j", init="0"),
        Decl("int", "best", init="0"), Decl("int", "singular", init="0"),
        For("i", 0, 6, (Assign("x[i]", "b[i]"),
                        For("j", 0, 6, (Assign("m[i][j]", "a[i][j]"),)))),
    ]
    for k in range(6):
        if k < 5:
            body.append(Assign("best", str(k)))
            body += [If(f"fabs(m[{i}][{k}]) > fabs(m[best][{k}])", (Assign("best", str(i)),))
                     for i in range(k + 1, 6)]
            swap: list[Stmt] = []
            for j in range(k, 6):
                swap += [Assign("tmp", f"m[{k}][{j}]"), Assign(f"m[{k}][{j}]", f"m[best][{j}]"),
                         Assign(f"m[best][{j}]", "tmp")]
            swap += [Assign("tmp", f"x[{k}]"), Assign(f"x[{k}]", "x[best]"),
                     Assign("x[best]", "tmp")]
            body.append(If(f"best != {k}", tuple(swap)))
        body += [Assign("piv", f"fabs(m[{k}][{k}])"),
                 If(f"piv < {lit(pivot_min)}", (Assign("singular", "1"),
                                                Assign("piv", lit(pivot_min)))),
                 Comment("one reciprocal per column (as LAPACK's dgetf2 scales by 1 / pivot), of"),
                 Comment("the magnitude, then signed: the same double, division is sign-symmetric"),
                 Assign(f"rcp[{k}]", "1.0 / piv"),
                 If(f"m[{k}][{k}] < 0.0", (Assign(f"rcp[{k}]", f"-rcp[{k}]"),))]
        for i in range(k + 1, 6):
            body.append(Assign("fct", f"m[{i}][{k}] * rcp[{k}]"))
            # partial pivoting: |fct| <= 1 (the bound lets an interval analysis see it too)
            body += [If("fct > 1.0", (Assign("fct", "1.0"),)),
                     If("fct < (-1.0)", (Assign("fct", "(-1.0)"),))]
            body += [Assign(f"m[{i}][{j}]", f"m[{i}][{j}] - fct * m[{k}][{j}]")
                     for j in range(k + 1, 6)]
            body.append(Assign(f"x[{i}]", f"x[{i}] - fct * x[{k}]"))
    for i in range(5, -1, -1):
        body.append(Assign("acc", f"x[{i}]"))
        body += [Assign("acc", f"acc - m[{i}][{j}] * out[{j}]") for j in range(i + 1, 6)]
        body.append(Assign(f"out[{i}]", f"acc * rcp[{i}]"))
    body.append(Return("singular"))
    return Function("solve6", "int", (_p("a", (6, 6)), _p("b", (6,), const=True),
                                       _p("out", (6,))),
                    tuple(body), "Solve a x = b (6 x 6) by LU with partial pivoting; 1 if "
                    "singular.")


def _finite_params() -> Function:
    """1 when every double of the step data is finite."""
    checks: list[str] = ["isfinite(p->s_f)", "isfinite(p->turn_rad_per_m)",
                         "isfinite(p->s0)", "isfinite(p->length)", "isfinite(p->time_s0)",
                         "isfinite(p->time_length)"]
    checks += [f"isfinite(p->t_{g})" for g in ("r", "h", "half", "w0", "w1", "w2", "w_peak",
                                                 "a_p", "u_max", "mid", "duration")]
    checks += [f"isfinite(p->t_hs[{i}])" for i in range(4)]
    checks += [f"isfinite(p->{g})" for g in ("k_p", "k_v", "k_p_rot", "k_v_rot", "k0", "k1",
                                               "k2", "speed_limit")]
    body: list[Stmt] = [Decl("int", "i", init="0"), Decl("int", "j", init="0"),
                        Decl("int", "ok", init="1")]
    body.append(If(" && ".join(checks), (), (Assign("ok", "0"),)))
    body.append(For("i", 0, 3, (
        If("isfinite(p->p0[i]) && isfinite(p->direction[i]) && isfinite(p->axis[i])", (),
           (Assign("ok", "0"),)),
        For("j", 0, 3, (If("isfinite(p->r0[i][j])", (), (Assign("ok", "0"),)),)))))
    body.append(For("i", 0, N_ARCS, (
        If("isfinite(p->arc_start[i]) && isfinite(p->arc_length[i]) && isfinite(p->arc_w[i])"
           " && isfinite(p->arc_a[i]) && isfinite(p->arc_u[i])", (), (Assign("ok", "0"),)),
        If("isfinite(p->time_arc_start[i]) && isfinite(p->time_arc_length[i]) && "
           "isfinite(p->time_arc_w[i]) && isfinite(p->time_arc_a[i]) && "
           "isfinite(p->time_arc_u[i])", (), (Assign("ok", "0"),)),
    )))
    body.append(Return("ok"))
    return Function("finite_params", "int", (Param("step_data", "p", const=True, struct=True),),
                    tuple(body), "1 when every step datum is finite.")


def _law_component(target: str, kp: str, kv: str) -> tuple[Stmt, ...]:
    """target = eq. 6 on one component, from a_d, v_d, x_d, v_m, x_m set just before."""
    return (Assign("k_p", kp), Assign("k_v", kv), Assign(target, LAW))


def _target_check() -> tuple[Stmt, ...]:
    """The vision target's safe stop: TargetRegion.contains, printed.

    The same comparisons as :meth:`codegen.controller_model.TargetRegion.contains` over the
    same bounds (the ``T_TARGET_MIN`` / ``T_TARGET_MAX`` tables): finite, and within the box
    with its faces; a NaN fails every comparison, an infinity the finiteness.
    """
    inside = ("isfinite(inp->target[i]) && T_TARGET_MIN[i] <= inp->target[i] && "
              "inp->target[i] <= T_TARGET_MAX[i]")
    return (
        Comment("the located vision target this step's path was planned from, when given:"),
        Comment("finite and inside its declared region, else a safe stop"),
        If("inp->has_target", (For("i", 0, 3, (
            If(inside, (), (SetFlag("flags", FLAG_TARGET_RANGE),)),)),)),
    )


def _speed_bound() -> tuple[Stmt, ...]:
    """The event mode's bound on eq. 6's velocity reference, printed.

    ``eventplan.controller.law.bounded_velocity_reference`` operation for operation:
    ``vr = V_d + (k_p / k_v)(X_d - X)``, its norm as the square root of the sum of squares
    in index order, and, past ``speed_limit > 0``, ``V_d := vr (speed_limit / |vr|)`` with
    ``X_d := X`` (the position term folded into the velocity reference): ``bounded`` set,
    ``vr`` the bounded reference. The other modes, and a step without a limit (0), keep
    eq. 6 as printed. (A flag rather than copies of V_d and X_d: the copies cost the
    synchronised cycle 0.06 us, bench_codegen.)
    """
    return (
        Assign("bounded", "0"),
        Comment("vr is read only when bounded, which Eva does not relate to its being set"),
        *_vec3("vr", lambda i: "0.0"),
        Comment("event mode with a speed limit: the velocity reference V_d + (k_p/k_v)(X_d"),
        Comment("- X) held within it in norm (law.bounded_velocity_reference)"),
        If(f"inp->mode == {MODE_EVENT} && p->speed_limit > 0.0 && p->k_v > 0.0", (
            *_vec3("vr", lambda i: f"ref_v * lin[{i}] + (p->k_p / p->k_v) * (xd[{i}] - "
                                   f"pos[{i}])"),
            Assign("nrm", "vr[0] * vr[0] + vr[1] * vr[1] + vr[2] * vr[2]"),
            Comment("a sum of squares: >= 0 (the bound is written out for Eva)"),
            If("nrm < 0.0", (Assign("nrm", "0.0"),)),
            Assign("nrm", "sqrt(nrm)"),
            If("nrm > p->speed_limit", (
                Assign("scale", "p->speed_limit / nrm"),
                Comment("a smaller positive double over a larger: <= 1 (written out for"),
                Comment("Eva, which does not relate the two)"),
                If("scale > 1.0", (Assign("scale", "1.0"),)),
                *_vec3("vr", lambda i: f"vr[{i}] * scale"),
                Assign("bounded", "1"),
            )),
        )),
    )


def _step(model: ControllerModel) -> Function:
    """The exported step: validate, kinematics, reference, law, computed torque, saturation."""
    hold = (
        Comment("hold a pose at rest: eq. 5 with a constant reference"),
        For("i", 0, 3, (
            Assign("a_d", "0.0"), Assign("v_d", "0.0"), Assign("x_d", "inp->hold_p[i]"),
            Assign("v_m", "twist[i]"), Assign("x_m", "pos[i]"),
            *_law_component("u[i]", "p->k_p", "p->k_v"),
            For("k", 0, 3, (Assign("rm[i][k]", "inp->hold_r[i][k]"),)),
        )),
        CallStmt("mul_abt", ("rm", "rot", "re")),
        CallStmt("rotation_vector", ("re", "err")),
        For("i", 0, 3, (
            Assign("a_d", "0.0"), Assign("v_d", "0.0"), Assign("x_d", "err[i]"),
            Assign("v_m", "twist[3 + i]"), Assign("x_m", "0.0"),
            *_law_component("u[3 + i]", "p->k_p_rot", "p->k_v_rot"),
        )),
    )
    track = (
        Comment("pose_at(ref_s): the point and the turn at s clipped to [0, s_f] (behind the"),
        Comment("start the reference stays at P0: eventplan.controller.paths.ArmPath.pose_at)"),
        Assign("sp", "ref_s"), If("sp < 0.0", (Assign("sp", "0.0"),)),
        If("sp > p->s_f", (Assign("sp", "p->s_f"),)),
        For("i", 0, 3, (
            Assign("lin[i]", "0.0"), Assign("ang[i]", "0.0"), Assign("xd[i]", "p->p0[i]"),
            If("p->has_segment", (Assign("lin[i]", "p->direction[i]"),
                                  Assign("xd[i]", "p->p0[i] + sp * p->direction[i]"))),
            If(f"inp->mode == {MODE_REFERENCE}", (Assign("xd[i]", "xd[i] + inp->follow[i]"),)),
            If("p->has_turn", (Assign("ang[i]", "p->axis[i] * p->turn_rad_per_m"),)),
            Assign("axis[i]", "p->axis[i]"),
            For("k", 0, 3, (Assign("r0[i][k]", "p->r0[i][k]"), Assign("rd[i][k]", "p->r0[i][k]"))),
        )),
        If("p->has_turn", (CallStmt("rotation_about", ("axis", "sp * p->turn_rad_per_m", "rm")),
                           CallStmt("mul_ab", ("rm", "r0", "rd")))),
        *_speed_bound(),
        Comment("eq. 6 on the position, then on the rotation error rotvec(R_d R^T)"),
        For("i", 0, 3, (
            Assign("a_d", "ref_a * lin[i]"), Assign("v_d", "ref_v * lin[i]"),
            Assign("x_d", "xd[i]"),
            If("bounded", (Assign("v_d", "vr[i]"), Assign("x_d", "pos[i]"))),
            Assign("v_m", "twist[i]"), Assign("x_m", "pos[i]"),
            *_law_component("u[i]", "p->k_p", "p->k_v"),
        )),
        CallStmt("mul_abt", ("rd", "rot", "re")),
        CallStmt("rotation_vector", ("re", "err")),
        For("i", 0, 3, (
            Assign("a_d", "ref_a * ang[i]"), Assign("v_d", "ref_v * ang[i]"),
            Assign("x_d", "err[i]"), Assign("v_m", "twist[3 + i]"), Assign("x_m", "0.0"),
            *_law_component("u[3 + i]", "p->k_p_rot", "p->k_v_rot"),
        )),
    )
    measure = (
        Comment("the action reference measured from the tool: projection on the path"),
        If("p->has_segment", (
            Assign("s", "(pos[0] - p->p0[0]) * p->direction[0] + (pos[1] - p->p0[1]) * "
                   "p->direction[1] + (pos[2] - p->p0[2]) * p->direction[2]"),
        ), (
            For("i", 0, 3, (For("k", 0, 3, (Assign("r0[i][k]", "p->r0[i][k]"),)),)),
            CallStmt("mul_abt", ("rot", "r0", "re")),
            CallStmt("rotation_vector", ("re", "err")),
            Assign("s", "err[0] * p->axis[0] + err[1] * p->axis[1] + err[2] * p->axis[2]"),
        )),
    )
    event_ref = (
        Comment("eq. 6–7: the profile at the measured s (clipped), plus the bias k0 f(s_f - s)"),
        Assign("sp", "s"), If("sp < p->s0", (Assign("sp", "p->s0"),)),
        If("sp > p->s0 + p->length", (Assign("sp", "p->s0 + p->length"),)),
        CallStmt("profile_state", ("p", "sp", "va")),
        Assign("delta", "p->s0 + p->length - s"), Assign("k0", "p->k0"), Assign("k1", "p->k1"),
        Assign("k2", "p->k2"),
        Assign("ref_s", "s"), Assign("ref_v", "va[0]"), Assign("ref_a", BIAS),
        Assign("ref_a", "va[1] + ref_a"),
    )
    brake = (
        Comment("safe stop: brake, zero commanded motion along the path"),
        For("i", 0, 6, (Assign("u[i]", f"{lit(-SAFE_STOP_K_V)} * twist[i]"),)),
    )
    body: tuple[Stmt, ...] = (
        Decl("double", "ct", (6,)), Decl("double", "st", (6,)), Decl("double", "frames", (7, 4, 4)),
        Decl("double", "tool", (4, 4)), Decl("double", "jac", (6, 6)),
        Decl("double", "twist", (6,)), Decl("double", "rot6", (6, 3, 3)),
        Decl("double", "pstar", (6, 3)),
        Decl("double", "pos", (3,)), Decl("double", "rot", (3, 3)), Decl("double", "u", (6,)),
        Decl("double", "rhs", (6,)), Decl("double", "qdd", (6,)), Decl("double", "tau", (6,)),
        Decl("double", "jd", (6,)), Decl("double", "va", (2,)), Decl("double", "tref", (3,)),
        Decl("double", "lin", (3,)), Decl("double", "ang", (3,)), Decl("double", "xd", (3,)),
        Decl("double", "axis", (3,)), Decl("double", "err", (3,)), Decl("double", "r0", (3, 3)),
        Decl("double", "vr", (3,)), Decl("int", "bounded", init="0"),
        Decl("double", "nrm", init="0.0"), Decl("double", "scale", init="0.0"),
        Decl("double", "rd", (3, 3)), Decl("double", "rm", (3, 3)), Decl("double", "re", (3, 3)),
        Decl("double", "s", init="0.0"), Decl("double", "sp", init="0.0"),
        Decl("double", "ref_s", init="0.0"), Decl("double", "ref_v", init="0.0"),
        Decl("double", "ref_a", init="0.0"), Decl("double", "delta", init="0.0"),
        Decl("double", "k0", init="0.0"), Decl("double", "k1", init="0.0"),
        Decl("double", "k2", init="0.0"), Decl("double", "a_d", init="0.0"),
        Decl("double", "v_d", init="0.0"), Decl("double", "x_d", init="0.0"),
        Decl("double", "v_m", init="0.0"), Decl("double", "x_m", init="0.0"),
        Decl("double", "k_p", init="0.0"), Decl("double", "k_v", init="0.0"),
        Decl("int", "i", init="0"), Decl("int", "k", init="0"), Decl("int", "flags", init="0"),
        Decl("int", "brake", init="0"),
        For("i", 0, 6, (Assign("out->tau[i]", "0.0"), Assign("out->u[i]", "0.0"),
                        Assign("out->twist[i]", "0.0"))),
        For("i", 0, 3, (Assign("out->position[i]", "0.0"),)),
        Assign("out->s", "0.0"), Assign("out->ref_s", "0.0"), Assign("out->ref_v", "0.0"),
        Assign("out->ref_a", "0.0"), Assign("out->saturated", "0"),
        If(f"arm < 0 || arm >= {model.n_arms}", (SetFlag("flags", FLAG_BAD_INPUT),
                                                 Assign("out->flags", "flags"),
                                                 Return("flags"))),
        Comment("validate before computing: NaN or inf in the state gives zero torque"),
        For("i", 0, 6, (If("isfinite(inp->q[i]) && isfinite(inp->qd[i])", (),
                           (SetFlag("flags", FLAG_NONFINITE),)),)),
        If("flags != 0", (Assign("out->flags", "flags"), Return("flags"))),
        For("i", 0, 6, (
            If("inp->q[i] < T_Q_MIN[arm][i] || inp->q[i] > T_Q_MAX[arm][i]",
               (SetFlag("flags", FLAG_Q_RANGE),)),
            If("fabs(inp->qd[i]) > T_QD_MAX[arm][i]", (SetFlag("flags", FLAG_QD_RANGE),)),
        )),
        If(f"inp->mode != {MODE_EVENT} && inp->mode != {MODE_REFERENCE} && "
           f"inp->mode != {MODE_HOLD} && inp->mode != {MODE_TIME}",
           (SetFlag("flags", FLAG_BAD_INPUT),)),
        If(f"inp->mode == {MODE_TIME}", (If("p->has_time && isfinite(inp->t_s)", (),
                                            (SetFlag("flags", FLAG_BAD_INPUT),)),)),
        If("finite_params(p) && isfinite(load->mass)", (), (SetFlag("flags", FLAG_BAD_INPUT),)),
        If("p->speed_limit >= 0.0", (), (SetFlag("flags", FLAG_BAD_INPUT),)),
        For("i", 0, 3, (
            If("isfinite(load->com[i])", (), (SetFlag("flags", FLAG_BAD_INPUT),)),
            For("k", 0, 3, (If("isfinite(load->inertia[i][k])", (),
                               (SetFlag("flags", FLAG_BAD_INPUT),)),)),
        )),
        If(f"inp->mode == {MODE_REFERENCE}", (
            If("isfinite(inp->ref_s) && isfinite(inp->ref_v) && isfinite(inp->ref_a)", (),
               (SetFlag("flags", FLAG_BAD_INPUT),)),
            For("i", 0, 3, (If("isfinite(inp->follow[i])", (),
                               (SetFlag("flags", FLAG_BAD_INPUT),)),)),)),
        If(f"inp->mode == {MODE_HOLD}", (For("i", 0, 3, (
            If("isfinite(inp->hold_p[i])", (), (SetFlag("flags", FLAG_BAD_INPUT),)),
            For("k", 0, 3, (If("isfinite(inp->hold_r[i][k])", (),
                               (SetFlag("flags", FLAG_BAD_INPUT),)),)),
        )),)),
        *_target_check(),
        If("flags != 0", (Assign("brake", "1"),)),
        Comment("forward kinematics, Jacobian and twist"),
        CallStmt("kinematics", ("arm", "inp->q", "ct", "st", "frames", "tool", "jac", "rot6",
                                 "pstar")),
        For("i", 0, 6, (Assign("twist[i]", "0.0"), For("k", 0, 6, (
            Assign("twist[i]", "twist[i] + jac[i][k] * inp->qd[k]"),)))),
        For("i", 0, 3, (Assign("pos[i]", "tool[i][3]"),
                        For("k", 0, 3, (Assign("rot[i][k]", "tool[i][k]"),)))),
        If("brake", brake, (
            If(f"inp->mode == {MODE_HOLD}", hold, (
                *measure,
                If(f"inp->mode == {MODE_EVENT}", event_ref, (
                    If(f"inp->mode == {MODE_TIME}", (
                        CallStmt("time_reference", ("p", "inp->t_s", "tref")),
                        Assign("ref_s", "tref[0]"), Assign("ref_v", "tref[1]"),
                        Assign("ref_a", "tref[2]")), (
                        Assign("ref_s", "inp->ref_s"), Assign("ref_v", "inp->ref_v"),
                        Assign("ref_a", "inp->ref_a"))),)),
                *track,
            )),
        )),
        Comment("task-space computed torque: J qdd = u - Jdot qd, then RNE"),
        CallStmt("jdot_qd", ("arm", "rot6", "pstar", "inp->qd", "frames", "jd")),
        For("i", 0, 6, (Assign("rhs[i]", "u[i] - jd[i]"),)),
        If("solve6(jac, rhs, qdd)", (
            SetFlag("flags", FLAG_SINGULAR),
            Comment("no task-space law at a singularity: gravity and velocity terms only"),
            For("i", 0, 6, (Assign("qdd[i]", "0.0"),)),
        )),
        Comment(f"|qdd| <= {QDD_MAX_RAD_S2:g} rad/s^2 (far past what the motors give: the torque"),
        Comment("saturates anyway), so that the dynamics stay finite for any Jacobian"),
        For("i", 0, 6, (
            If(f"qdd[i] > {lit(QDD_MAX_RAD_S2)}", (Assign("qdd[i]", lit(QDD_MAX_RAD_S2)),
                                                  Assign("out->saturated", "1"))),
            If(f"qdd[i] < {lit(-QDD_MAX_RAD_S2)}", (Assign("qdd[i]", lit(-QDD_MAX_RAD_S2)),
                                                   Assign("out->saturated", "1"))),
        )),
        CallStmt("rne", ("arm", "load", "rot6", "pstar", "inp->qd", "qdd", "tau")),
        Comment("saturation at the motors' limits; a non-finite torque is never sent"),
        For("i", 0, 6, (
            Decl("double", "lim", init="T_TAU_MAX[arm][i]"),
            If("isfinite(tau[i])", (), (SetFlag("flags", FLAG_NONFINITE_OUTPUT),
                                        Assign("tau[i]", "0.0"))),
            If("fabs(tau[i]) > lim * (1.0 + 1e-12)", (Assign("out->saturated", "1"),)),
            If("tau[i] > lim", (Assign("tau[i]", "lim"),)),
            If("tau[i] < -lim", (Assign("tau[i]", "-lim"),)),
            Assign("out->tau[i]", "tau[i]"), Assign("out->u[i]", "u[i]"),
            Assign("out->twist[i]", "twist[i]"),
        )),
        If("out->saturated", (SetFlag("flags", FLAG_SATURATED),)),
        For("i", 0, 3, (Assign("out->position[i]", "pos[i]"),)),
        Assign("out->s", "s"), Assign("out->ref_s", "ref_s"), Assign("out->ref_v", "ref_v"),
        Assign("out->ref_a", "ref_a"), Assign("out->flags", "flags"),
        Return("flags"),
    )
    return Function("step", "int", (
        _p("arm", ctype="int"), Param("load", "load", const=True, struct=True),
        Param("step_data", "p", const=True, struct=True),
        Param("inputs", "inp", const=True, struct=True),
        Param("outputs", "out", struct=True)), body,
        "One control cycle of one arm: the torques [N m] and the flags.", exported=True)


def _common_field(at: str, bias_at: str) -> tuple[Stmt, ...]:
    """va = (v_d, a) of the common profile at ``at`` clipped to [s0, s_f], ``b`` = eq. 7 at
    ``bias_at`` (eventplan.controller.sync._field): the step's profile_state and BIAS."""
    return (
        Assign("sp", at), If("sp < g->common.s0", (Assign("sp", "g->common.s0"),)),
        If("sp > g->common.s0 + g->common.length",
           (Assign("sp", "g->common.s0 + g->common.length"),)),
        CallStmt("profile_state", ("&g->common", "sp", "va")),
        Assign("delta", f"g->common.s0 + g->common.length - {bias_at}"),
        Assign("k0", "g->common.k0"), Assign("k1", "g->common.k1"), Assign("k2", "g->common.k2"),
        Assign("b", BIAS),
    )


def _hold_group(flag: str) -> tuple[Stmt, ...]:
    """out = prev (the state held) and return ``flag``."""
    return (
        Assign("out->c", "prev->c"), Assign("out->c_dot", "prev->c_dot"),
        Assign("out->c_ddot", "prev->c_ddot"), Assign("out->capped", "prev->capped"),
        Assign("out->pacer", "prev->pacer"), Assign("out->pacer_s", "prev->pacer_s"),
        Assign("out->pacer_v", "prev->pacer_v"), Assign("out->pacer_a", "prev->pacer_a"),
        Return(flag),
    )


def _advance(model: ControllerModel) -> Function:
    """One cycle of the common reference (eventplan.controller.sync.advance), exported.

    Validate (n, the group data, the state and the measurements: a bad one holds the state
    and returns a flag), the field at c and the integration, s_i / k_i and the slowest arm,
    the cap at its scaled position plus the lead; while capped the pacer's rate (clipped at
    v_max) and its own reference, eq. 6–7 at its scaled position.
    """
    n_max = model.n_arms
    body: tuple[Stmt, ...] = (
        Decl("double", "scaled", (n_max,)), Decl("double", "va", (2,)),
        Decl("double", "sp", init="0.0"), Decl("double", "delta", init="0.0"),
        Decl("double", "k0", init="0.0"), Decl("double", "k1", init="0.0"),
        Decl("double", "k2", init="0.0"), Decl("double", "b", init="0.0"),
        Decl("double", "c", init="0.0"), Decl("double", "c_dot", init="0.0"),
        Decl("double", "c_ddot", init="0.0"), Decl("double", "c_next", init="0.0"),
        Decl("double", "lead", init="0.0"), Decl("double", "k", init="0.0"),
        Decl("int", "i", init="0"), Decl("int", "pacer", init="0"),
        Decl("int", "flags", init="0"),
        Comment("validate before computing: a bad count or datum holds the state"),
        If(f"n < 1 || n > {n_max} || n != g->n", _hold_group(str(FLAG_BAD_INPUT))),
        If("finite_params(&g->common) && isfinite(g->v_max) && isfinite(g->lead) && "
           "isfinite(g->dt)", (), (SetFlag("flags", FLAG_BAD_INPUT),)),
        If("g->v_max > 0.0 && g->lead >= 0.0 && g->dt > 0.0", (),
           (SetFlag("flags", FLAG_BAD_INPUT),)),
        For("i", 0, "n", (
            If(f"isfinite(g->ratio[i]) && fabs(g->ratio[i]) >= {lit(RATIO_MIN)}", (),
               (SetFlag("flags", FLAG_BAD_INPUT),)),
            If("isfinite(progress[i]) && isfinite(rates[i])", (),
               (SetFlag("flags", FLAG_NONFINITE),)),
        )),
        If("isfinite(prev->c) && isfinite(prev->c_dot)", (), (SetFlag("flags", FLAG_NONFINITE),)),
        If("flags != 0", _hold_group("flags")),
        Comment("the field of the common profile at c: c'' = a + k_v (v_d - c') + b"),
        Assign("c", "prev->c"), Assign("c_dot", "prev->c_dot"),
        *_common_field("c", "c"),
        Assign("c_ddot", "va[1] + g->common.k_v * (va[0] - c_dot) + b"),
        Assign("c_dot", "c_dot + c_ddot * g->dt"),
        Assign("c_next", "c + c_dot * g->dt"),
        Comment("each arm on the common scale, s_i / k_i, and the slowest (the first minimum)"),
        For("i", 0, n_max, (Assign("scaled[i]", "0.0"),)),
        For("i", 0, "n", (
            Comment("x / k as x / |k|, then signed: the same double (division is sign-"),
            Comment("symmetric); |k| >= RATIO_MIN was checked, the bound is written out for Eva"),
            Assign("k", "fabs(g->ratio[i])"),
            If(f"k < {lit(RATIO_MIN)}", (Assign("k", lit(RATIO_MIN)),)),
            Assign("scaled[i]", "progress[i] / k"),
            If("g->ratio[i] < 0.0", (Assign("scaled[i]", "-scaled[i]"),)),
        )),
        For("i", 1, "n", (If("scaled[i] < scaled[pacer]", (Assign("pacer", "i"),)),)),
        Assign("lead", "scaled[pacer] + g->lead"),
        If("c_next > lead", (
            Comment("held back by the slowest arm: c at its scaled position plus the lead,"),
            Comment("at its measured rate, no acceleration fed forward; the pacer's own"),
            Comment("reference is eq. 6-7 at its scaled position"),
            Assign("k", "fabs(g->ratio[pacer])"),
            If(f"k < {lit(RATIO_MIN)}", (Assign("k", lit(RATIO_MIN)),)),
            Assign("c_dot", "rates[pacer] / k"),
            If("g->ratio[pacer] < 0.0", (Assign("c_dot", "-c_dot"),)),
            If("c_dot < -g->v_max", (Assign("c_dot", "-g->v_max"),)),
            If("c_dot > g->v_max", (Assign("c_dot", "g->v_max"),)),
            Assign("k", "g->ratio[pacer]"),
            Decl("double", "own", init="scaled[pacer]"),
            *_common_field("own", "own"),
            Assign("out->c", "lead"), Assign("out->c_dot", "c_dot"), Assign("out->c_ddot", "0.0"),
            Assign("out->capped", "1"), Assign("out->pacer", "pacer"),
            Assign("out->pacer_s", "k * own"), Assign("out->pacer_v", "k * va[0]"),
            Assign("out->pacer_a", "k * (va[1] + b)"),
        ), (
            Assign("out->c", "c_next"), Assign("out->c_dot", "c_dot"),
            Assign("out->c_ddot", "c_ddot"), Assign("out->capped", "0"),
            Assign("out->pacer", "(-1)"), Assign("out->pacer_s", "0.0"),
            Assign("out->pacer_v", "0.0"), Assign("out->pacer_a", "0.0"),
        )),
        Return("0"),
    )
    return Function("advance", "int", (
        Param("group_data", "g", const=True, struct=True),
        Param("group_state", "prev", const=True, struct=True),
        _p("progress", (n_max,), const=True), _p("rates", (n_max,), const=True),
        _p("n", ctype="int"), Param("group_state", "out", struct=True)), body,
        "One cycle of a synchronised step's common reference (SPEC 2.4): 0, or the flags "
        "(the state held).", exported=True)


def _group_reference(model: ControllerModel) -> Function:
    """Arm i's reference from the group state (GroupReference.reference), exported."""
    body: tuple[Stmt, ...] = (
        Decl("double", "k", init="0.0"),
        Assign("out[0]", "0.0"), Assign("out[1]", "0.0"), Assign("out[2]", "0.0"),
        If(f"arm < 0 || arm >= {model.n_arms} || arm >= g->n", (Return(str(FLAG_BAD_INPUT)),)),
        If("st->capped && arm == st->pacer", (
            Assign("out[0]", "st->pacer_s"), Assign("out[1]", "st->pacer_v"),
            Assign("out[2]", "st->pacer_a"), Return("0"))),
        Assign("k", "g->ratio[arm]"),
        Assign("out[0]", "k * st->c"), Assign("out[1]", "k * st->c_dot"),
        Assign("out[2]", "k * st->c_ddot"),
        Return("0"),
    )
    return Function("group_reference", "int", (
        Param("group_data", "g", const=True, struct=True),
        Param("group_state", "st", const=True, struct=True), _p("arm", ctype="int"),
        _p("out", (3,))), body,
        "Arm i's reference (s [m], v [m/s], a [m/s^2]) in its path coordinate: k_i c, or the "
        "pacer's own while capped; 0, or FLAG_BAD_INPUT for a bad arm.", exported=True)


def _follow(model: ControllerModel) -> Function:
    """The follow rule's leader and offset (eventplan.controller.sync.follow), exported.

    Validate (n, the previous leader, the thresholds, the errors and the directions: a bad
    one returns a flag with no leader and a zero offset), then the rule: without a leader
    the arm pushed furthest across its path (the first maximum of ``|e_⊥|``) past
    ``engage``; with one, a follower whose push from its shifted point
    (``|(e_i - e_leader)_⊥|``) exceeds the leader's whole error takes over, else the leader
    is let go when its whole error is under ``release``. The offset is the leader's whole
    error.
    """
    n_max = model.n_arms

    def across(value: str, row: str, name: str) -> tuple[Stmt, ...]:
        """``name = |value_⊥|^2`` for ``value(k)`` across arm ``row``'s direction, with
        sync.follow's roundings: the dot product, each component less its part along, the
        squares summed in order."""
        t = [f"directions[3 * {row} + {k}]" for k in range(3)]
        v = [value.format(k=k) for k in range(3)]
        along = " + ".join(f"{v[k]} * {t[k]}" for k in range(3))
        return (Decl("double", "along", init=along),
                Decl("double", "a0", init=f"{v[0]} - along * {t[0]}"),
                Decl("double", "a1", init=f"{v[1]} - along * {t[1]}"),
                Decl("double", "a2", init=f"{v[2]} - along * {t[2]}"),
                Assign(name, "a0 * a0 + a1 * a1 + a2 * a2"))

    whole = " + ".join(f"errors[3 * leader + {k}] * errors[3 * leader + {k}]" for k in range(3))
    body: tuple[Stmt, ...] = (
        Decl("int", "i", init="0"), Decl("int", "k", init="0"),
        Decl("int", "leader", init="0"), Decl("int", "pushed", init="0"),
        Decl("int", "flags", init="0"),
        Assign("out->leader", "(-1)"),
        For("k", 0, 3, (Assign("out->offset[k]", "0.0"),)),
        Comment("validate before computing: a bad count, leader, threshold, error or "
                "direction: no leader"),
        If(f"n < 1 || n > {n_max}", (Return(str(FLAG_BAD_INPUT)),)),
        If("previous < -1 || previous >= n", (Return(str(FLAG_BAD_INPUT)),)),
        If("isfinite(engage) && isfinite(release) && engage >= 0.0 && release >= 0.0", (),
           (SetFlag("flags", FLAG_BAD_INPUT),)),
        For("i", 0, "n", (For("k", 0, 3, (
            If("isfinite(errors[3 * i + k]) && isfinite(directions[3 * i + k])", (),
               (SetFlag("flags", FLAG_NONFINITE),)),)),)),
        If("flags != 0", (Return("flags"),)),
        Assign("leader", "previous"),
        If("leader < 0", (
            Comment("no leader: the arm pushed furthest across its path (the first "
                    "maximum), past engage"),
            Decl("double", "sq", (n_max,)),
            For("i", 0, n_max, (Assign("sq[i]", "0.0"),)),
            For("i", 0, "n", across("errors[3 * i + {k}]", "i", "sq[i]")),
            Assign("pushed", "0"),
            For("i", 1, "n", (If("sq[i] > sq[pushed]", (Assign("pushed", "i"),)),)),
            If("sq[pushed] > engage * engage", (Assign("leader", "pushed"),)),
        ), (
            Comment("the error the leader holds its followers at, |e_leader|^2, and a "
                    "follower's push from its shifted point, |(e_i - e_leader)_perp|^2"),
            Decl("double", "held", init=whole),
            Decl("double", "best", init="0.0"),
            Assign("pushed", "(-1)"),
            For("i", 0, "n", (If("i != leader", (
                Decl("double", "own", init="0.0"),
                *across("(errors[3 * i + {k}] - errors[3 * leader + {k}])", "i", "own"),
                If("pushed < 0 || own > best", (Assign("pushed", "i"), Assign("best", "own"))),
            )),)),
            If("pushed >= 0 && best > held", (Assign("leader", "pushed"),), (
                If("held < release * release", (Assign("leader", "(-1)"),)),)),
        )),
        Assign("out->leader", "leader"),
        If("leader >= 0", (For("k", 0, 3, (
            Assign("out->offset[k]", "errors[3 * leader + k]"),)),)),
        Return("0"),
    )
    return Function("follow", "int", (
        _p("errors", (3 * n_max,), const=True), _p("directions", (3 * n_max,), const=True),
        _p("n", ctype="int"), _p("previous", ctype="int"), _p("engage"), _p("release"),
        Param("follow_state", "out", struct=True)), body,
        "The follow rule of a synchronised step: the leader (-1: none) and the offset its "
        "followers add to their desired points [m, world], from each arm's error X - X_d "
        "(errors[3 i + k], [m]), its path direction (directions[3 i + k], unit or zero) and "
        "the last cycle's leader; 0, or the flags.", exported=True)


def _estimate(model: ControllerModel) -> Function:
    """The progress estimate of a synchronised step (eventplan.controller.sync
    .estimate_progress), exported.

    Validate (n, the gain, the period, the measurements and a started state: a bad one holds
    the state and returns a flag); at the step's first cycle (``prev->started`` 0) the
    measured s; after it the last estimate moved by the trapezoid of the last and this
    cycle's rate, then drawn ``gain`` of the way to the measured s, with sync's roundings
    (``p + 0.5 (r_prev + r) dt``, then ``p + g (s - p)``).
    """
    n_max = model.n_arms
    hold = (Assign("out->started", "prev->started"),
            For("i", 0, n_max, (Assign("out->s[i]", "prev->s[i]"),
                                Assign("out->rate[i]", "prev->rate[i]"))))
    body: tuple[Stmt, ...] = (
        Decl("double", "predicted", init="0.0"), Decl("int", "i", init="0"),
        Decl("int", "flags", init="0"),
        Comment("validate before computing: a bad count or datum holds the state"),
        If(f"n < 1 || n > {n_max}", (*hold, Return(str(FLAG_BAD_INPUT)))),
        If("isfinite(gain) && gain >= 0.0 && gain <= 1.0 && isfinite(dt) && dt > 0.0", (),
           (SetFlag("flags", FLAG_BAD_INPUT),)),
        For("i", 0, "n", (
            If("isfinite(measured[i]) && isfinite(rates[i])", (),
               (SetFlag("flags", FLAG_NONFINITE),)),
            If("prev->started != 0", (
                If("isfinite(prev->s[i]) && isfinite(prev->rate[i])", (),
                   (SetFlag("flags", FLAG_NONFINITE),)),)),
        )),
        If("flags != 0", (*hold, Return("flags"))),
        For("i", 0, n_max, (Assign("out->s[i]", "0.0"), Assign("out->rate[i]", "0.0"))),
        For("i", 0, "n", (
            If("prev->started != 0", (
                Assign("predicted", "prev->s[i] + 0.5 * (prev->rate[i] + rates[i]) * dt"),
                Assign("out->s[i]", "predicted + gain * (measured[i] - predicted)"),
            ), (Assign("out->s[i]", "measured[i]"),)),
            Assign("out->rate[i]", "rates[i]"),
        )),
        Assign("out->started", "1"),
        Return("0"),
    )
    return Function("estimate", "int", (
        _p("measured", (n_max,), const=True), _p("rates", (n_max,), const=True),
        _p("n", ctype="int"), _p("gain"), _p("dt"),
        Param("progress_state", "prev", const=True, struct=True),
        Param("progress_state", "out", struct=True)), body,
        "The progress estimate of a synchronised step from each arm's measured s_i [m] and "
        "rate [m/s], the gain [-] and the period dt [s]: 0, or the flags (the state "
        "held).", exported=True)


def _tables(model: ControllerModel) -> tuple[Table, ...]:
    arms = model.arms

    def per_arm(name: str, get: object, shape: tuple[int, ...], doc: str) -> Table:
        assert callable(get)
        return Table(name, tuple(get(a) for a in arms), (model.n_arms, *shape), doc)

    def cos_alpha(a: object) -> list[float]:
        return [math.cos(x) for x in a.alpha]  # type: ignore[attr-defined]

    def sin_alpha(a: object) -> list[float]:
        return [math.sin(x) for x in a.alpha]  # type: ignore[attr-defined]

    return (
        per_arm("T_A", lambda a: a.a, (6,), "DH a [m]"),
        per_arm("T_D", lambda a: a.d, (6,), "DH d [m]"),
        per_arm("T_CA", cos_alpha, (6,), "cos(DH alpha)"),
        per_arm("T_SA", sin_alpha, (6,), "sin(DH alpha)"),
        per_arm("T_OFFSET", lambda a: a.offset, (6,), "joint offsets [rad]"),
        per_arm("T_MASS", lambda a: a.mass_kg, (6,), "link masses without payload [kg]"),
        per_arm("T_COM", lambda a: a.com_m, (6, 3), "centres of mass in frame {i} [m]"),
        per_arm("T_INERTIA", lambda a: a.inertia_kg_m2, (6, 3, 3),
                "inertias about the centres of mass [kg m^2]"),
        per_arm("T_JM_G2", lambda a: a.jm_g2, (6,), "reflected motor inertia Jm G^2 [kg m^2]"),
        per_arm("T_TAU_MAX", lambda a: a.tau_max_n_m, (6,), "torque limits [N m]"),
        per_arm("T_BASE", lambda a: a.base, (4, 4), "world pose of frame {0}"),
        per_arm("T_TOOL", lambda a: a.tool, (4, 4), "tool frame in frame {6}"),
        per_arm("T_GRAVITY", lambda a: a.gravity_base_m_s2, (3,), "gravity in frame {0} [m/s^2]"),
        per_arm("T_Q_MIN", lambda a: a.q_min_rad, (6,), "declared range: joint minimum [rad]"),
        per_arm("T_Q_MAX", lambda a: a.q_max_rad, (6,), "declared range: joint maximum [rad]"),
        per_arm("T_QD_MAX", lambda a: a.qd_max_rad_s, (6,), "declared bound on |qd| [rad/s]"),
        *_region_tables(model),
    )


#: The bounds printed when a model declares no region: an empty box (min > max), so that no
#: target is inside and a step given one stops (ControllerModel.target_region is None).
_NO_REGION = ((1.0, 1.0, 1.0), (-1.0, -1.0, -1.0))


def _region_tables(model: ControllerModel) -> tuple[Table, ...]:
    region = model.target_region
    lo, hi = _NO_REGION if region is None else (tuple(float(x) for x in region.min_m),
                                                tuple(float(x) for x in region.max_m))
    what = "" if region is not None else " (none declared: an empty box)"
    return (Table("T_TARGET_MIN", lo, (3,), f"declared region of the vision target: "
                  f"minimum [m, world]{what}"),
            Table("T_TARGET_MAX", hi, (3,), f"declared region of the vision target: "
                  f"maximum [m, world]{what}"))


STRUCTS = (
    Struct("load", (("double", "mass", ()), ("double", "com", (3,)),
                    ("double", "inertia", (3, 3))),
           "link 6 with the held workpiece lumped in: mass [kg], centre of mass in frame {6} "
           "[m], inertia about it [kg m^2]"),
    Struct("step_data", (("int", "has_segment", ()), ("double", "p0", (3,)),
                    ("double", "direction", (3,)), ("double", "s_f", ()),
                    ("double", "r0", (3, 3)), ("int", "has_turn", ()), ("double", "axis", (3,)),
                    ("double", "turn_rad_per_m", ()), ("double", "s0", ()),
                    ("double", "length", ()), ("double", "arc_start", (N_ARCS,)),
                    ("double", "arc_length", (N_ARCS,)), ("double", "arc_w", (N_ARCS,)),
                    ("double", "arc_a", (N_ARCS,)), ("double", "arc_u", (N_ARCS,)),
                    ("double", "k_p", ()), ("double", "k_v", ()), ("double", "k_p_rot", ()),
                    ("double", "k_v_rot", ()), ("double", "k0", ()), ("double", "k1", ()),
                    ("double", "k2", ()), ("int", "has_time", ()), ("double", "time_s0", ()),
                    ("double", "time_length", ()), ("double", "time_arc_start", (N_ARCS,)),
                    ("double", "time_arc_length", (N_ARCS,)), ("double", "time_arc_w", (N_ARCS,)),
                    ("double", "time_arc_a", (N_ARCS,)), ("double", "time_arc_u", (N_ARCS,)),
                    ("double", "t_r", ()), ("double", "t_h", ()), ("double", "t_half", ()),
                    ("double", "t_w0", ()), ("double", "t_w1", ()), ("double", "t_w2", ()),
                    ("double", "t_w_peak", ()), ("double", "t_a_p", ()), ("double", "t_u_max", ()),
                    ("double", "t_hs", (4,)), ("double", "t_mid", ()),
                    ("double", "t_duration", ()), ("double", "speed_limit", ())),
           "one event step: path, profile arc tables, gains and bias, the profile planned "
           "in time with its clock, and the event mode's bound on the velocity reference "
           "[m/s] (0: none) (codegen.controller_model.StepData)"),
    Struct("inputs", (("double", "q", (6,)), ("double", "qd", (6,)), ("int", "mode", ()),
                      ("double", "t_s", ()),
                      ("double", "ref_s", ()), ("double", "ref_v", ()), ("double", "ref_a", ()),
                      ("double", "hold_p", (3,)), ("double", "hold_r", (3, 3)),
                      ("int", "has_target", ()), ("double", "target", (3,)),
                      ("double", "follow", (3,))),
           "the measurements [rad, rad/s], the mode, the time since the step began [s] "
           "(MODE_TIME), a given reference [m, m/s, m/s^2] (MODE_REFERENCE) or a pose to hold "
           "(MODE_HOLD), whether the step's path was planned from a located vision "
           "target, with that target [m, world] (checked against T_TARGET_MIN/MAX), and "
           "what MODE_REFERENCE adds to the desired point [m, world] (a follower's offset)"),
    Struct("outputs", (("double", "tau", (6,)), ("double", "u", (6,)), ("double", "twist", (6,)),
                       ("double", "position", (3,)), ("double", "s", ()), ("double", "ref_s", ()),
                       ("double", "ref_v", ()), ("double", "ref_a", ()), ("int", "saturated", ()),
                       ("int", "flags", ())),
           "the torques [N m], the commanded task acceleration, the twist, the tool point, "
           "the measured s and the reference, whether a torque was clipped, the flags"),
)


def _group_structs(n_arms: int) -> tuple[Struct, ...]:
    return (
        Struct("group_data", (("int", "n", ()), ("double", "ratio", (n_arms,)),
                              ("double", "v_max", ()), ("double", "lead", ()),
                              ("double", "dt", ()), ("step_data", "common", ())),
               "a synchronised step's common reference: the arms' count and ratios k_i, the "
               "speed limit [m/s], the lead [m], the period [s], and the common profile with "
               "k_v and the bias in a step_data (codegen.controller_model.GroupData)"),
        Struct("group_state", (("double", "c", ()), ("double", "c_dot", ()),
                               ("double", "c_ddot", ()), ("int", "capped", ()),
                               ("int", "pacer", ()), ("double", "pacer_s", ()),
                               ("double", "pacer_v", ()), ("double", "pacer_a", ())),
               "the common reference between two cycles: c [m], c' [m/s], c'' [m/s^2], whether "
               "capped, the pacer (-1 when not capped) and its own reference [m, m/s, m/s^2]"),
        Struct("follow_state", (("int", "leader", ()), ("double", "offset", (3,))),
               "the follow rule's leader (-1: none) and the offset its followers add to their "
               "desired points [m, world]"),
        Struct("progress_state", (("int", "started", ()), ("double", "s", (n_arms,)),
                                  ("double", "rate", (n_arms,))),
               "the progress estimate between two cycles: whether the step has started (0: "
               "the next estimate is the measured s), each arm's estimated s_i [m] and its "
               "last measured rate [m/s]"),
    )


#: The scalars whose initial value is read (a loop that may not assign them, a flag); every
#: other local is assigned before it is read, and its declaration has no initialiser (an
#: initialiser that is never read is what cppcheck reports as unreadVariable).
_READ_BEFORE_SET = {
    "profile_state": {"k"}, "time_profile_state": {"k"}, "time_reference": {"second"},
    "solve6": {"singular"}, "finite_params": {"ok"},
    "step": {"s", "ref_s", "ref_v", "ref_a", "flags", "brake"},
    "advance": {"flags", "pacer"}, "follow": {"flags"}, "estimate": {"flags"},
}


def _without_dead_inits(fn: Function) -> Function:
    keep = _READ_BEFORE_SET.get(fn.name, set())
    body = tuple(Decl(s.ctype, s.name, s.shape, None) if isinstance(s, Decl) and not s.shape
                 and s.name not in keep and s.init in ("0", "0.0") else s for s in fn.body)
    return replace(fn, body=body)


def step_program(model: ControllerModel) -> Program:
    """The generated unit of a controller description.

    Parameters
    ----------
    model : ControllerModel
        The description.

    Returns
    -------
    Program
        Constants, structs, tables and functions, for :mod:`codegen.controller_c` and
        :mod:`codegen.controller_py`.
    """
    constants = (("N_ARMS", model.n_arms), ("MODE_EVENT", MODE_EVENT),
                 ("MODE_REFERENCE", MODE_REFERENCE), ("MODE_HOLD", MODE_HOLD),
                 ("MODE_TIME", MODE_TIME),
                 ("FLAG_NONFINITE", FLAG_NONFINITE), ("FLAG_Q_RANGE", FLAG_Q_RANGE),
                 ("FLAG_QD_RANGE", FLAG_QD_RANGE), ("FLAG_BAD_INPUT", FLAG_BAD_INPUT),
                 ("FLAG_SINGULAR", FLAG_SINGULAR), ("FLAG_NONFINITE_OUTPUT", FLAG_NONFINITE_OUTPUT),
                 ("FLAG_TARGET_RANGE", FLAG_TARGET_RANGE),
                 ("SAFE_STOP_MASK", SAFE_STOP_MASK), ("FLAG_SATURATED", FLAG_SATURATED))
    functions: tuple[Function, ...] = (
        _mul_ab(), _mul_abt(), _rotation_vector(), _rotation_about(), _profile_state(),
        _profile_state("time_profile_state", "time_"), _time_reference(), _kinematics(),
        _jdot_qd(), _rne(), _solve6(model.pivot_min), _finite_params(), _step(model),
        _advance(model), _group_reference(model), _follow(model), _estimate(model))
    functions = tuple(_without_dead_inits(f) for f in functions)
    return Program(constants=constants, structs=STRUCTS + _group_structs(model.n_arms),
                   tables=_tables(model),
                   functions=functions, n_arms=model.n_arms)
