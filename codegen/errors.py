"""The root of the code generator's exception tree."""

from __future__ import annotations

__all__ = ["CodegenError"]


class CodegenError(ValueError):
    """A model the generator cannot print, or generated code that cannot be built."""
