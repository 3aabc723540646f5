"""Specular, glossy, Fresnel-cover and screen optics: analytic checks and energy closure."""

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.optics.cover import Cover, fresnel_interface_reflectance, screen, slab_reflectance_transmittance
from greenflux.core.geometry.triangles import triangle_solid_angle_sr
from greenflux.core.geometry.sensor import sensor_grid
from greenflux.gpu.sensor_direct import RELATIVE_FLOOR
from greenflux.scenes.primitives import grid_plane


def test_slab_formulas_against_closed_forms():
    n = 1.52
    r = ((n - 1) / (n + 1)) ** 2
    big_r, big_t = slab_reflectance_transmittance(1.0, n, 1.0)
    assert big_r == pytest.approx(2 * r / (1 + r), rel=1e-12)  # lossless slab, normal incidence
    assert big_t == pytest.approx((1 - r) / (1 + r), rel=1e-12)
    rs, rp, _ = fresnel_interface_reflectance(np.cos(np.radians(56.66)), n)  # Brewster: tan θB = n
    assert rp < 1e-6 and rs > 0.1
    r60, t60 = slab_reflectance_transmittance(0.5, n, 0.8)
    assert 0 < r60 < 1 and 0 < t60 < 0.8 and r60 + t60 < 1


def _tolerance(res, err, expected):
    """4 standard errors; with shadow rays (no noise at all in a uniform beam through a flat
    pane) plus their float32 rounding floor (gpu/sensor_direct.py RELATIVE_FLOOR)."""
    return 4 * err + (RELATIVE_FLOOR * abs(expected) if res.features["SENSOR_DIRECT_RAYS"] else 0.0)


@pytest.mark.parametrize("sensor_direct", ["photons", "shadow_rays"])
@pytest.mark.parametrize("theta_deg", [0.0, 60.0])
def test_glass_pane_reflects_and_transmits_as_fresnel(gl, theta_deg, sensor_direct):
    """A sun beam on a pane between two sensor grids: central cells see E cos θ R above and
    E cos θ T below (Fresnel slab), and the pane absorbs the rest; the beam below by photons or
    by shadow rays through the pane."""
    n, tau0, e_n = 1.52, 0.85, 500.0
    glass = Cover("glass", refractive_index=n, internal_transmittance=tau0)
    scene = gf.Scene()
    v, f = grid_plane(2.0, 2.0, 1, 1, z_m=1.0)
    scene.add_mesh("pane", v, f, glass)
    scene.add_sensor("above", *sensor_grid(2.0, 2.0, 5, 5, height_m=1.01, facing_up=False))
    scene.add_sensor("below", *sensor_grid(2.0, 2.0, 5, 5, height_m=0.99))
    t = np.radians(theta_deg)
    scene.add_lamp(gf.SunLamp((np.sin(t), 0.0, -np.cos(t)), e_n))
    res = gf.trace(scene, photons=300_000, seed=17, batches=16, sensor_direct=sensor_direct)
    centre = 12  # the middle cell of 5 × 5
    big_r, big_t = slab_reflectance_transmittance(np.cos(t), n, tau0)
    e_h = e_n * np.cos(t)
    for name, expected in (("above", big_r * e_h), ("below", big_t * e_h)):
        got = res.irradiance(name)[centre].sum()
        err = res.irradiance_stderr(name)[centre].sum()  # grey: one channel, buckets correlated fully
        assert abs(got - expected) < _tolerance(res, err, expected), (name, got, expected, err)
    assert res.ledger_residual() < 1e-12


def test_mirror_floor_images_the_lamp(gl):
    """A spot shining down on a mirror (specular 0.8) lights a black ceiling as its image below
    the floor would: per face 0.8 I Ω(image)."""
    scene = gf.Scene()
    v, f = grid_plane(6.0, 6.0, 1, 1, z_m=0.0)
    scene.add_mesh("mirror", v, f, gf.Material("mirror", reflectance=0.0, specular=0.8))
    cv, cf = grid_plane(6.0, 6.0, 6, 6, z_m=2.0)
    scene.add_mesh("ceiling", cv, cf[:, ::-1], gf.Material("black", reflectance=0.0), per_face=True)
    lamp = scene.add_lamp(gf.SpotLamp((0.1, 0.0, 1.0), (0, 0, -1), half_angle=40.0, power=100.0))
    res = gf.trace(scene, photons=300_000, seed=2, batches=16)
    image = lamp.position * np.array([1, 1, -1])
    tris = cv[cf]
    cos_v = (tris[..., 2] - image[2]) / np.linalg.norm(tris - image, axis=2)
    inside = np.all(cos_v >= lamp.cos_outer, axis=1)
    truth = 0.8 * 100.0 / (2 * np.pi * (1 - lamp.cos_outer)) * triangle_solid_angle_sr(tris, image)
    got, err = res.total("ceiling", per_face=True), res.total_stderr("ceiling", per_face=True)
    z = (got[inside] - truth[inside]) / err[inside]
    assert inside.sum() >= 10 and np.abs(z).max() < 4.0, np.round(z, 2)
    # 1 - 0.8 of everything, up to the absorptance 0.2 stored as float32 (0.20000000298)
    assert res.total("mirror") == pytest.approx(20.0, rel=2e-8)


@pytest.mark.parametrize("sensor_direct", ["photons", "shadow_rays"])
def test_screen_open_fraction_passes_the_beam(gl, sensor_direct):
    scene = gf.Scene()
    v, f = grid_plane(2.0, 2.0, 1, 1, z_m=1.0)
    scene.add_mesh("screen", v, f, screen("shade", open_fraction=0.3, strip_reflectance=0.0))
    scene.add_sensor("below", *sensor_grid(2.0, 2.0, 5, 5, height_m=0.99))
    scene.add_lamp(gf.SunLamp((0.0, 0.0, -1.0), 200.0))
    res = gf.trace(scene, photons=100_000, seed=3, sensor_direct=sensor_direct)
    got = res.irradiance("below")[12].sum()
    assert abs(got - 60.0) < _tolerance(res, res.irradiance_stderr("below")[12].sum(), 60.0)


def test_glossy_lobe_tends_to_the_mirror_and_energy_closes_per_bucket(gl):
    leafy = gf.Spectrum([300, 550, 800], [0.2, 0.5, 0.3])
    materials = [
        gf.Material("glossy", reflectance=0.2, specular=leafy, shininess=20.0),
        Cover("pe film", refractive_index=1.51, internal_transmittance=gf.Spectrum([300, 400, 800], [0.3, 0.95, 0.97]),
              haze=0.4),
        screen("energy screen", 0.1, strip_reflectance=0.6, strip_transmittance=0.2),
        gf.Material("film", reflectance=0.1, transmittance=0.2, direct_transmittance=0.6),
    ]
    scene = gf.Scene()
    for i, m in enumerate(materials):
        v, f = grid_plane(2.0, 2.0, 2, 2, z_m=0.5 * i)
        scene.add_mesh(m.name, v, f, m)
    v, f = grid_plane(8.0, 8.0, 1, 1, z_m=-1.0)
    scene.add_mesh("floor", v, f, gf.Material("floor", reflectance=0.5))
    scene.add_lamp(gf.PointLamp((0.3, 0.2, 3.0), power=50.0))
    res = gf.trace(scene, photons=60_000, seed=5, spectral="full", wavelengths=(300, 800, 25))
    ledger = res.ledger_spectral
    rest = sum(ledger[k] for k in ledger if k != "emitted")
    assert np.allclose(ledger["emitted"], rest, rtol=1e-12, atol=0)
    assert res.features["HAS_FRESNEL"] and res.features["HAS_GLOSSY"] and res.features["HAS_DIRECT_TRANSMISSION"]
    # A very tight lobe gives what a mirror gives.
    def mirror_case(shininess):
        s = gf.Scene()
        v, f = grid_plane(6.0, 6.0, 1, 1, z_m=0.0)
        s.add_mesh("m", v, f, gf.Material("m", reflectance=0.0, specular=0.9, shininess=shininess))
        cv, cf = grid_plane(6.0, 6.0, 3, 3, z_m=2.0)
        s.add_mesh("ceiling", cv, cf[:, ::-1], gf.Material("black", reflectance=0.0), per_face=True)
        s.add_lamp(gf.SpotLamp((0.0, 0.0, 1.0), (0, 0, -1), half_angle=30.0, power=10.0))
        return gf.trace(s, photons=100_000, seed=6)
    a, b = mirror_case(None), mirror_case(1e5)
    d = a.total("ceiling", per_face=True) - b.total("ceiling", per_face=True)
    sig = np.hypot(a.total_stderr("ceiling", per_face=True), b.total_stderr("ceiling", per_face=True))
    lit = sig > 0
    assert np.all(np.abs(d[lit]) < 4.5 * sig[lit])
    broad = mirror_case(1.0)  # a broad lobe spreads light to the outer ceiling faces
    assert broad.total("ceiling", per_face=True).min() > a.total("ceiling", per_face=True).min()


def test_material_checks_name_the_fields():
    with pytest.raises(gf.InputError, match="reflectance \\+ specular = 0.6 \\+ 0.5"):
        gf.Material("m", reflectance=0.6, specular=0.5)
    with pytest.raises(gf.InputError, match="shininess"):
        gf.Material("m", specular=0.5, shininess=-1)
    with pytest.raises(gf.InputError, match="refractive_index"):
        Cover("c", refractive_index=0.9)
    with pytest.raises(gf.InputError, match="haze"):
        Cover("c", haze=1.5)
    with pytest.raises(gf.InputError, match="open_fraction"):
        screen("s", 1.2, 0.5)


def test_cover_presets_give_their_stated_normal_transmittance():
    """Each preset's Fresnel slab at 550 nm gives the typical normal transmittance its comment states."""
    from greenflux.core.optics.cover_presets import cover_preset, cover_presets
    stated = {"float_glass_4mm": 0.90, "diffuse_glass_haze70": 0.91, "polycarbonate_4mm": 0.88, "pe_film_diffuse": 0.89}
    for name in cover_presets():
        m = cover_preset(name)
        optics = m.bucket_optics(gf.SpectralGrid(545, 555, 10))[0]
        assert np.all(optics.reshape(2, 2).sum(axis=1) <= 1.0)
        if name in stated:
            assert optics[1] == pytest.approx(stated[name], abs=0.015), name
    assert cover_preset("polycarbonate_4mm").bucket_optics(gf.SpectralGrid(300, 380, 10))[:, 1].max() < 1e-6
    with pytest.raises(gf.InputError, match="unknown cover preset"):
        cover_preset("acrylic")
