"""Option parsing shared by the commands: ``NAME=VALUE`` parameters and the
learner / estimator / combiner choices of ``run`` and ``sweep``."""

from __future__ import annotations

import ast
from typing import Any

import click

__all__ = ["parse_param", "parse_params", "component_options", "component_kwargs"]


def parse_param(text: str) -> tuple[str, Any]:
    """``name=value`` with value read as a Python literal where possible."""
    name, sep, raw = text.partition("=")
    name = name.strip()
    if not sep or not name.isidentifier():
        raise click.BadParameter(f"expected name=value, got {text!r}", param_hint="--param")
    raw = raw.strip()
    lowered = raw.lower()
    if lowered in ("true", "false"):
        return name, lowered == "true"
    if lowered in ("none", "null"):
        return name, None
    try:
        return name, ast.literal_eval(raw)
    except (ValueError, SyntaxError):
        return name, raw


def parse_params(items: tuple[str, ...], option: str) -> dict[str, Any]:
    """Repeated ``NAME=VALUE`` options as a dict; errors name ``option``."""
    out: dict[str, Any] = {}
    for text in items:
        try:
            name, value = parse_param(text)
        except click.BadParameter as exc:
            raise click.BadParameter(exc.format_message(), param_hint=option) from None
        out[name] = value
    return out


_COMPONENT_OPTIONS = (
    click.option("--learner", default="pgpe", show_default=True, help="Registered learner."),
    click.option("--estimator", default=None, help="Registered estimator (default: the task's)."),
    click.option("--combiner", default="linear", show_default=True, help="Registered combiner."),
    click.option("--task-param", "task_params", multiple=True, metavar="NAME=VALUE"),
    click.option("--learner-param", "learner_params", multiple=True, metavar="NAME=VALUE"),
    click.option("--estimator-param", "estimator_params", multiple=True, metavar="NAME=VALUE"),
    click.option("--combiner-param", "combiner_params", multiple=True, metavar="NAME=VALUE"),
)


def component_options(f):
    """The learner/estimator/combiner choices and their NAME=VALUE parameters."""
    for option in reversed(_COMPONENT_OPTIONS):
        f = option(f)
    return f


def component_kwargs(
    learner: str, estimator: str | None, combiner: str, task_params: tuple[str, ...],
    learner_params: tuple[str, ...], estimator_params: tuple[str, ...],
    combiner_params: tuple[str, ...],
) -> dict[str, Any]:  # fmt: skip
    """The :func:`~infomotiv.experiments.run` arguments of :func:`component_options`."""
    return {
        "learner": learner, "estimator": estimator, "combiner": combiner,
        "task_params": parse_params(task_params, "--task-param"),
        "learner_params": parse_params(learner_params, "--learner-param"),
        "estimator_params": parse_params(estimator_params, "--estimator-param"),
        "combiner_params": parse_params(combiner_params, "--combiner-param"),
    }  # fmt: skip
