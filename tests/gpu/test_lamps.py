"""Sun and area lamps against analytic or independently integrated irradiance, photon-flux output."""

import numpy as np
import pytest
from scipy import stats

import greenflux as gf
from greenflux.core.geometry.triangles import triangle_areas_m2, triangle_midpoint_rule
from greenflux.core.spectra.units import spectrum_watts_per_umol_s
from greenflux.scenes.primitives import grid_plane


def z_ok(got, err, truth):
    z = (got - truth) / err
    n = len(z)
    assert np.abs(z).max() < stats.norm.isf(0.001 / (2 * n)), np.round(z, 2)
    assert stats.chi2.ppf(0.001, n) < float(np.sum(z * z)) < stats.chi2.ppf(0.999, n)


def test_sun_delivers_irradiance_times_projected_area(gl):
    """A tilted plane under an oblique sun: each face absorbs E · A · cos θ; the footprint covers
    the plane exactly, so nothing else is emitted than what the scene's box intercepts."""
    scene = gf.Scene()
    v, f = grid_plane(4.0, 3.0, 4, 3)
    tilt = np.radians(20.0)
    v = v @ np.array([[1, 0, 0], [0, np.cos(tilt), -np.sin(tilt)], [0, np.sin(tilt), np.cos(tilt)]]).T
    scene.add_mesh("roof", v, f, gf.Material("black", reflectance=0.0), per_face=True)
    sun_dir = np.array([0.3, -0.4, -1.0]) / np.linalg.norm([0.3, -0.4, -1.0])
    scene.add_lamp(gf.SunLamp(sun_dir, irradiance=800.0))
    res = gf.trace(scene, photons=200_000, seed=5, batches=32)
    tris = v[f]
    normal = np.cross(tris[0, 1] - tris[0, 0], tris[0, 2] - tris[0, 0])
    cos_theta = abs(normal @ sun_dir) / np.linalg.norm(normal)
    truth = 800.0 * triangle_areas_m2(tris) * cos_theta
    z_ok(res.total("roof", per_face=True), res.total_stderr("roof", per_face=True), truth)
    # Emitted = irradiance × footprint area normal to the beam, and that is all the sun's power.
    assert res.ledger["emitted"] == pytest.approx(scene.lamps[0].total_power_w(res.grid, scene.bounds()), rel=1e-12)


@pytest.mark.parametrize("lamp", [
    gf.AreaLamp((0.2, 0.0, 1.2), (0.0, 0.0, -1.0), power=400.0, size=(1.0, 0.5), up=(1.0, 1.0, 0.0)),
    gf.AreaLamp((0.0, -0.3, 1.0), (0.1, 0.0, -1.0), power=400.0, radius=0.4),
], ids=["rect", "disc"])
def test_area_lamp_irradiance_matches_lambertian_integral(gl, lamp):
    """Each face absorbs (P / π A) ∫∫ cos θs cos θr / r² dAs dAr; the double integral is taken with
    a centroid rule over the lamp (a disc as a 256-triangle fan, 4e-4 short of its area: far below
    the ~1 % Monte Carlo error per face) and over the face."""
    scene = gf.Scene()
    v, f = grid_plane(4.0, 4.0, 4, 4)
    scene.add_mesh("bench", v, f, gf.Material("black", reflectance=0.0), per_face=True)
    scene.add_lamp(lamp)
    res = gf.trace(scene, photons=300_000, seed=6, batches=32)
    _, origin, axis, u, vv, _ = lamp.emitter(None)
    if lamp.kind == "disc":  # disc: fan of 256 thin triangles
        a = np.linspace(0, 2 * np.pi, 257)
        rim = origin + np.outer(np.cos(a), u) + np.outer(np.sin(a), vv)
        src = np.stack([np.repeat(origin[None], 256, 0), rim[:-1], rim[1:]], axis=1)
    else:
        c = [origin, origin + u, origin + u + vv, origin + vv]
        src = np.array([[c[0], c[1], c[2]], [c[0], c[2], c[3]]])
    radiance = lamp.total_power_w(res.grid) / (np.pi * lamp.area_m2)
    def points(tris, n):
        ab = triangle_midpoint_rule(n)
        p = tris[:, None, 0] + ab[None, :, :1] * (tris[:, None, 1] - tris[:, None, 0]) \
            + ab[None, :, 1:] * (tris[:, None, 2] - tris[:, None, 0])
        w = triangle_areas_m2(tris)[:, None] / len(ab) * np.ones(p.shape[:2])
        return p.reshape(-1, 3), w.reshape(-1)
    ps, ws = points(src, 2 if lamp.kind == "disc" else 24)  # ~1000 points on the lamp
    truth = []
    for tri in v[f]:
        pr, wr = points(tri[None], 10)
        d = pr[:, None, :] - ps[None, :, :]
        r2 = np.einsum("ijk,ijk->ij", d, d)
        cos_s = np.clip(d @ axis, 0, None) / np.sqrt(r2)
        cos_r = np.clip(-d[..., 2], 0, None) / np.sqrt(r2)
        truth.append(radiance * np.sum(wr[:, None] * ws[None, :] * cos_s * cos_r / r2))
    z_ok(res.total("bench", per_face=True), res.total_stderr("bench", per_face=True), np.array(truth))


def test_photon_flux_output_converts_with_exact_constants(gl):
    spd = gf.Spectrum([400.0, 500.0, 700.0], [0.2, 1.0, 0.6], name="led")
    lamp = gf.PointLamp((0, 0, 0.5), photon_flux_umol_s=1000.0, spectrum=spd)
    scene = gf.Scene()
    v, f = grid_plane(1.0, 1.0, 1, 1)
    scene.add_mesh("floor", v, f, gf.Material("black", reflectance=0.0))
    scene.add_lamp(lamp)
    res = gf.trace(scene, photons=2_000, seed=1, wavelengths=(400, 700, 5))
    assert res.ledger["emitted"] == pytest.approx(1000.0 * spectrum_watts_per_umol_s(spd), rel=1e-12)
    # Counted back in photons per bucket (at bucket centres) the lamp emits 1000 µmol/s to 1e-4.
    from greenflux.core.spectra.units import umol_per_joule
    photons = np.sum(res.ledger_spectral["emitted"] * umol_per_joule(res.wavelengths))
    assert photons == pytest.approx(1000.0, rel=1e-4)


def test_elliptical_area_lamp_emits_its_power_with_the_right_shape(gl):
    lamp = gf.AreaLamp((0.0, 0.0, 0.01), (0.0, 0.0, -1.0), power=50.0, radius=(0.6, 0.2), up=(0.0, 1.0, 0.0))
    assert lamp.area_m2 == pytest.approx(np.pi * 0.12)
    scene = gf.Scene()
    v, f = grid_plane(2.0, 2.0, 2, 2)  # quadrants; the lamp 1 cm above: almost all power lands under it
    scene.add_mesh("floor", v, f, gf.Material("black", reflectance=0.0), per_face=True)
    scene.add_lamp(lamp)
    res = gf.trace(scene, photons=50_000, seed=8)
    assert res.ledger["emitted"] == pytest.approx(50.0, rel=1e-12)
    _, _, _, u, vv, _ = lamp.emitter(None)
    assert np.linalg.norm(u) == pytest.approx(0.6) and np.linalg.norm(vv) == pytest.approx(0.2)
    assert abs(u[0]) == pytest.approx(0.6)  # rx along the width edge (x here)


def test_absorbed_photon_flux_counts_the_lamp_photons(gl):
    """A 1000 µmol/s lamp (narrow band at 655-665 nm) inside a closed black sphere: the photons
    absorbed (res.absorbed_umol_s, bucket-centre photon energies) add up to the lamp's photon flux."""
    from greenflux.scenes.primitives import icosphere
    spd = gf.Spectrum([655.0, 665.0], [1.0, 1.0], name="red LED band")
    scene = gf.Scene()
    v, f = icosphere(1.0, 2, inward=True)
    scene.add_mesh("sphere", v, f, gf.Material("black", reflectance=0.0))
    scene.add_lamp(gf.PointLamp((0, 0, 0), photon_flux_umol_s=1000.0, spectrum=spd))
    res = gf.trace(scene, photons=5_000, seed=2, wavelengths=(600, 700, 1))
    # Within each 1 nm bucket the photon energy varies by ±0.08 %, symmetric about the centre.
    assert res.absorbed_umol_s("sphere").sum() == pytest.approx(1000.0, rel=1e-6)
