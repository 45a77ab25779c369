"""The supervisor printed as C99: one header, one source, const tables, no heap, no recursion.

The state lives in a struct the caller owns (``<prefix>_marking``); the tables are
``static const unsigned char`` arrays; every function is total: a transition index out of
range or not enabled, or a firing that would pass ``MAX_TOKENS``, returns an error code and
leaves the marking as it was. The file header carries the generator's version and the
model's SHA-256. Built with ``gcc -std=c99 -O2 -ffp-contract=off -Wall -Wextra -Wconversion
-Wshadow -pedantic -Werror`` (:data:`codegen.build.C_FLAGS`).

Every function carries an ACSL contract, proved by Frama-C WP
(:mod:`verification.codecheck.wp`, issue 10 §2 ``wp``) and checked at every call by Eva:

- ``requires \\valid(m)``; ``assigns`` names the marking only;
- ``fire`` changes the marking only when it returns OK, and returns OK only when the
  transition was enabled (the predicate ``<prefix>_is_enabled``, over the N- table);
- one behaviour per transition (the shape WP proves fastest) states the firing's effect
  place by place, with the weights written out from the model (so a changed table entry
  breaks the proof), that each P-invariant's weighted sum is kept, and that a marking that
  agrees with M0 on every P-invariant and is within the bound stays within the bound: with
  the invariants of a 1-safe net, the proof that the marking stays 1-safe. ``initial``
  ensures M0 is within the bound and agrees with itself, so by induction every marking the
  functions reach is. That goal is proved where the bound follows from the P-invariants and
  the bound of the marking fired from (carry-feedback: three invariants of weight 1 and sum 1
  cover its ten places; carry-printed: its one uncovered place only loses tokens); for a net
  where it does not, the goal stays unproved: WP fails the gate, the contract claims no less.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from codegen.supervisor import GENERATOR_VERSION, MAX_TOKENS, SupervisorModel

__all__ = ["CSources", "c_identifier", "print_c"]


@dataclass(frozen=True)
class CSources:
    """The printed C.

    Attributes
    ----------
    prefix : str
        The identifier prefix of every symbol (``ep_<net>``).
    header_name : str
        The header's file name.
    header : str
        The header's text (declarations).
    source : str
        The source's text (tables and functions).
    cdef : str
        The declarations as cffi reads them (no preprocessor).
    n_places, n_transitions : int
        The sizes printed.
    """

    prefix: str
    header_name: str
    header: str
    source: str
    cdef: str
    n_places: int
    n_transitions: int


def c_identifier(name: str) -> str:
    """A C identifier from a name: non-alphanumerics become ``_``; never starts with a digit.

    Parameters
    ----------
    name : str
        Any name.

    Returns
    -------
    str
        ``[A-Za-z_][A-Za-z0-9_]*``.

    Examples
    --------
    >>> c_identifier("carry-feedback")
    'carry_feedback'
    """
    ident = re.sub(r"[^0-9A-Za-z_]", "_", name) or "net"
    return f"n_{ident}" if ident[0].isdigit() else ident


def _table(name: str, rows: np.ndarray, labels: tuple[str, ...], columns: int) -> str:
    lines = [f"static const unsigned char {name}[{len(rows)}][{columns}] = {{"]
    for label, row in zip(labels, rows, strict=True):
        cells = ", ".join(f"{int(v)}u" for v in row)
        lines.append(f"    {{{cells}}}, /* {label} */")
    lines.append("};")
    return "\n".join(lines)


def _tok(p: int) -> str:
    return f"m->tokens[{p}]"


def _weighted_sum(y: tuple[int, ...]) -> str:
    terms = [_tok(p) if w == 1 else f"{w} * {_tok(p)}" for p, w in enumerate(y) if w]
    return " + ".join(terms)


def _acsl_logic(model: SupervisorModel, prefix: str) -> str:
    """The predicates the contracts use: enabled (over the N- table), bounded, invariants."""
    P, T = model.n_places, model.n_transitions
    lines = [
        "/*@ // t is enabled at m: a valid index and m >= N- e_t (SPEC §3).",
        f"    predicate {prefix}_is_enabled({prefix}_marking *m, integer t) =",
        f"      0 <= t < {T} && \\forall integer p; 0 <= p < {P} ==> "
        f"m->tokens[p] >= {prefix}_pre[t][p];",
        f"    // every place holds at most the bound ({model.bound}) the net reaches",
        f"    predicate {prefix}_is_bounded({prefix}_marking *m) =",
        "      " + " &&\n      ".join(f"{_tok(p)} <= {model.bound}" for p in range(P)) + ";",
    ]
    agree = []
    for k, y in enumerate(model.p_invariants):
        lines.append(f"    // P-invariant {k}: y . m, the same at every reachable marking")
        lines.append(f"    logic integer {prefix}_invariant_{k}({prefix}_marking *m) = "
                     f"{_weighted_sum(y)};")
        agree.append(f"{prefix}_invariant_{k}(m) == {int(np.dot(y, model.initial))}")
    lines.append("    // m agrees with the initial marking on every P-invariant")
    consistent = " && ".join(agree) or "\\true"
    lines.append(f"    predicate {prefix}_is_consistent({prefix}_marking *m) = {consistent};")
    lines.append("*/")
    return "\n".join(lines)


def _fire_contract(model: SupervisorModel, prefix: str, codes: dict[str, str]) -> str:
    """One behaviour per transition: its effect, the invariants kept, the bound kept."""
    P, T = model.n_places, model.n_transitions
    unchanged = f"\\forall integer p; 0 <= p < {P} ==> m->tokens[p] == \\old(m->tokens[p])"
    ok = codes["OK"]
    lines = [
        "/*@ requires \\valid(m);",
        f"    assigns m->tokens[0 .. {P - 1}];",
        f"    ensures codes: \\result == {ok} || \\result == {codes['NOT_ENABLED']} || "
        f"\\result == {codes['BAD_TRANSITION']} || \\result == {codes['OVERFLOW']};",
        f"    ensures bad_transition: \\result == {codes['BAD_TRANSITION']} <==> "
        f"(t < 0 || t >= {T});",
        f"    ensures not_enabled: \\result == {codes['NOT_ENABLED']} <==> "
        f"(0 <= t < {T} && !\\old({prefix}_is_enabled(m, t)));",
        f"    ensures fires_only_when_enabled: \\result == {ok} ==> "
        f"\\old({prefix}_is_enabled(m, t));",
        f"    ensures unchanged_unless_fired: \\result != {ok} ==> {unchanged};",
    ]
    tags = [c_identifier(label) for label in model.transition_ids]
    for t, tag in enumerate(tags):
        if tags.count(tag) > 1:  # two labels, one identifier: the index tells them apart
            tag = f"{tag}_{t}"
        effect = []
        for p in range(P):
            delta = int(model.post[t, p]) - int(model.pre[t, p])
            step = "" if delta == 0 else f" {'+' if delta > 0 else '-'} {abs(delta)}"
            effect.append(f"{_tok(p)} == \\old({_tok(p)}){step}")
        lines += [f"    behavior fires_{tag}:",
                  f"      assumes t == {t};",
                  f"      ensures effect: \\result == {ok} ==>\n        "
                  + " &&\n        ".join(effect) + ";"]
        if model.p_invariants:
            kept = " &&\n        ".join(
                f"{prefix}_invariant_{k}(m) == \\old({prefix}_invariant_{k}(m))"
                for k in range(len(model.p_invariants)))
            lines.append(f"      ensures invariants_kept:\n        {kept};")
        lines.append(f"      ensures stays_bounded: \\old({prefix}_is_consistent(m) && "
                     f"{prefix}_is_bounded(m)) ==> {prefix}_is_bounded(m);")
    lines += ["    behavior out_of_range:",
              f"      assumes t < 0 || t >= {T};",
              f"      ensures \\result == {codes['BAD_TRANSITION']} && {unchanged};",
              "    complete behaviors;",
              "    disjoint behaviors;",
              "*/"]
    return "\n".join(lines)


def _banner(model: SupervisorModel) -> str:
    return (f"/* Generated by {GENERATOR_VERSION} from net '{model.name}' (model sha256 "
            f"{model.digest()}).\n   Do not edit: regenerate with `eventplan codegen`. */")


def print_c(model: SupervisorModel) -> CSources:
    """Print the supervisor as a C99 header and source.

    Parameters
    ----------
    model : SupervisorModel
        The description.

    Returns
    -------
    CSources
        The header and the source.
    """
    prefix = f"ep_{c_identifier(model.name)}"
    P, T, guard = f"{prefix.upper()}_N_PLACES", f"{prefix.upper()}_N_TRANSITIONS", \
        f"{prefix.upper()}_H"
    header_name = f"{prefix}.h"
    places = ", ".join(f"{i} {p}" for i, p in enumerate(model.place_ids))
    transitions = ", ".join(f"{i} {t}" for i, t in enumerate(model.transition_ids))
    header = f"""{_banner(model)}
#ifndef {guard}
#define {guard}

#define {P} {model.n_places}
#define {T} {model.n_transitions}
#define {prefix.upper()}_MAX_TOKENS {MAX_TOKENS}u
#define {prefix.upper()}_OK 0
#define {prefix.upper()}_NOT_ENABLED 1
#define {prefix.upper()}_BAD_TRANSITION 2
#define {prefix.upper()}_OVERFLOW 3

/* Places: {places}.
   Transitions: {transitions}. */
typedef struct {{
    unsigned char tokens[{P}];
}} {prefix}_marking;

void {prefix}_initial({prefix}_marking *m);
int {prefix}_enabled(const {prefix}_marking *m, int t);
int {prefix}_fire({prefix}_marking *m, int t);

#endif
"""
    codes = {"OK": "0", "NOT_ENABLED": "1", "BAD_TRANSITION": "2", "OVERFLOW": "3"}
    n, last = model.n_places, model.n_places - 1
    initial_values = " &&\n            ".join(
        f"m->tokens[{p}] == {int(v)}" for p, v in enumerate(model.initial))
    source = f"""{_banner(model)}
#include "{header_name}"

/* N- and N+ of SPEC §3, one row per transition: its input and output weights per place. */
{_table(f"{prefix}_pre", model.pre, model.transition_ids, model.n_places)}

{_table(f"{prefix}_post", model.post, model.transition_ids, model.n_places)}

static const unsigned char {prefix}_initial_tokens[{P}] = {{
    {", ".join(f"{int(v)}u" for v in model.initial)}
}};

{_acsl_logic(model, prefix)}

/*@ requires \\valid(m);
    assigns m->tokens[0 .. {last}];
    ensures initial: {initial_values};
    ensures consistent: {prefix}_is_consistent(m);
    ensures bounded: {prefix}_is_bounded(m);
*/
void {prefix}_initial({prefix}_marking *m)
{{
    int p;
    /*@ loop invariant 0 <= p <= {n};
        loop invariant \\forall integer q; 0 <= q < p ==>
                         m->tokens[q] == {prefix}_initial_tokens[q];
        loop assigns p, m->tokens[0 .. {last}];
        loop variant {n} - p; */
    for (p = 0; p < {P}; ++p) {{
        m->tokens[p] = {prefix}_initial_tokens[p];
    }}
}}

/* 1 when transition t is enabled at m (m >= N- e_t), 0 otherwise or for a bad t. */
/*@ requires \\valid_read(m);
    assigns \\nothing;
    ensures boolean: \\result == 0 || \\result == 1;
    ensures enabled: \\result == 1 <==> {prefix}_is_enabled(m, t);
*/
int {prefix}_enabled(const {prefix}_marking *m, int t)
{{
    int p;
    if (t < 0 || t >= {T}) {{
        return 0;
    }}
    /*@ loop invariant 0 <= p <= {n};
        loop invariant \\forall integer q; 0 <= q < p ==> m->tokens[q] >= {prefix}_pre[t][q];
        loop assigns p;
        loop variant {n} - p; */
    for (p = 0; p < {P}; ++p) {{
        if (m->tokens[p] < {prefix}_pre[t][p]) {{
            return 0;
        }}
    }}
    return 1;
}}

/* m' = m + C e_t when t is enabled and no count passes MAX_TOKENS; m unchanged otherwise. */
{_fire_contract(model, prefix, codes)}
int {prefix}_fire({prefix}_marking *m, int t)
{{
    {prefix}_marking next;
    int p;
    if (t < 0 || t >= {T}) {{
        return {prefix.upper()}_BAD_TRANSITION;
    }}
    if (!{prefix}_enabled(m, t)) {{
        return {prefix.upper()}_NOT_ENABLED;
    }}
    /*@ loop invariant 0 <= p <= {n};
        loop invariant \\forall integer q; 0 <= q < p ==>
                         next.tokens[q] == m->tokens[q] + {prefix}_post[t][q] - {prefix}_pre[t][q];
        loop assigns p, next.tokens[0 .. {last}];
        loop variant {n} - p; */
    for (p = 0; p < {P}; ++p) {{
        /* enabled: tokens >= pre, so the sum cannot wrap below zero */
        unsigned int after = (unsigned int)m->tokens[p] + (unsigned int){prefix}_post[t][p]
                             - (unsigned int){prefix}_pre[t][p];
        if (after > {prefix.upper()}_MAX_TOKENS) {{
            return {prefix.upper()}_OVERFLOW;
        }}
        next.tokens[p] = (unsigned char)after;
    }}
    *m = next;
    return {prefix.upper()}_OK;
}}
"""
    cdef = (f"typedef struct {{ unsigned char tokens[{model.n_places}]; }} {prefix}_marking;\n"
            f"void {prefix}_initial({prefix}_marking *m);\n"
            f"int {prefix}_enabled(const {prefix}_marking *m, int t);\n"
            f"int {prefix}_fire({prefix}_marking *m, int t);\n")
    return CSources(prefix=prefix, header_name=header_name, header=header, source=source,
                    cdef=cdef, n_places=model.n_places, n_transitions=model.n_transitions)
