"""``infomotiv plugins [--json]``: every registered name of every kind.

One line (or, with ``--json``, one object) per name: kind, name, the
distribution that provides it and its version, and ``ok`` or
``failed: <reason>`` for a plugin that does not load. Loading is tried for
each name on its own, so one broken plugin is reported and the rest listed.
"""

from __future__ import annotations

import json
from dataclasses import asdict

import click

__all__ = ["plugins_command", "plugin_rows", "KINDS"]

#: the modules holding the registry of each plugin kind, in the order listed
KINDS = (
    "infomotiv.estimators",
    "infomotiv.learners",
    "infomotiv.tasks",
    "infomotiv.combiners",
    "infomotiv.experiments.engines",
)

_KEYS = ("kind", "name", "distribution", "version", "status")


def plugin_rows() -> list[dict[str, str | None]]:
    """One dict per registered name, keys ``kind, name, distribution, version, status``."""
    import importlib

    rows = []
    for module in KINDS:
        registry = importlib.import_module(module).registry
        for info in registry.describe():
            rows.append({k: asdict(info)[k] for k in _KEYS})
    return rows


@click.command("plugins")
@click.option("--json", "as_json", is_flag=True, help="Print a JSON list of objects.")
def plugins_command(as_json: bool) -> None:
    """List every registered estimator, learner, task, combiner and engine."""
    rows = plugin_rows()
    if as_json:
        click.echo(json.dumps(rows, indent=2))
        return
    table = [[str(r[k] if r[k] is not None else "-") for k in _KEYS] for r in rows]
    widths = [max(len(k), *(len(t[i]) for t in table)) for i, k in enumerate(_KEYS)]
    for line in [list(_KEYS), *table]:
        click.echo("  ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)).rstrip())
