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

Spaces of up to three dimensions are searched on a uniform grid instead
(box-assisted search, as in TISEAN and Kraskov's MILCA code): the cell size is
set so that a point's cell holds about GRID_OCCUPANCY points, cells are
searched ring by ring outward, and the search stops when the k-th distance
is below a bound built from coordinates of actual points beyond the rings,
so it finds exactly the tree's neighbours (the same tie rule). Clustered or
heavy-tailed data whose grid cannot be made fine enough fall back to the tree.

KSG algorithm 1 on one x and one y column without a Theiler window (the
common 1-D x 1-D mutual information) needs only the k-th distance, so it has
its own plane grid (:func:`build_plane`, :func:`_plane_range`): the points in
x-major cell order as two contiguous coordinate arrays, the 3 x 3 block of
cells around a query scanned first (three runs of consecutive cells, the k
smallest distances kept without data-dependent branches), then the smallest
rectangle of cells outside which no point can be nearer than the k-th
distance. The k-th distance is the k-th smallest of the distances to all
other points whatever the order of ties, so it equals the tree's and the
brute-force value.

One-dimensional marginals are counted on sorted values (an LSD radix sort)
with a search outward from a bucket table's guess of each bound: O(1) steps
per point for smooth data. Every bound is decided by the exact predicate
``|x_j - x_i| < r``, so the counts equal a brute-force count.

Theiler window: every search and count takes ``w`` and ``trial`` (one id per
row, or an empty array for one series) and leaves out the rows j with
``|i - j| <= w`` of the same trial (see :func:`_excluded`); w = 0 leaves out
the point itself only.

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


# -- Theiler window (dynamic correlation exclusion) ------------------------------
@njit(cache=True, inline="always")
def _excluded(i, j, w, trial):
    """Whether row j lies in row i's Theiler window (i itself included): the
    rows are time steps, so |i - j| <= w, and of the same trial when ``trial``
    (one id per row) is given; an empty ``trial`` means a single series. With
    w = 0 only i itself is excluded, the plain estimator."""
    if abs(i - j) > w:
        return False
    return trial.shape[0] == 0 or trial[i] == trial[j]


@njit(cache=True)
def _window_within(P, i, r, strict, w, trial):
    """Number of rows j != i of P in i's Theiler window with max-norm distance
    ``< r`` (strict) or ``<= r`` to row i: what a count over all rows must drop."""
    n, D = P.shape
    count = 0
    for j in range(max(0, i - w), min(n, i + w + 1)):
        if j == i or not _excluded(i, j, w, trial):
            continue
        d = 0.0
        for c in range(D):
            t = abs(P[j, c] - P[i, c])
            if t > d:
                d = t
        if d < r or (not strict and d == r):
            count += 1
    return count


@njit(cache=True)
def window_correct(P, radius, strict, w, trial, out):
    """Subtract from each count out[i] (over all rows j != i of P within
    radius[i]) the rows of i's Theiler window; a zero radius counts ``<=``."""
    for i in range(P.shape[0]):
        r = radius[i]
        out[i] -= _window_within(P, i, r, strict and r > 0.0, w, trial)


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
def _knn_one(
    TP, q, leaf, k, oid, node_lo, node_hi, bmin, bmax, n_internal, hd, hp, sn, sd, w, trial
):
    """The k nearest neighbours of tree point q (itself excluded) in leaf ``leaf``.

    Fills hd (distances) and hp (tree positions) in increasing order of
    (distance, original index): that order is the tie convention (when the
    k-th distance is 0 the k neighbours are some k exact copies). The search
    starts in q's own leaf, then visits the siblings along its path to the
    root, nearest first: the same nodes as a root-down nearest-first search
    without computing the boxes of q's own path. Points in q's Theiler window
    (``w``, ``trial``: see :func:`_excluded`) are never neighbours.
    """
    D = TP.shape[1]
    x = TP[q]
    oq = oid[q]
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
                if _excluded(oq, oid[p], w, trial):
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
def _nearest_distinct(TP, x, node_lo, node_hi, bmin, bmax, n_internal, sn, sd, oid, oq, w, trial):
    """Smallest positive max-norm distance from x to a tree point outside the
    Theiler window of row oq (inf if there is none). Boxes that hold only
    copies of x are skipped whole, so many duplicates cost nothing."""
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
                if 0.0 < d < best and not _excluded(oq, oid[p], w, trial):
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
def _duplicates(tree, q, sn, P, w, trial):
    """Number of exact copies of tree point q outside its Theiler window (P:
    the points in their original order)."""
    TP, oid, node_lo, node_hi, bmin, bmax, n_internal, L = tree
    m = _count_one(TP, TP[q], 0, 0.0, False, node_lo, node_hi, bmin, bmax, n_internal, sn) - 1
    if w > 0:
        m -= _window_within(P, oid[q], 0.0, False, w, trial)
    return m


# -- box-assisted search: a uniform grid for spaces of up to three dimensions ------
#: widest space searched on the grid; wider spaces use the k-d tree
GRID_MAX_DIM = 3
#: the mean number of points in a random point's cell the grid is sized for
GRID_OCCUPANCY = 2.0
#: above this mean occupancy (clustered or heavy-tailed data, many exact copies,
#: where the grid cannot be made fine enough) the k-d tree is used instead
GRID_MAX_OCCUPANCY = 24.0


@njit(cache=True)
def _grid_cells(P, G, lo, inv, gc):
    """Cell coordinates gc (n, 3) of the rows of P and their flat cell ids.

    The D coordinates of a row fill the last D of the three cell slots (the
    others are 0). A cell index min(floor((v - lo) * inv), G - 1) is a
    monotone function of v, so the points of the cells >= c along a slot are
    exactly those with the largest values there: the bounds of the search
    below are exact."""
    n, D = P.shape
    off = 3 - D
    flat = np.empty(n, np.int64)
    for i in range(n):
        f = 0
        for s in range(3):
            c = 0
            if s >= off:
                a = s - off
                c = int((P[i, a] - lo[a]) * inv[a])
                if c > G[s] - 1:
                    c = G[s] - 1
            gc[i, s] = c
            f = f * G[s] + c
        flat[i] = f
    return flat


@njit(cache=True)
def _grid_inverse(G, lo, hi, off, D, inv):
    """inv[a] = G / (hi - lo) per coordinate; a coordinate without spread (or
    too little for a finite scale) gets one cell."""
    for a in range(D):
        s = off + a
        span = hi[a] - lo[a]
        inv[a] = 0.0
        if span > 0.0:
            t = G[s] / span
            if np.isfinite(t):
                inv[a] = t
            else:
                G[s] = 1
        else:
            G[s] = 1


@njit(cache=True)
def _grid_shape(P, occupancy, max_cells):
    """Cells per slot (G), lower corner and inverse cell sizes of a grid on
    which a random point's cell holds about ``occupancy`` points.

    A coarse grid of about n / 32 cells measures the mean occupancy seen by a
    point, sum_c n_c^2 / n, and the cell size is scaled from it (the occupancy
    grows with the cell volume); at most ``max_cells`` cells."""
    n, D = P.shape
    off = 3 - D
    lo = np.empty(D)
    hi = np.empty(D)
    for a in range(D):
        lo[a] = np.inf
        hi[a] = -np.inf
    for i in range(n):
        for a in range(D):
            v = P[i, a]
            if v < lo[a]:
                lo[a] = v
            if v > hi[a]:
                hi[a] = v
    G = np.ones(3, np.int64)
    inv = np.zeros(D)
    m = 0
    for a in range(D):
        if hi[a] > lo[a]:
            m += 1
    if m == 0:
        return G, lo, inv
    g0 = max(1, int((n / 32.0) ** (1.0 / m)))
    for a in range(D):
        G[off + a] = g0 if hi[a] > lo[a] else 1
    _grid_inverse(G, lo, hi, off, D, inv)
    gc = np.empty((n, 3), np.int64)
    flat = _grid_cells(P, G, lo, inv, gc)
    cnt = np.zeros(G[0] * G[1] * G[2], np.int64)
    for i in range(n):
        cnt[flat[i]] += 1
    s0 = 0.0
    for c in range(cnt.shape[0]):
        s0 += float(cnt[c]) * float(cnt[c])
    s0 /= n
    # linear cell size relative to the coarse one
    f = (occupancy / s0) ** (1.0 / m)
    for a in range(D):
        if G[off + a] > 1 or hi[a] > lo[a]:
            G[off + a] = max(1, min(1 << 20, int(np.ceil(G[off + a] / f))))
    while G[0] * G[1] * G[2] > max_cells:
        for s in range(3):
            G[s] = max(1, (G[s] * 9) // 10)
    _grid_inverse(G, lo, hi, off, D, inv)
    return G, lo, inv


@njit(cache=True, inline="always")
def _cell_sort(flat, ncell):
    """Counting sort of the points by cell (or bucket) index ``flat``: ``(start, gid, occ)``,
    the cells' ranges [start[c], start[c + 1]), the original row of each point in
    cell order (rows in order within a cell) and the sum of squared cell counts."""
    n = flat.shape[0]
    start = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        start[flat[i] + 1] += 1
    occ = 0.0
    for c in range(ncell):
        occ += float(start[c + 1]) * float(start[c + 1])
        start[c + 1] += start[c]
    fill = start[:ncell].copy()
    gid = np.empty(n, np.int64)
    for i in range(n):
        f = flat[i]
        gid[fill[f]] = i
        fill[f] += 1
    return start, gid, occ


@njit(cache=True, inline="always")
def _cell_bounds(v, cell, g, R, L):
    """Per cell index c of one axis (``g`` cells; ``v`` the coordinates, ``cell`` the
    points' cell indices on it): R[c] the smallest coordinate in cells >= c, L[c + 1]
    the largest in cells <= c (R[g] and L[0] stay as given: +inf and -inf)."""
    cmin = np.full(g, np.inf)
    cmax = np.full(g, -np.inf)
    for i in range(v.shape[0]):
        c = cell[i]
        x = v[i]
        if x < cmin[c]:
            cmin[c] = x
        if x > cmax[c]:
            cmax[c] = x
    for c in range(g - 1, -1, -1):
        R[c] = min(cmin[c], R[c + 1])
    for c in range(g):
        L[c + 1] = max(L[c], cmax[c])


@njit(cache=True)
def build_grid(P, occupancy=GRID_OCCUPANCY, cells_per_point=4):
    """Uniform grid of the rows of P (n, D <= 3) for box-assisted search.

    Returns ``(GP, gid, gcs, start, G, Rmin, Lmax, S)``: the points in cell
    order (n, 3: the D coordinates in the last D slots, zeros before), their
    original rows, their cell coordinates, the cells' ranges
    [start[c], start[c + 1]) into GP, the cells per slot, for every slot s
    and cell index c the smallest coordinate of a point in cells >= c
    (``Rmin[s, c]``) and the largest in cells < c (``Lmax[s, c]``), and the
    mean occupancy a point sees (sum of squared cell counts over n).
    """
    n, D = P.shape
    off = 3 - D
    G, lo, inv = _grid_shape(P, occupancy, cells_per_point * n + 64)
    gc = np.empty((n, 3), np.int64)
    flat = _grid_cells(P, G, lo, inv, gc)
    start, gid, occ = _cell_sort(flat, G[0] * G[1] * G[2])
    GP = np.zeros((n, 3))
    gcs = np.empty((n, 3), np.int64)
    for p in range(n):
        i = gid[p]
        for a in range(D):
            GP[p, off + a] = P[i, a]
        for s in range(3):
            gcs[p, s] = gc[i, s]
    gmax = max(G[0], max(G[1], G[2]))
    Rmin = np.full((3, gmax + 1), np.inf)
    Lmax = np.full((3, gmax + 1), -np.inf)
    for a in range(D):
        s = off + a
        _cell_bounds(P[:, a], gc[:, s], G[s], Rmin[s], Lmax[s])
    return GP, gid, gcs, start, G, Rmin, Lmax, occ / n


@njit(cache=True, inline="always")
def _grid_scan(GP, gid, lo, hi, x0, x1, x2, km, hd, hp, oq, w, trial):
    """Offer the grid points lo..hi-1 to the sorted k-NN list (hd, hp): the
    same insertion, order (distance, original row) and tie rule as _knn_one
    (the unused slots of GP are zeros on both sides of every difference)."""
    worst = hd[km]
    for p in range(lo, hi):
        d = max(abs(GP[p, 0] - x0), max(abs(GP[p, 1] - x1), abs(GP[p, 2] - x2)))
        if d > worst or worst == 0.0:
            continue
        op = gid[p]
        if _excluded(oq, op, w, trial):
            continue
        if d == worst and (hp[km] >= 0 and op > gid[hp[km]]):
            continue
        j = km
        while j > 0:
            dj = hd[j - 1]
            if dj < d or (dj == d and gid[hp[j - 1]] < op):
                break
            hd[j] = dj
            hp[j] = hp[j - 1]
            j -= 1
        hd[j] = d
        hp[j] = p
        worst = hd[km]


@njit(cache=True, inline="always")
def _cell_gap(Rmin, Lmax, s, c, cq, v):
    """A lower bound on |u - v| along slot s for points u in cells of index c,
    v's own cell being cq: the nearest coordinate of an actual point there."""
    if c > cq:
        return Rmin[s, c] - v
    if c < cq:
        return v - Lmax[s, c + 1]
    return 0.0


@njit(cache=True, inline="always")
def _ring_bound(Rmin, Lmax, G, gcs, q, x, off, r):  # x: the 3 slots of q
    """A lower bound on the distance from grid point q (coordinates x) to any
    point in a cell beyond ring r of q's cell (inf if there is none)."""
    bound = np.inf
    for s in range(off, 3):
        v = x[s]
        c = gcs[q, s]
        j = c + r + 1
        if j < G[s]:
            t = Rmin[s, j] - v
            if t < bound:
                bound = t
        j = c - r - 1
        if j >= 0:
            t = v - Lmax[s, j + 1]
            if t < bound:
                bound = t
    return bound


@njit(cache=True)
def _grid_knn_one(grid, q, k, hd, hp, w, trial, cg, cf):
    """The k nearest neighbours of grid point q outside its Theiler window, in
    the order (distance, original row): :func:`_knn_one` on the grid.

    Rings of cells around q's cell are searched outward, ring r being the
    cells at Chebyshev cell distance r; a cell is skipped when its gap (the
    nearest coordinate of an actual point there, per slot) exceeds the
    current k-th distance, and the cells of ring 1 are visited nearest first
    (cg, cf: scratch for their gaps and ids). After ring r every point not
    yet seen lies in a cell beyond it along some slot, so at least as far from
    q as the nearest coordinate beyond the ring (``Rmin``/``Lmax``: an exact
    bound). The search stops once the k-th distance is below that bound, so
    every point tied with it has been seen.
    """
    GP, gid, gcs, start, G, Rmin, Lmax, occ = grid
    off = 0  # slots without coordinates have one cell: no bound from them
    x = GP[q]
    oq = gid[q]
    km = k - 1
    for m in range(k):
        hd[m] = np.inf
        hp[m] = -1
    c0 = gcs[q, 0]
    c1 = gcs[q, 1]
    c2 = gcs[q, 2]
    G0 = G[0]
    G1 = G[1]
    G2 = G[2]
    v0 = x[0]
    v1 = x[1]
    v2 = x[2]
    # ring 0: q's own cell
    f = (c0 * G1 + c1) * G2 + c2
    _grid_scan(GP, gid, start[f], start[f + 1], v0, v1, v2, km, hd, hp, oq, w, trial)
    worst = hd[km]
    if worst == 0.0:
        return
    bound = _ring_bound(Rmin, Lmax, G, gcs, q, x, off, 0)
    if bound == np.inf or worst < bound:
        return
    # ring 1, nearest cell first
    nc = 0
    for a in range(max(c0 - 1, 0), min(c0 + 1, G0 - 1) + 1):
        ga = _cell_gap(Rmin, Lmax, 0, a, c0, v0)
        for b in range(max(c1 - 1, 0), min(c1 + 1, G1 - 1) + 1):
            gb = max(ga, _cell_gap(Rmin, Lmax, 1, b, c1, v1))
            base = (a * G1 + b) * G2
            for c in range(max(c2 - 1, 0), min(c2 + 1, G2 - 1) + 1):
                f = base + c
                if f == (c0 * G1 + c1) * G2 + c2 or start[f] == start[f + 1]:
                    continue
                gap = max(gb, _cell_gap(Rmin, Lmax, 2, c, c2, v2))
                j = nc
                while j > 0 and cg[j - 1] > gap:
                    cg[j] = cg[j - 1]
                    cf[j] = cf[j - 1]
                    j -= 1
                cg[j] = gap
                cf[j] = f
                nc += 1
    for j in range(nc):
        if cg[j] > hd[km]:
            break
        f = cf[j]
        _grid_scan(GP, gid, start[f], start[f + 1], v0, v1, v2, km, hd, hp, oq, w, trial)
    r = 1
    while True:
        worst = hd[km]
        if worst == 0.0:
            return
        bound = _ring_bound(Rmin, Lmax, G, gcs, q, x, off, r)
        if bound == np.inf or worst < bound:
            return
        r += 1
        for a in range(max(c0 - r, 0), min(c0 + r, G0 - 1) + 1):
            lba = _cell_gap(Rmin, Lmax, 0, a, c0, v0)
            if lba > hd[km]:
                continue
            edge_a = a - c0 == r or c0 - a == r
            for b in range(max(c1 - r, 0), min(c1 + r, G1 - 1) + 1):
                lbb = max(lba, _cell_gap(Rmin, Lmax, 1, b, c1, v1))
                if lbb > hd[km]:
                    continue
                base = (a * G1 + b) * G2
                if edge_a or b - c1 == r or c1 - b == r:
                    # a row of the ring: consecutive cells, scanned as one
                    # range after trimming cells farther than the k-th distance
                    lo = max(c2 - r, 0)
                    hi = min(c2 + r, G2 - 1)
                    while lo < c2 and max(lbb, _cell_gap(Rmin, Lmax, 2, lo, c2, v2)) > hd[km]:
                        lo += 1
                    while hi > c2 and max(lbb, _cell_gap(Rmin, Lmax, 2, hi, c2, v2)) > hd[km]:
                        hi -= 1
                    _grid_scan(
                        GP,
                        gid,
                        start[base + lo],
                        start[base + hi + 1],
                        v0,
                        v1,
                        v2,
                        km,
                        hd,
                        hp,
                        oq,
                        w,
                        trial,
                    )
                else:
                    f = c2 - r
                    if f >= 0 and _cell_gap(Rmin, Lmax, 2, f, c2, v2) <= hd[km]:
                        f += base
                        _grid_scan(
                            GP, gid, start[f], start[f + 1], v0, v1, v2, km, hd, hp, oq, w, trial
                        )
                    f = c2 + r
                    if f < G2 and _cell_gap(Rmin, Lmax, 2, f, c2, v2) <= hd[km]:
                        f += base
                        _grid_scan(
                            GP, gid, start[f], start[f + 1], v0, v1, v2, km, hd, hp, oq, w, trial
                        )


@njit(cache=True)
def _grid_copies(grid, q, w, trial):
    """Exact copies of grid point q outside its Theiler window (all in q's cell)."""
    GP, gid, gcs, start, G, Rmin, Lmax, occ = grid
    D = GP.shape[1]
    f = (gcs[q, 0] * G[1] + gcs[q, 1]) * G[2] + gcs[q, 2]
    m = 0
    for p in range(start[f], start[f + 1]):
        same = True
        for c in range(D):
            if GP[p, c] != GP[q, c]:
                same = False
                break
        if same and not _excluded(gid[q], gid[p], w, trial):
            m += 1
    return m


@njit(cache=True)
def _grid_joint_range(grid, k, dx, ny, start, stop, eps, epsx, epsy, dups, w, trial):
    """:func:`_joint_range` on the grid, for grid points start..stop-1."""
    GP, gid, gcs, cstart, G, Rmin, Lmax, occ = grid
    D = 3
    off = D - dx - ny
    hd = np.empty(k)
    hp = np.empty(k, np.int64)
    cg = np.empty(27)
    cf = np.empty(27, np.int64)
    for q in range(start, stop):
        _grid_knn_one(grid, q, k, hd, hp, w, trial, cg, cf)
        i = gid[q]
        e = hd[k - 1]
        eps[i] = e
        ex = 0.0
        ey = 0.0
        for m in range(k):
            p = hp[m]
            for c in range(off, off + dx):
                t = abs(GP[p, c] - GP[q, c])
                if t > ex:
                    ex = t
            for c in range(off + dx, D):
                t = abs(GP[p, c] - GP[q, c])
                if t > ey:
                    ey = t
        epsx[i] = ex
        epsy[i] = ey
        dups[i] = _grid_copies(grid, q, w, trial) if e == 0.0 else 0


@njit(cache=True, parallel=True)
def _grid_joint_par(grid, k, dx, ny, chunks, eps, epsx, epsy, dups, w, trial):
    for c in prange(chunks.shape[0] - 1):
        _grid_joint_range(
            grid, k, dx, ny, chunks[c], chunks[c + 1], eps, epsx, epsy, dups, w, trial
        )


def grid_suits(P):
    """The grid for P, or None where the k-d tree suits better (more than
    GRID_MAX_DIM columns, or a mean occupancy above GRID_MAX_OCCUPANCY)."""
    if P.shape[1] > GRID_MAX_DIM or P.shape[0] == 0:
        return None
    grid = build_grid(P)
    if grid[7] > GRID_MAX_OCCUPANCY:
        return None
    return grid


# -- joint-space k-NN for KSG ----------------------------------------------------
@njit(cache=True)
def _joint_range(tree, k, dx, start, stop, eps, epsx, epsy, dups, P, w, trial):
    """k-NN radii of tree points start..stop-1 of the joint tree (see joint_knn)."""
    TP, oid, node_lo, node_hi, bmin, bmax, n_internal, L = tree
    D = TP.shape[1]
    hd, hp, sn, sd = _scratch(k, L)
    leaf = _leaf_of(node_lo, n_internal, start)
    for q in range(start, stop):
        while q >= node_hi[leaf]:
            leaf += 1
        _knn_one(
            TP, q, leaf, k, oid, node_lo, node_hi, bmin, bmax, n_internal, hd, hp, sn, sd, w, trial
        )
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
            dups[i] = _duplicates(tree, q, sn, P, w, trial)
        else:
            dups[i] = 0


@njit(cache=True, parallel=True)
def _joint_par(tree, k, dx, chunks, eps, epsx, epsy, dups, P, w, trial):
    for c in prange(chunks.shape[0] - 1):
        _joint_range(tree, k, dx, chunks[c], chunks[c + 1], eps, epsx, epsy, dups, P, w, trial)


@njit(cache=True)
def chunk_bounds(n, parts):
    """``parts`` + 1 boundaries splitting 0..n into near-equal chunks."""
    b = np.empty(parts + 1, np.int64)
    for c in range(parts + 1):
        b[c] = (n * c) // parts
    return b


_NO_TRIALS = np.empty(0, np.int64)


def _trial_ids(trial):
    return _NO_TRIALS if trial is None else np.ascontiguousarray(trial, dtype=np.int64)


def joint_knn(Z, k, dx, threads, w=0, trial=None):
    """Per point (original order) of Z = [X | Y]: the max-norm distance ``eps``
    to the k-th neighbour, the largest x- and y-distances ``epsx``, ``epsy``
    among the k neighbours (KSG algorithm 2) and, where eps == 0, the number of
    exact duplicates ``dups`` of the point (else 0). Rows in a point's Theiler
    window (``w``; ``trial``: one id per row or None, see :func:`_excluded`)
    are neither neighbours nor duplicates. Grid search up to GRID_MAX_DIM
    columns, else the k-d tree: the same neighbours either way."""
    trial = _trial_ids(trial)
    if threads <= 1:
        return joint_knn_serial(Z, k, dx, w, trial)
    n = Z.shape[0]
    eps, epsx, epsy, dups = np.empty(n), np.empty(n), np.empty(n), np.empty(n, np.int64)
    chunks = chunk_bounds(n, 8 * threads)
    grid = grid_suits(Z)
    if grid is not None:
        _grid_joint_par(grid, k, dx, Z.shape[1] - dx, chunks, eps, epsx, epsy, dups, w, trial)
    else:
        _joint_par(build_tree(Z), k, dx, chunks, eps, epsx, epsy, dups, Z, w, trial)
    return eps, epsx, epsy, dups


@njit(cache=True)
def joint_knn_serial(Z, k, dx, w, trial):
    """:func:`joint_knn` on one thread, callable from jitted code."""
    n = Z.shape[0]
    eps, epsx, epsy, dups = np.empty(n), np.empty(n), np.empty(n), np.empty(n, np.int64)
    if Z.shape[1] <= GRID_MAX_DIM:
        grid = build_grid(Z)
        if grid[7] <= GRID_MAX_OCCUPANCY:
            _grid_joint_range(grid, k, dx, Z.shape[1] - dx, 0, n, eps, epsx, epsy, dups, w, trial)
            return eps, epsx, epsy, dups
    _joint_range(build_tree(Z), k, dx, 0, n, eps, epsx, epsy, dups, Z, w, trial)
    return eps, epsx, epsy, dups


# -- the plane: KSG algorithm 1 on one x and one y column ------------------------
#: the mean occupancy of a random point's cell that the plane grid is sized for
PLANE_OCCUPANCY = 3.0
#: at most this many cells per point (empty ones included)
PLANE_CELLS = 8


@njit(cache=True)
def build_plane(Z, occupancy=PLANE_OCCUPANCY, cells_per_point=PLANE_CELLS):
    """Uniform grid of the rows of a two-column Z for :func:`_plane_range`.

    The cells are sized by :func:`_grid_shape` (a random point's cell holds
    about ``occupancy`` points). Returns ``(px, py, pc, gid, start, g, R, L,
    occ)``: the coordinates in cell order (cells x-major, so the cells
    (a, b..b') of one column a are consecutive) as two contiguous arrays, each
    point's cell coordinates ``pc`` (n, 2), its original row, the cells'
    ranges [start[c], start[c + 1]), the cells per axis, per axis and cell
    index c the smallest coordinate of a point in cells >= c (``R[axis, c]``)
    and the largest in cells < c (``L[axis, c]``), and the mean occupancy a
    point sees (sum of squared cell counts over n). The cell index
    min(floor((v - lo) * inv), g - 1) is monotone in v, so these bounds are
    exact (see :func:`build_grid`).
    """
    n = Z.shape[0]
    G3, lo, inv = _grid_shape(Z, occupancy, cells_per_point * n + 64)
    g = np.empty(2, np.int64)
    g[0] = G3[1]
    g[1] = G3[2]
    gy = g[1]
    cell = np.empty((n, 2), np.int64)
    flat = np.empty(n, np.int64)
    for i in range(n):
        for a in range(2):
            c = int((Z[i, a] - lo[a]) * inv[a])
            if c > g[a] - 1:
                c = g[a] - 1
            cell[i, a] = c
        flat[i] = cell[i, 0] * gy + cell[i, 1]
    start, gid, occ = _cell_sort(flat, g[0] * gy)
    px = np.empty(n)
    py = np.empty(n)
    pc = np.empty((n, 2), np.int64)
    for p in range(n):
        i = gid[p]
        px[p] = Z[i, 0]
        py[p] = Z[i, 1]
        pc[p, 0] = cell[i, 0]
        pc[p, 1] = cell[i, 1]
    gm = max(g[0], g[1])
    R = np.full((2, gm + 1), np.inf)
    L = np.full((2, gm + 1), -np.inf)
    for a in range(2):
        _cell_bounds(Z[:, a], cell[:, a], g[a], R[a], L[a])
    return px, py, pc, gid, start, g, R, L, occ / n


@njit(cache=True, inline="always")
def _plane_scan(px, py, lo, hi, q, x0, y0, hd, km):
    """Offer the grid points lo..hi-1 (q itself left out) to hd, the k smallest
    distances so far in increasing order: hd[j] <- min(hd[j], max(hd[j-1], d))
    from the top, without branches on the data. Only values are kept (a
    distance equal to one in hd changes none of them)."""
    for p in range(lo, hi):
        d = max(abs(px[p] - x0), abs(py[p] - y0))
        d = d if p != q else np.inf
        for j in range(km, 0, -1):
            hd[j] = min(hd[j], max(hd[j - 1], d))
        hd[0] = min(hd[0], d)


@njit(cache=True, inline="always")
def _plane_scan4(px, py, lo, hi, q, x0, y0, h):
    """:func:`_plane_scan` for the 4 smallest distances, kept in a tuple
    (registers) instead of an array."""
    h0, h1, h2, h3 = h
    for p in range(lo, hi):
        d = max(abs(px[p] - x0), abs(py[p] - y0))
        d = d if p != q else np.inf
        h3 = min(h3, max(h2, d))
        h2 = min(h2, max(h1, d))
        h1 = min(h1, max(h0, d))
        h0 = min(h0, d)
    return h0, h1, h2, h3


@njit(cache=True, inline="always")
def _plane_gap(R, L, axis, c, cq, v):
    """A lower bound on |u - v| along an axis for points u in cells of index c
    (v's own cell cq): the nearest coordinate of an actual point there."""
    if c > cq:
        return R[axis, c] - v
    if c < cq:
        return v - L[axis, c + 1]
    return 0.0


@njit(cache=True, inline="always")
def _plane_bound(R, L, gx, gy, a0, b0, x0, y0, r):
    """A lower bound on the distance from (x0, y0) in cell (a0, b0) to any
    point in a cell beyond ring r of that cell (inf if there is none)."""
    bound = np.inf
    if a0 + r + 1 < gx:
        bound = min(bound, R[0, a0 + r + 1] - x0)
    if a0 - r - 1 >= 0:
        bound = min(bound, x0 - L[0, a0 - r])
    if b0 + r + 1 < gy:
        bound = min(bound, R[1, b0 + r + 1] - y0)
    if b0 - r - 1 >= 0:
        bound = min(bound, y0 - L[1, b0 - r])
    return bound


@njit(cache=True)
def _plane_rect(px, py, cstart, gx, gy, R, L, q, a0, b0, x0, y0, hd, km):
    """After the 3 x 3 block, with a finite k-th distance d = hd[km]: scan the
    rest of the smallest rectangle of cells outside which every point is at
    least d away (gaps from R, L, which grow away from q's cell). Every point
    nearer than d is then seen, so hd[km] is the k-th smallest distance."""
    d = hd[km]
    alo = max(a0 - 1, 0)
    while alo > 0 and x0 - L[0, alo] < d:
        alo -= 1
    ahi = min(a0 + 1, gx - 1)
    while ahi < gx - 1 and R[0, ahi + 1] - x0 < d:
        ahi += 1
    blo = max(b0 - 1, 0)
    while blo > 0 and y0 - L[1, blo] < d:
        blo -= 1
    bhi = min(b0 + 1, gy - 1)
    while bhi < gy - 1 and R[1, bhi + 1] - y0 < d:
        bhi += 1
    for a in range(alo, ahi + 1):
        base = a * gy
        if a0 - 1 <= a <= a0 + 1:
            if blo < b0 - 1:
                _plane_scan(px, py, cstart[base + blo], cstart[base + b0 - 1], q, x0, y0, hd, km)
            if bhi > b0 + 1:
                _plane_scan(
                    px, py, cstart[base + b0 + 2], cstart[base + bhi + 1], q, x0, y0, hd, km
                )
        elif _plane_gap(R, L, 0, a, a0, x0) < hd[km]:
            _plane_scan(px, py, cstart[base + blo], cstart[base + bhi + 1], q, x0, y0, hd, km)


@njit(cache=True)
def _plane_rings(px, py, cstart, gx, gy, R, L, q, a0, b0, x0, y0, hd, km):
    """After the 3 x 3 block: rings r = 2, 3, ... of cells outward, skipping
    cells whose gap is at least the k-th distance, until the k-th distance is
    at most the bound on every point beyond the ring."""
    r = 1
    while hd[km] > _plane_bound(R, L, gx, gy, a0, b0, x0, y0, r):
        r += 1
        for a in range(max(a0 - r, 0), min(a0 + r, gx - 1) + 1):
            if _plane_gap(R, L, 0, a, a0, x0) >= hd[km]:
                continue
            base = a * gy
            if a == a0 - r or a == a0 + r:
                blo = max(b0 - r, 0)
                bhi = min(b0 + r, gy - 1)
                while blo < b0 and _plane_gap(R, L, 1, blo, b0, y0) >= hd[km]:
                    blo += 1
                while bhi > b0 and _plane_gap(R, L, 1, bhi, b0, y0) >= hd[km]:
                    bhi -= 1
                _plane_scan(px, py, cstart[base + blo], cstart[base + bhi + 1], q, x0, y0, hd, km)
            else:
                b = b0 - r
                if b >= 0 and _plane_gap(R, L, 1, b, b0, y0) < hd[km]:
                    _plane_scan(px, py, cstart[base + b], cstart[base + b + 1], q, x0, y0, hd, km)
                b = b0 + r
                if b < gy and _plane_gap(R, L, 1, b, b0, y0) < hd[km]:
                    _plane_scan(px, py, cstart[base + b], cstart[base + b + 1], q, x0, y0, hd, km)


@njit(cache=True)
def _plane_range(plane, k, start, stop, eps, dups):
    """eps (the max-norm distance to the k-th neighbour) and, where it is 0,
    the number of exact copies, for grid points start..stop-1 of the plane.

    The 3 x 3 cells around q's cell are scanned first (three runs of
    consecutive cells), then rings r = 2, 3, ... of cells outward, skipping
    cells whose gap is at least the k-th distance. After ring r every unseen
    point lies in a cell beyond it along an axis, so it is at least as far
    from q as the nearest coordinate there (R, L: exact bounds); the search
    stops once the k-th distance is at most that bound. Only the k-th
    distance is wanted (KSG algorithm 1), so ties need no order: the value is
    the k-th smallest of the distances to all other points, as brute force
    finds it.
    """
    px, py, pc, gid, cstart, g, R, L, occ = plane
    gx = g[0]
    gy = g[1]
    km = k - 1
    hd = np.empty(k)
    for q in range(start, stop):
        x0 = px[q]
        y0 = py[q]
        a0 = pc[q, 0]
        b0 = pc[q, 1]
        # the 3 x 3 block, nearest cells first: q's cell and its column, then
        # the two columns beside it (each three consecutive cells)
        f = a0 * gy + b0
        blo = f - b0 + max(b0 - 1, 0)
        bhi = f - b0 + min(b0 + 1, gy - 1) + 1
        if k <= 4:
            # the 4 smallest in registers; the k-th of them is the k-th
            h = (np.inf, np.inf, np.inf, np.inf)
            h = _plane_scan4(px, py, cstart[blo], cstart[bhi], q, x0, y0, h)
            if a0 > 0:
                h = _plane_scan4(px, py, cstart[blo - gy], cstart[bhi - gy], q, x0, y0, h)
            if a0 < gx - 1:
                h = _plane_scan4(px, py, cstart[blo + gy], cstart[bhi + gy], q, x0, y0, h)
            hd[0] = h[0]
            if k > 1:
                hd[1] = h[1]
            if k > 2:
                hd[2] = h[2]
            if k > 3:
                hd[3] = h[3]
        else:
            for m in range(k):
                hd[m] = np.inf
            _plane_scan(px, py, cstart[blo], cstart[bhi], q, x0, y0, hd, km)
            if a0 > 0:
                _plane_scan(px, py, cstart[blo - gy], cstart[bhi - gy], q, x0, y0, hd, km)
            if a0 < gx - 1:
                _plane_scan(px, py, cstart[blo + gy], cstart[bhi + gy], q, x0, y0, hd, km)
        worst = hd[km]
        if worst > _plane_bound(R, L, gx, gy, a0, b0, x0, y0, 1):
            if worst < np.inf:
                _plane_rect(px, py, cstart, gx, gy, R, L, q, a0, b0, x0, y0, hd, km)
            else:
                _plane_rings(px, py, cstart, gx, gy, R, L, q, a0, b0, x0, y0, hd, km)
        e = hd[km]
        i = gid[q]
        eps[i] = e
        m = 0
        if e == 0.0:
            # copies share q's cell (the cell is a function of the coordinates)
            f = a0 * gy + b0
            for p in range(cstart[f], cstart[f + 1]):
                if p != q and px[p] == x0 and py[p] == y0:
                    m += 1
        dups[i] = m


@njit(cache=True, parallel=True)
def _plane_par(plane, k, chunks, eps, dups):
    for c in prange(chunks.shape[0] - 1):
        _plane_range(plane, k, chunks[c], chunks[c + 1], eps, dups)


def joint_eps(Z, k, dx, threads, w=0, trial=None):
    """``(eps, dups)`` of :func:`joint_knn`: all that KSG algorithm 1 and
    Frenzel-Pompe need. One x and one y column without a Theiler window go on
    the plane grid (:func:`_plane_range`) unless the data are too clustered
    for it (mean occupancy above GRID_MAX_OCCUPANCY); everything else goes to
    joint_knn. Both give the same values: the k-th smallest distance does
    not depend on how ties are ordered."""
    n = Z.shape[0]
    if Z.shape[1] == 2 and dx == 1 and w == 0 and n > 0:
        plane = build_plane(Z)
        if plane[8] <= GRID_MAX_OCCUPANCY:
            eps = np.empty(n)
            dups = np.empty(n, np.int64)
            if threads <= 1:
                _plane_range(plane, k, 0, n, eps, dups)
            else:
                _plane_par(plane, k, chunk_bounds(n, 8 * threads), eps, dups)
            return eps, dups
    eps, _, _, dups = joint_knn(Z, k, dx, threads, w, trial)
    return eps, dups


# -- marginal counts -------------------------------------------------------------
@njit(cache=True, inline="always")
def _within(dist, r, strict):
    return dist < r or (not strict and dist == r)


@njit(cache=True)
def value_index(xs):
    """A bucket table of sorted values xs: n equal-width buckets on
    [xs[0], xs[-1]], ``tab[b]`` the first position whose bucket is >= b.
    Returns ``(tab, lo, inv)``. It only guesses where a value falls; the
    bounds below are then found by the exact predicate, so the table changes
    no count, only the search time (O(1) steps per bound instead of
    O(log n_x))."""
    n = xs.shape[0]
    B = max(1, n)
    lo = xs[0]
    span = xs[n - 1] - lo
    inv = 0.0
    if span > 0.0 and np.isfinite(B / span):
        inv = B / span
    tab = np.empty(B + 1, np.int64)
    b = 0
    for p in range(n):
        c = _bucket(xs[p], lo, inv, B)
        while b <= c:
            tab[b] = p
            b += 1
    while b <= B:
        tab[b] = n
        b += 1
    return tab, lo, inv


@njit(cache=True, inline="always")
def _bucket(u, lo, inv, B):
    t = (u - lo) * inv
    if not t > 0.0:  # also catches NaN from inf * 0
        return 0
    if t >= B:
        return B - 1
    return int(t)


@njit(cache=True, inline="always")
def _left_end(xs, p, v, r, st, g):
    """Smallest j <= p with xs[p] - xs[j] within r, searched from the guess g:
    the predicate holds exactly on [that j, p] (sorted xs, monotone
    subtraction), so galloping from any start finds the end."""
    if g > p:
        g = p
    if g < 0:
        g = 0
    if _within(v - xs[g], r, st):
        ok = g
        step = 1
        bad = -1
        while True:
            j = ok - step
            if j < 0:
                break
            if _within(v - xs[j], r, st):
                ok = j
                step *= 2
            else:
                bad = j
                break
    else:
        bad = g
        step = 1
        ok = p
        while True:
            j = bad + step
            if j >= p:
                break
            if _within(v - xs[j], r, st):
                ok = j
                break
            bad = j
            step *= 2
    while ok - bad > 1:
        mid = (ok + bad) >> 1
        if _within(v - xs[mid], r, st):
            ok = mid
        else:
            bad = mid
    return ok


@njit(cache=True, inline="always")
def _right_end(xs, p, v, r, st, g):
    """Largest j >= p with xs[j] - xs[p] within r, from the guess g."""
    n = xs.shape[0]
    if g < p:
        g = p
    if g > n - 1:
        g = n - 1
    if _within(xs[g] - v, r, st):
        ok = g
        step = 1
        bad = n
        while True:
            j = ok + step
            if j >= n:
                break
            if _within(xs[j] - v, r, st):
                ok = j
                step *= 2
            else:
                bad = j
                break
    else:
        bad = g
        step = 1
        ok = p
        while True:
            j = bad - step
            if j <= p:
                break
            if _within(xs[j] - v, r, st):
                ok = j
                break
            bad = j
            step *= 2
    while bad - ok > 1:
        mid = (ok + bad) >> 1
        if _within(xs[mid] - v, r, st):
            ok = mid
        else:
            bad = mid
    return ok


@njit(cache=True, inline="always")
def _guided_bounds(xs, p, r, st, tab, lo, inv):
    """[lo, hi): the sorted positions j with |xs[j] - xs[p]| within r (< r if st,
    else <= r), p included, searched from the bucket table's guesses."""
    v = xs[p]
    B = tab.shape[0] - 1
    g = tab[_bucket(v - r, lo, inv, B)]
    h = tab[_bucket(v + r, lo, inv, B) + 1] - 1
    return _left_end(xs, p, v, r, st, g), _right_end(xs, p, v, r, st, h) + 1


@njit(cache=True)
def _sorted_range(xs, order, radius, strict, start, stop, out, tab, lo, inv):
    """Counts for sorted positions start..stop-1 (see marginal_counts)."""
    for p in range(start, stop):
        i = order[p]
        r = radius[i]
        a, b = _guided_bounds(xs, p, r, strict and r > 0.0, tab, lo, inv)
        out[i] = b - a - 1


@njit(cache=True)
def _bounds2_range(xs, rx, ys, ry, radius, strict, start, stop, b, ix, iy):
    """Rank bounds in both sorted columns for points start..stop-1."""
    for i in range(start, stop):
        r = radius[i]
        st = strict and r > 0.0
        b[i, 0], b[i, 1] = _guided_bounds(xs, rx[i], r, st, ix[0], ix[1], ix[2])
        b[i, 2], b[i, 3] = _guided_bounds(ys, ry[i], r, st, iy[0], iy[1], iy[2])


@njit(cache=True, parallel=True)
def _bounds2_par(xs, rx, ys, ry, radius, strict, chunks, b, ix, iy):
    for c in prange(chunks.shape[0] - 1):
        _bounds2_range(xs, rx, ys, ry, radius, strict, chunks[c], chunks[c + 1], b, ix, iy)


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
def _sorted_par(xs, order, radius, strict, chunks, out, tab, lo, inv):
    for c in prange(chunks.shape[0] - 1):
        _sorted_range(xs, order, radius, strict, chunks[c], chunks[c + 1], out, tab, lo, inv)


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


_SIGN = np.uint64(1) << np.uint64(63)
_ALL = ~np.uint64(0)
_RADIX_BITS = 11
_RADIX_MASK = np.uint64((1 << _RADIX_BITS) - 1)


@njit(cache=True)
def _argsort_float(v):
    """A sorting permutation of v (finite or infinite values, no NaN): LSD
    radix sort, 11 bits a pass, on the IEEE bit patterns mapped so that
    unsigned order is numeric order (-0.0 just before +0.0); passes in which
    every key has the same digit are skipped."""
    n = v.shape[0]
    bits = np.ascontiguousarray(v).view(np.uint64)
    key = np.empty(n, np.uint64)
    for i in range(n):
        b = bits[i]
        key[i] = (b ^ _ALL) if (b & _SIGN) else (b | _SIGN)
    idx = np.arange(n)
    key2 = np.empty(n, np.uint64)
    idx2 = np.empty(n, np.int64)
    nb = 1 << _RADIX_BITS
    cnt = np.empty(nb, np.int64)
    for shift in range(0, 64, _RADIX_BITS):
        sh = np.uint64(shift)
        cnt[:] = 0
        for i in range(n):
            cnt[np.int64((key[i] >> sh) & _RADIX_MASK)] += 1
        if cnt.max() == n:
            continue
        t = 0
        for d in range(nb):
            c = cnt[d]
            cnt[d] = t
            t += c
        for i in range(n):
            d = np.int64((key[i] >> sh) & _RADIX_MASK)
            pos = cnt[d]
            cnt[d] = pos + 1
            key2[pos] = key[i]
            idx2[pos] = idx[i]
        key, key2 = key2, key
        idx, idx2 = idx2, idx
    return idx


@njit(cache=True)
def _sorted_column(X, c):
    """(order, values): a sorting permutation of column c of X (any order of
    equal values: the counts below do not depend on it) and the sorted column."""
    col = np.empty(X.shape[0])
    for p in range(X.shape[0]):
        col[p] = X[p, c]
    order = _argsort_float(col)
    xs = np.empty(X.shape[0])
    for p in range(X.shape[0]):
        xs[p] = col[order[p]]
    return order, xs


@njit(cache=True)
def _bucket_sorted(X, c):
    """``(order, xs, (tab, lo, inv))``: :func:`_sorted_column` of column c of X
    and :func:`value_index` of the sorted values, in one bucket sort: the
    values are counted into value_index's n buckets (whose prefix sums are
    its table), scattered bucket by bucket, and each bucket is then sorted
    (insertion sort; np.argsort for a crowded one, so clustered data stay
    O(n log n)). O(n) for smooth data; the same sorted values and the same
    table as the radix sort and value_index."""
    n = X.shape[0]
    col = np.empty(n)
    lo = np.inf
    hi = -np.inf
    for p in range(n):
        v = X[p, c]
        col[p] = v
        if v < lo:
            lo = v
        if v > hi:
            hi = v
    B = max(1, n)
    span = hi - lo
    inv = 0.0
    if span > 0.0 and np.isfinite(B / span):
        inv = B / span
    bk = np.empty(n, np.int64)
    for p in range(n):
        bk[p] = _bucket(col[p], lo, inv, B)
    tab, order, _ = _cell_sort(bk, B)
    xs = np.empty(n)
    for p in range(n):
        xs[p] = col[order[p]]
    for u in range(B):
        a = tab[u]
        e = tab[u + 1]
        if e - a <= 1:
            continue
        if e - a > 32:
            srt = np.argsort(xs[a:e])
            seg = xs[a:e].copy()
            oseg = order[a:e].copy()
            for m in range(e - a):
                xs[a + m] = seg[srt[m]]
                order[a + m] = oseg[srt[m]]
            continue
        for m in range(a + 1, e):
            v = xs[m]
            o = order[m]
            j = m
            while j > a and xs[j - 1] > v:
                xs[j] = xs[j - 1]
                order[j] = order[j - 1]
                j -= 1
            xs[j] = v
            order[j] = o
    return order, xs, (tab, lo if n > 0 else 0.0, inv)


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
def marginal_counts_serial(X, radius, strict, w, trial):
    """:func:`marginal_counts` on one thread, callable from jitted code."""
    n = X.shape[0]
    out = np.empty(n, np.int64)
    if X.shape[1] == 1:
        order, xs, (tab, lo, inv) = _bucket_sorted(X, 0)
        _sorted_range(xs, order, radius, strict, 0, n, out, tab, lo, inv)
    elif X.shape[1] == 2:
        ox, xs, rx, ys, ry = _ranks2(X)
        b = np.empty((n, 4), np.int64)
        _bounds2_range(xs, rx, ys, ry, radius, strict, 0, n, b, value_index(xs), value_index(ys))
        _rank_box_counts(ox, ry, b, out)
    else:
        _tree_count_range(build_tree(X), radius, strict, 0, n, out)
    if w > 0:
        window_correct(X, radius, strict, w, trial, out)
    return out


def marginal_counts(X, radius, strict, threads, w=0, trial=None):
    """For each row i of X: #{j != i : ||x_j - x_i||_max < radius[i]} if strict,
    else ``<=``; a zero radius always counts with ``<=`` (exact duplicates).
    Rows j in i's Theiler window (``w``, ``trial``: see :func:`_excluded`) are
    not counted. The counts are exact, so they do not depend on ``threads``."""
    trial = _trial_ids(trial)
    if threads <= 1:
        return marginal_counts_serial(X, radius, strict, w, trial)
    n = X.shape[0]
    out = np.empty(n, np.int64)
    chunks = chunk_bounds(n, 8 * threads)
    if X.shape[1] == 1:
        order, xs, (tab, lo, inv) = _bucket_sorted(X, 0)
        _sorted_par(xs, order, radius, strict, chunks, out, tab, lo, inv)
    elif X.shape[1] == 2:
        ox, xs, rx, ys, ry = _ranks2(X)
        b = np.empty((n, 4), np.int64)
        _bounds2_par(xs, rx, ys, ry, radius, strict, chunks, b, value_index(xs), value_index(ys))
        _rank_box_counts(ox, ry, b, out)
    else:
        _tree_count_par(build_tree(X), radius, strict, chunks, out)
    if w > 0:
        window_correct(X, radius, strict, w, trial, out)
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
def _kl_range(tree, k, start, stop, logr, kk, P, w, trial):
    TP, oid, node_lo, node_hi, bmin, bmax, n_internal, L = tree
    hd, hp, sn, sd = _scratch(k, L)
    leaf = _leaf_of(node_lo, n_internal, start)
    for q in range(start, stop):
        while q >= node_hi[leaf]:
            leaf += 1
        _knn_one(
            TP, q, leaf, k, oid, node_lo, node_hi, bmin, bmax, n_internal, hd, hp, sn, sd, w, trial
        )
        i = oid[q]
        e = hd[k - 1]
        kq = k
        if e == 0.0:
            # k or more exact duplicates: raise the order to the first distinct
            # neighbour, k_i = m + 1 for m duplicates (-1 flags "none exists");
            # the (m + 1)-th neighbour is the nearest one that is not a copy
            e = _nearest_distinct(
                TP, TP[q], node_lo, node_hi, bmin, bmax, n_internal, sn, sd, oid, i, w, trial
            )
            if e == np.inf:
                logr[i] = 0.0
                kk[i] = -1
                continue
            kq = _duplicates(tree, q, sn, P, w, trial) + 1
        logr[i] = np.log(2.0 * e)
        kk[i] = kq


@njit(cache=True, parallel=True)
def _kl_par(tree, k, chunks, logr, kk, P, w, trial):
    for c in prange(chunks.shape[0] - 1):
        _kl_range(tree, k, chunks[c], chunks[c + 1], logr, kk, P, w, trial)


@njit(cache=True)
def _grid_kl_range(grid, k, start, stop, logr, kk, w, trial):
    """:func:`_kl_range` on the grid for points without k exact copies; a point
    with them gets kk = 0 (the caller then redoes all points on the tree)."""
    GP, gid, gcs, cstart, G, Rmin, Lmax, occ = grid
    hd = np.empty(k)
    hp = np.empty(k, np.int64)
    cg = np.empty(27)
    cf = np.empty(27, np.int64)
    for q in range(start, stop):
        _grid_knn_one(grid, q, k, hd, hp, w, trial, cg, cf)
        i = gid[q]
        e = hd[k - 1]
        if e == 0.0:
            logr[i] = 0.0
            kk[i] = 0
        else:
            logr[i] = np.log(2.0 * e)
            kk[i] = k


@njit(cache=True, parallel=True)
def _grid_kl_par(grid, k, chunks, logr, kk, w, trial):
    for c in prange(chunks.shape[0] - 1):
        _grid_kl_range(grid, k, chunks[c], chunks[c + 1], logr, kk, w, trial)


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


def kl_terms(X, k, threads, w=0, trial=None):
    """Per point: log(2 r_i), r_i the max-norm distance to the k_i-th neighbour,
    and k_i (k, or raised past exact duplicates; -1 if the point has no distinct
    neighbour at all), neighbours outside the point's Theiler window (``w``,
    ``trial``: see :func:`_excluded`). Grid search where it suits (no point
    with k exact copies), else the k-d tree: the same values either way."""
    trial = _trial_ids(trial)
    n = X.shape[0]
    logr = np.empty(n)
    kk = np.empty(n, np.int64)
    chunks = chunk_bounds(n, 8 * max(threads, 1))
    grid = grid_suits(X)
    if grid is not None:
        if threads <= 1:
            _grid_kl_range(grid, k, 0, n, logr, kk, w, trial)
        else:
            _grid_kl_par(grid, k, chunks, logr, kk, w, trial)
        if kk.min() > 0:
            return logr, kk
    tree = build_tree(X)
    if threads <= 1:
        _kl_range(tree, k, 0, n, logr, kk, X, w, trial)
    else:
        _kl_par(tree, k, chunks, logr, kk, X, w, trial)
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
def surrogate_value(A, B, C, perm, k, algorithm, w, trial):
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
    eps, epsx, epsy, dups = joint_knn_serial(W, k, da, w, trial)
    D = da + db + dc
    if dc == 0:
        Bp = _columns(W, da, D, D, D)
        if algorithm == 1:
            nx = marginal_counts_serial(A, eps, True, w, trial)
            ny = marginal_counts_serial(Bp, eps, True, w, trial)
        else:
            nx = marginal_counts_serial(A, epsx, False, w, trial)
            ny = marginal_counts_serial(Bp, epsy, False, w, trial)
        return ksg_sum(algorithm, k, eps, dups, nx, ny)
    nxz = marginal_counts_serial(_columns(W, 0, da, da + db, D), eps, True, w, trial)
    nyz = marginal_counts_serial(_columns(W, da, D, D, D), eps, True, w, trial)
    nz = marginal_counts_serial(C, eps, True, w, trial)
    return cmi_sum(k, eps, dups, nxz, nyz, nz)


@njit(cache=True)
def _null_serial(A, B, C, perms, k, algorithm, out, w, trial):
    for r in range(perms.shape[0]):
        out[r] = surrogate_value(A, B, C, perms[r], k, algorithm, w, trial)


@njit(cache=True, parallel=True)
def _null_par(A, B, C, perms, k, algorithm, out, w, trial):
    for r in prange(perms.shape[0]):
        out[r] = surrogate_value(A, B, C, perms[r], k, algorithm, w, trial)


def null_distribution(A, B, C, perms, k, algorithm, threads, w=0, trial=None):
    """surrogate_value for every row of ``perms``, one surrogate per thread at a
    time (each computed serially, so the values do not depend on ``threads``).
    The Theiler window (``w``, ``trial``) is on the rows, which keep their time
    steps: only B is reordered."""
    out = np.empty(perms.shape[0])
    if C is None:
        C = np.empty((A.shape[0], 0))
    trial = _trial_ids(trial)
    (_null_serial if threads <= 1 else _null_par)(A, B, C, perms, k, algorithm, out, w, trial)
    return out
