"""Hypothesis profiles, and the seed property tests run with.

Profiles: ``dev`` (default: hypothesis's own random seed per run and its
example database) and ``ci`` (``CI`` set). Under ``ci`` every property test
draws from one seed that is fixed for a UTC day and changes the next, so CI
runs are reproducible yet do not see the same handful of examples forever
(``derandomize=True`` did: a seed from each test's source). The seed is printed
in pytest's header; replay a failure with ``--hypothesis-seed=<seed>`` (or set
``INFOMOTIV_HYPOTHESIS_SEED``). Tests that set no ``max_examples`` run
hypothesis's default 100.
"""

import datetime
import os

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci", derandomize=False, database=None, deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)  # fmt: skip
settings.register_profile("dev", deadline=None, suppress_health_check=[HealthCheck.too_slow])
PROFILE = "ci" if os.environ.get("CI") else os.environ.get("HYPOTHESIS_PROFILE", "dev")
settings.load_profile(PROFILE)


def rotating_seed(today: datetime.date | None = None) -> int:
    """The day's seed of the ``ci`` profile: YYYYMMDD of the UTC date."""
    today = today or datetime.datetime.now(datetime.timezone.utc).date()
    return int(today.strftime("%Y%m%d"))


@pytest.hookimpl(tryfirst=True)
def pytest_configure(config):
    # runs before hypothesis's plugin reads --hypothesis-seed
    if config.getoption("hypothesis_seed", None) is not None:
        return
    seed = os.environ.get("INFOMOTIV_HYPOTHESIS_SEED")
    if seed is None and PROFILE == "ci":
        seed = str(rotating_seed())
    if seed is not None:
        config.option.hypothesis_seed = seed


def pytest_report_header(config):
    seed = config.getoption("hypothesis_seed", None)
    if seed is None:
        return f"hypothesis profile {PROFILE}: random seed (see a failure's reproduce line)"
    return f"hypothesis profile {PROFILE}, seed {seed} (replay: --hypothesis-seed={seed})"
