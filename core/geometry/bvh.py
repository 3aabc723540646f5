"""Bounding-volume hierarchy over triangles, built with the binned surface-area heuristic.

The tree is what the GLSL light tracer walks: flat node arrays (node 0 is the root, nodes
numbered level by level), leaves of 1..8 triangles, and float32 boxes rounded outward so that
they contain the float64 triangles exactly.

A node is split where the surface-area heuristic (SAH) cost ``C_t + (A_L N_L + A_R N_R) C_i / A``
is least (Goldsmith & Salmon 1987, "Automatic creation of object hierarchies for ray tracing";
MacDonald & Booth 1990, "Heuristics for ray tracing using space subdivision"), trying only the
borders of equal-width centroid bins on each axis (Wald 2007, "On fast construction of
SAH-based bounding volume hierarchies"). The build is pure numpy and runs one level at a time
over all nodes of that level: each triangle knows its node, the boxes of all (bin, node) pairs
come from one scattered ``ufunc.at`` per coordinate, and the sweep over bins is a short loop
whose every step is a vector over the level's nodes. Geometry is in metres, as the scene is.

Sampled binning: a node of N > ``SAMPLE_ABOVE`` triangles bins only a sample of n, about
``SAMPLE_SIZE``, and takes the border that is cheapest for the sample: its boxes stand in for
the node's, and its n_L triangles left of a border for N_L = n_L N / n, the usual estimate of a
class total from a sample (Cochran 1977, "Sampling techniques", 3rd ed.), whose factor N / n
is the same for every border of the node and drops out. The sample is the triangles whose
number frac(i phi), phi = (sqrt(5) - 1) / 2, i their rank along the Morton curve, lies below
n / N: golden-ratio steps are evenly spread over every stretch of the sequence (Weyl 1916,
"Ueber die Gleichverteilung von Zahlen mod. Eins"; Kuipers & Niederreiter 1974, "Uniform
distribution of sequences", ch. 1), so a node, made of stretches of the curve, is sampled
evenly in space, a subset along a space-filling curve as in Tessari et al. 2023, "Stochastic
subsets for BVH construction". The split itself, the children's counts and their boxes come
from all triangles.
"""

from dataclasses import dataclass
from time import perf_counter

import numpy as np

from ..errors import InputError

LEAF_CAP = 8          # the shader packs leaf counts 1..8
N_BINS = 16           # Wald (2007): 16-32 bins come close to a full SAH sweep
MEDIAN_AFTER_LEVEL = 48   # deeper nodes split at the object median: bounds the traversal stack
SAMPLE_ABOVE = 4096   # nodes with more triangles choose their split from a sample of them,
SAMPLE_SIZE = 1024    # about this many (64 per bin): smaller samples cost clustered scenes
_F32 = np.float32
_CHUNK = 1 << 17      # triangles per scattered reduction, so their keys stay in cache
_GOLDEN = 0.5 * (5 ** 0.5 - 1)


def _edge_area(d):
    """Half the surface area of boxes with edges ``d`` (or all edges negated), xyz along the
    first axis."""
    area = d[0] + d[2]
    area *= d[1]
    area += d[0] * d[2]
    return area


def _half_area(lo, hi):
    """Half the surface area of boxes whose xyz run along the first axis."""
    return _edge_area(hi - lo)


def _box_half_area(box):
    """Half the surface area of boxes stored as (lo xyz, -hi xyz) along the first axis."""
    return _edge_area(box[0:3] + box[3:6])


class _Scratch:
    """Work arrays kept from axis to axis and level to level: a large temporary on fresh
    pages costs more in page faults than the arithmetic done in it."""

    def __init__(self):
        self._arrays = {}

    def get(self, name, shape, dtype=_F32):
        """An array of ``shape`` and ``dtype`` kept under ``name``; its contents are undefined."""
        size = int(np.prod(shape))
        have = self._arrays.get(name)
        if have is None or have.size < size:
            have = self._arrays[name] = np.empty(size + size // 4, dtype)
        return have[:size].reshape(shape)


def _bin_axis(data, a, node_p, clo, scale, n_tri, k, bins_out, scratch):
    """Binned SAH along axis ``a`` for all nodes of a level (Wald 2007): the cost of splitting
    after each bin, (k - 1, nodes), the triangles left of each border, and the running boxes
    (lo xyz, -hi xyz) of bins 0..j and of bins j..k-1, (6, k, nodes), in ``scratch`` arrays
    that the next call overwrites. Each triangle's bin goes to ``bins_out``."""
    n_act, n = n_tri.size, node_p.size
    # Subtract first, for precision far from the origin; f >= 0 as clo bounds the centroids.
    f, per_node = scratch.get("f", n), scratch.get("per_node", n)
    np.subtract(data[6 + a], np.take(clo, node_p, out=per_node), out=f)
    f *= np.take(scale, node_p, out=per_node)
    np.minimum(f, k - 1, out=f)
    key = scratch.get("key", n, np.intp)
    np.copyto(key, f, casting="unsafe")
    bins_out[:] = key
    key *= n_act
    key += node_p                         # bin-major, so that the sweeps run along rows
    cnt = np.bincount(key, minlength=k * n_act).reshape(k, n_act)
    suf = scratch.get("suf", (6, k * n_act))
    suf.fill(np.inf)
    for s in range(0, n, _CHUNK):         # in chunks, the keys stay in cache for all six
        part = slice(s, s + _CHUNK)
        for c in range(6):
            np.minimum.at(suf[c], key[part], data[c, part])
    # Running boxes and counts: a loop over the few bins, each step a vector over all nodes,
    # beats ufunc.accumulate on a middle axis.
    suf = suf.reshape(6, k, n_act)
    pre = scratch.get("pre", (6, k, n_act))
    pre[:, 0] = suf[:, 0]
    for i in range(1, k):
        np.minimum(pre[:, i - 1], suf[:, i], out=pre[:, i])
        np.add(cnt[i - 1], cnt[i], out=cnt[i])
    for i in range(k - 2, -1, -1):
        np.minimum(suf[:, i + 1], suf[:, i], out=suf[:, i])
    # Split after bin j: left = bins 0..j, right = bins j+1..; an empty side has an infinite
    # box, and counting it as half a triangle makes that cost infinite rather than NaN.
    nl = cnt[:-1]
    cost = _box_half_area(pre[:, :-1])
    cost *= np.maximum(nl, 0.5, dtype=_F32)
    right = _box_half_area(suf[:, 1:])
    right *= np.maximum(n_tri - nl, 0.5, dtype=_F32)
    cost += right
    return cost, nl, pre, suf


def _sample(data, node_of, act_cnt):
    """The triangles to bin at a level: about SAMPLE_SIZE of each node of more than SAMPLE_ABOVE
    (those whose number in row 9 of ``data`` lies below SAMPLE_SIZE / count), all of the other
    nodes. Returns (the sampled nodes, the triangles' rows, their nodes, their count per node);
    all triangles, not copied, where the sample would not be much smaller."""
    sampled = act_cnt > SAMPLE_ABOVE
    rate = np.where(sampled, SAMPLE_SIZE / act_cnt, 1.0)
    if not sampled.any() or (rate * act_cnt).sum() > 0.5 * node_of.size:
        return np.zeros_like(sampled), data, node_of, act_cnt
    sel = np.flatnonzero(data[9] < np.where(sampled, rate, 2).astype(_F32)[node_of])
    sub_p = node_of[sel]
    sub_cnt = np.bincount(sub_p, minlength=act_cnt.size)
    return sampled, np.take(data[:9], sel, axis=1), sub_p, sub_cnt


def _measure_centroids(clo, chi, nodes, cent, node_of):
    """Set the centroid range (clo, chi) of the ``nodes`` (a mask) to that of their triangles
    among ``cent`` (3, m) in ``node_of``; a node without any gets the point 0."""
    at = slice(None) if nodes.all() else np.flatnonzero(nodes[node_of])
    clo[:, nodes], chi[:, nodes] = np.inf, -np.inf
    for c in range(3):
        np.minimum.at(clo[c], node_of[at], cent[c, at])
        np.maximum.at(chi[c], node_of[at], cent[c, at])
    empty = clo[0] > chi[0]
    clo[:, empty] = chi[:, empty] = 0


def _halve(lt, node_of, median, axis, n_left, cent):
    """Send the first ``n_left`` triangles of each ``median`` node, ordered along its ``axis``
    (ties in storage order), to the left: the fallback when binning cannot separate a node."""
    idx = np.flatnonzero(median[node_of])
    nodes = node_of[idx]
    idx = idx[np.lexsort((cent[axis[nodes], idx], nodes))]
    nodes = node_of[idx]
    rank = np.arange(idx.size) - np.searchsorted(nodes, nodes)
    lt[idx] = rank < n_left[nodes]


def _morton_order(cent):
    """Permutation sorting points (3, n), coordinates >= 0, along a 30-bit Morton curve."""
    q = (cent * (1023.0 / max(float(cent.max()), 1e-30))).astype(np.uint32)
    for shift, mask in ((16, 0x030000FF), (8, 0x0300F00F), (4, 0x030C30C3), (2, 0x09249249)):
        q = (q | (q << shift)) & np.uint32(mask)
    # Stable: equal codes keep their input order. The default quicksort orders ties by numpy
    # version and CPU (numpy 2 sorts with SIMD), and the storage order reaches the samples and
    # the median splits: numpy 1.26 and 2.x (Blender 4.2 and 5.1) gave different triangle orders.
    return np.argsort(q[0] | (q[1] << 1) | (q[2] << 2), kind="stable").astype(np.int32)


def _round_out(x, toward):
    """float64 -> float32 rounded toward -inf or +inf, so that boxes only ever grow."""
    f = x.astype(_F32)
    return np.nextafter(f, _F32(toward), out=f, where=f > x if toward < 0 else f < x)


@dataclass
class BVH:
    """Flat binary BVH: per node a float32 box; inner nodes name two children, leaves a run
    ``order[first:first + count]`` of triangle indices (count 1..8, 0 for inner nodes)."""

    node_min: np.ndarray   # (m, 3) float32, metres
    node_max: np.ndarray   # (m, 3) float32, metres
    left: np.ndarray       # (m,) int32, -1 for leaves
    right: np.ndarray      # (m,) int32, -1 for leaves
    first: np.ndarray      # (m,) int32
    count: np.ndarray      # (m,) int32
    order: np.ndarray      # (n,) int32 permutation of triangle indices
    build_seconds: float = 0.0

    def sah_cost(self):
        """SAH cost with traversal and intersection cost 1, areas relative to the root's
        (Goldsmith & Salmon 1987): the expected node visits plus triangle tests, without early
        exit, of a random ray that meets the root box. A root box of zero area counts all as 1."""
        area = _half_area(self.node_min.T.astype(np.float64), self.node_max.T.astype(np.float64))
        rel = area / area[0] if area[0] > 0 else np.ones_like(area)
        inner = self.left >= 0
        return float(rel[inner].sum() + (rel * self.count)[~inner].sum())

    def depth(self):
        """Edges on the longest root-to-leaf path (0 when the root is a leaf)."""
        depth, inner = 0, np.flatnonzero(self.left[:1] >= 0)
        while inner.size:
            depth, nodes = depth + 1, np.concatenate([self.left[inner], self.right[inner]])
            inner = nodes[self.left[nodes] >= 0]
        return depth


def build_bvh(triangles, max_leaf_size=4, n_bins=N_BINS):
    """Build a BVH over ``triangles``, an (n, 3, 3) array of vertex positions in metres.

    Nodes of more than ``max_leaf_size`` triangles are split at the cheapest border between
    ``n_bins`` centroid bins on any of the three axes (binned SAH, Wald 2007), unless they hold
    at most 8 and the SAH rates a leaf no dearer; nodes of more than ``SAMPLE_ABOVE`` triangles
    bin only a sample of them. Where the bins cannot separate a node (all centroids equal, or
    equal in float32) and below ``MEDIAN_AFTER_LEVEL`` levels, a node is halved at the median
    of its widest axis, so every input terminates. ``n_bins`` drops to about one bin per two
    triangles of a typical node in the deep levels where nodes are small.
    """
    t_start = perf_counter()
    tri = np.asarray(triangles, dtype=np.float64)
    if tri.ndim != 3 or tri.shape[1:] != (3, 3) or tri.shape[0] < 1:
        raise InputError(f"build_bvh: triangles must have shape (n, 3, 3), n >= 1, not {tri.shape}")
    n = tri.shape[0]
    lo64, hi64 = np.empty((3, n)), np.empty((3, n))     # triangle boxes, xyz along the first axis
    for c in range(3):
        np.minimum(np.minimum(tri[:, 0, c], tri[:, 1, c], out=lo64[c]), tri[:, 2, c], out=lo64[c])
        np.maximum(np.maximum(tri[:, 0, c], tri[:, 1, c], out=hi64[c]), tri[:, 2, c], out=hi64[c])
    if not (lo64.min() > -1e37 and hi64.max() < 1e37):   # also catches NaN (it spreads)
        raise InputError("build_bvh: triangles hold NaN, infinite or |x| >= 1e37 m coordinates")
    if not 1 <= int(max_leaf_size) <= LEAF_CAP:
        raise InputError(f"build_bvh: max_leaf_size must be 1..{LEAF_CAP}, got {max_leaf_size}")
    if not 2 <= int(n_bins) <= 64:
        raise InputError(f"build_bvh: n_bins must be 2..64, got {n_bins}")
    max_leaf, n_bins = int(max_leaf_size), int(n_bins)
    # Decisions in float32 within the scene's box; the output boxes come from float64.
    origin = lo64.min(axis=1)
    # Triangles stay in place, each knowing its node, in Morton order so that a node's
    # triangles sit close in memory for the scattered reductions; finished ones are dropped.
    tri_of = _morton_order(lo64 + hi64 - 2 * origin[:, None])
    # Rows: box lo xyz, box -hi xyz (one np.minimum serves both), centroid xyz, and a number
    # in [0, 1) that picks the samples: golden-ratio steps along the Morton curve, so that any
    # stretch of it (a node) samples evenly in space.
    data = np.empty((10, n), _F32)
    unit = 1.0 / max(float((hi64.max(axis=1) - origin).max()), 1e-300)   # scene box -> [0, 1]^3
    row = np.empty(n, _F32)
    for c, coord in enumerate((*lo64, *hi64)):
        np.multiply(coord - origin[c % 3], unit, out=row, casting="same_kind")
        np.take(row, tri_of, out=data[c])
    np.add(data[0:3], data[3:6], out=data[6:9])
    data[6:9] *= 0.5
    np.negative(data[3:6], out=data[3:6])
    steps = np.arange(n)                  # also the triangles' places in each level's arrays
    golden = steps * _GOLDEN
    data[9] = golden - np.floor(golden)
    node_of = np.zeros(n, np.intp)        # index into the level's active nodes
    leaf_of = np.zeros(n, np.intp)        # node id of the leaf each triangle ends in
    left, right = np.full((2, 2 * n), -1, np.int32)     # at most 2n - 1 nodes
    first, count = np.zeros((2, 2 * n), np.int32)
    inner_levels, next_id, level = [], 1, 0
    # Active nodes (more than max_leaf triangles): id, start in order, count, centroid range
    # (bounds, or for ``guess`` nodes to be measured from the triangles binned).
    act_id, act_first, act_cnt = np.zeros(1, np.int32), np.zeros(1, np.int32), np.int32([n])
    act_clo, act_chi = data[6:9].min(axis=1, keepdims=True), data[6:9].max(axis=1, keepdims=True)
    guess = np.zeros(1, bool)
    scratch = _Scratch()
    if n <= max_leaf:
        count[0], act_id = n, act_id[:0]
    while act_id.size:
        n_act, total = act_id.size, node_of.size
        # About one bin per two triangles of a typical node: in the deep levels, where most
        # nodes are alike and small, more bins cost more than they find.
        k = int(min(n_bins, max(4, 2 ** np.ceil(np.log2(np.median(act_cnt) / 2)))))
        sampled, sub, sub_p, sub_cnt = _sample(data, node_of, act_cnt)
        if not sampled.any() and data.shape[0] > 9 and act_cnt.max() <= SAMPLE_ABOVE:
            data = data[:9]               # no node will be sampled again
        if guess.any():
            _measure_centroids(act_clo, act_chi, guess, sub[6:9], sub_p)
        ext = act_chi - act_clo
        scale = np.where(ext > 0, k * (1 - 1e-5) / np.maximum(ext, 1e-30), 0).astype(_F32)
        best_cost = np.full(n_act, np.inf, _F32)
        best_axis, best_bin, best_nl = (np.zeros(n_act, np.int32) for _ in range(3))
        # Children's boxes (lo, -hi) under the best split so far; where all triangles were
        # binned, they bound the children's centroids.
        box = np.zeros((12, n_act), _F32)
        cols = np.arange(n_act)
        bins = np.empty((3, sub_p.size), np.int8)
        for a in range(3):
            cost, nl, pre, suf = _bin_axis(sub, a, sub_p, act_clo[a], scale[a], sub_cnt, k, bins[a],
                                           scratch)
            j = np.argmin(cost, axis=0)
            better = np.flatnonzero(cost[j, cols] < best_cost)
            jb = j[better]
            best_cost[better], best_axis[better], best_bin[better] = cost[jb, better], a, jb
            best_nl[better] = nl[jb, better]
            box[:, better] = np.concatenate([pre[:, jb, better], suf[:, jb + 1, better]])
            if a == 0:
                node_area = _box_half_area(pre[:, -1])
        # Leaf when the SAH says so (C_t = C_i = 1); median split where bins could not separate.
        node_area[~(node_area > 0) | (node_area == np.inf)] = 1     # flat, or no samples
        split_cost = 1.0 + best_cost / node_area
        median = ~np.isfinite(best_cost) | (level >= MEDIAN_AFTER_LEVEL)
        is_leaf = (act_cnt <= LEAF_CAP) & (median | (act_cnt <= split_cost))
        median &= ~is_leaf
        best_nl[median] = act_cnt[median] // 2
        best_axis[median] = np.argmax(ext[:, median], axis=0)
        best_nl[is_leaf] = act_cnt[is_leaf]
        best_bin[is_leaf] = k
        at = (best_axis * np.intp(total))[node_of]
        at += steps[:total]
        if sampled.any():
            # Only the samples have bins; the binned key, int(min(f, k - 1)) <= bin, is
            # f < bin + 1 with the same float32 f.
            f = np.take(data[6:9], at)
            f -= act_clo[best_axis, cols][node_of]
            f *= scale[best_axis, cols][node_of]
            lt = f < (best_bin + 1).astype(_F32)[node_of]
        else:
            lt = np.take(bins, at) <= best_bin.astype(np.int8)[node_of]
        if median.any():
            _halve(lt, node_of, median, best_axis, best_nl, data[6:9])
        slot = 2 * node_of + ~lt          # left child 2p, right child 2p + 1 of node p
        if sampled.any():                 # the samples only estimated the counts
            best_nl[sampled] = np.bincount(slot, minlength=2 * n_act)[0::2][sampled]
        # Two slots per node: the children of a split node, or the leaf itself and nothing.
        split = np.flatnonzero(~is_leaf)
        split_ids = next_id + 2 * np.arange(split.size, dtype=np.int32)
        next_id += 2 * split.size
        left[act_id[split]], right[act_id[split]] = split_ids, split_ids + 1
        inner_levels.append(act_id[split])
        slot_cnt = np.stack([best_nl, act_cnt - best_nl], axis=1).ravel()
        slot_first = np.stack([act_first, act_first + best_nl], axis=1).ravel()
        slot_id = np.repeat(act_id, 2)
        slot_id[2 * split], slot_id[2 * split + 1] = split_ids, split_ids + 1
        slot_on = (slot_cnt > max_leaf) & np.repeat(~is_leaf, 2)
        done = np.flatnonzero(~slot_on & (slot_cnt > 0))
        first[slot_id[done]], count[slot_id[done]] = slot_first[done], slot_cnt[done]
        nxt = np.flatnonzero(slot_on)
        slot_next = np.full(2 * n_act, -1, np.intp)
        slot_next[nxt] = np.arange(nxt.size)
        node_of = slot_next[slot]
        stop = node_of < 0
        if stop.any():
            leaf_of[tri_of[stop]] = slot_id[slot[stop]]
            keep = np.flatnonzero(~stop)
            node_of, tri_of, data = node_of[keep], tri_of[keep], np.take(data, keep, axis=1)
        # A child's centroids lie in its box and in the parent's centroid range (median
        # children keep the parent's range); children of sampled nodes measure theirs anew.
        box[:, median] = np.concatenate([act_clo, -act_chi, act_clo, -act_chi])[:, median]
        box[3:6], box[9:12] = -box[3:6], -box[9:12]
        slot_clo = np.stack([np.maximum(act_clo, box[0:3]), np.maximum(act_clo, box[6:9])], axis=2)
        slot_chi = np.stack([np.minimum(act_chi, box[3:6]), np.minimum(act_chi, box[9:12])], axis=2)
        act_clo, act_chi = slot_clo.reshape(3, -1)[:, nxt], slot_chi.reshape(3, -1)[:, nxt]
        guess = np.repeat(sampled, 2)[nxt]
        act_id, act_first, act_cnt = slot_id[nxt], slot_first[nxt], slot_cnt[nxt]
        level += 1

    # Stable, as in _morton_order: the order within a leaf decides exact ties between its
    # triangles (a ray through a shared edge), so it must not depend on numpy's sort.
    order = np.argsort(first[leaf_of], kind="stable").astype(np.int32)
    m = next_id
    left, right, first, count = (x[:m].copy() for x in (left, right, first, count))
    node_min, node_max = np.empty((m, 3), _F32), np.empty((m, 3), _F32)
    leaves = np.flatnonzero(count > 0)
    box_lo, box_hi = np.full((3, m), np.inf), np.full((3, m), -np.inf)
    for c in range(3):
        np.minimum.at(box_lo[c], leaf_of, lo64[c])
        np.maximum.at(box_hi[c], leaf_of, hi64[c])
    node_min[leaves] = _round_out(box_lo[:, leaves], -np.inf).T
    node_max[leaves] = _round_out(box_hi[:, leaves], np.inf).T
    for ids in reversed(inner_levels):
        node_min[ids] = np.minimum(node_min[left[ids]], node_min[right[ids]])
        node_max[ids] = np.maximum(node_max[left[ids]], node_max[right[ids]])
    return BVH(node_min, node_max, left, right, first, count, order, perf_counter() - t_start)


def _dot(a, b):
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def ray_triangle_t(tri, origins, dirs):
    """Möller & Trumbore (1997) ray-triangle test, elementwise over broadcast rows of ``tri``
    (..., 3, 3), ``origins`` and ``dirs`` (..., 3): the distance t in units of |dir|, inf where
    the ray misses (parallel, outside, or at t <= 0). Same inputs give bit-identical t."""
    v0 = tri[..., 0, :]
    e1, e2 = tri[..., 1, :] - v0, tri[..., 2, :] - v0
    p = np.cross(dirs, e2)
    det = _dot(e1, p)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        s = origins - v0
        q = np.cross(s, e1)
        u, v, t = _dot(s, p) * inv, _dot(dirs, q) * inv, _dot(e2, q) * inv
        hit = (det != 0) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
    return np.where(hit, t, np.inf)


def closest_hit(bvh, triangles, origins, dirs):
    """Nearest triangle along each ray by walking ``bvh``: the CPU reference for the shader.

    All rays advance together, one tree level per step, as (ray, node) pairs pruned by their
    slab test and by the best t found so far. Returns (index (r,) int64, -1 on a miss;
    t (r,) float64, inf on a miss); equal t goes to the lower index, as in a brute-force search.
    """
    tri = np.asarray(triangles, np.float64)
    o, d = np.asarray(origins, np.float64), np.asarray(dirs, np.float64)
    lo, hi = bvh.node_min.astype(np.float64), bvh.node_max.astype(np.float64)
    best_t, best_i = np.full(len(o), np.inf), np.full(len(o), -1, np.int64)
    with np.errstate(divide="ignore"):
        inv = 1.0 / d
    ray, node = np.arange(len(o)), np.zeros(len(o), np.int64)
    while ray.size:
        with np.errstate(invalid="ignore"):     # 0 * inf where a ray runs in a slab's plane
            t0, t1 = (lo[node] - o[ray]) * inv[ray], (hi[node] - o[ray]) * inv[ray]
        near = np.fmax.reduce(np.fmin(t0, t1), axis=1)
        far = np.fmin.reduce(np.fmax(t0, t1), axis=1)
        slack = 1e-9 * (1.0 + np.abs(far))      # keep grazing rays: boxes must never lose a hit
        keep = (near <= far + slack) & (far >= 0) & (near <= best_t[ray] + slack)
        ray, node = ray[keep], node[keep]
        leaf = bvh.count[node] > 0
        cnt = bvh.count[node[leaf]]
        rays = np.repeat(ray[leaf], cnt)
        pos = np.repeat(bvh.first[node[leaf]] - np.cumsum(cnt) + cnt, cnt) + np.arange(cnt.sum())
        idx = bvh.order[pos].astype(np.int64)
        t = ray_triangle_t(tri[idx], o[rays], d[rays])
        srt = np.lexsort((idx, t, rays))
        head = srt[np.r_[True, rays[srt][1:] != rays[srt][:-1]]] if srt.size else srt
        r, t, idx = rays[head], t[head], idx[head]
        better = (t < best_t[r]) | ((t == best_t[r]) & (idx < best_i[r]))
        best_t[r[better]], best_i[r[better]] = t[better], idx[better]
        inner = ~leaf
        ray = np.concatenate([ray[inner], ray[inner]])
        node = np.concatenate([bvh.left[node[inner]], bvh.right[node[inner]]]).astype(np.int64)
    return best_i, best_t
