"""Bounding-volume hierarchy over triangles, built with the binned surface-area heuristic.

The tree is what the GLSL light tracer walks: flat node arrays (node 0 is the root, children
of a level are numbered after their parents), leaves of 1..8 triangles, and float32 boxes
rounded outward so that they contain the float64 triangles exactly.

The split of a node minimises the surface-area heuristic (SAH) cost
``C_t + (A_L N_L + A_R N_R) C_i / A`` (Goldsmith & Salmon 1987, "Automatic creation of object
hierarchies for ray tracing"; MacDonald & Booth 1990, "Heuristics for ray tracing using space
subdivision"), evaluated only at the borders of equal-width centroid bins (Wald 2007, "On fast
construction of SAH-based bounding volume hierarchies"). The build runs level by level over
all nodes of a level at once: the triangles are kept sorted by centroid along each axis, each
node a segment of those three lists, so a node's bins are runs of its segment, their boxes one
``ufunc.reduceat``, and the sweep over bins a cumulative min/max; a stable partition keeps the
lists sorted. Geometry is in metres, as the scene is.
"""

from dataclasses import dataclass
from time import perf_counter

import numpy as np

from .errors import InputError

LEAF_CAP = 8          # the shader packs leaf counts 1..8
N_BINS = 16           # Wald (2007) finds 16-32 bins as good as a full sweep
MEDIAN_AFTER_LEVEL = 48   # deeper nodes split at the object median: bounds the traversal stack
_F32 = np.float32


def _half_area(lo, hi):
    """Half the surface area of boxes whose xyz run along the first axis."""
    d = hi - lo
    return d[0] * d[1] + d[1] * d[2] + d[2] * d[0]


def _sweep(ufunc, bins, step):
    """Running ``ufunc`` over the last axis (the bins), forward or backward. A loop over the
    few bins, each step a vector over all nodes, beats ``ufunc.accumulate`` on small rows."""
    out = bins.copy()
    order = range(1, out.shape[-1]) if step > 0 else range(out.shape[-1] - 2, -1, -1)
    for i in order:
        ufunc(out[..., i - step], out[..., i], out=out[..., i])
    return out


def _halve(lt, node_of, median, axis, n_left, cent):
    """Send the first ``n_left`` triangles of each ``median`` node, ordered along its ``axis``
    (ties by position), to the left: the fallback when binning cannot separate a node."""
    idx = np.flatnonzero(median[node_of])
    nodes = node_of[idx]
    idx = idx[np.lexsort((cent[axis[nodes], idx], nodes))]
    nodes = node_of[idx]
    rank = np.arange(idx.size) - np.searchsorted(nodes, nodes)
    lt[idx] = rank < n_left[nodes]


def _morton_order(cent):
    """Permutation sorting points (3, n) along a 30-bit Morton (Z-order) curve."""
    ext = np.maximum(cent.max(axis=1, keepdims=True), 1e-30)
    q = (cent * (1023.0 / ext)).astype(np.uint32)
    code = np.zeros(cent.shape[1], np.uint32)
    for bit in range(10):
        for a in range(3):
            code |= ((q[a] >> bit) & 1) << (3 * bit + a)
    return np.argsort(code).astype(np.int32)


def _round_down(x):
    f = x.astype(_F32)
    return np.where(f > x, np.nextafter(f, _F32(-np.inf)), f)


def _round_up(x):
    f = x.astype(_F32)
    return np.where(f < x, np.nextafter(f, _F32(np.inf)), f)


@dataclass
class BVH:
    """Flat binary BVH: per node a float32 box; inner nodes name two children, leaves a run
    ``order[first:first + count]`` of triangle indices (count 1..8, 0 for inner nodes)."""

    node_min: np.ndarray   # (m, 3) float32, m
    node_max: np.ndarray   # (m, 3) float32, m
    left: np.ndarray       # (m,) int32, -1 for leaves
    right: np.ndarray      # (m,) int32, -1 for leaves
    first: np.ndarray      # (m,) int32
    count: np.ndarray      # (m,) int32
    order: np.ndarray      # (n,) int32 permutation of triangle indices
    build_seconds: float = 0.0

    def sah_cost(self):
        """SAH cost with traversal and intersection cost 1, areas relative to the root's
        (Goldsmith & Salmon 1987): the expected number of node visits plus triangle tests of
        a random ray that hits the root box. A root box of zero area counts every box as 1."""
        area = _half_area(self.node_min.T.astype(np.float64), self.node_max.T.astype(np.float64))
        rel = area / area[0] if area[0] > 0 else np.ones_like(area)
        inner = self.left >= 0
        return float(rel[inner].sum() + (rel * self.count)[~inner].sum())

    def depth(self):
        """Edges on the longest root-to-leaf path (0 when the root is a leaf)."""
        depth, frontier = 0, np.zeros(1, np.int64)
        while True:
            inner = frontier[self.left[frontier] >= 0]
            if inner.size == 0:
                return depth
            frontier = np.concatenate([self.left[inner], self.right[inner]])
            depth += 1


def build_bvh(triangles, max_leaf_size=4, n_bins=N_BINS):
    """Build a BVH over ``triangles``, an (n, 3, 3) array of vertex positions in metres.

    Nodes of more than ``max_leaf_size`` triangles are split at the cheapest of the ``n_bins``-1
    bin borders on the three axes (binned SAH, Wald 2007), unless they hold at most 8 and the
    SAH rates a leaf no dearer. Where the bins cannot separate a node (all centroids equal, or
    lost to float32 rounding) and below ``MEDIAN_AFTER_LEVEL`` levels, it is halved by position
    along its widest centroid axis, so any input terminates with depth O(log n) past that level.
    """
    t_start = perf_counter()
    tri = np.asarray(triangles, dtype=np.float64)
    if tri.ndim != 3 or tri.shape[1:] != (3, 3) or tri.shape[0] < 1:
        raise InputError(f"build_bvh: triangles must have shape (n, 3, 3) with n >= 1, got {tri.shape}")
    if not np.isfinite(tri).all():
        raise InputError("build_bvh: triangles hold NaN or infinite coordinates")
    if not 1 <= int(max_leaf_size) <= LEAF_CAP:
        raise InputError(f"build_bvh: max_leaf_size must be 1..{LEAF_CAP}, got {max_leaf_size}")
    max_leaf, n_bins, n = int(max_leaf_size), int(n_bins), tri.shape[0]
    lo64, hi64 = tri.min(axis=1), tri.max(axis=1)
    # Decisions in float32 relative to the scene's corner; the output boxes come from float64.
    origin = lo64.min(axis=0)
    lo, hi = (lo64 - origin).T.astype(_F32), (hi64 - origin).T.astype(_F32)
    data = np.concatenate([lo, hi, 0.5 * (lo + hi)])   # rows lo xyz, hi xyz, centroid xyz
    # Triangles stay in place, each knowing its node; Morton order keeps a node's triangles
    # close in memory, which the scattered per-bin reductions need to run at memory speed.
    tri_of = _morton_order(data[6:9])
    data = np.take(data, tri_of, axis=1)
    node_of = np.zeros(n, np.int32)       # index into the level's active nodes
    leaf_of = np.zeros(n, np.int32)       # node id of the leaf each triangle ends in

    left = np.full(2 * n, -1, np.int32)
    right = np.full(2 * n, -1, np.int32)
    first = np.zeros(2 * n, np.int32)
    count = np.zeros(2 * n, np.int32)
    inner_levels, next_id, level = [], 1, 0
    # Active nodes of a level (more than max_leaf triangles): id, start in order, count.
    act_id, act_first, act_cnt = np.zeros(1, np.int32), np.zeros(1, np.int32), np.array([n], np.int32)
    if n <= max_leaf:
        count[0], act_id = n, act_id[:0]
    while act_id.size:
        n_act, total = act_id.size, node_of.size
        t_lo, t_hi, t_c = data[0:3], data[3:6], data[6:9]
        cmin, cmax = np.full((3, n_act), np.inf, _F32), np.full((3, n_act), -np.inf, _F32)
        for a in range(3):
            np.minimum.at(cmin[a], node_of, t_c[a])
            np.maximum.at(cmax[a], node_of, t_c[a])
        cext = cmax - cmin
        bins = np.empty((3, total), np.int32)
        best_cost = np.full(n_act, np.inf, _F32)
        best_axis, best_bin, best_nl = (np.zeros(n_act, np.int32) for _ in range(3))
        cols = np.arange(n_act)
        for a in range(3):
            scale = np.where(cext[a] > 0, n_bins * _F32(1 - 1e-5) / np.maximum(cext[a], _F32(1e-30)), 0)
            b = ((t_c[a] - cmin[a][node_of]) * scale.astype(_F32)[node_of]).astype(np.int32)
            np.minimum(b, n_bins - 1, out=b)
            bins[a] = b
            # Node-major bins: a node's 16 counters share cache lines, so the scatter stays local.
            key = node_of.astype(np.intp) * n_bins + b
            cnt = np.bincount(key, minlength=n_bins * n_act).reshape(n_act, n_bins)
            blo = np.full((3, n_bins * n_act), np.inf, _F32)
            bhi = np.full((3, n_bins * n_act), -np.inf, _F32)
            for c in range(3):
                np.minimum.at(blo[c], key, t_lo[c])
                np.maximum.at(bhi[c], key, t_hi[c])
            blo, bhi = blo.reshape(3, n_act, n_bins), bhi.reshape(3, n_act, n_bins)
            pre_lo, pre_hi = _sweep(np.minimum, blo, 1), _sweep(np.maximum, bhi, 1)
            suf_lo, suf_hi = _sweep(np.minimum, blo, -1), _sweep(np.maximum, bhi, -1)
            # Split after bin j: left = bins 0..j, right = bins j+1..; both must hold triangles.
            nl = _sweep(np.add, cnt, 1)[:, :-1]
            with np.errstate(invalid="ignore"):
                cost = (_half_area(pre_lo[..., :-1], pre_hi[..., :-1]) * nl
                        + _half_area(suf_lo[..., 1:], suf_hi[..., 1:]) * (act_cnt[:, None] - nl))
            cost[(nl == 0) | (nl == act_cnt[:, None])] = np.inf
            j = np.argmin(cost, axis=1)
            node_cost = cost[cols, j]
            better = node_cost < best_cost
            best_cost[better], best_axis[better] = node_cost[better], a
            best_bin[better], best_nl[better] = j[better], nl[cols, j][better]
            if a == 0:
                node_area = _half_area(pre_lo[..., -1], pre_hi[..., -1])
        # Leaf when the SAH says so (C_t = C_i = 1); median split where bins could not separate.
        split_cost = 1.0 + best_cost / np.where(node_area > 0, node_area, 1)
        median = ~np.isfinite(best_cost) | (level >= MEDIAN_AFTER_LEVEL)
        is_leaf = (act_cnt <= LEAF_CAP) & (median | (act_cnt <= split_cost))
        median &= ~is_leaf
        best_nl[median], best_axis[median] = act_cnt[median] // 2, np.argmax(cext[:, median], axis=0)
        best_nl[is_leaf], best_bin[is_leaf] = act_cnt[is_leaf], n_bins
        lt = np.take(bins.ravel(), best_axis[node_of] * total + np.arange(total, dtype=np.int32))
        lt = lt <= best_bin[node_of]
        if median.any():
            _halve(lt, node_of, median, best_axis, best_nl, t_c)
        # Two slots per node: the children of a split node, or the leaf itself and nothing.
        split = np.flatnonzero(~is_leaf)
        split_ids = next_id + 2 * np.arange(split.size, dtype=np.int32)
        next_id += 2 * split.size
        left[act_id[split]], right[act_id[split]] = split_ids, split_ids + 1
        inner_levels.append(act_id[split])
        slot_cnt = np.stack([best_nl, act_cnt - best_nl], axis=1).ravel()
        slot_first = np.stack([act_first, act_first + best_nl], axis=1).ravel()
        slot_id = np.zeros(2 * n_act, np.int32)
        slot_id[2 * split], slot_id[2 * split + 1] = split_ids, split_ids + 1
        slot_id[2 * np.flatnonzero(is_leaf)] = act_id[is_leaf]
        slot_on = slot_cnt > max_leaf
        slot_on[2 * np.flatnonzero(is_leaf)] = False
        done = np.flatnonzero(~slot_on & (slot_cnt > 0))
        first[slot_id[done]], count[slot_id[done]] = slot_first[done], slot_cnt[done]
        nxt = np.flatnonzero(slot_on)
        slot_next = np.full(2 * n_act, -1, np.int32)
        slot_next[nxt] = np.arange(nxt.size, dtype=np.int32)
        slot = 2 * node_of + ~lt
        node_of = slot_next[slot]
        stop = node_of < 0
        if stop.any():
            leaf_of[tri_of[stop]] = slot_id[slot[stop]]
            keep = ~stop
            node_of, tri_of, data = node_of[keep], tri_of[keep], np.compress(keep, data, axis=1)
        act_id, act_first, act_cnt = slot_id[nxt], slot_first[nxt], slot_cnt[nxt]
        level += 1

    order = np.argsort(first[leaf_of], kind="stable").astype(np.int32)
    m = next_id
    left, right, first, count = left[:m], right[:m], first[:m], count[:m]
    node_min, node_max = np.empty((m, 3), _F32), np.empty((m, 3), _F32)
    leaf_ids = np.flatnonzero(count > 0)
    leaf_ids = leaf_ids[np.argsort(first[leaf_ids])]
    node_min[leaf_ids] = _round_down(np.minimum.reduceat(lo64[order], first[leaf_ids], axis=0))
    node_max[leaf_ids] = _round_up(np.maximum.reduceat(hi64[order], first[leaf_ids], axis=0))
    for ids in reversed(inner_levels):
        node_min[ids] = np.minimum(node_min[left[ids]], node_min[right[ids]])
        node_max[ids] = np.maximum(node_max[left[ids]], node_max[right[ids]])
    return BVH(node_min, node_max, left, right, first, count, order, perf_counter() - t_start)
