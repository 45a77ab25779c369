"""PNML import and export for Place/Transition nets (ISO/IEC 15909-2, ptnet grammar).

The importer streams the document through a defusedxml-protected expat parser and builds
the net without an element tree: entity declarations and external references are refused
(billion laughs, XXE), every node is filed with the line it starts on, and arcs are resolved
only once every node has been read, because PNML allows nodes and arcs in any order.
Reference nodes (``referencePlace``, ``referenceTransition``) resolve to the node they
point at, through any number of pages. ``toolspecific`` and ``graphics`` blocks are skipped.

The exporter writes one page of standard PNML that re-imports to an equal net.
See docs/pnml_and_queries.md for the design choices.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import NoReturn
from xml.etree.ElementTree import ParseError
from xml.parsers import expat

import numpy as np
from defusedxml import DefusedXmlException, DTDForbidden, EntitiesForbidden
from defusedxml.ElementTree import DefusedXMLParser

from petrikit.errors import NetDefinitionError, PNMLError
from petrikit.limits import MAX_TOKENS as _MAX_TOKENS
from petrikit.net import TOKEN_DTYPE, PetriNet

PNML_NAMESPACE = "http://www.pnml.org/version-2009/grammar/pnml"
PTNET_TYPE = "http://www.pnml.org/version-2009/grammar/ptnet"

_NODE_KINDS = frozenset({"place", "transition", "arc", "referencePlace", "referenceTransition"})
_LABELS = frozenset({"name", "initialMarking", "inscription"})
_SKIPPED = frozenset({"toolspecific", "graphics"})
_INTEGER = re.compile(r"[0-9]+")
_SIGNED_NUMBER = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")


@dataclass(frozen=True)
class PNMLDocument:
    """A parsed PNML file: the net and what the file looked like.

    Parameters
    ----------
    net : PetriNet
        The P/T net.
    n_arc_elements : int
        Number of ``<arc>`` elements. Parallel arcs add up in ``net.pre``/``net.post``,
        so this can exceed ``net.n_arcs``.
    n_pages : int
        Number of ``<page>`` elements, nested ones included.
    toolspecific : tuple of str
        Sorted names of the tools whose ``<toolspecific>`` blocks were skipped.
    net_type : str
        The ``type`` attribute of ``<net>``.
    source : str
        The file name or label errors name.
    """

    net: PetriNet
    n_arc_elements: int
    n_pages: int
    toolspecific: tuple[str, ...]
    net_type: str
    source: str


def read_pnml(path: str | Path) -> PetriNet:
    """Read a P/T net from a PNML file.

    Parameters
    ----------
    path : str or Path
        The ``.pnml`` file.

    Returns
    -------
    PetriNet
        Places and transitions in document order, ``pre``/``post`` from the arcs.

    Raises
    ------
    PNMLError
        If the file cannot be read, is not well-formed XML, declares entities, is not a
        P/T net, or describes an ill-formed net; the error names the file, the line and
        the element id where they are known.
    """
    return read_pnml_document(path).net


def read_pnml_document(path: str | Path) -> PNMLDocument:
    """Read a PNML file into a :class:`PNMLDocument` (net plus file statistics).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    PNMLDocument

    Raises
    ------
    PNMLError
        As :func:`read_pnml`.
    """
    source = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as err:
        raise PNMLError(f"cannot read the file: {err.strerror or err}", path=source) from None
    return parse_pnml_document(data, source)


def parse_pnml(data: bytes | str, source: str = "<input>") -> PetriNet:
    """Parse PNML text into a :class:`PetriNet`.

    Parameters
    ----------
    data : bytes or str
        The document. Bytes honour the XML declaration's encoding (UTF-8, ISO-8859-1, ...).
    source : str
        Name used in error messages (a file name).

    Returns
    -------
    PetriNet

    Raises
    ------
    PNMLError
        As :func:`read_pnml`.

    Examples
    --------
    >>> net = parse_pnml(b'''<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml">
    ...   <net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="pg">
    ...     <arc id="a" source="p" target="t"><inscription><text>2</text></inscription></arc>
    ...     <place id="p"><initialMarking><text>3</text></initialMarking></place>
    ...     <transition id="t"/>
    ...   </page></net></pnml>''')
    >>> net.pre.tolist(), net.initial_marking.tolist()
    ([[2]], [3])
    """
    return parse_pnml_document(data, source).net


def parse_pnml_document(data: bytes | str, source: str = "<input>") -> PNMLDocument:
    """Parse PNML text into a :class:`PNMLDocument`.

    Parameters
    ----------
    data : bytes or str
        The PNML text.
    source : str
        The file name used in error messages.

    Returns
    -------
    PNMLDocument

    Raises
    ------
    PNMLError
        As :func:`read_pnml`.
    """
    target = _PNMLBuilder(source)
    parser = DefusedXMLParser(target=target, forbid_dtd=False)
    target.expat = parser.parser
    try:
        parser.feed(data)
        parser.close()
    except ParseError as err:
        line, column = getattr(err, "position", (None, None))
        reason = expat.ErrorString(err.code) if getattr(err, "code", None) else str(err)
        raise PNMLError(
            f"malformed XML: {reason} (column {column})", path=source, line=line
        ) from None
    except DefusedXmlException as err:
        raise PNMLError(_describe_refusal(err), path=source,
                        line=parser.parser.CurrentLineNumber) from None
    return target.document()


def _describe_refusal(err: DefusedXmlException) -> str:
    if isinstance(err, EntitiesForbidden):
        kind = "external entity" if err.sysid or err.pubid else "entity"
        return (
            f"XML {kind} declaration '{err.name}' refused: entity expansion and external "
            "entities are disabled (billion-laughs and XXE protection)"
        )
    if isinstance(err, DTDForbidden):  # pragma: no cover - DTDs are allowed, entities are not
        return f"document type declaration '{err.name}' refused"
    return (
        "XML external entity reference refused: external entities are disabled "
        f"(XXE protection) ({err})"
    )


class _PNMLBuilder:
    """An ElementTree parser target that files nodes, labels and arcs as they stream by."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.expat: expat.XMLParserType | None = None
        self._stack: list[str] = []
        self._skip = 0
        self._seen_root = False
        self._net_depth: int | None = None
        self._net_done = False
        self._net_id = ""
        self._net_type = ""
        self._net_name: str | None = None
        self._ids: dict[str, int | None] = {}
        self._node: dict | None = None  # the place/transition/arc/reference being read
        self._node_depth = -1
        self._label: str | None = None
        self._text: list[str] | None = None
        self._text_owner: str | None = None
        self.n_pages = 0
        self.tools: set[str] = set()
        # (id, name, initial tokens, line), (id, name, line), (id, source, target, weight, line)
        self.places: list[tuple[str, str | None, int, int | None]] = []
        self.transitions: list[tuple[str, str | None, int | None]] = []
        self.arcs: list[tuple[str, str, str, int, int | None]] = []
        self.references: dict[str, tuple[str, str, int]] = {}

    # -- helpers ----------------------------------------------------------
    def _line(self) -> int | None:
        return self.expat.CurrentLineNumber if self.expat is not None else None

    def _fail(self, message: str, line: int | None = None,
              element_id: str | None = None) -> NoReturn:
        raise PNMLError(message, path=self.source,
                        line=self._line() if line is None else line, element_id=element_id)

    def _register(self, node_id: str | None, tag: str) -> str:
        if node_id is None or node_id == "":
            self._fail(f"<{tag}> has no id attribute; every PNML object needs a unique id")
        first = self._ids.get(node_id)
        if first is not None:
            self._fail(f"duplicate id '{node_id}' (first used on line {first}); ids must be "
                       "unique in a PNML document", element_id=node_id)
        self._ids[node_id] = self._line()
        return node_id

    # -- parser target protocol ---------------------------------------------
    def start(self, tag: str, attrib: dict[str, str]) -> None:
        if self._skip:
            self._skip += 1
            return
        local = tag.rpartition("}")[2]
        if local in _SKIPPED:
            if local == "toolspecific":
                self.tools.add(attrib.get("tool", "?"))
            self._skip = 1
            return
        depth = len(self._stack)
        parent = self._stack[-1] if self._stack else None
        self._stack.append(local)
        if not self._seen_root:
            self._seen_root = True
            if local != "pnml":
                self._fail(f"root element is <{local}>, expected <pnml>")
            return
        if local == "net" and parent == "pnml":
            if self._net_depth is not None or self._net_done:
                self._fail("the document holds more than one <net>; petrikit reads one net "
                           "per file", element_id=attrib.get("id"))
            self._net_depth = depth
            self._net_id = attrib.get("id", "")
            self._net_type = attrib.get("type", "")
            if self._net_type != PTNET_TYPE:
                self._fail(f"net type '{self._net_type}' is not a Place/Transition net; "
                           f"expected type=\"{PTNET_TYPE}\"", element_id=self._net_id or None)
            return
        if self._net_depth is None:
            return
        if local == "page" and parent in ("net", "page"):
            self._register(attrib.get("id"), local)
            self.n_pages += 1
            return
        if local in _NODE_KINDS and parent in ("page", "net") and self._node is None:
            node_id = self._register(attrib.get("id"), local)
            self._node = {"kind": local, "id": node_id, "line": self._line(), "attrib": attrib}
            self._node_depth = depth
            return
        if self._node is None:
            if local == "name" and parent == "net":
                self._label = "netname"
            elif local == "text" and parent == "name" and self._label == "netname":
                self._text = []
            return
        if depth == self._node_depth + 1:
            if local in _LABELS:
                self._label = local
            elif local == "type" and self._node["kind"] == "arc":
                # Extended arc types (inhibitor, reset, read) are not P/T semantics.
                value = attrib.get("value", "normal")
                if value != "normal":
                    self._fail(f"arc type '{value}' is not supported; only normal P/T arcs "
                               "are", element_id=self._node["id"])
            elif local.startswith("hl"):
                self._fail(f"high-level label <{local}> in a P/T net",
                           element_id=self._node["id"])
        elif depth == self._node_depth + 2 and local == "text" and self._label is not None:
            self._text = []

    def data(self, text: str) -> None:
        if self._text is not None and not self._skip:
            self._text.append(text)

    def end(self, tag: str) -> None:
        if self._skip:
            self._skip -= 1
            return
        local = self._stack.pop()
        depth = len(self._stack)
        if local == "text" and self._text is not None:
            value = "".join(self._text).strip()
            self._text = None
            if self._label == "netname":
                self._net_name = value
            elif self._node is not None and self._label is not None:
                self._node[self._label] = value
            return
        if local in _LABELS and (self._node is not None and depth == self._node_depth + 1
                                 or local == "name" and self._label == "netname"):
            self._label = None
            return
        if self._node is not None and depth == self._node_depth:
            self._finish_node(self._node)
            self._node = None
            self._node_depth = -1
            return
        if local == "net" and depth == self._net_depth:
            self._net_depth = None
            self._net_done = True

    def close(self) -> None:
        return None

    # -- building ---------------------------------------------------------
    def _finish_node(self, node: dict) -> None:
        kind, node_id, line = node["kind"], node["id"], node["line"]
        if kind == "place":
            tokens = self._integer(node.get("initialMarking"), "initial marking", node_id,
                                   line, minimum=0, default=0)
            self.places.append((node_id, node.get("name"), tokens, line))
        elif kind == "transition":
            self.transitions.append((node_id, node.get("name"), line))
        elif kind == "arc":
            attrib = node["attrib"]
            for end in ("source", "target"):
                if not attrib.get(end):
                    self._fail(f"arc has no {end} attribute", line=line, element_id=node_id)
            weight = self._integer(node.get("inscription"), "inscription (arc weight)",
                                   node_id, line, minimum=1, default=1)
            self.arcs.append((node_id, attrib["source"], attrib["target"], weight, line))
        else:
            ref = node["attrib"].get("ref")
            if not ref:
                self._fail(f"<{kind}> has no ref attribute", line=line, element_id=node_id)
            self.references[node_id] = (kind, ref, line)

    def _integer(self, text: str | None, what: str, node_id: str, line: int,
                 minimum: int, default: int) -> int:
        if text is None:
            return default
        rule = f"it must be an integer >= {minimum}"
        if _INTEGER.fullmatch(text):
            # Cap the digits first: int() of a huge literal is slow or refused by Python.
            value = int(text) if len(text) <= 20 else _MAX_TOKENS + 1
            if value < minimum:
                self._fail(f"{what} '{text}' is zero; {rule}", line=line, element_id=node_id)
            if value > _MAX_TOKENS:
                self._fail(f"{what} '{text}' exceeds the limit {_MAX_TOKENS}", line=line,
                           element_id=node_id)
            return value
        if _SIGNED_NUMBER.fullmatch(text) and text.startswith("-"):
            self._fail(f"{what} '{text}' is negative; {rule}", line=line, element_id=node_id)
        self._fail(f"{what} '{text}' is not an integer; {rule}", line=line, element_id=node_id)
        raise AssertionError("unreachable")  # pragma: no cover

    def _resolve(self, node_id: str) -> str:
        """Follow reference nodes to the place or transition they stand for."""
        seen: list[str] = []
        while node_id in self.references:
            if node_id in seen:
                chain = " -> ".join([*seen, node_id])
                self._fail(f"reference nodes form a cycle: {chain}",
                           line=self.references[node_id][2], element_id=node_id)
            seen.append(node_id)
            node_id = self.references[node_id][1]
        return node_id

    def document(self) -> PNMLDocument:
        if not self._net_done:
            self._fail("the document holds no <net> element", line=None)
        place_index = {p[0]: i for i, p in enumerate(self.places)}
        transition_index = {t[0]: i for i, t in enumerate(self.transitions)}
        for ref_id, (kind, _, line) in self.references.items():
            final = self._resolve(ref_id)
            wanted = place_index if kind == "referencePlace" else transition_index
            if final not in wanted:
                what = "place" if kind == "referencePlace" else "transition"
                self._fail(f"<{kind}> refers to '{final}', which is not a {what} of the net",
                           line=line, element_id=ref_id)
        pre = np.zeros((len(self.places), len(self.transitions)), dtype=TOKEN_DTYPE)
        post = np.zeros_like(pre)
        for arc_id, source_ref, target_ref, weight, arc_line in self.arcs:
            # References were checked above, so a missing end is a missing id in the file.
            source, target = self._resolve(source_ref), self._resolve(target_ref)
            for end, node, ref in (("source", source, source_ref), ("target", target, target_ref)):
                if node not in place_index and node not in transition_index:
                    self._fail(f"arc {end} '{ref}' is not a place or transition of the net",
                               line=arc_line, element_id=arc_id)
            if source in place_index and target in transition_index:
                pre[place_index[source], transition_index[target]] += weight
            elif source in transition_index and target in place_index:
                post[place_index[target], transition_index[source]] += weight
            else:
                kind = "places" if source in place_index else "transitions"
                self._fail(f"arc joins two {kind} '{source}' and '{target}'; an arc must join "
                           "a place and a transition", line=arc_line, element_id=arc_id)
        try:
            net = PetriNet(
                place_ids=tuple(p[0] for p in self.places),
                transition_ids=tuple(t[0] for t in self.transitions),
                pre=pre,
                post=post,
                initial_marking=np.array([p[2] for p in self.places], dtype=TOKEN_DTYPE),
                place_names=tuple(p[1] or p[0] for p in self.places),
                transition_names=tuple(t[1] or t[0] for t in self.transitions),
                name=self._net_name or self._net_id or "net",
            )
        except NetDefinitionError as err:  # pragma: no cover - the checks above come first
            raise PNMLError(str(err), path=self.source) from None
        return PNMLDocument(
            net=net,
            n_arc_elements=len(self.arcs),
            n_pages=self.n_pages,
            toolspecific=tuple(sorted(self.tools)),
            net_type=self._net_type,
            source=self.source,
        )


# -- export ---------------------------------------------------------------------
def _fresh_id(base: str, used: set[str]) -> str:
    candidate, k = base, 0
    while candidate in used:
        k += 1
        candidate = f"{base}_{k}"
    used.add(candidate)
    return candidate


def _text(value: str) -> str:
    from xml.sax.saxutils import escape  # writing only: it imports urllib.request (~0.1 s)

    return escape(value, {"\r": "&#13;"})


def write_pnml(net: PetriNet) -> bytes:
    """Write a net as standard PNML (one page, ptnet grammar), UTF-8 encoded.

    Places carry their name and, when non-zero, their initial marking; arcs carry an
    inscription only when the weight differs from 1. A self-loop is written as two arcs.

    Parameters
    ----------
    net : PetriNet

    Returns
    -------
    bytes
        The document; ``parse_pnml(write_pnml(net)) == net``.

    Examples
    --------
    >>> from petrikit.net import NetBuilder
    >>> net = NetBuilder("n").place("p", tokens=1).transition("t", inputs={"p": 2}).build()
    >>> parse_pnml(write_pnml(net)) == net
    True
    """
    from xml.sax.saxutils import quoteattr  # writing only: it imports urllib.request

    used = set(net.place_ids) | set(net.transition_ids)
    page_id = _fresh_id("page0", used)
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>\n',
        f'<pnml xmlns="{PNML_NAMESPACE}">\n',
        f"  <net id={quoteattr(net.name)} type=\"{PTNET_TYPE}\">\n",
        f"    <name><text>{_text(net.name)}</text></name>\n",
        f"    <page id={quoteattr(page_id)}>\n",
    ]
    for pid, name, tokens in zip(net.place_ids, net.place_names, net.initial_marking.tolist(),
                                 strict=True):
        marking = (f"<initialMarking><text>{tokens}</text></initialMarking>" if tokens else "")
        out.append(f"      <place id={quoteattr(pid)}><name><text>{_text(name)}</text></name>"
                   f"{marking}</place>\n")
    for tid, name in zip(net.transition_ids, net.transition_names, strict=True):
        out.append(f"      <transition id={quoteattr(tid)}><name><text>{_text(name)}</text>"
                   "</name></transition>\n")
    k = 0
    for matrix, place_to_transition in ((net.pre, True), (net.post, False)):
        for p, t in np.argwhere(matrix > 0).tolist():
            k += 1
            arc_id = _fresh_id(f"a{k}", used)
            pid, tid = net.place_ids[p], net.transition_ids[t]
            source, target = (pid, tid) if place_to_transition else (tid, pid)
            weight = int(matrix[p, t])
            inscription = (f"<inscription><text>{weight}</text></inscription>"
                           if weight != 1 else "")
            out.append(f"      <arc id={quoteattr(arc_id)} source={quoteattr(source)} "
                       f"target={quoteattr(target)}>{inscription}</arc>\n")
    out.append("    </page>\n  </net>\n</pnml>\n")
    return "".join(out).encode("utf-8")


def write_pnml_file(net: PetriNet, path: str | Path) -> None:
    """Write a net to a PNML file (see :func:`write_pnml`).

    Parameters
    ----------
    net : PetriNet
    path : str or Path

    Raises
    ------
    OSError
        If the file cannot be written.
    """
    Path(path).write_bytes(write_pnml(net))
