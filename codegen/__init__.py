"""codegen: the controller printed to C99 and Python from one description (issue 10).

So far the supervisor: :func:`codegen.supervisor.supervisor_model` describes a net's tables,
:mod:`codegen.c_printer` and :mod:`codegen.py_printer` print them, :mod:`codegen.build`
compiles the C (cffi, API mode) and loads the Python.
"""
