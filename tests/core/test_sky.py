"""Sky radiance distributions (core/daylight/sky.py): normalisation to 1 W/m^2 of diffuse horizontal
irradiance, the overcast skies' shapes, and the clear sky's symmetry and circumsolar peak."""

import numpy as np
import pytest

from greenflux.core.errors import InputError
from greenflux.core.daylight.sky import (CIE_SKY_TYPES, SKY_MODELS, cie_relative_luminance,
                                sky_radiance)

SUN_AZIMUTH_RAD = 2.0   # off the grid's azimuths, so the check does not lean on alignment


def midpoint_irradiance(model, sun_zenith_rad, n):
    """Horizontal irradiance of the model, midpoint rule on an n x 2n (zenith, azimuth) grid."""
    zen = (np.arange(n) + 0.5) * (np.pi / 2) / n
    az = (np.arange(2 * n) + 0.5) * (2 * np.pi) / (2 * n)
    radiance = sky_radiance(model, zen[:, None], az[None, :], sun_zenith_rad, SUN_AZIMUTH_RAD)
    weights = (np.cos(zen) * np.sin(zen))[:, None] * (np.pi / 2 / n) * (np.pi / n)
    return float(np.sum(radiance * weights))


def irradiance(model, sun_zenith_rad):
    """Midpoint rule with one Richardson step (error O(h^4)), independent of the module's
    Gauss-Legendre normalisation."""
    coarse, fine = (midpoint_irradiance(model, sun_zenith_rad, n) for n in (200, 400))
    return (4.0 * fine - coarse) / 3.0


@pytest.mark.parametrize("model", SKY_MODELS)
def test_every_model_gives_unit_horizontal_irradiance(model):
    for sun_zenith_rad in (0.0, 0.6, 1.3, np.pi / 2):
        assert irradiance(model, sun_zenith_rad) == pytest.approx(1.0, abs=1e-6)


def test_uniform_and_overcast_closed_forms():
    zen = np.linspace(0.0, np.pi / 2, 7)
    np.testing.assert_allclose(sky_radiance("uniform", zen), 1 / np.pi, rtol=1e-15)
    np.testing.assert_allclose(sky_radiance("cie_type_5", zen, 0.0, 0.4, 1.0), 1 / np.pi,
                               rtol=1e-9)  # type 5 is the uniform sky
    # Moon & Spencer: (1 + 2 cos)/3 normalised by 7 pi / 9
    np.testing.assert_allclose(sky_radiance("cie_overcast", zen),
                               3 * (1 + 2 * np.cos(zen)) / (7 * np.pi), rtol=1e-15)
    zenith, horizon = sky_radiance("cie_overcast", np.array([0.0, np.pi / 2]))
    assert zenith / horizon == pytest.approx(3.0, rel=1e-14)


def test_cie_type_1_against_moon_and_spencer():
    """S 011 type 1 keeps the 3:1 zenith/horizon ratio (1 + 4 exp(-0.7) = 2.986) but its
    gradation is not (1 + 2 cos Z)/3: within 0.1 of it in L/Lz, not within 1e-3."""
    zen = np.linspace(0.0, np.pi / 2, 91)
    ratio = cie_relative_luminance(1, zen, 0.0, 0.5, 0.0)
    moon_spencer = (1 + 2 * np.cos(zen)) / 3
    assert ratio[0] / ratio[-1] == pytest.approx(1 + 4 * np.exp(-0.7), rel=1e-12)
    assert ratio[0] / ratio[-1] == pytest.approx(3.0, rel=0.005)
    assert np.max(np.abs(ratio - moon_spencer)) < 0.1
    assert np.max(np.abs(ratio - moon_spencer)) > 0.05
    # no dependence on the sun for types 1, 3 and 5
    np.testing.assert_array_equal(sky_radiance("cie_type_1", zen),
                                  sky_radiance("cie_type_1", zen, 0.0, 1.0, 3.0))


def test_relative_luminance_is_one_at_the_zenith():
    for sky_type in CIE_SKY_TYPES:
        assert cie_relative_luminance(sky_type, 0.0, 1.0, 0.7, 2.5) == pytest.approx(1.0,
                                                                                  rel=1e-14)


def test_clear_sky_is_symmetric_about_the_solar_meridian():
    rng = np.random.default_rng(7)
    zen = rng.uniform(0.0, np.pi / 2, 500)
    offset = rng.uniform(0.0, np.pi, 500)
    for model in ("cie_type_12", "cie_type_13", "cie_type_7"):
        left = sky_radiance(model, zen, SUN_AZIMUTH_RAD - offset, 0.8, SUN_AZIMUTH_RAD)
        right = sky_radiance(model, zen, SUN_AZIMUTH_RAD + offset, 0.8, SUN_AZIMUTH_RAD)
        np.testing.assert_allclose(left, right, rtol=1e-13)


def test_clear_sky_is_brightest_around_the_sun():
    zen = np.radians(np.linspace(0.0, 90.0, 181))
    az = np.radians(np.linspace(0.0, 359.5, 720))
    for sun_zenith_deg in (20.0, 45.0, 60.0):
        sun_zen = np.radians(sun_zenith_deg)
        radiance = sky_radiance("cie_type_12", zen[:, None], az[None, :], sun_zen, np.pi)
        i, j = np.unravel_index(np.argmax(radiance), radiance.shape)
        assert np.degrees(zen[i]) == pytest.approx(sun_zenith_deg, abs=1.0)
        assert np.degrees(az[j]) == pytest.approx(180.0, abs=1.0)
        # the darkest sky is about 90 deg from the sun, on the solar meridian's far side
        k, m = np.unravel_index(np.argmin(radiance), radiance.shape)
        assert abs((np.degrees(az[m]) + 180.0) % 360.0 - 180.0) <= 1.0


def test_below_the_horizon_is_dark():
    assert sky_radiance("uniform", 1.7) == 0.0
    assert sky_radiance("cie_type_12", np.pi / 2 + 0.01, 0.0, 0.5, 0.0) == 0.0


def test_bad_input_names_the_field():
    with pytest.raises(InputError, match="unknown sky model"):
        sky_radiance("perez", 0.1)
    with pytest.raises(InputError, match="sun_zenith_rad"):
        sky_radiance("cie_type_12", 0.1)
    with pytest.raises(InputError, match="sun_zenith_rad"):
        sky_radiance("cie_type_12", 0.1, 0.0, 1.7, 0.0)
    with pytest.raises(InputError, match="zenith_rad"):
        sky_radiance("uniform", np.nan)
    with pytest.raises(InputError, match="1..15"):
        cie_relative_luminance(16, 0.1, 0.0, 0.5, 0.0)
