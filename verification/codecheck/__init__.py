"""Gates on generated code (issue 10 §2): each check proves or measures one property of
what :mod:`codegen` printed and reports pass/fail with its figures.

Layer 4 of ARCHITECTURE.md: it may import :mod:`codegen` (and everything below it), never
:mod:`eventplan`.
"""
