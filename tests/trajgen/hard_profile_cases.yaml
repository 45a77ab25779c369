# Hard cases for trajgen's planners (toppra keeps its robustness problems this way).
#
# Provenance: each expectation is worked out by hand from the case formulas of
# SPEC §2.2 / trajgen.derivation (alpha = a_max/u_max, rho = u_max W / (2 a_max^2),
# W = w_max - w0), or, for bound: jerk, from the classic 7-segment formulas, and is
# checked against ruckig by the test. Every case is also run through the generic checks
# (bounds, boundary conditions, continuity, t(s) increasing, s(t(s)) = s).
#
# Keys: id, why, bound (u | jerk), length, v_max, a_max, u_max | j_max, optional
# regularisation {kind: w0 | delta | bias, value}, and expect: case (or case_in),
# arc_lengths (r, h, r, c, r, h, r), duration, rel (tolerance, default 1e-12).

- id: paper-case-a
  why: "the paper's table, all numbers exact in binary"
  bound: u
  length: 10.0
  v_max: 2.0
  a_max: 1.0
  u_max: 1.0
  expect: {case: A, arc_lengths: [1, 1, 1, 4, 1, 1, 1]}

- id: rho-one
  why: "A|B threshold, w_max = 2 a^2 / u exactly (v_max = 2, a_max = 2, u_max = 2)"
  bound: u
  length: 10.0
  v_max: 2.0
  a_max: 2.0
  u_max: 2.0
  expect: {case_in: [A, B], arc_lengths: [1, 0, 1, 6, 1, 0, 1]}

- id: rho-one-minus
  why: "just below rho = 1, case B with r = sqrt(W / (2 u)) a hair under alpha"
  bound: u
  length: 10.0
  v_max: 1.9999999999
  a_max: 2.0
  u_max: 2.0
  expect: {case: B, arc_lengths: [0.99999999995, 0, 0.99999999995, 6.0000000002,
                                  0.99999999995, 0, 0.99999999995], rel: 1.0e-9}

- id: a-c-threshold
  why: "L = W/a + 2 alpha exactly, cruise of zero length"
  bound: u
  length: 6.0
  v_max: 2.0
  a_max: 1.0
  u_max: 1.0
  expect: {case_in: [A, C], arc_lengths: [1, 1, 1, 0, 1, 1, 1]}

- id: c-d-threshold
  why: "L = 4 alpha exactly, h = 0"
  bound: u
  length: 4.0
  v_max: 2.0
  a_max: 1.0
  u_max: 1.0
  expect: {case_in: [C, D], arc_lengths: [1, 0, 1, 0, 1, 0, 1]}

- id: b-d-threshold
  why: "L = 2 sqrt(2 W / u) exactly (W = 2, u = 1 gives L = 4, r = 1)"
  bound: u
  length: 4.0
  v_max: 1.4142135623730951
  a_max: 10.0
  u_max: 1.0
  expect: {case_in: [B, D], arc_lengths: [1, 0, 1, 0, 1, 0, 1], rel: 1.0e-9}

- id: stiff-u
  why: "u_max / a_max = 1e+6, the +-u arcs are a millionth of the path"
  bound: u
  length: 1.0
  v_max: 0.5
  a_max: 1.0
  u_max: 1.0e+6
  expect: {case: A, arc_lengths: [1.0e-6, 0.124999, 1.0e-6, 0.749998, 1.0e-6, 0.124999,
                                  1.0e-6]}

- id: soft-u
  why: "u_max tiny, no limit is reached (r = L/4)"
  bound: u
  length: 1.0
  v_max: 1.0
  a_max: 1.0
  u_max: 1.0e-6
  expect: {case: D, arc_lengths: [0.25, 0, 0.25, 0, 0.25, 0, 0.25]}

- id: huge-length
  why: "L = 1e+6 m with centimetre limits, case B (r = sqrt(1e-4 / 0.02))"
  bound: u
  length: 1.0e+6
  v_max: 0.01
  a_max: 0.01
  u_max: 0.01
  regularisation: {kind: w0, value: 1.0e-10}
  expect: {case: B}

- id: tiny-length
  why: "L = 1e-9 m against metre-scale limits"
  bound: u
  length: 1.0e-9
  v_max: 1.0
  a_max: 1.0
  u_max: 1.0
  regularisation: {kind: delta, value: 1.0e-12}
  expect: {case: D, arc_lengths: [2.5e-10, 0, 2.5e-10, 0, 2.5e-10, 0, 2.5e-10]}

- id: large-scale
  why: "kilometre-scale numbers far from 1; rho = 500, L >= W/a + 2 alpha = 100.2: case A"
  bound: u
  length: 1.0e+4
  v_max: 1.0e+3
  a_max: 1.0e+4
  u_max: 1.0e+5
  regularisation: {kind: bias, value: 1.0}
  expect: {case: A, arc_lengths: [0.1, 49.9, 0.1, 9899.8, 0.1, 49.9, 0.1], rel: 1.0e-12}

- id: pure-cruise
  why: "w0 = w_max, nothing to accelerate: duration L / v_max exactly"
  bound: u
  length: 3.0
  v_max: 2.0
  a_max: 1.0
  u_max: 1.0
  regularisation: {kind: w0, value: 4.0}
  expect: {case: B, arc_lengths: [0, 0, 0, 3, 0, 0, 0], duration: 1.5}

- id: nearly-cruise
  why: "w0 a hair below w_max, arcs of 1e-6 relative length"
  bound: u
  length: 3.0
  v_max: 2.0
  a_max: 1.0
  u_max: 1.0
  regularisation: {kind: w0, value: 3.999999999999}
  expect: {case: B, duration: 1.5, rel: 1.0e-9}

- id: delta-near-half
  why: "the truncation leaves only a sliver around the midpoint"
  bound: u
  length: 2.0
  v_max: 2.0
  a_max: 1.0
  u_max: 1.0
  regularisation: {kind: delta, value: 0.999999}
  expect: {case: D}

- id: tiny-bias
  why: "b = 1e-12: the duration is finite but huge, ~ (2/sqrt(u)) ln(r sqrt(u) / b)"
  bound: u
  length: 10.0
  v_max: 2.0
  a_max: 1.0
  u_max: 1.0
  regularisation: {kind: bias, value: 1.0e-12}
  expect: {case: A}

- id: huge-bias
  why: "b >> v_max, the bias dominates: duration -> L / b"
  bound: u
  length: 10.0
  v_max: 2.0
  a_max: 1.0
  u_max: 1.0
  regularisation: {kind: bias, value: 1.0e+6}
  expect: {case: A}

- id: jerk-case-a
  why: "T1 = T2 = 1, T4 = 2 (exact)"
  bound: jerk
  length: 10.0
  v_max: 2.0
  a_max: 1.0
  j_max: 1.0
  expect: {case: A, duration: 8.0}

- id: jerk-a-b-threshold
  why: "j v_max = a_max^2 exactly, T1 = 1, T2 = 0, T4 = (10 - 2) / 1: 4 + 8 = 12 s"
  bound: jerk
  length: 10.0
  v_max: 1.0
  a_max: 1.0
  j_max: 1.0
  expect: {case_in: [A, B], duration: 12.0}

- id: jerk-c-d-threshold
  why: "L = 2 a^3 / j^2 exactly, T1 = 1, T2 = 0"
  bound: jerk
  length: 2.0
  v_max: 5.0
  a_max: 1.0
  j_max: 1.0
  expect: {case_in: [C, D], duration: 4.0}

- id: jerk-stiff
  why: "j_max = 1e+5 against unit limits, jerk arcs of 1e-5 s"
  bound: jerk
  length: 1.0
  v_max: 0.5
  a_max: 1.0
  j_max: 1.0e+5
  expect: {case: A}

- id: jerk-short
  why: "a micrometre move, case D"
  bound: jerk
  length: 1.0e-6
  v_max: 1.0
  a_max: 1.0
  j_max: 1.0
  expect: {case: D, duration: 0.0317480210393640, rel: 1.0e-12}
