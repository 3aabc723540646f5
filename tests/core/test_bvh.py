"""BVH builder: tree invariants, degenerate inputs, and closest hits equal to brute force."""

import numpy as np
import pytest

from greenflux.core.geometry import bvh as bvh_module
from greenflux.core.geometry.bvh import BVH, LEAF_CAP, build_bvh, closest_hit, ray_triangle_t
from greenflux.core.errors import InputError

# Two triangles per face of the unit cube [0, 1]^3.
_CUBE_FACES = np.array([
    [[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [1, 1, 0], [0, 1, 0]],
    [[0, 0, 1], [1, 1, 1], [1, 0, 1]], [[0, 0, 1], [0, 1, 1], [1, 1, 1]],
    [[0, 0, 0], [0, 0, 1], [1, 0, 1]], [[0, 0, 0], [1, 0, 1], [1, 0, 0]],
    [[0, 1, 0], [1, 1, 1], [0, 1, 1]], [[0, 1, 0], [1, 1, 0], [1, 1, 1]],
    [[0, 0, 0], [0, 1, 1], [0, 0, 1]], [[0, 0, 0], [0, 1, 0], [0, 1, 1]],
    [[1, 0, 0], [1, 0, 1], [1, 1, 1]], [[1, 0, 0], [1, 1, 1], [1, 1, 0]],
], dtype=float)


def soup(n, seed=0, size=0.05):
    """n small random triangles in the unit cube (metres)."""
    rng = np.random.default_rng(seed)
    return rng.random((n, 1, 3)) + size * (rng.random((n, 3, 3)) - 0.5)


def cubes(n_cubes=2000, seed=1, box_m=5.0):
    """Axis-aligned cubes of 0.05-0.3 m edge placed at random in a 5 m box, 12 triangles each."""
    rng = np.random.default_rng(seed)
    corner = rng.random((n_cubes, 1, 1, 3)) * box_m
    edge = rng.uniform(0.05, 0.3, (n_cubes, 1, 1, 1))
    return (corner + edge * _CUBE_FACES).reshape(-1, 3, 3)


def clusters(n_clusters=40, per=1000, seed=7, spread_m=0.02):
    """Gaussian clumps of small triangles in the unit cube (metres), like a patchy canopy."""
    rng = np.random.default_rng(seed)
    centres = np.repeat(rng.random((n_clusters, 1, 3)), per, axis=0)
    points = centres + rng.normal(0.0, spread_m, centres.shape)
    return points + 0.002 * rng.normal(size=(len(points), 3, 3))


def random_rays(tris, n_rays, seed=2):
    """Rays from around the scene's box: three in four aimed at a random point of a random
    triangle (so they hit something), the rest at a random point of the box."""
    rng = np.random.default_rng(seed)
    lo, hi = tris.min(axis=(0, 1)), tris.max(axis=(0, 1))
    span = np.maximum(hi - lo, 1e-3)
    origins = lo - 0.2 * span + 1.4 * span * rng.random((n_rays, 3))
    w = rng.dirichlet(np.ones(3), n_rays)
    targets = np.einsum("rk,rkc->rc", w, tris[rng.integers(0, len(tris), n_rays)])
    aimed = rng.random(n_rays) < 0.75
    targets[~aimed] = lo + span * rng.random(((~aimed).sum(), 3))
    return origins, targets - origins


def brute_force_hit(tris, origins, dirs, chunk=16):
    """Nearest hit over all triangles (lowest index among equal t), for chunks of rays."""
    index, dist = [], []
    for s in range(0, len(origins), chunk):
        t = ray_triangle_t(tris[None], origins[s:s + chunk, None], dirs[s:s + chunk, None])
        i = np.argmin(t, axis=1)                    # first of equal minima: lowest index
        t_min = t[np.arange(len(i)), i]
        index.append(np.where(np.isfinite(t_min), i, -1))
        dist.append(t_min)
    return np.concatenate(index), np.concatenate(dist)


def check_structure(bvh, tris, max_leaf_size=4):
    m, n = len(bvh.left), len(tris)
    assert bvh.node_min.shape == bvh.node_max.shape == (m, 3)
    assert bvh.node_min.dtype == bvh.node_max.dtype == np.float32
    for a in (bvh.left, bvh.right, bvh.first, bvh.count, bvh.order):
        assert a.dtype == np.int32
    assert bvh.order.shape == (n,) and bvh.build_seconds > 0
    inner, leaf = bvh.left >= 0, bvh.left < 0
    assert (bvh.right[inner] >= 0).all() and (bvh.right[leaf] == -1).all()
    assert (bvh.count[inner] == 0).all() and (bvh.first[inner] == 0).all()
    assert (bvh.count[leaf] >= 1).all() and (bvh.count[leaf] <= LEAF_CAP).all()
    # A tree: every node but the root is the child of exactly one node, and all are reachable.
    children = np.concatenate([bvh.left[inner], bvh.right[inner]])
    assert (np.bincount(children, minlength=m) == np.r_[0, np.ones(m - 1)]).all()
    seen, frontier, levels = 1, np.array([0]), 0
    while True:
        frontier = frontier[bvh.left[frontier] >= 0]
        if not frontier.size:
            break
        frontier = np.concatenate([bvh.left[frontier], bvh.right[frontier]])
        seen, levels = seen + frontier.size, levels + 1
    assert seen == m and bvh.depth() == levels
    # Numbered level by level (children after parents); no inner node is small enough to stop.
    parents = np.flatnonzero(inner)
    assert (bvh.left[parents] > parents).all() and (bvh.right[parents] > parents).all()
    below = bvh.count.astype(np.int64)
    for p in parents[::-1]:
        below[p] = below[bvh.left[p]] + below[bvh.right[p]]
    assert below[0] == n and (below[parents] > max_leaf_size).all()
    # Children inside parents.
    for child in (bvh.left[parents], bvh.right[parents]):
        assert (bvh.node_min[child] >= bvh.node_min[parents]).all()
        assert (bvh.node_max[child] <= bvh.node_max[parents]).all()
    # Leaves tile `order`, every triangle in exactly one leaf, inside that leaf's float32 box.
    leaves = np.flatnonzero(leaf)
    leaves = leaves[np.argsort(bvh.first[leaves])]
    assert (bvh.first[leaves] == np.r_[0, np.cumsum(bvh.count[leaves])[:-1]]).all()
    assert bvh.count[leaves].sum() == n
    assert (np.sort(bvh.order) == np.arange(n)).all()
    leaf_of = np.repeat(leaves, bvh.count[leaves])
    t = tris[bvh.order]
    assert (t >= bvh.node_min[leaf_of][:, None, :].astype(np.float64)).all()
    assert (t <= bvh.node_max[leaf_of][:, None, :].astype(np.float64)).all()


def check_hits(bvh, tris, n_rays=300, seed=2, min_hits=0.25):
    origins, dirs = random_rays(tris, n_rays, seed)
    i_bvh, t_bvh = closest_hit(bvh, tris, origins, dirs)
    i_ref, t_ref = brute_force_hit(tris, origins, dirs)
    assert (i_ref >= 0).mean() >= min_hits, "test rays should mostly hit something"
    # Both take the nearest t and, among equal t (shared edges), the lowest index; both get t
    # from the same elementwise arithmetic, so they must agree exactly.
    np.testing.assert_array_equal(i_bvh, i_ref)
    np.testing.assert_array_equal(t_bvh, t_ref)


@pytest.mark.parametrize("max_leaf_size", [1, 4, 8])
def test_soup_structure_and_hits(max_leaf_size):
    tris = soup(3000)
    bvh = build_bvh(tris, max_leaf_size=max_leaf_size)
    check_structure(bvh, tris, max_leaf_size)
    check_hits(bvh, tris)


def test_cube_scene_hits_and_sah_beats_median_split():
    tris = cubes()
    bvh = build_bvh(tris)
    check_structure(bvh, tris)
    check_hits(bvh, tris, n_rays=300)
    median = median_split_bvh(tris)
    check_structure(median, tris)
    # A single leaf costs n; the object-median tree is what binning must clearly beat, and
    # 16 bins must beat 2 (a split at the middle of the centroid range).
    assert bvh.sah_cost() < 0.75 * median.sah_cost() < 0.01 * len(tris)
    assert bvh.sah_cost() < 0.95 * build_bvh(tris, n_bins=2).sah_cost()


def median_split_bvh(tris, leaf_size=4):
    """Reference tree: halve each node at the object median along its widest centroid axis."""
    lo, hi, cent = tris.min(axis=1), tris.max(axis=1), tris.mean(axis=1)
    node_min, node_max, left, right, first, count, order = [], [], [], [], [], [], []
    stack = [(np.arange(len(tris)), None, None)]
    while stack:
        idx, parent, side = stack.pop()
        me = len(left)
        if parent is not None:
            (left if side == 0 else right)[parent] = me
        node_min.append(lo[idx].min(axis=0))
        node_max.append(hi[idx].max(axis=0))
        left.append(-1), right.append(-1), first.append(0), count.append(0)
        if len(idx) <= leaf_size:
            first[me], count[me] = len(order), len(idx)
            order.extend(idx)
            continue
        axis = np.argmax(np.ptp(cent[idx], axis=0))
        idx = idx[np.argsort(cent[idx, axis], kind="stable")]
        half = len(idx) // 2
        stack += [(idx[half:], me, 1), (idx[:half], me, 0)]
    f32_down = np.nextafter(np.asarray(node_min, np.float32), np.float32(-np.inf))
    f32_up = np.nextafter(np.asarray(node_max, np.float32), np.float32(np.inf))
    i32 = [np.asarray(x, np.int32) for x in (left, right, first, count, order)]
    return BVH(f32_down, f32_up, *i32, build_seconds=1e-9)


def test_single_triangle_is_a_single_leaf():
    tris = soup(1)
    bvh = build_bvh(tris)
    assert len(bvh.left) == 1 and bvh.count[0] == 1 and bvh.depth() == 0
    check_structure(bvh, tris)
    check_hits(bvh, tris, n_rays=50)


def test_few_triangles_fit_one_leaf():
    tris = soup(3)
    bvh = build_bvh(tris, max_leaf_size=4)
    assert len(bvh.left) == 1 and bvh.count[0] == 3
    check_structure(bvh, tris)


def test_identical_triangles_terminate_by_median():
    tris = np.repeat(soup(1), 1000, axis=0)
    bvh = build_bvh(tris)
    check_structure(bvh, tris)
    assert bvh.depth() <= 10                # halving, not peeling one triangle per level
    i, t = closest_hit(bvh, tris, *random_rays(tris, 50))
    assert ((i == -1) | (i == 0)).all() and (i == 0).any()    # the lowest index wins the tie


def test_many_identical_triangles_are_halved_from_their_samples():
    tris = np.repeat(soup(1), 3 * bvh_module.SAMPLE_ABOVE, axis=0)     # the root is sampled
    bvh = build_bvh(tris)
    check_structure(bvh, tris)
    assert bvh.depth() <= 14


@pytest.mark.parametrize("scene, tolerance", [("soup", 1.02), ("clusters", 1.05)])
def test_sampled_binning_costs_little(monkeypatch, scene, tolerance):
    # Nodes of more than SAMPLE_ABOVE triangles choose their split from a sample of them;
    # binning all their triangles must not find a much cheaper tree.
    tris = soup(40000, size=0.01) if scene == "soup" else clusters()
    assert len(tris) > 8 * bvh_module.SAMPLE_ABOVE
    sampled = build_bvh(tris)
    monkeypatch.setattr(bvh_module, "SAMPLE_ABOVE", len(tris))
    full = build_bvh(tris)
    check_structure(sampled, tris)
    assert sampled.sah_cost() < tolerance * full.sah_cost()


@pytest.mark.parametrize("scene", ["soup", "cubes", "identical"])
def test_tiny_samples_still_give_exact_trees(monkeypatch, scene):
    # Samples of about two triangles (some nodes get none) for every node above 16: only the
    # quality may suffer, never the tree or the hits.
    monkeypatch.setattr(bvh_module, "SAMPLE_ABOVE", 16)
    monkeypatch.setattr(bvh_module, "SAMPLE_SIZE", 2)
    tris = {"soup": soup(3000), "cubes": cubes(300),
            "identical": np.repeat(soup(1), 1000, axis=0)}[scene]
    bvh = build_bvh(tris)
    check_structure(bvh, tris)
    check_hits(bvh, tris, n_rays=100)


def test_zero_area_triangles():
    rng = np.random.default_rng(3)
    points = np.repeat(rng.random((500, 1, 3)), 3, axis=1)          # all three vertices equal
    a, b = rng.random((500, 1, 3)), rng.random((500, 1, 3))
    segments = a + np.array([0.0, 0.5, 1.0])[None, :, None] * (b - a)  # collinear vertices
    tris = np.concatenate([points, segments])
    bvh = build_bvh(tris)
    check_structure(bvh, tris)
    check_hits(bvh, tris, n_rays=100, min_hits=0)    # rounding leaves some segments hittable


def test_flat_plane():
    rng = np.random.default_rng(4)
    xy = rng.random((2000, 1, 2)) * 10 + 0.2 * (rng.random((2000, 3, 2)) - 0.5)
    tris = np.concatenate([xy, np.full((2000, 3, 1), 1.25)], axis=2)
    bvh = build_bvh(tris)
    check_structure(bvh, tris)
    assert (bvh.node_min[:, 2] == bvh.node_max[:, 2]).all()        # 1.25 is exact in float32
    check_hits(bvh, tris, n_rays=200)


def test_huge_coordinates():
    tris = soup(2000, size=0.01) + np.array([1e5, -2e5, 3e5])
    bvh = build_bvh(tris)
    check_structure(bvh, tris)
    check_hits(bvh, tris, n_rays=200)


def test_far_apart_clusters():
    # Two clusters 1e5 m apart, one of 0.1 um triangles: float32 resolves little inside them.
    tris = np.concatenate([soup(500, seed=5, size=1e-4) * 1e-3, soup(500, seed=6) + 1e5])
    bvh = build_bvh(tris)
    check_structure(bvh, tris)
    check_hits(bvh, tris, n_rays=100)


def test_median_fallback_after_depth_limit(monkeypatch):
    monkeypatch.setattr(bvh_module, "MEDIAN_AFTER_LEVEL", 3)
    tris = soup(1000)
    bvh = build_bvh(tris)
    check_structure(bvh, tris)
    assert bvh.depth() <= 3 + np.ceil(np.log2(1000 / 4)) + 1
    check_hits(bvh, tris, n_rays=100)


def test_nested_triangles_of_geometric_size():
    # Each triangle 1.5 times the last, all at the origin: unbalanced splits, bounded depth.
    tris = 1.5 ** np.arange(200)[:, None, None] * np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.5]])
    bvh = build_bvh(tris)
    check_structure(bvh, tris)
    assert bvh.depth() <= bvh_module.MEDIAN_AFTER_LEVEL + 8


def test_bad_input_is_named():
    with pytest.raises(InputError, match="shape"):
        build_bvh(np.zeros((4, 3)))
    with pytest.raises(InputError, match="shape"):
        build_bvh(np.zeros((0, 3, 3)))
    with pytest.raises(InputError, match="NaN"):
        build_bvh(np.full((2, 3, 3), np.nan))
    with pytest.raises(InputError, match="1e37"):
        build_bvh(np.full((2, 3, 3), 1e38))
    with pytest.raises(InputError, match="max_leaf_size"):
        build_bvh(soup(10), max_leaf_size=9)


def test_two_far_cubes_split_at_the_root():
    tris = np.concatenate([_CUBE_FACES, _CUBE_FACES + [10.0, 0, 0]])
    bvh = build_bvh(tris, max_leaf_size=8)
    check_structure(bvh, tris, 8)
    boxes = {tuple(bvh.node_min[c]) + tuple(bvh.node_max[c]) for c in (bvh.left[0], bvh.right[0])}
    assert boxes == {(0, 0, 0, 1, 1, 1), (10, 0, 0, 11, 1, 1)}


def test_sah_cost_of_hand_made_trees():
    # Root [0,2]x[0,1]x[0,1] (half area 5) over two unit-cube leaves (3) of one triangle each.
    f32, i32 = (lambda x: np.array(x, np.float32)), (lambda x: np.array(x, np.int32))
    bvh = BVH(f32([[0, 0, 0], [0, 0, 0], [1, 0, 0]]), f32([[2, 1, 1], [1, 1, 1], [2, 1, 1]]),
              i32([1, -1, -1]), i32([2, -1, -1]), i32([0, 0, 1]), i32([0, 1, 1]), i32([0, 1]))
    assert bvh.sah_cost() == pytest.approx(1 + 2 * 3 / 5)
    assert bvh.depth() == 1
    assert build_bvh(soup(3)).sah_cost() == pytest.approx(3.0)    # one leaf of three


def test_ties_keep_the_storage_order():
    """Equal Morton codes and the triangles of one leaf stay in input order. numpy's default
    quicksort orders ties by numpy version and CPU, and the order within a leaf decides which
    face a ray through a shared edge counts for: per-face results of one scene and seed differed
    by 0.3 % between numpy 1.26 (Blender 4.2) and numpy 2 (Blender 5.1) before the sorts were stable."""
    rng = np.random.default_rng(2)
    group = np.arange(2000) // 40                     # 50 points, each 40 times
    order = bvh_module._morton_order(np.repeat(rng.random((50, 3)), 40, axis=0).T)
    for k in range(50):
        assert np.all(np.diff(order[group[order] == k]) > 0)
    cells = rng.integers(0, 40, (20000, 3)) * 0.05    # many triangles share a cell
    bvh = build_bvh(cells[:, None, :] + rng.uniform(-0.01, 0.01, (20000, 3, 3)))
    leaves = np.flatnonzero(bvh.count > 1)
    assert leaves.size > 1000
    for first, count in zip(bvh.first[leaves], bvh.count[leaves]):
        assert np.all(np.diff(bvh.order[first:first + count]) > 0)
