"""Conformance suites for every kind of plugin, and hypothesis strategies.

The built-ins pass these suites in infomotiv's own tests; a third-party
package runs them from its pytest on its own classes. Each ``check_<kind>``
takes a *factory*, a zero-argument callable that returns a fresh object
(always with the same parameters), and raises ``AssertionError`` naming the
first failed property; ``<kind>_checks()`` yields the single checks, for one
pytest case each::

    import pytest
    from infomotiv.testing import check_estimator, estimator_checks

    def test_my_estimator():
        check_estimator(lambda: MyEstimator(k=3))

    @pytest.mark.parametrize("check", estimator_checks(), ids=lambda c: c.__name__)
    def test_my_estimator_one_check_at_a_time(check):
        check(lambda: MyEstimator(k=3))

:mod:`infomotiv.testing.strategies` has hypothesis strategies for sensor
streams; it is the only part that needs ``hypothesis``.
"""

from ._combiner import COMBINER_CHECKS, check_combiner, combiner_checks
from ._engine import ENGINE_CHECKS, check_engine, engine_checks
from ._estimator import ESTIMATOR_CHECKS, check_estimator, estimator_checks
from ._learner import LEARNER_CHECKS, check_learner, learner_checks
from ._task import TASK_CHECKS, check_task, task_checks

__all__ = [
    "check_estimator", "check_learner", "check_task", "check_combiner", "check_engine",
    "estimator_checks", "learner_checks", "task_checks", "combiner_checks", "engine_checks",
    "ESTIMATOR_CHECKS", "LEARNER_CHECKS", "TASK_CHECKS", "COMBINER_CHECKS", "ENGINE_CHECKS",
]  # fmt: skip
