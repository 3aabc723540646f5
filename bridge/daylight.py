"""The scene's daylight settings as core lamps: SunLamp "sun" and SkyLamp "sky" (bpy-free).

``props`` is ``scene.greenflux.daylight`` (properties_daylight) or anything with its fields. The
sun's position is the NREL SPA's (core.daylight.solar_position, refracted, topocentric) at the local date
and time; its direction in the scene follows ``north_deg`` (angle of geographic north from the
scene's +Y axis, counter-clockwise seen from above; core.daylight.solar_position.enu_to_scene). Irradiance:
Bird & Hulstrom's clear sky (core.daylight.clear_sky) for that zenith and date, or the given DNI and DHI.
Both are broadband (the whole solar spectrum): each lamp's power is over its whole spectrum (ASTM
G173 direct and diffuse by default, 280-4000 nm), of which the traced range is emitted.

A sun at or below the horizon gives no direct light; a sky with zero DHI is left out.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass

import numpy as np

from ..core.daylight.clear_sky import bird_clear_sky
from ..core.daylight.daylight_spectra import daylight_spectrum
from ..core.errors import InputError
from ..core.light.lamps import SunLamp
from ..core.daylight.sky_lamp import SkyLamp
from ..core.daylight.solar_position import solar_position, sun_direction_scene
from . import ExportError, typed

SUN_NAME, SKY_NAME = "sun", "sky"
# light components of a daylight trace: component name -> lamp names (the rest: "lamps")
DIRECT, DIFFUSE, LAMPS = "direct", "diffuse", "lamps"


@dataclass(frozen=True)
class DaylightState:
    """Where the sun is and how much light comes, for the daylight settings."""

    when: _dt.datetime        # local civil time (naive)
    zenith_deg: float         # refracted, topocentric
    azimuth_deg: float        # from north, clockwise
    dni_w_m2: float           # direct normal irradiance used (0 with the sun down)
    dhi_w_m2: float           # diffuse horizontal irradiance used
    towards_sun: np.ndarray   # unit vector towards the sun in scene coordinates

    @property
    def sun_up(self) -> bool:
        return self.zenith_deg < 90.0


def local_time(props) -> _dt.datetime:
    try:
        return _dt.datetime(int(props.year), int(props.month), int(props.day), int(props.hour), int(props.minute))
    except ValueError:
        raise ExportError(f"scene daylight: the date {int(props.year):04d}-{int(props.month):02d}-"
                          f"{int(props.day):02d} does not exist") from None


def daylight_state(props) -> DaylightState:
    """The sun's position and the irradiance for ``props``; ExportError naming the setting at fault."""
    when = local_time(props)
    zone = {"tz": props.time_zone.strip()} if props.time_reference == "ZONE" else {"utc_offset_h": typed(props.utc_offset_h)}
    try:
        sun = solar_position(typed(props.latitude_deg), typed(props.longitude_deg), when,
                             elevation_m=typed(props.elevation_m), pressure_hpa=typed(props.pressure_hpa), **zone)
        towards = np.asarray(sun_direction_scene(sun, typed(props.north_deg)), dtype=np.float64)
        if props.irradiance_source == "BIRD":
            dni, dhi, _ = bird_clear_sky(sun.zenith_deg, pressure_hpa=typed(props.pressure_hpa),
                                         ozone_cm=typed(props.ozone_cm),
                                         precipitable_water_cm=typed(props.precipitable_water_cm),
                                         aod_380nm=typed(props.aod_380nm), aod_500nm=typed(props.aod_500nm),
                                         albedo=typed(props.albedo), earth_sun_distance_au=sun.earth_sun_distance_au)
        else:
            dni, dhi = typed(props.dni_w_m2), typed(props.dhi_w_m2)
    except InputError as exc:  # an unknown time zone among them
        raise ExportError(f"scene daylight: {exc}") from None
    up = sun.zenith_deg < 90.0
    return DaylightState(when, float(sun.zenith_deg), float(sun.azimuth_deg), float(dni) if up else 0.0,
                         float(dhi), towards)


def daylight_lamps(props, warnings) -> list:
    """[SunLamp "sun"] + [SkyLamp "sky"] of the settings, leaving out what gives no light (with a
    warning); ExportError for settings that cannot be used."""
    state = daylight_state(props)
    when = state.when.strftime("%Y-%m-%d %H:%M")
    lamps = []
    try:
        if not state.sun_up:
            warnings.append(f"scene daylight: the sun is below the horizon at {when} (zenith "
                            f"{state.zenith_deg:.1f}°): no direct light")
        elif state.dni_w_m2 > 0.0:
            lamps.append(SunLamp(-state.towards_sun, state.dni_w_m2, spectrum=daylight_spectrum(props.sun_spectrum),
                                 name=SUN_NAME))
        if state.dhi_w_m2 > 0.0:
            lamps.append(SkyLamp(props.sky_model, state.dhi_w_m2, spectrum=daylight_spectrum(props.sky_spectrum),
                                 sun_zenith_deg=min(state.zenith_deg, 90.0), sun_azimuth_deg=state.azimuth_deg,
                                 north_deg=typed(props.north_deg), name=SKY_NAME))
        else:
            warnings.append(f"scene daylight: no diffuse light at {when} (DHI 0 W/m²)")
    except InputError as exc:
        raise ExportError(f"scene daylight: {exc}") from None
    return lamps


def daylight_components(lamp_names, daylight_names) -> dict | None:
    """Light components of a trace: None without daylight; else "direct" (the sun), "diffuse"
    (the sky) and "lamps" (every other lamp), each only when it has a lamp."""
    if not daylight_names:
        return None
    groups = {DIRECT: [n for n in daylight_names if n == SUN_NAME],
              DIFFUSE: [n for n in daylight_names if n == SKY_NAME],
              LAMPS: [n for n in lamp_names if n not in daylight_names]}
    return {name: lamps for name, lamps in groups.items() if lamps}


def refresh_daylight(props):
    """Update callback: store the sun's zenith and azimuth, DNI and DHI (or the problem) in the
    settings' ``computed_*`` and ``problem`` fields for the panel."""
    try:
        state = daylight_state(props)
    except ExportError as exc:
        props.problem = str(exc)
        return
    props.problem = ""
    props.computed_zenith_deg, props.computed_azimuth_deg = state.zenith_deg, state.azimuth_deg
    props.computed_dni_w_m2, props.computed_dhi_w_m2 = state.dni_w_m2, state.dhi_w_m2
