"""MCC examination formula files: reading the contest's XML into the formula AST.

The Model Checking Contest ships its UpperBounds, ReachabilityCardinality and
ReachabilityFireability formulas as XML (``<property-set>`` of ``<property>``, namespace
``http://mcc.lip6.fr/``). Each ``<property>`` becomes a :class:`Property` whose formula is
a path formula of :mod:`petrikit.formula` (evaluation and the linear DNF live there and in
:mod:`petrikit.linear_dnf`). See docs/pnml_and_queries.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import Element, ParseError

from defusedxml import DefusedXmlException
from defusedxml.ElementTree import fromstring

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
    formula: PathFormula
    description: str = ""

    @property
    def kind(self) -> str:
        """``'EF'``, ``'AG'`` or ``'UB'`` (place bound)."""
        if isinstance(self.formula, ExistsFinally):
            return "EF"
        if isinstance(self.formula, AllGlobally):
            return "AG"
        return "UB"

    @property
    def state_formula(self) -> StateFormula | None:
        """The φ of EF φ / AG φ; None for a place bound."""
        return None if isinstance(self.formula, PlaceBound) else self.formula.formula

    @property
    def bound_places(self) -> tuple[str, ...] | None:
        """The places of a place bound; None for EF/AG."""
        return self.formula.places if isinstance(self.formula, PlaceBound) else None



# -- parsing the MCC XML -----------------------------------------------------------------
def read_properties(path: str | Path) -> tuple[Property, ...]:
    """Read an MCC examination file (UpperBounds.xml, Reachability*.xml).

    Parameters
    ----------
    path : str or Path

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
    return parse_properties(data, source)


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


def parse_properties(data: bytes | str, source: str = "<input>") -> tuple[Property, ...]:
    """Parse the text of an MCC examination file into properties.

    Parameters
    ----------
    data : bytes or str
        The XML text.
    source : str
        The file name used in error messages.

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
    try:
        root = fromstring(data)
    except ParseError as err:
        line, column = getattr(err, "position", (None, None))
        raise QueryError(f"{source}:{line}: malformed XML: {err}") from None
    except DefusedXmlException as err:
        raise QueryError(
            f"{source}: XML entity declarations and external entities are refused ({err})"
        ) from None
    if _local(root) != "property-set":
        raise QueryError(f"{source}: root element is <{_local(root)}>, expected <property-set>")
    properties = []
    for element in root:
        if _local(element) != "property":
            raise QueryError(f"{source}: unexpected <{_local(element)}> in <property-set>")
        properties.append(_property(element, source))
    return tuple(properties)


def _local(element: Element) -> str:
    return element.tag.rpartition("}")[2]


def _text(element: Element) -> str:
    return (element.text or "").strip()


def _property(element: Element, source: str) -> Property:
    fields = {_local(child): child for child in element}
    prop_id = _text(fields["id"]) if "id" in fields else ""
    if not prop_id:
        raise QueryError(f"{source}: a <property> has no <id>")
    where = f"{source}: property '{prop_id}'"
    if "formula" not in fields or len(fields["formula"]) != 1:
        raise QueryError(f"{where}: <formula> must hold exactly one element")
    description = _text(fields["description"]) if "description" in fields else ""
    return Property(prop_id, _path_formula(fields["formula"][0], where), description)


def _children(element: Element, where: str, count: int | None = None) -> list[Element]:
    children = list(element)
    if count is not None and len(children) != count:
        raise QueryError(f"{where}: <{_local(element)}> takes {count} operand(s), "
                         f"found {len(children)}")
    return children


def _path_formula(element: Element, where: str) -> PathFormula:
    tag = _local(element)
    if tag == "place-bound":
        places = _names(element, "place", where)
        return PlaceBound(places)
    wanted: dict[str, tuple[str, type[ExistsFinally] | type[AllGlobally]]] = {
        "exists-path": ("finally", ExistsFinally), "all-paths": ("globally", AllGlobally)}
    if tag in wanted:
        inner_tag, node = wanted[tag]
        (inner,) = _children(element, where, 1)
        if _local(inner) != inner_tag:
            raise QueryError(f"{where}: <{tag}><{_local(inner)}> is not a reachability "
                             f"formula; only EF (exists-path/finally) and AG "
                             "(all-paths/globally) are supported")
        (body,) = _children(inner, where, 1)
        return node(_state_formula(body, where))
    raise QueryError(f"{where}: unsupported formula <{tag}>; expected <exists-path>, "
                     "<all-paths> or <place-bound>")


def _names(element: Element, child_tag: str, where: str) -> tuple[str, ...]:
    names = []
    for child in element:
        if _local(child) != child_tag or not _text(child):
            raise QueryError(f"{where}: <{_local(element)}> holds <{_local(child)}>, "
                             f"expected non-empty <{child_tag}> elements")
        names.append(_text(child))
    if not names:
        raise QueryError(f"{where}: <{_local(element)}> names no {child_tag}")
    return tuple(names)


def _state_formula(element: Element, where: str) -> StateFormula:
    tag = _local(element)
    if tag in ("conjunction", "disjunction"):
        operands = tuple(_state_formula(c, where) for c in _children(element, where))
        if not operands:
            raise QueryError(f"{where}: <{tag}> has no operands")
        return And(operands) if tag == "conjunction" else Or(operands)
    if tag == "negation":
        (operand,) = _children(element, where, 1)
        return Not(_state_formula(operand, where))
    if tag in ("true", "false"):
        return BoolConstant(tag == "true")
    if tag == "is-fireable":
        return Fireable(_names(element, "transition", where))
    if tag == "integer-le":
        left, right = _children(element, where, 2)
        return Comparison(_int_expr(left, where), "<=", _int_expr(right, where))
    raise QueryError(f"{where}: unsupported state formula <{tag}>")


def _int_expr(element: Element, where: str) -> IntExpr:
    tag = _local(element)
    if tag == "tokens-count":
        return TokenCount(_names(element, "place", where))
    if tag == "integer-constant":
        text = _text(element)
        try:
            return IntConstant(int(text))
        except ValueError:
            raise QueryError(f"{where}: integer-constant '{text}' is not an integer") from None
    raise QueryError(f"{where}: unsupported integer expression <{tag}>")
