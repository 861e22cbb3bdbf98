"""Experiments: one learning run (:func:`run`) and its record on disk.

>>> from infomotiv import experiments
>>> res = experiments.run(task="cartpole-swingup", irf="pi", gamma=0.0125,
...                       batches=10, seed=0)                  # doctest: +SKIP
"""

from .run import IRFS, PAPER_PGPE, RunResult, load_result, run, run_id, save_result

__all__ = ["run", "RunResult", "save_result", "load_result", "run_id", "IRFS", "PAPER_PGPE"]
