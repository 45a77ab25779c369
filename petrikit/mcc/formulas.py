"""MCC examination formula files: reading the contest's XML into the formula AST.

The Model Checking Contest ships its UpperBounds, ReachabilityCardinality and
ReachabilityFireability formulas as XML (``<property-set>`` of ``<property>``, namespace
``http://mcc.lip6.fr/``). Each ``<property>`` becomes a :class:`Property` whose formula is
a path formula of :mod:`petrikit.formula` (evaluation and the linear DNF live there and in
:mod:`petrikit.linear_dnf`). See docs/pnml_and_queries.md.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import Element, ParseError, TreeBuilder
from xml.parsers import expat

from defusedxml import DefusedXmlException
from defusedxml.ElementTree import DefusedXMLParser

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
    PathFormula,
    PlaceBound,
    StateFormula,
    TokenCount,
)
from petrikit.limits import MAX_TOKENS

MCC_NAMESPACE = "http://mcc.lip6.fr/"
EXAMINATION_FILES = {
    "UpperBounds": "UpperBounds.xml",
    "ReachabilityCardinality": "ReachabilityCardinality.xml",
    "ReachabilityFireability": "ReachabilityFireability.xml",
}



@dataclass(frozen=True)
class Property:
    """One ``<property>`` of an MCC examination file.

    Parameters
    ----------
    id : str
        The property id, as the oracle and the answer lines name it.
    formula : ExistsFinally, AllGlobally or PlaceBound
    description : str
    """

    id: str
    formula: PathFormula | None
    description: str = ""
    error: str = ""
    """Why the formula could not be read (file, line, element); ``formula`` is then None
    and the examination answers CANNOT_COMPUTE for this property alone."""

    @property
    def kind(self) -> str:
        """``'EF'``, ``'AG'``, ``'UB'`` (place bound) or ``'?'`` (unreadable)."""
        if self.formula is None:
            return "?"
        if isinstance(self.formula, ExistsFinally):
            return "EF"
        if isinstance(self.formula, AllGlobally):
            return "AG"
        return "UB"

    @property
    def state_formula(self) -> StateFormula | None:
        """The φ of EF φ / AG φ; None for a place bound."""
        if self.formula is None or isinstance(self.formula, PlaceBound):
            return None
        return self.formula.formula

    @property
    def bound_places(self) -> tuple[str, ...] | None:
        """The places of a place bound; None for EF/AG."""
        return self.formula.places if isinstance(self.formula, PlaceBound) else None


class _Failure(Exception):
    """A bad element: its message and the element, for the line number."""

    def __init__(self, message: str, element: Element | None) -> None:
        super().__init__(message)
        self.message = message
        self.element = element


class _LineBuilder(TreeBuilder):
    """A tree builder that files each element with the line it starts on."""

    def __init__(self) -> None:
        super().__init__()
        self.lines: dict[int, int] = {}
        self.parser: expat.XMLParserType | None = None

    def start(self, tag: str, attrs: dict[str, str]) -> Element:
        element = super().start(tag, attrs)
        if self.parser is not None:
            self.lines[id(element)] = self.parser.CurrentLineNumber
        return element


_INTEGER = re.compile(r"-?[0-9]+")  # ASCII digits only: int() would take any Unicode digit

MAX_FORMULA_DEPTH = 100
"""Deepest nesting of formula elements read (the reader recurses)."""



# -- parsing the MCC XML -----------------------------------------------------------------
def read_properties(path: str | Path, strict: bool = True) -> tuple[Property, ...]:
    """Read an MCC examination file (UpperBounds.xml, Reachability*.xml).

    Parameters
    ----------
    path : str or Path
    strict : bool
        As :func:`parse_properties`.

    Returns
    -------
    tuple of Property
        In file order.

    Raises
    ------
    QueryError
        If the file cannot be read, is not well-formed or declares entities, or holds a
        construct outside the MCC reachability and bound grammar.
    """
    source = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as err:
        raise QueryError(f"{source}: cannot read the file: {err.strerror or err}") from None
    return parse_properties(data, source, strict)


def read_examination(model_dir: str | Path, examination: str) -> tuple[Property, ...]:
    """Read the formulas of one formula examination from an MCC model folder.

    Parameters
    ----------
    model_dir : str or Path
        The folder holding ``model.pnml`` and the examination files.
    examination : str
        ``'UpperBounds'``, ``'ReachabilityCardinality'`` or ``'ReachabilityFireability'``.

    Returns
    -------
    tuple of Property

    Raises
    ------
    QueryError
        If the examination has no formula file, or as :func:`read_properties`.
    """
    try:
        name = EXAMINATION_FILES[examination]
    except KeyError:
        raise QueryError(
            f"examination '{examination}' has no formula file; expected one of "
            f"{', '.join(EXAMINATION_FILES)}"
        ) from None
    return read_properties(Path(model_dir) / name)


def parse_properties(data: bytes | str, source: str = "<input>",
                     strict: bool = True) -> tuple[Property, ...]:
    """Parse the text of an MCC examination file into properties.

    Parameters
    ----------
    data : bytes or str
        The XML text.
    source : str
        The file name used in error messages.
    strict : bool
        Raise on the first bad formula (default); with False a bad formula gives a
        :class:`Property` whose ``error`` says why, and the others are read.

    Returns
    -------
    tuple of Property
        In document order.

    Raises
    ------
    QueryError
        As :func:`read_properties`.

    Examples
    --------
    >>> props = parse_properties('''<property-set xmlns="http://mcc.lip6.fr/"><property>
    ...   <id>x-00</id><description>d</description><formula><exists-path><finally>
    ...   <integer-le><integer-constant>2</integer-constant>
    ...   <tokens-count><place>p</place></tokens-count></integer-le>
    ...   </finally></exists-path></formula></property></property-set>''')
    >>> props[0].kind, props[0].state_formula
    ('EF', Comparison(left=IntConstant(value=2), op='<=', right=TokenCount(places=('p',))))
    """
    builder = _LineBuilder()
    parser = DefusedXMLParser(target=builder, forbid_dtd=False)
    builder.parser = parser.parser
    try:
        parser.feed(data)
        root = parser.close()
    except ParseError as err:
        line, column = getattr(err, "position", (None, None))
        reason = expat.ErrorString(err.code) if getattr(err, "code", None) else "parse error"
        raise QueryError(f"{source}:{line}: malformed XML: {reason} (column {column})") from None
    except DefusedXmlException as err:
        raise QueryError(
            f"{source}:{parser.parser.CurrentLineNumber}: XML entity declarations and "
            f"external entities are refused ({type(err).__name__})") from None

    def where(element: Element | None) -> str:
        line = builder.lines.get(id(element)) if element is not None else None
        return f"{source}:{line}" if line is not None else source

    if _local(root) != "property-set":
        raise QueryError(f"{where(root)}: root element is <{_local(root)}>, expected "
                         "<property-set>")
    properties = []
    for element in root:
        if _local(element) != "property":
            raise QueryError(f"{where(element)}: unexpected <{_local(element)}> in "
                             "<property-set>")
        fields = {_local(child): child for child in element}
        prop_id = _text(fields["id"]) if "id" in fields else ""
        if not prop_id:
            raise QueryError(f"{where(element)}: a <property> has no <id>")
        description = _text(fields["description"]) if "description" in fields else ""
        try:
            properties.append(Property(prop_id, _formula(fields.get("formula"), element),
                                       description))
        except _Failure as err:
            message = f"{where(err.element)}: property '{prop_id}': {err.message}"
            if strict:
                raise QueryError(message) from None
            properties.append(Property(prop_id, None, description, message))
    return tuple(properties)


def _formula(formula: Element | None, owner: Element) -> PathFormula:
    if formula is None or len(formula) != 1:
        raise _Failure("<formula> must hold exactly one element",
                       owner if formula is None else formula)
    try:
        return _path_formula(formula[0])
    except RecursionError:
        raise _Failure(f"the formula is nested more than {MAX_FORMULA_DEPTH} levels deep",
                       formula) from None


def _local(element: Element) -> str:
    return element.tag.rpartition("}")[2]


def _text(element: Element) -> str:
    return (element.text or "").strip()


def _children(element: Element, count: int | None = None) -> list[Element]:
    children = list(element)
    if count is not None and len(children) != count:
        raise _Failure(f"<{_local(element)}> takes {count} operand(s), found {len(children)}",
                       element)
    return children


def _path_formula(element: Element) -> PathFormula:
    tag = _local(element)
    if tag == "place-bound":
        return PlaceBound(_names(element, "place"))
    wanted: dict[str, tuple[str, type[ExistsFinally] | type[AllGlobally]]] = {
        "exists-path": ("finally", ExistsFinally), "all-paths": ("globally", AllGlobally)}
    if tag in wanted:
        inner_tag, node = wanted[tag]
        (inner,) = _children(element, 1)
        if _local(inner) != inner_tag:
            raise _Failure(f"<{tag}><{_local(inner)}> is not a reachability formula; only EF "
                           "(exists-path/finally) and AG (all-paths/globally) are supported",
                           inner)
        (body,) = _children(inner, 1)
        return node(_state_formula(body, 0))
    raise _Failure(f"unsupported formula <{tag}>; expected <exists-path>, <all-paths> or "
                   "<place-bound>", element)


def _names(element: Element, child_tag: str) -> tuple[str, ...]:
    names = []
    for child in element:
        if _local(child) != child_tag or not _text(child):
            raise _Failure(f"<{_local(element)}> holds <{_local(child)}>, expected non-empty "
                           f"<{child_tag}> elements", child)
        names.append(_text(child))
    if not names:
        raise _Failure(f"<{_local(element)}> names no {child_tag}", element)
    return tuple(names)


def _state_formula(element: Element, depth: int) -> StateFormula:
    tag = _local(element)
    if depth > MAX_FORMULA_DEPTH:
        raise _Failure(f"the formula is nested more than {MAX_FORMULA_DEPTH} levels deep",
                       element)
    if tag in ("conjunction", "disjunction"):
        operands = tuple(_state_formula(c, depth + 1) for c in _children(element))
        if not operands:
            raise _Failure(f"<{tag}> has no operands", element)
        return And(operands) if tag == "conjunction" else Or(operands)
    if tag == "negation":
        (operand,) = _children(element, 1)
        return Not(_state_formula(operand, depth + 1))
    if tag in ("true", "false"):
        return BoolConstant(tag == "true")
    if tag == "is-fireable":
        return Fireable(_names(element, "transition"))
    if tag == "integer-le":
        left, right = _children(element, 2)
        return Comparison(_int_expr(left), "<=", _int_expr(right))
    raise _Failure(f"unsupported state formula <{tag}>", element)


def _int_expr(element: Element) -> IntExpr:
    tag = _local(element)
    if tag == "tokens-count":
        return TokenCount(_names(element, "place"))
    if tag == "integer-constant":
        text = _text(element)
        if len(text) > 40 or not _INTEGER.fullmatch(text):
            raise _Failure(f"integer-constant '{text[:40]}' is not an integer", element)
        if abs(int(text)) > MAX_TOKENS:
            raise _Failure(f"integer-constant {text} exceeds {MAX_TOKENS} (2**62)", element)
        return IntConstant(int(text))
    raise _Failure(f"unsupported integer expression <{tag}>", element)
