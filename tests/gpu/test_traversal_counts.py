"""The traversal work counters (trace(count_traversal=True)): exact counts where the BVH walk is
known in advance, and results bit-identical to an uncounted trace."""

import numpy as np

import greenflux as gf
from greenflux.scenes.primitives import grid_plane

PHOTONS = 4096


def _lit_tile(scene):
    """A 1 × 1 m grey tile (one leaf of two triangles) under a spot that lights only its inside.
    Every photon has two segments: down onto the tile (the leaf is tested), then up from it,
    where the ray misses the flat leaf box and nothing is tested."""
    scene.add_lamp(gf.SpotLamp((0, 0, 1.0), (0, 0, -1), 20.0, power=10.0))
    return scene


def test_flat_scene_counts_one_visit_per_segment_and_two_tests_per_photon():
    v, f = grid_plane(1.0, 1.0, 1, 1)
    scene = gf.Scene()
    scene.add_mesh("tile", v, f, gf.Material("grey", reflectance=0.5))
    _lit_tile(scene)
    counted = gf.trace(scene, photons=PHOTONS, seed=5, count_traversal=True)
    plain = gf.trace(scene, photons=PHOTONS, seed=5)
    assert plain.traversal is None
    assert counted.segments == plain.segments == 2 * PHOTONS
    # A single leaf is packed as a root whose other child is empty: one node visit per segment.
    assert counted.traversal == {"node_visits": 2 * PHOTONS, "triangle_tests": 2 * PHOTONS}
    np.testing.assert_array_equal(counted.absorbed("tile"), plain.absorbed("tile"))


def test_instanced_scene_counts_both_levels():
    v, f = grid_plane(1.0, 1.0, 1, 1)
    scene = gf.Scene()
    scene.add_prototype("tile", v, f, gf.Material("grey", reflectance=0.5))
    scene.add_instance("tile 1", "tile", np.eye(4))
    _lit_tile(scene)
    res = gf.trace(scene, photons=PHOTONS, seed=5, count_traversal=True)
    assert res.segments == 2 * PHOTONS
    # Down: the top-level root, then the tile's own root; up: the top-level root only.
    assert res.traversal == {"node_visits": 3 * PHOTONS, "triangle_tests": 2 * PHOTONS}


def test_sphere_field_is_the_same_scene_at_every_tessellation():
    """The scaling benchmark's sphere field: 120 × 20 · 4^s triangles plus the ground, and the
    light sees nearly the same shapes at each tessellation (segments per photon within 5 %)."""
    from greenflux.benchmarks.scaling import COST_COLUMNS, sphere_field, tessellation_rows
    assert sphere_field(1).triangle_count == 120 * 80 + 2
    rows = tessellation_rows((0, 1), photons=20_000)
    col = {name: i for i, name in enumerate(COST_COLUMNS)}
    assert [int(r[col["triangles"]].replace(",", "")) for r in rows] == [2402, 9602]
    per_photon = [float(r[col["segments/photon"]]) for r in rows]
    assert abs(per_photon[1] / per_photon[0] - 1) < 0.05
    visits = [float(r[col["node visits/segment"]]) for r in rows]
    assert 1 < visits[0] < visits[1]
