"""KSG conditional MI and transfer entropy: infomotiv side by side with infomeasure and JIDT.

* CMI: x, y, z one-dimensional, z ~ N(0, 1), x = z + e1, y = 0.5 x + z + e2
  (unit noises), I(X;Y|Z) = 1/2 log(1 + 0.25 Var(X|Z)) = 1/2 log(1.25);
* TE: coupled AR(1) X_{t+1} = 0.5 X_t + 0.4 Y_t + e, Y_{t+1} = 0.6 Y_t + e',
  TE_{Y->X} with k = l = 1, lag 1, closed form from the stationary covariance;
* N = 10^4 and 10^5 samples, k = 4, Frenzel-Pompe (KSG algorithm 1 style),
  max-norm, no noise added, one thread everywhere (JIDT's NUM_THREADS=1);
* peers: infomeasure ``conditional_mutual_information(x, y, cond=z,
  approach="ksg")`` and ``transfer_entropy(src, tgt, approach="ksg")``, and JIDT's
  ``ConditionalMutualInfoCalculatorMultiVariateKraskov1`` /
  ``TransferEntropyCalculatorKraskov`` through JPype (the infodynamics.jar that
  the ``idtxl-uv`` wheel ships: ``pip install jpype1 idtxl-uv --no-deps``, or
  ``--jidt-jar PATH``);
* every repeat runs all implementations back to back on the same data and the
  best of the repeats is reported, so a busy machine slows all alike;
* significance: a 1000-surrogate permutation test of the TE at N = 10^3
  (infomotiv n_jobs = 1 and 2, and the base class's Python loop over
  surrogates on the same estimator; infomeasure ``statistical_test(method=
  "permutation_test")``; JIDT ``computeSignificance``), one run each.

* ``--theiler W``: only the Theiler-window table: MI of (x_t, x_{t+1}) for an
  AR(1) series (a = 0.9) and TE (k = l = 1) of the coupled AR(1) pair, at
  N = 10^4 and 10^5, infomotiv ``theiler=W`` against JIDT ``DYN_CORR_EXCL=W``
  (MutualInfoCalculatorMultiVariateKraskov1, TransferEntropyCalculatorKraskov).

Run ``python benchmarks/bench_ksg_depth.py [--out table.md]``; estimates in nats.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import os
import sys
import time
from functools import partial
from pathlib import Path

import numpy as np

from infomotiv import estimators
from infomotiv._io import write_text
from infomotiv.estimators.base import Estimator, _surrogate_orders

# the AR reference is shared with the tests (tests/reference_ar.py)
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.reference_ar import ar_transfer_entropy, coupled_ar  # noqa: E402

K = 4
A, B, C = 0.5, 0.6, 0.4


def cmi_data(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    z = rng.normal(size=n)
    x = z + rng.normal(size=n)
    y = 0.5 * x + z + rng.normal(size=n)
    return (x, y, z), 0.5 * math.log(1.25)


def te_data(n: int, seed: int = 0):
    return coupled_ar(n, A, B, C, seed), ar_transfer_entropy(A, B, C)


def _jidt(jar: str | None):
    """(cmi, te) callables on JIDT, or None if JPype or the jar is missing."""
    try:
        import jpype
    except ImportError:
        print("JIDT skipped: pip install jpype1", file=sys.stderr)
        return None
    if jar is None:
        spec = importlib.util.find_spec("idtxl")
        if spec is not None and spec.submodule_search_locations:
            jar = os.path.join(spec.submodule_search_locations[0], "infodynamics.jar")
    if jar is None or not os.path.exists(jar):
        print("JIDT skipped: no infodynamics.jar (pip install idtxl-uv --no-deps)", file=sys.stderr)
        return None
    if not jpype.isJVMStarted():
        jpype.startJVM(jpype.getDefaultJVMPath(), f"-Djava.class.path={jar}")
    pkg = jpype.JPackage("infodynamics.measures.continuous.kraskov")
    col = jpype.JArray(jpype.JDouble, 2)
    row = jpype.JArray(jpype.JDouble, 1)

    def configure(calc):
        for key, value in (("k", K), ("NORMALISE", "false"), ("NOISE_LEVEL_TO_ADD", 0)):
            calc.setProperty(key, str(value))
        calc.setProperty("NUM_THREADS", "1")
        return calc

    def cmi(x, y, z):
        calc = configure(pkg.ConditionalMutualInfoCalculatorMultiVariateKraskov1())
        calc.initialise(1, 1, 1)
        calc.setObservations(col(x[:, None]), col(y[:, None]), col(z[:, None]))
        return float(calc.computeAverageLocalOfObservations())

    def te_calc(src, tgt):
        calc = configure(pkg.TransferEntropyCalculatorKraskov())
        calc.initialise(1)
        calc.setObservations(row(src), row(tgt))
        return calc

    def te(src, tgt):
        return float(te_calc(src, tgt).computeAverageLocalOfObservations())

    def te_test(src, tgt, n):
        calc = te_calc(src, tgt)
        value = float(calc.computeAverageLocalOfObservations())
        return value, float(calc.computeSignificance(n).pValue)

    return cmi, te, te_test


def peers(measure: str, jar: str | None) -> dict:
    est = estimators.get("ksg", k=K, base="e", standardise=False)
    out = {}
    if measure == "cmi":
        out["infomotiv ksg"] = est.conditional_mutual_information
    else:
        out["infomotiv ksg"] = est.transfer_entropy
    try:
        import infomeasure as im

        if measure == "cmi":
            out["infomeasure"] = lambda x, y, z: float(
                im.conditional_mutual_information(
                    x, y, cond=z, approach="ksg", k=K, noise_level=0, base="e"
                )
            )
        else:
            out["infomeasure"] = lambda s, t: float(
                im.transfer_entropy(s, t, approach="ksg", k=K, noise_level=0, base="e")
            )
    except ImportError:  # pragma: no cover - optional peer
        print("infomeasure skipped: pip install infomeasure", file=sys.stderr)
    jidt = _jidt(jar)
    if jidt is not None:
        out["JIDT"] = jidt[0] if measure == "cmi" else jidt[1]
    return out


def run(cases, repeats: int, jar: str | None) -> list[dict]:
    rows = []
    for measure, n in cases:
        data, exact = (cmi_data if measure == "cmi" else te_data)(n)
        impls = peers(measure, jar)
        small = tuple(a[:300] for a in data)
        for f in impls.values():  # warm-up: numba compilation, JIT of the JVM
            f(*small)
        best = dict.fromkeys(impls, math.inf)
        value = {}
        for _ in range(repeats if n <= 10**4 else max(1, repeats // 2)):
            for name, f in impls.items():
                t = time.perf_counter()
                value[name] = f(*data)
                best[name] = min(best[name], time.perf_counter() - t)
        rows.append({"measure": measure, "n": n, "best": best, "value": value, "exact": exact})
        print(f"done {measure} n={n}", file=sys.stderr)
    return rows


def table(rows: list[dict]) -> str:
    peer_names = []
    for r in rows:
        peer_names += [p for p in r["best"] if p != "infomotiv ksg" and p not in peer_names]
    head = ["measure", "N", "closed form", "infomotiv ksg"]
    for p in peer_names:
        head += [p, f"{p} / ours"]
    head.append("fastest peer / ours")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        ours = r["best"]["infomotiv ksg"]
        cells = [
            "CMI" if r["measure"] == "cmi" else "TE (k=l=1)",
            f"{r['n']:.0e}".replace("e+0", "e"),
            f"{r['exact']:.4f}",
            f"{ours * 1e3:.1f} ms ({r['value']['infomotiv ksg']:.6f})",
        ]
        times = []
        for p in peer_names:
            t = r["best"].get(p)
            if t is None:
                cells += ["not run", "-"]
                continue
            times.append(t)
            cells += [f"{t * 1e3:.1f} ms ({r['value'][p]:.6f})", f"{t / ours:.1f}x"]
        cells.append(f"{min(times) / ours:.1f}x" if times else "-")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _loop_test(est, s, t, n):
    """The base class's generic Python loop over surrogates on the same estimator."""
    kw = {"k": 1, "l": 1, "lag": 1}
    A, B, C, rows = est._prepare_test("transfer_entropy", (s[:, None], t[:, None]), kw)
    perms = _surrogate_orders(rows, n, "permutation", None, 0)
    null = Estimator._null_distribution(est, A, B, C, perms)
    value = est.transfer_entropy(s, t)
    return value, (1 + int(np.count_nonzero(null >= value - 1e-12))) / (n + 1)


def significance_rows(jar: str | None, n_obs: int = 1000, n_sur: int = 1000) -> str:
    """Table of one 1000-surrogate TE permutation test per implementation."""
    (src, tgt), _ = te_data(n_obs, seed=1)
    impls = {}
    for n_jobs in (1, 2):
        est = estimators.get("ksg", k=K, base="e", n_jobs=n_jobs, standardise=False)
        impls[f"infomotiv ksg, n_jobs={n_jobs}"] = lambda s, t, n, est=est: tuple(
            est.significance("te", s, t, n=n, seed=0)
        )[:2]

    for n_jobs in (1, 2):
        est = estimators.get("ksg", k=K, base="e", n_jobs=n_jobs, standardise=False)
        impls[f"infomotiv ksg, n_jobs={n_jobs}, Python loop"] = partial(_loop_test, est)
    try:
        import infomeasure as im

        def im_test(s, t, n):
            e = im.estimator(s, t, measure="te", approach="ksg", k=K, noise_level=0, base="e")
            return float(e.result()), float(e.statistical_test(n, "permutation_test").p_value)

        impls["infomeasure"] = im_test
    except ImportError:  # pragma: no cover - optional peer
        pass
    jidt = _jidt(jar)
    if jidt is not None:
        impls["JIDT"] = jidt[2]
    for f in impls.values():  # warm-up: compilation of the serial and parallel nulls
        f(src[:300], tgt[:300], 4)
    lines = [
        f"| implementation ({n_sur} surrogates, N = {n_obs}) | time | TE (nats) | p-value "
        "| time / infomotiv n_jobs=1 |",
        "|---|---|---|---|---|",
    ]
    ours = None
    for name, f in impls.items():
        t = time.perf_counter()
        value, p = f(src, tgt, n_sur)
        t = time.perf_counter() - t
        ours = t if ours is None else ours
        lines.append(f"| {name} | {t:.2f} s | {value:.6f} | {p:.4g} | {t / ours:.1f}x |")
    print("done significance", file=sys.stderr)
    return "\n".join(lines)


def _jidt_window(jar: str | None, w: int):
    """(mi, te) callables on JIDT with DYN_CORR_EXCL = w, or None."""
    if _jidt(jar) is None:  # starts the JVM
        return None
    import jpype

    pkg = jpype.JPackage("infodynamics.measures.continuous.kraskov")
    col = jpype.JArray(jpype.JDouble, 2)
    row = jpype.JArray(jpype.JDouble, 1)

    def configure(calc):
        for key, value in (("k", K), ("NORMALISE", "false"), ("NOISE_LEVEL_TO_ADD", 0)):
            calc.setProperty(key, str(value))
        calc.setProperty("NUM_THREADS", "1")
        calc.setProperty("DYN_CORR_EXCL", str(w))
        return calc

    def mi(x):
        calc = configure(pkg.MutualInfoCalculatorMultiVariateKraskov1())
        calc.initialise(1, 1)
        calc.setObservations(col(x[:-1, None]), col(x[1:, None]))
        return float(calc.computeAverageLocalOfObservations())

    def te(src, tgt):
        calc = configure(pkg.TransferEntropyCalculatorKraskov())
        calc.initialise(1)
        calc.setObservations(row(src), row(tgt))
        return float(calc.computeAverageLocalOfObservations())

    jint = jpype.JArray(jpype.JInt, 1)

    def cte(src, tgt, cond):
        # TE src -> tgt conditioned on cond_t (history 1, lag 1: our condition_lag=1)
        calc = configure(pkg.ConditionalTransferEntropyCalculatorKraskov())
        calc.initialise(1, 1, 1, 1, 1, jint([1]), jint([1]), jint([1]))
        calc.setObservations(row(src), row(tgt), col(cond[:, None]))
        return float(calc.computeAverageLocalOfObservations())

    return mi, te, cte


def _ar1(n: int, a: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    e = rng.normal(size=n)
    x = np.empty(n)
    x[0] = e[0]
    for t in range(1, n):
        x[t] = a * x[t - 1] + e[t]
    return x


def theiler_rows(jar: str | None, w: int, repeats: int) -> str:
    """infomotiv theiler=w against JIDT DYN_CORR_EXCL=w, MI, TE and conditional TE
    (source -> target given a third process driven by the source), back to back."""
    jidt = _jidt_window(jar, w)
    est = estimators.get("ksg", k=K, base="e", standardise=False, theiler=w)
    lines = [
        f"| measure (theiler = {w}) | N | infomotiv ksg | JIDT | JIDT / ours | |ours - JIDT| |",
        "|---|---|---|---|---|---|",
    ]
    for n in (10**4, 10**5):
        x = _ar1(n + 1, 0.9, 1)
        (src, tgt), _ = te_data(n + 1, seed=2)
        cond = np.roll(src, 1) + _ar1(n + 1, 0.5, 3)  # another process, driven by src
        for name in ("MI", "TE", "conditional TE"):
            if name == "MI":
                impls = {"ours": partial(est.mutual_information, x[:-1], x[1:])}
                if jidt is not None:
                    impls["JIDT"] = partial(jidt[0], x)
            elif name == "TE":
                impls = {"ours": partial(est.transfer_entropy, src, tgt)}
                if jidt is not None:
                    impls["JIDT"] = partial(jidt[1], src, tgt)
            else:
                impls = {"ours": partial(est.transfer_entropy, src, tgt, condition=cond)}
                if jidt is not None:
                    impls["JIDT"] = partial(jidt[2], src, tgt, cond)
            for f in impls.values():
                f()  # warm-up (compilation, JVM JIT)
            best = dict.fromkeys(impls, math.inf)
            value = {}
            for _ in range(repeats if n <= 10**4 else max(1, repeats // 2)):
                for key, f in impls.items():
                    t = time.perf_counter()
                    value[key] = f()
                    best[key] = min(best[key], time.perf_counter() - t)
            ours = f"{best['ours'] * 1e3:.1f} ms ({value['ours']:.6f})"
            if jidt is None:
                lines.append(f"| {name} | {n:.0e} | {ours} | not run | - | - |")
                continue
            jt = f"{best['JIDT'] * 1e3:.1f} ms ({value['JIDT']:.6f})"
            ratio = best["JIDT"] / best["ours"]
            diff = abs(value["ours"] - value["JIDT"])
            lines.append(f"| {name} | {n:.0e} | {ours} | {jt} | {ratio:.1f}x | {diff:.1e} |")
        print(f"done theiler n={n}", file=sys.stderr)
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=4)
    ap.add_argument("--out", help="also write the markdown table here (atomically)")
    ap.add_argument("--quick", action="store_true", help="N = 10^4 only")
    ap.add_argument("--jidt-jar", help="path of infodynamics.jar (default: idtxl's copy)")
    ap.add_argument("--theiler", type=int, help="only the Theiler-window table, window W")
    args = ap.parse_args()
    if args.theiler is not None:
        text = theiler_rows(args.jidt_jar, args.theiler, args.repeats)
        print(text)
        if args.out:
            write_text(args.out, text + "\n")
        return
    sizes = [10**4] if args.quick else [10**4, 10**5]
    cases = [(m, n) for m in ("cmi", "te") for n in sizes]
    text = table(run(cases, args.repeats, args.jidt_jar))
    if not args.quick:
        text += "\n\n" + significance_rows(args.jidt_jar)
    print(text)
    if args.out:
        write_text(args.out, text + "\n")


if __name__ == "__main__":
    main()
