"""Where a warning points: the test that called the library, not the library."""

from __future__ import annotations

from pathlib import Path


def points_at_caller(w, test_file: str) -> bool:
    """The warning ``w`` names ``test_file`` as its place (its ``stacklevel`` reaches
    the caller). Under mutmut, whose trampoline is one more frame between the caller
    and the function, the trampoline's file is accepted too: mutmut's own module
    (mutmut 3.8) or the mutated copy of the module under ``mutants/`` (mutmut 3.10
    writes the trampoline into it)."""
    parts = Path(w.filename).parts
    return w.filename == test_file or "mutmut" in parts or "mutants" in parts
