"""Data bundled with infomotiv.

:func:`example_pole_angle` is the trace ``infomotiv estimate`` reads when it is
given no file.
"""

from __future__ import annotations

from importlib import resources

import numpy as np

__all__ = ["example_pole_angle", "example_path"]

_POLE_ANGLE = "example_pole_angle.npy"


def example_path(name: str = _POLE_ANGLE) -> str:
    """The file system path of the bundled file ``name``."""
    path = resources.files(__name__) / name
    if not path.is_file():
        raise ValueError(f"no bundled data file {name!r}; there is {_POLE_ANGLE!r}")
    return str(path)


def example_pole_angle() -> np.ndarray:
    """The bundled pole-angle trace of a swinging, driven pendulum: (2000,)
    float64, radians wrapped to [-pi, pi], one value per time step. A fresh
    array on every call."""
    return np.load(example_path())
