"""The generated profile planner (issue 10 §1, §5): its text, its build under the strict flags,
and back to back: the generated C and Python against ``trajgen.profile.plan_profile``.

Agreement is checked table by table: every entry within 1e-12 of the table's scale (the
largest finite |entry| of trajgen's table; for arc starts and lengths max(|s0|, L), since
trajgen's arc 4 length is s4 - s3, rounded at the magnitude of s0). The case must be the
same, except on a threshold, where the two sides' rounding may pick either neighbour: there
the tables must still agree (the cases meet continuously, ``trajgen.derivation.continuity``).
The C and the Python print the same expressions, so they must agree bit for bit.
"""

from __future__ import annotations

import math
import re
from dataclasses import replace

import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from codegen import profile_planner as pp
from codegen.supervisor import GENERATOR_VERSION
from tests.trajgen.profile_strategies import limits, log_uniform
from trajgen import derivation as dv
from trajgen.profile import Profile, plan_profile
from trajgen.regularisation import StartSpeed
from verification.codecheck.eva import print_planner_harness

TOLERANCE = 1e-12
TABLES = ("arc_starts", "arc_lengths", "arc_levels", "arc_w", "arc_a", "arc_t", "arc_times")


# --------------------------------------------------------------------------- fixtures

@pytest.fixture(scope="module")
def model() -> pp.PlannerModel:
    return pp.planner_model()


@pytest.fixture(scope="module")
def c_planner(model, tmp_path_factory) -> pp.CPlanner:
    return pp.build_c_planner(pp.print_c(model), tmp_path_factory.mktemp("c"))


@pytest.fixture(scope="module")
def py_planner(model, tmp_path_factory):
    return pp.load_python_planner(pp.print_python(model),
                                  tmp_path_factory.mktemp("py") / "planner.py")


# --------------------------------------------------------------------------- the comparison

def reference(length, v_max, a_max, u_max, s0, w0) -> Profile:
    reg = StartSpeed(w0) if w0 > 0.0 else None
    return plan_profile(length, v_max, a_max, u_max, s0=s0, regularisation=reg)


def on_threshold(inputs: tuple, tol: float = 1e-12) -> bool:
    """Whether the inputs lie within ``tol`` (relative) of a threshold between two cases."""
    length, v_max, a_max, u_max, _, w0 = inputs
    rise = v_max * v_max - w0
    alpha = a_max / u_max
    pairs = [(u_max * rise, 2.0 * a_max * a_max), (length, rise / a_max + 2.0 * alpha),
             (length, 4.0 * alpha), (length, 4.0 * math.sqrt(rise / (2.0 * u_max)))]
    return any(abs(x - y) <= tol * max(abs(x), abs(y)) for x, y in pairs)


def mismatches(record: dict, ref: Profile, inputs: tuple, tol: float = TOLERANCE) -> list[str]:
    """Every way the generated profile differs from trajgen's (empty when they agree)."""
    out = []
    if record["case"] != str(ref.case) and not on_threshold(inputs):
        out.append(f"case {record['case']} against trajgen's {ref.case}")
    if record["divergent"] != (str(ref.status) == "divergent"):
        out.append(f"divergent {record['divergent']} against status {ref.status}")
    length, s0 = inputs[0], inputs[4]
    for name in TABLES:
        ours, theirs = record[name], getattr(ref, name)
        finite = [abs(x) for x in theirs if math.isfinite(x)]
        scale = max(abs(s0), length) if name in ("arc_starts", "arc_lengths") else \
            max(finite, default=0.0)
        for k, (x, y) in enumerate(zip(ours, theirs, strict=True)):
            if math.isinf(y):           # divergent: the generated code holds 0 and the flag
                if not (x == 0.0 and record["divergent"]):
                    out.append(f"{name}[{k}] = {x!r}, trajgen {y!r}")
            elif not math.isfinite(x):
                out.append(f"{name}[{k}] = {x!r}, trajgen {y!r}")
            elif abs(x - y) > tol * scale:
                out.append(f"{name}[{k}] = {x!r}, trajgen {y!r} (scale {scale:.3g})")
    for name in ("a_peak", "w_peak", "duration_s"):
        x, y = record[name], getattr(ref, name)
        if math.isinf(y) and x == 0.0 and record["divergent"]:
            continue
        if not (x == y or abs(x - y) <= tol * abs(y)):
            out.append(f"{name} = {x!r}, trajgen {y!r}")
    return out


def check_back_to_back(c_planner, py_planner, inputs: tuple) -> None:
    code_c, from_c = c_planner.plan(*inputs)
    code_py, from_py = py_planner.plan_profile(*inputs)
    assert code_c == code_py == pp.ERROR_CODES["OK"], (code_c, code_py, inputs)
    # the same expressions printed twice: bit-exact (-ffp-contract=off)
    assert from_c == from_py, inputs
    problems = mismatches(from_c, reference(*inputs), inputs)
    assert not problems, (inputs, problems)


# --------------------------------------------------------------------------- strategies

@st.composite
def start(draw, w_max: float) -> tuple[float, float]:
    """(s0 [m], w0 [m^2/s^2]): rest to rest, or a start speed below v_max."""
    s0 = draw(st.one_of(st.just(0.0), st.floats(-100.0, 100.0)))
    w0 = draw(st.one_of(st.just(0.0), log_uniform(-8, -0.3).map(lambda f: f * w_max)))
    return s0, w0


@st.composite
def problems(draw) -> tuple:
    """Lengths and limits over six decades, any case."""
    length, v_max, a_max, u_max = draw(limits(decades=3.0))
    s0, w0 = draw(start(v_max * v_max))
    return length, v_max, a_max, u_max, s0, w0


@st.composite
def problems_in_case(draw, case: str) -> tuple:
    """A problem that trajgen's case table puts in ``case``, built from its thresholds."""
    v_max, a_max = draw(log_uniform(-1.5, 1.5)), draw(log_uniform(-1.5, 1.5))
    s0, w0 = draw(start(v_max * v_max))
    rise = v_max * v_max - w0
    u_at_rho_1 = 2.0 * a_max * a_max / rise           # rho = 1
    branch_a = case in ("A", "C") or (case == "D" and draw(st.booleans()))
    u_max = u_at_rho_1 * 10.0 ** (draw(st.floats(0.01, 3.0)) * (1 if branch_a else -1))
    alpha = a_max / u_max
    fraction = draw(st.floats(0.001, 0.999))
    if case == "A":
        length = (rise / a_max + 2.0 * alpha) * 10.0 ** draw(st.floats(0.001, 2.0))
    elif case == "B":
        length = 4.0 * math.sqrt(rise / (2.0 * u_max)) * 10.0 ** draw(st.floats(0.001, 2.0))
    elif case == "C":
        length = 4.0 * alpha + fraction * (rise / a_max - 2.0 * alpha)
    else:
        length = fraction * (4.0 * alpha if branch_a else 4.0 * math.sqrt(rise / (2 * u_max)))
    return length, v_max, a_max, u_max, s0, w0


# --------------------------------------------------------------------------- the text

def test_the_printed_c_and_python_carry_the_header_and_the_clamps(model):
    c = pp.print_c(model)
    python = pp.print_python(model)
    banner = f"Generated by {GENERATOR_VERSION} from trajgen.derivation"
    for text in (c.header, c.source, python):
        assert banner in text and f"model sha256 {model.digest()}" in text
    assert "int ep_plan_profile(double length_m, double v_max, double a_max, double u_max, " \
           "double s0, double w0, ep_profile *out);" in c.header
    assert not re.search(r"\b(malloc|calloc|free|pow|fmin|fmax|M_[A-Z0-9_]+)\b", c.source)
    assert not re.search(r"^static (?!double ep_|int ep_)", c.source, re.M)  # no global state
    # every sqrt argument is clamped at zero or a positive literal; every asin's to [-1, 1]
    assert all(re.match(r"(ep_nonneg\(|ep_pos\(|\d|y2 \+ 1\.0\))", rest)
               for rest in re.findall(r"\bsqrt\((.{12})", c.source))
    assert all(rest.startswith("ep_unit(") for rest in re.findall(r"\basin\((.{8})", c.source))
    assert all(re.match(r"(_nonneg\(|_pos\(|\d|y2 \+ 1\.0\))", rest)
               for rest in re.findall(r"math\.sqrt\((.{12})", python))
    assert not re.search(r"\b(asinh|INFINITY|HUGE_VAL)\b", c.source)   # no asinh call, no inf
    # the times from and to rest divide by sqrt(w0): only under w0 >= W0_MIN
    for line in c.source.splitlines():
        if "sqrt(ep_nonneg(w0))" in line:
            assert f"(w0 >= {pp.W0_MIN!r}) ?" in line, line


@pytest.mark.cc
def test_the_generated_c_passes_the_compile_gate_with_zero_findings(model, tmp_path):
    """gcc with the strict flags, gcc -fanalyzer and cppcheck (issue 10 §2, ``compile``)."""
    from verification.codecheck.compile_check import compile_check

    c = pp.print_c(model)
    (tmp_path / c.header_name).write_text(c.header)
    (tmp_path / "ep_profile.c").write_text(c.source)
    result = compile_check([tmp_path / "ep_profile.c"])
    assert result.passed, [t.findings for t in result.tools]
    assert set(result.counts.values()) == {0} and len(result.counts) == 3


def test_the_digest_follows_the_formulas(model):
    case, block = model.cases[2]
    changed = tuple(replace(a, expr=a.expr * 2) if a.target == "h" else a for a in block)
    other = replace(model, cases=(*model.cases[:2], (case, changed), *model.cases[3:]))
    assert other.digest() != model.digest()
    assert replace(model).digest() == model.digest()


def _evaluate(block, env):
    env = dict(env)
    for a in block:
        env[sp.Symbol(a.target)] = a.expr.xreplace(env)
    return env


def test_the_printed_programs_equal_the_derivations_expressions(model):
    """cse, the rationalised root differences and the renaming are identities: each case's
    program gives the derivation's r, h, c and arc times at exact rational points."""
    rename = {dv.L: sp.Symbol("length_m", positive=True), dv.w0: sp.Symbol("w0", nonnegative=True)}
    points = [{dv.L: sp.Rational(7, 3), dv.a_max: sp.Rational(3, 2), dv.u_max: sp.Rational(11, 5),
               dv.w_max: sp.Rational(5, 2), dv.w0: sp.Rational(1, 7)},
              {dv.L: sp.Rational(1, 9), dv.a_max: sp.Rational(5, 4), dv.u_max: sp.Rational(40, 3),
               dv.w_max: sp.Rational(1, 3), dv.w0: sp.Rational(1, 1000)}]
    for point in points:
        env = {rename.get(k, k): v for k, v in point.items()}
        for case, block in model.cases:
            got = _evaluate(block, env)
            lengths = dv.case_arc_lengths(case)
            for name, sym in (("r", dv.r), ("h", dv.h), ("c", dv.c)):
                diff = sp.N(got[sp.Symbol(name)] - lengths[sym].subs(point), 40)
                assert abs(diff) < 1e-35, (case, name, diff)
            for k, expected in enumerate(pp.derivation_arc_times(case)):
                diff = sp.N(got[sp.Symbol(f"t_arc_{k}")] - expected.subs(point), 40)
                assert abs(diff) < 1e-35, (case, k, diff)


# --------------------------------------------------------------------------- back to back

@pytest.mark.cc
@pytest.mark.parametrize("case", pp.CASES)
@given(data=st.data())
def test_generated_c_and_python_agree_with_trajgen_in_every_case(c_planner, py_planner, case,
                                                                 data):
    inputs = data.draw(problems_in_case(case))
    ref = reference(*inputs)
    assert str(ref.case) == case or on_threshold(inputs)   # the strategy's aim
    check_back_to_back(c_planner, py_planner, inputs)


@pytest.mark.cc
@given(inputs=problems())
def test_generated_c_and_python_agree_with_trajgen_over_six_decades(c_planner, py_planner,
                                                                    inputs):
    check_back_to_back(c_planner, py_planner, inputs)


@pytest.mark.cc
@given(v_max=log_uniform(-1, 1), a_max=log_uniform(-1, 1), u_exp=st.floats(-1, 1),
       which=st.sampled_from(["A|B", "A|C", "C|D", "B|D"]), w0_fraction=st.sampled_from([0, 0.1]))
def test_on_every_threshold_either_neighbour_gives_the_same_tables(c_planner, py_planner, v_max,
                                                                   a_max, u_exp, which,
                                                                   w0_fraction):
    w0 = w0_fraction * v_max * v_max
    rise = v_max * v_max - w0
    u_max = 2.0 * a_max * a_max / rise * 10.0 ** (abs(u_exp) if which in ("A|C", "C|D")
                                                   else -abs(u_exp) - 0.01)
    if which == "A|B":
        u_max = 2.0 * a_max * a_max / rise               # rho = 1 within rounding
        length = 10.0 * (rise / a_max + 2.0 * a_max / u_max)
    elif which == "A|C":
        length = rise / a_max + 2.0 * a_max / u_max
    elif which == "C|D":
        length = 4.0 * a_max / u_max
    else:
        length = 4.0 * math.sqrt(rise / (2.0 * u_max))
    check_back_to_back(c_planner, py_planner, (length, v_max, a_max, u_max, 0.0, w0))


@pytest.mark.cc
def test_rest_to_rest_is_divergent_and_w0_at_w_max_is_a_cruise(c_planner):
    code, rest = c_planner.plan(0.8, 0.5, 1.0, 20.0)
    assert code == 0 and rest["divergent"] and rest["duration_s"] == 0.0   # trajgen: inf
    assert rest["arc_times"][0] == rest["arc_times"][6] == 0.0
    assert all(t > 0.0 for t in rest["arc_times"][1:6])
    assert rest["arc_t"] == [0.0] * 8
    code, cruise = c_planner.plan(0.8, 0.5, 1.0, 20.0, 0.0, 0.25)       # w0 = v_max^2
    assert code == 0 and cruise["case"] == "B" and cruise["arc_lengths"][3] == 0.8
    assert cruise["duration_s"] == pytest.approx(0.8 / 0.5, rel=1e-15)


# --------------------------------------------------------------------------- refusals

NAN, INF = math.nan, math.inf
GOOD = (0.8, 0.5, 1.0, 20.0, 0.0, 0.0)
REFUSED = [
    *[(i, bad, code) for i, code in enumerate(("BAD_LENGTH", "BAD_V_MAX", "BAD_A_MAX",
                                                "BAD_U_MAX"))
      for bad in (0.0, -1.0, NAN, INF, -INF, 1e31, 1e-31)],
    *[(4, bad, "BAD_S0") for bad in (NAN, INF, -INF, 1e31)],
    *[(5, bad, "BAD_W0") for bad in (-1e-3, NAN, INF, 0.26, 1e-61)],
]


@pytest.mark.cc
@pytest.mark.parametrize(("index", "value", "code"), REFUSED)
def test_an_invalid_input_gets_its_error_code_and_no_nan(c_planner, py_planner, index, value,
                                                         code):
    inputs = list(GOOD)
    inputs[index] = value
    for planner in (c_planner.plan, py_planner.plan_profile):
        got, record = planner(*inputs)
        assert got == pp.ERROR_CODES[code]
        assert record["case"] is None and record["duration_s"] == 0.0
        assert all(x == 0.0 for name in TABLES for x in record[name])


@pytest.mark.cc
def test_a_start_that_loses_the_length_is_refused_as_trajgen_refuses_it(c_planner, py_planner):
    inputs = (1e-5, 0.5, 1.0, 20.0, 1e20, 0.0)
    assert c_planner.plan(*inputs)[0] == py_planner.plan_profile(*inputs)[0] \
        == pp.ERROR_CODES["LOSES_LENGTH"]
    from trajgen.errors import LimitError
    with pytest.raises(LimitError, match="loses L"):
        reference(*inputs)


# --------------------------------------------------------------------------- the checks can fail

# One problem per case (A, B, C, D), from rest and from a start speed.
FIXED = [(0.8, 0.5, 1.0, 20.0), (2.0, 0.5, 1.0, 2.0), (0.2, 0.5, 1.0, 20.0),
         (0.1, 0.5, 1.0, 20.0)]


def _caught(plan) -> int:
    """How many of the fixed problems the comparison flags."""
    flagged = 0
    for problem in FIXED:
        for w0 in (0.0, 0.01):
            inputs = (*problem, 0.0, w0)
            code, record = plan(*inputs)
            flagged += bool(code != 0 or mismatches(record, reference(*inputs), inputs))
    return flagged


def test_the_fixed_problems_cover_every_case_and_pass(py_planner):
    assert {str(reference(*p, 0.0, 0.0).case) for p in FIXED} == set(pp.CASES)
    assert _caught(py_planner.plan_profile) == 0


def test_a_wrong_printer_is_caught(model, monkeypatch, tmp_path):
    """The Python printer mutated to print asinh for asin (arc 3's time): flagged."""
    monkeypatch.setattr(pp._PyPrinter, "asin_name", "math.asinh")
    wrong = pp.load_python_planner(pp.print_python(model), tmp_path / "wrong.py")
    assert _caught(wrong.plan_profile) == len(FIXED) * 2


@pytest.mark.cc
def test_a_wrong_formula_in_the_c_is_caught(model, tmp_path):
    """Case C's h printed with a_max/u_max for 2 a_max/u_max: the C build flags case C."""
    case, block = model.cases[2]
    h = sp.Symbol("length_m", positive=True) / 2 - dv.a_max / dv.u_max
    wrong = tuple(replace(a, expr=h) if a.target == "h" else a for a in block)
    mutant = replace(model, cases=(*model.cases[:2], (case, wrong), *model.cases[3:]))
    planner = pp.build_c_planner(pp.print_c(mutant), tmp_path / "mutant")
    assert _caught(planner.plan) == 2                    # case C, from rest and from w0


@given(x=st.one_of(log_uniform(-20, 75), st.floats(0.0, 2.0)))
def test_the_printed_asinh_is_within_two_ulp_of_libm(py_planner, x):
    """``ep_asinh`` / ``_asinh`` (sqrt and log only, for Frama-C) against libm's asinh."""
    assert py_planner._asinh(x) == pytest.approx(math.asinh(x), rel=4.5e-16, abs=0.0)


def test_the_printed_asinh_of_nothing_is_zero(py_planner):
    assert py_planner._asinh(0.0) == py_planner._asinh(-1.0) == py_planner._asinh(math.nan) \
        == 0.0


@pytest.mark.cc
@pytest.mark.parametrize("closeness", [1e-3, 1e-6, 1e-9])
def test_a_start_speed_close_to_v_max_keeps_the_digits(c_planner, py_planner, closeness):
    """w0 -> w_max: the arcs from rest are short and asinh's argument small."""
    for length, u_max in ((0.8, 2.0), (0.8, 20.0), (0.05, 20.0)):
        check_back_to_back(c_planner, py_planner,
                           (length, 0.5, 1.0, u_max, 0.0, 0.25 * (1.0 - closeness)))


# --------------------------------------------------------------------------- Frama-C Eva

EVA_HARNESS = print_planner_harness("ep_profile.h")


def _eva(sources: pp.PlannerCSources, folder) -> tuple[int, str]:
    """Run Eva on the planner and the harness: (alarms, the precondition line)."""
    import shutil
    import subprocess

    frama_c = shutil.which("frama-c")
    if frama_c is None:
        pytest.fail("frama-c is missing: apt-get install frama-c-base (make test does it as "
                    "root)", pytrace=False)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / sources.header_name).write_text(sources.header)
    (folder / "ep_profile.c").write_text(sources.source)
    (folder / "harness.c").write_text(EVA_HARNESS)
    run = subprocess.run([frama_c, "-eva", "-eva-precision", "1", str(folder / "harness.c"),
                          str(folder / "ep_profile.c"), f"-cpp-extra-args=-I{folder}"],
                         capture_output=True, text=True, timeout=120)
    summary = run.stdout + run.stderr
    found = re.search(r"(\d+) alarms? generated|No alarms? generated", summary)
    assert run.returncode == 0 and found, summary[-2000:]
    alarms = int(found.group(1)) if found.group(1) else 0
    preconditions = re.search(r"Preconditions\s+(\d+) valid\s+(\d+) unknown\s+(\d+) invalid",
                              summary)
    assert preconditions, summary[-2000:]
    return alarms, preconditions.group(0)


@pytest.mark.cc
def test_eva_finds_no_alarm_and_proves_every_precondition(model, tmp_path, monkeypatch):
    """Frama-C Eva, every input over the whole double range: 0 alarms, every libc
    precondition (sqrt, log, asin) valid (issue 10 §2, ``eva``). Printed without the sqrt
    clamps, the same run reports what the clamps prevent."""
    alarms, preconditions = _eva(pp.print_c(model), tmp_path / "planner")
    valid, unknown, invalid = map(int, re.findall(r"\d+", preconditions))
    assert alarms == 0 and valid > 0 and unknown == invalid == 0, preconditions

    monkeypatch.setattr(pp._CPrinter, "nonneg_name", "")
    alarms, preconditions = _eva(pp.print_c(model), tmp_path / "unclamped")
    _, unknown, invalid = map(int, re.findall(r"\d+", preconditions))
    assert alarms + unknown + invalid > 0, preconditions


# --------------------------------------------------------------------------- the benchmark

@pytest.mark.cc
def test_the_benchmark_measures_every_row_and_checks_what_it_times():
    """benchmarks/bench_codegen_profile.py's measure, small, in this process (the model is
    cached): every row timed on both sets, the ratios from those rows, the C checked."""
    from benchmarks.bench_codegen_profile import measure

    report = measure(40, 2)
    for name in ("mixed", "bench_profile"):
        seconds, ratios = report[name]["seconds_per_plan"], report[name]["ratios"]
        assert len(seconds) == 7 and all(s > 0.0 for s in seconds.values())
        ruckig = seconds["ruckig calculate (j = u v)"]
        assert ratios["generated C in a C loop / ruckig"] == \
            seconds["generated C, C loop (rest to rest)"] / ruckig
    assert sum(report["cases"].values()) == 40 and report["checks"]["ruckig_working"] == "40/40"
    assert report["checks"]["c_against_trajgen_max_relative"] < 1e-12
