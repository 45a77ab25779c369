"""LoLA net-file import and export for Place/Transition nets.

The format is the low-level net input of the LoLA model checker (Karsten Wolf, Rostock),
as LoLA 2's own scanner and parser read it (the flex file ``src/Frontend/Parser/
LexicNet.ll``, "lexic for LoLA low-level Petri nets", and the grammar of
``ParserNet.yy``), and as the LoLA manual shows it::

    { a comment }
    PLACE p1, p2;
    MARKING p1: 1;
    TRANSITION t CONSUME p1: 1; PRODUCE p2: 2;

* Keywords: ``PLACE``, ``MARKING``, ``TRANSITION``, ``CONSUME``, ``PRODUCE``, ``SAFE``,
  ``STRONG``, ``WEAK``, ``FAIR``; they are reserved, and case matters.
* An identifier is any run of characters other than ``, ; : ( ) { }``, blanks, tabs and line
  breaks; a run of digits is a number, which LoLA also accepts as a node name. A token is the
  longest such run, so ``PLACEx`` is an identifier, not ``PLACE`` and ``x``.
* Comments: ``{ ... }`` within one line (to the last ``}`` of the line, as flex's longest
  match reads it) and ``/* ... */`` over any number of lines.
* ``PLACE`` is followed by one or more lists separated by ``;``, each optionally headed by a
  capacity ``SAFE:`` or ``SAFE n:``; ``MARKING`` by ``place: count`` pairs; each transition by
  an optional fairness (``WEAK FAIR``, ``STRONG FAIR``), then ``CONSUME`` and ``PRODUCE``
  lists of ``place: weight``, each ended by ``;``. The weight is required.

Capacities and fairness do not change the P/T net (a capacity is LoLA's storage hint, fairness
matters to its temporal checks only): they are read and dropped. Arcs named twice add up, as
parallel arcs do in PNML. A place or transition declared twice, a place marked twice, an arc
weight of 0 and a node that is both a place and a transition are refused.

LoLA has no quoting, so the writer escapes an id that is not an identifier: each character
that cannot stand in an identifier (the ones above, the other control characters and ``%``
itself) becomes ``%XX``, its code in two hex digits, as in a URL; an id equal to a keyword, or
one that starts with ``/*``, gets its first character escaped. The reader turns every ``%XX``
back, so a round trip gives the same ids (a foreign file whose names hold ``%`` followed by
two hex digits reads them decoded). The empty id cannot be written. LoLA files carry no net
name and no node names: the writer puts the net's name in a leading comment, and the reader
names nodes by their ids. See docs/pnml_and_queries.md.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import NoReturn

import numpy as np

from petrikit.errors import NetDefinitionError, PNMLError
from petrikit.limits import MAX_TOKENS
from petrikit.net import TOKEN_DTYPE, PetriNet

KEYWORDS = frozenset({"CONSUME", "FAIR", "MARKING", "PLACE", "PRODUCE", "SAFE", "STRONG",
                      "TRANSITION", "WEAK"})
_IDENTIFIER = re.compile(r"[^,;:(){}\t \n\r]+")
_PUNCTUATION = frozenset(",;:")
_ESCAPED = frozenset(",;:(){}% ") | {chr(c) for c in range(0x20)} | {"\x7f"}
_HEX_ESCAPE = re.compile(r"%([0-9A-Fa-f]{2})")
_WRAP = 78


def read_lola(path: str | Path) -> PetriNet:
    """Read a P/T net from a LoLA net file.

    Parameters
    ----------
    path : str or Path
        The ``.lola`` file (UTF-8).

    Returns
    -------
    PetriNet
        Places in ``PLACE`` order, transitions in file order, names equal to the ids; the
        net is named after the file.

    Raises
    ------
    PNMLError
        If the file cannot be read or is not a P/T net in LoLA's format; the message names
        the file, the line and what is wrong.
    """
    source = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as err:
        raise PNMLError(f"cannot read the file: {err.strerror or err}", path=source) from None
    return parse_lola(data, source, name=Path(path).stem)


def parse_lola(text: str | bytes, source: str = "<input>", name: str = "net") -> PetriNet:
    """Parse the text of a LoLA net file into a :class:`PetriNet`.

    Parameters
    ----------
    text : str or bytes
        The net's text; bytes are decoded as UTF-8.
    source : str
        The file name that error messages give.
    name : str
        The net's name (LoLA files have none).

    Returns
    -------
    PetriNet

    Raises
    ------
    PNMLError
        As :func:`read_lola`.

    Examples
    --------
    >>> net = parse_lola("PLACE p, q; MARKING p: 2; TRANSITION t CONSUME p: 2; PRODUCE q: 1;")
    >>> net.place_ids, net.pre.tolist(), net.post.tolist(), net.initial_marking.tolist()
    (('p', 'q'), [[2], [0]], [[0], [1]], [2, 0])
    """
    text = _decoded(text, source)
    return _Parser(source, _tokens(text, source)).net(name)


def _decoded(text: str | bytes, source: str) -> str:
    if isinstance(text, str):
        return text
    try:
        return text.decode("utf-8")
    except UnicodeDecodeError as err:
        raise PNMLError(f"byte 0x{text[err.start]:02x} is not UTF-8", path=source,
                        line=text[: err.start].count(b"\n") + 1) from None


# A token: (kind, text, line); kind is 'keyword', 'identifier', 'number', ',', ';', ':' or
# 'end'.
_Token = tuple[str, str, int]


def _tokens(text: str, source: str) -> list[_Token]:
    out: list[_Token] = []
    pos, line, size = 0, 1, len(text)
    while pos < size:
        char = text[pos]
        if char == "\n":
            line += 1
            pos += 1
        elif char in " \t\r":
            pos += 1
        elif char == "{":
            end = text.find("\n", pos)
            end = size if end < 0 else end
            close = text.rfind("}", pos, end)
            if close < 0:
                raise PNMLError("comment '{' is not closed by '}' on the same line",
                                path=source, line=line)
            pos = close + 1
        elif char in _PUNCTUATION:
            out.append((char, char, line))
            pos += 1
        elif char in "()}":
            raise PNMLError(f"unexpected character '{char}'", path=source, line=line)
        else:
            match = _IDENTIFIER.match(text, pos)
            assert match is not None  # every other character starts an identifier
            word = match.group()
            # flex takes the longest match and, on a tie, the earlier rule: '/*' alone
            # opens a comment, '/*x' is an identifier.
            if len(word) <= 2 and text.startswith("/*", pos):
                close = text.find("*/", pos + 2)
                if close < 0:
                    raise PNMLError("comment '/*' is not closed by '*/'", path=source,
                                    line=line)
                line += text.count("\n", pos, close)
                pos = close + 2
                continue
            if word in KEYWORDS:
                kind = "keyword"
            elif word.isdigit() and word.isascii():
                kind = "number"
            else:
                kind = "identifier"
            out.append((kind, word, line))
            pos = match.end()
    out.append(("end", "the end of the file", line))
    return out


class _Parser:
    """A recursive-descent reading of LoLA's net grammar over the token list."""

    def __init__(self, source: str, tokens: list[_Token]) -> None:
        self.source = source
        self.tokens = tokens
        self.at = 0
        self.places: dict[str, int] = {}  # id -> line
        self.transitions: dict[str, int] = {}
        self.marking: dict[str, int] = {}
        self.marked_on: dict[str, int] = {}
        self.pre: dict[tuple[int, int], int] = {}
        self.post: dict[tuple[int, int], int] = {}
        self.rows: dict[str, int] = {}  # place id -> row, once the places are read

    # -- helpers ----------------------------------------------------------
    @property
    def token(self) -> _Token:
        return self.tokens[self.at]

    def fail(self, message: str, line: int | None = None) -> NoReturn:
        raise PNMLError(message, path=self.source,
                        line=self.token[2] if line is None else line)

    def found(self) -> str:
        kind, text, _ = self.token
        return text if kind == "end" else f"'{text}'"

    def expect(self, kind: str, text: str | None = None, context: str = "") -> _Token:
        token = self.token
        if token[0] != kind or (text is not None and token[1] != text):
            wanted = f"'{text or kind}'"
            self.fail(f"expected {wanted}{context}, found {self.found()}")
        self.at += 1
        return token

    def is_keyword(self, word: str) -> bool:
        return self.token[0] == "keyword" and self.token[1] == word

    def node(self, what: str) -> tuple[str, int]:
        kind, text, line = self.token
        if kind not in ("identifier", "number"):
            hint = " (a keyword cannot name a node)" if kind == "keyword" else ""
            self.fail(f"expected {what}, found {self.found()}{hint}")
        self.at += 1
        return _unescape(text), line

    def count(self, what: str, minimum: int) -> int:
        kind, text, _ = self.token
        if kind != "number":
            self.fail(f"{what} is missing: expected an unsigned integer, found {self.found()}")
        value = int(text) if len(text) <= 20 else MAX_TOKENS + 1
        if value > MAX_TOKENS:
            self.fail(f"{what} is {text}, past the limit {MAX_TOKENS}")
        if value < minimum:
            self.fail(f"{what} is {text}; it must be at least {minimum}")
        self.at += 1
        return value

    # -- grammar ------------------------------------------------------------
    def net(self, name: str) -> PetriNet:
        self.expect("keyword", "PLACE", " at the start of the net")
        self.place_lists()
        self.expect("keyword", "MARKING", " after the place lists")
        self.rows = {p: i for i, p in enumerate(self.places)}
        self.markings()
        while self.is_keyword("TRANSITION"):
            self.transition()
        if self.token[0] != "end":
            self.fail(f"expected 'TRANSITION' or the end of the file, found {self.found()}")
        return self.build(name)

    def place_lists(self) -> None:
        while True:
            if self.is_keyword("SAFE"):  # a capacity: LoLA's storage hint, dropped
                self.at += 1
                if self.token[0] == "number":
                    self.at += 1
                self.expect(":", context=" after the SAFE capacity")
            while self.token[0] in ("identifier", "number"):
                place, line = self.node("a place")
                if place in self.places:
                    self.fail(f"place '{place}' is declared twice (first on line "
                              f"{self.places[place]})", line)
                self.places[place] = line
                if self.token[0] != ",":
                    break
                self.at += 1
            self.expect(";", context=" after a place list")
            if self.is_keyword("MARKING"):
                return

    def markings(self) -> None:
        if self.token[0] == ";":
            self.at += 1
            return
        while True:
            place, line = self.node("a place in MARKING")
            if place not in self.places:
                self.fail(f"MARKING names '{place}', which is no place of the net", line)
            if place in self.marked_on:
                self.fail(f"place '{place}' is marked twice (first on line "
                          f"{self.marked_on[place]})", line)
            self.expect(":", context=f" after '{place}' in MARKING (a token count is needed)")
            self.marking[place] = self.count(f"the token count of place '{place}'", 0)
            self.marked_on[place] = line
            if self.token[0] == ";":
                self.at += 1
                return
            self.expect(",", context=" or ';' in MARKING")

    def transition(self) -> None:
        self.at += 1  # TRANSITION
        transition, line = self.node("a transition name")
        if transition in self.transitions:
            self.fail(f"transition '{transition}' is declared twice (first on line "
                      f"{self.transitions[transition]})", line)
        if transition in self.places:
            self.fail(f"transition '{transition}' has the id of a place (line "
                      f"{self.places[transition]}); petrikit needs distinct ids", line)
        column = len(self.transitions)
        self.transitions[transition] = line
        if self.is_keyword("WEAK") or self.is_keyword("STRONG"):  # fairness: dropped
            self.at += 1
            self.expect("keyword", "FAIR", " after WEAK or STRONG")
        self.expect("keyword", "CONSUME", f" in transition '{transition}'")
        self.arcs(self.pre, column, transition, "CONSUME")
        self.expect("keyword", "PRODUCE", f" in transition '{transition}'")
        self.arcs(self.post, column, transition, "PRODUCE")

    def arcs(self, table: dict[tuple[int, int], int], column: int, transition: str,
             keyword: str) -> None:
        rows = self.rows
        if self.token[0] == ";":
            self.at += 1
            return
        while True:
            place, line = self.node(f"a place in {keyword} of '{transition}'")
            if place not in rows:
                self.fail(f"{keyword} of transition '{transition}' names '{place}', which is "
                          "no place of the net", line)
            if self.token[0] != ":":
                self.fail(f"missing weight after '{place}' in {keyword} of transition "
                          f"'{transition}': write '{place}: 1'")
            self.at += 1
            weight = self.count(f"the weight of the arc on '{place}'", 1)
            key = (rows[place], column)
            total = table.get(key, 0) + weight
            if total > MAX_TOKENS:
                self.fail(f"the arcs between '{place}' and '{transition}' add up to {total}, "
                          f"past the limit {MAX_TOKENS}", line)
            table[key] = total
            if self.token[0] == ";":
                self.at += 1
                return
            self.expect(",", context=f" or ';' in {keyword} of transition '{transition}'")

    def build(self, name: str) -> PetriNet:
        pre = np.zeros((len(self.places), len(self.transitions)), dtype=TOKEN_DTYPE)
        post = np.zeros_like(pre)
        for table, matrix in ((self.pre, pre), (self.post, post)):
            for (p, t), weight in table.items():
                matrix[p, t] = weight
        try:
            return PetriNet(
                place_ids=tuple(self.places),
                transition_ids=tuple(self.transitions),
                pre=pre,
                post=post,
                initial_marking=np.array([self.marking.get(p, 0) for p in self.places],
                                         dtype=TOKEN_DTYPE),
                name=name,
            )
        except NetDefinitionError as err:  # pragma: no cover - the checks above come first
            raise PNMLError(str(err), path=self.source) from None


def _unescape(text: str) -> str:
    return _HEX_ESCAPE.sub(lambda m: chr(int(m.group(1), 16)), text)


# -- export ---------------------------------------------------------------------
def lola_name(node_id: str) -> str:
    """An id as a LoLA identifier, with ``%XX`` escapes where LoLA's scanner needs them.

    Parameters
    ----------
    node_id : str
        A place or transition id.

    Returns
    -------
    str

    Raises
    ------
    NetDefinitionError
        If the id is empty.

    Examples
    --------
    >>> lola_name("cId-87"), lola_name("a b:c"), lola_name("PLACE"), lola_name("50%")
    ('cId-87', 'a%20b%3Ac', '%50LACE', '50%25')
    """
    if not node_id:
        raise NetDefinitionError("the empty id cannot be written as a LoLA identifier")
    escaped = "".join(f"%{ord(c):02X}" if c in _ESCAPED else c for c in node_id)
    if node_id in KEYWORDS or node_id.startswith("/*"):
        escaped = f"%{ord(node_id[0]):02X}{escaped[1:]}"
    return escaped


def write_lola(net: PetriNet) -> str:
    """Write a net as a LoLA net file.

    Parameters
    ----------
    net : PetriNet

    Returns
    -------
    str
        The text; ``parse_lola(write_lola(net)) == net`` (LoLA keeps no names).

    Raises
    ------
    NetDefinitionError
        If an id is empty.

    Examples
    --------
    >>> from petrikit.net import NetBuilder
    >>> net = (NetBuilder("n").place("p", tokens=1).place("q r")
    ...        .transition("t", inputs={"p": 2}, outputs={"q r": 1}).build())
    >>> print(write_lola(net), end="")
    { net n }
    PLACE
      p, q%20r;
    MARKING
      p: 1;
    <BLANKLINE>
    TRANSITION t
      CONSUME p: 2;
      PRODUCE q%20r: 1;
    >>> parse_lola(write_lola(net)) == net
    True
    """
    places = [lola_name(p) for p in net.place_ids]
    comment = re.sub(r"[{}\n\r]", "_", net.name)
    out = [f"{{ net {comment} }}\n", "PLACE\n"]
    out += _wrapped(places)
    out.append("MARKING\n")
    marking = net.initial_marking.tolist()
    out += _wrapped([f"{places[p]}: {m}" for p, m in enumerate(marking) if m])
    pre, post = net.pre.T.tolist(), net.post.T.tolist()
    for t, tid in enumerate(net.transition_ids):
        consume = ", ".join(f"{places[p]}: {w}" for p, w in enumerate(pre[t]) if w)
        produce = ", ".join(f"{places[p]}: {w}" for p, w in enumerate(post[t]) if w)
        out.append(f"\nTRANSITION {lola_name(tid)}\n  CONSUME{' ' * bool(consume)}{consume};\n"
                   f"  PRODUCE{' ' * bool(produce)}{produce};\n")
    return "".join(out)


def _wrapped(items: list[str]) -> list[str]:
    """``items`` comma-separated and ended by ';', on indented lines of at most ~78 chars."""
    lines: list[str] = []
    current = ""
    for item in items:
        if current and len(current) + len(item) + 2 > _WRAP:
            lines.append(f"  {current},\n")
            current = item
        else:
            current = f"{current}, {item}" if current else item
    lines.append(f"  {current};\n" if current else "  ;\n")
    return lines


def write_lola_file(net: PetriNet, path: str | Path) -> None:
    """Write a net to a LoLA net file (see :func:`write_lola`), UTF-8 encoded.

    Parameters
    ----------
    net : PetriNet
    path : str or Path

    Raises
    ------
    OSError
        If the file cannot be written.
    """
    Path(path).write_text(write_lola(net), encoding="utf-8")
