"""The query language of ``petrikit verify --query``.

A query is ``EF <pred>`` or ``AG <pred>``; a predicate is a boolean combination of linear
comparisons over place ids and integers and of ``fireable(...)`` atoms::

    query      := ('EF' | 'AG') pred
    pred       := conj (('or' | '||') conj)*
    conj       := unary (('and' | '&&') unary)*
    unary      := ('not' | '!') unary | atom
    atom       := 'true' | 'false' | 'fireable' '(' name (',' name)* ')'
                | sum cmp sum | '(' pred ')'
    cmp        := '<=' | '<' | '>=' | '>' | '=' | '==' | '!='
    sum        := term (('+' | '-') term)*
    term       := factor ('*' factor)*        (at most one factor that is not a number)
    factor     := '-' factor | INT | name | '(' sum ')'
    name       := IDENT | "quoted id"

Keywords (``and``, ``or``, ``not``, ``true``, ``false``) are case-insensitive; a place whose
id is a keyword or holds other characters is written in double quotes. The parser is a
small hand-written recursive descent (never ``eval``) and builds the formula AST of
:mod:`petrikit.formula`, the one the MCC formula files are read into too, so evaluation and
the linear DNF (:mod:`petrikit.linear_dnf`) are shared.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from petrikit.errors import QueryError
from petrikit.formula import (
    AllGlobally,
    And,
    BoolConstant,
    Comparison,
    ExistsFinally,
    Fireable,
    IntConstant,
    IntExpr,
    Not,
    Or,
    Scaled,
    StateFormula,
    Sum,
    TokenCount,
)
from petrikit.limits import MAX_TOKENS
from petrikit.net import PetriNet

_TOKEN = re.compile(r"""
    (?P<space>\s+)
  | (?P<int>[0-9]+)
  | (?P<name>[A-Za-z_][A-Za-z0-9_.]*)
  | (?P<quoted>"[^"]*")
  | (?P<op><=|>=|==|!=|&&|\|\||[<>=!+\-*(),])
""", re.VERBOSE)
_KEYWORDS = {"and", "or", "not", "true", "false"}
_COMPARISON = {"<=": "<=", "<": "<", ">=": ">=", ">": ">", "=": "=", "==": "=", "!=": "!="}


@dataclass(frozen=True)
class _Token:
    kind: str  # 'int', 'name', 'op', 'kw', 'end'
    text: str
    column: int  # 1-based

    def describe(self) -> str:
        return "end of input" if self.kind == "end" else f"'{self.text}'"


class _Fail(Exception):
    def __init__(self, column: int, message: str) -> None:
        super().__init__(message)
        self.column = column
        self.message = message


def _tokenize(text: str) -> list[_Token]:
    tokens, pos = [], 0
    while pos < len(text):
        match = _TOKEN.match(text, pos)
        if match is None:
            raise _Fail(pos + 1, f"unexpected character '{text[pos]}'")
        kind = match.lastgroup or ""
        value = match.group()
        if kind == "name" and value.lower() in _KEYWORDS:
            tokens.append(_Token("kw", value.lower(), pos + 1))
        elif kind == "quoted":
            if len(value) == 2:
                raise _Fail(pos + 1, "empty quoted name")
            tokens.append(_Token("name", value[1:-1], pos + 1))
        elif kind != "space":
            tokens.append(_Token(kind, value, pos + 1))
        pos = match.end()
    tokens.append(_Token("end", "", len(text) + 1))
    return tokens


MAX_NESTING = 100
"""Deepest nesting a query may have: open parentheses plus a run of prefix operators
(``not``, ``!``, unary ``-``). The parser recurses; past this it answers a clean error."""


def _check_nesting(tokens: list[_Token]) -> None:
    depth, prefix = 0, 0
    for token in tokens:
        if token.kind == "op" and token.text == "(":
            depth += 1
        elif token.kind == "op" and token.text == ")":
            depth = max(0, depth - 1)
        if token.kind == "kw" and token.text == "not" or token.kind == "op" and token.text in (
                "!", "-"):
            prefix += 1
        elif not (token.kind == "op" and token.text == "("):
            prefix = 0
        if depth + prefix > MAX_NESTING:
            raise _Fail(token.column, f"nested more than {MAX_NESTING} levels deep")


class _Parser:
    def __init__(self, text: str, net: PetriNet | None) -> None:
        self.tokens = _tokenize(text)
        _check_nesting(self.tokens)
        self.pos = 0
        self.net = net

    # -- token helpers ----------------------------------------------------
    def peek(self) -> _Token:
        return self.tokens[self.pos]

    def advance(self) -> _Token:
        token = self.tokens[self.pos]
        self.pos += 1
        return token

    def at(self, *texts: str) -> bool:
        token = self.peek()
        return token.kind in ("op", "kw") and token.text in texts

    def expect(self, text: str) -> _Token:
        if not self.at(text):
            self.fail(f"'{text}'")
        return self.advance()

    def fail(self, expected: str):
        token = self.peek()
        raise _Fail(token.column, f"expected {expected} but found {token.describe()}")

    # -- grammar ----------------------------------------------------------
    def query(self) -> ExistsFinally | AllGlobally:
        token = self.peek()
        if token.kind != "name" or token.text not in ("EF", "AG"):
            self.fail("'EF' or 'AG'")
        self.advance()
        body = self.predicate()
        self.finish()
        return ExistsFinally(body) if token.text == "EF" else AllGlobally(body)

    def finish(self) -> None:
        if self.peek().kind != "end":
            self.fail("'and', 'or' or end of input")

    def predicate(self) -> StateFormula:
        operands = [self.conjunction()]
        while self.at("or", "||"):
            self.advance()
            operands.append(self.conjunction())
        return operands[0] if len(operands) == 1 else Or(tuple(operands))

    def conjunction(self) -> StateFormula:
        operands = [self.unary()]
        while self.at("and", "&&"):
            self.advance()
            operands.append(self.unary())
        return operands[0] if len(operands) == 1 else And(tuple(operands))

    def unary(self) -> StateFormula:
        if self.at("not", "!"):
            self.advance()
            return Not(self.unary())
        return self.atom()

    def atom(self) -> StateFormula:
        token = self.peek()
        if token.kind == "kw" and token.text in ("true", "false"):
            self.advance()
            return BoolConstant(token.text == "true")
        if token.kind == "name" and token.text == "fireable" and self.tokens[self.pos + 1].text \
                == "(" and self.tokens[self.pos + 1].kind == "op":
            return self.fireable()
        if self.at("("):
            # '(' opens either a parenthesised predicate or a parenthesised sum; try the
            # comparison first and keep the error that got further.
            start = self.pos
            try:
                return self.comparison()
            except _Fail as as_sum:
                self.pos = start
                try:
                    self.advance()
                    inner = self.predicate()
                    self.expect(")")
                    return inner
                except _Fail as as_predicate:
                    raise max(as_sum, as_predicate, key=lambda e: e.column) from None
        return self.comparison()

    def fireable(self) -> Fireable:
        self.advance()
        self.expect("(")
        names = [self.name("transition")]
        while self.at(","):
            self.advance()
            names.append(self.name("transition"))
        self.expect(")")
        return Fireable(tuple(names))

    def name(self, kind: str) -> str:
        token = self.peek()
        if token.kind != "name":
            self.fail(f"a {kind} id")
        self.advance()
        if self.net is not None:
            table = self.net._place_index if kind == "place" else self.net._transition_index
            if token.text not in table:
                raise _Fail(token.column, f"unknown {kind} '{token.text}' in net "
                                          f"'{self.net.name}'")
        return token.text

    def comparison(self) -> Comparison:
        left = self.sum()
        token = self.peek()
        if not (token.kind == "op" and token.text in _COMPARISON):
            self.fail("a comparison (<=, <, >=, >, =, !=)")
        self.advance()
        right = self.sum()
        return Comparison(left, _COMPARISON[token.text], right)

    def sum(self) -> IntExpr:
        terms = [self.term()]
        while self.at("+", "-"):
            sign = 1 if self.advance().text == "+" else -1
            terms.append(_scale(sign, self.term()))
        return terms[0] if len(terms) == 1 else Sum(tuple(terms))

    def term(self) -> IntExpr:
        start = self.peek()
        result = self.factor()
        while self.at("*"):
            self.advance()
            factor_token = self.peek()
            factor = self.factor()
            if isinstance(result, IntConstant):
                result = _scale(result.value, factor)
            elif isinstance(factor, IntConstant):
                result = _scale(factor.value, result)
            else:
                raise _Fail(factor_token.column, "a product of two place expressions is not "
                            f"linear (the term starting at column {start.column})")
            if _magnitude(result) > MAX_TOKENS:
                raise _Fail(start.column, f"the term's coefficient exceeds {MAX_TOKENS} (2**62)")
        return result

    def factor(self) -> IntExpr:
        token = self.peek()
        if self.at("-"):
            self.advance()
            return _scale(-1, self.factor())
        if token.kind == "int":
            if len(token.text) > 19 or int(token.text) > MAX_TOKENS:
                raise _Fail(token.column, f"integer {token.text[:30]} exceeds {MAX_TOKENS} "
                            "(2**62)")
            self.advance()
            return IntConstant(int(token.text))
        if token.kind == "name":
            return TokenCount((self.name("place"),))
        if self.at("("):
            self.advance()
            inner = self.sum()
            self.expect(")")
            return inner
        return self.fail("a number, a place id or '('")


def _magnitude(expr: IntExpr) -> int:
    """The largest factor a term multiplies a place's tokens by (or its constant)."""
    if isinstance(expr, IntConstant):
        return abs(expr.value)
    if isinstance(expr, Scaled):
        return abs(expr.coefficient) * _magnitude(expr.operand)
    if isinstance(expr, Sum):
        return max((_magnitude(e) for e in expr.operands), default=0)
    return 1


def _scale(coefficient: int, expr: IntExpr) -> IntExpr:
    if coefficient == 1:
        return expr
    if isinstance(expr, IntConstant):
        return IntConstant(coefficient * expr.value)
    return Scaled(coefficient, expr)


def _shown(text: str) -> str:
    """The query as an error message quotes it: at most 80 characters."""
    return text if len(text) <= 80 else text[:77] + "..."


def _run(text: str, net: PetriNet | None, rule: str):
    try:
        parser = _Parser(text, net)
        if rule == "query":
            return parser.query()
        result = parser.predicate()
        parser.finish()
        return result
    except _Fail as err:
        raise QueryError(f"query '{_shown(text)}': column {err.column}: {err.message}") from None
    except RecursionError:  # a nesting the depth check did not foresee
        raise QueryError(f"query '{_shown(text)}': nested too deeply") from None


def parse_query(text: str, net: PetriNet | None = None) -> ExistsFinally | AllGlobally:
    """Parse ``EF <pred>`` or ``AG <pred>``.

    Parameters
    ----------
    text : str
        The query, e.g. ``'AG P0 + P1 = 1'`` or ``'EF P6 >= 1 and P2 = 0'``.
    net : PetriNet, optional
        When given, every place and transition the query names must exist in it.

    Returns
    -------
    ExistsFinally or AllGlobally
        The same path-formula nodes the MCC files parse into.

    Raises
    ------
    QueryError
        Naming the column and the unexpected token, or the unknown place or transition.

    Examples
    --------
    >>> parse_query("EF P1 + 2*P3 < 4")
    ExistsFinally(formula=Comparison(left=Sum(operands=(TokenCount(places=('P1',)), \
Scaled(coefficient=2, operand=TokenCount(places=('P3',))))), op='<', \
right=IntConstant(value=4)))
    >>> parse_query("AG not fireable(t3)").formula
    Not(operand=Fireable(transitions=('t3',)))
    """
    return _run(text, net, "query")


def parse_predicate(text: str, net: PetriNet | None = None) -> StateFormula:
    """Parse a state predicate without EF/AG (e.g. ``'P1 <= 1 or fireable(t)'``).

    Parameters
    ----------
    text : str
    net : PetriNet, optional
        When given, every name is checked against the net.

    Returns
    -------
    StateFormula

    Raises
    ------
    QueryError
        As :func:`parse_query`.
    """
    return _run(text, net, "predicate")


# -- printing -------------------------------------------------------------------------
_PLAIN_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_.]*")


def _name(name: str) -> str:
    if _PLAIN_NAME.fullmatch(name) and name.lower() not in _KEYWORDS:
        return name
    if '"' in name or not name:
        raise QueryError(f"id {name!r} cannot be written in the query language")
    return f'"{name}"'


def _format_int(expr: IntExpr) -> str:
    if isinstance(expr, IntConstant):
        return str(expr.value)
    if isinstance(expr, TokenCount):
        names = [_name(p) for p in expr.places]
        return names[0] if len(names) == 1 else "(" + " + ".join(names) + ")"
    if isinstance(expr, Sum):
        return "(" + " + ".join(_format_int(op) for op in expr.operands) + ")" \
            if expr.operands else "0"
    if isinstance(expr, Scaled):
        return f"{expr.coefficient}*{_format_int(expr.operand)}"
    raise QueryError(f"not an integer expression: {expr!r}")


def _format_side(expr: IntExpr) -> str:
    """A comparison side: sums bind tighter than comparisons, so no outer parentheses."""
    text = _format_int(expr)
    if isinstance(expr, (Sum, TokenCount)) and text.startswith("("):
        return text[1:-1]
    return text


def format_predicate(formula: StateFormula) -> str:
    """Write a state formula (from a query or an MCC file) in the query language.

    ``parse_predicate(format_predicate(f))`` is equivalent to ``f`` on every marking.

    Parameters
    ----------
    formula : StateFormula

    Returns
    -------
    str

    Raises
    ------
    QueryError
        If an id holds a double quote and so cannot be written.

    Examples
    --------
    >>> format_predicate(parse_predicate("not (P1 + 2*P3 < 4 or fireable(t))"))
    'not (P1 + 2*P3 < 4 or fireable(t))'
    """
    return _format(formula, top=True)


def _format(formula: StateFormula, top: bool = False) -> str:
    if isinstance(formula, BoolConstant):
        return "true" if formula.value else "false"
    if isinstance(formula, Comparison):
        left, right = _format_side(formula.left), _format_side(formula.right)
        return f"{left} {formula.op} {right}"
    if isinstance(formula, Fireable):
        return "fireable(" + ", ".join(_name(t) for t in formula.transitions) + ")"
    if isinstance(formula, Not):
        return "not " + _format(formula.operand)
    if isinstance(formula, (And, Or)):
        if not formula.operands:
            return "true" if isinstance(formula, And) else "false"
        word = " and " if isinstance(formula, And) else " or "
        text = word.join(_format(op) for op in formula.operands)
        return text if top or len(formula.operands) == 1 else f"({text})"
    raise QueryError(f"not a state formula: {formula!r}")


def format_query(formula: ExistsFinally | AllGlobally) -> str:
    """Write an EF/AG formula in the query language (see :func:`format_predicate`).

    Parameters
    ----------
    formula : ExistsFinally or AllGlobally

    Returns
    -------
    str
    """
    kind = "EF" if isinstance(formula, ExistsFinally) else "AG"
    return f"{kind} {format_predicate(formula.formula)}"
