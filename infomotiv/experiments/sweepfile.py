"""Sweep files: a sweep written down as TOML, and the paper's experiments shipped as such.

::

    [run]
    task = "cartpole-swingup"
    learner = "pgpe"
    estimator = "binned"
    combiner = "linear"
    batches = 10000
    [task_params]
    controller = "B"
    [grid]
    irf = ["pi", "entropy"]
    gamma = [0.0, 0.0125, 0.025, 0.0375, 0.05]
    seed = "0..99"

``[run]`` holds :func:`~infomotiv.experiments.run` arguments, ``[task_params]``,
``[learner_params]``, ``[estimator_params]`` and ``[combiner_params]`` the
components' parameters, ``[grid]`` the axes: any run argument or a dotted
``*_params`` key (``"task_params.angle_input" = ["wrapped", "unwrapped"]``)
with a list of values; ``seed = "0..99"`` is the seeds 0 to 99, both ends
included. ``irf = "none"`` is a run without an intrinsic reward. An optional
top-level ``description`` says what the sweep is.

The paper's experiments (Zahedi, Martius & Ay 2013) are package data, named
``paper:cartpole-A`` to ``-D``, ``paper:hexapod-locomotion`` and
``paper:hexapod-rescue-h0``, ``-h0.1``, ``-h0.2`` (:func:`paper_names`).

:meth:`SweepSpec.scaled` makes a reduced version: with factor F, the first
``max(1, ceil(F * n))`` of the n seeds and ``max(1, ceil(F * B))`` batches of B.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from .sweep import _DICT_ARGS, grid

__all__ = ["SweepSpec", "SweepFileError", "load", "paper_names", "RUN_KEYS"]

#: the run() arguments a sweep file may set ([run] or [grid])
RUN_KEYS = (
    "task", "learner", "irf", "estimator", "combiner", "gamma", "batches", "seed", "save_every",
)  # fmt: skip
_TABLES = ("run", *_DICT_ARGS, "grid")
_PAPER = "paper:"


class SweepFileError(ValueError):
    """A sweep file that cannot be used; the message names the file and the key."""


@dataclass
class SweepSpec:
    """A sweep: fixed run arguments and grid axes (see the module docstring).

    Attributes
    ----------
    source : the file path or ``paper:NAME`` it was read from.
    fixed : run keyword arguments shared by every run (``*_params`` as dicts).
    axes : axis name (a run argument or ``*_params.key``) -> list of values,
        in the file's order (the last varies fastest).
    description : the file's ``description``, if any.
    """

    source: str
    fixed: dict[str, Any] = field(default_factory=dict)
    axes: dict[str, list[Any]] = field(default_factory=dict)
    description: str = ""

    def configs(self) -> list[dict[str, Any]]:
        """The :func:`~infomotiv.experiments.run` keyword dicts of every run."""
        out = []
        for combo in grid(**{k: list(v) for k, v in self.axes.items()}):
            kw = {k: (dict(v) if isinstance(v, dict) else v) for k, v in self.fixed.items()}
            for key, value in combo.items():
                table, dot, param = key.partition(".")
                if dot:
                    kw.setdefault(table, {})[param] = value
                else:
                    kw[key] = value
            out.append(kw)
        return out

    def override(self, **values: Any) -> SweepSpec:
        """A copy with ``values`` replacing the file's (a list is an axis, else fixed)."""
        fixed, axes = dict(self.fixed), dict(self.axes)
        for key, value in values.items():
            fixed.pop(key, None)
            axes.pop(key, None)
            if isinstance(value, (list, tuple, range)):
                axes[key] = list(value)
            else:
                fixed[key] = value
        return SweepSpec(self.source, fixed, axes, self.description)

    def scaled(self, factor: float) -> SweepSpec:
        """A reduced sweep: ``max(1, ceil(F n))`` first seeds, ``max(1, ceil(F B))`` batches."""
        if isinstance(factor, bool) or not isinstance(factor, (int, float)):
            raise TypeError(f"scale must be a number, got {factor!r}")
        if not (0.0 < factor <= 1.0):
            raise ValueError(f"scale must be in (0, 1], got {factor}")
        spec = SweepSpec(self.source, dict(self.fixed), dict(self.axes), self.description)
        if "seed" in spec.axes:
            seeds = spec.axes["seed"]
            spec.axes["seed"] = seeds[: max(1, math.ceil(factor * len(seeds)))]
        if "batches" in spec.axes:
            spec.axes["batches"] = [max(1, math.ceil(factor * b)) for b in spec.axes["batches"]]
        elif spec.fixed.get("batches") is not None:
            spec.fixed["batches"] = max(1, math.ceil(factor * spec.fixed["batches"]))
        else:
            raise SweepFileError(
                f"{self.source}: scaling needs the batch count; set batches in [run] (or --batches)"
            )
        return spec


def paper_names() -> list[str]:
    """The shipped paper experiments, as ``paper:NAME``."""
    root = resources.files(__package__).joinpath("paper")
    return sorted(
        _PAPER + p.name[: -len(".toml")] for p in root.iterdir() if p.name.endswith(".toml")
    )


def load(source: str | Path) -> SweepSpec:
    """Read a sweep file (a path) or a shipped experiment (``"paper:NAME"``)."""
    text, where = _read(source)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SweepFileError(f"{where}: not valid TOML ({exc})") from None
    return _parse(doc, where)


def _read(source: str | Path) -> tuple[str, str]:
    src = str(source)
    if src.startswith(_PAPER):
        name = src[len(_PAPER) :]
        res = resources.files(__package__).joinpath("paper", f"{name}.toml")
        if not name or "/" in name or not res.is_file():
            raise SweepFileError(
                f"unknown paper experiment {src!r}; known: {', '.join(paper_names())}"
            )
        return res.read_text(encoding="utf-8"), src
    path = Path(src)
    try:
        return path.read_text(encoding="utf-8"), src
    except FileNotFoundError:
        raise SweepFileError(f"{src}: no such sweep file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepFileError(f"{src}: cannot be read ({exc})") from None


def _parse(doc: dict[str, Any], where: str) -> SweepSpec:
    description = doc.pop("description", "")
    if not isinstance(description, str):
        raise SweepFileError(f"{where}: description must be a string")
    for key, value in doc.items():
        if key not in _TABLES or not isinstance(value, dict):
            what = f"table [{key}]" if isinstance(value, dict) else f"top-level key {key!r}"
            tables = ", ".join(f"[{t}]" for t in _TABLES)
            raise SweepFileError(f"{where}: unknown {what}; expected the tables {tables}")
    fixed: dict[str, Any] = {}
    for key, value in doc.get("run", {}).items():
        if key not in RUN_KEYS:
            raise SweepFileError(
                f"{where}: [run] {key}: not a run argument; expected one of {', '.join(RUN_KEYS)}"
            )
        fixed[key] = _value(key, value, where, "[run]")
    for table in _DICT_ARGS:
        if table in doc:
            fixed[table] = dict(doc[table])
    axes: dict[str, list[Any]] = {}
    for key, values in doc.get("grid", {}).items():
        table, dot, param = key.partition(".")
        if dot:
            if table not in _DICT_ARGS or not param:
                raise SweepFileError(
                    f"{where}: [grid] {key}: a dotted axis must be one of "
                    f"{', '.join(t + '.NAME' for t in _DICT_ARGS)}"
                )
            if param in fixed.get(table, {}):
                raise SweepFileError(f"{where}: [grid] {key}: also set in [{table}]")
        elif key not in RUN_KEYS:
            raise SweepFileError(
                f"{where}: [grid] {key}: not a run argument; expected one of "
                f"{', '.join(RUN_KEYS)} or a dotted *_params key"
            )
        elif key in fixed:
            raise SweepFileError(f"{where}: [grid] {key}: also set in [run]")
        if key == "seed" and isinstance(values, str):
            values = _seed_range(values, where)
        if not isinstance(values, list) or not values:
            raise SweepFileError(
                f"{where}: [grid] {key}: expected a non-empty list of values"
                + (' or "A..B"' if key == "seed" else "")
                + f", got {values!r}"
            )
        axes[key] = [_value(key, v, where, "[grid]") for v in values]
    if "task" not in fixed:
        raise SweepFileError(f'{where}: [run] task: missing (e.g. task = "cartpole-swingup")')
    return SweepSpec(where, fixed, axes, description)


def _seed_range(text: str, where: str) -> list[int]:
    lo, sep, hi = text.partition("..")
    try:
        a, b = int(lo), int(hi)
    except ValueError:
        a = b = -1
    if not sep or a < 0 or b < a:
        raise SweepFileError(
            f'{where}: [grid] seed: expected "A..B" with 0 <= A <= B (both included), got {text!r}'
        )
    return list(range(a, b + 1))


def _value(key: str, value: Any, where: str, table: str) -> Any:
    """A run argument's value, checked where a bad one would only fail inside a worker."""
    bad = None
    if key == "irf":
        if value == "none":
            return None
        if value not in ("pi", "entropy"):
            bad = 'expected "pi", "entropy" or "none"'
    elif key == "gamma":
        if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value):
            bad = "expected a number"
        else:
            return float(value)
    elif key in ("seed", "batches", "save_every"):
        low = 0 if key == "seed" else 1
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            bad = f"expected an integer >= {low}"
    elif key in ("task", "learner", "estimator", "combiner") and not isinstance(value, str):
        bad = "expected a registered name (a string)"
    if bad:
        raise SweepFileError(f"{where}: {table} {key}: {bad}, got {value!r}")
    return value
