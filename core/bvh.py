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
    lo = np.ascontiguousarray((lo64 - origin).T, dtype=_F32)
    hi = np.ascontiguousarray((hi64 - origin).T, dtype=_F32)
    cent = 0.5 * (lo + hi)

    left = np.full(2 * n, -1, np.int32)
    right = np.full(2 * n, -1, np.int32)
    first = np.zeros(2 * n, np.int32)
    count = np.zeros(2 * n, np.int32)
    order = np.empty(n, np.int32)
    inner_levels, next_id = [], 1
    if n <= max_leaf:
        order[:], count[0] = np.arange(n), n
    # Active nodes of a level: id, start in order, triangle count; their triangles, node by node.
    act_id, act_first, act_cnt = np.zeros(1, np.int32), np.zeros(1, np.int32), np.array([n], np.int32)
    tris = np.arange(n, dtype=np.int32) if n > max_leaf else np.zeros(0, np.int32)
    level = 0
    while tris.size:
        n_act, total = act_id.size, tris.size
        elem = np.repeat(np.arange(n_act, dtype=np.int32), act_cnt)
        act_seg = (np.cumsum(act_cnt) - act_cnt).astype(np.int32)
        t_lo, t_hi, t_c = lo[:, tris], hi[:, tris], cent[:, tris]
        cmin, cmax = np.full((3, n_act), np.inf, _F32), np.full((3, n_act), -np.inf, _F32)
        for a in range(3):
            np.minimum.at(cmin[a], elem, t_c[a])
            np.maximum.at(cmax[a], elem, t_c[a])
        cext = cmax - cmin
        bins = np.empty((3, total), np.int32)
        best_cost = np.full(n_act, np.inf, _F32)
        best_axis, best_bin, best_nl = (np.zeros(n_act, np.int32) for _ in range(3))
        cols = np.arange(n_act)
        for a in range(3):
            scale = np.where(cext[a] > 0, n_bins * _F32(1 - 1e-5) / np.maximum(cext[a], _F32(1e-30)), 0)
            b = ((t_c[a] - cmin[a][elem]) * scale.astype(_F32)[elem]).astype(np.int32)
            np.minimum(b, n_bins - 1, out=b)
            bins[a] = b
            key = b * n_act + elem          # bin-major: the sweep runs over rows of (bins, nodes)
            cnt = np.bincount(key, minlength=n_bins * n_act).reshape(n_bins, n_act)
            blo = np.full((3, n_bins * n_act), np.inf, _F32)
            bhi = np.full((3, n_bins * n_act), -np.inf, _F32)
            for c in range(3):
                np.minimum.at(blo[c], key, t_lo[c])
                np.maximum.at(bhi[c], key, t_hi[c])
            blo, bhi = blo.reshape(3, n_bins, n_act), bhi.reshape(3, n_bins, n_act)
            pre_lo, pre_hi = np.minimum.accumulate(blo, axis=1), np.maximum.accumulate(bhi, axis=1)
            suf_lo = np.minimum.accumulate(blo[:, ::-1], axis=1)[:, ::-1]
            suf_hi = np.maximum.accumulate(bhi[:, ::-1], axis=1)[:, ::-1]
            # Split after bin j: left = bins 0..j, right = bins j+1..; both must hold triangles.
            nl = np.cumsum(cnt, axis=0, dtype=np.int32)[:-1]
            with np.errstate(invalid="ignore"):
                cost = (_half_area(pre_lo[:, :-1], pre_hi[:, :-1]) * nl
                        + _half_area(suf_lo[:, 1:], suf_hi[:, 1:]) * (act_cnt - nl))
            cost[(nl == 0) | (nl == act_cnt)] = np.inf
            j = np.argmin(cost, axis=0)
            node_cost = cost[j, cols]
            better = node_cost < best_cost
            best_cost[better], best_axis[better] = node_cost[better], a
            best_bin[better], best_nl[better] = j[better], nl[j, cols][better]
            if a == 0:
                node_area = _half_area(pre_lo[:, -1], pre_hi[:, -1])
        # Leaf when the SAH says so (C_t = C_i = 1); median split where bins could not separate.
        split_cost = 1.0 + best_cost / np.where(node_area > 0, node_area, 1)
        median = ~np.isfinite(best_cost) | (level >= MEDIAN_AFTER_LEVEL)
        is_leaf = (act_cnt <= LEAF_CAP) & (median | (act_cnt <= split_cost))
        median &= ~is_leaf
        best_nl[median] = act_cnt[median] // 2
        best_nl[is_leaf], best_bin[is_leaf] = act_cnt[is_leaf], n_bins
        if median.any():
            pos = np.arange(total, dtype=np.int32) - act_seg[elem]
            lt = np.where(median[elem], pos < best_nl[elem], bins[best_axis[elem], np.arange(total)] <= best_bin[elem])
        else:
            lt = bins[best_axis[elem], np.arange(total)] <= best_bin[elem]
        # Two slots per node: the children of a split node, or the leaf itself and nothing.
        split = np.flatnonzero(~is_leaf)
        split_ids = next_id + 2 * np.arange(split.size, dtype=np.int32)
        left[act_id[split]], right[act_id[split]] = split_ids, split_ids + 1
        inner_levels.append(act_id[split])
        leaves = np.flatnonzero(is_leaf)
        first[act_id[leaves]], count[act_id[leaves]] = act_first[leaves], act_cnt[leaves]
        slot_cnt = np.stack([best_nl, act_cnt - best_nl], axis=1).ravel()
        slot_first = np.stack([act_first, act_first + best_nl], axis=1).ravel()
        slot_id = np.full(2 * n_act, -1, np.int32)
        slot_id[2 * split], slot_id[2 * split + 1] = split_ids, split_ids + 1
        slot_big = (slot_cnt > max_leaf) & (slot_id >= 0)
        small = np.flatnonzero(~slot_big & (slot_id >= 0))
        first[slot_id[small]], count[slot_id[small]] = slot_first[small], slot_cnt[small]
        next_id += 2 * split.size
        slot_seg = (np.cumsum(slot_cnt * slot_big) - slot_cnt * slot_big).astype(np.int32)
        # Stable partition: rank of each triangle inside its slot, from a running count of lefts.
        cs = np.cumsum(lt, dtype=np.int32) - lt
        rank_l = cs - cs[act_seg][elem]
        if not median.any():
            pos = np.arange(total, dtype=np.int32) - act_seg[elem]
        rank = np.where(lt, rank_l, pos - rank_l)
        slot = 2 * elem + ~lt
        goes_on = slot_big[slot]
        stop = ~goes_on
        order[slot_first[slot[stop]] + rank[stop]] = tris[stop]
        new = np.empty(int((slot_cnt * slot_big).sum()), np.int32)
        new[slot_seg[slot[goes_on]] + rank[goes_on]] = tris[goes_on]
        tris = new
        nxt = np.flatnonzero(slot_big)
        act_id, act_first, act_cnt = slot_id[nxt], slot_first[nxt], slot_cnt[nxt]
        level += 1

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
