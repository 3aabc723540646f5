"""Broadband clear-sky irradiance: the Bird & Hulstrom (1981) model.

R. E. Bird and R. L. Hulstrom, A Simplified Clear Sky Model for Direct and Diffuse Insolation
on Horizontal Surfaces, SERI/TR-642-761, Solar Energy Research Institute, Golden CO, 1981
(doi:10.2172/6510849), as written out in D. R. Myers, Solar Radiation: Practical Modeling for
Renewable Energy Applications, CRC Press 2013, pp. 46-51, and NREL's spreadsheet of it. It is
the formula of pvlib.clearsky.bird (the tests compare the two to 1e-9).

Irradiances are broadband (the whole solar spectrum) in W m^-2. The model's default inputs are
those of NREL's Bird spreadsheet: ozone 0.3 atm-cm, precipitable water 1.5 cm, aerosol optical
depth 0.15 at 380 nm and 0.1 at 500 nm, forward-scattering fraction 0.85, ground albedo 0.2;
the pressure default is the standard 1013.25 hPa (the spreadsheet's is Golden's 840 hPa).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .solar_position import checked_range as _checked

SOLAR_CONSTANT_W_M2 = 1361.0   # total solar irradiance at 1 AU (Kopp & Lean 2011, 1360.8 W/m^2)
STANDARD_PRESSURE_HPA = 1013.25


class ClearSkyIrradiance(NamedTuple):
    """Direct normal, diffuse horizontal and global horizontal irradiance, W m^-2."""

    dni_w_m2: np.ndarray | float
    dhi_w_m2: np.ndarray | float
    ghi_w_m2: np.ndarray | float


def kasten_relative_airmass(zenith_deg):
    """Relative optical air mass of Kasten (1966), used by Bird & Hulstrom:
    1 / (cos Z + 0.15 (93.885 - Z)^-1.253), Z in degrees; NaN at and below the horizon."""
    z = np.asarray(zenith_deg, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        am = 1.0 / (np.cos(np.radians(z)) + 0.15 * (93.885 - z) ** -1.253)
    return np.where(z < 90.0, am, np.nan)


def bird_clear_sky(zenith_deg, *, pressure_hpa=STANDARD_PRESSURE_HPA, ozone_cm=0.3,
                   precipitable_water_cm=1.5, aod_380nm=0.15, aod_500nm=0.1, albedo=0.2,
                   forward_scattering=0.85, solar_constant_w_m2=SOLAR_CONSTANT_W_M2,
                   earth_sun_distance_au=1.0, airmass_relative=None) -> ClearSkyIrradiance:
    """Bird & Hulstrom (1981) clear-sky DNI, DHI and GHI in W m^-2 (arrays broadcast).

    ``zenith_deg``: solar zenith angle (take the refracted one of
    :func:`greenflux.core.daylight.solar_position.solar_position`); at or beyond 90 deg all three are 0.
    ``pressure_hpa``: station pressure. ``ozone_cm``: total ozone column, atm-cm.
    ``precipitable_water_cm``: cm. ``aod_380nm``, ``aod_500nm``: aerosol optical depths at
    380 and 500 nm, combined into the broadband depth 0.27583 tau380 + 0.35 tau500 (Bird &
    Hulstrom 1980, SERI/TR-335-344).
    ``albedo``: ground reflectance (for the multiple ground-sky reflection).
    ``forward_scattering``: the aerosol forward-scattering ratio Ba (0.85 for rural aerosol).
    Extraterrestrial normal irradiance = ``solar_constant_w_m2 / earth_sun_distance_au**2``
    (the report used 1353 W m^-2; pass ``SolarPosition.earth_sun_distance_au`` for the date).
    ``airmass_relative`` overrides Kasten's (1966) air mass of the zenith.
    """
    z = _checked("zenith_deg", zenith_deg, 0.0, 180.0)
    p = _checked("pressure_hpa", pressure_hpa, 1e-6, 2000.0)
    ozone = _checked("ozone_cm", ozone_cm, 0.0, 10.0)
    water = _checked("precipitable_water_cm", precipitable_water_cm, 0.0, 20.0)
    tau380 = _checked("aod_380nm", aod_380nm, 0.0, 10.0)
    tau500 = _checked("aod_500nm", aod_500nm, 0.0, 10.0)
    rg = _checked("albedo", albedo, 0.0, 1.0)
    ba = _checked("forward_scattering", forward_scattering, 0.0, 1.0)
    e0 = (_checked("solar_constant_w_m2", solar_constant_w_m2, 0.0, 1e5)
          / _checked("earth_sun_distance_au", earth_sun_distance_au, 0.5, 2.0) ** 2)
    up = z < 90.0
    if airmass_relative is None:
        am = kasten_relative_airmass(np.where(up, z, 0.0))
    else:
        am = _checked("airmass_relative", airmass_relative, 1e-6, 1e5)
    cos_z = np.where(up, np.cos(np.radians(z)), 0.0)

    # Transmittances of the direct beam: Rayleigh scattering (on the pressure-corrected air
    # mass), ozone, uniformly mixed gases, water vapour and aerosol.
    am_p = am * p / STANDARD_PRESSURE_HPA
    t_rayleigh = np.exp(-0.0903 * am_p ** 0.84 * (1.0 + am_p - am_p ** 1.01))
    xo = ozone * am
    t_ozone = (1.0 - 0.1611 * xo * (1.0 + 139.48 * xo) ** -0.3034
               - 0.002715 * xo / (1.0 + 0.044 * xo + 0.0003 * xo ** 2))
    t_gases = np.exp(-0.0127 * am_p ** 0.26)                # uniformly mixed gases
    xw = water * am
    t_water = 1.0 - 2.4959 * xw / ((1.0 + 79.034 * xw) ** 0.6828 + 6.385 * xw)
    tau_a = 0.27583 * tau380 + 0.35 * tau500                # broadband aerosol depth
    t_aerosol = np.exp(-tau_a ** 0.873 * (1.0 + tau_a - tau_a ** 0.7088) * am ** 0.9108)
    t_aa = 1.0 - 0.1 * (1.0 - am + am ** 1.06) * (1.0 - t_aerosol)  # aerosol absorptance
    rs = 0.0685 + (1.0 - ba) * (1.0 - t_aerosol / t_aa)     # sky albedo

    # 0.9662 is the report's constant factor of the direct beam (its fit to the rigorous codes)
    dni = 0.9662 * e0 * t_rayleigh * t_ozone * t_gases * t_water * t_aerosol
    direct_horizontal = dni * cos_z
    # sky-scattered irradiance on the ground before ground-sky multiple reflection
    scattered = (e0 * cos_z * 0.79 * t_ozone * t_gases * t_water * t_aa
                 * (0.5 * (1.0 - t_rayleigh) + ba * (1.0 - t_aerosol / t_aa))
                 / (1.0 - am + am ** 1.02))
    ghi = (direct_horizontal + scattered) / (1.0 - rg * rs)
    dni, ghi = np.where(up, dni, 0.0), np.where(up, ghi, 0.0)
    dhi = np.where(up, ghi - direct_horizontal, 0.0)
    if np.ndim(dni) == 0:
        return ClearSkyIrradiance(float(dni), float(dhi), float(ghi))
    return ClearSkyIrradiance(dni, dhi, ghi)
