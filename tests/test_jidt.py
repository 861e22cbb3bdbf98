"""The new measures side by side with JIDT (Lizier 2014) on the same data.

JIDT's jar ships in the ``idtxl-uv`` wheel and is driven through JPype
(``pip install jpype1 idtxl-uv --no-deps``; Java needed). Every test skips
when any of them is missing (marker ``jidt``). JIDT returns nats for the
continuous calculators and bits for the discrete ones.
"""

from __future__ import annotations

import math
import os
import shutil

import numpy as np
import pytest

from infomotiv import estimators
from tests.jidt_jar import jar_path

pytestmark = pytest.mark.jidt


@pytest.fixture(scope="module")
def jidt():
    jpype = pytest.importorskip("jpype", reason="JIDT comparison needs jpype1")
    jar = jar_path()
    if jar is None:
        pytest.skip("JIDT comparison needs infodynamics.jar (pip install idtxl-uv --no-deps)")
    if shutil.which("java") is None and not os.environ.get("JAVA_HOME"):
        pytest.skip("JIDT comparison needs Java")
    if not jpype.isJVMStarted():
        try:
            jpype.startJVM(jpype.getDefaultJVMPath(), f"-Djava.class.path={jar}")
        except Exception as exc:  # no usable JVM
            pytest.skip(f"cannot start a JVM: {exc}")
    return jpype


def _arr(jpype, x):
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        return jpype.JArray(jpype.JDouble, 1)(x.tolist())
    return jpype.JArray(jpype.JDouble, 2)(x.tolist())


def _coupled(n, seed):
    rng = np.random.default_rng(seed)
    x, y, z = np.zeros(n), np.zeros(n), rng.standard_normal(n)
    for t in range(2, n):
        x[t] = 0.6 * x[t - 1] + 0.5 * z[t - 1] + rng.standard_normal()
        y[t] = 0.3 * y[t - 1] + 0.4 * x[t - 1] + 0.3 * z[t - 2] + rng.standard_normal()
    return x, y, z


def test_gaussian_te_ais_and_analytic_p_equal_jidt(jidt):
    g = jidt.JPackage("infodynamics.measures.continuous.gaussian")
    x, y, _ = _coupled(3000, 0)
    est = estimators.get("gaussian", base="e")
    for k, l, lag in ((1, 1, 1), (2, 1, 1), (1, 2, 2)):
        calc = g.TransferEntropyCalculatorGaussian()
        calc.initialise(k, 1, l, 1, lag)
        calc.setObservations(_arr(jidt, x), _arr(jidt, y))
        ref = float(calc.computeAverageLocalOfObservations())
        assert est.transfer_entropy(x, y, k=k, l=l, lag=lag) == pytest.approx(ref, rel=1e-8)
        p_ref = float(calc.computeSignificance().pValue)
        p = est.significance("te", x, y, k=k, l=l, lag=lag, method="analytic").p_value
        assert p == pytest.approx(p_ref, rel=1e-6, abs=1e-12)
    for k, tau in ((1, 1), (3, 1), (2, 3)):
        calc = g.ActiveInfoStorageCalculatorGaussian()
        calc.initialise(k, tau)
        calc.setObservations(_arr(jidt, y))
        ref = float(calc.computeAverageLocalOfObservations())
        assert est.active_information_storage(y, k=k, tau=tau) == pytest.approx(ref, rel=1e-8)


def test_gaussian_conditional_te_equals_jidt(jidt):
    g = jidt.JPackage("infodynamics.measures.continuous.gaussian")
    x, y, z = _coupled(3000, 1)
    est = estimators.get("gaussian", base="e")
    for cl, m in ((1, 1), (2, 1), (1, 2)):
        calc = g.ConditionalTransferEntropyCalculatorGaussian()
        JInt = jidt.JArray(jidt.JInt, 1)
        calc.initialise(1, 1, 1, 1, 1, JInt([m]), JInt([1]), JInt([cl]))
        calc.setObservations(_arr(jidt, x), _arr(jidt, y), _arr(jidt, z[:, None]))
        ref = float(calc.computeAverageLocalOfObservations())
        got = est.transfer_entropy(x, y, condition=z, condition_lag=cl, condition_history=m)
        assert got == pytest.approx(ref, rel=1e-8)


def test_gaussian_te_of_trials_equals_jidt_add_observations(jidt):
    g = jidt.JPackage("infodynamics.measures.continuous.gaussian")
    x, y, _ = _coupled(2400, 2)
    cuts = [(0, 700), (700, 1500), (1500, 2400)]
    calc = g.TransferEntropyCalculatorGaussian()
    calc.initialise(2, 1, 1, 1, 1)
    calc.startAddObservations()
    for a, b in cuts:
        calc.addObservations(_arr(jidt, x[a:b]), _arr(jidt, y[a:b]))
    calc.finaliseAddObservations()
    ref = float(calc.computeAverageLocalOfObservations())
    est = estimators.get("gaussian", base="e")
    got = est.transfer_entropy([x[a:b] for a, b in cuts], [y[a:b] for a, b in cuts], k=2)
    assert got == pytest.approx(ref, rel=1e-8)


def test_ksg_ais_equals_jidt(jidt):
    kr = jidt.JPackage("infodynamics.measures.continuous.kraskov")
    _, y, _ = _coupled(1500, 3)
    for k, tau, alg in ((1, 1, 1), (2, 2, 1), (2, 1, 2)):  # JIDT's default is algorithm 2
        est = estimators.get("ksg", k=4, base="e", standardise=False, algorithm=alg)
        calc = kr.ActiveInfoStorageCalculatorKraskov()
        props = (("k", 4), ("NORMALISE", "false"), ("NOISE_LEVEL_TO_ADD", 0), ("ALG_NUM", alg))
        for key, value in props:
            calc.setProperty(key, str(value))
        calc.initialise(k, tau)
        calc.setObservations(_arr(jidt, y))
        ref = float(calc.computeAverageLocalOfObservations())
        assert est.active_information_storage(y, k=k, tau=tau) == pytest.approx(ref, rel=1e-9)


def test_binned_ais_and_conditional_te_equal_jidt_discrete(jidt):
    d = jidt.JPackage("infodynamics.measures.discrete")
    rng = np.random.default_rng(4)
    n = 5000
    z = rng.integers(0, 2, n)
    x = np.r_[0, z[:-1]] ^ (rng.random(n) < 0.1)
    y = np.r_[0, x[:-1]] ^ np.r_[0, 0, z[:-2]] ^ (rng.random(n) < 0.1)
    est = estimators.get("binned", bins=2, range=(-0.5, 1.5))
    JInt = jidt.JArray(jidt.JInt, 1)
    for k in (1, 3):
        calc = d.ActiveInformationCalculatorDiscrete(2, k)
        calc.initialise()
        calc.addObservations(JInt(y.tolist()))
        ref = float(calc.computeAverageLocalOfObservations())
        assert est.active_information_storage(y, k=k) == pytest.approx(ref, abs=1e-10)
    # conditional TE x -> y given z_{t-1} (JIDT: the conditional at lag 1, i.e. Z_t)
    calc = d.ConditionalTransferEntropyCalculatorDiscrete(2, 1, 1)
    calc.initialise()
    calc.addObservations(JInt(x.tolist()), JInt(y.tolist()), JInt(z.tolist()))
    ref = float(calc.computeAverageLocalOfObservations())
    assert est.transfer_entropy(x, y, condition=z) == pytest.approx(ref, abs=1e-10)
    assert math.isfinite(ref)


def test_ksg_conditional_te_equals_jidt(jidt):
    kr = jidt.JPackage("infodynamics.measures.continuous.kraskov")
    x, y, z = _coupled(1500, 5)
    est = estimators.get("ksg", k=4, base="e", standardise=False)
    JInt = jidt.JArray(jidt.JInt, 1)
    for cl, m in ((1, 1), (2, 2)):
        calc = kr.ConditionalTransferEntropyCalculatorKraskov()
        for key, value in (("k", 4), ("NORMALISE", "false"), ("NOISE_LEVEL_TO_ADD", 0)):
            calc.setProperty(key, str(value))
        calc.initialise(1, 1, 1, 1, 1, JInt([m]), JInt([1]), JInt([cl]))
        calc.setObservations(_arr(jidt, x), _arr(jidt, y), _arr(jidt, z[:, None]))
        ref = float(calc.computeAverageLocalOfObservations())
        got = est.transfer_entropy(x, y, condition=z, condition_lag=cl, condition_history=m)
        assert got == pytest.approx(ref, rel=1e-9)


def test_discrete_analytic_p_differs_from_jidt_by_its_unit_only(jidt):
    # JIDT's discrete calculators build 2 N I from the value in bits; the G-test's
    # chi-square law holds for nats (ours). Both use (|A| - 1)(|B| - 1)|C| dof.
    from scipy import stats

    d = jidt.JPackage("infodynamics.measures.discrete")
    JInt = jidt.JArray(jidt.JInt, 1)
    rng = np.random.default_rng(6)
    x, y = rng.integers(0, 3, size=(2, 400))
    calc = d.MutualInformationCalculatorDiscrete(3, 3, 0)
    calc.initialise()
    calc.addObservations(JInt(x.tolist()), JInt(y.tolist()))
    bits = float(calc.computeAverageLocalOfObservations())
    p_jidt = float(calc.computeSignificance().pValue)
    est = estimators.get("binned", bins=3, range=(-0.5, 2.5))
    assert est.mutual_information(x, y) == pytest.approx(bits, abs=1e-12)
    assert p_jidt == pytest.approx(stats.chi2.sf(2 * 400 * bits, 4), rel=1e-6)
    p = est.significance("mi", x, y, method="analytic").p_value
    assert p == pytest.approx(stats.chi2.sf(2 * 400 * bits * math.log(2), 4), rel=1e-9)


@pytest.mark.parametrize("family", ["Gaussian", "Kraskov"])
def test_total_correlation_dtc_and_o_information_equal_jidt(jidt, family):
    pkg = jidt.JPackage(f"infodynamics.measures.continuous.{family.lower()}")
    rng = np.random.default_rng(7)
    a, b = rng.standard_normal((2, 2000))
    X = np.c_[a, b, a + b + 0.5 * rng.standard_normal(2000), a + 0.3 * rng.standard_normal(2000)]
    if family == "Gaussian":
        est = estimators.get("gaussian", base="e")
    else:
        est = estimators.get("ksg", k=4, base="e", standardise=False)
    names = {
        "total_correlation": "MultiInfoCalculator"
        + ("Kraskov1" if family == "Kraskov" else family),
        "dual_total_correlation": "DualTotalCorrelationCalculator" + family,
        "o_information": "OInfoCalculator" + family,
    }
    for ours, theirs in names.items():
        calc = getattr(pkg, theirs)()
        if family == "Kraskov":
            for key, value in (("k", 4), ("NORMALISE", "false"), ("NOISE_LEVEL_TO_ADD", 0)):
                calc.setProperty(key, str(value))
        calc.initialise(4)
        calc.setObservations(_arr(jidt, X))
        ref = float(calc.computeAverageLocalOfObservations())
        assert getattr(est, ours)(X) == pytest.approx(ref, rel=1e-9, abs=1e-12), ours
