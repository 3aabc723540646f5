"""Relative radiance of the diffuse sky over the upper hemisphere.

Every model returns radiance per unit diffuse horizontal irradiance: L in W m^-2 sr^-1 for a
sky that gives 1 W m^-2 on a horizontal plane, i.e. the integral of L cos(theta) over the
hemisphere is 1. Multiply by the diffuse horizontal irradiance (W m^-2, or any other quantity:
illuminance, photon flux) to get absolute radiance. Angles in radians; zenith angle theta from
the vertical; azimuth from north, clockwise seen from above (east = pi/2), as in
:mod:`greenflux.core.daylight.solar_position` (only the difference from the sun's azimuth matters).
Below the horizon (theta > pi/2) the sky radiance is zero.

Models (:data:`SKY_MODELS`):

- ``"uniform"``: L = 1/pi.
- ``"cie_overcast"``: the traditional CIE standard overcast sky of Moon & Spencer (1942),
  L(theta) proportional to (1 + 2 cos theta)/3 (CIE 1955), zenith three times the horizon;
  normalised analytically (integral of (1 + 2 cos)/3 cos over the hemisphere = 7 pi/9).
- ``"cie_type_1"`` .. ``"cie_type_15"``: the CIE general sky, CIE S 011/E:2003 = ISO 15469:2004
  (Darula & Kittler 2002), relative luminance f(chi) phi(Z) / (f(Zs) phi(0)) with gradation
  phi(Z) = 1 + a exp(b / cos Z) and indicatrix f(chi) = 1 + c (exp(d chi) - exp(d pi/2))
  + e cos^2 chi, chi the angle from the sun; normalised numerically (Gauss-Legendre, relative
  error < 1e-9). Type 1 is the S 011 "CIE standard overcast sky": its exponential gradation has
  Moon & Spencer's zenith/horizon ratio (2.986 for 3) but is not their curve: L/L_zenith is up to
  0.028 higher at 40-45 deg from the zenith and up to 0.09 (20 %) lower at 75-85 deg. Use
  ``"cie_overcast"`` where the traditional sky is meant (daylight factors). Types 12 and 13
  are the CIE standard clear skies. The shapes are luminance distributions; GreenFlux uses
  them for radiance at every wavelength alike.
"""

from __future__ import annotations

import functools

import numpy as np

from ..errors import InputError

# CIE S 011/E:2003 table 1: (a, b, c, d, e, description) of the 15 standard sky types
CIE_SKY_TYPES = {
    1: (4.0, -0.70, 0.0, -1.0, 0.00, "CIE standard overcast sky, steep luminance gradation "
                                     "towards zenith, azimuthal uniformity"),
    2: (4.0, -0.70, 2.0, -1.5, 0.15, "Overcast, with steep luminance gradation and slight "
                                     "brightening towards the sun"),
    3: (1.1, -0.80, 0.0, -1.0, 0.00, "Overcast, moderately graded with azimuthal uniformity"),
    4: (1.1, -0.80, 2.0, -1.5, 0.15, "Overcast, moderately graded and slight brightening "
                                     "towards the sun"),
    5: (0.0, -1.00, 0.0, -1.0, 0.00, "Sky of uniform luminance"),
    6: (0.0, -1.00, 2.0, -1.5, 0.15, "Partly cloudy sky, no gradation towards zenith, slight "
                                     "brightening towards the sun"),
    7: (0.0, -1.00, 5.0, -2.5, 0.30, "Partly cloudy sky, no gradation towards zenith, brighter "
                                     "circumsolar region"),
    8: (0.0, -1.00, 10.0, -3.0, 0.45, "Partly cloudy sky, no gradation towards zenith, distinct "
                                      "solar corona"),
    9: (-1.0, -0.55, 2.0, -1.5, 0.15, "Partly cloudy, with the obscured sun"),
    10: (-1.0, -0.55, 5.0, -2.5, 0.30, "Partly cloudy, with brighter circumsolar region"),
    11: (-1.0, -0.55, 10.0, -3.0, 0.45, "White-blue sky with distinct solar corona"),
    12: (-1.0, -0.32, 10.0, -3.0, 0.45, "CIE standard clear sky, low luminance turbidity"),
    13: (-1.0, -0.32, 16.0, -3.0, 0.30, "CIE standard clear sky, polluted atmosphere"),
    14: (-1.0, -0.15, 16.0, -3.0, 0.30, "Cloudless turbid sky with broad solar corona"),
    15: (-1.0, -0.15, 24.0, -2.8, 0.15, "White-blue turbid sky with broad solar corona"),
}

SKY_MODELS = ("uniform", "cie_overcast") + tuple(f"cie_type_{n}" for n in CIE_SKY_TYPES)

_QUADRATURE_ORDER = 96   # Gauss-Legendre nodes per axis and sub-interval


def sky_radiance(model, zenith_rad, azimuth_rad=0.0, sun_zenith_rad=None, sun_azimuth_rad=None):
    """Radiance of ``model`` towards (zenith_rad, azimuth_rad), W m^-2 sr^-1 per W m^-2 of
    diffuse horizontal irradiance (see the module docstring). Arrays broadcast together.

    The sun's position is needed by the CIE types whose indicatrix depends on it (c or e not
    zero: all but 1, 3 and 5); it must be at or above the horizon (sun_zenith_rad <= pi/2), where
    the CIE general sky is defined.
    """
    if model not in SKY_MODELS:
        raise InputError(f"unknown sky model {model!r}; choose one of {', '.join(SKY_MODELS)}")
    zen = _angles("zenith_rad", zenith_rad)
    az = _angles("azimuth_rad", azimuth_rad)
    cos_z = np.cos(zen)
    up = cos_z >= 0.0
    if model == "uniform":
        value = np.broadcast_to(1.0 / np.pi, np.broadcast(zen, az).shape)
    elif model == "cie_overcast":
        value = np.broadcast_to((1.0 + 2.0 * cos_z) / 3.0 / (7.0 * np.pi / 9.0),
                                np.broadcast(zen, az).shape)
    else:
        a, b, c, d, e, _ = CIE_SKY_TYPES[int(model.rsplit("_", 1)[1])]
        if c == 0.0 and e == 0.0:  # no indicatrix: the sun's place does not matter
            sun_zen, sun_az = np.zeros(()), np.zeros(())
        else:
            if sun_zenith_rad is None or sun_azimuth_rad is None:
                raise InputError(f"sky model {model!r} depends on the sun: give sun_zenith_rad "
                                 "and sun_azimuth_rad")
            sun_zen = _angles("sun_zenith_rad", sun_zenith_rad)
            sun_az = _angles("sun_azimuth_rad", sun_azimuth_rad)
            if np.any(sun_zen > np.pi / 2 + 1e-12):
                raise InputError("sun_zenith_rad must be <= pi/2 (sun at or above the horizon) "
                                 f"for the CIE general sky, got {np.max(sun_zen):.6g}")
        sun_zen = np.clip(sun_zen, 0.0, np.pi / 2)
        shape = _cie_shape((a, b, c, d, e), cos_z, az, np.cos(sun_zen), sun_az)
        value = shape / _cie_normalisation(model, sun_zen)
    return np.where(up, value, 0.0)


def cie_relative_luminance(sky_type, zenith_rad, azimuth_rad, sun_zenith_rad, sun_azimuth_rad):
    """The CIE S 011 ratio L / L_zenith = f(chi) phi(Z) / (f(Zs) phi(0)) of sky type 1..15
    (dimensionless, not normalised to irradiance; zero below the horizon)."""
    if sky_type not in CIE_SKY_TYPES:
        raise InputError(f"CIE sky type must be an integer 1..15, got {sky_type!r}")
    params = CIE_SKY_TYPES[sky_type][:5]
    zen = _angles("zenith_rad", zenith_rad)
    sun_zen = _angles("sun_zenith_rad", sun_zenith_rad)
    shape = _cie_shape(params, np.cos(zen), _angles("azimuth_rad", azimuth_rad),
                       np.cos(sun_zen), _angles("sun_azimuth_rad", sun_azimuth_rad))
    zenith_value = _cie_shape(params, np.ones(()), np.zeros(()), np.cos(sun_zen), np.zeros(()))
    return np.where(np.cos(zen) >= 0.0, shape / zenith_value, 0.0)


def _cie_shape(params, cos_z, az, cos_sun_z, sun_az):
    """f(chi) * phi(Z), without normalisation; cos_z >= 0 expected (negative clipped)."""
    a, b, c, d, e = params
    cos_z = np.clip(cos_z, 0.0, 1.0)
    sin_z, sin_sun_z = np.sqrt(1.0 - cos_z ** 2), np.sqrt(np.clip(1.0 - cos_sun_z ** 2, 0.0, 1.0))
    cos_chi = np.clip(cos_sun_z * cos_z + sin_sun_z * sin_z * np.cos(az - sun_az), -1.0, 1.0)
    chi = np.arccos(cos_chi)
    indicatrix = 1.0 + c * (np.exp(d * chi) - np.exp(d * np.pi / 2)) + e * cos_chi ** 2
    # phi -> 1 at the horizon: exp(b / cos Z) -> 0 for b < 0 (all 15 types)
    with np.errstate(divide="ignore"):
        gradation = 1.0 + a * np.exp(np.where(cos_z > 0.0, b / np.where(cos_z > 0, cos_z, 1.0),
                                              -np.inf))
    return indicatrix * gradation


def _cie_normalisation(model, sun_zen):
    """Integral of the unnormalised shape times cos Z over the hemisphere, per sun zenith."""
    sun_zen = np.asarray(sun_zen, dtype=np.float64)
    unique, inverse = np.unique(sun_zen, return_inverse=True)
    values = np.array([_cie_integral(model, float(z)) for z in unique])
    return values[inverse].reshape(sun_zen.shape)


@functools.lru_cache(maxsize=4096)
def _cie_integral(model, sun_zenith_rad):
    """Gauss-Legendre product rule in (zenith angle Z, azimuth from the sun), with
    d omega = sin Z dZ dazimuth. Z is split at the sun's zenith angle and the azimuth runs 0..pi
    from the solar meridian (the sky is symmetric about it), so the kink of chi at the sun lies
    on sub-interval edges and the integrand is smooth inside each piece."""
    params = CIE_SKY_TYPES[int(model.rsplit("_", 1)[1])][:5]
    x, w = np.polynomial.legendre.leggauss(_QUADRATURE_ORDER)
    phi = np.pi * (x + 1.0) / 2.0
    w_phi = w * np.pi / 2.0
    mu_s = np.cos(sun_zenith_rad)
    total = 0.0
    for lo, hi in ((0.0, sun_zenith_rad), (sun_zenith_rad, np.pi / 2)):
        if hi - lo <= 0.0:
            continue
        zen = lo + (hi - lo) * (x + 1.0) / 2.0
        w_zen = w * (hi - lo) / 2.0 * np.cos(zen) * np.sin(zen)
        shape = _cie_shape(params, np.cos(zen)[:, None], phi[None, :], mu_s, 0.0)
        total += 2.0 * np.sum(shape * w_zen[:, None] * w_phi[None, :])
    return float(total)


def _angles(name, value):
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number or an array of numbers (radians), "
                         f"got {value!r}") from None
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite (radians), got {value!r}")
    return a
