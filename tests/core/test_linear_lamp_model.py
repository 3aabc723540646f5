"""LinearLamp's intensity model (core/light/linear_lamp.py), without a GPU: it emits its stated
power, the cosine line is the Lambertian strip, a profile from 0° is mirrored, bad input is named."""

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.errors import InputError
from greenflux.core.light.linear_lamp import TransverseProfile
from greenflux.core.spectra.units import spectrum_watts_per_umol_s

GRID = gf.SpectralGrid(400, 700, 100)
BAR = ([-150.0, -90.0, -30.0, 0.0, 40.0, 80.0, 120.0], [0.0, 0.3, 1.0, 1.4, 0.9, 0.5, 0.0])


def sphere_integral(lamp, n=1200):
    """∫ I dω over world directions (midpoint rule in polar angle and azimuth about +z)."""
    theta = (np.arange(n) + 0.5) * np.pi / n
    phi = (np.arange(2 * n) + 0.5) * np.pi / n
    tt, pp = np.meshgrid(theta, phi, indexing="ij")
    d = np.stack([np.sin(tt) * np.cos(pp), np.sin(tt) * np.sin(pp), np.cos(tt)], axis=-1)
    return float(np.sum(lamp.intensity_w_sr(d, GRID) * np.sin(tt)) * (np.pi / n) ** 2)


@pytest.mark.parametrize("distribution", ["cosine", BAR, ([0.0, 90.0, 180.0], [1.0, 1.0, 1.0])],
                         ids=["cosine", "bar", "bare tube"])
def test_intensity_integrates_to_the_power(distribution):
    lamp = gf.LinearLamp((0, 0, 1), (1.0, 0.3, -0.2), 1.2, power=40.0, normal=(0.1, 0.0, -1.0),
                         distribution=distribution)
    assert sphere_integral(lamp) == pytest.approx(40.0, rel=2e-5)


def test_cosine_line_is_a_lambertian_strip():
    lamp = gf.LinearLamp((0, 0, 1), (0.0, 1.0, 1.0), 0.8, power=30.0, normal=(0.0, 0.0, -1.0))
    assert abs(lamp.normal @ lamp.axis) < 1e-15 and np.linalg.norm(lamp.normal) == pytest.approx(1.0)
    d = np.random.default_rng(3).normal(size=(1000, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    strip = 30.0 / np.pi * np.clip(d @ lamp.normal, 0.0, None)
    assert np.allclose(lamp.intensity_w_sr(d, GRID), strip, rtol=1e-12, atol=1e-12)


def test_profile_from_zero_is_symmetric_and_packed_for_the_shader():
    p = TransverseProfile([0.0, 30.0, 90.0], [2.0, 1.0, 0.0])
    assert list(p.angles_deg) == [-90.0, -30.0, 0.0, 30.0, 90.0]
    assert p.value(np.radians(-30.0)) == p.value(np.radians(30.0)) == 1.0
    assert p.value(np.radians(100.0)) == 0.0
    packed = p.packed()
    n = p.shape[0]
    assert p.shape == (5, 1) and packed.dtype == np.float32 and len(packed) == (n - 1) + 2 * n
    assert packed[n - 2] == 1.0 and np.all(np.diff(packed[: n - 1]) >= 0)
    assert p.integral() == pytest.approx(2 * (np.radians(30) * 1.5 + np.radians(60) * 0.5))


def test_photon_flux_output_and_emitter_record():
    spd = gf.Spectrum([400.0, 700.0], [1.0, 1.0], name="flat")
    lamp = gf.LinearLamp((1.0, 2.0, 3.0), (0.0, 0.0, 2.0), 1.5, photon_flux_umol_s=100.0, normal=(1.0, 0.0, 0.0),
                         spectrum=spd, distribution=BAR)
    assert lamp.total_power_w(GRID) == pytest.approx(100.0 * spectrum_watts_per_umol_s(spd), rel=1e-12)
    kind, origin, normal, segment, binormal, _ = lamp.emitter(None)
    assert kind == "linear" and np.allclose(origin, (1.0, 2.0, 2.25)) and np.allclose(segment, (0, 0, 1.5))
    assert np.allclose(normal, (1, 0, 0)) and np.allclose(binormal, np.cross((0, 0, 1), (1, 0, 0)))
    assert lamp.direction_table(None) is lamp.profile


@pytest.mark.parametrize("kwargs, message", [
    ({"normal": (3.0, 0.0, 0.0)}, "normal must not be parallel to axis"),
    ({"distribution": "lambert"}, "distribution must be 'cosine'"),
    ({"distribution": ([0.0, 200.0], [1.0, 1.0])}, "within -180..180"),
    ({"distribution": ([0.0, 90.0], [0.0, 0.0])}, "emits nothing"),
    ({"distribution": ([0.0, 90.0], [1.0, -1.0])}, ">= 0"),
    ({"distribution": 5}, "distribution must be 'cosine'"),
])
def test_bad_input_is_named(kwargs, message):
    with pytest.raises(InputError, match=message):
        gf.LinearLamp((0, 0, 1), (1, 0, 0), 1.0, power=1.0, **kwargs)
    with pytest.raises(InputError, match="length_m"):
        gf.LinearLamp((0, 0, 1), (1, 0, 0), 0.0, power=1.0)
