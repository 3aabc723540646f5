"""Where the sun is: the NREL Solar Position Algorithm (SPA), vectorised over times and places.

Reda, I. and Andreas, A. (2008), Solar Position Algorithm for Solar Radiation Applications,
NREL/TP-560-34302 (revised January 2008); equation numbers below are the paper's section 3.
Stated uncertainty +/-0.0003 degree for the years -2000 to 6000 (given the right Delta T).

Conventions (those of SPA): latitude north positive, longitude east positive, zenith angle from
the local vertical, azimuth from geographic north, clockwise seen from above (east = 90 deg,
south = 180 deg). Topocentric angles: parallax for the observer's place is included, and the
zenith includes atmospheric refraction when ``refraction`` is true.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import solar_position_tables as _tables
from ..errors import InputError
from .solar_time import delta_t_s as _default_delta_t_s
from .solar_time import utc_unix_seconds

_L_TERMS = tuple(np.array(t, dtype=np.float64) for t in _tables.HELIOCENTRIC_LONGITUDE_TERMS)
_B_TERMS = tuple(np.array(t, dtype=np.float64) for t in _tables.HELIOCENTRIC_LATITUDE_TERMS)
_R_TERMS = tuple(np.array(t, dtype=np.float64) for t in _tables.RADIUS_VECTOR_TERMS)
_NUT_Y = np.array(_tables.NUTATION_ARGUMENT_MULTIPLES, dtype=np.float64)
_NUT_ABCD = np.array(_tables.NUTATION_COEFFICIENTS, dtype=np.float64)

EARTH_RADIUS_M = 6378140.0          # SPA eq. 35-36 (equatorial radius)
SUN_RADIUS_DEG = 0.26667            # SPA eq. 42 switch: apparent solar radius
HORIZON_REFRACTION_DEG = 0.5667     # SPA eq. 42 switch: refraction at the horizon


@dataclass(frozen=True)
class SolarPosition:
    """The sun seen from one place at one time (or arrays of them, broadcast together).

    zenith_deg, elevation_deg: topocentric, refracted when the position was computed with
    ``refraction=True`` (elevation_deg = 90 - zenith_deg). azimuth_deg: from north, clockwise
    (east 90). declination_deg, right_ascension_deg: geocentric apparent (SPA eq. 31, 30).
    hour_angle_deg: topocentric local hour angle, -180..180 (eq. 40). equation_of_time_min:
    apparent minus mean solar time, minutes (SPA appendix A.1). earth_sun_distance_au: R, AU
    (section 3.2). refraction_deg: the refraction added to the elevation (0 when none).
    delta_t_s: the TT - UT used, s.
    """

    zenith_deg: np.ndarray | float
    azimuth_deg: np.ndarray | float
    elevation_deg: np.ndarray | float
    declination_deg: np.ndarray | float
    equation_of_time_min: np.ndarray | float
    right_ascension_deg: np.ndarray | float
    hour_angle_deg: np.ndarray | float
    earth_sun_distance_au: np.ndarray | float
    refraction_deg: np.ndarray | float
    delta_t_s: np.ndarray | float

    @property
    def is_up(self):
        """True where the sun's centre is above the (refracted) horizon."""
        return np.asarray(self.elevation_deg) > 0.0


def solar_position(latitude_deg, longitude_deg, when, utc_offset_h=None, *, tz=None,
                   elevation_m=0.0, pressure_hpa=1013.25, temperature_c=12.0, refraction=True,
                   delta_t_s=None) -> SolarPosition:
    """Topocentric position of the sun by the NREL SPA (Reda & Andreas 2008).

    ``when``: a ``datetime`` or a sequence / array of them (or numpy ``datetime64``). An aware
    datetime is used as is; a naive one is local time at ``utc_offset_h`` hours east of UTC
    (-7 for US Mountain Standard Time) or in the IANA zone ``tz`` (for instance
    "Europe/Amsterdam", daylight saving included). Latitude (north +) and longitude (east +) in
    degrees; ``elevation_m`` above sea level, m; ``pressure_hpa`` (hPa = mbar) and
    ``temperature_c`` (deg C) are the local mean values used only for refraction (SPA eq. 42;
    the pressure is not derived from the elevation). ``delta_t_s``: TT - UT, s; by default the
    Espenak & Meeus polynomial (:func:`greenflux.core.daylight.solar_time.delta_t_s`).
    Arguments broadcast against each other; scalars in give floats out.
    """
    unix_s, _ = utc_unix_seconds(when, utc_offset_h=utc_offset_h, tz=tz)
    lat = checked_range("latitude_deg", latitude_deg, -90.0, 90.0)
    lon = checked_range("longitude_deg", longitude_deg, -180.0, 180.0)
    elev = checked_range("elevation_m", elevation_m, -1e4, 1e5)
    pressure = checked_range("pressure_hpa", pressure_hpa, 0.0, 2000.0)
    temperature = checked_range("temperature_c", temperature_c, -273.15, 100.0)
    if delta_t_s is None:
        delta_t = _default_delta_t_s(unix_s)
    else:
        delta_t = checked_range("delta_t_s", delta_t_s, -1e5, 1e5)
    unix_s, lat, lon, elev, pressure, temperature, delta_t = np.broadcast_arrays(
        unix_s, lat, lon, elev, pressure, temperature, delta_t)

    jd = unix_s / 86400.0 + 2440587.5                       # eq. 4 via the Unix epoch
    jde = jd + delta_t / 86400.0                            # eq. 5
    jc = (jd - 2451545.0) / 36525.0                         # eq. 6
    jce = (jde - 2451545.0) / 36525.0                       # eq. 7
    jme = jce / 10.0                                        # eq. 8

    # Earth heliocentric longitude, latitude, radius vector (section 3.2), deg and AU
    big_l = np.degrees(_periodic_sum(_L_TERMS, jme)) % 360.0
    big_b = np.degrees(_periodic_sum(_B_TERMS, jme))
    big_r = _periodic_sum(_R_TERMS, jme)
    theta = (big_l + 180.0) % 360.0                         # eq. 13, geocentric longitude
    beta = -big_b                                           # eq. 14

    delta_psi, delta_eps = _nutation_deg(jce)               # eq. 15-23
    u = jme / 10.0
    eps0_arcsec = np.polynomial.polynomial.polyval(u, (
        84381.448, -4680.93, -1.55, 1999.25, -51.38, -249.67, -39.05, 7.12, 27.87, 5.79, 2.45))
    eps = eps0_arcsec / 3600.0 + delta_eps                  # eq. 24-25, true obliquity
    delta_tau = -20.4898 / (3600.0 * big_r)                 # eq. 26, aberration
    lam = theta + delta_psi + delta_tau                     # eq. 27, apparent longitude

    nu0 = (280.46061837 + 360.98564736629 * (jd - 2451545.0) + 0.000387933 * jc ** 2
           - jc ** 3 / 38710000.0) % 360.0                  # eq. 28, mean sidereal time
    nu = nu0 + delta_psi * np.cos(np.radians(eps))          # eq. 29, apparent sidereal time

    lam_r, eps_r, beta_r = np.radians(lam), np.radians(eps), np.radians(beta)
    alpha = np.degrees(np.arctan2(np.sin(lam_r) * np.cos(eps_r) - np.tan(beta_r) * np.sin(eps_r),
                                  np.cos(lam_r))) % 360.0   # eq. 30
    delta = np.degrees(np.arcsin(np.sin(beta_r) * np.cos(eps_r)
                                 + np.cos(beta_r) * np.sin(eps_r) * np.sin(lam_r)))  # eq. 31
    hour_angle = (nu + lon - alpha) % 360.0                 # eq. 32

    # Parallax: topocentric right ascension and declination (eq. 33-39)
    xi = np.radians(8.794 / (3600.0 * big_r))
    lat_r, h_r, delta_r = np.radians(lat), np.radians(hour_angle), np.radians(delta)
    u_r = np.arctan(0.99664719 * np.tan(lat_r))
    x = np.cos(u_r) + elev / EARTH_RADIUS_M * np.cos(lat_r)
    y = 0.99664719 * np.sin(u_r) + elev / EARTH_RADIUS_M * np.sin(lat_r)
    denom = np.cos(delta_r) - x * np.sin(xi) * np.cos(h_r)
    d_alpha = np.arctan2(-x * np.sin(xi) * np.sin(h_r), denom)
    delta_top = np.arctan2((np.sin(delta_r) - y * np.sin(xi)) * np.cos(d_alpha), denom)
    h_top = h_r - d_alpha                                   # eq. 40

    # Elevation, refraction, zenith and azimuth (eq. 41-46)
    e0 = np.degrees(np.arcsin(np.sin(lat_r) * np.sin(delta_top)
                              + np.cos(lat_r) * np.cos(delta_top) * np.cos(h_top)))
    if refraction:
        applies = e0 >= -(SUN_RADIUS_DEG + HORIZON_REFRACTION_DEG)
        e_safe = np.where(applies, e0, 45.0)  # keeps tan() away from its pole where unused
        d_e = np.where(applies, (pressure / 1010.0) * (283.0 / (273.0 + temperature))
                       * 1.02 / (60.0 * np.tan(np.radians(e_safe + 10.3 / (e_safe + 5.11)))), 0.0)
    else:
        d_e = np.zeros_like(e0)
    elevation = e0 + d_e
    gamma = np.degrees(np.arctan2(np.sin(h_top), np.cos(h_top) * np.sin(lat_r)
                                  - np.tan(delta_top) * np.cos(lat_r)))
    azimuth = (gamma + 180.0) % 360.0

    eot = _equation_of_time_min(jme, alpha, delta_psi, eps)
    fields = dict(zenith_deg=90.0 - elevation, azimuth_deg=azimuth, elevation_deg=elevation,
                  declination_deg=delta, equation_of_time_min=eot, right_ascension_deg=alpha,
                  hour_angle_deg=(np.degrees(h_top) + 180.0) % 360.0 - 180.0,
                  earth_sun_distance_au=big_r, refraction_deg=d_e, delta_t_s=delta_t)
    if unix_s.shape == ():
        fields = {k: float(v) for k, v in fields.items()}
    else:
        fields = {k: np.array(np.broadcast_to(v, unix_s.shape)) for k, v in fields.items()}
    return SolarPosition(**fields)


def sun_direction_enu(position: SolarPosition) -> np.ndarray:
    """Unit vector(s) towards the sun, (..., 3), in the local east-north-up frame:
    x east, y north, z up (azimuth from north towards east, zenith from z)."""
    zen = np.radians(np.asarray(position.zenith_deg, dtype=np.float64))
    az = np.radians(np.asarray(position.azimuth_deg, dtype=np.float64))
    return np.stack([np.sin(zen) * np.sin(az), np.sin(zen) * np.cos(az), np.cos(zen)], axis=-1)


def enu_to_scene(vectors_enu, north_deg=0.0) -> np.ndarray:
    """East-north-up vectors, (..., 3), in a z-up scene whose geographic north points
    ``north_deg`` degrees from the scene's +y axis, counter-clockwise seen from above (+z).

    north_deg = 0: scene +y is north and +x east. north_deg = 90: north is the scene's -x axis
    (and east its +y). The rotation is about z only; z (up) is unchanged.
    """
    n = np.radians(checked_range("north_deg", north_deg, -1e6, 1e6))
    v = np.asarray(vectors_enu, dtype=np.float64)
    if v.shape[-1:] != (3,):
        raise InputError(f"vectors_enu must have a last axis of length 3, got shape {v.shape}")
    c, s = np.cos(n)[..., None], np.sin(n)[..., None]
    x, y, z = v[..., 0:1], v[..., 1:2], v[..., 2:3]
    return np.concatenate([c * x - s * y, s * x + c * y, np.broadcast_to(z, (c * x).shape)],
                          axis=-1)


def sun_direction_scene(position: SolarPosition, north_deg=0.0) -> np.ndarray:
    """Unit vector(s) towards the sun in scene coordinates (z up; see :func:`enu_to_scene`
    for ``north_deg``)."""
    return enu_to_scene(sun_direction_enu(position), north_deg)


def _periodic_sum(term_groups, jme):
    """sum_i X_i * JME**i / 1e8 with X_i = sum_rows A cos(B + C JME) (SPA eq. 9-11), rad or AU."""
    jme = np.asarray(jme, dtype=np.float64)
    total = np.zeros_like(jme)
    for power, rows in enumerate(term_groups):
        terms = rows[:, 0] * np.cos(rows[:, 1] + rows[:, 2] * jme[..., None])
        total = total + terms.sum(axis=-1) * jme ** power
    return total / 1e8


def _nutation_deg(jce):
    """Nutation in longitude and obliquity, degrees (SPA eq. 15-23, Table A4.3)."""
    x = np.stack([
        297.85036 + 445267.111480 * jce - 0.0019142 * jce ** 2 + jce ** 3 / 189474.0,
        357.52772 + 35999.050340 * jce - 0.0001603 * jce ** 2 - jce ** 3 / 300000.0,
        134.96298 + 477198.867398 * jce + 0.0086972 * jce ** 2 + jce ** 3 / 56250.0,
        93.27191 + 483202.017538 * jce - 0.0036825 * jce ** 2 + jce ** 3 / 327270.0,
        125.04452 - 1934.136261 * jce + 0.0020708 * jce ** 2 + jce ** 3 / 450000.0,
    ], axis=-1)
    arg = np.radians(x @ _NUT_Y.T)                          # (..., 63)
    a, b, c, d = _NUT_ABCD.T
    t = jce[..., None]
    delta_psi = ((a + b * t) * np.sin(arg)).sum(axis=-1) / 36e6
    delta_eps = ((c + d * t) * np.cos(arg)).sum(axis=-1) / 36e6
    return delta_psi, delta_eps


def _equation_of_time_min(jme, alpha_deg, delta_psi_deg, eps_deg):
    """Equation of time, minutes, wrapped to +/-20 min (SPA appendix A.1, eq. A1-A2)."""
    m = (280.4664567 + 360007.6982779 * jme + 0.03032028 * jme ** 2 + jme ** 3 / 49931.0
         - jme ** 4 / 15300.0 - jme ** 5 / 2000000.0) % 360.0
    e = 4.0 * ((m - 0.0057183 - alpha_deg + delta_psi_deg * np.cos(np.radians(eps_deg))) % 360.0)
    return np.where(e > 20.0, e - 1440.0, e)


def checked_range(name, value, low, high):
    """``value`` as a float64 array, every element finite and in [low, high]; InputError naming ``name``."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number or an array of numbers, got {value!r}") from None
    bad = ~np.isfinite(a) | (a < low) | (a > high)
    if np.any(bad):
        first = float(a[bad].ravel()[0])  # a float: numpy 2 reprs its scalars as np.float64(...)
        raise InputError(f"{name} must be finite and within [{low:g}, {high:g}], got {first!r}")
    return a
