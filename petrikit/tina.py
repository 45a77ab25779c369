"""TINA ``.net`` import and export for Place/Transition nets.

The format is the textual net format of the TINA toolbox (LAAS-CNRS), as its manual page
describes it: "formats - file formats of the Tina Toolbox", section "The .net format",
http://projects.laas.fr/tina/manuals/formats.html (the grammar is also restated in the
documentation of Silvano Dal Zilio's Go package ``github.com/dalzilio/nets``, doc.go).
In short, one declaration per line:

* ``net NAME`` names the net;
* ``pl P [: LABEL] [(MARKING)] [T1 T2*2 -> T3]`` declares a place, its initial marking and,
  optionally, arcs from the transitions before ``->`` and to the transitions after it;
* ``tr T [: LABEL] [INTERVAL] [P1 P2*3 -> P3]`` declares a transition with its input places
  before ``->`` and its output places after it;
* ``lb NODE LABEL`` labels a node, ``nt ...`` is a note, ``pr ...`` a priority;
* a weight or a marking is an unsigned integer, optionally followed by ``K`` (x 1000) or
  ``M`` (x 1 000 000); an arc without ``*w`` has weight 1;
* a name is either an ANAME (letters, digits, primes ``'`` and underscores) or any text in
  braces, ``{...}``, in which ``{``, ``}`` and ``\\`` are escaped by a backslash;
* empty lines and lines that begin with ``#`` are comments.

What petrikit refuses, since its nets have P/T arcs and no time: test (read) arcs ``?w``,
inhibitor arcs ``?-w``, stopwatch arcs ``!w`` and ``!-w``, priorities (``pr``), and time
intervals other than the default ``[0,w[``. A place or transition declared by two ``pl`` or
two ``tr`` lines is refused too (TINA superposes such declarations; petrikit's own files
never hold them, and a repeated declaration is far more often a mistake). Arcs named twice
add up, as parallel arcs do in PNML. Labels become the nodes' names; notes are skipped.

The writer prints every place first (``pl``, in the net's order, with its marking and,
when the name differs from the id, its label), then every transition (``tr``) with its
arcs, so that reading the text back gives the same places and transitions in the same
order. An id that is not an ANAME is written in braces. See docs/pnml_and_queries.md.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import NoReturn

import numpy as np

from petrikit.errors import NetDefinitionError, PNMLError
from petrikit.limits import MAX_TOKENS
from petrikit.net import TOKEN_DTYPE, PetriNet

_ANAME = re.compile(r"[A-Za-z0-9_']+")
_COUNT = re.compile(r"([0-9]+)([KM]?)")
_MULTIPLIER = {"": 1, "K": 1000, "M": 1_000_000}
_DEFAULT_INTERVAL = "[0,w["
_INTERVAL = re.compile(r"[\[\]]\s*[0-9]+\s*,\s*(?:[0-9]+\s*[\[\]]|w\s*\[)")
# Tokens of one line: a braced name, an ANAME, an interval, an arc kind, or punctuation.
_TOKEN = re.compile(
    r"\s*(?:(?P<quoted>\{)|(?P<name>[A-Za-z0-9_']+)|(?P<interval>[\[\]][^\[\]]*[\[\]])"
    r"|(?P<punct>->|\?-|!-|[*?!:()<>]))"
)
_ARC_KINDS = {
    "?": "test (read) arc",
    "?-": "inhibitor arc",
    "!": "stopwatch arc",
    "!-": "stopwatch-inhibitor arc",
}


def read_tina(path: str | Path) -> PetriNet:
    """Read a P/T net from a TINA ``.net`` file.

    A file name and a net's text are both strings, so text goes to :func:`parse_tina`
    instead of sharing this function.

    Parameters
    ----------
    path : str or Path
        The ``.net`` file (UTF-8).

    Returns
    -------
    PetriNet
        Places and transitions in the order they are first named in the file.

    Raises
    ------
    PNMLError
        If the file cannot be read or is not a P/T net in the TINA format; the message
        names the file, the line and what is wrong.
    """
    source = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as err:
        raise PNMLError(f"cannot read the file: {err.strerror or err}", path=source) from None
    return parse_tina(data, source)


def parse_tina(text: str | bytes, source: str = "<input>") -> PetriNet:
    """Parse the text of a TINA ``.net`` file into a :class:`PetriNet`.

    Parameters
    ----------
    text : str or bytes
        The net's text; bytes are decoded as UTF-8.
    source : str
        The file name that error messages give.

    Returns
    -------
    PetriNet

    Raises
    ------
    PNMLError
        As :func:`read_tina`.

    Examples
    --------
    >>> net = parse_tina("net demo\\npl p (2)\\ntr t p*2 -> {q-1}\\n")
    >>> net.place_ids, net.pre.tolist(), net.post.tolist(), net.initial_marking.tolist()
    (('p', 'q-1'), [[2], [0]], [[0], [1]], [2, 0])
    """
    text = _decoded(text, source)
    reader = _Reader(source)
    # split("\n"), not splitlines(): a braced name may hold \x0c, \x1c or \u2028.
    for number, line in enumerate(text.split("\n"), start=1):
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            reader.declaration(stripped, number)
    return reader.net()


def _decoded(text: str | bytes, source: str) -> str:
    if isinstance(text, str):
        return text
    try:
        return text.decode("utf-8")
    except UnicodeDecodeError as err:
        raise PNMLError(f"byte 0x{text[err.start]:02x} is not UTF-8", path=source,
                        line=text[: err.start].count(b"\n") + 1) from None


@dataclass
class _Reader:
    """The declarations of one file, filed line by line."""

    source: str
    name: str | None = None
    places: dict[str, int] = field(default_factory=dict)  # id -> line first named on
    transitions: dict[str, int] = field(default_factory=dict)
    declared: dict[tuple[str, str], int] = field(default_factory=dict)  # (kind, id) -> line
    labels: dict[str, str] = field(default_factory=dict)
    marking: dict[str, int] = field(default_factory=dict)
    pre: dict[tuple[str, str], int] = field(default_factory=dict)  # (place, transition)
    post: dict[tuple[str, str], int] = field(default_factory=dict)
    late_labels: list[tuple[str, str, int]] = field(default_factory=list)
    line: int = 0

    def fail(self, message: str) -> NoReturn:
        raise PNMLError(message, path=self.source, line=self.line)

    # -- tokens -------------------------------------------------------------
    def tokens(self, text: str) -> list[tuple[str, str]]:
        """(kind, value) pairs: kind is 'name', 'interval' or the punctuation itself."""
        out: list[tuple[str, str]] = []
        pos = 0
        while pos < len(text):
            match = _TOKEN.match(text, pos)
            if match is None:
                rest = text[pos:].lstrip()
                if not rest:
                    break
                self.fail(f"unexpected character '{rest[0]}'")
            if match.group("quoted"):
                value, pos = self.braced(text, match.end())
                out.append(("name", value))
                continue
            pos = match.end()
            if match.group("name") is not None:
                out.append(("name", match.group("name")))
            elif match.group("interval") is not None:
                out.append(("interval", match.group("interval")))
            else:
                punct = match.group("punct")
                out.append((punct, punct))
        return out

    def braced(self, text: str, pos: int) -> tuple[str, int]:
        chars: list[str] = []
        while pos < len(text):
            char = text[pos]
            if char == "\\" and pos + 1 < len(text) and text[pos + 1] in "{}\\":
                chars.append(text[pos + 1])
                pos += 2
                continue
            if char == "}":
                return "".join(chars), pos + 1
            if char == "{":
                self.fail("unescaped '{' inside a braced name; write it as '\\{'")
            chars.append(char)
            pos += 1
        self.fail("a name opened with '{' is not closed by '}' on this line")
        raise AssertionError("unreachable")  # pragma: no cover

    # -- declarations -------------------------------------------------------
    def declaration(self, text: str, line: int) -> None:
        self.line = line
        tokens = self.tokens(text)
        keyword = tokens[0][1] if tokens[0][0] == "name" else tokens[0][0]
        rest = tokens[1:]
        if keyword == "net":
            if len(rest) != 1 or rest[0][0] != "name":
                self.fail("'net' takes one name")
            self.name = rest[0][1]
        elif keyword == "pl":
            self.place_line(rest)
        elif keyword == "tr":
            self.transition_line(rest)
        elif keyword == "lb":
            if len(rest) != 2 or rest[0][0] != "name" or rest[1][0] != "name":
                self.fail("'lb' takes a node and a label")
            self.late_labels.append((rest[0][1], rest[1][1], line))
        elif keyword == "nt":
            return  # a note: an annotation for the editor, no part of the net
        elif keyword == "pr":
            self.fail("priorities ('pr') are not P/T semantics; petrikit reads P/T nets only")
        else:
            self.fail(f"unknown keyword '{keyword}'; a declaration starts with net, pl, tr, "
                      "lb, nt or pr")

    def declare(self, kind: str, rest: list[tuple[str, str]]) -> str:
        if not rest or rest[0][0] != "name":
            self.fail(f"'{'pl' if kind == 'place' else 'tr'}' must be followed by a "
                      f"{kind} name")
        node = rest[0][1]
        first = self.declared.get((kind, node))
        if first is not None:
            self.fail(f"{kind} '{node}' is declared twice (first on line {first}); "
                      "petrikit reads one declaration per node")
        self.declared[(kind, node)] = self.line
        self.register(kind, node)
        return node

    def register(self, kind: str, node: str) -> None:
        own, other = ((self.places, self.transitions) if kind == "place"
                      else (self.transitions, self.places))
        if node in other:
            other_kind = "transition" if kind == "place" else "place"
            self.fail(f"'{node}' names both a {other_kind} (line {other[node]}) and a "
                      f"{kind}; petrikit needs distinct ids")
        own.setdefault(node, self.line)

    def label(self, node: str, rest: list[tuple[str, str]], at: int) -> int:
        if at < len(rest) and rest[at][0] == ":":
            if at + 1 >= len(rest) or rest[at + 1][0] != "name":
                self.fail(f"':' after '{node}' must be followed by a label")
            self.labels[node] = rest[at + 1][1]
            return at + 2
        return at

    def count(self, text: str, what: str, minimum: int) -> int:
        match = _COUNT.fullmatch(text)
        if match is None:
            self.fail(f"{what} is '{text}', not an unsigned integer (optionally followed by "
                      "K or M)")
        digits, suffix = match.groups()
        # Cap the digits first: int() of a huge literal is slow or refused by Python.
        value = int(digits) * _MULTIPLIER[suffix] if len(digits) <= 20 else MAX_TOKENS + 1
        if value > MAX_TOKENS:
            self.fail(f"{what} is {text}, past the limit {MAX_TOKENS}")
        if value < minimum:
            self.fail(f"{what} is {text}; it must be at least {minimum}")
        return value

    def arcs(self, rest: list[tuple[str, str]], at: int, node: str, kind: str
             ) -> tuple[list[tuple[str, int]], list[tuple[str, int]]]:
        """The two arc lists of a ``pl`` or ``tr`` line, ``A ... -> B ...``, from ``at``."""
        other = "transition" if kind == "place" else "place"
        sides: list[list[tuple[str, int]]] = [[], []]
        side = 0
        i = at
        seen_arrow = False
        while i < len(rest):
            tok_kind, value = rest[i]
            if tok_kind == "->":
                if seen_arrow:
                    self.fail("a second '->' on one line")
                seen_arrow, side = True, 1
                i += 1
                continue
            if tok_kind != "name":
                self.fail(f"expected a {other} name, found '{value}'")
            i += 1
            weight = 1
            if i < len(rest) and rest[i][0] in ("*", "?", "?-", "!", "!-"):
                arc = rest[i][0]
                if arc != "*":
                    self.fail(f"{_ARC_KINDS[arc]} '{arc}' on {other} '{value}' of {kind} "
                              f"'{node}' is not a P/T arc; petrikit reads P/T nets only")
                if i + 1 >= len(rest) or rest[i + 1][0] != "name":
                    self.fail(f"missing weight after '{value}*' (an integer such as "
                              f"'{value}*2')")
                weight = self.count(rest[i + 1][1], f"the weight of the arc on '{value}'", 1)
                i += 2
            sides[side].append((value, weight))
        if not seen_arrow and sides[0]:
            self.fail(f"the arcs of {kind} '{node}' need '->' between inputs and outputs")
        return sides[0], sides[1]

    def place_line(self, rest: list[tuple[str, str]]) -> None:
        place = self.declare("place", rest)
        at = self.label(place, rest, 1)
        if at < len(rest) and rest[at][0] == "(":
            if at + 2 >= len(rest) or rest[at + 1][0] != "name" or rest[at + 2][0] != ")":
                self.fail(f"the marking of place '{place}' must read '(N)'")
            self.marking[place] = self.count(rest[at + 1][1], f"the marking of place '{place}'", 0)
            at += 3
        producers, consumers = self.arcs(rest, at, place, "place")
        for transition, weight in producers:
            self.register("transition", transition)
            self.add(self.post, place, transition, weight)
        for transition, weight in consumers:
            self.register("transition", transition)
            self.add(self.pre, place, transition, weight)

    def transition_line(self, rest: list[tuple[str, str]]) -> None:
        transition = self.declare("transition", rest)
        at = self.label(transition, rest, 1)
        if at < len(rest) and rest[at][0] == "interval":
            interval = re.sub(r"\s+", "", rest[at][1])
            if not _INTERVAL.fullmatch(rest[at][1]):
                self.fail(f"'{rest[at][1]}' is not a time interval such as [0,w[")
            if interval != _DEFAULT_INTERVAL:
                self.fail(f"time interval '{interval}' of transition '{transition}' makes it "
                          "a time Petri net; petrikit reads untimed P/T nets only (the "
                          f"default {_DEFAULT_INTERVAL} is accepted)")
            at += 1
        inputs, outputs = self.arcs(rest, at, transition, "transition")
        for place, weight in inputs:
            self.register("place", place)
            self.add(self.pre, place, transition, weight)
        for place, weight in outputs:
            self.register("place", place)
            self.add(self.post, place, transition, weight)

    def add(self, table: dict[tuple[str, str], int], place: str, transition: str,
            weight: int) -> None:
        total = table.get((place, transition), 0) + weight
        if total > MAX_TOKENS:
            self.fail(f"the arcs between '{place}' and '{transition}' add up to {total}, "
                      f"past the limit {MAX_TOKENS}")
        table[(place, transition)] = total

    def net(self) -> PetriNet:
        for node, label, line in self.late_labels:
            self.line = line
            if node not in self.places and node not in self.transitions:
                self.fail(f"'lb' labels '{node}', which is no place or transition of the net")
            self.labels[node] = label
        place_index = {p: i for i, p in enumerate(self.places)}
        transition_index = {t: j for j, t in enumerate(self.transitions)}
        pre = np.zeros((len(place_index), len(transition_index)), dtype=TOKEN_DTYPE)
        post = np.zeros_like(pre)
        for table, matrix in ((self.pre, pre), (self.post, post)):
            for (place, transition), weight in table.items():
                matrix[place_index[place], transition_index[transition]] = weight
        try:
            return PetriNet(
                place_ids=tuple(self.places),
                transition_ids=tuple(self.transitions),
                pre=pre,
                post=post,
                initial_marking=np.array([self.marking.get(p, 0) for p in self.places],
                                         dtype=TOKEN_DTYPE),
                place_names=tuple(self.labels.get(p, p) for p in self.places),
                transition_names=tuple(self.labels.get(t, t) for t in self.transitions),
                name=self.name if self.name is not None else "net",
            )
        except NetDefinitionError as err:  # pragma: no cover - the checks above come first
            raise PNMLError(str(err), path=self.source) from None


# -- export ---------------------------------------------------------------------
def tina_name(text: str) -> str:
    """A name as the TINA format writes it: bare when it is an ANAME, else in braces.

    Parameters
    ----------
    text : str
        An id, label or net name.

    Returns
    -------
    str

    Raises
    ------
    NetDefinitionError
        If the text holds a line break, which no TINA name can hold.

    Examples
    --------
    >>> tina_name("p_1'"), tina_name("cId-87"), tina_name("a{b}")
    ("p_1'", '{cId-87}', '{a\\\\{b\\\\}}')
    """
    if _ANAME.fullmatch(text):
        return text
    if "\n" in text or "\r" in text:
        raise NetDefinitionError(f"name {text!r} holds a line break, which a TINA .net name "
                                 "cannot hold")
    escaped = text.replace("\\", "\\\\").replace("{", "\\{").replace("}", "\\}")
    return "{" + escaped + "}"


def write_tina(net: PetriNet) -> str:
    """Write a net in the TINA ``.net`` format.

    Parameters
    ----------
    net : PetriNet

    Returns
    -------
    str
        The text; ``parse_tina(write_tina(net)) == net``, names included.

    Raises
    ------
    NetDefinitionError
        If an id or name holds a line break.

    Examples
    --------
    >>> from petrikit.net import NetBuilder
    >>> net = (NetBuilder("n").place("p", tokens=1).place("q r")
    ...        .transition("t", inputs={"p": 2}, outputs={"q r": 1}).build())
    >>> print(write_tina(net), end="")
    net n
    pl p (1)
    pl {q r}
    tr t p*2 -> {q r}
    >>> parse_tina(write_tina(net)) == net
    True
    """
    place_names = [tina_name(p) for p in net.place_ids]
    out = [f"net {tina_name(net.name)}\n"]
    marking = net.initial_marking.tolist()
    for p, (pid, name) in enumerate(zip(net.place_ids, net.place_names, strict=True)):
        label = f" : {tina_name(name)}" if name != pid else ""
        tokens = f" ({marking[p]})" if marking[p] else ""
        out.append(f"pl {place_names[p]}{label}{tokens}\n")
    pre, post = net.pre.T.tolist(), net.post.T.tolist()
    for t, (tid, name) in enumerate(zip(net.transition_ids, net.transition_names,
                                        strict=True)):
        label = f" : {tina_name(name)}" if name != tid else ""
        inputs = [_arc(place_names[p], w) for p, w in enumerate(pre[t]) if w]
        outputs = [_arc(place_names[p], w) for p, w in enumerate(post[t]) if w]
        arcs = " ".join(["", *inputs, "->", *outputs]) if inputs or outputs else ""
        out.append(f"tr {tina_name(tid)}{label}{arcs}\n")
    return "".join(out)


def _arc(place: str, weight: int) -> str:
    return place if weight == 1 else f"{place}*{weight}"


def write_tina_file(net: PetriNet, path: str | Path) -> None:
    """Write a net to a TINA ``.net`` file (see :func:`write_tina`), UTF-8 encoded.

    Parameters
    ----------
    net : PetriNet
    path : str or Path

    Raises
    ------
    OSError
        If the file cannot be written.
    """
    Path(path).write_text(write_tina(net), encoding="utf-8")
