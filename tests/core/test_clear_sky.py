"""Bird & Hulstrom clear sky (core/daylight/clear_sky.py) against pvlib's implementation."""

import warnings

import numpy as np
import pytest

from greenflux.core.daylight.clear_sky import (ClearSkyIrradiance, bird_clear_sky,
                                      kasten_relative_airmass)
from greenflux.core.errors import InputError

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import pvlib

ZENITHS_DEG = np.array([0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0])

CASES = [
    dict(),  # the defaults
    dict(pressure_hpa=840.0, ozone_cm=0.25, precipitable_water_cm=0.5, aod_380nm=0.3,
         aod_500nm=0.2, albedo=0.1, forward_scattering=0.82),
    dict(pressure_hpa=1020.0, ozone_cm=0.4, precipitable_water_cm=4.0, aod_380nm=0.05,
         aod_500nm=0.03, albedo=0.6, solar_constant_w_m2=1367.0, earth_sun_distance_au=0.9833),
]


def pvlib_bird(zenith_deg, pressure_hpa=1013.25, ozone_cm=0.3, precipitable_water_cm=1.5,
               aod_380nm=0.15, aod_500nm=0.1, albedo=0.2, forward_scattering=0.85,
               solar_constant_w_m2=1361.0, earth_sun_distance_au=1.0):
    airmass = pvlib.atmosphere.get_relative_airmass(zenith_deg, model="kasten1966")
    return pvlib.clearsky.bird(zenith_deg, airmass, aod_380nm, aod_500nm, precipitable_water_cm,
                               ozone=ozone_cm, pressure=pressure_hpa * 100.0,
                               dni_extra=solar_constant_w_m2 / earth_sun_distance_au ** 2,
                               asymmetry=forward_scattering, albedo=albedo)


@pytest.mark.parametrize("case", CASES)
def test_matches_pvlib_bird(case):
    ours = bird_clear_sky(ZENITHS_DEG, **case)
    ref = pvlib_bird(ZENITHS_DEG, **case)
    np.testing.assert_allclose(ours.dni_w_m2, ref["dni"], rtol=1e-9)
    np.testing.assert_allclose(ours.dhi_w_m2, ref["dhi"], rtol=1e-9)
    np.testing.assert_allclose(ours.ghi_w_m2, ref["ghi"], rtol=1e-9)


def test_kasten_airmass_matches_pvlib():
    z = np.linspace(0.0, 89.9, 50)
    np.testing.assert_allclose(kasten_relative_airmass(z),
                               pvlib.atmosphere.get_relative_airmass(z, model="kasten1966"),
                               rtol=1e-12)
    assert kasten_relative_airmass(0.0) == pytest.approx(1.0, abs=1e-3)


def test_closure_plausible_values_and_night():
    r = bird_clear_sky(ZENITHS_DEG)
    assert isinstance(r, ClearSkyIrradiance)
    np.testing.assert_allclose(r.ghi_w_m2, r.dni_w_m2 * np.cos(np.radians(ZENITHS_DEG))
                               + r.dhi_w_m2, rtol=1e-12)
    noon = bird_clear_sky(0.0)
    assert isinstance(noon.dni_w_m2, float)
    # clean standard atmosphere, sun overhead: DNI ~ 1000 W/m^2, DHI ~ 100, GHI ~ 1100
    assert 900.0 < noon.dni_w_m2 < 1100.0 and 50.0 < noon.dhi_w_m2 < 150.0
    assert np.all(np.diff(r.ghi_w_m2) < 0)            # falls as the sun sinks
    night = bird_clear_sky([90.0, 95.0, 120.0])
    assert np.all(np.array(night) == 0.0)
    # haze moves light from the beam to the sky
    hazy = bird_clear_sky(30.0, aod_380nm=0.6, aod_500nm=0.4)
    clear = bird_clear_sky(30.0)
    assert hazy.dni_w_m2 < clear.dni_w_m2 and hazy.dhi_w_m2 > clear.dhi_w_m2


def test_bad_input_names_the_field():
    with pytest.raises(InputError, match="albedo"):
        bird_clear_sky(30.0, albedo=1.5)
    with pytest.raises(InputError, match="precipitable_water_cm"):
        bird_clear_sky(30.0, precipitable_water_cm=-1.0)
    with pytest.raises(InputError, match="zenith_deg"):
        bird_clear_sky(np.nan)
