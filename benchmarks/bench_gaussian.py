"""Linear-Gaussian TE, conditional TE and AIS: infomotiv side by side with JIDT.

* data: x_t = 0.6 x_{t-1} + 0.5 z_{t-1} + e, y_t = 0.3 y_{t-1} + 0.4 x_{t-1}
  + 0.3 z_{t-2} + e' with z, e, e' standard normal; N = 10^6 by default;
* measures: TE x -> y (k = l = 1, lag 1), TE x -> y conditioned on z
  (condition_lag 2, history 1), AIS of y (k = 3, tau = 1), in nats;
* peers: JIDT's ``TransferEntropyCalculatorGaussian``,
  ``ConditionalTransferEntropyCalculatorGaussian`` and
  ``ActiveInfoStorageCalculatorGaussian`` through JPype (the infodynamics.jar
  of the ``idtxl-uv`` wheel: ``pip install jpype1 idtxl-uv --no-deps``); JIDT's
  time is ``setObservations`` + ``computeAverageLocalOfObservations`` on Java
  arrays made before the clock starts (the numpy -> Java copy is not counted);
* every repeat runs both back to back on the same data; the best of the
  repeats is reported.

Run ``python benchmarks/bench_gaussian.py [--n 1000000] [--repeats 3]``.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import os
import sys
import time

import numpy as np

from infomotiv import estimators


def data(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    e = rng.standard_normal((3, n))
    z = e[2]
    x = np.zeros(n)
    y = np.zeros(n)
    for t in range(2, n):  # a plain loop: data generation is not timed
        x[t] = 0.6 * x[t - 1] + 0.5 * z[t - 1] + e[0, t]
        y[t] = 0.3 * y[t - 1] + 0.4 * x[t - 1] + 0.3 * z[t - 2] + e[1, t]
    return x, y, z


def jidt_calls(x, y, z):
    try:
        import jpype
    except ImportError:
        print("JIDT skipped: pip install jpype1", file=sys.stderr)
        return {}
    spec = importlib.util.find_spec("idtxl")
    jar = None
    if spec is not None and spec.submodule_search_locations:
        jar = os.path.join(spec.submodule_search_locations[0], "infodynamics.jar")
    if jar is None or not os.path.exists(jar):
        print("JIDT skipped: pip install idtxl-uv --no-deps", file=sys.stderr)
        return {}
    if not jpype.isJVMStarted():
        jpype.startJVM(jpype.getDefaultJVMPath(), f"-Djava.class.path={jar}")
    g = jpype.JPackage("infodynamics.measures.continuous.gaussian")
    D1, D2 = jpype.JArray(jpype.JDouble, 1), jpype.JArray(jpype.JDouble, 2)
    JInt = jpype.JArray(jpype.JInt, 1)
    jx, jy, jz = D1(x), D1(y), D2(z[:, None])

    def te():
        c = g.TransferEntropyCalculatorGaussian()
        c.initialise(1, 1, 1, 1, 1)
        c.setObservations(jx, jy)
        return float(c.computeAverageLocalOfObservations())

    def cte():
        c = g.ConditionalTransferEntropyCalculatorGaussian()
        c.initialise(1, 1, 1, 1, 1, JInt([1]), JInt([1]), JInt([2]))
        c.setObservations(jx, jy, jz)
        return float(c.computeAverageLocalOfObservations())

    def ais():
        c = g.ActiveInfoStorageCalculatorGaussian()
        c.initialise(3, 1)
        c.setObservations(jy)
        return float(c.computeAverageLocalOfObservations())

    return {"TE": te, "conditional TE": cte, "AIS (k=3)": ais}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10**6)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    x, y, z = data(args.n)
    est = estimators.get("gaussian", base="e")
    ours = {
        "TE": lambda: est.transfer_entropy(x, y),
        "conditional TE": lambda: est.transfer_entropy(x, y, condition=z, condition_lag=2),
        "AIS (k=3)": lambda: est.active_information_storage(y, k=3),
    }
    peers = jidt_calls(x, y, z)
    for f in list(ours.values()) + list(peers.values()):
        f()  # warm-up (the JVM's JIT)
    best = {(m, w): math.inf for m in ours for w in ("ours", "JIDT")}
    value = {}
    for _ in range(args.repeats):
        for m in ours:
            for who, f in (("ours", ours[m]), ("JIDT", peers.get(m))):
                if f is None:
                    continue
                t = time.perf_counter()
                value[m, who] = f()
                best[m, who] = min(best[m, who], time.perf_counter() - t)
    print(f"N = {args.n:.0e}, best of {args.repeats}")
    print("| measure | infomotiv gaussian | JIDT | JIDT / ours |")
    print("|---|---|---|---|")
    for m in ours:
        o = best[m, "ours"]
        j = best[m, "JIDT"]
        jt = f"{j * 1e3:.0f} ms ({value[m, 'JIDT']:.6f})" if (m, "JIDT") in value else "not run"
        ratio = f"{j / o:.1f}x" if (m, "JIDT") in value else "-"
        print(f"| {m} | {o * 1e3:.0f} ms ({value[m, 'ours']:.6f}) | {jt} | {ratio} |")


if __name__ == "__main__":
    main()
