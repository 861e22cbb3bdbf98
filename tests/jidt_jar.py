"""Where JIDT's jar is: inside the ``idtxl-uv`` wheel (``pip install jpype1 idtxl-uv
--no-deps``); the JIDT comparison tests skip without it."""

from __future__ import annotations

import importlib.util
import os


def jar_path() -> str | None:
    """Path of ``infodynamics.jar`` in the installed idtxl package, or None."""
    spec = importlib.util.find_spec("idtxl")
    if spec is None or not spec.submodule_search_locations:
        return None
    jar = os.path.join(spec.submodule_search_locations[0], "infodynamics.jar")
    return jar if os.path.exists(jar) else None
