"""Solar position (core/daylight/solar_position.py, core/daylight/solar_time.py): the NREL SPA paper's example, a
published almanac value, and agreement with pvlib's independent SPA implementation."""

import datetime as dt
import warnings

import numpy as np
import pytest

from greenflux.core.errors import InputError
from greenflux.core.daylight.solar_position import (SolarPosition, enu_to_scene, solar_position,
                                           sun_direction_enu, sun_direction_scene)
from greenflux.core.daylight.solar_time import delta_t_s, utc_unix_seconds

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import pandas as pd
    import pvlib

UTC = dt.timezone.utc

# Reda & Andreas (2008), NREL/TP-560-34302, section 3 "example" and Table A5.1: 2003-10-17
# 12:30:30 local time, UTC-7, Delta T = 67 s, Delta UT1 = 0, lat 39.742476, lon -105.1786,
# elevation 1830.14 m, pressure 820 mbar, temperature 11 C.
SPA_EXAMPLE = dict(latitude_deg=39.742476, longitude_deg=-105.1786,
                   when=dt.datetime(2003, 10, 17, 12, 30, 30), utc_offset_h=-7.0,
                   elevation_m=1830.14, pressure_hpa=820.0, temperature_c=11.0, delta_t_s=67.0)


def test_spa_paper_worked_example():
    p = solar_position(**SPA_EXAMPLE)
    assert isinstance(p, SolarPosition)
    # Table A5.1 results (the paper prints 5-6 decimals)
    assert p.zenith_deg == pytest.approx(50.11162, abs=1e-5)       # topocentric zenith
    assert p.azimuth_deg == pytest.approx(194.34024, abs=1e-5)     # from north, clockwise
    assert p.right_ascension_deg == pytest.approx(202.22741, abs=1e-5)
    assert p.declination_deg == pytest.approx(-9.31434, abs=1e-5)
    assert p.earth_sun_distance_au == pytest.approx(0.9965422974, abs=1e-9)
    assert p.elevation_deg == pytest.approx(90.0 - p.zenith_deg, abs=1e-12)
    assert p.is_up


def test_same_instant_from_aware_datetime_and_tz_name():
    ref = solar_position(**SPA_EXAMPLE)
    kw = {k: v for k, v in SPA_EXAMPLE.items() if k not in ("when", "utc_offset_h")}
    aware = dt.datetime(2003, 10, 17, 19, 30, 30, tzinfo=UTC)
    assert solar_position(when=aware, **kw).zenith_deg == pytest.approx(ref.zenith_deg, abs=1e-12)
    # Denver on 17 October 2003 was on daylight saving time (MDT, UTC-6): 13:30:30 local
    denver = solar_position(when=dt.datetime(2003, 10, 17, 13, 30, 30), tz="America/Denver", **kw)
    assert denver.azimuth_deg == pytest.approx(ref.azimuth_deg, abs=1e-12)


def test_meeus_example_25b_apparent_sun():
    """J. Meeus, Astronomical Algorithms, 2nd ed. (1998), example 25.b (full VSOP87), 1992
    October 13.0 TD: apparent alpha = 13h13m30.749s, delta = -7 deg 47' 01.74"; example 28.a:
    equation of time 13m42.6s. The same alpha is the Astronomical Almanac 1992 value (sunpy's
    tests cite it). SPA's truncated VSOP87 is good to 0.0003 deg."""
    p = solar_position(0.0, 0.0, dt.datetime(1992, 10, 13, tzinfo=UTC), delta_t_s=0.0)
    alpha_deg = 15.0 * (13 + 13 / 60 + 30.749 / 3600)
    delta_deg = -(7 + 47 / 60 + 1.74 / 3600)
    assert p.right_ascension_deg == pytest.approx(alpha_deg, abs=3e-4)
    assert p.declination_deg == pytest.approx(delta_deg, abs=3e-4)
    assert p.equation_of_time_min == pytest.approx(13 + 42.6 / 60, abs=0.01)


def test_agrees_with_pvlib_spa_at_random_times_and_places():
    rng = np.random.default_rng(20240617)
    n = 4000
    start = dt.datetime(2000, 1, 1, tzinfo=UTC).timestamp()
    end = dt.datetime(2050, 12, 31, tzinfo=UTC).timestamp()
    unix_s = np.round(rng.uniform(start, end, n))
    lat = rng.uniform(-66.0, 66.0, n)
    lon = rng.uniform(-180.0, 180.0, n)
    elev = rng.uniform(0.0, 3000.0, n)
    pressure = rng.uniform(700.0, 1050.0, n)
    temp = rng.uniform(-20.0, 40.0, n)
    when = unix_s.astype("datetime64[s]")  # naive, in UTC
    ours = solar_position(lat, lon, when, 0.0, elevation_m=elev, pressure_hpa=pressure,
                          temperature_c=temp, delta_t_s=67.0)
    # pvlib.spa.solar_position is the engine of pvlib.solarposition.spa_python (which takes only
    # scalar places): pressure in hPa there, refraction switch 0.5667 deg, the same as ours.
    app_zen, _zen, _app_el, _el, az, eot = pvlib.spa.solar_position(
        unix_s, lat, lon, elev, pressure, temp, 67.0, 0.5667)
    assert np.max(np.abs(ours.zenith_deg - app_zen)) < 1e-6
    # azimuth compared as an arc on the sky: it is undefined at the zenith
    d_az = (ours.azimuth_deg - az + 180.0) % 360.0 - 180.0
    assert np.max(np.abs(d_az) * np.sin(np.radians(app_zen))) < 1e-6
    assert np.max(np.abs(ours.equation_of_time_min - eot)) < 1e-6
    assert np.all(ours.is_up == (ours.elevation_deg > 0))


def test_agrees_with_pvlib_spa_python_public_api():
    times = pd.date_range("2024-03-20", "2024-03-21", freq="37min", tz="Europe/Amsterdam")
    ref = pvlib.solarposition.spa_python(times, 52.37, 4.90, altitude=10.0, pressure=101000.0,
                                         temperature=15.0, delta_t=None)
    ours = solar_position(52.37, 4.90, list(times.to_pydatetime()), elevation_m=10.0,
                          pressure_hpa=1010.0, temperature_c=15.0)
    np.testing.assert_allclose(ours.zenith_deg, ref["apparent_zenith"], atol=1e-4)
    np.testing.assert_allclose(ours.azimuth_deg, ref["azimuth"], atol=1e-4)
    no_refraction = solar_position(52.37, 4.90, list(times.to_pydatetime()), elevation_m=10.0,
                                   refraction=False)
    np.testing.assert_allclose(no_refraction.zenith_deg, ref["zenith"], atol=1e-4)
    assert np.all(no_refraction.refraction_deg == 0.0)


def test_delta_t_matches_espenak_meeus_as_in_pvlib():
    years = np.arange(1900, 2150, 7)
    unix_s = np.array([dt.datetime(int(y), 6, 15, tzinfo=UTC).timestamp() for y in years])
    ref = pvlib.spa.calculate_deltat(years, 6)
    np.testing.assert_allclose(delta_t_s(unix_s), ref, atol=0.3)


def test_vectorised_shapes_and_scalar_output():
    times = np.array(["2025-06-21T12:00", "2025-12-21T12:00"], dtype="datetime64[m]")
    p = solar_position(np.array([[0.0], [45.0]]), 5.0, times, utc_offset_h=1.0)
    assert np.shape(p.zenith_deg) == (2, 2)
    s = solar_position(45.0, 5.0, dt.datetime(2025, 6, 21, 12), utc_offset_h=1.0)
    assert isinstance(s.zenith_deg, float) and isinstance(s.azimuth_deg, float)


def test_noon_geometry_and_directions():
    # northern summer noon at 52 N: sun due south, about 61.5 deg high
    noon = solar_position(52.0, 0.0, dt.datetime(2025, 6, 21, 12, 2, tzinfo=UTC))
    assert noon.azimuth_deg == pytest.approx(180.0, abs=0.5)
    assert noon.elevation_deg == pytest.approx(90 - 52 + 23.44, abs=0.1)
    v = sun_direction_enu(noon)
    assert np.linalg.norm(v) == pytest.approx(1.0, abs=1e-15)
    assert v[1] < 0 and v[2] > 0 and abs(v[0]) < 0.01       # south and up
    # morning sun is in the east (x > 0)
    morning = solar_position(52.0, 0.0, dt.datetime(2025, 6, 21, 7, 0, tzinfo=UTC))
    assert sun_direction_enu(morning)[0] > 0.5


def test_north_rotation_of_the_scene():
    east, north = np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
    np.testing.assert_allclose(enu_to_scene(north, 0.0), north, atol=1e-15)
    # north 90 deg counter-clockwise from +y is -x; east is then +y
    np.testing.assert_allclose(enu_to_scene(north, 90.0), [-1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(enu_to_scene(east, 90.0), [0, 1, 0], atol=1e-15)
    p = solar_position(52.0, 0.0, dt.datetime(2025, 6, 21, 9, 0, tzinfo=UTC))
    d = sun_direction_scene(p, north_deg=30.0)
    assert d[2] == pytest.approx(sun_direction_enu(p)[2], abs=1e-15)
    assert np.linalg.norm(d) == pytest.approx(1.0, abs=1e-15)


def test_time_zone_errors_name_the_field():
    naive = dt.datetime(2025, 1, 1, 12)
    with pytest.raises(InputError, match="utc_offset_h.*tz"):
        solar_position(52.0, 5.0, naive)
    with pytest.raises(InputError, match=r"when\[1\]"):
        solar_position(52.0, 5.0, [naive.replace(tzinfo=UTC), naive])
    with pytest.raises(InputError, match="not both"):
        solar_position(52.0, 5.0, naive, 1.0, tz="Europe/Amsterdam")
    with pytest.raises(InputError, match="Mars/Olympus"):
        solar_position(52.0, 5.0, naive, tz="Mars/Olympus")
    with pytest.raises(InputError, match="aware"):
        solar_position(52.0, 5.0, naive.replace(tzinfo=UTC), 1.0)
    with pytest.raises(InputError, match="latitude_deg"):
        solar_position(95.0, 5.0, naive, 0.0)
    with pytest.raises(InputError, match="utc_offset_h"):
        utc_unix_seconds(naive, utc_offset_h=30)
