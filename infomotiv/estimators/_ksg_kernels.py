"""Jitted kernels of the k-nearest-neighbour (KSG / Kozachenko-Leonenko) estimators.

Plain functions on contiguous float64/int64 arrays; validation, jitter and the
final formulas live in :mod:`infomotiv.estimators.ksg`. Distances are max-norm
(Chebyshev), computed exactly as ``max_c |a_c - b_c|`` in floating point, so
every comparison below gives the same answer as a brute-force O(N^2) loop
(see ``tests/test_ksg.py``).

Neighbour search
----------------
A balanced k-d tree with an implicit layout: node ``m`` has children
``2m + 1`` and ``2m + 2``, every split halves the node's index range at its
median along the widest dimension (quickselect), and all leaves sit at the
same depth with at most ``LEAF_SIZE`` points. Each node keeps the tight
bounding box of its points, so

* a k-NN query prunes a node whose box is farther than the current k-th
  distance (O(log N) expected per query in low dimension), and
* a range count adds a whole node's size when its box lies inside the ball
  and skips it when the box lies outside. Box corners are coordinates of
  actual points and floating subtraction is monotone, so both tests are exact.

One-dimensional marginals are counted on sorted values with a galloping
search outward from the query's own position: O(log n_x) per point.

Every per-point loop has a serial body on an index range; the parallel
drivers split the points into fixed chunks and run the same body on each, so
per-point results, and the serial sums formed from them, do not depend on
the number of threads.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from scipy.special import digamma as _scipy_digamma

#: points per leaf of the k-d tree
LEAF_SIZE = 12

# psi(n) for small integers by table look-up (exact to double precision);
# larger arguments use the asymptotic series, accurate to ~1e-16 there.
_PSI_N = 1024
_PSI = _scipy_digamma(np.arange(_PSI_N, dtype=np.float64))
_PSI[0] = np.nan


@njit(cache=True, inline="always")
def digamma_int(n):
    """psi(n) for an integer n >= 1."""
    if n < _PSI_N:
        return _PSI[n]
    x = float(n)
    f = 1.0 / (x * x)
    t = f * (-1.0 / 12.0 + f * (1.0 / 120.0 + f * (-1.0 / 252.0)))
    return np.log(x) - 0.5 / x + t


# -- k-d tree ------------------------------------------------------------------
@njit(cache=True)
def _select(W, perm, dim, lo, hi, kth):
    """Reorder rows lo..hi-1 of W (and perm) so that row kth holds the value of
    rank kth - lo along ``dim``, rows before it are <= and rows after >= it."""
    D = W.shape[1]
    left = lo
    right = hi - 1
    while right > left:
        mid = (left + right) >> 1
        a = W[left, dim]
        b = W[mid, dim]
        c = W[right, dim]
        # median of three as pivot: avoids the quadratic case on sorted input
        if a < b:
            pv = b if b < c else (c if a < c else a)
        else:
            pv = a if a < c else (c if b < c else b)
        i = left
        j = right
        while i <= j:
            while W[i, dim] < pv:
                i += 1
            while W[j, dim] > pv:
                j -= 1
            if i <= j:
                for cc in range(D):
                    t = W[i, cc]
                    W[i, cc] = W[j, cc]
                    W[j, cc] = t
                t2 = perm[i]
                perm[i] = perm[j]
                perm[j] = t2
                i += 1
                j -= 1
        if kth <= j:
            right = j
        elif kth >= i:
            left = i
        else:
            break


@njit(cache=True)
def tree_depth(n, leaf_size):
    """Number of split levels so that leaves hold at most ``leaf_size`` points."""
    L = 0
    while (n + (1 << L) - 1) >> L > leaf_size:
        L += 1
    return L


@njit(cache=True)
def build_tree(P, leaf_size=LEAF_SIZE):
    """k-d tree of the rows of P (n, D).

    Returns ``(TP, oid, node_lo, node_hi, bmin, bmax, n_internal, depth)``:
    the points in tree order, their original row indices, each node's index
    range [node_lo, node_hi) into TP, the nodes' bounding boxes, the number of
    internal nodes (nodes >= n_internal are leaves) and the tree depth.
    """
    n, D = P.shape
    W = P.copy()
    perm = np.arange(n)
    L = tree_depth(n, leaf_size)
    n_nodes = (1 << (L + 1)) - 1
    n_internal = (1 << L) - 1
    node_lo = np.empty(n_nodes, np.int64)
    node_hi = np.empty(n_nodes, np.int64)
    node_lo[0] = 0
    node_hi[0] = n
    for m in range(n_internal):
        lo = node_lo[m]
        hi = node_hi[m]
        mid = (lo + hi) >> 1
        if hi - lo > 1:
            # split the widest dimension, judged on at most ~64 evenly spaced
            # points: a full scan at every level would cost O(N D log N)
            best = 0
            spread = -1.0
            stride = max(1, (hi - lo) // 64)
            for c in range(D):
                mn = W[lo, c]
                mx = mn
                for i in range(lo + 1, hi, stride):
                    v = W[i, c]
                    if v < mn:
                        mn = v
                    elif v > mx:
                        mx = v
                if mx - mn > spread:
                    spread = mx - mn
                    best = c
            _select(W, perm, best, lo, hi, mid)
        node_lo[2 * m + 1] = lo
        node_hi[2 * m + 1] = mid
        node_lo[2 * m + 2] = mid
        node_hi[2 * m + 2] = hi
    bmin = np.empty((n_nodes, D))
    bmax = np.empty((n_nodes, D))
    for m in range(n_internal, n_nodes):
        lo = node_lo[m]
        hi = node_hi[m]
        for c in range(D):
            mn = np.inf
            mx = -np.inf
            for i in range(lo, hi):
                v = W[i, c]
                if v < mn:
                    mn = v
                if v > mx:
                    mx = v
            bmin[m, c] = mn
            bmax[m, c] = mx
    for m in range(n_internal - 1, -1, -1):
        a = 2 * m + 1
        b = a + 1
        for c in range(D):
            bmin[m, c] = min(bmin[a, c], bmin[b, c])
            bmax[m, c] = max(bmax[a, c], bmax[b, c])
    return W, perm, node_lo, node_hi, bmin, bmax, n_internal, L


@njit(cache=True, inline="always")
def _box_mindist(bmin, bmax, m, x, c0, D):
    """Max-norm distance from x (coordinates c0..c0+D-1 of a row) to box m."""
    d = 0.0
    for c in range(D):
        v = x[c0 + c]
        t = bmin[m, c] - v
        if t > d:
            d = t
        t = v - bmax[m, c]
        if t > d:
            d = t
    return d


@njit(cache=True, inline="always")
def _box_maxdist(bmin, bmax, m, x, c0, D):
    """Largest max-norm distance from x to a point of box m."""
    d = 0.0
    for c in range(D):
        v = x[c0 + c]
        t = abs(bmin[m, c] - v)
        if t > d:
            d = t
        t = abs(bmax[m, c] - v)
        if t > d:
            d = t
    return d


@njit(cache=True, inline="always")
def _dist(TP, p, x, c0, D):
    """Max-norm distance between tree point p and x (coordinates c0..)."""
    d = 0.0
    for c in range(D):
        t = abs(TP[p, c] - x[c0 + c])
        if t > d:
            d = t
    return d


@njit(cache=True, inline="always")
def _push_children(bmin, bmax, node, x, D, sn, sd, sp):
    """Push node's children with their box distances, the farther first so
    the nearer is searched first; returns the new stack size."""
    a = 2 * node + 1
    b = a + 1
    da = _box_mindist(bmin, bmax, a, x, 0, D)
    db = _box_mindist(bmin, bmax, b, x, 0, D)
    if da <= db:
        sn[sp] = b
        sd[sp] = db
        sn[sp + 1] = a
        sd[sp + 1] = da
    else:
        sn[sp] = a
        sd[sp] = da
        sn[sp + 1] = b
        sd[sp + 1] = db
    return sp + 2


@njit(cache=True)
def _knn_one(TP, q, leaf, k, oid, node_lo, node_hi, bmin, bmax, n_internal, hd, hp, sn, sd):
    """The k nearest neighbours of tree point q (itself excluded) in leaf ``leaf``.

    Fills hd (distances) and hp (tree positions) in increasing order of
    (distance, original index): that order is the tie convention (when the
    k-th distance is 0 the k neighbours are some k exact copies). The search
    starts in q's own leaf, then visits the siblings along its path to the
    root, nearest first: the same nodes as a root-down nearest-first search
    without computing the boxes of q's own path.
    """
    D = TP.shape[1]
    x = TP[q]
    for m in range(k):
        hd[m] = np.inf
        hp[m] = -1
    km = k - 1
    node = leaf
    lvl = 0
    while node > 0:
        lvl += 1
        node = (node - 1) >> 1
    sp = lvl
    node = leaf
    while node > 0:
        sib = node + 1 if node & 1 else node - 1
        sp -= 1
        sn[sp] = sib
        sd[sp] = _box_mindist(bmin, bmax, sib, x, 0, D)
        node = (node - 1) >> 1
    sn[lvl] = leaf
    sd[lvl] = 0.0
    sp = lvl + 1
    while sp > 0:
        sp -= 1
        node = sn[sp]
        worst = hd[km]
        # Ties at the k-th distance are explored so index order can decide,
        # except at distance 0: then the k neighbours are exact copies whose
        # identity no caller uses, and exploring every copy would cost O(N).
        if sd[sp] > worst or worst == 0.0:
            continue
        if node >= n_internal:
            for p in range(node_lo[node], node_hi[node]):
                if p == q:
                    continue
                worst = hd[km]
                d = _dist(TP, p, x, 0, D)
                if d > worst or worst == 0.0:
                    continue
                op = oid[p]
                if d == worst and (hp[km] >= 0 and op > oid[hp[km]]):
                    continue
                # insertion into the sorted list
                j = km
                while j > 0:
                    dj = hd[j - 1]
                    if dj < d or (dj == d and oid[hp[j - 1]] < op):
                        break
                    hd[j] = dj
                    hp[j] = hp[j - 1]
                    j -= 1
                hd[j] = d
                hp[j] = p
        else:
            sp = _push_children(bmin, bmax, node, x, D, sn, sd, sp)


@njit(cache=True)
def _nearest_distinct(TP, x, node_lo, node_hi, bmin, bmax, n_internal, sn, sd):
    """Smallest positive max-norm distance from x to a tree point (inf if every
    point equals x). Boxes that hold only copies of x are skipped whole, so
    many duplicates cost nothing."""
    D = TP.shape[1]
    best = np.inf
    sn[0] = 0
    sd[0] = 0.0
    sp = 1
    while sp > 0:
        sp -= 1
        node = sn[sp]
        if sd[sp] >= best or _box_maxdist(bmin, bmax, node, x, 0, D) == 0.0:
            continue
        if node >= n_internal:
            for p in range(node_lo[node], node_hi[node]):
                d = _dist(TP, p, x, 0, D)
                if 0.0 < d < best:
                    best = d
        else:
            sp = _push_children(bmin, bmax, node, x, D, sn, sd, sp)
    return best


@njit(cache=True)
def _count_one(TP, x, c0, r, strict, node_lo, node_hi, bmin, bmax, n_internal, sn):
    """Number of tree points within max-norm distance r of x (coordinates
    c0.. of a row): ``< r`` if strict else ``<= r``. Includes x itself if it is
    a tree point that qualifies."""
    D = TP.shape[1]
    count = 0
    sn[0] = 0
    sp = 1
    while sp > 0:
        sp -= 1
        node = sn[sp]
        lo = _box_mindist(bmin, bmax, node, x, c0, D)
        if lo > r or (strict and lo == r):
            continue
        hi = _box_maxdist(bmin, bmax, node, x, c0, D)
        if hi < r or (not strict and hi == r):
            count += node_hi[node] - node_lo[node]
            continue
        if node >= n_internal:
            for p in range(node_lo[node], node_hi[node]):
                d = _dist(TP, p, x, c0, D)
                if d < r or (not strict and d == r):
                    count += 1
        else:
            sn[sp] = 2 * node + 1
            sn[sp + 1] = 2 * node + 2
            sp += 2
    return count


@njit(cache=True)
def _scratch(k, depth):
    """Work arrays of one k-NN search: heap distances, heap positions, stack."""
    return (
        np.empty(k),
        np.empty(k, np.int64),
        np.empty(3 * depth + 4, np.int64),
        np.empty(3 * depth + 4),
    )


@njit(cache=True)
def _leaf_of(node_lo, n_internal, q):
    """The leaf holding tree position q (leaves cover 0..n in order)."""
    lo = n_internal
    hi = 2 * n_internal  # the last leaf
    while lo < hi:
        mid = (lo + hi + 1) >> 1
        if node_lo[mid] <= q:
            lo = mid
        else:
            hi = mid - 1
    return lo


@njit(cache=True)
def _duplicates(tree, q, sn):
    """Number of exact copies of tree point q, itself excluded."""
    TP, oid, node_lo, node_hi, bmin, bmax, n_internal, L = tree
    return _count_one(TP, TP[q], 0, 0.0, False, node_lo, node_hi, bmin, bmax, n_internal, sn) - 1


# -- joint-space k-NN for KSG ----------------------------------------------------
@njit(cache=True)
def _joint_range(tree, k, dx, start, stop, eps, epsx, epsy, dups):
    """k-NN radii of tree points start..stop-1 of the joint tree (see joint_knn)."""
    TP, oid, node_lo, node_hi, bmin, bmax, n_internal, L = tree
    D = TP.shape[1]
    hd, hp, sn, sd = _scratch(k, L)
    leaf = _leaf_of(node_lo, n_internal, start)
    for q in range(start, stop):
        while q >= node_hi[leaf]:
            leaf += 1
        _knn_one(TP, q, leaf, k, oid, node_lo, node_hi, bmin, bmax, n_internal, hd, hp, sn, sd)
        i = oid[q]
        e = hd[k - 1]
        eps[i] = e
        ex = 0.0
        ey = 0.0
        for m in range(k):
            p = hp[m]
            for c in range(dx):
                t = abs(TP[p, c] - TP[q, c])
                if t > ex:
                    ex = t
            for c in range(dx, D):
                t = abs(TP[p, c] - TP[q, c])
                if t > ey:
                    ey = t
        epsx[i] = ex
        epsy[i] = ey
        if e == 0.0:
            # an atom: count its exact duplicates (itself excluded)
            dups[i] = _duplicates(tree, q, sn)
        else:
            dups[i] = 0


@njit(cache=True, parallel=True)
def _joint_par(tree, k, dx, chunks, eps, epsx, epsy, dups):
    for c in prange(chunks.shape[0] - 1):
        _joint_range(tree, k, dx, chunks[c], chunks[c + 1], eps, epsx, epsy, dups)


@njit(cache=True)
def chunk_bounds(n, parts):
    """``parts`` + 1 boundaries splitting 0..n into near-equal chunks."""
    b = np.empty(parts + 1, np.int64)
    for c in range(parts + 1):
        b[c] = (n * c) // parts
    return b


def joint_knn(Z, k, dx, threads):
    """Per point (original order) of Z = [X | Y]: the max-norm distance ``eps``
    to the k-th neighbour, the largest x- and y-distances ``epsx``, ``epsy``
    among the k neighbours (KSG algorithm 2) and, where eps == 0, the number of
    exact duplicates ``dups`` of the point (else 0)."""
    if threads <= 1:
        return joint_knn_serial(Z, k, dx)
    n = Z.shape[0]
    eps, epsx, epsy, dups = np.empty(n), np.empty(n), np.empty(n), np.empty(n, np.int64)
    _joint_par(build_tree(Z), k, dx, chunk_bounds(n, 8 * threads), eps, epsx, epsy, dups)
    return eps, epsx, epsy, dups


@njit(cache=True)
def joint_knn_serial(Z, k, dx):
    """:func:`joint_knn` on one thread, callable from jitted code."""
    n = Z.shape[0]
    eps, epsx, epsy, dups = np.empty(n), np.empty(n), np.empty(n), np.empty(n, np.int64)
    _joint_range(build_tree(Z), k, dx, 0, n, eps, epsx, epsy, dups)
    return eps, epsx, epsy, dups


# -- marginal counts -------------------------------------------------------------
@njit(cache=True, inline="always")
def _within(dist, r, strict):
    return dist < r or (not strict and dist == r)


@njit(cache=True)
def _gallop_bounds(xs, p, r, st):
    """[lo, hi): the sorted positions j with |xs[j] - xs[p]| within r (< r if st,
    else <= r), p included. The predicate holds on one run around p, because
    floating subtraction is monotone, so a galloping search finds its ends."""
    n = xs.shape[0]
    v = xs[p]
    lo = p
    if p > 0 and _within(v - xs[p - 1], r, st):
        ok = p - 1
        step = 1
        bad = -1
        while True:
            j = p - 1 - step
            if j < 0:
                break
            if _within(v - xs[j], r, st):
                ok = j
                step *= 2
            else:
                bad = j
                break
        while ok - bad > 1:
            mid = (ok + bad) >> 1
            if _within(v - xs[mid], r, st):
                ok = mid
            else:
                bad = mid
        lo = ok
    hi = p + 1
    if p < n - 1 and _within(xs[p + 1] - v, r, st):
        ok = p + 1
        step = 1
        bad = n
        while True:
            j = p + 1 + step
            if j >= n:
                break
            if _within(xs[j] - v, r, st):
                ok = j
                step *= 2
            else:
                bad = j
                break
        while bad - ok > 1:
            mid = (ok + bad) >> 1
            if _within(xs[mid] - v, r, st):
                ok = mid
            else:
                bad = mid
        hi = ok + 1
    return lo, hi


@njit(cache=True)
def _sorted_range(xs, order, radius, strict, start, stop, out):
    """Counts for sorted positions start..stop-1 (see marginal_counts)."""
    for p in range(start, stop):
        i = order[p]
        r = radius[i]
        lo, hi = _gallop_bounds(xs, p, r, strict and r > 0.0)
        out[i] = hi - lo - 1


@njit(cache=True)
def _bounds2_range(xs, rx, ys, ry, radius, strict, start, stop, b):
    """Rank bounds in both sorted columns for points start..stop-1."""
    for i in range(start, stop):
        r = radius[i]
        st = strict and r > 0.0
        b[i, 0], b[i, 1] = _gallop_bounds(xs, rx[i], r, st)
        b[i, 2], b[i, 3] = _gallop_bounds(ys, ry[i], r, st)


@njit(cache=True, parallel=True)
def _bounds2_par(xs, rx, ys, ry, radius, strict, chunks, b):
    for c in prange(chunks.shape[0] - 1):
        _bounds2_range(xs, rx, ys, ry, radius, strict, chunks[c], chunks[c + 1], b)


@njit(cache=True)
def _rank_box_counts(ox, ry, b, out):
    """out[i] = #{j : b[i,0] <= rank_x(j) < b[i,1], b[i,2] <= rank_y(j) < b[i,3]} - 1.

    Offline dominance counting: with F(u, v) = #{j : rank_x(j) < u, rank_y(j) < v}
    each box is F(b1,b3) - F(b0,b3) - F(b1,b2) + F(b0,b2); the 4n corner
    queries are bucketed by u and answered in one sweep over u that inserts
    the points in x order into a Fenwick tree over y ranks. O(n log n).
    """
    n = b.shape[0]
    start = np.zeros(n + 2, np.int64)
    for i in range(n):
        start[b[i, 0] + 1] += 1
        start[b[i, 1] + 1] += 1
    for u in range(n + 1):
        start[u + 1] += start[u]
    # 2 corners per (u, point): store the point; both v's are read from b
    fill = start.copy()
    qi = np.empty(2 * n, np.int64)
    qs = np.empty(2 * n, np.int64)
    for i in range(n):
        u = b[i, 0]
        qi[fill[u]] = i
        qs[fill[u]] = -1
        fill[u] += 1
        u = b[i, 1]
        qi[fill[u]] = i
        qs[fill[u]] = 1
        fill[u] += 1
    fen = np.zeros(n + 1, np.int64)
    acc = np.full(n, -1, np.int64)
    for u in range(n + 1):
        if u > 0:
            pos = ry[ox[u - 1]] + 1
            while pos <= n:
                fen[pos] += 1
                pos += pos & (-pos)
        for q in range(start[u], start[u + 1]):
            i = qi[q]
            pos = b[i, 3]
            s = 0
            while pos > 0:
                s += fen[pos]
                pos -= pos & (-pos)
            pos = b[i, 2]
            while pos > 0:
                s -= fen[pos]
                pos -= pos & (-pos)
            acc[i] += qs[q] * s
    for i in range(n):
        out[i] = acc[i]


@njit(cache=True, parallel=True)
def _sorted_par(xs, order, radius, strict, chunks, out):
    for c in prange(chunks.shape[0] - 1):
        _sorted_range(xs, order, radius, strict, chunks[c], chunks[c + 1], out)


@njit(cache=True)
def _tree_count_range(tree, radius, strict, start, stop, out):
    TP, oid, node_lo, node_hi, bmin, bmax, n_internal, L = tree
    sn = np.empty(2 * L + 4, np.int64)
    for q in range(start, stop):
        i = oid[q]
        r = radius[i]
        st = strict and r > 0.0
        # the query is a tree point and always within r of itself: drop it
        out[i] = _count_one(TP, TP[q], 0, r, st, node_lo, node_hi, bmin, bmax, n_internal, sn) - 1


@njit(cache=True, parallel=True)
def _tree_count_par(tree, radius, strict, chunks, out):
    for c in prange(chunks.shape[0] - 1):
        _tree_count_range(tree, radius, strict, chunks[c], chunks[c + 1], out)


@njit(cache=True)
def _sorted_column(X, c):
    """(order, values): argsort of column c of X and the column in that order."""
    order = np.argsort(X[:, c])
    xs = np.empty(X.shape[0])
    for p in range(X.shape[0]):
        xs[p] = X[order[p], c]
    return order, xs


@njit(cache=True)
def _ranks2(X):
    """Both columns of a two-column X sorted, with each row's rank in each."""
    n = X.shape[0]
    ox, xs = _sorted_column(X, 0)
    oy, ys = _sorted_column(X, 1)
    rx = np.empty(n, np.int64)
    ry = np.empty(n, np.int64)
    for p in range(n):
        rx[ox[p]] = p
        ry[oy[p]] = p
    return ox, xs, rx, ys, ry


@njit(cache=True)
def marginal_counts_serial(X, radius, strict):
    """:func:`marginal_counts` on one thread, callable from jitted code."""
    n = X.shape[0]
    out = np.empty(n, np.int64)
    if X.shape[1] == 1:
        order, xs = _sorted_column(X, 0)
        _sorted_range(xs, order, radius, strict, 0, n, out)
    elif X.shape[1] == 2:
        ox, xs, rx, ys, ry = _ranks2(X)
        b = np.empty((n, 4), np.int64)
        _bounds2_range(xs, rx, ys, ry, radius, strict, 0, n, b)
        _rank_box_counts(ox, ry, b, out)
    else:
        _tree_count_range(build_tree(X), radius, strict, 0, n, out)
    return out


def marginal_counts(X, radius, strict, threads):
    """For each row i of X: #{j != i : ||x_j - x_i||_max < radius[i]} if strict,
    else ``<=``; a zero radius always counts with ``<=`` (exact duplicates).
    The counts are exact, so they do not depend on ``threads``."""
    if threads <= 1:
        return marginal_counts_serial(X, radius, strict)
    n = X.shape[0]
    out = np.empty(n, np.int64)
    chunks = chunk_bounds(n, 8 * threads)
    if X.shape[1] == 1:
        order, xs = _sorted_column(X, 0)
        _sorted_par(xs, order, radius, strict, chunks, out)
    elif X.shape[1] == 2:
        ox, xs, rx, ys, ry = _ranks2(X)
        b = np.empty((n, 4), np.int64)
        _bounds2_par(xs, rx, ys, ry, radius, strict, chunks, b)
        _rank_box_counts(ox, ry, b, out)
    else:
        _tree_count_par(build_tree(X), radius, strict, chunks, out)
    return out


# -- final sums ----------------------------------------------------------------
@njit(cache=True, inline="always")
def _ksg_term(algorithm, k, psi_k, e, m, nx, ny):
    """One point's KSG term without psi(N); an atom (e == 0) by Gao et al."""
    if e == 0.0:
        return digamma_int(m) - digamma_int(nx + 1) - digamma_int(ny + 1)
    if algorithm == 1:
        return psi_k - digamma_int(nx + 1) - digamma_int(ny + 1)
    return psi_k - 1.0 / k - digamma_int(nx) - digamma_int(ny)


@njit(cache=True)
def ksg_sum(algorithm, k, eps, dups, nx, ny):
    """KSG estimate in nats from the per-point quantities (see ksg.py)."""
    n = eps.shape[0]
    s = 0.0
    psi_k = digamma_int(k)
    for i in range(n):
        s += _ksg_term(algorithm, k, psi_k, eps[i], dups[i], nx[i], ny[i])
    return digamma_int(n) + s / n


@njit(cache=True)
def ksg_local(algorithm, k, eps, dups, nx, ny):
    """Per-point KSG terms in nats (their mean is the estimate of ksg_sum)."""
    n = eps.shape[0]
    out = np.empty(n)
    base = digamma_int(n)
    psi_k = digamma_int(k)
    for i in range(n):
        out[i] = base + _ksg_term(algorithm, k, psi_k, eps[i], dups[i], nx[i], ny[i])
    return out


# -- Kozachenko-Leonenko ---------------------------------------------------------
@njit(cache=True)
def _kl_range(tree, k, start, stop, logr, kk):
    TP, oid, node_lo, node_hi, bmin, bmax, n_internal, L = tree
    n = TP.shape[0]
    hd, hp, sn, sd = _scratch(k, L)
    leaf = _leaf_of(node_lo, n_internal, start)
    for q in range(start, stop):
        while q >= node_hi[leaf]:
            leaf += 1
        _knn_one(TP, q, leaf, k, oid, node_lo, node_hi, bmin, bmax, n_internal, hd, hp, sn, sd)
        i = oid[q]
        e = hd[k - 1]
        kq = k
        if e == 0.0:
            # k or more exact duplicates: raise the order to the first distinct
            # neighbour, k_i = m + 1 for m duplicates (-1 flags "none exists")
            m = _duplicates(tree, q, sn)
            if m >= n - 1:
                logr[i] = 0.0
                kk[i] = -1
                continue
            kq = m + 1
            # the (m + 1)-th neighbour is the nearest one that is not a copy
            e = _nearest_distinct(TP, TP[q], node_lo, node_hi, bmin, bmax, n_internal, sn, sd)
        logr[i] = np.log(2.0 * e)
        kk[i] = kq


@njit(cache=True, parallel=True)
def _kl_par(tree, k, chunks, logr, kk):
    for c in prange(chunks.shape[0] - 1):
        _kl_range(tree, k, chunks[c], chunks[c + 1], logr, kk)


@njit(cache=True)
def kl_sum(logr, kk, d):
    """psi(N) - <psi(k_i)> + d <log(2 r_i)> in nats."""
    n = logr.shape[0]
    s = 0.0
    for i in range(n):
        s += d * logr[i] - digamma_int(kk[i])
    return digamma_int(n) + s / n


@njit(cache=True)
def kl_local(logr, kk, d):
    """Per-point psi(N) - psi(k_i) + d log(2 r_i) in nats (mean: kl_sum)."""
    n = logr.shape[0]
    out = np.empty(n)
    base = digamma_int(n)
    for i in range(n):
        out[i] = base + d * logr[i] - digamma_int(kk[i])
    return out


def kl_terms(X, k, threads):
    """Per point: log(2 r_i), r_i the max-norm distance to the k_i-th neighbour,
    and k_i (k, or raised past exact duplicates; -1 if the point has no distinct
    neighbour at all)."""
    n = X.shape[0]
    tree = build_tree(X)
    logr = np.empty(n)
    kk = np.empty(n, np.int64)
    if threads <= 1:
        _kl_range(tree, k, 0, n, logr, kk)
    else:
        _kl_par(tree, k, chunk_bounds(n, 8 * threads), logr, kk)
    return logr, kk


# -- Frenzel-Pompe conditional mutual information ----------------------------------
@njit(cache=True, inline="always")
def _fp_term(psi_k, e, m, nxz, nyz, nz):
    """One point's Frenzel-Pompe term; an atom (e == 0) by the mixed-data rule
    of Gao et al. / Mesner & Shalizi, with m exact copies in the joint space."""
    t = digamma_int(nz + 1) - digamma_int(nxz + 1) - digamma_int(nyz + 1)
    if e == 0.0:
        return digamma_int(m) + t
    return psi_k + t


@njit(cache=True)
def cmi_sum(k, eps, dups, nxz, nyz, nz):
    """Frenzel-Pompe I(X;Y|Z) in nats, psi(k) - <psi(n_xz+1) + psi(n_yz+1) -
    psi(n_z+1)>: the serial mean of the per-point terms of cmi_local."""
    terms = cmi_local(k, eps, dups, nxz, nyz, nz)
    s = 0.0
    for v in terms:
        s += v
    return s / terms.shape[0]


@njit(cache=True)
def cmi_local(k, eps, dups, nxz, nyz, nz):
    """Per-point Frenzel-Pompe terms in nats (their mean is cmi_sum)."""
    n = eps.shape[0]
    out = np.empty(n)
    psi_k = digamma_int(k)
    for i in range(n):
        out[i] = _fp_term(psi_k, eps[i], dups[i], nxz[i], nyz[i], nz[i])
    return out


# -- surrogate null distributions ------------------------------------------------
@njit(cache=True)
def _columns(W, c0, c1, c2, c3):
    """Contiguous copy of the columns c0..c1-1 and c2..c3-1 of W."""
    n = W.shape[0]
    out = np.empty((n, c1 - c0 + c3 - c2))
    for i in range(n):
        m = 0
        for c in range(c0, c1):
            out[i, m] = W[i, c]
            m += 1
        for c in range(c2, c3):
            out[i, m] = W[i, c]
            m += 1
    return out


@njit(cache=True)
def surrogate_value(A, B, C, perm, k, algorithm):
    """KSG I(A; B[perm]) if C has no columns, else Frenzel-Pompe I(A; B[perm] | C),
    in nats, serially: the same kernels and sums as the estimator's own path."""
    n = A.shape[0]
    da, db, dc = A.shape[1], B.shape[1], C.shape[1]
    W = np.empty((n, da + db + dc))
    for i in range(n):
        for c in range(da):
            W[i, c] = A[i, c]
        for c in range(db):
            W[i, da + c] = B[perm[i], c]
        for c in range(dc):
            W[i, da + db + c] = C[i, c]
    eps, epsx, epsy, dups = joint_knn_serial(W, k, da)
    D = da + db + dc
    if dc == 0:
        if algorithm == 1:
            nx = marginal_counts_serial(A, eps, True)
            ny = marginal_counts_serial(_columns(W, da, D, D, D), eps, True)
        else:
            nx = marginal_counts_serial(A, epsx, False)
            ny = marginal_counts_serial(_columns(W, da, D, D, D), epsy, False)
        return ksg_sum(algorithm, k, eps, dups, nx, ny)
    nxz = marginal_counts_serial(_columns(W, 0, da, da + db, D), eps, True)
    nyz = marginal_counts_serial(_columns(W, da, D, D, D), eps, True)
    nz = marginal_counts_serial(C, eps, True)
    return cmi_sum(k, eps, dups, nxz, nyz, nz)


@njit(cache=True)
def _null_serial(A, B, C, perms, k, algorithm, out):
    for r in range(perms.shape[0]):
        out[r] = surrogate_value(A, B, C, perms[r], k, algorithm)


@njit(cache=True, parallel=True)
def _null_par(A, B, C, perms, k, algorithm, out):
    for r in prange(perms.shape[0]):
        out[r] = surrogate_value(A, B, C, perms[r], k, algorithm)


def null_distribution(A, B, C, perms, k, algorithm, threads):
    """surrogate_value for every row of ``perms``, one surrogate per thread at a
    time (each computed serially, so the values do not depend on ``threads``)."""
    out = np.empty(perms.shape[0])
    if C is None:
        C = np.empty((A.shape[0], 0))
    (_null_serial if threads <= 1 else _null_par)(A, B, C, perms, k, algorithm, out)
    return out
