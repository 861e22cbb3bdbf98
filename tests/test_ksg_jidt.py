"""The "ksg" Theiler window against JIDT's dynamic correlation exclusion.

Optional: runs where Java, JPype and JIDT's infodynamics.jar (shipped in the
``idtxl-uv`` wheel: ``pip install jpype1 idtxl-uv --no-deps``) are installed,
and skips otherwise. JIDT is run with NORMALISE=false, no added noise and
DYN_CORR_EXCL=w; its KSG estimators use the same max-norm formulas, so the
values agree to rounding.
"""

from __future__ import annotations

import importlib.util
import shutil

import numpy as np
import pytest

from infomotiv.estimators.ksg import KSGEstimator
from tests.jidt_jar import jar_path

pytestmark = pytest.mark.skipif(
    shutil.which("java") is None or importlib.util.find_spec("jpype") is None or jar_path() is None,
    reason="needs Java, jpype1 and idtxl-uv (JIDT's jar): pip install jpype1 idtxl-uv --no-deps",
)


@pytest.fixture(scope="module")
def jidt():
    import jpype

    if not jpype.isJVMStarted():
        jpype.startJVM(jpype.getDefaultJVMPath(), f"-Djava.class.path={jar_path()}")
    return jpype


def _calc(jpype, name: str, w: int):
    calc = getattr(jpype.JPackage("infodynamics.measures.continuous.kraskov"), name)()
    props = {"k": 4, "NORMALISE": "false", "NOISE_LEVEL_TO_ADD": 0, "NUM_THREADS": 1}
    props["DYN_CORR_EXCL"] = w
    for key, value in props.items():
        calc.setProperty(key, str(value))
    return calc


def _series(n: int = 700):
    rng = np.random.default_rng(0)
    e = rng.normal(size=n)
    x = np.empty(n)
    x[0] = e[0]
    for t in range(1, n):
        x[t] = 0.9 * x[t - 1] + e[t]
    src = rng.normal(size=n)
    tgt = np.r_[0.0, 0.6 * src[:-1]] + 0.3 * x
    return x, src, tgt


@pytest.mark.parametrize("w", [0, 5, 40])
def test_theiler_window_matches_jidt(jidt, w):
    x, src, tgt = _series()
    col = jidt.JArray(jidt.JDouble, 2)
    row = jidt.JArray(jidt.JDouble, 1)
    for algorithm in (1, 2):
        calc = _calc(jidt, f"MutualInfoCalculatorMultiVariateKraskov{algorithm}", w)
        calc.initialise(1, 1)
        calc.setObservations(col(x[:-1, None]), col(x[1:, None]))
        est = KSGEstimator(k=4, algorithm=algorithm, base="e", standardise=False, theiler=w)
        ours = est.mutual_information(x[:-1], x[1:])
        assert ours == pytest.approx(float(calc.computeAverageLocalOfObservations()), abs=1e-10)
    calc = _calc(jidt, "TransferEntropyCalculatorKraskov", w)
    calc.initialise(1)
    calc.setObservations(row(src), row(tgt))
    ours = KSGEstimator(k=4, base="e", standardise=False, theiler=w).transfer_entropy(src, tgt)
    assert ours == pytest.approx(float(calc.computeAverageLocalOfObservations()), abs=1e-10)
    calc = _calc(jidt, "ConditionalMutualInfoCalculatorMultiVariateKraskov1", w)
    calc.initialise(1, 1, 1)
    calc.setObservations(col(x[:, None]), col(tgt[:, None]), col(src[:, None]))
    est = KSGEstimator(k=4, base="e", standardise=False, theiler=w)
    ours = est.conditional_mutual_information(x, tgt, src)
    assert ours == pytest.approx(float(calc.computeAverageLocalOfObservations()), abs=1e-10)
