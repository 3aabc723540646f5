"""Sensors' direct light by shadow rays (gpu/sensor_direct.py): the analytic irradiance of a
point lamp; the same mean as photons alone for every lamp kind, under occluders, translucent
leaves and a cover, grey and spectral; suspended photons keep the split; the errors it saves."""

from pathlib import Path

import numpy as np
import pytest
from scipy import stats

import greenflux as gf
from greenflux.core.geometry.sensor import sensor_grid
from greenflux.scenes.primitives import box, grid_plane
from test_sensors import point_lamp_over_black_floor

PRESETS = Path(__file__).resolve().parents[2] / "presets" / "lamps"


def test_point_lamp_cells_match_the_analytic_irradiance(gl):
    """Direct light only (black floor): each cell's flux is I Ω of its two triangles; shadow rays
    find it with errors far below the photons' at the same photon count, and a cell facing away
    sees nothing."""
    scene, _, _, _, _, truth = point_lamp_over_black_floor(8)
    scene.add_sensor("down", *sensor_grid(4.0, 4.0, 8, 8, height_m=0.6, facing_up=False))
    runs = {mode: gf.trace(scene, photons=200_000, seed=9, batches=32, sensor_direct=mode)
            for mode in ("photons", "shadow_rays")}
    for res in runs.values():
        z = (res.irradiance("up").sum(axis=1) - truth) / res.irradiance_stderr("up").sum(axis=1)
        assert np.abs(z).max() < stats.norm.isf(0.001 / 128)
        assert np.all(res.irradiance("down") == 0.0)
    rel = {m: np.median(r.irradiance_stderr("up").sum(axis=1) / truth) for m, r in runs.items()}
    assert rel["shadow_rays"] < 0.2 * rel["photons"]  # 0.0004 against 0.013 here
    assert runs["shadow_rays"].features["SENSOR_DIRECT_RAYS"] and not runs["photons"].features["SENSOR_DIRECT_RAYS"]


def compartment(lamp, spectral=False):
    """A floor (R 0.3), an opaque block, a translucent leaf and a hazy glass pane over part of a
    4 × 4 sensor grid and a two-sided one: direct light occluded, filtered and not, plus the
    indirect light of every surface. ``spectral``: a leaf with a reflectance spectrum."""
    scene = gf.Scene()
    v, f = grid_plane(6.0, 6.0, 2, 2, z_m=0.0)
    scene.add_mesh("floor", v, f, gf.Material("floor", reflectance=0.3))
    bv, bf = box((0.6, 0.6, 0.3), centre=(-0.6, -0.6, 1.2))
    scene.add_mesh("block", bv, bf, gf.Material("black", reflectance=0.0))
    reflectance = gf.Spectrum([300, 550, 800], [0.1, 0.4, 0.5]) if spectral else 0.1
    lv, lf = grid_plane(0.8, 0.8, 1, 1, z_m=1.0, centre=(0.6, -0.5))
    scene.add_mesh("leaf", lv, lf, gf.Material("leaf", reflectance=reflectance, transmittance=0.4))
    cv, cf = grid_plane(1.0, 1.0, 1, 1, z_m=1.3, centre=(0.3, 0.6))
    scene.add_mesh("pane", cv, cf, gf.Cover("glass", 1.52, 0.95, haze=0.3))
    scene.add_sensor("bench", *sensor_grid(3.0, 3.0, 4, 4, height_m=0.4))
    scene.add_sensor("meter", *sensor_grid(0.5, 0.5, 1, 1, height_m=0.7, centre=(0.6, -0.5)))
    scene.add_lamp(lamp)
    return scene


def _ies_preset():
    return gf.read_photometry(PRESETS / "led_red_blue_toplight" / "led_red_blue_toplight.ies")


LAMPS = {
    "point": lambda: gf.PointLamp((0.2, 0.1, 2.0), power=100.0),
    "spot": lambda: gf.SpotLamp((0.0, 0.0, 2.0), (0.1, 0.0, -1.0), 40.0, power=100.0, soft_edge=10.0),
    "rect": lambda: gf.AreaLamp((0.1, 0.0, 2.0), size=(0.6, 0.3), power=100.0),
    "disc": lambda: gf.AreaLamp((0.0, 0.2, 2.0), radius=(0.4, 0.2), power=100.0),
    "sun": lambda: gf.SunLamp((0.3, -0.2, -1.0), irradiance=500.0),
    "sky": lambda: gf.SkyLamp("cie_overcast", 100.0),
    "photometric": lambda: gf.PhotometricLamp(_ies_preset(), (0.0, 0.0, 2.0), power=100.0),
    "linear": lambda: gf.LinearLamp((0.0, 0.0, 2.0), (1.0, 0.0, 0.0), 1.2, power=100.0,
                                    distribution=([0.0, 30.0, 60.0, 90.0], [1.0, 0.9, 0.5, 0.1])),
    "linear_cosine": lambda: gf.LinearLamp((0.0, 0.3, 2.0), (0.0, 1.0, 0.0), 0.8, power=100.0),
}


def _z(a, b, name, per_face=True):
    """(difference in standard errors of the difference, per cell, summed over buckets) of two runs."""
    da = a.irradiance(name, per_face).sum(axis=-1) - b.irradiance(name, per_face).sum(axis=-1)
    se = np.hypot(a.irradiance_stderr(name, per_face).sum(axis=-1), b.irradiance_stderr(name, per_face).sum(axis=-1))
    return np.atleast_1d(da / se)


@pytest.mark.parametrize("kind", sorted(LAMPS))
def test_shadow_rays_have_the_photons_mean_for_every_lamp_kind(gl, kind):
    """Unbiased: photons alone and photons' indirect plus shadow rays' direct light agree per
    cell within their errors, with occluders, a translucent leaf and a glass pane in the way;
    what objects absorb is the same to the bit (the photons are the same)."""
    scene = compartment(LAMPS[kind]())
    photons = gf.trace(scene, photons=600_000, seed=3, batches=24)
    rays = gf.trace(scene, photons=150_000, seed=4, batches=24, sensor_direct="shadow_rays")
    cells = 16 + 1
    z = np.concatenate([_z(photons, rays, "bench"), _z(photons, rays, "meter")])
    lit = np.concatenate([photons.irradiance("bench").sum(axis=1), photons.irradiance("meter").sum(axis=1)]) > 0
    assert lit.sum() >= 4, "the scene must light the sensors"
    # Batch-means errors from 24 batches: the difference is Student-t with ~46 dof (Welch).
    assert np.abs(z[lit]).max() < stats.t.isf(0.001 / cells, 40)
    assert np.all(rays.irradiance("bench")[~lit[:16]] == 0.0)
    assert abs(_z(photons, rays, "bench", per_face=False)[0]) < stats.t.isf(0.0005, 40)
    same_photons = gf.trace(scene, photons=150_000, seed=4, batches=24)
    assert np.array_equal(same_photons.absorbed("floor", per_face=False), rays.absorbed("floor", per_face=False))


@pytest.mark.parametrize("spectral", ["full", "sampled"])
def test_shadow_rays_are_unbiased_with_spectra(gl, spectral):
    """A leaf with a reflectance spectrum and a spectral lamp: per cell and bucket band, full and
    sampled spectra (the shadow rays' units per channel follow the photons' per strategy)."""
    scene = compartment(gf.PointLamp((0.2, 0.1, 2.0), power=100.0, spectrum=gf.Spectrum([400, 450, 500, 600, 660, 720], [0.0, 1.0, 0.1, 0.2, 2.0, 0.0])), spectral=True)
    photons = gf.trace(scene, photons=400_000, seed=5, batches=20, spectral=spectral)
    rays = gf.trace(scene, photons=100_000, seed=6, batches=20, sensor_direct="shadow_rays", spectral=spectral)
    assert rays.spectral_strategy == spectral
    z = _z(photons, rays, "bench")
    lit = photons.irradiance("bench").sum(axis=1) > 0
    assert np.abs(z[lit]).max() < stats.t.isf(0.001 / 16, 34)
    # the spectrum of the whole bench in five bands of buckets
    bands = np.array_split(np.arange(photons.grid.n_buckets), 5)
    for band in bands:
        a = photons.irradiance("bench", per_face=False)[band].sum()
        b = rays.irradiance("bench", per_face=False)[band].sum()
        se = np.hypot(photons.irradiance_stderr("bench", per_face=False)[band].sum(),
                      rays.irradiance_stderr("bench", per_face=False)[band].sum())
        if a > 0:
            assert abs(a - b) < stats.t.isf(0.001 / 5, 34) * se


def test_suspended_photons_keep_the_direct_split(gl, monkeypatch):
    """Photons suspended and resumed (gpu/photon_resume.py) carry the 'still direct' flag: the
    sensors read the same to the bit as without suspension."""
    scene = compartment(LAMPS["point"]())
    plain = gf.trace(scene, photons=40_000, seed=2, sensor_direct="shadow_rays")
    monkeypatch.setenv("GREENFLUX_RESUME_SEGMENTS", "1")
    resumed = gf.trace(scene, photons=40_000, seed=2, sensor_direct="shadow_rays")
    assert resumed.features["RESUME_SEGMENTS"] == 1
    assert np.array_equal(plain.incident_w("bench"), resumed.incident_w("bench"))


def test_shadow_rays_need_no_sensors_and_refuse_bad_points(gl):
    scene = gf.Scene()
    v, f = grid_plane(2.0, 2.0, 1, 1)
    scene.add_mesh("floor", v, f, gf.Material("grey", reflectance=0.5))
    scene.add_lamp(gf.PointLamp((0, 0, 1), power=1.0))
    res = gf.trace(scene, photons=10_000, sensor_direct="shadow_rays")  # nothing to do: photons only
    assert not res.features["SENSOR_DIRECT_RAYS"]
    with pytest.raises(gf.InputError, match="sensor_direct"):
        gf.trace(scene, photons=10_000, sensor_direct="rays")
    with pytest.raises(gf.InputError, match="sensor_points"):
        gf.trace(scene, photons=10_000, sensor_points=0)
