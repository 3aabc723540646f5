"""The paper's black-sphere test and closed grey spheres (integrating spheres).

Black: a lamp inside a closed black sphere; all emitted power is absorbed, each face taking
P · Ω / 4π (its solid angle at the lamp). Grey (reflectance R, depth D): every photon deposits
(1 - R) of what it carries at each of its D interactions, so the sphere absorbs exactly
P (1 - R^D) and P R^D is cut by depth; light after the first bounce is uniform per area on a
sphere, so face i absorbs (1 - R) P [Ω_i / 4π + (A_i / A) (R - R^D) / (1 - R)].
"""

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.geometry.triangles import triangle_areas_m2, triangle_solid_angle_sr
from greenflux.scenes.primitives import icosphere

from batch_statistics import chi2_bounds, max_abs_z_bound

P_W = 250.0


def sphere_scene(reflectance, lamp, subdivisions=3):
    scene = gf.Scene()
    v, f = icosphere(1.5, subdivisions, inward=True)
    scene.add_mesh("sphere", v, f, gf.Material("wall", reflectance=reflectance), per_face=True)
    scene.add_lamp(lamp)
    return scene, v[f]


def z_scores_ok(z, batches=32):
    """Student-t z-scores (batches - 1 degrees of freedom, as batch-means errors make them): the
    largest within its Bonferroni bound, Σ z² within its scaled chi-square interval, at 0.2 %."""
    n = len(z)
    assert np.abs(z).max() < max_abs_z_bound(n, batches, 0.002), np.abs(z).max()
    lo, hi = chi2_bounds(n, batches, 0.002)
    assert lo < float(np.sum(z * z)) < hi, (lo, float(np.sum(z * z)), hi)


@pytest.mark.parametrize("lamp", [gf.PointLamp((0.2, -0.1, 0.3), power=P_W),
                                  gf.SpotLamp((0.0, 0.0, 0.0), (1.0, 1.0, 0.0), 60.0, power=P_W)],
                         ids=["point", "spot"])
def test_black_sphere_absorbs_everything(gl, lamp):
    scene, tris = sphere_scene(0.0, lamp)
    res = gf.trace(scene, photons=300_000, seed=3, batches=32)
    assert res.ledger["escaped"] == 0.0
    assert res.ledger["absorbed"] == pytest.approx(P_W, rel=1e-12)
    assert res.ledger_residual() < 1e-12
    if isinstance(lamp, gf.PointLamp):
        truth = P_W * triangle_solid_angle_sr(tris, lamp.position) / (4 * np.pi)
        z = (res.total("sphere", per_face=True) - truth) / res.total_stderr("sphere", per_face=True)
        z_scores_ok(z)


@pytest.mark.parametrize("reflectance, depth", [(0.5, 12), (0.9, 40)])
def test_grey_sphere_is_an_integrating_sphere(gl, reflectance, depth):
    lamp = gf.PointLamp((0.0, 0.0, 0.0), power=P_W)
    scene, tris = sphere_scene(reflectance, lamp)
    res = gf.trace(scene, photons=150_000, seed=4, max_depth=depth, batches=32)
    R, D = reflectance, depth
    assert res.ledger["escaped"] == 0.0
    # Deterministic totals: only integer rounding (2^-32 of a photon per deposit) separates them from exact.
    assert res.ledger["absorbed"] == pytest.approx(P_W * (1 - R**D), rel=1e-7)
    assert res.ledger["cut_depth"] == pytest.approx(P_W * R**D, rel=1e-5, abs=1e-9)
    assert res.ledger_residual() < 1e-12
    area = triangle_areas_m2(tris)
    omega = triangle_solid_angle_sr(tris, lamp.position)
    truth = (1 - R) * P_W * (omega / (4 * np.pi) + area / area.sum() * (R - R**D) / (1 - R))
    got, err = res.total("sphere", per_face=True), res.total_stderr("sphere", per_face=True)
    z_scores_ok((got - truth) / err)
    # Per area: every face absorbs the same (within its error) once the direct part is removed.
    direct = (1 - R) * P_W * omega / (4 * np.pi)
    per_area = (got - direct) / area
    expected = P_W * (R - R**D) / area.sum()
    z_scores_ok((per_area - expected) / (err / area))
