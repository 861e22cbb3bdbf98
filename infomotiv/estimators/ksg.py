"""k-nearest-neighbour estimators of continuous information: KSG and Kozachenko-Leonenko.

Mutual information (Kraskov, Stögbauer & Grassberger 2004, "Estimating mutual
information", Phys. Rev. E 69, 066138), max-norm in the joint space Z = (X, Y):

* algorithm 1: eps_i is the distance from z_i to its k-th neighbour;
  n_x(i) = #{j != i : ||x_j - x_i|| < eps_i}, likewise n_y(i), and

      I = psi(k) + psi(N) - < psi(n_x + 1) + psi(n_y + 1) >          (KSG eq. 8)

* algorithm 2: eps_x(i), eps_y(i) are the largest x- and y-distances from
  z_i among its k nearest neighbours; n_x(i) = #{j != i : ||x_j - x_i|| <=
  eps_x(i)}, likewise n_y(i), and

      I = psi(k) - 1/k + psi(N) - < psi(n_x) + psi(n_y) >            (KSG eq. 9)

Entropy (Kozachenko & Leonenko 1987, in the max-norm form of KSG eq. 20), with
r_i the distance from x_i to its k-th neighbour in the d-dimensional space:

      H = psi(N) - psi(k) + d < log(2 r_i) >

Predictive information is I(S_t ; S_{t+lag}) by algorithm 1 or 2 on the pairs
(S_t, S_{t+lag}) (paper, Eq. 2, lag = 1).

Conditional mutual information (Frenzel & Pompe 2007, "Partial mutual
information for coupling analysis of multivariate time series", Phys. Rev.
Lett. 99, 204101), with eps_i the distance from w_i = (x_i, y_i, z_i) to its
k-th neighbour in the joint space and n_xz(i), n_yz(i), n_z(i) the numbers of
other points strictly within eps_i in the (x, z), (y, z) and z spaces:

      I(X;Y|Z) = psi(k) - < psi(n_xz + 1) + psi(n_yz + 1) - psi(n_z + 1) >

Transfer entropy (Schreiber 2000) is this CMI of (target future, source
history, target history). All values are differential, in the unit of
``base``: they may be negative.

Theiler window (Theiler 1986, "Spurious dimension from correlation integrals
applied to limited time-series data", Phys. Rev. A 34, 2427; JIDT's "dynamic
correlation exclusion"): with ``theiler=w`` the rows j with |i - j| <= w (time
steps of the same series) are left out of row i's neighbour search and of
all its counts, so that temporally correlated samples do not pose as
independent neighbours. psi(N) keeps the full N, as in JIDT.
"""

from __future__ import annotations

import warnings
from typing import Any

import numba
import numpy as np

from .._validation import check_base, check_choice, check_int, check_real
from . import _embedding as emb
from . import _ksg_kernels as K
from .base import Estimator

__all__ = ["KSGEstimator"]


#: what a transfer entropy's samples are, for the too-few-samples error (the
#: estimator's k neighbours; the TE's own k, l are the history lengths)
_TE_ROWS = (
    "the transfer-entropy embedding, whose rows are the T - 1 - max(history k - 1, lag + l - 2) "
    "embedded time steps"
)


def _warn_atoms(eps: np.ndarray, k: int, stacklevel: int) -> None:
    atoms = int(np.count_nonzero(eps == 0.0))
    if atoms:
        warnings.warn(
            f"ksg: {atoms} of {eps.shape[0]} samples have at least k={k} exact duplicates in "
            "the joint space; they are treated as atoms (Gao et al. 2017). Pass noise > 0 "
            "to jitter repeated values instead.",
            UserWarning,
            stacklevel=stacklevel,
        )


def _check_threads(n_jobs: Any) -> int:
    n = check_int(n_jobs, "n_jobs", minimum=-1)
    if n == 0:
        raise ValueError("n_jobs must be a positive number of threads or -1 (all cores), got 0")
    return n


class KSGEstimator(Estimator):
    """KSG mutual information and Kozachenko-Leonenko entropy, numba-jitted.

    Parameters
    ----------
    k : int, default 4
        Number of nearest neighbours (KSG recommend 2-4 for small bias).
    algorithm : {1, 2}, default 1
        KSG algorithm for mutual and predictive information.
    base : 2, "e" or positive float, default 2
        Logarithm base: bits, nats or another unit.
    noise : float, default 0.0
        If > 0, Gaussian jitter of standard deviation ``noise * std(column)``
        (``noise`` for a constant column) is added to every column before the
        estimate: Kraskov's remedy for repeated values. x and y (and s) each
        get their own stream drawn from ``seed``, so results are reproducible.
        A time series is jittered once, before its past and future are paired.
    seed : int, default 0
        Seed of the jitter (only used when ``noise > 0``).
    n_jobs : int, default 1
        Threads for the neighbour searches (-1: all of numba's threads). The
        result does not depend on it: every point's neighbours are found by
        the same serial code and summed in a fixed order. One thread is the
        default because on a small, shared machine threads do not pay.
        Surrogate tests (``significance``) run whole surrogates per thread.
    standardise : bool, default True
        Scale each column of every argument (x, y, z; the whole series s; a
        TE's source and target) to zero mean and unit variance (population
        std; constant columns are only centred) before the neighbour search, as
        JIDT does by default, so that the max-norm does not depend on the
        data's units: MI, CMI, PI and TE are then invariant under a rescaling
        of any column. Entropies are reported for the data as given,
        H(X) = H(X / s) + sum_j log s_j. ``False`` searches in the raw metric
        (NPEET, and JIDT with ``NORMALISE=false``, agree with it to 1e-13).
    theiler : int, default 0
        Theiler window w (dynamic correlation exclusion): for every row i the
        rows j with 0 < |i - j| <= w, its neighbours in time, are excluded
        from its k-NN search and from every count n_x, n_y, n_xz, ... (and
        from its exact copies), for all measures. Rows are time steps: samples
        of ``x``/``y``/``z``, the pairs (S_t, S_{t+lag}) of a PI (row t), the
        embedded steps of a TE. 0 (the default) excludes only the point
        itself: the plain estimators. Each row must keep at least k
        candidates, i.e. N - min(N, 2 w + 1) >= k.

    Notes
    -----
    *Neighbour search.* A uniform grid (box-assisted search) for joint spaces
    of up to three dimensions, with its own two-column form for algorithm 1
    on one x and one y column; a balanced k-d tree with bounding boxes,
    O(N log N) in practice, for wider or clustered data; one-dimensional
    marginals are counted by galloping search in bucket-sorted values,
    two-dimensional ones by galloping rank bounds and one
    Fenwick-tree sweep, wider ones on a k-d tree. Distances are
    max_c |a_c - b_c| in floating point, so the result equals a brute-force
    O(N^2) evaluation of the same formulas.

    *Local values* (``local_entropy``, ``local_mutual_information``,
    ``local_predictive_information``) are the per-point terms of the sums
    above, psi(N) included, so their mean is the estimate. Block PI
    (``past``, ``future`` > 1) is KSG on the embedded blocks.

    *Ties.* The k nearest neighbours of z_i are the first k points j != i in
    the order (distance, row index): among points tied at the k-th distance
    the lower row index wins. Algorithm 1 and the entropy depend only on the
    k-th distance, so on no tie-break; algorithm 2's eps_x, eps_y may. (At a
    zero k-th distance the neighbours are copies and every choice is the same.)

    *Duplicates* (with ``noise=0``). A point with k or more exact copies has a
    zero k-th distance, where KSG counts nothing and log(r) = -inf. Such a
    point is treated as an atom, and a ``UserWarning`` says how many there
    were:

    * mutual information, both algorithms (Gao, Kannan, Oh & Viswanath 2017,
      "Estimating mutual information for discrete-continuous mixtures"): its
      term is psi(m_z) + psi(N) - psi(m_x + 1) - psi(m_y + 1), with m_z, m_x,
      m_y its numbers of exact copies (itself excluded) in the joint space
      and in each marginal. On discrete data this is a plug-in estimate;
      constant data give -1/(N - 1) nats.
    * entropy: the neighbour order is raised to the first distinct neighbour,
      k_i = m + 1 for m copies, and psi(k_i) replaces psi(k) in its term.
      When all samples are identical no finite differential entropy exists
      and a ``ValueError`` is raised.

    *Conditional MI and transfer entropy* use the Frenzel-Pompe formula
    above for both values of ``algorithm`` (algorithm 2 has no standard CMI
    form). Ties: only the k-th distance matters. An atom (eps_i = 0) has the
    term psi(m_w) - psi(m_xz + 1) - psi(m_yz + 1) + psi(m_z + 1) with its
    numbers of exact copies in each space (Mesner & Shalizi 2021). With
    ``noise > 0`` x, y, z get streams 0, 1, 2; a TE's target (stream 0) and
    source (stream 1) are jittered once, before the embedding. Local values
    are the per-point terms (their mean is the estimate).

    *Significance* tests jitter once, then compute the whole null in one
    jitted call, each surrogate by the estimator's own serial kernels: the
    null equals the estimator on the reordered data for any ``n_jobs``.

    Ties that make no atom (a saturated sensor, a coarse lattice) are counted
    exactly as above but bias KSG, which assumes continuous data: use
    ``noise > 0`` there. Copies cost no search time (blocks of them are
    skipped whole).
    """

    name = "ksg"
    discrete = False

    def __init__(
        self,
        k: int = 4,
        algorithm: int = 1,
        base: float | str = 2,
        noise: float = 0.0,
        seed: int = 0,
        n_jobs: int = 1,
        standardise: bool = True,
        theiler: int = 0,
    ) -> None:
        self.k = k
        self.theiler = theiler
        self.standardise = standardise
        if not isinstance(standardise, (bool, np.bool_)):
            raise TypeError(f"standardise must be True or False, got {standardise!r}")
        self.algorithm = algorithm
        self.base = base
        self.noise = noise
        self.seed = seed
        self.n_jobs = n_jobs
        self._k = check_int(k, "k", minimum=1)
        check_choice(algorithm, "algorithm", (1, 2))
        self._algorithm = int(algorithm)
        check_base(base)
        self._noise = check_real(noise, "noise", minimum=0.0)
        self._seed = check_int(seed, "seed", minimum=0)
        self._threads = _check_threads(n_jobs)
        self._theiler = check_int(theiler, "theiler", minimum=0)

    # -- helpers ------------------------------------------------------------
    def _thread_count(self) -> int:
        t = self._threads
        return numba.config.NUMBA_NUM_THREADS if t == -1 else t

    def _check_n(self, n: int, what: str, trial: np.ndarray | None = None) -> None:
        if n <= self._k:
            raise ValueError(f"k={self._k} needs at least {self._k + 1} samples in {what}, got {n}")
        w = self._theiler
        if w == 0 and trial is None:
            return
        longest = n
        if trial is not None:
            trial = np.asarray(trial)
            if trial.shape != (n,):
                raise ValueError(f"trial ids: expected shape ({n},), got {trial.shape}")
            cut = np.flatnonzero(trial[1:] != trial[:-1]) + 1
            if np.unique(trial[np.r_[0, cut]]).size != cut.size + 1:
                raise ValueError("trial ids: the rows of each trial must be consecutive")
            longest = int(np.diff(np.r_[0, cut, n]).max())
        if n - min(longest, 2 * w + 1) < self._k:
            raise ValueError(
                f"theiler={w} leaves fewer than k={self._k} neighbour candidates for some "
                f"rows of {what} ({n} rows; each row excludes up to 2 * theiler + 1 rows, "
                "itself included): use a smaller window or more samples"
            )

    def _standardised(self, A: np.ndarray) -> tuple[np.ndarray, float]:
        """A with each column centred and scaled to unit (population) variance
        when ``standardise`` (constant columns only centred), and sum_j log s_j,
        the entropy shift H(A) = H(A / s) + sum_j log s_j."""
        if not self.standardise:
            return A, 0.0
        scale = A.std(axis=0)
        scale[~(scale > 0.0)] = 1.0
        return np.ascontiguousarray((A - A.mean(axis=0)) / scale), float(np.log(scale).sum())

    def _std(self, *arrays: np.ndarray) -> tuple[np.ndarray, ...]:
        return tuple(self._standardised(A)[0] for A in arrays)

    def _jitter(self, A: np.ndarray, stream: int) -> np.ndarray:
        """A plus seeded Gaussian noise of relative size ``noise`` per column."""
        if self._noise == 0.0:
            return A
        rng = np.random.default_rng([self._seed, stream])
        scale = A.std(axis=0)
        scale[scale == 0.0] = 1.0
        return A + (self._noise * scale) * rng.standard_normal(A.shape)

    def _run(self, fn, *args, **kw):
        """Call a kernel driver under the configured thread count."""
        threads = self._thread_count()
        if threads <= 1:
            return fn(*args, 1, **kw)
        old = numba.get_num_threads()
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        try:
            return fn(*args, threads, **kw)
        finally:
            numba.set_num_threads(old)

    def _window(self, trial: np.ndarray | None) -> dict:
        """Keyword arguments of the kernel drivers for the Theiler window:
        ``w`` and ``trial``, one id per row (rows of a trial consecutive, in
        time order; None: a single series). Time distance is the row distance
        within a trial; rows of different trials are never excluded."""
        return {"w": self._theiler, "trial": trial}

    # -- trials and the window: time distance counts inside a trial only ------------
    def _pool(self, *named: tuple):
        pooled, lengths, many = super()._pool(*named)
        self._pooled_rows(lengths if many else None)
        return pooled, lengths, many

    def _lagged(self, *args, **kwargs):
        L = super()._lagged(*args, **kwargs)
        L.est._pooled_rows(L.lengths if L.trials else None)
        return L

    def _check(self, x: Any, name: str, min_samples: int = 2) -> np.ndarray:
        self._pooled_rows(None)  # a plain array: one series
        return super()._check(x, name, min_samples)

    def _pooled_rows(self, lengths: list[int] | None) -> None:
        """Remember the rows per trial of the pooled arrays about to be measured
        (only where a window needs them: theiler > 0 and several trials)."""
        keep = lengths is not None and self._theiler > 0 and len(lengths) > 1
        self.__dict__["_trial_rows"] = list(lengths) if keep else None

    def _trial_of(self, trial: np.ndarray | None, n: int) -> np.ndarray | None:
        """Per-row trial ids of pooled trials (rows of a trial consecutive)."""
        rows = self.__dict__.get("_trial_rows")
        if trial is None and rows is not None and sum(rows) == n:
            return np.repeat(np.arange(len(rows), dtype=np.int64), rows)
        return trial

    def _ksg_parts(self, X: np.ndarray, Y: np.ndarray, trial: np.ndarray | None = None):
        """Per-point eps, duplicate and marginal counts of KSG on (X, Y)."""
        n = X.shape[0]
        trial = self._trial_of(trial, n)
        self._check_n(n, "x and y", trial)
        k = self._k
        win = self._window(trial)
        X, Y = self._std(X, Y)  # the arguments of the search, column by column
        Z = np.ascontiguousarray(np.hstack((X, Y)))
        if self._algorithm == 1:
            # only the k-th distance: one x and one y column go on the plane grid
            eps, dups = self._run(K.joint_eps, Z, k, X.shape[1], **win)
            rx, ry, strict = eps, eps, True
        else:
            eps, epsx, epsy, dups = self._run(K.joint_knn, Z, k, X.shape[1], **win)
            rx, ry, strict = epsx, epsy, False
        nx = self._run(K.marginal_counts, X, rx, strict, **win)
        ny = self._run(K.marginal_counts, Y, ry, strict, **win)
        _warn_atoms(eps, k, stacklevel=6)
        return self._algorithm, k, eps, dups, nx, ny

    def _cmi_parts(
        self,
        X: np.ndarray,
        Y: np.ndarray,
        Z: np.ndarray,
        what: str = "x, y and z",
        trial: np.ndarray | None = None,
    ):
        """Per-point eps, duplicate counts and n_xz, n_yz, n_z of Frenzel-Pompe."""
        trial = self._trial_of(trial, X.shape[0])
        self._check_n(X.shape[0], what, trial)
        k = self._k
        win = self._window(trial)
        X, Y, Z = self._std(X, Y, Z)
        W = np.ascontiguousarray(np.hstack((X, Y, Z)))
        eps, _, _, dups = self._run(K.joint_knn, W, k, X.shape[1], **win)
        XZ = np.ascontiguousarray(np.hstack((X, Z)))
        YZ = np.ascontiguousarray(np.hstack((Y, Z)))
        nxz = self._run(K.marginal_counts, XZ, eps, True, **win)
        nyz = self._run(K.marginal_counts, YZ, eps, True, **win)
        nz = self._run(K.marginal_counts, Z, eps, True, **win)
        _warn_atoms(eps, k, stacklevel=6)
        return k, eps, dups, nxz, nyz, nz

    def _cmi(
        self,
        X: np.ndarray,
        Y: np.ndarray,
        Z: np.ndarray,
        what: str = "x, y and z",
        trial: np.ndarray | None = None,
    ) -> float:
        return float(K.cmi_sum(*self._cmi_parts(X, Y, Z, what, trial)))

    def _te_xyz(self, src: np.ndarray, tgt: np.ndarray, k: int, l: int, lag: int):
        """(future, source history, target history) of the once-jittered series."""
        fut, past, source = self._te_arrays(self._jitter(src, 1), self._jitter(tgt, 0), k, l, lag)
        return fut, source, past

    def _ksg(self, X: np.ndarray, Y: np.ndarray, trial: np.ndarray | None = None) -> float:
        return float(K.ksg_sum(*self._ksg_parts(X, Y, trial)))

    def _kl_parts(self, X: np.ndarray, trial: np.ndarray | None = None):
        n, d = X.shape
        trial = self._trial_of(trial, n)
        self._check_n(n, "x", trial)
        X, shift = self._standardised(self._jitter(X, 0))
        logr, kk = self._run(K.kl_terms, X, self._k, **self._window(trial))
        if kk.min() < 0:
            if self._theiler:
                raise ValueError(
                    f"x: some sample equals every sample outside its Theiler window "
                    f"(theiler={self._theiler}), so its differential entropy is -inf; "
                    "pass noise > 0, a smaller window or use a discrete estimator"
                )
            raise ValueError(
                "x: all samples are identical, so its differential entropy is -inf; "
                "pass noise > 0 or use a discrete estimator"
            )
        raised = int(np.count_nonzero(kk != self._k))
        if raised:
            warnings.warn(
                f"ksg: {raised} of {n} samples of x have at least k={self._k} exact "
                "duplicates; their neighbour order is raised to the first distinct "
                "neighbour. Pass noise > 0 to jitter repeated values instead.",
                UserWarning,
                stacklevel=4,
            )
        return (logr, kk, float(d)), shift

    def _blocks(self, S: np.ndarray, lag: int, past: int, future: int):
        """Past and future blocks of the once-jittered series."""
        S = self._jitter(S, 0)
        b = emb.pi_blocks(S.shape[0], lag, past, future)
        return emb.block(S, b.past_start, past, b.n), emb.block(S, b.future_start, future, b.n)

    # -- hooks --------------------------------------------------------------
    def _entropy(self, X: np.ndarray) -> float:
        parts, shift = self._kl_parts(X)
        return float(K.kl_sum(*parts)) + shift

    def _mutual_information(self, X: np.ndarray, Y: np.ndarray) -> float:
        return self._ksg(self._jitter(X, 0), self._jitter(Y, 1))

    def _predictive_information(self, S: np.ndarray, lag: int) -> float:
        S = self._jitter(S, 0)
        return self._ksg(S[:-lag], S[lag:])

    def _block_pi(self, S: np.ndarray, lag: int, past: int, future: int) -> float:
        return self._ksg(*self._blocks(S, lag, past, future))

    # -- local values: the per-point terms, whose means are the estimates -------
    def _local_entropy(self, X: np.ndarray) -> np.ndarray:
        parts, shift = self._kl_parts(X)
        return K.kl_local(*parts) + shift

    def _local_mutual_information(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        return K.ksg_local(*self._ksg_parts(self._jitter(X, 0), self._jitter(Y, 1)))

    def _local_block_pi(self, S: np.ndarray, lag: int, past: int, future: int) -> np.ndarray:
        return K.ksg_local(*self._ksg_parts(*self._blocks(S, lag, past, future)))

    # -- conditional MI and transfer entropy (Frenzel & Pompe 2007) -------------
    def _conditional_mutual_information(self, X: np.ndarray, Y: np.ndarray, Z: np.ndarray) -> float:
        return self._cmi(self._jitter(X, 0), self._jitter(Y, 1), self._jitter(Z, 2))

    def _local_conditional_mutual_information(
        self, X: np.ndarray, Y: np.ndarray, Z: np.ndarray
    ) -> np.ndarray:
        parts = self._cmi_parts(self._jitter(X, 0), self._jitter(Y, 1), self._jitter(Z, 2))
        return K.cmi_local(*parts)

    def _transfer_entropy(self, src: np.ndarray, tgt: np.ndarray, k: int, l: int, lag: int):
        return self._cmi(*self._te_xyz(src, tgt, k, l, lag), _TE_ROWS)

    def _local_transfer_entropy(self, src, tgt, k, l, lag) -> np.ndarray:
        return K.cmi_local(*self._cmi_parts(*self._te_xyz(src, tgt, k, l, lag), _TE_ROWS))

    # -- trials, AIS, conditional TE, sets of variables (the base class embeds) ----
    def _series_trials(self, trials, name, stream):
        """Each series jittered once (over all its trials), before the embedding."""
        if self._noise == 0.0:
            return trials, [None] * trials[0].shape[1]
        S = self._jitter(trials[0] if len(trials) == 1 else np.concatenate(trials), stream)
        return np.split(S, np.cumsum([t.shape[0] for t in trials])[:-1]), [None] * S.shape[1]

    def _embedded(self, metas):
        if self._noise == 0.0:
            return self
        clone = self.__dict__.get("_noise_free")
        if clone is None:
            clone = self.__dict__["_noise_free"] = type(self)(**{**self.get_params(), "noise": 0.0})
        return clone

    def _set_measures(self, x, groups, which, local):
        """TC, DTC, O from one joint neighbour search (JIDT's Kraskov forms).

        With eps_i the distance to the k-th neighbour in the joint space and
        n_j(i), n_-j(i) the other points strictly within eps_i in variable j
        and in all variables but j (m variables, N points):
        TC = (m - 1) psi(N) + psi(k) - < sum_j psi(n_j + 1) > (Kraskov et al.
        2004, eq. 14 form) and DTC = psi(N) + (m - 1) psi(k) - < sum_j
        psi(n_-j + 1) > (the Kozachenko-Leonenko entropies at the joint eps,
        whose log-distance terms cancel). Samples with k exact copies (eps = 0)
        fall back to the chain rule of KSG MI, which treats them as atoms. The
        Theiler window excludes the same rows from the joint search and from
        every count, as in the MI.
        """
        from scipy.special import digamma

        Xs, meta, G, lengths, many, X = self._groups_of(x, groups)
        trial = self._trial_of(None, Xs.shape[0])
        self._check_n(Xs.shape[0], "x", trial)
        win = self._window(trial)
        W = self._standardised(Xs)[0] if self.standardise else Xs
        eps, _, _, _ = self._run(K.joint_knn, np.ascontiguousarray(W), self._k, 1, **win)
        if not np.all(eps > 0.0):
            return super()._set_measures(x, groups, which, local)
        n, m, k = W.shape[0], len(G), self._k
        every = [c for g in G for c in g]

        def counts(cols):
            X_cols = np.ascontiguousarray(W[:, cols])
            return self._run(K.marginal_counts, X_cols, eps, True, **win)

        tc = (m - 1) * digamma(n) + digamma(k) - sum(digamma(counts(g) + 1.0) for g in G)
        if which != "tc":
            rest = [[c for c in every if c not in g] for g in G]
            dtc = digamma(n) + (m - 1) * digamma(k) - sum(digamma(counts(r) + 1.0) for r in rest)
        v = tc if which == "tc" else (dtc if which == "dtc" else tc - dtc)
        v = np.asarray(v, dtype=float) / self._log_base
        if local:
            return np.split(v, np.cumsum(lengths)[:-1]) if many else v
        return float(v.mean())

    # -- significance: jitter once, so every surrogate shares the estimate's noise
    def _prepare_test(self, measure: str, data: tuple, kw: dict) -> tuple:
        A, B, C, n = self._unstandardised_test(measure, data, kw)
        # reordering rows changes no column's mean or variance: standardise once
        A, B = self._std(A, B)
        return A, B, None if C is None else self._std(C)[0], n

    def _unstandardised_test(self, measure: str, data: tuple, kw: dict) -> tuple:
        if measure == "transfer_entropy":
            A, B, C = self._te_xyz(*data, kw["k"], kw["l"], kw["lag"])
            return A, B, C, A.shape[0]
        if measure == "predictive_information":
            return super()._prepare_test(measure, (self._jitter(data[0], 0),), kw)
        jittered = tuple(self._jitter(a, s) for s, a in enumerate(data))
        return super()._prepare_test(measure, jittered, kw)

    def _null_distribution(self, A, B, C, perms: np.ndarray) -> np.ndarray:
        if self.__dict__.get("_trial_rows") is not None:
            raise NotImplementedError(
                "ksg significance of trials with theiler > 0 is not supported yet (the "
                "surrogates' window would span trial boundaries); use theiler=0 or one series"
            )
        # one jitted call; surrogates run in parallel (n_jobs), each serially
        return self._run(
            K.null_distribution, A, B, C, perms, self._k, self._algorithm, w=self._theiler
        )
