"""An example infomotiv plugin package: copy it to start your own.

It registers, through entry points in its ``pyproject.toml``:

* the estimator ``example-gaussian`` (:class:`~.gaussian.GaussianEstimator`), closed-form
  entropy and mutual information of a Gaussian fit;
* the learner ``one-plus-one-es`` (:class:`~.es.OnePlusOneES`), a (1+1)
  evolution strategy with the 1/5 success rule;
* the task ``pendulum-swingup`` (:class:`~.pendulum.PendulumSwingUp`), a
  torque-limited pendulum swing-up.

Each passes infomotiv's conformance suite (``infomotiv.testing``) in this
package's own tests.
"""

__version__ = "0.1.0"
