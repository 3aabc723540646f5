"""Scattering directions on the GPU path, tested as samplers are (Mitsuba's chi2 approach): a
narrow spot lights a 4 mm patch at the centre of a black per-face dome of radius 1 m, and the
power each face absorbs, against the patch's direction density integrated over the face's solid
angle, gives a chi-square with the engine's own per-face standard errors. Each test also scores
the same data against the density a plausible bug would draw and requires a clear rejection.

Emission is unstratified (stratified=False) so that faces are independent (multinomial but for
the fixed total); with stratification every face would share each batch's Sobol' shift.
"""

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.optics.cover import Cover, slab_reflectance_transmittance
from batch_statistics import chi2_bounds, chi2_statistic
from scattering_scenes import (cosine_density, dome, face_probabilities,
                               patch_scene, phong_density, sin2_power_density, uniform_hemisphere_density)

BATCHES = 50
ALPHA = 1e-4  # per two-sided chi-square of a right model; 4 in this module (Bonferroni: 4e-4 in all)
GRID = (400, 700, 100)  # grey materials: the buckets add nothing
UP, DOWN = (0.0, 0.0, 1.0), (0.0, 0.0, -1.0)
# Rings of equal Lambertian share (sin²θ in steps of 1/6), 8 sectors: 88 faces of 1.1 % each.
LAMBERT_RINGS = np.sqrt(1.0 - np.arange(7) / 6.0)


def trace(scene, photons, seed):
    return gf.trace(scene, photons=photons, seed=seed, batches=BATCHES, stratified=False, wavelengths=GRID)


def faces(res, name):
    return res.total(name, per_face=True), res.total_stderr(name, per_face=True)


def judge(measured, stderr, expected, wrong):
    """Assert the right model fits within the chi-square interval and each ``wrong`` (name →
    expected powers) lies far above it; returns the chi-square values for the message."""
    lo, hi = chi2_bounds(len(measured), BATCHES, ALPHA)
    right = chi2_statistic(measured, stderr, expected)
    scores = {name: chi2_statistic(measured, stderr, e) for name, e in wrong.items()}
    assert lo < right < hi, (right, lo, hi)
    for name, score in scores.items():
        assert score > hi, (name, score, hi)
    return right, scores


def test_diffuse_reflection_is_cosine_weighted(gl):
    """A white Lambertian patch: each face gets P ∫ cos θ / π dΩ.

    400k photons, 88 faces: ~4,500 photons a face, relative standard error ~1.5 %. A uniform
    hemisphere draw moves the ring shares from 1/6 each to 0.09 (polar ring) .. 0.41 (horizon);
    u1 -> u1^1.2 moves the polar ring's share from 16.7 % to 22.5 %, a 35 % effect, ~20
    standard errors on each of its faces. Measured (seed 21): chi-square 82 against the
    interval (46, 158); 11,700 against u^1.2 and 216,000 against the uniform hemisphere."""
    v, f = dome(LAMBERT_RINGS, 8)
    tris = v[f]
    res = trace(patch_scene(gf.Material("white", reflectance=1.0), {"dome": (v, f)}), 400_000, seed=21)
    measured, stderr = faces(res, "dome")
    assert measured.sum() == pytest.approx(1.0, abs=1e-9)  # integer tallies: all of the 1 W, exactly
    judge(measured, stderr, face_probabilities(tris, cosine_density),
          {"u^1.2": face_probabilities(tris, sin2_power_density(1.2)),
           "uniform": face_probabilities(tris, uniform_hemisphere_density)})


def test_diffuse_transmission_is_cosine_weighted_on_the_far_side(gl):
    """A patch reflecting 30 % and transmitting 70 %, both diffusely, between two domes: the
    upper faces get 0.3 P ∫ cos θ / π dΩ, the lower 0.7 P ∫ cos θ' / π dΩ about -z.

    400k photons over 176 faces: ~1,600 a face above (2.5 % error), ~3,200 below (1.8 %). The
    planted u^1.2 draw shifts the polar rings by 35 %; a wrong R/T split by 10 % moves every
    face by 4-6 standard errors. Measured (seed 22): 178 against (115, 273); u^1.2 12,100,
    uniform 227,000, R/T 0.35/0.65 5,200."""
    up_v, up_f = dome(LAMBERT_RINGS, 8)
    down_v, down_f = dome(LAMBERT_RINGS, 8, below=True)
    material = gf.Material("diffuser", reflectance=0.3, transmittance=0.7)
    res = trace(patch_scene(material, {"up": (up_v, up_f), "down": (down_v, down_f)}), 400_000, seed=22)
    up, up_err = faces(res, "up")
    down, down_err = faces(res, "down")
    measured, stderr = np.concatenate([up, down]), np.concatenate([up_err, down_err])
    assert measured.sum() == pytest.approx(1.0, abs=1e-9)

    def expected(density_about):
        return np.concatenate([0.3 * face_probabilities(up_v[up_f], lambda d: density_about(d, UP)),
                               0.7 * face_probabilities(down_v[down_f], lambda d: density_about(d, DOWN))])

    judge(measured, stderr, expected(cosine_density),
          {"u^1.2": expected(lambda d, axis: sin2_power_density(1.2, axis)(d)),
           "uniform": expected(uniform_hemisphere_density),
           "R/T 0.35/0.65": np.concatenate([0.35 / 0.3 * expected(cosine_density)[:len(up)],
                                            0.65 / 0.7 * expected(cosine_density)[len(up):]])})


@pytest.mark.parametrize("shininess", [3.0, 30.0])
def test_phong_lobe_density(gl, shininess):
    """A Phong patch (specular 1, exponent n) lit along its normal: the lobe about the mirror
    direction (+z) is (n + 1) / (2π) cos^n θ, wholly above the surface, so no draw is rejected.

    Rings of equal lobe share (cos^(n+1) θ in steps of 1/6), 8 sectors, 88 faces; 400k
    photons, ~1.5 % a face. The planted 1/(n+1) -> 1/(n+2) draws cos^(n+1): at n = 3 the
    ring shares move by +22 % (pole) .. -36 % (outer ring), at n = 30 by +3 % .. -6 % (the outer
    ring's 16 faces ~4 standard errors each). Measured (seed 23): 81 (n = 3) and 89 (n = 30)
    against (46, 158); the wrong normalisation 14,800 and 412."""
    rings = (1.0 - np.arange(7) / 6.0) ** (1.0 / (shininess + 1.0))
    v, f = dome(rings, 8)
    tris = v[f]
    material = gf.Material("glossy", reflectance=0.0, specular=1.0, shininess=shininess)
    res = trace(patch_scene(material, {"dome": (v, f)}), 400_000, seed=23)
    measured, stderr = faces(res, "dome")
    assert measured.sum() == pytest.approx(1.0, abs=1e-9)
    judge(measured, stderr, face_probabilities(tris, phong_density(shininess)),
          {"1/(n+2)": face_probabilities(tris, phong_density(shininess + 1.0)),
           "lambert": face_probabilities(tris, cosine_density)})


def test_fresnel_pane_splits_reflection_and_transmission(gl):
    """A clear pane (n = 1.52, τ0 = 0.9) lit at 60°: the upper dome absorbs the slab's R, the
    lower its T, the patch the rest (core/optics/cover.py formulas). 200k photons; R = 0.142 has a
    standard error of ~0.0008 (binomial), so the 4σ band is ±0.003: the normal-incidence
    shares (R = 0.074) would be off by ~90 σ."""
    n, tau0, theta = 1.52, 0.9, np.radians(60.0)
    phi = np.radians(22.5)  # the middle of a sector, clear of the ring's vertex lines
    d = (np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), -np.cos(theta))
    up = dome(LAMBERT_RINGS, 8)
    down = dome(LAMBERT_RINGS, 8, below=True)
    res = trace(patch_scene(Cover("glass", refractive_index=n, internal_transmittance=tau0),
                            {"up": up, "down": down}, spot_direction=d), 200_000, seed=24)
    big_r, big_t = slab_reflectance_transmittance(np.cos(theta), n, tau0)
    for name, expected in (("up", big_r), ("down", big_t), ("patch", 1.0 - big_r - big_t)):
        got, err = res.total(name), res.total_stderr(name)
        assert abs(got - expected) < 4 * err, (name, got, expected, err)
    # Specular reflection and direct transmission (haze 0): all of each dome's power lies in the
    # faces seen within 2° of the mirror or the straight-on direction (the spot is 1° wide).
    for name, direction in (("up", (d[0], d[1], -d[2])), ("down", d)):
        v, f = up if name == "up" else down
        near = faces_towards(v[f], direction, 2.0)
        per_face = res.total(name, per_face=True)
        assert 0 < len(near) <= 6
        assert per_face[near].sum() == pytest.approx(per_face.sum(), rel=1e-12)


def faces_towards(triangles, direction, cone_deg):
    """Indices of the faces whose solid angle (from the origin) meets a cone of ``cone_deg``
    about ``direction``: the faces holding any of a ring of directions on the cone or its axis."""
    axis = np.asarray(direction, dtype=np.float64)
    t = np.cross(axis, (0.0, 1.0, 0.0) if abs(axis[1]) < 0.9 else (1.0, 0.0, 0.0))
    t /= np.linalg.norm(t)
    s = np.cross(axis, t)
    a = np.radians(cone_deg)
    phi = np.linspace(0.0, 2 * np.pi, 72, endpoint=False)
    dirs = np.vstack([axis, np.cos(a) * axis + np.sin(a) * (np.outer(np.cos(phi), t) + np.outer(np.sin(phi), s))])
    v0, v1, v2 = (triangles[:, k] for k in range(3))
    sides = np.stack([np.cross(v0, v1), np.cross(v1, v2), np.cross(v2, v0)]) @ dirs.T  # (3, faces, dirs)
    inside = np.all(sides >= 0, axis=0) | np.all(sides <= 0, axis=0)
    inside &= (triangles.mean(axis=1) @ dirs.T) > 0  # the face, not its antipode
    return np.flatnonzero(inside.any(axis=1))
