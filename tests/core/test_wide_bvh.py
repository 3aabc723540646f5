"""The 4-wide BVH nodes the GPU walks for flat scenes (gpu/packing.py pack_wide_nodes), checked
without a GPU: every triangle in exactly one leaf slot, every slot's box holding its subtree,
empty slots unreachable, and closest hits by walking the packed nodes equal to brute force."""

import numpy as np
import pytest

from greenflux.core.geometry.bvh import build_bvh, ray_triangle_t
from greenflux.gpu.packing import pack_nodes, pack_wide_nodes, wide_depth


def _slots(nodes, i):
    """(min (4, 3), max (4, 3), codes (4,)) of packed node i."""
    node = nodes[i]
    return node[0:3].T, node[3:6].T, node[6].view(np.int32)


def _leaf_range(code):
    c = ~int(code)
    return c >> 3, (c >> 3) + (c & 7) + 1


def _subtree_box(nodes, code):
    """Box of every triangle index range under slot ``code`` (for containment), as index ranges."""
    if code < 0:
        return [_leaf_range(code)]
    lo, hi, codes = _slots(nodes, code)
    return [r for c in codes if c != 0 for r in _subtree_box(nodes, c)]


@pytest.mark.parametrize("n", [1, 3, 5, 9, 100, 2000])
def test_every_triangle_in_one_leaf_and_every_box_holds_its_subtree(n):
    rng = np.random.default_rng(n)
    tris = (rng.random((n, 1, 3)) * 10 + rng.normal(0, 0.2, (n, 3, 3))).astype(np.float32)
    bvh = build_bvh(tris)
    nodes = pack_wide_nodes(bvh)
    ordered = tris[bvh.order]
    covered = np.zeros(n, int)
    for i in range(len(nodes)):
        lo, hi, codes = _slots(nodes, i)
        for j, code in enumerate(codes):
            if code == 0:  # an empty slot: the far point, never met before t = 3e38
                assert np.all(lo[j] == np.float32(3e38)) and np.all(hi[j] == np.float32(3e38))
                continue
            assert code < 0 or 0 < code < len(nodes)
            for a, b in _subtree_box(nodes, code):
                sub = ordered[a:b].reshape(-1, 3)
                assert np.all(sub >= lo[j]) and np.all(sub <= hi[j])
            if code < 0:
                a, b = _leaf_range(code)
                covered[a:b] += 1
    assert np.all(covered == 1)
    # half the levels, and no more nodes than the binary tree has
    assert len(nodes) <= len(pack_nodes(bvh)) and wide_depth(bvh.depth()) == (bvh.depth() + 1) // 2


def _walk(nodes, ordered, o, d):
    """Closest hit by walking the packed 4-wide nodes (the shader's order: leaves of a node
    first, then its inner slots nearest first), float64; (triangle in leaf order, t)."""
    best_t, best = np.inf, -1
    inv = 1.0 / d
    stack = [0]
    while stack:
        lo, hi, codes = _slots(nodes, stack.pop())
        t0, t1 = (lo - o) * inv, (hi - o) * inv
        near = np.maximum(np.minimum(t0, t1).max(axis=1), 0.0)
        far = np.maximum(t0, t1).min(axis=1)
        met = (near <= far) & (near <= best_t) & (codes != 0)
        for j in np.flatnonzero(met & (codes < 0)):
            a, b = _leaf_range(codes[j])
            t = ray_triangle_t(ordered[a:b].astype(np.float64), o, d)
            k = int(np.argmin(t))
            if t[k] < best_t:
                best_t, best = float(t[k]), a + k
        inner = [j for j in np.flatnonzero(met & (codes > 0)) if near[j] <= best_t]
        stack += [int(codes[j]) for j in sorted(inner, key=lambda j: -near[j])]
    return best, best_t


def test_closest_hits_through_the_packed_nodes_equal_brute_force():
    rng = np.random.default_rng(7)
    n = 600
    tris = (rng.random((n, 1, 3)) * 4 + rng.normal(0, 0.15, (n, 3, 3))).astype(np.float32)
    bvh = build_bvh(tris)
    nodes, ordered = pack_wide_nodes(bvh), tris[bvh.order]
    hits = 0
    for _ in range(300):
        o = rng.random(3) * 6 - 1
        d = rng.random(3) * 4 - o  # towards a point of the cloud
        d /= np.linalg.norm(d)
        t_all = ray_triangle_t(ordered.astype(np.float64), o, d)
        got, t = _walk(nodes, ordered, o, d)
        if np.isfinite(t_all.min()):
            hits += 1
            assert t == pytest.approx(t_all.min(), rel=1e-12) and t_all[got] == t
        else:
            assert got == -1
    assert hits > 100
