"""Eq. 4 derived with sympy, not transcribed: Pontryagin's principle on the s-domain problem.

Problem (SPEC eqs. 2-3): state x = [w, a] (w = v^2), control u = da/ds,

    dw/ds = 2 a,  da/ds = u,  |u| <= u_max,  |a| <= a_max,  0 <= w <= w_max,
    min ∫ ds / sqrt(w),  x(s0) = x(s_f) = [w0, 0]  (w0 = 0: the paper's rest-to-rest).

The steps, one function each, all returning sympy objects:

1. :func:`hamiltonian`, :func:`costate_equations`, :func:`switching_function`: u minimises
   H = 1/sqrt(w) + lambda_w 2a + lambda_a u, so u = -u_max sign(lambda_a).
2. :func:`singular_arc_condition`: a singular arc (lambda_a = 0 on an interval) needs
   w^(-3/2)/2 = 0, which no finite w satisfies: there are no singular arcs.
   :func:`switching_function_curvature`: d^2 lambda_a/ds^2 = -w^(-3/2) < 0, so off the
   state constraints lambda_a is strictly concave and u can only run +, -, +.
3. :func:`boundary_arc_controls`: |a| <= a_max is a first-order state constraint (u = 0 on
   it), w <= w_max a second-order one (a = 0 and u = 0 on it). The zero-u arcs of eq. 4
   are these boundary arcs.
4. :func:`profile_states`: the seven arcs [+u | 0 | -u | 0 | -u | 0 | +u] integrated from
   x(s0); :func:`case_arc_lengths` solves each case's defining equations for r, h, c;
   :func:`terminal_residuals` shows that x(s_f) = [w0, 0] then holds identically;
   :func:`case_validity` and :func:`thresholds` give the conditions; :func:`continuity`
   shows the cases meet continuously at every threshold.
5. :func:`arc_time_antiderivatives` and :func:`case_arc_times`: the time on each arc,
   ∫ ds / sqrt(w), in closed form.
6. :func:`divergence_at_start`: w <= u_max (s - s0)^2, hence the time from s0 diverges
   (log(r/delta)/sqrt(u_max) -> oo): the pure s-domain motion never leaves rest.
7. :func:`jerk_identity`: jerk = da/dt = u v, so u is a jerk bound proportional to speed;
   :func:`jerk_bound_start` shows that the bound |u| <= j_max/sqrt(w) (a constant jerk
   limit) gives w ~ s^(4/3) near rest and a finite time, (6 s / j_max)^(1/3).
"""

from __future__ import annotations

from functools import cache

import sympy as sp

# Symbols. Limits and lengths are positive; w0 >= 0 is the start/stop squared speed.
s, sigma, t = sp.symbols("s sigma t", real=True)
w, a, u = sp.symbols("w a u", real=True)
lam_w, lam_a = sp.symbols("lambda_w lambda_a", real=True)
u_max, a_max, w_max, L, j_max = sp.symbols("u_max a_max w_max L j_max", positive=True)
w0 = sp.Symbol("w_0", nonnegative=True)
r, h, c = sp.symbols("r h c", nonnegative=True)
alpha = a_max / u_max
rho = u_max * (w_max - w0) / (2 * a_max**2)

ARC_LEVELS = (u_max, 0, -u_max, 0, -u_max, 0, u_max)
ARC_LENGTHS = (r, h, r, c, r, h, r)
CASES = ("A", "B", "C", "D")


# ----------------------------------------------------------------------------- 1. Pontryagin

def hamiltonian() -> sp.Expr:
    """H = 1/sqrt(w) + lambda_w * dw/ds + lambda_a * da/ds (normal case, lambda_0 = 1).

    Returns
    -------
    sp.Expr
        H = 1/sqrt(w) + lambda_w * dw/ds + lambda_a * da/ds (normal case, lambda_0 = 1).

    Examples
    --------
    >>> hamiltonian()
    2*a*lambda_w + lambda_a*u + 1/sqrt(w)
    """
    return 1 / sp.sqrt(w) + lam_w * (2 * a) + lam_a * u


def costate_equations() -> dict[sp.Symbol, sp.Expr]:
    """d lambda / ds = -dH/dx.

    Returns
    -------
    dict[sp.Symbol, sp.Expr]
        d lambda / ds = -dH/dx.

    Examples
    --------
    >>> costate_equations()
    {lambda_w: 1/(2*w**(3/2)), lambda_a: -2*lambda_w}
    """
    H = hamiltonian()
    return {lam_w: -sp.diff(H, w), lam_a: -sp.diff(H, a)}


def switching_function() -> tuple[sp.Expr, sp.Expr]:
    """(dH/du, the minimising u): H is linear in u, so u = -u_max sign(lambda_a).

    Returns
    -------
    tuple[sp.Expr, sp.Expr]
        (dH/du, the minimising u): H is linear in u, so u = -u_max sign(lambda_a).

    Examples
    --------
    >>> switching_function()
    (lambda_a, -u_max*sign(lambda_a))
    """
    H = hamiltonian()
    phi = sp.diff(H, u)
    # min over |u| <= u_max of phi * u (phi does not depend on u).
    assert sp.diff(phi, u) == 0
    return phi, -u_max * sp.sign(phi)


def singular_arc_condition() -> tuple[sp.Expr, list]:
    """What a singular arc needs, and its (empty) set of solutions.

    On a singular arc lambda_a = 0 on an interval, so d lambda_a/ds = -2 lambda_w = 0, so
    lambda_w = 0 there and d lambda_w/ds = w^(-3/2)/2 must vanish too.

    Returns
    -------
    tuple[sp.Expr, list]
        What a singular arc needs, and its (empty) set of solutions.

    Examples
    --------
    >>> singular_arc_condition()
    (1/(2*w**(3/2)), [])
    """
    rates = costate_equations()
    # lambda_a == 0  =>  rates[lam_a] == 0  =>  lambda_w == 0:
    lam_w_on_arc = sp.solve(sp.Eq(rates[lam_a], 0), lam_w)
    assert lam_w_on_arc == [0]
    need = rates[lam_w]          # must vanish on the arc as well
    positive_w = sp.Symbol("w", positive=True)
    return need, sp.solve(need.subs(w, positive_w), positive_w)


def switching_function_curvature() -> sp.Expr:
    """d^2 lambda_a / ds^2 along an unconstrained arc: -w^(-3/2), negative for every w > 0.

    Returns
    -------
    sp.Expr
        d^2 lambda_a / ds^2 along an unconstrained arc: -w^(-3/2), negative for every w > 0.

    Examples
    --------
    >>> switching_function_curvature()
    -1/w**(3/2)
    """
    rates = costate_equations()
    # d/ds (d lambda_a/ds) = d/ds (-2 lambda_w) = -2 * (d lambda_w/ds).
    return sp.diff(rates[lam_a], lam_w) * rates[lam_w]


def boundary_arc_controls() -> dict[str, dict]:
    """The control on each state-constraint boundary, from the constraint's derivatives.

    Returns
    -------
    dict
        ``{"a = a_max": {"order": 1, "u": 0}, "w = w_max": {"order": 2, "a": 0, "u": 0}}``

    Examples
    --------
    >>> boundary_arc_controls()["w = w_max"]["order"]
    2
    """
    sw = sp.Function("w")(s)
    sa = sp.Function("a")(s)
    dynamics = {sp.Derivative(sw, s): 2 * sa, sp.Derivative(sa, s): u}
    out = {}
    for name, g in (("a = a_max", sa - a_max), ("a = -a_max", sa + a_max),
                    ("w = w_max", sw - w_max)):
        derivatives = []
        expr = g
        for _ in range(3):  # differentiate until u appears: that is the constraint's order
            expr = sp.diff(expr, s).subs(dynamics)
            expr = expr.subs(sp.Derivative(sa, s), u)
            derivatives.append(expr)
            if expr.has(u):
                break
        # On the boundary every derivative up to the order vanishes.
        solution = sp.solve([d.subs({sa: a, sw: w}) for d in derivatives], [a, u], dict=True)
        entry = {"order": len(derivatives)}
        entry.update({str(k): v for k, v in solution[0].items()})
        out[name] = entry
    return out


# ----------------------------------------------------------------------------- 2. the arcs

def arc_solution(w_start: sp.Expr, a_start: sp.Expr, level: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """(w(sigma), a(sigma)) on an arc of constant u = level, by integrating eq. 3.

    Parameters
    ----------
    w_start : sympy.Expr
        w at the start of the arc [m^2/s^2].
    a_start : sympy.Expr
        a at the start of the arc [m/s^2].
    level : sympy.Expr
        The constant u on the arc [1/s^2].

    Returns
    -------
    tuple[sp.Expr, sp.Expr]
        (w(sigma), a(sigma)) on an arc of constant u = level, by integrating eq. 3.

    Examples
    --------
    >>> arc_solution(w0, 0, u_max)
    (sigma**2*u_max + w_0, sigma*u_max)
    """
    x = sp.Symbol("x")
    a_sigma = a_start + sp.integrate(level, (x, 0, sigma))
    w_sigma = w_start + sp.integrate(2 * a_sigma.subs(sigma, x), (x, 0, sigma))
    return sp.expand(w_sigma), sp.expand(a_sigma)


@cache
def profile_states() -> tuple[tuple[sp.Expr, sp.Expr], ...]:
    """(w, a) at the eight arc boundaries s0, s1, ..., s6, s_f, in terms of r, h, c, w0.

    Returns
    -------
    tuple[tuple[sp.Expr, sp.Expr], ...]
        (w, a) at the eight arc boundaries s0, s1, ..., s6, s_f, in terms of r, h, c, w0.

    Examples
    --------
    >>> profile_states()[1]
    (r**2*u_max + w_0, r*u_max)
    """
    states = [(w0, sp.Integer(0))]
    for level, length in zip(ARC_LEVELS, ARC_LENGTHS, strict=True):
        w_sigma, a_sigma = arc_solution(*states[-1], level)
        states.append((sp.expand(w_sigma.subs(sigma, length)),
                       sp.expand(a_sigma.subs(sigma, length))))
    return tuple(states)


def _defining_equations(case: str) -> list[sp.Eq]:
    states = profile_states()
    total = sp.Eq(sum(ARC_LENGTHS), L)
    reaches_a = sp.Eq(states[1][1], a_max)        # a = a_max at the end of arc 1
    reaches_w = sp.Eq(states[3][0], w_max)        # w = w_max at the end of arc 3
    return {
        "A": [reaches_a, reaches_w, total],
        "B": [sp.Eq(h, 0), reaches_w, total],
        "C": [reaches_a, sp.Eq(c, 0), total],
        "D": [sp.Eq(h, 0), sp.Eq(c, 0), total],
    }[case]


@cache
def case_arc_lengths(case: str) -> dict[sp.Symbol, sp.Expr]:
    """r, h, c of a case, solved from its defining equations.

    A: a_max at the end of arc 1 and w_max at the end of arc 3; B: w_max with h = 0;
    C: a_max with c = 0; D: h = c = 0; and 4r + 2h + c = L in all four.

    Parameters
    ----------
    case : str
        The case, ``"A"``, ``"B"``, ``"C"`` or ``"D"`` (``trajgen.profile``).

    Returns
    -------
    dict[sp.Symbol, sp.Expr]
        r, h, c of a case, solved from its defining equations.

    Examples
    --------
    >>> case_arc_lengths("C")
    {c: 0, h: L/2 - 2*a_max/u_max, r: a_max/u_max}
    """
    solutions = sp.solve(_defining_equations(case), [r, h, c], dict=True)
    # r >= 0 picks the physical root of the quadratic in case B (w_max = w0 + rise, rise > 0).
    rise = sp.Symbol("rise", positive=True)
    solutions = [x for x in solutions if x[r].subs(w_max, w0 + rise).is_nonnegative]
    assert len(solutions) == 1, solutions
    return {k: sp.simplify(v) for k, v in solutions[0].items()}


def terminal_residuals(case: str) -> tuple[sp.Expr, sp.Expr]:
    """x(s_f) - [w0, 0] for the case's r, h, c: both simplify to zero.

    Parameters
    ----------
    case : str
        The case, ``"A"``, ``"B"``, ``"C"`` or ``"D"`` (``trajgen.profile``).

    Returns
    -------
    tuple[sp.Expr, sp.Expr]
        x(s_f) - [w0, 0] for the case's r, h, c: both simplify to zero.

    Examples
    --------
    >>> terminal_residuals("A")
    (0, 0)
    """
    w_end, a_end = profile_states()[-1]
    sub = case_arc_lengths(case)
    return sp.simplify(w_end.subs(sub) - w0), sp.simplify(a_end.subs(sub))


def peaks(case: str) -> tuple[sp.Expr, sp.Expr]:
    """(a_peak, w_peak) of a case: a at the end of arc 1, w at the end of arc 3.

    Parameters
    ----------
    case : str
        The case, ``"A"``, ``"B"``, ``"C"`` or ``"D"`` (``trajgen.profile``).

    Returns
    -------
    tuple[sp.Expr, sp.Expr]
        (a_peak, w_peak) of a case: a at the end of arc 1, w at the end of arc 3.

    Examples
    --------
    >>> peaks("D")
    (L*u_max/4, L**2*u_max/8 + w_0)
    """
    states = profile_states()
    sub = case_arc_lengths(case)
    return sp.simplify(states[1][1].subs(sub)), sp.simplify(sp.expand(states[3][0].subs(sub)))


def case_validity(case: str) -> list[sp.Expr]:
    """Expressions that must be >= 0 for the case to be the solution.

    h >= 0, c >= 0, a_max - a_peak >= 0 and w_max - w_peak >= 0.

    Parameters
    ----------
    case : str
        The case, ``"A"``, ``"B"``, ``"C"`` or ``"D"`` (``trajgen.profile``).

    Returns
    -------
    list[sp.Expr]
        Expressions that must be >= 0 for the case to be the solution.

    Examples
    --------
    >>> case_validity("B")[0]
    0
    """
    sub = case_arc_lengths(case)
    a_peak, w_peak = peaks(case)
    return [sp.simplify(sub[h]), sp.simplify(sub[c]), sp.simplify(a_max - a_peak),
            sp.simplify(w_max - w_peak)]


@cache
def thresholds() -> dict[str, sp.Expr]:
    """Where one case turns into its neighbour, solved from the validity conditions.

    Returns
    -------
    dict
        ``"A|C"``: L where c_A = 0; ``"C|D"``: L where h_C = 0; ``"B|D"``: L where c_B = 0;
        ``"A|B"``: w_max where h_A = 0 (rho = 1).

    Examples
    --------
    >>> thresholds()["C|D"]
    4*a_max/u_max
    """
    A, B, C = (case_arc_lengths(k) for k in "ABC")
    return {
        "A|C": sp.solve(A[c], L)[0],
        "C|D": sp.solve(C[h], L)[0],
        "B|D": sp.solve(B[c], L)[0],
        "A|B": sp.solve(A[h], w_max)[0],
    }


def continuity() -> dict[str, tuple[sp.Expr, sp.Expr, sp.Expr]]:
    """(r, h, c) of one case minus its neighbour's, at their threshold: all zero.

    Returns
    -------
    dict[str, tuple[sp.Expr, sp.Expr, sp.Expr]]
        (r, h, c) of one case minus its neighbour's, at their threshold: all zero.

    Examples
    --------
    >>> continuity()["A|C"]
    (0, 0, 0)
    """
    th = thresholds()
    out = {}
    for name in ("A|C", "C|D", "B|D", "A|B"):
        first, second = name.split("|")
        symbol = w_max if name == "A|B" else L
        x, y = case_arc_lengths(first), case_arc_lengths(second)
        out[name] = tuple(sp.simplify((x[k] - y[k]).subs(symbol, th[name])) for k in (r, h, c))
    return out


# ----------------------------------------------------------------------------- 3. time

@cache
def arc_time_antiderivatives() -> dict[str, sp.Expr]:
    """∫ d sigma / sqrt(w(sigma)) on an arc that starts at (w_s, a_s), for u > 0, 0, < 0.

    Symbols ``w_s``, ``a_s`` (real) and ``u_max`` (> 0); the antiderivatives vanish at
    sigma = 0 and the time on an arc of length l is their value at l.

    Returns
    -------
    dict[str, sp.Expr]
        ∫ d sigma / sqrt(w(sigma)) on an arc that starts at (w_s, a_s), for u > 0, 0, < 0.

    Examples
    --------
    >>> sorted(arc_time_antiderivatives())
    ['u<0', 'u=0', 'u>0']
    """
    w_s, a_s = sp.symbols("w_s a_s", positive=True)
    x = sp.Symbol("x", positive=True)
    out = {}
    for name, level in (("u>0", u_max), ("u=0", 0), ("u<0", -u_max)):
        w_x = arc_solution(w_s, a_s, level)[0].subs(sigma, x)
        F = sp.integrate(1 / sp.sqrt(w_x), x)
        out[name] = sp.simplify(F - F.subs(x, 0)).subs(x, sigma)
    return out


def case_arc_times(case: str) -> list[sp.Expr]:
    """The time on each of the seven arcs of a case, closed form, for w0 > 0.

    Evaluated from :func:`arc_time_antiderivatives`; arcs 5-7 use the profile's symmetry
    (arc 8 - k is arc k run backwards, so it takes the same time).

    Parameters
    ----------
    case : str
        The case, ``"A"``, ``"B"``, ``"C"`` or ``"D"`` (``trajgen.profile``).

    Returns
    -------
    list[sp.Expr]
        The time on each of the seven arcs of a case, closed form, for w0 > 0.

    Examples
    --------
    >>> times = case_arc_times("D")
    >>> float(times[0].subs({L: 1, u_max: 1, w0: sp.Rational(1, 100)}))  # doctest: +ELLIPSIS
    1.647...
    """
    lengths = case_arc_lengths(case)
    states = profile_states()
    anti = arc_time_antiderivatives()
    names = ("u>0", "u=0", "u<0")
    w_s, a_s = sp.symbols("w_s a_s", positive=True)
    times = []
    for k in range(3):
        w_k, a_k = (e.subs(lengths) for e in states[k])
        length_k = ARC_LENGTHS[k].subs(lengths)
        if k == 0:   # starts at a = 0: take the a_s -> 0 limit of the antiderivative
            expr = sp.integrate(1 / sp.sqrt(w0 + u_max * sigma**2), (sigma, 0, length_k))
        elif length_k == 0:
            expr = sp.Integer(0)
        else:
            expr = anti[names[k]].subs({w_s: w_k, a_s: a_k, sigma: length_k})
        times.append(sp.simplify(expr))
    w_peak = peaks(case)[1]
    cruise = sp.simplify(lengths[c] / sp.sqrt(w_peak))
    return [*times, cruise, *reversed(times)]


def divergence_at_start() -> dict[str, sp.Expr]:
    """Why the pure s-domain motion never leaves rest.

    From a(s0) = 0 and u <= u_max: a <= u_max sigma, so w = ∫ 2a <= u_max sigma^2 and
    t(delta -> r) = ∫ d sigma / sqrt(w) >= ∫ d sigma / (sqrt(u_max) sigma), whose limit as
    delta -> 0 is infinite. The same holds at s_f by symmetry.

    Returns
    -------
    dict
        ``a_bound``, ``w_bound`` (upper bounds of a and w at sigma), ``time_lower_bound``
        (the integral from delta to r) and ``limit`` (``oo``).

    Examples
    --------
    >>> divergence_at_start()["limit"]
    oo
    """
    x = sp.Symbol("x", positive=True)
    delta, r_ = sp.symbols("delta r", positive=True)
    sigma_p = sp.Symbol("sigma", positive=True)
    a_bound = sp.integrate(u_max, (x, 0, sigma_p))
    w_bound = sp.integrate(2 * a_bound.subs(sigma_p, x), (x, 0, sigma_p))
    lower = sp.integrate(1 / sp.sqrt(w_bound), (sigma_p, delta, r_))
    return {"a_bound": a_bound, "w_bound": w_bound, "time_lower_bound": sp.simplify(lower),
            "limit": sp.limit(lower, delta, 0, "+")}


def jerk_identity() -> sp.Expr:
    """jerk = d a(s(t)) / dt, with da/ds = u and ds/dt = v: returns ``u*v``.

    Returns
    -------
    sp.Expr
        jerk = d a(s(t)) / dt, with da/ds = u and ds/dt = v: returns ``u*v``.

    Examples
    --------
    >>> jerk_identity()
    u*v
    """
    v = sp.Symbol("v", nonnegative=True)
    s_t = sp.Function("s")(t)
    a_of_s = sp.Function("a")
    jerk = sp.diff(a_of_s(s_t), t)          # chain rule: a'(s(t)) * ds/dt
    jerk = jerk.subs(sp.Derivative(s_t, t), v)
    return jerk.replace(lambda e: isinstance(e, sp.Derivative) and e.expr.func == a_of_s,
                        lambda e: u)


def jerk_bound_start() -> dict[str, sp.Expr]:
    """Near rest under |u| <= j_max / sqrt(w): w = k sigma^p with p = 4/3, and a finite time.

    Solves dw/ds = 2a, da/ds = j_max/sqrt(w) with the ansatz w = k sigma^p, then integrates
    d sigma / sqrt(w); the result equals the time-domain (6 sigma / j_max)^(1/3) of a
    constant-jerk start.

    Returns
    -------
    dict[str, sp.Expr]
        Near rest under |u| <= j_max / sqrt(w): w = k sigma^p with p = 4/3, and a finite time.

    Examples
    --------
    >>> jerk_bound_start()["p"]
    4/3
    """
    k, p = sp.symbols("k p", positive=True)
    x = sp.Symbol("sigma", positive=True)
    w_x = k * x**p
    a_x = sp.diff(w_x, x) / 2
    residual = sp.diff(a_x, x) - j_max / sp.sqrt(w_x)
    # Powers of sigma must match: p - 2 = -p/2.
    p_value = sp.solve(sp.Eq(p - 2, -p / 2), p)[0]
    k_value = sp.solve(sp.simplify(residual.subs(p, p_value) * x ** (sp.Rational(2, 3))), k)
    k_value = [v for v in k_value if v.is_positive][0]
    time = sp.integrate(1 / sp.sqrt(w_x.subs({p: p_value, k: k_value})), (x, 0, sigma))
    return {"p": p_value, "k": sp.simplify(k_value), "time": sp.simplify(time)}
