"""Inverse-square cosine law: a point and a spot lamp over a large black plane.

Each face of a black plane absorbs exactly I · Ω, where Ω is the solid angle it subtends at the
lamp (the exact integral of I cos θ / r² over its area; Van Oosterom & Strackee 1983). Over all
faces the z-scores must be Student-t with batches - 1 degrees of freedom, as honest batch-means
errors make them: no |z| beyond its Bonferroni bound, Σ z² within its scaled chi-square interval.
Under the default (stratified) emission the faces are nearly independent since the Sobol' points
are Owen-scrambled per batch (shaders/rng.glsl); tests/gpu/test_error_coverage.py checks the coverage
over many seeds.
"""

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.geometry.triangles import triangle_midpoint_rule, triangle_solid_angle_sr
from greenflux.scenes.primitives import grid_plane

from batch_statistics import chi2_bounds, chi2_statistic, max_abs_z_bound

BATCHES = 32


def black_plane_scene(lamp):
    scene = gf.Scene()
    v, f = grid_plane(8.0, 8.0, 8, 8)
    scene.add_mesh("plane", v, f, gf.Material("black", reflectance=0.0), per_face=True)
    scene.add_lamp(lamp)
    return scene, v[f]


def check_faces(absorbed, stderr, truth, batches=BATCHES):
    """Every face's z-score against the truth: with honest batch-means errors each is Student-t
    with batches - 1 degrees of freedom, so the largest |z| stays below its Bonferroni bound and
    Σ z² within its scaled chi-square interval (tests/batch_statistics.py), both at 0.2 %."""
    z = (absorbed - truth) / stderr
    n = len(z)
    worst = int(np.argmax(np.abs(z)))
    assert abs(z[worst]) < max_abs_z_bound(n, batches, 0.002), f"face {worst}: z = {z[worst]:.2f}"
    lo, hi = chi2_bounds(n, batches, 0.002)
    chi2 = chi2_statistic(absorbed, stderr, truth)
    assert lo < chi2 < hi, f"chi-square {chi2:.1f} outside ({lo:.1f}, {hi:.1f})"


def test_point_lamp_over_black_plane(gl):
    lamp = gf.PointLamp((0.3, -0.2, 2.0), power=500.0)
    scene, tris = black_plane_scene(lamp)
    res = gf.trace(scene, photons=400_000, seed=11, batches=BATCHES)
    intensity_w_sr = 500.0 / (4 * np.pi)
    truth = intensity_w_sr * triangle_solid_angle_sr(tris, lamp.position)
    check_faces(res.total("plane", per_face=True), res.total_stderr("plane", per_face=True), truth)
    assert res.ledger["absorbed"] == pytest.approx(truth.sum(), abs=4 * res.ledger_stderr["absorbed"])


def test_spot_lamp_over_black_plane(gl):
    lamp = gf.SpotLamp((0.0, 0.0, 3.0), (0.0, 0.0, -1.0), half_angle=40.0, power=800.0)
    scene, tris = black_plane_scene(lamp)
    res = gf.trace(scene, photons=400_000, seed=12, batches=BATCHES)
    cos_to_vertices = (3.0 / np.linalg.norm(tris - lamp.position, axis=2))  # cos θ of each vertex
    inside = np.all(cos_to_vertices >= lamp.cos_outer, axis=1)  # convex cone: whole face inside
    outside = np.all(cos_to_vertices < lamp.cos_outer, axis=1) & (np.linalg.norm(tris.mean(1)[:, :2], axis=1) > 3.5)
    assert inside.sum() >= 20 and outside.sum() >= 20
    intensity_w_sr = 800.0 / (2 * np.pi * (1 - lamp.cos_outer))
    truth = intensity_w_sr * triangle_solid_angle_sr(tris, lamp.position)
    got, err = res.total("plane", per_face=True), res.total_stderr("plane", per_face=True)
    check_faces(got[inside], err[inside], truth[inside])
    assert np.all(got[outside] == 0.0)
    # The whole cone lands on the plane (40° at 3 m reaches 2.5 m < 4 m): nothing escapes.
    assert res.ledger["escaped"] == 0.0 and res.ledger["absorbed"] == pytest.approx(800.0, rel=1e-12)


def test_soft_edge_spot_profile(gl):
    """Soft edge: full intensity inside half_angle - soft_edge, smoothstep to zero at half_angle."""
    lamp = gf.SpotLamp((0.0, 0.0, 2.0), (0.0, 0.0, -1.0), half_angle=50.0, soft_edge=30.0, power=300.0)
    scene, tris = black_plane_scene(lamp)
    res = gf.trace(scene, photons=400_000, seed=13, batches=BATCHES)
    grid = gf.SpectralGrid()
    # Integrate the profile over each face with a 1600-point centroid rule (relative error ~1e-4,
    # far below the ~1 % Monte Carlo error per face at these photon counts).
    a, b = triangle_midpoint_rule(40).T
    truth = np.empty(len(tris))
    for i, t in enumerate(tris):
        p = t[0] + np.outer(a, t[1] - t[0]) + np.outer(b, t[2] - t[0])
        r = p - lamp.position
        dist = np.linalg.norm(r, axis=1)
        theta = np.arccos(-r[:, 2] / dist)
        irradiance = lamp.intensity_w_sr(theta, grid) * (2.0 / dist) / dist**2
        truth[i] = irradiance.mean() * 0.5 * np.linalg.norm(np.cross(t[1] - t[0], t[2] - t[0]))
    lit = truth > 1e-2 * truth.max()  # faces with enough photons per batch for normal z-scores
    got, err = res.total("plane", per_face=True), res.total_stderr("plane", per_face=True)
    check_faces(got[lit], err[lit], truth[lit])
    assert res.ledger["absorbed"] == pytest.approx(300.0, rel=1e-12)

def test_faces_of_one_mesh_can_have_different_materials(gl):
    """Material slots: alternate faces black and fully transmitting; only the black ones absorb,
    each exactly what the inverse-square law sends it."""
    scene = gf.Scene()
    v, f = grid_plane(8.0, 8.0, 8, 8)
    which = np.arange(len(f)) % 2
    clear = gf.Material("clear", reflectance=0.0, transmittance=1.0)
    scene.add_mesh("plane", v, f, [gf.Material("black", reflectance=0.0), clear], per_face=True,
                   face_materials=which)
    lamp = scene.add_lamp(gf.PointLamp((0.3, -0.2, 2.0), power=500.0))
    res = gf.trace(scene, photons=200_000, seed=14, batches=32)
    got, err = res.total("plane", per_face=True), res.total_stderr("plane", per_face=True)
    assert np.all(got[which == 1] == 0.0)
    truth = 500.0 / (4 * np.pi) * triangle_solid_angle_sr(v[f], lamp.position)
    check_faces(got[which == 0], err[which == 0], truth[which == 0])


def test_face_groups_tally_triangles_together(gl):
    """Face groups (Blender polygons): each group's row is the sum of its triangles' power, with
    its own batch error; the inverse-square truth per group is the sum of the triangles' I · Ω."""
    lamp = gf.PointLamp((0.3, -0.2, 2.0), power=500.0)
    v, f = grid_plane(8.0, 8.0, 8, 8)
    quads = np.concatenate([np.arange(64), np.arange(64)])  # triangle k and k + 64 make quad k
    grouped, single = gf.Scene(), gf.Scene()
    for scene, groups in ((grouped, quads), (single, None)):
        scene.add_mesh("plane", v, f, gf.Material("black", reflectance=0.0), per_face=True, face_groups=groups)
        scene.add_lamp(lamp)
    a = gf.trace(grouped, photons=200_000, seed=15, batches=32)
    b = gf.trace(single, photons=200_000, seed=15, batches=32)
    got = a.total("plane", per_face=True)
    assert got.shape == (64,)
    # Same photons: each group is exactly the sum of its two triangles (integer tallies).
    np.testing.assert_allclose(got, b.total("plane", per_face=True).reshape(2, 64).sum(axis=0), rtol=1e-12)
    truth = (500.0 / (4 * np.pi) * triangle_solid_angle_sr(v[f], lamp.position)).reshape(2, 64).sum(axis=0)
    check_faces(got, a.total_stderr("plane", per_face=True), truth)
