"""The scene's daylight settings (``scene.greenflux.daylight``): a sun and a sky from place and time.

The sun's position comes from the NREL SPA (core.daylight.solar_position) for latitude, longitude, local
date and time (at a UTC offset or in an IANA time zone) and the scene's north; the irradiance
either from the Bird clear-sky model (core.daylight.clear_sky) or as given direct normal and diffuse
horizontal irradiance. The export (bridge.daylight) adds a SunLamp "sun" and a SkyLamp "sky".

The ``computed_*`` figures and ``problem`` are written by the update callback whenever a setting
changes (bridge.daylight.refresh_daylight), so that the panel shows them without computing.
"""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from .core.daylight.daylight_spectra import daylight_spectrum_names
from .core.daylight.sky import SKY_MODELS

SKY_MODEL_NAMES = {"uniform": "Uniform", "cie_overcast": "CIE overcast (Moon & Spencer)",
                   "cie_type_12": "CIE type 12: clear sky", "cie_type_13": "CIE type 13: clear, polluted"}


def _changed(self, context):
    from .bridge.daylight import refresh_daylight
    refresh_daylight(self)


def _sky_name(model):
    return SKY_MODEL_NAMES.get(model) or f"CIE type {model.rsplit('_', 1)[-1]}"


def _sky_items():
    return tuple((m, _sky_name(m), f"Sky radiance model {m!r} (core.daylight.sky)") for m in SKY_MODELS)


def _spectrum_items():
    return tuple((n, n, f"Daylight spectrum {n!r} (presets/lamps/daylight)") for n in daylight_spectrum_names())


def _float(name, default, lo, hi, description, **extra):
    return FloatProperty(name=name, default=default, min=lo, max=hi, description=description,
                         update=_changed, **extra)


class GreenFluxDaylightSettings(bpy.types.PropertyGroup):
    use_daylight: BoolProperty(name="Daylight", default=False, update=_changed,
                               description="Add the sun and the sky of this place and time to the trace")
    latitude_deg: _float("Latitude", 51.97, -90.0, 90.0, "Degrees north (south negative)", precision=4)
    longitude_deg: _float("Longitude", 5.67, -180.0, 180.0, "Degrees east (west negative)", precision=4)
    elevation_m: _float("Elevation", 0.0, -1000.0, 9000.0, "Site elevation above sea level, m")
    year: IntProperty(name="Year", description="Year of the sun position",
                      default=2025, min=1, max=9999, update=_changed)
    month: IntProperty(name="Month", description="Month of the sun position, 1-12",
                       default=6, min=1, max=12, update=_changed)
    day: IntProperty(name="Day", description="Day of the month of the sun position",
                     default=21, min=1, max=31, update=_changed)
    hour: IntProperty(name="Hour", default=12, min=0, max=23, update=_changed, description="Local civil time")
    minute: IntProperty(name="Minute", description="Minute of the local civil time",
                        default=0, min=0, max=59, update=_changed)
    time_reference: EnumProperty(name="Local Time", description="How local time relates to UTC",
                                 default="OFFSET", update=_changed, items=(
        ("OFFSET", "UTC Offset", "Local time is UTC plus a fixed number of hours"),
        ("ZONE", "Time Zone", "Local time of an IANA time zone, daylight saving included")))
    utc_offset_h: _float("UTC Offset", 2.0, -14.0, 14.0, "Hours east of UTC (e.g. 2 for CEST, -7 for MST)")
    time_zone: StringProperty(name="Time Zone", default="Europe/Amsterdam", update=_changed,
                              description="IANA time zone name, e.g. Europe/Amsterdam")
    north_deg: _float("North", 0.0, -360.0, 360.0,
                      "Angle of geographic north from the scene's +Y axis, counter-clockwise seen from above")
    sky_model: EnumProperty(name="Sky", description="Sky luminance distribution (CIE standard general sky type)",
                            items=_sky_items(), default="cie_type_12", update=_changed)
    irradiance_source: EnumProperty(name="Irradiance", description="Where the direct and diffuse irradiance come from",
                                    default="BIRD", update=_changed, items=(
        ("BIRD", "Clear sky (Bird)", "Bird & Hulstrom (1981) clear-sky direct and diffuse irradiance"),
        ("GIVEN", "Given", "Direct normal and diffuse horizontal irradiance as measured or chosen")))
    dni_w_m2: _float("Direct Normal", 800.0, 0.0, 1500.0, "Direct normal irradiance (whole spectrum), W/m²")
    dhi_w_m2: _float("Diffuse Horizontal", 100.0, 0.0, 1000.0, "Diffuse horizontal irradiance (whole spectrum), W/m²")
    pressure_hpa: _float("Pressure", 1013.25, 300.0, 1100.0, "Station pressure, hPa")
    ozone_cm: _float("Ozone", 0.3, 0.0, 10.0, "Total ozone column, atm-cm")
    precipitable_water_cm: _float("Water Vapour", 1.5, 0.0, 20.0, "Precipitable water, cm")
    aod_500nm: _float("Aerosol Depth 500 nm", 0.1, 0.0, 10.0, "Aerosol optical depth at 500 nm")
    aod_380nm: _float("Aerosol Depth 380 nm", 0.15, 0.0, 10.0, "Aerosol optical depth at 380 nm")
    albedo: _float("Ground Albedo", 0.2, 0.0, 1.0, "Ground reflectance around the site", subtype="FACTOR")
    sun_spectrum: EnumProperty(name="Sun Spectrum", description="Spectrum of the direct sunlight",
                               items=_spectrum_items(), default="astm_g173_direct",
                               update=_changed)
    sky_spectrum: EnumProperty(name="Sky Spectrum", description="Spectrum of the diffuse skylight",
                               items=_spectrum_items(), default="astm_g173_diffuse",
                               update=_changed)
    # written by refresh_daylight (module docstring)
    computed_zenith_deg: FloatProperty(name="Sun Zenith", description="Sun zenith angle computed for the date, time and place, degrees",
                                       options={"HIDDEN"})
    computed_azimuth_deg: FloatProperty(name="Sun Azimuth", description="Sun azimuth computed for the date, time and place, degrees clockwise from north",
                                        options={"HIDDEN"})
    computed_dni_w_m2: FloatProperty(name="DNI", description="Direct normal irradiance in use, W/m²",
                                     options={"HIDDEN"})
    computed_dhi_w_m2: FloatProperty(name="DHI", description="Diffuse horizontal irradiance in use, W/m²",
                                     options={"HIDDEN"})
    problem: StringProperty(name="Daylight Problem", description="Why the daylight settings cannot be used (set when they change)",
                            options={"HIDDEN"})
